//! A [`Plant`] of one's own, written in Rust, behind the pointer of a [`CodedPlant`]: every
//! call goes to the plant's own methods, lane by lane, so that a program that knows the plant
//! only at run time (a command line with the plant registered by name) runs it without
//! compiling every law's step loops for its type.

use super::{CodedPlant, CodedState, Dynamics};
use crate::base::{StateVector, MAX_OUTPUTS, MAX_PLANT_STATES};
use crate::error::ConfigError;
use crate::plant::{Perturbation, Plant};
use std::any::Any;

/// The plant `P`, its state, outputs and settled states held in [`CodedState`]s.
#[derive(Debug, Clone)]
pub(super) struct Typed<P>(pub(super) P);

/// Why `P`'s shape does not fit a [`CodedState`], if it does not.
pub(super) fn shape_problem<P: Plant>(plant: &P) -> Option<String> {
    let sizes = [
        ("state", P::State::DIM, MAX_PLANT_STATES),
        ("output", P::Output::DIM, MAX_OUTPUTS.min(MAX_PLANT_STATES)),
        ("settled state", P::Settled::DIM, MAX_PLANT_STATES),
    ];
    for (what, size, most) in sizes {
        if !(1..=most).contains(&size) {
            return Some(format!(
                "its {what} has {size} components; a plant run by name has 1 to {most}"
            ));
        }
    }
    if !(1..=P::State::DIM).contains(&plant.state_width()) {
        return Some(format!(
            "it uses {} of its {} states",
            plant.state_width(),
            P::State::DIM
        ));
    }
    if !(1..=P::Output::DIM).contains(&plant.output_count()) {
        return Some(format!(
            "it has {} of its {} outputs",
            plant.output_count(),
            P::Output::DIM
        ));
    }
    if !(1..=MAX_PLANT_STATES).contains(&plant.initial_dimension()) {
        return Some(format!(
            "its initial points have {} components; 1 to {MAX_PLANT_STATES} are allowed",
            plant.initial_dimension()
        ));
    }
    None
}

impl<P: Plant> Typed<P> {
    /// The state of lane `l` of the `order` components laid out state by state in `x`.
    #[inline(always)]
    fn lane_state(&self, lanes: usize, x: &[f64], l: usize) -> P::State {
        let mut values = [0.0; MAX_PLANT_STATES];
        let order = self.0.state_width();
        for (k, value) in values.iter_mut().enumerate().take(order) {
            *value = x[k * lanes + l];
        }
        P::State::from_slice(&values[..P::State::DIM])
    }
}

impl<P: Plant + std::fmt::Debug + 'static> Dynamics for Typed<P> {
    fn order(&self) -> usize {
        self.0.state_width()
    }

    fn initial_dimension(&self) -> usize {
        self.0.initial_dimension()
    }

    fn initial_state(&self, x0: &[f64], x: &mut CodedState) {
        let state = self.0.initial_state(x0);
        let order = self.0.state_width();
        x[..order].copy_from_slice(&state.as_slice()[..order]);
    }

    fn rates(&self, lanes: usize, x: &[f64], force: &[f64], running: &[bool], rates: &mut [f64]) {
        let order = self.0.state_width();
        for l in (0..lanes).filter(|&l| running[l]) {
            let rate = self.0.derivative(&self.lane_state(lanes, x, l), force[l]);
            for (k, &value) in rate.as_slice().iter().enumerate().take(order) {
                rates[k * lanes + l] = value;
            }
        }
    }

    /// None: the plant's own mass test ([`Plant::perturbed`]) changes its rates.
    fn input_divisor(&self) -> f64 {
        1.0
    }

    fn outputs(&self, lanes: usize, x: &[f64], y: &mut [f64]) {
        let count = self.0.output_count();
        for l in 0..lanes {
            let outputs = self.0.outputs(&self.lane_state(lanes, x, l));
            for (i, &value) in outputs.as_slice().iter().enumerate().take(count) {
                y[i * lanes + l] = value;
            }
        }
    }

    fn output_count(&self) -> usize {
        self.0.output_count()
    }

    fn settled(&self, lanes: usize, x: &[f64], s: &mut [f64]) {
        for l in 0..lanes {
            let settled = self.0.settled(&self.lane_state(lanes, x, l));
            for (i, &value) in settled.as_slice().iter().enumerate() {
                s[i * lanes + l] = value;
            }
        }
    }

    fn settled_count(&self) -> usize {
        P::Settled::DIM
    }

    fn settle(&self) -> Option<&[usize]> {
        None
    }

    fn is_odd(&self) -> bool {
        self.0.is_odd()
    }

    fn fastest_rate(&self) -> f64 {
        self.0.fastest_rate()
    }

    fn holds_rest(&self) -> bool {
        self.0.holds_rest()
    }

    fn control_authority(&self) -> Option<f64> {
        self.0.control_authority()
    }

    fn reference_problem(&self) -> Option<String> {
        self.0.reference_problem()
    }

    /// Never: a plant known by name is the program's own, even the double integrator at
    /// another mass, so the paper's figures, tunings and checks are not taken for its.
    fn is_the_papers(&self) -> bool {
        false
    }

    /// The plant's own change, its shape checked again: a changed plant may say it uses
    /// more states or outputs than the one checked when it was registered.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<CodedPlant>, ConfigError> {
        self.0.perturbed(change)?.map(CodedPlant::of).transpose()
    }

    /// Only itself (see [`CodedPlant`]'s equality): a plant of one's own need not compare.
    fn same(&self, _other: &dyn Dynamics) -> bool {
        false
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

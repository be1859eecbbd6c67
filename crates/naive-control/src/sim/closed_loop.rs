//! The closed loop's right-hand side: what the controller measures (delay line, noise,
//! reference), what the ad hoc integrator adds to its command, what the actuator chain and the
//! unit saturation make of it, and the derivative of the joint state.
//!
//! **The ad hoc integrator** (Fig. 9: "for the remaining controllers, an ad hoc integrator was
//! added") is a state of the loop rather than of the law: `ż = y1`, the measured position
//! error, and the command is `u = u_law − k_I z`. So any law runs with it through the same
//! compiled loop as without it; with `k_I = 0` the command is the law's, bit for bit. The law's
//! restarts leave `z` as it is. The driver's stepper calls these at every RK4 stage; nothing
//! here advances time or keeps state of its own.
//!
//! **A sampled controller** (conventions §3.11) is evaluated only at its samples
//! ([`ClosedLoop::take_sample`]): there its states and `z` advance over the period at once,
//! and between samples their rates are zero, so the joint RK4 carries the plant and the
//! energy under the held command alone.

use super::joint::JointLanes;
use super::law_update::{exact_update, LawUpdate};
use super::{Environment, Sampling};
use crate::base::{output_lanes, Lanes, Measurement, Quantizer, Real, Sensing, StateVector};
use crate::control::Controller;
use crate::plant::Plant;
use crate::sensor::{sensed, sensed_lanes};

/// The closed loop's right-hand side. `IDEAL` compiles a loop with an ideal sensor and
/// actuator (no delay, noise, converter or input nonlinearity), whose checks for them vanish;
/// an ideal loop is driven by a disturbance or a reference exactly when `DRIVEN`, so the
/// nominal loop carries no trace of the signals. A non-ideal loop (`DRIVEN` unused) reads
/// `driven`. Either may be sampled: the sampling is a branch per step and per stage, which
/// keeps a sampled law as cheap as it runs continuous (its own loop would compile every
/// loop a third time).
pub(super) struct ClosedLoop<'a, P, C, const IDEAL: bool, const DRIVEN: bool> {
    pub(super) plant: &'a P,
    pub(super) law: &'a C,
    pub(super) env: &'a Environment,
    /// the ad hoc integrator's gain `k_I` (zero without the integrator)
    integral_gain: f64,
    /// whether the loop integrates `y1` into `z`
    pub(super) integrating: bool,
    sensing: Sensing,
    /// whether the actuator chain has a memory (rate limit, backlash), updated once per step
    pub(super) memory: bool,
    noisy: bool,
    /// whether the controller measures through a delay line
    pub(super) delayed: bool,
    /// whether a disturbance or a reference drives a non-ideal loop
    driven: bool,
    /// the controller's sampling, if it is sampled, and how its states advance a period
    pub(super) sampling: Option<Sampling>,
    law_update: LawUpdate,
    /// the converters of the measurement and of the command, if they quantise
    adc: Option<Quantizer>,
    dac: Option<Quantizer>,
}

/// How `law` is sampled under `env`: as the condition says, and a discrete-time law at its
/// own period whatever the condition's (a study refuses a condition whose period differs;
/// its phase, computation delay and jitter apply).
pub(super) fn sampling_of<C: Controller>(law: &C, env: &Environment) -> Option<Sampling> {
    match (law.discrete_period(), env.sampling) {
        (Some(period), Some(sampling)) => Some(Sampling { period, ..sampling }),
        (Some(period), None) => Some(Sampling::every(period)),
        (None, sampling) => sampling,
    }
}

/// What a sample of `L` lanes gives: the commands, and the law's states and the ad hoc
/// integrator's for the next period.
pub(super) struct Sampled<CS: StateVector, const L: usize> {
    pub(super) command: Lanes<L>,
    pub(super) law: CS::Wide<L>,
    pub(super) integral: Lanes<L>,
}

/// The disturbance, the reference and its rate at one instant (zero unless the loop is
/// driven).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Exogenous {
    pub(super) disturbance: f64,
    pub(super) reference: f64,
    pub(super) reference_rate: f64,
}

impl<'a, P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>
    ClosedLoop<'a, P, C, IDEAL, DRIVEN>
{
    /// The loop of `law` on `plant` under `env`, with the ad hoc integrator of gain
    /// `integrator` if one is given, compiled for `IDEAL` and `DRIVEN`.
    #[inline(always)]
    pub(super) fn new(
        plant: &'a P,
        law: &'a C,
        integrator: Option<f64>,
        env: &'a Environment,
    ) -> Self {
        let sampling = sampling_of(law, env);
        ClosedLoop {
            plant,
            law,
            env,
            integral_gain: integrator.unwrap_or(0.0),
            integrating: integrator.is_some(),
            sensing: law.sensing(),
            memory: !IDEAL && env.actuator.has_memory(),
            noisy: !IDEAL && env.noise_sigma > 0.0,
            delayed: !IDEAL && env.delay > 0.0,
            driven: !IDEAL && !env.has_no_signals(),
            sampling,
            law_update: match sampling {
                Some(sampling) => LawUpdate::of(law, sampling.period),
                None => LawUpdate::Stateless,
            },
            adc: env.adc.filter(|_| !IDEAL),
            dac: env.dac.filter(|_| !IDEAL),
        }
    }

    /// Whether the controller is sampled.
    #[inline(always)]
    pub(super) fn sampled(&self) -> bool {
        self.sampling.is_some()
    }

    /// The command as the DAC puts it out (as it is without one).
    #[inline(always)]
    pub(super) fn converted<const L: usize>(&self, command: Lanes<L>) -> Lanes<L> {
        match (IDEAL, &self.dac) {
            (false, Some(dac)) => {
                let mut out = command;
                for value in out.0.iter_mut() {
                    *value = dac.apply(*value);
                }
                out
            }
            _ => command,
        }
    }

    /// The sample of the `running` lanes of `x` whose measured outputs are `y`: the command
    /// the law computes from it (through the DAC), and the law's states and the ad hoc
    /// integrator's advanced over the period (see [`LawUpdate`]), kept as they are in the
    /// other lanes.
    #[inline(always)]
    pub(super) fn take_sample<const L: usize>(
        &self,
        tau: f64,
        x: &JointLanes<P::State, C::State, L>,
        y: &<P::Output as StateVector>::Wide<L>,
        running: &[bool; L],
    ) -> Sampled<C::State, L> {
        let (command, rate) = self.evaluate_lanes(tau, x, y, running);
        let period = self.sampling.map_or(0.0, |s| s.period);
        let mut law = x.law;
        match &self.law_update {
            LawUpdate::Stateless => {}
            LawUpdate::Exact {
                phi,
                gamma,
                states,
                inputs,
            } => exact_update(
                (phi, gamma, *states, *inputs),
                <C::State as StateVector>::components_mut(&mut law),
                P::Output::components(y),
            ),
            LawUpdate::Rk4 => {
                let half = 0.5 * period;
                let rate_at = |k: &<C::State as StateVector>::Wide<L>, h: f64, t: f64| {
                    let mut state = x.law;
                    let parts = <C::State as StateVector>::components_mut(&mut state);
                    for (v, r) in parts
                        .iter_mut()
                        .zip(<C::State as StateVector>::components(k))
                    {
                        *v = *v + Lanes::splat(h) * *r;
                    }
                    self.law
                        .evaluate_running::<P::Output, L>(t, &state, y, running)
                        .1
                };
                let k1 = rate;
                let k2 = rate_at(&k1, half, tau + half);
                let k3 = rate_at(&k2, half, tau + half);
                let k4 = rate_at(&k3, period, tau + period);
                let sixth = Lanes::splat(period / 6.0);
                let two = Lanes::splat(2.0);
                let ks = [&k1, &k2, &k3, &k4].map(<C::State as StateVector>::components);
                let parts = <C::State as StateVector>::components_mut(&mut law);
                for (i, v) in parts.iter_mut().enumerate() {
                    *v = *v + sixth * (ks[0][i] + two * ks[1][i] + two * ks[2][i] + ks[3][i]);
                }
            }
        }
        let kept = <C::State as StateVector>::components(&x.law);
        for (i, v) in <C::State as StateVector>::components_mut(&mut law)
            .iter_mut()
            .enumerate()
        {
            *v = Lanes::select(*running, *v, kept[i]);
        }
        let integral = if self.integrating {
            let advanced = x.integral + Lanes::splat(period) * Self::first_output(y);
            Lanes::select(*running, advanced, x.integral)
        } else {
            x.integral
        };
        Sampled {
            command: self.converted(command),
            law,
            integral,
        }
    }

    /// The law's command and the rates of its states at `tau` for the measured outputs `y`,
    /// with the ad hoc integrator's term for its state `integral`.
    #[inline(always)]
    pub(super) fn evaluate(
        &self,
        tau: f64,
        law_state: &C::State,
        integral: f64,
        y: &P::Output,
    ) -> (f64, C::State) {
        let (u, rate) = self
            .law
            .evaluate(tau, law_state, &Measurement::new(y.as_slice()));
        if self.integral_gain == 0.0 {
            (u, rate)
        } else {
            (u - self.integral_gain * integral, rate)
        }
    }

    /// [`ClosedLoop::evaluate`] for `L` lanes, the law at its states `x.law`, the integrator
    /// at `x.integral`, for the measured outputs `y`; only the `running` lanes' results are
    /// used ([`Controller::evaluate_running`]).
    #[inline(always)]
    pub(super) fn evaluate_lanes<const L: usize>(
        &self,
        tau: f64,
        x: &JointLanes<P::State, C::State, L>,
        y: &<P::Output as StateVector>::Wide<L>,
        running: &[bool; L],
    ) -> (Lanes<L>, <C::State as StateVector>::Wide<L>) {
        let (u, rate) = self
            .law
            .evaluate_running::<P::Output, L>(tau, &x.law, y, running);
        if self.integral_gain == 0.0 {
            (u, rate)
        } else {
            (u - Lanes::splat(self.integral_gain) * x.integral, rate)
        }
    }

    /// Whether the ad hoc integrator's state `integral` is at rest: within `bound`, or
    /// without effect on the command.
    #[inline(always)]
    pub(super) fn integral_is_quiet(&self, integral: f64, bound: f64) -> bool {
        self.integral_gain == 0.0 || integral.abs() <= bound
    }

    /// The ad hoc integrator's state, if the loop has one.
    #[inline(always)]
    pub(super) fn integral(&self, integral: f64) -> Option<f64> {
        self.integrating.then_some(integral)
    }

    /// Whether a disturbance or a reference drives the loop.
    #[inline(always)]
    pub(super) fn driven(&self) -> bool {
        if IDEAL {
            DRIVEN
        } else {
            self.driven
        }
    }

    /// What settling is judged on: the plant's settled states `s` (the body's `(q1, q2)` on
    /// the paper's plants), or `s` with the reference taken from the first and its rate from
    /// the second when a reference drives the loop (`(q1 − r, q2 − ṙ)`, conventions §3.9),
    /// `exogenous` the signals at the states' instant.
    #[inline(always)]
    pub(super) fn tracking_error(&self, settled: P::Settled, exogenous: Exogenous) -> P::Settled {
        if !self.driven() {
            return settled;
        }
        let mut error = settled;
        let components = error.as_mut_slice();
        if let Some(first) = components.get_mut(0) {
            *first -= exogenous.reference;
        }
        if let Some(second) = components.get_mut(1) {
            *second -= exogenous.reference_rate;
        }
        error
    }

    /// The controller's measured outputs at time `t` with the plant in state `plant_state`,
    /// the delay line reading `delayed` there (used when the loop measures through a delay
    /// line).
    #[inline(always)]
    pub(super) fn measure(
        &self,
        delayed: P::Output,
        held_noise: P::Output,
        t: f64,
        plant_state: &P::State,
    ) -> P::Output {
        let exogenous = self.exogenous(t);
        self.measure_from(delayed, held_noise, exogenous, plant_state)
    }

    /// The disturbance, the reference and its rate at time `t`. The stepper takes them once
    /// per step for every lane, so that a lane's stages and metrics only read them.
    #[inline(always)]
    pub(super) fn exogenous(&self, t: f64) -> Exogenous {
        if !self.driven() {
            return Exogenous::default();
        }
        Exogenous {
            disturbance: self.env.disturbance.value(t),
            reference: self.env.reference.value(t),
            reference_rate: self.env.reference.rate(t),
        }
    }

    /// The controller's measured outputs given the delay line's read `delayed` at this
    /// instant (used when the loop measures through a delay line): the plant's outputs, or
    /// their delayed read, plus the held noise, less the reference on the first output.
    #[inline(always)]
    pub(super) fn measure_from(
        &self,
        delayed: P::Output,
        held_noise: P::Output,
        exogenous: Exogenous,
        plant_state: &P::State,
    ) -> P::Output {
        if IDEAL {
            let mut y = self.plant.outputs(plant_state);
            if DRIVEN {
                if let Some(first) = y.as_mut_slice().first_mut() {
                    *first -= exogenous.reference;
                }
            }
            return sensed(self.sensing, y);
        }
        let mut y = if self.delayed {
            delayed
        } else {
            self.plant.outputs(plant_state)
        };
        if self.noisy {
            for (value, noise) in y.as_mut_slice().iter_mut().zip(held_noise.as_slice()) {
                *value += noise;
            }
        }
        if let Some(adc) = &self.adc {
            for value in y.as_mut_slice() {
                *value = adc.apply(*value);
            }
        }
        if self.driven() {
            if let Some(first) = y.as_mut_slice().first_mut() {
                *first -= exogenous.reference;
            }
        }
        sensed(self.sensing, y)
    }

    /// The actuator chain and the unit saturation.
    #[inline(always)]
    pub(super) fn force(&self, signal: f64) -> f64 {
        if IDEAL {
            crate::actuator::unit_saturation(signal)
        } else {
            self.env.actuator.apply(signal)
        }
    }

    /// [`ClosedLoop::tracking_error`] for `L` lanes.
    #[inline(always)]
    pub(super) fn tracking_error_lanes<const L: usize>(
        &self,
        settled: <P::Settled as StateVector>::Wide<L>,
        exogenous: Exogenous,
    ) -> <P::Settled as StateVector>::Wide<L> {
        if !self.driven() {
            return settled;
        }
        let mut error = settled;
        let components = P::Settled::components_mut(&mut error);
        if let Some(first) = components.get_mut(0) {
            *first = *first - Lanes::splat(exogenous.reference);
        }
        if let Some(second) = components.get_mut(1) {
            *second = *second - Lanes::splat(exogenous.reference_rate);
        }
        error
    }

    /// [`ClosedLoop::measure_from`] for `L` lanes whose outputs are `outputs`: the lanes'
    /// delay-line reads `delayed` (used when the loop measures through a delay line) and held
    /// noise `noise`. Returns the measured outputs.
    #[inline(always)]
    pub(super) fn measure_lanes<const L: usize>(
        &self,
        outputs: <P::Output as StateVector>::Wide<L>,
        delayed: &<P::Output as StateVector>::Wide<L>,
        noise: &[P::Output; L],
        exogenous: Exogenous,
    ) -> <P::Output as StateVector>::Wide<L> {
        let mut y = outputs;
        if !IDEAL {
            if self.delayed {
                y = *delayed;
            }
            if self.noisy {
                let components = P::Output::components_mut(&mut y);
                for (l, held) in noise.iter().enumerate() {
                    for (component, value) in components.iter_mut().zip(held.as_slice()) {
                        component.0[l] += value;
                    }
                }
            }
            if let Some(adc) = &self.adc {
                for component in P::Output::components_mut(&mut y) {
                    for value in component.0.iter_mut() {
                        *value = adc.apply(*value);
                    }
                }
            }
        }
        if self.driven() {
            if let Some(first) = P::Output::components_mut(&mut y).first_mut() {
                *first = *first - Lanes::splat(exogenous.reference);
            }
        }
        sensed_lanes(self.sensing, P::Output::components_mut(&mut y));
        y
    }

    /// The first of the measured outputs `y` of `L` lanes, what the ad hoc integrator
    /// integrates (NaN for a plant without outputs, so that such a run shows as diverged).
    #[inline(always)]
    pub(super) fn first_output<const L: usize>(
        y: &<P::Output as StateVector>::Wide<L>,
    ) -> Lanes<L> {
        output_lanes(P::Output::components(y), 0)
    }

    /// `out = dx/dt` of `L` lanes for the commands' law-state rates `law_rate`, the forces
    /// `applied` and the measured position errors `q1`; the plant's rates are read in the
    /// `running` lanes only.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn derivative_lanes<const L: usize>(
        &self,
        x: &JointLanes<P::State, C::State, L>,
        law_rate: &<C::State as StateVector>::Wide<L>,
        applied: Lanes<L>,
        q1: Lanes<L>,
        exogenous: Exogenous,
        running: &[bool; L],
        out: &mut JointLanes<P::State, C::State, L>,
    ) {
        let force = if self.driven() {
            applied + Lanes::splat(exogenous.disturbance)
        } else {
            applied
        };
        self.plant
            .derivative_lanes_into(&x.plant, force, running, &mut out.plant);
        out.law = *law_rate;
        out.energy = applied * applied;
        // Without the integrator, `out.integral` keeps the zero it was made with.
        if self.integrating {
            out.integral = q1;
        }
    }

    /// [`ClosedLoop::force`] for `L` lanes.
    #[inline(always)]
    pub(super) fn force_lanes<const L: usize>(&self, signal: Lanes<L>) -> Lanes<L> {
        let mut out = signal;
        for value in out.0.iter_mut() {
            *value = self.force(*value);
        }
        out
    }
}

//! One run of a batch as the stepper carries it: its state and metrics ([`Lane`]), built from
//! the initial condition before the first step and turned into a [`RunResult`] after the last.
//! Everything a lane needs is allocated here, at set-up, so the step loop allocates nothing.

use super::clock::End;
use super::closed_loop::ClosedLoop;
use super::joint::Joint;
use super::{Observer, Outcome, RunResult, Sample, SimConfig};
use crate::actuator::ActuatorMemory;
use crate::base::{InitialPoint, Measurement, StateVector};
use crate::control::Controller;
use crate::metrics::{ChatterCounter, SettlingTracker};
use crate::plant::Plant;
use crate::sensor::NoiseSource;

/// The first two of the settled states `s` (the body's `(q1, q2)` on the paper's plants), what
/// a run's samples and result report; zero where there are fewer.
pub(super) fn first_two(s: &[f64]) -> [f64; 2] {
    [
        s.first().copied().unwrap_or(0.0),
        s.get(1).copied().unwrap_or(0.0),
    ]
}

/// Everything one run of a batch carries through the step loop (`Y` the plant's outputs).
pub(super) struct Lane<PS, CS, Y> {
    /// the initial point (`(q10, q20)` on the paper's plants)
    initial: InitialPoint,
    pub(super) x: Joint<PS, CS>,
    /// whether the run still takes steps
    pub(super) active: bool,
    pub(super) settling: SettlingTracker,
    pub(super) chatter: ChatterCounter,
    pub(super) peak_applied: f64,
    pub(super) peak_command: f64,
    pub(super) steps: u64,
    pub(super) diverged_at: Option<f64>,
    pub(super) end_time: f64,
    /// the stateful actuator blocks, and their output held over the current step
    pub(super) memory: ActuatorMemory,
    pub(super) held: f64,
    pub(super) last_update: f64,
    /// the delay line's read at the run's current instant (at its end once it has stopped)
    pub(super) delayed: Y,
    pub(super) noise: Option<NoiseSource>,
    pub(super) held_noise: Y,
    /// peak `|q1 − r|` over the last 20 % of the horizon
    pub(super) steady_error: f64,
    /// a sampled controller's command held over the run's last step
    pub(super) sampled_command: f64,
}

impl<PS: StateVector, CS: StateVector, Y: StateVector> Lane<PS, CS, Y> {
    /// The run from `initial` at `t = 0`, `run_index` selecting its noise stream: the plant's
    /// initial state, the delay line and noise source the environment asks for, and the law's
    /// initial state from the first measurement.
    pub(super) fn new<P, C, const IDEAL: bool, const DRIVEN: bool>(
        closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
        config: &SimConfig,
        initial: InitialPoint,
        run_index: u64,
    ) -> Self
    where
        P: Plant<State = PS, Output = Y>,
        C: Controller<State = CS>,
    {
        let (plant, law, env) = (closed_loop.plant, closed_loop.law, closed_loop.env);
        let plant0 = plant.initial_state(initial.as_slice());
        let noise = (!IDEAL && env.noise_sigma > 0.0)
            .then(|| NoiseSource::new(env.noise_sigma, env.seed, run_index).ok())
            .flatten();
        let mut lane = Lane {
            initial,
            x: Joint {
                plant: plant0,
                law: CS::zero(),
                energy: 0.0,
                integral: 0.0,
            },
            active: true,
            settling: SettlingTracker::new(
                config.settle_radius,
                closed_loop
                    .tracking_error(plant.settled(&plant0), closed_loop.exogenous(0.0))
                    .as_slice(),
            ),
            steady_error: 0.0,
            sampled_command: 0.0,
            chatter: ChatterCounter::new(config.chatter_from),
            peak_applied: 0.0,
            peak_command: 0.0,
            steps: 0,
            diverged_at: None,
            end_time: config.horizon,
            memory: ActuatorMemory::default(),
            held: 0.0,
            last_update: 0.0,
            delayed: Y::zero(),
            noise,
            held_noise: Y::zero(),
        };
        if let Some(noise) = lane.noise.as_mut() {
            lane.held_noise = noise.sample::<Y>(plant.output_count());
        }
        let y0 = closed_loop.measure(lane.delayed, lane.held_noise, 0.0, &plant0);
        lane.x.law = law.initial_state(&Measurement::new(y0.as_slice()));
        lane
    }

    /// End the run at `t`.
    #[inline(always)]
    pub(super) fn stop(&mut self, t: f64) {
        self.active = false;
        self.end_time = t;
    }

    /// The run's result once the stepper has stopped at `end`: a run still active ends
    /// there. An active observer gets the last sample (`lane` is the run's place in the batch),
    /// unless the run diverged.
    pub(super) fn finish<P, C, O, const IDEAL: bool, const DRIVEN: bool>(
        &mut self,
        closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
        config: &SimConfig,
        end: End,
        lane: usize,
        observer: &mut O,
    ) -> RunResult
    where
        P: Plant<State = PS, Output = Y>,
        C: Controller<State = CS>,
        O: Observer,
    {
        let plant = closed_loop.plant;
        if self.active {
            self.end_time = end.t;
        }
        if O::ACTIVE && self.diverged_at.is_none() {
            let y =
                closed_loop.measure(self.delayed, self.held_noise, self.end_time, &self.x.plant);
            let tau = self.end_time - end.cycle_start;
            let command = if closed_loop.sampled() {
                self.sampled_command
            } else {
                let (command, _) = closed_loop.evaluate(tau, &self.x.law, self.x.integral, &y);
                closed_loop.converted(crate::base::Lanes([command])).0[0]
            };
            let signal = if closed_loop.memory {
                self.held
            } else {
                command
            };
            observer.record(&Sample {
                lane,
                t: self.end_time,
                body: first_two(plant.settled(&self.x.plant).as_slice()),
                plant: self.x.plant.as_slice(),
                controller: self.x.law.as_slice(),
                integral: closed_loop.integral(self.x.integral),
                command,
                applied: closed_loop.force(signal),
            });
        }
        let (outcome, energy) = match (self.diverged_at, self.settling.entry()) {
            (Some(at), _) => (Outcome::Diverged { at }, None),
            (None, Some((at, energy))) if at <= config.late_fraction * config.horizon => {
                (Outcome::Settled { at }, Some(energy))
            }
            (None, entry) => (
                Outcome::NotSettled {
                    late_entry: entry.map(|(at, _)| at),
                },
                None,
            ),
        };
        RunResult {
            q10: self.initial.first_two()[0],
            q20: self.initial.first_two()[1],
            outcome,
            energy,
            peak_applied: self.peak_applied,
            peak_command: self.peak_command,
            chattering: self.chatter.rate(self.end_time),
            steps: self.steps,
            end_time: self.end_time,
            final_body: first_two(plant.settled(&self.x.plant).as_slice()),
            steady_state_error: (closed_loop.driven() && self.diverged_at.is_none())
                .then_some(self.steady_error),
        }
    }
}

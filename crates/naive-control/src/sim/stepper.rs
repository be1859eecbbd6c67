//! The stepper: classical RK4 for `L` lanes side by side (a single run is one lane), on the
//! steps the [`Clock`] lays out (exact landing on restart instants, a shortened last step).
//!
//! The lanes' joint states are held component by component ([`JointLanes`]), so each RK4
//! stage is one pass of vector operations over every lane: the state at the stage, the
//! measurement, the law ([`Controller::evaluate_wide`]), the actuator and the plant's
//! derivative ([`Plant::derivative_lanes`]). The end of a step tests every lane at once for
//! divergence and for a crossing of the settling circle; what only some lanes need at a step
//! (a crossing, a restart, the stopping rules) is then done for those lanes alone, and the
//! blocks with a memory of their own (delay line, noise, actuator memory) run lane by lane. A
//! stopped lane is computed with the others and its state and metrics kept as they were when
//! it stopped.
//!
//! The lanes share the instants and the exogenous signals, never values, so every lane gets
//! exactly the operations it would get alone.
//!
//! A sampled controller (conventions §3.11) is evaluated at the start of the step that starts
//! on its sample; the command it computes waits in a queue until its instant, and the command
//! that applies is held over every stage of the steps until the next one.

use super::clock::{Clock, End, Step};
use super::closed_loop::{ClosedLoop, Exogenous};
use super::joint::JointLanes;
use super::lane::{first_two, Lane};
use super::sampling::{CommandQueue, Schedule};
use super::stopping::StopRules;
use super::{Environment, Observer, Sample, SimConfig, STEADY_STATE_SHARE};
use crate::base::{output_lanes, Lanes, Measurement, Real, StateVector};
use crate::control::Controller;
use crate::metrics::ChatterLanes;
use crate::plant::Plant;
use crate::sensor::DelayLanes;

/// Where an RK4 stage after the first is evaluated, for every lane (`Y` the plant's outputs).
struct StageAt<'a, Y: StateVector, const L: usize> {
    /// time since the restart cycle's start
    tau: f64,
    /// the lanes' delay-line reads at the stage's instant
    delayed: &'a Y::Wide<L>,
    exogenous: Exogenous,
    /// the actuator's output held over the step, if it has a memory
    held: Lanes<L>,
    /// the measurement noise held over the step
    noise: &'a [Y; L],
    /// the lanes whose runs take this step
    running: &'a [bool; L],
}

/// What the stepper tracks for each lane besides its state, side by side (`Y` the plant's
/// outputs); the lanes get their metrics back when the integration ends.
struct Tally<Y: StateVector, const L: usize> {
    /// whether the lane still takes steps
    active: [bool; L],
    /// whether the lane's tracking error was inside the settling circle at the last step
    inside: [bool; L],
    steps: [u64; L],
    peak_applied: Lanes<L>,
    peak_command: Lanes<L>,
    steady_error: Lanes<L>,
    chatter: ChatterLanes<L>,
    /// since when the lane has been at rest (see [`SimConfig::early_stop`])
    quiet_since: [Option<f64>; L],
    /// the measurement noise held over the current step
    noise: [Y; L],
}

impl<Y: StateVector, const L: usize> Tally<Y, L> {
    /// The tally of `lanes` as set up.
    fn new<PS: StateVector, CS: StateVector>(
        config: &SimConfig,
        lanes: &[Lane<PS, CS, Y>; L],
    ) -> Self {
        let mut tally = Tally {
            active: [false; L],
            inside: [false; L],
            steps: [0; L],
            peak_applied: Lanes([0.0; L]),
            peak_command: Lanes([0.0; L]),
            steady_error: Lanes([0.0; L]),
            chatter: ChatterLanes::new(config.chatter_from),
            quiet_since: [None; L],
            noise: [Y::zero(); L],
        };
        for (l, lane) in lanes.iter().enumerate() {
            tally.active[l] = lane.active;
            tally.inside[l] = lane.settling.is_inside();
            tally.noise[l] = lane.held_noise;
        }
        tally
    }

    /// Stop lane `l` at `t`.
    #[inline(always)]
    fn stop<PS: StateVector, CS: StateVector>(
        &mut self,
        lane: &mut Lane<PS, CS, Y>,
        l: usize,
        t: f64,
    ) {
        self.active[l] = false;
        lane.stop(t);
    }

    /// Hand lane `l` its metrics.
    fn hand_back<PS: StateVector, CS: StateVector>(&self, lane: &mut Lane<PS, CS, Y>, l: usize) {
        lane.steps = self.steps[l];
        lane.peak_applied = self.peak_applied.0[l];
        lane.peak_command = self.peak_command.0[l];
        lane.steady_error = self.steady_error.0[l];
        lane.chatter = self.chatter.lane(l);
    }
}

/// Integrate `lanes` from `t = 0` until the horizon or until every lane has stopped, and
/// return where the integration ended.
#[inline(always)]
pub(super) fn integrate<P, C, O, const L: usize, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    config: &SimConfig,
    lanes: &mut [Lane<P::State, C::State, P::Output>; L],
    observer: &mut O,
) -> End
where
    P: Plant,
    C: Controller,
    O: Observer,
{
    let plant = closed_loop.plant;
    let integrating = closed_loop.integrating;
    // The plant's states the step advances; those beyond stay at the zero they start with.
    let width = plant.state_width();
    let stops = StopRules::new(closed_loop, config);
    let steady_from = (1.0 - STEADY_STATE_SHARE) * config.horizon;
    let settle2 = Lanes::splat(config.settle_radius * config.settle_radius);
    let schedule = closed_loop.sampling.as_ref().map(Schedule::new);
    let mut clock = Clock::new(config, closed_loop.law.restart_period(), schedule);
    // A sampled controller's queued commands and the one that applies (0 before the first).
    let mut queue = CommandQueue::<L>::new();
    let mut held_command = Lanes([0.0; L]);
    let mut tally = Tally::new(config, lanes);
    let mut x = JointLanes::<P::State, C::State, L>::zero();
    for (l, lane) in lanes.iter().enumerate() {
        x.set_lane(l, &lane.x);
    }
    // The stages' derivatives, the state a stage is evaluated at, and the step's end state,
    // written in place at every step.
    let mut k = [JointLanes::<P::State, C::State, L>::zero(); 4];
    let mut at_stage = JointLanes::<P::State, C::State, L>::zero();
    let mut next = JointLanes::<P::State, C::State, L>::zero();
    // One delay line for the batch (the lanes share their instants), and its read at the
    // current instant in every lane (kept, in a stopped lane, from when it stopped).
    let mut history = closed_loop.delayed.then(|| {
        DelayLanes::<P::Output, L>::new(
            closed_loop.env.delay,
            config.dt,
            config.horizon,
            Environment {
                sampling: closed_loop.sampling,
                ..*closed_loop.env
            }
            .landing_period(closed_loop.law.restart_period()),
        )
    });
    let mut delayed_now = <P::Output as StateVector>::wide_zero::<L>();
    let mut first_step = true;
    let mut exogenous_start = closed_loop.exogenous(0.0);
    while !clock.at_horizon() && tally.active.iter().any(|&active| active) {
        let step = clock.step();
        let half = 0.5 * step.h;
        // The exogenous signals at the stages' instants, once per step for every lane (the
        // step's start is the previous step's end).
        let exogenous_mid = closed_loop.exogenous(step.t + half);
        let exogenous_end = closed_loop.exogenous(step.t_next);

        // The first stage, after drawing the noise held over this step (the first step's was
        // drawn at set-up); the delay line's read at the step's start is the last step's end's.
        if !IDEAL && !first_step {
            for (l, lane) in lanes.iter_mut().enumerate() {
                if let (true, Some(noise)) = (tally.active[l], lane.noise.as_mut()) {
                    lane.held_noise = noise.sample::<P::Output>(closed_loop.plant.output_count());
                    tally.noise[l] = lane.held_noise;
                }
            }
        }
        first_step = false;
        let outputs = plant.outputs_lanes(&x.plant);
        let mut sample = None;
        let (command, law_rate, q1) = if closed_loop.sampled() {
            if step.due.sample {
                let y =
                    closed_loop.measure_lanes(outputs, &delayed_now, &tally.noise, exogenous_start);
                let taken = closed_loop.take_sample(step.tau, &x, &y, &tally.active);
                queue.push(taken.command);
                sample = Some(taken);
            }
            for _ in 0..step.due.applies {
                if let Some(command) = queue.pop() {
                    held_command = command;
                }
            }
            let zero = <C::State as StateVector>::wide_zero::<L>();
            (held_command, zero, Lanes([0.0; L]))
        } else {
            let y = closed_loop.measure_lanes(outputs, &delayed_now, &tally.noise, exogenous_start);
            let (command, law_rate) = closed_loop.evaluate_lanes(step.tau, &x, &y, &tally.active);
            (
                closed_loop.converted(command),
                law_rate,
                ClosedLoop::<P, C, IDEAL, DRIVEN>::first_output(&y),
            )
        };
        // The actuator's memory, if any, takes the command once per step and holds its output
        // over the step.
        let signal = if closed_loop.memory {
            let mut held = Lanes([0.0; L]);
            for (l, lane) in lanes.iter_mut().enumerate() {
                if tally.active[l] {
                    let elapsed = step.t - lane.last_update;
                    lane.held =
                        closed_loop
                            .env
                            .actuator
                            .update(&mut lane.memory, command.0[l], elapsed);
                    lane.last_update = step.t;
                }
                held.0[l] = lane.held;
            }
            held
        } else {
            command
        };
        let applied = closed_loop.force_lanes(signal);
        closed_loop.derivative_lanes(
            &x,
            &law_rate,
            applied,
            q1,
            exogenous_start,
            &tally.active,
            &mut k[0],
        );
        first_stage_records(
            closed_loop,
            &mut history,
            &tally,
            &x,
            &step,
            outputs,
            &k[0],
            command,
            applied,
            observer,
        );
        // A sample's states for the next period replace the law's, once the step's start is
        // recorded with the states the sample was taken from.
        if let Some(taken) = sample {
            x.law = taken.law;
            x.integral = taken.integral;
        }
        tally.chatter.sample(step.t, &applied.0, &tally.active);
        let active = tally.active;
        tally.peak_applied = Lanes::select(
            active,
            tally.peak_applied.max(applied.abs()),
            tally.peak_applied,
        );
        tally.peak_command = Lanes::select(
            active,
            tally.peak_command.max(command.abs()),
            tally.peak_command,
        );

        // The delay line's reads at mid-step and at the step's end, once per step, after the
        // first stage has recorded the step's start.
        let reads = history
            .as_ref()
            .map(|line| (line.delayed(step.t + half), line.delayed(step.t_next)));
        let (delayed_mid, delayed_end) = match &reads {
            Some((mid, end)) => (mid, end),
            None => (&delayed_now, &delayed_now),
        };
        let mid = StageAt {
            tau: step.tau + half,
            delayed: delayed_mid,
            exogenous: exogenous_mid,
            held: signal,
            noise: &tally.noise,
            running: &active,
        };
        let end = StageAt {
            tau: step.tau_end,
            delayed: delayed_end,
            exogenous: exogenous_end,
            held: signal,
            noise: &tally.noise,
            running: &active,
        };
        let [k1, k2, k3, k4] = &mut k;
        let scratch = &mut at_stage;
        stage(closed_loop, &x, &mid, half, k1, k2, scratch);
        stage(closed_loop, &x, &mid, half, k2, k3, scratch);
        stage(closed_loop, &x, &end, step.h, k3, k4, scratch);

        // The step's end: every lane's new state, divergence and side of the settling circle
        // at once, then what only some lanes need.
        x.rk4_update_into(
            step.h / 6.0,
            [k1, k2, k3, k4],
            &mut next,
            width,
            integrating,
        );
        let diverged = Lanes::<L>::and(stops.diverged_lanes(&next, width, integrating), active);
        let mut live = active;
        for l in 0..L {
            tally.steps[l] += u64::from(active[l]);
            live[l] &= !diverged[l];
        }
        if let Some((_, delayed_end)) = &reads {
            let ends = <P::Output as StateVector>::components(delayed_end);
            for (now, &end) in <P::Output as StateVector>::components_mut(&mut delayed_now)
                .iter_mut()
                .zip(ends)
            {
                *now = Lanes::select(active, end, *now);
            }
        }
        let settled_next = plant.settled_lanes(&next.plant);
        // The first two settled states, taken before the tracking error takes the rest.
        let body_next = {
            let settled = <P::Settled as StateVector>::components(&settled_next);
            [output_lanes(settled, 0), output_lanes(settled, 1)]
        };
        let error_end = closed_loop.tracking_error_lanes(settled_next, exogenous_end);
        let inside_end =
            norm_squared_lanes(<P::Settled as StateVector>::components(&error_end)).le(settle2);
        for (l, lane) in lanes.iter_mut().enumerate() {
            // A step that stays on one side of the circle changes nothing in the tracker.
            if live[l] && inside_end[l] != tally.inside[l] {
                let start = plant.settled(&<P::State as StateVector>::lane(&x.plant, l));
                let end = <P::Settled as StateVector>::lane(&error_end, l);
                lane.settling.step(
                    step.t,
                    closed_loop
                        .tracking_error(start, exogenous_start)
                        .as_slice(),
                    x.energy.0[l],
                    step.t_next,
                    end.as_slice(),
                    next.energy.0[l],
                );
                tally.inside[l] = inside_end[l];
            }
        }
        if closed_loop.driven() && step.lands_on_grid && step.t_next >= steady_from {
            let error = (body_next[0] - Lanes::splat(exogenous_end.reference)).abs();
            tally.steady_error =
                Lanes::select(live, tally.steady_error.max(error), tally.steady_error);
        }
        x.replace_where(active, &next, width, integrating);
        if step.restarts_after {
            restart(
                closed_loop,
                &tally,
                &delayed_now,
                &live,
                &mut x,
                exogenous_end,
            );
        }
        let decided = stops.decided(
            closed_loop,
            lanes,
            &mut tally.quiet_since,
            &tally.inside,
            &x,
            &live,
            &step,
            body_next,
        );
        for (l, lane) in lanes.iter_mut().enumerate() {
            if diverged[l] {
                lane.diverged_at = Some(step.t_next);
                tally.stop(lane, l, step.t_next);
            } else if decided[l] {
                tally.stop(lane, l, step.t_next);
            }
            if active[l] {
                lane.sampled_command = held_command.0[l];
            }
        }
        exogenous_start = exogenous_end;
        clock.advance(&step);
    }
    for (l, lane) in lanes.iter_mut().enumerate() {
        lane.x = x.lane(l);
        lane.delayed = <P::Output as StateVector>::lane(&delayed_now, l);
        tally.hand_back(lane, l);
    }
    clock.end()
}

/// `|x|²` of `L` lanes of components `x`, summed in the components' order, as
/// [`crate::metrics::norm_squared`] sums one lane's.
#[inline(always)]
fn norm_squared_lanes<const L: usize>(x: &[Lanes<L>]) -> Lanes<L> {
    match x.split_first() {
        None => Lanes([0.0; L]),
        Some((&first, rest)) => rest.iter().fold(first * first, |sum, &v| sum + v * v),
    }
}

/// What the first stage leaves for later: the delay line records the outputs and their rates
/// at the step's start, and an active observer gets every active lane's sample.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn first_stage_records<
    P: Plant,
    C: Controller,
    O: Observer,
    const L: usize,
    const IDEAL: bool,
    const DRIVEN: bool,
>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    history: &mut Option<DelayLanes<P::Output, L>>,
    tally: &Tally<P::Output, L>,
    x: &JointLanes<P::State, C::State, L>,
    step: &Step,
    outputs: <P::Output as StateVector>::Wide<L>,
    k1: &JointLanes<P::State, C::State, L>,
    command: Lanes<L>,
    applied: Lanes<L>,
    observer: &mut O,
) {
    if let Some(line) = history.as_mut() {
        line.push(step.t, outputs, closed_loop.plant.outputs_lanes(&k1.plant));
    }
    if O::ACTIVE {
        let settled = closed_loop.plant.settled_lanes(&x.plant);
        for l in 0..L {
            if tally.active[l] {
                let state = x.lane(l);
                observer.record(&Sample {
                    lane: l,
                    t: step.t,
                    body: first_two(<P::Settled as StateVector>::lane(&settled, l).as_slice()),
                    plant: state.plant.as_slice(),
                    controller: state.law.as_slice(),
                    integral: closed_loop.integral(state.integral),
                    command: command.0[l],
                    applied: applied.0[l],
                });
            }
        }
    }
}

/// One RK4 stage after the first, for every lane: `k_out = f(at, x + h·k_in)`; `at_stage`
/// takes the state the stage is evaluated at. Out of line: a step's three calls share one
/// copy, which keeps every step loop a third shorter to compile, for the cost of a call per
/// stage of ten lanes.
#[inline(never)]
fn stage<P: Plant, C: Controller, const L: usize, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    x: &JointLanes<P::State, C::State, L>,
    at: &StageAt<'_, P::Output, L>,
    h: f64,
    k_in: &JointLanes<P::State, C::State, L>,
    k_out: &mut JointLanes<P::State, C::State, L>,
    at_stage: &mut JointLanes<P::State, C::State, L>,
) {
    x.add_scaled_into(
        h,
        k_in,
        at_stage,
        closed_loop.plant.state_width(),
        closed_loop.integrating,
    );
    if closed_loop.sampled() {
        // The held command drives the plant; the law's states and the integrator stand still.
        let applied = closed_loop.force_lanes(at.held);
        let zero = <C::State as StateVector>::wide_zero::<L>();
        closed_loop.derivative_lanes(
            at_stage,
            &zero,
            applied,
            Lanes([0.0; L]),
            at.exogenous,
            at.running,
            k_out,
        );
        return;
    }
    let outputs = closed_loop.plant.outputs_lanes(&at_stage.plant);
    let y = closed_loop.measure_lanes(outputs, at.delayed, at.noise, at.exogenous);
    let (command, law_rate) = closed_loop.evaluate_lanes(at.tau, at_stage, &y, at.running);
    let command = closed_loop.converted(command);
    let signal = if closed_loop.memory { at.held } else { command };
    let applied = closed_loop.force_lanes(signal);
    let q1 = ClosedLoop::<P, C, IDEAL, DRIVEN>::first_output(&y);
    closed_loop.derivative_lanes(
        at_stage,
        &law_rate,
        applied,
        q1,
        at.exogenous,
        at.running,
        k_out,
    );
}

/// The law's restart at the step's end, in the `live` lanes (those that took the step and did
/// not diverge), from what each lane measures there: through the delay line's reads
/// `delayed` and the held noise.
#[inline(always)]
fn restart<P: Plant, C: Controller, const L: usize, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    tally: &Tally<P::Output, L>,
    delayed: &<P::Output as StateVector>::Wide<L>,
    live: &[bool; L],
    x: &mut JointLanes<P::State, C::State, L>,
    exogenous: Exogenous,
) {
    for (l, noise) in tally.noise.iter().enumerate() {
        if live[l] {
            let y = closed_loop.measure_from(
                <P::Output as StateVector>::lane(delayed, l),
                *noise,
                exogenous,
                &<P::State as StateVector>::lane(&x.plant, l),
            );
            let law_state = <C::State as StateVector>::lane(&x.law, l);
            let restarted = closed_loop
                .law
                .restart(&law_state, &Measurement::new(y.as_slice()));
            <C::State as StateVector>::set_lane(&mut x.law, l, &restarted);
        }
    }
}

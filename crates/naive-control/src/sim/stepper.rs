//! The stepper: classical RK4 for `L` lanes side by side (a single run is one lane), on the
//! steps the [`Clock`] lays out (exact landing on restart instants, a shortened last step).
//!
//! [`integrate`] takes each step one RK4 stage at a time across all lanes, and every stage
//! after the first is the same loop, [`stage`]. The lanes share the instants and the
//! exogenous signals, never values, so every lane gets exactly the operations it would get
//! alone.

use super::clock::{Clock, End, Step};
use super::closed_loop::{ClosedLoop, Exogenous};
use super::joint::Joint;
use super::lane::Lane;
use super::stopping::StopRules;
use super::{Observer, Sample, SimConfig, STEADY_STATE_SHARE};
use crate::base::{Measurement, StateVector};
use crate::control::Controller;
use crate::plant::Plant;

/// Where an RK4 stage after the first is evaluated, for every lane.
struct StageAt<'a, const L: usize> {
    /// time since the restart cycle's start
    tau: f64,
    /// each lane's delay-line read at the stage's instant
    delayed: &'a [[f64; 2]; L],
    exogenous: Exogenous,
}

/// Integrate `lanes` from `t = 0` until the horizon or until every lane has stopped, and
/// return where the integration ended.
#[inline(always)]
pub(super) fn integrate<P, C, O, const L: usize, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    config: &SimConfig,
    lanes: &mut [Lane<P::State, C::State>; L],
    observer: &mut O,
) -> End
where
    P: Plant,
    C: Controller,
    O: Observer,
{
    let stops = StopRules::new(closed_loop, config);
    let steady_from = (1.0 - STEADY_STATE_SHARE) * config.horizon;
    let mut clock = Clock::new(config, closed_loop.law.restart_period());
    let mut k1 = [Joint::<P::State, C::State>::zero(); L];
    let mut k2 = k1;
    let mut k3 = k1;
    let mut k4 = k1;
    let mut first_step = true;
    let mut exogenous_start = closed_loop.exogenous(0.0);
    while !clock.at_horizon() && lanes.iter().any(|lane| lane.active) {
        let step = clock.step();
        let half = 0.5 * step.h;
        // The exogenous signals at the stages' instants, once per step for every lane (the
        // step's start is the previous step's end).
        let exogenous_mid = closed_loop.exogenous(step.t + half);
        let exogenous_end = closed_loop.exogenous(step.t_next);

        // The first stage, after drawing the noise held over this step (the first step's was
        // drawn at set-up): every lane's measurement, the law for all lanes at once, then each
        // lane's actuator, metrics and derivative.
        let mut measured = [Measurement { q1: 0.0, q2: 0.0 }; L];
        for (l, lane) in lanes.iter_mut().enumerate() {
            if lane.active {
                if !IDEAL && !first_step {
                    if let Some(noise) = lane.noise.as_mut() {
                        lane.held_noise = noise.sample();
                    }
                }
                measured[l] = first_measurement(closed_loop, lane, &step, exogenous_start);
            }
        }
        let mut law_states = [C::State::zero(); L];
        for (state, lane) in law_states.iter_mut().zip(lanes.iter()) {
            *state = lane.x.law;
        }
        let evaluated = closed_loop
            .law
            .evaluate_lanes(step.tau, &law_states, &measured);
        for (l, lane) in lanes.iter_mut().enumerate() {
            if lane.active {
                k1[l] = first_stage(
                    closed_loop,
                    lane,
                    l,
                    &step,
                    exogenous_start,
                    evaluated[l],
                    observer,
                );
            }
        }
        first_step = false;

        // The delay line's reads at mid-step and at the step's end, once per step, after the
        // first stage has recorded the step's start.
        let mut delayed_mid = [[0.0; 2]; L];
        let mut delayed_end = [[0.0; 2]; L];
        if !IDEAL {
            for (l, lane) in lanes.iter().enumerate() {
                if let (true, Some(line)) = (lane.active, lane.history.as_ref()) {
                    delayed_mid[l] = line.delayed(step.t + half);
                    delayed_end[l] = line.delayed(step.t_next);
                }
            }
        }
        let mid = StageAt {
            tau: step.tau + half,
            delayed: &delayed_mid,
            exogenous: exogenous_mid,
        };
        let end = StageAt {
            tau: step.tau_end,
            delayed: &delayed_end,
            exogenous: exogenous_end,
        };
        stage(closed_loop, lanes, &mid, half, &k1, &mut k2);
        stage(closed_loop, lanes, &mid, half, &k2, &mut k3);
        stage(closed_loop, lanes, &end, step.h, &k3, &mut k4);

        let sixth = step.h / 6.0;
        for (l, lane) in lanes.iter_mut().enumerate() {
            if lane.active {
                let next = lane.x.rk4_update(sixth, &k1[l], &k2[l], &k3[l], &k4[l]);
                lane.steps += 1;
                lane.delayed = delayed_end[l];
                lane.delayed_at = Some(step.t_next);
                if stops.diverged(&next) {
                    lane.diverged_at = Some(step.t_next);
                    lane.stop(step.t_next);
                    lane.x = next;
                    continue;
                }
                let body = accept(
                    closed_loop,
                    lane,
                    &step,
                    next,
                    exogenous_start,
                    exogenous_end,
                    steady_from,
                );
                if stops.decided(closed_loop, lane, &step, body) {
                    lane.stop(step.t_next);
                }
            }
        }
        exogenous_start = exogenous_end;
        clock.advance(&step);
    }
    clock.end()
}

/// What `lane`'s controller measures at the step's start (the delay line read there first,
/// unless the last step's end already did).
#[inline(always)]
fn first_measurement<P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    lane: &mut Lane<P::State, C::State>,
    step: &Step,
    exogenous: Exogenous,
) -> Measurement {
    let t = step.t;
    if let (false, Some(line)) = (IDEAL, lane.history.as_ref()) {
        if lane.delayed_at != Some(t) {
            lane.delayed = line.delayed(t);
        }
    }
    closed_loop.measure_from(
        lane.history.is_some(),
        lane.delayed,
        lane.held_noise,
        exogenous,
        &lane.x.plant,
    )
}

/// RK4's first stage of `lane` (number `l` of the batch), at the step's start, given the law's
/// `(command, law_rate)` there: the command drives the actuator's memory, the metrics and the
/// observer sample it, and the delay line records the body.
#[inline(always)]
fn first_stage<P: Plant, C: Controller, O: Observer, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    lane: &mut Lane<P::State, C::State>,
    l: usize,
    step: &Step,
    exogenous: Exogenous,
    (command, law_rate): (f64, C::State),
    observer: &mut O,
) -> Joint<P::State, C::State> {
    let (plant, t) = (closed_loop.plant, step.t);
    let signal = if closed_loop.memory {
        let elapsed = t - lane.last_update;
        lane.held = closed_loop
            .env
            .actuator
            .update(&mut lane.memory, command, elapsed);
        lane.last_update = t;
        lane.held
    } else {
        command
    };
    let applied = closed_loop.force(signal);
    let k1 = closed_loop.derivative(&lane.x, law_rate, applied, exogenous);
    if let (false, Some(line)) = (IDEAL, lane.history.as_mut()) {
        line.push(t, plant.body(&lane.x.plant), plant.body(&k1.plant));
    }
    if O::ACTIVE {
        observer.record(&Sample {
            lane: l,
            t,
            body: plant.body(&lane.x.plant),
            plant: lane.x.plant.as_slice(),
            controller: lane.x.law.as_slice(),
            command,
            applied,
        });
    }
    lane.chatter.sample(t, applied);
    lane.peak_applied = lane.peak_applied.max(applied.abs());
    lane.peak_command = lane.peak_command.max(command.abs());
    k1
}

/// One RK4 stage after the first, for every active lane: `k_out = f(at, x + h·k_in)`, the law
/// evaluated for all lanes at once (the actuator's memory, if any, is held).
#[inline(always)]
fn stage<P: Plant, C: Controller, const L: usize, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    lanes: &[Lane<P::State, C::State>; L],
    at: &StageAt<'_, L>,
    h: f64,
    k_in: &[Joint<P::State, C::State>; L],
    k_out: &mut [Joint<P::State, C::State>; L],
) {
    // Plain loops, not `array::from_fn`, whose closures are not always inlined.
    let mut x = [Joint::<P::State, C::State>::zero(); L];
    let mut measured = [Measurement { q1: 0.0, q2: 0.0 }; L];
    let mut law_states = [C::State::zero(); L];
    for l in 0..L {
        x[l] = lanes[l].x.add_scaled(h, &k_in[l]);
        measured[l] = closed_loop.measure_from(
            lanes[l].history.is_some(),
            at.delayed[l],
            lanes[l].held_noise,
            at.exogenous,
            &x[l].plant,
        );
        law_states[l] = x[l].law;
    }
    let evaluated = closed_loop
        .law
        .evaluate_lanes(at.tau, &law_states, &measured);
    for (l, lane) in lanes.iter().enumerate() {
        if lane.active {
            let (command, law_rate) = evaluated[l];
            let signal = if closed_loop.memory {
                lane.held
            } else {
                command
            };
            k_out[l] =
                closed_loop.derivative(&x[l], law_rate, closed_loop.force(signal), at.exogenous);
        }
    }
}

/// Take the step's end state `next` of `lane`, `exogenous_start` and `exogenous_end` the
/// signals at the step's ends: the settling tracker and the steady-state error (from
/// `steady_from` on) see it, and the law restarts if the step ends on a restart.
/// Returns the body's `(q1, q2)` at the step's end.
#[inline(always)]
fn accept<P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    lane: &mut Lane<P::State, C::State>,
    step: &Step,
    next: Joint<P::State, C::State>,
    exogenous_start: Exogenous,
    exogenous_end: Exogenous,
    steady_from: f64,
) -> [f64; 2] {
    let plant = closed_loop.plant;
    let body_next = plant.body(&next.plant);
    lane.settling.step(
        step.t,
        closed_loop.tracking_error(plant.body(&lane.x.plant), exogenous_start),
        lane.x.energy,
        step.t_next,
        closed_loop.tracking_error(body_next, exogenous_end),
        next.energy,
    );
    if closed_loop.driven() && step.lands_on_grid && step.t_next >= steady_from {
        let error = (body_next[0] - exogenous_end.reference).abs();
        lane.steady_error = lane.steady_error.max(error);
    }
    lane.x = next;
    if step.restarts_after {
        let y = closed_loop.measure_from(
            lane.history.is_some(),
            lane.delayed,
            lane.held_noise,
            exogenous_end,
            &lane.x.plant,
        );
        lane.x.law = closed_loop.law.restart(&lane.x.law, &y);
    }
    body_next
}

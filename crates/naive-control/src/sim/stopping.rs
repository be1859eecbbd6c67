//! When a run stops before the horizon. Divergence ends a run at once. The other rules end a
//! run whose outcome is already decided, so that a study does not integrate what it will not
//! use (see [`SimConfig::early_stop`]):
//!
//! - *late*: outside the settling circle after the late fraction of the horizon, a run can only
//!   settle too late;
//! - *unreachable*: on a pure double integrator, a run that even the minimum-time law could not
//!   bring into the circle before the late time cannot settle;
//! - *quiescent*: for a run at rest deep inside the circle, with a quiet law and actuator,
//!   nothing later can move the last inward crossing;
//! - *give up* ([`SimConfig::give_up_after`], for the tuner): a run outside the circle at that
//!   time counts as not settled, since its AST would be later still.
//!
//! Every rule but divergence is checked only on the time grid, never at a restart instant
//! inside a step.

use super::clock::Step;
use super::closed_loop::ClosedLoop;
use super::joint::JointLanes;
use super::lane::Lane;
use super::SimConfig;
use crate::base::{Lanes, Real, StateVector};
use crate::control::Controller;
use crate::plant::{minimum_time_to_origin, Plant};

/// How often (in grid steps) the reachability stop is checked; checking later only stops later.
const REACH_CHECK_EVERY: u64 = 64;

/// The stopping rules of one batch, with their thresholds worked out once.
pub(super) struct StopRules {
    /// the square of the divergence norm
    divergence2: f64,
    /// the bound on every plant state (and the law's and the actuator's) of a run at rest
    quiet: f64,
    /// whether the quiescence rule applies (the switch, and an environment that allows it)
    early_stop: bool,
    /// whether the late and reachability rules apply (the switch, and no exogenous signal:
    /// a driven run's steady-state error needs the whole horizon)
    decisive_stops: bool,
    /// the late fraction of the horizon, s
    late_time: f64,
    give_up_after: f64,
    /// the plant's control authority, when the reachability rule applies
    authority: Option<f64>,
    /// an upper bound on the minimum time from any point of the settling circle to the origin
    reach_slack: f64,
    /// how long a run must have been at rest before it stops (the measurement delay, and a
    /// sampled controller's lag)
    delay: f64,
}

impl StopRules {
    /// The rules for `closed_loop` under `config`.
    #[inline(always)]
    pub(super) fn new<P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>(
        closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
        config: &SimConfig,
    ) -> Self {
        let env = closed_loop.env;
        let decisive_stops = config.early_stop && env.has_no_signals();
        let authority = if decisive_stops {
            closed_loop.plant.control_authority()
        } else {
            None
        };
        // The minimum time to the origin obeys the triangle inequality, so reaching the circle
        // takes at least the time to the origin less this bound: the test is conservative.
        let reach_slack = authority.map_or(0.0, |a| {
            let r = config.settle_radius;
            r / a + 2.0 * (r / a + r * r / (2.0 * a * a)).sqrt()
        });
        StopRules {
            divergence2: config.divergence_norm * config.divergence_norm,
            quiet: config.quiet_ratio * config.settle_radius,
            early_stop: config.early_stop
                && env.allows_early_stop()
                && closed_loop.plant.holds_rest(),
            decisive_stops,
            late_time: config.late_fraction * config.horizon,
            give_up_after: config.give_up_after,
            authority,
            reach_slack,
            delay: env.rest_before_stop(),
        }
    }

    /// The lanes of `next` whose state has diverged: non-finite, or the plant's state (its
    /// first `plant_width` components) beyond the divergence norm.
    #[inline(always)]
    pub(super) fn diverged_lanes<PS: StateVector, CS: StateVector, const L: usize>(
        &self,
        next: &JointLanes<PS, CS, L>,
        plant_width: usize,
        integrating: bool,
    ) -> [bool; L] {
        next.diverged(self.divergence2, plant_width, integrating)
    }

    /// Which of the `live` lanes of `x` (those that have just taken `step` without diverging)
    /// have an outcome that nothing after `step.t_next` can change; `body` is their first two
    /// settled states now (the bodies' `(q1, q2)` on the paper's plants; NaN where there are
    /// fewer), `inside` whether their tracking errors are inside the settling circle,
    /// and `quiet_since` since when each has been at rest (kept up to date here).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn decided<
        P: Plant,
        C: Controller,
        const L: usize,
        const IDEAL: bool,
        const DRIVEN: bool,
    >(
        &self,
        closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
        lanes: &[Lane<P::State, C::State, P::Output>; L],
        quiet_since: &mut [Option<f64>; L],
        inside: &[bool; L],
        x: &JointLanes<P::State, C::State, L>,
        live: &[bool; L],
        step: &Step,
        body: [Lanes<L>; 2],
    ) -> [bool; L] {
        let mut decided = [false; L];
        if !step.lands_on_grid {
            return decided;
        }
        let t = step.t_next;
        // The rules for a run outside the circle: too late to settle, or out of reach.
        let late = (self.decisive_stops && t >= self.late_time) || t >= self.give_up_after;
        let reach = self
            .authority
            .filter(|_| step.n.is_multiple_of(REACH_CHECK_EVERY));
        if late || reach.is_some() {
            for l in 0..L {
                if live[l] && !inside[l] {
                    decided[l] = late
                        || reach.is_some_and(|a| {
                            let body = [body[0].0[l], body[1].0[l]];
                            t + minimum_time_to_origin(body, a) - self.reach_slack > self.late_time
                        });
                }
            }
        }
        if !self.early_stop {
            return decided;
        }
        // The quiescence rule: at rest (inside, the plant's state within the quiet bound, the
        // law, the ad hoc integrator and the actuator quiet) for at least the measurement
        // delay.
        let quiet = Lanes::<L>::splat(self.quiet);
        let mut calm = *inside;
        for &component in P::State::components(&x.plant) {
            let within = component.abs().le(quiet);
            calm = Lanes::<L>::and(calm, within);
        }
        for (l, lane) in lanes.iter().enumerate() {
            if !live[l] || decided[l] {
                continue;
            }
            let at_rest = calm[l]
                && closed_loop
                    .law
                    .is_quiescent(&<C::State as StateVector>::lane(&x.law, l), self.quiet)
                && closed_loop.integral_is_quiet(x.integral.0[l], self.quiet)
                && (!closed_loop.memory
                    || lane.memory.output(&closed_loop.env.actuator).abs() <= self.quiet);
            if at_rest {
                let since = *quiet_since[l].get_or_insert(t);
                decided[l] = t - since >= self.delay;
            } else {
                quiet_since[l] = None;
            }
        }
        decided
    }
}

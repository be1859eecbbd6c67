//! The time grid of a run and the steps taken on it. The grid is `t_n = n·dt`; a restart
//! instant of a time-varying law, or an instant of a sampled controller's schedule (a sample,
//! a command applied), that falls inside a grid interval splits it, so that the integrator
//! lands exactly on the instant while the grid itself is unchanged, and the last step is
//! shortened to land on the horizon.

use super::sampling::{Due, Schedule};
use super::SimConfig;

/// One step of the integration.
#[derive(Debug, Clone, Copy)]
pub(super) struct Step {
    /// the grid interval `[n·dt, (n+1)·dt]` the step lies in
    pub(super) n: u64,
    /// the step's start and end, s
    pub(super) t: f64,
    pub(super) t_next: f64,
    /// the step's length `t_next − t`
    pub(super) h: f64,
    /// time since the restart cycle's start, at `t` and at `t_next`
    pub(super) tau: f64,
    pub(super) tau_end: f64,
    /// whether `t_next` is a grid point (otherwise it is a restart instant inside the interval)
    pub(super) lands_on_grid: bool,
    /// whether the law restarts at `t_next`
    pub(super) restarts_after: bool,
    /// what a sampled controller's schedule has at `t` (nothing for a continuous one)
    pub(super) due: Due,
}

/// The time grid and the restart instants of a run.
pub(super) struct Clock {
    dt: f64,
    horizon: f64,
    grid_points: u64,
    /// two instants closer than this are the same instant (rounding of `n·dt` against `k·t_f`)
    same_instant: f64,
    period: Option<f64>,
    n: u64,
    /// the current instant, s
    t: f64,
    restarts: u64,
    /// the current restart cycle's start, s
    cycle_start: f64,
    next_restart: f64,
    /// a sampled controller's instants, and what falls due at the current instant
    schedule: Option<Schedule>,
    due: Due,
}

impl Clock {
    /// The clock at `t = 0` for a law restarting every `period` (if any), sampled on
    /// `schedule` (if it is).
    #[inline(always)]
    pub(super) fn new(config: &SimConfig, period: Option<f64>, schedule: Option<Schedule>) -> Self {
        let (dt, horizon) = (config.dt, config.horizon);
        let mut clock = Clock {
            dt,
            horizon,
            grid_points: (horizon / dt - 1e-9).ceil() as u64,
            same_instant: dt * 1e-6,
            period,
            n: 0,
            t: 0.0,
            restarts: 0,
            cycle_start: 0.0,
            next_restart: period.unwrap_or(f64::INFINITY),
            schedule,
            due: Due::default(),
        };
        clock.take_due();
        clock
    }

    /// Take what the schedule has at the current instant.
    #[inline(always)]
    fn take_due(&mut self) {
        if let Some(schedule) = self.schedule.as_mut() {
            self.due = schedule.take(self.t, self.same_instant);
        }
    }

    /// Whether the horizon has been reached.
    #[inline(always)]
    pub(super) fn at_horizon(&self) -> bool {
        self.n >= self.grid_points
    }

    /// The next step: to the next grid point (the horizon for the last), or to a restart or
    /// schedule instant before it. An instant within `same_instant` of the grid point lands
    /// on the grid, and a restart within `same_instant` of the step's end is at its end.
    #[inline(always)]
    pub(super) fn step(&self) -> Step {
        let grid_next = if self.n + 1 >= self.grid_points {
            self.horizon
        } else {
            (self.n + 1) as f64 * self.dt
        };
        let scheduled = self
            .schedule
            .as_ref()
            .map_or(f64::INFINITY, Schedule::next_instant);
        let event = self.next_restart.min(scheduled);
        let (t_next, lands_on_grid) = if event < grid_next - self.same_instant {
            (event, false)
        } else {
            (grid_next, true)
        };
        let restarts_after = self.next_restart <= t_next + self.same_instant;
        let h = t_next - self.t;
        let tau = self.t - self.cycle_start;
        // A step that ends on a restart ends its cycle exactly at the period: `k·t_f` and
        // `(k+1)·t_f` rounded separately can differ by one ulp more than `t_f`, which would
        // show the last stage the law's shut-off branch instead of its left limit.
        let tau_end = match self.period {
            Some(period) if restarts_after => period,
            _ => tau + h,
        };
        Step {
            n: self.n,
            t: self.t,
            t_next,
            h,
            tau,
            tau_end,
            lands_on_grid,
            restarts_after,
            due: self.due,
        }
    }

    /// Where the clock stands: the current instant and its restart cycle's start.
    #[inline(always)]
    pub(super) fn end(&self) -> End {
        End {
            t: self.t,
            cycle_start: self.cycle_start,
        }
    }

    /// Move to the end of `step`.
    #[inline(always)]
    pub(super) fn advance(&mut self, step: &Step) {
        self.t = step.t_next;
        if step.lands_on_grid {
            self.n += 1;
        }
        if step.restarts_after {
            if let Some(period) = self.period {
                self.restarts += 1;
                self.cycle_start = self.next_restart;
                self.next_restart = (self.restarts + 1) as f64 * period;
            }
        }
        self.take_due();
    }
}

/// Where an integration stopped: the last instant reached, and the start of the restart cycle
/// it lies in.
#[derive(Debug, Clone, Copy)]
pub(super) struct End {
    pub(super) t: f64,
    pub(super) cycle_start: f64,
}

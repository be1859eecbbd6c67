//! Recording a trajectory: an [`Observer`] that keeps every k-th sample.

use super::{Observer, Sample};

/// A recorded trajectory: one row per kept sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// sample times, s
    pub t: Vec<f64>,
    /// the body's `(q1, q2)`
    pub body: Vec<[f64; 2]>,
    /// the controller's states, `controller_dim` per sample, row after row
    pub controller: Vec<f64>,
    /// number of controller states per sample
    pub controller_dim: usize,
    /// the command `u`
    pub command: Vec<f64>,
    /// the applied input `sat(u)`
    pub applied: Vec<f64>,
}

impl Trajectory {
    /// The controller states of sample `i`.
    pub fn controller_state(&self, i: usize) -> &[f64] {
        &self.controller[i * self.controller_dim..(i + 1) * self.controller_dim]
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Keeps every `every`-th sample (and always the first and the last).
#[derive(Debug, Clone)]
pub struct TrajectoryRecorder {
    every: u64,
    seen: u64,
    /// the latest sample not kept (reused buffer, so recording does not allocate per step)
    pending: Option<(f64, [f64; 2], f64, f64)>,
    pending_controller: Vec<f64>,
    /// what has been kept so far
    pub trajectory: Trajectory,
}

impl TrajectoryRecorder {
    /// Keep every `every`-th sample (`every ≥ 1`), reserving room for `expected` samples.
    pub fn new(every: u64, expected: usize) -> Self {
        let every = every.max(1);
        // Reserve for the expected rows, but not beyond a million: a longer recording grows.
        let rows = (expected / every as usize + 2).min(1_000_000);
        TrajectoryRecorder {
            every,
            seen: 0,
            pending: None,
            pending_controller: Vec::new(),
            trajectory: Trajectory {
                t: Vec::with_capacity(rows),
                body: Vec::with_capacity(rows),
                command: Vec::with_capacity(rows),
                applied: Vec::with_capacity(rows),
                ..Trajectory::default()
            },
        }
    }

    fn push(&mut self, t: f64, body: [f64; 2], controller: &[f64], command: f64, applied: f64) {
        let tr = &mut self.trajectory;
        tr.controller_dim = controller.len();
        tr.t.push(t);
        tr.body.push(body);
        tr.controller.extend_from_slice(controller);
        tr.command.push(command);
        tr.applied.push(applied);
    }

    /// The trajectory, with the last sample included even if it fell between kept ones.
    pub fn finish(mut self) -> Trajectory {
        if let Some((t, body, command, applied)) = self.pending.take() {
            let controller = std::mem::take(&mut self.pending_controller);
            self.push(t, body, &controller, command, applied);
        }
        self.trajectory
    }
}

impl Observer for TrajectoryRecorder {
    const ACTIVE: bool = true;

    fn record(&mut self, s: &Sample<'_>) {
        if self.seen.is_multiple_of(self.every) {
            self.push(s.t, s.body, s.controller, s.command, s.applied);
            self.pending = None;
        } else {
            self.pending = Some((s.t, s.body, s.command, s.applied));
            self.pending_controller.clear();
            self.pending_controller.extend_from_slice(s.controller);
        }
        self.seen += 1;
    }
}

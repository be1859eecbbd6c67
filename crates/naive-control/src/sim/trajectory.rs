//! Recording a trajectory: an [`Observer`] that keeps every k-th sample.

use super::{Observer, Sample};

/// A recorded trajectory: one row per kept sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// sample times, s
    pub t: Vec<f64>,
    /// the body's `(q1, q2)`
    pub body: Vec<[f64; 2]>,
    /// the plant's whole state as the step loop holds it, `plant_dim` per sample, row after
    /// row (a linear plant's state is padded with zeros to the size it runs in)
    pub plant: Vec<f64>,
    /// number of plant states per sample
    pub plant_dim: usize,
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
    /// The plant state of sample `i`.
    pub fn plant_state(&self, i: usize) -> &[f64] {
        &self.plant[i * self.plant_dim..(i + 1) * self.plant_dim]
    }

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

    /// Sample `i` (`i < len()`).
    pub fn row(&self, i: usize) -> Row<'_> {
        Row {
            t: self.t[i],
            body: self.body[i],
            plant: self.plant_state(i),
            controller: self.controller_state(i),
            command: self.command[i],
            applied: self.applied[i],
        }
    }

    /// Append a sample.
    pub fn push(&mut self, row: &Row<'_>) {
        self.controller_dim = row.controller.len();
        self.plant_dim = row.plant.len();
        self.t.push(row.t);
        self.body.push(row.body);
        self.plant.extend_from_slice(row.plant);
        self.controller.extend_from_slice(row.controller);
        self.command.push(row.command);
        self.applied.push(row.applied);
    }

    /// Remove every sample, keeping the memory.
    pub fn clear(&mut self) {
        self.t.clear();
        self.body.clear();
        self.plant.clear();
        self.controller.clear();
        self.command.clear();
        self.applied.clear();
    }
}

/// One kept sample, as handed to a streaming recorder's sink.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// time, s
    pub t: f64,
    /// the body's `(q1, q2)`
    pub body: [f64; 2],
    /// the plant's whole state as the step loop holds it
    pub plant: &'a [f64],
    /// the controller's states
    pub controller: &'a [f64],
    /// the command `u`
    pub command: f64,
    /// the applied input `sat(u)`
    pub applied: f64,
}

/// Where a recorder's kept samples go.
enum Destination {
    /// into [`TrajectoryRecorder::trajectory`]
    Memory,
    /// to a sink, as they are kept (nothing is held)
    Stream(Box<dyn FnMut(&Row<'_>)>),
}

/// Keeps every `every`-th sample (and always the first and the last), in memory or handed to
/// a sink as the run goes ([`TrajectoryRecorder::streaming`]), so a long recording need not
/// fit in memory. One type for both, so the step loop is compiled once for recording.
pub struct TrajectoryRecorder {
    every: u64,
    seen: u64,
    /// the latest sample not kept (reused buffer, so recording does not allocate per step)
    pending: Option<(f64, [f64; 2], f64, f64)>,
    pending_plant: Vec<f64>,
    pending_controller: Vec<f64>,
    /// a kept sample's law and integrator states side by side (reused buffer)
    joined: Vec<f64>,
    /// what has been kept so far (nothing when streaming)
    pub trajectory: Trajectory,
    destination: Destination,
}

impl std::fmt::Debug for TrajectoryRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrajectoryRecorder")
            .field("every", &self.every)
            .field("seen", &self.seen)
            .field("rows", &self.trajectory.len())
            .field(
                "streaming",
                &matches!(self.destination, Destination::Stream(_)),
            )
            .finish()
    }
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
            pending_plant: Vec::new(),
            pending_controller: Vec::new(),
            joined: Vec::new(),
            trajectory: Trajectory {
                t: Vec::with_capacity(rows),
                body: Vec::with_capacity(rows),
                command: Vec::with_capacity(rows),
                applied: Vec::with_capacity(rows),
                ..Trajectory::default()
            },
            destination: Destination::Memory,
        }
    }

    /// Keep every `every`-th sample (`every ≥ 1`) and the last, handing each to `sink` at once
    /// instead of holding it.
    pub fn streaming(every: u64, sink: impl FnMut(&Row<'_>) + 'static) -> Self {
        TrajectoryRecorder {
            destination: Destination::Stream(Box::new(sink)),
            ..Self::new(every, 0)
        }
    }

    fn push(&mut self, t: f64, body: [f64; 2], plant: &[f64], controller: &[f64], input: [f64; 2]) {
        let [command, applied] = input;
        let row = Row {
            t,
            body,
            plant,
            controller,
            command,
            applied,
        };
        match &mut self.destination {
            Destination::Stream(sink) => sink(&row),
            Destination::Memory => self.trajectory.push(&row),
        }
    }

    /// The trajectory, with the last sample included even if it fell between kept ones.
    pub fn finish(mut self) -> Trajectory {
        if let Some((t, body, command, applied)) = self.pending.take() {
            let controller = std::mem::take(&mut self.pending_controller);
            let plant = std::mem::take(&mut self.pending_plant);
            self.push(t, body, &plant, &controller, [command, applied]);
        }
        self.trajectory
    }
}

impl Observer for TrajectoryRecorder {
    const ACTIVE: bool = true;

    /// The controller's states of a row are the law's, then the ad hoc integrator's if the
    /// loop has one.
    fn record(&mut self, s: &Sample<'_>) {
        if self.seen.is_multiple_of(self.every) {
            match s.integral {
                None => self.push(s.t, s.body, s.plant, s.controller, [s.command, s.applied]),
                Some(z) => {
                    let mut joined = std::mem::take(&mut self.joined);
                    joined.clear();
                    joined.extend_from_slice(s.controller);
                    joined.push(z);
                    self.push(s.t, s.body, s.plant, &joined, [s.command, s.applied]);
                    self.joined = joined;
                }
            }
            self.pending = None;
        } else {
            self.pending = Some((s.t, s.body, s.command, s.applied));
            self.pending_plant.clear();
            self.pending_plant.extend_from_slice(s.plant);
            self.pending_controller.clear();
            self.pending_controller.extend_from_slice(s.controller);
            self.pending_controller.extend(s.integral);
        }
        self.seen += 1;
    }
}

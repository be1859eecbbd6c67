//! What a recorded run can record into: the closed set of observers a [`super::StudyLaw`]
//! runs with. The set is itself one observer, which picks its recorder once per sample: every
//! run of a law simulated alone, recorded or not, goes through one compiled step loop (a
//! recorded run is one of a few per figure, a lone run one or two left over from a batch, and
//! each further loop would cost every plant and law pair its build time), and a match per
//! sample costs far less than the step it samples.

use crate::sim::{Observer, Sample, TrajectoryRecorder};

/// The observer of one recorded run.
#[derive(Debug)]
pub enum Recording<'a> {
    /// every `every`-th sample, in memory or streamed (see [`TrajectoryRecorder`])
    Trajectory(&'a mut TrajectoryRecorder),
    /// a phase-plane path thinned by distance (see [`PhasePathRecorder`])
    PhasePath(&'a mut PhasePathRecorder),
    /// nothing: a study's lone runs, which share the recorded runs' loop
    Nothing,
}

impl<'a> From<&'a mut TrajectoryRecorder> for Recording<'a> {
    fn from(recorder: &'a mut TrajectoryRecorder) -> Self {
        Recording::Trajectory(recorder)
    }
}

impl<'a> From<&'a mut PhasePathRecorder> for Recording<'a> {
    fn from(recorder: &'a mut PhasePathRecorder) -> Self {
        Recording::PhasePath(recorder)
    }
}

impl Observer for Recording<'_> {
    const ACTIVE: bool = true;

    fn record(&mut self, sample: &Sample<'_>) {
        match self {
            Recording::Trajectory(recorder) => recorder.record(sample),
            Recording::PhasePath(recorder) => recorder.record(sample),
            Recording::Nothing => {}
        }
    }
}

/// Records a phase-plane path, keeping a point only once it has moved `resolution` from the
/// last kept one (and the run's last point), so a long run that sits near the origin costs a
/// few points. The path is of the first two settled states (the body's `(q1, q2)` on the
/// paper's plants), or of two plant states chosen by index ([`PhasePathRecorder::in_plane`]).
#[derive(Debug, Clone, Default)]
pub struct PhasePathRecorder {
    resolution: f64,
    /// the plant states drawn, by index; `None`: the first two settled states
    plane: Option<[usize; 2]>,
    points: Vec<(f64, f64)>,
    last_seen: Option<(f64, f64)>,
}

impl PhasePathRecorder {
    /// A recorder of the first two settled states, keeping points at least `resolution`
    /// apart.
    pub fn new(resolution: f64) -> Self {
        PhasePathRecorder {
            resolution,
            ..Self::default()
        }
    }

    /// A recorder of the plant states `[across, up]` (indices into the plant's state; a
    /// component the state lacks reads as NaN), keeping points at least `resolution` apart.
    pub fn in_plane(resolution: f64, plane: [usize; 2]) -> Self {
        PhasePathRecorder {
            plane: Some(plane),
            ..Self::new(resolution)
        }
    }

    /// The kept points, the run's last point included.
    pub fn finish(mut self) -> Vec<(f64, f64)> {
        if let Some(p) = self.last_seen.take() {
            self.points.push(p);
        }
        self.points
    }
}

impl Observer for PhasePathRecorder {
    const ACTIVE: bool = true;

    fn record(&mut self, s: &Sample<'_>) {
        let p = match self.plane {
            None => (s.body[0], s.body[1]),
            Some([across, up]) => {
                let component = |i: usize| s.plant.get(i).copied().unwrap_or(f64::NAN);
                (component(across), component(up))
            }
        };
        let keep = match self.points.last() {
            None => true,
            Some(&(x, y)) => (p.0 - x).hypot(p.1 - y) >= self.resolution,
        };
        if keep {
            self.points.push(p);
            self.last_seen = None;
        } else {
            self.last_seen = Some(p);
        }
    }
}

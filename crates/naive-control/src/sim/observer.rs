//! What the driver hands out while it integrates: one [`Sample`] per integration point, to an
//! [`Observer`]. A study's observer is [`NoObserver`], whose `ACTIVE = false` removes the
//! sampling from the compiled loop.

/// One sample of a trajectory, handed to an [`Observer`] at every integration point.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// which run of a batch (0 for a single run)
    pub lane: usize,
    /// time, s
    pub t: f64,
    /// the first two settled states: the body's `(q1, q2)` on the paper's plants (zero where
    /// a plant has fewer)
    pub body: [f64; 2],
    /// the full plant state
    pub plant: &'a [f64],
    /// the law's own states
    pub controller: &'a [f64],
    /// the ad hoc integrator's state `z`, if the loop has one (Fig. 9)
    pub integral: Option<f64>,
    /// the command `u`
    pub command: f64,
    /// the applied input `sat(u)`
    pub applied: f64,
}

/// Receives the samples of a run (trajectory recording, plots). Studies use [`NoObserver`],
/// which compiles away.
pub trait Observer {
    /// Whether the driver should produce samples at all.
    const ACTIVE: bool;
    /// One sample.
    fn record(&mut self, sample: &Sample<'_>);
}

/// An observer that records nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn record(&mut self, _sample: &Sample<'_>) {}
}

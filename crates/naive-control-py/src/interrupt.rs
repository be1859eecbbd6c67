//! Long work off the GIL, interruptible with Ctrl-C.
//!
//! Python runs its signal handlers only on the main thread, between bytecodes or when asked
//! (`PyErr_CheckSignals`). So the work runs on a thread of its own, with the GIL released,
//! while the calling thread waits for it in short slices and asks for signals between them. On
//! `KeyboardInterrupt` it raises the stop flag the work reads, waits for the work to stop (the
//! runs under way finish: a fraction of a second), and raises the exception: nothing the work
//! made is returned.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

/// How long the calling thread waits between two looks for a signal.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Raised while an interrupted call waits for its work to stop. One flag for the process:
/// Ctrl-C interrupts whatever work is running, and a law written in Python reads it too.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Whether Ctrl-C has asked the running work to stop.
pub fn interrupt_requested() -> bool {
    INTERRUPT.load(Ordering::Relaxed)
}

/// What the work reads to know it should stop ([`interrupt_requested`]).
pub struct Stop(());

impl Stop {
    /// Whether the work should stop.
    pub fn requested(&self) -> bool {
        interrupt_requested()
    }
}

/// Whether the work has ended, and the wake-up of the thread waiting for it.
#[derive(Default)]
struct Ended {
    ended: Mutex<bool>,
    wake: Condvar,
}

impl Ended {
    fn set(&self) {
        *self.ended.lock().unwrap_or_else(PoisonError::into_inner) = true;
        self.wake.notify_all();
    }

    /// Wait up to `slice` for the end; whether it has come.
    fn wait(&self, slice: Duration) -> bool {
        let ended = self.ended.lock().unwrap_or_else(PoisonError::into_inner);
        let (ended, _) = self
            .wake
            .wait_timeout_while(ended, slice, |ended| !*ended)
            .unwrap_or_else(PoisonError::into_inner);
        *ended
    }
}

/// Sets [`Ended`] when dropped: also when the work unwinds.
struct SetOnDrop<'a>(&'a Ended);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.set();
    }
}

/// Run `work` on a thread of its own with the GIL released, and return what it returns; a
/// signal's exception (`KeyboardInterrupt` for Ctrl-C) is raised instead once the work has
/// stopped. `work` should look at its [`Stop`] often (the studies do, before each group of
/// runs).
pub fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Stop) -> T + Send,
{
    let stop = Stop(());
    let ended = Ended::default();
    std::thread::scope(|scope| {
        let (stop, ended) = (&stop, &ended);
        let worker = scope.spawn(move || {
            let _end = SetOnDrop(ended);
            work(stop)
        });
        let mut signal = None;
        while !py.detach(|| ended.wait(SIGNAL_POLL)) {
            if let Err(error) = py.check_signals() {
                INTERRUPT.store(true, Ordering::Relaxed);
                signal = Some(error);
                break;
            }
        }
        let joined = py.detach(|| worker.join());
        if signal.is_some() {
            INTERRUPT.store(false, Ordering::Relaxed);
        }
        match (signal, joined) {
            (Some(error), _) => Err(error),
            (None, Ok(result)) => Ok(result),
            (None, Err(_)) => Err(PyRuntimeError::new_err(
                "naive-control: the work stopped on an internal error",
            )),
        }
    })
}

//! Progress reports to Python, and Ctrl-C, while a run is on rayon's pool.

use crate::errors::MeshError;
use pyo3::prelude::*;
use squarepack_core::Progress;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

/// Reports to a Python callable (if any) and turns Ctrl-C or a `False` answer into a stop.
pub(crate) struct PyProgress {
    pub(crate) callback: Option<Py<PyAny>>,
    pub(crate) stop: AtomicBool,
}

impl PyProgress {
    fn call(&self, args: (&str, usize, usize, usize, f64)) {
        Python::attach(|py| {
            if py.check_signals().is_err() {
                self.stop.store(true, Ordering::Relaxed);
                return;
            }
            if let Some(cb) = &self.callback {
                match cb.call1(py, args) {
                    Ok(v) => {
                        if v.bind(py).is_instance_of::<pyo3::types::PyBool>()
                            && !v.extract::<bool>(py).unwrap_or(true)
                        {
                            self.stop.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(e) => {
                        e.print(py);
                        self.stop.store(true, Ordering::Relaxed);
                    }
                }
            }
        })
    }
}

impl Progress for PyProgress {
    fn stage(&self, name: &str) {
        self.call((name, 0, 0, 0, 0.0));
    }
    fn packing(&self, iteration: usize, max_iterations: usize, cells: usize, residual: f64) {
        self.call(("packing", iteration, max_iterations, cells, residual));
    }
    fn cancelled(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// How often the waiting main thread looks for Ctrl-C while a run is on the pool.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// Run `job` on one of rayon's worker threads, with the GIL released, while this thread (the
/// caller's, Python's main thread) turns Ctrl-C into `stop`: Python delivers signals to its main
/// thread only.
///
/// On a worker, every parallel step of the run starts on an awake pool; called from outside,
/// each of the hundreds of steps of a small run would be handed over to the pool and waited
/// for, and the short stages would run as if on one thread.
pub(crate) fn in_pool<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    job: impl FnOnce() -> PyResult<T> + Send,
) -> PyResult<T> {
    py.detach(|| {
        // The job is spawned onto the pool from a scope on this thread, which stays free to
        // poll (a thread of its own per call, as before, cost a thread start each run). A panic
        // is caught in the job: the scope would rethrow it here, across the binding.
        let (done, finished) = std::sync::mpsc::channel::<PyResult<T>>();
        rayon::in_place_scope(|scope| {
            scope.spawn(move |_| {
                let result = catch_unwind(AssertUnwindSafe(job)).unwrap_or_else(|_| {
                    Err(MeshError::new_err(
                        "internal error (please report it with the case): the meshing thread stopped",
                    ))
                });
                let _ = done.send(result);
            });
            loop {
                match finished.recv_timeout(SIGNAL_POLL) {
                    Ok(result) => return result,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if Python::attach(|py| py.check_signals().is_err()) {
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(MeshError::new_err(
                            "internal error (please report it with the case): the meshing thread stopped",
                        ))
                    }
                }
            }
        })
    })
}

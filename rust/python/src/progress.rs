//! A Python progress callback polled from Rust work running with the interpreter detached.

use pyo3::call::PyCallArgs;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

/// Polls Ctrl-C and an optional Python callback between units of detached work (steps,
/// continuation points). Both need the interpreter, which is attached only for the poll.
/// The callback returning None or a true value goes on; False stops (an interruption, as
/// Ctrl-C is). A KeyboardInterrupt, from the signal check or raised by the callback, is an
/// interruption wherever it lands; any other exception stops and is re-raised by
/// [`Poll::finish`]. Once stopped, every later poll says stop without calling Python.
pub(crate) struct Poll {
    callback: Option<Py<PyAny>>,
    interrupted: bool,
    error: Option<PyErr>,
}

impl Poll {
    pub(crate) fn new(callback: Option<Py<PyAny>>) -> Self {
        Self {
            callback,
            interrupted: false,
            error: None,
        }
    }

    /// True to go on. `args` are the callback's arguments (not built without a callback).
    pub(crate) fn go<A>(&mut self, args: impl FnOnce() -> A) -> bool
    where
        A: for<'py> PyCallArgs<'py>,
    {
        if self.stopped() {
            return false;
        }
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                self.stop(py, e);
                return false;
            }
            let Some(f) = &self.callback else { return true };
            match f
                .call1(py, args())
                .and_then(|r| Ok(r.is_none(py) || r.is_truthy(py)?))
            {
                Ok(go) => {
                    self.interrupted |= !go;
                    go
                }
                Err(e) => {
                    self.stop(py, e);
                    false
                }
            }
        })
    }

    /// Ctrl-C alone (no callback): true to go on.
    pub(crate) fn signals(&mut self) -> bool {
        self.go(|| ())
    }

    /// Record why the work stops: a KeyboardInterrupt is an interruption, anything else an error.
    pub(crate) fn stop(&mut self, py: Python<'_>, e: PyErr) {
        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            self.interrupted = true;
        } else if self.error.is_none() {
            self.error = Some(e);
        }
    }

    /// Whether the work was told to stop (an interruption or an error).
    pub(crate) fn stopped(&self) -> bool {
        self.interrupted || self.error.is_some()
    }

    /// Whether the work was interrupted (Ctrl-C or the callback's False); the callback's
    /// exception, if it raised one.
    pub(crate) fn finish(self) -> PyResult<bool> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self.interrupted),
        }
    }

    /// For work without a partial result: the error, or KeyboardInterrupt when interrupted.
    pub(crate) fn finish_or_raise(self) -> PyResult<()> {
        if self.finish()? {
            return Err(PyKeyboardInterrupt::new_err("interrupted"));
        }
        Ok(())
    }
}

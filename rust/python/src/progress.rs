//! A Python progress callback polled from Rust work running with the interpreter detached.

use pyo3::call::PyCallArgs;
use pyo3::prelude::*;

/// Polls Ctrl-C and an optional Python callback between units of detached work (steps,
/// continuation points). Both need the interpreter, which is attached only for the poll.
/// The callback returning None or a true value goes on; False stops (an interruption, as
/// Ctrl-C is); an exception stops and is re-raised by [`Poll::finish`].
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
        Python::attach(|py| {
            if py.check_signals().is_err() {
                self.interrupted = true;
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
                    self.error = Some(e);
                    false
                }
            }
        })
    }

    /// Whether the work was interrupted (Ctrl-C or the callback's False); the callback's
    /// exception, if it raised one.
    pub(crate) fn finish(self) -> PyResult<bool> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self.interrupted),
        }
    }
}

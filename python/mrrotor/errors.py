"""The errors mrrotor raises, with structured fields.

Every error is a :class:`MrrotorError`; invalid input is also a ``ValueError`` and a failed
computation a ``RuntimeError``, so generic handlers keep working::

    MrrotorError
    ├── ModelError (ValueError)              field, value, reason
    │   └── RossImportError                  a ROSS model file (mrrotor.model.ross)
    ├── StateError (ValueError)              bearing, x, y, vx, vy, reason, index
    │   └── ContactError                     + eccentricity_ratio
    ├── ConvergenceError (RuntimeError)      solver, reason, iterations, residual, parameter,
    │   │                                    period, state
    │   └── ShootingError                    solver "shooting": a periodic orbit
    ├── SimulationError (RuntimeError)       time, kind, reason, bearing, bearing_index, state,
    │   │                                    eccentricity_ratio, result (the response so far)
    │   ├── SimulationContactError           also a ContactError: the journal reached the wall
    │   ├── NewtonConvergenceError           also a ConvergenceError (solver "time_step"): no
    │   │                                    convergence after halvings
    │   ├── DivergenceError                  the response diverged or became non-finite
    │   └── InvalidStateError                also a StateError: a bearing rejected the state
    └── InternalError (RuntimeError)         reason: a broken invariant, never the input

``ConvergenceError.solver`` names the iterative solver that failed: "equilibrium",
"shooting", "continuation_start", "continuation_corrector", "branch_switch", "normal_form",
"eigen", "spectrum", "floquet", "reynolds_film", "force_table" (the core's ``Solver``),
"time_step" for the Newton iteration of a time step, or "bearing_equilibrium" for a single
bearing's film equilibrium under a load (which also has ``load`` and ``eccentricity_ratio``).
``iterations``, ``residual`` (in the solver's scaling), ``parameter`` (the continuation
parameter or the speed, rad/s), ``period`` (s) and ``state`` (the last iterate) are ``None``
where the solver does not know them.

The fields are plain attributes (``err.time``, ``err.bearing``, ...), ``None`` where they do not
apply. Every error pickles and unpickles with its message and fields, so that a failed point of
a sweep can travel back from a worker process. The compiled core raises these classes (it imports
this module), so they are the one definition.

:class:`ModelWarning` is the warning of a valid but implausible model (units slips, a short
bearing outside L/D <= 0.5, a coupling offset larger than a clearance); :class:`CacheWarning`
says that the force-table cache folder cannot be written (once per folder and process).
"""

from __future__ import annotations

from typing import Any, ClassVar


class MrrotorError(Exception):
    """Base of every mrrotor error. Keyword fields become attributes (see :attr:`fields`)."""

    _field_names: ClassVar[tuple[str, ...]] = ()

    def __init__(self, message: str = "", **fields: Any):
        super().__init__(message)
        for name in self._all_field_names():
            setattr(self, name, None)
        for name, value in fields.items():
            setattr(self, name, value)

    @classmethod
    def _all_field_names(cls) -> tuple[str, ...]:
        names: list[str] = []
        for klass in reversed(cls.__mro__):
            for n in klass.__dict__.get("_field_names", ()):
                if n not in names:
                    names.append(n)
        return tuple(names)

    @property
    def message(self) -> str:
        return str(self.args[0]) if self.args else ""

    @property
    def fields(self) -> dict[str, Any]:
        """The structured fields of this error (name -> value)."""
        return {n: getattr(self, n, None) for n in self._all_field_names()}

    def __reduce__(self):
        # (class, (message,), attributes): unpickling restores the fields and anything added later
        return (type(self), (self.message,), dict(self.__dict__))


class ModelError(MrrotorError, ValueError):
    """An invalid model parameter or option: ``field`` names it, ``value`` shows it."""

    _field_names: ClassVar[tuple[str, ...]] = ("field", "value", "reason")
    field: str | None
    value: str | None
    reason: str | None


class StateError(MrrotorError, ValueError):
    """A bearing was asked for a force at an inadmissible journal state (m, m/s); ``index`` is
    the flat index of that state in an array evaluation."""

    _field_names: ClassVar[tuple[str, ...]] = ("bearing", "x", "y", "vx", "vy", "reason", "index")
    bearing: str | None
    x: float | None
    y: float | None
    vx: float | None
    vy: float | None
    reason: str | None
    index: int | None


class ContactError(StateError):
    """The journal reached the bearing wall (eccentricity ratio >= 1)."""

    _field_names: ClassVar[tuple[str, ...]] = ("eccentricity_ratio",)
    eccentricity_ratio: float | None


class ConvergenceError(MrrotorError, RuntimeError):
    """An iterative solver (static equilibrium, a periodic orbit, a continuation's corrector,
    ...) did not converge: ``solver`` names it, ``reason`` says why; ``iterations``,
    ``residual``, ``parameter``, ``period`` and ``state`` (the last iterate) where known."""

    _field_names: ClassVar[tuple[str, ...]] = (
        "solver",
        "reason",
        "iterations",
        "residual",
        "parameter",
        "period",
        "state",
    )
    solver: str | None
    reason: str | None
    iterations: int | None
    residual: float | None
    parameter: float | None
    period: float | None
    state: Any


class ShootingError(ConvergenceError):
    """Shooting for a periodic orbit did not converge: ``residual`` is the last scaled residual
    (over the smallest clearance), ``state`` and ``period`` (s) the last iterate, ``iterations``
    the Newton updates made."""


class SimulationError(MrrotorError, RuntimeError):
    """A time integration failed at ``time`` (s). ``result`` (alias ``partial``) holds the
    response computed up to the failure; ``bearing`` (name), ``bearing_index`` (among the
    nonlinear bearings, in model order), ``state`` (x, y, vx, vy of that journal, m and m/s) and
    ``eccentricity_ratio`` say where, when a bearing is involved. ``kind`` is one of "contact",
    "convergence", "divergence", "invalid_state", "other"."""

    _field_names: ClassVar[tuple[str, ...]] = (
        "time",
        "kind",
        "reason",
        "bearing",
        "bearing_index",
        "state",
        "eccentricity_ratio",
    )
    time: float | None
    kind: str | None
    reason: str | None
    bearing: str | None
    bearing_index: int | None
    state: Any
    eccentricity_ratio: float | None

    @property
    def result(self):
        return self.__dict__.get("_result")

    @result.setter
    def result(self, value):
        self.__dict__["_result"] = value

    partial = result


class SimulationContactError(SimulationError, ContactError):
    """The journal reached the bearing wall during a time integration."""


class NewtonConvergenceError(SimulationError, ConvergenceError):
    """The Newton iteration of a time step did not converge, even after step halvings."""


class DivergenceError(SimulationError):
    """The response diverged (beyond the divergence limit) or became non-finite."""


class InvalidStateError(SimulationError, StateError):
    """A bearing rejected the journal state reached during a time integration."""


class InternalError(MrrotorError, RuntimeError):
    """A broken invariant inside mrrotor (a bug, never the input): please report it."""

    _field_names: ClassVar[tuple[str, ...]] = ("reason",)
    reason: str | None


class ModelWarning(UserWarning):
    """A valid model outside the range where a physical approximation holds well, or with
    values far from any real rotor (probably a units slip)."""


class CacheWarning(UserWarning):
    """The force-table cache folder (``$MRROTOR_CACHE_DIR``, else ``$XDG_CACHE_HOME/mrrotor``,
    else ``~/.cache/mrrotor``) cannot be written: the finite-bearing tables are kept in memory
    for the process and rebuilt by every new process (seconds per bearing geometry). Issued once
    per folder and process; the results are the same."""


__all__ = [
    "CacheWarning",
    "ContactError",
    "ConvergenceError",
    "ShootingError",
    "DivergenceError",
    "InternalError",
    "InvalidStateError",
    "ModelError",
    "ModelWarning",
    "MrrotorError",
    "NewtonConvergenceError",
    "SimulationContactError",
    "SimulationError",
    "StateError",
]

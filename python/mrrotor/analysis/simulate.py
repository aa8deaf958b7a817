"""Nonlinear time response of a rotor (Newmark average acceleration with Newton iterations on the
bearing DOFs, in the Rust core)."""

from __future__ import annotations

import numbers
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from .. import _core
from .._extras import prepare_results
from ..errors import ModelError
from ..model.rotor import node_index
from ..provenance import provenance

MAX_DECIMATION = 10**9
"""Most steps between two recorded samples (a run has at most 1e9 steps)."""
MAX_HALVINGS = 20
"""Most local step halvings of a failed step (dt / 2^20), as the core allows."""


MAX_TABLE = 1_000_000
"""Most points of a speed or current table."""
_SCHEME_OPTIONS = ("dt", "tolerance", "max_halvings", "rho_inf")
_STATS = ("steps", "substeps", "newton_evaluations", "max_evaluations", "factorizations")
"""The fields of a run's :class:`mrrotor._core.StepStats`, stored as ``stats_<name>`` attrs."""
"""The options of :func:`simulate` its results' provenance attributes name."""


def _numbers(obj) -> None:
    """The fields of a profile or schedule are numbers (a bool or a string is refused), a table
    a 1-D list of them; the core checks their ranges."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, tuple | list | np.ndarray):
            bounds.values(f.name, v, MAX_TABLE)
        else:
            bounds.number(f.name, v)


def _tagged(kind: str, obj) -> dict:
    """The core's form of a profile or schedule of numbers: its ``kind`` and its fields."""
    return {"kind": kind, **{f.name: getattr(obj, f.name) for f in fields(obj)}}


@dataclass(frozen=True)
class Ramp:
    """Linear speed ramp (run-up or run-down): ``start_speed`` until ``start_time``, then linear
    to ``end_speed`` at ``end_time``, constant after (rad/s, s). Checked by the core when built."""

    start_speed: float
    end_speed: float
    start_time: float = 0.0
    end_time: float = 1.0

    def __post_init__(self):
        _numbers(self)
        _core.validate("profile", self._core_dict())

    def _core_dict(self) -> dict:
        return _tagged("ramp", self)

    def speed_at(self, t):
        s = np.clip((np.asarray(t) - self.start_time) / (self.end_time - self.start_time), 0, 1)
        return self.start_speed + s * (self.end_speed - self.start_speed)


@dataclass(frozen=True)
class Tabulated:
    """Piecewise-linear speed profile through (``times`` s, ``speeds`` rad/s), constant outside;
    times strictly increasing. Checked by the core when built."""

    times: tuple
    speeds: tuple

    def __post_init__(self):
        _numbers(self)
        _core.validate("profile", self._core_dict())

    def _core_dict(self) -> dict:
        as_list = lambda v: np.asarray(v).tolist() if isinstance(v, np.ndarray) else list(v)  # noqa: E731
        return {"kind": "tabulated", "times": as_list(self.times), "speeds": as_list(self.speeds)}

    def speed_at(self, t):
        return np.interp(t, self.times, self.speeds)


# -- coil-current schedules ----------------------------------------------------------------------
class _Current:
    """Base of the current schedules: checked by the core when built."""

    def __post_init__(self):
        _numbers(self)
        _core.validate("current", self._core_dict())


@dataclass(frozen=True)
class CurrentStep(_Current):
    """Coil current ``before`` until ``time``, ``after`` from ``time`` on (A, A, s): a coil
    switched on or off during a run."""

    before: float
    after: float
    time: float

    def _core_dict(self) -> dict:
        return _tagged("step", self)

    def current_at(self, t, speed=0.0):
        """Current (A) at time ``t`` (s)."""
        return np.where(np.asarray(t) < self.time, self.before, self.after) + 0.0 * np.asarray(
            speed
        )


@dataclass(frozen=True)
class CurrentRamp(_Current):
    """Current ``start_current`` until ``start_time``, linear to ``end_current`` at
    ``end_time``, constant after (A, s)."""

    start_current: float
    end_current: float
    start_time: float = 0.0
    end_time: float = 1.0

    def _core_dict(self) -> dict:
        return _tagged("ramp", self)

    def current_at(self, t, speed=0.0):
        s = np.clip((np.asarray(t) - self.start_time) / (self.end_time - self.start_time), 0, 1)
        return (
            self.start_current
            + s * (self.end_current - self.start_current)
            + 0.0 * np.asarray(speed)
        )


def _as_list(v) -> list:
    return [float(x) for x in np.asarray(v, dtype=float).ravel()]


@dataclass(frozen=True)
class CurrentTable(_Current):
    """Piecewise-linear current through (``times`` s, ``currents`` A), constant outside."""

    times: tuple
    currents: tuple

    def _core_dict(self) -> dict:
        return {"kind": "table", "times": _as_list(self.times), "currents": _as_list(self.currents)}

    def current_at(self, t, speed=0.0):
        return np.interp(t, self.times, self.currents) + 0.0 * np.asarray(speed)


@dataclass(frozen=True)
class CurrentBySpeed(_Current):
    """Current as a piecewise-linear function of the shaft speed through (``speeds`` rad/s,
    ``currents`` A), constant outside: a speed-controlled coil (e.g. on only while a critical
    speed is passed)."""

    speeds: tuple
    currents: tuple

    def _core_dict(self) -> dict:
        return {
            "kind": "speed_table",
            "speeds": _as_list(self.speeds),
            "currents": _as_list(self.currents),
        }

    def current_at(self, t, speed=0.0):
        return np.interp(speed, self.speeds, self.currents) + 0.0 * np.asarray(t)


CurrentSchedule = CurrentStep | CurrentRamp | CurrentTable | CurrentBySpeed

#: points of the speed table a callable of speed is tabulated on
CALLABLE_POINTS = 513


def _is_mr(bearing) -> bool:
    """A bearing whose coil current is an input (MR bearing, MR damper, finite MR film)."""
    from ..model.bearings import FiniteBearing, MRBearing, SqueezeFilmDamper

    return isinstance(bearing, MRBearing) or (
        isinstance(bearing, SqueezeFilmDamper | FiniteBearing) and bearing.mr is not None
    )


def _speed_range(speed) -> tuple[float, float]:
    if isinstance(speed, Ramp):
        return min(speed.start_speed, speed.end_speed), max(speed.start_speed, speed.end_speed)
    if isinstance(speed, Tabulated):
        return float(np.min(speed.speeds)), float(np.max(speed.speeds))
    return float(speed), float(speed)


def _schedule(value, speed, field: str):
    """One current: a number, a schedule or a callable of speed (tabulated over the run's
    speed range), as a schedule object."""
    if isinstance(value, _Current):
        return value
    if callable(value):
        lo, hi = _speed_range(speed)
        ws = np.linspace(lo, hi, CALLABLE_POINTS) if hi > lo else np.array([lo])
        try:
            cs = np.array([float(value(w)) for w in ws])
        except Exception as e:
            reason = f"the current callable failed at a speed of the run: {e}"
            raise ModelError(f"{field}: {reason}", field=field, reason=reason) from e
        if not np.all(np.isfinite(cs)):
            w = ws[~np.isfinite(cs)][0]
            reason = f"the current callable is not finite at {w:.6g} rad/s"
            raise ModelError(f"{field}: {reason}", field=field, reason=reason)
        return CurrentBySpeed(speeds=tuple(ws), currents=tuple(cs))
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise bounds.bad(field, value, "expected a number (A), a current schedule or a callable")
    c = bounds.number(field, value, "A")
    return CurrentTable(times=(0.0,), currents=(c,))


def current_schedules(rotor, currents, speed=0.0) -> dict:
    """``{model bearing index: schedule}`` of the ``currents`` argument of :func:`simulate`:
    one value for every MR device, or a dict ``{bearing index: value}``; a value is a number
    (A), a schedule (:class:`CurrentStep`, :class:`CurrentRamp`, :class:`CurrentTable`,
    :class:`CurrentBySpeed`) or a callable of the speed (rad/s) returning A, tabulated over the
    run's speed range."""
    mr_devices = [i for i, b in enumerate(rotor.bearings) if _is_mr(b)]
    if isinstance(currents, dict):
        out = {}
        for k, v in currents.items():
            field = f"currents[{k!r}]"
            if isinstance(k, bool) or not (isinstance(k, int) and 0 <= k < len(rotor.bearings)):
                reason = f"not a bearing index of this rotor (0..{len(rotor.bearings) - 1})"
                raise ModelError(f"{field}: {reason}", field=field, value=repr(k), reason=reason)
            if k not in mr_devices:
                reason = f"bearings[{k}] has no coil (MR bearings, dampers and films have one)"
                raise ModelError(f"{field}: {reason}", field=field, value=repr(k), reason=reason)
            out[k] = _schedule(v, speed, field)
        return out
    if not mr_devices:
        reason = "the rotor has no MR bearing or MR damper"
        raise ModelError(f"currents: {reason}", field="currents", reason=reason)
    sched = _schedule(currents, speed, "currents")
    return dict.fromkeys(mr_devices, sched)


def with_current(rotor, current, bearings=None):
    """A copy of ``rotor`` whose MR devices (or those of the model indices ``bearings``) have
    the nominal coil current ``current`` (A): for the static equilibrium, modes and Campbell
    diagrams at a current, or for sweeps at a fixed current per point."""
    current = bounds.number("current", current, "A")
    new = rotor.model_copy(deep=True)
    if bearings is None:
        idx = [i for i, b in enumerate(new.bearings) if _is_mr(b)]
        if not idx:
            raise bounds.bad("rotor", bounds.Shown("<Rotor>"), "has no MR bearing or MR damper")
    else:
        if not isinstance(bearings, list | tuple | range | np.ndarray):
            raise bounds.bad("bearings", bearings, "expected a list of bearing indices")
        last = len(new.bearings) - 1
        chosen = bounds.items("bearings", bearings, "a list of bearing indices")
        idx = [bounds.whole(f"bearings[{k}]", i, 0, last) for k, i in enumerate(chosen)]
    for i in idx:
        b = new.bearings[i]
        if not _is_mr(b):
            reason = f"bearings[{i}] has no coil"
            raise ModelError(f"bearings: {reason}", field="bearings", value=repr(i), reason=reason)
        if hasattr(b, "mr") and b.mr is not None:
            b.mr.current = current
        else:
            b.current = current
    return type(new).model_validate(new.model_dump())


def _profile(speed) -> dict:
    """The speed profile as the core reads it."""
    if isinstance(speed, Ramp | Tabulated):
        top = float(np.max(np.abs(_speed_range(speed))))
        bounds.speed("speed", top)  # the largest speed of the profile
        return speed._core_dict()
    if isinstance(speed, np.ndarray) and speed.ndim == 0:
        speed = speed.item()
    if not isinstance(speed, numbers.Real) or isinstance(speed, bool | np.bool_):
        raise bounds.bad("speed", speed, "expected a number (rad/s), a Ramp or a Tabulated profile")
    return {"kind": "constant", "speed": bounds.speed("speed", speed)}


def _speed0(speed) -> float:
    return float(speed.speed_at(0.0)) if isinstance(speed, Ramp | Tabulated) else float(speed)


def _initial_state(rotor, initial, speed0: float, n_dof: int):
    """(time, shaft angle, q, v) or None for rest."""
    if initial is None:
        return None
    if isinstance(initial, str):
        if initial != "equilibrium":
            raise ModelError(
                f"initial = {initial!r}: expected None, 'equilibrium' or a result",
                field="initial",
                value=repr(initial),
                reason="expected None, 'equilibrium' or a result",
            )
        from ..linear import _equilibrium_state

        q, _ = _equilibrium_state(rotor, speed0)
        return 0.0, 0.0, np.asarray(q, dtype=float), np.zeros(n_dof)
    if isinstance(initial, xr.Dataset):
        if "final_q" not in initial:
            raise ModelError(
                "initial: this dataset holds no final state (final_q)", field="initial"
            )
        q = np.asarray(initial["final_q"].values, dtype=float)
        v = np.asarray(initial["final_v"].values, dtype=float)
        if q.shape != (n_dof,):
            raise ModelError(
                f"initial: final state has {q.shape[0]} DOFs, this rotor has {n_dof}",
                field="initial",
            )
        phi = float(initial.attrs.get("final_phi", np.nan))
        if not np.isfinite(phi):
            raise ModelError(
                "initial: this dataset holds no final shaft angle (final_phi)", field="initial"
            )
        return float(initial.attrs["final_time"]), phi, q, v
    raise ModelError(
        f"initial = {type(initial).__name__}: expected None, 'equilibrium' or a result",
        field="initial",
    )


class _Bar:
    """A progress bar opened at the first progress report, so that a run refused before its
    first step (a bad option) prints nothing but its error."""

    def __init__(self, t0: float, t_end: float):
        self.t, self.total = t0, t_end - t0
        self.bar: Any = None  # a tqdm bar

    def __call__(self, t: float) -> bool:
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(
                total=self.total, unit="s", unit_scale=True, desc="simulate", leave=False
            )
        self.bar.update(t - self.t)
        self.t = t
        return True

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _progress_bar(progress, t0: float, t_end: float):
    if not progress:
        return None, None
    bar = _Bar(t0, t_end)
    return bar, bar


def simulate(
    rotor,
    speed,
    duration: float,
    dt: float,
    initial=None,
    *,
    nodes=None,
    decimation: int = 1,
    velocities: bool = False,
    bearing_forces: bool = False,
    tolerance: float = 1e-10,
    max_halvings: int = 6,
    rho_inf: float = 1.0,
    progress: bool = False,
    callback=None,
    currents=None,
) -> xr.Dataset:
    """Integrate the nonlinear equations of motion over ``duration`` (s) with step ``dt`` (s).

    ``speed``: a number (rad/s), :class:`Ramp` or :class:`Tabulated`. ``initial``: None (every
    node at rest on the bearing centres), ``"equilibrium"`` (the static equilibrium at the
    initial speed) or an earlier result (continue from its last state: time and shaft angle
    continue, so the unbalance and misalignment phases carry over at any speed; the speed
    profile's times count from the start of this run). ``nodes``: the nodes to record (integers;
    default all); ``decimation``: keep every k-th step (at most the number of steps).
    ``tolerance``: Newton increment tolerance relative to the bearing clearance, in (0, 1);
    ``max_halvings`` (<= 20): local step halvings before a step fails. ``rho_inf`` in [0, 1]:
    the spectral radius at infinite step of the generalized-alpha (Chung-Hulbert) method; 1
    (the default) is Newmark's average acceleration, without numerical dissipation; 0.8-0.9
    damps the modes far above 1/dt (a stiff film next to a near-massless node that rings from
    step to step after a sudden speed change) and keeps second-order accuracy. At least 8 steps per
    revolution, at most 1e9 steps and a record of at most 4 GB per run. ``callback(t)`` is
    called every 2000 steps (returning False stops the run as Ctrl-C does, a KeyboardInterrupt
    in it too; any other exception it raises propagates).
    ``currents``: coil currents of the MR devices over the run (see :func:`current_schedules`:
    a number, a schedule or a callable of speed for every MR device, or a dict by bearing index;
    default: each device's own ``current``); with ``initial="equilibrium"`` the equilibrium is
    found at the currents of time 0. The scheduled currents are in ``coil_current`` (A) over
    (time, bearing).

    Returns an ``xarray.Dataset`` with ``x``, ``y`` (m) over (time, node), the speed (rad/s) and
    shaft angle (rad) as coordinates, and the final state for continuation; with contact rings,
    their state over (time, ring) (``contact_penetration`` and, with ``velocities``, the
    contact forces: see :func:`mrrotor.analysis.contact.add_contact_state`). A failed run raises
    a :class:`mrrotor.SimulationError` subclass whose ``result`` holds the response computed so
    far (an error before the first step, e.g. a model error, raises without one); Ctrl-C stops
    the run and returns what was computed (``attrs["interrupted"] = True``).
    """
    core = rotor._core()  # validates the model
    n_dof = core.n_dof
    profile = _profile(speed)
    options = {
        "duration": bounds.positive("duration", duration, "s"),
        "dt": bounds.positive("dt", dt, "s"),
        "nodes": None if nodes is None else _recorded_nodes(nodes),
        "decimation": bounds.whole("decimation", decimation, 1, MAX_DECIMATION),
        "velocities": bounds.flag("velocities", velocities),
        "bearing_forces": bounds.flag("bearing_forces", bearing_forces),
        "tolerance": bounds.number(
            "tolerance", tolerance, low=0.0, high=1.0, low_open=True, high_open=True
        ),
        "max_halvings": bounds.whole("max_halvings", max_halvings, 0, MAX_HALVINGS),
        "rho_inf": bounds.number("rho_inf", rho_inf, low=0.0, high=1.0),
    }
    progress = bounds.flag("progress", progress)
    if callback is not None and not callable(callback):
        raise bounds.bad("callback", callback, "expected a callable of the time (s), or None")
    schedules = None if currents is None else current_schedules(rotor, currents, speed)
    core_currents = None
    if schedules:
        laws = rotor._law_indices
        core_currents = [schedules[i]._core_dict() if i in schedules else None for i in laws]
    init = None
    if initial is not None:
        _core.validate("profile", profile)
        eq_rotor = rotor
        if schedules and isinstance(initial, str):
            w0 = _speed0(speed)
            eq_rotor = rotor
            for i, s in schedules.items():
                eq_rotor = with_current(eq_rotor, float(s.current_at(0.0, w0)), [i])
        init = _initial_state(eq_rotor, initial, _speed0(speed), n_dof)
    t0 = 0.0 if init is None else init[0]
    bar, cb = _progress_bar(progress, t0, t0 + float(duration) if np.isfinite(duration) else t0)
    if callback is not None:
        user, bar_cb = callback, cb

        def cb(t: float) -> bool:
            go = user(t)
            if bar_cb is not None:
                bar_cb(t)
            return go is None or bool(go)

    prepare_results()
    try:
        out = core.simulate(profile, options, init, cb, core_currents)
    finally:
        if bar is not None:
            bar.close()
    ds = _to_dataset(rotor, core, out, speed)
    ds.attrs.update(provenance(rotor, **{k: options[k] for k in _SCHEME_OPTIONS}))
    if schedules:
        t, w = ds.time.values, ds.speed.values
        idx = sorted(schedules)
        cur = np.stack([np.asarray(schedules[i].current_at(t, w), dtype=float) for i in idx], 1)
        ds["coil_current"] = (("time", "mr_device"), cur, {"units": "A"})
        ds = ds.assign_coords(mr_device=idx)
        ds.attrs["currents"] = repr({i: schedules[i] for i in idx})
    err = out.error
    if err is not None:
        err.result = ds  # the response computed up to the failure
        raise err
    ds.attrs["interrupted"] = bool(out.interrupted)
    return ds


def _recorded_nodes(nodes) -> list[int]:
    """The ``nodes`` option of :func:`simulate`: one node or a non-empty list of them (the core
    checks that they exist)."""
    items = bounds.items("nodes", nodes)
    if not items:
        raise bounds.bad("nodes", nodes, "need at least one node (None: every node)")
    return [node_index(n, f"nodes[{i}]") for i, n in enumerate(items)]


def _to_dataset(rotor, core, out: _core.Run, speed) -> xr.Dataset:
    q = np.asarray(out.q)
    nodes = list(out.nodes)
    col = {d: j for j, d in enumerate(out.dofs)}
    nd = core.node_dof
    ix = [col[nd[n]] for n in nodes]
    iy = [col[nd[n] + 1] for n in nodes]
    z = np.asarray(core.node_positions)[nodes]
    data: dict[str, Any] = {
        "x": (("time", "node"), q[:, ix], {"units": "m", "long_name": "horizontal displacement"}),
        "y": (("time", "node"), q[:, iy], {"units": "m", "long_name": "vertical displacement"}),
    }
    if out.v is not None:
        v = np.asarray(out.v)
        data["vx"] = (("time", "node"), v[:, ix], {"units": "m/s"})
        data["vy"] = (("time", "node"), v[:, iy], {"units": "m/s"})
    if out.bearing_forces is not None:
        f = np.asarray(out.bearing_forces)
        data["bearing_fx"] = (("time", "bearing"), f[:, 0::2], {"units": "N"})
        data["bearing_fy"] = (("time", "bearing"), f[:, 1::2], {"units": "N"})
    data["final_q"] = ("dof", np.asarray(out.final_q))
    data["final_v"] = ("dof", np.asarray(out.final_v))
    coords: dict[str, Any] = {
        "time": ("time", np.asarray(out.time), {"units": "s"}),
        "node": nodes,
        "z": ("node", z, {"units": "m"}),
        "speed": ("time", np.asarray(out.speed), {"units": "rad/s"}),
        "phi": ("time", np.asarray(out.phi), {"units": "rad", "long_name": "shaft angle"}),
    }
    if out.bearing_forces is not None:
        coords["bearing_node"] = ("bearing", [b.node for b in rotor.nonlinear_bearings])
    stats = out.stats
    attrs: dict[str, Any] = {
        "final_time": float(out.final_time),
        "final_phi": float(out.final_phi),
        "model": rotor._core_json(),
        "speed_profile": repr(speed),
        **{f"stats_{k}": int(getattr(stats, k)) for k in _STATS},
    }
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    if any(b.kind == "contact" for b in rotor.bearings):
        from .contact import add_contact_state

        ds = add_contact_state(ds, rotor)
    return ds

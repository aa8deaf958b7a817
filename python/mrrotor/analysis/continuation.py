"""Periodic orbits, the stability of the static equilibrium, and continuation of equilibria and
periodic orbits with their bifurcation points (SI units: m, s, rad/s).

* :func:`periodic_orbit`: one periodic orbit by shooting on the integrator's period map, with its
  Floquet multipliers (forced orbits of unbalance or misalignment, or free whirl limit cycles).
* :func:`linear_stability`: the eigenvalues of the rotor linearized at its static equilibrium.
* :func:`continuation`: branches of equilibria and periodic orbits over the speed or any model
  parameter (pseudo-arclength), stable and unstable, with folds, period doublings,
  Neimark-Sacker and Hopf points located and new branches started at period doublings and Hopf
  points. See docs/continuation.md for the method.
"""

from __future__ import annotations

import json
import sys
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from .. import _core
from .._extras import prepare_results
from ..errors import ModelError, ModelWarning
from ..provenance import carried, provenance
from .params import get_parameter, with_parameter

__all__ = [
    "ContinuationResult",
    "CriticalMode",
    "LinearStability",
    "PeriodicOrbit",
    "SpecialPoint",
    "UnresolvedPoint",
    "continuation",
    "linear_stability",
    "periodic_orbit",
]

MAX_POINTS = 100_000
MAX_BRANCHES = 100
MAX_STEPS_PER_REV = 1 << 16
MAX_SHOOTING_ITER = 1000
"""Most Newton updates of a shooting (as the core allows)."""
MAX_PERIOD_STEPS = 1 << 20
"""Most integration steps of one period (period x steps_per_rev), as the core allows."""
TOL_RANGE = (1e-14, 1e-6)
"""Range of the scaled residual tolerance of a corrected point (``tol``; 1e-6 of the clearance
and looser accepts predicted points uncorrected, below 1e-14 the rounding of the residual is
never met); the core checks the same."""
REFINE_RTOL_RANGE = (1e-14, 1e-3)
"""Range of the relative accuracy of a located special point (``refine_rtol``)."""


def _bad(field_name: str, value, reason: str) -> ModelError:
    return ModelError(
        f"{field_name} = {value!r}: {reason}", field=field_name, value=repr(value), reason=reason
    )


def _number(name: str, value, *, positive: bool = False, nonzero: bool = False) -> float:
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise _bad(name, value, "must be a number")
    try:
        v = float(value)
    except OverflowError:  # an int beyond the floats
        v = float("inf")
    except (TypeError, ValueError):
        raise _bad(name, value, "must be a number") from None
    if not np.isfinite(v) or (positive and v <= 0) or (nonzero and v == 0):
        need = "finite and > 0" if positive else "finite and nonzero" if nonzero else "finite"
        raise _bad(name, value, f"must be {need}")
    return v


def _nodes(rotor, node) -> list[int]:
    return bounds.nodes(rotor, node, "node")


def _forced(rotor) -> bool:
    """Unbalance or coupling misalignment: the steady motions are forced orbits."""
    if any(d.unbalance != 0 for d in rotor.disks):
        return True
    return any(c.radial_offset != 0 or c.angular_offset != 0 for c in rotor.couplings)


def _initial(initial, size: int | None):
    """(state, period) of an ``initial`` option: None, a :class:`PeriodicOrbit`, a state or
    (state, period_s); a state of finite numbers (``size`` of them, if given)."""
    if initial is None:
        return None, None
    if isinstance(initial, PeriodicOrbit):
        return np.asarray(initial.x0, float), initial.period
    period = None
    if isinstance(initial, tuple) and len(initial) == 2 and np.ndim(initial[1]) == 0:
        initial, period = initial
        period = bounds.number("initial[1]", period, "s", low=0.0, low_open=True)
    state = bounds.values("initial", initial, 10**7)
    if size is not None and state.size != size:
        raise _bad(
            "initial",
            bounds.Shown(f"<{state.size} values>"),
            f"a state (q, v) of this rotor has {size} values",
        )
    return state, period


# -- periodic orbits -----------------------------------------------------------------------


@dataclass
class PeriodicOrbit:
    """A periodic orbit at ``speed`` (rad/s): its period (s), the map state ``x0`` = (q, v) at
    t = 0 with the shaft at angle 0, the nontrivial Floquet multipliers by decreasing modulus,
    stability, the critical multiplier (``critical``: kind "fold" / "period_doubling" /
    "neimark_sacker", value, modulus, angle in rad), the monodromy matrix and ``orbit``, an
    ``xarray.Dataset`` of x, y (m) of the chosen nodes over one period (``time`` in s).

    Modes the time step does not resolve (fewer than ``min_steps_per_cycle`` steps per cycle of
    their own: a stiff shaft, a light journal on its film) have multipliers near the unit circle
    that carry no physics: ``resolved`` marks the others, and only they decide ``stable``,
    ``unstable`` and ``critical`` (see docs/continuation.md)."""

    speed: float
    period: float
    autonomous: bool
    x0: np.ndarray
    multipliers: np.ndarray
    trivial: complex | None
    stable: bool
    unstable: int
    critical: dict | None
    monodromy: np.ndarray
    orbit: xr.Dataset
    residual: float
    iterations: int
    resolved: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    """per multiplier: the time step resolves its mode (the verdict uses only these)"""
    mode_frequency: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """per multiplier: the frequency of its mode, rad/s"""
    unresolved_unstable: int = 0
    """multipliers of unresolved modes outside the unit circle (not in the verdict)"""


def _orbit_dataset(rotor, out: _core.Orbit, nodes: list[int], speed: float) -> xr.Dataset:
    states = out.states
    dx = [rotor.dof(n, "x") for n in nodes]
    dy = [rotor.dof(n, "y") for n in nodes]
    n = rotor.n_dof
    return xr.Dataset(
        {
            "x": (("time", "node"), states[:, dx], {"units": "m"}),
            "y": (("time", "node"), states[:, dy], {"units": "m"}),
            "vx": (("time", "node"), states[:, [n + d for d in dx]], {"units": "m/s"}),
            "vy": (("time", "node"), states[:, [n + d for d in dy]], {"units": "m/s"}),
        },
        coords={"time": ("time", out.time, {"units": "s"}), "node": nodes},
        attrs={"speed": speed, "period": out.period},
    )


def _autonomous_guess(rotor, speed: float, steps: int, settle_revolutions: int):
    """A start on the whirl limit cycle: a transient from the equilibrium kicked along its least
    damped mode, and the period between its last upward crossings of the mean of a journal y."""
    ls = linear_stability(rotor, speed)
    q, n = ls.q, rotor.n_dof
    k = int(np.argmax(np.where(ls.eigenvalues.imag > 0, ls.eigenvalues.real, -np.inf)))
    mode = ls.eigenvectors[:, k].real
    mode = mode / max(float(np.max(np.abs(mode[:n]))), 1e-300)
    nl = rotor.nonlinear_bearings
    j = rotor.dof(nl[0].node, "y") if nl else 1
    dt = 2 * np.pi / abs(speed) / steps
    duration = settle_revolutions * 2 * np.pi / abs(speed)
    init = (0.0, 0.0, q + 1e-6 * mode[:n], 1e-6 * mode[n:])
    opts = {"duration": duration, "dt": dt, "nodes": None, "decimation": 1, "velocities": True}
    out = rotor._core().simulate({"kind": "constant", "speed": speed}, opts, init)
    if out.error is not None:
        raise out.error
    if out.interrupted:
        raise KeyboardInterrupt  # Ctrl-C during the transient: no guess to shoot from
    t, yj = out.time, out.q[:, j]
    tail = t > 0.5 * t[-1]
    y0 = yj - np.mean(yj[tail])
    up = np.nonzero((y0[:-1] < 0) & (y0[1:] >= 0) & tail[:-1])[0]
    if len(up) < 3:
        raise ModelError(
            f"speed = {speed!r}: the transient shows no whirl (is the equilibrium unstable here?)",
            field="speed",
            value=repr(speed),
            reason="no limit cycle found by a transient",
        )
    frac = -y0[up] / (y0[up + 1] - y0[up])
    tc = t[up] + frac * (t[up + 1] - t[up])
    period = float(np.mean(np.diff(tc[-6:]))) if len(tc) > 6 else float(np.mean(np.diff(tc)))
    x = np.concatenate([out.final_q, out.final_v])
    return x, period


def periodic_orbit(
    rotor,
    speed: float,
    *,
    period: int | str = 1,
    steps_per_rev: int = 256,
    initial=None,
    node=None,
    tol: float = 1e-9,
    max_iter: int = 40,
    settle_revolutions: int = 300,
    rho_inf: float = 1.0,
) -> PeriodicOrbit:
    """The periodic orbit of ``rotor`` at ``speed`` (rad/s) by shooting on the integrator's map.

    ``period``: the number of shaft revolutions of a forced orbit (unbalance, misalignment), or
    ``"auto"``: one revolution for a forced rotor, else the free whirl limit cycle (period
    unknown, with ``steps_per_rev`` steps per period). ``initial``: the map state (q, v) at t = 0
    (m, rad, m/s, rad/s), or ``(state, period_s)`` for a limit cycle; by default the static
    equilibrium (forced) or the end of a transient of ``settle_revolutions`` revolutions from it
    (limit cycle). ``node``: the node(s) of the returned orbit (default: every node). ``tol``:
    the scaled residual, in [1e-14, 1e-6]; ``max_iter``: Newton updates, 1..1000; a period has
    at most 2^20 steps (``period`` x ``steps_per_rev``). ``rho_inf`` in [0, 1]: the map of the
    generalized-alpha method (1: Newmark's average acceleration), as :func:`continuation` uses.

    Raises :class:`mrrotor.errors.ShootingError` (a ``ConvergenceError``) with the last residual
    when Newton does not converge. Ctrl-C raises ``KeyboardInterrupt`` within a fraction of a
    second (polled between the integration steps).
    """
    speed = _number("speed", speed, nonzero=True)
    speed = bounds.speed("speed", speed)
    steps_per_rev = bounds.whole("steps_per_rev", steps_per_rev, 8, MAX_STEPS_PER_REV)
    settle_revolutions = bounds.whole("settle_revolutions", settle_revolutions, 1, 100_000)
    tol = bounds.number("tol", tol, low=TOL_RANGE[0], high=TOL_RANGE[1])
    max_iter = bounds.whole("max_iter", max_iter, 1, MAX_SHOOTING_ITER)
    rho_inf = bounds.number("rho_inf", rho_inf, low=0.0, high=1.0)
    nodes = list(range(rotor.n_nodes)) if node is None else _nodes(rotor, node)
    if isinstance(period, str) and period != "auto":
        raise _bad("period", period, "expected a whole number of revolutions or 'auto'")
    autonomous = period == "auto" and not _forced(rotor)
    if not autonomous:
        revs = 1 if period == "auto" else bounds.whole("period", period, 1, 64)
        if revs * steps_per_rev > MAX_PERIOD_STEPS:
            raise _bad(
                "steps_per_rev",
                steps_per_rev,
                f"{revs} revolutions x {steps_per_rev} steps exceed {MAX_PERIOD_STEPS} steps per "
                "period: use fewer steps_per_rev",
            )
    n = rotor.n_dof
    state, guess_period = _initial(initial, None)
    if state is not None and not (state.size == 2 * n or (rho_inf < 1.0 and state.size == 3 * n)):
        sizes = f"{2 * n}" + (f" (or {3 * n} with the accelerations)" if rho_inf < 1.0 else "")
        raise _bad(
            "initial",
            bounds.Shown(f"<{state.size} values>"),
            f"a state (q, v) of this rotor has {sizes} values",
        )
    if autonomous:
        if state is None:
            state, guess_period = _autonomous_guess(rotor, speed, steps_per_rev, settle_revolutions)
        elif guess_period is None:
            raise _bad("initial", "state", "a limit cycle needs (state, period_s) to start from")
    if state is not None and rho_inf < 1.0 and state.size == 2 * n:
        # the generalized-alpha map's state holds the accelerations too: shooting finds them
        state = np.concatenate([state, np.zeros(n)])
    if autonomous:
        out = _core.periodic_orbit(
            rotor._data(),
            speed,
            None,
            steps_per_rev,
            list(state),
            guess_period,
            tol,
            max_iter,
            rho_inf,
        )
    else:
        steps = steps_per_rev * revs
        st = None if state is None else list(state)
        out = _core.periodic_orbit(
            rotor._data(), speed, revs, steps, st, None, tol, max_iter, rho_inf
        )
    crit = out.critical
    critical = None
    if crit is not None:
        kind, re, im, mod, angle = crit
        critical = {"kind": kind, "value": complex(re, im), "modulus": mod, "angle": angle}
    triv = out.trivial
    return PeriodicOrbit(
        speed=speed,
        period=float(out.period),
        autonomous=autonomous,
        x0=out.x0,
        multipliers=out.multipliers_re + 1j * out.multipliers_im,
        trivial=None if triv is None else complex(*triv),
        stable=bool(out.stable),
        unstable=int(out.unstable),
        critical=critical,
        monodromy=out.monodromy,
        orbit=_orbit_dataset(rotor, out, nodes, speed).assign_attrs(
            provenance(
                rotor,
                dt=float(out.period) / (steps_per_rev * (1 if autonomous else revs)),
                steps_per_rev=steps_per_rev,
                tol=tol,
                max_iter=max_iter,
                rho_inf=rho_inf,
            )
        ),
        residual=float(out.residual),
        iterations=int(out.iterations),
        resolved=np.asarray(out.resolved, bool),
        mode_frequency=np.asarray(out.mode_frequency, float),
        unresolved_unstable=int(out.unresolved_unstable),
    )


# -- linear stability ----------------------------------------------------------------------


@dataclass
class LinearStability:
    """The static equilibrium ``q`` (m, rad) at ``speed`` (rad/s) and the eigenvalues (1/s, by
    decreasing real part) and eigenvectors (columns on (q, v)) of the linearized system."""

    speed: float
    q: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    resolved: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    """per eigenvalue: within the eigen solve's resolution (massless DOFs' infinite eigenvalues
    and modes a million times stiffer than the softest are not, and stay out of the verdict)"""
    tol: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """per eigenvalue: the half-width of its neutral band on the real part (1/s, its rounding)"""
    attrs: dict[str, Any] = field(default_factory=dict)
    """how the result was made (:func:`mrrotor.provenance.provenance`)"""

    @property
    def unstable(self) -> int:
        """Resolved eigenvalues right of the imaginary axis beyond their rounding."""
        ok = self.resolved if self.resolved.size else np.ones(self.eigenvalues.size, bool)
        tol = self.tol if self.tol.size else np.zeros(self.eigenvalues.size)
        return int(np.count_nonzero(ok & (self.eigenvalues.real > tol)))

    @property
    def stable(self) -> bool:
        """No resolved eigenvalue in the open right half-plane beyond its rounding (an
        undamped mode on the imaginary axis counts as not unstable)."""
        return self.unstable == 0

    @property
    def critical(self) -> complex | None:
        """The resolved oscillating eigenvalue of largest real part (the whirl mode)."""
        ok = self.resolved if self.resolved.size else np.ones(self.eigenvalues.size, bool)
        osc = self.eigenvalues[ok & (self.eigenvalues.imag > 0)]
        return complex(osc[0]) if osc.size else None


def linear_stability(rotor, speed: float) -> LinearStability:
    """The static equilibrium at ``speed`` (rad/s) and the eigenvalues of the rotor linearized
    there (bearing stiffness and damping from the exact bearing Jacobians), from the inverted
    pencil (a stiff shaft puts structural modes far above the bearing modes and costs no
    accuracy there); the eigenvectors (q, v) have unit 2-norm. The spectrum continuation and
    :func:`mrrotor.modal` use."""
    speed = _number("speed", speed)
    out = _core.linear_stability(rotor._data(), speed)
    sp = out.spectrum
    values, vectors = sp.eig_re + 1j * sp.eig_im, sp.vectors_re + 1j * sp.vectors_im
    resolved = np.asarray(sp.resolved, bool)
    return LinearStability(speed, out.q, values, vectors, resolved, sp.tol, provenance(rotor))


# -- continuation --------------------------------------------------------------------------


@dataclass(frozen=True)
class CriticalMode:
    """The mode that crosses at a special point: its ``whirl`` ("forward", "backward" against
    the shaft's rotation, "mixed" where nodes disagree, "none" for a real value), its ``shape``
    at the bearings ("cylindrical", "conical", "mixed"; "" with fewer than two bearings) and its
    ``frequency`` (rad/s). Fields also by name: ``mode["whirl"]``."""

    whirl: str
    shape: str
    frequency: float

    def __getitem__(self, name: str) -> str | float:
        if name not in self.__dataclass_fields__:
            raise KeyError(name)
        return getattr(self, name)


@dataclass
class SpecialPoint:
    """A located bifurcation point: ``kind`` ("fold", "branch_point", "period_doubling",
    "neimark_sacker", "hopf"), the parameter value (located to ``refine_rtol``), the branch and
    the index of the branch point before it, the period (s; NaN for equilibria), the state, the
    multipliers or eigenvalues (``spectrum``), the critical one (the tracked mode that crosses),
    the Hopf frequency (rad/s) or the Neimark-Sacker angle (rad), the critical ``mode``
    (:class:`CriticalMode`: whirl, shape, frequency), the branch started there (``child``), its
    ``criticality`` ("supercritical" / "subcritical": from the normal form, ``normal_form`` its
    coefficient (the first Lyapunov coefficient at Hopf and Neimark-Sacker points, negative
    when supercritical; b at a period doubling, positive when supercritical), else from the
    born branch), ``branch_criticality`` (what the born branch shows: a check) and
    ``unstable_side`` (+1: the old solution is unstable above the point, -1 below)."""

    kind: str
    parameter: float
    branch: int
    point: int
    period: float
    state: np.ndarray
    spectrum: np.ndarray
    critical: complex
    frequency: float
    angle: float
    refined: bool
    child: int | None
    criticality: str | None
    branch_coefficient: float
    mode: CriticalMode | None = None
    normal_form: float = float("nan")
    normal_form_note: str = ""
    branch_criticality: str | None = None
    unstable_side: float = 0.0

    @property
    def whirl(self) -> str | None:
        """The critical mode's whirl: "forward", "backward", "mixed" or "none" (a real value)."""
        return None if self.mode is None else self.mode.whirl

    @property
    def mode_shape(self) -> str | None:
        """The critical mode's shape: "cylindrical", "conical", "mixed" ("" with one bearing)."""
        return None if self.mode is None else self.mode.shape


@dataclass
class UnresolvedPoint:
    """A stability change seen between two branch points (parameters ``lo`` and ``hi``) that
    could not be located: not reported as a bifurcation; ``reason`` says why, ``kind`` what it
    looked like."""

    kind: str
    branch: int
    point: int
    lo: float
    hi: float
    reason: str


@dataclass
class ContinuationResult:
    """The branches (``xarray.Dataset`` each, along ``point``) and the special points."""

    parameter: str
    branches: list[xr.Dataset]
    special_points: list[SpecialPoint]
    interrupted: bool = False
    attrs: dict[str, Any] = field(default_factory=dict)
    unresolved: list[UnresolvedPoint] = field(default_factory=list)
    """stability changes that could not be located (not bifurcation points)"""

    @property
    def covered(self) -> list[tuple[float, float]]:
        """Per branch, the (lowest, highest) parameter it reached."""
        out = []
        for b in self.branches:
            p = b.parameter.values
            out.append((float(p.min()), float(p.max())) if p.size else (np.nan, np.nan))
        return out

    @property
    def special_points_dataset(self) -> xr.Dataset:
        """The special points as a Dataset along ``special``."""
        sp = self.special_points

        def col(f, dtype=float):
            return np.array([f(s) for s in sp], dtype=dtype)

        return xr.Dataset(
            {
                "kind": ("special", col(lambda s: s.kind, str)),
                "parameter": ("special", col(lambda s: s.parameter)),
                "branch": ("special", col(lambda s: s.branch, int)),
                "point": ("special", col(lambda s: s.point, int)),
                "period": ("special", col(lambda s: s.period), {"units": "s"}),
                "critical_re": ("special", col(lambda s: s.critical.real)),
                "critical_im": ("special", col(lambda s: s.critical.imag)),
                "frequency": ("special", col(lambda s: s.frequency), {"units": "rad/s"}),
                "angle": ("special", col(lambda s: s.angle), {"units": "rad"}),
                "refined": ("special", col(lambda s: s.refined, bool)),
                "child": ("special", col(lambda s: -1 if s.child is None else s.child, int)),
                "criticality": ("special", col(lambda s: s.criticality or "", str)),
                "branch_coefficient": ("special", col(lambda s: s.branch_coefficient)),
                "normal_form": ("special", col(lambda s: s.normal_form)),
                "branch_criticality": ("special", col(lambda s: s.branch_criticality or "", str)),
                "unstable_side": ("special", col(lambda s: s.unstable_side)),
                "whirl": ("special", col(lambda s: s.mode.whirl if s.mode else "", str)),
                "shape": ("special", col(lambda s: s.mode.shape if s.mode else "", str)),
                "mode_frequency": (
                    "special",
                    col(lambda s: s.mode.frequency if s.mode else np.nan),
                    {"units": "rad/s"},
                ),
            },
            attrs={"parameter": self.parameter},
        )

    def save(self, path: str | Path) -> None:
        """Write every branch (groups ``branch_0``, ...) and the special points (group
        ``special_points``) to one netCDF-4 file (needs h5netcdf)."""
        from .._extras import require

        require("h5netcdf", "io")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        mode = "w"
        for i, ds in enumerate(self.branches):
            _to_netcdf(ds, path, f"branch_{i}", mode)
            mode = "a"
        sp = self.special_points_dataset
        sp.attrs.update({"interrupted": int(self.interrupted), "n_branches": len(self.branches)})
        sp.attrs["unresolved"] = json.dumps([u.__dict__ for u in self.unresolved])
        sp.attrs.update({k: v for k, v in self.attrs.items() if isinstance(v, str | int | float)})
        _to_netcdf(sp, path, "special_points", mode)

    @classmethod
    def load(cls, path: str | Path) -> ContinuationResult:
        """Read a file written by :meth:`save` (the special points' spectra are not stored); a
        file that is not one is a :class:`mrrotor.ModelError` naming it."""
        with _result_file(path):
            return cls._load(path)

    @classmethod
    def _load(cls, path: str | Path) -> ContinuationResult:
        sp = xr.load_dataset(path, group="special_points", engine="h5netcdf")
        n = int(sp.attrs["n_branches"])
        branches = [xr.load_dataset(path, group=f"branch_{i}", engine="h5netcdf") for i in range(n)]
        for b in branches:
            for name in ("stable", "resolved"):
                if name in b:
                    b[name] = b[name].astype(bool)
        pts = [
            SpecialPoint(
                kind=str(sp.kind[i].item()),
                parameter=float(sp.parameter[i]),
                branch=int(sp.branch[i]),
                point=int(sp.point[i]),
                period=float(sp.period[i]),
                state=np.array([]),
                spectrum=np.array([]),
                critical=complex(float(sp.critical_re[i]), float(sp.critical_im[i])),
                frequency=float(sp.frequency[i]),
                angle=float(sp.angle[i]),
                refined=bool(sp.refined[i]),
                child=None if int(sp.child[i]) < 0 else int(sp.child[i]),
                criticality=str(sp.criticality[i].item()) or None,
                branch_coefficient=float(sp.branch_coefficient[i]),
                mode=_stored_mode(sp, i),
                normal_form=float(sp.normal_form[i]) if "normal_form" in sp else np.nan,
                branch_criticality=(
                    str(sp.branch_criticality[i].item()) or None
                    if "branch_criticality" in sp
                    else None
                ),
                unstable_side=float(sp.unstable_side[i]) if "unstable_side" in sp else 0.0,
            )
            for i in range(sp.sizes.get("special", 0))
        ]
        unresolved = [UnresolvedPoint(**u) for u in json.loads(sp.attrs.get("unresolved", "[]"))]
        return cls(
            str(sp.attrs["parameter"]),
            branches,
            pts,
            bool(sp.attrs.get("interrupted", 0)),
            attrs=carried(sp.attrs),
            unresolved=unresolved,
        )

    def __repr__(self) -> str:
        lines = [f"ContinuationResult in {self.parameter!r}: {len(self.branches)} branch(es)"]
        for i, b in enumerate(self.branches):
            p = b.parameter.values
            span = f"{p.min():.6g}..{p.max():.6g}" if p.size else "empty"
            lines.append(
                f"  branch {i} ({b.attrs['kind']}): {p.size} points, {span}; {b.attrs['end']}"
            )
        for s in self.special_points:
            extra = f", {s.criticality}" if s.criticality else ""
            if s.mode and s.mode.whirl not in ("", "none"):
                extra += f", {s.mode.whirl} {s.mode.shape} mode".replace("  ", " ")
            lines.append(f"  {s.kind} at {s.parameter:.10g} on branch {s.branch}{extra}")
        for u in self.unresolved:
            lines.append(
                f"  unresolved {u.kind} between {u.lo:.6g} and {u.hi:.6g} on branch {u.branch}: "
                f"{u.reason}"
            )
        return "\n".join(lines)


def _stored_mode(sp: xr.Dataset, i: int) -> CriticalMode | None:
    if "whirl" not in sp or not str(sp.whirl[i].item()):
        return None
    return CriticalMode(
        str(sp.whirl[i].item()), str(sp.shape[i].item()), float(sp.mode_frequency[i])
    )


@contextmanager
def _result_file(path):
    """Errors reading a result file as a ModelError naming the file (h5py's OSError says
    "file signature not found" without it)."""
    from .._extras import require

    require("h5netcdf", "io")
    p = Path(path)
    if not p.is_file():
        reason = "is a folder, not a result file" if p.is_dir() else "no such file"
        raise _bad("path", str(p), reason)
    try:
        yield
    except (OSError, KeyError, ValueError, TypeError, IndexError) as e:
        if isinstance(e, ModelError):
            raise
        reason = f"not a continuation result written by ContinuationResult.save ({e})"
        raise _bad("path", str(p), reason) from None


def _to_netcdf(ds: xr.Dataset, path: Path, group: str, mode: str) -> None:
    out = ds.copy()
    for name, var in out.variables.items():
        if var.dtype == bool:
            out[name] = var.astype(np.int8)
    attrs = {}
    for k, v in out.attrs.items():
        attrs[k] = int(v) if isinstance(v, bool | np.bool_) else ("" if v is None else v)
    out.attrs = attrs
    out.to_netcdf(path, group=group, mode=mode, engine="h5netcdf")


def _branch_dataset(
    b: _core.ContinuationBranch, parameter: str, nodes: list[int], speed, spectrum: str
) -> xr.Dataset:
    npts = len(b.parameter)
    # a branch lost at its first point has no columns: keep the shapes of the others
    m = np.asarray(b.measures, float).reshape(npts, len(nodes), 5)
    meas = {}
    names = ("x_max", "x_min", "y_max", "y_min", "amplitude")
    for j, name in enumerate(names):
        meas[name] = (("point", "node"), m[:, :, j], {"units": "m"})
    attrs = {
        "kind": b.kind,
        "multiple": int(b.multiple),
        "parent": -1 if b.parent is None else int(b.parent),
        "end": b.end,
        "end_reason": b.end_reason,
        "note": b.note,
        "parameter_name": parameter,
        "spectrum": spectrum,
    }
    if speed is not None:
        attrs["speed"] = float(speed)
    return xr.Dataset(
        {
            "parameter": ("point", b.parameter),
            "period": ("point", b.period, {"units": "s"}),
            "stable": ("point", np.asarray(b.stable, bool)),
            "unstable": ("point", np.asarray(b.unstable, int)),
            "iterations": ("point", np.asarray(b.iterations, int)),
            "step": ("point", b.step),
            "tangent_p": ("point", b.tangent_p),
            "trivial": ("point", b.trivial),
            "multiplier_re": (("point", "mode"), b.spectrum_re),
            "multiplier_im": (("point", "mode"), b.spectrum_im),
            "resolved": (("point", "mode"), np.asarray(b.resolved, bool)),
            "mode_frequency": (("point", "mode"), b.mode_frequency, {"units": "rad/s"}),
            "unresolved_unstable": ("point", np.asarray(b.unresolved_unstable, int)),
            "state": (("point", "component"), b.state),
            **meas,
            "radius_pp": (
                ("point", "node"),
                0.5 * np.hypot(m[:, :, 0] - m[:, :, 1], m[:, :, 2] - m[:, :, 3]),
                {"units": "m", "long_name": "half the diagonal of the orbit's bounding box"},
            ),
        },
        coords={"point": np.arange(npts), "node": nodes},
        attrs=attrs,
    )


class _Progress:
    def __init__(self, enabled: bool, parameter: str):
        self.bar = None
        if enabled and sys.stderr.isatty():
            try:
                from tqdm.auto import tqdm

                self.bar = tqdm(desc=f"continuation in {parameter}", unit="point")
            except ImportError:  # pragma: no cover
                self.bar = None

    def __call__(self, branch: int, points: int, value: float, stable: bool) -> bool:
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(branch=branch, value=f"{value:.6g}", stable=stable)
        return True

    def close(self):
        if self.bar is not None:
            self.bar.close()


FALLBACK_RHO_INF: float = _core.SUGGESTED_RHO_INF
"""The generalized-alpha map's spectral radius at infinite step that :func:`continuation` falls
back to (rho_inf=None) when average acceleration loses a branch to modes the step does not
resolve (0.9, the core's suggestion in the branch's end message)."""


def _lost_to_unresolved_modes(out: _core.ContinuationRun, grazed=()) -> int:
    """The branches of a core result lost where unresolved modes sit near the unit circle,
    but for those in ``grazed`` (lost where their orbit grazes a contact ring)."""
    return sum(1 for i, b in enumerate(out.branches) if b.lost_unresolved > 0 and i not in grazed)


def _standing(out: _core.ContinuationRun) -> tuple[int, float]:
    """How well a core result covers its range: fewer lost branches first, then the span of
    the parameter its branches cover."""
    lost = sum(1 for b in out.branches if b.end_reason == "lost")
    span = sum(float(np.ptp(b.parameter)) for b in out.branches if len(b.parameter))
    return -lost, span


def _provenance_options(options: dict, rho_inf: Any) -> dict:
    """The options of a continuation its result's provenance attributes name (the map's time
    step varies along a branch: dt = period / (revolutions x steps_per_rev))."""
    names = ("revolutions", "steps_per_rev", "tol", "refine_rtol", "min_steps_per_cycle")
    return {**{k: options[k] for k in names}, "rho_inf": float(rho_inf)}


def continuation(
    rotor,
    parameter: str,
    start: float,
    stop: float,
    *,
    speed: float | None = None,
    node=0,
    kind: str = "auto",
    period: int = 1,
    steps_per_rev: int = 256,
    initial=None,
    max_points: int = 500,
    max_branches: int = 8,
    step: float = 0.02,
    min_step: float = 1e-6,
    max_step: float = 0.1,
    max_parameter_step: float | None = None,
    tol: float = 1e-9,
    refine_rtol: float = 1e-10,
    min_steps_per_cycle: float = 6.0,
    rho_inf: float | None = None,
    switch: bool = True,
    switch_amplitude: float = 0.01,
    settle_revolutions: int = 200,
    progress: bool = True,
) -> ContinuationResult:
    """Branches of equilibria or periodic orbits of ``rotor`` from ``start`` to ``stop`` of
    ``parameter`` (``"speed"`` in rad/s, or a model path as for :func:`mrrotor.bifurcation`:
    ``"couplings[0].radial_offset"``, ``"bearings[1].current"``, ``"disks[0].unbalance"``, ...,
    run at ``speed`` rad/s).

    ``kind``: ``"periodic"`` (forced orbits of ``period`` revolutions, ``steps_per_rev`` steps per
    revolution), ``"equilibrium"`` (an unforced rotor) or ``"auto"`` (periodic when the rotor has
    unbalance or misalignment, else equilibria and, with ``switch``, the whirl limit cycles from
    their Hopf points). With ``switch`` a period-2k branch starts at every period doubling.
    ``initial``: the start state (q for an equilibrium, (q, v) at t = 0 for an orbit, a
    :class:`PeriodicOrbit`, or (state, period_s) for a limit cycle); by default the static
    equilibrium, or shooting from it (then from a transient of ``settle_revolutions``).

    Steps are pseudo-arclength steps in scaled units (the parameter over ``|stop - start|``,
    displacements over the smallest bearing clearance): ``step`` first, within [``min_step``,
    ``max_step``] and at most ``max_parameter_step`` in the parameter's own unit; the step also
    shrinks while a multiplier or eigenvalue near the stability boundary moves fast, so that no
    pair of close bifurcations is jumped over. At most ``max_points`` per branch and
    ``max_branches`` branches. ``tol``: Newton's error estimate at a converged point, in
    displacements over the clearance (in [1e-14, 1e-6]: a looser one would accept predicted
    points uncorrected); ``refine_rtol``: the relative accuracy of located points in the
    parameter (in [1e-14, 1e-3]). Modes with fewer than ``min_steps_per_cycle`` integration
    steps per cycle are not resolved by the step and stay out of the stability verdict.
    ``rho_inf`` < 1 continues the orbits of the generalized-alpha map instead of Newmark's
    average acceleration (it damps the modes the step does not resolve, which can make a rotor
    with light, stiffly held DOFs ill-conditioned; both maps are second order). ``None`` (the
    default): average acceleration (1.0), and when a branch is lost where modes the step does
    not resolve sit near the unit circle, the whole continuation again with
    ``FALLBACK_RHO_INF`` (0.9), kept if it loses fewer branches or, as many, covers more of the
    range (``attrs["rho_inf"]`` says which map the result is of, ``attrs["rho_inf_note"]``
    why). ``node``: the node(s) whose orbit measures are kept. With contact rings, a forced
    branch lost where its orbit grazes a ring (its largest penetration within 1 % of the ring's
    clearance) ends there with a special point of kind ``"grazing"`` and is continued on the
    far side from the grazing orbit (:mod:`mrrotor.analysis.grazing`).

    Returns a :class:`ContinuationResult`. Every branch says why it ended in ``attrs["end"]``
    (``attrs["end_reason"]``: "range_end", "max_points", "lost", "interrupted", "rejoined",
    "grazing") and,
    when it could not start at ``start``, where it started in ``attrs["note"]``; a stability
    change that could not be located is listed in ``unresolved`` with why, never as a special
    point. Ctrl-C stops and returns what was computed (``interrupted`` True). Over a model
    parameter, a value the model refuses (:class:`mrrotor.ModelError`) ends the branch; any other
    exception raised while building the model at a parameter value propagates.
    """
    if not isinstance(parameter, str):
        raise _bad("parameter", parameter, "expected 'speed' or a model path")
    start = _number("start", start)
    stop = _number("stop", stop)
    if parameter == "speed":
        start, stop = bounds.speed("start", start), bounds.speed("stop", stop)
    if stop == start:
        raise _bad("stop", stop, "must differ from start")
    if kind not in ("auto", "equilibrium", "periodic"):
        raise _bad("kind", kind, "must be 'auto', 'equilibrium' or 'periodic'")
    nodes = _nodes(rotor, node)
    progress = bounds.flag("progress", progress)
    options: dict[str, Any] = {
        "step": _number("step", step, positive=True),
        "min_step": _number("min_step", min_step, positive=True),
        "max_step": _number("max_step", max_step, positive=True),
        "max_points": bounds.whole("max_points", max_points, 1, MAX_POINTS),
        "max_branches": bounds.whole("max_branches", max_branches, 1, MAX_BRANCHES),
        "tol": bounds.number("tol", tol, low=TOL_RANGE[0], high=TOL_RANGE[1]),
        "refine_rtol": bounds.number(
            "refine_rtol", refine_rtol, low=REFINE_RTOL_RANGE[0], high=REFINE_RTOL_RANGE[1]
        ),
        "min_steps_per_cycle": bounds.number(
            "min_steps_per_cycle", min_steps_per_cycle, low=2.0, high=1e6
        ),
        "rho_inf": 1.0 if rho_inf is None else bounds.number("rho_inf", rho_inf, low=0.0, high=1.0),
        "max_parameter_step": (
            None
            if max_parameter_step is None
            else bounds.positive("max_parameter_step", max_parameter_step, "")
        ),
        "switch": bounds.flag("switch", switch),
        "revolutions": bounds.whole("period", period, 1, 64),
        "steps_per_rev": bounds.whole("steps_per_rev", steps_per_rev, 8, MAX_STEPS_PER_REV),
        "switch_amplitude": _number("switch_amplitude", switch_amplitude, positive=True),
        "settle_revolutions": bounds.whole("settle_revolutions", settle_revolutions, 0, 100_000),
        "observe": [(rotor.dof(n, "x"), rotor.dof(n, "y")) for n in nodes],
    }
    if options["revolutions"] * options["steps_per_rev"] > MAX_PERIOD_STEPS:
        raise _bad(
            "steps_per_rev",
            steps_per_rev,
            f"{options['revolutions']} revolutions x {options['steps_per_rev']} steps exceed "
            f"{MAX_PERIOD_STEPS} steps per period: use fewer steps_per_rev",
        )
    build = None
    run_speed = 0.0
    if parameter == "speed":
        model_at_start = model_at_stop = rotor
    else:
        value = get_parameter(rotor, parameter)
        if isinstance(value, bool) or not isinstance(value, float):
            what = "a whole number" if isinstance(value, int) else type(value).__name__
            raise _bad(
                "parameter", parameter, f"is {what}, not a real number that can be continued"
            )
        if speed is None:
            raise _bad("speed", None, f"a continuation in {parameter!r} needs the running speed")
        run_speed = bounds.speed("speed", _number("speed", speed))
        model_at_start = with_parameter(rotor, parameter, start)
        # both ends valid (a bad stop fails here, not after a branch), their warnings shown once
        model_at_stop = with_parameter(rotor, parameter, stop)

        def build(p: float) -> dict:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ModelWarning)
                return with_parameter(rotor, parameter, float(p))._data()

    if isinstance(initial, PeriodicOrbit) and not initial.autonomous:
        init: list | None = list(initial.x0)
        init_period = None
    else:
        state, init_period = _initial(initial, None)
        init = None if state is None else list(state)
    forced = _forced(model_at_start) or _forced(model_at_stop)
    if kind == "periodic" and init is None and not forced:
        # a free whirl: its limit cycle at the start from a transient
        w0 = start if parameter == "speed" else run_speed
        orbit = periodic_orbit(
            model_at_start,
            w0,
            period="auto",
            steps_per_rev=steps_per_rev,
            settle_revolutions=max(settle_revolutions, 50),
        )
        init, init_period = list(orbit.x0), orbit.period
    prepare_results()

    def run(opts: dict) -> _core.ContinuationRun:
        bar = _Progress(progress, parameter)
        try:
            return _core.continuation(
                rotor._data(),
                parameter,
                start,
                stop,
                opts,
                build,
                run_speed,
                kind,
                init,
                init_period,
                bar,
            )
        finally:
            bar.close()

    contact = kind != "equilibrium" and any(b.kind == "contact" for b in rotor.bearings)

    def model_at(p: float):
        return rotor if parameter == "speed" else with_parameter(rotor, parameter, p)

    def speed_of(p: float) -> float:
        return p if parameter == "speed" else run_speed

    def grazings(run_out: _core.ContinuationRun) -> dict[int, tuple[int, float]]:
        """The lost branches of a core result whose orbit grazes a contact ring at their end:
        index -> (ring, penetration in m)."""
        from .grazing import grazing_end

        hits = {}
        for i, b in enumerate(run_out.branches if contact else ()):
            if b.end_reason == "lost":
                args = (b.kind, b.multiple, b.parameter, b.state, steps_per_rev, speed_of)
                hit = grazing_end(model_at, *args)
                if hit is not None:
                    hits[i] = hit
        return hits

    out = run(options)
    grazed = grazings(out)
    used, note = options["rho_inf"], ""
    lost = _lost_to_unresolved_modes(out, grazed)
    if rho_inf is None and lost and not out.interrupted:
        retry = run({**options, "rho_inf": FALLBACK_RHO_INF})
        if retry.interrupted or _standing(retry) > _standing(out):
            out, used = retry, FALLBACK_RHO_INF
            grazed = grazings(out)
            note = (
                f"average acceleration lost {lost} branch(es) where modes the time step does not "
                f"resolve sit near the unit circle: the generalized-alpha map, rho_inf = "
                f"{FALLBACK_RHO_INF}"
            )
        else:
            note = f"the generalized-alpha map (rho_inf = {FALLBACK_RHO_INF}) did no better"
    sp_speed = None if parameter == "speed" else run_speed
    branches = [
        _branch_dataset(
            b,
            parameter,
            nodes,
            sp_speed,
            "eigenvalues" if b.kind == "equilibrium" else "multipliers",
        )
        for b in out.branches
    ]
    special = [
        SpecialPoint(
            kind=s.kind,
            parameter=float(s.parameter),
            branch=int(s.branch),
            point=int(s.point),
            period=float(s.period),
            state=s.state,
            spectrum=s.spectrum_re + 1j * s.spectrum_im,
            critical=complex(*s.critical),
            frequency=float(s.frequency),
            angle=float(s.angle),
            refined=bool(s.refined),
            child=s.child,
            criticality=s.criticality,
            branch_coefficient=float(s.branch_coefficient),
            mode=None if s.mode is None else CriticalMode(*s.mode),
            normal_form=float(s.normal_form),
            normal_form_note=s.normal_form_note,
            branch_criticality=s.branch_criticality,
            unstable_side=float(s.unstable_side),
        )
        for s in out.special_points
    ]
    unresolved = [
        UnresolvedPoint(u.kind, u.branch, u.point, u.lo, u.hi, u.reason) for u in out.unresolved
    ]
    attrs = {"model": rotor._core_json(), **provenance(rotor, **_provenance_options(options, used))}
    if note:
        attrs["rho_inf_note"] = note
    if sp_speed is not None:
        attrs["speed"] = sp_speed
    result = ContinuationResult(
        parameter, branches, special, bool(out.interrupted), attrs, unresolved
    )
    if grazed:

        def again(new_start: float, new_stop: float, state: np.ndarray, left: int):
            return continuation(
                rotor,
                parameter,
                new_start,
                new_stop,
                speed=speed,
                node=node,
                kind="periodic",
                period=period,
                steps_per_rev=steps_per_rev,
                initial=state,
                max_points=max_points,
                max_branches=left,
                step=step,
                min_step=min_step,
                max_step=max_step,
                max_parameter_step=max_parameter_step,
                tol=tol,
                refine_rtol=refine_rtol,
                min_steps_per_cycle=min_steps_per_cycle,
                rho_inf=rho_inf,
                switch=switch,
                switch_amplitude=switch_amplitude,
                settle_revolutions=settle_revolutions,
                progress=progress,
            )

        result = _past_grazings(result, grazed, (start, stop), again, options["max_branches"])
    return result


def _past_grazings(result, grazed: dict, bounds_, again, max_branches: int):
    """``result`` with every branch in ``grazed`` (index -> (ring, penetration): lost where its
    orbit grazes a contact ring) ended there, a ``"grazing"`` special point at its last point,
    and the branch continued on the far side (``again(start, stop, state, branches_left)``: the
    continuation from the grazing orbit), its branches appended with the grazed one as their
    parent."""
    from .grazing import PAST_GRAZING

    lo, hi = bounds_
    span = abs(hi - lo)
    for i, hit in sorted(grazed.items()):
        if result.interrupted or len(result.branches) >= max_branches:
            break
        b = result.branches[i]
        ring, pen = hit
        p = b.parameter.values
        direction = float(np.sign(p[-1] - p[-2])) or float(np.sign(hi - lo))
        target = hi if np.sign(hi - p[-1]) == direction else lo
        new_start = float(p[-1] + direction * PAST_GRAZING * span)
        b.attrs["end_reason"] = "grazing"
        b.attrs["end"] = (
            f"grazing at {p[-1]:.9g}: the orbit touches the contact ring bearings[{ring}] "
            f"(largest penetration {pen:.3e} m), where the contact's stiffness switches on"
        )
        mult = b.multiplier_re.values[-1] + 1j * b.multiplier_im.values[-1]
        result.special_points.append(
            SpecialPoint(
                kind="grazing",
                parameter=float(p[-1]),
                branch=i,
                point=len(p) - 1,
                period=float(b.period.values[-1]),
                state=b.state.values[-1],
                spectrum=mult,
                critical=complex(np.nan, np.nan),
                frequency=float("nan"),
                angle=float("nan"),
                refined=False,
                child=None,
                criticality=None,
                branch_coefficient=float("nan"),
            )
        )
        if (target - new_start) * direction <= 0:
            continue  # the grazing is at the end of the range
        more = again(new_start, target, b.state.values[-1], max_branches - len(result.branches))
        off = len(result.branches)
        for nb in more.branches:
            parent = int(nb.attrs.get("parent", -1))
            nb.attrs["parent"] = i if parent < 0 else parent + off
        if more.branches:
            more.branches[0].attrs["note"] = (
                f"continued past the grazing of branch {i} at {p[-1]:.9g} from its orbit"
            )
            result.special_points[-1].child = off
        for sp in more.special_points:
            sp.branch += off
            if sp.child is not None:
                sp.child += off
        for u in more.unresolved:
            u.branch += off
        result.branches.extend(more.branches)
        result.special_points.extend(more.special_points)
        result.unresolved.extend(more.unresolved)
        result.interrupted = result.interrupted or more.interrupted
    return result

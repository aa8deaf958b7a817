"""Type stubs of the compiled core (mrrotor._core).

Models, bearings, profiles and options are plain Python data (the ``model_dump()`` of the model
classes, dicts of options); every error raised is a class of :mod:`mrrotor.errors`.
"""

from collections.abc import Callable, Sequence
from typing import Any, TypeAlias, final

import numpy as np
from numpy.typing import NDArray
from typing_extensions import Self

from .errors import MrrotorError

__all__ = [
    "ContinuationBranch",
    "ContinuationRun",
    "ContinuationSpecial",
    "ContinuationUnresolved",
    "CoreRotor",
    "EquilibriumStability",
    "Matrices",
    "MatricesCoo",
    "Orbit",
    "Run",
    "Spectrum",
    "SteadyPoint",
    "StepStats",
    "TableCacheStats",
    "bearing_eval",
    "bearing_pressure",
    "continuation",
    "linear_stability",
    "magnetic_force",
    "magnetic_linearization",
    "model_schema",
    "model_warnings",
    "pencil_eigen",
    "periodic_orbit",
    "steady_points",
    "table_cache_stats",
    "topology",
    "validate",
    "__version__",
    "SUGGESTED_RHO_INF",
]
__version__: str
SUGGESTED_RHO_INF: float

_Vector: TypeAlias = Sequence[float] | NDArray[np.float64]
_State: TypeAlias = tuple[float, float, _Vector, _Vector]
"""(time s, shaft angle rad, q, v)"""
_Warnings: TypeAlias = list[tuple[str, str]]
"""(field, message) per warning"""
_Coo: TypeAlias = tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]
"""(values, rows, columns) of a sparse matrix"""

@final
class Matrices:
    """The linear part of the assembled rotor, dense (n_dof x n_dof)."""

    def __new__(
        cls,
        M: NDArray[np.float64],
        C: NDArray[np.float64],
        G: NDArray[np.float64],
        K: NDArray[np.float64],
        W: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def M(self) -> NDArray[np.float64]:
        """mass, kg (kg m^2 on rotations)"""
    @property
    def C(self) -> NDArray[np.float64]:
        """damping, N s/m"""
    @property
    def G(self) -> NDArray[np.float64]:
        """gyroscopic matrix per rad/s of speed"""
    @property
    def K(self) -> NDArray[np.float64]:
        """stiffness, N/m"""
    @property
    def W(self) -> NDArray[np.float64]:
        """gravity load on every DOF, N"""

@final
class MatricesCoo:
    """The linear part as coordinate triplets (values, rows, columns)."""

    def __new__(
        cls, M: _Coo, C: _Coo, G: _Coo, K: _Coo, W: NDArray[np.float64], n_dof: int
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def M(self) -> _Coo: ...
    @property
    def C(self) -> _Coo: ...
    @property
    def G(self) -> _Coo: ...
    @property
    def K(self) -> _Coo: ...
    @property
    def W(self) -> NDArray[np.float64]:
        """gravity load on every DOF, N"""
    @property
    def n_dof(self) -> int: ...

@final
class Run:
    """A time integration under a speed profile (``CoreRotor.simulate``)."""

    def __new__(
        cls,
        time: NDArray[np.float64],
        speed: NDArray[np.float64],
        phi: NDArray[np.float64],
        dofs: list[int],
        nodes: list[int],
        q: NDArray[np.float64],
        v: NDArray[np.float64] | None,
        bearing_forces: NDArray[np.float64] | None,
        final_time: float,
        final_phi: float,
        final_q: NDArray[np.float64],
        final_v: NDArray[np.float64],
        stats: StepStats,
        error: MrrotorError | None,
        interrupted: bool,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def time(self) -> NDArray[np.float64]:
        """s, per sample"""
    @property
    def speed(self) -> NDArray[np.float64]:
        """rad/s, per sample"""
    @property
    def phi(self) -> NDArray[np.float64]:
        """shaft angle, rad, per sample"""
    @property
    def dofs(self) -> list[int]:
        """the recorded global DOFs (the columns of q and v)"""
    @property
    def nodes(self) -> list[int]:
        """the recorded nodes"""
    @property
    def q(self) -> NDArray[np.float64]:
        """(samples, recorded DOFs), m and rad"""
    @property
    def v(self) -> NDArray[np.float64] | None:
        """(samples, recorded DOFs), m/s and rad/s; None unless asked for"""
    @property
    def bearing_forces(self) -> NDArray[np.float64] | None:
        """(samples, 2 per nonlinear bearing: fx, fy), N; None unless asked for"""
    @property
    def final_time(self) -> float:
        """s"""
    @property
    def final_phi(self) -> float:
        """rad"""
    @property
    def final_q(self) -> NDArray[np.float64]:
        """every DOF at the end"""
    @property
    def final_v(self) -> NDArray[np.float64]:
        """every DOF's velocity at the end"""
    @property
    def stats(self) -> StepStats:
        """what the stepping did"""
    @property
    def error(self) -> MrrotorError | None:
        """the error of a failed run (the rest is the response so far)"""
    @property
    def interrupted(self) -> bool:
        """stopped by Ctrl-C or the callback's False"""

@final
class SteadyPoint:
    """The steady response of one point of a sweep."""

    def __new__(
        cls,
        section: NDArray[np.float64],
        trace: NDArray[np.float64],
        peaks: NDArray[np.float64],
        dt: float,
        trace_dt: float,
        steps: int,
        newton_evaluations: int,
        final_time: float,
        final_phi: float,
        final_q: NDArray[np.float64],
        final_v: NDArray[np.float64],
        error: MrrotorError | None,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def section(self) -> NDArray[np.float64]:
        """Poincare section: (samples, nodes, 2) of x, y, m"""
    @property
    def trace(self) -> NDArray[np.float64]:
        """the recorded trace: (samples, nodes, 2) of x, y, m"""
    @property
    def peaks(self) -> NDArray[np.float64]: ...
    @property
    def dt(self) -> float:
        """time step, s"""
    @property
    def trace_dt(self) -> float:
        """sampling interval of the trace, s"""
    @property
    def steps(self) -> int: ...
    @property
    def newton_evaluations(self) -> int: ...
    @property
    def final_time(self) -> float:
        """s"""
    @property
    def final_phi(self) -> float:
        """shaft angle, rad"""
    @property
    def final_q(self) -> NDArray[np.float64]: ...
    @property
    def final_v(self) -> NDArray[np.float64]: ...
    @property
    def error(self) -> MrrotorError | None:
        """the error of a failed point (None: converged)"""

@final
class Orbit:
    """A periodic orbit found by shooting, its Floquet multipliers and its trajectory."""

    def __new__(
        cls,
        x0: NDArray[np.float64],
        period: float,
        multipliers_re: NDArray[np.float64],
        multipliers_im: NDArray[np.float64],
        trivial: tuple[float, float] | None,
        stable: bool,
        unstable: int,
        resolved: list[bool],
        mode_frequency: NDArray[np.float64],
        unresolved_unstable: int,
        critical: tuple[str, float, float, float, float] | None,
        residual: float,
        iterations: int,
        monodromy: NDArray[np.float64],
        time: NDArray[np.float64],
        phi: NDArray[np.float64],
        states: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def x0(self) -> NDArray[np.float64]:
        """the map state at t0 = 0"""
    @property
    def period(self) -> float:
        """s"""
    @property
    def multipliers_re(self) -> NDArray[np.float64]: ...
    @property
    def multipliers_im(self) -> NDArray[np.float64]: ...
    @property
    def trivial(self) -> tuple[float, float] | None:
        """(re, im) of the trivial multiplier of an autonomous orbit"""
    @property
    def stable(self) -> bool: ...
    @property
    def unstable(self) -> int:
        """resolved multipliers outside the unit circle"""
    @property
    def resolved(self) -> list[bool]: ...
    @property
    def mode_frequency(self) -> NDArray[np.float64]:
        """rad/s, per multiplier"""
    @property
    def unresolved_unstable(self) -> int: ...
    @property
    def critical(self) -> tuple[str, float, float, float, float] | None:
        """(kind, re, im, modulus, angle), kind one of fold, period_doubling, neimark_sacker"""
    @property
    def residual(self) -> float:
        """the shooting's last scaled residual"""
    @property
    def iterations(self) -> int: ...
    @property
    def monodromy(self) -> NDArray[np.float64]: ...
    @property
    def time(self) -> NDArray[np.float64]:
        """s, steps + 1 samples"""
    @property
    def phi(self) -> NDArray[np.float64]:
        """shaft angle, rad"""
    @property
    def states(self) -> NDArray[np.float64]:
        """(steps + 1, map dimension)"""

def validate(kind: str, value: Any) -> _Warnings: ...
def model_schema() -> str: ...
def model_warnings(model: Any) -> _Warnings: ...
def topology(model: Any) -> tuple[list[int], list[float], int, list[int]]: ...
def table_cache_stats() -> TableCacheStats: ...

@final
class StepStats:
    """What the stepping of a run did (counts)."""

    def __new__(
        cls,
        steps: int,
        substeps: int,
        newton_evaluations: int,
        max_evaluations: int,
        factorizations: int,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def steps(self) -> int:
        """accepted steps (of any size)"""
    @property
    def substeps(self) -> int:
        """steps taken at a halved size"""
    @property
    def newton_evaluations(self) -> int:
        """evaluations of all bearing laws in Newton iterations"""
    @property
    def max_evaluations(self) -> int:
        """the most evaluations in one accepted step"""
    @property
    def factorizations(self) -> int:
        """factorizations of the iteration matrix"""

@final
class TableCacheStats:
    """Where this process's finite-bearing force tables came from (counts)."""

    def __new__(
        cls,
        built: int,
        loaded: int,
        memory: int,
        rejected: int,
        unwritten: int,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def built(self) -> int:
        """tables built"""
    @property
    def loaded(self) -> int:
        """tables read from the cache folder"""
    @property
    def memory(self) -> int:
        """tables found in memory"""
    @property
    def rejected(self) -> int:
        """files rejected at a table's path"""
    @property
    def unwritten(self) -> int:
        """tables that could not be written"""

@final
class ContinuationBranch:
    """One continued branch (``continuation``): per point along the first axis."""

    def __new__(
        cls,
        kind: str,
        multiple: int,
        parent: int | None,
        end: str,
        end_reason: str,
        note: str,
        lost_unresolved: int,
        parameter: NDArray[np.float64],
        period: NDArray[np.float64],
        step: NDArray[np.float64],
        tangent_p: NDArray[np.float64],
        stable: list[bool],
        unstable: list[int],
        unresolved_unstable: list[int],
        iterations: list[int],
        trivial: NDArray[np.float64],
        spectrum_re: NDArray[np.float64],
        spectrum_im: NDArray[np.float64],
        resolved: NDArray[np.bool_],
        mode_frequency: NDArray[np.float64],
        state: NDArray[np.float64],
        measures: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def kind(self) -> str:
        """equilibrium, forced or limit_cycle"""
    @property
    def multiple(self) -> int:
        """revolutions of a forced orbit's map, a limit cycle's period multiple; 0: equilibria"""
    @property
    def parent(self) -> int | None:
        """the branch it was switched from"""
    @property
    def end(self) -> str:
        """why it ended, in words"""
    @property
    def end_reason(self) -> str:
        """range_end, max_points, lost, interrupted or rejoined"""
    @property
    def note(self) -> str:
        """where it started, when not at the start"""
    @property
    def lost_unresolved(self) -> int:
        """> 0: lost where modes the step does not resolve sit near the unit circle"""
    @property
    def parameter(self) -> NDArray[np.float64]:
        """per point"""
    @property
    def period(self) -> NDArray[np.float64]:
        """s, per point (NaN for equilibria)"""
    @property
    def step(self) -> NDArray[np.float64]:
        """arclength step to the point"""
    @property
    def tangent_p(self) -> NDArray[np.float64]:
        """the tangent's parameter component"""
    @property
    def stable(self) -> list[bool]: ...
    @property
    def unstable(self) -> list[int]:
        """multipliers/eigenvalues on the unstable side"""
    @property
    def unresolved_unstable(self) -> list[int]:
        """of them, modes the step does not resolve"""
    @property
    def iterations(self) -> list[int]:
        """corrector iterations"""
    @property
    def trivial(self) -> NDArray[np.float64]:
        """the trivial multiplier (re) of an autonomous orbit"""
    @property
    def spectrum_re(self) -> NDArray[np.float64]:
        """(points, modes)"""
    @property
    def spectrum_im(self) -> NDArray[np.float64]:
        """(points, modes)"""
    @property
    def resolved(self) -> NDArray[np.bool_]:
        """(points, modes)"""
    @property
    def mode_frequency(self) -> NDArray[np.float64]:
        """(points, modes), rad/s"""
    @property
    def state(self) -> NDArray[np.float64]:
        """(points, components)"""
    @property
    def measures(self) -> NDArray[np.float64]:
        """(points, nodes, 5): x max, x min, y max, y min, amplitude; m"""

@final
class ContinuationSpecial:
    """A located special point (``continuation``)."""

    def __new__(
        cls,
        kind: str,
        branch: int,
        point: int,
        parameter: float,
        period: float,
        state: NDArray[np.float64],
        spectrum_re: NDArray[np.float64],
        spectrum_im: NDArray[np.float64],
        critical: tuple[float, float],
        frequency: float,
        angle: float,
        refined: bool,
        child: int | None,
        criticality: str | None,
        branch_criticality: str | None,
        normal_form: float,
        normal_form_note: str,
        branch_coefficient: float,
        unstable_side: float,
        mode: tuple[str, str, float] | None,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def kind(self) -> str: ...
    @property
    def branch(self) -> int: ...
    @property
    def point(self) -> int: ...
    @property
    def parameter(self) -> float: ...
    @property
    def period(self) -> float:
        """s"""
    @property
    def state(self) -> NDArray[np.float64]: ...
    @property
    def spectrum_re(self) -> NDArray[np.float64]: ...
    @property
    def spectrum_im(self) -> NDArray[np.float64]: ...
    @property
    def critical(self) -> tuple[float, float]:
        """(re, im)"""
    @property
    def frequency(self) -> float:
        """rad/s"""
    @property
    def angle(self) -> float:
        """rad"""
    @property
    def refined(self) -> bool: ...
    @property
    def child(self) -> int | None: ...
    @property
    def criticality(self) -> str | None: ...
    @property
    def branch_criticality(self) -> str | None: ...
    @property
    def normal_form(self) -> float: ...
    @property
    def normal_form_note(self) -> str: ...
    @property
    def branch_coefficient(self) -> float: ...
    @property
    def unstable_side(self) -> float: ...
    @property
    def mode(self) -> tuple[str, str, float] | None:
        """(whirl, shape, frequency rad/s)"""

@final
class ContinuationUnresolved:
    """A stability change that could not be located."""

    def __new__(
        cls,
        kind: str,
        branch: int,
        point: int,
        lo: float,
        hi: float,
        reason: str,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def kind(self) -> str: ...
    @property
    def branch(self) -> int: ...
    @property
    def point(self) -> int: ...
    @property
    def lo(self) -> float: ...
    @property
    def hi(self) -> float: ...
    @property
    def reason(self) -> str: ...

@final
class ContinuationRun:
    """What ``continuation`` returns."""

    def __new__(
        cls,
        branches: list[ContinuationBranch],
        special_points: list[ContinuationSpecial],
        unresolved: list[ContinuationUnresolved],
        interrupted: bool,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def branches(self) -> list[ContinuationBranch]: ...
    @property
    def special_points(self) -> list[ContinuationSpecial]: ...
    @property
    def unresolved(self) -> list[ContinuationUnresolved]: ...
    @property
    def interrupted(self) -> bool: ...

@final
class Spectrum:
    """Eigenvalues (by decreasing real part) and eigenvectors of a linear system."""

    def __new__(
        cls,
        eig_re: NDArray[np.float64],
        eig_im: NDArray[np.float64],
        vectors_re: NDArray[np.float64],
        vectors_im: NDArray[np.float64],
        resolved: list[bool],
        tol: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def eig_re(self) -> NDArray[np.float64]:
        """1/s"""
    @property
    def eig_im(self) -> NDArray[np.float64]:
        """1/s"""
    @property
    def vectors_re(self) -> NDArray[np.float64]:
        """columns on (q, v)"""
    @property
    def vectors_im(self) -> NDArray[np.float64]:
        """columns on (q, v)"""
    @property
    def resolved(self) -> list[bool]:
        """within the solve's resolution"""
    @property
    def tol(self) -> NDArray[np.float64]:
        """half-width of each value's neutral band on Re lambda, 1/s (empty from pencil_eigen)"""

@final
class EquilibriumStability:
    """The static equilibrium at a speed and the spectrum linearized there."""

    def __new__(
        cls,
        q: NDArray[np.float64],
        spectrum: Spectrum,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...
    @property
    def q(self) -> NDArray[np.float64]:
        """m and rad"""
    @property
    def spectrum(self) -> Spectrum: ...

@final
class CoreRotor:
    def __new__(cls, model: Any) -> CoreRotor: ...
    @property
    def n_dof(self) -> int: ...
    @property
    def node_dof(self) -> list[int]: ...
    @property
    def node_positions(self) -> list[float]: ...
    @property
    def bearing_names(self) -> list[str]: ...
    def matrices(self) -> Matrices: ...
    def matrices_coo(self) -> MatricesCoo: ...
    def matrices_at(self, speed: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def bearing_dofs(self) -> list[tuple[int, int, int, int]]: ...
    def static_equilibrium(
        self, speed: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def coupling_load(self, phi: float, speed: float, accel: float) -> NDArray[np.float64]: ...
    def simulate(
        self,
        profile: dict[str, Any],
        options: dict[str, Any],
        initial: _State | None = None,
        callback: Callable[[float], bool | None] | None = None,
        currents: list[dict[str, Any] | None] | None = None,
    ) -> Run: ...

def bearing_eval(
    bearing: dict[str, Any],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    vx: NDArray[np.float64],
    vy: NDArray[np.float64],
    speed: NDArray[np.float64],
    jacobian: bool,
    current: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]: ...
def magnetic_force(
    bearing: dict[str, Any], x: float, y: float, ix: float, iy: float
) -> tuple[list[float], list[list[float]], list[list[float]]]: ...
def magnetic_linearization(bearing: dict[str, Any]) -> tuple[float, float]: ...
def bearing_pressure(
    bearing: dict[str, Any],
    x: float,
    y: float,
    vx: float,
    vy: float,
    speed: float,
    theta: NDArray[np.float64],
    z: float,
    current: float | None = None,
) -> NDArray[np.float64]: ...
def steady_points(
    models: list[Any],
    speeds: Sequence[float],
    initials: Sequence[_State | None],
    settings: dict[str, Any],
    threads: int = 0,
) -> list[SteadyPoint]: ...
def periodic_orbit(
    model: Any,
    speed: float,
    revolutions: int | None,
    steps: int,
    initial: _Vector | None = None,
    period_guess: float | None = None,
    tol: float = 1e-9,
    max_iter: int = 40,
    rho_inf: float = 1.0,
) -> Orbit: ...
def linear_stability(model: Any, speed: float) -> EquilibriumStability: ...
def pencil_eigen(
    m: NDArray[np.float64], d: NDArray[np.float64], k: NDArray[np.float64]
) -> Spectrum: ...
def continuation(
    model: Any,
    parameter: str,
    start: float,
    stop: float,
    options: dict[str, Any],
    build: Callable[[float], Any] | None = None,
    speed: float = 0.0,
    kind: str = "auto",
    initial: _Vector | None = None,
    initial_period: float | None = None,
    callback: Callable[[int, int, float, bool], bool | None] | None = None,
) -> ContinuationRun: ...

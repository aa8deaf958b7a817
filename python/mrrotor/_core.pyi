"""Type stubs of the compiled core (mrrotor._core).

Models, bearings, profiles and options are plain Python data (the ``model_dump()`` of the model
classes, dicts of options); every error raised is a class of :mod:`mrrotor.errors`.
"""

from collections.abc import Callable, Sequence
from typing import Any, Final, TypeAlias, final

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
    "ContactStates",
    "TableCacheStats",
    "bearing_eval",
    "contact_state",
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

    M: Final[NDArray[np.float64]]
    """mass, kg (kg m^2 on rotations)"""
    C: Final[NDArray[np.float64]]
    """damping, N s/m"""
    G: Final[NDArray[np.float64]]
    """gyroscopic matrix per rad/s of speed"""
    K: Final[NDArray[np.float64]]
    """stiffness, N/m"""
    W: Final[NDArray[np.float64]]
    """gravity load on every DOF, N"""
    def __new__(
        cls,
        M: NDArray[np.float64],
        C: NDArray[np.float64],
        G: NDArray[np.float64],
        K: NDArray[np.float64],
        W: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class MatricesCoo:
    """The linear part as coordinate triplets (values, rows, columns)."""

    M: Final[_Coo]
    C: Final[_Coo]
    G: Final[_Coo]
    K: Final[_Coo]
    W: Final[NDArray[np.float64]]
    """gravity load on every DOF, N"""
    n_dof: Final[int]
    def __new__(
        cls, M: _Coo, C: _Coo, G: _Coo, K: _Coo, W: NDArray[np.float64], n_dof: int
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class Run:
    """A time integration under a speed profile (``CoreRotor.simulate``)."""

    time: Final[NDArray[np.float64]]
    """s, per sample"""
    speed: Final[NDArray[np.float64]]
    """rad/s, per sample"""
    phi: Final[NDArray[np.float64]]
    """shaft angle, rad, per sample"""
    dofs: Final[list[int]]
    """the recorded global DOFs (the columns of q and v)"""
    nodes: Final[list[int]]
    """the recorded nodes"""
    q: Final[NDArray[np.float64]]
    """(samples, recorded DOFs), m and rad"""
    v: Final[NDArray[np.float64] | None]
    """(samples, recorded DOFs), m/s and rad/s; None unless asked for"""
    bearing_forces: Final[NDArray[np.float64] | None]
    """(samples, 2 per nonlinear bearing: fx, fy), N; None unless asked for"""
    final_time: Final[float]
    """s"""
    final_phi: Final[float]
    """rad"""
    final_q: Final[NDArray[np.float64]]
    """every DOF at the end"""
    final_v: Final[NDArray[np.float64]]
    """every DOF's velocity at the end"""
    stats: Final[StepStats]
    """what the stepping did"""
    error: Final[MrrotorError | None]
    """the error of a failed run (the rest is the response so far)"""
    interrupted: Final[bool]
    """stopped by Ctrl-C or the callback's False"""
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

@final
class SteadyPoint:
    """The steady response of one point of a sweep."""

    section: Final[NDArray[np.float64]]
    """Poincare section: (samples, nodes, 2) of x, y, m"""
    trace: Final[NDArray[np.float64]]
    """the recorded trace: (samples, nodes, 2) of x, y, m"""
    peaks: Final[NDArray[np.float64]]
    dt: Final[float]
    """time step, s"""
    trace_dt: Final[float]
    """sampling interval of the trace, s"""
    steps: Final[int]
    newton_evaluations: Final[int]
    final_time: Final[float]
    """s"""
    final_phi: Final[float]
    """shaft angle, rad"""
    final_q: Final[NDArray[np.float64]]
    final_v: Final[NDArray[np.float64]]
    error: Final[MrrotorError | None]
    """the error of a failed point (None: converged)"""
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

@final
class Orbit:
    """A periodic orbit found by shooting, its Floquet multipliers and its trajectory."""

    x0: Final[NDArray[np.float64]]
    """the map state at t0 = 0"""
    period: Final[float]
    """s"""
    multipliers_re: Final[NDArray[np.float64]]
    multipliers_im: Final[NDArray[np.float64]]
    trivial: Final[tuple[float, float] | None]
    """(re, im) of the trivial multiplier of an autonomous orbit"""
    stable: Final[bool]
    unstable: Final[int]
    """resolved multipliers outside the unit circle"""
    resolved: Final[list[bool]]
    mode_frequency: Final[NDArray[np.float64]]
    """rad/s, per multiplier"""
    unresolved_unstable: Final[int]
    critical: Final[tuple[str, float, float, float, float] | None]
    """(kind, re, im, modulus, angle), kind one of fold, period_doubling, neimark_sacker"""
    residual: Final[float]
    """the shooting's last scaled residual"""
    iterations: Final[int]
    monodromy: Final[NDArray[np.float64]]
    time: Final[NDArray[np.float64]]
    """s, steps + 1 samples"""
    phi: Final[NDArray[np.float64]]
    """shaft angle, rad"""
    states: Final[NDArray[np.float64]]
    """(steps + 1, map dimension)"""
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

def validate(kind: str, value: Any) -> _Warnings: ...
def model_schema() -> str: ...
def model_warnings(model: Any) -> _Warnings: ...
def topology(model: Any) -> tuple[list[int], list[float], int, list[int]]: ...
def table_cache_stats() -> TableCacheStats: ...

@final
class StepStats:
    """What the stepping of a run did (counts)."""

    steps: Final[int]
    """accepted steps (of any size)"""
    substeps: Final[int]
    """steps taken at a halved size"""
    newton_evaluations: Final[int]
    """evaluations of all bearing laws in Newton iterations"""
    max_evaluations: Final[int]
    """the most evaluations in one accepted step"""
    factorizations: Final[int]
    """factorizations of the iteration matrix"""
    def __new__(
        cls,
        steps: int,
        substeps: int,
        newton_evaluations: int,
        max_evaluations: int,
        factorizations: int,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class ContactStates:
    """The state of a contact ring along journal states (one entry per state)."""

    penetration: Final[NDArray[np.float64]]
    """m, negative when apart"""
    penetration_rate: Final[NDArray[np.float64]]
    """m/s"""
    normal_force: Final[NDArray[np.float64]]
    """N, >= 0"""
    friction_force: Final[NDArray[np.float64]]
    """N, along the tangent of positive rotation"""
    slip_velocity: Final[NDArray[np.float64]]
    """m/s"""
    def __new__(
        cls,
        penetration: NDArray[np.float64],
        penetration_rate: NDArray[np.float64],
        normal_force: NDArray[np.float64],
        friction_force: NDArray[np.float64],
        slip_velocity: NDArray[np.float64],
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class TableCacheStats:
    """Where this process's finite-bearing force tables came from (counts)."""

    built: Final[int]
    """tables built"""
    loaded: Final[int]
    """tables read from the cache folder"""
    memory: Final[int]
    """tables found in memory"""
    rejected: Final[int]
    """files rejected at a table's path"""
    unwritten: Final[int]
    """tables that could not be written"""
    def __new__(
        cls,
        built: int,
        loaded: int,
        memory: int,
        rejected: int,
        unwritten: int,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class ContinuationBranch:
    """One continued branch (``continuation``): per point along the first axis."""

    kind: Final[str]
    """equilibrium, forced or limit_cycle"""
    multiple: Final[int]
    """revolutions of a forced orbit's map, a limit cycle's period multiple; 0: equilibria"""
    parent: Final[int | None]
    """the branch it was switched from"""
    end: Final[str]
    """why it ended, in words"""
    end_reason: Final[str]
    """range_end, max_points, lost, interrupted or rejoined"""
    note: Final[str]
    """where it started, when not at the start"""
    lost_unresolved: Final[int]
    """> 0: lost where modes the step does not resolve sit near the unit circle"""
    parameter: Final[NDArray[np.float64]]
    """per point"""
    period: Final[NDArray[np.float64]]
    """s, per point (NaN for equilibria)"""
    step: Final[NDArray[np.float64]]
    """arclength step to the point"""
    tangent_p: Final[NDArray[np.float64]]
    """the tangent's parameter component"""
    stable: Final[list[bool]]
    unstable: Final[list[int]]
    """multipliers/eigenvalues on the unstable side"""
    unresolved_unstable: Final[list[int]]
    """of them, modes the step does not resolve"""
    iterations: Final[list[int]]
    """corrector iterations"""
    trivial: Final[NDArray[np.float64]]
    """the trivial multiplier (re) of an autonomous orbit"""
    spectrum_re: Final[NDArray[np.float64]]
    """(points, modes)"""
    spectrum_im: Final[NDArray[np.float64]]
    """(points, modes)"""
    resolved: Final[NDArray[np.bool_]]
    """(points, modes)"""
    mode_frequency: Final[NDArray[np.float64]]
    """(points, modes), rad/s"""
    state: Final[NDArray[np.float64]]
    """(points, components)"""
    measures: Final[NDArray[np.float64]]
    """(points, nodes, 5): x max, x min, y max, y min, amplitude; m"""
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

@final
class ContinuationSpecial:
    """A located special point (``continuation``)."""

    kind: Final[str]
    branch: Final[int]
    point: Final[int]
    parameter: Final[float]
    period: Final[float]
    """s"""
    state: Final[NDArray[np.float64]]
    spectrum_re: Final[NDArray[np.float64]]
    spectrum_im: Final[NDArray[np.float64]]
    critical: Final[tuple[float, float]]
    """(re, im)"""
    frequency: Final[float]
    """rad/s"""
    angle: Final[float]
    """rad"""
    refined: Final[bool]
    child: Final[int | None]
    criticality: Final[str | None]
    branch_criticality: Final[str | None]
    normal_form: Final[float]
    normal_form_note: Final[str]
    branch_coefficient: Final[float]
    unstable_side: Final[float]
    mode: Final[tuple[str, str, float] | None]
    """(whirl, shape, frequency rad/s)"""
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

@final
class ContinuationUnresolved:
    """A stability change that could not be located."""

    kind: Final[str]
    branch: Final[int]
    point: Final[int]
    lo: Final[float]
    hi: Final[float]
    reason: Final[str]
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

@final
class ContinuationRun:
    """What ``continuation`` returns."""

    branches: Final[list[ContinuationBranch]]
    special_points: Final[list[ContinuationSpecial]]
    unresolved: Final[list[ContinuationUnresolved]]
    interrupted: Final[bool]
    def __new__(
        cls,
        branches: list[ContinuationBranch],
        special_points: list[ContinuationSpecial],
        unresolved: list[ContinuationUnresolved],
        interrupted: bool,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

@final
class Spectrum:
    """Eigenvalues (by decreasing real part) and eigenvectors of a linear system."""

    eig_re: Final[NDArray[np.float64]]
    """1/s"""
    eig_im: Final[NDArray[np.float64]]
    """1/s"""
    vectors_re: Final[NDArray[np.float64]]
    """columns on (q, v)"""
    vectors_im: Final[NDArray[np.float64]]
    """columns on (q, v)"""
    resolved: Final[list[bool]]
    """within the solve's resolution"""
    tol: Final[NDArray[np.float64]]
    """half-width of each value's neutral band on Re lambda, 1/s (empty from pencil_eigen)"""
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

@final
class EquilibriumStability:
    """The static equilibrium at a speed and the spectrum linearized there."""

    q: Final[NDArray[np.float64]]
    """m and rad"""
    spectrum: Final[Spectrum]
    def __new__(
        cls,
        q: NDArray[np.float64],
        spectrum: Spectrum,
    ) -> Self: ...
    def __reduce__(self) -> tuple[type[Self], tuple[Any, ...]]: ...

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
def contact_state(
    bearing: dict[str, Any],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    vx: NDArray[np.float64],
    vy: NDArray[np.float64],
    speed: NDArray[np.float64],
) -> ContactStates: ...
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

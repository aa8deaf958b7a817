"""Type stubs of the compiled core (mrrotor._core).

Models, bearings, profiles and options are plain Python data (the ``model_dump()`` of the model
classes, dicts of options); every error raised is a class of :mod:`mrrotor.errors`.
"""

from collections.abc import Callable, Sequence
from typing import Any, TypeAlias, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CoreRotor",
    "bearing_eval",
    "bearing_pressure",
    "continuation",
    "linear_stability",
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

def validate(kind: str, value: Any) -> _Warnings: ...
def model_schema() -> str: ...
def model_warnings(model: Any) -> _Warnings: ...
def topology(model: Any) -> tuple[list[int], list[float], int, list[int]]: ...
def table_cache_stats() -> dict[str, int]: ...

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
    def matrices(self) -> dict[str, NDArray[np.float64]]: ...
    def matrices_coo(self) -> dict[str, Any]: ...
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
    ) -> dict[str, Any]: ...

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
) -> list[dict[str, Any]]: ...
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
) -> dict[str, Any]: ...
def linear_stability(
    model: Any, speed: float
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    list[bool],
    NDArray[np.float64],
]: ...
def pencil_eigen(
    m: NDArray[np.float64], d: NDArray[np.float64], k: NDArray[np.float64]
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    list[bool],
]: ...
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
) -> dict[str, Any]: ...

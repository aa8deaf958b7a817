"""Linear analyses: static equilibrium, linearization of nonlinear bearings, damped modes,
Campbell diagram and stability threshold, unbalance response, API 684 figures and mode shapes.

:mod:`.matrices` (equilibrium, linearized matrices) -> :mod:`.modes` (damped modes at a speed)
-> :mod:`.tracking` (Campbell diagram, stability threshold); :mod:`.response` (unbalance
response) -> :mod:`.api684`; :mod:`.shapes` (mode shapes); :mod:`.speeds` (speed arguments);
:mod:`.control` (the closed loop of magnetic bearings: its eigenvalues for :mod:`.modes`, its
dynamic stiffness for :mod:`.response`, the ISO 14839-3 sensitivity functions and margins)."""

from .api684 import (
    HALF_POWER,
    api684,
    half_power,
    required_separation_margin,
)
from .control import (
    ZONE_LIMITS,
    ClosedLoop,
    closed_loop,
    sensitivity,
    zone,
)
from .matrices import (
    COEFFS,
    SPARSE_MATRICES_DOF,
    linearized_matrices,
    static_equilibrium,
)
from .matrices import _dense_matrices as _dense_matrices
from .matrices import _equilibrium_state as _equilibrium_state
from .matrices import _sparse_matrices as _sparse_matrices
from .modes import (
    DENSE_MODAL_MAX_DOF,
    OVERDAMPED,
    ModalResult,
    Mode,
    mac,
    modal,
)
from .response import (
    MAX_UNBALANCE,
    MAX_UNBALANCES,
    unbalance_response,
)
from .response import _orbit as _orbit
from .shapes import (
    mode_shapes,
)
from .speeds import (
    MAX_CAMPBELL_SPEEDS,
    MAX_MODES,
    MAX_SPEEDS,
    RPM,
)
from .tracking import (
    campbell,
    stability_threshold,
)

__all__ = [
    "COEFFS",
    "ClosedLoop",
    "ZONE_LIMITS",
    "DENSE_MODAL_MAX_DOF",
    "HALF_POWER",
    "MAX_CAMPBELL_SPEEDS",
    "MAX_MODES",
    "MAX_SPEEDS",
    "MAX_UNBALANCE",
    "MAX_UNBALANCES",
    "ModalResult",
    "Mode",
    "OVERDAMPED",
    "RPM",
    "SPARSE_MATRICES_DOF",
    "api684",
    "campbell",
    "closed_loop",
    "half_power",
    "linearized_matrices",
    "mac",
    "modal",
    "mode_shapes",
    "required_separation_margin",
    "sensitivity",
    "stability_threshold",
    "static_equilibrium",
    "unbalance_response",
    "zone",
]

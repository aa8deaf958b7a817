"""mrrotor: nonlinear rotordynamics with a Rust core.

Timoshenko finite-element rotors on linear, short journal and magnetorheological squeeze-film
bearings, with rigid-coupling misalignment and unbalance; Newmark-Newton time integration and the
analyses that turn responses into insight (orbits, bifurcation, waterfall, run-up), plus linear
modal analysis. SI units throughout.
"""

from . import analysis, examples
from ._core import (
    ContactError,
    ConvergenceError,
    ModelError,
    SimulationError,
    StateError,
)
from ._core import __version__ as __version__
from .analysis.diagrams import run_up, waterfall
from .analysis.sweep import SteadyOptions, bifurcation, open_sweep
from .linear import ModalResult, Mode
from .model import (
    Disk,
    LinearBearing,
    Material,
    ModelWarning,
    MRBearing,
    RigidCoupling,
    Shaft,
    ShortBearing,
)
from .rotor import Rotor
from .simulate import Ramp, Tabulated

__all__ = [
    "ContactError",
    "ConvergenceError",
    "Disk",
    "LinearBearing",
    "MRBearing",
    "Material",
    "ModalResult",
    "Ramp",
    "SteadyOptions",
    "Tabulated",
    "analysis",
    "bifurcation",
    "open_sweep",
    "run_up",
    "save_netcdf",
    "waterfall",
    "Mode",
    "ModelError",
    "ModelWarning",
    "RigidCoupling",
    "Rotor",
    "Shaft",
    "ShortBearing",
    "SimulationError",
    "StateError",
    "examples",
]

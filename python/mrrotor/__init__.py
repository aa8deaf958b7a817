"""mrrotor: nonlinear rotordynamics with a Rust core.

Timoshenko finite-element rotors on linear, short journal and magnetorheological squeeze-film
bearings, with rigid-coupling misalignment and unbalance; Newmark-Newton time integration and the
analyses that turn responses into insight (orbits, bifurcation, waterfall, run-up), plus linear
modal analysis. SI units throughout.
"""

from . import analysis, errors, examples
from ._core import __version__ as __version__
from .analysis.diagrams import run_up, waterfall
from .analysis.sweep import SteadyOptions, bifurcation, open_sweep
from .errors import (
    ContactError,
    ConvergenceError,
    DivergenceError,
    InvalidStateError,
    ModelError,
    ModelWarning,
    MrrotorError,
    NewtonConvergenceError,
    SimulationContactError,
    SimulationError,
    StateError,
)
from .io import save_netcdf
from .linear import ModalResult, Mode
from .model import (
    Disk,
    Layer,
    LinearBearing,
    Material,
    MRBearing,
    PointMass,
    RigidCoupling,
    Shaft,
    ShortBearing,
    Support,
    TabulatedBearing,
)
from .rotor import Rotor
from .simulate import Ramp, Tabulated

__all__ = [
    "ContactError",
    "ConvergenceError",
    "Disk",
    "DivergenceError",
    "InvalidStateError",
    "Layer",
    "LinearBearing",
    "MRBearing",
    "Material",
    "ModalResult",
    "Mode",
    "ModelError",
    "ModelWarning",
    "MrrotorError",
    "NewtonConvergenceError",
    "PointMass",
    "Ramp",
    "RigidCoupling",
    "Rotor",
    "Shaft",
    "ShortBearing",
    "SimulationContactError",
    "SimulationError",
    "StateError",
    "SteadyOptions",
    "Support",
    "Tabulated",
    "TabulatedBearing",
    "analysis",
    "bifurcation",
    "errors",
    "examples",
    "open_sweep",
    "run_up",
    "save_netcdf",
    "waterfall",
]

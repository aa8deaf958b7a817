"""mrrotor: nonlinear rotordynamics with a Rust core.

Timoshenko finite-element rotors on linear, short and finite-length journal and
magnetorheological squeeze-film bearings, with rigid-coupling misalignment and unbalance;
Newmark-Newton time integration and the analyses that turn responses into insight (orbits,
bifurcation, waterfall, run-up), plus linear modal analysis. SI units throughout.
"""

from . import analysis, errors, examples
from ._core import __version__ as __version__
from .analysis.diagrams import run_up, waterfall
from .analysis.sweep import SteadyOptions, bifurcation, open_sweep
from .continuation import ContinuationResult, continuation, periodic_orbit
from .errors import (
    CacheWarning,
    ContactError,
    ConvergenceError,
    DivergenceError,
    InternalError,
    InvalidStateError,
    ModelError,
    ModelWarning,
    MrrotorError,
    NewtonConvergenceError,
    ShootingError,
    SimulationContactError,
    SimulationError,
    StateError,
)
from .io import save_netcdf
from .linear import ModalResult, Mode
from .model import (
    AxialGroove,
    BHCurve,
    CentringSpring,
    Disk,
    EndSeal,
    FiniteBearing,
    FiniteMRFilm,
    ForceTable,
    Layer,
    LinearBearing,
    MagneticCircuit,
    Material,
    MRBearing,
    MRFluid,
    PointMass,
    RigidCoupling,
    Shaft,
    ShortBearing,
    SqueezeFilmDamper,
    Support,
    TabulatedBearing,
)
from .rotor import Rotor
from .simulate import (
    CurrentBySpeed,
    CurrentRamp,
    CurrentStep,
    CurrentTable,
    Ramp,
    Tabulated,
    with_current,
)

__all__ = [
    "BHCurve",
    "CacheWarning",
    "CentringSpring",
    "AxialGroove",
    "ContactError",
    "ContinuationResult",
    "ConvergenceError",
    "CurrentBySpeed",
    "CurrentRamp",
    "CurrentStep",
    "CurrentTable",
    "Disk",
    "DivergenceError",
    "InternalError",
    "EndSeal",
    "FiniteBearing",
    "FiniteMRFilm",
    "ForceTable",
    "InvalidStateError",
    "Layer",
    "LinearBearing",
    "MRBearing",
    "MRFluid",
    "MagneticCircuit",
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
    "ShootingError",
    "ShortBearing",
    "SimulationContactError",
    "SimulationError",
    "SqueezeFilmDamper",
    "StateError",
    "SteadyOptions",
    "Support",
    "Tabulated",
    "TabulatedBearing",
    "analysis",
    "bifurcation",
    "continuation",
    "errors",
    "examples",
    "open_sweep",
    "periodic_orbit",
    "run_up",
    "save_netcdf",
    "waterfall",
    "with_current",
]

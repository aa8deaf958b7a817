"""The model layer: the pydantic model classes (:mod:`.parts`, :mod:`.mr_devices`,
:mod:`.bearings`, :mod:`.control`), the rotor (:mod:`.rotor`), model files (:mod:`.io`), ROSS
import (:mod:`.ross`) and the built-in rotors (:mod:`.examples`). Depends only on
:mod:`mrrotor.errors`, :mod:`mrrotor._core` and the small checks beside them."""

from .bearings import *  # noqa: F403
from .bearings import __all__ as _bearings_all
from .contact import ContactRing
from .control import MagneticBearing, PIDController, Sensor, StateSpaceController
from .mr_devices import (
    BHCurve,
    CentringSpring,
    EndSeal,
    MagneticCircuit,
    MRDamperFluid,
    MRFluid,
    SqueezeFilmDamper,
)
from .parts import *  # noqa: F403
from .parts import EQUILIBRIUM_MAX_ITER as EQUILIBRIUM_MAX_ITER
from .parts import EQUILIBRIUM_RTOL as EQUILIBRIUM_RTOL
from .parts import MAX_PRESSURE_POINTS as MAX_PRESSURE_POINTS
from .parts import __all__ as _parts_all
from .parts import _user_stacklevel as _user_stacklevel
from .rotor import Rotor

__all__ = [
    *_parts_all,
    *_bearings_all,
    "BHCurve",
    "MagneticBearing",
    "PIDController",
    "Sensor",
    "StateSpaceController",
    "CentringSpring",
    "ContactRing",
    "EndSeal",
    "MRDamperFluid",
    "MRFluid",
    "MagneticCircuit",
    "SqueezeFilmDamper",
    "Rotor",
]

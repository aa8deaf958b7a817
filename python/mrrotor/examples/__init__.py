"""Built-in rotors, shipped as model files (TOML) beside this module.

* :func:`misaligned_rotor`: the paper's Table 1 rotor (section 6.1): two equal shaft segments of
  three elements joined by a rigid coupling, on four identical short journal bearings.
* :func:`mr_rotor`: the paper's Table 2 rotor (section 6.2): one shaft of five elements with a
  98 kg disk at the right end, on two MR squeeze-film bearings.
* :func:`mr_damper_rotor`: a flexible rotor with a central disk on two MR squeeze-film dampers
  with centring springs: the coil current shifts the first critical speed and cuts its peak.
* :func:`overhung_rotor`: a small rotor on linear bearings with an overhung disk, for Campbell
  diagrams and tests.

The model files document every parameter the paper leaves out and why it was chosen.
"""

from __future__ import annotations

from importlib import resources

from ..io import read_toml

NAMES = ("misaligned_rotor", "mr_rotor", "mr_damper_rotor", "overhung_rotor")


def path(name: str):
    """Path of a built-in model file."""
    if name not in NAMES:
        raise ValueError(f"example = {name!r}: expected one of {NAMES}")
    return resources.files(__name__) / f"{name}.toml"


def load(name: str):
    """Load a built-in rotor by name."""
    with resources.as_file(path(name)) as p:
        return read_toml(p)


def misaligned_rotor():
    """The paper's Table 1 rotor (section 6.1); see ``misaligned_rotor.toml`` for the choices."""
    return load("misaligned_rotor")


def mr_rotor():
    """The paper's Table 2 rotor on MR bearings (section 6.2); see ``mr_rotor.toml``."""
    return load("mr_rotor")


def mr_damper_rotor():
    """A flexible rotor on two MR squeeze-film dampers (0..1 A); see ``mr_damper_rotor.toml``
    and docs/mr-devices.md for the parameters and their sources."""
    return load("mr_damper_rotor")


def overhung_rotor():
    """A steel shaft on two stiff linear bearings with an overhung disk (Campbell demo)."""
    return load("overhung_rotor")

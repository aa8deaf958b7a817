"""Built-in rotors, shipped as model files (TOML) beside this module.

* :func:`misaligned_rotor`: the paper's Table 1 rotor (section 6.1): two equal shaft segments of
  three elements joined by a rigid coupling, on four identical short journal bearings.
* :func:`mr_rotor`: the paper's Table 2 rotor (section 6.2): one shaft of five elements with a
  98 kg disk at the right end, on two MR squeeze-film bearings.
* :func:`mr_damper_rotor`: a flexible rotor with a central disk on two MR squeeze-film dampers
  with centring springs: the coil current shifts the first critical speed and cuts its peak.
* :func:`overhung_rotor`: a small rotor on linear bearings with an overhung disk, for Campbell
  diagrams and tests.
* :func:`rub_rotor`: a Jeffcott rotor with a contact ring around its disk, for rub.

The model files document every parameter the paper leaves out and why it was chosen. They are the
short-bearing reference, as in the paper; ``film="finite"`` (or :func:`with_film`) replaces each
film bearing by a :class:`~mrrotor.FiniteBearing` of the same geometry, viscosity and MR film on
the default 72 x 24 grid with Reynolds cavitation. On the command line the model
``misaligned_rotor:finite`` names that variant.
"""

from __future__ import annotations

import warnings
from importlib import resources

from ... import _bounds as bounds
from ...errors import ModelWarning
from ..io import read_toml

NAMES = ("misaligned_rotor", "mr_rotor", "mr_damper_rotor", "overhung_rotor", "rub_rotor")
FILMS = ("short", "finite")
"""Film models of the built-in rotors' journal bearings."""


def path(name: str):
    """Path of a built-in model file."""
    bounds.choice("name", name, NAMES)
    return resources.files(__name__) / f"{name}.toml"


def load(name: str, film: str = "short"):
    """Load a built-in rotor by name, with its film bearings as ``film`` ("short": as in the
    model file, "finite": see :func:`with_film`)."""
    bounds.choice("film", film, FILMS)
    with resources.as_file(path(name)) as p, warnings.catch_warnings():
        if film != "short":
            # the short-bearing L/D warning is about films that are replaced here
            warnings.filterwarnings("ignore", message=r".*short-bearing", category=ModelWarning)
        if name == "rub_rotor":
            # its shaft is light on purpose (the disk is the mass: a Jeffcott rotor)
            warnings.filterwarnings("ignore", message=r".*mass per length", category=ModelWarning)
        rotor = read_toml(p)
    return with_film(rotor, film)


def with_film(rotor, film: str, **finite):
    """A copy of ``rotor`` whose short and MR bearings use the ``film`` model: "short" returns the
    rotor as it is; "finite" replaces each by a :class:`~mrrotor.FiniteBearing` with the same
    node, radius, length, clearance and viscosity (and, for an MR bearing, the same MR film),
    with the keyword arguments ``finite`` (e.g. ``cavitation="gumbel"``, ``n_theta=96``)
    applied to every one. Linear and finite bearings are kept."""
    from ..bearings import FiniteBearing, FiniteMRFilm, MRBearing
    from ..parts import ShortBearing

    bounds.choice("film", film, FILMS)
    if film == "short":
        if finite:
            name = next(iter(finite))
            raise bounds.bad(name, finite[name], "only for film='finite'")
        return rotor
    films = [b for b in rotor.bearings if isinstance(b, ShortBearing | MRBearing)]
    if not films:
        raise bounds.bad("film", film, "the rotor has no short or MR bearing to replace")
    out = rotor.model_copy(deep=True)
    bearings = []
    for b in out.bearings:
        if isinstance(b, ShortBearing | MRBearing):
            geo = {k: getattr(b, k) for k in ("node", "radius", "length", "clearance", "viscosity")}
            if isinstance(b, MRBearing):
                keep = set(FiniteMRFilm.model_fields)
                geo["mr"] = FiniteMRFilm(**{k: v for k, v in b.model_dump().items() if k in keep})
            b = FiniteBearing(**geo, **finite)
        bearings.append(b)
    out.bearings = bearings
    return out


def misaligned_rotor(film: str = "short"):
    """The paper's Table 1 rotor (section 6.1); see ``misaligned_rotor.toml`` for the choices.
    ``film="finite"``: on finite-length bearings (L/D = 0.61) instead of short ones."""
    return load("misaligned_rotor", film)


def mr_rotor(film: str = "short"):
    """The paper's Table 2 rotor on MR bearings (section 6.2); see ``mr_rotor.toml``.
    ``film="finite"``: on finite-length MR bearings (L/D = 1.5) instead of short ones."""
    return load("mr_rotor", film)


def rub_rotor():
    """A Jeffcott rotor (2 kg disk on a light shaft, 137 rad/s) with a contact ring around its
    disk (50 um, 2e5 N/m, friction 0.05); see ``rub_rotor.toml`` and docs/contact.md."""
    return load("rub_rotor")


def mr_damper_rotor():
    """A flexible rotor on two MR squeeze-film dampers (0..1 A); see ``mr_damper_rotor.toml``
    and docs/mr-devices.md for the parameters and their sources."""
    return load("mr_damper_rotor")


def overhung_rotor():
    """A steel shaft on two stiff linear bearings with an overhung disk (Campbell demo)."""
    return load("overhung_rotor")

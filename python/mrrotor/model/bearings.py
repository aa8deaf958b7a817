"""The MR and the finite-length journal bearings (with grooves, an MR film, force tables) and the
union of every bearing kind (SI units)."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import (
    Field,
)

from .._strict import Real, Whole
from .contact import ContactRing
from .control import MagneticBearing
from .mr_devices import (
    MagneticCircuit,
    SqueezeFilmDamper,
)
from .parts import (
    MAX_PRESSURE_POINTS,
    LinearBearing,
    ShortBearing,
    TabulatedBearing,
    _JournalBearing,
    _Model,
)

__all__ = ["AxialGroove", "FiniteBearing", "FiniteMRFilm", "ForceTable", "MRBearing"]


class MRBearing(_JournalBearing):
    """Magnetorheological squeeze-film bearing: bi-viscous Bingham film plus magnetic pull.

    Apparent viscosity mu = mu_p below the critical shear rate tau0 / (mu_p - mu_f), else
    mu_f + tau0 / gd with gd = R |speed| / h; mu_p = ``plastic_viscosity_ratio`` * mu_f. Yield
    stress tau0 from the local field H = I N / (2 h): ``quadratic`` tau0 = A H^2 (A =
    ``yield_coefficient``, Pa m^2/A^2), ``power`` tau0 = A H^n, ``saturating`` tau0 = tau_s
    tanh(A H^2 / tau_s). Magnetic pull mu_m U_m^2 pi R L e / (c^2 - e^2)^1.5 towards the wall with
    the film permeability mu_m (H/m) and U_m = I N / 2 (``mmf="half_turns"``) or I N.

    Model limits: with the shear rate prescribed as R |speed| / h the steady MR force does not
    depend on speed, and at speed 0 the film viscosity is the plastic cap mu_p.
    """

    kind: Literal["mr"] = "mr"
    viscosity: Real
    """Newtonian (post-yield) viscosity mu_f, Pa s"""
    current: Real = 0.0
    """coil current I, A"""
    turns: Real = 570.0
    """coil turns N"""
    yield_coefficient: Real = 0.0
    """A in tau0 = A H^2 (Pa m^2 / A^2), or k of the power law"""
    plastic_viscosity_ratio: Real = 20.0
    """mu_p / mu_f, > 1"""
    permeability: Real = 4e-7 * np.pi
    """film magnetic permeability mu_0 mu_r, H/m"""
    yield_law: Literal["quadratic", "power", "saturating"] = "quadratic"
    yield_exponent: Real = 2.0
    """n of the power law"""
    yield_saturation: Real | None = None
    """tau_s of the saturating law, Pa (needed by it)"""
    mmf: Literal["half_turns", "full_turns"] = "half_turns"
    circuit: MagneticCircuit | None = None
    """magnetic circuit of the coil (iron path, saturation); None: the paper's local field
    H = I N / (2 h) and pull formula (``permeability``, ``mmf``), kept as the default for
    comparison with the reference paper. With a circuit, ``permeability`` and ``mmf`` are unused."""


MRBearing.model_rebuild()


class AxialGroove(_Model):
    """An axial supply groove of a :class:`FiniteBearing`: a strip over the full length, fixed in
    space, held at the bearing's ``supply_pressure``."""

    _host = "grooves"

    angle: Real
    """rad, centre of the groove from +x towards +y"""
    width: Real
    """rad, angular width (must cover at least one grid line)"""


class FiniteMRFilm(_Model):
    """The magnetorheological film of a :class:`FiniteBearing`: the constitutive laws of
    :class:`MRBearing` (bi-viscous Bingham film, yield stress from H = I N / (2 h), magnetic pull)
    with the bearing's ``viscosity`` as the post-yield viscosity mu_f."""

    _host = "mr"

    current: Real = 0.0
    """nominal coil current I, A (``simulate(currents=...)`` schedules it; at a current other
    than the nominal one the film is solved directly, without the force table)"""
    turns: Real = 570.0
    """coil turns N"""
    plastic_viscosity_ratio: Real = 20.0
    """mu_p / mu_f, > 1"""
    yield_law: Literal["quadratic", "power", "saturating"] = "quadratic"
    yield_coefficient: Real = 0.0
    """A in tau0 = A H^2 (Pa m^2 / A^2), or k of the power law"""
    yield_exponent: Real = 2.0
    """n of the power law"""
    yield_saturation: Real | None = None
    """tau_s of the saturating law, Pa (needed by it)"""
    permeability: Real = 4e-7 * np.pi
    """film magnetic permeability mu_0 mu_r, H/m (0: no magnetic pull)"""
    mmf: Literal["half_turns", "full_turns"] = "half_turns"


class ForceTable(_Model):
    """Sizes of the force table of a :class:`FiniteBearing` (see its ``table``)."""

    _host = "table"

    eccentricity_points: Whole = 56
    """nodes in the eccentricity ratio, graded towards the wall (8..1024)"""
    angle_points: Whole = 96
    """nodes in the angle between the eccentricity and the squeeze-wedge vector (8..1024)"""
    max_eccentricity: Real = 0.99
    """largest tabulated eccentricity ratio (<= 0.995); beyond it the film is solved directly"""


class FiniteBearing(_JournalBearing):
    """Finite-length 360-degree journal bearing: the 2-D Reynolds equation in (theta, z) with the
    wedge and squeeze terms of the moving journal, solved by finite volumes on ``n_theta`` x
    ``n_z`` cells (the symmetric half is solved), with the exact Jacobian of the discrete force.

    ``cavitation``: ``"reynolds"`` (default; Swift-Stieber: p >= 0 with zero pressure gradient
    where the film ruptures, the standard condition for plain journal bearings and the one of the
    Raimondi & Boyd and Lund tables) or ``"gumbel"`` (the full film with its negative pressures
    set to zero, the short bearing's pi-film condition; about 5x cheaper to solve). ``grooves``
    at ``supply_pressure`` (Pa); ``mr`` a magnetorheological film (:class:`FiniteMRFilm`).

    ``table``: ``"auto"`` (default) evaluates a Newtonian film without grooves (an MR film
    without current is one) from a force table over the reduced state (bicubic Hermite,
    built once per L/D, grid and cavitation model and cached on disk in ``$MRROTOR_CACHE_DIR``,
    else ``$XDG_CACHE_HOME/mrrotor``, else ``~/.cache/mrrotor``) and solves every other film
    directly; ``"off"`` always solves directly; a :class:`ForceTable` sets the table's sizes (a
    model error for a film that cannot be tabulated). ``force``, ``jacobian`` and everything
    built on them use the table when there is one. Tables are shared in memory within a
    process; a cache folder that cannot be written is said once by a
    :class:`mrrotor.CacheWarning` (see "The force-table cache" in docs/model-format.md; the
    folder is not a trust boundary).
    """

    kind: Literal["finite"] = "finite"
    viscosity: Real
    """dynamic viscosity, Pa s (the post-yield viscosity mu_f of an MR film)"""
    n_theta: Whole = 72
    """cells around the bearing (16..2048)"""
    n_z: Whole = 24
    """axial intervals over the full length (even, 4..512)"""
    cavitation: Literal["reynolds", "gumbel"] = "reynolds"
    grooves: list[AxialGroove] = []
    supply_pressure: Real = 0.0
    """gauge pressure in the grooves, Pa"""
    mr: FiniteMRFilm | None = None
    table: Literal["auto", "off"] | ForceTable = "auto"

    def pressure_field(self, x, y, vx=0.0, vy=0.0, speed=0.0, n_theta: int = 361, n_z: int = 41):
        """Film pressure (Pa, with the bearing's cavitation model) on a regular grid of
        ``n_theta`` angles over [0, 2 pi] and ``n_z`` axial positions over [-L/2, L/2]: an array
        of shape (n_z, n_theta), with the angles and positions (rad, m)."""
        from .. import _bounds as bounds

        n_theta = bounds.whole("n_theta", n_theta, 2, MAX_PRESSURE_POINTS)
        n_z = bounds.whole("n_z", n_z, 1, MAX_PRESSURE_POINTS)
        if n_theta * n_z > MAX_PRESSURE_POINTS:
            raise bounds.bad(
                "n_theta",
                n_theta,
                f"n_theta x n_z = {n_theta * n_z} points: at most {MAX_PRESSURE_POINTS}",
            )
        theta = np.linspace(0.0, 2 * np.pi, n_theta)
        z = np.linspace(-0.5 * self.length, 0.5 * self.length, n_z)
        p = np.array([self.pressure(x, y, vx, vy, speed, theta=theta, z=float(zk)) for zk in z])
        return p, theta, z


Bearing = Annotated[
    LinearBearing
    | ShortBearing
    | MRBearing
    | FiniteBearing
    | SqueezeFilmDamper
    | TabulatedBearing
    | ContactRing
    | MagneticBearing,
    Field(discriminator="kind"),
]

"""Model classes of MR devices beyond the MR journal bearing: the squeeze-film damper with its
centring spring, the magnetic circuit of a coil and its B-H curves (SI units).

A squeeze-film damper is a non-rotating film around the outer ring of a rolling bearing, in
parallel with a centring spring (squirrel cage). It acts on its node relative to ground, or
relative to a support mass (``support = k``: a flexible pedestal): put it on a light node (the
outer ring) joined to the shaft by a stiff linear bearing (the rolling bearing), see
docs/mr-devices.md. The film is Newtonian, or an MR fluid whose yield stress
follows the field of the coil's magnetic circuit.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from .. import _bounds as bounds
from .._strict import Flag, Real, Whole
from ..errors import ModelError
from .parts import SupportIndex, _BearingBase, _Model


# -- B-H curves ---------------------------------------------------------------------------------
class _Curve(_Model):
    _kind = "bh_curve"


class LinearCurve(_Curve):
    """B = mu_0 mu_r H."""

    curve: Literal["linear"] = "linear"
    relative_permeability: Real
    """mu_r, >= 1"""


class FroehlichKennellyCurve(_Curve):
    """Froehlich-Kennelly saturation: B = mu_0 H + J_s H / (|H| + H_k), H_k = J_s / (mu_0 (mu_r -
    1)): initial relative permeability mu_r, saturation polarization J_s (T)."""

    curve: Literal["froehlich_kennelly"] = "froehlich_kennelly"
    relative_permeability: Real
    """initial mu_r, > 1"""
    saturation_polarization: Real
    """J_s, T, in (0, 10]"""


class TableCurve(_Curve):
    """A measured first-magnetization curve through (H_i A/m, B_i T) from (0, 0), both strictly
    increasing; beyond the last point B grows as mu_0 H (the table should reach saturation)."""

    curve: Literal["table"] = "table"
    field: list[Real]
    """H, A/m"""
    flux_density: list[Real]
    """B, T"""


Curve = Annotated[LinearCurve | FroehlichKennellyCurve | TableCurve, Field(discriminator="curve")]


class BHCurve:
    """Constructors of the B-H curves of a magnetic circuit's iron and fluid."""

    @staticmethod
    def linear(relative_permeability: float) -> LinearCurve:
        """B = mu_0 mu_r H."""
        return LinearCurve(relative_permeability=relative_permeability)

    @staticmethod
    def froehlich_kennelly(
        relative_permeability: float, saturation_polarization: float
    ) -> FroehlichKennellyCurve:
        """Saturating curve of initial permeability mu_r and saturation polarization J_s (T)."""
        return FroehlichKennellyCurve(
            relative_permeability=relative_permeability,
            saturation_polarization=saturation_polarization,
        )

    @staticmethod
    def table(field, flux_density) -> TableCurve:
        """Measured curve: H (A/m) and B (T) from (0, 0), strictly increasing."""
        # the model's strict numbers check every entry (a string or a boolean is refused)
        as_list = lambda v: v.tolist() if hasattr(v, "tolist") else v  # noqa: E731
        return TableCurve(field=as_list(field), flux_density=as_list(flux_density))


# -- magnetic circuit ---------------------------------------------------------------------------
class MagneticCircuit(_Model):
    """The magnetic circuit of an MR device's coil: ``gaps`` film gaps in series with an iron
    path, per flux tube. Ampere's law N I = gaps h H_f(h) + l_fe H_fe with flux continuity
    B_f = a B_fe (a = ``iron_area_ratio``) gives the field in the film at every film thickness
    h, with saturation of the iron and of the fluid; the magnetic pull is the Maxwell stress over
    the pole faces (see docs/physics.md)."""

    _kind = "circuit"
    gaps: Whole = 2
    """film gaps crossed in series (2 for a coil between two pole rings)"""
    pole_length: Real
    """axial length of the pole face of one gap, m"""
    iron_length: Real = 0.0
    """mean iron path length of a flux tube, m (0: ideal iron)"""
    iron_area_ratio: Real = 1.0
    """iron cross-section over the pole-face area of one gap, -"""
    iron: Curve = LinearCurve(relative_permeability=1000.0)
    """B-H curve of the iron"""
    fluid: Curve
    """B-H curve of the fluid in the film"""


# -- squeeze-film damper --------------------------------------------------------------------------
class OpenEnds(_Model):
    """Open film ends: the short-length film."""

    seal: Literal["open"] = "open"


class SealedEnds(_Model):
    """Tight end seals: no end flow (the long-film damping level)."""

    seal: Literal["sealed"] = "sealed"


class ClearanceSeal(_Model):
    """A clearance seal (piston ring) at each end: radial ``gap`` and axial ``length`` (m)."""

    seal: Literal["clearance"] = "clearance"
    gap: Real
    """m"""
    length: Real
    """m"""


Seal = Annotated[OpenEnds | SealedEnds | ClearanceSeal, Field(discriminator="seal")]


class EndSeal:
    """Constructors of the damper's end seals."""

    @staticmethod
    def open() -> OpenEnds:
        return OpenEnds()

    @staticmethod
    def sealed() -> SealedEnds:
        return SealedEnds()

    @staticmethod
    def clearance(gap: float, length: float) -> ClearanceSeal:
        """Clearance seal of radial gap ``gap`` (m) and axial length ``length`` (m)."""
        return ClearanceSeal(gap=gap, length=length)


class CentringSpring(_Model):
    """Centring spring (squirrel cage) in parallel with the film: F = F_0 - k q - c q' on the
    damper journal."""

    stiffness: Real = 0.0
    """N/m"""
    damping: Real = 0.0
    """structural damping, N s/m"""
    preload_x: Real = 0.0
    """N, force on the journal at the damper centre (e.g. +W along y to centre a weight W)"""
    preload_y: Real = 0.0
    """N"""


class MRFluid(_Model):
    """An MR fluid: bi-viscous Bingham law with the cap mu_p = ``plastic_viscosity_ratio`` mu_f
    (mu_f the device's ``viscosity``) and the yield stress tau0(H) of the field H (A/m):
    ``quadratic`` A H^2, ``power`` A H^n, ``saturating`` tau_s tanh(A H^2 / tau_s)."""

    plastic_viscosity_ratio: Real = 20.0
    """mu_p / mu_f, > 1"""
    yield_law: Literal["quadratic", "power", "saturating"] = "quadratic"
    yield_coefficient: Real = 0.0
    """A, Pa m^2/A^2 (or of the power law)"""
    yield_exponent: Real = 2.0
    """n of the power law"""
    yield_saturation: Real | None = None
    """tau_s of the saturating law, Pa"""


class MRDamperFluid(MRFluid):
    """The MR fluid and the coil of a damper (the model-file form of ``SqueezeFilmDamper.mr``)."""

    turns: Real
    """coil turns N"""
    current: Real = 0.0
    """nominal coil current, A"""
    circuit: MagneticCircuit
    magnetic_pull: Flag = True
    """include the pull of the poles"""


_FILMS = {"pi": "pi_film", "full": "full_film"}
_COIL = ("turns", "current", "circuit", "magnetic_pull")


class SqueezeFilmDamper(_BearingBase):
    """Squeeze-film damper with its centring spring, Newtonian or MR, on ``node`` relative to
    ground, or to support mass ``support`` (the film and the spring act on the ring's motion
    relative to it, and opposite on it; see the module docs for the topology).

    Short non-rotating film of journal radius R, land length L and clearance c (m), viscosity
    mu_f (Pa s). ``film``: ``"pi"`` (Gumbel, cavitated half film, the default) or ``"full"`` (no
    cavitation: pressurised supply). ``seal``: ``"open"``, ``"sealed"`` or
    :meth:`EndSeal.clearance`. The centring spring: ``centring_stiffness`` (N/m),
    ``centring_damping`` (N s/m), ``preload_x``, ``preload_y`` (N). An MR damper takes
    ``fluid=MRFluid(...)`` with the coil ``turns``, ``current`` (A), ``circuit`` (a
    :class:`MagneticCircuit`) and ``magnetic_pull``. The model-file fields ``cavitation``,
    ``end_seal``, ``centring_spring`` and ``mr`` are accepted as well.

    Model limits: short length (L/D <= 0.5), no fluid inertia, isoviscous; the bi-viscous cap
    mu_p bounds the MR damping when the film is fully pre-yield (docs/mr-devices.md).
    """

    kind: Literal["squeeze_film_damper"] = "squeeze_film_damper"
    support: SupportIndex | None = None
    """support mass the damper housing sits on (None: ground)"""
    radius: Real
    """damper journal radius R, m"""
    length: Real
    """film land length L, m"""
    clearance: Real
    """radial clearance c, m"""
    viscosity: Real
    """viscosity, Pa s (MR fluid: the field-free mu_f)"""
    cavitation: Literal["pi_film", "full_film"] = "pi_film"
    end_seal: Seal = OpenEnds()
    centring_spring: CentringSpring = CentringSpring()
    mr: MRDamperFluid | None = None
    """the MR fluid and coil; None: a Newtonian damper"""

    @model_validator(mode="before")
    @classmethod
    def _convenience(cls, data: Any):
        if not isinstance(data, dict):
            return data
        d = dict(data)
        if "film" in d:
            film = d.pop("film")
            if not isinstance(film, str) or film not in _FILMS:
                raise ModelError(
                    f"film = {film!r}: expected 'pi' or 'full'",
                    field="film",
                    value=repr(film),
                    reason="expected 'pi' or 'full'",
                )
            d["cavitation"] = _FILMS[film]
        if "seal" in d:
            seal = d.pop("seal")
            d["end_seal"] = {"seal": seal} if isinstance(seal, str) else seal
        spring = {
            k: d.pop(f"centring_{k}" if k in ("stiffness", "damping") else k)
            for k in ("stiffness", "damping", "preload_x", "preload_y")
            if (f"centring_{k}" if k in ("stiffness", "damping") else k) in d
        }
        if spring:
            d["centring_spring"] = spring
        coil = {k: d.pop(k) for k in _COIL if k in d}
        if "fluid" in d:
            fluid = d.pop("fluid")
            if fluid is not None:
                if not isinstance(fluid, _Model | dict):
                    reason = "expected an MRFluid (or None: a Newtonian damper)"
                    raise bounds.bad("fluid", fluid, reason)
                fl = fluid.model_dump() if isinstance(fluid, _Model) else dict(fluid)
                d["mr"] = {**fl, **coil}
                coil = {}
        if coil:
            reason = "a coil needs an MR fluid: give fluid=MRFluid(...)"
            name = next(iter(coil))
            raise ModelError(f"{name}: {reason}", field=name, reason=reason)
        return d

    @property
    def current(self) -> float:
        """Nominal coil current, A (0 for a Newtonian damper)."""
        return 0.0 if self.mr is None else self.mr.current

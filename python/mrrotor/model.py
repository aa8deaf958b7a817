"""Model classes: materials, shafts, disks, couplings, bearings and the rotor (SI units).

Every class validates its fields with pydantic on construction and on assignment: an invalid
value raises ``ValueError`` (``pydantic.ValidationError`` is a subclass) whose message names the
field and the value. Cross-field problems (a node that does not exist, a coupling count that does
not match the shafts) raise :class:`ModelError`, also a ``ValueError``.
"""

from __future__ import annotations

import json
import warnings
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, NonNegativeInt, model_validator

from . import _core
from ._core import ModelError

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]

DIRECTIONS = ("x", "y", "rx", "ry")


class ModelWarning(UserWarning):
    """A valid model outside the range where a physical approximation holds well."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class Material(_Model):
    """Isotropic elastic material."""

    density: Positive
    """kg/m^3"""
    youngs_modulus: Positive
    """Pa"""
    poisson_ratio: Annotated[float, Field(gt=-1.0, lt=0.5)]
    """-"""

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


def _per_element(value: Any, n: int, field: str) -> list:
    if isinstance(value, list):
        if len(value) != n:
            raise ModelError(f"{field}: {len(value)} values given for {n} elements: {value!r}")
        return list(value)
    return [value] * n


class Shaft(_Model):
    """A shaft segment of Timoshenko beam elements, left to right (stepped: per-element values).

    ``outer_diameters``, ``inner_diameters`` and ``material`` take one value for every element or
    a list with one value per element. Lengths and diameters in m.
    """

    element_lengths: Annotated[list[Positive], Field(min_length=1)]
    outer_diameters: Positive | list[Positive]
    inner_diameters: NonNegative | list[NonNegative] = 0.0
    material: Material | list[Material]

    @model_validator(mode="after")
    def _check(self) -> Shaft:
        n = len(self.element_lengths)
        do = _per_element(self.outer_diameters, n, "outer_diameters")
        di = _per_element(self.inner_diameters, n, "inner_diameters")
        _per_element(self.material, n, "material")
        for i, (a, b) in enumerate(zip(di, do, strict=True)):
            if a >= b:
                raise ModelError(
                    f"inner_diameters[{i}] = {a!r} must be smaller than "
                    f"outer_diameters[{i}] = {b!r}"
                )
        return self

    @property
    def n_elements(self) -> int:
        return len(self.element_lengths)

    @property
    def length(self) -> float:
        """Total length, m."""
        return float(sum(self.element_lengths))

    def _core_dict(self) -> dict:
        n = self.n_elements
        do = _per_element(self.outer_diameters, n, "outer_diameters")
        di = _per_element(self.inner_diameters, n, "inner_diameters")
        mat = _per_element(self.material, n, "material")
        return {
            "elements": [
                {
                    "length": self.element_lengths[i],
                    "outer_diameter": do[i],
                    "inner_diameter": di[i],
                    "material": mat[i].model_dump(),
                }
                for i in range(n)
            ]
        }


class Disk(_Model):
    """Rigid disk lumped at a node; unbalance in kg m at angle ``unbalance_phase`` (rad)."""

    node: NonNegativeInt
    mass: NonNegative
    """kg"""
    polar_inertia: NonNegative = 0.0
    """kg m^2"""
    diametral_inertia: NonNegative = 0.0
    """kg m^2"""
    unbalance: Finite = 0.0
    """kg m"""
    unbalance_phase: Finite = 0.0
    """rad"""


class RigidCoupling(_Model):
    """Rigid coupling joining shaft i and shaft i + 1, with flange misalignment.

    The radial offset (m) and the angular misalignment (rad) turn with the shaft, starting at the
    phases ``radial_phase`` and ``angular_phase`` (rad) at shaft angle 0 (SPEC 4).
    """

    mass: NonNegative = 0.0
    """kg"""
    polar_inertia: NonNegative = 0.0
    """kg m^2"""
    diametral_inertia: NonNegative = 0.0
    """kg m^2"""
    radial_offset: Finite = 0.0
    """m"""
    radial_phase: Finite = 0.0
    """rad"""
    angular_offset: Finite = 0.0
    """rad"""
    angular_phase: Finite = 0.0
    """rad"""


class _BearingBase(_Model):
    node: NonNegativeInt

    def _core_dict(self) -> dict:
        return self.model_dump()

    def _eval(self, x, y, vx, vy, speed, jacobian: bool):
        arrs = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, y, vx, vy, speed)))
        shape = arrs[0].shape
        flat = [np.ascontiguousarray(a.ravel()) for a in arrs]
        spec = json.dumps(self._core_dict())
        f, j = _core.bearing_eval(spec, *flat, jacobian)
        return f.reshape(*shape, 2), (None if j is None else j.reshape(*shape, 2, 4))

    def force(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> np.ndarray:
        """Force of the film on the journal (N), shape ``(..., 2)`` = (Fx, Fy).

        Journal position x, y (m) relative to the bearing centre, velocity vx, vy (m/s), shaft
        speed (rad/s). Arrays broadcast.
        """
        return self._eval(x, y, vx, vy, speed, False)[0]

    def jacobian(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> np.ndarray:
        """d(Fx, Fy)/d(x, y, vx, vy), shape ``(..., 2, 4)`` (N/m and N s/m)."""
        return self._eval(x, y, vx, vy, speed, True)[1]

    def pressure(self, x, y, vx=0.0, vy=0.0, speed=0.0, theta=None, z=0.0) -> np.ndarray:
        """Film pressure (Pa, Gumbel: negative pressures are zero) at the angles ``theta`` (rad,
        from +x towards +y; default 361 points around) and axial position ``z`` (m from the
        mid-plane)."""
        if isinstance(self, LinearBearing):
            raise ValueError("a linear bearing has no film pressure")
        th = np.linspace(0, 2 * np.pi, 361) if theta is None else np.atleast_1d(theta)
        th = np.ascontiguousarray(th, dtype=float)
        args = (float(x), float(y), float(vx), float(vy), float(speed))
        return _core.bearing_pressure(json.dumps(self._core_dict()), *args, th, float(z))

    def equilibrium(self, load: float, speed: float, angle: float = -np.pi / 2) -> np.ndarray:
        """Journal position (x, y) in m where the film carries a static ``load`` (N) acting on
        the journal along ``angle`` (rad; default -pi/2: a weight along -y) at ``speed``
        (rad/s). Damped Newton with the analytic Jacobian, from the centre."""
        from ._core import ConvergenceError

        c = getattr(self, "clearance", None)
        if c is None:
            raise ValueError("a linear bearing has no clearance")
        if not (np.isfinite(load) and load > 0):
            raise ValueError(f"load = {load!r} must be finite and > 0 (N)")
        w_ext = load * np.array([np.cos(angle), np.sin(angle)])
        q = 0.3 * c * np.array([np.cos(angle), np.sin(angle)])
        for _ in range(200):
            f = self.force(*q, 0.0, 0.0, speed) + w_ext
            J = self.jacobian(*q, 0.0, 0.0, speed)[:, :2]
            dq = -np.linalg.solve(J, f)
            while np.hypot(*(q + dq)) > 0.99 * c:
                dq *= 0.5
            q = q + dq
            if np.abs(dq).max() < 1e-13 * c:
                return q
        raise ConvergenceError(f"no film equilibrium for load {load} N at speed {speed} rad/s")

    def coefficients(self, x, y, speed) -> dict[str, float]:
        """Linearized stiffness (N/m) and damping (N s/m) coefficients at a journal position.

        k_ij = -dF_i/dq_j, c_ij = -dF_i/dv_j (the force is that ON the journal).
        """
        j = self.jacobian(x, y, 0.0, 0.0, speed)
        names = {}
        for a, ia in (("x", 0), ("y", 1)):
            for b, ib in (("x", 0), ("y", 1)):
                names[f"k{a}{b}"] = float(-j[ia, ib])
                names[f"c{a}{b}"] = float(-j[ia, 2 + ib])
        return names


class LinearBearing(_BearingBase):
    """Linear bearing: F = -K q - C q' on the node's x, y DOFs (N/m, N s/m)."""

    kind: Literal["linear"] = "linear"
    kxx: Finite = 0.0
    kxy: Finite = 0.0
    kyx: Finite = 0.0
    kyy: Finite = 0.0
    cxx: Finite = 0.0
    cxy: Finite = 0.0
    cyx: Finite = 0.0
    cyy: Finite = 0.0


class _JournalGeometry(_BearingBase):
    radius: Positive
    """journal radius R, m"""
    length: Positive
    """axial length L, m"""
    clearance: Positive
    """radial clearance c, m"""
    viscosity: Positive
    """dynamic viscosity, Pa s (the Newtonian viscosity mu_f of an MR fluid)"""

    @model_validator(mode="after")
    def _short_bearing_range(self):
        if self.length / (2.0 * self.radius) > 0.5:
            warnings.warn(
                f"bearing at node {self.node}: L/D = {self.length / (2 * self.radius):.3g} > 0.5, "
                "the short-bearing approximation weakens",
                ModelWarning,
                stacklevel=2,
            )
        if self.clearance >= self.radius:
            raise ModelError(f"clearance = {self.clearance!r} must be smaller than radius")
        return self


class ShortBearing(_JournalGeometry):
    """Short (Ocvirk) journal bearing, Newtonian film, Gumbel (pi-film) condition.

    The squeeze terms are kept and the positive-pressure half circle moves with the journal
    velocity; forces and Jacobians are closed form.
    """

    kind: Literal["short"] = "short"


class MRBearing(_JournalGeometry):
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
    current: Finite = 0.0
    """coil current I, A"""
    turns: NonNegative = 570.0
    """coil turns N"""
    yield_coefficient: NonNegative = 0.0
    """A in tau0 = A H^2 (Pa m^2 / A^2), or k of the power law"""
    plastic_viscosity_ratio: Annotated[float, Field(gt=1.0, allow_inf_nan=False)] = 20.0
    """mu_p / mu_f"""
    permeability: NonNegative = 4e-7 * np.pi
    """film magnetic permeability mu_0 mu_r, H/m"""
    yield_law: Literal["quadratic", "power", "saturating"] = "quadratic"
    yield_exponent: Positive = 2.0
    """n of the power law"""
    yield_saturation: Positive | None = None
    """tau_s of the saturating law, Pa"""
    mmf: Literal["half_turns", "full_turns"] = "half_turns"

    @model_validator(mode="after")
    def _law(self) -> MRBearing:
        if self.yield_law == "saturating" and self.yield_saturation is None:
            raise ModelError("yield_saturation = None: the saturating yield law needs it (Pa)")
        return self

    def _core_dict(self) -> dict:
        d = self.model_dump(
            exclude={"yield_coefficient", "yield_law", "yield_exponent", "yield_saturation"}
        )
        law: dict[str, Any] = {"law": self.yield_law, "coefficient": self.yield_coefficient}
        if self.yield_law == "power":
            law["exponent"] = self.yield_exponent
        elif self.yield_law == "saturating":
            law["saturation"] = self.yield_saturation
        d["yield_law"] = law
        return d


Bearing = Annotated[LinearBearing | ShortBearing | MRBearing, Field(discriminator="kind")]

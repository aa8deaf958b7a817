"""Model classes: materials, shafts, disks, couplings and bearings (SI units).

The classes are the typed, documented front end of the model that the Rust core owns: pydantic
checks the field types and fills in the defaults, then the core validates the values (ranges,
list lengths, cross-field rules), on construction and on every assignment. Any invalid input
raises :class:`mrrotor.ModelError` (a ``ValueError``) whose message names the field and the
value, e.g. ``shafts[0].element_lengths[0] = nan: must be finite and > 0``. A value changed in
place (``rotor.shafts[0].element_lengths[0] = x``) is checked by the core when the model is used.
Valid but implausible values (a modulus in GPa, L/D > 0.5 for a short bearing) give a
:class:`mrrotor.ModelWarning`.
"""

from __future__ import annotations

import contextvars
import json
import operator
import os
import sys
import types
import warnings
from contextlib import contextmanager
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    PrivateAttr,
    ValidationError,
    model_validator,
)
from pydantic_core import ErrorDetails

from .. import _core
from .._strict import Flag, Real, Whole
from ..errors import ConvergenceError, ModelError, ModelWarning, MrrotorError, StateError

DIRECTIONS = ("x", "y", "rx", "ry")

__all__ = [
    "DIRECTIONS",
    "Disk",
    "Layer",
    "LinearBearing",
    "Material",
    "ModelWarning",
    "PointMass",
    "RigidCoupling",
    "Shaft",
    "ShortBearing",
    "Support",
    "TabulatedBearing",
]


def _index(what: str):
    def check(value: Any) -> int:
        """Indices are integers >= 0: 2.5 (or 2.0, "2", True, -1) is refused, never truncated
        or counted from the end."""
        if isinstance(value, bool | np.bool_) or not hasattr(value, "__index__"):
            raise ValueError(f"a {what} index is an integer")
        i = operator.index(value)
        if i < 0:
            raise ValueError(f"a {what} index is an integer >= 0")
        return i

    return check


_node = _index("node")
NodeIndex = Annotated[int, BeforeValidator(_node)]
"""A node number (0-based, from the left end)."""
SupportIndex = Annotated[int, BeforeValidator(_index("support"))]
"""An index into ``Rotor.supports``."""


def _path(loc: tuple) -> str:
    """pydantic's location ('shafts', 0, 'short', 'radius') as a model path (shafts[0].radius).
    The tags of a union (a bearing kind, 'float', 'list[float]') are not part of the path."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif i > 0 and _is_tag(part):
            continue
        else:
            out += f".{part}" if out else str(part)
    return out


def _is_tag(part: str) -> bool:
    """A union member's tag: a bearing kind, or a type ('list[...]', 'function-before[...]'),
    which is no identifier (field names are)."""
    return part in _UNION_TAGS or not part.isidentifier()


def _depth(err: ErrorDetails) -> int:
    return sum(1 for i, p in enumerate(err["loc"]) if isinstance(p, int) or not (i and _is_tag(p)))


def _schema_tags() -> set[str]:
    """The tag values of the model's tagged unions (bearing kinds, B-H curves, end seals), read
    from the core's schema of the model: the alternatives of a union that carry a constant
    property (``{"kind": "short", ...}``)."""
    tags: set[str] = set()

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            for key in ("oneOf", "anyOf"):
                for branch in node.get(key, []):
                    props = branch.get("properties", {}) if isinstance(branch, dict) else {}
                    for prop in props.values():
                        if isinstance(prop, dict) and isinstance(prop.get("const"), str):
                            tags.add(prop["const"])
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(json.loads(_core.model_schema()))
    return tags


# pydantic's labels of the members of plain (untagged) unions, as they appear in an error's loc
_UNION_MEMBERS = {
    "float",
    "list[float]",
    "Material",
    "list[Material]",
    "ForceTable",
    "literal['auto','off']",
}
_UNION_TAGS = _schema_tags() | _UNION_MEMBERS


def _model_error(e: ValidationError) -> ModelError:
    """The most specific problem of a pydantic error (the deepest path: ``lengths[1]`` of a
    list rather than the number the union also tried) as a ModelError (the core's, if it was
    one)."""
    err = max(e.errors(), key=_depth)
    prefix = _path(tuple(err["loc"]))
    cause = (err.get("ctx") or {}).get("error")
    if isinstance(cause, MrrotorError):
        if not isinstance(cause, ModelError):
            return cause  # type: ignore[return-value]
        field = ".".join(p for p in (prefix, cause.field or "") if p).replace(".[", "[")
        value, reason = cause.value or "", cause.reason or cause.message
    else:
        field = prefix or "model"
        value = "" if err["type"] == "missing" else repr(err.get("input"))
        reason = err["msg"].removeprefix("Value error, ")
    message = f"{field} = {value}: {reason}" if value else f"{field}: {reason}"
    return ModelError(message, field=field, value=value, reason=reason)


@contextmanager
def _model_errors():
    try:
        yield
    except ValidationError as e:
        raise _model_error(e) from None


_VALIDATING: contextvars.ContextVar[bool] = contextvars.ContextVar("_VALIDATING", default=False)
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _user_stacklevel() -> int:
    """The stack level of the first caller outside mrrotor and pydantic, so that a warning
    names the user's line (not pydantic's)."""
    level = 1
    f: types.FrameType | None = sys._getframe(1)
    while f is not None:
        name = f.f_code.co_filename
        if not (
            name.startswith(_PACKAGE)
            or f"{os.sep}pydantic{os.sep}" in name
            or name.startswith("<frozen")
        ):
            return level
        f, level = f.f_back, level + 1
    return 2


_HOST_BEARING = dict(
    kind="finite", node=0, radius=0.02, length=0.02, clearance=1e-4, viscosity=0.01
)
"""The finite bearing a part of one built on its own is validated in."""


def _validate_in_host(field: str, data: dict) -> None:
    """Validate a part of a finite bearing (its force table, a groove, its MR film) as the core
    does, in a bearing of its own; errors name the part's own fields."""
    host = {**_HOST_BEARING, field: [data] if field == "grooves" else data}
    try:
        _core.validate("bearing", host)
    except ModelError as e:
        prefix = "grooves[0]." if field == "grooves" else f"{field}."
        name = (e.field or "").removeprefix(prefix)
        reason = (e.reason or e.message).removeprefix("finite bearing at node 0: ")
        reason = reason.removeprefix("MR bearing at node 0: ")
        value = e.value or ""
        message = f"{name} = {value}: {reason}" if value else f"{name}: {reason}"
        raise ModelError(message, field=name, value=value, reason=reason) from None


def _all_finite(data, path: str = "") -> None:
    """Every number of a model is finite, also one the model does not use as it stands (the
    exponent of a power yield law under the quadratic law): the core checks the ones it uses,
    with their ranges, first."""
    if isinstance(data, dict):
        for k, v in data.items():
            _all_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            _all_finite(v, f"{path}[{i}]")
    elif isinstance(data, float) and not np.isfinite(data):
        reason = "must be finite (also where the model does not use it as it stands)"
        raise ModelError(
            f"{path} = {data!r}: {reason}", field=path, value=repr(data), reason=reason
        )


class _Model(BaseModel):
    """Base of the model classes: pydantic types and defaults, the core's validation."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)
    _kind: ClassVar[str] = ""
    """what the core validates this class as"""
    _host: ClassVar[str] = ""
    """the field of a finite bearing this part of one is validated in, when built on its own
    (the core validates it as part of a bearing)"""
    _warned: set = PrivateAttr(default_factory=set)
    """the plausibility warnings already issued for this instance"""

    def __init__(self, **data: Any):
        with _model_errors():
            super().__init__(**data)

    @classmethod
    def model_validate(cls, obj: Any, **kw: Any):  # type: ignore[override]
        with _model_errors():
            return super().model_validate(obj, **kw)

    def __setattr__(self, name: str, value: Any) -> None:
        old = self.__dict__.get(name)
        try:
            with _model_errors():
                super().__setattr__(name, value)
        except MrrotorError:
            if name in self.__dict__:
                self.__dict__[name] = old  # a refused assignment leaves the model as it was
            raise

    def __eq__(self, other: object) -> bool:
        # a model is its fields: which plausibility warnings this instance has shown already
        # (a private attribute, which pydantic compares too) is not part of it, so that a model
        # equals itself read back from its file
        if not isinstance(other, BaseModel):
            return NotImplemented
        return type(self) is type(other) and self.__dict__ == other.__dict__

    __hash__ = None  # type: ignore[assignment]  # mutable, as pydantic's models are

    def _data(self) -> dict:
        """The model as plain data, as the core reads it (values changed in place included)."""
        return self.model_dump(warnings=False)

    @model_validator(mode="wrap")
    @classmethod
    def _core_validate(cls, data: Any, handler):
        # A component validated as part of a larger model (pydantic revalidates the nested
        # instances of a Rotor) does not warn: the outermost model warns once for everything.
        outer = not _VALIDATING.get()
        token = _VALIDATING.set(True)
        try:
            self = handler(data)
        finally:
            _VALIDATING.reset(token)
        data = self._data() if (cls._kind or outer) else None
        if cls._host and outer:
            _validate_in_host(cls._host, data)
        found = [tuple(w) for w in _core.validate(cls._kind, data)] if cls._kind else []
        if outer:
            _all_finite(data)
        if cls._kind:
            if outer:
                # an assignment warns only of what it changed, not again of what was said
                said = self.__pydantic_private__.get("_warned") or set()
                self.__pydantic_private__["_warned"] = said | set(found)
                level = _user_stacklevel()
                for field, message in found:
                    if (field, message) not in said:
                        warnings.warn(f"{field}: {message}", ModelWarning, stacklevel=level)
        return self


class Material(_Model):
    """Isotropic elastic material."""

    _kind = "material"
    density: Real
    """kg/m^3"""
    youngs_modulus: Real
    """Pa"""
    poisson_ratio: Real
    """-, in (-1, 0.5)"""

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


ShearCoefficient = Literal["cowper", "hutchinson"] | Real | None
"""None or "cowper": Cowper's formula for the hollow circle; "hutchinson": Hutchinson's (2001);
or a value in (0, 1.5]."""


class Layer(_Model):
    """A section stacked on elements of a shaft (a sleeve, an impeller hub, a shrink fit).

    Its matrices (its own annulus, material and shear parameter) are added to those of the
    elements it covers. ``mass_only`` adds mass and inertia but no stiffness (a part that does
    not carry bending). ``*_right`` give the diameters at the right node (a conical layer).
    """

    _kind = "layer"
    elements: Whole | list[Whole]
    """0-based indices of the shaft's elements that carry the layer"""
    outer_diameter: Real
    """m (at the left node of a conical layer)"""
    inner_diameter: Real = 0.0
    """m"""
    outer_diameter_right: Real | None = None
    """m, right node (None: uniform)"""
    inner_diameter_right: Real | None = None
    """m, right node (None: uniform)"""
    material: Material
    mass_only: Flag = False
    shear_coefficient: ShearCoefficient = None
    """None: the element's method applied to the layer's own section"""


class Shaft(_Model):
    """A shaft segment of Timoshenko beam elements, left to right (stepped: per-element values).

    ``outer_diameters``, ``inner_diameters``, ``material`` and the element options take one
    value for every element or a list with one value per element. Lengths and diameters in m;
    inner < outer diameter. A conical element has right-node diameters
    (``outer_diameters_right``, ``inner_diameters_right``; None: uniform elements). The options
    ``shear_deformation``, ``rotary_inertia`` and ``gyroscopic`` (all on: the Timoshenko
    element) switch those effects off per element; ``layers`` stack further sections on
    elements.
    """

    _kind = "shaft"
    element_lengths: list[Real]
    """m, one per element"""
    outer_diameters: Real | list[Real]
    """m (at the left node of a conical element)"""
    inner_diameters: Real | list[Real] = 0.0
    """m (0: solid)"""
    material: Material | list[Material]
    outer_diameters_right: Real | list[Real] | None = None
    """m at the right node of each element (None: equal to ``outer_diameters``)"""
    inner_diameters_right: Real | list[Real] | None = None
    """m at the right node of each element (None: equal to ``inner_diameters``)"""
    shear_deformation: Flag | list[Flag] = True
    rotary_inertia: Flag | list[Flag] = True
    gyroscopic: Flag | list[Flag] = True
    shear_coefficient: ShearCoefficient | list[ShearCoefficient] = None
    layers: list[Layer] = []

    @property
    def n_elements(self) -> int:
        return len(self.element_lengths)

    @property
    def length(self) -> float:
        """Total length, m."""
        return float(sum(self.element_lengths))


class Disk(_Model):
    """Rigid disk lumped at a node; unbalance in kg m at angle ``unbalance_phase`` (rad)."""

    _kind = "disk"
    node: NodeIndex
    mass: Real
    """kg"""
    polar_inertia: Real = 0.0
    """kg m^2"""
    diametral_inertia: Real = 0.0
    """kg m^2"""
    unbalance: Real = 0.0
    """kg m"""
    unbalance_phase: Real = 0.0
    """rad"""


class RigidCoupling(_Model):
    """Rigid coupling joining shaft i and shaft i + 1, with flange misalignment.

    The radial offset (m) and the angular misalignment (rad) turn with the shaft, starting at the
    phases ``radial_phase`` and ``angular_phase`` (rad) at shaft angle 0 (see docs/physics.md).
    """

    _kind = "coupling"
    mass: Real = 0.0
    """kg"""
    polar_inertia: Real = 0.0
    """kg m^2"""
    diametral_inertia: Real = 0.0
    """kg m^2"""
    radial_offset: Real = 0.0
    """m"""
    radial_phase: Real = 0.0
    """rad"""
    angular_offset: Real = 0.0
    """rad"""
    angular_phase: Real = 0.0
    """rad"""


EQUILIBRIUM_RTOL = 1e-9
"""Largest unbalanced force of a bearing's :meth:`equilibrium`, relative to the load."""
EQUILIBRIUM_MAX_ITER = 200


def _film_equilibrium(bearing, load: float, speed: float, u: np.ndarray, c: float) -> np.ndarray:
    """The journal position where ``bearing``'s film carries ``load`` (N) along the unit vector
    ``u`` at ``speed`` (rad/s) (see ``equilibrium``)."""
    w_ext = load * u
    tol = EQUILIBRIUM_RTOL * load

    def unbalanced(q):
        try:
            r = bearing.force(q[0], q[1], 0.0, 0.0, speed) + w_ext
        except MrrotorError:  # a state the film refuses (contact, a failed solve)
            return None, np.inf
        res = float(np.hypot(*r))
        return (r, res) if np.isfinite(res) else (None, np.inf)

    q = 0.3 * c * u
    r, res = unbalanced(q)
    best_res, best_q = res, q
    reason = f"no convergence in {EQUILIBRIUM_MAX_ITER} Newton steps"
    for _ in range(EQUILIBRIUM_MAX_ITER):
        if r is None:
            reason = "the film force is not defined at the start"
            break
        jac = bearing.jacobian(q[0], q[1], 0.0, 0.0, speed)[:, :2]
        try:
            dq = -np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            dq = np.full(2, np.nan)
        if not np.all(np.isfinite(dq)):
            reason = "the film stiffness is singular there"
            break
        # stay clear of the wall: beyond 0.99 c a step covers at most half the gap left
        e0 = float(np.hypot(*q)) / c
        limit = max(0.99, e0 + 0.5 * (1.0 - e0)) * c
        a = 1.0
        while np.hypot(*(q + a * dq)) > limit and a > 1e-12:
            a *= 0.5
        # halve the step until the unbalanced force falls
        while a > 1e-12:
            rt, rest = unbalanced(q + a * dq)
            if rest < (1.0 - 1e-4 * a) * res:
                break
            a *= 0.5
        else:
            if res <= tol:
                return q  # the force balances to rounding: no step improves it
            reason = "no step reduces the unbalanced force"
            break
        step = a * float(np.hypot(*dq))
        q, r, res = q + a * dq, rt, rest
        if res < best_res:
            best_res, best_q = res, q
        if res <= tol and (step <= 1e-13 * c or res == 0.0):
            return q
    e_best = float(np.hypot(*best_q)) / c
    message = (
        f"no film equilibrium for load {load:g} N at speed {speed:g} rad/s: {reason}; the best "
        f"point found (eccentricity ratio {e_best:.6f}) leaves {best_res:.4g} N of the load "
        "unbalanced"
    )
    raise ConvergenceError(
        message,
        solver="bearing_equilibrium",
        reason=reason,
        parameter=speed,
        state=[float(v) for v in best_q],
        load=load,
        speed=speed,
        residual=best_res,
        eccentricity_ratio=e_best,
    )


MAX_PRESSURE_POINTS = 10**6
"""Most points of a pressure evaluation (``theta``, or ``n_theta`` x ``n_z`` of a field)."""


def _state_array(name: str, value) -> np.ndarray:
    """A journal state or speed argument as a float array (a bool or a string is no number)."""
    from .. import _bounds as bounds

    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise bounds.bad(name, value, "expected a number or an array of numbers")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise bounds.bad(name, value, "expected a number or an array of numbers") from None
    if np.asarray(value).dtype == bool:
        raise bounds.bad(name, value, "expected a number or an array of numbers")
    return arr


def _broadcast_states(names, values) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """The broadcast shape of journal-state arrays ``values`` (named ``names``) and each of them
    broadcast and flattened (contiguous), or an error naming the shapes."""
    arrs = [_state_array(n, a) for n, a in zip(names, values, strict=False)]
    try:
        arrs = list(np.broadcast_arrays(*arrs))
    except ValueError:
        from .. import _bounds as bounds

        shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(names, arrs, strict=False))
        raise bounds.bad("x", bounds.Shown(f"<{shapes}>"), "the shapes do not broadcast") from None
    return arrs[0].shape, [np.ascontiguousarray(a.ravel()) for a in arrs]


class _BearingBase(_Model):
    _kind = "bearing"
    node: NodeIndex
    if TYPE_CHECKING:  # each bearing class's tag (a field of its own)
        kind: str

    def _eval(self, x, y, vx, vy, speed, jacobian: bool, current=None):
        names = ("x", "y", "vx", "vy", "speed", "current")
        values = (x, y, vx, vy, speed) + (() if current is None else (current,))
        shape, flat = _broadcast_states(names, values)
        cur = flat[5] if current is not None else None
        fx, fy, fvx, fvy, fspeed = flat[:5]
        f, j = _core.bearing_eval(self._data(), fx, fy, fvx, fvy, fspeed, jacobian, cur)
        return f.reshape(*shape, 2), (None if j is None else j.reshape(*shape, 2, 4))

    def force(self, x, y, vx=0.0, vy=0.0, speed=0.0, current=None) -> np.ndarray:
        """Force of the film on the journal (N), shape ``(..., 2)`` = (Fx, Fy).

        Journal position x, y (m) relative to the bearing centre, velocity vx, vy (m/s), shaft
        speed (rad/s), coil current (A; None: the bearing's own ``current``; ignored by bearings
        without a coil). Arrays broadcast.
        """
        return self._eval(x, y, vx, vy, speed, False, current)[0]

    def jacobian(self, x, y, vx=0.0, vy=0.0, speed=0.0, current=None) -> np.ndarray:
        """d(Fx, Fy)/d(x, y, vx, vy), shape ``(..., 2, 4)`` (N/m and N s/m), at the coil
        current ``current`` (A; None: the bearing's own)."""
        j = self._eval(x, y, vx, vy, speed, True, current)[1]
        assert j is not None
        return j

    def pressure(
        self, x, y, vx=0.0, vy=0.0, speed=0.0, theta=None, z=0.0, current=None
    ) -> np.ndarray:
        """Film pressure (Pa) at the angles ``theta`` (rad, from +x towards +y; default 361
        points around) and axial position ``z`` (m from the mid-plane), at the coil current
        ``current`` (A; None: the bearing's own). Short and MR bearings and dampers: Gumbel
        (negative pressures are zero; a full-film damper keeps them); a finite bearing: its own
        cavitation model, the discrete solution interpolated linearly between the grid nodes."""
        from .. import _bounds as bounds

        if theta is None:
            th = np.linspace(0, 2 * np.pi, 361)
        else:
            th = bounds.values("theta", theta, MAX_PRESSURE_POINTS, unit="rad")
        th = np.ascontiguousarray(th, dtype=float)
        names = ("x", "y", "vx", "vy", "speed")
        args = tuple(bounds.number(n, v) for n, v in zip(names, (x, y, vx, vy, speed), strict=True))
        cur = None if current is None else bounds.number("current", current, "A")
        z = bounds.number("z", z, "m")
        px, py, pvx, pvy, pspeed = args
        p = _core.bearing_pressure(self._data(), px, py, pvx, pvy, pspeed, th, z, cur)
        if not np.all(np.isfinite(p)):  # as the force at such a state: not representable
            reason = (
                "the film pressure is not representable at this state (floating-point overflow)"
            )
            raise StateError(
                f"{reason}: x = {args[0]!r}, y = {args[1]!r}, speed = {args[4]!r}",
                bearing=self.kind,
                x=args[0],
                y=args[1],
                vx=args[2],
                vy=args[3],
                reason=reason,
            )
        return p

    def equilibrium(self, load: float, speed: float, angle: float = -np.pi / 2) -> np.ndarray:
        """Journal position (x, y) in m where the film carries a static ``load`` (N) acting on
        the journal along ``angle`` (rad; default -pi/2: a weight along -y) at ``speed``
        (rad/s): the film force balances the load to ``EQUILIBRIUM_RTOL`` (1e-9) of it.

        Damped Newton with the analytic Jacobian from e/c = 0.3 along the load: beyond
        e/c = 0.99 a step covers at most half the gap left to the wall (as the rotor's static
        equilibrium does), and a step is halved until the unbalanced force falls. Raises
        :class:`mrrotor.ConvergenceError` when no such point is found, with the attributes
        ``load`` (N), ``speed`` (rad/s), ``residual`` (the smallest unbalanced force found, N)
        and ``eccentricity_ratio`` (where it was found)."""
        c = getattr(self, "clearance", None)
        if c is None:
            raise ModelError(
                "kind = 'linear': a linear bearing has no clearance",
                field="kind",
                value="'linear'",
                reason="a linear bearing has no clearance",
            )
        from .. import _bounds as bounds

        load = bounds.number("load", load, "N", low=0.0, low_open=True)
        speed = bounds.speed("speed", speed)
        angle = bounds.number("angle", angle, "rad")
        if speed == 0:
            reason = (
                "a journal-bearing film at rest carries no load (no wedge action without "
                "rotation): give a speed > 0"
            )
            raise ModelError(
                f"speed = {speed!r}: {reason}", field="speed", value=repr(speed), reason=reason
            )
        u = np.array([np.cos(angle), np.sin(angle)])
        return _film_equilibrium(self, float(load), float(speed), u, float(c))

    def coefficients(self, x, y, speed, current=None) -> dict[str, float]:
        """Linearized stiffness (N/m) and damping (N s/m) coefficients at a journal position.

        k_ij = -dF_i/dq_j, c_ij = -dF_i/dv_j (the force is that ON the journal), at the coil
        current ``current`` (A; None: the bearing's own).
        """
        j = self.jacobian(x, y, 0.0, 0.0, speed, current)
        names = {}
        for a, ia in (("x", 0), ("y", 1)):
            for b, ib in (("x", 0), ("y", 1)):
                names[f"k{a}{b}"] = float(-j[ia, ib])
                names[f"c{a}{b}"] = float(-j[ia, 2 + ib])
        return names


class LinearBearing(_BearingBase):
    """Linear bearing or seal: F = -K q - C q' - M_b q'' on the node's x, y DOFs (N/m, N s/m,
    kg). With ``support = k`` it acts on the journal's motion relative to support mass k (and
    opposite on the support)."""

    kind: Literal["linear"] = "linear"
    support: SupportIndex | None = None
    """index into ``Rotor.supports`` (None: the bearing is grounded)"""
    kxx: Real = 0.0
    kxy: Real = 0.0
    kyx: Real = 0.0
    kyy: Real = 0.0
    cxx: Real = 0.0
    cxy: Real = 0.0
    cyx: Real = 0.0
    cyy: Real = 0.0
    mxx: Real = 0.0
    """kg (added mass, e.g. a seal's fluid inertia)"""
    mxy: Real = 0.0
    myx: Real = 0.0
    myy: Real = 0.0


class TabulatedBearing(_BearingBase):
    """Linear bearing or seal whose coefficients depend on the shaft speed W (rad/s).

    F = -K(W) q - C(W) q' - M_b q''. Each of the 8 coefficients is one value (constant) or one
    value per entry of ``speeds`` (strictly increasing), interpolated by PCHIP (shape
    preserving, no overshoot: SciPy's ``PchipInterpolator``) or linearly, and continued
    linearly from the end slopes (``extrapolation="linear"``, as ROSS does) or held
    (``"clamp"``) outside the table. The mass coefficients (kg) are constant. Linear analyses
    take K(W), C(W) at each speed; the time integration follows the instantaneous speed.
    """

    kind: Literal["tabulated"] = "tabulated"
    support: SupportIndex | None = None
    """index into ``Rotor.supports`` (None: grounded)"""
    speeds: list[Real]
    """rad/s, strictly increasing"""
    kxx: Real | list[Real] = 0.0
    """N/m"""
    kxy: Real | list[Real] = 0.0
    kyx: Real | list[Real] = 0.0
    kyy: Real | list[Real] = 0.0
    cxx: Real | list[Real] = 0.0
    """N s/m"""
    cxy: Real | list[Real] = 0.0
    cyx: Real | list[Real] = 0.0
    cyy: Real | list[Real] = 0.0
    mxx: Real = 0.0
    """kg"""
    mxy: Real = 0.0
    myx: Real = 0.0
    myy: Real = 0.0
    interpolation: Literal["pchip", "linear"] = "pchip"
    extrapolation: Literal["linear", "clamp"] = "linear"

    @property
    def clearance(self) -> float:
        """No film: an unbounded clearance (eccentricity ratios are 0)."""
        return float("inf")

    def coefficients_at(self, speed) -> dict[str, np.ndarray | float]:
        """The 8 coefficients (N/m, N s/m) at ``speed`` (rad/s, scalar or array)."""
        j = self.jacobian(0.0, 0.0, 0.0, 0.0, speed)
        out = {}
        for a, ia in (("x", 0), ("y", 1)):
            for b, ib in (("x", 0), ("y", 1)):
                out[f"k{a}{b}"] = -j[..., ia, ib]
                out[f"c{a}{b}"] = -j[..., ia, 2 + ib]
        return {k: (v if np.ndim(speed) else float(v)) for k, v in out.items()}


class PointMass(_Model):
    """A lumped mass at a shaft node without gyroscopic effect (attached parts, fluid,
    instrumentation); a spinning rigid body is a :class:`Disk`."""

    _kind = "point_mass"
    node: NodeIndex
    mass: Real
    """kg, on x (and on y unless ``mass_y`` is given)"""
    mass_y: Real | None = None
    """kg on y, if different"""
    diametral_inertia: Real = 0.0
    """kg m^2 on both rotations"""


class Support(_Model):
    """A support mass (pedestal, bearing housing) with two DOFs (x, y) of its own, held to
    ground by its stiffness and damping (N/m, N s/m). Bearings with ``support = k`` connect a
    shaft node to it; its DOFs are numbered after the shaft's (``Rotor.support_dof``)."""

    _kind = "support"
    mass: Real
    """kg (> 0), on x (and on y unless ``mass_y`` is given)"""
    mass_y: Real | None = None
    kxx: Real = 0.0
    kxy: Real = 0.0
    kyx: Real = 0.0
    kyy: Real = 0.0
    cxx: Real = 0.0
    cxy: Real = 0.0
    cyx: Real = 0.0
    cyy: Real = 0.0


class _JournalBearing(_BearingBase):
    """What the journal bearings with a fluid film (short, MR, finite-length) share: where the
    housing sits and the film's geometry."""

    kind: str
    """the bearing's tag (each class's own literal), declared here so that it stays the first
    field after ``node``"""
    support: SupportIndex | None = None
    """support mass the housing sits on (None: ground): the film acts on the relative motion"""
    radius: Real
    """journal radius R, m"""
    length: Real
    """axial length L, m"""
    clearance: Real
    """radial clearance c, m (< radius)"""


class ShortBearing(_JournalBearing):
    """Short (Ocvirk) journal bearing, Newtonian film, Gumbel (pi-film) condition.

    The squeeze terms are kept and the positive-pressure half circle moves with the journal
    velocity; forces and Jacobians are closed form. A warning says when L/D > 0.5.
    """

    kind: Literal["short"] = "short"
    viscosity: Real
    """dynamic viscosity, Pa s"""

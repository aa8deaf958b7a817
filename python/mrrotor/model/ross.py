"""Rotor models saved by ROSS (ross-rotordynamics, ``Rotor.save``), read without importing ross.

ROSS writes one table per element, named ``<ClassName>_<tag>``, with the element's constructor
arguments (SI units), a ``parameters`` table for the rotor and the ``ross_version``; TOML or
JSON by the file's suffix. :func:`read_ross` maps them onto mrrotor model data: shaft elements
with their options (shear, rotary inertia, gyroscopics, shear coefficient), tapered elements
(conical elements), elements stacked on one span (layers), disks, bearings and seals with
constant or speed-dependent coefficients (linear or tabulated bearings) and mass coefficients,
point masses, and support nodes (a ``PointMass`` on a node of its own with bearings linking the
shaft to it, ``n_link``, and grounding it: a ``Support``). What does not map is refused with a
:class:`RossImportError` naming the element and the option (see docs/ross.md for the table and
the list).
"""

from __future__ import annotations

import json
import numbers
import re
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10
    import tomli as tomllib

from ..errors import ModelError
from .parts import ModelWarning

__all__ = ["RossImportError", "read_ross"]

BEARING_CLASSES = {
    "BearingElement",
    "SealElement",
    "BallBearingElement",
    "RollerBearingElement",
    "MagneticBearingElement",
    "CylindricalBearing",
    "BearingFluidFlow",
    "BearingElement6DoF",
    "LabyrinthSeal",
    "HolePatternSeal",
    "HybridSeal",
    "PlainJournal",
    "TiltingPad",
    "SqueezeFilmDamper",
}
LATERAL = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
MASS = ("mxx", "mxy", "myx", "myy")
AXIAL = ("kzz", "czz", "mzz")


class RossImportError(ModelError):
    """A ROSS model file that cannot be read, or holds an element or an option mrrotor cannot
    map (yet): ``field`` names the element and the option (``Element 3.L``), ``value`` shows it,
    and the message names the file (``read_ross`` adds it)."""

    def __init__(self, message: str = "", **fields):
        if "field" not in fields:
            # "Element 3.L = True: ..." or "Element 3: ..." name the element and the option
            m = re.match(r"^([^=:]+?)(?: = (.*?))?: ", message)
            if m:
                fields.setdefault("field", m.group(1))
                if m.group(2) is not None:
                    fields.setdefault("value", m.group(2))
        fields.setdefault("reason", message)
        super().__init__(message, **fields)


def _load(path: Path) -> dict:
    from .io import read_bytes

    def error(p, reason):
        return RossImportError(f"{p}: {reason}", field="path", value=str(p), reason=reason)

    raw = read_bytes(path, "a ROSS model file", error)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        reason = f"not a UTF-8 text file (byte {e.start}: {raw[e.start]:#04x})"
        raise error(path, reason) from None
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, RecursionError) as e:
        raise error(path, f"not a ROSS model file ({e})") from None
    if not isinstance(data, dict):
        raise error(path, f"not a ROSS model file (it holds {type(data).__name__}, not a table)")
    return data


def _is_number(v) -> bool:
    """A number of the file: an int or a float (a JSON or TOML boolean is not one)."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_)


def _num(key: str, data: dict, name: str, default=None) -> float:
    v = data.get(name, default)
    if v is None:
        raise RossImportError(f"{key}: missing {name!r}")
    if not _is_number(v):
        raise RossImportError(f"{key}.{name} = {v!r}: expected a number")
    v = float(v)
    if not np.isfinite(v):
        raise RossImportError(f"{key}.{name} = {v!r}: must be finite")
    return v


def _is_whole(v) -> bool:
    """A whole number of the file (2.0 is 2; True, "2", 2.5 and nan are not)."""
    return _is_number(v) and bool(np.isfinite(v)) and int(v) == v


def _node(key: str, d: dict, name: str = "n", what: str = "expected a node") -> int:
    """A node number: a whole number >= 0 (2.0 is 2; True, "2" and 2.5 are refused)."""
    n: Any = d.get(name)
    if not _is_whole(n) or n < 0:
        raise RossImportError(f"{key}: {name} = {n!r}, {what}")
    return int(n)


def _table(key: str, d: dict) -> dict:
    if not isinstance(d, dict):
        raise RossImportError(f"{key} = {d!r}: expected a table of the element's arguments")
    return d


def _numbers(v) -> bool:
    """Whether ``v`` is a number or a (nested) list of numbers only."""
    if isinstance(v, list | tuple):
        return all(_numbers(x) for x in v)
    return _is_number(v)


def _material(key: str, data: dict) -> dict:
    mat = data.get("material")
    if isinstance(mat, str):
        raise RossImportError(
            f"{key}.material = {mat!r}: a material by name from ROSS's library; the file must "
            "hold its properties (ROSS's Rotor.save writes them)"
        )
    if not isinstance(mat, dict):
        raise RossImportError(f"{key}: missing material")
    where = f"{key}.material"
    rho = _num(where, mat, "rho")
    E = _num(where, mat, "E") if mat.get("E") is not None else None
    G = _num(where, mat, "G_s") if mat.get("G_s") is not None else None
    nu = _num(where, mat, "Poisson") if mat.get("Poisson") is not None else None
    if E is not None and G is not None:
        if G == 0.0:
            raise RossImportError(f"{where}.G_s = {G!r}: must be > 0")
        nu = E / (2.0 * G) - 1.0
    elif E is not None and nu is not None:
        pass
    elif G is not None and nu is not None:
        E = 2.0 * G * (1.0 + nu)
    else:
        raise RossImportError(f"{where}: needs two of E, G_s, Poisson")
    if not -1.0 < nu < 0.5:
        raise RossImportError(
            f"{where}: E = {E!r}, G_s = {G!r} give Poisson's ratio {nu!r}, outside (-1, 0.5)"
        )
    return {"density": rho, "youngs_modulus": float(E), "poisson_ratio": float(nu)}


def _ross_hutchinson(key: str, d: dict) -> float:
    """The shear coefficient ROSS 3.1 computes for ``shear_method_calc = "hutchinson"``:
    ``6 (1 + m^2)^2 (1 + nu) / ((1 + m^2)^2 (7 + 12 nu + 4 nu^2) + 4 m^2 (5 + 6 nu + 2 nu^2))``
    with m the ratio of the mean inner and outer diameters. Hutchinson (2001) has
    (1 + nu)^2 in the numerator (mrrotor's "hutchinson"); the import keeps ROSS's value so that
    the model is ROSS's, and says so."""
    odl, idl, odr, idr = _diameters(key, d)
    nu = _material(key, d)["poisson_ratio"]
    r2 = ((idl + idr) / (odl + odr)) ** 2
    r12 = (1.0 + r2) ** 2
    kappa = (
        6.0
        * r12
        * (1.0 + nu)
        / (r12 * (7 + 12 * nu + 4 * nu**2) + 4 * r2 * (5 + 6 * nu + 2 * nu**2))
    )
    warnings.warn(
        f"{key}: shear_method_calc = 'hutchinson' imported as ROSS computes it, kappa = "
        f"{kappa:.6g} (ROSS 3.1 has (1 + nu) where Hutchinson (2001) has (1 + nu)^2: "
        "shear_coefficient = 'hutchinson' in mrrotor is the published formula)",
        ModelWarning,
        stacklevel=4,
    )
    return kappa


def _element_options(key: str, d: dict) -> tuple:
    """(shear_deformation, rotary_inertia, gyroscopic, shear_coefficient) of a ROSS element."""
    flags = []
    for name in ("shear_effects", "rotary_inertia", "gyroscopic"):
        v = d.get(name, True)
        if not isinstance(v, bool):
            raise RossImportError(f"{key}.{name} = {v!r}: expected true or false")
        flags.append(v)
    method = d.get("shear_method_calc", "cowper")
    if method not in ("cowper", "hutchinson"):
        raise RossImportError(
            f"{key}: shear_method_calc = {method!r} is not supported (cowper or hutchinson)"
        )
    kappa = _ross_hutchinson(key, d) if method == "hutchinson" and flags[0] else None
    return (*flags, kappa)


def _diameters(key: str, d: dict) -> tuple[float, float, float, float]:
    """(odl, idl, odr, idr), m: 0 <= inner < outer at both ends (the shear coefficient of a
    hollow section is computed from them here, before the model checks them)."""
    idl, odl = _num(key, d, "idl"), _num(key, d, "odl")
    odr, idr = _num(key, d, "odr", odl), _num(key, d, "idr", idl)
    for (i_name, inner), (o_name, outer) in (
        (("idl", idl), ("odl", odl)),
        (("idr", idr), ("odr", odr)),
    ):
        if not 0.0 <= inner < outer:
            raise RossImportError(
                f"{key}.{i_name} = {inner!r}: need 0 <= {i_name} < {o_name} = {outer!r} (m)"
            )
    return odl, idl, odr, idr


def _shaft(items: list[tuple[str, dict]]) -> tuple[dict, list[float]]:
    """The shaft elements in node order as one mrrotor shaft, and every element's beta.

    ROSS elements sharing a span (``n``) are stacked, their matrices added: the one with the
    smallest inner diameter is the span's element, the others become layers of their own
    section, material and shear parameter (as ROSS adds them). Tapered elements are conical
    elements (linearly varying diameters, as ROSS's)."""
    by_n: dict[int, list[tuple[str, dict]]] = {}
    betas = []
    for key, d in items:
        n = _node(key, d, "n", "expected the element's first node")
        by_n.setdefault(n, []).append((key, d))
    ns = sorted(by_n)
    if ns != list(range(len(ns))):
        raise RossImportError(
            f"shaft elements: spans n = {ns} are not contiguous from 0 (a gap in the shaft)"
        )
    lengths, do, di, dor, dir_, mats, opts, layers = [], [], [], [], [], [], [], []
    for n in ns:
        stack = sorted(by_n[n], key=lambda kd: (_diameters(*kd)[1], kd[0]))
        for key, d in stack:
            for name, what in (("axial_force", "axial load"), ("torque", "torque")):
                if _num(key, d, name, 0.0) != 0.0:
                    raise RossImportError(f"{key}: {name} = {d[name]!r} ({what}) is not supported")
            if _num(key, d, "alpha", 0.0) != 0.0:
                raise RossImportError(
                    f"{key}: alpha = {d['alpha']!r} (mass-proportional damping) is not supported"
                )
            betas.append(_num(key, d, "beta", 0.0))
        key, d = stack[0]
        length = _num(key, d, "L")
        odl, idl, odr, idr = _diameters(key, d)
        lengths.append(length)
        do.append(odl)
        di.append(idl)
        dor.append(odr)
        dir_.append(idr)
        mats.append(_material(key, d))
        opt = _element_options(key, d)
        opts.append(opt)
        for lkey, ld in stack[1:]:
            if _num(lkey, ld, "L") != length:
                raise RossImportError(
                    f"{lkey}: L = {ld['L']!r} differs from {key}'s {length!r} on the same span "
                    f"n = {n}: stacked elements must cover the same span"
                )
            lopt = _element_options(lkey, ld)
            names = ("shear_effects", "rotary_inertia", "gyroscopic")
            for name, a, b in zip(names, lopt[:3], opt[:3], strict=True):
                if a != b:
                    raise RossImportError(
                        f"{lkey}: {name} = {a!r} differs from {key}'s {b!r} on the same span "
                        f"n = {n}: the element options of a span are common to its layers"
                    )
            lo, li, lor, lir = _diameters(lkey, ld)
            layer = {
                "elements": n,
                "outer_diameter": lo,
                "inner_diameter": li,
                "material": _material(lkey, ld),
                "shear_coefficient": "cowper" if lopt[3] is None else lopt[3],
            }
            if (lor, lir) != (lo, li):
                layer["outer_diameter_right"], layer["inner_diameter_right"] = lor, lir
            layers.append(layer)

    def per_element(values):
        return values[0] if all(v == values[0] for v in values) else values

    shaft = {
        "element_lengths": lengths,
        "outer_diameters": do,
        "inner_diameters": di,
        "material": mats,
    }
    if dor != do:
        shaft["outer_diameters_right"] = dor
    if dir_ != di:
        shaft["inner_diameters_right"] = dir_
    for i, name in enumerate(("shear_deformation", "rotary_inertia", "gyroscopic")):
        v = per_element([o[i] for o in opts])
        if v is not True:
            shaft[name] = v
    k = per_element([o[3] for o in opts])
    if k is not None:
        shaft["shear_coefficient"] = k
    if layers:
        shaft["layers"] = layers
    return shaft, betas


def _values(key: str, d: dict, name: str) -> np.ndarray:
    """A coefficient as a 1-D array of finite values (one value, or one per table entry)."""
    v = d.get(name, 0.0)
    if v is not None and not _numbers(v):
        raise RossImportError(f"{key}.{name} = {v!r}: expected a number or a list of numbers")
    try:
        arr = np.asarray(v if v is not None else 0.0, dtype=float)
    except (TypeError, ValueError) as e:  # a ragged table
        raise RossImportError(f"{key}.{name} = {v!r}: expected a number or a list") from e
    if arr.ndim > 1:
        raise RossImportError(
            f"{key}: {name} is a {arr.ndim}-D table (over speed and whirl frequency): only "
            "tables over one axis are supported"
        )
    arr = np.atleast_1d(arr)
    if arr.size == 0:
        arr = np.zeros(1)
    if not np.all(np.isfinite(arr)):
        raise RossImportError(f"{key}.{name} = {v!r}: must be finite")
    return arr


def _is_constant(arr: np.ndarray) -> bool:
    return bool(np.ptp(arr) <= 1e-12 * max(np.max(np.abs(arr)), 1e-300))


def _constant(key: str, d: dict, name: str, why: str = "") -> float:
    arr = _values(key, d, name)
    if not _is_constant(arr):
        raise RossImportError(f"{key}: {name} takes {arr.size} values{why}: it must be constant")
    return float(arr[0])


def _axis(key: str, d: dict) -> tuple[str, np.ndarray] | None:
    """The table axis of a bearing's coefficients: ("speed" | "frequency", values in rad/s)."""
    axes = [a for a in ("speed", "frequency") if d.get(a) is not None]
    if len(axes) == 2:
        raise RossImportError(
            f"{key}: coefficients tabulated over both speed and frequency are not supported"
        )
    if not axes:
        return None
    v = d[axes[0]]
    if not _numbers(v):
        raise RossImportError(f"{key}.{axes[0]} = {v!r}: expected numbers")
    try:
        x = np.atleast_1d(np.asarray(v, dtype=float))
    except (TypeError, ValueError) as e:
        raise RossImportError(f"{key}.{axes[0]} = {v!r}: expected numbers") from e
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise RossImportError(f"{key}.{axes[0]} = {v!r}: expected a list of finite numbers")
    return axes[0], x


def _bearing(key: str, d: dict) -> dict:
    """A ROSS bearing or seal as a linear or tabulated bearing at node ``n`` (support links
    resolved by the caller)."""
    n = _node(key, d)
    axis = _axis(key, d)
    values = {name: _values(key, d, name) for name in LATERAL}
    out: dict = {"node": int(n)}
    for name in MASS:
        out[name] = _constant(key, d, name, " (mass coefficients over the table)")
    dropped = [name for name in AXIAL if np.any(_values(key, d, name) != 0.0)]
    if dropped:
        warnings.warn(
            f"{key}: {', '.join(dropped)} dropped (axial DOFs are not modelled)",
            ModelWarning,
            stacklevel=3,
        )
    if all(_is_constant(v) for v in values.values()):
        out["kind"] = "linear"
        out.update({name: float(v[0]) for name, v in values.items()})
        return out
    if axis is None:
        raise RossImportError(f"{key}: coefficient tables without a speed or frequency axis")
    name, x = axis
    for c, v in values.items():
        if v.size not in (1, x.size):
            raise RossImportError(f"{key}: {c} has {v.size} values for {x.size} {name} points")
    if name == "frequency":
        warnings.warn(
            f"{key}: coefficients over the whirl frequency are taken at the synchronous "
            "frequency (the shaft speed), as ROSS evaluates them by default",
            ModelWarning,
            stacklevel=3,
        )
    interp = d.get("interpolation", "pchip")
    if interp not in ("pchip", "linear"):
        raise RossImportError(f"{key}: interpolation = {interp!r} (pchip or linear)")
    out.update(kind="tabulated", speeds=[float(w) for w in x], interpolation=interp)
    out.update(
        {c: (float(v[0]) if v.size == 1 else [float(a) for a in v]) for c, v in values.items()}
    )
    return out


def _point_masses(key: str, d: dict) -> tuple[float, float]:
    """(m_x, m_y) of a ROSS PointMass, kg: mx, my, or m for both (m is checked also when mx
    and my are given)."""
    if d.get("m") is not None:
        _num(key, d, "m")
    mx = _num(key, d, "mx") if d.get("mx") is not None else _num(key, d, "m")
    my = _num(key, d, "my") if d.get("my") is not None else _num(key, d, "m")
    return mx, my


def _supports_and_bearings(bearing_items, point_items, n_nodes: int):
    """Bearings on shaft nodes, point masses on shaft nodes, and support masses.

    ROSS models a support (pedestal) as a node of its own, numbered after the shaft's, with a
    ``PointMass`` and bearings: one linking a shaft node to it (``n_link``) and others from it
    to ground (``n`` = the support node). Here: a ``Support`` with the point mass and the
    grounding coefficients summed, and the linking bearing with ``support = k``."""
    masses: dict[int, tuple[str, dict]] = {}
    for key, d in point_items:
        n = _node(key, d)
        if n in masses:
            raise RossImportError(f"{key}: a second point mass on node {n}")
        masses[n] = (key, d)
    support_nodes = sorted(n for n in masses if n >= n_nodes)
    index = {n: k for k, n in enumerate(support_nodes)}
    supports = []
    for n in support_nodes:
        key, d = masses[n]
        mx, my = _point_masses(key, d)
        sup = {"mass": mx}
        if my != mx:
            sup["mass_y"] = my
        supports.append(sup)
    point_masses = []
    for n, (key, d) in sorted(masses.items()):
        if n < n_nodes:
            mx, my = _point_masses(key, d)
            pm = {"node": n, "mass": mx}
            if my != mx:
                pm["mass_y"] = my
            point_masses.append(pm)
    bearings = []
    for key, d in bearing_items:
        b = _bearing(key, d)
        n, link = b["node"], d.get("n_link")
        if link is not None:
            if not _is_whole(link) or int(link) not in index:
                raise RossImportError(
                    f"{key}: n_link = {link!r} is not a support node (a node after the shaft's "
                    f"0..{n_nodes - 1} with a PointMass): links between shaft nodes are not "
                    "supported"
                )
            if n >= n_nodes:
                raise RossImportError(f"{key}: n = {n} is not a shaft node (0..{n_nodes - 1})")
            b["support"] = index[int(link)]
            bearings.append(b)
        elif n < n_nodes:
            bearings.append(b)
        elif n in index:
            if b["kind"] != "linear" or any(b[m] != 0.0 for m in MASS):
                raise RossImportError(
                    f"{key}: a support's connection to ground (node {n}) must have constant "
                    "coefficients without mass coefficients"
                )
            sup = supports[index[n]]
            for c in LATERAL:
                sup[c] = sup.get(c, 0.0) + b[c]
        else:
            raise RossImportError(
                f"{key}: n = {n} is neither a shaft node (0..{n_nodes - 1}) nor a support node "
                "with a PointMass"
            )
    bearings.sort(key=lambda b: b["node"])
    return bearings, point_masses, supports


def read_ross(path: str | Path) -> dict:
    """Read a rotor saved by ROSS (TOML or JSON) as mrrotor model data, a dict for
    ``mr.Rotor.model_validate`` (or use ``mr.Rotor.from_ross``).

    ROSS's node numbers become mrrotor's (one shaft, nodes 0..N from the left). Raises
    :class:`RossImportError` (a :class:`mrrotor.ModelError`, also a ``ValueError``) naming the
    file, the element and the option for what cannot be read or does not map yet (see the
    module documentation); numbers are numbers (a boolean or a string is refused).
    """
    if not isinstance(path, str | Path) or not str(path):
        raise RossImportError(
            f"path = {path!r}: expected the path of a ROSS model file", field="path"
        )
    p = Path(path)
    data = _load(p)
    try:
        return _read(data)
    except RossImportError as e:
        if e.field == "path":
            raise
        raise RossImportError(
            f"{p}: {e.message}", field=e.field, value=e.value, reason=e.reason
        ) from None


def _read(data: dict) -> dict:
    if "parameters" not in data:
        raise RossImportError(
            "parameters: no [parameters] table: not a rotor saved by ROSS", field="parameters"
        )
    params = data["parameters"] or {}
    if not isinstance(params, dict):
        raise RossImportError(f"parameters = {params!r}: expected a table")
    groups: dict[str, list[tuple[str, dict]]] = {}
    for key, d in data.items():
        if key in ("parameters", "ross_version") or key.startswith("_"):
            continue
        if not isinstance(d, dict):
            raise RossImportError(f"{key}: entry {key!r} is not an element table")
        groups.setdefault(key.split("_")[0], []).append((key, d))
    unknown = sorted(set(groups) - {"ShaftElement", "DiskElement", "PointMass"} - BEARING_CLASSES)
    if unknown:
        key = groups[unknown[0]][0][0]
        raise RossImportError(f"{key}: element class {unknown[0]} is not supported yet")
    if "ShaftElement" not in groups:
        raise RossImportError("ShaftElement: the model has no shaft elements", field="ShaftElement")
    shaft, betas = _shaft(groups["ShaftElement"])
    n_nodes = len(shaft["element_lengths"]) + 1
    disks = []
    for key, d in groups.get("DiskElement", []):
        n = _node(key, d, "n", f"is not a shaft node (0..{n_nodes - 1})")
        if n >= n_nodes:
            raise RossImportError(f"{key}: n = {n!r}, is not a shaft node (0..{n_nodes - 1})")
        disks.append(
            {
                "node": n,
                "mass": _num(key, d, "m"),
                "polar_inertia": _num(key, d, "Ip"),
                "diametral_inertia": _num(key, d, "Id"),
            }
        )
    bearings, point_masses, supports = _supports_and_bearings(
        [(key, d) for cls in sorted(BEARING_CLASSES & set(groups)) for key, d in groups[cls]],
        groups.get("PointMass", []),
        n_nodes,
    )
    if params.get("modal_damping_ratio") is not None:
        raise RossImportError(
            f"parameters: modal_damping_ratio = {params['modal_damping_ratio']!r} (modal "
            "damping) is not supported yet"
        )
    alpha = _num("parameters", params, "alpha", 0.0) if params.get("alpha") is not None else 0.0
    beta = _num("parameters", params, "beta", 0.0) if params.get("beta") is not None else 0.0
    if alpha != 0.0:
        raise RossImportError(
            f"parameters: alpha = {alpha!r} (mass-proportional damping) is not supported"
        )
    if beta == 0.0 and any(b != 0.0 for b in betas):
        if max(betas) != min(betas):
            raise RossImportError(
                f"shaft elements: beta from {min(betas)!r} to {max(betas)!r} (element-wise "
                "proportional damping) is not supported yet: mrrotor has one damping_beta"
            )
        beta = betas[0]
    out = {
        "shafts": [shaft],
        "couplings": [],
        "disks": disks,
        "bearings": bearings,
        "damping_beta": beta,
        "gravity": 0.0,
    }
    if point_masses:
        out["point_masses"] = point_masses
    if supports:
        out["supports"] = supports
    return out

"""How a result was made: the attributes every result and every store carries.

:func:`provenance` returns them for a model and the options an analysis actually used:

- ``mrrotor_version``: the package version that computed the result;
- ``model_sha256``: the SHA-256 of the model's canonical JSON (keys sorted, no spaces), so two
  results of the same model have the same hash and any change of the model changes it;
- with an integration (``rho_inf`` among the options): ``scheme`` (``"newmark"`` for Newmark's
  average acceleration, ``"generalized_alpha"`` for rho_inf < 1), ``integrator`` (the same in
  words), ``rho_inf``, ``alpha_m``, ``alpha_f``, ``beta`` and ``gamma`` as the core computes them
  (Chung & Hulbert 1993: ``alpha_m = (2 rho - 1) / (rho + 1)``, ``alpha_f = rho / (rho + 1)``,
  ``gamma = 1/2 - alpha_m + alpha_f``, ``beta = (1 - alpha_m + alpha_f)^2 / 4``; rho_inf = 1
  gives beta = 1/4, gamma = 1/2);
- the options themselves under their own names (``dt``, ``tolerance``, ``max_halvings``,
  ``steps_per_rev``, ``tol``, ...);
- ``provenance``: the names of all these attributes, comma-separated, so that a result derived
  from another (a run-up from its simulation, a waterfall from its sweep) carries them on with
  :func:`carried`.

Every value is a ``str``, ``int`` or ``float`` (booleans as 0/1, sequences as JSON text; None is
left out), so the attributes go unchanged into netCDF files and Zarr stores.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from typing import Any

from ._core import __version__

Attr = str | int | float

LIST_KEY = "provenance"
"""The attribute that names the provenance attributes of a result."""


def canonical_json(model: Any) -> str:
    """The canonical JSON text of a model: a :class:`mrrotor.Rotor`, its JSON text or its dict,
    with the keys sorted and no spaces."""
    if hasattr(model, "model_dump_json"):
        model = model.model_dump_json()
    if isinstance(model, str | bytes):
        model = json.loads(model)
    return json.dumps(model, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def model_sha256(model: Any) -> str:
    """The SHA-256 (hex) of the model's canonical JSON (:func:`canonical_json`)."""
    return hashlib.sha256(canonical_json(model).encode()).hexdigest()


def scheme(rho_inf: float) -> dict[str, Attr]:
    """The integration scheme of spectral radius ``rho_inf`` (in [0, 1]) and its coefficients,
    as the core's ``integrate::level::Scheme::new`` computes them."""
    rho = float(rho_inf)
    alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
    alpha_f = rho / (rho + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    if rho == 1.0:
        name = "newmark"
        words = "Newmark average acceleration (beta=1/4, gamma=1/2)"
    else:
        name = "generalized_alpha"
        words = (
            f"generalized alpha (Chung-Hulbert, rho_inf={rho:g}: alpha_m={alpha_m:.6g}, "
            f"alpha_f={alpha_f:.6g}, beta={beta:.6g}, gamma={gamma:.6g})"
        )
    return {
        "scheme": name,
        "integrator": f"{words}, Newton on the bearing DOFs",
        "rho_inf": rho,
        "alpha_m": alpha_m,
        "alpha_f": alpha_f,
        "beta": beta,
        "gamma": gamma,
    }


def _value(v: Any) -> Attr | None:
    if v is None:
        return None
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, int | float | str):
        return v
    if hasattr(v, "item") and getattr(v, "ndim", 1) == 0:  # numpy scalars
        return _value(v.item())
    return json.dumps(v, default=float)


def steady_dt(speeds: Any, steps_per_rev: int) -> dict[str, float]:
    """The time step of steady responses of ``steps_per_rev`` steps per revolution at
    ``speeds`` (rad/s): ``dt`` when there is one speed, ``dt_min`` and ``dt_max`` otherwise."""
    try:
        ws = [abs(float(w)) for w in speeds]
    except TypeError:
        ws = [abs(float(speeds))]
    ws = [w for w in ws if w > 0 and math.isfinite(w)]
    if not ws:
        return {}
    dts = [2 * math.pi / (w * int(steps_per_rev)) for w in ws]
    if min(dts) == max(dts):
        return {"dt": dts[0]}
    return {"dt_min": min(dts), "dt_max": max(dts)}


def provenance(model: Any, **options: Any) -> dict[str, Attr]:
    """The provenance attributes of a result of ``model`` computed with ``options`` (the
    values actually used, under their option names; ``rho_inf`` adds the scheme)."""
    out: dict[str, Attr] = {
        "mrrotor_version": str(__version__),
        "model_sha256": model_sha256(model),
    }
    rho = options.pop("rho_inf", None)
    if rho is not None:
        out.update(scheme(rho))
    for k, v in options.items():
        v = _value(v)
        if v is not None:
            out[k] = v
    return {**out, LIST_KEY: ",".join(out)} if out else {}


def carried(attrs: Mapping[str, Any], **options: Any) -> dict[str, Attr]:
    """The provenance attributes of an earlier result (its ``attrs``), with ``options`` of the
    step that derives the new result from it added ({} when there are none)."""
    names = [k for k in str(attrs.get(LIST_KEY, "")).split(",") if k and k in attrs]
    out: dict[str, Attr] = {}
    for k, v in [*((k, attrs[k]) for k in names), *options.items()]:
        v = _value(v)
        if v is not None:
            out[k] = v
    return {**out, LIST_KEY: ",".join(out)} if out else {}

"""Model parameters addressed by a path such as ``"couplings[0].radial_offset"``.

A path names model fields only (not methods or properties), with indices >= 0 into lists;
anything else is a :class:`mrrotor.ModelError` with ``field="parameter"`` and the path.
"""

from __future__ import annotations

import re

from pydantic import BaseModel

from ..errors import ModelError

_TOKEN = re.compile(r"^([A-Za-z_]\w*)(?:\[(-?\d+)\])?$")
EXAMPLE = "'couplings[0].radial_offset'"


def _bad(path, reason: str) -> ModelError:
    return ModelError(
        f"parameter = {path!r}: {reason}", field="parameter", value=repr(path), reason=reason
    )


def _steps(path: str):
    if not isinstance(path, str) or not path:
        raise _bad(path, f"expected a path like {EXAMPLE}")
    out = []
    for part in path.split("."):
        m = _TOKEN.match(part)
        if not m:
            raise _bad(path, f"cannot read {part!r} (expected a field name, e.g. {EXAMPLE})")
        idx = None if m.group(2) is None else int(m.group(2))
        if idx is not None and idx < 0:
            raise _bad(
                path, f"{part!r}: an index is a whole number >= 0 (no counting from the end)"
            )
        out.append((m.group(1), idx))
    return out


def _field(path: str, obj, name: str):
    """Field ``name`` of the model object ``obj``, checked to be a model field."""
    fields = type(obj).model_fields if isinstance(obj, BaseModel) else {}
    if name not in fields:
        known = ", ".join(fields) if fields else "none"
        raise _bad(path, f"{type(obj).__name__} has no field {name!r} (fields: {known})")
    return getattr(obj, name)


def _item(path: str, seq, name: str, idx: int):
    if not isinstance(seq, list):
        raise _bad(path, f"{name} is not a list: {name}[{idx}] does not exist")
    if idx >= len(seq):
        have = f"{name}[0..{len(seq) - 1}]" if seq else f"no {name}"
        raise _bad(path, f"{name}[{idx}] does not exist (the model has {have})")
    return seq[idx]


def get_parameter(rotor, path: str):
    """The value at ``path`` of ``rotor``."""
    obj = rotor
    for name, idx in _steps(path):
        obj = _field(path, obj, name)
        if idx is not None:
            obj = _item(path, obj, name, idx)
    return obj


def with_parameter(rotor, path: str, value):
    """A copy of ``rotor`` with ``path`` set to ``value``, validated as a whole (cross-field
    checks; an error names the full path, e.g. ``couplings[0].radial_offset``)."""
    steps = _steps(path)
    get_parameter(rotor, path)  # the path exists: refused before anything is copied
    data = rotor.model_dump()
    obj = data
    for name, idx in steps[:-1]:
        obj = obj[name] if idx is None else obj[name][idx]
    name, idx = steps[-1]
    if idx is None:
        obj[name] = value
    else:
        obj[name] = list(obj[name])
        obj[name][idx] = value
    return type(rotor).model_validate(data)

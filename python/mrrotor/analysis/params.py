"""Model parameters addressed by a path such as ``"couplings[0].radial_offset"``."""

from __future__ import annotations

import re

_TOKEN = re.compile(r"^([A-Za-z_]\w*)(?:\[(\d+)\])?$")


def _steps(path: str):
    if not isinstance(path, str) or not path:
        raise ValueError(f"parameter = {path!r}: expected a path like 'couplings[0].radial_offset'")
    out = []
    for part in path.split("."):
        m = _TOKEN.match(part)
        if not m:
            raise ValueError(f"parameter = {path!r}: cannot read {part!r}")
        out.append((m.group(1), None if m.group(2) is None else int(m.group(2))))
    return out


def get_parameter(rotor, path: str):
    """The value at ``path`` of ``rotor``."""
    obj = rotor
    for name, idx in _steps(path):
        if not hasattr(obj, name):
            raise ValueError(f"parameter = {path!r}: {type(obj).__name__} has no field {name!r}")
        obj = getattr(obj, name)
        if idx is not None:
            if not isinstance(obj, list) or idx >= len(obj):
                raise ValueError(f"parameter = {path!r}: {name}[{idx}] does not exist")
            obj = obj[idx]
    return obj


def with_parameter(rotor, path: str, value):
    """A copy of ``rotor`` with ``path`` set to ``value`` (validated like any assignment)."""
    new = rotor.model_copy(deep=True)
    steps = _steps(path)
    obj = new
    for name, idx in steps[:-1]:
        obj = get_parameter(obj, name if idx is None else f"{name}[{idx}]")
    name, idx = steps[-1]
    if not hasattr(obj, name):
        raise ValueError(f"parameter = {path!r}: {type(obj).__name__} has no field {name!r}")
    if idx is None:
        setattr(obj, name, value)
    else:
        seq = list(getattr(obj, name))
        if idx >= len(seq):
            raise ValueError(f"parameter = {path!r}: {name}[{idx}] does not exist")
        seq[idx] = value
        setattr(obj, name, seq)
    # re-validate the whole model (cross-field checks)
    return type(new).model_validate(new.model_dump())

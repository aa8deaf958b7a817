"""Model files: TOML, SI units, one table array per component (see docs/model-format.md)."""

from __future__ import annotations

from pathlib import Path

import tomli_w
import tomllib

FORMAT = 1


def rotor_to_dict(rotor) -> dict:
    """The model as plain data (what the TOML file holds)."""
    d = rotor.model_dump(mode="json", exclude_none=True)
    return {"format": FORMAT, **d}


def rotor_from_dict(data: dict):
    from .rotor import Rotor

    data = dict(data)
    fmt = data.pop("format", FORMAT)
    if fmt != FORMAT:
        raise ValueError(f"format = {fmt!r}: this mrrotor reads model files of format {FORMAT}")
    return Rotor.model_validate(data)


def write_toml(rotor, path: str | Path) -> None:
    Path(path).write_text(tomli_w.dumps(rotor_to_dict(rotor)))


def read_toml(path: str | Path):
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{p}: not a valid TOML file: {e}") from e
    return rotor_from_dict(data)

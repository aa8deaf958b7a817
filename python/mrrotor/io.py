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


def save_netcdf(ds, path: str | Path) -> None:
    """Write a result as netCDF-4 (booleans, which netCDF lacks, are stored as 0/1 bytes)."""
    import numpy as np

    out = ds.copy()
    for name, var in out.variables.items():
        if var.dtype == bool:
            out[name] = var.astype(np.int8)
    out.attrs = {k: (int(v) if isinstance(v, bool | np.bool_) else v) for k, v in out.attrs.items()}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    out.to_netcdf(path, engine="h5netcdf")

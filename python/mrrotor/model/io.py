"""Model files: TOML, SI units, one table array per component (see docs/model-format.md)."""

from __future__ import annotations

import stat
import sys
from pathlib import Path

import tomli_w

from ..errors import ModelError

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser, as a package
    import tomli as tomllib

FORMAT = 1
"""The model-file format this version writes; it reads formats 1..FORMAT."""


def _file_error(path: Path, reason: str) -> ModelError:
    return ModelError(
        f"model file {str(path)!r}: {reason}", field="path", value=str(path), reason=reason
    )


def rotor_to_dict(rotor) -> dict:
    """The model as plain data (what the TOML file holds)."""
    d = rotor.model_dump(mode="json", exclude_none=True)
    return {"format": FORMAT, **d}


def rotor_from_dict(data: dict):
    """A rotor from the data of a model file (format 1..FORMAT)."""
    from .rotor import Rotor

    if not isinstance(data, dict):
        raise ModelError(
            f"model = {type(data).__name__}: expected a table of the model's fields",
            field="model",
        )
    data = dict(data)
    fmt = data.pop("format", FORMAT)
    if isinstance(fmt, bool) or not isinstance(fmt, int) or not 1 <= fmt <= FORMAT:
        reason = f"this mrrotor reads model files of format 1..{FORMAT} (a newer mrrotor wrote it?)"
        raise ModelError(
            f"format = {fmt!r}: {reason}", field="format", value=repr(fmt), reason=reason
        )
    return Rotor.model_validate(data)


MAX_FILE_BYTES = 64 * 2**20
"""Largest model file read (64 MiB: a model of a million elements is a tenth of it)."""


def write_toml(rotor, path: str | Path) -> None:
    p = _path(path)
    text = tomli_w.dumps(rotor_to_dict(rotor))
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as e:
        raise _file_error(p, f"cannot be written ({e.strerror or e})") from None


def _path(path) -> Path:
    if isinstance(path, bytes):
        path = path.decode(errors="replace")
    if not isinstance(path, str | Path) or not str(path):
        raise ModelError(
            f"path = {path!r}: expected the path of a model file",
            field="path",
            value=repr(path),
            reason="expected the path of a model file",
        )
    return Path(path)


def read_bytes(path: Path, what: str, error=None) -> bytes:
    """The bytes of the regular file ``path`` of at most :data:`MAX_FILE_BYTES`; a missing file,
    a folder, a device or a pipe (which would never end, or block) is refused naming it."""
    error = error or _file_error
    try:
        st = path.stat()
    except FileNotFoundError:
        raise error(path, "no such file") from None
    except OSError as e:
        raise error(path, f"cannot be read ({e.strerror or e})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(path, f"is a folder, not {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(path, f"is not a regular file (a device or a pipe), not {what}")
    if st.st_size > MAX_FILE_BYTES:
        size = f"{st.st_size / 2**20:.0f} MiB"
        raise error(path, f"is {size}, larger than any {what} ({MAX_FILE_BYTES // 2**20} MiB)")
    try:
        with open(path, "rb") as f:
            return f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise error(path, f"cannot be read ({e.strerror or e})") from None


def read_toml(path: str | Path):
    """Read a model file; a file that is not UTF-8 TOML, a missing file, a folder or anything
    but a regular file is a ModelError naming it."""
    p = _path(path)
    raw = read_bytes(p, "a model file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise _file_error(
            p, f"not a UTF-8 text file (byte {e.start}: {raw[e.start]:#04x})"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise _file_error(p, f"not a valid TOML file: {e}") from None
    try:
        return rotor_from_dict(data)
    except ModelError as e:
        raise ModelError(
            f"model file {str(p)!r}: {e.message}", field=e.field, value=e.value, reason=e.reason
        ) from None


def save_netcdf(ds, path: str | Path) -> None:
    """Write a result as netCDF-4 (booleans, which netCDF lacks, are stored as 0/1 bytes).
    Needs the ``io`` extra (h5netcdf)."""
    import numpy as np

    from .._extras import require

    require("h5netcdf", "io")
    if Path(path).is_dir():
        reason = "is a folder: give the path of the netCDF file to write"
        raise ModelError(
            f"path = {str(path)!r}: {reason}", field="path", value=str(path), reason=reason
        )
    out = ds.copy()
    for name, var in out.variables.items():
        if var.dtype == bool:
            out[name] = var.astype(np.int8)
    out.attrs = {k: (int(v) if isinstance(v, bool | np.bool_) else v) for k, v in out.attrs.items()}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    out.to_netcdf(path, engine="h5netcdf")

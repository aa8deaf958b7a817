"""The result table of a sweep: in memory, or a Zarr store written point by point.

A store is a dedicated folder. Its group attributes hold the sweep's description (model,
parameter, values, settings) and a fingerprint of it; every point is written with a checksum of
its data (all its rows and its error message), and its ``done`` flag last. Reading checks the
fingerprint against the description, the array shapes against the settings and each finished
point against its checksum, so that a damaged store never passes for a result:

* resuming (:class:`ResultTable` with a store) recomputes the damaged points, with a warning;
* opening (:func:`read_store`) refuses, naming the store, the array and the point.

A lock file holding the writer's process id keeps two processes from writing one store; a lock
left by a process that no longer runs is stale and taken over.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import socket
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._extras import require
from ..errors import MrrotorError
from ..provenance import carried

LOCK_NAME = "mrrotor.lock"
MARKER = "mrrotor_sweep"
FORMAT = 1
MAX_PEAKS = 256
META_KEYS = ("model", "parameter", "values", "speed", "node", "continuation", "settings")
# rows of one point, in checksum order (done is written last and not part of it)
POINT_ARRAYS = (
    "section_x",
    "section_y",
    "peak_x",
    "trace_x",
    "trace_y",
    "final_q",
    "final_v",
    "final_time",
    "final_phi",
)


class StoreError(MrrotorError, ValueError):
    """A sweep store that cannot be used: not a sweep store, damaged, or in use."""

    _field_names = ("store", "array", "point", "reason")


@dataclass
class Point:
    """One computed point: section (revs, 2), peaks of x, trace (n, 2), final state, error."""

    section: np.ndarray
    peaks: np.ndarray
    trace: np.ndarray
    final: tuple | None
    error: str


def fingerprint(meta: dict) -> str:
    """SHA-256 of the sweep description (the keys of :data:`META_KEYS`)."""
    return hashlib.sha256(
        json.dumps({k: meta[k] for k in META_KEYS}, sort_keys=True).encode()
    ).hexdigest()


def table_shapes(n: int, record_revs: int, trace_len: int, n_dof: int) -> dict:
    """Shape, dtype and fill value of every array of a table of ``n`` points."""
    return {
        "section_x": ((n, record_revs), np.float64, np.nan),
        "section_y": ((n, record_revs), np.float64, np.nan),
        "peak_x": ((n, MAX_PEAKS), np.float64, np.nan),
        "trace_x": ((n, trace_len), np.float64, np.nan),
        "trace_y": ((n, trace_len), np.float64, np.nan),
        "final_q": ((n, n_dof), np.float64, np.nan),
        "final_v": ((n, n_dof), np.float64, np.nan),
        "final_time": ((n,), np.float64, np.nan),
        "final_phi": ((n,), np.float64, np.nan),
        "checksum": ((n, len(POINT_ARRAYS) + 1), np.uint64, 0),
        "done": ((n,), np.bool_, False),
    }


def table_bytes(n: int, record_revs: int, trace_len: int, n_dof: int) -> int:
    """Memory (bytes) of the result table, as read back into numpy arrays."""
    return sum(
        int(np.prod(shape)) * np.dtype(dtype).itemsize
        for shape, dtype, _ in table_shapes(n, record_revs, trace_len, n_dof).values()
    )


def _digest(data: bytes) -> int:
    # 63 bits of SHA-256, never 0 (0 is the fill value: "no checksum")
    return (int.from_bytes(hashlib.sha256(data).digest()[:8], "little") >> 1) | 1


def _checksums(rows: dict, error: str) -> np.ndarray:
    """One checksum per array row of the point (:data:`POINT_ARRAYS`) and one of its error."""
    sums = [
        _digest(np.ascontiguousarray(rows[k], dtype=np.float64).tobytes()) for k in POINT_ARRAYS
    ]
    return np.array([*sums, _digest(error.encode())], dtype=np.uint64)


def _point_rows(p: Point, shapes: dict) -> dict:
    """The rows of one point, padded with NaN to the table's widths."""

    def padded(values, width):
        row = np.full(width, np.nan)
        k = min(len(values), width)
        row[:k] = np.asarray(values, dtype=float)[:k]
        return row

    revs = shapes["section_x"][0][1]
    ntr = shapes["trace_x"][0][1]
    n_dof = shapes["final_q"][0][1]
    rows = {
        "section_x": padded(p.section[:, 0], revs),
        "section_y": padded(p.section[:, 1], revs),
        "peak_x": padded(p.peaks, MAX_PEAKS),
        "trace_x": padded(p.trace[:, 0], ntr),
        "trace_y": padded(p.trace[:, 1], ntr),
        "final_q": np.full(n_dof, np.nan),
        "final_v": np.full(n_dof, np.nan),
        "final_time": np.float64(np.nan),
        "final_phi": np.float64(np.nan),
    }
    if p.final is not None:
        rows["final_time"] = np.float64(p.final[0])
        rows["final_phi"] = np.float64(p.final[1])
        rows["final_q"] = np.asarray(p.final[2], dtype=float)
        rows["final_v"] = np.asarray(p.final[3], dtype=float)
    return rows


@contextlib.contextmanager
def _quiet_zarr():
    # our lock file sits in the group folder; zarr warns about any file it does not know
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not recognized as a component")
        yield


class _Lock:
    """An exclusive lock file in the store folder with the owner's host and pid."""

    def __init__(self, folder: Path):
        self.path = folder / LOCK_NAME
        self.held = False

    def _owner(self):
        try:
            info = json.loads(self.path.read_text())
            return str(info["host"]), int(info["pid"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    @staticmethod
    def _alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True

    def acquire(self, store: str):
        me = {"host": socket.gethostname(), "pid": os.getpid()}
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                owner = self._owner()
                if owner is None:
                    # being written by its owner right now, or garbage: look again
                    import time

                    time.sleep(0.05)
                    owner = self._owner()
                if owner is not None and owner[0] == me["host"] and owner[1] == me["pid"]:
                    raise StoreError(
                        f"store = {store!r} is already open for writing in this process",
                        store=store,
                        reason="in use",
                    ) from None
                if owner is not None and (owner[0] != me["host"] or self._alive(owner[1])):
                    raise StoreError(
                        f"store = {store!r} is in use by process {owner[1]} on {owner[0]} "
                        f"(lock file {self.path}); wait for it to finish, or remove the lock "
                        "file if that process is gone",
                        store=store,
                        reason="in use",
                    ) from None
                # stale: its owner is gone (or the file is unreadable): take it over
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()
                continue
            with os.fdopen(fd, "w") as f:
                json.dump(me, f)
            self.held = True
            return
        raise StoreError(
            f"store = {store!r}: could not take the lock file {self.path}",
            store=store,
            reason="in use",
        )

    def release(self):
        if self.held:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
            self.held = False


def _is_store(folder: Path) -> bool:
    return (folder / "zarr.json").is_file()


def _check_dedicated(folder: Path, store: str):
    """A new store needs a new or empty folder (a stale lock of ours may be there)."""
    if folder.exists() and not folder.is_dir():
        raise StoreError(
            f"store = {store!r} is a file, not a folder: give the path of a new folder",
            store=store,
            reason="not a folder",
        )
    if folder.is_dir() and not _is_store(folder):
        others = [p.name for p in folder.iterdir() if p.name != LOCK_NAME]
        if others:
            raise StoreError(
                f"store = {store!r} is a folder that holds other files ({', '.join(others[:3])}"
                f"{', ...' if len(others) > 3 else ''}) and is not a sweep store: give a "
                "dedicated path (a new or empty folder, e.g. 'sweep.zarr')",
                store=store,
                reason="not dedicated",
            )


def _read_meta(g, store: str) -> dict:
    attrs = dict(g.attrs)
    if attrs.get(MARKER) != FORMAT:
        raise StoreError(
            f"store = {store!r} is not a mrrotor sweep store (no '{MARKER}' attribute)",
            store=store,
            reason="not a sweep store",
        )
    missing = [k for k in (*META_KEYS, "fingerprint") if k not in attrs]
    if missing:
        raise StoreError(
            f"store = {store!r} is damaged: its metadata lacks {', '.join(missing)}",
            store=store,
            reason="damaged metadata",
        )
    meta = {k: attrs[k] for k in META_KEYS}
    try:
        fp = fingerprint(meta)
    except (TypeError, ValueError) as e:
        raise StoreError(
            f"store = {store!r} is damaged: unreadable metadata ({e})",
            store=store,
            reason="damaged metadata",
        ) from None
    if fp != attrs["fingerprint"]:
        raise StoreError(
            f"store = {store!r} is damaged: its metadata (model, parameter, values or settings) "
            "does not match its fingerprint",
            store=store,
            reason="damaged metadata",
        )
    meta["fingerprint"] = fp
    errs = attrs.get("errors", {})
    if not isinstance(errs, dict):
        raise StoreError(
            f"store = {store!r} is damaged: its 'errors' attribute is not a mapping",
            store=store,
            reason="damaged metadata",
        )
    meta["errors"] = errs
    meta["provenance"] = carried(attrs)
    return meta


def _open_group(store: str, mode: str):
    zarr = require("zarr", "sweep")

    try:
        with _quiet_zarr():
            return zarr.open_group(store, mode=mode)
    except (OSError, ValueError, KeyError) as e:
        raise StoreError(
            f"store = {store!r} cannot be read as a sweep store ({type(e).__name__}: {e})",
            store=store,
            reason="unreadable",
        ) from None


class ResultTable:
    """One row per parameter value; in memory (``store=None``) or in a Zarr store.

    ``meta`` describes the sweep (:data:`META_KEYS` and its ``fingerprint``). With a store:
    a new store is created in a dedicated folder; an existing one must hold the same sweep, and
    its damaged points are marked unfinished (so that the sweep recomputes them).
    """

    def __init__(self, n: int, shapes: dict, store=None, meta: dict | None = None):
        self.n, self.shapes = n, shapes
        self.group: Any = None
        self.store = None if store is None else str(store)
        self.damaged: list[tuple[int, str]] = []
        self._lock: _Lock | None = None
        if store is None:
            self.arrays = {k: np.full(s, f, dtype=d) for k, (s, d, f) in shapes.items()}
            self.errors: dict[int, str] = {}
        else:
            assert meta is not None, "a store needs the sweep's meta"
            with _quiet_zarr():
                self._open(Path(store), meta)

    # -- store -------------------------------------------------------------------------------
    def _open(self, folder: Path, meta: dict):
        store = self.store
        assert store is not None
        _check_dedicated(folder, store)
        folder.mkdir(parents=True, exist_ok=True)
        self._lock = _Lock(folder)
        self._lock.acquire(store)
        try:
            if _is_store(folder):
                g = _open_group(store, "a")
                old = _read_meta(g, store)
                if old["fingerprint"] != meta["fingerprint"]:
                    raise StoreError(
                        f"store = {store!r} holds a different sweep (model, parameter, values "
                        "or settings differ): refusing to resume it; use a new store",
                        store=store,
                        reason="different sweep",
                    )
                self.errors = {int(k): str(v) for k, v in old["errors"].items()}
                if not old["provenance"]:  # a store written before stores said how
                    g.attrs.update(meta.get("provenance", {}))
                self.group = g
                self.arrays = _check_arrays(g, self.shapes, store)
                self.damaged = verify(self.arrays, self.errors, self.n)
                for i, _ in self.damaged:
                    self.arrays["done"][i] = False  # rewrites an unreadable flag chunk too
                    self.arrays["checksum"][i] = np.zeros(len(POINT_ARRAYS) + 1, np.uint64)
                    self.errors.pop(i, None)
                if self.damaged:
                    self.group.attrs["errors"] = {str(k): v for k, v in self.errors.items()}
                    warnings.warn(
                        f"store = {store!r}: recomputing {len(self.damaged)} damaged point(s): "
                        + "; ".join(f"point {i} ({why})" for i, why in self.damaged[:5]),
                        RuntimeWarning,
                        stacklevel=4,
                    )
            else:
                # "a", not "w": "w" clears the folder, our lock file with it
                g = _open_group(store, "a")
                for k, (shape, dtype, fill) in self.shapes.items():
                    chunks = (1,) + shape[1:]
                    g.create_array(k, shape=shape, dtype=dtype, fill_value=fill, chunks=chunks)
                g.attrs.update(
                    {**{k: meta[k] for k in META_KEYS}, "fingerprint": meta["fingerprint"]}
                )
                g.attrs.update(meta.get("provenance", {}))  # how the store's sweep is computed
                g.attrs.update({"errors": {}, MARKER: FORMAT})
                self.group = g
                self.errors = {}
                self.arrays = {k: g[k] for k in self.shapes}
        except BaseException:
            self.close()
            raise

    def close(self):
        """Release the store's lock (the data stay)."""
        if self._lock is not None:
            self._lock.release()

    # -- rows --------------------------------------------------------------------------------
    @property
    def errors_map(self) -> dict[int, str]:
        return self.errors

    def done(self) -> np.ndarray:
        return np.asarray(self.arrays["done"][:], dtype=bool)

    def write(self, i: int, p: Point):
        rows = _point_rows(p, self.shapes)
        a = self.arrays
        for name in POINT_ARRAYS:
            a[name][i] = rows[name]
        if p.error:
            self.errors[i] = p.error
            if self.group is not None:
                self.group.attrs["errors"] = {str(k): v for k, v in self.errors.items()}
        a["checksum"][i] = _checksums(rows, p.error)
        a["done"][i] = True  # last: a point killed while being written is recomputed

    def final_state(self, i: int):
        t = float(self.arrays["final_time"][i])
        if not np.isfinite(t):
            return None
        return (
            t,
            float(self.arrays["final_phi"][i]),
            np.asarray(self.arrays["final_q"][i]),
            np.asarray(self.arrays["final_v"][i]),
        )

    def read(self, name):
        return np.asarray(self.arrays[name][:])

    def arrays_np(self) -> dict:
        """Every array as numpy."""
        return {k: self.read(k) for k in self.shapes}


def _check_arrays(g, shapes: dict, store: str) -> dict:
    arrays = {}
    have = set(g.array_keys())
    for k, (shape, _, _) in shapes.items():
        if k not in have:
            raise StoreError(
                f"store = {store!r} is damaged: array {k!r} is missing",
                store=store,
                array=k,
                reason="missing array",
            )
        a = g[k]
        if tuple(a.shape) != tuple(shape):
            raise StoreError(
                f"store = {store!r} is damaged: array {k!r} has shape {tuple(a.shape)}, the "
                f"sweep's settings need {tuple(shape)}",
                store=store,
                array=k,
                reason="wrong shape",
            )
        arrays[k] = a
    return arrays


def _read_rows(arr, name: str, n: int, bad: dict) -> np.ndarray | None:
    """The whole array, or (when a chunk cannot be decoded) the readable rows, with the
    unreadable points recorded in ``bad``."""
    try:
        return np.asarray(arr[:])
    except Exception:  # a truncated or garbage chunk: find which points are hit
        out = None
        for i in range(n):
            try:
                row = np.asarray(arr[i])
            except Exception as e:
                bad.setdefault(i, f"array {name!r}: unreadable chunk ({type(e).__name__})")
                continue
            if out is None:
                out = np.empty((n, *row.shape), dtype=row.dtype)
                out[...] = np.nan if row.dtype.kind == "f" else 0
            out[i] = row
        return out


def verify(arrays: dict, errors: dict, n: int) -> list[tuple[int, str]]:
    """The points whose stored data cannot be trusted, as (point, reason): finished points that
    do not match their checksum, and points whose flags cannot be read."""
    bad: dict[int, str] = {}
    done = _read_rows(arrays["done"], "done", n, bad)
    sums = _read_rows(arrays["checksum"], "checksum", n, bad)
    flags_bad = set(bad)
    if done is None or sums is None:
        return [(i, "its done flag or checksum cannot be read") for i in range(n)]
    data = {name: _read_rows(arrays[name], name, n, bad) for name in POINT_ARRAYS}
    readable = {name: a for name, a in data.items() if a is not None}
    for k in np.flatnonzero(done.astype(bool)):
        i = int(k)
        if i in bad:
            continue
        if len(readable) < len(POINT_ARRAYS):
            bad[i] = "unreadable array"
            continue
        rows = {name: readable[name][i] for name in POINT_ARRAYS}
        wrong = np.flatnonzero(_checksums(rows, errors.get(i, "")) != sums[i])
        if wrong.size:
            names = [*POINT_ARRAYS, "errors"]
            what = names[int(wrong[0])]
            bad[i] = (
                "its error message (the 'errors' attribute) does not match its checksum"
                if what == "errors"
                else f"array {what!r} does not match the point's checksum"
            )
    keep = [(i, why) for i, why in bad.items() if i in flags_bad or bool(done[i])]
    return sorted(keep, key=lambda t: t[0])


def read_store(store):
    """Open a sweep store for reading: (meta, zarr group), its metadata checked against its
    fingerprint. :func:`check_store` then verifies the points."""
    folder = Path(store)
    store = str(store)
    if not folder.exists():
        raise StoreError(f"store = {store!r} does not exist", store=store, reason="missing")
    if not _is_store(folder):
        raise StoreError(
            f"store = {store!r} is not a sweep store (no zarr.json)",
            store=store,
            reason="not a sweep store",
        )
    g = _open_group(store, "r")
    with _quiet_zarr():
        meta = _read_meta(g, store)
    return meta, g


def check_store(g, shapes: dict, meta: dict, store: str, n: int) -> tuple[dict, dict]:
    """The arrays (numpy) and errors of an opened store, every point verified. Raises
    :class:`StoreError` naming the store, the array and the point when anything is damaged (run
    the same sweep again on the store to recompute the damaged points)."""
    errors = {int(k): str(v) for k, v in meta["errors"].items()}
    with _quiet_zarr():
        arrays = _check_arrays(g, shapes, store)
        bad = verify(arrays, errors, n)
    if bad:
        i, why = bad[0]
        array = why.split("'")[1] if "'" in why else None
        raise StoreError(
            f"store = {store!r} is damaged at point {i} (value {meta['values'][i]!r}): {why}"
            + (f"; {len(bad) - 1} more damaged point(s)" if len(bad) > 1 else "")
            + ". Run the same sweep on this store again to recompute the damaged points",
            store=store,
            array=array,
            point=i,
            reason="damaged point",
        )
    with _quiet_zarr():
        return {k: np.asarray(a[:]) for k, a in arrays.items()}, errors

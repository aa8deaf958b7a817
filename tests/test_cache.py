"""The force-table cache of the finite bearings against hostile files at a table's path (a FIFO,
a link to /dev/zero, a sparse 3 GB file, a truncated file, another table's file, a damaged
byte), a folder that cannot be written, and several processes building the same table at once.

Every case runs in fresh interpreters (the tables are also kept in memory for the process) with
a cache folder of its own, under an address-space limit, so that a read without bound fails its
test instead of exhausting the machine; a hang fails on the subprocess timeout. The
``table_cache_stats()`` counts say whether a table was built, read or found in memory.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from memlimit import run_limited

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX files")

LIMIT = 2 * 2**30
"""Address space of a child (an import of mrrotor with its threads needs well under 1 GB): a
read of the 3 GB file or of /dev/zero cannot fit."""
PEAK_MB = 600
"""Largest resident memory of a child, MB (about 200 MB: the interpreter, numpy, xarray, the
core and one table). A file read whole (a 1 GB sparse file, /dev/zero up to the address-space
limit) goes far beyond it."""
TIMEOUT = 300
"""Seconds before a child counts as hung (a FIFO opened for reading waits for a writer)."""

BEARING = (
    "mr.FiniteBearing(node=0, radius=0.025, length=0.03, clearance=1e-4, viscosity=0.02, "
    "table=mr.ForceTable(eccentricity_points=16, angle_points=24, max_eccentricity=0.9){extra})"
)
STATES = "[(3e-5, -2e-5, 1e-3, -2e-3), (-5e-5, 4e-5, 0.0, 0.0), (1e-5, 7e-5, 2e-3, 1e-3)]"

CHILD = """
import json, resource, warnings
import mrrotor as mr
from mrrotor import _core
caught = []
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    bearings = [{bearings}]
    forces = [b.force(*s, speed=100.0).tolist() for b in bearings for s in {states}]
    # once more: the tables come from memory now
    again = [b.force(*s, speed=100.0).tolist() for b in bearings for s in {states}]
    caught = [(x.category.__name__, str(x.message)) for x in w
              if issubclass(x.category, mr.CacheWarning)]
assert forces == again
peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
s = _core.table_cache_stats()
stats = {{k: getattr(s, k) for k in ("built", "loaded", "memory", "rejected", "unwritten")}}
print(json.dumps({{"forces": forces, "stats": stats, "warnings": caught, "peak_mb": peak_mb}}))
"""


def bearing(extra: str = "") -> str:
    return BEARING.format(extra=extra)


def limited(args: list[str], cache, timeout: float = TIMEOUT) -> subprocess.CompletedProcess:
    """``python *args`` with the cache folder ``cache`` and an address space of LIMIT bytes."""
    return run_limited(args, LIMIT, timeout, env={"MRROTOR_CACHE_DIR": str(cache)})


def run(cache, bearings: list[str] | None = None) -> dict:
    """Evaluate ``bearings`` (expressions) at a few states in a fresh interpreter with the cache
    folder ``cache``; the forces, the cache counts and the CacheWarnings."""
    code = CHILD.format(bearings=", ".join(bearings or [bearing()]), states=STATES)
    res = limited(["-c", code], cache)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def table_files(cache) -> list:
    return sorted(p for p in cache.iterdir() if p.name.startswith("finite-"))


@pytest.fixture
def reference(tmp_path):
    """A cache folder with the table written by a first run, and that run's result."""
    cache = tmp_path / "cache"
    first = run(cache)
    assert first["stats"]["built"] == 1 and first["stats"]["loaded"] == 0
    (path,) = table_files(cache)
    return cache, path, first


def test_a_table_is_built_once_then_read_and_shared(reference):
    cache, path, first = reference
    size = path.stat().st_size
    # 16 x 24 nodes of 8 values, a 44-byte header and an 8-byte checksum
    assert size == 44 + 8 * 16 * 24 * 8 + 8
    # in the first process every evaluation after the first finds the table in memory
    assert first["stats"]["memory"] == 2 * 3 - 1
    # a new process reads it and gets the same forces, bit for bit
    second = run(cache, [bearing(), bearing()])
    assert second["stats"]["built"] == 0 and second["stats"]["loaded"] == 1
    assert second["forces"][: len(first["forces"])] == first["forces"]
    assert not first["warnings"] and not second["warnings"]
    # nothing else in the folder (no temporary files left)
    assert [p.name for p in cache.iterdir()] == [path.name]


def _hostile(path, kind: str, valid: bytes):
    path.unlink()
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dev_zero":
        path.symlink_to("/dev/zero")
    elif kind in ("sparse_1g", "sparse_3g"):
        with open(path, "wb") as f:
            f.truncate(int(kind[-2]) * 2**30)
    elif kind == "truncated":
        path.write_bytes(valid[: len(valid) // 2])
    elif kind == "longer":
        path.write_bytes(valid + b"\0" * 8)
    elif kind == "damaged":
        bad = bytearray(valid)
        bad[len(bad) // 2] ^= 0x10
        path.write_bytes(bytes(bad))
    else:  # pragma: no cover
        raise ValueError(kind)


@pytest.mark.parametrize(
    "kind", ["fifo", "dev_zero", "sparse_1g", "sparse_3g", "truncated", "longer", "damaged"]
)
def test_a_hostile_file_at_the_table_path_is_not_read_and_is_replaced(reference, kind):
    cache, path, first = reference
    valid = path.read_bytes()
    _hostile(path, kind, valid)
    res = run(cache)  # a child that hangs (a FIFO opened for reading) fails on TIMEOUT
    # not read (the memory of a child stays that of a run without the file)
    assert res["peak_mb"] < PEAK_MB, res["peak_mb"]
    # not used: rebuilt, to the same table
    assert res["stats"]["built"] == 1 and res["stats"]["loaded"] == 0
    assert res["stats"]["rejected"] == 1
    assert res["forces"] == first["forces"]
    # and replaced by a valid table file (a link is replaced, not its target)
    assert path.is_file() and not path.is_symlink()
    assert path.read_bytes() == valid
    assert run(cache)["stats"]["loaded"] == 1


def test_a_folder_at_the_table_path_is_not_read_and_the_cache_says_it_cannot_write(reference):
    cache, path, first = reference
    path.unlink()
    path.mkdir()
    res = run(cache)
    assert res["stats"]["built"] == 1 and res["stats"]["rejected"] == 1
    assert res["forces"] == first["forces"]
    assert len(res["warnings"]) == 1 and str(cache) in res["warnings"][0][1]


def test_another_tables_file_is_not_used(tmp_path):
    """A valid file of another geometry (another L/D, hence another key in its header) put at
    this table's path is rebuilt: the forces are those of this bearing."""
    a, b = tmp_path / "a", tmp_path / "b"
    mine = run(a)
    (pa,) = table_files(a)
    other = bearing().replace("length=0.03", "length=0.05")
    theirs = run(b, [other])
    (pb,) = table_files(b)
    assert pa.name != pb.name
    pa.write_bytes(pb.read_bytes())
    res = run(a)
    assert res["stats"]["rejected"] == 1 and res["stats"]["built"] == 1
    assert res["forces"] == mine["forces"] != theirs["forces"]
    # another table size (same geometry): another key, another file
    bigger = bearing().replace("eccentricity_points=16", "eccentricity_points=20")
    sized = run(a, [bigger])
    assert sized["stats"]["built"] == 1 and len(table_files(a)) == 2


@pytest.mark.parametrize("how", ["under_a_file", "read_only"])
def test_an_unwritable_folder_warns_once_and_keeps_the_tables_in_memory(tmp_path, how):
    if how == "under_a_file":
        # a cache path below a regular file: no one can create it, root included
        blocker = tmp_path / "not_a_folder"
        blocker.write_text("x")
        cache = blocker / "cache"
    else:
        if os.geteuid() == 0:
            pytest.skip("root writes into read-only folders")
        cache = tmp_path / "ro"
        cache.mkdir()
        cache.chmod(0o500)
    writable = run(tmp_path / "ok")
    # two bearings of one geometry and one of another, each evaluated many times
    other = bearing().replace("length=0.03", "length=0.05")
    res = run(cache, [bearing(), bearing(), other])
    try:
        # one table per geometry, each built once in this process
        assert res["stats"]["built"] == 2
        assert res["stats"]["memory"] >= 1 + 2 * 3  # the second bearing, and the repeats
        assert res["stats"]["unwritten"] == 2
        # said once, with the folder and the way out
        assert len(res["warnings"]) == 1, res["warnings"]
        category, message = res["warnings"][0]
        assert category == "CacheWarning"
        assert str(cache) in message and "MRROTOR_CACHE_DIR" in message
        # the same forces as with a writable cache
        assert res["forces"][: len(writable["forces"])] == writable["forces"]
    finally:
        if how == "read_only":
            cache.chmod(0o700)


BUILDER = """
import json, os, sys, time
import mrrotor as mr
from mrrotor import _core
b = {bearing}
print("READY", flush=True)
while not os.path.exists(sys.argv[1]):  # start together
    time.sleep(0.005)
f = b.force(3e-5, -2e-5, 1e-3, -2e-3, speed=100.0).tolist()
s = _core.table_cache_stats()
stats = {{k: getattr(s, k) for k in ("built", "loaded", "memory", "rejected", "unwritten")}}
print(json.dumps({{"force": f, "stats": stats}}))
"""


def test_concurrent_builders_leave_one_valid_table(tmp_path):
    cache = tmp_path / "cache"
    go = tmp_path / "go"
    # the default table size: a build of a second or more, so that the builders overlap
    code = BUILDER.format(
        bearing="mr.FiniteBearing(node=0, radius=0.025, length=0.03, clearance=1e-4, "
        "viscosity=0.02)"
    )
    env = {**os.environ, "MRROTOR_CACHE_DIR": str(cache), "RAYON_NUM_THREADS": "2"}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", code, str(go)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for _ in range(4)
    ]
    try:
        for p in procs:
            assert p.stdout.readline().strip() == "READY"
        go.write_text("")
        outs = [p.communicate(timeout=TIMEOUT) for p in procs]
    finally:
        for p in procs:
            p.kill()
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err[-3000:]
    results = [json.loads(out.strip().splitlines()[-1]) for out, _ in outs]
    assert all(r["force"] == results[0]["force"] for r in results)
    assert all(r["stats"]["built"] + r["stats"]["loaded"] == 1 for r in results)
    # one complete table, no temporary file left behind
    (path,) = table_files(cache)
    assert [p.name for p in cache.iterdir()] == [path.name]
    assert path.stat().st_size == 44 + 8 * 56 * 96 * 8 + 8
    # which the next process reads
    code_read = BUILDER.format(
        bearing="mr.FiniteBearing(node=0, radius=0.025, length=0.03, clearance=1e-4, "
        "viscosity=0.02)"
    )
    go.write_text("")
    res = subprocess.run(
        [sys.executable, "-c", code_read, str(go)],
        capture_output=True,
        text=True,
        env=env,
        timeout=TIMEOUT,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    last = json.loads(res.stdout.strip().splitlines()[-1])
    assert last["stats"]["loaded"] == 1 and last["stats"]["built"] == 0
    assert last["force"] == results[0]["force"]

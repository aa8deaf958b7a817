"""A sweep store never returns a wrong answer: damaged points are recomputed when resuming and
refused (naming the store, the array and the point) when opening; metadata are checked against
the fingerprint; a store is a dedicated folder, locked while it is written."""

import json
import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
from memlimit import run_code
from rotors import FAST, journal_rotor

import mrrotor as mr
from mrrotor.analysis import sweep
from mrrotor.analysis.store import StoreError

VALUES = np.linspace(1e-5, 3e-5, 4)
ARGS = dict(speed=200.0, node=2, progress=False, threads=1, **FAST)


def run(store=None, **kw):
    return mr.bifurcation(journal_rotor(), "disks[0].unbalance", VALUES, store=store, **ARGS, **kw)


@pytest.fixture(scope="module")
def reference():
    return run()


@pytest.fixture
def finished(tmp_path, reference):
    store = tmp_path / "sweep.zarr"
    run(store)
    return store


def count_calls(monkeypatch):
    real = sweep.run_points
    calls = []

    def counting(models, *a, **k):
        calls.append(len(models))
        return real(models, *a, **k)

    monkeypatch.setattr(sweep, "run_points", counting)
    return calls


def chunk(store, array, point):
    ndim = len(json.loads((store / array / "zarr.json").read_text())["shape"])
    return store / array / "c" / str(point) / ("0" if ndim == 2 else "")


def chunk_file(store, array, point):
    p = chunk(store, array, point)
    return p if p.is_file() else p.parent / str(point)


@pytest.mark.parametrize("array", ["section_x", "peak_x", "trace_x", "final_q", "final_time"])
@pytest.mark.parametrize("damage", ["delete", "truncate", "garbage"])
def test_damaged_chunk_is_refused_on_open_and_recomputed_on_resume(
    finished, reference, monkeypatch, array, damage
):
    f = chunk_file(finished, array, 2)
    assert f.is_file()
    if damage == "delete":
        f.unlink()
    elif damage == "truncate":
        f.write_bytes(f.read_bytes()[: max(1, f.stat().st_size // 2)])
    else:
        f.write_bytes(os.urandom(f.stat().st_size))
    with pytest.raises(StoreError, match=rf"point 2 .*{array}|{array}.*point 2") as e:
        mr.open_sweep(finished)
    assert str(finished) in str(e.value)
    assert e.value.point == 2 and e.value.store == str(finished)
    assert isinstance(e.value, ValueError)
    calls = count_calls(monkeypatch)
    with pytest.warns(RuntimeWarning, match="recomputing 1 damaged point"):
        again = run(finished)
    assert calls == [1]  # only the damaged point
    np.testing.assert_array_equal(again.x.values, reference.x.values)
    np.testing.assert_array_equal(again.trace_x.values, reference.trace_x.values)
    np.testing.assert_array_equal(again.peak_x.values, reference.peak_x.values)
    assert list(again.regime.values) == list(reference.regime.values)
    assert again.attrs["recomputed_damaged_points"] == [2]
    np.testing.assert_array_equal(mr.open_sweep(finished).x.values, reference.x.values)


def test_tampered_values_are_refused(finished):
    meta = json.loads((finished / "zarr.json").read_text())
    meta["attributes"]["values"][1] *= 2
    (finished / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(StoreError, match="does not match its fingerprint"):
        mr.open_sweep(finished)
    with pytest.raises(StoreError, match="does not match its fingerprint"):
        run(finished)


def test_tampered_error_message_is_a_damaged_point(tmp_path):
    store = tmp_path / "s.zarr"
    mr.bifurcation(
        journal_rotor(), "disks[0].unbalance", [1e-5, 5.0], store=store, **ARGS
    )  # the second point fails (contact)
    meta = json.loads((store / "zarr.json").read_text())
    assert "1" in meta["attributes"]["errors"]
    del meta["attributes"]["errors"]["1"]
    (store / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(StoreError, match="point 1"):
        mr.open_sweep(store)


@pytest.mark.parametrize("key", ["fingerprint", "settings", "values", "mrrotor_sweep"])
def test_missing_metadata_is_a_clear_error(finished, key):
    meta = json.loads((finished / "zarr.json").read_text())
    del meta["attributes"][key]
    (finished / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(StoreError, match=str(finished)):
        mr.open_sweep(finished)
    with pytest.raises(StoreError, match=str(finished)):
        run(finished)


def test_garbage_or_missing_group_metadata(finished):
    (finished / "zarr.json").write_text("{ not json")
    with pytest.raises(StoreError, match="cannot be read"):
        mr.open_sweep(finished)
    (finished / "zarr.json").unlink()
    with pytest.raises(StoreError, match="not a sweep store"):
        mr.open_sweep(finished)
    with pytest.raises(StoreError, match="not a sweep store|other files"):
        run(finished)


def test_missing_array_is_named(finished):
    import shutil

    shutil.rmtree(finished / "trace_y")
    with pytest.raises(StoreError, match="'trace_y' is missing"):
        mr.open_sweep(finished)


def test_a_folder_with_other_files_is_not_a_store(tmp_path):
    (tmp_path / "notes.txt").write_text("my thesis")
    with pytest.raises(StoreError, match="dedicated path"):
        run(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
    (tmp_path / "file.zarr").write_text("")
    with pytest.raises(StoreError, match="is a file"):
        run(tmp_path / "file.zarr")


def test_current_folder_is_refused(tmp_path, monkeypatch):
    (tmp_path / "data.csv").write_text("1,2\n")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(StoreError, match="dedicated path"):
        run(".")
    assert [p.name for p in tmp_path.iterdir()] == ["data.csv"]


def test_an_empty_folder_is_a_new_store(tmp_path, reference):
    store = tmp_path / "empty"
    store.mkdir()
    np.testing.assert_array_equal(run(store).x.values, reference.x.values)
    assert not (store / "mrrotor.lock").exists()  # released


def test_the_lock_is_held_while_the_points_are_computed(tmp_path, monkeypatch):
    real = sweep.run_points
    seen = []

    def checking(*a, **k):
        lock = tmp_path / "s.zarr" / "mrrotor.lock"
        seen.append(json.loads(lock.read_text())["pid"] if lock.exists() else None)
        return real(*a, **k)

    monkeypatch.setattr(sweep, "run_points", checking)
    run(tmp_path / "s.zarr")
    assert seen and all(pid == os.getpid() for pid in seen)
    assert not (tmp_path / "s.zarr" / "mrrotor.lock").exists()


def test_lock_held_by_a_live_process_is_refused(tmp_path):
    store = tmp_path / "s.zarr"
    store.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        import socket

        lock = {"host": socket.gethostname(), "pid": holder.pid}
        (store / "mrrotor.lock").write_text(json.dumps(lock))
        with pytest.raises(StoreError, match=f"in use by process {holder.pid}"):
            run(store)
    finally:
        holder.kill()
        holder.wait()


def test_stale_lock_is_taken_over(tmp_path, reference):
    import socket

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    store = tmp_path / "s.zarr"
    store.mkdir()
    (store / "mrrotor.lock").write_text(json.dumps({"host": socket.gethostname(), "pid": gone.pid}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(run(store).x.values, reference.x.values)


def test_two_processes_on_one_new_store(tmp_path):
    store = tmp_path / "shared.zarr"
    code = textwrap.dedent(
        f"""
        import numpy as np, mrrotor as mr
        from rotors import FAST, journal_rotor
        try:
            ds = mr.bifurcation(journal_rotor(), "disks[0].unbalance", np.linspace(1e-5, 4e-5, 8),
                                speed=200.0, node=2, progress=False, threads=1,
                                store={str(store)!r}, **FAST)
            print("done", int(ds.done.values.sum()))
        except mr.analysis.store.StoreError as e:
            print("refused", e)
        """
    )
    import concurrent.futures

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda _: run_code(code, cwd="tests", timeout=120), range(2)))
    for r in results:
        assert r.returncode == 0, r.stderr[-2000:]
        assert "Traceback" not in r.stderr
    outs = sorted(r.stdout.strip().splitlines()[-1] for r in results)
    assert outs[0] == "done 8"
    assert outs[1] == "done 8" or outs[1].startswith("refused") and "in use by process" in outs[1]
    np.testing.assert_array_equal(mr.open_sweep(store).done.values, True)


def test_the_default_rho_inf_resumes_a_store_and_another_is_refused(finished, monkeypatch):
    # a store written without the option (average acceleration) holds the same sweep as one
    # asked with rho_inf = 1; numerical dissipation makes it a different sweep
    meta = json.loads((finished / "zarr.json").read_text())
    assert "rho_inf" not in meta["attributes"]["settings"]  # (its provenance names the scheme)
    calls = count_calls(monkeypatch)
    run(finished, rho_inf=1.0)
    assert calls == []
    with pytest.raises(StoreError, match="different sweep"):
        run(finished, rho_inf=0.8)

"""Sweeps: parameter paths, bifurcation points, resume from a Zarr store after a kill, dask."""

import numpy as np
import pytest
from rotors import FAST, journal_rotor

import mrrotor as mr
from mrrotor.analysis import sweep
from mrrotor.analysis.params import get_parameter, with_parameter

UNBALANCE = dict(parameter="disks[0].unbalance", speed=200.0, node=2, progress=False)
"""The sweeps here: the journal rotor's disk unbalance at 200 rad/s, node 2 sampled."""


def unbalance_sweep(values, steady=FAST, **kw):
    """A bifurcation diagram over the unbalance with the steady-state options ``steady``."""
    return mr.bifurcation(journal_rotor(), values=values, **UNBALANCE, **steady, **kw)


def test_parameter_paths():
    r = journal_rotor()
    assert get_parameter(r, "disks[0].unbalance") == 2e-5
    r2 = with_parameter(r, "bearings[1].viscosity", 0.05)
    assert r2.bearings[1].viscosity == 0.05 and r.bearings[1].viscosity == 0.02
    with pytest.raises(ValueError, match="no field"):
        with_parameter(r, "disks[0].colour", 1.0)
    with pytest.raises(ValueError, match=r"disks\[3\]"):
        with_parameter(r, "disks[3].mass", 1.0)
    with pytest.raises(ValueError, match="viscosity"):
        with_parameter(r, "bearings[0].viscosity", -1.0)


def test_bifurcation_point_is_periodic_synchronous():
    ds = unbalance_sweep([1e-5, 2e-5])
    assert list(ds.regime.values) == ["periodic", "periodic"]
    assert list(ds.period.values) == [1, 1]
    # larger unbalance, larger orbit: the section point moves away from the equilibrium
    assert np.all(ds.error.values == "")


def test_failed_point_is_recorded_and_sweep_goes_on():
    # an absurd unbalance drives the journal into the wall: contact, recorded as an error
    ds = unbalance_sweep([1e-5, 5.0])
    assert ds.regime.values[0] == "periodic"
    assert ds.regime.values[1] == "failed"
    assert "contact" in ds.error.values[1] or "failed" in ds.error.values[1]


def test_resume_after_kill_recomputes_nothing(tmp_path, monkeypatch):
    values = np.linspace(1e-5, 4e-5, 6)
    args = dict(batch_size=2, threads=1)
    reference = unbalance_sweep(values, **args)
    store = tmp_path / "s.zarr"
    real = sweep.run_points
    calls = []

    def killed_after_two_batches(models, *a, **k):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(len(models))
        return real(models, *a, **k)

    monkeypatch.setattr(sweep, "run_points", killed_after_two_batches)
    part = unbalance_sweep(values, store=store, **args)
    assert part.attrs["interrupted"]
    assert part.done.values.sum() == 4
    calls.clear()

    def counting(models, *a, **k):
        calls.append(len(models))
        return real(models, *a, **k)

    monkeypatch.setattr(sweep, "run_points", counting)
    full = unbalance_sweep(values, store=store, **args)
    assert calls == [2]  # only the two unfinished points
    np.testing.assert_array_equal(full.x.values, reference.x.values)
    np.testing.assert_array_equal(full.trace_y.values, reference.trace_y.values)
    np.testing.assert_array_equal(sweep.open_sweep(store).x.values, reference.x.values)
    with pytest.raises(ValueError, match="different sweep"):
        unbalance_sweep(values[:3], store=store, **args)


def test_results_do_not_depend_on_threads():
    values = [1e-5, 2e-5, 3e-5]
    a = unbalance_sweep(values, threads=1)
    b = unbalance_sweep(values, threads=2, batch_size=3)
    np.testing.assert_array_equal(a.x.values, b.x.values)


def test_continuation_chain_stays_periodic():
    values = [1e-5, 2e-5]
    cont = unbalance_sweep(values, continuation=True)
    assert list(cont.period.values) == [1, 1]


@pytest.mark.parametrize("transient_revs", [2, 5])
def test_continued_point_has_a_section_point_every_recorded_revolution(transient_revs):
    # a point continued from the previous one's final state starts its record just past a
    # section crossing; the accumulated shaft angle may then end a rounding short of the last
    # crossing, which was lost (a NaN in a point without an error)
    kw = dict(transient_revs=transient_revs, record_revs=2, steps_per_rev=16, trace_per_rev=4)
    ds = unbalance_sweep([1e-5, 2e-5], steady=kw, continuation=True)
    assert list(ds.error.values) == ["", ""]
    assert np.all(np.isfinite(ds.x.values)) and np.all(np.isfinite(ds.y.values))
    # the synchronous orbit: both section points of a value coincide
    np.testing.assert_allclose(ds.x.values[:, 0], ds.x.values[:, 1], rtol=1e-3)


def test_dask_local_cluster_equals_local_run():
    distributed = pytest.importorskip("distributed")
    values = [1e-5, 2e-5, 3e-5, 4e-5]
    local = unbalance_sweep(values)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = unbalance_sweep(values, client=client, batch_size=1)
    np.testing.assert_array_equal(local.x.values, remote.x.values)
    np.testing.assert_array_equal(local.regime.values, remote.regime.values)


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(values=[]), "values"),
        (dict(values=[np.nan]), "values"),
        (dict(speed=None), "speed"),
        (dict(node=99), "node"),
        (dict(steps_per_rev=4), "steps_per_rev"),
        (dict(trace_per_rev=7), "trace_per_rev"),
        (dict(parameter="disks[0].nothing"), "nothing"),
    ],
)
def test_bad_sweep_arguments(kw, match):
    args = {**UNBALANCE, "values": [1e-5], **kw}
    with pytest.raises(ValueError, match=match):
        mr.bifurcation(journal_rotor(), **args)

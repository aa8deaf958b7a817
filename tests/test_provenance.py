"""Every result and every store says how it was made: the package version, a hash of the model,
the integration scheme (rho_inf with its alpha_m, alpha_f, beta, gamma), the time step and the
tolerances, all as netCDF-safe attributes that survive a store written and reopened."""

import math

import numpy as np
import pytest

import mrrotor as mr
from mrrotor.provenance import carried, model_sha256, provenance, scheme

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
FAST = dict(transient_revs=10, record_revs=4, steps_per_rev=32, trace_per_rev=8)


def journal_rotor(unbalance: float = 2e-5, viscosity: float = 0.02):
    """A light flexible rotor on two short bearings with a central unbalanced disk."""
    shaft = mr.Shaft(element_lengths=[0.1] * 4, outer_diameters=0.02, material=STEEL)
    brg = dict(radius=0.0125, length=0.01, clearance=1e-4, viscosity=viscosity)
    return mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(
                node=2, mass=2.0, polar_inertia=2e-3, diametral_inertia=1e-3, unbalance=unbalance
            )
        ],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=4, **brg)],
        gravity=9.81,
        damping_beta=1e-4,
    )


def check(attrs, model, read_back=False, **expected):
    """The provenance attributes of ``attrs``: present, netCDF-safe (``read_back``: as a file
    reader returns them, numpy scalars), of ``model``."""
    names = attrs["provenance"].split(",")
    assert {"mrrotor_version", "model_sha256"} <= set(names)
    kinds = (str, int, float, np.integer, np.floating) if read_back else (str, int, float)
    for k in names:
        assert isinstance(attrs[k], kinds), (k, attrs[k])
        assert not isinstance(attrs[k], bool | np.bool_), k
    assert attrs["mrrotor_version"] == mr.__version__
    assert attrs["model_sha256"] == model_sha256(model)
    for k, v in expected.items():
        assert attrs[k] == pytest.approx(v) if isinstance(v, float) else attrs[k] == v, k


def test_the_model_hash_is_of_the_model_only():
    a, b = journal_rotor(), journal_rotor()
    assert model_sha256(a) == model_sha256(b)
    assert model_sha256(a) == model_sha256(a.model_dump_json())  # a model or its JSON text
    assert model_sha256(a) == model_sha256(a.model_dump())
    assert model_sha256(a) != model_sha256(journal_rotor(unbalance=3e-5))
    assert len(model_sha256(a)) == 64


def test_scheme_coefficients_as_the_core_computes_them():
    s = scheme(1.0)
    assert s["scheme"] == "newmark"
    assert (s["alpha_m"], s["alpha_f"], s["beta"], s["gamma"]) == (0.5, 0.5, 0.25, 0.5)
    assert "beta=1/4, gamma=1/2" in s["integrator"]
    rho = 0.8
    s = scheme(rho)
    am, af = (2 * rho - 1) / (rho + 1), rho / (rho + 1)
    assert s["scheme"] == "generalized_alpha" and s["rho_inf"] == rho
    assert s["alpha_m"] == pytest.approx(am, rel=1e-15)
    assert s["alpha_f"] == pytest.approx(af, rel=1e-15)
    assert s["gamma"] == pytest.approx(0.5 - am + af, rel=1e-15)
    assert s["beta"] == pytest.approx(0.25 * (1 - am + af) ** 2, rel=1e-15)
    assert "rho_inf=0.8" in s["integrator"] and "beta=1/4" not in s["integrator"]


def test_values_are_netcdf_safe_and_derived_results_carry_them():
    p = provenance(journal_rotor(), dt=1e-5, flag=True, nodes=[1, 2], skipped=None, n=np.int64(3))
    assert p["flag"] == 1 and p["nodes"] == "[1, 2]" and p["n"] == 3 and "skipped" not in p
    assert type(p["n"]) is int
    c = carried({**p, "other": 1.0}, steps_per_rev=64)
    assert "other" not in c and c["steps_per_rev"] == 64 and c["dt"] == 1e-5
    assert c["provenance"].split(",") == [*p["provenance"].split(","), "steps_per_rev"]
    assert carried({"speed": 1.0}) == {}


@pytest.mark.parametrize("rho_inf", [1.0, 0.8])
def test_simulate(rho_inf):
    r = journal_rotor()
    ds = r.simulate(300.0, 2e-3, 1e-4, nodes=[2], tolerance=1e-9, rho_inf=rho_inf)
    check(ds.attrs, r, **scheme(rho_inf), dt=1e-4, tolerance=1e-9, max_halvings=6)
    if rho_inf != 1.0:
        assert ds.attrs["scheme"] == "generalized_alpha"
        assert "beta=1/4" not in ds.attrs["integrator"]


def test_the_same_model_gives_the_same_attributes():
    a = journal_rotor().simulate(300.0, 1e-3, 1e-4, nodes=[2])
    b = journal_rotor().simulate(300.0, 1e-3, 1e-4, nodes=[2])
    c = journal_rotor(viscosity=0.03).simulate(300.0, 1e-3, 1e-4, nodes=[2])
    assert a.attrs["model_sha256"] == b.attrs["model_sha256"] != c.attrs["model_sha256"]


def test_a_failed_run_keeps_them_on_its_partial_result():
    # MR bearings whose magnetic pull draws the journal to the wall
    r = mr.examples.mr_rotor()
    for b in r.bearings:
        b.current, b.permeability = 1.0, 4e-7 * np.pi
    w = 800 * 2 * np.pi / 60
    dt = 2 * np.pi / w / 256
    with pytest.raises(mr.SimulationError) as e:
        r.simulate(w, 2.0, dt, nodes=[4])
    check(e.value.result.attrs, r, **scheme(1.0), dt=dt)


def test_netcdf_file_keeps_them(tmp_path):
    pytest.importorskip("h5netcdf")
    import xarray as xr

    r = journal_rotor()
    ds = r.simulate(300.0, 1e-3, 1e-4, nodes=[2], rho_inf=0.9)
    mr.save_netcdf(ds, tmp_path / "sim.nc")
    back = xr.load_dataset(tmp_path / "sim.nc", engine="h5netcdf")
    check(back.attrs, r, read_back=True, **scheme(0.9), dt=1e-4)


def test_bifurcation_and_its_store(tmp_path):
    pytest.importorskip("zarr")
    r = journal_rotor()
    values = np.linspace(1e-5, 2e-5, 2)
    store = tmp_path / "sweep.zarr"
    kw = dict(speed=200.0, node=2, progress=False, threads=1, **FAST)
    ds = mr.bifurcation(r, "disks[0].unbalance", values, store=store, rho_inf=0.9, **kw)
    expected = dict(scheme(0.9), dt=2 * math.pi / (200.0 * 32), steps_per_rev=32, tolerance=1e-10)
    check(ds.attrs, r, **expected)
    back = mr.open_sweep(store)
    check(back.attrs, r, read_back=True, **expected)
    # resuming the finished store changes nothing
    again = mr.bifurcation(r, "disks[0].unbalance", values, store=store, rho_inf=0.9, **kw)
    check(again.attrs, r, **expected)


def test_speed_sweeps_and_waterfalls_give_the_range_of_steps():
    r = journal_rotor()
    speeds = [150.0, 300.0]
    ds = mr.waterfall(r, speeds, 2, progress=False, threads=1, **FAST)
    dts = [2 * math.pi / (w * 32) for w in speeds]
    check(ds.attrs, r, **scheme(1.0), dt_min=min(dts), dt_max=max(dts), record_revs=4)


def test_run_up():
    r = journal_rotor()
    ru = mr.run_up(r, 100.0, 200.0, 0.3, 2, steps_per_rev=16, progress=False)
    check(ru.attrs, r, **scheme(1.0), dt=2 * math.pi / (200.0 * 16), steps_per_rev=16)


def test_periodic_orbit_and_continuation(tmp_path):
    r = journal_rotor(unbalance=1e-5)
    orbit = mr.periodic_orbit(r, 200.0, steps_per_rev=64, rho_inf=0.9, node=2)
    check(orbit.orbit.attrs, r, **scheme(0.9), dt=orbit.period / 64, tol=1e-9, max_iter=40)
    res = mr.continuation(
        r,
        "disks[0].unbalance",
        1e-5,
        1.2e-5,
        speed=200.0,
        node=2,
        kind="periodic",
        steps_per_rev=64,
        max_points=4,
        progress=False,
    )
    check(res.attrs, r, steps_per_rev=64, tol=1e-9, scheme=res.attrs["scheme"])
    assert 0.0 <= res.attrs["rho_inf"] <= 1.0
    pytest.importorskip("h5netcdf")
    res.save(tmp_path / "cont.nc")
    back = mr.ContinuationResult.load(tmp_path / "cont.nc")
    check(back.attrs, r, read_back=True, steps_per_rev=64, scheme=res.attrs["scheme"])


def test_linear_analyses():
    r = journal_rotor()
    check(r.static_equilibrium(300.0).attrs, r)
    check(r.campbell([100.0, 200.0], n_modes=2).attrs, r, n_modes=2)
    resp = r.unbalance_response(np.linspace(100.0, 400.0, 8), nodes=[2])
    check(resp.attrs, r)
    check(mr.linear.api684(resp, (150.0, 300.0)).attrs, r)
    check(r.mode_shapes(300.0, n_modes=2).attrs, r)
    modes = r.modal(300.0)
    check(modes.attrs, r, method="dense", linearize=1)
    check(modes.to_dataset().attrs, r, method="dense")
    check(modes[:2].attrs, r)
    check(r.linear_stability(300.0).attrs, r)


def test_bearing_maps():
    from mrrotor.analysis.bearing_maps import coefficient_map, locus

    b = mr.ShortBearing(node=0, radius=0.0125, length=0.01, clearance=1e-4, viscosity=0.02)
    check(locus(b, 50.0, [100.0, 200.0]).attrs, b)
    check(coefficient_map(b, 200.0, [20.0, 50.0]).attrs, b)

"""Continuation of equilibria and periodic orbits, periodic orbits and linear stability from
Python: against the linear stability threshold, long transients and their Poincare sections."""

import numpy as np
import pytest
from rotors import CLEARANCE, rigid_rotor

import mrrotor as mr
from mrrotor.analysis.continuation import ContinuationResult


@pytest.fixture(scope="module")
def whirl():
    r = rigid_rotor()
    res = mr.continuation(r, "speed", 150.0, 1500.0, node=1, max_branches=2, progress=False)
    return r, res


def test_hopf_point_is_the_linear_stability_threshold(whirl):
    r, res = whirl
    hopf = [s for s in res.special_points if s.kind == "hopf"]
    assert hopf, res
    h = hopf[0]
    threshold = r.stability_threshold((150.0, 1500.0), xtol=1e-10)
    assert h.parameter == pytest.approx(threshold, rel=1e-6)
    assert h.refined and h.branch == 0
    # the whirl frequency: the critical eigenvalue at the threshold
    ls = r.linear_stability(threshold)
    assert h.frequency == pytest.approx(ls.critical.imag, rel=1e-6)
    eq = res.branches[0]
    assert eq.attrs["kind"] == "equilibrium"
    below = eq.parameter.values < h.parameter
    assert np.array_equal(eq.stable.values, below)
    assert h.child == 1 and res.branches[1].attrs["parent"] == 0
    assert h.criticality in ("supercritical", "subcritical")


def _transient_cycle(r, w, revs=3000):
    """Period (s), largest x of node 1 (m) and the state at the end of a long transient from the
    equilibrium kicked by 5 % of the clearance."""
    rev = 2 * np.pi / w
    start = r.simulate(w, 1e-3, 1e-5, initial="equilibrium", nodes=[1])
    kick = start.copy()
    q = kick.final_q.values.copy()
    for n in range(r.n_nodes):
        q[r.dof(n, "x")] += 0.05 * CLEARANCE
    kick["final_q"] = ("dof", q)
    ds = r.simulate(w, revs * rev, rev / 128, initial=kick, nodes=[1], velocities=True)
    t = ds.time.values
    y = ds.y.sel(node=1).values
    x = ds.x.sel(node=1).values
    tail = t > t[-1] - 40 * rev
    ym = y[tail].mean()
    up = np.nonzero((y[:-1] < ym) & (y[1:] >= ym) & tail[:-1])[0]
    tc = t[up] + (ym - y[up]) / (y[up + 1] - y[up]) * (t[up + 1] - t[up])
    return float(np.mean(np.diff(tc))), float(x[tail].max()), ds


def test_limit_cycle_branch_against_long_transients(whirl):
    r, res = whirl
    lc = res.branches[1]
    assert lc.attrs["kind"] == "limit_cycle"
    stable = lc.stable.values
    mu = np.abs(lc.multiplier_re.values + 1j * lc.multiplier_im.values).max(axis=1)
    ok = np.nonzero(stable & (mu < 0.95))[0]
    assert ok.size >= 2, lc
    for i in (ok[0], ok[len(ok) // 2]):
        w = float(lc.parameter[i])
        period, xmax, _ = _transient_cycle(r, w)
        # the transient's crossings are interpolated (~1e-4 of a step): compare to 1e-4
        assert float(lc.period[i]) == pytest.approx(period, rel=1e-4)
        # the orbit's samples: the maximum between samples differs by ~(2 pi / 256)^2 / 8
        assert float(lc.x_max.sel(node=1)[i]) == pytest.approx(xmax, rel=2e-3, abs=2e-3 * CLEARANCE)


def test_hysteresis_matches_the_criticality(whirl):
    r, res = whirl
    h = next(s for s in res.special_points if s.kind == "hopf")
    lc = res.branches[1]
    below = lc.parameter.values < h.parameter
    if h.criticality == "subcritical" or below.any():
        # cycles below the threshold: a large kick there ends on a limit cycle, a small one
        # decays to the (stable) equilibrium
        w = float(lc.parameter.values[below].min()) * 0.5 + 0.5 * h.parameter
        rev = 2 * np.pi / w
        eq = r.static_equilibrium(w)
        ends = []
        for size in (0.02, 0.6):
            start = r.simulate(w, 1e-3, 1e-5, initial="equilibrium", nodes=[1])
            q = start.final_q.values.copy()
            for n in range(r.n_nodes):
                q[r.dof(n, "x")] += size * CLEARANCE
            start["final_q"] = ("dof", q)
            ds = r.simulate(w, 1500 * rev, rev / 128, initial=start, nodes=[1])
            x = ds.x.sel(node=1).values - eq.x.sel(node=1).values
            ends.append(np.abs(x[-256:]).max())
        assert ends[0] < 1e-3 * CLEARANCE
        assert ends[1] > 0.05 * CLEARANCE
    else:
        # supercritical without a fold below: every cycle above the threshold
        assert not below.any()


def test_periodic_orbit_of_the_whirl_and_its_multipliers(whirl):
    r, res = whirl
    lc = res.branches[1]
    stable = np.nonzero(lc.stable.values)[0]
    i = int(stable[len(stable) // 3])
    w = float(lc.parameter[i])
    # the map the result is of (average acceleration, or generalized alpha where it fell back)
    orbit = mr.periodic_orbit(r, w, period="auto", node=1, rho_inf=res.attrs["rho_inf"])
    assert orbit.autonomous and orbit.stable
    assert orbit.period == pytest.approx(float(lc.period[i]), rel=1e-6)
    mu = lc.multiplier_re[i].values + 1j * lc.multiplier_im[i].values
    assert np.abs(orbit.multipliers[:3] - mu[:3]).max() < 1e-5
    assert abs(orbit.trivial - 1) < 1e-6
    # the same orbit sampled from another phase: maxima within (2 pi / 256)^2 / 8
    xmax = float(orbit.orbit.x.sel(node=1).max())
    assert xmax == pytest.approx(float(lc.x_max.sel(node=1)[i]), rel=1e-4)


def test_forced_orbit_multipliers_against_transient_sections():
    # an unbalanced rotor below its threshold: a stable forced orbit; the sections of a transient
    # from a kicked orbit point decay as the dominant multiplier
    r = rigid_rotor(unbalance=2e-6)
    w = 300.0
    orbit = mr.periodic_orbit(r, w, node=1)
    assert not orbit.autonomous and orbit.stable
    assert orbit.period == pytest.approx(2 * np.pi / w, rel=1e-14)
    n = r.n_dof
    q0, v0 = orbit.x0[:n].copy(), orbit.x0[n:].copy()
    kick = r.simulate(w, 1e-5, 1e-6, initial="equilibrium", nodes=[1])
    delta = 1e-6 * CLEARANCE
    q0[r.dof(1, "x")] += delta
    kick["final_q"] = ("dof", q0)
    kick["final_v"] = ("dof", v0)
    kick["final_time"] = 0.0
    kick["final_phi"] = 0.0
    steps = 256
    ds = r.simulate(w, 60 * orbit.period, orbit.period / steps, initial=kick, nodes=[1])
    x = ds.x.sel(node=1).values[::steps]
    dev = np.abs(x - orbit.x0[r.dof(1, "x")])
    # deviations along the dominant multiplier: the decay per period over the tail
    mu = orbit.multipliers
    rate = np.exp(np.polyfit(np.arange(30, 60), np.log(dev[30:60] + 1e-300), 1)[0])
    assert rate == pytest.approx(np.abs(mu[0]), rel=0.05)


def test_continuation_over_a_model_parameter_and_save(tmp_path):
    r = rigid_rotor(unbalance=1e-6)
    res = mr.continuation(
        r, "disks[0].unbalance", 1e-6, 2e-5, speed=400.0, node=[0, 1], progress=False
    )
    b = res.branches[0]
    assert b.attrs["kind"] == "forced" and b.attrs["end"].startswith("reached the end")
    assert b.parameter.values[0] == 1e-6 and b.parameter.values[-1] == 2e-5
    # the orbit radius grows with the unbalance, nearly linearly while small
    amp = b.amplitude.sel(node=1).values
    assert np.all(np.diff(amp) > 0)
    assert amp[0] * 20 == pytest.approx(amp[-1], rel=0.3)
    p = tmp_path / "cont.nc"
    res.save(p)
    back = ContinuationResult.load(p)
    assert len(back.branches) == len(res.branches)
    np.testing.assert_array_equal(back.branches[0].parameter, b.parameter)
    assert back.branches[0].attrs["end"] == b.attrs["end"]


def test_bad_input_is_refused():
    r = rigid_rotor()
    with pytest.raises(mr.ModelError, match="stop"):
        mr.continuation(r, "speed", 100.0, 100.0, progress=False)
    with pytest.raises(mr.ModelError, match="kind"):
        mr.continuation(r, "speed", 100.0, 200.0, kind="torus", progress=False)
    with pytest.raises(ValueError, match="max_points"):
        mr.continuation(r, "speed", 100.0, 200.0, max_points=10**9, progress=False)
    with pytest.raises(mr.ModelError, match="speed"):
        mr.continuation(r, "bearings[0].viscosity", 0.1, 0.2, progress=False)
    with pytest.raises(ValueError, match="no field"):
        mr.continuation(r, "bearings[0].colour", 0.1, 0.2, speed=300.0, progress=False)
    with pytest.raises(mr.ModelError, match="equilibrium"):
        mr.continuation(rigid_rotor(1e-6), "speed", 100.0, 200.0, kind="equilibrium")
    with pytest.raises(ValueError, match="node"):
        mr.continuation(r, "speed", 100.0, 200.0, node=99, progress=False)
    with pytest.raises(mr.ModelError, match="speed"):
        mr.periodic_orbit(r, float("nan"))
    # no orbit at rest, no film load there
    with pytest.raises(mr.ModelError, match="must not contain 0"):
        mr.continuation(r, "speed", -100.0, 100.0, progress=False)
    # the end of a model-parameter range is checked before any work
    with pytest.raises(ValueError, match="viscosity"):
        mr.continuation(r, "bearings[0].viscosity", 0.1, -0.2, speed=300.0, progress=False)


def test_forcing_continued_from_zero_gives_forced_orbits_from_the_equilibrium():
    r = rigid_rotor()
    res = mr.continuation(
        r, "disks[0].unbalance", 0.0, 2e-5, speed=300.0, node=1, switch=False, progress=False
    )
    b = res.branches[0]
    # forced orbits all along (not equilibria of the unforced start)
    assert b.attrs["kind"] == "forced" and b.attrs["end"].startswith("reached the end")
    # without unbalance the orbit is the static equilibrium at rest
    n = r.n_dof
    q = r.linear_stability(300.0).q
    np.testing.assert_allclose(b.state.values[0][:n], q, rtol=0, atol=1e-9 * CLEARANCE)
    assert np.abs(b.state.values[0][n:]).max() < 1e-9 * CLEARANCE * 300.0
    amp = b.amplitude.sel(node=1).values
    assert amp[0] < 1e-9 * CLEARANCE and amp[-1] > 1e-3 * CLEARANCE


def test_a_branch_without_points_keeps_the_dataset_shapes():
    from mrrotor.analysis.continuation import _branch_dataset

    empty: dict = {
        "measures": np.zeros((0, 0, 5)),
        "parameter": np.zeros(0),
        "period": np.zeros(0),
        "stable": [],
        "unstable": [],
        "iterations": [],
        "step": np.zeros(0),
        "tangent_p": np.zeros(0),
        "trivial": np.zeros(0),
        "spectrum_re": np.zeros((0, 0)),
        "spectrum_im": np.zeros((0, 0)),
        "resolved": np.zeros((0, 0), bool),
        "mode_frequency": np.zeros((0, 0)),
        "unresolved_unstable": [],
        "state": np.zeros((0, 0)),
        "kind": "limit_cycle",
        "multiple": 1,
        "parent": 0,
        "end": "lost at its start",
        "end_reason": "lost",
        "note": "",
        "lost_unresolved": 0,
    }
    ds = _branch_dataset(mr._core.ContinuationBranch(**empty), "speed", [0, 1], None, "multipliers")
    assert ds.sizes["point"] == 0 and ds.sizes["node"] == 2
    assert ds.x_max.shape == (0, 2) and ds.attrs["end"] == "lost at its start"


def test_shooting_failure_is_a_convergence_error_with_the_residual():
    r = rigid_rotor(unbalance=1e-6)
    bad = np.zeros(2 * r.n_dof)
    bad[r.dof(0, "x")] = 0.9 * CLEARANCE
    with pytest.raises(mr.ConvergenceError) as e:
        mr.periodic_orbit(r, 400.0, initial=bad, max_iter=1)
    assert isinstance(e.value, mr.errors.ShootingError)
    assert e.value.residual > 0 and e.value.iterations <= 1


def test_callback_stop_keeps_what_was_computed():
    r = rigid_rotor()
    calls = []

    def stop_after_three(branch, points, value, stable):
        calls.append(points)
        return points < 3

    out = mr._core.continuation(
        r._data(), "speed", 150.0, 1500.0, {}, None, 0.0, "auto", None, None, stop_after_three
    )
    assert out.interrupted
    assert len(out.branches) == 1 and len(out.branches[0].parameter) == 3
    assert out.branches[0].end == "interrupted"


def test_cli_continue_writes_the_branches_and_the_plot(tmp_path, capsys):
    from mrrotor.cli import main

    model = tmp_path / "rigid.toml"
    rigid_rotor().to_toml(model)
    out = tmp_path / "out"
    args = ["continue", str(model), "--start", "150", "--stop", "1500", "--quick", "--quiet"]
    assert main([*args, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "hopf at speed = 390.8" in text
    back = ContinuationResult.load(out / "continuation.nc")
    assert back.branches[0].attrs["kind"] == "equilibrium"
    assert (out / "continuation.png").stat().st_size > 10_000
    # a model parameter needs the running speed: an input error (exit 2)
    bad = ["continue", str(model), "--parameter", "bearings[0].viscosity"]
    assert main([*bad, "--start", "0.1", "--stop", "0.2", "--out", str(out)]) == 2

"""Periodic orbits and continuation of a rotor whose bearings sit on support masses (the film
acts between journal and housing), against long transients by ``simulate``."""

import numpy as np
import pytest
from rotors import CLEARANCE, on_supports, rigid_rotor

import mrrotor as mr

STEPS = 128


def _sections(r, w, revolutions):
    period = 2 * np.pi / w
    ds = r.simulate(w, revolutions * period, period / STEPS, initial="equilibrium", nodes=[1])
    return ds


def test_forced_orbit_on_supports_is_the_transient_s_limit():
    r = on_supports()
    w = 300.0
    orbit = mr.periodic_orbit(r, w, steps_per_rev=STEPS, node=1)
    assert orbit.stable and not orbit.autonomous
    ds = _sections(r, w, 600)
    q = ds.final_q.values
    # the whole state, support DOFs included, at the end of the transient
    n = r.n_dof
    np.testing.assert_allclose(orbit.x0[:n], q, rtol=0, atol=1e-9 * CLEARANCE)
    sy = r.support_dof(0, "y")
    assert orbit.x0[sy] < -1e-7  # the housing sags under the rotor's weight


def test_continuation_on_supports_follows_the_transients():
    r = on_supports()
    res = mr.continuation(
        r, "speed", 250.0, 350.0, node=1, steps_per_rev=STEPS, max_points=100, progress=False
    )
    b = res.branches[0]
    assert b.attrs["kind"] == "forced" and b.attrs["end"].startswith("reached the end")
    assert b.parameter.values[-1] == 350.0
    ds = _sections(r, 350.0, 600)
    np.testing.assert_allclose(
        b.state.values[-1][: r.n_dof], ds.final_q.values, rtol=0, atol=1e-9 * CLEARANCE
    )
    # the stability on the branch is that of the orbit at each point
    i = b.sizes["point"] // 2
    o = mr.periodic_orbit(r, float(b.parameter[i]), steps_per_rev=STEPS, node=1)
    assert bool(b.stable[i]) == o.stable
    mu = b.multiplier_re[i].values + 1j * b.multiplier_im[i].values
    assert np.abs(np.abs(mu[:3]) - np.abs(o.multipliers[:3])).max() < 1e-6


def test_supports_change_the_orbit():
    # the same rotor on rigid housings has another orbit: the supports are in the model
    w = 300.0
    soft = mr.periodic_orbit(on_supports(), w, steps_per_rev=STEPS, node=1)
    rigid = mr.periodic_orbit(rigid_rotor(2e-5), w, steps_per_rev=STEPS, node=1)
    x_soft = float(soft.orbit.x.sel(node=1).max() - soft.orbit.x.sel(node=1).min())
    x_rigid = float(rigid.orbit.x.sel(node=1).max() - rigid.orbit.x.sel(node=1).min())
    assert abs(x_soft / x_rigid - 1) > 1e-3


def test_equilibria_on_supports_lose_stability_at_the_linear_threshold():
    # without unbalance: the equilibria, the film acting on the journal relative to its housing
    r = on_supports(unbalance=0.0)
    res = mr.continuation(r, "speed", 150.0, 1500.0, node=1, switch=False, progress=False)
    b = res.branches[0]
    assert b.attrs["kind"] == "equilibrium"
    # every point is the static equilibrium (journal and housings, the housings sagging)
    i = b.sizes["point"] // 2
    q = r.linear_stability(float(b.parameter[i])).q
    np.testing.assert_allclose(b.state.values[i], q, rtol=0, atol=1e-9 * CLEARANCE)
    assert q[r.support_dof(0, "y")] < -1e-7
    hopf = [s for s in res.special_points if s.kind == "hopf"]
    assert hopf, res
    # mrrotor.linear's modal analysis (support-aware linearized matrices, LAPACK)
    threshold = r.stability_threshold((150.0, 1500.0), xtol=1e-10)
    assert hopf[0].parameter == pytest.approx(threshold, rel=1e-6)

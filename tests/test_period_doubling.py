"""A period doubling of the forced orbit of an unbalanced rigid rotor on two short bearings.

With a sizeable unbalance (rho = m e / (M c) = 0.30) the synchronous orbit of a rigid rotor in
short journal bearings loses stability below the whirl threshold through a multiplier at -1 and
a period-2 (subharmonic) orbit takes over, the first step of the period-doubling route to chaos
of Adiletta, Guido and Rossi (Nonlinear Dynamics 10, 1996, 251-269). The references here are
independent of the continuation: long transients by ``simulate`` and their Poincare sections
(one sample per revolution), and the sign of the multiplier + 1 of single shooting solutions at
speeds bracketing the located point.
"""

import numpy as np
import pytest
from rotors import CLEARANCE, rigid_rotor

import mrrotor as mr

UNBALANCE = 3e-4  # kg m: e = 0.125 mm on the 2.4 kg disk, 0.30 of the clearance
STEPS = 128  # per revolution, in the continuation, the orbits and the transients alike
START, STOP = 300.0, 350.0  # rad/s


@pytest.fixture(scope="module")
def doubling():
    r = rigid_rotor(unbalance=UNBALANCE)
    res = mr.continuation(
        r, "speed", START, STOP, node=1, steps_per_rev=STEPS, max_branches=2, progress=False
    )
    return r, res


def _sections(r, w, revolutions):
    """(x, y) of node 1 (m) once per revolution, at shaft angle 0, of a transient from the static
    equilibrium."""
    period = 2 * np.pi / w
    ds = r.simulate(w, revolutions * period, period / STEPS, initial="equilibrium", nodes=[1])
    x = ds.x.sel(node=1).values[::STEPS]
    y = ds.y.sel(node=1).values[::STEPS]
    return np.c_[x, y]


def _pd(res):
    pds = [s for s in res.special_points if s.kind == "period_doubling"]
    assert len(pds) == 1, res
    return pds[0]


def test_the_forced_orbit_doubles_its_period(doubling):
    r, res = doubling
    pd = _pd(res)
    assert pd.branch == 0 and pd.refined
    assert START < pd.parameter < STOP
    assert pd.critical.real == pytest.approx(-1.0, abs=1e-8) and pd.critical.imag == 0.0
    one = res.branches[0]
    assert one.attrs["kind"] == "forced" and one.attrs["multiple"] == 1
    assert np.array_equal(one.stable.values, one.parameter.values < pd.parameter)
    # the 2T branch starts at the point, stable (a supercritical doubling), and reaches the end
    assert pd.child == 1
    two = res.branches[1]
    assert two.attrs["multiple"] == 2 and two.attrs["parent"] == 0
    assert two.parameter.values[0] == pytest.approx(pd.parameter, rel=1e-4)
    assert two.parameter.values[-1] == STOP and two.stable.values.all()
    assert np.all(np.diff(two.parameter.values) > 0)
    # the period of the 2T branch is two revolutions
    np.testing.assert_allclose(two.period.values, 4 * np.pi / two.parameter.values, rtol=1e-13)


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_the_located_point_is_where_a_multiplier_crosses_minus_one(doubling, side):
    # shooting at 1e-8 (relative) either side: the multiplier nearest -1 is real and on the
    # side of -1 that the stability change says
    r, res = doubling
    pd = _pd(res)
    w = pd.parameter * (1 + side * 1e-8)
    orbit = mr.periodic_orbit(r, w, steps_per_rev=STEPS, node=1, tol=1e-11)
    mu = orbit.multipliers[np.argmin(np.abs(orbit.multipliers + 1))]
    assert abs(mu.imag) == 0.0 and abs(mu + 1) < 1e-6
    assert (mu.real + 1) * side < 0  # -1 < mu before the point, mu < -1 after it
    assert orbit.stable == (side < 0)


def test_transients_settle_on_1t_before_and_on_2t_after(doubling):
    r, res = doubling
    pd = _pd(res)
    two = res.branches[1]
    # before the point: one section point, the 1T orbit's
    before = 0.99 * pd.parameter
    s = _sections(r, before, 2000)
    assert np.abs(s[-1] - s[-2]).max() < 1e-9 * CLEARANCE
    orbit = mr.periodic_orbit(r, before, steps_per_rev=STEPS, node=1)
    dx, dy = r.dof(1, "x"), r.dof(1, "y")
    np.testing.assert_allclose(s[-1], orbit.x0[[dx, dy]], rtol=0, atol=1e-9 * CLEARANCE)
    # past the point (at the end of the 2T branch, 1.1 % above it): two section points that
    # alternate, equal to the 2T orbit's points at shaft angle 0 and one revolution later
    assert STOP / pd.parameter - 1 < 0.015
    s = _sections(r, STOP, 2000)
    assert np.abs(s[-1] - s[-3]).max() < 1e-9 * CLEARANCE
    assert np.abs(s[-1] - s[-2]).max() > 0.1 * CLEARANCE
    x0 = two.state.values[-1]
    orbit2 = mr.periodic_orbit(r, STOP, period=2, steps_per_rev=STEPS, initial=x0, node=1)
    np.testing.assert_allclose(orbit2.x0, x0, rtol=0, atol=1e-9 * np.abs(x0).max())
    tr = orbit2.orbit
    points = [
        (float(tr.x.sel(node=1)[k]), float(tr.y.sel(node=1)[k])) for k in (0, STEPS)
    ]  # the orbit's states at t = 0 and t = T (the shaft at angle 0 both times)
    assert tr.time.values[STEPS] == pytest.approx(2 * np.pi / STOP, rel=1e-12)
    last = [tuple(s[-1]), tuple(s[-2])]
    # the transient's phase in the 2T cycle is its own: match the two points as a set
    if abs(last[0][0] - points[0][0]) > abs(last[1][0] - points[0][0]):
        last.reverse()
    np.testing.assert_allclose(np.array(last), np.array(points), rtol=0, atol=1e-9 * CLEARANCE)

"""Bearing force laws through the Python API: Ocvirk closed forms, finite-difference Jacobians,
MR limits, classical linearized coefficients and the Lund stability threshold."""

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings
from rotors import mr_bearing

import mrrotor as mr

R, L, C, MU = 0.0115, 0.014, 0.42e-3, 0.2
SHORT = mr.ShortBearing(node=0, radius=R, length=L, clearance=C, viscosity=MU)


@pytest.mark.parametrize("eps", [0.05, 0.3, 0.6, 0.9, 0.95])
def test_ocvirk_steady_forces(eps):
    w = 300.0
    theta = 0.7  # journal direction: the result must not depend on it
    x, y = eps * C * np.cos(theta), eps * C * np.sin(theta)
    f = SHORT.force(x, y, 0.0, 0.0, w)
    er = np.array([np.cos(theta), np.sin(theta)])
    et = np.array([-np.sin(theta), np.cos(theta)])  # direction of rotation
    radial = -f @ er
    tangential = f @ et
    k = MU * w * R * L**3 / C**2
    assert radial == pytest.approx(k * eps**2 / (1 - eps**2) ** 2, rel=1e-9)
    assert tangential == pytest.approx(k * np.pi * eps / (4 * (1 - eps**2) ** 1.5), rel=1e-9)
    att = np.arctan2(tangential, radial)
    assert np.tan(att) == pytest.approx(np.pi * np.sqrt(1 - eps**2) / (4 * eps), rel=1e-9)


def test_broadcasting_shapes():
    x = np.linspace(-1e-4, 1e-4, 5)[:, None]
    y = np.linspace(-1e-4, 1e-4, 3)[None, :]
    assert SHORT.force(x, y, 0.0, 0.0, 100.0).shape == (5, 3, 2)
    assert SHORT.jacobian(x, y, 0.0, 0.0, 100.0).shape == (5, 3, 2, 4)
    assert SHORT.force(1e-4, 0.0, 0.0, 0.0, 100.0).shape == (2,)


def fd_jacobian(b, s, w, rel=1e-6):
    J = np.empty((2, 4))
    scale = np.array([C, C, C * abs(w) + 1e-3, C * abs(w) + 1e-3])
    if isinstance(b, mr.MRBearing):
        scale = np.array([1e-5, 1e-5, 1e-5 * abs(w) + 1e-4, 1e-5 * abs(w) + 1e-4])
    for j in range(4):
        h = rel * scale[j]
        sp, sm = np.array(s, float), np.array(s, float)
        sp[j] += h
        sm[j] -= h
        J[:, j] = (b.force(*sp, w) - b.force(*sm, w)) / (2 * h)
    return J


states = st.tuples(
    st.floats(0.05, 0.9),
    st.floats(0, 2 * np.pi),
    st.floats(-1, 1),
    st.floats(-1, 1),
    st.floats(-600, 600).filter(lambda w: abs(w) > 1),
)


@settings(max_examples=40, deadline=None)
@given(states)
def test_short_jacobian_matches_finite_differences(s):
    eps, th, a, b, w = s
    x, y = eps * C * np.cos(th), eps * C * np.sin(th)
    v = 0.3 * C * w
    state = (x, y, a * v, b * v)
    J = SHORT.jacobian(*state, w)
    Jfd = fd_jacobian(SHORT, state, w)
    np.testing.assert_allclose(J, Jfd, rtol=1e-6, atol=1e-6 * np.abs(J).max())


@settings(max_examples=30, deadline=None)
@given(states, st.floats(0.0, 2.0), st.sampled_from(["half_turns", "full_turns"]))
def test_mr_jacobian_matches_finite_differences(s, current, mmf):
    eps, th, a, b, w = s
    b_ = mr_bearing(current, permeability=4e-7 * np.pi * 1e-6, mmf=mmf)
    x, y = eps * 1e-5 * np.cos(th), eps * 1e-5 * np.sin(th)
    v = 0.3 * 1e-5 * w
    state = (x, y, a * v, b * v)
    J = b_.jacobian(*state, w)
    Jfd = fd_jacobian(b_, state, w)
    np.testing.assert_allclose(J, Jfd, rtol=1e-5, atol=1e-6 * np.abs(J).max())


@settings(max_examples=30, deadline=None)
@given(states, st.floats(0, 2 * np.pi))
def test_rotational_invariance(s, rot):
    eps, th, a, b, w = s
    c, sn = np.cos(rot), np.sin(rot)
    Q = np.array([[c, -sn], [sn, c]])
    for brg, cl in ((SHORT, C), (mr_bearing(0.8), 1e-5)):
        p = eps * cl * np.array([np.cos(th), np.sin(th)])
        v = 0.2 * cl * w * np.array([a, b])
        f = brg.force(*p, *v, w)
        fr = brg.force(*(Q @ p), *(Q @ v), w)
        np.testing.assert_allclose(fr, Q @ f, rtol=1e-9, atol=1e-12 * np.abs(f).max())


def test_mr_without_current_is_newtonian():
    m0 = mr_bearing(0.0)
    s = mr.ShortBearing(node=0, radius=0.03335, length=0.02, clearance=1e-5, viscosity=0.09)
    st_ = (3e-6, -4e-6, 1e-4, -2e-4)
    np.testing.assert_allclose(m0.force(*st_, 200.0), s.force(*st_, 200.0), rtol=1e-13)
    np.testing.assert_allclose(m0.jacobian(*st_, 200.0), s.jacobian(*st_, 200.0), rtol=1e-12)


def test_mr_force_grows_with_current():
    st_ = (4e-6, -3e-6, 0.0, 0.0)
    mags = [np.linalg.norm(mr_bearing(i).force(*st_, 200.0)) for i in (0.0, 0.5, 1.0, 2.0)]
    assert np.all(np.diff(mags) > 0)


def test_magnetic_pull_closed_form():
    mu_m = 4e-7 * np.pi
    b = mr_bearing(1.0, permeability=mu_m, yield_coefficient=0.0)
    e = 3e-6
    f_pull = b.force(e, 0.0, 0.0, 0.0, 0.0)  # no speed, no velocity: pull only
    um = 1.0 * 570 / 2
    ref = mu_m * um**2 * np.pi * b.radius * b.length * e / (b.clearance**2 - e**2) ** 1.5
    assert f_pull[0] == pytest.approx(ref, rel=1e-12)  # towards the wall (+x)
    assert f_pull[1] == pytest.approx(0.0, abs=1e-12 * ref)
    k0 = -b.jacobian(0.0, 0.0, 0.0, 0.0, 0.0)[0, 0]
    assert k0 == pytest.approx(
        -np.pi * mu_m * um**2 * b.radius * b.length / b.clearance**3, rel=1e-12
    )


@pytest.mark.parametrize(
    "state,exc",
    [
        ((C, 0.0, 0.0, 0.0), mr.ContactError),
        ((0.8 * C, 0.7 * C, 0.0, 0.0), mr.ContactError),
        ((np.nan, 0.0, 0.0, 0.0), mr.StateError),
        ((0.0, 0.0, np.inf, 0.0), mr.StateError),
    ],
)
def test_bad_states_raise(state, exc):
    with pytest.raises(exc):
        SHORT.force(*state, 100.0)
    with pytest.raises(ValueError):
        mr_bearing().jacobian(*[s / C * 1e-5 for s in state], 100.0)


def test_zero_speed_and_rest_is_zero_force():
    assert np.all(SHORT.force(1e-4, 1e-4, 0.0, 0.0, 0.0) == 0.0)


def friswell_short_coefficients(eps):
    """Dimensionless short-bearing coefficients in the load frame (u along the load, v across),
    Friswell et al., Dynamics of Rotating Machines (2010), eq. (5.85)."""
    e2 = eps**2
    h0 = 1.0 / (np.pi**2 * (1 - e2) + 16 * e2) ** 1.5
    s = np.sqrt(1 - e2)
    a_uu = h0 * 4 * (np.pi**2 * (2 - e2) + 16 * e2)
    a_uv = h0 * np.pi * (np.pi**2 * (1 - e2) ** 2 - 16 * e2**2) / (eps * s)
    a_vu = -h0 * np.pi * (np.pi**2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s)
    a_vv = h0 * 4 * (np.pi**2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))
    b_uu = h0 * 2 * np.pi * s * (np.pi**2 * (1 + 2 * e2) - 16 * e2) / eps
    b_uv = -h0 * 8 * (np.pi**2 * (1 + 2 * e2) - 16 * e2)
    b_vv = h0 * 2 * np.pi * (np.pi**2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)
    return np.array([[a_uu, a_uv], [a_vu, a_vv]]), np.array([[b_uu, b_uv], [b_uv, b_vv]])


def equilibrium_under_load(b, load, w):
    """Journal position where the film carries a vertical load (N, along -y), by Newton."""
    q = np.array([0.0, -0.3 * b.clearance])
    for _ in range(100):
        f = b.force(*q, 0.0, 0.0, w) + np.array([0.0, -load])
        J = b.jacobian(*q, 0.0, 0.0, w)[:, :2]
        dq = -np.linalg.solve(J, f)
        while np.hypot(*(q + dq)) > 0.98 * b.clearance:  # stay inside the clearance
            dq = 0.5 * dq
        q = q + dq
        if np.abs(dq).max() < 1e-14 * b.clearance:
            break
    return q


@pytest.mark.parametrize("load", [2.0, 10.0, 50.0])
def test_linearized_coefficients_match_the_classical_short_bearing(load):
    w = 400.0
    q = equilibrium_under_load(SHORT, load, w)
    eps = np.hypot(*q) / C
    j = SHORT.jacobian(*q, 0.0, 0.0, w)
    K, Cm = -j[:, :2], -j[:, 2:]
    a, bb = friswell_short_coefficients(eps)
    Ka, Ca = a * load / C, bb * load / (C * w)
    # frame-independent invariants: trace, determinant, skew (cross-coupled) part
    assert np.trace(K) == pytest.approx(np.trace(Ka), rel=1e-8)
    assert np.linalg.det(K) == pytest.approx(np.linalg.det(Ka), rel=1e-8)
    assert abs(K[0, 1] - K[1, 0]) == pytest.approx(abs(Ka[0, 1] - Ka[1, 0]), rel=1e-8)
    assert np.trace(Cm) == pytest.approx(np.trace(Ca), rel=1e-8)
    assert np.linalg.det(Cm) == pytest.approx(np.linalg.det(Ca), rel=1e-8)


def lund_threshold(bearing, load, mass_per_bearing, lo=150.0, hi=2000.0):
    """Stability threshold of a rigid symmetric rotor (Lund 1966): the speed where the rotor
    mass per bearing equals K_eq / gamma^2 (gamma: whirl frequency). Below ``lo`` the journal runs
    at a high eccentricity where gamma^2 < 0: stable whatever the mass."""

    def margin(w):
        q = equilibrium_under_load(bearing, load, w)
        j = bearing.jacobian(*q, 0.0, 0.0, w)
        (kxx, kxy), (kyx, kyy) = -j[:, :2]
        (cxx, cxy), (cyx, cyy) = -j[:, 2:]
        keq = (kxx * cyy + kyy * cxx - kxy * cyx - kyx * cxy) / (cxx + cyy)
        g2 = ((kxx - keq) * (kyy - keq) - kxy * kyx) / (cxx * cyy - cxy * cyx)
        return keq / g2 - mass_per_bearing, np.sqrt(g2) / w

    from scipy.optimize import brentq

    w = brentq(lambda w: margin(w)[0], lo, hi, xtol=1e-10)
    return w, margin(w)[1]


def test_rigid_rotor_threshold_matches_lund():
    m = 1.2  # kg per bearing
    stiff = mr.Material(density=7800.0, youngs_modulus=1e16, poisson_ratio=0.3)
    d = 0.005  # thin, so that the shaft's own mass is negligible beside the disk
    shaft = mr.Shaft(element_lengths=[0.1, 0.1], outer_diameters=d, material=stiff)
    ms = 7800 * np.pi * d**2 / 4 * 0.2
    rotor = mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=2 * m - ms, polar_inertia=1e-6, diametral_inertia=1e-6)],
        bearings=[SHORT.model_copy(update={"node": 0}), SHORT.model_copy(update={"node": 2})],
        gravity=9.81,
    )
    w_lund, ratio = lund_threshold(SHORT, m * 9.81, m)
    w_modal = rotor.stability_threshold((0.2 * w_lund, 3 * w_lund), xtol=1e-6)
    assert w_modal == pytest.approx(w_lund, rel=2e-3)
    modes = rotor.modal(w_lund * 1.0001)
    least = modes[int(np.argmin(modes.damping_ratio))]
    assert least.frequency / (w_lund * 1.0001) == pytest.approx(ratio, rel=5e-3)
    assert 0.4 < ratio < 0.55  # oil whirl near half speed


def test_pressure_is_the_integrand_of_the_force():
    st_ = (1.5e-4, -2e-4, 0.01, -0.02)
    w = 300.0
    th = np.linspace(0, 2 * np.pi, 20001)[:-1]
    p = SHORT.pressure(*st_, w, th)
    assert p.min() == 0.0 and p.max() > 0  # Gumbel: half film
    dth = th[1] - th[0]
    # parabolic in z: the axial integral is (2/3) L p(z = 0)
    f = -R * (2 / 3) * L * np.array([np.sum(p * np.cos(th)), np.sum(p * np.sin(th))]) * dth
    np.testing.assert_allclose(f, SHORT.force(*st_, w), rtol=1e-6)
    assert SHORT.pressure(*st_, w, np.array([1.0]), z=L / 2)[0] == 0.0
    with pytest.raises(ValueError, match="z"):
        SHORT.pressure(*st_, w, np.array([1.0]), z=L)


def test_locus_follows_ocvirk():
    from mrrotor.analysis.bearing_maps import coefficient_map, locus

    load = 10.0
    speeds = np.array([100.0, 300.0, 1000.0])
    ds = locus(SHORT, load, speeds)
    e = ds.eccentricity_ratio.values
    assert np.all(np.diff(e) < 0)  # faster: the journal rises towards the centre
    # Ocvirk: load = mu w R L^3 / c^2 * eps / (1 - eps^2)^2 * sqrt(16 eps^2 + pi^2 (1 - eps^2)) / 4
    cap = (
        MU
        * speeds
        * R
        * L**3
        / C**2
        * e
        / (1 - e**2) ** 2
        * np.sqrt(16 * e**2 + np.pi**2 * (1 - e**2))
        / 4
    )
    np.testing.assert_allclose(cap, load, rtol=1e-8)
    np.testing.assert_allclose(
        np.tan(ds.attitude_angle.values), np.pi * np.sqrt(1 - e**2) / (4 * e), rtol=1e-8
    )
    cm = coefficient_map(SHORT, 300.0, [2.0, 10.0, 40.0])
    assert np.all(np.diff(cm.eccentricity_ratio.values) > 0)
    assert np.all(cm.kyy.values > 0)


def test_extreme_but_representable_speed_keeps_the_film_force():
    """At 1 A and 1e200 rad/s the MR film force is returned (it used to be lost to overflow,
    leaving the magnetic pull alone): at rest it is linear in the speed, and the yield term and
    the pull are negligible there."""
    b = mr_bearing(1.0, permeability=4e-7 * np.pi)
    newtonian = mr.ShortBearing(node=0, radius=0.03335, length=0.02, clearance=1e-5, viscosity=0.09)
    f = b.force(3e-6, -2e-6, 0.0, 0.0, 1e200)
    ref = newtonian.force(3e-6, -2e-6, 0.0, 0.0, 100.0) * 1e198
    np.testing.assert_allclose(f, ref, rtol=1e-9)
    np.testing.assert_allclose(newtonian.force(3e-6, -2e-6, 0.0, 0.0, 1e200), ref, rtol=1e-12)
    assert np.all(np.isfinite(b.jacobian(3e-6, -2e-6, 0.0, 0.0, 1e200)))


@pytest.mark.parametrize("which", ["short", "mr", "linear"])
def test_overflow_and_non_finite_input_raise(which):
    brg = {
        "short": SHORT,
        "mr": mr_bearing(1.0),
        "linear": mr.LinearBearing(node=0, kxx=1e7, kyy=1e7, cxx=1e3, cyy=1e3),
    }[which]
    c = getattr(brg, "clearance", 1e-3)
    with pytest.raises(mr.StateError):
        brg.force(0.3 * c, 0.0, 0.0, 1e300 if which != "linear" else 1e307, 100.0)
    with pytest.raises(mr.StateError):
        brg.force(np.nan, 0.0, 0.0, 0.0, 100.0)
    with pytest.raises(mr.StateError):
        brg.jacobian(0.0, 0.0, np.inf, 0.0, 100.0)


def test_overflow_is_reported_against_the_field_that_causes_it():
    with pytest.raises(ValueError, match=r"turns = 1e\+300"):
        mr_bearing(1.0, turns=1e300, permeability=4e-7 * np.pi).force(0.0, 0.0)
    with pytest.raises(ValueError, match=r"current = 1e\+300"):
        mr_bearing(1e300, permeability=4e-7 * np.pi).force(0.0, 0.0)


# the bearing: 25 mm radius, 30 mm long, 0.1 mm clearance, 0.02 Pa s, at 100 rad/s
HEAVY = dict(node=0, radius=0.025, length=0.03, clearance=1e-4, viscosity=0.02)


@pytest.mark.parametrize("kind", ["short", "finite"])
@pytest.mark.parametrize("load", [10.0, 1e3, 1e5, 1e7, 1e9])
@pytest.mark.parametrize("angle", [-np.pi / 2, 0.3])
def test_bearing_equilibrium_carries_the_load_or_raises(kind, load, angle):
    """A point returned by ``equilibrium`` balances the load to EQUILIBRIUM_RTOL of it (the
    clamped Newton used to return e/c = 0.99 whose film carried 18 kN of 100 kN); otherwise a
    ConvergenceError says how close it came."""
    cls = mr.ShortBearing if kind == "short" else mr.FiniteBearing
    b = cls(**HEAVY)
    w = 100.0
    u = np.array([np.cos(angle), np.sin(angle)])
    try:
        x, y = b.equilibrium(load, w, angle=angle)
    except mr.ConvergenceError as e:
        assert e.load == load and e.speed == w
        assert np.isfinite(e.residual) and e.residual > mr.model.EQUILIBRIUM_RTOL * load
        assert 0.0 < e.eccentricity_ratio < 1.0
        assert f"{load:g} N" in str(e) and "unbalanced" in str(e)
        # only loads far beyond what a 25 mm bearing carries at 100 rad/s fail
        assert load >= 1e7
        return
    assert np.hypot(x, y) < b.clearance
    unbalanced = b.force(x, y, 0.0, 0.0, w) + load * u
    assert np.hypot(*unbalanced) <= mr.model.EQUILIBRIUM_RTOL * load


def test_bearing_equilibrium_names_a_bad_angle():
    with pytest.raises(mr.ModelError, match="angle") as e:
        mr.ShortBearing(**HEAVY).equilibrium(1e3, 100.0, angle=float("nan"))
    assert e.value.field == "angle"

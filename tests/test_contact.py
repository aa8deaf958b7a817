"""Contact rings: the force law against its closed form, model validation, the model file, the
classification of contact regimes on orbits whose regime is known, a rotor settling on the
closed form of steady full annular rub, and a film bearing with its wall."""

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from rotors import STEEL, journal_rotor

import mrrotor as mr
from mrrotor.analysis.contact import add_contact_state

RING = dict(node=1, clearance=5e-5, stiffness=2e5, radius=0.01)


def ring(**kw):
    return mr.ContactRing(**{**RING, **kw})


# -- the law ---------------------------------------------------------------------------------


def test_the_state_is_the_closed_form_of_the_penalty_damping_and_friction():
    r = ring(stiffness=3e6, exponent=1.5, damping=50.0, friction=0.3, stick_velocity=0.01)
    ang = np.linspace(0, 2 * np.pi, 7)
    rad = 5e-5 + np.array([-1e-6, 0, 2e-6, 5e-6, 1e-5, 2e-5, 3e-5])
    x, y = rad * np.cos(ang), rad * np.sin(ang)
    vx, vy = 0.01 * np.cos(ang + 0.3), 0.01 * np.sin(ang + 0.3)
    w = 200.0
    s = r.state(x, y, vx, vy, w)
    p = rad - 5e-5
    rate = vx * np.cos(ang) + vy * np.sin(ang)
    slip = -vx * np.sin(ang) + vy * np.cos(ang) + w * 0.01
    normal = np.where(p > 0, np.maximum(3e6 * np.clip(p, 0, None) ** 1.5 + 50 * rate, 0), 0)
    np.testing.assert_allclose(s["penetration"], p, rtol=0, atol=1e-18)
    np.testing.assert_allclose(s["normal_force"], normal, rtol=1e-12, atol=1e-12)
    friction = -0.3 * normal * np.tanh(slip / 0.01)
    np.testing.assert_allclose(s["friction_force"], friction, rtol=1e-12, atol=1e-12)
    # the force on the journal is the ring's
    f = r.force(x, y, vx, vy, w)
    n = np.stack([np.cos(ang), np.sin(ang)], -1)
    t = np.stack([-np.sin(ang), np.cos(ang)], -1)
    expect = -normal[:, None] * n + friction[:, None] * t
    np.testing.assert_allclose(f, expect, rtol=1e-12, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    pen=st.floats(1e-7, 2e-5),
    ang=st.floats(0, 2 * np.pi),
    v=st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)),
    mu=st.floats(0, 0.5),
)
def test_the_jacobian_is_the_derivative_of_the_force(pen, ang, v, mu):
    r = ring(damping=30.0, friction=mu, stick_velocity=0.02)
    rad = 5e-5 + pen
    s0 = np.array([rad * np.cos(ang), rad * np.sin(ang), *v])
    if r.state(*s0, 150.0)["normal_force"] <= 0:
        return  # the clamp: the Jacobian jumps there
    jac = r.jacobian(*s0, 150.0)
    h = np.array([1e-10, 1e-10, 1e-7, 1e-7])
    scale = np.abs(jac).max(axis=0) + 1e-6
    for j in range(4):
        sp, sm = s0.copy(), s0.copy()
        sp[j] += h[j]
        sm[j] -= h[j]
        fd = (r.force(*sp, 150.0) - r.force(*sm, 150.0)) / (2 * h[j])
        assert np.all(np.abs(fd - jac[:, j]) <= 1e-5 * scale[j] + 1e-6), (j, fd, jac[:, j])


# -- validation and the model file -----------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("clearance", -1e-5),
        ("clearance", 0.0),
        ("stiffness", 0.0),
        ("exponent", 0.5),
        ("exponent", 3.5),
        ("damping", -1.0),
        ("friction", -0.1),
        ("stick_velocity", 0.0),
        ("radius", -0.01),
        ("onset_fraction", 0.0),
        ("film_eccentricity_limit", 1.0),
        ("clearance", float("nan")),
    ],
)
def test_a_bad_field_is_named(field, value):
    with pytest.raises(mr.ModelError) as e:
        jeffcott(rings=[ring(**{field: value})])._core()
    assert e.value.field in (field, f"bearings[2].{field}"), e.value


def test_one_damping_law_per_ring_and_one_ring_per_film():
    with pytest.raises(mr.ModelError) as e:
        jeffcott(rings=[ring(damping=10.0, hunt_crossley=0.5)])._core()
    assert e.value.field in ("hunt_crossley", "bearings[2].hunt_crossley"), e.value
    with pytest.raises(mr.ModelError) as e:
        jeffcott(rings=[ring(), ring()])._core()
    assert e.value.field == "bearings[3].node" and "contact ring" in str(e.value)


def test_a_ring_and_the_film_at_its_node_sit_on_the_same_support():
    data = journal_rotor().model_dump()
    data["supports"] = [dict(mass=0.5, kxx=1e7, kyy=1e7)]
    data["bearings"][0]["support"] = 0
    data["bearings"].append(
        dict(kind="contact", node=0, clearance=1e-4, stiffness=1e8, radius=0.0125)
    )
    with pytest.raises(mr.ModelError) as e:
        mr.Rotor.model_validate(data)._core()
    assert e.value.field == "bearings[2].support", e.value


def test_the_model_file_keeps_every_field(tmp_path):
    rotor = jeffcott(
        rings=[ring(offset=[1e-6, -2e-6], hunt_crossley=0.4, friction=0.1, onset_fraction=1e-2)]
    )
    rotor.to_toml(tmp_path / "rub.toml")
    back = mr.Rotor.from_toml(tmp_path / "rub.toml")
    assert back == rotor
    assert back.bearings[2].offset == [1e-6, -2e-6]


# -- the regimes on orbits whose regime is known ---------------------------------------------


def orbit_dataset(x, y, phi, node=1):
    """A response of one node (as simulate records it) along the shaft angles ``phi``."""
    return xr.Dataset(
        {"x": (("time", "node"), x[:, None]), "y": (("time", "node"), y[:, None])},
        coords={
            "time": phi / 100.0,
            "node": [node],
            "phi": ("time", phi),
            "speed": ("time", 100.0 + 0 * phi),
        },
    )


@pytest.mark.parametrize(
    "radius, centre, whirl, regime, impacts",
    [
        (4e-5, 0.0, 1.0, "no contact", 0.0),
        (5.2e-5, 0.0, 1.0, "full annular rub", 0.0),
        (5.2e-5, 0.0, -3.0, "dry whip", 0.0),
        # a circle off the ring's centre touches once a revolution
        (3e-5, 2.5e-5, 1.0, "partial rub", 1.0),
        # a forward whirl at half the speed off the centre: once every other revolution
        (3e-5, 2.5e-5, 0.5, "partial rub", 0.5),
    ],
)
def test_the_regime_of_known_orbits(radius, centre, whirl, regime, impacts):
    phi = np.linspace(0, 2 * np.pi * 40, 40 * 512 + 1)
    x = centre + radius * np.cos(whirl * phi)
    y = radius * np.sin(whirl * phi)
    rotor = jeffcott(rings=[ring()])
    ds = add_contact_state(orbit_dataset(x, y, phi), rotor)
    got = mr.contact_regime(ds, rotor, last_revs=20)
    assert got.regime == regime, got
    assert got.impacts_per_revolution == pytest.approx(impacts, abs=0.05 + 0.01)
    assert got.whirl_ratio == pytest.approx(whirl, rel=1e-6)
    assert got.revolutions == pytest.approx(20.0, abs=1e-9)


def test_a_regime_needs_a_ring_and_its_node():
    with pytest.raises(mr.ModelError) as e:
        mr.contact_regime(xr.Dataset(), jeffcott(rings=[]))
    assert e.value.field == "ring"
    rotor = jeffcott(rings=[ring()])
    with pytest.raises(mr.ModelError) as e:
        mr.contact_regime(xr.Dataset(), rotor, ring=0)
    assert e.value.field == "ring" and "not a contact ring" in str(e.value)
    phi = np.linspace(0, 20, 101)
    ds = orbit_dataset(0 * phi, 0 * phi, phi, node=0)
    with pytest.raises(mr.ModelError) as e:
        mr.contact_regime(ds, rotor)
    assert "does not record node 1" in str(e.value)


# -- a rotor in steady full annular rub ------------------------------------------------------


def jeffcott(rings=(), unbalance=2e-4, damping_beta=1e-3):
    """A light shaft (0.5 m, 10 mm, pinned on stiff bearings) with a 2 kg disk at midspan: a
    Jeffcott rotor of k = 48 EI / L^3 (37.7 kN/m) and m = 2 kg, its whirl at 137 rad/s."""
    light = mr.Material(density=10.0, youngs_modulus=STEEL.youngs_modulus, poisson_ratio=0.3)
    shaft = mr.Shaft(element_lengths=[0.25, 0.25], outer_diameters=0.01, material=light)
    stiff = dict(kxx=1e10, kyy=1e10)
    return mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(
                node=1, mass=2.0, polar_inertia=1e-6, diametral_inertia=1e-6, unbalance=unbalance
            )
        ],
        bearings=[mr.LinearBearing(node=0, **stiff), mr.LinearBearing(node=2, **stiff), *rings],
        damping_beta=damping_beta,
    )


def test_a_jeffcott_rotor_settles_on_the_closed_form_of_full_annular_rub():
    """Without friction the steady synchronous rub radius R solves
    |(k - m w^2 + kc + i c w) R - kc delta| = u w^2 (the rotor condensed on the disk's DOF:
    k from the static compliance, c = beta k, m the disk's mass; exact for a massless shaft)."""
    rotor = jeffcott(rings=[ring()])
    w, delta, kc, u, m = 100.0, 5e-5, 2e5, 2e-4, 2.0
    K = np.asarray(rotor.matrices()["K"])
    j = rotor.dof(1, "x")
    free = [i for i in range(K.shape[0])]
    unit = np.zeros(K.shape[0])
    unit[j] = 1.0
    k = 1.0 / np.linalg.solve(K[np.ix_(free, free)], unit)[j]
    assert k == pytest.approx(48 * STEEL.youngs_modulus * np.pi * 0.01**4 / 64 / 0.5**3, rel=1e-3)
    c = 1e-3 * k
    a = complex(k - m * w * w + kc, c * w)
    # |a R - kc delta| = u w^2: the root with R > delta
    qa, qb, qc = abs(a) ** 2, -2 * a.real * kc * delta, (kc * delta) ** 2 - (u * w * w) ** 2
    r_exact = (-qb + np.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    steps = 256
    dt = 2 * np.pi / w / steps
    ds = rotor.simulate(w, 120 * 2 * np.pi / w, dt, nodes=[1], velocities=True)
    got = mr.contact_regime(ds, rotor, last_revs=5)
    assert got.regime == "full annular rub", got
    assert got.whirl_ratio == pytest.approx(1.0, abs=1e-3)
    last = ds.isel(time=slice(-steps, None)).sel(node=1)
    radius = np.hypot(last.x.values, last.y.values)
    pen, pen_exact = radius.mean() - delta, r_exact - delta
    # the step's error ~ (w dt)^2 / 12 of the whirl radius, the shaft's mass 1e-4 of the disk's
    assert abs(pen - pen_exact) < 2e-3 * pen_exact + 1e-3 * r_exact * (w * dt) ** 2, (
        pen,
        pen_exact,
    )
    normal = last.contact_normal_force.sel(ring=2).values
    assert np.allclose(normal, kc * (radius - delta), rtol=1e-9)


# -- a film bearing and its wall -------------------------------------------------------------


def test_a_journal_bearing_with_its_wall_runs_on_in_contact():
    """A rotating load (900 N) far beyond what a weak short film at the disk carries: alone the
    journal reaches the film's wall and the run stops with a contact error; with the wall
    modelled (a ring of the film's clearance) the run goes on in steady full annular rub, the
    ring carrying about the unbalance force."""
    film = mr.ShortBearing(node=1, radius=0.02, length=0.005, clearance=1e-4, viscosity=1e-4)
    wall = mr.ContactRing(node=1, clearance=1e-4, stiffness=1e7, damping=100.0, radius=0.02)
    w, u = 300.0, 1e-2
    dt = 2 * np.pi / w / 128
    with pytest.raises(mr.ContactError):
        jeffcott(rings=[film], unbalance=u).simulate(w, 40 * 2 * np.pi / w, dt, nodes=[1])
    walled = jeffcott(rings=[film, wall], unbalance=u)
    assert [b.kind for b in walled.nonlinear_bearings] == ["short"]
    ds = walled.simulate(w, 40 * 2 * np.pi / w, dt, nodes=[1], velocities=True)
    got = mr.contact_regime(ds, walled, last_revs=5)
    assert got.regime == "full annular rub" and got.contact_fraction == 1.0, got
    # the ring's force against the unbalance force, give or take the shaft's and the disk's
    # inertia on the 0.2 mm orbit (k R, m w^2 R: a few per cent)
    assert got.max_normal_force == pytest.approx(u * w * w, rel=0.05), got


# -- dry whip --------------------------------------------------------------------------------


def rub_case(w, mu, steps=256, revs=300, **ring_fields):
    data = mr.examples.rub_rotor().model_dump()
    data["bearings"][2].update(friction=mu, **ring_fields)
    rotor = mr.Rotor.model_validate(data)
    dt = 2 * np.pi / w / steps
    ds = rotor.simulate(w, revs * 2 * np.pi / w, dt, nodes=[1], velocities=True)
    return rotor, ds, mr.contact_regime(ds, rotor, last_revs=20)


def test_dry_whip_rolls_at_the_closed_form_and_needs_the_friction_of_its_onset_condition():
    """Dry whip (Black 1968; Crandall 1990; Childs & Bhattacharya 2007): the journal rolls
    backwards round the ring without slip, w_b R = W R_s, at the frequency the radial balance
    (k - m w_b^2) R + kc (R - delta) = 0 gives: m w_b^2 + (kc delta / (W R_s)) w_b - (k + kc) = 0.
    Rolling must carry the damping's tangential force c w_b R within mu F_n: it needs
    mu >= mu_min = c w_b R / (kc (R - delta)); below it the rub stays forward."""
    rotor = mr.examples.rub_rotor()
    m, delta, kc, rs, w = 2.0, 5e-5, 2e5, 0.01, 300.0
    K = np.asarray(rotor.matrices()["K"])
    unit = np.zeros(K.shape[0])
    unit[rotor.dof(1, "x")] = 1.0
    k = 1.0 / np.linalg.solve(K, unit)[rotor.dof(1, "x")]
    c = 1e-3 * k
    b = kc * delta / (w * rs)
    wb = (-b + np.sqrt(b * b + 4 * m * (k + kc))) / (2 * m)
    radius = w * rs / wb
    mu_min = c * wb * radius / (kc * (radius - delta))
    assert 0.05 < mu_min < 0.08  # the case: a friction coefficient of ordinary materials
    # with the friction regularised over v_stick the journal slips by the v_s that carries
    # c w_b R: tanh(v_s / v_stick) = c w_b R / (mu kc (R - delta)), so w_b R = W R_s - v_s
    mu, v_stick = 1.5 * mu_min, 1e-2
    wb_s, radius_s = wb, radius
    for _ in range(50):
        vs = v_stick * np.arctanh(c * wb_s * radius_s / (mu * kc * (radius_s - delta)))
        radius_s = (w * rs - vs) / wb_s
        wb_s = np.sqrt((k + kc * (1 - delta / radius_s)) / m)
    _, ds, whip = rub_case(w, mu)
    assert whip.regime == "dry whip", whip
    # the step's error in the whirl frequency ~ (w_b dt)^2 / 12: 2e-5; the shaft's mass 1e-4
    assert whip.whirl_ratio == pytest.approx(-wb_s / w, rel=5e-4), (whip, wb_s)
    # the unbalance (u W^2 = 18 N against kc (R - delta) = 1.7 kN, not in the closed form)
    # ripples the circle by 0.4 %: its mean radius within 1e-3
    r = np.hypot(ds.x.sel(node=1).values[-512:], ds.y.sel(node=1).values[-512:])
    assert r.mean() == pytest.approx(radius_s, rel=1e-3), (r.mean(), radius_s, radius)
    slip = ds.contact_slip_velocity.sel(ring=2).values[-512:]
    assert np.max(np.abs(slip)) < 1e-2 * w * rs  # rolling: no slip to 1 % of the surface speed
    _, _, forward = rub_case(w, 0.9 * mu_min)
    assert forward.regime == "full annular rub", forward


def test_an_offset_ring_is_touched_once_a_revolution():
    _, _, got = rub_case(100.0, 0.05, revs=150, offset=[8e-5, 0.0], clearance=1.5e-4)
    assert got.regime == "partial rub", got
    assert got.impacts_per_revolution == pytest.approx(1.0, abs=0.06), got


# -- continuation through contact ------------------------------------------------------------


def test_continuation_reports_the_grazing_and_continues_in_rub():
    """The rub rotor's unbalance orbit grows with the speed until it touches the ring: a
    grazing, where |k - m w^2 + i c w| delta = u w^2 (the linear response's radius reaches the
    clearance). The branch has a corner there; the continuation reports the grazing and goes on
    in full annular rub, whose radius at 100 rad/s is the closed form of steady rub."""
    rotor = mr.examples.rub_rotor()
    m, delta, kc, u = 2.0, 5e-5, 2e5, 2e-4
    K = np.asarray(rotor.matrices()["K"])
    unit = np.zeros(K.shape[0])
    j = rotor.dof(1, "x")
    unit[j] = 1.0
    k = 1.0 / np.linalg.solve(K, unit)[j]
    c = 1e-3 * k

    def linear_radius(w):
        return u * w * w / abs(complex(k - m * w * w, c * w))

    lo, hi = 50.0, 137.0 * 0.8  # below the whirl mode: the radius grows with the speed
    while hi - lo > 1e-10:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if linear_radius(mid) < delta else (lo, mid)
    w_graze = 0.5 * (lo + hi)
    res = mr.continuation(rotor, "speed", 50.0, 130.0, node=1, progress=False)
    grazes = [s for s in res.special_points if s.kind == "grazing"]
    assert len(grazes) == 1, res
    g = grazes[0]
    # the shaft's mass (1e-4 of the disk's) and the step's error in the orbit's radius
    # ((w dt)^2 / 12 = 5e-5 at 256 steps a revolution) move the grazing speed by < 2e-4
    assert g.parameter == pytest.approx(w_graze, rel=2e-4), (g.parameter, w_graze)
    assert res.branches[g.branch].attrs["end_reason"] == "grazing"
    past = res.branches[g.child]
    assert past.attrs["parent"] == g.branch
    assert past.attrs["end_reason"] == "range_end", past.attrs
    # on the far side: steady synchronous rub, against its closed form (no friction)
    w = 100.0
    a = complex(k - m * w * w + kc, c * w)
    qa, qb, qc = abs(a) ** 2, -2 * a.real * kc * delta, (kc * delta) ** 2 - (u * w * w) ** 2
    r_rub = (-qb + np.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    amp = np.interp(w, past.parameter.values, past.amplitude.sel(node=1).values)
    # the interpolation between branch points and the friction (mu = 0.05 in the file, not in
    # the closed form: its tangential force mu kc p shifts R by ~ (mu kc p / (kc R))^2 / 2)
    assert amp == pytest.approx(r_rub, rel=2e-3), (amp, r_rub)


def test_hostile_calls_get_errors_naming_what_is_wrong():
    rotor = mr.examples.rub_rotor()
    ring = rotor.bearings[2]
    with pytest.raises(mr.ModelError, match="do not broadcast"):
        ring.state(np.zeros(3), np.zeros(4))
    with pytest.raises(mr.StateError):
        ring.state(np.nan, 0.0)
    with pytest.raises(mr.StateError, match="not representable"):
        mr.ContactRing(node=1, clearance=1e-4, stiffness=1e300, radius=1e300, exponent=3).state(
            1e3, 0.0, 0.0, 0.0, 1e5
        )
    for bad in (None, "ds", 3.0):
        with pytest.raises(mr.ModelError) as e:
            mr.contact_regime(bad, rotor)
        assert e.value.field == "ds"
    ds = rotor.simulate(100.0, 0.2, 2 * np.pi / 100 / 64, nodes=[1], velocities=True)
    for kw, field in (
        (dict(last_revs=-1.0), "last_revs"),
        (dict(ring=1.5), "ring"),
        (dict(ring=99), "ring"),
    ):
        with pytest.raises(mr.ModelError) as e:
            mr.contact_regime(ds, rotor, **kw)
        assert e.value.field == field

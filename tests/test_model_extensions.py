"""Element options, layers, point masses, support masses and speed-dependent bearings from
Python: against closed forms and SciPy's PCHIP (the Rust tests check the element matrices)."""

import numpy as np
import pytest
import scipy.interpolate
from hypothesis import given, settings
from hypothesis import strategies as st
from numerics import modal_rtols, state_matrix

import mrrotor as mr
from mrrotor.linear import linearized_matrices

LIGHT = mr.Material(density=1.0, youngs_modulus=2e11, poisson_ratio=0.3)
STEEL = mr.Material(density=7800.0, youngs_modulus=2.1e11, poisson_ratio=0.3)
SPEEDS = [0.0, 300.0, 700.0, 1200.0, 2000.0]


def table_bearing(**kw):
    base = dict(
        node=0,
        speeds=SPEEDS,
        kxx=[1e6, 1.4e6, 1.45e6, 3e6, 3.2e6],
        kxy=[0.0, 2e5, 6e5, 5e5, 9e5],
        kyx=-3e5,
        kyy=[2e6, 1.5e6, 1.0e6, 1.1e6, 2.5e6],
        cxx=[900.0, 700.0, 650.0, 400.0, 380.0],
        cyy=500.0,
    )
    return mr.TabulatedBearing(**(base | kw))


def test_pchip_matches_scipy_at_and_between_the_knots():
    b = table_bearing()
    w = np.concatenate([SPEEDS, np.linspace(0.0, 2000.0, 397)])
    got = b.coefficients_at(w)
    for name in ("kxx", "kxy", "kyy", "cxx"):
        ref = scipy.interpolate.PchipInterpolator(SPEEDS, getattr(b, name))(w)
        np.testing.assert_allclose(got[name], ref, rtol=1e-13, atol=1e-9 * np.max(np.abs(ref)))
    np.testing.assert_allclose(got["kyx"], -3e5, rtol=1e-15)
    np.testing.assert_allclose(got["cyy"], 500.0, rtol=1e-15)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(1e4, 1e8), min_size=3, max_size=8),
    st.lists(st.floats(0.05, 3.0), min_size=8, max_size=8),
)
def test_pchip_property_against_scipy_and_no_overshoot(values, gaps):
    x = np.cumsum(gaps[: len(values)]) * 500.0
    b = mr.TabulatedBearing(node=0, speeds=list(x), kxx=values)
    w = np.linspace(x[0], x[-1], 101)
    got = b.coefficients_at(w)["kxx"]
    ref = scipy.interpolate.PchipInterpolator(x, values)(w)
    np.testing.assert_allclose(got, ref, rtol=1e-11)
    # shape preserving: every interval stays within its end values
    k = np.clip(np.searchsorted(x, w, side="right") - 1, 0, len(x) - 2)
    lo = np.minimum(np.array(values)[k], np.array(values)[k + 1])
    hi = np.maximum(np.array(values)[k], np.array(values)[k + 1])
    assert np.all(got >= lo * (1 - 1e-12)) and np.all(got <= hi * (1 + 1e-12))


def test_extrapolation_linear_from_the_end_slope_or_clamped():
    b = table_bearing()
    p = scipy.interpolate.PchipInterpolator(SPEEDS, b.kxx)
    d = p.derivative()
    for w in (-100.0, 2600.0):
        end = 0.0 if w < 0 else 2000.0
        want = p(end) + d(end) * (w - end)
        assert b.coefficients_at(w)["kxx"] == pytest.approx(float(want), rel=1e-12)
        assert table_bearing(extrapolation="clamp").coefficients_at(w)["kxx"] == float(p(end))
    lin = table_bearing(interpolation="linear")
    assert lin.coefficients_at(500.0)["kxx"] == pytest.approx(1.425e6, rel=1e-14)
    assert lin.coefficients_at(2500.0)["kxx"] == pytest.approx(3.2e6 + 0.2e6 / 800 * 500, rel=1e-14)


def test_table_validation_names_the_field():
    with pytest.raises(mr.ModelError, match=r"speeds\[2\] = 300.*increase strictly"):
        table_bearing(speeds=[0.0, 300.0, 300.0, 1200.0, 2000.0])
    with pytest.raises(mr.ModelError, match="kxx.*3 values.*one per speed"):
        table_bearing(kxx=[1e6, 2e6, 3e6])
    with pytest.raises(mr.ModelError, match=r"cxx\[1\] = nan"):
        table_bearing(cxx=[1.0, float("nan"), 1.0, 1.0, 1.0])


def translational(modes) -> np.ndarray:
    """Frequencies (Hz) of a Jeffcott model without the near-zero tilt of its weightless shaft."""
    f = np.asarray(modes.frequency_hz)
    return f[f > 1.0]


def jeffcott_on(bearing, **kw):
    """A 10 kg disk at the bearing node of a weightless shaft: a Jeffcott rotor on ``bearing``."""
    shaft = mr.Shaft(element_lengths=[0.2, 0.2], outer_diameters=0.05, material=LIGHT)
    return mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=10.0, unbalance=1e-4)],
        bearings=[bearing],
        **kw,
    )


def test_tabulated_bearing_in_modal_and_unbalance_response_at_each_speed():
    """At every speed the rotor on the table is the rotor on the linear bearing with the
    interpolated coefficients (modes and unbalance response)."""
    tb = table_bearing(node=1)
    r = jeffcott_on(tb)
    speeds = [250.0, 900.0, 1700.0]
    resp = r.unbalance_response(speeds, nodes=[1])
    for i, w in enumerate(speeds):
        c = tb.coefficients_at(w)
        lin = jeffcott_on(mr.LinearBearing(node=1, **c))
        # the same matrices to the bit (the table's coefficients are the linear bearing's), so
        # the same LAPACK results: equal, whatever the BLAS
        np.testing.assert_allclose(r.modal(w).frequency_hz, lin.modal(w).frequency_hz, rtol=1e-12)
        ref = lin.unbalance_response([w], nodes=[1])
        np.testing.assert_allclose(resp.x_amplitude[i], ref.x_amplitude[0], rtol=1e-12)
        np.testing.assert_allclose(resp.y_phase[i], ref.y_phase[0], rtol=1e-12)
    # with a constant table the stiffness is the Jeffcott's, sqrt(k / m)
    const = jeffcott_on(mr.TabulatedBearing(node=1, speeds=[0.0, 1.0], kxx=4e6, kyy=4e6))
    m = 10.0 + LIGHT.density * np.pi / 4 * 0.05**2 * 0.4
    modes = const.modal(100.0)
    f = translational(modes)[0]
    # to what LAPACK guarantees for this mode (6e-9: the weightless stiff shaft puts its own
    # modes far above it), where one machine's OpenBLAS gives 5e-11
    k = int(np.argmin(np.abs(modes.frequency_hz - f)))
    A = state_matrix(linearized_matrices(const, 100.0), 100.0)
    tol = modal_rtols(A, [modes[k].eigenvalue])["frequency"][0]
    assert tol < 1e-6
    assert f == pytest.approx(np.sqrt(4e6 / m) / (2 * np.pi), rel=tol)


def test_bearing_mass_coefficients_lower_the_frequency():
    k, m = 4e6, 10.0 + LIGHT.density * np.pi / 4 * 0.05**2 * 0.4
    r = jeffcott_on(mr.LinearBearing(node=1, kxx=k, kyy=k, mxx=2.0, myy=2.0))
    assert translational(r.modal(0.0))[0] == pytest.approx(
        np.sqrt(k / (m + 2.0)) / (2 * np.pi), 1e-9
    )


def test_tabulated_bearing_time_response_follows_the_table():
    """The time integration runs the table as a force law: with constant coefficients the
    steady orbit is the frequency-domain one of the linear bearing."""
    k, c = 4e6, 300.0
    tb = mr.TabulatedBearing(node=1, speeds=[0.0, 2000.0], kxx=k, kyy=k, cxx=c, cyy=c)
    w = 400.0
    r = jeffcott_on(tb)
    sim = r.simulate(w, duration=0.6, dt=2e-4, nodes=[1])
    x = sim.x.sel(node=1).values
    tail = x[len(x) * 2 // 3 :]
    amp = 0.5 * (tail.max() - tail.min())
    ref = jeffcott_on(mr.LinearBearing(node=1, kxx=k, kyy=k, cxx=c, cyy=c))
    want = float(ref.unbalance_response([w], nodes=[1]).x_amplitude[0, 0])
    assert amp == pytest.approx(want, rel=2e-3)


def two_mass(kb=2e6, ks=5e6, ms=15.0, **rotor):
    b = mr.LinearBearing(node=1, kxx=kb, kyy=kb, support=0)
    return jeffcott_on(b, supports=[mr.Support(mass=ms, kxx=ks, kyy=ks)], **rotor)


def test_disk_on_a_pedestal_two_mass_closed_form():
    kb, ks, ms = 2e6, 5e6, 15.0
    r = two_mass(kb, ks, ms)
    m = 10.0 + LIGHT.density * np.pi / 4 * 0.05**2 * 0.4
    # det([[kb - m w^2, -kb], [-kb, kb + ks - ms w^2]]) = 0
    a, b, c = m * ms, -(kb * ms + (kb + ks) * m), kb * ks
    want = np.sqrt(np.sort(np.roots([a, b, c]))) / (2 * np.pi)
    f = np.unique(np.round(translational(r.modal(0.0)), 6))
    np.testing.assert_allclose(f[:2], want, rtol=1e-8)
    assert r.support_dof(0, "x") == 12 and r.support_dof(0, "y") == 13 and r.n_dof == 14
    with pytest.raises(mr.ModelError, match="support = 1: does not exist"):
        r.support_dof(1, "x")
    with pytest.raises(mr.ModelError, match="direction = 'rx'"):
        r.support_dof(0, "rx")


def test_support_in_the_equilibrium_dataset():
    g = 9.81
    r = two_mass(gravity=g)
    m = 10.0 + LIGHT.density * np.pi / 4 * 0.05**2 * 0.4
    ds = r.static_equilibrium()
    assert ds.support_y.values[0] == pytest.approx(-(m + 15.0) * g / 5e6, rel=1e-9)
    assert ds.y.values[1] - ds.support_y.values[0] == pytest.approx(-m * g / 2e6, rel=1e-9)


def test_support_validation_and_a_film_on_a_support():
    with pytest.raises(
        mr.ModelError, match=r"bearings\[0\].support = 0: the rotor has no supports"
    ):
        jeffcott_on(mr.LinearBearing(node=1, kxx=1e6, support=0))
    with pytest.raises(mr.ModelError, match=r"mass = 0.0: must be finite and > 0"):
        mr.Support(mass=0.0)
    shaft = mr.Shaft(element_lengths=[0.2, 0.2], outer_diameters=0.04, material=STEEL)
    film = dict(radius=0.02, length=0.01, clearance=1e-4, viscosity=0.05)
    r = mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=5.0)],
        bearings=[mr.ShortBearing(node=0, support=0, **film), mr.ShortBearing(node=2, **film)],
        supports=[mr.Support(mass=5.0, kxx=1e7, kyy=1e7)],
        gravity=9.81,
    )
    ds = r.static_equilibrium(300.0)  # linear analyses take it on the support
    rel = np.hypot(ds.x[0] - ds.support_x[0], ds.y[0] - ds.support_y[0]) / 1e-4
    assert ds.eccentricity_ratio.values[0] == pytest.approx(float(rel), rel=1e-12)
    assert r.modal(300.0).frequency_hz.size > 0
    # the sparse path (large models) puts the film on the support as the dense one does
    dense, sparse = (
        mr.linear.linearized_matrices(r, 300.0),
        mr.linear.linearized_matrices(r, 300.0, sparse=True),
    )
    for name in "MCGK":
        np.testing.assert_allclose(
            sparse[name].toarray(), dense[name], rtol=0, atol=1e-12 * np.abs(dense[name]).max()
        )
    f_dense = r.modal(300.0, method="dense").frequency_hz[:3]
    f_sparse = r.modal(300.0, method="sparse", n_modes=3).frequency_hz[:3]
    np.testing.assert_allclose(f_sparse, f_dense, rtol=1e-8)
    # the time integration runs the film on the support too: from the equilibrium at rest
    # (no unbalance) the journal stays there
    q0 = r.static_equilibrium(300.0)
    sim = r.simulate(300.0, duration=0.02, dt=1e-4, nodes=[0])
    assert np.isfinite(sim.y.values).all()
    assert abs(sim.y.sel(node=0).values[-1]) < 5 * abs(float(q0.y[0])) + 1e-4


@pytest.mark.parametrize("kind", ["finite", "squeeze_film_damper"])
def test_finite_film_and_damper_on_a_support_balance_the_pedestal(kind):
    """A film bearing on a support mass acts on the journal's motion relative to the support and
    opposite on it: at the static equilibrium the pedestal's spring carries its own weight plus
    the film force the bearing law gives at the relative state (an independent evaluation of the
    law); a grounded bearing of the same kind sits elsewhere (the support field reaches the
    core)."""
    g, ms, ks = 9.81, 4.0, 3e6
    shaft = mr.Shaft(element_lengths=[0.2, 0.2], outer_diameters=0.04, material=STEEL)
    geo = dict(radius=0.02, length=0.012, clearance=1e-4, viscosity=0.05)
    if kind == "finite":
        make = lambda **kw: mr.FiniteBearing(  # noqa: E731
            **geo, n_theta=32, n_z=8, cavitation="gumbel", table="off", **kw
        )
    else:
        make = lambda **kw: mr.SqueezeFilmDamper(**geo, centring_stiffness=2e6, **kw)  # noqa: E731

    def rotor(support):
        return mr.Rotor(
            shafts=[shaft],
            disks=[mr.Disk(node=1, mass=5.0)],
            bearings=[make(node=0, support=support), make(node=2)],
            supports=[mr.Support(mass=ms, kxx=ks, kyy=ks)] if support is not None else [],
            gravity=g,
        )

    r = rotor(0)
    speed = 300.0
    ds = r.static_equilibrium(speed)
    sx, sy = float(ds.support_x[0]), float(ds.support_y[0])
    rel = (float(ds.x[0]) - sx, float(ds.y[0]) - sy)
    f = r.bearings[0].force(*rel, speed=speed)
    # pedestal: ks s = -F_film_on_journal + weight
    assert ks * sx == pytest.approx(-f[0], rel=1e-7, abs=1e-9 * ms * g)
    assert ks * sy == pytest.approx(-f[1] - ms * g, rel=1e-7)
    assert abs(sy) > 1e-3 * 1e-4  # the pedestal moves: the film's load reaches it
    assert ds.eccentricity_ratio.values[0] == pytest.approx(np.hypot(*rel) / 1e-4, rel=1e-9)
    grounded = rotor(None).static_equilibrium(speed)
    assert abs(float(grounded.y[0]) - float(ds.y[0])) > 0.5 * abs(sy)
    # the time loop takes it too: started at this equilibrium the journal stays there (with
    # the film grounded in the loop it would move by ~|sy|)
    sim = r.simulate(speed, duration=0.01, dt=1e-4, nodes=[0], initial="equilibrium")
    np.testing.assert_allclose(sim.y.sel(node=0).values, float(ds.y[0]), rtol=0, atol=1e-9 * 1e-4)
    assert r.modal(speed).frequency_hz.size > 0


def test_point_masses_sleeves_and_element_options():
    base = dict(element_lengths=[0.1] * 6, outer_diameters=0.04, material=STEEL)
    bearings = [
        mr.LinearBearing(node=0, kxx=1e8, kyy=1e8),
        mr.LinearBearing(node=6, kxx=1e8, kyy=1e8),
    ]
    plain = mr.Rotor(shafts=[mr.Shaft(**base)], bearings=bearings)
    light = STEEL.model_copy(update={"density": 0.5 * STEEL.density})
    sleeve = mr.Layer(elements=list(range(6)), outer_diameter=0.04, material=light, mass_only=True)
    sleeved = mr.Rotor(shafts=[mr.Shaft(**base, layers=[sleeve])], bearings=bearings)
    f0, f1 = plain.modal(0.0).frequency_hz[:6], sleeved.modal(0.0).frequency_hz[:6]
    # above LAPACK's bound for the two problems (at most 2e-10 here), where they agree to 1e-13
    np.testing.assert_allclose(f1, f0 / np.sqrt(1.5), rtol=1e-9)
    np.testing.assert_array_equal(plain.matrices()["K"], sleeved.matrices()["K"])
    pm = mr.Rotor(
        shafts=[mr.Shaft(**base)], bearings=bearings, point_masses=[mr.PointMass(node=3, mass=2.0)]
    )
    dm = pm.matrices()["M"] - plain.matrices()["M"]
    assert dm[pm.dof(3, "x"), pm.dof(3, "x")] == 2.0 and np.count_nonzero(dm) == 2
    eb = mr.Rotor(
        shafts=[mr.Shaft(**base, shear_deformation=False, gyroscopic=[True] * 5 + [False])],
        bearings=bearings,
    )
    assert np.all(eb.modal(0.0).frequency_hz[:4] > f0[:4])  # no shear: stiffer
    with pytest.raises(
        mr.ModelError, match=r"layers\[0\].elements = 6: the shaft has elements 0..5"
    ):
        mr.Rotor(shafts=[mr.Shaft(**base, layers=[sleeve.model_copy(update={"elements": 6})])])
    with pytest.raises(mr.ModelError, match="shear_coefficient"):
        mr.Shaft(**base, shear_coefficient=2.0)

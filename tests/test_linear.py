"""Frequency-domain unbalance response, API 684 figures, mode shapes and MAC-tracked Campbell
diagrams, against closed forms (Jeffcott rotor, rigid disk on springs), the time response's
steady state and hand-computed references."""

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings
from numerics import eigenvalue_rtol, mode_shape_tol, state_matrix
from rotors import journal_rotor

import mrrotor as mr
from mrrotor import linear, plots
from mrrotor.cli import main
from mrrotor.linear import linearized_matrices

LIGHT = mr.Material(density=1.0, youngs_modulus=2e11, poisson_ratio=0.3)
STIFF = mr.Material(density=1.0, youngs_modulus=1e14, poisson_ratio=0.3)


def jeffcott(k=1e6, c=200.0, m=10.0, me=1e-4, phase=0.3):
    """A disk on isotropic springs at its own node, on a light shaft free to tilt about it:
    its translation is the Jeffcott rotor's, m_total x'' + c x' + k x = m e W^2 cos(W t + ph)."""
    shaft = mr.Shaft(element_lengths=[0.2, 0.2], outer_diameters=0.05, material=LIGHT)
    r = mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=m, unbalance=me, unbalance_phase=phase)],
        bearings=[mr.LinearBearing(node=1, kxx=k, kyy=k, cxx=c, cyy=c)],
    )
    m_total = m + LIGHT.density * np.pi / 4 * 0.05**2 * 0.4
    return r, m_total


def jeffcott_closed_form(w, k, c, m, me, phase):
    return me * w**2 * np.exp(1j * phase) / (k - m * w**2 + 1j * c * w)


@pytest.mark.parametrize("solver", ["qz", "direct"])
def test_jeffcott_closed_form(solver):
    k, c, m0, me, ph = 1e6, 200.0, 10.0, 1e-4, 0.3
    r, m = jeffcott(k, c, m0, me, ph)
    w = np.linspace(0.0, 800.0, 161)
    ds = r.unbalance_response(w, nodes=[1], solver=solver)
    assert ds.attrs["solver"] == solver
    X = jeffcott_closed_form(w, k, c, m, me, ph)
    d = ds.sel(node=1)
    np.testing.assert_allclose(d.x_amplitude, np.abs(X), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(d.y_amplitude, np.abs(X), rtol=1e-9, atol=1e-15)
    ok = w > 0
    np.testing.assert_allclose(d.x_phase[ok], np.angle(X[ok]), atol=1e-9)
    # y lags x by a quarter turn: a forward circular orbit
    np.testing.assert_allclose(
        np.angle(np.exp(1j * (d.y_phase[ok] - d.x_phase[ok]))), -np.pi / 2, atol=1e-9
    )
    np.testing.assert_allclose(d.major_axis, np.abs(X), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(d.minor_axis, np.abs(X), rtol=1e-7, atol=1e-15)
    assert set(d.whirl.values[ok]) == {"forward"}
    np.testing.assert_allclose(ds.speed_rpm, w * 60 / (2 * np.pi))


def test_rpm_input_and_given_unbalances():
    r, _ = jeffcott()
    a = r.unbalance_response([300.0, 600.0], nodes=1)
    b = r.unbalance_response(np.array([300.0, 600.0]) * 60 / (2 * np.pi), nodes=1, rpm=True)
    np.testing.assert_allclose(a.speed, b.speed, rtol=1e-15)
    np.testing.assert_allclose(a.x_amplitude, b.x_amplitude, rtol=1e-12)
    # twice the unbalance at the opposite angle: twice the amplitude, phase + pi
    c = r.unbalance_response([300.0, 600.0], nodes=[1], unbalances=[(1, 2e-4, 0.3 + np.pi)])
    np.testing.assert_allclose(c.x_amplitude, 2 * a.x_amplitude, rtol=1e-12)
    np.testing.assert_allclose(np.cos(c.x_phase - a.x_phase), -1.0, atol=1e-12)
    assert c.unbalance_magnitude.values.tolist() == [2e-4]


def test_rpm_in_modal_and_the_stability_threshold():
    rpm = 60 / (2 * np.pi)
    r, _ = jeffcott()
    np.testing.assert_allclose(
        r.modal(3000.0, rpm=True).frequency_hz, r.modal(3000.0 / rpm).frequency_hz, rtol=1e-12
    )
    j = journal_rotor()
    w = j.stability_threshold((100.0, 2000.0), xtol=1e-9)
    n = j.stability_threshold((100.0 * rpm, 2000.0 * rpm), xtol=1e-9, rpm=True)
    assert n == pytest.approx(w * rpm, rel=1e-8)
    with pytest.raises(ValueError, match="speed"):
        r.modal(-5.0, rpm=True)


def test_bad_input_is_named():
    r, _ = jeffcott()
    with pytest.raises(ValueError, match="speeds"):
        r.unbalance_response([-1.0, 2.0])
    with pytest.raises(ValueError, match=r"unbalances\[0\].node = 7"):
        r.unbalance_response([100.0], unbalances=[(7, 1e-4, 0.0)])
    with pytest.raises(mr.ModelError, match=r"nodes\[0\] = 9"):
        r.unbalance_response([100.0], nodes=[9])
    r.disks[0].unbalance = 0.0
    with pytest.raises(ValueError, match="no disk of the model has an unbalance"):
        r.unbalance_response([100.0])
    with pytest.raises(ValueError, match="solver"):
        r.unbalance_response([100.0], unbalances=[(1, 1e-4)], solver="lu")
    with pytest.raises(ValueError, match="nonlinear"):
        journal_rotor().unbalance_response([100.0], solver="qz")


def damped_rotor():
    """A flexible shaft with an off-centre disk on well-damped linear bearings: the transient
    of a time integration dies out within a few hundred revolutions."""
    steel = mr.Material(density=7800.0, youngs_modulus=2.1e11, poisson_ratio=0.3)
    shaft = mr.Shaft(element_lengths=[0.1] * 6, outer_diameters=0.03, material=steel)
    return mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(node=2, mass=4.0, polar_inertia=0.02, diametral_inertia=0.011, unbalance=1e-4)
        ],
        bearings=[
            mr.LinearBearing(node=0, kxx=2e6, kyy=3e6, kxy=2e5, cxx=1500, cyy=2000),
            mr.LinearBearing(node=6, kxx=2e6, kyy=3e6, cxx=1500, cyy=2000),
        ],
    )


def steady_phasor(sim, node, var, w):
    """Least-squares fit a cos(W t) + b sin(W t) + c over the recorded window: the phasor."""
    t = sim.time.values
    A = np.stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)], axis=1)
    a, b, _ = np.linalg.lstsq(A, sim[var].sel(node=node).values, rcond=None)[0]
    return a - 1j * b  # a cos + b sin = Re((a - i b) e^{i W t})


@pytest.mark.parametrize("w", [150.0, 420.0])
def test_linear_rotor_matches_time_response(w):
    r = damped_rotor()
    ds = r.unbalance_response([w], nodes=[2, 4])
    period = 2 * np.pi / w
    dt = period / 256
    sim = r.simulate(w, 250 * period, dt, nodes=[2, 4])
    last = sim.isel(time=slice(-4 * 256, None))
    for node in (2, 4):
        for v in ("x", "y"):
            q = steady_phasor(last, node, v, w)
            amp = float(ds[f"{v}_amplitude"].sel(node=node)[0])
            ph = float(ds[f"{v}_phase"].sel(node=node)[0])
            # Newmark's period error ~ (W dt)^2 / 12 ~ 5e-5 rad per step
            assert abs(q) == pytest.approx(amp, rel=2e-3)
            assert abs(np.angle(q * np.exp(-1j * ph))) < 2e-3


def test_nonlinear_bearings_linearized_about_equilibrium():
    """A rotor on short journal bearings with a tiny unbalance responds linearly about its
    static equilibrium: the 1x part of the time response is the linearized response."""
    r = journal_rotor()
    r.disks[0].unbalance = 2e-7
    w = 300.0
    ds = r.unbalance_response([w], nodes=[0, 2])
    assert ds.attrs["solver"] == "direct"
    period = 2 * np.pi / w
    sim = r.simulate(w, 300 * period, period / 128, initial="equilibrium", nodes=[0, 2])
    last = sim.isel(time=slice(-8 * 128, None))
    for node in (0, 2):
        for v in ("x", "y"):
            q = steady_phasor(last, node, v, w)
            amp = float(ds[f"{v}_amplitude"].sel(node=node)[0])
            assert abs(q) == pytest.approx(amp, rel=2e-2)
            assert abs(np.angle(q * np.exp(-1j * float(ds[f"{v}_phase"].sel(node=node)[0])))) < 2e-2


def exact_half_power(k, c, m, me, phase):
    """Half-power points of the Jeffcott unbalance response, by bisection on the closed form."""
    from scipy.optimize import brentq, minimize_scalar

    amp = lambda w: abs(jeffcott_closed_form(w, k, c, m, me, phase))  # noqa: E731
    wn = np.sqrt(k / m)
    res = minimize_scalar(
        lambda w: -amp(w),
        bounds=(0.9 * wn, 1.1 * wn),
        method="bounded",
        options={"xatol": 1e-12 * wn},
    )
    wp, ap = res.x, amp(res.x)
    lo = brentq(lambda w: amp(w) - ap / np.sqrt(2), 0.5 * wn, wp, xtol=1e-13 * wn)
    hi = brentq(lambda w: amp(w) - ap / np.sqrt(2), wp, 1.5 * wn, xtol=1e-13 * wn)
    return wp, ap, lo, hi


@pytest.mark.parametrize("zeta", [0.005, 0.02])
def test_half_power_amplification_factor_single_dof(zeta):
    k, m0, me = 1e6, 10.0, 1e-4
    r, m = jeffcott(k, 0.0, m0, me, 0.0)
    c = 2 * zeta * np.sqrt(k * m)
    r.bearings[0].cxx = r.bearings[0].cyy = c
    wn = np.sqrt(k / m)
    wp, ap, lo, hi = exact_half_power(k, c, m, me, 0.0)
    w = np.linspace(0.2 * wn, 2.0 * wn, 91)  # coarse: the refinement does the work
    resp = r.unbalance_response(w, nodes=[1])
    rep = linear.api684(resp, (1.4 * wn, 1.8 * wn), rotor=r)
    assert rep.sizes["peak"] == 1
    p = rep.isel(peak=0)
    assert float(p.critical_speed) == pytest.approx(wp, rel=1e-8)
    assert float(p.peak_amplitude) == pytest.approx(ap, rel=1e-10)
    assert float(p.half_power_low) == pytest.approx(lo, rel=1e-9)
    assert float(p.half_power_high) == pytest.approx(hi, rel=1e-9)
    af = float(p.amplification_factor)
    assert af == pytest.approx(wp / (hi - lo), rel=1e-8)
    assert af == pytest.approx(1 / (2 * zeta), rel=2 * zeta)  # the textbook estimate
    # a fine sampled curve alone gives the same figures to the sampling accuracy
    fine = r.unbalance_response(np.linspace(0.9 * wn, 1.1 * wn, 4001), nodes=[1])
    q = linear.api684(fine, (1.4 * wn, 1.8 * wn)).isel(peak=0)
    assert float(q.amplification_factor) == pytest.approx(af, rel=1e-4)
    assert bool(q.resolved)


def test_separation_margins_api617():
    assert linear.required_separation_margin(2.4, "below") == 0.0
    assert linear.required_separation_margin(3.5, "below") == pytest.approx(8.5)
    assert linear.required_separation_margin(100.0, "below") == 16.0
    assert linear.required_separation_margin(3.5, "above") == pytest.approx(18.5)
    assert linear.required_separation_margin(100.0, "above") == 26.0
    with pytest.raises(ValueError, match="position"):
        linear.required_separation_margin(3.0, "inside")
    k, m0 = 1e6, 10.0
    r, m = jeffcott(k, 0.0, m0)
    wn = np.sqrt(k / m)
    r.bearings[0].cxx = r.bearings[0].cyy = 2 * 0.05 * np.sqrt(k * m)  # AF ~ 10
    resp = r.unbalance_response(np.linspace(0.5 * wn, 1.5 * wn, 201), nodes=[1])
    below = linear.api684(resp, (1.2 * wn, 1.4 * wn), rotor=r).isel(peak=0)
    nc, af = float(below.critical_speed), float(below.amplification_factor)
    assert below.position.item() == "below"
    assert float(below.margin) == pytest.approx(100 * (1.2 * wn - nc) / (1.2 * wn))
    assert float(below.required_margin) == pytest.approx(min(16, 17 * (1 - 1 / (af - 1.5))))
    assert bool(below.margin_ok)
    above = linear.api684(resp, (0.5 * wn, 0.95 * wn), rotor=r).isel(peak=0)
    assert above.position.item() == "above"
    assert float(above.margin) == pytest.approx(100 * (nc - 0.95 * wn) / (0.95 * wn))
    assert float(above.required_margin) == pytest.approx(min(26, 10 + 17 * (1 - 1 / (af - 1.5))))
    assert not bool(above.margin_ok)  # ~5 % above the range, ~20 % required
    rpm = linear.api684(resp, np.array([1.2, 1.4]) * wn * 60 / (2 * np.pi), rpm=True)
    assert rpm.attrs["operating_min"] == pytest.approx(1.2 * wn)
    inside = linear.api684(resp, (0.9 * wn, 1.1 * wn)).isel(peak=0)
    assert inside.position.item() == "inside" and float(inside.margin) < 0
    assert not bool(inside.margin_ok)


def test_api684_warns_on_an_unresolved_peak():
    r, m = jeffcott(1e6, 20.0)
    wn = np.sqrt(1e6 / m)
    resp = r.unbalance_response(np.linspace(0.5 * wn, 1.5 * wn, 21), nodes=[1])
    with pytest.warns(UserWarning, match="half-power band"):
        rep = linear.api684(resp, (1.2 * wn, 1.3 * wn))
    assert not bool(rep.resolved[0])
    with pytest.raises(ValueError, match="operating_range"):
        linear.api684(resp, (1.3 * wn, 1.2 * wn))


def rigid_disk_rotor():
    """Nearly rigid, light shaft with a disk at its centre on isotropic springs (Friswell et
    al. 2010, sec. 3.5): translation w_t = sqrt(2 k / m) at every speed (twice), conical modes
    Id w^2 -/+ Ip W w - k_t = 0. Here the forward conical mode starts below w_t and crosses
    both translational modes at W = (Id w_t^2 - k_t) / (Ip w_t)."""
    a, k, m, Ip, Id = 0.2, 1e6, 10.0, 1.0, 0.6
    shaft = mr.Shaft(element_lengths=[a, a], outer_diameters=0.05, material=STIFF)
    r = mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=m, polar_inertia=Ip, diametral_inertia=Id)],
        bearings=[mr.LinearBearing(node=0, kxx=k, kyy=k), mr.LinearBearing(node=2, kxx=k, kyy=k)],
    )
    kt = 2 * k * a**2

    def conical(W):
        root = np.sqrt((Ip * W) ** 2 + 4 * Id * kt)
        return (Ip * W + root) / (2 * Id), (-Ip * W + root) / (2 * Id)

    return r, np.sqrt(2 * k / m), conical, (Id * 2 * k / m - kt) / (Ip * np.sqrt(2 * k / m))


def test_mac_tracking_follows_crossing_modes():
    r, wt, conical, w_cross = rigid_disk_rotor()
    speeds = np.linspace(0.0, 1.5 * wt, 16)
    assert speeds[1] < w_cross < speeds[3]
    ds = r.campbell(speeds, n_modes=4)
    f = ds.frequency_hz.values * 2 * np.pi
    wf, wb = conical(speeds)
    # one tracked curve is the forward conical mode at every speed, through the crossings
    fwd = [j for j in range(4) if np.allclose(f[:, j], wf, rtol=2e-3)]
    bwd = [j for j in range(4) if np.allclose(f[:, j], wb, rtol=2e-3)]
    trans = [j for j in range(4) if np.allclose(f[:, j], wt, rtol=2e-3)]
    assert len(fwd) == 1 and len(bwd) == 1 and len(trans) == 2
    assert set(ds.whirl.values[1:, fwd[0]]) == {"forward"}
    assert set(ds.whirl.values[1:, bwd[0]]) == {"backward"}
    assert np.nanmin(ds.mac.values[1:]) > 0.9
    # sorted by frequency instead, columns 1 and 3 jump between the conical and a translation
    by_f = r.campbell(speeds, n_modes=4, tracking="frequency").frequency_hz.values * 2 * np.pi
    assert np.allclose(by_f[:, 1], np.minimum(wf, wt), rtol=2e-3)
    assert np.allclose(by_f[:, 3], np.maximum(wf, wt), rtol=2e-3)
    # the forward conical mode would cross the 1x line where (Id - Ip) W^2 = k_t: Ip > Id
    # here, so it never does; the translational modes (a repeated pair, any combination of
    # forward and backward whirl) cross it at W = w_t, refined to the tolerance
    crit = ds["critical_speeds_1x"].values
    assert 1 <= crit.size <= 2
    assert crit == pytest.approx(np.full(crit.size, wt), rel=2e-4)  # shaft mass, flexibility
    # refined on the mode itself (the translational frequency barely moves with speed):
    # the line h W meets the model's frequency far inside the 45 rad/s speed step, to the
    # refinement's 1e-7 and what LAPACK guarantees for the repeated pair at each end
    A = state_matrix(linearized_matrices(r, wt), wt)
    tol = 1e-7 + 2 * eigenvalue_rtol(A, 1j * np.mean(f[:, trans]))
    assert tol < 1e-4  # still far finer than the speed step
    assert crit == pytest.approx(np.full(crit.size, np.mean(f[:, trans])), rel=tol)
    assert set(ds["critical_modes_1x"].values) <= set(trans)


def test_mac_tracking_keeps_shapes_continuous():
    """The overhung rotor's forward and backward cylindrical modes cross near 1000 rad/s:
    tracked, each curve keeps its whirl and its shape (MAC with the neighbouring speed,
    computed here from the modal analyses); sorted by frequency the columns swap."""
    r = mr.examples.overhung_rotor()
    speeds = np.linspace(0.0, 2000.0, 21)
    ds = r.campbell(speeds, n_modes=6)
    f = ds.frequency_hz.values
    # the crossing pair: at 0 rad/s each pair is repeated and its columns' order is the
    # eigensolver's basis, so the pair is found by its frequencies at the next speed
    j3 = int(np.argmin(np.abs(f[1] - 167.86)))  # forward cylindrical
    j4 = int(np.argmin(np.abs(f[1] - 171.03)))  # backward
    assert np.any(np.diff(np.sign(f[1:, j3] - f[1:, j4])) != 0)  # they cross
    for j in (j3, j4):
        assert len(set(ds.whirl.values[1:, j])) == 1
    assert ds.whirl.values[1, j3] != ds.whirl.values[1, j4]
    modes = [r.modal(w)[:8] for w in speeds]

    def shape_of(m, freq):
        k = int(np.argmin(np.abs(m.frequency_hz - freq)))
        return m[k].shape.ravel()

    for j in range(5):  # mode 5, the forward conical mode, changes shape fast with speed
        for i in range(1, speeds.size - 1):
            a = shape_of(modes[i], f[i, j])
            b = shape_of(modes[i + 1], f[i + 1, j])
            assert abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real) > 0.9
    sorted_f = r.campbell(speeds, n_modes=6, tracking="frequency")
    # sorted by frequency, the column of the lower of the two at the start changes whirl
    k = int(np.argmin(np.abs(sorted_f.frequency_hz.values[1] - 167.86)))
    assert len(set(sorted_f.whirl.values[1:, k])) == 2


def test_campbell_options_and_rpm():
    r = mr.examples.overhung_rotor()
    a = r.campbell([0.0, 100.0, 200.0], n_modes=2)
    b = r.campbell(np.array([0.0, 100.0, 200.0]) * 60 / (2 * np.pi), n_modes=2, rpm=True)
    np.testing.assert_allclose(a.frequency_hz, b.frequency_hz, rtol=1e-12)
    with pytest.raises(ValueError, match="tracking"):
        r.campbell([0.0, 1.0], tracking="shape")
    with pytest.raises(ValueError, match="increasing"):
        r.campbell([1.0, 0.0])
    with pytest.raises(ValueError, match="n_modes"):
        r.campbell([0.0, 1.0], n_modes=0)
    ds = r.campbell(np.linspace(0, 600, 13), n_modes=3, harmonics=(1.0, 2.0))
    assert "critical_speeds_2x" in ds and "critical_modes_2x" in ds


def test_mac_properties():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(3, 10)) + 1j * rng.normal(size=(3, 10))
    m = linear.mac(a, a * (2 - 3j))
    np.testing.assert_allclose(np.diag(m), 1.0, rtol=1e-12)
    assert np.all((m >= 0) & (m <= 1 + 1e-12))
    # a forward and a backward circular shape are orthogonal
    phi = rng.normal(size=5)
    fw, bw = np.stack([phi, -1j * phi], 1).ravel(), np.stack([phi, 1j * phi], 1).ravel()
    assert linear.mac(fw, bw)[0, 0] < 1e-24


def test_mode_shapes_interpolate_with_the_element_functions():
    """Between nodes the displayed line follows the beam: on a pinned-pinned shaft the first
    mode is a half sine, reproduced from 4 elements to 2e-3 of its amplitude (the chords
    between the nodes miss it by 8e-2)."""
    steel = mr.Material(density=7800.0, youngs_modulus=2e11, poisson_ratio=0.3)
    L = 1.0
    shaft = mr.Shaft(element_lengths=[L / 4] * 4, outer_diameters=0.05, material=steel)
    r = mr.Rotor(
        shafts=[shaft],
        bearings=[
            mr.LinearBearing(node=0, kxx=1e13, kyy=1e13, cxx=1.0, cyy=1.0),
            mr.LinearBearing(node=4, kxx=1e13, kyy=1.1e13, cxx=1.0, cyy=1.0),
        ],
    )
    ms = r.mode_shapes(0.0, 2, points_per_element=20)
    z = ms.z_line.values
    assert z.size == 4 * 20 + 1 and np.all(np.diff(z) > 0)
    line = ms.x_line.sel(mode=0).values + ms.y_line.sel(mode=0).values
    line = line / line[np.argmax(np.abs(line))]
    exact = np.sin(np.pi * z / L)
    np.testing.assert_allclose(line.real, exact, atol=2e-3)
    chords = np.interp(z, z[::20], line.real[::20])
    assert np.max(np.abs(chords - exact)) > 0.05
    # at the nodes the line takes the nodal values
    at_nodes = ms.x_line.sel(mode=0).values[::20]
    np.testing.assert_allclose(at_nodes, ms.x.sel(mode=0).values, atol=1e-12)
    assert np.max(np.abs(ms.x.values) + 0 * np.abs(ms.y.values)) <= 1 + 1e-12


def test_mode_shape_orbits_and_whirl():
    r, wt, conical, _ = rigid_disk_rotor()
    ms = r.mode_shapes(200.0, 4)
    w = ms.frequency_hz.values * 2 * np.pi
    wf, wb = conical(200.0)
    assert w == pytest.approx(np.sort([wb, wt, wt, wf]), rel=2e-3)
    for k, kind in (
        (int(np.argmin(abs(w - wf))), "forward"),
        (int(np.argmin(abs(w - wb))), "backward"),
    ):
        m = ms.sel(mode=k)
        assert m.whirl.item() == kind
        moving = np.hypot(np.abs(m.x), np.abs(m.y)).values > 1e-3
        assert moving.sum() == 2  # the bearing nodes; the disk at the centre only tilts
        # what LAPACK guarantees for this shape (about 2e-7 here: the stiff light shaft puts
        # structural modes far above these); one machine's OpenBLAS gives 3e-9
        w = 2 * np.pi * float(m.frequency_hz)
        lam = complex(-float(m.damping_ratio) * w / np.sqrt(1 - float(m.damping_ratio) ** 2), w)
        tol = mode_shape_tol(state_matrix(linearized_matrices(r, 200.0), 200.0), lam)
        assert tol < 1e-5  # the bound itself is tight enough to test the shape
        # isotropic supports: circular orbits, each whirling like the mode
        np.testing.assert_allclose(m.major_axis[moving], m.minor_axis[moving], rtol=tol)
        assert set(m.node_whirl.values[moving]) == {kind}
        # the scaling: the largest translation is 1, and it lies between the semi-axes of its
        # orbit, which are equal to within tol
        assert float(np.max(m.major_axis)) == pytest.approx(1.0, rel=tol)


def test_plots_and_cli(tmp_path, capsys):
    r = mr.examples.overhung_rotor()
    r.disks[0].unbalance = 1e-4
    resp = r.unbalance_response(np.linspace(0, 1200, 121), nodes=[16])
    api = linear.api684(resp, (600.0, 900.0), rotor=r)
    plots.bode(resp, 16, api=api).savefig(tmp_path / "bode.png")
    plots.polar(resp, 16, "y").savefig(tmp_path / "polar.png")
    ms = r.mode_shapes(300.0, 2)
    plots.mode_shape_3d(ms, 1).savefig(tmp_path / "m3d.png")
    plots.mode_shape_2d(ms, 1).savefig(tmp_path / "m2d.png")
    plots.campbell_modes(r.campbell(np.linspace(0, 600, 7), n_modes=3)).savefig(tmp_path / "c.png")
    for name in ("bode", "polar", "m3d", "m2d", "c"):
        assert (tmp_path / f"{name}.png").stat().st_size > 5000
    out = tmp_path / "modes"
    assert (
        main(
            [
                "modes",
                "overhung_rotor",
                "--speed",
                "3000",
                "--rpm",
                "--modes",
                "2",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    text = (out / "modes.txt").read_text()
    assert "backward" in text and "forward" in text
    assert (out / "mode_1_3d.png").stat().st_size > 5000
    assert (out / "mode_0_2d.png").stat().st_size > 5000
    assert "frequency [Hz]" in capsys.readouterr().out
    assert main(["modes", "overhung_rotor", "--speed", "-5", "--out", str(out)]) == 2


finite = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(finite, finite, finite, finite)
def test_orbit_axes_and_whirl_property(xr, xi, yr, yi):
    """The ellipse traced by x = Re(X e^{i t}), y = Re(Y e^{i t}), sampled: its largest and
    smallest radius are the semi-axes, the sign of its swept area the whirl sense."""
    X, Y = complex(xr, xi), complex(yr, yi)
    major, minor, angle, whirl = linear._orbit(np.array([X]), np.array([Y]))
    t = np.linspace(0, 2 * np.pi, 20001)
    x, y = (X * np.exp(1j * t)).real, (Y * np.exp(1j * t)).real
    r = np.hypot(x, y)
    assert major[0] == pytest.approx(r.max(), abs=1e-6)
    assert minor[0] == pytest.approx(r.min(), abs=5e-4)  # a line orbit: the samples miss 0
    k = int(np.argmax(r))
    if major[0] - minor[0] > 1e-3:
        assert abs(np.sin(np.arctan2(y[k], x[k]) - angle[0])) < 1e-2
    area = 0.5 * np.sum(x[:-1] * np.diff(y) - y[:-1] * np.diff(x))  # > 0: +x towards +y
    if abs(area) > 1e-6:
        assert whirl[0] == ("forward" if area > 0 else "backward")


@settings(max_examples=100, deadline=None)
@given(st.floats(0.002, 0.05), st.integers(40, 400))
def test_half_power_on_sampled_single_dof_property(zeta, n):
    """On a sampled base-excited resonance, |X| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2), the
    sampled half-power points are the exact ones, roots of a quadratic in r^2, to a few % of
    the band once it holds 4 samples."""
    r = np.linspace(0.5, 1.5, n)
    a = 1 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
    i = int(np.argmax(a))
    if not 0 < i < n - 1:
        return
    peak = 1 / (2 * zeta * np.sqrt(1 - zeta**2))  # at r^2 = 1 - 2 zeta^2
    # exact half-power points: (1 - r^2)^2 + (2 zeta r)^2 = 2 / peak^2, a quadratic in r^2
    b, c = -(2 - 4 * zeta**2), 1 - 2 * (2 * zeta * np.sqrt(1 - zeta**2)) ** 2
    disc = np.sqrt(b * b - 4 * c)
    lo2, hi2 = (-b - disc) / 2, (-b + disc) / 2
    lo, hi, _, _ = linear.half_power(r, a, i, peak / np.sqrt(2), (np.sqrt(1 - 2 * zeta**2), peak))
    band = np.sqrt(hi2) - np.sqrt(lo2)
    h = r[1] - r[0]
    if band > 4 * h:  # resolved: second-order accurate in the sample spacing
        assert lo == pytest.approx(np.sqrt(lo2), abs=0.05 * band)
        assert hi == pytest.approx(np.sqrt(hi2), abs=0.05 * band)

"""Closed-loop linear analysis of rotors on magnetic bearings against references derived here.

The rotor: a solid steel-density shaft of length L = 0.2 m and diameter d = 0.1 m in two
elements, with a Young's modulus of 1e16 Pa. It is rigid to the tolerances used: its bending
modes are at 1.1e7 rad/s and above, while the closed-loop poles and the frequencies compared are
below 1e4 rad/s (2e4 for the sensitivity), so the flexibility moves them by a relative
(w / w_bend)^2 < 1e-6 (4e-6). The stiffness-proportional damping 1e-9 s damps the bending modes
(zeta ~ 5e-3), which would otherwise sit on the imaginary axis within the eigen solver's
rounding (a relative 1e-7 of 1e7 rad/s), and leaves the rigid motions untouched (the shaft's K
has no rigid-body stiffness). A rigid body of mass
m = rho pi d^2 / 4 L and transverse inertia I_t = m (L^2 / 12 + d^2 / 16) about its centre on
two equal magnetic bearings at its ends (z = +-L/2) splits at speed 0 into two decoupled motions
per plane, translation and tilt, each a single mass on one bearing's loop:

    m_eff s^2 x = ks x + ki i,   i = -K(s) g x,   m_eff = m / 2 (translation), 2 I_t / L^2 (tilt)

so that its characteristic polynomial is m_eff s^2 - ks + ki g K(s) = 0 times the controller's
denominator. With the PID K = kp + kI / s + kd s / (tau s + 1) (a = ki g):

    m_eff tau s^4 + m_eff s^3 + (tau (a kp - ks) + a kd) s^2 + (a kp - ks + a kI tau) s + a kI = 0.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

import mrrotor as mr
from mrrotor.linear.control import ZONE_LIMITS, controller_chain, pade, zone

RHO, L, D = 7800.0, 0.2, 0.1
STIFF = mr.Material(density=RHO, youngs_modulus=1e16, poisson_ratio=0.3)
MASS = RHO * math.pi * D**2 / 4 * L
I_T = MASS * (L**2 / 12 + D**2 / 16)
K_F, I0, G0 = 2.5e-6, 2.0, 5e-4
KS, KI = 4 * K_F * I0**2 / G0**3, 4 * K_F * I0 / G0**2
PID = dict(kp=16_000.0, ki=2.0e5, kd=18.0, derivative_time_constant=1e-4)


def amb(node: int, **pid) -> mr.MagneticBearing:
    return mr.MagneticBearing(
        node=node,
        air_gap=G0,
        bias_current=I0,
        force_constant=K_F,
        current_limit=4.0,
        controller=mr.PIDController(**{**PID, **pid}),
    )


def rigid_rotor(*bearings) -> mr.Rotor:
    shaft = mr.Shaft(element_lengths=[L / 2, L / 2], outer_diameters=D, material=STIFF)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        return mr.Rotor(shafts=[shaft], bearings=list(bearings), damping_beta=1e-9)


def two_ambs(**pid) -> mr.Rotor:
    return rigid_rotor(amb(0, **pid), amb(2, **pid))


def quartic(m_eff: float, kp: float, ki: float, kd: float, tau: float) -> np.ndarray:
    """The coefficients of the characteristic polynomial above, highest power first."""
    a = KI  # sensor gain 1
    return np.array(
        [m_eff * tau, m_eff, tau * (a * kp - KS) + a * kd, a * kp - KS + a * ki * tau, a * ki]
    )


def _nearest(lam: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Relative distance of every root to its nearest eigenvalue."""
    return np.array([np.min(np.abs(lam - r)) / abs(r) for r in roots])


def test_rigid_body_mass_and_inertia_of_the_model():
    # the consistent mass matrix of the stiff shaft on its rigid-body motions: m and I_t exactly
    r = rigid_rotor()
    M = r.matrices(sparse=False)["M"]
    n = r.n_dof
    t = np.zeros((n, 2))  # translation x and tilt about the centre in the x-z plane
    for node, z in enumerate(r.node_positions):
        t[r.dof(node, "x"), 0] = 1.0
        t[r.dof(node, "x"), 1] = z - L / 2
        # rotation ry with dx/dz = ry (the core's sign: checked by the energy below)
        t[r.dof(node, "x") + 3, 1] = 1.0
    mt = t.T @ M @ t
    if abs(mt[1, 1] - I_T) > 1e-9 * I_T:  # the other sign convention of ry
        t[[r.dof(k, "x") + 3 for k in range(3)], 1] = -1.0
        mt = t.T @ M @ t
    assert mt[0, 0] == pytest.approx(MASS, rel=1e-12)
    assert mt[1, 1] == pytest.approx(I_T, rel=1e-12)
    assert abs(mt[0, 1]) < 1e-12 * MASS * L


def test_closed_loop_poles_of_the_rigid_rotor_against_its_characteristic_polynomial():
    r = two_ambs()
    res = r.modal(0.0)
    lam = res.eigenvalues
    # 12 DOFs, 24 rotor states and 4 channels of 2 PID states: 32 eigenvalues
    assert lam.size == 2 * r.n_dof + 8
    tau = PID["derivative_time_constant"]
    roots = np.concatenate(
        [
            np.roots(quartic(MASS / 2, PID["kp"], PID["ki"], PID["kd"], tau)),
            np.roots(quartic(2 * I_T / L**2, PID["kp"], PID["ki"], PID["kd"], tau)),
        ]
    )
    err = _nearest(lam, roots)
    # measured: 5.3e-8 (the largest, the derivative filter's pole at -9760 1/s)
    assert np.max(err) < 1e-6, err
    # each root twice (x and y), and no other eigenvalue near it
    for r0 in roots:
        assert np.sum(np.abs(lam - r0) < 1e-6 * abs(r0)) == 2, r0
    assert res.stable
    # every other eigenvalue is a bending motion of the stiff shaft, far above
    others = np.array([x for x in lam if np.min(np.abs(x - roots)) > 1e-6 * abs(x)])
    assert others.size == lam.size - 16
    assert np.min(np.abs(others)) > 1e6


def test_a_state_space_controller_equal_to_the_pid_gives_the_same_poles():
    # the PID written as (A, B, C, D) by hand: states (integral, derivative filter)
    kp, ki, kd, tau = PID["kp"], PID["ki"], PID["kd"], PID["derivative_time_constant"]
    ss = mr.StateSpaceController(
        a=[[0.0, 0.0], [0.0, -1 / tau]],
        b=[[1.0], [1 / tau]],
        c=[[ki, -kd / tau]],
        d=[[kp + kd / tau]],
    )
    b0, b2 = amb(0), amb(2)
    r = rigid_rotor(
        b0.model_copy(update={"controller": ss}), b2.model_copy(update={"controller": ss})
    )
    lam_ss = np.sort_complex(r.modal(0.0).eigenvalues)
    lam_pid = np.sort_complex(two_ambs().modal(0.0).eigenvalues)
    scale = np.abs(lam_pid).max()
    assert np.max(np.abs(lam_ss - lam_pid)) < 1e-9 * scale


def test_the_negative_stiffness_in_k_and_the_open_loop_divergence():
    r = two_ambs()
    K = r.linearized_matrices(0.0)["K"]
    K0 = rigid_rotor().matrices(sparse=False)["K"]
    # -ks on the x and y DOFs of both bearing nodes, nothing else
    d = [r.dof(node, axis) for node in (0, 2) for axis in "xy"]
    assert np.allclose(np.diag(K - K0)[d], -KS, rtol=1e-12)
    K0[d, d] -= KS
    assert np.array_equal(K, K0)
    # the open loop: the rigid body pulled away, lambda^2 = ks / m_eff (the tilt the faster)
    M = r.linearized_matrices(0.0)["M"]
    lam2 = scipy.linalg.eigvals(-K, M).real
    assert np.max(lam2) == pytest.approx(KS / min(MASS / 2, 2 * I_T / L**2), rel=1e-6)


def _sensitivity_closed_form(f_hz: np.ndarray, m: float) -> np.ndarray:
    """S = 1 / (1 + L) of the single mass m s^2 - ks with the PID (sensor gain 1):
    G = ki / (m s^2 - ks), L = K G."""
    s = 2j * np.pi * f_hz
    tau = PID["derivative_time_constant"]
    k = PID["kp"] + PID["ki"] / s + PID["kd"] * s / (tau * s + 1)
    return 1.0 / (1.0 + k * KI / (m * s**2 - KS))


def test_sensitivity_of_a_single_mass_against_its_closed_form():
    # one bearing at the centre of mass: a force there moves the rigid shaft as a single mass
    # m (the tilt is free and not excited), so each channel's plant is m s^2 - ks
    r = rigid_rotor(amb(1))
    f = np.geomspace(1.0, 2000.0, 400)
    ds = r.sensitivity(0.0, f)
    exact = _sensitivity_closed_form(f, MASS)
    for ch in range(2):
        got = ds["sensitivity_magnitude"][ch].values * np.exp(
            1j * ds["sensitivity_phase"][ch].values
        )
        err = np.max(np.abs(got - exact) / np.abs(exact))
        # measured: 5.6e-7, the rounding of the solve with the stiff shaft at low frequency
        # (as in the unbalance response below) and its flexibility at 2 kHz, (w / w_bend)^2 =
        # 1.3e-6
        assert err < 4e-6, err
    peak = np.max(np.abs(exact))
    assert ds["peak_sensitivity"].values == pytest.approx([peak, peak], rel=1e-6)
    assert list(ds["axis"].values) == ["x", "y"] and list(ds["bearing"].values) == [0, 0]
    assert ds.attrs["pade_order"] == 2 and "model_sha256" in ds.attrs
    assert ds["sensitivity_db"].attrs["units"] == "dB"


def _sampled(rotor: mr.Rotor, period: float = 1e-4, delay: float = 5e-5) -> mr.Rotor:
    data = rotor.model_dump()
    for b in data["bearings"]:
        b["sampling_period"] = period
        b["delay"] = delay
    return mr.Rotor.model_validate(data)


def test_zones_and_margins():
    assert [zone(x) for x in (1.0, 2.99, 3.0, 3.99, 4.0, 4.99, 5.0, math.inf)] == list("AABBCCDD")
    assert ZONE_LIMITS == (3.0, 4.0, 5.0)
    assert 20 * math.log10(3.0) == pytest.approx(9.54, abs=0.01)
    # without a delay the loop's phase tends to -180 degrees at high frequency without
    # crossing it: no upper gain margin (NaN); the sampled controller's delay makes one
    assert np.all(np.isnan(two_ambs().sensitivity(0.0)["gain_margin_upper_db"].values))
    ds = _sampled(two_ambs()).sensitivity(0.0)
    assert ds.attrs["closed_loop_stable"] == 1
    assert ds.sizes["channel"] == 4
    for ch in range(4):
        p = float(ds["peak_sensitivity"][ch])
        assert ds["zone"].values[ch] == zone(p)
        # what a peak sensitivity Ms guarantees (the disk of radius 1 / Ms about -1 is free of
        # the Nyquist curve): the gain may grow by Ms / (Ms - 1) and fall to Ms / (Ms + 1), and
        # the phase margin is at least 2 asin(1 / (2 Ms))
        up = float(ds["gain_margin_upper_db"][ch])
        low = float(ds["gain_margin_lower_db"][ch])
        pm = float(ds["phase_margin_deg"][ch])
        assert up >= 20 * math.log10(p / (p - 1)) - 1e-9
        assert low <= 20 * math.log10(p / (p + 1)) + 1e-9
        assert pm >= math.degrees(2 * math.asin(1 / (2 * p))) - 1e-9
        assert 0 < float(ds["gain_margin_lower_hz"][ch]) < float(ds["phase_margin_hz"][ch])
        assert float(ds["phase_margin_hz"][ch]) < float(ds["gain_margin_upper_hz"][ch])


def _loop_gain_margin(rotor: mr.Rotor, factor: float) -> float:
    """The closed loop's max growth rate with the gains of bearing 0 scaled by ``factor``."""
    data = rotor.model_dump()
    for k in ("kp", "ki", "kd"):
        data["bearings"][0]["controller"][k] *= factor
    return mr.Rotor.model_validate(data).modal(0.0).max_growth_rate


def test_the_gain_margins_are_where_the_scaled_loop_goes_unstable():
    # at rest x and y do not couple: scaling bearing 0's controller scales channel 0's loop
    # (its x) with the other loops as they are, and channel 0's margins put the closed loop on
    # the stability boundary
    r = _sampled(two_ambs())
    ds = r.sensitivity(0.0, np.geomspace(1.0, 5000.0, 20001))
    up = 10 ** (float(ds["gain_margin_upper_db"][0]) / 20)
    low = 10 ** (float(ds["gain_margin_lower_db"][0]) / 20)
    assert _loop_gain_margin(r, up * 0.98) < 0 < _loop_gain_margin(r, up * 1.02)
    assert _loop_gain_margin(r, low * 1.02) < 0 < _loop_gain_margin(r, low * 0.98)


def test_hopf_point_as_the_derivative_gain_drops_against_routh_hurwitz():
    tau = PID["derivative_time_constant"]

    def kd_hurwitz(m_eff):
        # a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0 is on the Hurwitz boundary where
        # a3 a2 a1 = a4 a1^2 + a3^2 a0; a2 is the only coefficient with kd, linear in it
        a4, a3, _, a1, a0 = quartic(m_eff, PID["kp"], PID["ki"], 0.0, tau)
        a2 = (a4 * a1**2 + a3**2 * a0) / (a3 * a1)
        return (a2 - tau * (KI * PID["kp"] - KS)) / KI, math.sqrt(a1 / a3)

    (kd_t, w_t), (kd_c, w_c) = kd_hurwitz(MASS / 2), kd_hurwitz(2 * I_T / L**2)
    kd_star, w_star = max((kd_t, w_t), (kd_c, w_c))

    def growth(kd):
        return two_ambs(kd=kd).modal(0.0).max_growth_rate

    assert growth(2 * kd_star) < 0 < growth(0.5 * kd_star)
    kd_found = scipy.optimize.brentq(growth, 0.5 * kd_star, 2 * kd_star, xtol=1e-12, rtol=1e-12)
    assert kd_found == pytest.approx(kd_star, rel=1e-7)
    # the crossing pair at the Hopf frequency sqrt(a1 / a3)
    lam = two_ambs(kd=kd_found).modal(0.0).eigenvalues
    top = lam[np.argmax(lam.real)]
    assert abs(top.imag) == pytest.approx(w_star, rel=1e-6)


def test_unbalance_response_of_the_single_mass_against_its_closed_form():
    r = rigid_rotor(amb(1))
    me = 1e-4
    speeds = np.linspace(50.0, 3000.0, 40)
    ds = r.unbalance_response(speeds, nodes=[1], unbalances=[(1, me, 0.0)])
    tau = PID["derivative_time_constant"]
    s = 1j * speeds
    k = PID["kp"] + PID["ki"] / s + PID["kd"] * s / (tau * s + 1)
    x = me * speeds**2 / (-MASS * speeds**2 - KS + KI * k)
    got = ds["x_amplitude"].values[:, 0]
    # measured: 1e-7 to 2e-7, the rounding of the solve with the stiff shaft (its stiffness
    # 1e13 N/m against a dynamic stiffness of 1e5 to 1e8 N/m) and its flexibility,
    # (w / w_bend)^2 = 7e-8 at 3000 rad/s
    assert np.max(np.abs(got - np.abs(x)) / np.abs(x)) < 2e-6
    assert ds.attrs["solver"] == "direct"


def test_campbell_diagram_of_the_rotor_on_magnetic_bearings():
    r = two_ambs()
    ds = r.campbell(np.linspace(0.0, 2000.0, 5), n_modes=4)
    f0 = ds["frequency_hz"].values[0]
    roots = np.concatenate(
        [
            np.roots(quartic(m, PID["kp"], PID["ki"], PID["kd"], PID["derivative_time_constant"]))
            for m in (MASS / 2, 2 * I_T / L**2)
        ]
    )
    pairs = np.sort([abs(x.imag) / (2 * np.pi) for x in roots if x.imag > 0])
    assert np.all(np.isfinite(f0))
    # at rest the lowest modes are the loops' translation and tilt pairs, each in x and y
    for fz in f0:
        assert np.min(np.abs(pairs - fz)) < 1e-6 * fz


def test_a_delay_is_its_pade_approximant_and_costs_phase_margin():
    # the [N/N] Pade approximant against exp(-s T) on the low-frequency range
    a, b, c, d = pade(1e-4, 3)
    w = np.array([100.0, 1000.0, 5000.0])
    h = np.array([(c @ np.linalg.solve(1j * x * np.eye(3) - a, b))[0, 0] + d for x in w])
    assert np.max(np.abs(h - np.exp(-1j * w * 1e-4))) < 1e-6
    assert np.all(np.abs(np.abs(h) - 1) < 1e-12)  # all-pass
    r1 = _sampled(two_ambs())
    pm0 = two_ambs().sensitivity(0.0)["phase_margin_deg"].values
    s1 = r1.sensitivity(0.0)
    pm1 = s1["phase_margin_deg"].values
    assert np.all(pm1 < pm0)
    assert s1.attrs["pade_order"] == 2
    # the chain of a sampled bearing has the controller's 2 states and the approximant's 2
    assert controller_chain(r1.bearings[0], 2)[0].shape == (4, 4)
    assert r1.modal(0.0, pade_order=4).eigenvalues.size == 2 * r1.n_dof + 4 * (2 + 4)


def test_film_bearings_beside_magnetic_ones_are_refused_clearly():
    short = mr.ShortBearing(node=1, radius=0.05, length=0.02, clearance=1e-4, viscosity=0.01)
    r = rigid_rotor(amb(0), short, amb(2))
    with pytest.raises(mr.ModelError, match="film bearings"):
        r.modal(0.0)
    with pytest.raises(mr.ModelError, match="method"):
        two_ambs().modal(0.0, method="sparse")


def test_the_sensitivity_result_says_how_it_was_made_and_keeps_in_netcdf(tmp_path):
    pytest.importorskip("h5netcdf")
    r = two_ambs()
    ds = r.sensitivity(100.0, np.geomspace(10.0, 1000.0, 50), pade_order=3)
    names = ds.attrs["provenance"].split(",")
    assert {"mrrotor_version", "model_sha256", "speed", "pade_order", "n_frequencies"} <= set(names)
    assert (ds.attrs["speed"], ds.attrs["pade_order"], ds.attrs["n_frequencies"]) == (100.0, 3, 50)
    assert r.modal(0.0).attrs["closed_loop"] == 1
    path = tmp_path / "s.nc"
    mr.save_netcdf(ds, path)
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as back:
        assert list(back["zone"].values) == list(ds["zone"].values)
        assert np.allclose(back["sensitivity_db"].values, ds["sensitivity_db"].values)


def test_a_velocity_sensor_against_the_closed_form_of_the_single_mass():
    # a velocity sensor of gain g and the static gain d: K(s) g s = d g s, a damper ki g d
    g, d = 2.0, 3.0
    b = amb(1).model_copy(
        update={
            "sensor": mr.Sensor(measures="velocity", gain=g),
            "controller": mr.StateSpaceController(a=[], b=[], c=[[]], d=[[d]]),
        }
    )
    r = rigid_rotor(b)
    f = np.geomspace(1.0, 1000.0, 200)
    ds = r.sensitivity(0.0, f)
    s = 2j * np.pi * f
    exact = 1.0 / (1.0 + d * g * s * KI / (MASS * s**2 - KS))
    got = ds["sensitivity_magnitude"][0].values * np.exp(1j * ds["sensitivity_phase"][0].values)
    assert np.max(np.abs(got - exact) / np.abs(exact)) < 4e-6
    # without a position loop the negative stiffness wins: the closed loop diverges
    assert ds.attrs["closed_loop_stable"] == 0 and set(ds["zone"].values) == {"D"}


def test_the_sensor_node_and_the_support_in_the_loop():
    from mrrotor.linear.control import closed_loop

    data = rigid_rotor(amb(0)).model_dump()
    data["supports"] = [dict(mass=1.0, kxx=1e7, kyy=1e7)]
    data["bearings"][0]["support"] = 0
    data["bearings"][0]["sensor"] = {"node": 2, "gain": 2.0}
    r = mr.Rotor.model_validate(data)
    cl = closed_loop(r, 0.0)
    sx = r.support_dof(0, "x")
    # the force ki on the journal at node 0 and -ki on the support; the sensor reads node 2
    # relative to the support
    assert cl.Bf[r.dof(0, "x"), 0] == KI and cl.Bf[sx, 0] == -KI
    assert cl.Cq[0, r.dof(2, "x")] == 2.0 and cl.Cq[0, sx] == -2.0
    assert np.count_nonzero(cl.Cq[0]) == 2 and not np.any(cl.Cv)
    # -ks between the journal and the support
    K0 = rigid_rotor().model_copy(update={"supports": r.supports})
    dK = (
        r.linearized_matrices(0.0)["K"]
        - mr.Rotor.model_validate(K0.model_dump()).matrices(sparse=False)["K"]
    )
    jx = r.dof(0, "x")
    assert dK[jx, jx] == pytest.approx(-KS) and dK[jx, sx] == pytest.approx(KS)
    assert dK[sx, sx] == pytest.approx(-KS)

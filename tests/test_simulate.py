"""Time integration through the Python API: linear references, profiles, continuation, errors."""

import numpy as np
import pytest

import mrrotor as mr
from mrrotor.analysis.simulate import Ramp, Tabulated

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)


def linear_rotor(unbalance=1e-4, damping=200.0, **kw):
    shaft = mr.Shaft(element_lengths=[0.1] * 8, outer_diameters=0.04, material=STEEL)
    return mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(
                node=4,
                mass=8.0,
                polar_inertia=0.05,
                diametral_inertia=0.03,
                unbalance=unbalance,
                unbalance_phase=0.4,
            )
        ],
        bearings=[
            mr.LinearBearing(node=0, kxx=2e6, kyy=3e6, kxy=1e5, cxx=damping, cyy=damping),
            mr.LinearBearing(node=8, kxx=2e6, kyy=3e6, kyx=-1e5, cxx=damping, cyy=damping),
        ],
        damping_beta=1e-4,
        **kw,
    )


def harmonic_response(rotor, w):
    """Steady unbalance response from (-w^2 M + i w (w G + C) + K) Q = F (complex amplitudes)."""
    m = rotor.matrices()
    A = -(w**2) * m["M"] + 1j * w * (w * m["G"] + m["C"]) + m["K"]
    F = np.zeros(rotor.n_dof, complex)
    for d in rotor.disks:
        me, ph = d.unbalance, d.unbalance_phase
        # F = me w^2 (cos(wt + ph), sin(wt + ph)) = Re(me w^2 e^{i ph} (1, -i) e^{i w t})
        F[rotor.dof(d.node, "x")] += me * w**2 * np.exp(1j * ph)
        F[rotor.dof(d.node, "y")] += -1j * me * w**2 * np.exp(1j * ph)
    return np.linalg.solve(A, F)


def test_unbalance_response_matches_frequency_domain():
    r = linear_rotor()
    w = 250.0
    Q = harmonic_response(r, w)
    rev = 2 * np.pi / w
    dt = rev / 400
    ds = r.simulate(w, 60 * rev, dt, nodes=[4])
    last = ds.time.values > ds.time.values[-1] - 4 * rev
    t = ds.time.values[last]
    for d in ("x", "y"):
        ref = np.real(Q[r.dof(4, d)] * np.exp(1j * w * t))
        got = ds[d].sel(node=4).values[last]
        amp = np.abs(Q[r.dof(4, d)])
        # Newmark's period error at 400 steps per revolution: (w dt)^2 / 12 ~ 2e-5 in phase
        assert np.max(np.abs(got - ref)) < 2e-3 * amp


def test_second_order_convergence_in_dt():
    r = linear_rotor()
    w, T = 250.0, 0.05
    ref = r.simulate(w, T, T / 6400, nodes=[4]).x.sel(node=4).values[-1]
    errs = []
    for n in (200, 400, 800):
        x = r.simulate(w, T, T / n, nodes=[4]).x.sel(node=4).values[-1]
        errs.append(abs(x - ref))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.15)
    assert errs[1] / errs[2] == pytest.approx(4.0, rel=0.15)


def test_continuation_equals_one_run():
    r = linear_rotor()
    one = r.simulate(200.0, 0.02, 1e-4, nodes=[4])
    a = r.simulate(200.0, 0.01, 1e-4, nodes=[4])
    b = r.simulate(200.0, 0.01, 1e-4, initial=a, nodes=[4])
    assert b.time.values[0] == pytest.approx(0.01)
    # the second run repeats the last sample of the first, then continues it step for step
    np.testing.assert_allclose(b.phi.values, one.phi.values[100:], rtol=1e-12)
    np.testing.assert_allclose(b.x.values[:, 0], one.x.values[100:, 0], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(b.y.values[:, 0], one.y.values[100:, 0], rtol=1e-9, atol=1e-15)


def test_a_run_ends_at_the_requested_time():
    """The last step is shortened: 0.0105 s with dt 1e-3 ends at 0.0105 s (not 0.011 s), at the
    state a fine-step run reaches at that time."""
    r = linear_rotor()
    run = r.simulate(200.0, 0.0105, 1e-3, nodes=[4])
    assert run.time.values[-1] == pytest.approx(0.0105, rel=1e-14)
    assert run.time.values[-2] == pytest.approx(0.010, rel=1e-14)
    fine = r.simulate(200.0, 0.0105, 1e-5, nodes=[4])
    scale = np.abs(fine.x.values[:, 0]).max()
    assert abs(run.x.values[-1, 0] - fine.x.values[-1, 0]) < 0.05 * scale
    assert run.phi.values[-1] == pytest.approx(200.0 * 0.0105, rel=1e-12)


def test_generalized_alpha_is_second_order_and_refused_outside_its_range():
    """rho_inf < 1 changes the discrete solution, but both methods converge to the same motion
    at second order: the difference to a fine run falls by ~4 when dt halves."""
    r = linear_rotor()
    fine = r.simulate(200.0, 0.02, 2.5e-6, nodes=[4]).x.values[-1, 0]
    err = []
    for dt in (1e-4, 5e-5):
        a = r.simulate(200.0, 0.02, dt, nodes=[4], rho_inf=0.6).x.values[-1, 0]
        b = r.simulate(200.0, 0.02, dt, nodes=[4]).x.values[-1, 0]
        assert a != b  # the option reaches the integrator
        err.append(abs(a - fine))
    assert 3.0 < err[0] / err[1] < 5.0, err
    for bad in (1.5, -0.1, float("nan")):
        with pytest.raises(mr.ModelError, match="rho_inf"):
            r.simulate(200.0, 0.01, 1e-4, rho_inf=bad)
    with pytest.raises(ValueError, match="rho_inf"):
        mr.analysis.sweep.SteadyOptions(rho_inf=2.0).validate()


def test_shaft_angle_is_continuous_across_a_speed_change():
    """A run continued at a new speed keeps the shaft angle (and with it the unbalance and
    misalignment phases): phi restarts where the previous run ended, not at speed x time."""
    r = linear_rotor()
    a = r.simulate(200.0, 0.0137, 1e-4, nodes=[4])
    b = r.simulate(350.0, 0.01, 1e-4, initial=a, nodes=[4])
    assert b.phi.values[0] == pytest.approx(a.phi.values[-1], rel=1e-12)
    np.testing.assert_allclose(
        b.phi.values - b.phi.values[0], 350.0 * (b.time.values - b.time.values[0]), rtol=1e-9
    )


def test_radial_offset_drives_a_forward_orbit():
    """A flange offset is fixed in the rotor: on isotropic linear supports without gravity it
    drives a circular forward orbit (turning with the spin, from +x towards +y), like an
    unbalance."""
    steel = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
    shafts = [mr.Shaft(element_lengths=[0.1] * 3, outer_diameters=0.03, material=steel)] * 2
    bearings = [
        mr.LinearBearing(node=n, kxx=5e6, kyy=5e6, cxx=300.0, cyy=300.0) for n in (0, 2, 5, 7)
    ]
    for model in ("constraint", "stiffness_only"):
        r = mr.Rotor(
            shafts=shafts,
            couplings=[mr.RigidCoupling(mass=0.5, radial_offset=5e-6, radial_phase=0.3)],
            bearings=bearings,
            damping_beta=1e-4,
            misalignment_model=model,
        )
        w = 150.0
        rev = 2 * np.pi / w
        ds = r.simulate(w, 40 * rev, rev / 256, nodes=[3], velocities=True)
        last = ds.time.values > ds.time.values[-1] - 2 * rev
        x, y = ds.x.values[last, 0], ds.y.values[last, 0]
        vx, vy = ds.vx.values[last, 0], ds.vy.values[last, 0]
        # angular momentum of the orbit: positive for a forward (counter-clockwise) whirl
        assert np.all(x * vy - y * vx > 0), model
        radius = np.hypot(x, y)
        assert radius.max() - radius.min() < 1e-3 * radius.max(), model  # circular


def test_equilibrium_start_is_static():
    r = linear_rotor(unbalance=0.0, gravity=9.81)
    ds = r.simulate(100.0, 0.01, 1e-4, initial="equilibrium", nodes=[4])
    eq = r.static_equilibrium(100.0)
    assert eq.y.sel(node=4) < 0
    np.testing.assert_allclose(ds.y.values[:, 0], eq.y.sel(node=4).values, rtol=1e-9)


def test_ramp_and_tabulated_profiles():
    r = linear_rotor()
    ramp = Ramp(start_speed=0.0, end_speed=400.0, start_time=0.0, end_time=0.2)
    ds = r.simulate(ramp, 0.25, 1e-4, nodes=[4], decimation=10)
    assert ds.speed.values[-1] == pytest.approx(400.0)
    t = ds.time.values
    phi_exact = np.where(t < 0.2, 1000.0 * t**2, 400 * 0.2 / 2 + 400.0 * (t - 0.2))
    np.testing.assert_allclose(ds.phi.values, phi_exact, rtol=1e-12, atol=1e-12)
    tab = Tabulated(times=(0.0, 0.2), speeds=(0.0, 400.0))
    ds2 = r.simulate(tab, 0.25, 1e-4, nodes=[4], decimation=10)
    np.testing.assert_allclose(ds2.x.values, ds.x.values, rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(duration=-1.0), "duration"),
        (dict(dt=0.0), "dt"),
        (dict(dt=float("nan")), "dt"),
        (dict(speed="fast"), "speed"),
        (dict(speed=float("inf")), "speed"),
        (dict(nodes=[99]), r"nodes\[0\] = 99"),
        (dict(nodes=[2.7]), r"nodes\[0\] = 2.7"),
        (dict(decimation=0), "decimation"),
        (dict(decimation=101), "decimation"),
        (dict(decimation=2.5), "decimation"),
        (dict(max_halvings=21), "max_halvings"),
        (dict(tolerance=1.0), "tolerance"),
        (dict(tolerance=0.0), "tolerance"),
        (dict(duration=float("inf")), "duration"),
        (dict(duration=1e3, dt=1e-7), "split the run"),
        (dict(duration=10.0, dt=1e-7, decimation=1), "GB exceeds"),
        (dict(initial="somewhere"), "initial"),
    ],
)
def test_bad_arguments(kw, match):
    args = dict(speed=100.0, duration=0.01, dt=1e-4)
    args.update(kw)
    with pytest.raises(mr.ModelError, match=match):
        linear_rotor().simulate(**args)


@pytest.mark.parametrize(
    "profile,match",
    [
        (lambda: Ramp(0.0, 100.0, start_time=1.0, end_time=1.0), "end_time"),
        (lambda: Tabulated(times=(0.0, 0.0), speeds=(1.0, 2.0)), "increasing"),
        (lambda: Tabulated(times=(0.0,), speeds=(1.0, 2.0)), "length of times"),
        # a non-number is named, never silently dropped
        (lambda: Tabulated(times=(0.0, "one"), speeds=(1.0, 2.0)), r"times\[1\] = 'one'"),
        (lambda: Ramp(0.0, None), "end_speed = None: must be a number"),
    ],
)
def test_bad_profiles(profile, match):
    with pytest.raises(mr.ModelError, match=match):
        profile()


def test_decimation_and_nodes():
    ds = linear_rotor().simulate(100.0, 0.01, 1e-4, nodes=[0, 4], decimation=5)
    assert ds.x.shape == (21, 2)
    assert list(ds.node.values) == [0, 4]


def rigid_rotor_on_short_bearings():
    """A nearly rigid, light rotor on two short bearings: the Lund case of test_bearings."""
    stiff = mr.Material(density=7800.0, youngs_modulus=1e16, poisson_ratio=0.3)
    d = 0.005
    shaft = mr.Shaft(element_lengths=[0.1, 0.1], outer_diameters=d, material=stiff)
    ms = 7800 * np.pi * d**2 / 4 * 0.2
    brg = dict(radius=0.0115, length=0.014, clearance=0.42e-3, viscosity=0.2)
    return mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=2.4 - ms, polar_inertia=1e-6, diametral_inertia=1e-6)],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=2, **brg)],
        gravity=9.81,
    )


@pytest.mark.parametrize("factor", [0.8, 1.3])
def test_oil_whirl_below_and_above_the_threshold(factor):
    r = rigid_rotor_on_short_bearings()
    w_th = r.stability_threshold((150.0, 2000.0))
    w = factor * w_th
    eq = r.static_equilibrium(w)
    start = r.simulate(w, 1e-3, 1e-5, initial="equilibrium", nodes=[0])
    # kick the journal by 5 % of the clearance off its equilibrium
    kick = start.copy()
    q = kick.final_q.values.copy()
    for n in range(r.n_nodes):
        q[r.dof(n, "x")] += 0.05 * 0.42e-3
    kick["final_q"] = ("dof", q)
    rev = 2 * np.pi / w
    ds = r.simulate(w, 150 * rev, rev / 128, initial=kick, nodes=[0])
    x = ds.x.sel(node=0).values - eq.x.sel(node=0).values
    y = ds.y.sel(node=0).values - eq.y.sel(node=0).values
    amp_start = np.hypot(x[:128], y[:128]).max()
    amp_end = np.hypot(x[-256:], y[-256:]).max()
    if factor < 1:
        assert amp_end < 1e-3 * amp_start  # settles back to the equilibrium
    else:
        assert amp_end > 3 * amp_start  # grows into a whirl orbit
        f, a = mr.analysis.spectrum(x[len(x) // 2 :], rev / 128)
        ratio = f[np.argmax(a)] / (w / (2 * np.pi))
        assert 0.35 < ratio < 0.55  # oil whirl: near half the speed


def test_failure_raises_with_partial_result():
    # a magnetic pull far stronger than the film (permeability mu_0 at 1 A with a 10 um gap)
    # pulls the journal towards the wall: the run fails, keeping what it computed
    r = mr.examples.mr_rotor()
    for b in r.bearings:
        b.current, b.permeability = 1.0, 4e-7 * np.pi
    assert not r.modal(84.0).stable
    w = 800 * 2 * np.pi / 60
    with pytest.raises(mr.SimulationError, match="contact|converge") as e:
        r.simulate(w, 2.0, 2 * np.pi / w / 256, nodes=[4])
    part = e.value.result
    assert 0 < part.time.values[-1] < 2.0
    assert np.all(np.isfinite(part.x.values))


def test_too_large_dt_is_refused():
    with pytest.raises(mr.ModelError, match="steps per revolution"):
        linear_rotor().simulate(500.0, 0.1, 0.01)


def test_zero_speed_equilibrium_on_journal_bearings_says_why():
    r = mr.examples.misaligned_rotor()
    with pytest.raises(mr.ConvergenceError, match="film at rest carries no load"):
        r.simulate(0.0, 0.01, 1e-4, initial="equilibrium")
    with pytest.raises(mr.ConvergenceError, match="film at rest carries no load"):
        r.static_equilibrium(0.0)


def test_fine_mesh_static_equilibrium_converges():
    """1000 elements: K q rounds at eps |K| |q|, far above the load per node."""
    shaft = mr.Shaft(element_lengths=[1e-3] * 1000, outer_diameters=0.05, material=STEEL)
    brg = dict(radius=0.025, length=0.02, clearance=1e-4, viscosity=0.05)
    r = mr.Rotor(
        shafts=[shaft],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=1000, **brg)],
        gravity=9.81,
    )
    eq = r.static_equilibrium(300.0)
    weight = 7800 * np.pi * 0.05**2 / 4 * 1.0 * 9.81
    b = mr.ShortBearing(node=0, **brg)
    fy = sum(b.force(eq.x.values[n], eq.y.values[n], 0, 0, 300.0)[1] for n in (0, 1000))
    assert fy == pytest.approx(weight, rel=1e-8)


def test_steady_points_settings_are_typed():
    r = mr.examples.misaligned_rotor()
    args = ([r.model_dump()], [300.0], [None])
    with pytest.raises(mr.ModelError, match="record_revs = 'x'"):
        mr._core.steady_points(*args, {"nodes": [0], "record_revs": "x"})
    with pytest.raises(mr.ModelError, match="unknown field `record_rev`"):
        mr._core.steady_points(*args, {"nodes": [0], "record_rev": 3})
    with pytest.raises(mr.ModelError, match=r"nodes\[0\] = 2.5"):
        mr._core.steady_points(*args, {"nodes": [2.5]})
    with pytest.raises(mr.ModelError, match="settings.nodes"):
        mr._core.steady_points(*args, {"nodes": [99]})
    # options that size loops or memory are bounded
    with pytest.raises(mr.ModelError, match="max_halvings"):
        mr._core.steady_points(*args, {"nodes": [0], "max_halvings": 4_000_000_000})
    with pytest.raises(mr.ModelError, match="threads"):
        mr._core.steady_points(*args, {"nodes": [0]}, 10**9)
    with pytest.raises(mr.ModelError, match="exceeds"):
        mr._core.steady_points(*args, {"nodes": [0], "transient_revs": 10**9})


def test_interrupt_returns_what_was_computed(monkeypatch):
    from mrrotor.analysis import simulate as sim

    def stopping_bar(progress, t0, t_end):
        calls = []

        def cb(t):
            calls.append(t)
            return len(calls) < 2  # stop at the second report, as Ctrl-C would

        return None, cb

    monkeypatch.setattr(sim, "_progress_bar", stopping_bar)
    ds = linear_rotor().simulate(200.0, 1.0, 1e-4, nodes=[4], progress=True)
    assert ds.attrs["interrupted"]
    assert 0 < ds.time.values[-1] < 1.0

"""Finite-element rotor against independent references: closed-form Timoshenko beam frequencies,
mesh convergence, matrix properties, mass and inertia recovered from M, gyroscopic splitting."""

import numpy as np
import pytest

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
PIN = 1e13  # N/m: pinned supports (the error this leaves is below 1e-7 relative here)


def kappa_solid(nu):
    return 6 * (1 + nu) / (7 + 6 * nu)


def timoshenko_pinned(n, L, d, mat):
    """Pinned-pinned Timoshenko beam: exact frequency (Hz) of mode n from the frequency equation
    rho^2 I/(k G) w^4 - (rho A + rho I a^2 (1 + E/(k G))) w^2 + E I a^4 = 0, a = n pi / L."""
    E, rho, G = mat.youngs_modulus, mat.density, mat.shear_modulus
    k = kappa_solid(mat.poisson_ratio)
    A, Ia = np.pi * d**2 / 4, np.pi * d**4 / 64
    a = n * np.pi / L
    c2 = rho**2 * Ia / (k * G)
    c1 = rho * A + rho * Ia * a**2 * (1 + E / (k * G))
    c0 = E * Ia * a**4
    w2 = (c1 - np.sqrt(c1**2 - 4 * c2 * c0)) / (2 * c2)
    return np.sqrt(w2) / (2 * np.pi)


def euler_pinned(n, L, d, mat):
    A, Ia = np.pi * d**2 / 4, np.pi * d**4 / 64
    return (n * np.pi / L) ** 2 * np.sqrt(mat.youngs_modulus * Ia / (mat.density * A)) / (2 * np.pi)


def pinned_shaft(n_el, L, d):
    shaft = mr.Shaft(element_lengths=[L / n_el] * n_el, outer_diameters=d, material=STEEL)
    return mr.Rotor(
        shafts=[shaft],
        bearings=[
            mr.LinearBearing(node=0, kxx=PIN, kyy=PIN),
            mr.LinearBearing(node=n_el, kxx=PIN, kyy=PIN),
        ],
    )


def distinct(freqs, rel=1e-6):
    out = []
    for f in freqs:
        if not out or abs(f - out[-1]) > rel * f:
            out.append(f)
    return np.array(out)


@pytest.mark.parametrize("L,d", [(1.0, 0.05), (0.25, 0.05)])
def test_pinned_pinned_timoshenko_40_elements(L, d):
    modes = pinned_shaft(40, L, d).modal(0.0)
    f = distinct(modes.frequency_hz)[:4]
    ref = np.array([timoshenko_pinned(n, L, d, STEEL) for n in (1, 2, 3, 4)])
    np.testing.assert_allclose(f, ref, rtol=2e-3)
    if L / d > 10:  # slender: well inside the requirement
        np.testing.assert_allclose(f, ref, rtol=3e-4)
    # the stubby shaft differs clearly from Euler-Bernoulli: shear and rotary inertia matter
    if L / d < 10:
        eb = euler_pinned(4, L, d, STEEL)
        assert f[3] < 0.8 * eb


def test_every_bending_mode_twice_at_rest():
    f = pinned_shaft(20, 1.0, 0.05).modal(0.0).frequency_hz
    np.testing.assert_allclose(f[0:8:2], f[1:8:2], rtol=1e-9)


def test_mesh_convergence():
    ref = timoshenko_pinned(2, 1.0, 0.05, STEEL)
    errs = [
        abs(distinct(pinned_shaft(n, 1.0, 0.05).modal(0.0).frequency_hz)[1] - ref) / ref
        for n in (4, 8, 16)
    ]
    assert errs[0] > errs[1] > errs[2]
    # the shear strain is constant over a Timoshenko element: the error falls at least as h^2
    assert errs[0] / errs[1] > 3.5 and errs[1] / errs[2] > 3.5


def test_matrix_properties_and_mass(steel):
    s1 = mr.Shaft(
        element_lengths=[0.1, 0.2, 0.15],
        outer_diameters=[0.05, 0.06, 0.05],
        inner_diameters=[0.0, 0.02, 0.0],
        material=steel,
    )
    s2 = mr.Shaft(element_lengths=[0.2, 0.1], outer_diameters=0.04, material=steel)
    disk = mr.Disk(node=5, mass=7.0, polar_inertia=0.03, diametral_inertia=0.02)
    cpl = mr.RigidCoupling(mass=1.5, polar_inertia=2e-3, diametral_inertia=1e-3)
    r = mr.Rotor(shafts=[s1, s2], couplings=[cpl], disks=[disk])
    m = r.matrices()
    M, K, G = m["M"], m["K"], m["G"]
    assert M.shape == (r.n_dof, r.n_dof) == (24, 24)
    np.testing.assert_allclose(M, M.T, atol=1e-14 * np.abs(M).max())
    np.testing.assert_allclose(K, K.T, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(G, -G.T, atol=1e-14 * np.abs(G).max())
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # total mass from a rigid translation
    area = (
        np.pi
        / 4
        * (np.array([0.05, 0.06, 0.05, 0.04, 0.04]) ** 2 - np.array([0, 0.02, 0, 0, 0]) ** 2)
    )
    lengths = np.array([0.1, 0.2, 0.15, 0.2, 0.1])
    total = steel.density * area @ lengths + 7.0 + 1.5
    for d in ("x", "y"):
        t = np.zeros(r.n_dof)
        t[[r.dof(n, d) for n in range(r.n_nodes)]] = 1.0
        assert t @ M @ t == pytest.approx(total, rel=1e-12)
        assert np.abs(K @ t).max() < 1e-6 * np.abs(K).max()
    assert np.abs(m["W"]).max() == 0.0  # no gravity given


def test_gravity_load_is_weight(steel):
    r = mr.Rotor(
        shafts=[mr.Shaft(element_lengths=[0.2] * 5, outer_diameters=0.03, material=steel)],
        disks=[mr.Disk(node=2, mass=3.0)],
        gravity=9.81,
    )
    W = r.matrices()["W"]
    wy = W[[r.dof(n, "y") for n in range(r.n_nodes)]]
    mass = steel.density * np.pi / 4 * 0.03**2 * 1.0 + 3.0
    assert wy.sum() == pytest.approx(-9.81 * mass, rel=1e-12)
    assert np.abs(W[[r.dof(n, "x") for n in range(r.n_nodes)]]).max() == 0.0


def test_rigid_rotation_is_free_and_recovers_inertia(steel):
    L = 0.8
    r = mr.Rotor(
        shafts=[mr.Shaft(element_lengths=[L / 8] * 8, outer_diameters=0.04, material=steel)]
    )
    m = r.matrices()
    z = r.node_positions - L / 2
    t = np.zeros(r.n_dof)  # rigid rotation theta about y through the centre: x = z, ry = 1
    for n in range(r.n_nodes):
        t[r.dof(n, "x")] = z[n]
        t[r.dof(n, "ry")] = 1.0
    assert np.abs(m["K"] @ t).max() < 1e-6 * np.abs(m["K"]).max() * 1e-3
    # diametral inertia of a cylinder about its centre: m (L^2/12 + r^2/4)
    mass = steel.density * np.pi / 4 * 0.04**2 * L
    ref = mass * (L**2 / 12 + 0.02**2 / 4)
    assert t @ m["M"] @ t == pytest.approx(ref, rel=1e-10)


def test_coupling_tie_is_exact(steel):
    one = mr.Rotor(
        shafts=[mr.Shaft(element_lengths=[0.1] * 6, outer_diameters=0.03, material=steel)]
    )
    s = mr.Shaft(element_lengths=[0.1] * 3, outer_diameters=0.03, material=steel)
    two = mr.Rotor(shafts=[s, s], couplings=[mr.RigidCoupling()])
    a, b = one.matrices(), two.matrices()
    for k in ("M", "K", "G"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-13, atol=1e-13 * np.abs(a[k]).max())


def test_gyroscopic_split_forward_backward():
    r = mr.examples.overhung_rotor()
    m0 = r.modal(0.0)
    m1 = r.modal(1000.0)
    # the first pair splits: backward below, forward above the at-rest frequency
    f0 = m0.frequency_hz[0]
    bw = [m for m in m1 if m.whirl == "backward"]
    fw = [m for m in m1 if m.whirl == "forward"]
    assert bw and fw
    assert bw[0].frequency_hz < f0 < fw[0].frequency_hz
    assert fw[0].frequency_hz / bw[0].frequency_hz > 1.05


def test_rigid_disk_on_springs_closed_form():
    """A nearly rigid, nearly massless shaft carrying a disk at its centre on isotropic springs:
    translation w = sqrt(2 k / m), conical modes Id w^2 -/+ Ip W w - k_theta = 0 (Friswell et al.
    2010, sec. 3.5); the shaft's own mass and flexibility shift them by ~1e-4."""
    stiff = mr.Material(density=1.0, youngs_modulus=1e14, poisson_ratio=0.3)
    a = 0.2  # bearing offset from the disk, m
    shaft = mr.Shaft(element_lengths=[a, a], outer_diameters=0.05, material=stiff)
    k, m, Ip, Id = 1e6, 10.0, 0.4, 0.25
    r = mr.Rotor(
        shafts=[shaft],
        disks=[mr.Disk(node=1, mass=m, polar_inertia=Ip, diametral_inertia=Id)],
        bearings=[mr.LinearBearing(node=0, kxx=k, kyy=k), mr.LinearBearing(node=2, kxx=k, kyy=k)],
    )
    W = 300.0
    kt = 2 * k * a**2
    root = np.sqrt((Ip * W) ** 2 + 4 * Id * kt)
    wf, wb = (Ip * W + root) / (2 * Id), (-Ip * W + root) / (2 * Id)
    wt = np.sqrt(2 * k / m)
    modes = r.modal(W)[:4]
    np.testing.assert_allclose(modes.frequency, np.sort([wb, wt, wt, wf]), rtol=2e-3)
    by_whirl = {m_.whirl: m_.frequency for m_ in modes if abs(m_.frequency - wt) > 1e-2 * wt}
    assert by_whirl["forward"] == pytest.approx(wf, rel=2e-3)
    assert by_whirl["backward"] == pytest.approx(wb, rel=2e-3)


# ROSS 3.1 (Timoshenko shaft elements with shear, rotary inertia and gyroscopics), run once on
# the rotor below: damped frequencies (Hz), log decrements and whirl of the first seven modes
# (ROSS's axial mode at 391.727 Hz, a DOF mrrotor does not model, left out).
ROSS = {
    0.0: (
        [94.59476, 104.4715, 205.2069, 238.32, 533.0884, 553.6578, 921.7764],
        [0.051025, 0.039944, 0.12481, 0.12114, 0.058519, 0.070238, 0.091912],
        ["forward", "backward", "forward", "backward", "forward", "backward", "forward"],
    ),
    500.0: (
        [94.5776, 104.4518, 195.8326, 249.1476, 495.9187, 592.2746, 920.2334],
        [0.055145, 0.035886, 0.2063, 0.054803, 0.076264, 0.049798, 0.12502],
        ["mixed", "mixed", "mixed", "forward", "backward", "forward", "mixed"],
    ),
    1500.0: (
        [94.42183, 104.2704, 164.6199, 291.5283, 413.7883, 681.6458, 910.6417],
        [0.064298, 0.02756, 0.23062, 0.050723, 0.063715, 0.070875, 0.17483],
        ["mixed", "mixed", "mixed", "forward", "backward", "forward", "mixed"],
    ),
}


@pytest.mark.parametrize("speed", sorted(ROSS))
def test_stepped_rotor_matches_ross(speed):
    mat = mr.Material(density=7810.0, youngs_modulus=211e9, poisson_ratio=0.3)
    shaft = mr.Shaft(
        element_lengths=[0.05] * 12,
        outer_diameters=[0.05] * 4 + [0.08] * 4 + [0.05] * 4,
        material=mat,
    )
    r = mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(node=6, mass=32.6, diametral_inertia=0.178, polar_inertia=0.329),
            mr.Disk(node=10, mass=10.0, diametral_inertia=0.05, polar_inertia=0.09),
        ],
        bearings=[
            mr.LinearBearing(node=1, kxx=1e7, kyy=2e7, kxy=1e6, kyx=-1e6, cxx=500, cyy=800),
            mr.LinearBearing(node=11, kxx=1.5e7, kyy=1.5e7, cxx=300, cyy=300),
        ],
    )
    f, ld, wh = ROSS[speed]
    m = r.modal(speed)[:7]
    np.testing.assert_allclose(m.frequency_hz, f, rtol=2e-6)
    np.testing.assert_allclose(m.log_dec, ld, rtol=2e-4)
    assert list(m.whirl) == wh


def test_modal_result_access_styles():
    m = mr.examples.overhung_rotor().modal(100.0)
    f = m.frequency_hz
    np.testing.assert_array_equal(f, m["frequency_hz"])
    np.testing.assert_array_equal(f, m.frequency_hz.values)
    np.testing.assert_array_equal(f, [mode.frequency_hz for mode in m])
    assert m[0]["whirl"] == m[0].whirl == m.whirl[0]
    assert np.all(np.diff(f) >= 0)
    ds = m.to_dataset()
    np.testing.assert_array_equal(ds.frequency_hz.values, f)

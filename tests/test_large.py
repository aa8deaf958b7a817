"""Large models: sparse matrices, sparse shift-invert modal analysis against the dense
eigenproblem, and band-path time integration against the dense path."""

import numpy as np
import pytest
import scipy.sparse as sp
from numerics import modal_rtols, mode_shape_tol, state_matrix

import mrrotor as mr
from mrrotor import linear

STEEL = mr.Material(density=7800.0, youngs_modulus=2.067e11, poisson_ratio=0.3)


def uniform_shaft(n_el, journal=False, length=1.2, d=0.04):
    """A uniform shaft on four bearings (ends and thirds): linear, or short journal bearings."""
    shaft = mr.Shaft(element_lengths=[length / n_el] * n_el, outer_diameters=d, material=STEEL)
    nodes = [0, n_el // 3, 2 * n_el // 3, n_el]
    if journal:
        bearings = [
            mr.ShortBearing(node=k, radius=0.02, length=0.02, clearance=1e-4, viscosity=0.02)
            for k in nodes
        ]
    else:
        bearings = [
            mr.LinearBearing(node=k, kxx=2e7, kyy=3e7, kxy=1e6, cxx=800.0, cyy=1000.0)
            for k in nodes
        ]
    disks = [mr.Disk(node=n_el // 2, mass=5.0, polar_inertia=0.05, diametral_inertia=0.03)]
    # light stiffness-proportional damping: the overdamped motions stay far (-1 / beta) from
    # the lowest modes
    return mr.Rotor(shafts=[shaft], disks=disks, bearings=bearings, damping_beta=1e-5)


def test_sparse_matrices_equal_the_dense_ones():
    r = uniform_shaft(30)
    dense, sparse = r.matrices(sparse=False), r.matrices(sparse=True)
    for k in "MCGK":
        assert sp.issparse(sparse[k])
        np.testing.assert_array_equal(sparse[k].toarray(), dense[k])
    np.testing.assert_array_equal(sparse["W"], dense["W"])
    assert not sp.issparse(r.matrices()["M"])  # small: dense by default


@pytest.mark.parametrize("journal", [False, True])
def test_sparse_modes_equal_the_dense_modes(journal):
    r = uniform_shaft(60, journal)  # 244 DOFs: both methods can do it
    w = 400.0
    d = linear.modal(r, w, method="dense", n_modes=10)
    s = linear.modal(r, w, method="sparse", n_modes=10)
    assert len(d.modes) == len(s.modes) == 10
    # two solvers (ARPACK on the shift-inverted pencil, LAPACK's geev), each within LAPACK's
    # bound for this problem: 1e-11 to 4e-7 relative here (the journal's film modes next to stiff
    # shaft modes), where one machine's OpenBLAS gives 2e-12 and 7e-11
    A = state_matrix(linear.linearized_matrices(r, w), w)
    rtol = modal_rtols(A, [m.eigenvalue for m in d.modes])["frequency"]
    for a, b, tol in zip(d.modes, s.modes, rtol, strict=True):
        assert abs(a.eigenvalue - b.eigenvalue) <= 2 * tol * abs(a.eigenvalue)
        assert a.whirl == b.whirl
        # the same shape up to the phase reference (both scaled to a real largest component)
        atol = 2 * mode_shape_tol(A, a.eigenvalue)
        assert np.allclose(np.abs(a.shape), np.abs(b.shape), rtol=0, atol=atol)


def test_large_model_equilibrium_and_modes():
    r = uniform_shaft(2000, journal=True)
    assert r.n_dof == 8004
    assert sp.issparse(r.matrices()["K"])
    eq = r.static_equilibrium(500.0)
    assert np.all(eq.eccentricity_ratio.values < 0.9)
    m = r.modal(500.0, n_modes=10)
    assert len(m.modes) == 10
    f = [mode.frequency_hz for mode in m.modes]
    assert f == sorted(f) and f[0] > 0
    with pytest.raises(ValueError, match="n_modes"):
        r.modal(500.0, n_modes=0)
    with pytest.raises(ValueError, match="method"):
        r.modal(500.0, method="lanczos")

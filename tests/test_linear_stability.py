"""The equilibrium's eigenvalues from the core (balanced QR iteration) against LAPACK's dgeev
(scipy, which balances too) on the first-order matrix that mrrotor.linear assembles
independently, on the built-in rotors and on bearings sitting on support masses."""

import warnings

import numpy as np
import pytest
import scipy.linalg
from numerics import eigen_bounds
from rotors import on_supports

import mrrotor as mr
from mrrotor.linear import linearized_matrices


def _first_order(rotor, w):
    mats = linearized_matrices(rotor, w)
    M, K, D = mats["M"], mats["K"], mats["C"] + w * mats["G"]
    n = M.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, D)
    return A


def _unforced(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = getattr(mr.examples, name)()
    for c in r.couplings:
        c.radial_offset = c.angular_offset = 0.0
    for d in r.disks:
        d.unbalance = 0.0
    return r


def _check(r, w, vtol=1e-7):
    ls = r.linear_stability(w)
    A = _first_order(r, w)
    want = scipy.linalg.eig(A, right=False)
    # every LAPACK eigenvalue among the core's and back: two backward-stable solvers (faer's and
    # LAPACK's), each within LAPACK's bound for that eigenvalue (up to 3e-9 of its modulus on
    # the built-in rotors, 3e-7 with the housing modes), where one machine gives 7e-12
    lam, bound, _ = eigen_bounds(A)
    for a, b in ((want, ls.eigenvalues), (ls.eigenvalues, want)):
        for z in a:
            e = bound[int(np.argmin(np.abs(lam - z)))]
            assert np.min(np.abs(b - z)) <= 2 * e, (z, np.min(np.abs(b - z)), e)
    # by decreasing real part; unit eigenvectors with A v = lambda v to |lambda| (not |A|)
    assert np.all(np.diff(ls.eigenvalues.real) <= 0)
    V = ls.eigenvectors
    np.testing.assert_allclose(np.linalg.norm(V, axis=0), 1.0, rtol=1e-12)
    res = np.linalg.norm(A @ V - V * ls.eigenvalues, axis=0) / np.abs(ls.eigenvalues)
    assert res.max() < vtol, res.max()
    return ls, want


@pytest.mark.parametrize("name, w", [("misaligned_rotor", 400.0), ("overhung_rotor", 400.0)])
def test_eigenvalues_of_the_built_in_rotors_against_lapack(name, w):
    ls, want = _check(_unforced(name), w)
    # the stability verdict is LAPACK's (the unbalanced iteration put structural modes of the
    # overhung rotor at 5e5 rad/s into the right half-plane)
    assert ls.stable == bool(np.all(want.real < 0))


def test_eigenvalues_with_bearings_on_support_masses_against_lapack():
    r = on_supports(unbalance=0.0)
    # the two assemblies of A agree to rounding, but the housing modes make the least damped
    # pair ill-conditioned: its vector's residual in the other A is 1e-4 of |lambda|
    ls, _ = _check(r, 300.0, vtol=1e-3)
    # the housings move: the support DOFs take part in the least damped mode
    v = ls.eigenvectors[:, 0]
    assert abs(v[r.support_dof(0, "x")]) > 1e-3 * np.abs(v[: r.n_dof]).max()


@pytest.mark.parametrize(
    "name, speed", [("flagship", 400.0), ("stiff_shaft", 814.0), ("light_journals", 600.0)]
)
def test_modal_and_linear_stability_are_one_eigen_path(name, speed):
    # the same linearization and the same eigen solver: every mode of modal is an eigenvalue
    # of linear_stability to 1e-8 (here they are the same numbers), on a flexible rotor, a
    # stiff light shaft (modes from 1e2 to 1e9 1/s) and light journals
    import continuation_cases as cc

    rotor = {
        "flagship": cc.flagship,
        "stiff_shaft": lambda: cc.stiff_shaft_rotor(2e16, 1e-3),
        "light_journals": cc.light_journal_rotor,
    }[name]()
    ls = rotor.linear_stability(speed)
    modes = rotor.modal(speed)
    lam = ls.eigenvalues[ls.resolved]
    assert len(modes) > 0
    for m in modes:
        z = m.eigenvalue
        assert np.min(np.abs(lam - z)) <= 1e-8 * abs(z), (z, lam[np.argmin(np.abs(lam - z))])

"""Tolerances from the numerics: what LAPACK guarantees for the problem at hand, not the bits one
machine's BLAS happens to produce (a different OpenBLAS build or kernel, or another thread count,
rounds differently).

LAPACK's error bounds (LAPACK Users' Guide, 3rd ed., sec. 4.7-4.8): an eigenvalue from a
backward-stable solver is off by about eps ||A|| / s_i, with s_i = |y_i^H x_i| the cosine between
its unit left and right eigenvectors (its condition number is 1 / s_i); a unit eigenvector by
about eps ||A|| / gap_i, gap_i the distance to the nearest other eigenvalue; a linear solve
relatively by about eps cond(A). The bounds carry a modest factor p(n) for the dimension, taken
here as ``SAFETY`` = 10 (the Users' Guide's bounds are asymptotic, not rigorous upper bounds;
their constants are far below n on these small systems).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

EPS = np.finfo(float).eps
SAFETY = 10.0


def state_matrix(mats: dict, speed: float) -> np.ndarray:
    """The first-order matrix of ``M q'' + (C + speed G) q' + K q = 0`` that
    :func:`mrrotor.linear.modal` hands to LAPACK (before LAPACK's own balancing)."""
    M, K = np.asarray(mats["M"]), np.asarray(mats["K"])
    D = np.asarray(mats["C"]) + speed * np.asarray(mats["G"])
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])


def eigen_bounds(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eigenvalues, their absolute error bounds, the error bounds of their unit
    eigenvectors) of ``A`` from LAPACK's backward error, eps ||B||_F with ``SAFETY``, for the
    matrix B that ``geev`` works on: A balanced (permuted and scaled, as ``geev`` does)."""
    B, _ = scipy.linalg.matrix_balance(A)
    lam, yl, xr = scipy.linalg.eig(B, left=True, right=True)
    norm = np.linalg.norm(B, "fro")
    s = np.abs(np.sum(yl.conj() * xr, axis=0)) / (
        np.linalg.norm(yl, axis=0) * np.linalg.norm(xr, axis=0)
    )
    d = np.abs(lam[:, None] - lam[None, :])
    np.fill_diagonal(d, np.inf)
    gap = d.min(axis=1)
    err_value = SAFETY * EPS * norm / s
    err_vector = SAFETY * EPS * norm / gap
    return lam, err_value, err_vector


def eigenvalue_rtol(A: np.ndarray, values) -> float:
    """The largest relative error bound of the eigenvalues of ``A`` nearest ``values``."""
    lam, err, _ = eigen_bounds(A)
    out = 0.0
    for v in np.atleast_1d(values):
        k = int(np.argmin(np.abs(lam - v)))
        out = max(out, float(err[k] / abs(lam[k])))
    return out


def eigenvector_tol(A: np.ndarray, values) -> float:
    """The largest error bound (relative to the vector's norm) of the eigenvectors of ``A``
    whose eigenvalues are nearest ``values``."""
    lam, _, err = eigen_bounds(A)
    return max(float(err[int(np.argmin(np.abs(lam - v)))]) for v in np.atleast_1d(values))


def solve_rtol(P: np.ndarray) -> float:
    """Relative (normwise) error bound of ``solve(P, b)``: eps cond(P), with ``SAFETY``."""
    return SAFETY * EPS * float(np.linalg.cond(P))


def mode_shape_tol(A: np.ndarray, value: complex) -> float:
    """Error bound of the displacement part (the first half of the state) of the eigenvector of
    ``A`` nearest ``value``, relative to that part's norm: what a mode shape normalized by its
    largest translation may be off by.

    LAPACK's ``geev`` balances ``A`` first (``B = T^-1 A T``, T diagonal) and finds a unit
    eigenvector v of B within eps ||B|| / gap; back in A's units the displacement part is
    T_d v_d, whose error is at most max |T_d| times that of v, relative to ||T_d v_d||."""
    B, T = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    scale = T[0]
    lam, xr = scipy.linalg.eig(B)
    k = int(np.argmin(np.abs(lam - value)))
    gap = float(np.min(np.abs(np.delete(lam, k) - lam[k])))
    v = xr[:, k] / np.linalg.norm(xr[:, k])
    n = A.shape[0] // 2
    amplification = float(np.max(scale[:n]) / np.linalg.norm(scale[:n] * v[:n]))
    return SAFETY * EPS * float(np.linalg.norm(B, "fro")) / gap * amplification


def modal_rtols(A: np.ndarray, eigenvalues) -> dict[str, np.ndarray]:
    """Relative error bounds of the damped frequency (Im lambda), the damping ratio
    (-Re lambda / |lambda|) and the log decrement (-2 pi Re lambda / Im lambda) of each of
    ``eigenvalues`` (modes of the state matrix ``A``), from the absolute bound e of each
    eigenvalue: e / |Im|, e / |Re| + e / |lambda| and e / |Re| + e / |Im|. A lightly damped
    mode has a small Re lambda: its damping is known to fewer digits than its frequency."""
    lam, err, _ = eigen_bounds(A)
    z = np.atleast_1d(np.asarray(eigenvalues, dtype=complex))
    e = np.array([err[int(np.argmin(np.abs(lam - v)))] for v in z])
    re, im, mod = np.abs(z.real), np.abs(z.imag), np.abs(z)
    return {
        "frequency": e / im,
        "damping_ratio": e / re + e / mod,
        "log_dec": e / re + e / im,
    }


def agree(a, b, rtol, what: str = "") -> None:
    """|a - b| <= rtol |b| elementwise (rtol an array or a number), with a readable failure."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    bad = np.abs(a - b) > np.asarray(rtol) * np.abs(b)
    tol = np.broadcast_to(rtol, a.shape)[bad]
    assert not np.any(bad), f"{what}: {a[bad]} against {b[bad]} (rtol {tol})"

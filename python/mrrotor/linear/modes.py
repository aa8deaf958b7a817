"""Damped modes at one speed: the state-space eigenproblem (dense, or sparse shift-invert),
the :class:`Mode` and :class:`ModalResult` they come in, and the modal assurance criterion."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from .. import _core
from ..errors import ConvergenceError
from ..provenance import provenance
from .control import MAX_PADE_ORDER, closed_loop
from .matrices import _magnetic, linearized_matrices
from .speeds import MAX_MODES, _scalar, _speed_array

DENSE_MODAL_MAX_DOF = 400
"""Above this many DOFs :func:`modal` uses sparse shift-invert eigenvalues by default (the dense
state-space eigenproblem of 2n unknowns costs O(n^3): about a second at 400 DOFs)."""


OVERDAMPED = 0.999  # damping ratio from which a complex pair counts as an overdamped motion


class _Column(np.ndarray):
    """A numpy array that also answers ``.values`` (as an xarray variable would)."""

    @property
    def values(self) -> np.ndarray:
        return self.view(np.ndarray)


@dataclass(frozen=True)
class Mode:
    """One damped mode (a complex-conjugate eigenvalue pair)."""

    eigenvalue: complex
    """lambda, 1/s (the one with Im > 0)"""
    frequency_hz: float
    """damped natural frequency Im(lambda) / 2 pi, Hz"""
    damping_ratio: float
    """-Re(lambda) / |lambda|"""
    log_dec: float
    """logarithmic decrement -2 pi Re(lambda) / Im(lambda)"""
    whirl: str
    """"forward", "backward" or "mixed" (nodes disagree, or a planar orbit)"""
    shape: np.ndarray = field(repr=False)
    """complex translational shape, (n_nodes, 2): x, y per node, scaled so that the largest
    component is 1 (real): the motion is Re(shape e^{lambda t})"""
    rotation: np.ndarray | None = field(default=None, repr=False)
    """complex rotations (n_nodes, 2): rx, ry per node (rad per unit of the shape's scale)"""

    @property
    def frequency(self) -> float:
        """Damped natural frequency, rad/s."""
        return self.eigenvalue.imag

    def __getitem__(self, name: str):
        """Fields by name too: ``mode["frequency_hz"]``."""
        if name in ("frequency",) or name in self.__dataclass_fields__:
            return getattr(self, name)
        raise KeyError(name)


class ModalResult(Sequence):
    """The modes sorted by frequency: a sequence of :class:`Mode` whose fields are also
    available as arrays (``result.frequency_hz``, ``result["damping_ratio"]``)."""

    def __init__(self, modes: list[Mode], speed: float, eigenvalues=None, attrs=None):
        self.modes = modes
        self.speed = speed
        self.eigenvalues = np.asarray([] if eigenvalues is None else eigenvalues)
        """every eigenvalue of the state-space system, 1/s (real ones included)"""
        self.attrs: dict = dict(attrs or {})
        """how the result was made (:func:`mrrotor.provenance.provenance`)"""

    @property
    def max_growth_rate(self) -> float:
        """Largest real part of all eigenvalues, 1/s: > 0 means unstable, including a
        divergence (a real positive eigenvalue, e.g. from a magnetic pull stronger than the
        film and the shaft), which has no mode of vibration."""
        return float(np.max(self.eigenvalues.real)) if self.eigenvalues.size else -np.inf

    @property
    def stable(self) -> bool:
        return self.max_growth_rate < 0

    def __getitem__(self, i):
        if isinstance(i, str):
            return self._array(i)
        if isinstance(i, slice):
            return ModalResult(self.modes[i], self.speed, self.eigenvalues, self.attrs)
        return self.modes[i]

    def __len__(self) -> int:
        return len(self.modes)

    def _array(self, name: str) -> np.ndarray:
        return np.array([getattr(m, name) for m in self.modes]).view(_Column)

    def __getattr__(self, name: str):
        if name in Mode.__dataclass_fields__ or name == "frequency":
            return self._array(name)
        raise AttributeError(name)

    def to_dataset(self) -> xr.Dataset:
        return xr.Dataset(
            {
                "frequency_hz": ("mode", self._array("frequency_hz")),
                "damping_ratio": ("mode", self._array("damping_ratio")),
                "log_dec": ("mode", self._array("log_dec")),
                "whirl": ("mode", self._array("whirl")),
            },
            coords={"mode": np.arange(len(self))},
            attrs={"speed": self.speed, **self.attrs},
        )

    def __repr__(self) -> str:
        rows = [f"ModalResult at {self.speed:g} rad/s, {len(self)} modes"]
        for i, m in enumerate(self.modes[:12]):
            rows.append(
                f"  {i:3d} {m.frequency_hz:12.4f} Hz  zeta={m.damping_ratio: .4e}  {m.whirl}"
            )
        return "\n".join(rows)


def _whirl(shape: np.ndarray, rel: float = 1e-2, planar_tol: float = 1e-6) -> str:
    """Whirl direction from the translational orbits x = Re(ux e^{i w t}), y = Re(uy e^{i w t}).

    The orbit splits into a forward circle of radius |ux + i uy| / 2 and a backward one of radius
    |ux - i uy| / 2; every node with an amplitude above ``rel`` of the largest votes.
    """
    fwd = np.abs(shape[:, 0] + 1j * shape[:, 1])
    bwd = np.abs(shape[:, 0] - 1j * shape[:, 1])
    amp = fwd + bwd
    sel = amp > rel * amp.max()
    d = (fwd - bwd)[sel] / amp[sel]
    if np.all(d > planar_tol):
        return "forward"
    if np.all(d < -planar_tol):
        return "backward"
    return "mixed"


def _dense_eigen(mats: dict, speed: float):
    """All eigenvalues and the displacement rows of the eigenvectors of the state-space
    system (dense): the inverted pencil of ``lambda^2 M + lambda D + K`` polished by Newton,
    the eigen solver of :func:`mrrotor.linear_stability` and continuation (no ``M^-1``: a stiff,
    light shaft costs the bearing modes no accuracy). Infinite eigenvalues (massless DOFs) are
    left out."""
    M, K = (np.ascontiguousarray(mats[k], dtype=float) for k in ("M", "K"))
    D = np.ascontiguousarray(mats["C"] + speed * mats["G"], dtype=float)
    n = M.shape[0]
    sp = _core.pencil_eigen(M, D, K)
    return sp.eig_re + 1j * sp.eig_im, (sp.vectors_re + 1j * sp.vectors_im)[:n]


def _sparse_eigen(mats: dict, speed: float, n_modes: int):
    """The lowest modes of the state-space pencil A x = lambda B x, A = [[0, I], [-K, -D]],
    B = diag(I, M), by ARPACK in shift-invert mode on the sparse LU of A - sigma B.

    The shift is sigma = i w_c, w_c the middle of the band of the lowest ``n_modes`` undamped
    frequencies (from the symmetric problem K_s v = w^2 M v, shift-inverted at 0), so that the
    iteration looks for the eigenvalues nearest that band: one of each conjugate pair, and away
    from the real eigenvalues of overdamped motions (stiffness-proportional damping beta puts
    many of them near -1/beta, a cluster that stalls an iteration shifted at 0)."""
    import scipy.sparse.linalg as spla

    M, K = mats["M"].tocsc(), mats["K"].tocsc()
    D = (mats["C"] + speed * mats["G"]).tocsc()
    n = M.shape[0]
    ks = ((K + K.T) * 0.5).tocsc()
    m_u = min(n_modes + 4, n - 2)
    try:
        w2 = spla.eigsh(ks, k=m_u, M=M, sigma=0.0, which="LM", return_eigenvectors=False)
    except RuntimeError:  # K singular (a free rotor): shift slightly below zero
        w2 = spla.eigsh(ks, k=m_u, M=M, sigma=-1.0, which="LM", return_eigenvectors=False)
    w = np.sqrt(np.clip(np.sort(w2.real), 0.0, None))
    wc = 0.5 * (w[0] + w[-1]) if w[-1] > 0 else 1.0
    sigma = 1j * wc
    # (A - sigma B) [x; v] = B [a; b] reduces to the n x n quadratic pencil
    # P(sigma) x = -(M b + (D + sigma M) a), v = a + sigma x, P = K + sigma D + sigma^2 M: one
    # banded complex factorization of size n (the 2n block matrix fills in far more).
    lu = spla.splu((K + sigma * D + sigma**2 * M).astype(complex).tocsc())
    Ds = (D + sigma * M).astype(complex).tocsr()
    Mr = M.tocsr()

    def solve(z):
        a, b = z[:n], z[n:]
        x = lu.solve(-(Mr @ b) - Ds @ a)
        return np.concatenate([x, a + sigma * x])

    op = spla.LinearOperator((2 * n, 2 * n), matvec=solve, dtype=complex)
    k = min(n_modes + 6, 2 * n - 2)
    for ncv in (max(2 * k + 1, 40), 120):
        try:
            nu, vec = spla.eigs(op, k=k, which="LM", ncv=min(2 * n - 1, ncv))
            break
        except spla.ArpackNoConvergence as e:
            err = e
    else:
        reason = (
            f"sparse eigenvalues: {err}; heavily damped modes next to the overdamped motions "
            "of stiffness-proportional damping (real eigenvalues near -1/damping_beta) slow the "
            "iteration: ask for fewer modes or use method='dense'"
        )
        raise ConvergenceError(reason, solver="eigen", reason=reason)
    lam = sigma + 1.0 / nu
    return lam, vec[:n]


def modal(
    rotor,
    speed: float = 0.0,
    *,
    linearize: bool = True,
    n_modes: int | None = None,
    method: str = "auto",
    rpm: bool = False,
    pade_order: int = 2,
) -> ModalResult:
    """Damped eigenvalues of the state-space system with the gyroscopic term at ``speed`` (rad/s,
    or rpm with ``rpm=True``).

    Nonlinear bearings enter with their linearized coefficients about
    ``static_equilibrium(speed)``. Returns one :class:`Mode` per complex-conjugate pair, sorted
    by damped frequency (overdamped motions, real eigenvalues or pairs with a damping ratio of
    0.999 or more, are left out).

    ``method``: "dense" (all eigenvalues), "sparse" (the ``n_modes`` eigenvalues nearest zero,
    i.e. the lowest modes, by sparse shift-invert iterations: for large models) or "auto"
    (sparse above :data:`DENSE_MODAL_MAX_DOF` DOFs). ``n_modes`` (default 10 for the sparse
    method, all for the dense one) keeps the lowest modes.

    A rotor on magnetic bearings is solved with every loop closed
    (:func:`mrrotor.linear.control.closed_loop`, dense, whatever ``linearize``): the
    eigenvalues include the controller's states (``eigenvalues``, ``max_growth_rate``), and a
    sampling period or delay enters as its Pade approximant of order ``pade_order``.
    """
    bounds.choice("method", method, ("auto", "dense", "sparse"))
    if n_modes is not None:
        n_modes = bounds.whole("n_modes", n_modes, 1, MAX_MODES)
    linearize = bounds.flag("linearize", linearize)
    if bounds.flag("rpm", rpm):
        speed = float(_speed_array(_scalar("speed", speed), True, "speed")[0])
    speed = bounds.speed("speed", speed)
    sparse = method == "sparse" or (method == "auto" and rotor.n_dof > DENSE_MODAL_MAX_DOF)
    pade_order = bounds.whole("pade_order", pade_order, 0, MAX_PADE_ORDER)
    closed = bool(_magnetic(rotor))
    if closed:
        if method == "sparse":
            raise bounds.bad(
                "method",
                method,
                "a rotor on magnetic bearings is solved dense (the closed loop with its "
                "controller states): use method='dense' or 'auto'",
            )
        sparse = False
        lam, vec = closed_loop(rotor, speed, pade_order).eigen()
    elif sparse:
        mats = linearized_matrices(rotor, speed, sparse=True) if linearize else rotor.matrices(True)
        lam, vec = _sparse_eigen(mats, speed, n_modes or 10)
    else:
        mats = linearized_matrices(rotor, speed) if linearize else rotor.matrices(False)
        lam, vec = _dense_eigen(mats, speed)
    all_lam = lam.copy()
    scale = np.max(np.abs(lam)) if lam.size else 1.0
    # one of each conjugate pair; overdamped motions (real eigenvalues, which the gyroscopic
    # coupling of two of them turns into a pair with zeta ~ 1) are not modes of vibration
    keep = (lam.imag > 1e-9 * scale) & (-lam.real < OVERDAMPED * np.abs(lam))
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(lam.imag)
    nd = np.array(rotor._node_dof())
    modes = []
    for k in order:
        lk = lam[k]
        shape = np.stack([vec[nd, k], vec[nd + 1, k]], axis=1)
        rot = np.stack([vec[nd + 2, k], vec[nd + 3, k]], axis=1)
        big = shape.flat[np.argmax(np.abs(shape))]
        if big != 0:  # the largest translation real and 1: a phase reference for display
            shape, rot = shape / big, rot / big
        modes.append(
            Mode(
                eigenvalue=complex(lk),
                frequency_hz=float(lk.imag / (2 * np.pi)),
                damping_ratio=float(-lk.real / abs(lk)),
                log_dec=float(-2 * np.pi * lk.real / lk.imag),
                whirl=_whirl(shape),
                shape=shape,
                rotation=rot,
            )
        )
    if n_modes is not None:
        modes = modes[:n_modes]
    extra = {"pade_order": pade_order, "closed_loop": 1} if closed else {}
    how = provenance(rotor, method="sparse" if sparse else "dense", linearize=linearize, **extra)
    return ModalResult(modes, float(speed), all_lam, how)


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the complex shapes in the rows of ``a`` and ``b``:
    MAC_ij = |a_i^H b_j|^2 / ((a_i^H a_i)(b_j^H b_j)), in [0, 1] (Allemang 2003)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if not (a.shape[0] and b.shape[0]):  # no shapes on one side (no mode found)
        return np.zeros((a.shape[0], b.shape[0]))
    a = a.reshape(a.shape[0], -1)
    b = b.reshape(b.shape[0], -1)
    num = np.abs(a.conj() @ b.T) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=1), np.sum(np.abs(b) ** 2, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, 0.0)

"""Linear analyses: static equilibrium, linearization of nonlinear bearings, damped modes,
Campbell diagram and stability threshold."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize
import xarray as xr

from . import _core
from .analysis import bounds
from .errors import ConvergenceError, ModelError

COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
SPARSE_MATRICES_DOF = 2000
"""Above this many DOFs ``Rotor.matrices()`` returns scipy.sparse matrices by default."""
DENSE_MODAL_MAX_DOF = 400
"""Above this many DOFs :func:`modal` uses sparse shift-invert eigenvalues by default (the dense
state-space eigenproblem of 2n unknowns costs O(n^3): about a second at 400 DOFs)."""


def _sparse_matrices(core) -> dict:
    """M, C, G, K as scipy.sparse CSR matrices, and W."""
    import scipy.sparse as sp

    d = core.matrices_coo()
    n = int(d.n_dof)
    out = {}
    for k in "MCGK":
        v, r, c = getattr(d, k)
        out[k] = sp.csr_matrix((v, (r, c)), shape=(n, n))
    out["W"] = np.asarray(d.W)
    return out


def _dense_matrices(core) -> dict:
    """M, C, G, K (dense) and W as a dict."""
    d = core.matrices()
    return {"M": d.M, "C": d.C, "G": d.G, "K": d.K, "W": d.W}


OVERDAMPED = 0.999  # damping ratio from which a complex pair counts as an overdamped motion


def _equilibrium_state(rotor, speed: float, core=None):
    """Equilibrium DOF vector and the 8 linearized coefficients of each nonlinear bearing
    (``core``: the rotor's assembled core, if the caller has it already)."""
    core = core or rotor._core()
    if rotor.nonlinear_bearings:
        q, coeffs = core.static_equilibrium(float(speed))
        return np.asarray(q), np.asarray(coeffs).reshape(-1, 8)
    mats = _sparse_matrices(core)
    try:
        import scipy.sparse.linalg as spla

        q = spla.splu(mats["K"].tocsc()).solve(mats["W"])
        if not np.all(np.isfinite(q)):
            raise np.linalg.LinAlgError("singular")
    except (np.linalg.LinAlgError, RuntimeError) as e:
        reason = "the stiffness matrix is singular: the rotor is not supported (add bearings)"
        raise ConvergenceError(reason, solver="equilibrium", reason=reason) from e
    return q, np.zeros((0, 8))


def static_equilibrium(rotor, speed: float = 0.0) -> xr.Dataset:
    """Static equilibrium under gravity at ``speed`` (rad/s).

    Returns an ``xarray.Dataset`` with ``x``, ``y`` (m) per node, ``support_x``, ``support_y``
    (m) per support mass and, for every nonlinear or tabulated bearing, its eccentricity ratio
    (of the journal relative to its housing; 0 for a tabulated bearing, which has no
    clearance) and linearized coefficients (N/m, N s/m) about the equilibrium. Misalignment is
    not part of the static problem (its loads turn with the shaft).
    """
    speed = bounds.speed("speed", speed)
    core = rotor._core()
    q, coeffs = _equilibrium_state(rotor, speed, core)
    top = rotor._topology()
    nd, sd = top.node_dof, top.support_dof
    ds = xr.Dataset(
        {
            "x": ("node", q[nd]),
            "y": ("node", q[nd + 1]),
            "rx": ("node", q[nd + 2]),
            "ry": ("node", q[nd + 3]),
        },
        coords={"node": np.arange(rotor.n_nodes), "z": ("node", rotor.node_positions)},
        attrs={"speed": float(speed), "units": "m, rad"},
    )
    if len(sd):
        ds = ds.assign(support_x=("support", q[sd]), support_y=("support", q[sd + 1]))
        ds = ds.assign_coords(support=np.arange(len(sd)))
    nl = rotor.nonlinear_bearings
    if nl:
        ecc = []
        for b, (jx, jy, sx, sy) in zip(nl, core.bearing_dofs(), strict=True):
            x, y = q[jx] - (q[sx] if sx >= 0 else 0.0), q[jy] - (q[sy] if sy >= 0 else 0.0)
            ecc.append(np.hypot(x, y) / b.clearance)
        ds["eccentricity_ratio"] = ("bearing", np.array(ecc))
        ds["bearing_node"] = ("bearing", np.array([b.node for b in nl]))
        ds["bearing_support"] = (
            "bearing",
            np.array([-1 if getattr(b, "support", None) is None else b.support for b in nl]),
        )
        for i, name in enumerate(COEFFS):
            ds[name] = ("bearing", coeffs[:, i])
    for v in ("x", "y", "support_x", "support_y"):
        if v in ds:
            ds[v].attrs["units"] = "m"
    return ds


def _link_triplets(dofs, a: np.ndarray) -> tuple[list[int], list[int], list[float]]:
    """Entries of the 2 x 2 coefficients ``a`` (force on the journal -a q) between the journal
    DOFs and ground, or a support: on the relative motion, [a -a; -a a]."""
    jx, jy, sx, sy = dofs
    d = [(jx, 1.0), (jy, 1.0)]
    if sx >= 0:
        d += [(sx, -1.0), (sy, -1.0)]
    rows, cols, vals = [], [], []
    for r, (i, si) in enumerate(d):
        for c, (j, sj) in enumerate(d):
            rows.append(int(i))
            cols.append(int(j))
            vals.append(si * sj * float(a[r % 2, c % 2]))
    return rows, cols, vals


def _add_link(A: np.ndarray, dofs, a: np.ndarray) -> None:
    """Add the 2 x 2 coefficients ``a`` to the dense matrix ``A`` (see :func:`_link_triplets`)."""
    rows, cols, vals = _link_triplets(dofs, a)
    np.add.at(A, (rows, cols), vals)


def linearized_matrices(rotor, speed: float = 0.0, sparse: bool = False) -> dict:
    """M, G and the speed-dependent K, C with every nonlinear bearing replaced by its
    linearized coefficients about the static equilibrium at ``speed`` (a tabulated bearing by
    its coefficients K(speed), C(speed)); a bearing on a support acts on the relative motion.
    ``sparse``: M, C, G, K as scipy.sparse CSR matrices."""
    speed = bounds.speed("speed", speed)
    sparse = bounds.flag("sparse", sparse)
    core = rotor._core()
    mats = _sparse_matrices(core) if sparse else _dense_matrices(core)
    nl = rotor.nonlinear_bearings
    if not nl:
        return mats
    if all(getattr(b, "kind", None) == "tabulated" for b in nl):
        K, C = (np.asarray(m) for m in core.matrices_at(float(speed)))
        if sparse:
            import scipy.sparse as sp

            K, C = sp.csr_matrix(K), sp.csr_matrix(C)
        mats["K"], mats["C"] = K, C
        return mats
    _, coeffs = _equilibrium_state(rotor, speed, core)
    if sparse:
        import scipy.sparse as sp

        rows, cols, kv, cv = [], [], [], []
        for dofs, c in zip(core.bearing_dofs(), coeffs, strict=True):
            r, q, v = _link_triplets(dofs, c[:4].reshape(2, 2))
            rows += r
            cols += q
            kv += v
            cv += _link_triplets(dofs, c[4:].reshape(2, 2))[2]
        shape = mats["K"].shape
        mats["K"] = (mats["K"] + sp.csr_matrix((kv, (rows, cols)), shape=shape)).tocsr()
        mats["C"] = (mats["C"] + sp.csr_matrix((cv, (rows, cols)), shape=shape)).tocsr()
        return mats
    K, C = mats["K"].copy(), mats["C"].copy()
    for dofs, c in zip(core.bearing_dofs(), coeffs, strict=True):
        _add_link(K, dofs, c[:4].reshape(2, 2))
        _add_link(C, dofs, c[4:].reshape(2, 2))
    mats["K"], mats["C"] = K, C
    return mats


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

    def __init__(self, modes: list[Mode], speed: float, eigenvalues=None):
        self.modes = modes
        self.speed = speed
        self.eigenvalues = np.asarray([] if eigenvalues is None else eigenvalues)
        """every eigenvalue of the state-space system, 1/s (real ones included)"""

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
            return ModalResult(self.modes[i], self.speed, self.eigenvalues)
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
            attrs={"speed": self.speed},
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
    re, im, vr, vi, _ = _core.pencil_eigen(M, D, K)
    return re + 1j * im, (vr + 1j * vi)[:n]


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
    """
    bounds.choice("method", method, ("auto", "dense", "sparse"))
    if n_modes is not None:
        n_modes = bounds.whole("n_modes", n_modes, 1, MAX_MODES)
    linearize = bounds.flag("linearize", linearize)
    if bounds.flag("rpm", rpm):
        speed = float(_speed_array(_scalar("speed", speed), True, "speed")[0])
    speed = bounds.speed("speed", speed)
    sparse = method == "sparse" or (method == "auto" and rotor.n_dof > DENSE_MODAL_MAX_DOF)
    if sparse:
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
    return ModalResult(modes, float(speed), all_lam)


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


def _subspace_mac(refs: np.ndarray, freqs: np.ndarray, cand: np.ndarray, rel: float = 1e-6):
    """MAC of every candidate with every reference shape, where references of one repeated
    frequency (an isotropic rotor at rest: any combination of the x and y plane modes is a
    mode) are compared with the subspace they span instead of the arbitrary basis vector."""
    out = mac(refs, cand)
    i = 0
    n = len(freqs)
    while i < n:
        j = i + 1
        while j < n and abs(freqs[j] - freqs[i]) <= rel * max(abs(freqs[i]), 1e-300):
            j += 1
        if j - i > 1:
            basis, _ = np.linalg.qr(refs[i:j].T)
            proj = np.sum(np.abs(basis.conj().T @ cand.T) ** 2, axis=0)
            norm = np.sum(np.abs(cand) ** 2, axis=1)
            out[i:j] = np.where(norm > 0, proj / np.where(norm > 0, norm, 1.0), 0.0)
        i = j
    return out


@dataclass
class _Track:
    """The tracked modes at one speed: their last matched shapes (n_track, 2 n_nodes) and
    frequencies (Hz; NaN for a mode not found yet)."""

    shapes: np.ndarray
    freqs: np.ndarray


def _modal_block(rotor, speed: float, n_cand: int, cache: dict | None = None):
    if cache is not None and speed in cache:
        return cache[speed]
    m = modal(rotor, speed)[:n_cand]
    shapes = np.array([mode.shape.ravel() for mode in m]) if len(m) else np.zeros((0, 0))
    if cache is not None:
        cache[speed] = (m, shapes)
    return m, shapes


def _assign(track: _Track, shapes: np.ndarray, freqs: np.ndarray):
    """Maximum-MAC assignment of the tracked modes to the candidates (Hungarian algorithm); a
    small frequency-distance term breaks ties between shapes that look alike."""
    from scipy.optimize import linear_sum_assignment

    n_t, n_c = len(track.freqs), len(freqs)
    ok = np.isfinite(track.freqs)
    if n_c == 0 or not np.any(ok):  # nothing to match (no mode found yet, or none now)
        return np.full(n_t, -1), np.zeros(n_t)
    m = np.zeros((n_t, n_c))
    m[ok] = _subspace_mac(track.shapes[ok], track.freqs[ok], shapes)
    scale = np.maximum(np.abs(track.freqs), 1e-12)[:, None]
    dist = np.abs(freqs[None, :] - track.freqs[:, None]) / scale
    cost = -m + 1e-3 * np.where(np.isfinite(dist), np.minimum(dist, 1.0), 1.0)
    rows, cols = linear_sum_assignment(cost)
    col = np.full(n_t, -1)
    col[rows] = cols
    got = np.where(col >= 0, m[np.arange(n_t), np.maximum(col, 0)], 0.0)
    return col, got


def campbell(
    rotor,
    speeds,
    n_modes: int = 8,
    harmonics=(1.0,),
    max_damping_ratio: float = 0.2,
    *,
    tracking: str = "mac",
    include_backward: bool = False,
    rpm: bool = False,
    refine_mac: float = 0.9,
    min_mac: float = 0.3,
    max_refinements: int = 3,
) -> xr.Dataset:
    """Campbell diagram: damped frequencies (Hz) of ``n_modes`` modes over ``speeds`` (rad/s,
    or rpm with ``rpm=True``) and the critical speeds where a mode crosses each harmonic line.

    ``tracking="mac"`` (default) follows each mode across speeds by its shape: between
    neighbouring speeds the modes are matched by a maximum-MAC assignment (modal assurance
    criterion on the complex translational shapes, Hungarian algorithm), so that crossing modes
    keep their identity; mode ``j`` is the j-th mode by frequency at the first speed. When a
    match is weaker than ``refine_mac`` the speed step is bisected (at most
    ``max_refinements`` times) for the tracking only; a mode whose best match stays below
    ``min_mac`` (it became overdamped, or left the computed set) is NaN at that speed.
    ``tracking="frequency"`` sorts the modes by frequency at every speed.

    Critical speeds: crossings of a tracked curve with the line h * speed; crossings of
    backward modes are left out unless ``include_backward``, and so are those of modes damped
    above ``max_damping_ratio`` (an amplification factor 1 / (2 zeta) below 2.5 shows no
    resonance peak; API 684). Each crossing is refined on the tracked mode (regula falsi on
    modal analyses at intermediate speeds).

    Returns an ``xarray.Dataset`` over (speed, mode) with ``frequency_hz``, ``damping_ratio``,
    ``log_dec``, ``whirl``, ``mac`` (the match with the previous speed), coordinate
    ``speed_rpm``, and per harmonic ``critical_speeds_<h>x`` (rad/s) with the tracked mode of
    each in ``critical_modes_<h>x``.
    """
    speeds = _speed_array(speeds, rpm, "speeds", MAX_CAMPBELL_SPEEDS)
    if speeds.size < 2 or np.any(np.diff(speeds) <= 0):
        raise bounds.bad(
            "speeds", bounds._short(speeds), "need an increasing 1-D array of 2 or more values"
        )
    bounds.choice("tracking", tracking, ("mac", "frequency"))
    n_modes = bounds.whole("n_modes", n_modes, 1, 200)
    max_refinements = bounds.whole("max_refinements", max_refinements, 0, 8)
    max_damping_ratio = bounds.number("max_damping_ratio", max_damping_ratio)
    refine_mac = bounds.number("refine_mac", refine_mac, low=0.0, high=1.0)
    min_mac = bounds.number("min_mac", min_mac, low=0.0, high=1.0)
    include_backward = bounds.flag("include_backward", include_backward)
    harmonics = [
        bounds.number(f"harmonics[{i}]", h, low=0.0, low_open=True)
        for i, h in enumerate(np.atleast_1d(np.asarray(harmonics, dtype=object)).tolist())
    ]
    ns = speeds.size
    f = np.full((ns, n_modes), np.nan)
    z = np.full_like(f, np.nan)
    ld = np.full_like(f, np.nan)
    mc = np.full_like(f, np.nan)
    wh = np.full(f.shape, "", dtype=object)
    n_cand = n_modes + max(4, n_modes // 2)
    shapes_out: list[np.ndarray | None] = [None] * ns  # tracked shapes per speed (refinement)

    def fill(i, m, col, got):
        for j, c in enumerate(col):
            if c >= 0:
                mode = m[int(c)]
                f[i, j], z[i, j], ld[i, j] = mode.frequency_hz, mode.damping_ratio, mode.log_dec
                wh[i, j] = mode.whirl
                mc[i, j] = got[j]

    if tracking == "frequency":
        for i, w in enumerate(speeds):
            m = modal(rotor, w)[:n_modes]
            col = np.full(n_modes, -1)
            col[: len(m)] = np.arange(len(m))
            fill(i, m, col, np.full(n_modes, np.nan))
            shapes_out[i] = _shapes_of(m, n_modes, rotor.n_nodes)
    else:
        m0, _ = _modal_block(rotor, speeds[0], n_cand)
        col0 = np.full(n_modes, -1)
        col0[: min(n_modes, len(m0))] = np.arange(min(n_modes, len(m0)))
        fill(0, m0, col0, np.ones(n_modes))
        track = _Track(_shapes_of(m0, n_modes, rotor.n_nodes), f[0].copy())
        shapes_out[0] = track.shapes
        for i in range(1, ns):
            cache: dict = {}  # modal results of this step's bisection
            track, (m, col, got) = _advance(
                rotor,
                track,
                speeds[i - 1],
                speeds[i],
                n_cand,
                refine_mac,
                min_mac,
                int(max_refinements),
                cache,
            )
            fill(i, m, col, got)
            shapes_out[i] = track.shapes
    ds = xr.Dataset(
        {
            "frequency_hz": (("speed", "mode"), f),
            "damping_ratio": (("speed", "mode"), z),
            "log_dec": (("speed", "mode"), ld),
            "whirl": (("speed", "mode"), wh.astype(str)),
            "mac": (("speed", "mode"), mc),
        },
        coords={
            "speed": ("speed", speeds, {"units": "rad/s"}),
            "speed_rpm": ("speed", speeds * RPM, {"units": "rpm"}),
            "mode": np.arange(n_modes),
        },
        attrs={"speed_units": "rad/s", "frequency_units": "Hz", "tracking": tracking},
    )
    for h in harmonics:
        crit, modes_ = [], []
        line = h * speeds / (2 * np.pi)
        for j in range(n_modes):
            d = f[:, j] - line
            for i in range(ns - 1):
                if not (np.isfinite(d[i]) and np.isfinite(d[i + 1]) and d[i] * d[i + 1] <= 0):
                    continue
                if d[i] == 0 and i > 0:
                    continue  # counted with the previous interval
                if not include_backward and wh[i, j] == "backward" and wh[i + 1, j] == "backward":
                    continue
                if min(z[i, j], z[i + 1, j]) > max_damping_ratio:
                    continue
                ref = shapes_out[i][j] if shapes_out[i] is not None else None
                crit.append(
                    _refine_crossing(
                        rotor, h, speeds[i], speeds[i + 1], d[i], d[i + 1], ref, n_cand
                    )
                )
                modes_.append(j)
        order = np.argsort(crit)
        dim = f"critical_{h:g}x"
        ds[f"critical_speeds_{h:g}x"] = (
            dim,
            np.array(crit, dtype=float)[order],
            {"units": "rad/s"},
        )
        ds[f"critical_modes_{h:g}x"] = (dim, np.array(modes_, dtype=int)[order])
    return ds


def _shapes_of(m, n_track: int, n_nodes: int) -> np.ndarray:
    out = np.zeros((n_track, 2 * n_nodes), dtype=complex)
    for j, mode in enumerate(list(m)[:n_track]):
        out[j] = mode.shape.ravel()
    return out


def _advance(rotor, track: _Track, w0, w1, n_cand, refine_mac, min_mac, depth, cache):
    """Carry the tracked modes from speed ``w0`` to ``w1``, bisecting the step while a match
    is weaker than ``refine_mac``. Returns the new track and (modal result, columns, MACs)."""
    m, shapes = _modal_block(rotor, w1, n_cand, cache)
    freqs = m.frequency_hz if len(m) else np.zeros(0)
    col, got = _assign(track, shapes, freqs)
    ok = np.isfinite(track.freqs)
    weak = ok & ((col < 0) | (got < refine_mac))
    if depth > 0 and np.any(weak):
        wm = 0.5 * (w0 + w1)
        mid, _ = _advance(rotor, track, w0, wm, n_cand, refine_mac, min_mac, depth - 1, cache)
        return _advance(rotor, mid, wm, w1, n_cand, refine_mac, min_mac, depth - 1, cache)
    lost = (col < 0) | (got < min_mac)
    col = np.where(lost, -1, col)
    new_shapes = track.shapes.copy()
    new_freqs = track.freqs.copy()
    for j, c in enumerate(col):
        if c >= 0:
            new_shapes[j] = shapes[c]
            new_freqs[j] = freqs[c]
    return _Track(new_shapes, new_freqs), (m, col, got)


def _refine_crossing(rotor, h, wa, wb, da, db, ref, n_cand, rtol=1e-7, max_iter=30) -> float:
    """Speed where the mode of shape ``ref`` crosses the line h * speed, between wa and wb
    (d = f - h w / 2 pi changes sign): Illinois regula falsi, each evaluation a modal analysis
    whose mode is picked by maximum MAC with ``ref``."""
    lin = wa + da / (da - db) * (wb - wa) if da != db else 0.5 * (wa + wb)
    if ref is None or not np.any(ref):
        return lin
    side = 0
    for _ in range(max_iter):
        w = wa + da / (da - db) * (wb - wa) if da != db else 0.5 * (wa + wb)
        if wb - wa <= rtol * max(abs(w), 1e-12):
            return w
        m, shapes = _modal_block(rotor, w, n_cand)
        if not len(m):
            return lin
        # against the span of a repeated frequency's shapes (an isotropic pair: LAPACK returns
        # any basis of it, which changes with the BLAS build), not one arbitrary vector of it
        k = int(np.argmax(_subspace_mac(shapes, m.frequency_hz, np.atleast_2d(ref))[:, 0]))
        d = m[k].frequency_hz - h * w / (2 * np.pi)
        if d == 0:
            return w
        if (d < 0) == (da < 0):
            wa, da = w, d
            if side == -1:
                db *= 0.5
            side = -1
        else:
            wb, db = w, d
            if side == 1:
                da *= 0.5
            side = 1
    return w


def stability_threshold(
    rotor, speed_range, *, n_scan: int = 40, xtol: float = 1e-3, rpm: bool = False
) -> float:
    """Onset speed of instability (rad/s): where the least-damped mode's damping ratio crosses
    zero, found by scanning ``speed_range = (low, high)`` and bisecting the first sign change.
    With ``rpm=True`` the range is given and the threshold returned in rpm.

    Raises :class:`mrrotor.ModelError` (a ``ValueError``) if the rotor is stable (or unstable)
    over the whole range.
    """
    rpm = bounds.flag("rpm", rpm)
    w = _speed_array(speed_range, rpm, "speed_range", 2)
    if rpm:
        return RPM * stability_threshold(rotor, w, n_scan=n_scan, xtol=xtol)
    n_scan = bounds.whole("n_scan", n_scan, 2, 10_000)
    xtol = bounds.number("xtol", xtol, low=1e-12, high=0.5)
    lo, hi = (float(v) for v in (w if w.size == 2 else (0.0, 0.0)))
    if not 0 <= lo < hi:
        reason = "need 0 <= low < high"
        raise ModelError(
            f"speed_range = {speed_range!r}: {reason}", field="speed_range", reason=reason
        )

    def zmin(w: float) -> float:
        m = modal(rotor, w)
        if m.max_growth_rate >= 0 and (not len(m) or np.min(m.damping_ratio) > 0):
            return -1.0  # a divergence: a real eigenvalue >= 0
        return float(np.min(m.damping_ratio)) if len(m) else np.inf

    grid = np.linspace(lo, hi, n_scan)
    vals = [zmin(w) for w in grid]
    if vals[0] <= 0:
        raise bounds.bad(
            "speed_range", (lo, hi), f"the rotor is already unstable at the low end {lo:g} rad/s"
        )
    for i in range(1, n_scan):
        if vals[i] <= 0:
            a, b = grid[i - 1], grid[i]
            while b - a > xtol * b:
                mid = 0.5 * (a + b)
                if zmin(mid) > 0:
                    a = mid
                else:
                    b = mid
            return 0.5 * (a + b)
    raise bounds.bad("speed_range", (lo, hi), "no instability found in this range (rad/s)")


# -- speeds ---------------------------------------------------------------------------------
RPM = 60.0 / (2.0 * np.pi)
"""rpm per rad/s"""


def _scalar(name: str, value):
    """A scalar option (one speed), not an array of them."""
    if isinstance(value, list | tuple | dict | set) or (
        isinstance(value, np.ndarray) and value.ndim
    ):
        raise bounds.bad(name, value, "expected a number (one speed)")
    return value


MAX_SPEEDS = 1_000_000
"""Most speeds of a frequency response (one triangular solve each)."""
MAX_CAMPBELL_SPEEDS = 100_000
"""Most speeds of a Campbell diagram (one eigenvalue problem each, as the command line)."""
MAX_MODES = 10_000
"""Most modes :func:`modal` returns."""


def _speed_array(speeds, rpm: bool, name: str, max_size: int = MAX_SPEEDS) -> np.ndarray:
    """A 1-D array of finite speeds >= 0 in rad/s (given in rpm with ``rpm=True``), at most
    ``max_size`` of them."""
    unit = "rpm" if bounds.flag("rpm", rpm) else "rad/s"
    scalar = np.ndim(speeds) == 0 and not isinstance(speeds, str | bytes)
    if scalar:
        w = np.array([bounds.number(name, speeds, unit)])
    else:
        w = bounds.values(name, speeds, max_size, unit=unit)

    def at(i: int) -> str:
        return name if scalar else f"{name}[{i}]"

    if np.any(w < 0):
        i = int(np.argmax(w < 0))
        raise bounds.bad(at(i), float(w[i]), f"is not a speed (finite, >= 0 {unit})")
    w = w / RPM if rpm else w
    if np.any(w > bounds.MAX_SPEED):
        i = int(np.argmax(w > bounds.MAX_SPEED))
        bounds.speed(at(i), float(w[i]))
    return w


# -- unbalance response in the frequency domain --------------------------------------------
MAX_UNBALANCES = 10_000
MAX_UNBALANCE = 1e6
"""Largest |unbalance| (kg m) of a frequency response: far beyond any rotor (a units slip), and
below the overflow of m e W^2 at the largest speed."""


def _magnitude(name: str, value) -> float:
    return bounds.number(name, value, "kg m", low=-MAX_UNBALANCE, high=MAX_UNBALANCE)


def _node_list(rotor, nodes, name: str) -> list[int]:
    """Nodes of ``rotor`` (one or a non-empty list of whole numbers), checked."""
    return bounds.nodes(rotor, nodes, name)


def _unbalances(rotor, unbalances) -> list[tuple[int, float, float]]:
    """(node, m e in kg m, phase in rad) of the given unbalances, or of the model's disks."""
    if unbalances is None:
        out = [(d.node, d.unbalance, d.unbalance_phase) for d in rotor.disks if d.unbalance]
        for k, d in enumerate(rotor.disks):
            _magnitude(f"disks[{k}].unbalance", d.unbalance)
        if not out:
            raise bounds.bad(
                "unbalances",
                None,
                "no disk of the model has an unbalance: give "
                "unbalances=[(node, magnitude_kg_m, phase_rad), ...]",
            )
        return out
    if isinstance(unbalances, str | bytes | dict) or not hasattr(unbalances, "__iter__"):
        raise bounds.bad("unbalances", unbalances, "expected a list of (node, magnitude, phase)")
    out = []
    for i, u in enumerate(unbalances):
        name = f"unbalances[{i}]"
        if i >= MAX_UNBALANCES:
            raise bounds.bad("unbalances", bounds.Shown("<more>"), f"at most {MAX_UNBALANCES}")
        if isinstance(u, dict):
            if "node" not in u or "magnitude" not in u or set(u) - {"node", "magnitude", "phase"}:
                raise bounds.bad(name, u, "needs the keys 'node' and 'magnitude' (and 'phase')")
            u = (u["node"], u["magnitude"], u.get("phase", 0.0))
        if isinstance(u, str | bytes) or not hasattr(u, "__len__") or len(u) not in (2, 3):
            raise bounds.bad(name, u, "expected (node, magnitude kg m, phase rad)")
        node = bounds.node_index(rotor, u[0], f"{name}.node")
        mag = _magnitude(f"{name}.magnitude", u[1])
        phase = bounds.number(f"{name}.phase", u[2], "rad") if len(u) == 3 else 0.0
        out.append((node, mag, phase))
    if not out:
        raise bounds.bad("unbalances", [], "give at least one (node, magnitude, phase)")
    return out


class _FrequencyResponse:
    """Synchronous response Q(W) of (-W^2 M + i W (W G + C) + K) Q = W^2 f0 at the DOFs ``dofs``.

    With speed-independent matrices the quadratic matrix polynomial
    P(W) = K + W (i C) + W^2 (i G - M) is linearized once (companion form in p = W / W0) and
    reduced by the complex QZ decomposition, A = Q S Z^H, B = Q T Z^H with S, T triangular;
    every speed then costs one triangular solve, O(n^2), instead of a dense factorization.
    Nonlinear bearings (coefficients linearized about the equilibrium at each speed) use a
    dense solve per speed.
    """

    def __init__(self, rotor, unbalances, dofs, solver: str = "auto", n_speeds: int = 100):
        bounds.choice("solver", solver, ("auto", "qz", "direct"))
        self.rotor = rotor
        self.dofs = np.asarray(dofs, dtype=int)
        n = rotor.n_dof
        f0 = np.zeros(n, dtype=complex)
        for node, me, ph in unbalances:
            e = me * np.exp(1j * ph)  # F = me W^2 (cos, sin)(W t + ph) = Re(F e^{i W t})
            f0[rotor.dof(node, "x")] += e
            f0[rotor.dof(node, "y")] += -1j * e
        self.f0 = f0
        speed_dependent = bool(rotor.nonlinear_bearings)
        if solver == "qz" and speed_dependent:
            raise bounds.bad(
                "solver",
                solver,
                "needs speed-independent matrices; this rotor has nonlinear bearings "
                "(linearized at each speed): use solver='direct' or 'auto'",
            )
        if solver == "auto":  # the QZ reduction pays off from a dozen or so speeds
            solver = "direct" if speed_dependent or n > 1500 or n_speeds < 12 else "qz"
        self.solver = solver
        self._mats = None if speed_dependent else rotor.matrices(sparse=False)
        if self.solver == "qz":
            self._factor()

    def _factor(self):
        m = self._mats
        M, C, G, K = m["M"], m["C"], m["G"], m["K"]
        n = M.shape[0]
        kn = np.abs(K).max() or 1.0
        w0 = np.sqrt(kn / (np.abs(M).max() or 1.0))
        eye = np.eye(n)
        A = np.block([[K.astype(complex), np.zeros((n, n))], [np.zeros((n, n)), -kn * eye]])
        B = np.block([[-1j * w0 * C, -(w0**2) * (1j * G - M)], [-kn * eye, np.zeros((n, n))]])
        S, T, Q, Z = scipy.linalg.qz(A, B, output="complex")
        self._w0 = w0
        self._ST = np.ascontiguousarray(np.stack([S, T], axis=1))  # (2n, 2, 2n)
        self._g = Q.conj().T[:, :n] @ self.f0
        self._Zout = Z[self.dofs, :]

    def __call__(self, speeds: np.ndarray) -> np.ndarray:
        """Complex amplitudes at ``self.dofs``, shape (len(speeds), len(dofs)), m."""
        speeds = np.asarray(speeds, dtype=float)
        out = np.zeros((speeds.size, self.dofs.size), dtype=complex)
        if self.solver == "qz":
            for c in range(0, speeds.size, 512):  # blocks that stay in cache
                out[c : c + 512] = self._qz_block(speeds[c : c + 512])
        else:
            for i, w in enumerate(speeds):
                if w == 0.0:
                    continue  # no unbalance force at rest
                m = self._mats if self._mats is not None else linearized_matrices(self.rotor, w)
                P = m["K"] - w * w * m["M"] + 1j * w * (w * m["G"] + m["C"])
                try:
                    out[i] = np.linalg.solve(P, w * w * self.f0)[self.dofs]
                except np.linalg.LinAlgError:
                    out[i] = np.nan  # singular: unbounded, as below
        bad = ~np.all(np.isfinite(out), axis=1)
        if np.any(bad):
            raise bounds.bad(
                "speeds",
                float(speeds[bad][0]),
                "the response at this speed is unbounded: an undamped mode resonates exactly "
                "at it, or the rotor is not supported (add damping or bearings, or move the "
                "speed)",
            )
        return out

    def _qz_block(self, speeds: np.ndarray) -> np.ndarray:
        """Back substitution in (S - p T) y = W^2 g for all speeds at once (S, T triangular):
        row k needs S[k, k+1:] y and T[k, k+1:] y, one (2 x m) product per row."""
        ST, g = self._ST, self._g
        p = speeds / self._w0
        nn = ST.shape[0]
        y = np.zeros((nn, speeds.size), dtype=complex)
        rhs = np.outer(g, speeds * speeds)
        with np.errstate(divide="ignore", invalid="ignore"):
            for k in range(nn - 1, -1, -1):
                st = ST[k, :, k + 1 :] @ y[k + 1 :]
                y[k] = (rhs[k] - st[0] + p * st[1]) / (ST[k, 0, k] - p * ST[k, 1, k])
        q = (self._Zout @ y).T
        q[speeds == 0.0] = 0.0  # no unbalance force at rest (and P(0) may be singular)
        return q


def _orbit(X: np.ndarray, Y: np.ndarray):
    """Ellipse of x = Re(X e^{i W t}), y = Re(Y e^{i W t}): major and minor semi-axes (m),
    the major axis angle from +x (rad) and the whirl sense. The orbit is the sum of a forward
    circle of radius |X + i Y| / 2 and a backward one of radius |X - i Y| / 2."""
    fw = 0.5 * np.abs(X + 1j * Y)
    bw = 0.5 * np.abs(X - 1j * Y)
    major = fw + bw
    minor = np.abs(fw - bw)
    # x + i y = A e^{i W t} + B e^{-i W t}, A = (X + i Y) / 2, B = conj(X - i Y) / 2
    angle = 0.5 * (np.angle(X + 1j * Y) + np.angle(np.conj(X - 1j * Y)))
    angle = (angle + np.pi / 2) % np.pi - np.pi / 2
    whirl = np.where(
        major == 0,
        "none",
        np.where(
            fw - bw > 1e-9 * major,
            "forward",
            np.where(bw - fw > 1e-9 * major, "backward", "straight"),
        ),
    )
    return major, minor, angle, whirl


def unbalance_response(
    rotor, speeds, nodes=None, unbalances=None, *, rpm: bool = False, solver: str = "auto"
) -> xr.Dataset:
    """Steady synchronous response to unbalance, in the frequency domain.

    At each speed W (rad/s; rpm with ``rpm=True``) solves
    (-W^2 M + i W (W G + C(W)) + K(W)) Q = F with F the unbalance forces
    F_x = m e W^2 e^{i phase}, F_y = -i F_x (the force turns with the shaft), nonlinear
    bearings linearized about the static equilibrium at W. ``unbalances``: None for the
    model's disk unbalances, or ``[(node, magnitude kg m, phase rad), ...]`` (dicts with keys
    node, magnitude, phase also work). ``nodes``: the nodes reported (default all).
    ``solver``: "auto", "qz" (one QZ reduction, then O(n^2) per speed; speed-independent
    matrices only) or "direct" (a dense solve per speed).

    Returns an ``xarray.Dataset`` over (speed, node): ``x_amplitude``, ``y_amplitude`` (m),
    ``x_phase``, ``y_phase`` (rad; x(t) = x_amplitude cos(W t + x_phase), with the shaft angle
    W t), the orbit's ``major_axis`` and ``minor_axis`` (semi-axes, m), ``major_axis_angle``
    (rad from +x) and ``whirl`` ("forward", "backward", "straight"); coordinates ``speed``
    (rad/s), ``speed_rpm``, ``z``; and the unbalances used (``unbalance_node``,
    ``unbalance_magnitude``, ``unbalance_phase``). See :func:`api684` for the critical
    speeds, amplification factors and separation margins.
    """
    w = _speed_array(speeds, rpm, "speeds")
    if nodes is None:
        nodes = list(range(rotor.n_nodes))
    nodes = _node_list(rotor, nodes, "nodes")
    ub = _unbalances(rotor, unbalances)
    dofs = [rotor.dof(n, d) for n in nodes for d in ("x", "y")]
    fr = _FrequencyResponse(rotor, ub, dofs, solver, w.size)
    q = fr(w)
    X, Y = q[:, 0::2], q[:, 1::2]
    major, minor, angle, whirl = _orbit(X, Y)
    dims = ("speed", "node")
    ds = xr.Dataset(
        {
            "x_amplitude": (dims, np.abs(X), {"units": "m"}),
            "x_phase": (dims, np.angle(X), {"units": "rad"}),
            "y_amplitude": (dims, np.abs(Y), {"units": "m"}),
            "y_phase": (dims, np.angle(Y), {"units": "rad"}),
            "major_axis": (dims, major, {"units": "m", "long_name": "major semi-axis"}),
            "minor_axis": (dims, minor, {"units": "m", "long_name": "minor semi-axis"}),
            "major_axis_angle": (dims, angle, {"units": "rad"}),
            "whirl": (dims, whirl.astype(str)),
            "unbalance_node": ("unbalance", np.array([u[0] for u in ub])),
            "unbalance_magnitude": ("unbalance", np.array([u[1] for u in ub]), {"units": "kg m"}),
            "unbalance_phase": ("unbalance", np.array([u[2] for u in ub]), {"units": "rad"}),
        },
        coords={
            "speed": ("speed", w, {"units": "rad/s"}),
            "speed_rpm": ("speed", w * RPM, {"units": "rpm"}),
            "node": nodes,
            "z": ("node", rotor.node_positions[nodes], {"units": "m"}),
        },
        attrs={
            "solver": fr.solver,
            "phase_convention": "x(t) = amplitude cos(speed t + phase), shaft angle speed t",
        },
    )
    return ds


# -- API 684: peaks, amplification factors, separation margins -------------------------------
HALF_POWER = 1.0 / np.sqrt(2.0)


def required_separation_margin(af, position: str) -> float:
    """Separation margin (%) API 617 (8th ed., 6.8.2.5) / API 684 require for a critical speed
    with amplification factor ``af`` below the minimum operating speed (``position="below"``)
    or above the maximum continuous speed (``"above"``): none for AF < 2.5,
    else min(16, 17 (1 - 1 / (AF - 1.5))) below and min(26, 10 + 17 (1 - 1 / (AF - 1.5)))
    above. Inside the operating range the margin needed is that of the nearer side."""
    bounds.choice("position", position, ("below", "above"))
    af = float(af)
    if not np.isfinite(af):
        return float("nan")
    if af < 2.5:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return min(16.0, base) if position == "below" else min(26.0, 10.0 + base)


def half_power(speeds, amplitude, peak_index: int, level=None, peak=None):
    """Half-power points around the peak ``amplitude[peak_index]`` of a sampled response curve:
    the speeds where the amplitude falls to ``level`` (default peak / sqrt 2) on either side,
    by linear interpolation of 1 / amplitude^2 (quadratic in the speed near a resonance).
    ``peak`` = (speed, amplitude) of a refined peak between the samples, if known. A side
    where the curve rises again (a neighbouring mode) or ends first gives NaN.

    Returns (low, high, k_low, k_high): the speeds and the indices of the first samples at or
    below ``level`` on each side (None where not found).
    """
    w = np.asarray(speeds, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    i = int(peak_index)
    wp, ap = (w[i], a[i]) if peak is None else (float(peak[0]), float(peak[1]))
    lev = HALF_POWER * ap if level is None else float(level)

    def walk(step):
        j = i
        while 0 <= j + step < a.size:
            k = j + step
            if a[k] <= lev:
                # from the last sample above the level (or the refined peak, if nearer)
                use_peak = j == i and (a[i] <= lev or (w[i] - wp) * step < 0)
                w0, a0 = (wp, ap) if use_peak else (w[j], a[j])
                u0, u1 = 1.0 / max(a0, 1e-300) ** 2, 1.0 / max(a[k], 1e-300) ** 2
                t = (1.0 / lev**2 - u0) / (u1 - u0) if u1 != u0 else 0.0
                return w0 + min(max(t, 0.0), 1.0) * (w[k] - w0), k
            if a[k] > a[j]:
                return np.nan, None  # another peak before the half-power level
            j = k
        return np.nan, None

    lo, k_lo = walk(-1)
    hi, k_hi = walk(+1)
    return lo, hi, k_lo, k_hi


def _peak_parabola(w, a, i):
    """Vertex of the parabola through (w, 1 / a^2) at i - 1, i, i + 1 (exact for the
    single-mode resonance 1 / |X|^2 ~ (W - Wc)^2 + (zeta Wc)^2): speed and amplitude."""
    u = 1.0 / np.maximum(a[i - 1 : i + 2], 1e-300) ** 2
    x = w[i - 1 : i + 2]
    c2, c1, c0 = np.polyfit(x - x[1], u, 2)
    if c2 <= 0:
        return w[i], a[i]
    xv = -c1 / (2 * c2)
    if not x[0] - x[1] <= xv <= x[2] - x[1]:
        return w[i], a[i]
    uv = c0 - c1 * c1 / (4 * c2)
    return x[1] + xv, (1.0 / np.sqrt(uv) if uv > 0 else a[i])


def api684(
    response: xr.Dataset,
    operating_range,
    *,
    rotor=None,
    nodes=None,
    rpm: bool = False,
) -> xr.Dataset:
    """Critical speeds, amplification factors and separation margins (API 684 / API 617) from
    an :func:`unbalance_response`.

    For every reported node, every interior peak of the major-axis amplitude is a critical
    speed Nc; its amplification factor by the half-power method is AF = Nc / (N2 - N1), with
    N1, N2 the speeds where the amplitude is the peak's 1 / sqrt 2. ``operating_range`` =
    (minimum, maximum continuous) speed, rad/s (rpm with ``rpm=True``). The margin a critical
    speed has is 100 (Nmin - Nc) / Nmin below the range and 100 (Nc - Nmc) / Nmc above it
    (negative inside); the margin required is :func:`required_separation_margin`.

    With ``rotor`` (the model that gave ``response``) each peak and half-power point is
    refined by solving the response at intermediate speeds (the unbalances are those stored
    in ``response``); without it they come from the sampled curve (parabolic peak, linear
    interpolation of 1 / amplitude^2), which needs a few samples across every resonance.

    Returns an ``xarray.Dataset`` over ``peak``: ``node``, ``critical_speed`` (rad/s) and
    ``critical_speed_rpm``, ``peak_amplitude`` (m), ``half_power_low``, ``half_power_high``
    (rad/s), ``amplification_factor`` (NaN where a half-power point is not in the sampled
    range or a neighbouring mode masks it), ``position`` ("below", "inside", "above"),
    ``margin`` and ``required_margin`` (%), ``margin_ok``, and ``resolved`` (3 or more samples
    inside the half-power band; an unrefined peak that is not resolved also warns).
    """
    rng = _speed_array(operating_range, rpm, "operating_range", 2)
    if rng.size != 2 or not rng[0] <= rng[1]:
        raise bounds.bad("operating_range", operating_range, "need (minimum, maximum) speeds")
    lo, hi = float(rng[0]), float(rng[1])
    if lo <= 0:
        raise bounds.bad("operating_range", operating_range, "the minimum speed must be > 0")
    if not isinstance(response, xr.Dataset) or "major_axis" not in response:
        raise bounds.bad("response", type(response).__name__, "expected an unbalance_response")
    w = response.speed.values
    if w.size < 3 or np.any(np.diff(w) <= 0):
        raise bounds.bad("response", f"<{w.size} speeds>", "needs 3 or more increasing speeds")
    sel = response.node.values
    if nodes is not None:
        have = [int(n) for n in response.node.values]
        sel = bounds.items("nodes", nodes)
        for i, n in enumerate(sel):
            if bounds.whole(f"nodes[{i}]", n, 0, 10**9) not in have:
                raise bounds.bad(f"nodes[{i}]", n, f"is not a node of the response ({have})")
        sel = np.array([int(n) for n in sel])
    evaluator = None
    if rotor is not None:
        ub = list(
            zip(
                response.unbalance_node.values.tolist(),
                response.unbalance_magnitude.values.tolist(),
                response.unbalance_phase.values.tolist(),
                strict=True,
            )
        )
        evaluator = (rotor, ub)
    rows = []
    for node in sel:
        a = response.major_axis.sel(node=node).values
        fr = None
        if evaluator is not None:
            dofs = [evaluator[0].dof(int(node), "x"), evaluator[0].dof(int(node), "y")]
            fr = _FrequencyResponse(evaluator[0], evaluator[1], dofs, "auto", 1)

        def major(s, fr=fr):
            q = fr(np.array([s]))[0]
            return float(_orbit(q[0:1], q[1:2])[0][0])

        for i in range(1, a.size - 1):
            if not (a[i] > a[i - 1] and a[i] >= a[i + 1]):
                continue
            if fr is not None:
                res = scipy.optimize.minimize_scalar(
                    lambda s: -major(s),
                    bounds=(w[i - 1], w[i + 1]),
                    method="bounded",
                    options={"xatol": 1e-10 * w[i]},
                )
                nc, peak = float(res.x), -float(res.fun)
                if peak < a[i]:
                    nc, peak = w[i], a[i]
            else:
                nc, peak = _peak_parabola(w, a, i)
            level = HALF_POWER * peak
            n1, n2, b1, b2 = half_power(w, a, i, level, (nc, peak))
            if fr is not None:
                f = lambda s, lev=level: major(s) - lev  # noqa: E731
                try:  # [sample at or below the level, refined peak] holds one crossing
                    if b1 is not None:
                        n1 = scipy.optimize.brentq(f, w[b1], nc, xtol=1e-12 * nc)
                    if b2 is not None:
                        n2 = scipy.optimize.brentq(f, nc, w[b2], xtol=1e-12 * nc)
                except ValueError as e:
                    raise bounds.bad(
                        "rotor",
                        bounds.Shown("<Rotor>"),
                        f"its response does not match the sampled response at node {node} "
                        "(is it the rotor that gave it?)",
                    ) from e
            af = nc / (n2 - n1) if n2 > n1 else np.nan  # NaN: a point not found
            if nc < lo:
                pos, margin = "below", 100.0 * (lo - nc) / lo
                req = required_separation_margin(af, "below")
            elif nc > hi:
                pos, margin = "above", 100.0 * (nc - hi) / hi
                req = required_separation_margin(af, "above")
            else:
                pos = "inside"
                margin = -100.0 * min((nc - lo) / lo, (hi - nc) / hi)
                req = required_separation_margin(af, "below" if nc - lo < hi - nc else "above")
            ok = bool(np.isfinite(af) and (af < 2.5 or margin >= req))
            band = np.count_nonzero((w >= n1) & (w <= n2)) if np.isfinite(af) else 0
            resolved = bool(band >= 3)
            if fr is None and np.isfinite(af) and not resolved:
                warnings.warn(
                    f"api684: the peak at {nc:.6g} rad/s (node {node}) has {band} samples in "
                    "its half-power band: sample the speeds finer or pass rotor= to refine it",
                    stacklevel=2,
                )
            rows.append((int(node), nc, peak, n1, n2, af, pos, margin, req, ok, resolved))
    cols = list(zip(*rows, strict=True)) if rows else [[]] * 11
    ds = xr.Dataset(
        {
            "node": ("peak", np.array(cols[0], dtype=int)),
            "critical_speed": ("peak", np.array(cols[1], dtype=float), {"units": "rad/s"}),
            "critical_speed_rpm": ("peak", np.array(cols[1], dtype=float) * RPM, {"units": "rpm"}),
            "peak_amplitude": ("peak", np.array(cols[2], dtype=float), {"units": "m"}),
            "half_power_low": ("peak", np.array(cols[3], dtype=float), {"units": "rad/s"}),
            "half_power_high": ("peak", np.array(cols[4], dtype=float), {"units": "rad/s"}),
            "amplification_factor": ("peak", np.array(cols[5], dtype=float)),
            "position": ("peak", np.array(cols[6], dtype=str)),
            "margin": ("peak", np.array(cols[7], dtype=float), {"units": "%"}),
            "required_margin": ("peak", np.array(cols[8], dtype=float), {"units": "%"}),
            "margin_ok": ("peak", np.array(cols[9], dtype=bool)),
            "resolved": ("peak", np.array(cols[10], dtype=bool)),
        },
        attrs={
            "operating_min": lo,
            "operating_max": hi,
            "operating_units": "rad/s",
            "refined": rotor is not None,
        },
    )
    return ds


# -- mode shapes ----------------------------------------------------------------------------
def _shear_coefficient(nu: float, ratio: float) -> float:
    """Shear coefficient of a hollow circle (Cowper 1966), ratio = inner / outer diameter."""
    m2 = ratio * ratio
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)


def _elements(rotor):
    """(left node, length, shear parameter Phi) of every beam element, left to right."""
    out, first = [], 0
    for s in rotor.shafts:
        n = s.n_elements

        def per(v, n=n):
            return list(v) if isinstance(v, list) else [v] * n

        do, di, mat = per(s.outer_diameters), per(s.inner_diameters), per(s.material)
        for k, length in enumerate(s.element_lengths):
            area = np.pi * (do[k] ** 2 - di[k] ** 2) / 4
            inertia = np.pi * (do[k] ** 4 - di[k] ** 4) / 64
            kappa = _shear_coefficient(mat[k].poisson_ratio, di[k] / do[k])
            phi = (
                12
                * mat[k].youngs_modulus
                * inertia
                / (kappa * mat[k].shear_modulus * area * length**2)
            )
            out.append((first + k, float(length), float(phi)))
        first += n + 1
    return out


def _interpolate_plane(w1, b1, w2, b2, length, phi, xi):
    """Deflection inside a Timoshenko element from the end deflections w and section rotations
    b = dw/dz (without shear) with the element's own cubic shape functions (Przemieniecki
    1968; Friswell et al. 2010, sec. 5.4.3), xi in [0, 1]."""
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi * xi * xi
    n1 = c * (1 - 3 * x2 + 2 * x3 + phi * (1 - xi))
    n2 = c * length * (xi - 2 * x2 + x3 + 0.5 * phi * (xi - x2))
    n3 = c * (3 * x2 - 2 * x3 + phi * xi)
    n4 = c * length * (-x2 + x3 + 0.5 * phi * (x2 - xi))
    return n1 * w1 + n2 * b1 + n3 * w2 + n4 * b2


def mode_shapes(
    rotor,
    speed: float = 0.0,
    n_modes: int | None = 6,
    *,
    rpm: bool = False,
    points_per_element: int = 10,
) -> xr.Dataset:
    """Damped mode shapes at ``speed`` (rad/s, rpm with ``rpm=True``) for display and tables.

    Each mode is scaled so that its largest translation is 1 (real): the motion is
    x(t) = Re(x e^{lambda t}), and at t = 0 that node is at its largest excursion. Between the
    nodes the deflection is interpolated with the element's cubic shape functions from the
    nodal translations and rotations (ry = dx/dz, rx = -dy/dz).

    Returns an ``xarray.Dataset`` with per ``mode``: ``frequency_hz``, ``damping_ratio``,
    ``log_dec``, ``whirl``; per (mode, node): complex ``x``, ``y``, the orbit's
    ``major_axis``, ``minor_axis`` (semi-axes, in units of the scale), ``major_axis_angle``
    (rad), ``node_whirl``; per (mode, station) along the shaft: complex ``x_line``, ``y_line``
    with coordinate ``z_line`` (m). Complex variables do not go into netCDF files: save
    ``ds.x.real`` and ``ds.x.imag`` if needed.
    """
    w = float(_speed_array(_scalar("speed", speed), rpm, "speed")[0])
    ppe = bounds.whole("points_per_element", points_per_element, 1, 200)
    if n_modes is not None:
        n_modes = bounds.whole("n_modes", n_modes, 1, MAX_MODES)
    m = modal(rotor, w)
    if n_modes is not None:
        m = m[:n_modes]
    if not len(m):
        raise bounds.bad("speed", w, "the rotor has no mode of vibration at this speed (rad/s)")
    z = rotor.node_positions
    X = np.array([mode.shape[:, 0] for mode in m])
    Y = np.array([mode.shape[:, 1] for mode in m])
    RX = np.array([mode.rotation[:, 0] for mode in m])
    RY = np.array([mode.rotation[:, 1] for mode in m])
    xi = np.linspace(0.0, 1.0, ppe + 1)
    zl, xl, yl = [], [], []
    for k, (a, length, phi) in enumerate(_elements(rotor)):
        b = a + 1
        shared = k > 0 and np.isclose(z[a], zl[-1][-1], rtol=0, atol=1e-12)
        s = xi[1:] if shared else xi  # a node shared by two elements appears once
        zl.append(z[a] + s * length)
        ux = _interpolate_plane(X[:, [a]], RY[:, [a]], X[:, [b]], RY[:, [b]], length, phi, s)
        uy = _interpolate_plane(Y[:, [a]], -RX[:, [a]], Y[:, [b]], -RX[:, [b]], length, phi, s)
        xl.append(ux)
        yl.append(uy)
    major, minor, angle, nwhirl = _orbit(X, Y)
    ds = xr.Dataset(
        {
            "frequency_hz": ("mode", m.frequency_hz.values, {"units": "Hz"}),
            "damping_ratio": ("mode", m.damping_ratio.values),
            "log_dec": ("mode", m.log_dec.values),
            "whirl": ("mode", np.array(m.whirl.values, dtype=str)),
            "x": (("mode", "node"), X),
            "y": (("mode", "node"), Y),
            "major_axis": (("mode", "node"), major),
            "minor_axis": (("mode", "node"), minor),
            "major_axis_angle": (("mode", "node"), angle, {"units": "rad"}),
            "node_whirl": (("mode", "node"), nwhirl.astype(str)),
            "x_line": (("mode", "station"), np.concatenate(xl, axis=1)),
            "y_line": (("mode", "station"), np.concatenate(yl, axis=1)),
        },
        coords={
            "mode": np.arange(len(m)),
            "node": np.arange(rotor.n_nodes),
            "z": ("node", z, {"units": "m"}),
            "z_line": ("station", np.concatenate(zl), {"units": "m"}),
        },
        attrs={"speed": w, "speed_rpm": w * RPM, "speed_units": "rad/s"},
    )
    return ds

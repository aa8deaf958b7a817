"""Static equilibrium and the linearized matrices of a rotor (M, C, G, K and the bearings'
speed-dependent coefficients), dense or sparse."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..errors import ConvergenceError
from ..provenance import provenance

COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
SPARSE_MATRICES_DOF = 2000
"""Above this many DOFs ``Rotor.matrices()`` returns scipy.sparse matrices by default."""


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
        attrs={"speed": float(speed), "units": "m, rad", **provenance(rotor)},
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


def _magnetic(rotor) -> list:
    """(index, bearing) of every magnetic bearing of the rotor."""
    return [(i, b) for i, b in enumerate(rotor.bearings) if getattr(b, "kind", "") == "magnetic"]


def _plant_rotor(rotor):
    """The rotor without its magnetic bearings (the same nodes and DOFs): what the core
    assembles for a rotor whose magnetic bearings the linear analyses add themselves."""
    mags = _magnetic(rotor)
    if not mags:
        return rotor
    keep = [b for b in rotor.bearings if getattr(b, "kind", "") != "magnetic"]
    plant = rotor.model_copy(update={"bearings": keep})
    films = [b.kind for b in keep if b.kind not in ("linear", "tabulated")]
    if films:
        raise bounds.bad(
            "bearings",
            bounds.Shown(f"<{films[0]} bearing and magnetic bearings>"),
            "the linear analyses of a rotor on magnetic bearings take linear and tabulated "
            "bearings beside them, not film bearings (their static equilibrium with the "
            "magnetic bearings is not solved yet)",
        )
    return plant


def _magnetic_dofs(rotor, b) -> tuple[int, int, int, int]:
    """(journal x, journal y, support x, support y) DOFs of a magnetic bearing (-1: ground)."""
    jx, jy = rotor.dof(b.node, "x"), rotor.dof(b.node, "y")
    if b.support is None:
        return jx, jy, -1, -1
    return jx, jy, rotor.support_dof(b.support, "x"), rotor.support_dof(b.support, "y")


def linearized_matrices(rotor, speed: float = 0.0, sparse: bool = False) -> dict:
    """M, G and the speed-dependent K, C with every nonlinear bearing replaced by its
    linearized coefficients about the static equilibrium at ``speed`` (a tabulated bearing by
    its coefficients K(speed), C(speed)); a bearing on a support acts on the relative motion.
    A magnetic bearing adds its negative stiffness -ks (about its centre) to K on both axes; its
    control loop is not in these matrices (see :mod:`mrrotor.linear.control`).
    ``sparse``: M, C, G, K as scipy.sparse CSR matrices."""
    speed = bounds.speed("speed", speed)
    sparse = bounds.flag("sparse", sparse)
    mags = _magnetic(rotor)
    mats = _linearized(_plant_rotor(rotor), speed, sparse)
    if not mags:
        return mats
    rows, cols, vals = [], [], []
    for _, b in mags:
        ks = b.linearization[0]
        r, c, v = _link_triplets(_magnetic_dofs(rotor, b), -ks * np.eye(2))
        rows += r
        cols += c
        vals += v
    if sparse:
        import scipy.sparse as sp

        extra = sp.csr_matrix((vals, (rows, cols)), shape=mats["K"].shape)
        mats["K"] = (mats["K"] + extra).tocsr()
    else:
        K = np.array(mats["K"], dtype=float)
        np.add.at(K, (rows, cols), vals)
        mats["K"] = K
    return mats


def _linearized(rotor, speed: float, sparse: bool) -> dict:
    """:func:`linearized_matrices` of a rotor without magnetic bearings."""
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

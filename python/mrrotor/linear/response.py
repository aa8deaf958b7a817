"""Unbalance response in the frequency domain: amplitudes, phases and orbits at chosen nodes."""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.optimize
import xarray as xr

from .. import _bounds as bounds
from ..provenance import provenance
from .control import closed_loop
from .matrices import _magnetic, linearized_matrices
from .speeds import RPM, _speed_array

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
        self._closed = bool(_magnetic(rotor))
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
                if self._closed:
                    # the loops of the magnetic bearings: the closed loop's dynamic stiffness
                    cl = closed_loop(self.rotor, w)
                    P = cl.K + 1j * w * cl.D - w * w * cl.M + cl.dynamic_stiffness(1j * w)
                else:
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
            **provenance(rotor),
        },
    )
    return ds

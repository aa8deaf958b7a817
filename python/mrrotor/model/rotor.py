"""The rotor: assembly of shafts, couplings, disks and bearings, and its linear analyses."""

from __future__ import annotations

import operator
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np

from .. import _bounds as bounds
from .. import _core
from .._strict import Real
from ..errors import ModelError
from .bearings import Bearing
from .parts import (
    DIRECTIONS,
    Disk,
    LinearBearing,
    PointMass,
    RigidCoupling,
    Shaft,
    Support,
    _Model,
)


class Topology(NamedTuple):
    """The numbering of a rotor, as the core computes it."""

    node_dof: np.ndarray
    """first global DOF of every node (x, y, rx, ry follow)"""
    positions: np.ndarray
    """axial position of every node, m"""
    n_dof: int
    support_dof: np.ndarray
    """first global DOF (x; y follows) of every support mass, after the shaft DOFs"""


def node_index(node, field: str = "node") -> int:
    """``node`` as an int: integers (also numpy's) pass, anything else (2.5, but also 2.0, a
    string, a bool) is refused rather than truncated."""
    if isinstance(node, bool | np.bool_):
        raise ModelError(f"{field} = {node!r}: a node is an integer", field=field, value=repr(node))
    try:
        return operator.index(node)
    except TypeError:
        raise bounds.bad(field, node, "a node is an integer") from None


class Rotor(_Model):
    """A rotor: shafts left to right joined by rigid couplings, with disks and bearings.

    Nodes are numbered globally from the left end, 0-based: a shaft of k elements adds k + 1
    nodes, and ``couplings[i]`` ties the last node of ``shafts[i]`` to the first node of
    ``shafts[i + 1]`` (the two flange nodes share their DOFs). ``damping_beta`` (s) gives the
    stiffness-proportional damping C = beta K; ``gravity`` (m/s^2) acts along -y.
    ``misalignment_model`` selects the full constraint formulation of the coupling offset or the
    paper's stiffness-only equivalent force. The numbering, the validation and the assembly are
    the core's: ``rotor.model_dump()`` is what it reads.
    """

    _kind = "rotor"
    shafts: list[Shaft]
    couplings: list[RigidCoupling] = []
    disks: list[Disk] = []
    bearings: list[Bearing] = []
    damping_beta: Real = 0.0
    """s"""
    gravity: Real = 0.0
    """m/s^2, along -y"""
    misalignment_model: Literal["constraint", "stiffness_only"] = "constraint"
    point_masses: list[PointMass] = []
    """lumped masses at shaft nodes (no gyroscopic effect)"""
    supports: list[Support] = []
    """support masses (pedestals) with DOFs x, y of their own; bearings reach them by
    ``support = k``"""

    # -- topology (computed by the core) --------------------------------------------------
    def _topology(self) -> Topology:
        node_dof, positions, n_dof, support_dof = _core.topology(self._data())
        return Topology(
            np.asarray(node_dof, dtype=np.intp),
            np.asarray(positions),
            int(n_dof),
            np.asarray(support_dof, dtype=np.intp),
        )

    @property
    def n_nodes(self) -> int:
        """Number of nodes (both flange nodes of a coupling counted)."""
        return len(self._topology().node_dof)

    @property
    def node_positions(self) -> np.ndarray:
        """Axial position z of every node, m (flange nodes of a coupling coincide)."""
        return self._topology().positions

    @property
    def n_dof(self) -> int:
        """Number of independent DOFs (4 per node, flange nodes shared)."""
        return self._topology().n_dof

    def _node_dof(self) -> list[int]:
        return [int(d) for d in self._topology().node_dof]

    def dof(self, node: int, direction: str) -> int:
        """Global DOF index of ``direction`` ("x", "y", "rx", "ry") at ``node``.

        DOF order per node is x, y, rx, ry (rx about x, ry about y, right-hand rule: for small
        slopes ry = dx/dz and rx = -dy/dz).
        """
        if direction not in DIRECTIONS:
            raise ModelError(
                f"direction = {direction!r}: expected one of {DIRECTIONS}",
                field="direction",
                value=repr(direction),
                reason=f"expected one of {DIRECTIONS}",
            )
        n = node_index(node)
        nd = self._topology().node_dof
        if not 0 <= n < len(nd):
            reason = f"does not exist (nodes 0..{len(nd) - 1})"
            raise ModelError(f"node = {n!r} {reason}", field="node", value=repr(n), reason=reason)
        return int(nd[n]) + DIRECTIONS.index(direction)

    def support_dof(self, support: int, direction: str) -> int:
        """Global DOF index of support mass ``support`` in ``direction`` ("x" or "y"): the
        supports' DOFs follow those of the shaft nodes, two per support."""
        if direction not in ("x", "y"):
            raise bounds.bad("direction", direction, "a support moves in x and y only")
        k = node_index(support, "support")
        sd = self._topology().support_dof
        if not 0 <= k < len(sd):
            reason = (
                f"does not exist (supports 0..{len(sd) - 1})"
                if len(sd)
                else "the rotor has no supports"
            )
            raise bounds.bad("support", k, reason)
        return int(sd[k]) + ("x", "y").index(direction)

    def warnings(self) -> list[str]:
        """Every plausibility warning of the model (also issued as ModelWarning when the
        components and the rotor are built)."""
        return [f"{f}: {m}" for f, m in _core.model_warnings(self._data())]

    def _core_json(self) -> str:
        """The model as JSON text (stored with results; the core reads it too)."""
        return self.model_dump_json()

    def _core(self) -> _core.CoreRotor:
        return _core.CoreRotor(self._data())

    def matrices(self, sparse: bool | None = None) -> dict:
        """The linear part ``M q'' + (speed G + C) q' + K q`` over all DOFs, and gravity ``W``.

        Linear bearings are included in K, C and M (mass coefficients; on their support for a
        bearing on one); nonlinear and tabulated bearings are not (see
        :meth:`linearized_matrices`), their mass coefficients are in M. ``sparse``: M, C, G, K
        as ``scipy.sparse`` CSR matrices (True) or dense arrays (False); by default sparse above
        :data:`mrrotor.linear.SPARSE_MATRICES_DOF` DOFs (2,000), where dense copies take
        32 n^2 bytes.
        """
        from ..linear import SPARSE_MATRICES_DOF, _dense_matrices, _sparse_matrices

        if sparse is None:
            sparse = self.n_dof > SPARSE_MATRICES_DOF
        if sparse:
            return _sparse_matrices(self._core())
        return _dense_matrices(self._core())

    @property
    def nonlinear_bearings(self) -> list:
        """The bearings with a force law of their own, in the core's order (one per node): a
        contact ring at the node of a film bearing (same support) acts with that film as one
        law, and the film stands for both here."""
        return [self.bearings[i] for i in self._law_indices]

    @property
    def _law_indices(self) -> list[int]:
        """Index in ``bearings`` of each of the core's nonlinear laws (see
        ``nonlinear_bearings``)."""
        nl = [(i, b) for i, b in enumerate(self.bearings) if not isinstance(b, LinearBearing)]
        # the rule of the core's bearing::build_all (a ring joins the film at its node and support)
        films = {(b.node, b.support) for _, b in nl if b.kind != "contact"}
        return [i for i, b in nl if b.kind != "contact" or (b.node, b.support) not in films]

    @property
    def contact_rings(self) -> list:
        """The model's contact rings, in the order of ``bearings``."""
        return [b for b in self.bearings if b.kind == "contact"]

    # -- file I/O -------------------------------------------------------------------------
    def to_toml(self, path: str | Path) -> None:
        """Write the model file (TOML, SI units; see docs/model-format.md)."""
        from .io import write_toml

        write_toml(self, path)

    @classmethod
    def from_toml(cls, path: str | Path) -> Rotor:
        """Read a model file written by :meth:`to_toml` or by hand."""
        from .io import read_toml

        return read_toml(path)

    # -- analyses (implemented in their modules) -----------------------------------------
    def static_equilibrium(self, speed: float = 0.0, **kw):
        """Static equilibrium under gravity at ``speed`` (rad/s): ``xarray.Dataset`` of x, y (m)
        per node, with the linearized coefficients of every nonlinear bearing."""
        from ..linear import static_equilibrium

        return static_equilibrium(self, speed, **kw)

    def linearized_matrices(self, speed: float = 0.0) -> dict[str, np.ndarray]:
        """M, C(speed), G, K(speed): nonlinear bearings linearized about the equilibrium."""
        from ..linear import linearized_matrices

        return linearized_matrices(self, speed)

    def modal(self, speed: float = 0.0, **kw):
        """Damped modes at ``speed`` (rad/s; rpm with ``rpm=True``), sorted by frequency (see
        :mod:`mrrotor.linear`)."""
        from ..linear import modal

        return modal(self, speed, **kw)

    def campbell(self, speeds, n_modes: int = 8, **kw):
        """Campbell diagram over ``speeds`` (rad/s): an ``xarray.Dataset`` with the damped
        frequencies, damping ratios and whirl of the first ``n_modes`` modes and the 1x critical
        speeds."""
        from ..linear import campbell

        return campbell(self, speeds, n_modes=n_modes, **kw)

    def stability_threshold(self, speed_range, **kw) -> float:
        """Speed (rad/s; rpm in and out with ``rpm=True``) where the least-damped mode's damping
        ratio crosses zero."""
        from ..linear import stability_threshold

        return stability_threshold(self, speed_range, **kw)

    def linear_stability(self, speed: float):
        """Equilibrium and eigenvalues at ``speed`` (rad/s): see
        :func:`mrrotor.analysis.continuation.linear_stability`."""
        from ..analysis.continuation import linear_stability

        return linear_stability(self, speed)

    def simulate(self, speed, duration: float, dt: float, initial=None, **kw):
        """Nonlinear time response (see :func:`mrrotor.analysis.simulate.simulate`)."""
        from ..analysis.simulate import simulate

        return simulate(self, speed, duration, dt, initial=initial, **kw)

    # -- frequency response, mode shapes, ROSS models (mrrotor.linear, mrrotor.model.ross) --------
    def unbalance_response(self, speeds, nodes=None, unbalances=None, **kw):
        """Synchronous unbalance response over ``speeds`` (rad/s; rpm with ``rpm=True``) in
        the frequency domain: ``xarray.Dataset`` of amplitudes, phases and orbit axes per
        speed and node (see :func:`mrrotor.linear.unbalance_response`)."""
        from ..linear import unbalance_response

        return unbalance_response(self, speeds, nodes=nodes, unbalances=unbalances, **kw)

    def sensitivity(self, speed: float = 0.0, frequencies=None, **kw):
        """ISO 14839-3 sensitivity functions, peaks, zones and margins of every magnetic-bearing
        channel (see :func:`mrrotor.linear.sensitivity`)."""
        from ..linear import sensitivity

        return sensitivity(self, speed, frequencies, **kw)

    def mode_shapes(self, speed: float = 0.0, n_modes: int | None = 6, **kw):
        """Damped mode shapes at ``speed`` (rad/s) at the nodes and interpolated along the
        shaft (see :func:`mrrotor.linear.mode_shapes`)."""
        from ..linear import mode_shapes

        return mode_shapes(self, speed, n_modes, **kw)

    @classmethod
    def from_ross(cls, path: str | Path) -> Rotor:
        """Read a rotor saved by ROSS (``Rotor.save``, TOML or JSON), without importing ross
        (see :func:`mrrotor.model.ross.read_ross` for what maps and what is refused)."""
        from .ross import RossImportError, read_ross

        data = read_ross(path)
        try:
            return cls.model_validate(data)
        except ModelError as e:  # a value ROSS took that mrrotor refuses: name the file too
            raise RossImportError(
                f"{path}: {e.message}", field=e.field, value=e.value, reason=e.reason
            ) from None

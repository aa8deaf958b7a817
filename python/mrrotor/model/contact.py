"""The contact ring: an annular stator around the journal (a rub ring, a seal, a catcher
bearing, the wall of a journal bearing) with a penalty law, contact damping and regularised
Coulomb friction (SI units; the equations are in docs/physics.md, "Rotor-stator contact")."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from .. import _core
from .._strict import Real
from .parts import SupportIndex, _BearingBase

__all__ = ["ContactRing"]


class ContactRing(_BearingBase):
    """Contact ring of radial clearance ``clearance`` around the journal at ``node``.

    With d = (x, y) - ``offset``, r = |d|, n = d / r and the tangent t (the direction of positive
    rotation), the penetration is p = r - clearance and the force on the journal
    F = -F_n n + F_t t with F_n = max(0, k p^m + c p') (``damping`` c) or
    max(0, k p^m (1 + alpha p')) (``hunt_crossley`` alpha), zero while apart, and
    F_t = -mu F_n tanh(v_s / ``stick_velocity``), v_s = v . t + Omega R the slip velocity.

    A ring at the node of a film bearing (same node and support) acts together with the film:
    beyond ``film_eccentricity_limit`` the film's eccentricity is held there, and the ring takes
    the journal's excursion to the wall, so that a run reaching the wall goes on in contact.
    """

    kind: Literal["contact"] = "contact"
    support: SupportIndex | None = None
    """support mass the ring sits on (None: ground)"""
    clearance: Real
    """radial clearance between journal and ring, m (> 0)"""
    offset: Annotated[list[Real], Field(min_length=2, max_length=2)] = [0.0, 0.0]
    """the ring's centre relative to the bearing centre line (x, y), m"""
    stiffness: Real
    """contact stiffness k, N/m^exponent (> 0)"""
    exponent: Real = 1.0
    """exponent m of the penetration: 1 linear, 1.5 Hertz-type (in [1, 3])"""
    damping: Real = 0.0
    """linear contact damping c, N s/m (0: none)"""
    hunt_crossley: Real = 0.0
    """Hunt-Crossley damping alpha, s/m (0: none; not with ``damping``); for a coefficient of
    restitution e at impact speed v_i, alpha = 3 (1 - e) / (2 v_i)"""
    friction: Real = 0.0
    """Coulomb friction coefficient mu (>= 0)"""
    stick_velocity: Real = 1e-2
    """width of the regularised stick zone, m/s (friction tanh(v_s / v_stick) of mu F_n)"""
    radius: Real
    """radius R of the journal's surface at the ring, m (its surface speed Omega R slips)"""
    onset_fraction: Real = 1e-3
    """largest penetration at the end of the step in which a contact begins, relative to the
    clearance: the step is halved until it holds (up to the run's ``max_halvings``)"""
    film_eccentricity_limit: Real = 0.98
    """eccentricity ratio beyond which a film bearing at the same node is held, in (0, 1)"""

    def state(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> dict[str, np.ndarray]:
        """The contact's state along journal states (arrays broadcast): ``penetration`` (m,
        negative when apart), ``penetration_rate`` (m/s), ``normal_force`` (N),
        ``friction_force`` (N, along the tangent of positive rotation), ``slip_velocity``
        (m/s); each of the broadcast shape."""
        from .parts import _broadcast_states

        names = ("x", "y", "vx", "vy", "speed")
        shape, flat = _broadcast_states(names, (x, y, vx, vy, speed))
        out = _core.contact_state(self._data(), *flat)
        fields = (
            "penetration",
            "penetration_rate",
            "normal_force",
            "friction_force",
            "slip_velocity",
        )
        return {f: np.asarray(getattr(out, f)).reshape(shape) for f in fields}

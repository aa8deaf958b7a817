"""The active magnetic bearing and its feedback loop: the sensor and the controller (SI units).

Per axis (x; y the same) the pair of electromagnets pulls with
``F_x = k ((i0 + i_x)^2 / (g0 - x)^2 - (i0 - i_x)^2 / (g0 + x)^2)``, the coil currents
``i0 +- i_x`` held in ``[0, current_limit]``. The sensor gives the signal ``s = gain x`` (or
``gain vx``), optionally through ``1 / (tau s + 1)``; the controller is the transfer function
``K(s)`` from the signal to the control current, in negative feedback ``i = -K(s) s``, the same
on both axes. See docs/physics.md ("Active magnetic bearings") and docs/control.md."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from .._strict import Real
from .parts import NodeIndex, SupportIndex, _BearingBase, _Model

__all__ = ["MagneticBearing", "PIDController", "Sensor", "StateSpaceController"]


class Sensor(_Model):
    """The position (or velocity) sensor of a :class:`MagneticBearing`, one per axis."""

    measures: Literal["displacement", "velocity"] = "displacement"
    """the node's displacement (relative to the bearing's support, if any) or its velocity"""
    gain: Real = 1.0
    """signal per m (per m/s for a velocity sensor), finite and not 0; with 1 the controller's
    gains are in A/m"""
    filter_time_constant: Real | None = None
    """time constant tau of the first-order low-pass 1 / (tau s + 1), s (> 0; None: no filter)"""
    node: NodeIndex | None = None
    """the node the sensor reads (None: the bearing's node; another node: a non-collocated
    sensor)"""


class PIDController(_Model):
    """PID with a filtered derivative, K(s) = kp + ki / s + kd s / (tau_d s + 1), from the sensor
    signal to the control current (applied as i = -K(s) s)."""

    kind: Literal["pid"] = "pid"
    kp: Real
    """proportional gain, A per unit of signal (A/m with a unit sensor gain)"""
    ki: Real = 0.0
    """integral gain, A/(m s)"""
    kd: Real = 0.0
    """derivative gain, A s/m"""
    derivative_time_constant: Real
    """time constant tau_d of the derivative's filter, s (> 0)"""


class StateSpaceController(_Model):
    """A continuous state-space controller x' = A x + B s, u = C x + D s with one input (the
    sensor signal s) and one output u, the control current command (applied as i = -u), so that
    K(s) = C (s I - A)^-1 B + D. Matrices as nested lists: A n x n, B n x 1, C 1 x n, D 1 x 1
    (n = 0..64; a static gain has ``a=[], b=[], c=[[]]``)."""

    kind: Literal["state_space"] = "state_space"
    a: list[list[Real]]
    b: list[list[Real]]
    c: list[list[Real]]
    d: list[list[Real]]


Controller = Annotated[PIDController | StateSpaceController, Field(discriminator="kind")]


class MagneticBearing(_BearingBase):
    """Active magnetic bearing: one opposed pair of electromagnets per axis (x and y) with the
    bias current i0, driven by its controller from its sensor.

    About the centre the pair is ``F = ks x + ki i`` with ``ks = 4 k i0^2 / g0^3`` (a negative
    stiffness, -ks in K) and ``ki = 4 k i0 / g0^2``. The linear closed-loop analyses
    (:func:`mrrotor.modal`, :func:`mrrotor.campbell`, :func:`mrrotor.unbalance_response`,
    :func:`mrrotor.sensitivity`) take it; the time loop does not yet (a model error that says
    so). ``sampling_period`` (with a zero-order hold) and ``delay`` enter the linear analyses as
    a Pade approximant of the delay ``delay + sampling_period / 2``.
    """

    kind: Literal["magnetic"] = "magnetic"
    support: SupportIndex | None = None
    """support mass the stator sits on (None: ground)"""
    air_gap: Real
    """nominal air gap g0, m"""
    bias_current: Real
    """bias current i0, A, in (0, current_limit)"""
    force_constant: Real
    """k of F = k i^2 / g^2, N m^2/A^2"""
    current_limit: Real
    """largest coil current, A: the currents i0 +- i are held in [0, current_limit]"""
    sensor: Sensor = Sensor()
    controller: Controller
    sampling_period: Real | None = None
    """sampling period of a digital controller with zero-order hold, s (None: continuous)"""
    delay: Real = 0.0
    """delay from the sensor signal to the control current, s"""

    def force(self, x, y, vx=0.0, vy=0.0, speed=0.0, current=None):  # type: ignore[override]
        """Not the film interface: use :meth:`magnetic_force` (a magnetic bearing's force depends
        on its control currents, not on a velocity or a speed)."""
        from ..errors import ModelError

        reason = "a magnetic bearing's force depends on its control currents: use magnetic_force"
        raise ModelError(
            f"kind = magnetic: {reason}", field="kind", value="magnetic", reason=reason
        )

    def jacobian(self, x, y, vx=0.0, vy=0.0, speed=0.0, current=None):  # type: ignore[override]
        """Not the film interface: use :meth:`magnetic_force` (see :meth:`force`)."""
        return self.force(x, y, vx, vy, speed, current)

    def magnetic_force(self, x: float, y: float, ix: float = 0.0, iy: float = 0.0):
        """The force on the journal (N) at (x, y) (m) from the centre with the control currents
        (ix, iy) (A), and its derivatives: (force (2,), d/d(x, y) (2, 2) N/m, d/d(ix, iy)
        (2, 2) N/A) as numpy arrays."""
        import numpy as np

        from .. import _core

        f, dq, di = _core.magnetic_force(self._data(), float(x), float(y), float(ix), float(iy))
        return np.asarray(f), np.asarray(dq), np.asarray(di)

    @property
    def linearization(self) -> tuple[float, float]:
        """(ks, ki): N/m (the law's stiffness about the centre; -ks enters K) and N/A."""
        from .. import _core

        return _core.magnetic_linearization(self._data())


MagneticBearing.model_rebuild()

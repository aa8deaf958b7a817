"""Speeds as the linear analyses take them: rad/s or rpm, finite, in bounded arrays."""

from __future__ import annotations

import numpy as np

from .. import _bounds as bounds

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

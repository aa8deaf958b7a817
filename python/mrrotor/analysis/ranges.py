"""Default parameter ranges of a continuation, chosen from the model (the command line's
``mrrotor continue`` without ``--start`` and ``--stop``).

In the speed: the linear stability of the static equilibrium on a coarse logarithmic grid of
speeds gives the first critical speed (the lowest lightly damped mode, damping ratio below
:data:`RESONANT_DAMPING`, crossing the 1x line) and the whirl threshold (the first speed where
the equilibrium is unstable, bisected between the scan's speeds); the range runs from half the
lower to 1.5 times the higher of the two, which puts both inside it. In a model parameter: half
to 1.5 times its value in the model.
"""

from __future__ import annotations

import warnings

import numpy as np

from .. import _bounds as bounds
from ..errors import ModelError, ModelWarning, MrrotorError
from .params import get_parameter

SCAN = (20.0, 5000.0, 24)
"""(lowest, highest speed in rad/s, number of speeds) of the logarithmic scan."""
RESONANT_DAMPING = 0.3
"""Damping ratio below which a mode counts for a critical speed (an amplification factor
1 / (2 zeta) above about 1.7)."""
LOW, HIGH = 0.5, 1.5
"""The range runs from LOW x the lower to HIGH x the higher feature (speed or value)."""


def _features(rotor) -> tuple[float | None, float | None]:
    """(first critical speed, whirl threshold) in rad/s within the scan, None where not found."""
    from .continuation import linear_stability

    speeds = np.geomspace(SCAN[0], SCAN[1], SCAN[2])
    lowest, unstable = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        for w in speeds:
            try:
                ls = linear_stability(rotor, float(w))
            except MrrotorError:  # no equilibrium at this speed (a film at low speed)
                lowest.append(np.nan)
                unstable.append(False)
                continue
            lam = ls.eigenvalues
            osc = lam[lam.imag > 0]
            zeta = -osc.real / np.abs(osc)
            resonant = osc.imag[zeta < RESONANT_DAMPING]
            lowest.append(float(resonant.min()) if resonant.size else np.nan)
            unstable.append(not ls.stable)
    lows = np.asarray(lowest)
    critical = None
    for i in range(1, speeds.size):  # the lowest mode's frequency falls below the 1x line
        a, b = lows[i - 1] - speeds[i - 1], lows[i] - speeds[i]
        if np.isfinite(a) and np.isfinite(b) and a > 0 >= b:
            critical = float(speeds[i - 1] + a / (a - b) * (speeds[i] - speeds[i - 1]))
            break
    first = next((i for i, u in enumerate(unstable) if u), None)
    threshold = None if first is None else float(speeds[first])
    if first is not None and first > 0 and np.isfinite(lows[first - 1]):
        # the scan only brackets the threshold (its speeds are 30 % apart): bisected to 1e-4
        from ..linear import stability_threshold

        lo, hi = float(speeds[first - 1]), float(speeds[first])
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ModelWarning)
                threshold = stability_threshold(rotor, (lo, hi), n_scan=2, xtol=1e-4)
        except MrrotorError:  # no sign change of the least damped mode between the two
            pass
    return critical, threshold


def speed_range(rotor) -> tuple[float, float, str]:
    """(start, stop, how) of a speed continuation of ``rotor`` (rad/s); ``how`` says how they
    were chosen."""
    critical, threshold = _features(rotor)
    found = [v for v in (critical, threshold) if v is not None]
    parts = []
    if critical is not None:
        parts.append(f"first critical speed about {critical:.4g} rad/s")
    if threshold is not None:
        parts.append(f"whirl threshold about {threshold:.4g} rad/s")
    if not found:
        lo, hi = SCAN[0], SCAN[1]
        how = (
            f"no critical speed or whirl threshold between {lo:g} and {hi:g} rad/s: the "
            "range of that scan"
        )
        return lo, hi, how
    lo = max(LOW * min(found), SCAN[0] / 2)
    hi = HIGH * max(found)
    return lo, hi, " and ".join(parts) + f": {LOW:g} x the lower to {HIGH:g} x the higher"


def parameter_range(rotor, parameter: str) -> tuple[float, float, str]:
    """(start, stop, how) of a continuation in the model parameter ``parameter``."""
    value = get_parameter(rotor, parameter)
    if isinstance(value, bool) or not isinstance(value, float):
        raise bounds.bad("parameter", parameter, "is not a real number that can be continued")
    if value == 0:
        reason = "is 0 in the model: give the range with --start and --stop"
        raise ModelError(
            f"parameter = {parameter!r} {reason}",
            field="parameter",
            value=repr(parameter),
            reason=reason,
        )
    lo, hi = sorted((LOW * value, HIGH * value))
    return lo, hi, f"{LOW:g} to {HIGH:g} times its value in the model ({value:.6g})"

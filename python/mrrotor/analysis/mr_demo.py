"""The MR-damper demonstration: run-ups of :func:`mrrotor.examples.mr_damper_rotor` without and
with coil current and with two current schedules, and their figures of merit.

Why the schedules differ: the coil current stiffens and damps the damper films, which moves the
first critical speed up (about 31 -> 54 Hz at 1 A) and lowers its peak. The schedule
``window`` switches the coil on below the low (0 A) critical speed and off again where the 0 A
and 1 A response curves cross between the two peaks: through the window the rotor runs on the
stiff, well damped supports (their critical still ahead), above it on the soft supports (their
critical behind), so it meets neither resonance and the coil is on for part of the run only.
The reverse (``outside``: on outside the window, off through it) passes the 0 A critical
undamped and is the worst choice.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import examples
from .diagrams import run_up
from .simulate import CurrentBySpeed

HZ = 2 * np.pi
#: the demo's speed range (Hz) and coil current (A)
START_HZ, END_HZ, CURRENT = 15.0, 75.0, 1.0


def figures(ru) -> dict:
    """Critical speed (Hz: the speed of the largest smoothed disk amplitude) and peak amplitude
    (um, half peak-to-peak, smoothed) of a run-up."""
    amp = ru.amplitude_y_smooth.values
    k = int(np.argmax(amp))
    return {"critical_hz": float(ru.speed.values[k] / HZ), "peak_um": float(amp[k] * 1e6)}


def crossover_hz(off, on) -> float:
    """Speed (Hz) between the two peaks where the 0 A and 1 A response curves cross."""
    w = np.linspace(off.speed.values[0], off.speed.values[-1], 2001)
    a0 = np.interp(w, off.speed.values, off.amplitude_y_smooth.values)
    a1 = np.interp(w, on.speed.values, on.amplitude_y_smooth.values)
    lo, hi = figures(off)["critical_hz"] * HZ, figures(on)["critical_hz"] * HZ
    inside = (w > lo) & (w < hi)
    if not inside.any():
        return 0.5 * (lo + hi) / HZ
    d = a1[inside] - a0[inside]
    k = int(np.argmax(d > 0)) if (d > 0).any() else int(np.argmin(np.abs(d)))
    return float(w[inside][k] / HZ)


def damper_demo(quick: bool = False, progress: bool = False) -> tuple[dict, dict]:
    """Run-ups (``{case: Dataset}``) and figures of merit of the MR-damper demonstration.

    Cases: ``off`` (0 A), ``on`` (1 A), ``window`` (1 A from 70 % of the 0 A critical speed to
    the crossover speed of the first two runs, 0 A elsewhere) and ``outside`` (the reverse). A
    linear speed ramp of 15..75 Hz over 6 s (``quick``: 2 s with fewer steps per revolution),
    disk response at node 5.
    """
    rotor = examples.mr_damper_rotor()
    duration, spr = (2.0, 32) if quick else (6.0, 64)

    def run(currents):
        ru = run_up(
            rotor,
            START_HZ * HZ,
            END_HZ * HZ,
            duration,
            node=5,
            steps_per_rev=spr,
            progress=progress,
            partial_ok=True,
            currents=currents,
        )
        sched = currents if isinstance(currents, CurrentBySpeed) else None
        cur = sched.current_at(0.0, ru.speed.values) if sched else np.full(ru.speed.size, currents)
        ru["coil_current"] = ("speed", np.asarray(cur, dtype=float), {"units": "A"})
        return ru

    runs = {"off": run(0.0), "on": run(CURRENT)}
    fx = crossover_hz(runs["off"], runs["on"])
    fon = 0.7 * figures(runs["off"])["critical_hz"]
    half = 0.5  # Hz: the coil current changes over 1 Hz around each switch speed
    sw = tuple(HZ * f for f in (fon - half, fon + half, fx - half, fx + half))
    runs["window"] = run(CurrentBySpeed(speeds=sw, currents=(0.0, CURRENT, CURRENT, 0.0)))
    runs["outside"] = run(CurrentBySpeed(speeds=sw, currents=(CURRENT, 0.0, 0.0, CURRENT)))
    merit: dict[str, Any] = {name: figures(ru) for name, ru in runs.items()}
    base = merit["off"]
    for m in merit.values():
        m["critical_change_pct"] = 100 * (m["critical_hz"] / base["critical_hz"] - 1)
        m["peak_change_pct"] = 100 * (m["peak_um"] / base["peak_um"] - 1)
    merit["switch_on_hz"], merit["switch_off_hz"] = fon, fx
    for name, ru in runs.items():
        ru.attrs["case"] = name
        ru.attrs["switch_hz"] = [fon, fx]
        if ru.attrs.get("error"):
            merit[name]["error"] = ru.attrs["error"]
    return runs, merit

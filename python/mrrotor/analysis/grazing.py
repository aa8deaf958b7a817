"""Continuation through contact: a forced orbit that grows onto a contact ring grazes it (the
orbit touches the ring at one point, or, for a circular orbit in a centred ring, everywhere at
once). The force law's derivative jumps there (the ring's stiffness switches on), so the branch
has a corner and the arclength continuation loses it. Here the lost end of such a branch is
recognised as a grazing (the orbit's largest penetration is within ``GRAZING_TOLERANCE`` of the
ring's clearance), reported as a special point of kind ``"grazing"``, and the branch continued
on the far side from the grazing orbit (di Bernardo et al. 2008, Piecewise-smooth Dynamical
Systems, ch. 8: grazing of periodic orbits).
"""

from __future__ import annotations

import numpy as np

GRAZING_TOLERANCE = 1e-2
"""Largest |penetration| of the orbit at a branch's lost end, relative to the ring's clearance,
at which the end is a grazing."""

PAST_GRAZING = 1e-3
"""The step past a grazing, relative to the continuation's range, at which the branch on the
far side starts."""


def orbit_penetration(rotor, state: np.ndarray, speed: float, steps: int) -> dict[int, float]:
    """The largest penetration (m; negative: apart) over one revolution of the forced orbit
    from ``state`` = (q, v) at shaft angle 0 at ``speed`` (rad/s), ``steps`` steps, at every
    contact ring on ground (by its index in ``rotor.bearings``)."""
    rings = [
        (i, b) for i, b in enumerate(rotor.bearings) if b.kind == "contact" and b.support is None
    ]
    if not rings:
        return {}
    n = rotor.n_dof
    q, v = np.asarray(state[:n], float), np.asarray(state[n : 2 * n], float)
    dt = 2 * np.pi / abs(speed) / steps
    opts = {
        "duration": steps * dt,
        "dt": dt,
        "nodes": sorted({b.node for _, b in rings}),
        "decimation": 1,
        "velocities": False,
    }
    profile = {"kind": "constant", "speed": float(speed)}
    out = rotor._core().simulate(profile, opts, (0.0, 0.0, q, v))
    if out.error is not None:
        return {}
    rec = np.asarray(out.q)
    col = {d: j for j, d in enumerate(out.dofs)}
    result = {}
    for i, b in rings:
        x = rec[:, col[rotor.dof(b.node, "x")]]
        y = rec[:, col[rotor.dof(b.node, "y")]]
        result[i] = float(np.max(b.state(x, y)["penetration"]))
    return result


def grazing_end(
    model_at, kind: str, multiple: int, parameter, state, steps_per_rev: int, speed_of
) -> tuple[int, float] | None:
    """(ring, penetration in m) when the last point of a forced one-revolution branch (its
    ``kind``, ``multiple``, ``parameter`` values and ``state`` rows) is an orbit that grazes a
    contact ring, else None. ``model_at(p)`` is the rotor and ``speed_of(p)`` the running speed
    at a parameter value."""
    parameter = np.asarray(parameter, float)
    if kind != "forced" or int(multiple) != 1 or parameter.size < 2:
        return None
    p = float(parameter[-1])
    model = model_at(p)
    pen = orbit_penetration(model, np.asarray(state)[-1], speed_of(p), steps_per_rev)
    near = [
        (i, g) for i, g in pen.items() if abs(g) <= GRAZING_TOLERANCE * model.bearings[i].clearance
    ]
    return min(near, key=lambda t: abs(t[1])) if near else None

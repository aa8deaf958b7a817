"""Figures of rotor-stator contact: the orbit inside its ring, and the contact forces."""

from __future__ import annotations

import numpy as np

from ._common import UM, _speed_text, _style, plt


def _ring(rotor, ring: int):
    from .. import _bounds as bounds

    ring = bounds.whole("ring", ring, 0, len(rotor.bearings) - 1)
    spec = rotor.bearings[ring]
    if spec.kind != "contact":
        raise bounds.bad("ring", ring, f"bearings[{ring}] is a {spec.kind} bearing, not a ring")
    return spec


def contact_orbit(ds, rotor, ring: int, ax=None, last_revs: float | None = None):
    """The orbit (um) at the node of contact ring ``ring`` (its index in ``rotor.bearings``)
    with the ring's circle (its clearance about its offset centre), the film's clearance circle
    when a film bearing shares the node, and the samples in contact marked."""
    spec = _ring(rotor, ring)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120)
    d = ds.sel(node=spec.node)
    if last_revs is not None:
        d = d.where(d.phi >= float(d.phi[-1]) - 2 * np.pi * last_revs, drop=True)
    x, y = d.x.values, d.y.values
    ax.plot(x * UM, y * UM, lw=1.0, label="orbit")
    t = np.linspace(0, 2 * np.pi, 361)
    ox, oy = spec.offset
    c = spec.clearance
    ax.plot((ox + c * np.cos(t)) * UM, (oy + c * np.sin(t)) * UM, "k-", lw=1.2, label="ring")
    films = [
        b
        for b in rotor.bearings
        if b.node == spec.node and b.kind not in ("contact", "linear") and hasattr(b, "clearance")
    ]
    for b in films:
        ax.plot(
            b.clearance * np.cos(t) * UM,
            b.clearance * np.sin(t) * UM,
            "k--",
            lw=0.7,
            label=f"{b.kind} film clearance",
        )
    if "contact_penetration" in d and ring in d.ring.values:
        touching = d.contact_penetration.sel(ring=ring).values > 0
        if touching.any():
            ax.plot(x[touching] * UM, y[touching] * UM, "r.", ms=2, label="in contact")
    title = f"orbit in the contact ring at node {spec.node}"
    if "speed" in d.coords and d.speed.size:
        title += f"\n{_speed_text(float(np.mean(d.speed.values)))}"
    ax.set_xlabel("x [um] (horizontal)")
    ax.set_ylabel("y [um] (vertical, up)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    return _style(ax).figure


def contact_forces(ds, rotor, ring: int, ax=None):
    """The normal and friction forces (N) of contact ring ``ring`` against time (the response
    must record the ring's node with ``velocities=True``)."""
    spec = _ring(rotor, ring)
    if "contact_normal_force" not in ds or ring not in ds.ring.values:
        from .. import _bounds as bounds

        why = f"no contact forces of the ring at node {spec.node} (record it with velocities=True)"
        raise bounds.bad("ring", ring, why)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    d = ds.sel(ring=ring)
    ax.plot(ds.time, d.contact_normal_force, lw=0.9, label="normal force")
    ax.plot(ds.time, d.contact_friction_force, lw=0.9, label="friction force")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.set_title(f"contact ring at node {spec.node}", fontsize=10)
    ax.legend(fontsize=8)
    return _style(ax).figure

"""Rotor-stator contact in a simulated response: the contact rings' state along the run, and the
classification of a steady response as no contact, partial rub, full annular rub or dry whip.

The regimes follow the rub literature (Muszynska 1989, "Rotor-to-stationary element rub-related
vibration phenomena in rotating machinery", Shock Vib. Dig. 21; Choy & Padovan 1987, J. Sound
Vib. 113; Jiang & Ulbrich 2005, J. Sound Vib. 283):

* **no contact**: the journal stays inside the ring;
* **partial rub**: contact in bursts, ``impacts_per_revolution`` onsets a revolution;
* **full annular rub**: the journal stays on the ring and whirls forward (with the rotation),
  synchronous for an unbalance-driven rub;
* **dry whip**: the journal stays on the ring and whirls backward, driven by the friction
  (rolling without slip gives a whirl speed of Omega R / delta, dry whip locks onto a natural
  frequency of the rotor-stator system).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..errors import ModelError

CONTACT_REGIMES = ("no contact", "partial rub", "full annular rub", "dry whip")

FULL_CONTACT = 0.99
"""Fraction of the samples in contact above which the journal counts as staying on the ring."""


def add_contact_state(ds: xr.Dataset, rotor) -> xr.Dataset:
    """``ds`` with the state of every contact ring on ground whose node it records, over
    (time, ring): ``contact_penetration`` (m, negative when apart) and, when the velocities are
    recorded, ``contact_normal_force``, ``contact_friction_force`` (N) and
    ``contact_slip_velocity`` (m/s). The coordinate ``ring`` is the ring's index in
    ``rotor.bearings``. A ring on a support mass is left out (its relative motion is not in the
    record: evaluate :meth:`mrrotor.ContactRing.state` on it)."""
    rings = [
        (i, b)
        for i, b in enumerate(rotor.bearings)
        if b.kind == "contact" and b.support is None and b.node in ds.node.values
    ]
    if not rings:
        return ds
    velocities = "vx" in ds and "vy" in ds
    # without velocities only the penetration is known (the forces need the rates)
    units = {"penetration": "m"}
    if velocities:
        units.update(normal_force="N", friction_force="N", slip_velocity="m/s")
    speed = np.asarray(ds.speed.values, dtype=float)
    out: dict[str, list[np.ndarray]] = {n: [] for n in units}
    for _, ring in rings:
        at = {"node": ring.node}
        x, y = ds.x.sel(at).values, ds.y.sel(at).values
        if velocities:
            vx, vy = ds.vx.sel(at).values, ds.vy.sel(at).values
        else:
            vx = vy = np.zeros_like(x)
        state = ring.state(x, y, vx, vy, speed)
        for n in units:
            out[n].append(state[n])
    data = {
        f"contact_{n}": (("time", "ring"), np.stack(v, 1), {"units": units[n]})
        for n, v in out.items()
    }
    return ds.assign(data).assign_coords(ring=[i for i, _ in rings])


@dataclass(frozen=True)
class ContactRegime:
    """The contact regime of a steady response at one ring (see the module's docstring).

    ``contact_fraction``: the fraction of the samples in contact; ``impacts_per_revolution``:
    the onsets of contact per shaft revolution; ``whirl_ratio``: the orbit's mean whirl speed
    about its own centre over the shaft speed (1 synchronous forward, negative backward);
    ``max_penetration`` (m) and ``max_normal_force`` (N, NaN without recorded velocities);
    ``revolutions``: the revolutions analysed."""

    regime: str
    contact_fraction: float
    impacts_per_revolution: float
    whirl_ratio: float
    max_penetration: float
    max_normal_force: float
    revolutions: float


def contact_regime(ds: xr.Dataset, rotor, ring: int | None = None, last_revs: float = 20.0):
    """Classify the last ``last_revs`` revolutions of a simulated response ``ds`` (from
    :func:`mrrotor.simulate`, recording the ring's node) at contact ring ``ring`` (its index
    in ``rotor.bearings``; None: the rotor's only ring). Returns a :class:`ContactRegime`."""
    if not isinstance(ds, xr.Dataset):
        raise bounds.bad("ds", ds, "expected the Dataset of mrrotor.simulate")
    rings = [i for i, b in enumerate(rotor.bearings) if b.kind == "contact"]
    if not rings:
        raise bounds.bad("ring", ring, "the rotor has no contact ring")
    if ring is None:
        if len(rings) > 1:
            raise bounds.bad("ring", ring, f"the rotor has {len(rings)} rings ({rings}): name one")
        ring = rings[0]
    ring = bounds.whole("ring", ring, 0, len(rotor.bearings) - 1)
    if ring not in rings:
        raise bounds.bad("ring", ring, f"bearings[{ring}] is not a contact ring (rings: {rings})")
    last_revs = bounds.positive("last_revs", last_revs, "revolutions")
    spec = rotor.bearings[ring]
    if "contact_penetration" not in ds or ring not in ds.ring.values:
        ds = add_contact_state(ds, rotor)
    if "contact_penetration" not in ds or ring not in ds.ring.values:
        why = f"the response does not record node {spec.node} of the ring (or it is on a support)"
        raise bounds.bad("ring", ring, why)
    phi = np.asarray(ds.phi.values, dtype=float)
    keep = phi >= phi[-1] - 2 * np.pi * last_revs
    revs = float((phi[-1] - phi[keep][0]) / (2 * np.pi))
    if revs <= 0:
        raise ModelError(
            "the response covers no revolution (a shaft at rest): no contact regime",
            field="ds",
        )
    pen = ds.contact_penetration.sel(ring=ring).values[keep]
    touching = pen > 0
    fraction = float(np.mean(touching))
    onsets = int(np.count_nonzero(touching[1:] & ~touching[:-1]))
    # the whirl about the orbit's own centre (a partial rub's orbit need not enclose the ring's)
    x = ds.x.sel(node=spec.node).values[keep]
    y = ds.y.sel(node=spec.node).values[keep]
    theta = np.unwrap(np.arctan2(y - y.mean(), x - x.mean()))
    whirl = float((theta[-1] - theta[0]) / (phi[keep][-1] - phi[keep][0]))
    normal = (
        float(np.max(ds.contact_normal_force.sel(ring=ring).values[keep]))
        if "contact_normal_force" in ds
        else float("nan")
    )
    if not touching.any():
        regime = "no contact"
    elif fraction < FULL_CONTACT:
        regime = "partial rub"
    elif whirl > 0:
        regime = "full annular rub"
    else:
        regime = "dry whip"
    return ContactRegime(
        regime=regime,
        contact_fraction=fraction,
        impacts_per_revolution=onsets / revs,
        whirl_ratio=whirl,
        max_penetration=float(np.max(pen)),
        max_normal_force=normal,
        revolutions=revs,
    )

"""The worked example of docs/contact.md: the built-in rub rotor (``mr.examples.rub_rotor()``,
a Jeffcott rotor with a contact ring around its disk) in its four contact regimes, their orbits
in the ring and the contact forces, and the dry-whip closed form the docs quote.

    python benches/contact_figure.py [--out docs/img/contact_regimes.png]

Prints one line per case (its regime, contact fraction, impacts per revolution, whirl ratio and
largest normal force) and the dry-whip closed form; tests/test_docs_contact.py runs ``cases``
and ``dry_whip`` and checks that docs/contact.md quotes what they print.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import mrrotor as mr
from mrrotor import plots

RING = 2  # the ring's index in the rub rotor's bearings
STEPS = 256  # per revolution
CASES = {
    # name: (speed rad/s, ring fields)
    "no contact": (100.0, dict(clearance=2e-4)),
    "partial rub": (100.0, dict(offset=[8e-5, 0.0], clearance=1.5e-4)),
    "full annular rub": (100.0, dict()),
    "dry whip": (300.0, dict(friction=0.1)),
}


def case(speed: float, revs: int = 300, **ring):
    """The rub rotor with its ring's fields changed by ``ring``, run ``revs`` revolutions at
    ``speed`` from rest: (rotor, response, regime of the last 20 revolutions)."""
    data = mr.examples.rub_rotor().model_dump()
    data["bearings"][RING].update(ring)
    rotor = mr.Rotor.model_validate(data)
    dt = 2 * np.pi / speed / STEPS
    ds = rotor.simulate(speed, revs * 2 * np.pi / speed, dt, nodes=[1], velocities=True)
    return rotor, ds, mr.contact_regime(ds, rotor, ring=RING, last_revs=20)


def line(name: str, c) -> str:
    return (
        f"{name}: {c.regime}, in contact {100 * c.contact_fraction:.1f} % of the time, "
        f"{c.impacts_per_revolution:.2f} impacts/rev, whirl {c.whirl_ratio:+.4f} x speed, "
        f"max normal force {c.max_normal_force:.4g} N"
    )


def cases(revs: int = 300) -> dict:
    """Every case of ``CASES``: name -> (rotor, response, regime)."""
    return {name: case(w, revs, **ring) for name, (w, ring) in CASES.items()}


def dry_whip(speed: float = 300.0) -> dict[str, float]:
    """The closed form of dry whip on the rub rotor at ``speed`` (rad/s): rolling without slip
    (w_b R = W R_s) with the radial balance (k - m w_b^2) R + kc (R - delta) = 0, and the least
    friction that carries the damping's tangential force, mu_min = c w_b R / (kc (R - delta))."""
    rotor = mr.examples.rub_rotor()
    ring = rotor.bearings[RING]
    m, delta, kc, rs = rotor.disks[0].mass, ring.clearance, ring.stiffness, ring.radius
    K = np.asarray(rotor.matrices()["K"])
    unit = np.zeros(K.shape[0])
    j = rotor.dof(1, "x")
    unit[j] = 1.0
    k = 1.0 / np.linalg.solve(K, unit)[j]
    c = rotor.damping_beta * k
    b = kc * delta / (speed * rs)
    wb = (-b + np.sqrt(b * b + 4 * m * (k + kc))) / (2 * m)
    radius = speed * rs / wb
    return {
        "k": k,
        "whirl": wb,
        "radius": radius,
        "mu_min": c * wb * radius / (kc * (radius - delta)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/contact_regimes.png", help="figure (png)")
    args = ap.parse_args()
    runs = cases()
    for name, (_, _, c) in runs.items():
        print(line(name, c))
    w = dry_whip()
    print(
        f"dry whip closed form at 300 rad/s: k = {w['k']:.1f} N/m, whirl {w['whirl']:.2f} rad/s "
        f"(ratio {-w['whirl'] / 300:+.4f}), radius {w['radius'] * 1e3:.3f} mm, "
        f"mu_min = {w['mu_min']:.4f}"
    )
    fig, axes = plots.plt.subplots(2, 4, figsize=(16, 7.5), dpi=110)
    for col, (name, (rotor, ds, _)) in enumerate(runs.items()):
        plots.contact_orbit(ds, rotor, RING, ax=axes[0, col], last_revs=5)
        axes[0, col].set_title(name, fontsize=10)
        last = ds.isel(time=slice(-4 * STEPS, None))
        plots.contact_forces(last, rotor, RING, ax=axes[1, col])
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

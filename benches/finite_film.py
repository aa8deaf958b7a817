"""The finite film on the paper's Table 1 rotor: the force table against direct solves (whirl
threshold, a steady orbit under misalignment, the time per step) and the two cavitation models
against the short bearing. Run from the repository: ``python benches/finite_film.py``
(``--quick``: shorter orbits). Prints one table; every figure of a row comes from the same run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import mrrotor as mr
from mrrotor.analysis.sweep import bifurcation


def orbit(rotor, speed, revs, steps_per_rev):
    t0 = time.perf_counter()
    ds = bifurcation(
        rotor,
        "couplings[0].radial_offset",
        [10e-6],
        speed=speed,
        node=0,
        progress=False,
        transient_revs=revs,
        record_revs=4,
        steps_per_rev=steps_per_rev,
        trace_per_rev=64,
    )
    seconds = time.perf_counter() - t0
    x, y = ds.trace_x.values[0], ds.trace_y.values[0]
    steps = (revs + 4) * steps_per_rev
    return x, y, str(ds.regime.values[0]), steps / seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    revs = 20 if args.quick else 60
    base = mr.examples.misaligned_rotor()
    rows = []
    ref = None
    for label, film, kw in [
        ("short", "short", {}),
        ("finite reynolds, table", "finite", {"table": "auto"}),
        ("finite reynolds, direct", "finite", {"table": "off"}),
        ("finite gumbel, table", "finite", {"cavitation": "gumbel", "table": "auto"}),
        ("finite gumbel, direct", "finite", {"cavitation": "gumbel", "table": "off"}),
    ]:
        rotor = mr.examples.with_film(base, film, **kw)
        t0 = time.perf_counter()
        th = rotor.stability_threshold((50.0, 2000.0))
        t_th = time.perf_counter() - t0
        x, y, regime, rate = orbit(rotor, 100.0, revs, 128)
        if label.endswith("direct") and ref is not None:
            dev = np.hypot(x - ref[0], y - ref[1]).max() / np.ptp(ref[1])
        else:
            dev = float("nan")
        if label.endswith("table"):
            ref = (x, y)
        rows.append(
            (label, th, t_th, 1e6 * np.ptp(x), 1e6 * np.ptp(y), 1e6 * y.mean(), regime, rate, dev)
        )
    print(
        f"{'film':26s} {'threshold':>10s} {'[s]':>6s} {'x pp um':>8s} {'y pp um':>8s} "
        f"{'y mean um':>9s} {'regime':>9s} {'steps/s':>9s} {'orbit dev':>9s}"
    )
    for r in rows:
        print(
            f"{r[0]:26s} {r[1]:10.2f} {r[2]:6.1f} {r[3]:8.3f} {r[4]:8.3f} {r[5]:9.2f} "
            f"{r[6]:>9s} {r[7]:9.0f} {r[8]:9.2e}"
        )
    print(
        "orbit dev: largest distance between the table's and the direct solve's orbit of "
        "bearing 1 (100 rad/s, 10 um radial offset), relative to the orbit's peak-to-peak y"
    )


if __name__ == "__main__":
    main()

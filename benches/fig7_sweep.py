"""Benchmark of the paper's Fig. 7 sweep: the Table 1 rotor at 500 rad/s, radial misalignment
0.1-12 um, steady responses (300 revolutions of transient, 64 recorded, 256 steps each).

    python benches/fig7_sweep.py [--points 120] [--efficiency-points 16]

Prints the wall time of the full sweep on all cores and the parallel efficiency
t(1 thread) / (n * t(n threads)) measured on a subset in the same run.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

import mrrotor as mr

warnings.filterwarnings("ignore", category=mr.ModelWarning)

SETTINGS = dict(transient_revs=300, record_revs=64, steps_per_rev=256)


def sweep(n, threads, batch=None):
    rotor = mr.examples.misaligned_rotor()
    vals = np.linspace(0.1e-6, 12e-6, n)
    t = time.perf_counter()
    ds = mr.bifurcation(
        rotor,
        "couplings[0].radial_offset",
        vals,
        speed=500.0,
        node=0,
        threads=threads,
        batch_size=batch,
        progress=False,
        **SETTINGS,
    )
    return time.perf_counter() - t, ds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=120)
    ap.add_argument("--efficiency-points", type=int, default=16)
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    t_full, ds = sweep(args.points, 0)
    steps = args.points * (SETTINGS["transient_revs"] + SETTINGS["record_revs"]) * 256
    print(
        f"Fig. 7 sweep, {args.points} points on {cores} cores: {t_full:.1f} s "
        f"({steps / t_full / 1e6:.2f} M steps/s in all)"
    )
    m = args.efficiency_points
    t1, a = sweep(m, 1, batch=m)
    tn, b = sweep(m, cores, batch=m)
    same = np.array_equal(a.x.values, b.x.values, equal_nan=True)
    print(
        f"{m} points: 1 thread {t1:.2f} s, {cores} threads {tn:.2f} s -> parallel efficiency "
        f"{t1 / (cores * tn) * 100:.0f} % (results identical: {same})"
    )


if __name__ == "__main__":
    main()

"""Continuation against brute force on the paper's Table 1 rotor (2 um coupling offset), speed
100-1000 rad/s, 256 steps per revolution, both measured in one run (the machine is noisy: the
ratio is the figure to quote).

    python benches/bench_continuation.py [--values 91]

Prints the time of the periodic branch by continuation (points, special points) and of
``mr.bifurcation`` over the same range (default settings: 200 transient and 64 recorded
revolutions per value) on the same cores.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import mrrotor as mr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--values", type=int, default=91, help="values of the brute-force sweep")
    ap.add_argument("--threads", type=int, default=0, help="threads of the sweep (0: all)")
    args = ap.parse_args()
    rotor = mr.examples.misaligned_rotor()
    rotor.couplings[0].radial_offset = 2e-6
    t0 = time.perf_counter()
    res = mr.continuation(rotor, "speed", 100.0, 1000.0, node=4, progress=False)
    t_cont = time.perf_counter() - t0
    b = res.branches[0]
    print(
        f"continuation: {b.sizes['point']} points in {t_cont:.2f} s "
        f"({1e3 * t_cont / b.sizes['point']:.1f} ms per point); {b.attrs['end']}"
    )
    for s in res.special_points:
        print(f"  {s.kind} at {s.parameter:.10g} rad/s (branch {s.branch})")
    t0 = time.perf_counter()
    ds = mr.bifurcation(
        rotor,
        "speed",
        np.linspace(100.0, 1000.0, args.values),
        node=4,
        progress=False,
        threads=args.threads,
    )
    t_bif = time.perf_counter() - t0
    print(f"bifurcation: {ds.value.size} values in {t_bif:.2f} s")
    print(f"ratio bifurcation / continuation: {t_bif / t_cont:.1f}")


if __name__ == "__main__":
    main()

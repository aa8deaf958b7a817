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

from continuation_figure import OFFSET, brute_force, sweep_arguments, table1_rotor

import mrrotor as mr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sweep_arguments(ap)
    args = ap.parse_args()
    rotor = table1_rotor(OFFSET)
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
    ds, t_bif = brute_force(rotor, 4, args)
    print(f"bifurcation: {ds.value.size} values in {t_bif:.2f} s")
    print(f"ratio bifurcation / continuation: {t_bif / t_cont:.1f}")


if __name__ == "__main__":
    main()

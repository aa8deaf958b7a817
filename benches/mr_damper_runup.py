"""Cost of the MR damper in the time loop, measured in one run (ratios: the machine is noisy).

    python benches/mr_damper_runup.py [--duration 1.0]

Model: mr.examples.mr_damper_rotor() (44 DOFs, two squeeze-film dampers with a saturating
magnetic circuit), run up 15 -> 75 Hz at 64 steps per revolution: at 0 A (the Newtonian film
closed form), at 1 A (the MR film: quadrature split at the yield switch points, about 40
circuit solves per call) and with a current schedule by speed (the same, plus a table look-up
per step). Prints wall time per step and the ratios to the 0 A run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import mrrotor as mr


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1.0, help="ramp duration, s")
    args = p.parse_args()
    rotor = mr.examples.mr_damper_rotor()
    w0, w1 = 2 * np.pi * 15, 2 * np.pi * 75
    dt = 2 * np.pi / (w1 * 64)
    ramp = mr.Ramp(start_speed=w0, end_speed=w1, start_time=0.0, end_time=args.duration)
    cases = {
        "0 A": 0.0,
        "1 A": 1.0,
        "schedule": mr.CurrentBySpeed(speeds=(150.0, 160.0, 310.0, 320.0), currents=(0, 1, 1, 0)),
    }
    rotor.simulate(ramp, 0.05, dt, nodes=[5])  # warm-up (first call, page faults)
    times = {}
    for name, currents in cases.items():
        t = time.perf_counter()
        ds = rotor.simulate(ramp, args.duration, dt, nodes=[5], currents=currents)
        times[name] = (time.perf_counter() - t) / ds.attrs["stats_steps"]
    for name, s in times.items():
        print(f"{name:>9}: {s * 1e6:8.1f} us/step  ({s / times['0 A']:.1f} x the 0 A run)")


if __name__ == "__main__":
    main()

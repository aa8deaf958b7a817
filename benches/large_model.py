"""A 2,000-element shaft (8,004 DOFs) on four short bearings through the Python API: assembly,
static equilibrium and its lowest 10 modes (sparse shift-invert), and 100,000 steps recording
one node (peak memory of the process).

    python benches/large_model.py
"""

import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from test_large import uniform_shaft  # noqa: E402

import mrrotor as mr  # noqa: E402


def main() -> None:
    t0 = time.perf_counter()
    r = uniform_shaft(2000, journal=True)
    r.matrices()  # assembled in the core
    t_asm = time.perf_counter() - t0
    t0 = time.perf_counter()
    r.static_equilibrium(500.0)
    modes = r.modal(500.0, n_modes=10)
    t_modal = time.perf_counter() - t0
    print(f"{r.n_dof} DOFs: assembly {t_asm:.3f} s, equilibrium + 10 modes {t_modal:.2f} s")
    print("  lowest frequencies, Hz:", [round(m.frequency_hz, 1) for m in modes.modes])
    dt = 2 * 3.141592653589793 / 500.0 / 256
    t0 = time.perf_counter()
    res = mr.simulate.simulate(r, 500.0, 100_000 * dt, dt, nodes=[1000])
    t_run = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  100,000 steps recording node 1000: {t_run:.1f} s, peak memory {peak:.0f} MB")
    del res


if __name__ == "__main__":
    main()

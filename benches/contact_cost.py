"""The cost of a contact ring in the time loop, measured in one run (ratios: the machine is
noisy; each case is timed ``--repeats`` times, interleaved, and its fastest run kept).

    python benches/contact_cost.py [--revs 200] [--repeats 5]

Cases, each against its rotor without rings:

* the paper's Table 1 rotor (four short bearings) with a ring (its wall) at every bearing: the
  ring joins each film (one law per node, evaluated one by one instead of in the short
  bearings' lanes), never touched;
* the Table 1 rotor with a ring at node 3 (between the bearings), never touched: one more law;
* the rub rotor (``mr.examples.rub_rotor()``) in steady full annular rub at 100 rad/s against
  the same rotor with its ring made wide (no contact) and without its ring.

Prints the time per step and the ratios.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import mrrotor as mr


def table1(rings: str):
    data = mr.examples.misaligned_rotor().model_dump()
    film = data["bearings"][0]
    ring = dict(kind="contact", clearance=film["clearance"], stiffness=1e8, radius=film["radius"])
    if rings == "walls":
        data["bearings"] += [{**ring, "node": b["node"]} for b in data["bearings"]]
    elif rings == "between":
        data["bearings"].append({**ring, "node": 3, "clearance": 2 * film["clearance"]})
    return mr.Rotor.model_validate(data)


def rub(ring: str):
    data = mr.examples.rub_rotor().model_dump()
    if ring == "none":
        data["bearings"] = data["bearings"][:2]
    elif ring == "wide":
        data["bearings"][2]["clearance"] = 1e-3
    return mr.Rotor.model_validate(data)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--revs", type=int, default=200, help="revolutions per run")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per case")
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        cases = {
            "table1": (table1("none"), 500.0),
            "table1 + walls": (table1("walls"), 500.0),
            "table1 + ring": (table1("between"), 500.0),
            "rub: no ring": (rub("none"), 100.0),
            "rub: ring apart": (rub("wide"), 100.0),
            "rub: in rub": (rub("file"), 100.0),
        }
    best = dict.fromkeys(cases, np.inf)
    for _ in range(args.repeats):
        for name, (rotor, w) in cases.items():
            dt = 2 * np.pi / w / 256
            t = time.perf_counter()
            ds = rotor.simulate(w, args.revs * 2 * np.pi / w, dt, nodes=[0])
            per_step = (time.perf_counter() - t) / ds.attrs["stats_steps"]
            best[name] = min(best[name], per_step)
    for name, t in best.items():
        base = best["table1"] if name.startswith("table1") else best["rub: no ring"]
        print(f"{name:16s} {t * 1e6:8.3f} us/step  x{t / base:.3f}")


if __name__ == "__main__":
    main()

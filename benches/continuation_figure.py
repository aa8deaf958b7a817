"""The worked example of docs/continuation.md: the paper's Table 1 rotor without coupling offset
through its whirl threshold, by continuation (equilibria, Hopf points, the whirl limit cycles,
stable solid, unstable dashed) over the brute-force ``mr.bifurcation`` diagram (peaks of x of
long transients, which see the attracting solutions only).

    python benches/continuation_figure.py [--out docs/img/continuation_table1.png] [--values 91]

Prints the branches and the special points with the time of each computation, and the special
points of the forced orbit with 2 um of radial coupling offset (``forced_points``; the test
tests/test_docs_continuation.py checks that the docs quote them).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

import mrrotor as mr
from mrrotor import plots

NODE = 0  # the left journal
OFFSET = 2e-6  # m, the radial coupling offset of the forced example


def table1_rotor(offset: float) -> mr.Rotor:
    """The paper's Table 1 rotor with ``offset`` (m) of radial coupling offset."""
    rotor = mr.examples.misaligned_rotor()
    rotor.couplings[0].radial_offset = offset
    return rotor


def sweep_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of the brute-force sweep (:func:`brute_force`)."""
    ap.add_argument("--values", type=int, default=91, help="values of the brute-force sweep")
    ap.add_argument("--threads", type=int, default=0, help="threads of the sweep (0: all)")


def brute_force(rotor: mr.Rotor, node: int, args: argparse.Namespace) -> tuple[Any, float]:
    """``mr.bifurcation`` of ``rotor`` over 100-1000 rad/s (``args.values`` speeds, on
    ``args.threads`` threads) with its default settings: the diagram and its time (s)."""
    t0 = time.perf_counter()
    ds = mr.bifurcation(
        rotor,
        "speed",
        np.linspace(100.0, 1000.0, args.values),
        node=node,
        progress=False,
        threads=args.threads,
    )
    return ds, time.perf_counter() - t0


def forced_points(offset: float = OFFSET) -> tuple[float, list[str]]:
    """The Table 1 rotor with ``offset`` (m) of radial coupling offset, continued over
    100-1000 rad/s with the defaults: the time (s) and one line per special point (its kind,
    speed to 7 decimals, criticality and critical mode), as the docs quote them."""
    rotor = table1_rotor(offset)
    t0 = time.perf_counter()
    res = mr.continuation(rotor, "speed", 100.0, 1000.0, progress=False)
    elapsed = time.perf_counter() - t0
    lines = [f"branch 0: {res.branches[0].sizes['point']} points, {res.branches[0].attrs['end']}"]
    for s in res.special_points:
        mode = f", {s.whirl} {s.mode_shape} mode" if s.mode else ""
        lines.append(f"{s.kind} at {s.parameter:.7f} rad/s, {s.criticality}{mode}")
    return elapsed, lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/continuation_table1.png", help="figure (png)")
    sweep_arguments(ap)
    args = ap.parse_args()
    rotor = table1_rotor(0.0)  # no forcing: equilibria, then limit cycles
    t0 = time.perf_counter()
    res = mr.continuation(
        rotor, "speed", 100.0, 1000.0, node=NODE, max_branches=3, max_points=400, progress=False
    )
    t_cont = time.perf_counter() - t0
    print(res)
    print(f"continuation: {t_cont:.2f} s")
    clearance = rotor.bearings[0].clearance
    for s in res.special_points:
        extra = f", frequency {s.frequency:.6g} rad/s" if s.kind == "hopf" else ""
        extra += f", {s.criticality}" if s.criticality else ""
        print(f"  {s.kind} at {s.parameter:.10g} rad/s on branch {s.branch}{extra}")
    for i, b in enumerate(res.branches):
        if b.attrs["kind"] != "limit_cycle" or b.sizes["point"] == 0:
            continue
        for w in (388.0, 403.0, 425.0, 449.0, 515.0, 820.0):
            p = b.parameter.values
            if p.min() <= w <= p.max():
                k = int(np.argmin(np.abs(p - w)))
                a = float(b.amplitude.sel(node=NODE)[k]) / clearance
                print(f"  branch {i} at {p[k]:.1f} rad/s: amplitude {a:.3f} of the clearance")
    ds, t_bif = brute_force(rotor, NODE, args)
    print(f"bifurcation: {ds.value.size} values in {t_bif:.2f} s")
    elapsed, lines = forced_points()
    print(f"with {OFFSET * 1e6:g} um of radial offset: {elapsed:.2f} s")
    for line in lines:
        print(f"  {line}")
    fig = plots.continuation(res, node=NODE, var="x_max", bifurcation_ds=ds)
    ax = fig.axes[0]
    ax.set_title(
        "Table 1 rotor, no offset: equilibria and whirl limit cycles "
        "(solid: stable, dashed: unstable)",
        fontsize=9,
    )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

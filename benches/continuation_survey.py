"""Survey of ``mr.continuation`` with its defaults against fixed-speed references.

For every case of ``tests/continuation_cases.py`` and several speed ranges per model (0.5-1.5x,
0.8-1.2x, 0.9-1.1x of the whirl threshold, and wide ones), run ``mr.continuation(rotor,
"speed", lo, hi)`` with its defaults and compare its first branch (equilibria or forced orbits)
with the fixed-speed reference at 41 speeds (``mr.periodic_orbit``: the forced orbit, or the
equilibrium as the fixed point of the one-revolution map, whose multipliers are the Cayley
transforms of its eigenvalues; numerically stiff multipliers left out), every stability change
between samples located by brentq on the crossing value's order statistic (xtol 1e-12
relative); for the stiff shafts of case 2 the derived Jeffcott model is the reference:

* found: a special point within 2 % of a reference change (the nearest one);
* missed: a reference change without one;
* spurious: a special point with no reference change within 2 % whose fixed-speed stability
  does not change across it (at 1 -+ 1e-4 of its speed); a point that does mark a change the 41
  samples missed (two crossings in one interval) is "found (between samples)";
* mislocated: found, more than 1e-6 relative from the reference (the location error is the
  table's err column, the largest over the found points);
* mislabelled: found with a kind that does not fit the crossing value (e.g. a complex pair at
  -1 + 0.12j reported as a period doubling; Neimark-Sacker vs Hopf vs fold);
* unrefined: found with ``refined`` False;
* flags: branch points whose ``stable`` differs from the fixed-speed verdict at their speed;
* crt: the first Hopf point's ``criticality`` against fixed-speed shooting of its small cycles
  and the transients (the subcritical, near-degenerate and supercritical rotors), and the folds
  of their whirl cycles (within 1e-5 of fixed-speed shooting of the cycles);
* cover: the fraction of the range the first branch spans, and its end reason if short.

Usage: ``python benches/continuation_survey.py`` (every case and the criticality evidence, 10-15
min on 2 cores) or ``--quick`` (five cases, without the fixed-speed roots beside the derived
ones). ``--verbose`` prints every point and reference change.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import continuation_cases as cc  # noqa: E402

import mrrotor as mr  # noqa: E402

NEAR = 0.02
"""relative distance within which a special point is matched to a reference change"""
LOCATED = 1e-6
"""relative location error above which a found point counts as mislocated"""
COUNTS = "found between missed spurious mislocated mislabelled unrefined flags crit".split()
"""what a run counts (see the module's docstring; ``between``: found between samples)"""
SIDE = 1e-4
"""relative offset of the fixed-speed checks on both sides of an unmatched point"""


def _genuine(ref: cc.Reference, w: float) -> bool:
    try:
        return ref(w * (1 - SIDE)).unstable != ref(w * (1 + SIDE)).unstable
    except mr.ConvergenceError:
        return False


def survey_one(
    case: cc.Case, lo: float, hi: float, verbose: bool = False, quick: bool = False
) -> dict:
    rotor = case.build()
    # unforced rotors: the equilibrium as the fixed point of the one-revolution map (the
    # multipliers of its linearization, the Cayley transforms of the eigenvalues, from the
    # integrator's tangent: better conditioned than linear_stability's eigenvalues)
    ref = cc.Reference(rotor, case.forced, method="map")
    t0 = time.perf_counter()
    row = {"case": case.name, "range": f"{lo:.6g}-{hi:.6g}", "problems": []}
    try:
        # the derived cases' fixed-speed roots are shown beside the derived ones (slow on the
        # stiffest shafts, whose shooting needs a loose tolerance): not with --quick
        reference = [] if (quick and case.exact) else cc.changes(ref, lo, hi, 41)[0]
    except Exception as e:  # the reference itself failed: say so, count nothing
        row["error"] = f"reference failed: {type(e).__name__}: {e}"[:200]
        return row
    exact = None
    if case.exact is not None:
        # the fixed-speed eigenvalues are not accurate enough here: the derived changes are the
        # reference, the fixed-speed roots are shown beside them
        exact = [(k, w) for k, w in case.exact() if lo < w < hi]
        for c in reference:
            row["problems"].append(
                f"(fixed-speed map root {c.speed:.10g}: "
                + ", ".join(f"{(c.speed - w) / w:+.1e} from the derived {k}" for k, w in exact)
                + ")"
            )
        reference = [cc.Change(k, w, complex("nan"), (lo, hi), (0, 0)) for k, w in exact]
    t_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", mr.ModelWarning)
            res = mr.continuation(rotor, "speed", lo, hi, progress=False)
    except Exception as e:
        row.update(ref=len(reference), error=f"continuation failed: {type(e).__name__}: {e}"[:200])
        row["missed"] = len(reference)
        return row
    row["time"] = time.perf_counter() - t0
    row["t_ref"] = t_ref
    b0 = res.branches[0]
    p = b0.parameter.values
    span = (p.max() - p.min()) / (hi - lo) if p.size else 0.0
    row["cover"] = span
    row["end"] = b0.attrs.get("end", "")
    sps = [s for s in res.special_points if s.branch == 0]
    used = set()
    tally = dict.fromkeys(COUNTS, 0)
    err_max = 0.0
    for c in reference:
        cands = [
            (abs(s.parameter - c.speed) / c.speed, i)
            for i, s in enumerate(sps)
            if i not in used and abs(s.parameter - c.speed) <= NEAR * c.speed
        ]
        stiff = (
            "; stiff multipliers near the circle: "
            + ", ".join(f"{m['mu']:.5f} (|lambda|dt {m['f_dt']:.3g})" for m in c.stiff_near_circle)
            if c.stiff_near_circle
            else ""
        )
        if not cands:
            tally["missed"] += 1
            row["problems"].append(
                f"missed {c.kind} at {c.speed:.10g} (crossing {c.value:.5f}){stiff}"
            )
            continue
        rel, i = min(cands)
        used.add(i)
        s = sps[i]
        tally["found"] += 1
        err_max = max(err_max, rel)
        bad = []
        if rel > LOCATED:
            tally["mislocated"] += 1
            bad.append(f"{rel:.2e} off")
        if s.kind not in cc.COMPATIBLE[c.kind]:
            tally["mislabelled"] += 1
            bad.append(f"labelled {s.kind}")
        if not s.refined:
            tally["unrefined"] += 1
            bad.append("not refined")
        if bad:
            row["problems"].append(
                f"{c.kind} at {c.speed:.10g} (crossing {c.value:.5f}) reported at "
                f"{s.parameter:.10g} as {s.kind}, critical {s.critical:.5f} "
                f"|{abs(s.critical):.5f}|: " + ", ".join(bad) + stiff
            )
    for i, s in enumerate(sps):
        if i in used:
            continue
        if _genuine(ref, s.parameter):
            tally["between"] += 1
            tally["found"] += 1
            row["problems"].append(
                f"{s.kind} at {s.parameter:.10g} marks a change the samples did not resolve"
            )
        else:
            tally["spurious"] += 1
            row["problems"].append(
                f"spurious {s.kind} at {s.parameter:.10g} (critical {s.critical:.5f}, "
                f"|{abs(s.critical):.5f}|, refined {s.refined})"
            )
    # the branch's own stability flags against the fixed-speed verdict at its points (for a
    # branch monotonic in speed, where the fixed-speed solution is the branch's)
    if p.size > 1 and (np.all(np.diff(p) > 0) or np.all(np.diff(p) < 0)):
        near_sp = [s.parameter for s in sps]
        for w, st in zip(p, b0.stable.values, strict=True):
            if any(abs(w - q) < 1e-7 * abs(q) for q in near_sp):
                continue
            try:
                if exact is not None:
                    expect = sum(w > we for _, we in exact) == 0
                else:
                    expect = ref(w).stable
                if expect != bool(st):
                    tally["flags"] += 1
            except mr.ConvergenceError:
                pass
    if span < 1 - 1e-9:
        a, b = (p.min(), p.max()) if p.size else (np.nan, np.nan)
        row["problems"].append(
            f"branch 0 covers {a:.6g}..{b:.6g} of {lo:.6g}..{hi:.6g}: {row['end']}"
        )
    others = [s for s in res.special_points if s.branch != 0]
    if others and verbose:
        for s in others:
            row["problems"].append(
                f"(branch {s.branch}) {s.kind} at {s.parameter:.10g}, refined {s.refined}, "
                f"criticality {s.criticality}"
            )
    hopfs = [s for s in sps if s.kind == "hopf"]
    if case.criticality and hopfs:
        h = min(hopfs, key=lambda s: s.parameter)
        if h.criticality != case.criticality:
            tally["crit"] += 1
            row["problems"].append(
                f"hopf at {h.parameter:.10g} called {h.criticality}: the transients show "
                f"{case.criticality}"
            )
    folds_want = [w for w in case.cycle_folds if lo < w < hi]
    if folds_want:
        off = [s for s in res.special_points if s.branch != 0]
        matched = []
        for wf in folds_want:
            near = [
                s
                for s in off
                if s.kind == "fold" and abs(s.parameter - wf) < 1e-5 * wf and s not in matched
            ]
            if near:
                matched.append(near[0])
            else:
                tally["crit"] += 1
                row["problems"].append(
                    f"fold of cycles at {wf} not reported (points off branch 0: "
                    + ", ".join(f"{s.kind} {s.parameter:.8g}" for s in off)
                    + ")"
                )
        extra = [s for s in off if s not in matched]
        if extra:
            row["problems"].append(
                "off branch 0 besides the folds of cycles "
                + ", ".join(f"{w}" for w in folds_want)
                + ": "
                + ", ".join(f"{s.kind} {s.parameter:.8g} (refined {s.refined})" for s in extra)
            )
    row.update(
        tally, ref=len(reference), err=err_max, points=int(p.size), branches=len(res.branches)
    )
    if verbose:
        for c in reference:
            row["problems"].append(f"  reference {c.kind} at {c.speed!r} crossing {c.value}")
        for s in sps:
            row["problems"].append(
                f"  reported {s.kind} at {s.parameter!r} refined {s.refined} critical {s.critical}"
            )
    return row


HEAD = (
    f"{'case':34s} {'range':>15s} {'ref':>3s} {'fnd':>3s} {'mis':>3s} {'spu':>3s} "
    f"{'loc':>3s} {'lbl':>3s} {'unr':>3s} {'err':>8s} {'flg':>3s} {'crt':>3s} {'cover':>5s} "
    f"{'t(s)':>5s}"
)


def fmt(row: dict) -> str:
    if "error" in row and "found" not in row:
        return f"{row['case']:34s} {row['range']:>15s}  {row['error']}"
    return (
        f"{row['case']:34s} {row['range']:>15s} {row['ref']:3d} {row['found']:3d} "
        f"{row['missed']:3d} {row['spurious']:3d} {row['mislocated']:3d} {row['mislabelled']:3d} "
        f"{row['unrefined']:3d} {row['err']:8.1e} {row['flags']:3d} {row['crit']:3d} "
        f"{row['cover']:5.2f} {row['time']:5.1f}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="five cases only")
    ap.add_argument("--verbose", action="store_true", help="every reference and reported point")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", mr.ModelWarning)
    rows = []
    print(HEAD)
    for case in cc.survey_cases(args.quick):
        for lo, hi in case.ranges:
            row = survey_one(case, lo, hi, args.verbose, args.quick)
            rows.append(row)
            print(fmt(row), flush=True)
            for prob in row["problems"]:
                print(f"{'':6s}- {prob}", flush=True)
    if not args.quick:
        print("\ncriticality evidence (fixed-speed shooting of the small cycles, transients):")
        for name, build, lo, hi in (
            ("subcritical", cc.subcritical_rotor, 800.0, 900.0),
            ("near-degenerate", cc.near_degenerate_rotor, 800.0, 900.0),
            ("supercritical", cc.supercritical_rotor, 700.0, 900.0),
        ):
            ev = cc.criticality_evidence(build(), lo, hi)
            print(f"  {name}: Hopf at {ev['hopf']!r} rad/s, lambda {ev['critical']:.6f}")
            for d, cyc in ev["small_cycles"].items():
                print(f"    cycles at w_H (1 {d:+.0e}): {cyc}")
            kicked = ", ".join(
                f"{f}: {a:.4f} ({a / np.sqrt(f - 1):.3f} sqrt)" for f, a in ev["kicked"].items()
            )
            print(f"    kicked 0.01 c, radius at w / w_H = {kicked}")
            down = ", ".join(f"{w / ev['hopf']:.2f}: {a:.3g}" for w, a in ev["run_down"])
            print(f"    run-down from 1.03 w_H, radius at w / w_H = {down}", flush=True)
    ok = [r for r in rows if "found" in r]
    tot = {k: sum(r[k] for r in ok) for k in ("ref", *COUNTS)}
    failed = sum(1 for r in rows if "error" in r)
    errs = [r["err"] for r in ok if r["found"]]
    short = sum(1 for r in ok if r["cover"] < 1 - 1e-9)
    print(
        f"\n{len(rows)} runs: {tot['ref']} reference changes, {tot['found']} found, "
        f"{tot['missed']} missed, {tot['spurious']} spurious, {tot['mislocated']} mislocated "
        f"(> {LOCATED:g}), {tot['mislabelled']} mislabelled, {tot['unrefined']} unrefined; "
        f"{tot['crit']} wrong criticalities or cycle folds; {tot['flags']} stability flags "
        f"against the samples; {short} first branches short of the range; {failed} failed runs; "
        f"largest location "
        f"error per run, median {np.median(errs) if errs else np.nan:.2e}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

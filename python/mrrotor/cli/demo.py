"""``mrrotor demo``: demonstrations on built-in rotors."""

from __future__ import annotations

from ._common import EXIT_FAILED, EXIT_OK, PROGRESS, _out_dir, _save, _targets, common, opt

NAME = "demo"
HELP = "Demonstrations on built-in rotors (mr-damper: run-ups with and without current)"
OPTIONS = [
    opt("name", choices=["mr-damper"], help="the demonstration"),
    *common(quick="shorter run-ups with fewer steps per revolution (a smoke test)"),
    *PROGRESS,
]


def run(args) -> int:
    """Run-ups of the MR-damped rotor without and with current and with two current schedules."""
    import json

    from .. import plots
    from ..analysis.mr_demo import damper_demo
    from ..model.io import save_netcdf

    out = _out_dir(args.out)
    names = ("off", "on", "window", "outside")
    files = _targets(out, *(f"mr_damper_{n}.nc" for n in names), "mr_damper.png", "mr_damper.json")
    runs, merit = damper_demo(quick=args.quick, progress=not args.quiet)
    for path, ru in zip(files[:4], runs.values(), strict=True):
        save_netcdf(ru, path)
    _save(plots.mr_run_ups(runs, merit), files[-2])
    files[-1].write_text(json.dumps(merit, indent=1))
    lo, hi = merit["switch_on_hz"], merit["switch_off_hz"]
    labels = {
        "off": "0 A",
        "on": "1 A",
        "window": f"1 A in {lo:.1f}-{hi:.1f} Hz, else 0 A",
        "outside": f"0 A in {lo:.1f}-{hi:.1f} Hz, else 1 A",
    }
    for n in names:
        m = merit[n]
        print(
            f"{labels[n]:>38}: peak {m['peak_um']:6.1f} um ({m['peak_change_pct']:+.0f} %) "
            f"at {m['critical_hz']:5.1f} Hz ({m['critical_change_pct']:+.0f} %)"
        )
    w, o = merit["window"]["peak_um"], merit["outside"]["peak_um"]
    print(
        f"schedules: current on through the critical region ({w:.1f} um) against the reverse "
        f"({o:.1f} um): on, the stiffer supports move the critical speed above the window; "
        "off again above the crossover, the soft supports' critical lies behind: neither "
        "resonance is met; the reverse passes the 0 A critical undamped"
    )
    print(f"wrote {', '.join(str(f) for f in files)}")
    failed = any("error" in merit[n] for n in names)
    return EXIT_FAILED if failed else EXIT_OK

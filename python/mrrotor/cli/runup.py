"""``mrrotor runup``: response under a linear speed ramp."""

from __future__ import annotations

import numpy as np

from ._common import (
    CURRENT,
    EXIT_FAILED,
    EXIT_OK,
    MODEL,
    PROGRESS,
    _currents,
    _fmt_speed,
    _from_rest,
    _interrupted,
    _positive,
    _rad_s,
    _save,
    _start,
    common,
    from_rest,
    node,
    opt,
    rpm,
    steps_per_rev,
)

NAME = "runup"
HELP = "run-up: response under a linear speed ramp"
OPTIONS = [
    *MODEL,
    *CURRENT,
    from_rest(
        "--start",
        "start speed [rad/s, or rpm with --rpm]",
        on_film="5 %% of --end",
        why="carry no load at rest",
    ),
    opt("--end", type=_positive, default=500.0, help="end speed [rad/s, or rpm with --rpm]"),
    rpm("--start and --end are in rpm"),
    opt("--duration", type=_positive, default=2.0, help="ramp duration [s]"),
    steps_per_rev(128, help="time steps per revolution at the highest speed"),
    node(),
    *PROGRESS,
    *common(quick="at most 0.5 s of ramp with 32 steps per revolution (a smoke test)"),
]


def run(args) -> int:
    from .. import plots
    from ..analysis.diagrams import run_up
    from ..model.io import save_netcdf

    rotor, _, (nc, png) = _start(args, "runup.nc", "runup.png")
    end = _rad_s(args.end, args.rpm)
    said = f"the ramp starts at {_fmt_speed(0.05 * end)} (5 % of the end speed)"
    start = _from_rest(_rad_s(args.start, args.rpm), rotor, 0.05 * end, "--start", said, why="")
    duration = min(args.duration, 0.5) if args.quick else args.duration
    ru = run_up(
        rotor,
        start,
        end,
        duration,
        node=args.node,
        steps_per_rev=32 if args.quick else args.steps_per_rev,
        progress=not args.quiet,
        partial_ok=True,
        **_currents(args),
    )
    save_netcdf(ru, nc)
    if ru.attrs.get("interrupted"):
        return _interrupted(nc, "the diagram up to the speed reached")
    _save(plots.run_up(ru), png)
    if ru.speed.size:
        from ..analysis.diagrams import MEASURABLE

        w = ru.attrs["peak_speed_y"]
        top = float(np.max(ru.amplitude_y_smooth.values))
        if ru.attrs["peak_interior_y"]:
            where = "a resonance peak"
        elif top <= MEASURABLE:
            where = "no measurable vibration (below a picometre)"
        else:
            where = "at an end of the ramp, no resonance peak inside it"
        print(
            f"largest vertical amplitude (smoothed) {top * 1e6:.4g} um at {_fmt_speed(w)}: {where}"
        )
    if ru.attrs["error"]:
        print(f"the run stopped early: {ru.attrs['error']}")
    print(f"wrote {nc} and {png}")
    return EXIT_FAILED if ru.attrs["error"] else EXIT_OK

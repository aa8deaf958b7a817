"""``mrrotor continue``: continuation of periodic orbits and equilibria."""

from __future__ import annotations

from ._common import (
    EXIT_OK,
    MODEL,
    PROGRESS,
    InputError,
    _count,
    _interrupted,
    _number,
    _positive,
    _rad_s,
    _save,
    _start,
    common,
    flag,
    node,
    opt,
    rpm,
    steps_per_rev,
)

NAME = "continue"
HELP = (
    "continuation: branches of periodic orbits or equilibria, stable and unstable, with their "
    "folds, period doublings, Neimark-Sacker and Hopf points"
)
OPTIONS = [
    *MODEL,
    opt(
        "--parameter",
        default="speed",
        help="continued parameter: speed, or a model path such as couplings[0].radial_offset, "
        "bearings[1].current, disks[0].unbalance (SI units)",
    ),
    opt(
        "--start",
        type=_number(),
        default=None,
        help="first parameter value (SI; rad/s for speed, rpm with --rpm); default from the "
        "model: for speed, half the lower of the first critical speed and the whirl threshold "
        "(from the linear stability of the equilibrium at 24 speeds from 20 to 5000 rad/s; that "
        "range if neither is found), for a model parameter half its value",
    ),
    opt(
        "--stop",
        type=_number(),
        default=None,
        help="last parameter value (SI; rad/s for speed, rpm with --rpm); default from the "
        "model: for speed, 1.5 times the higher of the first critical speed and the whirl "
        "threshold, for a model parameter 1.5 times its value",
    ),
    opt(
        "--speed",
        type=_positive,
        default=None,
        help="running speed [rad/s, rpm with --rpm] for a model parameter",
    ),
    rpm("speeds (and a speed range) in rpm"),
    node("node whose orbit measures are kept"),
    opt(
        "--kind",
        choices=["auto", "periodic", "equilibrium"],
        default="auto",
        help="periodic orbits (forced rotors), equilibria (unforced), or auto",
    ),
    opt("--period", type=_count(1, 64), default=1, help="revolutions of a forced orbit"),
    steps_per_rev(help="time steps per revolution (per period of a limit cycle)"),
    opt("--max-points", type=_count(1, 100_000), default=200, help="points per branch"),
    opt("--max-branches", type=_count(1, 100), default=8, help="branches in all"),
    opt(
        "--step",
        type=_positive,
        default=0.02,
        help="first arclength step [fraction of the parameter range]",
    ),
    opt(
        "--max-step",
        type=_positive,
        default=0.1,
        help="largest arclength step [fraction of the parameter range]",
    ),
    flag("--no-switch", "do not start branches at period-doubling and Hopf points"),
    *PROGRESS,
    *common(quick="64 steps per revolution and at most 15 points per branch"),
]


def run(args) -> int:
    """Branches of equilibria / periodic orbits with their bifurcation points."""
    from .. import plots
    from ..analysis.continuation import continuation

    rotor, _, (nc, png) = _start(args, "continuation.nc", "continuation.png")
    speed = None if args.speed is None else float(_rad_s(args.speed, args.rpm))
    if args.parameter != "speed" and speed is None:
        raise InputError(f"--speed: a continuation in {args.parameter} needs the running speed")
    start, stop = _continuation_range(rotor, args)
    res = continuation(
        rotor,
        args.parameter,
        start,
        stop,
        speed=speed,
        node=args.node,
        kind=args.kind,
        period=args.period,
        steps_per_rev=64 if args.quick else args.steps_per_rev,
        max_points=min(args.max_points, 15) if args.quick else args.max_points,
        max_branches=args.max_branches,
        step=args.step,
        max_step=max(args.max_step, args.step),
        switch=not args.no_switch,
        progress=not args.quiet,
    )
    res.save(nc)
    if res.interrupted:
        return _interrupted(nc, "the branches computed so far")
    _save(plots.continuation(res, node=args.node), png)
    for i, b in enumerate(res.branches):
        print(f"branch {i} ({b.attrs['kind']}): {b.sizes['point']} points; {b.attrs['end']}")
    if "rho_inf_note" in res.attrs:
        print(f"note: {res.attrs['rho_inf_note']}")
    unit = " rad/s" if args.parameter == "speed" else ""
    for s in res.special_points:
        extra = ""
        if s.kind == "hopf":
            extra = f", whirl frequency {s.frequency:.6g} rad/s"
        elif s.kind == "neimark_sacker":
            extra = f", angle {s.angle:.6g} rad"
        if s.criticality:
            extra += f", {s.criticality}"
        if s.mode and s.whirl not in (None, "none"):
            extra += ", " + " ".join(w for w in (s.whirl, s.mode_shape, "mode") if w)
        if not s.refined:
            extra += ", not refined"
        print(
            f"  {s.kind} at {args.parameter} = {s.parameter:.10g}{unit} (branch {s.branch}{extra})"
        )
    for u in res.unresolved:
        print(
            f"  unresolved {u.kind} between {u.lo:.8g} and {u.hi:.8g}{unit} (branch {u.branch}): "
            f"{u.reason}"
        )
    print(f"wrote {nc} and {png}")
    return EXIT_OK


def _continuation_range(rotor, args) -> tuple[float, float]:
    """--start and --stop, in SI units, with defaults from the model (see ``ranges``)."""
    from ..analysis import ranges

    speed = args.parameter == "speed"
    start = _rad_s(args.start, args.rpm and speed)  # rpm for a speed only
    stop = _rad_s(args.stop, args.rpm and speed)
    if start is None or stop is None:
        lo, hi, how = (
            ranges.speed_range(rotor) if speed else ranges.parameter_range(rotor, args.parameter)
        )
        start = lo if start is None else start
        stop = hi if stop is None else stop
        unit = " rad/s" if speed else ""
        print(f"continuation from {start:.6g} to {stop:.6g}{unit} ({how}; set --start and --stop)")
    return float(start), float(stop)

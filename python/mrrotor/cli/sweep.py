"""``mrrotor sweep``: bifurcation diagram over a model parameter."""

from __future__ import annotations

import numpy as np

from ._common import (
    EXIT_OK,
    MODEL,
    PROGRESS,
    STEADY,
    _fmt_speed,
    _interrupted,
    _positive,
    _rad_s,
    _save,
    _speeds_arg,
    _start,
    _steady_options,
    _values,
    common,
    flag,
    node,
    opt,
    rpm,
)

NAME = "sweep"
HELP = "bifurcation diagram: steady responses over a model parameter"
OPTIONS = [
    *MODEL,
    opt(
        "--parameter",
        default="speed",
        help="path of the swept parameter, e.g. couplings[0].radial_offset, bearings[1].current, "
        "disks[0].unbalance, or speed",
    ),
    opt(
        "--values",
        type=_values("--values"),
        default="50:500:10",
        help="START:STOP:COUNT or v1,v2,... in SI units (rad/s, or rpm with --rpm, for speed)",
    ),
    opt(
        "--speed",
        type=_positive,
        default=None,
        help="running speed when the parameter is not speed [rad/s, or rpm with --rpm] "
        "(default: 100 rad/s)",
    ),
    rpm("speeds are in rpm"),
    node(),
    opt(
        "--store",
        default=None,
        help="Zarr store (a dedicated folder): written point by point, resumed when it exists",
    ),
    opt("--scheduler", default=None, help="address of a dask.distributed scheduler"),
    flag("--continuation", "start each point from the previous one's final state"),
    *STEADY,
    *PROGRESS,
    *common(quick="at most 3 values and short records (a smoke test)"),
]


def run(args) -> int:
    from .. import plots
    from ..analysis.sweep import bifurcation
    from ..model.io import save_netcdf

    rotor, _, (nc, png) = _start(args, "bifurcation.nc", "bifurcation.png")
    speed = _rad_s(args.speed, args.rpm)
    if args.parameter == "speed":
        values = _speeds_arg(args, args.values)
    else:
        values = args.values
        if args.quick and values.size > 3:
            values = np.linspace(values[0], values[-1], 3)
        if speed is None:
            speed = 100.0
            print(f"running speed {_fmt_speed(speed)} (set --speed to change)")
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    try:
        ds = bifurcation(
            rotor,
            args.parameter,
            values,
            speed=speed,
            node=args.node,
            continuation=args.continuation,
            store=args.store,
            client=client,
            progress=not args.quiet,
            **_steady_options(args),
        )
    finally:
        if client is not None:
            client.close()
    save_netcdf(ds, nc)
    counts = {r: int((ds.regime.values == r).sum()) for r in np.unique(ds.regime.values)}
    print(f"{ds.value.size} points: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    if ds.attrs.get("interrupted"):
        if args.store:
            print("run the same command again to resume")
        return _interrupted(nc, "the points computed so far")
    _save(plots.bifurcation(ds), png)
    if counts.get("not settled"):
        print("  not settled: the transient had not died out; raise --transient-revs")
    print(f"wrote {nc} and {png}")
    return EXIT_OK

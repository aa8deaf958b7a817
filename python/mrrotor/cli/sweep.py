"""``mrrotor sweep``: bifurcation diagram over a model parameter."""

from __future__ import annotations

import numpy as np

from ._common import (
    EXIT_OK,
    MODEL,
    PROGRESS,
    STEADY,
    _count,
    _fmt_speed,
    _interrupted,
    _load_model,
    _out_dir,
    _positive,
    _prepare_output,
    _rad_s,
    _save,
    _speeds_arg,
    _steady_options,
    _targets,
    _values,
    common,
    opt,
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
    opt("--rpm", action="store_true", help="speeds are in rpm"),
    opt("--node", type=_count(0, 10**6), default=0, help="node sampled"),
    opt(
        "--store",
        default=None,
        help="Zarr store (a dedicated folder): written point by point, resumed when it exists",
    ),
    opt("--scheduler", default=None, help="address of a dask.distributed scheduler"),
    opt(
        "--continuation",
        action="store_true",
        help="start each point from the previous one's final state",
    ),
    *STEADY,
    *PROGRESS,
    *common(quick="at most 3 values and short records (a smoke test)"),
]


def run(args) -> int:
    from .. import plots
    from ..analysis.sweep import bifurcation
    from ..model.io import save_netcdf

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    nc, png = _targets(out, "bifurcation.nc", "bifurcation.png")
    _prepare_output()
    speed = None if args.speed is None else _rad_s(args.speed, args.rpm)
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

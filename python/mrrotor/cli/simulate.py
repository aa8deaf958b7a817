"""``mrrotor simulate``: nonlinear time response."""

from __future__ import annotations

import sys

import numpy as np

from ._common import (
    CURRENT,
    EXIT_OK,
    MODEL,
    PROGRESS,
    RHO_INF,
    _count,
    _currents,
    _fmt_speed,
    _interrupted,
    _node,
    _positive,
    _rad_s,
    _save,
    _start,
    common,
    opt,
    rpm,
    steps_per_rev,
)

NAME = "simulate"
HELP = "nonlinear time response of a model"
OPTIONS = [
    *MODEL,
    *CURRENT,
    opt("--speed", type=_positive, default=100.0, help="running speed [rad/s, or rpm with --rpm]"),
    rpm("--speed is in rpm"),
    opt(
        "--duration",
        type=_positive,
        default=None,
        help="simulated time [s] (default: --revs revolutions at --speed)",
    ),
    opt(
        "--revs",
        type=_count(1, 10_000_000),
        default=50,
        help="revolutions simulated when --duration is not given",
    ),
    opt(
        "--dt",
        type=_positive,
        default=None,
        help="time step [s] (default: one revolution / --steps-per-rev)",
    ),
    steps_per_rev(help="time steps per revolution when --dt is not given"),
    opt(
        "--nodes",
        type=_node,
        nargs="*",
        metavar="NODE",
        help="nodes to record (default: all)",
    ),
    opt("--decimation", type=_count(1, 10**9), default=1, help="keep every k-th time step"),
    opt(
        "--initial",
        choices=["equilibrium"],
        default=None,
        help="start from the static equilibrium (default: at rest on the bearing centres)",
    ),
    opt(
        "--plot-node",
        type=_node,
        default=None,
        help="node of the orbit plot (default: the recorded node with the largest orbit)",
    ),
    *RHO_INF,
    *PROGRESS,
    *common(quick="10 revolutions instead of --revs"),
]


def _largest_orbit_node(ds) -> int:
    half = ds.isel(time=slice(len(ds.time) // 2, None))
    amp = np.hypot(half.x.max("time") - half.x.min("time"), half.y.max("time") - half.y.min("time"))
    return int(ds.node.values[int(np.nanargmax(amp.values))])


def run(args) -> int:
    from .. import plots
    from ..model.io import save_netcdf

    files = ("simulation.nc", "simulation.png", "simulation.partial.nc")
    rotor, _, (nc, png, partial) = _start(args, *files)
    speed = _rad_s(args.speed, args.rpm)
    rev = 2 * np.pi / speed
    revs = 10 if args.quick else args.revs
    duration = args.duration if args.duration is not None else revs * rev
    dt = args.dt if args.dt is not None else rev / args.steps_per_rev
    nodes = args.nodes or list(range(rotor.n_nodes))
    rings = [i for i, b in enumerate(rotor.bearings) if b.kind == "contact"]
    try:
        ds = rotor.simulate(
            speed,
            duration,
            dt,
            initial=args.initial,
            nodes=nodes,
            decimation=args.decimation,
            rho_inf=args.rho_inf,
            velocities=bool(rings),  # the contact forces need them
            progress=not args.quiet,
            **_currents(args),
        )
    except RuntimeError as e:
        result = getattr(e, "result", None)
        if result is not None and len(getattr(result, "time", ())) > 0:
            save_netcdf(result, partial)
            if sys.version_info >= (3, 11):  # (no notes on Python 3.10)
                e.add_note(f"the response up to the failure is in {partial}")
        raise
    save_netcdf(ds, nc)
    if ds.attrs.get("interrupted"):
        return _interrupted(nc, f"the response up to {float(ds.time[-1]):.4g} s")
    node = _largest_orbit_node(ds) if args.plot_node is None else args.plot_node
    _save(plots.orbit(ds, node, last_revs=10), png)
    amp = 0.5 * float(np.ptp(ds.y.sel(node=node).values[len(ds.time) // 2 :]))
    print(
        f"simulated {duration:.4g} s at {_fmt_speed(speed)}: {ds.attrs['stats_steps']} steps; "
        f"node {node}: vertical amplitude {amp * 1e6:.4g} um over the second half"
    )
    for i in rings:
        if "ring" in ds.coords and i in ds.ring.values:
            from ..analysis.contact import contact_regime

            c = contact_regime(ds, rotor, ring=i, last_revs=min(10.0, revs / 2))
            print(
                f"contact ring bearings[{i}] at node {rotor.bearings[i].node}: {c.regime} "
                f"(in contact {100 * c.contact_fraction:.3g} % of the time, "
                f"{c.impacts_per_revolution:.3g} impacts/rev, whirl {c.whirl_ratio:+.3g} x speed, "
                f"max normal force {c.max_normal_force:.4g} N)"
            )
    print(f"wrote {nc} and {png}")
    return EXIT_OK

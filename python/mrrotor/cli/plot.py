"""``mrrotor plot``: the figure of a result file or a sweep store."""

from __future__ import annotations

from pathlib import Path

from ._common import (
    EXIT_OK,
    TRACEBACK,
    InputError,
    _node,
    _out_dir,
    _positive,
    _save,
    _targets,
    opt,
)
from .simulate import _largest_orbit_node

NAME = "plot"
HELP = "plot a result (a netCDF file or a sweep store)"
OPTIONS = [
    opt("result", help="a result file (.nc) or a sweep store (folder)"),
    opt(
        "--node",
        type=_node,
        default=None,
        help="node of an orbit plot (default: the node with the largest orbit)",
    ),
    opt(
        "--last-revs",
        type=_positive,
        default=10.0,
        help="revolutions shown at the end of a time response (orbit plots)",
    ),
    opt(
        "--out",
        default=None,
        help="output folder (default: the result's folder); the PNG is named after the result",
    ),
    TRACEBACK,
]


def run(args) -> int:
    import xarray as xr

    from .. import plots
    from ..analysis.sweep import open_sweep

    src = Path(args.result)
    if not src.exists():
        raise InputError(f"result {str(src)!r} does not exist")
    out = _out_dir(args.out) if args.out is not None else src.parent
    (png,) = _targets(out, src.with_suffix(".png").name if src.suffix else src.name + ".png")
    if src.is_dir():
        ds = open_sweep(src)
    else:
        try:
            ds = xr.open_dataset(src, engine="h5netcdf")
        except (OSError, ValueError) as e:
            raise InputError(f"result {str(src)!r} is not a netCDF file ({e})") from None
    if "time" in ds.dims:
        node = args.node if args.node is not None else _largest_orbit_node(ds)
        fig = plots.orbit(ds, node, last_revs=args.last_revs)
    elif "value" in ds.dims:
        fig = plots.bifurcation(ds)
    elif "order" in ds.dims:
        fig = plots.waterfall(ds)
    elif "mode" in ds.dims and "speed" in ds.dims:
        fig = plots.campbell(ds)
    elif "amplitude_y" in ds and "speed" in ds.dims:
        fig = plots.run_up(ds)
    else:
        raise InputError(f"{src} is not a result mrrotor knows how to plot")
    _save(fig, png)
    print(f"wrote {png}")
    return EXIT_OK

"""``mrrotor waterfall``: steady spectra over a speed range."""

from __future__ import annotations

import numpy as np

from ._common import (
    EXIT_OK,
    MODEL,
    PROGRESS,
    STEADY,
    _fmt_speed,
    _interrupted,
    _save,
    _speeds_arg,
    _start,
    _steady_options,
    _values,
    common,
    node,
    opt,
    rpm,
)

NAME = "waterfall"
HELP = "waterfall (cascade): steady spectra over a speed range"
OPTIONS = [
    *MODEL,
    opt(
        "--speeds",
        type=_values("--speeds"),
        default="50:500:10",
        help="START:STOP:COUNT or v1,v2,... [rad/s, or rpm with --rpm]",
    ),
    rpm("--speeds are in rpm"),
    node(),
    opt("--direction", choices=["x", "y"], default="y", help="displacement analysed"),
    *STEADY,
    *PROGRESS,
    *common(quick="3 speeds and short records (a smoke test)"),
]


def run(args) -> int:
    from .. import plots
    from ..analysis.diagrams import waterfall
    from ..model.io import save_netcdf

    rotor, _, (nc, png) = _start(args, "waterfall.nc", "waterfall.png")
    wf = waterfall(
        rotor,
        _speeds_arg(args, args.speeds),
        node=args.node,
        direction=args.direction,
        progress=not args.quiet,
        **_steady_options(args),
    )
    save_netcdf(wf, nc)
    if wf.attrs.get("interrupted"):
        return _interrupted(nc, "the spectra of the speeds computed so far")
    _save(plots.waterfall(wf), png)
    a1 = wf["amplitude_1x"].values
    if np.any(np.isfinite(a1)):
        i = int(np.nanargmax(a1))
        print(
            f"largest 1x amplitude {a1[i] * 1e6:.4g} um at {_fmt_speed(wf.speed.values[i])}; "
            f"largest subsynchronous {np.nanmax(wf.subsynchronous_amplitude.values) * 1e6:.4g} um"
        )
    failed = int((wf.error.values != "").sum())
    if failed:
        print(f"{failed} speed(s) failed: {sorted(set(wf.error.values) - {''})[0]}")
    print(f"wrote {nc} and {png}")
    return EXIT_OK

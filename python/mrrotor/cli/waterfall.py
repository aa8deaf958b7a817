"""``mrrotor waterfall``: steady spectra over a speed range."""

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
    _prepare_output,
    _save,
    _speeds_arg,
    _steady_options,
    _targets,
    _values,
    common,
    opt,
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
    opt("--rpm", action="store_true", help="--speeds are in rpm"),
    opt("--node", type=_count(0, 10**6), default=0, help="node sampled"),
    opt("--direction", choices=["x", "y"], default="y", help="displacement analysed"),
    *STEADY,
    *PROGRESS,
    *common(quick="3 speeds and short records (a smoke test)"),
]


def run(args) -> int:
    from .. import plots
    from ..analysis.diagrams import waterfall
    from ..model.io import save_netcdf

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    nc, png = _targets(out, "waterfall.nc", "waterfall.png")
    _prepare_output()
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

"""``mrrotor campbell``: Campbell diagram and critical speeds."""

from __future__ import annotations

import numpy as np

from ._common import (
    EXIT_OK,
    MAX_POINTS,
    MODEL,
    RPM,
    InputError,
    _count,
    _has_film,
    _load_model,
    _number,
    _out_dir,
    _positive,
    _save,
    _targets,
    common,
    opt,
)

NAME = "campbell"
HELP = "Campbell diagram and critical speeds of a model"
OPTIONS = [
    *MODEL,
    opt("--max-rpm", type=_positive, default=30000.0, help="highest speed [rpm]"),
    opt(
        "--min-rpm",
        type=_number(0.0, strict=False),
        default=None,
        help="lowest speed [rpm] (default: 0 on linear bearings, 1 %% of --max-rpm on film "
        "bearings, which have no equilibrium at rest)",
    ),
    opt("--points", type=_count(2, MAX_POINTS), default=61, help="number of speeds"),
    opt("--modes", type=_count(1, 1000), default=8, help="number of modes"),
    *common(quick="11 speeds instead of --points"),
]


def run(args) -> int:
    from .. import plots
    from ..model.io import save_netcdf

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    png, txt, nc = _targets(out, "campbell.png", "critical_speeds.txt", "campbell.nc")
    hi = args.max_rpm / RPM
    points = 11 if args.quick else args.points
    if args.min_rpm is not None:
        lo = args.min_rpm / RPM
    else:
        lo = hi / 100 if _has_film(rotor) else 0.0
    if not lo < hi:
        raise InputError(f"--min-rpm {args.min_rpm:g} must be below --max-rpm {args.max_rpm:g}")
    if args.min_rpm is None and lo > 0:
        print(
            f"speeds start at {lo * RPM:.0f} rpm: film bearings carry no load at rest "
            "(no equilibrium at speed 0); set --min-rpm to change"
        )
    ds = rotor.campbell(np.linspace(lo, hi, points), n_modes=args.modes)
    _save(plots.campbell(ds), png)
    crit = ds["critical_speeds_1x"].values
    lines = ["critical speed [rad/s]  [rpm]      [Hz]"]
    lines += [f"{w:20.3f}  {w * RPM:9.1f}  {w / (2 * np.pi):8.3f}" for w in crit]
    table = "\n".join(lines)
    txt.write_text(table + "\n")
    save_netcdf(ds, nc)
    print(
        f"Campbell diagram of {args.model}: {len(crit)} critical speeds (1x) from "
        f"{lo * RPM:.0f} to {args.max_rpm:g} rpm"
    )
    print(table)
    print(f"wrote {png}, {txt}, {nc}")
    return EXIT_OK

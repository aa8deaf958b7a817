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
    _from_rest,
    _positive,
    _rad_s,
    _save,
    _start,
    common,
    from_rest,
    opt,
)

NAME = "campbell"
HELP = "Campbell diagram and critical speeds of a model"
OPTIONS = [
    *MODEL,
    opt("--max-rpm", type=_positive, default=30000.0, help="highest speed [rpm]"),
    from_rest(
        "--min-rpm",
        "lowest speed [rpm]",
        on_film="1 %% of --max-rpm",
        why="have no equilibrium at rest",
    ),
    opt("--points", type=_count(2, MAX_POINTS), default=61, help="number of speeds"),
    opt("--modes", type=_count(1, 1000), default=8, help="number of modes"),
    *common(quick="11 speeds instead of --points"),
]


def run(args) -> int:
    from .. import plots
    from ..model.io import save_netcdf

    files = ("campbell.png", "critical_speeds.txt", "campbell.nc")
    rotor, _, (png, txt, nc) = _start(args, *files, netcdf=False)
    hi = args.max_rpm / RPM
    points = 11 if args.quick else args.points
    said = f"speeds start at {hi / 100 * RPM:.0f} rpm"
    lo = _from_rest(_rad_s(args.min_rpm, rpm=True), rotor, hi / 100, "--min-rpm", said)
    if not lo < hi:
        raise InputError(f"--min-rpm {args.min_rpm:g} must be below --max-rpm {args.max_rpm:g}")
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

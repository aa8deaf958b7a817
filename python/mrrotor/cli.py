"""The ``mrrotor`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _load_model(spec: str):
    from . import examples
    from .io import read_toml

    if spec in examples.NAMES:
        return examples.load(spec)
    p = Path(spec)
    if not p.exists():
        raise SystemExit(
            f"mrrotor: model {spec!r} is neither a file nor a built-in example "
            f"({', '.join(examples.NAMES)})"
        )
    return read_toml(p)


def _cmd_campbell(args) -> int:
    from . import plots

    rotor = _load_model(args.model)
    hi = args.max_rpm * 2 * np.pi / 60.0
    speeds = np.linspace(0.0, hi, args.points)
    ds = rotor.campbell(speeds, n_modes=args.modes)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig = plots.campbell(ds)
    png = out / "campbell.png"
    fig.savefig(png, bbox_inches="tight")
    crit = ds["critical_speeds_1x"].values
    lines = ["critical speed [rad/s]  [rpm]      [Hz]"]
    lines += [f"{w:20.3f}  {w * 60 / (2 * np.pi):9.1f}  {w / (2 * np.pi):8.3f}" for w in crit]
    table = "\n".join(lines)
    (out / "critical_speeds.txt").write_text(table + "\n")
    ds.to_netcdf(out / "campbell.nc", engine="h5netcdf")
    print(
        f"Campbell diagram of {args.model}: {len(crit)} critical speeds (1x) up to "
        f"{args.max_rpm:g} rpm"
    )
    print(table)
    print(f"wrote {png}, {out / 'critical_speeds.txt'}, {out / 'campbell.nc'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mrrotor",
        description="Nonlinear rotordynamics: FE rotors on journal and MR bearings.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("campbell", help="Campbell diagram and critical speeds of a model")
    c.add_argument("model", help="a model file (TOML) or a built-in example name")
    c.add_argument("--max-rpm", type=float, default=30000.0, help="highest speed [rpm]")
    c.add_argument("--points", type=int, default=61, help="number of speeds")
    c.add_argument("--modes", type=int, default=8, help="number of modes")
    c.add_argument("--out", default="out", help="output folder")
    c.set_defaults(func=_cmd_campbell)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ValueError as e:
        print(f"mrrotor: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())

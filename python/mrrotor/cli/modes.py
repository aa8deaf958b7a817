"""``mrrotor modes``: damped mode shapes at one speed."""

from __future__ import annotations

from ._common import (
    EXIT_OK,
    MODEL,
    _count,
    _fmt_speed,
    _from_rest,
    _rad_s,
    _save,
    _start,
    common,
    from_rest,
    opt,
    rpm,
)

NAME = "modes"
HELP = "damped mode shapes at one speed (plots and a table)"
OPTIONS = [
    *MODEL,
    from_rest(
        "--speed",
        "speed [rad/s, or rpm with --rpm]",
        on_film="100 rad/s",
        why="have no equilibrium at rest",
    ),
    rpm("--speed is in rpm"),
    opt("--modes", type=_count(1, 1000), default=6, help="number of modes (lowest first)"),
    *common(quick="2 modes instead of --modes"),
]


def run(args) -> int:
    """Damped modes at one speed: a 3-D and a two-plane plot per mode and a text table."""
    from .. import plots

    rotor, out, (txt,) = _start(args, "modes.txt", netcdf=False)
    said = f"modes at {_fmt_speed(100.0)}"
    speed = _from_rest(_rad_s(args.speed, args.rpm), rotor, 100.0, "--speed", said)
    shapes = rotor.mode_shapes(speed, 2 if args.quick else args.modes)
    rows = [
        f"modes of {args.model} at {_fmt_speed(speed)}",
        " mode   frequency [Hz]  damping ratio     log dec  whirl",
    ]
    for k in shapes.mode.values:
        m = shapes.sel(mode=k)
        rows.append(
            f"{k:5d}  {float(m.frequency_hz):15.6g}  {float(m.damping_ratio):13.5g}  "
            f"{float(m.log_dec):10.5g}  {m.whirl.item()}"
        )
        for name, plot in (("3d", plots.mode_shape_3d), ("2d", plots.mode_shape_2d)):
            _save(plot(shapes, int(k)), out / f"mode_{k}_{name}.png")
    table = "\n".join(rows)
    txt.write_text(table + "\n")
    print(table)
    print(f"wrote {txt} and mode_<k>_3d.png, mode_<k>_2d.png in {out}")
    return EXIT_OK

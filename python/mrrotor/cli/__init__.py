"""The ``mrrotor`` command line.

Every command reads a model (a TOML file or a built-in example) and writes its results into the
output folder ``--out``. Errors end in one line ``mrrotor: error: ...`` and an exit code:
0 success, 2 bad input (arguments, model, paths), 3 a computation that failed (e.g. journal
contact, no convergence), 4 an unexpected error (``--traceback`` shows where), 130 Ctrl-C (the
command stops within a second and writes its data file with the results so far, without its
figure: ``mrrotor plot`` draws it).
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model.examples import NAMES

EXIT_OK, EXIT_INPUT, EXIT_FAILED, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 2, 3, 4, 130
RPM = 60.0 / (2.0 * np.pi)
EXAMPLES = NAMES
MODEL_HELP = (
    "a model file (TOML, see docs/model-format.md) or a built-in example: "
    + ", ".join(EXAMPLES)
    + " (NAME:finite for its finite-length film bearings)"
)
MAX_POINTS = 100_000  # speeds of a Campbell diagram, values of a list option


class InputError(ModelError):
    """Bad command-line input that the parser cannot see (paths, models)."""


# -- input -----------------------------------------------------------------------------------
def _load_model(spec: str):
    from ..model import examples
    from ..model.io import read_toml

    if spec in examples.NAMES:
        return examples.load(spec)
    name, _, film = spec.partition(":")
    if name in examples.NAMES and not Path(spec).exists():
        if film not in examples.FILMS:
            raise InputError(
                f"model {spec!r}: the film of a built-in example is one of "
                f"{', '.join(examples.FILMS)} (e.g. {name}:finite)"
            )
        try:
            return examples.load(name, film)
        except ValueError as e:
            raise InputError(f"model {spec!r}: {e}") from None
    p = Path(spec)
    if not spec or not p.exists():
        raise InputError(
            f"model {spec!r} is neither a file nor a built-in example ({', '.join(examples.NAMES)})"
        )
    return read_toml(p)  # refuses a folder, a device or a pipe, naming it


def _has_film(rotor) -> bool:
    """Whether the rotor rides on film bearings (no load capacity at rest)."""
    return bool(rotor.nonlinear_bearings)


def _values(option: str):
    """Parser of 'a:b:n' (n values from a to b) or 'v1,v2,...'."""

    def parse(text: str) -> np.ndarray:
        try:
            if ":" in text:
                a, b, count = text.split(":")
                n = int(count)
                if not 1 <= n <= MAX_POINTS:
                    raise ValueError
                v = np.linspace(float(a), float(b), n)
            else:
                v = np.array([float(x) for x in text.split(",")])
            if not np.all(np.isfinite(v)) or v.size > MAX_POINTS:
                raise ValueError
            return v
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r}: expected START:STOP:COUNT (COUNT 1..{MAX_POINTS}) or a "
                "comma-separated list of finite numbers"
            ) from None

    return parse


def _number(low: float | None = None, strict: bool = True):
    """Parser of a finite number (> low, or >= low with strict=False)."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not np.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r} must be finite")
        if low is not None and (v <= low if strict else v < low):
            raise argparse.ArgumentTypeError(f"{text!r} must be {'>' if strict else '>='} {low:g}")
        return v

    return parse


def _count(low: int, high: int):
    """Parser of a whole number in [low, high]."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not low <= v <= high:
            raise argparse.ArgumentTypeError(f"{text!r} must lie in {low}..{high}")
        return v

    return parse


_positive = _number(0.0)


def _spectral_radius(text: str) -> float:
    """Parser of --rho-inf: a number in [0, 1]."""
    v = _number(0.0, strict=False)(text)
    if v > 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} must lie in [0, 1]")
    return v


def _rho_inf(p):
    p.add_argument(
        "--rho-inf",
        type=_spectral_radius,
        default=1.0,
        help="spectral radius at infinite step of the generalized-alpha method, in [0, 1] "
        "(1: average acceleration; 0.8-0.9 damps the modes far above 1/dt)",
    )


def _rad_s(value, rpm: bool):
    """A speed given on the command line, in rad/s (from rpm with --rpm)."""
    return value / RPM if rpm else value


def _out_dir(path: str) -> Path:
    """The output folder, created and checked (a writable folder) before any computation."""
    if not path.strip():
        raise InputError(f"--out {path!r}: give the output folder (e.g. --out out, or . for here)")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {path!r} is a file: --out is the output folder")
    if not out.exists() and out.suffix in (".nc", ".png", ".zarr", ".toml", ".json"):
        raise InputError(
            f"--out {path!r} looks like a file name: --out is the output folder (every command "
            "writes its files, named after the command, into it)"
        )
    out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK | os.X_OK):
        raise InputError(f"--out {path!r}: the folder is not writable")
    return out


def _targets(out: Path, *names: str) -> list[Path]:
    """Output files in ``out``, checked: none may be a folder."""
    paths = [out / n for n in names]
    for p in paths:
        if p.is_dir():
            raise InputError(f"{p} is a folder: cannot write the result there")
    return paths


def _save(fig, path: Path):
    import matplotlib.pyplot as plt

    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def _prepare_output() -> None:
    """Load what writing a result needs before computing (h5netcdf, and what xarray imports on
    its first dataset and its first write, e.g. dask's scheduler: about a second): a missing
    ``io`` extra is said before the work, and after Ctrl-C the result so far is written at once."""
    import io

    import xarray as xr

    from .._extras import require

    require("h5netcdf", "io")
    xr.Dataset({"x": ("t", np.zeros(1))}).to_netcdf(io.BytesIO(), engine="h5netcdf")


def _interrupted(nc: Path, what: str) -> int:
    """After Ctrl-C: ``what`` was written to ``nc``; no figure is drawn, so that the command
    stops at once (``mrrotor plot`` draws it from the file)."""
    print(f"interrupted: {what} in {nc} (no figure: mrrotor plot {nc} draws it)")
    return EXIT_INTERRUPTED


def _fmt_speed(w: float) -> str:
    return f"{w:.4g} rad/s ({w * RPM:.0f} rpm)"


# -- commands --------------------------------------------------------------------------------
def _cmd_campbell(args) -> int:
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


def _largest_orbit_node(ds) -> int:
    half = ds.isel(time=slice(len(ds.time) // 2, None))
    amp = np.hypot(half.x.max("time") - half.x.min("time"), half.y.max("time") - half.y.min("time"))
    return int(ds.node.values[int(np.nanargmax(amp.values))])


def _cmd_simulate(args) -> int:
    from .. import plots
    from ..model.io import save_netcdf

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    nc, png, partial = _targets(out, "simulation.nc", "simulation.png", "simulation.partial.nc")
    _prepare_output()
    speed = _rad_s(args.speed, args.rpm)
    rev = 2 * np.pi / speed
    revs = 10 if args.quick else args.revs
    duration = args.duration if args.duration is not None else revs * rev
    dt = args.dt if args.dt is not None else rev / args.steps_per_rev
    nodes = args.nodes or list(range(rotor.n_nodes))
    try:
        ds = rotor.simulate(
            speed,
            duration,
            dt,
            initial=args.initial,
            nodes=nodes,
            decimation=args.decimation,
            rho_inf=args.rho_inf,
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
    print(f"wrote {nc} and {png}")
    return EXIT_OK


def _steady_options(args) -> dict:
    if args.quick:
        d = dict(transient_revs=20, record_revs=16, steps_per_rev=64, trace_per_rev=16)
    else:
        d = dict(
            transient_revs=args.transient_revs,
            record_revs=args.record_revs,
            steps_per_rev=args.steps_per_rev,
            trace_per_rev=args.trace_per_rev,
        )
    return {**d, "rho_inf": args.rho_inf}


def _speeds_arg(args, values) -> np.ndarray:
    w = _rad_s(values, args.rpm)
    if args.quick and w.size > 3:
        w = np.linspace(w[0], w[-1], 3)
    if np.any(w == 0):
        raise InputError("speeds: a steady state needs a nonzero speed")
    return w


def _cmd_sweep(args) -> int:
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


def _cmd_continue(args) -> int:
    """Branches of equilibria / periodic orbits with their bifurcation points."""
    from .. import plots
    from ..analysis.continuation import continuation

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    nc, png = _targets(out, "continuation.nc", "continuation.png")
    _prepare_output()
    speed = None if args.speed is None else float(_rad_s(args.speed, args.rpm))
    if args.parameter != "speed" and speed is None:
        raise InputError(f"--speed: a continuation in {args.parameter} needs the running speed")
    start, stop = _continuation_range(rotor, args)
    res = continuation(
        rotor,
        args.parameter,
        start,
        stop,
        speed=speed,
        node=args.node,
        kind=args.kind,
        period=args.period,
        steps_per_rev=64 if args.quick else args.steps_per_rev,
        max_points=min(args.max_points, 15) if args.quick else args.max_points,
        max_branches=args.max_branches,
        step=args.step,
        max_step=max(args.max_step, args.step),
        switch=not args.no_switch,
        progress=not args.quiet,
    )
    res.save(nc)
    if res.interrupted:
        return _interrupted(nc, "the branches computed so far")
    _save(plots.continuation(res, node=args.node), png)
    for i, b in enumerate(res.branches):
        print(f"branch {i} ({b.attrs['kind']}): {b.sizes['point']} points; {b.attrs['end']}")
    if "rho_inf_note" in res.attrs:
        print(f"note: {res.attrs['rho_inf_note']}")
    unit = " rad/s" if args.parameter == "speed" else ""
    for s in res.special_points:
        extra = ""
        if s.kind == "hopf":
            extra = f", whirl frequency {s.frequency:.6g} rad/s"
        elif s.kind == "neimark_sacker":
            extra = f", angle {s.angle:.6g} rad"
        if s.criticality:
            extra += f", {s.criticality}"
        if s.mode and s.whirl not in (None, "none"):
            extra += ", " + " ".join(w for w in (s.whirl, s.mode_shape, "mode") if w)
        if not s.refined:
            extra += ", not refined"
        print(
            f"  {s.kind} at {args.parameter} = {s.parameter:.10g}{unit} (branch {s.branch}{extra})"
        )
    for u in res.unresolved:
        print(
            f"  unresolved {u.kind} between {u.lo:.8g} and {u.hi:.8g}{unit} (branch {u.branch}): "
            f"{u.reason}"
        )
    print(f"wrote {nc} and {png}")
    return EXIT_OK


def _continuation_range(rotor, args) -> tuple[float, float]:
    """--start and --stop, in SI units, with defaults from the model (see ``ranges``)."""
    from ..analysis import ranges

    speed = args.parameter == "speed"
    start = None if args.start is None else (_rad_s(args.start, args.rpm) if speed else args.start)
    stop = None if args.stop is None else (_rad_s(args.stop, args.rpm) if speed else args.stop)
    if start is None or stop is None:
        lo, hi, how = (
            ranges.speed_range(rotor) if speed else ranges.parameter_range(rotor, args.parameter)
        )
        start = lo if start is None else start
        stop = hi if stop is None else stop
        unit = " rad/s" if speed else ""
        print(f"continuation from {start:.6g} to {stop:.6g}{unit} ({how}; set --start and --stop)")
    return float(start), float(stop)


def _cmd_waterfall(args) -> int:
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


def _cmd_runup(args) -> int:
    from .. import plots
    from ..analysis.diagrams import run_up
    from ..model.io import save_netcdf

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    nc, png = _targets(out, "runup.nc", "runup.png")
    _prepare_output()
    end = _rad_s(args.end, args.rpm)
    if args.start is not None:
        start = _rad_s(args.start, args.rpm)
    else:
        start = 0.05 * end if _has_film(rotor) else 0.0
        if start > 0:
            print(
                f"the ramp starts at {_fmt_speed(start)} (5 % of the end speed): film bearings "
                "carry no load at rest; set --start to change"
            )
    duration = min(args.duration, 0.5) if args.quick else args.duration
    ru = run_up(
        rotor,
        start,
        end,
        duration,
        node=args.node,
        steps_per_rev=32 if args.quick else args.steps_per_rev,
        progress=not args.quiet,
        partial_ok=True,
        **_currents(args),
    )
    save_netcdf(ru, nc)
    if ru.attrs.get("interrupted"):
        return _interrupted(nc, "the diagram up to the speed reached")
    _save(plots.run_up(ru), png)
    if ru.speed.size:
        from ..analysis.diagrams import MEASURABLE

        w = ru.attrs["peak_speed_y"]
        top = float(np.max(ru.amplitude_y_smooth.values))
        if ru.attrs["peak_interior_y"]:
            where = "a resonance peak"
        elif top <= MEASURABLE:
            where = "no measurable vibration (below a picometre)"
        else:
            where = "at an end of the ramp, no resonance peak inside it"
        print(
            f"largest vertical amplitude (smoothed) {top * 1e6:.4g} um at {_fmt_speed(w)}: {where}"
        )
    if ru.attrs["error"]:
        print(f"the run stopped early: {ru.attrs['error']}")
    print(f"wrote {nc} and {png}")
    return EXIT_FAILED if ru.attrs["error"] else EXIT_OK


def _cmd_plot(args) -> int:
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


def _cmd_reproduce(args) -> int:
    import json

    from ..plots.reproduce import reproduce

    out = _out_dir(args.out)
    (merit_file,) = _targets(out, "figures_of_merit.json")
    results = reproduce(args.target, out, quick=args.quick, film=args.film)
    for target, merit in results.items():
        print(f"== {target} ({merit['seconds']:.1f} s)")
        for k, v in merit.items():
            if k not in ("seconds", "caveats"):
                print(f"  {k}: {json.dumps(v, default=float)}")
        for note in merit.get("caveats", []):
            print(f"  note: {note}")
    merit_file.write_text(json.dumps(results, indent=1, default=float))
    print(f"wrote the figures and their data to {out}/ ({merit_file.name})")
    return EXIT_OK


def _currents(args) -> dict:
    """The coil current of every MR device (``--current``), as keyword arguments."""
    return {} if getattr(args, "current", None) is None else {"currents": args.current}


def _current_option(p):
    p.add_argument(
        "--current",
        type=_number(),
        default=None,
        help="coil current of every MR bearing and MR damper [A] (default: the model's)",
    )


def _cmd_demo(args) -> int:
    """Run-ups of the MR-damped rotor without and with current and with two current schedules."""
    import json

    from .. import plots
    from ..analysis.mr_demo import damper_demo
    from ..model.io import save_netcdf

    out = _out_dir(args.out)
    names = ("off", "on", "window", "outside")
    files = _targets(out, *(f"mr_damper_{n}.nc" for n in names), "mr_damper.png", "mr_damper.json")
    runs, merit = damper_demo(quick=args.quick, progress=not args.quiet)
    for path, ru in zip(files[:4], runs.values(), strict=True):
        save_netcdf(ru, path)
    _save(plots.mr_run_ups(runs, merit), files[-2])
    files[-1].write_text(json.dumps(merit, indent=1))
    lo, hi = merit["switch_on_hz"], merit["switch_off_hz"]
    labels = {
        "off": "0 A",
        "on": "1 A",
        "window": f"1 A in {lo:.1f}-{hi:.1f} Hz, else 0 A",
        "outside": f"0 A in {lo:.1f}-{hi:.1f} Hz, else 1 A",
    }
    for n in names:
        m = merit[n]
        print(
            f"{labels[n]:>38}: peak {m['peak_um']:6.1f} um ({m['peak_change_pct']:+.0f} %) "
            f"at {m['critical_hz']:5.1f} Hz ({m['critical_change_pct']:+.0f} %)"
        )
    w, o = merit["window"]["peak_um"], merit["outside"]["peak_um"]
    print(
        f"schedules: current on through the critical region ({w:.1f} um) against the reverse "
        f"({o:.1f} um): on, the stiffer supports move the critical speed above the window; "
        "off again above the crossover, the soft supports' critical lies behind: neither "
        "resonance is met; the reverse passes the 0 A critical undamped"
    )
    print(f"wrote {', '.join(str(f) for f in files)}")
    failed = any("error" in merit[n] for n in names)
    return EXIT_FAILED if failed else EXIT_OK


# -- parser ----------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, like every other error."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"mrrotor: error: {message} (see '{self.prog} --help')\n")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Help with the default of every option that has one."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            "default" not in text
            and action.option_strings
            and not any(action.default is v for v in (None, False, argparse.SUPPRESS))
            and action.nargs != 0
        ):
            text += " (default: %(default)s)"
        return text


EPILOG = f"""\
built-in examples: {", ".join(EXAMPLES)} (NAME:finite: on finite-length film bearings)
every command writes its files into the folder --out (default: out)
exit codes: 0 done, 2 bad input, 3 computation failed, 4 unexpected error, 130 interrupted
"""


def _model(p):
    p.add_argument("model", help=MODEL_HELP)


def _common(p, quick: str | None = None):
    p.add_argument(
        "--out",
        default="out",
        help="output folder (created if needed; files named after the command)",
    )
    if quick:
        p.add_argument("--quick", action="store_true", help=quick)
    p.add_argument(
        "--traceback",
        action="store_true",
        default=argparse.SUPPRESS,
        help="show the trace of an error",
    )


def _progress(p):
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _steady(p):
    p.add_argument(
        "--transient-revs",
        type=_count(0, 1_000_000),
        default=200,
        help="revolutions integrated and discarded before recording",
    )
    p.add_argument(
        "--record-revs",
        type=_count(1, 100_000),
        default=64,
        help="revolutions recorded (one section point each)",
    )
    p.add_argument(
        "--steps-per-rev", type=_count(8, 65_536), default=256, help="time steps per revolution"
    )
    p.add_argument(
        "--trace-per-rev",
        type=_count(1, 65_536),
        default=32,
        help="samples per revolution kept for spectra (divides --steps-per-rev)",
    )
    _rho_inf(p)


def _cmd_modes(args) -> int:
    """Damped modes at one speed: a 3-D and a two-plane plot per mode and a text table."""
    from .. import plots

    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    (txt,) = _targets(out, "modes.txt")
    if args.speed is not None:
        speed = _rad_s(args.speed, args.rpm)
    else:
        speed = 100.0 if _has_film(rotor) else 0.0
        if speed > 0:
            print(
                f"modes at {_fmt_speed(speed)}: film bearings carry no load at rest (no "
                "equilibrium at speed 0); set --speed to change"
            )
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


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = _Parser(
        prog="mrrotor",
        description="Nonlinear rotordynamics: finite-element rotors on journal and "
        "magnetorheological bearings (SI units; speeds in rad/s, or rpm with --rpm).",
        epilog=EPILOG,
        formatter_class=_Formatter,
    )
    p.add_argument("--version", action="version", version=f"mrrotor {__version__}")
    p.add_argument("--traceback", action="store_true", help="show the trace of an error")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help):
        return sub.add_parser(
            name, help=help, description=help + ".", epilog=EPILOG, formatter_class=_Formatter
        )

    c = command(
        "demo", "Demonstrations on built-in rotors (mr-damper: run-ups with and without current)"
    )
    c.add_argument("name", choices=["mr-damper"], help="the demonstration")
    _common(c, quick="shorter run-ups with fewer steps per revolution (a smoke test)")
    _progress(c)
    c.set_defaults(func=_cmd_demo)

    c = command("campbell", "Campbell diagram and critical speeds of a model")
    _model(c)
    c.add_argument("--max-rpm", type=_positive, default=30000.0, help="highest speed [rpm]")
    c.add_argument(
        "--min-rpm",
        type=_number(0.0, strict=False),
        default=None,
        help="lowest speed [rpm] (default: 0 on linear bearings, 1 %% of --max-rpm on film "
        "bearings, which have no equilibrium at rest)",
    )
    c.add_argument("--points", type=_count(2, MAX_POINTS), default=61, help="number of speeds")
    c.add_argument("--modes", type=_count(1, 1000), default=8, help="number of modes")
    _common(c, quick="11 speeds instead of --points")
    c.set_defaults(func=_cmd_campbell)

    s = command("simulate", "nonlinear time response of a model")
    _model(s)
    _current_option(s)
    s.add_argument(
        "--speed", type=_positive, default=100.0, help="running speed [rad/s, or rpm with --rpm]"
    )
    s.add_argument("--rpm", action="store_true", help="--speed is in rpm")
    s.add_argument(
        "--duration",
        type=_positive,
        default=None,
        help="simulated time [s] (default: --revs revolutions at --speed)",
    )
    s.add_argument(
        "--revs",
        type=_count(1, 10_000_000),
        default=50,
        help="revolutions simulated when --duration is not given",
    )
    s.add_argument(
        "--dt",
        type=_positive,
        default=None,
        help="time step [s] (default: one revolution / --steps-per-rev)",
    )
    s.add_argument(
        "--steps-per-rev",
        type=_count(8, 65_536),
        default=256,
        help="time steps per revolution when --dt is not given",
    )
    s.add_argument(
        "--nodes",
        type=_count(0, 10**6),
        nargs="*",
        metavar="NODE",
        help="nodes to record (default: all)",
    )
    s.add_argument(
        "--decimation", type=_count(1, 10**9), default=1, help="keep every k-th time step"
    )
    s.add_argument(
        "--initial",
        choices=["equilibrium"],
        default=None,
        help="start from the static equilibrium (default: at rest on the bearing centres)",
    )
    s.add_argument(
        "--plot-node",
        type=_count(0, 10**6),
        default=None,
        help="node of the orbit plot (default: the recorded node with the largest orbit)",
    )
    _rho_inf(s)
    _progress(s)
    _common(s, quick="10 revolutions instead of --revs")
    s.set_defaults(func=_cmd_simulate)

    w = command("sweep", "bifurcation diagram: steady responses over a model parameter")
    _model(w)
    w.add_argument(
        "--parameter",
        default="speed",
        help="path of the swept parameter, e.g. couplings[0].radial_offset, bearings[1].current, "
        "disks[0].unbalance, or speed",
    )
    w.add_argument(
        "--values",
        type=_values("--values"),
        default="50:500:10",
        help="START:STOP:COUNT or v1,v2,... in SI units (rad/s, or rpm with --rpm, for speed)",
    )
    w.add_argument(
        "--speed",
        type=_positive,
        default=None,
        help="running speed when the parameter is not speed [rad/s, or rpm with --rpm] "
        "(default: 100 rad/s)",
    )
    w.add_argument("--rpm", action="store_true", help="speeds are in rpm")
    w.add_argument("--node", type=_count(0, 10**6), default=0, help="node sampled")
    w.add_argument(
        "--store",
        default=None,
        help="Zarr store (a dedicated folder): written point by point, resumed when it exists",
    )
    w.add_argument("--scheduler", default=None, help="address of a dask.distributed scheduler")
    w.add_argument(
        "--continuation",
        action="store_true",
        help="start each point from the previous one's final state",
    )
    _steady(w)
    _progress(w)
    _common(w, quick="at most 3 values and short records (a smoke test)")
    w.set_defaults(func=_cmd_sweep)

    c = command(
        "continue",
        "continuation: branches of periodic orbits or equilibria, stable and unstable, with their "
        "folds, period doublings, Neimark-Sacker and Hopf points",
    )
    _model(c)
    c.add_argument(
        "--parameter",
        default="speed",
        help="continued parameter: speed, or a model path such as couplings[0].radial_offset, "
        "bearings[1].current, disks[0].unbalance (SI units)",
    )
    c.add_argument(
        "--start",
        type=_number(),
        default=None,
        help="first parameter value (SI; rad/s for speed, rpm with --rpm); default from the "
        "model: for speed, half the lower of the first critical speed and the whirl threshold "
        "(from the linear stability of the equilibrium at 24 speeds from 20 to 5000 rad/s; that "
        "range if neither is found), for a model parameter half its value",
    )
    c.add_argument(
        "--stop",
        type=_number(),
        default=None,
        help="last parameter value (SI; rad/s for speed, rpm with --rpm); default from the "
        "model: for speed, 1.5 times the higher of the first critical speed and the whirl "
        "threshold, for a model parameter 1.5 times its value",
    )
    c.add_argument(
        "--speed",
        type=_positive,
        default=None,
        help="running speed [rad/s, rpm with --rpm] for a model parameter",
    )
    c.add_argument("--rpm", action="store_true", help="speeds (and a speed range) in rpm")
    c.add_argument(
        "--node", type=_count(0, 10**6), default=0, help="node whose orbit measures are kept"
    )
    c.add_argument(
        "--kind",
        choices=["auto", "periodic", "equilibrium"],
        default="auto",
        help="periodic orbits (forced rotors), equilibria (unforced), or auto",
    )
    c.add_argument("--period", type=_count(1, 64), default=1, help="revolutions of a forced orbit")
    c.add_argument(
        "--steps-per-rev",
        type=_count(8, 65_536),
        default=256,
        help="time steps per revolution (per period of a limit cycle)",
    )
    c.add_argument("--max-points", type=_count(1, 100_000), default=200, help="points per branch")
    c.add_argument("--max-branches", type=_count(1, 100), default=8, help="branches in all")
    c.add_argument(
        "--step",
        type=_positive,
        default=0.02,
        help="first arclength step [fraction of the parameter range]",
    )
    c.add_argument(
        "--max-step",
        type=_positive,
        default=0.1,
        help="largest arclength step [fraction of the parameter range]",
    )
    c.add_argument(
        "--no-switch",
        action="store_true",
        help="do not start branches at period-doubling and Hopf points",
    )
    _progress(c)
    _common(c, quick="64 steps per revolution and at most 15 points per branch")
    c.set_defaults(func=_cmd_continue)

    wf = command("waterfall", "waterfall (cascade): steady spectra over a speed range")
    _model(wf)
    wf.add_argument(
        "--speeds",
        type=_values("--speeds"),
        default="50:500:10",
        help="START:STOP:COUNT or v1,v2,... [rad/s, or rpm with --rpm]",
    )
    wf.add_argument("--rpm", action="store_true", help="--speeds are in rpm")
    wf.add_argument("--node", type=_count(0, 10**6), default=0, help="node sampled")
    wf.add_argument("--direction", choices=["x", "y"], default="y", help="displacement analysed")
    _steady(wf)
    _progress(wf)
    _common(wf, quick="3 speeds and short records (a smoke test)")
    wf.set_defaults(func=_cmd_waterfall)

    ru = command("runup", "run-up: response under a linear speed ramp")
    _model(ru)
    _current_option(ru)
    ru.add_argument(
        "--start",
        type=_number(0.0, strict=False),
        default=None,
        help="start speed [rad/s, or rpm with --rpm] (default: 0 on linear bearings, 5 %% of "
        "--end on film bearings, which carry no load at rest)",
    )
    ru.add_argument(
        "--end", type=_positive, default=500.0, help="end speed [rad/s, or rpm with --rpm]"
    )
    ru.add_argument("--rpm", action="store_true", help="--start and --end are in rpm")
    ru.add_argument("--duration", type=_positive, default=2.0, help="ramp duration [s]")
    ru.add_argument(
        "--steps-per-rev",
        type=_count(8, 65_536),
        default=128,
        help="time steps per revolution at the highest speed",
    )
    ru.add_argument("--node", type=_count(0, 10**6), default=0, help="node sampled")
    _progress(ru)
    _common(ru, quick="at most 0.5 s of ramp with 32 steps per revolution (a smoke test)")
    ru.set_defaults(func=_cmd_runup)

    rp = command("reproduce", "reproduce a figure of the reference paper (section 6)")
    rp.add_argument(
        "target",
        choices=["fig6", "fig7", "fig9", "fig10", "fig11", "fig13", "fig14", "all"],
        help="figure to reproduce, or all",
    )
    rp.add_argument(
        "--film",
        choices=["short", "finite"],
        default="short",
        help="film model of the journal bearings: the paper's short bearings, or finite-length "
        "films of the same geometry (files suffixed _finite)",
    )
    _common(rp, quick="reduced runs (fewer points, shorter records)")
    rp.set_defaults(func=_cmd_reproduce)

    pl = command("plot", "plot a result (a netCDF file or a sweep store)")
    pl.add_argument("result", help="a result file (.nc) or a sweep store (folder)")
    pl.add_argument(
        "--node",
        type=_count(0, 10**6),
        default=None,
        help="node of an orbit plot (default: the node with the largest orbit)",
    )
    pl.add_argument(
        "--last-revs",
        type=_positive,
        default=10.0,
        help="revolutions shown at the end of a time response (orbit plots)",
    )
    pl.add_argument(
        "--out",
        default=None,
        help="output folder (default: the result's folder); the PNG is named after the result",
    )
    pl.add_argument(
        "--traceback",
        action="store_true",
        default=argparse.SUPPRESS,
        help="show the trace of an error",
    )
    pl.set_defaults(func=_cmd_plot)

    mo = command("modes", "damped mode shapes at one speed (plots and a table)")
    _model(mo)
    mo.add_argument(
        "--speed",
        type=_number(0.0, strict=False),
        default=None,
        help="speed [rad/s, or rpm with --rpm] (default: 0 on linear bearings, 100 rad/s on film "
        "bearings, which have no equilibrium at rest)",
    )
    mo.add_argument("--rpm", action="store_true", help="--speed is in rpm")
    mo.add_argument(
        "--modes", type=_count(1, 1000), default=6, help="number of modes (lowest first)"
    )
    _common(mo, quick="2 modes instead of --modes")
    mo.set_defaults(func=_cmd_modes)
    return p


# -- running ---------------------------------------------------------------------------------
def _quiet_warnings() -> None:
    """Model warnings once each, as one readable line."""
    import warnings

    from ..model.parts import ModelWarning

    show = warnings.showwarning
    seen: set[str] = set()

    def brief(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, ModelWarning | RuntimeWarning):
            if str(message) not in seen:
                seen.add(str(message))
                print(f"mrrotor: warning: {message}", file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)

    warnings.showwarning = brief


def _error_classes():
    """(bad input, failed computation) exception classes."""
    from .. import errors

    bad = (errors.ModelError, errors.StateError, InputError)
    failed = (errors.SimulationError, errors.ConvergenceError)
    return bad, failed


def _one_line(e: BaseException) -> str:
    if isinstance(e, OSError) and e.filename:
        text = f"{e.strerror or type(e).__name__}: {e.filename}"
    else:
        text = " ".join(str(e).split()) or type(e).__name__
    notes = getattr(e, "__notes__", None) or []
    return "; ".join([text, *(" ".join(n.split()) for n in notes)])


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (also for --help, --version and usage
    errors, which argparse ends with SystemExit)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else EXIT_INPUT
    show_trace = bool(getattr(args, "traceback", False))
    _quiet_warnings()
    try:
        from .. import errors

        bad, failed = _error_classes()
        err: Exception
        try:
            return args.func(args)
        except errors.MrrotorError as e:
            # a failed computation first: a contact during a run is also a StateError
            err, code = e, EXIT_FAILED if isinstance(e, RuntimeError) else EXIT_INPUT
        except failed as e:
            err, code = e, EXIT_FAILED
        except bad as e:
            err, code = e, EXIT_INPUT
        except OSError as e:
            err, code = e, EXIT_INPUT
        except ValueError as e:
            err, code = e, EXIT_INPUT
        except RuntimeError as e:
            err, code = e, EXIT_FAILED
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as e:  # also a panic of the compiled core (a BaseException)
            if show_trace:
                traceback.print_exc()
            print(
                f"mrrotor: error: unexpected {type(e).__name__}: {_one_line(e)} "
                "(run with --traceback to see where)",
                file=sys.stderr,
            )
            return EXIT_INTERNAL
        if show_trace:
            traceback.print_exc()
        print(f"mrrotor: error: {_one_line(err)}", file=sys.stderr)
        return code
    except KeyboardInterrupt:
        print("mrrotor: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def run() -> None:
    """Entry point of the ``mrrotor`` script and of ``python -m mrrotor``."""
    code = main()
    if code == EXIT_INTERRUPTED:
        # After Ctrl-C what was computed is written and its files closed: leave without the
        # interpreter's teardown of its modules (half a second with numpy, xarray, matplotlib
        # and dask loaded), so that the prompt comes back at once.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    raise SystemExit(code)


if __name__ == "__main__":
    run()

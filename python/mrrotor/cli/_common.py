"""What the commands share: exit codes, parsers of option values, the model argument, the output
folder and files, the help formatter."""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
_non_negative = _number(0.0, strict=False)
_node = _count(0, 10**6)  # parser of a node number


def _spectral_radius(text: str) -> float:
    """Parser of --rho-inf: a number in [0, 1]."""
    v = _number(0.0, strict=False)(text)
    if v > 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} must lie in [0, 1]")
    return v


def _rad_s(value, rpm: bool):
    """A speed given on the command line, in rad/s (from rpm with --rpm); None if not given."""
    if value is None:
        return None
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


def _start(args, *names: str, netcdf: bool = True) -> tuple[Any, Path, list[Path]]:
    """The model, the output folder and the output files of a command, checked in this order
    before any computation; with ``netcdf``, also what writing its result needs is loaded (see
    :func:`_prepare_output`)."""
    rotor = _load_model(args.model)
    out = _out_dir(args.out)
    paths = _targets(out, *names)
    if netcdf:
        _prepare_output()
    return rotor, out, paths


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


def _from_rest(
    value, rotor, on_film: float, option: str, said: str, why: str = " (no equilibrium at speed 0)"
) -> float:
    """A lowest speed given on the command line as ``option`` (see :func:`from_rest`), or its
    default: 0 on linear bearings; on film bearings ``on_film``, said in a line that begins with
    ``said`` (where the speed starts) and tells why and how to change it."""
    if value is not None:
        return value
    if not _has_film(rotor):
        return 0.0
    print(f"{said}: film bearings carry no load at rest{why}; set {option} to change")
    return on_film


def _fmt_speed(w: float) -> str:
    return f"{w:.4g} rad/s ({w * RPM:.0f} rpm)"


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


def _currents(args) -> dict:
    """The coil current of every MR device (``--current``), as keyword arguments."""
    return {} if getattr(args, "current", None) is None else {"currents": args.current}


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


# -- options: the commands' parsers are built from these tables -----------------------------
@dataclass(frozen=True)
class Opt:
    """One ``add_argument`` call: its positional and keyword arguments."""

    args: tuple[str, ...]
    kwargs: dict[str, Any]


def opt(*args: str, **kwargs: Any) -> Opt:
    return Opt(args, kwargs)


def add_options(parser: argparse.ArgumentParser, options: list[Opt]) -> None:
    for o in options:
        parser.add_argument(*o.args, **o.kwargs)


def flag(name: str, help: str) -> Opt:
    """An option without a value: True when given."""
    return opt(name, action="store_true", help=help)


MODEL = [opt("model", help=MODEL_HELP)]
PROGRESS = [flag("--quiet", "no progress bar")]
CURRENT = [
    opt(
        "--current",
        type=_number(),
        default=None,
        help="coil current of every MR bearing and MR damper [A] (default: the model's)",
    )
]
RHO_INF = [
    opt(
        "--rho-inf",
        type=_spectral_radius,
        default=1.0,
        help="spectral radius at infinite step of the generalized-alpha method, in [0, 1] "
        "(1: average acceleration; 0.8-0.9 damps the modes far above 1/dt)",
    )
]


def node(help: str = "node sampled") -> Opt:
    return opt("--node", type=_node, default=0, help=help)


def rpm(help: str) -> Opt:
    """--rpm, ``help`` saying which speeds it turns to rpm."""
    return flag("--rpm", help)


def steps_per_rev(default: int = 256, help: str = "time steps per revolution") -> Opt:
    return opt("--steps-per-rev", type=_count(8, 65_536), default=default, help=help)


def from_rest(name: str, what: str, on_film: str, why: str) -> Opt:
    """A lowest speed ``name``, by default 0 on linear bearings and ``on_film`` on film bearings
    (``why``: which carry no load at rest); see :func:`_from_rest`."""
    return opt(
        name,
        type=_non_negative,
        default=None,
        help=f"{what} (default: 0 on linear bearings, {on_film} on film bearings, which {why})",
    )


STEADY = [
    opt(
        "--transient-revs",
        type=_count(0, 1_000_000),
        default=200,
        help="revolutions integrated and discarded before recording",
    ),
    opt(
        "--record-revs",
        type=_count(1, 100_000),
        default=64,
        help="revolutions recorded (one section point each)",
    ),
    steps_per_rev(),
    opt(
        "--trace-per-rev",
        type=_count(1, 65_536),
        default=32,
        help="samples per revolution kept for spectra (divides --steps-per-rev)",
    ),
    *RHO_INF,
]
TRACEBACK = opt(
    "--traceback",
    action="store_true",
    default=argparse.SUPPRESS,
    help="show the trace of an error",
)


def common(quick: str | None = None) -> list[Opt]:
    """--out, --quick (when the command has a quick mode, ``quick`` saying what it does) and
    --traceback."""
    out = [
        opt(
            "--out",
            default="out",
            help="output folder (created if needed; files named after the command)",
        )
    ]
    if quick:
        out.append(flag("--quick", quick))
    return [*out, TRACEBACK]

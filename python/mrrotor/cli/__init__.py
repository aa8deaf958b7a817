"""The ``mrrotor`` command line.

Every command reads a model (a TOML file or a built-in example) and writes its results into the
output folder ``--out``. Errors end in one line ``mrrotor: error: ...`` and an exit code:
0 success, 2 bad input (arguments, model, paths), 3 a computation that failed (e.g. journal
contact, no convergence), 4 an unexpected error (``--traceback`` shows where), 130 Ctrl-C (the
command stops within a second and writes its data file with the results so far, without its
figure: ``mrrotor plot`` draws it).

One module per command (:mod:`.campbell`, :mod:`.simulate`, ...), each with its ``NAME``,
``HELP``, ``OPTIONS`` (a table of the parser's arguments, the shared ones from
:mod:`._common`) and ``run(args) -> exit code``; :func:`build_parser` builds the parser from
them, in the order of :data:`COMMANDS`.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from . import (
    campbell,
    continuation,
    demo,
    modes,
    plot,
    reproduce,
    runup,
    simulate,
    sweep,
    waterfall,
)
from ._common import (
    EPILOG,
    EXIT_FAILED,
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    InputError,
    _Formatter,
    _Parser,
    add_options,
)

__all__ = [
    "COMMANDS",
    "EXIT_FAILED",
    "EXIT_INPUT",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "InputError",
    "build_parser",
    "main",
    "run",
]

COMMANDS = (demo, campbell, simulate, sweep, continuation, waterfall, runup, reproduce, plot, modes)
"""The commands, in the order of ``mrrotor --help``."""


# -- parser ----------------------------------------------------------------------------------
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
    for command in COMMANDS:
        c = sub.add_parser(
            command.NAME,
            help=command.HELP,
            description=command.HELP + ".",
            epilog=EPILOG,
            formatter_class=_Formatter,
        )
        add_options(c, command.OPTIONS)
        c.set_defaults(func=command.run)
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

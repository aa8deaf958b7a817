"""Fuzzing the command line: every command's options with hostile values (parsed, never run:
a valid command line can be a long computation by design), and the inputs checked after
parsing (the model, the output folder) on commands that stop there. The contract: a usage error
or a bad input ends in one line ``mrrotor: error: ...`` with exit code 2, never a traceback or
exit code 4 (an unexpected error)."""

from __future__ import annotations

import itertools

import hypothesis.strategies as st
import numpy as np
from fuzzing import COUNTS, examples, watchdog
from hypothesis import HealthCheck, given

from mrrotor import cli

HOSTILE = ["nan", "inf", "-inf", "-1", "0", "1e400", "abc", "", "1.5", "10**9", "1e300", "0x10"]
HOSTILE += ["2:1:0", "1:2:1000001", "1,,2", ":", "5:1:3", "1e-320", "99999999999999999999"]
# each command's options that take a value, as build_parser defines them
PARSER = cli.build_parser()
COMMANDS = {
    name: sorted(
        opt
        for action in sub._actions
        for opt in action.option_strings
        if opt.startswith("--") and action.nargs != 0 and opt not in ("--help", "--out")
    )
    for name, sub in PARSER._subparsers._group_actions[0].choices.items()
}
_COUNTER = itertools.count()


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(sorted(COMMANDS)))
    argv = [command]
    if command == "demo":
        argv.append(draw(st.sampled_from(["mr-damper", "bogus", ""])))
    elif command == "reproduce":
        argv.append(draw(st.sampled_from(["fig7", "all", "fig99", ""])))
    elif command == "plot":
        argv.append(draw(st.sampled_from(["missing.nc", ""])))
    else:
        argv.append(draw(st.sampled_from(["overhung_rotor", "misaligned_rotor:finite", "x:y"])))
    for opt in draw(st.lists(st.sampled_from(COMMANDS[command] or ["--bogus"]), max_size=3)):
        argv += [opt, draw(st.sampled_from(HOSTILE))]
    return argv


@examples(150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(command_lines())
def test_parsing_hostile_command_lines(capsys, argv):
    # parsing only: argparse either refuses the line (exit 2, one line) or gives typed values
    # (capsys is read and emptied by every example)
    capsys.readouterr()
    with watchdog():
        try:
            args = PARSER.parse_args(argv)
        except SystemExit as e:
            err = capsys.readouterr().err
            assert e.code == cli.EXIT_INPUT, (argv, e.code, err)
            assert err.startswith("mrrotor: error: ") and err.count("\n") == 1, err
            assert "Traceback" not in err
            COUNTS["refused"] += 1
            return
    for name, v in vars(args).items():
        if isinstance(v, float):
            assert np.isfinite(v), (argv, name, v)
        if isinstance(v, np.ndarray):
            assert v.size and np.all(np.isfinite(v)), (argv, name, v)
    COUNTS["finite"] += 1


@examples(40, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    st.sampled_from(["campbell", "simulate", "sweep", "continue", "waterfall", "runup", "modes"]),
    st.sampled_from(["", "/dev/null", "/dev/zero", "missing.toml", "folder", "bad.toml", "x:y"]),
    st.sampled_from(["", " ", "out", "file.txt", "out.nc"]),
)
def test_inputs_checked_after_parsing(tmp_path_factory, capsys, command, model, out):
    # a model or an output folder that cannot be used: exit 2 before any computation
    base = tmp_path_factory.mktemp(f"cli{next(_COUNTER)}")
    (base / "folder").mkdir()
    (base / "bad.toml").write_bytes(b"\xe9 = 1")
    (base / "file.txt").write_text("x")
    if model in ("folder", "bad.toml", "missing.toml"):
        model = str(base / model)
    out_dir = str(base / out) if out.strip() else out
    argv = [command, model, "--out", out_dir, "--quick"]
    with watchdog():
        code = cli.main(argv)
    err = capsys.readouterr().err
    assert code == cli.EXIT_INPUT, (argv, code, err)
    line = err.strip().splitlines()[-1]
    assert line.startswith("mrrotor: error: ") and "Traceback" not in err, err
    if out == "":
        assert "--out" in line or "model" in line, line
    COUNTS["refused"] += 1

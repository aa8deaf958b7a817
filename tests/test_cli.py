"""The command line on every built-in example: defaults that work, one-line errors with
distinct exit codes, output paths checked before computing, help for every option."""

import argparse

import numpy as np
import pytest
import xarray as xr
from memlimit import run_limited
from subproc import mrrotor, stops_in_time

import mrrotor as mr
from mrrotor import cli
from mrrotor.cli import main

EXAMPLES = mr.examples.NAMES
COMMANDS = {
    # command: (extra arguments, files written)
    "campbell": ([], ["campbell.png", "campbell.nc", "critical_speeds.txt"]),
    "simulate": (["--quiet"], ["simulation.nc", "simulation.png"]),
    "sweep": (["--quiet"], ["bifurcation.nc", "bifurcation.png"]),
    "waterfall": (["--quiet"], ["waterfall.nc", "waterfall.png"]),
    "runup": (["--quiet"], ["runup.nc", "runup.png"]),
    "modes": ([], ["modes.txt", "mode_0_3d.png", "mode_0_2d.png"]),
}


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln and not ln.startswith("mrrotor: warning:")]
    assert len(lines) == 1, err
    assert lines[0].startswith("mrrotor: error: ")
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("model", EXAMPLES)
@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_runs_on_every_example_with_its_defaults(tmp_path, capsys, command, model):
    extra, files = COMMANDS[command]
    assert main([command, model, "--quick", "--out", str(tmp_path), *extra]) == 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    assert "mrrotor: error" not in captured.err
    for f in files:
        assert (tmp_path / f).stat().st_size > 0, f
    # and the plot command reads back what it wrote
    for f in files:
        if f.endswith(".nc"):
            assert main(["plot", str(tmp_path / f), "--out", str(tmp_path / "plots")]) == 0
            assert (tmp_path / "plots" / f.replace(".nc", ".png")).stat().st_size > 5000


def test_film_bearing_rotors_start_above_zero_speed_and_say_so(tmp_path, capsys):
    assert main(["campbell", "misaligned_rotor", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "speeds start at 300 rpm" in out and "no equilibrium at speed 0" in out
    with xr.open_dataset(tmp_path / "campbell.nc", engine="h5netcdf") as camp:
        assert camp.speed.values[0] == pytest.approx(300 / 60 * 2 * np.pi)
    # the README's run-up, which crashed at speed 0
    args = ["runup", "misaligned_rotor", "--end", "600", "--duration", "2", "--quick"]
    assert main([*args, "--quiet", "--out", str(tmp_path)]) == 0
    assert "the ramp starts at 30 rad/s" in capsys.readouterr().out
    # linear bearings: from rest
    assert main(["campbell", "overhung_rotor", "--quick", "--out", str(tmp_path)]) == 0
    assert "speeds start" not in capsys.readouterr().out


def test_an_explicit_zero_speed_on_film_bearings_is_a_failed_computation(tmp_path, capsys):
    code = main(
        ["campbell", "misaligned_rotor", "--min-rpm", "0", "--quick", "--out", str(tmp_path)]
    )
    assert code == cli.EXIT_FAILED
    assert "equilibrium" in one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize(
    "argv,match",
    [
        (["campbell", "no_such_model"], "neither a file nor a built-in example"),
        (["simulate", "mr_rotor", "--speed", "-3"], "--speed"),
        (["simulate", "mr_rotor", "--speed", "nan"], "--speed"),
        (["simulate", "mr_rotor", "--nodes", "99", "--quick"], "node"),
        (["simulate", "mr_rotor", "--plot-node", "2.5"], "--plot-node"),
        (["sweep", "mr_rotor", "--parameter", "disks[0].colour", "--quick"], "colour"),
        (["sweep", "mr_rotor", "--values", "1:2:0"], "--values"),
        (["sweep", "mr_rotor", "--transient-revs", "-1"], "--transient-revs"),
        (["simulate", "mr_rotor", "--rho-inf", "1.5"], "--rho-inf"),
        (["sweep", "mr_rotor", "--rho-inf", "-0.1"], "--rho-inf"),
        (["waterfall", "mr_rotor", "--speeds", "fast"], "--speeds"),
        (["waterfall", "mr_rotor", "--speeds", "0,100", "--quick"], "nonzero speed"),
        (["runup", "mr_rotor", "--node", "9", "--quick"], "node = 9"),
        (["plot", "nothing_here.nc"], "does not exist"),
        (["reproduce", "fig99"], "invalid choice"),
        (["bogus"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, capsys, argv, match):
    argv = [*argv, "--out", str(tmp_path)] if argv[0] not in ("bogus",) else argv
    assert main(argv) == cli.EXIT_INPUT
    assert match in one_error_line(capsys.readouterr().err)


def test_rho_inf_reaches_the_integrator(tmp_path, capsys):
    # numerical dissipation changes the response a little, and only where asked
    runs = {}
    for rho in ("1", "0.5"):
        out = tmp_path / rho
        argv = ["simulate", "overhung_rotor", "--quick", "--quiet", "--nodes", "1"]
        assert main([*argv, "--rho-inf", rho, "--out", str(out)]) == 0
        with xr.open_dataset(out / "simulation.nc", engine="h5netcdf") as ds:
            runs[rho] = ds.y.values.copy()
    d = np.max(np.abs(runs["1"] - runs["0.5"]))
    assert 0 < d < 0.2 * np.max(np.abs(runs["1"]))


def test_model_files_with_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is [ not toml")
    assert main(["campbell", str(bad), "--out", str(tmp_path)]) == 2
    assert "not a valid TOML file" in one_error_line(capsys.readouterr().err)
    r = mr.examples.mr_rotor()
    r.to_toml(tmp_path / "r.toml")
    text = (tmp_path / "r.toml").read_text().replace("viscosity = 0.09", "viscosity = -0.09", 1)
    (tmp_path / "r.toml").write_text(text)
    assert main(["campbell", str(tmp_path / "r.toml"), "--out", str(tmp_path)]) == 2
    assert "viscosity" in one_error_line(capsys.readouterr().err)
    assert main(["campbell", str(tmp_path), "--out", str(tmp_path)]) == 2
    assert "is a folder" in one_error_line(capsys.readouterr().err)


def test_output_paths_are_checked_before_computing(tmp_path, capsys, monkeypatch):
    def must_not_run(*a, **k):
        raise AssertionError("computed before checking the output path")

    monkeypatch.setattr(mr.Rotor, "simulate", must_not_run)
    monkeypatch.setattr(mr.Rotor, "campbell", must_not_run)
    a_file = tmp_path / "taken"
    a_file.write_text("")
    for argv in (
        ["simulate", "mr_rotor", "--out", str(a_file)],
        ["simulate", "mr_rotor", "--out", str(tmp_path / "result.nc")],
        ["campbell", "mr_rotor", "--out", str(a_file / "below")],
    ):
        assert main(argv) == cli.EXIT_INPUT
        line = one_error_line(capsys.readouterr().err)
        assert "--out" in line or "Not a directory" in line or "taken" in line
    (tmp_path / "o" / "simulation.nc").mkdir(parents=True)
    assert main(["simulate", "mr_rotor", "--out", str(tmp_path / "o")]) == cli.EXIT_INPUT
    assert "is a folder" in one_error_line(capsys.readouterr().err)


def test_a_sweep_store_in_a_folder_of_user_files_is_refused(tmp_path, capsys, monkeypatch):
    (tmp_path / "thesis.tex").write_text("...")
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "mr_rotor", "--quick", "--store", ".", "--out", "out", "--quiet"]
    assert main(argv) == cli.EXIT_INPUT
    assert "dedicated path" in one_error_line(capsys.readouterr().err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "thesis.tex"]


def contact_model(path):
    from rotors import journal_rotor

    r = journal_rotor()
    r.disks[0].unbalance = 5.0  # an absurd unbalance: the journals hit the bearings
    r.to_toml(path)


def test_failed_simulation_saves_the_partial_result(tmp_path, capsys):
    contact_model(tmp_path / "m.toml")
    argv = ["simulate", str(tmp_path / "m.toml"), "--speed", "200", "--quiet"]
    argv += ["--out", str(tmp_path / "o")]
    assert main(argv) == cli.EXIT_FAILED
    line = one_error_line(capsys.readouterr().err)
    partial = tmp_path / "o" / "simulation.partial.nc"
    assert str(partial) in line
    with xr.open_dataset(partial, engine="h5netcdf") as ds:
        assert ds.time.size > 1


def test_unexpected_errors_and_interrupts(tmp_path, capsys, monkeypatch):
    def boom(args):
        raise TypeError("something odd")

    def interrupt(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli.campbell, "run", boom)
    # the parser binds the function when built: rebuild it with the patched one
    assert main(["campbell", "mr_rotor", "--out", str(tmp_path)]) == cli.EXIT_INTERNAL
    line = one_error_line(capsys.readouterr().err)
    assert "unexpected TypeError: something odd" in line and "--traceback" in line
    assert main(["--traceback", "campbell", "mr_rotor", "--out", str(tmp_path)]) == 4
    assert "Traceback" in capsys.readouterr().err
    assert main(["campbell", "mr_rotor", "--traceback", "--out", str(tmp_path)]) == 4
    assert "Traceback" in capsys.readouterr().err
    monkeypatch.setattr(cli.campbell, "run", interrupt)
    assert main(["campbell", "mr_rotor", "--out", str(tmp_path)]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_errors_are_mapped_to_exit_codes(tmp_path, capsys, monkeypatch):
    from mrrotor import errors

    cases = [
        (errors.ModelError("bearings[0].clearance = -1: must be > 0"), 2),
        (errors.SimulationContactError("contact at t = 0.1 s"), 3),
        (errors.ConvergenceError("no convergence"), 3),
        (errors.NewtonConvergenceError("no convergence at t = 1 s"), 3),
        (errors.ContactError("journal contact in a bearing"), 2),
        (PermissionError(13, "Permission denied", "/root/x.nc"), 2),
    ]
    for exc, code in cases:

        def raiser(args, exc=exc):
            raise exc

        monkeypatch.setattr(cli.campbell, "run", raiser)
        assert main(["campbell", "mr_rotor", "--out", str(tmp_path)]) == code, exc
        one_error_line(capsys.readouterr().err)


def test_every_option_has_help_with_its_default():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sub.choices) == {
        "campbell",
        "demo",
        "simulate",
        "sweep",
        "waterfall",
        "runup",
        "reproduce",
        "plot",
        "modes",
        "continue",
    }
    for name, p in sub.choices.items():
        text = p.format_help()
        for example in EXAMPLES:
            assert example in text, (name, example)
        for action in p._actions:
            if action.dest == "help":
                continue
            assert action.help, (name, action.dest)
            formatter = p._get_formatter()
            shown = formatter._get_help_string(action)
            if not any(action.default is v for v in (None, False, argparse.SUPPRESS)):
                assert "default" in shown, (name, action.dest)
            if (
                any(w in action.dest for w in ("speed", "start", "end", "rpm"))
                and action.nargs != 0
            ):
                assert "rad/s" in action.help or "rpm" in action.help, (name, action.dest)
            if action.dest in ("duration", "dt"):
                assert "[s]" in action.help
            if action.dest == "out":
                assert "folder" in action.help


def test_version_and_python_dash_m():
    res = run_limited(["-m", "mrrotor", "--version"], timeout=60)
    assert res.returncode == 0
    assert res.stdout.strip() == f"mrrotor {mr.__version__}"
    res = run_limited(["-m", "mrrotor", "--help"], timeout=60)
    assert res.returncode == 0 and "misaligned_rotor" in res.stdout and "exit codes" in res.stdout
    res = run_limited(["-m", "mrrotor", "campbell", "no_such_model"], timeout=60)
    assert res.returncode == 2
    assert res.stderr.strip().startswith("mrrotor: error: model 'no_such_model'")


def test_ctrl_c_in_a_real_run_exits_130(tmp_path):
    # Ctrl-C once the sweep has computed its first batch of points (its progress bar says so):
    # a state of the run, not a time, so that a loaded machine cannot make the run end first
    child = mrrotor("sweep", "misaligned_rotor", "--values", "50:500:40", "--out", str(tmp_path))
    child.wait_for(r"bifurcation:.*?\|\s*(\d+)/40", lambda m: 0 < int(m.group(1)) < 40, tail=True)
    rc, stop = child.interrupt()
    assert rc == 130, child.output
    assert "Traceback" not in child.output
    stops_in_time(child, stop)
    with xr.open_dataset(tmp_path / "bifurcation.nc", engine="h5netcdf") as ds:
        assert ds.attrs["interrupted"] and 0 < int(ds.done.values.sum()) < 40

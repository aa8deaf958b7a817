"""Bad input gets one kind of error: an mr.ModelError (a ValueError) naming the field and the
value, from the analyses, the files and the command line alike (issue 22, findings 7-11)."""

import json

import numpy as np
import pytest
from rotors import FAST, journal_rotor

import mrrotor as mr
from mrrotor import _core
from mrrotor.cli import main
from mrrotor.model.ross import RossImportError, read_ross

SHORT_CONT = dict(max_points=2, steps_per_rev=16, progress=False)


def refused(call, field: str, value: str | None = None) -> mr.ModelError:
    """``call()`` raises a ModelError whose field contains ``field`` and whose message shows
    ``value``."""
    with pytest.raises(mr.ModelError) as info:
        call()
    e = info.value
    assert field in (e.field or ""), e
    assert field.split("[")[0].rsplit(".", 1)[-1] in str(e) or e.field == "path", e
    if value is not None:
        assert value in str(e), e
    return e


# -- finding 7: continuation tolerances ------------------------------------------------------
@pytest.mark.parametrize(
    "option,value", [("tol", 1.0), ("tol", 1e-3), ("tol", 0.0), ("refine_rtol", 1.0)]
)
def test_continuation_tolerances_are_bounded(option, value):
    refused(
        lambda: mr.continuation(journal_rotor(), "speed", 200.0, 300.0, **{option: value}),
        option,
        repr(value),
    )


def test_the_core_bounds_continuation_tolerances_too():
    # the binding's own check, as the Python layer's: 1 is refused, 1e-9 runs
    r = journal_rotor()
    nodes = [(r.dof(2, "x"), r.dof(2, "y"))]
    for tol, ok in ((1.0, False), (1e-9, True)):
        opts = {"tol": tol, "max_points": 2, "steps_per_rev": 16, "observe": nodes}
        args = (r._data(), "speed", 200.0, 300.0, opts, None, 0.0, "periodic", None, None, None)
        if ok:
            out = _core.continuation(*args)
            assert len(out.branches[0].parameter) == 2
        else:
            with pytest.raises(mr.ModelError, match=r"tol = 1(\.0)?: must be in \[1e-14, 1e-6\]"):
                _core.continuation(*args)


def test_a_corrected_continuation_point_takes_newton_iterations():
    # with tol = 1 the points were the predictor's, uncorrected (0 iterations, 6 % off)
    res = mr.continuation(journal_rotor(), "speed", 200.0, 300.0, tol=1e-6, **SHORT_CONT)
    assert np.all(res.branches[0].iterations.values[1:] >= 1)


# -- finding 8: ROSS import ------------------------------------------------------------------
def _ross_json(tmp_path, edit):
    from pathlib import Path

    import tomllib

    src = Path(__file__).parent / "fixtures" / "ross" / "stepped_rotor.toml"
    data = tomllib.loads(src.read_text())
    edit(data)
    f = tmp_path / "rotor.json"
    f.write_text(json.dumps(data))
    return f


@pytest.mark.parametrize("value", [True, "0.06", None, [0.06]])
def test_ross_numbers_are_numbers(tmp_path, value):
    def edit(d):
        d["ShaftElement_Shaft Element 0"]["L"] = value

    f = _ross_json(tmp_path, edit)
    e = refused(lambda: read_ross(f), "Shaft Element 0")
    assert isinstance(e, RossImportError) and isinstance(e, mr.MrrotorError)
    assert str(f) in str(e) and (".L = " in str(e) or "missing 'L'" in str(e)), e


def test_ross_files_that_are_not_models_are_named(tmp_path):
    cases = {
        "null.json": b"null",
        "list.json": b"[1, 2]",
        "latin1.toml": "L = 0.06 # \xe9paisseur".encode("latin-1"),
        "nested.json": b"[" * 100_000,
    }
    for name, raw in cases.items():
        f = tmp_path / name
        f.write_bytes(raw)
        e = refused(lambda f=f: read_ross(f), "path")
        assert isinstance(e, RossImportError) and str(f) in str(e), e
    folder = refused(lambda: read_ross(tmp_path), "path")
    assert "is a folder" in str(folder)
    assert "no such file" in str(refused(lambda: read_ross(tmp_path / "x.json"), "path"))


def test_a_ross_value_mrrotor_refuses_names_the_file(tmp_path):
    def edit(d):
        d["ShaftElement_Shaft Element 0"]["L"] = -0.06

    f = _ross_json(tmp_path, edit)
    e = refused(lambda: mr.Rotor.from_ross(f), "element_lengths")
    assert isinstance(e, RossImportError) and str(f) in str(e)


# -- finding 9: one error type -----------------------------------------------------------------
@pytest.mark.parametrize(
    "call,field",
    [
        (lambda r: mr.continuation(r, "speed", 200.0, 300.0, max_points=0), "max_points"),
        (lambda r: mr.continuation(r, "speed", 200.0, 300.0, max_branches=101), "max_branches"),
        (lambda r: mr.continuation(r, "speed", 200.0, 300.0, steps_per_rev=4), "steps_per_rev"),
        (lambda r: mr.continuation(r, "speed", 200.0, 300.0, period=0), "period"),
        (
            lambda r: mr.continuation(r, "speed", 200.0, 300.0, settle_revolutions=-1),
            "settle_revolutions",
        ),
        (lambda r: mr.continuation(r, "speed", 200.0, 300.0, node=99), "node"),
        (lambda r: mr.periodic_orbit(r, 300.0, steps_per_rev=4), "steps_per_rev"),
        (lambda r: mr.periodic_orbit(r, 300.0, period=65), "period"),
        (lambda r: mr.periodic_orbit(r, 300.0, max_iter=-1), "max_iter"),
        (lambda r: mr.periodic_orbit(r, 300.0, settle_revolutions=0), "settle_revolutions"),
        (lambda r: mr.periodic_orbit(r, 300.0, period=64, steps_per_rev=65536), "steps_per_rev"),
        (lambda r: mr.bifurcation(r, "speed", [100.0], node=99, **FAST), "node"),
        (lambda r: mr.waterfall(r, [100.0], node=2, steps_per_rev=4), "steps_per_rev"),
        (lambda r: mr.run_up(r, 10.0, 100.0, 1.0, node=2, steps_per_rev=4), "steps_per_rev"),
        (lambda r: mr.run_up(r, 10.0, 100.0, 1.0, node=-1), "node"),
        (lambda r: r.modal(speed=np.nan), "speed"),
        (lambda r: r.modal(speed=1e300), "speed"),
    ],
)
def test_bounds_of_the_analyses_are_model_errors(call, field):
    refused(lambda: call(journal_rotor()), field)


@pytest.mark.parametrize(
    "path",
    ["bogus", "couplings[5].radial_offset", "", "bearings[-1].viscosity", "__class__", "n_nodes"],
)
def test_bad_parameter_paths_are_model_errors(path):
    r = journal_rotor()
    e = refused(lambda: mr.continuation(r, path, 1e-3, 2e-3, speed=200.0), "parameter")
    assert repr(path) in str(e)
    refused(lambda: mr.bifurcation(r, path, [1e-3], speed=200.0, node=2, **FAST), "parameter")


def test_other_bad_inputs_are_model_errors(tmp_path):
    refused(lambda: mr.examples.load("nope"), "name", "'nope'")
    refused(lambda: mr.with_current(mr.examples.mr_rotor(), "abc"), "current", "'abc'")
    garbage = tmp_path / "garbage.nc"
    garbage.write_bytes(b"not a netCDF file")
    e = refused(lambda: mr.ContinuationResult.load(garbage), "path")
    assert str(garbage) in str(e)
    e = refused(lambda: mr.ContinuationResult.load(tmp_path / "missing.nc"), "path")
    assert "no such file" in str(e)
    assert issubclass(RossImportError, mr.ModelError)


def test_internal_names_stay_out_of_messages():
    r = journal_rotor()
    # the period's steps are the user's steps_per_rev times period
    e = refused(
        lambda: mr.periodic_orbit(r, 300.0, period=64, steps_per_rev=65536), "steps_per_rev"
    )
    assert "steps_per_period" not in str(e)
    # a negative count read by the core names the field, without Rust's types
    e = refused(lambda: r.simulate(200.0, 0.01, 1e-4, decimation=-1), "decimation")
    assert "usize" not in str(e) and "OverflowError" not in str(e)
    e = refused(lambda: mr.Ramp(start_speed=True, end_speed=100.0), "start_speed")
    assert "f64" not in str(e)
    # an absurd speed is named, not blamed on the mass matrix
    e = refused(lambda: r.simulate(1e300, 0.01, 1e-4), "speed", "1e+300")
    assert "singular" not in str(e)


# -- finding 10: smaller ones ----------------------------------------------------------------
def test_run_up_needs_a_ramp():
    r = journal_rotor()
    refused(lambda: mr.run_up(r, 100.0, 100.0, 1.0, node=2), "end_speed", "100.0")
    refused(lambda: mr.run_up(r, 10.0, 12.0, 0.01, node=2), "duration")


def test_cli_runup_with_equal_speeds_exits_2(tmp_path, capsys):
    args = ["runup", "overhung_rotor", "--start", "100", "--end", "100", "--out", str(tmp_path)]
    assert main(args) == 2
    assert "end_speed" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("value", ["no", "yes", 0, 1, None])
def test_booleans_are_strict(value):
    r = journal_rotor()
    refused(lambda: mr.continuation(r, "speed", 200.0, 300.0, switch=value), "switch")
    refused(lambda: r.simulate(200.0, 0.01, 1e-4, velocities=value), "velocities")
    refused(lambda: r.campbell([100.0, 200.0], include_backward=value), "include_backward")
    refused(lambda: r.modal(100.0, rpm=value), "rpm")
    refused(lambda: mr.bifurcation(r, "speed", [100.0], continuation=value), "continuation")


def test_numbers_are_strict_in_the_model():
    steel = dict(density=7800.0, youngs_modulus=2e11, poisson_ratio=0.3)
    refused(lambda: mr.Material(**{**steel, "density": True}), "density", "True")
    refused(lambda: mr.Material(**{**steel, "density": "7800"}), "density", "'7800'")
    s = mr.Shaft(element_lengths=[0.1], outer_diameters=0.05, material=steel)
    refused(lambda: setattr(s, "gyroscopic", "no"), "gyroscopic", "'no'")
    refused(
        lambda: mr.FiniteBearing(
            node=0, radius=0.02, length=0.02, clearance=1e-4, viscosity=0.01, n_theta=-1
        ),
        "n_theta",
        "-1",
    )
    # an unused number must be finite too
    refused(
        lambda: mr.MRBearing(
            node=0, radius=0.02, length=0.01, clearance=1e-4, viscosity=0.01, yield_exponent=np.nan
        ),
        "yield_exponent",
        "nan",
    )
    # a part of a finite bearing is checked when built on its own
    refused(lambda: mr.ForceTable(eccentricity_points=7), "eccentricity_points", "7")


def test_waterfall_sorts_its_speeds(capsys):
    wf = mr.waterfall(journal_rotor(), [300.0, 100.0, 200.0], node=2, progress=False, **FAST)
    assert list(wf.speed.values) == [100.0, 200.0, 300.0]
    refused(lambda: mr.waterfall(journal_rotor(), [100.0, 100.0], node=2, **FAST), "speeds")


def test_cli_waterfall_over_decreasing_speeds(tmp_path, capsys):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no matplotlib warning
        code = main(
            [
                "waterfall",
                "overhung_rotor",
                "--speeds",
                "500:100:3",
                "--quick",
                "--quiet",
                "--out",
                str(tmp_path),
            ]
        )
    assert code == 0, capsys.readouterr().err
    assert "Warning" not in capsys.readouterr().err


@pytest.mark.parametrize("spec", ["/dev/null", "/dev/zero"])
def test_cli_names_a_device_as_no_model_file(tmp_path, capsys, spec):
    assert main(["simulate", spec, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is a folder" not in err and "not a regular file" in err and spec in err


def test_cli_refuses_an_empty_output_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["modes", "overhung_rotor", "--quick", "--out", ""]) == 2
    assert "--out" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # nothing written into the current folder


def test_sizes_of_linear_analyses_are_capped():
    r = journal_rotor()
    refused(lambda: r.campbell(np.linspace(0.0, 1.0, 10**6)), "speeds", "1000000 values")
    b = mr.FiniteBearing(node=0, radius=0.02, length=0.02, clearance=1e-4, viscosity=0.01)
    refused(lambda: b.pressure_field(1e-5, 0.0, speed=100.0, n_theta=10**9), "n_theta")
    refused(lambda: b.pressure_field(1e-5, 0.0, speed=100.0, n_theta=10**4, n_z=10**4), "n_theta")


def test_a_finite_bearing_model_equals_itself_after_a_toml_round_trip(tmp_path):
    r = mr.examples.misaligned_rotor("finite")
    r.to_toml(tmp_path / "r.toml")
    back = mr.Rotor.from_toml(tmp_path / "r.toml")
    assert back.model_dump() == r.model_dump()
    assert back == r and r == back
    assert back.bearings[0] == r.bearings[0]
    back.bearings[0].viscosity *= 2
    assert back != r


# -- finding 11: `mrrotor continue` on every example with its defaults -------------------------
@pytest.mark.parametrize("name", mr.examples.NAMES)
def test_continue_runs_on_every_example_with_its_defaults(tmp_path, capsys, name):
    assert main(["continue", name, "--quick", "--quiet", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "continuation from " in out and "set --start and --stop" in out
    res = mr.ContinuationResult.load(tmp_path / "continuation.nc")
    lo, hi = (float(v) for v in out.split("continuation from ")[1].split(" rad/s")[0].split(" to "))
    assert 0 < lo < hi
    assert res.branches[0].sizes["point"] >= 2
    p = res.branches[0].parameter.values
    # the range printed to 6 digits
    assert lo * (1 - 1e-5) <= p.min() and p.max() <= hi * (1 + 1e-5)


def test_continue_defaults_for_a_model_parameter_and_the_help(tmp_path, capsys):
    r = mr.examples.misaligned_rotor()
    r.couplings[0].radial_offset = 2e-6
    r.to_toml(tmp_path / "r.toml")

    def offset_continuation(model, *options):
        parameter = ["--parameter", "couplings[0].radial_offset", "--speed", "300"]
        return ["continue", model, *parameter, *options, "--out", str(tmp_path)]

    args = offset_continuation(str(tmp_path / "r.toml"), "--quick", "--quiet", "--max-points", "3")
    assert main(args) == 0
    assert "from 1e-06 to 3e-06 (0.5 to 1.5 times its value" in capsys.readouterr().out
    # a parameter that is 0 in the model has no scale: the range must be given
    assert main(offset_continuation("misaligned_rotor")) == 2
    assert "--start and --stop" in capsys.readouterr().err
    assert main(["continue", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "first critical speed and the whirl threshold" in text

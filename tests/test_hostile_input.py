"""Options that size memory or loops are bounded: a clear mr.ModelError (a ValueError) naming
the option and the value, never an out-of-memory kill, an OverflowError, a silent empty result
or a truncation."""

import json
import textwrap

import numpy as np
import pytest
from memlimit import run_code
from rotors import FAST, journal_rotor

import mrrotor as mr

ARGS = dict(parameter="disks[0].unbalance", values=[1e-5], speed=200.0, node=2, progress=False)


def sweep(**kw):
    return mr.bifurcation(journal_rotor(), **{**ARGS, **FAST, **kw})


def test_huge_section_angle_is_reduced_modulo_two_pi_under_a_memory_limit():
    code = textwrap.dedent(
        """
        import numpy as np, mrrotor as mr
        from rotors import FAST, journal_rotor
        args = dict(parameter="disks[0].unbalance", values=[1e-5], speed=200.0, node=2,
                    progress=False, **FAST)
        a = mr.bifurcation(journal_rotor(), section_angle=1e20, **args)
        b = mr.bifurcation(journal_rotor(), section_angle=float(np.mod(1e20, 2 * np.pi)), **args)
        np.testing.assert_array_equal(a.x.values, b.x.values)
        print("regime", a.regime.values[0])
        """
    )
    res = run_code(code, cwd="tests")
    assert res.returncode == 0, res.stderr[-2000:]
    assert "regime periodic" in res.stdout


@pytest.mark.parametrize("angle", [np.nan, np.inf, -np.inf, "north"])
def test_section_angle_must_be_finite(angle):
    with pytest.raises(ValueError, match="section_angle"):
        sweep(section_angle=angle)


BOUNDED = [
    ("batch_size", -1),
    ("batch_size", 0),
    ("batch_size", 2.5),
    ("batch_size", 10**12),
    ("threads", -1),
    ("threads", 10**9),
    ("threads", 1.5),
    ("record_revs", 10**12),
    ("record_revs", 0),
    ("record_revs", 64.5),
    ("transient_revs", 10**15),
    ("transient_revs", -1),
    ("steps_per_rev", 10**9),
    ("steps_per_rev", 2**70),
    ("trace_per_rev", 10**9),
    ("max_halvings", 10**6),
    ("tolerance", 0.0),
    ("tolerance", float("nan")),
    ("node", 2.5),
    ("node", -1),
    ("node", True),
]


def test_bounded_options_name_the_option_and_value():
    # in a subprocess under a memory limit and a timeout: an unbounded option that slipped
    # through would allocate or loop without end
    code = textwrap.dedent(
        f"""
        import json, mrrotor as mr
        from rotors import FAST, journal_rotor
        args = dict(parameter="disks[0].unbalance", values=[1e-5], speed=200.0, node=2,
                    progress=False, **FAST)
        out = []
        for option, value in {BOUNDED!r}:
            try:
                mr.bifurcation(journal_rotor(), **{{**args, option: value}})
                out.append([option, repr(value), "accepted", ""])
            except Exception as e:
                out.append([option, repr(value), type(e).__name__, str(e)])
        print(json.dumps(out))
        """
    ).replace("nan)", "float('nan'))")
    res = run_code(code, cwd="tests", timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    results = json.loads(res.stdout.splitlines()[-1])
    bad = [
        r
        for r in results
        if r[2] != "ModelError" or f"{r[0]} = " not in r[3] or r[1][:6] not in r[3]
    ]
    assert not bad, bad


def test_unknown_option_is_refused():
    with pytest.raises(ValueError, match="record_rev"):
        sweep(record_rev=10)


def test_integral_float_node_is_accepted():
    a, b = sweep(node=2.0), sweep(node=2)
    np.testing.assert_array_equal(a.x.values, b.x.values)


def test_result_table_too_large_is_refused_before_computing():
    code = textwrap.dedent(
        """
        import numpy as np, mrrotor as mr
        from rotors import journal_rotor
        try:
            mr.bifurcation(journal_rotor(), "disks[0].unbalance", np.linspace(1e-6, 1e-5, 10**6),
                           speed=200.0, node=2, progress=False, record_revs=512,
                           steps_per_rev=64, trace_per_rev=32)
        except ValueError as e:
            print("refused:", e)
        try:
            mr.bifurcation(journal_rotor(), "disks[0].unbalance", [1e-5], speed=200.0, node=2,
                           progress=False, record_revs=100000, steps_per_rev=65536,
                           trace_per_rev=1)
        except ValueError as e:
            print("refused:", e)
        """
    )
    res = run_code(code, cwd="tests", timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("refused:")]
    assert len(lines) == 2
    assert all("GiB" in ln for ln in lines)
    assert "result table" in lines[0]
    assert "record_revs" in lines[1]


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(node=2.5), "node = 2.5"),
        (dict(node=99), "node = 99"),
        (dict(speeds="fast"), "speeds"),
        (dict(record_revs=-3), "record_revs = -3"),
        (dict(section_angle=np.nan), "section_angle"),
    ],
)
def test_waterfall_options(kw, match):
    args = dict(speeds=[200.0], node=2, progress=False, **FAST)
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        mr.waterfall(journal_rotor(), **args)


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(node=2.5), "node = 2.5"),
        (dict(steps_per_rev=-1), "steps_per_rev = -1"),
        (dict(duration=np.inf), "duration"),
        (dict(end_speed=np.nan), "end_speed"),
        (dict(smooth_revs=0), "smooth_revs"),
    ],
)
def test_run_up_options(kw, match):
    args = dict(start_speed=10.0, end_speed=300.0, duration=0.1, node=2, progress=False)
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        mr.run_up(journal_rotor(), **args)


def test_run_up_too_long_is_refused_under_a_memory_limit():
    code = textwrap.dedent(
        """
        import mrrotor as mr
        from rotors import journal_rotor
        for kw in (dict(steps_per_rev=10**12), dict(duration=1e9)):
            args = dict(start_speed=10.0, end_speed=300.0, duration=0.1, node=2, progress=False)
            try:
                mr.run_up(journal_rotor(), **{**args, **kw})
                print("accepted", kw)
            except ValueError as e:
                print("refused:", e)
        """
    )
    res = run_code(code, cwd="tests", timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    lines = res.stdout.splitlines()
    assert lines[0].startswith("refused: steps_per_rev = 1000000000000")
    assert lines[1].startswith("refused: duration: a run-up of") and "GiB" in lines[1]

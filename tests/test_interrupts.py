"""Ctrl-C in every long-running entry point: SIGINT sent to a subprocess once it reports that the
work is under way (a progress line, a point computed), never after a fixed wait; the process
must stop soon after the signal and keep the partial results the API promises.

"Soon" is measured from the signal to the exit of the process, in the CPU time the process
uses (all its threads): at most STOP_S, whatever else runs on the machine. The work goes on for
tens of seconds to minutes when Ctrl-C is not honoured, so a lost signal fails; what is left
after it is writing what was computed. The wall time from the signal to the exit is bounded
too, loosely (WALL_S: a process that waits for something instead of stopping), and reported.

Each test runs its own interpreter, so the tests are independent of their order and of other
tests running at the same time (``pytest -n``).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
import xarray as xr
from subproc import Child, mrrotor, python, result_line, stops_in_time

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX, /proc")

# -- the Python API ---------------------------------------------------------------------------

PRELUDE = """
import os, sys, warnings
warnings.simplefilter("ignore")
import numpy as np
import mrrotor as mr
r = mr.examples.load("misaligned_rotor")

def finish(*values):
    # on a line of its own (a print cut by the signal may have left one open), then exit at
    # once: the interpreter's teardown of its modules is no part of the library's time to stop
    sys.stdout.write("\\nRESULT " + " ".join(map(str, values)) + "\\n")
    sys.stdout.flush()
    os._exit(0)
"""


def test_simulate_stops_and_returns_the_response_so_far():
    child = python(
        PRELUDE,
        """
        seen = []
        def cb(t):
            seen.append(t)
            if len(seen) == 1:
                print("RUNNING", t, flush=True)
        ds = r.simulate(300.0, 1e4, 2 * np.pi / 300 / 128, nodes=[0], decimation=64, callback=cb)
        finish(ds.attrs["interrupted"], float(ds.time[-1]), seen[-1])
        """,
    )
    child.wait_for(r"^RUNNING")
    rc, stop = child.interrupt()
    assert rc == 0, child.output
    stops_in_time(child, stop)
    interrupted, t_end, t_seen = result_line(child, "RESULT").split()
    assert interrupted == "True"
    # the record reaches the last progress report, to its decimation (64 steps)
    dt = 2 * np.pi / 300 / 128
    assert 0 < float(t_seen) - 64 * dt <= float(t_end) < 1e4


def test_periodic_orbit_stops_with_keyboard_interrupt():
    # the case: 64 revolutions of 8192 steps per shooting iteration (minutes of work)
    child = python(
        PRELUDE,
        """
        import time
        import mrrotor._core as core
        real = core.periodic_orbit
        def traced(*a, **k):
            print("SHOOTING", flush=True)  # the shooting starts now (no progress of its own)
            return real(*a, **k)
        core.periodic_orbit = traced
        try:
            mr.periodic_orbit(r, 300.0, period=64, steps_per_rev=8192)
        except KeyboardInterrupt as e:
            finish("KeyboardInterrupt", repr(str(e)))
        finish("no interruption")
        """,
    )
    child.wait_for(r"^SHOOTING")
    # the call sets up for milliseconds, then shoots for minutes: half a CPU second into it,
    # the signal lands in the core's loop (no progress is reported from there)
    child.wait_cpu(0.5)
    rc, stop = child.interrupt()
    assert rc == 0, child.output
    stops_in_time(child, stop)
    # raised by the core's poll between the integration steps, not by Python code around it
    assert result_line(child, "RESULT") == "KeyboardInterrupt 'interrupted'"


def _continuation_child(call: str, setup: str = "") -> Child:
    return python(
        PRELUDE,
        f"""
        {setup}
        cont = sys.modules["mrrotor.analysis.continuation"]
        real = cont._Progress.__call__
        points = []
        def reported(self, branch, n, value, stable):
            points.append(n)
            print("POINT", branch, n, value, flush=True)
            return real(self, branch, n, value, stable)
        cont._Progress.__call__ = reported
        res = mr.continuation(r, {call})
        n = sum(b.sizes["point"] for b in res.branches)
        finish(res.interrupted, n, max(points))
        """,
    )


@pytest.mark.parametrize(
    "call, setup, first, into",
    [
        # forced orbits over the speed: hundreds of points
        (
            "'speed', 150.0, 700.0, steps_per_rev=512, max_points=5000, step=0.002, max_step=0.002",
            "",
            3,
            0.0,
        ),
        # over a model parameter: the builder runs in Python at every corrector step
        (
            "'couplings[0].radial_offset', 1e-5, 1e-3, speed=400.0, steps_per_rev=512, "
            "max_points=5000, step=0.002, max_step=0.002",
            "",
            3,
            0.0,
        ),
        # forced orbits of 65536 steps a period: a point takes seconds, and Ctrl-C lands inside
        # it (the period maps poll it between their steps), not at the next point; half a CPU
        # second after the first point the signal is well into the second (no progress is
        # reported from inside it)
        (
            "'speed', 300.0, 700.0, steps_per_rev=65536, max_points=50",
            "r.couplings[0].radial_offset = 2e-6",
            1,
            0.5,
        ),
    ],
    ids=["speed", "parameter", "inside_a_point"],
)
def test_continuation_stops_and_keeps_its_branches(call, setup, first, into):
    child = _continuation_child(call, setup)
    child.wait_for(r"^POINT \d+ (\d+)", accept=lambda m: int(m.group(1)) >= first)
    if into:
        child.wait_cpu(into)
    rc, stop = child.interrupt()
    assert rc == 0, child.output
    stops_in_time(child, stop)
    interrupted, n, reported = result_line(child, "RESULT").split()
    assert interrupted == "True"
    # the points reported before the signal are in the result
    assert int(n) >= first and int(n) >= int(reported) - 1


def test_a_parameter_continuation_propagates_an_exception_of_its_model_builder():
    # not Ctrl-C: an error of the builder must come out of mr.continuation, not end a branch
    child = python(
        PRELUDE,
        """
        cont = sys.modules["mrrotor.analysis.continuation"]
        real = cont.with_parameter
        calls = []
        def failing(rotor, path, value):
            calls.append(value)
            if len(calls) > 12:
                raise MemoryError("builder out of memory")
            return real(rotor, path, value)
        cont.with_parameter = failing
        try:
            mr.continuation(r, "couplings[0].radial_offset", 1e-5, 3e-4, speed=400.0,
                            steps_per_rev=64, progress=False)
        except MemoryError as e:
            finish("MemoryError", e)
        finish("no error")
        """,
    )
    rc = child.proc.wait(timeout=600)
    child._thread.join(10)
    assert rc == 0, child.output
    assert result_line(child, "RESULT") == "MemoryError builder out of memory"


TRACE_BATCHES = """
    sweep = sys.modules["mrrotor.analysis.sweep"]
    real = sweep.run_points
    batches = []
    def batch(models, *a, **k):
        if batches:  # the batches before this one are computed and written
            print("BATCH", len(batches), flush=True)
        out = real(models, *a, **k)
        batches.append(len(models))
        return out
    sweep.run_points = batch
"""
"""Child code that prints BATCH k once k batches of a sweep are computed (``batches`` their
sizes)."""


def stopped_in_a_batch(code: str) -> list[int]:
    """Run ``code`` (after PRELUDE and TRACE_BATCHES) in a child, interrupt it in its second
    batch of points: the numbers of its RESULT line."""
    child = python(PRELUDE, TRACE_BATCHES, code)
    child.wait_for(r"^BATCH 1")
    child.wait_cpu(0.5)  # into the next batch: the signal lands in the core's steady points
    rc, stop = child.interrupt()
    assert rc == 0, child.output
    stops_in_time(child, stop)
    return [int(v) for v in result_line(child, "RESULT").split()]


def test_bifurcation_stops_and_keeps_the_points_computed():
    code = """
        ds = mr.bifurcation(r, "speed", np.linspace(100.0, 500.0, 400), node=2, threads=2,
                            batch_size=8, transient_revs=400, progress=False)
        done = int(ds.done.values.sum())
        finish(int(ds.attrs["interrupted"]), sum(batches), done,
               int((ds.regime.values == "not computed").sum()))
        """
    interrupted, returned, done, missing = stopped_in_a_batch(code)
    assert interrupted == 1
    # every point of a finished batch is kept, the rest is marked as not computed
    assert done == returned >= 8 and done + missing == 400 and missing > 0


def test_waterfall_stops_and_keeps_the_speeds_computed():
    code = """
        wf = mr.waterfall(r, np.linspace(100.0, 500.0, 400), node=2, threads=2, batch_size=8,
                          transient_revs=400, progress=False)
        finish(wf.attrs["interrupted"], sum(batches),
               int(np.isfinite(wf["amplitude_1x"].values).sum()))
        """
    interrupted, returned, spectra = stopped_in_a_batch(code)
    assert interrupted == 1
    assert spectra == returned >= 8 and spectra < 400


def test_run_up_stops_and_returns_the_diagram_so_far():
    child = python(
        PRELUDE,
        """
        def cb(t):
            print("AT", t, flush=True)
        ru = mr.run_up(r, 25.0, 500.0, 1000.0, node=2, progress=False, callback=cb)
        finish(ru.attrs["interrupted"], ru.speed.size, float(ru.speed.max()))
        """,
    )
    # a few revolutions into the ramp (25 rad/s: 4 per second)
    child.wait_for(r"^AT ([0-9.e+-]+)", accept=lambda m: float(m.group(1)) > 2.0)
    rc, stop = child.interrupt()
    assert rc == 0, child.output
    stops_in_time(child, stop)
    interrupted, revs, top = result_line(child, "RESULT").split()
    assert int(interrupted) == 1 and int(revs) > 0
    assert 25.0 < float(top) < 500.0  # the ramp was cut


# -- the command line -------------------------------------------------------------------------


def _count_at_least(k: int):
    return lambda m: int(m.group(1)) >= k


SIMULATED = r"simulate:.*?\|\s*([0-9.]+)([kMG]?)/"
"""The simulated time (s) on the bar of a run (tqdm's unit scale: 1.2k for 1200 s)."""


def _simulated_at_least(t: float):
    scale = {"": 1.0, "k": 1e3, "M": 1e6, "G": 1e9}
    return lambda m: float(m.group(1)) * scale[m.group(2)] >= t


CLI = {
    # command: (arguments, a progress line that says the work is under way, result file)
    "simulate": (
        ["--revs", "20000", "--nodes", "2", "--decimation", "16"],
        (SIMULATED, _simulated_at_least(1.0)),
        "simulation.nc",
    ),
    "sweep": (
        ["--values", "50:500:400", "--transient-revs", "400"],
        (r"bifurcation:.*?\|\s*(\d+)/400", _count_at_least(1)),
        "bifurcation.nc",
    ),
    "waterfall": (
        ["--speeds", "50:500:400", "--transient-revs", "400"],
        (r"bifurcation:.*?\|\s*(\d+)/400", _count_at_least(1)),
        "waterfall.nc",
    ),
    "runup": (
        ["--duration", "2000"],
        # a few revolutions into the ramp (at 25 rad/s, 4 per second)
        (SIMULATED, _simulated_at_least(3.0)),
        "runup.nc",
    ),
    "continue": (
        ["--start", "150", "--stop", "700", "--steps-per-rev", "512", "--max-points", "5000"]
        + ["--step", "0.002", "--max-step", "0.002"],
        (r"continuation in speed: (\d+)", _count_at_least(3)),
        "continuation.nc",
    ),
    "continue-parameter": (
        [
            "--parameter",
            "couplings[0].radial_offset",
            "--start",
            "1e-5",
            "--stop",
            "1e-3",
            "--speed",
            "400",
            "--steps-per-rev",
            "512",
            "--max-points",
            "5000",
            "--step",
            "0.002",
            "--max-step",
            "0.002",
        ],
        (r"continuation in couplings\[0\]\.radial_offset: (\d+)", _count_at_least(3)),
        "continuation.nc",
    ),
}


@pytest.mark.parametrize("command", list(CLI))
def test_ctrl_c_in_a_command_exits_130_promptly_with_the_partial_result(tmp_path, command):
    args, (progress, accept), result = CLI[command]
    name = command.split("-")[0]
    child = mrrotor(name, "misaligned_rotor", *args, "--out", str(tmp_path))
    child.wait_for(progress, accept, tail=True)
    if name in ("sweep", "waterfall"):
        # their bar moves between batches: into the next one, the signal lands in the core
        child.wait_cpu(0.5)
    rc, stop = child.interrupt()
    assert rc == 130, child.output
    stops_in_time(child, stop)
    out = child.output
    assert "Traceback" not in out and "mrrotor: error" not in out, out
    assert "interrupted" in out
    # what was computed is written (no figure: it is drawn from the file by mrrotor plot)
    path = tmp_path / result
    assert path.stat().st_size > 0, out
    if name == "continue":
        from mrrotor.analysis.continuation import ContinuationResult

        res = ContinuationResult.load(path)
        assert res.interrupted and sum(b.sizes["point"] for b in res.branches) >= 3
    else:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            if name in ("sweep",):
                assert 0 < int(ds.done.values.sum()) < 400
            elif name == "waterfall":
                a1 = ds["amplitude_1x"].values
                assert 0 < np.isfinite(a1).sum() < 400
            elif name == "simulate":
                assert ds.attrs["interrupted"] and ds.time.size > 1
            else:
                assert ds.attrs["interrupted"] and ds.speed.size > 0

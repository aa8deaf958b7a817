import pytest

import mrrotor as mr


@pytest.fixture
def steel():
    return mr.Material(density=7800.0, youngs_modulus=206.7e9, poisson_ratio=0.3)


# -- the fuzz suite's count of inputs (tests/fuzz/fuzzing.py counts; summed over xdist workers)
def _fuzz_counts():
    import sys

    mod = sys.modules.get("fuzzing")
    return dict(mod.COUNTS) if mod is not None else {}


def pytest_sessionfinish(session):
    out = getattr(session.config, "workeroutput", None)
    if out is not None:  # a pytest-xdist worker: hand the counts to the controller
        out["fuzz_counts"] = _fuzz_counts()


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    from collections import Counter

    total = node.config.__dict__.setdefault("_fuzz_counts", Counter())
    total.update(getattr(node, "workeroutput", {}).get("fuzz_counts", {}))


def pytest_configure(config):
    import os
    import tempfile

    if not hasattr(config, "workerinput"):  # the controller (or a run without xdist)
        # the fuzz suite's watchdog writes the stacks of a hang here (pytest captures stderr,
        # and a hung xdist worker is killed); the summary prints them
        os.environ["MRROTOR_FUZZ_HANG_DIR"] = tempfile.mkdtemp(prefix="mrrotor-fuzz-hangs-")


def _report_hangs(terminalreporter) -> None:
    import os
    import shutil

    folder = os.environ.get("MRROTOR_FUZZ_HANG_DIR")
    if not folder or not os.path.isdir(folder):
        return
    for name in sorted(os.listdir(folder)):
        text = open(os.path.join(folder, name)).read().strip()
        if text:
            terminalreporter.write_sep("!", f"fuzz: a hang ({name}): the stacks at the timeout")
            terminalreporter.write_line(text)
    shutil.rmtree(folder, ignore_errors=True)


def pytest_terminal_summary(terminalreporter, config):
    from collections import Counter

    if hasattr(config, "workerinput"):
        return  # an xdist worker: the controller reports (and removes the folder of) the hangs
    _report_hangs(terminalreporter)

    counts = Counter(config.__dict__.get("_fuzz_counts", {}))
    counts.update(_fuzz_counts())
    if not counts:
        return
    import os

    total = sum(counts.values())
    parts = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
    profile = os.environ.get("HYPOTHESIS_PROFILE", "quick")
    terminalreporter.write_sep("-", f"fuzz ({profile} profile): {total} inputs: {parts}")

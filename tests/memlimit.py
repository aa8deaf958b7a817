"""Run Python code in a subprocess under an address-space limit, so that a regression that
allocates without bound fails its test instead of taking the machine down."""

import os
import resource
import subprocess
import sys

LIMIT = 3 * 2**30  # bytes of address space: a few times what an import of mrrotor needs
TESTS = os.path.dirname(os.path.abspath(__file__))


def run_limited(args, limit: int = LIMIT, timeout: float = 300, cwd=None, env=None):
    """Run ``python *args`` with RLIMIT_AS = ``limit`` (``env``: more environment variables);
    returns the CompletedProcess."""

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    if cwd == "tests":  # the test folder, wherever pytest runs from
        cwd = TESTS
    more = env or {}
    env = {**os.environ, "MPLBACKEND": "Agg", "RAYON_NUM_THREADS": "2", "COLUMNS": "100", **more}
    return subprocess.run(
        [sys.executable, *args],
        preexec_fn=cap,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env,
    )


def run_code(code: str, **kw):
    """Run a snippet (``python -c``) under the limit."""
    return run_limited(["-c", code], **kw)

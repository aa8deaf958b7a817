"""The fuzz suite's watchdog ends a hung input: the process exits and the stacks at the timeout
are written where tests/conftest.py reports them."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path


def test_a_hang_is_ended_and_its_stack_written(tmp_path):
    code = textwrap.dedent(
        """
        import time
        import fuzzing
        with fuzzing.watchdog(0.5):
            time.sleep(30)  # a hang
        print("not reached")
        """
    )
    env = {**os.environ, "MRROTOR_FUZZ_HANG_DIR": str(tmp_path)}
    res = subprocess.run(
        [sys.executable, "-c", code],
        cwd=Path(__file__).parent,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "not reached" not in res.stdout
    (log,) = tmp_path.iterdir()
    text = log.read_text()
    assert "Timeout" in text and '"<string>", line 5' in text, text  # the sleeping line

"""Hypothesis profiles of the fuzz suite.

``HYPOTHESIS_PROFILE`` selects the profile: ``quick`` (the default, run in CI: about 4,000 inputs,
some 20 s of one core) or ``long`` (about 27,000, on demand: ``HYPOTHESIS_PROFILE=long pytest
tests/fuzz``); :func:`fuzzing.examples` scales each test's number of inputs by the profile. The
count of the inputs tried is printed at the end of the run (see ``tests/conftest.py``).
"""

from __future__ import annotations

from fuzzing import PROFILE
from hypothesis import HealthCheck, settings

settings.register_profile(
    PROFILE,
    # a hang is caught by the watchdog of fuzzing.check, not by timing the examples: on a
    # loaded CI machine a timing deadline would fail good code
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
)
settings.load_profile(PROFILE)

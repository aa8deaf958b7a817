"""The fuzz suite's contract, its strategies and its count of inputs.

Every public constructor and analysis option gets values in range, at the bounds and hostile
(NaN, inf, negative, huge, wrong types, booleans for numbers, strings, empty lists, huge sizes).
The contract (:func:`check`): the call raises an :class:`mrrotor.MrrotorError` that names the
field and shows the value (a :class:`mrrotor.ModelError` for bad input), or returns a result whose
numbers are finite; never another exception type, a hang or a NaN. A value that is always bad
(NaN for a length, a string for a number) must give a ModelError naming that field.

Sizes stay small so that the quick profile stays quick: an option that sizes memory or loops is
drawn in a small range, at its lower bound, or beyond its upper bound (refused before anything
is allocated); its upper bound itself would be a long run by design.
"""

from __future__ import annotations

import faulthandler
import math
import os
import re
import sys
import warnings
from collections import Counter
from contextlib import contextmanager

import hypothesis.strategies as st
import numpy as np
from hypothesis import settings

import mrrotor as mr

PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "quick")
SCALE = {"quick": 3, "long": 20}.get(PROFILE, 3)
"""Inputs per test: the test's base count times this (quick: about 4,000 inputs in all, some 20 s
of one core; long: about 27,000)."""
HANG_SECONDS = 120.0
"""One input taking longer than this is a hang: the watchdog dumps every thread's stack and
ends the process (the test fails, pytest-xdist reports the crashed worker). No input of the
suite comes near it; it is no timing test."""

COUNTS: Counter = Counter()
"""Inputs tried, by outcome: 'refused' (a ModelError naming the field), 'failed' (another
MrrotorError: a computation that failed cleanly), 'finite' (a finite result)."""


def examples(n: int, **kw):
    """``settings`` with ``n`` x ``SCALE`` inputs."""
    return settings(max_examples=n * SCALE, **kw)


_HANG_LOG = None


def _hang_log():
    """Where the watchdog writes the stacks of a hang: a file in ``$MRROTOR_FUZZ_HANG_DIR``
    (set by tests/conftest.py, which prints it at the end of the run: pytest captures stderr),
    else stderr."""
    global _HANG_LOG
    folder = os.environ.get("MRROTOR_FUZZ_HANG_DIR")
    if _HANG_LOG is None and folder:
        try:
            _HANG_LOG = open(os.path.join(folder, f"hang-{os.getpid()}.txt"), "w")  # noqa: SIM115
        except OSError:  # no such folder (a run outside tests/conftest.py's session)
            _HANG_LOG = sys.__stderr__
    return _HANG_LOG or sys.__stderr__


@contextmanager
def watchdog(seconds: float = HANG_SECONDS):
    faulthandler.dump_traceback_later(seconds, exit=True, file=_hang_log())
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


class Bad:
    """A value that is bad for the field it is put in (the call must refuse it, naming it)."""

    def __init__(self, value):
        self.value = value

    def __repr__(self) -> str:
        return f"Bad({self.value!r})"


def unwrap(v):
    """The value of a drawn option, and whether it must be refused (a list or tuple holding a
    bad value is bad)."""
    if isinstance(v, Bad):
        return v.value, True
    if isinstance(v, list | tuple):
        items = [unwrap(x) for x in v]
        return type(v)(x for x, _ in items), any(b for _, b in items)
    return v, False


def _shows(message: str, value: str) -> bool:
    """Whether ``message`` shows ``value`` (a long value by its start)."""
    return value[:24] in message or value.strip("'\"")[:24] in message


def check(call, *, refuse: str | tuple | None = None, also: tuple = (), finite=None):
    """Run ``call()`` under the contract; return the result or the error.

    ``refuse``: the field (a substring of its path, or a tuple of alternatives) that must be
    named by a ModelError, when the input holds a value that is always bad; ``also``: other
    fields of the input that may be named instead (values drawn at an extreme may be bad too).
    ``finite(result)``: the arrays of the result that must be finite (default: none beyond a
    result existing)."""
    with watchdog(), warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        # a numpy warning (overflow, invalid value) is a NaN or inf on its way
        warnings.simplefilter("error", RuntimeWarning)
        try:
            out = call()
        except mr.ModelError as e:
            named(e)
            if refuse is not None:
                names = (refuse,) if isinstance(refuse, str) else tuple(refuse)
                named_one = any(n in (e.field or "") for n in names)
                # another option drawn at an extreme, in a check across options
                other = any(n in (e.field or "") or n in str(e) for n in also)
                assert named_one or other, f"{names!r} not named: {e!r}"
            COUNTS["refused"] += 1
            return e
        except mr.MrrotorError as e:
            assert refuse is None, f"bad {refuse} gave {type(e).__name__}, not ModelError: {e}"
            assert str(e), f"{type(e).__name__} without a message"
            COUNTS["computation errors"] += 1
            return e
    assert refuse is None, f"bad {refuse} was accepted: {out!r}"[:2000]
    if finite is not None:
        for name, arr in finite(out):
            a = np.asarray(arr)
            if a.dtype.kind in "fc":
                assert np.all(np.isfinite(a)), f"{name} is not finite: {a}"
    COUNTS["finite"] += 1
    return out


def named(e: mr.ModelError) -> None:
    """A ModelError names its field and shows its value in the message."""
    msg = str(e)
    assert e.field, f"no field: {e!r}"
    assert msg, f"no message: {e!r}"
    leaf = e.field.rsplit(".", 1)[-1].split("[")[0]
    # a file is named by its path ("model file 'x.toml': ...")
    assert leaf in msg or e.field == "path", f"field {e.field!r} not in the message {msg!r}"
    if e.value:
        assert _shows(msg, str(e.value)), f"value {e.value!r} not in the message {msg!r}"
    assert "Traceback" not in msg and "PyErr" not in msg, msg
    # as whole words: a value's repr may hold them by chance ("<object at 0x7f649b...>")
    for internal in ("usize", "f64", "u32", "steps_per_period", "OverflowError"):
        found = re.search(rf"\b{internal}\b", msg)
        assert found is None, f"internal name {internal!r} in {msg!r}"


# -- values --------------------------------------------------------------------------------------
NOT_A_NUMBER = [
    float("nan"),
    float("inf"),
    -float("inf"),
    True,
    False,
    np.bool_(True),
    "1.0",
    "abc",
    "",
    None,
    [1.0],
    [],
    {},
    b"1",
    complex(1.0, 1.0),
    10**400,
    object(),
]
"""Values that are no finite real number."""
NOT_A_WHOLE = [*NOT_A_NUMBER, 2.5, -0.5, 1e-300, 10**30, 2**64, -(2**63), -1]
"""Values that are no whole number in any small range (also for counts >= 1)."""
EXTREMES = [0.0, -0.0, -1.0, 1e-300, 5e-324, 1e300, -1e300, 1.7976931348623157e308, 1e-15]


SCALAR_BAD = [v for v in NOT_A_NUMBER if not isinstance(v, list)]
"""Values that are bad also where an array of numbers is welcome (a list is not among them)."""


def real(lo: float, hi: float, arrays: bool = False) -> st.SearchStrategy:
    """A float in [lo, hi] (in range), the bounds, extremes, or a hostile value (``Bad``);
    ``arrays``: for an option that takes arrays too (a list is then no bad value)."""
    return st.one_of(
        st.floats(lo, hi, allow_nan=False, allow_infinity=False),
        st.sampled_from([lo, hi]),
        st.sampled_from(EXTREMES),
        st.sampled_from(SCALAR_BAD if arrays else NOT_A_NUMBER).map(Bad),
    )


def whole(lo: int, hi: int, beyond: int | None = None, lists: bool = False) -> st.SearchStrategy:
    """A whole number in [lo, hi] (a small range: the option sizes a loop), ``lo``, just past
    ``beyond`` (the option's upper bound, refused) or a hostile value; ``lists``: for an option
    that takes a list of them too (a list is then no bad value)."""
    past = [] if beyond is None else [Bad(beyond + 1), Bad(10**12), Bad(2**70)]
    hostile = [v for v in NOT_A_WHOLE if not (lists and isinstance(v, list))]
    return st.one_of(
        st.integers(lo, hi),
        st.just(lo),
        st.sampled_from([Bad(lo - 1), *past]),
        st.sampled_from(hostile).map(Bad),
        st.just(float(lo)),  # 8.0 is 8
    )


def optional(strategy) -> st.SearchStrategy:
    """``strategy`` for an option where None is valid (None is then no bad value)."""
    return st.one_of(st.none(), strategy.map(lambda v: None if _is_bad_none(v) else v))


def _is_bad_none(v) -> bool:
    return isinstance(v, Bad) and v.value is None


def flag() -> st.SearchStrategy:
    return st.one_of(
        st.booleans(),
        st.sampled_from([Bad(v) for v in ("no", "yes", "true", 0, 1, None, 1.0, [])]),
    )


def choice(options) -> st.SearchStrategy:
    return st.one_of(
        st.sampled_from(list(options)),
        st.sampled_from([Bad(v) for v in ("", "bogus", None, 1, True, [options[0]])]),
    )


def finite_dataset(ds, names=None):
    """The float variables of an xarray Dataset (``names``, or all) and its coordinates."""
    for k in names or list(ds.data_vars):
        yield k, ds[k].values
    for k in ds.coords:
        yield k, ds[k].values


def is_finite_number(v) -> bool:
    return isinstance(v, int | float) and math.isfinite(v)

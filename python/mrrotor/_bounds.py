"""Checks of the options of the analyses: whole numbers in documented ranges (those that size
memory or loops), finite numbers, strict booleans, choices, node indices, and an estimate of
the memory a result would take.

Every check raises :class:`mrrotor.ModelError` (a ``ValueError``) with ``field`` (the option's
name), ``value`` (its ``repr``) and ``reason``; the message reads ``name = value: reason``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ModelError

MAX_RESULT_BYTES = 4 * 2**30
"""Largest result table (bytes) a sweep or diagram builds; larger requests are refused."""


class Shown(str):
    """A description of a value shown as it is (``<1000000 values>``), not quoted."""

    def __repr__(self) -> str:
        return str(self)


def bad(name: str, value, reason: str) -> ModelError:
    """The error of option ``name`` holding ``value``: ``name = value: reason``."""
    shown = repr(value)
    return ModelError(f"{name} = {shown}: {reason}", field=name, value=shown, reason=reason)


def _is_bool(value) -> bool:
    return isinstance(value, bool | np.bool_)


def whole(name: str, value, low: int, high: int) -> int:
    """``value`` as an int in [low, high]; a float must be integral (never truncated), a bool
    or a string is no number."""
    if np.ndim(value) == 0 and isinstance(value, np.ndarray):
        value = value.item()
    need = f"must be a whole number in [{low}, {high}]"
    if _is_bool(value) or not isinstance(value, numbers.Integral | numbers.Real):
        raise bad(name, value, need)
    if not isinstance(value, numbers.Integral):
        v = float(value)
        if not math.isfinite(v) or v != math.floor(v):
            raise bad(name, value, need)
    v = int(value) if isinstance(value, numbers.Integral) else int(float(value))
    if not low <= v <= high:
        raise bad(name, value, f"is out of range: expected {low} <= {name} <= {high}")
    return v


def number(
    name: str,
    value,
    unit: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite float (a bool or a string is no number), optionally in a range:
    ``low``/``high`` inclusive unless ``low_open``/``high_open``."""
    if np.ndim(value) == 0 and isinstance(value, np.ndarray):
        value = value.item()
    units = f" ({unit})" if unit else ""
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise bad(name, value, f"must be a number{units}")
    try:
        v = float(value)
    except OverflowError:  # an int beyond 1.8e308
        v = math.inf
    if not math.isfinite(v):
        raise bad(name, value, f"must be finite{units}")
    lo_bad = low is not None and (v <= low if low_open else v < low)
    hi_bad = high is not None and (v >= high if high_open else v > high)
    if lo_bad or hi_bad:
        if low is not None and high is not None:
            rng = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
            raise bad(name, value, f"must lie in {rng}{units}")
        if low is not None:
            raise bad(name, value, f"must be {'>' if low_open else '>='} {low:g}{units}")
        raise bad(name, value, f"must be {'<' if high_open else '<='} {high:g}{units}")
    return v


def positive(name: str, value, unit: str) -> float:
    """A finite number > 0."""
    return number(name, value, unit, low=0.0, low_open=True)


def angle(name: str, value) -> float:
    """A finite angle (rad), reduced to [0, 2 pi)."""
    v = number(name, value, "rad")
    return float(np.mod(v, 2 * np.pi))


def flag(name: str, value) -> bool:
    """A strict boolean: True or False (numpy's too); 1, 'yes', 'no' are refused."""
    if _is_bool(value):
        return bool(value)
    raise bad(name, value, "must be True or False")


def choice(name: str, value, options: tuple) -> str:
    """One of ``options`` (strings)."""
    if not isinstance(value, str) or value not in options:
        raise bad(name, value, f"expected one of {', '.join(repr(o) for o in options)}")
    return value


def node_index(rotor, node, name: str = "node") -> int:
    """A node of ``rotor``, checked (0 .. n_nodes - 1, a whole number)."""
    return whole(name, node, 0, rotor.n_nodes - 1)


def values(name: str, value, max_size: int, *, unit: str = "") -> np.ndarray:
    """A non-empty 1-D array of finite numbers (a bool or a string is no number, also inside a
    list), at most ``max_size`` long; a bad entry is named by its index."""
    units = f" ({unit})" if unit else ""
    need = f"need a 1-D array of finite numbers{units}"
    if isinstance(value, str | bytes) or _is_bool(value) or value is None:
        raise bad(name, value, need)
    if not isinstance(value, np.ndarray):
        try:
            items = np.asarray(value, dtype=object)
        except (TypeError, ValueError):  # a ragged list
            raise bad(name, _short(value), need) from None
        if items.ndim != 1:
            raise bad(name, _short(value), need)
        if items.size > max_size:
            raise bad(name, Shown(f"<{items.size} values>"), f"at most {max_size} values")
        for i, v in enumerate(items):
            # numpy would read True as 1.0 and "1" as a string array
            if _is_bool(v) or not isinstance(v, numbers.Real):
                raise bad(f"{name}[{i}]", v, f"must be a number{units}")
        value = items.tolist()
    try:
        arr = np.asarray(value)
        if arr.dtype == bool or arr.dtype.kind not in "iufO":
            raise bad(name, _short(value), need)
        arr = np.atleast_1d(arr.astype(float))
    except (TypeError, ValueError, OverflowError):  # an object array, an int beyond the floats
        raise bad(name, _short(value), need) from None
    if arr.ndim != 1 or arr.size == 0:
        raise bad(name, _short(value), f"need a non-empty 1-D array of numbers{units}")
    if arr.size > max_size:
        raise bad(name, Shown(f"<{arr.size} values>"), f"at most {max_size} values")
    if not np.all(np.isfinite(arr)):
        i = int(np.argmax(~np.isfinite(arr)))
        raise bad(f"{name}[{i}]", float(arr[i]), f"must be finite{units}")
    return arr


def _short(value):
    """A value to show in a message: large arrays by their size."""
    try:
        size = len(value)
    except TypeError:
        return value
    return value if size <= 20 else Shown(f"<{size} values>")


def memory(what: str, nbytes: float, hint: str, limit: float = MAX_RESULT_BYTES, name: str = ""):
    """Refuse a result estimated above ``limit`` bytes."""
    if nbytes > limit:
        reason = (
            f"{what} would take about {nbytes / 2**30:.3g} GiB (limit {limit / 2**30:.3g} GiB): "
            f"{hint}"
        )
        if name:
            reason = f"{name}: {reason}"
        raise ModelError(reason, field=name or None, reason=reason)


MAX_SPEED = 1e6
"""Largest |speed| (rad/s) an analysis takes: about 1e7 rpm, a hundred times the fastest rotating
machines (ultracentrifuges, micro gas turbines); beyond it the loads that grow with the square of
the speed overflow, and a value this large is a units slip."""


def speed(name: str, value, *, low: float | None = None) -> float:
    """A shaft speed (rad/s): finite, ``|speed| <= MAX_SPEED``, and ``>= low`` if given."""
    v = number(name, value, "rad/s", low=low)
    if abs(v) > MAX_SPEED:
        raise bad(
            name,
            value,
            f"|{name}| must be <= {MAX_SPEED:g} rad/s (about 1e7 rpm: a speed this large is "
            "probably a units slip)",
        )
    return v


def items(name: str, value, what: str = "a node or a list of nodes") -> list:
    """One item or a list (tuple, range, 1-D array) of them, as a list: what an option such as
    ``nodes`` takes; the items are checked by the caller."""
    if isinstance(value, np.ndarray):
        if value.ndim > 1:
            raise bad(name, _short(value), f"expected {what}")
        return value.ravel().tolist()
    if isinstance(value, list | tuple | range):
        return list(value)
    if isinstance(value, str | bytes | dict | set):
        raise bad(name, value, f"expected {what}")
    return [value]


def nodes(rotor, value, name: str = "nodes") -> list[int]:
    """A node or a non-empty list of nodes of ``rotor``, checked."""
    out = items(name, value)
    if not out:
        raise bad(name, value, "need at least one node")
    single = not isinstance(value, list | tuple | range | np.ndarray)
    return [node_index(rotor, n, name if single else f"{name}[{i}]") for i, n in enumerate(out)]

"""Strict field types of the model classes: a number is a number, a flag a boolean.

pydantic's lax mode reads ``True`` as 1.0, ``"7800"`` as 7800.0 and ``"no"`` as False; in a model
of a machine each of those is a slip (a TOML ``L = true``, a quoted number), so they are refused
with the field's path. Integers, floats and numpy scalars are numbers; Python and numpy booleans
are flags.
"""

from __future__ import annotations

import numbers
from typing import Annotated

import numpy as np
from pydantic import BeforeValidator


def _kind(value) -> str:
    if isinstance(value, bool | np.bool_):
        return "a boolean"
    if isinstance(value, str | bytes):
        return "a string"
    return type(value).__name__


def _real(value):
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise ValueError(f"expected a number, not {_kind(value)}")
    if isinstance(value, numbers.Real):
        try:
            return float(value)
        except OverflowError:  # an int beyond 1.8e308
            raise ValueError("expected a number, not one beyond the range of floats") from None
    return value  # pydantic names other types (a list, None) itself


MAX_WHOLE = 2**53
"""Largest count a model holds (every count of the model is far below; beyond 2^53 the floats
of a model file no longer hold every whole number)."""


def _whole(value):
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise ValueError(f"expected a whole number, not {_kind(value)}")
    if isinstance(value, numbers.Integral):
        v = int(value)
    elif isinstance(value, numbers.Real) and float(value).is_integer():
        v = int(value)  # 72.0 is 72
    else:
        return value  # 72.5, a list, None: refused by pydantic's int
    if not 0 <= v <= MAX_WHOLE:
        raise ValueError(f"expected a whole number in [0, 2^53], not {v}")
    return v


def _flag(value):
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ValueError(f"expected true or false, not {value!r}")


Real = Annotated[float, BeforeValidator(_real)]
"""A float field: ints, floats and numpy numbers; booleans and strings refused."""
Whole = Annotated[int, BeforeValidator(_whole)]
"""A count (an int field, >= 0): integers (also numpy's) and integral floats; booleans, strings
and negative or huge numbers refused."""
Flag = Annotated[bool, BeforeValidator(_flag)]
"""A boolean field: True or False (also numpy's); 1, "yes" and "no" refused."""

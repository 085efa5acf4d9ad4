"""Argument checks with messages that name the bad value and the allowed range."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

_REAL_KINDS = "fiu"  # numpy dtype kinds of real numbers: float, signed and unsigned integer


def real_number(value: object) -> float | None:
    """``value`` as a float if it is a real number (int, float, numpy scalar; not a bool, a
    string or a complex number), else ``None``."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        return None
    return float(value)


def real_vector(
    name: str, value: object, n: int, what: str = "", *, finite: bool = True
) -> np.ndarray:
    """``value`` as a float64 array of ``n`` real numbers (finite ones unless ``finite`` is
    False), else ``ValueError`` naming it and what is expected (``what``: e.g. the element
    names). Strings, booleans, complex numbers and ragged sequences are refused, not coerced."""
    expected = f"{n} {'finite ' if finite else ''}real numbers" + (f" ({what})" if what else "")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError):
        raise ValueError(f"{name} = {value!r} must be {expected}") from None
    if a.dtype.kind not in _REAL_KINDS:
        raise ValueError(f"{name} = {value!r} has dtype {a.dtype}, expected {expected}")
    if a.size != n:
        raise ValueError(f"{name} = {value!r} has shape {a.shape}, expected ({n},): {expected}")
    a = a.astype(np.float64).reshape(n)
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} = {value!r} must be {expected}")
    return a


def real_array(name: str, value: object, shape: tuple[int, ...], what: str = "") -> np.ndarray:
    """``value`` as a float64 array of exactly ``shape`` (real numbers, finite or not), else
    ``ValueError`` naming the shape or dtype received and the shape expected (``what``: e.g.
    what the axes are). Strings, booleans, objects, complex numbers (even with a zero imaginary
    part) and ragged sequences are refused, not coerced; the message does not repeat the
    values (a batch can be large)."""
    try:
        a = np.asarray(value)
        if a.shape == shape and a.dtype.kind in _REAL_KINDS:  # the common case, checked first
            return a.astype(np.float64, copy=False)
    except (ValueError, TypeError):
        a = None
    expected = f"{shape}" + (f" ({what})" if what else "")
    if a is None:
        raise ValueError(
            f"{name} is not an array (a ragged sequence?); expected real numbers of shape "
            f"{expected}"
        ) from None
    if a.dtype.kind == "c":
        raise ValueError(
            f"{name} is complex (dtype {a.dtype}); expected real numbers of shape {expected}: "
            "the imaginary part is not dropped"
        )
    if a.dtype.kind not in _REAL_KINDS:
        raise ValueError(f"{name} has dtype {a.dtype}; expected real numbers of shape {expected}")
    if a.shape != shape:
        raise ValueError(f"{name} of shape {a.shape}; expected {expected}")
    return a.astype(np.float64, copy=False)


def check_options(options: object, allowed: tuple[str, ...]) -> dict[str, Any]:
    """``reset(options=...)`` as a dict, else ``ValueError``; unknown keys are named."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(
            f"reset options = {options!r} must be a dict (or None); allowed keys: "
            + ", ".join(repr(k) for k in allowed)
        )
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        raise ValueError(
            f"unknown reset options {unknown}; allowed: " + ", ".join(repr(k) for k in allowed)
        )
    return dict(options)


def check_parameter_options(values: object) -> dict[str, Any]:
    """``options["parameters"]`` as a dict of names to values (validated by the parameter set)."""
    if not isinstance(values, Mapping):
        raise ValueError(
            f"options['parameters'] = {values!r} must be a dict of parameter names to values"
        )
    return {str(k): v for k, v in values.items()}


def check_number(
    name: str,
    value: object,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite float inside the interval, else ``ValueError`` naming both."""
    left, right = "(" if low_open else "[", ")" if high_open else "]"
    interval = f"{left}{low:g}, {high:g}{right}"
    v = real_number(value)
    if v is None:  # strings are refused, not coerced: '5' is not a duration
        raise ValueError(f"{name} must be a real number in {interval}, got {value!r}")
    below = v <= low if low_open else v < low
    above = v >= high if high_open else v > high
    if not math.isfinite(v) or below or above:
        raise ValueError(f"{name} = {value!r} is outside the allowed range {interval}")
    return v


def check_int(name: str, value: object, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``, else ``ValueError`` naming both."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name} = {value!r} must be an integer in [{low}, {high}]")
    if not low <= value <= high:
        raise ValueError(f"{name} = {value!r} is outside the allowed range [{low}, {high}]")
    return int(value)

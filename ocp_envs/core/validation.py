"""Argument checks with messages that name the bad value and the allowed range."""

from __future__ import annotations

import math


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
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number in {interval}, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number in {interval}, got {value!r}") from None
    below = v <= low if low_open else v < low
    above = v >= high if high_open else v > high
    if not math.isfinite(v) or below or above:
        raise ValueError(f"{name} = {value!r} is outside the allowed range {interval}")
    return v


def check_int(name: str, value: object, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``, else ``ValueError`` naming both."""
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            import numpy as np

            if isinstance(value, np.integer):
                value = int(value)
            else:
                raise TypeError
        except TypeError:
            raise ValueError(f"{name} = {value!r} must be an integer in [{low}, {high}]") from None
    if not low <= value <= high:
        raise ValueError(f"{name} = {value!r} is outside the allowed range [{low}, {high}]")
    return int(value)

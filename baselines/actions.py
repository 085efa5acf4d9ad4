"""The last operation of every controller: project the action onto the env's action box.

A controller's raw control can leave the bounds by rounding alone: a Gauss-Newton step that
lands on the bound (``U + (-U_MAX - U)`` is ``-10.000000000000002`` for some ``U``), Ipopt's
``bound_relax_factor`` (1e-8), a rescaling from ``[-1, 1]`` back to the env's units. The env
would clip and flag such an action (``info["action_clipped"]``), so every controller of the
project returns its action through :func:`project`, which makes it a member of
``env.action_space`` exactly.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import ArrayLike


def project(u: ArrayLike, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``u`` projected onto the box ``[low, high]``: a new float64 array of the box's shape.

    NaN stays NaN (the env then refuses the action with a clear error instead of this function
    hiding a controller's failure)."""
    a = np.asarray(u, dtype=np.float64).reshape(np.shape(low))
    return np.minimum(np.maximum(a, low), high)


def box_bounds(space: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` as float64 arrays of a Box action space, or of a ``(low, high)`` pair."""
    if isinstance(space, gym.spaces.Box):
        low, high = space.low, space.high
    else:
        try:
            low, high = space
        except (TypeError, ValueError):
            raise ValueError(
                f"action bounds must be a gymnasium Box or a (low, high) pair, got {space!r}"
            ) from None
    low = np.asarray(low, dtype=np.float64).ravel()
    high = np.asarray(high, dtype=np.float64).ravel()
    if low.shape != high.shape or np.any(low > high) or np.any(np.isnan(low + high)):
        raise ValueError(f"action bounds low = {low.tolist()}, high = {high.tolist()} are invalid")
    return low, high

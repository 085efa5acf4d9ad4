"""Trivial reference policies: the floor of every leaderboard."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from baselines.actions import box_bounds, project


class RandomPolicy:
    """Uniform random actions inside the action space, from a seeded ``numpy`` Generator.

    The normalised score of the leaderboard puts this policy at 0.
    """

    name = "random"

    def __init__(self, action_space: gym.spaces.Box, seed: int | None = None):
        if not isinstance(action_space, gym.spaces.Box):
            raise ValueError(f"RandomPolicy needs a Box action space, got {action_space!r}")
        self.action_space = action_space
        self._rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self._rng = np.random.default_rng(seed)

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        low, high = self.action_space.low, self.action_space.high
        return project(self._rng.uniform(low, high), low, high), state


class ConstantPolicy:
    """The same action every step (default: the middle of the action bounds)."""

    name = "constant"

    def __init__(self, action_space: gym.spaces.Box, value: float | np.ndarray | None = None):
        if not isinstance(action_space, gym.spaces.Box):
            raise ValueError(f"ConstantPolicy needs a Box action space, got {action_space!r}")
        low, high = action_space.low, action_space.high
        a = 0.5 * (low + high) if value is None else np.broadcast_to(value, low.shape)
        a = np.asarray(a, dtype=action_space.dtype)
        if not np.all(np.isfinite(a)) or np.any(a < low) or np.any(a > high):
            raise ValueError(
                f"constant action {a.tolist()} is outside the action bounds "
                f"[{low.tolist()}, {high.tolist()}]"
            )
        self.action = a
        self.name = f"constant u={np.array2string(a, precision=3)}"

    def reset(self, seed: int | None = None) -> None:
        return None

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        return self.action.copy(), state


def _replay_controls(controls: Any, low: np.ndarray, what: str) -> np.ndarray:
    u = np.asarray(controls, dtype=float)
    if u.ndim != 2 or len(u) == 0 or u.shape[1] != low.size or not np.all(np.isfinite(u)):
        raise ValueError(
            f"{what} must be a finite, non-empty (steps, {low.size}) array, got shape {u.shape}"
        )
    return u


class OpenLoopPolicy:
    """Replays a fixed control sequence (e.g. an optimal open-loop solution), one per step,
    projected onto ``action_space`` (a Box, or a ``(low, high)`` pair)."""

    name = "open-loop"

    def __init__(self, controls: np.ndarray, name: str = "open-loop", *, action_space: Any):
        self._low, self._high = box_bounds(action_space)
        self.controls = _replay_controls(controls, self._low, "controls")
        self.name = name
        self._k = 0

    def reset(self, seed: int | None = None) -> None:
        self._k = 0

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        if self._k >= len(self.controls):
            raise RuntimeError(f"open-loop sequence of {len(self.controls)} steps is exhausted")
        u = self.controls[self._k]
        self._k += 1
        return project(u, self._low, self._high), state


class SeedReplayPolicy:
    """Replays, in each episode, the open-loop controls computed for that episode's seed (the
    per-episode optima of the leaderboard). ``reset(seed)`` selects the sequence; an episode
    that outlasts its sequence (e.g. a minimum-time task whose tolerance is reached a step
    later in the simulator than in the optimiser) holds the last control.
    """

    name = "seed-replay"

    def __init__(
        self, controls: dict[int, np.ndarray], name: str = "seed-replay", *, action_space: Any
    ):
        if not controls:
            raise ValueError("controls must map at least one episode seed to a control sequence")
        self._low, self._high = box_bounds(action_space)
        self.controls: dict[int, np.ndarray] = {
            int(seed): _replay_controls(u, self._low, f"controls[{seed}]")
            for seed, u in controls.items()
        }
        self.name = name
        self._u = next(iter(self.controls.values()))
        self._k = 0

    def reset(self, seed: int | None = None) -> None:
        if seed is None or int(seed) not in self.controls:
            raise ValueError(
                f"no controls for episode seed {seed!r}; known seeds: {sorted(self.controls)}"
            )
        self._u = self.controls[int(seed)]
        self._k = 0

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        u = self._u[min(self._k, len(self._u) - 1)]
        self._k += 1
        return project(u, self._low, self._high), state

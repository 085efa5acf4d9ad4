"""Train to the plateau: periodic deterministic evaluation and the flat-curve criterion.

A learned entry's gap to the optimum is the algorithm's only if training went on until the
learning curve stopped moving. :class:`Plateau` states the criterion, :class:`PlateauCallback`
applies it during ``model.learn`` (and stops training there), :func:`plateau_verdict` is the
criterion itself on an evaluation curve (a pure function, tested on its own).

The criterion, on the *evaluation* curve (deterministic policy, fixed evaluation seeds that the
leaderboard does not score on, in score points: 100 at the certified optimum, 0 at the random
floor): at an evaluation after ``s`` env steps, fit a straight line to the evaluations of the
last quarter of training (steps in ``[0.75 s, s]``, at least :data:`MIN_WINDOW` of them); the
curve is flat when the line moves by less than ``tolerance`` points over that quarter
(``|slope| * 0.25 s``). Training stops at the first flat evaluation after ``min_fraction`` of
the cap (``stop=True``); a run that reaches its cap without one is "not at plateau". A line fit
rather than the range of the points, so that the evaluation's own scatter (a policy that
alternates between two nearby solutions) does not hide a flat trend, and a steady improvement
smaller than the scatter still counts as movement.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

MIN_WINDOW = 4
"""Evaluations needed in the last quarter before the curve can be called flat."""
POINTS_FLOOR = -1000.0
"""Evaluation points below this are clipped (a diverged policy's ``-inf`` on the log scale)."""


@dataclass(frozen=True)
class Plateau:
    """The flat-curve criterion of a training run (see the module docstring).

    Args:
        score: ``(objective, violated) -> points`` of one evaluation episode (the leaderboard's
            per-episode score: 100 at ``J*``, 0 at the random floor, at most 0 when a
            constraint is violated).
        tolerance: points the last quarter's fitted line may move by (default 0.5: half a
            percent of the distance between the random floor and the optimum, so that a slow
            last percent of progress is not cut off; at 1 point every batch-reactor SAC and TD3
            run stopped at its earliest allowed evaluation while still gaining about 0.3 points
            per 10 000 steps).
        evaluations: evaluations over the cap (one every ``cap / evaluations`` env steps, at
            least one episode apart); with :data:`MIN_WINDOW` of them needed in the last
            quarter, no stop comes before about ``12 / evaluations`` of the cap.
        episodes: evaluation episodes per evaluation (seeds ``seeds[:episodes]``).
        seeds: evaluation seeds, kept apart from the leaderboard's.
        min_fraction: no stop before this fraction of the cap (default 0.25: the last
            quarter then spans at least 1/16 of the cap, 6 evaluations or more).
        stop: stop training at the plateau (``False``: only record the verdict).
        description: what the score is (``J*``, the floor, the scale), for the run's record.
    """

    score: Callable[[float, bool], float]
    tolerance: float = 0.5
    evaluations: int = 100
    episodes: int = 3
    seeds: tuple[int, ...] = (5000, 5001, 5002, 5003, 5004)
    min_fraction: float = 0.25
    stop: bool = True
    description: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not callable(self.score):
            raise ValueError(f"score = {self.score!r} must be callable (objective, violated)")
        if not (isinstance(self.tolerance, int | float) and 0 < self.tolerance <= 100):
            raise ValueError(f"tolerance = {self.tolerance!r} must be in (0, 100] points")
        if not (isinstance(self.evaluations, int) and 4 <= self.evaluations <= 10_000):
            raise ValueError(f"evaluations = {self.evaluations!r} must be an integer in [4, 1e4]")
        if not (isinstance(self.episodes, int) and 1 <= self.episodes <= len(self.seeds)):
            raise ValueError(
                f"episodes = {self.episodes!r} must be an integer in [1, {len(self.seeds)}] "
                "(the number of evaluation seeds)"
            )
        if not (isinstance(self.min_fraction, int | float) and 0 <= self.min_fraction <= 1):
            raise ValueError(f"min_fraction = {self.min_fraction!r} must be in [0, 1]")

    def record(self) -> dict[str, Any]:
        """The criterion as plain data (for ``config.json`` and the report)."""
        return {
            "criterion": (
                f"fitted line over the last quarter of training moves < {self.tolerance:g} "
                f"points (score: 100 = J*, 0 = random), >= {MIN_WINDOW} evaluations in it, "
                f"not before {self.min_fraction:.0%} of the cap"
            ),
            "tolerance_points": self.tolerance,
            "evaluations": self.evaluations,
            "episodes": self.episodes,
            "seeds": list(self.seeds[: self.episodes]),
            "min_fraction": self.min_fraction,
            "stop": self.stop,
            **self.description,
        }


def last_quarter(steps: Sequence[float]) -> np.ndarray:
    """The mask of the evaluations in the criterion's window: the last quarter of training,
    steps in ``[0.75 s, s]`` with ``s`` the last (empty input: an empty mask)."""
    s = np.asarray(steps, dtype=float)
    return s >= 0.75 * s[-1] if s.size else np.zeros(0, dtype=bool)


def plateau_verdict(
    steps: Sequence[float], points: Sequence[float], cap: float, tolerance: float, min_fraction=0.0
) -> tuple[bool, float]:
    """``(flat, movement)`` of an evaluation curve at its last point: ``movement`` is how many
    points the least-squares line through the evaluations of the last quarter (steps in
    ``[0.75 s, s]``, ``s`` the last) moves over that quarter (NaN with fewer than
    :data:`MIN_WINDOW` of them); ``flat`` when it is below ``tolerance`` and ``s`` is at least
    ``min_fraction * cap``."""
    s = np.asarray(steps, dtype=float)
    y = np.asarray(points, dtype=float)
    if s.shape != y.shape or s.ndim != 1:
        raise ValueError(f"steps, points: equal-length 1-d sequences needed: {s.shape} {y.shape}")
    if s.size == 0:
        return False, math.nan
    last = s[-1]
    window = last_quarter(s)
    if window.sum() < MIN_WINDOW or np.ptp(s[window]) == 0:
        return False, math.nan
    slope = np.polyfit(s[window], y[window], 1)[0]
    movement = float(abs(slope) * 0.25 * last)
    return bool(movement < tolerance and last >= min_fraction * cap), movement


class PlateauCallback(BaseCallback):
    """Evaluates the policy every ``cap / evaluations`` env steps on the criterion's seeds and
    stops ``model.learn`` at the plateau (see :class:`Plateau`).

    ``make_env()`` builds the evaluation env (the training env's stack without the vec env:
    actions in [-1, 1]); ``normalizer`` is the training ``VecNormalize`` (its observation
    statistics, not updated by the evaluation), or None. ``curve`` holds ``(env steps, mean
    points, mean objective, violating episodes)`` per evaluation."""

    def __init__(
        self,
        plateau: Plateau,
        make_env: Callable[[], gym.Env],
        cap: int,
        episode_steps: int,
        normalizer: VecNormalize | None = None,
    ):
        super().__init__(verbose=0)
        self.plateau = plateau
        self.cap = int(cap)
        self.every = max(1, self.cap // plateau.evaluations, int(episode_steps))
        self._make_env = make_env
        self._env: gym.Env | None = None
        self.normalizer = normalizer
        self.curve: list[tuple[int, float, float, int]] = []
        self.flat = False
        self.movement = math.nan
        self.stopped_at: int | None = None
        self._next = self.every

    def _evaluate(self) -> tuple[float, float, int]:
        if self._env is None:
            self._env = self._make_env()
        env, pts, objs, bad = self._env, [], [], 0
        for seed in self.plateau.seeds[: self.plateau.episodes]:
            obs, info = env.reset(seed=int(seed))
            violated = False
            while True:
                o = obs if self.normalizer is None else self.normalizer.normalize_obs(obs)
                action, _ = self.model.predict(o, deterministic=True)
                obs, _, terminated, truncated, info = env.step(action)
                violated = violated or float(info.get("violation", 0.0)) > 1e-9
                if terminated or truncated:
                    break
            j = float(info["objective"])
            p = float(self.plateau.score(j, violated))
            pts.append(max(POINTS_FLOOR, p) if not math.isnan(p) else POINTS_FLOOR)
            objs.append(j)
            bad += violated
        return float(np.mean(pts)), float(np.mean(objs)), bad

    def _on_step(self) -> bool:
        n = int(self.num_timesteps)
        if n < self._next:
            return True
        while self._next <= n:
            self._next += self.every
        points, objective, bad = self._evaluate()
        self.curve.append((n, points, objective, bad))
        self.flat, self.movement = plateau_verdict(
            [c[0] for c in self.curve],
            [c[1] for c in self.curve],
            self.cap,
            self.plateau.tolerance,
            self.plateau.min_fraction,
        )
        if self.flat and self.plateau.stop:
            self.stopped_at = n
            return False
        return True

    def _on_training_end(self) -> None:
        if self._env is not None:
            self._env.close()
            self._env = None

    def record(self) -> dict[str, Any]:
        """The run's plateau record: the criterion, the verdict and the evaluation curve."""
        return {
            **self.plateau.record(),
            "cap": self.cap,
            "eval_every": self.every,
            "verdict": "plateau" if self.flat else "not at plateau",
            "movement_points": None if math.isnan(self.movement) else self.movement,
            "stopped_at": self.stopped_at,
            "curve": [list(c) for c in self.curve],
        }

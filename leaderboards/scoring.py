"""The normalised score of one episode (defined in :mod:`leaderboards.metrics`' docstring):
``100`` at the episode's reference ``J*_i``, ``0`` at the random policy's ``J_rand,i``, on a
``linear`` or ``log`` scale, capped at :data:`CAP`, at most 0 for an episode that violates a
constraint.

Pure arithmetic, below everything else of :mod:`leaderboards`: :mod:`leaderboards.metrics`
(which re-exports it) scores the stored rows with it, and the plateau criterion of the learned
entries (:func:`leaderboards.entries.plateau_criterion`) scores its evaluation episodes with it,
so the entries need not import the metrics, which look the suites up (no import cycle).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

Scale = Literal["linear", "log"]
SCALES: tuple[Scale, ...] = ("linear", "log")
CAP = 100.0
"""The highest score of an episode, and so of an entry: the certified optimum's."""


def normalised_score(j: float, j_star: float, j_random: float, scale: Scale = "linear") -> float:
    """The uncapped score of one objective ``j``: 100 at ``j_star``, 0 at ``j_random``.

    ``linear``: ``100 (j - j_random) / (j_star - j_random)``; ``log``: the same in ``ln j``,
    defined for ``j_star, j_random > 0`` (a ``j <= 0`` is then infinitely far on the side of
    ``j_star`` that ``j`` lies on, ``+inf`` or ``-inf``). NaN where the scale is undefined.
    """
    if scale not in SCALES:
        raise ValueError(f"scale = {scale!r} must be one of {SCALES}")
    if not all(math.isfinite(x) for x in (j, j_star, j_random)) or j_star == j_random:
        return math.nan
    if scale == "linear":
        return 100.0 * (j - j_random) / (j_star - j_random)
    if j_star <= 0.0 or j_random <= 0.0:
        return math.nan
    if j <= 0.0:  # below every positive value: beyond J* if J* < J_rand, else below J_rand
        return math.inf if j_star < j_random else -math.inf
    return 100.0 * (math.log(j) - math.log(j_random)) / (math.log(j_star) - math.log(j_random))


def capped(score: float) -> float:
    """``min(score, 100)``; NaN stays NaN."""
    return score if math.isnan(score) else min(score, CAP)


def episode_scores(raw: np.ndarray, violating: np.ndarray) -> np.ndarray:
    """The counted ``s_i`` of episodes with uncapped scores ``raw``: capped at 100, and at most
    0 where the episode ``violating`` a constraint (NaN stays NaN)."""
    s = np.array([capped(float(x)) for x in raw], dtype=float)
    bad = np.asarray(violating, dtype=bool) & ~np.isnan(s)
    s[bad] = np.minimum(s[bad], 0.0)
    return s

"""What the leaderboard runs on each env: one :class:`Suite` per env family, in one module each.

A suite says, with ordinary imports and nothing looked up by name:

- its env ids (``ocp-envs leaderboard`` without ``--env`` scores every env of every suite);
- the env arguments under which each env is scored (``env_kwargs``, e.g. a shorter episode
  where the offline optimum of a whole episode would be too costly) and those of the robustness
  split (``robust_kwargs``, merged on top), both stated in the report;
- its entries, in report order: the generic ones of :mod:`leaderboards.entries` that apply and
  the plant's own controllers;
- how the reference ``J*`` of every evaluation episode is computed (``references``), on the
  nominal and the robust split; the ``certified-optimum`` entry replays exactly those controls;
- the scale of the normalised score (``score_scale``): ``linear`` for costs of one order,
  ``log`` for positive costs that span decades (see :mod:`leaderboards.metrics`).

- ``batch-reactor`` (:mod:`leaderboards.suites.batch_reactor`): ``BatchReactor-v0``; the
  certified optimum; robust split: each perturbed plant's optimum;
- ``hydraulic-rig`` (:mod:`leaderboards.suites.hydraulic_rig`): ``HydraulicRig*``; each
  episode's offline optimum;
- ``manutec-r3`` (:mod:`leaderboards.suites.manutec_r3`): ``ManutecR3*``; each episode's
  optimum on the env's map;
- ``truck`` (:mod:`leaderboards.suites.truck`): ``TruckRideComfort-v0``; each episode's optimum
  on its own road;
- ``hydraulic-rig-10ms``, ``truck-10ms``: the ``...10ms-v0`` variants (each action held 10 ms),
  the same episodes, with the optimum under that hold and the controllers that work at 100 Hz.

A new plant adds a module here with its ``SUITE`` and one line in :func:`all_suites`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from baselines.certified import EpisodeOptimum
from leaderboards.entries import Entry

References = dict[int, EpisodeOptimum]
ReferenceSolver = Callable[[str, dict[str, Any], Sequence[int]], tuple[References, dict[str, Any]]]


@dataclass(frozen=True)
class Suite:
    """The leaderboard's configuration of a family of envs (see the module docstring)."""

    name: str
    env_ids: tuple[str, ...]
    entries: tuple[Entry, ...]
    references: ReferenceSolver  # (env_id, env_kwargs, seeds) -> (per seed, report summary)
    env_kwargs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    robust_kwargs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    score_scale: Literal["linear", "log"] = "linear"
    full_rl_seeds: int = 5  # training seeds of each learned entry at the full budget
    quick_rl_seeds: int = 1  # ... and at the quick one (a demonstration of the pipeline)

    def __post_init__(self) -> None:
        if self.score_scale not in ("linear", "log"):
            raise ValueError(f"score_scale = {self.score_scale!r} must be 'linear' or 'log'")
        if not (isinstance(self.full_rl_seeds, int) and 3 <= self.full_rl_seeds <= 100):
            raise ValueError(f"full_rl_seeds = {self.full_rl_seeds!r} must be in [3, 100]")
        if not (isinstance(self.quick_rl_seeds, int) and 1 <= self.quick_rl_seeds <= 100):
            raise ValueError(f"quick_rl_seeds = {self.quick_rl_seeds!r} must be in [1, 100]")
        names = [e.name for e in self.entries]
        if len(set(names)) != len(names):
            raise ValueError(f"suite {self.name!r}: entry names repeat: {names}")
        for what, table in (
            ("env_kwargs", self.env_kwargs),
            ("robust_kwargs", self.robust_kwargs),
        ):
            stray = sorted(set(table) - set(self.env_ids))
            if stray:
                raise ValueError(f"suite {self.name!r}: {what} names envs not in it: {stray}")

    def kwargs(self, env_id: str) -> dict[str, Any]:
        """The env arguments the leaderboard scores ``env_id`` under (nominal split)."""
        return dict(self.env_kwargs.get(env_id, {}))

    def robust(self, env_id: str) -> dict[str, Any] | None:
        """The robustness split's own arguments for ``env_id`` (``None``: no robust split)."""
        kw = self.robust_kwargs.get(env_id)
        return dict(kw) if kw else None

    def entry_map(self) -> dict[str, Entry]:
        return {e.name: e for e in self.entries}

    def seeds_of(self, entry: Entry, budget: str) -> tuple[int, ...]:
        """The training seeds of ``entry`` in a sweep of ``budget``: a learned entry trains on
        ``full_rl_seeds`` seeds at the full budget and ``quick_rl_seeds`` at the quick one; the
        other entries are built once (their own ``seeds``)."""
        if entry.kind == "learned":
            n = self.full_rl_seeds if budget == "full" else self.quick_rl_seeds
            return tuple(range(n))
        return entry.seeds


def per_episode(solve: Callable[[str, dict[str, Any], list[int]], References], method: str):
    """A :data:`ReferenceSolver` from a function ``(env_id, env_kwargs, seeds) -> {seed:
    EpisodeOptimum}`` (a plant's ``episode_references``): every seed must have one; those
    that did not converge are named in the report."""

    def references(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int]):
        refs = solve(env_id, dict(env_kwargs), [int(s) for s in seeds])
        missing = sorted(set(int(s) for s in seeds) - set(refs))
        if missing:
            raise RuntimeError(f"{env_id}: no reference for evaluation seeds {missing}")
        failed = [s for s, r in refs.items() if not r.success]
        summary = {
            "method": method,
            "status": "converged" if not failed else f"not converged for seeds {failed}",
            "per_episode": True,
        }
        return refs, summary

    return references


def _suites():
    from leaderboards.suites import batch_reactor, hydraulic_rig, manutec_r3, truck

    return (
        batch_reactor.SUITE,
        hydraulic_rig.SUITE,
        hydraulic_rig.SUITE_10MS,
        manutec_r3.SUITE,
        truck.SUITE,
        truck.SUITE_10MS,
    )


def all_suites() -> tuple[Suite, ...]:
    """Every suite, in report order."""
    return _suites()


def suite_for(env_id: str) -> Suite:
    """The suite of a registered env (an unknown or unscored id raises ``ValueError``)."""
    from ocp_envs.registry import get_info

    get_info(env_id)
    for suite in _suites():
        if env_id in suite.env_ids:
            return suite
    raise ValueError(f"{env_id!r} belongs to no leaderboard suite (leaderboards/suites/)")


def default_env_ids() -> list[str]:
    """The envs ``ocp-envs leaderboard`` scores when no ``--env`` is given: every env of every
    suite, in report order."""
    return [e for s in _suites() for e in s.env_ids]


def certified_references(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int]):
    """The :data:`ReferenceSolver` of an env whose optimum the generic solvers certify: the
    cached certified optimum (:func:`baselines.certified.certified_reference`) where every
    episode is alike (default arguments, no per-episode scenario and no signals: a signal may
    be drawn per episode, a random road); otherwise (the robustness split, per-episode
    scenarios or signals) the optimum of each episode, multiple shooting on the env's
    map from its initial state and parameters (:func:`baselines.certified.episode_optima`)."""
    from dataclasses import asdict

    import gymnasium as gym
    import numpy as np

    from baselines.certified import certified_reference, episode_optima

    task = gym.make(env_id).unwrapped.problem.task
    alike = not env_kwargs and task.scenario is None and task.signals is None
    if alike:
        ref = certified_reference(env_id)
        if not ref.success:
            raise RuntimeError(f"{env_id}: no certified reference: {ref.message}")
        u = np.asarray(ref.controls, dtype=float)
        refs = {int(s): EpisodeOptimum(int(s), ref.replayed, u, ref.objective, True) for s in seeds}
        summary = {k: v for k, v in asdict(ref).items() if k != "controls"}
        return refs, summary
    refs = episode_optima(env_id, env_kwargs, seeds)
    failed = [s for s, r in refs.items() if not r.success]
    if failed:
        raise RuntimeError(
            f"{env_id} seeds {failed}: reference solve failed: {refs[failed[0]].message}"
        )
    return refs, {
        "method": "multiple shooting on the env's map, per episode",
        "status": "converged",  # a failed episode raised above
        "per_episode": True,
    }

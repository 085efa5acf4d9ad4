"""What the leaderboard runs on each env: one :class:`Suite` per env family, in one module each.

A suite says, with ordinary imports and nothing looked up by name:

- its env ids (``ocp-envs leaderboard`` without ``--env`` scores every env of every suite),
  each scored exactly as ``gym.make(id)`` on the nominal split: one id = one scored task, so an
  agent trained on ``gym.make(id)`` is scored on the task it trained on. A suite has no env
  arguments of its own; a configuration worth scoring (a shorter episode, a held action) is
  registered as its own id with its defaults or ``kwargs`` (``ocp_envs/registry.py``, e.g.
  ``HydraulicRigSine10ms-v0``);
- the env arguments of the robustness split (``robust_kwargs``, on top of the registered
  ones: a documented variation of the same id), stated in the report;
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
from leaderboards.entries import GENERIC, Entry

References = dict[int, EpisodeOptimum]
ReferenceSolver = Callable[[str, dict[str, Any], Sequence[int]], tuple[References, dict[str, Any]]]


@dataclass(frozen=True)
class Suite:
    """The leaderboard's configuration of a family of envs (see the module docstring): the
    nominal split of every env is ``gym.make(env_id)``, with no arguments (the sweep,
    ``ocp-envs evaluate`` and the references all make it so)."""

    name: str
    env_ids: tuple[str, ...]
    entries: tuple[Entry, ...]
    references: ReferenceSolver  # (env_id, env_kwargs, seeds) -> (per seed, report summary)
    robust_kwargs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    score_scale: Literal["linear", "log"] = "linear"
    full_rl_seeds: int = 5  # training seeds of each learned entry at the full budget
    quick_rl_seeds: int = 1  # ... and at the quick one (a demonstration of the pipeline)
    # env id -> substitutes tried for an episode whose reference is not certified (the rule of
    # REPLACEMENT_STRIDE, fixed here before any run); an env not named keeps such episodes,
    # marked not certified in the report
    replace_uncertified: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for env_id, tries in self.replace_uncertified.items():
            if env_id not in self.env_ids:
                raise ValueError(
                    f"suite {self.name!r}: replace_uncertified names {env_id!r}, not one of its "
                    f"envs {list(self.env_ids)}"
                )
            if not (isinstance(tries, int) and not isinstance(tries, bool) and 1 <= tries <= 20):
                raise ValueError(
                    f"suite {self.name!r}: replace_uncertified[{env_id!r}] = {tries!r} must be "
                    "an integer in [1, 20]"
                )
        if self.score_scale not in ("linear", "log"):
            raise ValueError(f"score_scale = {self.score_scale!r} must be 'linear' or 'log'")
        if not (isinstance(self.full_rl_seeds, int) and 3 <= self.full_rl_seeds <= 100):
            raise ValueError(f"full_rl_seeds = {self.full_rl_seeds!r} must be in [3, 100]")
        if not (isinstance(self.quick_rl_seeds, int) and 1 <= self.quick_rl_seeds <= 100):
            raise ValueError(f"quick_rl_seeds = {self.quick_rl_seeds!r} must be in [1, 100]")
        names = [e.name for e in self.entries]
        if len(set(names)) != len(names):
            raise ValueError(f"suite {self.name!r}: entry names repeat: {names}")
        stray = sorted(set(self.robust_kwargs) - set(self.env_ids))
        if stray:
            raise ValueError(f"suite {self.name!r}: robust_kwargs names envs not in it: {stray}")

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


# The entries of each env: here, not in leaderboards.entries (the suites import the entries, so
# the entries never look a suite up: no import cycle; lint-imports checks it).
def entries_for(env_id: str) -> dict[str, Entry]:
    """The entries scored on ``env_id``: its suite's, in report order."""
    return suite_for(env_id).entry_map()


def get_entry(name: str, env_id: str | None = None) -> Entry:
    """An entry by name: a generic one (:data:`leaderboards.entries.GENERIC`); with ``env_id``,
    among the entries of that env's suite."""
    known = GENERIC if env_id is None else entries_for(env_id)
    try:
        return known[name]
    except KeyError:
        where = "" if env_id is None else f" for {env_id}"
        raise ValueError(
            f"unknown entry or algorithm {name!r}{where}; known: {', '.join(known)}"
        ) from None


def all_entry_names() -> list[str]:
    """Every entry name of every suite (for argument checking)."""
    names = list(GENERIC)
    for suite in _suites():
        names += [e.name for e in suite.entries if e.name not in names]
    return names


def certified_references(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int]):
    """The :data:`ReferenceSolver` of an env whose optimum the generic solvers certify: the
    cached certified optimum (:func:`baselines.certified.certified_reference`) where every
    episode is alike (default arguments, no per-episode scenario and no signals: a signal may
    be drawn per episode, a random road); otherwise (the robustness split, per-episode
    scenarios or signals) the optimum of each episode, multiple shooting on the env's
    map from its initial state and parameters (:func:`baselines.solve_path.episode_optima`)."""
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
    return refs, {
        "method": "multiple shooting on the env's map, per episode",
        "status": "converged" if not failed else f"not converged for seeds {failed}",
        "per_episode": True,
    }


REPLACEMENT_STRIDE = 10_000
"""The rule that replaces an evaluation episode whose reference is not certified (for the envs
of a suite's ``replace_uncertified``): the episode of seed ``s`` is replaced by that of
``s + j * REPLACEMENT_STRIDE``, the first ``j = 1, 2, ...`` (at most the suite's number of
tries) whose reference is certified on every split; the stride keeps the substitutes apart
from every evaluation seed (1000 ... 1000 + episodes) and from each other."""


@dataclass(frozen=True)
class ScoredEpisodes:
    """The evaluation episodes of one env, with their references on both splits, as the
    leaderboard scores them (:func:`scored_episodes`)."""

    seeds: tuple[int, ...]  # the episodes scored, in the order of the seeds asked for
    nominal: References
    robust: References  # empty without a robust split
    summary: dict[str, Any]  # the report's record: method, status, per-episode status, ...
    replaced: dict[int, int]  # seed asked for -> the seed scored instead (the rule)

    @property
    def certified(self) -> bool:
        """Every episode's reference certified, on every split."""
        return all(r.success for r in (*self.nominal.values(), *self.robust.values()))


def _status(refs: References, seeds: Sequence[int]) -> str:
    bad = [int(s) for s in seeds if not refs[int(s)].success]
    n = len(seeds)
    return f"certified on {n - len(bad)} of {n} episodes" + (
        f" (not certified: seeds {bad})" if bad else ""
    )


def scored_episodes(env_id: str, seeds: Sequence[int], robust: bool = True) -> ScoredEpisodes:
    """The references of ``env_id``'s evaluation episodes ``seeds`` on the nominal split
    (``gym.make(env_id)``) and the robust one (its suite's ``robust_kwargs``), with the
    replacement rule applied where the suite declares it (:data:`REPLACEMENT_STRIDE`); the
    sweep and ``ocp-envs evaluate`` both score these episodes. An episode whose reference is
    not certified and has no certified substitute stays, marked as such in ``summary``
    (``"certified"``: per split, seed -> bool; ``"messages"``: per split, seed -> the
    solver's account); the report then does not call the row certified. ``robust=False``
    skips the robust split's references, except where the rule needs them (an env with a
    replacement rule: the same episodes as the sweep's)."""
    suite = suite_for(env_id)
    seeds = [int(s) for s in seeds]
    tries = int(suite.replace_uncertified.get(env_id, 0))
    robust_kwargs = suite.robust(env_id) if (robust or tries) else None
    nominal, summary = suite.references(env_id, {}, seeds)
    robust_refs: References = {}
    robust_summary: dict[str, Any] = {}
    if robust_kwargs:
        robust_refs, robust_summary = suite.references(env_id, dict(robust_kwargs), seeds)

    def ok(s: int) -> bool:
        return nominal[s].success and (not robust_kwargs or robust_refs[s].success)

    replaced: dict[int, int] = {}
    tried: dict[int, list[int]] = {}
    for s in [s for s in seeds if not ok(s)] if tries else []:
        for j in range(1, tries + 1):
            c = s + j * REPLACEMENT_STRIDE
            tried.setdefault(s, []).append(c)
            nominal.update(suite.references(env_id, {}, [c])[0])
            if robust_kwargs:
                robust_refs.update(suite.references(env_id, dict(robust_kwargs), [c])[0])
            if ok(c):
                replaced[s] = c
                break
    scored = tuple(replaced.get(s, s) for s in seeds)
    nominal = {s: nominal[s] for s in scored}
    robust_refs = {s: robust_refs[s] for s in scored} if robust_kwargs else {}
    splits = {"nominal": nominal, **({"robust": robust_refs} if robust_kwargs else {})}
    summary = {
        **summary,
        "status": _status(nominal, scored),
        "certified": {k: {s: bool(r.success) for s, r in v.items()} for k, v in splits.items()},
        "messages": {k: {s: str(r.message) for s, r in v.items()} for k, v in splits.items()},
        "seeds": list(scored),
        "replaced": {str(s): c for s, c in replaced.items()},
        "replacement_tried": {str(s): c for s, c in tried.items()},
    }
    if robust_kwargs:
        summary["robust_status"] = _status(robust_refs, scored)
        summary["robust_method"] = robust_summary.get("method", "")
    return ScoredEpisodes(scored, nominal, robust_refs, summary, replaced)

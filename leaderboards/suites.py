"""What the leaderboard runs on each env: its entries, its references and its env arguments.

A *suite* belongs to a family of envs. It says

- which of the generic entries (:data:`leaderboards.entries.ENTRIES`) apply, and which
  plant-specific controllers join them (from the plant's ``baselines`` module, as
  ``LEADERBOARD_ENTRIES = {name: (kind, builder(env) -> policy)}``);
- how the reference ``J*`` of every evaluation episode is computed (``episode_references``),
  on the nominal split and on the robustness split; the ``certified-optimum`` entry replays
  exactly those optimal controls, episode by episode;
- the env arguments under which the family is scored (``LEADERBOARD_KWARGS``, e.g. a shorter
  episode where the offline optimum of a whole episode would be too costly), stated in the
  report.
- the scale of the normalised score (``score_scale``): ``linear`` for costs of one order,
  ``log`` for positive costs that span decades (see :mod:`leaderboards.metrics`).

| suite | envs | references | entries besides RL and the floors |
|---|---|---|---|
| ``ocp`` | ``BatchReactor-v0`` | certified optimum (``baselines.certified``); | ``nmpc``, |
| | | robust split: each perturbed plant's optimum | ``nmpc-ekf``, ``cmsc-open-loop`` |
| ``hydraulic-rig`` | ``HydraulicRig*`` | ``baselines.hydraulic_rig.episode_references`` | rig |
| ``manutec-r3`` | ``ManutecR3*`` | ``baselines.manutec_r3.episode_references`` | robot |
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

from baselines.certified import EpisodeOptimum

References = dict[int, EpisodeOptimum]

FLOORS = ("constant", "zero", "random")
RL = ("ppo", "sac", "td3")


@dataclass(frozen=True)
class Suite:
    """The leaderboard's configuration of a family of envs (see the module docstring)."""

    name: str
    generic_entries: tuple[str, ...]
    module: str | None = None  # the plant's baselines module (plant entries, references)
    method: str = ""  # how the references are computed, for the report
    score_scale: Literal["linear", "log"] = "linear"  # of the score (leaderboards.metrics)

    def __post_init__(self) -> None:
        if self.score_scale not in ("linear", "log"):
            raise ValueError(f"score_scale = {self.score_scale!r} must be 'linear' or 'log'")

    def _module(self):
        return importlib.import_module(self.module) if self.module else None

    def env_kwargs(self, env_id: str) -> dict[str, Any]:
        """The env arguments the leaderboard scores ``env_id`` under."""
        mod = self._module()
        return dict(getattr(mod, "LEADERBOARD_KWARGS", {}).get(env_id, {})) if mod else {}

    def plant_entries(self) -> dict[str, tuple[str, Callable[[Any], Any]]]:
        mod = self._module()
        return dict(getattr(mod, "LEADERBOARD_ENTRIES", {})) if mod else {}

    def entry_names(self) -> tuple[str, ...]:
        names = list(self.generic_entries[:1])  # certified-optimum first
        names += [n for n in self.plant_entries() if n not in names]
        names += [n for n in self.generic_entries[1:] if n not in names]
        return tuple(names)

    def references(self, env_id: str, env_kwargs: Mapping[str, Any], seeds: Sequence[int]):
        """``(references per seed, summary for the report)`` of ``gym.make(env_id,
        **env_kwargs)``'s episodes ``seeds``."""
        if self.module is None:
            return _ocp_references(env_id, dict(env_kwargs), seeds)
        refs = self._module().episode_references(env_id, dict(env_kwargs), list(seeds))
        missing = sorted(set(int(s) for s in seeds) - set(refs))
        if missing:
            raise RuntimeError(f"{env_id}: no reference for evaluation seeds {missing}")
        failed = [s for s, r in refs.items() if not r.success]
        summary = {
            "method": self.method,
            "status": "converged" if not failed else f"not converged for seeds {failed}",
            "per_episode": True,
        }
        return refs, summary


SUITES: tuple[tuple[str, Suite], ...] = (
    (
        "ocp_envs/HydraulicRig",
        Suite(
            "hydraulic-rig",
            ("certified-optimum", *RL, *FLOORS),
            module="baselines.hydraulic_rig",
            method="offline optimum of each episode, reference known (multiple shooting on "
            "the env's exact map)",
            score_scale="log",  # tracking costs: J* ~ 1e-2, controllers 2e-2 … 5e1, random ~ 2e3
        ),
    ),
    (
        "ocp_envs/ManutecR3",
        Suite(
            "manutec-r3",
            ("certified-optimum", *RL, *FLOORS),
            module="baselines.manutec_r3",
            method="optimum of each episode on the env's map (MinTime: fewest steps to the "
            "target, Pinocchio model), replayed in MuJoCo",
        ),
    ),
)

OCP_SUITE = Suite("ocp", ("certified-optimum", "nmpc", "nmpc-ekf", "cmsc-open-loop", *RL, *FLOORS))


def suite_for(env_id: str) -> Suite:
    """The suite of a registered env (an unknown id raises ``ValueError``)."""
    from ocp_envs.registry import get_info

    get_info(env_id)
    for prefix, suite in SUITES:
        if env_id.startswith(prefix):
            return suite
    return OCP_SUITE


def _ocp_references(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int]):
    """The generic suite: the cached certified optimum for the nominal env whose episodes are all
    alike; otherwise (the robustness split, per-episode scenarios) the optimum of each episode,
    multiple shooting on the env's map from its initial state and parameters
    (:func:`baselines.certified.episode_optima`)."""
    import gymnasium as gym
    import numpy as np

    from baselines.certified import certified_reference, episode_optima

    alike = not env_kwargs and gym.make(env_id).unwrapped.problem.task.scenario is None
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
    return refs, {"method": "multiple shooting on the env's map, per episode", "per_episode": True}

"""The project's env registry: every env id with its entry point, summary and reference value.

``register_all()`` registers them with Gymnasium (``import ocp_envs`` does it); the CLI's
``ocp-envs list`` prints this table.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym


@dataclass(frozen=True)
class EnvInfo:
    """One registered env: id, entry point, one-line summary and its reference value."""

    id: str
    entry_point: str
    summary: str
    reference: str  # the reference value of the default configuration, with its source
    robust_kwargs: dict | None = None  # the env arguments of the robustness (test) split


ENVS: tuple[EnvInfo, ...] = (
    EnvInfo(
        id="ocp_envs/BatchReactor-v0",
        entry_point="ocp_envs.plants.batch_reactor.env:BatchReactorEnv",
        summary="batch reactor A->B, A->C: maximise x2(tf) with 20 piecewise-constant controls",
        reference="J* = 0.5732976 (N = 20; MODELS.md §1 [V])",
        robust_kwargs={"parameter_perturbation": 0.2},
    ),
)


def register_all() -> None:
    """Register every env of the project with Gymnasium (idempotent)."""
    for info in ENVS:
        if info.id not in gym.registry:
            gym.register(id=info.id, entry_point=info.entry_point)


def env_ids() -> list[str]:
    return [e.id for e in ENVS]


def get_info(env_id: str) -> EnvInfo:
    for info in ENVS:
        if info.id == env_id:
            return info
    raise ValueError(f"unknown env id {env_id!r}; registered: {', '.join(env_ids())}")

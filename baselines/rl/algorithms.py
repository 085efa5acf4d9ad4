"""The names every layer shares about the RL agents, without importing torch: the algorithms
the project trains and the training budgets of the YAML files."""

from __future__ import annotations

ALGOS: tuple[str, ...] = ("ppo", "sac", "td3")
"""The stable-baselines3 algorithms of :func:`baselines.rl.train` and the leaderboard."""

BACKENDS: tuple[str, ...] = ("sb3", "sbx")
"""Implementations of the algorithms: stable-baselines3 (torch, the default) and sbx (JAX; the
``jax`` extra): the same algorithms, hyperparameter keys and saved artefacts."""

BUDGETS: tuple[str, ...] = ("quick", "full")
"""Training budgets: ``full`` (``hyperparams/<algo>.yml``) and ``quick`` (``quick.yml``)."""

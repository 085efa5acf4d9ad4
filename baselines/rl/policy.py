"""A trained agent as a policy of the project's interface (raw observations in, env actions out)."""

from __future__ import annotations

import json
import pickle
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium.spaces import Box
from gymnasium.wrappers.utils import rescale_box
from stable_baselines3.common.vec_env import VecNormalize

from baselines.actions import project
from baselines.rl.training import (
    ALGO_CLASSES,
    CONFIG_FORMAT,
    CONFIG_NAME,
    MODEL_NAME,
    algorithm_class,
)


def seeded_torch_state(seed: int) -> torch.Tensor:
    """A torch generator state seeded with ``seed``, made without touching the global one (a
    policy's private stream for ``predict(..., deterministic=False)``)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        return torch.get_rng_state()


class RLPolicy:
    """A finished training run of :func:`baselines.rl.train` as a policy.

    ``predict`` takes the env's raw observation, applies the run's ``VecNormalize`` observation
    statistics (frozen: never updated), asks the SB3 model, and maps its action from [-1, 1] back
    to the env's units with the inverse of the ``RescaleAction`` wrapper used in training (the
    same function), clipped to the bounds. So it runs on the plain ``gym.make`` env, e.g. with
    :func:`leaderboards.evaluate.run_episode`.

    Args:
        path: the run directory, or the model zip inside it; ``config.json`` must be next to it
            (``train`` writes it last, so a directory without it holds an unfinished run).
        device: torch device of the model (``"cpu"``: the networks are small).

    Attributes:
        name: ``"<algo>(seed=<seed>)"``, e.g. ``"ppo(seed=0)"``; may be reassigned.
        config: the run's ``config.json``.
        model: the SB3 model.
    """

    batched = True
    """``predict`` takes a batch of observations (the leaderboard runs its seeds as one)."""

    def __init__(self, path: str | Path, device: str = "cpu"):
        path = Path(path)
        if path.is_dir():
            run_dir, model_path = path, None
        elif path.is_file():
            run_dir, model_path = path.parent, path
        else:
            raise FileNotFoundError(
                f"no training run at {str(path)!r} (neither a run directory nor a model file)"
            )
        config_path = run_dir / CONFIG_NAME
        if not config_path.is_file():
            raise FileNotFoundError(
                f"{str(run_dir)!r} has no {CONFIG_NAME}: not a finished training run (train() "
                f"writes {CONFIG_NAME} last, so an interrupted run has none); train again"
            )
        self.config: dict[str, Any] = json.loads(config_path.read_text(encoding="utf-8"))
        fmt = self.config.get("format")
        if fmt != CONFIG_FORMAT:
            raise ValueError(
                f"{config_path}: config format {fmt!r} is not supported (expected {CONFIG_FORMAT})"
            )
        algo = self.config["algo"]
        if algo not in ALGO_CLASSES:
            raise ValueError(
                f"{config_path}: unknown algorithm {algo!r}; allowed: {', '.join(ALGO_CLASSES)}"
            )
        files = self.config.get("files", {})
        if model_path is None:
            model_path = run_dir / files.get("model", MODEL_NAME)
        if not model_path.is_file():
            raise FileNotFoundError(f"model file {str(model_path)!r} of the run is missing")
        self.algo: str = algo
        self.seed: int = int(self.config["seed"])
        self.env_id: str = self.config["env_id"]
        self.name: str = f"{algo}(seed={self.seed})"
        self.backend: str = self.config.get("backend", "sb3")
        self.model = algorithm_class(algo, self.backend).load(model_path, device=device)

        self._vecnorm: VecNormalize | None = None
        if files.get("vecnormalize"):
            vn_path = run_dir / files["vecnormalize"]
            if not vn_path.is_file():
                raise FileNotFoundError(
                    f"observation statistics {str(vn_path)!r} of the run are missing"
                )
            with open(vn_path, "rb") as f:  # SB3's own format (VecNormalize.save)
                vecnorm = pickle.load(f)  # a file train() wrote
            vecnorm.training = False
            vecnorm.norm_reward = False
            self._vecnorm = vecnorm

        space = self.config["action_space"]
        dtype = np.dtype(space["dtype"])
        self._low = np.asarray(space["low"], dtype=dtype)
        self._high = np.asarray(space["high"], dtype=dtype)
        lo, hi = space.get("rescaled_to", [-1.0, 1.0])
        # the inverse of RescaleAction(env, lo, hi), built exactly as the wrapper builds it (with
        # float64 bounds: gymnasium warns about the cast for float32 spaces, as in training)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            _, _, self._to_env = rescale_box(
                Box(self._low, self._high, dtype=dtype), np.float64(lo), np.float64(hi)
            )
        self._dtype = dtype
        self._torch_state: torch.Tensor | None = None
        self.reset(None)

    @property
    def action_low(self) -> np.ndarray:
        return self._low.copy()

    @property
    def action_high(self) -> np.ndarray:
        return self._high.copy()

    def reset(self, seed: int | None = None) -> None:
        """Seed the sampling of ``predict(..., deterministic=False)`` (a private torch generator
        state; the global one is left alone). Deterministic predictions need no reset."""
        if seed is not None:
            self._torch_state = seeded_torch_state(seed)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """The observation as the model sees it (after the frozen ``VecNormalize`` statistics)."""
        obs = np.asarray(obs)
        return obs if self._vecnorm is None else self._vecnorm.normalize_obs(obs)

    def predict(
        self,
        obs: np.ndarray,
        state: Any = None,
        deterministic: bool = True,
        **_: Any,
    ) -> tuple[np.ndarray, Any]:
        """The action for a raw env observation (or a batch of them), in the env's units."""
        x = self.normalize(obs)
        if deterministic:
            action, _ = self.model.predict(x, deterministic=True)
        else:
            with torch.random.fork_rng(devices=[]):
                if self._torch_state is not None:
                    torch.set_rng_state(self._torch_state)
                action, _ = self.model.predict(x, deterministic=False)
                self._torch_state = torch.get_rng_state()
        u = self._to_env(np.asarray(action, dtype=self._dtype))
        if u.ndim > 1:  # a batch of observations: each row projected
            u = np.minimum(np.maximum(u, self._low), self._high)
        else:
            u = project(u, self._low, self._high)
        # a float64 value inside float32 bounds rounds to a float32 value inside them
        return u.astype(self._dtype, copy=False), state

    def __repr__(self) -> str:
        return f"RLPolicy({self.name}, env={self.env_id})"

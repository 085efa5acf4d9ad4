"""Reinforcement-learning baselines: stable-baselines3 agents trained on the project's envs.

The agents are what the leaderboard measures against the certified optimum, so everything that
decides their score is fixed and recorded: hyperparameters come from versioned YAML files in the
rl-zoo3 layout (``hyperparams/ppo.yml``, ``sac.yml``, ``td3.yml``), training is seeded end to end,
and each run writes the model, the observation-normalisation statistics and a ``config.json``
(algorithm, env, hyperparameters used, seed, versions, git revision, timestamps) last.

- :func:`train` trains one agent (``budget="full"`` or ``"quick"``) and returns a
  :class:`TrainResult` with the learning curve of the true objective ``info["objective"]``;
- :class:`RLPolicy` loads a finished run as a policy of the project's interface (``name``,
  ``reset(seed)``, ``predict(obs) -> (action, state)``) that takes raw observations and returns
  actions in the env's own units;
- :func:`load_hyperparams` reads one entry of the YAML files;
- :func:`export_safe` writes a model or a run as plain data (JSON description + weights) and
  :func:`load_safe` loads it back without unpickling anything (:mod:`baselines.rl.safe_model`:
  an SB3 model zip is code), refusing a model whose spaces differ from the env's
  (:func:`check_spaces`);
- :func:`tune` (:mod:`baselines.rl.tuning`, needs optuna) runs a resumable Optuna study of an
  algorithm's hyperparameters on an env and writes the winner into its YAML entry when it beats
  the current one (``ocp-envs tune``).

Needs the ``rl`` extra (stable-baselines3, torch; tensorboard optional).
"""

from typing import TYPE_CHECKING, Any

from baselines.rl.algorithms import ALGOS, BUDGETS

if TYPE_CHECKING:
    from baselines.rl.policy import RLPolicy
    from baselines.rl.safe_model import (
        SafeModelError,
        SafePolicy,
        check_spaces,
        export_safe,
        load_safe,
        policy_spaces,
    )
    from baselines.rl.training import (
        TrainResult,
        hyperparams_file,
        load_hyperparams,
        make_training_env,
        train,
    )
    from baselines.rl.tuning import tune

_LAZY = {
    "RLPolicy": "baselines.rl.policy",
    "SafeModelError": "baselines.rl.safe_model",
    "SafePolicy": "baselines.rl.safe_model",
    "check_spaces": "baselines.rl.safe_model",
    "export_safe": "baselines.rl.safe_model",
    "load_safe": "baselines.rl.safe_model",
    "policy_spaces": "baselines.rl.safe_model",
    "TrainResult": "baselines.rl.training",
    "hyperparams_file": "baselines.rl.training",
    "load_hyperparams": "baselines.rl.training",
    "make_training_env": "baselines.rl.training",
    "train": "baselines.rl.training",
    "tune": "baselines.rl.tuning",
}


def __getattr__(name: str) -> Any:
    """Import torch and stable-baselines3 only when a name that needs them is used."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'baselines.rl' has no attribute {name!r}")


__all__ = [
    "ALGOS",
    "BUDGETS",
    "RLPolicy",
    "SafeModelError",
    "SafePolicy",
    "TrainResult",
    "check_spaces",
    "export_safe",
    "hyperparams_file",
    "load_hyperparams",
    "load_safe",
    "make_training_env",
    "policy_spaces",
    "train",
    "tune",
]

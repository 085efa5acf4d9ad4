"""Reference controllers that every RL agent is measured against.

All controllers follow one interface, that of stable-baselines3 models, so that the evaluation
harness can run any of them: ``reset(seed)`` before an episode, then
``predict(obs) -> (action, state)`` each step. ``simple`` holds the trivial reference policies
(random, constant); the optimal-control baselines build on the ``problem`` an env exposes.
"""

from baselines.simple import ConstantPolicy, OpenLoopPolicy, RandomPolicy

__all__ = ["ConstantPolicy", "OpenLoopPolicy", "RandomPolicy"]

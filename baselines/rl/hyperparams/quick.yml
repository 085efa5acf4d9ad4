# Quick budgets of ocp-envs' RL baselines (`ocp-envs leaderboard --budget quick`): env steps of
# training per seed (control steps, summed over the n_envs copies), per algorithm and entry of
# its hyperparameter file (<algo>.yml: an env id, or `default` for envs without an entry).
# version: 2 (2026-12-15): `default` SAC/TD3 5000 -> 3000, PPO 20000 -> 10000, so that
# `make leaderboard` scores every env (one training seed each, the batch reactor three) in under
# 15 minutes on 2 cores; the batch reactor's budgets are unchanged.
# version: 1 (2026-12-13)
#
# The full budget is the entry's n_timesteps in <algo>.yml; the quick one lives here so that
# <algo>.yml loads in rl-zoo3 as it is (`python -m rl_zoo3.train --conf-file ...` passes every
# key it does not know to the algorithm). baselines/rl/training.py reads it as the entry's
# `quick_n_timesteps`. Sized so that each run takes a minute or less on one CPU core (SAC and
# TD3 make one gradient step per env step): a demonstration of the pipeline, not a plateau.
# Changing any value here changes the quick leaderboard: bump the version line and say why.
ppo:
  ocp_envs/BatchReactor-v0: 20000
  default: 10000
sac:
  ocp_envs/BatchReactor-v0: 5000
  default: 3000
td3:
  ocp_envs/BatchReactor-v0: 5000
  default: 3000

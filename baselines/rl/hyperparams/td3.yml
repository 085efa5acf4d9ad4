# TD3 hyperparameters of ocp-envs (stable-baselines3), rl-zoo3 layout: top-level key = env id.
# version: 2 (2026-12-15)
# version 2: ocp_envs/BatchReactor-v0 tuned with Optuna (studies/td3__BatchReactor-v0.yml)
#
# Budget: n_timesteps is the full leaderboard's training budget per seed, in env steps (control
# steps); the quick leaderboard's is in quick.yml (so that this file loads in rl-zoo3 as it is).
# Changing any value here changes the leaderboard: bump the version line and say why.
#
# BatchReactor-v0: 20 steps per episode, reward = increase of x2, return = J in [0, 0.5733];
# gamma close to 1 so that the return is the objective. Actions are rescaled to [-1, 1], so
# noise_std is relative to half the action range (0.1 -> 0.25 in units of u).
ocp_envs/BatchReactor-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 5000 env steps per run, 2 training seed(s),
  # 27 trials: trial 7, value 0.571118 against 0.533131 for the entry before (trial 0). Study:
  # baselines/rl/hyperparams/studies/td3__BatchReactor-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.00065
  buffer_size: 100000
  learning_starts: 250
  batch_size: 512
  tau: 0.02
  gamma: 0.9999
  train_freq: 2
  gradient_steps: 2
  noise_type: 'normal'
  noise_std: 0.4
  policy_kwargs: "dict(net_arch=[256, 256])"

# For envs without an entry of their own: rl-zoo3's usual TD3 set-up, gamma near 1.
default:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 1e-3
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.999
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"

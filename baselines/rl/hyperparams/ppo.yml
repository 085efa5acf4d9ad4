# PPO hyperparameters of ocp-envs (stable-baselines3), rl-zoo3 layout: top-level key = env id.
# version: 7 (2026-12-22)
# version 7: ocp_envs/TruckRideComfort-v0 tuned with Optuna (studies/ppo__TruckRideComfort-v0.yml)
# version 6: ocp_envs/HydraulicRigSeismic-v0 tuned with Optuna (studies/ppo__HydraulicRigSeismic-v0.yml)
# version 5: ocp_envs/HydraulicRigSine-v0 tuned with Optuna (studies/ppo__HydraulicRigSine-v0.yml)
# version 4: ocp_envs/TruckRideComfort10ms-v0 tuned with Optuna (studies/ppo__TruckRideComfort10ms-v0.yml)
# version 3: ocp_envs/HydraulicRigSine10ms-v0 tuned with Optuna (studies/ppo__HydraulicRigSine10ms-v0.yml)
# version 2: ocp_envs/BatchReactor-v0 tuned with Optuna (studies/ppo__BatchReactor-v0.yml)
#
# Budget: n_timesteps is the full leaderboard's training budget per seed, in env steps (control
# steps, summed over the n_envs copies); the quick leaderboard's is in quick.yml (so that this
# file loads in rl-zoo3 as it is). Changing any value here changes the leaderboard: bump the
# version line and say why.
#
# BatchReactor-v0: 20 steps per episode, reward = increase of x2, return = J in [0, 0.5733]. The
# return must equal the objective, so gamma is close to 1 (0.999: the last reward of an episode
# is weighted 0.981). Observations (x1, x2, t) lie in [0, 1]; VecNormalize standardises them
# (observations only: the reward stays the objective's increment).
ocp_envs/BatchReactor-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 30 trials: trial 26, value 0.571797 against 0.567951 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__BatchReactor-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 64
  batch_size: 64
  n_epochs: 20
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: 0.00069
  ent_coef: 0.0001
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

ocp_envs/HydraulicRigSine10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 8 trials: trial 6, value -4.9726 against -30.8149 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__HydraulicRigSine10ms-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 256
  batch_size: 64
  n_epochs: 20
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 0.00037
  ent_coef: 0.001
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))"

ocp_envs/TruckRideComfort10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 8 trials: trial 2, value -0.0812122 against -7.70689 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__TruckRideComfort10ms-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.95
  learning_rate: !!float 1.7e-5
  ent_coef: 0.001
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))"

ocp_envs/HydraulicRigSine-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 8 trials: trial 2, value -1372.47 against -23097.7 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__HydraulicRigSine-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.95
  learning_rate: !!float 1.7e-5
  ent_coef: 0.001
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))"

ocp_envs/HydraulicRigSeismic-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 8 trials: trial 5, value -3535.82 against -65611.4 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__HydraulicRigSeismic-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 256
  batch_size: 128
  n_epochs: 5
  gamma: 0.9999
  gae_lambda: 0.95
  learning_rate: !!float 4.4e-5
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))"

ocp_envs/TruckRideComfort-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 20000 env steps per run, 2 training
  # seed(s), 8 trials: trial 2, value -0.0746108 against -0.758579 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/ppo__TruckRideComfort-v0.yml
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.95
  learning_rate: !!float 1.7e-5
  ent_coef: 0.001
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))"

# For envs without an entry of their own: SB3's defaults for continuous control, gamma near 1.
default:
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: true
  n_steps: 512
  batch_size: 64
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# SAC hyperparameters of ocp-envs (stable-baselines3), rl-zoo3 layout: top-level key = env id.
# version: 7 (2026-12-22)
# version 7: ocp_envs/TruckRideComfort-v0 tuned with Optuna (studies/sac__TruckRideComfort-v0.yml)
# version 6: ocp_envs/HydraulicRigSeismic-v0 tuned with Optuna (studies/sac__HydraulicRigSeismic-v0.yml)
# version 5: ocp_envs/HydraulicRigSine-v0 tuned with Optuna (studies/sac__HydraulicRigSine-v0.yml)
# version 4: ocp_envs/TruckRideComfort10ms-v0 tuned with Optuna (studies/sac__TruckRideComfort10ms-v0.yml)
# version 3: ocp_envs/HydraulicRigSine10ms-v0 tuned with Optuna (studies/sac__HydraulicRigSine10ms-v0.yml)
# version 2: ocp_envs/BatchReactor-v0 tuned with Optuna (studies/sac__BatchReactor-v0.yml)
#
# Budget: n_timesteps is the full leaderboard's training budget per seed, in env steps (control
# steps); the quick leaderboard's is in quick.yml (so that this file loads in rl-zoo3 as it is).
# Changing any value here changes the leaderboard: bump the version line and say why.
#
# BatchReactor-v0: 20 steps per episode, reward = increase of x2, return = J in [0, 0.5733];
# gamma close to 1 so that the return is the objective. The rewards are small (about 0.03 a
# step), so the entropy coefficient starts at 0.01 (SB3's 'auto' starts at 1 and drowns them:
# J = 0.50 instead of 0.57 after 5000 steps).
ocp_envs/BatchReactor-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 5000 env steps per run, 2 training seed(s),
  # 24 trials: trial 18, value 0.572453 against 0.562655 for the entry before (trial 0). Study:
  # baselines/rl/hyperparams/studies/sac__BatchReactor-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.0013
  buffer_size: 100000
  learning_starts: 100
  batch_size: 64
  tau: 0.02
  gamma: 0.9999
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto_0.01'
  policy_kwargs: "dict(net_arch=[256, 256])"

ocp_envs/HydraulicRigSine10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 3, value -1261.7 against -3246.42 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/sac__HydraulicRigSine10ms-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 1.2e-5
  buffer_size: 300000
  learning_starts: 100
  batch_size: 64
  tau: 0.02
  gamma: 0.99
  train_freq: 2
  gradient_steps: 2
  ent_coef: 'auto_0.001'
  policy_kwargs: "dict(net_arch=[256, 256])"

ocp_envs/TruckRideComfort10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -0.0686154 against -0.090827 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/sac__TruckRideComfort10ms-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 2e-5
  buffer_size: 300000
  learning_starts: 250
  batch_size: 256
  tau: 0.005
  gamma: 0.9999
  train_freq: 4
  gradient_steps: 4
  ent_coef: 'auto_0.1'
  policy_kwargs: "dict(net_arch=[64, 64])"

ocp_envs/HydraulicRigSine-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 3, value -1176.72 against -72243.1 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/sac__HydraulicRigSine-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 1.2e-5
  buffer_size: 300000
  learning_starts: 100
  batch_size: 64
  tau: 0.02
  gamma: 0.99
  train_freq: 2
  gradient_steps: 2
  ent_coef: 'auto_0.001'
  policy_kwargs: "dict(net_arch=[256, 256])"

ocp_envs/HydraulicRigSeismic-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 3, value -5270.39 against -384219 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/sac__HydraulicRigSeismic-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 1.2e-5
  buffer_size: 300000
  learning_starts: 100
  batch_size: 64
  tau: 0.02
  gamma: 0.99
  train_freq: 2
  gradient_steps: 2
  ent_coef: 'auto_0.001'
  policy_kwargs: "dict(net_arch=[256, 256])"

ocp_envs/TruckRideComfort-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -0.116275 against -0.831724 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/sac__TruckRideComfort-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 2e-5
  buffer_size: 300000
  learning_starts: 250
  batch_size: 256
  tau: 0.005
  gamma: 0.9999
  train_freq: 4
  gradient_steps: 4
  ent_coef: 'auto_0.1'
  policy_kwargs: "dict(net_arch=[64, 64])"

# For envs without an entry of their own: rl-zoo3's usual SAC set-up, gamma near 1.
default:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.999
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256])"

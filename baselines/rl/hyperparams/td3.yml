# TD3 hyperparameters of ocp-envs (stable-baselines3), rl-zoo3 layout: top-level key = env id.
# version: 7 (2026-12-22)
# version 7: ocp_envs/TruckRideComfort-v0 tuned with Optuna (studies/td3__TruckRideComfort-v0.yml)
# version 6: ocp_envs/HydraulicRigSeismic-v0 tuned with Optuna (studies/td3__HydraulicRigSeismic-v0.yml)
# version 5: ocp_envs/HydraulicRigSine-v0 tuned with Optuna (studies/td3__HydraulicRigSine-v0.yml)
# version 4: ocp_envs/TruckRideComfort10ms-v0 tuned with Optuna (studies/td3__TruckRideComfort10ms-v0.yml)
# version 3: ocp_envs/HydraulicRigSine10ms-v0 tuned with Optuna (studies/td3__HydraulicRigSine10ms-v0.yml)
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

ocp_envs/HydraulicRigSine10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 3, value -1931.37 against -14739.9 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/td3__HydraulicRigSine10ms-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.00046
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  tau: 0.01
  gamma: 0.995
  train_freq: 2
  gradient_steps: 2
  noise_type: 'normal'
  noise_std: 0.062
  policy_kwargs: "dict(net_arch=[128, 128])"

ocp_envs/TruckRideComfort10ms-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -0.0726914 against -0.1176 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/td3__TruckRideComfort10ms-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.0013
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 64
  tau: 0.05
  gamma: 0.99
  train_freq: 4
  gradient_steps: 4
  noise_type: 'normal'
  noise_std: 0.14
  policy_kwargs: "dict(net_arch=[32, 32])"

ocp_envs/HydraulicRigSine-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -2030.57 against -6919.98 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/td3__HydraulicRigSine-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.0013
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 64
  tau: 0.05
  gamma: 0.99
  train_freq: 4
  gradient_steps: 4
  noise_type: 'normal'
  noise_std: 0.14
  policy_kwargs: "dict(net_arch=[32, 32])"

ocp_envs/HydraulicRigSeismic-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -4672.39 against -1.08658e+06 for the entry before (trial
  # 0). Study: baselines/rl/hyperparams/studies/td3__HydraulicRigSeismic-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.0013
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 64
  tau: 0.05
  gamma: 0.99
  train_freq: 4
  gradient_steps: 4
  noise_type: 'normal'
  noise_std: 0.14
  policy_kwargs: "dict(net_arch=[32, 32])"

ocp_envs/TruckRideComfort-v0:
  # Tuned with Optuna (TPE; baselines/rl/tuning.py) at 10000 env steps per run on sbx, 2 training
  # seed(s), 6 trials: trial 2, value -0.22282 against -57.8444 for the entry before (trial 0).
  # Study: baselines/rl/hyperparams/studies/td3__TruckRideComfort-v0.yml
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: 0.0013
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 64
  tau: 0.05
  gamma: 0.99
  train_freq: 4
  gradient_steps: 4
  noise_type: 'normal'
  noise_std: 0.14
  policy_kwargs: "dict(net_arch=[32, 32])"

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

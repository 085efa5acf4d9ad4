# Optuna study of TD3 on ocp_envs/HydraulicRigSine-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/HydraulicRigSine-v0
algo: td3
study_name: td3__HydraulicRigSine-v0
storage: runs/tuning/td3__HydraulicRigSine-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/td3.yml
  entry: default
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 6
  this_call: 6
  complete: 5
  pruned: 1
  interrupted_marked_failed_this_call: 0
train_steps_per_run: 10000
backend: sbx
train_seeds:
- 100
- 101
eval_seeds:
- 2000
- 2001
- 2002
- 2003
- 2004
env_kwargs:
  duration: 1.0
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign -1, minimised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: -6919.976335440593
  mean_objective: 6919.976335440593
  per_seed_values:
  - -1335.448349065316
  - -12504.50432181587
  infeasible_episodes: 0
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 1000
    train_freq: 1
    noise_std: 0.1
    net_width: 256
  hyperparams: {}
best:
  trial: 2
  value: -2030.5714502588776
  mean_objective: 2030.5714502588776
  per_seed_values:
  - -2808.8737573226813
  - -1252.269143195074
  infeasible_episodes: 0
  params:
    learning_rate: 0.0013490407285419112
    batch_size: 64
    gamma: 0.99
    tau: 0.05
    learning_starts: 2000
    train_freq: 4
    noise_std: 0.13773502369135726
    net_width: 32
  hyperparams:
    learning_rate: 0.0013
    batch_size: 64
    gamma: 0.99
    tau: 0.05
    learning_starts: 2000
    train_freq: 4
    gradient_steps: 4
    noise_std: 0.14
    policy_kwargs: dict(net_arch=[32, 32])
written: true
written_why: 'trial 2 beats the current entry (trial 0): -2030.57 > -6919.98'
search_space:
  learning_rate:
    type: log-uniform
    low: 1.0e-05
    high: 0.003
    significant_digits: 2
  batch_size:
    type: categorical
    choices:
    - 64
    - 128
    - 256
    - 512
  gamma:
    type: categorical
    choices:
    - 0.98
    - 0.99
    - 0.995
    - 0.999
    - 0.9999
  tau:
    type: categorical
    choices:
    - 0.001
    - 0.005
    - 0.01
    - 0.02
    - 0.05
  learning_starts:
    type: categorical
    choices:
    - 100
    - 250
    - 500
    - 1000
    - 2000
  train_freq:
    type: categorical
    choices:
    - 1
    - 2
    - 4
    - 8
  noise_std:
    type: log-uniform
    low: 0.02
    high: 0.5
    significant_digits: 2
  net_width:
    type: categorical
    choices:
    - 32
    - 64
    - 128
    - 256
core_seconds: 570.9
core_hours: 0.159
torch_threads: 1
optuna_version: 5.1.0
versions:
  python: 3.11.7
  ocp-envs: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  casadi: 3.8.2
  gymnasium: 1.4.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
created: '2026-12-22T07:02:52Z'
this_call_started: '2026-12-22T07:02:52Z'
date: '2026-12-22T07:12:31Z'
git_revision: 6e137d5eb1bc0565e917e9efc17c9f21fc904c8c-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -6919.976335440593
  mean_objective: 6919.976335440593
  infeasible_episodes: 0
  core_seconds: 202.74
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 1000
    train_freq: 1
    noise_std: 0.1
    net_width: 256
- number: 1
  state: complete
  value: -10860.313575168417
  mean_objective: 10860.313575168417
  infeasible_episodes: 0
  core_seconds: 121.04
  params:
    learning_rate: 0.00021219958513921884
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    noise_std: 0.03433497402381089
    net_width: 128
  hyperparams:
    learning_rate: 0.00021
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    gradient_steps: 8
    noise_std: 0.034
    policy_kwargs: dict(net_arch=[128, 128])
- number: 2
  state: complete
  value: -2030.5714502588776
  mean_objective: 2030.5714502588776
  infeasible_episodes: 0
  core_seconds: 30.95
  params:
    learning_rate: 0.0013490407285419112
    batch_size: 64
    gamma: 0.99
    tau: 0.05
    learning_starts: 2000
    train_freq: 4
    noise_std: 0.13773502369135726
    net_width: 32
  hyperparams:
    learning_rate: 0.0013
    batch_size: 64
    gamma: 0.99
    tau: 0.05
    learning_starts: 2000
    train_freq: 4
    gradient_steps: 4
    noise_std: 0.14
    policy_kwargs: dict(net_arch=[32, 32])
- number: 3
  state: complete
  value: -5446.777624952128
  mean_objective: 5446.777624952128
  infeasible_episodes: 0
  core_seconds: 74.67
  params:
    learning_rate: 0.0004602867242724346
    batch_size: 256
    gamma: 0.995
    tau: 0.01
    learning_starts: 2000
    train_freq: 2
    noise_std: 0.06177422449191579
    net_width: 128
  hyperparams:
    learning_rate: 0.00046
    batch_size: 256
    gamma: 0.995
    tau: 0.01
    learning_starts: 2000
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.062
    policy_kwargs: dict(net_arch=[128, 128])
- number: 4
  state: complete
  value: -238719.4962382646
  mean_objective: 117271.51948808163
  infeasible_episodes: 10
  core_seconds: 103.74
  params:
    learning_rate: 0.0002640949505872778
    batch_size: 512
    gamma: 0.999
    tau: 0.005
    learning_starts: 250
    train_freq: 4
    noise_std: 0.48282783460692286
    net_width: 128
  hyperparams:
    learning_rate: 0.00026
    batch_size: 512
    gamma: 0.999
    tau: 0.005
    learning_starts: 250
    train_freq: 4
    gradient_steps: 4
    noise_std: 0.48
    policy_kwargs: dict(net_arch=[128, 128])
- number: 5
  state: pruned
  last_intermediate_value: -36377.05441428029
  infeasible_episodes: 5
  core_seconds: 37.79
  params:
    learning_rate: 0.0008800701083591429
    batch_size: 512
    gamma: 0.98
    tau: 0.01
    learning_starts: 250
    train_freq: 2
    noise_std: 0.0480355120403381
    net_width: 64
  hyperparams:
    learning_rate: 0.00088
    batch_size: 512
    gamma: 0.98
    tau: 0.01
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.048
    policy_kwargs: dict(net_arch=[64, 64])

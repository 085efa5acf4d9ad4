# Optuna study of TD3 on ocp_envs/TruckRideComfort-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/TruckRideComfort-v0
algo: td3
study_name: td3__TruckRideComfort-v0
storage: runs/tuning/td3__TruckRideComfort-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/td3.yml
  entry: default
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 6
  this_call: 6
  complete: 6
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
  substeps: 1
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign -1, minimised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: -57.84441388363765
  mean_objective: 25.797075219235698
  per_seed_values:
  - -12.246668906482885
  - -103.44215886079242
  infeasible_episodes: 6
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
  value: -0.22282030061669345
  mean_objective: 0.22282030061669345
  per_seed_values:
  - -0.22614652065744836
  - -0.2194940805759385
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
written_why: 'trial 2 beats the current entry (trial 0): -0.22282 > -57.8444'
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
core_seconds: 1033.1
core_hours: 0.287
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
created: '2026-12-22T07:16:13Z'
this_call_started: '2026-12-22T07:16:13Z'
date: '2026-12-22T07:30:35Z'
git_revision: 6e137d5eb1bc0565e917e9efc17c9f21fc904c8c-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -57.84441388363765
  mean_objective: 25.797075219235698
  infeasible_episodes: 6
  core_seconds: 262.65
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
  value: -0.7559627399459521
  mean_objective: 0.7559627399459521
  infeasible_episodes: 0
  core_seconds: 138.87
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
  value: -0.22282030061669345
  mean_objective: 0.22282030061669345
  infeasible_episodes: 0
  core_seconds: 43.99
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
  value: -2.6582592903023614
  mean_objective: 0.595078027977207
  infeasible_episodes: 2
  core_seconds: 157.29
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
  value: -0.8838859066606053
  mean_objective: 0.8838859066606053
  infeasible_episodes: 0
  core_seconds: 252.45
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
  state: complete
  value: -0.4074954094686093
  mean_objective: 0.4074954094686093
  infeasible_episodes: 0
  core_seconds: 177.88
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

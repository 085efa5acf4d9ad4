# Optuna study of SAC on ocp_envs/HydraulicRigSine-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/HydraulicRigSine-v0
algo: sac
study_name: sac__HydraulicRigSine-v0
storage: runs/tuning/sac__HydraulicRigSine-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/sac.yml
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
  value: -72243.06879649403
  mean_objective: 34476.8970979733
  per_seed_values:
  - -133266.95954657168
  - -11219.178046416382
  infeasible_episodes: 5
  params:
    learning_rate: 0.0003
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 1000
    train_freq: 1
    ent_coef: auto
    net_width: 256
  hyperparams: {}
best:
  trial: 3
  value: -1176.7220600328294
  mean_objective: 1176.7220600328294
  per_seed_values:
  - -1126.6348627540299
  - -1226.809257311629
  infeasible_episodes: 0
  params:
    learning_rate: 1.1897515111763341e-05
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    ent_coef: auto_0.001
    net_width: 256
  hyperparams:
    learning_rate: 1.2e-05
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[256, 256])
written: true
written_why: 'trial 3 beats the current entry (trial 0): -1176.72 > -72243.1'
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
  ent_coef:
    type: categorical
    choices:
    - auto
    - auto_0.1
    - auto_0.01
    - auto_0.001
  net_width:
    type: categorical
    choices:
    - 32
    - 64
    - 128
    - 256
core_seconds: 861.7
core_hours: 0.239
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
created: '2026-12-22T06:22:58Z'
this_call_started: '2026-12-22T06:22:58Z'
date: '2026-12-22T06:48:27Z'
git_revision: cd2c634d5e776f85aa1e8c5e2706fcd313f7cb8e
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -72243.06879649403
  mean_objective: 34476.8970979733
  infeasible_episodes: 5
  core_seconds: 281.94
  params:
    learning_rate: 0.0003
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 1000
    train_freq: 1
    ent_coef: auto
    net_width: 256
- number: 1
  state: complete
  value: -8107.704090552355
  mean_objective: 7558.970412643339
  infeasible_episodes: 5
  core_seconds: 176.72
  params:
    learning_rate: 0.00021219958513921884
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    ent_coef: auto_0.001
    net_width: 128
  hyperparams:
    learning_rate: 0.00021
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[128, 128])
- number: 2
  state: complete
  value: -208701.8133376248
  mean_objective: 96888.66204921562
  infeasible_episodes: 5
  core_seconds: 95.17
  params:
    learning_rate: 2.0195513591486687e-05
    batch_size: 256
    gamma: 0.9999
    tau: 0.005
    learning_starts: 250
    train_freq: 4
    ent_coef: auto_0.1
    net_width: 64
  hyperparams:
    learning_rate: 2.0e-05
    batch_size: 256
    gamma: 0.9999
    tau: 0.005
    learning_starts: 250
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.1
    policy_kwargs: dict(net_arch=[64, 64])
- number: 3
  state: complete
  value: -1176.7220600328294
  mean_objective: 1176.7220600328294
  infeasible_episodes: 0
  core_seconds: 140.35
  params:
    learning_rate: 1.1897515111763341e-05
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    ent_coef: auto_0.001
    net_width: 256
  hyperparams:
    learning_rate: 1.2e-05
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[256, 256])
- number: 4
  state: complete
  value: -245059.41425629036
  mean_objective: 122917.63175966605
  infeasible_episodes: 5
  core_seconds: 115.21
  params:
    learning_rate: 0.00030757095707160714
    batch_size: 128
    gamma: 0.995
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    ent_coef: auto_0.1
    net_width: 64
  hyperparams:
    learning_rate: 0.00031
    batch_size: 128
    gamma: 0.995
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto_0.1
    policy_kwargs: dict(net_arch=[64, 64])
- number: 5
  state: pruned
  last_intermediate_value: -9877.764643667013
  infeasible_episodes: 0
  core_seconds: 52.34
  params:
    learning_rate: 0.0019404891192316448
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 64
  hyperparams:
    learning_rate: 0.0019
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[64, 64])

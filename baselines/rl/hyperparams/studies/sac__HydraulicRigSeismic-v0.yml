# Optuna study of SAC on ocp_envs/HydraulicRigSeismic-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/HydraulicRigSeismic-v0
algo: sac
study_name: sac__HydraulicRigSeismic-v0
storage: runs/tuning/sac__HydraulicRigSeismic-v0.sqlite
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
  duration: 2.0
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign -1, minimised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: -384219.4902441581
  mean_objective: 177723.82899108194
  per_seed_values:
  - -731187.4021450526
  - -37251.57834326358
  infeasible_episodes: 9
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
  value: -5270.388581364703
  mean_objective: 5270.388581364703
  per_seed_values:
  - -7060.48113286952
  - -3480.296029859887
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
written_why: 'trial 3 beats the current entry (trial 0): -5270.39 > -384219'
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
core_seconds: 641.4
core_hours: 0.178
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
created: '2026-12-22T06:48:39Z'
this_call_started: '2026-12-22T06:48:39Z'
date: '2026-12-22T07:01:59Z'
git_revision: cd2c634d5e776f85aa1e8c5e2706fcd313f7cb8e-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -384219.4902441581
  mean_objective: 177723.82899108194
  infeasible_episodes: 9
  core_seconds: 243.44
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
  value: -176440.386568452
  mean_objective: 93476.11169218132
  infeasible_episodes: 7
  core_seconds: 129.29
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
  value: -53819.874896098816
  mean_objective: 36426.8380768721
  infeasible_episodes: 5
  core_seconds: 57.83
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
  value: -5270.388581364703
  mean_objective: 5270.388581364703
  infeasible_episodes: 0
  core_seconds: 102.96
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
  value: -14577.047313256788
  mean_objective: 9614.235595642976
  infeasible_episodes: 2
  core_seconds: 65.57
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
  last_intermediate_value: -80743.92968689972
  infeasible_episodes: 4
  core_seconds: 42.36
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

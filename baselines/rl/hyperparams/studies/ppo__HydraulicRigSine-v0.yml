# Optuna study of PPO on ocp_envs/HydraulicRigSine-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/HydraulicRigSine-v0
algo: ppo
study_name: ppo__HydraulicRigSine-v0
storage: runs/tuning/ppo__HydraulicRigSine-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/ppo.yml
  entry: default
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 8
  this_call: 8
  complete: 7
  pruned: 1
  interrupted_marked_failed_this_call: 0
train_steps_per_run: 20000
backend: sb3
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
  value: -23097.730807303178
  mean_objective: 18912.446328632876
  per_seed_values:
  - -585.1245528161643
  - -45610.33706179019
  infeasible_episodes: 5
  params:
    learning_rate: 0.0003
    batch_size: 64
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    net_width: 64
  hyperparams: {}
best:
  trial: 2
  value: -1372.4721582632208
  mean_objective: 1372.4721582632208
  per_seed_values:
  - -1249.9918100169857
  - -1494.9525065094558
  infeasible_episodes: 0
  params:
    learning_rate: 1.743226939636075e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 1.7e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
written: true
written_why: 'trial 2 beats the current entry (trial 0): -1372.47 > -23097.7'
search_space:
  learning_rate:
    type: log-uniform
    low: 1.0e-05
    high: 0.003
    significant_digits: 2
  batch_size:
    type: categorical
    choices:
    - 32
    - 64
    - 128
    - 256
  n_steps:
    type: categorical
    choices:
    - 64
    - 128
    - 256
    - 512
    - 1024
  n_epochs:
    type: categorical
    choices:
    - 5
    - 10
    - 20
  gamma:
    type: categorical
    choices:
    - 0.98
    - 0.99
    - 0.995
    - 0.999
    - 0.9999
  ent_coef:
    type: categorical
    choices:
    - 0.0
    - 0.0001
    - 0.001
    - 0.01
  net_width:
    type: categorical
    choices:
    - 32
    - 64
    - 128
    - 256
core_seconds: 340.1
core_hours: 0.094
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
created: '2026-12-22T04:09:55Z'
this_call_started: '2026-12-22T04:09:55Z'
date: '2026-12-22T04:16:41Z'
git_revision: db50db933e4aca721b94b94abc59198030563c18-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -23097.730807303178
  mean_objective: 18912.446328632876
  infeasible_episodes: 5
  core_seconds: 31.21
  params:
    learning_rate: 0.0003
    batch_size: 64
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    net_width: 64
- number: 1
  state: complete
  value: -5677.592379124955
  mean_objective: 5677.592379124955
  infeasible_episodes: 0
  core_seconds: 29.46
  params:
    learning_rate: 0.00021219958513921884
    batch_size: 256
    n_steps: 512
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.01
    net_width: 64
  hyperparams:
    learning_rate: 0.00021
    batch_size: 256
    n_steps: 512
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.01
    policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))
- number: 2
  state: complete
  value: -1372.4721582632208
  mean_objective: 1372.4721582632208
  infeasible_episodes: 0
  core_seconds: 17.89
  params:
    learning_rate: 1.743226939636075e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 1.7e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 3
  state: complete
  value: -7186.70361973775
  mean_objective: 7186.70361973775
  infeasible_episodes: 0
  core_seconds: 46.36
  params:
    learning_rate: 1.796835827080278e-05
    batch_size: 64
    n_steps: 64
    n_epochs: 10
    gamma: 0.98
    ent_coef: 0.0
    net_width: 256
  hyperparams:
    learning_rate: 1.8e-05
    batch_size: 64
    n_steps: 64
    n_epochs: 10
    gamma: 0.98
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 4
  state: complete
  value: -10107.38090454052
  mean_objective: 10107.38090454052
  infeasible_episodes: 0
  core_seconds: 103.5
  params:
    learning_rate: 0.0001034279755321663
    batch_size: 32
    n_steps: 256
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.001
    net_width: 256
  hyperparams:
    learning_rate: 0.0001
    batch_size: 32
    n_steps: 256
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 5
  state: pruned
  last_intermediate_value: -17508.537293191755
  infeasible_episodes: 5
  core_seconds: 8.07
  params:
    learning_rate: 4.387371797618255e-05
    batch_size: 128
    n_steps: 256
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 4.4e-05
    batch_size: 128
    n_steps: 256
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    policy_kwargs: dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 6
  state: complete
  value: -173881.67171983613
  mean_objective: 84472.31062098687
  infeasible_episodes: 5
  core_seconds: 51.04
  params:
    learning_rate: 0.00036530238595806886
    batch_size: 64
    n_steps: 256
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.001
    net_width: 128
  hyperparams:
    learning_rate: 0.00037
    batch_size: 64
    n_steps: 256
    n_epochs: 20
    gamma: 0.98
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 7
  state: complete
  value: -4579.30112799047
  mean_objective: 4579.30112799047
  infeasible_episodes: 0
  core_seconds: 52.53
  params:
    learning_rate: 0.0005325223953779578
    batch_size: 32
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 0.00053
    batch_size: 32
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))

# Optuna study of SAC on ocp_envs/BatchReactor-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/BatchReactor-v0
algo: sac
study_name: sac__BatchReactor-v0
storage: runs/tuning/sac__BatchReactor-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/sac.yml
  entry: ocp_envs/BatchReactor-v0
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 24
  this_call: 24
  complete: 15
  pruned: 9
  interrupted_marked_failed_this_call: 0
train_steps_per_run: 5000
train_seeds:
- 100
- 101
eval_seeds:
- 2000
- 2001
- 2002
- 2003
- 2004
env_kwargs: {}
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign +1, maximised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: 0.5626554397290723
  mean_objective: 0.5626554397290723
  per_seed_values:
  - 0.554085857580701
  - 0.5712250218774436
  infeasible_episodes: 0
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.01
    learning_starts: 500
    train_freq: 1
    ent_coef: auto_0.01
    net_width: 64
  hyperparams: {}
best:
  trial: 18
  value: 0.5724531934877568
  mean_objective: 0.5724531934877568
  per_seed_values:
  - 0.5723444050375818
  - 0.5725619819379317
  infeasible_episodes: 0
  params:
    learning_rate: 0.0013269058231997737
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0013
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
written: true
written_why: 'trial 18 beats the current entry (trial 0): 0.572453 > 0.562655'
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
core_seconds: 1854.7
core_hours: 0.515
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
created: '2026-12-15T16:16:13Z'
this_call_started: '2026-12-15T16:16:13Z'
date: '2026-12-15T16:48:06Z'
git_revision: af849f2b1e8454e7fc8f6dc0bde72666716cc549-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: 0.5626554397290723
  mean_objective: 0.5626554397290723
  infeasible_episodes: 0
  core_seconds: 49.39
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.01
    learning_starts: 500
    train_freq: 1
    ent_coef: auto_0.01
    net_width: 64
- number: 1
  state: complete
  value: 0.5716066131538395
  mean_objective: 0.5716066131538395
  infeasible_episodes: 0
  core_seconds: 75.22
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
  value: 0.4579086221375772
  mean_objective: 0.4579086221375772
  infeasible_episodes: 0
  core_seconds: 47.89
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
  value: 0.5586650330395464
  mean_objective: 0.5586650330395464
  infeasible_episodes: 0
  core_seconds: 69.26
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
  value: 0.4962426229081742
  mean_objective: 0.4962426229081742
  infeasible_episodes: 0
  core_seconds: 45.01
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
  state: complete
  value: 0.5721217218016024
  mean_objective: 0.5721217218016024
  infeasible_episodes: 0
  core_seconds: 54.97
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
- number: 6
  state: complete
  value: 0.5585378277970323
  mean_objective: 0.5585378277970323
  infeasible_episodes: 0
  core_seconds: 68.53
  params:
    learning_rate: 0.00022557129241494096
    batch_size: 512
    gamma: 0.98
    tau: 0.01
    learning_starts: 1000
    train_freq: 8
    ent_coef: auto_0.001
    net_width: 128
  hyperparams:
    learning_rate: 0.00023
    batch_size: 512
    gamma: 0.98
    tau: 0.01
    learning_starts: 1000
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[128, 128])
- number: 7
  state: pruned
  last_intermediate_value: 0.4340573649595644
  infeasible_episodes: 0
  core_seconds: 30.29
  params:
    learning_rate: 3.125260154267255e-05
    batch_size: 256
    gamma: 0.99
    tau: 0.001
    learning_starts: 250
    train_freq: 2
    ent_coef: auto_0.1
    net_width: 128
  hyperparams:
    learning_rate: 3.1e-05
    batch_size: 256
    gamma: 0.99
    tau: 0.001
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto_0.1
    policy_kwargs: dict(net_arch=[128, 128])
- number: 8
  state: pruned
  last_intermediate_value: 0.4685154216894044
  infeasible_episodes: 0
  core_seconds: 17.63
  params:
    learning_rate: 0.00022151576876261328
    batch_size: 64
    gamma: 0.9999
    tau: 0.001
    learning_starts: 500
    train_freq: 8
    ent_coef: auto_0.001
    net_width: 64
  hyperparams:
    learning_rate: 0.00022
    batch_size: 64
    gamma: 0.9999
    tau: 0.001
    learning_starts: 500
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[64, 64])
- number: 9
  state: pruned
  last_intermediate_value: 0.467482744234646
  infeasible_episodes: 0
  core_seconds: 15.79
  params:
    learning_rate: 2.294249139647401e-05
    batch_size: 128
    gamma: 0.99
    tau: 0.01
    learning_starts: 1000
    train_freq: 2
    ent_coef: auto
    net_width: 32
  hyperparams:
    learning_rate: 2.3e-05
    batch_size: 128
    gamma: 0.99
    tau: 0.01
    learning_starts: 1000
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto
    policy_kwargs: dict(net_arch=[32, 32])
- number: 10
  state: complete
  value: 0.5695633800730586
  mean_objective: 0.5695633800730586
  infeasible_episodes: 0
  core_seconds: 57.16
  params:
    learning_rate: 0.0003198346273635422
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 64
  hyperparams:
    learning_rate: 0.00032
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[64, 64])
- number: 11
  state: pruned
  last_intermediate_value: 0.5223571666045782
  infeasible_episodes: 0
  core_seconds: 16.77
  params:
    learning_rate: 0.00010287907483390027
    batch_size: 64
    gamma: 0.999
    tau: 0.02
    learning_starts: 100
    train_freq: 8
    ent_coef: auto_0.001
    net_width: 32
  hyperparams:
    learning_rate: 0.0001
    batch_size: 64
    gamma: 0.999
    tau: 0.02
    learning_starts: 100
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[32, 32])
- number: 12
  state: complete
  value: 0.571247129308189
  mean_objective: 0.571247129308189
  infeasible_episodes: 0
  core_seconds: 84.44
  params:
    learning_rate: 0.0015153858959640377
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 100
    train_freq: 8
    ent_coef: auto_0.001
    net_width: 128
  hyperparams:
    learning_rate: 0.0015
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 100
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[128, 128])
- number: 13
  state: pruned
  last_intermediate_value: 0.4515938425522387
  infeasible_episodes: 0
  core_seconds: 84.4
  params:
    learning_rate: 0.0004791461421327913
    batch_size: 512
    gamma: 0.98
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    ent_coef: auto
    net_width: 256
  hyperparams:
    learning_rate: 0.00048
    batch_size: 512
    gamma: 0.98
    tau: 0.02
    learning_starts: 500
    train_freq: 8
    gradient_steps: 8
    ent_coef: auto
    policy_kwargs: dict(net_arch=[256, 256])
- number: 14
  state: complete
  value: 0.5723442399446906
  mean_objective: 0.5723442399446906
  infeasible_episodes: 0
  core_seconds: 190.44
  params:
    learning_rate: 0.0009141378224188075
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.00091
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 15
  state: complete
  value: 0.5723020197306055
  mean_objective: 0.5723020197306055
  infeasible_episodes: 0
  core_seconds: 189.48
  params:
    learning_rate: 0.0021819908215965143
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0022
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 16
  state: complete
  value: 0.5714590674772554
  mean_objective: 0.5714590674772554
  infeasible_episodes: 0
  core_seconds: 173.78
  params:
    learning_rate: 0.0007435328679592081
    batch_size: 512
    gamma: 0.995
    tau: 0.01
    learning_starts: 250
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.00074
    batch_size: 512
    gamma: 0.995
    tau: 0.01
    learning_starts: 250
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 17
  state: complete
  value: 0.5722937585457083
  mean_objective: 0.5722937585457083
  infeasible_episodes: 0
  core_seconds: 180.79
  params:
    learning_rate: 0.002589249224836357
    batch_size: 512
    gamma: 0.999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0026
    batch_size: 512
    gamma: 0.999
    tau: 0.01
    learning_starts: 100
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 18
  state: complete
  value: 0.5724531934877568
  mean_objective: 0.5724531934877568
  infeasible_episodes: 0
  core_seconds: 78.38
  params:
    learning_rate: 0.0013269058231997737
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0013
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 19
  state: pruned
  last_intermediate_value: 0.5688298016212149
  infeasible_episodes: 0
  core_seconds: 38.48
  params:
    learning_rate: 0.000744830595432479
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.00074
    batch_size: 64
    gamma: 0.99
    tau: 0.02
    learning_starts: 100
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 20
  state: pruned
  last_intermediate_value: 0.5510306718563417
  infeasible_episodes: 0
  core_seconds: 21.53
  params:
    learning_rate: 9.192266235535624e-05
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 2000
    train_freq: 4
    ent_coef: auto_0.01
    net_width: 256
  hyperparams:
    learning_rate: 9.2e-05
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 2000
    train_freq: 4
    gradient_steps: 4
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[256, 256])
- number: 21
  state: pruned
  last_intermediate_value: 0.5706845544364423
  infeasible_episodes: 0
  core_seconds: 40.33
  params:
    learning_rate: 0.0019857311839264974
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 1
    ent_coef: auto_0.001
    net_width: 256
  hyperparams:
    learning_rate: 0.002
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[256, 256])
- number: 22
  state: pruned
  last_intermediate_value: 0.5700893476324662
  infeasible_episodes: 0
  core_seconds: 20.91
  params:
    learning_rate: 0.0006564775738349388
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    ent_coef: auto_0.01
    net_width: 32
  hyperparams:
    learning_rate: 0.00066
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 100
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto_0.01
    policy_kwargs: dict(net_arch=[32, 32])
- number: 23
  state: complete
  value: 0.5724453056215031
  mean_objective: 0.5724453056215031
  infeasible_episodes: 0
  core_seconds: 203.8
  params:
    learning_rate: 0.001050589421816338
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 2
    ent_coef: auto_0.001
    net_width: 256
  hyperparams:
    learning_rate: 0.0011
    batch_size: 512
    gamma: 0.9999
    tau: 0.01
    learning_starts: 100
    train_freq: 2
    gradient_steps: 2
    ent_coef: auto_0.001
    policy_kwargs: dict(net_arch=[256, 256])

# Optuna study of PPO on ocp_envs/ManutecR3MinEnergy-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/ManutecR3MinEnergy-v0
algo: ppo
study_name: ppo__ManutecR3MinEnergy-v0
storage: runs/tuning/ppo__ManutecR3MinEnergy-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/ppo.yml
  entry: default
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 24
  this_call: 0
  complete: 18
  pruned: 6
  interrupted_marked_failed_this_call: 0
train_steps_per_run: 20000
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
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign -1, minimised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: -1950472.6400201444
  mean_objective: 0.0007393228235651265
  per_seed_values:
  - -1957467.405094631
  - -1943477.8749456578
  infeasible_episodes: 10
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
  trial: 19
  value: -1910826.0848905286
  mean_objective: 0.0015537830213468713
  per_seed_values:
  - -1934410.2367896787
  - -1887241.9329913787
  infeasible_episodes: 10
  params:
    learning_rate: 1.0179530701295696e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    net_width: 32
  hyperparams:
    learning_rate: 1.0e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
written: false
written_why: 'trial 19 beats the current entry (trial 0) but violates the constraints on 10 of 10 episodes:
  an infeasible entry is never written (its value ranks how far the runs miss the constraints, not J)'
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
core_seconds: 436.0
core_hours: 0.121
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
created: '2026-12-15T16:48:10Z'
this_call_started: '2026-12-15T17:02:59Z'
date: '2026-12-15T17:03:00Z'
git_revision: e62e0969ace6c0f0725268729241bbbb50889c95-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: -1950472.6400201444
  mean_objective: 0.0007393228235651265
  infeasible_episodes: 10
  core_seconds: 19.68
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
  value: -1949382.9867232398
  mean_objective: 0.0005372055236706934
  infeasible_episodes: 10
  core_seconds: 14.59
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
  value: -1910854.690099694
  mean_objective: 0.0015523975009949305
  infeasible_episodes: 10
  core_seconds: 11.33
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
  value: -2089311.1730306987
  mean_objective: 0.16440960942447758
  infeasible_episodes: 10
  core_seconds: 26.98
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
  value: -1941259.120591999
  mean_objective: 0.0005421209083627644
  infeasible_episodes: 10
  core_seconds: 72.64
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
  state: complete
  value: -1931493.413193006
  mean_objective: 0.00037357069481216466
  infeasible_episodes: 10
  core_seconds: 12.08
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
  value: -1935213.33572494
  mean_objective: 0.0008961919349379582
  infeasible_episodes: 10
  core_seconds: 34.56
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
  value: -1919017.95819462
  mean_objective: 0.0029401742418415752
  infeasible_episodes: 10
  core_seconds: 31.21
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
- number: 8
  state: pruned
  last_intermediate_value: -2153653.5897379625
  infeasible_episodes: 5
  core_seconds: 9.41
  params:
    learning_rate: 4.8744635778595724e-05
    batch_size: 128
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 4.9e-05
    batch_size: 128
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 9
  state: complete
  value: -5234284.450667944
  mean_objective: 54.101725178536995
  infeasible_episodes: 10
  core_seconds: 20.43
  params:
    learning_rate: 0.001179205762362864
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.0012
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 10
  state: complete
  value: -1911530.596599928
  mean_objective: 0.0015540386071841725
  infeasible_episodes: 10
  core_seconds: 11.58
  params:
    learning_rate: 0.0001573709781101881
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 0.00016
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 11
  state: complete
  value: -1911117.8659411818
  mean_objective: 0.0015479504049838446
  infeasible_episodes: 10
  core_seconds: 10.13
  params:
    learning_rate: 0.00013615310068792742
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 0.00014
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 12
  state: pruned
  last_intermediate_value: -1935279.4560193617
  infeasible_episodes: 5
  core_seconds: 4.72
  params:
    learning_rate: 0.0010972696371636776
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 0.0011
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 13
  state: complete
  value: -1910831.9281005883
  mean_objective: 0.0015526058467157117
  infeasible_episodes: 10
  core_seconds: 11.1
  params:
    learning_rate: 1.178167271563571e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 1.2e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 14
  state: complete
  value: -1910891.2025204035
  mean_objective: 0.0015520773417661135
  infeasible_episodes: 10
  core_seconds: 10.06
  params:
    learning_rate: 2.5296201791070232e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 32
  hyperparams:
    learning_rate: 2.5e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 15
  state: complete
  value: -1943815.02553231
  mean_objective: 0.000809970062234541
  infeasible_episodes: 10
  core_seconds: 40.7
  params:
    learning_rate: 1.3051693102021092e-05
    batch_size: 32
    n_steps: 512
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 256
  hyperparams:
    learning_rate: 1.3e-05
    batch_size: 32
    n_steps: 512
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 16
  state: pruned
  last_intermediate_value: -1953672.4050375205
  infeasible_episodes: 5
  core_seconds: 4.44
  params:
    learning_rate: 1.546811996221591e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.99
    ent_coef: 0.001
    net_width: 64
  hyperparams:
    learning_rate: 1.5e-05
    batch_size: 256
    n_steps: 1024
    n_epochs: 5
    gamma: 0.99
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))
- number: 17
  state: complete
  value: -1931502.9500981693
  mean_objective: 0.00037242100634227887
  infeasible_episodes: 10
  core_seconds: 21.19
  params:
    learning_rate: 3.359519535779165e-05
    batch_size: 64
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.0
    net_width: 128
  hyperparams:
    learning_rate: 3.4e-05
    batch_size: 64
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 18
  state: complete
  value: -1931464.3743256829
  mean_objective: 0.00037294452718087686
  infeasible_episodes: 10
  core_seconds: 21.79
  params:
    learning_rate: 1.0383600212028852e-05
    batch_size: 64
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    net_width: 128
  hyperparams:
    learning_rate: 1.0e-05
    batch_size: 64
    n_steps: 1024
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 19
  state: complete
  value: -1910826.0848905286
  mean_objective: 0.0015537830213468713
  infeasible_episodes: 10
  core_seconds: 10.26
  params:
    learning_rate: 1.0179530701295696e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    net_width: 32
  hyperparams:
    learning_rate: 1.0e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 20
  state: pruned
  last_intermediate_value: -1934431.544575945
  infeasible_episodes: 5
  core_seconds: 4.99
  params:
    learning_rate: 2.3616796988378785e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    net_width: 32
  hyperparams:
    learning_rate: 2.4e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 21
  state: complete
  value: -1943862.3031338195
  mean_objective: 0.0008158147794361863
  infeasible_episodes: 10
  core_seconds: 19.12
  params:
    learning_rate: 2.9553216083593032e-05
    batch_size: 128
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    net_width: 256
  hyperparams:
    learning_rate: 3.0e-05
    batch_size: 128
    n_steps: 512
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 22
  state: pruned
  last_intermediate_value: -1934657.236261158
  infeasible_episodes: 5
  core_seconds: 6.45
  params:
    learning_rate: 6.506479008848712e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 20
    gamma: 0.9999
    ent_coef: 0.0
    net_width: 32
  hyperparams:
    learning_rate: 6.5e-05
    batch_size: 256
    n_steps: 512
    n_epochs: 20
    gamma: 0.9999
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 23
  state: pruned
  last_intermediate_value: -1934492.0928303525
  infeasible_episodes: 5
  core_seconds: 6.54
  params:
    learning_rate: 1.1237458232554871e-05
    batch_size: 128
    n_steps: 256
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    net_width: 32
  hyperparams:
    learning_rate: 1.1e-05
    batch_size: 128
    n_steps: 256
    n_epochs: 10
    gamma: 0.99
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=dict(pi=[32, 32], vf=[32, 32]))

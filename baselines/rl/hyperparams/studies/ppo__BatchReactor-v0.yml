# Optuna study of PPO on ocp_envs/BatchReactor-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/BatchReactor-v0
algo: ppo
study_name: ppo__BatchReactor-v0
storage: runs/tuning/ppo__BatchReactor-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/ppo.yml
  entry: ocp_envs/BatchReactor-v0
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 30
  this_call: 30
  complete: 18
  pruned: 12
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
value: 'maximised: mean over training seeds and evaluation episodes of sign * J (sign +1, maximised objective
  J = info[''objective''] at the end); an infeasible episode (info[''violation''] > 1e-09 at some step)
  scores sign * J - rho * V (rho: the env''s constraint_penalty, V: info[''l1_violation''])'
current_entry:
  trial: 0
  value: 0.5679512026303444
  mean_objective: 0.5679512026303444
  per_seed_values:
  - 0.5684303106246454
  - 0.5674720946360434
  infeasible_episodes: 0
  params:
    learning_rate: 0.0003
    batch_size: 64
    n_steps: 256
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    net_width: 64
  hyperparams: {}
best:
  trial: 26
  value: 0.5717965589905052
  mean_objective: 0.5717965589905052
  per_seed_values:
  - 0.5713195492669685
  - 0.572273568714042
  infeasible_episodes: 0
  params:
    learning_rate: 0.0006881987212177934
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.00069
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
written: true
written_why: 'trial 26 beats the current entry (trial 0): 0.571797 > 0.567951'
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
core_seconds: 524.7
core_hours: 0.146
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
created: '2026-12-15T15:41:15Z'
this_call_started: '2026-12-15T15:41:15Z'
date: '2026-12-15T15:50:44Z'
git_revision: 4a47716a9512242d007966ce94c46aa227c8349b-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: 0.5679512026303444
  mean_objective: 0.5679512026303444
  infeasible_episodes: 0
  core_seconds: 17.26
  params:
    learning_rate: 0.0003
    batch_size: 64
    n_steps: 256
    n_epochs: 10
    gamma: 0.999
    ent_coef: 0.0
    net_width: 64
- number: 1
  state: complete
  value: 0.5473219188102711
  mean_objective: 0.5473219188102711
  infeasible_episodes: 0
  core_seconds: 11.31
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
- number: 2
  state: complete
  value: 0.44865280859542733
  mean_objective: 0.44865280859542733
  infeasible_episodes: 0
  core_seconds: 7.35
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 3
  state: complete
  value: 0.5622544068386526
  mean_objective: 0.5622544068386526
  infeasible_episodes: 0
  core_seconds: 24.0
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 4
  state: complete
  value: 0.5602348558179489
  mean_objective: 0.5602348558179489
  infeasible_episodes: 0
  core_seconds: 68.43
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 5
  state: pruned
  value: 0.5454371678228332
  infeasible_episodes: 0
  core_seconds: 4.27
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 6
  state: complete
  value: 0.5585046523996513
  mean_objective: 0.5585046523996513
  infeasible_episodes: 0
  core_seconds: 30.87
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 7
  state: pruned
  value: 0.545931803717261
  infeasible_episodes: 0
  core_seconds: 12.67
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 8
  state: pruned
  value: 0.5538302407572169
  infeasible_episodes: 0
  core_seconds: 8.04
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 9
  state: complete
  value: 0.5705962490747574
  mean_objective: 0.5705962490747574
  infeasible_episodes: 0
  core_seconds: 15.56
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 10
  state: complete
  value: 0.5647379277919993
  mean_objective: 0.5647379277919993
  infeasible_episodes: 0
  core_seconds: 9.98
  params:
    learning_rate: 0.0011861219177857604
    batch_size: 256
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.0012
    batch_size: 256
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 11
  state: complete
  value: 0.5658677922558648
  mean_objective: 0.5658677922558648
  infeasible_episodes: 0
  core_seconds: 10.34
  params:
    learning_rate: 0.0005932094923300783
    batch_size: 64
    n_steps: 256
    n_epochs: 5
    gamma: 0.999
    ent_coef: 0.0
    net_width: 64
  hyperparams:
    learning_rate: 0.00059
    batch_size: 64
    n_steps: 256
    n_epochs: 5
    gamma: 0.999
    ent_coef: 0.0
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
- number: 12
  state: pruned
  value: 0.5594155103400703
  infeasible_episodes: 0
  core_seconds: 7.56
  params:
    learning_rate: 7.90263895965847e-05
    batch_size: 64
    n_steps: 128
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 7.9e-05
    batch_size: 64
    n_steps: 128
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 13
  state: pruned
  value: 0.49869976076036443
  infeasible_episodes: 0
  core_seconds: 4.81
  params:
    learning_rate: 0.002482581339072273
    batch_size: 64
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    net_width: 32
  hyperparams:
    learning_rate: 0.0025
    batch_size: 64
    n_steps: 1024
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 14
  state: complete
  value: 0.56705292405471
  mean_objective: 0.56705292405471
  infeasible_episodes: 0
  core_seconds: 15.65
  params:
    learning_rate: 0.0001733500724498872
    batch_size: 64
    n_steps: 256
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.0
    net_width: 64
  hyperparams:
    learning_rate: 0.00017
    batch_size: 64
    n_steps: 256
    n_epochs: 10
    gamma: 0.9999
    ent_coef: 0.0
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
- number: 15
  state: complete
  value: 0.5684296376633705
  mean_objective: 0.5684296376633705
  infeasible_episodes: 0
  core_seconds: 11.63
  params:
    learning_rate: 0.0006200150870125195
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.00062
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 16
  state: complete
  value: 0.5674771928513394
  mean_objective: 0.5674771928513394
  infeasible_episodes: 0
  core_seconds: 9.3
  params:
    learning_rate: 0.0007976915547976674
    batch_size: 128
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.0008
    batch_size: 128
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 17
  state: complete
  value: 0.5696779598279935
  mean_objective: 0.5696779598279935
  infeasible_episodes: 0
  core_seconds: 12.88
  params:
    learning_rate: 0.002315560725460919
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.0023
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 18
  state: pruned
  value: 0.5626736609630073
  infeasible_episodes: 0
  core_seconds: 3.93
  params:
    learning_rate: 0.0020679086251074756
    batch_size: 256
    n_steps: 128
    n_epochs: 5
    gamma: 0.98
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.0021
    batch_size: 256
    n_steps: 128
    n_epochs: 5
    gamma: 0.98
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 19
  state: pruned
  value: 0.5653967589898911
  infeasible_episodes: 0
  core_seconds: 5.27
  params:
    learning_rate: 0.00026796858565740733
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    net_width: 32
  hyperparams:
    learning_rate: 0.00027
    batch_size: 64
    n_steps: 64
    n_epochs: 5
    gamma: 0.9999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[32, 32], vf=[32, 32]))
- number: 20
  state: complete
  value: 0.5701417149804908
  mean_objective: 0.5701417149804908
  infeasible_episodes: 0
  core_seconds: 32.05
  params:
    learning_rate: 0.0016248492054088107
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.0016
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 21
  state: complete
  value: 0.5700870050448645
  mean_objective: 0.5700870050448645
  infeasible_episodes: 0
  core_seconds: 40.79
  params:
    learning_rate: 0.0014526634108713917
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0015
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 22
  state: pruned
  value: 0.5642182384221577
  infeasible_episodes: 0
  core_seconds: 20.04
  params:
    learning_rate: 0.002837912825472579
    batch_size: 64
    n_steps: 256
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.0028
    batch_size: 64
    n_steps: 256
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 23
  state: pruned
  value: 0.5554045931010011
  infeasible_episodes: 0
  core_seconds: 15.98
  params:
    learning_rate: 0.0013289693616724942
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.0013
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 24
  state: pruned
  value: 0.5132598895691762
  infeasible_episodes: 0
  core_seconds: 16.3
  params:
    learning_rate: 0.0001587092947230446
    batch_size: 64
    n_steps: 1024
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    net_width: 128
  hyperparams:
    learning_rate: 0.00016
    batch_size: 64
    n_steps: 1024
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
- number: 25
  state: complete
  value: 0.5695752810409634
  mean_objective: 0.5695752810409634
  infeasible_episodes: 0
  core_seconds: 22.38
  params:
    learning_rate: 0.0004716447129788494
    batch_size: 32
    n_steps: 64
    n_epochs: 5
    gamma: 0.999
    ent_coef: 0.01
    net_width: 256
  hyperparams:
    learning_rate: 0.00047
    batch_size: 32
    n_steps: 64
    n_epochs: 5
    gamma: 0.999
    ent_coef: 0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 26
  state: complete
  value: 0.5717965589905052
  mean_objective: 0.5717965589905052
  infeasible_episodes: 0
  core_seconds: 39.61
  params:
    learning_rate: 0.0006881987212177934
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.00069
    batch_size: 64
    n_steps: 64
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 27
  state: complete
  value: 0.5709872340257143
  mean_objective: 0.5709872340257143
  infeasible_episodes: 0
  core_seconds: 26.88
  params:
    learning_rate: 0.00048802747702406167
    batch_size: 128
    n_steps: 128
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.00049
    batch_size: 128
    n_steps: 128
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 28
  state: pruned
  value: 0.5679484168991068
  infeasible_episodes: 0
  core_seconds: 13.48
  params:
    learning_rate: 0.00029727593865277156
    batch_size: 128
    n_steps: 128
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.0003
    batch_size: 128
    n_steps: 128
    n_epochs: 20
    gamma: 0.999
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))
- number: 29
  state: pruned
  value: 0.5658605980090874
  infeasible_episodes: 0
  core_seconds: 6.05
  params:
    learning_rate: 0.0005817590588304822
    batch_size: 128
    n_steps: 128
    n_epochs: 5
    gamma: 0.99
    ent_coef: 0.0001
    net_width: 256
  hyperparams:
    learning_rate: 0.00058
    batch_size: 128
    n_steps: 128
    n_epochs: 5
    gamma: 0.99
    ent_coef: 0.0001
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))

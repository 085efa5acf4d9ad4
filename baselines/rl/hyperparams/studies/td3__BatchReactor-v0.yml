# Optuna study of TD3 on ocp_envs/BatchReactor-v0 (baselines/rl/tuning.py, `ocp-envs tune`).
# Written by the tool: rerun or resume the study rather than edit.
format: 1
env_id: ocp_envs/BatchReactor-v0
algo: td3
study_name: td3__BatchReactor-v0
storage: runs/tuning/td3__BatchReactor-v0.sqlite
entry_tuned_from:
  file: baselines/rl/hyperparams/td3.yml
  entry: ocp_envs/BatchReactor-v0
sampler: TPESampler, seed derived from sampler_seed=0 and the number of trials already in the study
pruner: MedianPruner
trials:
  total: 27
  this_call: 27
  complete: 15
  pruned: 12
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
  value: 0.533131005729929
  mean_objective: 0.533131005729929
  per_seed_values:
  - 0.5422396889473651
  - 0.5240223225124928
  infeasible_episodes: 0
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 500
    train_freq: 1
    noise_std: 0.1
    net_width: 64
  hyperparams: {}
best:
  trial: 7
  value: 0.5711176189072769
  mean_objective: 0.5711176189072769
  per_seed_values:
  - 0.5715437325559283
  - 0.5706915052586253
  infeasible_episodes: 0
  params:
    learning_rate: 0.000654369396586487
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.39799785368571067
    net_width: 256
  hyperparams:
    learning_rate: 0.00065
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.4
    policy_kwargs: dict(net_arch=[256, 256])
written: true
written_why: 'trial 7 beats the current entry (trial 0): 0.571118 > 0.533131'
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
core_seconds: 1462.5
core_hours: 0.406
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
created: '2026-12-15T15:50:47Z'
this_call_started: '2026-12-15T15:50:47Z'
date: '2026-12-15T16:16:11Z'
git_revision: af849f2b1e8454e7fc8f6dc0bde72666716cc549-dirty
trials_table:
- number: 0
  state: complete
  role: current entry
  value: 0.533131005729929
  mean_objective: 0.533131005729929
  infeasible_episodes: 0
  core_seconds: 31.39
  params:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.999
    tau: 0.005
    learning_starts: 500
    train_freq: 1
    noise_std: 0.1
    net_width: 64
- number: 1
  state: complete
  value: 0.5660426199251041
  mean_objective: 0.5660426199251041
  infeasible_episodes: 0
  core_seconds: 43.48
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
  value: 0.558729806879982
  mean_objective: 0.558729806879982
  infeasible_episodes: 0
  core_seconds: 12.81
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
  value: 0.5446200679369009
  mean_objective: 0.5446200679369009
  infeasible_episodes: 0
  core_seconds: 25.57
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
  value: 0.5586928992314026
  mean_objective: 0.5586928992314026
  infeasible_episodes: 0
  core_seconds: 50.02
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
  value: 0.5493651878726497
  infeasible_episodes: 0
  core_seconds: 17.91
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
- number: 6
  state: pruned
  value: 0.5459030691251638
  infeasible_episodes: 0
  core_seconds: 13.69
  params:
    learning_rate: 6.927827543956433e-05
    batch_size: 256
    gamma: 0.98
    tau: 0.01
    learning_starts: 2000
    train_freq: 1
    noise_std: 0.026479674483865335
    net_width: 128
  hyperparams:
    learning_rate: 6.9e-05
    batch_size: 256
    gamma: 0.98
    tau: 0.01
    learning_starts: 2000
    train_freq: 1
    gradient_steps: 1
    noise_std: 0.026
    policy_kwargs: dict(net_arch=[128, 128])
- number: 7
  state: complete
  value: 0.5711176189072769
  mean_objective: 0.5711176189072769
  infeasible_episodes: 0
  core_seconds: 126.89
  params:
    learning_rate: 0.000654369396586487
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.39799785368571067
    net_width: 256
  hyperparams:
    learning_rate: 0.00065
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.4
    policy_kwargs: dict(net_arch=[256, 256])
- number: 8
  state: pruned
  value: 0.2857142793754073
  infeasible_episodes: 0
  core_seconds: 15.77
  params:
    learning_rate: 0.0006150524708684534
    batch_size: 64
    gamma: 0.98
    tau: 0.001
    learning_starts: 2000
    train_freq: 4
    noise_std: 0.2614709324655725
    net_width: 256
  hyperparams:
    learning_rate: 0.00062
    batch_size: 64
    gamma: 0.98
    tau: 0.001
    learning_starts: 2000
    train_freq: 4
    gradient_steps: 4
    noise_std: 0.26
    policy_kwargs: dict(net_arch=[256, 256])
- number: 9
  state: pruned
  value: 0.5235808408430701
  infeasible_episodes: 0
  core_seconds: 11.38
  params:
    learning_rate: 6.74398201088762e-05
    batch_size: 64
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 2
    noise_std: 0.031956124388459746
    net_width: 64
  hyperparams:
    learning_rate: 6.7e-05
    batch_size: 64
    gamma: 0.9999
    tau: 0.05
    learning_starts: 100
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.032
    policy_kwargs: dict(net_arch=[64, 64])
- number: 10
  state: complete
  value: 0.5670538909261982
  mean_objective: 0.5670538909261982
  infeasible_episodes: 0
  core_seconds: 123.92
  params:
    learning_rate: 0.0002839706975991359
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.3393641359995903
    net_width: 256
  hyperparams:
    learning_rate: 0.00028
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.34
    policy_kwargs: dict(net_arch=[256, 256])
- number: 11
  state: complete
  value: 0.5704989414820725
  mean_objective: 0.5704989414820725
  infeasible_episodes: 0
  core_seconds: 123.95
  params:
    learning_rate: 0.00024138832405613285
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.16317592963042493
    net_width: 256
  hyperparams:
    learning_rate: 0.00024
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.16
    policy_kwargs: dict(net_arch=[256, 256])
- number: 12
  state: complete
  value: 0.5654281428943942
  mean_objective: 0.5654281428943942
  infeasible_episodes: 0
  core_seconds: 32.67
  params:
    learning_rate: 0.0019722284125999827
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 250
    train_freq: 2
    noise_std: 0.39435977417130064
    net_width: 64
  hyperparams:
    learning_rate: 0.002
    batch_size: 512
    gamma: 0.9999
    tau: 0.05
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.39
    policy_kwargs: dict(net_arch=[64, 64])
- number: 13
  state: pruned
  value: 0.5566774857934826
  infeasible_episodes: 0
  core_seconds: 63.56
  params:
    learning_rate: 1.6390038233196744e-05
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.3089609339373858
    net_width: 256
  hyperparams:
    learning_rate: 1.6e-05
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.31
    policy_kwargs: dict(net_arch=[256, 256])
- number: 14
  state: complete
  value: 0.569505598446038
  mean_objective: 0.569505598446038
  infeasible_episodes: 0
  core_seconds: 48.18
  params:
    learning_rate: 0.0006839716688731416
    batch_size: 64
    gamma: 0.999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.15396072108256267
    net_width: 256
  hyperparams:
    learning_rate: 0.00068
    batch_size: 64
    gamma: 0.999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.15
    policy_kwargs: dict(net_arch=[256, 256])
- number: 15
  state: pruned
  value: 0.5598841410022808
  infeasible_episodes: 0
  core_seconds: 60.92
  params:
    learning_rate: 0.00019204911776763472
    batch_size: 512
    gamma: 0.98
    tau: 0.02
    learning_starts: 250
    train_freq: 8
    noise_std: 0.09933110187543123
    net_width: 256
  hyperparams:
    learning_rate: 0.00019
    batch_size: 512
    gamma: 0.98
    tau: 0.02
    learning_starts: 250
    train_freq: 8
    gradient_steps: 8
    noise_std: 0.099
    policy_kwargs: dict(net_arch=[256, 256])
- number: 16
  state: pruned
  value: 0.5626505783016402
  infeasible_episodes: 0
  core_seconds: 26.49
  params:
    learning_rate: 0.0009986018076352675
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 2000
    train_freq: 8
    noise_std: 0.16781740199136372
    net_width: 256
  hyperparams:
    learning_rate: 0.001
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 2000
    train_freq: 8
    gradient_steps: 8
    noise_std: 0.17
    policy_kwargs: dict(net_arch=[256, 256])
- number: 17
  state: complete
  value: 0.5691611181369112
  mean_objective: 0.5691611181369112
  infeasible_episodes: 0
  core_seconds: 51.58
  params:
    learning_rate: 6.494994649967407e-05
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.16372084850585952
    net_width: 128
  hyperparams:
    learning_rate: 6.5e-05
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.16
    policy_kwargs: dict(net_arch=[128, 128])
- number: 18
  state: complete
  value: 0.5699615520482741
  mean_objective: 0.5699615520482741
  infeasible_episodes: 0
  core_seconds: 127.53
  params:
    learning_rate: 0.0028481287135433122
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.2401647806255092
    net_width: 256
  hyperparams:
    learning_rate: 0.0028
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.24
    policy_kwargs: dict(net_arch=[256, 256])
- number: 19
  state: complete
  value: 0.5697453972502127
  mean_objective: 0.5697453972502127
  infeasible_episodes: 0
  core_seconds: 104.59
  params:
    learning_rate: 0.000483167158474886
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 1000
    train_freq: 2
    noise_std: 0.11248613681238226
    net_width: 256
  hyperparams:
    learning_rate: 0.00048
    batch_size: 512
    gamma: 0.9999
    tau: 0.02
    learning_starts: 1000
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.11
    policy_kwargs: dict(net_arch=[256, 256])
- number: 20
  state: complete
  value: 0.5686637121728988
  mean_objective: 0.5686637121728988
  infeasible_episodes: 0
  core_seconds: 79.92
  params:
    learning_rate: 0.0005099702767634564
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.0365788407110679
    net_width: 256
  hyperparams:
    learning_rate: 0.00051
    batch_size: 256
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.037
    policy_kwargs: dict(net_arch=[256, 256])
- number: 21
  state: pruned
  value: 0.5533690514774762
  infeasible_episodes: 0
  core_seconds: 40.52
  params:
    learning_rate: 0.0007025618724485279
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 2000
    train_freq: 2
    noise_std: 0.45601855723228496
    net_width: 256
  hyperparams:
    learning_rate: 0.0007
    batch_size: 512
    gamma: 0.995
    tau: 0.02
    learning_starts: 2000
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.46
    policy_kwargs: dict(net_arch=[256, 256])
- number: 22
  state: pruned
  value: 0.5670224055613459
  infeasible_episodes: 0
  core_seconds: 55.8
  params:
    learning_rate: 0.0023953265693365043
    batch_size: 512
    gamma: 0.99
    tau: 0.02
    learning_starts: 1000
    train_freq: 2
    noise_std: 0.28135456992769775
    net_width: 256
  hyperparams:
    learning_rate: 0.0024
    batch_size: 512
    gamma: 0.99
    tau: 0.02
    learning_starts: 1000
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.28
    policy_kwargs: dict(net_arch=[256, 256])
- number: 23
  state: pruned
  value: 0.28647224440558566
  infeasible_episodes: 0
  core_seconds: 25.9
  params:
    learning_rate: 0.00012301626744347496
    batch_size: 128
    gamma: 0.9999
    tau: 0.001
    learning_starts: 250
    train_freq: 2
    noise_std: 0.15164269399559785
    net_width: 256
  hyperparams:
    learning_rate: 0.00012
    batch_size: 128
    gamma: 0.9999
    tau: 0.001
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.15
    policy_kwargs: dict(net_arch=[256, 256])
- number: 24
  state: pruned
  value: 0.5129969817240967
  infeasible_episodes: 0
  core_seconds: 63.8
  params:
    learning_rate: 0.001992710350711692
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.12982565006440983
    net_width: 256
  hyperparams:
    learning_rate: 0.002
    batch_size: 512
    gamma: 0.999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.13
    policy_kwargs: dict(net_arch=[256, 256])
- number: 25
  state: pruned
  value: 0.5658680350927436
  infeasible_episodes: 0
  core_seconds: 24.4
  params:
    learning_rate: 0.00010945802584125093
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.09224595113366696
    net_width: 256
  hyperparams:
    learning_rate: 0.00011
    batch_size: 64
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.092
    policy_kwargs: dict(net_arch=[256, 256])
- number: 26
  state: complete
  value: 0.569989279172984
  mean_objective: 0.569989279172984
  infeasible_episodes: 0
  core_seconds: 59.84
  params:
    learning_rate: 0.0015434269815698223
    batch_size: 128
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    noise_std: 0.2588733117310576
    net_width: 256
  hyperparams:
    learning_rate: 0.0015
    batch_size: 128
    gamma: 0.9999
    tau: 0.02
    learning_starts: 250
    train_freq: 2
    gradient_steps: 2
    noise_std: 0.26
    policy_kwargs: dict(net_arch=[256, 256])

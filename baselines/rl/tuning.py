"""Tune the hyperparameters of an RL agent on one env with Optuna, and write the winner as YAML.

:func:`tune` runs (or resumes) an Optuna study of ``algo`` on ``env_id``:

- **Search space** (:data:`SEARCH_SPACES`): per algorithm, the keys of our YAML entries that
  matter most on a small budget. PPO: ``learning_rate`` (log-uniform), ``batch_size``,
  ``n_steps`` (per env copy), ``n_epochs``, ``gamma`` (near 1: the return must stay the task
  objective), ``ent_coef``; SAC: ``learning_rate``, ``batch_size``, ``gamma``, ``tau``,
  ``learning_starts``, ``train_freq`` (``gradient_steps`` set equal: one gradient step per env
  step on average), ``ent_coef`` (SB3's ``'auto'`` with its initial value); TD3: as SAC without
  ``ent_coef``, with ``noise_std`` (log-uniform, relative to half the action range). Every
  algorithm also samples ``net_width``, the width of every hidden layer of the entry's
  ``policy_kwargs`` ``net_arch`` (its depth and every other policy argument are kept). Every
  other key of the entry keeps its value. The ranges hold the values of the current entries, so
  that the current entry is a point of the space.
- **Trial 0** is the env's current entry (its own or ``default``), enqueued with
  ``study.enqueue_trial`` and evaluated exactly as every other trial: its value is what a tuned
  entry must beat to be written.
- **A trial** trains with :func:`baselines.rl.train` (``timesteps=train_steps``, each seed of
  ``train_seeds``, the sampled keys as ``hyperparams`` overrides, no TensorBoard) into a
  temporary directory, then runs deterministic episodes from ``reset(seed=s)`` for every ``s``
  of ``eval_seeds`` on ``gym.make(env_id, **env_kwargs)``.
- **The value** (maximised) is the mean over training seeds and episodes of
  ``sign * info["objective"]`` at the episode's end (``sign = env.unwrapped.problem.task.sign``:
  +1 for a maximised objective, -1 for a minimised one). An episode whose ``info["violation"]``
  exceeds :data:`FEASIBILITY_TOL` at some step is infeasible and scores
  ``sign * J - rho * V`` instead (``rho`` the env's ``constraint_penalty``, ``V`` its
  ``info["l1_violation"]`` at the end: the env's own return, shifted to the objective's origin),
  and the trial records how many such episodes it had. With several training seeds, a trial
  whose first seeds' mean falls below the median of earlier trials is pruned (Optuna's
  ``MedianPruner``).
- **Failures**: a trial that raises (a run that diverges to NaN, say) is recorded as failed
  with its error and the study goes on.
- **Resuming**: the study lives in a SQLite file (``storage``; ``load_if_exists``): calling
  :func:`tune` again with the same settings adds ``n_trials`` trials to it. A trial left
  running by a killed process is marked failed (``interrupted``) first (one process per
  storage); the study's settings (budget, seeds, search space) are stored with it and a call
  with different ones is refused. The TPE sampler's seed is derived from ``sampler_seed`` and
  the number of trials already in the study, so that a resumed study does not redraw its
  first trials.

With ``write=True``, the best complete trial replaces the env's entry of
``hyperparams/<algo>.yml`` (inserted before ``default`` when the env has none) only if its value
beats trial 0's and none of its episodes is infeasible; the file's comments and other entries
are kept as they are, its version line is bumped, with the reason on the line after it. In every
case a summary of the study (trials run, complete / failed / pruned, budget, seeds, best value
and parameters, trial 0's value, the search space, versions, date, git revision, core-seconds,
whether and why the entry was written) is written as YAML: ``hyperparams/studies/<algo>__<env
name>.yml`` with ``write=True``, next to the storage otherwise.

Evaluation seeds default to :data:`TUNE_EVAL_SEEDS`, disjoint from the leaderboard's (1000 ..
1009), so that tuning never selects on the episodes the leaderboard scores.
"""

from __future__ import annotations

import ast
import fcntl
import inspect
import json
import math
import re
import tempfile
import textwrap
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import optuna
import torch
import yaml
from optuna.trial import FrozenTrial, Trial, TrialState

import ocp_envs  # noqa: F401  (registers the envs)
from baselines.rl.training import (
    ALGO_CLASSES,
    DEFAULT_ENTRY,
    HYPERPARAMS_DIR,
    _check_algo,
    hyperparams_file,
    train,
)
from ocp_envs.provenance import git_revision, utc_now, versions

STUDIES_DIR = HYPERPARAMS_DIR / "studies"
"""Where the summaries of the studies whose result was asked to be written go."""
DEFAULT_STORAGE_DIR = Path("runs") / "tuning"
"""Default folder of the studies' SQLite files (relative to the working directory)."""
TUNE_EVAL_SEEDS: tuple[int, ...] = tuple(range(2000, 2005))
"""Default evaluation episodes of a trial (disjoint from the leaderboard's 1000 .. 1009)."""
FEASIBILITY_TOL = 1e-9
"""An episode with ``info["violation"]`` above this at some step is infeasible."""
TRIALS_RANGE = (0, 1000)
"""Allowed ``n_trials`` per call (inclusive; 0 summarises, and writes, what the storage holds)."""
STEPS_RANGE = (100, 10_000_000)
"""Allowed ``train_steps`` per training run (inclusive)."""
CURRENT_ROLE = "current entry"
"""``user_attrs["role"]`` of the enqueued trial that evaluates the env's current entry."""
SUMMARY_FORMAT = 1

_OUTSIDE = object()


@dataclass(frozen=True)
class Param:
    """One dimension of a search space: ``choices`` (categorical) or ``low``/``high``
    (log-uniform, rounded to ``digits`` significant digits before use)."""

    choices: tuple[Any, ...] | None = None
    low: float | None = None
    high: float | None = None
    digits: int = 2

    def suggest(self, trial: Trial, name: str) -> Any:
        if self.choices is not None:
            return trial.suggest_categorical(name, list(self.choices))
        value = trial.suggest_float(name, self.low, self.high, log=True)
        return _round_sig(value, self.digits)

    def match(self, value: Any) -> Any:
        """The point of this dimension that ``value`` is (for a categorical one, the choice
        itself: ``0`` is the choice ``0.0``), or ``_OUTSIDE``."""
        if self.choices is not None:
            for c in self.choices:
                if isinstance(c, str) == isinstance(value, str) and c == value:
                    return c
            return _OUTSIDE
        if isinstance(value, int | float) and not isinstance(value, bool):
            if self.low <= float(value) <= self.high:
                return float(value)
        return _OUTSIDE

    def describe(self) -> dict[str, Any]:
        if self.choices is not None:
            return {"type": "categorical", "choices": list(self.choices)}
        return {
            "type": "log-uniform",
            "low": self.low,
            "high": self.high,
            "significant_digits": self.digits,
        }


_NET_WIDTH = Param(choices=(32, 64, 128, 256))
_GAMMA = Param(choices=(0.98, 0.99, 0.995, 0.999, 0.9999))
_LR = Param(low=1e-5, high=3e-3)
_TAU = Param(choices=(0.001, 0.005, 0.01, 0.02, 0.05))
_STARTS = Param(choices=(100, 250, 500, 1000, 2000))
_FREQ = Param(choices=(1, 2, 4, 8))
_OFF_POLICY_BATCH = Param(choices=(64, 128, 256, 512))
SEARCH_SPACES: dict[str, dict[str, Param]] = {
    "ppo": {
        "learning_rate": _LR,
        "batch_size": Param(choices=(32, 64, 128, 256)),
        "n_steps": Param(choices=(64, 128, 256, 512, 1024)),
        "n_epochs": Param(choices=(5, 10, 20)),
        "gamma": _GAMMA,
        "ent_coef": Param(choices=(0.0, 1e-4, 1e-3, 1e-2)),
        "net_width": _NET_WIDTH,
    },
    "sac": {
        "learning_rate": _LR,
        "batch_size": _OFF_POLICY_BATCH,
        "gamma": _GAMMA,
        "tau": _TAU,
        "learning_starts": _STARTS,
        "train_freq": _FREQ,
        "ent_coef": Param(choices=("auto", "auto_0.1", "auto_0.01", "auto_0.001")),
        "net_width": _NET_WIDTH,
    },
    "td3": {
        "learning_rate": _LR,
        "batch_size": _OFF_POLICY_BATCH,
        "gamma": _GAMMA,
        "tau": _TAU,
        "learning_starts": _STARTS,
        "train_freq": _FREQ,
        "noise_std": Param(low=0.02, high=0.5),
        "net_width": _NET_WIDTH,
    },
}
"""Per algorithm, the Optuna parameters: YAML keys of the entry, except ``net_width`` (the width
of every hidden layer of ``policy_kwargs``' ``net_arch``); ``train_freq`` also sets
``gradient_steps`` to the same value."""


def _round_sig(x: float, digits: int) -> float:
    return float(f"{x:.{digits}g}")


def env_name(env_id: str) -> str:
    """``"ocp_envs/BatchReactor-v0"`` -> ``"BatchReactor-v0"`` (the files' names)."""
    return env_id.rsplit("/", 1)[-1]


def search_space(algo: str) -> dict[str, dict[str, Any]]:
    """The search space of ``algo`` as plain data (what the study summary records)."""
    return {k: p.describe() for k, p in SEARCH_SPACES[_check_algo(algo)].items()}


# ---- entries -----------------------------------------------------------------------------------
def _raw_entry(algo: str, env_id: str, path: Path | None = None) -> tuple[dict[str, Any], str]:
    """The entry of ``env_id`` as written in the YAML file (no quick budget) and its name."""
    path = Path(path) if path is not None else hyperparams_file(algo)
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    name = env_id if env_id in data else DEFAULT_ENTRY
    if not isinstance(data.get(name), dict):
        raise ValueError(f"{path.name} has no entry for {env_id!r} and no '{DEFAULT_ENTRY}' one")
    return dict(data[name]), name


def _net_arch_node(policy_kwargs: Any) -> tuple[ast.Call, ast.keyword | None]:
    if policy_kwargs is None:
        text = "dict()"
    elif isinstance(policy_kwargs, str):
        text = policy_kwargs
    else:
        text = "dict(" + ", ".join(f"{k}={v!r}" for k, v in dict(policy_kwargs).items()) + ")"
    tree = ast.parse(text.strip(), mode="eval").body
    if not (isinstance(tree, ast.Call) and isinstance(tree.func, ast.Name)):
        raise ValueError(f"policy_kwargs = {text!r} must be written as dict(...)")
    kw = next((k for k in tree.keywords if k.arg == "net_arch"), None)
    return tree, kw


def _arch_value(node: ast.AST) -> Any:
    """``[64, 64]`` or ``dict(pi=[64], vf=[64])`` / ``{"pi": [64]}`` as Python data."""
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
        return {k.arg: ast.literal_eval(k.value) for k in node.keywords}
    return ast.literal_eval(node)


def net_width(policy_kwargs: Any, algo: str) -> int | None:
    """The common width of the hidden layers of ``policy_kwargs``' ``net_arch`` (SB3's default
    when it has none), ``None`` when the layers differ in width."""
    _, kw = _net_arch_node(policy_kwargs)
    if kw is None:
        return 64 if algo == "ppo" else 256  # SB3's defaults: [64, 64] / [256, 256]
    arch = _arch_value(kw.value)
    layers = arch.values() if isinstance(arch, dict) else [arch]
    widths = {w for layer in layers for w in layer}
    return widths.pop() if len(widths) == 1 else None


def with_net_width(policy_kwargs: Any, width: int, algo: str) -> str:
    """``policy_kwargs`` (string or mapping) with every hidden layer of ``net_arch`` ``width``
    wide: the depth and every other argument kept (SB3's default depth, 2, without a
    ``net_arch``)."""
    tree, kw = _net_arch_node(policy_kwargs)
    if kw is None:
        two = [width, width]
        text = f"dict(pi={two}, vf={two})" if algo == "ppo" else repr(two)
        tree.keywords.append(ast.keyword(arg="net_arch", value=ast.parse(text, mode="eval").body))
    else:
        old = _arch_value(kw.value)
        if isinstance(old, dict):
            text = "dict(" + ", ".join(f"{k}={[width] * len(v)}" for k, v in old.items()) + ")"
        else:
            text = repr([width] * len(old))
        kw.value = ast.parse(text, mode="eval").body
    return ast.unparse(tree)


def entry_overrides(
    algo: str, params: Mapping[str, Any], entry: Mapping[str, Any]
) -> dict[str, Any]:
    """The YAML keys that a trial's ``params`` set on top of ``entry``."""
    out: dict[str, Any] = {}
    for key, value in params.items():
        if key == "net_width":
            out["policy_kwargs"] = with_net_width(entry.get("policy_kwargs"), int(value), algo)
        elif key == "train_freq":
            out["train_freq"] = int(value)
            out["gradient_steps"] = int(value)
        else:
            out[key] = value
    return out


def _sb3_default(algo: str, key: str) -> Any:
    p = inspect.signature(ALGO_CLASSES[algo].__init__).parameters.get(key)
    return None if p is None or p.default is inspect.Parameter.empty else p.default


def current_params(algo: str, entry: Mapping[str, Any]) -> dict[str, Any] | None:
    """The point of the search space that ``entry`` is (SB3's defaults for keys it leaves
    out), or ``None`` when one of its values lies outside the space (or ``train_freq`` differs
    from ``gradient_steps``)."""
    algo = _check_algo(algo)
    out: dict[str, Any] = {}
    for key, param in SEARCH_SPACES[algo].items():
        if key == "net_width":
            value = net_width(entry.get("policy_kwargs"), algo)
        elif key == "noise_std":
            value = entry.get("noise_std", 0.1 if entry.get("noise_type") else None)
        else:
            value = entry.get(key, _sb3_default(algo, key))
        if key == "train_freq":
            steps = entry.get("gradient_steps", _sb3_default(algo, "gradient_steps"))
            if steps != value:
                return None
        if isinstance(value, str) and param.choices is None:
            try:
                value = float(value)
            except ValueError:
                return None
        value = param.match(value)
        if value is _OUTSIDE:
            return None
        out[key] = value
    return out


# ---- evaluation ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunScore:
    """What the deterministic evaluation episodes of one trained run scored: ``value`` (the
    mean score, maximised: ``sign * J``, penalised on infeasible episodes), ``mean_objective``
    (the mean ``J`` in the task's own sense), ``infeasible`` (episodes with
    ``info["violation"] > FEASIBILITY_TOL`` at some step) and ``episodes``."""

    value: float
    mean_objective: float
    infeasible: int
    episodes: int


def evaluate_run(
    run_dir: str | Path,
    env_id: str,
    seeds: Sequence[int] = TUNE_EVAL_SEEDS,
    env_kwargs: Mapping[str, Any] | None = None,
) -> RunScore:
    """Score a finished run of :func:`~baselines.rl.train` on ``gym.make(env_id,
    **env_kwargs)``: deterministic episodes from ``reset(seed=s)``, scored as the module's
    docstring says."""
    from baselines.rl.policy import RLPolicy

    policy = RLPolicy(run_dir)
    env = gym.make(env_id, **dict(env_kwargs or {}))
    try:
        base = env.unwrapped
        sign = float(base.problem.task.sign)
        rho = float(base.constraint_penalty)
        scores, objectives, infeasible = [], [], 0
        for seed in seeds:
            policy.reset(int(seed))
            obs, info = env.reset(seed=int(seed))
            worst, done = 0.0, False
            while not done:
                action, _ = policy.predict(obs, deterministic=True)
                obs, _, terminated, truncated, info = env.step(action)
                worst = max(worst, float(info["violation"]))
                done = terminated or truncated
            j = float(info["objective"])
            score = sign * j
            if worst > FEASIBILITY_TOL:
                infeasible += 1
                score -= rho * float(info["l1_violation"])
            scores.append(score)
            objectives.append(j)
    finally:
        env.close()
    return RunScore(float(np.mean(scores)), float(np.mean(objectives)), infeasible, len(scores))


# ---- arguments ---------------------------------------------------------------------------------
def _check_int(value: Any, what: str, low: int, high: int | None = None) -> int:
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not ok or value < low or (high is not None and value > high):
        where = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{what} = {value!r} must be an integer {where}")
    return int(value)


def _check_seeds(seeds: Any, what: str) -> tuple[int, ...]:
    if isinstance(seeds, int | np.integer) and not isinstance(seeds, bool):
        seeds = (seeds,)
    try:
        out = tuple(seeds)
    except TypeError:
        out = ()
    if not out or isinstance(seeds, str):
        raise ValueError(f"{what} = {seeds!r} must be a non-empty sequence of integers >= 0")
    checked = tuple(_check_int(s, f"{what} element", 0) for s in out)
    if len(set(checked)) != len(checked):
        raise ValueError(f"{what} = {list(checked)} repeats a seed; give each seed once")
    return checked


def _check_env(env_id: Any) -> str:
    if not isinstance(env_id, str) or env_id not in gym.registry:
        ours = sorted(k for k in gym.registry if k.startswith("ocp_envs/"))
        raise ValueError(f"env id {env_id!r} is not a registered env; allowed: {', '.join(ours)}")
    return env_id


# ---- YAML writing --------------------------------------------------------------------------------
def _yaml_scalar(value: Any, key: str = "") -> str:
    """One scalar as this project's YAML files write it (PyYAML reads ``3e-4`` as a string,
    hence ``!!float``), checked to read back as ``value``."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, int):
        text = str(value)
    elif isinstance(value, float):
        plain = repr(value)
        if "e" in plain or (value.is_integer() and abs(value) >= 1e4):
            mantissa, exp = f"{value:.6e}".split("e")
            mantissa = mantissa.rstrip("0").rstrip(".")
            text = f"!!float {mantissa}e{int(exp)}"
        else:
            text = plain
    elif isinstance(value, str):
        text = json.dumps(value) if key == "policy_kwargs" or "'" in value else f"'{value}'"
    elif value is None:
        text = "null"
    else:
        raise ValueError(f"{key} = {value!r}: only scalars are written into an entry")
    back = yaml.safe_load(f"k: {text}")["k"]
    if back != value or type(back) is not type(value):
        raise ValueError(f"{key} = {value!r} does not read back from YAML ({text!r})")
    return text


def render_entry(env_id: str, entry: Mapping[str, Any], comment: Sequence[str] = ()) -> str:
    """An entry as a block of YAML text: the key line, ``comment`` lines, one line per key."""
    lines = [f"{env_id}:"]
    lines += [f"  # {c}" if c else "  #" for c in comment]
    for key, value in entry.items():
        if isinstance(value, Mapping):
            raise ValueError(f"{key}: nested mappings are not written; give a string")
        lines.append(f"  {key}: {_yaml_scalar(value, key)}")
    return "\n".join(lines) + "\n"


_VERSION_LINE = re.compile(r"^#\s*version:\s*(\d+)\b.*$", re.MULTILINE)


def replace_entry(text: str, env_id: str, block: str, reason: str, date: str) -> str:
    """``text`` of a hyperparameter file with the top-level entry ``env_id`` replaced by
    ``block`` (or ``block`` inserted before the ``default`` entry and the comment lines right
    above it, or at the end), the version line bumped and ``reason`` on the line after it."""
    m = _VERSION_LINE.search(text)
    if m is None:
        raise ValueError("the file has no '# version: N (...)' line to bump")
    version = int(m.group(1)) + 1
    bumped = f"# version: {version} ({date})\n# version {version}: {reason}"
    text = text[: m.start()] + bumped + text[m.end() :]
    lines = text.splitlines(keepends=True)
    key_re = re.compile(rf"^(['\"]?){re.escape(env_id)}\1:\s*(#.*)?$")
    start = next((i for i, line in enumerate(lines) if key_re.match(line.rstrip("\n"))), None)
    if start is not None:
        end = start + 1
        while end < len(lines) and (lines[end][:1] in (" ", "\t") or not lines[end].strip()):
            end += 1
        while end > start + 1 and not lines[end - 1].strip():  # blank lines stay between blocks
            end -= 1
        lines[start:end] = [block]
    else:
        default_re = re.compile(rf"^{DEFAULT_ENTRY}:\s*(#.*)?$")
        at = next((i for i, line in enumerate(lines) if default_re.match(line.rstrip())), None)
        if at is None:
            if lines and not lines[-1].endswith("\n"):
                lines[-1] += "\n"
            lines += ["\n", block]
        else:
            while at > 0 and lines[at - 1].startswith("#"):
                at -= 1
            lines[at:at] = [block, "\n"]
    return "".join(lines)


def write_entry(
    algo: str,
    env_id: str,
    overrides: Mapping[str, Any],
    reason: str,
    comment: Sequence[str] = (),
    path: str | Path | None = None,
) -> Path:
    """Write ``env_id``'s entry of ``hyperparams/<algo>.yml`` (or ``path``): its current entry
    (``default``'s when it has none) with ``overrides``, keys in the entry's order. The rest of
    the file is kept; the version line is bumped with ``reason``. Returns the file."""
    algo = _check_algo(algo)
    path = Path(path) if path is not None else hyperparams_file(algo)
    # Studies of other envs run in parallel and write the same file: read, change and replace
    # it under one lock, so that no study's entry is lost.
    with open(path.with_name(f".{path.name}.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        return _write_entry_locked(algo, env_id, overrides, reason, comment, path)


def _write_entry_locked(
    algo: str,
    env_id: str,
    overrides: Mapping[str, Any],
    reason: str,
    comment: Sequence[str],
    path: Path,
) -> Path:
    base, _ = _raw_entry(algo, env_id, path)
    entry = {**base, **dict(overrides)}
    block = render_entry(env_id, entry, comment)
    text = replace_entry(path.read_text(encoding="utf-8"), env_id, block, reason, utc_now()[:10])
    old = yaml.safe_load(path.read_text(encoding="utf-8"))
    new = yaml.safe_load(text)
    others_kept = {k: v for k, v in new.items() if k != env_id} == {
        k: v for k, v in old.items() if k != env_id
    }
    if new.get(env_id) != entry or not others_kept:
        raise ValueError(f"writing {path.name}: the file would not read back as intended")
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path


# ---- the study ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class TuneResult:
    """What :func:`tune` did: the study, its summary (as written to ``summary_path``), whether
    the entry was written, and the hyperparameter file written (``None`` when not)."""

    study: optuna.Study
    summary: dict[str, Any]
    summary_path: Path
    written: bool
    hyperparams_path: Path | None


def _mark_interrupted(study: optuna.Study) -> int:
    """Trials left RUNNING by a killed process (one process per storage) -> FAIL."""
    n = 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study._storage.set_trial_user_attr(t._trial_id, "interrupted", True)
        study.tell(t.number, state=TrialState.FAIL)
        n += 1
    return n


def _needs_current(study: optuna.Study) -> bool:
    for t in study.get_trials(deepcopy=False):
        if t.user_attrs.get("role") != CURRENT_ROLE:
            continue
        if t.state in (TrialState.COMPLETE, TrialState.WAITING, TrialState.RUNNING):
            return False
        if t.state == TrialState.FAIL and not t.user_attrs.get("interrupted"):
            return False  # it failed on its own: running it again would fail again
    return True


def _objective(
    env_id: str,
    algo: str,
    base: Mapping[str, Any],
    train_steps: int,
    train_seeds: tuple[int, ...],
    eval_seeds: tuple[int, ...],
    env_kwargs: Mapping[str, Any],
    backend: str = "sb3",
) -> Callable[[Trial], float]:
    space = SEARCH_SPACES[algo]

    def objective(trial: Trial) -> float:
        current = trial.user_attrs.get("role") == CURRENT_ROLE
        params: dict[str, Any] = {}
        if not current or trial.user_attrs.get("params_fixed"):
            params = {k: p.suggest(trial, k) for k, p in space.items()}
        overrides = {} if current else entry_overrides(algo, params, base)
        trial.set_user_attr("hyperparams", dict(overrides))
        cpu0, wall0 = time.process_time(), time.perf_counter()
        scores: list[RunScore] = []
        try:
            for i, seed in enumerate(train_seeds):
                with tempfile.TemporaryDirectory(prefix="ocp-envs-tune-") as d:
                    train(
                        env_id,
                        algo,
                        seed,
                        timesteps=train_steps,
                        out_dir=d,
                        env_kwargs=dict(env_kwargs) or None,
                        tensorboard=False,
                        hyperparams=overrides or None,
                        backend=backend,
                    )
                    scores.append(evaluate_run(d, env_id, eval_seeds, env_kwargs))
                if i + 1 < len(train_seeds):
                    trial.report(float(np.mean([s.value for s in scores])), i)
                    if not current and trial.should_prune():
                        raise optuna.TrialPruned(f"after {i + 1} training seed(s)")
        except optuna.TrialPruned:
            raise
        except Exception as exc:
            trial.set_user_attr("error", f"{type(exc).__name__}: {exc}"[:1000])
            raise
        finally:
            trial.set_user_attr("core_seconds", round(time.process_time() - cpu0, 2))
            trial.set_user_attr("wall_seconds", round(time.perf_counter() - wall0, 2))
            trial.set_user_attr("per_seed_values", [s.value for s in scores])
            trial.set_user_attr("infeasible_episodes", sum(s.infeasible for s in scores))
        value = float(np.mean([s.value for s in scores]))
        if not math.isfinite(value):
            trial.set_user_attr("error", f"non-finite value {value}")
            raise ValueError(f"trial {trial.number}: non-finite value {value}")
        trial.set_user_attr("mean_objective", float(np.mean([s.mean_objective for s in scores])))
        return value

    return objective


def _trial_row(t: FrozenTrial) -> dict[str, Any]:
    row: dict[str, Any] = {"number": t.number, "state": t.state.name.lower()}
    if t.user_attrs.get("role"):
        row["role"] = t.user_attrs["role"]
    if t.value is not None:
        key = "value" if t.state == TrialState.COMPLETE else "last_intermediate_value"
        row[key] = float(t.value)
    for key in ("mean_objective", "infeasible_episodes", "core_seconds", "error", "interrupted"):
        if key in t.user_attrs:
            row[key] = t.user_attrs[key]
    row["params"] = dict(t.params)
    if t.user_attrs.get("hyperparams"):
        row["hyperparams"] = t.user_attrs["hyperparams"]
    return row


def _trial_summary(t: FrozenTrial | None) -> dict[str, Any] | None:
    if t is None:
        return None
    return {
        "trial": t.number,
        "value": float(t.value),
        "mean_objective": t.user_attrs.get("mean_objective"),
        "per_seed_values": t.user_attrs.get("per_seed_values"),
        "infeasible_episodes": t.user_attrs.get("infeasible_episodes"),
        "params": dict(t.params),
        "hyperparams": t.user_attrs.get("hyperparams"),
    }


def _display(path: Path) -> str:
    """``path`` relative to the repository when inside it, else as given."""
    root = HYPERPARAMS_DIR.parents[2]
    try:
        return str(Path(path).resolve().relative_to(root))
    except ValueError:
        return str(path)


def tune(
    env_id: str,
    algo: str,
    n_trials: int,
    train_steps: int,
    train_seeds: Sequence[int] = (0,),
    eval_seeds: Sequence[int] = TUNE_EVAL_SEEDS,
    sampler_seed: int = 0,
    storage: str | Path | None = None,
    write: bool = False,
    env_kwargs: Mapping[str, Any] | None = None,
    timeout: float | None = None,
    summary_path: str | Path | None = None,
    hyperparams_path: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    backend: str = "sb3",
) -> TuneResult:
    """Run (or resume) the Optuna study of ``algo`` on ``env_id`` and summarise it; see the
    module's docstring for the search space, the value and the writing rule.

    Args:
        env_id: a registered env id, e.g. ``"ocp_envs/BatchReactor-v0"``.
        algo: ``"ppo"``, ``"sac"`` or ``"td3"``.
        n_trials: trials to run in this call (the enqueued current entry counts as one), in
            :data:`TRIALS_RANGE`; 0 runs none and summarises (and writes) what the storage
            holds, e.g. after a killed study.
        train_steps: env steps of every training run, in :data:`STEPS_RANGE`.
        train_seeds: training seeds of every trial (the value averages over them).
        eval_seeds: ``reset`` seeds of the evaluation episodes of every run.
        sampler_seed: seeds the TPE sampler (with the number of trials already in the study).
        storage: the study's SQLite file (default ``runs/tuning/<algo>__<env name>.sqlite``).
        write: write the best trial into the hyperparameter file if it beats the current
            entry (trial 0), and the summary into ``hyperparams/studies/``.
        env_kwargs: arguments of ``gym.make`` for training and evaluation.
        timeout: start no new trial after this many seconds (``None``: no limit).
        summary_path: where the summary goes (default: see ``write``; else next to
            ``storage``, with the suffix ``.yml``).
        hyperparams_path: the YAML file to read the current entry from and to write into
            (default ``hyperparams/<algo>.yml``).
        progress: called with one line per finished trial.
        backend: the training library of every run (:func:`~baselines.rl.train`'s
            ``backend``: ``"sb3"`` or ``"sbx"``, the jax extra); part of the study's settings.

    Raises:
        ValueError: a bad argument (the message names it and the allowed values), or a
            storage whose study was made with other settings.
    """
    from baselines.rl.algorithms import BACKENDS

    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not supported; allowed: {', '.join(BACKENDS)}")
    algo = _check_algo(algo)
    env_id = _check_env(env_id)
    n_trials = _check_int(n_trials, "n_trials", *TRIALS_RANGE)
    train_steps = _check_int(train_steps, "train_steps", *STEPS_RANGE)
    train_seeds = _check_seeds(train_seeds, "train_seeds")
    eval_seeds = _check_seeds(eval_seeds, "eval_seeds")
    sampler_seed = _check_int(sampler_seed, "sampler_seed", 0)
    if timeout is not None and (
        isinstance(timeout, bool) or not isinstance(timeout, int | float) or not timeout > 0
    ):
        raise ValueError(f"timeout = {timeout!r} must be a number of seconds > 0 (or None)")
    env_kwargs = dict(env_kwargs or {})
    try:  # bad env arguments: one clear error now, not a failed trial each
        gym.make(env_id, **env_kwargs).close()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"env_kwargs = {env_kwargs!r} for {env_id}: {exc}") from exc
    hp_path = Path(hyperparams_path) if hyperparams_path is not None else hyperparams_file(algo)
    if not hp_path.is_file():
        raise ValueError(f"hyperparams_path = {str(hp_path)!r}: no such file")
    base, base_name = _raw_entry(algo, env_id, hp_path)
    name = env_name(env_id)
    db = Path(storage) if storage is not None else DEFAULT_STORAGE_DIR / f"{algo}__{name}.sqlite"
    if db.suffix not in (".sqlite", ".db"):
        raise ValueError(f"storage = {str(db)!r} must be a SQLite file ending in .sqlite or .db")
    db.parent.mkdir(parents=True, exist_ok=True)

    settings = {
        "env_id": env_id,
        "algo": algo,
        "train_steps": train_steps,
        "train_seeds": list(train_seeds),
        "eval_seeds": list(eval_seeds),
        "env_kwargs": json.loads(json.dumps(env_kwargs, default=str)),
        "search_space": search_space(algo),
        "feasibility_tol": FEASIBILITY_TOL,
        "backend": backend,
    }
    study_name = f"{algo}__{name}"
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    url = f"sqlite:///{db.resolve()}"
    probe = optuna.create_study(
        storage=url, study_name=study_name, direction="maximize", load_if_exists=True
    )
    stored = probe.user_attrs.get("settings")
    if stored is None:
        probe.set_user_attr("settings", settings)
        probe.set_user_attr("created", utc_now())
    elif stored != settings:
        diff = sorted(k for k in settings if stored.get(k) != settings[k])
        raise ValueError(
            f"storage {str(db)!r} holds a study of {study_name} made with other settings "
            f"({', '.join(diff)}): use another storage file, or the same settings"
        )
    interrupted = _mark_interrupted(probe)
    already = len(probe.get_trials(deepcopy=False))
    derived = int(np.random.SeedSequence([sampler_seed, already]).generate_state(1)[0])
    pruner: optuna.pruners.BasePruner = (
        optuna.pruners.MedianPruner(n_startup_trials=5, n_warmup_steps=0)
        if len(train_seeds) > 1
        else optuna.pruners.NopPruner()
    )
    study = optuna.load_study(
        study_name=study_name,
        storage=url,
        sampler=optuna.samplers.TPESampler(seed=derived),
        pruner=pruner,
    )
    if n_trials and _needs_current(study):
        point = current_params(algo, base)
        study.enqueue_trial(
            point or {},
            user_attrs={"role": CURRENT_ROLE, "entry": base_name, "params_fixed": bool(point)},
        )

    def report(_: optuna.Study, t: FrozenTrial) -> None:
        if progress is None:
            return
        v = "" if t.value is None else f" value {t.value:.6g}"
        j = t.user_attrs.get("mean_objective")
        role = " [current entry]" if t.user_attrs.get("role") == CURRENT_ROLE else ""
        err = t.user_attrs.get("error")
        progress(
            f"trial {t.number}{role}: {t.state.name.lower()}{v}"
            + ("" if j is None else f" (mean J {j:.6g})")
            + (f" - {err}" if err else "")
            + f", {t.user_attrs.get('core_seconds', 0):.0f} core-s"
        )

    objective = _objective(
        env_id, algo, base, train_steps, train_seeds, eval_seeds, env_kwargs, backend
    )
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # as train(): one core, evaluation included
    started, revision = utc_now(), git_revision()
    try:
        if n_trials:
            study.optimize(
                objective,
                n_trials=n_trials,
                timeout=timeout,
                catch=(Exception,),
                callbacks=[report],
                gc_after_trial=True,
            )
    finally:
        torch.set_num_threads(threads)

    # ---- the result ------------------------------------------------------------------------
    trials = study.get_trials(deepcopy=False)
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    counts = {s.name.lower(): sum(t.state == s for t in trials) for s in TrialState}
    cur_t = next((t for t in complete if t.user_attrs.get("role") == CURRENT_ROLE), None)
    best = max(complete, key=lambda t: (t.value, -t.number)) if complete else None
    if best is None:
        written, why = False, "no trial completed"
    elif cur_t is None:
        written, why = False, "the current entry's trial did not complete: nothing to beat"
    elif best.number == cur_t.number or not best.value > cur_t.value:
        written, why = False, f"no trial beats the current entry (trial {cur_t.number})"
    elif best.user_attrs.get("infeasible_episodes", 0) > 0:
        written, why = (
            False,
            (
                f"trial {best.number} beats the current entry (trial {cur_t.number}) but violates "
                f"the constraints on {best.user_attrs['infeasible_episodes']} of "
                f"{len(train_seeds) * len(eval_seeds)} episodes: an infeasible entry is never "
                "written (its value ranks how far the runs miss the constraints, not J)"
            ),
        )
    elif not write:
        written, why = (
            False,
            (
                f"trial {best.number} beats the current entry (trial {cur_t.number}), but writing "
                "was not asked for"
            ),
        )
    else:
        written, why = (
            True,
            (
                f"trial {best.number} beats the current entry (trial {cur_t.number}): "
                f"{best.value:.6g} > {cur_t.value:.6g}"
            ),
        )
    summary_file = (
        Path(summary_path)
        if summary_path is not None
        else (STUDIES_DIR / f"{algo}__{name}.yml" if write else db.with_suffix(".yml"))
    )
    shown = _display(summary_file)
    if written:
        try:  # the summary as seen from the hyperparameter file's folder, where it can be
            near = str(summary_file.resolve().relative_to(hp_path.resolve().parent))
        except ValueError:
            near = shown
        reason = f"{env_id} tuned with Optuna ({near})"
        comment = textwrap.wrap(
            f"Tuned with Optuna (TPE; baselines/rl/tuning.py) at {train_steps} env steps per "
            f"run{'' if backend == 'sb3' else f' on {backend}'}, {len(train_seeds)} training "
            f"seed(s), {len(trials)} trials: trial "
            f"{best.number}, value {best.value:.6g} against {cur_t.value:.6g} for the entry "
            f"before (trial {cur_t.number}). Study: {shown}",
            width=94,
        )
        write_entry(algo, env_id, best.user_attrs["hyperparams"], reason, comment, hp_path)

    core = sum(t.user_attrs.get("core_seconds", 0.0) for t in trials)
    probe_env = gym.make(env_id, **env_kwargs)
    sign = float(probe_env.unwrapped.problem.task.sign)
    probe_env.close()
    summary = {
        "format": SUMMARY_FORMAT,
        "env_id": env_id,
        "algo": algo,
        "study_name": study_name,
        "storage": _display(db),
        "entry_tuned_from": {"file": _display(hp_path), "entry": base_name},
        "sampler": f"TPESampler, seed derived from sampler_seed={sampler_seed} and the number "
        "of trials already in the study",
        "pruner": type(pruner).__name__,
        "trials": {
            "total": len(trials),
            "this_call": len(trials) - already,
            **{k: v for k, v in counts.items() if v},
            "interrupted_marked_failed_this_call": interrupted,
        },
        "train_steps_per_run": train_steps,
        "backend": backend,
        "train_seeds": list(train_seeds),
        "eval_seeds": list(eval_seeds),
        "env_kwargs": settings["env_kwargs"],
        "value": (
            f"maximised: mean over training seeds and evaluation episodes of sign * J (sign "
            f"{sign:+g}, {'maximised' if sign > 0 else 'minimised'} objective J = "
            f"info['objective'] at the end); an infeasible episode (info['violation'] > "
            f"{FEASIBILITY_TOL:g} at some step) scores sign * J - rho * V (rho: the env's "
            "constraint_penalty, V: info['l1_violation'])"
        ),
        "current_entry": _trial_summary(cur_t),
        "best": _trial_summary(best),
        "written": written,
        "written_why": why,
        "search_space": settings["search_space"],
        "core_seconds": round(core, 1),
        "core_hours": round(core / 3600.0, 3),
        "torch_threads": 1,
        "optuna_version": optuna.__version__,
        "versions": versions(),
        "created": study.user_attrs.get("created"),
        "this_call_started": started,
        "date": utc_now(),
        "git_revision": revision,  # at the start of this call
        "trials_table": [_trial_row(t) for t in trials],
    }
    summary_file.parent.mkdir(parents=True, exist_ok=True)
    header = (
        f"# Optuna study of {algo.upper()} on {env_id} (baselines/rl/tuning.py, "
        "`ocp-envs tune`).\n# Written by the tool: rerun or resume the study rather than edit.\n"
    )
    body = yaml.safe_dump(json.loads(json.dumps(summary, default=str)), sort_keys=False, width=100)
    tmp = summary_file.with_name(f".{summary_file.name}.tmp")
    tmp.write_text(header + body, encoding="utf-8")
    tmp.replace(summary_file)
    return TuneResult(study, summary, summary_file, written, hp_path if written else None)

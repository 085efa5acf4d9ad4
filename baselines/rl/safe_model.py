"""A trained agent as plain data: JSON description + weights, loaded without unpickling anything.

Why an SB3 model zip is code
----------------------------
``ALGO.load("model.zip")`` (stable-baselines3) reads the zip's ``data`` entry, a JSON document
whose non-JSON values (the observation and action spaces, ``policy_class``, ``lr_schedule``,
``policy_kwargs`` with its ``activation_fn``, ...) are base64-encoded cloudpickle byte strings, and
deserialises each with ``cloudpickle.loads``: a pickle may name any importable callable and its
arguments (``__reduce__``), so a crafted zip runs a command of its author's choosing while it is
being loaded, before any check of ours can look at it. The ``*.pth`` entries are read with
``torch.load``, which unpickles as well; SB3 2.x passes ``weights_only=True`` there, but older
SB3 releases and torch < 2.6 (whose default was ``weights_only=False``) run torch's legacy, full
unpickler. A ``vecnormalize.pkl`` next to a run is a plain pickle too. So a model zip from
anyone but oneself must be treated as a program, not as data.

What the safe path loads
------------------------
:func:`export_safe` (run by the model's owner, on files they trust: it loads them with SB3)
writes two files into a directory:

- ``policy.pt`` (``torch.save`` of the policy's ``state_dict``: tensors only) or, when the
  ``safetensors`` package is installed, ``policy.safetensors``;
- ``safe_model.json`` (:data:`JSON_NAME`), strict JSON: the algorithm, the policy class's
  constructor arguments (activation functions by name from :data:`ACTIVATIONS`), the spaces,
  the observation-normalisation statistics and the action rescaling of a run of
  ``ocp-envs train``, the env id, versions, and the weights file's SHA-256.

:func:`load_safe` reads the JSON with :func:`json.loads` (no pickle), validates every field
against allow-lists and numeric types, checks the weights file's SHA-256, builds the
algorithm's own SB3 policy class (PPO: ``ActorCriticPolicy``, SAC: ``SACPolicy``, TD3:
``TD3Policy``) from the description, loads the tensors with ``torch.load(...,
weights_only=True)`` (or ``safetensors.torch.load``), which refuses any pickled object that is
not a tensor or a plain container, and ``load_state_dict(strict=True)``. Nothing in the two
files can name a callable to be run. The result, a :class:`SafePolicy`, has SB3's ``predict``
and takes the env's raw observations and returns actions in the env's units, exactly as
:class:`baselines.rl.RLPolicy` does for a run.

Given an env, :func:`load_safe` refuses a model whose observation or action space differs from
the env's (:func:`check_spaces`: shape, dtype and bounds), so that a model trained on
``Pendulum-v1`` is not scored on ``ocp_envs/BatchReactor-v0`` (same shapes, other bounds).

The JSON format (``"format": "ocp-envs-safe-sb3"``, ``"format_version": 1``)::

    {
      "format": "ocp-envs-safe-sb3", "format_version": 1,
      "name": "ppo(seed=0)", "algo": "ppo",
      "policy_class": "stable_baselines3.common.policies.ActorCriticPolicy",
      "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "activation_fn": "Tanh",
                        "ortho_init": true, "use_sde": false, "log_std_init": 0.0,
                        "full_std": true, "use_expln": false, "squash_output": false,
                        "share_features_extractor": true, "normalize_images": true},
      "observation_space": {"type": "Box", "shape": [3], "dtype": "float64",
                            "low": [0.0, 0.0, 0.0], "high": [1.0, 1.0, 1.0]},
      "action_space": {... the env's action space: what predict returns ...},
      "policy_action_space": {... the space the network acts in ...},
      "action_rescale": null | {"low": -1.0, "high": 1.0},
      "observation_normalization": null | {"kind": "vecnormalize", "mean": [...],
                                           "var": [...], "epsilon": 1e-08, "clip_obs": 10.0},
      "env_id": "ocp_envs/BatchReactor-v0" | null, "env_kwargs": {...} | null,
      "weights": {"file": "policy.pt", "format": "torch-weights-only", "sha256": "<64 hex>",
                  "bytes": 12345},
      "source": {...}, "versions": {"python": "3.11.9", "torch": "...", ...},
      "created": "2026-01-31T12:00:00Z"
    }

Bounds are flat (row-major) lists of ``prod(shape)`` numbers, infinite ones written as the
strings ``"inf"`` / ``"-inf"``. ``action_rescale`` set: the network acts in ``[low, high]`` and
its action is mapped to ``action_space`` by the inverse of gymnasium's ``RescaleAction`` (as in
training), then clipped to the bounds. ``observation_normalization`` set: observations are
standardised with the frozen ``VecNormalize`` statistics, ``clip((obs - mean) / sqrt(var +
epsilon), -clip_obs, clip_obs)`` as float32, before the network sees them.
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import math
import re
import warnings
from collections.abc import Callable, Mapping
from importlib.util import find_spec
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.wrappers.utils import rescale_box
from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy

from baselines.actions import project
from ocp_envs.provenance import utc_now, versions, write_bytes_atomic, write_json_atomic

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.vec_env import VecNormalize

FORMAT = "ocp-envs-safe-sb3"
FORMAT_VERSION = 1
JSON_NAME = "safe_model.json"
"""The description's file name in an exported directory."""
TORCH_WEIGHTS = "policy.pt"
SAFETENSORS_WEIGHTS = "policy.safetensors"
WEIGHT_FORMATS = ("torch-weights-only", "safetensors")

POLICY_CLASSES: dict[str, type[BasePolicy]] = {
    "ppo": ActorCriticPolicy,
    "sac": SACPolicy,
    "td3": TD3Policy,
}
"""The SB3 policy class of each algorithm's ``"MlpPolicy"``: the only classes built."""

ACTIVATIONS: dict[str, type[torch.nn.Module]] = {
    name: getattr(torch.nn, name)
    for name in (
        "ReLU",
        "Tanh",
        "ELU",
        "LeakyReLU",
        "GELU",
        "SiLU",
        "Sigmoid",
        "Softplus",
        "SELU",
        "Mish",
        "Identity",
    )
}
"""Activation functions by name (``torch.nn.<name>``, built with their default arguments)."""

DTYPES = ("float16", "float32", "float64", "int8", "int16", "int32", "int64", "uint8")
"""Allowed dtypes of a Box space."""

MAX_JSON_BYTES = 32 * 2**20
MAX_WEIGHTS_BYTES = 1024 * 2**20
MAX_PARAMETERS = 50_000_000
"""The most parameters (all networks of the policy together, estimated from the description
before anything is built) that :func:`load_safe` allocates."""
MAX_LAYER = 16384
MAX_DEPTH = 32
MAX_SPACE_SIZE = 1_000_000
CHECK_SAMPLES = 16
"""Observations on which :func:`export_safe` checks the written model against the original."""

_BOOL, _FLOAT, _INT, _ARCH, _ACT = "bool", "float", "int", "net_arch", "activation"
_COMMON_KWARGS = {
    "net_arch": _ARCH,
    "activation_fn": _ACT,
    "share_features_extractor": _BOOL,
    "normalize_images": _BOOL,
}
POLICY_KWARGS: dict[str, dict[str, str]] = {
    "ppo": {
        **_COMMON_KWARGS,
        "ortho_init": _BOOL,
        "use_sde": _BOOL,
        "log_std_init": _FLOAT,
        "full_std": _BOOL,
        "use_expln": _BOOL,
        "squash_output": _BOOL,
    },
    "sac": {
        **_COMMON_KWARGS,
        "use_sde": _BOOL,
        "log_std_init": _FLOAT,
        "use_expln": _BOOL,
        "clip_mean": _FLOAT,
        "n_critics": _INT,
    },
    "td3": {**_COMMON_KWARGS, "n_critics": _INT},
}
"""The constructor arguments of each policy class that the description carries (all of them
required, no other allowed), with their kinds."""
_ARCH_KEYS = {"ppo": ("pi", "vf"), "sac": ("pi", "qf"), "td3": ("pi", "qf")}

_TOP_KEYS = frozenset(
    {
        "format",
        "format_version",
        "name",
        "algo",
        "policy_class",
        "policy_kwargs",
        "observation_space",
        "action_space",
        "policy_action_space",
        "action_rescale",
        "observation_normalization",
        "env_id",
        "env_kwargs",
        "weights",
        "source",
        "versions",
        "created",
    }
)
_OPTIONAL_KEYS = frozenset({"name", "env_id", "env_kwargs", "source", "versions", "created"})
_FILE_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")
_SHA_RE = re.compile(r"^[0-9a-f]{64}$")


class SafeModelError(ValueError):
    """A safe-model description or weights file that :func:`load_safe` refuses."""


def _class_name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


# ---- spaces ------------------------------------------------------------------------------------
def _number(x: float) -> float | str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if math.isnan(x):
        raise ValueError("a Box bound is NaN")
    return x


def space_to_json(space: spaces.Space) -> dict[str, Any]:
    """A Box space as JSON: ``{"type": "Box", "shape", "dtype", "low", "high"}`` (flat bounds,
    infinities as ``"inf"`` / ``"-inf"``). Other spaces are refused (the project's envs and
    SB3's continuous-action algorithms use Box spaces)."""
    if not isinstance(space, spaces.Box):
        raise ValueError(f"only Box spaces can be exported, got {space!r}")
    return {
        "type": "Box",
        "shape": [int(n) for n in space.shape],
        "dtype": str(space.dtype),
        "low": [_number(float(v)) for v in space.low.ravel().tolist()],
        "high": [_number(float(v)) for v in space.high.ravel().tolist()],
    }


def _floats(value: Any, what: str, n: int | None = None, finite: bool = True) -> np.ndarray:
    """A JSON list of numbers (``"inf"``/``"-inf"`` too when not ``finite``) as float64."""
    if not isinstance(value, list) or (n is not None and len(value) != n):
        size = "" if n is None else f" of {n}"
        raise SafeModelError(f"{what} must be a list{size} numbers, got {_short(value)}")
    out = np.empty(len(value), dtype=np.float64)
    for i, v in enumerate(value):
        if not finite and v in ("inf", "-inf"):
            out[i] = math.inf if v == "inf" else -math.inf
        elif isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            out[i] = v
        else:
            raise SafeModelError(f"{what}[{i}] = {_short(v)} is not a finite number")
    return out


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def space_from_json(value: Any, what: str = "space") -> spaces.Box:
    """The Box space of :func:`space_to_json`'s JSON, every field validated."""
    _keys(value, what, {"type", "shape", "dtype", "low", "high"})
    if value["type"] != "Box":
        raise SafeModelError(f"{what}.type = {_short(value['type'])}; only 'Box' is supported")
    shape = value["shape"]
    if (
        not isinstance(shape, list)
        or len(shape) > 8
        or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in shape)
    ):
        raise SafeModelError(f"{what}.shape = {_short(shape)} must be a list of integers >= 1")
    size = math.prod(shape)
    if size > MAX_SPACE_SIZE:
        raise SafeModelError(f"{what}.shape = {shape}: more than {MAX_SPACE_SIZE} elements")
    dtype = value["dtype"]
    if dtype not in DTYPES:
        raise SafeModelError(f"{what}.dtype = {_short(dtype)}; allowed: {', '.join(DTYPES)}")
    low = _floats(value["low"], f"{what}.low", size, finite=False)
    high = _floats(value["high"], f"{what}.high", size, finite=False)
    if np.any(low > high):
        raise SafeModelError(f"{what}: low > high")
    dt = np.dtype(dtype)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            return spaces.Box(
                low.reshape(shape).astype(dt), high.reshape(shape).astype(dt), tuple(shape), dt
            )
    except (ValueError, TypeError, OverflowError) as exc:
        raise SafeModelError(f"{what}: not a valid Box ({exc})") from None


def _box_differences(model: spaces.Box, env: spaces.Box) -> list[str]:
    if model.shape != env.shape:
        return [f"shape {model.shape} vs {env.shape}"]
    out = []
    if model.dtype != env.dtype:
        out.append(f"dtype {model.dtype} vs {env.dtype}")
    for bound in ("low", "high"):
        a = np.asarray(getattr(model, bound), dtype=np.float64).ravel()
        b = np.asarray(getattr(env, bound), dtype=np.float64).ravel()
        bad = np.flatnonzero(~((a == b) | (np.isnan(a) & np.isnan(b))))
        if bad.size:
            shown = ", ".join(f"{bound}[{i}] {a[i]:g} vs {b[i]:g}" for i in bad[:3])
            more = f" (and {bad.size - 3} more)" if bad.size > 3 else ""
            out.append(shown + more)
    return out


def check_spaces(model_obs_space: spaces.Space, model_act_space: spaces.Space, env: Any) -> None:
    """Refuse a model whose spaces differ from the env's, with a ``ValueError`` naming both.

    Box spaces must agree in shape, dtype and both bounds exactly (a model trained on
    ``Pendulum-v1`` has the shapes of ``ocp_envs/BatchReactor-v0`` but other bounds); other
    spaces must be equal. ``env`` is a Gymnasium env, or anything with ``observation_space``
    and ``action_space`` (e.g. a :class:`SafePolicy`). For a trusted SB3 zip trained on the
    raw env, pass ``model.observation_space, model.action_space``; for a run of ``ocp-envs
    train`` (whose network acts in [-1, 1]) pass :func:`policy_spaces` of its ``RLPolicy``.
    """
    problems = []
    pairs = (
        ("observation", model_obs_space, env.observation_space),
        ("action", model_act_space, env.action_space),
    )
    for what, ours, theirs in pairs:
        if isinstance(ours, spaces.Box) and isinstance(theirs, spaces.Box):
            diff = _box_differences(ours, theirs)
        elif type(ours) is not type(theirs) or ours != theirs:
            diff = [f"{type(ours).__name__} vs {type(theirs).__name__}"]
        else:
            diff = []
        if diff:
            problems.append(
                f"{what} space: the model's {ours!r} vs the env's {theirs!r} ({'; '.join(diff)})"
            )
    if problems:
        spec = getattr(env, "spec", None)
        env_name = getattr(spec, "id", None) or type(getattr(env, "unwrapped", env)).__name__
        raise ValueError(
            f"the model does not fit the env {env_name}: " + "; ".join(problems) + ". It was "
            "trained on another env (or another configuration of this one); evaluate it on "
            "the env it was trained on"
        )


def policy_spaces(policy: Any) -> tuple[spaces.Space, spaces.Space]:
    """``(observation space, action space)`` that a policy takes and returns, in the env's
    units: of a :class:`SafePolicy`, of a :class:`baselines.rl.RLPolicy` (the run's action
    space, not the [-1, 1] box its network acts in) or of an SB3 model; for
    :func:`check_spaces`."""
    if isinstance(policy, SafePolicy):
        return policy.observation_space, policy.action_space
    config = getattr(policy, "config", None)
    model = getattr(policy, "model", None)
    if isinstance(config, Mapping) and model is not None and "action_space" in config:
        a = config["action_space"]
        dtype = np.dtype(a["dtype"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            act = spaces.Box(
                np.asarray(a["low"], dtype=dtype), np.asarray(a["high"], dtype=dtype), dtype=dtype
            )
        return model.observation_space, act
    return policy.observation_space, policy.action_space


# ---- export ------------------------------------------------------------------------------------
def _algo_of(model: BaseAlgorithm) -> str:
    from baselines.rl.training import ALGO_CLASSES

    for name, cls in ALGO_CLASSES.items():
        if type(model) is cls:
            return name
    raise ValueError(
        f"{type(model).__name__} cannot be exported; allowed: "
        + ", ".join(_class_name(c) for c in ALGO_CLASSES.values())
    )


def _activation_name(cls: Any) -> str:
    for name, allowed in ACTIVATIONS.items():
        if cls is allowed:
            return name
    raise ValueError(
        f"activation_fn {cls!r} cannot be exported; allowed: torch.nn."
        + ", torch.nn.".join(ACTIVATIONS)
    )


def _arch_to_json(arch: Any) -> list[int] | dict[str, list[int]]:
    if isinstance(arch, Mapping):
        return {str(k): [int(n) for n in v] for k, v in arch.items()}
    return [int(n) for n in arch]


def policy_kwargs_of(algo: str, policy: BasePolicy) -> dict[str, Any]:
    """The constructor arguments (:data:`POLICY_KWARGS`) that rebuild ``policy``'s networks."""
    if type(policy) is not POLICY_CLASSES[algo]:
        raise ValueError(
            f"the {algo} policy is a {_class_name(type(policy))}; only "
            f"{_class_name(POLICY_CLASSES[algo])} ('MlpPolicy') can be exported"
        )
    p: Any = policy
    if p.features_extractor_class is not FlattenExtractor or p.features_extractor_kwargs:
        raise ValueError(
            f"features extractor {p.features_extractor_class!r} "
            f"({p.features_extractor_kwargs}) cannot be exported; only FlattenExtractor without "
            "arguments"
        )
    kw: dict[str, Any] = {
        "net_arch": _arch_to_json(p.net_arch),
        "activation_fn": _activation_name(p.activation_fn),
        "share_features_extractor": bool(p.share_features_extractor),
        "normalize_images": bool(p.normalize_images),
    }
    if algo == "ppo":
        dist = p.dist_kwargs or {}
        kw.update(
            ortho_init=bool(p.ortho_init),
            use_sde=bool(p.use_sde),
            log_std_init=float(p.log_std_init),
            full_std=bool(dist.get("full_std", True)),
            use_expln=bool(dist.get("use_expln", False)),
            squash_output=bool(dist.get("squash_output", False)),
        )
    elif algo == "sac":
        kw.update(
            use_sde=bool(p.actor_kwargs["use_sde"]),
            log_std_init=float(p.actor_kwargs["log_std_init"]),
            use_expln=bool(p.actor_kwargs["use_expln"]),
            clip_mean=float(p.actor_kwargs["clip_mean"]),
            n_critics=int(p.critic_kwargs["n_critics"]),
        )
    else:
        kw.update(n_critics=int(p.critic_kwargs["n_critics"]))
    return kw


def _normalization_of(vecnorm: VecNormalize | None) -> dict[str, Any] | None:
    if vecnorm is None or not vecnorm.norm_obs:
        return None
    rms = vecnorm.obs_rms
    if isinstance(rms, Mapping):
        raise ValueError("VecNormalize of a Dict observation space cannot be exported")
    mean = np.asarray(rms.mean, dtype=np.float64).ravel()
    var = np.asarray(rms.var, dtype=np.float64).ravel()
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var))):
        raise ValueError("the VecNormalize statistics are not finite")
    return {
        "kind": "vecnormalize",
        "mean": mean.tolist(),
        "var": var.tolist(),
        "epsilon": float(vecnorm.epsilon),
        "clip_obs": float(vecnorm.clip_obs),
    }


def _normalizes(model: BaseAlgorithm) -> bool:
    """Whether the model's (training) env normalises observations."""
    from stable_baselines3.common.vec_env import VecNormalize

    venv = model.get_env()
    return isinstance(venv, VecNormalize) and bool(venv.norm_obs)


def _env_id_of(model: BaseAlgorithm) -> str | None:
    """The env id of the env a model was built with, when it still has one."""
    venv = model.get_env()
    if venv is None:
        return None
    try:
        spec = venv.get_attr("spec", [0])[0]
    except Exception:  # an env without a spec, or a vec env without get_attr
        return None
    env_id = getattr(spec, "id", None)
    return env_id if isinstance(env_id, str) else None


def _weights_bytes(policy: BasePolicy) -> tuple[bytes, str, str]:
    state = {k: v.detach().cpu().contiguous().clone() for k, v in policy.state_dict().items()}
    if find_spec("safetensors") is not None:
        from safetensors.torch import save

        return save(state), SAFETENSORS_WEIGHTS, "safetensors"
    buf = io.BytesIO()
    torch.save(state, buf)
    return buf.getvalue(), TORCH_WEIGHTS, "torch-weights-only"


def export_safe(
    model: BaseAlgorithm | Any | str | Path,
    directory: str | Path,
    *,
    algo: str | None = None,
    env_id: str | None = None,
    vecnormalize: VecNormalize | None = None,
    check: bool = True,
) -> Path:
    """Write ``model`` as a safe model into ``directory``: the weights and ``safe_model.json``.

    Run it on your own files only: it loads them with SB3 (and ``vecnormalize.pkl`` with
    pickle). The weights file is written first, the JSON last (atomically: a directory without
    it holds no finished export).

    Args:
        model: an SB3 PPO/SAC/TD3 model with an ``"MlpPolicy"``; a run of ``ocp-envs train``
            (its directory, its ``model.zip`` with ``config.json`` next to it, or its
            :class:`~baselines.rl.RLPolicy`), exported with the run's ``VecNormalize``
            statistics and action rescaling; or the path of a bare SB3 model zip (give
            ``algo``).
        directory: where to write (created).
        algo: ``"ppo"``, ``"sac"`` or ``"td3"`` for a bare zip (ignored otherwise, except that
            it must agree).
        env_id: the env id to record (default: the run's, or the model's env's when it has
            one); informative, :func:`load_safe` checks spaces, not ids.
        vecnormalize: for an SB3 model trained under ``VecNormalize``: its statistics, applied
            (frozen) to every observation by the exported policy. ``None`` for a bare model:
            the exported policy is ``model.predict`` on raw observations.
        check: load the written model back with :func:`load_safe` and compare its
            deterministic actions with the original's on :data:`CHECK_SAMPLES` observations
            drawn from the observation space; a difference raises ``RuntimeError``.

    Returns:
        The path of ``safe_model.json``.
    """
    from baselines.rl.policy import RLPolicy
    from baselines.rl.training import ALGO_CLASSES, CONFIG_NAME

    if isinstance(model, str | Path):
        path = Path(model)
        run_dir = path if path.is_dir() else path.parent
        if (run_dir / CONFIG_NAME).is_file():
            model = RLPolicy(path)
        elif path.is_file():
            if algo not in ALGO_CLASSES:
                raise ValueError(
                    f"{str(path)!r} is a bare model zip: give algo= ({', '.join(ALGO_CLASSES)})"
                )
            model = ALGO_CLASSES[algo].load(path, device="cpu")
        else:
            raise FileNotFoundError(f"no model or training run at {str(path)!r}")

    source: dict[str, Any]
    rescale: dict[str, float] | None = None
    if isinstance(model, RLPolicy):
        run = model
        if run.backend != "sb3":
            raise ValueError(f"a run of backend {run.backend!r} cannot be exported; only sb3")
        sb3 = run.model
        name = run.name
        env_id = env_id or run.env_id
        env_kwargs = run.config.get("env_kwargs")
        obs_space, act_space = policy_spaces(run)
        lo, hi = run.config["action_space"].get("rescaled_to", [-1.0, 1.0])
        rescale = {"low": float(lo), "high": float(hi)}
        normalization = _normalization_of(run._vecnorm)  # the run's frozen statistics
        source = {
            "kind": "ocp-envs train run",
            "seed": run.seed,
            "config_format": run.config.get("format"),
            "git_revision": run.config.get("git_revision"),
            "env_steps": run.config.get("env_steps"),
        }

        def reference(obs: np.ndarray) -> np.ndarray:
            return np.asarray(run.predict(obs, deterministic=True)[0])
    else:
        sb3 = model
        name = _algo_of(sb3)
        env_id = env_id or _env_id_of(sb3)
        env_kwargs = None
        obs_space, act_space = sb3.observation_space, sb3.action_space
        normalization = _normalization_of(vecnormalize)
        source = {"kind": "stable-baselines3 model", "num_timesteps": int(sb3.num_timesteps)}
        if vecnormalize is None and _normalizes(sb3):
            warnings.warn(
                "the model's env is a VecNormalize, but vecnormalize= was not given: the "
                "exported policy sees raw observations (as model.predict does); pass "
                "vecnormalize=model.get_env() to export the statistics",
                stacklevel=2,
            )

        def reference(obs: np.ndarray) -> np.ndarray:
            x = obs if vecnormalize is None else vecnormalize.normalize_obs(obs)
            return np.asarray(sb3.predict(x, deterministic=True)[0])

    kind = _algo_of(sb3)
    if algo is not None and algo != kind:
        raise ValueError(f"algo = {algo!r} but the model is a {kind} model")
    policy = sb3.policy
    data, weights_name, weights_format = _weights_bytes(policy)
    description = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "name": name,
        "algo": kind,
        "policy_class": _class_name(POLICY_CLASSES[kind]),
        "policy_kwargs": policy_kwargs_of(kind, policy),
        "observation_space": space_to_json(obs_space),
        "action_space": space_to_json(act_space),
        "policy_action_space": space_to_json(sb3.action_space),
        "action_rescale": rescale,
        "observation_normalization": normalization,
        "env_id": env_id,
        "env_kwargs": env_kwargs,
        "weights": {
            "file": weights_name,
            "format": weights_format,
            "sha256": hashlib.sha256(data).hexdigest(),
            "bytes": len(data),
        },
        "source": source,
        "versions": versions(("ocp-envs", "numpy", "gymnasium", "stable-baselines3", "torch")),
        "created": utc_now(),
    }
    if weights_format == "safetensors":
        description["versions"].update(versions(("safetensors",)))
    # validate what we are about to write exactly as load_safe will read it
    _validate(json.loads(json.dumps(description, allow_nan=False)))

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / JSON_NAME
    json_path.unlink(missing_ok=True)  # no description of stale weights
    write_bytes_atomic(out / weights_name, data)
    write_json_atomic(json_path, description)
    if check:
        _check_export(json_path, obs_space, reference)
    return json_path


def _check_export(
    json_path: Path, obs_space: spaces.Space, reference: Callable[[np.ndarray], np.ndarray]
) -> None:
    loaded = load_safe(json_path)
    obs_space = _seeded_copy(obs_space)
    obs = np.stack([obs_space.sample() for _ in range(CHECK_SAMPLES)])
    want = reference(obs)
    got = np.asarray(loaded.predict(obs, deterministic=True)[0])
    if want.shape != got.shape or not np.allclose(got, want, rtol=1e-5, atol=1e-6):
        raise RuntimeError(
            f"{json_path}: the exported policy's actions differ from the original's "
            f"(largest difference {np.max(np.abs(got - want)) if got.shape == want.shape else '?'})"
        )


def _seeded_copy(space: spaces.Space) -> spaces.Space:
    copy = spaces.Box(space.low, space.high, space.shape, space.dtype)  # type: ignore[attr-defined]
    copy.seed(0)
    return copy


# ---- validation --------------------------------------------------------------------------------
def _keys(
    value: Any,
    what: str,
    required: set[str] | frozenset[str],
    optional: frozenset[str] = frozenset(),
) -> None:
    if not isinstance(value, dict):
        raise SafeModelError(f"{what} must be a JSON object, got {_short(value)}")
    missing = sorted(set(required) - set(value))
    unknown = sorted(set(value) - set(required) - optional)
    if missing:
        raise SafeModelError(f"{what}: missing {', '.join(missing)}")
    if unknown:
        raise SafeModelError(f"{what}: unknown field(s) {', '.join(map(repr, unknown))}")


def _widths(value: Any, what: str) -> list[int]:
    if not isinstance(value, list) or len(value) > MAX_DEPTH:
        raise SafeModelError(f"{what} must be a list of at most {MAX_DEPTH} layer widths")
    for n in value:
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_LAYER:
            raise SafeModelError(f"{what}: width {_short(n)} is not an integer in 1..{MAX_LAYER}")
    return list(value)


def _net_arch(value: Any, algo: str) -> tuple[Any, list[int], list[int]]:
    """The net_arch (as SB3 takes it) and the actor's and critic's hidden layers."""
    keys = _ARCH_KEYS[algo]
    if isinstance(value, list):
        arch = _widths(value, "policy_kwargs.net_arch")
        return arch, arch, arch
    if isinstance(value, dict):
        required = frozenset(keys) if algo != "ppo" else frozenset()
        _keys(value, "policy_kwargs.net_arch", required, frozenset(keys))
        parts = {k: _widths(v, f"policy_kwargs.net_arch.{k}") for k, v in value.items()}
        return parts, parts.get(keys[0], []), parts.get(keys[1], [])
    raise SafeModelError(
        f"policy_kwargs.net_arch must be a list of widths or an object with "
        f"{' and '.join(keys)}, got {_short(value)}"
    )


def _mlp_size(n_in: int, hidden: list[int], n_out: int) -> int:
    widths = [n_in, *hidden, n_out]
    return sum((a + 1) * b for a, b in itertools.pairwise(widths))


def _policy_kwargs(value: Any, algo: str, obs_dim: int, act_dim: int) -> dict[str, Any]:
    schema = POLICY_KWARGS[algo]
    _keys(value, "policy_kwargs", frozenset(schema))
    kw: dict[str, Any] = {}
    for key, kind in schema.items():
        v = value[key]
        what = f"policy_kwargs.{key}"
        if kind == _BOOL:
            if not isinstance(v, bool):
                raise SafeModelError(f"{what} = {_short(v)} must be true or false")
            kw[key] = v
        elif kind == _FLOAT:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise SafeModelError(f"{what} = {_short(v)} must be a finite number")
            kw[key] = float(v)
        elif kind == _INT:
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 16:
                raise SafeModelError(f"{what} = {_short(v)} must be an integer in 1..16")
            kw[key] = v
        elif kind == _ACT:
            if not isinstance(v, str) or v not in ACTIVATIONS:
                raise SafeModelError(
                    f"{what} = {_short(v)} is not an allowed activation; allowed: "
                    + ", ".join(ACTIVATIONS)
                )
            kw[key] = ACTIVATIONS[v]
    arch, actor, critic = _net_arch(value["net_arch"], algo)
    kw["net_arch"] = arch
    if algo == "ppo":
        if kw["squash_output"] and not kw["use_sde"]:
            raise SafeModelError("policy_kwargs: squash_output needs use_sde (SB3)")
        size = _mlp_size(obs_dim, actor, act_dim) + _mlp_size(obs_dim, critic, 1)
    elif algo == "sac":
        critics = 2 * kw["n_critics"] * _mlp_size(obs_dim + act_dim, critic, 1)
        size = _mlp_size(obs_dim, actor, 2 * act_dim) + critics
    else:
        critics = 2 * kw["n_critics"] * _mlp_size(obs_dim + act_dim, critic, 1)
        size = 2 * _mlp_size(obs_dim, actor, act_dim) + critics
    if size > MAX_PARAMETERS:
        raise SafeModelError(
            f"policy_kwargs: the networks would have about {size} parameters, more than "
            f"{MAX_PARAMETERS}"
        )
    return kw


def _normalization(value: Any, size: int) -> dict[str, Any] | None:
    if value is None:
        return None
    what = "observation_normalization"
    _keys(value, what, {"kind", "mean", "var", "epsilon", "clip_obs"})
    if value["kind"] != "vecnormalize":
        raise SafeModelError(f"{what}.kind = {_short(value['kind'])}; only 'vecnormalize'")
    mean = _floats(value["mean"], f"{what}.mean", size)
    var = _floats(value["var"], f"{what}.var", size)
    if np.any(var < 0):
        raise SafeModelError(f"{what}.var has negative entries")
    out: dict[str, Any] = {"mean": mean, "var": var}
    for key in ("epsilon", "clip_obs"):
        v = value[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
            raise SafeModelError(f"{what}.{key} = {_short(v)} must be a positive number")
        out[key] = float(v)
    return out


def _validate(d: Any) -> dict[str, Any]:
    """The description ``d`` (parsed JSON) checked field by field; returns what building the
    policy needs (spaces, policy kwargs, normalisation, rescaling, weights entry)."""
    _keys(d, "the description", _TOP_KEYS - _OPTIONAL_KEYS, _OPTIONAL_KEYS)
    if d["format"] != FORMAT or d["format_version"] != FORMAT_VERSION:
        raise SafeModelError(
            f"format {_short(d['format'])} version {_short(d['format_version'])} is not "
            f"supported (expected {FORMAT!r} version {FORMAT_VERSION})"
        )
    algo = d["algo"]
    if not isinstance(algo, str) or algo not in POLICY_CLASSES:
        raise SafeModelError(
            f"algo = {_short(algo)} is not allowed; allowed: {', '.join(POLICY_CLASSES)}"
        )
    cls = POLICY_CLASSES[algo]
    if d["policy_class"] != _class_name(cls):
        raise SafeModelError(
            f"policy_class = {_short(d['policy_class'])}: a {algo} model's policy class is "
            f"{_class_name(cls)}"
        )
    obs = space_from_json(d["observation_space"], "observation_space")
    act = space_from_json(d["action_space"], "action_space")
    net_act = space_from_json(d["policy_action_space"], "policy_action_space")
    if not np.issubdtype(act.dtype, np.floating) or not np.issubdtype(net_act.dtype, np.floating):
        raise SafeModelError("the action spaces of a continuous-action policy must be float")
    if net_act.shape != act.shape:
        raise SafeModelError(
            f"policy_action_space has shape {net_act.shape}, action_space {act.shape}"
        )
    rescale = d["action_rescale"]
    if rescale is None:
        if _box_differences(net_act, act):
            raise SafeModelError("without action_rescale, policy_action_space must be action_space")
        to_env = None
    else:
        _keys(rescale, "action_rescale", {"low", "high"})
        lo, hi = _floats([rescale["low"], rescale["high"]], "action_rescale [low, high]", 2)
        if not lo < hi:
            raise SafeModelError("action_rescale: low must be < high")
        if not (np.all(net_act.low == lo) and np.all(net_act.high == hi)):
            raise SafeModelError("policy_action_space must be the action_rescale box")
        if not (np.all(np.isfinite(act.low)) and np.all(np.isfinite(act.high))):
            raise SafeModelError("action_rescale needs a bounded action_space")
        # the inverse of RescaleAction(env, lo, hi), built as the wrapper builds it
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            _, _, to_env = rescale_box(act, np.float64(lo), np.float64(hi))
    obs_dim, act_dim = math.prod(obs.shape), math.prod(act.shape)
    kwargs = _policy_kwargs(d["policy_kwargs"], algo, obs_dim, act_dim)
    norm = _normalization(d["observation_normalization"], obs_dim)
    w = d["weights"]
    _keys(w, "weights", {"file", "format", "sha256", "bytes"})
    if not isinstance(w["file"], str) or not _FILE_RE.match(w["file"]) or ".." in w["file"]:
        raise SafeModelError(
            f"weights.file = {_short(w['file'])} must be a plain file name next to the JSON"
        )
    if w["format"] not in WEIGHT_FORMATS:
        raise SafeModelError(
            f"weights.format = {_short(w['format'])}; allowed: {', '.join(WEIGHT_FORMATS)}"
        )
    if not isinstance(w["sha256"], str) or not _SHA_RE.match(w["sha256"]):
        raise SafeModelError("weights.sha256 must be 64 lower-case hex digits")
    n = w["bytes"]
    if isinstance(n, bool) or not isinstance(n, int) or not 0 < n <= MAX_WEIGHTS_BYTES:
        raise SafeModelError(f"weights.bytes = {_short(n)} must be in 1..{MAX_WEIGHTS_BYTES}")
    for key in ("name", "env_id", "created"):
        v = d.get(key)
        if v is not None and (not isinstance(v, str) or len(v) > 200):
            raise SafeModelError(f"{key} must be a string of at most 200 characters or null")
    for key in ("env_kwargs", "source", "versions"):
        v = d.get(key)
        if v is not None and not isinstance(v, dict):
            raise SafeModelError(f"{key} must be a JSON object or null")
    return {
        "algo": algo,
        "cls": cls,
        "kwargs": kwargs,
        "obs": obs,
        "act": act,
        "net_act": net_act,
        "to_env": to_env,
        "norm": norm,
        "weights": w,
    }


def _strict_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise SafeModelError(f"duplicate JSON key {k!r}")
        out[k] = v
    return out


def _no_constant(name: str) -> Any:
    raise SafeModelError(f"{name} is not JSON (NaN and infinities are written as strings)")


# ---- loading -----------------------------------------------------------------------------------
def _shorten(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _torch_reason(exc: Exception) -> str:
    """The reason in torch's weights-only error (not its advice to load without it)."""
    text = str(exc)
    m = re.search(r"WeightsUnpickler error:\s*(.+?)(?:\. Please|\n\n|$)", text, re.DOTALL)
    reason = " ".join((m.group(1) if m else text.splitlines()[0] if text else "").split())
    reason = _shorten(reason, 160)
    return f"{type(exc).__name__}: {reason}" if reason else type(exc).__name__


def _load_tensors(data: bytes, fmt: str, where: Path) -> dict[str, torch.Tensor]:
    try:
        if fmt == "safetensors":
            if find_spec("safetensors") is None:
                raise SafeModelError(
                    f"{where} is a safetensors file: pip install safetensors to load it"
                )
            from safetensors.torch import load

            state = load(data)
        else:
            with warnings.catch_warnings():  # e.g. "Detected pickle protocol 4"
                warnings.simplefilter("ignore", UserWarning)
                state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except SafeModelError:
        raise
    except Exception as exc:  # torch's weights-only unpickler refuses anything but tensors
        raise SafeModelError(
            f"{where}: refused by the weights-only loader: it holds something other than "
            f"tensors, or is no weights file ({_torch_reason(exc)}); nothing in it was run"
        ) from None
    if not isinstance(state, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in state.items()
    ):
        raise SafeModelError(f"{where} must hold a mapping of names to tensors")
    return state


class SafePolicy:
    """A policy rebuilt by :func:`load_safe`: SB3's ``predict`` on the env's raw observations.

    ``predict`` applies the frozen observation statistics (if any), asks the SB3 policy, and
    maps its action back to the env's units (if the network acts in a rescaled box), clipped
    to the bounds, as :class:`baselines.rl.RLPolicy` does. It takes one observation or a batch.

    Attributes:
        name: the description's name (e.g. ``"ppo(seed=0)"``); may be reassigned.
        algo: ``"ppo"``, ``"sac"`` or ``"td3"``.
        env_id: the env id the model was exported with (informative), or ``None``.
        policy: the SB3 policy (``ActorCriticPolicy``, ``SACPolicy`` or ``TD3Policy``).
        observation_space, action_space: what ``predict`` takes and returns.
        description: the validated JSON description.
        path: the JSON file; ``json_sha256``, ``weights_sha256``: the two files' hashes.
    """

    batched = True
    """``predict`` takes a batch of observations (the leaderboard runs its seeds as one)."""

    def __init__(
        self,
        policy: BasePolicy,
        checked: dict[str, Any],
        description: dict[str, Any],
        path: Path,
        json_sha256: str,
    ):
        self.policy = policy
        self.description = description
        self.path = path
        self.json_sha256 = json_sha256
        self.weights_sha256: str = checked["weights"]["sha256"]
        self.algo: str = checked["algo"]
        self.env_id: str | None = description.get("env_id")
        self.name: str = description.get("name") or self.algo
        self.observation_space: spaces.Box = checked["obs"]
        self.action_space: spaces.Box = checked["act"]
        self._to_env = checked["to_env"]
        self._norm = checked["norm"]
        if self._norm is not None:
            shape = self.observation_space.shape
            self._norm["mean"] = self._norm["mean"].reshape(shape)
            self._norm["var"] = self._norm["var"].reshape(shape)
        self._dtype = self.action_space.dtype
        self._low, self._high = self.action_space.low, self.action_space.high
        self._torch_state: torch.Tensor | None = None

    def reset(self, seed: int | None = None) -> None:
        """Seed the sampling of ``predict(..., deterministic=False)`` (a private torch
        generator state; the global one is left alone)."""
        if seed is not None:
            from baselines.rl.policy import seeded_torch_state

            self._torch_state = seeded_torch_state(seed)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """The observation as the network sees it (after the frozen statistics, if any)."""
        obs = np.asarray(obs)
        n = self._norm
        if n is None:
            return obs
        z = np.clip(
            (obs - n["mean"]) / np.sqrt(n["var"] + n["epsilon"]), -n["clip_obs"], n["clip_obs"]
        )
        return z.astype(np.float32)

    def predict(
        self,
        obs: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The action for a raw env observation (or a batch of them), in the env's units."""
        x = self.normalize(obs)
        if deterministic:
            action, state = self.policy.predict(x, state, episode_start, deterministic=True)
        else:
            with torch.random.fork_rng(devices=[]):
                if self._torch_state is not None:
                    torch.set_rng_state(self._torch_state)
                action, state = self.policy.predict(x, state, episode_start, deterministic=False)
                self._torch_state = torch.get_rng_state()
        if self._to_env is None:
            return action, state
        u = self._to_env(np.asarray(action, dtype=self._dtype))
        if u.ndim > 1:
            u = np.minimum(np.maximum(u, self._low), self._high)
        else:
            u = project(u, self._low, self._high)
        return u.astype(self._dtype, copy=False), state

    def __repr__(self) -> str:
        return f"SafePolicy({self.name}, env={self.env_id}, {self.path})"


def load_safe(directory_or_json: str | Path, env: Any = None) -> SafePolicy:
    """Load a model written by :func:`export_safe` without unpickling anything.

    Args:
        directory_or_json: the exported directory (holding ``safe_model.json``) or the JSON.
        env: a Gymnasium env (or anything with ``observation_space`` and ``action_space``);
            given, a model whose spaces differ from the env's is refused
            (:func:`check_spaces`, ``ValueError``).

    Returns:
        The :class:`SafePolicy`.

    Raises:
        SafeModelError: (a ``ValueError``) a field that is not allowed or not valid, a weights
            file whose SHA-256 or size is not the description's, or whose content is not
            tensors only (a pickle of anything else is refused by the weights-only loader
            before any of its code can run), or tensors that do not fit the policy.
        FileNotFoundError: a missing file.
    """
    path = Path(directory_or_json)
    if path.is_dir():
        path = path / JSON_NAME
    if not path.is_file():
        raise FileNotFoundError(f"no safe model at {str(path)!r} (expected {JSON_NAME})")
    if path.stat().st_size > MAX_JSON_BYTES:
        raise SafeModelError(f"{path} is larger than {MAX_JSON_BYTES} bytes")
    raw = path.read_bytes()
    try:
        description = json.loads(
            raw.decode("utf-8"), object_pairs_hook=_strict_object, parse_constant=_no_constant
        )
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SafeModelError(f"{path} is not JSON: {exc}") from None
    try:
        checked = _validate(description)
    except SafeModelError as exc:
        raise SafeModelError(f"{path}: {exc}") from None
    if env is not None:
        check_spaces(checked["obs"], checked["act"], env)

    w = checked["weights"]
    weights_path = path.parent / w["file"]
    if not weights_path.is_file():
        raise FileNotFoundError(f"weights file {str(weights_path)!r} of {path} is missing")
    if weights_path.stat().st_size != w["bytes"]:
        raise SafeModelError(
            f"{weights_path} has {weights_path.stat().st_size} bytes, the description says "
            f"{w['bytes']}: not the exported weights"
        )
    data = weights_path.read_bytes()  # read once: what is hashed is what is loaded
    digest = hashlib.sha256(data).hexdigest()
    if digest != w["sha256"]:
        raise SafeModelError(
            f"{weights_path}: SHA-256 {digest} is not the description's {w['sha256']}: the "
            "weights file or the description was changed after export; refused"
        )
    state = _load_tensors(data, w["format"], weights_path)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        policy = checked["cls"](
            observation_space=checked["obs"],
            action_space=checked["net_act"],
            lr_schedule=lambda _: 0.0,
            **checked["kwargs"],
        )
    try:
        policy.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise SafeModelError(
            f"{weights_path}: the tensors do not fit the described {checked['algo']} policy "
            f"({_shorten(' '.join(str(exc).split()), 300)})"
        ) from None
    policy.set_training_mode(False)
    return SafePolicy(policy, checked, description, path, hashlib.sha256(raw).hexdigest())

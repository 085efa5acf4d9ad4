"""A user's policy run where it can be stopped: in a worker process, or a thread, with a deadline.

A submitted policy is untrusted code. ``ocp-envs evaluate`` builds and runs it in a worker
process of its own (:class:`PolicyWorker`, the ``spawn`` start method: nothing of the parent's
state, threads or open files is inherited), and the evaluation talks to it over a pipe: one
message per ``reset`` and per action. Whatever the policy does there, the evaluation goes on to a
clear report naming the env, the episode seed and the step:

- it never returns (a hang, an endless loop): the parent waits at most the step time limit for
  each action (the load limit for building it), then kills the process;
- it calls ``sys.exit`` or raises ``KeyboardInterrupt`` (at import, when built, in ``predict``):
  caught in the worker and reported as such, never a silent exit 0 of the evaluation;
- it crashes the interpreter (a segfault, ``os._exit``): the pipe closes, the exit code is
  reported.

A policy object handed to :func:`leaderboards.submit.evaluate_policy` from Python runs in the
caller's process; with a step time limit each call runs in a worker thread (:class:`ThreadRunner`)
so that the evaluation stops at the deadline (a thread cannot be killed: the abandoned call keeps
running in the background; give the policy as a ``module:factory`` spec to have it run, and
stopped, in a worker process).

The pipe's round trip is part of the measured step time of a policy in a worker process
(observations and actions travel as raw float64 bytes, everything else as JSON; BENCHMARKS.md,
``policy_worker``, measures what it adds per env step): compare the step times of submitted
entries with each other, not at that resolution with the built-in ones.

The worker is a boundary for failures, not for security: it runs the policy with the caller's
rights (it can read and write the caller's files). The parent unpickles nothing the worker sends,
so a policy cannot run code in the evaluation itself; a policy nobody vouches for belongs in a
container or a virtual machine as well.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import json
import multiprocessing as mp
import os
import pickle
import queue
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import gymnasium as gym

__all__ = [
    "LOAD_TIME_LIMIT",
    "MODEL_KINDS",
    "UNTRUSTED_ZIP",
    "Adapter",
    "PolicyFailure",
    "PolicySource",
    "PolicyWorker",
    "ThreadRunner",
    "as_action",
    "as_failure",
    "load_model",
    "module_provenance",
]

LOAD_TIME_LIMIT = 300.0
"""Seconds a worker process may take to import and build the policy (and its env)."""


_FAST = b"A"
"""First byte of a message that is a raw float64 array (an observation; seconds and an action):
no pickle on the step's round trip (a quarter of its time)."""
_JSON = b"J"
"""First byte of any other message of the worker: JSON."""


class PolicyFailure(RuntimeError):
    """The policy failed, hung or exited; the message says how (the caller adds where)."""


# ---- what the policy returns -----------------------------------------------------------------
def _describe(raw: Any) -> str:
    text = repr(raw)
    return text if len(text) <= 120 else text[:117] + "..."


def as_action(raw: Any) -> np.ndarray:
    """A policy's raw output as a float array, or :class:`PolicyFailure` naming what it was.

    Accepted: numbers, sequences and arrays of real numbers, torch tensors (detached and copied
    to the CPU, ``requires_grad`` or not). Refused: ``None``, booleans, complex numbers (their
    imaginary part would be dropped), strings and other objects."""
    if raw is None:
        raise PolicyFailure("the policy returned None, not an action")
    if hasattr(raw, "detach") and hasattr(raw, "cpu") and hasattr(raw, "numpy"):  # torch
        try:
            raw = raw.detach().cpu().numpy()
        except Exception as exc:  # e.g. a meta tensor
            raise PolicyFailure(f"the policy returned a tensor without values ({exc})") from None
    try:
        a = np.asarray(raw)
    except Exception:
        raise PolicyFailure(f"action {_describe(raw)} is not numeric") from None
    if a.dtype.kind == "c":
        raise PolicyFailure(
            f"action {_describe(raw)} is complex: an action is real (its imaginary part would be "
            "dropped)"
        )
    if a.dtype.kind == "b":
        raise PolicyFailure(f"action {_describe(raw)} holds booleans, not numbers")
    if a.dtype.kind not in "iuf":
        raise PolicyFailure(f"action {_describe(raw)} is not numeric")
    return a.astype(float)


# ---- the policy's own interface --------------------------------------------------------------
class Adapter:
    """A policy in one interface: ``reset(seed)`` and ``act(obs) -> raw action``.

    ``policy`` has SB3's ``predict(obs, state, episode_start, deterministic)`` (its recurrent
    state and episode starts are kept here), or is a callable ``obs -> action``; an optional
    ``reset(seed)`` (or ``reset()``) is called before every episode."""

    def __init__(self, policy: Any):
        if hasattr(policy, "predict") and callable(policy.predict):
            self._act = self._sb3
        elif callable(policy):
            self._act = self._callable
        else:
            raise ValueError(
                f"policy {_describe(policy)} has no predict(obs, state, episode_start, "
                "deterministic) and is not a callable obs -> action"
            )
        self.policy = policy
        self._start = True
        self._state: Any = None

    def _sb3(self, obs: np.ndarray) -> Any:
        action, self._state = self.policy.predict(
            obs, state=self._state, episode_start=np.array([self._start]), deterministic=True
        )
        return action

    def _callable(self, obs: np.ndarray) -> Any:
        return self.policy(obs)

    def reset(self, seed: int | None) -> None:
        self._start, self._state = True, None
        reset = getattr(self.policy, "reset", None)
        if callable(reset):
            try:
                n_args = len(inspect.signature(reset).parameters)
            except (TypeError, ValueError):
                n_args = 1
            reset(seed) if n_args else reset()

    def act(self, obs: np.ndarray) -> Any:
        raw = self._act(obs)
        self._start = False
        return raw


def as_failure(exc: BaseException, what: str) -> PolicyFailure:
    """``exc`` raised by the policy during ``what``, as one message."""
    if isinstance(exc, SystemExit):
        return PolicyFailure(f"the policy called sys.exit({exc.code!r}) {what}")
    if isinstance(exc, KeyboardInterrupt):
        return PolicyFailure(f"the policy raised KeyboardInterrupt {what}")
    if isinstance(exc, PolicyFailure):
        return exc
    return PolicyFailure(f"the policy raised {exc!r} {what}")


# ---- a deadline in the caller's process ------------------------------------------------------
class ThreadRunner:
    """Each call of ``adapter`` in one worker thread, waited for at most ``limit`` seconds.

    A call past its deadline raises :class:`PolicyFailure`; the thread is abandoned (daemon: it
    does not keep the interpreter alive) and every later call fails at once."""

    def __init__(self, adapter: Adapter, limit: float):
        self.adapter, self.limit = adapter, limit
        self._jobs: queue.Queue = queue.Queue()
        self._results: queue.Queue = queue.Queue()
        self._hung: str | None = None
        self._thread = threading.Thread(target=self._serve, name="policy", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None:
                return
            fn, arg = job
            try:
                self._results.put(("ok", fn(arg)))
            except BaseException as exc:  # (sys.exit in a policy is reported)
                self._results.put(("raised", exc))

    def _call(self, fn: Any, arg: Any, what: str) -> Any:
        if self._hung is not None:
            raise PolicyFailure(f"the policy is still running its call {self._hung}")
        self._jobs.put((fn, arg))
        try:
            kind, value = self._results.get(timeout=self.limit)
        except queue.Empty:
            self._hung = what
            raise PolicyFailure(
                f"the policy did not return within the step time limit of {self.limit:g} s "
                f"{what} (abandoned; a policy given as module:factory runs in a worker process "
                "that is stopped instead)"
            ) from None
        if kind == "raised":
            raise as_failure(value, what)
        return value

    def reset(self, seed: int | None) -> None:
        self._call(self.adapter.reset, seed, f"in reset({seed})")

    def act(self, obs: np.ndarray) -> Any:
        return self._call(self.adapter.act, obs, "for an action")

    def close(self) -> None:
        if self._hung is None:
            self._jobs.put(None)


# ---- a worker process --------------------------------------------------------------------------
@dataclass(frozen=True)
class PolicySource:
    """Where a worker process finds the policy.

    ``kind``: ``"factory"`` (``target`` = ``module:factory`` or ``path/to/file.py:factory``,
    called with the env), ``"sb3"`` (``target`` = an SB3 model zip or training run, unpickled:
    only with ``trust``), ``"safe"`` (``target`` = a weights-only export of
    :mod:`baselines.rl.safe_model`). ``path``: folders put first on the worker's ``sys.path``
    (``ocp-envs evaluate`` puts the current folder there, as ``python -m`` does)."""

    kind: str
    target: str
    algo: str | None = None
    trust: bool = False
    path: tuple[str, ...] = ()


def load_module_attr(spec: str) -> tuple[Any, Any]:
    """``module:name`` or ``file.py:name`` -> (module, attribute), with one-line errors."""
    if ":" not in spec:
        raise ValueError(f"--policy {spec!r} must be module:factory or path/to/file.py:factory")
    mod_name, attr = spec.rsplit(":", 1)
    if mod_name.endswith(".py"):
        path = Path(mod_name)
        if not path.is_file():
            raise ValueError(f"--policy {spec!r}: no file {path}")
        module_spec = importlib.util.spec_from_file_location(path.stem, path)
        if module_spec is None or module_spec.loader is None:
            raise ValueError(f"--policy {spec!r}: cannot import {path}")
        module = importlib.util.module_from_spec(module_spec)
        try:
            module_spec.loader.exec_module(module)
        except (Exception, SystemExit, KeyboardInterrupt) as exc:
            raise ValueError(f"--policy {spec!r}: importing {path} raised {_short(exc)}") from exc
    else:
        try:
            module = importlib.import_module(mod_name)
        except ModuleNotFoundError as exc:
            if exc.name and mod_name.startswith(exc.name):
                raise ValueError(
                    f"--policy {spec!r}: no module {mod_name!r} (looked in the current folder "
                    "and the installed packages)"
                ) from exc
            msg = f"--policy {spec!r}: importing {mod_name} raised {_short(exc)}"
            raise ValueError(msg) from exc
        except (Exception, SystemExit, KeyboardInterrupt) as exc:
            msg = f"--policy {spec!r}: importing {mod_name} raised {_short(exc)}"
            raise ValueError(msg) from exc
    value = getattr(module, attr, None)
    if not callable(value):
        raise ValueError(f"--policy {spec!r}: {mod_name} has no callable {attr!r}")
    return module, value


# ---- loading a model (in the worker; re-exported by leaderboards.submit) ----------------------
def _file_provenance(path: str | Path | None) -> dict[str, str]:
    """``{"file", "sha256"}`` of an existing file, else nothing."""
    if path is None or not Path(path).is_file():
        return {}
    return {"file": str(path), "sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest()}


def module_provenance(module: Any) -> dict[str, Any]:
    """``{"file", "sha256", "version"}`` of an imported module (those it has)."""
    prov: dict[str, Any] = dict(_file_provenance(getattr(module, "__file__", None)))
    version = getattr(module, "__version__", None)
    if version is not None:
        prov["version"] = str(version)
    return prov


MODEL_KINDS = ("sb3", "safe")
"""``load_model``'s kinds: a pickled SB3 zip or training run (``--sb3``, needs
``--trust-model``), a weights-only export (``--model``, :mod:`baselines.rl.safe_model`)."""

UNTRUSTED_ZIP = (
    "is a pickled stable-baselines3 model: loading it runs code stored in the file, with your "
    "rights (SB3 unpickles parts of the zip). Pass --trust-model only for a file you made or "
    "trust; for anyone else's, export its weights with baselines.rl.safe_model.export_safe and "
    "evaluate that with --model, which loads weights only"
)


def _zip_algo(path: Path) -> str:
    """The algorithm an SB3 zip was saved by, from its JSON ``data`` entry (nothing unpickled)."""
    import zipfile

    from baselines.rl.training import ALGO_CLASSES

    try:
        with zipfile.ZipFile(path) as zf:
            data = json.loads(zf.read("data"))
    except (KeyError, ValueError, OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"--sb3 {str(path)!r} is not an SB3 model zip ({exc})") from exc
    if not isinstance(data, dict):
        raise ValueError(f"--sb3 {str(path)!r} is not an SB3 model zip (its data is not a dict)")
    policy_class = data.get("policy_class", {})
    cls_name = str(policy_class.get("__module__", "")) if isinstance(policy_class, dict) else ""
    guesses = [a for a in ALGO_CLASSES if f".{a}." in cls_name.lower()]
    # PPO's policy class is the shared ActorCriticPolicy: tell it by its own settings
    marks = {"ppo": "clip_range", "td3": "policy_delay", "sac": "target_entropy"}
    guesses = guesses or [a for a, key in marks.items() if key in data]
    if len(guesses) != 1:
        raise ValueError(
            f"--sb3 {str(path)!r}: give --algo ({', '.join(ALGO_CLASSES)}); the zip does not say"
        )
    return guesses[0]


def load_model(
    kind: str, target: str | Path, algo: str | None, trust: bool, env: gym.Env
) -> tuple[Any, dict[str, Any]]:
    """A trained model for ``env`` -> (policy, provenance); its spaces must be ``env``'s.

    ``kind`` ``"sb3"``: an SB3 model zip trained on the raw env, or a run of ``ocp-envs train``
    (a folder or its zip, with ``config.json``); unpickled, so refused unless ``trust``.
    ``"safe"``: a weights-only export (:func:`baselines.rl.safe_model.load_safe`: JSON and
    tensors, nothing executable). ``algo``: ppo, sac or td3 (default: the model's own).

    Raises:
        ValueError: no such file, an untrusted zip, a file that is not such a model, another
            algorithm than ``algo``, spaces other than the env's.
    """
    from baselines.rl.training import ALGO_CLASSES

    path = Path(target)
    if kind not in MODEL_KINDS:
        raise ValueError(f"model kind {kind!r} must be one of {', '.join(MODEL_KINDS)}")
    if algo is not None and algo not in ALGO_CLASSES:
        raise ValueError(f"--algo {algo!r} must be one of {', '.join(ALGO_CLASSES)}")
    flag = "--sb3" if kind == "sb3" else "--model"
    if not path.exists():
        raise ValueError(f"{flag} {str(path)!r}: no such model file or folder")
    if kind == "safe":
        from baselines.rl.safe_model import load_safe

        policy = load_safe(path, env)
        if algo is not None and policy.algo != algo:
            raise ValueError(
                f"--model {str(path)!r} holds a {policy.algo} policy, not --algo {algo}"
            )
        return policy, {
            "model": str(path),
            "sha256": policy.json_sha256,
            "weights_sha256": policy.weights_sha256,
            "algo": policy.algo,
            "loaded": "weights only",
        }
    if not trust:
        raise ValueError(f"--sb3 {str(path)!r} {UNTRUSTED_ZIP}")
    from baselines.rl.safe_model import check_spaces, policy_spaces

    run_dir = path if path.is_dir() else path.parent
    if (run_dir / "config.json").is_file():
        from baselines.rl.policy import RLPolicy

        try:
            policy: Any = RLPolicy(path)
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"--sb3 {str(path)!r}: not a loadable training run ({exc})") from exc
        run_env = policy.config.get("env_id")
        if run_env is not None and env.spec is not None and run_env != env.spec.id:
            raise ValueError(f"--sb3 {str(path)!r} was trained on {run_env}, not on {env.spec.id}")
        found = policy.config.get("algo")
        if algo is not None and found != algo:
            raise ValueError(f"--sb3 {str(path)!r} is a {found} run, not --algo {algo}")
        algo = found
        check_spaces(*policy_spaces(policy), env)
        model_file = next(iter(sorted(run_dir.glob("*.zip"))), None) if path.is_dir() else path
    else:
        found = _zip_algo(path)
        if algo is not None and algo != found:
            raise ValueError(f"--sb3 {str(path)!r} was saved by {found}, not by --algo {algo}")
        algo = found
        try:
            policy = ALGO_CLASSES[algo].load(path, device="cpu")
        except Exception as exc:  # a truncated or foreign zip fails in many ways inside SB3
            raise ValueError(
                f"--sb3 {str(path)!r}: cannot be loaded as a {algo} model "
                f"({type(exc).__name__}: {exc})"
            ) from exc
        check_spaces(policy.observation_space, policy.action_space, env)
        model_file = path
    import stable_baselines3

    prov = {
        "sb3_model": str(path),
        **({"sha256": _file_provenance(model_file)["sha256"]} if model_file else {}),
        "algo": algo,
        "version": f"stable-baselines3 {stable_baselines3.__version__}",
        "loaded": "unpickled (--trust-model)",
    }
    return policy, prov


def _short(exc: BaseException) -> str:
    if isinstance(exc, SystemExit):
        return f"sys.exit({exc.code!r})"
    return f"{type(exc).__name__}: {exc}"


def _build(source: PolicySource, env: Any) -> tuple[Any, dict[str, Any]]:
    """The policy of ``source`` for ``env`` (in the worker), with what identifies it."""
    if source.kind == "factory":
        module, factory = load_module_attr(source.target)
        try:
            policy = factory(env)
        except (Exception, SystemExit, KeyboardInterrupt) as exc:
            msg = f"--policy {source.target!r}: the factory raised {_short(exc)}"
            raise ValueError(msg) from exc
        return policy, {"policy": source.target, **module_provenance(module)}
    return load_model(source.kind, source.target, source.algo, source.trust, env)


def _reply(conn: Any, kind: str, value: Any) -> None:
    """A message of the worker to the parent: JSON (the parent unpickles nothing the policy's
    process sends)."""
    conn.send_bytes(_JSON + json.dumps([kind, value], default=str).encode())


def _serve(conn: Any, source: PolicySource, env_id: str, env_kwargs: dict[str, Any]) -> None:
    """The worker process: build the env and the policy, then answer reset/act messages."""
    for folder in reversed(source.path):
        sys.path.insert(0, folder)
    try:
        import gymnasium as gym

        import ocp_envs  # noqa: F401  (registers the envs)

        env = gym.make(env_id, **env_kwargs)
        policy, prov = _build(source, env)
        adapter = Adapter(policy)
    except BaseException as exc:  # (reported to the parent, whatever it is)
        msg = str(exc) if isinstance(exc, ValueError) else _short(exc)
        _reply(conn, "error", msg)
        return
    space = env.observation_space
    _reply(conn, "ready", [prov, list(space.shape)])
    while True:
        try:
            data = conn.recv_bytes()
        except (EOFError, OSError):
            return
        if data[:1] == _FAST:  # an observation as raw float64: the env's shape and dtype
            kind, arg = "act", np.frombuffer(data, np.float64, offset=1)
            arg = arg.reshape(space.shape).astype(space.dtype)
        else:
            msg = pickle.loads(data)
            if msg is None:
                return
            kind, arg = msg
        try:
            if kind == "reset":
                adapter.reset(arg)
                _reply(conn, "ok", None)
            else:
                t0 = time.perf_counter()
                raw = adapter.act(arg)
                seconds = time.perf_counter() - t0
                a = as_action(raw)
                if a.ndim == 1:
                    conn.send_bytes(_FAST + np.append(seconds, a).tobytes())
                else:
                    _reply(conn, "ok", [a.tolist(), list(a.shape), seconds])
        except BaseException as exc:  # (sys.exit in a policy is reported)
            what = f"in reset({arg})" if kind == "reset" else "for an action"
            fail = as_failure(exc, what)
            detail = "" if isinstance(exc, PolicyFailure) else _last_frame(exc)
            _reply(conn, "failed", str(fail) + detail)


def _last_frame(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return ""
    f = frames[-1]
    return f" (at {Path(f.filename).name}:{f.lineno})"


class PolicyWorker:
    """The policy of ``source`` built and run in a worker process on its own
    ``gym.make(env_id, **env_kwargs)`` (module docstring).

    Args:
        source: where the policy comes from.
        env_id, env_kwargs: the env the policy is built for (the factory's argument).
        step_time_limit: seconds one ``reset`` or action may take (``None``: no limit).
        load_time_limit: seconds the worker may take to build the env and the policy.

    Attributes:
        provenance: what the worker says identifies the policy (module file hash, version).

    Raises:
        ValueError: the policy could not be built (import error, factory raised, bad model),
            with the worker's one-line reason.
        PolicyFailure: the worker hung or died while building it.
    """

    def __init__(
        self,
        source: PolicySource,
        env_id: str,
        env_kwargs: dict[str, Any],
        step_time_limit: float | None = None,
        load_time_limit: float = LOAD_TIME_LIMIT,
    ):
        self._obs_shape: tuple[int, ...] | None = None  # the worker's env's, once it is ready
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=True)
        self._proc = ctx.Process(
            target=_serve, args=(child, source, env_id, dict(env_kwargs)), daemon=True
        )
        self.limit = step_time_limit
        self.last_seconds = 0.0
        self._dead: str | None = None
        self._proc.start()
        child.close()
        kind, value = self._receive(load_time_limit, "while the policy was built")
        if kind == "error":
            self.close()
            raise ValueError(value)
        prov, shape = value
        self._obs_shape = tuple(shape)
        self.provenance: dict[str, Any] = dict(prov)

    def _receive(self, limit: float | None, what: str) -> tuple[str, Any]:
        if self._dead is not None:
            raise PolicyFailure(self._dead)
        ready = self._conn.poll(limit)
        if not ready:
            self._kill()
            self._dead = (
                f"the policy did not answer within {limit:g} s {what}: its worker process was "
                "stopped"
            )
            raise PolicyFailure(self._dead)
        try:
            data = self._conn.recv_bytes()
        except (EOFError, OSError):
            self._proc.join(5.0)
            code = self._proc.exitcode
            self._dead = f"the policy's worker process ended {what} ({_exit(code)})"
            raise PolicyFailure(self._dead) from None
        if data[:1] == _FAST:  # (seconds, *action) as raw float64
            values = np.frombuffer(data, np.float64, offset=1)
            return "ok", (values[1:].copy(), float(values[0]))
        try:
            kind, value = json.loads(data[1:]) if data[:1] == _JSON else (None, None)
        except ValueError:
            kind = None
        if kind not in ("ready", "error", "ok", "failed"):
            self._kill()
            self._dead = f"the policy's worker process sent a message that is not one {what}"
            raise PolicyFailure(self._dead)
        if kind == "ok" and isinstance(value, list):  # an action that is not a flat vector
            try:
                action, shape, seconds = value
                return kind, (np.array(action, dtype=float).reshape(shape), float(seconds))
            except (TypeError, ValueError):
                raise PolicyFailure(f"the policy's worker sent a malformed action {what}") from None
        return kind, value

    def _kill(self) -> None:
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join(5.0)

    def _ask(self, kind: str, arg: Any, what: str) -> Any:
        if self._dead is not None:
            raise PolicyFailure(self._dead)
        try:
            if kind == "act" and arg.shape == self._obs_shape:
                self._conn.send_bytes(_FAST + arg.astype(np.float64).tobytes())
            else:
                self._conn.send((kind, arg))
        except (BrokenPipeError, OSError):
            self._proc.join(5.0)
            self._dead = f"the policy's worker process ended {what} ({_exit(self._proc.exitcode)})"
            raise PolicyFailure(self._dead) from None
        answer, value = self._receive(self.limit, what)
        if answer == "failed":
            raise PolicyFailure(value)
        return value

    def reset(self, seed: int | None) -> None:
        self._ask("reset", seed, f"in reset({seed})")

    def act(self, obs: np.ndarray) -> np.ndarray:
        action, self.last_seconds = self._ask("act", np.asarray(obs), "for an action")
        return action

    def close(self) -> None:
        if self._proc.is_alive() and self._dead is None:
            try:
                self._conn.send(None)
            except (BrokenPipeError, OSError):
                pass
            self._proc.join(2.0)
        self._kill()
        self._conn.close()

    def __enter__(self) -> PolicyWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _exit(code: int | None) -> str:
    if code is None:
        return "still running"
    if code < 0:
        import signal

        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"killed by {name}"
    return f"exit code {code}"


def cwd_path() -> tuple[str, ...]:
    """The current folder, for a worker's ``sys.path`` (as ``python -m`` puts it first)."""
    return (os.getcwd(),)

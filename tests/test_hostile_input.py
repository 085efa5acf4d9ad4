"""Hostile input, table-driven, on every registered env.

Each case is a call a user might make with a bad (or unusual) value: constructor arguments,
actions, ``reset`` options and seeds, the episode life cycle. Its expected outcome is either
``"error"``, a clear error (``ValueError``/``TypeError``/``RuntimeError`` or a Gymnasium error)
whose message names the bad value, or ``"accepted"`` by design (e.g. an integer list as an
action, a valid initial state, which must then be honoured). Any other exception, or an error
whose message does not name what was wrong, is an obscure crash and fails the test.

``pytest --collect-only -q tests/test_hostile_input.py`` lists the cases; their ids end in the
expected outcome.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from ocp_envs.plants.manutec_r3.tasks import OBSTACLE, Box
from ocp_envs.registry import env_ids

CLEAR = (ValueError, TypeError, RuntimeError, gym.error.Error)


@dataclass(frozen=True)
class Case:
    name: str
    call: Callable[[], Any]  # the hostile call; raises or returns
    expect: str  # "error" or "accepted"
    needle: str = ""  # what an error message must name
    check: Callable[[Any], None] | None = None  # for accepted calls: is it honoured?


@cache
def _env(env_id: str) -> gym.Env:
    return gym.make(env_id)


def _fresh(env_id: str) -> gym.Env:
    env = _env(env_id)
    env.reset(seed=0)
    return env


def _step(env_id: str, action: Any):
    return lambda: _fresh(env_id).step(action)


def _reset(env_id: str, **kw: Any):
    return lambda: _env(env_id).reset(**kw)


def _make(env_id: str, **kw: Any):
    return lambda: gym.make(env_id, **kw)


def _construct(env_id: str, **kw: Any):
    from gymnasium.envs.registration import load_env_creator

    return lambda: load_env_creator(gym.spec(env_id).entry_point)(**kw)


def _to_the_end(env_id: str):
    def run():
        env = _fresh(env_id)
        a = np.zeros(env.action_space.shape)
        a = np.clip(a, env.action_space.low, env.action_space.high)
        while True:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                break
        return env.step(a)

    return run


def _nearby_state(env_id: str) -> np.ndarray:
    env = _fresh(env_id)
    x = env.unwrapped.state
    x[0] = x[0] - 0.01 if x[0] > 0.5 else x[0] + 0.01
    return x


def _parameter_override(env_id: str) -> tuple[str, float]:
    """A parameter of the env's plant and a valid value 5 % above its nominal one."""
    u = _fresh(env_id).unwrapped
    if "ManutecR3" in env_id:
        return "m_L", 2.0
    spec = next(iter(u.problem.model.parameters))
    return spec.name, spec.default * 1.05


def _honours_state(env_id: str, x: np.ndarray):
    def check(_: Any) -> None:
        np.testing.assert_array_equal(_env(env_id).unwrapped.state, x)

    return check


def _honours_parameter(env_id: str, name: str, value: float):
    def check(_: Any) -> None:
        assert _env(env_id).unwrapped.parameters[name] == value

    return check


def _clipped(result: Any) -> None:
    assert result[4]["action_clipped"] and result[4]["action_violation"] > 0


def _generic_cases(env_id: str) -> list[Case]:
    nu = _env(env_id).action_space.shape[0]
    x_ok = _nearby_state(env_id)
    nx = x_ok.size
    p_name, p_value = _parameter_override(env_id)
    mid = 0.5 * (_env(env_id).action_space.low + _env(env_id).action_space.high)
    e = "error"
    cases = [
        # ---- actions -------------------------------------------------------------------------
        Case("action-numeric-strings", _step(env_id, ["1.0"] * nu), e, "action"),
        Case("action-string", _step(env_id, "abc"), e, "action"),
        Case("action-bools", _step(env_id, [True] * nu), e, "action"),
        Case("action-complex", _step(env_id, [1.0 + 2.0j] * nu), e, "action"),
        Case("action-dict", _step(env_id, {}), e, "action"),
        Case("action-none", _step(env_id, None), e, "action"),
        Case("action-ragged", _step(env_id, [[1.0], [1.0, 2.0]]), e, "action"),
        Case("action-object-array", _step(env_id, np.array([object()] * nu)), e, "action"),
        Case("action-too-long", _step(env_id, np.zeros(nu + 1)), e, "action"),
        Case("action-empty", _step(env_id, np.zeros(0)), e, "action"),
        Case("action-nan", _step(env_id, np.full(nu, np.nan)), e, "finite"),
        Case("action-inf", _step(env_id, np.full(nu, np.inf)), e, "finite"),
        Case("action-nan-list", _step(env_id, [math.nan] * nu), e, "finite"),
        Case("action-list", _step(env_id, mid.tolist()), "accepted"),
        Case("action-tuple", _step(env_id, tuple(mid.tolist())), "accepted"),
        Case("action-ints", _step(env_id, [0] * nu), "accepted"),
        Case("action-float32", _step(env_id, mid.astype(np.float32)), "accepted"),
        Case("action-row-vector", _step(env_id, mid.reshape(1, nu)), "accepted"),
        Case("action-huge-is-clipped", _step(env_id, np.full(nu, 1e6)), "accepted", "", _clipped),
        # ---- reset options and seeds ---------------------------------------------------------
        Case("options-string", _reset(env_id, options="abc"), e, "options"),
        Case("options-list", _reset(env_id, options=["initial_state"]), e, "options"),
        Case("options-unknown-key", _reset(env_id, options={"bogus": 1}), e, "bogus"),
        Case(
            "options-state-too-short",
            _reset(env_id, options={"initial_state": x_ok[:-1]}),
            e,
            "initial_state",
        ),
        Case(
            "options-state-nan",
            _reset(env_id, options={"initial_state": np.full(nx, np.nan)}),
            e,
            "initial_state",
        ),
        Case(
            "options-state-strings",
            _reset(env_id, options={"initial_state": ["0"] * nx}),
            e,
            "initial_state",
        ),
        Case(
            "options-state-outside-bounds",
            _reset(env_id, options={"initial_state": np.full(nx, 1e3)}),
            e,
            "bounds",
        ),
        Case(
            "options-state-valid",
            _reset(env_id, seed=0, options={"initial_state": x_ok}),
            "accepted",
            "",
            _honours_state(env_id, x_ok),
        ),
        Case("options-parameters-string", _reset(env_id, options={"parameters": "x"}), e, "param"),
        Case(
            "options-parameters-unknown",
            _reset(env_id, options={"parameters": {"bogus": 1.0}}),
            e,
            "bogus",
        ),
        Case(
            "options-parameters-string-value",
            _reset(env_id, options={"parameters": {p_name: "1.0"}}),
            e,
            p_name,
        ),
        Case(
            "options-parameters-nan",
            _reset(env_id, options={"parameters": {p_name: math.nan}}),
            e,
            p_name,
        ),
        Case(
            "options-parameters-valid",
            _reset(env_id, seed=0, options={"parameters": {p_name: p_value}}),
            "accepted",
            "",
            _honours_parameter(env_id, p_name, p_value),
        ),
        Case("seed-string", _reset(env_id, seed="abc"), e, "seed"),
        Case("seed-negative", _reset(env_id, seed=-1), e, "seed"),
        Case("seed-float", _reset(env_id, seed=1.5), e, "seed"),
        # ---- life cycle ----------------------------------------------------------------------
        Case("step-before-reset", lambda: gym.make(env_id).step(mid), e, "reset"),
        Case("step-after-end", _to_the_end(env_id), e, "reset"),
        # ---- constructor ---------------------------------------------------------------------
        Case("make-unknown-argument", _make(env_id, bogus=1), e, "bogus"),
        # 'human': Gymnasium wraps an rgb_array env in its HumanRendering window (by design)
        Case("make-render-mode-human", _make(env_id, render_mode="human"), "accepted"),
        Case("make-render-mode-ansi", _make(env_id, render_mode="ansi"), e, "render_mode"),
        # gym.make itself fails on a non-string render_mode ('int' has no 'endswith'), before
        # the env is built: the env class is called directly
        Case("class-render-mode-number", _construct(env_id, render_mode=3), e, "render_mode"),
    ]
    return cases


def _make_cases(env_id: str) -> list[Case]:
    """Constructor arguments of each env: numbers as strings are refused, like integers."""
    e = "error"
    m = lambda **kw: _make(env_id, **kw)  # noqa: E731
    if env_id == "ocp_envs/BatchReactor-v0":
        table = [
            ("n_steps", "20"),
            ("n_steps", 2.5),
            ("n_steps", True),
            ("p1", "1.0"),
            ("p1", math.inf),
            ("p1", 1 + 1j),
            ("p2", None),
            ("measurement_noise", "0.1"),
            ("parameter_perturbation", math.nan),
            ("initial_state", "ab"),
            ("initial_state", ("1", "0")),
            ("initial_state", (1.0, 0.0, 0.0)),
            ("initial_state_std", -1.0),
        ]
    elif env_id.startswith("ocp_envs/HydraulicRig"):
        table = [
            ("duration", "5"),
            ("duration", math.nan),
            ("duration", 0.0005),
            ("duration", 1e9),
            ("preview_steps", "20"),
            ("preview_steps", -1),
            ("measurement_noise", "1"),
            ("parameter_perturbation", 0.9),
            ("substeps", 4.0),
            ("substeps", 0),
        ]
        if "Sine" in env_id:
            table += [("amplitude", "0.05"), ("amplitude", 0.0), ("frequency", -1.0)]
        else:
            table += [
                ("record", "1"),
                ("record", 10),
                ("specimen", "yes"),
                ("peak_displacement", 0.5),
                ("peak_velocity", "0.5"),
            ]
    elif env_id.startswith("ocp_envs/Truck"):
        table = [
            ("road", "gravel"),
            ("road", None),
            ("road_class", "E"),
            ("road_class", 1),
            ("speed", "20"),
            ("speed", 30.0),
            ("speed", math.nan),
            ("duration", "5"),
            ("duration", 0.0005),
            ("duration", 1e9),
            ("weighting", "Wd"),
            ("weighting", True),
            ("preview_steps", 2.0),
            ("preview_steps", -1),
            ("measurement_noise", "1"),
            ("parameter_perturbation", 0.9),
            ("substeps", 0),
            ("constraint_penalty", -1.0),
        ]
    else:
        table = [
            ("payload", "1"),
            ("payload", 16.0),
            ("payload", math.nan),
            ("random_payload", "yes"),
            ("payload_max", -1.0),
            ("tol", 0.0),
            ("tol", "0.01"),
            ("width", 10_000),
            ("height", "480"),
        ]
        if "Obstacle" in env_id:
            table += [
                ("box", None),
                ("box", "garbage"),
                ("box", Box((0.0, 0.0, 0.0), (-0.1, 0.1, 0.1))),
                ("box", Box((math.nan, 0.0, 0.0), (0.1, 0.1, 0.1))),
                ("box", Box(("a", 0.0, 0.0), (0.1, 0.1, 0.1))),
            ]
        else:
            table += [("box", Box((0.0, 1.0, 0.0), (0.1, 0.1, 0.1)))]
    cases = [Case(f"make-{k}={v!r}", m(**{k: v}), e, k) for k, v in table]
    if "Obstacle" in env_id:
        cases.append(Case("make-box-default-value", m(box=OBSTACLE), "accepted"))
    return cases


def _all_cases() -> list[tuple[str, Case]]:
    return [(e, c) for e in env_ids() for c in _generic_cases(e) + _make_cases(e)]


def outcome(case: Case) -> tuple[str, str]:
    """``("accepted", "")``, ``("error", message)`` or ``("obscure", what happened)``."""
    try:
        result = case.call()
    except CLEAR as exc:
        msg = str(exc)
        if case.needle.lower() in msg.lower() and "Traceback" not in msg:
            return "error", msg
        return "obscure", f"{type(exc).__name__}: {msg} (does not name {case.needle!r})"
    except Exception as exc:  # the point: anything else is an obscure crash
        return "obscure", f"{type(exc).__name__}: {exc}"
    if case.check is not None:
        case.check(result)
    return "accepted", ""


CASES = _all_cases()


@pytest.mark.parametrize(
    ("env_id", "case"),
    CASES,
    ids=[f"{env_id.split('/')[1]}-{c.name}-{c.expect}" for env_id, c in CASES],
)
def test_hostile_input_gets_a_clear_error_or_is_accepted_by_design(env_id, case):
    got, detail = outcome(case)
    assert got == case.expect, f"{env_id} {case.name}: expected {case.expect}, got {got}: {detail}"


def test_the_table_covers_every_env_with_many_cases():
    per_env = {env_id: sum(1 for e, _ in CASES if e == env_id) for env_id in env_ids()}
    assert all(n >= 45 for n in per_env.values()), per_env


# ---- the tools: evaluate, solve, the command line ---------------------------------------------
# Each case runs ``ocp-envs ...`` (``leaderboards.cli.main``, in this process; a policy runs in
# its worker process) in a folder holding the policy files below. "error": a non-zero exit and
# one line on stderr naming ``needle``, no traceback; "accepted": exit 0 (and ``check``). A hang
# would fail the test by its step time limit being ignored (each case is bounded in time).
BATCH = "ocp_envs/BatchReactor-v0"
POLICIES = """
import os, sys, time
import numpy as np
def zero(env):
    return lambda obs: np.zeros(env.action_space.shape)
def hangs(env):
    def act(obs):
        while True:
            time.sleep(0.1)
    return act
def exits(env):
    return lambda obs: sys.exit(0)
def dies(env):
    return lambda obs: os._exit(3)
def none(env):
    return lambda obs: None
def complex_(env):
    return lambda obs: np.full(env.action_space.shape, 0.5 + 1j)
def grad(env):
    import torch
    w = torch.full(env.action_space.shape, 300.0, requires_grad=True)
    return lambda obs: w * 1.0
def raises(env):
    raise RuntimeError("no policy today")
def later(env):  # fails in the second episode (20 steps each)
    calls = {"n": 0}
    def act(obs):
        calls["n"] += 1
        return np.zeros(1) if calls["n"] <= 25 else np.zeros(2)
    return act
"""


@dataclass(frozen=True)
class Tool:
    name: str
    argv: tuple[str, ...]
    expect: str
    needle: str = ""
    check: Callable[[Path, str], None] | None = None  # (folder, stdout) of an accepted call
    seconds: float = 90.0  # the most the case may take


def _kept(file: str, n: int) -> Callable[[Path, str], None]:
    def check(folder: Path, _: str) -> None:
        assert [r["episode_seed"] for r in json.loads((folder / file).read_text())] == list(
            range(1000, 1000 + n)
        )

    return check


def _scored(folder: Path, out: str) -> None:
    assert "(nominal, 1 episodes): score" in out


def _evaluate(policy: str, *extra: str, name: str = "mine", episodes: int = 1) -> tuple:
    return (
        "evaluate", "--env", BATCH, "--name", name, "--episodes", str(episodes),
        "--step-time-limit", "3", *(("--policy", policy) if policy else ()), *extra,
    )  # fmt: skip


TOOLS = [
    Tool("evaluate-hang", _evaluate("pol.py:hangs"), "error", "did not answer within 3 s"),
    Tool("evaluate-sys-exit-in-predict", _evaluate("pol.py:exits"), "error", "sys.exit(0)"),
    Tool("evaluate-sys-exit-at-import", _evaluate("exits_at_import.py:f"), "error", "sys.exit(0)"),
    Tool("evaluate-os-exit", _evaluate("pol.py:dies"), "error", "exit code 3"),
    Tool("evaluate-none-action", _evaluate("pol.py:none"), "error", "returned None"),
    Tool("evaluate-complex-action", _evaluate("pol.py:complex_"), "error", "complex"),
    Tool("evaluate-tensor-requires-grad", _evaluate("pol.py:grad"), "accepted", check=_scored),
    Tool("evaluate-factory-raises", _evaluate("pol.py:raises"), "error", "no policy today"),
    Tool("evaluate-import-error", _evaluate("bad_import.py:f"), "error", "no_such_module_xyz"),
    Tool("evaluate-no-such-module", _evaluate("no_such_mod:f"), "error", "no_such_mod"),
    Tool("evaluate-module-in-cwd", _evaluate("pol:zero"), "accepted", check=_scored),
    Tool(
        "evaluate-name-with-folders-keeps-rows",
        _evaluate("pol.py:later", name="sub/dir/x", episodes=2),
        "error",
        "episode seed 1001",
        _kept("sub_dir_x-partial.json", 1),
    ),
    Tool(
        "evaluate-absolute-name-keeps-rows-here",
        _evaluate("pol.py:later", name="/tmp/abs-name", episodes=2),
        "error",
        "episode seed 1001",
        _kept("_tmp_abs-name-partial.json", 1),
    ),
    Tool("evaluate-name-newline", _evaluate("pol.py:zero", name="a\nb"), "error", "name"),
    Tool("evaluate-sb3-untrusted", _evaluate("", "--sb3", "ppo.zip"), "error", "--trust-model"),
    Tool(
        "evaluate-sb3-crafted-untrusted",
        _evaluate("", "--sb3", "crafted.zip"),
        "error",
        "--trust-model",
        lambda folder, _: None,  # checked below: the marker file is never written
    ),
    Tool(
        "evaluate-sb3-wrong-algo",
        _evaluate("", "--sb3", "ppo.zip", "--trust-model", "--algo", "sac"),
        "error",
        "not by --algo sac",
    ),
    Tool(
        "evaluate-sb3-truncated",
        _evaluate("", "--sb3", "truncated.zip", "--trust-model"),
        "error",
        "not an SB3 model zip",
    ),
    Tool(
        "evaluate-sb3-other-env",
        _evaluate("", "--sb3", "pendulum.zip", "--trust-model"),
        "error",
        "space",
    ),
    Tool(
        "evaluate-sb3-trusted",
        _evaluate("", "--sb3", "ppo.zip", "--trust-model"),
        "accepted",
        check=_scored,
    ),
    Tool(
        "evaluate-bad-step-limit",
        (
            "evaluate",
            "--env",
            BATCH,
            "--name",
            "x",
            "--policy",
            "pol.py:zero",
            "--step-time-limit",
            "nan",
        ),
        "error",
        "--step-time-limit",
    ),
    Tool(
        "arg-given-twice",
        ("solve", BATCH, "--arg", "n_steps=5", "--arg", "n_steps=6"),
        "error",
        "twice",
    ),
    Tool("solve-render-mode", ("solve", BATCH, "--arg", "render_mode=human"), "error", "render"),
    Tool("version", ("--version",), "accepted", check=lambda _, out: _version(out)),
]


def _version(out: str) -> None:
    assert out.startswith("ocp-envs ") and out.split()[1][0].isdigit()


@pytest.fixture(scope="module")
def policy_folder(tmp_path_factory) -> Path:
    """The policy files and model zips the tool cases name."""
    import pickle
    import zipfile

    from stable_baselines3 import PPO

    folder = tmp_path_factory.mktemp("policies")
    (folder / "pol.py").write_text(POLICIES)
    (folder / "exits_at_import.py").write_text("import sys\nsys.exit(0)\n")
    (folder / "bad_import.py").write_text("import no_such_module_xyz\n")
    PPO("MlpPolicy", gym.make(BATCH), n_steps=64, seed=0).save(folder / "ppo.zip")
    PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, seed=0).save(folder / "pendulum.zip")
    whole = (folder / "ppo.zip").read_bytes()
    (folder / "truncated.zip").write_bytes(whole[: len(whole) // 2])

    class Payload:  # unpickling it would write the marker file
        def __reduce__(self):
            return (open, (str(folder / "PWNED"), "w"))

    with (
        zipfile.ZipFile(folder / "ppo.zip") as src,
        zipfile.ZipFile(folder / "crafted.zip", "w") as dst,
    ):
        for item in src.namelist():
            data = src.read(item)
            if item == "data":
                d = json.loads(data)
                d["observation_space"][":serialized:"] = (
                    __import__("base64").b64encode(pickle.dumps(Payload())).decode()
                )
                data = json.dumps(d).encode()
            dst.writestr(item, data)
    return folder


def tool_outcome(case: Tool, folder: Path, capsys: Any) -> tuple[str, str, str]:
    """``(outcome, stderr, stdout)`` of one command in ``folder``."""
    import os
    import time

    from leaderboards.cli import main

    here = os.getcwd()
    os.chdir(folder)
    t0 = time.perf_counter()
    try:
        code = main(list(case.argv))
    except SystemExit as exc:  # argparse's --version and usage errors
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(here)
    seconds = time.perf_counter() - t0
    out, err = capsys.readouterr()
    if seconds > case.seconds:
        return "hang", f"{seconds:.0f} s", out
    if code == 0:
        return "accepted", err, out
    lines = err.strip().splitlines()
    last = lines[-1] if lines else ""  # the error (a kept-rows line may come before it)
    if "Traceback" in err or case.needle.lower() not in last.lower():
        return "obscure", err[-2000:], out
    return "error", last, out


@pytest.mark.parametrize("case", TOOLS, ids=[f"{c.name}-{c.expect}" for c in TOOLS])
def test_the_tools_give_a_clear_error_or_accept_by_design(case, policy_folder, capsys):
    got, detail, out = tool_outcome(case, policy_folder, capsys)
    assert got == case.expect, f"{case.name}: expected {case.expect}, got {got}: {detail}"
    if case.check is not None:
        case.check(policy_folder, out)
    assert not (policy_folder / "PWNED").exists(), "a model zip ran its code"

"""The import layers of pyproject.toml's ``[tool.importlinter]``: ``leaderboards > baselines >
ocp_envs`` (the envs never import the controllers or the leaderboard, the controllers never the
leaderboard) and, inside ``baselines``, ``certified > plants > solve_path`` (the certifier imports
the plant packages, which register their own solve paths; they import ``baselines.solve_path``,
never the certifier: no import loop); and no import cycle among the modules of
``leaderboards`` or of ``baselines``, at every level (``acyclic_siblings``: e.g. the suites
import the entries, so the entries never import the suites). Imports inside functions count.
``make test`` runs ``lint-imports`` too; here it runs on the checkout, and on copies with one
lazy upward or cyclic import planted, which it must catch. The registry of the plants' solve
paths is filled whichever module is imported first (fresh processes)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

from baselines import solve_path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ocp_envs", "baselines", "leaderboards")
LINT_IMPORTS = Path(sys.executable).parent / "lint-imports"


def _lint(cwd: Path) -> subprocess.CompletedProcess[str]:
    assert LINT_IMPORTS.exists(), f"{LINT_IMPORTS} missing: pip install -e '.[dev]'"
    return subprocess.run(
        [str(LINT_IMPORTS), "--no-cache", "--no-logo"],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


CONTRACTS = (
    "Layers: leaderboards > baselines > ocp_envs",
    "Solve paths: certified > plants > solve_path",
    "No import cycles in leaderboards",
    "No import cycles in baselines",
)


def _verdicts(out: subprocess.CompletedProcess[str], broken: set[str]) -> None:
    """Every contract of :data:`CONTRACTS` is reported kept, except ``broken``."""
    for c in CONTRACTS:
        assert f"{c} {'BROKEN' if c in broken else 'KEPT'}" in out.stdout, out.stdout
    assert f"Contracts: {len(CONTRACTS) - len(broken)} kept, {len(broken)} broken." in out.stdout


def test_the_checkout_keeps_the_layers_contract():
    out = _lint(ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    _verdicts(out, set())


def _copy_of_the_sources(dst: Path) -> None:
    """The three packages' ``.py`` files and pyproject.toml (lint-imports runs on the copy:
    the working directory comes first on its import path)."""

    def not_source(folder: str, names: list[str]) -> set[str]:
        keep = {n for n in names if n.endswith(".py") or Path(folder, n).is_dir()}
        return (set(names) - keep) | {"__pycache__"}

    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, dst / pkg, ignore=not_source)
    shutil.copy(ROOT / "pyproject.toml", dst / "pyproject.toml")


def _plant(tmp_path: Path, module: str, statement: str) -> tuple[str, int]:
    """A copy of the sources with ``statement`` planted inside a function at the end of
    ``module``; returns the module's dotted name and the planted line's number."""
    _copy_of_the_sources(tmp_path)
    path = tmp_path / module
    source = path.read_text()
    path.write_text(source + f"\n\ndef _planted() -> None:\n    {statement}  # noqa: F401\n")
    return module[:-3].replace("/", "."), source.count("\n") + 4


@pytest.mark.parametrize(
    ("module", "imported", "message"),
    [
        ("ocp_envs/registry.py", "baselines.ocp", "ocp_envs is not allowed to import baselines"),
        (
            "ocp_envs/core/env.py",
            "leaderboards.metrics",
            "ocp_envs is not allowed to import leaderboards",
        ),
        (
            "baselines/shooting.py",
            "leaderboards.store",
            "baselines is not allowed to import leaderboards",
        ),
    ],
)
def test_a_lazy_upward_import_breaks_the_contract(tmp_path, module, imported, message):
    name, line = _plant(tmp_path, module, f"import {imported}")
    out = _lint(tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    # the solve-path contract may break too: the planted import closes chains through the
    # leaderboard (baselines.shooting -> ocp_envs.core.env -> leaderboards -> baselines.certified)
    assert "Layers: leaderboards > baselines > ocp_envs BROKEN" in out.stdout
    assert message in out.stdout
    planted = f"{name} -> {imported} (l.{line})"
    assert planted in out.stdout, out.stdout


@pytest.mark.parametrize(
    ("module", "statement", "imported", "message"),
    [
        (  # the loop this contract removed: a plant's solve path importing the certifier
            "baselines/hydraulic_rig/episode_optimum.py",
            "from baselines.certified import SolveRun",
            "baselines.certified",
            "baselines.hydraulic_rig is not allowed to import baselines.certified",
        ),
        (  # the shared pieces never import a plant
            "baselines/solve_path.py",
            "import baselines.manutec_r3.episode_optimum",
            "baselines.manutec_r3.episode_optimum",
            "baselines.solve_path is not allowed to import baselines.manutec_r3",
        ),
    ],
)
def test_a_plant_importing_the_certifier_breaks_the_solve_path_contract(
    tmp_path, module, statement, imported, message
):
    name, line = _plant(tmp_path, module, statement)
    out = _lint(tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    # and it closes an import cycle in baselines (the certifier imports the plants)
    _verdicts(out, {CONTRACTS[1], CONTRACTS[3]})
    assert message in out.stdout
    planted = f"{name} -> {imported} (l.{line})"
    assert planted in out.stdout, out.stdout


@pytest.mark.parametrize(
    ("module", "statement", "contract", "package", "cycle"),
    [
        (  # the suites import the entries; the sweep imports the suites
            "leaderboards/suites/__init__.py",
            "import leaderboards.sweep",
            "leaderboards",
            "leaderboards",
            ("suites", "sweep"),
        ),
        (  # the loops this contract removed: the entries looking a suite up ...
            "leaderboards/entries.py",
            "from leaderboards.suites import suite_for",
            "leaderboards",
            "leaderboards",
            ("entries", "suites"),
        ),
        (  # ... and the sandbox loading a model through the submission module
            "leaderboards/sandbox.py",
            "from leaderboards.submit import load_model",
            "leaderboards",
            "leaderboards",
            ("sandbox", "submit"),
        ),
        (  # inside a plant package: the rig's controllers import its common pieces
            "baselines/hydraulic_rig/common.py",
            "import baselines.hydraulic_rig.controllers",
            "baselines",
            "baselines.hydraulic_rig",
            ("common", "controllers"),
        ),
    ],
)
def test_a_lazy_import_cycle_breaks_the_acyclic_contract(
    tmp_path, module, statement, contract, package, cycle
):
    _plant(tmp_path, module, statement)
    out = _lint(tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    _verdicts(out, {f"No import cycles in {contract}"})
    assert f"No cycles are allowed in {package}.\n" in out.stdout, out.stdout
    # the import it would remove is one of the cycle's two, in whichever direction it picks
    a, b = cycle
    assert f"- .{a} -> .{b} (" in out.stdout or f"- .{b} -> .{a} (" in out.stdout, out.stdout


_DISPATCH = """
import importlib, sys
importlib.import_module(sys.argv[1])
import gymnasium as gym
from baselines.certified import _plant_solve_path
for env_id in sys.argv[2:]:
    env = gym.make(env_id)
    path = _plant_solve_path(env)
    print(env_id, path.__module__ + "." + path.__name__ if path else None)
    env.close()
"""

_PATHS = {
    "ocp_envs/HydraulicRigSine-v0": "baselines.hydraulic_rig.episode_optimum.certify_episode",
    "ocp_envs/HydraulicRigSeismic-v0": "baselines.hydraulic_rig.episode_optimum.certify_episode",
    "ocp_envs/ManutecR3MinTime-v0": "baselines.manutec_r3.episode_optimum.certify_min_time",
    "ocp_envs/ManutecR3MinEnergy-v0": None,  # fixed horizon: the generic path
    "ocp_envs/BatchReactor-v0": None,
}


@pytest.mark.parametrize(
    "first",
    [
        "baselines.certified",
        "baselines.hydraulic_rig.episode_optimum",
        "baselines.manutec_r3",
        "baselines.solve_path",
    ],
)
def test_every_import_order_registers_the_plants_solve_paths(first):
    """A fresh process that imports ``first`` before the certifier: no import loop, and the
    certifier takes the rig's envs by the rig's path, MinTime by the robot's, the rest by the
    generic one."""
    out = subprocess.run(
        [sys.executable, "-c", _DISPATCH, first, *_PATHS],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    got = dict(line.rsplit(" ", 1) for line in out.stdout.splitlines())
    assert got == {k: str(v) for k, v in _PATHS.items()}


def test_two_solve_paths_claiming_one_env_is_an_error(monkeypatch):
    env = gym.make("ocp_envs/BatchReactor-v0")
    try:
        assert solve_path.plant_solve_path(env) is None
        paths = dict(solve_path._SOLVE_PATHS)
        paths["a"] = (lambda e: True, lambda req: solve_path.SolveRun())
        monkeypatch.setattr(solve_path, "_SOLVE_PATHS", paths)
        assert solve_path.plant_solve_path(env) is paths["a"][1]
        paths["b"] = (lambda e: True, lambda req: solve_path.SolveRun())
        with pytest.raises(RuntimeError, match="claimed by the solve paths of 'a', 'b'"):
            solve_path.plant_solve_path(env)
    finally:
        env.close()

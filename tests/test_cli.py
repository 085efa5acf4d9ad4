"""The ``ocp-envs`` command line."""

from __future__ import annotations

import subprocess
import sys

from ocp_envs.cli import main


def test_list_prints_every_env_with_sizes_and_reference(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("ocp_envs/BatchReactor-v0"))
    assert line.split()[1:3] == ["1", "3"]
    assert "0.5732976" in line


def test_leaderboard_runs_and_scores_from_info(capsys):
    assert main(["leaderboard", "--episodes", "2"]) == 0
    out = capsys.readouterr().out
    # the constant policy u = 2.5 over tf = 1: x2(tf) = (1 - e^{-5.625}) / 2.25, closed form
    import math

    expected = (1 - math.exp(-(2.5 + 0.5 * 2.5**2))) / (1 + 0.5 * 2.5)
    row = next(ln for ln in out.splitlines() if ln.strip().startswith("constant u="))
    assert abs(float(row.split()[2]) - expected) < 1e-7
    assert "random" in out


def test_unknown_env_is_a_clear_error(capsys):
    assert main(["leaderboard", "--env", "ocp_envs/Nope-v0"]) == 2
    err = capsys.readouterr().err
    assert "unknown env id 'ocp_envs/Nope-v0'" in err and "BatchReactor-v0" in err


def test_console_script_entry_point():
    out = subprocess.run(
        [sys.executable, "-m", "ocp_envs.cli", "list"], capture_output=True, text=True, check=True
    ).stdout
    assert "ocp_envs/BatchReactor-v0" in out

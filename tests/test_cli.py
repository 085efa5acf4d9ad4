"""The ``ocp-envs`` command line."""

from __future__ import annotations

import math
import subprocess
import sys

from leaderboards.cli import main


def test_list_prints_every_env_with_sizes_and_reference(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("ocp_envs/BatchReactor-v0"))
    assert line.split()[1:3] == ["1", "3"]
    assert "0.5732976" in line


def test_leaderboard_runs_scores_and_reports(capsys, tmp_path):
    db = tmp_path / "r.sqlite"
    args = [
        "leaderboard",
        "--env",
        "ocp_envs/BatchReactor-v0",
        "--episodes",
        "2",
        "--entries",
        "certified-optimum,constant,random",
        "--db",
        str(db),
        "--report-dir",
        str(tmp_path / "rep"),
        "--workers",
        "1",
        "--export",
        str(tmp_path / "rows.csv"),
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    # the constant policy u = 2.5 over tf = 1: x2(tf) = (1 - e^{-5.625}) / 2.25, closed form
    expected = (1 - math.exp(-(2.5 + 0.5 * 2.5**2))) / (1 + 0.5 * 2.5)
    nominal = out.split("(robust split)")[0]
    row = next(ln.split() for ln in nominal.splitlines() if ln.strip().startswith("constant"))
    assert abs(float(row[1]) - expected) < 1e-7
    opt = next(ln.split() for ln in nominal.splitlines() if ln.strip().startswith("certified-"))
    rnd = next(ln.split() for ln in nominal.splitlines() if ln.strip().startswith("random"))
    assert opt[3] == "100.00" and rnd[3] == "0.00"
    readme = (tmp_path / "rep" / "README.md").read_text()
    assert "| 1 | certified-optimum |" in readme and "command: `ocp-envs" in readme
    assert (tmp_path / "rows.csv").read_text().count("\n") == 1 + 3 * 2 * 2  # header + rows
    # a second run without --resume refuses to mix into the file; with it, nothing to do
    assert main(args) == 2
    assert "--resume" in capsys.readouterr().err
    assert main([*args, "--resume"]) == 0
    assert "0 jobs to run (3 already done)" in capsys.readouterr().out


def test_clear_errors(capsys, tmp_path):
    assert main(["leaderboard", "--env", "ocp_envs/Nope-v0", "--db", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert "unknown env id 'ocp_envs/Nope-v0'" in err and "BatchReactor-v0" in err
    assert main(["leaderboard", "--entries", "dqn", "--db", str(tmp_path / "b")]) == 2
    assert "unknown entry or algorithm 'dqn'" in capsys.readouterr().err
    bad = tmp_path / "corrupt.sqlite"
    bad.write_bytes(b"this is not a database")
    assert main(["leaderboard", "--entries", "random", "--db", str(bad)]) == 2
    assert "not a results database" in capsys.readouterr().err


def test_console_script_entry_point():
    out = subprocess.run(
        [sys.executable, "-m", "leaderboards.cli", "list"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "ocp_envs/BatchReactor-v0" in out


def test_the_budget_line_names_each_envs_steps_and_seeds_where_they_differ():
    import yaml

    from baselines.rl.training import hyperparams_file
    from leaderboards.cli import budget_note
    from leaderboards.suites import default_env_ids

    quick = yaml.safe_load(hyperparams_file("sac").with_name("quick.yml").read_text())
    br, other = quick["sac"]["ocp_envs/BatchReactor-v0"], quick["sac"]["default"]
    note = budget_note("quick", default_env_ids())
    if br != other:
        assert f"SAC {other:,} env steps ({br:,} on BatchReactor-v0)" in note
    assert "1 training seed (3 on BatchReactor-v0)" in note
    alone = budget_note("quick", ["ocp_envs/BatchReactor-v0"])
    assert f"SAC {br:,} env steps;" in alone and "; 3 training seeds;" in alone
    assert "; 10 training seeds;" in budget_note("full", ["ocp_envs/BatchReactor-v0"])

"""Certified references and their cache; ``ocp-envs solve``."""

from __future__ import annotations

import json

import pytest

from baselines.certified import cache_dir, certified_reference
from ocp_envs.cli import main

ID = "ocp_envs/BatchReactor-v0"


def test_reference_is_certified_three_ways():
    ref = certified_reference(ID)
    assert ref.success and ref.message == "converged"
    assert ref.replayed == pytest.approx(0.5732976, abs=1e-6)  # MODELS.md, N = 20
    assert abs(ref.replayed - ref.objective) < 1e-9
    assert ref.crosscheck_gap < 1e-8  # collocation with 4 elements per interval
    assert len(ref.controls) == 20


def test_cache_is_keyed_by_arguments_and_survives_corruption():
    a = certified_reference(ID, n_steps=50)
    files = list(cache_dir().glob("*.json"))
    assert len(files) == 1
    assert a.replayed == pytest.approx(0.5735005, abs=1e-6)  # MODELS.md, N = 50
    b = certified_reference(ID, n_steps=50)
    assert b == a  # read back from the cache
    files[0].write_text("{ not json")
    c = certified_reference(ID, n_steps=50)
    assert c.replayed == pytest.approx(a.replayed, abs=1e-12)
    json.loads(files[0].read_text())  # rewritten whole
    certified_reference(ID, n_steps=30)
    assert len(list(cache_dir().glob("*.json"))) == 2


def test_cli_solve(capsys):
    assert main(["solve", ID, "--arg", "n_steps=100"]) == 0
    out = capsys.readouterr().out
    assert "J* = 0.57353422" in out and "certified" in out  # MODELS.md: 0.5735342
    assert main(["solve", ID, "--arg", "n_steps"]) == 2
    assert "must look like name=value" in capsys.readouterr().err
    assert main(["solve", "ocp_envs/Nope-v0"]) == 2
    assert "unknown env id" in capsys.readouterr().err

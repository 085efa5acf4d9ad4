"""ocp_envs.provenance: the one implementation of versions, UTC timestamps and atomic JSON writes
(the trainer, the certified-reference cache and the leaderboard use it)."""

from __future__ import annotations

import calendar
import importlib.metadata as md
import json
import math
import platform
import re
import stat
import time

import numpy as np
import pytest

from ocp_envs import provenance


def test_utc_now_is_iso_8601_utc_to_the_second():
    before = time.time()
    stamp = provenance.utc_now()
    after = time.time()
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", stamp), stamp
    t = calendar.timegm(time.strptime(stamp, "%Y-%m-%dT%H:%M:%SZ"))  # read back as UTC
    assert math.floor(before) <= t <= after


def test_versions_are_the_installed_distributions():
    v = provenance.versions()
    assert v["python"] == platform.python_version()
    assert v["numpy"] == np.__version__
    assert v["ocp-envs"] == md.version("ocp-envs")
    assert set(v) <= {"python", *provenance.PACKAGES}
    assert provenance.versions(("numpy", "no-such-distribution-xyz")) == {
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def test_write_json_atomic_replaces_the_whole_file(tmp_path):
    path = tmp_path / "config.json"
    assert provenance.write_json_atomic(path, {"a": 1, "long": list(range(100))}) == path
    provenance.write_json_atomic(path, {"b": [1, 2]})
    assert json.loads(path.read_text()) == {"b": [1, 2]}
    assert path.read_text().endswith("\n")
    assert [p.name for p in tmp_path.iterdir()] == ["config.json"]  # no temporary file left
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_write_json_atomic_refuses_nan_unless_allowed_and_keeps_the_old_file(tmp_path):
    path = tmp_path / "out.json"
    provenance.write_json_atomic(path, {"x": 1.0})
    with pytest.raises(ValueError, match="Out of range float"):
        provenance.write_json_atomic(path, {"x": math.nan})
    assert json.loads(path.read_text()) == {"x": 1.0}  # the old file, whole
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]
    with pytest.raises(TypeError, match="not JSON serializable"):
        provenance.write_json_atomic(path, {"x": object()})
    assert json.loads(path.read_text()) == {"x": 1.0}
    provenance.write_json_atomic(path, {"x": math.nan}, indent=None, allow_nan=True)
    assert path.read_text() == '{"x": NaN}\n'
    assert math.isnan(json.loads(path.read_text())["x"])


def test_git_revision_is_dirty_for_changes_except_the_ignored_paths(tmp_path):
    import shutil
    import subprocess

    if shutil.which("git") is None:
        pytest.skip("git is not installed")

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(tmp_path), *args], capture_output=True, text=True, check=True
        ).stdout.strip()

    git("init", "-q")
    (tmp_path / "sub").mkdir()
    for name in ("REPORT.md", "sub/code.py"):
        (tmp_path / name).write_text("a\n")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    head = git("rev-parse", "HEAD")
    where = tmp_path / "sub"  # a folder inside the checkout: the whole checkout counts
    assert provenance.git_revision(where) == head
    (tmp_path / "REPORT.md").write_text("b\n")
    assert provenance.git_revision(where) == f"{head}-dirty"
    assert provenance.git_revision(where, ignore=["REPORT.md"]) == head
    (tmp_path / "sub" / "code.py").write_text("b\n")
    assert provenance.git_revision(where, ignore=["REPORT.md"]) == f"{head}-dirty"
    git("checkout", "-q", "--", ".")
    (tmp_path / "new.txt").write_text("x\n")
    assert provenance.git_revision(where) == f"{head}-dirty"
    assert provenance.git_revision(where, untracked=False) == head
    assert provenance.git_revision(tmp_path.parent / "no-such-dir") == "unknown"
    # a sweep's dump folder inside the checkout fills with new files: ignored by its path
    dump = tmp_path / "sub" / "store"
    (dump / "jobs").mkdir(parents=True)
    inside = provenance.path_in_checkout(dump, checkout=where)
    assert inside == "sub/store"
    (tmp_path / "new.txt").unlink()
    (dump / "jobs" / "a.json.gz").write_bytes(b"x")
    assert provenance.git_revision(where) == f"{head}-dirty"
    assert provenance.git_revision(where, ignore=[inside]) == head
    (tmp_path / "sub" / "code.py").write_text("c\n")  # a change outside it still counts
    assert provenance.git_revision(where, ignore=[inside]) == f"{head}-dirty"
    assert provenance.path_in_checkout(tmp_path.parent, checkout=where) is None
    assert provenance.path_in_checkout(dump, checkout=tmp_path.parent / "no-such-dir") is None

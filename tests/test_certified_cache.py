"""A poisoned cache must not change a score (issue 28, section 2): every cached reference is
replayed before it is used (:func:`baselines.certified.certified_reference`).

The cache is the per-test folder of ``tests/conftest.py`` (``OCP_ENVS_CACHE`` under
``tmp_path``)."""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from baselines.certified import CacheWarning, Reference, cache_dir, certified_reference

ID = "ocp_envs/BatchReactor-v0"
KW = {"n_steps": 5}  # a fraction of a second per solve


def _only_file() -> Path:
    files = list(cache_dir().glob("*.json"))
    assert len(files) == 1, files
    return files[0]


def _scale_controls(d: dict[str, Any]) -> None:
    d["controls"] = [[0.9 * u for u in row] for row in d["controls"]]


def _set(**values: Any) -> Callable[[dict[str, Any]], None]:
    return lambda d: d.update(values)


EDITS: dict[str, Callable[[dict[str, Any]], None]] = {
    # J* = 0.55 (the optimum of 5 steps is 0.5724...): every agent would score otherwise
    "replayed J* edited": _set(replayed=0.55),
    "solver objective edited": _set(objective=0.55),
    "both objectives edited": _set(objective=0.55, replayed=0.55),
    "controls edited": _scale_controls,
    "controls removed": _set(controls=[]),
    "controls of the wrong width": _set(controls=[[1.0, 1.0]] * 5),
    "controls with NaN": _set(controls=[[math.nan]] * 5),
    "objective NaN": _set(objective=math.nan, replayed=math.nan),
    "not certified": _set(success=False, status="not certified: replay differs"),
    "another seed": _set(seed=7),
    "a field missing": lambda d: d.pop("controls"),
}


@pytest.mark.parametrize("edit", sorted(EDITS))
def test_a_poisoned_cache_entry_is_discarded_and_recomputed(edit):
    fresh = certified_reference(ID, **KW)
    assert fresh.success
    path = _only_file()
    data = json.loads(path.read_text())
    EDITS[edit](data)
    path.write_text(json.dumps(data, allow_nan=True))
    with pytest.warns(CacheWarning, match="discarded") as caught:
        got = certified_reference(ID, **KW)
    assert len(caught) == 1
    assert str(path) in str(caught[0].message)  # names the file
    assert got.replayed == pytest.approx(fresh.replayed, rel=1e-12)  # the true J*, not 0.55
    assert got.objective == pytest.approx(fresh.objective, rel=1e-9)
    np.testing.assert_allclose(got.controls, fresh.controls, rtol=1e-6, atol=1e-9)
    # the cache holds the true reference again, and the next read is silent
    assert Reference(**json.loads(_only_file().read_text())).replayed == got.replayed
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert certified_reference(ID, **KW) == got


def test_the_mismatch_is_named():
    fresh = certified_reference(ID, **KW)
    path = _only_file()
    data = json.loads(path.read_text())
    data["replayed"] = data["objective"] = 0.55
    path.write_text(json.dumps(data))
    with pytest.warns(CacheWarning) as caught:
        certified_reference(ID, **KW)
    text = str(caught[0].message)
    assert f"replay to J = {fresh.replayed:.10g}" in text and "0.55" in text, text


@pytest.mark.parametrize("content", ["{ not json", "[1, 2]", "\udcff"])
def test_an_unreadable_cache_file_is_discarded_with_a_warning(content):
    fresh = certified_reference(ID, **KW)
    path = _only_file()
    path.write_bytes(content.encode("utf-8", "surrogateescape"))
    with pytest.warns(CacheWarning, match="discarded"):
        got = certified_reference(ID, **KW)
    assert got.replayed == pytest.approx(fresh.replayed, rel=1e-12)
    json.loads(path.read_text())  # rewritten whole


def test_a_true_cache_entry_is_used_silently():
    fresh = certified_reference(ID, **KW)
    mtime = _only_file().stat().st_mtime_ns
    lines: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = certified_reference(ID, progress=lines.append, **KW)
    assert again == fresh  # read back, not solved again
    assert _only_file().stat().st_mtime_ns == mtime
    assert lines and lines[0].startswith("read from the cache (replay checked)")

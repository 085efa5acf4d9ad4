"""Where a result came from: the git revision and the versions of what computed it, the UTC
time it was made, and the atomic file write that stores it (the one implementation of each: the
trainer, the certified-reference cache and the leaderboard use these)."""

from __future__ import annotations

import contextlib
import importlib.metadata as md
import json
import os
import platform
import subprocess
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

PACKAGES = ("ocp-envs", "numpy", "scipy", "casadi", "gymnasium", "stable-baselines3", "torch")


def _git(where: Path | None, *args: str) -> str:
    """``git -C where ARGS``'s output (``where``: this package by default); raises
    ``OSError`` or ``subprocess.SubprocessError`` without git or outside a checkout."""
    here = str(where or Path(__file__).resolve().parent)
    out = subprocess.run(
        ["git", "-C", here, *args], capture_output=True, text=True, timeout=20, check=True
    )
    return out.stdout.strip()


def git_revision(
    path: Path | None = None, ignore: Sequence[str] = (), untracked: bool = True
) -> str:
    """``git rev-parse HEAD`` of the checkout holding ``path`` (this package by default),
    ``-dirty`` appended when ``git status --porcelain`` lists changes other than to the paths
    ``ignore`` (relative to the checkout's root: a report that its own writer rewrites), new
    files that git does not ignore included unless ``untracked`` is false; ``"unknown"``
    outside a git checkout or without git."""
    try:
        rev = _git(path, "rev-parse", "HEAD")
        new = "--untracked-files=normal" if untracked else "--untracked-files=no"
        excluded = (f":(top,exclude){p}" for p in ignore)
        status = _git(path, "status", "--porcelain", new, "--", ":/", *excluded)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if not rev:
        return "unknown"
    return f"{rev}-dirty" if status else rev


def path_in_checkout(path: str | Path, checkout: Path | None = None) -> str | None:
    """``path`` relative to the root of the git checkout holding ``checkout`` (this package
    by default), or ``None`` when it lies outside it (or there is no checkout): the form that
    :func:`git_revision`'s ``ignore`` takes."""
    try:
        top = _git(checkout, "rev-parse", "--show-toplevel")
    except (OSError, subprocess.SubprocessError):
        return None
    if not top:
        return None
    try:
        return Path(path).resolve().relative_to(Path(top).resolve()).as_posix()
    except ValueError:
        return None


def versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """Python's and the installed packages' versions (missing ones left out)."""
    out = {"python": platform.python_version()}
    for pkg in packages:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def utc_now() -> str:
    """The current UTC time to the second, ISO 8601 with a ``Z``: ``2026-01-31T12:00:00Z``
    (fixed width, so that the strings sort in time order)."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder, flushed to
    disk, then ``os.replace``: readers see the old file, no file, or the complete new one,
    never a partial one, and a killed writer leaves no temporary file behind. The file gets
    mode 0644 (``mkstemp`` makes it private). Returns ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o644)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def write_json_atomic(
    path: str | Path, data: Any, *, indent: int | None = 2, allow_nan: bool = False
) -> Path:
    """Write ``data`` as JSON to ``path`` atomically (:func:`write_bytes_atomic`).

    ``allow_nan=False`` (the default) writes strict JSON: a NaN or infinity raises
    ``ValueError`` before the file is touched. Returns ``path``."""
    text = json.dumps(data, indent=indent, allow_nan=allow_nan) + "\n"
    return write_bytes_atomic(path, text.encode("utf-8"))

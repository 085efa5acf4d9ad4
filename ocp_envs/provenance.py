"""Where a result came from: the git revision and the versions of what computed it."""

from __future__ import annotations

import importlib.metadata as md
import platform
import subprocess
from pathlib import Path

PACKAGES = ("ocp-envs", "numpy", "scipy", "casadi", "gymnasium", "stable-baselines3", "torch")


def git_revision(path: Path | None = None) -> str:
    """``git rev-parse HEAD`` of the checkout holding ``path`` (this package by default),
    ``-dirty`` appended when ``git status --porcelain`` lists changes; ``"unknown"`` outside a
    git checkout or without git."""
    where = str(path or Path(__file__).resolve().parent)
    try:
        rev = subprocess.run(
            ["git", "-C", where, "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=20,
            check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", where, "status", "--porcelain"],
            capture_output=True,
            text=True,
            timeout=20,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if not rev:
        return "unknown"
    return f"{rev}-dirty" if status else rev


def versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """Python's and the installed packages' versions (missing ones left out)."""
    out = {"python": platform.python_version()}
    for pkg in packages:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out

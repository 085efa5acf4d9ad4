"""The timing harness of every benchmark: interleaved rounds, per-round ratios, stated targets.

Every comparison in ``benchmarks/`` is measured the same way:

- **Rounds that interleave the methods.** :func:`interleave` calls each method once per round,
  the order rotated from round to round and reversed every other round (ABC, CBA, BCA, ACB,
  ...), so that a drift of the machine (another process, thermal state, a cache) lands on
  every method alike instead of on the one timed last.
- **Warm-up and build treated alike.** Each method is called ``warmup`` times before the
  first round, untimed; what a method's callable does (build included or not) is the same
  for the anchor and for ours, and the benchmark says which.
- **Ratios per round.** :func:`ratio` divides two methods' values round by round; a ratio is
  reported as its median with the min and max over rounds (``2.94 (2.76-3.26)``), never as a
  ratio of two medians taken at different times.
- **Targets stated, and checked on the median and the minimum.** :class:`Target` holds a
  claim ("ours at least 3x the anchor") and says whether the median over rounds meets it and
  whether the worst round (the min for ``>=``, the max for ``<=``) does too.
- **A benchmark-local cache.** :func:`use_local_cache` points ``OCP_ENVS_CACHE`` (compiled
  solvers, certified optima) at ``benchmarks/.cache/<name>``, emptied first unless told
  otherwise, so that a run measures the same builds as the one before and nothing under
  ``~/.cache`` makes a second run faster than a first.

:func:`emit` writes a benchmark's series and targets as JSON where ``make bench``
(``benchmarks/make_bench.py``) asks for them (``OCP_BENCH_OUT``); run by hand, a benchmark only
prints.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import statistics
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent
CACHE_ROOT = ROOT / ".cache"
"""Benchmark-local caches (ignored by git): one folder per benchmark."""
OUT_ENV = "OCP_BENCH_OUT"
"""Environment variable: the folder where :func:`emit` writes ``<benchmark>.json``."""


def use_local_cache(name: str, fresh: bool = True) -> Path:
    """Point ``OCP_ENVS_CACHE`` at ``benchmarks/.cache/<name>`` (emptied first when ``fresh``)
    and return it. Call it before anything builds a solver. A cache set by ``make bench``
    (``OCP_BENCH_CACHE``) wins, so that one run's benchmarks share nothing but that."""
    path = Path(os.environ.get("OCP_BENCH_CACHE") or CACHE_ROOT / name)
    if fresh and path.exists():
        shutil.rmtree(path)
    path.mkdir(parents=True, exist_ok=True)
    os.environ["OCP_ENVS_CACHE"] = str(path)
    return path


@dataclass
class Series:
    """One quantity over the rounds of a benchmark (seconds per solve, steps per second, a
    ratio), with its unit."""

    name: str
    values: list[float]
    unit: str = "s"

    def __post_init__(self) -> None:
        if not self.values:
            raise ValueError(f"series {self.name!r} has no values (0 rounds)")

    @property
    def median(self) -> float:
        return float(statistics.median(self.values))

    @property
    def min(self) -> float:
        return float(min(self.values))

    @property
    def max(self) -> float:
        return float(max(self.values))

    def fmt(self, spec: str = ".3g") -> str:
        """``median (min-max) unit`` over the rounds."""
        u = f" {self.unit}" if self.unit else ""
        return f"{self.median:{spec}} ({self.min:{spec}}-{self.max:{spec}}){u}"

    def record(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "unit": self.unit,
            "values": self.values,
            "median": self.median,
            "min": self.min,
            "max": self.max,
        }


def steps_per_second(env: Any, action: Any, steps: int) -> float:
    """Env steps per second of ``env`` over ``steps`` steps under a fixed ``action``, the resets
    at episode ends included (the env is reset with seed 0 first, untimed)."""
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


class CallCount:
    """How many times each method was called before (0 at its first call): the seed of a
    method's next call when each round must train or draw afresh."""

    def __init__(self) -> None:
        self.n: dict[str, int] = {}

    def __call__(self, name: str) -> int:
        self.n[name] = self.n.get(name, -1) + 1
        return self.n[name]


def _orders(names: Sequence[str], rounds: int) -> list[list[str]]:
    """The call order of every round: rotated by one each round pair, reversed every other
    round (ABC, CBA, BCA, ACB, CAB, BAC for three methods)."""
    k = len(names)
    out = []
    for r in range(rounds):
        shift = (r // 2) % k
        order = list(names[shift:]) + list(names[:shift])
        out.append(order[::-1] if r % 2 else order)
    return out


def interleave(
    methods: Mapping[str, Callable[[], float | None]],
    rounds: int,
    warmup: int = 1,
    unit: str = "s",
) -> dict[str, Series]:
    """Each method once per round, in interleaved order (see the module docstring), after
    ``warmup`` untimed calls of each. A method's callable either returns the value it measured
    itself (e.g. steps per second, or the median of a few solves) or None, and then its wall
    time is the value. Returns one :class:`Series` per method, in ``unit``."""
    if not methods:
        raise ValueError("methods is empty: nothing to time")
    if not (isinstance(rounds, int) and rounds >= 1):
        raise ValueError(f"rounds = {rounds!r} must be an integer >= 1")
    if not (isinstance(warmup, int) and warmup >= 0):
        raise ValueError(f"warmup = {warmup!r} must be an integer >= 0")
    names = list(methods)
    for name in names:
        for _ in range(warmup):
            methods[name]()
    values: dict[str, list[float]] = {n: [] for n in names}
    for order in _orders(names, rounds):
        for name in order:
            t0 = time.perf_counter()
            got = methods[name]()
            wall = time.perf_counter() - t0
            values[name].append(float(wall if got is None else got))
    return {n: Series(n, v, unit) for n, v in values.items()}


def ratio(num: Series, den: Series, name: str | None = None) -> Series:
    """``num / den`` round by round (e.g. the anchor's time over ours: how many times faster
    ours is)."""
    if len(num.values) != len(den.values):
        raise ValueError(
            f"{num.name!r} has {len(num.values)} rounds and {den.name!r} {len(den.values)}: "
            "a ratio needs the same rounds"
        )
    vals = [a / b if b else math.inf for a, b in zip(num.values, den.values, strict=True)]
    return Series(name or f"{num.name} / {den.name}", vals, "x")


@dataclass
class Target:
    """A stated claim on a series: ``series >= threshold`` (or ``<=``), checked on the median
    over rounds and on the worst round."""

    claim: str
    series: Series
    threshold: float
    sense: str = ">="

    def __post_init__(self) -> None:
        if self.sense not in (">=", "<="):
            raise ValueError(f"sense = {self.sense!r}; allowed: '>=', '<='")

    def _ok(self, v: float) -> bool:
        return v >= self.threshold if self.sense == ">=" else v <= self.threshold

    @property
    def worst(self) -> float:
        return self.series.min if self.sense == ">=" else self.series.max

    @property
    def median_met(self) -> bool:
        return self._ok(self.series.median)

    @property
    def worst_met(self) -> bool:
        return self._ok(self.worst)

    def line(self) -> str:
        """One printed line: the claim, the measurement, and the verdicts."""
        yes = {True: "met", False: "NOT met"}
        return (
            f"target: {self.claim} [{self.series.name} {self.sense} {self.threshold:g}]: "
            f"{self.series.fmt()}; median {yes[self.median_met]}, worst round "
            f"{yes[self.worst_met]}"
        )

    def record(self) -> dict[str, Any]:
        return {
            "claim": self.claim,
            "series": self.series.record(),
            "threshold": self.threshold,
            "sense": self.sense,
            "median_met": self.median_met,
            "worst": self.worst,
            "worst_met": self.worst_met,
        }


@dataclass
class Report:
    """What a benchmark measured: its series and targets (printed as it goes, and written
    by :meth:`emit` for ``make bench``)."""

    benchmark: str
    series: list[Series] = field(default_factory=list)
    targets: list[Target] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add(self, s: Series, label: str | None = None, spec: str = ".3g") -> Series:
        self.series.append(s)
        print(f"{label or s.name}: {s.fmt(spec)}", flush=True)
        return s

    def target(self, claim: str, s: Series, threshold: float, sense: str = ">=") -> Target:
        t = Target(claim, s, threshold, sense)
        self.targets.append(t)
        print(t.line(), flush=True)
        return t

    def note(self, text: str) -> None:
        """A statement the table should carry (e.g. an advantage of ours the anchor lacks)."""
        self.notes.append(text)
        print(f"note: {text}", flush=True)

    def emit(self) -> None:
        """Write ``<benchmark>.json`` into ``$OCP_BENCH_OUT`` when ``make bench`` runs this."""
        out = os.environ.get(OUT_ENV)
        if not out:
            return
        path = Path(out) / f"{self.benchmark}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        data = {
            "benchmark": self.benchmark,
            "series": [s.record() for s in self.series],
            "targets": [t.record() for t in self.targets],
            "notes": self.notes,
        }
        path.write_text(json.dumps(data, indent=1), encoding="utf-8")

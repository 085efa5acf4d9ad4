"""The results store: one row per (entry, env, split, training seed, episode), with provenance.

An embedded SQLite file by default (``results.sqlite`` in the working directory); any other
SQLAlchemy URL (``postgresql://...``) for a shared server. A sweep writes each job's rows, its
learning curve and its sample trajectory in one transaction together with the job's completion
mark, so a run killed at any point loses nothing already written, and ``--resume`` skips exactly
the jobs that are marked done.

Tables: ``meta`` (schema version, who made the file), ``jobs``, ``episodes``, ``curves``,
``trajectories``, ``refs`` (certified optima). A file that is not SQLite, or a database without
this project's ``meta`` row, is refused with a clear error instead of being written over.
"""

from __future__ import annotations

import csv
import json
import platform
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import sqlalchemy as sa
from sqlalchemy.exc import DatabaseError, OperationalError

SCHEMA_VERSION = 1
MAGIC = "ocp-envs results"

metadata = sa.MetaData()

meta_t = sa.Table(
    "meta",
    metadata,
    sa.Column("key", sa.String, primary_key=True),
    sa.Column("value", sa.String, nullable=False),
)
jobs_t = sa.Table(
    "jobs",
    metadata,
    sa.Column("job_key", sa.String, primary_key=True),
    sa.Column("entry", sa.String, nullable=False),
    sa.Column("env_id", sa.String, nullable=False),
    sa.Column("train_seed", sa.Integer, nullable=False),
    sa.Column("kind", sa.String, nullable=False),
    sa.Column("budget", sa.String, nullable=False),
    sa.Column("config", sa.Text, nullable=False),  # JSON
    sa.Column("train_env_steps", sa.Integer),
    sa.Column("train_seconds", sa.Float),
    sa.Column("git_revision", sa.String, nullable=False),
    sa.Column("versions", sa.Text, nullable=False),  # JSON
    sa.Column("machine", sa.String, nullable=False),
    sa.Column("started_at", sa.String, nullable=False),
    sa.Column("finished_at", sa.String, nullable=False),
)
episodes_t = sa.Table(
    "episodes",
    metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), nullable=False),
    sa.Column("entry", sa.String, nullable=False),
    sa.Column("env_id", sa.String, nullable=False),
    sa.Column("split", sa.String, nullable=False),
    sa.Column("budget", sa.String, nullable=False),
    sa.Column("train_seed", sa.Integer, nullable=False),
    sa.Column("episode_seed", sa.Integer, nullable=False),
    sa.Column("objective", sa.Float, nullable=False),
    sa.Column("reference", sa.Float),  # certified optimum of this episode's plant
    sa.Column("episode_return", sa.Float, nullable=False),
    sa.Column("max_violation", sa.Float, nullable=False),
    sa.Column("integrated_violation", sa.Float, nullable=False),
    sa.Column("steps", sa.Integer, nullable=False),
    sa.Column("step_seconds_median", sa.Float, nullable=False),
    sa.Column("step_seconds_p95", sa.Float, nullable=False),
    sa.UniqueConstraint("entry", "env_id", "split", "budget", "train_seed", "episode_seed"),
)
curves_t = sa.Table(
    "curves",
    metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), nullable=False),
    sa.Column("env_steps", sa.Integer, nullable=False),
    sa.Column("objective", sa.Float, nullable=False),
)
trajectories_t = sa.Table(
    "trajectories",
    metadata,
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), primary_key=True),
    sa.Column("data", sa.Text, nullable=False),  # JSON: t, x, u, state and control names
)
refs_t = sa.Table(
    "refs",
    metadata,
    sa.Column("env_id", sa.String, primary_key=True),
    sa.Column("objective", sa.Float, nullable=False),
    sa.Column("data", sa.Text, nullable=False),  # JSON of the certified Reference
)

# columns that are the same in every run of the same sweep (timings and provenance excluded)
DETERMINISTIC = (
    "entry",
    "env_id",
    "split",
    "budget",
    "train_seed",
    "episode_seed",
    "objective",
    "reference",
    "episode_return",
    "max_violation",
    "integrated_violation",
    "steps",
)


class StoreError(ValueError):
    """The results file cannot be used (corrupt, foreign, or of another schema)."""


def default_url(path: str | Path = "results.sqlite") -> str:
    return f"sqlite:///{Path(path)}"


def machine() -> str:
    return (
        f"{platform.node()} {platform.machine()} {platform.system()} py{platform.python_version()}"
    )


class ResultsStore:
    """Open (creating if needed) a results database by path or SQLAlchemy URL."""

    def __init__(self, url_or_path: str | Path = "results.sqlite"):
        url = str(url_or_path)
        if "://" not in url:
            path = Path(url)
            if path.exists() and path.is_file() and path.stat().st_size > 0:
                with path.open("rb") as fh:
                    if fh.read(16) != b"SQLite format 3\x00":
                        raise StoreError(
                            f"{path} is not a results database (not an SQLite file); "
                            "give another --db path or remove it"
                        )
            url = default_url(path)
        self.url = url
        self.engine = sa.create_engine(url)
        try:
            self._init_schema()
        except (DatabaseError, OperationalError) as exc:
            raise StoreError(f"{url}: cannot be read as a results database ({exc.orig})") from None

    def _init_schema(self) -> None:
        insp = sa.inspect(self.engine)
        tables = set(insp.get_table_names())
        if tables and "meta" not in tables:
            raise StoreError(
                f"{self.url} holds tables {sorted(tables)} but no ocp-envs 'meta' table: "
                "a foreign database; give another --db path"
            )
        metadata.create_all(self.engine)
        with self.engine.begin() as con:
            rows = dict(con.execute(sa.select(meta_t.c.key, meta_t.c.value)).all())
            if not rows:
                con.execute(
                    meta_t.insert(),
                    [
                        {"key": "magic", "value": MAGIC},
                        {"key": "schema_version", "value": str(SCHEMA_VERSION)},
                    ],
                )
            elif rows.get("magic") != MAGIC:
                raise StoreError(f"{self.url} is not an ocp-envs results database")
            elif rows.get("schema_version") != str(SCHEMA_VERSION):
                raise StoreError(
                    f"{self.url} has schema version {rows.get('schema_version')}, this "
                    f"ocp-envs reads version {SCHEMA_VERSION}"
                )

    # ---- writing ------------------------------------------------------------------------------
    def done_jobs(self) -> set[str]:
        with self.engine.connect() as con:
            return set(con.execute(sa.select(jobs_t.c.job_key)).scalars())

    def write_job(
        self,
        job: Mapping[str, Any],
        episodes: Sequence[Mapping[str, Any]],
        curve: Sequence[tuple[int, float]] = (),
        trajectory: Mapping[str, Any] | None = None,
    ) -> None:
        """All of one job in one transaction (the job's mark included)."""
        with self.engine.begin() as con:
            con.execute(jobs_t.insert(), [dict(job)])
            if episodes:
                con.execute(episodes_t.insert(), [dict(e) for e in episodes])
            if curve:
                con.execute(
                    curves_t.insert(),
                    [
                        {"job_key": job["job_key"], "env_steps": int(s), "objective": float(j)}
                        for s, j in curve
                    ],
                )
            if trajectory is not None:
                con.execute(
                    trajectories_t.insert(),
                    [{"job_key": job["job_key"], "data": json.dumps(trajectory)}],
                )

    def write_reference(self, env_id: str, objective: float, data: Mapping[str, Any]) -> None:
        with self.engine.begin() as con:
            con.execute(refs_t.delete().where(refs_t.c.env_id == env_id))
            con.execute(
                refs_t.insert(),
                [{"env_id": env_id, "objective": objective, "data": json.dumps(data, default=str)}],
            )

    # ---- reading ------------------------------------------------------------------------------
    def _rows(self, table: sa.Table, order: Iterable[Any] = ()) -> list[dict[str, Any]]:
        with self.engine.connect() as con:
            q = sa.select(table)
            for col in order:
                q = q.order_by(col)
            return [dict(r._mapping) for r in con.execute(q)]

    def episodes(self) -> list[dict[str, Any]]:
        c = episodes_t.c
        return self._rows(
            episodes_t, (c.env_id, c.entry, c.split, c.budget, c.train_seed, c.episode_seed)
        )

    def jobs(self) -> list[dict[str, Any]]:
        return self._rows(jobs_t, (jobs_t.c.job_key,))

    def curves(self) -> list[dict[str, Any]]:
        return self._rows(curves_t, (curves_t.c.job_key, curves_t.c.env_steps))

    def trajectories(self) -> dict[str, dict[str, Any]]:
        return {r["job_key"]: json.loads(r["data"]) for r in self._rows(trajectories_t)}

    def references(self) -> dict[str, dict[str, Any]]:
        return {
            r["env_id"]: {"objective": r["objective"], **json.loads(r["data"])}
            for r in self._rows(refs_t)
        }

    def export(self, path: str | Path) -> Path:
        """Episode rows joined with their job's provenance, as ``.csv`` or ``.json``."""
        path = Path(path)
        jobs = {j["job_key"]: j for j in self.jobs()}
        rows = []
        for e in self.episodes():
            j = jobs[e["job_key"]]
            rows.append(
                {
                    **e,
                    **{
                        k: j[k]
                        for k in (
                            "kind",
                            "budget",
                            "config",
                            "train_env_steps",
                            "train_seconds",
                            "git_revision",
                            "versions",
                            "machine",
                            "started_at",
                            "finished_at",
                        )
                    },
                }
            )
        if path.suffix == ".json":
            path.write_text(json.dumps(rows, indent=1))
        elif path.suffix == ".csv":
            with path.open("w", newline="") as fh:
                if rows:
                    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                    w.writeheader()
                    w.writerows(rows)
        else:
            raise ValueError(f"export path {str(path)!r} must end in .csv or .json")
        return path

"""The results store: one row per (entry, env, split, training seed, episode), with provenance.

An embedded SQLite file by default (``results.sqlite`` in the working directory); any other
SQLAlchemy URL (``postgresql://...``) for a shared server. A sweep writes each job's rows, its
learning curve and its sample trajectory in one transaction together with the job's completion
mark, so a run killed at any point loses nothing already written, and ``--resume`` skips exactly
the jobs that are marked done. The sweep's defining arguments (budget, evaluation seeds, envs,
entries) are kept in ``meta``: a ``--resume`` with other ones is refused instead of mixing two
seed sets in one table.

Several sweeps may share one SQLite file (WAL mode, ``BEGIN IMMEDIATE`` write transactions, a
busy timeout): a job that the other sweep has finished is not written twice. An SQLite file in
WAL mode has ``-wal`` and ``-shm`` files beside it while it is open (and after a killed run,
until the next open): copy the three together, or open and close it first.

A store also travels as a folder of small files (:meth:`ResultsStore.dump`,
:meth:`ResultsStore.load`; ``ocp-envs store dump|load``): one gzipped JSON file per finished
job, written once and never changed. A long sweep split over machines that keep nothing (its
store in a temporary folder) is so committed job by job and resumed from a fresh store loaded
from the folder.

Every job file of a dump carries a SHA-256 of its content (``sha256``: of the canonical JSON of
the record without that field, :func:`content_hash`), and so does every ref file; :meth:`load`
refuses a file whose content does not match its hash, naming the file (a ref file without hash,
from before hashes, is loaded as it is). The hash is a checksum against edited or damaged
files, not a signature: whoever recomputes it can forge a record, which is what the stored
actions and ``ocp-envs verify`` (:mod:`leaderboards.verify`) catch. Job files written before
hashes (schema version 1, e.g. the committed ``leaderboards/full-store``) have none: they are
loaded and their jobs marked unverified (``unverified_jobs``), and dumped again byte for byte as
they were; a file without hash that stores actions (which only files with a hash do) is
refused.

Each episode's actions (the array the controller returned at each step, float64) are kept in
``actions``, gzipped, so that :mod:`leaderboards.verify` can replay the episode and recompute its
objective and violations; ``verdicts`` keeps the outcome of that replay per episode.

Tables: ``meta`` (schema version, who made the file), ``jobs``, ``episodes``, ``curves``,
``trajectories``, ``refs`` (certified optima), ``actions``, ``verdicts``, ``unverified_jobs``.
A store of schema version 1 (before the last three) is read and, where it can be written,
upgraded in place by adding them (no existing row changes). A file that is not SQLite, or a
database without this project's ``meta`` row, is refused with a clear error instead of being
written over; so is a damaged file (SQLite's ``quick_check`` at open), a read-only one (at the
sweep's start, before anything is computed) and one locked for longer than the busy timeout:
every database error is a :class:`StoreError` that names the file and what was being done.
"""

from __future__ import annotations

import base64
import csv
import gzip
import hashlib
import json
import math
import platform
import random
import re
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import sqlalchemy as sa
from sqlalchemy.exc import ArgumentError, DBAPIError, IntegrityError, OperationalError

from ocp_envs.provenance import utc_now, write_bytes_atomic, write_json_atomic

SCHEMA_VERSION = 2
READABLE_SCHEMAS = (1, 2)
"""Schema versions this ocp-envs reads: 1 (before actions, verdicts and content hashes) is
upgraded on open by adding the new tables."""
MAGIC = "ocp-envs results"
DUMP_FORMAT = 1  # the layout of ResultsStore.dump's folder
HASH_KEY = "sha256"  # a dump file's content hash (of the record without this key)
VERDICTS = ("verified", "mismatch", "not verifiable")  # leaderboards.verify's verdicts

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
actions_t = sa.Table(
    "actions",
    metadata,
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), primary_key=True),
    sa.Column("split", sa.String, primary_key=True),
    sa.Column("episode_seed", sa.Integer, primary_key=True),
    sa.Column("steps", sa.Integer, nullable=False),
    sa.Column("width", sa.Integer, nullable=False),
    sa.Column("data", sa.LargeBinary, nullable=False),  # gzip of the float64 array, row-major
)
verdicts_t = sa.Table(
    "verdicts",
    metadata,
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), primary_key=True),
    sa.Column("split", sa.String, primary_key=True),
    sa.Column("episode_seed", sa.Integer, primary_key=True),
    sa.Column("verdict", sa.String, nullable=False),  # one of VERDICTS
    sa.Column("detail", sa.Text, nullable=False),  # JSON: stored and replayed values, reason
    sa.Column("checked_at", sa.String, nullable=False),
)
unverified_t = sa.Table(
    "unverified_jobs",
    metadata,
    sa.Column("job_key", sa.String, sa.ForeignKey("jobs.job_key"), primary_key=True),
    sa.Column("reason", sa.Text, nullable=False),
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
    """The results store cannot be used as asked: the file is corrupt, foreign, of another
    schema, read-only or locked, or it holds a sweep with other arguments."""


BUSY_TIMEOUT_S = 60.0  # how long a writer waits for another process's transaction
EXPORT_SUFFIXES = (".csv", ".json")
SWEEP_LABELS = {
    "budget": "budget",
    "seeds": "episodes",
    "envs": "envs",
    "entries": "entries",
    "rl_backends": "RL backends",
}
OPTIONAL_ARGS = ("rl_backends",)
"""Sweep arguments recorded only where they differ from their default: a stored sweep without
one had the default (absent), so that a resume that asks for another is refused."""


def default_url(path: str | Path = "results.sqlite") -> str:
    return f"sqlite:///{Path(path)}"


def machine() -> str:
    return (
        f"{platform.node()} {platform.machine()} {platform.system()} py{platform.python_version()}"
    )


def check_export_path(path: str | Path) -> Path:
    """``path`` as an export target, or a ValueError (the suffix, a missing folder)."""
    path = Path(path)
    if path.suffix not in EXPORT_SUFFIXES:
        raise ValueError(f"export path {str(path)!r} must end in {' or '.join(EXPORT_SUFFIXES)}")
    if not path.parent.is_dir():
        raise ValueError(f"export path {str(path)!r}: folder {str(path.parent)!r} does not exist")
    return path


def _describe(key: str, value: Any) -> str:
    if key == "rl_backends":
        got = ", ".join(f"{a}={b}" for a, b in sorted((value or {}).items()))
        return got or "sb3 for every algorithm"
    if value is None:
        return "all"
    if key == "seeds" and isinstance(value, list):
        ints = [int(v) for v in value]
        if len(ints) > 3 and ints == list(range(ints[0], ints[0] + len(ints))):
            seeds = f"{ints[0]}..{ints[-1]}"
        else:
            seeds = ", ".join(map(str, ints))
        return f"{len(ints)} (seeds {seeds})"
    if isinstance(value, list):
        return ", ".join(map(str, value)) or "none"
    return repr(value) if isinstance(value, str) else str(value)


def _gz_json(data: Any) -> bytes:
    """``data`` as gzipped JSON, byte for byte the same for the same data (sorted keys, no
    time stamp in the gzip header), so that a job's file does not change when dumped again."""
    text = json.dumps(data, sort_keys=True, allow_nan=True, separators=(",", ":"))
    return gzip.compress(text.encode("utf-8"), mtime=0)


def _dump_name(key: str) -> str:
    """A file name for the job or env ``key``: its characters outside ``[A-Za-z0-9._=-]`` made
    ``_``, with 8 hex digits of its hash so that two keys never share a file."""
    safe = re.sub(r"[^A-Za-z0-9._=-]+", "_", key)
    return f"{safe}-{hashlib.sha256(key.encode('utf-8')).hexdigest()[:8]}.json.gz"


def content_hash(record: Mapping[str, Any]) -> str:
    """The SHA-256 (hex) of ``record`` without its :data:`HASH_KEY`, over its canonical JSON
    (sorted keys, no spaces: the text :func:`_gz_json` writes)."""
    body = {k: v for k, v in record.items() if k != HASH_KEY}
    text = json.dumps(body, sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _sealed(record: Mapping[str, Any]) -> dict[str, Any]:
    return {**record, HASH_KEY: content_hash(record)}


def _same_ref(old: bytes, new: bytes, record: Mapping[str, Any]) -> bool:
    """Whether a dump's ref file ``old`` holds ``record``: the same bytes as ``new``, or a file
    from before hashes with the same content (left as it is, not re-hashed)."""
    if old == new:
        return True
    try:
        rec = json.loads(gzip.decompress(old))
    except (OSError, ValueError, EOFError):
        return False
    same = json.loads(json.dumps(record, allow_nan=True))
    return isinstance(rec, dict) and HASH_KEY not in rec and rec == same


def pack_actions(actions: Any) -> tuple[int, int, bytes]:
    """An episode's actions (one row of floats per step) as the store keeps them: ``(steps,
    width, gzip of the little-endian float64 array, row-major)``."""
    a = np.asarray(actions, dtype="<f8")
    if a.ndim != 2:
        if a.size:
            raise ValueError(f"actions of shape {a.shape}: expected one row per step")
        a = a.reshape(0, 0)
    return a.shape[0], a.shape[1], gzip.compress(a.tobytes(), mtime=0)


def unpack_actions(steps: int, width: int, data: bytes) -> np.ndarray:
    """The float64 ``(steps, width)`` array of :func:`pack_actions`; a ValueError if ``data``
    is not that."""
    try:
        raw = gzip.decompress(bytes(data))
    except (OSError, EOFError, ValueError, TypeError) as exc:
        raise ValueError(f"the stored actions are not gzip data ({exc})") from exc
    if len(raw) != 8 * steps * width:
        raise ValueError(
            f"the stored actions hold {len(raw)} bytes, not {steps} x {width} float64 values"
        )
    return np.frombuffer(raw, dtype="<f8").reshape(steps, width).astype(np.float64)


def _actions_record(steps: int, width: int, data: bytes) -> dict[str, Any]:
    """Stored actions in a dump's episode record."""
    return {"shape": [steps, width], "gzip_float64_base64": base64.b64encode(data).decode()}


def _actions_from_record(value: Any) -> tuple[int, int, bytes]:
    """``(steps, width, data)`` from an episode row's ``actions``: the rows of floats that
    :meth:`~leaderboards.evaluate.Episode.row` gives, or a dump's :func:`_actions_record`."""
    if not isinstance(value, Mapping):
        return pack_actions(value)
    shape, text = value.get("shape"), value.get("gzip_float64_base64")
    if (
        not isinstance(shape, list)
        or len(shape) != 2
        or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape)
        or not isinstance(text, str)
    ):
        raise ValueError("the actions are not {shape: [steps, width], gzip_float64_base64: ...}")
    try:
        data = base64.b64decode(text, validate=True)
    except ValueError as exc:
        raise ValueError(f"the actions are not base64 ({exc})") from exc
    unpack_actions(shape[0], shape[1], data)  # checks it
    return shape[0], shape[1], data


_KINDS = ((sa.Float, (int, float), "a number"), (sa.Integer, (int,), "an integer"))


def _field_problem(col: sa.Column, value: Any) -> str | None:
    """What is wrong with ``value`` for column ``col`` (None: nothing)."""
    nan = isinstance(value, float) and math.isnan(value)
    if value is None or nan:
        if col.nullable and not col.primary_key:
            return None
        return f"is {'NaN' if nan else 'null'}, where the store requires a value"
    for kind, types, what in _KINDS:
        if isinstance(col.type, kind):
            ok = isinstance(value, types) and not isinstance(value, bool)
            return None if ok else f"is not {what}"
    if isinstance(col.type, sa.String) and not isinstance(value, str):
        return "is not a string"
    return None


def _check_row(table: sa.Table, row: Any, what: str, extra: Sequence[str] = ()) -> None:
    """``row`` as one row of ``table`` (its id aside), or a ValueError naming ``what``, the
    field and the value."""
    if not isinstance(row, Mapping):
        raise ValueError(f"{what} is not an object")
    for key in row:
        if key not in table.c and key not in extra:
            raise ValueError(f"{what} has field {key!r}, which is not a column of {table.name}")
    for col in table.c:
        if col.name == "id":
            continue
        if col.name not in row:
            raise ValueError(f"{what} lacks field {col.name!r}")
        problem = _field_problem(col, row[col.name])
        if problem is not None:
            shown = repr(row[col.name])
            shown = shown if len(shown) <= 60 else shown[:57] + "..."
            raise ValueError(f"{what}: field {col.name!r} = {shown} {problem}")


def _check_job_record(rec: Any) -> None:
    """A dump's job record as :meth:`ResultsStore.write_job` takes it, or a ValueError that
    names the field and its value."""
    if not isinstance(rec, Mapping):
        raise ValueError("the record is not an object")
    for key in ("job", "episodes", "curve", "trajectory"):
        if key not in rec:
            raise ValueError(f"the record lacks {key!r}")
    _check_row(jobs_t, rec["job"], "the job row")
    if not isinstance(rec["episodes"], list):
        raise ValueError("'episodes' is not a list")
    for i, e in enumerate(rec["episodes"]):
        what = f"episode row {i}"
        if isinstance(e, Mapping):
            what += f" (split {e.get('split')!r}, episode seed {e.get('episode_seed')!r})"
        _check_row(episodes_t, e, what, extra=("actions",))
        if e["job_key"] != rec["job"]["job_key"]:
            raise ValueError(f"{what}: field 'job_key' = {e['job_key']!r} is not the job's")
        if e.get("actions") is not None:
            try:
                _actions_from_record(e["actions"])
            except ValueError as exc:
                raise ValueError(f"{what}: field 'actions': {exc}") from exc
    curve = rec["curve"]
    if not isinstance(curve, list) or not all(
        isinstance(p, list)
        and len(p) == 2
        and _field_problem(curves_t.c.env_steps, p[0]) is None
        and _field_problem(curves_t.c.objective, p[1]) is None
        for p in curve
    ):
        raise ValueError("'curve' is not a list of [env steps, objective] pairs of numbers")
    if rec["trajectory"] is not None and not isinstance(rec["trajectory"], Mapping):
        raise ValueError("'trajectory' is not an object")


def _check_ref_record(rec: Any) -> None:
    if not isinstance(rec, Mapping) or not {"env_id", "objective", "data"} <= set(rec):
        raise ValueError("the record is not {env_id, objective, data}")
    if not isinstance(rec["env_id"], str):
        raise ValueError(f"field 'env_id' = {rec['env_id']!r} is not a string")
    obj = rec["objective"]
    if isinstance(obj, bool) or not isinstance(obj, int | float):
        raise ValueError(f"field 'objective' = {obj!r} is not a number")
    if not isinstance(rec["data"], Mapping):
        raise ValueError("field 'data' is not an object")


_DRIVERS = {
    "psycopg": "psycopg[binary]",
    "psycopg2": "psycopg2-binary",
    "MySQLdb": "mysqlclient",
    "pymysql": "PyMySQL",
    "cx_Oracle": "cx_Oracle",
}
"""The pip package of a database driver module, where the two names differ."""


class ResultsStore:
    """Open (creating if needed) a results database by path or SQLAlchemy URL.

    An SQLite file is put in WAL mode and every writer waits up to ``busy_timeout`` seconds
    for another's transaction, so several sweeps may share one file (on a local disk). Every
    database error comes out as a :class:`StoreError` that says what is wrong with the file.

    ``create=False`` (for the commands that read a store: report, dump, verify) refuses a
    missing file, an empty one and a database without this project's tables before anything
    is written to it, instead of making it a new store.
    """

    def __init__(
        self,
        url_or_path: str | Path = "results.sqlite",
        busy_timeout: float = BUSY_TIMEOUT_S,
        create: bool = True,
    ):
        url = str(url_or_path)
        self.where = url
        self._create = create
        self._absent: set[str] = set()  # tables of a read-only version-1 store: read as empty
        if "://" not in url:
            path = Path(url)
            self.where = str(path)
            if not create and not path.is_file():
                raise StoreError(f"{path}: no such results file")
            if not create and path.stat().st_size == 0:
                raise StoreError(
                    f"{path} is an empty file, not a results store (it was left as it is); "
                    "give the --db of a sweep"
                )
            try:
                if path.is_file() and path.stat().st_size > 0:
                    with path.open("rb") as fh:
                        head = fh.read(16)
                    # shorter: another process is creating it right now; SQLite will tell
                    if len(head) == 16 and head != b"SQLite format 3\x00":
                        raise StoreError(
                            f"{path} is not a results database (not an SQLite file); "
                            "give another --db path or remove it"
                        )
            except OSError as exc:
                raise StoreError(f"{path} cannot be read ({exc.strerror})") from exc
            url = default_url(path)
        self.url = url
        self.busy_timeout = float(busy_timeout)
        self.engine = self._engine(url)
        with self._guard("open it"):
            self._init_schema()

    def _engine(self, url: str) -> sa.Engine:
        """The SQLAlchemy engine of ``url``; an unknown scheme or a driver that is not
        installed as a StoreError that says what to give or install."""
        try:
            parsed = sa.engine.make_url(url)
        except ArgumentError as exc:
            raise StoreError(f"--db {url!r} is neither a file path nor a database URL") from exc
        shown = parsed.render_as_string(hide_password=True) if parsed.password else url
        if "://" in self.where:
            self.where = shown  # no password in any message
        self._sqlite = parsed.get_backend_name() == "sqlite"
        kw: dict[str, Any] = {}
        if self._sqlite:
            kw["connect_args"] = {"timeout": self.busy_timeout}
        try:
            return sa.create_engine(parsed, **kw)
        except ModuleNotFoundError as exc:
            module = (exc.name or "").split(".")[0]
            package = _DRIVERS.get(module, module)
            raise StoreError(
                f"{shown}: the {parsed.get_backend_name()} driver {module!r} is not installed; "
                f"install it (pip install '{package}') or name another driver in the URL "
                f"({parsed.get_backend_name()}+DRIVER://...)"
            ) from exc
        except ArgumentError as exc:  # NoSuchModuleError: no dialect of that name
            raise StoreError(
                f"{shown}: unknown database URL scheme {parsed.drivername!r} ({exc}); give a "
                "file path, sqlite:///PATH or a server URL such as postgresql://USER@HOST/DB"
            ) from exc

    def close(self) -> None:
        """Close the pooled connections (SQLite then folds its ``-wal`` file back in)."""
        self.engine.dispose()

    # ---- errors and transactions ----------------------------------------------------------
    def _error(self, exc: BaseException, action: str) -> StoreError:
        orig = getattr(exc, "orig", None) or exc
        text = str(orig)
        low = text.lower()
        if "readonly" in low or "read-only" in low:
            return StoreError(
                f"{self.where} is read-only ({text}): cannot {action}; make the file and its "
                "folder writable, or give another --db path"
            )
        if "malformed" in low or "not a database" in low or "corrupt" in low:
            return StoreError(
                f"{self.where} is damaged ({text}): cannot {action}. It was left as it is: "
                "restore it from a copy, or give another --db path"
            )
        if "locked" in low or "busy" in low:
            return StoreError(
                f"{self.where} stayed locked by another process for more than "
                f"{self.busy_timeout:g} s: cannot {action}; run again when that one is done"
            )
        if "unable to open" in low:
            return StoreError(
                f"{self.where} cannot be opened ({text}): does its folder exist, and may this "
                "user write there?"
            )
        return StoreError(f"{self.where}: cannot {action} ({type(orig).__name__}: {text})")

    @contextmanager
    def _guard(self, action: str) -> Iterator[None]:
        """Database errors as a StoreError naming ``action``."""
        try:
            yield
        except DBAPIError as exc:
            raise self._error(exc, action) from exc

    def _writable(self, action: str) -> None:
        """A read-only store of schema version 1 (not upgraded): a StoreError for ``action``."""
        if self._absent:
            raise StoreError(
                f"{self.where} is read-only (a store of schema version 1 that could not be "
                f"upgraded): cannot {action}; make the file and its folder writable, or give "
                "another --db path"
            )

    @contextmanager
    def _transaction(self) -> Iterator[sa.Connection]:
        """One write transaction; on SQLite it takes the write lock at once (``BEGIN
        IMMEDIATE``), so a read in it sees the latest commit and the writes cannot deadlock."""
        with self.engine.connect() as con:
            if self._sqlite:
                con.exec_driver_sql("BEGIN IMMEDIATE")
            yield con
            con.commit()

    def _meta_rows(self) -> tuple[set[str], dict[str, str]]:
        """The database's tables and its ``meta`` rows (none without a meta table)."""
        tables = set(sa.inspect(self.engine).get_table_names())
        rows: dict[str, str] = {}
        if "meta" in tables:
            with self.engine.connect() as con:
                rows = dict(con.execute(sa.select(meta_t.c.key, meta_t.c.value)).all())
        return tables, rows

    def _init_schema(self) -> None:
        if not self._create:  # looked at before anything (WAL mode included) is written
            tables, rows = self._meta_rows()
            self._refuse_foreign(tables)
            if not rows:
                raise StoreError(
                    f"{self.where} is not a results store (it holds no ocp-envs tables; it "
                    "was left as it is); give the --db of a sweep"
                )
        if self._sqlite:
            self._prepare_sqlite()
        tables, rows = self._meta_rows()
        self._refuse_foreign(tables)
        if rows:
            self._check_meta(rows)
            if tables >= set(metadata.tables) and rows["schema_version"] == str(SCHEMA_VERSION):
                return
        # new, half-created or of version 1: create the missing tables under the write lock,
        # after looking again, since another process may be creating the same file right now
        try:
            with self._transaction() as con:
                self._refuse_foreign(set(sa.inspect(con).get_table_names()))
                metadata.create_all(con)
                rows = dict(con.execute(sa.select(meta_t.c.key, meta_t.c.value)).all())
                if not rows:
                    con.execute(
                        meta_t.insert(),
                        [
                            {"key": "magic", "value": MAGIC},
                            {"key": "schema_version", "value": str(SCHEMA_VERSION)},
                        ],
                    )
                else:
                    self._check_meta(rows)
                    con.execute(
                        meta_t.update()
                        .where(meta_t.c.key == "schema_version")
                        .values(value=str(SCHEMA_VERSION))
                    )
        except OperationalError as exc:
            if not rows or "readonly" not in str(exc.orig).lower():
                raise
            # a read-only store of version 1: read it as it is, the new tables as empty
            self._absent = set(metadata.tables) - tables

    def _prepare_sqlite(self) -> None:
        database = sa.engine.make_url(self.url).database or ""
        in_memory = database in ("", ":memory:") or "mode=memory" in self.url
        with self.engine.connect() as con:
            if not in_memory and Path(database).is_file() and Path(database).stat().st_size:
                rows = [r[0] for r in con.exec_driver_sql("PRAGMA quick_check(3)").all()]
                if rows != ["ok"]:
                    lines = [ln for r in rows for ln in str(r).splitlines()]
                    problems = [ln for ln in lines if not ln.startswith("***")][:2]
                    raise StoreError(
                        f"{self.where} is damaged (SQLite's quick_check: "
                        f"{'; '.join(problems)}). It was left as it is: restore it from a "
                        "copy, or give another --db path"
                    )
            if not in_memory:
                self._switch_to_wal(con)

    def _switch_to_wal(self, con: sa.Connection) -> None:
        """Put the file in WAL mode, waiting up to ``busy_timeout`` for other openers.

        SQLite answers the journal-mode switch with an immediate ``database is locked``,
        without calling its busy handler, while another connection is switching the same new
        file at the same moment: so the wait is done here, with short randomised sleeps.
        """
        deadline = time.monotonic() + self.busy_timeout
        rng = random.Random()
        while True:
            try:
                con.exec_driver_sql("PRAGMA journal_mode=WAL").all()
                return
            except OperationalError as exc:
                low = str(exc.orig).lower()
                if "readonly" in low:
                    return  # a read-only file can still be read; the first write says so
                if ("locked" not in low and "busy" not in low) or time.monotonic() > deadline:
                    raise
                con.rollback()
                time.sleep(rng.uniform(0.005, 0.05))

    def _refuse_foreign(self, tables: set[str]) -> None:
        if tables and "meta" not in tables:
            raise StoreError(
                f"{self.url} holds tables {sorted(tables)} but no ocp-envs 'meta' table: "
                "a foreign database; give another --db path"
            )

    def _check_meta(self, rows: Mapping[str, str]) -> None:
        if rows.get("magic") != MAGIC:
            raise StoreError(f"{self.where} is not an ocp-envs results database")
        if rows.get("schema_version") not in {str(v) for v in READABLE_SCHEMAS}:
            raise StoreError(
                f"{self.where} has schema version {rows.get('schema_version')}, this "
                f"ocp-envs reads versions {', '.join(map(str, READABLE_SCHEMAS))}"
            )

    # ---- the sweep's arguments ----------------------------------------------------------------
    def sweep_args(self) -> dict[str, Any] | None:
        """The defining arguments of the sweep stored here (see :meth:`claim_sweep`)."""
        with self._guard("read the sweep's arguments"), self.engine.connect() as con:
            raw = con.execute(sa.select(meta_t.c.value).where(meta_t.c.key == "sweep")).scalar()
        return None if raw is None else self._json(raw, "the sweep's arguments")

    def claim_sweep(self, args: Mapping[str, Any], resume: bool) -> set[str]:
        """Start (or resume) a sweep defined by ``args`` (budget, evaluation seeds, envs,
        entries: whatever makes its rows): returns the finished jobs.

        Refuses, before anything is computed or written, a store that holds finished jobs
        when ``resume`` is false, a resume whose ``args`` differ from the stored ones (that
        would mix two seed sets or budgets in one table), and a store that cannot be written.
        Checks and records ``args`` in one write transaction."""
        args = json.loads(json.dumps(dict(args)))
        with self._guard("record the sweep's arguments"), self._transaction() as con:
            done = set(con.execute(sa.select(jobs_t.c.job_key)).scalars())
            if done and not resume:
                raise StoreError(
                    f"{self.url} already holds {len(done)} finished jobs: pass --resume to "
                    "continue that sweep, or --db for a new results file"
                )
            raw = con.execute(sa.select(meta_t.c.value).where(meta_t.c.key == "sweep")).scalar()
            if raw:
                stored = self._json(raw, "the sweep's arguments")
            else:  # a file from before they were recorded, or a new one
                stored = self._args_from_rows(con) if done else None
            if stored is not None and (done or resume):
                keys = [*stored, *(k for k in OPTIONAL_ARGS if k in args and k not in stored)]
                differ = [k for k in keys if stored.get(k) != args.get(k)]
                if differ:
                    parts = [
                        f"{SWEEP_LABELS.get(k, k)}: stored {_describe(k, stored.get(k))}, "
                        f"requested {_describe(k, args.get(k))}"
                        for k in differ
                    ]
                    raise StoreError(
                        f"{self.where} holds a sweep with other arguments ({'; '.join(parts)}); "
                        "resuming it with these would mix two sweeps in one table. Resume "
                        "with the stored arguments, or give another --db path"
                    )
            con.execute(meta_t.delete().where(meta_t.c.key == "sweep"))
            con.execute(meta_t.insert(), [{"key": "sweep", "value": json.dumps(args)}])
        return done

    @staticmethod
    def _args_from_rows(con: sa.Connection) -> dict[str, Any]:
        """What a file written before the arguments were recorded says about them."""
        e = episodes_t.c
        budgets = sorted(con.execute(sa.select(e.budget).distinct()).scalars())
        seeds = sorted(con.execute(sa.select(e.episode_seed).distinct()).scalars())
        out: dict[str, Any] = {"seeds": seeds}
        if budgets:
            out["budget"] = budgets[0] if len(budgets) == 1 else budgets
        return out

    # ---- writing ------------------------------------------------------------------------------
    def done_jobs(self) -> set[str]:
        with self._guard("read the finished jobs"), self.engine.connect() as con:
            return set(con.execute(sa.select(jobs_t.c.job_key)).scalars())

    def has_job(self, job_key: str) -> bool:
        with self._guard(f"read job {job_key}"), self.engine.connect() as con:
            q = sa.select(jobs_t.c.job_key).where(jobs_t.c.job_key == job_key)
            return con.execute(q).first() is not None

    def write_job(
        self,
        job: Mapping[str, Any],
        episodes: Sequence[Mapping[str, Any]],
        curve: Sequence[tuple[int, float]] = (),
        trajectory: Mapping[str, Any] | None = None,
        *,
        unverified: str | None = None,
    ) -> bool:
        """All of one job in one transaction (the job's mark included). Returns False, and
        writes nothing, when the job is already there (finished by another sweep on the same
        store): its rows stay in the store exactly once.

        An episode row's ``actions`` (the rows of floats of
        :meth:`~leaderboards.evaluate.Episode.row`, or a dump's record of them) go into the
        ``actions`` table; ``unverified``: why the job's content cannot be trusted as written
        by a sweep (loaded from a dump file without content hash), kept in ``unverified_jobs``."""
        key = job["job_key"]
        self._writable(f"write job {key}")
        with self._guard(f"write job {key}"):
            try:
                with self._transaction() as con:
                    q = sa.select(jobs_t.c.job_key).where(jobs_t.c.job_key == key)
                    if con.execute(q).first() is not None:
                        return False
                    self._insert_job(con, job, episodes, curve, trajectory)
                    if unverified is not None:
                        con.execute(unverified_t.insert(), [{"job_key": key, "reason": unverified}])
            except IntegrityError:
                # a server database without SQLite's write lock: the other writer won the race
                if self.has_job(key):
                    return False
                raise
        return True

    @staticmethod
    def _insert_job(
        con: sa.Connection,
        job: Mapping[str, Any],
        episodes: Sequence[Mapping[str, Any]],
        curve: Sequence[tuple[int, float]],
        trajectory: Mapping[str, Any] | None,
    ) -> None:
        con.execute(jobs_t.insert(), [dict(job)])
        rows, actions = [], []
        for e in episodes:
            row = dict(e)
            stored = row.pop("actions", None)
            rows.append(row)
            if stored is not None:
                steps, width, data = _actions_from_record(stored)
                actions.append(
                    {
                        "job_key": job["job_key"],
                        "split": row["split"],
                        "episode_seed": row["episode_seed"],
                        "steps": steps,
                        "width": width,
                        "data": data,
                    }
                )
        if rows:
            con.execute(episodes_t.insert(), rows)
        if actions:
            con.execute(actions_t.insert(), actions)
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
        with self._guard(f"write the references of {env_id}"), self._transaction() as con:
            con.execute(refs_t.delete().where(refs_t.c.env_id == env_id))
            con.execute(
                refs_t.insert(),
                [{"env_id": env_id, "objective": objective, "data": json.dumps(data, default=str)}],
            )

    # ---- reading ------------------------------------------------------------------------------
    def _rows(self, table: sa.Table, order: Iterable[Any] = ()) -> list[dict[str, Any]]:
        if table.name in self._absent:
            return []
        with self._guard(f"read table {table.name}"), self.engine.connect() as con:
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

    def _json(self, raw: str, what: str) -> Any:
        try:
            return json.loads(raw)
        except ValueError as exc:  # the bytes of a row were overwritten: SQLite cannot see it
            raise StoreError(
                f"{self.where} is damaged: {what} is not valid JSON ({exc}). Restore the file "
                "from a copy, or give another --db path"
            ) from exc

    def trajectories(self) -> dict[str, dict[str, Any]]:
        return {
            r["job_key"]: self._json(r["data"], f"the trajectory of {r['job_key']}")
            for r in self._rows(trajectories_t)
        }

    def references(self) -> dict[str, dict[str, Any]]:
        return {
            r["env_id"]: {
                "objective": r["objective"],
                **self._json(r["data"], f"the reference of {r['env_id']}"),
            }
            for r in self._rows(refs_t)
        }

    def action_keys(self) -> set[tuple[str, str, int]]:
        """``(job key, split, episode seed)`` of every episode whose actions are stored."""
        if "actions" in self._absent:
            return set()
        a = actions_t.c
        with self._guard("read the stored actions"), self.engine.connect() as con:
            q = sa.select(a.job_key, a.split, a.episode_seed)
            return {(k, s, int(e)) for k, s, e in con.execute(q)}

    def episode_actions(self, job_key: str) -> dict[tuple[str, int], np.ndarray]:
        """The stored actions of job ``job_key``'s episodes, by ``(split, episode seed)``: a
        float64 array of one row per step. A blob that is not what it says is a StoreError."""
        if "actions" in self._absent:
            return {}
        a = actions_t.c
        with self._guard(f"read the actions of job {job_key}"), self.engine.connect() as con:
            q = sa.select(a.split, a.episode_seed, a.steps, a.width, a.data)
            found = list(con.execute(q.where(a.job_key == job_key)))
        out = {}
        for split, seed, steps, width, data in found:
            try:
                out[(split, int(seed))] = unpack_actions(steps, width, data)
            except ValueError as exc:
                raise StoreError(
                    f"{self.where} is damaged: the actions of {job_key} ({split}, episode seed "
                    f"{seed}): {exc}"
                ) from exc
        return out

    def unverified_jobs(self) -> dict[str, str]:
        """Job key -> why its content is unverified (loaded from a dump file without hash)."""
        return {r["job_key"]: r["reason"] for r in self._rows(unverified_t)}

    def verdicts(self) -> dict[tuple[str, str, int], dict[str, Any]]:
        """The last replay verdict of each checked episode, by ``(job key, split, episode
        seed)``: ``verdict`` (one of :data:`VERDICTS`), ``checked_at`` and the ``detail``
        (``stored`` and ``replayed`` values, ``reason``)."""
        out = {}
        for r in self._rows(verdicts_t):
            key = (r["job_key"], r["split"], int(r["episode_seed"]))
            detail = self._json(r["detail"], f"the verdict of {key}")
            out[key] = {"verdict": r["verdict"], "checked_at": r["checked_at"], **detail}
        return out

    def write_verdicts(self, verdicts: Sequence[Mapping[str, Any]]) -> None:
        """Record replay verdicts (each: ``job_key``, ``split``, ``episode_seed``, ``verdict``
        and the JSON-able ``detail``), replacing earlier ones of the same episodes, in one
        transaction."""
        rows = []
        for v in verdicts:
            if v["verdict"] not in VERDICTS:
                raise ValueError(f"verdict {v['verdict']!r} is not one of {VERDICTS}")
            rows.append(
                {
                    "job_key": v["job_key"],
                    "split": v["split"],
                    "episode_seed": int(v["episode_seed"]),
                    "verdict": v["verdict"],
                    "detail": json.dumps(v.get("detail", {}), allow_nan=True, default=str),
                    "checked_at": v.get("checked_at") or utc_now(),
                }
            )
        if not rows:
            return
        self._writable("record the verdicts")
        t = verdicts_t.c
        with self._guard("record the verdicts"), self._transaction() as con:
            for r in rows:
                con.execute(
                    verdicts_t.delete().where(
                        (t.job_key == r["job_key"])
                        & (t.split == r["split"])
                        & (t.episode_seed == r["episode_seed"])
                    )
                )
            con.execute(verdicts_t.insert(), rows)

    def export(self, path: str | Path) -> Path:
        """Episode rows joined with their job's provenance, as ``.csv`` or ``.json``."""
        path = check_export_path(path)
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
            write_json_atomic(path, rows, indent=1, allow_nan=True)
        else:  # .csv
            with path.open("w", newline="") as fh:
                if rows:
                    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                    w.writeheader()
                    w.writerows(rows)
        return path

    # ---- a store as a folder of files ---------------------------------------------------------
    def dump(self, directory: str | Path, jobs: Iterable[str] | None = None) -> dict[str, int]:
        """Write this store into ``directory`` as files: ``meta.json`` (format, schema, the
        sweep's arguments), ``refs/<env>.json.gz`` (each env's certified-optimum record) and
        ``jobs/<job>.json.gz`` (one per finished job: its row, its episode rows, its learning
        curve, its sample trajectory and each episode's stored actions, with the record's
        content hash); ``jobs``: only those job keys (a sweep dumps each job as it is written),
        else every job. A job loaded from a file without hash is written without one again,
        byte for byte as that file (it is not vouched for by a hash it never had). The replay
        verdicts are not dumped: ``ocp-envs verify`` checks the loaded store again.

        A job's file is written once: dumping again (after a resume has finished more jobs)
        adds the new jobs' files and rewrites ``meta.json`` and the refs whose content changed
        (their planning time grows with each resume), so that the folder can be committed to
        git job by job (a ref file from before hashes whose content is the same is left as it
        is). A folder that holds another sweep, or a job file with other content than this
        store's job of that key, is refused before anything is written. Returns the number of
        job files written and of those already there."""
        directory = Path(directory)
        if directory.exists() and not directory.is_dir():
            raise StoreError(f"dump folder {directory} is a file; give a folder")
        sweep = self.sweep_args()
        old = _dump_meta(directory) if (directory / "meta.json").is_file() else None
        if old is not None and old.get("sweep") != sweep:
            raise StoreError(
                f"{directory} holds a dump of another sweep (stored {old.get('sweep')}, this "
                f"store's {sweep}); dump into another folder"
            )
        keys = sorted(self.done_jobs()) if jobs is None else list(jobs)
        unverified = self.unverified_jobs()  # from files without hash: written as they were
        files = {}
        for key in keys:
            rec = self._job_record(key)
            files[directory / "jobs" / _dump_name(key)] = _gz_json(
                rec if key in unverified else _sealed(rec)
            )
        clash = [p for p, b in files.items() if p.is_file() and p.read_bytes() != b]
        if clash:
            raise StoreError(
                f"{directory} holds {len(clash)} job file(s) with other rows than this store's "
                f"job of that key (first: {clash[0].name}): a dump of another run; dump into "
                "another folder"
            )
        (directory / "jobs").mkdir(parents=True, exist_ok=True)
        (directory / "refs").mkdir(exist_ok=True)
        written = 0
        for path, data in files.items():
            if not path.is_file():
                write_bytes_atomic(path, data)
                written += 1
        for env_id, ref in self.references().items():
            objective = ref.pop("objective")
            rec = {"env_id": env_id, "objective": objective, "data": ref}
            data = _gz_json(_sealed(rec))
            path = directory / "refs" / _dump_name(env_id)
            if not path.is_file() or not _same_ref(path.read_bytes(), data, rec):
                write_bytes_atomic(path, data)
        meta = {"format": DUMP_FORMAT, "schema_version": SCHEMA_VERSION, "sweep": sweep}
        write_json_atomic(directory / "meta.json", meta, indent=1)
        return {"written": written, "kept": len(files) - written}

    def _job_record(self, key: str) -> dict[str, Any]:
        """All that the store holds of job ``key``, as :meth:`write_job` takes it."""
        with self._guard(f"read job {key}"), self.engine.connect() as con:
            job = con.execute(sa.select(jobs_t).where(jobs_t.c.job_key == key)).first()
            if job is None:
                raise StoreError(f"{self.where} holds no finished job {key!r}")
            e, c, t, a = episodes_t.c, curves_t.c, trajectories_t.c, actions_t.c
            episodes = con.execute(
                sa.select(episodes_t)
                .where(e.job_key == key)
                .order_by(e.split, e.train_seed, e.episode_seed)
            )
            actions = {}
            if "actions" not in self._absent:
                q = sa.select(a.split, a.episode_seed, a.steps, a.width, a.data)
                for split, seed, steps, width, data in con.execute(q.where(a.job_key == key)):
                    actions[(split, int(seed))] = _actions_record(steps, width, bytes(data))
            rows = []
            for r in episodes:
                row = {k: v for k, v in r._mapping.items() if k != "id"}
                stored = actions.get((row["split"], int(row["episode_seed"])))
                if stored is not None:
                    row["actions"] = stored
                rows.append(row)
            curve = con.execute(
                sa.select(c.env_steps, c.objective).where(c.job_key == key).order_by(c.env_steps)
            )
            raw = con.execute(sa.select(t.data).where(t.job_key == key)).scalar()
            traj = None if raw is None else self._json(raw, f"the trajectory of {key}")
            return {
                "job": dict(job._mapping),
                "episodes": rows,
                "curve": [[int(s), j] for s, j in curve],
                "trajectory": traj,
            }

    def load(self, directory: str | Path | StoreDump) -> int:
        """Add a folder written by :meth:`dump` (or its :func:`read_dump`) to this store: its
        sweep's arguments (refused when this store holds another sweep), the refs this store
        does not have yet, and each job this store does not have yet, each in one
        transaction as a sweep writes it. A resume then continues the sweep. Returns the
        number of jobs added.

        Every file is read and checked before anything is written (:func:`read_dump`): a
        damaged file, one whose content hash does not match, or a record that the store
        cannot hold is refused, naming the file, and nothing is loaded. The jobs of files
        without hash (written before hashes) are loaded and marked unverified."""
        dump = directory if isinstance(directory, StoreDump) else read_dump(directory)
        sweep = dump.meta.get("sweep")
        mine = self.sweep_args()
        if mine is not None and sweep is not None and mine != sweep:
            raise StoreError(
                f"{self.where} holds a sweep with other arguments than the dump "
                f"{dump.directory} ({mine} against {sweep}); load it into another --db"
            )
        if sweep is not None and mine is None:
            with self._guard("record the sweep's arguments"), self._transaction() as con:
                con.execute(meta_t.delete().where(meta_t.c.key == "sweep"))
                con.execute(meta_t.insert(), [{"key": "sweep", "value": json.dumps(sweep)}])
        have = set(self.references())
        for _, rec in dump.refs:
            if rec["env_id"] not in have:
                self.write_reference(rec["env_id"], rec["objective"], rec["data"])
        added = 0
        for _, rec, unverified in dump.jobs:
            curve = [(int(s), float(j)) for s, j in rec["curve"]]
            added += self.write_job(
                rec["job"], rec["episodes"], curve, rec["trajectory"], unverified=unverified
            )
        return added


@dataclass(frozen=True)
class StoreDump:
    """A store dump's folder as read and checked by :func:`read_dump`."""

    directory: Path
    meta: dict[str, Any]
    refs: tuple[tuple[Path, dict[str, Any]], ...]
    jobs: tuple[tuple[Path, dict[str, Any], str | None], ...]  # path, record, why unverified


def _dump_meta(directory: Path) -> dict[str, Any]:
    path = directory / "meta.json"
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise StoreError(f"{path} cannot be read as a store dump's meta.json ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != DUMP_FORMAT:
        raise StoreError(
            f"{path}: dump format {meta.get('format') if isinstance(meta, dict) else meta!r}"
            f", this ocp-envs reads format {DUMP_FORMAT}"
        )
    if meta.get("schema_version") not in READABLE_SCHEMAS:
        raise StoreError(
            f"{path}: schema version {meta.get('schema_version')}, this ocp-envs reads "
            f"versions {', '.join(map(str, READABLE_SCHEMAS))}"
        )
    return meta


def read_dump(directory: str | Path) -> StoreDump:
    """Read every file of a store dump and check it, writing nothing: each file must be
    gzipped JSON, its content must match its content hash (:data:`HASH_KEY`) where it has
    one, and each record must be one the store can hold (numbers where the columns hold
    numbers, no NaN where a value is required). A file without hash is accepted only in the
    layout from before hashes (no stored actions); its job is returned as unverified.
    Anything else is a :class:`StoreError` that names the file (and the field and value)."""
    directory = Path(directory)
    if not (directory / "meta.json").is_file():
        raise StoreError(f"{directory} is not a store dump (no meta.json in it)")
    meta = _dump_meta(directory)
    refs: list[tuple[Path, dict[str, Any]]] = []
    jobs: list[tuple[Path, dict[str, Any], str | None]] = []
    for table in ("refs", "jobs"):
        for path in sorted((directory / table).glob("*.json.gz")):
            try:
                rec = json.loads(gzip.decompress(path.read_bytes()))
            except (OSError, ValueError, EOFError) as exc:
                raise StoreError(f"{path} is damaged ({exc}); nothing was loaded") from exc
            if not isinstance(rec, dict):
                raise StoreError(f"{path} is not a record of a store dump; nothing was loaded")
            unverified = None
            if HASH_KEY in rec:
                stored, actual = rec.pop(HASH_KEY), content_hash(rec)
                if stored != actual:
                    raise StoreError(
                        f"{path}: the content hash does not match (stored {str(stored)[:16]}..., "
                        f"content {actual[:16]}...): the file was edited or damaged after it "
                        "was written; nothing was loaded. Restore it from where the dump came "
                        "from (its git history, a copy)"
                    )
            elif table == "jobs" and any(
                isinstance(e, Mapping) and "actions" in e for e in rec.get("episodes") or []
            ):
                raise StoreError(
                    f"{path} has no content hash but stores actions, which only files with a "
                    "hash do: it was edited after it was written; nothing was loaded"
                )
            else:
                unverified = (
                    f"loaded from {path.name}, a dump file without content hash (written "
                    "before hashes)"
                )
            try:
                if table == "refs":
                    _check_ref_record(rec)
                else:
                    _check_job_record(rec)
            except ValueError as exc:
                raise StoreError(
                    f"{path} is not a {table[:-1]} record the store can hold: {exc}; nothing "
                    "was loaded"
                ) from exc
            if table == "refs":
                refs.append((path, rec))
            else:
                jobs.append((path, rec, unverified))
    return StoreDump(directory, meta, tuple(refs), tuple(jobs))

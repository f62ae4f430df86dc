"""Resumable storage of envelope solves: SQLite (standard library), one row per solve.

A row is keyed by (vehicle hash, table hash, entry state, objective, solver settings).  Only the
coordinating process of a sweep writes, one transaction per finished solve, in WAL journal mode with
``synchronous=FULL``: a run killed at any instant (SIGKILL included) loses at most the solves in flight
and leaves a consistent database.  Trajectories are kept as compressed npz bytes (no pickle), so any
point can be re-plotted or re-verified later.

Opening checks the file: SQLite's ``quick_check``, the format tag and the schema version.  A damaged or
foreign file is refused with a message that names it.  A row that cannot be read back (a flipped byte
in its trajectory blob, which ``quick_check`` does not see, or foreign metadata) is returned as a
``failed`` Solution whose reason starts with ``UNREADABLE`` and whose ``verification`` holds
``store_error``; a sweep solves such a row again.

Concurrent sweeps on one store share the work through *claims*: before a solve starts, its
coordinator claims the row's key (``claim``); another coordinator skips a key claimed by an owner that
is alive.  An owner is dead when its process is gone (same host) or its heartbeat is older than the
claim timeout (any host); its claims are then taken over.  ``put`` removes the claim of the key it
writes, in the same transaction.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import socket
import sqlite3
import time
from pathlib import Path
from typing import Any, Iterator

from envelope.solution import Solution
from envelope.surface import rounded

log = logging.getLogger(__name__)

#: Start of the reason of a row that could not be read back.
UNREADABLE = "store row unreadable"

FORMAT = "envelope.store"
SCHEMA_VERSION = 1


class StoreError(ValueError):
    """The store file is corrupt, foreign or of another schema version."""


def solve_key(vehicle_hash: str, table_hash: str, v0: float, gamma0_deg: float, h0: float, objective: str,
              settings: dict[str, Any]) -> str:
    """Stable key of one solve (entry state rounded to 1e-9 relative so float noise does not split rows)."""
    doc = {
        "vehicle": vehicle_hash,
        "table": table_hash,
        "v0": rounded(v0),
        "gamma0_deg": rounded(gamma0_deg),
        "h0": rounded(h0),
        "objective": objective,
        "settings": settings,
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS solves (
    key TEXT PRIMARY KEY,
    vehicle TEXT NOT NULL,
    vehicle_hash TEXT NOT NULL,
    table_hash TEXT NOT NULL,
    v0 REAL NOT NULL,
    gamma0_deg REAL NOT NULL,
    h0 REAL NOT NULL,
    objective TEXT NOT NULL,
    status TEXT NOT NULL,
    metadata TEXT NOT NULL,
    arrays BLOB,
    created REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS solves_state ON solves (vehicle_hash, v0, gamma0_deg, h0, objective);
"""

#: Claims of concurrent sweeps (added to schema-1 stores on open; older readers ignore the table).
_CLAIMS = """
CREATE TABLE IF NOT EXISTS claims (
    key TEXT PRIMARY KEY,
    owner TEXT NOT NULL,
    host TEXT NOT NULL,
    pid INTEGER NOT NULL,
    heartbeat REAL NOT NULL
)
"""

#: Columns of a row, in the order ``_solution`` reads them.
_ROW = "key, vehicle, vehicle_hash, table_hash, v0, gamma0_deg, h0, objective, status, metadata, arrays"


def new_owner() -> str:
    """A claim owner for this process: ``host:pid:random`` (two sweeps in one process differ too)."""
    return f"{socket.gethostname()}:{os.getpid()}:{os.urandom(4).hex()}"


def _owner_alive(host: str, pid: int, heartbeat: float, timeout: float) -> bool:
    """An owner lives while its heartbeat is fresh and, on this host, its process exists."""
    if time.time() - heartbeat > timeout:
        return False
    if host != socket.gethostname():
        return True
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # exists under another user (or a pid we cannot test): trust the heartbeat
    return True


class Store:
    """An envelope store file.  ``Store(path)`` creates it if missing and checks it if present."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            self.conn.execute("PRAGMA journal_mode=WAL")
            self.conn.execute("PRAGMA synchronous=FULL")
            self._create_if_empty()
            self._check()
            self._add_claims()
        except sqlite3.DatabaseError as err:
            self.conn.close()
            raise StoreError(f"store '{self.path}' is not a readable envelope store (SQLite said: {err})") from None
        except StoreError:
            self.conn.close()
            raise

    # ------------------------------------------------------------------ file checks
    def _tables(self) -> set[str]:
        return {r[0] for r in self.conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}

    def _create_if_empty(self) -> None:
        """The schema, in one transaction, when the file holds no table (two sweeps may start at once)."""
        if self._tables():
            return  # (a read-only store is read without writing)
        with self._transaction():
            if self._tables():
                return
            for stmt in filter(str.strip, _SCHEMA.split(";")):
                self.conn.execute(stmt)
            self.conn.execute("INSERT OR REPLACE INTO meta VALUES ('format', ?)", (FORMAT,))
            self.conn.execute("INSERT OR REPLACE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            self.conn.execute("INSERT OR REPLACE INTO meta VALUES ('created', ?)", (str(time.time()),))

    def _add_claims(self) -> None:
        """The claims table of a store written before it existed (skipped for a read-only file)."""
        if "claims" in self._tables():
            return
        try:
            with self._transaction():
                self.conn.execute(_CLAIMS)
        except sqlite3.OperationalError as err:
            log.debug("store '%s': no claims table added (%s)", self.path, err)

    def _check(self) -> None:
        result = self.conn.execute("PRAGMA quick_check").fetchone()[0]
        if result != "ok":
            raise StoreError(f"store '{self.path}' is damaged (SQLite quick_check: {result})")
        try:
            meta = dict(self.conn.execute("SELECT key, value FROM meta").fetchall())
        except sqlite3.DatabaseError:
            raise StoreError(f"store '{self.path}' is an SQLite file but not an envelope store (no meta table)") from None
        if meta.get("format") != FORMAT:
            raise StoreError(f"store '{self.path}': format {meta.get('format')!r}, expected '{FORMAT}'")
        if meta.get("schema_version") != str(SCHEMA_VERSION):
            raise StoreError(
                f"store '{self.path}': schema version {meta.get('schema_version')}, this envelope reads {SCHEMA_VERSION}"
            )

    def _transaction(self):
        conn = self.conn

        class _Tx:
            def __enter__(self_inner):
                conn.execute("BEGIN IMMEDIATE")

            def __exit__(self_inner, exc_type, exc, tb):
                conn.execute("ROLLBACK" if exc_type else "COMMIT")
                return False

        return _Tx()

    # ------------------------------------------------------------------ rows
    def put(self, key: str, solution: Solution) -> None:
        """Write one finished solve (replacing an earlier row with the same key) and drop its claim, in
        one transaction."""
        meta = solution.metadata()
        with self._transaction():
            self.conn.execute(
                "INSERT OR REPLACE INTO solves VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
                (key, solution.vehicle, solution.vehicle_hash, solution.table_hash, solution.v0,
                 solution.gamma0_deg, solution.h0, solution.objective, solution.status,
                 json.dumps(meta), sqlite3.Binary(solution.arrays_blob()), time.time()),
            )
            self.conn.execute("DELETE FROM claims WHERE key = ?", (key,))

    def get(self, key: str) -> Solution | None:
        """The row's Solution (a ``failed`` one when it cannot be read back), or None without a row."""
        row = self.conn.execute(f"SELECT {_ROW} FROM solves WHERE key = ?", (key,)).fetchone()
        return None if row is None else self._solution(row)

    def _solution(self, row) -> Solution | None:
        try:
            return Solution.from_parts(json.loads(row[9]), row[10])
        except (ValueError, TypeError, RecursionError) as err:
            return self._unreadable(row, f"{type(err).__name__}: {err}")

    def _unreadable(self, row, error: str) -> Solution | None:
        """A ``failed`` stand-in for a row that cannot be read back: its metadata without the arrays when
        those parse, else its columns; None (logged) when not even the columns make a Solution."""
        reason = f"{UNREADABLE} ({error}); solve it again (a sweep does)"
        lost = dict(status="failed", reason=reason, arrays={}, downrange_deg=None, tf=None, final_mass=None,
                    propellant_used=None, verification={"store_error": error})
        try:
            meta = json.loads(row[9])
            return Solution.from_parts({**meta, **lost}, None)
        except (ValueError, TypeError, RecursionError):
            pass
        try:
            return Solution(vehicle=str(row[1]), vehicle_hash=str(row[2]), table_hash=str(row[3]), v0=float(row[4]),
                            gamma0_deg=float(row[5]), h0=float(row[6]), objective=row[7], **lost)
        except (ValueError, TypeError) as err:
            log.warning("store '%s': row %s skipped, not even its columns are readable (%s)", self.path, row[0], err)
            return None

    def rows(self, keys: list[str]) -> dict[str, tuple[str, float]]:
        """(status, created) of each key that has a row, without reading trajectories."""
        out = {}
        for k in keys:
            row = self.conn.execute("SELECT status, created FROM solves WHERE key = ?", (k,)).fetchone()
            if row is not None:
                out[k] = (str(row[0]), float(row[1]))
        return out

    def status_of(self, keys: list[str]) -> dict[str, str]:
        """The status of each key that has a row."""
        return {k: status for k, (status, _) in self.rows(keys).items()}

    def solutions(self, vehicle_hash: str | None = None) -> Iterator[Solution]:
        """Every readable row (unreadable trajectories as ``failed`` rows; see the module docstring)."""
        sql = f"SELECT {_ROW} FROM solves"
        args: tuple = ()
        if vehicle_hash:
            sql += " WHERE vehicle_hash = ?"
            args = (vehicle_hash,)
        for row in self.conn.execute(sql + " ORDER BY vehicle, vehicle_hash, h0, gamma0_deg, v0, objective",
                                     args).fetchall():
            sol = self._solution(row)
            if sol is not None:
                yield sol

    def index(self, vehicle_hash: str | None = None) -> list[tuple[str, float, float, float, str, str]]:
        """(key, v0, gamma0_deg, h0, objective, status) of every row, without reading trajectories."""
        sql = "SELECT key, v0, gamma0_deg, h0, objective, status FROM solves"
        args: tuple = ()
        if vehicle_hash:
            sql += " WHERE vehicle_hash = ?"
            args = (vehicle_hash,)
        return [tuple(r) for r in self.conn.execute(sql, args).fetchall()]

    def count(self) -> dict[str, int]:
        """Number of rows per status."""
        return dict(self.conn.execute("SELECT status, COUNT(*) FROM solves GROUP BY status").fetchall())

    # ------------------------------------------------------------------ claims (concurrent sweeps)
    def claim(self, key: str, owner: str, timeout: float, replaces: float | None = None) -> bool:
        """Claim ``key`` for ``owner``.  False when a live other owner holds it, or when the key already
        has a row other than the one created at ``replaces`` (solved meanwhile by another sweep)."""
        host, pid = owner.split(":")[:2]
        with self._transaction():
            row = self.conn.execute("SELECT created FROM solves WHERE key = ?", (key,)).fetchone()
            if row is not None and row[0] != replaces:
                return False
            row = self.conn.execute("SELECT owner, host, pid, heartbeat FROM claims WHERE key = ?", (key,)).fetchone()
            if row is not None and row[0] != owner and _owner_alive(row[1], row[2], row[3], timeout):
                return False
            self.conn.execute("INSERT OR REPLACE INTO claims VALUES (?,?,?,?,?)", (key, owner, host, int(pid), time.time()))
        return True

    def heartbeat(self, owner: str) -> None:
        """Keep ``owner``'s claims alive."""
        with self._transaction():
            self.conn.execute("UPDATE claims SET heartbeat = ? WHERE owner = ?", (time.time(), owner))

    def release(self, owner: str) -> None:
        """Drop every claim of ``owner`` (a sweep that ends, normally or not)."""
        with self._transaction():
            self.conn.execute("DELETE FROM claims WHERE owner = ?", (owner,))

    def close(self) -> None:
        """Close the database connection (the file stays)."""
        self.conn.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

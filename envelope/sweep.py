"""Envelope sweeps: many downrange solves, local processes or a Dask cluster, resumable.

``generate(vehicle, v0=[...], gamma0_deg=[...], h0=..., objectives=("min", "max"), store=path,
workers=N, executor="local" | "tcp://scheduler:8786" | dask Client)``.

Solve order favours continuation.  The grid is cut into *chains*: for one (h0, gamma0, objective) the
entry speeds in increasing order.  The first solve of a chain starts from the nearest converged
neighbour already in the store, if any (else from the solver's own simulated-descent guess); each later
solve warm-starts from the previous converged solution of its chain.  Chains run in parallel, one solve
per task and at most as many in flight as the executor has workers: the coordinating process submits
the next solve of a chain when the previous one returns, writes every finished solve to the store in
its own transaction before anything else, and shows progress.  A sweep started again with the same
store skips finished solves (and, with ``retry_failed=True``, solves again those that failed); a row
that cannot be read back is always solved again.

With ``refine=...`` the solved grid is then bisected where neighbouring edges differ
(``envelope.bisection``): each round's new entry states are solved as one-solve chains, each starting
from its nearest converged neighbour in the store (an end of the edge it halves), and stored one by
one like the grid, so an interrupted bisection resumes and a finished one run again adds nothing.

Two sweeps on one store share the work: each claims a row before solving it (``envelope.store``) and
skips rows another live sweep holds, then waits for them; the rows of a sweep that died are taken over.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from envelope import entry_limits
from envelope.bisection import Bisection, bisections
from envelope.executors import SweepError, make_executor
from envelope.improve import Improvement, improve as improve_cases
from envelope.outputs import path_under, safe_name
from envelope.progress import Progress
from envelope.solution import Solution
from envelope.store import Store, new_owner, solve_key
from envelope.surface import Point, point_of

__all__ = ["generate", "SweepError", "vehicle_reference", "load_reference", "Task"]

log = logging.getLogger(__name__)

#: How often the coordinator looks at its solves, the claims of others and the Dask cluster [s].
POLL_S = 1.0
#: How often a sweep refreshes the heartbeat of its claims [s] (a third of the shortest sensible timeout).
HEARTBEAT_S = 5.0
#: A solve whose worker process died this many times is stored as failed.
MAX_LOST = 3


@dataclass(frozen=True)
class Task:
    vehicle: str  # name or path: workers load it themselves
    v0: float
    gamma0_deg: float
    h0: float
    objective: str
    key: str


#: Prefix of a vehicle reference that carries the validated vehicle itself (JSON), not a name or path.
_JSON_REF = "json:"


def vehicle_reference(vehicle, v) -> str:
    """What workers receive to rebuild the vehicle: the name or path the user gave, or, for a Vehicle
    object, its validated JSON (a modified copy of a built-in keeps the built-in's name; sending the
    name would solve the original vehicle)."""
    if isinstance(vehicle, (str, Path)):
        return str(vehicle)
    return _JSON_REF + v.model_dump_json()


def load_reference(ref: str):
    """The vehicle of a ``vehicle_reference`` (in a worker)."""
    import aerokit
    from aerokit.vehicle import Vehicle

    if ref.startswith(_JSON_REF):
        return Vehicle.model_validate_json(ref[len(_JSON_REF):])
    return aerokit.load_vehicle(ref)


def _run_task(task: Task, guess: dict | None, settings: dict, solver: Callable | None) -> Solution:
    """Executed in a worker: solve one entry state (the worker caches the built NLP per vehicle)."""
    if solver is None:
        from envelope.downrange import solve_downrange as solver

    return solver(load_reference(task.vehicle), task.v0, task.gamma0_deg, task.h0, task.objective,
                  guess=guess, settings=settings)


def solver_id(solver: Callable | None) -> str | None:
    """What names a non-default solver in the store key (module and qualified name, partial arguments)."""
    if solver is None:
        return None
    if isinstance(solver, partial):
        return f"{solver_id(solver.func)}{solver.args!r}{sorted(solver.keywords.items())!r}"
    return f"{getattr(solver, '__module__', '?')}.{getattr(solver, '__qualname__', repr(solver))}"


def _guess_from(sol: Solution | None) -> dict | None:
    if sol is None or not sol.converged or not sol.arrays:
        return None
    return {k: np.asarray(v) for k, v in sol.arrays.items()}


class _Heartbeat(threading.Thread):
    """Keeps this sweep's claims alive from a thread with its own connection (solves hold the main one)."""

    def __init__(self, path: Path, owner: str):
        super().__init__(daemon=True, name="envelope-claims")
        self.path, self.owner, self.stop = path, owner, threading.Event()

    def run(self) -> None:
        with Store(self.path) as db:
            while not self.stop.wait(HEARTBEAT_S):
                db.heartbeat(self.owner)


class _Sweep:
    """The coordinator of one sweep: dispatch chains, write finished solves, share with other sweeps."""

    def __init__(self, db: Store, chains: list[list[Task]], redo: set[str], ex, solver, settings: dict,
                 claim_timeout: float, failed: Callable[[Task, str], Solution], vehicle_hash: str):
        self.db, self.chains, self.ex, self.solver, self.settings = db, chains, ex, solver, settings
        self.vehicle_hash = vehicle_hash
        self.owner, self.claim_timeout, self.failed = new_owner(), claim_timeout, failed
        keys = [t.key for c in chains for t in c]
        self.redo = redo
        self.before = {k: created for k, (_, created) in db.rows(keys).items() if k in redo}
        self.cursor = [0] * len(chains)
        self.last: list[Solution | None] = [None] * len(chains)
        self.pending: dict[Any, tuple[int, int]] = {}
        self.lost_count: dict[str, int] = {}
        self.solved_now = 0
        self.on_finished: list[Callable[[Solution | None, str], None]] = []
        self.on_close: list[Callable[[], None]] = []

    # ------------------------------------------------------------------ what is left
    def _stored(self, key: str) -> bool:
        """Has ``key`` a row that needs no solve (not one this sweep set out to replace)?"""
        row = self.db.rows([key]).get(key)
        return row is not None and (key not in self.redo or row[1] != self.before.get(key))

    def _next_task(self, ci: int) -> Task | None:
        """The next solve of chain ``ci``, stepping over rows already stored (their converged solutions
        become the chain's warm start)."""
        chain = self.chains[ci]
        while self.cursor[ci] < len(chain):
            task = chain[self.cursor[ci]]
            if not self._stored(task.key):
                return task
            if task.key in self.redo:  # solved during this sweep by another one
                self.redo.discard(task.key)
                self._report(None, "solved by another sweep")
            done = self.db.get(task.key)
            if done is not None and done.converged:
                self.last[ci] = done
            self.cursor[ci] += 1
        return None

    def _neighbour(self, task: Task) -> Solution | None:
        best, dist = None, math.inf
        for key, s0, g0, hh, obj, st in self.db.index(self.vehicle_hash):
            if obj != task.objective or st != "converged":
                continue
            d = abs(math.log(s0 / task.v0)) + abs(g0 - task.gamma0_deg) / 30.0 + abs(hh - task.h0) / 2e4
            if d < dist:
                best, dist = key, d
        return None if best is None else self.db.get(best)

    # ------------------------------------------------------------------ the loop
    def _dispatch(self) -> bool:
        """Fill the free slots; True while some chain still has work (here or claimed elsewhere)."""
        busy = {ci for ci, _ in self.pending.values()}
        capacity = self.ex.capacity()
        open_chains = False
        for ci in range(len(self.chains)):
            if ci in busy:
                open_chains = True
                continue
            task = self._next_task(ci)
            if task is None:
                continue
            open_chains = True
            if len(self.pending) >= capacity or not self.db.claim(task.key, self.owner, self.claim_timeout,
                                                                  self.before.get(task.key)):
                continue  # no free slot, or another live sweep solves it: look again later
            seed = self.last[ci] or self._neighbour(task)
            fut = self.ex.submit(_run_task, task, _guess_from(seed), self.settings, self.solver)
            self.pending[fut] = (ci, self.cursor[ci])
        return open_chains

    def _finish(self, fut) -> None:
        ci, ti = self.pending.pop(fut)
        task = self.chains[ci][ti]
        try:
            sol = fut.result()
        except Exception as err:  # a crash inside one solve is that solve's failure
            if self.ex.lost(err):
                n = self.lost_count[task.key] = self.lost_count.get(task.key, 0) + 1
                if n < MAX_LOST:
                    log.warning("lost the solve v0 %g gamma0 %g %s (%s): solving it again", task.v0,
                                task.gamma0_deg, task.objective, type(err).__name__)
                    return  # the chain is free again: the next dispatch resubmits it
                sol = self.failed(task, f"the worker process died {n} times while solving this case "
                                        f"({type(err).__name__}: crashed or out of memory)")
            else:
                sol = self.failed(task, f"solver raised {type(err).__name__}: {err}")
        self.db.put(task.key, sol)
        self.solved_now += 1
        self.redo.discard(task.key)
        if sol.converged:
            self.last[ci] = sol
        self.cursor[ci] = ti + 1
        self._report(sol, sol.status)

    def _report(self, sol: Solution | None, status: str) -> None:
        for fn in self.on_finished:
            fn(sol, status)

    def run(self) -> None:
        beat = _Heartbeat(self.db.path, self.owner)
        beat.start()
        try:
            while self._dispatch() or self.pending:
                if self.pending:
                    for fut in self.ex.wait_any(list(self.pending), timeout=POLL_S):
                        self._finish(fut)
                else:  # every open row is claimed by another live sweep: wait for it
                    time.sleep(POLL_S)
                self.ex.check()
        finally:
            beat.stop.set()
            self.db.release(self.owner)
            for fn in self.on_close:
                fn()


def _grids(v0, gamma0_deg, h0, objectives, workers, timeouts: dict) -> tuple:
    """Every sweep input checked up front (``envelope.entry_limits``), one line per refusal."""
    grids = (entry_limits.V0.grid(v0), entry_limits.GAMMA0_DEG.grid(gamma0_deg), entry_limits.H0.grid(h0),
             entry_limits.check_objectives(objectives))
    entry_limits.check_workers(workers)
    for name, value in timeouts.items():
        entry_limits.check_seconds(name, value)
    return grids


def generate(
    vehicle,
    v0: float | Sequence[float],
    gamma0_deg: float | Sequence[float],
    h0: float | Sequence[float] = 80e3,
    objectives: Sequence[str] = ("min", "max"),
    store: str | Path | None = None,
    workers: int | None = None,
    executor: Any = "local",
    retry_failed: bool = False,
    settings: dict | None = None,
    out_dir: str | Path | None = None,
    progress: bool | Any = True,
    on_solution: Callable[[Solution], None] | None = None,
    *,
    solver: Callable[..., Solution] | None = None,
    refine: bool | dict | Bisection | None = None,
    improve: bool | dict | Improvement | None = None,
    connect_timeout: float = 10.0, worker_timeout: float = 60.0, claim_timeout: float = 600.0,
):
    """Sweep entry states; return an :class:`envelope.region.Envelope`.

    ``vehicle``: built-in name, TOML path or Vehicle (workers receive the name or path, or the Vehicle's
    validated JSON: ``vehicle_reference``).
    ``v0``, ``gamma0_deg``, ``h0``, ``objectives``: the grid (``envelope.entry_limits``: non-empty, in range);
    each of v0, gamma0_deg and h0 one value or a list (a list of h0: the 3-D envelope).
    ``store``: SQLite file (default: ``<vehicle>-envelope.sqlite`` in ``out_dir`` or the working folder).
    ``workers``: local processes (default: all cores; 1 solves in this process); ignored for Dask.
    ``out_dir``: when given, the envelope figures and report are written there.
    ``progress``: True (stderr), False, or a stream: a bar on a terminal, plain lines elsewhere.
    ``solver``: the function solving one entry state, called like ``envelope.solve_downrange(vehicle,
    v0, gamma0_deg, h0, objective, guess=..., settings=...)`` (default: that one); a module-level
    function, so workers can import it; it is part of the store key.
    ``refine``: after the grid is solved, bisect where neighbouring edges differ (``envelope.bisection``):
    None / False (default: no bisection), True (default tolerances), a dict of ``Bisection`` settings
    (``rel_tol``, ``abs_tol_km``, ``max_levels``) or a ``Bisection``.  The new states are solved like the
    grid (continuation from the nearest solved neighbour, stored one by one, resumable).
    ``improve``: then re-solve cases from their neighbours to a fixed point (``envelope.improve``): True,
    False, a dict (``rtol``, ``max_passes``) or an ``Improvement``; None: on unless ``solver`` is given.
    ``connect_timeout``: seconds to reach a Dask scheduler; ``worker_timeout``: seconds a Dask cluster
    may have no worker before the sweep fails; ``claim_timeout``: seconds without heartbeat after which
    another sweep's claim on a row is taken over (on this host, a dead process's claims at once).
    Raises ``ValueError`` for bad input, ``SweepError`` when the sweep cannot go on.
    """
    import aerokit
    from envelope.downrange import solver_settings, table_hash_for
    from envelope.region import Envelope

    v0s, gammas, h0s, objectives = _grids(v0, gamma0_deg, h0, objectives, workers, dict(
        connect_timeout=connect_timeout, worker_timeout=worker_timeout, claim_timeout=claim_timeout))
    tol, better = Bisection.of(refine), Improvement.of(solver is None if improve is None else improve)
    v = aerokit.load_vehicle(vehicle)
    vehicle_ref = vehicle_reference(vehicle, v)
    settings = solver_settings(v, **(settings or {}))
    t_hash = table_hash_for(v, settings)
    key_settings = settings if solver is None else {**settings, "solver": solver_id(solver)}
    store_path = Path(store) if store is not None else path_under(out_dir or ".", f"{safe_name(v.name)}-envelope.sqlite")

    def task(p: Point, o: str) -> Task:
        return Task(vehicle_ref, p[0], p[1], p[2], o, solve_key(v.hash, t_hash, *p, o, key_settings))

    points, chains = _chains(task, v0s, gammas, h0s, objectives)
    t_start = time.perf_counter()
    ex = make_executor(executor, workers, connect_timeout, worker_timeout)
    try:
        with Store(store_path) as db:
            run = _Run(db, ex, solver, settings, claim_timeout, partial(_failed, v, t_hash, settings), v.hash,
                       retry_failed, progress, on_solution)
            run.solve(chains, v.name)
            record = _after_grid(run, task, points, dict(v0=v0s, gamma0_deg=gammas, h0=h0s), objectives, tol, better,
                                 v.name)
            sols = [s for s in (run.get(task(p, o).key) for p in points for o in objectives) if s is not None]
    finally:
        ex.close()
    env = Envelope(vehicle=v.name, solutions=sols, store=store_path, wall_seconds=time.perf_counter() - t_start,
                   workers=(workers or os.cpu_count() or 1) if executor in (None, "local") else None,
                   solved_now=run.solved_now, refinement=record)
    if out_dir is not None:
        env.write_outputs(Path(out_dir))
    return env


@dataclass
class _Run:
    """What every solve of one ``generate`` call shares: store, executor, solver, display, counts."""

    db: Store
    ex: Any
    solver: Callable | None
    settings: dict
    claim_timeout: float
    failed: Callable[[Task, str], Solution]
    vehicle_hash: str
    retry_failed: bool
    progress: bool | Any
    on_solution: Callable[[Solution], None] | None
    solved_now: int = 0

    def __post_init__(self) -> None:
        self.cache: dict[str, Solution | None] = {}

    def solve(self, chains: list[list[Task]], label: str) -> None:
        """Solve the chains' rows not yet in the store (resumable, shared with other sweeps)."""
        keys = [t.key for c in chains for t in c]
        redo = _to_solve(self.db, keys, self.retry_failed)
        log.info("store %s: %d of %d solves already stored, %d to solve (%s)", self.db.path,
                 len(keys) - len(redo), len(keys), len(redo), label)
        for k in redo:
            self.cache.pop(k, None)
        sweep = _Sweep(self.db, chains, redo, self.ex, self.solver, self.settings, self.claim_timeout, self.failed,
                       self.vehicle_hash)
        _watch(sweep, self.progress, label, len(keys), self.on_solution)
        sweep.run()
        self.solved_now += sweep.solved_now

    def get(self, key: str) -> Solution | None:
        """The stored Solution of ``key`` (read once)."""
        if key not in self.cache:
            self.cache[key] = self.db.get(key)
        return self.cache[key]


def _chains(task, v0s, gammas, h0s, objectives) -> tuple[list[Point], list[list[Task]]]:
    """The grid's points and its chains (per h0, gamma0 (descending) and objective, increasing v0)."""
    points = [point_of(s, g, h) for h in h0s for g in sorted(gammas, reverse=True) for s in v0s]
    return points, [[task(p, o) for p in points[i:i + len(v0s)]] for i in range(0, len(points), len(v0s))
                    for o in objectives]


def _after_grid(run: _Run, task: Callable[[Point, str], Task], points: list[Point], base: dict,
                objectives: Sequence[str], tol: Bisection | None, better: Improvement | None, label: str) -> dict | None:
    """The bisection (``points`` extended in place; its record returned) and then the improvement pass."""
    record = None if tol is None else _bisect(run, task, points, base, objectives, tol, label)
    if better is not None:
        keys = {(*p, o): task(p, o).key for p in points for o in objectives}
        ref = task(points[0], objectives[0]).vehicle
        improve_cases(_Improver(run, lambda c, key: Task(ref, *c, key)), keys, better, label)
    return record


class _Improver:
    """What ``envelope.improve`` needs of a sweep: the stored rows, and re-solves on its executor (the
    default solver with an empty portfolio and no fallback meshes: the neighbour's trajectory is the one
    start)."""

    def __init__(self, run: _Run, task_of: Callable[[tuple, str], Task]):
        self.run, self.task_of = run, task_of
        self.settings = {**run.settings, "portfolio": [], "mesh_fallbacks": []}

    def get(self, key: str) -> Solution | None:
        return self.run.get(key)

    def put(self, key: str, sol: Solution) -> None:
        self.run.db.put(key, sol)
        self.run.cache[key] = sol

    def capacity(self) -> int:
        return self.run.ex.capacity()

    def submit(self, case: tuple, key: str, neighbour: Solution):
        return self.run.ex.submit(_run_task, self.task_of(case, key), _guess_from(neighbour), self.settings,
                                  self.run.solver)

    def wait(self, futures: list) -> set:
        done = self.run.ex.wait_any(futures, timeout=POLL_S)
        self.run.ex.check()
        return done


#: A bisection that still adds states after this many rounds is stopped (each round adds at least one
#: node of a finite dyadic grid, so this is a guard, not a limit met in practice).
MAX_ROUNDS = 64


def _failed(v, table_hash: str, settings: dict, task: Task, reason: str) -> Solution:
    """The ``failed`` Solution of a task whose solve raised or whose worker kept dying."""
    return Solution(vehicle=v.name, v0=task.v0, gamma0_deg=task.gamma0_deg, h0=task.h0, objective=task.objective,
                    status="failed", reason=reason, vehicle_hash=v.hash, table_hash=table_hash, settings=settings)


def _bisect(run: _Run, task: Callable[[Point, str], Task], points: list[Point], base: dict, objectives: Sequence[str],
            tol: Bisection, label: str) -> dict:
    """Rounds of ``envelope.bisection`` on the solved ``points`` (extended in place); what they did
    (``Envelope.refinement``: settings, per round the edges compared, differing, at the level limit and
    the states added; the grid's and the final number of states)."""
    rounds, n_base = [], len(points)
    for n in range(1, MAX_ROUNDS + 1):
        solved = {p: {o: run.get(task(p, o).key) for o in objectives} for p in points}
        r = bisections(solved, base, objectives, tol)
        rounds.append(r.summary())
        if not r.new:
            break
        run.solve([[task(p, o)] for p in r.new for o in objectives], f"{label} bisection {n}")
        points += r.new
    else:
        log.warning("bisection stopped after %d rounds with states still to add", MAX_ROUNDS)
    return {"settings": tol.as_dict(), "rounds": rounds, "base_points": n_base, "points": len(points)}


def _to_solve(db: Store, keys: list[str], retry_failed: bool) -> set[str]:
    """Keys without a row, with a row that cannot be read back, or (``retry_failed``) with a failed one."""
    rows = db.rows(keys)
    redo = {k for k in keys if k not in rows or (retry_failed and rows[k][0] == "failed")}
    for k in set(rows) - redo:
        sol = db.get(k)
        if sol is None or "store_error" in sol.verification:
            log.warning("store %s: row %s cannot be read back; it is solved again", db.path, k[:12])
            redo.add(k)
    return redo


def _watch(sweep: _Sweep, progress, label: str, total: int, on_solution) -> None:
    """Attach the progress display and the user's callback to ``sweep`` (the display closes with it)."""
    if progress:
        bar = Progress(total, label=label, stream=None if progress is True else progress)
        for _ in range(total - len(sweep.redo)):
            bar.update("stored before")
        sweep.on_finished.append(lambda sol, status: bar.update(status, "" if sol is None else _last(sol)))
        sweep.on_close.append(bar.close)
    if on_solution is not None:
        sweep.on_finished.append(lambda sol, status: sol is not None and on_solution(sol))


def _last(sol: Solution) -> str:
    return f"{sol.v0:g} m/s {sol.gamma0_deg:g} deg {sol.objective}: {sol.status}"

"""Envelope sweeps: many downrange solves, local processes or a Dask cluster, resumable.

``generate(vehicle, v0=[...], gamma0_deg=[...], h0=..., objectives=("min", "max"), store=path,
workers=N, executor="local" | "tcp://scheduler:8786" | dask Client)``.

Solve order favours continuation.  The grid is cut into *chains*: for one (h0, gamma0, objective) the
entry speeds in increasing order.  The first solve of a chain starts from the nearest converged
neighbour already in the store, if any (else from the solver's own simulated-descent guess); each later
solve warm-starts from the previous converged solution of its chain.  Chains run in parallel, one solve
per task: the coordinating process submits the next solve of a chain when the previous one returns,
writes every finished solve to the store in its own transaction, and shows progress.  A sweep started
again with the same store skips finished solves (and, with ``retry_failed=True``, solves again those
that failed).
"""

from __future__ import annotations

import math
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from envelope.solution import Solution
from envelope.store import Store, solve_key


@dataclass(frozen=True)
class Task:
    vehicle: str  # name or path: workers load it themselves
    v0: float
    gamma0_deg: float
    h0: float
    objective: str
    key: str


def _as_list(x: float | Sequence[float]) -> list[float]:
    if np.ndim(x) == 0:
        return [float(x)]
    return [float(v) for v in x]


def _validate(name: str, values: list[float], lo: float, hi: float, unit: str) -> None:
    for v in values:
        if not math.isfinite(v) or v < lo or v > hi:
            raise ValueError(f"{name} = {v:g} {unit} is outside the allowed range [{lo:g}, {hi:g}] {unit}")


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


def _run_task(task: Task, guess: dict | None, settings: dict) -> Solution:
    """Executed in a worker: solve one entry state (the worker caches the built NLP per vehicle)."""
    from envelope.downrange import solve_downrange

    return solve_downrange(load_reference(task.vehicle), task.v0, task.gamma0_deg, task.h0, task.objective,
                           guess=guess, settings=settings)


def _guess_from(sol: Solution | None) -> dict | None:
    if sol is None or not sol.converged or not sol.arrays:
        return None
    return {k: np.asarray(v) for k, v in sol.arrays.items()}


class _Progress:
    def __init__(self, total: int, stream=None):
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.stream = stream if stream is not None else sys.stderr
        self.counts: dict[str, int] = {}

    def update(self, sol: Solution | None, skipped: bool = False) -> None:
        self.done += 1
        status = "skipped" if skipped else sol.status
        self.counts[status] = self.counts.get(status, 0) + 1
        el = time.perf_counter() - self.t0
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        counts = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        last = "" if skipped or sol is None else (
            f" | last: v0 {sol.v0:g} gamma0 {sol.gamma0_deg:g} {sol.objective} -> {sol.status}")
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} {el:6.1f}s {counts}{last}   ")
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


class _LocalExecutor:
    def __init__(self, workers: int):
        self.workers = workers
        self.pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None

    def submit(self, fn, *args) -> Future:
        if self.pool is None:
            fut: Future = Future()
            try:
                fut.set_result(fn(*args))
            except BaseException as err:  # noqa: BLE001 - reported per task
                fut.set_exception(err)
            return fut
        return self.pool.submit(fn, *args)

    def wait_any(self, futures: Iterable[Future]):
        done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
        return done

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


class _DaskExecutor:
    def __init__(self, executor: Any):
        from dask.distributed import Client  # optional extra: pip install aerokit[dask]

        self.own = not isinstance(executor, Client)
        self.client = Client(executor) if self.own else executor

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait_any(self, futures):
        from dask.distributed import wait as dwait

        done, _ = dwait(list(futures), return_when="FIRST_COMPLETED")
        return done

    def close(self) -> None:
        if self.own:
            self.client.close()


def _make_executor(executor: Any, workers: int | None):
    if executor in (None, "local"):
        return _LocalExecutor(workers or os.cpu_count() or 1)
    return _DaskExecutor(executor)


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
):
    """Sweep entry states; return an :class:`envelope.envelope.Envelope`.

    ``vehicle``: built-in name, TOML path or Vehicle (workers receive the name or path, or the Vehicle's
    validated JSON: ``vehicle_reference``).
    ``store``: SQLite file (default: a temporary file beside ``out_dir`` or in the working folder).
    ``workers``: local processes (default: all cores); ignored for Dask.
    ``out_dir``: when given, the envelope figures and report are written there.
    """
    import aerokit
    from envelope.downrange import solver_settings, table_hash_for
    from envelope.envelope import Envelope

    v = aerokit.load_vehicle(vehicle)
    vehicle_ref = vehicle_reference(vehicle, v)
    v0s, gammas, h0s = _as_list(v0), _as_list(gamma0_deg), _as_list(h0)
    _validate("v0", v0s, 1.0, 7900.0, "m/s")
    _validate("gamma0_deg", gammas, -90.0, 90.0, "deg")
    _validate("h0", h0s, 1e3, 150e3, "m")
    for o in objectives:
        if o not in ("min", "max"):
            raise ValueError(f"objectives: {o!r} is not 'min' or 'max'")
    settings = solver_settings(v, **(settings or {}))
    t_hash = table_hash_for(v, settings)
    store_path = Path(store) if store is not None else Path(out_dir or ".") / f"{v.name}-envelope.sqlite"
    db = Store(store_path)

    chains: list[list[Task]] = []
    for h in sorted(h0s):
        for g in sorted(gammas, reverse=True):
            for o in objectives:
                chain = [Task(vehicle_ref, s, g, h, o, solve_key(v.hash, t_hash, s, g, h, o, settings))
                         for s in sorted(v0s)]
                chains.append(chain)
    all_keys = [t.key for c in chains for t in c]
    status = db.status_of(all_keys)
    todo = {t.key for c in chains for t in c
            if t.key not in status or (retry_failed and status[t.key] == "failed")}

    bar = None
    if progress:
        bar = _Progress(len(all_keys), stream=None if progress is True else progress)
        for k in all_keys:
            if k not in todo:
                bar.update(None, skipped=True)
    ex = _make_executor(executor, workers)
    t_start = time.perf_counter()
    try:
        pending: dict[Any, tuple[int, int]] = {}
        cursor = [0] * len(chains)
        last: list[Solution | None] = [None] * len(chains)

        def neighbour(task: Task) -> Solution | None:
            best, dist = None, math.inf
            for key, s0, g0, hh, obj, st in db.index(v.hash):
                if obj != task.objective or st != "converged":
                    continue
                d = abs(math.log(s0 / task.v0)) + abs(g0 - task.gamma0_deg) / 30.0 + abs(hh - task.h0) / 2e4
                if d < dist:
                    best, dist = key, d
            return None if best is None else db.get(best)

        def advance(ci: int) -> None:
            chain = chains[ci]
            while cursor[ci] < len(chain) and chain[cursor[ci]].key not in todo:
                done_sol = db.get(chain[cursor[ci]].key)
                if done_sol is not None and done_sol.converged:
                    last[ci] = done_sol
                cursor[ci] += 1
            if cursor[ci] >= len(chain):
                return
            task = chain[cursor[ci]]
            seed = last[ci] or neighbour(task)
            fut = ex.submit(_run_task, task, _guess_from(seed), settings)
            pending[fut] = (ci, cursor[ci])

        for ci in range(len(chains)):
            advance(ci)
        while pending:
            for fut in ex.wait_any(list(pending)):
                ci, ti = pending.pop(fut)
                task = chains[ci][ti]
                try:
                    sol = fut.result()
                except Exception as err:  # a crash inside one solve is that solve's failure
                    sol = Solution(vehicle=v.name, v0=task.v0, gamma0_deg=task.gamma0_deg, h0=task.h0,
                                   objective=task.objective, status="failed",
                                   reason=f"solver raised {type(err).__name__}: {err}", vehicle_hash=v.hash,
                                   table_hash=t_hash, settings=settings)
                db.put(task.key, sol)
                if on_solution is not None:
                    on_solution(sol)
                if bar:
                    bar.update(sol)
                if sol.converged:
                    last[ci] = sol
                cursor[ci] = ti + 1
                advance(ci)
    finally:
        ex.close()
        if bar:
            bar.close()
    wall = time.perf_counter() - t_start
    sols = [s for s in (db.get(k) for k in all_keys) if s is not None]
    db.close()
    env = Envelope(vehicle=v.name, solutions=sols, store=store_path, wall_seconds=wall,
                   workers=(workers or os.cpu_count() or 1) if executor in (None, "local") else None,
                   solved_now=len(todo))
    if out_dir is not None:
        env.write_outputs(Path(out_dir))
    return env

"""Envelope sweeps end to end: both vehicles on small grids, resume after SIGKILL, the Dask executor,
and the landable region at known points (issue 7)."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from envelope.store import Store
from envelope.sweep import generate

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def booster_envelope(tmp_path_factory):
    """Minimum-downrange booster sweep over two entry speeds (the max-downrange booster cases are slower
    and are exercised by tests/test_downrange.py and benchmarks/bench_downrange.py)."""
    out = tmp_path_factory.mktemp("booster")
    return generate("ariane-lfbb", v0=[100.0, 1000.0], gamma0_deg=[-30.0], h0=80e3, objectives=("min",),
                    store=out / "s.sqlite", workers=1, out_dir=out / "report", progress=False)


def test_booster_small_grid_converges_and_verifies(booster_envelope):
    env = booster_envelope
    assert len(env.solutions) == 2
    for s in env.solutions:
        assert s.status == "converged", s.reason
        assert s.verified, s.verification
        assert s.downrange_km is not None and s.tf > 0
    # the faster entry cannot be brought down closer to the pad than the slower one
    assert env.lookup(1000.0, -30.0, 80e3, "min").downrange_km > env.lookup(100.0, -30.0, 80e3, "min").downrange_km


def test_rerun_with_the_same_store_solves_nothing(booster_envelope):
    ran = []
    env = generate("ariane-lfbb", v0=[100.0, 1000.0], gamma0_deg=[-30.0], h0=80e3, objectives=("min",),
                   store=booster_envelope.store, workers=1, progress=False, on_solution=ran.append)
    assert ran == [] and len(env.solutions) == 2


def test_report_and_figures_are_written(booster_envelope, tmp_path):
    files = booster_envelope.write_outputs(tmp_path)
    names = {f.name for f in files}
    assert "report.md" in names and "envelope.csv" in names
    assert any(n.startswith("envelope_h80km") for n in names) and any(n.startswith("footprint") for n in names)
    assert any(n.startswith("trajectory_") for n in names)
    assert "Verification" in (tmp_path / "report.md").read_text()


def test_glider_small_grid(tmp_path):
    env = generate("shuttle", v0=[1000.0], gamma0_deg=[-30.0], objectives=("max",), store=tmp_path / "g.sqlite",
                   workers=1, progress=False)
    (s,) = env.solutions
    assert s.status == "converged", s.reason
    assert s.verified, s.verification
    assert s.downrange_km > 0


def test_thesis_vehicle_is_reported_infeasible_not_solved(tmp_path):
    env = generate("ariane-lfbb-thesis", v0=[100.0], gamma0_deg=[-30.0], store=tmp_path / "t.sqlite",
                   workers=1, progress=False)
    assert {s.status for s in env.solutions} == {"infeasible"}
    assert all("thrust" in s.reason.lower() for s in env.solutions)


def test_resume_after_sigkill_loses_only_solves_in_flight(tmp_path):
    store = tmp_path / "kill.sqlite"
    cmd = [sys.executable, "-m", "envelope.cli", "run", "ariane-lfbb", "--v0", "100,1000",
           "--gamma0=-30", "--objectives", "min", "--store", str(store), "--workers", "1"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.time() + 600
    done = 0
    try:
        while time.time() < deadline and proc.poll() is None:
            time.sleep(0.5)
            if store.exists():
                try:
                    with sqlite3.connect(store, timeout=1) as conn:
                        done = conn.execute("SELECT COUNT(*) FROM solves").fetchone()[0]
                except sqlite3.Error:
                    continue
                if done >= 1:
                    break
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert done >= 1, "the sweep wrote nothing before the deadline"
    with Store(store) as db:  # opens and checks the file: not corrupted
        before = db.count()
    n_before = sum(before.values())
    assert n_before == 1  # killed during the second solve: the first is safely stored
    ran = []
    env = generate("ariane-lfbb", v0=[100.0, 1000.0], gamma0_deg=[-30.0], objectives=("min",),
                   store=store, workers=1, progress=False, on_solution=ran.append)
    assert len(ran) == 2 - n_before  # finished solves were skipped, nothing was lost
    assert len(env.solutions) == 2


def test_dask_executor_gives_the_local_results(booster_envelope, tmp_path):
    from dask import distributed  # the dask extra, installed by `make test`

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            env = generate("ariane-lfbb", v0=[100.0], gamma0_deg=[-30.0], objectives=("min",),
                           store=tmp_path / "d.sqlite", executor=client, progress=False)
    for s in env.solutions:
        local = booster_envelope.lookup(s.v0, s.gamma0_deg, s.h0, s.objective)
        assert s.status == local.status == "converged"
        assert s.downrange_km == pytest.approx(local.downrange_km, rel=1e-6)


def test_workers_receive_a_modified_vehicle_itself_not_its_name():
    """Regression: a Vehicle object used to reach the workers as its name, so a modified copy of a
    built-in (same name) was silently solved as the built-in.  Now the workers rebuild it from its
    validated JSON, with the same hash; names and paths still travel as given."""
    import aerokit
    from envelope.sweep import load_reference, vehicle_reference

    base = aerokit.load_vehicle("shuttle")
    m = base.mass.model_dump()
    m["structural_mass"] *= 1.2
    m["mass"] = m["structural_mass"] + m["propellant_mass"]
    heavy = type(base).model_validate(dict(base.model_dump(), mass=m))
    assert heavy.name == base.name and heavy.hash != base.hash
    ref = vehicle_reference(heavy, heavy)
    assert ref != "shuttle" and load_reference(ref).hash == heavy.hash
    assert vehicle_reference("shuttle", base) == "shuttle" and load_reference("shuttle").hash == base.hash

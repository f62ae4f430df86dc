"""Envelope sweeps end to end: both vehicles on small grids, resume after SIGKILL, the Dask executor,
and the landable region at known points (issue 7); the sweep's inputs, order and file names (issue 16;
those use ``tests/quick_solver.py`` in place of IPOPT).  Faults: tests/test_faults.py."""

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
from solve_options import ONE_START, unlimited_shuttle

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def booster_envelope(tmp_path_factory):
    """Minimum-downrange booster sweep over two entry speeds (the max-downrange booster cases are slower
    and are exercised by tests/test_downrange.py and benchmarks/bench_downrange.py).  One start and no
    improvement pass: the subject is the sweep machinery (tests/test_portfolio.py and tests/test_improve.py
    test those)."""
    out = tmp_path_factory.mktemp("booster")
    return generate("ariane-lfbb", v0=[100.0, 1000.0], gamma0_deg=[-30.0], h0=80e3, objectives=("min",),
                    store=out / "s.sqlite", workers=1, out_dir=out / "report", progress=False, settings=ONE_START,
                    improve=False)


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
                   store=booster_envelope.store, workers=1, progress=False, on_solution=ran.append, settings=ONE_START,
                   improve=False)
    assert ran == [] and len(env.solutions) == 2


def test_report_and_figures_are_written(booster_envelope, tmp_path):
    files = booster_envelope.write_outputs(tmp_path)
    names = {f.name for f in files}
    assert "report.md" in names and "envelope.csv" in names
    assert any(n.startswith("envelope_h80km") for n in names) and any(n.startswith("footprint") for n in names)
    assert "contour_h80km.png" in names
    assert any(n.startswith("trajectory_") for n in names)
    assert "Verification" in (tmp_path / "report.md").read_text()


def test_glider_small_grid(tmp_path):
    env = generate(unlimited_shuttle(), v0=[1000.0], gamma0_deg=[-30.0], objectives=("max",),
                   store=tmp_path / "g.sqlite", workers=1, progress=False)
    (s,) = env.solutions
    assert s.status == "converged", s.reason
    assert s.verified, s.verification
    assert s.downrange_km > 0


@pytest.mark.slow
def test_a_list_of_entry_altitudes_is_solved_end_to_end(tmp_path):
    """The 3-D envelope's public contract (``generate(..., h0=[...])``) with the real solver: one
    converged, verified maximum per altitude, stored apart, a contour figure per altitude."""
    env = generate(unlimited_shuttle(), v0=[1000.0], gamma0_deg=[-30.0], h0=[60e3, 80e3], objectives=("max",),
                   store=tmp_path / "g.sqlite", workers=1, progress=False, out_dir=tmp_path / "out", improve=False)
    assert sorted(s.h0 for s in env.solutions) == [60e3, 80e3]
    for s in env.solutions:
        assert s.status == "converged" and s.verified, s.reason
    assert env.grid_shape()["h0"] == 2
    assert (tmp_path / "out" / "contour_h60km.png").exists() and (tmp_path / "out" / "contour_h80km.png").exists()
    # between the two altitudes the maximum is interpolated; the minimum was not solved: no band
    mid = env.max_range_km(1000.0, -30.0, 70e3)
    lo, hi = sorted(s.downrange_km for s in env.solutions)
    assert lo <= mid <= hi and "needs both objectives" in env.contains(1000.0, -30.0, 70e3, mid).reason


def test_thesis_vehicle_is_reported_infeasible_not_solved(tmp_path):
    env = generate("ariane-lfbb-thesis", v0=[100.0], gamma0_deg=[-30.0], store=tmp_path / "t.sqlite",
                   workers=1, progress=False)
    assert {s.status for s in env.solutions} == {"infeasible"}
    assert all("thrust" in s.reason.lower() for s in env.solutions)


def test_resume_after_sigkill_loses_only_solves_in_flight(tmp_path):
    store = tmp_path / "kill.sqlite"
    cmd = [sys.executable, "-m", "envelope.cli", "run", "ariane-lfbb", "--v0", "100,1000",
           "--gamma0=-30", "--objectives", "min", "--store", str(store), "--workers", "1",
           "--portfolio", ",".join(ONE_START["portfolio"]), "--no-improve"]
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
                   store=store, workers=1, progress=False, on_solution=ran.append, settings=ONE_START, improve=False)
    assert len(ran) == 2 - n_before  # finished solves were skipped, nothing was lost
    assert len(env.solutions) == 2


def test_dask_executor_gives_the_local_results(booster_envelope, tmp_path):
    from dask import distributed  # the dask extra, installed by `make test`

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            env = generate("ariane-lfbb", v0=[100.0], gamma0_deg=[-30.0], objectives=("min",),
                           store=tmp_path / "d.sqlite", executor=client, progress=False, settings=ONE_START,
                           improve=False)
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


# ---------------------------------------------------------------------- issue 16: inputs, order, names (no IPOPT)


def test_each_finished_solve_is_stored_before_the_next_starts(tmp_path):
    """Regression (issue 16): with workers=1 the first solve of every chain ran before anything was
    written, so a SIGKILL lost finished solves."""
    from quick_solver import quick_solve

    store = tmp_path / "s.sqlite"
    rows_at_start = []

    def solver(vehicle, v0, gamma0_deg, h0, objective, **kw):
        with sqlite3.connect(store) as conn:
            rows_at_start.append(conn.execute("SELECT COUNT(*) FROM solves").fetchone()[0])
        return quick_solve(vehicle, v0, gamma0_deg, h0, objective, **kw)

    env = generate("shuttle", v0=[100.0, 1000.0], gamma0_deg=[-30.0, -60.0], objectives=("min", "max"), store=store,
                   workers=1, solver=solver, progress=False)
    assert rows_at_start == list(range(8)) and len(env.solutions) == 8


@pytest.mark.parametrize("kwargs,match", [
    ({"v0": []}, r"v0: the grid is empty"),
    ({"gamma0_deg": []}, r"gamma0_deg: the grid is empty"),
    ({"v0": [100.0, 1e-3]}, r"v0 = 0.001 m/s is outside the allowed range \[1, 7900\] m/s"),
    ({"v0": [float("nan")]}, r"v0 = nan m/s is outside"),
    ({"h0": [500.0]}, r"h0 = 500 m is outside the allowed range \[1000, 150000\] m"),
    ({"objectives": ()}, r"objectives: none given"),
    ({"objectives": ("longest",)}, r"objective = 'longest'"),
    ({"workers": -3}, r"workers = -3: allowed a whole number >= 1"),
    ({"workers": 0}, r"workers = 0"),
    ({"workers": 1.5}, r"workers = 1.5"),
    ({"worker_timeout": 0.0}, r"worker_timeout = 0 s"),
])
def test_bad_sweep_inputs_are_refused_up_front_with_one_line(tmp_path, kwargs, match):
    """Regression (issue 16): generate(v0=[]) succeeded with nothing; workers=-3 was ignored."""
    args = dict(vehicle="shuttle", v0=[100.0], gamma0_deg=[-30.0], store=tmp_path / "s.sqlite", progress=False)
    with pytest.raises(ValueError, match=match) as err:
        generate(**{**args, **kwargs})
    assert "\n" not in str(err.value)
    assert not (tmp_path / "s.sqlite").exists()  # refused before anything was written


def test_solve_downrange_and_generate_share_the_entry_limits():
    """Regression (issue 16): solve_downrange(v0=1e-3) passed its own check and failed deep inside the
    transcription; generate and solve_downrange had different limits."""
    from envelope import entry_limits, solve_downrange

    for limit, args in ((entry_limits.V0, (1e-3, -30.0, 80e3)), (entry_limits.GAMMA0_DEG, (100.0, -95.0, 80e3)),
                        (entry_limits.H0, (100.0, -30.0, 200e3))):
        with pytest.raises(ValueError, match=rf"^{limit.name} = .* is outside the allowed range"):
            solve_downrange("shuttle", *args, "max")
        with pytest.raises(ValueError, match=rf"^{limit.name} = .* is outside the allowed range"):
            generate("shuttle", v0=[args[0]], gamma0_deg=[args[1]], h0=[args[2]], progress=False)


def test_a_vehicle_name_never_puts_the_store_outside_out_dir(tmp_path, monkeypatch):
    """Regression (issue 16): a vehicle named ../../x put its default store at out/../../x-envelope.sqlite.
    (aerokit may refuse such a name itself; either way nothing lands outside out_dir.)"""
    import aerokit
    from quick_solver import quick_solve

    base = aerokit.load_vehicle("shuttle")
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    try:
        evil = type(base).model_validate({**base.model_dump(), "name": "../../x"})
    except ValueError as err:  # refused by the vehicle's own name rule
        assert "name" in str(err)
        return
    env = generate(evil, v0=[100.0], gamma0_deg=[-30.0], objectives=("max",), out_dir="out", workers=1,
                   solver=quick_solve, progress=False)
    out = (work / "out").resolve()
    assert out in Path(env.store).resolve().parents
    written = {p.resolve() for p in tmp_path.rglob("*") if p.is_file()}
    assert written and all(out in p.parents for p in written)


def test_plain_progress_lines_when_the_stream_is_not_a_terminal(tmp_path):
    """Issue 18: the hand-made bar wrote one endless carriage-return line into log files."""
    import io

    from quick_solver import quick_solve

    log = io.StringIO()
    generate("shuttle", v0=[100.0, 1000.0], gamma0_deg=[-30.0], store=tmp_path / "s.sqlite", workers=1,
             solver=quick_solve, progress=log)
    text = log.getvalue()
    assert "\r" not in text and text.endswith("\n")
    assert text.splitlines()[-1].startswith("shuttle: 4/4 solves")

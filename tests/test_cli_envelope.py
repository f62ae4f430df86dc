"""The `envelope` command line: clean errors, negative lists, show by vehicle hash, check-table, conventions
(issues 16 and 18).  No IPOPT here: stores are filled with ``Store.put`` or by ``tests/quick_solver.py``."""

from __future__ import annotations

import csv
import io
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import aerokit
from envelope.cli import main
from envelope.solution import Solution
from envelope.store import Store, solve_key

ROOT = Path(__file__).resolve().parents[1]


def _solution(v0, g, objective, km, vehicle="shuttle", vehicle_hash="h1", status="converged"):
    return Solution(vehicle=vehicle, v0=v0, gamma0_deg=g, h0=80e3, objective=objective, status=status,
                    downrange_deg=math.degrees(km * 1e3 / 6.36e6), tf=300.0, vehicle_hash=vehicle_hash,
                    table_hash="t", verification={"passed": True},
                    arrays={"t": np.linspace(0, 300, 5), "h": np.linspace(80e3, 0, 5)})


def _fill(path, solutions):
    with Store(path) as db:
        for s in solutions:
            db.put(solve_key(s.vehicle_hash, s.table_hash, s.v0, s.gamma0_deg, s.h0, s.objective, {}), s)
    return path


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


@pytest.mark.parametrize("argv,match", [
    (["run", "nosuch", "--v0", "100", "--gamma0=-30", "--store", "{tmp}/s.sqlite"], "no such built-in vehicle"),
    (["run", "shuttle", "--v0", ",", "--gamma0", "-30", "--store", "{tmp}/s.sqlite"], "v0: the grid is empty"),
    (["run", "shuttle", "--v0", "100", "--gamma0", "-30", "--store", "{tmp}/s.sqlite", "--workers", "-3"],
     "workers = -3"),
    (["run", "shuttle", "--v0", "100", "--gamma0", "-30,-95", "--store", "{tmp}/s.sqlite"],
     r"gamma0_deg = -95 deg is outside the allowed range [-90, 90] deg"),
    (["solve", "shuttle", "--v0", "1e-3", "--gamma0", "-30"], "v0 = 0.001 m/s is outside the allowed range"),
    (["solve", "shuttle", "--v0", "100", "--gamma0", "-30", "--portfolio", "descent,nosuch"],
     "portfolio = ['descent', 'nosuch']: each once, from ['descent'"),
    (["run", "shuttle", "--v0", "100", "--gamma0", "-30", "--store", "{tmp}/s.sqlite", "--portfolio", "burn-early"],
     "portfolio = ['burn-early']"),
    (["show", "{tmp}/none.sqlite"], "does not exist"),
    (["check-table", "{tmp}/none.npz"], "none.npz"),
])
def test_user_errors_print_one_line_and_exit_2(tmp_path, capsys, argv, match):
    """Regression (issue 16): `envelope run nosuch ...` printed a traceback; `--gamma0 -30,-60` was
    refused by argparse ("expected one argument"); `--v0 ,` succeeded with nothing."""
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    line = _error_line(capsys)
    assert line.startswith("envelope: error: ") and match in line


def test_a_traceback_only_when_asked_for(tmp_path, capsys, monkeypatch):
    argv = ["run", "nosuch", "--v0", "100", "--gamma0", "-30", "--store", str(tmp_path / "s.sqlite")]
    assert main(["-v", *argv]) == 2
    assert "Traceback" in capsys.readouterr().err
    monkeypatch.setenv("AEROKIT_DEBUG", "1")
    assert main(argv) == 2
    assert "Traceback" in capsys.readouterr().err


def test_a_damaged_store_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.sqlite"
    bad.write_bytes(b"not a database" * 200)
    assert main(["show", str(bad)]) == 2
    assert "bad.sqlite" in _error_line(capsys)


def test_show_tells_two_vehicles_of_one_name_apart(tmp_path, capsys):
    """Regression (issue 16): an edited copy of shuttle.toml still named `shuttle`, run into the built-in's
    store, gave "Solves: 5" for a 4-point grid and a CSV with duplicate rows and no vehicle hash."""
    store = _fill(tmp_path / "s.sqlite",
                  [_solution(v, -30.0, o, 50.0, vehicle_hash=h) for h in ("aaaa", "bbbb") for v in (100.0, 1000.0)
                   for o in ("min", "max")][:-3])
    assert main(["show", str(store), "--csv", str(tmp_path / "t.csv"), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "2 different vehicles named 'shuttle'" in out
    assert "## shuttle (vehicle hash aaaa)" in out and "## shuttle (vehicle hash bbbb)" in out
    assert "Solves: 4 of vehicle hash aaaa" in out and "Solves: 1 of vehicle hash bbbb" in out
    table = list(csv.DictReader(io.StringIO((tmp_path / "t.csv").read_text())))
    assert len(table) == 5 and sorted({r["vehicle_hash"] for r in table}) == ["aaaa", "bbbb"]
    assert len({(r["vehicle_hash"], r["v0_mps"], r["objective"]) for r in table}) == 5  # no duplicate row
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["shuttle-aaaa", "shuttle-bbbb"]


def test_show_never_writes_outside_its_folder(tmp_path, capsys):
    """Regression (issue 16): a store holding a vehicle named ../../x made `show --out` write there."""
    store = _fill(tmp_path / "s.sqlite", [_solution(100.0, -30.0, "max", 50.0, vehicle=name, vehicle_hash=h)
                                         for name, h in (("../../x", "h1"), ("/etc/y", "h2"))])
    out = tmp_path / "deep" / "er" / "out"
    assert main(["show", str(store), "--out", str(out)]) == 0
    written = [p.resolve() for p in tmp_path.rglob("*") if p.is_file() and p.parent != tmp_path]
    assert written and all(out.resolve() in p.parents for p in written)
    assert sorted(p.name for p in out.iterdir()) == ["etc_y-h2", "x-h1"]


def test_negative_lists_are_values_not_options():
    from envelope.cli import build_parser, join_negative_values

    argv = join_negative_values(["run", "shuttle", "--v0", "100", "--gamma0", "-30,-60", "--h0", "-.5", "--retry-failed",
                                 "--store", "s"], {"--gamma0", "--h0", "--v0", "--store"})
    args = build_parser().parse_args(argv)
    assert args.gamma0 == [-30.0, -60.0] and args.h0 == [-0.5] and args.retry_failed


def test_version_quiet_and_python_dash_m(tmp_path):
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'tests'}"}
    done = subprocess.run([sys.executable, "-m", "envelope", "--version"], capture_output=True, text=True, env=env)
    assert done.returncode == 0 and done.stdout.strip() == f"envelope (aerokit {aerokit.__version__})"
    done = subprocess.run([sys.executable, "-m", "envelope", "-q", "show", str(tmp_path / "none.sqlite")],
                          capture_output=True, text=True, env=env)
    assert done.returncode == 2 and done.stderr.count("\n") == 1


def test_no_broken_pipe_traceback(tmp_path):
    """Regression (issue 16): piping into `head` gave a BrokenPipeError traceback."""
    store = _fill(tmp_path / "s.sqlite", [_solution(10.0 + i, -30.0, "max", 50.0) for i in range(3000)])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "envelope", "show", str(store)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    assert proc.stdout.readline()
    proc.stdout.close()  # the reader leaves, as `head` does
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err


def test_run_logs_with_v_and_is_silent_with_q(tmp_path, capsys, monkeypatch):
    """Issue 18: diagnostics through logging (-v), progress off with -q."""
    import envelope.sweep as sweep
    from quick_solver import quick_solve

    real = sweep.generate
    monkeypatch.setattr(sweep, "generate", lambda *a, **k: real(*a, **k, solver=quick_solve))
    base = ["run", "shuttle", "--v0", "100", "--gamma0", "-30", "--workers", "1", "--objectives", "max"]
    assert main(["-v", *base, "--store", str(tmp_path / "a.sqlite")]) == 0
    assert "to solve" in capsys.readouterr().err  # the sweep's INFO line
    assert main(["-q", *base, "--store", str(tmp_path / "b.sqlite")]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "Solves: 1 of vehicle hash" in captured.out


def test_run_passes_the_portfolio_and_the_improvement_switch_to_generate(tmp_path, capsys, monkeypatch):
    """`--portfolio descent` is the sweep's ``settings`` (and so part of its store key); `--no-improve`
    turns the neighbour pass off, and without it generate keeps its default (on for the real solver)."""
    import envelope.sweep as sweep
    from quick_solver import quick_solve

    seen = []
    real = sweep.generate
    monkeypatch.setattr(sweep, "generate", lambda *a, **k: seen.append(k) or real(*a, **{**k, "solver": quick_solve}))
    base = ["-q", "run", "shuttle", "--v0", "100", "--gamma0", "-30", "--workers", "1", "--objectives", "max"]
    assert main([*base, "--store", str(tmp_path / "a.sqlite"), "--portfolio", "descent", "--no-improve"]) == 0
    assert main([*base, "--store", str(tmp_path / "b.sqlite")]) == 0
    assert seen[0]["settings"] == {"portfolio": ["descent"]} and seen[0]["improve"] is False
    assert seen[1]["settings"] is None and seen[1]["improve"] is None


def test_main_leaves_the_loggers_as_it_found_them(tmp_path, capsys):
    """Regression: `main` called in-process left its stderr handler on the ``aerokit`` and ``envelope``
    loggers; once pytest closed that captured stream, every later log record of the process (the aerokit
    CLI's error lines in tests/test_cli.py, run after this file by one pytest-xdist worker) printed a
    "Logging error" traceback instead of its one line."""
    import logging

    def state():
        return {n: (list(logging.getLogger(n).handlers), logging.getLogger(n).level) for n in ("aerokit", "envelope")}

    before = state()
    assert main(["-v", "show", str(tmp_path / "none.sqlite")]) == 2
    assert main(["-q", "show", str(tmp_path / "none.sqlite")]) == 2
    assert state() == before
    capsys.readouterr()


def test_check_table_works_on_the_tables_aerokit_writes(tmp_path, capsys):
    """Regression (issue 16): `aerokit table` writes alpha -90..90; the check wanted -180..180 and exited
    2.  It now builds the surrogate on the table's own grid (continued round the circle)."""
    path = aerokit.build_table("shuttle", mach=[0.3, 0.9, 2.0, 6.0], alpha_deg=np.arange(-40.0, 41.0, 4.0)).save(
        tmp_path / "t.npz")
    from envelope.checks.table import check_table, full_circle_alpha

    status = main(["check-table", str(path)])
    out = capsys.readouterr().out
    assert status == (0 if "PASS" in out else 1) and ("PASS" in out or "FAIL" in out)
    report = check_table(path)
    assert max(report.node_error.values()) < 1e-9  # the surrogate interpolates the table at its own nodes
    alpha = full_circle_alpha(np.arange(-40.0, 41.0, 4.0))  # the table's nodes, continued round the circle
    assert set(np.arange(-40.0, 41.0, 4.0)) <= set(alpha) and alpha.min() >= -180.0 and alpha.max() < 180.0
    assert np.diff(np.append(alpha, alpha[0] + 360.0)).max() <= 4.0 + 1e-9


@pytest.mark.slow
def test_check_table_on_the_default_table(tmp_path, capsys):
    """The README's sequence: `aerokit table shuttle -o shuttle.npz`, then `envelope check-table shuttle.npz`."""
    from aerokit.cli import main as aerokit_main

    assert aerokit_main(["table", "shuttle", "-o", str(tmp_path / "shuttle.npz")]) == 0
    capsys.readouterr()
    assert main(["check-table", str(tmp_path / "shuttle.npz")]) == 0
    assert "PASS" in capsys.readouterr().out


def test_check_table_refuses_a_table_of_another_vehicle(tmp_path, capsys):
    path = aerokit.build_table("shuttle", mach=[0.5, 2.0], alpha_deg=np.arange(-20.0, 21.0, 5.0)).save(tmp_path / "t.npz")
    assert main(["check-table", str(path), "--vehicle", "ariane-lfbb"]) == 2
    assert "was not computed for vehicle 'ariane-lfbb'" in _error_line(capsys)

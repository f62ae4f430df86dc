"""The full thesis grid for both reference vehicles (2 x 4 x 4 x 2 = 64 solves): wall time with 1 and 2
workers (scaling ratio), median solve time, converged/verified counts.

Target (issue 7): under 5 minutes on a 2-core machine.  Measured 2026-12-12, fourth session (booster
refine_tol 2e-3, a maximum continued from a neighbour within 2x in specific energy): 2 workers 322 s
(ariane-lfbb 177 s, median solve 4.41 s; shuttle 146 s, median solve 3.28 s), median solve 4.22 s,
64/64 converged and verified.  Third session (fresh
stores, nothing else running): with the compiled node derivatives (envelope/collocation/compiled.py)
and the relaxed warm start of far-off refinements (settings refine_relaxed_error): 2 workers 321 s
(ariane-lfbb 187 s, median solve 6.37 s; shuttle 133 s, median solve 2.78 s), median solve 4.20 s,
64/64 converged and verified; with the compiled derivatives only: 446 s (256 s, 7.61 s; 190 s,
3.32 s), median 4.66 s, 64/64.  Second session (SX virtual machine): 2 workers 514 s (ariane-lfbb 288 s, shuttle 226 s), median solve 5.6 s, 64/64 converged and
verified; 1 worker 1006 s (ariane-lfbb 589 s, shuttle 417 s; short experiments on the second core for
part of the run), median solve 5.8 s, 64/64: speed-up 1.96x with 2 workers.  Each configuration uses a fresh store, so
nothing is reused between the 1- and 2-worker runs.
Run: `.venv/bin/python benchmarks/bench_envelope.py [--workers 1,2] [--keep DIR]`.  With ``--keep`` the stores
of the last configuration stay in DIR (``<vehicle>.sqlite``), so ``envelope run`` / ``envelope show`` can write
their reports and figures from them without solving again.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from envelope.sweep import generate

V0 = [10.0, 100.0, 1000.0, 5000.0]
GAMMA0_DEG = [0.0, -30.0, -60.0, -90.0]


def run(workers: int, keep: str | None = None) -> dict:
    t0 = time.perf_counter()
    counts = {"converged": 0, "verified": 0, "infeasible": 0, "failed": 0}
    solve_times = []
    per_vehicle, median_vehicle = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(keep) if keep else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for vehicle in ("ariane-lfbb", "shuttle"):
            store = folder / f"{vehicle}.sqlite"
            for stale in (store, Path(f"{store}-wal"), Path(f"{store}-shm")):
                stale.unlink(missing_ok=True)  # a fresh store: nothing reused between configurations
            tv = time.perf_counter()
            env = generate(vehicle, v0=V0, gamma0_deg=GAMMA0_DEG, h0=80e3, store=store, workers=workers, progress=False)
            per_vehicle[vehicle] = time.perf_counter() - tv
            for k, v in env.counts().items():
                counts[k] += v
            mine = [s.solve_seconds for s in env.solutions if s.iterations]
            median_vehicle[vehicle] = statistics.median(mine) if mine else float("nan")
            solve_times += mine
    return {"wall": time.perf_counter() - t0, "counts": counts, "per_vehicle": per_vehicle, "median_vehicle": median_vehicle,
            "median_solve": statistics.median(solve_times) if solve_times else float("nan")}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--workers", default="1,2")
    p.add_argument("--keep", default=None, help="keep the last configuration's stores in this folder")
    args = p.parse_args()
    results = {}
    for w in (int(x) for x in args.workers.split(",")):
        results[w] = r = run(w, args.keep)
        c = r["counts"]
        split = ", ".join(f"{k} {v:.1f} s, median solve {r['median_vehicle'][k]:.2f} s" for k, v in r["per_vehicle"].items())
        print(f"workers {w}: wall {r['wall']:.1f} s ({split}), median solve {r['median_solve']:.2f} s, converged "
              f"{c['converged']} (verified {c['verified']}), infeasible {c['infeasible']}, failed {c['failed']} of 64",
              flush=True)
    if 1 in results and 2 in results:
        print(f"scaling: 1 -> 2 workers speed-up {results[1]['wall'] / results[2]['wall']:.2f}x")


if __name__ == "__main__":
    main()

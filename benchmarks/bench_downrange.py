"""Benchmark of the downrange problems on the thesis grid (thesis ch. 8, Tables 8.1 and 8.6).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_downrange.py [--vehicles ariane-lfbb shuttle]
        [--v0 10 100 1000 5000] [--gamma0 0 -30 -60 -90] [--objectives min max] [--json out.json]
        [--profile] [--portfolio descent glide-then-burn ...]

``--profile``: run under cProfile and print, per vehicle, the share of the wall time spent in IPOPT
(``Function_call``), mesh refinement and the verification (replay, Bellman, path checks; issue 17).

For each vehicle: every (v0, gamma0, objective) at h0 = 80 km, solved in continuation order (per
gamma0 and objective, increasing v0, each solve warm-started from the previous converged one, as
``envelope.sweep`` does).  Prints per case the status, reason, downrange, iterations and times; per
vehicle the counts converged / verified / infeasible / failed, the median and maximum solve time
(IPOPT seconds of all solves of a case: first solve, mesh refinement, Bellman repair and fallback
meshes; NLP build and verification excluded), and our min / max downrange [deg] beside the
thesis's Tables 8.1 / 8.6 (thesis gamma positive down: its 30 deg is our -30 deg).

The portfolio of starts (issue 14, ``SolverSettings.portfolio``; ``--portfolio`` overrides the
vehicle's default, ``--portfolio descent`` is the single start of the sessions below) is part of every
figure: each case prints its starts and wall time, each vehicle the median starts per solve, the median
wall per solve and per start, and how many solves found more than one verified optimum; and the
continuation start (``portfolio.ContinuationAttempt``, booster maxima from 200 to ~1250 m/s at 80 km):
the solves it ran in, those it won, its answer against the best other start and its share of the IPOPT
seconds.  Not yet measured on a quiet machine (the known cases one by one on the loaded one:
docs/optimal-control.md, "Continuation start").  Measured 2026-12-17 on the loaded machine, booster
limits off, one case at a time (not this script's chains): the 1000 m/s maxima at 0 / -30 / -60 / -90 deg
+0.02 / +2.9 / +8.0 / +10.9 % longer with the continuation start than the best other start, the
continuation winning all four; 4 starts per solve, wall 293-531 s per solve (IPOPT 272-492 s), of
which the continuation start 87-282 s IPOPT (840-1237 iterations, its 100 m/s stage 488-684).
5000 m/s (continuation not applicable): -30 deg 2185.5 km against 2199.6 re-solved from the continued
1000 m/s answer (-0.64 %); -60 deg equal (1187.6 km).

Measured 2026-12-12, fourth session (booster refine_tol 2e-3; a maximum continues from a neighbour
within 2x in specific energy; both vehicles in one process, nothing else running):
  ariane-lfbb  32 cases: converged+verified 32; solve median 4.40 s, max 59.5 s; 1000 m/s maxima 6.5-13.5 %
               longer than the third session's (continued from the 100 m/s answers).
  shuttle      32 cases (point-mass): converged+verified 32; solve median 3.09 s, max 48.7 s (minima
               identical to the third session's; maxima identical, faster).
Third session (compiled node derivatives, relaxed warm start of far-off refinements):
  ariane-lfbb  32 cases: converged+verified 32; solve median 6.98 s, max 68.7 s (an identical run of the
               same chains, same iterations in every case: median 6.08 s -- the cases at the median
               take 5-7 s, so the median moves with the machine's noise).
  shuttle      32 cases (point-mass): converged+verified 32; solve median 2.94 s, max 45.5 s.
Second session (commit f031a19; a second benchmark process on the other core, so times are upper bounds):
  ariane-lfbb  32 cases: converged+verified 31, infeasible 0, failed 1 (5000 m/s -60 deg max: path check,
               13 m above the no-skip cap between nodes; verified since the cap has its own 100 m
               tolerance: bench_envelope then gives 32/32); solve median 9.15 s, max 53 s.
  shuttle      32 cases (point-mass): converged+verified 32; solve median 4.05 s, max 52 s
               (thesis: 0 of 32 converged).
  ariane-lfbb-thesis: every case infeasible by the thrust/weight pre-check (0.401), no IPOPT call.
  History (same grid): first session 29/32 and 24/32 verified, medians 37.5 s / 17.8 s; the
  look-up-aware SX derivatives (envelope.collocation.lookups) cut the cost per IPOPT iteration 3x;
  interior check points, the Bellman re-solve on the same elements and the mesh fallbacks fixed the
  verification failures.  Most of the remaining time is mesh refinement (two rounds, each a few hundred
  iterations on 85-180 elements): e.g. ariane-lfbb 100 m/s -30 deg max, first solve 215 iterations
  (2.5 s), refinement 560 iterations (16 s).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from envelope.downrange import solve_downrange
from envelope.thesis import THESIS_TABLE_8_1_MIN_DEG, THESIS_TABLE_8_6_MAX_DEG, THESIS_V0


def run(vehicle, v0s, gammas, objectives, out, portfolio=None):
    sols = {}
    for g in gammas:
        for obj in objectives:
            prev = None
            for v0 in sorted(v0s):
                t0 = time.perf_counter()
                guess = prev.arrays if prev is not None and prev.converged else None
                s = solve_downrange(vehicle, v0, g, 80e3, obj, guess=guess,
                                    settings=None if portfolio is None else {"portfolio": portfolio})
                wall = time.perf_counter() - t0
                port = s.verification.get("portfolio") or {}
                starts, optima = len(port.get("starts", [])), len(port.get("optima_deg") or [])
                sols[(g, v0, obj)] = s
                prev = s
                fe = (s.verification.get("feasibility") or {}).get("downrange_rel_error")
                be = (s.verification.get("bellman") or {}).get("downrange_rel_error")
                dr = "-" if s.downrange_deg is None else f"{s.downrange_deg:.4f}"
                print(f"{vehicle:12s} v0 {v0:6g} gamma0 {g:4g} {obj}: {s.status:10s} dr {dr:>8s} deg it {s.iterations:5d} "
                      f"solve {s.solve_seconds:6.1f}s wall {wall:6.1f}s starts {starts} optima {optima} best "
                      f"{port.get('best_start')} feas {fe} bellman {be} | {s.reason[:160]}", flush=True)
                out.append({"vehicle": vehicle, "v0": v0, "gamma0_deg": g, "objective": obj, "status": s.status,
                            "reason": s.reason, "downrange_deg": s.downrange_deg, "tf": s.tf, "iterations": s.iterations,
                            "solve_seconds": s.solve_seconds, "wall_seconds": wall, "feasibility_error": fe,
                            "bellman_error": be, "active_bounds": s.active_bounds, "verified": s.verified,
                            "starts": starts, "optima": optima, "best_start": port.get("best_start"),
                            "start_downrange_deg": [x["downrange_deg"] for x in port.get("starts", [])],
                            "start_labels": [x["start"] for x in port.get("starts", [])],
                            "start_solve_seconds": [x["solve_seconds"] for x in port.get("starts", [])]})
    return sols


def summary(vehicle, sols, out):
    c = {"converged": 0, "verified": 0, "infeasible": 0, "failed": 0}
    for s in sols.values():
        c[s.status] += 1
        c["verified"] += int(s.verified)
    times = [s.solve_seconds for s in sols.values() if s.iterations > 0]
    print(f"\n== {vehicle}: {len(sols)} cases: converged {c['converged']} verified {c['verified']} "
          f"infeasible {c['infeasible']} failed {c['failed']}; solve time median "
          f"{np.median(times) if times else float('nan'):.2f} s, max {max(times) if times else float('nan'):.2f} s")
    walls = [r["wall_seconds"] for r in out if r["vehicle"] == vehicle and r["starts"]]
    starts = [r["starts"] for r in out if r["vehicle"] == vehicle and r["starts"]]
    if walls:
        multi = sum(r["optima"] > 1 for r in out if r["vehicle"] == vehicle)
        print(f"   portfolio: median {np.median(starts):g} starts per solve, wall per solve median "
              f"{np.median(walls):.1f} s, per start {np.median(np.array(walls) / np.array(starts)):.1f} s; "
              f"{multi} solve(s) found more than one verified optimum")
        continuation_report(vehicle, out)
    for title, obj, table in (("Table 8.1 min downrange [deg] ours / thesis", "min", THESIS_TABLE_8_1_MIN_DEG),
                              ("Table 8.6 max downrange [deg] ours / thesis", "max", THESIS_TABLE_8_6_MAX_DEG)):
        print(f"\n{title}\n  gamma0 (ours) | " + " | ".join(f"{v:g} m/s" for v in THESIS_V0))
        for g, row in table.items():
            cells = []
            for j, v in enumerate(THESIS_V0):
                s = sols.get((g, v, obj))
                ours = "n/a" if s is None else (f"{s.downrange_deg:.4f}" if s.converged else s.status)
                cells.append(f"{ours} / {'-' if row[j] is None else row[j]}")
            print(f"  {g:6g} | " + " | ".join(cells))
    sys.stdout.flush()


def continuation_report(vehicle, out) -> None:
    """The continuation start's share of the portfolio (``portfolio.ContinuationAttempt``): the solves
    it ran in, how many it won, how much longer its answer was than the best other start, and its IPOPT
    seconds (low-speed stage included) against the whole solve's."""
    rows = [r for r in out if r["vehicle"] == vehicle and "continuation" in r.get("start_labels", [])]
    if not rows:
        return
    gains, shares = [], []
    for r in rows:
        i = r["start_labels"].index("continuation")
        others = [d for j, d in enumerate(r["start_downrange_deg"]) if j != i and d is not None]
        mine = r["start_downrange_deg"][i]
        if mine is not None and others:
            best_other = max(others) if r["objective"] == "max" else min(others)
            gains.append(100.0 * (mine - best_other) / abs(best_other))
        shares.append(r["start_solve_seconds"][i] / max(r["solve_seconds"], 1e-9))
    won = sum(r["best_start"] == "continuation" for r in rows)
    print(f"   continuation: ran in {len(rows)} solve(s), won {won}; its answer against the best other start "
          f"{', '.join(f'{g:+.1f} %' for g in gains) or '-'}; median share of the IPOPT seconds "
          f"{100.0 * float(np.median(shares)):.0f} %")


#: The functions whose cumulative time ``--profile`` reports (name, label).
PROFILED = (("refine", "mesh refinement (re-solves)"), ("verify_result", "verification: all checks"),
            ("feasibility", "  replay (feasibility)"), ("bellman", "  Bellman re-solve"), ("path_checks", "  path checks"))


def profile_shares(profiler, wall: float) -> None:
    """Print the cumulative time of each of ``PROFILED`` as a share of ``wall`` (one run)."""
    import pstats

    stats = pstats.Stats(profiler).stats
    print(f"\n-- profile: wall {wall:.1f} s (cProfile overhead included; compare shares within one run)")
    for name, label in PROFILED:
        cum = max((ct for (_, _, fn), (_, _, _, ct, _) in stats.items() if fn == name), default=0.0)
        print(f"  {label:32s} {cum:8.2f} s  {100.0 * cum / wall:5.1f} %")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicles", nargs="+", default=["ariane-lfbb", "shuttle"])
    ap.add_argument("--v0", nargs="+", type=float, default=list(THESIS_V0))
    ap.add_argument("--gamma0", nargs="+", type=float, default=[0.0, -30.0, -60.0, -90.0])
    ap.add_argument("--objectives", nargs="+", default=["min", "max"])
    ap.add_argument("--json", default=None)
    ap.add_argument("--profile", action="store_true", help="cProfile shares of refinement and verification")
    ap.add_argument("--portfolio", nargs="+", default=None, help="starts (default: the vehicle's)")
    a = ap.parse_args(argv)
    out = []
    for veh in a.vehicles:
        if a.profile:
            import cProfile

            from envelope.downrange import problem_for

            problem_for(veh)  # the NLP build (paid once per process) stays outside the shares
            profiler, t0 = cProfile.Profile(), time.perf_counter()
            profiler.enable()
        sols = run(veh, a.v0, a.gamma0, a.objectives, out, a.portfolio)
        if a.profile:
            profiler.disable()
            profile_shares(profiler, time.perf_counter() - t0)
        summary(veh, sols, out)
        if a.json:
            with open(a.json, "w") as fh:
                json.dump(out, fh, indent=1, default=str)


if __name__ == "__main__":
    main()

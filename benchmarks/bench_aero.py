"""aerokit call costs: the fixed cost per ``coefficients`` / ``build_table`` call, the cost per point, the default table.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_aero.py                     # shuttle and ariane-lfbb, 20 repeats
    PYTHONPATH=. .venv/bin/python benchmarks/bench_aero.py --vehicles shuttle --repeat 30 --json out.json
    PYTHONPATH=. .venv/bin/python benchmarks/bench_aero.py --scattered 1000    # + points at scattered Mach numbers
    PYTHONPATH=. .venv/bin/python benchmarks/bench_aero.py --against ../main --rounds 3 --repeat 5
        # this checkout and another (e.g. main) taking turns, each round a fresh process per checkout

Issue 17's target: the fixed cost per call under 10 ms ("cache what does not depend on the flow"), so that a
single point costs about what AeroSandbox's vectorised points do; the issue measured one point per call at
11.9 ms against AeroSandbox's 39.9 ms, and a fixed ~70 ms per call plus ~11 us per point on the same grid.

Figures (wall clock, medians of ``--repeat`` runs after one warm-up call, one process; a few minutes; the
CPU time of the one-point call beside it, which a loaded machine inflates less):

* one point: ``coefficients(vehicle, mach=0.8, alpha_deg=5)`` -- the fixed cost per call -- and the same at
  other Mach numbers (each regime's methods cost differently) and with the vehicle given by name;
* ``build_table`` on a 1 x 1 x 1 grid: the fixed cost of a table build;
* per point: (t(n) - t(1)) / (n - 1) for n = 100 and 32,000 points drawn from the default table's
  (Mach, alpha) grid -- few distinct Mach numbers, as in a table or the AeroSandbox comparison;
  ``--scattered N`` adds N points at continuous random Mach numbers (every point its own Mach number:
  the planform and wave-drag quadratures then run once per point);
* the default table (``build_table(vehicle)``, the thesis grid x the flap range, ~95k points).

The machine's load average is printed: on a shared machine the figures are upper bounds.  ``--against DIR``
times another checkout of aerokit too (its ``PYTHONPATH`` is this one's with this checkout's root replaced by
DIR), the two taking turns for ``--rounds`` rounds, and prints each figure's median over the rounds side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import aerokit
from aerokit.builder import THESIS_ALPHA_DEG, THESIS_MACH

#: issue 17's target for the fixed cost per call, ms
TARGET_FIXED_MS = 10.0
#: AeroSandbox's cost of one point per call on this machine (issue 17), ms
AEROSANDBOX_ONE_POINT_MS = 39.9
#: Mach numbers of the one-point calls beside the headline M 0.8 (one or two per regime and band)
ONE_POINT_MACH = (0.3, 0.8, 1.2, 3.0, 8.0)
ALPHA_DEG = 5.0


def timed_ms(fn, repeat: int) -> tuple[float, float]:
    """(wall, CPU) medians of one call [ms] over ``repeat`` calls, after one unmeasured call."""
    fn()
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return 1e3 * statistics.median(wall), 1e3 * statistics.median(cpu)


def median_ms(fn, repeat: int) -> float:
    """Median wall time of one call [ms] (``timed_ms``)."""
    return timed_ms(fn, repeat)[0]


def grid_points(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` (Mach, alpha_deg) pairs drawn from the default table's grid."""
    return rng.choice(THESIS_MACH, n), rng.choice(THESIS_ALPHA_DEG, n)


def measure(name: str, repeat: int, scattered: int) -> dict:
    vehicle = aerokit.load_vehicle(name)
    rng = np.random.default_rng(17)
    r: dict = {"vehicle": name}
    one = {m: median_ms(lambda m=m: aerokit.coefficients(vehicle, m, ALPHA_DEG), repeat) for m in ONE_POINT_MACH}
    r["one_point_ms"] = {f"{m:g}": t for m, t in one.items()}
    r["one_point_cpu_ms"] = timed_ms(lambda: aerokit.coefficients(vehicle, 0.8, ALPHA_DEG), repeat)[1]
    r["one_point_by_name_ms"] = median_ms(lambda: aerokit.coefficients(name, 0.8, ALPHA_DEG), repeat)
    r["tiny_table_ms"] = median_ms(lambda: aerokit.build_table(vehicle, mach=[0.8], alpha_deg=[ALPHA_DEG],
                                                                delta_deg=[0.0]), repeat)
    t1 = one[0.8]
    for n in (100, 32000):
        m, a = grid_points(n, rng)
        t = median_ms(lambda: aerokit.coefficients(vehicle, m, a), repeat)
        r[f"grid_{n}_ms"] = t
        r[f"per_point_{n}_us"] = 1e3 * (t - t1) / (n - 1)
    if scattered:
        m, a = rng.uniform(0.0, 10.0, scattered), rng.uniform(-90.0, 90.0, scattered)
        t = median_ms(lambda: aerokit.coefficients(vehicle, m, a), 3)
        r[f"scattered_{scattered}_ms"] = t
        r[f"per_point_scattered_{scattered}_us"] = 1e3 * (t - t1) / (scattered - 1)
    table = aerokit.build_table(vehicle)
    r["table_points"] = int(table.CL.size)
    r["table_ms"] = median_ms(lambda: aerokit.build_table(vehicle), repeat)
    return r


def report(r: dict) -> str:
    one = r["one_point_ms"]
    rows = [
        f"{r['vehicle']}: fixed cost per call, coefficients(mach=0.8, alpha_deg=5): {one['0.8']:.2f} ms "
        f"(target < {TARGET_FIXED_MS:g} ms: {'met' if one['0.8'] < TARGET_FIXED_MS else 'MISSED'}; "
        f"AeroSandbox one point {AEROSANDBOX_ONE_POINT_MS} ms); CPU {r['one_point_cpu_ms']:.2f} ms",
        "  one point at M " + ", ".join(f"{m}: {t:.2f}" for m, t in one.items()) + " ms; by name "
        f"{r['one_point_by_name_ms']:.2f} ms; build_table on 1 x 1 x 1: {r['tiny_table_ms']:.2f} ms "
        f"(target < {TARGET_FIXED_MS:g} ms)",
        f"  per point on grid points: {r['per_point_100_us']:.1f} us at 100 ({r['grid_100_ms']:.1f} ms a call), "
        f"{r['per_point_32000_us']:.1f} us at 32k ({r['grid_32000_ms']:.0f} ms a call)",
    ]
    for k in [k for k in r if k.startswith("per_point_scattered_")]:
        n = k.rsplit("_", 2)[-2]
        rows.append(f"  per point at scattered Mach: {r[k]:.0f} us at {n} ({r[f'scattered_{n}_ms']:.0f} ms a call)")
    rows.append(f"  default table ({r['table_points']} points): {r['table_ms']:.0f} ms")
    return "\n".join(rows)


#: the figures ``--against`` prints side by side: (label, key in the results, key inside it or None)
COMPARED = (("one point M 0.8 [ms]", "one_point_ms", "0.8"), ("  CPU [ms]", "one_point_cpu_ms", None),
            ("one point M 0.3 [ms]", "one_point_ms", "0.3"), ("one point M 1.2 [ms]", "one_point_ms", "1.2"),
            ("one point M 3 [ms]", "one_point_ms", "3"), ("one point M 8 [ms]", "one_point_ms", "8"),
            ("one point by name [ms]", "one_point_by_name_ms", None), ("build_table 1x1x1 [ms]", "tiny_table_ms", None),
            ("per point at 100 [us]", "per_point_100_us", None), ("per point at 32k [us]", "per_point_32000_us", None),
            ("default table [ms]", "table_ms", None))


def against(args, other: str) -> None:
    """This checkout and ``other`` taking turns, one fresh process each per round (``--against``)."""
    here, other = str(Path(__file__).resolve().parents[1]), str(Path(other).resolve())
    paths = {"this": os.environ.get("PYTHONPATH", here), Path(other).name: None}
    paths[Path(other).name] = paths["this"].replace(here, other) if here in paths["this"] else other
    runs: dict[str, list[dict]] = {k: [] for k in paths}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.rounds):
            for label, path in reversed(list(paths.items())) if i % 2 else paths.items():
                out = os.path.join(tmp, f"{label}-{i}.json")
                cmd = [sys.executable, __file__, "--repeat", str(args.repeat), "--json", out, "--vehicles", *args.vehicles]
                print(f"--- round {i + 1}, {label} (PYTHONPATH={path})", flush=True)
                subprocess.run(cmd, check=True, env={**os.environ, "PYTHONPATH": path})
                with open(out) as fh:
                    runs[label].append(json.load(fh))
    for v, name in enumerate(args.vehicles):
        print(f"{name}: median over {args.rounds} rounds  " + "  ".join(f"{k:>12}" for k in runs))
        for text, key, sub in COMPARED:
            vals = [statistics.median(r["results"][v][key] if sub is None else r["results"][v][key][sub]
                                      for r in rs) for rs in runs.values()]
            print(f"  {text:<26}" + "  ".join(f"{x:12.2f}" for x in vals))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", nargs="+", default=["shuttle", "ariane-lfbb"])
    parser.add_argument("--repeat", type=int, default=20, help="repetitions per figure (median; default 20)")
    parser.add_argument("--scattered", type=int, default=0, metavar="N",
                        help="also time N points at continuous random Mach numbers (slow: ~ms per point)")
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--against", metavar="DIR", help="also time the checkout of aerokit in DIR, taking turns")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of --against (default 3)")
    args = parser.parse_args(argv)
    if args.against:
        against(args, args.against)
        return
    aerokit.get_registry()  # entry points: a one-off cost, not per call
    load0 = os.getloadavg()
    results = []
    for name in args.vehicles:
        r = measure(name, args.repeat, args.scattered)
        print(report(r), flush=True)
        results.append(r)
    load1 = os.getloadavg()
    print(f"load average (1 min) {load0[0]:.2f} at the start, {load1[0]:.2f} at the end, on {os.cpu_count()} cores")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"load_average": [load0, load1], "results": results}, fh, indent=1)


if __name__ == "__main__":
    main()

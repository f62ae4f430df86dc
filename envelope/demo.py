"""`make demo`: the main job on the embedded default.

Tables for the built-in vehicles (npz + csv + plots), a small flight envelope for both reference
vehicles with its figures and report, and a top-level report of what was computed and measured.
Run: ``python -m envelope.demo --out out``.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from envelope.outputs import write_text

log = logging.getLogger("envelope.demo")


@dataclass(frozen=True)
class DemoGrid:
    """The small envelope of one vehicle in the demo: entry speeds [m/s] x flight-path angles [deg, positive
    up] at one entry altitude [m], min and max downrange each."""

    v0: tuple[float, ...]
    gamma0_deg: tuple[float, ...]
    h0: float


#: Per-vehicle demo grids, each at entry states its vehicle can fly within its built-in limits
#: (docs/results/shuttle-flyable.md).  The booster keeps the thesis's 80 km, 100 and 1000 m/s at -30 deg.
#: The shuttle, limits on, lands from none of the thesis grid's 80 km states at 10-1000 m/s (it falls
#: some 40 km before the air can carry it and cannot pull out within 2.5 g and 375 psf); its grid is a
#: TAEM-like state instead, low and slow on a shallow path, where the Orbiter is at the hand-over from
#: entry guidance (about 25 km, 750 m/s).  The thesis booster is infeasible by design (pre-check, no IPOPT).
DEMO_GRIDS = {
    "ariane-lfbb": DemoGrid(v0=(100.0, 1000.0), gamma0_deg=(-30.0,), h0=80e3),
    "shuttle": DemoGrid(v0=(700.0, 1000.0), gamma0_deg=(-5.0,), h0=30e3),
    "ariane-lfbb-thesis": DemoGrid(v0=(100.0, 1000.0), gamma0_deg=(-30.0,), h0=80e3),
}


def _tables(out: Path, lines: list[str]) -> dict:
    """Build, save and plot the built-in vehicles' tables; their summary rows go into ``lines``."""
    import aerokit
    from aerokit.plots import plot_table

    tables = {}
    (out / "tables").mkdir(parents=True, exist_ok=True)
    lines.append("## Coefficient tables\n")
    lines.append("| vehicle | grid (Mach x alpha x delta) | build s | CL range | CD range | Cm range | file |")
    lines.append("|---|---|---|---|---|---|---|")
    for name in aerokit.builtin_vehicles():
        vehicle = aerokit.load_vehicle(name)
        t0 = time.perf_counter()
        table = aerokit.build_table(vehicle)
        dt = time.perf_counter() - t0
        path = table.save(out / "tables" / f"{name}.npz")
        write_text(out / "tables" / f"{name}.csv", table.to_csv())
        plot_table(table, out / "plots")
        tables[name] = table
        lines.append(
            f"| {name} | {'x'.join(map(str, table.shape))} | {dt:.2f} | {table.CL.min():+.2f}..{table.CL.max():+.2f} "
            f"| {table.CD.min():.3f}..{table.CD.max():.2f} | {table.Cm.min():+.2f}..{table.Cm.max():+.2f} | `{path.relative_to(out)}` |"
        )
        log.info("table %s: %s in %.2f s -> %s", name, table.shape, dt, path)
    lines.append("")
    return tables


def _envelope(out: Path, lines: list[str]) -> None:
    from envelope.sweep import generate

    lines.append("## Flight envelope (small demo grids)\n")
    lines.append("Each vehicle's grid is at entry states it can fly within its built-in limits (docs/limits.md); "
                 "every converged point re-propagated and re-solved from a third of the flight (Bellman), each "
                 "the best verified answer of the default portfolio of starts. The demo leaves out the neighbour "
                 "improvement pass (`envelope run` and `generate` run it): on these two-speed grids it re-solved "
                 "8 cases and improved none, for about 13 of the 31 minutes of a demo run beside a CI run (2026-12-17). "
                 "The store makes a second `make demo` reuse every finished solve.\n")
    for name, grid in DEMO_GRIDS.items():
        log.info("envelope %s:", name)
        env = generate(name, v0=list(grid.v0), gamma0_deg=list(grid.gamma0_deg), h0=grid.h0,
                       store=out / "envelope" / f"{name}.sqlite", workers=None, out_dir=out / "envelope" / name,
                       improve=False)
        lines.append(f"### {name}\n")
        lines.append(f"Entry speeds {list(grid.v0)} m/s, flight-path angles {list(grid.gamma0_deg)} deg, "
                     f"h0 = {grid.h0 / 1e3:g} km.\n")
        lines.append(env.summary_markdown())
        lines.append(f"\nFigures and report: `envelope/{name}/`\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m envelope.demo")
    p.add_argument("--out", default="out")
    p.add_argument("-q", "--quiet", action="store_true", help="only errors")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(message)s")
    logging.getLogger("envelope").setLevel(logging.ERROR if args.quiet else logging.INFO)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    lines = ["# aerokit demo report\n"]
    _tables(out, lines)
    _envelope(out, lines)
    lines.append(f"Total wall time: {time.perf_counter() - t0:.1f} s\n")
    write_text(out / "report.md", "\n".join(lines))
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The flight envelope: the tidy table of solves, the landable region, figures and the report."""

from __future__ import annotations

import csv
import io
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from envelope.solution import Solution

# Thesis Tables 8.1 and 8.6 (ariane LFBB, h0 = 80 km), downrange theta(tf) in degrees.  The thesis's
# flight-path angles are positive DOWN: its 30 deg is our -30 deg.  None: "did not converge".
THESIS_V0 = (10.0, 100.0, 1000.0, 5000.0)
THESIS_GAMMA0_DEG = (0.0, -30.0, -60.0, -90.0)
THESIS_TABLE_8_1_MIN_DEG = {
    0.0: (0.0628, 0.0334, 0.3612, 0.6398),
    -30.0: (0.0284, 0.1163, 0.02393, 0.2429),
    -60.0: (0.0299, 0.0256, 0.1978, 0.1669),
    -90.0: (0.2120, 0.1128, 0.0502, None),
}
THESIS_TABLE_8_6_MAX_DEG = {
    0.0: (0.362, 0.186, 1.402, 1.004),
    -30.0: (0.333, 0.225, 0.643, 0.559),
    -60.0: (0.181, 0.591, 0.260, 0.305),
    -90.0: (None, 0.262, 0.275, None),
}

COLUMNS = ("vehicle", "h0_m", "gamma0_deg", "v0_mps", "objective", "status", "downrange_deg", "downrange_km",
           "tf_s", "final_mass_kg", "propellant_used_kg", "iterations", "solve_s", "verified",
           "feasibility_error", "bellman_error", "reason")


@dataclass
class Containment:
    """Answer of :meth:`Envelope.contains`: is the distance to the pad inside [min, max] downrange?"""

    inside: bool
    min_km: float | None
    max_km: float | None
    uncertainty_km: float
    certain: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.inside


@dataclass
class Envelope:
    vehicle: str
    solutions: list[Solution]
    store: Path | None = None
    wall_seconds: float = 0.0
    workers: int | None = None
    #: solves done by the run that produced this Envelope (the rest came from the store); None: unknown
    solved_now: int | None = None
    _grid: dict = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------------ table
    def rows(self) -> list[dict]:
        out = []
        for s in sorted(self.solutions, key=lambda s: (s.h0, -s.gamma0_deg, s.v0, s.objective)):
            ver = s.verification or {}
            out.append({
                "vehicle": s.vehicle, "h0_m": s.h0, "gamma0_deg": s.gamma0_deg, "v0_mps": s.v0,
                "objective": s.objective, "status": s.status, "downrange_deg": s.downrange_deg,
                "downrange_km": s.downrange_km, "tf_s": s.tf, "final_mass_kg": s.final_mass,
                "propellant_used_kg": s.propellant_used, "iterations": s.iterations,
                "solve_s": round(s.solve_seconds, 3), "verified": s.verified,
                "feasibility_error": (ver.get("feasibility") or {}).get("downrange_rel_error"),
                "bellman_error": (ver.get("bellman") or {}).get("downrange_rel_error"),
                "reason": s.reason,
            })
        return out

    def to_csv(self, path: str | Path | None = None) -> str:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=COLUMNS)
        w.writeheader()
        for r in self.rows():
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        text = buf.getvalue()
        if path is not None:
            Path(path).write_text(text)
        return text

    def counts(self) -> dict[str, int]:
        c: dict[str, int] = {"converged": 0, "verified": 0, "infeasible": 0, "failed": 0}
        for s in self.solutions:
            c[s.status] += 1
            c["verified"] += int(s.converged and s.verified)
        return c

    def lookup(self, v0: float, gamma0_deg: float, h0: float, objective: str) -> Solution | None:
        for s in self.solutions:
            if (math.isclose(s.v0, v0) and math.isclose(s.gamma0_deg, gamma0_deg, abs_tol=1e-9)
                    and math.isclose(s.h0, h0) and s.objective == objective):
                return s
        return None

    # ------------------------------------------------------------------ landable region
    def _axes(self):
        if not self._grid:
            v0s = sorted({s.v0 for s in self.solutions})
            gs = sorted({s.gamma0_deg for s in self.solutions})
            hs = sorted({s.h0 for s in self.solutions})
            lo = np.full((len(hs), len(gs), len(v0s)), np.nan)
            hi = np.full_like(lo, np.nan)
            for s in self.solutions:
                if not (s.converged and s.downrange_km is not None):
                    continue
                idx = (hs.index(s.h0), gs.index(s.gamma0_deg), v0s.index(s.v0))
                (lo if s.objective == "min" else hi)[idx] = s.downrange_km
            self._grid = {"v0": np.array(v0s), "gamma": np.array(gs), "h0": np.array(hs), "min": lo, "max": hi}
        return self._grid

    def contains(self, v0: float, gamma0_deg: float, h0: float, range_km: float) -> Containment:
        """Is an entry at (v0, gamma0_deg, h0), ``range_km`` from the pad (downrange), landable?

        Interpolated multilinearly between grid points (v0 on a log scale).  ``uncertainty_km`` is half
        the spread of each bound over the corners of the enclosing grid cell; the answer is ``certain``
        only when the distance to the nearer bound exceeds it and every corner is landable.
        """
        g = self._axes()
        per_axis: list[list[tuple[int, float]]] = []  # per axis: (grid index, linear weight) of the cell corners
        for name, x, logscale in (("h0", h0, False), ("gamma", gamma0_deg, False), ("v0", v0, True)):
            a = g[name]
            if a.size == 1:
                if not math.isclose(float(a[0]), float(x), rel_tol=1e-9, abs_tol=1e-9):
                    return Containment(False, None, None, math.inf, False,
                                       f"{name} = {x:g} is off the one-point grid {a[0]:g}")
                per_axis.append([(0, 1.0)])
                continue
            if x < a[0] or x > a[-1]:
                return Containment(False, None, None, math.inf, False,
                                   f"{name} = {x:g} is outside the computed grid [{a[0]:g}, {a[-1]:g}]")
            j = int(np.clip(np.searchsorted(a, x) - 1, 0, a.size - 2))
            xa, xb, xx = (np.log(a[j]), np.log(a[j + 1]), np.log(x)) if logscale else (a[j], a[j + 1], x)
            t = float((xx - xa) / (xb - xa))
            per_axis.append([(j, 1.0 - t), (j + 1, t)])
        corners_lo, corners_hi, wts = [], [], []
        for (ih, wh), (ig, wg), (iv, wv) in itertools.product(*per_axis):
            corners_lo.append(g["min"][ih, ig, iv])
            corners_hi.append(g["max"][ih, ig, iv])
            wts.append(wh * wg * wv)
        wts = np.array(wts)
        clo, chi = np.array(corners_lo), np.array(corners_hi)
        keep = wts > 0
        if np.any(np.isnan(clo[keep])) or np.any(np.isnan(chi[keep])):
            return Containment(False, None, None, math.inf, False,
                               "a neighbouring grid point has no verified landing: at or beyond the envelope's edge")
        wk = wts[keep] / wts[keep].sum()
        mn, mx = float(np.dot(wk, clo[keep])), float(np.dot(wk, chi[keep]))
        unc = 0.5 * max(float(np.ptp(clo[keep])), float(np.ptp(chi[keep])))
        inside = mn <= range_km <= mx
        margin = min(abs(range_km - mn), abs(mx - range_km))
        return Containment(inside, mn, mx, unc, margin > unc, "" if inside else "outside [min, max] downrange")

    # ------------------------------------------------------------------ outputs
    def summary_markdown(self) -> str:
        c = self.counts()
        run = f"wall {self.wall_seconds:.1f} s" + (f" on {self.workers} worker(s)" if self.workers else "")
        if self.solved_now is not None:
            run += f" for the {self.solved_now} solves of this run ({len(self.solutions) - self.solved_now} from the store)"
        lines = [f"Solves: {len(self.solutions)} -- converged {c['converged']} (verified {c['verified']}), "
                 f"infeasible {c['infeasible']}, failed {c['failed']}; {run}\n"]
        solve_times = [s.solve_seconds for s in self.solutions if s.status != "infeasible" or s.iterations]
        if solve_times:
            lines.append(f"Median solve {np.median(solve_times):.2f} s, max {np.max(solve_times):.2f} s, sum "
                         f"{np.sum(solve_times):.0f} s (IPOPT time of every solve of a case, as recorded in the store)\n")
        lines.append("| h0 km | gamma0 deg | v0 m/s | min km | max km | min tf s | max tf s | status (min/max) |")
        lines.append("|---|---|---|---|---|---|---|---|")
        keys = sorted({(s.h0, s.gamma0_deg, s.v0) for s in self.solutions}, key=lambda k: (k[0], -k[1], k[2]))
        for h, g, v in keys:
            smin, smax = self.lookup(v, g, h, "min"), self.lookup(v, g, h, "max")

            def f(s, attr, fmt):
                val = None if s is None or not s.converged else getattr(s, attr)
                return "-" if val is None else format(val, fmt)

            st = "/".join((s.status if s else "-") for s in (smin, smax))
            lines.append(f"| {h / 1e3:g} | {g:g} | {v:g} | {f(smin, 'downrange_km', '.1f')} | {f(smax, 'downrange_km', '.1f')} "
                         f"| {f(smin, 'tf', '.0f')} | {f(smax, 'tf', '.0f')} | {st} |")
        reasons = sorted({s.reason for s in self.solutions if s.status != "converged" and s.reason})
        if reasons:
            lines.append("\nWhy the other cases did not converge:\n")
            lines.extend(f"- {r}" for r in reasons)
        return "\n".join(lines)

    def thesis_comparison_markdown(self) -> str:
        """Our min/max downrange (deg) beside the thesis's Tables 8.1 / 8.6 where the grid matches.

        The thesis's tables are for its Ariane LFBB (its Shuttle never converged, sec. 8.1.2), so the
        comparison is made for the booster vehicles only."""
        lines = []
        if not self.vehicle.startswith("ariane"):
            return ""
        for title, objective, thesis in (("Table 8.1 (minimum downrange, deg)", "min", THESIS_TABLE_8_1_MIN_DEG),
                                         ("Table 8.6 (maximum downrange, deg)", "max", THESIS_TABLE_8_6_MAX_DEG)):
            have = any(self.lookup(v, g, 80e3, objective) for g in THESIS_GAMMA0_DEG for v in THESIS_V0)
            if not have:
                continue
            lines.append(f"#### {title}: ours / thesis\n")
            lines.append("| gamma0 (ours; thesis) | " + " | ".join(f"{v:g} m/s" for v in THESIS_V0) + " |")
            lines.append("|---|" + "---|" * len(THESIS_V0))
            for g in THESIS_GAMMA0_DEG:
                cells = []
                for j, v in enumerate(THESIS_V0):
                    s = self.lookup(v, g, 80e3, objective)
                    ours = "n/a" if s is None else (f"{s.downrange_deg:.4f}" if s.converged else s.status)
                    th = thesis[g][j]
                    cells.append(f"{ours} / {'-' if th is None else th}")
                lines.append(f"| {g:g}; {abs(g):g} | " + " | ".join(cells) + " |")
            lines.append("")
        return "\n".join(lines)

    def plot(self, out_dir: Path) -> list[Path]:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        g = self._axes()
        files = []
        for ih, h in enumerate(g["h0"]):
            fig, ax = plt.subplots(figsize=(7, 4.5))
            any_ok = False
            for ig, gam in enumerate(g["gamma"]):
                lo, hi = g["min"][ih, ig], g["max"][ih, ig]
                ok = ~np.isnan(lo) & ~np.isnan(hi)
                if not ok.any():
                    continue
                any_ok = True
                line, = ax.plot(g["v0"][ok], hi[ok], marker="o", label=f"gamma0 {gam:g} deg")
                ax.plot(g["v0"][ok], lo[ok], marker="s", color=line.get_color(), ls="--")
                ax.fill_between(g["v0"][ok], lo[ok], hi[ok], color=line.get_color(), alpha=0.15)
            if any_ok:
                ax.set_xscale("log")
                ax.legend(fontsize=8)
            else:
                ax.text(0.5, 0.5, "no entry state of this grid reaches a verified landing", ha="center",
                        va="center", transform=ax.transAxes)
            ax.set_xlabel("entry speed v0 (m/s)")
            ax.set_ylabel("downrange to the pad (km)")
            ax.set_title(f"{self.vehicle}: landable band (min dashed, max solid), h0 = {h / 1e3:g} km")
            ax.grid(True, which="both", alpha=0.3)
            fig.tight_layout()
            files.append(out_dir / f"envelope_h{h / 1e3:g}km.png")
            fig.savefig(files[-1], dpi=110)
            plt.close(fig)
            # footprint: landable region over entry speed x distance, one panel per flight-path angle
            n = len(g["gamma"])
            fig, axes = plt.subplots(1, n, figsize=(4 * n, 3.8), squeeze=False, sharey=True)
            for ig, gam in enumerate(g["gamma"]):
                ax = axes[0, ig]
                lo, hi = g["min"][ih, ig], g["max"][ih, ig]
                for iv, v0 in enumerate(g["v0"]):
                    if np.isnan(lo[iv]) or np.isnan(hi[iv]):
                        ax.plot([v0], [0], "x", color="red")
                        continue
                    ax.plot([v0, v0], [lo[iv], hi[iv]], lw=6, color="tab:green", solid_capstyle="butt")
                if np.all(g["v0"] > 0):
                    ax.set_xscale("log")
                ax.set_title(f"gamma0 {gam:g} deg")
                ax.set_xlabel("v0 (m/s)")
                ax.grid(True, alpha=0.3)
            axes[0, 0].set_ylabel("distance to pad (km)")
            fig.suptitle(f"{self.vehicle}: landable distances (green), no landing (red x)")
            fig.tight_layout()
            files.append(out_dir / f"footprint_h{h / 1e3:g}km.png")
            fig.savefig(files[-1], dpi=110)
            plt.close(fig)
        return files

    def plot_trajectories(self, out_dir: Path, picks: Sequence[tuple[float, float, float, str]] | None = None) -> list[Path]:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        conv = [s for s in self.solutions if s.converged and s.arrays]
        if picks is None:
            conv.sort(key=lambda s: (s.gamma0_deg, s.v0, s.objective))
            chosen = conv[:: max(1, len(conv) // 4)][:4]
        else:
            chosen = [s for p in picks if (s := self.lookup(*p)) is not None and s.converged]
        files = []
        for s in chosen:
            a = s.arrays
            t = a["t"]
            names = [k for k in a if k != "t"]
            n = len(names)
            cols = 3
            rows = int(math.ceil(n / cols))
            fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.8 * rows), squeeze=False)
            for i, k in enumerate(names):
                ax = axes[i // cols, i % cols]
                y = a[k]
                if k in ("gamma", "alpha", "Theta") or k.startswith("delta"):
                    y = np.degrees(y)
                    k = k + " (deg)"
                ax.plot(t, y)
                ax.set_title(k, fontsize=9)
                ax.grid(True, alpha=0.3)
            for j in range(n, rows * cols):
                axes[j // cols, j % cols].axis("off")
            fig.suptitle(f"{self.vehicle}: v0 {s.v0:g} m/s, gamma0 {s.gamma0_deg:g} deg, {s.objective} downrange "
                         f"{s.downrange_km:.1f} km")
            fig.tight_layout()
            files.append(out_dir / f"trajectory_v{s.v0:g}_g{s.gamma0_deg:g}_{s.objective}.png")
            fig.savefig(files[-1], dpi=100)
            plt.close(fig)
        return files

    def write_outputs(self, out_dir: Path) -> list[Path]:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        files = [out_dir / "envelope.csv"]
        self.to_csv(files[0])
        files += self.plot(out_dir)
        files += self.plot_trajectories(out_dir)
        report = [f"# Flight envelope: {self.vehicle}\n", self.summary_markdown(), ""]
        comp = self.thesis_comparison_markdown()
        if comp:
            report += ["## Beside the thesis (ch. 8)\n",
                       "The thesis's values are not reference answers (seed errata item 17): its Ariane solutions "
                       "used few nodes and failed its own feasibility and Bellman checks.\n", comp]
        ver = [s for s in self.solutions if s.converged]
        if ver:
            fe = [e for s in ver if (e := (s.verification.get("feasibility") or {}).get("downrange_rel_error")) is not None]
            be = [e for s in ver if (e := (s.verification.get("bellman") or {}).get("downrange_rel_error")) is not None]
            report.append("## Verification\n")
            report.append(f"- re-propagation (feasibility): {len(fe)} checked, max downrange error "
                          f"{(max(fe) * 100 if fe else float('nan')):.3f} %")
            report.append(f"- Bellman re-solve from about one third of the flight (an element boundary, the same "
                          f"elements): {len(be)} checked, max remaining-downrange error "
                          f"{(max(be) * 100 if be else float('nan')):.3f} %")
            report.append("- tolerances (envelope.downrange.settings): 1 % of the downrange or an absolute floor, "
                          "whichever is larger; each solution's `verification` holds its own numbers")
            report.append(f"- verified: {sum(s.verified for s in ver)} of {len(ver)} converged solutions\n")
        report.append("## Figures\n")
        report += [f"- `{f.name}`" for f in files if f.suffix == ".png"]
        (out_dir / "report.md").write_text("\n".join(report) + "\n")
        files.append(out_dir / "report.md")
        return files

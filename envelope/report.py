"""What an Envelope is written as: the tidy CSV, the markdown summary and report.md with its figures.

Every file goes into the folder asked for, through ``envelope.outputs`` (paths checked to lie under
it, written to a temporary file and renamed, normal permissions).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from envelope.outputs import path_under, write_text

COLUMNS = ("vehicle", "vehicle_hash", "h0_m", "gamma0_deg", "v0_mps", "objective", "status", "downrange_deg",
           "downrange_km", "tf_s", "final_mass_kg", "propellant_used_kg", "iterations", "solve_s", "verified",
           "feasibility_error", "bellman_error", "peak_load_factor_g", "peak_dynamic_pressure_kPa",
           "peak_heat_rate_kW_m2", "alpha_min_deg", "alpha_max_deg", "propellant_left_kg", "touchdown_attitude_deg",
           "touchdown_gamma_deg", "active_limits", "settings_hash", "reason")


def _scaled(value, factor):
    return None if value is None else value * factor


def flown_columns(s) -> dict:
    """The flown numbers of a Solution in the units of the CSV columns (None where not recorded)."""
    return {"peak_load_factor_g": s.peak_load_factor, "peak_dynamic_pressure_kPa": _scaled(s.peak_dynamic_pressure, 1e-3),
            "peak_heat_rate_kW_m2": _scaled(s.peak_heat_rate, 1e-3), "alpha_min_deg": s.alpha_min_deg,
            "alpha_max_deg": s.alpha_max_deg, "propellant_left_kg": s.propellant_left,
            "touchdown_attitude_deg": s.touchdown_attitude_deg, "touchdown_gamma_deg": s.touchdown_gamma_deg,
            "active_limits": " ".join(s.active_limits)}


def rows(env) -> list[dict]:
    """One dict per solve, keys ``COLUMNS``, ordered by h0, gamma0 (descending), v0, objective."""
    out = []
    for s in sorted(env.solutions, key=lambda s: (s.vehicle_hash, s.h0, -s.gamma0_deg, s.v0, s.objective)):
        ver = s.verification or {}
        out.append({
            "vehicle": s.vehicle, "vehicle_hash": s.vehicle_hash, "h0_m": s.h0, "gamma0_deg": s.gamma0_deg,
            "v0_mps": s.v0, "objective": s.objective, "status": s.status, "downrange_deg": s.downrange_deg,
            "downrange_km": s.downrange_km, "tf_s": s.tf, "final_mass_kg": s.final_mass,
            "propellant_used_kg": s.propellant_used, "iterations": s.iterations,
            "solve_s": round(s.solve_seconds, 3), "verified": s.verified,
            "feasibility_error": (ver.get("feasibility") or {}).get("downrange_rel_error"),
            "bellman_error": (ver.get("bellman") or {}).get("downrange_rel_error"),
            **flown_columns(s), "settings_hash": s.settings_hash, "reason": s.reason,
        })
    return out


def csv_text(table: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS)
    w.writeheader()
    for r in table:
        w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    return buf.getvalue()


def to_csv(env, path: str | Path | None = None) -> str:
    """The tidy table as CSV text (also written to ``path`` when given)."""
    text = csv_text(rows(env))
    if path is not None:
        write_text(path, text)
    return text


def _grid_text(env) -> str:
    n = env.grid_shape()
    return f"grid {n['v0']} v0 x {n['gamma0_deg']} gamma0 x {n['h0']} h0, {n['objective']} objective(s)"


def summary_markdown(env) -> str:
    """The counts, the timing and one table row per entry state (min and max side by side)."""
    c = env.counts()
    run = f"wall {env.wall_seconds:.1f} s" + (f" on {env.workers} worker(s)" if env.workers else "")
    if env.solved_now is not None:
        run += f" for the {env.solved_now} solves of this run ({len(env.solutions) - env.solved_now} from the store)"
    lines = [f"Solves: {len(env.solutions)} of vehicle hash {env.vehicle_hash[:12] or '-'} ({_grid_text(env)}) -- "
             f"converged {c['converged']} (verified {c['verified']}), infeasible {c['infeasible']}, "
             f"failed {c['failed']}; {run}\n"]
    if env.refinement:
        lines.append(bisection_line(env.refinement) + "\n")
    solve_times = [s.solve_seconds for s in env.solutions if s.status != "infeasible" or s.iterations]
    if solve_times:
        lines.append(f"Median solve {np.median(solve_times):.2f} s, max {np.max(solve_times):.2f} s, sum "
                     f"{np.sum(solve_times):.0f} s (IPOPT time of every solve of a case, as recorded in the store)\n")
    lines.append("| h0 km | gamma0 deg | v0 m/s | min km | max km | min tf s | max tf s | status (min/max) |")
    lines.append("|---|---|---|---|---|---|---|---|")
    keys = sorted({(s.h0, s.gamma0_deg, s.v0) for s in env.solutions}, key=lambda k: (k[0], -k[1], k[2]))
    for h, g, v in keys:
        smin, smax = env.lookup(v, g, h, "min"), env.lookup(v, g, h, "max")

        def f(s, attr, fmt):
            val = None if s is None or not s.converged else getattr(s, attr)
            return "-" if val is None else format(val, fmt)

        st = "/".join((s.status if s else "-") for s in (smin, smax))
        lines.append(f"| {h / 1e3:g} | {g:g} | {v:g} | {f(smin, 'downrange_km', '.1f')} | {f(smax, 'downrange_km', '.1f')} "
                     f"| {f(smin, 'tf', '.0f')} | {f(smax, 'tf', '.0f')} | {st} |")
    lines += limits_markdown(env)
    reasons = sorted({s.reason for s in env.solutions if s.status != "converged" and s.reason})
    if reasons:
        lines.append("\nWhy the other cases did not converge:\n")
        lines.extend(f"- {r}" for r in reasons)
    return "\n".join(lines)


def _fmt(value, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def limits_markdown(env) -> list[str]:
    """The limits as flown per converged solve (peaks, alpha range, propellant, touchdown, active limits)
    and the entry states lost to each limit (infeasible, by the limit that binds)."""
    conv = sorted((s for s in env.solutions if s.converged), key=lambda s: (s.h0, -s.gamma0_deg, s.v0, s.objective))
    if not conv and not any(s.status == "infeasible" for s in env.solutions):
        return []
    out = ["\n### Limits as flown (dense replay of the controls)\n",
           "| h0 km | gamma0 deg | v0 m/s | obj | n max g | qbar max kPa | heat max kW/m^2 | alpha deg | "
           "propellant left kg | touchdown attitude / gamma deg | active limits |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in conv:
        alpha = "-" if s.alpha_min_deg is None else f"{s.alpha_min_deg:.0f}..{s.alpha_max_deg:.0f}"
        out.append(f"| {s.h0 / 1e3:g} | {s.gamma0_deg:g} | {s.v0:g} | {s.objective} | {_fmt(s.peak_load_factor, '.2f')} "
                   f"| {_fmt(_scaled(s.peak_dynamic_pressure, 1e-3), '.1f')} | {_fmt(_scaled(s.peak_heat_rate, 1e-3), '.0f')} "
                   f"| {alpha} | {_fmt(s.propellant_left, '.0f')} | {_fmt(s.touchdown_attitude_deg, '.1f')} / "
                   f"{_fmt(s.touchdown_gamma_deg, '.1f')} | {' '.join(s.active_limits) or '-'} |")
    lost: dict[str, int] = {}
    for s in env.solutions:
        if s.status == "infeasible":
            key = str((s.verification or {}).get("binding", "other"))
            lost[key] = lost.get(key, 0) + 1
    if lost:
        out.append("\nEntry states (solves) infeasible, by what binds: "
                   + ", ".join(f"{k} {n}" for k, n in sorted(lost.items(), key=lambda kv: -kv[1])))
    return out


def bisection_line(refinement: dict) -> str:
    """One line on what the grid's bisection did (``generate(refine=...)``, ``envelope.bisection``)."""
    t, rounds = refinement["settings"], refinement["rounds"]
    added = [r["added"] for r in rounds if r["added"]]
    left = rounds[-1]["at_level_limit"] if rounds else 0
    return (f"Bisection (rel_tol {t['rel_tol']:g}, abs_tol_km {t['abs_tol_km']:g}, max_levels {t['max_levels']}): "
            f"{refinement['base_points']} grid states + {sum(added)} bisected ({' + '.join(map(str, added)) or 'none'} "
            f"in {len(added)} round(s)); {left} neighbouring pair(s) still differ at the level limit")


def _verification_markdown(env) -> list[str]:
    ver = [s for s in env.solutions if s.converged]
    if not ver:
        return []
    fe = [e for s in ver if (e := (s.verification.get("feasibility") or {}).get("downrange_rel_error")) is not None]
    be = [e for s in ver if (e := (s.verification.get("bellman") or {}).get("downrange_rel_error")) is not None]
    return ["## Verification\n",
            f"- re-propagation (feasibility): {len(fe)} checked, max downrange error "
            f"{(max(fe) * 100 if fe else float('nan')):.3f} %",
            f"- Bellman re-solve from about one third of the flight (an element boundary, the same "
            f"elements): {len(be)} checked, max remaining-downrange error "
            f"{(max(be) * 100 if be else float('nan')):.3f} %",
            "- tolerances (envelope.downrange.settings): 1 % of the downrange or an absolute floor, "
            "whichever is larger; each solution's `verification` holds its own numbers",
            f"- verified: {sum(s.verified for s in ver)} of {len(ver)} converged solutions\n"]


def best_answers_markdown(env) -> list[str]:
    """Issue 14: the portfolio of starts of each solve, the sweep's improvement pass and the physical
    consistency checks (``envelope.downrange.portfolio``, ``envelope.improve``, ``envelope.consistency``)."""
    from envelope import consistency, improve

    ports = [p for s in env.solutions if (p := s.verification.get("portfolio_of_first_solve")
                                          or s.verification.get("portfolio"))]
    lines = ["## Best answers: starts, improvement, consistency\n"]
    if ports:
        starts = [len(p["starts"]) for p in ports]
        multi = [p for p in ports if len(p.get("optima_deg") or []) > 1]
        spread = max((p.get("spread") or 0.0) for p in ports)
        lines.append(f"- portfolio of starts: {len(ports)} solve(s), median {np.median(starts):g} start(s) per "
                     f"solve; {len(multi)} found more than one verified local optimum (largest spread "
                     f"{100 * spread:.1f} %)")
    lines += improve.summary_markdown(env.solutions)
    lines.append("- physical consistency (docs/optimal-control.md, \"Consistency checks\"):")
    lines += ["  " + line for line in consistency.summary_markdown(consistency.check(env.solutions))]
    return lines + [""]


#: What the report says about the contour figures.
CONTOUR_NOTE = ("`contour_h*`: min and max downrange over entry speed and angle per entry altitude, as "
                "`Envelope.contains` interpolates them (linear on the triangulation of the solved entry states "
                "in ln v0, gamma0, h0); hatched where no solved neighbour has a verified landing, cross-hatched "
                "between states with and without one (uncertain), blank outside the solved states.\n")


def write_outputs(env, out_dir: str | Path) -> list[Path]:
    """envelope.csv, the band / footprint / trajectory figures and report.md, all under ``out_dir``."""
    from envelope.figures import plot, plot_trajectories
    from envelope.thesis import THESIS_NOTE, comparison_markdown

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [path_under(out_dir, "envelope.csv")]
    to_csv(env, files[0])
    files += plot(env, out_dir)
    files += plot_trajectories(env, out_dir)
    report = [f"# Flight envelope: {env.vehicle}\n", summary_markdown(env), ""]
    comp = comparison_markdown(env)
    if comp:
        report += ["## Beside the thesis (ch. 8)\n", THESIS_NOTE, comp]
    report += _verification_markdown(env)
    report += best_answers_markdown(env)
    report.append("## Figures\n")
    report.append(CONTOUR_NOTE)
    report += [f"- `{f.name}`" for f in files if f.suffix == ".png"]
    files.append(write_text(path_under(out_dir, "report.md"), "\n".join(report) + "\n"))
    return files

"""Trim formulations of the glider measured side by side (issue 13 item 2; docs/optimal-control.md).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_trim_formulations.py [--cases 5000,0,max 1000,0,max ...]

(a) "moment" (the default, ``SolverSettings.trim``): the pitching moment about the centre of gravity is a
    path equality on the flap states, qbar Cm(M, alpha, delta_in, delta_out) / 1 kPa = 0, at the
    collocation and interior check points; alpha and both elevon groups stay rate-driven states.
(b) trimmed tables: ``aerokit.trim`` (ganged elevons, least-drag root) on the solver's table grid gives
    CL_trim, CD_trim and delta_trim over Mach x alpha; the vehicle flies a clean surrogate of CL_trim,
    CD_trim (Cm = 0, no flap states) and a path constraint keeps it inside the trimmable band:
    margin(M, alpha) >= MARGIN_DEG, margin the deflection left to the nearer limit where the point trims
    and -100 |Cm residual| (deg-equivalent) where it does not, a C2 surrogate of that table.

Per case and formulation: IPOPT status and iterations of the first mesh and of the refinement, seconds,
downrange, the limit check of the dense replay, and for (b) the trim error when its answer is flown with
the full surrogate at its tabulated deflection (|Cm| there: what the table hides between its nodes).
Both run the same pipeline (simulated-descent guess, refinement, replay; no Bellman re-solve).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
import tomllib
from importlib import resources

import numpy as np
from scipy.interpolate import RegularGridInterpolator

import aerokit
from aerokit.table import CoefficientTable
from aerokit.vehicle import vehicle_from_dict
from envelope.aero import AeroModel
from envelope.atmosphere import get_atmosphere
from envelope.collocation import Constraint
from envelope.downrange import problems
from envelope.downrange.guess import simulated_guess
from envelope.downrange.settings import SolverSettings
from envelope.downrange.solution_checks import verify_result

#: least deflection margin inside the trimmable band flown by (b) [deg]
MARGIN_DEG = 0.5


def trimmed_models(vehicle, table):
    """(trimmed surface, margin surface (in its CL slot), the TrimTable)."""
    tt = aerokit.trim(vehicle, table=table)
    lo, hi = tt.limits_deg
    margin = np.where(tt.trimmable, np.minimum(tt.delta_trim_deg - lo, hi - tt.delta_trim_deg),
                      -100.0 * np.abs(tt.Cm_residual))
    zero = np.zeros_like(tt.CL_trim)[..., None]
    grid = dict(mach=tt.mach, alpha_deg=tt.alpha_deg, delta_deg=np.zeros(1))
    surface = AeroModel.from_table(CoefficientTable(**grid, CL=tt.CL_trim[..., None], CD=tt.CD_trim[..., None], Cm=zero))
    band = AeroModel.from_table(CoefficientTable(**grid, CL=margin[..., None], CD=zero, Cm=zero))
    return surface, band, tt


class TrimmedTableProblem(problems.DownrangeProblem):
    """The glider on trimmed tables: (b) of the module docstring."""

    band = None

    def _ocp(self):
        ocp = super()._ocp()
        out = {n: i for i, n in enumerate(self.dynamics.output_names)}
        pm, band = np.asarray(self.p_model), self.band

        def inside(x, u, p):
            y = self.dynamics.output_rhs(x[:self.n_phys], x[self.n_phys:self.n_phys + 1], pm)
            return band.evaluate(y[out["mach"]], y[out["alpha"]], np.zeros(1))[0]
        return dataclasses.replace(ocp, path=tuple(ocp.path) + (Constraint("trim_band", inside, lower=MARGIN_DEG,
                                                                             scale=10.0),))


def flapless(name: str):
    data = tomllib.loads(resources.files("aerokit.vehicles").joinpath(f"{name}.toml").read_text())
    data.pop("flaps", None)
    return vehicle_from_dict(data, source="bench_trim_formulations")


def run_case(prob, v0, gamma0, objective):
    x0 = prob.entry_state(v0, math.radians(gamma0), 80e3)
    h_max = 80e3 + float(prob.settings.altitude_margin)
    params = prob.parameters(x0, objective, h_max)
    t0 = time.perf_counter()
    res = prob.solve(params, simulated_guess(prob, x0))
    out = {"first": res.status, "first_iterations": int(res.iterations)}
    if res.success:
        res, tr, hist = prob.refine(params, res)
        out["refine_iterations"] = int(sum(h.get("iterations", 0) for h in hist))
        out["seconds"] = time.perf_counter() - t0
        out["downrange_deg"] = math.degrees(res.x[3, -1] - res.x[3, 0])
        ver = verify_result(prob, res, objective, h_max, with_bellman=False, transcription=tr)
        out["replay_passed"] = bool(ver["feasibility"]["passed"])
        out["limits_failed"] = ver["limits"].get("failed")
        out["result"], out["replay"] = res, ver
    else:
        out["seconds"] = time.perf_counter() - t0
    return out


def flown_trim_error(tt, full_aero, res, n=2000):
    """|Cm| of the full surrogate at (b)'s answer flown at the tabulated trim deflection (dense samples)."""
    t = np.linspace(0.0, res.t_final, n)
    X = res.states_at(t)
    sound = np.asarray(get_atmosphere(None)(X[2]).a, dtype=float).reshape(-1)
    mach, alpha = X[0] / sound, X[4]
    delta = RegularGridInterpolator((tt.mach, tt.alpha_deg), tt.delta_trim_deg, bounds_error=False, fill_value=None)(
        np.column_stack([mach, np.degrees(alpha)]))
    return float(np.abs(full_aero(mach, alpha, np.radians(delta)).Cm).max())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", nargs="+", default=["5000,0,max", "1000,0,max", "5000,0,min"])
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    v = aerokit.load_vehicle("shuttle")
    s_a = SolverSettings.for_vehicle(v)
    full = problems.aero_for(v, s_a)
    table = aerokit.build_table(v, alpha_deg=np.linspace(*s_a.table_alpha_deg[:2], int(s_a.table_alpha_deg[2])))
    t0 = time.perf_counter()
    surface, band, tt = trimmed_models(v, table)
    print(f"(b) trimmed tables built in {time.perf_counter() - t0:.1f} s "
          f"({int(tt.trimmable.sum())} of {tt.trimmable.size} nodes trimmable)", flush=True)
    prob_a = problems.DownrangeProblem(v, s_a, full)
    vb = flapless("shuttle")
    TrimmedTableProblem.band = band
    prob_b = TrimmedTableProblem(vb, SolverSettings.for_vehicle(vb), surface)
    rows = []
    for case in args.cases:
        v0, g0, obj = case.split(",")
        for label, prob in (("a moment", prob_a), ("b tables", prob_b)):
            r = run_case(prob, float(v0), float(g0), obj)
            if label.startswith("b") and "result" in r:
                r["flown_trim_Cm_max"] = flown_trim_error(tt, full, r["result"])
            r.pop("result", None)
            r.pop("replay", None)
            rows.append({"case": case, "formulation": label, **r})
            print(json.dumps(rows[-1], default=str), flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

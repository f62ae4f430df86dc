"""``solve_downrange``: one entry state, one objective, one honest ``Solution``.

The path of a solve: the inputs are checked; the settings typed (``settings``); the physical
pre-check may prove infeasibility without IPOPT (``precheck``); otherwise an ``Attempt`` on the
configured mesh (and, when it gives no verified answer, one per fallback mesh) fetches the cached NLP
(``problems.cache``), sets the entry state and objective sign as NLP parameters, solves from the
guesses (``guess``), refines the mesh, verifies the answer (``solution_checks``: replay, Bellman,
path, limits) and repairs it once when Bellman finds a better tail.  The starts are a portfolio
(``portfolio``): the best verified attempt wins; every attempt's work is counted.  An entry state no
start solves, from which at least ``CONFIRMING_STARTS`` different starts end in IPOPT's local
infeasibility, is "infeasible", naming the limit that binds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from envelope.collocation import collocation_error
from envelope.downrange import path_limits, problems
from envelope.downrange.guess import neighbour_guess, neighbour_is_near, simulated_guess, spliced_guess
from envelope.downrange.precheck import precheck
from envelope.downrange.problems import aero_for
from aerokit import resolve_vehicle
from envelope.downrange.settings import SolverSettings
from envelope.downrange.solution_checks import verify_result
from envelope.entry_limits import check_entry
from envelope.solution import Solution

#: IPOPT statuses reported as "infeasible" (local infeasibility, not a proof).
INFEASIBLE_STATUSES = ("Infeasible_Problem_Detected",)
#: The checks of a verification, in the order a failure names them.
CHECKS = ("feasibility", "bellman", "path", "limits")
#: The starts that may confirm IPOPT's local infeasibility (``Attempt._first_solve``): at least two
#: different guesses must both end in it for the entry state to be reported infeasible.
CONFIRMING_STARTS = 2


def solve_downrange(vehicle, v0: float, gamma0_deg: float, h0: float = 80e3, objective: str = "max", *,
                    guess: dict | None = None, settings: dict | None = None, model: str | None = None,
                    aero=None, verify: bool = True) -> Solution:
    """Minimum or maximum downrange from an entry state to a landing (module docstring).

    vehicle:    built-in name, TOML path or ``aerokit.Vehicle``.
    v0, gamma0_deg, h0: entry speed [m/s], flight-path angle [deg, positive up: entries are negative,
                -90 is straight down], altitude [m].
    objective:  "max" or "min" (theta(tf) - theta(0)).
    guess:      node arrays of a neighbouring ``Solution`` ("t", states, controls), for continuation.
    settings:   overrides / full dict from ``solver_settings`` (derived keys are recomputed).
    model:      dynamics model override ("point-mass" or "pitch" for a glider).
    aero:       aerodynamic model override (tests use ``envelope.aero.analytic`` models); default the
                vehicle's AeroModel.
    verify:     run the verification (default True; without it a converged IPOPT run is reported as
                "failed" with reason "not verified", never as "converged").
    """
    v = resolve_vehicle(vehicle)
    check_entry(v0, gamma0_deg, h0, objective)
    overrides = dict(settings or {})
    if model is not None:
        overrides["model"] = model
    s = SolverSettings.for_vehicle(v, **overrides)
    aero_model = aero if aero is not None else aero_for(v, s)
    t_hash = getattr(aero_model, "table_hash", problems.aero_key(aero_model)[:64])
    entry = Entry(float(v0), float(gamma0_deg), float(h0), objective)
    base = dict(vehicle=v.name, v0=entry.v0, gamma0_deg=entry.gamma0_deg, h0=entry.h0, objective=objective,
                vehicle_hash=v.hash, table_hash=t_hash, planet_radius=float(s.planet_radius), model=s.model,
                settings=s.store_key())
    # ---- physical pre-check (no NLP, no IPOPT) -------------------------------------------------------
    from envelope.atmosphere import get_atmosphere
    from envelope.planet import Planet

    planet = Planet(radius=float(s.planet_radius), mu=float(s.planet_mu))
    ok, reason, numbers = precheck(v, aero_model, get_atmosphere(s.atmosphere), planet, entry.v0, entry.h0,
                                   entry.gamma0_deg)
    if not ok:
        return Solution(status="infeasible", reason=f"pre-check: {reason}",
                        verification={"precheck": numbers, "binding": numbers.get("binding", "pre-check")}, **base)
    from envelope.downrange.portfolio import solve_portfolio  # the starts (issue 14); it imports Attempt

    return solve_portfolio(v, s, aero_model, entry, guess, base, numbers, verify)


@dataclass(frozen=True)
class Entry:
    """The entry state and objective of one solve (SI, gamma0 in degrees as given)."""

    v0: float
    gamma0_deg: float
    h0: float
    objective: str


def _arrays(res) -> dict:
    out = {"t": np.asarray(res.t, dtype=float)}
    for i, n in enumerate(res.state_names):
        out[n] = np.asarray(res.x[i], dtype=float)
    u0 = res.controls_at(np.array([0.0]))[:, 0]
    for i, n in enumerate(res.control_names):
        out[n] = np.concatenate([[u0[i]], res.u[i]])
    return out


def _active(res) -> list[str]:
    out = []
    for a in res.active_bounds:
        t = a.times
        span = f"t={t[0]:.4g} s" if t.size == 1 else f"{t.size} points in t=[{t.min():.4g}, {t.max():.4g}] s"
        out.append(f"{a.kind} {a.name} at {a.side} bound ({span})")
    return out


def _failed_checks(ver: dict) -> list[str]:
    return [k for k in CHECKS if k in ver and not ver[k]["passed"]]


#: the checks made on the open-loop replay: their failure is the collocation error of under-resolved elements
REPLAY_CHECKS = ("feasibility", "limits")


def refines_after_failure(ver: dict, refine: str) -> bool:
    """Whether a failed verification refines the mesh further: always with ``refine="on-failure"``; with
    "always" (rounds done before verifying) when the replay failed.  Measured (ariane-lfbb 1000 m/s -30 deg
    max, limits on, docs/results/limits.md): the replay left the optimum in the one element whose
    collocation residual the two rounds had left at 0.11-0.14 (55-70x ``refine_tol``), by 19 m/s there
    and 450 kg of propellant, and so broke the load factor, glide slope and reserve; the optimum's own
    polynomials kept every limit between the nodes."""
    return refine == "on-failure" or (refine == "always" and any(k in _failed_checks(ver) for k in REPLAY_CHECKS))


def _failure_text(ver: dict) -> str:
    """The failed checks, the limit check naming the limits it failed (e.g. "limits (load_factor)")."""
    return ", ".join(f"limits ({', '.join(ver['limits'].get('failed', []))})" if k == "limits" else k
                     for k in _failed_checks(ver))


#: constraint families ranked at IPOPT's last point when a start ends infeasible (``_binding``)
WORST_ROWS = 40


def _binding(worst: list[dict]) -> str:
    """What binds in an infeasible problem: the limits whose rows are at or beyond their bounds at IPOPT's
    last point (the point of least infeasibility), largest violation first, joined by "+" (e.g.
    "load_factor+dynamic_pressure": the landing is out of reach with those limits held; the violated rows
    themselves are usually the landing condition).  Without a limit row there: "other (<largest row>)"."""
    limits = set(path_limits.PATH_ROWS) | {"trim"} | set(path_limits.BOUNDARY_ROWS)
    names = list(dict.fromkeys(w["constraint"] for w in worst if w["constraint"] in limits))
    if names:
        return "+".join(names)
    return f"other ({worst[0]['constraint']})" if worst else "other"


def _tried(attempts: list[dict]) -> str:
    return ", ".join(f"{a['guess']}: {a['status']} after {a['iterations']} iterations" for a in attempts)


def _named(worst: list[dict]) -> str:
    return "; largest violation " + ", ".join(f"{w['constraint']} ({w['violation']:.3g})" for w in worst[:2]) \
        if worst else ""


def infeasible_reason(binds: str, attempts: list[dict], worst: list[dict]) -> str:
    """The reason of an entry state IPOPT finds locally infeasible from the starts in ``attempts``
    ({"guess", "status", "iterations"}), naming what binds and the largest violations ``worst``."""
    n = sum(a["status"] in INFEASIBLE_STATUSES for a in attempts)
    return (f"{binds}: IPOPT reports local infeasibility from {n} different starts (not a proof; "
            f"{_tried(attempts)}){_named(worst)}")


class Attempt:
    """One solve of the downrange problem on the mesh of ``settings`` (``solve_downrange``): the first
    solve from the guesses, mesh refinement, verification with Bellman repairs.  The IPOPT work of
    every solve accumulates in ``iterations`` and ``solve_seconds``; ``run`` returns the Solution."""

    def __init__(self, vehicle, settings: SolverSettings, aero, entry: Entry, guess, base: dict, precheck: dict):
        self.vehicle, self.settings, self.aero, self.entry = vehicle, settings, aero, entry
        self.guess, self.base, self.precheck = guess, base, precheck
        self.iterations, self.solve_seconds = 0, 0.0
        self.refinement: list = []

    # ---- the steps -------------------------------------------------------------------------------------
    def run(self, verify: bool) -> Solution:
        """Solve, refine, verify (see the class docstring); the NLP is fetched from the cache here."""
        t_start = time.perf_counter()
        s = self.settings
        self.problem, built = problems.cache.fetch(self.vehicle, s, self.aero)
        self.build_seconds = self.problem.build_seconds if built else 0.0
        e = self.entry
        self.x0 = self.problem.entry_state(e.v0, math.radians(e.gamma0_deg), e.h0)
        self.h_max = e.h0 + float(s.altitude_margin)
        self.params = self.problem.parameters(self.x0, e.objective, self.h_max)
        res, attempts = self._first_solve()
        self.numbers = {"precheck": self.precheck, "attempts": attempts, "mesh_cluster_ends": s.mesh_cluster_ends}
        if not res.success:
            return self._not_converged(res, attempts)
        tr = self.problem.transcription
        if s.refine == "always":
            res, tr = self._refine(res)
        if not verify:
            return self._solution("failed", "IPOPT converged; not verified (verify=False)", self._numbers_of(res), res)
        tv = time.perf_counter()
        res, ver = self._verify_and_repair(res, tr)
        if not ver["passed"] and refines_after_failure(ver, s.refine):
            res_r, tr_r = self._refine(res, tr)
            if tr_r is not tr:  # a refined mesh was solved: verify that one instead
                first_failed = _failed_checks(ver)
                res, tr = res_r, tr_r
                res, ver = self._verify_and_repair(res, tr)
                ver["refined_after_failed"] = first_failed
        if not self.refinement:
            self.refinement.append({"n_elements": int(tr.n_elements),
                                    "max_error": float(collocation_error(tr, res).max()), "refined": False})
        ver.update(self._numbers_of(res))
        ver["mesh_cluster_ends"] = s.mesh_cluster_ends
        ver["seconds"] = time.perf_counter() - tv
        ver["total_seconds"] = time.perf_counter() - t_start
        if ver["passed"]:
            return self._solution("converged", f"IPOPT {res.status}; verified", ver, res)
        return self._solution("failed", f"IPOPT {res.status} but verification failed: {_failure_text(ver)}", ver, res)

    def _first_solve(self):
        """(result, attempts): the neighbour guess (when given) and the simulated descent, the near one
        first; stops at the first success."""
        prob, e = self.problem, self.entry
        ng = neighbour_guess(prob, self.guess, self.x0) if self.guess is not None else None
        order = [("neighbour", lambda: ng), ("simulated descent", lambda: simulated_guess(prob, self.x0))]
        if ng is not None and not neighbour_is_near(prob, self.guess, self.x0, e.objective):
            order.reverse()  # a far neighbour is a worse start than the simulated descent (measured)
        # a second, different start confirms (or refutes) IPOPT's local infeasibility
        order.append(("alternative descent", lambda: simulated_guess(prob, self.x0, variant="alternative")))
        res, attempts = None, []
        for label, make in order:
            if label == "alternative descent" and not (attempts and all(a["status"] in INFEASIBLE_STATUSES
                                                                          for a in attempts)):
                break  # only to confirm an infeasibility; every start tried converged or failed otherwise
            g = make()
            if g is None:
                continue
            r = self._solve(self.params, g, expect_infeasible=label == "alternative descent")
            attempts.append({"guess": label, "status": r.status, "iterations": int(r.iterations),
                             "solve_seconds": float(r.solve_seconds)})
            if res is None or r.success or (not res.success and r.status in INFEASIBLE_STATUSES):
                res = r
            if r.success:
                break
        return res, attempts

    def _solve(self, params, guess, transcription=None, expect_infeasible=False):
        r = self.problem.solve(params, guess, transcription, expect_infeasible=expect_infeasible)
        self.iterations += int(r.iterations)
        self.solve_seconds += float(r.solve_seconds)
        return r

    def _refine(self, res, transcription=None):
        """``DownrangeProblem.refine`` of res (solved on ``transcription``), its rounds recorded and counted."""
        r2, tr2, hist = self.problem.refine(self.params, res, transcription)
        self.refinement.extend(hist)
        for h in hist:
            self.iterations += int(h.get("iterations", 0))
            self.solve_seconds += float(h.get("solve_seconds", 0.0))
        return r2, tr2

    def _verify_and_repair(self, r, tr):
        """Verification of r; when Bellman's re-solve finds a better tail, the whole problem re-solved
        from the head joined to that tail and verified again (``bellman_repairs`` times at most)."""
        prob, objective = self.problem, self.entry.objective
        ith = prob.state_names.index("theta")
        keep: list = []
        ver = verify_result(prob, r, objective, self.h_max, transcription=tr, keep=keep)
        repairs = []
        for _ in range(int(self.settings.bellman_repairs)):
            b = ver.get("bellman") or {}
            if ver["passed"] or b.get("passed", True) or not keep or not keep[-1].success:
                break
            gain = b["remaining_downrange_resolve_m"] - b["remaining_downrange_opt_m"]
            if (gain if objective == "max" else -gain) <= 0.0:
                break  # the re-solve found a worse tail: another local optimum, not an improvement
            r3 = self._solve(self.params, spliced_guess(r, keep[-1], b["t1"]), tr)
            dr_new = (r3.x[ith, -1] - r3.x[ith, 0]) if r3.success else None
            dr_old = r.x[ith, -1] - r.x[ith, 0]
            repairs.append({"status": r3.status, "iterations": int(r3.iterations),
                            "solve_seconds": float(r3.solve_seconds), "downrange_before_deg": math.degrees(dr_old),
                            "downrange_after_deg": None if dr_new is None else math.degrees(dr_new)})
            if dr_new is None or not ((dr_new > dr_old) if objective == "max" else (dr_new < dr_old)):
                break
            r, keep = r3, []
            ver = verify_result(prob, r, objective, self.h_max, transcription=tr, keep=keep)
        if repairs:
            ver["bellman_repairs"] = repairs
        return r, ver

    # ---- the Solution ----------------------------------------------------------------------------------
    def _numbers_of(self, res) -> dict:
        return dict(self.numbers, refinement=self.refinement, mesh=[float(x) for x in res.mesh])

    def _not_converged(self, res, attempts) -> Solution:
        worst = self._worst_constraints(res)
        self.numbers["largest_violations"] = worst[:8]
        infeasible = [a for a in attempts if a["status"] in INFEASIBLE_STATUSES]
        if infeasible:  # what binds, for this start's record and for a portfolio confirming it
            self.numbers["binding"] = _binding(worst)
        if len(infeasible) >= CONFIRMING_STARTS:
            return self._solution("infeasible", infeasible_reason(self.numbers["binding"], attempts, worst),
                                  self.numbers, res, trajectory=False)
        return self._solution("failed", f"IPOPT did not converge ({_tried(attempts)}){_named(worst)}", self.numbers,
                              res, trajectory=False)

    def _worst_constraints(self, res) -> list[dict]:
        """The constraints of largest scaled violation at IPOPT's last point (the limit rows named by
        their limit): what binds when a start ends infeasible."""
        tr = self.problem.transcription
        if res.z.size != tr.layout.n_z:
            return []
        g = np.asarray(tr.nlp.constraints(res.z, res.parameters)).reshape(-1)
        out = []
        for block, name, where, viol in tr.layout.worst_rows(g, WORST_ROWS):
            out.append({"constraint": self.problem.row_name(name), "block": block, "where": int(where),
                        "violation": float(viol)})
        return out

    def _solution(self, status, reason, verification, res, trajectory=True) -> Solution:
        """The Solution of result ``res`` (with its trajectory fields unless ``trajectory`` is False)."""
        fields = {}
        flown = verification.get("flown") if isinstance(verification, dict) else None
        if flown:
            fields.update(flown)
            fields["active_limits"] = list((verification.get("limits") or {}).get("active", []))
        if trajectory:
            prob, ith = self.problem, self.problem.state_names.index("theta")
            mass = float(self.vehicle.mass.mass)
            m0 = float(self.x0[prob.state_names.index("m")]) if "m" in prob.state_names else mass
            mf = float(res.final("m")) if "m" in prob.state_names else mass
            fields.update(downrange_deg=math.degrees(res.x[ith, -1] - res.x[ith, 0]), tf=float(res.t_final),
                          final_mass=mf, propellant_used=m0 - mf, arrays=_arrays(res))
        return Solution(status=status, reason=reason, verification=verification, iterations=self.iterations,
                        solve_seconds=self.solve_seconds, build_seconds=self.build_seconds,
                        active_bounds=_active(res), **fields, **self.base)

"""Verification of every converged downrange solution (thesis ch. 9, done properly).

1. Feasibility (thesis 9.1): the optimal controls, interpolated exactly as the transcription defines
   them (the booster's throttle and attitude, the glider's angle of attack and every flap deflection
   are states of the NLP, replayed on their state polynomials, see ``envelope.collocation.result``),
   saturated at their bounds, are re-propagated through the problem's own dynamics Function (same
   aero, atmosphere, planet), element by element from the state vector reached (the polynomials have
   kinks at element boundaries; restarting the integrator there avoids stepping across them).  The
   replay is compiled (``envelope.collocation.replay``): the control law (per-element polynomial
   coefficients) and the right-hand side are one CasADi Function integrated by CVODES; measured on a
   booster and a glider optimum (1000 m/s, -30 deg, max; 110 and 76 elements), 45x and 31x faster
   than the numpy control law under ``envelope.simulate.propagate`` it replaced, the final downrange
   within 7 cm and 3 mm of the old replay's (docs/optimal-control.md, "Speed").  The same replay,
   sampled on an output grid of SAMPLES_PER_ELEMENT + 1 times per element with the dynamics' outputs
   there (load factor, dynamic pressure, heat rate, Mach, alpha), is the dense replay the vehicle
   limits are checked on (``dense_replay``, ``limits_check``).
   Passed when the final downrange agrees within ``feasibility_downrange_rtol`` (1 %) of the optimal
   downrange or within ``downrange_abs_tol_m`` (500 m = 0.0045 deg, below the last digit of the
   thesis tables), whichever is larger -- a zero-downrange vertical fall cannot be judged by a 0/0
   ratio -- and the propagated state at tf is a landing: altitude within ``landing_altitude_tol``
   (150 m) of the ground and speed within ``landing_speed_tol`` (5 m/s) of V_land.  Measured on
   ariane-lfbb (v0 100 / 1000 m/s, -30 deg, refined mesh): downrange errors 0.2-0.8 %, touchdown
   altitude errors 3-113 m after 220-1300 s of open-loop flight.  An open-loop
   replay of a landing burn amplifies the collocation error (the vertical channel is unstable: a
   thrust-to-weight above 1 against gravity); these tolerances say how close the replay must come.
2. Bellman (thesis 9.2): the problem re-solved from the optimal state at the element boundary
   nearest ``bellman_fraction`` (1/3) of the flight, with the same objective and altitude cap, on the
   same elements for the remaining flight (the mesh restricted to [t1, tf]; tf free again), started
   from the original tail, must give the same remaining downrange within ``bellman_downrange_rtol``
   (1 %, or the same absolute tolerance).
   A failure means that the original solution is not optimal (the re-solve found a better tail) or
   that the re-solve stopped in another local optimum; both are reported, never hidden.
3. Path: the state polynomials on a dense re-sampling (20 points per element) keep
   h >= -path_altitude_tol (the ground: 5 m), h <= h_max + path_cap_tol (the no-skip cap, a modelling
   bound of thesis 7.3.3, not a physical limit: 100 m, 0.1 % of its height -- a skip rises tens of km;
   measured, a 5000 m/s booster gliding along the cap overshoots it by 13 m between nodes even with
   the interior check points) and the bounds of the physical states
   (u >= 0 forward motion, m >= structural mass, V >= speed_min, |gamma| <= bound) within small
   tolerances (``state_tol`` below).  Actuator states and rate controls are reported
   (``actuator_overshoot``) but not judged: their polynomials may overshoot between nodes, and the
   replay (item 1) applies the saturated values, so their effect is inside the feasibility check.
"""

from __future__ import annotations

import math
import threading
import weakref

import casadi as ca
import numpy as np

from envelope.collocation import Guess, OCPResult
from envelope.collocation.replay import ElementReplay, driving_coefficients
from envelope.downrange import path_limits
from envelope.simulate import ATOL_DEFAULT

SAMPLES_PER_ELEMENT = 20


class ReplayDiverged(RuntimeError):
    """The open-loop replay went far off the optimal trajectory (e.g. deep below ground)."""


#: Compiled replays per (problem, degree, attitude rule, rtol); a problem is built once per process and
#: kept by ``problems.cache``, so its replay is compiled once too.
_REPLAYS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_REPLAYS_LOCK = threading.Lock()


def _replay_for(problem, degree: int, hold_alpha: bool, rtol: float) -> ElementReplay:
    """The compiled replay of ``problem`` (module docstring, item 1): the dynamics' own Function driven
    by the actuator-state polynomials saturated at their bounds; with ``hold_alpha`` the attitude
    keeps the optimal angle of attack (Theta + atan2(w, u) - atan2(w_opt, u_opt))."""
    key = (int(degree), hold_alpha, float(rtol))
    with _REPLAYS_LOCK:
        per = _REPLAYS.setdefault(problem, {})
        if key not in per:
            per[key] = _build_replay(problem, *key)
        return per[key]


def _build_replay(problem, degree: int, hold_alpha: bool, rtol: float) -> ElementReplay:
    b = problem.bounds()
    lo = ca.DM([b[c][0] for c in problem.actuator_names])
    hi = ca.DM([b[c][1] for c in problem.actuator_names])
    n_act = len(problem.actuator_names)
    i_theta = problem.dynamics.control_names.index("Theta") if hold_alpha else -1

    def law(x, a):
        c = ca.fmin(ca.fmax(a[:n_act], lo), hi)
        if hold_alpha:  # a[n_act], a[n_act + 1]: the optimal u, w
            shift = ca.atan2(x[1], x[0]) - ca.atan2(a[n_act + 1], a[n_act])
            c = ca.vertcat(c[:i_theta], c[i_theta] + shift, c[i_theta + 1:])
        return c
    atol = [ATOL_DEFAULT.get(n, 1e-8) for n in problem.phys_state_names]
    return ElementReplay(problem.dynamics.f, degree, n_act + (2 if hold_alpha else 0),
                         problem.dynamics.p0, law=law, atol=atol, rtol=rtol)


def repropagate(problem, res: OCPResult, rtol: float = 1e-8, attitude: str = "Theta", method: str = "cvodes",
                dense: list | None = None):
    """Replay the optimal controls through the problem's own dynamics (module docstring, item 1;
    ``envelope.collocation.replay``; ``method``: "cvodes" or a ``solve_ivp`` method).

    Returns (t, X): the element-boundary times and the propagated states there (n_x, n_el + 1).  With a
    list ``dense``, each element's replay is appended to it sampled at SAMPLES_PER_ELEMENT + 1 equally
    spaced times: (times, states (n_phys, k), the dynamics' inputs (n_u, k)); ``dense_replay``."""
    mesh, tf = np.asarray(res.mesh, dtype=float), float(res.t_final)
    n, ih = problem.n_phys, problem.phys_state_names.index("h")
    hold_alpha = problem.model == "local-horizontal" and attitude == "alpha"
    rows = [problem.state_names.index(c) for c in problem.actuator_names] + ([0, 1] if hold_alpha else [])
    replay = _replay_for(problem, res.degree, hold_alpha, rtol)
    A = driving_coefficients(res.x[rows], res.degree)
    durations = np.diff(mesh) * tf
    t = mesh * tf

    def entering(i, x):
        if problem.model == "local-horizontal" and math.hypot(x[0], x[1]) <= 0.0:
            x[1] = -1e-6  # the flow angle atan2(w, u) needs V > 0
        if not (x[ih] >= -4000.0):
            raise ReplayDiverged(f"the replay left the trajectory: altitude {x[ih]:.0f} m at t = {t[i]:.1f} s")
        return x

    if dense is None:
        return t, replay.run(res.x[:n, 0], A, durations, method=method, before_element=entering)
    taus = np.linspace(0.0, 1.0, SAMPLES_PER_ELEMENT + 1)
    pieces: list = []
    X = replay.run(res.x[:n, 0], A, durations, method=method, before_element=entering, taus=taus, dense=pieces)
    dense.extend((t[i] + taus * durations[i], xs, us) for i, (xs, us) in enumerate(pieces))
    return t, X


def dense_replay(problem, res: OCPResult, pieces: list) -> path_limits.Replay:
    """The ``path_limits.Replay`` of the element replays ``pieces`` (``repropagate(dense=...)``): states and
    the dynamics' outputs as replayed (each element's first sample, the previous one's last, dropped),
    the actuators as flown (their state polynomials, saturated) and their rates."""
    t = np.concatenate([ts[(1 if i else 0):] for i, (ts, _, _) in enumerate(pieces)])
    x = np.hstack([xs[:, (1 if i else 0):] for i, (_, xs, _) in enumerate(pieces)])
    u = np.hstack([us[:, (1 if i else 0):] for i, (_, _, us) in enumerate(pieces)])
    dyn = problem.dynamics
    Y = np.asarray(dyn.outputs.map(t.size)(x, u, dyn.p0), dtype=float).reshape(len(dyn.output_names), t.size)
    if not np.all(np.isfinite(Y)):
        raise RuntimeError("replay: non-finite derived outputs along the trajectory")
    y = dict(zip(dyn.output_names, Y))
    tt = np.clip(t, 0.0, res.t_final)
    idx = [problem.state_names.index(a) for a in problem.actuator_names]
    rates = res.state_derivatives_at(tt)[idx] if idx else np.zeros((0, t.size))
    return path_limits.Replay(t=t, x=x, act=problem.dynamics_controls(res, tt), rates=rates, y=y)


def limits_check(problem, replay: path_limits.Replay | None) -> dict:
    """Every limit that is on, the actuator rates and the trim, on the dense replay (``path_limits``):
    ``passed`` when each keeps its tolerance; ``failed`` names those that do not, ``active`` those
    within their tolerance of the bound."""
    if replay is None:
        return {"passed": False, "error": "no replay", "failed": ["replay"], "active": [], "limits": {}}
    margins = path_limits.replay_margins(problem, replay)
    failed = [k for k, m in margins.items() if not m["passed"]]
    return {"passed": not failed, "failed": failed, "active": [k for k, m in margins.items() if m["active"]],
            "limits": margins, "samples": int(replay.t.size), "notes": path_limits.notes(problem)}


def feasibility(problem, res: OCPResult, dense: list | None = None) -> dict:
    s = problem.settings
    R = problem.planet.radius
    try:
        t, X = repropagate(problem, res, dense=dense)
    except (ReplayDiverged, RuntimeError, ValueError) as err:
        return {"passed": False, "downrange_rel_error": None, "error": str(err)}
    ith = problem.state_names.index("theta")
    ih = problem.state_names.index("h")
    dr_opt = (res.x[ith, -1] - res.x[ith, 0]) * R
    dr_sim = (X[ith, -1] - X[ith, 0]) * R
    err = abs(dr_sim - dr_opt)
    rel = err / max(abs(dr_opt), 1.0)
    ok_dr = err <= max(float(s.feasibility_downrange_rtol) * abs(dr_opt), float(s.downrange_abs_tol_m))
    h_f = float(X[ih, -1])
    V_f = problem.dynamics.polar_state(X[:problem.n_phys, -1]).V
    V_land = float(problem.vehicle.landing.speed)
    # deviation along the way (element boundaries), altitude in metres
    h_opt = res.states_at(t)[ih]
    out = {
        "downrange_opt_m": float(dr_opt), "downrange_sim_m": float(dr_sim), "downrange_rel_error": float(rel),
        "downrange_abs_error_m": float(err),
        "final_altitude_m": h_f, "final_speed": V_f, "landing_speed": V_land,
        "max_altitude_deviation_m": float(np.max(np.abs(X[ih] - h_opt))),
        "tolerances": {"downrange_rtol": s.feasibility_downrange_rtol, "downrange_abs_tol_m": s.downrange_abs_tol_m,
                       "landing_altitude_tol": s.landing_altitude_tol, "landing_speed_tol": s.landing_speed_tol},
    }
    if problem.model == "local-horizontal":
        out["final_u"], out["final_w"] = float(X[0, -1]), float(X[1, -1])
    out["passed"] = bool(ok_dr and abs(h_f) <= s.landing_altitude_tol
                         and abs(V_f - V_land) <= s.landing_speed_tol)
    return out


def path_checks(problem, res: OCPResult, h_max: float) -> dict:
    s = problem.settings
    n_el = res.mesh.size - 1
    tau = np.linspace(0.0, 1.0, SAMPLES_PER_ELEMENT + 1)[1:]
    t = np.unique(np.concatenate([[0.0], ((res.mesh[:-1, None] + np.diff(res.mesh)[:, None] * tau[None, :]).ravel())])) * res.t_final
    t = np.clip(t, 0.0, res.t_final)
    X = res.states_at(t)
    U = res.controls_at(t[1:])
    tol_h = float(s.path_altitude_tol)
    ih = problem.state_names.index("h")
    bounds = problem.bounds()
    viol = {}
    viol["altitude_below_ground_m"] = float(max(0.0, -X[ih].min()))
    viol["altitude_above_cap_m"] = float(max(0.0, X[ih].max() - h_max))
    ok = viol["altitude_below_ground_m"] <= tol_h and viol["altitude_above_cap_m"] <= float(s.path_cap_tol)
    state_tol = {"u": 2.0, "w": 1.0, "m": 50.0, "V": 0.5, "gamma": 0.01, "theta": 1e-6, "q": 1e-3, "alpha": 1e-3}
    overshoot = {}
    for i, n in enumerate(problem.state_names):
        if n == "h":
            continue
        lo, hi = bounds[n]
        v = float(max(0.0, (lo - X[i]).max() if math.isfinite(lo) else 0.0, (X[i] - hi).max() if math.isfinite(hi) else 0.0))
        if n in problem.actuator_names:  # actuator states: reported, judged through the replay
            overshoot[f"state_{n}"] = v
        else:
            viol[f"state_{n}"] = v
            ok = ok and v <= state_tol.get(n, 1e-6)
    rt = float(s.control_bound_rtol)
    for i, n in enumerate(problem.control_names):
        lo, hi = bounds[n]
        v = float(max(0.0, (lo - U[i]).max(), (U[i] - hi).max()))
        if n.endswith("_rate") or n == "gimbal":  # the gimbal enters the trim only: judged by the replay's trim check
            overshoot[f"control_{n}"] = v
        else:
            viol[f"control_{n}"] = v
            ok = ok and v <= rt * (hi - lo)
    if problem.model == "local-horizontal":
        V = problem.dynamics.polar_state(X[:problem.n_phys]).V
        viol["speed_below_min"] = float(max(0.0, (s.speed_min - V).max()))
        ok = ok and viol["speed_below_min"] <= 0.5
    return {"samples": int(t.size), "violations": viol, "actuator_overshoot": overshoot, "passed": bool(ok),
            "tolerances": {"altitude_m": tol_h, "cap_m": float(s.path_cap_tol), "control_bound_rtol": rt,
                           "states": state_tol}}


def bellman(problem, res: OCPResult, objective: str, h_max: float, transcription=None, keep=None) -> dict:
    """Re-solve from the optimal state at the element boundary nearest ``bellman_fraction`` of the
    flight, on the same discretisation of the remaining flight (the original mesh restricted to
    [t1, tf]), starting from the original tail; compare the remaining downrange (module docstring).
    Re-solving on the *same* elements makes the check one of optimality: a re-solve on another mesh
    would also measure the discretisation error, which the feasibility replay judges already."""
    s = problem.settings
    R = problem.planet.radius
    tr = transcription or problem.transcription
    mesh, d = np.asarray(tr.mesh, dtype=float), tr.degree
    k = int(np.clip(np.argmin(np.abs(mesh - float(s.bellman_fraction))), 1, mesh.size - 2))
    j = k * d  # state node at the element boundary
    t1 = float(res.t[j])
    x1 = np.array(res.x[:, j], dtype=float)
    for i, spec in enumerate(problem.ocp.states):
        x1[i] = min(max(x1[i], spec.lower), spec.upper)
    ih = problem.state_names.index("h")
    x1[ih] = min(x1[ih], h_max)
    ith = problem.state_names.index("theta")
    sub = problem.make_transcription((mesh[k:] - mesh[k]) / (1.0 - mesh[k]))
    params = problem.parameters(x1[:problem.n_phys], objective, h_max)
    r2 = None
    if res.z.size:  # primal-dual start from the tail (Transcription.tail_start)
        r2 = sub.solve(params, start=sub.tail_start(res, k, params))
    if r2 is None or not r2.success:  # no NLP vectors (a stored solution), or the warm start failed
        tt = res.t[j:] - t1
        U = np.hstack([res.u[:, j - 1:j], res.u[:, j:]])  # controls at the tail's nodes (node 0 unused)
        guess = Guess(t=tt, states=dict(zip(problem.state_names, res.x[:, j:])),
                      controls=dict(zip(problem.control_names, U)), t_final=float(tt[-1]))
        first = r2
        r2 = problem.solve(params, guess, sub)
        if first is not None:  # both solves are work done for this check
            r2.iterations += first.iterations
            r2.solve_seconds += first.solve_seconds
    if keep is not None:
        keep.append(r2)
    rem_opt = (res.x[ith, -1] - x1[ith]) * R
    rem_new = (r2.x[ith, -1] - x1[ith]) * R
    err = abs(rem_new - rem_opt)
    rel = err / max(abs(rem_opt), 1.0)
    ok = err <= max(float(s.bellman_downrange_rtol) * abs(rem_opt), float(s.downrange_abs_tol_m))
    return {"t1": float(t1), "fraction": float(mesh[k]), "n_elements": int(sub.n_elements), "status": r2.status,
            "iterations": int(r2.iterations), "solve_seconds": float(r2.solve_seconds),
            "remaining_downrange_opt_m": float(rem_opt), "remaining_downrange_resolve_m": float(rem_new),
            "downrange_rel_error": float(rel), "downrange_abs_error_m": float(err),
            "tolerance": {"rtol": s.bellman_downrange_rtol, "abs_m": s.downrange_abs_tol_m},
            "passed": bool(r2.success and ok)}


def verify_result(problem, res: OCPResult, objective: str, h_max: float, *, with_bellman: bool = True,
                  transcription=None, keep=None) -> dict:
    """All checks (module docstring); ``passed`` is their conjunction.  ``transcription``: the one that
    produced ``res`` (a refined mesh), used for the Bellman re-solve (default the problem's own)."""
    pieces: list = []
    out = {"feasibility": feasibility(problem, res, pieces), "path": path_checks(problem, res, h_max)}
    replay = dense_replay(problem, res, pieces) if pieces and len(pieces) == res.mesh.size - 1 else None
    out["limits"] = limits_check(problem, replay)
    if replay is not None:
        out["flown"] = path_limits.flown(problem, replay)
    if with_bellman:
        out["bellman"] = bellman(problem, res, objective, h_max, transcription, keep)
    out["passed"] = bool(all(v["passed"] for v in out.values() if isinstance(v, dict) and "passed" in v))
    return out


def verify_solution(solution, *, aero=None, with_bellman: bool = True, vehicle=None) -> dict:
    """Re-run the verification of a stored ``Solution`` from its node arrays (e.g. to audit a store, or
    to show that a corrupted solution fails).  ``vehicle``: the Vehicle (or name / path) it was solved
    for, when that is not the built-in or file named ``solution.vehicle``; a vehicle whose hash differs
    from ``solution.vehicle_hash`` is refused.  Returns the verification dict (``passed``: bool)."""
    from aerokit import resolve_vehicle
    from envelope.downrange.problems import aero_for, get_problem
    from envelope.downrange.settings import SolverSettings

    v = resolve_vehicle(solution.vehicle if vehicle is None else vehicle)
    if solution.vehicle_hash and v.hash != solution.vehicle_hash:
        raise ValueError(f"verify_solution: vehicle {v.name!r} has hash {v.hash[:12]}, the solution was solved for "
                         f"{solution.vehicle_hash[:12]}; pass the vehicle it was solved for (vehicle=...)")
    s = SolverSettings.for_vehicle(v, **solution.settings)
    prob = get_problem(v, s, aero if aero is not None else aero_for(v, s))
    x0 = prob.entry_state(solution.v0, math.radians(solution.gamma0_deg), solution.h0)
    h_max = solution.h0 + float(s.altitude_margin)
    mesh = (solution.verification or {}).get("mesh")
    res = prob.result_from_arrays(solution.arrays, prob.parameters(x0, solution.objective, h_max), mesh)
    tr = None
    if with_bellman and mesh is not None and len(mesh) != prob.transcription.mesh.size:
        tr = prob.make_transcription(mesh)
    return verify_result(prob, res, solution.objective, h_max, with_bellman=with_bellman, transcription=tr)

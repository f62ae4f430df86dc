"""Families of first guesses for the portfolio of starts (``portfolio``; issue 14).

The downrange problems have nearby local optima, and which one IPOPT finds depends mostly on the
start (docs/optimal-control.md, "Known limits": the 1000 m/s booster maxima continued from the
100 m/s answers are 6.5-13.5 % longer than those from the simulated descent).  Each family here is a
simulated descent under a different control law -- a different basin -- ending, like
``guess.simulated_guess``, in a straight line to the touchdown state (thesis 7.3.2, errata item 6):

booster (local-horizontal model), propagated with the problem's own dynamics:

* ``glide-then-burn``: engine off, flown at the attitude of the largest lift to drag ratio of the
  vehicle's table (``best_lift_to_drag_alpha``) until the landing burn, then the straight line;
* ``boost-glide``: a prograde burn first (``BOOST_PROPELLANT_FRACTION`` of the propellant along the
  velocity: more speed, so a longer glide), then as ``glide-then-burn``;
* ``burn-early``: a retrograde burn first (the same propellant against the velocity), then the belly-
  first fall of the default guess.

glider (point-mass model):

* ``best-ld``: the angle of attack of the largest lift to drag ratio, held to the switch altitude;
* ``dive-then-glide``: zero lift (alpha 0) down to ``DIVE_END_ALTITUDE``, then best L/D;
* ``high-drag``: the angle of attack of the largest drag coefficient below 60 deg (a start for the
  minima: a steep, short descent).

``descent`` is the default simulated descent itself (``guess.simulated_guess``).  ``family_guess``
returns None when a family does not apply (a glider family for the booster, any family for the
pitch-dynamics glider, whose pitch states such a law does not set) or when its propagation fails.
"""

from __future__ import annotations

import math

import numpy as np

from envelope.collocation import Guess
from envelope.downrange.guess import SWITCH_ALTITUDE_MAX, simulated_guess
from envelope.dynamics import G0, thrust_force
from envelope.simulate import propagate

#: Every family, by vehicle kind; the order is the portfolio's order when several are asked for.
BOOSTER_FAMILIES = ("descent", "glide-then-burn", "boost-glide", "burn-early")
GLIDER_FAMILIES = ("descent", "best-ld", "dive-then-glide", "high-drag")
FAMILIES = {"booster": BOOSTER_FAMILIES, "glider": GLIDER_FAMILIES}

#: Share of the propellant burnt at the start by ``boost-glide`` and ``burn-early`` (ours: enough to
#: change the entry speed by ~100 m/s on ariane-lfbb, 2800 kg of 14 t, leaving the landing burn).
BOOST_PROPELLANT_FRACTION = 0.2
#: ``dive-then-glide``: altitude where the zero-lift dive ends [m] (ours: the glider's lift becomes
#: useful below ~40 km, where the dynamic pressure of a 1-2 km/s entry exceeds 1 kPa).
DIVE_END_ALTITUDE = 40e3
#: Glider straight line to touchdown starts here [m] (as ``guess.GLIDER_SWITCH_ALTITUDE``).
GLIDER_LINE_ALTITUDE = 2000.0
#: Mach numbers over which the best lift to drag angle is taken (median of the per-Mach optima).
LD_MACH = (0.6, 0.9, 1.5, 3.0, 6.0)
N_LINE = 30


def family_guess(problem, x0: np.ndarray, family: str) -> Guess | None:
    """The guess of ``family`` (module docstring) for entry state x0, or None when it does not apply
    (another vehicle kind, the pitch model, a failed propagation)."""
    kind = "booster" if problem.model == "local-horizontal" else "glider"
    if family not in FAMILIES[kind]:
        return None
    if family == "descent":
        return simulated_guess(problem, x0)
    if problem.model == "pitch":
        return None
    try:
        law, switch = (_booster_law if kind == "booster" else _glider_law)(problem, family)
        return _descent_guess(problem, np.asarray(x0, dtype=float), law, switch)
    except (RuntimeError, ValueError, FloatingPointError):
        return None


def best_lift_to_drag_alpha(aero, flap_groups: int = 1, drag: bool = False) -> float:
    """Angle of attack [rad] of the largest CL/CD (``drag``: of the largest CD below 60 deg) of an
    aerodynamic model, flaps neutral: the median over ``LD_MACH`` of the per-Mach optima in 0-60 deg."""
    alpha = np.radians(np.arange(0.0, 60.5, 1.0))
    best = []
    for mach in LD_MACH:
        c = aero(np.full(alpha.size, mach), alpha, np.zeros((max(flap_groups, 1), alpha.size)).squeeze())
        CL, CD = np.asarray(c.CL, dtype=float).reshape(-1), np.asarray(c.CD, dtype=float).reshape(-1)
        score = CD if drag else CL / np.maximum(CD, 1e-6)
        best.append(alpha[int(np.argmax(score))])
    return float(np.median(best))


def _alpha_of(problem, drag: bool = False) -> float:
    return best_lift_to_drag_alpha(problem.aero, len(problem.vehicle.flaps or ()), drag)


def _booster_law(problem, family: str):
    """(controls for ``propagate``, switch event) of a booster family."""
    v, dyn = problem.vehicle, problem.dynamics
    e, g = v.engine, problem.planet.mu / problem.planet.radius**2
    p_sl = float(np.asarray(dyn.atmosphere(0.0).p).reshape(-1)[0])
    t_max = float(thrust_force(e.mdot_max, p_sl, e.isp, e.p_exit, e.A_exit, e.mdot_max))
    m_full = float(v.mass.mass)
    m_burnt = m_full - BOOST_PROPELLANT_FRACTION * float(v.mass.propellant_mass)
    glide = _alpha_of(problem) if family != "burn-early" else 0.5 * math.pi
    turn = 0.0 if family == "boost-glide" else math.pi  # prograde or retrograde burn

    def burning(s) -> bool:
        return family != "glide-then-burn" and s["m"] > m_burnt

    def mdot(t, s):
        return float(e.mdot_max) if burning(s) else 0.0

    def attitude(t, s):
        flow = math.atan2(s["w"], s["u"])
        return flow + (turn if burning(s) else glide)

    def switch(t, s):  # the stopping height of a full-thrust burn, as guess._booster_descent
        speed = math.hypot(s["u"], s["w"])
        h_burn = speed * speed / (2.0 * max(t_max / s["m"] - g, 0.5))
        return s["h"] - min(1.5 * h_burn + 200.0, SWITCH_ALTITUDE_MAX)

    return {"mdot": mdot, "Theta": attitude}, switch


def _glider_law(problem, family: str):
    """(controls for ``propagate``, switch event) of a glider family."""
    if family == "high-drag":
        a = math.degrees(_alpha_of(problem, drag=True))
        law = a
    else:
        a = math.degrees(_alpha_of(problem))
        law = a if family == "best-ld" else (lambda t, s: 0.0 if s["h"] > DIVE_END_ALTITUDE else a)

    def switch(t, s):
        return s["h"] - GLIDER_LINE_ALTITUDE

    return {"alpha_deg": law}, switch


def _descent_guess(problem, x0: np.ndarray, controls: dict, switch) -> Guess:
    """Propagate the law to its switch event, join a straight line to touchdown, as a Guess."""
    switch.terminal, switch.direction = True, -1.0
    dyn, names = problem.dynamics, problem.phys_state_names
    if switch(0.0, dict(zip(names, x0))) > 0.0:
        tr = propagate(dyn, x0[:problem.n_phys], float(problem.settings.t_final_bounds[1]), controls, v_min=None,
                       events=(switch,), rtol=1e-6)
        t = tr.t
        X = np.vstack([tr.states[n] for n in names])
        U = np.vstack([tr.controls[n] for n in dyn.control_names])
    else:
        t, X = np.array([0.0]), x0[:problem.n_phys, None]
        U = np.zeros((len(dyn.control_names), 1))
    tl, Xl, Ul = _line_to_touchdown(problem, X[:, -1], U[:, -1])
    t_all, X_all, U_all = np.concatenate([t, t[-1] + tl[1:]]), np.hstack([X, Xl[:, 1:]]), np.hstack([U, Ul[:, 1:]])
    lo, hi = problem.settings.t_final_bounds
    t_all = t_all * (float(np.clip(t_all[-1], lo, hi)) / t_all[-1])
    states, ctrl = problem.ocp_guess(t_all, X_all, U_all)
    return Guess(t=t_all, states=states, controls=ctrl, t_final=float(t_all[-1]))


def _line_to_touchdown(problem, xa: np.ndarray, ua: np.ndarray):
    """(t from 0, X, U) of a constant-deceleration straight line from state xa to the touchdown state."""
    v, R = problem.vehicle, problem.planet.radius
    V_land = float(v.landing.speed)
    ha = max(float(xa[2]), 1.0)
    xb = xa.copy()
    U = np.repeat(ua[:, None], N_LINE, axis=1)
    if problem.model == "local-horizontal":
        Va = math.hypot(xa[0], xa[1])
        T = max(2.0 * ha / (Va + V_land), 2.0)
        decel = max((Va - V_land) / T + problem.planet.mu / R**2, 0.0)
        e = v.engine
        mdot = float(np.clip(xa[4] * decel / (e.isp * G0), e.mdot_min, e.mdot_max))
        xb[:] = (0.0, -V_land, 0.0, xa[3] + 0.5 * xa[0] * T / R, max(xa[4] - mdot * T, float(v.mass.structural_mass)))
        X = xa[:, None] + (xb - xa)[:, None] * np.linspace(0.0, 1.0, N_LINE)[None, :]
        U[0] = mdot
        U[1] = np.mod(np.arctan2(X[1], np.maximum(X[0], 1e-3)) + 1.5 * math.pi, 2.0 * math.pi) - 0.5 * math.pi
    else:
        T = max(ha / max(-xa[0] * math.sin(xa[1]), 10.0), 2.0)
        xb[0], xb[2], xb[3] = V_land, 0.0, xa[3] + xa[0] * math.cos(xa[1]) * T / R
        X = xa[:, None] + (xb - xa)[:, None] * np.linspace(0.0, 1.0, N_LINE)[None, :]
    return np.linspace(0.0, T, N_LINE), X, U

"""Initial guesses: a simulated descent ending in a straight line to touchdown, or a neighbour.

Simulated descent (shared/design/ocp-notes.md: "a first guess from a simulated unpowered descent,
ending in a straight line to the touchdown state, was enough for every case"; thesis 7.3.2 with
errata item 6: the straight line is x(t) = x_a + (x_f - x_a)(t - t_a)/(t_f - t_a)):

* booster: engine off, belly first (Theta = flow angle + pi/2, alpha = 90 deg: the largest drag, so
  the fall ends near terminal speed), flaps neutral, propagated by ``envelope.simulate.propagate`` with the
  problem's own dynamics until the altitude falls below min(1.5 h_burn + 200 m, 12 km), where
  h_burn = V^2 / (2 a), a = T_max / m - g, is the stopping height of a full-thrust burn; then a
  straight line to (u, w, h) = (0, -V_land, 0) lasting 2 h / (V + V_land) (constant deceleration),
  tail first (alpha = 180 deg, the landing-burn attitude) with the mass flow of that deceleration.
* glider: alpha = 10 deg, flaps neutral, point-mass propagation (for the pitch model q and alpha
  are taken from the same run: alpha held, q = d(alpha + gamma - theta)/dt), until h = 2 km, then a
  straight line to (V, h) = (V_land, 0).

Neighbour (continuation): the node arrays of a neighbouring solution (``Solution.arrays``),
interpolated in normalised time; the states are shifted by (x0_new - x0_neighbour)(1 - t/tf) so
the guess starts at the new entry state and still ends at the touchdown state.  It is tried first
only when the neighbour's entry is near (``neighbour_is_near``: speeds within a factor
``NEAR_SPEED_RATIO``, flight-path angles within ``NEAR_GAMMA_DEG``, altitudes within
``NEAR_ALTITUDE_M``); otherwise the simulated descent goes first.  Measured on the thesis grid
(speeds 10x / 5x apart): ariane-lfbb 1000 m/s -60 deg min took 1637 IPOPT iterations (30 s) from the
100 m/s neighbour and 309 (3.4 s) from the simulated descent; 5000 m/s -60 deg max 62 s against 21 s.
For a maximum-downrange problem a neighbour is also near when its specific mechanical energy above
the landing site (``specific_energy``) is within a factor ``NEAR_ENERGY_RATIO`` of the entry's,
whatever the speed ratio: at 80 km a 10 and a 100 m/s entry differ by 0.6 % in energy, a 1000 m/s one
by 63 % more, a 5000 m/s one by 10x.  Measured on the booster (refine_tol 2e-3, chains of increasing
speed, against the simulated descent): 100 m/s from the 10 m/s answer, gamma0 0 / -30 / -60 deg,
2.0 / 3.4 / 0.9 s against 9.4 / 10.9 / 13.1 s, downrange within -0.8 %; 1000 m/s from the 100 m/s
answer, gamma0 0 / -30 / -60 / -90 deg, downrange +8.6 / +6.5 / +13.5 / +13.5 % (the simulated
descent's basin holds a shorter glide) in 4.1 / 5.9 / 3.3 / 5.0 s against 3.6 / 11.1 / 6.7 / 10.5 s;
5000 m/s from the 1000 m/s answer (not near) mixed: +4.6 / -3.9 / +6.2 %, 17 / 38 / 84 s against
58 / 15 / 17 s.  Not for the minima: their low-energy answers (near-vertical falls) are a poor start
-- 100 m/s -60 deg min 72 s against 2.8 s, and a worse minimum.
"""

from __future__ import annotations

import math

import numpy as np

from envelope.collocation import Guess, OCPResult
from envelope import dynamics as dm
from envelope.downrange import guess_laws
from envelope.dynamics import G0, thrust_force
from envelope.simulate import propagate

#: Highest altitude at which the booster guess starts its straight line to touchdown [m].
SWITCH_ALTITUDE_MAX = 12e3
#: Glider guess: angle of attack held during the simulated descent [deg] and switch altitude [m].
GLIDER_ALPHA_DEG = 10.0
GLIDER_SWITCH_ALTITUDE = 2000.0
N_LINE = 30


def _line(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return a[:, None] + (b - a)[:, None] * s[None, :]


def simulated_guess(problem, x0: np.ndarray, variant: str = "default") -> Guess:
    """The simulated-descent guess (module docstring) for entry state ``x0`` (problem state order).
    ``variant="alternative"``: a second, different start (``solve``: to confirm a local infeasibility):
    the glider at a constant alpha where the default rides the load limit, the booster belly first where
    the default flies its trimmed high-drag attitude."""
    if variant not in ("default", "alternative"):
        raise ValueError(f"variant = {variant!r}: allowed 'default', 'alternative'")
    descent = _booster_descent if problem.model == "local-horizontal" else _glider_descent
    (t, X, U), (tl, Xl, Ul) = descent(problem, x0, variant == "alternative")
    t_all = np.concatenate([t, tl[1:]])
    X_all = np.hstack([X, Xl[:, 1:]])
    U_all = np.hstack([U, Ul[:, 1:]])
    tf = float(t_all[-1])
    lo, hi = problem.settings.t_final_bounds
    if not lo <= tf <= hi:
        t_all = t_all * (np.clip(tf, lo, hi) / tf)
        tf = float(t_all[-1])
    states, controls = problem.ocp_guess(t_all, X_all, U_all)
    return Guess(t=t_all, states=states, controls=controls, t_final=tf)


def trim_grid(problem) -> guess_laws.TrimGrid:
    """The problem's ``guess_laws.TrimGrid``, computed on first use and kept on the problem."""
    grid = getattr(problem, "guess_trim_grid", None)
    if grid is None:
        grid = problem.guess_trim_grid = guess_laws.TrimGrid(problem)
    return grid


def _booster_descent(problem, x0, alternative=False):
    """((t, X, U) of the engine-off fall (trimmed high drag; ``alternative``: belly first), (t, X, U) of the
    straight line to touchdown)."""
    v, dyn = problem.vehicle, problem.dynamics
    R, mu = problem.planet.radius, problem.planet.mu
    g_ground = mu / R**2
    V_land = float(v.landing.speed)
    x0 = np.asarray(x0, dtype=float)
    u0, w0, h0, th0, m0 = (float(c) for c in x0)
    e = v.engine
    p_sl = float(np.asarray(dyn.atmosphere(0.0).p).reshape(-1)[0])
    T_max = float(thrust_force(e.mdot_max, p_sl, e.isp, e.p_exit, e.A_exit, e.mdot_max))

    def burn_height(V, m):
        a = T_max / m - g_ground
        return V * V / (2.0 * max(a, 0.5))

    def switch(t, s):
        V = math.hypot(s["u"], s["w"])
        return s["h"] - min(1.5 * burn_height(V, s["m"]) + 200.0, SWITCH_ALTITUDE_MAX)

    switch.terminal, switch.direction = True, -1.0
    ctrl = ({"mdot": 0.0, "Theta": lambda t, s: math.atan2(s["w"], s["u"]) + 0.5 * math.pi} if alternative
            else guess_laws.booster_attitude(problem, trim_grid(problem)))
    if switch(0.0, {"u": u0, "w": w0, "h": h0, "m": m0}) > 0.0:
        tr = propagate(dyn, x0, float(problem.settings.t_final_bounds[1]), ctrl, v_min=None, events=(switch,),
                       rtol=1e-6)
        t = tr.t
        X = np.vstack([tr.states[n] for n in problem.phys_state_names])
        U = np.vstack([tr.controls[n] for n in dyn.control_names])
        U[1] = np.mod(U[1] + 0.5 * math.pi, 2.0 * math.pi) - 0.5 * math.pi  # Theta into [-pi/2, 3pi/2)
    else:
        t = np.array([0.0])
        X = np.asarray(x0, dtype=float)[:, None]
        U = np.zeros((len(dyn.control_names), 1))
        U[1, 0] = dyn.polar_state(x0).gamma + 0.5 * math.pi
    xa = X[:, -1].copy()
    Va = dyn.polar_state(xa).V
    ha = max(xa[2], 1.0)
    T_line = max(2.0 * ha / (Va + V_land), 2.0)
    decel = max((Va - V_land) / T_line + g_ground, 0.0)
    mdot = float(np.clip(xa[4] * decel / (e.isp * G0), e.mdot_min, e.mdot_max))
    m_end = max(xa[4] - mdot * T_line, float(v.mass.structural_mass))
    theta_end = xa[3] + 0.5 * xa[0] * T_line / R
    xb = np.array([0.0, -V_land, 0.0, theta_end, m_end])
    Xl = _line(xa, xb, N_LINE)
    tl = t[-1] + np.linspace(0.0, T_line, N_LINE)
    Ul = np.zeros((len(dyn.control_names), N_LINE))
    Ul[0] = mdot
    Ul[1] = np.arctan2(Xl[1], np.maximum(Xl[0], 1e-3)) + math.pi
    Ul[1, -1] = 0.5 * math.pi + math.pi  # straight down: thrust straight up
    Ul[1] = np.mod(Ul[1] + 0.5 * math.pi, 2.0 * math.pi) - 0.5 * math.pi  # into [-pi/2, 3pi/2)
    return (t, X, U), (tl, Xl, Ul)


def _glider_descent(problem, x0, alternative=False):
    """((t, X, U) of the glide to the switch altitude, (t, X, U) of the straight line): trimmed, riding
    the load limit in a steep descent (``guess_laws.glider_law``) when the vehicle has one and not
    ``alternative``, else at the constant GLIDER_ALPHA_DEG."""
    v, dyn = problem.vehicle, problem.dynamics
    R = problem.planet.radius
    V_land = float(v.landing.speed)
    h0 = float(x0[2])

    def low(t, s):
        return s["h"] - GLIDER_SWITCH_ALTITUDE

    low.terminal, low.direction = True, -1.0
    names = dyn.control_names
    glide = dyn if problem.model == "point-mass" else dm.point_mass(v, aero=problem.aero, powered=False, planet=problem.planet,
                                                                     atmosphere=problem.settings.atmosphere)
    law = guess_laws.glider_law(problem, trim_grid(problem), math.radians(GLIDER_ALPHA_DEG))
    if alternative or (v.limits.load_factor_max is None and v.limits.dynamic_pressure_max is None):
        ctrl = lambda t, s: {**law(t, {"h": s["h"], "V": s["V"], "gamma": 0.0}),  # noqa: E731
                             "alpha": math.radians(GLIDER_ALPHA_DEG)}
    else:
        ctrl = law
    tr = propagate(glide, np.asarray(x0[:4], dtype=float), float(problem.settings.t_final_bounds[1]), ctrl,
                   v_min=None, events=(low,), rtol=1e-6) if h0 > GLIDER_SWITCH_ALTITUDE else None
    if tr is not None:
        t = tr.t
        base = np.vstack([tr.states[n] for n in ("V", "gamma", "h", "theta")])
        flown = {n: tr.controls[n] for n in glide.control_names}
    else:
        t = np.array([0.0])
        base = np.asarray(x0[:4], dtype=float)[:, None]
        flown = {n: np.atleast_1d(np.asarray(val, float)) for n, val in ctrl(0.0, {"h": base[2, 0], "V": base[0, 0],
                                                                                    "gamma": base[1, 0]}).items()}
    alpha = np.broadcast_to(flown["alpha"], t.shape)
    U = np.vstack([np.broadcast_to(flown[n], t.shape) for n in names]) if names else np.zeros((0, t.size))
    if problem.model == "pitch":
        att = alpha + base[1] - base[3]
        q = np.gradient(att, t) if t.size > 1 else np.zeros(1)
        X = np.vstack([base, q, alpha])
        X[4, 0], X[5, 0] = x0[4], x0[5]
    else:
        X = base
    xa = X[:, -1].copy()
    ha = max(xa[2], 1.0)
    w = max(-xa[0] * math.sin(xa[1]), 10.0)
    T_line = max(ha / w, 2.0)
    xb = xa.copy()
    xb[0], xb[2] = V_land, 0.0
    xb[3] = xa[3] + xa[0] * math.cos(xa[1]) * T_line / R
    if problem.model == "pitch":
        xb[4] = 0.0
    Xl = _line(xa, xb, N_LINE)
    tl = t[-1] + np.linspace(0.0, T_line, N_LINE)
    Ul = np.repeat(U[:, -1:], N_LINE, axis=1)
    return (t, X, U), (tl, Xl, Ul)


#: Entry states closer than this use the neighbour guess first (module docstring).
NEAR_SPEED_RATIO = 1.5
NEAR_GAMMA_DEG = 15.0
NEAR_ALTITUDE_M = 5e3
#: Maximum-downrange problems only: a neighbour whose specific mechanical energy above the landing site
#: is within this factor is near whatever the speed ratio (module docstring).
NEAR_ENERGY_RATIO = 2.0


def energy_above_landing(planet, V: float, h: float) -> float:
    """Mechanical energy per unit mass above the landing site [J/kg]: V^2 / 2 + mu / R - mu / (R + h)
    (``Planet.specific_energy`` less its value at rest on the ground)."""
    return planet.specific_energy(V, h) - planet.specific_energy(0.0, 0.0)


def specific_energy(problem, V: float, h: float) -> float:
    """``energy_above_landing`` on the problem's planet [J/kg]."""
    return energy_above_landing(problem.planet, V, h)


def neighbour_is_near(problem, arrays: dict, x0: np.ndarray, objective: str = "min") -> bool:
    """Whether a neighbour's entry state (its arrays at t = 0) is near x0 for ``objective`` (module
    docstring)."""
    names = problem.phys_state_names  # the entry is judged by its first three, (u, w, h) or (V, gamma, h)
    try:
        xn = [float(np.asarray(arrays[n], dtype=float).reshape(-1)[0]) for n in names[:3]] + [0.0] * (len(names) - 3)
    except (KeyError, IndexError, TypeError, ValueError):
        return False
    Vn, gn, hn = problem.dynamics.polar_state(xn)[:3]
    V0, g0, h0 = problem.dynamics.polar_state(np.asarray(x0, dtype=float)[:problem.n_phys])[:3]
    if not (Vn > 0 and V0 > 0):
        return False
    if not (abs(math.degrees(gn - g0)) <= NEAR_GAMMA_DEG and abs(hn - h0) <= NEAR_ALTITUDE_M):
        return False
    if max(Vn / V0, V0 / Vn) <= NEAR_SPEED_RATIO:
        return True
    if objective != "max":
        return False
    en, e0 = specific_energy(problem, Vn, hn), specific_energy(problem, V0, h0)
    return en > 0 and e0 > 0 and max(en / e0, e0 / en) <= NEAR_ENERGY_RATIO


def neighbour_guess(problem, arrays: dict, x0: np.ndarray) -> Guess | None:
    """Guess from a neighbouring solution's node arrays (module docstring); None if unusable."""
    names = list(problem.state_names) + list(problem.control_names)
    if not arrays or "t" not in arrays or any(n not in arrays for n in names):
        return None
    t = np.asarray(arrays["t"], dtype=float).reshape(-1)
    if t.size < 2 or not np.isfinite(t).all() or not (np.diff(t) >= 0).all() or t[-1] <= 0:
        return None
    tf = float(t[-1])
    s = (t - t[0]) / (tf - t[0])
    states = {}
    for i, n in enumerate(problem.state_names):
        a = np.asarray(arrays[n], dtype=float).reshape(-1)
        if a.size != t.size or not np.isfinite(a).all():
            return None
        states[n] = a + (float(x0[i]) - a[0]) * (1.0 - s) if i < len(x0) else a
    controls = {}
    for n in problem.control_names:
        a = np.asarray(arrays[n], dtype=float).reshape(-1)
        if a.size != t.size or not np.isfinite(a).all():
            return None
        controls[n] = a
    return Guess(t=t - t[0], states=states, controls=controls, t_final=tf - t[0])


def spliced_guess(res: OCPResult, tail: OCPResult, t1: float) -> Guess:
    """The head of ``res`` on [0, t1] joined to ``tail`` (a re-solve from the state at t1): the start of
    a Bellman repair (``solve``)."""
    ta = np.linspace(0.0, t1, 100)
    tb = np.linspace(0.0, tail.t_final, 200)
    t = np.concatenate([ta, t1 + tb[1:]])
    X = np.hstack([res.states_at(ta), tail.states_at(tb)[:, 1:]])
    U = np.hstack([res.controls_at(ta), tail.controls_at(tb)[:, 1:]])
    return Guess(t=t, states=dict(zip(res.state_names, X)), controls=dict(zip(res.control_names, U)), t_final=float(t[-1]))

"""The vehicle's limits (``vehicle.limits``, docs/limits.md) as constraints of the downrange NLP and as checks
of its dense replay: one formula per limit, written once for CasADi symbols and numpy arrays alike.

Every limit value enters the NLP as a **parameter** (``PARAMETERS``); a limit that is off takes a value
that cannot bind (``OFF_VALUES``), so one built NLP structure serves a vehicle with its limits on and a copy
with them off (the graph, and so its compiled derivatives, are the same).  Each constraint is divided by
its limit (``scale``).  The transcription imposes the path rows at the collocation points and at the
interior check points (``SolverSettings.interior_points``); the boundary rows at the end state.

Path rows, at every point (``path_constraints``)

    load factor      n^2 / n_max^2 <= 1,  n = |F_aero + F_thrust| / (m g0)  (squared: smooth where n = 0)
    dynamic pressure qbar / qbar_allowed(h) <= 1 (below)
    heat rate        q_SG / q_max <= 1,   aerokit.limits.sutton_graves_heat_rate(rho, V, nose_radius)
    angle of attack  cos(alpha - c) >= cos(w): |alpha - c| <= w on the circle, the window [c - w, c + w]
                     (no wrap-around: alpha = Theta - atan2(w, u) of the booster may exceed 180 deg)
    glide slope      (h - softmin(tan(angle) d, ceiling)) / CONE_SCALE >= 0,  d = R (theta_f - theta)
    pitch trim       |qbar S l_ref Cm + T l_g sin(gimbal)| / ((qbar + TRIM_QBAR_FLOOR) S l_ref) <= TRIM_CM_TOL / 2
                     (``DownrangeProblem._trim_row``; below)

Boundary rows, at touchdown (``boundary_constraints``): m(tf) >= minimum_touchdown_mass (powered),
|Theta(tf) - 90 deg| <= touchdown_attitude_max (powered), gamma(tf) in the touchdown window (polar
models), alpha(tf) in the touchdown window (as the path window, on the circle).

The glide slope's soft minimum.  min(a, b) ~ (a + b - sqrt((a - b)^2 + eps^2)) / 2 with eps =
``CONE_SOFTMIN_WIDTH``: smooth, never above min(a, b), below it by eps / 2 = 25 m at most (at the kink
|d| = ceiling / tan(angle)) and by eps^2 / (4 ceiling) = 0.13 m at the touchdown point (so h = 0 at d = 0
stays feasible).  The replay check uses the exact min() with a tolerance of 1 % of the ceiling (50 m).

Dynamic pressure near the ground (the shuttle's 200 m/s landing condition is 24.5 kPa at sea level, above
its 17.96 kPa structural limit; issue 13, decided): above the approach-and-landing interface
``APPROACH_INTERFACE_ALTITUDE`` (10 000 ft, where the Orbiter's TAEM guidance hands over to autoland) the
limit holds as given; below it the allowed qbar rises smoothly (cubic smoothstep in h / h_AL, C1) to
qbar_ground = max(limit, (1 + LANDING_QBAR_MARGIN) x the landing condition's own qbar) at h = 0.  A vehicle
whose landing condition respects its limit keeps the limit down to the ground.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from aerokit.limits import minimum_touchdown_mass, sutton_graves_heat_rate
from envelope.collocation import Constraint
from envelope.planet import G0

#: The Orbiter's approach-and-landing interface, 10 000 ft = 3048 m: "[TAEM guidance] ends at 10000 feet
#: (Approach and Landing interface) where the Auto Land logic kicks in" (FlightGear wiki, "Shuttle guidance -
#: TAEM/Approach and Autoland guidance", after the Orbiter's guidance documents)
APPROACH_INTERFACE_ALTITUDE = 10_000 * 0.3048
#: allowed qbar at h = 0 above the landing condition's own (ours: 5 %, room for the pull-out)
LANDING_QBAR_MARGIN = 0.05
#: width eps of the glide slope's soft minimum [m] (module docstring)
CONE_SOFTMIN_WIDTH = 50.0
#: scale of the glide-slope row [m]
CONE_SCALE = 1000.0

#: trim: the moment left unbalanced, as a pitching-moment coefficient (the NLP row's band is half of it;
#: the replay check on max(qbar, TRIM_QBAR_FLOOR) allows all of it)
TRIM_CM_TOL = 2e-3
#: dynamic pressure below which the trim row fades out [Pa]: near vacuum the aerodynamic moment is nil and the
#: attitude is held by reaction control (the Orbiter's pitch jets fly until qbar ~ 40 psf = 1.9 kPa; recalled,
#: not verified), so the row asks for trim only where the surfaces have authority
TRIM_QBAR_FLOOR = 100.0
#: deflection samples per flap group of the replay's trim check
TRIM_SAMPLES = 7

#: NLP parameters of the limits, in the order they follow the entry state, sign and h_max
PARAMETERS = ("n_max", "qbar_max", "qbar_ground", "h_approach", "heat_max", "nose_radius", "alpha_center",
              "alpha_cos", "cone_tan", "cone_ceiling", "m_touchdown_min", "attitude_max", "td_gamma_lo",
              "td_gamma_hi", "td_alpha_center", "td_alpha_cos")
#: rows of the "limits" path constraint (``Rows.path``), then "trim" where the vehicle is trimmed
PATH_ROWS = ("load_factor", "dynamic_pressure", "heat_rate", "alpha_range", "glide_slope")
#: the touchdown rows (``Rows.boundary``)
BOUNDARY_ROWS = ("touchdown_alpha", "touchdown_gamma", "propellant_reserve", "touchdown_attitude")
#: parameter values of switched-off limits: none of them can bind
OFF_VALUES = {"n_max": 1e4, "qbar_max": 1e12, "qbar_ground": 1e12, "heat_max": 1e15, "alpha_cos": -2.0,
              "cone_tan": 0.0, "cone_ceiling": -1e6, "attitude_max": 10.0, "td_gamma_lo": -10.0,
              "td_gamma_hi": 10.0, "td_alpha_cos": -2.0}


# ------------------------------------------------------------------------------------ the formulas
def _symbolic(*xs) -> bool:
    return any(isinstance(x, (ca.SX, ca.MX, ca.DM)) for x in xs)


def smoothstep(x):
    """3 x^2 - 2 x^3 of x clipped to [0, 1] (C1, 0 below 0 and 1 above 1)."""
    c = ca.fmin(ca.fmax(x, 0.0), 1.0) if _symbolic(x) else np.clip(x, 0.0, 1.0)
    return c * c * (3.0 - 2.0 * c)


def qbar_allowed(h, qbar_max, qbar_ground, h_approach):
    """Allowed dynamic pressure at altitude h (module docstring): qbar_max above h_approach, rising to
    qbar_ground at h = 0."""
    return qbar_ground + (qbar_max - qbar_ground) * smoothstep(h / h_approach)


def soft_min(a, b, eps: float = CONE_SOFTMIN_WIDTH):
    """(a + b - sqrt((a - b)^2 + eps^2)) / 2: <= min(a, b), within eps / 2 of it."""
    return 0.5 * (a + b - ((a - b) ** 2 + eps * eps) ** 0.5)


def load_factor(lift, drag, thrust, alpha, m):
    """Sensed load factor |F_aero + F_thrust| / (m g0) from wind-axis components (thrust along the body
    axis at alpha to the velocity)."""
    cos, sin = (ca.cos, ca.sin) if _symbolic(alpha) else (np.cos, np.sin)
    fx, fz = thrust * cos(alpha) - drag, lift + thrust * sin(alpha)
    return (fx * fx + fz * fz) ** 0.5 / (m * G0)


def window(center_rad: float | None, half_width_rad: float | None) -> tuple[float, float]:
    """(center, cos(half width)) of an angle window; off (None) gives the non-binding cos -2."""
    if center_rad is None:
        return 0.0, -2.0
    return center_rad, math.cos(half_width_rad)


def angle_window(lo_deg, hi_deg) -> tuple[float | None, float | None]:
    """(center, half width) [rad] of the window [lo, hi] deg; (None, None) if either end is off."""
    if lo_deg is None or hi_deg is None:
        return None, None
    return math.radians(0.5 * (lo_deg + hi_deg)), math.radians(0.5 * (hi_deg - lo_deg))


def wrapped(angle):
    """angle wrapped to (-pi, pi] (numpy)."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


# ------------------------------------------------------------------------------------ the parameters
@dataclass(frozen=True)
class LimitValues:
    """The limits of one vehicle as the NLP sees them (SI, radians): ``values`` in ``PARAMETERS`` order,
    the definitions behind them, ``active`` the names of the limits that are on."""

    values: dict
    active: tuple[str, ...]
    landing_qbar: float

    def vector(self) -> np.ndarray:
        return np.array([float(self.values[n]) for n in PARAMETERS])


def limit_values(vehicle, rho_ground: float) -> LimitValues:
    """The NLP parameter values of ``vehicle.limits`` (``OFF_VALUES`` for the limits that are off);
    ``rho_ground`` the solver atmosphere's sea-level density (the landing condition's qbar)."""
    lim = vehicle.limits
    v = dict(OFF_VALUES, h_approach=APPROACH_INTERFACE_ALTITUDE, nose_radius=lim.nose_radius or 1.0,
             alpha_center=0.0, td_alpha_center=0.0)
    q_land = 0.5 * rho_ground * float(vehicle.landing.speed) ** 2
    if lim.load_factor_max is not None:
        v["n_max"] = lim.load_factor_max
    if lim.dynamic_pressure_max is not None:
        v["qbar_max"] = lim.dynamic_pressure_max
        v["qbar_ground"] = max(lim.dynamic_pressure_max, (1.0 + LANDING_QBAR_MARGIN) * q_land)
    if lim.heat_rate_max is not None:
        v["heat_max"] = lim.heat_rate_max
    v["alpha_center"], v["alpha_cos"] = window(*angle_window(lim.alpha_min_deg, lim.alpha_max_deg))
    if lim.glide_slope_min_deg is not None:
        v["cone_tan"] = math.tan(math.radians(lim.glide_slope_min_deg))
        v["cone_ceiling"] = lim.glide_slope_ceiling if lim.glide_slope_ceiling is not None else 1e7
    m_s = float(vehicle.mass.structural_mass)
    v["m_touchdown_min"] = minimum_touchdown_mass(vehicle) if lim.propellant_reserve is not None else m_s - 1e3
    if lim.touchdown_attitude_max_deg is not None:
        v["attitude_max"] = math.radians(lim.touchdown_attitude_max_deg)
    if lim.touchdown_gamma_min_deg is not None:
        v["td_gamma_lo"] = math.radians(lim.touchdown_gamma_min_deg)
    if lim.touchdown_gamma_max_deg is not None:
        v["td_gamma_hi"] = math.radians(lim.touchdown_gamma_max_deg)
    v["td_alpha_center"], v["td_alpha_cos"] = window(*angle_window(lim.touchdown_alpha_min_deg,
                                                                   lim.touchdown_alpha_max_deg))
    return LimitValues(values=v, active=tuple(lim.active), landing_qbar=q_land)


# ------------------------------------------------------------------------------------ NLP rows
class Rows:
    """The limit rows of one ``DownrangeProblem`` (``path_constraints``, ``boundary_constraints``):
    ``problem`` gives the dynamics (its ``output_rhs``), the model parameters ``p_model``, the state and
    OCP-parameter names; ``first`` the index of the first limit parameter in the OCP parameter vector."""

    def __init__(self, problem, first: int):
        self.problem, self.first = problem, first
        dyn = problem.dynamics
        self.out_index = {n: i for i, n in enumerate(dyn.output_names)}
        self.n_phys, self.n_act = problem.n_phys, len(problem.actuator_names)
        self.names = problem.state_names

    def par(self, p, name):
        return p[self.first + PARAMETERS.index(name)]

    def outputs(self, x, pm):
        """The dynamics' outputs at state x (physical states, then actuators) as {name: expression}."""
        y = self.problem.dynamics.output_rhs(x[:self.n_phys], x[self.n_phys:self.n_phys + self.n_act], pm)
        return {n: y[i] for n, i in self.out_index.items()}

    def state(self, x, name):
        return x[self.names.index(name)]

    def path(self, pm, R: float, trim_row=None) -> Constraint:
        """The path rows (module docstring) as one vector constraint named "limits", rows ``PATH_ROWS``
        (plus "trim" when ``trim_row(x, u, outputs) -> expression`` is given): the dynamics' outputs,
        with their table look-ups, are evaluated once per point for all rows."""
        def rows(x, u, p):
            y = self.outputs(x, pm)
            allowed = qbar_allowed(self.state(x, "h"), self.par(p, "qbar_max"), self.par(p, "qbar_ground"),
                                   self.par(p, "h_approach"))
            d = R * (self.state(x, "theta_f") - self.state(x, "theta"))
            floor = soft_min(self.par(p, "cone_tan") * d, self.par(p, "cone_ceiling"))
            out = [(load_factor(y["lift"], y["drag"], y["thrust"], y["alpha"], y["mass"]) / self.par(p, "n_max")) ** 2,
                   y["dynamic_pressure"] / allowed,
                   sutton_graves_heat_rate(y["rho"], y["V"], self.par(p, "nose_radius")) / self.par(p, "heat_max"),
                   ca.cos(y["alpha"] - self.par(p, "alpha_center")) - self.par(p, "alpha_cos"),
                   (self.state(x, "h") - floor) / CONE_SCALE]
            if trim_row is not None:
                out.append(trim_row(x, u, y))
            return ca.vertcat(*out)

        n = len(PATH_ROWS) + (trim_row is not None)
        band = 0.5 * TRIM_CM_TOL  # a band, not an equality: imposed at the nodes and the interior check points
        lower = [-math.inf, -math.inf, -math.inf, 0.0, 0.0, -band][:n]  # alike, an equality over-determines the
        upper = [1.0, 1.0, 1.0, math.inf, math.inf, band][:n]  # flap polynomials (measured: 1083 first-solve iterations)
        return Constraint("limits", rows, lower=lower, upper=upper, scale=([1.0] * 5 + [band])[:n])

    def boundary(self, powered: bool, polar: bool, m_scale: float) -> list[Constraint]:
        """The touchdown rows (module docstring)."""
        def alpha_f(xf):
            if "alpha" in self.names:
                return self.state(xf, "alpha")
            return self.state(xf, "Theta") - ca.atan2(self.state(xf, "w"), self.state(xf, "u"))

        rows = [Constraint("touchdown_alpha", lambda x0, xf, tf, p: ca.cos(alpha_f(xf) - self.par(p, "td_alpha_center"))
                           - self.par(p, "td_alpha_cos"), lower=0.0, scale=1.0)]
        if polar:
            def gamma_window(x0, xf, tf, p):
                g = self.state(xf, "gamma")
                return ca.vertcat(g - self.par(p, "td_gamma_lo"), self.par(p, "td_gamma_hi") - g)
            rows.append(Constraint("touchdown_gamma", gamma_window, lower=[0.0, 0.0], scale=[1.0, 1.0]))
        if powered:
            rows.append(Constraint("propellant_reserve",
                                   lambda x0, xf, tf, p: (self.state(xf, "m") - self.par(p, "m_touchdown_min")) / m_scale,
                                   lower=0.0, scale=1.0))

            def attitude(x0, xf, tf, p):
                off = self.state(xf, "Theta") - 0.5 * math.pi
                return ca.vertcat(self.par(p, "attitude_max") - off, self.par(p, "attitude_max") + off)
            rows.append(Constraint("touchdown_attitude", attitude, lower=[0.0, 0.0], scale=[1.0, 1.0]))
        return rows


# ------------------------------------------------------------------------------------ the replay check
#: tolerance of the replay check, a fraction of each limit (of the window's half width for angles, of
#: the ceiling for the glide slope, of the reserve for the propellant); the rate limits 5 %
CHECK_TOL = 0.01
RATE_TOL = 0.05
#: least tolerance of an angle window [rad] (0.1 deg: a 5-deg attitude window would otherwise allow 0.05)
ANGLE_TOL_MIN = math.radians(0.1)
#: least tolerance of the propellant reserve [kg]: the replay's mass drift (measured 13 kg of 56 t, 0.02 %, at
#: ariane-lfbb 1000 m/s -30 deg min; the path check accepts 50 kg on the structural-mass bound)
MASS_TOL_MIN = 25.0



@dataclass
class Replay:
    """A dense replay: times ``t``, physical states ``x`` (n_phys, n), actuator values ``act`` and rates
    ``rates`` (n_act, n) as flown, the dynamics' outputs ``y`` {name: (n,)}, and the state at touchdown."""

    t: np.ndarray
    x: np.ndarray
    act: np.ndarray
    rates: np.ndarray
    y: dict


def _entry(peak, bound, margin, tol, unit_scale=1.0, **extra) -> dict:
    """One limit's record: its peak and bound (in the units of ``unit_scale``), the normalised margin
    (>= 0 inside; the fraction of the limit left), its tolerance, passed and active."""
    return dict(peak=float(peak) * unit_scale, bound=float(bound) * unit_scale, margin=float(margin),
                tolerance=float(tol), passed=bool(margin >= -tol), active=bool(margin <= tol), **extra)


def _window(angles, center, half, tol_min=ANGLE_TOL_MIN):
    off = np.abs(wrapped(np.asarray(angles) - center))
    tol = max(CHECK_TOL, tol_min / half)
    return float(off.max()), (half - float(off.max())) / half, tol


def replay_margins(problem, r: Replay) -> dict:
    """{limit name: record (``_entry``)} of every limit that is on, the actuator rates and the trim,
    evaluated on the dense replay ``r`` with the NLP's formulas (exact min() for the glide slope)."""
    v, lim, out = problem.vehicle, problem.vehicle.limits, {}
    names, y = problem.phys_state_names, r.y
    h, theta = r.x[names.index("h")], r.x[names.index("theta")]
    if lim.load_factor_max is not None:
        n = load_factor(y["lift"], y["drag"], y["thrust"], y["alpha"], y["mass"])
        k = int(np.argmax(n))
        out["load_factor"] = _entry(n[k], lim.load_factor_max, 1.0 - n[k] / lim.load_factor_max, CHECK_TOL, t=r.t[k])
    if lim.dynamic_pressure_max is not None:
        pv = problem.limits.values
        ratio = y["dynamic_pressure"] / qbar_allowed(h, pv["qbar_max"], pv["qbar_ground"], pv["h_approach"])
        k = int(np.argmax(ratio))
        out["dynamic_pressure"] = _entry(y["dynamic_pressure"][k], y["dynamic_pressure"][k] / ratio[k], 1.0 - ratio[k],
                                         CHECK_TOL, t=r.t[k], h=h[k])
    if lim.heat_rate_max is not None:
        q = sutton_graves_heat_rate(y["rho"], y["V"], lim.nose_radius)
        k = int(np.argmax(q))
        out["heat_rate"] = _entry(q[k], lim.heat_rate_max, 1.0 - q[k] / lim.heat_rate_max, CHECK_TOL, t=r.t[k])
    c, half = angle_window(lim.alpha_min_deg, lim.alpha_max_deg)
    if c is not None:
        peak, margin, tol = _window(y["alpha"], c, half)
        out["alpha_range"] = _entry(math.degrees(peak), math.degrees(half), margin, tol)
    if lim.glide_slope_min_deg is not None:
        d = problem.planet.radius * (theta[-1] - theta)
        floor = lim.glide_slope_floor(d)
        k = int(np.argmin(h - floor))
        ceiling = lim.glide_slope_ceiling if lim.glide_slope_ceiling is not None else max(float(h.max()), 1.0)
        out["glide_slope"] = _entry(floor[k] - h[k], 0.0, (h[k] - floor[k]) / ceiling, CHECK_TOL, t=r.t[k], h=h[k],
                                    distance=d[k])
    out.update(_touchdown_margins(problem, r))
    out.update(_rate_margins(problem, r))
    if problem.settings.trim == "moment":
        out["trim"] = _trim_margin(problem, r)
    return out


def _touchdown_margins(problem, r: Replay) -> dict:
    v, lim, out = problem.vehicle, problem.vehicle.limits, {}
    names, pol = problem.phys_state_names, problem.dynamics.polar_state(r.x[:, -1])
    if lim.propellant_reserve is not None:
        m_min = minimum_touchdown_mass(v)
        reserve = max(m_min - float(v.mass.structural_mass), MASS_TOL_MIN)
        m_f = float(r.x[names.index("m"), -1])
        out["propellant_reserve"] = _entry(m_f, m_min, (m_f - m_min) / reserve, max(CHECK_TOL, MASS_TOL_MIN / reserve))
    if lim.touchdown_attitude_max_deg is not None:
        tilt = abs(float(r.act[problem.actuator_names.index("Theta"), -1]) - 0.5 * math.pi)
        half = math.radians(lim.touchdown_attitude_max_deg)
        tol = max(CHECK_TOL, ANGLE_TOL_MIN / max(half, ANGLE_TOL_MIN))
        out["touchdown_attitude"] = _entry(math.degrees(tilt), lim.touchdown_attitude_max_deg,
                                           (half - tilt) / max(half, ANGLE_TOL_MIN), tol)
    c, half = angle_window(lim.touchdown_gamma_min_deg, lim.touchdown_gamma_max_deg)
    if c is not None and "gamma" in names:
        peak, margin, tol = _window([pol.gamma], c, half)
        out["touchdown_gamma"] = _entry(math.degrees(pol.gamma), math.degrees(half), margin, tol)
    c, half = angle_window(lim.touchdown_alpha_min_deg, lim.touchdown_alpha_max_deg)
    if c is not None:
        a_f = float(r.y["alpha"][-1])
        peak, margin, tol = _window([a_f], c, half)
        out["touchdown_alpha"] = _entry(math.degrees(a_f), math.degrees(half), margin, tol)
    return out


def _rate_margins(problem, r: Replay) -> dict:
    """The actuator rates as flown (the state polynomials' derivatives) against their limits."""
    out = {}
    for k, name in enumerate(problem.actuator_names):
        rate = np.abs(r.rates[k])
        j = int(np.argmax(rate))
        rmax = problem.rate_max[k]
        out[f"rate_{name}"] = _entry(rate[j], rmax, 1.0 - rate[j] / rmax, RATE_TOL, t=r.t[j])
    return out


def _trim_margin(problem, r: Replay) -> dict:
    """Whether every replayed point is trimmable (an untrimmable alpha is not flown): the pitching moment
    about the centre of gravity must be balanceable by deflections inside their limits plus, powered, the
    gimbal at full angle.  The moment range over the deflection box is sampled (TRIM_SAMPLES per group,
    and the deflections as flown: Cm need not be monotone in a deflection); the distance of zero from it, over
    max(qbar, TRIM_QBAR_FLOOR) S l_ref, must stay within TRIM_CM_TOL.  The polynomials as flown are not
    judged against Cm = 0 between the nodes: a real vehicle trims with a slightly different deflection
    there; their largest residual is recorded (``flown_cm``)."""
    v, y = problem.vehicle, r.y
    S, l_ref = float(v.reference.S_ref), float(v.reference.l_ref)
    grid = itertools.product(*[np.radians(np.linspace(f.deflection_min_deg, f.deflection_max_deg, TRIM_SAMPLES))
                               for f in v.flaps])
    cm = np.stack([y["Cm"]] + [problem.aero(y["mach"], y["alpha"], np.array(c) if len(c) > 1 else c[0]).Cm
                               for c in grid])
    gimbal = np.zeros_like(y["Cm"])
    if "gimbal" in problem.control_names:
        lever = float(v.engine.gimbal_station) - float(v.mass.x_cg)
        gimbal = y["thrust"] * lever * math.sin(math.radians(float(v.engine.gimbal_max_deg)))
    qsl = y["dynamic_pressure"] * S * l_ref
    lo, hi = qsl * cm.min(axis=0) - gimbal, qsl * cm.max(axis=0) + gimbal
    scale = np.maximum(y["dynamic_pressure"], TRIM_QBAR_FLOOR) * S * l_ref
    excess = (np.maximum(lo, 0.0) + np.maximum(-hi, 0.0)) / scale
    k = int(np.argmax(excess))
    flown_cm = float(np.max(np.abs(qsl * y["Cm"]) / scale))  # the aerodynamic moment alone (gimbal not replayed)
    return _entry(excess[k], 0.0, -float(excess[k]), TRIM_CM_TOL, t=r.t[k], alpha_deg=math.degrees(y["alpha"][k]),
                  mach=float(y["mach"][k]), flown_cm=flown_cm) | {"active": False}


def notes(problem) -> list[str]:
    """What a report must say about how the limits were applied (the dynamic pressure near the ground)."""
    v = problem.limits.values
    if v["qbar_ground"] <= v["qbar_max"]:
        return []
    return [f"the approach below {v['h_approach'] / 1e3:.3g} km is flown at the landing condition's qbar: the "
            f"dynamic-pressure limit {v['qbar_max'] / 1e3:.4g} kPa rises there to {v['qbar_ground'] / 1e3:.4g} kPa at "
            f"h = 0 (the landing condition's {problem.limits.landing_qbar / 1e3:.4g} kPa + {100 * LANDING_QBAR_MARGIN:g} %)"]


def flown(problem, r: Replay) -> dict:
    """What the replay flew (``Solution`` fields): peak load factor [g0], dynamic pressure [Pa] and heat
    rate [W/m^2] (at the nose radius of the limits; None without one), the angle-of-attack range [deg] on
    one continuous branch (the booster's tail-first flight near 180 deg is not split at +-180), the
    propellant left [kg] (powered), the touchdown pitch attitude above the local horizontal and flight-path
    angle [deg]."""
    v, y, names = problem.vehicle, r.y, problem.phys_state_names
    rn = v.limits.nose_radius
    alpha = np.unwrap(y["alpha"])
    alpha = alpha - 2.0 * np.pi * np.round((np.median(alpha)) / (2.0 * np.pi))
    pol = problem.dynamics.polar_state(r.x[:, -1])
    attitude = (float(r.act[problem.actuator_names.index("Theta"), -1]) if "Theta" in problem.actuator_names
                else float(y["alpha"][-1]) + pol.gamma)
    return {"peak_load_factor": float(load_factor(y["lift"], y["drag"], y["thrust"], y["alpha"], y["mass"]).max()),
            "peak_dynamic_pressure": float(y["dynamic_pressure"].max()),
            "peak_heat_rate": None if rn is None else float(sutton_graves_heat_rate(y["rho"], y["V"], rn).max()),
            "alpha_min_deg": math.degrees(float(alpha.min())), "alpha_max_deg": math.degrees(float(alpha.max())),
            "propellant_left": (float(r.x[names.index("m"), -1]) - float(v.mass.structural_mass)
                                if "m" in names else None),
            "touchdown_attitude_deg": math.degrees(attitude), "touchdown_gamma_deg": math.degrees(pol.gamma)}

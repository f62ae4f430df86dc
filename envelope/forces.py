"""Forces on a planar vehicle at one state, the engine's thrust law, and the model parameter vector.

Used by every model of ``envelope.dynamics`` (and on numbers by the downrange pre-check and guesses):
gravity g = mu / r^2 (thesis ch. 3.2, errata item 2), lift, drag and pitching moment from the
aerodynamic model (thesis ch. 2.3, errata item 5), and thrust.

Thrust (errata item 8). Thesis ch. 2.3: T = mdot Isp g0 + (p_e - p_a) A with A the *nozzle exit
area* (not the body base area). The pressure term is the thrust of the engine at its design mass
flow; with the engine throttled or off it cannot stay at full value (an engine at mdot = 0 would
otherwise push with (p_e - p_a) A_e, about 130 kN at altitude for a 3.5 m^2 exit). For a fixed
nozzle the exit pressure scales with chamber pressure and so with mass flow (Sutton & Biblarz,
*Rocket Propulsion Elements*, 9th ed., 2017, eqs. 3-24 and 3-30), which makes the pressure thrust
proportional to throttle. Default law (``thrust_pressure="throttled"``):

    T = mdot Isp g0 + (mdot / mdot_ref) (p_exit - p_atm) A_exit,     mdot_ref = engine.mdot_max,

exact at full throttle (where p_exit is quoted) and zero when the engine is off.
``thrust_pressure="constant"`` gives the thesis's literal law (pressure term independent of mdot).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from envelope.planet import G0, Planet
from envelope.symbolic import lookups

__all__ = ["PARAM_NAMES", "THRUST_PRESSURE_LAWS", "thrust_force", "default_params", "Forces"]

#: Parameter vector layout shared by every planar model (``Dynamics.param_names``).
PARAM_NAMES = ("mu", "R", "S_ref", "l_ref", "mass", "I_yy", "isp", "p_exit", "A_exit", "mdot_ref")
THRUST_PRESSURE_LAWS = ("throttled", "constant")


def thrust_force(mdot, p_atm, isp, p_exit, A_exit, mdot_ref, law="throttled"):
    """Engine thrust [N] (module docstring, errata item 8); numpy or CasADi inputs."""
    momentum = mdot * isp * G0  # thesis ch. 2.3: V_e = Isp g0
    if law == "throttled":
        return momentum + (mdot / mdot_ref) * (p_exit - p_atm) * A_exit
    if law == "constant":
        return momentum + (p_exit - p_atm) * A_exit
    raise ValueError(f"thrust_pressure = {law!r}: allowed {THRUST_PRESSURE_LAWS}")


def _attr(obj, path, default=None):
    for part in path.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            return default
    return obj


def default_params(vehicle, planet: Planet) -> np.ndarray:
    """Parameter vector (layout ``PARAM_NAMES``) from a vehicle and a planet.

    Missing engine data (a glider) give zeros; mdot_ref = 1 then, to keep the thrust law finite.
    """
    engine = getattr(vehicle, "engine", None)
    values = {
        "mu": planet.mu,
        "R": planet.radius,
        "S_ref": _attr(vehicle, "reference.S_ref"),
        "l_ref": _attr(vehicle, "reference.l_ref"),
        "mass": _attr(vehicle, "mass.mass"),
        "I_yy": _attr(vehicle, "mass.I_yy", 0.0),
        "isp": _attr(engine, "isp", 0.0) if engine is not None else 0.0,
        "p_exit": _attr(engine, "p_exit", 0.0) if engine is not None else 0.0,
        "A_exit": _attr(engine, "A_exit", 0.0) if engine is not None else 0.0,
        "mdot_ref": _attr(engine, "mdot_max", 1.0) if engine is not None else 1.0,
    }
    for key in ("S_ref", "l_ref", "mass"):
        v = values[key]
        if v is None or not np.isfinite(v) or v <= 0:
            raise ValueError(f"vehicle {key} = {v!r}: must be a finite number > 0")
    if values["mdot_ref"] is None or values["mdot_ref"] <= 0:
        values["mdot_ref"] = 1.0
    return np.array([float(values[k] or 0.0) for k in PARAM_NAMES])


class Forces:
    """Aerodynamic and thrust forces at one state, shared by all planar models."""

    def __init__(self, p, h, V, alpha, delta, mdot, aero, atmosphere, law, V_scaled=None):
        P = {name: p[i] for i, name in enumerate(PARAM_NAMES)}
        self.P = P
        self.r = P["R"] + h
        self.g = P["mu"] / (self.r * self.r)  # thesis ch. 3.2, errata item 2
        rho, p_atm, _, a = lookups.call(getattr(atmosphere, "evaluate", atmosphere.function), h)
        self.rho, self.p_atm = rho, p_atm
        self.V = V
        self.mach = V / a
        self.qbar = 0.5 * rho * V * V
        if aero is None:
            CL = CD = Cm = 0.0 * V
        else:
            d = delta if delta.numel() > 0 else ca.DM.zeros(aero.n_delta, 1)
            CL, CD, Cm = aero.evaluate(self.mach, alpha, d)
        self.CL, self.CD, self.Cm = CL, CD, Cm
        # thesis ch. 2.3: L = qbar S CL, D = qbar S CD, M = qbar S l Cm (errata item 5)
        self.lift = self.qbar * P["S_ref"] * CL
        self.drag = self.qbar * P["S_ref"] * CD
        self.moment = self.qbar * P["S_ref"] * P["l_ref"] * Cm
        # L / V and D / V without dividing by V (local-horizontal model)
        self.lift_over_V = 0.5 * rho * V * P["S_ref"] * CL
        self.drag_over_V = 0.5 * rho * V * P["S_ref"] * CD
        if mdot is None:
            self.thrust = 0.0 * V
        else:
            self.thrust = thrust_force(mdot, p_atm, P["isp"], P["p_exit"], P["A_exit"], P["mdot_ref"], law)

    def load_factor(self, alpha, m):
        """Sensed (non-gravitational) acceleration over g0, from wind-axis force components."""
        fx = self.thrust * ca.cos(alpha) - self.drag
        fz = self.lift + self.thrust * ca.sin(alpha)
        return ca.sqrt(fx * fx + fz * fz) / (m * G0)

"""Physical pre-checks before IPOPT: cheap necessary conditions whose failure proves infeasibility.

Vertical landing (vehicle with an engine; errata items 8, 11; ocp-notes: IPOPT needs hundreds of
iterations to say what this says at once).  At touchdown the booster descends at V_land = 5 m/s,
where the aerodynamic force is negligible (we bound it by the table's largest |C| at that Mach over
all alpha and deflections, times qbar S).  To arrive at w = -V_land from above, the vertical
acceleration must be >= 0 somewhere on the way down at speeds near V_land, which needs

    T_max(h = 0) + F_aero,max(V_land) >= m_land g(0),    T_max = mdot_max Isp g0 + (p_exit - p_atm(0)) A_exit

(thesis ch. 2.3 with the nozzle exit area, errata item 8; g(0) = mu / R^2, errata item 2), at the
lightest possible landing mass m_land = structural mass.  If even that fails, no trajectory lands.
Also: the entry mass must not be below the structural mass.

Glider: reaching V_land at h = 0 needs specific energy: drag only removes energy, so
V0^2/2 - mu/(R + h0) >= V_land^2/2 - mu/R is necessary.

Limits (``vehicle.limits``; issue 13 item 5).  The entry state is fixed, so a limit that its dynamic
pressure or stagnation heat rate already breaks (the qbar and Sutton-Graves formulas of
``path_limits``) cannot be kept; nor can the load-factor limit of a glider if even the least aerodynamic
force over the allowed angles of attack and deflections, qbar S min|C_R| / (m g0), exceeds it; nor a
propellant reserve above the entry mass.  The landing condition's own heat rate is checked the same way.

Glider pull-out (a necessary condition for the load-factor and dynamic-pressure limits).  Vertically,
dw/dt = F_v / m - g + u^2 / r with |F_v| <= |F_aero| <= min(n_max g0 m, qbar_cap S C_max) and
qbar_cap = min(rho V^2 / 2, qbar_allowed(h)); speed is bounded by the energy, V^2 <= V_E(h)^2 =
V0^2 + 2 (mu / (R + h) - mu / (R + h0)) (drag only removes energy), and C_max = max hypot(CL, CD) over
the table's Mach numbers, the allowed angles of attack and the deflections.  So dw/dt <= A(h), A
evaluated at V_E, and while the vehicle descends (dh = w dt), w^2(h) >= W^2(h) = w0^2 - 2 int_h^h0 A.
If W^2 > 0 all the way down (the descent cannot be stopped) and W^2(0) exceeds the touchdown sink rate
(V_land sin(gamma), the steepest allowed touchdown flight-path angle) squared, no trajectory lands
within the limits.
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.limits import minimum_touchdown_mass, sutton_graves_heat_rate
from envelope.downrange import path_limits
from envelope.dynamics import G0, thrust_force

#: altitude samples of the pull-out integral (trapezoid rule; 20 m steps from 80 km)
PULL_OUT_SAMPLES = 4001


def booster_thrust_to_weight(vehicle, atmosphere, planet) -> dict:
    """Sea-level numbers of the vertical-landing check (module docstring)."""
    e = vehicle.engine
    p_sl = float(np.asarray(atmosphere(0.0).p).reshape(-1)[0])
    T = float(thrust_force(e.mdot_max, p_sl, e.isp, e.p_exit, e.A_exit, e.mdot_max))
    g = planet.mu / planet.radius**2
    m_land = float(vehicle.mass.structural_mass)
    return {"thrust_max_sea_level_N": T, "p_atm_sea_level_Pa": p_sl, "gravity_ground": g,
            "landing_mass_min_kg": m_land, "weight_N": m_land * g, "thrust_to_weight": T / (m_land * g)}


def _aero_force_bound(vehicle, aero, atmosphere, speed) -> float:
    st = atmosphere(0.0)
    rho, a = float(np.asarray(st.rho).reshape(-1)[0]), float(np.asarray(st.a).reshape(-1)[0])
    alpha = np.radians(np.linspace(-180.0, 180.0, 361))
    cmax = 0.0
    lims = [(math.radians(f.deflection_min_deg), math.radians(f.deflection_max_deg)) for f in (vehicle.flaps or ())]
    for d in ([0.0] + [x for lim in lims for x in lim]):
        c = aero(np.full_like(alpha, speed / a), alpha, d)
        cmax = max(cmax, float(np.max(np.hypot(c.CL, c.CD))))
    return 0.5 * rho * speed**2 * vehicle.reference.S_ref * cmax


def _allowed_coefficients(vehicle, aero, mach, flap_values=None):
    """hypot(CL, CD) over the allowed angles of attack (the limits' window, else the circle) and the flap
    limits (every group together) at the Mach numbers ``mach``: (min, max) per Mach (arrays)."""
    lim = vehicle.limits
    lo, hi = ((lim.alpha_min_deg, lim.alpha_max_deg) if lim.alpha_min_deg is not None and lim.alpha_max_deg is not None
              else (-180.0, 180.0))
    alpha = np.radians(np.linspace(lo, hi, 121))
    flaps = flap_values if flap_values is not None else [0.0] + [math.radians(x) for f in (vehicle.flaps or ())
                                                                 for x in (f.deflection_min_deg, f.deflection_max_deg)]
    M, A = np.meshgrid(np.atleast_1d(mach), alpha, indexing="ij")
    c = np.stack([np.hypot(*aero(M, A, d)[:2]) for d in flaps])
    return c.min(axis=(0, 2)), c.max(axis=(0, 2))


def _state_limits(vehicle, aero, atmosphere, v0, h0, numbers) -> str:
    """The reason the entry state (or the landing condition) already breaks a limit, or ''."""
    lim, pv = vehicle.limits, path_limits.limit_values(vehicle, _sea_level(atmosphere, "rho")).values
    st = atmosphere(h0)
    rho, a = float(np.asarray(st.rho).reshape(-1)[0]), float(np.asarray(st.a).reshape(-1)[0])
    qbar = 0.5 * rho * v0 * v0
    numbers.update(entry_dynamic_pressure=qbar)
    if lim.heat_rate_max is not None:
        for where, r, V in (("the entry state", rho, v0), ("the landing condition", _sea_level(atmosphere, "rho"),
                                                           float(vehicle.landing.speed))):
            q = float(sutton_graves_heat_rate(r, V, lim.nose_radius))
            numbers[f"heat_rate_{where.split()[-1]}"] = q
            if q > lim.heat_rate_max:
                numbers["binding"] = "heat_rate"
                return (f"heat_rate_max = {lim.heat_rate_max / 1e3:.4g} kW/m^2 is broken at {where} already: "
                        f"Sutton-Graves {q / 1e3:.4g} kW/m^2 at {V:g} m/s, rho {r:.4g} kg/m^3, nose radius "
                        f"{lim.nose_radius:g} m")
    allowed = float(path_limits.qbar_allowed(h0, pv["qbar_max"], pv["qbar_ground"], pv["h_approach"]))
    if lim.dynamic_pressure_max is not None and qbar > allowed:
        numbers["binding"] = "dynamic_pressure"
        return (f"dynamic_pressure_max = {allowed / 1e3:.4g} kPa (at {h0 / 1e3:g} km) is broken at the entry state "
                f"already: {qbar / 1e3:.4g} kPa")
    if lim.load_factor_max is not None and vehicle.engine is None and aero is not None:
        n_min = qbar * vehicle.reference.S_ref * float(_allowed_coefficients(vehicle, aero, v0 / a)[0][0]) / (
            vehicle.mass.mass * G0)
        numbers["entry_load_factor_min"] = n_min
        if n_min > lim.load_factor_max:
            numbers["binding"] = "load_factor"
            return (f"load_factor_max = {lim.load_factor_max:g} g is broken at the entry state already: the least "
                    f"aerodynamic force over the allowed angles of attack is {n_min:.3g} g")
    if lim.propellant_reserve is not None and minimum_touchdown_mass(vehicle) > vehicle.mass.mass:
        numbers["binding"] = "propellant_reserve"
        return (f"propellant_reserve: the least touchdown mass {minimum_touchdown_mass(vehicle):g} kg exceeds the "
                f"entry mass {vehicle.mass.mass:g} kg")
    return ""


def _sea_level(atmosphere, field: str) -> float:
    return float(np.asarray(getattr(atmosphere(0.0), field)).reshape(-1)[0])


def glider_pull_out(vehicle, aero, atmosphere, planet, v0, gamma0, h0) -> dict:
    """The pull-out bound of the module docstring: {"W0": the least sink rate at h = 0 [m/s] (0 when the
    descent can be stopped on the way), "sink_allowed": the touchdown sink rate allowed, "C_max"}."""
    lim, pv = vehicle.limits, path_limits.limit_values(vehicle, _sea_level(atmosphere, "rho")).values
    h = np.linspace(h0, 0.0, PULL_OUT_SAMPLES)
    mu, R = planet.mu, planet.radius
    V2 = v0 * v0 + 2.0 * (mu / (R + h) - mu / (R + h0))
    st = atmosphere(h)
    rho, a = np.asarray(st.rho, float).reshape(-1), np.asarray(st.a, float).reshape(-1)
    mach = np.linspace(0.0, float(np.sqrt(V2.max()) / a.min()), 41)
    c_max = float(_allowed_coefficients(vehicle, aero, mach)[1].max())
    q_cap = np.minimum(0.5 * rho * V2, path_limits.qbar_allowed(h, pv["qbar_max"], pv["qbar_ground"], pv["h_approach"]))
    accel = q_cap * vehicle.reference.S_ref * c_max / vehicle.mass.mass
    if lim.load_factor_max is not None:
        accel = np.minimum(accel, lim.load_factor_max * G0)
    A = accel - mu / (R + h) ** 2 + V2 / (R + h)
    W2 = (v0 * math.sin(gamma0)) ** 2 - 2.0 * np.concatenate([[0.0], np.cumsum(0.5 * (A[1:] + A[:-1]) * -np.diff(h))])
    gamma_f = vehicle.landing.flight_path_angle_deg  # the steepest touchdown allowed
    if gamma_f is None:
        gamma_f = lim.touchdown_gamma_min_deg if lim.touchdown_gamma_min_deg is not None else -90.0
    sink = float(vehicle.landing.speed) * abs(math.sin(math.radians(gamma_f)))
    stopped = not (W2[1:] > 0.0).all()
    return {"W0": 0.0 if stopped else float(math.sqrt(W2[-1])), "sink_allowed": sink, "C_max": c_max}


def precheck(vehicle, aero, atmosphere, planet, v0: float, h0: float, gamma0_deg: float | None = None
             ) -> tuple[bool, str, dict]:
    """(feasible_so_far, reason, numbers).  ``feasible_so_far`` False proves infeasibility.
    ``gamma0_deg`` (the entry flight-path angle) enables the glider pull-out bound."""
    ok, reason, numbers = _landing_precheck(vehicle, aero, atmosphere, planet, v0, h0)
    if not ok or not vehicle.limits.enabled:
        return ok, reason, numbers
    reason = _state_limits(vehicle, aero, atmosphere, v0, h0, numbers)
    if reason:
        return False, reason, numbers
    if vehicle.engine is None and gamma0_deg is not None and aero is not None and (
            vehicle.limits.load_factor_max is not None or vehicle.limits.dynamic_pressure_max is not None):
        po = glider_pull_out(vehicle, aero, atmosphere, planet, v0, math.radians(gamma0_deg), h0)
        numbers["pull_out"] = po
        if po["W0"] > po["sink_allowed"]:
            numbers["binding"] = "load_factor" if vehicle.limits.load_factor_max is not None else "dynamic_pressure"
            return False, (f"load_factor_max / dynamic_pressure_max: the descent from gamma0 = {gamma0_deg:g} deg cannot "
                           f"be stopped -- even {vehicle.limits.load_factor_max:g} g of aerodynamic force (C_R <= "
                           f"{po['C_max']:.3g} at qbar within its limit) leaves at least {po['W0']:.0f} m/s of sink at "
                           f"the ground, the touchdown allows {po['sink_allowed']:.0f} m/s"), numbers
    return True, "", numbers


def _landing_precheck(vehicle, aero, atmosphere, planet, v0: float, h0: float) -> tuple[bool, str, dict]:
    """The landing itself (module docstring: thrust/weight of the booster, energy of the glider)."""
    if vehicle.engine is not None:
        n = booster_thrust_to_weight(vehicle, atmosphere, planet)
        V_land = float(vehicle.landing.speed)
        F_aero = _aero_force_bound(vehicle, aero, atmosphere, V_land) if aero is not None else 0.0
        n["aero_force_bound_at_landing_speed_N"] = F_aero
        if vehicle.mass.mass < vehicle.mass.structural_mass:
            n["binding"] = "mass"
            return False, (f"entry mass {vehicle.mass.mass:g} kg is below the structural mass "
                           f"{vehicle.mass.structural_mass:g} kg"), n
        if n["thrust_max_sea_level_N"] + F_aero < n["weight_N"]:
            e = vehicle.engine
            reason = (f"vertical landing impossible: thrust/weight at touchdown {n['thrust_to_weight']:.3f} < 1 -- "
                      f"maximum sea-level thrust {n['thrust_max_sea_level_N'] / 1e3:.1f} kN (mdot_max {e.mdot_max:g} kg/s, "
                      f"Isp {e.isp:g} s, nozzle exit {e.A_exit:g} m^2 at p_exit {e.p_exit:g} Pa vs p_atm "
                      f"{n['p_atm_sea_level_Pa']:.0f} Pa) against the weight {n['weight_N'] / 1e3:.1f} kN at the lightest "
                      f"landing mass {n['landing_mass_min_kg']:g} kg (structural, g = {n['gravity_ground']:.4f} m/s^2); "
                      f"aerodynamic force at {V_land:g} m/s at most {F_aero / 1e3:.2f} kN")
            n["binding"] = "thrust_to_weight"
            return False, reason, n
        return True, "", n
    V_land = float(vehicle.landing.speed)
    e0 = planet.specific_energy(v0, h0)
    ef = planet.specific_energy(V_land, 0.0)
    n = {"specific_energy_entry": e0, "specific_energy_landing": ef}
    if e0 < ef:
        n["binding"] = "energy"
        return False, (f"entry specific energy {e0:.6g} J/kg is below the landing energy {ef:.6g} J/kg "
                       f"(V = {V_land:g} m/s at h = 0): drag cannot add energy"), n
    return True, "", n

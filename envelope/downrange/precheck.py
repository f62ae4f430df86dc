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
"""

from __future__ import annotations

import math

import numpy as np

from envelope.dynamics import G0, thrust_force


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


def precheck(vehicle, aero, atmosphere, planet, v0: float, h0: float) -> tuple[bool, str, dict]:
    """(feasible_so_far, reason, numbers).  ``feasible_so_far`` False proves infeasibility."""
    if vehicle.engine is not None:
        n = booster_thrust_to_weight(vehicle, atmosphere, planet)
        V_land = float(vehicle.landing.speed)
        F_aero = _aero_force_bound(vehicle, aero, atmosphere, V_land) if aero is not None else 0.0
        n["aero_force_bound_at_landing_speed_N"] = F_aero
        if vehicle.mass.mass < vehicle.mass.structural_mass:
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
            return False, reason, n
        return True, "", n
    V_land = float(vehicle.landing.speed)
    e0 = planet.specific_energy(v0, h0)
    ef = planet.specific_energy(V_land, 0.0)
    n = {"specific_energy_entry": e0, "specific_energy_landing": ef}
    if e0 < ef:
        return False, (f"entry specific energy {e0:.6g} J/kg is below the landing energy {ef:.6g} J/kg "
                       f"(V = {V_land:g} m/s at h = 0): drag cannot add energy"), n
    return True, "", n

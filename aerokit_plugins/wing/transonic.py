"""Transonic wing (exposed panels): Krasnov's transonic similarity for lift, wave drag from the critical Mach
number, and C1 bridges to supersonic theory through M = 1 .. JOIN_MACH."""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import bounded_cache, memoize
from aerokit.method import Accuracy, Component, ComponentMethod, Regime, Validity

from .airfoil import (beta2_normal_transonic, blunt_leading_edge_drag, critical_mach, form_factor_increment,
                      section, section_lift_slope, wave_drag_thickness)
from .common import cm_ac_exposed, exposed_wing, friction_drag, hermite, mach_slope, to_vehicle, wind_to_body
from .planform import ExposedWing
from .subsonic import induced_drag_factor, subsonic_lift_slope, subsonic_x_ac
from .supersonic import supersonic_lift_and_drag_factors, supersonic_x_ac

#: Mach number from which the supersonic theory (planform/linear, Busemann) is used as is; between
#: M = 1 and here the lift slope, drag-due-to-lift factor and section slope are cubic-Hermite bridges
#: (values and Mach slopes matched at both ends), x_ac from the critical Mach number to here.  1.4: where
#: DATCOM 4.1.3.2 starts its supersonic charts and Digital DATCOM's transonic fairing ends (TRSONI/TRANWG);
#: linear theory nearer M 1 overpredicts (issue 15; it was 1.2)
JOIN_MACH = 1.4

#: end values and slopes of the bridges (``_bridge``) by (exposed wing, quantity, ends): wing-only numbers,
#: computed once per wing instead of once per call (each costs several supersonic planform integrals)
_BRIDGE_ENDS = bounded_cache("aerokit_plugins.wing.transonic bridge ends", maxsize=1024)


def transonic_lift_slope(w: ExposedWing, a0: float, mach):
    """(CL_alpha, delta) for M <= 1: the subsonic formula with beta^2 + tan^2 L_c/2 = beta_n,eff^2 / cos^2 L_c/2,
    beta_n,eff^2 from Krasnov's transonic similarity (airfoil.beta2_normal_transonic)."""
    L = w.sweep(0.5)
    b2t2 = beta2_normal_transonic(mach, w.thickness_ratio, L) / math.cos(L) ** 2
    CLa, _, delta = subsonic_lift_slope(w, a0, b2t2)
    return CLa, delta


def transonic_lift_slope_bridge(w: ExposedWing, mach):
    """CL_alpha (per rad on S_e) from the subsonic side (``transonic_lift_slope``) at M <= 1 to the supersonic
    theory (``supersonic_lift_and_drag_factors``) at M >= JOIN_MACH, a C1 cubic in between that does not
    overshoot its end values (``monotone_end_slopes``: where the linear-theory slope falls steeply from
    M 1.4, e.g. unswept wings, the join is then C0); the transonic method's slope, and the supersonic
    method's below JOIN_MACH."""
    a0 = section_lift_slope(w.thickness_ratio)
    M = np.atleast_1d(np.asarray(mach, dtype=float))
    return _bridge(M, lambda m: transonic_lift_slope(w, a0, m)[0],
                   lambda m: supersonic_lift_and_drag_factors(w, m)[0], 1.0, JOIN_MACH, monotone=True,
                   key=(w, "CL_alpha"))


def monotone_end_slopes(f0: float, s0: float, f1: float, s1: float, h: float) -> tuple[float, float]:
    """End slopes of a cubic Hermite limited so that it stays between f0 and f1 (Fritsch & Carlson, SIAM J.
    Numer. Anal. 17, 1980): a slope against the secant is set to 0, and (s0, s1) are scaled into the circle
    of radius 3 secants.  Unchanged (the bridge stays C1) when the cubic is monotone already."""
    secant = (f1 - f0) / h
    if secant == 0.0:
        return 0.0, 0.0
    s0 = 0.0 if s0 * secant < 0.0 else s0
    s1 = 0.0 if s1 * secant < 0.0 else s1
    r = math.hypot(s0 / secant, s1 / secant)
    return (s0 * 3.0 / r, s1 * 3.0 / r) if r > 3.0 else (s0, s1)


def _bridge(M, sub, sup, m0: float, m1: float, d0=None, monotone: bool = False, key=None):
    """sub(M) for M <= m0, sup(M) for M >= m1, cubic Hermite in between (C1; with ``monotone`` the end
    slopes are limited so that the bridge does not overshoot its end values, ``monotone_end_slopes``).

    ``key``: a hashable value that determines ``sub`` and ``sup`` completely (the exposed wing and the
    quantity's name): the end values and slopes are then computed once per key (``_BRIDGE_ENDS``)."""

    def ends() -> tuple[float, float, float, float]:
        f0 = float(sub(np.array([m0]))[0])
        s0 = float(mach_slope(sub, np.array([m0]))[0]) if d0 is None else d0
        f1 = float(sup(np.array([m1]))[0])
        s1 = float(mach_slope(sup, np.array([m1]))[0])
        if monotone:
            s0, s1 = monotone_end_slopes(f0, s0, f1, s1, m1 - m0)
        return f0, s0, f1, s1

    f0, s0, f1, s1 = ends() if key is None else _BRIDGE_ENDS.get((key, m0, m1, d0, monotone), ends)
    lo, hi = M <= m0, M >= m1
    out = hermite(M, m0, f0, s0, m1, f1, s1)
    if np.any(lo):
        out[lo] = sub(M[lo])
    if np.any(hi):
        out[hi] = sup(M[hi])
    return out


@memoize(maxsize=256)
def _x_ac_chart_note(w: ExposedWing) -> str | None:
    """The note of ``supersonic_x_ac`` (chart read at a clamped A tan L_LE) for this wing, or None."""
    return supersonic_x_ac(w, np.array([JOIN_MACH]))[1]


class TransonicSimilarityWing(ComponentMethod):
    """Exposed wing, transonic: Krasnov transonic similarity lift, Korn/Lock critical Mach and wave-drag rise.

    * Lift: below M = 1 the subsonic (Krasnov/Helmbold) slope with 1 - Mn^2 held, above the section's
      critical Mach number, at von Karman's similarity parameter of the critical condition
      (thesis 4.2.2, its unreadable formula restored as CL/CL_PG = (t_cr/t)^(1/3)); from M = 1 to
      JOIN_MACH a C1 cubic bridge to the supersonic planform value.  CL = CL_alpha sin(a) cos(a).
    * Drag: profile drag as subsonic (faded out between M = 1 and JOIN_MACH), wave drag rising from 0 at
      the critical Mach number (Korn equation with simple sweep, Lock's offset) to Busemann's value
      (airfoil.wave_drag_thickness, the same function as the supersonic method), drag due to lift bridged
      from (1 + delta)/(pi A) to the supersonic 1/CL_alpha - k_T.
    * x_ac: DATCOM Fig. 4.1.4.2-30 (transonic a.c.) is only in Digital DATCOM's trancm.f and not extracted;
      instead a documented C1 cubic from the subsonic quarter-MAC value at the critical Mach number (zero
      slope) to the DATCOM Fig. 4.1.4.2-26 supersonic value and slope at JOIN_MACH.
    Valid M 0.6..JOIN_MACH (used in the bands 0.75..0.9 and 1.1..1.3), attached flow, |alpha| up to ~12 deg.
    """

    name = "krasnov-transonic-similarity"
    component = Component.WING
    regime = Regime.TRANSONIC
    source = ("thesis 4.2.2; Krasnov transonic similarity; von Karman (1947) / Spreiter NACA TN 2726; Korn-Lock "
              "critical Mach (Mason, Configuration Aerodynamics ch. 7); x_ac bridge instead of DATCOM 4.1.4.2-30")
    validity = Validity(mach=(0.6, JOIN_MACH), alpha_deg=(0.0, 12.0),
                        notes="x_ac is an interpolation, not DATCOM 4.1.4.2-30")
    version = "2"
    accuracy = Accuracy(
        CN=0.20, CA=0.30, Cm=0.25, cp=0.04,
        basis="estimate: transonic similarity and a bridged aerodynamic centre (no DATCOM 4.1.4.2-30): "
        "within 5 % of linear-theory neighbours (docs/validation.md row 9), but shock-induced separation is "
        "not modelled -- about twice the subsonic band")
    uses_deflection = False  # never reads flow.delta: evaluated once per (Mach, alpha)

    def applies_to(self, vehicle) -> bool:
        return vehicle.wing is not None

    def evaluate(self, vehicle, flow, upstream):
        w = exposed_wing(vehicle)
        sec = section(w.airfoil, w.thickness_ratio)
        n = flow.size
        M = np.asarray(flow.mach, dtype=float)
        a = flow.alpha + w.incidence
        a0 = section_lift_slope(w.thickness_ratio)

        def cla_sub(m):
            return transonic_lift_slope(w, a0, m)[0]

        def k_sub(m):
            return induced_drag_factor(w, transonic_lift_slope(w, a0, m)[1])

        def k_sup(m):
            cla, kT = supersonic_lift_and_drag_factors(w, m)
            return 1.0 / cla - kT

        def sec_sub(m):
            return a0 / np.sqrt(beta2_normal_transonic(m, w.thickness_ratio, 0.0))

        def sec_sup(m):
            return 4.0 / np.sqrt(m**2 - 1.0)

        from .subsonic import vortex_lift_factor  # imported here: the module's import block is shared

        def kv_sub(m):
            return vortex_lift_factor(w, cla_sub(m), k_sub(m))

        CLa = transonic_lift_slope_bridge(w, M)
        K = _bridge(M, k_sub, k_sup, 1.0, JOIN_MACH, key=(w, "k_induced"))
        CL = CLa * np.sin(a) * np.cos(a)
        CDi = K * CL**2
        # leading-edge-vortex normal force of the subsonic method, faded out from M 1 to JOIN_MACH (C1)
        CN_v = _bridge(M, kv_sub, np.zeros_like, 1.0, JOIN_MACH, key=(w, "vortex")) * np.sin(a) * np.abs(np.sin(a))

        CDf = friction_drag(upstream, n)
        k = w.area / vehicle.reference.S_ref
        u = np.clip((M - 1.0) / (JOIN_MACH - 1.0), 0.0, 1.0)
        fade = 1.0 - u * u * (3.0 - 2.0 * u)
        CDp_ref = CDf * form_factor_increment(sec) * fade
        CDp = CDp_ref / k
        CDw = wave_drag_thickness(M, sec, *w.sweep_line_coefficients()) + blunt_leading_edge_drag(
            M, sec, math.tan(w.sweep_le))
        CN, CA = wind_to_body(flow.alpha, CL + CN_v * np.cos(a), CDp + CDw + CDi + CN_v * np.sin(a))

        x_sub = subsonic_x_ac(w)
        # the a.c. bridge starts at the critical Mach number of the maximum-thickness line (Korn / Lock)
        m_cr = min(critical_mach(w.thickness_ratio, w.sweep(sec.x_tmax)), JOIN_MACH - 0.1)
        x_ac = _bridge(M, lambda m: np.full_like(m, x_sub), lambda m: supersonic_x_ac(w, m)[0], m_cr, JOIN_MACH,
                       d0=0.0, key=(w, "x_ac"))
        note = _x_ac_chart_note(w)
        outputs = {
            "CL_alpha_e": CLa,
            "CL_alpha_wing": CLa * k,
            "x_ac_wing": x_ac,
            "cl_alpha_section": _bridge(M, sec_sub, sec_sup, 1.0, JOIN_MACH, key=(w, "cl_alpha_section")),
            "CD0_wing": CDf + CDp_ref + CDw * k,
            "mach_critical_wing": np.full(n, m_cr),
            "k_induced_wing": K / k,
        }
        return to_vehicle(vehicle, flow, w, CN, CA, x_ac, cm_ac_exposed(w, M),
                          {"pressure": CDp, "wave": CDw, "induced": CDi, "vortex": CN_v * np.sin(a)}, outputs,
                          [note] if note else None)


METHODS = [TransonicSimilarityWing()]

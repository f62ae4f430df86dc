"""Subsonic plain-flap increments, DATCOM Sec. 6.1.1.1 (section), 6.1.4.1 (wing), moment from the
thin-airfoil centre of pressure of the flap loading (DATCOM 6.1.5.1's K_Lambda / K_P charts were not
available in numeric form)."""

from __future__ import annotations

import functools
import math

import numpy as np

from aerokit.cache import frozen, memoize
from aerokit.method import Accuracy, Component, ComponentMethod, Contribution, Regime, Validity, read_output
from aerokit_plugins.physics.thin_airfoil import cl_delta_thin_airfoil, cm_delta_quarter_chord_thin_airfoil
from aerokit_plugins.flap.panels import GroupResult, flap_panels, sum_groups
from aerokit_plugins.flap.runs import RunIndex
from aerokit_plugins.wing_body.interference import chart_clamped

#: Thickness correction of the section lift slope, (c_l_alpha)_theory = 2 pi (1 + 0.77 t/c): the exact
#: potential-flow lift slope of Joukowski sections (Abbott & von Doenhoff, Theory of Wing Sections, 1959,
#: Sec. 4.3), the reference DATCOM Fig. 6.1.1.1-39b's abscissa c_l_alpha / (c_l_alpha)_theory is taken to.
THICKNESS_LIFT_SLOPE_COEFF = 0.77

CHART_CL_DELTA_THEORY = "datcom-6.1.1.1-39a"
CHART_CL_DELTA_RATIO = "datcom-6.1.1.1-39b"
CHART_K_PRIME = "datcom-6.1.1.1-40"
CHART_ALPHA_DELTA_RATIO = "datcom-6.1.4.1-14"
CHART_K_B = "datcom-6.1.4.1-15"


#: spanwise strips a flap is cut into: DATCOM 6.1.4.1 evaluates the section effectiveness with the chord
#: ratio of the flapped span and weights it by the span factor K_b; on a tapered wing a constant-chord flap
#: has a chord ratio that changes along its span (0.18 to 0.64 on the Shuttle-like wing of issue 15), so
#: the effectiveness is integrated strip by strip with the K_b increments as weights (``flap_strips``).
N_FLAP_STRIPS = 8


class FlapStrips:
    """A flap (one group, both sides) cut into spanwise strips of equal width: ``eta_edges`` (strip edges
    on the theoretical semi-span, y / (b/2)), and at each strip's middle ``local_chord`` (wing chord, m),
    ``cf_over_c`` (flap chord over it) and ``x_le`` (wing leading edge, m from the nose)."""

    __slots__ = ("eta_edges", "local_chord", "cf_over_c", "x_le")

    def __init__(self, eta_edges: np.ndarray, local_chord: np.ndarray, cf_over_c: np.ndarray, x_le: np.ndarray):
        self.eta_edges, self.local_chord, self.cf_over_c, self.x_le = eta_edges, local_chord, cf_over_c, x_le


def flap_strips(vehicle, panel, n: int = N_FLAP_STRIPS) -> FlapStrips:
    """``panel`` (an ``aerokit_plugins.flap.panels.FlapPanel``) cut into ``n`` equal spanwise strips, with
    the chord ratio and the leading edge at each strip's middle."""
    return _strips_of(vehicle.geometry.wing, panel, n)


def _strips_of(w, panel, n: int) -> FlapStrips:
    y = np.linspace(panel.y_in, min(panel.y_out, w.semi_span), n + 1)
    y_mid = 0.5 * (y[1:] + y[:-1])
    c = np.asarray(w.chord_at(y_mid), dtype=float)
    return FlapStrips(eta_edges=np.minimum(y / w.semi_span, 1.0), local_chord=c, cf_over_c=panel.chord / c,
                      x_le=np.asarray(w.x_le_at(y_mid), dtype=float))


#: |delta| grid (deg) on which the high-deflection factor is made monotone (see ``effective_deflection``).
_DELTA_GRID_DEG = np.linspace(0.0, 60.0, 601)


@functools.lru_cache(maxsize=64)
def _monotone_delta_k(cf_over_c: float) -> tuple[np.ndarray, float]:
    """|delta| K'(|delta|) (deg) on _DELTA_GRID_DEG, running maximum, and K' beyond the grid (cached per cf/c)."""
    dk = _DELTA_GRID_DEG * chart_clamped(CHART_K_PRIME, _DELTA_GRID_DEG, cf_over_c)
    dk = np.maximum.accumulate(dk)
    dk.setflags(write=False)
    return dk, float(dk[-1] / _DELTA_GRID_DEG[-1])


def effective_deflection(delta: np.ndarray, cf_over_c: float) -> np.ndarray:
    """delta K'(|delta|) (rad) from DATCOM Fig. 6.1.1.1-40, made non-decreasing in |delta|.

    For cf/c >= 0.3 the chart's curves give a dip of delta K' of up to 3 % between about 18 and 23 deg
    (the flap's flow separating); we take the running maximum over |delta| -- a plateau instead of the
    dip -- so that the flap's effect stays monotone in deflection, which trim and optimisation need.
    Beyond 60 deg (the chart's end) K' is held.
    """
    dk, k_end = _monotone_delta_k(float(cf_over_c))
    ad = np.degrees(np.abs(np.asarray(delta, dtype=float)))
    out = np.where(ad <= _DELTA_GRID_DEG[-1], np.interp(ad, _DELTA_GRID_DEG, dk), ad * k_end)
    return np.sign(delta) * np.radians(out)


def induced_drag_increment(k_i: float, cl_wing: np.ndarray, d_cl: np.ndarray, n_groups: int) -> np.ndarray:
    """Induced-drag increment of ONE flap group of ``n_groups``: k_i (2 CL_w dCL + N dCL^2) (on S_ref).

    The induced drag of the wing with its flaps is, with elliptic loading (Prandtl; Glauert's
    lifting-line CD_i = CL^2 / (pi A) as the lower bound), k_i (CL_w + sum_g dCL_g)^2: a positive
    quadratic form of the lifts.  Its cross terms 2 k_i dCL_g dCL_h between groups would couple the
    groups, whose increments must superpose exactly (each group alone is a table increment; the
    envelope's AeroModel adds them).  Dropping them and keeping k_i dCL_g^2 (the form before this fix)
    is not a positive form: with N = 2 groups at dCL_g = -CL_w / 2 the flaps take away k_i CL_w^2 / 2
    more than the wing's whole induced drag, and the total drag went negative (tests/test_flaps.py,
    ``test_total_drag_positive_with_two_groups_against_the_wing_lift``).  By Cauchy-Schwarz
    (sum_g dCL_g)^2 <= N sum_g dCL_g^2, so with the self term scaled by N
        sum_g k_i (2 CL_w dCL_g + N dCL_g^2) >= k_i [(CL_w + sum_g dCL_g)^2 - CL_w^2]:
    superposable, an upper bound of the coupled elliptic increment (equal to it for one group, and
    when all groups deflect with equal lift increments -- the all-deflected table of equal elevons),
    and the wing's (1 + delta) k_i CL_w^2 plus the flaps' increments is >= delta k_i CL_w^2 >= 0.
    A part-span flap loading is not elliptic and has more induced drag of its own than k_i dCL^2
    (DATCOM 6.1.7), so the larger self term is on the physical side of the lower bound.
    """
    return k_i * d_cl * (2.0 * cl_wing + n_groups * d_cl)


def strip_lift_effectiveness(cf_over_c: float, t_over_c: float, aspect_ratio: float, taper: float, eta_in: float,
                             eta_out: float, cla_sec: np.ndarray, cla_theory: float) -> np.ndarray:
    """One flap strip's dc_l/d(delta) ((alpha_delta)_CL / (alpha_delta)_cl) [K_b(eta_out) - K_b(eta_in)], per rad:
    the DATCOM 6.1.4.1 lift increment of the strip without the wing-lift ratio CL_alpha / c_l_alpha.

    Section: c_l_delta = (c_l_delta / c_l_delta,theory)(c_l_alpha ratio) c_l_delta,theory(cf/c, t/c)
    (Figs. 6.1.1.1-39b, -39a); finite span: (alpha_delta)_CL / (alpha_delta)_cl from Fig. 6.1.4.1-14 at
    (alpha_delta)_cl = -c_l_delta / c_l_alpha and the wing aspect ratio; span factor Fig. 6.1.4.1-15 at the
    wing taper.  Chart inputs clamped to the charts (cf/c 0.05..0.5, A <= 8)."""
    cl_d_theory = chart_clamped(CHART_CL_DELTA_THEORY, cf_over_c, t_over_c)
    k_b = chart_clamped(CHART_K_B, eta_out, taper) - chart_clamped(CHART_K_B, eta_in, taper)
    return strip_lift_from_factors(cf_over_c, cl_d_theory, k_b, aspect_ratio, cla_sec, cla_theory)


def strip_lift_from_factors(cf_over_c, cl_d_theory, k_b, aspect_ratio: float, cla_sec: np.ndarray,
                            cla_theory: float) -> np.ndarray:
    """``strip_lift_effectiveness`` given its geometry-only factors c_l_delta,theory and the K_b increment;
    elementwise, so strips stacked as columns (shape (k, 1)) against the points (n,) give (k, n) in one
    look-up per chart."""
    ratio = chart_clamped(CHART_CL_DELTA_RATIO, cf_over_c, np.clip(cla_sec / cla_theory, 0.7, 1.0))
    cl_delta = ratio * cl_d_theory  # per rad, small deflection (K'(0) = 1)
    alpha_d_cl = np.clip(-cl_delta / cla_sec, -1.0, -0.1)
    ad_ratio = chart_clamped(CHART_ALPHA_DELTA_RATIO, aspect_ratio, alpha_d_cl)
    return cl_delta * ad_ratio * k_b


class StripLayout:
    """What the subsonic flap method needs of a flap's strips that depends on the geometry only
    (``strip_layout``): the strips, each strip's c_l_delta,theory and K_b increment as columns (k, 1),
    and its thin-airfoil centre of pressure x (m from the nose)."""

    __slots__ = ("strips", "cl_delta_theory", "k_b", "x_cp")

    def __init__(self, strips: FlapStrips, cl_delta_theory: np.ndarray, k_b: np.ndarray, x_cp: np.ndarray):
        self.strips, self.cl_delta_theory, self.k_b, self.x_cp = strips, cl_delta_theory, k_b, x_cp


@memoize(maxsize=256)
def strip_layout(wing, panel, n: int = N_FLAP_STRIPS) -> StripLayout:
    """The strips of ``panel`` on ``wing`` (an ``aerokit.geometry.WingGeometry``) with their geometry-only
    chart values (Figs. 6.1.1.1-39a, 6.1.4.1-15) and centres of pressure, computed once per (wing, panel)
    instead of on every call (``aerokit.cache``; both are frozen dataclasses, compared field by field)."""
    st = _strips_of(wing, panel, n)
    col = st.cf_over_c[:, None]
    cl_d_theory = chart_clamped(CHART_CL_DELTA_THEORY, col, wing.thickness_ratio)
    k_b = (chart_clamped(CHART_K_B, st.eta_edges[1:, None], wing.taper)
           - chart_clamped(CHART_K_B, st.eta_edges[:-1, None], wing.taper))
    x_cp = st.x_le + np.array([thin_airfoil_xcp_over_c(cf) for cf in st.cf_over_c]) * st.local_chord
    frozen((st.eta_edges, st.local_chord, st.cf_over_c, st.x_le, cl_d_theory, k_b, x_cp))
    return StripLayout(st, cl_d_theory, k_b, x_cp)


def _nonzero(x):
    """x with exact zeros replaced by 1 (for divisions whose numerator is then zero too)."""
    return np.where(np.asarray(x) == 0.0, 1.0, x)


def thin_airfoil_xcp_over_c(cf_over_c: float) -> float:
    """Chordwise centre of pressure (from the leading edge, fraction of chord) of the lift due to a plain
    flap, thin-airfoil theory (Glauert): x_cp/c = 1/4 - cm_delta,c/4 / cl_delta."""
    return 0.25 - float(cm_delta_quarter_chord_thin_airfoil(cf_over_c) / cl_delta_thin_airfoil(cf_over_c))


class DatcomPlainFlapSubsonic(ComponentMethod):
    """Plain trailing-edge flaps, subsonic: DATCOM 6.1.1.1 and 6.1.4.1; moment from the flap loading's
    thin-airfoil centre of pressure.

    Section: c_l_delta = (c_l_delta / c_l_delta,theory) c_l_delta,theory K'  (Figs. 6.1.1.1-39a (at the
    wing's t/c; its t/c = 0 row is 2 (pi - theta_f + sin theta_f)), -39b (against c_l_alpha / (c_l_alpha)_theory,
    the upstream cl_alpha_section over 2 pi (1 + 0.77 t/c)), -40 (K'(|delta|), made monotone: ``effective_deflection``)).
    Wing: dCL = sum over spanwise strips of dc_l (CL_alpha / c_l_alpha) ((alpha_delta)_CL / (alpha_delta)_cl)
    dK_b, times S_e / S_ref (Figs. 6.1.4.1-14 at (alpha_delta)_cl = -c_l_delta/c_l_alpha and the wing aspect
    ratio, -15: the strip's K_b(eta_1) - K_b(eta_0) at the wing taper), CL_alpha = the upstream CL_alpha_e,
    per rad on the exposed area S_e -- hence the factor S_e / S_ref.  The strips (``flap_strips``, each with
    its own chord ratio and K') carry the chord-ratio variation of a constant-chord flap on a tapered wing.
    A lift (normal to the free stream: in potential flow the flap load has no drag of its own), plus the
    induced-drag increment of group g, dCD_i,g = k_i (2 CL_w dCL_g + N dCL_g^2), k_i = (S_ref/S_e) / (pi A_e), with the
    upstream wing lift CL_w and N the vehicle's number of flap groups (see ``induced_drag_increment``:
    superposable over the groups, and never below the coupled elliptic-loading value
    k_i [(CL_w + sum dCL_g)^2 - CL_w^2], so that the wing's induced drag plus the flaps' stays >= 0;
    exact for one group; DATCOM 6.1.7's part-span factors are not applied), acting at the flap loading's
    centre of pressure: thin-airfoil x_cp/c = 1/4 - cm_delta/cl_delta of each strip, lift-weighted.  DATCOM 6.1.5.1's K_Lambda and K_P
    charts were not found in numeric form; this is the documented alternative.  Each flap group is
    evaluated alone and the groups are summed (no mutual interference).  Chart inputs are clamped to the
    charts (cf/c 0.05..0.5, A <= 8).  Compressibility: the section quantities are low-speed ones (the
    upstream cl_alpha_section with Prandtl-Glauert undone); linear theory scales the flap's section load
    like the incidence's, so the flap lift follows the upstream CL_alpha_e(M).  Profile-drag increments
    of the deflected flap (DATCOM 6.1.7) are not modelled.  Mach 0..0.9; |alpha| to about 15 deg,
    |delta| to 60 deg (K').
    """

    name = "datcom-plain-flap"
    component = Component.FLAP
    regime = Regime.SUBSONIC
    source = "DATCOM 6.1.1.1 (Figs. 6.1.1.1-39a, -39b, -40), 6.1.4.1 (Figs. 6.1.4.1-14, -15); Glauert thin-airfoil x_cp"
    validity = Validity(mach=(0.0, 0.9), alpha_deg=(0.0, 15.0), notes="|delta| <= 60 deg")
    version = "3"
    accuracy = Accuracy(
        CN=0.15, CA=0.20, Cm=0.20, cp=0.03,
        basis="estimate: DATCOM 6.1.1.1 / 6.1.4.1 plain-flap increments against tests, about 15 %; within 3 % "
        "of Digital DATCOM (docs/validation.md row 7)")

    def applies_to(self, vehicle) -> bool:
        return bool(vehicle.flaps) and vehicle.wing is not None

    def evaluate(self, vehicle, flow, upstream) -> Contribution:
        n = flow.size
        who = f"flap/subsonic '{self.name}'"
        w = vehicle.geometry.wing
        cla_e = read_output(upstream, Component.WING, "CL_alpha_e", n, who)
        cla_sec_m = read_output(upstream, Component.WING, "cl_alpha_section", n, who)
        wing = upstream.get(Component.WING)
        # the small-deflection quantities depend on (Mach, alpha) and the upstream wing only: evaluated
        # once per run of repeated points (a table's deflections), see aerokit_plugins.flap.runs
        runs = RunIndex(flow.mach, flow.alpha, cla_e, cla_sec_m, wing.CN, wing.CA)
        mach_r, a_r, cla_e_r = runs.take(flow.mach), runs.take(flow.alpha), runs.take(cla_e)
        # low-speed section slope: the upstream slope at this Mach with Prandtl-Glauert undone
        # (linear theory scales the flap's and the incidence's section loads alike, so dc_l / c_l_alpha
        # is Mach-independent and the flap lift follows the wing's CL_alpha(M))
        cla_sec = runs.take(cla_sec_m) * np.sqrt(np.maximum(1.0 - mach_r**2, 0.19))
        t = w.thickness_ratio
        cla_theory = 2.0 * math.pi * (1.0 + THICKNESS_LIFT_SLOPE_COEFF * t)
        # the exposed panels' slope CL_alpha_e is per rad on the EXPOSED area: DATCOM 6.1.4.1's wing-lift
        # ratio CL_alpha / cl_alpha and hence dCL are on that area, referred to S_ref by S_e / S_ref
        # (issue 15: the theoretical-wing ratio S_w / S_ref made the subsonic flap lift 1.68x DATCOM's)
        s_ratio = w.exposed_area / vehicle.reference.S_ref
        xr, lr = vehicle.x_ref, vehicle.reference.l_ref
        ca_r, sa_r = np.cos(a_r), np.sin(a_r)
        cl_w_r = runs.take(wing.CN) * ca_r - runs.take(wing.CA) * sa_r  # the wing's lift, Contribution.lift
        cl_w, ca, sa = runs.expand(cl_w_r), runs.expand(ca_r), runs.expand(sa_r)
        k_i = (vehicle.reference.S_ref / w.exposed_area) / (math.pi * w.exposed_aspect_ratio)
        panels = flap_panels(vehicle)
        results = {}
        for p in panels:
            delta = flow.delta_of(p.name)
            layout = strip_layout(w, p)
            strips = layout.strips
            # per strip (DATCOM 6.1.4.1 with the strip's chord ratio, weighted by its K_b increment)
            rows = strip_lift_from_factors(strips.cf_over_c[:, None], layout.cl_delta_theory, layout.k_b,
                                           w.aspect_ratio, cla_sec, cla_theory)
            cl_strip = [row * (cla_e_r / cla_sec) * s_ratio for row in rows]
            x_strip = layout.x_cp
            arm_strip = (xr - x_strip) / lr
            cl_delta_g = sum(cl_strip)  # cn_delta, per rad on S_ref (per run)
            arm = sum(c * a for c, a in zip(cl_strip, arm_strip)) / _nonzero(cl_delta_g)
            x_cp = xr - arm * lr  # where the small-deflection increment acts
            # small-deflection derivatives (per run)
            cd_delta = 2.0 * k_i * cl_w_r * cl_delta_g
            cn_d = cl_delta_g * ca_r + cd_delta * sa_r
            if np.any(delta):
                d_cl_strip = [runs.expand(c) * effective_deflection(delta, cf) for c, cf in zip(cl_strip, strips.cf_over_c)]
                d_cl = sum(d_cl_strip)
                # the strips' lift moment fixes the point of action at this deflection
                arm_d = np.where(d_cl != 0.0, sum(d * a for d, a in zip(d_cl_strip, arm_strip)) / _nonzero(d_cl),
                                 runs.expand(arm))
                # each group's own induced increment, superposable and bounding the coupled one from above
                d_cd = induced_drag_increment(k_i, cl_w, d_cl, len(panels))
                cn = d_cl * ca + d_cd * sa
                cax, cm = d_cd * ca - d_cl * sa, cn * arm_d
            else:  # undeflected: the increment is exactly zero
                cn, cax, cm = np.zeros(n), np.zeros(n), np.zeros(n)
            results[p.name] = GroupResult(CN=cn, CA=cax, Cm=cm, CN_delta=cn_d,
                                          CA_delta=cd_delta * ca_r - cl_delta_g * sa_r, Cm_delta=cn_d * arm,
                                          x_cp=np.broadcast_to(runs.expand(x_cp), (n,)))
        return sum_groups(flow, results, runs=runs)


METHODS = [DatcomPlainFlapSubsonic()]

"""Wing-body interference physics: geometry, lift-ratio factors, carry-over centres of pressure.

No methods here (no ``METHODS``): these functions are shared by the wing-body methods of each regime
and by the high-angle-of-attack method.

Sources
-------
* K_W(B), K_B(W) for alpha varied, slender-body theory: NACA TR 1307 (Pitts, Nielsen & Kaattari 1957),
  DATCOM Fig. 4.3.1.2-10 -- the closed forms are ``aerokit_plugins.physics.slender_body`` (imported).
* Supersonic K_B(W) of non-slender wings: DATCOM Figs. 4.3.1.2-11a (afterbody) / -11b (no afterbody),
  from the linear-theory carry-over of NACA TR 1307.  Ordinate K_B(W) beta CL_alpha_e (1 + lambda_e)
  (b/d - 1) against beta d / c_re for parameters beta cot Lambda_LE (the ordinate is divided back as in
  USAF Digital DATCOM, subroutine HBTRAN).
* Slender-wing criterion: DATCOM Sec. 4.3.1.2 (thesis Sec. 4.3): the slender-body factors hold when
  beta A_e (1 + lambda_e)(1 + tan Lambda_LE / beta) <= 4 (triangular exposed panels: beta A_e <= 1).
* Carry-over centre of pressure, DATCOM Sec. 4.3.2.2: subsonic from the slender-body factor f(d/b)
  (Fig. 4.3.2.2-35, thesis Sec. 4.3) at beta A_e >= 4 and Fig. 4.3.2.2-36b at beta A_e = 0, joined by the
  quarter-ellipse USAF Digital DATCOM uses (subroutine WBCM); supersonic non-slender wings from
  Figs. 4.3.2.2-37a/-37b.

Notation: d body diameter at the wing, b total wing span, c_re exposed root chord, lambda_e exposed
taper, A_e exposed aspect ratio (both panels joined), Lambda_LE leading-edge sweep, beta = sqrt(|M^2-1|).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aerokit.blending import ramp
from aerokit.cache import memoize, per_vehicle
from aerokit.method import Contribution
from aerokit_plugins.physics.slender_body import (
    K_B_W_slender_body,
    K_W_B_slender_body,
    carryover_xcp_factor_slender_body,
)

#: DATCOM's dividing line between slender (slender-body K factors) and non-slender (linear-theory charts)
#: wings, beta A_e (1 + lambda_e)(1 + tan Lambda_LE / beta) = 4 (DATCOM Sec. 4.3.1.2; thesis Sec. 4.3).
SLENDER_CRITERION = 4.0
#: Half-width of the smooth hand-over around SLENDER_CRITERION.  DATCOM switches abruptly; we blend over
#: 3.5..4.5 with the builder's C2 smootherstep so that the coefficients stay continuous in Mach number.
SLENDER_BLEND_HALF_WIDTH = 0.5
#: beta A_e at and above which DATCOM Sec. 4.3.2.2 takes the high-aspect-ratio carry-over centre of
#: pressure (Fig. 4.3.2.2-35 formula); at 0 it takes Fig. 4.3.2.2-36b.
HIGH_ASPECT_RATIO_BETA_A = 4.0
#: Parameter of DATCOM Fig. 4.3.2.2-36b beyond which (x'/c_re)_B(W) at beta A = 0 stays at 0.5; the
#: curve rises linearly from 0 (as tabulated in USAF Digital DATCOM, subroutine WBCM, X38B/Y38B).
FIG_36B_BREAK = 1.0
FIG_36B_PLATEAU = 0.5

CHART_KBW_AFTERBODY = "datcom-4.3.1.2-11a"
CHART_KBW_NO_AFTERBODY = "datcom-4.3.1.2-11b"
CHART_XCP_AFTERBODY = "datcom-4.3.2.2-37a"
CHART_XCP_NO_AFTERBODY = "datcom-4.3.2.2-37b"
CHART_KWB_INCIDENCE = "datcom-4.3.1.2-12a-kwb"
CHART_KBW_INCIDENCE = "datcom-4.3.1.2-12a-kbw"


def chart(chart_id: str):
    """The digitised DATCOM chart ``chart_id`` (imported lazily so that a missing chart names itself)."""
    from digitized_charts import chart as _chart

    return _chart(chart_id)


def chart_clamped(chart_id: str, *x: np.ndarray) -> np.ndarray:
    """Look up a chart with every input clamped into the chart's declared range.

    Clamping is deliberate here and is what USAF Digital DATCOM does with these tables (its INTERX
    look-up holds the end values); every caller states where it may happen.
    """
    c = chart(chart_id)
    args = [np.clip(np.asarray(v, dtype=float), lo, hi) for v, (lo, hi) in zip(x, c.valid_range)]
    return np.asarray(c(*args, extrapolate="clamp"), dtype=float)


def sweep_parameter(chart_id: str, beta: np.ndarray, tan_le: float) -> np.ndarray:
    """The chart abscissa beta cot Lambda_LE of Figs. 4.3.1.2-11 and 4.3.2.2-37, whose last curve is
    beta cot Lambda = infinity (stored as a sentinel, 999999).  Between the last finite curve p_f and
    infinity we interpolate linearly in tan Lambda / beta (which runs from 1/p_f to 0) rather than in
    the sentinel's raw value, so that an unswept wing gets the infinity curve."""
    c = chart(chart_id)
    params = np.unique(np.asarray(c.points)[:, 1])
    p_inf, p_f = float(params[-1]), float(params[-2])
    t = max(tan_le, 0.0) / np.asarray(beta, dtype=float)  # tan L / beta = 1 / (beta cot L)
    beyond = t < 1.0 / p_f
    return np.where(beyond, p_f + (p_inf - p_f) * (1.0 - t * p_f), 1.0 / np.maximum(t, 1.0 / p_f))


@dataclass(frozen=True)
class WingBodyGeometry:
    """The planform quantities the interference charts are drawn for (DATCOM Sec. 4.3.1.2 notation)."""

    d: float  # body diameter at the wing, m
    b: float  # total wing span, m
    c_re: float  # exposed root chord, m
    taper_e: float  # exposed taper ratio c_t / c_re
    aspect_e: float  # exposed aspect ratio (panels joined)
    area_e: float  # exposed area (both panels), m^2
    tan_le: float  # tan of the leading-edge sweep
    tan_c4: float  # tan of the quarter-chord sweep
    x_le_e: float  # x of the exposed root chord's leading edge, m from the nose
    afterbody: bool  # the body continues behind the wing root trailing edge (chart "a" vs "b")
    body_length: float

    @property
    def d_over_b(self) -> float:
        return self.d / self.b


@per_vehicle(maxsize=256)
def wing_body_geometry(vehicle) -> WingBodyGeometry:
    w = vehicle.geometry.wing
    body = vehicle.geometry.body
    if w is None:
        raise ValueError(f"vehicle '{vehicle.name}' has no wing: wing-body interference does not apply")
    d = body.diameter
    x_le_e = w.x_le + 0.5 * d * math.tan(w.sweep_le)
    # DATCOM / Digital DATCOM HBTRAN: afterbody present when the root trailing edge lies ahead of the base
    afterbody = (w.x_le + w.root_chord) < body.length
    return WingBodyGeometry(
        d=d, b=w.span, c_re=w.exposed_root_chord, taper_e=w.exposed_taper, aspect_e=w.exposed_aspect_ratio,
        area_e=w.exposed_area, tan_le=math.tan(w.sweep_le), tan_c4=math.tan(w.sweep_at(0.25)),
        x_le_e=x_le_e, afterbody=afterbody, body_length=body.length,
    )


# --------------------------------------------------------------------------------------- lift ratios

@memoize(maxsize=256)
def slender_factors(g: WingBodyGeometry) -> tuple[float, float]:
    """(K_W(B), K_B(W)) of slender-body theory (NACA TR 1307; DATCOM Fig. 4.3.1.2-10)."""
    t = g.d_over_b
    return float(K_W_B_slender_body(t)), float(K_B_W_slender_body(t))


@memoize(maxsize=256)
def incidence_factors(g: WingBodyGeometry) -> tuple[float, float]:
    """(k_W(B), k_B(W)) for wing incidence at zero body angle of attack, slender-body theory (NACA TR
    1307; DATCOM Fig. 4.3.1.2-12a, used by DATCOM at all speeds)."""
    t = min(max(g.d_over_b, 0.0), 1.0)
    return float(chart(CHART_KWB_INCIDENCE)(t)), float(chart(CHART_KBW_INCIDENCE)(t))


def slender_criterion(g: WingBodyGeometry, beta: np.ndarray) -> np.ndarray:
    """DATCOM's slenderness parameter; <= 4 means the slender-body factors apply (Sec. 4.3.1.2).

    beta A_e (1 + lambda_e)(1 + tan Lambda_LE / beta) = A_e (1 + lambda_e)(beta + tan Lambda_LE); for a
    triangular exposed panel DATCOM's criterion is beta A_e <= 1, written here as 4 beta A_e <= 4.
    """
    beta = np.asarray(beta, dtype=float)
    if g.taper_e <= 0.0:
        return 4.0 * beta * g.aspect_e
    return g.aspect_e * (1.0 + g.taper_e) * (beta + g.tan_le)


def non_slender_weight(g: WingBodyGeometry, beta: np.ndarray) -> np.ndarray:
    """0 where the slender-body factors apply, 1 where the linear-theory charts do (C2 hand-over)."""
    p = slender_criterion(g, beta)
    return ramp(p, SLENDER_CRITERION - SLENDER_BLEND_HALF_WIDTH, SLENDER_CRITERION + SLENDER_BLEND_HALF_WIDTH)


def K_B_W_supersonic_chart(g: WingBodyGeometry, beta: np.ndarray, cl_alpha_e: np.ndarray) -> np.ndarray:
    """Supersonic K_B(W) of a non-slender wing from DATCOM Fig. 4.3.1.2-11a/-11b.

    K_B(W) = ordinate / (beta CL_alpha_e (1 + lambda_e)(b/d - 1)), CL_alpha_e per rad on the exposed
    area (USAF Digital DATCOM, HBTRAN).  Inputs beyond the chart (beta d/c_re > 4) are clamped.  The
    result is bounded by the slender-body value (the linear-theory carry-over of a non-slender wing is
    below it; the bound also keeps K_B(W) finite where an upstream CL_alpha_e is tiny) and by 0.
    """
    beta = np.asarray(beta, dtype=float)
    cid = CHART_KBW_AFTERBODY if g.afterbody else CHART_KBW_NO_AFTERBODY
    x = beta * g.d / g.c_re
    ordinate = chart_clamped(cid, x, sweep_parameter(cid, beta, g.tan_le))
    denom = beta * np.maximum(cl_alpha_e, 1e-6) * (1.0 + g.taper_e) * (g.b / g.d - 1.0)
    k = ordinate / np.maximum(denom, 1e-9)
    _, kbw_slender = slender_factors(g)
    return np.clip(k, 0.0, kbw_slender)


# ------------------------------------------------------------------------ carry-over centre of pressure

@memoize(maxsize=256)
def xbar_bw_high_aspect_ratio(g: WingBodyGeometry) -> float:
    """(x'/c_re)_B(W) at beta A_e >= 4 (DATCOM Sec. 4.3.2.2; thesis Sec. 4.3; NACA TR 1307 loading):
    1/4 + (b - d)/(2 c_re) tan Lambda_c/4 f(d/b), measured from the exposed root chord's leading edge."""
    f = float(carryover_xcp_factor_slender_body(min(g.d_over_b, 0.999)))
    return 0.25 + (g.b - g.d) / (2.0 * g.c_re) * g.tan_c4 * f


def xbar_bw_slender(g: WingBodyGeometry) -> float:
    """(x'/c_re)_B(W) at beta A_e = 0, DATCOM Fig. 4.3.2.2-36b: 0.5 min(1, A_e (1 + lambda_e) tan Lambda_LE / 4)
    (the curve as tabulated in USAF Digital DATCOM, WBCM).  The parameter is the exposed tip's leading-edge
    set-back over c_re."""
    p = 0.25 * g.aspect_e * (1.0 + g.taper_e) * g.tan_le
    return FIG_36B_PLATEAU * min(p / FIG_36B_BREAK, 1.0)


def xbar_bw_subsonic(g: WingBodyGeometry, beta_a: np.ndarray) -> np.ndarray:
    """Subsonic (x'/c_re)_B(W) for any beta A_e: the beta A_e = 0 value (Fig. 4.3.2.2-36b) and the
    beta A_e = 4 value (Fig. 4.3.2.2-35 formula) joined by a quarter ellipse centred at (4, x_0) --
    the interpolation of USAF Digital DATCOM (WBCM): x = x_0 + (x_4 - x_0) sqrt(1 - (beta A/4 - 1)^2)."""
    x0 = xbar_bw_slender(g)
    x4 = xbar_bw_high_aspect_ratio(g)
    s = np.clip(np.asarray(beta_a, dtype=float) / HIGH_ASPECT_RATIO_BETA_A, 0.0, 1.0)
    return x0 + (x4 - x0) * np.sqrt(np.maximum(1.0 - (s - 1.0) ** 2, 0.0))


def xbar_bw_supersonic_chart(g: WingBodyGeometry, beta: np.ndarray) -> np.ndarray:
    """(x'/c_re)_B(W) of a non-slender wing at supersonic speed, DATCOM Fig. 4.3.2.2-37a (afterbody) or
    -37b (no afterbody), against beta d / c_re and beta cot Lambda_LE; inputs clamped to the charts."""
    beta = np.asarray(beta, dtype=float)
    cid = CHART_XCP_AFTERBODY if g.afterbody else CHART_XCP_NO_AFTERBODY
    return chart_clamped(cid, beta * g.d / g.c_re, sweep_parameter(cid, beta, g.tan_le))


def x_from_xbar(g: WingBodyGeometry, xbar: np.ndarray) -> np.ndarray:
    """Metres from the nose of a carry-over centre of pressure given as x'/c_re.  The carry-over load
    lies on the body, so the point is bounded by the body base."""
    return np.minimum(g.x_le_e + np.asarray(xbar, dtype=float) * g.c_re, g.body_length)


# ---------------------------------------------------------------------------------------- the increment

def interference_contribution(vehicle, flow, k_wb: np.ndarray, k_bw: np.ndarray, x_bw: np.ndarray,
                              cl_alpha_wing: np.ndarray, x_ac_wing: np.ndarray,
                              outputs_extra: dict | None = None, k_induced_wing: np.ndarray | None = None
                              ) -> Contribution:
    """The interference increment on S_ref about vehicle.x_ref.

    Lift (DATCOM Sec. 4.3.1.2, with Saffell's trigonometric form so that it is exact for small alpha,
    vanishes broadside and at 180 deg, and is odd in alpha), r CL_w, with CL_w = CL_alpha_wing sin a cos a
    the wing's potential lift:
        dCL = [(K_W(B) - 1) + K_B(W)] CL_alpha_wing sin(a) cos(a)
              + [(k_W(B) - 1) + k_B(W)] CL_alpha_wing [sin(a + i) cos(a + i) - sin(a) cos(a)],
    the second line for a wing set at incidence i (DATCOM Fig. 4.3.1.2-12a factors on the part of the
    wing's lift due to i; zero for i = 0); the wing-in-presence-of-body part acts at the wing's
    aerodynamic centre (DATCOM Sec. 4.3.2.2: the body hardly moves it; thesis Sec. 4.3), the body
    carry-over at x_ac_BW.  No nose term K_N: the body component includes its nose.

    Drag.  With ``k_induced_wing`` (the wing's drag-due-to-lift factor on S_ref, CD_i = k CL^2; subsonic
    flow): the interference lift is part of the wing-body's span loading, which the body carries across
    its width, so the combination is one lifting system of span b (not the exposed panels' b_e); its
    Trefftz-plane induced drag (Prandtl, Munk) with the wing's span efficiency is k (b_e/b)^2 (CL_w + dCL)^2,
    and the increment over the wing's own k CL_w^2 is
        dCD = k [(b_e/b)^2 (CL_w + dCL)^2 - CL_w^2]
    (leading-edge suction kept, as on the wing; USAF Digital DATCOM's WBDRAG adds no drag of the
    interference lift at all, CD = CD0 + CDL_wing + CDL_body).  Issue 15: the former pure normal force
    (drag dCL tan a) made the Shuttle-like wing-body's drag at 8 deg 18 % higher than DATCOM's.
    Without it (supersonic flow): a normal force, dCD = dCN sin a (no suction on the carry-over).
    """
    a = flow.alpha
    sc = np.sin(a) * np.cos(a)
    w = vehicle.geometry.wing
    cl_wb = (k_wb - 1.0) * cl_alpha_wing * sc
    cl_bw = k_bw * cl_alpha_wing * sc
    cl_w = cl_alpha_wing * sc
    if w.incidence != 0.0:
        ki_wb, ki_bw = incidence_factors(wing_body_geometry(vehicle))
        sc_i = np.sin(a + w.incidence) * np.cos(a + w.incidence) - sc
        cl_wb = cl_wb + (ki_wb - 1.0) * cl_alpha_wing * sc_i
        cl_bw = cl_bw + ki_bw * cl_alpha_wing * sc_i
        cl_w = cl_alpha_wing * (sc + sc_i)
    ca, sa = np.cos(a), np.sin(a)
    if k_induced_wing is None:
        cn_wb, cn_bw = cl_wb, cl_bw  # normal forces
        cn, cax = cn_wb + cn_bw, np.zeros(flow.size)
        drag = cn * sa
    else:
        dcl = cl_wb + cl_bw
        span_ratio = w.exposed_span / w.span
        drag = k_induced_wing * ((span_ratio * (cl_w + dcl)) ** 2 - cl_w**2)
        # each part's normal force carries its share of the drag (the moment arms differ)
        share = np.divide(cl_wb, dcl, out=np.full(flow.size, 0.5), where=dcl != 0.0)
        cn_wb = cl_wb * ca + share * drag * sa
        cn_bw = cl_bw * ca + (1.0 - share) * drag * sa
        cn, cax = cn_wb + cn_bw, drag * ca - dcl * sa
    xr, lr = vehicle.x_ref, vehicle.reference.l_ref
    cm = (cn_wb * (xr - x_ac_wing) + cn_bw * (xr - x_bw)) / lr
    outputs = {"K_WB": np.asarray(k_wb, dtype=float) * np.ones(flow.size),
               "K_BW": np.asarray(k_bw, dtype=float) * np.ones(flow.size),
               "x_ac_BW": np.asarray(x_bw, dtype=float) * np.ones(flow.size)}
    outputs.update(outputs_extra or {})
    return Contribution.from_body_axes(flow, cn, cax, cm, drag_parts={"interference": drag}, outputs=outputs)

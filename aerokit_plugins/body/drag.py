"""Zero-lift pressure, base, wave and bluntness drag of a body of revolution (thesis 4.1.1, DATCOM 4.2.3.1).

Every function returns a coefficient on the body's maximum frontal area S_max unless it says otherwise;
the methods convert to S_ref.  Friction is never computed here: the pressure and subsonic base drag
read the body friction drag handed down by the friction component.
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import memoize
from aerokit.flow import GAMMA_AIR
from aerokit_plugins.physics.base_drag import hoerner_subsonic_base_drag
from aerokit_plugins.physics.newtonian import cp_max_rayleigh_pitot
from digitized_charts import chart

from .newtonian import Frustums, body_frustums, newtonian_zero_alpha_drag

# ----------------------------------------------------------------------------------------- subsonic


#: the form-factor correlation below is fitted to streamlined bodies; for stubbier ones (it grows as
#: 60/f^3 without bound: 2000 times the friction at f = 0.3) it is held at this fineness ratio, where it
#: gives 7.5 times the friction, the order of a bluff forebody's pressure drag (our bound)
MIN_FINENESS_FOR_FORM_FACTOR = 2.0


def subsonic_pressure_drag_factor(fineness_ratio: float) -> float:
    """C_Dp / C_Df = 60 / f^3 + 0.0025 f (thesis 4.1.1; DATCOM 4.2.3.1 eq. for the subsonic body zero-lift
    drag, C_D0 = C_f (1 + 60/f^3 + 0.0025 f) S_wet/S_b), f = l/d the body fineness ratio, held at
    MIN_FINENESS_FOR_FORM_FACTOR for stubbier bodies."""
    f = max(float(fineness_ratio), MIN_FINENESS_FOR_FORM_FACTOR)
    return 60.0 / f**3 + 0.0025 * f


def subsonic_base_drag(db_over_d: float, forebody_drag_on_smax):
    """Hoerner's subsonic base drag on S_max, 0.029 (d_b/d)^3 / sqrt(C_D,forebody), with the forebody
    drag (friction + pressure, thesis 4.1.1 / Hoerner ch. 3) on S_max (physics.base_drag)."""
    cd = np.maximum(np.asarray(forebody_drag_on_smax, dtype=float), 1e-6)
    return hoerner_subsonic_base_drag(db_over_d, cd)


# ---------------------------------------------------------------------------------------- transonic

#: Digital DATCOM (TRSONI) fades the subsonic pressure drag linearly to zero between these Mach numbers
PRESSURE_DRAG_FADE_MACH = (1.0, 1.2)
#: Fig. 4.2.3.1-26 starts at M = 1 and Digital DATCOM sets the wave drag to zero below it, a jump.  We let
#: it rise linearly from zero at this Mach number to the chart's M = 1 value instead (our assumption,
#: uncited: the wave-drag rise of slender bodies of revolution begins near M 0.9).
WAVE_DRAG_RISE_START_MACH = 0.9


def transonic_pressure_drag_fade(mach):
    """1 below M 1, linear to 0 at M 1.2, 0 beyond (Digital DATCOM TRSONI, DATCOM 4.2.3.1 transonic)."""
    lo, hi = PRESSURE_DRAG_FADE_MACH
    return np.clip((hi - np.asarray(mach, dtype=float)) / (hi - lo), 0.0, 1.0)


def transonic_base_drag(mach, base_drag_m06_on_base):
    """C_Db on the BASE area vs Mach and the M = 0.6 base drag (on the base area), DATCOM Fig.
    4.2.3.1-24 (chart range M 0.75..1.3, C_Db(0.6) 0.011..0.122; inputs clamped into it)."""
    m = np.clip(np.asarray(mach, dtype=float), 0.75, 1.3)
    c06 = np.clip(np.broadcast_to(np.asarray(base_drag_m06_on_base, dtype=float), m.shape), 0.011, 0.122)
    return chart("datcom-4.2.3.1-24")(m, c06)


def transonic_wave_drag(mach, fineness_ratio: float):
    """Body wave drag on S_max, DATCOM Fig. 4.2.3.1-26 vs l_B/d_max (6..26) for M 1..1.2; held at its
    M 1.2 value above; below M 1 rising linearly from zero at WAVE_DRAG_RISE_START_MACH."""
    m = np.asarray(mach, dtype=float)
    f = np.full_like(m, float(np.clip(fineness_ratio, 6.0, 26.0)))
    cdw = chart("datcom-4.2.3.1-26")(f, np.clip(m, 1.0, 1.2))
    m0 = WAVE_DRAG_RISE_START_MACH
    rise = np.clip((m - m0) / (1.0 - m0), 0.0, 1.0)
    return cdw * rise


# --------------------------------------------------------------------------------------- supersonic

#: Taylor-Maccoll cone pressure drag fit (thesis 4.1.1, "5 % for sigma < 50 deg"):
#: C_Dp = (0.083 + 0.096 / M^2) (sigma / 10 deg)^1.69, on the cone base area
TAYLOR_MACCOLL_FIT = (0.083, 0.096, 1.69)


def taylor_maccoll_cone_drag(mach, semi_vertex_deg):
    """Pressure drag of a sharp cone (= its surface Cp), on the base area: the thesis-4.1.1 fit of the
    Taylor-Maccoll solutions (NACA TR 1135 cone charts).  Valid M > ~1.2 with an attached shock,
    5 deg <= sigma <= 50 deg.  Against exact conical flow (tests/test_body.py): within 7 % for M 1.5..3,
    but 10..23 % high at M 4..6 for sigma <= 10 deg (the thesis claims 5 %)."""
    a, b, n = TAYLOR_MACCOLL_FIT
    m = np.asarray(mach, dtype=float)
    return (a + b / m**2) * (np.asarray(semi_vertex_deg, dtype=float) / 10.0) ** n


def slender_nose_wave_drag(mach, length: float, radius: float, d_ratio_sq: float, conical: bool):
    """Wave drag on the larger frontal area of an ogive / conical nose or frustum (truncated nose,
    boattail), DATCOM Figs. 4.2.3.1-27 (ogive) and -28 (cone): C_Dw (l/r)^2 vs (d_small/d_large)^2 and
    l/(beta r).  l/(beta r) is clamped into the charts' 1..20 (Digital DATCOM clamps too)."""
    m = np.asarray(mach, dtype=float)
    beta = np.sqrt(np.maximum(m**2 - 1.0, 1e-12))
    k = np.clip(length / (beta * radius), 1.0, 20.0)
    c = chart("datcom-4.2.3.1-28" if conical else "datcom-4.2.3.1-27")
    return c(np.full_like(k, d_ratio_sq), k) * (radius / length) ** 2


@memoize(maxsize=256)
def spherical_cap(body) -> tuple[float, float, float, float]:
    """(cap radius r_s, tangency x_t, tangency radius r_t, surface slope theta_t at the tangency).

    Sharp noses give zeros.  The tangency is the last profile point on the cap sphere (centre at
    x = r_s, the geometry places the cap there exactly).
    """
    r_s = body.bluntness_diameter / 2.0
    if body.nose_shape == "hemisphere":
        r_s = body.diameter / 2.0
    if r_s <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    x, r = body.profile
    on_cap = (np.abs(np.hypot(x - r_s, r) - r_s) <= 1e-9 * max(r_s, 1.0)) & (x <= r_s + 1e-12)
    i = int(np.nonzero(on_cap)[0][-1])
    x_t, r_t = float(x[i]), float(r[i])
    theta_t = math.atan2(r_s - x_t, r_t) if r_t > 0 else math.pi / 2
    return r_s, x_t, r_t, theta_t


def newtonian_cap_drag(mach, r_s: float, theta_t: float, radius: float):
    """Modified Newtonian drag of a spherical cap from the stagnation point to the surface angle
    theta_t, on the frontal area pi R^2: Cp_max (r_s/R)^2 (c^2 - c^4/2), c = cos theta_t (derived:
    int sin^2(theta) d(pi r_s^2 cos^2 theta); hemisphere Cp_max/2).  Cp_max: Rayleigh pitot."""
    c2 = math.cos(theta_t) ** 2
    m = np.maximum(np.asarray(mach, dtype=float), 1e-3)
    return cp_max_rayleigh_pitot(m) * (r_s / radius) ** 2 * (c2 - 0.5 * c2**2)


def nose_frustum_newtonian_drag(body, mach, x_from: float):
    """Modified Newtonian impact drag on S_max of the nose aft of x_from (the part behind the cap)."""
    m = np.maximum(np.asarray(mach, dtype=float), 1e-3)
    return cp_max_rayleigh_pitot(m) * _frustum_zero_alpha_drag(body, x_from) / body.max_frontal_area


@memoize(maxsize=256)
def _frustum_zero_alpha_drag(body, x_from: float) -> float:
    """``newtonian_zero_alpha_drag`` of the nose frustums aft of x_from, once per body (``aerokit.cache``)."""
    fr: Frustums = body_frustums(body)
    return newtonian_zero_alpha_drag(fr.select((fr.x0 >= x_from - 1e-12) & (fr.x1 <= body.nose_length + 1e-12)))


#: slope angle of the front of the (truncated) nose over which the nose wave drag hands over from the
#: slender-body / conical-flow value to modified Newtonian impact theory (smootherstep weight).  Slender
#: theory needs small surface slopes and impact theory large ones; where exactly to switch is our
#: choice: below 25 deg (the conical-flow fit is within 7 % there for M <= 3) slender/conical, above 45 deg
#: (near shock detachment at low supersonic Mach) Newtonian.
BLUFF_NOSE_SLOPE_DEG = (25.0, 45.0)


def _smootherstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0)


def bluff_nose_weight(front_slope_rad: float) -> float:
    """Weight of Newtonian impact theory in the nose wave drag (0 slender .. 1 bluff)."""
    lo, hi = (math.radians(v) for v in BLUFF_NOSE_SLOPE_DEG)
    return float(_smootherstep((front_slope_rad - lo) / (hi - lo)))


@memoize(maxsize=256)
def nose_front_slope(body, x_from: float) -> float:
    """Surface slope angle (rad) of the first frustum of the nose at or behind x_from."""
    fr = body_frustums(body)
    i = int(np.searchsorted(fr.x0, x_from - 1e-12))
    return float(fr.theta[min(i, fr.x0.size - 1)])


def supersonic_nose_drag(body, mach) -> tuple[np.ndarray, np.ndarray]:
    """(wave, bluntness) drag of the nose on S_max at supersonic speed.

    * sharp cone: the Taylor-Maccoll fit; sharp tangent ogive: DATCOM Fig. 4.2.3.1-27 at d_s = 0;
    * spherically blunted nose (DATCOM has no chart in the program for it): the wave drag of the
      truncated nose -- the frustum behind the cap, from Fig. 4.2.3.1-27 (ogive) with (d_t/d)^2, or
      the conical-flow pressure times the frustum's annulus (cone) -- plus the modified Newtonian drag
      of the cap (bluntness);
    * bluff noses: slender-body charts are meaningless for large surface slopes (they give C_D ~ 4 for
      the Shuttle's l_N/d = 0.57 nose); the wave term hands over to the modified Newtonian impact drag
      of the same surface with the front slope (bluff_nose_weight), which also meets the hypersonic
      method continuously.
    """
    m = np.asarray(mach, dtype=float)
    R = body.diameter / 2.0
    shape = body.nose_shape
    r_s, x_t, r_t, theta_t = spherical_cap(body)
    length = body.nose_length - x_t
    if shape == "hemisphere":
        wave = np.zeros_like(m)
    else:
        if shape in ("cone", "blunted_cone"):
            sigma = math.degrees(math.atan2(R - r_t, length))  # semi-vertex of the conical part
            slender = taylor_maccoll_cone_drag(m, sigma) * (1.0 - (r_t / R) ** 2)
        else:
            slender = slender_nose_wave_drag(m, length, R, (r_t / R) ** 2, conical=False)
        w = bluff_nose_weight(nose_front_slope(body, x_t))
        wave = slender if w == 0.0 else (1.0 - w) * slender + w * nose_frustum_newtonian_drag(body, m, x_t)
    blunt = newtonian_cap_drag(m, r_s, theta_t, R) if r_s > 0 else np.zeros_like(m)
    return wave, blunt


def transonic_nose_wave_drag(body, mach):
    """Transonic body wave drag on S_max: DATCOM Fig. 4.2.3.1-26 (transonic_wave_drag) for slender
    bodies; for bluff noses (bluff_nose_weight of the front slope, as in supersonic_nose_drag) the
    chart, drawn for pointed bodies, is handed over to the modified-Newtonian drag of the nose frustum
    at max(M, 1); a spherical cap adds its Newtonian drag (bluntness), both with the chart's rise from
    zero at M 0.9.  Our construction: it meets the supersonic method's nose drag across the 1.1..1.3
    band instead of jumping by a factor of about 5 for the Shuttle's bluff nose."""
    m = np.asarray(mach, dtype=float)
    slender = transonic_wave_drag(m, body.fineness_ratio)
    r_s, x_t, _, theta_t = spherical_cap(body)
    m1 = np.maximum(m, 1.0)
    rise = np.clip((m - WAVE_DRAG_RISE_START_MACH) / (1.0 - WAVE_DRAG_RISE_START_MACH), 0.0, 1.0)
    if body.nose_shape == "hemisphere":
        w, frustum = 1.0, np.zeros_like(m)
    else:
        w = bluff_nose_weight(nose_front_slope(body, x_t))
        frustum = nose_frustum_newtonian_drag(body, m1, x_t) if w > 0 else np.zeros_like(m)
    cap = newtonian_cap_drag(m1, r_s, theta_t, body.diameter / 2.0) if r_s > 0 else np.zeros_like(m)
    return (1.0 - w) * slender + (w * frustum + cap) * rise


def boattail_wave_drag(body, mach):
    """Wave drag of a conical boattail on S_max, DATCOM Fig. 4.2.3.1-28 with (d_b/d)^2 (zero without one),
    bounded by base pressure on the boattail annulus, C_Db(M) (1 - (d_b/d)^2) with DATCOM Fig. 4.2.3.1-60:
    the chart, clamped at l/(beta r) = 1, grows as (r/l)^2 without bound for short, steep boattails,
    on which the flow separates so that they see the base pressure (our bound)."""
    m = np.asarray(mach, dtype=float)
    if body.boattail_length <= 0 or body.base_diameter >= body.diameter:
        return np.zeros_like(m)
    R = body.diameter / 2.0
    ratio_sq = (body.base_diameter / body.diameter) ** 2
    chart_value = slender_nose_wave_drag(m, body.boattail_length, R, ratio_sq, True)
    return np.minimum(chart_value, supersonic_base_drag(m) * (1.0 - ratio_sq))


def supersonic_base_drag(mach):
    """C_Db on the BASE area, DATCOM Fig. 4.2.3.1-60 (cylindrical afterbody, turbulent boundary layer),
    M 1..6 (clamped)."""
    return chart("datcom-4.2.3.1-60")(np.clip(np.asarray(mach, dtype=float), 1.0, 6.0))


def vacuum_base_drag(mach, gamma=GAMMA_AIR):
    """Base drag on the base area when the base pressure is ~0 (hypersonic wake): C_Db = -Cp_vac =
    2 / (gamma M^2).  At M 6 this is 0.040 against DATCOM Fig. 4.2.3.1-60's 0.037: an upper bound."""
    m = np.maximum(np.asarray(mach, dtype=float), 1.0)
    return 2.0 / (gamma * m**2)

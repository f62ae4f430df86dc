"""Allen-Perkins normal force of a body of revolution: potential term plus viscous cross-flow.

Allen & Perkins, NACA TR 1048 (1951); thesis sec. 4.1.1; Jorgensen, NASA TR R-474 (1977).  The thesis
prints these as lift coefficients; they are NORMAL-force coefficients in body axes (errata item 13):

    CN = (CN_alpha / 2) sin(2a) cos(a/2)  +  eta C_Dc(M_c) (S_p / S_ref) sin(a) |sin(a)|
    Cm = CN_pot (x_m - x_cp) / l_ref     +  CN_visc (x_m - x_p) / l_ref

CN_alpha is the potential (attached-flow) slope on S_ref -- subsonic: slender-body theory times Munk's
apparent-mass factor, 2 (k2 - k1) S_b / S_ref; supersonic: DATCOM charts -- and x_cp its centre of
pressure.  sin(a)|sin(a)| keeps the cross-flow term odd in alpha (the thesis's sin^2 is not).  The
moment signs (nose-up positive about x_m) follow from the slender-body loading dN/dx = q 2 a dS/dx:
M = q 2a int (x_m - x) S'(x) dx = q 2a [V - S_b (l - x_m)], i.e. x_cp = l - V / S_b; the cross-flow
force acts at the planform centroid x_p, nose-up when ahead of x_m.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.interpolate import PchipInterpolator

from aerokit.cache import memoize
from aerokit_plugins.physics.slender_body import munk_k2_minus_k1
from digitized_charts import chart

#: DATCOM Fig. 4.2.1.2-35a is drawn for 2 <= l/d <= 28; Digital DATCOM (BODYRT) clamps outside
ETA_FINENESS_RANGE = (2.0, 28.0)
#: Munk's closed form needs l/d > 1 (a sphere has no apparent-mass lift); stubbier bodies use this
MIN_FINENESS_FOR_MUNK = 1.05


@memoize(maxsize=256)
def apparent_mass_factor(fineness_ratio: float) -> float:
    """Munk's k2 - k1 of the prolate spheroid of the body's fineness ratio (closed form; the curve of
    DATCOM Fig. 4.2.1.1-20, within 0.011 of the chart for 4 <= l/d <= 20, tests/test_body.py)."""
    return float(munk_k2_minus_k1(max(float(fineness_ratio), MIN_FINENESS_FOR_MUNK)))


@memoize(maxsize=256)
def finite_cylinder_factor(fineness_ratio: float) -> float:
    """eta: drag of a finite circular cylinder over that of an infinite one, DATCOM Fig. 4.2.1.2-35a
    (Allen & Perkins, NACA TR 1048), clamped to the chart's l/d range as Digital DATCOM does."""
    f = float(np.clip(fineness_ratio, *ETA_FINENESS_RANGE))
    return float(chart("datcom-4.2.1.2-35a")(f))


#: cross-flow Mach numbers over which eta goes to 1: Jorgensen (NASA TN D-6996, TR R-474) takes eta = 1
#: for supersonic cross flow (M_c > 1), where the ends of a finite cylinder no longer relieve the cross
#: flow, and Digital DATCOM's supersonic body (SYPBOD) uses no eta at all; the smootherstep over
#: M_c 0.8..1.2 (centred on Jorgensen's switch) is ours, so that the cross-flow term is continuous
SUPERSONIC_CROSSFLOW_MACH = (0.8, 1.2)


def crossflow_eta(fineness_ratio: float, mach_cross):
    """Effective eta(l/d, M_c): DATCOM Fig. 4.2.1.2-35a for subsonic cross flow, 1 for supersonic cross
    flow, smootherstep between (SUPERSONIC_CROSSFLOW_MACH).  The same function in every regime."""
    eta = finite_cylinder_factor(fineness_ratio)
    lo, hi = SUPERSONIC_CROSSFLOW_MACH
    t = np.clip((np.asarray(mach_cross, dtype=float) - lo) / (hi - lo), 0.0, 1.0)
    s = t * t * t * (t * (6.0 * t - 15.0) + 10.0)
    return eta + (1.0 - eta) * s


CHART_CDC = "datcom-4.2.1.2-35b"


@functools.lru_cache(maxsize=None)
def _cdc_curve() -> tuple[PchipInterpolator, float, float]:
    points = np.asarray(chart(CHART_CDC).points, dtype=float)
    return PchipInterpolator(points[:, 0], points[:, 1]), float(points[0, 0]), float(points[-1, 0])


def cross_flow_drag_coefficient(mach_cross):
    """C_Dc of a circular cylinder in cross flow vs cross-flow Mach number M_c = M |sin a|,
    DATCOM Fig. 4.2.1.2-35b (subcritical cross-flow Reynolds number; on the planform area d l).
    One chart for every regime (M_c 0..10) so that the cross-flow term is continuous across them,
    clamped at its ends (M_c > 10: the Newtonian plateau the chart reaches).

    Interpolated by a monotone piecewise cubic (Fritsch-Carlson PCHIP, scipy) through the chart's points
    instead of the chart's linear look-up: equal at every point, within the chart's reading accuracy
    between them, and C1 -- the linear look-up's slope jumps at each point (+21 % at M_c = 0.6) put a kink
    in every coefficient along M at fixed alpha (found by tests/test_properties.py at M 0.88, alpha 43 deg,
    where M sin a = 0.6); the curve drawn in the figure is smooth."""
    curve, lo, hi = _cdc_curve()
    mc = np.clip(np.asarray(mach_cross, dtype=float), lo, hi)
    return curve(mc)


def axial_scale(alpha):
    """cos(a)|cos(a)|: zero-lift axial forces scale with the axial dynamic pressure q cos^2 a (the
    cross-flow principle, NACA TR 1048) and reverse with the axial velocity; even in alpha, zero
    broadside (so a body's lift vanishes at 90 deg), C1 everywhere.  Our choice, stated once."""
    c = np.cos(alpha)
    return c * np.abs(c)


def allen_perkins(alpha, cn_alpha_pot, x_cp_pot, eta, cdc, planform_area, planform_centroid,
                  x_ref, s_ref, l_ref):
    """(CN_pot, CN_visc, Cm) of the Allen-Perkins / Jorgensen form (see the module docstring).

    ``cn_alpha_pot`` (per rad, on S_ref) and ``x_cp_pot`` (m) may be arrays (per point) or scalars.
    """
    a = np.asarray(alpha, dtype=float)
    sa = np.sin(a)
    cn_pot = 0.5 * cn_alpha_pot * np.sin(2.0 * a) * np.cos(0.5 * a)
    cn_visc = eta * cdc * (planform_area / s_ref) * sa * np.abs(sa)
    cm = (cn_pot * (x_ref - x_cp_pot) + cn_visc * (x_ref - planform_centroid)) / l_ref
    return cn_pot, cn_visc, cm

"""Potential (attached-flow) normal-force slope of a body and its centre of pressure, per regime.

* subsonic: slender-body theory with Munk's apparent-mass factor (Allen & Perkins, NACA TR 1048;
  DATCOM 4.2.1.1): CN_alpha = 2 (k2 - k1) S_0 / S_ref, x_cp = x_0 - V_0 / S_0 (from the slender-body
  loading dN/dx ~ dS/dx, see crossflow.py), x_0 = l and S_0 = S_b without a boattail;
* supersonic: DATCOM Fig. 4.2.1.1-21a (ogive-cylinder) / -21b (cone-cylinder), CN_alpha on the base
  (cylinder) area vs beta/(l_N/d) and l_A/l_N, and Fig. 4.2.2.1-23a/-23b, x_cp/(l_N + l_A) (left-hand
  charts for beta/(l_N/d) <= 1, right-hand ones in (l_N/d)/beta beyond);
* transonic: Digital DATCOM (TRSONI, DATCOM 4.2.1.1 transonic) interpolates the slope and the moment
  slope linearly in Mach between their M = 0.6 (subsonic) and M = 1.4 (supersonic) values.

The x_cp ordinate is read as x_cp / (l_N + l_A) from the nose tip, as Digital DATCOM (SYPBOD) uses it
(CMAOC = (XCG/RLBP - XCPLB) CNAOC, RLBP = l_N + l_A); at beta/(l_N/d) -> 0 and short afterbodies it is
slender-body theory's nose centre of pressure (cone: 0.667/(1 + l_A/l_N)), while for long afterbodies
and beta/(l_N/d) < 1 the charts move x_cp towards the nose tip (down to 0 at l_A/l_N = 5): data, kept.
Chart ranges: l_A/l_N is read at most 5 (the charts' end); a longer afterbody is taken to carry no
further lift, so x_cp is then read as a distance from the nose, x_cp = (x_cp / l)_chart l_N (1 + 5).
The nose fineness ratio is that of the actual (blunted) nose.  A conical boattail loses lift: DATCOM
Fig. 4.2.1.1-22a (not in digitized_charts) gives Delta CN_alpha = F(l_bt/(d beta)) (1 - (d_b/d)^2) on
S_max, F rising from 0 to the slender-body value -2; we use F = -2 tanh(l_bt / (d beta)), within 0.09
of the chart's curve (tests/test_body.py), acting at the boattail's mid-length, and keep the total at
least BOATTAIL_SLOPE_FLOOR times the chart value (a steep boattail at high Mach cannot cancel the lift).
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import per_vehicle
from digitized_charts import chart

from .crossflow import apparent_mass_factor

#: largest l_A/l_N of DATCOM Figs. 4.2.1.1-21 and 4.2.2.1-23
MAX_AFTERBODY_RATIO = 5.0
#: the boattail lift loss may not reduce the supersonic slope below this fraction of the no-boattail chart
#: value (our floor; without it the slope can reach zero and x_cp is undefined)
BOATTAIL_SLOPE_FLOOR = 0.2
#: Mach numbers between which DATCOM interpolates the transonic body slopes (Digital DATCOM TRSONI)
TRANSONIC_SLOPE_MACH = (0.6, 1.4)

_CONE_NOSES = ("cone", "blunted_cone")


#: DATCOM 4.2.1.1 (subsonic bodies): the potential flow ceases at x_0 = 0.378 l + 0.527 x_1, x_1 the station
#: where dS/dx is most negative (Digital DATCOM BODYRT); a body without boattail has x_0 = l
POTENTIAL_END_COEFFICIENTS = (0.378, 0.527)


@per_vehicle(maxsize=256)
def subsonic_slope(vehicle) -> tuple[float, float]:
    """(CN_alpha per rad on S_ref, x_cp m from the nose) of the potential term, slender-body theory.

    CN_alpha = 2 (k2 - k1) S_0 / S_ref and x_cp = x_0 - V_0 / S_0, with S_0 and V_0 the cross-section at
    and the volume ahead of x_0, where the potential flow ceases (DATCOM 4.2.1.1): x_0 = l without a
    boattail (then S_0 = S_b, V_0 = V: Allen & Perkins' form), else 0.378 l + 0.527 x_1 with x_1 the
    boattail start (where dS/dx is most negative), capped at l.
    """
    b = vehicle.geometry.body
    k = apparent_mass_factor(b.fineness_ratio)
    if b.boattail_length > 0 and b.base_diameter < b.diameter:
        c0, c1 = POTENTIAL_END_COEFFICIENTS
        x1 = b.nose_length + b.cylinder_length
        x0 = min(c0 * b.length + c1 * x1, b.length)
        x, r = b.profile
        s0 = math.pi * float(b.radius(x0)) ** 2
        m = x <= x0
        xs = np.concatenate([x[m], [x0]])
        rs = np.concatenate([r[m], [float(b.radius(x0))]])
        v0 = float(np.sum(0.5 * math.pi * (rs[1:] ** 2 + rs[:-1] ** 2) * np.diff(xs)))
    else:
        x0, s0, v0 = b.length, b.base_area, b.volume
    cn_a = 2.0 * k * s0 / vehicle.reference.S_ref
    return cn_a, x0 - v0 / s0


def _supersonic_charts(nose_shape: str):
    if nose_shape in _CONE_NOSES:
        return chart("datcom-4.2.1.1-21b"), chart("datcom-4.2.2.1-23b-left"), chart("datcom-4.2.2.1-23b-right")
    return chart("datcom-4.2.1.1-21a"), chart("datcom-4.2.2.1-23a-left"), chart("datcom-4.2.2.1-23a-right")


def boattail_slope_factor(fb_over_beta):
    """F of DATCOM Fig. 4.2.1.1-22a (boattail CN_alpha increment per (1 - (d_b/d)^2), on S_max) as
    -2 tanh(l_bt / (d beta)): 0 for a short boattail or high Mach, slender-body theory's -2 for a long one."""
    return -2.0 * np.tanh(np.asarray(fb_over_beta, dtype=float))


def supersonic_slope(vehicle, mach) -> tuple[np.ndarray, np.ndarray]:
    """(CN_alpha per rad on S_ref, x_cp m from the nose) from DATCOM Figs. 4.2.1.1-21 and 4.2.2.1-23.

    Valid M > 1 (beta = sqrt(M^2 - 1); the charts start at beta = 0).
    """
    b = vehicle.geometry.body
    m = np.asarray(mach, dtype=float)
    beta = np.sqrt(np.maximum(m**2 - 1.0, 0.0))
    f_n = b.nose_fineness_ratio
    l_a = b.cylinder_length
    ratio = min(l_a / b.nose_length, MAX_AFTERBODY_RATIO)
    cn_chart, left, right = _supersonic_charts(b.nose_shape)
    x1 = beta / f_n
    cn_base = cn_chart(np.clip(x1, 0.0, 10.0), np.full_like(x1, ratio))
    xl = left(np.clip(x1, 0.0, 1.0), np.full_like(x1, ratio))
    xr = right(np.clip(f_n / np.maximum(beta, 1e-9), 0.0, 1.0), np.full_like(x1, ratio))
    x_over_l = np.where(x1 <= 1.0, xl, xr)
    x_cp = x_over_l * b.nose_length * (1.0 + ratio)
    s_ref = vehicle.reference.S_ref
    cn_a = cn_base * b.max_frontal_area / s_ref
    if b.boattail_length > 0 and b.base_area < b.max_frontal_area:
        loss = boattail_slope_factor(b.boattail_length / (b.diameter * np.maximum(beta, 1e-9)))
        d_cn = np.maximum(loss * (1.0 - b.base_area / b.max_frontal_area) * b.max_frontal_area / s_ref,
                          (BOATTAIL_SLOPE_FLOOR - 1.0) * cn_a)
        x_bt = b.nose_length + b.cylinder_length + 0.5 * b.boattail_length
        x_cp = (cn_a * x_cp + d_cn * x_bt) / (cn_a + d_cn)
        cn_a = cn_a + d_cn
    return cn_a, x_cp


def transonic_slope(vehicle, mach) -> tuple[np.ndarray, np.ndarray]:
    """(CN_alpha, x_cp): slope and moment slope linear in Mach between M 0.6 (subsonic) and 1.4
    (supersonic), as Digital DATCOM's TRSONI does (DATCOM 4.2.1.1 / 4.2.2.1, transonic)."""
    m0, m1 = TRANSONIC_SLOPE_MACH
    cn0, x0, cn1, x1 = _transonic_ends(vehicle)
    t = np.clip((np.asarray(mach, dtype=float) - m0) / (m1 - m0), 0.0, 1.0)
    cn = cn0 + (cn1 - cn0) * t
    mom = cn0 * x0 + (cn1 * x1 - cn0 * x0) * t  # CN_alpha * x_cp is linear in the moment slope
    return cn, mom / cn


@per_vehicle(maxsize=256)
def _transonic_ends(vehicle) -> tuple[float, float, float, float]:
    """(CN_alpha, x_cp) at M 0.6 (subsonic) and M 1.4 (supersonic charts): the ends of ``transonic_slope``,
    once per vehicle (``aerokit.cache``)."""
    cn0, x0 = subsonic_slope(vehicle)
    cn1, x1 = supersonic_slope(vehicle, np.array([TRANSONIC_SLOPE_MACH[1]]))
    return cn0, x0, float(cn1[0]), float(x1[0])

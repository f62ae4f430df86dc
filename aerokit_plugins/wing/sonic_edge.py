"""Supersonic lift-slope correction of thick and round leading edges near the sonic-edge condition.

Helper module (no METHODS).  DATCOM 4.1.3.2 (supersonic, straight-tapered wings), step 2: the linear-theory
normal-force slope of Fig. 4.1.3.2-56 is multiplied by (C_N_alpha) / (C_N_alpha)_theory of Fig. 4.1.3.2-60,
"for wings approaching the sonic-leading-edge condition" -- an empirical factor from tests that falls well
below 1 for blunt edges as beta / tan(Lambda_LE) approaches 1 from either side (linear theory's leading-edge
suction and edge loading are not realised on a thick edge).  USAF Digital DATCOM applies it always
(subroutine SUPLNG: CNA = CNTHRY * CNCNT, CNCNT capped at 1):

* Fig. 4.1.3.2-60a, subsonic leading edge: against beta / tan(Lambda_LE) and Delta y_perp = Delta y / cos(Lambda_LE);
* Fig. 4.1.3.2-60b, supersonic leading edge: against tan(Lambda_LE) / beta and the leading-edge semi-wedge
  angle normal to the edge, delta_perp = atan(Delta y_perp / 5.85) (the figure's Delta y_perp = 5.85 tan delta_perp),

with Delta y the difference of the upper-surface ordinates at 6 % and 0.15 % chord, in per cent of chord
(DATCOM Sec. 2.2.1, Fig. 2.2.1-8; 2.6 for a NACA 0010).  Issue 15: without this factor aerokit's exposed
wing of the Shuttle-like wing-body had 19 % more normal-force slope than DATCOM at M 2.

The figure is ``digitized_charts`` ``datcom-4.1.3.2-60a`` / ``-60b`` (Digital DATCOM's SUPLNG tables, with
their provenance); it is looked up with inputs held at the table ends, as SUPLNG's INTERX does (``chart_clamped``).
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import memoize
from aerokit_plugins.wing_body.interference import chart_clamped

#: DATCOM Fig. 4.1.3.2-60a (subsonic leading edge: beta/tan(Lambda_LE), Delta y_perp) and -60b (supersonic
#: leading edge: tan(Lambda_LE)/beta, delta_perp in deg)
CHART_SUBSONIC_EDGE = "datcom-4.1.3.2-60a"
CHART_SUPERSONIC_EDGE = "datcom-4.1.3.2-60b"
#: the figure's relation between Delta y_perp (per cent chord) and the semi-wedge angle delta_perp
DELTA_Y_PER_TAN_WEDGE = 5.85
#: chord stations (fractions) of DATCOM's leading-edge sharpness parameter Delta y
DELTA_Y_STATIONS = (0.0015, 0.06)


@memoize(maxsize=256)
def leading_edge_sharpness(airfoil: str, thickness_ratio: float) -> float:
    """DATCOM's Delta y (per cent chord): upper-surface ordinate at 6 % chord minus that at 0.15 % chord."""
    from aerokit.geometry import airfoil_half_thickness  # imported here: the import block is shared

    y, _ = airfoil_half_thickness(airfoil, thickness_ratio, np.array(DELTA_Y_STATIONS))
    return float(100.0 * (y[1] - y[0]))


def sonic_edge_factor(beta, tan_le: float, delta_y: float) -> np.ndarray:
    """(C_N_alpha) / (C_N_alpha)_theory of DATCOM Fig. 4.1.3.2-60a/b (at most 1, as Digital DATCOM caps it).

    ``beta`` = sqrt(M^2 - 1) (array), ``tan_le`` the leading-edge sweep tangent, ``delta_y`` the section's
    Delta y (``leading_edge_sharpness``).  An unswept wing has a supersonic edge at tan/beta = 0: factor 1."""
    beta = np.asarray(beta, dtype=float)
    cos_le = 1.0 / math.sqrt(1.0 + tan_le * tan_le)
    dy_perp = delta_y / cos_le
    ratio = tan_le / np.maximum(beta, 1e-12)  # tan(Lambda_LE) / beta; < 1: supersonic edge
    sub = chart_clamped(CHART_SUBSONIC_EDGE, 1.0 / np.maximum(ratio, 1e-12), dy_perp)
    wedge_deg = math.degrees(math.atan(dy_perp / DELTA_Y_PER_TAN_WEDGE))
    sup = chart_clamped(CHART_SUPERSONIC_EDGE, ratio, wedge_deg)
    return np.minimum(np.where(ratio > 1.0, sub, sup), 1.0)

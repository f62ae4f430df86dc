"""The exposed wing panels (DATCOM 4.3.1.2 build-up) and the planform functions of supersonic linear theory.

Helper module (no METHODS).  The exposed panels are the parts of the trapezoidal wing outboard of the
body radius, joined at their root chord into one trapezoidal wing of span b_e = b - d (the "exposed
wing" of DATCOM 4.3.1.2 and NACA TR 1307).  Straight-tapered: every constant-chord-fraction line of the
exposed wing is the same line as on the full wing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipe

from aerokit.cache import memoize
from aerokit.geometry import WingGeometry


@dataclass(frozen=True)
class ExposedWing:
    span: float          # b_e, both panels, m
    root_chord: float    # chord at the body side, m
    tip_chord: float
    sweep_le: float      # rad
    x_le_root: float     # x of the exposed root leading edge, m from the nose
    thickness_ratio: float
    airfoil: str
    incidence: float     # rad

    @classmethod
    def of(cls, w: WingGeometry) -> "ExposedWing":
        r = w.body_diameter / 2.0
        return cls(span=w.exposed_span, root_chord=w.exposed_root_chord, tip_chord=w.tip_chord,
                   sweep_le=w.sweep_le, x_le_root=float(w.x_le_at(r)), thickness_ratio=w.thickness_ratio,
                   airfoil=w.airfoil, incidence=w.incidence)

    @property
    def taper(self) -> float:
        return self.tip_chord / self.root_chord

    @property
    def area(self) -> float:
        return self.span * (self.root_chord + self.tip_chord) / 2.0

    @property
    def aspect_ratio(self) -> float:
        return self.span**2 / self.area

    @property
    def mac(self) -> float:
        lam = self.taper
        return 2.0 / 3.0 * self.root_chord * (1 + lam + lam * lam) / (1 + lam)

    @property
    def y_mac(self) -> float:
        """Spanwise station of the MAC from the exposed root (= the area centroid of one panel)."""
        lam = self.taper
        return self.span / 6.0 * (1 + 2 * lam) / (1 + lam)

    @property
    def x_le_mac(self) -> float:
        return self.x_le_root + self.y_mac * math.tan(self.sweep_le)

    def tan_sweep(self, chord_fraction: float) -> float:
        """tan of the sweep of the line at ``chord_fraction`` (DATCOM 2.2.2)."""
        lam, A = self.taper, self.aspect_ratio
        return math.tan(self.sweep_le) - 4.0 * chord_fraction * (1 - lam) / (A * (1 + lam))

    def sweep(self, chord_fraction: float) -> float:
        return math.atan(self.tan_sweep(chord_fraction))

    def sweep_line_coefficients(self) -> tuple[float, float]:
        """(tan L_LE, d tan L / d(chord fraction)): tan L(x) = tan L_LE - 4 x (1 - lambda) / (A (1 + lambda))."""
        lam, A = self.taper, self.aspect_ratio
        return math.tan(self.sweep_le), -4.0 * (1 - lam) / (A * (1 + lam))


# ----------------------------------------------------------------------------- supersonic planform

def puckett_stewart_factor(m):
    """Delta-wing lift relative to the 2-D value, G = CL_alpha / (4 / beta), m = beta / tan(Lambda_LE).

    Puckett & Stewart (J. Aero. Sci. 14, 1947; thesis 4.2.3) for a flat delta wing of semi-apex angle
    eps (tan eps = cot Lambda_LE) at Mach angle mu: with m = tan eps / tan mu = beta cot Lambda_LE,
      subsonic leading edge (m < 1):  CL_alpha = 2 pi tan eps / E(k), k = sqrt(1 - m^2)  ->  G = pi m / (2 E(k));
      sonic (m = 1):                  E(0) = pi / 2, CL_alpha = 4 / beta                 ->  G = 1;
      supersonic leading edge (m > 1): CL_alpha = 4 / beta                                ->  G = 1;
    m -> 0 gives slender-wing theory CL_alpha = pi A / 2 (R. T. Jones, NACA TR 835), A = 4 cot Lambda_LE.
    E is the complete elliptic integral of the second kind (scipy.special.ellipe takes k^2).  The thesis
    prints E(k) = sqrt(1 - tan eps / tan mu), an OCR error.
    """
    m = np.asarray(m, dtype=float)
    ms = np.clip(m, 0.0, 1.0)
    return np.where(m < 1.0, math.pi * ms / (2.0 * ellipe(1.0 - ms * ms)), 1.0)


def leading_edge_suction_factor(m):
    """Leading-edge thrust of a delta wing with a subsonic leading edge: CT = sqrt(1 - m^2) CL^2 / (pi A_delta),
    0 for m >= 1 (Puckett & Stewart / Brown, NACA TN 1183; the thesis's CD = alpha CL - CL^2 sqrt(1 - m^2) / (pi A)).
    Gives CD / CL^2 = 1 / (pi A) as m -> 0 (slender wing, R. T. Jones) and 1 / A at m = 1 (sonic edge)."""
    m = np.clip(np.asarray(m, dtype=float), 0.0, 1.0)
    return np.sqrt(1.0 - m * m)


def evvard_tip_factor(beta, w: ExposedWing):
    """Lift fraction left by the tip Mach cones, F = 1 - c_t^2 / (2 beta S_e) (Evvard, NACA TN 1382 / TR 951):
    within the cone from each tip leading edge (a triangle of streamwise side c_t and width c_t / beta)
    the mean loading is half the two-dimensional one.  For a rectangular wing F = 1 - 1/(2 beta A), the
    thesis 4.2.3 correction; a pointed tip (delta) loses nothing.  Valid while the tip cone stays on its
    own panel... up to the other tip (beta >= c_t / b_e, beta A >= 1 for a rectangle); below that beta is
    held at c_t / b_e (F >= 1 - c_t b_e / (2 S_e), = 1/2 for a rectangle)."""
    b = np.maximum(np.asarray(beta, dtype=float), w.tip_chord / w.span)
    return 1.0 - w.tip_chord**2 / (2.0 * b * w.area)


def delta_wing_loading(nu, m, beta):
    """Conical lifting pressure dCp / alpha of a flat delta wing at the ray nu = y / (x tan eps) (0 at the
    root, 1 on the leading edge), m = beta / tan L_LE (linear theory; Puckett & Stewart 1947, Jones & Cohen,
    *High Speed Wing Theory*, sec. 5):

      m < 1:  dCp/alpha = 4 tan eps / (E(k) sqrt(1 - nu^2)),  k^2 = 1 - m^2,  tan eps = m / beta;
      m > 1:  dCp/alpha = 4 / (beta s) (2/pi) asin(min(1, s / sqrt(1 - nu^2))),  s = sqrt(1 - 1/m^2),
              i.e. the swept 2-D value 4 / sqrt(beta^2 - tan^2 L_LE) between the apex Mach cone and the
              leading edge and a conical fall-off inside.
    Both integrate over a delta to Puckett-Stewart's CL_alpha and join at m = 1 (8 / (pi beta sqrt(1 - nu^2))).
    """
    nu = np.clip(np.asarray(nu, dtype=float), 0.0, 1.0 - 1e-12)
    m = np.asarray(m, dtype=float)
    beta = np.asarray(beta, dtype=float)
    r = np.sqrt(1.0 - nu * nu)
    msub = np.clip(m, 1e-9, 1.0)
    sub = 4.0 * (msub / beta) / (ellipe(1.0 - msub * msub) * r)
    sm = np.sqrt(np.clip(1.0 - 1.0 / np.maximum(m, 1.0) ** 2, 1e-12, 1.0))
    sup = 4.0 / (beta * sm) * (2.0 / math.pi) * np.arcsin(np.minimum(1.0, sm / r))
    return np.where(m < 1.0, sub, sup)


#: Gauss-Legendre points of the planform integration (spanwise x chordwise); the delta-wing values agree
#: with Puckett-Stewart's closed form to < 1e-3 (tests/test_wing.py)
_N_GAUSS = 40
#: Gauss points per direction of the tip-cone integral (``_tip_cone_loss``)
_N_GAUSS_TIP = 24


@memoize(maxsize=8)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (``numpy.polynomial.legendre.leggauss``), computed once
    per ``n`` (an eigenvalue problem: it cost more than the integrals it serves); read-only arrays."""
    return np.polynomial.legendre.leggauss(n)


def tip_cone_factor(x_from_tip_le, y_from_tip, beta):
    """Evvard's tip loading (NACA TN 1382 / TR 951; Jones & Cohen, *High Speed Wing Theory*, sec. 6) as a
    factor on the local loading: inside the Mach cone from the tip's leading-edge corner the lifting
    pressure is the one without the tip times (2/pi) asin(sqrt(t)), t = beta y' / x' (y' inboard of the
    streamwise tip, x' behind the corner): 0 on the tip edge, 1 on the Mach line, mean 1/2 over the cone
    (the rectangular wing's 4/beta (1 - 1/(2 beta A))).  Outside the cone 1."""
    x = np.asarray(x_from_tip_le, dtype=float)
    t = np.where(x > 0.0, beta * np.asarray(y_from_tip, dtype=float) / np.where(x > 0.0, x, 1.0), np.inf)
    return np.where(t < 1.0, (2.0 / math.pi) * np.arcsin(np.sqrt(np.clip(t, 0.0, 1.0))), 1.0)


def planform_lift_slope(beta, w: ExposedWing, tips: bool = False):
    """Linear-theory lift slope per rad on S_e of the exposed trapezoid (apex at the exposed root leading
    edge): the delta-wing conical loading of the same leading-edge sweep (:func:`delta_wing_loading`)
    integrated over the actual planform; with ``tips`` times Evvard's tip-cone factor at each point
    (:func:`tip_cone_factor`), without it no tip effects.  Exact for a delta (Puckett & Stewart), 4/beta
    for an unswept wing without tips; the trailing edge is assumed supersonic (no Kutta-condition
    correction).  Chordwise substitution x = x_LE + (x_TE - x_LE) u^2 removes the 1/sqrt singularity."""
    beta_in = np.atleast_1d(np.asarray(beta, dtype=float))
    beta, inv = np.unique(beta_in, return_inverse=True)  # tables have few distinct Mach numbers
    t = math.tan(w.sweep_le)
    m = beta / t if t > 1e-12 else np.full_like(beta, 1e12)
    gy, wy = gauss_legendre(_N_GAUSS)
    s = w.span / 2.0
    y = 0.5 * s * (gy + 1.0)
    wy = 0.5 * s * wy
    gu, wu = gauss_legendre(_N_GAUSS)
    u = 0.5 * (gu + 1.0)
    wu = 0.5 * wu
    x_le = (y * t)[None, :, None]
    x_te = x_le + (w.root_chord - (w.root_chord - w.tip_chord) * y / s)[None, :, None]
    # each chord is split where the apex Mach line x = beta y crosses it (a supersonic edge: the loading
    # is constant ahead of it and has a square-root kink on it; the split keeps the quadrature smooth in
    # Mach); with a subsonic edge the whole chord is one piece, x = x_LE + (x_TE - x_LE) u^2
    b3 = beta[:, None, None]
    x_k = np.where((m >= 1.0)[:, None, None], np.clip(b3 * y[None, :, None], x_le, x_te), x_le)
    xa = x_le + (x_k - x_le) * u[None, None, :]
    xb = x_k + (x_te - x_k) * u[None, None, :] ** 2
    x = np.concatenate([xa, xb], axis=2)
    jac = np.concatenate([np.broadcast_to(x_k - x_le, xa.shape), 2.0 * (x_te - x_k) * u[None, None, :]], axis=2)
    nu = np.where(x > 0.0, x_le / np.maximum(x, 1e-300), 0.0)
    weight = wy[None, :, None] * np.concatenate([wu, wu])[None, None, :] * jac
    load = delta_wing_loading(nu, m[:, None, None], b3)
    # the subsonic-edge loading ~ 1/sqrt(1 - nu) cancels the Jacobian's u: integrate load * jac
    lift = 2.0 * np.sum(load * weight, axis=(1, 2))
    if tips and w.tip_chord > 0.0:
        lift = lift + 2.0 * _tip_cone_loss(beta, m, w)
    return (lift / w.area)[inv].reshape(beta_in.shape)


def _tip_cone_loss(beta: np.ndarray, m: np.ndarray, w: ExposedWing) -> np.ndarray:
    """Integral over one tip's Mach cone of load x (tip_cone_factor - 1) (negative), per unit alpha.

    Conical coordinates from the tip's leading-edge corner: x' behind it, y' = t x' / beta inboard of the
    tip, t = sin^2(theta) (the factor is 2 theta / pi: smooth in theta), x' up to the trailing edge,
    X(t) = c_t / (1 + t tan(L_TE) / beta), and never inboard of the exposed root (y' <= b_e / 2, where
    Evvard's construction ends).  In these coordinates no kink of the integrand moves with beta, so the
    quadrature is smooth in Mach (a point-by-point factor on the planform grid was not)."""
    s = w.span / 2.0
    t_le = math.tan(w.sweep_le)
    t_te = t_le - (w.root_chord - w.tip_chord) / s  # d x_TE / d y, tan of the trailing-edge sweep
    x_tip = s * t_le
    g, wg = gauss_legendre(_N_GAUSS_TIP)
    th = 0.25 * math.pi * (g + 1.0)
    wth = 0.25 * math.pi * wg
    v = 0.5 * (g + 1.0)
    wv = 0.5 * wg
    tt = np.sin(th) ** 2  # (n_theta,)
    b = beta[:, None]
    denom = 1.0 + tt[None, :] * t_te / b
    x_max = np.where(denom > 1e-9, w.tip_chord / np.maximum(denom, 1e-9), np.inf)
    x_max = np.minimum(x_max, s * b / np.maximum(tt[None, :], 1e-12))  # (n_beta, n_theta)
    # split where the apex Mach line x = beta y crosses the ray (a supersonic edge), as in the planform
    # integral: x' = (beta s - x_tip) / (1 + t); a subsonic edge has its 1/sqrt singularity at the corner
    x_k = np.where((m >= 1.0)[:, None], np.clip((b * s - x_tip) / (1.0 + tt[None, :]), 0.0, x_max), 0.0)
    x_k, x_max = x_k[:, :, None], x_max[:, :, None]
    xp = np.concatenate([x_k * v, x_k + (x_max - x_k) * v**2], axis=2)
    dxp = np.concatenate([np.broadcast_to(x_k, x_k.shape[:2] + v.shape), 2.0 * (x_max - x_k) * v], axis=2)
    wv2 = np.concatenate([wv, wv])
    yp = tt[None, :, None] * xp / b[:, :, None]
    x = x_tip + xp
    y = s - yp
    nu = np.where(x > 0.0, y * t_le / np.maximum(x, 1e-300), 0.0)
    load = delta_wing_loading(nu, m[:, None, None], beta[:, None, None])
    factor = 2.0 * th / math.pi
    # dA = dx' dy' = (x' / beta) dt dx', dt = 2 sin cos d(theta)
    jac = (xp / b[:, :, None]) * (2.0 * np.sin(th) * np.cos(th))[None, :, None] * dxp
    integrand = load * (factor[None, :, None] - 1.0) * jac
    return np.sum(integrand * wth[None, :, None] * wv2[None, None, :], axis=(1, 2))


def supersonic_lift_slope(beta, w: ExposedWing):
    """Exposed-wing linear-theory lift slope per rad on S_e: the conical delta loading over the planform with
    Evvard's tip loading applied point by point (``planform_lift_slope(..., tips=True)``).  Against DATCOM
    Fig. 4.1.3.2-56 (linear theory, tabulated in Digital DATCOM SUPLNG) within a few per cent (tests/test_wing.py);
    the former area factor ``evvard_tip_factor`` took the tip cones at the mean loading, 10 % high for
    issue 15's wing at M 1.2 (subsonic leading edge, loading peaked at the edge)."""
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    return planform_lift_slope(beta, w, tips=True)


def supersonic_induced_factor(beta, w: ExposedWing, suction: bool):
    """Drag due to lift in body axes: CA_L = -k_T CN^2 (leading-edge thrust), k_T = s sqrt(1 - m^2) / (pi A_delta),
    A_delta = 4 cot L_LE, for a round (``suction``) leading edge; CN alone gives CD = alpha CL (no suction)."""
    t = math.tan(w.sweep_le)
    if not suction or t < 1e-12:
        return np.zeros_like(np.asarray(beta, dtype=float))
    m = np.asarray(beta, dtype=float) / t
    return leading_edge_suction_factor(m) / (math.pi * 4.0 / t)

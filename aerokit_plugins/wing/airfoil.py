"""Airfoil-section quantities the wing methods share: profile integrals, section lift slope, critical
Mach number, Busemann's second-order supersonic theory and Newtonian / tangent-wedge pressure integration.

Helper module (no METHODS).  Sections are the symmetric families of ``aerokit.geometry``; every
function is vectorised over Mach number / angle of attack.  Conventions (one, stated once --
seed-errata item 15): surface slopes are streamwise; the Busemann coefficients are the thesis-4.2.3 ones,

    C1 = 1 / sqrt(Mn^2 - 1),   C2 = ((Mn^2 - 2)^2 + gamma Mn^4) / (4 (Mn^2 - 1)^2),
    Cp = 2 C1 theta + 2 C2 theta^2       (theta: flow deflection, compression positive, on q_normal),

with Mn = M cos(Lambda) the Mach number normal to a sweep line Lambda (simple sweep theory).  This is
Busemann's expansion Cp = K1 theta + K2 theta^2 with K1 = 2 C1, K2 = 2 C2 (Liepmann & Roshko, *Elements
of Gasdynamics*, sec. 4.17); the 2/sqrt(M^2 - 1) of thesis sec. 4.4 is K1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import trapezoid

from aerokit.cache import bounded_cache
from aerokit.flow import GAMMA_AIR
from aerokit.geometry import airfoil_half_thickness

#: NACA 4-digit leading-edge radius r_LE / c = 1.1019 (t/c)^2 (Abbott & von Doenhoff, *Theory of Wing
#: Sections*, 1959, sec. 6.4)
NACA4_LE_RADIUS_COEFF = 1.1019

#: chordwise samples of the profile integrals (cosine-clustered at both ends; the double-wedge and
#: hexagonal kinks are sample points)
_N_PROFILE = 4001

#: potential-flow thickness effect on the section lift slope, a0 = 2 pi (1 + 0.77 t/c)
#: (Abbott & von Doenhoff 1959, sec. 4.3 / Riegels: thick symmetric sections in inviscid flow)
THICKNESS_LIFT_SLOPE_COEFF = 0.77
#: measured / inviscid section lift slope of NACA 4-digit sections at Re ~ 6e6 (NACA 0012: 0.108 /deg
#: = 6.19 /rad measured vs 2 pi (1 + 0.77 * 0.12) = 6.86 inviscid, Abbott & von Doenhoff 1959,
#: appendix IV data): the boundary-layer decambering, taken as 0.9 for all families
VISCOUS_LIFT_SLOPE_FACTOR = 0.9

#: Korn's airfoil technology factor for conventional (NACA 4/5/6-series) sections (Mason, *Configuration
#: Aerodynamics*, ch. 7, Korn equation extended by simple sweep theory)
KORN_KAPPA_CONVENTIONAL = 0.87
#: M_cr = M_dd - (0.1/80)^(1/3): Lock's 4th-power drag rise CD_w = 20 (M - M_cr)^4 reaches the
#: drag-divergence criterion dCD/dM = 0.1 at M_dd (Mason, ch. 7)
LOCK_MCR_OFFSET = (0.1 / 80.0) ** (1.0 / 3.0)

#: DATCOM 4.1.5.1 thickness-location factor L of the form factor 1 + L t/c + 100 (t/c)^4
DATCOM_L_TMAX_AFT = 1.2   # maximum thickness at or behind 0.3 c
DATCOM_L_TMAX_FWD = 2.0   # maximum thickness ahead of 0.3 c


@dataclass(frozen=True)
class Section:
    """Derived quantities of one symmetric section (chord units).

    ``B2`` = int (t_u^2 + t_l^2) dx, ``A3`` = int (t_u^3 + t_l^3) dx, ``A2`` = int (t_l^2 - t_u^2) dx with
    t_u = dy_u/dx and t_l = -dy_l/dx the surface slopes (thesis 4.2.3 integrals in a sign convention that
    makes them non-negative for a symmetric section; A2 = 0 and A3 = 0 for fore-aft symmetric ones).
    For the round-nosed NACA 4-digit family (dy/dx ~ x^-1/2) B2 diverges logarithmically and A3 like
    x0^-1/2: the integrals start at the leading-edge-radius station x0 = r_LE / c, where the surface slope
    is already ~ 1 and the small-perturbation theory has no meaning; the blunt nose itself (a detached
    shock) is not modelled.  Sharp sections integrate from x0 = 0.
    """

    family: str
    t: float
    x0: float
    x_tmax: float
    area: float      # section area / c^2
    B2: float
    A2: float
    A3: float
    x: np.ndarray    # upper-surface nodes (x, y) for the Newtonian panel integration
    y: np.ndarray


@lru_cache(maxsize=32)
def section(family: str, t: float) -> Section:
    if not (0.0 < t <= 0.3):
        raise ValueError(f"thickness_ratio = {t!r} is outside the allowed range (0, 0.3]")
    u = 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, _N_PROFILE)))
    kinks = {"double_wedge": [0.5], "hexagonal": [1 / 3, 2 / 3]}.get(family, [])
    x = np.unique(np.concatenate([u, kinks]))
    y, _ = airfoil_half_thickness(family, t, x)
    x0 = NACA4_LE_RADIUS_COEFF * t * t if family == "naca4" else 0.0
    # panel slopes (exact for the piecewise-linear sections)
    slope = np.diff(y) / np.diff(x)
    w = np.clip(x[1:], x0, None) - np.clip(x[:-1], x0, None)  # panel widths beyond x0
    B2 = float(np.sum(2.0 * slope**2 * w))
    A3 = float(np.sum(2.0 * slope**3 * w))
    area = float(2.0 * trapezoid(y, x))
    x_tmax = float(x[np.argmax(y)])
    return Section(family, float(t), x0, x_tmax, area, B2, 0.0, A3, x, y)


def section_lift_slope(t: float) -> float:
    """Incompressible section lift slope a0 per rad: 2 pi (1 + 0.77 t/c) x 0.9 (see the constants)."""
    return 2.0 * math.pi * (1.0 + THICKNESS_LIFT_SLOPE_COEFF * t) * VISCOUS_LIFT_SLOPE_FACTOR


def form_factor_increment(sec: Section) -> float:
    """Profile (pressure) drag / friction drag of a section: L t/c + 100 (t/c)^4 (DATCOM 4.1.5.1-a; the
    thesis 4.2.1 prints it without L).  The lifting-surface correction R_LS is taken as 1."""
    L = DATCOM_L_TMAX_AFT if sec.x_tmax >= 0.3 - 0.005 else DATCOM_L_TMAX_FWD  # NACA 4: 0.3 c
    return L * sec.t + 100.0 * sec.t**4


def critical_mach_normal(t_normal, kappa_a: float = KORN_KAPPA_CONVENTIONAL):
    """Critical Mach number normal to the sweep line of a section of normal thickness ratio t_n at zero
    lift: Korn's M_dd,n = kappa_A - t_n, M_cr,n = M_dd,n - 0.108 (Mason ch. 7; Lock)."""
    return kappa_a - np.asarray(t_normal, dtype=float) - LOCK_MCR_OFFSET


def critical_mach(t: float, sweep: float, kappa_a: float = KORN_KAPPA_CONVENTIONAL) -> float:
    """Free-stream critical Mach number of a swept section (simple sweep theory): M_cr,n(t/cos L) / cos L."""
    c = math.cos(sweep)
    return float(critical_mach_normal(t / c, kappa_a) / c)


def transonic_similarity_k(mach, t):
    """[(gamma + 1) M^2 t]^(2/3): the scale of |1 - M^2| in von Karman's transonic similarity parameter
    xi = (1 - M^2) / [(gamma + 1) M^2 t]^(2/3) (von Karman, J. Math. Phys. 26, 1947;
    Spreiter, NACA TN 2726, 1952)."""
    return ((GAMMA_AIR + 1.0) * np.asarray(mach, dtype=float) ** 2 * t) ** (2.0 / 3.0)


def beta2_normal_transonic(mach, t: float, sweep: float, kappa_a: float = KORN_KAPPA_CONVENTIONAL):
    """Effective 1 - Mn^2 of a swept section through the transonic range (Mn = M cos L, t_n = t / cos L).

    Krasnov's transonic similarity (thesis 4.2.2, formula restored): above the critical Mach number the
    section behaves like the similar section that is critical at the flight Mach number,
    t_cr / t = Mcr^2 (1 - M^2)^(3/2) / (M^2 (1 - Mcr^2)^(3/2)), so that the lift ratio
    CL / CL_PG(M) = (t_cr / t)^(1/3) -- which is Prandtl-Glauert with 1 - M^2 held at von Karman's
    similarity parameter of the critical condition: 1 - M^2 -> xi_cr [(gamma + 1) M^2 t]^(2/3).  Returned:
    smooth_max(1 - Mn^2, xi_cr [(gamma + 1) Mn^2 t_n]^(2/3)), identical to 1 - Mn^2 below M_cr,n and
    bounded away from zero at and beyond Mn = 1.
    """
    mn = np.asarray(mach, dtype=float) * math.cos(sweep)
    t_n = t / math.cos(sweep)
    mcr = float(critical_mach_normal(t_n, kappa_a))
    xi_cr = (1.0 - mcr**2) / transonic_similarity_k(mcr, t_n)
    floor = xi_cr * transonic_similarity_k(mn, t_n)
    return smooth_max(1.0 - mn**2, floor, 0.1 * floor)


def smooth_max(a, b, width):
    """C-infinity max(a, b) with a rounding of the corner over ~width: (a + b + sqrt((a - b)^2 + w^2)) / 2."""
    return 0.5 * (a + b + np.sqrt((a - b) ** 2 + width**2))


# ------------------------------------------------------------------------------ supersonic (Busemann)

def busemann_c1(mach_n):
    """C1 = 1 / sqrt(Mn^2 - 1) (thesis 4.2.3 convention, see the module docstring); Mn > 1."""
    mn = np.asarray(mach_n, dtype=float)
    return 1.0 / np.sqrt(mn**2 - 1.0)


def busemann_c2(mach_n, beta2=None):
    """C2 = ((Mn^2 - 2)^2 + gamma Mn^4) / (4 (Mn^2 - 1)^2); ``beta2`` may replace Mn^2 - 1 in the
    denominator (the transonic floor of :func:`wave_drag_thickness`)."""
    mn = np.asarray(mach_n, dtype=float)
    b2 = mn**2 - 1.0 if beta2 is None else beta2
    return ((mn**2 - 2.0) ** 2 + GAMMA_AIR * mn**4) / (4.0 * b2**2)


def busemann_section(mach_n, alpha, sec: Section, cos_sweep: float = 1.0):
    """Second-order (Busemann) section coefficients (CN, CA, Cm_LE) on the streamwise chord.

    Simple sweep theory: theta_n = theta / cos L, alpha_n = alpha / cos L, Cp = cos^2 L Cp_n, so
    Cp = 2 C1 cos L theta + 2 C2 theta^2 with C1, C2 at Mn.  Integrating over the closed section
    (int t_u dx = int t_l dx = 0):

        CN = 4 C1 cos L alpha + 2 C2 A2,
        CA = 2 C1 cos L B2 + 2 C2 A3 + 4 C2 alpha A2,
        Cm_LE = -2 C1 cos L alpha + 4 C2 alpha S_sec           (nose-up positive, S_sec = section area),

    i.e. CL = CN - alpha CA, CD = alpha CN + CA = 4 C1 cos L alpha^2 + 2 C1 cos L B2 + 2 C2 A3 + 6 C2 alpha A2
    (cf. thesis 4.2.3, whose printed signs differ with its slope convention), and the aerodynamic
    centre x_ac / c = 1/2 - (C2 / (C1 cos L)) S_sec.  Requires Mn > 1; alpha small (rad).
    """
    c1 = busemann_c1(mach_n) * cos_sweep
    c2 = busemann_c2(mach_n)
    alpha = np.asarray(alpha, dtype=float)
    CN = 4.0 * c1 * alpha + 2.0 * c2 * sec.A2
    CA = 2.0 * c1 * sec.B2 + 2.0 * c2 * sec.A3 + 4.0 * c2 * alpha * sec.A2
    Cm = -2.0 * c1 * alpha + 4.0 * c2 * alpha * sec.area
    return CN, CA, Cm


def wave_drag_thickness(mach, sec: Section, tan_sweep_le: float = 0.0, tan_sweep_slope: float = 0.0,
                        kappa_a: float = KORN_KAPPA_CONVENTIONAL):
    """Zero-lift thickness wave drag of the wing sections on the exposed area, at any Mach number >= 0.

    Strip form of simple sweep theory: the surface element at chord fraction x lies on the constant-
    chord-fraction line of sweep tan L(x) = tan L_LE + x tan_sweep_slope (for a trapezoid
    tan_sweep_slope = -4 (1 - lambda) / (A (1 + lambda)), DATCOM 2.2.2), whose normal Mach number is
    Mn(x) = M cos L(x); each element contributes (both surfaces, streamwise slope theta)

    * Mn > 1: Busemann's 2 (2 C1 cos L theta^2 + 2 C2 theta^3) dx (thesis 4.2.3 convention; the second-order
      term limited to half the first-order one, so that no element's drag turns negative), with
      Mn^2 - 1 replaced by smooth_max(Mn^2 - 1, xi_cr [(gamma + 1) Mn^2 t_n]^(2/3)): von Karman's
      transonic similarity bounds the linear theory near Mn = 1 (the sonic value then scales as
      t^(5/3) (gamma + 1)^(-1/3), the transonic similarity law); xi_cr is the similarity parameter of the
      section at its critical Mach number (the floor of the transonic lift, thesis 4.2.2);
    * M_cr,n < Mn < 1: its Mn = 1 value times a C1 smoothstep rising from 0 at the critical normal Mach
      number (Korn / Lock, :func:`critical_mach_normal` with t_n = t / cos L) -- thesis 4.2.2:
      "interpolated between 0 at the critical Mach number and the supersonic result";
    * Mn <= M_cr,n: 0.
    For an unswept wing this is Busemann's 2-D section drag 2 C1 B2 + 2 C2 A3 (above the transonic range).
    The elements ahead of the maximum thickness lie on more swept lines than those behind it on a
    tapered wing, so the drag rises over a Mach range rather than at one critical Mach number.
    """
    mach = np.atleast_1d(np.asarray(mach, dtype=float))
    mu, inv = np.unique(mach, return_inverse=True)
    if sec is section(sec.family, sec.t):  # the cached section of this family and thickness: a valid key
        strips = _WAVE_DRAG_STRIPS.get((sec.family, sec.t, float(tan_sweep_le), float(tan_sweep_slope),
                                        float(kappa_a)),
                                       lambda: _WaveDragStrips(sec, tan_sweep_le, tan_sweep_slope, kappa_a))
    else:
        strips = _WaveDragStrips(sec, tan_sweep_le, tan_sweep_slope, kappa_a)
    cL, mcr, width, element = strips.cL, strips.mcr, strips.width, strips.element
    mn = mu[:, None] * cL
    sonic = strips.sonic
    u = np.clip((mn - mcr) / (1.0 - mcr), 0.0, 1.0)
    per = np.where(mn >= 1.0, element(np.maximum(mn, 1.0)), sonic * u * u * (3.0 - 2.0 * u))
    return np.sum(per * width[None, :], axis=1)[inv].reshape(np.shape(mach))


class _WaveDragStrips:
    """The chordwise strips of ``wave_drag_thickness`` for one section and planform: everything that does
    not depend on the Mach number (strip widths, slopes, sweep cosines, critical normal Mach numbers,
    the similarity floors and the sonic elements), as rows (1, n_strips)."""

    def __init__(self, sec: Section, tan_sweep_le: float, tan_sweep_slope: float, kappa_a: float):
        x, y = sec.x, sec.y
        xm = 0.5 * (x[1:] + x[:-1])
        slope = np.diff(y) / np.diff(x)
        width = np.clip(x[1:], sec.x0, None) - np.clip(x[:-1], sec.x0, None)
        keep = width > 0.0
        xm, self.slope, self.width = xm[keep], slope[keep], width[keep]
        self.cL = np.cos(np.arctan(tan_sweep_le + tan_sweep_slope * xm))[None, :]
        self.t_n = sec.t / self.cL
        self.mcr = critical_mach_normal(self.t_n, kappa_a)
        self.xi_cr = (1.0 - self.mcr**2) / transonic_similarity_k(self.mcr, self.t_n)
        self.sonic = self.element(np.ones_like(self.cL))
        for a in (self.slope, self.width, self.cL, self.t_n, self.mcr, self.xi_cr, self.sonic):
            a.setflags(write=False)

    def element(self, mn):
        """Both surfaces' drag of each strip at normal Mach numbers ``mn`` >= 1 (per unit chord fraction)."""
        floor = self.xi_cr * transonic_similarity_k(mn, self.t_n)
        b2 = smooth_max(mn**2 - 1.0, floor, 0.05 * floor)
        first = 2.0 * self.cL * self.slope**2 / np.sqrt(b2)
        # the second-order term is held within half the first-order one: beyond that the expansion in
        # theta has left its range of validity (steep slopes near Mn = 1) and could make drag negative
        second = np.clip(2.0 * busemann_c2(mn, b2) * self.slope**3, -0.5 * first, 0.5 * first)
        return 2.0 * (first + second)


#: wave-drag strips by (section family, t/c, sweep-line coefficients, Korn factor): planform-only numbers;
#: ~0.2 MB an entry (4000 strips), two entries a vehicle with a fin
_WAVE_DRAG_STRIPS = bounded_cache("aerokit_plugins.wing.airfoil wave-drag strips", maxsize=64)


#: normal Mach number range over which the blunt-leading-edge drag builds up from 0 (subsonic normal flow:
#: the nose pressure is recovered, d'Alembert) to its detached-shock value; an engineering ramp, no theory
_LE_DRAG_RAMP = (1.0, 1.3)


@lru_cache(maxsize=32)
def _nose_impact_integral(family: str, t: float) -> float:
    """Newtonian axial force of the nose region x < x0 (both surfaces, at alpha = 0, per unit Cp_max)."""
    sec = section(family, t)
    x, y = sec.x, sec.y
    dx, dy = np.diff(x), np.diff(y)
    th = np.arctan2(dy, dx)
    xm = 0.5 * (x[1:] + x[:-1])
    cp = np.where(th > 0.0, np.sin(th) ** 2, 0.0)
    return float(np.sum((2.0 * cp * dy)[xm < sec.x0]))


def blunt_leading_edge_drag(mach, sec: Section, tan_sweep_le: float = 0.0):
    """Pressure drag of the round nose x < x0 that the profile integrals leave out (see :class:`Section`).

    Independence principle for a swept blunt leading edge with modified-Newtonian stagnation pressure at
    the normal Mach number Mn = M cos L_LE: Cp = cos^2 L_LE Cp_max(Mn) sin^2(impact) on q_inf, integrated
    over the nose panels of the streamwise section, times a C1 ramp from 0 at Mn = 1.0 to 1 at Mn = 1.3
    (subsonic normal flow recovers the nose pressure; the ramp is an engineering choice).  Zero for sharp
    sections.  The hypersonic Newtonian method integrates the same nose with Cp_max(M), so the two
    regimes agree in kind.
    """
    from aerokit_plugins.physics.newtonian import cp_max_rayleigh_pitot

    mach = np.asarray(mach, dtype=float)
    if sec.x0 <= 0.0:
        return np.zeros_like(mach)
    c2 = 1.0 / (1.0 + tan_sweep_le**2)
    mn = mach * math.sqrt(c2)
    lo, hi = _LE_DRAG_RAMP
    u = np.clip((mn - lo) / (hi - lo), 0.0, 1.0)
    cp = np.asarray(cp_max_rayleigh_pitot(np.maximum(mn, 1.0)), dtype=float)
    return _nose_impact_integral(sec.family, sec.t) * c2 * cp * u * u * (3.0 - 2.0 * u)


# ------------------------------------------------------------------------------ hypersonic (impact)

def tangent_wedge_cp(sin_delta, mach, gamma: float = GAMMA_AIR):
    """Tangent-wedge pressure in hypersonic-similarity form (Anderson, *Hypersonic and High-Temperature
    Gas Dynamics*, ch. 3-4: oblique-shock relation expanded for small angles at hypersonic speed):

        Cp = s^2 [(gamma + 1)/2 + sqrt(((gamma + 1)/2)^2 + 4 / (M s)^2)],  s = sin(delta) >= 0,

    whose strong-shock limit M s -> inf is the thesis-4.2.4 Cp = (gamma + 1) delta^2.  Zero for s <= 0."""
    s = np.maximum(np.asarray(sin_delta, dtype=float), 0.0)
    g = 0.5 * (gamma + 1.0)
    m2 = np.maximum(np.asarray(mach, dtype=float), 1e-9) ** 2
    return np.where(s > 0.0, s * s * g + np.sqrt((s * s * g) ** 2 + 4.0 * s * s / m2), 0.0)


#: panels of the coarse profile used when the pressure law depends on Mach (one row per (alpha, M) pair)
_N_COARSE = 401


@lru_cache(maxsize=32)
def _coarse_nodes(family: str, t: float) -> tuple[np.ndarray, np.ndarray]:
    u = 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, _N_COARSE)))
    kinks = {"double_wedge": [0.5], "hexagonal": [1 / 3, 2 / 3]}.get(family, [])
    x = np.unique(np.concatenate([u, kinks]))
    return x, airfoil_half_thickness(family, t, x)[0]


def hybrid_impact_cp(sin_delta, mach, cp_max):
    """Tangent wedge at small, modified Newtonian at large impact angles:

        Cp = cos^2(d) Cp_TW + sin^2(d) Cp_max sin^2(d).


    A documented engineering blend in the spirit of the hypersonic arbitrary-body programs (tangent wedge
    on slender windward surfaces, Newtonian on blunt ones; Gentry, Smyth & Oliver, *The Mark IV
    Supersonic-Hypersonic Arbitrary-Body Program*, AFFDL-TR-73-159): exact limits Cp -> Cp_TW (which
    tends to Ackeret's 2 d / M at small M d and to (gamma + 1) d^2 at large) as d -> 0 and Cp -> Cp_max at
    d = 90 deg.  Zero for sin_delta <= 0 (shadow)."""
    s = np.maximum(np.asarray(sin_delta, dtype=float), 0.0)
    return (1.0 - s * s) * tangent_wedge_cp(s, mach) + s**4 * np.asarray(cp_max, dtype=float)


def impact_section(alpha, sec: Section, law: str = "newtonian", mach=None, cp_max=None):
    """Section (CN, CA, Cm_LE) by surface-inclination pressure laws, integrated over the panels of the
    actual profile, upper and lower surfaces, shadowed panels (no impact) at Cp = 0 (thesis 4.2.4).

    Panel inclination theta (to the chord), flow from below at alpha: impact sine s_u = sin(theta_u - alpha)
    on the upper, s_l = sin(alpha - theta_l) on the lower surface -- valid at any alpha in -pi..pi.
    ``law``: ``"newtonian"`` Cp = s^2 per unit Cp_max (multiply by Cp_max: 2 classical, the stagnation
    value for modified Newtonian), ``"tangent-wedge"`` (:func:`tangent_wedge_cp`, needs ``mach``) or
    ``"tangent-wedge-newtonian"`` (:func:`hybrid_impact_cp`, needs ``mach`` and ``cp_max``); the Mach-
    dependent laws take one Mach number per alpha and integrate over a 400-panel profile.
    Pressure forces per unit chord: normal (up) (Cp_l - Cp_u) dx, axial (aft) Cp_u dy_u - Cp_l dy_l; the
    moment about the leading edge (nose-up) includes the thickness arms.  A flat plate gives
    CN = Cp_max sin(alpha) |sin(alpha)|, CA = 0, x_cp = c/2.
    """
    a = np.asarray(alpha, dtype=float)[:, None]
    x, y = (sec.x, sec.y) if law == "newtonian" else _coarse_nodes(sec.family, sec.t)
    dx, dy = np.diff(x), np.diff(y)
    xm, ym = 0.5 * (x[1:] + x[:-1]), 0.5 * (y[1:] + y[:-1])
    th = np.arctan2(dy, dx)[None, :]
    s_u = np.sin(th - a)     # upper surface, inclination +theta
    s_l = np.sin(a + th)     # lower surface y_l = -y, inclination -theta: sin(alpha - (-theta))
    if law == "newtonian":
        cp_u = np.where(s_u > 0.0, s_u**2, 0.0)
        cp_l = np.where(s_l > 0.0, s_l**2, 0.0)
    elif law == "tangent-wedge":
        if mach is None:
            raise ValueError("impact_section: law 'tangent-wedge' needs mach")
        mm = np.asarray(mach, dtype=float).reshape(-1, 1)
        cp_u = tangent_wedge_cp(s_u, mm)
        cp_l = tangent_wedge_cp(s_l, mm)
    elif law == "tangent-wedge-newtonian":
        if mach is None or cp_max is None:
            raise ValueError("impact_section: law 'tangent-wedge-newtonian' needs mach and cp_max")
        mm = np.asarray(mach, dtype=float).reshape(-1, 1)
        cm = np.asarray(cp_max, dtype=float).reshape(-1, 1)
        cp_u = hybrid_impact_cp(s_u, mm, cm)
        cp_l = hybrid_impact_cp(s_l, mm, cm)
    else:
        raise ValueError(f"impact_section: law {law!r} unknown; allowed 'newtonian', 'tangent-wedge', "
                         "'tangent-wedge-newtonian'")
    CN = np.sum((cp_l - cp_u) * dx, axis=1)
    # axial (aft +): upper dy_u = dy, lower dy_l = -dy
    CA = np.sum(cp_u * dy + cp_l * dy, axis=1)
    # nose-up moment about the LE: y F_x - x F_y; upper at +ym, lower at -ym
    # (upper: F_x = cp_u dy at +ym; lower: F_x = cp_l dy at -ym)
    Cm = np.sum(ym * (cp_u - cp_l) * dy, axis=1) - np.sum(xm * (cp_l - cp_u) * dx, axis=1)
    return CN, CA, Cm

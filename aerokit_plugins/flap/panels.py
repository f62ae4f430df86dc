"""Plain trailing-edge flap panels: geometry and the pressure laws the flap methods share.

No methods here (no ``METHODS``).  A flap group (``vehicle.flaps``) is a symmetric pair of constant-chord
plain flaps, one on each wing half, from ``inboard_station`` to ``inboard_station + span``.  The hinge line
is parallel to the wing trailing edge (constant flap chord), so its sweep is the trailing-edge sweep.
Chord ratios, hinge and centroid positions are taken at the flap's mid-span station (DATCOM Sec. 6.1
evaluates plain flaps with the flap-chord ratio of the flapped span; the built-in vehicles' flaps are
short enough that the mid-span chord represents them).

Pressure laws
-------------
* Busemann's second-order supersonic theory (Busemann 1935; e.g. Liepmann & Roshko, Elements of
  Gasdynamics, 1957, Sec. 4.11) in the project's one convention (seed-errata item 15), the one of the
  wing methods (``aerokit_plugins.wing.airfoil``, imported, not redefined): the pressure coefficient of a
  surface inclined by theta (positive into the flow) is Cp = 2 C1 theta + 2 C2 theta^2 with
  C1 = 1/beta, C2 = ((gamma + 1) M^4 - 4 beta^2) / (4 beta^4), beta = sqrt(M^2 - 1) (thesis Sec. 4.2.3;
  its Sec. 4.4 writes the same pressure as C1' theta + C2' theta^2 with C1' = 2 C1, C2' = 2 C2).  The
  ratio C2/C1 of the thesis's flap correction (1 - C2/C1 phi_TE) is the same in both conventions.
  tests/test_flaps.py checks the law against the exact oblique-shock pressure.
* Newtonian impact (Newton; Lees' modified form with the stagnation Cp_max): Cp = Cp_max sin^2(theta) on
  surfaces facing the flow, 0 in the shadow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aerokit.cache import per_vehicle
from aerokit.geometry import airfoil_half_thickness
from aerokit_plugins.wing.airfoil import busemann_c1, busemann_c2

#: Hinge-normal Mach number below which the swept-hinge Busemann law is not evaluated (linear theory is
#: singular at M_n = 1); M_n is clamped up to this value and the clamp is reported in the notes.
MIN_HINGE_NORMAL_MACH = 1.15
#: Floor of Busemann's thickness factor (1 - (C2/C1) phi) (see ``busemann_flap_normal_force``).
BUSEMANN_MIN_FACTOR = 0.1


@dataclass(frozen=True)
class FlapPanel:
    """Geometry of one flap group (both sides), everything the flap methods need."""

    name: str
    y_in: float  # inboard edge, m from the centreline
    y_out: float  # outboard edge, m
    chord: float  # flap chord (streamwise), m
    local_chord: float  # wing chord at mid-span of the flap, m
    cf_over_c: float
    area: float  # both flaps, m^2
    eta_in: float  # y_in / (b/2) on the theoretical semi-span
    eta_out: float
    x_le: float  # wing leading edge at the flap mid-span, m from the nose
    x_hinge: float  # hinge line at the flap mid-span, m from the nose
    hinge_sweep: float  # rad (positive swept back)
    tau: float  # mean streamwise half-thickness slope of the wing section over the flap chord, rad
    thickness_ratio: float

    @property
    def x_centroid(self) -> float:
        """Undeflected flap panel centroid (constant-chord panel: hinge + chord/2), m from the nose."""
        return self.x_hinge + 0.5 * self.chord

    @property
    def ahead_of_hinge(self) -> float:
        """Wing chord ahead of the hinge at mid-span (the part that can shadow the flap), m."""
        return self.local_chord - self.chord


@per_vehicle(maxsize=256)
def flap_panels(vehicle) -> tuple[FlapPanel, ...]:
    w = vehicle.geometry.wing
    if w is None:
        return ()
    semi = w.semi_span
    panels = []
    for f in vehicle.flaps:
        y_in, y_out = f.inboard_station, f.inboard_station + f.span
        y_mid = 0.5 * (y_in + y_out)
        c_loc = float(w.chord_at(y_mid))
        cf = f.chord / c_loc
        x_le = float(w.x_le_at(y_mid))
        # mean half-thickness slope over the flap chord: (y_t(hinge) - y_t(TE)) / (c_f/c), chord units
        yt, _ = airfoil_half_thickness(w.airfoil, w.thickness_ratio, np.array([1.0 - cf, 1.0]))
        tau = float(max(yt[0] - yt[1], 0.0) / cf)
        panels.append(FlapPanel(
            name=f.name, y_in=y_in, y_out=y_out, chord=f.chord, local_chord=c_loc, cf_over_c=cf,
            area=2.0 * f.span * f.chord, eta_in=y_in / semi, eta_out=min(y_out / semi, 1.0), x_le=x_le,
            x_hinge=x_le + c_loc - f.chord, hinge_sweep=w.sweep_at(1.0), tau=tau,
            thickness_ratio=w.thickness_ratio,
        ))
    return tuple(panels)


# ---------------------------------------------------------------------------------- Busemann theory

def busemann_flap_normal_force(mach: np.ndarray, delta: np.ndarray, panel: FlapPanel) -> tuple[np.ndarray, np.ndarray]:
    """Normal-force increment of a deflected flap on its own area, Busemann theory with hinge sweep.

    Lower surface inclined by (a + d - tau), upper by -(a + d + tau) (tau the mean half-thickness slope
    over the flap); Cp_lower - Cp_upper = 4 C1 (a + d) - 8 C2 tau (a + d): the quadratic terms of the
    deflection cancel between the surfaces, and the increment due to d is
        dCN_f = 4 C1 d (1 - (C2/C1) phi),  phi = 2 tau
    -- the thesis's / DATCOM's (1 - C2/C1 phi_TE) correction (thesis Sec. 4.4), with the mean flap-surface
    angle in place of the trailing-edge angle (exact for the chord-integrated second-order pressure).
    Hinge-line sweep by simple sweep theory: the flow normal to the hinge, M_n = M cos Lambda_h, sees the
    deflection d (measured normal to the hinge) and the thickness slope tau / cos Lambda_h; pressures scale
    with q_n / q = cos^2 Lambda_h.  Returns (dCN on the flap area, mask of points whose M_n was clamped).
    """
    cl = math.cos(panel.hinge_sweep)
    m_n = np.asarray(mach, dtype=float) * cl
    clamped = m_n < MIN_HINGE_NORMAL_MACH
    m_n = np.maximum(m_n, MIN_HINGE_NORMAL_MACH)
    c1, c2 = busemann_c1(m_n), busemann_c2(m_n)
    tau_n = panel.tau / cl
    # second-order theory fails as (C2/C1) phi -> 1 (thick trailing edges at high Mach): the corrected
    # slope is floored at BUSEMANN_MIN_FACTOR of the linear one
    factor = np.maximum(1.0 - 2.0 * c2 * tau_n / c1, BUSEMANN_MIN_FACTOR)
    dcn = cl**2 * 4.0 * c1 * factor * np.asarray(delta, dtype=float)
    return dcn, clamped


# ---------------------------------------------------------------------------------- Newtonian theory

def deflected_normal_sine(alpha: np.ndarray, delta: np.ndarray, hinge_sweep: float) -> np.ndarray:
    """sin of the free stream's inclination to the deflected flap surface.

    The flap's lower-surface normal, rotated by d about a hinge swept by Lambda_h, is
    (sin d cos Lambda_h, sin d sin Lambda_h, cos d) in body axes (x forward, z down); the free stream
    direction is (-cos a, 0, -sin a), so the inclination sine is sin a cos d + cos a sin d cos Lambda_h
    (= sin(a + d) for an unswept hinge).  Positive: the lower surface faces the flow.
    """
    return np.sin(alpha) * np.cos(delta) + np.cos(alpha) * np.sin(delta) * math.cos(hinge_sweep)


def visible_fraction(alpha: np.ndarray, delta: np.ndarray, panel: FlapPanel) -> tuple[np.ndarray, np.ndarray]:
    """Fraction of the flap's windward surface that free-stream rays reach past the wing ahead of it,
    and the chordwise position (from the hinge, fraction of the flap chord) of the visible part's centre.

    When the flow reaches the flap from the side opposite the wing's windward side (e.g. a > 0 and the
    flap deflected up beyond -a), the rays to the flap's upper surface must pass over the wing ahead of
    the hinge.  In the flap's section (streamwise deflection d_s, tan d_s = tan d cos Lambda_h) a point at
    distance s behind the hinge is visible if s (|sin d_s| - cos d_s |tan a|) > L |tan a|, L the chord
    ahead of the hinge (Newtonian rays are straight lines).  Elsewhere the whole windward surface is
    visible.  The result is continuous in a and d (it is 1 at a = 0).
    """
    a = np.asarray(alpha, dtype=float)
    d = np.asarray(delta, dtype=float)
    a, d = np.broadcast_arrays(a, d)
    sa, ca = np.sin(a), np.cos(a)
    return _visible_fraction(deflected_normal_sine(a, d, panel.hinge_sweep), sa, ca, a, d, panel)


def _visible_fraction(s_f, sa, ca, a, d, panel: FlapPanel) -> tuple[np.ndarray, np.ndarray]:
    """``visible_fraction`` from the precomputed inclination sine ``s_f`` and sin/cos of alpha; the
    shadow geometry is evaluated only at the points the flow reaches from the opposite side."""
    opposite = (s_f * sa < 0.0) & (ca > 0.0)
    frac = np.ones(np.shape(s_f))
    centre = np.full(np.shape(s_f), 0.5)
    if np.any(opposite):
        i = np.flatnonzero(opposite)
        d_s = np.arctan(np.tan(d[i]) * math.cos(panel.hinge_sweep))
        ta = np.abs(np.tan(np.clip(a[i], -1.4, 1.4)))
        lever = np.abs(np.sin(d_s)) - np.cos(d_s) * ta
        with np.errstate(divide="ignore", invalid="ignore"):
            s_min = np.where(lever > 1e-12, panel.ahead_of_hinge * ta / np.where(lever > 1e-12, lever, 1.0), np.inf)
        s_min_frac = np.clip(s_min / panel.chord, 0.0, 1.0)
        frac[i] = 1.0 - s_min_frac
        centre[i] = 0.5 * (s_min_frac + 1.0)
    return frac, centre


def newtonian_flap_increment(cp_max: np.ndarray, alpha: np.ndarray, delta: np.ndarray, panel: FlapPanel,
                             x_ref: float, cp_max_undeflected: np.ndarray | None = None
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newtonian increment of a deflected flap pair over the undeflected one, on the flap area.

    Force per unit flap area of the deflected panel: Cp_max s|s| f_vis along the panel normal
    (s = ``deflected_normal_sine``, f_vis = ``visible_fraction``; lee side Cp = 0), i.e.
    CN = Cp_max s|s| f_vis cos d, CA = Cp_max s|s| f_vis sin d cos Lambda_h (side forces cancel between
    the two sides).  The undeflected panel (d = 0, part of the wing) carries Cp_max sin a |sin a|.
    ``cp_max_undeflected`` (default ``cp_max``) is the coefficient of the undeflected panel, for callers
    whose plate coefficient depends on the panel's inclination (the high-alpha method).
    Returns (dCN, dCA, dM) where dM is the pitching-moment increment about x_ref in units of
    (coefficient on flap area) x metres (divide by l_ref and scale by S_f/S_ref).
    """
    a = np.asarray(alpha, dtype=float)
    d = np.asarray(delta, dtype=float)
    a, d = np.broadcast_arrays(a, d)
    t = PanelTrig.of(a, d, panel)
    return newtonian_flap_increment_trig(cp_max, t, panel, x_ref, cp_max_undeflected)


@dataclass(frozen=True)
class PanelTrig:
    """sin/cos of alpha and of a flap's deflection, and the inclination sine ``deflected_normal_sine``,
    computed once per group and shared by the plate coefficient and ``newtonian_flap_increment_trig``."""

    a: np.ndarray
    d: np.ndarray
    sa: np.ndarray
    ca: np.ndarray
    sd: np.ndarray
    cd: np.ndarray
    s: np.ndarray  # sin of the free stream's inclination to the deflected panel

    @classmethod
    def of(cls, a: np.ndarray, d: np.ndarray, panel: FlapPanel, sa: np.ndarray | None = None,
           ca: np.ndarray | None = None) -> "PanelTrig":
        sa = np.sin(a) if sa is None else sa
        ca = np.cos(a) if ca is None else ca
        sd, cd = np.sin(d), np.cos(d)
        # = deflected_normal_sine(a, d, panel.hinge_sweep), same operations in the same order
        s = sa * cd + ca * sd * math.cos(panel.hinge_sweep)
        return cls(a=a, d=d, sa=sa, ca=ca, sd=sd, cd=cd, s=s)


def newtonian_flap_increment_trig(cp_max: np.ndarray, t: PanelTrig, panel: FlapPanel, x_ref: float,
                                  cp_max_undeflected: np.ndarray | None = None
                                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``newtonian_flap_increment`` from precomputed trigonometry (``PanelTrig``); same result."""
    s = t.s
    frac, centre = _visible_fraction(s, t.sa, t.ca, t.a, t.d, panel)
    f = cp_max * s * np.abs(s) * frac
    cn = f * t.cd
    ca = f * t.sd * math.cos(panel.hinge_sweep)
    # point of action: centre of the visible part of the deflected panel (x aft, z down from the hinge)
    arm = centre * panel.chord
    x_c = panel.x_hinge + arm * t.cd
    z_c = arm * t.sd
    f0 = (cp_max if cp_max_undeflected is None else cp_max_undeflected) * t.sa * np.abs(t.sa)
    d_cn = cn - f0
    # M = N (x_ref - x) - z A  (nose-up positive; N up, A aft, z down)
    d_m = cn * (x_ref - x_c) - z_c * ca - f0 * (x_ref - panel.x_centroid)
    return d_cn, ca, d_m


# ----------------------------------------------------------------------------------- assembling groups

@dataclass
class GroupResult:
    """One flap group's increment (on S_ref, about x_ref) and its small-deflection derivatives."""

    CN: np.ndarray
    CA: np.ndarray
    Cm: np.ndarray
    CN_delta: np.ndarray  # d(dCN)/d(delta) at delta = 0, per rad on S_ref
    CA_delta: np.ndarray
    Cm_delta: np.ndarray
    x_cp: float | np.ndarray  # where the small-deflection increment acts, m from the nose


def sum_groups(flow, results: dict[str, GroupResult], notes: list[str] | None = None, runs=None):
    """Sum the groups' increments into one Contribution with outputs CL_delta_<g>, Cm_delta_<g>
    (per rad on S_ref at small deflection, wind-axis lift: CL_delta = CN_delta cos a - CA_delta sin a),
    the body-axis CN_delta_<g> and its point of action x_cp_flap_<g> (m from the nose; read by the
    high-alpha method) and the increment of each group, dCL_<g>, dCm_<g>.

    ``runs`` (an ``aerokit_plugins.flap.runs.RunIndex`` of the flow): the groups' small-deflection
    derivatives are given one value per run (they do not depend on the deflection) and are expanded here."""
    from aerokit.method import Contribution

    n = flow.size
    a = flow.alpha
    if runs is not None and runs.compressed:
        a_r = runs.take(a)
        ca_r, sa_r = np.cos(a_r), np.sin(a_r)
        expand = runs.expand
        ca, sa = expand(ca_r), expand(sa_r)
    else:
        ca, sa = np.cos(a), np.sin(a)
        ca_r, sa_r = ca, sa

        def expand(v):
            return v
    cn, cax, cm = np.zeros(n), np.zeros(n), np.zeros(n)
    outputs: dict[str, np.ndarray] = {}
    for g, r in results.items():
        cn += r.CN
        cax += r.CA
        cm += r.Cm
        m = np.shape(ca_r)
        outputs[f"CL_delta_{g}"] = expand(r.CN_delta * ca_r - r.CA_delta * sa_r)
        outputs[f"Cm_delta_{g}"] = expand(np.broadcast_to(r.Cm_delta, m).astype(float))
        outputs[f"CN_delta_{g}"] = expand(np.broadcast_to(r.CN_delta, m).astype(float))
        outputs[f"x_cp_flap_{g}"] = np.full(n, float(r.x_cp)) if np.ndim(r.x_cp) == 0 else np.broadcast_to(
            np.asarray(r.x_cp, dtype=float), (n,)).copy()
        outputs[f"dCL_{g}"] = r.CN * ca - r.CA * sa
        outputs[f"dCm_{g}"] = r.Cm
    return Contribution.from_body_axes(flow, cn, cax, cm, drag_parts={"flap": cn * sa + cax * ca},
                                       outputs=outputs, notes=list(notes or []))

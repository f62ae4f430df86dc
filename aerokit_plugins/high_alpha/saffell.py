"""Whole-vehicle coefficients to |alpha| = 180 deg: Saffell, Howard & Brooks (1971) in body axes."""

from __future__ import annotations

import numpy as np

from aerokit.blending import ramp
from aerokit.cache import memoize
from aerokit.method import Accuracy, Component, ComponentMethod, Contribution, Regime, Validity, read_output
from aerokit_plugins.body.crossflow import cross_flow_drag_coefficient
from aerokit_plugins.flap.panels import PanelTrig, flap_panels, newtonian_flap_increment_trig
from aerokit_plugins.flap.runs import RunIndex
from aerokit_plugins.high_alpha.flat_plate import (
    flat_face_drag,
    plate_normal_force,
    smooth_abs_cos,
    smooth_positive_cos,
    smooth_sign_cos,
)
from aerokit_plugins.wing_body.interference import chart_clamped

CHART_ETA = "datcom-4.2.1.2-35a"
#: Cross-flow Mach numbers over which Allen & Perkins' finite-length factor eta (a subsonic cross-flow
#: effect: the flow escapes round the body's ends) is faded to 1.  With supersonic cross-flow the ends
#: cannot relieve the pressure upstream, and Newtonian impact (the hypersonic limit) has no end effect.
#: Our assumption (the thesis and DATCOM apply eta at all Mach numbers).
ETA_FADE_MACH = (1.0, 3.0)


def finite_length_factor(fineness_ratio: float, mach_cross: np.ndarray) -> np.ndarray:
    """Allen & Perkins' eta of a cylinder of this l/d (DATCOM Fig. 4.2.1.2-35a, clamped to the chart as
    Digital DATCOM does), faded to 1 over ETA_FADE_MACH of cross-flow Mach number."""
    eta0 = _finite_cylinder_eta(float(fineness_ratio))
    return eta0 + (1.0 - eta0) * ramp(mach_cross, *ETA_FADE_MACH)


@memoize(maxsize=256)
def _finite_cylinder_eta(fineness_ratio: float) -> float:
    """eta0 of ``finite_length_factor`` (DATCOM Fig. 4.2.1.2-35a, clamped), once per body."""
    return float(chart_clamped(CHART_ETA, fineness_ratio))


def stall_fade(alpha: np.ndarray) -> np.ndarray:
    """cos^2 a: the factor on Saffell's potential (attached-flow) wing and flap terms -- our choice, not
    Saffell's.

    Saffell's (K_W(B) + K_B(W)) CL_alpha sin a cos a was made for missile fins of small lift slope; on a
    low-aspect-ratio wing its sum with the cross-flow plate reaches about twice the broadside plate
    value at 45-60 deg (2.2 on the exposed area of the Shuttle-like wing at 60 deg, subsonic), whereas a
    separated low-aspect-ratio plate stays near its broadside value (about 1.2) from stall to 90 deg.
    With the fade the small-alpha slope is unchanged and the wing gives 1.3-1.4 there; at Mach 2 and
    40 deg it gives about 1.6, close to shock-expansion theory for a flat plate (lower surface near
    stagnation, upper near vacuum).
    """
    return np.cos(alpha) ** 2


def body_potential_factors(alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g, sym, odd): the body's potential normal force is CN_alpha g sym, its moment arm carries odd/sym.

    Saffell's (CN_alpha / 2) sin 2a cos(a/2) = CN_alpha [sin a cos(a/2)] cos a has the sign of cos a: past
    90 deg it pushes against the cross flow, and its drag CN sin a is negative -- on a stubby body it
    outweighs the cross-flow and axial drag (CD = -0.15 at Mach 2, 127 deg on a cone of l/d 0.6,
    tests/test_high_alpha.py).  A passive body in steady flow cannot have negative drag, and the
    potential (attached-flow) lift of whichever end leads is a lift with its induced drag, as in forward
    flow.  So the term is taken fore-aft symmetric, as the wing's: cos a -> |cos a| (smoothed at 90 deg,
    ``smooth_abs_cos``), keeping Saffell's cos(a/2), which removes it at 180 deg (a flat base leading has
    little potential lift).  Forward flow is unchanged (where |cos a| >= 0.5 within 0.4 %); its drag
    CN_alpha sin^2 a cos(a/2) |cos a| is >= 0 at every angle.  Our choice, not Saffell's.
    """
    g = np.sin(alpha) * np.cos(0.5 * alpha)
    return g, smooth_abs_cos(alpha), smooth_sign_cos(alpha)


@memoize(maxsize=256)
def _exposed_centroid(w) -> float:
    """x of the exposed panels' area centroid (trapezoid from the body side to the tip), m."""
    y0, y1 = w.body_diameter / 2.0, w.semi_span
    y = np.linspace(y0, y1, 201)
    c = w.chord_at(y)
    xm = w.x_le_at(y) + 0.5 * c
    return float(np.trapezoid(c * xm, y) / np.trapezoid(c, y))


class SaffellHighAlpha(ComponentMethod):
    """High angle of attack, whole vehicle, all Mach numbers and |alpha| to 180 deg: Saffell, Howard &
    Brooks (1971, DTNSRDC, "Method for predicting the static aerodynamic characteristics of typical
    missile configurations for angles of attack to 180 degrees"; thesis Sec. 4.5), in body axes.

    Body:   CN = CN_alpha_body sin a |cos a| cos(a/2) + eta C_Dc(M sin a) (S_p/S_ref) sin a |sin a|
            (Saffell's (CN_alpha_body / 2) sin 2a cos(a/2) made fore-aft symmetric so that its drag is never
            negative, ``body_potential_factors``; C_Dc of Fig. 4.2.1.2-35b interpolated C1, as the body's)
            CA = CA0 cos a |cos a|, CA0 = CD0_body (nose first) or the base-first drag (reversed flow)
    (the thesis's "C_L_B, C_D_B" are these normal/axial forces rotated, errata item 13).
    Wing (exposed panels): potential (K_W(B) + K_B(W)) CL_alpha_wing sin a |cos a| cos^2 a (Saffell's
    term with our cos^2 a stall fade, see ``stall_fade``) plus the flat plate in
    cross-flow C_N,fp(A_e, M sin a) (S_e/S_ref) sin a |sin a|; its CD0_wing as axial force.  Flaps: each
    deflected panel as a flat plate (same C_N,fp, straight-ray shadowing) plus Saffell's potential term
    CN_delta sin(delta) (positive part of cos a) cos^2 a.  Extra parts (``Vehicle.surfaces``), drag only as at
    every angle: every part's zero-lift drag CD0_surfaces as axial force, and a body flap's cross-flow drag
    as a flat plate's (``surfaces_crossflow_drag``) -- without them the parts' drag would vanish beyond the
    alpha band.  Moments about x_ref from each term's centre of
    pressure: x_cp_body, the body planform centroid, x_ac_wing, x_ac_BW, the exposed-panel centroid, the
    flap points.  Reversed flow (tail first): the body's cos(a/2) factor removes the potential term at
    180 deg, the body's potential term and the wing are taken fore-aft symmetric (its potential term even about 90 deg, acting at the
    mirror image of its centre about the panel centroid -- the body's about its planform centroid), the axial force is the base-first drag.  At
    hypersonic speed (the vehicle's supersonic-hypersonic Mach band) the potential wing and flap terms
    fade out and the plates tend to the modified Newtonian plate Cp_max sin^2 a.
    Reads CN_alpha_body, x_cp_body, CD0_body, CDf_body, CL_alpha_wing, x_ac_wing, CD0_wing, K_WB, K_BW,
    x_ac_BW, CN_delta_<g>, x_cp_flap_<g> from upstream.  Validity: Saffell's method to 90 deg; extended
    to 180 deg as described; every Mach number (no Mach clamp: the Mach dependence is in C_Dc(M sin a),
    Cp_max(M) and the upstream slopes).
    """

    name = "saffell"
    component = Component.HIGH_ALPHA
    regime = (Regime.SUBSONIC, Regime.TRANSONIC, Regime.SUPERSONIC, Regime.HYPERSONIC)
    source = ("Saffell, Howard & Brooks 1971 (DTNSRDC), thesis 4.5; Allen & Perkins NACA TR 1048; "
              "DATCOM Figs. 4.2.1.2-35a/b; Hoerner 1965 flat plates; modified Newtonian limit")
    validity = Validity(mach=(0.0, float("inf")), alpha_deg=(0.0, 180.0),
                        notes="Saffell to 90 deg; reversed-flow extension to 180 deg")
    version = "3"
    accuracy = Accuracy(
        CN=0.20, CA=0.25, Cm=0.30, cp=0.05,
        basis="estimate: Saffell, Howard & Brooks compare their method with missile data to 180 deg at "
        "about this level; our wing stall fade and reversed-flow extension are judgement")

    def evaluate(self, vehicle, flow, upstream) -> Contribution:
        n = flow.size
        who = f"high_alpha '{self.name}'"
        a = flow.alpha
        M = flow.mach
        s_ref, xr, lr = vehicle.reference.S_ref, vehicle.x_ref, vehicle.reference.l_ref
        w = vehicle.geometry.wing
        ups = {name: read_output(upstream, comp, name, n, who) for comp, name in _UPSTREAM_BODY}
        body_out = upstream[Component.BODY].outputs if Component.BODY in upstream else {}
        # the first moment blends linearly across regime bands (x_cp does not); older body methods may
        # give only CN_alpha and x_cp, whose product is then the best available
        ups["CN_alpha_x_cp_body"] = (np.broadcast_to(np.asarray(body_out["CN_alpha_x_cp_body"], dtype=float), (n,))
                                     if "CN_alpha_x_cp_body" in body_out else ups["CN_alpha_body"] * ups["x_cp_body"])
        if w is not None:
            ups.update({name: read_output(upstream, comp, name, n, who) for comp, name in _UPSTREAM_WING})
        surf_out = upstream[Component.SURFACES].outputs if Component.SURFACES in upstream else {}
        if vehicle.surfaces and "CD0_surfaces" in surf_out:  # the built-in surfaces methods give it
            ups["CD0_surfaces"] = read_output(upstream, Component.SURFACES, "CD0_surfaces", n, who)
        # everything but the flap terms depends on (Mach, alpha) and upstream outputs only: evaluated once
        # per run of repeated points (the deflections of a table), see aerokit_plugins.flap.runs
        runs = RunIndex(M, a, *ups.values())
        base = _deflection_free(vehicle, runs.take(M), runs.take(a), {k: runs.take(v) for k, v in ups.items()})
        if runs.compressed:  # back to every point, all arrays in one gather
            keys = [k for k in base if k != "parts"] + [("parts", k) for k in base["parts"]]
            rows = runs.expand_rows(np.stack([base[k] if isinstance(k, str) else base["parts"][k[1]] for k in keys]))
            base = {k: rows[i] for i, k in enumerate(keys) if isinstance(k, str)} | {
                "parts": {k[1]: rows[i] for i, k in enumerate(keys) if not isinstance(k, str)}}
        sa, ca = base["sa"], base["ca"]
        cn, cax, cm = base["cn"], base["ca_axial"], base["cm"]
        parts = dict(base["parts"])

        # ---- flaps: deflected plates (straight-ray shadowing) + Saffell's potential flap term
        if w is not None:
            cn_f, ca_f = np.zeros(n), np.zeros(n)
            if vehicle.flaps:
                c_fp, fwd, potential = base["c_fp"], base["fwd"], base["potential"]
                cm = cm.copy()
                for p in flap_panels(vehicle):
                    d = flow.delta_of(p.name)
                    k = p.area / s_ref
                    if Component.FLAP in upstream:
                        cn_d = read_output(upstream, Component.FLAP, f"CN_delta_{p.name}", n, who)
                        x_f = read_output(upstream, Component.FLAP, f"x_cp_flap_{p.name}", n, who)
                    if not np.any(d):
                        continue  # undeflected: the plate increment and the potential term are exactly 0
                    t = PanelTrig.of(a, d, p, sa=sa, ca=ca)
                    c_plate = plate_normal_force(w.exposed_aspect_ratio, M * np.abs(t.s))
                    d_cn, d_ca, d_m = newtonian_flap_increment_trig(c_plate, t, p, xr, cp_max_undeflected=c_fp)
                    cn_f += d_cn * k
                    ca_f += d_ca * k
                    cm += d_m * k / lr
                    if Component.FLAP in upstream:
                        pot = cn_d * t.sd * fwd * potential
                        cn_f += pot
                        cm += pot * (xr - x_f) / lr
            cn = cn + cn_f
            cax = cax + ca_f
            parts["flaps"] = cn_f * sa
            parts["flaps_axial"] = ca_f * ca
        order = [*_CN_PARTS[: 2 if w is None else 4], *(("flaps",) if w is not None else ()),
                 *_CA_PARTS[: 1 if w is None else 2], *(("flaps_axial",) if w is not None else ()),
                 *(_SURFACE_PARTS if vehicle.surfaces else ())]
        return Contribution.from_body_axes(
            flow, cn, cax, cm, drag_parts={k: parts[k] for k in order},
            outputs={"CN_crossflow_body": base["cn_visc_b"], "eta_crossflow": base["eta"], "C_Dc": base["cdc"]})


#: upstream outputs of the body and wing terms (deflection-free), in reading order
_UPSTREAM_BODY = ((Component.BODY, "CN_alpha_body"), (Component.BODY, "x_cp_body"), (Component.BODY, "CD0_body"),
                  (Component.FRICTION, "CDf_body"))
_UPSTREAM_WING = ((Component.WING, "CL_alpha_wing"), (Component.WING, "x_ac_wing"), (Component.WING, "CD0_wing"),
                  (Component.WING_BODY, "K_WB"), (Component.WING_BODY, "K_BW"), (Component.WING_BODY, "x_ac_BW"))
_CN_PARTS = ("body_potential", "body_crossflow", "wing_potential", "wing_crossflow")
_CA_PARTS = ("body_axial", "wing_axial")
_SURFACE_PARTS = ("surfaces_crossflow", "surfaces_axial")


def surfaces_crossflow_drag(vehicle, mc: np.ndarray, sa: np.ndarray) -> np.ndarray:
    """Drag of the extra parts in cross flow, on S_ref: a body flap is a flat plate of aspect ratio
    span/chord (``plate_normal_force``) whose normal force C_N,fp (S/S_ref) sin^2 a gives the drag
    C_N,fp (S/S_ref) |sin a|^3 (no shadowing by the body); fins lie in the plane of symmetry, edge-on to a
    pitch-plane cross flow; pods (no station in the model, on a real vehicle mostly in the body's lee)
    give their zero-lift drag only.  Drag only, as the parts are at every angle (``Vehicle.surfaces``):
    a body flap's lift and moment are a control surface's, which a fixed part is not."""
    s_ref = vehicle.reference.S_ref
    d = np.zeros_like(mc)
    for part in vehicle.surfaces:
        if part.kind == "body_flap":
            d += plate_normal_force(part.span / part.chord, mc) * part.span * part.chord / s_ref
    return d * np.abs(sa) ** 3


def _deflection_free(vehicle, M: np.ndarray, a: np.ndarray, ups: dict[str, np.ndarray]) -> dict:
    """The body and wing terms of ``SaffellHighAlpha`` (everything that does not depend on the
    deflections) on points (M, a) with the upstream outputs ``ups``: normal/axial sums without the flaps,
    the moment, the drag parts, the outputs, and what the flap terms reuse."""
    n = a.shape[0]
    sa, ca = np.sin(a), np.cos(a)
    s2 = sa * np.abs(sa)  # sin a |sin a|: cross-flow (odd)
    c2 = ca * np.abs(ca)  # cos a |cos a|: axial (odd about 90 deg)
    s_ref, xr, lr = vehicle.reference.S_ref, vehicle.x_ref, vehicle.reference.l_ref
    bands = vehicle.aero.mach_bands
    potential = 1.0 - ramp(M, *bands.supersonic_hypersonic)  # fades the potential terms at hypersonic speed
    body = vehicle.geometry.body

    cn_parts: dict[str, np.ndarray] = {}
    ca_parts: dict[str, np.ndarray] = {}
    cm = np.zeros(n)

    # ---- body: potential + viscous cross-flow (Allen & Perkins; Saffell's cos(a/2) for reversed flow),
    # the potential term fore-aft symmetric (body_potential_factors)
    cn_alpha_b, cd0_b, cdf_b = ups["CN_alpha_body"], ups["CD0_body"], ups["CDf_body"]
    g_b, sym_b, odd_b = body_potential_factors(a)
    cn_pot_b = cn_alpha_b * g_b * sym_b
    mc = M * np.abs(sa)
    eta = finite_length_factor(body.fineness_ratio, mc)
    cdc = cross_flow_drag_coefficient(mc)
    cn_visc_b = eta * cdc * body.planform_area / s_ref * s2
    cn_parts["body_potential"] = cn_pot_b
    cn_parts["body_crossflow"] = cn_visc_b
    # moment of the potential term from the first moment CN_alpha * x_cp (blends linearly across the
    # regime bands; x_cp alone does not where one regime's slope is near zero); in reversed flow its
    # centre mirrors about the planform centroid x_p (the leading end carries it): arm sign(cos a)
    m1_b, x_p = ups["CN_alpha_x_cp_body"], body.planform_centroid
    cm += (g_b * (cn_alpha_b * sym_b * (xr - x_p) - (m1_b - cn_alpha_b * x_p) * odd_b)
           + cn_visc_b * (xr - x_p)) / lr
    ca0_rev = flat_face_drag(M) * body.base_area / s_ref + cdf_b  # base first: flat face + friction
    ca_parts["body_axial"] = np.where(ca >= 0.0, cd0_b, ca0_rev) * c2
    if vehicle.surfaces:  # extra parts: their zero-lift drag as axial force (as below the alpha band) and
        # their cross-flow drag as a force along the wind (surfaces_crossflow_drag): no lift, no moment
        d_s = surfaces_crossflow_drag(vehicle, mc, sa)
        cn_parts["surfaces_crossflow"] = d_s * sa
        ca_parts["surfaces_axial"] = ups.get("CD0_surfaces", np.zeros(n)) * c2 + d_s * ca

    # ---- wing (exposed panels)
    w = vehicle.geometry.wing
    out = {}
    if w is not None:
        cla_w, x_ac_w, cd0_w = ups["CL_alpha_wing"], ups["x_ac_wing"], ups["CD0_wing"]
        k_wb, k_bw, x_bw = ups["K_WB"], ups["K_BW"], ups["x_ac_BW"]
        x_c = _exposed_centroid(w)
        # potential term: Saffell's sin a cos a, faded beyond stall (stall_fade), fore-aft
        # symmetric (|cos a|, smoothed at 90 deg); its centre mirrors about the panel centroid in
        # reversed flow, so the moment arm carries sign(cos a)
        fade = stall_fade(a)
        sym, odd = fade * smooth_abs_cos(a), fade * smooth_sign_cos(a)
        g_wb, g_bw = k_wb * cla_w * potential * sa, k_bw * cla_w * potential * sa
        cn_pot_w = (g_wb + g_bw) * sym
        cm += ((g_wb + g_bw) * sym * (xr - x_c) - (g_wb * (x_ac_w - x_c) + g_bw * (x_bw - x_c)) * odd) / lr
        c_fp = plate_normal_force(w.exposed_aspect_ratio, mc)
        cn_visc_w = c_fp * w.exposed_area / s_ref * s2
        cm += cn_visc_w * (xr - x_c) / lr
        cn_parts["wing_potential"] = cn_pot_w
        cn_parts["wing_crossflow"] = cn_visc_w
        ca_parts["wing_axial"] = cd0_w * c2
        if vehicle.flaps:
            # forward flow only, with the wing's stall fade (the flaps' potential term)
            out.update(c_fp=c_fp, fwd=smooth_positive_cos(a) * fade, potential=potential)

    parts = {f"{k}": v * sa for k, v in cn_parts.items()}
    parts.update({f"{k}": v * ca for k, v in ca_parts.items()})
    out.update(sa=sa, ca=ca, cn=sum(cn_parts.values()), ca_axial=sum(ca_parts.values()), cm=cm, parts=parts,
               cn_visc_b=cn_visc_b, eta=eta, cdc=cdc)
    return out


METHODS = [SaffellHighAlpha()]

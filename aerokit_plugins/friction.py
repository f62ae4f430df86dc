"""Skin friction of the body and of the exposed wing panels, every Mach regime (thesis sec. 4.1).

The flat-plate correlations and Prandtl's composite transition rule are ``aerokit_plugins.physics.friction``.

Body: length = body length, wetted area = lateral surface of the actual profile, S_x from the profile.
Wing: the exposed panels, length = their mean aerodynamic chord, wetted area from the geometry (both
sides), S_x = S_wet min(x_cr / c_bar, 1) (a chordwise-uniform transition line).

Axial friction in body axes scales with the axial dynamic pressure q cos^2(alpha) (the cross-flow
principle of Allen & Perkins, NACA TR 1048: the axial flow sees only V cos alpha); the sign follows the
axial velocity, CA_f = C_Df cos(alpha) |cos(alpha)|, so that it vanishes broadside and opposes the motion
when flying backwards.  The outputs are the alpha -> 0 values.
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import memoize
from aerokit.method import Accuracy, Component, ComponentMethod, Contribution, Regime, Validity
from aerokit_plugins.physics.friction import composite_friction_area


def body_wetted_area_ahead(profile, x_cr: float) -> float:
    """Lateral area of the body of revolution between the nose tip and station x_cr (m^2)."""
    x, r = profile
    ds = np.hypot(np.diff(x), np.diff(r))
    cum = np.concatenate([[0.0], np.cumsum(math.pi * (r[1:] + r[:-1]) * ds)])
    return float(np.interp(x_cr, x, cum))


@memoize(maxsize=256)
def _body_wetted_area_ahead(body, x_cr: float) -> float:
    """``body_wetted_area_ahead`` of a ``BodyGeometry`` (frozen: compared field by field), once per body."""
    return body_wetted_area_ahead(body.profile, x_cr)


def exposed_mac(wing) -> float:
    """Mean aerodynamic chord of the exposed panels (trapezoid, DATCOM sec. 2.2.2)."""
    lam = wing.exposed_taper
    return 2.0 / 3.0 * wing.exposed_root_chord * (1.0 + lam + lam**2) / (1.0 + lam)


class FlatPlateFriction(ComponentMethod):
    """Flat-plate skin friction with transition: Blasius / Schoenherr, compressible (thesis 4.1).

    Sources: thesis sec. 4.1 (composite rule, compressibility factors, after Krasnov, Rocket
    Aerodynamics); Blasius and Schoenherr mean flat-plate laws (Schlichting, Boundary-Layer Theory;
    Schoenherr 1932); Frankl-Voishel turbulent compressibility (Frankl & Voishel 1943).
    Validity: smooth adiabatic wall, attached boundary layer, any
    Mach number up to about 10 (the adiabatic-wall assumption degrades for the cold walls of hypersonic
    flight; above M 10 the builder holds the M 10 value).
    """

    name = "blasius-schoenherr"
    component = Component.FRICTION
    regime = (Regime.SUBSONIC, Regime.TRANSONIC, Regime.SUPERSONIC, Regime.HYPERSONIC)
    source = ("thesis 4.1; Blasius 1.328/sqrt(Re); Schoenherr 1932; Chapman-Rubesin laminar and "
              "Frankl-Voishel turbulent adiabatic-wall compressibility; Prandtl composite transition")
    validity = Validity(mach=(0.0, 10.0), alpha_deg=(0.0, 90.0),
                        notes="adiabatic smooth wall; axial friction ~ cos(a)|cos(a)|")
    version = "1"
    accuracy = Accuracy(
        CA=0.10, basis="estimate: the laminar and turbulent flat-plate laws fit smooth-plate data to a few per "
        "cent; transition position and roughness, not modelled, dominate (+-10 %)")
    uses_deflection = False  # never reads flow.delta: evaluated once per (Mach, alpha)

    def evaluate(self, vehicle, flow, upstream):
        cond = flow.condition
        s_ref = vehicle.reference.S_ref
        body = vehicle.geometry.body
        area_body = composite_friction_area(
            flow.mach, cond.reynolds_per_meter, cond.critical_reynolds, body.length, body.wetted_area,
            lambda x: _body_wetted_area_ahead(body, x))
        cdf_body = area_body / s_ref
        cf_body = area_body / body.wetted_area
        wing = vehicle.geometry.wing
        if wing is not None and wing.exposed_area > 0:
            mac = exposed_mac(wing)
            s_wet = wing.wetted_area
            area_wing = composite_friction_area(
                flow.mach, cond.reynolds_per_meter, cond.critical_reynolds, mac, s_wet,
                lambda x: s_wet * min(x / mac, 1.0))
            cdf_wing = area_wing / s_ref
            cf_wing = area_wing / s_wet
        else:
            cdf_wing = np.zeros(flow.size)
            cf_wing = np.zeros(flow.size)
        cdf = cdf_body + cdf_wing
        ca = np.cos(flow.alpha)
        axial_scale = ca * np.abs(ca)
        CA = cdf * axial_scale
        return Contribution.from_body_axes(
            flow, 0.0, CA, 0.0,
            drag_parts={"friction": CA * ca},
            outputs={"Cf_body": cf_body, "CDf_body": cdf_body, "Cf_wing": cf_wing, "CDf_wing": cdf_wing},
        )


METHODS = [FlatPlateFriction()]

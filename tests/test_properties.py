"""Property-based tests of the full build-up over random VALID vehicles and random points (issue 4).

Each property runs with the CI profile's 200 examples (tests/conftest.py).  Failures hypothesis found
and shrank are kept as explicit regression examples (``@example``) next to the property.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

import aerokit
from aerokit.blending import regime_cores
from aerokit.vehicle import MachBands
from aerokit_plugins.flap.panels import flap_panels
from strategies import valid_vehicles

BANDS = MachBands()
#: every Mach band edge of the default bands, where regimes hand over
MACH_EDGES = sorted({e for pair in (BANDS.subsonic_transonic, BANDS.transonic_supersonic, BANDS.supersonic_hypersonic) for e in pair})
ALPHA_EDGES_DEG = (15.0, 35.0)
COEFFS = ("CL", "CD", "Cm")

#: symmetric about the x-y plane at zero deflection: no wing incidence
symmetric_vehicles = valid_vehicles(wing=None, incidence=False)
flapped_vehicles = valid_vehicles(min_flaps=1)
machs = st.floats(0.0, 10.0, allow_nan=False)
alphas = st.floats(-90.0, 90.0, allow_nan=False)


def evaluate(vehicle, mach, alpha_deg, delta_deg=0.0):
    return aerokit.coefficients(vehicle, np.asarray(mach, float), np.asarray(alpha_deg, float), delta_deg)


def scale_of(vehicle, coeff: str = "CL") -> float:
    """Upper bound on |coefficient|: three times the largest projected area over S_ref (Newtonian
    impact pressure is at most ~2 dynamic pressures on a projected area); for Cm times the longest
    moment arm (body length) over l_ref."""
    g = vehicle.geometry
    area = g.body.planform_area + g.body.max_frontal_area + (g.wing.area if g.wing else 0.0)
    bound = 3.0 * area / vehicle.reference.S_ref
    if coeff == "Cm":
        bound *= max(g.body.length, vehicle.reference.l_ref) / vehicle.reference.l_ref
    return bound


def noise_floor(value: float) -> float:
    """Differences below this are round-off of the methods' iterative solutions, not jumps."""
    return 1e-6 * max(1.0, abs(value))


@given(symmetric_vehicles, st.sampled_from(MACH_EDGES), st.floats(-0.02, 0.02), alphas)
def test_continuity_across_mach_band_edges(vehicle, edge, offset, alpha):
    """Halving the step near any band edge halves the difference: no jumps (C0 at least)."""
    m = max(edge + offset, 0.0)
    h = 1e-3
    c0, c1, c2 = (evaluate(vehicle, m + d, alpha) for d in (0.0, h, h / 2))
    for k in COEFFS:
        d1 = abs(float(getattr(c1, k) - getattr(c0, k)))
        d2 = abs(float(getattr(c2, k) - getattr(c0, k)))
        tol = noise_floor(float(getattr(c0, k)))
        assert d2 <= 0.75 * d1 + tol, f"{k} jumps near Mach {m:.4f}: d(h)={d1:.3e}, d(h/2)={d2:.3e}"


@given(symmetric_vehicles, machs, st.sampled_from(ALPHA_EDGES_DEG), st.floats(-1.0, 1.0), st.sampled_from((-1.0, 1.0)))
def test_continuity_across_the_alpha_band(vehicle, mach, edge, offset, sign):
    a = sign * (edge + offset)
    h = 1e-2
    c0, c1, c2 = (evaluate(vehicle, mach, a + d) for d in (0.0, h, h / 2))
    for k in COEFFS:
        d1 = abs(float(getattr(c1, k) - getattr(c0, k)))
        d2 = abs(float(getattr(c2, k) - getattr(c0, k)))
        tol = noise_floor(float(getattr(c0, k)))
        assert d2 <= 0.75 * d1 + tol, f"{k} jumps near alpha {a:.3f} deg at Mach {mach:.3f}"


@given(symmetric_vehicles, machs, st.floats(0.0, 90.0))
def test_symmetry_in_alpha(vehicle, mach, alpha):
    """CL and Cm odd, CD even in alpha at zero deflection for a symmetric vehicle."""
    c = evaluate(vehicle, [mach, mach], [alpha, -alpha])
    assert math.isclose(c.CL[0], -c.CL[1], abs_tol=1e-9 * scale_of(vehicle))
    assert math.isclose(c.Cm[0], -c.Cm[1], abs_tol=1e-9 * scale_of(vehicle, "Cm"))
    assert math.isclose(c.CD[0], c.CD[1], abs_tol=1e-9 * scale_of(vehicle))


@given(valid_vehicles(wing=None), machs, st.floats(-180.0, 180.0))
def test_drag_positive_and_coefficients_bounded(vehicle, mach, alpha):
    lo, hi = vehicle.flap_range_deg()
    for delta in {lo, 0.0, hi}:
        c = evaluate(vehicle, mach, alpha, delta)
        assert c.CD > 0, f"CD = {float(c.CD):.4g} at M {mach:.3f}, alpha {alpha:.2f}, delta {delta:g}"
        for k in COEFFS:
            bound = scale_of(vehicle, k)
            assert abs(float(getattr(c, k))) < bound, f"|{k}| = {float(getattr(c, k)):.3g} exceeds {bound:.3g}"


@given(symmetric_vehicles, machs)
def test_lift_vanishes_at_zero_alpha_and_broadside(vehicle, mach):
    c = evaluate(vehicle, [mach] * 5, [0.0, 90.0, -90.0, 180.0, -180.0])
    s = scale_of(vehicle)
    np.testing.assert_allclose(c.CL, 0.0, atol=1e-9 * s)


@given(valid_vehicles(wing=None), st.sampled_from((0.0, 1.0, 0.9, 1.1, 1.3, 4.0, 6.0)), st.sampled_from((0.0, 90.0, -90.0, 180.0)))
def test_finite_values_and_derivatives_at_special_points(vehicle, mach, alpha):
    h = 1e-4
    c = evaluate(vehicle, [mach, mach + h, mach, mach], [alpha, alpha, alpha + h * 57.3, alpha - h * 57.3])
    for k in COEFFS:
        v = getattr(c, k)
        assert np.all(np.isfinite(v))
        dM = (v[1] - v[0]) / h
        da = (v[2] - v[3]) / (2 * h)
        assert math.isfinite(dM) and math.isfinite(da)
        assert abs(dM) < 1e3 * scale_of(vehicle, k) and abs(da) < 1e3 * scale_of(vehicle, k)


@given(flapped_vehicles, st.one_of(st.floats(0.05, 0.7), st.floats(1.4, 10.0)), st.floats(-5.0, 5.0))
def test_flap_effect_is_monotone_in_deflection_at_small_alpha(vehicle, mach, alpha):
    # A law only while no hinge is nearly streamwise: beyond |Lambda_hinge| ~ 72 deg the Newtonian flap
    # (Mach >= 4) turns about the flow and its lift falls at large deflection -- physics, pinned in
    # tests/test_flaps.py::test_newtonian_flap_lift_monotone_unless_the_hinge_is_nearly_streamwise
    # (the counterexample hypothesis found: a taper-0 delta, hinge swept 82.9 deg, Mach 6, alpha 5 deg).
    assume(all(abs(p.hinge_sweep) <= math.radians(70.0) for p in flap_panels(vehicle)))
    lo, hi = vehicle.flap_range_deg()
    deltas = np.linspace(lo, hi, 9)
    c = evaluate(vehicle, np.full(9, mach), np.full(9, alpha), deltas)
    assert np.all(np.diff(c.CL) > -1e-12), f"CL not increasing with deflection: {np.round(c.CL, 5)}"

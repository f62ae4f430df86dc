"""Property-based tests of the full build-up over random VALID vehicles and random points (issue 4).

Each property runs with the CI profile's 200 examples (tests/conftest.py).  Failures hypothesis found
and shrank are kept as explicit regression examples (``@example``) next to the property.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st

import aerokit
from aerokit import MethodRegistry
from aerokit.blending import regime_cores
from aerokit.vehicle import MachBands, vehicle_from_dict
from aerokit_plugins.flap.panels import flap_panels
from strategies import valid_vehicles
from test_high_alpha import STUBBY_CONE
from test_registry import Plugin
from toy_methods import ToyBodySub, ToyPlugin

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
    moment arm (the vehicle's length, nose tip to the aftmost point: the body base or a swept wing's tip
    trailing edge, which can lie far behind a short body) over l_ref."""
    g = vehicle.geometry
    area = g.body.planform_area + g.body.max_frontal_area + (g.wing.area if g.wing else 0.0)
    bound = 3.0 * area / vehicle.reference.S_ref
    if coeff == "Cm":
        bound *= max(vehicle_length(vehicle), vehicle.reference.l_ref) / vehicle.reference.l_ref
    return bound


def vehicle_length(vehicle) -> float:
    """Nose tip (or a forward-swept wing tip's leading edge) to the aftmost point of body and wing, m."""
    g = vehicle.geometry
    fore, aft = 0.0, g.body.length
    if g.wing:
        w, tip = g.wing, g.wing.semi_span
        fore = min(fore, float(w.x_le_at(tip)))
        aft = max(aft, w.x_le + float(w.chord_at(0.0)), float(w.x_le_at(tip) + w.chord_at(tip)))
    return aft - fore


def noise_floor(value: float) -> float:
    """Differences below this are round-off of the methods' iterative solutions, not jumps."""
    return 1e-10 * max(1.0, abs(value))


#: a step may be this many times its larger neighbour (a smooth function's neighbouring steps differ by
#: O(h) relative; a kink's step lies between its neighbours')
LOCAL_LIPSCHITZ_FACTOR = 3.0

#: the zoom: ZOOM_LEVELS grids of ZOOM_POINTS points, each over the previous grid's step that stands out
ZOOM_POINTS = 65
ZOOM_LEVELS = 3


def step_outliers(d: np.ndarray) -> np.ndarray:
    """How far each step difference d_i departs from the median of its two neighbours on each side: about
    h^3 d3C/dx3 where C is smooth (the middle two of four neighbours of a smooth trend average to d_i), J
    at a jump J, and unmoved by a jump next door (a median).  The two end steps on each side get 0: they
    pad the grid."""
    n = d.size
    r = np.zeros(n)
    neighbours = np.stack([d[j:n - 4 + j] for j in (0, 1, 3, 4)])
    r[2:-2] = d[2:-2] - np.median(neighbours, axis=0)
    return r


def zoom_on_jump(f, lo: float, hi: float, scales: dict[str, float]):
    """The step (x0, x1) of [lo, hi] most likely to hold a jump, with {coefficient: ((dC left, dC, dC right), C(x0))}
    (the step's difference and its neighbours').

    ``f(x)`` returns {coefficient: values} at the points x.  On a grid of ZOOM_POINTS points over the
    interval (two steps of padding on each side) the step whose difference departs most from its
    neighbours' (``step_outliers``, each coefficient over its ``scales``) is kept, and the grid is laid
    again over it and its two neighbours, ZOOM_LEVELS times: the step shrinks by 20 per level, to
    (hi - lo) / 60 / 20^2 (1.7e-6 Mach over 0.04, 8e-5 deg over 2 deg).  A jump J stays the outlier unless a kink (a slope jump
    dC') nearby is larger than J / h, so it ends in a step of difference J + C' h between two of C' h.  An
    extremum inside a step does nothing of the kind (the former halving test, d(h/2) <= 0.75 d(h),
    took one for a jump)."""
    a, b = lo, hi
    for _ in range(ZOOM_LEVELS):
        h = (b - a) / (ZOOM_POINTS - 5)
        x = np.linspace(a - 2.0 * h, b + 2.0 * h, ZOOM_POINTS)
        values = {k: np.asarray(v, dtype=float) for k, v in f(x).items()}
        outlier = np.zeros(ZOOM_POINTS - 1)
        for k, v in values.items():
            outlier = np.maximum(outlier, np.abs(step_outliers(np.diff(v))) / scales[k])
        i = int(np.argmax(outlier))
        a, b = x[i - 1], x[i + 2]
    return x[i], x[i + 1], {k: (np.diff(v)[i - 1:i + 2], v[i]) for k, v in values.items()}


def assert_no_jump(f, lo: float, hi: float, scales: dict[str, float], where: str) -> None:
    """No coefficient of ``f`` jumps in [lo, hi]: on the step ``zoom_on_jump`` ends in, |dC| is at most
    LOCAL_LIPSCHITZ_FACTOR times its neighbours' (a local Lipschitz bound) plus the noise floor.  A jump J
    is caught when J > 2 |C'| h + noise, h ~ 1.7e-6 (Mach) or 8e-5 deg: 3e-6 where dC/dM ~ 1."""
    x0, x1, ends = zoom_on_jump(f, lo, hi, scales)
    for k, ((left, d, right), c0) in ends.items():
        bound = LOCAL_LIPSCHITZ_FACTOR * max(abs(left), abs(right)) + noise_floor(c0)
        assert abs(d) <= bound, (f"{k} jumps by {d:.3e} between {x0:.10f} and {x1:.10f} {where} "
                                 f"(neighbouring steps {left:.2e}, {right:.2e})")


def scales(vehicle) -> dict[str, float]:
    return {k: scale_of(vehicle, k) for k in COEFFS}


def mach_function(vehicle, alpha, registry=None):
    def f(mach):
        c = aerokit.coefficients(vehicle, np.maximum(mach, 0.0), np.full(mach.shape, alpha), registry=registry)
        return {k: getattr(c, k) for k in COEFFS}
    return f


#: the vehicle hypothesis found with a smooth extremum of Cm at M 0.8826 inside the old test's step (alpha 43
#: deg), and a kink at M 0.8798 from the linear look-up of C_Dc(M sin a) (now interpolated C1)
EXTREMUM_CONE = {"name": "random", "description": "h", "body": {
    "nose_shape": "cone", "diameter": 1.0, "nose_length": 2.9375, "boattail_length": 2.0, "base_diameter": 0.328125,
    "cylinder_length": 8.5}, "mass": {"mass": 7.853981633974483, "structural_mass": 7.853981633974483,
    "propellant_mass": 0.0, "x_cg": 4.251708984375, "I_yy": 88.6353274000172},
    "reference": {"S_ref": 0.7853981633974483, "l_ref": 13.4375}, "landing": {"speed": 1.0}}


@given(symmetric_vehicles, st.sampled_from(MACH_EDGES), st.one_of(st.just(0.0), st.floats(-0.02, 0.02)), alphas)
@example(vehicle_from_dict(EXTREMUM_CONE), 0.9, -0.018, 43.0)
def test_continuity_across_mach_band_edges(vehicle, edge, offset, alpha):
    """No jump anywhere within 0.02 of a Mach band edge (C0), found by zooming on the largest outlier step."""
    m = edge + offset
    assert_no_jump(mach_function(vehicle, alpha), max(m - 0.02, 0.0), m + 0.02, scales(vehicle),
                   f"in Mach at alpha {alpha:.3f}")


@given(symmetric_vehicles, machs, st.sampled_from(ALPHA_EDGES_DEG), st.floats(-1.0, 1.0), st.sampled_from((-1.0, 1.0)))
def test_continuity_across_the_alpha_band(vehicle, mach, edge, offset, sign):
    a = sign * (edge + offset)

    def f(alpha):
        c = evaluate(vehicle, np.full(alpha.shape, mach), alpha)
        return {k: getattr(c, k) for k in COEFFS}

    assert_no_jump(f, a - 1.0, a + 1.0, scales(vehicle), f"in alpha (deg) at Mach {mach:.3f}")


@given(symmetric_vehicles, machs, st.floats(0.0, 90.0))
def test_symmetry_in_alpha(vehicle, mach, alpha):
    """CL and Cm odd, CD even in alpha at zero deflection for a symmetric vehicle."""
    c = evaluate(vehicle, [mach, mach], [alpha, -alpha])
    assert math.isclose(c.CL[0], -c.CL[1], abs_tol=1e-9 * scale_of(vehicle))
    assert math.isclose(c.Cm[0], -c.Cm[1], abs_tol=1e-9 * scale_of(vehicle, "Cm"))
    assert math.isclose(c.CD[0], c.CD[1], abs_tol=1e-9 * scale_of(vehicle))


#: hypothesis's vehicle (seed 7) whose 68-deg swept wing reaches 5.45 m behind its 0.5 m body: |Cm| 4.76 (9.6 at
#: M 2, alpha -140 deg) against a bound that took the body's length for the longest moment arm (4.55)
SWEPT_TIPS = {"name": "random", "description": "hypothesis-generated valid vehicle",
              "wing": {"span": 4.0, "root_chord": 0.5, "tip_chord": 0.5, "sweep_le_deg": 68.0, "thickness_ratio": 0.125,
                       "airfoil": "double_wedge", "incidence_deg": 0.0, "x_le": 0.0},
              "body": {"nose_shape": "cone", "diameter": 1.0, "nose_length": 0.5, "cylinder_length": 0.0},
              "mass": {"mass": 20.0, "structural_mass": 20.0, "propellant_mass": 0.0, "x_cg": 0.125, "I_yy": 0.3125},
              "reference": {"S_ref": 2.0, "l_ref": 0.5}, "landing": {"speed": 1.0}}


@given(valid_vehicles(wing=None), machs, st.floats(-180.0, 180.0))
@example(vehicle_from_dict(STUBBY_CONE), 2.0, 127.0)  # CD was -0.147: Saffell's potential term tail first
@example(vehicle_from_dict(SWEPT_TIPS), 2.0, -140.0)  # |Cm| 9.6: the wing tips are the longest moment arm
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


# ---- the continuity test, tested: it must catch a jump that is there


class JumpingBody(ToyBodySub):
    """The toy subsonic body with a deliberate jump of ``size`` in its axial force at Mach ``at``."""

    name = "jumping-body"
    priority = 10
    at, size = 0.8, 1e-3

    def evaluate(self, vehicle, flow, upstream):
        c = super().evaluate(vehicle, flow, upstream)
        c.CA = c.CA + self.size * (flow.mach_free >= self.at)
        return c


@given(st.floats(0.7, 0.85), st.sampled_from((1e-2, 1e-4, 1e-5)), st.floats(-0.019, 0.019))
def test_the_mach_continuity_check_catches_an_inserted_jump(at, size, offset):
    """A jump of 1e-5 anywhere within 0.02 of the point is found, and the same build without it passes."""
    jumping = type("Jump", (JumpingBody,), {"at": at, "size": size})()
    vehicle = vehicle_from_dict(EXTREMUM_CONE)
    m = at + offset
    clean = MethodRegistry.build(plugins=[ToyPlugin()], entry_points=False)
    assert_no_jump(mach_function(vehicle, 5.0, clean), m - 0.02, m + 0.02, scales(vehicle), "(toy methods)")
    broken = MethodRegistry.build(plugins=[ToyPlugin(), Plugin(jumping)], entry_points=False)
    with pytest.raises(AssertionError, match=r"(CL|CD) jumps by"):
        assert_no_jump(mach_function(vehicle, 5.0, broken), m - 0.02, m + 0.02, scales(vehicle), "(toy methods)")


def test_the_continuity_check_passes_a_smooth_extremum_and_fails_a_step():
    """Cm of EXTREMUM_CONE has a smooth maximum in Mach near 0.885 at alpha 43 deg (which the former
    halving test took for a jump); a step of 1e-6 added to it there by hand is caught."""
    vehicle = vehicle_from_dict(EXTREMUM_CONE)
    f = mach_function(vehicle, 43.0)
    grid = np.linspace(0.87, 0.90, 61)
    cm = f(grid)["Cm"]
    top = int(np.argmax(cm))
    assert 0 < top < grid.size - 1  # an interior maximum: the extremum is there
    lo, hi = grid[top] - 0.004, grid[top] + 0.004
    assert_no_jump(f, lo, hi, scales(vehicle), "at the Cm extremum")

    def stepped(mach):
        out = f(mach)
        return {**out, "Cm": out["Cm"] + 1e-6 * (mach >= grid[top] + 1.234e-4)}

    with pytest.raises(AssertionError, match=r"Cm jumps by 1\.0"):
        assert_no_jump(stepped, lo, hi, scales(vehicle), "with a step added")

"""Planet and atmosphere: analytic limits, the US 1976 reference table, smoothness."""

import csv
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from envelope.atmosphere import (
    IsothermalExponential,
    USStandard1976,
    get_atmosphere,
    us1976_layer_table,
    US76_LAYERS,
    US76_R0,
)
from envelope.planet import EARTH, MU_EARTH, Planet

REFERENCE_CSV = Path(__file__).resolve().parents[2] / "shared" / "reference" / "us_standard_atmosphere_1976.csv"


def _reference_rows():
    path = REFERENCE_CSV if REFERENCE_CSV.exists() else Path("/work/shared/reference/us_standard_atmosphere_1976.csv")
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return list(csv.DictReader(lines))


@pytest.fixture(scope="module")
def us76():
    return get_atmosphere("us1976")


def _slope(fun, h, output=0):
    """d(output)/dh of a CasADi atmosphere function at h (exact AD)."""
    hs = ca.MX.sym("h")
    d = ca.Function("d", [hs], [ca.jacobian(fun(hs)[output], hs)])
    return float(d(h))


# --- planet ----------------------------------------------------------------------------------

def test_gravity_is_inverse_square():
    g0 = EARTH.gravity(0.0)
    assert g0 == pytest.approx(MU_EARTH / 6.36e6**2, rel=1e-15)
    # one radius up: r doubles, g falls by 4 (errata item 2: the thesis's g0 rE/(rE+h)^2 would give 1/2)
    assert EARTH.gravity(EARTH.radius) == pytest.approx(g0 / 4.0, rel=1e-15)


def test_planet_parameters_and_validation():
    thesis_ch6 = Planet(radius=6.357e6)
    assert thesis_ch6.radius == 6.357e6 and thesis_ch6.mu == MU_EARTH
    with pytest.raises(ValueError, match="radius"):
        Planet(radius=-1.0)
    with pytest.raises(ValueError, match="mu"):
        Planet(mu=float("nan"))


def test_circular_speed_at_400_km():
    # 400 km on the ch. 3.2 planet: sqrt(3.986004418e14 / 6.76e6) = 7678.9 m/s
    assert EARTH.circular_speed(400e3) == pytest.approx(np.sqrt(MU_EARTH / 6.76e6), rel=1e-15)
    assert EARTH.circular_speed(400e3) == pytest.approx(7678.9, abs=0.1)


def test_specific_energy_of_a_circular_orbit_is_minus_mu_over_2r():
    # vis-viva with a = r: V^2/2 - mu/r = -mu/(2r); at rest on the ground -mu/R
    r = EARTH.radius + 400e3
    assert EARTH.specific_energy(EARTH.circular_speed(400e3), 400e3) == pytest.approx(-MU_EARTH / (2 * r), rel=1e-14)
    assert EARTH.specific_energy(0.0, 0.0) == -MU_EARTH / EARTH.radius


# --- thesis exponential ------------------------------------------------------------------------

def test_thesis_scale_height_and_density_at_80_km():
    atm = IsothermalExponential()
    # H = R T0 / (g0 M) = 8.3144 * 288.15 / (9.80665 * 0.02896) = 8436 m (errata item 7)
    assert atm.scale_height == pytest.approx(8436.0, abs=1.0)
    # errata item 7: 9.3e-5 kg/m^3 at 80 km, about 5 times US 1976's 1.85e-5
    rho80 = float(atm(80e3).rho)
    assert rho80 == pytest.approx(9.3e-5, rel=0.02)
    assert 4.5 < rho80 / float(get_atmosphere("us1976")(80e3).rho) < 5.5


def test_thesis_atmosphere_is_isothermal_with_constant_speed_of_sound():
    s = IsothermalExponential()(np.array([0.0, 40e3, 120e3]))
    assert np.all(s.T == 288.15) and np.all(s.a == 340.3)
    assert s.rho[0] == 1.225 and s.p[0] == 101325.0


# --- US 1976 ---------------------------------------------------------------------------------

def test_us1976_matches_reference_table(us76):
    rows = _reference_rows()
    assert len(rows) >= 15
    for row in rows:
        z = float(row["z_geometric_km"]) * 1e3
        # the table states geometric and geopotential altitude; check our conversion (US76 eq. 18)
        assert US76_R0 * z / (US76_R0 + z) / 1e3 == pytest.approx(float(row["H_geopotential_km"]), abs=2e-4)
        s = us76(z)
        # the CSV has 6 significant figures; the spline adds at most 2.6e-5 near layer corners
        for name, value in (("T", s.T), ("p", s.p), ("rho", s.rho)):
            ref = float(row[{"T": "T_K", "p": "p_Pa", "rho": "rho_kg_m3"}[name]])
            assert float(value) == pytest.approx(ref, rel=5e-5), (row["altitude_kind"], z, name)


def test_us1976_spline_follows_exact_layer_table(us76):
    z = np.linspace(-4e3, 86e3, 90001)
    T, p, rho = us1976_layer_table(z)
    s = us76(z)
    assert np.max(np.abs(s.p / p - 1.0)) < 5e-6
    assert np.max(np.abs(s.rho / rho - 1.0)) < 3e-5
    assert np.max(np.abs(s.T / T - 1.0)) < 3e-5


def test_us1976_density_slope_continuous_across_layer_boundaries(us76):
    # The spline is C2 by construction; its corner is rounded over ~10 m (the refined node
    # spacing), so compare slopes 1 mm either side of the boundary.
    eps = 0.5
    for H_b, _ in US76_LAYERS[1:]:
        z_b = US76_R0 * H_b / (US76_R0 - H_b)
        # the exact standard has a slope kink in rho here (what the optimiser must not see) ...
        _, _, r = us1976_layer_table(np.array([z_b - 2 * eps, z_b - eps, z_b + eps, z_b + 2 * eps]))
        exact_left = (r[1] - r[0]) / eps / r[1]
        exact_right = (r[3] - r[2]) / eps / r[2]
        assert abs(exact_right / exact_left - 1.0) > 0.02
        # ... the model's derivative is continuous
        left = _slope(us76.function, z_b - 1e-3) / float(us76(z_b - 1e-3).rho)
        right = _slope(us76.function, z_b + 1e-3) / float(us76(z_b + 1e-3).rho)
        assert right / left == pytest.approx(1.0, abs=1e-3)


def test_us1976_extension_above_86_km_is_monotone_and_reaches_table_values(us76):
    # Table I values: 100 km 5.604e-7 kg/m^3, 150 km 2.076e-9 kg/m^3 and 4.5422e-4 Pa
    assert float(us76(100e3).rho) == pytest.approx(5.604e-7, rel=1e-9)
    assert float(us76(150e3).rho) == pytest.approx(2.076e-9, rel=1e-9)
    assert float(us76(150e3).p) == pytest.approx(4.5422e-4, rel=1e-9)
    z = np.linspace(80e3, 2000e3, 20001)
    s = us76(z)
    assert np.all(np.diff(s.rho) < 0) and np.all(np.diff(s.p) < 0)
    # 86 km: value and slope continuous where the layer table hands over to Table I
    for out in (0, 1):
        left, right = _slope(us76.function, 86e3 - 1e-3, out), _slope(us76.function, 86e3 + 1e-3, out)
        assert right == pytest.approx(left, rel=1e-4)


def test_us1976_continues_smoothly_outside_spline_range(us76):
    for z_end in (us76.z_min, us76.z_max):
        for out in (0, 1):
            below, above = _slope(us76.function, z_end - 1e-3, out), _slope(us76.function, z_end + 1e-3, out)
            assert above == pytest.approx(below, rel=1e-5)
    s = us76(np.array([-5000.0, 1e7, 1e9]))
    for arr in (s.rho, s.p, s.T, s.a):
        assert np.all(np.isfinite(arr)) and np.all(arr >= 0.0)


def test_us1976_speed_of_sound_at_sea_level(us76):
    # US76 Table I: a(0) = 340.294 m/s
    assert float(us76(0.0).a) == pytest.approx(340.294, abs=1e-3)


@settings(max_examples=60, deadline=None)
@given(h=st.floats(min_value=-4999.0, max_value=3e6), name=st.sampled_from(["us1976", "exponential"]))
def test_casadi_and_numeric_atmospheres_agree(h, name):
    atm = get_atmosphere(name)
    num = atm(h)
    sym = [float(v) for v in atm.function(h)]
    for a, b in zip((num.rho, num.p, num.T, num.a), sym):
        assert np.isfinite(b) and b >= 0.0
        assert float(a) == pytest.approx(b, rel=1e-10, abs=1e-300)


def test_registry_rejects_unknown_and_bad_altitude():
    with pytest.raises(ValueError, match="'mars'"):
        get_atmosphere("mars")
    with pytest.raises(ValueError, match="altitude"):
        get_atmosphere("us1976")(-1e4)
    assert get_atmosphere(None) is get_atmosphere("us1976")
    custom = IsothermalExponential(rho0=1.0)
    assert get_atmosphere(custom) is custom

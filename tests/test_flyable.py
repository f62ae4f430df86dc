"""Envelopes a real vehicle can fly (issue 13 items 2-4): the vehicle's limits as NLP rows and as checks of
the dense replay, trim by the moment balance, the pre-checks that make an entry state `infeasible` naming
the limit that binds, and what a Solution records of the flight.

The solves are slow (minutes each on a loaded 2-core machine): one booster solve with its built-in limits
serves the per-limit tests, each reading the dense replay's record of one limit; one shuttle entry that
cannot land within the Orbiter's limits must come out infeasible, naming them.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

import aerokit
from aerokit.vehicle import vehicle_from_dict
from envelope.collocation import Transcription
from envelope.downrange import path_limits, problems, solve_downrange, verify_solution
from envelope.solution import Solution
from envelope.report import COLUMNS, csv_text, flown_columns

from solve_options import ONE_START
from test_limits import with_limits

#: sea-level density of the US 1976 atmosphere [kg/m^3]
RHO_SL = 1.225


# ------------------------------------------------------------------------------------- cheap checks
def test_shuttle_qbar_limit_holds_above_the_approach_interface_and_relaxes_to_the_landing_qbar():
    """The coordinator's decision (docs/limits.md): the limit as given above 10 000 ft, rising smoothly
    below it to 1.05 x the landing condition's own qbar at h = 0 (200 m/s: 24.5 kPa)."""
    v = aerokit.load_vehicle("shuttle")
    lv = path_limits.limit_values(v, RHO_SL).values
    q_land = 0.5 * RHO_SL * 200.0**2
    allowed = lambda h: float(path_limits.qbar_allowed(h, lv["qbar_max"], lv["qbar_ground"], lv["h_approach"]))  # noqa: E731
    assert allowed(0.0) == pytest.approx(1.05 * q_land, rel=1e-12)
    for h in (3048.0, 5000.0, 80e3):
        assert allowed(h) == pytest.approx(v.limits.dynamic_pressure_max, rel=1e-12)
    hs = np.linspace(0.0, 3048.0, 301)
    assert (np.diff([allowed(h) for h in hs]) <= 1e-9).all()  # monotone: no dip below the limit


def test_a_booster_whose_landing_respects_its_limit_keeps_it_to_the_ground():
    v = aerokit.load_vehicle("ariane-lfbb")
    lv = path_limits.limit_values(v, RHO_SL).values
    assert lv["qbar_ground"] == lv["qbar_max"] == v.limits.dynamic_pressure_max


def test_switched_off_limits_cannot_bind():
    """ariane-lfbb-thesis has every limit off: the NLP parameters take values no flight reaches."""
    v = aerokit.load_vehicle("ariane-lfbb-thesis")
    lv = path_limits.limit_values(v, RHO_SL)
    assert lv.active == ()
    p = lv.values
    assert p["n_max"] >= 1e3 and p["qbar_max"] >= 1e10 and p["heat_max"] >= 1e12
    assert p["alpha_cos"] < -1.0 and p["td_alpha_cos"] < -1.0  # cos(anything) >= -1 > alpha_cos
    assert p["cone_tan"] == 0.0 and p["cone_ceiling"] < 0.0
    assert p["m_touchdown_min"] < v.mass.structural_mass


@given(a=st.floats(-1e5, 1e5), b=st.floats(-1e5, 1e5))
def test_the_glide_slopes_soft_minimum_never_exceeds_the_minimum_and_stays_within_half_its_width(a, b):
    m = path_limits.soft_min(a, b)
    assert m <= min(a, b) + 1e-9
    assert m >= min(a, b) - path_limits.CONE_SOFTMIN_WIDTH / 2 - 1e-9


def test_load_factor_of_a_glider_is_hypot_lift_drag_over_weight():
    n = path_limits.load_factor(3.0, 4.0, 0.0, 0.3, 1.0 / 9.80665)
    assert n == pytest.approx(5.0, rel=1e-12)
    # thrust along the body axis at alpha = 0 adds to the drag axis: |T - D| / (m g0)
    assert path_limits.load_factor(0.0, 2.0, 5.0, 0.0, 1.0 / 9.80665) == pytest.approx(3.0, rel=1e-12)


def _no_ipopt(monkeypatch):
    def no_ipopt(*args, **kwargs):
        raise AssertionError("IPOPT must not be called for a pre-check-infeasible case")
    monkeypatch.setattr(Transcription, "solve", no_ipopt)


@pytest.mark.parametrize("v0, h0, binding", [
    (400.0, 10e3, "dynamic_pressure"),   # 0.41 kg/m^3: 33 kPa > 18 kPa; Sutton-Graves 13 kW/m^2 only
    (7000.0, 60e3, "heat_rate"),         # 3.1e-4 kg/m^3: 1.8 MW/m^2 > 795 kW/m^2; qbar 7.6 kPa only
])
def test_an_entry_state_beyond_a_limit_is_infeasible_by_pre_check_naming_it(monkeypatch, v0, h0, binding):
    _no_ipopt(monkeypatch)
    sol = solve_downrange("shuttle", v0, -30.0, h0, "max")
    assert sol.status == "infeasible"
    assert sol.verification["binding"] == binding
    assert sol.reason.startswith("pre-check:") and f"{binding}_max" in sol.reason


def test_with_its_limits_off_the_same_entry_state_is_not_ruled_out_by_them(monkeypatch):
    """The dynamic-pressure pre-check belongs to the limit: off, the state passes the pre-checks (IPOPT
    is reached)."""
    _no_ipopt(monkeypatch)
    v = vehicle_from_dict(with_limits("shuttle", dynamic_pressure_max="off"), source="test")
    with pytest.raises(AssertionError, match="IPOPT must not be called"):
        solve_downrange(v, 400.0, -30.0, 10e3, "max")


def test_the_flown_numbers_survive_json_and_reach_the_csv():
    sol = Solution(vehicle="shuttle", v0=1000.0, gamma0_deg=-30.0, h0=80e3, objective="max", status="converged",
                   downrange_deg=1.0, tf=100.0, peak_load_factor=2.4, peak_dynamic_pressure=17e3, peak_heat_rate=2e5,
                   alpha_min_deg=5.0, alpha_max_deg=40.0, touchdown_attitude_deg=5.0, touchdown_gamma_deg=-15.0,
                   active_limits=["load_factor", "touchdown_gamma"])
    back = Solution.from_parts(json.loads(sol.to_json()), sol.arrays_blob())
    assert back.peak_load_factor == 2.4 and back.active_limits == ["load_factor", "touchdown_gamma"]
    cols = flown_columns(back)
    assert cols["peak_dynamic_pressure_kPa"] == pytest.approx(17.0) and cols["peak_heat_rate_kW_m2"] == pytest.approx(200.0)
    assert set(cols) <= set(COLUMNS)
    text = csv_text([{k: None for k in COLUMNS} | cols])
    assert "load_factor touchdown_gamma" in text and "17.0" in text


# ------------------------------------------------------------------------------------- solves (slow)
@pytest.fixture(scope="module")
def shuttle_limited():
    return solve_downrange("shuttle", 1000.0, -30.0, 80e3, "max")


@pytest.fixture(scope="module")
def booster_limited():
    # the subject is the limits, not the portfolio: one start
    return solve_downrange("ariane-lfbb", 1000.0, -30.0, 80e3, "min", settings=ONE_START)


def _respected(sol: Solution, name: str) -> dict:
    assert sol.status == "converged", sol.reason
    lim = sol.verification["limits"]
    rec = lim["limits"][name]
    assert rec["passed"], (name, rec)
    assert rec["margin"] >= -rec["tolerance"]
    return rec


@pytest.mark.slow
def test_a_shuttle_entry_beyond_the_orbiters_limits_is_infeasible_naming_them(shuttle_limited):
    """1000 m/s, -30 deg at 80 km: the vehicle falls ~40 km before the air carries it; the pull-out needs
    more than 2.5 g or 375 psf (docs/results/limits.md).  Never a violating answer, never "failed"."""
    s = shuttle_limited
    assert s.status == "infeasible", s.reason
    binding = s.verification["binding"]
    assert "load_factor" in binding or "dynamic_pressure" in binding
    assert binding in s.reason and s.downrange_deg is None


@pytest.mark.slow
@pytest.mark.parametrize("name", ["load_factor", "dynamic_pressure", "heat_rate", "glide_slope", "propellant_reserve",
                                  "touchdown_attitude"])
def test_each_booster_limit_is_respected_on_the_dense_replay(booster_limited, name):
    v = aerokit.load_vehicle("ariane-lfbb")
    _respected(booster_limited, name)
    s = booster_limited
    if name == "propellant_reserve":
        reserve = v.limits.propellant_reserve * v.mass.propellant_mass
        assert s.propellant_left >= reserve - path_limits.MASS_TOL_MIN
    if name == "touchdown_attitude":
        assert abs(s.touchdown_attitude_deg - 90.0) <= v.limits.touchdown_attitude_max_deg * (1 + path_limits.CHECK_TOL)
    if name == "dynamic_pressure":
        assert s.peak_dynamic_pressure <= v.limits.dynamic_pressure_max * (1 + path_limits.CHECK_TOL)


@pytest.mark.slow
def test_a_solution_breaking_a_limit_fails_verification_naming_it(booster_limited):
    """The same answer checked against a vehicle whose load-factor limit is half the load it flew."""
    s = booster_limited
    assert s.status == "converged", s.reason
    tight = vehicle_from_dict(with_limits("ariane-lfbb", load_factor_max=0.5 * s.peak_load_factor), source="test")
    ver = verify_solution(dataclasses.replace(s, vehicle_hash=""), vehicle=tight, with_bellman=False)
    assert not ver["passed"]
    assert "load_factor" in ver["limits"]["failed"]
    assert ver["limits"]["limits"]["load_factor"]["peak"] == pytest.approx(s.peak_load_factor, rel=1e-6)


@pytest.mark.slow
def test_solutions_record_what_they_flew(booster_limited):
    s = booster_limited
    assert s.status == "converged", s.reason
    assert s.peak_load_factor > 0 and s.peak_dynamic_pressure > 0 and s.peak_heat_rate > 0
    assert s.alpha_min_deg <= s.alpha_max_deg
    assert set(s.active_limits) <= set(s.verification["limits"]["limits"])
    json.loads(s.to_json())
    assert s.propellant_left is not None and math.isfinite(s.touchdown_attitude_deg)

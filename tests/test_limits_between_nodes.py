"""The vehicle's limits between the collocation nodes (issue 13 item 3): a converged answer keeps every limit
on the dense replay of its controls, not only at the nodes.

Measured (docs/results/limits.md, "Between the nodes"): ariane-lfbb 1000 m/s -30 deg max from the simulated
descent converged in IPOPT at 444 km and failed its replay with 5.28 g and 459 m below the glide-slope cone.
Its own polynomials kept both limits between the nodes (5.001 g; the cone's soft minimum's 25 m); the
replay left the optimum in the one element (10.5 s, just before the landing burn) whose collocation
residual the two refinement rounds had left at 0.135, 67x the refinement tolerance.  So a replay failure
refines that mesh further (``envelope.downrange.solve.refines_after_failure``) before the answer is judged.
"""

from __future__ import annotations

import math

import pytest

import aerokit
from envelope.downrange import path_limits, solve_downrange, verify_solution
from envelope.downrange.solve import refines_after_failure

from solve_options import ONE_START


def _verification(**passed) -> dict:
    return {name: {"passed": ok} for name, ok in passed.items()}


# ------------------------------------------------------------------------------------- the rule (cheap)
@pytest.mark.parametrize("failed", ["feasibility", "limits"])
def test_a_replay_failure_refines_the_mesh_further_even_after_the_rounds_before_verifying(failed):
    ver = _verification(**{"feasibility": True, "bellman": True, "path": True, "limits": True} | {failed: False})
    assert refines_after_failure(ver, "always")
    assert refines_after_failure(ver, "on-failure")
    assert not refines_after_failure(ver, "never")


def test_a_failure_the_replay_does_not_see_is_not_refined_after_the_rounds_before_verifying():
    """Bellman's re-solve judges optimality on the same elements: a finer mesh is not its remedy."""
    ver = _verification(feasibility=True, bellman=False, path=True, limits=True)
    assert not refines_after_failure(ver, "always")
    assert refines_after_failure(ver, "on-failure")  # that mode refines on any failure, as before


# ------------------------------------------------------------------------------------- one real solve (slow)
@pytest.fixture(scope="module")
def booster_max():
    """The case that converged in IPOPT and broke the load factor and the glide slope on the replay."""
    return solve_downrange("ariane-lfbb", 1000.0, -30.0, 80e3, "max", settings=ONE_START)


@pytest.mark.slow
def test_the_booster_maximum_is_a_verified_answer_not_a_violating_one(booster_max):
    """A flyable entry state (the portfolio's other starts land it within the limits at 463-468 km) must not
    come out ``failed``; and a converged answer must keep every limit on its replay."""
    s = booster_max
    assert s.status == "converged", s.reason
    lim = s.verification["limits"]
    assert lim["passed"] and not lim["failed"], lim["failed"]
    assert s.verification["feasibility"]["passed"]


@pytest.mark.slow
def test_its_replayed_peaks_keep_the_limits_within_their_tolerances(booster_max):
    s, v = booster_max, aerokit.load_vehicle("ariane-lfbb")
    assert s.status == "converged", s.reason
    tol = path_limits.CHECK_TOL
    assert s.peak_load_factor <= v.limits.load_factor_max * (1.0 + tol)
    assert s.peak_dynamic_pressure <= v.limits.dynamic_pressure_max * (1.0 + tol)
    assert s.peak_heat_rate <= v.limits.heat_rate_max * (1.0 + tol)
    cone = s.verification["limits"]["limits"]["glide_slope"]
    assert cone["peak"] <= tol * v.limits.glide_slope_ceiling  # metres below the cone at worst
    reserve = v.limits.propellant_reserve * v.mass.propellant_mass
    assert s.propellant_left >= reserve - max(tol * reserve, path_limits.MASS_TOL_MIN)
    assert abs(s.touchdown_attitude_deg - 90.0) <= v.limits.touchdown_attitude_max_deg + math.degrees(
        path_limits.ANGLE_TOL_MIN)


@pytest.mark.slow
def test_the_stored_answer_replays_within_the_limits_again(booster_max):
    """An independent replay from the stored node arrays (a store audit) finds the same: no limit broken."""
    s = booster_max
    assert s.status == "converged", s.reason
    ver = verify_solution(s, with_bellman=False)
    assert ver["feasibility"]["passed"]
    assert ver["limits"]["passed"], ver["limits"]["failed"]
    assert ver["limits"]["limits"]["load_factor"]["peak"] == pytest.approx(s.peak_load_factor, rel=1e-6)

"""Downrange optimal-control problems (envelope.downrange): physics, honest outcomes, verification.

Budget: the module solves 4 booster and 1 glider entries with full verification, plus three
verify=False solves.  Measured: 6.5 min on 2 cores shared with one benchmark process, 12.8 min with
two (the IPOPT solves dominate; see benchmarks/bench_downrange.py for per-solve times).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import aerokit
from envelope.aero.analytic import LinearCoefficients
from envelope.collocation import Transcription
from envelope.downrange import problem_for, problems, solve_downrange, solver_settings, table_hash_for, verify_solution
from envelope.downrange.precheck import booster_thrust_to_weight
from envelope.dynamics import G0, local_horizontal, pitch_point_mass, point_mass
from envelope.atmosphere import get_atmosphere
from envelope.planet import EARTH
from solve_options import ONE_START, unlimited, unlimited_shuttle


# ------------------------------------------------------------------------------------- cheap checks
def test_thesis_booster_is_infeasible_by_thrust_to_weight_without_ipopt(monkeypatch):
    """Errata item 11: the thesis's LFBB cannot land vertically; the pre-check says so and IPOPT is
    never called (no NLP is even built)."""
    def no_ipopt(*args, **kwargs):
        raise AssertionError("IPOPT must not be called for a pre-check-infeasible case")

    monkeypatch.setattr(Transcription, "solve", no_ipopt)
    builds = problems.cache.builds
    sol = solve_downrange("ariane-lfbb-thesis", 100.0, -30.0, 80e3, "min")
    assert sol.status == "infeasible"
    assert "thrust/weight" in sol.reason and "< 1" in sol.reason
    assert problems.cache.builds == builds
    assert sol.iterations == 0 and sol.downrange_deg is None
    # the numbers in the reason are the hand calculation of errata item 8/11:
    # T = 235 * 376 * g0 + (36800 - p_sl) * 1.32;  W = 197700 * mu / R^2
    n = sol.verification["precheck"]
    T = 235.0 * 376.0 * G0 + (36800.0 - n["p_atm_sea_level_Pa"]) * 1.32
    assert n["thrust_max_sea_level_N"] == pytest.approx(T, rel=1e-12)
    assert n["thrust_to_weight"] == pytest.approx(T / (197700.0 * EARTH.mu / EARTH.radius**2), rel=1e-12)
    assert 0.39 < n["thrust_to_weight"] < 0.41


def test_default_booster_passes_the_thrust_to_weight_check():
    v = aerokit.load_vehicle("ariane-lfbb")
    n = booster_thrust_to_weight(v, get_atmosphere("us1976"), EARTH)
    # vehicle file: T/W 1.69 at the structural mass with g0; mu/R^2 = 9.854 m/s^2 gives 1.685
    assert 1.6 < n["thrust_to_weight"] < 1.75


def test_settings_are_json_and_reject_unknown_keys():
    s = solver_settings("ariane-lfbb")
    assert json.loads(json.dumps(s)) == s
    assert s["model"] == "local-horizontal" and s["state_names"][:5] == ["u", "w", "h", "theta", "m"]
    assert solver_settings("shuttle")["model"] == "point-mass"
    assert solver_settings("ariane-lfbb", **s) == s  # idempotent (sweep passes the full dict back)
    with pytest.raises(ValueError, match="unknown keys"):
        solver_settings("ariane-lfbb", n_elemnts=10)
    with pytest.raises(ValueError, match="model"):
        solver_settings("ariane-lfbb", model="pitch")
    with pytest.raises(ValueError, match="gamma0_deg"):
        solve_downrange("ariane-lfbb", 100.0, -120.0)
    with pytest.raises(ValueError, match="objective"):
        solve_downrange("ariane-lfbb", 100.0, -30.0, 80e3, "longest")


def test_settings_are_typed_equal_settings_give_equal_json_and_bad_values_are_named():
    """SolverSettings (the store key): the defaults keep their JSON types (counts int, quantities float);
    the same setting written as an int or a float is the same key; out-of-range or mistyped values are
    refused in one line naming the field and the value; derived keys passed back are recomputed."""
    from envelope.downrange import SolverSettings

    s = solver_settings("shuttle")
    assert all(type(s[k]) is int for k in ("n_elements", "degree", "max_iter", "interior_points", "refine_rounds"))
    assert all(type(s[k]) is float for k in ("speed_max", "altitude_margin", "refine_tol", "planet_radius"))
    assert s["table_alpha_deg"] == [-180.0, 180.0, 181] and s["mesh_fallbacks"] == [["touchdown", 0.0]]
    assert solver_settings("shuttle", speed_max=8000, altitude_margin=10000) == s
    assert json.dumps(solver_settings("shuttle", n_elements=30), sort_keys=True) != json.dumps(s, sort_keys=True)
    assert solver_settings("shuttle", **{**s, "state_names": ["forged"]}) == s
    typed = SolverSettings.for_vehicle("shuttle")
    assert typed.store_key() == s and typed.n_elements == 60
    with pytest.raises(Exception):
        typed.n_elements = 10  # frozen: a key cannot drift after it was taken
    for field, bad in (("n_elements", 1), ("degree", 9), ("n_elements", 60.0), ("bellman_fraction", 1.5),
                       ("atmosphere", "mars"), ("t_final_bounds", [10.0, 5.0]), ("speed_min", 9000.0)):
        with pytest.raises(ValueError, match=field) as err:
            solver_settings("shuttle", **{field: bad})
        assert "\n" not in str(err.value) and repr(bad)[:4] in str(err.value)


def test_table_hash_is_the_aero_models():
    from envelope.aero import AeroModel

    s = solver_settings("shuttle")
    assert table_hash_for("shuttle", s) == AeroModel.for_vehicle("shuttle").table_hash  # same default grid


def test_clustered_mesh_at_both_ends_is_symmetric_and_finest_at_the_ends():
    m = problems.clustered_mesh(12, 0.6, "both")
    h = np.diff(m)
    assert m[0] == 0.0 and m[-1] == 1.0 and (h > 0).all()
    assert np.allclose(h, h[::-1], rtol=0, atol=1e-15) and h[0] < 0.6 * h[6]
    with pytest.raises(ValueError, match="allowed"):
        problems.clustered_mesh(12, 0.6, "middle")


def test_clustered_mesh_shrinks_toward_touchdown():
    m = problems.clustered_mesh(10, 0.6)
    h = np.diff(m)
    assert m[0] == 0.0 and m[-1] == 1.0 and (h > 0).all()
    assert h[-1] == pytest.approx(0.4 / 10 + 0.6 / 100) and h[0] == pytest.approx(1.6 / 10 - 0.6 / 100)
    assert (np.diff(h) < 0).all()


# ------------------------------------------------------------------------------------- booster solves
#: The formulation's contracts (vertical touchdown, refinement, verification, NLP reuse) on the booster
#: with its limits off and one start: the limits have their own tests (tests/test_flyable.py,
#: tests/test_limits_between_nodes.py) and with them on these four solves took 303 s of the suite's wall.
BOOSTER = unlimited("ariane-lfbb")


@pytest.fixture(scope="module")
def booster():
    return {(v0, obj): solve_downrange(BOOSTER, v0, -30.0, 80e3, obj, settings=ONE_START)
            for v0 in (100.0, 1000.0) for obj in ("min", "max")}


@pytest.mark.slow
def test_booster_min_downrange_converges_and_verifies(booster):
    for v0 in (100.0, 1000.0):
        s = booster[(v0, "min")]
        assert s.status == "converged", s.reason
        assert s.verified
        ver = s.verification
        assert ver["feasibility"]["passed"] and ver["bellman"]["passed"] and ver["path"]["passed"]
        assert ver["feasibility"]["downrange_abs_error_m"] <= max(0.01 * s.downrange_km * 1e3, 500.0)


@pytest.mark.slow
def test_booster_landings_are_vertical_touchdowns(booster):
    v = aerokit.load_vehicle("ariane-lfbb")
    for s in booster.values():
        assert s.verification["attempts"][-1]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        a = s.arrays
        assert a["h"][-1] == pytest.approx(0.0, abs=1e-6)
        assert a["u"][-1] == pytest.approx(0.0, abs=1e-6)
        assert a["w"][-1] == pytest.approx(-5.0, abs=1e-6)  # V = 5 m/s, gamma = -90 deg
        assert a["m"].min() >= v.mass.structural_mass - 1e-6  # propellant never below zero
        assert a["m"][0] == pytest.approx(v.mass.mass)
        assert (np.diff(a["theta"]) >= -1e-6).all()  # forward motion u >= 0 (nodes: within 6 m)
        assert a["h"].max() <= 90e3 + 1e-3  # no skip above h0 + 10 km


@pytest.mark.slow
def test_booster_max_downrange_exceeds_min_and_grows_with_entry_speed(booster):
    for v0 in (100.0, 1000.0):
        assert booster[(v0, "max")].downrange_deg > booster[(v0, "min")].downrange_deg
    assert booster[(1000.0, "max")].downrange_deg > booster[(100.0, "max")].downrange_deg


@pytest.mark.slow
def test_refined_solves_start_relaxed_exactly_when_the_first_answer_is_far_off(booster):
    """DownrangeProblem.refine: the warm start of the refined solves is "relaxed" when the first mesh's
    largest collocation residual exceeds settings["refine_relaxed_error"], else "tight"; decided once
    per case and recorded per round."""
    limit = solver_settings("ariane-lfbb")["refine_relaxed_error"]
    for s in booster.values():
        rounds = [h for h in s.verification["refinement"] if "refined_to" in h]
        assert rounds, "the booster cases are refined (settings refine='always')"
        expected = "relaxed" if rounds[0]["max_error"] > limit else "tight"
        assert all(h["warm_start"] == expected for h in rounds)


def test_refine_tol_defaults_per_vehicle_kind_and_refuses_a_bad_value_by_name():
    """None -> 2e-3 for the booster, 1e-3 for the glider (settings.py: measured on the thesis grid);
    an explicit value is kept; zero, negative, non-finite or non-numbers are refused by name."""
    assert solver_settings("ariane-lfbb")["refine_tol"] == 2e-3
    assert solver_settings("shuttle")["refine_tol"] == 1e-3
    assert solver_settings("shuttle", refine_tol=5e-4)["refine_tol"] == 5e-4
    for bad in (0.0, -1e-3, math.inf, math.nan, "1e-3", True):
        with pytest.raises(ValueError, match="refine_tol"):
            solver_settings("ariane-lfbb", refine_tol=bad)


def test_refine_relaxed_error_refuses_a_bad_value_by_name():
    for bad in (-0.1, float("nan"), "large"):
        with pytest.raises(ValueError, match="refine_relaxed_error"):
            solver_settings("ariane-lfbb", refine_relaxed_error=bad)


@pytest.mark.slow
def test_booster_status_is_never_converged_without_passing_verification(booster):
    for s in booster.values():
        assert s.converged == bool(s.verification.get("passed"))
        if not s.converged:
            assert s.status == "failed" and "verification failed" in s.reason


@pytest.mark.slow
def test_resolve_reuses_the_nlp_and_a_near_neighbour_is_tried_first(booster):
    """Another entry state with the same settings builds nothing (the cached NLP is re-solved with new
    parameters); a near neighbour's answer is the first guess tried, and IPOPT converges from it.
    (Whether it takes fewer iterations than the simulated descent is IPOPT's path, not a promise.)"""
    builds = problems.cache.builds
    cold = solve_downrange(BOOSTER, 1100.0, -30.0, 80e3, "min", verify=False)
    warm = solve_downrange(BOOSTER, 1100.0, -30.0, 80e3, "min", verify=False,
                           guess=booster[(1000.0, "min")].arrays)
    assert problems.cache.builds == builds
    assert cold.build_seconds == 0.0 and warm.build_seconds == 0.0
    assert [a["guess"] for a in cold.verification["attempts"]] == ["simulated descent"]
    assert warm.verification["attempts"][0]["guess"] == "neighbour"
    assert warm.verification["attempts"][0]["status"] == "Solve_Succeeded"
    assert warm.arrays["h"][-1] == pytest.approx(0.0, abs=1e-6) and warm.arrays["w"][-1] == pytest.approx(-5.0, abs=1e-6)


# ------------------------------------------------------------------------------------- glider
@pytest.fixture(scope="module")
def glider_max():
    return solve_downrange(unlimited_shuttle(), 1000.0, -30.0, 80e3, "max")


@pytest.mark.slow
def test_glider_point_mass_converges_and_verifies(glider_max):
    s = glider_max
    assert s.status == "converged", s.reason
    assert s.model == "point-mass"
    assert s.arrays["V"][-1] == pytest.approx(200.0, abs=1e-6) and s.arrays["h"][-1] == pytest.approx(0.0, abs=1e-6)
    assert -20.0 - 1e-6 <= math.degrees(s.arrays["gamma"][-1]) <= 1e-6
    assert s.verification["feasibility"]["downrange_rel_error"] < 0.01
    assert s.verification["bellman"]["downrange_rel_error"] < 0.01
    # a glider that sheds 1000 m/s and 80 km cannot fly more than (L/D)max * h + kinetic-energy range;
    # with L/D < 6 for this table: < 6 * (80 km + (1000^2 - 200^2) / (2 g)) ~ 780 km
    assert 50.0 < s.downrange_km < 780.0


@pytest.mark.slow
def test_verification_detects_corrupted_controls(glider_max):
    s = glider_max
    bad = type(s)(**{**s.__dict__, "arrays": {k: v.copy() for k, v in s.arrays.items()}})
    bad.arrays["alpha"] = bad.arrays["alpha"] + math.radians(3.0)  # 3 deg more angle of attack throughout
    ver = verify_solution(bad, with_bellman=False, vehicle=unlimited_shuttle())
    assert not ver["passed"] and not ver["feasibility"]["passed"]
    good = verify_solution(s, with_bellman=False, vehicle=unlimited_shuttle())
    assert good["passed"]


@pytest.mark.slow
def test_path_check_judges_the_ground_strictly_and_the_no_skip_cap_by_its_own_tolerance(glider_max):
    """The ground (h >= -5 m) and the modelling cap (h <= h0 + margin + 100 m) have separate
    tolerances: a profile 50 m above the cap passes, 150 m fails; 10 m below the ground fails."""
    from envelope.downrange.solution_checks import path_checks

    s = glider_max
    prob = problem_for(unlimited_shuttle(), s.settings)
    h_max = s.h0 + prob.settings.altitude_margin
    x0 = prob.entry_state(s.v0, math.radians(s.gamma0_deg), s.h0)

    def check(dh_top=None, dh_ground=None):
        arr = {k: v.copy() for k, v in s.arrays.items()}
        if dh_top is not None:  # the whole altitude profile shifted: its top dh_top above the cap
            arr["h"] = arr["h"] + (h_max + dh_top - arr["h"].max())
        if dh_ground is not None:  # ... or its bottom dh_ground below the ground
            arr["h"] = arr["h"] - dh_ground
        res = prob.result_from_arrays(arr, prob.parameters(x0, s.objective, h_max), s.verification["mesh"])
        return path_checks(prob, res, h_max)

    assert check()["passed"]
    assert check(dh_top=50.0)["passed"]
    assert not check(dh_top=150.0)["passed"]
    assert not check(dh_ground=10.0)["passed"]


def test_glider_pitch_model_is_selectable_and_solves_one_case():
    """The thesis's pitch-dynamics formulation (states q, alpha; controls the elevon rates) builds and
    IPOPT converges on one entry; its verification outcome is reported honestly (see the report: the
    open-loop replay of the fast pitch mode is not yet within tolerance)."""
    s = solve_downrange(unlimited_shuttle(), 1000.0, -30.0, 80e3, "max", model="pitch", verify=False)
    assert s.model == "pitch"
    assert s.verification["attempts"][-1]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert s.status == "failed" and "not verified" in s.reason  # verify=False never claims "converged"
    assert s.arrays["V"][-1] == pytest.approx(200.0, abs=1e-6)
    assert set(s.arrays) >= {"q", "alpha", "delta_elevon_inboard", "delta_elevon_outboard_rate"}


def test_neighbour_is_near_only_for_close_entry_states():
    from envelope.downrange.guess import neighbour_is_near

    prob = problems.get_problem(aerokit.load_vehicle("shuttle"), solver_settings("shuttle", n_elements=4),
                                LinearCoefficients(flap_groups=("elevon_inboard", "elevon_outboard")))
    arrays = {"V": np.array([1000.0, 900.0]), "gamma": np.array([math.radians(-30.0), 0.0]),
              "h": np.array([80e3, 0.0])}
    assert neighbour_is_near(prob, arrays, np.array([1200.0, math.radians(-35.0), 80e3, 0.0]))
    assert not neighbour_is_near(prob, arrays, np.array([5000.0, math.radians(-30.0), 80e3, 0.0]))
    assert not neighbour_is_near(prob, arrays, np.array([1000.0, math.radians(-60.0), 80e3, 0.0]))
    assert not neighbour_is_near(prob, {}, np.array([1000.0, 0.0, 80e3, 0.0]))


def test_low_speed_neighbours_are_near_for_the_maximum_by_energy_only():
    """At 80 km a 10 and a 100 m/s entry differ by 0.6 % in specific energy (g h ~ 775 kJ/kg against
    V^2/2 = 0.05 / 5 kJ/kg): near for a maximum (same longest glide), not for a minimum (speed ratio
    10); 1000 m/s (+63 % energy) is near for a maximum from 100 m/s, 5000 m/s (10x more than 1000 m/s)
    never."""
    from envelope.downrange.guess import NEAR_ENERGY_RATIO, neighbour_is_near, specific_energy

    prob = problems.get_problem(aerokit.load_vehicle("shuttle"), solver_settings("shuttle", n_elements=4),
                                LinearCoefficients(flap_groups=("elevon_inboard", "elevon_outboard")))
    arrays = {"V": np.array([10.0, 200.0]), "gamma": np.array([math.radians(-30.0), 0.0]),
              "h": np.array([80e3, 0.0])}
    e10, e100 = specific_energy(prob, 10.0, 80e3), specific_energy(prob, 100.0, 80e3)
    # g h (R / (R + h)) with g = mu / R^2: the potential part of the energy at 80 km
    mu, R = prob.settings.planet_mu, prob.settings.planet_radius
    assert e10 == pytest.approx(50.0 + mu / R**2 * 80e3 * R / (R + 80e3), rel=1e-12)
    assert 1.0 < e100 / e10 < 1.01
    assert 1.6 < specific_energy(prob, 1000.0, 80e3) / e100 < NEAR_ENERGY_RATIO
    assert specific_energy(prob, 5000.0, 80e3) / specific_energy(prob, 1000.0, 80e3) > 10.0
    x100 = np.array([100.0, math.radians(-30.0), 80e3, 0.0])
    assert neighbour_is_near(prob, arrays, x100, "max")
    assert not neighbour_is_near(prob, arrays, x100, "min")
    assert not neighbour_is_near(prob, arrays, np.array([100.0, math.radians(-60.0), 80e3, 0.0]), "max")
    assert not neighbour_is_near(prob, arrays, np.array([5000.0, math.radians(-30.0), 80e3, 0.0]), "max")
    a100 = dict(arrays, V=np.array([100.0, 200.0]))
    assert neighbour_is_near(prob, a100, np.array([1000.0, math.radians(-30.0), 80e3, 0.0]), "max")
    assert not neighbour_is_near(prob, a100, np.array([1000.0, math.radians(-30.0), 80e3, 0.0]), "min")
    a1000 = dict(arrays, V=np.array([1000.0, 200.0]))
    assert not neighbour_is_near(prob, a1000, np.array([5000.0, math.radians(-30.0), 80e3, 0.0]), "max")


def test_mesh_fallbacks_keep_the_best_verified_attempt(monkeypatch):
    """When the first mesh gives no verified answer, each fallback mesh is solved; the best verified
    downrange wins, the work of every attempt is counted and each attempt is recorded."""
    from envelope.downrange.solve import Attempt
    from envelope.solution import Solution

    calls = []

    def fake(self, verify):
        ends = self.settings.mesh_cluster_ends
        calls.append(ends)
        ok = ends != "both"
        return Solution(status="converged" if ok else "failed", reason="IPOPT Solve_Succeeded; verified" if ok else
                        "IPOPT Solve_Succeeded but verification failed: path", downrange_deg=1.0 + len(calls),
                        iterations=100, solve_seconds=2.0, verification={"passed": ok, "mesh_cluster_ends": ends},
                        **self.base)
    monkeypatch.setattr(Attempt, "run", fake)
    sol = solve_downrange("shuttle", 1000.0, -30.0, 80e3, "min",
                          settings={"mesh_fallbacks": [["touchdown", 0.0], ["touchdown", 0.3]], "portfolio": ["descent"]})
    assert calls == ["both", "touchdown", "touchdown"]
    assert sol.converged and sol.downrange_deg == 3.0  # the smaller verified minimum (2.0 failed)
    assert sol.iterations == 300 and sol.solve_seconds == 6.0
    assert [a["status"] for a in sol.verification["mesh_attempts"]] == ["failed", "converged", "converged"]
    assert sol.settings["mesh_cluster_ends"] == "both"  # the requested settings, as the store keys them


def test_refine_on_failure_refines_exactly_when_the_first_mesh_fails_its_verification():
    """settings refine="on-failure" (the contract, not one solver path): the answer is refined if and only
    if the first mesh's answer failed its verification, the failed checks are named, and the first mesh's
    collocation residual is finite and recorded either way; a bad value is refused by name.

    Regression (issue 16): the test pinned the residual of one unrefined local optimum of the 1000 m/s
    -60 deg minimum (0.067 on one machine, 13.3 on another).  The glider maximum used here is stable to
    1e-5 across meshes and starts (docs/optimal-control.md)."""
    n = solver_settings("shuttle")["n_elements"]
    s = solve_downrange(unlimited_shuttle(), 1000.0, -60.0, 80e3, "max", settings={"refine": "on-failure"})
    assert s.converged, s.reason
    ref = s.verification["refinement"]
    assert ref and ref[0]["n_elements"] == n and math.isfinite(ref[0]["max_error"]) and ref[0]["max_error"] >= 0.0
    if "refined_after_failed" in s.verification:        # the first mesh failed: refined, failure named
        assert set(s.verification["refined_after_failed"]) <= {"feasibility", "bellman", "path"}
        assert s.verification["refined_after_failed"] and len(ref) > 1
    else:                                               # the first mesh verified: nothing refined
        assert len(ref) == 1 and ref[0]["refined"] is False and len(s.verification["mesh"]) == n + 1
    with pytest.raises(ValueError, match="refine"):
        solver_settings("shuttle", refine="sometimes")


def test_a_retried_refinement_solve_counts_both_attempts(monkeypatch):
    """Regression: when the multiplier-transfer start failed and the refined mesh was solved again from
    the primal guess, the iterations of both attempts were counted but only the second one's time."""
    import dataclasses

    from envelope.downrange.guess import simulated_guess

    prob = problems.get_problem(unlimited_shuttle(), solver_settings(unlimited_shuttle(), n_elements=8,
                                refine_rounds=1), LinearCoefficients(flap_groups=("elevon_inboard", "elevon_outboard")))
    x0 = prob.entry_state(1000.0, math.radians(-30.0), 80e3)
    params = prob.parameters(x0, "max", 90e3)
    res = prob.solve(params, simulated_guess(prob, x0))
    assert res.success
    real = prob.solve

    def flaky(p, guess, transcription=None, warm_duals=None, **kw):
        r = real(p, guess, transcription, warm_duals, **kw)
        if warm_duals:  # the transferred-multiplier attempt "fails" after 7 iterations and 5 s
            return dataclasses.replace(r, success=False, status="Restoration_Failed", iterations=7, solve_seconds=5.0)
        return r
    monkeypatch.setattr(prob, "solve", flaky)
    _, _, history = prob.refine(params, res)
    assert history[0]["status"] == "Solve_Succeeded"
    assert history[0]["iterations"] >= 7 + 1 and history[0]["solve_seconds"] >= 5.0

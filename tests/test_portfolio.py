"""The portfolio of starts (``envelope.downrange.portfolio``, ``guess_families``; issue 14 item 1):
the answer is the best verified start, every start is recorded, starts share the built NLP, and each
guess family is a physical descent from the entry state to the touchdown state."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import aerokit
from envelope.aero.analytic import LinearCoefficients
from envelope.downrange import problems, solve_downrange, solver_settings
from envelope.downrange.guess_families import FAMILIES, family_guess
from envelope.downrange.portfolio import OPTIMA_RTOL, distinct_optima
from envelope.downrange.solve import Attempt
from envelope.solution import Solution
from solve_options import unlimited

#: What the stand-in Attempt of the selection tests answers per start: (status, downrange [deg]).
ANSWERS = {"neighbour": ("converged", 2.0), "descent": ("converged", 1.0), "glide-then-burn": ("converged", 3.0),
           "boost-glide": ("converged", 3.0), "burn-early": ("failed", 9.0), "mesh": ("converged", 2.5)}


def test_portfolio_defaults_per_kind_and_bad_entries_are_named():
    assert solver_settings("ariane-lfbb")["portfolio"][0] == "descent"
    assert {n.partition("@")[0] for n in solver_settings("shuttle")["portfolio"]} <= set(FAMILIES["glider"])
    assert solver_settings("shuttle", portfolio=["best-ld", "mesh"])["portfolio"] == ["best-ld", "mesh"]
    for bad in (["boost-glide"], ["descent", "descent"], "descent", [3], ["descent@longest"]):  # a booster family for the glider, ...
        with pytest.raises(ValueError, match="portfolio") as err:
            solver_settings("shuttle", portfolio=bad)
        assert "\n" not in str(err.value)


@pytest.fixture
def stand_in_attempts(monkeypatch):
    """Attempt.run replaced by ANSWERS (no IPOPT); the labels of the runs, in order."""
    calls = []

    def run(self, verify):
        label = getattr(self, "start_label", "mesh")
        calls.append(label)
        status, dr = ANSWERS[label]
        return Solution(status=status, reason=label, downrange_deg=dr, iterations=10, solve_seconds=1.0,
                        verification={"passed": status == "converged"}, **self.base)

    monkeypatch.setattr(Attempt, "run", run)
    return calls


def test_the_answer_is_at_least_as_good_as_every_verified_start_and_all_are_recorded(stand_in_attempts):
    names = ["descent", "glide-then-burn", "boost-glide", "burn-early", "mesh"]
    guess = {"t": np.array([0.0, 1.0])}  # any arrays: the stand-in does not read them
    for objective in ("max", "min"):
        stand_in_attempts.clear()
        sol = solve_downrange("ariane-lfbb", 1000.0, -30.0, 80e3, objective, guess=guess,
                              settings={"portfolio": names})
        p = sol.verification["portfolio"]
        assert stand_in_attempts == ["neighbour"] + names  # a fixed order: neighbour first, then the setting's
        assert [s["start"] for s in p["starts"]] == ["neighbour"] + names
        verified = [s["downrange_deg"] for s in p["starts"] if s["status"] == "converged"]
        sign = 1.0 if objective == "max" else -1.0
        assert sol.converged and all(sign * sol.downrange_deg >= sign * d for d in verified)
        assert p["best_start"] == ("glide-then-burn" if objective == "max" else "descent")  # a tie keeps the earlier
        assert p["optima_deg"] == [1.0, 2.0, 2.5, 3.0] and p["spread"] == pytest.approx(2.0 / abs(sol.downrange_deg))
        assert sol.iterations == 10 * 6 and sol.solve_seconds == 6.0  # the work of every start
        assert sol.settings == solver_settings("ariane-lfbb", portfolio=names)  # the requested settings


def test_a_start_qualified_by_an_objective_runs_for_that_objective_only(stand_in_attempts):
    names = ["descent", "glide-then-burn@max", "mesh@min"]
    for objective, expected in (("max", ["descent", "glide-then-burn"]), ("min", ["descent", "mesh"])):
        stand_in_attempts.clear()
        sol = solve_downrange("ariane-lfbb", 1000.0, -30.0, 80e3, objective, settings={"portfolio": names})
        assert stand_in_attempts == expected
        assert [s["start"] for s in sol.verification["portfolio"]["starts"]] == expected


def test_without_verification_one_start_is_solved(stand_in_attempts):
    solve_downrange("ariane-lfbb", 1000.0, -30.0, 80e3, "max", verify=False)
    assert stand_in_attempts == ["descent"]


def _ipopt_answers(monkeypatch, answers: dict):
    """Attempt.run replaced: ``answers[label]`` is "infeasible" (IPOPT's local infeasibility, no
    trajectory, the binding limit recorded as Attempt records it) or a verified downrange [deg]; the
    (label, expect_infeasible) of the runs, in order."""
    calls = []

    def run(self, verify):
        label = getattr(self, "start_label", "mesh")
        calls.append((label, getattr(self, "expect_infeasible", False)))
        a = answers[label]
        if a == "infeasible":
            ver = {"attempts": [{"guess": label, "status": "Infeasible_Problem_Detected", "iterations": 7,
                                 "solve_seconds": 1.0}], "binding": "load_factor+dynamic_pressure",
                   "largest_violations": [{"constraint": "V_final", "violation": 3.0}]}
            return Solution(status="failed", reason="IPOPT did not converge", iterations=7, solve_seconds=1.0,
                            verification=ver, **self.base)
        return Solution(status="converged", reason=label, downrange_deg=a, iterations=10, solve_seconds=1.0,
                        arrays={"t": np.array([0.0, 1.0])}, verification={"passed": True}, **self.base)

    monkeypatch.setattr(Attempt, "run", run)
    return calls


def test_two_starts_ending_infeasible_confirm_each_other_and_name_the_binding_limit(monkeypatch):
    """Issue 13 item 5 with the portfolio: the starts are each other's second start; a confirmed
    infeasibility is "infeasible" naming the limit, and no fallback mesh is tried (another mesh does
    not cure it) nor the confirming start."""
    calls = _ipopt_answers(monkeypatch, {"descent": "infeasible", "high-drag": "infeasible", "mesh": 1.0})
    sol = solve_downrange("shuttle", 1000.0, -30.0, 80e3, "min", settings={"portfolio": ["descent", "high-drag"]})
    assert [c for c, _ in calls] == ["descent", "high-drag"]
    assert sol.status == "infeasible" and sol.downrange_deg is None
    assert sol.reason.startswith("load_factor+dynamic_pressure: IPOPT reports local infeasibility from 2 different")
    assert sol.verification["binding"] == "load_factor+dynamic_pressure" and sol.iterations == 14


@pytest.mark.parametrize("confirming, status", [("infeasible", "infeasible"), (4.0, "converged")])
def test_a_lone_start_ending_infeasible_is_confirmed_or_refuted_by_the_alternative_descent(monkeypatch, confirming,
                                                                                            status):
    """A portfolio of one start: its local infeasibility needs a second, different start (the alternative
    descent, solved expecting infeasibility), which either confirms it or finds the answer."""
    calls = _ipopt_answers(monkeypatch, {"descent": "infeasible", "alternative descent": confirming})
    sol = solve_downrange("shuttle", 1000.0, -30.0, 80e3, "max", settings={"portfolio": ["descent"],
                                                                           "mesh_fallbacks": []})
    assert calls == [("descent", False), ("alternative descent", True)]
    assert sol.status == status, sol.reason
    if status == "infeasible":
        assert "from 2 different starts" in sol.reason and "alternative descent" in sol.reason
    else:
        assert sol.downrange_deg == 4.0 and sol.verification["portfolio"]["best_start"] == "alternative descent"


def test_settings_that_choose_the_starts_share_one_built_nlp():
    """Regression: the portfolio's starts solve the NLP built with an empty portfolio, so a
    ``problem_for`` or ``verify_solution`` with the default settings built a second, identical NLP.
    The portfolio and the fallback meshes choose solves, not the NLP: one cache key; the mesh does not."""
    from envelope.downrange.settings import SolverSettings

    v = aerokit.load_vehicle("ariane-lfbb")
    aero = LinearCoefficients()
    key = problems.ProblemCache.key
    same = {key(v, SolverSettings.for_vehicle(v, **o), aero)
            for o in ({}, {"portfolio": ["descent"]}, {"portfolio": []}, {"mesh_fallbacks": []})}
    assert len(same) == 1
    assert key(v, SolverSettings.for_vehicle(v, n_elements=7), aero) not in same


@given(st.lists(st.floats(-1e3, 1e3), max_size=30))
def test_distinct_optima_merge_only_answers_within_the_tolerance(values):
    out = distinct_optima(values)
    assert out == sorted(out) and set(out) <= set(values)
    for a, b in zip(out, out[1:]):
        assert b - a > OPTIMA_RTOL * max(abs(a), abs(b), 1e-12)
    for x in values:  # each answer is one of the optima or within the tolerance chain of one
        assert any(abs(x - o) <= OPTIMA_RTOL * max(abs(x), abs(o), 1e-12) * len(values) for o in out)


def _check_descent(prob, g, x0, touchdown: dict):
    t = np.asarray(g.t)
    assert t[0] == 0.0 and np.all(np.diff(t) >= 0.0) and g.t_final == pytest.approx(t[-1])
    lo, hi = prob.settings.t_final_bounds
    assert lo <= g.t_final <= hi
    for i, n in enumerate(prob.phys_state_names):
        assert g.states[n][0] == pytest.approx(x0[i], abs=1e-9), n  # from the entry state
    for n, value in touchdown.items():
        assert g.states[n][-1] == pytest.approx(value, abs=1e-6), n  # to the touchdown state
    assert np.all(np.asarray(g.states["h"]) >= -1e-6)
    assert all(np.isfinite(np.asarray(v)).all() for v in list(g.states.values()) + list(g.controls.values()))


def test_every_booster_family_descends_from_the_entry_to_the_vertical_touchdown():
    v = aerokit.load_vehicle("ariane-lfbb")
    prob = problems.problem_for(v)
    for v0, gamma0 in ((100.0, -30.0), (1000.0, -60.0), (3000.0, 0.0)):
        x0 = prob.entry_state(v0, math.radians(gamma0), 80e3)
        for fam in FAMILIES["booster"]:
            g = family_guess(prob, x0, fam)
            assert g is not None, fam
            _check_descent(prob, g, x0, {"h": 0.0, "u": 0.0, "w": -v.landing.speed})
            m = np.asarray(g.states["m"])
            assert np.all(np.diff(m) <= 1e-9) and m[-1] >= v.mass.structural_mass - 1e-6  # propellant only burns
        assert family_guess(prob, x0, "best-ld") is None  # a glider family does not apply


def test_every_glider_family_descends_from_the_entry_to_the_landing_speed_on_the_ground():
    v = aerokit.load_vehicle("shuttle")
    aero = LinearCoefficients(flap_groups=("elevon_inboard", "elevon_outboard"))
    prob = problems.get_problem(v, solver_settings("shuttle", n_elements=4), aero)
    x0 = prob.entry_state(1000.0, math.radians(-30.0), 80e3)
    for fam in FAMILIES["glider"]:
        g = family_guess(prob, x0, fam)
        assert g is not None, fam
        _check_descent(prob, g, x0, {"h": 0.0, "V": v.landing.speed})
    assert family_guess(prob, x0, "boost-glide") is None


@pytest.mark.slow
def test_a_real_portfolio_beats_or_equals_each_start_and_builds_at_most_once():
    """ariane-lfbb 1000 m/s -30 deg max with two starts: the NLP is built at most once (the second
    start re-solves it), the answer is verified and at least each verified start's answer.  Its limits
    off: with them on, this maximum fails its verification from the descent (load factor and glide
    slope on the replay; tests/test_replay.py), and the subject here is the portfolio."""
    booster = unlimited("ariane-lfbb")
    builds = problems.cache.builds
    sol = solve_downrange(booster, 1000.0, -30.0, 80e3, "max", settings={"portfolio": ["descent", "boost-glide"]})
    assert problems.cache.builds <= builds + 1
    p = sol.verification["portfolio"]
    assert [s["start"] for s in p["starts"]] == ["descent", "boost-glide"]
    verified = [s["downrange_deg"] for s in p["starts"] if s["status"] == "converged"]
    assert sol.converged and verified and sol.downrange_deg >= max(verified)
    # determinism of a repeated call: tests/test_determinism.py (on the glider, whose solves are cheaper)

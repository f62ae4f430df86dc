"""Physical consistency checks of an envelope (``envelope.consistency``, issue 14 item 3): each bound
flags a constructed envelope that breaks it and passes one that keeps it; the report shows them."""

from __future__ import annotations

import math

from envelope import consistency
from envelope.consistency import NEAR_REST_RTOL, check, extra_starts, failures
from envelope.region import Envelope
from envelope.report import best_answers_markdown
from envelope.solution import Solution

RADIUS = 6.36e6


def _sol(v0, gamma0, objective, km, status="converged", h0=80e3):
    return Solution(vehicle="x", v0=v0, gamma0_deg=gamma0, h0=h0, objective=objective, status=status,
                    downrange_deg=math.degrees(km * 1e3 / RADIUS), planet_radius=RADIUS, vehicle_hash="h",
                    verification={"passed": status == "converged"})


def _consistent() -> list[Solution]:
    sols = []
    for g in (0.0, -30.0, -90.0):
        sols += [_sol(10.0, g, "max", 320.0 - 0.1 * abs(g) / 90.0), _sol(10.0, g, "min", 5.0)]
        sols += [_sol(100.0, g, "max", 321.0), _sol(100.0, g, "min", 6.0)]
    return sols


def test_a_consistent_envelope_passes_every_check():
    found = check(_consistent())
    assert found and not failures(found)
    assert {f.check for f in found} == {"order", "near-rest", "vertical-energy"}


def test_a_maximum_below_its_minimum_is_flagged_and_both_are_re_solved_from_each_other():
    sols = _consistent() + [_sol(1000.0, -30.0, "max", 40.0), _sol(1000.0, -30.0, "min", 45.0)]
    bad = failures(check(sols))
    assert [f.check for f in bad] == ["order"]
    mx, mn = (1000.0, -30.0, 80e3, "max"), (1000.0, -30.0, 80e3, "min")
    assert set(extra_starts(bad)) == {(mx, mn), (mn, mx)}


def test_near_rest_maxima_more_than_the_tolerance_apart_are_flagged():
    sols = [s for s in _consistent() if not (s.v0 == 10.0 and s.gamma0_deg == -90.0 and s.objective == "max")]
    low = 320.0 * (1.0 - 2.0 * NEAR_REST_RTOL)
    sols.append(_sol(10.0, -90.0, "max", low))
    bad = failures(check(sols))
    assert {f.check for f in bad} == {"near-rest", "vertical-energy"} or {f.check for f in bad} == {"near-rest"}
    near = [f for f in bad if f.check == "near-rest"]
    assert [f.worse for f in near] == [(10.0, -90.0, 80e3, "max")]
    assert near[0].better[0] == 10.0 and near[0].better_km > low


def test_a_faster_vertical_entry_that_reaches_less_is_flagged():
    sols = [s for s in _consistent() if not (s.v0 == 100.0 and s.gamma0_deg == -90.0 and s.objective == "max")]
    sols.append(_sol(100.0, -90.0, "max", 313.3))  # issue 14: 313.3 km against 322.3 km at 10 m/s
    bad = failures(check(sols))
    assert [(f.check, f.worse[0], f.better[0]) for f in bad] == [("vertical-energy", 100.0, 10.0)]


def test_unverified_answers_are_not_compared():
    sols = _consistent() + [_sol(1000.0, 0.0, "max", 1.0, status="failed"), _sol(1000.0, 0.0, "min", 50.0)]
    assert not failures(check(sols))


def test_the_report_lists_the_checks_and_their_failures():
    sols = _consistent() + [_sol(1000.0, -30.0, "max", 40.0), _sol(1000.0, -30.0, "min", 45.0)]
    text = "\n".join(best_answers_markdown(Envelope(vehicle="x", solutions=sols)))
    assert "`order`: 7 comparison(s), 1 failed" in text and "1000 m/s -30 deg max 40.00 km < 44.50 km" in text
    assert "`near-rest`" in text and "`vertical-energy`" in text
    assert consistency.summary_markdown([]) == ["- no two cases to compare"]

"""The continuation start of the portfolio (issue 14; envelope.downrange.portfolio.ContinuationAttempt).

The booster's 1000 m/s maxima found from the simulated descent are shorter than those continued from
the 100 m/s maximum (docs/optimal-control.md, "Portfolio of starts": 1000 m/s -30 deg, limits off,
495 km from the descent, 522.6 km continued).  The contract tested here: the continuation is a portfolio
entry for both vehicle kinds and in the booster's default for maxima; it applies where the low-speed
entry is near in specific energy (the neighbour rule of ``guess``) and not otherwise; a solve records it
in ``verification["portfolio"]`` and ``verification["continuation"]``, its low-speed stage is the plain
simulated-descent solve of the 100 m/s entry (deterministic: the same numbers), and on the 1000 m/s
case it finds at least the descent start's maximum.  The booster flies with its limits off
(tests/solve_options.py): the subject is the start, not the limits.
"""

from __future__ import annotations

import pytest

from envelope.downrange import solve_downrange, solver_settings
from envelope.downrange.portfolio import CONTINUATION_START, continuation_speed
from envelope.downrange.solve import Entry
from envelope.planet import EARTH
from solve_options import unlimited

BOOSTER = "ariane-lfbb"
H0 = 80e3


@pytest.fixture(scope="module")
def booster():
    return unlimited(BOOSTER)


def test_continuation_is_a_portfolio_entry_of_both_kinds_and_the_booster_default_for_maxima():
    for vehicle in (BOOSTER, "shuttle"):
        assert solver_settings(vehicle, portfolio=["descent", "continuation@max"])["portfolio"] == [
            "descent", "continuation@max"]
    assert f"{CONTINUATION_START}@max" in solver_settings(BOOSTER)["portfolio"]
    assert not any(p.startswith(CONTINUATION_START) for p in solver_settings("shuttle")["portfolio"])
    with pytest.raises(ValueError, match="portfolio"):
        solver_settings(BOOSTER, portfolio=["continuation@sideways"])


def test_continuation_applies_only_from_a_slower_entry_near_in_energy():
    at = [continuation_speed(EARTH, Entry(v0, -30.0, H0, "max")) for v0 in (100.0, 199.0, 200.0, 1000.0, 5000.0)]
    # 100 m/s is no continuation of itself, 199 m/s too close to it; 5000 m/s has 10x its energy at 80 km
    assert at == [None, None, 100.0, 100.0, None]
    # the same speed at 30 km: the 100 m/s entry has under half the energy above the landing site
    assert continuation_speed(EARTH, Entry(1000.0, -30.0, 30e3, "max")) is None
    # deterministic: a pure function of the entry
    assert continuation_speed(EARTH, Entry(1000.0, -30.0, H0, "max")) == at[3]


@pytest.fixture(scope="module")
def continued(booster):
    return solve_downrange(booster, 1000.0, -30.0, H0, "max", settings={"portfolio": ["descent", "continuation"]})


@pytest.mark.slow
def test_continuation_start_is_recorded_and_at_least_as_long_as_the_descent(continued):
    assert continued.converged
    starts = {s["start"]: s for s in continued.verification["portfolio"]["starts"]}
    assert list(starts) == ["descent", CONTINUATION_START]
    cont, descent = starts[CONTINUATION_START], starts["descent"]
    assert cont["status"] == "converged" and descent["status"] == "converged"
    assert cont["continuation"]["from_v0"] == 100.0 and cont["continuation"]["iterations"] > 0
    # measured 4.71 against 4.46 deg (docs/optimal-control.md); asserted: not shorter than the descent's
    assert cont["downrange_deg"] >= descent["downrange_deg"] * (1.0 - 1e-3)
    # the answer is the best verified start, and the portfolio's work includes the low-speed stage
    assert continued.downrange_deg == max(cont["downrange_deg"], descent["downrange_deg"])
    assert continued.iterations == sum(s["iterations"] for s in starts.values())
    assert cont["iterations"] > cont["continuation"]["iterations"]


@pytest.mark.slow
def test_low_speed_stage_is_the_plain_descent_solve_of_the_slower_entry(booster, continued):
    """Deterministic and honest about its first stage: the 100 m/s trajectory it continues from is the
    unverified single-start solve of that entry (same cached NLP, same start, same numbers)."""
    low = solve_downrange(booster, 100.0, -30.0, H0, "max", settings={"portfolio": ["descent"]}, verify=False)
    record = next(s["continuation"] for s in continued.verification["portfolio"]["starts"]
                  if s["start"] == CONTINUATION_START)
    assert low.downrange_deg == pytest.approx(record["downrange_deg"], rel=1e-9)
    assert low.iterations == record["iterations"]

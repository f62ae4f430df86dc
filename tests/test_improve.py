"""The sweep's improvement pass to a fixed point (``envelope.improve``, issue 14 item 2): contracts, with
the two-optima stand-in of ``tests/landscape_solver.py`` in place of IPOPT."""

from __future__ import annotations

import pytest

import landscape_solver as ls
from envelope.improve import Improvement, better, neighbour_pairs, summary_markdown
from envelope.solution import Solution
from envelope.sweep import generate

GRID = dict(v0=[100.0, 1000.0, 3000.0], gamma0_deg=[0.0, -30.0], h0=80e3, objectives=("min", "max"))


def _sweep(tmp_path, name="s", **kw):
    return generate("ariane-lfbb", **{**GRID, **kw}, store=tmp_path / f"{name}.sqlite", workers=1, progress=False,
                    solver=ls.landscape_solve)


def _answers(env) -> dict:
    return {(s.v0, s.gamma0_deg, s.h0, s.objective): s.downrange_deg for s in env.solutions}


@pytest.fixture(autouse=True)
def _fresh_counts(monkeypatch):
    monkeypatch.setitem(ls.CALLS, "n", 0)
    monkeypatch.setitem(ls.STOP, "at", None)


def test_neighbours_are_the_nearest_states_along_each_axis_with_the_same_objective():
    cases = [(v, g, 80e3, o) for v in (10.0, 100.0, 1000.0) for g in (0.0, -30.0) for o in ("min", "max")]
    pairs = set(neighbour_pairs(cases))
    assert ((100.0, 0.0, 80e3, "max"), (10.0, 0.0, 80e3, "max")) in pairs
    assert ((100.0, 0.0, 80e3, "max"), (1000.0, 0.0, 80e3, "max")) in pairs
    assert ((100.0, 0.0, 80e3, "max"), (100.0, -30.0, 80e3, "max")) in pairs
    assert ((10.0, 0.0, 80e3, "max"), (1000.0, 0.0, 80e3, "max")) not in pairs  # not the nearest
    assert all(a[3] == b[3] and a != b for a, b in pairs)
    assert all((b, a) in pairs for a, b in pairs)  # symmetric


def test_a_better_answer_is_verified_and_beyond_the_tolerance_in_the_objective_s_sense():
    def sol(obj, dr, status="converged"):
        return Solution(vehicle="x", v0=1.0, gamma0_deg=0.0, h0=1.0, objective=obj, status=status, downrange_deg=dr)

    assert better(sol("max", 1.01), sol("max", 1.0), 1e-3) and not better(sol("max", 1.0005), sol("max", 1.0), 1e-3)
    assert better(sol("min", 0.99), sol("min", 1.0), 1e-3) and not better(sol("min", 1.01), sol("min", 1.0), 1e-3)
    assert not better(sol("max", 2.0, "failed"), sol("max", 1.0), 1e-3)
    assert better(sol("max", 0.5), sol("max", None, "failed"), 1e-3)  # anything verified beats no answer


def test_the_improvement_pass_lifts_trapped_cases_to_the_optimum_their_neighbours_lead_to(tmp_path):
    plain = _sweep(tmp_path, "plain", improve=False)
    trapped = {c for c, dr in _answers(plain).items() if dr != pytest.approx(ls.optimum_deg(*c))}
    assert trapped and all(c[1] == ls.TRAP["gamma0_deg"] for c in trapped)  # the stand-in's trap, as set up
    env = _sweep(tmp_path, "better", improve=True)
    for c, dr in _answers(env).items():
        assert dr == pytest.approx(ls.optimum_deg(*c), rel=1e-12), c
    text = "\n".join(summary_markdown(env.solutions))
    assert f"{len(trapped)} case(s) improved" in text and "+11.11 %" in text and "+9.09 %" in text


def test_a_second_improvement_pass_changes_nothing_and_solves_nothing(tmp_path):
    first = _sweep(tmp_path, improve=True)
    calls = ls.CALLS["n"]
    again = _sweep(tmp_path, improve=True)
    assert ls.CALLS["n"] == calls and again.solved_now == 0
    assert _answers(again) == _answers(first)
    assert [s.verification["improvement"] for s in sorted(again.solutions, key=lambda s: (s.v0, s.gamma0_deg, s.objective))] \
        == [s.verification["improvement"] for s in sorted(first.solutions, key=lambda s: (s.v0, s.gamma0_deg, s.objective))]


def test_an_interrupted_improvement_pass_resumes_to_the_same_fixed_point(tmp_path, monkeypatch):
    whole = _sweep(tmp_path, "whole", improve=True)
    n_grid = 2 * len(GRID["v0"]) * len(GRID["gamma0_deg"])
    monkeypatch.setitem(ls.CALLS, "n", 0)
    monkeypatch.setitem(ls.STOP, "at", n_grid + 3)  # a Ctrl-C during the first pass
    with pytest.raises(KeyboardInterrupt):
        _sweep(tmp_path, "cut", improve=True)
    monkeypatch.setitem(ls.STOP, "at", None)
    resumed = _sweep(tmp_path, "cut", improve=True)
    assert _answers(resumed) == _answers(whole) and resumed.solved_now == 0


def test_improvement_settings_are_checked_by_name():
    assert Improvement.of(None) is None and Improvement.of(False) is None
    assert Improvement.of(True) == Improvement() and Improvement.of({"rtol": 0.01}).rtol == 0.01
    for bad in ({"rtol": 2.0}, {"passes": 3}, {"max_passes": 0}, "yes"):
        with pytest.raises(ValueError, match="improve"):
            Improvement.of(bad)

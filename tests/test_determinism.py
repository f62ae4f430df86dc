"""Determinism (issue 14 item 4): the same call gives the same answer, and a case solved alone agrees
with the same case in ``generate`` (portfolio, continuation, improvement pass) within 0.5 %."""

from __future__ import annotations

import pytest

from envelope.downrange import solve_downrange
from envelope.sweep import generate
from solve_options import unlimited_shuttle

#: Issue 14: a case alone and in a sweep agree within this (relative).
ALONE_VS_SWEEP_RTOL = 0.005


@pytest.mark.slow
def test_a_case_alone_twice_and_in_a_sweep_give_the_same_answer(tmp_path):
    """shuttle maxima at 1000 m/s, -30 and -60 deg (small grid; the glider maxima are the cases the
    issue asks to keep stable; its limits off: these entries cannot land within them,
    tests/solve_options.py): two plain calls agree to 1e-9, the sweep with its improvement pass within
    0.5 % of the plain call."""
    env = generate(unlimited_shuttle(), v0=[1000.0], gamma0_deg=[-30.0, -60.0], objectives=("max",),
                   store=tmp_path / "d.sqlite", workers=1, progress=False, improve=True)
    for s in env.solutions:
        alone = solve_downrange(unlimited_shuttle(), s.v0, s.gamma0_deg, s.h0, s.objective)
        again = solve_downrange(unlimited_shuttle(), s.v0, s.gamma0_deg, s.h0, s.objective)
        assert alone.converged and s.converged
        assert again.downrange_deg == pytest.approx(alone.downrange_deg, rel=1e-9)
        assert s.downrange_deg == pytest.approx(alone.downrange_deg, rel=ALONE_VS_SWEEP_RTOL)
        assert "improvement" in s.verification  # the sweep's pass looked at it

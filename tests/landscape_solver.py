"""A stand-in solver with two local optima per case, for the tests of the improvement pass (issue 14).

``landscape_solve`` is called like ``envelope.solve_downrange``.  Its true optimum is the stand-in range
of ``quick_solver`` (maximum: the drag-free range; minimum: half of it).  Cases in a *trap*
(``TRAP["gamma0_deg"]``) answer from a worse local optimum (``TRAP_FACTOR`` off: a shorter maximum, a
longer minimum) unless continued from an untrapped neighbour at another entry angle -- as the booster's
1000 m/s maxima, which continuation from other answers lifts by 10 %.  So a sweep's chains along v0 at
the trapped angle stay trapped, and the improvement pass across angles frees them.  The answer's arrays
carry the mark (``trapped``, ``gamma0_deg``), so a sweep passes it along with the trajectory.  ``CALLS`` counts the calls of this process; when ``STOP["at"]``
is set, the call with that number raises KeyboardInterrupt (an interrupted sweep).
"""

from __future__ import annotations

import math

import numpy as np

from envelope.solution import Solution
from quick_solver import ballistic_range_m

TRAP = {"gamma0_deg": -30.0}
TRAP_FACTOR = 0.1
CALLS = {"n": 0}
STOP = {"at": None}
RADIUS = 6.36e6


def optimum_deg(v0: float, gamma0_deg: float, h0: float, objective: str) -> float:
    """The stand-in's true optimum [deg]."""
    return math.degrees((1.0 if objective == "max" else 0.5) * ballistic_range_m(v0, gamma0_deg, h0) / RADIUS)


def landscape_solve(vehicle, v0, gamma0_deg, h0, objective, *, guess=None, settings=None) -> Solution:
    CALLS["n"] += 1
    if STOP["at"] is not None and CALLS["n"] >= STOP["at"]:
        raise KeyboardInterrupt
    escaped = (guess is not None and float(np.asarray(guess.get("trapped", [1.0]))[0]) == 0.0
               and float(np.asarray(guess.get("gamma0_deg", [gamma0_deg]))[0]) != gamma0_deg)
    trapped = gamma0_deg == TRAP["gamma0_deg"] and not escaped
    best = optimum_deg(v0, gamma0_deg, h0, objective)
    worse = 1.0 - TRAP_FACTOR if objective == "max" else 1.0 + TRAP_FACTOR
    dr = best * (worse if trapped else 1.0)
    t = np.linspace(0.0, 100.0, 5)
    return Solution(vehicle=vehicle.name, v0=float(v0), gamma0_deg=float(gamma0_deg), h0=float(h0), objective=objective,
                    status="converged", downrange_deg=dr, tf=100.0, vehicle_hash=vehicle.hash, iterations=10,
                    solve_seconds=0.01, settings=dict(settings or {}), verification={"passed": True},
                    arrays={"t": t, "h": np.linspace(h0, 0.0, 5), "theta": np.radians(dr) * t / 100.0,
                            "trapped": np.full(5, 1.0 if trapped else 0.0), "gamma0_deg": np.full(5, gamma0_deg)})

"""The shuttle flies, within its built-in limits, from the entry states of the demo (docs/results/shuttle-flyable.md).

The thesis grid's 80 km states at 10-1000 m/s are all infeasible for the limited shuttle (docs/results/limits.md);
the demo's grid must show a flyable envelope for each reference vehicle, so its states are ones the map found
flyable: a TAEM-like state, low, slow and shallow.
"""

from __future__ import annotations

import math

import pytest

import aerokit
from envelope.atmosphere import get_atmosphere
from envelope.demo import DEMO_GRIDS
from envelope.downrange import solve_downrange
from envelope.downrange.precheck import precheck
from envelope.downrange.problems import aero_for
from envelope.downrange.settings import SolverSettings
from envelope.planet import Planet

#: the replay's tolerance on a limit (docs/limits.md, "In the optimiser": 1 % of the bound)
LIMIT_TOL = 1.01


def test_demo_grids_cover_every_reference_vehicle_at_valid_states():
    """Every built-in vehicle has its own demo grid, with entry states inside the allowed ranges."""
    assert set(DEMO_GRIDS) == set(aerokit.builtin_vehicles())
    for grid in DEMO_GRIDS.values():
        assert grid.v0 and grid.gamma0_deg
        assert 0.0 < grid.h0 <= 120e3
        assert all(v > 0.0 for v in grid.v0) and all(-90.0 <= g <= 0.0 for g in grid.gamma0_deg)


def test_shuttle_demo_states_pass_the_physical_precheck():
    """The limited shuttle's demo states are not ruled out before IPOPT: their dynamic pressure and heat rate
    are inside the limits at entry and the descent can be stopped within 2.5 g (the pull-out bound), while the
    thesis grid's steep 80 km, 1000 m/s state is ruled out by that same bound."""
    v = aerokit.resolve_vehicle("shuttle")
    s = SolverSettings.for_vehicle(v)
    aero, atm = aero_for(v, s), get_atmosphere(s.atmosphere)
    planet = Planet(radius=float(s.planet_radius), mu=float(s.planet_mu))
    grid = DEMO_GRIDS["shuttle"]
    for v0 in grid.v0:
        for g in grid.gamma0_deg:
            ok, reason, _ = precheck(v, aero, atm, planet, v0, grid.h0, g)
            assert ok, reason
    ok, _, numbers = precheck(v, aero, atm, planet, 1000.0, 80e3, -60.0)
    assert not ok and numbers["binding"] == "load_factor"


@pytest.mark.slow
def test_shuttle_lands_within_its_limits_from_a_demo_state():
    """A real limited solve from the demo's slowest shuttle state: converged and verified, and the replayed
    peaks inside the vehicle's limits (the relaxed dynamic pressure below 3048 m allows the landing's own
    qbar plus 5 %: docs/limits.md)."""
    grid = DEMO_GRIDS["shuttle"]
    sol = solve_downrange("shuttle", min(grid.v0), grid.gamma0_deg[0], grid.h0, "max")
    assert sol.status == "converged", sol.reason
    lim = aerokit.resolve_vehicle("shuttle").limits
    assert sol.peak_load_factor <= lim.load_factor_max * LIMIT_TOL
    assert sol.peak_heat_rate <= lim.heat_rate_max * LIMIT_TOL
    qbar_landing = 0.5 * 1.225 * 200.0**2  # the landing condition's sea-level qbar (US 1976 rho0)
    assert sol.peak_dynamic_pressure <= 1.05 * qbar_landing * LIMIT_TOL
    assert lim.alpha_min_deg - 0.1 <= sol.alpha_min_deg <= sol.alpha_max_deg <= lim.alpha_max_deg + 0.1
    assert lim.touchdown_gamma_min_deg - 0.1 <= sol.touchdown_gamma_deg <= lim.touchdown_gamma_max_deg + 0.1
    assert sol.downrange_km > grid.h0 / 1e3 / math.tan(math.radians(25.0))  # farther than the steepest glide slope

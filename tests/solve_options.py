"""Options of the real solves in tests whose subject is not the portfolio of starts or the vehicle limits.

``ONE_START``: the portfolio pinned to the simulated descent alone, through the public ``portfolio``
setting (the default portfolio solves a case 2-6 times, issue 14; tests of the formulation's contracts
need one verified answer, not the best of several; tests/test_portfolio.py tests the portfolio).

``unlimited_shuttle()``: the built-in shuttle with its ``[limits]`` off.  From the 80 km entries of the
thesis grid the Orbiter cannot pull out within 2.5 g and 375 psf (31 of 32 infeasible,
docs/results/limits.md; tests/test_flyable.py tests that), so tests of the glider formulation and of the
sweep machinery fly it without limits (and so untrimmed: ``settings.default_trim``), as main did.
"""

from __future__ import annotations

import tomllib
from importlib import resources

from aerokit.vehicle import vehicle_from_dict

#: ``settings=`` of a solve whose portfolio is the simulated descent alone
ONE_START = {"portfolio": ["descent"]}


def unlimited(name: str):
    """The built-in vehicle ``name`` with its ``[limits]`` off."""
    data = tomllib.loads(resources.files("aerokit.vehicles").joinpath(f"{name}.toml").read_text())
    data["limits"] = {"enabled": False}
    return vehicle_from_dict(data, source="test")


def unlimited_shuttle():
    """The built-in shuttle with its limits off (module docstring)."""
    return unlimited("shuttle")

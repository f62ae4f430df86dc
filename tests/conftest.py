"""Shared fixtures: built-in vehicles and tables are built once per test session."""

from __future__ import annotations

import functools
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import aerokit

# CI runs every property with at least 200 examples (issue 4); locally `HYPOTHESIS_PROFILE=dev` is quicker.
settings.register_profile("ci", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

BUILTIN = aerokit.builtin_vehicles()


@functools.lru_cache(maxsize=None)
def builtin_table(name: str):
    return aerokit.build_table(aerokit.load_vehicle(name))


@pytest.fixture(params=BUILTIN)
def builtin_name(request):
    return request.param


@pytest.fixture
def shuttle():
    return aerokit.load_vehicle("shuttle")


@pytest.fixture
def booster():
    return aerokit.load_vehicle("ariane-lfbb")


def pytest_collection_modifyitems(config, items):
    """Files with long solves (a test marked ``slow``) first, each file's tests kept together and in order.

    `make test` hands whole files to its pytest-xdist processes (``--dist loadfile``) in this order; giving
    out the long files first (the longest-processing-time-first rule) keeps one process from starting a
    several-minute file when the other has nothing left to do.  A plain one-process run is unchanged but
    for the order of the files."""
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)  # stable: order within a file kept

"""The caches of what does not depend on the flow (aerokit.cache, issue 17): a cached result is the uncached
one, bit for bit (coefficients, breakdown, drag parts and uncertainty bands); a changed vehicle or method
selection is computed afresh; every cache stays bounded."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import aerokit
import aerokit_plugins
from aerokit import Accuracy, Component, Regime
from aerokit.cache import BoundedCache, cache_stats, caching_disabled, clear_caches, memoize
from aerokit.registry import MethodRegistry
from aerokit.vehicle import vehicle_from_dict
from aerokit_plugins.body.subsonic import AllenPerkinsBody
from aerokit_plugins.high_alpha.saffell import SaffellHighAlpha

#: one or two points in every regime and regime band, attached and separated flow, flaps deflected; at
#: M 1.2-4.5 the supersonic wing's sonic-edge factor (Fig. 4.1.3.2-60a/b), past 90 deg Saffell's reversed
#: flow, at high alpha the extra parts' cross-flow drag (the shuttle's body flap and OMS pods)
MACH = np.array([0.3, 0.8, 0.95, 1.2, 2.5, 4.5, 8.0, 0.8, 1.2, 3.0, 0.5, 2.0])
ALPHA_DEG = np.array([5.0, 5.0, -8.0, 12.0, 5.0, 20.0, 40.0, 70.0, -120.0, 175.0, 100.0, -95.0])


def _deflection(vehicle) -> float:
    return 0.0 if not vehicle.flaps else 0.5 * vehicle.flaps[0].deflection_max_deg


def _arrays(p) -> dict[str, np.ndarray]:
    out = {"CL": p.CL, "CD": p.CD, "Cm": p.Cm}
    out.update({f"{c}.{k}": v for c, d in p.breakdown.items() for k, v in d.items()})
    out.update({f"drag.{k}": v for k, v in p.drag_parts.items()})
    out.update({f"band.{k}.{side}": v for k, pair in p.bands.items() for side, v in zip(("lower", "upper"), pair)})
    return out


def _point_arrays(vehicle, registry=None, methods=None) -> dict[str, np.ndarray]:
    return _arrays(aerokit.coefficients(vehicle, MACH, ALPHA_DEG, _deflection(vehicle), methods=methods,
                                        registry=registry))


def _assert_identical(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def _uncached(vehicle, registry=None, methods=None) -> dict[str, np.ndarray]:
    with caching_disabled():
        return _point_arrays(vehicle, registry, methods)


@pytest.mark.parametrize("name", ["shuttle", "ariane-lfbb"])
def test_cached_points_equal_uncached_computation(name):
    vehicle = aerokit.load_vehicle(name)
    expected = _uncached(vehicle)
    clear_caches()
    cold = _point_arrays(vehicle)  # fills the caches
    warm = _point_arrays(vehicle)  # reads them
    _assert_identical(cold, expected)
    _assert_identical(warm, expected)


def test_a_builtin_by_name_is_the_vehicle_loaded(shuttle):
    by_name = _arrays(aerokit.coefficients("shuttle", MACH, ALPHA_DEG, _deflection(shuttle)))
    by_name_again = _arrays(aerokit.coefficients("shuttle", MACH, ALPHA_DEG, _deflection(shuttle)))
    _assert_identical(by_name, _uncached(shuttle))
    _assert_identical(by_name_again, by_name)


def _table_arrays(t) -> dict[str, np.ndarray]:
    out = {k: getattr(t, k) for k in ("CL", "CD", "Cm")}
    out.update({f"{g}.{k}": v for g, d in t.increments.items() for k, v in d.items()})
    out.update({f"{c}.{k}": v for c, d in t.breakdown.items() for k, v in d.items()})
    out.update({f"drag.{k}": v for k, v in t.drag_parts.items()})
    out.update({f"band.{k}.{side}": v for k, pair in t.bands.items() for side, v in zip(("lower", "upper"), pair)})
    return out


@pytest.mark.parametrize("name", aerokit.builtin_vehicles())
def test_cached_table_equals_uncached_table(name):
    """Every built-in vehicle on the default Mach axis and flap range, alpha to +-180 deg: the table with
    warm caches (the second build) is the uncached one in every array, its bands and its provenance."""
    vehicle = aerokit.load_vehicle(name)
    grid = dict(alpha_deg=[-180.0, -120.0, -30.0, 0.0, 7.0, 60.0, 95.0, 150.0])
    with caching_disabled():
        expected = aerokit.build_table(vehicle, **grid)
    assert set(expected.bands) == {"CL", "CD", "Cm"}
    clear_caches()
    aerokit.build_table(vehicle, **grid)
    table = aerokit.build_table(name, **grid)
    _assert_identical(_table_arrays(table), _table_arrays(expected))
    assert table.provenance == expected.provenance


def _changed(data: dict, path: str, change) -> dict:
    """A deep copy of the vehicle dict with the field at ``path`` ("wing.span", "flaps.0.chord") changed."""
    out = copy.deepcopy(data)
    *head, last = path.split(".")
    node = out
    for p in head:
        node = node[int(p)] if isinstance(node, list) else node[p]
    key = int(last) if isinstance(node, list) else last
    node[key] = change(node[key])
    return out


def _scale(f: float):
    return lambda v: v * f


#: one field of every part the build-up reads, each changed a little (inside the validated ranges)
SHUTTLE_CHANGES = [
    ("body.nose_length", _scale(1.02)), ("body.diameter", _scale(1.01)), ("body.cylinder_length", _scale(1.01)),
    ("body.bluntness_diameter", _scale(1.05)), ("wing.span", _scale(1.01)), ("wing.root_chord", _scale(0.99)),
    ("wing.tip_chord", _scale(1.05)), ("wing.sweep_le_deg", lambda v: v + 1.0),
    ("wing.thickness_ratio", _scale(1.05)), ("wing.airfoil", lambda v: "biconvex"), ("wing.x_le", _scale(1.01)),
    ("wing.incidence_deg", lambda v: 1.0), ("flaps.0.chord", _scale(1.05)), ("flaps.1.chord", _scale(0.95)),
    ("flaps.0.span", _scale(0.98)),
    ("reference.S_ref", _scale(1.01)), ("reference.l_ref", _scale(1.01)), ("mass.x_cg", _scale(1.01)),
    ("aero.mach_bands.transonic_supersonic", lambda v: [v[0] - 0.05, v[1] + 0.05]),
    ("aero.alpha_band.start_deg", lambda v: v + 2.0),
    ("aero.condition.reynolds_per_meter", _scale(2.0)),
    ("surfaces.0.height", _scale(1.02)), ("surfaces.1.trailing_edge_thickness", _scale(1.1)),
    ("surfaces.1.span", _scale(1.05)),  # the body flap: also its cross-flow drag at high alpha
    ("surfaces.2.diameter", _scale(1.05)), ("surfaces.2.count", lambda v: 1), ("surfaces.2.base_diameter", _scale(0.9)),
]


@pytest.mark.parametrize("path,change", SHUTTLE_CHANGES, ids=[p for p, _ in SHUTTLE_CHANGES])
def test_a_changed_vehicle_is_computed_afresh(shuttle, path, change):
    """With every cache warm for the shuttle, a vehicle differing in one field gets the numbers of an
    uncached computation -- which differ from the shuttle's, so a stale value could not pass."""
    data = shuttle.model_dump(mode="json")
    variant = vehicle_from_dict(_changed(data, path, change), f"shuttle with {path} changed")
    assert variant.hash != shuttle.hash
    base = _point_arrays(shuttle)
    _point_arrays(shuttle)  # warm
    got = _point_arrays(variant)
    _assert_identical(got, _uncached(variant))
    assert any(not np.array_equal(got[k], base[k]) for k in ("CL", "CD", "Cm")), path


class ScaledBody(AllenPerkinsBody):
    """A second subsonic body method: the built-in one with 10 % more normal force and a wider declared
    accuracy (for selection tests: the choice changes the coefficients and the bands)."""

    name = "scaled-allen-perkins"
    priority = -1
    accuracy = Accuracy(CN=0.4, CA=0.4, Cm=0.4, cp=0.1, basis="test method")

    def evaluate(self, vehicle, flow, upstream):
        c = super().evaluate(vehicle, flow, upstream)
        c.CN = 1.1 * c.CN
        return c


class ScaledBodyPlugin:
    @aerokit.hookimpl
    def aerokit_methods(self):
        return [ScaledBody()]


def _registry() -> MethodRegistry:
    return MethodRegistry.build(plugins=[aerokit_plugins, ScaledBodyPlugin()], entry_points=False)


def test_a_changed_method_selection_is_computed_afresh(shuttle):
    reg = _registry()
    default = _point_arrays(shuttle, reg)
    assert reg.selections(Component.BODY, shuttle)[0][Regime.SUBSONIC].method.name == "allen-perkins"
    choice = {"body.subsonic": "scaled-allen-perkins"}
    chosen = _point_arrays(shuttle, reg, choice)
    _assert_identical(chosen, _uncached(shuttle, reg, choice))
    assert not np.array_equal(chosen["CL"], default["CL"])
    assert not np.array_equal(chosen["band.CD.upper"] - chosen["CD"], default["band.CD.upper"] - default["CD"])
    _assert_identical(_point_arrays(shuttle, reg), default)  # the default again, not the last choice
    # the same choice made in the vehicle file
    in_file = shuttle.model_dump(mode="json")
    in_file["aero"]["methods"] = choice
    _assert_identical(_point_arrays(vehicle_from_dict(in_file), reg), chosen)


def test_a_registry_change_invalidates_its_cached_selections(shuttle):
    reg = _registry()
    before = _point_arrays(shuttle, reg)
    reg.prefer(Component.BODY, Regime.SUBSONIC, "scaled-allen-perkins")
    assert reg.selections(Component.BODY, shuttle)[0][Regime.SUBSONIC].method.name == "scaled-allen-perkins"
    after = _point_arrays(shuttle, reg)
    _assert_identical(after, _point_arrays(shuttle, reg, {"body.subsonic": "scaled-allen-perkins"}))
    assert not np.array_equal(after["CL"], before["CL"])
    other = _registry()  # another registry of the same plugins keeps its own default
    _assert_identical(_point_arrays(shuttle, other), before)


def test_bounded_cache_evicts_the_least_recently_used():
    cache = BoundedCache("test lru", maxsize=3)
    for k in range(1000):
        cache.get(k, lambda k=k: k * k)
        assert len(cache) <= 3
    assert [cache.get(k, lambda: None) for k in (997, 998, 999)] == [997**2, 998**2, 999**2]
    cache.get(997, lambda: None)  # most recent now
    cache.get("new", lambda: 0)  # evicts 998
    assert cache.get(998, lambda: "recomputed") == "recomputed"
    assert cache.get(997, lambda: None) == 997**2


def test_an_error_is_not_cached_and_disabled_caching_computes_every_time():
    calls = []

    @memoize(maxsize=4, name="test memo")
    def square(x):
        calls.append(x)
        if x < 0:
            raise ValueError("negative")
        return np.array([x * x], dtype=float)

    for _ in range(2):
        with pytest.raises(ValueError):
            square(-1)
    assert calls == [-1, -1]
    a = square(3)
    assert square(3) is a and calls == [-1, -1, 3]
    with pytest.raises(ValueError):
        a[0] = 1.0  # cached arrays are read-only: a caller cannot corrupt later calls
    with caching_disabled():
        square(3)
        square(5)
    assert calls == [-1, -1, 3, 3, 5]
    assert square.cache.stats().size == 1  # nothing stored while disabled
    clear_caches()
    assert square.cache.stats().size == 0


def _random_shuttles(n: int, seed: int):
    """``n`` different shuttles: each a new reference area and centre of gravity (a new vehicle hash), every
    tenth also a new wing position and nose length (new geometry: the geometry-keyed caches fill too)."""
    rng = np.random.default_rng(seed)
    data = aerokit.load_vehicle("shuttle").model_dump(mode="json")
    for i in range(n):
        d = copy.deepcopy(data)
        d["reference"]["S_ref"] *= rng.uniform(0.98, 1.02)
        d["mass"]["x_cg"] *= rng.uniform(0.99, 1.01)
        if i % 10 == 0:
            d["wing"]["x_le"] *= rng.uniform(0.99, 1.01)
            d["body"]["nose_length"] *= rng.uniform(0.95, 1.05)
        yield vehicle_from_dict(d)


@pytest.mark.slow
def test_caches_stay_bounded_over_a_thousand_vehicles():
    clear_caches()
    for v in _random_shuttles(1000, seed=17):
        aerokit.coefficients(v, 0.3, 5.0, 5.0)  # subsonic: the cheapest set-up per new vehicle
    stats = cache_stats()
    assert all(s.size <= s.maxsize for s in stats.values()), stats
    # the loop went past the bounds of the per-vehicle caches: they evicted instead of growing
    full = [name for name, s in stats.items() if s.size == s.maxsize]
    assert "aerokit.registry selections" in full, stats


class CountedSaffell(SaffellHighAlpha):
    """The built-in high-alpha method under another name, counting its evaluations (for the reuse test)."""

    name = "counted-saffell"
    priority = -1

    def __init__(self, name: str = "counted-saffell"):
        self.name, self.calls = name, 0

    def evaluate(self, vehicle, flow, upstream):
        self.calls += 1
        return super().evaluate(vehicle, flow, upstream)


def test_a_method_serving_two_regimes_runs_once_on_the_same_points(shuttle):
    """Inside the subsonic-transonic band (shuttle: M 0.75-0.9) one method selected for both regimes is
    evaluated once per component when both regimes cover the same points, twice when they do not -- with
    the numbers of two separate method objects, each evaluated on its own."""
    shared, sub_only, trans_only = CountedSaffell(), CountedSaffell("counted-saffell-sub"), CountedSaffell(
        "counted-saffell-trans")

    class Counted:
        @aerokit.hookimpl
        def aerokit_methods(self):
            return [shared, sub_only, trans_only]

    reg = MethodRegistry.build(plugins=[aerokit_plugins, Counted()], entry_points=False)
    both = {"high_alpha.subsonic": "counted-saffell", "high_alpha.transonic": "counted-saffell"}
    apart = {"high_alpha.subsonic": "counted-saffell-sub", "high_alpha.transonic": "counted-saffell-trans"}
    for mach, alpha, runs in ((0.8, 60.0, 1), ([0.8, 0.85], [60.0, -150.0], 1), ([0.5, 0.8], [60.0, 60.0], 2)):
        shared.calls = 0
        got = _arrays(aerokit.coefficients(shuttle, mach, alpha, 10.0, methods=both, registry=reg))
        assert shared.calls == runs, (mach, runs)
        _assert_identical(got, _arrays(aerokit.coefficients(shuttle, mach, alpha, 10.0, methods=apart, registry=reg)))

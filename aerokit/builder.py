"""The builder: selected methods in, coefficient tables out.

For each component in ``Component.order()`` the builder selects one method per regime (registry),
evaluates it on the flow points where its regime weight is non-zero (with the Mach number clamped into
the method's declared validity), blends the regimes (``aerokit.blending``) and hands the blended result
to later components as ``upstream``.  The attached-flow components are then summed and blended in alpha
with the high-angle-of-attack component; body-axis forces are rotated to lift and drag.

The builder knows no method: everything it does is driven by what the registry holds.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Mapping

import numpy as np

from aerokit import bands as _bands
from aerokit.blending import ContributionBlend, RegimeWeightsMemo, high_alpha_weight, regime_span
from aerokit.cache import bounded_cache
from aerokit.errors import GridError, MissingOutputError, RegistryError
from aerokit.flow import FlightCondition, Flow
from aerokit.method import Component, Contribution, Regime, check_contribution, check_outputs_agree, method_label
from aerokit.registry import MethodRegistry, get_registry
from aerokit.vehicle import Vehicle, builtin_vehicles, load_vehicle

#: the thesis's Mach grid (ch. 5): 0:0.05:1.5, 2:0.5:6, 7:1:10
THESIS_MACH = np.concatenate([np.round(np.arange(0.0, 1.5001, 0.05), 10), np.arange(2.0, 6.01, 0.5), np.arange(7.0, 10.01, 1.0)])
#: the thesis's alpha grid: -90..90 deg by 1 deg
THESIS_ALPHA_DEG = np.arange(-90.0, 90.01, 1.0)
#: deflection grid step of the default table (deg)
DELTA_STEP_DEG = 5.0

_TRACE = bool(os.environ.get("AEROKIT_TRACE"))


def default_delta_deg(vehicle: Vehicle) -> np.ndarray:
    """The vehicle's flap range in DELTA_STEP_DEG steps, always including 0 and both limits."""
    lo, hi = vehicle.flap_range_deg()
    if lo == hi == 0.0:
        return np.array([0.0])
    grid = np.arange(math.ceil(lo / DELTA_STEP_DEG), math.floor(hi / DELTA_STEP_DEG) + 1) * DELTA_STEP_DEG
    return np.unique(np.concatenate([[lo, 0.0, hi], grid]))


#: the Mach range both entry points accept
MACH_RANGE = (0.0, 50.0)
#: the tabulated angle-of-attack range, deg (``coefficients`` wraps any finite angle instead)
ALPHA_RANGE_DEG = (-180.0, 180.0)


def _check_values(name: str, values: Any, lo: float = -math.inf, hi: float = math.inf, unit: str = "") -> np.ndarray:
    """``values`` as a float array (any shape) of finite numbers within [lo, hi]: the argument check shared by
    ``build_table`` and ``coefficients``."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise GridError(f"{name}: expected numbers, got {str(values)[:80]!r}") from None
    if not np.all(np.isfinite(a)):
        raise GridError(f"{name}: contains NaN or Inf")
    bad = (a < lo) | (a > hi)
    if np.any(bad):
        u = f" {unit}" if unit else ""
        raise GridError(f"{name} = {a[bad].flat[0]:g}{u} is outside the allowed range [{lo:g}, {hi:g}]{u}")
    return a


def _check_axis(name: str, values: Any, lo: float, hi: float, unit: str) -> np.ndarray:
    a = np.atleast_1d(_check_values(name, values, lo, hi, unit))
    if a.ndim != 1 or a.size == 0:
        raise GridError(f"{name}: expected a non-empty 1-D sequence, got shape {a.shape}")
    if a.size > 1 and np.any(np.diff(a) <= 0):
        raise GridError(f"{name}: values must be strictly increasing")
    return a


def _check_deflection(vehicle: Vehicle, values: Any, group: str | None = None) -> np.ndarray:
    """Deflections (deg) inside the flap range: one group's own, or (``group`` None: all groups deflected
    together) the union of the groups' ranges; 0 is always allowed, and is the only value without flaps."""
    name = "delta_deg" if group is None else f"delta_deg for flap group '{group}'"
    a = _check_values(name, values)
    if not vehicle.flaps:
        if np.any(a != 0):
            raise GridError(f"{name}: vehicle '{vehicle.name}' has no flaps; the only allowed deflection is 0")
        return a
    flaps = [f for f in vehicle.flaps if group is None or f.name == group]
    lo = min(0.0, *(f.deflection_min_deg for f in flaps))
    hi = max(0.0, *(f.deflection_max_deg for f in flaps))
    bad = (a < lo - 1e-9) | (a > hi + 1e-9)
    if np.any(bad):
        raise GridError(f"{name} = {a[bad].flat[0]:g} deg is outside the allowed range [{lo:g}, {hi:g}] deg (the "
                        f"flap deflection range of vehicle '{vehicle.name}')")
    return a


@dataclass
class EvaluationRecord:
    """What the builder did, for provenance."""

    selections: dict[str, dict[str, dict[str, str]]] = field(default_factory=dict)
    clamps: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    producers: dict[str, list[str]] = field(default_factory=dict)  # component -> labels of the methods run


@dataclass
class BuildResult:
    """Blended coefficients on flat flow points, with the per-component breakdown."""

    CL: np.ndarray
    CD: np.ndarray
    Cm: np.ndarray
    components: dict[str, dict[str, np.ndarray]]  # component -> {CL, CD, Cm} (weighted: they sum to the total)
    drag_parts: dict[str, np.ndarray]  # "component.part" -> array (weighted)
    outputs: dict[str, dict[str, np.ndarray]]
    record: EvaluationRecord
    bands: dict[str, np.ndarray] = field(default_factory=dict)  # CL, CD, Cm -> half-width (aerokit.bands)


def _subset_contribution(c: Contribution, index: np.ndarray) -> Contribution:
    """The contribution at some of its points: ``index`` is a boolean mask or an integer index array
    (the builder uses masks for regime subsets and index arrays to expand deflection-free results)."""
    n = c.CN.shape[0]
    outs = {}
    for k, v in c.outputs.items():
        a = np.asarray(v)
        outs[k] = a[index] if a.ndim == 1 and a.shape[0] == n else v
    return Contribution(CN=c.CN[index], CA=c.CA[index], Cm=c.Cm[index],
                        drag_parts={k: v[index] for k, v in c.drag_parts.items()}, outputs=outs, notes=c.notes)


class _UpstreamView(Mapping):
    """Earlier components' blended results restricted to a method's points, subset on first access."""

    def __init__(self, full: Mapping[Component, Contribution], mask: np.ndarray):
        self._full, self._mask, self._cache = full, mask, {}

    def __getitem__(self, key: Component) -> Contribution:
        if key not in self._cache:
            self._cache[key] = _subset_contribution(self._full[key], self._mask)
        return self._cache[key]

    def __iter__(self):
        return iter(self._full)

    def __len__(self) -> int:
        return len(self._full)


def _evaluate_component(comp: Component, sels, available, vehicle: Vehicle, flow: Flow,
                        upstream: Mapping[Component, Contribution], record: EvaluationRecord,
                        registry: MethodRegistry, memo: RegimeWeightsMemo | None = None) -> Contribution:
    """One component on ``flow``: each available regime's method where its weight is non-zero, blended.

    Every result is checked against the plugin contract (``_run_method``) before it is blended, so a
    broken method is named, with its plugin, where it broke the contract.  A method that serves two
    regimes runs once where both cover the same points (``evaluate`` is a function of its arguments, the
    plugin contract).  ``memo``: the build's regime weights.
    """
    n = flow.size
    flap_groups = tuple(f.name for f in vehicle.flaps)
    bands = vehicle.aero.mach_bands
    comp_sel = record.selections.setdefault(comp.value, {})
    weights = (memo or RegimeWeightsMemo())(flow, bands, available)
    blend = ContributionBlend(n)
    given: list[tuple[str, set[str]]] = []  # (method label, its outputs)
    ran: dict[int, tuple] = {}  # id(method) -> (mask, Mach it saw, its result) in this call
    for r in available:
        m = sels[r].method
        span = regime_span(bands, available, r)
        comp_sel[r.value] = {"method": m.name, "version": m.version, "reason": sels[r].reason,
                             "mach_span": [span[0], span[1] if math.isfinite(span[1]) else "inf"],
                             "source": m.source, "accuracy": _bands.accuracy_of(m).describe()}
        mask = weights[r] > 0.0
        if not mask.any():
            continue
        index = None if mask.all() else mask  # None: every point
        sub = flow if index is None else flow.subset(mask)
        lo, hi = m.validity.mach
        clamped = np.clip(sub.mach_free, lo, hi)
        if np.any(clamped != sub.mach_free):
            outside = sub.mach_free[clamped != sub.mach_free]
            note = (f"{comp.value}/{r.value} '{m.name}' evaluated at Mach clamped to its validity "
                    f"[{lo:g}, {hi:g}] for free-stream Mach {outside.min():g}..{outside.max():g}")
            if note not in record.clamps:
                record.clamps.append(note)
        up = upstream if index is None else _UpstreamView(upstream, mask)
        if _TRACE:
            sys.stderr.write(f"[aerokit trace] {comp.value}/{r.value}: {m.name} on {int(mask.sum())} points\n")
        plugin = registry.origin(m)
        producer = method_label(m, None, plugin)
        if producer not in record.producers.setdefault(comp.value, []):
            record.producers[comp.value].append(producer)
        prev = ran.get(id(m))
        if prev is not None and np.array_equal(prev[0], mask) and np.array_equal(prev[1], clamped):
            c = prev[2]  # the same method on the same points and Mach numbers: the same result
        else:
            c = _run_method(m, r, plugin, vehicle, sub.with_mach(clamped), up, flap_groups, record)
            ran[id(m)] = (mask, clamped, c)
        given.append((method_label(m, r, plugin), set(c.outputs)))
        blend.add(c, index, weights[r] if index is None else weights[r][mask])
        for note in c.notes:
            tagged = f"{comp.value}/{r.value} '{m.name}': {note}"
            if tagged not in record.notes:
                record.notes.append(tagged)
    check_outputs_agree(comp, given, flap_groups)
    return blend.result()


def _run_method(m, r: Regime, plugin: str, vehicle: Vehicle, flow: Flow, upstream: Mapping[Component, Contribution],
                flap_groups: tuple[str, ...], record: EvaluationRecord) -> Contribution:
    """``m.evaluate`` checked against the plugin contract (``aerokit.method.check_contribution``).

    An output ``m`` reads and an earlier component lacks is blamed on the methods that computed that
    component (they should have produced it), not on ``m``.
    """
    try:
        result = m.evaluate(vehicle, flow, upstream)
    except MissingOutputError as err:
        ran = record.producers.get(getattr(err.component, "value", ""), [])
        if not ran:
            raise
        raise MissingOutputError(f"{err}; not provided by {' nor '.join(ran)}", err.component, err.output) from err
    return check_contribution(result, m, r, flow.size, flap_groups, plugin, all_standard_outputs=False)


def evaluate_flow(
    vehicle: Vehicle,
    flow: Flow,
    registry: MethodRegistry | None = None,
    methods: Mapping[str, str] | None = None,
    record: EvaluationRecord | None = None,
    base: tuple[Flow, np.ndarray] | None = None,
    cache: dict | None = None,
) -> BuildResult:
    """Evaluate the full build-up on flat flow points.

    ``base`` = (deflection-free flow, index): when given, a component whose selected methods all declare
    ``uses_deflection = False`` (and whose upstream is deflection-free too) is evaluated once on the
    base points and expanded with ``index`` (the base row of each point); ``cache`` keeps those results
    across calls on the same grid (the flap-increment runs of ``build_table``).
    """
    registry = registry or get_registry()
    record = record or EvaluationRecord()
    n = flow.size
    upstream: dict[Component, Contribution] = {}
    upstream_base: dict[Component, Contribution] = {}
    weights = RegimeWeightsMemo()
    accuracies: dict[Component, np.ndarray] = {}
    for comp in Component.order():
        sels, available = registry.selections(comp, vehicle, methods)  # cached per vehicle and choices
        if not available:
            registered = any(registry.methods(comp, r) for r in Regime.order())
            if comp in (Component.FRICTION, Component.BODY) or (comp == Component.WING and vehicle.wing is not None):
                raise RegistryError(
                    f"component '{comp.value}' has no method in any regime for vehicle '{vehicle.name}'"
                    + ("" if registered else " (no plugin registers one: is aerokit_plugins installed?)")
                )
            record.skipped[comp.value] = "no applicable method" if registered else "no method registered"
            continue
        accuracies[comp] = _bands.component_accuracy(
            sels, available, flow.mach_free, vehicle.aero.mach_bands,
            weights=weights(flow, vehicle.aero.mach_bands, available))
        on_base = (base is not None and len(upstream_base) == len(upstream)
                   and not any(sels[r].method.uses_deflection for r in available))
        if on_base:
            if cache is not None and comp in cache:
                cb = cache[comp]
            else:
                cb = _evaluate_component(comp, sels, available, vehicle, base[0], upstream_base, record, registry,
                                         weights)
                if cache is not None:
                    cache[comp] = cb
            upstream_base[comp] = cb
            upstream[comp] = _subset_contribution(cb, base[1])
        else:
            upstream[comp] = _evaluate_component(comp, sels, available, vehicle, flow, upstream, record, registry,
                                                 weights)

    # ---- alpha blend: attached-flow build-up vs high angle of attack
    alpha = flow.alpha
    w_hi = high_alpha_weight(alpha, vehicle.aero.alpha_band) if Component.HIGH_ALPHA in upstream else np.zeros(n)
    ca, sa = np.cos(alpha), np.sin(alpha)
    CN = np.zeros(n)
    CA = np.zeros(n)
    Cm = np.zeros(n)
    components: dict[str, dict[str, np.ndarray]] = {}
    drag_parts: dict[str, np.ndarray] = {}
    for comp, c in upstream.items():
        w = w_hi if comp == Component.HIGH_ALPHA else (1.0 - w_hi)
        cn, cax, cm = w * c.CN, w * c.CA, w * c.Cm
        CN += cn
        CA += cax
        Cm += cm
        components[comp.value] = {"CL": cn * ca - cax * sa, "CD": cn * sa + cax * ca, "Cm": cm}
        for k, v in c.drag_parts.items():
            drag_parts[f"{comp.value}.{k}"] = w * v
    CL = CN * ca - CA * sa  # errata item 13
    CD = CN * sa + CA * ca
    for name, arr in (("CL", CL), ("CD", CD), ("Cm", Cm)):
        if not np.all(np.isfinite(arr)):
            raise FloatingPointError(f"build-up produced non-finite {name} for vehicle '{vehicle.name}'")
    return BuildResult(CL=CL, CD=CD, Cm=Cm, components=components, drag_parts=drag_parts,
                       outputs={k.value: v.outputs for k, v in upstream.items()}, record=record,
                       bands=_bands.half_widths(upstream, accuracies, w_hi, alpha))


def _wrap_alpha_rad(alpha_deg: np.ndarray) -> np.ndarray:
    """Angle of attack to (-pi, pi]."""
    a = np.radians(alpha_deg)
    return np.where(np.abs(a) <= math.pi, a, (a + math.pi) % (2 * math.pi) - math.pi)


#: built-in vehicles by (name, file text): a call by name parses and validates the file once, not every time
_BUILTINS = bounded_cache("aerokit.builder built-in vehicles", maxsize=16)


def _resolve(vehicle: Vehicle | str) -> Vehicle:
    if isinstance(vehicle, Vehicle):
        return vehicle
    if isinstance(vehicle, str) and vehicle in builtin_vehicles():
        text = resources.files("aerokit.vehicles").joinpath(f"{vehicle}.toml").read_text()
        return _BUILTINS.get((vehicle, text), lambda: load_vehicle(vehicle))
    return load_vehicle(vehicle)  # a file: read and checked on every call


def build_table(
    vehicle: Vehicle | str,
    mach: Any = None,
    alpha_deg: Any = None,
    delta_deg: Any = None,
    condition: FlightCondition | None = None,
    methods: Mapping[str, str] | None = None,
    registry: MethodRegistry | None = None,
):
    """Coefficient table of ``vehicle`` on the Mach x alpha x deflection grid.

    Defaults: the thesis grid (Mach 0:0.05:1.5, 2:0.5:6, 7:1:10; alpha -90..90 by 1 deg) and the
    vehicle's flap range by 5 deg.  ``delta_deg`` deflects all flap groups together; with two or more
    groups the table also holds each group's increment (that group alone deflected).
    ``condition`` overrides the vehicle's reference flight condition (Reynolds number), ``methods``
    chooses methods by name (``{"body.subsonic": "allen-perkins"}``), ``registry`` replaces the
    entry-point registry (tests).
    """
    from aerokit.table import CoefficientTable  # local: table imports builder helpers

    vehicle = _resolve(vehicle)
    registry = registry or get_registry()
    mach = _check_axis("mach", THESIS_MACH if mach is None else mach, *MACH_RANGE, "")
    alpha_deg = _check_axis("alpha_deg", THESIS_ALPHA_DEG if alpha_deg is None else alpha_deg, *ALPHA_RANGE_DEG, "deg")
    delta_deg = default_delta_deg(vehicle) if delta_deg is None else delta_deg
    delta_deg = _check_axis("delta_deg", _check_deflection(vehicle, delta_deg), -math.inf, math.inf, "deg")
    cond = condition or vehicle.aero.condition
    groups = tuple(f.name for f in vehicle.flaps)
    nM, nA, nD = mach.size, alpha_deg.size, delta_deg.size
    M, A, D = np.meshgrid(mach, _wrap_alpha_rad(alpha_deg), np.radians(delta_deg), indexing="ij")
    M, A, D = M.ravel(), A.ravel(), D.ravel()
    record = EvaluationRecord()
    # deflection-free points (one per Mach x alpha) and each grid point's row among them
    Mb, Ab = np.meshgrid(mach, _wrap_alpha_rad(alpha_deg), indexing="ij")
    base_flow = Flow(mach=Mb.ravel(), alpha=Ab.ravel(), delta={g: np.zeros(Mb.size) for g in groups}, condition=cond)
    base_index = np.repeat(np.arange(nM * nA), nD)
    cache: dict = {}

    def run(deflected: tuple[str, ...]) -> BuildResult:
        flow = Flow(mach=M, alpha=A, delta={g: (D if g in deflected else np.zeros_like(D)) for g in groups},
                    condition=cond)
        return evaluate_flow(vehicle, flow, registry, methods, record, base=(base_flow, base_index), cache=cache)

    shape = (nM, nA, nD)
    main = run(groups)
    increments: dict[str, dict[str, np.ndarray]] = {}
    if len(groups) > 1:
        # nothing deflected: one evaluation per (Mach, alpha), broadcast over the deflection axis
        clean_base = evaluate_flow(vehicle, base_flow, registry, methods, record,
                                   base=(base_flow, np.arange(base_flow.size)), cache=cache)
        clean = BuildResult(CL=clean_base.CL[base_index], CD=clean_base.CD[base_index], Cm=clean_base.Cm[base_index],
                            components={}, drag_parts={}, outputs={}, record=record)
        for g in groups:
            res = run((g,))
            increments[g] = {k: (getattr(res, k) - getattr(clean, k)).reshape(shape) for k in ("CL", "CD", "Cm")}
    return CoefficientTable(
        mach=mach,
        alpha_deg=alpha_deg,
        delta_deg=delta_deg,
        CL=main.CL.reshape(shape),
        CD=main.CD.reshape(shape),
        Cm=main.Cm.reshape(shape),
        flap_groups=groups,
        increments=increments,
        breakdown={c: {k: v.reshape(shape) for k, v in d.items()} for c, d in main.components.items()},
        drag_parts={k: v.reshape(shape) for k, v in main.drag_parts.items()},
        provenance=_provenance(vehicle, cond, record, registry),
        bands=_bands.band_arrays(main, shape),
    )


def _provenance(vehicle: Vehicle, cond: FlightCondition, record: EvaluationRecord, registry: MethodRegistry) -> dict:
    from aerokit import __version__

    return {
        "aerokit_version": __version__,
        "vehicle": vehicle.name,
        "vehicle_hash": vehicle.hash,
        "condition": cond.model_dump(),
        "mach_bands": vehicle.aero.mach_bands.model_dump(mode="json"),
        "alpha_band": vehicle.aero.alpha_band.model_dump(),
        "methods": record.selections,
        "clamped": record.clamps,
        "notes": record.notes,
        "skipped_components": record.skipped,
    }


@dataclass(repr=False)
class PointCoefficients:
    """Coefficients at arbitrary points (arrays shaped like the broadcast inputs)."""

    CL: np.ndarray
    CD: np.ndarray
    Cm: np.ndarray
    breakdown: dict[str, dict[str, np.ndarray]]
    drag_parts: dict[str, np.ndarray]
    vehicle: str = ""
    vehicle_hash: str = ""
    bands: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)  # CL, CD, Cm -> (lower, upper)

    def __repr__(self) -> str:
        def span(a: np.ndarray) -> str:
            return f"{a.min():.4g}..{a.max():.4g}" if a.size else "empty"

        return (f"PointCoefficients(vehicle={self.vehicle!r} (hash {self.vehicle_hash[:12]}), "
                f"shape={np.shape(self.CL)}, CL {span(self.CL)}, CD {span(self.CD)}, Cm {span(self.Cm)}, "
                f"components={list(self.breakdown)})")


def _point_inputs(vehicle: Vehicle, mach: Any, alpha_deg: Any, delta_deg: Any) -> tuple[tuple, list[np.ndarray]]:
    """``coefficients``' arguments checked as ``build_table`` checks its grids (``_check_values``,
    ``_check_deflection``), then broadcast: (shape, [mach, alpha_deg, one deflection per group] flat)."""
    groups = tuple(f.name for f in vehicle.flaps)
    m = _check_values("mach", mach, *MACH_RANGE)
    a = _check_values("alpha_deg", alpha_deg)  # any finite angle: wrapped to (-180, 180]
    if isinstance(delta_deg, Mapping):
        unknown = set(delta_deg) - set(groups)
        if unknown:
            raise GridError(f"delta_deg: unknown flap group(s) {sorted(unknown)}; groups: {list(groups)}")
        dvals = [_check_deflection(vehicle, delta_deg.get(g, 0.0), g) for g in groups]
    else:
        dvals = [_check_deflection(vehicle, delta_deg)] * max(len(groups), 1)
    names = ["mach", "alpha_deg", *([f"delta_deg['{g}']" for g in groups] if isinstance(delta_deg, Mapping)
                                   else ["delta_deg"])]
    try:
        arrays = np.broadcast_arrays(m, a, *dvals)
    except ValueError:
        shapes = ", ".join(f"{n} {x.shape}" for n, x in zip(names, [m, a, *dvals]))
        raise GridError(f"the arguments' shapes do not broadcast together ({shapes}): give arrays of one shape, "
                        f"or shapes numpy can broadcast (a scalar, or a column against a row)") from None
    return arrays[0].shape, [x.ravel() for x in arrays]


def coefficients(
    vehicle: Vehicle | str,
    mach: Any,
    alpha_deg: Any,
    delta_deg: Any = 0.0,
    condition: FlightCondition | None = None,
    methods: Mapping[str, str] | None = None,
    registry: MethodRegistry | None = None,
) -> PointCoefficients:
    """The same build-up as ``build_table`` at arbitrary points (numpy broadcasting).

    ``delta_deg`` is a number/array applied to every flap group (within the vehicle's flap range, as in
    ``build_table``), or a mapping group -> deflection (each within its group's range).  Mach within
    [0, 50] as in ``build_table``; ``alpha_deg`` any finite angle (wrapped).
    """
    vehicle = _resolve(vehicle)
    groups = tuple(f.name for f in vehicle.flaps)
    shape, flat = _point_inputs(vehicle, mach, alpha_deg, delta_deg)
    delta = {g: np.radians(d) for g, d in zip(groups, flat[2:])}
    flow = Flow(mach=flat[0], alpha=_wrap_alpha_rad(flat[1]), delta=delta,
                condition=condition or vehicle.aero.condition)
    res = evaluate_flow(vehicle, flow, registry, methods)
    return PointCoefficients(
        CL=res.CL.reshape(shape), CD=res.CD.reshape(shape), Cm=res.Cm.reshape(shape),
        breakdown={c: {k: v.reshape(shape) for k, v in d.items()} for c, d in res.components.items()},
        drag_parts={k: v.reshape(shape) for k, v in res.drag_parts.items()},
        vehicle=vehicle.name, vehicle_hash=vehicle.hash,
        bands=_bands.band_arrays(res, shape),
    )

"""Regime bands and blend weights: one mechanism, used by the builder for every component.

Regime boundaries are bands, not lines.  Inside a band the two neighbouring regimes' methods are mixed
with the quintic "smootherstep" weight s(t) = 6t^5 - 15t^4 + 10t^3 (t in [0, 1]), whose first and
second derivatives vanish at both ends: the blended coefficients are C2 wherever the methods are, so
tables are continuous by construction and splines through them see no kinks from the blending.

Mach: the four regimes have *cores* separated by the vehicle's ``aero.mach_bands``:
subsonic [0, a0], band [a0, a1], transonic [a1, b0], band [b0, b1], supersonic [b1, c0], band [c0, c1],
hypersonic [c1, inf).  A component with no method in a regime is blended across that regime from its
available neighbours: the ramp runs from the end of the lower neighbour's core to the start of the upper
neighbour's core.  The weights of the available regimes always sum to one.

Alpha: the attached-flow build-up hands over to the high-angle-of-attack method across
|alpha| in [start, end] (``aero.alpha_band``); beyond ``end`` (up to 180 deg) only the high-alpha method
applies.  The weight depends on |alpha| only, so symmetric methods stay symmetric.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from aerokit.cache import memoize
from aerokit.method import Contribution, Regime


def smootherstep(t: np.ndarray) -> np.ndarray:
    """Quintic C2 step: 0 for t <= 0, 1 for t >= 1 (Perlin's smootherstep)."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0)


def ramp(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """smootherstep of x over [lo, hi]."""
    return smootherstep((np.asarray(x, dtype=float) - lo) / (hi - lo))


def regime_cores(bands) -> list[tuple[float, float]]:
    """(start, end) Mach of each regime's core, in Regime.order()."""
    a0, a1 = bands.subsonic_transonic
    b0, b1 = bands.transonic_supersonic
    c0, c1 = bands.supersonic_hypersonic
    return [(0.0, a0), (a1, b0), (b1, c0), (c1, math.inf)]


def regime_weights(mach: np.ndarray, bands, available: Sequence[Regime]) -> dict[Regime, np.ndarray]:
    """Blend weight of each available regime at each Mach number (they sum to one)."""
    order = Regime.order()
    idx = sorted(order.index(r) for r in available)
    if not idx:
        raise ValueError("regime_weights needs at least one available regime")
    cores = regime_cores(bands)
    mach = np.asarray(mach, dtype=float)
    # ramps[j]: transition from available regime j to j + 1
    ramps = [ramp(mach, cores[lo][1], cores[hi][0]) for lo, hi in zip(idx, idx[1:])]
    weights: dict[Regime, np.ndarray] = {}
    for j, i in enumerate(idx):
        w = np.ones_like(mach)
        if j > 0:
            w = w * ramps[j - 1]
        if j < len(ramps):
            w = w * (1.0 - ramps[j])
        weights[order[i]] = w
    return weights


class RegimeWeightsMemo:
    """``regime_weights`` of one build's flows, once per (flow, available regimes): the components with the
    same regimes, and their uncertainty bands, share them.  Keyed by ``id(flow)``: a memo lives for one
    build, while its flows are alive (an id is not reused before its object is freed)."""

    def __init__(self) -> None:
        self._weights: dict[tuple[int, tuple[Regime, ...]], dict[Regime, np.ndarray]] = {}

    def __call__(self, flow, bands, available: Sequence[Regime]) -> dict[Regime, np.ndarray]:
        key = (id(flow), tuple(available))
        if key not in self._weights:
            self._weights[key] = regime_weights(flow.mach_free, bands, available)
        return self._weights[key]


def regime_span(bands, available: Sequence[Regime], regime: Regime) -> tuple[float, float]:
    """Mach interval on which ``regime`` has non-zero weight given the available regimes (computed once per
    (bands, available, regime): the builder records it on every call)."""
    return _regime_span(bands, tuple(available), regime)


@memoize(maxsize=256)
def _regime_span(bands, available: tuple[Regime, ...], regime: Regime) -> tuple[float, float]:
    order = Regime.order()
    idx = sorted(order.index(r) for r in available)
    cores = regime_cores(bands)
    i = order.index(regime)
    j = idx.index(i)
    lo = 0.0 if j == 0 else cores[idx[j - 1]][1]
    hi = math.inf if j == len(idx) - 1 else cores[idx[j + 1]][0]
    return lo, hi


class ContributionBlend:
    """One component's regime methods blended on ``n`` flow points: forces and drag parts summed with their
    weights, each output the weighted mean of the methods that give it (NaN where none has weight).

    ``add(c, index, w)``: a method's contribution on the points ``index`` (a boolean mask; None: every
    point) with the weights ``w`` there.  One method with weight exactly 1 at every point -- most components,
    outside the regime bands -- is its own blend: ``result`` then returns its arrays (as float, + 0.0 as
    the sum does) instead of accumulating and renormalising them, with the same numbers.
    """

    def __init__(self, n: int):
        self.n = n
        self._added: list[tuple[Contribution, np.ndarray | None, np.ndarray]] = []

    def add(self, c: Contribution, index: np.ndarray | None, w: np.ndarray) -> None:
        # a mask as the positions it selects: found once, not again for every array accumulated with it
        self._added.append((c, None if index is None else np.flatnonzero(index), w))

    def result(self) -> Contribution:
        if len(self._added) == 1:
            c, index, w = self._added[0]
            if index is None and bool(np.all(w == 1.0)):
                return self._alone(c)
        total = Contribution.zeros(self.n)
        parts: dict[str, np.ndarray] = {}
        outs: dict[str, np.ndarray] = {}
        givers: dict[str, list[int]] = {}  # output -> the methods (positions in _added) that give it
        w_all = np.zeros(self.n)  # the weight sum of every method: that of each output all of them give
        for i, (c, index, w) in enumerate(self._added):
            _add_at(total.CN, index, w * c.CN)
            _add_at(total.CA, index, w * c.CA)
            _add_at(total.Cm, index, w * c.Cm)
            _add_at(w_all, index, w)
            for k, v in c.drag_parts.items():
                _add_at(parts.setdefault(k, np.zeros(self.n)), index, w * v)
            for k, v in c.outputs.items():
                v = self._full(v, self.n if index is None else index.size)
                _add_at(outs.setdefault(k, np.zeros(self.n)), index, w * v)
                givers.setdefault(k, []).append(i)
        # renormalise: an output given by only some regimes' methods is their weighted mean
        positive = w_all > 0
        w_safe = np.where(positive, w_all, 1.0)
        for k in outs:
            if len(givers[k]) == len(self._added):
                outs[k] = np.where(positive, outs[k] / w_safe, np.nan)
            else:
                wk = np.zeros(self.n)  # the same sums as w_all, over the givers only
                for i in givers[k]:
                    _add_at(wk, self._added[i][1], self._added[i][2])
                outs[k] = np.where(wk > 0, outs[k] / np.where(wk > 0, wk, 1.0), np.nan)
        total.drag_parts = parts
        total.outputs = outs
        return total

    def _alone(self, c: Contribution) -> Contribution:
        """The blend of ``c`` alone with weight 1: 0 + 1 * x = x + 0.0 (which turns -0.0 into 0.0, as the sum)."""
        def f(x: Any) -> np.ndarray:
            return np.asarray(x, dtype=float) + 0.0

        return Contribution(CN=f(c.CN), CA=f(c.CA), Cm=f(c.Cm), drag_parts={k: f(v) for k, v in c.drag_parts.items()},
                            outputs={k: self._full(v, self.n) + 0.0 for k, v in c.outputs.items()})

    @staticmethod
    def _full(value: Any, size: int) -> np.ndarray:
        v = np.asarray(value, dtype=float)
        return np.full(size, float(v)) if v.ndim == 0 else v


def _add_at(acc: np.ndarray, index: np.ndarray | None, value: np.ndarray) -> None:
    """``acc[index] += value``; ``index`` None: at every point, without the gather and scatter."""
    if index is None:
        acc += value
    else:
        acc[index] += value


def high_alpha_weight(alpha: np.ndarray, band) -> np.ndarray:
    """Weight of the high-alpha method: 0 below |alpha| = start, 1 beyond end (alpha in rad)."""
    a = np.abs(np.asarray(alpha, dtype=float))
    return ramp(a, math.radians(band.start_deg), math.radians(band.end_deg))

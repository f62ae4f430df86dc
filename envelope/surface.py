"""The envelope as a surface over the entry states (v0, gamma0, h0): neighbours and interpolation.

Coordinates.  An entry state is placed at x = (ln v0, gamma0_deg, h0), each axis mapped onto [0, 1] by
the span of the solved states: entry speeds span decades (the grids are geometric), angles and
altitudes do not.  Bisecting an edge halves it in these coordinates (the geometric mean of two
speeds, the arithmetic mean of two angles or altitudes).

Neighbours (``edges``).  Two solved entry states are neighbours along an axis when they share the
other two coordinates and no solved state lies between them on that line: on a tensor grid the usual
grid neighbours, on a bisected grid the two halves of every bisected edge.  The grid's bisection
(``envelope.bisection``) reads them; so can any check that compares neighbouring cases.

Interpolation (``Surface``).  Piecewise linear on the Delaunay triangulation (scipy.spatial.Delaunay,
Qhull) of the solved states in scaled coordinates, over the axes that vary: with one varying axis
linear between consecutive states, with none the one state.  It is exact for a field linear in x, is
answered only inside the hull of the solved states (an axis with one value must be met exactly) and
names the vertices each answer uses and their weights, so the caller can tell an answer between
landable states from one next to a state without a verified landing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

#: The axes of an entry state, in the order of a point (v0, gamma0_deg, h0).
AXES = ("v0", "gamma0_deg", "h0")
#: The axes taken on a log scale.
LOG_AXES = frozenset({"v0"})
#: A vertex with a smaller barycentric weight is not used (a query on a face or an edge of a simplex).
WEIGHT_EPS = 1e-9
#: Relative tolerance of "the same value" on an axis that holds one value.
SAME_REL = 1e-9

Point = tuple[float, float, float]


def rounded(value: float) -> float:
    """An axis value rounded to 12 significant digits: the rounding of the store key (``envelope.store.solve_key``),
    so float noise does not split a grid point into two."""
    return float(f"{float(value):.12g}")


def point_of(v0: float, gamma0_deg: float, h0: float) -> Point:
    return rounded(v0), rounded(gamma0_deg), rounded(h0)


def coordinate(axis: str, value):
    """The interpolation coordinate of an axis value: ln v0, gamma0_deg, h0 (arrays too)."""
    return np.log(value) if axis in LOG_AXES else np.asarray(value, dtype=float)


def value_of(axis: str, x: float) -> float:
    """The axis value of a coordinate (inverse of ``coordinate``), rounded as the store key rounds it."""
    return rounded(math.exp(x) if axis in LOG_AXES else x)


@dataclass(frozen=True)
class Edge:
    """Two neighbouring solved entry states along ``axis`` (``a`` below ``b`` on it)."""

    a: Point
    b: Point
    axis: str


def edges(points: Iterable[Point]) -> list[Edge]:
    """Every pair of neighbouring points along each axis (module docstring), in a fixed order."""
    pts = sorted({point_of(*p) for p in points})
    out = []
    for i, axis in enumerate(AXES):
        lines: dict[tuple, list[Point]] = {}
        for p in pts:
            lines.setdefault(p[:i] + p[i + 1:], []).append(p)
        for key in sorted(lines):
            line = sorted(lines[key], key=lambda p: p[i])
            out += [Edge(a, b, axis) for a, b in zip(line, line[1:])]
    return out


class Surface:
    """Piecewise-linear interpolation of fields over solved entry states (module docstring).

    ``points``: the entry states (v0, gamma0_deg, h0); ``values``: per field name an array over the
    points, NaN where the point has no value (e.g. no verified landing for that objective).
    """

    def __init__(self, points: Sequence[Point], values: Mapping[str, Sequence[float]]):
        self.points = np.array([point_of(*p) for p in points], dtype=float).reshape(-1, 3)
        self.values = {k: np.asarray(v, dtype=float) for k, v in values.items()}
        x = np.column_stack([coordinate(a, self.points[:, i]) for i, a in enumerate(AXES)]) if len(self.points) else \
            np.zeros((0, 3))
        self.lo = x.min(axis=0) if len(x) else np.zeros(3)
        span = (x.max(axis=0) - self.lo) if len(x) else np.zeros(3)
        self.active = [i for i in range(3) if span[i] > 0.0]
        self.span = np.where(span > 0.0, span, 1.0)
        self.x = (x - self.lo) / self.span
        self.problem = ""
        self.tri = None
        if len(self.active) >= 2:
            from scipy.spatial import Delaunay, QhullError

            try:
                self.tri = Delaunay(self.x[:, self.active])
            except QhullError:
                self.problem = ("the solved entry states span no area or volume in the axes that vary: only "
                                "solved states are answered")
        elif len(self.active) == 1:
            self.order = np.argsort(self.x[:, self.active[0]])

    def __len__(self) -> int:
        return len(self.points)

    def scaled(self, v0, gamma0_deg, h0) -> np.ndarray:
        """Queries (broadcast arrays) in the scaled coordinates of the solved states, shape (m, 3)."""
        q = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in (v0, gamma0_deg, h0)))
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.column_stack([coordinate(a, q[i].ravel()) for i, a in enumerate(AXES)])
        return (x - self.lo) / self.span

    # ------------------------------------------------------------------ where a query lies
    def locate(self, v0, gamma0_deg, h0) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """For m queries: the vertex indices (m, k) and weights (m, k) of the simplex holding each (k =
        varying axes + 1; index -1 and weight 0 for unused slots and vertices below ``WEIGHT_EPS``), and
        the reason a query cannot be answered ("" when it can)."""
        q = self.scaled(v0, gamma0_deg, h0)
        m, k = len(q), len(self.active) + 1
        idx, w = np.full((m, k), -1), np.zeros((m, k))
        why = [""] * m
        if not len(self.points):
            return idx, w, ["the envelope holds no solve"] * m
        raw = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in (v0, gamma0_deg, h0)))
        for i, axis in enumerate(AXES):  # an axis with one value: the query must lie on it
            if i in self.active:
                continue
            ref = self.points[0, i]
            off = ~np.isclose(raw[i].ravel(), ref, rtol=SAME_REL, atol=SAME_REL)
            for j in np.flatnonzero(off):
                why[j] = why[j] or f"{axis} = {raw[i].ravel()[j]:g} is off the one-point grid {ref:g}"
        ok = np.array([not r for r in why]) & np.all(np.isfinite(q), axis=1)
        if self.problem:
            self._locate_exact(q, ok, idx, w, why)
        elif not self.active:
            idx[ok, 0], w[ok, 0] = 0, 1.0
        elif len(self.active) == 1:
            self._locate_line(q[:, self.active[0]], ok, idx, w, why)
        else:
            self._locate_simplex(q[:, self.active], ok, idx, w, why)
        for j in np.flatnonzero(~ok):
            why[j] = why[j] or "not a finite entry state"
        idx[w < WEIGHT_EPS] = -1
        w[w < WEIGHT_EPS] = 0.0
        w /= np.where(w.sum(axis=1, keepdims=True) > 0.0, w.sum(axis=1, keepdims=True), 1.0)
        return idx, w, why

    def _outside(self, why: list[str], j: int) -> None:
        why[j] = "outside the computed grid (the hull of the solved entry states)"

    def _locate_line(self, t: np.ndarray, ok: np.ndarray, idx, w, why) -> None:
        xs = self.x[self.order, self.active[0]]
        inside = ok & (t >= xs[0]) & (t <= xs[-1])
        for j in np.flatnonzero(ok & ~inside):
            self._outside(why, j)
        i = np.clip(np.searchsorted(xs, t[inside]) - 1, 0, len(xs) - 2)
        u = (t[inside] - xs[i]) / (xs[i + 1] - xs[i])
        idx[inside] = np.column_stack([self.order[i], self.order[i + 1]])
        w[inside] = np.column_stack([1.0 - u, u])

    def _locate_simplex(self, q: np.ndarray, ok: np.ndarray, idx, w, why) -> None:
        d = q.shape[1]
        simplex = np.full(len(q), -1)
        simplex[ok] = self.tri.find_simplex(q[ok])
        for j in np.flatnonzero(ok & (simplex < 0)):
            self._outside(why, j)
        found = simplex >= 0
        T = self.tri.transform[simplex[found]]
        b = np.einsum("ijk,ik->ij", T[:, :d, :], q[found] - T[:, d, :])
        idx[found] = self.tri.simplices[simplex[found]]
        w[found] = np.column_stack([b, 1.0 - b.sum(axis=1)])

    def _locate_exact(self, q: np.ndarray, ok: np.ndarray, idx, w, why) -> None:
        for j in np.flatnonzero(ok):
            hit = np.flatnonzero(np.all(np.isclose(self.x, q[j], rtol=0.0, atol=SAME_REL), axis=1))
            if hit.size:
                idx[j, 0], w[j, 0] = hit[0], 1.0
            else:
                why[j] = self.problem

    # ------------------------------------------------------------------ values
    def evaluate(self, name: str, v0, gamma0_deg, h0) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """Field ``name`` at the queries: (value, fraction of the weight on vertices with a value, why).
        The value is NaN unless every used vertex has one (fraction 1); a fraction in (0, 1) is a query
        between states with and without a value, 0 one among states without any."""
        idx, w, why = self.locate(v0, gamma0_deg, h0)
        vals = np.where(idx >= 0, self.values[name][np.maximum(idx, 0)], 0.0)
        has = (idx >= 0) & ~np.isnan(vals)
        frac = np.where(has, w, 0.0).sum(axis=1)
        used = (idx >= 0).any(axis=1)
        full = used & ((has | (idx < 0)).all(axis=1))
        value = np.where(full, np.where(has, w * np.nan_to_num(vals), 0.0).sum(axis=1), np.nan)
        frac = np.where(used, frac, np.nan)
        return value, frac, why

    def spread(self, name: str, idx_row: np.ndarray) -> float:
        """Peak-to-peak of field ``name`` over the used vertices of one located query."""
        v = self.values[name][idx_row[idx_row >= 0]]
        return float(np.ptp(v)) if v.size else math.inf

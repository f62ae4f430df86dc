"""The flight envelope of one vehicle: its solves, the tidy table of them and the landable region.

An :class:`Envelope` holds at most one solve per (v0, gamma0, h0, objective): one vehicle (hash), one
table and one set of solver settings.  A store holding several -- two different vehicles of one name,
or one vehicle under two settings -- is cut into Envelopes by :meth:`Envelope.split`.  The tables,
figures and the report are drawn by ``envelope.report`` and ``envelope.figures``; the methods here
call them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from envelope.solution import Solution
from envelope.surface import point_of


def _point(s: Solution) -> tuple[float, float, float, str]:
    """The grid point of a solve (rounded as the store key rounds it)."""
    return (*point_of(s.v0, s.gamma0_deg, s.h0), s.objective)


@dataclass
class Containment:
    """Answer of :meth:`Envelope.contains`: is the distance to the pad inside [min, max] downrange?"""

    inside: bool
    min_km: float | None
    max_km: float | None
    uncertainty_km: float
    certain: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.inside


@dataclass(repr=False)
class Envelope:
    vehicle: str
    solutions: list[Solution]
    store: Path | None = None
    wall_seconds: float = 0.0
    workers: int | None = None
    #: solves done by the run that produced this Envelope (the rest came from the store); None: unknown
    solved_now: int | None = None
    #: what the grid's bisection did (``generate(refine=...)``: settings, rounds); None: no bisection
    refinement: dict | None = None
    _grid: dict = field(default_factory=dict, repr=False)
    _surface: object = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        seen: dict[tuple, Solution] = {}
        for s in self.solutions:
            p = _point(s)
            if p in seen:
                raise ValueError(
                    f"Envelope '{self.vehicle}': two solves of v0 {p[0]:g} m/s, gamma0 {p[1]:g} deg, h0 {p[2]:g} m, "
                    f"{p[3]} (vehicle hashes {seen[p].vehicle_hash[:12]}, {s.vehicle_hash[:12]}): a store holding "
                    f"several vehicles or settings is cut with Envelope.split")
            seen[p] = s

    @classmethod
    def split(cls, solutions: Iterable[Solution], store: Path | None = None) -> list["Envelope"]:
        """One Envelope per vehicle (name, vehicle hash, table hash), ordered by name and hash; a vehicle
        solved under several solver settings that overlap on a grid point is cut further by settings
        (a row whose settings could not be read back stays with its vehicle when it overlaps nothing)."""
        groups: dict[tuple[str, str, str], list[Solution]] = {}
        for s in solutions:
            groups.setdefault((s.vehicle, s.vehicle_hash, s.table_hash), []).append(s)
        out = []
        for key in sorted(groups):
            group = groups[key]
            if len({_point(s) for s in group}) == len(group):
                out.append(cls(vehicle=key[0], solutions=group, store=store))
                continue
            by_settings: dict[str, list[Solution]] = {}
            for s in group:
                by_settings.setdefault(s.settings_hash, []).append(s)
            out += [cls(vehicle=key[0], solutions=g, store=store) for _, g in sorted(by_settings.items())]
        return out

    @property
    def vehicle_hash(self) -> str:
        """The vehicle hash of the solves ("" when none)."""
        return self.solutions[0].vehicle_hash if self.solutions else ""

    @property
    def settings_hash(self) -> str:
        """The solver settings' hash the solutions share (empty for an empty envelope)."""
        return self.solutions[0].settings_hash if self.solutions else ""

    def __repr__(self) -> str:
        c = self.counts()
        return (f"Envelope({self.vehicle!r}, vehicle hash {self.vehicle_hash[:12] or '-'}, {len(self.solutions)} "
                f"solves: converged {c['converged']} (verified {c['verified']}), infeasible {c['infeasible']}, "
                f"failed {c['failed']})")

    # ------------------------------------------------------------------ table
    def rows(self) -> list[dict]:
        """The tidy table: one dict per solve (``envelope.report.COLUMNS``)."""
        from envelope.report import rows

        return rows(self)

    def to_csv(self, path: str | Path | None = None) -> str:
        """The tidy table (one row per solution) as CSV text, also written to ``path`` when given."""
        from envelope.report import to_csv

        return to_csv(self, path)

    def counts(self) -> dict[str, int]:
        """Number of solutions per status (converged, verified, infeasible, failed)."""
        c: dict[str, int] = {"converged": 0, "verified": 0, "infeasible": 0, "failed": 0}
        for s in self.solutions:
            c[s.status] += 1
            c["verified"] += int(s.converged and s.verified)
        return c

    def grid_shape(self) -> dict[str, int]:
        """How many distinct values of each grid axis the solves cover."""
        pts = {_point(s) for s in self.solutions}
        return {name: len({p[i] for p in pts}) for i, name in enumerate(("v0", "gamma0_deg", "h0", "objective"))}

    def lookup(self, v0: float, gamma0_deg: float, h0: float, objective: str) -> Solution | None:
        """The solution at exactly this entry state and objective, or None."""
        for s in self.solutions:
            if (math.isclose(s.v0, v0) and math.isclose(s.gamma0_deg, gamma0_deg, abs_tol=1e-9)
                    and math.isclose(s.h0, h0) and s.objective == objective):
                return s
        return None

    # ------------------------------------------------------------------ landable region
    def axes(self) -> dict[str, np.ndarray]:
        """The grid axes ("v0", "gamma", "h0") and the converged "min" / "max" downrange [km] on them
        (NaN where no converged solve), indexed [h0, gamma, v0]."""
        if not self._grid:
            v0s = sorted({s.v0 for s in self.solutions})
            gs = sorted({s.gamma0_deg for s in self.solutions})
            hs = sorted({s.h0 for s in self.solutions})
            lo = np.full((len(hs), len(gs), len(v0s)), np.nan)
            hi = np.full_like(lo, np.nan)
            for s in self.solutions:
                if not (s.converged and s.downrange_km is not None):
                    continue
                idx = (hs.index(s.h0), gs.index(s.gamma0_deg), v0s.index(s.v0))
                (lo if s.objective == "min" else hi)[idx] = s.downrange_km
            self._grid = {"v0": np.array(v0s), "gamma": np.array(gs), "h0": np.array(hs), "min": lo, "max": hi}
        return self._grid

    def surface(self):
        """The :class:`envelope.surface.Surface` of the solved entry states: fields "min" and "max" (the
        converged downrange [km], NaN where none) and "landable" (1 where both are there, else NaN)."""
        if self._surface is None:
            from envelope.surface import Surface

            by_point: dict[tuple, dict[str, float]] = {}
            for s in self.solutions:
                vals = by_point.setdefault(_point(s)[:3], {})
                if s.converged and s.downrange_km is not None:
                    vals[s.objective] = s.downrange_km
            pts = sorted(by_point)
            fields = {o: [by_point[p].get(o, math.nan) for p in pts] for o in ("min", "max")}
            fields["landable"] = [1.0 if len(by_point[p]) == 2 else math.nan for p in pts]
            self._surface = Surface(pts, fields)
        return self._surface

    def edges(self) -> list:
        """The neighbouring solved entry states along v0, gamma0 and h0 (``envelope.surface.edges``)."""
        from envelope.surface import edges

        return edges(_point(s)[:3] for s in self.solutions)

    def min_range_km(self, v0: float, gamma0_deg: float, h0: float) -> float | None:
        """The minimum downrange [km] interpolated between solved entry states (``envelope.surface``:
        linear on the Delaunay triangulation in (ln v0, gamma0, h0)); None outside the hull of the solved
        states or next to a state without a converged minimum."""
        return self._edge_value("min", v0, gamma0_deg, h0)

    def max_range_km(self, v0: float, gamma0_deg: float, h0: float) -> float | None:
        """The maximum downrange [km], interpolated as :meth:`min_range_km`."""
        return self._edge_value("max", v0, gamma0_deg, h0)

    def _edge_value(self, objective: str, v0: float, gamma0_deg: float, h0: float) -> float | None:
        value, _, _ = self.surface().evaluate(objective, v0, gamma0_deg, h0)
        return None if math.isnan(value[0]) else float(value[0])

    def contains(self, v0: float, gamma0_deg: float, h0: float, range_km: float) -> Containment:
        """Is an entry at (v0, gamma0_deg, h0), ``range_km`` from the pad (downrange), landable?

        At a solved entry state: inside when its converged min <= range_km <= max (uncertainty 0).
        Between solved states: min and max interpolated linearly on the triangulation of the solved states
        in (ln v0, gamma0, h0) (``envelope.surface``), only inside their hull.  ``uncertainty_km`` is half
        the spread of each bound over the vertices used; the answer is ``certain`` only when the distance
        to the nearer bound exceeds it and every vertex is landable.  A state next to one without a
        verified landing (between an infeasible and a feasible state) is reported uncertain, not inside.
        """
        surf = self.surface()
        missing = [o for o in ("min", "max") if not any(s.objective == o for s in self.solutions)]
        if self.solutions and missing:
            return Containment(False, None, None, math.inf, False,
                               f"the envelope holds no {missing[0]} downrange solve: contains needs both objectives")
        idx, w, why = surf.locate(v0, gamma0_deg, h0)
        if why[0]:
            return Containment(False, None, None, math.inf, False, why[0])
        used = idx[0][idx[0] >= 0]
        landable = ~np.isnan(surf.values["landable"][used])
        if not landable.all():
            reason = ("this entry state has no verified landing (min and max): beyond the envelope's edge"
                      if used.size == 1 else
                      "between solved entry states with and without a verified landing: at the envelope's edge, "
                      "uncertain" if landable.any() else
                      "no neighbouring solved entry state has a verified landing: beyond the envelope's edge")
            return Containment(False, None, None, math.inf, False, reason)
        wk = w[0][idx[0] >= 0]
        mn = float(np.dot(wk, surf.values["min"][used]))
        mx = float(np.dot(wk, surf.values["max"][used]))
        unc = 0.5 * max(surf.spread("min", idx[0]), surf.spread("max", idx[0]))
        inside = mn <= range_km <= mx
        margin = min(abs(range_km - mn), abs(mx - range_km))
        return Containment(inside, mn, mx, unc, margin > unc, "" if inside else "outside [min, max] downrange")

    # ------------------------------------------------------------------ outputs (envelope.report, envelope.figures)
    def summary_markdown(self) -> str:
        """The envelope report's summary section as Markdown."""
        from envelope.report import summary_markdown

        return summary_markdown(self)

    def thesis_comparison_markdown(self) -> str:
        """This envelope beside the thesis's tables (the replication cases), as Markdown."""
        from envelope.thesis import comparison_markdown

        return comparison_markdown(self)

    def plot(self, out_dir: Path) -> list[Path]:
        """The landable band and the footprint per entry altitude, as PNG files in ``out_dir``."""
        from envelope.figures import plot

        return plot(self, out_dir)

    def plot_trajectories(self, out_dir: Path, picks: Sequence[tuple[float, float, float, str]] | None = None) -> list[Path]:
        """Trajectory figures of the picked (v0, gamma0_deg, h0, objective) cases into ``out_dir``; the paths written."""
        from envelope.figures import plot_trajectories

        return plot_trajectories(self, out_dir, picks)

    def write_outputs(self, out_dir: Path) -> list[Path]:
        """envelope.csv, the figures and report.md in ``out_dir`` (nothing outside it).  Beside the thesis's
        tables the report states that the thesis's values are not reference answers (``envelope.thesis``)."""
        from envelope.report import write_outputs

        return write_outputs(self, out_dir)

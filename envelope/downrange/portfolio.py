"""The portfolio of starts: a plain ``solve_downrange`` returns the best verified answer of several.

The downrange problems have nearby local optima and the start decides which one IPOPT finds (issue 14:
``solve_downrange("ariane-lfbb", 1000, -30, 80e3, "max")`` 475.8 km from the simulated descent, 522.8 km
continued from the 100 m/s maximum, both verified).  So one solve runs, in a fixed order, one ``Attempt``
(``solve``: first solve, mesh refinement, verification with Bellman repair) per start:

1. the neighbour given as ``guess=`` (continuation; a sweep passes its nearest solved neighbour);
2. each guess family of ``SolverSettings.portfolio`` (``guess_families``), in the order given;
3. ``"continuation"`` in the portfolio: a homotopy in the entry speed (``ContinuationAttempt``): the same
   entry solved first at a low speed (``continuation_speed``), refined but not verified, whose longest
   glide is easy to find, then the requested entry from that trajectory (``guess.neighbour_guess``);
4. ``"mesh"`` in the portfolio: the first fallback mesh (``mesh_fallbacks``) from the simulated descent.

An entry ``"name@min"`` or ``"name@max"`` is a start for that objective only (the glides are starts for
the longest flights; measured: docs/optimal-control.md, "Portfolio of starts").

Every start of one mesh solves the same cached NLP (``problems.cache``; the entry state and objective
are NLP parameters), so the portfolio costs solves, not builds; the mesh variant builds its NLP once per
process.  The answer is the best verified downrange; ties keep the earlier start (deterministic).  When
no start is verified the fallback meshes are solved as before (``mesh_attempts``), unless the entry state
is confirmed infeasible: no start found a point IPOPT accepts and at least ``solve.CONFIRMING_STARTS``
of them end in IPOPT's local infeasibility (the portfolio's starts are each other's confirmation; a
portfolio whose only start ends so runs ``CONFIRMING_START``, the alternative descent, with IPOPT's
``expect_infeasible_problem``).  The answer is then "infeasible", naming the limit that binds at the
first infeasible start's last point (another mesh does not cure it).  The answer's
``verification["portfolio"]`` records every start (label, status, downrange, work; a continuation its
low-speed stage), the distinct
verified local optima (``optima_deg``: equal within ``OPTIMA_RTOL``), their relative ``spread`` and the
winning start; ``iterations`` and ``solve_seconds`` are the sum over all starts.
"""

from __future__ import annotations


from envelope.downrange.guess import NEAR_ENERGY_RATIO, energy_above_landing, neighbour_guess, simulated_guess
from envelope.downrange.guess_families import family_guess
from envelope.downrange.solve import CONFIRMING_STARTS, INFEASIBLE_STATUSES, Attempt, Entry, infeasible_reason
from envelope.planet import Planet
from envelope.solution import Solution

#: Two verified answers closer than this (relative) are one local optimum.
OPTIMA_RTOL = 1e-3
#: How ``verification["attempts"]`` names a start (the default descent kept its name).
ATTEMPT_LABELS = {"descent": "simulated descent"}
#: The portfolio entry that is a mesh variant, not a guess family.
MESH_START = "mesh"
#: The portfolio entry that is the continuation in the entry speed (``ContinuationAttempt``).
CONTINUATION_START = "continuation"
#: Entry speeds [m/s] a continuation may start from (``continuation_speed``).  100 m/s: its maxima are
#: found from the simulated descent and continue to the booster's 1000 m/s ones 0.02-11 % longer than the
#: best other start, limits off (docs/optimal-control.md, "Continuation start").
CONTINUATION_SPEEDS = (100.0,)
#: A continuation starts at most at v0 / CONTINUATION_RATIO (a lower entry speed, not a copy of the entry).
CONTINUATION_RATIO = 2.0
#: The start that confirms (or refutes) the local infeasibility a lone start reports (``_confirmation``).
CONFIRMING_START = ("alternative descent", lambda prob, x0: simulated_guess(prob, x0, variant="alternative"))


class NotApplicable(Exception):
    """A start whose guess family does not apply to this problem (``family_guess`` returned None)."""


class StartAttempt(Attempt):
    """An ``Attempt`` whose first solve starts from one guess only, made by ``start = (label, maker)``
    with ``maker(problem, x0) -> Guess | None`` (no fallback guess: the portfolio's other starts are
    the alternatives); ``run`` raises ``NotApplicable`` when the maker gives no guess."""

    def __init__(self, *args, start: tuple[str, object], expect_infeasible: bool = False):
        super().__init__(*args)
        self.start_label, self.make_guess = start
        self.expect_infeasible = expect_infeasible

    def _first_solve(self):
        g = self.make_guess(self.problem, self.x0)
        if g is None:
            raise NotApplicable(self.start_label)
        r = self._solve(self.params, g, expect_infeasible=self.expect_infeasible)
        return r, [{"guess": ATTEMPT_LABELS.get(self.start_label, self.start_label), "status": r.status, "iterations": int(r.iterations),
                    "solve_seconds": float(r.solve_seconds)}]


def continuation_speed(planet, entry: Entry) -> float | None:
    """The entry speed [m/s] the continuation to ``entry`` starts from, or None: the highest of
    ``CONTINUATION_SPEEDS`` at most v0 / ``CONTINUATION_RATIO`` whose specific energy above the landing
    site (``guess.energy_above_landing``) is within ``guess.NEAR_ENERGY_RATIO`` of the entry's (the rule by which a
    neighbour is near for a maximum: at 80 km 100 m/s reaches up to ~1250 m/s; from 100 m/s to 5000 m/s,
    10x in energy, is not a continuation)."""
    e0 = energy_above_landing(planet, entry.v0, entry.h0)
    lows = [v for v in CONTINUATION_SPEEDS if v * CONTINUATION_RATIO <= entry.v0
            and 0.0 < e0 <= NEAR_ENERGY_RATIO * energy_above_landing(planet, v, entry.h0)]
    return max(lows) if lows else None


class ContinuationAttempt(StartAttempt):
    """The continuation start (module docstring): ``run`` first solves the same entry at
    ``continuation_speed`` (an ``Attempt`` from the simulated descent on the same cached NLP: the entry
    state is a parameter, so it costs solves, not a build; refined, not verified: only its trajectory is
    used), then this entry from that trajectory.  The low-speed solve's IPOPT work is counted in this
    start's, its attempts are listed before this entry's, and ``verification["continuation"]`` records it.
    Raises ``NotApplicable`` when no continuation speed applies or the low-speed solve gives no trajectory."""

    def __init__(self, *args):
        super().__init__(*args, start=(CONTINUATION_START, None))

    def run(self, verify: bool) -> Solution:
        s, e = self.settings, self.entry
        low = continuation_speed(Planet(radius=float(s.planet_radius), mu=float(s.planet_mu)), e)
        if low is None:
            raise NotApplicable(CONTINUATION_START)
        first = Attempt(self.vehicle, self.settings, self.aero, Entry(low, e.gamma0_deg, e.h0, e.objective), None,
                        dict(self.base, v0=low), self.precheck).run(verify=False)
        if not first.arrays:
            raise NotApplicable(CONTINUATION_START)
        self.make_guess = lambda prob, x0: neighbour_guess(prob, first.arrays, x0)
        self.iterations, self.solve_seconds = int(first.iterations), float(first.solve_seconds)
        sol = super().run(verify)
        before = [dict(a, guess=f"{a['guess']} at {low:g} m/s") for a in first.verification.get("attempts", [])]
        sol.verification["attempts"] = before + list(sol.verification.get("attempts", []))
        sol.verification["continuation"] = {"from_v0": low, "downrange_deg": first.downrange_deg,
                                            "iterations": int(first.iterations),
                                            "solve_seconds": float(first.solve_seconds)}
        return sol


def _mesh_variant(settings, ends: str, clustering: float):
    return settings.model_copy(update=dict(mesh_cluster_ends=ends, mesh_clustering=float(clustering),
                                           mesh_fallbacks=[], portfolio=()))


def solve_portfolio(vehicle, settings, aero, entry, guess, base: dict, precheck: dict, verify: bool) -> Solution:
    """The best verified answer of the portfolio's starts (module docstring).  ``settings`` the typed
    ``SolverSettings``, ``entry`` a ``solve.Entry``, ``guess`` a neighbour's arrays or None, ``base``
    the Solution fields of the request, ``precheck`` the pre-check's numbers."""
    shared = _mesh_variant(settings, settings.mesh_cluster_ends, settings.mesh_clustering)  # one cached NLP
    # per mesh, whatever the portfolio and the fallback meshes (settings that do not change the NLP)
    args = (vehicle, shared, aero, entry, None, base, precheck)
    tried: list[tuple[str, Solution]] = []
    starts = _starts(settings, guess, entry.objective)
    for label, make in starts if verify else starts[:1]:  # unverified answers cannot be ranked
        if label == MESH_START:
            if settings.mesh_fallbacks:
                alt = _mesh_variant(shared, *settings.mesh_fallbacks[0])
                tried.append((label, Attempt(vehicle, alt, *args[2:]).run(verify)))
            continue
        try:
            attempt = (ContinuationAttempt(*args) if label == CONTINUATION_START
                       else StartAttempt(*args, start=(label, make)))
            tried.append((label, attempt.run(verify)))
        except NotApplicable:
            continue
    if not tried:  # no family applies (e.g. the pitch model): the solver's own guesses
        tried.append(("descent", Attempt(vehicle, shared, aero, entry, guess, base, precheck).run(verify)))
    i_infeasible = _confirmation(tried, lambda: StartAttempt(*args, start=CONFIRMING_START, expect_infeasible=True)
                                 .run(verify))
    if verify and settings.mesh_fallbacks and i_infeasible is None and not any(s.converged for _, s in tried):
        for ends, clustering in settings.mesh_fallbacks:
            alt = _mesh_variant(shared, ends, clustering)
            tried.append((f"{MESH_START} {ends} {clustering:g}",
                          Attempt(vehicle, alt, aero, entry, guess, base, precheck).run(verify)))
    best = _best(tried, entry.objective, base["settings"], 0 if i_infeasible is None else i_infeasible)
    best.build_seconds = float(sum(s.build_seconds for _, s in tried))
    if i_infeasible is not None:
        attempts = [a for _, s in tried for a in s.verification.get("attempts", [])]
        best.status = "infeasible"
        best.reason = infeasible_reason(best.verification["binding"], attempts,
                                        best.verification.get("largest_violations", []))
    return best


def _ends_infeasible(solution: Solution) -> int:
    """How many of the start's IPOPT runs ended in local infeasibility, when none found a point IPOPT
    accepts (a Solution without a trajectory); else 0."""
    if solution.arrays:
        return 0
    return sum(a["status"] in INFEASIBLE_STATUSES for a in solution.verification.get("attempts", []))


def _confirmation(tried: list, confirm) -> int | None:
    """The index of the first start ending in local infeasibility when the entry state is confirmed
    infeasible (module docstring), else None; ``confirm()`` runs the confirming start, appended to
    ``tried``, when every start tried so far ended so but fewer than CONFIRMING_STARTS times."""
    if any(s.arrays for _, s in tried):
        return None
    counts = [_ends_infeasible(s) for _, s in tried]
    confirmed_before = any(a["guess"] == CONFIRMING_START[0]
                           for _, s in tried for a in s.verification.get("attempts", []))
    if 0 < sum(counts) < CONFIRMING_STARTS and all(counts) and not confirmed_before:
        try:
            tried.append((CONFIRMING_START[0], confirm()))
        except NotApplicable:
            return None
        if tried[-1][1].arrays:
            return None
        counts.append(_ends_infeasible(tried[-1][1]))
    if sum(counts) < CONFIRMING_STARTS:
        return None
    return next(i for i, c in enumerate(counts) if c)


def _starts(settings, guess: dict | None, objective: str) -> list[tuple[str, object]]:
    """(label, guess maker) of every start for ``objective``, in the portfolio's order (module
    docstring); an entry "name@min" / "name@max" is a start for that objective only."""
    out: list[tuple[str, object]] = []
    if guess is not None:
        out.append(("neighbour", lambda prob, x0: neighbour_guess(prob, guess, x0)))
    for entry in settings.portfolio:
        name, _, only = entry.partition("@")
        if only and only != objective:
            continue
        out.append((name, None if name in (MESH_START, CONTINUATION_START) else (lambda prob, x0, n=name: family_guess(prob, x0, n))))
    return out


def distinct_optima(values: list[float], rtol: float = OPTIMA_RTOL) -> list[float]:
    """The sorted values with those within ``rtol`` (relative to the larger magnitude) of the previous
    kept one merged: the distinct local optima of a set of verified answers."""
    out: list[float] = []
    for x in sorted(values):
        if not out or abs(x - out[-1]) > rtol * max(abs(x), abs(out[-1]), 1e-12):
            out.append(x)
    return out


def _start_record(label: str, s: Solution) -> dict:
    """One start of ``verification["portfolio"]["starts"]`` (a continuation with its low-speed stage)."""
    out = {"start": label, "status": s.status, "downrange_deg": s.downrange_deg, "iterations": int(s.iterations),
           "solve_seconds": float(s.solve_seconds)}
    if "continuation" in s.verification:
        out["continuation"] = s.verification["continuation"]
    return out


def _best(tried: list[tuple[str, Solution]], objective: str, settings: dict, i_none: int = 0) -> Solution:
    """The start with the best verified downrange (ties: the earlier; none verified: start ``i_none``),
    carrying the work of all and the portfolio record."""
    sign = 1.0 if objective == "max" else -1.0
    verified = [(i, s) for i, (_, s) in enumerate(tried) if s.converged and s.downrange_deg is not None]
    if verified:
        i_best = max(verified, key=lambda p: (sign * p[1].downrange_deg, -p[0]))[0]
    else:
        i_best = i_none
    label, best = tried[i_best]
    values = [s.downrange_deg for _, s in verified]
    optima = distinct_optima(values)
    spread = (max(values) - min(values)) / abs(best.downrange_deg) if len(values) > 1 and best.downrange_deg else 0.0
    best.verification["portfolio"] = {
        "starts": [_start_record(lab, s) for lab, s in tried],
        "optima_deg": optima, "spread": float(spread), "best_start": label if verified else None}
    best.verification["mesh_attempts"] = [
        {"mesh_cluster_ends": s.verification.get("mesh_cluster_ends"), "status": s.status, "reason": s.reason,
         "downrange_deg": s.downrange_deg, "iterations": int(s.iterations), "solve_seconds": float(s.solve_seconds)}
        for lab, s in tried if lab.startswith(MESH_START) or lab == tried[0][0]]
    best.iterations = int(sum(s.iterations for _, s in tried))
    best.solve_seconds = float(sum(s.solve_seconds for _, s in tried))
    best.settings = settings
    return best

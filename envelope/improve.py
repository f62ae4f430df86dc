"""Sweeps improve to a fixed point: every case re-solved from each solved neighbour (issue 14 item 2).

After ``envelope.sweep.generate`` has solved the grid (and bisected it), a case whose neighbour's
trajectory leads to a better verified answer was not at its best.  Each pass:

1. lists the *pairs* (case, neighbour): the nearest solved states on either side along v0, gamma0 and
   h0 (the other two coordinates equal; the same objective), and the pairs of every failed physical
   bound (``envelope.consistency.extra_starts``);
2. skips the pairs already tried with the neighbour's current answer: each row records in
   ``verification["improvement"]["tried"]`` the neighbours' answers it was re-solved from, so a pass
   that is interrupted resumes where it stopped, and a pair is tried again only when the neighbour's
   answer changed;
3. re-solves the case from the neighbour's trajectory (``guess=``; the default solver with an empty
   portfolio, so that start alone), on the sweep's executor;
4. replaces the stored case when the re-solve is verified and better by more than ``rtol`` (relative),
   recording the neighbour and the answers before and after.

Passes repeat until one replaces nothing (at most ``max_passes``, a guard).  Every re-solve's IPOPT work
is added to its case (``iterations``, ``solve_seconds``); an improved case keeps its first answer in
``verification["improvement"]`` (``first_deg``, ``history``), from which the envelope report counts the
cases improved and by how much (``summary_markdown``).  ``improve`` returns the passes' counts.  Concurrent sweeps on
one store do not share this pass (no claims): both may re-solve a pair, and a row is only ever
replaced by a better verified answer.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Iterable

from envelope import consistency
from envelope.solution import Solution

log = logging.getLogger(__name__)

#: A re-solve replaces a case when it is better by more than this (relative): above the spread of one
#: local optimum across meshes (1e-5 for the glider maxima, issue 14) and below the 0.5 % promised.
IMPROVE_RTOL = 1e-3
#: Guard on the number of passes (each pass needs a replacement to be followed by another).
MAX_PASSES = 10

Case = consistency.Case


@dataclass(frozen=True)
class Improvement:
    """Settings of the fixed-point pass: ``rtol`` (replacement threshold), ``max_passes``."""

    rtol: float = IMPROVE_RTOL
    max_passes: int = MAX_PASSES

    def __post_init__(self) -> None:
        if not (0.0 <= self.rtol < 1.0) or isinstance(self.max_passes, bool) or not isinstance(self.max_passes, int) \
                or self.max_passes < 1:
            raise ValueError(f"improve rtol = {self.rtol!r}, max_passes = {self.max_passes!r}: need 0 <= rtol < 1 "
                             "and a whole number max_passes >= 1")

    @classmethod
    def of(cls, value) -> "Improvement | None":
        """None / False: off; True: defaults; a dict of the fields; an Improvement."""
        if value is None or value is False or isinstance(value, cls):
            return value or None
        settings = {} if value is True else value
        if not isinstance(settings, dict) or set(settings) - {"rtol", "max_passes"}:
            raise ValueError(f"improve = {value!r}: allowed None, True, False, a dict of rtol / max_passes")
        return cls(**settings)


def neighbour_pairs(cases: Iterable[Case]) -> list[tuple[Case, Case]]:
    """(case, neighbour) for the nearest state on either side along each axis, same objective."""
    cases = sorted(set(cases))
    out = []
    for c in cases:
        for axis in range(3):
            line = sorted((o for o in cases if o[3] == c[3] and all(o[k] == c[k] for k in range(3) if k != axis)),
                          key=lambda o: o[axis])
            i = line.index(c)
            out += [(c, line[j]) for j in (i - 1, i + 1) if 0 <= j < len(line)]
    return out


def better(new: Solution, old: Solution | None, rtol: float) -> bool:
    """Whether ``new`` is a verified answer better than ``old``'s by more than ``rtol`` (relative)."""
    if not new.converged or new.downrange_deg is None:
        return False
    if old is None or not old.converged or old.downrange_deg is None:
        return True
    gain = new.downrange_deg - old.downrange_deg
    if new.objective == "min":
        gain = -gain
    return gain > rtol * max(abs(old.downrange_deg), 1e-12)


def _marker(key: str, sol: Solution) -> str:
    """What identifies a neighbour's answer in a case's ``tried`` list."""
    return f"{key}:{sol.downrange_deg!r}"


def improve(run, keys: dict[Case, str], tol: Improvement, label: str) -> dict:
    """The fixed-point pass (module docstring) over the cases ``keys`` ({case: store key}).  ``run``
    gives ``get(key)``, ``put(key, sol)``, ``submit(case, key, neighbour_sol)`` (a future of the
    re-solve) and ``wait(futures)`` (the finished ones).  Returns the record for the report."""
    passes, improved = [], {}
    for n in range(1, tol.max_passes + 1):
        jobs = _jobs(run, keys)
        replaced = _run_jobs(run, keys, jobs, tol, improved)
        passes.append({"resolves": len(jobs), "replaced": replaced})
        log.info("%s improvement pass %d: %d re-solves, %d cases improved", label, n, len(jobs), replaced)
        if not replaced:
            break
    else:
        log.warning("%s: improvement stopped after %d passes with cases still improving", label, tol.max_passes)
    gains = sorted(improved.values(), reverse=True)
    return {"rtol": tol.rtol, "passes": passes, "cases_improved": len(gains),
            "gains_percent": [round(100.0 * g, 4) for g in gains]}


def _jobs(run, keys: dict[Case, str]) -> list[tuple[Case, Case]]:
    """The (case, neighbour) pairs not yet tried with the neighbour's current verified answer."""
    sols = {c: run.get(k) for c, k in keys.items()}
    solved = [c for c, s in sols.items() if s is not None and s.converged]
    pairs = neighbour_pairs(solved) + consistency.extra_starts(consistency.check(sols[c] for c in solved))
    out, seen = [], set()
    for case, nb in pairs:
        s, ns = sols.get(case), sols.get(nb)
        if s is None or ns is None or not ns.converged or not ns.arrays or (case, nb) in seen:
            continue
        seen.add((case, nb))
        if _marker(keys[nb], ns) not in (s.verification.get("improvement") or {}).get("tried", []):
            out.append((case, nb))
    return out


def _run_jobs(run, keys, jobs, tol: Improvement, improved: dict) -> int:
    """Submit the jobs (at most the executor's capacity in flight), fold each result into its case."""
    replaced, pending, todo = 0, {}, list(jobs)
    while todo or pending:
        while todo and len(pending) < run.capacity():
            case, nb = todo.pop(0)
            pending[run.submit(case, keys[case], run.get(keys[nb]))] = (case, nb)
        for fut in run.wait(list(pending)):
            case, nb = pending.pop(fut)
            try:
                new = fut.result()
            except Exception as err:  # a crash of one re-solve leaves the case as it was
                log.warning("improvement re-solve of %s from %s raised %s: %s", case, nb, type(err).__name__, err)
                new = None
            replaced += _fold(run, keys, case, nb, new, tol, improved)
    return replaced


def _fold(run, keys, case: Case, nb: Case, new: Solution | None, tol: Improvement, improved: dict) -> int:
    """Record the tried pair in the stored case, replacing it by ``new`` when better; 1 if replaced."""
    key, old = keys[case], run.get(keys[case])
    marker = _marker(keys[nb], run.get(keys[nb]))
    record = dict(old.verification.get("improvement") or {})
    record["tried"] = list(record.get("tried", [])) + [marker]
    work = (0, 0.0) if new is None else (int(new.iterations), float(new.solve_seconds))
    won = new is not None and better(new, old, tol.rtol)
    if won:
        gain = abs(new.downrange_deg - old.downrange_deg) / max(abs(old.downrange_deg or 0.0), 1e-12)
        record.setdefault("first_deg", old.downrange_deg)
        record["history"] = list(record.get("history", [])) + [
            {"from": list(nb), "before_deg": old.downrange_deg, "after_deg": new.downrange_deg}]
        improved[case] = improved.get(case, 0.0) + gain
        keep = new
        keep.settings = old.settings
        keep.verification["portfolio_of_first_solve"] = (old.verification.get("portfolio_of_first_solve")
                                                         or old.verification.get("portfolio"))
    else:
        keep = old
    keep.verification["improvement"] = record
    keep.iterations = int(old.iterations) + work[0]
    keep.solve_seconds = float(old.solve_seconds) + work[1]
    run.put(key, keep)
    return int(won)


def summary_markdown(solutions: Iterable[Solution]) -> list[str]:
    """The report's lines on the improvement pass, from the stored rows: re-solves tried, cases
    improved, and the gain of each improved case over its first answer."""
    sols = [s for s in solutions if s.verification.get("improvement")]
    if not sols:
        return ["- no improvement pass recorded (a sweep without one, or nothing to compare)"]
    tried = sum(len(s.verification["improvement"].get("tried", [])) for s in sols)
    gains = []
    for s in sols:
        rec = s.verification["improvement"]
        if rec.get("history") and s.downrange_deg is not None and rec.get("first_deg"):
            gains.append((abs(s.downrange_deg - rec["first_deg"]) / abs(rec["first_deg"]), s))
    lines = [f"- {tried} re-solve(s) from neighbours or failed bounds; {len(gains)} case(s) improved by more "
             f"than {IMPROVE_RTOL:.1%}" + (f", median {100 * sorted(g for g, _ in gains)[len(gains) // 2]:.2f} %, "
                                          f"largest {100 * max(g for g, _ in gains):.2f} %" if gains else "")]
    for g, s in sorted(gains, key=lambda p: -p[0])[:10]:
        lines.append(f"  - {s.v0:g} m/s {s.gamma0_deg:g} deg h0 {s.h0 / 1e3:g} km {s.objective}: "
                     f"+{100 * g:.2f} % ({s.verification['improvement']['first_deg']:.4g} -> {s.downrange_deg:.4g} deg)")
    return lines

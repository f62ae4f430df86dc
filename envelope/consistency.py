"""Physical consistency checks of an envelope: bounds between cases that any set of true optima obeys.

A verified answer is a *local* optimum (docs/optimal-control.md, "Known limits"); comparing cases
against each other exposes some that are not the global one.  Three bounds (docs/optimal-control.md,
"Consistency checks", says why each holds):

* ``order``: at one entry state the maximum is at least the minimum (both are downranges of feasible
  landings, one the largest, one the smallest) -- exact, to ``ORDER_ABS_TOL_KM``;
* ``near-rest``: entries at speeds up to ``NEAR_REST_SPEED`` at one altitude reach the same maximum at
  every entry angle, within ``NEAR_REST_RTOL`` (issue 14: 1.5 %);
* ``vertical-energy``: vertical entries (gamma0 = -90 deg) at one altitude up to ``FREE_FALL_SPEED``:
  the faster one's maximum is at least the slower one's, within ``NEAR_REST_RTOL`` (it is the free fall
  of a near-rest entry started (v_b^2 - v_a^2) / 2g higher).

``check(solutions)`` returns every ``Finding``; a finding that fails names the case that should do
better (``worse``) and the case whose answer shows it can (``better``): the improvement pass
(``envelope.improve``) re-solves ``worse`` from ``better``'s trajectory before the case is called done.
Only converged (verified) solutions are compared.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Iterable

from envelope.solution import Solution

#: Speeds up to this are "near rest" at entry [m/s] (the thesis grid's 10 m/s entries).
NEAR_REST_SPEED = 20.0
#: Relative tolerance of the near-rest and vertical-energy bounds (issue 14: 1.5 %).
NEAR_REST_RTOL = 0.015
#: Vertical entries up to this speed are compared by energy [m/s]: the free-fall height
#: (v^2 / 2g = 1.1 km at 150 m/s) stays above the sensible atmosphere of an 80 km entry.
FREE_FALL_SPEED = 150.0
#: ``order``: a maximum below the minimum by more than this is a failure [km] (the verification's
#: absolute downrange floor, ``SolverSettings.downrange_abs_tol_m`` = 500 m).
ORDER_ABS_TOL_KM = 0.5

Case = tuple[float, float, float, str]  # (v0, gamma0_deg, h0, objective)


@dataclass(frozen=True)
class Finding:
    """One comparison: which bound, whether it holds, the two cases and their downranges [km]."""

    check: str
    passed: bool
    worse: Case
    better: Case
    worse_km: float
    better_km: float
    message: str

    def as_dict(self) -> dict:
        return asdict(self)


def _case(s: Solution) -> Case:
    return (float(s.v0), float(s.gamma0_deg), float(s.h0), s.objective)


def _finding(check: str, worse: Solution, better: Solution, limit_km: float, why: str) -> Finding:
    """``worse`` should reach at least ``limit_km`` (a bound from ``better``)."""
    ok = worse.downrange_km >= limit_km
    msg = (f"{why}: {worse.v0:g} m/s {worse.gamma0_deg:g} deg {worse.objective} {worse.downrange_km:.2f} km "
           f"{'>=' if ok else '<'} {limit_km:.2f} km from {better.v0:g} m/s {better.gamma0_deg:g} deg "
           f"{better.objective} {better.downrange_km:.2f} km")
    return Finding(check, ok, _case(worse), _case(better), worse.downrange_km, better.downrange_km, msg)


def check(solutions: Iterable[Solution]) -> list[Finding]:
    """Every bound of the module docstring on the converged solutions (one vehicle)."""
    sols = [s for s in solutions if s.converged and s.downrange_km is not None]
    by_case = {_case(s): s for s in sols}
    out: list[Finding] = []
    for (v0, g0, h0, obj), smax in sorted(by_case.items()):
        smin = by_case.get((v0, g0, h0, "min"))
        if obj == "max" and smin is not None:
            out.append(_finding("order", smax, smin, smin.downrange_km - ORDER_ABS_TOL_KM, "max >= min"))
    for h0 in sorted({s.h0 for s in sols}):
        maxima = [s for s in sols if s.objective == "max" and s.h0 == h0]
        rest = sorted((s for s in maxima if s.v0 <= NEAR_REST_SPEED), key=lambda s: (s.v0, -s.gamma0_deg))
        if len(rest) > 1:
            top = max(rest, key=lambda s: s.downrange_km)
            out += [_finding("near-rest", s, top, top.downrange_km * (1.0 - NEAR_REST_RTOL),
                             f"near-rest maxima within {NEAR_REST_RTOL:.1%}") for s in rest if s is not top]
        vertical = sorted((s for s in maxima if s.gamma0_deg == -90.0 and s.v0 <= FREE_FALL_SPEED), key=lambda s: s.v0)
        for a, b in zip(vertical, vertical[1:]):
            if b.v0 > a.v0:
                out.append(_finding("vertical-energy", b, a, a.downrange_km * (1.0 - NEAR_REST_RTOL),
                                    "a faster vertical entry reaches at least as far"))
    return out


def failures(findings: Iterable[Finding]) -> list[Finding]:
    return [f for f in findings if not f.passed]


def extra_starts(findings: Iterable[Finding]) -> list[tuple[Case, Case]]:
    """(case to re-solve, case whose trajectory to start from) for every failed bound; for ``order`` both
    ways (the maximum from the minimum's trajectory, the minimum from the maximum's)."""
    pairs: list[tuple[Case, Case]] = []
    for f in failures(findings):
        pairs.append((f.worse, f.better))
        if f.check == "order":
            pairs.append((f.better, f.worse))
    return pairs


def summary_markdown(findings: list[Finding]) -> list[str]:
    """The report's lines: per check how many comparisons and failures, then each failure."""
    lines = []
    for name in ("order", "near-rest", "vertical-energy"):
        fs = [f for f in findings if f.check == name]
        if fs:
            bad = failures(fs)
            lines.append(f"- `{name}`: {len(fs)} comparison(s), {len(bad)} failed")
            lines += [f"  - {f.message}" for f in bad]
    return lines or ["- no two cases to compare"]

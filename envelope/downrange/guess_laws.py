"""Control laws of the simulated descents that start the downrange solves (``guess``): trimmed, and inside
the vehicle's limits where a simple law can be.

``TrimGrid`` tabulates, once per problem, on a Mach x alpha grid, the ganged flap deflection that zeroes
the pitching moment about the centre of gravity (Cm(M, alpha, delta) = 0 by linear interpolation between
the deflections of a grid over the common flap limits; the aerokit.trim rule "ganged", here only for
guesses) and the trimmed CL, CD there; where Cm keeps one sign the point is untrimmable.  Without trim
(settings ``trim = "none"``) the grid holds the undeflected coefficients and every point counts as
trimmable.

Glider law (``glider_law``), for a vehicle with a load-factor or dynamic-pressure limit: descending
steeply (gamma < PULL_OUT_GAMMA_DEG), the largest trimmable alpha inside the alpha window (the pull-out
at the highest altitude: measured at a fixed alpha on the Orbiter-like glider, 1000 m/s, -30 deg at
80 km, peak 7.5 g / 100 kPa at 10 deg, 5.5 g / 15 kPa at 45 deg; a law that lowers alpha to keep the load
below its limit dives deeper and ends at 90 kPa); otherwise the trimmable alpha nearest the glide alpha.
Booster law (``booster_attitude``): engine off, the trimmable alpha of most trimmed drag (belly first at
alpha 90 deg where that trims, the old guess; the booster trims belly first only subsonic).
"""

from __future__ import annotations

import math

import numpy as np

#: flight-path angle below which the glider law pulls out [deg]
PULL_OUT_GAMMA_DEG = -3.0
#: grid of the trim table: Mach samples, alpha step [deg], deflections per flap range
GRID_MACH = 61
GRID_ALPHA_STEP_DEG = 2.0
GRID_DEFLECTIONS = 12


class TrimGrid:
    """Trimmed ganged deflection and coefficients on a Mach x alpha grid (module docstring)."""

    def __init__(self, problem):
        aero, v = problem.aero, problem.vehicle
        lo, hi = getattr(aero, "mach_range", (0.0, 10.0))
        self.mach = np.linspace(lo, hi, GRID_MACH)
        self.alpha = np.radians(np.arange(-180.0, 180.0 + 1e-9, GRID_ALPHA_STEP_DEG))
        trimmed = problem.settings.trim == "moment"
        if trimmed:
            d_lo = max(f.deflection_min_deg for f in v.flaps)
            d_hi = min(f.deflection_max_deg for f in v.flaps)
            deltas = np.radians(np.linspace(d_lo, d_hi, GRID_DEFLECTIONS))
        else:
            deltas = np.zeros(1)
        M, A, D = np.meshgrid(self.mach, self.alpha, deltas, indexing="ij")
        c = aero(M, A, D)
        if not trimmed:
            self.delta = np.zeros(M.shape[:2])
            self.CL, self.CD, self.ok = c.CL[..., 0], c.CD[..., 0], np.ones(M.shape[:2], bool)
            return
        Cm = c.Cm
        s = np.sign(Cm)
        change = s[..., :-1] * s[..., 1:] <= 0.0  # a root in (delta_k, delta_k+1)
        k = np.where(change.any(axis=-1), np.argmax(change, axis=-1), np.argmin(np.abs(Cm), axis=-1).clip(0, deltas.size - 2))
        i0, i1 = np.indices(k.shape)
        c0, c1 = Cm[i0, i1, k], Cm[i0, i1, k + 1]
        w = np.where(change.any(axis=-1), np.clip(c0 / np.where(c0 - c1 == 0.0, 1.0, c0 - c1), 0.0, 1.0), 0.0)
        self.ok = change.any(axis=-1)
        self.delta = deltas[k] + w * (deltas[k + 1] - deltas[k])
        self.CL = c.CL[i0, i1, k] + w * (c.CL[i0, i1, k + 1] - c.CL[i0, i1, k])
        self.CD = c.CD[i0, i1, k] + w * (c.CD[i0, i1, k + 1] - c.CD[i0, i1, k])

    def row(self, mach: float) -> int:
        return int(np.clip(np.searchsorted(self.mach, mach), 0, self.mach.size - 1))

    def deflection(self, mach: float, alpha: float) -> float:
        """The trimming ganged deflection at the nearest grid point (0 without trim)."""
        j = int(np.argmin(np.abs(np.angle(np.exp(1j * (self.alpha - alpha))))))
        return float(self.delta[self.row(mach), j])


def _window(problem) -> tuple[float, float]:
    lim = problem.vehicle.limits
    if lim.alpha_min_deg is None or lim.alpha_max_deg is None:
        return -math.pi, math.pi
    return math.radians(lim.alpha_min_deg), math.radians(lim.alpha_max_deg)


class _Schedule:
    """alpha and the flap deflection as continuous functions of Mach: one grid point per Mach row of the
    ``TrimGrid`` (``pick(row) -> alpha index``), interpolated linearly in Mach (a smooth law keeps the
    simulated descent's integrator from stepping at every table cell)."""

    def __init__(self, grid: TrimGrid, pick):
        idx = [pick(i) for i in range(grid.mach.size)]
        self.mach = grid.mach
        self.alpha = np.array([grid.alpha[j] for j in idx])
        self.delta = np.array([grid.delta[i, j] for i, j in enumerate(idx)])

    def __call__(self, mach: float) -> tuple[float, float]:
        return float(np.interp(mach, self.mach, self.alpha)), float(np.interp(mach, self.mach, self.delta))


def glider_law(problem, grid: TrimGrid, glide_alpha: float):
    """(t, state view) -> {"alpha": .., "delta_<group>": ..} (module docstring); between gamma =
    PULL_OUT_GAMMA_DEG and 0 the pull-out and glide schedules are blended (cubic smoothstep).  The speed
    of sound is looked up at max(h, 0): an integrator's trial stage may dip below the ground before the
    switch event stops it (shuttle 10 m/s 0 deg: a stage at -14 km)."""
    dyn = problem.dynamics
    a_lo, a_hi = _window(problem)
    inside = (grid.alpha >= a_lo - 1e-9) & (grid.alpha <= a_hi + 1e-9)
    flaps = [n for n in dyn.control_names if n.startswith("delta_")]

    def candidates(i):
        cand = np.nonzero(inside & grid.ok[i])[0]
        return cand if cand.size else np.nonzero(inside)[0]

    pull = _Schedule(grid, lambda i: int(candidates(i)[np.argmax(grid.alpha[candidates(i)])]))
    glide = _Schedule(grid, lambda i: int(candidates(i)[np.argmin(np.abs(grid.alpha[candidates(i)] - glide_alpha))]))
    g_lo = math.radians(PULL_OUT_GAMMA_DEG)

    def law(t, s):
        mach = s["V"] / float(np.asarray(dyn.atmosphere(max(s["h"], 0.0)).a).reshape(-1)[0])
        (a1, d1), (a2, d2) = pull(mach), glide(mach)
        x = min(max((s["gamma"] - g_lo) / -g_lo, 0.0), 1.0)
        w = x * x * (3.0 - 2.0 * x)
        out = {"alpha": (1 - w) * a1 + w * a2}
        out.update({f: (1 - w) * d1 + w * d2 for f in flaps})
        return out

    return law


def booster_attitude(problem, grid: TrimGrid):
    """(t, state view) -> {"Theta": .., "delta_<group>": .., "mdot": 0}: engine off, the trimmable alpha of
    most trimmed drag at the current Mach (module docstring)."""
    dyn = problem.dynamics
    flaps = [n for n in dyn.control_names if n.startswith("delta_")]
    belly = int(np.argmin(np.abs(grid.alpha - 0.5 * math.pi)))
    drag = _Schedule(grid, lambda i: belly if grid.ok[i, belly] else int(np.argmax(np.where(grid.ok[i], grid.CD[i], -np.inf))))

    def law(t, s):
        a, d = drag(math.hypot(s["u"], s["w"]) / float(np.asarray(dyn.atmosphere(max(s["h"], 0.0)).a).reshape(-1)[0]))
        out = {"mdot": 0.0, "Theta": math.atan2(s["w"], s["u"]) + a}
        out.update({f: d for f in flaps})
        return out

    return law

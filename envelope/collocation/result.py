"""Solution of a transcribed optimal-control problem, with the interpolation the transcription defines.

Interpolation rule (the same polynomials the collocation equations were written for):

* states: in element i = [t_i, t_{i+1}] the state is the degree-d Lagrange polynomial through its
  d + 1 nodes (t_i and the d Radau points, the last of which is t_{i+1}); the state is continuous
  across elements, its derivative is not;
* controls: controls exist only at the d Radau points of each element (none at t = 0).  Between them
  they are given by the degree d - 1 Lagrange polynomial through the element's d control values,
  extrapolated on [t_i, first Radau point); controls are not continuous across elements.
  This is a reconstruction: the NLP itself sees controls only at the collocation points.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .radau import radau_tables


@dataclass(frozen=True)
class ActiveBound:
    """A bound met at the solution (within ``tol`` in scaled units, see ``Transcription``).

    kind: "state", "control", "path" or "t_final"; side: "lower" or "upper"; times: where it is met
    (state nodes for states, collocation points for controls and path constraints, tf for t_final).
    Fixed values (initial/final conditions with lower == upper) are not listed.
    """

    kind: str
    name: str
    side: str
    times: np.ndarray

    def __repr__(self) -> str:
        t = self.times
        span = f"t={t[0]:.6g}" if t.size == 1 else f"{t.size} points, t in [{t.min():.6g}, {t.max():.6g}]"
        return f"ActiveBound({self.kind} {self.name!r} at {self.side} bound, {span})"


@dataclass
class OCPResult:
    """What one ``Transcription.solve`` returns.

    success:        IPOPT reported a (locally) optimal or acceptable point.
    status:         IPOPT's return status string (e.g. "Solve_Succeeded").
    iterations:     IPOPT iteration count.
    objective:      value of the objective expression (Mayer + Lagrange, without sense or scaling).
    t_final:        final time.
    t:              (M,) state node times, M = n_elements * degree + 1.
    x:              (n_x, M) states at the nodes (rows in ``state_names`` order).
    t_controls:     (M - 1,) collocation-point times (where controls and path constraints live).
    u:              (n_u, M - 1) controls at the collocation points.
    path:           {path constraint name: (size, M - 1) values at the collocation points}.
    parameters:     the parameter vector this solve used.
    build_seconds:  wall time to build the transcription (graph and nlpsol), paid once.
    solve_seconds:  wall time of this nlpsol call (including the first-call setup, if any).
    active_bounds:  list of ``ActiveBound``.
    mesh:           (n_elements + 1,) element boundaries as fractions of tf; ``degree``.
    z, lam_x, lam_g: the raw scaled NLP primal and dual solution (for warm starts).
    path_multipliers: {path constraint name: (size, M - 1) multipliers at the collocation points}, in
                    objective units per unit of the constraint: > 0 where an upper bound binds, < 0 at
                    a lower one, ~0 where inactive.  Summed over the points they are minus the
                    sensitivity of the minimised objective (``sense`` * objective) to that bound.
                    The NLP's own multipliers (not divided by the quadrature weights); those of the
                    interior check-point rows are not included (they are in ``lam_g``).
    """

    success: bool
    status: str
    iterations: int
    objective: float
    t_final: float
    t: np.ndarray
    x: np.ndarray
    t_controls: np.ndarray
    u: np.ndarray
    path: dict
    parameters: np.ndarray
    state_names: tuple
    control_names: tuple
    parameter_names: tuple
    build_seconds: float
    solve_seconds: float
    active_bounds: list
    mesh: np.ndarray
    degree: int
    z: np.ndarray = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)
    transcription_key: int = field(repr=False, default=-1)
    path_multipliers: dict = field(repr=False, default_factory=dict)

    # --- named access ---------------------------------------------------------------------------
    @property
    def states(self) -> dict:
        """{state name: values at the state nodes ``t``}."""
        return {n: self.x[i] for i, n in enumerate(self.state_names)}

    @property
    def controls(self) -> dict:
        """{control name: values at the collocation points ``t_controls``}."""
        return {n: self.u[i] for i, n in enumerate(self.control_names)}

    def final(self, name: str) -> float:
        """Final value of a state."""
        return float(self.x[self.state_names.index(name), -1])

    def initial(self, name: str) -> float:
        """Initial value of a state."""
        return float(self.x[self.state_names.index(name), 0])

    @property
    def n_collocation_points(self) -> int:
        return int(self.t_controls.size)

    # --- dense interpolation --------------------------------------------------------------------
    def _locate(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if np.isnan(t).any() or (t < -1e-9 * self.t_final).any() or (t > self.t_final * (1 + 1e-9)).any():
            raise ValueError(f"times must lie in [0, t_final = {self.t_final}]")
        frac = np.clip(t / self.t_final, 0.0, 1.0)
        n_el = self.mesh.size - 1
        # a time on an element boundary belongs to the element that ends there (its last Radau
        # point carries that control value); t = 0 belongs to the first element
        i = np.clip(np.searchsorted(self.mesh, frac, side="left") - 1, 0, n_el - 1)
        tau = (frac - self.mesh[i]) / (self.mesh[i + 1] - self.mesh[i])
        return i, tau

    def states_at(self, t) -> np.ndarray:
        """(n_x, len(t)) states on the element polynomials (see the module docstring)."""
        d = self.degree
        tab = radau_tables(d)
        i, tau = self._locate(t)
        basis = tab.state_basis(tau)  # (n, d+1)
        idx = i[:, None] * d + np.arange(d + 1)[None, :]  # node indices per sample
        return np.einsum("nk,xnk->xn", basis, self.x[:, idx])

    def state_derivatives_at(self, t) -> np.ndarray:
        """(n_x, len(t)) time derivatives of the element state polynomials (one-sided at element ends:
        the element that ends there, see ``_locate``)."""
        d = self.degree
        tab = radau_tables(d)
        i, tau = self._locate(t)
        basis = tab.state_basis_derivative(tau)  # (n, d+1), per unit tau
        idx = i[:, None] * d + np.arange(d + 1)[None, :]
        durations = (self.mesh[i + 1] - self.mesh[i]) * self.t_final
        return np.einsum("nk,xnk->xn", basis, self.x[:, idx]) / durations[None, :]

    def controls_at(self, t) -> np.ndarray:
        """(n_u, len(t)) controls by the element rule (see the module docstring)."""
        d = self.degree
        tab = radau_tables(d)
        i, tau = self._locate(t)
        basis = tab.control_basis(tau)  # (n, d)
        idx = i[:, None] * d + np.arange(d)[None, :]
        return np.einsum("nk,xnk->xn", basis, self.u[:, idx])

    def state(self, name: str, t) -> np.ndarray:
        return self.states_at(t)[self.state_names.index(name)]

    def control(self, name: str, t) -> np.ndarray:
        return self.controls_at(t)[self.control_names.index(name)]

    def summary(self) -> str:
        """A few human-readable lines: status, iterations, timings, final state, active bounds."""
        lines = [f"{self.status} ({'success' if self.success else 'FAILED'}) after {self.iterations} IPOPT iterations; "
                 f"build {self.build_seconds:.3f} s, solve {self.solve_seconds:.3f} s",
                 f"objective {self.objective:.10g}, t_final {self.t_final:.10g}, "
                 f"{self.mesh.size - 1} elements x degree {self.degree} = {self.n_collocation_points} collocation points",
                 "final state: " + ", ".join(f"{n} = {v:.8g}" for n, v in zip(self.state_names, self.x[:, -1]))]
        lines += [f"  {a!r}" for a in self.active_bounds] or ["  no active bounds"]
        return "\n".join(lines)

    def active(self, kind: str | None = None) -> list:
        """Active bounds, optionally only of one kind ("state", "control", "path", "t_final")."""
        return [a for a in self.active_bounds if kind is None or a.kind == kind]


def active_bounds(layout, z, g, t, tf, tol: float) -> list:
    """The ``ActiveBound`` list of a solution (z, g) on ``layout`` (times: ``t`` the state-node times):
    every state, control, path constraint and tf within ``tol`` (scaled units) of a finite bound
    that is not a fixed value."""
    ocp, out = layout.ocp, []

    def scan(kind, names, vals, lo, hi, times):
        for i, name in enumerate(names):
            fixed = lo[i] == hi[i]
            for side, bound, hit in (("lower", lo[i], vals[i] <= lo[i] + tol), ("upper", hi[i], vals[i] >= hi[i] - tol)):
                mask = hit & ~fixed & np.isfinite(bound)
                if mask.any():
                    out.append(ActiveBound(kind, name, side, times[mask]))

    L = layout
    scan("state", ocp.state_names, L.states(z), L.states(L.lbz), L.states(L.ubz), t)
    if ocp.n_u:
        scan("control", ocp.control_names, L.controls(z), L.controls(L.lbz), L.controls(L.ubz), t[1:])
    if ocp.path:
        names = [c.name if c.size == 1 else f"{c.name}[{k}]" for c in ocp.path for k in range(c.size)]
        scan("path", names, L.path_rows(g), L.path_rows(L.lbg), L.path_rows(L.ubg), t[1:])
    if ocp.free_final_time:
        i = L.t_final_index
        scan("t_final", ["t_final"], z[i:i + 1].reshape(1, 1), L.lbz[i:i + 1].reshape(1, 1),
             L.ubz[i:i + 1].reshape(1, 1), np.array([tf]))
    return out

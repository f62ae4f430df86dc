"""Starting points of the collocation NLP: guesses on any time grid, resampled results, transferred
multipliers and the primal-dual start of a tail (Bellman) re-solve, all in the vectors of a ``Layout``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import casadi as ca
import numpy as np

from .layout import Layout
from .result import OCPResult


@dataclass
class Guess:
    """An initial guess on any time grid.

    t:        (n,) non-decreasing times from 0 to ``t_final``;
    states:   {name: (n,) array or scalar} or an (n_x, n) array; missing states take the default
              guess (linear between the initial and final conditions);
    controls: {name: (n,) array or scalar} or an (n_u, n) array, or None (defaults);
    t_final:  final-time guess (default t[-1]).
    Values are linearly interpolated onto the transcription's nodes at equal fractions of tf.
    """

    t: np.ndarray
    states: Mapping | np.ndarray
    controls: Mapping | np.ndarray | None = None
    t_final: float | None = None


def default_guess(ocp, params=None) -> Guess:
    """Linear interpolation between the initial and final conditions (a parameter reference takes the
    parameter value, a range its midpoint, an unconstrained end the other end's value or the middle of
    the state bounds); controls at 0 clipped to their bounds; tf at the middle of its bounds."""
    p = ocp.parameter_vector(params)

    def value(spec, cond):
        if cond is None:
            return None
        if isinstance(cond, str):
            return p[ocp.parameter_index(cond)]
        if isinstance(cond, tuple):
            lo, hi = max(cond[0], spec.lower), min(cond[1], spec.upper)
            return 0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi) else (lo if math.isfinite(lo) else hi)
        return float(cond)

    x0, xf = [], []
    for s in ocp.states:
        a, b = value(s, ocp.initial.get(s.name)), value(s, ocp.final.get(s.name))
        mid = s.scaling()[0]
        a = b if a is None else a
        b = a if b is None else b
        x0.append(mid if a is None else a)
        xf.append(mid if b is None else b)
    tlo, thi = ocp.t_final_bounds()
    tf = 0.5 * (tlo + thi)
    u = {c.name: float(np.clip(0.0, c.lower, c.upper)) for c in ocp.controls}
    return Guess(t=np.array([0.0, tf]), states=np.array([x0, xf]).T, controls=u, t_final=tf)


def _on_nodes(values, names, kind, t, frac, node_fractions) -> dict:
    """{name: values at the nodes, or None where the guess has none} of one table of a Guess."""
    if values is None:
        values = {}
    if not isinstance(values, Mapping):
        arr = np.atleast_2d(np.asarray(values, dtype=float))
        if arr.shape[0] != len(names):
            raise ValueError(f"Guess.{kind} has {arr.shape[0]} rows, expected {len(names)}")
        values = dict(zip(names, arr))
    unknown = set(values) - set(names)
    if unknown:
        raise KeyError(f"Guess.{kind}: unknown names {sorted(unknown)}")
    out = {}
    for n in names:
        if n not in values:
            out[n] = None
            continue
        v = np.broadcast_to(np.asarray(values[n], dtype=float), t.shape)
        out[n] = np.interp(node_fractions, frac, v) if t.size > 1 else np.full(node_fractions.size, v[0])
    return out


def guess_vector(layout: Layout, guess: Guess, params) -> np.ndarray:
    """The (unclipped) decision vector z of ``guess`` on ``layout``'s nodes (scaled); states and
    controls the guess does not give come from ``default_guess``."""
    ocp = layout.ocp
    t = np.asarray(guess.t, dtype=float).reshape(-1)
    tf = float(guess.t_final if guess.t_final is not None else t[-1])
    if not (t.size >= 1 and np.isfinite(t).all() and tf > 0 and (np.diff(t) >= 0).all()):
        raise ValueError("Guess.t must be finite and non-decreasing and Guess.t_final > 0")
    frac = t / tf
    xs = _on_nodes(guess.states, ocp.state_names, "states", t, frac, layout.node_fractions)
    us = _on_nodes(guess.controls, ocp.control_names, "controls", t, frac, layout.node_fractions)
    default = None
    if any(v is None for v in list(xs.values()) + list(us.values())):
        default = guess_vector(layout, default_guess(ocp, params), params)
    zX = np.zeros((layout.n_x, layout.n_nodes))
    for i, n in enumerate(ocp.state_names):
        zX[i] = (xs[n] - layout.x_shift[i]) / layout.x_scale[i] if xs[n] is not None else layout.states(default)[i]
    zU = np.zeros((layout.n_u, layout.n_points))
    for i, n in enumerate(ocp.control_names):
        zU[i] = (us[n][1:] - layout.u_shift[i]) / layout.u_scale[i] if us[n] is not None else layout.controls(default)[i]
    return layout.pack(zX, zU, tf / layout.t_scale)


def guess_from_result(layout: Layout, result: OCPResult) -> Guess:
    """A ``Guess`` sampling a previous result's polynomials at ``layout``'s nodes."""
    tf = result.t_final
    t = layout.node_fractions * tf
    return Guess(t=t, states=result.states_at(t), controls=result.controls_at(t), t_final=tf)


def _point_weights(tables, mesh, tf):
    """(collocation times, Radau weights B_j, quadrature weights T_i B_j) of a mesh."""
    d = tables.degree
    h = np.diff(mesh)
    frac = np.concatenate([mesh[i] + h[i] * tables.tau[1:] for i in range(h.size)])
    return frac * tf, np.tile(tables.B, h.size), np.repeat(h, d) * tf * np.tile(tables.B, h.size)


def transfer_multipliers(layout: Layout, result: OCPResult) -> tuple[np.ndarray, np.ndarray]:
    """IPOPT multipliers (lam_x, lam_g) on ``layout`` from a result of another mesh of the same OCP.

    The NLP multipliers of a collocation are quadratures of continuous densities (Garg et al. 2010,
    "costate estimation"): with the defects written as D x - T_i f (``nlp``) the Lagrangian term
    sum_c lambda_c (D x - T_i f)_c is the Radau quadrature of int p (dx/dt - f) dt, so
    lambda_c = B_j p(t_c); a path constraint or a control / state bound at collocation point c carries
    T_i B_j nu(t_c).  The densities p, nu are read off the old mesh at its collocation points,
    interpolated linearly in time to the new ones and weighted again; multipliers of the first and
    last state nodes (point masses of the boundary conditions), of the boundary constraints and of tf
    are copied; those of the interior and hull rows start from 0."""
    if int(result.degree) != layout.degree:
        raise ValueError(f"multiplier transfer needs the same degree ({result.degree} -> {layout.degree})")
    old = layout.for_mesh(np.asarray(result.mesh, dtype=float))
    tf_old = float(result.t_final)
    t_o, B_o, W_o = _point_weights(layout.tables, old.mesh, tf_old)
    t_n, B_n, W_n = _point_weights(layout.tables, layout.mesh, tf_old)

    def resample(dens):  # (rows, Nc_old) densities -> (rows, Nc_new)
        return np.vstack([np.interp(t_n, t_o, row) for row in dens]) if dens.size else np.zeros((0, t_n.size))

    lg, lx = np.asarray(result.lam_g, float), np.asarray(result.lam_x, float)
    lam_g = np.concatenate([(resample(old.defect_rows(lg) / B_o) * B_n).ravel(order="F"),
                            (resample(old.path_rows(lg) / W_o) * W_n).ravel(order="F"),
                            lg[old.row_slice("boundary")], np.zeros(layout.n_interior_rows + layout.n_hull_rows)])
    X, U = old.states(lx), old.controls(lx)
    Xd = np.zeros((layout.n_x, old.n_points))  # state-bound densities at the old collocation points
    Xd[:, :-1] = X[:, 1:-1] / W_o[:-1]
    Xd[:, -1] = Xd[:, -2] if old.n_points > 1 else 0.0
    Xn = np.zeros((layout.n_x, layout.n_nodes))
    Xn[:, 1:] = resample(Xd) * W_n
    Xn[:, 0], Xn[:, -1] = X[:, 0], X[:, -1]
    lam_x = np.concatenate([Xn.ravel(order="F"), (resample(U / W_o) * W_n).ravel(order="F"), old.tail(lx)])
    if lam_g.size != layout.n_g or lam_x.size != layout.n_z:
        raise ValueError("multiplier transfer: the result belongs to a different OCP")
    return lam_x, lam_g


def tail_start(layout: Layout, result: OCPResult, first_element: int, p, gradient, jacobian) -> tuple:
    """Exact primal-dual start on ``layout`` when its mesh is ``result``'s mesh restricted to the
    elements from ``first_element`` on (renormalised) and its initial conditions are the parameters
    ``p`` set to the state there: a Bellman re-solve of the remaining flight.

    The tail's states, controls, defect and path multipliers are the parent's (the same elements and
    Radau weights; multipliers are quadratures over the same element durations); the multipliers of
    the new initial-condition rows follow from stationarity at the first node
    (grad f + J' lambda_g + lambda_x = 0, with ``gradient(z, p)`` and ``jacobian(z, p)`` of this NLP),
    the tf bound multiplier is 0.  Returns (z, lam_x, lam_g)."""
    pm = np.asarray(result.mesh, dtype=float)
    k = int(first_element)
    sub = (pm[k:] - pm[k]) / (1.0 - pm[k])
    if sub.size != layout.mesh.size or not np.allclose(sub, layout.mesh, rtol=0, atol=1e-12) \
            or result.degree != layout.degree:
        raise ValueError("tail_start: this transcription's mesh is not the parent's mesh restricted to the tail")
    if result.lam_x is None or result.z.size == 0:
        raise ValueError("tail_start needs a result with its NLP vectors (z, lam_x, lam_g)")
    parent = layout.for_mesh(pm)
    j = k * layout.degree  # first node (and collocation point) of the tail
    z, lx, lg = (np.asarray(a, float) for a in (result.z, result.lam_x, result.lam_g))
    tf_tail = float(result.t_final - result.t[j])
    lx_X = parent.states(lx)[:, j:].copy()
    lx_X[:, 0] = 0.0
    z_new = layout.pack(parent.states(z)[:, j:], parent.controls(z)[:, j:], tf_tail / layout.t_scale)
    lx_new = layout.pack(lx_X, parent.controls(lx)[:, j:], 0.0)
    # interior and hull rows of the same (last) elements: element-major, so the ends of the parent's blocks
    lg_int = lg[parent.row_slice("interior")][parent.n_interior_rows - layout.n_interior_rows:]
    lg_hull = lg[parent.row_slice("hull")][parent.n_hull_rows - layout.n_hull_rows:]
    lg_new = np.concatenate([parent.defect_rows(lg)[:, j:].ravel(order="F"),
                             parent.path_rows(lg)[:, j:].ravel(order="F"), np.zeros(layout.n_boundary_rows), lg_int,
                             lg_hull])
    # initial-condition multipliers from stationarity at the first node
    J = jacobian(z_new, p)
    r = np.asarray(gradient(z_new, p)).ravel() + np.asarray(ca.mtimes(J.T, ca.DM(lg_new))).ravel() + lx_new
    row0 = layout.row_slice("boundary").start
    for i, (col, state, _) in enumerate(layout.boundary_parameter_rows):
        if col == 0:
            lg_new[row0 + i] = -r[layout.state_index(0, state)]
    return z_new, lx_new, lg_new

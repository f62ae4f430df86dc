"""The CasADi graph of the collocation NLP of an ``OCP`` on a ``Layout`` (Betts 2010, sec. 4.5-4.6).

In the scaled variables of the layout (``layout``), with T_i = tf h_i the element durations:

* defects at every collocation point j of element i, divided by the state scale:
  sum_k D[j,k] xbar_{i,k} - T_i fbar(xbar_{i,j}, ubar_{i,j}, p) = 0  (one ``Function.map`` over all points);
* path constraints gbar at every collocation point (one map);
* boundary rows: the parameter equalities of the initial/final conditions, then the boundary
  constraints, as one small function of (xbar_0, xbar_M, tf / t_scale, p);
* interior rows (optional): state bounds and path constraints on the element polynomials between
  the nodes (one map over all interior points);
* hull rows (optional): Bernstein coefficients of chosen controls' element polynomials, linear in z
  (``Layout.hull_matrix``);
* objective sense * (Mayer + tf sum_c w_c Lbar_c) / scale, w the Radau weights (``layout``).

The user's functions are traced once on SX (``lookups``: table look-ups stay numerical inside SX
arithmetic); MX when they cannot be evaluated on SX.  ``NLP`` keeps every piece the structured
derivatives (``derivatives``) and the result (``transcription``) need, under public names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from envelope.symbolic import lookups
from .layout import Layout


def _as_function(name, fn, args, n_out_expected=None):
    """Wrap a user callable or casadi Function as an SX Function of the given symbol list; a
    ``lookups.Composite`` when it calls table look-ups (``lookups``: SX arithmetic around numerical
    look-ups, still differentiated symbolically); MX if it cannot be evaluated on SX at all.
    Returns (function, is_sx): is_sx is True for the first two."""
    for sym in (ca.SX, ca.MX):
        syms = [sym.sym(a, n) for a, n in args]
        try:
            with lookups.trace() as t:
                out = fn(*syms)
            if isinstance(out, (list, tuple)):
                out = ca.vertcat(*out)
            out = ca.vec(sym(out)) if not isinstance(out, sym) else ca.vec(out)
        except Exception as err:  # noqa: BLE001 - fall back to MX, re-raise if MX fails too
            last = err
            continue
        if n_out_expected is not None and out.numel() != n_out_expected:
            raise ValueError(f"{name} returns {out.numel()} values, expected {n_out_expected}")
        names = [a for a, _ in args]
        if sym is ca.SX and t.records:
            return lookups.Composite(name, syms, [out], t.records, names, [name]), True
        return ca.Function(name, syms, [out], names, [name]), sym is ca.SX
    raise TypeError(f"{name} could not be evaluated on CasADi symbols: {last}") from last


def _scaled(layout: Layout, fn, is_sx, out_scale=None):
    """fn(x, u, p) as a function of the scaled x, u (optionally divided by out_scale)."""
    sym = ca.SX if is_sx else ca.MX
    xb, ub, p = sym.sym("xbar", layout.n_x), sym.sym("ubar", layout.n_u), sym.sym("p", layout.n_p)
    x = ca.DM(layout.x_shift) + ca.DM(layout.x_scale) * xb
    u = ca.DM(layout.u_shift) + ca.DM(layout.u_scale) * ub
    with lookups.trace() as t:
        out = fn(x, u, p)
    if out_scale is not None:
        out = out / ca.DM(out_scale)
    if t.records:
        return lookups.Composite(fn.name() + "_bar", [xb, ub, p], [out], t.records, ["xbar", "ubar", "p"], ["out"])
    return ca.Function(fn.name() + "_bar", [xb, ub, p], [out])


@dataclass(frozen=True, eq=False)
class NodeFunctions:
    """The user's per-node functions: physical ``dynamics`` f(x, u, p), and in scaled variables
    ``dynamics_scaled`` (divided by the state scales), ``path_scaled`` (divided by the constraint
    scales), ``lagrange_scaled``; ``is_sx``: each was SX-evaluable (f, path, Lagrange)."""

    dynamics: Any
    dynamics_scaled: Any
    path_scaled: Any
    lagrange_scaled: Any
    is_sx: tuple[bool, bool, bool]

    @classmethod
    def trace(cls, layout: Layout) -> "NodeFunctions":
        ocp = layout.ocp
        nx, nu, npar = ocp.n_x, ocp.n_u, ocp.n_p
        args = [("x", nx), ("u", nu), ("p", npar)]
        dyn = ocp.dynamics
        if isinstance(dyn, ca.Function):
            sizes = [dyn.numel_in(i) for i in range(dyn.n_in())]
            if dyn.n_in() != 3 or sizes != [nx, nu, npar]:
                raise ValueError(f"dynamics Function inputs have sizes {sizes}; expected (x, u, p) = {[nx, nu, npar]}")
        f, sx1 = _as_function("f", dyn, args, nx)
        path_fns, scale = [c.function for c in ocp.path], layout.path_scale
        g, sx2 = _as_function(
            "path", lambda x, u, p: ca.vertcat(*[ca.vec(fn(x, u, p)) for fn in path_fns]) / ca.DM(scale)
            if path_fns else ca.DM.zeros(0, 1), args, layout.n_path)
        lag = ocp.objective.lagrange
        L, sx3 = _as_function("L", (lambda x, u, p: lag(x, u, p)) if lag else (lambda x, u, p: 0), args, 1)
        return cls(dynamics=f, dynamics_scaled=_scaled(layout, f, sx1, out_scale=layout.x_scale),
                   path_scaled=_scaled(layout, g, sx2), lagrange_scaled=_scaled(layout, L, sx3), is_sx=(sx1, sx2, sx3))


@dataclass(frozen=True, eq=False)
class InteriorRows:
    """The interior check-point rows: ``function`` (v, p, lw, lc) of one element's variables v (its
    ``Layout.element_columns``), the state-basis and control-basis values lw, lc at the point, traced
    with ``records`` (look-ups) on the SX symbols ``v, p, lw, lc`` giving ``rows``; mapped over the
    points with inputs ``VE`` (element variables per point), ``LW``, ``LC``; ``g`` the mapped rows."""

    function: Any
    records: list
    v: ca.SX
    p: ca.SX
    lw: ca.SX
    lc: ca.SX
    rows: ca.SX
    VE: ca.MX
    LW: ca.DM
    LC: ca.DM
    g: ca.MX


def _interior_rows(layout: Layout, node: NodeFunctions, Xb, Ub, P) -> InteriorRows | None:
    """Rows imposing state bounds and path constraints between the nodes (``interior_points``)."""
    k = layout.interior_points
    if k <= 0:
        return None
    ocp, tab, d, N = layout.ocp, layout.tables, layout.degree, layout.n_elements
    if not node.is_sx[1] and ocp.path:
        raise ValueError("interior_points needs SX-evaluable path constraints")
    nx, nu = layout.n_x, layout.n_u
    Ls, Lc = tab.state_basis(layout.interior_taus), tab.control_basis(layout.interior_taus)  # (k, d+1), (k, d)
    v, p = ca.SX.sym("v", (d + 1) * nx + d * nu), ca.SX.sym("p", layout.n_p)
    lw, lc = ca.SX.sym("lw", d + 1), ca.SX.sym("lc", d)
    Xe = ca.reshape(v[:(d + 1) * nx], nx, d + 1)
    Ue = ca.reshape(v[(d + 1) * nx:], nu, d) if nu else ca.SX(0, d)
    xq = ca.mtimes(Xe, lw)
    uq = ca.mtimes(Ue, lc) if nu else ca.SX(0, 1)
    with lookups.trace() as t:
        rows = [xq[i] for i in layout.interior_state_indices] + ([node.path_scaled(xq, uq, p)] if ocp.path else [])
    rows = ca.vertcat(*rows)
    st0 = lookups.Stages(t.records, [v, p, lw, lc], 0)
    fI = st0.function("interior", st0.substitute([rows]))
    cols = []  # element variables per interior point (element-major, point-minor)
    for i in range(N):
        ve = ca.vertcat(ca.vec(Xb[:, i * d:i * d + d + 1]), ca.vec(Ub[:, i * d:(i + 1) * d]) if nu else ca.MX(0, 1))
        cols += [ve] * k
    VE = ca.horzcat(*cols)
    LW, LC = ca.DM(np.tile(Ls.T, (1, N))), ca.DM(np.tile(Lc.T, (1, N)))
    G = fI.map(N * k)(VE, P, LW, LC)
    return InteriorRows(function=fI, records=t.records, v=v, p=p, lw=lw, lc=lc, rows=rows, VE=VE, LW=LW, LC=LC,
                        g=ca.vec(G))


@dataclass(frozen=True, eq=False)
class BoundaryTerms:
    """Functions of (xbar_0, xbar_M, tf / t_scale, p): ``rows`` the boundary rows of g (scaled) and
    ``mayer`` the Mayer term (unscaled, unsigned; 0 without one)."""

    rows: ca.Function
    mayer: ca.Function

    @classmethod
    def build(cls, layout: Layout) -> "BoundaryTerms":
        ocp, nx = layout.ocp, layout.n_x
        free = layout.free_final_time
        xb0, xbf = ca.MX.sym("xb0", nx), ca.MX.sym("xbf", nx)
        tau, P = ca.MX.sym("tau", 1 if free else 0), ca.MX.sym("p", layout.n_p)
        tf = layout.t_scale * tau if free else ca.DM(float(ocp.t_final))
        xsh, xsc = layout.x_shift, layout.x_scale
        x_first, x_last = ca.DM(xsh) + ca.DM(xsc) * xb0, ca.DM(xsh) + ca.DM(xsc) * xbf  # physical, t = 0 and tf
        parts = [(xb0 if col == 0 else xbf)[j] - (P[k] - xsh[j]) / xsc[j] for col, j, k in layout.boundary_parameter_rows]
        for c in ocp.boundary:
            val = ca.vec(c.function(x_first, x_last, tf, P))
            if val.numel() != c.size:
                raise ValueError(f"boundary constraint {c.name!r} returns {val.numel()} values, bounds have {c.size}")
            parts.append(val / ca.DM(c.scales()))
        syms = [xb0, xbf, tau, P]
        mayer = 0
        if ocp.objective.mayer is not None:
            mayer = ocp.objective.mayer(x_first, x_last, tf, P)
            if not hasattr(mayer, "numel") or mayer.numel() != 1:
                raise ValueError(f"Objective.mayer must return a scalar CasADi expression, got {mayer!r}")
        return cls(rows=ca.Function("bnd", syms, [ca.vertcat(*parts) if parts else ca.MX(0, 1)]),
                   mayer=ca.Function("mayer", syms, [ca.MX(mayer) if not isinstance(mayer, ca.MX) else mayer]))


def hull_matrix(layout: Layout) -> ca.DM:
    """(n_hull_rows, n_z) sparse: the hull rows of g are this matrix times z (``Layout.hull_matrix``)."""
    rows, cols, vals = layout.hull_matrix
    return ca.DM.triplet(rows.tolist(), cols.tolist(), ca.DM(vals), layout.n_hull_rows, layout.n_z)


def differentiation_matrix(layout: Layout) -> ca.DM:
    """(M, Nc) sparse: defect[:, c] = sum_node Xbar[:, node] Dbig[node, c] (the element D blocks)."""
    d, N, D = layout.degree, layout.n_elements, layout.tables.D
    rows, cols, vals = [], [], []
    for i in range(N):
        for j in range(d):
            for k in range(d + 1):
                rows.append(i * d + k)
                cols.append(i * d + j)
                vals.append(D[j, k])
    return ca.DM(ca.Sparsity.triplet(layout.n_nodes, layout.n_points, rows, cols), vals)


@dataclass(eq=False)
class NLP:
    """The NLP graph: ``z``, ``p`` symbols, ``f`` (signed, scaled objective), ``g``; the pieces the
    derivatives assemble from (``node``, ``boundary``, ``interior``, ``D``, the symbolic ``X`` (n_x, M),
    ``U`` (n_u, Nc), ``tau`` (tf / t_scale, empty if fixed), ``tf``, ``lagrange_weights``,
    ``objective_factor`` = sense / scale) and numeric Functions of (z, p): ``constraints``,
    ``objective_value`` (unscaled, unsigned), ``path_values`` (scaled), and ``unpack(z) -> (X, U, tf)``."""

    layout: Layout
    node: NodeFunctions
    boundary: BoundaryTerms
    z: ca.MX
    p: ca.MX
    X: ca.MX
    U: ca.MX
    tau: ca.MX
    tf: Any
    D: ca.DM
    f: ca.MX
    g: ca.MX
    J: ca.MX
    lagrange_weights: np.ndarray
    objective_factor: float
    interior: InteriorRows | None
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def X_points(self):
        """Symbolic scaled states at the collocation points (nodes 1..M-1)."""
        return self.X[:, 1:]

    def as_dict(self) -> dict:
        """{"x", "p", "f", "g"}: what ``casadi.nlpsol`` takes."""
        return {"x": self.z, "p": self.p, "f": self.f, "g": self.g}

    def _function(self, name, build):
        if name not in self._cache:
            self._cache[name] = build()
        return self._cache[name]

    @property
    def constraints(self) -> ca.Function:
        return self._function("g", lambda: ca.Function("g", [self.z, self.p], [self.g]))

    @property
    def objective_value(self) -> ca.Function:
        return self._function("J", lambda: ca.Function("J", [self.z, self.p], [self.J]))

    @property
    def path_values(self) -> ca.Function:
        n = self.layout.n_points
        return self._function("pathvals", lambda: ca.Function(
            "pathvals", [self.z, self.p], [self.node.path_scaled.map(n)(self.X_points, self.U, self.p)]))

    @property
    def unpack(self) -> ca.Function:
        return self._function("unpack", lambda: ca.Function("unpack", [self.z], [self.X, self.U, self.tf]))

    @property
    def objective_gradient(self) -> ca.Function:
        """grad_z f(z, p) by CasADi."""
        return self._function("grad_f", lambda: ca.Function("grad_f", [self.z, self.p], [ca.gradient(self.f, self.z)]))

    def casadi_derivatives(self) -> tuple[ca.Function, ca.Function]:
        """(jac_g, hess_lag) by CasADi's own differentiation of the whole graph, in the signatures of
        ``derivatives.structured_derivatives``: the reference the structured ones must equal."""
        def build():
            oracle = ca.Function("nlp", [self.z, self.p], [self.f, self.g], ["x", "p"], ["f", "g"])
            j = oracle.factory("nlp_jac_g", ["x", "p"], ["g", "jac:g:x"])
            h = oracle.factory("nlp_hess_l", ["x", "p", "lam:f", "lam:g"], ["triu:hess:gamma:x:x"],
                               {"gamma": ["f", "g"]})
            return j, h
        return self._function("casadi_derivatives", build)


def build_nlp(layout: Layout, evaluation: str = "map") -> NLP:
    """The NLP graph of ``layout.ocp`` on ``layout`` (module docstring)."""
    ocp = layout.ocp
    node = NodeFunctions.trace(layout)
    boundary = BoundaryTerms.build(layout)
    z, P = ca.MX.sym("z", layout.n_z), ca.MX.sym("p", layout.n_p)
    nz = layout.n_z
    Xb = ca.reshape(z[layout.state_slice], layout.n_x, layout.n_nodes)
    Ub = ca.reshape(z[layout.control_slice], layout.n_u, layout.n_points)
    free = layout.free_final_time
    tau = z[nz - 1:nz] if free else ca.MX(0, 1)
    tf = layout.t_scale * z[nz - 1] if free else ca.DM(float(ocp.t_final))
    D = differentiation_matrix(layout)
    Xbc = Xb[:, 1:]

    def mapped(fn):  # fn at every collocation point: one ``map`` node, or one call node per point ("loop")
        if evaluation == "loop":
            return ca.horzcat(*[fn(Xbc[:, k], Ub[:, k], P) for k in range(layout.n_points)])
        return fn.map(layout.n_points)(Xbc, Ub, P)

    # ---- constraints: defects, path, boundary, interior (the row blocks of ``layout``) ----------
    defect = ca.mtimes(Xb, D) - mapped(node.dynamics_scaled) * ca.repmat(tf * ca.DM(layout.point_lengths).T,
                                                                         layout.n_x, 1)
    g_parts = [ca.vec(defect)]
    if layout.n_path:
        g_parts.append(ca.vec(mapped(node.path_scaled)))
    ends = (Xb[:, 0], Xb[:, layout.n_nodes - 1], tau, P)
    if layout.n_boundary_rows:
        g_parts.append(boundary.rows(*ends))
    interior = _interior_rows(layout, node, Xb, Ub, P)
    if interior is not None:
        g_parts.append(interior.g)
    if layout.n_hull_rows:
        g_parts.append(ca.mtimes(hull_matrix(layout), z))
    # ---- objective ----------------------------------------------------------------------------------
    obj = ocp.objective
    J = boundary.mayer(*ends) if obj.mayer is not None else 0
    wq = layout.quadrature_weights if obj.lagrange is not None else np.zeros(layout.n_points)
    if obj.lagrange is not None:
        J = J + tf * ca.mtimes(mapped(node.lagrange_scaled), ca.DM(wq))
    sign = 1.0 if obj.sense == "min" else -1.0
    return NLP(layout=layout, node=node, boundary=boundary, z=z, p=P, X=Xb, U=Ub, tau=tau, tf=tf, D=D,
               f=sign * J / obj.scale, g=ca.vertcat(*g_parts), J=J, lagrange_weights=wq,
               objective_factor=sign / obj.scale, interior=interior)

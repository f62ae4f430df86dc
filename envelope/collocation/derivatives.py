"""Constraint Jacobian and Lagrangian Hessian of the collocation NLP, assembled from per-node blocks.

Why: CasADi differentiates the MX graph as a whole.  Its colouring of the constraint Jacobian needs
about as many directions as the columns one element touches (here ~30), and every direction is
pushed through the map over *all* collocation points, although each point depends on only its own
n_x + n_u variables (and tf).  Expanding the graph to SX avoids that at evaluation time but costs
several times the build time (symbolic AD of the whole NLP).  The collocation structure is known,
so the derivatives can be assembled instead from small per-node SX derivative functions, mapped
once over all nodes, plus constant blocks:

Jacobian rows (scaled NLP, see ``transcription``):
* defect d_c = sum_k D x_k - tf h_c fbar(w_c), w_c = (xbar at node c+1, ubar at point c):
  the constant differentiation-matrix entries, -tf h_c dfbar/dw_c, and -t_scale h_c fbar (tf column);
* path rows gbar(w_c): dgbar/dw_c;
* boundary rows b(xbar_0, xbar_M, tau, p): a small MX Jacobian in those 2 n_x + 1 variables;
* hull rows: linear in z, a constant block (``Layout.hull_matrix``), no Hessian term.

Lagrangian sigma f + lambda' g, upper triangle:
* per node: d2/dw2 [-tf h_c lambda_c . fbar + mu_c . gbar + sigma s tf w_c Lbar] and the tf cross
  terms t_scale d/dw [-h_c lambda_c . fbar + sigma s w_c Lbar] (the node terms are linear in tf);
* boundary: d2/d(xbar_0, xbar_M, tau)^2 [sigma s Mayer + lambda_b . b].

All pieces are gathered into the CCS nonzeros of the global sparsity by one constant sparse matrix
(which also sums overlapping entries).  The result is exactly CasADi's Jacobian and Hessian
(tests compare them) at a fraction of the evaluation cost, with no expansion.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from envelope.symbolic import lookups


def _nonzeros(expr: ca.SX):
    """(vector of the structural nonzeros, their rows, their columns) of a sparse SX matrix."""
    sp = expr.sparsity()
    rows, cols = sp.get_triplet()
    return ca.vertcat(*expr.nonzeros()) if sp.nnz() else ca.SX(0, 1), np.array(rows, int), np.array(cols, int)


class _Assembler:
    """Collect (row, col, value-expression) pieces; produce the MX sparse matrix."""

    def __init__(self, nrow, ncol):
        self.nrow, self.ncol = nrow, ncol
        self.rows, self.cols, self.values = [], [], []

    def add(self, rows, cols, values):
        rows = np.asarray(rows, int).ravel()
        cols = np.asarray(cols, int).ravel()
        if rows.size == 0:
            return
        assert rows.size == cols.size == values.numel(), (rows.size, cols.size, values.numel())
        self.rows.append(rows)
        self.cols.append(cols)
        self.values.append(ca.vec(values))

    def matrix(self) -> ca.MX:
        if not self.rows:
            return ca.MX(self.nrow, self.ncol)
        rows, cols = np.concatenate(self.rows), np.concatenate(self.cols)
        key = cols.astype(np.int64) * self.nrow + rows
        uniq, inv = np.unique(key, return_inverse=True)
        sp = ca.Sparsity.triplet(self.nrow, self.ncol, (uniq % self.nrow).tolist(), (uniq // self.nrow).tolist())
        r_sp, c_sp = sp.get_triplet()
        assert np.array_equal(np.array(c_sp, np.int64) * self.nrow + np.array(r_sp), uniq)  # CCS order
        gather = ca.DM(ca.Sparsity.triplet(uniq.size, rows.size, inv.tolist(), list(range(rows.size))),
                       np.ones(rows.size))
        return ca.MX(sp, ca.mtimes(gather, ca.vertcat(*self.values)))


def _interior_node_functions(I):
    """Per interior point: rows' Jacobian and the upper triangle of the weighted rows' Hessian with
    respect to the element's variables (look-ups through their Taylor stand-ins)."""
    mu = ca.SX.sym("mu", int(I.rows.numel()))
    st1 = lookups.Stages(I.records, [I.v, I.p, I.lw, I.lc], 1)
    (r1,) = st1.substitute([I.rows])
    J, rj, cj = _nonzeros(ca.jacobian(r1, I.v))
    jI = st1.function("interior_jac", [J])
    st2 = lookups.Stages(I.records, [I.v, I.p, I.lw, I.lc, mu], 2)
    (r2,) = st2.substitute([I.rows])
    H, rh, ch = _nonzeros(ca.triu(ca.hessian(ca.dot(mu, r2), I.v)[0]))
    hI = st2.function("interior_hess", [H])
    return jI, hI, rj, cj, rh, ch


def _node_functions(nlp):
    """Per collocation point, functions of w = (xbar, ubar) and p: ``jac_node`` -> (fbar, dfbar/dw,
    dgbar/dw) nonzeros, ``hess_node`` -> the triu Hessian of the weighted node terms and their tf cross
    terms (module docstring); with the (row, col) pattern of each."""
    L = nlp.layout
    nx, n_path = L.n_x, L.n_path
    w, p = ca.SX.sym("w", nx + L.n_u), ca.SX.sym("p", L.n_p)
    xb, ub = w[:nx], w[nx:]
    # Table look-ups inside the node functions (``lookups``) are replaced by their Taylor stand-ins
    # (first order for the Jacobian, second for the Hessian): exact derivatives, SX arithmetic,
    # and the look-ups' own derivative functions evaluated numerically per node.
    with lookups.trace() as t:
        fb0 = nlp.node.dynamics_scaled(xb, ub, p)
        gb0 = nlp.node.path_scaled(xb, ub, p)
        Lb0 = nlp.node.lagrange_scaled(xb, ub, p)
    st1 = lookups.Stages(t.records, [w, p], 1)
    fb, gb = st1.substitute([fb0, gb0])
    Jf, rf, cf = _nonzeros(ca.jacobian(fb, w))
    Jg, rg, cg = _nonzeros(ca.jacobian(gb, w))
    jnode = st1.function("jac_node", [fb, Jf, Jg])
    lD, lG = ca.SX.sym("lD", nx), ca.SX.sym("lG", n_path)
    a, b, a2, b2 = (ca.SX.sym(n) for n in ("a", "b", "a2", "b2"))
    st2 = lookups.Stages(t.records, [w, p, lD, lG, a, b, a2, b2], 2)
    fb, gb, Lb = st2.substitute([fb0, gb0, Lb0])
    ell = -a * ca.dot(lD, fb) + (ca.dot(lG, gb) if n_path else 0) + b * Lb
    Hn, rh, ch = _nonzeros(ca.triu(ca.hessian(ell, w)[0]))
    Xn, _, cx = _nonzeros(ca.jacobian(-a2 * ca.dot(lD, fb) + b2 * Lb, w))
    hnode = st2.function("hess_node", [Hn, Xn])
    return jnode, (rf, cf, rg, cg), hnode, (rh, ch, cx)


def _boundary_input(nlp):
    """(wb symbol, its split into (xbar_0, xbar_M, tau), the NLP's value of it)."""
    L = nlp.layout
    bcols = L.boundary_columns
    wb = ca.MX.sym("wb", bcols.size)
    parts = ca.vertsplit(wb, [0, L.n_x, 2 * L.n_x, bcols.size])
    value = ca.vertcat(nlp.X[:, 0], nlp.X[:, L.n_nodes - 1], nlp.tau)
    return wb, parts, value


def _jacobian(nlp, jnode, pattern, interior) -> ca.Function:
    """nlp_jac_g(x, p) -> (g, jac_g_x) assembled from the blocks (module docstring)."""
    L = nlp.layout
    nx, n_path, Nc, nz = L.n_x, L.n_path, L.n_points, L.n_z
    rf, cf, rg, cg = pattern
    rows_D, rows_G, rows_B, rows_I = (L.row_slice(b).start for b in ("defect", "path", "boundary", "interior"))
    wcols, c_idx, s = L.point_columns, np.arange(Nc)[:, None], np.arange(nx)
    hrow = L.point_lengths
    FB, JF, JG = jnode.map(Nc)(ca.vertcat(nlp.X_points, nlp.U), nlp.p)
    jac = _Assembler(L.n_g, nz)
    dr, dc = nlp.D.sparsity().get_triplet()  # defect[:, c] includes sum_node D[node, c] * Xbar[:, node]
    dv = np.array(nlp.D.nonzeros())
    dr, dc = np.array(dr), np.array(dc)
    jac.add(rows_D + (dc[:, None] * nx + s).ravel(), L.state_index(dr[:, None], s).ravel(), ca.DM(np.repeat(dv, nx)))
    jac.add(rows_D + c_idx * nx + rf[None, :], wcols[c_idx, cf[None, :]],
            JF * ca.repmat(-nlp.tf * ca.DM(hrow).T, rf.size, 1))
    if L.free_final_time:
        jac.add(rows_D + c_idx * nx + s[None, :], np.full((Nc, nx), L.t_final_index),
                FB * ca.repmat(-L.t_scale * ca.DM(hrow).T, nx, 1))
    if n_path:
        jac.add(rows_G + c_idx * n_path + rg[None, :], wcols[c_idx, cg[None, :]], JG)
    if L.n_boundary_rows:
        wb, parts, value = _boundary_input(nlp)
        Ps = ca.MX.sym("p", L.n_p)
        Jb_expr = ca.jacobian(nlp.boundary.rows(parts[0], parts[1], parts[2], Ps), wb)
        rb, cb = (np.array(v, int) for v in Jb_expr.sparsity().get_triplet())
        if rb.size:
            jb = ca.Function("jac_bnd", [wb, Ps], [Jb_expr.nz[:]])
            jac.add(rows_B + rb, L.boundary_columns[cb], jb(value, nlp.p))
    if L.n_hull_rows:
        rH, cH, vH = L.hull_matrix
        jac.add(L.row_slice("hull").start + rH, cH, ca.DM(vH))
    if interior is not None:
        I, (jI_fn, _, rI_j, cI_j, _, _) = nlp.interior, interior
        NI, n_rows = L.interior_points * L.n_elements, L.interior_rows_per_point
        JI = jI_fn.map(NI)(I.VE, nlp.p, I.LW, I.LC)
        q = np.arange(NI)[:, None]
        jac.add(rows_I + q * n_rows + rI_j[None, :], L.element_columns[q // L.interior_points, cI_j[None, :]], JI)
    return ca.Function("nlp_jac_g", [nlp.z, nlp.p], [nlp.g, jac.matrix()], ["x", "p"], ["g", "jac_g_x"])


def _hessian(nlp, hnode, pattern, interior) -> ca.Function:
    """nlp_hess_l(x, p, lam_f, lam_g) -> triu Hessian of the Lagrangian (module docstring)."""
    L = nlp.layout
    nx, n_path, Nc, nz, nB = L.n_x, L.n_path, L.n_points, L.n_z, L.n_boundary_rows
    rh, ch, cx = pattern
    free_tf, fac = L.free_final_time, nlp.objective_factor
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", L.n_g)
    LD = ca.reshape(lam_g[L.row_slice("defect")], nx, Nc)
    LG = ca.reshape(lam_g[L.row_slice("path")], n_path, Nc)
    LB = lam_g[L.row_slice("boundary")]
    hrow_dm, wq_dm = ca.DM(L.point_lengths).T, ca.DM(nlp.lagrange_weights).T
    A = nlp.tf * hrow_dm
    B = lam_f * fac * nlp.tf * wq_dm
    A2 = L.t_scale * hrow_dm if free_tf else ca.DM.zeros(1, Nc)
    B2 = lam_f * fac * L.t_scale * wq_dm if free_tf else ca.DM.zeros(1, Nc)
    HN, XN = hnode.map(Nc)(ca.vertcat(nlp.X_points, nlp.U), nlp.p, LD, LG, A, B, A2, B2)
    wcols, c_idx = L.point_columns, np.arange(Nc)[:, None]
    hess = _Assembler(nz, nz)
    hess.add(wcols[c_idx, rh[None, :]], wcols[c_idx, ch[None, :]], HN)
    if free_tf and cx.size:
        hess.add(wcols[c_idx, cx[None, :]], np.full((Nc, cx.size), L.t_final_index), XN)
    wb, parts, value = _boundary_input(nlp)
    Ps, sig, lb = ca.MX.sym("p", L.n_p), ca.MX.sym("sigma"), ca.MX.sym("lb", nB)
    ellb = sig * fac * nlp.boundary.mayer(parts[0], parts[1], parts[2], Ps)
    if nB:
        ellb = ellb + ca.dot(lb, nlp.boundary.rows(parts[0], parts[1], parts[2], Ps))
    Hb_expr = ca.triu(ca.hessian(ellb, wb)[0])
    rb, cb = (np.array(v, int) for v in Hb_expr.sparsity().get_triplet())
    if rb.size:
        hb = ca.Function("hess_bnd", [wb, Ps, sig, lb], [Hb_expr.nz[:]])
        bcols = L.boundary_columns
        hess.add(bcols[rb], bcols[cb], hb(value, nlp.p, lam_f, LB))
    if interior is not None and interior[4].size:
        I, (_, hI_fn, _, _, rI_h, cI_h) = nlp.interior, interior
        NI = L.interior_points * L.n_elements
        LI = ca.reshape(lam_g[L.row_slice("interior")], L.interior_rows_per_point, NI)
        HI = hI_fn.map(NI)(I.VE, nlp.p, I.LW, I.LC, LI)
        el = np.arange(NI)[:, None] // L.interior_points
        hess.add(L.element_columns[el, rI_h[None, :]], L.element_columns[el, cI_h[None, :]], HI)
    return ca.Function("nlp_hess_l", [nlp.z, nlp.p, lam_f, lam_g], [hess.matrix()],
                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])


def structured_derivatives(nlp) -> tuple[ca.Function, ca.Function]:
    """(jac_g, hess_lag) of ``nlp`` (an ``nlp.NLP``) in the signatures the CasADi IPOPT interface
    expects: nlp_jac_g(x, p) -> (g, jac_g_x) and nlp_hess_l(x, p, lam_f, lam_g) -> triu Hessian.
    They equal ``nlp.casadi_derivatives()`` (tests compare them at random points)."""
    jnode, jpattern, hnode, hpattern = _node_functions(nlp)
    interior = _interior_node_functions(nlp.interior) if nlp.layout.n_interior_rows else None
    return _jacobian(nlp, jnode, jpattern, interior), _hessian(nlp, hnode, hpattern, interior)

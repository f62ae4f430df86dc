"""Where every variable and constraint row of the collocation NLP lives: the index arithmetic, once.

The decision vector z (all scaled, value = shift + scale * scaled, see ``ocp.VariableSpec``):

    z = [ xbar(node 0) .. xbar(node M-1) | ubar(point 0) .. ubar(point Nc-1) | tf / t_scale ]
          n_x values per node, node-major     n_u values per point, point-major   only if tf is free

with M = N d + 1 state nodes (N elements of degree d; neighbouring elements share their end node) and
Nc = N d collocation points; point c lies at node c + 1.  The multipliers of the simple bounds
(``lam_x``) follow the same layout.

The constraint vector g, in blocks (``rows``):

    defect   n_x per collocation point, point-major      (the collocation equations / state scale)
    path     n_path per collocation point, point-major   (path constraints / their scale)
    boundary the parameter equalities of the initial/final conditions (``boundary_parameter_rows``)
             in declaration order, then the general boundary constraints
    interior ``interior_rows_per_point`` per interior check point, element-major, point-minor (the
             bounds of ``interior_states`` and every path constraint between the nodes)
    hull     per element (element-major), the Bernstein coefficients b_0 .. b_{d-2} of the control
             polynomial of each of ``hull_controls`` (coefficient-major, control-minor) within that
             control's bounds: the control polynomial then keeps its bounds on the whole element
             (``radau.RadauTables.Bu``; b_{d-1} is the control at the element end, bounded already)

``lbz, ubz, lbg, ubg`` are the scaled bounds; ``lam_g`` follows the row layout.  Pure numpy: no
CasADi here, so the same arithmetic serves the graph (``nlp``), its derivatives, the starts, the
result and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .ocp import OCP
from .radau import RadauTables, radau_tables


def _scaling(specs) -> tuple[np.ndarray, np.ndarray]:
    if not specs:
        return np.zeros(0), np.ones(0)
    shift, scale = map(np.array, zip(*[s.scaling() for s in specs]))
    return shift, scale


def check_mesh(mesh=None, n_elements=None) -> np.ndarray:
    """Element boundaries as fractions of tf (given, or ``n_elements`` equal elements); refused unless
    they increase strictly from 0 to 1."""
    if mesh is None:
        if not isinstance(n_elements, (int, np.integer)) or isinstance(n_elements, bool) or n_elements < 1:
            raise ValueError(f"n_elements = {n_elements!r} is not allowed: it must be an integer >= 1")
        mesh = np.linspace(0.0, 1.0, int(n_elements) + 1)
    mesh = np.asarray(mesh, dtype=float).reshape(-1)
    if mesh.size < 2 or mesh[0] != 0.0 or mesh[-1] != 1.0 or not (np.diff(mesh) > 0).all():
        raise ValueError(f"mesh = {mesh} is not allowed: it must increase strictly from 0 to 1")
    return mesh


@dataclass(frozen=True, eq=False)
class Layout:
    """The index layout of one transcription of ``ocp`` on ``mesh`` (module docstring).

    ``interior_points`` k and ``interior_states`` (names; default every state with a finite bound and
    lower < upper) describe the interior check points; ``hull_controls`` (names) the controls whose
    polynomials keep their bounds over whole elements; see ``Transcription``.
    """

    ocp: OCP
    mesh: np.ndarray
    degree: int
    interior_points: int = 0
    interior_states: tuple[str, ...] | None = None
    hull_controls: tuple[str, ...] = ()
    tables: RadauTables = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "mesh", check_mesh(self.mesh))
        object.__setattr__(self, "tables", radau_tables(self.degree))
        object.__setattr__(self, "degree", self.tables.degree)
        k = int(self.interior_points)
        if k > self.degree:
            raise ValueError(f"interior_points = {k} is not allowed: at most the degree ({self.degree})")
        object.__setattr__(self, "interior_points", max(k, 0))
        names = self.interior_states
        if names is None:
            names = [s.name for s in self.ocp.states
                     if (math.isfinite(s.lower) or math.isfinite(s.upper)) and s.lower < s.upper]
        object.__setattr__(self, "interior_states", tuple(names) if self.interior_points else ())
        object.__setattr__(self, "hull_controls", tuple(self.hull_controls))
        self._fill()

    def for_mesh(self, mesh) -> "Layout":
        """The layout of the same problem (degree, interior points, hull controls) on another mesh."""
        return Layout(self.ocp, mesh, self.degree, self.interior_points, self.interior_states, self.hull_controls)

    # ---- sizes, mesh, scaling -------------------------------------------------------------------
    def _fill(self):
        ocp, tab, d, mesh = self.ocp, self.tables, self.degree, self.mesh
        N = mesh.size - 1
        h = np.diff(mesh)
        node_fractions = np.concatenate([[0.0]] + [mesh[i] + h[i] * tab.tau[1:] for i in range(N)])
        node_fractions[-1] = 1.0
        x_shift, x_scale = _scaling(ocp.states)
        u_shift, u_scale = _scaling(ocp.controls)
        path_scale = np.concatenate([c.scales() for c in ocp.path]) if ocp.path else np.zeros(0)
        n_path = int(sum(c.size for c in ocp.path))
        nx, nu, M, Nc = ocp.n_x, ocp.n_u, N * d + 1, N * d
        values = dict(
            n_x=nx, n_u=nu, n_p=ocp.n_p, n_path=n_path, n_elements=N, n_nodes=M, n_points=Nc,
            free_final_time=ocp.free_final_time, n_z=nx * M + nu * Nc + (1 if ocp.free_final_time else 0),
            node_fractions=node_fractions,
            point_lengths=np.repeat(h, d),  # element length (fraction of tf) of each collocation point
            quadrature_weights=np.repeat(h, d) * np.tile(tab.B, N),  # Radau weights, fractions of tf
            x_shift=x_shift, x_scale=x_scale, u_shift=u_shift, u_scale=u_scale, t_scale=ocp.time_scale(),
            path_scale=path_scale,
            interior_taus=self._interior_taus(), interior_state_indices=[ocp.state_index(n) for n in self.interior_states],
            hull_control_indices=[ocp.control_index(n) for n in self.hull_controls],
        )
        for key, val in values.items():
            object.__setattr__(self, key, val)
        object.__setattr__(self, "interior_rows_per_point", len(self.interior_states) + n_path
                           if self.interior_points else 0)
        self._bounds()

    def _interior_taus(self) -> np.ndarray:
        """The interior check points of an element: midpoints of its k widest node gaps (local tau)."""
        k, tau = self.interior_points, self.tables.tau
        if k == 0:
            return np.zeros(0)
        widest = np.sort(np.argsort(-np.diff(tau), kind="stable")[:k])
        return 0.5 * (tau[widest] + tau[widest + 1])

    # ---- bounds ----------------------------------------------------------------------------------
    def _bounds(self):
        ocp, M, Nc = self.ocp, self.n_nodes, self.n_points
        xsh, xsc = self.x_shift, self.x_scale
        xlo = np.array([s.lower for s in ocp.states])
        xhi = np.array([s.upper for s in ocp.states])
        lbX = np.tile(((xlo - xsh) / xsc)[:, None], (1, M))
        ubX = np.tile(((xhi - xsh) / xsc)[:, None], (1, M))
        bnd_lo, bnd_hi, param_rows = [], [], []
        for which, col in (("initial", 0), ("final", M - 1)):
            for name, val in getattr(ocp, which).items():
                j = ocp.state_index(name)
                if isinstance(val, str):  # equal to a parameter: a linear equality row in g
                    param_rows.append((col, j, ocp.parameter_index(val)))
                    bnd_lo.append([0.0])
                    bnd_hi.append([0.0])
                    continue
                lo, hi = (val if isinstance(val, tuple) else (val, val))
                lo, hi = max(float(lo), xlo[j]), min(float(hi), xhi[j])
                if lo > hi:
                    raise ValueError(f"OCP.{which}[{name!r}] = {val!r} lies outside the state bounds "
                                     f"[{xlo[j]}, {xhi[j]}]")
                lbX[j, col], ubX[j, col] = (lo - xsh[j]) / xsc[j], (hi - xsh[j]) / xsc[j]
        for c in ocp.boundary:
            sc = c.scales()
            bnd_lo.append(c.lower / sc)
            bnd_hi.append(c.upper / sc)
        ulo = np.array([c.lower for c in ocp.controls])
        uhi = np.array([c.upper for c in ocp.controls])
        lbU = np.tile(((ulo - self.u_shift) / self.u_scale)[:, None], (1, Nc)) if self.n_u else np.zeros((0, Nc))
        ubU = np.tile(((uhi - self.u_shift) / self.u_scale)[:, None], (1, Nc)) if self.n_u else np.zeros((0, Nc))
        lbz, ubz = [lbX.ravel(order="F"), lbU.ravel(order="F")], [ubX.ravel(order="F"), ubU.ravel(order="F")]
        if self.free_final_time:
            tlo, thi = ocp.t_final_bounds()
            lbz.append([tlo / self.t_scale])
            ubz.append([thi / self.t_scale])
        plo = np.concatenate([c.lower for c in ocp.path]) / self.path_scale if ocp.path else np.zeros(0)
        phi = np.concatenate([c.upper for c in ocp.path]) / self.path_scale if ocp.path else np.zeros(0)
        flat = lambda parts: np.concatenate([np.atleast_1d(b) for b in parts]) if parts else np.zeros(0)  # noqa: E731
        blo, bhi = flat(bnd_lo), flat(bnd_hi)
        ilo, ihi = self._interior_bounds(xlo, xhi, plo, phi)
        hlo, hhi = self._hull_bounds(lbU, ubU)
        object.__setattr__(self, "boundary_parameter_rows", tuple(param_rows))
        object.__setattr__(self, "lbz", np.concatenate(lbz))
        object.__setattr__(self, "ubz", np.concatenate(ubz))
        object.__setattr__(self, "lbg", np.concatenate([np.zeros(self.n_x * Nc), np.tile(plo, Nc), blo, ilo, hlo]))
        object.__setattr__(self, "ubg", np.concatenate([np.zeros(self.n_x * Nc), np.tile(phi, Nc), bhi, ihi, hhi]))
        sizes = [("defect", self.n_x * Nc), ("path", self.n_path * Nc), ("boundary", blo.size), ("interior", ilo.size),
                 ("hull", hlo.size)]
        object.__setattr__(self, "rows", tuple((n, s) for n, s in sizes if s or n == "defect"))
        starts = np.cumsum([0] + [s for _, s in sizes])
        object.__setattr__(self, "_row_slices", {n: slice(int(a), int(a + s)) for (n, s), a in zip(sizes, starts)})

    def _interior_bounds(self, xlo, xhi, plo, phi):
        if not self.interior_points:
            return np.zeros(0), np.zeros(0)
        i = self.interior_state_indices
        lo = list((xlo[i] - self.x_shift[i]) / self.x_scale[i]) + list(plo)
        hi = list((xhi[i] - self.x_shift[i]) / self.x_scale[i]) + list(phi)
        n = self.n_elements * self.interior_points
        return np.tile(lo, n), np.tile(hi, n)

    def _hull_bounds(self, lbU, ubU):
        """Scaled bounds of the hull rows: the control's own (the Bernstein coefficients of a constant are
        that constant, so the scaling's shift cancels: b_bar = Bu u_bar)."""
        n_coef = self.degree - 1
        if not self.hull_control_indices or n_coef < 1:
            return np.zeros(0), np.zeros(0)
        j = self.hull_control_indices
        per_element = (np.tile(lbU[j, 0], n_coef), np.tile(ubU[j, 0], n_coef))
        return np.tile(per_element[0], self.n_elements), np.tile(per_element[1], self.n_elements)

    @property
    def hull_matrix(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, cols, values) of the constant hull block: row r of the block is sum_k Bu[c, k] ubar_j at
        the element's collocation points k (rows element-major, then coefficient c, then control j)."""
        n_coef, d, nh = self.degree - 1, self.degree, len(self.hull_control_indices)
        rows, cols, vals = [], [], []
        if n_coef < 1 or not nh:
            return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
        Bu = self.tables.Bu
        for i in range(self.n_elements):
            for c in range(n_coef):
                for jj, j in enumerate(self.hull_control_indices):
                    r = (i * n_coef + c) * nh + jj
                    for k in range(d):
                        rows.append(r)
                        cols.append(int(self.control_index(i * d + k, j)))
                        vals.append(Bu[c, k])
        return np.array(rows, int), np.array(cols, int), np.array(vals)

    # ---- sizes of the vectors --------------------------------------------------------------------
    @property
    def n_g(self) -> int:
        return int(self.lbg.size)

    @property
    def n_boundary_rows(self) -> int:
        return self.row_slice("boundary").stop - self.row_slice("boundary").start

    @property
    def n_interior_rows(self) -> int:
        return self.row_slice("interior").stop - self.row_slice("interior").start

    @property
    def n_hull_rows(self) -> int:
        return self.row_slice("hull").stop - self.row_slice("hull").start

    # ---- where things live in z (and lam_x) ------------------------------------------------------
    @property
    def state_slice(self) -> slice:
        return slice(0, self.n_x * self.n_nodes)

    @property
    def control_slice(self) -> slice:
        nX = self.n_x * self.n_nodes
        return slice(nX, nX + self.n_u * self.n_points)

    @property
    def t_final_index(self) -> int | None:
        """Index of tf / t_scale in z (None for a fixed final time)."""
        return self.n_z - 1 if self.free_final_time else None

    def state_index(self, node, state) -> np.ndarray:
        """Index in z of state ``state`` (index) at state node ``node`` (arrays broadcast)."""
        return np.asarray(node) * self.n_x + np.asarray(state)

    def control_index(self, point, control) -> np.ndarray:
        """Index in z of control ``control`` at collocation point ``point`` (arrays broadcast)."""
        return self.n_x * self.n_nodes + np.asarray(point) * self.n_u + np.asarray(control)

    def states(self, z) -> np.ndarray:
        """(n_x, M) scaled states of z (or the matching block of lam_x)."""
        return np.asarray(z)[self.state_slice].reshape(self.n_x, self.n_nodes, order="F")

    def controls(self, z) -> np.ndarray:
        """(n_u, Nc) scaled controls of z (or the matching block of lam_x)."""
        return np.asarray(z)[self.control_slice].reshape(self.n_u, self.n_points, order="F")

    def tail(self, z) -> np.ndarray:
        """What follows the controls in z: [tf / t_scale] if tf is free, else empty."""
        return np.asarray(z)[self.control_slice.stop:]

    def pack(self, states, controls, t_final_scaled=None) -> np.ndarray:
        """z from (n_x, M) scaled states, (n_u, Nc) scaled controls and tf / t_scale (free tf only)."""
        parts = [np.asarray(states, float).ravel(order="F"), np.asarray(controls, float).ravel(order="F")]
        if self.free_final_time:
            parts.append(np.atleast_1d(np.asarray(t_final_scaled, dtype=float)))
        return np.concatenate(parts)

    # ---- where things live in g (and lam_g) ------------------------------------------------------
    def row_slice(self, block: str) -> slice:
        """Rows of one block of g: "defect", "path", "boundary", "interior" or "hull" (empty if absent)."""
        return self._row_slices[block]

    def defect_rows(self, lam_g) -> np.ndarray:
        """(n_x, Nc) block of g or lam_g of the collocation equations."""
        return np.asarray(lam_g)[self.row_slice("defect")].reshape(self.n_x, self.n_points, order="F")

    def path_rows(self, lam_g) -> np.ndarray:
        """(n_path, Nc) block of g or lam_g of the path constraints."""
        return np.asarray(lam_g)[self.row_slice("path")].reshape(self.n_path, self.n_points, order="F")

    # ---- what each row is ------------------------------------------------------------------------
    def row_labels(self) -> list[tuple[str, str, int]]:
        """(block, name, where) of every row of g: "where" is the collocation point (defect, path), the
        interior check point (interior), the element (hull), or -1 (boundary)."""
        ocp = self.ocp
        path = [c.name if c.size == 1 else f"{c.name}[{k}]" for c in ocp.path for k in range(c.size)]
        out = [("defect", n, c) for c in range(self.n_points) for n in ocp.state_names]
        out += [("path", n, c) for c in range(self.n_points) for n in path]
        out += [("boundary", f"{'initial' if col == 0 else 'final'} {ocp.state_names[j]}", -1)
                for col, j, _ in self.boundary_parameter_rows]
        out += [("boundary", c.name if c.size == 1 else f"{c.name}[{k}]", -1) for c in ocp.boundary for k in range(c.size)]
        if self.interior_points:
            names = list(self.interior_states) + path
            out += [("interior", n, q) for q in range(self.n_elements * self.interior_points) for n in names]
        hull = [ocp.control_names[j] for j in self.hull_control_indices]
        out += [("hull", f"{n} b{c}", i) for i in range(self.n_elements) for c in range(self.degree - 1) for n in hull]
        return out

    def worst_rows(self, g, n: int = 5) -> list[tuple[str, str, int, float]]:
        """The ``n`` constraint names (block, name) of largest scaled violation of ``g`` (with the row's
        "where" and the violation), largest first; rows within their bounds are left out."""
        g = np.asarray(g, dtype=float).reshape(-1)
        viol = np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0)
        best: dict = {}
        for (block, name, where), v in zip(self.row_labels(), viol):
            key = (block, name)
            if v > 0.0 and v > best.get(key, (0, 0.0))[1]:
                best[key] = (where, float(v))
        ranked = sorted(best.items(), key=lambda kv: -kv[1][1])[:n]
        return [(b, nm, w, v) for (b, nm), (w, v) in ranked]

    # ---- columns the derivative assembly needs ---------------------------------------------------
    @property
    def point_columns(self) -> np.ndarray:
        """(Nc, n_x + n_u): z indices of the variables of collocation point c (xbar at node c+1, ubar)."""
        c = np.arange(self.n_points)[:, None]
        return np.hstack([self.state_index(c + 1, np.arange(self.n_x)[None, :]),
                          self.control_index(c, np.arange(self.n_u)[None, :])])

    @property
    def boundary_columns(self) -> np.ndarray:
        """z indices of (xbar at node 0, xbar at node M-1, tf / t_scale if free): the boundary terms' inputs."""
        ix = np.arange(self.n_x)
        tf = [self.t_final_index] if self.free_final_time else []
        return np.concatenate([self.state_index(0, ix), self.state_index(self.n_nodes - 1, ix), tf]).astype(int)

    @property
    def element_columns(self) -> np.ndarray:
        """(N, (d+1) n_x + d n_u): z indices of element i's variables (its d+1 state nodes, node-major,
        then its d controls, point-major) -- the inputs of the interior-point rows."""
        d, ix, iu = self.degree, np.arange(self.n_x), np.arange(self.n_u)
        return np.array([np.concatenate([self.state_index(np.arange(i * d, i * d + d + 1)[:, None], ix).ravel(),
                                         self.control_index(np.arange(i * d, i * d + d)[:, None], iu).ravel()])
                         for i in range(self.n_elements)], dtype=int)

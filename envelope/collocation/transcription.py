"""Direct collocation of an ``OCP`` on Legendre-Gauss-Radau finite elements, solved by IPOPT.

Transcription (Betts 2010, sec. 4.5 and 4.6; Garg et al. 2010 for LGR): time t = tf * s, s in [0, 1]
split into elements (``mesh``) of d + 1 state nodes each (``radau``), neighbouring elements sharing
their end node; the states at the nodes, the controls at the collocation points and tf (when free)
are the decision variables (``layout``: where each lives in the NLP vectors, and the bounds); the
collocation equations, path, boundary and interior rows and the objective form one CasADi graph
(``nlp``) whose Jacobian and Hessian are assembled from per-node blocks (``derivatives``); guesses,
resampled results, multiplier transfer and tail starts are vectors of the layout (``starts``).

A ``Transcription`` builds all of it once, with the IPOPT solver; ``solve`` only calls the prebuilt
solver, with the problem parameters as NLP parameters.
"""

from __future__ import annotations

import itertools
import time
from typing import Mapping

import casadi as ca
import numpy as np

from . import starts
from .derivatives import structured_derivatives
from .layout import Layout, check_mesh
from .nlp import build_nlp
from .ocp import OCP
from .result import OCPResult, active_bounds
from .starts import Guess

#: IPOPT defaults for this engine; any of them can be overridden by ``ipopt_options``.
#: The barrier update is IPOPT's default "monotone": on the Betts Shuttle from 32 initial guesses it
#: always reached the global optimum, in at most 6 s (worst case), while "adaptive" fell into two
#: local optima and spent up to 57 s in its barrier-update linear solves (measured here, IPOPT 3.14
#: with MUMPS).
DEFAULT_IPOPT_OPTIONS = {
    "print_level": 0,
    "sb": "yes",
    "max_iter": 3000,
    "tol": 1e-8,
}

#: Extra IPOPT options of the warm-start solver (primal and dual start near a previous optimum):
#: start the barrier parameter small and do not push the given point far into the interior
#: (IPOPT options reference, "Warm Start").
WARM_START_IPOPT_OPTIONS = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-9,
    "warm_start_bound_frac": 1e-9,
    "warm_start_slack_bound_push": 1e-9,
    "warm_start_slack_bound_frac": 1e-9,
    "warm_start_mult_bound_push": 1e-9,
    "mu_init": 1e-6,
}

#: The relaxed warm start (``solve(..., warm_start="relaxed")``): primal-dual start from a point that
#: is *not* near this NLP's optimum (a coarse mesh's answer transferred to a refined mesh whose
#: collocation residual there was of order one): a larger barrier parameter and pushes into the
#: interior, so that the first steps are not cut to ~1e-3 by the fraction-to-the-boundary rule.
#: Measured on the booster's thesis grid (maximum-downrange refinements, ``DownrangeProblem.refine``):
#: 100 m/s -90 deg max 421 + 245 -> 211 + 24 iterations; on nearly converged minimum-downrange
#: refinements it costs more (10 m/s -90 deg min 28 + 19 -> 258 + 149), hence the choice per case.
RELAXED_WARM_START_IPOPT_OPTIONS = dict(WARM_START_IPOPT_OPTIONS, mu_init=1e-4, warm_start_bound_push=1e-6,
                                        warm_start_bound_frac=1e-6, warm_start_slack_bound_push=1e-6,
                                        warm_start_slack_bound_frac=1e-6, warm_start_mult_bound_push=1e-6)
#: Warm-start modes of ``Transcription.solve(..., warm_start=...)``.
WARM_STARTS = {"tight": WARM_START_IPOPT_OPTIONS, "relaxed": RELAXED_WARM_START_IPOPT_OPTIONS}
#: Extra IPOPT options of a cold start that expects infeasibility (``solve(..., expect_infeasible=True)``):
#: IPOPT's heuristics that call the restoration phase sooner and leave it only after more reduction of the
#: constraint violation (IPOPT options reference, "expect_infeasible_problem"), for a second start that
#: is to confirm (or refute) a local infeasibility.
EXPECT_INFEASIBLE_IPOPT_OPTIONS = {"expect_infeasible_problem": "yes"}

_KEYS = itertools.count(1)  # unique transcription identities (results remember which built them)

#: A bound counts as active when the scaled variable/constraint is within this distance of it.
ACTIVE_TOL = 1e-6


class Transcription:
    """LGR direct collocation of ``ocp`` with a fixed mesh, built once, solved many times.

    Parameters
    ----------
    ocp:         the problem (``OCP``).
    n_elements:  number of finite elements N (>= 1); ignored when ``mesh`` is given.
    degree:      collocation degree d per element (1..12; 3-5 typical): N d collocation points.
    mesh:        optional element boundaries as fractions of tf: increasing, from 0 to 1.
    expand:      expand the whole MX graph to SX and let CasADi differentiate it symbolically.
                 Off by default: on the Betts Shuttle at 150 collocation points
                 (benchmarks/bench_betts.py, CPU seconds) build + solve takes 0.13 s with the default
                 structured derivatives, 0.23 s with CasADi's MX derivatives and 0.47 s expanded
                 (SX Jacobian and Hessian generation of the whole NLP dominate); per solve the
                 expanded NLP is only ~10 % faster than the structured one.  Ignored (off) when a
                 user function cannot be evaluated on SX.
    ipopt_options: IPOPT options overriding ``DEFAULT_IPOPT_OPTIONS`` (names without "ipopt.").
    active_tol:  tolerance (scaled units) for reporting active bounds.
    evaluation:  how the per-node functions enter the graph: "map" (one ``Function.map`` node over
                 all collocation points; the default) or "loop" (one call node per collocation point;
                 kept to benchmark the difference).  Threaded maps were measured and did not help
                 (2 cores; this CasADi build has no OpenMP).
    derivatives: "structured" (default): the constraint Jacobian and Lagrangian Hessian are
                 assembled from per-node SX derivative functions mapped over the nodes (see
                 ``derivatives``; same values as CasADi's, evaluated several times faster, no
                 expansion); "casadi": let CasADi differentiate the whole graph.  Structured
                 derivatives need SX-evaluable user functions and ``expand=False``; otherwise
                 "casadi" is used (``self.derivatives`` tells which).

    interior_points: k > 0 also imposes the state bounds of ``interior_states`` (default: every state
                 with a finite bound) and every path constraint at k points inside each element, the
                 midpoints of the k widest gaps between its state nodes, where the states are the
                 element's polynomial and the controls its control polynomial.  Collocation imposes
                 bounds at the nodes only; a state riding its bound overshoots between them (measured
                 on the downrange problems: up to 0.8 deg beyond the flight-path-angle bound, 67 m
                 above the altitude cap).  The rows follow the boundary rows in g.
    hull_controls: names of controls whose element polynomials (degree d - 1 through the d collocation
                 values) keep their bounds on the *whole* element: the Bernstein coefficients of each
                 polynomial are bounded (convex-hull property, ``radau``), d - 1 linear rows per element
                 and control, last in g.  For a state driven by its rate (dx/dt = u) the state
                 polynomial's derivative is exactly that control polynomial at a converged solution, so
                 a rate limit then holds between the nodes too; bounds at the nodes alone let the
                 quadratic overshoot 2.78x at the element start (its extrapolation to tau = 0).

    Attributes: ``layout`` (``layout.Layout``: sizes, indices and bounds of the NLP vectors), ``nlp``
    (``nlp.NLP``: the graph), ``derivative_functions`` ({"jac_g", "hess_lag"} when structured, else
    {}), ``build_seconds`` (graph + nlpsol construction), ``solver_builds`` (IPOPT solvers built so
    far: 1, plus one per warm-start mode on first use; a re-solve builds nothing), ``mesh``,
    ``n_elements``, ``degree``, ``n_collocation_points``, ``node_fractions`` (M,), ``nlp_size``
    (variables, constraints).
    """

    def __init__(self, ocp: OCP, n_elements: int = 20, degree: int = 3, mesh=None, *, expand: bool = False,
                 ipopt_options: Mapping | None = None, active_tol: float = ACTIVE_TOL, evaluation: str = "map",
                 derivatives: str = "structured", interior_points: int = 0, interior_states=None,
                 hull_controls=()):
        t_start = time.perf_counter()
        self._key = next(_KEYS)
        if derivatives not in ("structured", "casadi"):
            raise ValueError(f"derivatives = {derivatives!r} is not allowed: use 'structured' or 'casadi'")
        if evaluation not in ("map", "loop"):
            raise ValueError(f"evaluation = {evaluation!r} is not allowed: use 'map' or 'loop'")
        if not isinstance(ocp, OCP):
            raise TypeError(f"ocp must be an OCP, got {type(ocp).__name__}")
        self.ocp, self.evaluation, self.active_tol = ocp, evaluation, float(active_tol)
        self.layout = Layout(ocp, check_mesh(mesh, n_elements), degree, int(interior_points), interior_states,
                             tuple(hull_controls))
        self.nlp = build_nlp(self.layout, evaluation)
        sx = all(self.nlp.node.is_sx)
        self.expand = bool(expand and sx)
        self.derivatives = "structured" if (derivatives == "structured" and sx and not self.expand) else "casadi"
        self.derivative_functions = {}
        if self.derivatives == "structured":
            jac_g, hess_lag = structured_derivatives(self.nlp)
            self.derivative_functions = {"jac_g": jac_g, "hess_lag": hess_lag}
        self._ipopt_options = dict(DEFAULT_IPOPT_OPTIONS, **(ipopt_options or {}))
        self.solver_builds = 0
        self._solver = self._make_solver(self._ipopt_options)
        self._warm_solvers = {}  # warm-start mode -> solver (``_warm``)
        self.warm_build_seconds = None  # set when the warm-start solver is first built
        self.build_seconds = time.perf_counter() - t_start

    # ---- sizes and mesh (the layout's) -----------------------------------------------------------
    @property
    def mesh(self) -> np.ndarray:
        return self.layout.mesh

    @property
    def n_elements(self) -> int:
        return self.layout.n_elements

    @property
    def degree(self) -> int:
        return self.layout.degree

    @property
    def n_collocation_points(self) -> int:
        return self.layout.n_points

    @property
    def node_fractions(self) -> np.ndarray:
        return self.layout.node_fractions

    @property
    def nlp_size(self) -> tuple[int, int]:
        return self.layout.n_z, self.layout.n_g

    # ---- solvers ---------------------------------------------------------------------------------
    def _make_solver(self, ipopt_opts):
        opts = {"expand": self.expand, "print_time": False, "ipopt": dict(ipopt_opts)}
        opts.update(self.derivative_functions)
        self.solver_builds += 1
        return ca.nlpsol("ocp", "ipopt", self.nlp.as_dict(), opts)

    def _warm(self, mode: str = "tight"):
        """The primal-dual warm-start solver of ``mode`` (``WARM_STARTS``), built on first use."""
        solver = self._warm_solvers.get(mode)
        if solver is None:
            t0 = time.perf_counter()
            opts = dict(self._ipopt_options)
            for k, v in WARM_STARTS[mode].items():
                opts.setdefault(k, v)
            solver = self._warm_solvers[mode] = self._make_solver(opts)
            if mode == "tight":
                self.warm_build_seconds = time.perf_counter() - t0
        return solver

    def jacobian(self, z, p) -> ca.DM:
        """The constraint Jacobian at (z, p): the structured one when built, else CasADi's."""
        jac = self.derivative_functions.get("jac_g")
        if jac is not None:
            return jac(z, p)[1]
        return self.nlp.casadi_derivatives()[0](z, p)[1]

    # ---- starts (``starts``) ---------------------------------------------------------------------
    def default_guess(self, params=None) -> Guess:
        """``starts.default_guess``: the straight line between the initial and final conditions."""
        return starts.default_guess(self.ocp, params)

    def guess_vector(self, guess: Guess, params=None) -> np.ndarray:
        """The decision vector z of a ``Guess`` (scaled, unclipped; ``starts.guess_vector``)."""
        return starts.guess_vector(self.layout, guess, self.ocp.parameter_vector(params))

    def guess_from_result(self, result: OCPResult) -> Guess:
        """A ``Guess`` sampling a previous result's polynomials at this transcription's nodes."""
        return starts.guess_from_result(self.layout, result)

    def transfer_multipliers(self, result: OCPResult) -> tuple[np.ndarray, np.ndarray]:
        """(lam_x, lam_g) for this mesh from a result of another mesh (``starts.transfer_multipliers``)."""
        return starts.transfer_multipliers(self.layout, result)

    def tail_start(self, result: OCPResult, first_element: int, params) -> tuple:
        """Exact primal-dual start (z, lam_x, lam_g) of a Bellman re-solve of the tail of ``result``
        from ``first_element`` on, for ``solve(start=...)`` (``starts.tail_start``)."""
        p = self.ocp.parameter_vector(params)
        return starts.tail_start(self.layout, result, first_element, p, self.nlp.objective_gradient, self.jacobian)

    def _start(self, p, guess, warm_duals, start):
        """(z0, lam_x0, lam_g0) of one solve (``solve``); the multipliers None for a primal start."""
        if start is not None:  # exact NLP vectors (z, lam_x, lam_g), e.g. from tail_start
            return tuple(np.asarray(a, dtype=float) for a in start)
        if guess is None:
            return starts.guess_vector(self.layout, self.default_guess(p), p), None, None
        if isinstance(guess, Guess):
            return starts.guess_vector(self.layout, guess, p), None, None
        if not isinstance(guess, OCPResult):
            raise TypeError(f"guess must be None, a Guess or an OCPResult, got {type(guess).__name__}")
        if guess.transcription_key == self._key and guess.z.size == self.layout.n_z:
            if warm_duals is None or warm_duals:
                return guess.z.copy(), guess.lam_x, guess.lam_g
            return guess.z.copy(), None, None
        z0 = starts.guess_vector(self.layout, self.guess_from_result(guess), p)
        if warm_duals and guess.lam_x is not None:
            return (z0, *self.transfer_multipliers(guess))
        return z0, None, None

    # ---- solve -------------------------------------------------------------------------------------
    def solve(self, params=None, guess=None, *, warm_duals: bool | None = None, start=None,
              warm_start: str = "tight", expect_infeasible: bool = False) -> OCPResult:
        """Solve the NLP for the given problem parameters.

        params:     None, {name: value} (missing names take their defaults) or a vector.
        guess:      None (``default_guess``), a ``Guess``, or an ``OCPResult``.  A result from this
                    same transcription is reused exactly (primal, and dual unless ``warm_duals`` is
                    False: then IPOPT runs with warm-start options); a result from another mesh is
                    resampled (primal; with ``warm_duals=True`` also the multipliers, see
                    ``transfer_multipliers``).
        warm_duals: force (True) or forbid (False) the dual warm start; default: use it whenever the
                    guess is a result of this transcription.
        start:      (z, lam_x, lam_g) NLP vectors to start from (primal-dual warm start; overrides
                    ``guess``), e.g. ``tail_start``.
        warm_start: IPOPT options of a primal-dual start: "tight" (``WARM_START_IPOPT_OPTIONS``: the
                    start is near this NLP's optimum) or "relaxed" (``RELAXED_WARM_START_IPOPT_OPTIONS``:
                    it is not, e.g. a coarse mesh's answer with large collocation residuals).
        expect_infeasible: a primal start with ``EXPECT_INFEASIBLE_IPOPT_OPTIONS`` (its solver built on
                    first use).
        The NLP is not rebuilt: the only per-call cost is IPOPT (plus, on the first warm-started
        call, building the warm-start solver once, reported as ``warm_build_seconds``).
        """
        if warm_start not in WARM_STARTS:
            raise ValueError(f"warm_start = {warm_start!r}: allowed {', '.join(map(repr, WARM_STARTS))}")
        p = self.ocp.parameter_vector(params)
        self._check_boundary_parameters(p)
        z0, lam_x0, lam_g0 = self._start(p, guess, warm_duals, start)
        if warm_duals and lam_x0 is None:
            raise ValueError("warm_duals=True needs an OCPResult (with multipliers) as the guess")
        L = self.layout
        z0 = np.clip(z0, L.lbz, L.ubz)
        args = dict(x0=z0, p=p, lbx=L.lbz, ubx=L.ubz, lbg=L.lbg, ubg=L.ubg)
        if lam_x0 is not None:
            solver = self._warm(warm_start)
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        elif expect_infeasible:
            solver = self._warm_solvers.get("expect_infeasible")
            if solver is None:
                opts = dict(self._ipopt_options, **EXPECT_INFEASIBLE_IPOPT_OPTIONS)
                solver = self._warm_solvers["expect_infeasible"] = self._make_solver(opts)
        else:
            solver = self._solver
        t0 = time.perf_counter()
        sol = solver(**args)
        solve_seconds = time.perf_counter() - t0
        return self._result(sol, solver.stats(), p, solve_seconds, z0)

    def solve_sequence(self, params_sequence, guess=None) -> list:
        """Solve for each parameter set in turn (a sweep or a continuation), warm-starting each
        solve from the previous successful result (primal and dual).  If a warm-started solve
        fails, it is retried with the primal warm start only, then from ``guess`` (cold); the
        result kept is the first success, or the cold attempt.  Returns one ``OCPResult`` per
        parameter set, in order; nothing is rebuilt."""
        results, previous = [], None
        for params in params_sequence:
            attempts = []
            if previous is not None:
                attempts += [(previous, True), (previous, False)]
            attempts.append((guess, None))
            for g, duals in attempts:
                res = self.solve(params, g, warm_duals=duals)
                if res.success:
                    break
            results.append(res)
            if res.success:
                previous = res
        return results

    def _check_boundary_parameters(self, p):
        """A parameter that fixes a state must lie within that state's bounds (else the NLP is
        infeasible by construction and IPOPT would take many iterations to say so)."""
        ocp = self.ocp
        for which in ("initial", "final"):
            for name, val in getattr(ocp, which).items():
                if isinstance(val, str):
                    spec = ocp.states[ocp.state_index(name)]
                    v = p[ocp.parameter_index(val)]
                    if not spec.lower <= v <= spec.upper:
                        raise ValueError(f"parameter {val!r} = {v} fixes the {which} {name!r}, which must lie in "
                                         f"[{spec.lower}, {spec.upper}]")

    # ---- result ------------------------------------------------------------------------------------
    def _result(self, sol, stats, p, solve_seconds, z0) -> OCPResult:
        ocp, L, nlp = self.ocp, self.layout, self.nlp
        z = np.asarray(sol["x"]).reshape(-1)
        lam_x = np.asarray(sol["lam_x"]).reshape(-1)
        lam_g = np.asarray(sol["lam_g"]).reshape(-1)
        status = stats.get("return_status", "unknown")
        success = bool(stats.get("success", False))
        if not (np.isfinite(z).all() and np.isfinite(lam_x).all() and np.isfinite(lam_g).all()):
            # never hand out NaN/Inf: report the failure and show the starting point instead
            z, lam_x, lam_g = z0.copy(), np.zeros_like(lam_x), np.zeros_like(lam_g)
            success = False
            status = f"{status} (non-finite iterate; the result holds the initial guess)"
        Xb, Ub, tf = (np.asarray(v) for v in nlp.unpack(z))
        tf = float(tf.item())
        X = L.x_shift[:, None] + L.x_scale[:, None] * Xb
        U = L.u_shift[:, None] + L.u_scale[:, None] * Ub
        M = L.n_nodes
        t = L.node_fractions * tf
        G = np.asarray(nlp.path_values(z, p)).reshape(-1, M - 1) * (L.path_scale[:, None] if L.path_scale.size else 1.0)
        path, path_mult, row = {}, {}, 0
        lam_path = L.path_rows(lam_g) * (ocp.objective.scale / L.path_scale[:, None]) if L.n_path else None
        for c in ocp.path:
            path[c.name] = G[row:row + c.size]
            path_mult[c.name] = lam_path[row:row + c.size]
            row += c.size
        g = np.asarray(nlp.constraints(z, p)).reshape(-1)
        return OCPResult(
            success=success, status=status, iterations=int(stats.get("iter_count", -1)),
            objective=float(nlp.objective_value(z, p)), t_final=tf, t=t, x=X.reshape(ocp.n_x, M),
            t_controls=t[1:], u=U.reshape(ocp.n_u, M - 1), path=path, parameters=p,
            state_names=ocp.state_names, control_names=ocp.control_names, parameter_names=ocp.parameter_names,
            build_seconds=self.build_seconds, solve_seconds=solve_seconds,
            active_bounds=active_bounds(L, z, g, t, tf, self.active_tol),
            mesh=self.mesh.copy(), degree=self.degree, z=z, lam_x=lam_x, lam_g=lam_g, transcription_key=self._key,
            path_multipliers=path_mult)

    # ---- numerical helpers ------------------------------------------------------------------------
    def dynamics(self, x, u, p) -> np.ndarray:
        """Evaluate f at columns of x (n_x, n), u (n_u, n) with parameter vector p -> (n_x, n)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n = x.shape[1]
        u = np.asarray(u, dtype=float).reshape(self.ocp.n_u, n)
        return np.asarray(self.nlp.node.dynamics.map(n)(x, u, np.asarray(p, dtype=float)))

"""Open-loop replay of a collocation solution: the dynamics driven by the solution's own polynomials.

The replay integrates dx/dt = f(x, c(t), p) element by element, where the driving signals c are
polynomials of the solution (``envelope.collocation.result``: per element, the state polynomial
through the element's d + 1 nodes; the booster's throttle and attitude and every flap deflection are
such "actuator" states), saturated at their bounds.  One CasADi definition of the dynamics serves the
optimiser and this replay: ``f`` is the same ``casadi.Function`` the NLP collocates.

Per element i = [t_i, t_i + T_i] with local time tau = (t - t_i) / T_i in [0, 1]:

    dx/dtau = T_i f(x, clip(A_i [tau^d, ..., tau, 1]^T, lower, upper), p)

A_i (n_c, d + 1) are the power-basis coefficients of the driving polynomials of element i, computed
for every element at once from the nodes (``RadauTables.C``); the control law and the right-hand side
are one compiled Function of (x, tau, A_i, T_i), so a right-hand-side evaluation costs one call of
compiled code and no per-call numpy bookkeeping.  Each element restarts the integrator from the
state reached (the driving polynomials have kinks at element boundaries; stepping across them would
cost the error control its order).

Dense samples (``run(..., taus=..., dense=[])``): each element integrated on an output grid of local
times ``taus`` (CVODES interpolates its own steps to the grid, so the samples cost no extra steps; the
scipy path uses ``t_eval``), with the inputs of f the compiled law gave there, for the path checks
between nodes (``envelope.downrange.solution_checks.dense_replay``).

Integrators (``method``):

* ``"cvodes"`` (default): SUNDIALS CVODES through ``casadi.integrator`` (Hindmarsh et al., "SUNDIALS:
  Suite of nonlinear and differential/algebraic equation solvers", ACM TOMS 31 (2005) 363-396); the
  whole element runs in compiled code.  First the non-stiff variant (Adams-Moulton with functional
  iteration: no Jacobian, no linear solves); an element where it fails (a stiff stretch, e.g. a fast
  pitch mode, exhausts its step budget) is integrated again by BDF with Newton iteration on the exact
  Jacobian of the compiled right-hand side.  Measured on a booster optimum (110 elements) and a
  glider optimum (76): Adams-functional 1.8x / 2.3x faster than BDF-Newton at the same rtol 1e-8,
  maximum altitude error against an rtol 1e-12 reference 6 mm / 4 mm (BDF: 16 mm / 23 mm).
  CVODES takes one absolute tolerance, so it integrates the scaled states x_k / s_k with
  s_k = atol_k / ATOL_SCALED: the per-state absolute tolerances ``atol`` hold in physical units.
* ``"DOP853"`` (or any ``scipy.integrate.solve_ivp`` method): the compiled right-hand side called
  through ``casadi.Function.buffer`` from scipy (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed.,
  1993, sec. II.10, the integrator of ``envelope.simulate.propagate``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from .radau import radau_tables

#: The one absolute tolerance CVODES sees, on the scaled states (module docstring).
ATOL_SCALED = 1e-8
#: Step-count cap per element (CVODES ``max_num_steps``); a replay that needs more has diverged.
MAX_STEPS_PER_ELEMENT = 100_000
#: Step budget of the non-stiff first try per element (then BDF-Newton takes the element over).
NONSTIFF_STEPS_PER_ELEMENT = 5_000
#: CVODES options of the two variants (module docstring).
NONSTIFF = {"linear_multistep_method": "adams", "nonlinear_solver_iteration": "functional",
            "max_num_steps": NONSTIFF_STEPS_PER_ELEMENT, "disable_internal_warnings": True}
STIFF = {"linear_multistep_method": "bdf", "nonlinear_solver_iteration": "newton",
         "max_num_steps": MAX_STEPS_PER_ELEMENT}


def driving_coefficients(x_nodes: np.ndarray, degree: int) -> np.ndarray:
    """(n_el, n_c, d + 1) power-basis coefficients (highest power first) of the state polynomials of
    the rows ``x_nodes`` (n_c, n_el * d + 1) on each element (``result`` module rule)."""
    x_nodes = np.atleast_2d(np.asarray(x_nodes, dtype=float))
    d = int(degree)
    n_el = (x_nodes.shape[1] - 1) // d
    idx = np.arange(n_el)[:, None] * d + np.arange(d + 1)[None, :]  # (n_el, d+1) node indices
    return np.einsum("cek,kj->ecj", x_nodes[:, idx], radau_tables(d).C)


class ElementReplay:
    """The compiled replay of one dynamics ``f(x, c, p)`` (module docstring).

    f:        casadi.Function (x, c, p) -> xdot, with n_x states and n_c inputs
    degree:   collocation degree d (the driving polynomials have degree d)
    n_drive:  number of driving polynomials a (rows of the coefficients A)
    law:      ``law(x, a) -> c``, CasADi arithmetic from the state and the driving values to the
              inputs of f (e.g. saturation at the bounds); default c = a.  Part of the compiled Function.
    p:        the fixed parameter vector of ``f``
    atol:     (n_x,) absolute tolerances in physical units; ``rtol`` the relative one

    Built once per dynamics (a few ms) and reused for every replay.  The CVODES path may be called
    from several threads (each CasADi call checks out its own work memory); the scipy path shares one
    evaluation buffer and may not.
    """

    def __init__(self, f: ca.Function, degree: int, n_drive: int, p, *, law=None, atol=None, rtol: float = 1e-8):
        self.n_x, self.n_c = int(f.size1_in(0)), int(n_drive)
        self.degree, self.rtol = int(degree), float(rtol)
        d = self.degree
        self.atol = np.full(self.n_x, 1e-8) if atol is None else np.asarray(atol, dtype=float).reshape(self.n_x)
        self.scale = self.atol / ATOL_SCALED
        x, tau, T = ca.MX.sym("x", self.n_x), ca.MX.sym("tau"), ca.MX.sym("T")
        A = ca.MX.sym("A", self.n_c, d + 1)
        powers = ca.vertcat(*[tau ** (d - j) for j in range(d + 1)])
        a = ca.mtimes(A, powers)
        c = a if law is None else law(x, a)
        xdot = T * f(x, c, ca.DM(np.asarray(p, dtype=float)))
        #: the inputs of f the law gives: (x, tau, A) -> c
        self.inputs = ca.Function("replay_inputs", [x, tau, A], [c], ["x", "tau", "A"], ["c"])
        #: dx/dtau in physical units: (x, tau, A, T) -> dx/dtau
        self.rhs = ca.Function("replay_rhs", [x, tau, A, T], [xdot], ["x", "tau", "A", "T"], ["xdot"])
        z = ca.MX.sym("z", self.n_x)
        S = ca.DM(self.scale)
        zdot = self.rhs(z * S, tau, A, T) / S
        dae = {"x": z, "t": tau, "p": ca.vertcat(ca.vec(A), T), "ode": zdot}
        self._dae, self._tol = dae, {"reltol": self.rtol, "abstol": ATOL_SCALED}
        #: (non-stiff, stiff) integrators per output grid of local times (``_integrators``)
        self._grids: dict = {}
        self._integrators((1.0,))
        #: elements the non-stiff try handed over to BDF, over this object's life
        self.stiff_elements = 0
        self._buffered = None

    def _integrators(self, taus: tuple) -> tuple:
        """The (non-stiff, stiff) CVODES integrators with the output grid ``taus``, built once per grid."""
        found = self._grids.get(taus)
        if found is None:
            tag = "" if taus == (1.0,) else f"_grid{len(taus)}"
            found = tuple(ca.integrator(f"replay_{name}{tag}", "cvodes", self._dae, 0.0, list(taus),
                                        {**self._tol, **opts}) for name, opts in (("adams", NONSTIFF), ("bdf", STIFF)))
            found = self._grids.setdefault(taus, found)
        return found

    def element(self, x0, A, T: float, method: str = "cvodes") -> np.ndarray:
        """The state at the end of one element of duration T, driving coefficients A (n_c, d + 1)."""
        return self.samples(x0, A, T, (1.0,), method)[:, -1]

    def samples(self, x0, A, T: float, taus=(1.0,), method: str = "cvodes") -> np.ndarray:
        """The states (n_x, len(taus)) of one element at the local times ``taus`` (increasing, in [0, 1])."""
        x0 = np.asarray(x0, dtype=float).reshape(self.n_x)
        A = np.asarray(A, dtype=float).reshape(self.n_c, self.degree + 1)
        taus = tuple(float(v) for v in taus)
        if method == "cvodes":
            nonstiff, stiff = self._integrators(taus)
            args = {"x0": x0 / self.scale, "p": np.concatenate([A.ravel(order="F"), [float(T)]])}
            try:
                zf = nonstiff(**args)["xf"]
            except RuntimeError:  # CVODES gave up (step budget, convergence): the stiff variant
                self.stiff_elements += 1
                zf = stiff(**args)["xf"]
            return np.asarray(zf, dtype=float).reshape(self.n_x, len(taus)) * self.scale[:, None]
        return self._scipy_element(x0, A, float(T), method, taus)

    def _scipy_element(self, x0, A, T, method, taus):
        if self._buffered is None:
            buf, run = self.rhs.buffer()
            args = [np.zeros(self.rhs.nnz_in(i)) for i in range(4)]
            res = np.zeros(self.n_x)
            for i, a in enumerate(args):
                buf.set_arg(i, memoryview(a))
            buf.set_res(0, memoryview(res))
            self._buffered = (buf, run, args, res)  # the buffer must outlive every call of run
        _, run, args, res = self._buffered
        args[2][:] = A.ravel(order="F")
        args[3][0] = T

        def f(tau, x):
            args[0][:] = x
            args[1][0] = tau
            run()
            return res.copy()

        sol = solve_ivp(f, (0.0, 1.0), x0, method=method, rtol=self.rtol, atol=self.atol, t_eval=taus)
        if not sol.success:
            raise RuntimeError(f"replay: integration failed at tau = {sol.t[-1]:.6g}: {sol.message}")
        return sol.y

    def run(self, x0, coefficients, durations, method: str = "cvodes", before_element=None, *,
            taus=(1.0,), dense: list | None = None) -> np.ndarray:
        """States at every element boundary, (n_x, n_el + 1), from x0 through the elements with
        ``coefficients`` (n_el, n_c, d + 1) and ``durations`` (n_el,).  ``before_element(i, x)`` may
        adjust (return) or reject (raise) the state entering element i.  Each element is integrated on
        the output grid ``taus`` (increasing, ending at 1); with a list ``dense``, every element appends
        its samples there: (states (n_x, k), inputs of f (n_in, k))."""
        taus = tuple(float(v) for v in taus)
        if not taus or taus[-1] != 1.0:
            raise ValueError(f"replay: the output grid must end at tau = 1, got {taus[-1:]}")
        x = np.asarray(x0, dtype=float).reshape(self.n_x).copy()
        out = np.empty((self.n_x, len(durations) + 1))
        out[:, 0] = x
        grid = np.array(taus)[None, :]
        for i, T in enumerate(durations):
            if before_element is not None:
                x = before_element(i, x)
            X = self.samples(x, coefficients[i], float(T), taus, method)
            if not np.all(np.isfinite(X)):
                raise RuntimeError(f"replay: non-finite state at the end of element {i}")
            if dense is not None:
                dense.append((X, np.asarray(self.inputs.map(len(taus))(X, grid, coefficients[i]), dtype=float)))
            x = X[:, -1]
            out[:, i + 1] = x
        return out


__all__ = ["ATOL_SCALED", "ElementReplay", "driving_coefficients"]

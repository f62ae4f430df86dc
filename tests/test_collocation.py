"""The LGR collocation engine on problems with analytic solutions.

Budget: about 3 s on 2 cores (all NLPs are small).
"""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from envelope.collocation import (
    OCP, Constraint, ControlSpec, Guess, Layout, Objective, ParameterSpec, StateSpec, Transcription,
    collocation_error, radau_tables, solve_adaptive,
)

G0 = 9.80665  # m/s^2, standard gravity (CGPM 1901)


# ---- problems -------------------------------------------------------------------------------------------
def bryson_denham(l=1.0 / 9.0, scale_x=None):
    """Bryson & Ho, "Applied Optimal Control" (1975), sec. 3.11, example 1: min int u^2/2 on [0, 1],
    x' = v, v' = u, x(0) = x(1) = 0, v(0) = -v(1) = 1, x <= l.  J* = 4/(9 l) for l <= 1/6; for
    l >= 1/4 the bound is inactive, u = -2, x = t - t^2, J* = 2."""
    return OCP(
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        states=[StateSpec("x", -10.0, l, scale=scale_x), StateSpec("v", -10.0, 10.0)],
        controls=[ControlSpec("a", -100.0, 100.0)],
        t_final=1.0,
        initial={"x": 0.0, "v": 1.0},
        final={"x": 0.0, "v": -1.0},
        objective=Objective(lagrange=lambda x, u, p: 0.5 * u[0] ** 2),
    )


def min_time_double_integrator():
    """x' = v, v' = u, |u| <= 1 from (x0, 0) to (0, 0) in minimum time: bang-bang, u = -1 then +1,
    switch at t = sqrt(x0), tf* = 2 sqrt(x0) (Bryson & Ho 1975, sec. 7.3)."""
    return OCP(
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        states=[StateSpec("x", -5.0, 5.0), StateSpec("v", -5.0, 5.0)],
        controls=[ControlSpec("u", -1.0, 1.0)],
        t_final=(0.1, 10.0),
        parameters=[ParameterSpec("x0", 1.0)],
        initial={"x": "x0", "v": 0.0},
        final={"x": 0.0, "v": 0.0},
        objective=Objective(mayer=lambda x0, xf, tf, p: tf),
    )


def brachistochrone(unit=1.0, scales=None):
    """Bernoulli's brachistochrone: x' = v sin th, y' = v cos th (y down), v' = g cos th, from rest
    at the origin to (xf, 0.6 m), minimum time.  Lengths in metres / ``unit`` (unit = 1000: km).
    ``xf`` (default 1 m) and ``g`` are problem parameters."""
    sc = scales or {}
    return OCP(
        dynamics=lambda x, u, p: ca.vertcat(x[2] * ca.sin(u[0]), x[2] * ca.cos(u[0]), p[1] * ca.cos(u[0])),
        states=[StateSpec("x", 0.0, 2.0 / unit, scale=sc.get("x")),
                StateSpec("y", 0.0, 2.0 / unit, scale=sc.get("y")),
                StateSpec("v", 0.0, 10.0 / unit, scale=sc.get("v"))],
        controls=[ControlSpec("theta", 0.0, math.pi, scale=sc.get("theta"))],
        t_final=(0.05, 3.0),
        parameters=[ParameterSpec("xf", 1.0 / unit), ParameterSpec("g", G0 / unit)],
        initial={"x": 0.0, "y": 0.0, "v": 0.0},
        final={"x": "xf", "y": 0.6 / unit},
        objective=Objective(mayer=lambda x0, xf, tf, p: tf),
    )


def cycloid_time(xf, yf, g=G0):
    """Descent time along the cycloid x = R (phi - sin phi), y = R (1 - cos phi) through (xf, yf):
    t = phi_f sqrt(R / g) (the classical solution)."""
    phi = brentq(lambda f: (f - math.sin(f)) / (1 - math.cos(f)) - xf / yf, 1e-3, 2 * math.pi - 1e-3)
    R = yf / (1 - math.cos(phi))
    return phi * math.sqrt(R / g)


# ---- LGR tables ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("d", [1, 2, 3, 4, 5, 7])
def test_radau_points_match_casadi_and_differentiate_polynomials_exactly(d):
    tab = radau_tables(d)
    assert np.allclose(tab.tau[1:], ca.collocation_points(d, "radau"), atol=1e-13)
    assert tab.tau[0] == 0.0 and tab.tau[-1] == 1.0
    for k in range(d + 1):  # the d+1-node polynomial differentiates degree <= d exactly
        expect = k * tab.tau[1:] ** (k - 1) if k else np.zeros(d)
        assert np.allclose(tab.D @ tab.tau**k, expect, atol=1e-11)
    for k in range(2 * d - 1):  # Radau quadrature is exact to degree 2d - 2
        assert tab.B @ tab.tau[1:] ** k == pytest.approx(1.0 / (k + 1), abs=1e-12)


def test_degree_out_of_range_is_rejected_with_the_allowed_range():
    with pytest.raises(ValueError, match=r"degree = 0 .*\[1, 12\]"):
        radau_tables(0)


# ---- analytic optima ---------------------------------------------------------------------------------------
def test_bryson_denham_state_constrained_optimum_and_active_arc():
    l = 1.0 / 9.0
    res = Transcription(bryson_denham(l), n_elements=30, degree=3).solve()
    assert res.success
    assert res.objective == pytest.approx(4.0 / (9.0 * l), rel=1e-5)
    # the bound x <= l is met exactly on [3 l, 1 - 3 l] (Bryson & Ho 1975, sec. 3.11)
    (arc,) = [a for a in res.active("state") if a.name == "x"]
    assert arc.side == "upper"
    h = 1.0 / 30
    assert abs(arc.times.min() - 3 * l) < h and abs(arc.times.max() - (1 - 3 * l)) < h
    assert res.states["x"].max() <= l + 1e-7  # IPOPT relaxes bounds by bound_relax_factor = 1e-8 (scaled)


def test_bryson_denham_unconstrained_dense_interpolation_is_the_exact_polynomial():
    res = Transcription(bryson_denham(l=1.0), n_elements=7, degree=3).solve()
    assert res.objective == pytest.approx(2.0, rel=1e-9)
    t = np.linspace(0.0, 1.0, 101)  # between nodes too: x = t - t^2 and u = -2 are representable
    assert np.allclose(res.state("x", t), t - t**2, atol=1e-9)
    assert np.allclose(res.state("v", t), 1 - 2 * t, atol=1e-9)
    assert np.allclose(res.control("a", t), -2.0, atol=1e-7)
    assert res.active() == []


def test_minimum_time_double_integrator_free_final_time_and_bang_bang():
    res = Transcription(min_time_double_integrator(), n_elements=10, degree=3).solve()
    assert res.success
    assert res.t_final == pytest.approx(2.0, abs=1e-6)
    active = {(a.kind, a.name, a.side): a.times for a in res.active_bounds}
    lower, upper = active[("control", "u", "lower")], active[("control", "u", "upper")]
    assert lower.max() <= 1.0 + 1e-9 and upper.min() >= 1.0 - 1e-9  # switch at sqrt(x0) = 1
    # bang-bang everywhere except possibly at the switch node t = 1 itself, where u is not unique
    assert len(lower) + len(upper) >= res.n_collocation_points - 1


def test_brachistochrone_matches_the_cycloid():
    res = Transcription(brachistochrone(), n_elements=10, degree=3).solve()
    assert res.success
    assert res.t_final == pytest.approx(cycloid_time(1.0, 0.6), rel=1e-7)
    assert res.final("x") == pytest.approx(1.0, abs=1e-9)


# ---- parameters, warm start, scaling --------------------------------------------------------------------
def test_parameter_resolve_without_rebuild_equals_a_fresh_build():
    ocp = brachistochrone()
    tr = Transcription(ocp, n_elements=8, degree=4)
    nlp, build = tr.nlp, tr.build_seconds
    assert tr.solver_builds == 1
    first = tr.solve({"xf": 1.0})
    again = tr.solve({"xf": 1.5})
    assert tr.nlp is nlp and tr.build_seconds == build and tr.solver_builds == 1  # nothing rebuilt
    fresh = Transcription(ocp, n_elements=8, degree=4).solve({"xf": 1.5})
    assert again.t_final == pytest.approx(fresh.t_final, rel=1e-10)
    assert np.allclose(again.x, fresh.x, atol=1e-8)
    assert again.t_final == pytest.approx(cycloid_time(1.5, 0.6), rel=1e-6)
    assert first.t_final == pytest.approx(cycloid_time(1.0, 0.6), rel=1e-6)
    # the initial-state parameter of the double integrator: tf* = 2 sqrt(x0)
    tr2 = Transcription(min_time_double_integrator(), n_elements=10, degree=3)
    assert tr2.solve({"x0": 2.25}).t_final == pytest.approx(3.0, abs=1e-3)


def test_warm_starts_reach_the_cold_optimum_and_a_start_at_the_optimum_stays_there():
    """Primal-dual and primal starts from a neighbouring solution converge to the optimum the cold start
    finds (the cycloid); a primal-dual start at an optimum returns that optimum.  (How many iterations
    each takes is IPOPT's path, not a promise of the code.)"""
    tr = Transcription(brachistochrone(), n_elements=10, degree=3)
    base = tr.solve({"xf": 1.0})
    cold = tr.solve({"xf": 1.05})
    warm = tr.solve({"xf": 1.05}, base)  # primal and dual
    primal = tr.solve({"xf": 1.05}, base, warm_duals=False)
    assert cold.success and warm.success and primal.success
    assert cold.t_final == pytest.approx(cycloid_time(1.05, 0.6), rel=1e-6)
    assert warm.t_final == pytest.approx(cold.t_final, rel=1e-8)
    assert primal.t_final == pytest.approx(cold.t_final, rel=1e-8)
    again = tr.solve({"xf": 1.05}, cold)
    assert again.success and again.t_final == pytest.approx(cold.t_final, rel=1e-10)
    assert np.allclose(again.z, cold.z, rtol=0, atol=1e-8)


def test_guess_from_another_mesh_is_resampled():
    coarse = Transcription(brachistochrone(), n_elements=5, degree=3).solve()
    fine = Transcription(brachistochrone(), n_elements=20, degree=3)
    res = fine.solve(guess=coarse)
    assert res.success and res.t_final == pytest.approx(cycloid_time(1.0, 0.6), rel=1e-8)


def test_scaling_invariance_same_problem_in_kilometres():
    metres = Transcription(brachistochrone(1.0), n_elements=10, degree=3).solve()
    km = Transcription(brachistochrone(1000.0), n_elements=10, degree=3).solve()
    assert km.t_final == pytest.approx(metres.t_final, rel=1e-9)
    assert np.allclose(km.x * 1000.0, metres.x, rtol=1e-7, atol=1e-9)
    assert np.allclose(km.u, metres.u, atol=1e-7)
    # explicit (poor) scale factors change the NLP but not the optimum
    odd = Transcription(brachistochrone(1.0, {"x": 7.0, "y": 0.01, "v": 0.3, "theta": 3.0}),
                        n_elements=10, degree=3).solve()
    assert odd.success and odd.t_final == pytest.approx(metres.t_final, rel=1e-7)


# ---- mesh refinement ----------------------------------------------------------------------------------------
def test_refinement_locates_the_switch_of_a_bang_bang_control():
    ocp = min_time_double_integrator()
    tr = Transcription(ocp, n_elements=5, degree=3)  # the switch at t = 1 lies inside element 3
    res = tr.solve()
    err = collocation_error(tr, res)
    assert np.argmax(err) == 2 and err[2] > 1e3 * np.delete(err, 2).max()
    fine, _, history = solve_adaptive(ocp, n_elements=5, degree=3, tol=1e-6)
    assert history[-1]["max_error"] <= 1e-6
    assert abs(fine.t_final - 2.0) < abs(res.t_final - 2.0) and fine.t_final == pytest.approx(2.0, abs=1e-6)


def test_refinement_converges_on_a_smooth_problem():
    res, tr, history = solve_adaptive(brachistochrone(), n_elements=4, degree=3, tol=1e-7)
    errs = [h["max_error"] for h in history]
    assert errs[-1] <= 1e-7 and all(b < a for a, b in zip(errs, errs[1:]))
    assert res.t_final == pytest.approx(cycloid_time(1.0, 0.6), rel=1e-9)


# ---- path and boundary constraints, input checks ------------------------------------------------------------
def test_path_and_boundary_constraints_are_imposed():
    """Bryson-Denham with the state bound written as a path constraint and the final state as a
    general boundary constraint gives the same optimum."""
    l = 1.0 / 9.0
    ocp = OCP(
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        states=[StateSpec("x", -10.0, 10.0), StateSpec("v", -10.0, 10.0)],
        controls=[ControlSpec("a", -100.0, 100.0)],
        t_final=1.0, initial={"x": 0.0, "v": 1.0},
        path=[Constraint("x_max", lambda x, u, p: x[0], upper=l)],
        boundary=[Constraint("end", lambda x0, xf, tf, p: ca.vertcat(xf[0], xf[1]), lower=[0.0, -1.0], upper=[0.0, -1.0])],
        objective=Objective(lagrange=lambda x, u, p: 0.5 * u[0] ** 2),
    )
    res = Transcription(ocp, n_elements=30, degree=3).solve()
    assert res.objective == pytest.approx(4.0, rel=1e-4)
    assert res.path["x_max"].max() <= l + 1e-8
    assert any(a.kind == "path" and a.name == "x_max" for a in res.active_bounds)


def test_bad_inputs_name_the_field_and_the_allowed_range():
    with pytest.raises(ValueError, match=r"StateSpec\('h'\): lower = 2.0 must be <= upper = 1.0"):
        StateSpec("h", 2.0, 1.0)
    with pytest.raises(ValueError, match="t_final"):
        OCP(dynamics=lambda x, u, p: u, states=[StateSpec("x", 0, 1)], controls=[ControlSpec("u", 0, 1)],
            t_final=-1.0, objective=Objective(mayer=lambda a, b, t, p: t))
    with pytest.raises(ValueError, match="'q' is not a parameter"):
        OCP(dynamics=lambda x, u, p: u, states=[StateSpec("x", 0, 1)], controls=[ControlSpec("u", 0, 1)],
            t_final=1.0, initial={"x": "q"}, objective=Objective(mayer=lambda a, b, t, p: t))
    with pytest.raises(ValueError, match="n_elements = 0"):
        Transcription(bryson_denham(), n_elements=0)
    with pytest.raises(ValueError, match="parameter vector has length 3"):
        Transcription(min_time_double_integrator(), n_elements=2).solve([1.0, 2.0, 3.0])


def test_user_guess_on_its_own_grid():
    tr = Transcription(brachistochrone(), n_elements=10, degree=3)
    t = np.linspace(0.0, 0.6, 5)
    res = tr.solve(guess=Guess(t=t, states={"x": t / 0.6, "y": 0.6 * t / 0.6, "v": 3.0 * t / 0.6},
                               controls={"theta": 1.0}))
    assert res.success and res.t_final == pytest.approx(cycloid_time(1.0, 0.6), rel=1e-7)


def test_entry_state_parameter_outside_the_state_bounds_is_rejected_before_solving():
    tr = Transcription(min_time_double_integrator(), n_elements=4, degree=3)
    with pytest.raises(ValueError, match=r"parameter 'x0' = 7.0 fixes the initial 'x', which must lie in \[-5.0, 5.0\]"):
        tr.solve({"x0": 7.0})


def test_dense_interpolation_reproduces_every_node_value():
    res = Transcription(brachistochrone(), n_elements=6, degree=4).solve()
    assert np.allclose(res.states_at(res.t), res.x, rtol=0, atol=1e-12)
    assert np.allclose(res.controls_at(res.t_controls), res.u, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="t_final"):
        res.states_at([res.t_final * 1.5])


def test_lagrange_time_integral_equals_mayer_final_time():
    """min int_0^tf 1 dt is min tf: the Radau quadrature scales with a free final time."""
    base = min_time_double_integrator()
    lag = OCP(dynamics=base.dynamics, states=base.states, controls=base.controls, t_final=base.t_final,
              parameters=base.parameters, initial=base.initial, final=base.final,
              objective=Objective(lagrange=lambda x, u, p: 1.0 + 0.0 * x[0]))
    res = Transcription(lag, n_elements=10, degree=3).solve()
    assert res.objective == pytest.approx(2.0, abs=1e-6) and res.t_final == pytest.approx(res.objective, rel=1e-12)


def test_graph_variants_give_the_same_nlp():
    """map vs one call per node, MX vs SX-expanded, structured vs CasADi derivatives, callable vs
    casadi.Function (MX) dynamics: the same constraints and objective at random points of the
    layout's box, and the same optimum (the cycloid) within the solver's tolerance."""
    ocp = brachistochrone()
    base = Transcription(ocp, n_elements=6, degree=3)
    ref = base.solve()
    rng = np.random.default_rng(4)
    points = [rng.uniform(base.layout.lbz, base.layout.ubz) for _ in range(3)]
    pv = ocp.parameter_vector(None)
    x, u, p = ca.MX.sym("x", 3), ca.MX.sym("u", 1), ca.MX.sym("p", 2)
    f_mx = ca.Function("f", [x, u, p], [ocp.dynamics(x, u, p)])
    as_function = OCP(dynamics=f_mx, states=ocp.states, controls=ocp.controls, t_final=ocp.t_final,
                      parameters=ocp.parameters, initial=ocp.initial, final=ocp.final, objective=ocp.objective)
    for tr in (Transcription(ocp, n_elements=6, degree=3, evaluation="loop"),
               Transcription(ocp, n_elements=6, degree=3, expand=True),
               Transcription(ocp, n_elements=6, degree=3, derivatives="casadi"),
               Transcription(as_function, n_elements=6, degree=3)):
        for z in points:
            assert np.allclose(np.asarray(tr.nlp.constraints(z, pv)), np.asarray(base.nlp.constraints(z, pv)),
                               rtol=1e-12, atol=1e-12)
            assert float(tr.nlp.objective_value(z, pv)) == pytest.approx(float(base.nlp.objective_value(z, pv)),
                                                                        rel=1e-12)
        res = tr.solve()
        assert res.success and res.t_final == pytest.approx(ref.t_final, rel=1e-8)
        assert np.allclose(res.z, ref.z, rtol=0, atol=1e-6)


def test_solve_sequence_continues_along_a_parameter_sweep():
    tr = Transcription(brachistochrone(), n_elements=10, degree=3)
    xfs = [0.8, 0.9, 1.0, 1.1, 1.2]
    results = tr.solve_sequence([{"xf": x} for x in xfs])
    assert all(r.success for r in results)
    for x, r in zip(xfs, results):
        assert r.t_final == pytest.approx(cycloid_time(x, 0.6), rel=1e-6)
    # the later solves started primal-dual from the previous result (the warm-start solver, built once)
    assert tr.solver_builds == 2


@pytest.mark.parametrize("interior", [0, 2])
@pytest.mark.parametrize("make", [bryson_denham, min_time_double_integrator, brachistochrone])
def test_structured_derivatives_equal_casadis(make, interior):
    """The per-node assembled Jacobian and Hessian that IPOPT is given equal CasADi's own
    differentiation of the same graph, entry by entry and in sparsity, at random points of the
    layout's box with random multipliers (free and fixed tf, path constraints, rows at interior check
    points)."""
    from envelope.collocation.derivatives import structured_derivatives

    ocp = make()
    tr = Transcription(ocp, n_elements=4, degree=3, interior_points=interior)
    assert tr.derivatives == "structured"
    jac_g, hess_lag = tr.derivative_functions["jac_g"], tr.derivative_functions["hess_lag"]
    j_ref, h_ref = tr.nlp.casadi_derivatives()
    again = structured_derivatives(tr.nlp)  # also buildable on its own from the public NLP
    rng = np.random.default_rng(1)
    p = ocp.parameter_vector(None)
    for _ in range(3):
        z = rng.uniform(tr.layout.lbz, tr.layout.ubz)
        lam = rng.standard_normal(tr.layout.n_g)
        J1, J2 = jac_g(z, p)[1], j_ref(z, p)[1]
        H1, H2 = hess_lag(z, p, 0.7, lam), h_ref(z, p, 0.7, lam)
        assert J1.sparsity() == J2.sparsity() and H1.sparsity() == H2.sparsity()
        assert float(ca.norm_inf(J1 - J2)) <= 1e-12 * max(1.0, float(ca.norm_inf(J2)))
        assert float(ca.norm_inf(H1 - H2)) <= 1e-12 * max(1.0, float(ca.norm_inf(H2)))
        assert float(ca.norm_inf(again[1](z, p, 0.7, lam) - H1)) == 0.0


def test_tail_start_reproduces_the_remaining_flight_bellman():
    """Bellman on the discretisation: re-solving the minimum-time double integrator from its state at
    an element boundary, on the same elements (restricted mesh) and from ``tail_start``'s primal-dual
    point (feasible and stationary there), gives the remaining time tf* - t1 and the same tail.  Smooth variant (a minimum-energy
    cost on top of time keeps the optimum unique): x0 and v0 are parameters, so the tail's initial
    state is one too."""
    ocp = OCP(
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        states=[StateSpec("x", -5.0, 5.0), StateSpec("v", -5.0, 5.0)],
        controls=[ControlSpec("u", -1.0, 1.0)],
        t_final=(0.1, 10.0),
        parameters=[ParameterSpec("x0", 1.0), ParameterSpec("v0", 0.0)],
        initial={"x": "x0", "v": "v0"},
        final={"x": 0.0, "v": 0.0},
        objective=Objective(mayer=lambda x0, xf, tf, p: tf, lagrange=lambda x, u, p: 0.5 * u[0] ** 2),
    )
    tr = Transcription(ocp, n_elements=12, degree=3)
    res = tr.solve({"x0": 1.0, "v0": 0.0})
    assert res.success
    k = 4
    j = k * tr.degree
    sub = Transcription(ocp, mesh=(tr.mesh[k:] - tr.mesh[k]) / (1.0 - tr.mesh[k]), degree=3)
    params = {"x0": float(res.x[0, j]), "v0": float(res.x[1, j])}
    start = sub.tail_start(res, k, params)
    z, lam_x, lam_g = start
    L, p = sub.layout, ocp.parameter_vector(params)
    # the start is the parent's tail: feasible, and stationary with the derived multipliers
    g = np.asarray(sub.nlp.constraints(z, p)).ravel()
    assert (g >= L.lbg - 1e-9).all() and (g <= L.ubg + 1e-9).all()
    assert np.allclose(L.states(z), np.asarray(res.z)[:tr.layout.state_slice.stop].reshape(2, -1, order="F")[:, j:])
    grad = np.asarray(sub.nlp.objective_gradient(z, p)).ravel()
    stationarity = grad + np.asarray(ca.mtimes(sub.jacobian(z, p).T, ca.DM(lam_g))).ravel() + lam_x
    assert np.abs(stationarity).max() <= 1e-6 * max(1.0, np.abs(grad).max())
    r2 = sub.solve(params, start=start)
    assert r2.success
    assert r2.t_final == pytest.approx(res.t_final - res.t[j], rel=1e-6)
    assert np.allclose(r2.x, res.x[:, j:], rtol=0, atol=1e-5)  # the same tail: Bellman on the discretisation
    with pytest.raises(ValueError, match="restricted"):
        tr.tail_start(res, k, params)


def test_interior_points_keep_a_state_bound_between_the_nodes():
    """Bryson-Denham with x <= l active on an arc: at the nodes only, the state polynomial bulges above
    l between them; with the bound also at 2 interior points per element the dense overshoot shrinks,
    and J stays 4 / (9 l) (Bryson & Ho 1975, sec. 3.11)."""
    l = 1.0 / 9.0
    t = np.linspace(0.0, 1.0, 4001)
    over = {}
    for k in (0, 2):
        tr = Transcription(bryson_denham(l), n_elements=5, degree=3, interior_points=k)
        res = tr.solve()
        assert res.success
        assert res.objective == pytest.approx(4.0 / (9.0 * l), rel=2e-2)
        over[k] = float(np.max(res.states_at(t)[0]) - l)
    assert over[0] > 3e-4 and over[2] < 0.05 * over[0]  # measured 6.0e-4 -> 2.5e-6
    with pytest.raises(ValueError, match="at most the degree"):
        Transcription(bryson_denham(l), n_elements=4, degree=3, interior_points=4)


def test_multiplier_transfer_round_trips_on_the_same_mesh_and_warm_starts_a_refined_one():
    """transfer_multipliers divides by the quadrature weights and multiplies by the new ones: onto an
    identical mesh it must give back IPOPT's multipliers exactly; onto a split mesh the primal-dual
    start must still converge to the same optimum (Bryson-Denham, J = 4 / (9 l))."""
    ocp = bryson_denham(1.0 / 9.0)
    tr = Transcription(ocp, n_elements=6, degree=3)
    res = tr.solve()
    same = Transcription(ocp, mesh=tr.mesh.copy(), degree=3)
    lam_x, lam_g = same.transfer_multipliers(res)
    assert np.allclose(lam_x, res.lam_x, rtol=1e-12, atol=1e-14)
    assert np.allclose(lam_g, res.lam_g, rtol=1e-12, atol=1e-14)
    fine = Transcription(ocp, mesh=np.unique(np.concatenate([tr.mesh, 0.5 * (tr.mesh[1:] + tr.mesh[:-1])])), degree=3)
    warm = fine.solve(None, res, warm_duals=True)
    assert warm.success and warm.objective == pytest.approx(4.0 / (9.0 * (1.0 / 9.0)), rel=1e-2)


def test_relaxed_warm_start_reaches_the_same_optimum_and_bad_modes_are_refused():
    """solve(warm_start="relaxed") starts from the same primal-dual point with IPOPT's relaxed warm-start
    options (RELAXED_WARM_START_IPOPT_OPTIONS) and must reach the same optimum as the tight start
    (Bryson-Denham, J = 4 / (9 l)); an unknown mode names the allowed ones."""
    from envelope.collocation.transcription import RELAXED_WARM_START_IPOPT_OPTIONS, WARM_START_IPOPT_OPTIONS

    assert RELAXED_WARM_START_IPOPT_OPTIONS["mu_init"] > WARM_START_IPOPT_OPTIONS["mu_init"]
    ocp = bryson_denham(1.0 / 9.0)
    tr = Transcription(ocp, n_elements=6, degree=3)
    res = tr.solve()
    fine = Transcription(ocp, mesh=np.unique(np.concatenate([tr.mesh, 0.5 * (tr.mesh[1:] + tr.mesh[:-1])])), degree=3)
    tight = fine.solve(None, res, warm_duals=True)
    relaxed = fine.solve(None, res, warm_duals=True, warm_start="relaxed")
    assert tight.success and relaxed.success
    assert relaxed.objective == pytest.approx(tight.objective, rel=1e-6)
    assert relaxed.objective == pytest.approx(4.0 / (9.0 * (1.0 / 9.0)), rel=1e-2)
    with pytest.raises(ValueError, match="warm_start.*'tight', 'relaxed'"):
        fine.solve(None, res, warm_duals=True, warm_start="lukewarm")


@pytest.mark.parametrize("interior", [0, 2])
def test_layout_says_where_every_variable_and_row_of_the_nlp_lives(interior):
    """The public layout and the NLP graph agree: z packed from (states, controls, tf) unpacks to the
    same physical values; the row blocks tile g; the state and control bounds sit where the layout
    says (a fixed initial value, a parameter equality row, the tf bounds); a layout of another mesh
    has the sizes that mesh implies."""
    ocp = min_time_double_integrator()  # free tf, one parameter-fixed initial state, fixed final states
    tr = Transcription(ocp, n_elements=5, degree=3, interior_points=interior)
    L = tr.layout
    assert (L.n_nodes, L.n_points, L.n_z) == (16, 15, 2 * 16 + 15 + 1) and tr.nlp_size == (L.n_z, L.n_g)
    rng = np.random.default_rng(5)
    X, U, tau = rng.uniform(-1, 1, (2, L.n_nodes)), rng.uniform(-1, 1, (1, L.n_points)), 0.4
    z = L.pack(X, U, tau)
    assert np.array_equal(L.states(z), X) and np.array_equal(L.controls(z), U) and z[L.t_final_index] == tau
    Xu, Uu, tf = (np.asarray(v) for v in tr.nlp.unpack(z))
    assert np.allclose(Xu, X) and np.allclose(Uu, U) and tf.item() == pytest.approx(tau * L.t_scale)
    g = np.asarray(tr.nlp.constraints(z, ocp.parameter_vector(None))).ravel()
    blocks = [L.row_slice(b) for b in ("defect", "path", "boundary", "interior")]
    assert blocks[0].start == 0 and blocks[-1].stop == g.size == L.n_g
    assert all(a.stop == b.start for a, b in zip(blocks, blocks[1:]))
    assert L.n_boundary_rows == 1 and L.boundary_parameter_rows == ((0, 0, 0),)  # x(0) = parameter x0
    assert L.n_interior_rows == 2 * interior * 5  # 2 bounded states x k points x 5 elements
    v_idx = L.state_index(0, 1)  # v(0) = 0 is a fixed value: both bounds at its scaled 0
    assert L.lbz[v_idx] == L.ubz[v_idx] == pytest.approx((0.0 - L.x_shift[1]) / L.x_scale[1])
    end = L.state_index(L.n_nodes - 1, np.arange(2))
    assert np.array_equal(L.lbz[end], L.ubz[end])  # x(tf) = v(tf) = 0
    assert L.lbz[L.t_final_index] * L.t_scale == pytest.approx(0.1)
    assert L.ubz[L.t_final_index] * L.t_scale == pytest.approx(10.0)
    other = L.for_mesh(np.linspace(0.0, 1.0, 9))
    assert (other.n_elements, other.n_z) == (8, 2 * 25 + 24 + 1) and other.n_interior_rows == 2 * interior * 8


def rate_driven_bang_bang():
    """An actuator state a driven by its rate r (a' = r, |r| <= 1) and b' = a: maximise b(2) with
    a(0) = a(2) = 0.  The optimum is bang-bang, r = +1 then -1 switching at t = 1 (a rises to 1 and back),
    b(2)* = 1: the rate sits on both of its bounds."""
    return OCP(
        dynamics=lambda x, u, p: ca.vertcat(u[0], x[0]),
        states=[StateSpec("a", -5.0, 5.0), StateSpec("b", -10.0, 10.0)],
        controls=[ControlSpec("r", -1.0, 1.0)],
        t_final=2.0,
        initial={"a": 0.0, "b": 0.0},
        final={"a": 0.0},
        objective=Objective(mayer=lambda x0, xf, tf, p: xf[1], sense="max"),
    )


def test_radau_bernstein_coefficients_reproduce_the_control_polynomial():
    """RadauTables.Bu maps the values at the collocation points to Bernstein coefficients of the same
    degree d - 1 polynomial: evaluating them in the Bernstein basis gives back the Lagrange interpolant,
    and a constant has every coefficient equal to itself (Farouki 2012)."""
    from scipy.special import comb

    rng = np.random.default_rng(3)
    for d in (2, 3, 5):
        tab = radau_tables(d)
        u = rng.standard_normal(d)
        b = tab.Bu @ u
        tau = np.linspace(0.0, 1.0, 33)
        r = np.arange(d)
        bern = comb(d - 1, r)[None, :] * tau[:, None] ** r * (1 - tau[:, None]) ** (d - 1 - r)
        assert np.allclose(bern @ b, tab.control_basis(tau) @ u, atol=1e-12)
        assert np.allclose(tab.Bu @ np.ones(d), 1.0, atol=1e-12)


def test_hull_rows_keep_a_rate_limit_between_the_nodes():
    """With the rate control's Bernstein coefficients bounded (hull_controls), the actuator state's
    polynomial derivative stays within the rate limit everywhere, not only at the collocation points,
    and the optimum stays b(2) = 1 within the discretisation (the bang-bang switch between nodes)."""
    t = np.linspace(0.0, 2.0, 4001)
    tr = Transcription(rate_driven_bang_bang(), n_elements=5, degree=3, hull_controls=("r",))
    res = tr.solve()
    assert res.success
    assert res.objective == pytest.approx(1.0, abs=0.05)
    assert np.abs(res.state_derivatives_at(t)[0]).max() <= 1.0 + 1e-6
    assert np.abs(res.controls_at(t)[0]).max() <= 1.0 + 1e-6
    assert tr.layout.n_hull_rows == 5 * 2  # elements x (d - 1) coefficients x one control


def test_structured_derivatives_equal_casadis_with_hull_rows():
    """The constant hull block enters the structured Jacobian exactly as CasADi differentiates it."""
    ocp = rate_driven_bang_bang()
    tr = Transcription(ocp, n_elements=4, degree=3, interior_points=2, hull_controls=("r",))
    jac_g, hess_lag = tr.derivative_functions["jac_g"], tr.derivative_functions["hess_lag"]
    j_ref, h_ref = tr.nlp.casadi_derivatives()
    rng = np.random.default_rng(2)
    p = ocp.parameter_vector(None)
    z = rng.uniform(tr.layout.lbz, tr.layout.ubz)
    lam = rng.standard_normal(tr.layout.n_g)
    J1, J2 = jac_g(z, p)[1], j_ref(z, p)[1]
    assert J1.sparsity() == J2.sparsity()
    assert float(ca.norm_inf(J1 - J2)) <= 1e-12 * max(1.0, float(ca.norm_inf(J2)))
    assert float(ca.norm_inf(hess_lag(z, p, 0.7, lam) - h_ref(z, p, 0.7, lam))) <= 1e-12


def test_worst_rows_name_the_violated_constraint():
    """Layout.worst_rows names the constraint of largest scaled violation (block, name, where)."""
    tr = Transcription(bryson_denham(1.0 / 9.0), n_elements=4, degree=3, interior_points=2)
    L = tr.layout
    assert len(L.row_labels()) == L.n_g
    g = 0.5 * (np.where(np.isfinite(L.lbg), L.lbg, -1.0) + np.where(np.isfinite(L.ubg), L.ubg, 1.0))
    i = L.row_slice("interior").start + 1
    g[i] = L.ubg[i] + 3.0
    block, name, where, viol = L.worst_rows(g, 1)[0]
    assert (block, where) == ("interior", 0) and viol == pytest.approx(3.0)

"""The compiled open-loop replay (``envelope.collocation.replay``) and the downrange feasibility
replay built on it (``envelope.downrange.solution_checks.repropagate``; issue 17 item 1).

The equivalence tests replay the same node arrays twice: by ``repropagate`` (one compiled CasADi
Function per right-hand side, CVODES or DOP853) and by the reference algorithm it replaced, written
here with public names only: ``envelope.simulate.propagate`` element by element, with the actuator
states interpolated by ``OCPResult.states_at`` and saturated by ``DownrangeProblem.dynamics_controls``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from envelope.collocation import radau_tables
from envelope.collocation.replay import ElementReplay, driving_coefficients
from envelope.downrange import problem_for, solve_downrange
from envelope.downrange.guess import simulated_guess
from envelope.downrange.solution_checks import SAMPLES_PER_ELEMENT, dense_replay, limits_check, repropagate
from envelope.simulate import propagate
from solve_options import ONE_START, unlimited


# ------------------------------------------------------------------------------ analytic replays
def _ramp_replay(degree, lower=-np.inf, upper=np.inf):
    """dx/dt = c: the replayed state is the integral of the (saturated) driving polynomial."""
    x, c, p = ca.SX.sym("x"), ca.SX.sym("c"), ca.SX.sym("p")
    f = ca.Function("ramp", [x, c, p], [c])
    return ElementReplay(f, degree, 1, [0.0], law=lambda x, a: ca.fmin(ca.fmax(a, lower), upper), rtol=1e-12,
                         atol=[1e-12])


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("method", ["cvodes", "DOP853"])
def test_replay_integrates_the_driving_polynomial_exactly(degree, method):
    """With dx/dt = a(t), the state at each element end is x0 + the integral of the state polynomial
    through the element's nodes (exact quadrature of a degree-d polynomial: Radau weights are not
    enough, so integrate the power-basis coefficients)."""
    rng = np.random.default_rng(degree)
    mesh = np.array([0.0, 0.2, 0.5, 1.0])
    tf = 40.0
    nodes = rng.normal(size=(1, 3 * degree + 1))
    A = driving_coefficients(nodes, degree)  # (3, 1, d+1)
    T = np.diff(mesh) * tf
    X = _ramp_replay(degree).run([2.0], A, T, method=method)
    exact = 2.0 + np.concatenate([[0.0], np.cumsum([T[i] * np.polyval(np.polyint(A[i, 0]), 1.0) for i in range(3)])])
    np.testing.assert_allclose(X[0], exact, rtol=1e-9, atol=1e-9)


def test_driving_coefficients_reproduce_the_nodes_of_each_element():
    d = 3
    tab = radau_tables(d)
    nodes = np.arange(2 * (2 * d + 1), dtype=float).reshape(2, 2 * d + 1) ** 1.5
    A = driving_coefficients(nodes, d)
    for i in range(2):
        for r in range(2):
            np.testing.assert_allclose(np.polyval(A[i, r], tab.tau), nodes[r, i * d:(i + 1) * d + 1], atol=1e-9)


def test_saturated_driving_input_is_clipped_inside_the_compiled_law():
    """A driving value 5 saturated at 1 for a unit element: x(1) = x0 + 1, not x0 + 5."""
    A = np.zeros((1, 1, 2))
    A[0, 0, -1] = 5.0  # the constant polynomial 5 (degree 1)
    X = _ramp_replay(1, upper=1.0).run([0.0], A, [1.0])
    assert X[0, -1] == pytest.approx(1.0, abs=1e-9)


# ------------------------------------------------------------------------------ downrange equivalence
def _reference_repropagate(problem, res, rtol=1e-8, attitude="Theta", dense=None):
    """The replay ``repropagate`` replaced: ``propagate`` per element, the controls interpolated in
    numpy at every right-hand-side evaluation (``attitude="alpha"``: the attitude shifted by the
    flow-angle difference, holding the optimal angle of attack).  With a list ``dense``, each element's
    trajectory resampled at SAMPLES_PER_ELEMENT + 1 times: (times, states, controls as flown)."""
    mesh, tf, n = res.mesh, res.t_final, problem.n_phys
    i_theta = problem.dynamics.control_names.index("Theta") if attitude == "alpha" else -1
    x = res.x[:n, 0].astype(float).copy()
    out = [x.copy()]
    for i in range(mesh.size - 1):
        ta, T = mesh[i] * tf, (mesh[i + 1] - mesh[i]) * tf

        def law(t, s, ta=ta, T=T):
            tt = ta + min(max(t, 1e-9 * T), T)
            u = problem.dynamics_controls(res, tt)[:, 0]
            if i_theta >= 0:
                xo = res.states_at(np.array([tt]))[:, 0]
                u[i_theta] += math.atan2(s["w"], s["u"]) - math.atan2(xo[1], xo[0])
            return u

        if problem.model == "local-horizontal" and math.hypot(x[0], x[1]) <= 0.0:
            x[1] = -1e-6
        tr = propagate(problem.dynamics, x, T, law, v_min=None, h_ground=-1e6, rtol=rtol)
        if dense is not None:
            rs = tr.resample(SAMPLES_PER_ELEMENT + 1)
            dense.append((ta + rs.t, np.array([rs.states[nm] for nm in problem.phys_state_names]),
                          np.array([rs.controls[nm] for nm in problem.dynamics.control_names])))
        x = np.array([tr.states[nm][-1] for nm in problem.phys_state_names])
        out.append(x.copy())
    return np.array(out).T


def _result_on_nodes(problem, guess, x0, objective="max"):
    """An OCPResult of ``problem`` on its base mesh whose node values are a simulated descent."""
    tr = problem.transcription
    frac = np.concatenate([[0.0], (tr.mesh[:-1, None] + np.diff(tr.mesh)[:, None]
                                    * radau_tables(tr.degree).tau[None, 1:]).ravel()])
    t = frac * guess.t_final
    arrays = {"t": t}
    arrays.update({nm: np.interp(t, guess.t, np.asarray(guess.states[nm], dtype=float)) for nm in problem.state_names})
    arrays.update({nm: np.interp(t, guess.t, np.asarray(guess.controls[nm], dtype=float))
                   for nm in problem.control_names})
    params = problem.parameters(x0, objective, float(x0[problem.phys_state_names.index("h")]) + 10e3)
    return problem.result_from_arrays(arrays, params)


#: (vehicle, settings overrides, v0, gamma0_deg)
CASES = [("ariane-lfbb", {}, 1000.0, -30.0), ("ariane-lfbb", {}, 100.0, -60.0), ("shuttle", {}, 1000.0, -30.0),
         ("shuttle", {}, 100.0, -60.0)]


@pytest.mark.parametrize("vehicle,settings,v0,gamma0_deg", CASES)
def test_compiled_replay_agrees_with_the_reference_replay_to_the_integrator_tolerance(vehicle, settings, v0, gamma0_deg):
    """Same node arrays, both replays at rtol 1e-10: the final states agree to 1e-7 relative plus a
    small absolute slack per state (2 mm of altitude, 2e-9 rad = 1.3 cm of downrange; measured
    differences are 10-100x smaller), far below the feasibility tolerances of 150 m and 500 m."""
    prob = problem_for(vehicle, settings)
    x0 = prob.entry_state(v0, math.radians(gamma0_deg), 80e3)
    res = _result_on_nodes(prob, simulated_guess(prob, x0), x0)
    ref = _reference_repropagate(prob, res, rtol=1e-10)
    slack = {"u": 2e-5, "w": 2e-5, "V": 1e-5, "h": 2e-3, "theta": 2e-9, "m": 2e-4, "gamma": 1e-8}
    atol = np.array([slack[nm] for nm in prob.phys_state_names])
    for method in ("cvodes", "DOP853"):
        t, X = repropagate(prob, res, rtol=1e-10, method=method)
        assert X.shape == ref.shape and t.shape == (res.mesh.size,)
        np.testing.assert_allclose(t, res.mesh * res.t_final)
        diff = np.abs(X[:, -1] - ref[:, -1])
        assert np.all(diff <= 1e-7 * np.abs(ref[:, -1]) + atol), (method, dict(zip(prob.phys_state_names, diff)))


@pytest.mark.parametrize("vehicle,attitude", [("ariane-lfbb", "Theta"), ("ariane-lfbb", "alpha"), ("shuttle", "Theta")])
def test_dense_samples_of_the_compiled_replay_agree_with_the_reference_replay(vehicle, attitude):
    """The dense replay the limits are checked on (SAMPLES_PER_ELEMENT + 1 samples per element, the
    dynamics' outputs there): the compiled replay's samples against the reference replay's resampled
    trajectories, both at rtol 1e-10, at the same times; states, inputs and every derived output
    (load factor terms, dynamic pressure, density, Mach, alpha, ...) agree to 1e-6 of each output's
    largest magnitude, and the limit checks on both give the same peaks."""
    prob = problem_for(vehicle)
    x0 = prob.entry_state(1000.0, math.radians(-30.0), 80e3)
    res = _result_on_nodes(prob, simulated_guess(prob, x0), x0)
    ref_pieces, pieces = [], []
    _reference_repropagate(prob, res, rtol=1e-10, attitude=attitude, dense=ref_pieces)
    repropagate(prob, res, rtol=1e-10, attitude=attitude, dense=pieces)
    assert len(pieces) == len(ref_pieces) == res.mesh.size - 1
    assert all(p[1].shape[1] == SAMPLES_PER_ELEMENT + 1 for p in pieces)
    ref, new = dense_replay(prob, res, ref_pieces), dense_replay(prob, res, pieces)
    np.testing.assert_allclose(new.t, ref.t, rtol=1e-12, atol=1e-9)
    scale = np.max(np.abs(ref.x), axis=1, keepdims=True)
    assert np.all(np.abs(new.x - ref.x) <= 1e-6 * scale + 1e-9)
    assert set(new.y) == set(ref.y)
    for k in ref.y:
        tol = 1e-6 * max(float(np.max(np.abs(ref.y[k]))), 1e-12)
        assert np.max(np.abs(new.y[k] - ref.y[k])) <= tol, k
    lim_ref, lim_new = limits_check(prob, ref)["limits"], limits_check(prob, new)["limits"]
    assert lim_new.keys() == lim_ref.keys() and lim_new
    for k in lim_ref:
        assert lim_new[k]["peak"] == pytest.approx(lim_ref[k]["peak"], rel=1e-6, abs=1e-9), k


def test_replay_holding_the_angle_of_attack_agrees_with_the_reference_replay():
    """``attitude="alpha"`` (the booster's attitude follows the replayed flow angle) is compiled into
    the same Function: final states as the reference replay's, like the default rule."""
    prob = problem_for("ariane-lfbb")
    x0 = prob.entry_state(1000.0, math.radians(-30.0), 80e3)
    res = _result_on_nodes(prob, simulated_guess(prob, x0), x0)
    ref = _reference_repropagate(prob, res, rtol=1e-10, attitude="alpha")
    _, X = repropagate(prob, res, rtol=1e-10, attitude="alpha")
    _, X_theta = repropagate(prob, res, rtol=1e-10)
    atol = np.array([2e-5, 2e-5, 2e-3, 2e-9, 2e-4])
    assert np.all(np.abs(X[:, -1] - ref[:, -1]) <= 1e-7 * np.abs(ref[:, -1]) + atol)
    assert not np.allclose(X[:, -1], X_theta[:, -1])  # the rule changes the flight


@pytest.mark.slow
def test_compiled_replay_of_a_booster_optimum_agrees_with_the_reference_replay():
    """An optimal booster landing (the open-loop unstable case: a thrust-to-weight above 1 against
    gravity amplifies every error): at the default rtol 1e-8 both replays land within 0.1 m of each
    other and their downranges within 1 m.  The booster flies with its limits off, as measured: with them
    on this maximum fails its verification (feasibility, load factor and glide slope on the replay)."""
    booster = unlimited("ariane-lfbb")
    sol = solve_downrange(booster, 1000.0, -30.0, 80e3, "max", settings=ONE_START)
    assert sol.converged, sol.reason
    prob = problem_for(booster)
    x0 = prob.entry_state(1000.0, math.radians(-30.0), 80e3)
    h_max = 80e3 + float(prob.settings.altitude_margin)
    res = prob.result_from_arrays(sol.arrays, prob.parameters(x0, "max", h_max), sol.verification["mesh"])
    ref = _reference_repropagate(prob, res)
    _, X = repropagate(prob, res)
    ih, ith = prob.phys_state_names.index("h"), prob.phys_state_names.index("theta")
    assert np.abs(X[ih] - ref[ih]).max() < 0.1
    assert abs(X[ith, -1] - ref[ith, -1]) * prob.planet.radius < 1.0
    assert sol.verification["feasibility"]["passed"]


def test_a_stiff_element_is_handed_to_bdf_and_still_integrated_accurately():
    """dx/dt = -k (x - c), k = 1e6 per unit time: the non-stiff first try (Adams, functional
    iteration) exhausts its step budget; the element is integrated again by BDF and x(1) = c to
    within e^-k (analytic)."""
    x, c, p = ca.SX.sym("x"), ca.SX.sym("c"), ca.SX.sym("p")
    f = ca.Function("relax", [x, c, p], [-1e6 * (x - c)])
    rep = ElementReplay(f, 1, 1, [0.0], rtol=1e-8, atol=[1e-10])
    A = np.zeros((1, 1, 2))
    A[0, 0, -1] = 3.0  # c = 3 throughout
    X = rep.run([0.0], A, [1.0])
    assert rep.stiff_elements == 1
    assert X[0, -1] == pytest.approx(3.0, abs=1e-6)

"""Propagator verification (issue 5): vacuum orbits, entries, 3-D cross-check, pitch kinematics,
thrust and hover. The cases live in envelope.checks (which also draws them); here they must pass."""

import math

import numpy as np
import pytest

import aerokit
from envelope import checks
from envelope.aero.analytic import ConstantCoefficients, NewtonianFlatPlate
from envelope.planet import EARTH
import envelope
from envelope import dynamics as dm
from envelope.simulate import Trajectory, propagate, simulate, simulate_entry


@pytest.fixture(scope="module")
def booster():
    return aerokit.load_vehicle("ariane-lfbb-thesis")


def _assert_case(case):
    failed = {k: case.metrics[k] for k, ok in case.passed().items() if not ok}
    assert not failed, f"{case.name}: {failed} (thresholds {case.thresholds})"


def test_vacuum_circular_orbit_conserves_energy_and_period():
    case = checks.circular_orbit()
    _assert_case(case)
    m = case.metrics
    assert m["point_mass_energy_drift"] < 1e-9 and m["point_mass_angular_momentum_drift"] < 1e-9
    assert m["point_mass_period_rel_error"] < 1e-6 and m["local_horizontal_period_rel_error"] < 1e-6
    assert m["point_mass_status"] == "one_revolution"


def test_vacuum_ellipse_reaches_closed_form_apogee():
    case = checks.ellipse()
    _assert_case(case)
    assert case.metrics["apogee_error_m"] < 10.0  # the thesis was 10 km off
    assert case.metrics["energy_drift"] < 1e-9 and case.metrics["angular_momentum_drift"] < 1e-9
    assert case.metrics["time_to_apogee_rel_error"] < 1e-9
    assert case.metrics["apogee_events"] == 1 and case.metrics["return_to_perigee_error_m"] < 1e-3


@pytest.mark.parametrize("gamma0_deg", [-1.0, -27.0])
@pytest.mark.parametrize("aero", [None, True], ids=["flat-plate", "vehicle-aero-model"])
def test_fig64_ballistic_drag_only_and_lifting_entries(gamma0_deg, aero):
    case = checks.entry_profiles(gamma0_deg, aero=aero)
    _assert_case(case)
    m = case.metrics
    assert m["ballistic_speeds_up"] and m["ballistic_steepens"]
    assert m["lifting_range_km"] > m["drag_only_range_km"]
    assert m["drag_only_final_speed"] < 2150.0 < case.trajectories["ballistic"].V[-1]
    for tr in case.trajectories.values():
        assert tr.status == "ground"


def test_drag_only_entry_approaches_local_terminal_speed():
    case = checks.terminal_speed(CD=20.0)
    _assert_case(case)
    assert abs(case.metrics["rel_error_vs_terminal"]) < 1e-2
    assert abs(case.metrics["rel_error_vs_quasi_steady"]) < 1e-4
    assert case.metrics["final_gamma_deg"] == pytest.approx(-90.0, abs=0.1)


def test_planar_model_equals_3d_model_over_a_full_entry():
    case = checks.planar_vs_3d()
    _assert_case(case)
    assert case.metrics["max_rel_diff"] < 1e-8
    assert case.metrics["latitude_max"] < 1e-12


def test_inertially_fixed_vehicle_sees_alpha_grow_at_orbital_rate():
    case = checks.pitch_kinematics()
    _assert_case(case)
    assert case.metrics["alpha_after_one_period_deg"] == pytest.approx(360.0, abs=1e-7)


def test_thrust_hand_calculation_and_powered_hover():
    case = checks.thrust_and_hover()
    _assert_case(case)
    m = case.metrics
    assert m["thrust_0km_error_N"] < 0.01 and m["thrust_80km_error_N"] < 0.1
    assert m["hover_max_altitude_error_m"] < 1e-6 and m["hover_mass_rel_error"] < 1e-9
    assert 1.0 < m["hover_thrust_to_weight_at_full_flow"]


def test_hypersms_case_with_the_vehicle_aero_model():
    """Thesis ch. 6.2 case with the aerokit table of ariane-lfbb-thesis (built once, ~10 s)."""
    case = checks.hypersms(aero=True, alpha_deg=0.0)
    _assert_case(case)
    tr = case.trajectories["entry"]
    assert case.metrics["energy_never_increases"]
    assert tr.V[0] == 700.0 and tr.h[-1] == pytest.approx(0.0, abs=1e-6)
    for arr in (tr.mach, tr.dynamic_pressure, tr.load_factor, tr.outputs["CD"]):
        assert np.all(np.isfinite(arr))
    assert np.all(tr.outputs["CD"] > 0)


def test_hypersms_case_reaches_the_ground_with_finite_outputs():
    case = checks.hypersms(aero=NewtonianFlatPlate(flap_groups=("flap",)), alpha_deg=20.0)
    _assert_case(case)
    tr = case.trajectories["entry"]
    assert tr.mach[0] == pytest.approx(700.0 / 340.3, rel=1e-9)  # thesis atmosphere: a = 340.3 m/s
    for arr in (tr.V, tr.gamma, tr.h, tr.mach, tr.dynamic_pressure, tr.load_factor, tr.downrange_km):
        assert np.all(np.isfinite(arr))


# --- interface ---------------------------------------------------------------------------------

def test_controls_by_name_in_degrees_and_as_functions(booster):
    plate = NewtonianFlatPlate(flap_groups=("flap",))
    common = dict(aero=plate, atmosphere="exponential", powered=False, rtol=1e-10)
    a = simulate(booster, 2000.0, -5.0, 80e3, 50.0, controls={"alpha_deg": 20.0}, **common)
    b = simulate(booster, 2000.0, -5.0, 80e3, 50.0, controls={"alpha": lambda t: math.radians(20.0)}, **common)
    c = simulate(booster, 2000.0, -5.0, 80e3, 50.0, controls=lambda t, s: [math.radians(20.0), 0.0], **common)
    for other in (b, c):
        assert other.V[-1] == pytest.approx(a.V[-1], rel=1e-12)
    assert a.status == "t_end" and a.tf == pytest.approx(50.0)
    assert np.all(a.controls["alpha"] == pytest.approx(math.radians(20.0)))
    with pytest.raises(ValueError, match="'beta'"):
        simulate(booster, 2000.0, -5.0, 80e3, 50.0, controls={"beta": 0.1}, **common)


def test_state_feedback_control_and_dense_output(booster):
    # hold gamma-dependent alpha: state access by name
    tr = simulate(booster, 2000.0, -5.0, 80e3, 30.0, aero=NewtonianFlatPlate(), atmosphere="exponential",
                  powered=False, controls={"alpha": lambda t, s: 0.3 - s["gamma"]})
    assert tr.controls["alpha"] == pytest.approx(0.3 - tr.gamma, abs=1e-12)
    mid = tr.at(15.0)
    assert tr.h[0] > mid[2] > tr.h[-1]


def test_minimum_speed_event_ends_a_decelerating_flight(booster):
    tr = simulate(booster, 300.0, 0.0, 40e3, 5000.0, aero=ConstantCoefficients(CD=50.0),
                  atmosphere="exponential", powered=False, v_min=250.0)
    assert tr.status == "min_speed" and tr.V[-1] == pytest.approx(250.0, abs=1e-6)


def test_propagate_from_a_model_state_is_the_entry_simulation(booster):
    """simulate_entry is propagate from Dynamics.entry_state: the same trajectory to the last bit, and
    envelope.simulate is the same function."""
    assert envelope.simulate is simulate is simulate_entry
    plate = NewtonianFlatPlate(flap_groups=("flap",))
    d = dm.local_horizontal(booster, aero=plate, atmosphere="exponential")
    x0 = d.entry_state(1500.0, math.radians(-20.0), 60e3, 0.01, m=2.2e5)
    controls = {"mdot": 0.0, "Theta": lambda t, s: math.atan2(s["w"], s["u"]) + 0.2}
    by_state = propagate(d, x0, 3000.0, controls, params=d.params(mass=2.2e5), v_min=1.0, rtol=1e-10)
    by_entry = simulate_entry(booster, 1500.0, -20.0, 60e3, 3000.0, controls, dynamics=d, theta0=0.01, m0=2.2e5,
                              rtol=1e-10)
    assert by_state.status == by_entry.status == "ground"
    assert np.array_equal(by_state.t, by_entry.t)
    for name in d.state_names:
        assert np.array_equal(by_state.states[name], by_entry.states[name]), name
    assert by_state.vehicle_name == booster.name
    # solve_ivp options pass through: output times and the method
    on_grid = propagate(d, x0, 50.0, controls, t_eval=np.linspace(0.0, 50.0, 11), method="RK45")
    assert on_grid.t == pytest.approx(np.linspace(0.0, 50.0, 11)) and on_grid.status == "t_end"


def test_propagate_refuses_a_state_that_does_not_fit_the_model(booster):
    d = dm.point_mass(booster, powered=False)
    with pytest.raises(ValueError, match="x0: 3 values"):
        propagate(d, [100.0, 0.0, 1000.0], 10.0)
    with pytest.raises(ValueError, match=r"x0\[V\]"):
        propagate(d, [0.0, 0.0, 1000.0, 0.0], 10.0)
    with pytest.raises(ValueError, match="finite"):
        propagate(d, [100.0, float("nan"), 1000.0, 0.0], 10.0)
    with pytest.raises(ValueError, match="t_end"):
        propagate(d, [100.0, 0.0, 1000.0, 0.0], 0.0)


def test_bad_inputs_raise_clear_errors(booster):
    with pytest.raises(ValueError, match="v0"):
        simulate(booster, 0.0, 0.0, 1000.0, 10.0, aero=False)
    with pytest.raises(ValueError, match="t_end"):
        simulate(booster, 100.0, 0.0, 1000.0, -1.0, aero=False)
    with pytest.raises(ValueError, match="gamma0_deg"):
        simulate(booster, 100.0, float("nan"), 1000.0, 10.0, aero=False)
    with pytest.raises(ValueError, match="aero"):
        simulate(booster, 100.0, 0.0, 1000.0, 10.0, aero="plate")


def test_trajectory_derived_outputs_and_plot(booster, tmp_path):
    tr = simulate(booster, 2150.0, -1.0, 80e3, 5000.0, aero=NewtonianFlatPlate(), atmosphere="exponential",
                  powered=False, controls={"alpha_deg": 20.0})
    assert isinstance(tr, Trajectory) and tr.status == "ground"
    assert tr.downrange_km[-1] == pytest.approx(tr.theta[-1] * EARTH.radius / 1e3)
    # thesis ch. 3.1: H = R T0 / (g0 M) = 8.3144 * 288.15 / (9.80665 * 0.02896) = 8435.9 m
    rho = 1.225 * np.exp(-tr.h / (8.3144 * 288.15 / (9.80665 * 0.02896)))
    assert tr.dynamic_pressure == pytest.approx(0.5 * rho * tr.V**2, rel=1e-12)
    assert tr.mach == pytest.approx(tr.V / 340.3, rel=1e-14)
    assert tr.m == pytest.approx(booster.mass.mass)
    path = tmp_path / "entry.png"
    tr.plot(path=path, label="lifting")
    assert path.stat().st_size > 10_000
    fine = tr.resample(300)
    assert fine.t.size == 300 and fine.t[-1] == tr.tf
    assert fine.h[-1] == pytest.approx(tr.h[-1], abs=1e-6)
    assert fine.dynamic_pressure[-1] == pytest.approx(tr.dynamic_pressure[-1], rel=1e-9)


def test_implicit_method_with_casadi_jacobian_agrees(booster):
    common = dict(aero=NewtonianFlatPlate(), atmosphere="us1976", powered=False, controls={"alpha_deg": 20.0})
    explicit = simulate(booster, 2150.0, -1.0, 80e3, 5000.0, rtol=1e-10, **common)
    implicit = simulate(booster, 2150.0, -1.0, 80e3, 5000.0, method="Radau", rtol=1e-8, **common)
    assert implicit.njev > 0
    assert implicit.tf == pytest.approx(explicit.tf, rel=1e-5)
    assert implicit.downrange_km[-1] == pytest.approx(explicit.downrange_km[-1], rel=1e-5)


@pytest.mark.parametrize("cm_alpha", [-0.5, 0.5])
def test_pitch_model_short_period_oscillates_only_when_statically_stable(cm_alpha):
    """Shuttle pitch model at 40 km, 1500 m/s, no pitch damping: Cm_alpha < 0 oscillates with
    omega^2 = -qbar S l Cm_alpha / I_yy (Etkin & Reid ch. 4, short period without damping terms);
    Cm_alpha > 0 diverges."""
    from envelope.aero.analytic import LinearCoefficients
    from envelope.atmosphere import get_atmosphere

    shuttle = aerokit.load_vehicle("shuttle")
    aero = LinearCoefficients(Cm_alpha=cm_alpha, flap_groups=("elevon_inboard", "elevon_outboard"))
    atm = get_atmosphere("us1976")
    h0, v0 = 40e3, 1500.0
    qbar = 0.5 * float(atm(h0).rho) * v0**2
    S, l, iyy = shuttle.reference.S_ref, shuttle.reference.l_ref, shuttle.mass.I_yy
    t_end = 12.0
    tr = simulate(shuttle, v0, 0.0, h0, t_end, aero=aero, atmosphere=atm, model="pitch",
                  alpha0_deg=2.0, q0=0.0, rtol=1e-10, t_eval=np.linspace(0, t_end, 2401))
    alpha = tr.alpha
    if cm_alpha > 0:
        assert np.max(np.abs(alpha)) > math.radians(20.0)  # tumbles away from alpha0 = 2 deg
        return
    omega = math.sqrt(-qbar * S * l * cm_alpha / iyy)
    # upward zero crossings of alpha about its mean: the oscillation period
    a = alpha - alpha.mean()
    ups = [tr.t[i] - a[i] * (tr.t[i + 1] - tr.t[i]) / (a[i + 1] - a[i]) for i in range(a.size - 1) if a[i] < 0 <= a[i + 1]]
    downs = [tr.t[i] - a[i] * (tr.t[i + 1] - tr.t[i]) / (a[i + 1] - a[i]) for i in range(a.size - 1) if a[i] > 0 >= a[i + 1]]
    crossings = sorted(ups + downs)
    period = 2.0 * np.mean(np.diff(crossings))
    assert period == pytest.approx(2 * math.pi / omega, rel=0.03)
    assert np.max(np.abs(alpha)) < math.radians(2.5)


def test_local_horizontal_model_flies_the_same_entry_as_the_polar_model(booster):
    """Same entry in (V, gamma) with alpha held and in (u, w) with Theta = alpha + atan2(w, u)."""
    common = dict(aero=NewtonianFlatPlate(flap_groups=("flap",)), atmosphere="us1976", rtol=1e-11)
    alpha = math.radians(15.0)
    polar = simulate(booster, 1500.0, -10.0, 80e3, 5000.0, controls={"alpha": alpha}, **common)
    lh = simulate(booster, 1500.0, -10.0, 80e3, 5000.0, model="local-horizontal",
                  controls={"Theta": lambda t, s: alpha + math.atan2(s["w"], s["u"])}, **common)
    assert lh.status == polar.status == "ground"
    assert lh.tf == pytest.approx(polar.tf, rel=1e-8)
    assert lh.downrange_km[-1] == pytest.approx(polar.downrange_km[-1], rel=1e-8)
    assert lh.V[-1] == pytest.approx(polar.V[-1], rel=1e-7)
    assert lh.outputs["alpha"] == pytest.approx(alpha, abs=1e-12)


def test_envelope_verify_writes_a_figure_and_a_passing_summary_per_case(tmp_path, monkeypatch):
    """``envelope verify`` (checks.run_all): every case drawn, summarised in JSON and Markdown, passed."""
    import json

    import matplotlib.figure

    from figure_checks import assert_readable

    save, drawn = matplotlib.figure.Figure.savefig, []

    def readable_save(fig, *args, **kwargs):  # every figure run_all saves is readable (units on each axis)
        assert_readable(fig)
        drawn.append(fig)
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", readable_save)
    cases = checks.run_all(tmp_path, aero=None, log=lambda *_: None)
    assert len(drawn) == len(cases)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == {c.name for c in cases} and len(cases) == 9
    report = (tmp_path / "summary.md").read_text()
    for c in cases:
        assert (tmp_path / f"{c.name}.png").stat().st_size > 10_000
        assert summary[c.name]["passed"] and all(summary[c.name]["passed"].values()), c.name
        assert f"## {c.name}" in report and f"![{c.name}]({c.name}.png)" in report

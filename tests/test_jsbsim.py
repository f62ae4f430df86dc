"""JSBSim export: the aircraft loads in JSBSim 1.3 and reproduces aerokit's forces; schedules flown in JSBSim."""

from __future__ import annotations

import itertools
import math
import os

import numpy as np
import pytest

import aerokit
from aerokit.jsbsim import FT, IN, LB, SLUG_FT2, JSBSimExportError, export_jsbsim, spherical_planet
from aerokit.jsbsim_flight import fly_schedule

from conftest import builtin_table
from solve_options import unlimited_shuttle

jsbsim = pytest.importorskip("jsbsim")  # the project's jsbsim extra (installed by make)

# node points: (Mach, alpha deg, altitude m) x every deflection node of the table
MACH_ALPHA_H = [(0.3, 8.0, 1000.0), (0.95, 0.0, 10e3), (2.0, 40.0, 25e3), (6.0, -10.0, 45e3), (8.0, 30.0, 60e3)]
TOLERANCE = 0.005  # issue 18: JSBSim's forces within 0.5 % of aerokit's coefficients x qbar x S (x c)


def load(root, name: str):
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    assert fdm.load_model(name)
    return fdm


def set_condition(fdm, mach: float, alpha_deg: float, h: float, flaps: dict[str, float]) -> None:
    fdm["ic/h-sl-ft"] = h / FT
    fdm["ic/mach"] = mach
    fdm["ic/alpha-deg"] = alpha_deg
    fdm["ic/beta-deg"] = 0.0
    fdm["ic/gamma-deg"] = 0.0
    for prop, value in flaps.items():
        fdm[prop] = value
    assert fdm.run_ic()


def jsbsim_aero(fdm) -> np.ndarray:
    """JSBSim's aerodynamic lift and drag (wind axes, lbf) and pitching moment about the cg (lbf ft)."""
    return np.array([fdm["forces/fwz-aero-lbs"], fdm["forces/fwx-aero-lbs"], fdm["moments/m-aero-lbsft"]])


def expected(fdm, vehicle, CL, CD, Cm) -> np.ndarray:
    q = fdm["aero/qbar-psf"]
    S, c = vehicle.reference.S_ref / FT**2, vehicle.reference.l_ref / FT
    return np.array([CL * q * S, CD * q * S, Cm * q * S * c])


def assert_close(got, want, fdm, vehicle):
    scale = 1e-6 * fdm["aero/qbar-psf"] * vehicle.reference.S_ref / FT**2  # for coefficients near 0
    assert np.all(np.abs(got - want) <= TOLERANCE * np.abs(want) + scale * np.array([1, 1, 40])), (got, want)


@pytest.fixture(scope="module", params=["shuttle", "ariane-lfbb"])
def exported(request, tmp_path_factory):
    vehicle, table = aerokit.load_vehicle(request.param), builtin_table(request.param)
    root = tmp_path_factory.mktemp(f"jsbsim-{request.param}")
    path = export_jsbsim(vehicle, table, root)
    return vehicle, table, root, path


def test_export_writes_one_file_where_jsbsim_looks(exported):
    vehicle, _, root, path = exported
    assert path == root / "aircraft" / vehicle.name / f"{vehicle.name}.xml"
    assert sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()) == [
        f"aircraft/{vehicle.name}/{vehicle.name}.xml"]


def test_metrics_and_mass_in_jsbsims_units(exported):
    vehicle, _, root, _ = exported
    fdm = load(root, vehicle.name)
    set_condition(fdm, 0.5, 0.0, 1000.0, {})
    assert fdm["metrics/Sw-sqft"] == pytest.approx(vehicle.reference.S_ref / FT**2, rel=1e-9)
    assert fdm["metrics/cbarw-ft"] == pytest.approx(vehicle.reference.l_ref / FT, rel=1e-9)
    assert fdm["inertia/weight-lbs"] == pytest.approx(vehicle.mass.mass / LB, rel=1e-6)
    assert fdm["inertia/cg-x-in"] == pytest.approx(vehicle.mass.x_cg / IN, rel=1e-9)
    assert fdm["inertia/iyy-slugs_ft2"] == pytest.approx(vehicle.mass.I_yy / SLUG_FT2, rel=1e-9)


def test_forces_and_moment_match_the_table_at_its_nodes(exported):
    vehicle, table, root, _ = exported
    fdm = load(root, vehicle.name)
    for (mach, alpha, h), j in itertools.product(MACH_ALPHA_H, range(table.delta_deg.size)):
        i, k = list(table.mach).index(mach), list(table.alpha_deg).index(alpha)
        set_condition(fdm, mach, alpha, h, {"fcs/elevator-pos-deg": table.delta_deg[j]})
        assert fdm["velocities/mach"] == pytest.approx(mach, rel=1e-9)
        want = expected(fdm, vehicle, table.CL[i, k, j], table.CD[i, k, j], table.Cm[i, k, j])
        assert_close(jsbsim_aero(fdm), want, fdm, vehicle)


def test_between_nodes_jsbsim_interpolates_linearly(exported):
    # the documented difference from aerokit's cubic splines: halfway between two alpha nodes JSBSim
    # returns the mean of the node values
    vehicle, table, root, _ = exported
    fdm = load(root, vehicle.name)
    i, k, j = list(table.mach).index(2.0), list(table.alpha_deg).index(10.0), list(table.delta_deg).index(0.0)
    set_condition(fdm, 2.0, 10.5, 20e3, {"fcs/elevator-pos-deg": 0.0})
    mean = [0.5 * (getattr(table, c)[i, k, j] + getattr(table, c)[i, k + 1, j]) for c in ("CL", "CD", "Cm")]
    assert_close(jsbsim_aero(fdm), expected(fdm, vehicle, *mean), fdm, vehicle)


def test_separate_flap_inputs_superpose_the_group_increments(tmp_path):
    vehicle, table = aerokit.load_vehicle("shuttle"), builtin_table("shuttle")
    export_jsbsim(vehicle, table, tmp_path, flaps="separate")
    fdm = load(tmp_path, vehicle.name)
    i, k = list(table.mach).index(0.95), list(table.alpha_deg).index(12.0)
    ja, jb, j0 = list(table.delta_deg).index(-20.0), list(table.delta_deg).index(15.0), list(table.delta_deg).index(0.0)
    set_condition(fdm, 0.95, 12.0, 8e3, {"fcs/elevon_inboard-pos-deg": -20.0, "fcs/elevon_outboard-pos-deg": 15.0})
    inc = table.increments
    coeffs = [getattr(table, c)[i, k, j0] + inc["elevon_inboard"][c][i, k, ja] + inc["elevon_outboard"][c][i, k, jb]
              for c in ("CL", "CD", "Cm")]
    assert_close(jsbsim_aero(fdm), expected(fdm, vehicle, *coeffs), fdm, vehicle)


def test_bad_export_arguments_are_refused_in_one_line(tmp_path):
    vehicle, table = aerokit.load_vehicle("shuttle"), builtin_table("shuttle")
    with pytest.raises(JSBSimExportError, match="name = 'a b'"):
        export_jsbsim(vehicle, table, tmp_path, name="a b")
    with pytest.raises(JSBSimExportError, match="flaps = 'split'"):
        export_jsbsim(vehicle, table, tmp_path, flaps="split")
    with pytest.raises(JSBSimExportError, match="not for 'shuttle'"):
        export_jsbsim(vehicle, builtin_table("ariane-lfbb"), tmp_path)
    assert not any(tmp_path.iterdir())  # nothing half-written


# ------------------------------------------------------------------------------------------ flown

def envelope_model(table):
    from envelope.aero import AeroModel  # tests only: aerokit never imports envelope

    return AeroModel.from_table(table)


@pytest.fixture(scope="module")
def full_circle_shuttle():
    vehicle = aerokit.load_vehicle("shuttle")
    return vehicle, aerokit.build_table(vehicle, alpha_deg=np.linspace(-180.0, 180.0, 181))


def test_constant_alpha_glide_lands_where_envelope_simulate_lands(full_circle_shuttle, tmp_path):
    # the same table, the same non-rotating spherical Earth (envelope.planet.EARTH) and US 1976 air:
    # JSBSim's 6-DOF flight with the attitude held at 8 deg and envelope's point mass agree; what remains
    # is JSBSim's linear table interpolation in Mach (aerokit: cubic) and the attitude hold's lag
    import envelope
    from envelope.planet import EARTH

    vehicle, table = full_circle_shuttle
    flight = fly_schedule(vehicle, table, tmp_path, [0.0, 900.0], [8.0, 8.0], h0=10e3, v0=200.0, t_end=900.0,
                          planet=spherical_planet(EARTH.radius, EARTH.mu))
    ours = envelope.simulate(vehicle, 200.0, 0.0, 10e3, 900.0, controls={"alpha_deg": 8.0},
                             aero=envelope_model(table))
    assert flight.status == "ground" and ours.status == "ground"
    assert flight.landing_downrange_m == pytest.approx(ours.downrange_km[-1] * 1e3, rel=2e-3)
    assert flight.landing_time == pytest.approx(ours.tf, rel=2e-3)
    held = slice(np.searchsorted(flight.t, 5.0), -2)  # after the initial transient, before touchdown
    assert np.max(np.abs(flight.alpha_deg[held] - 8.0)) < 0.01


def test_planet_option_gives_jsbsim_the_sphere_and_its_gravity(full_circle_shuttle, tmp_path):
    # JSBSim's default Earth is the rotating WGS84 ellipsoid with J2 gravity; planet= replaces it by a
    # non-rotating sphere with central gravity (envelope's model).  On this 70 km glide the two Earths
    # land 0.4 % apart (docs/jsbsim.md): the default is usable, the sphere is the like-for-like comparison
    from envelope.planet import EARTH

    vehicle, table = full_circle_shuttle
    export_jsbsim(vehicle, table, tmp_path, planet=spherical_planet(EARTH.radius, EARTH.mu))
    fdm = load(tmp_path, vehicle.name)
    fdm["simulation/gravity-model"] = 0
    set_condition(fdm, 0.6, 5.0, 10e3, {})
    assert fdm["inertial/sea-level-radius_ft"] * FT == pytest.approx(EARTH.radius, rel=1e-12)
    assert fdm["accelerations/gravity-ft_sec2"] * FT == pytest.approx(EARTH.gravity(10e3), rel=1e-9)
    kw = dict(h0=10e3, v0=200.0, t_end=900.0)
    sphere = fly_schedule(vehicle, table, tmp_path / "s", [0.0, 900.0], 8.0,
                          planet=spherical_planet(EARTH.radius, EARTH.mu), **kw)
    wgs84 = fly_schedule(vehicle, table, tmp_path / "w", [0.0, 900.0], 8.0, **kw)
    assert wgs84.status == sphere.status == "ground"
    assert wgs84.landing_downrange_m == pytest.approx(sphere.landing_downrange_m, rel=0.01)


@pytest.mark.slow
def test_optimal_glider_schedule_flown_in_jsbsim_lands_near_the_optimum(full_circle_shuttle, tmp_path):
    # issue 18: one optimal trajectory's attitude (and elevon) schedule flown open loop in JSBSim.
    # Measured: 0.6 % short of the optimum with the optimiser's own table (JSBSim interpolates it
    # linearly); 0.26 % with a table 2x finer in Mach and 5x in deflection (docs/jsbsim.md)
    import envelope

    vehicle, table = full_circle_shuttle
    # the schedule of the untrimmed point-mass formulation: from this entry the Orbiter cannot pull out
    # within its limits (tests/solve_options.py), so it flies with them off, as it was measured
    sol = envelope.solve_downrange(unlimited_shuttle(), 1000.0, -30.0, 80e3, "max")
    assert sol.converged
    a = sol.arrays
    flaps = {g: np.degrees(a[f"delta_{g}"]) for g in table.flap_groups}
    flight = fly_schedule(vehicle, table, tmp_path, a["t"], np.degrees(a["alpha"]), flaps, h0=80e3, v0=1000.0,
                          gamma0_deg=-30.0, t_end=1.5 * sol.tf, planet=spherical_planet(sol.planet_radius,
                                                                                          sol.settings["planet_mu"]))
    assert flight.status == "ground"
    assert flight.landing_downrange_m == pytest.approx(sol.downrange_km * 1e3, rel=0.015)
    assert flight.landing_time == pytest.approx(sol.tf, rel=0.015)


def test_cli_export_writes_a_loadable_aircraft(capsys, tmp_path):
    from aerokit.cli import main

    assert main(["export", "ariane-lfbb", "--format", "jsbsim", "-o", str(tmp_path)]) == 0
    assert "fcs/elevator-pos-deg" in capsys.readouterr().err  # diagnostics go to stderr (aerokit.cli)
    fdm = load(tmp_path, "ariane-lfbb")
    set_condition(fdm, 0.8, 6.0, 3e3, {"fcs/elevator-pos-deg": 10.0})
    table = builtin_table("ariane-lfbb")
    i, k, j = list(table.mach).index(0.8), list(table.alpha_deg).index(6.0), list(table.delta_deg).index(10.0)
    vehicle = aerokit.load_vehicle("ariane-lfbb")
    assert_close(jsbsim_aero(fdm), expected(fdm, vehicle, table.CL[i, k, j], table.CD[i, k, j], table.Cm[i, k, j]),
                 fdm, vehicle)

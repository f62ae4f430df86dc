"""The downrange optimal-control problems (thesis ch. 7.3), built once per (vehicle, settings).

Conventions (errata item 1): gamma positive UP, entry angles negative, a vertical descent is
gamma = -90 deg.  The thesis states its bounds with gamma positive DOWN (7.3.3: -90.1 < gamma <
90.1 deg, final gamma = 90 deg); converted, the interval is symmetric and stays -90.1..90.1 deg, and
the vertical touchdown is gamma = -90 deg, i.e. (u, w) = (0, -V_land) in local-horizontal components.

Problems
--------
Vertical-landing booster (``vehicle.engine`` present), model ``local-horizontal``
(shared/design/ocp-notes.md: 24/24 converged against polar states failing):

    states    u in [0, speed_max] (forward motion, thesis 7.3.3), w in [-speed_max, speed_max],
              h in [0, inf) with the path constraint h <= h_max = h0 + altitude_margin (no skip;
              thesis: h < 90 km for h0 = 80 km), theta, m in [m_structural, m_full]
    actuators mdot in [mdot_min, mdot_max] and the pitch attitude Theta in [-pi/2, 3 pi/2] (one full
              turn; alpha = Theta - atan2(w, u)) are STATES driven by their rates (the NLP controls
              mdot_rate, |.| <= mdot_max / THROTTLE_TIME_S, and Theta_rate, |.| <= ATTITUDE_RATE_MAX):
              measured, with mdot and Theta as collocation controls the landing burn is bang-bang,
              the degree-2 control polynomials overshoot their bounds by up to 150 kg/s between
              collocation points and an open-loop replay misses the pad by ~1 km (downrange error
              480 %); as states they are continuous polynomials that a replay reproduces.  A
              physical engine and airframe are rate-limited anyway.  A tiny rate penalty
              RATE_PENALTY * int((rate / rate_max)^2) dt regularises the singular arcs (at most
              2e-8 tf rad of objective, 38 m at tf = 300 s, and far less at the optimum).  The flap
              deflection(s) within vehicle.flaps are rate states too (flap controls chattered
              between their bounds from one collocation point to the next): |rate| <= 20 deg/s.
    path      u^2 + w^2 >= speed_min^2 (the flow angle atan2(w, u) needs V > 0), h <= h_max
    entry     (u, w, h, theta, m)(0) = parameters; full landing propellant: m0 = vehicle.mass.mass
    touchdown h = 0, u = 0, w = -landing.speed (V = 5 m/s, gamma = -90 deg)
    tf        free in t_final_bounds

Glider (no engine), model ``point-mass`` (default) or ``pitch``:

    point-mass: states V in [speed_min, speed_max], gamma in +-gamma_bound, h, theta; actuator states
                alpha in [-pi, pi] and the flap groups (untrimmed: the flaps change CL, CD only, as
                the thesis's Ariane model), driven by their rates (controls, as for the booster).
    pitch:      states V, gamma, h, theta, q in +-pitch_rate_max, alpha in [-pi, pi]; actuator
                states the flap groups, controls their rates; dq/dt = qbar S l Cm / I_yy (thesis 7.3.1, errata items 4, 5, 12).
                Time and the pitch states are scaled separately (q by 0.05 rad/s, alpha by 0.3 rad,
                time by t_final_scale): ocp-notes, thesis 8.1.2.
    touchdown   h = 0, V = landing.speed (200 m/s); gamma(tf) = landing.flight_path_angle_deg if the
                vehicle gives one, else within ``glider_final_gamma_deg`` (-20..0 deg: the thesis
                fixes only V and h, and its minimum-downrange "landing" is then a vertical dive into
                the ground at 200 m/s, which Bellman's check exposed).

Objective (both): minimise sign * (theta(tf) - theta(0)), sign = +1 for "min", -1 for "max"
(thesis 7.3.1: J = +-X4).  The entry state, the objective sign and h_max are NLP parameters: a sweep
and the Bellman re-solve reuse the NLP without rebuilding it (ocp-notes: graph building dominated
small cases).
"""

from __future__ import annotations

import hashlib
import json
import math
import threading
import time

import casadi as ca
import numpy as np

from envelope import dynamics as dm
from envelope.collocation import collocation_error, refine_mesh
from envelope.collocation import (OCP, Constraint, ControlSpec, Objective, OCPResult, ParameterSpec, StateSpec,
                                  Transcription)
from aerokit import resolve_vehicle
from envelope.downrange import path_limits
from envelope.downrange.settings import SolverSettings
from envelope.planet import Planet

#: Objective scale [rad]: 0.01 rad = 64 km of downrange on the thesis Earth.
OBJECTIVE_SCALE_RAD = 0.01
#: Pitch-state scales (ocp-notes: scale the fast pitch mode separately from the slow trajectory).
PITCH_RATE_SCALE = 0.05
ALPHA_SCALE = 0.3

#: Actuator rate limits (ours): throttle full range in 2 s, attitude (Theta, or alpha of the point-mass
#: glider) 20 deg/s, flaps 20 deg/s (the Orbiter's elevons: about 20 deg/s).
THROTTLE_TIME_S = 2.0
ATTITUDE_RATE_MAX = math.radians(20.0)
FLAP_RATE_MAX = math.radians(20.0)
#: Weight of the rate penalty in the objective [rad of downrange per second at full rate]: with every
#: rate at its limit for the whole flight it would move the objective by 2e-8 tf rad (38 m at tf = 300 s);
#: at the optimum the rates are mostly far below their limits.
RATE_PENALTY = 1e-8

#: States whose bounds are also imposed inside the elements (``SolverSettings.interior_points``): the
#: physical limits the path check judges (forward motion u >= 0, the ground, structural mass; speed,
#: flight-path angle); the altitude cap and the booster's speed floor are path constraints and are
#: imposed there too.
INTERIOR_STATES = {"local-horizontal": ("u", "h", "m"), "point-mass": ("V", "gamma", "h"),
                   "pitch": ("V", "gamma", "h")}

def clustered_mesh(n_elements: int, clustering: float, ends: str = "touchdown") -> np.ndarray:
    """Element boundaries in [0, 1], xi uniform, c = clustering (c = 0: uniform):

    * ``ends="touchdown"``: s = (1 - c) xi + c (1 - (1 - xi)^2); the last element is
      (1 - c) / N + c / N^2 wide and the first (1 + c) / N - c / N^2 (the booster's landing burn);
    * ``ends="both"``: s = (1 - c) xi + c (1 - cos(pi xi)) / 2; both end elements are about
      (1 - c) / N wide, the middle ones (1 - c + c pi / 2) / N (the glider: the entry transient,
      fast at low entry speed where the path turns at g / V, and the pull-out before touchdown)."""
    xi = np.linspace(0.0, 1.0, n_elements + 1)
    if ends == "touchdown":
        s = (1.0 - clustering) * xi + clustering * (1.0 - (1.0 - xi) ** 2)
    elif ends == "both":
        s = (1.0 - clustering) * xi + clustering * 0.5 * (1.0 - np.cos(np.pi * xi))
    else:
        raise ValueError(f"mesh ends = {ends!r}: allowed 'touchdown', 'both'")
    s[0], s[-1] = 0.0, 1.0
    return s


def aero_key(aero) -> str:
    h = getattr(aero, "table_hash", None)
    if h:
        return str(h)
    return f"{type(aero).__name__}:{json.dumps(getattr(aero, '__dict__', {}), default=str, sort_keys=True)}"


class DownrangeProblem:
    """One built downrange NLP (see module docstring) and what is needed to use and check it.

    ``settings``: a ``SolverSettings`` (or its dict, validated again for ``vehicle``).  Every dynamics
    control (``actuator_names``: throttle, attitude, flaps) is an OCP state driven by its rate, the
    OCP's control ``<name>_rate``; ``state_names`` = the dynamics' states then the actuators."""

    def __init__(self, vehicle, settings, aero):
        t0 = time.perf_counter()
        if not isinstance(settings, SolverSettings):
            settings = SolverSettings.for_vehicle(vehicle, **settings)
        self.vehicle, self.settings, self.aero = vehicle, settings, aero
        self.model = settings.model
        self.powered = vehicle.engine is not None
        self.planet = Planet(radius=float(settings.planet_radius), mu=float(settings.planet_mu))
        build = {"local-horizontal": dm.local_horizontal, "pitch": dm.pitch_point_mass, "point-mass": dm.point_mass}
        self.dynamics = build[self.model](vehicle, powered=self.model == "local-horizontal", aero=aero,
                                          atmosphere=settings.atmosphere, planet=self.planet,
                                          thrust_pressure=settings.thrust_pressure)
        self.phys_state_names = self.dynamics.state_names
        self.actuator_names = tuple(self.dynamics.control_names)
        self.state_names = tuple(settings.state_names)  # physical, actuators, theta_f (settings.state_control_names)
        self.control_names = tuple(settings.control_names)  # the actuators' rates, the gimbal where there is one
        self.n_phys = len(self.phys_state_names)
        if self.state_names[:len(self.phys_state_names) + len(self.actuator_names)] != \
                self.phys_state_names + self.actuator_names:
            raise ValueError(f"aero model flap groups {getattr(aero, 'flap_groups', ())} do not match the vehicle's "
                             f"flaps {settings.control_names}")
        self.p_model = self.dynamics.params()
        rho_ground = float(np.asarray(self.dynamics.atmosphere(0.0).rho).reshape(-1)[0])
        self.limits = path_limits.limit_values(vehicle, rho_ground)
        self.ocp = self._ocp()
        self._ipopt = {"tol": settings.ipopt_tol, "acceptable_tol": settings.ipopt_acceptable_tol,
                       "max_iter": settings.max_iter}
        mesh = clustered_mesh(settings.n_elements, settings.mesh_clustering, settings.mesh_cluster_ends)
        self.transcription = self.make_transcription(mesh)
        self.build_seconds = time.perf_counter() - t0
        self.n_solves = 0

    # ---- statement --------------------------------------------------------------------------------
    def _ocp(self) -> OCP:
        s, v = self.settings, self.vehicle
        pm = ca.DM(self.p_model)
        f_phys = self.dynamics.rhs  # SX arithmetic around the table look-ups (envelope.symbolic.lookups)
        n, n_act = self.n_phys, len(self.actuator_names)

        def f(x, u, p):  # the dynamics driven by the actuator states, the actuators by their rates, theta_f constant
            return ca.vertcat(f_phys(x[:n], ca.vertcat(*[x[n + k] for k in range(n_act)]), p), u[:n_act], 0.0)
        flap_specs = [(StateSpec(f"delta_{fl.name}", math.radians(fl.deflection_min_deg),
                                 math.radians(fl.deflection_max_deg)), FLAP_RATE_MAX) for fl in (v.flaps or ())]
        vmax, vmin = float(s.speed_max), float(s.speed_min)
        h_top = 200e3  # hard state bound above every h_max; the real cap is the h_max path constraint
        theta_spec = StateSpec("theta", -math.pi, math.pi, scale=0.05)
        if self.model == "local-horizontal":
            e = v.engine
            m_s, m_full = float(v.mass.structural_mass), float(v.mass.mass)
            states = [StateSpec("u", 0.0, vmax, scale=1000.0), StateSpec("w", -vmax, vmax, scale=1000.0),
                      StateSpec("h", 0.0, h_top, scale=1e4), theta_spec,
                      StateSpec("m", m_s, m_full, scale=max(m_full - m_s, 1.0), shift=m_s)]
            actuators = [(StateSpec("mdot", float(e.mdot_min), float(e.mdot_max)), float(e.mdot_max) / THROTTLE_TIME_S),
                         (StateSpec("Theta", -0.5 * math.pi, 1.5 * math.pi), ATTITUDE_RATE_MAX)]
            entry = ["u0", "w0", "h0", "theta0", "m0"]
            final = {"h": 0.0, "u": 0.0, "w": -float(v.landing.speed)}

            def speed_sq(x, u, p):
                return x[0] * x[0] + x[1] * x[1]

            path_speed = Constraint("speed_min", speed_sq, lower=vmin * vmin, scale=1.0)
        else:
            gb = math.radians(float(s.gamma_bound_deg))
            states = [StateSpec("V", vmin, vmax, scale=1000.0), StateSpec("gamma", -gb, gb, scale=1.0),
                      StateSpec("h", 0.0, h_top, scale=1e4), theta_spec]
            if self.model == "pitch":
                qm = float(s.pitch_rate_max)
                states += [StateSpec("q", -qm, qm, scale=PITCH_RATE_SCALE),
                           StateSpec("alpha", -math.pi, math.pi, scale=ALPHA_SCALE)]
                actuators = []
                entry = ["V0", "gamma0", "h0", "theta0", "q0", "alpha0"]
            else:
                actuators = [(StateSpec("alpha", -math.pi, math.pi, scale=ALPHA_SCALE), ATTITUDE_RATE_MAX)]
                entry = ["V0", "gamma0", "h0", "theta0"]
            final = {"h": 0.0, "V": float(v.landing.speed)}
            gl = v.landing.flight_path_angle_deg
            final["gamma"] = (math.radians(gl) if gl is not None else
                              tuple(math.radians(float(a)) for a in s.glider_final_gamma_deg))
            path_speed = None
        actuators = actuators + flap_specs
        assert tuple(a.name for a, _ in actuators) == self.actuator_names
        states = states + [a for a, _ in actuators] + [StateSpec("theta_f", -math.pi, math.pi, scale=0.05)]
        self.rate_max = [r for _, r in actuators]
        controls = [ControlSpec(f"{a.name}_rate", -r, r) for a, r in actuators]
        if "gimbal" in self.control_names:
            gm = math.radians(float(v.engine.gimbal_max_deg))
            controls.append(ControlSpec("gimbal", -gm, gm))
        params = ([ParameterSpec(n, 0.0) for n in entry] + [ParameterSpec("sign", 1.0), ParameterSpec("h_max", 90e3)]
                  + [ParameterSpec(n, float(self.limits.values[n])) for n in path_limits.PARAMETERS])
        i_sign, i_hmax = len(entry), len(entry) + 1
        ih, ith = 2, 3
        limit_path, boundary = self._limit_rows(pm, len(entry) + 2, len(states) - 1)
        path = [Constraint("altitude_cap", lambda x, u, p: x[ih] - p[i_hmax], upper=0.0, scale=1e4), limit_path]
        if path_speed is not None:
            path.append(path_speed)
        self.entry_names = tuple(entry)
        self.parameter_names = tuple(p.name for p in params)
        scales = [r for r in self.rate_max] + [c.upper for c in controls[n_act:]]

        def lagrange(x, u, p):  # the rate penalty (module docstring), the gimbal's too
            return RATE_PENALTY * sum((u[k] / scales[k]) ** 2 for k in range(len(scales)))
        return OCP(
            dynamics=lambda x, u, p: f(x, u, pm),
            states=states, controls=controls, t_final=tuple(s.t_final_bounds), parameters=params,
            path=path, initial={name: pn for name, pn in zip([st.name for st in states], entry)}, final=final,
            boundary=boundary,
            objective=Objective(mayer=lambda x0, xf, tf, p: p[i_sign] * (xf[ith] - x0[ith]),
                                lagrange=lagrange if scales else None, sense="min", scale=OBJECTIVE_SCALE_RAD),
            t_final_scale=float(s.t_final_scale),
        )

    def _limit_rows(self, pm, first: int, i_tf: int):
        """(the "limits" path constraint, the boundary rows): ``path_limits.Rows`` with the limit parameters
        from index ``first``; theta_f (state ``i_tf``) is the touchdown downrange angle of the glide slope."""
        rows = path_limits.Rows(self, first=first)
        ith = self.state_names.index("theta")
        path = rows.path(pm, float(self.planet.radius), self._trim_row() if self.settings.trim == "moment" else None)
        boundary = [Constraint("theta_f", lambda x0, xf, tf, p: xf[i_tf] - xf[ith], lower=0.0, upper=0.0, scale=0.05)]
        boundary += rows.boundary(self.powered, "gamma" in self.phys_state_names,
                                  max(float(self.vehicle.mass.propellant_mass), 1.0))
        return path, boundary

    def _trim_row(self):
        """The pitch-trim row (x, u, outputs) -> (qbar S l Cm + T l_g sin(gimbal)) / ((qbar + TRIM_QBAR_FLOOR) S l):
        the moment about the centre of gravity as a coefficient (``path_limits``: a band, not an equality)."""
        v = self.vehicle
        S, l_ref = float(v.reference.S_ref), float(v.reference.l_ref)
        floor = path_limits.TRIM_QBAR_FLOOR
        if "gimbal" not in self.control_names:
            return lambda x, u, y: y["dynamic_pressure"] * y["Cm"] / (y["dynamic_pressure"] + floor)
        lever = float(v.engine.gimbal_station) - float(v.mass.x_cg)
        k = self.control_names.index("gimbal")
        return lambda x, u, y: ((y["dynamic_pressure"] * S * l_ref * y["Cm"] + y["thrust"] * lever * ca.sin(u[k]))
                                / ((y["dynamic_pressure"] + floor) * S * l_ref))

    def make_transcription(self, mesh) -> Transcription:
        """The transcription of this problem on ``mesh`` (every solve, refinement and Bellman re-solve
        uses the same degree, IPOPT options and interior check points)."""
        names = INTERIOR_STATES[self.model]
        rates = tuple(f"{a}_rate" for a in self.actuator_names)
        return Transcription(self.ocp, mesh=np.asarray(mesh, dtype=float), degree=self.settings.degree,
                             ipopt_options=self._ipopt, interior_points=int(self.settings.interior_points),
                             interior_states=names, hull_controls=rates)

    # ---- parameters ---------------------------------------------------------------------------------
    def entry_state(self, v0, gamma0, h0, theta0=0.0, m0=None, q0=0.0, alpha0=0.0) -> np.ndarray:
        """Initial state vector (the dynamics' states) from the polar entry (gamma0 in rad, positive
        up; ``Dynamics.entry_state``; the mass defaults to the full vehicle mass).  The booster's
        forward speed u is kept on its bound u >= 0 (cos(-pi/2) rounds to +6e-17, never below)."""
        x = self.dynamics.entry_state(v0, gamma0, h0, theta0, m0, q0, alpha0)
        if "u" in self.phys_state_names:
            iu = self.phys_state_names.index("u")
            x[iu] = max(float(x[iu]), 0.0)
        return x

    def parameters(self, x0, objective: str, h_max: float) -> np.ndarray:
        """The NLP parameter vector: entry state, objective sign, altitude cap, the vehicle's limits."""
        sign = 1.0 if objective == "min" else -1.0
        return np.concatenate([np.asarray(x0, dtype=float), [sign, float(h_max)], self.limits.vector()])

    def solve(self, params, guess, transcription=None, warm_duals=None, warm_start="tight", expect_infeasible=False):
        self.n_solves += 1
        return (transcription or self.transcription).solve(params, guess, warm_duals=warm_duals,
                                                            warm_start=warm_start, expect_infeasible=expect_infeasible)

    def refine(self, params, res, transcription=None):
        """Refine the mesh where the collocation residual exceeds ``refine_tol`` and re-solve,
        warm-started, up to ``refine_rounds`` times; ``transcription`` the one that produced ``res``
        (default the base mesh's).  Returns (result, transcription, history); the refined
        transcriptions are built per solve (the mesh is NLP structure; ~0.5 s each) and the base NLP
        stays cached."""
        s = self.settings
        tr, history = transcription or self.transcription, []
        mode = None
        for _ in range(int(s.refine_rounds)):
            err = collocation_error(tr, res)
            history.append({"n_elements": int(tr.n_elements), "max_error": float(err.max())})
            if err.max() <= s.refine_tol:
                break
            mesh = refine_mesh(tr.mesh, err, float(s.refine_tol), tr.degree)
            if mesh.size - 1 > int(s.max_elements):
                history[-1]["stopped"] = f"refined mesh would have {mesh.size - 1} > max_elements elements"
                break
            if mode is None:  # decided once per case, by how far the first mesh's answer is off
                mode = "relaxed" if err.max() > float(s.refine_relaxed_error) else "tight"
            tr2 = self.make_transcription(mesh)
            r2 = self.solve(params, res, tr2, warm_duals=True, warm_start=mode)
            if not r2.success:  # the transferred multipliers misled IPOPT: primal start only
                first = r2
                r2 = self.solve(params, res, tr2)
                r2.iterations += first.iterations  # both solves are work done for this case
                r2.solve_seconds += first.solve_seconds
            history[-1].update({"refined_to": int(tr2.n_elements), "status": r2.status, "warm_start": mode,
                                "iterations": int(r2.iterations), "solve_seconds": float(r2.solve_seconds),
                                "build_seconds": float(tr2.build_seconds)})
            if not r2.success:
                break
            tr, res = tr2, r2
        else:
            err = collocation_error(tr, res)
            history.append({"n_elements": int(tr.n_elements), "max_error": float(err.max())})
        return res, tr, history

    def ocp_guess(self, t, X_phys, U_dyn):
        """(states, controls) dicts in OCP names from physical states and dynamics controls on grid t:
        the actuators become states, their rates (clipped to the limits) the controls."""
        states = dict(zip(self.phys_state_names, X_phys))
        states["theta_f"] = np.full(len(t), float(np.asarray(X_phys[self.phys_state_names.index("theta")])[-1]))
        controls = {}
        for k, (c, values) in enumerate(zip(self.actuator_names, U_dyn)):
            states[c] = values
            rate = np.gradient(values, t) if len(t) > 1 else np.zeros(1)
            controls[f"{c}_rate"] = np.clip(np.nan_to_num(rate), -self.rate_max[k], self.rate_max[k])
        return states, controls

    def dynamics_controls(self, res, t):
        """The dynamics' control vector(s) at times t (array) from an OCPResult of this problem: the
        actuator states on their state polynomials, saturated at their bounds (the NLP imposes the
        bounds at the nodes only)."""
        X = res.states_at(np.atleast_1d(np.asarray(t, dtype=float)))
        b = self.bounds()
        return np.vstack([np.clip(X[self.state_names.index(c)], *b[c]) for c in self.actuator_names])

    def row_name(self, name: str) -> str:
        """A constraint row's name with the limit rows named by their limit ("limits[1]" ->
        "dynamic_pressure", see ``path_limits.PATH_ROWS``)."""
        if name.startswith("limits[") and name.endswith("]"):
            k = int(name[7:-1])
            return (path_limits.PATH_ROWS + ("trim",))[k]
        base = name.split("[")[0]  # the two-sided touchdown rows, "touchdown_gamma[1]" -> "touchdown_gamma"
        return base if base in path_limits.BOUNDARY_ROWS else name

    def bounds(self) -> dict:
        """{name: (lower, upper)} of states and controls (for path checks)."""
        out = {s.name: (s.lower, s.upper) for s in self.ocp.states}
        out.update({c.name: (c.lower, c.upper) for c in self.ocp.controls})
        return out

    def result_from_arrays(self, arrays: dict, parameters, mesh=None) -> OCPResult:
        """Rebuild an ``OCPResult`` (states at the nodes, controls at the collocation points) from the
        node arrays of a ``Solution`` of this problem (controls stored at every node; node 0 is
        dropped) and its mesh (``Solution.verification["mesh"]``; default the problem's base mesh)."""
        tr = self.transcription
        mesh = tr.mesh.copy() if mesh is None else np.asarray(mesh, dtype=float)
        t = np.asarray(arrays["t"], dtype=float)
        M = (mesh.size - 1) * tr.degree + 1
        if t.size != M:
            raise ValueError(f"arrays have {t.size} nodes; the mesh of {mesh.size - 1} elements has {M}")
        x = np.vstack([np.asarray(arrays[n], dtype=float) for n in self.state_names])
        u = np.vstack([np.asarray(arrays[n], dtype=float)[1:] for n in self.control_names])
        return OCPResult(success=True, status="from arrays", iterations=0, objective=0.0, t_final=float(t[-1]), t=t,
                         x=x, t_controls=t[1:], u=u, path={}, parameters=np.asarray(parameters, dtype=float),
                         state_names=self.state_names, control_names=self.control_names,
                         parameter_names=self.parameter_names, build_seconds=0.0, solve_seconds=0.0, active_bounds=[],
                         mesh=mesh, degree=tr.degree, z=np.zeros(0), lam_x=np.zeros(0), lam_g=np.zeros(0))


#: Settings that choose which solves run, not the NLP (``portfolio``): problems differing only in them
#: are one build (the portfolio's starts, ``problem_for`` and ``verify_solution`` share it).
SOLVE_ONLY_SETTINGS = {"portfolio": (), "mesh_fallbacks": []}


class ProblemCache:
    """The built problems of this process, one per (vehicle hash, settings, aero): a sweep and the
    Bellman re-solves reuse the NLP.  ``builds`` counts the problems built so far (a re-solve of
    cached settings builds nothing: tests read it)."""

    def __init__(self):
        self._lock = threading.Lock()
        self._problems: dict[str, DownrangeProblem] = {}
        self.builds = 0

    @staticmethod
    def key(vehicle, settings: SolverSettings, aero) -> str:
        nlp_settings = settings.model_copy(update=SOLVE_ONLY_SETTINGS).store_key()
        doc = json.dumps({"vehicle": vehicle.hash, "settings": nlp_settings, "aero": aero_key(aero)},
                         sort_keys=True, default=str)
        return hashlib.sha256(doc.encode()).hexdigest()

    def fetch(self, vehicle, settings, aero) -> tuple[DownrangeProblem, bool]:
        """(the problem, whether this call built it)."""
        if not isinstance(settings, SolverSettings):
            settings = SolverSettings.for_vehicle(vehicle, **settings)
        key = self.key(vehicle, settings, aero)
        with self._lock:
            prob = self._problems.get(key)
        if prob is not None:
            return prob, False
        prob = DownrangeProblem(vehicle, settings, aero)
        with self._lock:
            self._problems[key] = prob
            self.builds += 1
        return prob, True

    def get(self, vehicle, settings, aero) -> DownrangeProblem:
        """The cached problem, built on first use."""
        return self.fetch(vehicle, settings, aero)[0]

    def clear(self) -> None:
        with self._lock:
            self._problems.clear()


#: The process's problem cache.
cache = ProblemCache()


def get_problem(vehicle, settings, aero) -> DownrangeProblem:
    """The cached problem for (vehicle hash, settings, aero), built on first use (``cache``)."""
    return cache.get(vehicle, settings, aero)


def clear_cache() -> None:
    cache.clear()


def aero_for(vehicle, settings):
    """The AeroModel (table surrogate) the solver uses for this vehicle and settings."""
    from envelope.aero import AeroModel

    s = settings if isinstance(settings, SolverSettings) else SolverSettings.for_vehicle(vehicle, **settings)
    lo, hi, n = s.table_alpha_deg
    return AeroModel.for_vehicle(vehicle, alpha_deg=np.linspace(lo, hi, int(n)))


def table_hash_for(vehicle, settings) -> str:
    """Hash of the coefficient table behind the solver's AeroModel."""
    return aero_for(resolve_vehicle(vehicle), settings).table_hash


def problem_for(vehicle, settings=None, aero=None) -> DownrangeProblem:
    """The cached problem for a vehicle (name, path or Vehicle) and settings overrides (built on first
    use; the vehicle's AeroModel unless ``aero`` is given)."""
    v = resolve_vehicle(vehicle)
    s = SolverSettings.for_vehicle(v, **(settings or {}))
    return get_problem(v, s, aero if aero is not None else aero_for(v, s))

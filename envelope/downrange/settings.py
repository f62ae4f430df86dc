"""Solver settings of the downrange problems: everything that changes a result, typed and validated.

``SolverSettings`` is a frozen pydantic model: every field has its type and allowed range, the
vehicle-dependent defaults (model, mesh ends, fallback meshes, refinement tolerance) and the derived
fields (``model_kind``, ``state_names``, ``control_names``, ``versions``) are filled by
``SolverSettings.for_vehicle`` and cannot be overridden.  Its ``model_dump(mode="json")`` is the dict
``solver_settings`` returns, ``Solution.settings`` holds, and the store keys its rows by
(``envelope.store.solve_key``): equal settings give equal JSON, and a change of any entry is a
different solve.  For the defaults the dict is the same, key by key and value by value, as the
untyped dict it replaces (stores written before stay valid).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import casadi as ca
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from aerokit import resolve_vehicle
from envelope.atmosphere import DEFAULT_ATMOSPHERE, available_atmospheres
from envelope.planet import EARTH

#: Version of the downrange formulation (bump when a change alters results).
DOWNRANGE_VERSION = "5"

#: Dynamics model per vehicle kind (ocp-notes: local-horizontal components for the vertical lander).
MODEL_POWERED = "local-horizontal"
#: Glider default.  The pitch-dynamics formulation (thesis 7.3.1) is selectable with model="pitch".
MODEL_GLIDER = "point-mass"
ALLOWED_MODELS = {True: ("local-horizontal",), False: ("point-mass", "pitch")}
#: Default portfolio of starts per kind (envelope.downrange.portfolio; docs/optimal-control.md
#: "Portfolio of starts").  Measured on main with the vehicle limits, every start of 7 cases: booster
#: maxima, the best start was glide-then-burn (1000 m/s -30 deg: 509.6 km, descent 475.8) or burn-early
#: (1000/-60: 400.6 against the fallback mesh's 382.5; 100/-30: 355.1 against 341.7), the mesh variant
#: never; booster minimum 1000/-30: the mesh variant 23.8 km against 24.5, burn-early 24.8; glider
#: maximum 1000/-60: every start 195.8 km (spread 3e-13), so one start; glider minimum 100/-60:
#: high-drag 4.285 km against the descent's 4.289, best-ld 5.2.  The booster's continuation (from the
#: 100 m/s maximum, portfolio.ContinuationAttempt; limits off): 1000 m/s maxima 0.02-11 % longer than
#: the best other start (docs/optimal-control.md, "Continuation start").
PORTFOLIO_POWERED = ("descent", "glide-then-burn@max", "burn-early@max", "continuation@max", "mesh@min")
PORTFOLIO_GLIDER = ("descent", "high-drag@min")
#: Fields computed from the vehicle and the other settings (ignored when passed back in).
DERIVED = ("model_kind", "state_names", "control_names", "versions")

Ends = Literal["touchdown", "both"]
# scalars are strict: a string, a bool or a float where an integer belongs is refused, not converted
Int = Annotated[int, Field(strict=True)]
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Fraction = Annotated[float, Field(ge=0.0, lt=1.0, allow_inf_nan=False)]


class SolverSettings(BaseModel):
    """All settings that change a downrange result (SI, radians unless named _deg); sources and
    reasons beside each field.  Build it with ``for_vehicle``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # transcription: LGR, degree 3, elements clustered toward touchdown (booster: the landing burn is
    # the fast part) or both ends (glider); see problems.clustered_mesh.
    n_elements: Int = Field(60, ge=2, le=400)
    degree: Int = Field(3, ge=1, le=8)
    mesh_clustering: Real = Field(0.6, ge=0.0, lt=1.0)
    # where the mesh is clustered (problems.clustered_mesh): "touchdown" for the booster, "both" for
    # the glider
    mesh_cluster_ends: Ends
    # multi-start over discretisations: when the first mesh gives no verified answer, the same problem
    # is solved on each of these [ends, clustering] meshes and the best verified answer is kept (the
    # downrange problems have nearby local optima and mesh-sensitive singular arcs: measured on the
    # thesis grid, each mesh alone leaves a different few cases unverified).  Default: the glider
    # tries a uniform mesh, the booster one clustered at both ends.
    mesh_fallbacks: list[tuple[Ends, Fraction]]
    # mesh refinement after the first solve (envelope.collocation.refinement: residual error per
    # element in scaled state units; elements above refine_tol are split, new NLP warm-started).
    # refine: "always": refine before verifying; "on-failure": only when the first mesh's solution fails its
    # verification (the replay is the accuracy contract); "never".  Measured on the thesis grid, most
    # first-mesh (60-element) solutions fail their replay (the booster's open-loop replay diverges), so
    # "on-failure" mostly adds a verification pass; it pays off for sweeps of easy (glider) cases.
    refine: Literal["on-failure", "always", "never"] = "always"
    # refine_tol (scaled state units; theta: x 0.05 rad): 2e-3 for the booster, 1e-3 for the
    # glider.  Booster thesis grid, 2e-3 against 1e-3: refined meshes 10-20 % smaller, sum of solve
    # times 296 -> 275 s, 32/32 verified both, maxima 12 of 16 equal (within 0.05 %) or higher, 4
    # lower (-0.03, -0.5, -0.8, -3.5 %), minima unchanged; 3e-3 lost 5.6 % on 10 m/s 0 deg max.
    # Glider: maxima unchanged, but 5 of its 16 minima came out 16-280 % longer (0.008 -> 0.032 deg at
    # 10 m/s -30 deg), so it keeps 1e-3.  Refinement rarely reaches the tolerance in two rounds (final
    # residuals 0.01-0.05 on the booster maxima); the replay and Bellman checks are the accuracy contract.
    refine_tol: Real = Field(gt=0.0)
    refine_rounds: Int = Field(2, ge=0, le=10)
    # warm start of the refined solves (collocation.transcription RELAXED_WARM_START_IPOPT_OPTIONS):
    # "relaxed" when the first mesh's largest collocation residual (scaled) exceeds this, else "tight".
    # Measured on the booster's thesis grid: the maximum-downrange answers on 60 elements are off by
    # 0.4-100 (singular glide arcs that move on refinement; the tight start took 100-1800 iterations
    # per round, the relaxed one 25-470), the minimum-downrange ones by 0.002-0.2 (tight is faster:
    # 12-220 iterations against 35-300).  Maxima found: 13 of 16 equal (within 0.05 %) or higher,
    # 3 lower by 0.1-2.8 %.
    refine_relaxed_error: Real = Field(0.3, ge=0.0)
    max_elements: Int = Field(240, ge=2, le=2000)
    # state bounds and path constraints also imposed at this many points inside each element
    # (collocation.Transcription interior_points; problems.INTERIOR_STATES): 0 = at the nodes only
    interior_points: Int = Field(2, ge=0, le=8)
    # environment (errata items 2, 3, 7): the project's default atmosphere, thesis planet radius, IERS mu
    atmosphere: str = DEFAULT_ATMOSPHERE
    planet_radius: Real = Field(EARTH.radius, gt=1e5, lt=1e9)
    planet_mu: Real = Field(EARTH.mu, gt=0.0)
    # the nozzle-pressure thrust law (envelope.dynamics THRUST_PRESSURE_LAWS)
    thrust_pressure: Literal["throttled", "constant"] = "throttled"
    # aerodynamic table grid (AeroModel.for_vehicle): alpha full circle by 2 deg, aerokit's Mach/flap grids
    table_alpha_deg: tuple[float, float, int] = (-180.0, 180.0, 181)
    # bounds (thesis 7.3.3 converted to gamma positive up, see envelope/downrange/problems.py)
    altitude_margin: Real = Field(10e3, ge=0.0, le=1e5)  # h <= h0 + margin: no skip (thesis: h < 90 km for h0 = 80 km)
    speed_max: Real = Field(8000.0, gt=0.0, le=3e4)  # thesis: V < 7000 m/s; 8000 admits every sweep entry (<= 7900 m/s)
    speed_min: Real = Field(1.0, gt=0.0)  # thesis: V > 1 m/s (singularity of the polar equations at V = 0)
    t_final_bounds: tuple[float, float] = (5.0, 3000.0)
    t_final_scale: Real = Field(300.0, gt=0.0)
    gamma_bound_deg: Real = Field(90.1, gt=0.0, le=180.0)  # thesis: -90.1 < gamma < 90.1 deg (forward motion)
    pitch_rate_max: Real = Field(1.0, gt=0.0)  # rad/s, pitch model only (ours: far above any trimmed glide)
    # glider touchdown flight-path angle range [deg] (ours; the thesis fixes only V and h, which admits
    # a vertical dive into the ground at 200 m/s as a "landing").  -20 deg: the Orbiter's outer glide
    # slope (about -18..-20 deg); 0: level.  Used when vehicle.landing.flight_path_angle_deg is None.
    glider_final_gamma_deg: tuple[float, float] = (-20.0, 0.0)
    # IPOPT
    ipopt_tol: Real = Field(1e-6, gt=0.0)
    ipopt_acceptable_tol: Real = Field(1e-4, gt=0.0)
    max_iter: Int = Field(1500, ge=1)
    # verification tolerances (see envelope/downrange/solution_checks.py)
    feasibility_downrange_rtol: Real = Field(0.01, gt=0.0)
    bellman_downrange_rtol: Real = Field(0.01, gt=0.0)
    bellman_fraction: Real = Field(1.0 / 3.0, gt=0.0, lt=1.0)
    # when Bellman's re-solve from t1 finds a BETTER tail, the original was not optimal: re-solve the
    # whole problem from the head joined to that tail and verify again (at most this many times)
    bellman_repairs: Int = Field(1, ge=0, le=10)
    downrange_abs_tol_m: Real = Field(500.0, ge=0.0)
    landing_altitude_tol: Real = Field(150.0, ge=0.0)
    landing_speed_tol: Real = Field(5.0, ge=0.0)
    path_altitude_tol: Real = Field(5.0, ge=0.0)
    path_cap_tol: Real = Field(100.0, ge=0.0)  # above h_max = h0 + altitude_margin (a modelling bound, not the ground)
    control_bound_rtol: Real = Field(0.05, ge=0.0)
    model: Literal["local-horizontal", "point-mass", "pitch"]
    # pitch trim (envelope/downrange/problems.py, docs/optimal-control.md): "moment" = the pitching moment
    # about the centre of gravity balanced at every point, by the flap states (and, powered, the engine
    # gimbal within engine.gimbal_max_deg); "none" = untrimmed (the flaps change CL and CD only, as the
    # thesis).  Default "moment" for a vehicle with flap groups and its limits on, in the point-mass
    # models; the pitch model balances its moment in its own dynamics (dq/dt = M / I_yy).
    trim: Literal["moment", "none"]
    # portfolio of starts (envelope.downrange.portfolio; issue 14): the guess families solved, each to a
    # verified answer, the best of which is returned (a neighbour given as guess= is one more start);
    # names from guess_families.FAMILIES of the vehicle kind, "continuation" (portfolio.ContinuationAttempt)
    # or "mesh" (the first fallback mesh, from the
    # simulated descent); "name@min" / "name@max": for that objective only.  Defaults PORTFOLIO_*.
    portfolio: tuple[str, ...]
    # ---- derived (``for_vehicle``) ----------------------------------------------------------------
    model_kind: Literal["booster", "glider"]
    state_names: list[str]
    control_names: list[str]
    versions: dict[str, str]

    @model_validator(mode="after")
    def _ranges_between_fields(self):
        lo, hi = self.t_final_bounds
        if not (0 < lo < hi < math.inf):
            raise ValueError(f"t_final_bounds = {list(self.t_final_bounds)!r}: need 0 < lower < upper < inf")
        a_lo, a_hi, n = self.table_alpha_deg
        if not (-180.0 <= a_lo < a_hi <= 180.0 and n >= 2):
            raise ValueError(f"table_alpha_deg = {list(self.table_alpha_deg)!r}: need -180 <= lower < upper <= 180 "
                             "and at least 2 points")
        g_lo, g_hi = self.glider_final_gamma_deg
        if not (-90.0 <= g_lo <= g_hi <= 90.0):
            raise ValueError(f"glider_final_gamma_deg = {list(self.glider_final_gamma_deg)!r}: need -90 <= lower "
                             "<= upper <= 90")
        if not self.speed_min < self.speed_max:
            raise ValueError(f"speed_min = {self.speed_min!r} must be < speed_max = {self.speed_max!r}")
        if self.atmosphere not in available_atmospheres():
            raise ValueError(f"atmosphere = {self.atmosphere!r}: allowed {', '.join(available_atmospheres())}")
        return self

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The names a caller may set (every field but the derived ones)."""
        return tuple(n for n in cls.model_fields if n not in DERIVED)

    @classmethod
    def for_vehicle(cls, vehicle, **overrides) -> "SolverSettings":
        """The settings for ``vehicle`` (name, path or Vehicle) with ``overrides`` (any field but the
        derived ones, which are ignored when given: the full dict may be passed back).  Unknown keys
        and bad values raise one ``ValueError`` line naming the field, the value and what is allowed."""
        v = resolve_vehicle(vehicle)
        powered = v.engine is not None
        overrides = {k: val for k, val in overrides.items() if k not in DERIVED}
        unknown = sorted(set(overrides) - set(cls.field_names()))
        if unknown:
            raise ValueError(f"solver_settings: unknown keys {unknown}; allowed: {sorted(cls.field_names())}")
        values = dict(model=MODEL_POWERED if powered else MODEL_GLIDER,
                      mesh_cluster_ends="touchdown" if powered else "both",
                      mesh_fallbacks=[("both", 0.6)] if powered else [("touchdown", 0.0)],
                      refine_tol=2e-3 if powered else 1e-3,
                      portfolio=PORTFOLIO_POWERED if powered else PORTFOLIO_GLIDER)
        values.update({k: val for k, val in overrides.items() if val is not None or k not in values})
        if values["model"] not in ALLOWED_MODELS[powered]:
            raise ValueError(f"model = {values['model']!r} for vehicle {v.name!r} "
                             f"({'powered' if powered else 'glider'}): allowed {ALLOWED_MODELS[powered]}")
        if values.get("trim") is None:
            values["trim"] = default_trim(v, values["model"])
        if values["trim"] == "moment" and (not v.flaps or values["model"] == "pitch"):
            raise ValueError(f"solver_settings: trim = 'moment' needs flap groups and a point-mass model; vehicle "
                             f"{v.name!r} has {len(v.flaps or ())} flap group(s), model {values['model']!r}")
        _check_portfolio(values["portfolio"], powered)
        states, controls = state_control_names(v, values["model"], values["trim"])
        import aerokit

        # the package's own version, not the distribution's metadata (the distribution is called aerokit-rlv;
        # an unrelated "aerokit" on the index must not leak into the store key)
        derived = dict(model_kind="booster" if powered else "glider", state_names=list(states),
                       control_names=list(controls),
                       versions={"downrange": DOWNRANGE_VERSION, "casadi": ca.__version__, "aerokit": aerokit.__version__})
        try:
            return cls(**values, **derived)
        except ValidationError as err:
            raise ValueError(_one_line(err)) from None

    def store_key(self) -> dict:
        """The JSON-able dict the store keys a solve by (``model_dump(mode="json")``)."""
        return self.model_dump(mode="json")


def _check_portfolio(names, powered: bool) -> None:
    """One line naming the bad entry of a portfolio (the families of the vehicle kind, or "mesh")."""
    from envelope.downrange.guess_families import FAMILIES

    allowed = FAMILIES["booster" if powered else "glider"] + ("continuation", "mesh")
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"solver_settings: portfolio = {names!r}: a list of names from {list(allowed)}")
    bad = [n for n in names if n.partition("@")[0] not in allowed or n.partition("@")[2] not in ("", "min", "max")]
    if bad or len(set(names)) != len(names):
        raise ValueError(f"solver_settings: portfolio = {list(names)!r}: each once, from {list(allowed)}, "
                         "optionally with @min or @max")


def _one_line(err: ValidationError) -> str:
    """'field = value: what is wrong' of the first error (pydantic's own text is several lines)."""
    e = err.errors(include_url=False)[0]
    where = ".".join(str(p) for p in e["loc"])
    msg = e["msg"].removeprefix("Value error, ")
    if not where:
        return f"solver_settings: {msg}"
    return f"solver_settings: {where} = {e.get('input')!r}: {msg}"




def default_trim(vehicle, model: str) -> str:
    """"moment" for a glider with flap groups and its limits on, in the point-mass model; else "none".
    Not yet the booster's default (docs/optimal-control.md): trimmed, ariane-lfbb 1000 m/s -30 deg min took
    1509 iterations against 246 and failed the replay's trim check in its landing flip (Cm 0.18 left
    between the nodes at 70 m/s, 2.3 km); ``trim="moment"`` selects it."""
    return ("moment" if vehicle.flaps and vehicle.engine is None and vehicle.limits.enabled and model != "pitch"
            else "none")


def gimballed(vehicle, trim: str) -> bool:
    """Whether the trimmed problem has the engine gimbal as a control (a powered vehicle whose engine
    gives gimbal_max_deg > 0 and gimbal_station)."""
    e = vehicle.engine
    return bool(trim == "moment" and e is not None and e.gimbal_max_deg and e.gimbal_station is not None)


def state_control_names(vehicle, model: str, trim: str = "none") -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names of the model's states and controls for this vehicle (without building any graph): the
    dynamics' states, their actuators (driven by the ``<name>_rate`` controls), the constant state theta_f
    (the touchdown downrange angle, for the glide-slope cone), and the gimbal angle (a control) when the
    trimmed problem of a powered vehicle has one."""
    flaps = tuple(f"delta_{f.name}" for f in (vehicle.flaps or ()))
    if model == "local-horizontal":
        phys, act = ("u", "w", "h", "theta", "m"), ("mdot", "Theta") + flaps
    elif model == "pitch":
        phys, act = ("V", "gamma", "h", "theta", "q", "alpha"), flaps
    elif model == "point-mass":
        phys, act = ("V", "gamma", "h", "theta"), ("alpha",) + flaps
    else:
        raise ValueError(f"model = {model!r}: allowed 'local-horizontal' (powered), 'point-mass', 'pitch' (glider)")
    # every actuator is a state driven by its rate (envelope/downrange/problems.py)
    extra = ("gimbal",) if gimballed(vehicle, trim) else ()
    return phys + act + ("theta_f",), tuple(f"{a}_rate" for a in act) + extra


def solver_settings(vehicle, **overrides) -> dict:
    """All settings that change a downrange result, as the JSON-able dict the store keys rows by
    (``SolverSettings.for_vehicle(vehicle, **overrides).store_key()``; module docstring).

    ``vehicle``: name, path or Vehicle.  ``overrides``: any field of ``SolverSettings``.
    Unknown keys or bad values raise ``ValueError`` naming them.
    """
    return SolverSettings.for_vehicle(vehicle, **overrides).store_key()

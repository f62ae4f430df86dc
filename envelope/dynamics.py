"""Planar equations of motion over a spherical, non-rotating planet, written once in CasADi.

Each builder returns a :class:`Dynamics`: state, control and parameter names, and the
``casadi.Function`` ``f(x, u, p) -> xdot`` that both the simulator (``envelope.simulate``, scipy
``solve_ivp`` calling ``f`` and, for implicit methods, ``jac_x``) and the optimiser (collocation)
use. Flight-path angle gamma is positive UP everywhere (errata item 1): dh/dt = V sin(gamma),
entry angles are negative, a vertical descent is gamma = -90 deg. Angles are radians.

Models
------
``point_mass``        states V, gamma, h, theta (+ m when powered); controls (mdot,) alpha, flaps.
                      The thesis's Ariane model (ch. 7.3.1) with alpha a control.
``pitch_point_mass``  states V, gamma, h, theta, q, alpha (+ m when powered); controls (mdot,) flaps.
                      The thesis's Shuttle model (ch. 7.3.1) with the pitch kinematics derived
                      below (errata item 4) and the moment from C_m (errata item 5).
``local_horizontal``  states u (downrange), w (up), h, theta, m; controls mdot, Theta (pitch
                      attitude above the local horizontal), flaps; alpha = Theta - atan2(w, u).
                      No 1/V: the formulation for landings at V -> 0 (shared/design/ocp-notes.md).

Every model converts between polar entry conditions and its own states in one place:
``Dynamics.entry_state(V, gamma, h, ...)`` and its inverse ``Dynamics.polar_state(x)``.  A model is
traced once per (model, vehicle hash, aero key, atmosphere, planet, power, thrust law) and shared.

Equations (derivation)
----------------------
Point mass in the vertical plane of a non-rotating spherical planet, r = R + h, g = mu / r^2
(thesis ch. 2.2 and 3.2; errata item 2), thrust along the body x axis at angle alpha to the
velocity, lift normal to the velocity (rotated +90 deg, i.e. up in level flight), drag opposite:

    dV/dt     = (T cos(alpha) - D) / m - g sin(gamma)
    dgamma/dt = (L + T sin(alpha)) / (m V) - (g / V - V / r) cos(gamma)
    dh/dt     = V sin(gamma)
    dtheta/dt = V cos(gamma) / r                           (theta: downrange angle)
    dm/dt     = -mdot

(Vinh, Busemann & Culp, *Hypersonic and Planetary Entry Flight Mechanics*, 1980, eqs. 2.6-2.9,
planar and non-rotating; the thesis prints dh/dt = -V sin(gamma), errata item 1.)

Pitch kinematics (errata item 4). In the inertial plane, the local-horizontal forward direction
at downrange angle theta turns at dtheta/dt in the direction of flight. Let Theta = alpha + gamma
be the pitch attitude above the local horizontal (nose up positive). The body axis's inertial
angle, measured nose-up, is Theta - theta + const, so the inertial pitch rate is
q = dTheta/dt - dtheta/dt and

    dalpha/dt = q + dtheta/dt - dgamma/dt,        dq/dt = M / I_yy,   M = qbar S l_ref C_m.

(Thesis ch. 2.2 derives the same; its Shuttle model in ch. 7 prints dX6/dt = X5 + dX2/dt + dX4/dt,
with the wrong sign on dgamma/dt and theta's rate in place of gamma's; its moment uses C_L,
errata item 5.) Check: q = 0 on a circular orbit (dgamma/dt = 0) gives dalpha/dt = dtheta/dt,
the orbital rate (tests/test_dynamics.py).

Local-horizontal components u = V cos(gamma), w = V sin(gamma): differentiating and substituting
the polar equations,

    du/dt = F_h / m - u w / r,     dw/dt = F_v / m - g + u^2 / r,     dh/dt = w,   dtheta/dt = u / r,

with F_h, F_v the horizontal and vertical components of thrust (T along the body axis at Theta),
drag (-D (u, w) / V) and lift (L (-w, u) / V) (shared/design/ocp-notes.md). D / V and L / V are
written as qbar S C / V = rho V S C / 2, so nothing divides by V. At u = w = 0 the flow angle
atan2(w, u) is undefined, the aerodynamic forces are zero and atan2's derivative is not finite:
keep V > 0 in the optimiser when aerodynamics are on.

Forces, the thrust law and the parameter vector: ``envelope.forces``.
"""

from __future__ import annotations

import collections
import functools
import threading
from dataclasses import dataclass, field
from typing import NamedTuple

import casadi as ca
import numpy as np

from envelope.aero.surface import AeroSurface
from envelope.atmosphere import get_atmosphere
from envelope.forces import PARAM_NAMES, THRUST_PRESSURE_LAWS, Forces, default_params, thrust_force
from envelope.planet import EARTH, G0, Planet
from envelope.symbolic import lookups

__all__ = ["Dynamics", "PolarState", "point_mass", "pitch_point_mass", "local_horizontal", "build", "MODELS",
           "polar_to_local_horizontal", "local_horizontal_to_polar", "clear_cache",
           # re-exported from envelope.forces / envelope.planet (the layout and the law the models use)
           "PARAM_NAMES", "THRUST_PRESSURE_LAWS", "thrust_force", "default_params", "G0"]



class PolarState(NamedTuple):
    """A flight state in polar terms (SI, radians, gamma positive up); see ``Dynamics.polar_state``."""

    V: float
    gamma: float
    h: float
    theta: float
    m: float | None = None
    q: float | None = None
    alpha: float | None = None


@dataclass
class Dynamics:
    """One set of equations of motion: ``f(x, u, p) -> xdot`` and named derived outputs.

    Attributes: ``state_names``, ``control_names``, ``param_names``; ``f`` (casadi.Function
    x, u, p -> xdot), ``jac_x`` (x, u, p -> d xdot / dx), ``outputs`` (x, u, p -> one column of
    ``output_names``: Mach, dynamic pressure, load factor, ...), ``p0`` (default parameter vector
    from the vehicle and planet), and the ``aero``, ``atmosphere``, ``planet`` it was built with.
    """

    name: str
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    f: ca.Function
    jac_x: ca.Function
    outputs: ca.Function
    output_names: tuple[str, ...]
    p0: np.ndarray
    aero: object = None
    atmosphere: object = None
    planet: Planet = EARTH
    powered: bool = False
    thrust_pressure: str = "throttled"
    param_names: tuple[str, ...] = PARAM_NAMES
    vehicle: object = field(default=None, repr=False)
    #: the same right-hand side as an ``envelope.symbolic.lookups.Composite`` (SX arithmetic
    #: around the table look-ups): callable on SX inside a trace, which the optimiser
    #: differentiates symbolically; ``f`` is its exact MX Function.
    rhs: object = field(default=None, repr=False)
    #: ``outputs`` as a Composite (the optimiser's path constraints on load factor, dynamic pressure,
    #: heat rate, angle of attack and pitching moment are built from it)
    output_rhs: object = field(default=None, repr=False)

    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.control_names)

    def state_index(self, name: str) -> int:
        return self.state_names.index(name)

    def control_index(self, name: str) -> int:
        return self.control_names.index(name)

    def numeric(self, which: str = "f"):
        """Fast numeric evaluator ``g(x, u, p) -> numpy array`` of ``f`` (xdot), ``jac_x``
        (nx x nx) or ``outputs``, through CasADi's buffer interface (about 15x faster than calling
        the Function with numpy arrays; one evaluator per caller, not thread-safe)."""
        fun = {"f": self.f, "jac_x": self.jac_x, "outputs": self.outputs}[which]
        return _BufferedFunction(fun)

    def entry_state(self, V, gamma, h, theta=0.0, m=None, q=0.0, alpha=0.0) -> np.ndarray:
        """The model's state vector (order ``state_names``) from a polar flight state.

        V speed [m/s], gamma flight-path angle [rad, positive up], h altitude [m], theta downrange
        angle [rad]; m mass [kg] where the model has a mass state (default: parameter ``mass``, the
        vehicle's full mass); q pitch rate [rad/s] and alpha angle of attack [rad] where the model has
        them as states (pitch model; None counts as 0).  The local-horizontal model gets
        (u, w) = (V cos gamma, V sin gamma).  The one conversion from entry conditions to model
        states (simulator, optimiser, guesses, checks); its inverse is :meth:`polar_state`.
        """
        names = self.state_names
        x = np.zeros(len(names))
        if "V" in names:
            x[names.index("V")], x[names.index("gamma")] = V, gamma
        else:
            x[names.index("u")], x[names.index("w")] = polar_to_local_horizontal(V, gamma)
        x[names.index("h")], x[names.index("theta")] = h, theta
        optional = {"m": self.p0[PARAM_NAMES.index("mass")] if m is None else m, "q": q, "alpha": alpha}
        for name, value in optional.items():
            if name in names:
                x[names.index(name)] = 0.0 if value is None else value
        return x

    def polar_state(self, x) -> "PolarState":
        """The polar flight state of state vector(s) ``x`` (model order; shape (nx,) or (nx, N)):
        inverse of :meth:`entry_state`.  The local-horizontal model's gamma = atan2(w, u) lies in
        (-pi, pi]; a polar model's gamma is its state as is.  Fields the model has no state for are
        None (``m`` of an unpowered model: its mass is parameter ``mass``)."""
        x = np.asarray(x, dtype=float)
        names = self.state_names

        def get(name):
            if name not in names:
                return None
            value = x[names.index(name)]
            return float(value) if np.ndim(value) == 0 else value

        if "V" in names:
            V, gamma = get("V"), get("gamma")
        else:
            V, gamma = local_horizontal_to_polar(get("u"), get("w"))
            V, gamma = (float(V), float(gamma)) if np.ndim(V) == 0 else (V, gamma)
        return PolarState(V, gamma, get("h"), get("theta"), get("m"), get("q"), get("alpha"))

    def params(self, **overrides) -> np.ndarray:
        """Default parameter vector with named overrides, e.g. ``params(mass=9e4)``."""
        p = np.array(self.p0, dtype=float)
        for key, value in overrides.items():
            if key not in self.param_names:
                raise ValueError(f"parameter {key!r}: unknown; layout is {self.param_names}")
            p[self.param_names.index(key)] = float(value)
        return p


class _BufferedFunction:
    """Evaluate a casadi.Function (x, u, p) -> one dense output through ``Function.buffer``."""

    def __init__(self, fun: ca.Function):
        self._fun = fun
        self._buf, self._eval = fun.buffer()
        self._args = [np.zeros(fun.nnz_in(i)) for i in range(fun.n_in())]
        shape = fun.size_out(0)
        self._shape = shape
        self._res = np.zeros(fun.nnz_out(0))
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, memoryview(a))
        self._buf.set_res(0, memoryview(self._res))

    def __call__(self, *args) -> np.ndarray:
        for slot, value in zip(self._args, args):
            slot[:] = np.asarray(value, dtype=float).reshape(-1)
        self._eval()
        out = self._res.copy()
        if self._shape[1] == 1:
            return out
        return out.reshape(self._shape, order="F")


# ---------------------------------------------------------------------------------------------
# Building blocks
# ---------------------------------------------------------------------------------------------

def polar_to_local_horizontal(V, gamma):
    """(V, gamma) -> (u, w) = (V cos gamma, V sin gamma); gamma positive up, radians."""
    if isinstance(V, (ca.MX, ca.SX)) or isinstance(gamma, (ca.MX, ca.SX)):
        return V * ca.cos(gamma), V * ca.sin(gamma)
    return np.asarray(V) * np.cos(gamma), np.asarray(V) * np.sin(gamma)


def local_horizontal_to_polar(u, w):
    """(u, w) -> (V, gamma) = (sqrt(u^2 + w^2), atan2(w, u)); gamma in (-pi, pi]."""
    if isinstance(u, (ca.MX, ca.SX)) or isinstance(w, (ca.MX, ca.SX)):
        return ca.sqrt(u * u + w * w), ca.atan2(w, u)
    return np.hypot(u, w), np.arctan2(w, u)


def _flap_names(aero: AeroSurface | None):
    return tuple(f"delta_{g}" for g in aero.flap_groups) if aero is not None else ()


def _polar_rates(F, V, gamma, alpha, m):
    """(dV, dgamma, dh, dtheta)/dt of the polar point mass (module docstring; Vinh et al. 1980)."""
    dV = (F.thrust * ca.cos(alpha) - F.drag) / m - F.g * ca.sin(gamma)
    dgamma = (F.lift + F.thrust * ca.sin(alpha)) / (m * V) - (F.g / V - V / F.r) * ca.cos(gamma)
    return dV, dgamma, V * ca.sin(gamma), V * ca.cos(gamma) / F.r


def _mass_and_controls(x, u, p, powered):
    """(m, mdot, attitude control, flap deflections) of a model whose states end with m (index 4) when
    powered and whose controls are ([mdot,] attitude, flaps...)."""
    k = 1 if powered else 0
    m = x[4] if powered else p[PARAM_NAMES.index("mass")]
    return m, (u[0] if powered else None), u[k], u[k + 1:]


def _resolve(vehicle, aero, atmosphere, planet, powered, thrust_pressure):
    planet = EARTH if planet is None else planet
    atmosphere = get_atmosphere(atmosphere)
    if thrust_pressure not in THRUST_PRESSURE_LAWS:
        raise ValueError(f"thrust_pressure = {thrust_pressure!r}: allowed {THRUST_PRESSURE_LAWS}")
    engine = getattr(vehicle, "engine", None)
    if powered is None:
        powered = engine is not None
    if powered and engine is None:
        raise ValueError(f"powered = True but vehicle {getattr(vehicle, 'name', vehicle)!r} has no engine")
    if aero is not None and not isinstance(aero, AeroSurface):
        raise ValueError(f"aero = {aero!r}: expected an aerodynamic model (envelope.aero.AeroSurface) or None")
    return planet, atmosphere, bool(powered), default_params(vehicle, planet)


def _finish(name, states, controls, equations, p0, aero, atmosphere, planet, powered, law, vehicle):
    """Trace ``equations(x, u, p) -> (xdot, outputs dict)`` once on SX (``envelope.symbolic.lookups``:
    the atmosphere and aerodynamic tables are recorded look-ups, the rest SX arithmetic) and wrap it:
    ``rhs`` (the Composite the optimiser differentiates), ``f`` / ``outputs`` (its exact MX Functions,
    which the simulator calls) and ``jac_x``."""
    x, u, p = ca.SX.sym("x", len(states)), ca.SX.sym("u", len(controls)), ca.SX.sym("p", len(PARAM_NAMES))
    with lookups.trace() as t:
        xdot, outs = equations(x, u, p)
    out_names = tuple(outs)
    # dense outputs: structurally zero entries (e.g. no thrust) still occupy their slot
    rhs = lookups.Composite(f"{name}_f", [x, u, p], [ca.densify(xdot)], t.records, ["x", "u", "p"], ["xdot"])
    out_c = lookups.Composite(f"{name}_outputs", [x, u, p],
                              [ca.densify(ca.vertcat(*[ca.SX(outs[k]) for k in out_names]))], t.records,
                              ["x", "u", "p"], ["y"])
    f = rhs.function
    X, U, P = ca.MX.sym("x", len(states)), ca.MX.sym("u", len(controls)), ca.MX.sym("p", len(PARAM_NAMES))
    jac = ca.Function(f"{name}_jac_x", [X, U, P], [ca.densify(ca.jacobian(f(X, U, P), X))], ["x", "u", "p"],
                      ["dxdot_dx"])
    p0.setflags(write=False)  # shared by every user of the cached model; ``params()`` copies
    return Dynamics(name=name, state_names=states, control_names=controls, f=f, jac_x=jac,
                    outputs=out_c.function, output_names=out_names, p0=p0, aero=aero, atmosphere=atmosphere,
                    planet=planet, powered=powered, thrust_pressure=law, vehicle=vehicle, rhs=rhs, output_rhs=out_c)


# ---------------------------------------------------------------------------------------------
# Built once: one trace per (model, vehicle, aero, atmosphere, planet, powered, thrust law)
# ---------------------------------------------------------------------------------------------

#: Built models kept per process (a traced model holds a few CasADi Functions, well under 1 MB
#: besides the aero model it shares).
CACHE_SIZE = 16
_BUILT: "collections.OrderedDict[tuple, Dynamics]" = collections.OrderedDict()
_BUILT_LOCK = threading.Lock()


def clear_cache() -> None:
    """Forget every built model (the next build traces its equations again)."""
    with _BUILT_LOCK:
        _BUILT.clear()


def _model_key(name, vehicle, aero, atmosphere, planet, powered, thrust_pressure) -> tuple | None:
    """What defines a built model: the vehicle's hash, the aero model's content key, the atmosphere
    object (kept alive by the cached model, so its id is not reused), the planet, the power switch
    and the thrust law.  None (no caching) for a vehicle without a hash."""
    identity = getattr(vehicle, "hash", None)
    if not isinstance(identity, str) or (aero is not None and not isinstance(aero, AeroSurface)):
        return None
    atm = get_atmosphere(atmosphere)
    powered = getattr(vehicle, "engine", None) is not None if powered is None else bool(powered)
    return (name, identity, None if aero is None else aero.key, id(atm), EARTH if planet is None else planet,
            powered, thrust_pressure)


def _built_once(builder):
    """Return the cached model when the same one was built before: the equations are traced once per
    (vehicle, model, aero, ...) and the simulator, the optimiser and the guesses share that trace."""

    @functools.wraps(builder)
    def build_model(vehicle, aero=None, atmosphere=None, planet=None, powered=None,
                    thrust_pressure="throttled") -> Dynamics:
        key = _model_key(builder.__name__, vehicle, aero, atmosphere, planet, powered, thrust_pressure)
        with _BUILT_LOCK:
            found = _BUILT.get(key) if key is not None else None
            if found is not None:
                _BUILT.move_to_end(key)
                return found
        built = builder(vehicle, aero, atmosphere, planet, powered, thrust_pressure)
        if key is not None:
            with _BUILT_LOCK:
                _BUILT[key] = built
                while len(_BUILT) > CACHE_SIZE:
                    _BUILT.popitem(last=False)
        return built

    return build_model


# ---------------------------------------------------------------------------------------------
# Models
# ---------------------------------------------------------------------------------------------

@_built_once
def point_mass(vehicle, aero=None, atmosphere=None, planet=None, powered=None,
               thrust_pressure="throttled") -> Dynamics:
    """Polar point mass, alpha a control (thesis Ariane model, ch. 7.3.1). See module docstring.

    states (V, gamma, h, theta[, m]); controls ([mdot,] alpha, delta_<group>...). ``powered``
    defaults to whether the vehicle has an engine; unpowered, the mass is parameter ``mass``.
    """
    planet, atmosphere, powered, p0 = _resolve(vehicle, aero, atmosphere, planet, powered, thrust_pressure)
    flaps = _flap_names(aero)
    states = ("V", "gamma", "h", "theta") + (("m",) if powered else ())
    controls = (("mdot",) if powered else ()) + ("alpha",) + flaps

    def equations(x, u, p):
        V, gamma, h = x[0], x[1], x[2]
        m, mdot, alpha, delta = _mass_and_controls(x, u, p, powered)
        F = Forces(p, h, V, alpha, delta, mdot, aero, atmosphere, thrust_pressure)
        dV, dgamma, dh, dtheta = _polar_rates(F, V, gamma, alpha, m)
        rates = [dV, dgamma, dh, dtheta] + ([-mdot] if powered else [])
        outs = _common_outputs(F, alpha, m)
        return ca.vertcat(*rates), outs

    return _finish("point_mass", states, controls, equations, p0, aero, atmosphere, planet, powered,
                   thrust_pressure, vehicle)


@_built_once
def pitch_point_mass(vehicle, aero=None, atmosphere=None, planet=None, powered=None,
                     thrust_pressure="throttled") -> Dynamics:
    """Polar point mass with pitch dynamics (thesis Shuttle model, ch. 7.3.1; errata items 4, 5).

    states (V, gamma, h, theta, q, alpha[, m]); controls ([mdot,] delta_<group>...).
    Needs parameter I_yy > 0 (vehicle.mass.I_yy). ``powered`` defaults to whether the vehicle has
    an engine.
    """
    planet, atmosphere, powered, p0 = _resolve(vehicle, aero, atmosphere, planet, powered, thrust_pressure)
    i_iyy = PARAM_NAMES.index("I_yy")
    if not p0[i_iyy] > 0:
        raise ValueError(f"vehicle mass.I_yy = {p0[i_iyy]!r}: the pitch model needs I_yy > 0 (kg m^2)")
    flaps = _flap_names(aero)
    states = ("V", "gamma", "h", "theta", "q", "alpha") + (("m",) if powered else ())
    controls = (("mdot",) if powered else ()) + flaps

    def equations(x, u, p):
        V, gamma, h, q, alpha = x[0], x[1], x[2], x[4], x[5]
        m = x[6] if powered else p[PARAM_NAMES.index("mass")]
        mdot = u[0] if powered else None
        delta = u[1:] if powered else u
        F = Forces(p, h, V, alpha, delta, mdot, aero, atmosphere, thrust_pressure)
        dV, dgamma, dh, dtheta = _polar_rates(F, V, gamma, alpha, m)
        dq = F.moment / p[i_iyy]
        dalpha = q + dtheta - dgamma  # derived in the module docstring (errata item 4)
        rates = [dV, dgamma, dh, dtheta, dq, dalpha] + ([-mdot] if powered else [])
        outs = _common_outputs(F, alpha, m)
        outs["pitch_attitude"] = alpha + gamma
        return ca.vertcat(*rates), outs

    return _finish("pitch_point_mass", states, controls, equations, p0, aero, atmosphere, planet, powered,
                   thrust_pressure, vehicle)


@_built_once
def local_horizontal(vehicle, aero=None, atmosphere=None, planet=None, powered=None,
                     thrust_pressure="throttled") -> Dynamics:
    """Local-horizontal velocity components (shared/design/ocp-notes.md), for vertical landings.

    states (u, w, h, theta, m) (m only when powered); controls ([mdot,] Theta, delta_<group>...),
    Theta the pitch attitude above the local horizontal; alpha = Theta - atan2(w, u). ``powered``
    defaults to whether the vehicle has an engine.
    """
    planet, atmosphere, powered, p0 = _resolve(vehicle, aero, atmosphere, planet, powered, thrust_pressure)
    flaps = _flap_names(aero)
    states = ("u", "w", "h", "theta") + (("m",) if powered else ())
    controls = (("mdot",) if powered else ()) + ("Theta",) + flaps

    def equations(x, u, p):
        uh, w, h = x[0], x[1], x[2]
        m, mdot, Theta, delta = _mass_and_controls(x, u, p, powered)
        V, gamma = local_horizontal_to_polar(uh, w)
        alpha = Theta - gamma
        F = Forces(p, h, V, alpha, delta, mdot, aero, atmosphere, thrust_pressure)
        F_h = F.thrust * ca.cos(Theta) - F.drag_over_V * uh - F.lift_over_V * w
        F_v = F.thrust * ca.sin(Theta) - F.drag_over_V * w + F.lift_over_V * uh
        du = F_h / m - uh * w / F.r
        dw = F_v / m - F.g + uh * uh / F.r
        dh = w
        dtheta = uh / F.r
        rates = [du, dw, dh, dtheta] + ([-mdot] if powered else [])
        outs = _common_outputs(F, alpha, m)
        outs["V"] = V
        outs["gamma"] = gamma
        return ca.vertcat(*rates), outs

    return _finish("local_horizontal", states, controls, equations, p0, aero, atmosphere, planet, powered,
                   thrust_pressure, vehicle)


def _common_outputs(F, alpha, m):
    return {
        "V": F.V,
        "mach": F.mach,
        "dynamic_pressure": F.qbar,
        "load_factor": F.load_factor(alpha, m),
        "alpha": alpha,
        "thrust": F.thrust,
        "lift": F.lift,
        "drag": F.drag,
        "CL": F.CL,
        "CD": F.CD,
        "Cm": F.Cm,
        "rho": F.rho,
        "p_atm": F.p_atm,
        "gravity": F.g,
        "mass": m,
    }


#: Registry of planar models by name (``envelope.simulate(model=...)``).
MODELS = {
    "point-mass": point_mass,
    "pitch": pitch_point_mass,
    "local-horizontal": local_horizontal,
}


def build(model: str, vehicle, **kwargs) -> Dynamics:
    """Build a planar model by registry name (``MODELS``)."""
    if model not in MODELS:
        raise ValueError(f"model = {model!r}: allowed {tuple(MODELS)}")
    return MODELS[model](vehicle, **kwargs)

"""The vehicle description: validated at the boundary (pydantic v2), plain numbers inside.

A vehicle file is TOML (UTF-8); every length is metres, mass kilograms, angle degrees (fields named
``*_deg``) unless a string with a unit is given (``span = "78 ft"``, ``speed = "250 kn"``).
``aerokit.load_vehicle(name_or_path)`` loads one; the built-in files live in ``aerokit/vehicles/``.

Beyond each field's own range, the quantities formed from several fields (wing loading, thrust/weight,
reference area against the planform, ...) must be physically plausible (``aerokit.plausibility``);
``allow_unusual = true`` in the file turns those refusals into ``UnusualVehicleWarning``s.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import re
import tomllib
import warnings
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, StrictBool, ValidationError,
                      ValidationInfo, model_validator)

from aerokit import plausibility
from aerokit.errors import UnusualVehicleWarning, VehicleError
from aerokit.flow import FlightCondition
from aerokit.geometry import AIRFOIL_FAMILIES, VehicleGeometry
from aerokit.limits import Limits, VehicleLimits
from aerokit.parts import Surface
from aerokit.units import to_si


def _quantity(dimension: str):
    def convert(value: Any, info: ValidationInfo) -> Any:
        if isinstance(value, (str, bool)):  # to_si refuses booleans (TOML `true` is not a length)
            return to_si(value, dimension, info.field_name or "?")
        return value

    return BeforeValidator(convert)


Length = Annotated[float, _quantity("length"), Field(gt=0, description="m")]
NonNegLength = Annotated[float, _quantity("length"), Field(ge=0, description="m")]
Position = Annotated[float, _quantity("length"), Field(description="m from the nose tip")]
Area = Annotated[float, _quantity("area"), Field(gt=0, description="m^2")]
Mass = Annotated[float, _quantity("mass"), Field(gt=0, description="kg")]
NonNegMass = Annotated[float, _quantity("mass"), Field(ge=0, description="kg")]
Inertia = Annotated[float, _quantity("inertia"), Field(gt=0, description="kg m^2")]
AngleDeg = Annotated[float, _quantity("angle_deg"), Field(ge=-180, le=180, description="deg")]
MassFlow = Annotated[float, _quantity("mass_flow"), Field(ge=0, description="kg/s")]
Pressure = Annotated[float, _quantity("pressure"), Field(ge=0, description="Pa")]
Speed = Annotated[float, _quantity("speed"), Field(gt=0, description="m/s")]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True)


class NoseShape(str, enum.Enum):
    CONE = "cone"
    TANGENT_OGIVE = "tangent_ogive"
    BLUNTED_OGIVE = "blunted_ogive"  # spherically blunted tangent ogive
    BLUNTED_CONE = "blunted_cone"  # spherically blunted cone
    HEMISPHERE = "hemisphere"


class Body(_Model):
    """Body of revolution: nose, cylinder, optional conical boattail."""

    nose_shape: NoseShape
    nose_length: Length
    diameter: Length
    cylinder_length: NonNegLength = 0.0
    boattail_length: NonNegLength = 0.0
    base_diameter: Length | None = Field(None, description="m; default: the body diameter")
    bluntness_diameter: NonNegLength = Field(0.0, description="diameter of the spherical nose cap, m")

    @model_validator(mode="after")
    def _consistent(self) -> "Body":
        R = self.diameter / 2
        if self.base_diameter is not None and self.base_diameter > self.diameter:
            raise ValueError(
                f"base_diameter = {self.base_diameter:g} m must not exceed diameter = {self.diameter:g} m"
            )
        if self.base_diameter is not None and self.base_diameter < self.diameter and self.boattail_length == 0:
            raise ValueError("base_diameter < diameter needs boattail_length > 0")
        blunt = self.nose_shape in (NoseShape.BLUNTED_OGIVE, NoseShape.BLUNTED_CONE)
        if blunt and not (0 < self.bluntness_diameter < self.diameter):
            raise ValueError(
                f"bluntness_diameter = {self.bluntness_diameter:g} m must be in (0, diameter = {self.diameter:g}) "
                f"for nose_shape '{self.nose_shape.value}'"
            )
        if not blunt and self.nose_shape != NoseShape.HEMISPHERE and self.bluntness_diameter != 0:
            raise ValueError(
                f"bluntness_diameter = {self.bluntness_diameter:g} m given for a pointed nose "
                f"'{self.nose_shape.value}'; use blunted_ogive or blunted_cone"
            )
        if self.nose_shape == NoseShape.HEMISPHERE and not math.isclose(self.nose_length, R, rel_tol=1e-3):
            raise ValueError(
                f"nose_length = {self.nose_length:g} m: a hemisphere's length is its radius, {R:g} m"
            )
        if blunt and self.nose_length <= self.bluntness_diameter / 2:
            raise ValueError(
                f"nose_length = {self.nose_length:g} m must exceed the cap radius {self.bluntness_diameter / 2:g} m"
            )
        if self.nose_shape in (NoseShape.TANGENT_OGIVE, NoseShape.BLUNTED_OGIVE) and self.nose_length < R * (1 - 1e-9):
            raise ValueError(
                f"nose_length = {self.nose_length:g} m: a (blunted) tangent ogive needs nose_length >= the body "
                f"radius {R:g} m (shorter arcs do not reach the axis)"
            )
        return self


class AirfoilFamily(str, enum.Enum):
    DOUBLE_WEDGE = "double_wedge"
    BICONVEX = "biconvex"
    NACA4 = "naca4"
    HEXAGONAL = "hexagonal"


assert {f.value for f in AirfoilFamily} == set(AIRFOIL_FAMILIES)


class Wing(_Model):
    """Trapezoidal wing (both halves); root chord is the theoretical chord on the centreline."""

    span: Length
    root_chord: Length
    tip_chord: NonNegLength
    sweep_le_deg: Annotated[float, _quantity("angle_deg"), Field(ge=0, lt=85, description="deg")]
    thickness_ratio: float = Field(gt=0, le=0.3, description="t/c")
    airfoil: AirfoilFamily = AirfoilFamily.NACA4
    x_le: NonNegLength = Field(description="x of the root-chord leading edge, m from the nose tip")
    incidence_deg: Annotated[float, _quantity("angle_deg"), Field(ge=-15, le=15, description="deg")] = 0.0

    @model_validator(mode="after")
    def _consistent(self) -> "Wing":
        if self.tip_chord > self.root_chord:
            raise ValueError(f"tip_chord = {self.tip_chord:g} m must not exceed root_chord = {self.root_chord:g} m")
        return self


class FlapGroup(_Model):
    """A symmetric plain trailing-edge flap pair (one on each wing half)."""

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_\-]*$")
    span: Length = Field(description="span of ONE flap (one wing half), m")
    chord: Length
    inboard_station: NonNegLength = Field(description="distance of the inboard edge from the centreline, m")
    deflection_min_deg: Annotated[float, _quantity("angle_deg"), Field(ge=-60, le=0)] = -35.0
    deflection_max_deg: Annotated[float, _quantity("angle_deg"), Field(ge=0, le=60)] = 20.0
    role: Literal["pitch", "lift", "both"] = "both"

    @model_validator(mode="after")
    def _range(self) -> "FlapGroup":
        if self.deflection_min_deg >= self.deflection_max_deg:
            raise ValueError(
                f"deflection_min_deg = {self.deflection_min_deg:g} must be below deflection_max_deg = "
                f"{self.deflection_max_deg:g}"
            )
        return self


class MassProperties(_Model):
    mass: Mass = Field(description="entry mass, kg")
    structural_mass: Mass = Field(description="mass with no usable propellant (the minimum mass), kg")
    propellant_mass: NonNegMass = 0.0
    x_cg: Position
    I_yy: Inertia

    @model_validator(mode="after")
    def _budget(self) -> "MassProperties":
        total = self.structural_mass + self.propellant_mass
        if not math.isclose(total, self.mass, rel_tol=1e-6):
            raise ValueError(
                f"mass = {self.mass:g} kg must equal structural_mass + propellant_mass = {total:g} kg"
            )
        return self


class Engine(_Model):
    """Rocket engine(s) as one: T = mdot Isp g0 + (p_exit - p_atm) A_exit (errata item 8)."""

    isp: Annotated[float, _quantity("time"), Field(gt=0, lt=1000, description="s")]
    mdot_min: MassFlow = 0.0
    mdot_max: MassFlow
    p_exit: Pressure
    A_exit: Area = Field(description="total nozzle exit area, m^2")
    # thrust vector control (the optimiser's moment balance in powered flight, docs/limits.md)
    gimbal_max_deg: Annotated[float, _quantity("angle_deg"), Field(ge=0, le=30)] | None = None
    gimbal_station: Position | None = Field(None, description="gimbal point, m from the nose, aft of x_cg")

    @model_validator(mode="after")
    def _range(self) -> "Engine":
        if not self.mdot_max > self.mdot_min:
            raise ValueError(f"mdot_max = {self.mdot_max:g} kg/s must exceed mdot_min = {self.mdot_min:g} kg/s")
        return self


class Reference(_Model):
    S_ref: Area
    l_ref: Length
    x_ref: Position | None = Field(None, description="moment reference, m from the nose; default x_cg")


class Landing(_Model):
    """The landing condition the envelope problems end in."""

    speed: Speed
    flight_path_angle_deg: Annotated[float, _quantity("angle_deg"), Field(ge=-90, le=0)] | None = None


class MachBands(_Model):
    """Regime band edges (Mach).  In each band the builder blends the neighbouring regimes' methods with
    C2 weights (see ``aerokit.blending``); outside the bands exactly one regime applies."""

    subsonic_transonic: tuple[float, float] = (0.75, 0.9)
    transonic_supersonic: tuple[float, float] = (1.1, 1.3)
    supersonic_hypersonic: tuple[float, float] = (4.0, 6.0)

    @model_validator(mode="after")
    def _ordered(self) -> "MachBands":
        edges = [*self.subsonic_transonic, *self.transonic_supersonic, *self.supersonic_hypersonic]
        if any(b <= a for a, b in zip(edges, edges[1:])) or edges[0] <= 0:
            raise ValueError(f"Mach band edges must be positive and strictly increasing, got {edges}")
        return self


class AlphaBand(_Model):
    """|alpha| band (deg) over which the attached-flow build-up hands over to the high-alpha method."""

    start_deg: float = Field(15.0, gt=0, lt=90)
    end_deg: float = Field(35.0, gt=0, le=90)

    @model_validator(mode="after")
    def _ordered(self) -> "AlphaBand":
        if self.end_deg <= self.start_deg:
            raise ValueError(f"alpha band end_deg = {self.end_deg:g} must exceed start_deg = {self.start_deg:g}")
        return self


class AeroSettings(_Model):
    """Per-vehicle choices for the build-up: explicit methods, band edges, reference condition."""

    methods: dict[str, str] = Field(
        default_factory=dict, description="'component.regime' (or 'component') -> method name"
    )
    mach_bands: MachBands = MachBands()
    alpha_band: AlphaBand = AlphaBand()
    condition: FlightCondition = FlightCondition()


#: vehicle names become file names (``<name>.npz``, ``<name>-envelope.sqlite``, report folders): one path
#: component of lowercase letters, digits, '.', '_', '-' (no separator, no '..', no leading dot or dash),
#: lowercase so that names cannot collide on case-insensitive file systems
NAME_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,63}$"
_NAME = re.compile(NAME_PATTERN)


def _safe_name(name: str) -> str:
    if not _NAME.match(name) or ".." in name:
        raise ValueError(
            f"{name!r} is not a safe vehicle name: allowed are 1-64 lowercase letters, digits, '.', '_' "
            f"and '-', starting with a letter or digit, without '..' (pattern {NAME_PATTERN}); it names output files"
        )
    return name


class Vehicle(_Model):
    name: Annotated[str, AfterValidator(_safe_name)]
    description: str = ""
    allow_unusual: StrictBool = Field(
        False, description="accept quantities outside the plausibility ranges (aerokit.plausibility) with a warning"
    )
    body: Body
    wing: Wing | None = None
    flaps: tuple[FlapGroup, ...] = ()
    mass: MassProperties
    engine: Engine | None = None
    reference: Reference
    landing: Landing
    aero: AeroSettings = AeroSettings()
    surfaces: tuple[Surface, ...] = ()
    limits: VehicleLimits = Field(default_factory=Limits, description="[limits]; last: defaults use the fields above")

    @model_validator(mode="after")
    def _surface_names(self) -> "Vehicle":
        names = [s.name for s in self.surfaces]
        if len(set(names)) != len(names):
            raise ValueError(f"surface names must be unique, got {names}")
        return self

    @model_validator(mode="before")
    @classmethod
    def _glider_structural_mass(cls, data: Any) -> Any:
        """An unpowered vehicle (no [engine]) carrying no propellant may omit mass.structural_mass: it is
        the mass.  (Filled in before validation, so the dump and the hash are those of the explicit file.)"""
        if isinstance(data, dict) and data.get("engine") is None and isinstance(data.get("mass"), dict):
            m = data["mass"]
            if "structural_mass" not in m and "mass" in m and not m.get("propellant_mass"):
                data = {**data, "mass": {**m, "structural_mass": m["mass"]}}
        return data

    @model_validator(mode="after")
    def _consistent(self) -> "Vehicle":
        L = self.body.nose_length + self.body.cylinder_length + self.body.boattail_length
        if not (0 < self.mass.x_cg < L):
            raise ValueError(f"mass.x_cg = {self.mass.x_cg:g} m must lie on the body, in (0, {L:g}) m")
        if self.reference.x_ref is not None and not (0 <= self.reference.x_ref <= L):
            raise ValueError(f"reference.x_ref = {self.reference.x_ref:g} m must lie in [0, {L:g}] m")
        g = self.engine.gimbal_station if self.engine is not None else None
        if g is not None and not (self.mass.x_cg < g <= L):
            raise ValueError(f"engine.gimbal_station = {g:g} m must lie aft of mass.x_cg = {self.mass.x_cg:g} m, "
                             f"on the body (<= {L:g} m)")
        if self.wing is not None:
            w = self.wing
            if w.span <= self.body.diameter:
                raise ValueError(f"wing.span = {w.span:g} m must exceed body.diameter = {self.body.diameter:g} m")
            if w.x_le + w.root_chord > L * 1.05:
                raise ValueError(
                    f"wing.x_le + wing.root_chord = {w.x_le + w.root_chord:g} m lies behind the body base ({L:g} m)"
                )
        names = [f.name for f in self.flaps]
        if len(set(names)) != len(names):
            raise ValueError(f"flap group names must be unique, got {names}")
        if self.flaps and self.wing is None:
            raise ValueError("flaps need a wing")
        for i, f in enumerate(self.flaps):
            w = self.wing
            semi = w.span / 2
            outboard = f.inboard_station + f.span
            if outboard > semi + 1e-9:
                raise ValueError(
                    f"flaps[{i}] '{f.name}': inboard_station + span = {outboard:g} m lies outside the "
                    f"semi-span {semi:g} m (allowed: inboard_station + span <= {semi:g} m)"
                )
            for j, other in enumerate(self.flaps[:i]):
                lo, hi = max(f.inboard_station, other.inboard_station), min(outboard, other.inboard_station + other.span)
                if hi - lo > 1e-9:
                    raise ValueError(
                        f"flaps[{i}] '{f.name}' spans {f.inboard_station:g}..{outboard:g} m and overlaps flaps[{j}] "
                        f"'{other.name}' ({other.inboard_station:g}..{other.inboard_station + other.span:g} m)"
                    )
            local = float(self.geometry.wing.chord_at(outboard))
            if not f.chord < local:
                raise ValueError(
                    f"flaps[{i}] '{f.name}': chord = {f.chord:g} m must be less than the local wing chord "
                    f"{local:g} m at its outboard edge (y = {outboard:g} m)"
                )
        return self

    @model_validator(mode="after")
    def _plausible(self) -> "Vehicle":
        found = plausibility.problems(self)
        if found and not self.allow_unusual:
            raise ValueError("\n".join(found + ["(a deliberate study may set allow_unusual = true in the vehicle "
                                                 "file to accept these with a warning)"]))
        for p in found:
            warnings.warn(UnusualVehicleWarning(f"vehicle '{self.name}' (allow_unusual = true): {p}"), stacklevel=2)
        return self

    # ---------------------------------------------------------------- derived, computed once
    @cached_property
    def geometry(self) -> "VehicleGeometry":
        return VehicleGeometry(self)

    @property
    def x_ref(self) -> float:
        """Moment reference point, m from the nose (default: the centre of gravity)."""
        return self.reference.x_ref if self.reference.x_ref is not None else self.mass.x_cg

    @cached_property
    def hash(self) -> str:
        """SHA-256 of the canonical JSON of the validated vehicle (what a table was computed for)."""
        # allow_unusual changes what is accepted, not the vehicle: it is left out
        dump = self.model_dump(mode="json", exclude={"allow_unusual"})
        text = json.dumps(dump, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def flap_range_deg(self) -> tuple[float, float]:
        if not self.flaps:
            return (0.0, 0.0)
        return (min(f.deflection_min_deg for f in self.flaps), max(f.deflection_max_deg for f in self.flaps))

    def summary(self) -> dict[str, Any]:
        """Derived geometry for reports and ``aerokit vehicle``."""
        g = self.geometry
        out: dict[str, Any] = {"name": self.name, "hash": self.hash[:16], "body": g.body.summary()}
        if g.wing is not None:
            out["wing"] = g.wing.summary()
        out["flaps"] = {f.name: {"area_both_m2": 2 * f.span * f.chord, "outboard_station_m": f.inboard_station + f.span}
                        for f in self.flaps}
        out["reference"] = {"S_ref_m2": self.reference.S_ref, "l_ref_m": self.reference.l_ref, "x_ref_m": self.x_ref}
        out["mass"] = self.mass.model_dump()
        if self.engine is not None:
            out["engine"] = self.engine.model_dump()
        return out


# ------------------------------------------------------------------------------------------- loading

BUILTIN = ("shuttle", "ariane-lfbb", "ariane-lfbb-thesis")


def builtin_vehicles() -> tuple[str, ...]:
    return BUILTIN


def _format_validation_error(source: str, err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"]) or "(top level)"
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        value = e.get("input")
        if e["type"] == "extra_forbidden":
            lines.append(f"  {loc}: unknown key (value {value!r}); check the spelling against the documented fields")
        elif e["type"] == "missing" and loc == "mass.structural_mass":
            lines.append(f"  {loc}: {msg} (the mass without usable propellant; optional only for a vehicle with "
                         f"no [engine] and no propellant_mass)")
        elif isinstance(value, (int, float, str)) and not isinstance(value, bool) and e["type"] not in ("value_error", "assertion_error"):
            lines.append(f"  {loc} = {value!r}: {msg}")
        elif e["type"] == "value_error" and not e["loc"]:  # vehicle-level checks: one problem a line
            lines.extend(f"  {line}" for line in msg.splitlines())
        else:
            lines.append(f"  {loc}: {msg}")
    count = sum(1 for line in lines if not line.startswith("  (a deliberate"))
    return "\n".join([f"vehicle {source}: {count} problem(s)", *lines])


def _read_text(path: Path, source: str) -> str:
    """A vehicle file's text; a missing, unreadable or non-UTF-8 file is one VehicleError line."""
    if not path.is_file():
        raise VehicleError(
            f"vehicle {source!r}: no such built-in vehicle or file; built-in vehicles: {', '.join(BUILTIN)}"
        )
    try:
        return path.read_bytes().decode("utf-8")
    except OSError as err:
        raise VehicleError(f"vehicle {source!r}: cannot read the file: {err.strerror or err}") from None
    except UnicodeDecodeError as err:
        raise VehicleError(
            f"vehicle {source!r}: not a UTF-8 text file (byte 0x{err.object[err.start]:02x} at offset {err.start}); "
            f"a vehicle file is TOML, which must be UTF-8"
        ) from None


def vehicle_from_dict(data: dict[str, Any], source: str = "<dict>") -> Vehicle:
    try:
        return Vehicle.model_validate(data)
    except ValidationError as err:
        raise VehicleError(_format_validation_error(source, err)) from None


def load_vehicle(name_or_path: str | Path) -> Vehicle:
    """A vehicle by built-in name (``shuttle``, ``ariane-lfbb``, ``ariane-lfbb-thesis``) or TOML path; a Vehicle
    is returned as is, anything else refused by name (``resolve_vehicle``: the one resolver every API uses)."""
    if isinstance(name_or_path, Vehicle):
        return name_or_path
    if not isinstance(name_or_path, (str, Path)):
        raise VehicleError(f"vehicle = {name_or_path!r}: expected a built-in name, a TOML path or an aerokit.Vehicle")
    text: str
    source = str(name_or_path)
    if isinstance(name_or_path, str) and name_or_path in BUILTIN:
        text = resources.files("aerokit.vehicles").joinpath(f"{name_or_path}.toml").read_text()
        source = f"'{name_or_path}' (built-in)"
    else:
        text = _read_text(Path(name_or_path), source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise VehicleError(f"vehicle {source}: not valid TOML: {err}") from None
    return vehicle_from_dict(data, source)


resolve_vehicle = load_vehicle

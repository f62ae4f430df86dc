"""Write docs/vehicle-schema.md from the pydantic models: ``python docs/gen_schema.py > docs/vehicle-schema.md``.

The page is the vehicle file as the validator sees it: starting from ``aerokit.Vehicle`` the model tree
is walked (every field whose type holds a pydantic model -- a table, an array of tables, one of several
kinds -- becomes a section), so a sub-model added to the vehicle appears here on the next run, and
``tests/test_docs.py`` fails until the committed page is regenerated.  Per field:

* **unit**: the SI unit the value is stored in; for a field that converts strings with units, the
  dimension its converter names (``aerokit.units.UNITS``) and the spellings it accepts; else the
  unit its description gives, ``deg`` for ``*_deg`` fields, ``-`` for pure numbers;
* **range**: the field's constraints (``gt``/``ge``/``lt``/``le``, patterns, choices), or the interval a
  range-checking validator states (its closure's ``interval`` and ``unit``, as ``aerokit.limits`` has);
* **default**: the model default; when the model's module defines ``kind_defaults(powered)``, the
  defaults a glider (no ``[engine]``) and a powered vehicle get;
* **meaning**: the field's description, or the line ``DESCRIPTIONS`` below gives for a field whose
  model has none (the test refuses a field with neither, and an entry for a field that is gone).

Rules across several fields (ordering, budgets, plausibility) are not field constraints: the model
docstrings and ``aerokit.plausibility`` state them; a bad file is refused with one line per problem.
"""

from __future__ import annotations

import enum
import inspect
import sys
import types
import typing
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

import aerokit
from aerokit.units import UNITS
from aerokit.vehicle import NAME_PATTERN

#: meanings of the fields whose model gives no description ("Model.field" -> text)
DESCRIPTIONS = {
    "Vehicle.name": f"names the output files (pattern `{NAME_PATTERN}`, no `..`)",
    "Vehicle.description": "free text, for reports",
    "Vehicle.body": "the body of revolution (required)",
    "Vehicle.wing": "trapezoidal wing; none for a wingless body",
    "Vehicle.flaps": "flap groups (need a wing); each deflects as one control",
    "Vehicle.mass": "mass properties (required)",
    "Vehicle.engine": "rocket engine; none for a glider",
    "Vehicle.reference": "reference area, length and moment point of the coefficients (required)",
    "Vehicle.landing": "the condition the envelope problems end in (required)",
    "Vehicle.aero": "choices of the aerodynamic build-up",
    "Vehicle.surfaces": "drag-only parts: fins, body flaps, pods (`kind` tells which)",
    "Body.nose_shape": "nose contour",
    "Body.nose_length": "nose length, tip to the cylinder",
    "Body.diameter": "body (cylinder) diameter",
    "Body.cylinder_length": "length of the cylindrical part",
    "Body.boattail_length": "length of the conical boattail (0: none)",
    "Body.base_diameter": "diameter of the base (less than diameter: needs a boattail)",
    "Wing.span": "span tip to tip, through the body",
    "Wing.root_chord": "theoretical chord on the centre line",
    "Wing.tip_chord": "tip chord (0: pointed tip)",
    "Wing.sweep_le_deg": "leading-edge sweep",
    "Wing.thickness_ratio": "maximum thickness / chord",
    "Wing.airfoil": "airfoil family of the thickness distribution",
    "Wing.incidence_deg": "wing incidence relative to the body axis",
    "FlapGroup.name": "the group's name (table axes, `rule=` of aerokit.trim, JSBSim inputs)",
    "FlapGroup.chord": "flap chord",
    "FlapGroup.deflection_min_deg": "most trailing-edge-up deflection",
    "FlapGroup.deflection_max_deg": "most trailing-edge-down deflection",
    "FlapGroup.role": "what the group is for (pitch control, lift, both)",
    "MassProperties.propellant_mass": "usable propellant at the start of the envelope problems",
    "MassProperties.x_cg": "centre of gravity",
    "MassProperties.I_yy": "pitch moment of inertia about the centre of gravity",
    "Engine.isp": "vacuum specific impulse",
    "Engine.mdot_min": "least propellant flow while burning",
    "Engine.mdot_max": "most propellant flow",
    "Engine.p_exit": "nozzle exit pressure",
    "Engine.gimbal_max_deg": "largest engine gimbal angle (thrust vector control; the powered moment balance of trim)",
    "Reference.S_ref": "reference area of the coefficients",
    "Reference.l_ref": "reference length of the pitching moment",
    "Landing.speed": "speed at touchdown",
    "Landing.flight_path_angle_deg": "flight-path angle at touchdown (none: free; -90 is straight down)",
    "MachBands.subsonic_transonic": "Mach band blending subsonic into transonic methods",
    "MachBands.transonic_supersonic": "Mach band blending transonic into supersonic methods",
    "MachBands.supersonic_hypersonic": "Mach band blending supersonic into hypersonic methods",
    "AlphaBand.start_deg": "|alpha| where the high-alpha method starts to weigh in",
    "AlphaBand.end_deg": "|alpha| from which the high-alpha method alone applies",
    "AeroSettings.mach_bands": "regime band edges (Mach)",
    "AeroSettings.alpha_band": "attached-flow to high-alpha hand-over band",
    "AeroSettings.condition": "reference flight condition of the table (Reynolds numbers)",
    "FlightCondition.critical_reynolds": None,
    "Fin.kind": "this part is a fin",
    "Fin.name": "the part's name (unique among the surfaces)",
    "Fin.root_chord": "chord at the root on the body",
    "Fin.tip_chord": "tip chord (0: pointed)",
    "Fin.height": "span from the root on the body to the tip",
    "Fin.sweep_le_deg": "leading-edge sweep",
    "Fin.thickness_ratio": "maximum thickness / chord",
    "Fin.airfoil": "airfoil family",
    "Fin.x_le": "root leading edge, from the nose tip",
    "BodyFlap.kind": "this part is a body flap",
    "BodyFlap.name": "the part's name (unique among the surfaces)",
    "BodyFlap.span": "span",
    "BodyFlap.chord": "chord, hinge to trailing edge",
    "BodyFlap.trailing_edge_thickness": "thickness of the blunt trailing edge",
    "BodyFlap.x_le": "hinge line, from the nose tip",
    "Pod.kind": "this part is a pod",
    "Pod.name": "the part's name (unique among the surfaces)",
    "Pod.length": "length of one pod",
    "Pod.diameter": "maximum diameter of one pod",
    "Pod.base_diameter": "diameter of the blunt base (0: closed)",
    "Pod.count": "how many identical pods",
    "Vehicle.limits": ('what the vehicle may fly (docs/limits.md): each limit a number, a string with a unit, or '
                       '"off"; left out, the default of its kind (glider or powered)'),
    "Limits.dynamic_pressure_max": "most dynamic pressure rho V^2 / 2 (air-relative speed)",
    "Limits.alpha_min_deg": "least angle of attack flown (alpha wrapped to (-180, 180] deg)",
    "Limits.alpha_max_deg": "most angle of attack flown",
    "Limits.glide_slope_min_deg": "glide-slope cone: no ground contact before touchdown, h >= tan(angle) x distance",
    "Limits.touchdown_gamma_min_deg": "window on the flight-path angle at touchdown, lower edge",
    "Limits.touchdown_gamma_max_deg": "window on the flight-path angle at touchdown, upper edge",
    "Limits.touchdown_alpha_min_deg": "window on the angle of attack at touchdown, lower edge",
    "Limits.touchdown_alpha_max_deg": "window on the angle of attack at touchdown, upper edge",
}
DESCRIPTIONS = {k: v for k, v in DESCRIPTIONS.items() if v is not None}

#: defaults a model default does not show: filled in by a validator of an enclosing model
DEFAULT_NOTES = {
    "MassProperties.structural_mass": "**required**, except for a glider (no `[engine]`, no propellant): `mass`",
}

#: SI unit of each dimension of aerokit.units (the first spelling of each is the SI one)
_SI = {dim: (next(iter(spellings)) or "-") for dim, spellings in UNITS.items()}


# ------------------------------------------------------------------------------ reading a field

def _unwrap(annotation) -> tuple[Any, list]:
    """(the annotation without Annotated and None, the metadata found on the way)."""
    found: list = []
    while True:
        origin = typing.get_origin(annotation)
        if origin is Annotated:
            annotation, *extra = typing.get_args(annotation)
            for item in extra:
                found += [item, *getattr(item, "metadata", [])]
        elif origin in (Union, types.UnionType):
            rest = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(rest) != 1:
                return annotation, found
            annotation = rest[0]
        else:
            return annotation, found


def _metadata(field) -> tuple[Any, list]:
    inner, found = _unwrap(field.annotation)
    return inner, [*field.metadata, *found]


def _validators(metadata) -> list:
    return [m.func for m in metadata if callable(getattr(m, "func", None))]


def _dimension(metadata) -> str | None:
    """The aerokit.units dimension a field's converter names (closure variable or constant)."""
    for func in _validators(metadata):
        names = [*inspect.getclosurevars(func).nonlocals.values(), *func.__code__.co_consts]
        for value in names:
            if isinstance(value, str) and value in UNITS and value != "dimensionless":
                return value
    return None


def _stated(metadata) -> tuple[str | None, str | None]:
    """(interval, unit) a range-checking validator states: its closure's ``interval`` and ``unit``."""
    for func in _validators(metadata):
        nonlocals = inspect.getclosurevars(func).nonlocals
        if isinstance(nonlocals.get("interval"), str):
            unit = nonlocals.get("unit")
            return nonlocals["interval"], unit if isinstance(unit, str) else None
    return None, None


def _number(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _range(inner, metadata) -> str:
    lower = next((("(" if hasattr(m, "gt") else "[", m.gt if hasattr(m, "gt") else m.ge)
                  for m in metadata if hasattr(m, "gt") or hasattr(m, "ge")), None)
    upper = next(((")" if hasattr(m, "lt") else "]", m.lt if hasattr(m, "lt") else m.le)
                  for m in metadata if hasattr(m, "lt") or hasattr(m, "le")), None)
    parts = []
    if lower and upper:
        parts.append(f"{lower[0]}{_number(lower[1])}, {_number(upper[1])}{upper[0]}")
    elif lower:
        parts.append(f"{'>' if lower[0] == '(' else '>='} {_number(lower[1])}")
    elif upper:
        parts.append(f"{'<' if upper[0] == ')' else '<='} {_number(upper[1])}")
    parts += [f"pattern `{m.pattern}`" for m in metadata if isinstance(getattr(m, "pattern", None), str)]
    if isinstance(inner, type) and issubclass(inner, enum.Enum):
        parts.append("one of " + ", ".join(f"`{e.value}`" for e in inner))
    elif typing.get_origin(inner) is Literal:
        parts.append("one of " + ", ".join(f"`{v}`" for v in typing.get_args(inner)))
    interval, unit = _stated(metadata)
    if interval:
        parts.append(interval if unit is None or unit.startswith("(") else f"{interval} {unit}")
    return "; ".join(parts) or "-"


def _type_name(inner, dimension) -> str:
    if dimension:
        return 'number or "value unit"'
    if isinstance(inner, type) and issubclass(inner, BaseModel):
        return "table"
    if isinstance(inner, type) and issubclass(inner, enum.Enum) or typing.get_origin(inner) is Literal:
        return "string"
    origin, args = typing.get_origin(inner), typing.get_args(inner)
    if origin is tuple and args[-1:] == (Ellipsis,):
        return "array of tables" if _models(args[0]) else "array"
    if origin is tuple:
        return "[" + ", ".join(_type_name(_unwrap(a)[0], None) for a in args) + "]"
    if origin is dict:
        return f"table of {_type_name(args[1], None)}s"
    if _models(inner):
        return "table (one of several kinds)"
    return {float: "number", int: "integer", str: "string", bool: "true / false"}.get(inner, str(inner))


def _unit(name, field, dimension, metadata) -> str:
    if dimension:
        return _SI[dimension]
    stated = _stated(metadata)[1]
    if stated and not stated.startswith("("):
        return stated
    desc = (field.description or "").strip()
    known = set(_SI.values()) | {"t/c", "1/m"}
    tail = desc.rsplit(",", 1)[-1].strip().split(";")[0].strip()
    if desc in known or tail in known:
        return desc if desc in known else tail
    return "deg" if name.endswith("_deg") else "-"


def _value(x) -> str:
    if isinstance(x, enum.Enum):
        return _value(x.value)
    if isinstance(x, bool):
        return f"`{str(x).lower()}`"
    if isinstance(x, BaseModel):
        return "its defaults"
    if x is None:
        return "none"
    if isinstance(x, (tuple, list, dict)) and not x:
        return "empty"
    if isinstance(x, tuple):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    if isinstance(x, str):
        return f'`"{x}"`' if x else '`""`'
    return f"`{_number(x)}`"


def _default(model, name, field) -> str:
    if f"{model.__name__}.{name}" in DEFAULT_NOTES:
        return DEFAULT_NOTES[f"{model.__name__}.{name}"]
    kinds = getattr(sys.modules[model.__module__], "kind_defaults", None)
    if callable(kinds):
        glider, powered = kinds(False).get(name, field.default), kinds(True).get(name, field.default)
        if glider != field.default or powered != field.default:
            return f"glider {_value(glider)}, powered {_value(powered)}"
    if field.is_required():
        return "**required**"
    if field.default_factory is not None:
        return _value(field.default_factory())
    return _value(None if field.default is PydanticUndefined else field.default)


def description(model, name, field, unit: str) -> str | None:
    """The field's meaning: DESCRIPTIONS' line and the field's own description (less a bare unit)."""
    own = (field.description or "").strip()
    for affix in (f", {unit}", f"; {unit}"):
        own = own[: -len(affix)] if own.endswith(affix) else own
    own = own[len(unit) + 2:] if own.startswith(f"{unit}; ") else own
    own = "" if own in (unit, *_SI.values()) else own
    parts = [p for p in (DESCRIPTIONS.get(f"{model.__name__}.{name}"), own) if p]
    return "; ".join(parts) or None


def row(model, name, field) -> list[str]:
    inner, metadata = _metadata(field)
    dim = _dimension(metadata)
    unit = _unit(name, field, dim, metadata)
    others = ", ".join(f"`{u}`" for u in UNITS[dim] if u and u != unit) if dim else ""
    return [f"`{name}`", _type_name(inner, dim), unit + (f" (or {others})" if others else ""), _range(inner, metadata),
            _default(model, name, field), description(model, name, field, unit) or "**undocumented**"]


# ------------------------------------------------------------------------------ the model tree

def _models(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation holds (through Annotated, unions, tuples, dicts)."""
    annotation, _ = _unwrap(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for a in typing.get_args(annotation) if a is not Ellipsis for m in _models(a)]


def sections(model=aerokit.Vehicle, key: str = "", array: bool = False) -> list[tuple[str, type[BaseModel]]]:
    """(TOML header, model) of every table of a vehicle file, depth first in field order."""
    header = "top level" if not key else (f"[[{key}]]" if array else f"[{key}]")
    out = [(header, model)]
    for name, field in model.model_fields.items():
        inner, _ = _unwrap(field.annotation)
        is_array = typing.get_origin(inner) is tuple and typing.get_args(inner)[-1:] == (Ellipsis,)
        found = _models(inner)
        path = f"{key}.{name}" if key else name
        for sub in found:
            kind = sub.model_fields.get("kind")
            if len(found) > 1 and kind is not None and typing.get_origin(_unwrap(kind.annotation)[0]) is Literal:
                literal = typing.get_args(_unwrap(kind.annotation)[0])[0]
                for head, m in sections(sub, path, is_array):
                    out.append((f'{head} with kind = "{literal}"' if m is sub else head, m))
            else:
                out += sections(sub, path, is_array)
    return out


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _doc(model) -> str:
    """The model's own docstring (not one inherited from pydantic), its first paragraph, and the
    docstrings of its model validators (rules across fields, defaults filled in)."""
    own = inspect.cleandoc(model.__dict__.get("__doc__") or "")
    texts = [" ".join(own.split("\n\n")[0].split())] if own else []
    for name, decorator in model.__pydantic_decorators__.model_validators.items():
        doc = inspect.getdoc(decorator.func)
        if doc:
            texts.append("Rule: " + " ".join(doc.split()))
    return "\n\n".join(texts)


def main(out=sys.stdout) -> None:
    w = out.write
    w("# Vehicle file schema\n\n")
    w("<!-- Generated by docs/gen_schema.py from the pydantic models; do not edit by hand. "
      "Regenerate: `python docs/gen_schema.py > docs/vehicle-schema.md`. -->\n\n")
    w("A vehicle file is TOML (UTF-8), loaded with `aerokit.load_vehicle(path)`; `aerokit vehicle FILE` prints "
      "what it derives from it and refuses a bad file with one line per problem (field, value, allowed range).  "
      "Numbers are in the unit the *unit* column names (SI); a field of type *number or \"value unit\"* also "
      "takes a string with any unit its column lists (`span = \"78 ft\"`, `speed = \"250 kn\"`), converted "
      "with the exact factors of `aerokit/units.py` (NIST SP 811).  Angles are degrees in fields named `*_deg`.  Unknown keys are refused (spelling "
      "mistakes do not pass silently).  Beyond each field's range, combinations must be physically plausible "
      "(`aerokit/plausibility.py`: wing loading, thrust/weight, areas, inertia, landing speed, ...) unless the "
      "file sets `allow_unusual = true`.  docs/walkthrough.md writes one file from scratch.\n\n")
    w("Intervals: `(a, b]` excludes a and includes b.  Defaults: **required** fields have none.\n\n")
    for header, model in sections():
        w(f"## {header} -- `{model.__name__}`\n\n")
        doc = _doc(model)
        if doc:
            w(doc + "\n\n")
        w("| key | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n")
        for name, field in model.model_fields.items():
            w("| " + " | ".join(_cell(c) for c in row(model, name, field)) + " |\n")
        w("\n")


if __name__ == "__main__":
    main()

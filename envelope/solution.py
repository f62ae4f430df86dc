"""The result of one downrange problem, as the solver, the store and the envelope see it.

``status`` is one of:

* ``"converged"`` -- IPOPT converged and the solution was verified (see ``verification``);
* ``"infeasible"`` -- the entry state cannot reach the landing condition: a physical pre-check says why
  (``reason``), or IPOPT proved local infeasibility;
* ``"failed"`` -- the solver did not converge for another reason (``reason`` says which).

No field holds NaN or Inf: an absent number is ``None``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

STATUSES = ("converged", "infeasible", "failed")
#: the numbers of the flown trajectory a Solution records (envelope.downrange.path_limits.flown)
FLOWN = ("peak_load_factor", "peak_dynamic_pressure", "peak_heat_rate", "alpha_min_deg", "alpha_max_deg",
         "propellant_left", "touchdown_attitude_deg", "touchdown_gamma_deg")


def _clean(x: Any) -> Any:
    """JSON-able copy with non-finite floats replaced by None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


@dataclass(repr=False)
class Solution:
    vehicle: str
    v0: float
    gamma0_deg: float
    h0: float
    objective: str  # "max" | "min"
    status: str
    reason: str = ""
    downrange_deg: float | None = None
    tf: float | None = None
    final_mass: float | None = None
    propellant_used: float | None = None
    iterations: int = 0
    build_seconds: float = 0.0
    solve_seconds: float = 0.0
    vehicle_hash: str = ""
    table_hash: str = ""
    planet_radius: float = 6.36e6
    model: str = ""
    #: what the dense replay of the controls flew (issue 13 item 4; envelope.downrange.path_limits.flown):
    #: peak sensed load factor [g0], dynamic pressure [Pa], Sutton-Graves stagnation heat rate [W/m^2],
    #: the angle-of-attack range [deg], the propellant left [kg], the touchdown pitch attitude above the
    #: local horizontal and flight-path angle [deg]
    peak_load_factor: float | None = None
    peak_dynamic_pressure: float | None = None
    peak_heat_rate: float | None = None
    alpha_min_deg: float | None = None
    alpha_max_deg: float | None = None
    propellant_left: float | None = None
    touchdown_attitude_deg: float | None = None
    touchdown_gamma_deg: float | None = None
    #: the vehicle's limits within their tolerance of the bound on the replay (``verification["limits"]``)
    active_limits: list[str] = field(default_factory=list)
    active_bounds: list[str] = field(default_factory=list)
    verification: dict[str, Any] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    #: node values of the optimal trajectory: "t", state names, control names (1-D arrays)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"Solution.status = {self.status!r}; allowed: {', '.join(STATUSES)}")
        if self.objective not in ("max", "min"):
            raise ValueError(f"Solution.objective = {self.objective!r}; allowed: max, min")
        for name in FLOWN + ("downrange_deg", "tf", "final_mass", "propellant_used"):
            v = getattr(self, name)
            if v is not None and not math.isfinite(v):
                setattr(self, name, None)

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def verified(self) -> bool:
        return bool(self.verification.get("passed", False))

    @property
    def downrange_km(self) -> float | None:
        if self.downrange_deg is None:
            return None
        return math.radians(self.downrange_deg) * self.planet_radius / 1000.0

    @property
    def settings_hash(self) -> str:
        """Short digest of the solver settings (two rows of one entry state and vehicle differ by it)."""
        text = json.dumps(_clean(self.settings), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def __repr__(self) -> str:
        """One line: vehicle, entry state, objective, status and the answer (not the arrays)."""
        answer = "" if self.downrange_km is None else f", downrange {self.downrange_km:.4g} km"
        tf = "" if self.tf is None else f", tf {self.tf:.4g} s"
        return (f"Solution({self.vehicle!r}, v0={self.v0:g} m/s, gamma0={self.gamma0_deg:g} deg, "
                f"h0={self.h0:g} m, {self.objective}: {self.status}{answer}{tf})")

    @property
    def trajectory(self):
        """The optimal trajectory at the collocation nodes as an :class:`envelope.simulate.Trajectory`-like view."""
        from envelope.simulate import Trajectory

        t = self.arrays.get("t", np.zeros(0))
        ctrl_names = set(self.settings.get("control_names", ()))
        states = {k: v for k, v in self.arrays.items() if k != "t" and k not in ctrl_names}
        controls = {k: v for k, v in self.arrays.items() if k in ctrl_names}
        return Trajectory(t=t, states=states, controls=controls, outputs={}, model=self.model, status=self.status,
                          message=self.reason, event_times={}, vehicle_name=self.vehicle)

    # ------------------------------------------------------------------ serialisation (no pickle)
    def metadata(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("arrays")
        return _clean(d)

    def arrays_blob(self) -> bytes:
        buf = io.BytesIO()
        np.savez_compressed(buf, **{k: np.asarray(v, dtype=float) for k, v in self.arrays.items()})
        return buf.getvalue()

    @classmethod
    def from_parts(cls, meta: dict[str, Any], blob: bytes | None) -> "Solution":
        """The Solution of ``metadata()`` and ``arrays_blob()``.  Fields this version does not know are
        ignored; a field of the wrong type or a damaged blob raises ValueError naming it."""
        if not isinstance(meta, dict):
            raise ValueError(f"metadata is a {type(meta).__name__}, not an object")
        known = {f.name for f in fields(cls)} - {"arrays"}
        doc = {k: v for k, v in meta.items() if k in known}
        for name in ("vehicle", "objective", "status", "reason", "vehicle_hash", "table_hash", "model"):
            if name in doc and not isinstance(doc[name], str):
                raise ValueError(f"metadata field {name} = {doc[name]!r} is not text")
        for name in ("v0", "gamma0_deg", "h0", "planet_radius", "build_seconds", "solve_seconds"):
            if name in doc:
                doc[name] = _finite(name, doc[name])
        for name in FLOWN:
            if doc.get(name) is not None:
                doc[name] = _finite(name, doc[name])
        for name in ("verification", "settings"):
            if name in doc and not isinstance(doc[name], dict):
                raise ValueError(f"metadata field {name} is not an object")
        arrays = _arrays_of(blob)
        try:
            return cls(**doc, arrays=arrays)
        except TypeError as err:  # a required field missing
            raise ValueError(f"metadata: {err}") from None

    def to_json(self) -> str:
        return json.dumps(self.metadata())


def _finite(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"metadata field {name} = {value!r} is not a finite number")
    return float(value)


def _arrays_of(blob: bytes | None) -> dict[str, np.ndarray]:
    """The node arrays of an ``arrays_blob`` (npz, no pickle); ValueError when it cannot be read."""
    if not blob:
        return {}
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as z:
            return {k: np.asarray(z[k], dtype=float) for k in z.files}
    except Exception as err:  # zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError: all "damaged"
        raise ValueError(f"trajectory blob is damaged ({type(err).__name__}: {err})") from None

"""Flow points handed to component methods, and the reference flight condition of a table.

A :class:`Flow` is a flat set of N points (1-D arrays): the builder ravels its Mach x alpha x
deflection grid, evaluates each method on the points of its regime, and reshapes the result.  Methods
therefore never loop over points and never see the grid's shape.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

#: ratio of specific heats of air (perfect gas), used by every compressibility correction
GAMMA_AIR = 1.4


class FlightCondition(BaseModel):
    """The reference condition at which a coefficient table is computed.

    Tables are functions of (Mach, alpha, deflection) only.  The Reynolds number enters through skin
    friction; the thesis (sec. 2.3, 4.1) fixes it by assuming fully developed turbulent flow beyond a
    transition at the critical Reynolds number 1e6.  We make both numbers explicit, overridable and
    recorded in the table's provenance:

    * ``reynolds_per_meter`` -- unit Reynolds number V/nu of the reference condition (default 1e6 per
      metre, so that transition at Re_cr = 1e6 sits 1 m behind the nose: turbulent over almost the whole
      vehicle, as the thesis assumes);
    * ``critical_reynolds`` -- transition Reynolds number (thesis 4.1: 1e6 for bodies of revolution);
    * ``wall_temperature_ratio`` is not modelled (adiabatic wall, thesis 2.3).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    reynolds_per_meter: float = Field(1.0e6, gt=1e3, lt=1e10, description="unit Reynolds number, 1/m")
    critical_reynolds: float = Field(1.0e6, gt=1e3, lt=1e9, description="transition Reynolds number")


@dataclass
class Flow:
    """N flow points.

    ``mach``      Mach number the method should use (the builder may clamp it into the method's validity)
    ``mach_free`` the true free-stream Mach number of each point
    ``alpha``     angle of attack, rad
    ``delta``     flap deflection per flap group name, rad (trailing edge down positive)
    ``condition`` the table's reference :class:`FlightCondition`
    """

    mach: np.ndarray
    alpha: np.ndarray
    delta: dict[str, np.ndarray] = field(default_factory=dict)
    condition: FlightCondition = field(default_factory=FlightCondition)
    mach_free: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.mach = np.atleast_1d(np.asarray(self.mach, dtype=float))
        self.alpha = np.broadcast_to(np.asarray(self.alpha, dtype=float), self.mach.shape).copy()
        self.delta = {k: np.broadcast_to(np.asarray(v, dtype=float), self.mach.shape).copy() for k, v in self.delta.items()}
        if self.mach_free is None:
            self.mach_free = self.mach.copy()

    @property
    def size(self) -> int:
        return int(self.mach.shape[0])

    @property
    def beta(self) -> np.ndarray:
        """Prandtl-Glauert factor sqrt(|M^2 - 1|)."""
        return np.sqrt(np.abs(self.mach**2 - 1.0))

    @property
    def mach_cross(self) -> np.ndarray:
        """Cross-flow Mach number M |sin alpha| (Allen & Perkins, NACA TR 1048)."""
        return self.mach * np.abs(np.sin(self.alpha))

    def reynolds(self, length: float | np.ndarray) -> float | np.ndarray:
        """Reynolds number based on ``length`` (m) at the reference condition."""
        return self.condition.reynolds_per_meter * np.asarray(length)

    def delta_of(self, group: str) -> np.ndarray:
        """Deflection of a flap group (zeros when the group is not deflected in this flow)."""
        d = self.delta.get(group)
        return np.zeros_like(self.mach) if d is None else d

    def subset(self, mask: np.ndarray) -> "Flow":
        """The points where ``mask`` is true."""
        return Flow._of(self.mach[mask], self.alpha[mask], {k: v[mask] for k, v in self.delta.items()},
                        self.condition, self.mach_free[mask])

    def with_mach(self, mach: np.ndarray) -> "Flow":
        """Same points (copies), the method-facing Mach number replaced (the free-stream value is kept)."""
        return Flow._of(np.atleast_1d(np.asarray(mach, dtype=float)), self.alpha.copy(),
                        {k: v.copy() for k, v in self.delta.items()}, self.condition, self.mach_free.copy())

    @classmethod
    def _of(cls, mach: np.ndarray, alpha: np.ndarray, delta: dict[str, np.ndarray], condition: FlightCondition,
            mach_free: np.ndarray) -> "Flow":
        """A flow from float arrays of one 1-D shape, taken as they are (``subset``, ``with_mach``: the
        builder makes one per method call, and ``__post_init__``'s broadcasting and copying would only
        repeat what these arrays already are)."""
        flow = cls.__new__(cls)
        flow.mach, flow.alpha, flow.delta, flow.condition, flow.mach_free = mach, alpha, delta, condition, mach_free
        return flow

    def with_delta(self, delta: Mapping[str, np.ndarray]) -> "Flow":
        return replace(self, delta=dict(delta), mach_free=self.mach_free.copy(), alpha=self.alpha.copy())

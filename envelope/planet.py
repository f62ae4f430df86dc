"""Planet model: a spherical, non-rotating Earth with inverse-square gravity.

Sources
-------
- Thesis ch. 3.2: spherical Earth of mean radius 6360 km, g = G M_e / (R_e + h)^2.
  The thesis prints g = g0 r_E / (r_E + h)^2 in ch. 7 (square on r_E missing, errata item 2);
  here g = mu / r^2 throughout.
- mu = 3.986004418e14 m^3/s^2: IERS Conventions (2010), Table 1.1 (GM of the Earth, TT-compatible).
  The thesis prints 3.963e14 in the orbit example of ch. 6.1 (errata item 3).
- The thesis uses R_e = 6360 km in ch. 3.2 and 6.357e6 m in ch. 6.1: both radius and mu are
  parameters; the default radius is the ch. 3.2 value (errata item 3).
- g0 = 9.80665 m/s^2 is the standard gravity used in specific impulse (CGPM 1901, 3rd General
  Conference); it is a unit convention, not the local gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Earth gravitational parameter GM [m^3/s^2], IERS Conventions (2010) Table 1.1.
MU_EARTH = 3.986004418e14
#: Mean Earth radius used by the thesis, ch. 3.2 [m].
RADIUS_EARTH_THESIS = 6.360e6
#: Standard gravity [m/s^2] (3rd CGPM, 1901); used for Isp and as the atmosphere's g0.
G0 = 9.80665


@dataclass(frozen=True)
class Planet:
    """Spherical planet with a central inverse-square gravity field.

    Parameters
    ----------
    radius : mean radius R [m] (default 6360 km, thesis ch. 3.2).
    mu : gravitational parameter GM [m^3/s^2] (default IERS 2010 Earth value).
    name : label used in plots and reports.
    """

    radius: float = RADIUS_EARTH_THESIS
    mu: float = MU_EARTH
    name: str = "Earth (spherical, thesis ch. 3.2 radius)"

    def __post_init__(self):
        for field, value in (("radius", self.radius), ("mu", self.mu)):
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"Planet.{field} = {value!r}: must be a finite number > 0")

    def gravity(self, h):
        """Gravitational acceleration g = mu / (R + h)^2 [m/s^2] at altitude h [m].

        Works on floats, numpy arrays and CasADi symbols alike (thesis ch. 3.2, errata item 2).
        """
        r = self.radius + h
        return self.mu / (r * r)

    def specific_energy(self, V, h):
        """Mechanical energy per unit mass V^2 / 2 - mu / (R + h) [J/kg] (kinetic plus inverse-square
        potential; conserved in vacuum).  Floats, numpy arrays and CasADi symbols alike."""
        return 0.5 * V * V - self.mu / (self.radius + h)

    def circular_speed(self, h):
        """Circular orbit speed sqrt(mu / (R + h)) [m/s] (vis-viva with a = r)."""
        return np.sqrt(self.mu / (self.radius + h))

    def orbital_period(self, h):
        """Period 2 pi sqrt(r^3 / mu) [s] of a circular orbit at altitude h (Kepler's third law)."""
        r = self.radius + h
        return 2.0 * np.pi * np.sqrt(r**3 / self.mu)

    def perigee_speed(self, r_perigee, r_apogee):
        """Perigee speed of the ellipse with the given perigee and apogee radii [m] (vis-viva:
        v^2 = mu (2/r - 1/a), a = (r_p + r_a)/2)."""
        a = 0.5 * (r_perigee + r_apogee)
        return np.sqrt(self.mu * (2.0 / r_perigee - 1.0 / a))


#: The default planet: thesis ch. 3.2 radius with the correct mu.
EARTH = Planet()

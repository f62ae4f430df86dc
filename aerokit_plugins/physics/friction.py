"""Flat-plate skin friction: the correlations the friction method is built from (thesis sec. 4.1).

Mean skin-friction coefficients of a flat plate (Blasius laminar, Schoenherr turbulent), corrected for
compressibility at an adiabatic wall, with transition at the critical Reynolds number by Prandtl's
composite rule: laminar up to x_cr, turbulent beyond, the turbulent part counted from the nose and the
turbulent friction of the first x_cr taken off again (thesis 4.1),

    C_Df S_ref = Cf_lam(Re_xcr) S_x + Cf_tur(Re_L) S_L - Cf_tur(Re_xcr) S_x,

with S_x the wetted area ahead of x_cr and S_L the whole wetted area.  The composite is continuous in
x_cr: it is fully turbulent as x_cr -> 0 and fully laminar at x_cr = L (x_cr is capped at L).
No methods here: ``aerokit_plugins.friction`` applies these to the body and the exposed wing panels.
"""

from __future__ import annotations

import math

import numpy as np

from aerokit.cache import memoize
from aerokit.flow import GAMMA_AIR

#: Blasius mean laminar flat-plate coefficient: C_F = 1.328 / sqrt(Re)  (Schlichting, Boundary-Layer
#: Theory, ch. VII; thesis 4.1 after Krasnov [23])
BLASIUS_COEFFICIENT = 1.328
#: Schoenherr (Karman-Schoenherr) mean turbulent flat-plate law: 0.242 / sqrt(C_F) = log10(Re C_F)
#: (Schoenherr, Trans. SNAME 40, 1932; the ATTC 1947 line; thesis 4.1)
SCHOENHERR_CONSTANT = 0.242
#: Laminar compressibility: Chapman-Rubesin, C_F sqrt(Re) = 1.328 sqrt(C), C = rho_w mu_w / (rho mu)
#: = (T_w/T)^(omega - 1) for mu ~ T^omega, evaluated at the adiabatic wall temperature
#: T_aw / T = 1 + r (gamma - 1)/2 M^2, r = sqrt(Pr) = 0.85 -> 1 + 0.17 M^2 (thesis 4.1).  The exponent
#: (omega - 1)/2 = -0.1295 printed by the thesis is this with omega = 0.741, a power-law fit of
#: Sutherland's law (its local exponent is 0.77 at 300 K; the mean exponent over 200..1000 K is 0.71):
#: derived and kept (tests/test_friction.py checks the exponent against this derivation).
LAMINAR_TEMPERATURE_COEFFICIENT = 0.17
LAMINAR_COMPRESSIBILITY_EXPONENT = -0.1295
#: Turbulent compressibility, extended Frankl-Voishel (adiabatic wall):
#: C_F / C_F,inc = (1 + (gamma - 1)/2 M^2)^-0.467 (Frankl & Voishel 1943, translated by NACA, thesis ref. [16];
#: as used in Krasnov, Rocket Aerodynamics, thesis ref. [23]; thesis 4.1)
FRANKL_VOISHEL_EXPONENT = -0.467

#: Newton iterations for the Schoenherr law (monotone convergence, see schoenherr_cf)
_SCHOENHERR_ITERATIONS = 60
_LN10 = math.log(10.0)


def blasius_cf(reynolds):
    """Mean laminar flat-plate skin-friction coefficient 1.328/sqrt(Re) (Blasius; valid Re < ~5e5..1e6)."""
    re = np.asarray(reynolds, dtype=float)
    if np.any(~np.isfinite(re)) or np.any(re <= 0):
        raise ValueError(f"reynolds must be finite and > 0, got min {np.min(re)!r}")
    return BLASIUS_COEFFICIENT / np.sqrt(re)


def schoenherr_cf(reynolds):
    """Mean turbulent flat-plate coefficient from Schoenherr's law 0.242/sqrt(C) = log10(Re C).

    Solved for y = 1/sqrt(C): g(y) = 0.242 y + 2 log10 y - log10 Re = 0.  g is increasing and concave,
    so Newton's method, after at most one step to the left of the root, converges monotonically; it is
    run on the whole array at once.  The root exists and is unique for every Re > 0.  Valid (as a
    physical law) for turbulent flow, Re ~ 1e5..1e10.
    """
    re = np.asarray(reynolds, dtype=float)
    if np.any(~np.isfinite(re)) or np.any(re <= 0):
        raise ValueError(f"reynolds must be finite and > 0, got min {np.min(re)!r}")
    log_re = np.log10(re)
    # start from Prandtl-Schlichting C = 0.455 / (log10 Re)^2.58 where that is meaningful
    c0 = 0.455 / np.maximum(log_re, 2.0) ** 2.58
    y = 1.0 / np.sqrt(c0)
    for _ in range(_SCHOENHERR_ITERATIONS):
        g = SCHOENHERR_CONSTANT * y + 2.0 * np.log10(y) - log_re
        y = np.maximum(y - g / (SCHOENHERR_CONSTANT + 2.0 / (y * _LN10)), 1e-3)
    return 1.0 / y**2


def laminar_compressibility_factor(mach):
    """C_F / C_F,inc for laminar flow at an adiabatic wall: (1 + 0.17 M^2)^-0.1295 (thesis 4.1)."""
    m = np.asarray(mach, dtype=float)
    return (1.0 + LAMINAR_TEMPERATURE_COEFFICIENT * m**2) ** LAMINAR_COMPRESSIBILITY_EXPONENT


def turbulent_compressibility_factor(mach, gamma=GAMMA_AIR):
    """C_F / C_F,inc for turbulent flow, adiabatic wall: (1 + (gamma-1)/2 M^2)^-0.467 (Frankl-Voishel)."""
    m = np.asarray(mach, dtype=float)
    return (1.0 + 0.5 * (gamma - 1.0) * m**2) ** FRANKL_VOISHEL_EXPONENT


def composite_friction_area(mach, reynolds_per_meter, critical_reynolds, length, wetted_area, laminar_area):
    """Friction drag times reference area, C_Df S_ref (m^2), by the thesis-4.1 composite rule.

    ``laminar_area`` is a function x_cr -> wetted area ahead of x_cr (m^2).  Returns an array shaped
    like ``mach``.
    """
    x_cr, cf_lam_x, cf_tur_x, cf_tur_l = incompressible_plate_coefficients(
        float(reynolds_per_meter), float(critical_reynolds), float(length))
    s_x = laminar_area(x_cr)
    f_lam = laminar_compressibility_factor(mach)
    f_tur = turbulent_compressibility_factor(mach)
    return s_x * (cf_lam_x * f_lam - cf_tur_x * f_tur) + wetted_area * cf_tur_l * f_tur


@memoize(maxsize=1024)
def incompressible_plate_coefficients(reynolds_per_meter: float, critical_reynolds: float,
                                      length: float) -> tuple[float, float, float, float]:
    """(x_cr, C_F,lam(Re_xcr), C_F,tur(Re_xcr), C_F,tur(Re_L)) of the composite rule: the transition station
    (capped at the plate length) and the incompressible mean coefficients there and at the end.  They depend
    on the reference condition and the length only, not on the flow point: computed once per triple
    (``aerokit.cache``; Schoenherr's law is 60 Newton steps)."""
    x_cr = min(critical_reynolds / reynolds_per_meter, length)
    re_cr = reynolds_per_meter * x_cr
    re_l = reynolds_per_meter * length
    return x_cr, float(blasius_cf(re_cr)), float(schoenherr_cf(re_cr)), float(schoenherr_cf(re_l))

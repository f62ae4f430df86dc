"""Uncertainty bands: each method's declared accuracy carried through the build-up to CL, CD, Cm.

Every component method declares an :class:`aerokit.method.Accuracy` -- relative errors of its normal force,
axial force and pitching moment, and a centre-of-pressure uncertainty -- or none, and then
``DEFAULT_ACCURACY`` stands in for it.  The builder calls :func:`half_widths` once per evaluation with the
components' blended contributions; tables keep ``nominal -+ half-width`` as their lower and upper bands.

How the components are combined, and why:

1. One component, one method: the band of its body-axis forces is ``a |CN|``, ``a |CA|`` and
   ``a_m |Cm| + cp |CN|`` (the accuracy is stated relative to what the method computes).
2. One component across a Mach band: the methods of neighbouring regimes estimate the same physical
   quantity, so their errors are taken as fully correlated -- the accuracies blend with the regime weights,
   like the forces (``component_accuracy``); the band stays as smooth as the weights.
3. Different components: root-sum-square.  Friction, body, wing, interference, flaps and the extra parts
   are predicted from separate correlations of separate test data (body-alone tests, wing-alone tests,
   wing-body increments, flap increments), so their errors are independent to first order and add in
   quadrature, as in a GUM uncertainty budget; a worst-case (linear) sum would grow with the number of
   parts a vehicle is cut into.  Normal and axial force errors are independent too.
4. The attached-flow build-up and the high-angle-of-attack method model the same vehicle: across the
   alpha band their bands blend linearly with the alpha weight (correlated, as 2.).
5. The body-axis bands are rotated to wind axes as independent errors:
   dCL = sqrt((dCN cos a)^2 + (dCA sin a)^2), dCD = sqrt((dCN sin a)^2 + (dCA cos a)^2).

The declared figures are typical errors (DATCOM's "average error" against its test data, or the basis a
method states), so the band is a one-sigma-like band: scale the half-widths for another coverage.
The bands are continuous wherever the coefficients are (|x| and sqrt of a sum of squares are), but not
differentiable where a component's force changes sign (alpha = 0 for a symmetric body, for instance).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from aerokit.blending import regime_weights
from aerokit.method import DEFAULT_ACCURACY, Accuracy, Component, ComponentMethod, Contribution, Regime

#: the wind-axis coefficients that get bands, in table order
BANDED = ("CL", "CD", "Cm")


def accuracy_of(method: ComponentMethod) -> Accuracy:
    """The method's declared accuracy, or ``DEFAULT_ACCURACY`` when it declares none."""
    acc = getattr(method, "accuracy", None)
    return acc if isinstance(acc, Accuracy) else DEFAULT_ACCURACY


def is_declared(method: ComponentMethod) -> bool:
    """Whether the method declares its own accuracy (``aerokit methods`` flags the ones that do not)."""
    return isinstance(getattr(method, "accuracy", None), Accuracy)


def component_accuracy(selections, available: Sequence[Regime], mach: np.ndarray, mach_bands,
                       weights: Mapping[Regime, np.ndarray] | None = None) -> np.ndarray:
    """The regime-blended accuracy of one component on the points' free-stream Mach numbers: rows CN, CA,
    Cm, cp, one column per point (rule 2).  ``selections[r].method`` is the method of regime r (the
    registry's selections), ``available`` the regimes that have one; the weights are the builder's
    (``regime_weights`` of ``mach``; ``weights`` gives them when the caller has them already)."""
    if weights is None:
        weights = regime_weights(mach, mach_bands, available)
    out = np.zeros((4, np.asarray(mach).shape[0]))
    for regime in available:
        acc = accuracy_of(selections[regime].method)
        out += np.outer([acc.CN, acc.CA, acc.Cm, acc.cp], weights[regime])
    return out


def contribution_band(c: Contribution, accuracy: np.ndarray) -> np.ndarray:
    """Half-widths of one component's CN, CA, Cm (rows), from its blended accuracy (rule 1)."""
    a_cn, a_ca, a_cm, a_cp = accuracy
    cn = np.abs(c.CN)
    return np.stack([a_cn * cn, a_ca * np.abs(c.CA), a_cm * np.abs(c.Cm) + a_cp * cn])


def half_widths(contributions: Mapping[Component, Contribution], accuracies: Mapping[Component, np.ndarray],
                high_alpha_weight: np.ndarray, alpha: np.ndarray) -> dict[str, np.ndarray]:
    """Band half-widths of CL, CD, Cm on the flow points (rules 3-5).

    ``contributions``: each component's blended (unweighted) contribution, as the builder sums them;
    ``accuracies``: each component's ``component_accuracy``; ``high_alpha_weight``: the alpha-blend weight
    of ``Component.HIGH_ALPHA`` (the other components carry 1 - w).
    """
    n = np.asarray(alpha).shape[0]
    attached_sq = np.zeros((3, n))
    high = np.zeros((3, n))
    for comp, c in contributions.items():
        band = contribution_band(c, accuracies[comp])
        if comp == Component.HIGH_ALPHA:
            high = band
        else:
            attached_sq += band * band
    w = np.asarray(high_alpha_weight, dtype=float)
    d_cn, d_ca, d_cm = (1.0 - w) * np.sqrt(attached_sq) + w * high
    ca, sa = np.cos(alpha), np.sin(alpha)
    return {"CL": np.hypot(d_cn * ca, d_ca * sa), "CD": np.hypot(d_cn * sa, d_ca * ca), "Cm": d_cm}


def band_arrays(result, shape: tuple[int, ...]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{coefficient: (lower, upper)} = nominal -+ half-width, shaped ``shape``, of a build result (an object
    with ``CL``, ``CD``, ``Cm`` and ``bands`` = the half-widths on the same flat points)."""
    out = {}
    for k in BANDED:
        nominal, half = getattr(result, k), result.bands[k]
        out[k] = ((nominal - half).reshape(shape), (nominal + half).reshape(shape))
    return out

"""Element matrices of the Bernoulli-Euler beam element with quintic Hermite bending and
cubic Hermite axial interpolation.

With ``xi = (S - S_a)/h`` and the shape functions ``H`` (bending) and ``N`` (axial) of
:mod:`vsi.fem.shape`::

    M_e = A_p h  int_0^1 [H H^T, 0; 0, N N^T] dxi
    K_e = [EI/h^3 int_0^1 H_xixi H_xixi^T dxi, 0; 0, EA/h int_0^1 N_xi N_xi^T dxi]

Local DOF order ``(w_a, w'_a, w''_a, w_b, w'_b, w''_b, u_a, u'_a, u_b, u'_b)``. The integrals
are evaluated by 6-point Gauss-Legendre quadrature, exact for these polynomials (degree <= 10);
for the cubic family they reproduce the textbook matrices ``A_p h / 420 [[156, 22h, ...]]``.
"""

from __future__ import annotations

import numpy as np

from .shape import CUBIC_SCALE, CUBIC_TABLE, QUINTIC_SCALE, QUINTIC_TABLE, evaluate

_XG, _WG = np.polynomial.legendre.leggauss(6)
_XG = 0.5 * (_XG + 1.0)
_WG = 0.5 * _WG


def _gram(table, scale, h, d):
    values = evaluate(table, scale, _XG, h, d)
    return (values * _WG[:, None]).T @ values * h


def bending_matrices(h: float, EI: float, mass_per_length: float):
    """Mass and stiffness of a quintic bending element of length ``h`` (m), each ``(6, 6)``."""
    return (mass_per_length * _gram(QUINTIC_TABLE, QUINTIC_SCALE, h, 0),
            EI * _gram(QUINTIC_TABLE, QUINTIC_SCALE, h, 2))


def axial_matrices(h: float, EA: float, mass_per_length: float):
    """Mass and stiffness of a cubic axial element of length ``h`` (m), each ``(4, 4)``."""
    return (mass_per_length * _gram(CUBIC_TABLE, CUBIC_SCALE, h, 0),
            EA * _gram(CUBIC_TABLE, CUBIC_SCALE, h, 1))


def element_matrices(h: float, EI: float, EA: float, mass_per_length: float):
    """``(M_e, K_e)``, each ``(10, 10)``, in the local DOF order of the module docstring."""
    Mb, Kb = bending_matrices(h, EI, mass_per_length)
    Ma, Ka = axial_matrices(h, EA, mass_per_length)
    M = np.zeros((10, 10))
    K = np.zeros((10, 10))
    M[:6, :6], K[:6, :6] = Mb, Kb
    M[6:, 6:], K[6:, 6:] = Ma, Ka
    return M, K

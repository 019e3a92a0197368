"""Hermite shape functions on the reference element ``xi = (S - S_a) / h`` in ``[0, 1]``.

Bending uses quintic Hermite functions (C2 along a span: nodal ``w, w', w''``), axial motion
cubic Hermite functions (C1: nodal ``u, u'``). With them the contact velocity, which contains
``u1_S`` and, for a wheel with ``Rbar != 0``, ``u2_SS`` at the moving contact point, stays
continuous when the contact point crosses an element node, so no artificial impact occurs
inside a span.

Each family is stored as a polynomial coefficient table ``coef[d, k, p]``: the coefficient of
``xi**p`` in the ``d``-th ``xi``-derivative of the ``k``-th function *without* its ``h``-scaling.
The physical function is ``h**scale[k] * P_k(xi)`` and ``d/dS = (1/h) d/dxi``.
"""

from __future__ import annotations

import numpy as np

#: Quintic Hermite, DOF order (w_a, w'_a, w''_a, w_b, w'_b, w''_b); coefficients of xi^0..xi^5.
QUINTIC = np.array([
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
])
QUINTIC_SCALE = np.array([0, 1, 2, 0, 1, 2])

#: Cubic Hermite, DOF order (u_a, u'_a, u_b, u'_b); coefficients of xi^0..xi^3.
CUBIC = np.array([
    [1.0, 0.0, -3.0, 2.0],
    [0.0, 1.0, -2.0, 1.0],
    [0.0, 0.0, 3.0, -2.0],
    [0.0, 0.0, -1.0, 1.0],
])
CUBIC_SCALE = np.array([0, 1, 0, 1])


def derivative_table(coef: np.ndarray, n_deriv: int = 4) -> np.ndarray:
    """``table[d, k, p]``: coefficients of the ``d``-th xi-derivative, shape ``(n_deriv, n, n)``."""
    n = coef.shape[1]
    table = np.zeros((n_deriv,) + coef.shape)
    table[0] = coef
    powers = np.arange(n, dtype=float)
    for d in range(1, n_deriv):
        prev = table[d - 1]
        table[d, :, :-1] = prev[:, 1:] * powers[1:]
    return table


def evaluate(table: np.ndarray, scale: np.ndarray, xi, h: float, d: int) -> np.ndarray:
    """``d``-th S-derivative of every shape function at ``xi`` (array), shape ``(len(xi), n)``."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    vander = xi[:, None] ** np.arange(table.shape[2])
    return (vander @ table[d].T) * h ** (scale - d)


QUINTIC_TABLE = derivative_table(QUINTIC)
CUBIC_TABLE = derivative_table(CUBIC)


def contact_table(h: np.ndarray) -> np.ndarray:
    """Coefficients of the contact fields per span, shape ``(n_spans, 6, 6, 10)``.

    ``table[s, f, p, k]`` is the coefficient of ``xi**p`` in field ``f`` (``u1, u1_S, u1_SS,
    u2, u2_S, u2_SS``) of local DOF ``k`` (six quintic, then four cubic) on an element of
    length ``h[s]``, the ``h``-scaling included, so that the time loop evaluates the fields
    at a point with one polynomial per entry (``vsi.core.kinematics.point_basis``; the DOFs
    last, so that it runs over them in vector registers).
    """
    h = np.asarray(h, dtype=float)
    table = np.zeros((len(h), 6, 6, 10))
    for s, hs in enumerate(h):
        for d in range(3):
            table[s, 3 + d, :, :6] = (QUINTIC_TABLE[d] * hs ** (QUINTIC_SCALE - d)[:, None]).T
            table[s, d, :4, 6:] = (CUBIC_TABLE[d] * hs ** (CUBIC_SCALE - d)[:, None]).T
    return table

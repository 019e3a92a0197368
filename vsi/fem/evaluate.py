"""Evaluation of the discretised displacement fields at given positions (post-processing)."""

from __future__ import annotations

import numpy as np

from .assembly import Mesh
from .shape import CUBIC_SCALE, CUBIC_TABLE, QUINTIC_SCALE, QUINTIC_TABLE, evaluate

FIELDS = {"u1": (0, 6, 10), "u1_S": (1, 6, 10), "u2": (0, 0, 6), "u2_S": (1, 0, 6),
          "u2_SS": (2, 0, 6)}


def basis_rows(mesh: Mesh, S, span: int, field: str = "u2") -> np.ndarray:
    """Dense rows ``B`` with ``field(S_k) = B[k] . q`` on span ``span`` (0-based).

    Parameters
    ----------
    S : array_like, shape (m,)
        Positions on that span (m).

    Returns
    -------
    ndarray, shape (m, n_dofs)
    """
    d, lo, hi = FIELDS[field]
    S = np.atleast_1d(np.asarray(S, dtype=float))
    h = mesh.h[span]
    local = np.clip(np.floor((S - mesh.span_start[span]) / h).astype(int), 0, mesh.n_el - 1)
    xi = (S - mesh.span_start[span]) / h - local
    table, scale = (QUINTIC_TABLE, QUINTIC_SCALE) if lo == 0 else (CUBIC_TABLE, CUBIC_SCALE)
    values = evaluate(table, scale, xi, h, d)
    B = np.zeros((len(S), mesh.n_dofs))
    dofs = mesh.el_dofs[span * mesh.n_el + local][:, lo:hi]
    for k in range(hi - lo):
        ok = dofs[:, k] >= 0
        np.add.at(B, (np.nonzero(ok)[0], dofs[ok, k]), values[ok, k])
    return B

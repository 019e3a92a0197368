"""Static response of the guideway to a vertical point force: the influence line and the
largest static deflection over all load positions (the reference of the dynamic
amplification factor)."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .fem.assembly import Mesh, assemble
from .fem.evaluate import basis_rows
from .guideway import Guideway

POINTS_PER_ELEMENT = 8


def static_deflection(guideway: Guideway, force_y: float, load_positions, at,
                      elements_per_span: int = 16) -> np.ndarray:
    """Static ``u2`` (m, up positive) at positions ``at`` for a force ``force_y`` (N) applied in
    turn at each of ``load_positions``; shape ``(len(load_positions), len(at))``."""
    mesh = assemble(guideway, elements_per_span)
    loads = np.atleast_1d(np.asarray(load_positions, dtype=float))
    at = np.atleast_1d(np.asarray(at, dtype=float))
    F = force_y * _rows_anywhere(mesh, loads).T
    u = scipy.linalg.solveh_banded(mesh.K_band, F, lower=True)
    return (_rows_anywhere(mesh, at) @ u).T


def max_static_deflection(guideway: Guideway, force_y: float,
                          elements_per_span: int = 16) -> float:
    """Largest static deflection magnitude (m) anywhere, over all positions of ``force_y``.

    Loads and evaluation points are scanned at ``POINTS_PER_ELEMENT`` per element on every
    span (the maximum of a span lies under a load on that span), then refined by a parabola
    through the best grid point and its neighbours.
    """
    if force_y == 0.0:
        return 0.0
    mesh = assemble(guideway, elements_per_span)
    cho = scipy.linalg.cholesky_banded(mesh.K_band, lower=True)
    best = 0.0
    for s in range(guideway.n_spans):
        S = np.linspace(mesh.span_start[s], mesh.span_end[s],
                        POINTS_PER_ELEMENT * mesh.n_el + 1)
        B = basis_rows(mesh, S, s)
        u = scipy.linalg.cho_solve_banded((cho, True), force_y * B.T)
        w = np.abs(B @ u)  # w[i, j]: deflection at S_i for the load at S_j
        j = int(np.argmax(w.max(axis=0)))
        best = max(best, float(w.max()))
        if 0 < j < len(S) - 1:
            best = max(best, _parabola_peak(mesh, cho, s, S[j - 1:j + 2], force_y, B))
    return best


def _parabola_peak(mesh: Mesh, cho, s, S3, force_y, B_eval) -> float:
    peaks = []
    for a in S3:
        u = scipy.linalg.cho_solve_banded((cho, True), force_y * basis_rows(mesh, [a], s)[0])
        peaks.append(np.abs(B_eval @ u).max())
    y0, y1, y2 = peaks
    denom = y0 - 2.0 * y1 + y2
    if denom >= 0.0:
        return float(max(peaks))
    return float(y1 - 0.125 * (y2 - y0) ** 2 / denom)


def _rows_anywhere(mesh: Mesh, S: np.ndarray) -> np.ndarray:
    rows = np.zeros((len(S), mesh.n_dofs))
    span = np.clip(np.searchsorted(mesh.span_end, S, side="left"), 0, len(mesh.span_end) - 1)
    for s in np.unique(span):
        idx = np.nonzero(span == s)[0]
        rows[idx] = basis_rows(mesh, S[idx], int(s))
    return rows

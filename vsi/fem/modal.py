"""Modes of the individual spans of a chain, for the free vibration of the spans left behind.

Each span of a ``simply_supported`` chain is its own DOF block (:mod:`vsi.fem.assembly`);
spans with the same length and section share one modal basis. All modes of the block are
kept, so the modal form of the midpoint rule is the discrete one exactly
(:mod:`vsi.core.free_spans`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import Mesh, band_to_dense
from .evaluate import basis_rows


@dataclass(frozen=True)
class SpanModes:
    """Per-type modal data of a chain.

    Attributes
    ----------
    span_type : ndarray of int64, shape (n_spans,)
        Type of each span (index into the arrays below).
    Phi : ndarray, shape (n_types, nb, nb)
        Mass-normalised modes on a span's block (``Phi^T M Phi = I``).
    w2 : ndarray, shape (n_types, nb)
        Squared circular frequencies (rad^2/s^2); the modes that deflect the span (bending)
        come first, in ascending order, then the axial ones.
    P_eval : ndarray, shape (n_types, 2 n_el, nb)
        ``u2`` of each mode at the start node and the midpoint of every element (where the
        time loop looks for the largest deflection).
    P_mid : ndarray, shape (nb,)
        ``u2`` of each mode of the first span at its midspan.
    """

    span_type: np.ndarray
    Phi: np.ndarray
    w2: np.ndarray
    P_eval: np.ndarray
    P_mid: np.ndarray


def span_modes(mesh: Mesh) -> SpanModes:
    """Modal data of the spans of a chain (``mesh.span_dofs`` must be per-span blocks)."""
    g = mesh.guideway
    keys = [(g.spans[s], g.EI[s], g.EA[s], g.mass_per_length[s]) for s in range(g.n_spans)]
    first = {}
    span_type = np.array([first.setdefault(k, len(first)) for k in keys], dtype=np.int64)
    M = band_to_dense(mesh.M_band)
    K = band_to_dense(mesh.K_band)
    Phi, w2, P_eval = [], [], []
    for t in range(len(first)):
        s = int(np.nonzero(span_type == t)[0][0])
        lo, hi = mesh.span_dofs[s]
        w2_t, Phi_t = scipy.linalg.eigh(K[lo:hi, lo:hi], M[lo:hi, lo:hi])
        h = mesh.h[s]
        S = mesh.span_start[s] + h * np.concatenate(
            [np.arange(mesh.n_el), np.arange(mesh.n_el) + 0.5])
        order = np.argsort(S, kind="stable")
        B = basis_rows(mesh, S[order], s)[:, lo:hi]
        P_t = B @ Phi_t
        # modes that deflect the span first (the axial ones do not): the free vibration
        # follows just these, span by span, over a contiguous range
        first = np.argsort(np.abs(P_t).max(axis=0) == 0.0, kind="stable")
        Phi.append(Phi_t[:, first])
        w2.append(w2_t[first])
        P_eval.append(P_t[:, first])
    lo, hi = mesh.span_dofs[0]
    S_mid = 0.5 * (mesh.span_start[0] + mesh.span_end[0])
    P_mid = basis_rows(mesh, [S_mid], 0)[0, lo:hi] @ Phi[span_type[0]]
    return SpanModes(span_type, np.array(Phi), np.array(w2), np.array(P_eval), P_mid)

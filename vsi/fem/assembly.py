"""Assembly of a guideway into banded global matrices and the arrays the kernels read.

DOF numbering: the bending DOFs first, then the axial ones (the two families are uncoupled
in ``M_b`` and ``K``, so the band is that of one family: half-bandwidth 5 instead of 9 with
interleaved slots), each span by span and node by node; a ``continuous`` guideway numbers
each family over the whole guideway, a ``simply_supported`` chain numbers span by span (its
bending DOFs, then its axial ones), so that each span's coordinates form one contiguous
block ``span_dofs[s]``, which the time loop can step alone; slots ``(w, w', w'', u, u')``
(bending deflection, slope, curvature; axial displacement and strain). Supports fix ``w``;
``u`` is fixed at ``S = 0`` (continuous) or at the start of every span (chain of simply
supported spans).

At an interior support of a ``continuous`` guideway the two spans share ``w'`` and ``u``; they
share ``w''`` only if their ``EI`` agree and ``u'`` only if their ``EA`` agree (the moment
``EI w''`` and the normal force ``EA u'`` are what is continuous, and continuity is then
imposed weakly). A ``simply_supported`` chain shares nothing: its spans are independent.
Matrices are stored in LAPACK lower-band form: ``band[i - j, j] = A[i, j]`` for ``i >= j``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..guideway import Guideway
from .elements import element_matrices

N_SLOTS = 5  # w, w', w'', u, u'


@dataclass(frozen=True)
class Mesh:
    """A discretised guideway: element data and the banded global matrices.

    Attributes
    ----------
    n_dofs : int
        Number of free structural coordinates ``q``.
    span_start, span_end, h : ndarray, shape (n_spans,)
        Span limits and element length per span (m).
    n_el : int
        Elements per span (uniform within a span).
    el_dofs : ndarray of int64, shape (n_spans * n_el, 10)
        Global DOF of each local DOF (``-1`` where fixed), local order
        ``(w_a, w'_a, w''_a, w_b, w'_b, w''_b, u_a, u'_a, u_b, u'_b)``.
    M_band, K_band : ndarray, shape (bw + 1, n_dofs)
        Beam mass ``M_b`` and stiffness ``K`` in lower-band form.
    span_dofs : ndarray of int64, shape (n_spans, 2)
        ``[first, end)`` of the contiguous DOF block of each span of a chain; ``[0, n_dofs)``
        for every span of a continuous guideway (its spans share DOFs).
    span_split : ndarray of int64, shape (n_spans,)
        First axial DOF of each block of ``span_dofs``: the block's bending and axial DOFs
        are two uncoupled blocks (``vsi.core.banded.band_solve_split``).
    """

    guideway: Guideway
    n_el: int
    n_dofs: int
    span_start: np.ndarray
    span_end: np.ndarray
    h: np.ndarray
    el_dofs: np.ndarray
    M_band: np.ndarray
    K_band: np.ndarray
    span_dofs: np.ndarray
    span_split: np.ndarray

    @property
    def bandwidth(self) -> int:
        return self.M_band.shape[0] - 1

    def dense(self, band: np.ndarray) -> np.ndarray:
        """The full symmetric matrix of a lower-band array (for tests and eigenproblems)."""
        return band_to_dense(band)


def number_dofs(guideway: Guideway, n_el: int) -> np.ndarray:
    """``node_dof[s, k, slot]``: global DOF of slot of node ``k`` of span ``s`` (or ``-1``)."""
    n_spans = guideway.n_spans
    node_dof = np.full((n_spans, n_el + 1, N_SLOTS), -1, dtype=np.int64)
    count = 0
    if guideway.layout == "continuous":
        for family in ((0, 1, 2), (3, 4)):
            count = _number_family(guideway, n_el, node_dof, family, count, range(n_spans))
    else:
        for s in range(n_spans):
            for family in ((0, 1, 2), (3, 4)):
                count = _number_family(guideway, n_el, node_dof, family, count, [s])
    return node_dof


def _number_family(guideway, n_el, node_dof, slots, count, spans) -> int:
    continuous = guideway.layout == "continuous"
    for s in spans:
        for k in range(n_el + 1):
            at_support = k in (0, n_el)
            for slot in slots:
                if slot == 0 and at_support:
                    continue  # w = 0 at every support
                if slot == 3 and k == 0 and (s == 0 or not continuous):
                    continue  # axially pinned at the start (of the guideway or of each span)
                if continuous and s > 0 and k == 0 and _shared(guideway, s, slot):
                    node_dof[s, 0, slot] = node_dof[s - 1, n_el, slot]
                    continue
                node_dof[s, k, slot] = count
                count += 1
    return count


def _shared(guideway: Guideway, s: int, slot: int) -> bool:
    if slot in (1, 3):
        return True
    if slot == 2:
        return guideway.EI[s] == guideway.EI[s - 1]
    return guideway.EA[s] == guideway.EA[s - 1]  # slot 4, u'


def assemble(guideway: Guideway, elements_per_span: int) -> Mesh:
    """Discretise ``guideway`` with ``elements_per_span`` elements on every span."""
    n_el = int(elements_per_span)
    node_dof = number_dofs(guideway, n_el)
    n_dofs = int(node_dof.max()) + 1
    n_spans = guideway.n_spans
    el_dofs = np.empty((n_spans * n_el, 10), dtype=np.int64)
    for s in range(n_spans):
        for j in range(n_el):
            a, b = node_dof[s, j], node_dof[s, j + 1]
            el_dofs[s * n_el + j] = np.concatenate((a[:3], b[:3], a[3:], b[3:]))
    # at least 5 (the bending family's spread from two elements per span on): the banded
    # solve has a fast path for that half-bandwidth (vsi.core.banded)
    bw = max(_spread(el_dofs[:, :6]), _spread(el_dofs[:, 6:]), 5)
    M_band = np.zeros((bw + 1, n_dofs))
    K_band = np.zeros((bw + 1, n_dofs))
    span_start = guideway.support_positions[:-1].copy()
    span_end = guideway.support_positions[1:].copy()
    h = np.asarray(guideway.spans) / n_el
    for s in range(n_spans):
        Me, Ke = element_matrices(h[s], guideway.EI[s], guideway.EA[s],
                                  guideway.mass_per_length[s])
        for j in range(n_el):
            _scatter(M_band, Me, el_dofs[s * n_el + j])
            _scatter(K_band, Ke, el_dofs[s * n_el + j])
    span_dofs = np.empty((n_spans, 2), dtype=np.int64)
    span_split = np.empty(n_spans, dtype=np.int64)
    for s in range(n_spans):
        if guideway.layout == "continuous":
            span_dofs[s] = 0, n_dofs
            axial = node_dof[:, :, 3:]
        else:
            used = node_dof[s][node_dof[s] >= 0]
            span_dofs[s] = used.min(), used.max() + 1
            axial = node_dof[s, :, 3:]
        span_split[s] = axial[axial >= 0].min()
    return Mesh(guideway, n_el, n_dofs, span_start, span_end, h, el_dofs, M_band, K_band,
                span_dofs, span_split)


def _spread(dofs: np.ndarray) -> int:
    """Largest index distance between the free DOFs of one element (one family)."""
    valid = dofs >= 0
    hi = np.where(valid, dofs, -1).max(axis=1)
    lo = np.where(valid, dofs, np.iinfo(np.int64).max).min(axis=1)
    return int(np.where(hi >= 0, hi - lo, 0).max())


def _scatter(band: np.ndarray, Ae: np.ndarray, dofs: np.ndarray) -> None:
    for a, i in enumerate(dofs):
        if i < 0:
            continue
        for b, j in enumerate(dofs):
            if 0 <= j <= i and Ae[a, b] != 0.0:  # bending-axial blocks are zero
                band[i - j, j] += Ae[a, b]


def band_to_dense(band: np.ndarray) -> np.ndarray:
    """Full symmetric matrix of a lower-band array ``band[i - j, j]``."""
    n = band.shape[1]
    A = np.zeros((n, n))
    for d in range(band.shape[0]):
        idx = np.arange(n - d)
        A[idx + d, idx] = band[d, : n - d]
        A[idx, idx + d] = band[d, : n - d]
    return A


def bending_dofs(mesh: Mesh) -> np.ndarray:
    """Sorted global indices of the bending DOFs (``w, w', w''``)."""
    return np.unique(mesh.el_dofs[:, :6][mesh.el_dofs[:, :6] >= 0])


def axial_dofs(mesh: Mesh) -> np.ndarray:
    """Sorted global indices of the axial DOFs (``u, u'``)."""
    return np.unique(mesh.el_dofs[:, 6:][mesh.el_dofs[:, 6:] >= 0])

"""The structure's compliance on the elements under a train: ``S = A^{-1}`` restricted to
their DOFs, for the chord Jacobian of a train's step (:mod:`vsi.core.train_step`).

The Jacobian needs the compliance ``c_k^T A^{-1} cbar_j`` of every pair of blocks with
inertia: directly, one banded solve over the whole structure per unknown multiplier at
every step. The blocks' contact functions are combinations of the shape functions of the
few elements under them, so with ``S`` a column ``A^{-1} cbar_j`` is wanted only on those
elements' DOFs, where it is a combination of the rows of ``S`` over the DOFs of
``cbar_j``'s element: no banded solve, a few products of the window's length.

``S`` belongs to one factor of ``A`` (one step size) and one range of elements: it costs
one banded solve per DOF of the window and is computed again when the step size changes or
the blocks move past the window's end, which is set ``MARGIN`` elements ahead of the front
block (blocks move forward). Only the DOFs the contact functions read are in it: the
bending DOFs, and the axial ones where a block with ``alpha != 0`` is on the window.

The window's DOF table ``wel`` (shape ``(n_elements + 1, 12)``, int) maps element ``e``'s
local DOF ``j < 10`` to its index in ``S`` (``-1``: not in the window), and gives in columns
``G_LO``, ``G_HI`` the indices of its group; its last row is the header (``WIN_*``,
:mod:`vsi.core.layout`). ``S`` is ``Sw[:n_w, :n_w]``; ``Sw`` has one more row, a work row
for the contact functions in the window's indices.

On a chain of simply supported spans (each span its own DOF block) the spans do not
interact: ``A^{-1}`` has no entries between two spans, so ``S`` is block diagonal, one group
of consecutive indices per span, and only those blocks are computed (each column by a
banded solve on its span alone) and read. A train over many spans then costs a product of
a span's length per column instead of the train's (HSLM-A1's 50 magnets cover twenty 20 m
spans at once: ``benchmarks/viaduct.py``). Elsewhere the window is one group.
"""

import numpy as np

from ._jit import hold, jit
from .banded import band_solve_split
from .blocks import has_inertia
from .layout import WIN_AXIAL, WIN_FIRST, WIN_LAST, WIN_NDOF

#: elements the window reaches ahead of the front block with inertia: it is computed again
#: every MARGIN elements the train advances
MARGIN = 2
#: the largest window (DOFs): 8 MB of S; beyond it the step solves directly
MAX_DOFS = 1024
#: columns of ``wel`` after the local DOFs: the first and one past the last index of the
#: element's group in the window
G_LO, G_HI = 10, 11


@jit
def window_covers(dt, dt_win, bp, eb, rng, wel):
    """Whether the window of step size ``dt_win`` serves a step of size ``dt`` from the
    blocks' current elements ``eb[:, 0]``: every block with inertia on the guideway (the
    range ``rng``) stands on it with one element to spare ahead. Returns ``(yes, first,
    last, axial)``: the range of elements a new window must cover and whether it needs the
    axial DOFs (``last = -1``: no block with inertia on the guideway)."""
    n_el = wel.shape[0] - 1
    first, last = n_el, -1
    axial = False
    for k in range(rng[0], rng[1]):
        if has_inertia(bp, k):
            e = eb[k, 0]
            first = min(first, e)
            last = max(last, e)
            axial = axial or bp[k].alpha != 0.0
    yes = (last >= 0 and dt_win == dt and wel[n_el, WIN_NDOF] > 0
           and wel[n_el, WIN_FIRST] <= first and min(last + 1, n_el - 1) <= wel[n_el, WIN_LAST]
           and (wel[n_el, WIN_AXIAL] == 1 or not axial))
    hold(bp, eb, rng, wel)
    return yes, first, last, axial


@jit
def build_window(L, lo, mid, hi, el_dofs, first, last, axial, Sw, wel, g, x, span_dofs,
                 n_el_span):
    """The window on elements ``first..last`` (with the axial DOFs where ``axial``) for the
    factor ``L`` of the step's matrix on ``[lo, hi)`` (split at ``mid``): ``wel`` and ``S`` in
    ``Sw``, one group per span where the spans have their own DOF blocks ``span_dofs``
    (``n_el_span`` elements each), else one. ``g`` (int, shape ``(2, n_dofs)``, ``g[0]`` all
    ``-1`` on entry and on return) and ``x`` (``n_dofs``) are work arrays. Returns False (and
    no window) where the window would exceed the ``Sw.shape[1]`` DOFs it can hold."""
    n_el = el_dofs.shape[0]
    cap = Sw.shape[1]
    local = span_dofs[0, 1] < span_dofs[span_dofs.shape[0] - 1, 1]
    if wel[n_el, WIN_NDOF] > 0:  # forget the previous window
        for e in range(wel[n_el, WIN_FIRST], wel[n_el, WIN_LAST] + 1):
            for j in range(wel.shape[1]):
                wel[e, j] = -1
    n_w = 0
    ok = True
    for e in range(first, last + 1):
        for j in range(10 if axial else 6):
            i = el_dofs[e, j]
            if i < 0 or not ok:
                continue
            if g[0, i] < 0:
                if n_w == cap:
                    ok = False
                    continue
                g[0, i] = n_w
                g[1, n_w] = i
                n_w += 1
            wel[e, j] = g[0, i]
    e0 = first
    while ok and e0 <= last:
        # the group of elements e0 .. e1 (a span's, or all), its DOFs [dlo, dhi) and indices
        e1, dlo, dmid, dhi = last, lo, mid, hi
        if local:
            s = e0 // n_el_span
            e1 = min(last, (s + 1) * n_el_span - 1)
            dlo, dhi = span_dofs[s, 0], span_dofs[s, 1]
            dmid = mid if dlo < mid < dhi else -1
        b0, b1 = n_w, 0
        for e in range(e0, e1 + 1):
            for j in range(10):
                if wel[e, j] >= 0:
                    b0, b1 = min(b0, wel[e, j]), max(b1, wel[e, j] + 1)
        for e in range(e0, e1 + 1):
            wel[e, G_LO], wel[e, G_HI] = b0, b1
        for b in range(b0, b1):
            for i in range(dlo, dhi):
                x[i] = 0.0
            x[g[1, b]] = 1.0
            band_solve_split(L, x, x, dlo, dmid, dhi)
            for a in range(b0, b1):
                Sw[b, a] = x[g[1, a]]
        e0 = e1 + 1
    for b in range(n_w):
        g[0, g[1, b]] = -1
    if not ok:
        for e in range(first, last + 1):
            for j in range(wel.shape[1]):
                wel[e, j] = -1
        n_w = 0
    wel[n_el, WIN_FIRST] = first
    wel[n_el, WIN_LAST] = last
    wel[n_el, WIN_NDOF] = n_w
    wel[n_el, WIN_AXIAL] = 1 if axial else 0
    hold(L, el_dofs, Sw, wel, g, x, span_dofs)
    return ok


@jit
def new_table(n_el):
    """An empty window: its DOF table, ``-1`` everywhere, the header zero."""
    wel = np.full((n_el + 1, 12), -1, dtype=np.int64)
    for j in range(12):
        wel[n_el, j] = 0
    return wel

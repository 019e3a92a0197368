"""The track profile ``r(s)`` as the kernel sees it (formulation note, Sec. 7).

A profile is a C^2 cubic spline on uniform cells (built by
:meth:`vsi.Irregularity.kernel_table`): cell ``i`` covers ``s0 + i ds <= s < s0 + (i + 1) ds``
and, with ``x = (s - s0) / ds - i`` in ``[0, 1)``,

    r = c0 + x (c1 + x (c2 + x c3)),      r' = (c1 + x (2 c2 + 3 x c3)) / ds,

``coef[i] = (c0, c1, c2, c3)``. Uniform cells make a lookup one floor and one row, whatever
the profile's length. Points beyond the table (a Newton iterate a little past the run's
range, which the table covers with a margin) are extrapolated on its first or last cell.

It is geometry: block ``k``'s vertical contact function becomes ``phi2_k(S_k, q) + r(S_k)``,
so its discrete derivative in ``Y`` gains the secant of ``r`` over the step, and its exact
slope ``r'``; nothing else changes.
"""


from ._jit import hold, jit


@jit
def profile_at(s, prof, s0, inv_ds):
    """``(r, r', r'')`` at ``s`` (m; m, 1, 1/m) of the table ``prof`` (``(n_cells, 4)``) on
    cells of ``1 / inv_ds`` from ``s0`` (module docstring): the kernel's one look-up. It
    multiplies by ``1 / ds`` rather than divide and takes the cell by truncation, the floor
    wherever the cell is not clamped to the first. A leaf with one exit."""
    x = (s - s0) * inv_ds
    i = min(max(int(x), 0), prof.shape[0] - 1)
    x -= i
    c1, c2, c3 = prof[i, 1], prof[i, 2], prof[i, 3]
    r = prof[i, 0] + x * (c1 + x * (c2 + x * c3))
    rs = (c1 + x * (2.0 * c2 + 3.0 * x * c3)) * inv_ds
    rss = (2.0 * c2 + 6.0 * x * c3) * inv_ds * inv_ds
    hold(prof)
    return r, rs, rss

"""Kinematics of a train of building blocks under one nominal motion ``Y`` (formulation
note, Sec. 6).

Block ``k`` sits ``p_k`` behind the first: its contact point is ``S_k = Y - p_k`` and its
position is its model's contact functions there,

    y1_k = Y - p_k + g1_k,   g1_k = alpha_k u1 + beta_k u2_S   (beta_k = -Rbar_k),
    y2_k = Rbar_k + g2_k,    g2_k = u2,

on the span ``bs[k]`` it is on (``-1``: the rigid approach, ``n_spans``: the departure,
where ``g = 0``). The contact functions are linear in ``q``: ``g_k = c_k(S_k) . q``, with
``c_k`` a combination of one element's shape functions (:mod:`vsi.core.kinematics`).

Arrays (one leading index per block): ``Vb[k, iv, f, j]`` shape functions at the start
(``iv = 0``) and the end (``iv = 1``) of a step, ``eb[k, iv]`` their element (``-1`` off the
guideway), ``Fb[k, r, f]`` field values (rows: 0 start with ``q0``, 1 end with ``q1``,
2 start with ``q_bar``, 3 end with ``q_bar``, 4 scratch), ``bp[k]`` the parameters
(:data:`vsi.core.records.BLOCK`) and ``st[k, S_*]`` the state (:mod:`vsi.core.layout`).
"""

from ._jit import hold, jit
from .kinematics import fields, point_basis


@jit
def has_inertia(bp, k):
    """Block ``k`` resists the guideway's motion: it has a mass or a suspension (its
    multipliers are unknowns of the step; a massless force's are its loads)."""
    yes = bp[k].M > 0.0 or bp[k].k_s > 0.0
    hold(bp)
    return yes


@jit
def locate_block(Y, k, iv, bp, bs, Vb, eb, span_start, h, n_el, table):
    """Shape functions of block ``k`` at the nominal position ``Y`` into ``Vb[k, iv]``: those
    of :func:`vsi.core.kinematics.point_basis`, but only the fields the
    block's contact functions read. The axial ones (``f = 0..2``) only where it reads
    ``u1`` (``alpha != 0``), the curvature ``u2_SS`` (``f = 5``) only where it reads
    ``u2_S`` in ``g1`` (``beta != 0``; ``u2_SS`` then enters only as ``beta u2_SS`` in
    :func:`slopes`, zero either way); the others stay zero (a magnet_c: two fields of six).
    """
    e = point_basis(Y - bp[k].pos, bs[k], span_start, h, n_el, span_start.shape[0], table,
                    Vb[k], iv, bp[k].alpha != 0.0, bp[k].beta != 0.0)
    eb[k, iv] = e
    hold(bp, bs, Vb, eb, span_start, h, table)
    return e


@jit
def block_fields(k, iv, Vb, eb, el_dofs, X, r, Fb, jf):
    """``Fb[k, jf]``: the fields at block ``k``'s point ``iv`` of the structural vector ``X[r]``."""
    fields(Vb[k], iv, eb[k, iv], el_dofs, X, r, Fb[k], jf)
    hold(Vb, eb, el_dofs, X, Fb)


@jit
def contact_functions(Fb, k, j, bp):
    """``(g1, g2)`` of block ``k`` from its field row ``Fb[k, j]`` (linear contact)."""
    g1, g2 = bp[k].alpha * Fb[k, j, 0] + bp[k].beta * Fb[k, j, 4], Fb[k, j, 3]
    hold(Fb, bp)
    return g1, g2


@jit
def slopes(Fb, k, j, bp):
    """``(J1Y, J2Y) = d(y1, y2)/dY`` at fixed ``q`` from the field row ``Fb[k, j]``."""
    J1Y, J2Y = 1.0 + bp[k].alpha * Fb[k, j, 1] + bp[k].beta * Fb[k, j, 5], Fb[k, j, 4]
    hold(Fb, bp)
    return J1Y, J2Y


@jit
def position(Fb, k, j, bp, bs, n_spans):
    """``(g1_k, g2_k)`` with the fields of ``Fb[k, j]`` (zero off the guideway). A block's
    position ``(Y - p_k + g1, Rbar_k + g2)`` is kept as ``(g1, g2)``: its increments, formed
    in the Newton residual with a weight ``2 M / dt^2``, would otherwise lose the digits of
    ``Y`` and ``Rbar``."""
    g1 = g2 = 0.0
    if 0 <= bs[k] < n_spans:
        g1, g2 = contact_functions(Fb, k, j, bp)
    hold(Fb, bp, bs)
    return g1, g2


@jit
def contact_dot(Vb, k, iv, eb, el_dofs, X, r, bp):
    """``(c1_k . X[r], c2_k . X[r])``: the contact functions of the structural vector ``X[r]``
    at block ``k``'s point ``iv`` (the three fields they need, not all six)."""
    e = eb[k, iv]
    s1 = s2 = 0.0
    if e >= 0:
        a = bp[k].alpha
        if a != 0.0:  # u1: not read by a magnet_c
            for j in range(6, 10):
                i = el_dofs[e, j]
                if i >= 0:
                    s1 += Vb[k, iv, 0, j] * X[r, i]
            s1 *= a
        b = bp[k].beta
        if b != 0.0:  # u2_S: not read by a magnet_b or magnet_c
            for j in range(6):
                i = el_dofs[e, j]
                if i >= 0:
                    s1 += b * Vb[k, iv, 4, j] * X[r, i]
        for j in range(6):
            i = el_dofs[e, j]
            if i >= 0:
                s2 += Vb[k, iv, 3, j] * X[r, i]
    hold(Vb, eb, el_dofs, X, bp)
    return s1, s2


@jit
def end_fields_dots(k, Vb, eb, el_dofs, X, r1, rb, Fb, bp):
    """:func:`block_fields` of ``X[r1]`` at block ``k``'s end (``Fb[k, 1]``) and
    :func:`contact_dot` of ``X[rb]`` at its start and end, as the same bits in one pass
    over the end element's DOFs: ``(c1 . X[rb], c2 . X[rb])`` at the start, then at the end.

    Each sum is formed in the order of those functions. The axial fields of a contact that
    does not read ``u1`` (``alpha = 0``) are written as zeros without being summed: its axial
    shape functions are zero (:func:`locate_block`), so their sums are ``+0`` (the sign of a
    sum of zero products that starts at ``+0``, for a finite ``X``).
    """
    a, b = bp[k].alpha, bp[k].beta
    # the start: contact_dot(Vb, k, 0, eb, el_dofs, X, rb, bp)
    e = eb[k, 0]
    s1a = s2a = 0.0
    if e >= 0:
        if a != 0.0:
            for j in range(6, 10):
                i = el_dofs[e, j]
                if i >= 0:
                    s1a += Vb[k, 0, 0, j] * X[rb, i]
            s1a *= a
        for j in range(6):
            i = el_dofs[e, j]
            if i >= 0:
                y = X[rb, i]
                if b != 0.0:
                    s1a += b * Vb[k, 0, 4, j] * y
                s2a += Vb[k, 0, 3, j] * y
    # the end: the fields of X[r1] and contact_dot of X[rb]
    e = eb[k, 1]
    s1b = s2b = 0.0
    u0 = u1 = u2 = w0 = w1 = w2 = 0.0
    if e >= 0:
        if a != 0.0:
            for j in range(6, 10):
                i = el_dofs[e, j]
                if i >= 0:
                    x = X[r1, i]
                    u0 += Vb[k, 1, 0, j] * x
                    u1 += Vb[k, 1, 1, j] * x
                    u2 += Vb[k, 1, 2, j] * x
                    s1b += Vb[k, 1, 0, j] * X[rb, i]
            s1b *= a
        for j in range(6):
            i = el_dofs[e, j]
            if i >= 0:
                x = X[r1, i]
                y = X[rb, i]
                v3, v4 = Vb[k, 1, 3, j], Vb[k, 1, 4, j]
                w0 += v3 * x
                w1 += v4 * x
                w2 += Vb[k, 1, 5, j] * x
                if b != 0.0:
                    s1b += b * v4 * y
                s2b += v3 * y
    Fb[k, 1, 0] = u0
    Fb[k, 1, 1] = u1
    Fb[k, 1, 2] = u2
    Fb[k, 1, 3] = w0
    Fb[k, 1, 4] = w1
    Fb[k, 1, 5] = w2
    hold(Vb, eb, el_dofs, X, Fb, bp)
    return s1a, s2a, s1b, s2b


@jit
def scatter_step(out, r, Vb, k, eb, el_dofs, w1, w2, bp):
    """:func:`scatter` at block ``k``'s start, then at its end, as the same bits: where both
    points are on one element, in one pass over its DOFs (each entry receives the start's
    term, then the end's, as in two calls)."""
    e0, e1 = eb[k, 0], eb[k, 1]
    c0 = w1 * bp[k].alpha
    c4 = w1 * bp[k].beta
    for iv in range(1 if e0 == e1 else 2):
        e = eb[k, iv]
        if e < 0:
            continue
        both = e0 == e1
        if c0 != 0.0:  # no load along the guideway (a magnet_c, or w1 = 0)
            for j in range(6, 10):
                i = el_dofs[e, j]
                if i >= 0:
                    out[r, i] += c0 * Vb[k, iv, 0, j]
                    if both:
                        out[r, i] += c0 * Vb[k, 1, 0, j]
        for j in range(6):
            i = el_dofs[e, j]
            if i >= 0:
                out[r, i] += c4 * Vb[k, iv, 4, j] + w2 * Vb[k, iv, 3, j]
                if both:
                    out[r, i] += c4 * Vb[k, 1, 4, j] + w2 * Vb[k, 1, 3, j]
    hold(out, Vb, eb, el_dofs, bp)


@jit
def contact_rows(out, r1, r2, f1, f2, Vb, k, iv, eb, el_dofs, X, n, c0, bp, r_lo=0):
    """``out[r1, c0 + r] += f1 c1_k . X[r]`` and ``out[r2, c0 + r] += f2 c2_k . X[r]`` for the
    rows ``r_lo <= r < n`` of ``X`` (``r1 < 0``: no ``c1`` row): :func:`contact_dot` of many
    vectors at once, each DOF's weights loaded once (a Jacobian's compliance block)."""
    e = eb[k, iv]
    if e >= 0:
        a, b = bp[k].alpha, bp[k].beta
        for j in range(10):
            i = el_dofs[e, j]
            if i < 0:
                continue
            if j < 6:  # quintic DOF: u2 and u2_S
                w1, w2 = f1 * b * Vb[k, iv, 4, j], f2 * Vb[k, iv, 3, j]
            else:  # cubic DOF: u1
                w1, w2 = f1 * a * Vb[k, iv, 0, j], 0.0
            if r1 >= 0 and w1 != 0.0:
                for r in range(r_lo, n):
                    out[r1, c0 + r] += w1 * X[r, i]
            if w2 != 0.0:
                for r in range(r_lo, n):
                    out[r2, c0 + r] += w2 * X[r, i]
    hold(out, Vb, eb, el_dofs, X, bp)


@jit
def scatter(out, r, Vb, k, iv, eb, el_dofs, w1, w2, bp):
    """``out[r] += w1 c1_k + w2 c2_k`` at block ``k``'s point ``iv``: a load ``(w1, w2)`` on
    ``(y1_k, y2_k)`` spread on the DOFs by the contact functions' rows ``c1 = alpha a_u1 +
    beta a_u2S``, ``c2 = a_u2``."""
    e = eb[k, iv]
    if e >= 0:
        c0 = w1 * bp[k].alpha
        c4 = w1 * bp[k].beta
        if c0 != 0.0:  # no load along the guideway (a magnet_c, or w1 = 0)
            for j in range(6, 10):
                i = el_dofs[e, j]
                if i >= 0:
                    out[r, i] += c0 * Vb[k, iv, 0, j]
        for j in range(6):
            i = el_dofs[e, j]
            if i >= 0:
                out[r, i] += c4 * Vb[k, iv, 4, j] + w2 * Vb[k, iv, 3, j]
    hold(out, Vb, eb, el_dofs, bp)


@jit
def next_event(bp, bs, span_start, span_end):
    """The smallest nominal position ``Y`` at which a block's kinematics change next: its
    arrival on the first span, the end of its span (a support or joint), or its departure;
    ``inf`` once every block has departed."""
    n_spans = span_start.shape[0]
    target = 1e300
    for k in range(bp.shape[0]):
        s = bs[k]
        if s < 0:
            t = bp[k].pos + span_start[0]
        elif s < n_spans:
            t = bp[k].pos + span_end[s]
        else:
            continue
        if t < target:
            target = t
    return target

"""Small dense LU factorisation with partial pivoting, in place (the train step's reduced
Newton system and the projection's Woodbury capacitance matrix, a few dozen unknowns).

``lu_factor`` overwrites ``A[:n, :n]`` with its factors and returns False for a singular
matrix; ``lu_solve`` then solves ``A x = b`` in place of ``b`` as often as needed (the step's
chord Newton factors once and solves at every iteration). Both are leaves with one
exit, so that LLVM inlines them with no reference counts (:mod:`vsi.core._jit`).
"""

from ._jit import hold, jit


@jit
def lu_factor(A, n, piv):
    """Doolittle LU of ``A[:n, :n]`` with row pivots ``piv[:n]``; False if singular."""
    ok = True
    for j in range(n):
        p = j
        big = abs(A[j, j])
        for i in range(j + 1, n):
            if abs(A[i, j]) > big:
                big = abs(A[i, j])
                p = i
        piv[j] = p
        if not big > 0.0:
            ok = False  # one return (inlined: vsi.core._jit)
            break
        if p != j:
            for c in range(n):
                A[j, c], A[p, c] = A[p, c], A[j, c]
        r = 1.0 / A[j, j]
        for i in range(j + 1, n):
            A[i, j] *= r
            f = A[i, j]
            if f != 0.0:
                for c in range(j + 1, n):
                    A[i, c] -= f * A[j, c]
    hold(A, piv)
    return ok


@jit
def lu_solve(A, n, piv, b):
    """Solve with the factors of :func:`lu_factor`; ``b[:n]`` is overwritten by ``x``."""
    for j in range(n):
        p = piv[j]
        if p != j:
            b[j], b[p] = b[p], b[j]
    for i in range(n):
        s = b[i]
        for c in range(i):
            s -= A[i, c] * b[c]
        b[i] = s
    for k in range(n):
        i = n - 1 - k
        s = b[i]
        for c in range(i + 1, n):
            s -= A[i, c] * b[c]
        b[i] = s / A[i, i]
    hold(A, piv, b)


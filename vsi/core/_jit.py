"""The jit decorators of the package: every kernel is compiled the same way.

``cache=True`` so that a warm process starts in well under a second; ``error_model="numpy"``
so that a division by zero yields inf/NaN (caught as ``diverged``) instead of raising inside
the loop; no ``fastmath``, because the energy ledger relies on IEEE-exact cancellations.

``jit_inline`` is for the small functions the Newton iteration calls many times a step
(fields, Jacobian rows, dot products): numba inlines them into their callers, which saves
the reference counting of every array handed to a compiled function (two atomic updates
each). Measured on the paper case: 6 % faster, 1.5 s more for a cold compilation (of 30 s).
The larger functions stay separate: inlining the per-step helpers and the banded
routines as well took a cold compilation to 52 s and made the step slower.
"""

from numba import njit

jit = njit(cache=True, error_model="numpy", nogil=True)
jit_inline = njit(cache=True, error_model="numpy", nogil=True, inline="always")

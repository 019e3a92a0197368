"""The one jit decorator of the package: every kernel is compiled the same way.

``cache=True`` so that a warm process starts in well under a second; ``error_model="numpy"``
so that a division by zero yields inf/NaN (caught as ``diverged``) instead of raising inside
the loop; no ``fastmath``, because the energy ledger relies on IEEE-exact cancellations.
"""

from numba import njit

jit = njit(cache=True, error_model="numpy", nogil=True)

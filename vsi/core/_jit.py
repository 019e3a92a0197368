"""The jit decorators of the package: every kernel is compiled the same way.

``cache=True`` so that a warm process starts in well under a second; ``error_model="numpy"``
so that a division by zero yields inf/NaN (caught as ``diverged``) instead of raising inside
the loop; no ``fastmath``, because the energy ledger relies on IEEE-exact cancellations.

Reference counts. numba counts a reference to every array a compiled function receives:
an atomic increment on entry and a decrement where the variable dies, a call to
``NRT_incref``/``NRT_decref`` each (about 7 ns the pair on this machine, against a time
step of under 2 us). LLVM's reference-count pruning removes the pairs of a function only
where (a) it calls no other compiled function that stays a call, and (b) each array dies
in one block. The time step is written so that its kernels meet both:

- the hot kernels (``newton_step``, ``constraint_drift``, the banded products) are leaves:
  their helpers are inlined, by numba (``jit_inline``) or by LLVM (small ``jit`` functions);
- a kernel's arrays are last used at its single exit, by a call of :func:`hold`;
- no call passes more than 30 arguments (Python then packs them into a tuple, whose
  arrays are counted at every call), and no array variable is rebound inside the step loop
  (a rebound variable is counted at every pass).

Measured on the paper's case: 32 reference-count pairs a step before, about 2 after;
4.4 -> 3.7 ms.

Which helpers to inline. numba's inliner (``jit_inline``) copies each array argument into
a new variable with a reference-count pair of its own; where the helper branches or calls a
compiled function that stays a call, LLVM merges its decrements across the branches and the
pair is no longer pruned. A helper that takes arrays and branches is therefore a plain
``jit`` leaf with one exit and a :func:`hold` there: its own pairs are pruned when it is
compiled, and LLVM then inlines it with none (``jit_inline`` is for straight-line code or
code that calls nothing). A helper that calls another compiled function that LLVM does not
inline keeps the pairs of all its arrays at every call: write such code out in the kernel.
Measured on the train step (``vsi.core.train_step``, ten magnets on a span): about 2800
reference-count calls a step before, 170 after (counted with a breakpoint on each).
"""

from numba import njit

jit = njit(cache=True, error_model="numpy", nogil=True)
jit_inline = njit(cache=True, error_model="numpy", nogil=True, inline="always")


@jit
def hold(*arrays):
    """Does nothing: a kernel calls it with its array arguments at its exit.

    numba decrements an array's reference count where the variable dies; where a loop or a
    branch kills it on several paths, the decrements are spread over those paths and LLVM's
    pruning cannot pair them with the increments on entry. A use of all of them at the exit
    makes them die together in one block, where the pairs are pruned; the empty call is
    itself inlined away.
    """
    return None

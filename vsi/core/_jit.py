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

import functools
import hashlib
from pathlib import Path

from numba import njit
from numba.core import caching

#: The kernels' sources: every module of this folder.
CORE = Path(__file__).resolve().parent


@functools.lru_cache(maxsize=None)
def _digest(stamps: tuple) -> bytes:
    """sha256 of the contents of the files of ``stamps`` (``(path, mtime, size)``, sorted by
    name; the stamps are the memo's key, so that a file changed in a running process is read
    again)."""
    h = hashlib.sha256()
    for path, _, _ in stamps:
        h.update(Path(path).read_bytes())
    return h.digest()


def sources_stamp() -> bytes:
    """The source stamp of every kernel of ``vsi.core``: one digest of all its modules."""
    files = sorted(CORE.glob("*.py"))
    return _digest(tuple((str(f), f.stat().st_mtime, f.stat().st_size) for f in files))


class _CoreSources:
    """A numba cache locator for the kernels of ``vsi.core`` whose source stamp is that of the
    whole folder, :func:`sources_stamp`.

    numba stamps a cached kernel with a hash of its own source file only, but a kernel
    compiles in the functions it calls from other files: after a change to
    ``train_step.py``, the cached ``integrate_train`` of ``train_integrator.py`` would keep
    running the old ``train_newton`` (seen here, and what a ``git pull`` into a checkout with
    a warm cache would do to a user). With one stamp for the folder every kernel is
    recompiled when any of its modules changes. The stamp is of the files' contents, not their
    paths or times, so that a copy of the sources (the workflow tests') shares the kernels.
    """

    def get_source_stamp(self):
        return sources_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != CORE:
            return None
        return super().from_function(py_func, py_file)


class _CoreUserProvided(_CoreSources, caching.UserProvidedCacheLocator):
    pass


class _CoreInTree(_CoreSources, caching.InTreeCacheLocator):
    pass


class _CoreUserWide(_CoreSources, caching.UserWideCacheLocator):
    pass  # a package folder that cannot be written (a system-wide install)


# numba tries its locators in order: these first, for this folder's files only, each before
# the one of numba's it stands for
_LOCATORS = caching.CacheImpl._locator_classes
for _cls in (_CoreUserWide, _CoreInTree, _CoreUserProvided):
    if not any(c.__name__ == _cls.__name__ for c in _LOCATORS):
        _LOCATORS.insert(0, _cls)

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

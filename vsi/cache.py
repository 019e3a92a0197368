"""Compiling the kernels once per machine: ``warm_cache`` under an exclusive file lock.

numba writes its cache next to the sources or into ``NUMBA_CACHE_DIR``. Concurrent cold
starts would each compile (and a reader can meet a half-written index file), so a job calls
:func:`warm_cache` first: the first process to take the lock compiles and writes the cache,
the others wait and then load it.
"""

from __future__ import annotations

import fcntl
from pathlib import Path

import numba


def cache_dir() -> Path:
    """The directory numba caches the kernels in."""
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR)
    return Path(__file__).parent / "core" / "__pycache__"


def warm_cache() -> float:
    """Compile (or load) every kernel with a tiny run, holding an exclusive lock meanwhile.

    Returns the wall time spent (s).
    """
    import time

    from .guideway import Guideway
    from .simulate import simulate
    from .vehicle import Vehicle

    directory = cache_dir()
    directory.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with open(directory / "vsi-warmup.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            g = Guideway(spans=[10.0], EI=1e8, EA=1e9, mass_per_length=500.0,
                         layout="simply_supported")
            v = Vehicle(model="wheel", mass=500.0, rotary_inertia=5.0, wheel_radius=0.3,
                        offset=0.3, force_y=-1e4)
            simulate(g, v, entry_speed=50.0, elements_per_span=2, dt=0.01)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return time.perf_counter() - start

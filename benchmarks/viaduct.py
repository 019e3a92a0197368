"""Speed of trains over a viaduct of simply supported spans (issue 20): only the spans under
the train are stepped (``free_spans="modal"``, the default) against the whole chain
(``"integrated"``).

Run from the project folder:  .venv/bin/python benchmarks/viaduct.py [--repeats N] [--spans N]
(with ``PYTHONPATH`` set to another checkout to time that one; ``free_spans`` is passed
either way). A benchmark, not a test: wall times from ``time.perf_counter``, medians of
``--repeats`` runs after a warm-up run of each case.

Cases: HSLM-A1 at 300 km/h over ``--spans`` 20 m spans (the deck of ``config/hslm.yaml``):
moving forces (prescribed), free ``magnet_c`` blocks of mass P/g, modal and integrated; the
same blocks over one span; two magnet blocks 2.5 m apart over the viaduct and over one span.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import vsi
from vsi import Train, Vehicle
from vsi.trains import hslm

SPEED = 300.0 / 3.6
L, F1, MU = 20.0, 4.0, 15000.0


def viaduct(n_spans: int) -> vsi.Guideway:
    EI = (2.0 * np.pi * F1 / (np.pi / L) ** 2) ** 2 * MU
    return vsi.Guideway(spans=[L] * n_spans, EI=EI, EA=1e10, mass_per_length=MU,
                        layout="simply_supported", damping_ratio=0.01)


def timed(label, fn, repeats):
    r = fn()  # warm-up (and compilation)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = fn()
        times.append(time.perf_counter() - t0)
    t = statistics.median(times)
    s = r.summary
    print(f"{label:44s} {t:8.2f} s  {s['n_steps']:7d} steps {1e6 * t / s['n_steps']:7.1f} "
          f"us/step  exit {s['exit_speed']:.9f} m/s  deck acc {s['max_deck_acceleration']:.6f}",
          flush=True)
    return t


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--spans", type=int, default=30)
    p.add_argument("--only", default="", help="comma-separated case names")
    a = p.parse_args(argv)
    many, one = viaduct(a.spans), viaduct(1)
    magnets = hslm("A1", model="magnet_c")
    pair = Train([Vehicle(model="magnet_c", mass=2000.0, force_y=-20e3)] * 2, [0.0, 2.5])
    cases = {
        "forces": (many, hslm("A1"), "prescribed", {}),
        "magnets-modal": (many, magnets, "free", {"free_spans": "modal"}),
        "magnets-integrated": (many, magnets, "free", {"free_spans": "integrated"}),
        "magnets-one-span": (one, magnets, "free", {}),
        "pair-modal": (many, pair, "free", {"free_spans": "modal"}),
        "pair-integrated": (many, pair, "free", {"free_spans": "integrated"}),
        "pair-one-span": (one, pair, "free", {}),
    }
    only = [c for c in a.only.split(",") if c]
    print(f"HSLM-A1 and a pair of magnets at {3.6 * SPEED:.0f} km/h, {a.spans} x {L:.0f} m "
          f"spans (f1 = {F1} Hz, {MU / 1e3:.0f} t/m, zeta = 1 %); medians of {a.repeats}")
    for name, (g, train, motion, opts) in cases.items():
        if only and name not in only:
            continue
        timed(name, lambda: vsi.simulate(g, train, SPEED, motion, **opts), a.repeats)


if __name__ == "__main__":
    main()

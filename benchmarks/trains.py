"""Speed of trains: HSLM-A1 over a 20 m span, and the cost of a step with many blocks on it.

Run from the project folder:  .venv/bin/python benchmarks/trains.py [--quick]

A benchmark, not a test: nothing is asserted; the targets are printed as measured ratios with
"met" / "NOT met". Wall times from ``time.perf_counter`` after a warm-up run, medians; the
runs compared in a ratio are interleaved round by round, so that both see the same machine.

1. HSLM-A1 (50 axles) at 300 km/h over one 20 m simply supported span (f1 = 4 Hz, 15 t/m,
   zeta = 1 %): prescribed moving forces (``model="force"``) and free ``magnet_c`` blocks of
   the axles' masses: steps, time per step and per run, the deck's acceleration and, for
   the moving forces, its accuracy at the default step against a run at a quarter of it.
2. The cost of a step with 1, 4 and 10 blocks on a 24 m span at once (blocks 0.5 m apart,
   so that they are all on the span for most of the run): ``magnet_c`` in free motion and
   moving forces in prescribed motion, against the one-block train and the one-vehicle
   kernel (``vsi.simulate`` with a ``Vehicle``) on the same case, all at ``dt = 5e-5 s``
   (about 10,000 steps, so that the per-run set-up is a small share); then ``magnet_c`` at
   ``dt = 2e-5 s`` on that span and on a 240 m span with the blocks 2 m apart.
3. A viaduct of thirty 20 m simply supported spans (the deck of section 1): HSLM-A1 at
   300 km/h as moving forces, as free ``magnet_c`` blocks and as free wheels, each at its
   default step; and two ``magnet_c`` blocks 2.5 m apart over the thirty spans against thirty
   runs over one span. Runs interleaved round by round; times are the process's CPU time
   (``time.process_time``: the kernels run on one thread), so that a busy machine's waits for
   a core are not counted.
4. A track profile: HSLM-A1 as free ``magnet_c`` blocks over the span of 1., with and without
   an FRA class 5 profile (CPU time per step, interleaved), and the time to generate a 20 km
   profile with its kernel table. ``--sections 4`` runs this one alone.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np

import vsi
from vsi import Train, Vehicle
from vsi.trains import hslm

SPEED = 300.0 / 3.6
STEP = 5e-5  # s: the step of section 2
L, F1, MU = 20.0, 4.0, 15000.0


def hslm_span(n_spans: int = 1) -> vsi.Guideway:
    """The deck of ``config/hslm.yaml`` (f1 = 4 Hz), ``n_spans`` simply supported spans."""
    EI = (2.0 * np.pi * F1 / (np.pi / L) ** 2) ** 2 * MU
    return vsi.Guideway(spans=[L] * n_spans, EI=EI, EA=1e10, mass_per_length=MU,
                        layout="simply_supported", damping_ratio=0.01)


def median_time(fn, repeats: int) -> tuple[float, object]:
    out = fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def section_hslm(repeats: int) -> None:
    g = hslm_span()
    print("1. HSLM-A1 (50 axles), 300 km/h, one 20 m simply supported span (f1 = 4 Hz, "
          "15 t/m, zeta = 1 %)")
    print(f"   {'blocks':22s} {'motion':10s} {'steps':>6s} {'dt (s)':>9s} {'us/step':>8s} "
          f"{'run':>9s} {'deck acc. (m/s2)':>17s}")
    for label, train, motion in (("moving forces", hslm("A1"), "prescribed"),
                                 ("magnet_c, P/g each", hslm("A1", model="magnet_c"), "free")):
        t, r = median_time(lambda: vsi.simulate(g, train, SPEED, motion), repeats)
        s = r.summary
        print(f"   {label:22s} {motion:10s} {s['n_steps']:6d} {s['dt']:9.2e} "
              f"{1e6 * t / s['n_steps']:8.2f} {1e3 * t:7.1f} ms {s['max_deck_acceleration']:17.4f}")
        if motion == "free":
            print(f"   {'':22s} free motion: speed lost {s['velocity_drop_pct']:.2e} %, energy "
                  f"residual {s['energy_residual']:.1e}")
        else:
            fine = vsi.simulate(g, train, SPEED, motion, dt=s["dt"] / 4)
            err = s["max_deck_acceleration"] / fine.summary["max_deck_acceleration"] - 1.0
            print(f"   {'':22s} deck acceleration at the default step vs dt/4: "
                  f"{100 * err:+.2f} %   "
                  f"(target within 1 %: {'met' if abs(err) < 0.01 else 'NOT met'})")


def section_blocks(rounds: int) -> None:
    g = vsi.Guideway(spans=[24.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout="simply_supported")
    print("\n2. cost of a step with K blocks on a 24 m span at once (blocks 0.5 m apart), "
          f"median of {rounds} interleaved rounds")
    cases = (("magnet_c", Vehicle(model="magnet_c", mass=3000.0, force_y=-60e3), "free"),
             ("force", Vehicle(model="force", mass=0.0, force_y=-60e3), "prescribed"))
    for label, block, motion in cases:
        runs = {"vehicle": lambda b=block, m=motion: vsi.simulate(g, b, 50.0, m, dt=STEP)}
        for K in (1, 4, 10):
            train = Train([block] * K, [0.5 * i for i in range(K)])
            runs[K] = lambda tr=train, m=motion: vsi.simulate(g, tr, 50.0, m, dt=STEP)
        per_step = {k: [] for k in runs}
        steps = {}
        for fn in runs.values():
            fn()  # warm-up
        for _ in range(rounds):
            for k, fn in runs.items():
                t0 = time.perf_counter()
                r = fn()
                dt = time.perf_counter() - t0
                steps[k] = r.summary["n_steps"]
                per_step[k].append(1e6 * dt / steps[k])
        us = {k: statistics.median(v) for k, v in per_step.items()}
        print(f"   {label} ({motion}): one-vehicle kernel {us['vehicle']:.2f} us/step; train "
              + ", ".join(f"{K} block{'s' if K > 1 else ''} {us[K]:.2f}" for K in (1, 4, 10))
              + " us/step")
        r1, rv = us[10] / us[1], us[10] / us["vehicle"]
        print(f"      10 blocks / 1 block (train) = {r1:.2f}   (target <= 3: "
              f"{'met' if r1 <= 3.0 else 'NOT met'});  10 blocks / one-vehicle kernel = {rv:.2f}")


def _interleaved(runs: dict, rounds: int) -> tuple[dict, dict]:
    """Median CPU time (s) of each run over ``rounds`` interleaved rounds, after a warm-up,
    and each run's last result."""
    out = {k: fn() for k, fn in runs.items()}  # warm-up (and compile)
    times = {k: [] for k in runs}
    for _ in range(rounds):
        for k, fn in runs.items():
            t0 = time.process_time()
            out[k] = fn()
            times[k].append(time.process_time() - t0)
    return {k: statistics.median(v) for k, v in times.items()}, out


def section_step_sizes(rounds: int) -> None:
    print("\n   magnet_c (free), CPU time per step, median of "
          f"{rounds} interleaved rounds:")
    block = Vehicle(model="magnet_c", mass=3000.0, force_y=-60e3)
    for L, gap in ((24.0, 0.5), (240.0, 2.0)):
        g = vsi.Guideway(spans=[L], EI=1e9, EA=5e9, mass_per_length=1250.0,
                         layout="simply_supported")
        for dt in (STEP, 2e-5):
            runs = {K: (lambda tr=Train([block] * K, [gap * i for i in range(K)]), dt=dt:
                        vsi.simulate(g, tr, 50.0, "free", dt=dt)) for K in (1, 10)}
            t, out = _interleaved(runs, rounds)
            us = {K: 1e6 * t[K] / out[K].summary["n_steps"] for K in runs}
            r = us[10] / us[1]
            print(f"   {L:5.0f} m span, blocks {gap} m apart, dt = {dt:.0e} s: 1 block "
                  f"{us[1]:.2f}, 10 blocks {us[10]:.2f} us/step, ratio {r:.2f}   (target <= 3: "
                  f"{'met' if r <= 3.0 else 'NOT met'})")


def section_viaduct(rounds: int) -> None:
    g30 = hslm_span(30)
    print(f"\n3. a viaduct of thirty {L:g} m simply supported spans (the deck of 1.), "
          f"CPU time, median of {rounds} interleaved rounds")
    runs = {"moving forces": lambda: vsi.simulate(g30, hslm("A1"), SPEED, "prescribed"),
            "magnet_c, P/g each": lambda: vsi.simulate(g30, hslm("A1", model="magnet_c"),
                                                       SPEED, "free"),
            "wheel, P/g each": lambda: vsi.simulate(g30, hslm("A1", model="wheel"), SPEED,
                                                    "free")}
    t, out = _interleaved(runs, rounds)
    print(f"   {'HSLM-A1, 300 km/h':22s} {'motion':10s} {'steps':>7s} {'run (s)':>8s} "
          f"{'/ forces':>8s} {'speed lost (%)':>15s} {'residual':>9s}")
    for label, motion, target in (("moving forces", "prescribed", None),
                                  ("magnet_c, P/g each", "free", 5.0),
                                  ("wheel, P/g each", "free", 8.0)):
        s = out[label].summary
        r = t[label] / t["moving forces"]
        verdict = "" if target is None else (f"   (target <= {target:g}: "
                                             f"{'met' if r <= target else 'NOT met'})")
        print(f"   {label:22s} {motion:10s} {s['n_steps']:7d} {t[label]:8.2f} {r:8.2f} "
              f"{s['velocity_drop_pct']:15.3e} {s['energy_residual']:9.1e}{verdict}")
    pair = Train([Vehicle(model="magnet_c", mass=3000.0, force_y=-60e3)] * 2, [0.0, 2.5])
    g1 = hslm_span()
    runs = {"30 spans": lambda: vsi.simulate(g30, pair, SPEED, "free"),
            "1 span": lambda: vsi.simulate(g1, pair, SPEED, "free")}
    t, out = _interleaved(runs, rounds)
    r = t["30 spans"] / (30.0 * t["1 span"])
    print(f"   two magnet_c 2.5 m apart, 300 km/h: 30 spans {t['30 spans']:.3f} s, one span "
          f"{t['1 span']:.4f} s; 30 spans / (30 x one span) = {r:.2f}   (target <= 1.5: "
          f"{'met' if r <= 1.5 else 'NOT met'})")


def section_profile(rounds: int) -> None:
    g = hslm_span()
    profile = vsi.Irregularity.from_psd("fra", track_class=5, seed=1)
    rough = vsi.Guideway(spans=g.spans, EI=g.EI, EA=g.EA, mass_per_length=g.mass_per_length,
                         layout=g.layout, damping_ratio=g.damping_ratio, irregularity=profile)
    print("\n4. a track profile: HSLM-A1 as free magnet_c blocks, 300 km/h, over the span of "
          f"1. with and without an FRA class 5 profile (seed 1), CPU time, median of {rounds} "
          "interleaved rounds")
    train = hslm("A1", model="magnet_c")
    runs = {"smooth": lambda: vsi.simulate(g, train, SPEED, "free"),
            "FRA class 5": lambda: vsi.simulate(rough, train, SPEED, "free")}
    t, out = _interleaved(runs, rounds)
    us = {k: 1e6 * t[k] / out[k].summary["n_steps"] for k in runs}
    for k in runs:
        s = out[k].summary
        print(f"   {k:12s} {s['n_steps']:6d} steps {us[k]:8.2f} us/step, deck acc. "
              f"{s['max_deck_acceleration']:.4f} m/s2, contact-force ratio "
              f"{s['max_contact_force_ratio']:.4f}, residual {s['energy_residual']:.1e}")
    r = us["FRA class 5"] / us["smooth"]
    print(f"   a step with the profile / without = {r:.3f}   (target <= 1.15: "
          f"{'met' if r <= 1.15 else 'NOT met'})")
    times = []
    for seed in range(2, 2 + max(rounds, 3)):
        t0 = time.perf_counter()
        p = vsi.Irregularity.from_psd("fra", track_class=5, seed=seed, length=20000.0)
        s0, ds, coef = p.kernel_table(0.0, 20000.0)
        times.append(time.perf_counter() - t0)
    gen = statistics.median(times)
    print(f"   a 20 km FRA class 5 profile and its kernel table ({coef.shape[0]} cells of "
          f"{ds:g} m): {1e3 * gen:.0f} ms, median of {len(times)} seeds   (target < 1 s: "
          f"{'met' if gen < 1.0 else 'NOT met'})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--sections", nargs="*", type=int, default=[1, 2, 3, 4],
                    help="the sections to run (default: all)")
    args = ap.parse_args(argv)
    repeats = 3 if args.quick else 9
    print(f"vsi train benchmark ({'quick' if args.quick else 'full'}); vsi {vsi.__version__}, "
          f"Python {platform.python_version()}, {platform.machine()}, "
          f"{time.strftime('%Y-%m-%d')}\n")
    if 1 in args.sections:
        section_hslm(repeats)
    if 2 in args.sections:
        section_blocks(repeats)
        section_step_sizes(repeats)
    if 3 in args.sections:
        section_viaduct(3 if args.quick else 5)
    if 4 in args.sections:
        section_profile(repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

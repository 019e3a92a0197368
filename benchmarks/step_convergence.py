"""Convergence in the step of trains with inertia (issue 20, item 2).

Run from the project folder:  .venv/bin/python benchmarks/step_convergence.py [--quick]
(the tables of docs/step_convergence.md: ``--csv FILE`` keeps every number).

A benchmark, not a test: nothing is asserted. For every case (a train of blocks with inertia
over the deck of ``config/hslm.yaml``, one 20 m span or a chain of three) it runs candidate
steps and, for each, a reference at an eighth of that step (``dt`` given), and prints the
errors of the candidate against its reference of

* ``acc``:  the deck's midspan acceleration extreme (modes <= f_c, the deck check's quantity:
  ``result.spans["max_acceleration_midspan"]``), relative, the largest over the spans;
* ``defl``: the midspan deflection extreme (``spans["max_deflection_midspan"]``), ditto;
* ``Fmax``, ``Fmin``: every block's largest and smallest vertical contact force relative to
  itself (from the ratios to its static load in ``result.blocks``), the largest over the
  blocks; ``Fmin/P0``: the smallest force's error in units of the block's static load;
* ``dv``:   the speed lost, ``entry_speed - exit_speed``, relative to itself.

The rule is held to ``acc``, ``defl``, ``Fmax``, ``Fmin/P0`` and ``dv`` (``HELD``): near a
loss of contact the smallest force goes through zero, and its error relative to itself is
unbounded at any step (it is printed, not held).

Candidates: ``m dt0`` with ``dt0 = min(1 / (64 f_ax), h / (128 v0))`` the one-vehicle
default (the trains' default before issue 20), given as ``dt``; ``default``: the package's
default step of the train (no step option), whatever its rule.

The speed lost is small (at most 1e-4 of the speed here, and for blocks with an offset on a
chain even a gain of 2e-6): ``noise`` is the change of the candidate's speed lost, relative
to itself, when its Newton tolerance goes from the default 1e-10 to 1e-12, the part of ``dv``
that is not the step's (at most 5e-5 % of it in the full run: Newton's tolerance does not
limit the 1 %).

One process, one run at a time (run it under ``nice -n 10`` on a shared machine).
"""

from __future__ import annotations

import argparse
import csv
import platform
import time

import numpy as np

import vsi
from vsi import Suspension, Train, Vehicle
from vsi.run.simulate import _lowest
from vsi.trains import G, coach_length, hslm, hslm_parameters

# the deck of config/hslm.yaml: 20 m, EI for f1 = 4 Hz with 15 t/m, EA = 1e10 N, 1 % damping
SPAN, EI, EA, MU, ZETA = 20.0, 1.5563e10, 1.0e10, 15000.0, 0.01
TIGHT_TOL = 1e-12
N_EL = 16  # elements per span, the default
QUANTITIES = ("acc", "defl", "Fmax", "Fmin", "Fmin/P0", "dv")
# the quantities the rule is chosen on (Fmin relative to itself is reported, not held: see
# the module's docstring)
HELD = ("acc", "defl", "Fmax", "Fmin/P0", "dv")
TARGET = 0.01

# block models: HSLM blocks of mass P/g (and these fields)
MODELS = {
    "magnet_c": {},
    "magnet_a": {"offset": 1.0},
    # a wheelset's inertia, its centre of mass 1 m above the beam's centroid: its contact
    # couples the deck's rotation (Rbar u2_S) into the train's motion. (hslm(name, "wheel")
    # as it comes, Rbar = 0 and no rotary inertia, gives magnet_c's numbers to four digits
    # here: measured, and left out.)
    "wheel": {"rotary_inertia": 1000.0, "wheel_radius": 0.46, "offset": 1.0},
}

UNSPRUNG = 2000.0  # kg: the unsprung mass of a sprung HSLM axle
SPRUNG_HZ, SPRUNG_ZETA = 1.5, 0.2  # its suspension's frequency and damping ratio


def deck(n_spans: int) -> vsi.Guideway:
    return vsi.Guideway(spans=[SPAN] * n_spans, EI=EI, EA=EA, mass_per_length=MU,
                        layout="simply_supported", damping_ratio=ZETA)


def sprung_hslm(name: str, model: str) -> Train:
    """HSLM ``name`` with each axle an unsprung block of 2 t carrying the rest of ``P/g`` on
    a 1.5 Hz suspension (20 % damping), the axle's load ``P`` split between the two."""
    base = hslm(name, model=model, **MODELS[model])
    P = hslm_parameters(name)[3]
    m_s = P / G - UNSPRUNG
    k = m_s * (2.0 * np.pi * SPRUNG_HZ) ** 2
    c = 2.0 * SPRUNG_ZETA * np.sqrt(k * m_s)
    fields = {**MODELS[model], "model": model, "mass": UNSPRUNG, "force_y": -UNSPRUNG * G}
    block = Vehicle(**fields)
    susp = Suspension(mass=m_s, stiffness=k, damping=c, force_y=-m_s * G)
    return Train([block] * base.n_blocks, base.positions, [susp] * base.n_blocks,
                 name=f"{base.name} sprung")


def readme_bogie() -> Train:
    """The README's bogie: two magnet_c blocks 2.5 m apart with sprung masses."""
    return Train([Vehicle(model="magnet_c", mass=2000.0, force_y=-20e3)] * 2, [0.0, 2.5],
                 [Suspension(mass=8000.0, stiffness=1.2e6, damping=2e4, force_y=-78.5e3)] * 2,
                 name="bogie")


def cases(quick: bool) -> list[tuple[str, Train, int, float]]:
    """``(label, train, n_spans, km/h)``: speeds 100 ... 400 km/h and each HSLM train's first
    resonance ``f1 D`` (of the empty deck); HSLM-A10 on one span only, the sprung HSLM-A1
    at 100, 300 km/h and resonance on three."""
    out = []
    models = ("magnet_c", "wheel") if quick else tuple(MODELS)
    for n in (1, 3):
        trains = ("A1",) if quick or n > 1 else ("A1", "A10")
        for name in trains:
            res = 3.6 * 4.0 * coach_length(name)
            speeds = (100.0, 300.0, res) if quick else (100.0, 200.0, 300.0, 400.0, res)
            for model in models:
                train = hslm(name, model=model, **MODELS[model])
                for kmh in speeds:
                    out.append((f"{name} {model}", train, n, kmh))
            if not quick and name == "A1":
                for model in ("magnet_c", "wheel"):
                    for kmh in (speeds if n == 1 else (100.0, 300.0, res)):
                        out.append((f"A1 sprung {model}", sprung_hslm(name, model), n, kmh))
        if not quick:
            for kmh in (100.0, 200.0, 300.0, 400.0):
                out.append(("bogie magnet_c", readme_bogie(), n, kmh))
    return out


def group_of(label: str) -> str:
    """The kind of block of a case: its label without the HSLM train's name."""
    return label.split(" ", 1)[1] if label.startswith("A") else label


def measure(r) -> dict:
    s = r.summary
    return {"status": r.status, "acc": np.asarray(r.spans["max_acceleration_midspan"], float),
            "defl": np.asarray(r.spans["max_deflection_midspan"], float),
            "Fmax": np.asarray(r.blocks["max_contact_force_ratio"], float),
            "Fmin": np.asarray(r.blocks["min_contact_force_ratio"], float),
            "dv": s["entry_speed"] - s["exit_speed"], "n_steps": s["n_steps"], "dt": s["dt"],
            "lost": bool(s["contact_lost"])}


def rel(a, b) -> float:
    a, b = np.atleast_1d(a), np.atleast_1d(b)
    with np.errstate(invalid="ignore", divide="ignore"):
        return float(np.nanmax(np.abs(a - b) / np.abs(b)))


def errors(c: dict, ref: dict) -> dict:
    e = {q: rel(c[q], ref[q]) for q in ("acc", "defl", "Fmax", "Fmin")}
    e["dv"] = rel(c["dv"], ref["dv"]) if ref["dv"] else 0.0  # 0 in prescribed motion
    e["Fmin/P0"] = float(np.nanmax(np.abs(c["Fmin"] - ref["Fmin"])))
    return e


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="magnet_c and wheel HSLM-A1 at 100, 300 km/h and resonance")
    ap.add_argument("--multipliers", default="1,2,4,8,16",
                    help="candidate steps m dt0 (default 1,2,4,8,16)")
    ap.add_argument("--motion", default="free", choices=("free", "prescribed"))
    ap.add_argument("--only", default=None, help="cases whose label contains this")
    ap.add_argument("--csv", default=None, help="write every error to this file")
    args = ap.parse_args(argv)
    ms = [float(x) for x in args.multipliers.split(",")]
    # a candidate: (name, multiplier of dt0) or (name, None): the package's default step
    cands = [(f"{m:g}dt0", m) for m in ms] + [("default", None)]
    todo = [c for c in cases(args.quick) if args.only is None or args.only in c[0]]
    print(f"vsi step convergence of trains with inertia "
          f"({'quick' if args.quick else 'full'}); vsi {vsi.__version__}, Python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"deck of config/hslm.yaml (20 m, f1 = 4 Hz, 15 t/m, zeta = 1 %, 16 elements); "
          f"{len(todo)} cases; candidates: "
          + ", ".join(n for n, _ in cands)
          + f"; each against a run at an eighth of its step; motion {args.motion}; errors in %, "
          "the largest of " + ", ".join(HELD) + " per candidate, and its quantity")
    t_start = time.perf_counter()
    rows = []
    head = f"{'case':22s} {'spans':>5s} {'km/h':>6s} " + " ".join(f"{n:>15s}" for n, _ in cands)
    print(head)
    for label, train, n, kmh in todo:
        g = deck(n)
        cache = {}

        h = SPAN / N_EL
        dt0 = min(1.0 / (64.0 * _lowest(g, N_EL)[1]), h / (128.0 * kmh / 3.6))

        def run(dt, tol=1e-10):
            key = (dt, tol)
            if key not in cache:
                opts = {} if dt is None else {"dt": dt}
                cache[key] = measure(vsi.simulate(g, train, kmh / 3.6, args.motion,
                                                  newton_tol=tol, **opts))
            return cache[key]

        cells = []
        for name, m in cands:
            c = run(None if m is None else m * dt0)
            ref = run(c["dt"] / 8.0)
            tight = run(None if m is None else m * dt0, TIGHT_TOL)
            e = errors(c, ref)
            ok = c["status"] == ref["status"] == "exited"
            noise = rel(c["dv"], tight["dv"]) if tight["dv"] else 0.0
            rows.append({"case": label, "spans": n, "kmh": kmh, "candidate": name,
                         "dt": c["dt"], "dt/dt0": c["dt"] / dt0,
                         "n_steps": c["n_steps"], "ref_n_steps": ref["n_steps"],
                         "status": c["status"], "ref_status": ref["status"],
                         "contact_lost": c["lost"] or ref["lost"], "dv_ref": ref["dv"],
                         **{q: e[q] for q in QUANTITIES}, "dv_noise": noise})
            worst = max(HELD, key=lambda q: e[q])
            cells.append(f"{100 * e[worst]:7.3f} {worst:7s}" if ok else f"{'not exited':>15s}")
        lost = any(r["contact_lost"] for r in rows[-len(cands):])
        print(f"{label:22s} {n:5d} {kmh:6.1f} " + " ".join(f"{x:>15s}" for x in cells)
              + ("  contact lost" if lost else ""), flush=True)
    print(f"\n{len(todo)} cases in {time.perf_counter() - t_start:.0f} s\n")

    groups = {}
    for r in rows:
        groups.setdefault(group_of(r["case"]), []).append(r)
    print("largest error (%) over the cases, per candidate and quantity, and where "
          f"(noise: the speed lost's change from Newton tolerance 1e-10 to {TIGHT_TOL:g}, % of "
          "itself); 'all' is every case, then each kind of block")
    print(f"{'candidate':10s} {'blocks':18s} "
          + " ".join(f"{q:>7s}" for q in QUANTITIES)
          + f" {'noise':>8s}  {'<1 %':4s} worst case")
    for name, _ in cands:
        kept = [r for r in rows if not r["contact_lost"]]
        for gname, grows in [("all", rows), ("all, contact kept", kept), *groups.items()]:
            sel = [r for r in grows if r["candidate"] == name]
            if not sel:
                continue
            worst = {q: max(sel, key=lambda r: r[q]) for q in QUANTITIES}
            top = max(HELD, key=lambda q: worst[q][q])
            w = worst[top]
            met = all(r[q] < TARGET for r in sel for q in HELD) and all(
                r["status"] == r["ref_status"] == "exited" for r in sel)
            print(f"{name if gname == 'all' else '':10s} {gname:18s} "
                  + " ".join(f"{100 * worst[q][q]:7.3f}" for q in QUANTITIES)
                  + f" {100 * max(r['dv_noise'] for r in sel):8.1e}  {'yes' if met else 'NO':4s} "
                  f"{top}: {w['case']}, {w['spans']} span(s), {w['kmh']:g} km/h")
    lost = sorted({(r["case"], r["spans"], r["kmh"]) for r in rows if r["contact_lost"]})
    print("contact lost (wheels): " + ("; ".join(f"{c} {n} span(s) {k:g} km/h"
                                               for c, n, k in lost) if lost else "none"))
    dv = [r["dv_ref"] / (r["kmh"] / 3.6) for r in rows]
    print(f"speed lost / entry speed: {min(dv):.1e} to {max(dv):.1e}")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

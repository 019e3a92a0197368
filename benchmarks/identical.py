"""Every output of a fixed set of runs, saved byte for byte, and two such sets compared.

A refactoring of the kernels must change no number. Run this before and after it:

    .venv/bin/python benchmarks/identical.py save before.npz
    .venv/bin/python benchmarks/identical.py save after.npz
    .venv/bin/python benchmarks/identical.py compare before.npz after.npz

``save`` runs one-vehicle cases (every model, free and prescribed, linear and second-order
contact, one span, chains stepped modally and whole, continuous guideways, damping, contact
loss, a stall, a user step, time and step limits, a failed Newton iteration, non-finite
state) and train cases (moving forces, magnets, wheels, suspensions, damping, both layouts,
free and prescribed, simultaneous changes, a train longer than the guideway, contact loss
stops, limits), and stores every array of their results through the public API: the summary,
the history, the span table, the block table and the blocks' forces. ``compare`` reports
every array that differs in its bytes (NaNs compare by their bits), and exits 1 if any does.
Not a test: it is the check a change of the kernels' code is held to, run by hand.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import vsi
from vsi import Guideway, Suspension, Train, Vehicle
from vsi.trains import hslm


def _paper():
    return Guideway(spans=[24.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                    layout="simply_supported")


def _wheel(**kw):
    base = dict(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                offset=0.9, force_x=0.0, force_y=-600e3, torque=0.0)
    base.update(kw)
    return Vehicle(**base)


def _chain(n, layout="simply_supported", **kw):
    return Guideway(spans=[24.0] * n, EI=1e9, EA=5e9, mass_per_length=1250.0, layout=layout,
                    **kw)


def vehicle_cases():
    g, w = _paper(), _wheel()
    magnet = Vehicle(model="magnet_c", mass=3000.0, force_y=-600e3)
    magnet_a = Vehicle(model="magnet_a", mass=3000.0, offset=0.5, force_y=-600e3,
                       force_x=2e4)
    force = Vehicle(model="force", mass=0.0, force_y=-600e3)
    magnet_b = Vehicle(model="magnet_b", mass=3000.0, force_y=-600e3, force_x=2e4)
    for v0 in (1.0, 20.0, 50.0, 100.0):
        for motion in ("free", "prescribed"):
            yield f"paper-{v0}-{motion}", g, w, v0, motion, {}
    yield "paper-second-order", g, w, 100.0, "free", {"contact": "second_order"}
    yield "magnet_c", g, magnet, 80.0, "free", {}
    yield "magnet_a", g, magnet_a, 80.0, "free", {}
    yield "magnet_b", g, magnet_b, 80.0, "free", {}
    yield "force", g, force, 80.0, "prescribed", {}
    yield "torque", g, _wheel(torque=5e3), 60.0, "free", {}
    for free_spans in ("modal", "integrated"):
        yield f"chain-{free_spans}", _chain(3), w, 90.0, "free", {"free_spans": free_spans}
        yield (f"chain-damped-{free_spans}", _chain(3, damping_ratio=0.02), w, 70.0,
               "prescribed", {"free_spans": free_spans})
    yield "continuous", _chain(3, "continuous"), w, 90.0, "free", {}
    yield "continuous-damped", _chain(2, "continuous", damping_ratio=0.03), magnet, 60.0, \
        "free", {}
    yield "user-dt", g, w, 50.0, "free", {"dt": 2e-4}
    yield "elements-7", g, w, 50.0, "free", {"elements_per_span": 7}
    heavy = _wheel(mass=3e5, rotary_inertia=1e4, force_y=-3e6)
    yield "contact-loss", g, _wheel(force_y=-2e4, mass=3000.0), 100.0, "free", {}
    yield "contact-loss-stop", g, _wheel(force_y=-2e4), 100.0, "free", \
        {"stop_on_contact_loss": True}
    yield "heavy", g, heavy, 30.0, "free", {}
    yield "stall", g, _wheel(force_x=-4e5), 5.0, "free", {}
    yield "t_max", g, w, 50.0, "free", {"t_max": 0.1}
    yield "max_steps", g, w, 50.0, "free", {"max_steps": 300}
    yield "newton-fail", g, w, 50.0, "free", {"newton_max_iter": 1, "newton_tol": 1e-12}
    yield "non-finite", g, _wheel(force_y=-1e300), 50.0, "free", {}


def train_cases():
    L, f1, mu = 20.0, 4.0, 15000.0
    EI = (2.0 * np.pi * f1 / (np.pi / L) ** 2) ** 2 * mu
    deck = Guideway(spans=[L], EI=EI, EA=1e10, mass_per_length=mu,
                    layout="simply_supported", damping_ratio=0.01)
    chain = Guideway(spans=[12.0] * 3, EI=EI, EA=1e10, mass_per_length=mu,
                     layout="simply_supported", damping_ratio=0.02)
    cont = Guideway(spans=[12.0] * 3, EI=EI, EA=1e10, mass_per_length=mu,
                    layout="continuous", damping_ratio=0.02)
    g = _paper()
    w = _wheel()
    magnet = Vehicle(model="magnet_c", mass=2000.0, force_y=-20e3)
    sus = Suspension(mass=8000.0, stiffness=1.2e6, damping=2e4, force_y=-78.5e3)
    yield "hslm-a1-forces", deck, hslm("HSLM-A1"), 300 / 3.6, "prescribed", {}
    yield "hslm-a1-magnets", deck, hslm("HSLM-A1", model="magnet_c"), 300 / 3.6, "free", {}
    yield "hslm-a3-wheels-chain", chain, hslm("HSLM-A3", model="magnet_c"), 250 / 3.6, \
        "free", {}
    yield "two-wheels-12", g, Train([w, w], [0.0, 12.0]), 50.0, "free", {}
    yield "two-wheels-span", g, Train([w, w], [0.0, 24.0]), 50.0, "free", {}
    yield "two-wheels-100", g, Train([w, w], [0.0, 12.0]), 100.0, "free", {}
    yield "bogies", deck, Train([magnet] * 4, [0.0, 2.5, 17.5, 20.0], [sus] * 4), 60.0, \
        "free", {}
    mixed = Train([w, magnet, Vehicle(model="force", mass=0.0, force_y=-1e5), w],
                  [0.0, 3.0, 6.0, 12.0], [sus, None, None, sus])
    for name, guideway in (("chain", chain), ("continuous", cont)):
        for motion in ("free", "prescribed"):
            for v0 in (5.0, 60.0):
                yield f"mixed-{name}-{motion}-{v0}", guideway, mixed, v0, motion, {}
                if name == "chain":
                    # the whole chain stepped: the check the modal form is held to
                    yield (f"mixed-{name}-{motion}-{v0}-integrated", guideway, mixed, v0,
                           motion, {"free_spans": "integrated"})
    yield "mixed-chain-integrated", chain, mixed, 40.0, "free", {"free_spans": "integrated"}
    viaduct = Guideway(spans=[12.0] * 6, EI=EI, EA=1e10, mass_per_length=mu,
                       layout="simply_supported")
    for free_spans in ("modal", "integrated"):
        yield (f"viaduct-magnets-{free_spans}", viaduct, Train([magnet] * 3, [0.0, 2.5, 12.0]),
               70.0, "free", {"free_spans": free_spans})
        yield (f"viaduct-wheels-damped-{free_spans}", chain, Train([w, w], [0.0, 12.0]), 60.0,
               "free", {"free_spans": free_spans})
        yield (f"hslm-a3-chain-{free_spans}", chain, hslm("HSLM-A3", model="magnet_c"),
               250 / 3.6, "free", {"free_spans": free_spans})
    yield "magnets-user-dt", g, Train([magnet] * 10, list(np.arange(10) * 0.5)), 100.0, \
        "free", {"dt": 5e-5}
    yield "long-train", g, hslm("HSLM-A1", model="magnet_c"), 80.0, "free", {}
    yield "loss-stop", g, Train([_wheel(force_y=-2e4)] * 2, [0.0, 3.0]), 100.0, "free", \
        {"stop_on_contact_loss": True}
    yield "train-t_max", g, Train([w, w], [0.0, 5.0]), 50.0, "free", {"t_max": 0.1}
    yield "train-max_steps", g, Train([w, w], [0.0, 5.0]), 50.0, "free", {"max_steps": 200}
    yield "train-stall", g, Train([_wheel(force_x=-4e5)] * 2, [0.0, 5.0]), 5.0, "free", {}


def _arrays(prefix, r, out):
    out[f"{prefix}/status"] = np.array(r.status)
    out[f"{prefix}/message"] = np.array(r.message)
    for key, value in r.summary.items():
        out[f"{prefix}/summary/{key}"] = np.asarray(value)
    for table in ("history", "spans", "blocks", "block_forces"):
        frame = getattr(r, table, None)
        if frame is None:
            continue
        if isinstance(frame, dict):
            items = frame.items()
        else:
            items = ((c, frame[c].to_numpy()) for c in frame.columns)
        for column, values in items:
            out[f"{prefix}/{table}/{column}"] = np.asarray(values)


def save(path):
    out = {}
    for kind, cases in (("vehicle", vehicle_cases()), ("train", train_cases())):
        for name, g, v, v0, motion, opts in cases:
            r = vsi.simulate(g, v, v0, motion, **opts)
            _arrays(f"{kind}/{name}", r, out)
            print(f"{kind:8s} {name:32s} {r.status:12s} {len(r.history):7d} rows")
    np.savez(path, **out)
    print(f"{len(out)} arrays, {sum(np.asarray(a).size for a in out.values())} values -> {path}")


def _bytes(a):
    a = np.ascontiguousarray(a)
    if a.dtype == object:
        return repr(a.tolist()).encode()
    return a.dtype.str.encode() + str(a.shape).encode() + a.tobytes()


def compare(a_path, b_path):
    a, b = np.load(a_path, allow_pickle=True), np.load(b_path, allow_pickle=True)
    keys = sorted(set(a.files) | set(b.files))
    bad = [k for k in keys if k not in a.files or k not in b.files
           or _bytes(a[k]) != _bytes(b[k])]
    values = sum(a[k].size for k in a.files)
    for k in bad[:50]:
        print("differs:", k)
    print(f"{len(keys)} arrays, {values} values: {len(bad)} differ")
    return 1 if bad else 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save")
    s.add_argument("path")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = p.parse_args(argv)
    if args.cmd == "save":
        save(args.path)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())

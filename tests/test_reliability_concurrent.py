"""Concurrent cold starts are safe: several processes that start at once on an empty numba
cache each call ``vsi.warm_cache()`` and run a case; none fails, all agree, and the cache they
leave behind loads in a later process."""

import json
import subprocess
import sys

import pytest

from workflow_support import env

pytestmark = pytest.mark.workflow

SCRIPT = """
import json, vsi
vsi.warm_cache()
g = vsi.Guideway(spans=[24.0, 24.0], EI=1.0e9, EA=5.0e9, mass_per_length=1250.0)
v = vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                offset=0.9, force_y=-6.0e5)
r = vsi.simulate(g, v, entry_speed=80.0, elements_per_span=4)
print(json.dumps({k: r.summary[k] for k in ("exit_speed", "max_deflection", "energy_residual")}))
"""


def start(cache):
    return subprocess.Popen([sys.executable, "-c", SCRIPT], env=env(cache),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_processes_starting_together_on_a_cold_cache(tmp_path):
    cache = tmp_path / "numba-cache"
    procs = [start(cache) for _ in range(3)]
    results = []
    for p in procs:
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
        results.append(json.loads(out.strip().splitlines()[-1]))
    assert results[0] == results[1] == results[2]
    assert list(cache.rglob("*.nbi")) and list(cache.rglob("*.nbc"))
    out, err = start(cache).communicate(timeout=600)
    assert json.loads(out.strip().splitlines()[-1]) == results[0], err

"""``vsi simulate`` and ``python -m vsi simulate``: a real subprocess, real files."""

import json
import subprocess
import sys

import pandas as pd
import pytest

import vsi

ARGS = ["--spans", "24", "--layout", "simply_supported", "--EI", "1e9", "--EA", "5e9",
        "--mass-per-length", "1250", "--model", "wheel", "--mass", "3000",
        "--rotary-inertia", "135", "--wheel-radius", "0.3", "--offset", "0.9",
        "--force-y=-600e3", "--entry-speed", "100", "--elements-per-span", "8"]


def _run(*args):
    return subprocess.run([sys.executable, "-m", "vsi", "simulate", *args],
                          capture_output=True, text=True, timeout=300)


def test_options_print_summary_and_write_history(tmp_path):
    out = tmp_path / "h.parquet"
    p = _run(*ARGS, "--json", "--history", str(out))
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    g = vsi.Guideway(spans=[24.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout="simply_supported")
    v = vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                    offset=0.9, force_y=-600e3)
    direct = vsi.simulate(g, v, 100.0, elements_per_span=8)
    assert summary["exit_speed"] == pytest.approx(direct.summary["exit_speed"], rel=1e-12)
    history = pd.read_parquet(out)
    assert len(history) == len(direct.history)
    assert not list(tmp_path.glob(".*tmp"))  # the temporary file was renamed into place


def test_case_file_reads_exponents_as_numbers(tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text("guideway: {spans: [24.0], EI: 1.0e9, EA: 5.0e9, mass_per_length: 1250.0,"
                    " layout: simply_supported}\nvehicle: {model: magnet_c, mass: 3000.0,"
                    " force_y: -6.0e+5}\nentry_speed: 50\nsolver: {elements_per_span: 4}\n")
    p = _run(str(case))
    assert p.returncode == 0, p.stderr
    assert "exited" in p.stdout


@pytest.mark.parametrize("extra, field", [
    (["--mass", "-3"], "mass"),
    (["--motion", "freee"], "did you mean 'free'"),
    (["--dt", "0"], "dt"),
    (["--layout", "continous"], "continous"),
])
def test_bad_input_exits_2_without_traceback(extra, field):
    p = _run(*ARGS, *extra)
    assert p.returncode == 2
    assert field in p.stderr and "Traceback" not in p.stderr


def test_unknown_case_key(tmp_path):
    case = tmp_path / "case.json"
    case.write_text(json.dumps({"guideway": {"spans": [24.0]}, "entry_sped": 10}))
    p = _run(str(case))
    assert p.returncode == 2 and "did you mean 'entry_speed'" in p.stderr

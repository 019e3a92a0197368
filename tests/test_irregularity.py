"""Track profiles (``vsi.Irregularity``) against their formulas.

Random profiles: the PSD of generated samples (Welch, octave by octave) and their variance
against the spectra written out here, ``S = k A_v W_c^2 / (W^2 (W^2 + W_c^2))`` (FRA) and
``S = A_v W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2))`` (German), integrated by ``quad``; the
profile against the documented sum of harmonics with phases drawn here; the same bits from the
same seed in another process. Closed forms of the harmonic and the bump, the kernel table
against them, its C^2 continuity, the CSV reader's refusals and every constructor's.
"""

import hashlib
import json
import os
import pickle
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.signal import welch

import vsi
from vsi.irregularity import Irregularity, table_elevation

ROOT = Path(__file__).resolve().parents[1]
TWO_PI = 2.0 * np.pi

FRA_AV_CM2 = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}


def s_fra(w, track_class):
    av, wc = FRA_AV_CM2[track_class] * 1e-4, 0.8245
    return 0.25 * av * wc**2 / (w**2 * (w**2 + wc**2))


def s_german(w, av):
    wc, wr = 0.8246, 0.0206
    return av * wc**2 / ((w**2 + wr**2) * (w**2 + wc**2))


SPECTRA = {"fra5": (dict(spectrum="fra", track_class=5), lambda w: s_fra(w, 5)),
           "fra1": (dict(spectrum="fra", track_class=1), lambda w: s_fra(w, 1)),
           "german_low": (dict(spectrum="german_low"), lambda w: s_german(w, 4.032e-7)),
           "german_high": (dict(spectrum="german_high"), lambda w: s_german(w, 1.080e-6))}


def grid_samples(p, length):
    """The profile at its own samples over one period (the spline's knots)."""
    h = p.resolution
    return p.elevation(h * np.arange(round(length / h)))


# --- random profiles -------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["fra5", "german_low"])
def test_psd_of_random_profiles_follows_the_spectrum_octave_by_octave(name):
    kwargs, spectrum = SPECTRA[name]
    length, dx, nperseg, seeds = 20000.0, 0.125, 8192, (1, 2, 3)
    w_lo, w_hi = TWO_PI / 80.0, TWO_PI / 1.0
    psd = 0.0
    for seed in seeds:
        p = Irregularity.from_psd(seed=seed, length=length, **kwargs)
        r = p.elevation(np.arange(0.0, length, dx))
        w, pxx = welch(r, fs=TWO_PI / dx, nperseg=nperseg, detrend=False)  # per rad/m
        psd = psd + pxx / len(seeds)
    dw, n_segments = w[1] - w[0], 2 * length / (nperseg * dx) - 1
    edges = list(w_lo * 2.0 ** np.arange(7)) + [w_hi]
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        # the profile has no power outside the band: the window's leakage across its ends is
        # counted in the end octaves
        sel = (w >= (a if k else 0.0)) & (w < (b if k < len(edges) - 2 else np.inf))
        estimate, exact = psd[sel].sum() * dw, quad(spectrum, a, b)[0]
        # a Welch band power averages n_bins x n_segments x n_seeds periodogram values: 3 of
        # their relative standard errors, 1/sqrt(that) (13 bins in the lowest octave: 7.7 %;
        # 1.4 % in the sixth); the harmonic sum's own bias, lambda_max / (2 length), is 0.2 %
        n_bins = np.count_nonzero((w >= a) & (w < b))
        tol = 3.0 / np.sqrt(n_bins * n_segments * len(seeds))
        assert estimate == pytest.approx(exact, rel=tol), (k, a, b, estimate / exact - 1, tol)


@pytest.mark.parametrize("name", list(SPECTRA))
def test_variance_is_the_integral_of_the_spectrum_over_the_band(name):
    kwargs, spectrum = SPECTRA[name]
    length, band = 20000.0, (1.0, 80.0)
    p = Irregularity.from_psd(seed=11, length=length, wavelengths=band, **kwargs)
    variance = np.mean(grid_samples(p, length) ** 2)  # a full period: mean of r^2
    # exactly sum_j S(W_j) dW over the harmonics j dW in the band (the phases drop out)
    dw = TWO_PI / length
    j = np.arange(int(np.ceil(length / band[1])), int(np.floor(length / band[0])) + 1)
    assert variance == pytest.approx(np.sum(spectrum(j * dw)) * dw, rel=1e-9)
    assert p.rms == pytest.approx(np.sqrt(variance), rel=1e-9)
    # and the integral, to the Riemann sum's end terms: dW S(W_lo) / 2 over the integral of
    # ~1/W^2 from W_lo is lambda_max / (2 length) = 0.2 %
    integral = quad(spectrum, TWO_PI / band[1], TWO_PI / band[0], limit=200)[0]
    assert variance == pytest.approx(integral, rel=2 * band[1] / (2 * length))


def test_profile_is_the_documented_sum_of_harmonics():
    length, band, seed = 600.0, (2.0, 50.0), 5
    p = Irregularity.from_psd("fra", track_class=3, seed=seed, length=length, wavelengths=band)
    dw = TWO_PI / length
    j = np.arange(int(np.ceil(length / band[1])), int(np.floor(length / band[0])) + 1)
    a = np.sqrt(2.0 * s_fra(j * dw, 3) * dw)
    phi = np.random.default_rng(seed).uniform(0.0, TWO_PI, j.size)
    s = np.linspace(-700.0, 1500.0, 3001)  # periodic: the approach and beyond one period
    exact = (a[:, None] * np.cos(np.outer(j * dw, s) + phi[:, None])).sum(axis=0)
    rms = np.sqrt(0.5 * np.sum(a**2))
    # the cubic spline at lambda_min / 32 a sample: 2e-5 of the shortest waves' amplitude
    assert np.max(np.abs(p.elevation(s) - exact)) < 1e-5 * rms
    slope = -(a[:, None] * (j * dw)[:, None] * np.sin(np.outer(j * dw, s) + phi[:, None])).sum(0)
    assert np.max(np.abs(p.slope(s) - slope)) < 1e-3 * np.max(np.abs(slope))


def test_random_profile_is_the_periodic_spline_through_its_samples():
    p = Irregularity.from_psd("german_high", seed=2, length=300.0, wavelengths=(1.5, 60.0))
    h = p.resolution
    x = h * np.arange(round(300.0 / h) + 1)
    y = p.elevation(x)
    y[-1] = y[0]  # the same point, a period on
    cs = CubicSpline(x, y, bc_type="periodic")
    s = np.linspace(0.0, 300.0, 20011)
    for d, f in enumerate((p.elevation, p.slope, p.curvature)):
        ref = cs(s, d)
        assert np.max(np.abs(f(s) - ref)) < 1e-9 * np.max(np.abs(ref))
    assert h <= 1.5 / 32


def test_same_seed_gives_the_same_bits_in_another_process():
    code = ("import hashlib; from vsi.irregularity import Irregularity as I; "
            "p = I.from_psd('fra', track_class=5, seed=7, length=3000.0); "
            "s0, ds, c = p.kernel_table(-100.0, 2500.0); "
            "print(hashlib.sha256(c.tobytes()).hexdigest(), repr(s0), repr(ds))")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    p = Irregularity.from_psd("fra", track_class=5, seed=7, length=3000.0)
    s0, ds, c = p.kernel_table(-100.0, 2500.0)
    assert out == [hashlib.sha256(c.tobytes()).hexdigest(), repr(s0), repr(ds)]
    again = Irregularity.from_psd("fra", track_class=5, seed=7, length=3000.0)
    assert again.kernel_table(-100.0, 2500.0)[2].tobytes() == c.tobytes()


def test_another_seed_is_nearly_uncorrelated():
    length = 20000.0
    r1, r2 = (grid_samples(Irregularity.from_psd("fra", track_class=5, seed=seed,
                                                 length=length), length) for seed in (1, 2))
    assert not np.array_equal(r1, r2)
    # ~3 length / lambda_max = 750 harmonics carry the variance: the correlation of
    # independent phases scatters by ~1/sqrt(2 x 750) = 0.026
    assert abs(np.corrcoef(r1, r2)[0, 1]) < 0.1


# --- closed forms ----------------------------------------------------------------------------
def test_harmonic_closed_form():
    A, lam, phi = 2e-3, 12.0, 0.7
    p = Irregularity.harmonic(A, lam, phi)
    s = np.linspace(-50.0, 50.0, 101).reshape(1, 101)
    k = TWO_PI / lam
    np.testing.assert_allclose(p.elevation(s), A * np.cos(k * s + phi), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p.slope(s), -A * k * np.sin(k * s + phi), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p.curvature(s), -A * k**2 * np.cos(k * s + phi), atol=1e-15)
    assert p.elevation(s).shape == (1, 101) and p.elevation(3.0).shape == ()
    assert p.resolution == lam / 32


def test_bump_closed_form_is_zero_outside_and_c1_at_its_ends():
    h, length, start = -4e-3, 3.0, 10.0
    p = Irregularity.bump(h, length, start)
    k = TWO_PI / length
    s = np.linspace(start, start + length, 31)
    u = k * (s - start)
    np.testing.assert_allclose(p.elevation(s), h / 2 * (1 - np.cos(u)), atol=1e-16)
    np.testing.assert_allclose(p.slope(s), h / 2 * k * np.sin(u), atol=1e-16)
    np.testing.assert_allclose(p.curvature(s), h / 2 * k**2 * np.cos(u), atol=1e-16)
    assert p.elevation(start + length / 2) == pytest.approx(h)
    outside = np.r_[np.linspace(-100.0, start - 1e-12, 50), np.linspace(start + length + 1e-12,
                                                                         200.0, 50)]
    for f in (p.elevation, p.slope, p.curvature):
        assert np.all(f(outside) == 0.0)
    eps = 1e-7
    for end in (start, start + length):  # value and slope tend to 0 from inside
        assert abs(p.elevation(end)) < 1e-15 * abs(h) and abs(p.slope(end)) < 1e-15 * abs(h) * k
        inside = end + eps if end == start else end - eps
        assert abs(p.elevation(inside)) < abs(h) * (k * eps) ** 2
        assert abs(p.slope(inside)) < abs(h) * k**2 * eps


def test_dipped_joints_are_centred_on_the_joints():
    g = vsi.Guideway(spans=[20.0, 25.0, 30.0], layout="simply_supported")
    depth, length = 3e-3, 2.0
    p = Irregularity.dipped_joints(g, depth, length)
    joints = [20.0, 45.0]
    assert p.describe()["joints"] == joints
    assert p.describe()["depth"] == depth and p.describe()["length"] == length
    np.testing.assert_allclose(p.elevation(joints), -depth, rtol=1e-14)
    np.testing.assert_allclose(p.slope(joints), 0.0, atol=1e-15)
    for j in joints:
        d = np.linspace(0.0, length / 2, 11)
        np.testing.assert_allclose(p.elevation(j + d), p.elevation(j - d), atol=1e-18)
        np.testing.assert_allclose(p.elevation(j + d),
                                   -depth / 2 * (1 + np.cos(TWO_PI * d / length)), atol=1e-18)
    away = np.r_[np.linspace(-10.0, 18.999, 30), np.linspace(21.001, 43.999, 30),
                 np.linspace(46.001, 90.0, 30)]
    assert np.all(p.elevation(away) == 0.0)
    # duck-typed: anything with a layout and support positions
    duck = SimpleNamespace(layout="simply_supported", support_positions=np.array([0, 5, 10.0]))
    assert Irregularity.dipped_joints(duck, 1e-3, 1.0).describe()["joints"] == [5.0]


def test_dipped_joints_refusals():
    with pytest.raises(ValueError, match="continuous"):
        Irregularity.dipped_joints(vsi.Guideway(spans=[20.0, 20.0]), 1e-3, 1.0)
    with pytest.raises(ValueError, match="one span"):
        Irregularity.dipped_joints(vsi.Guideway(spans=[20.0], layout="simply_supported"),
                                   1e-3, 1.0)
    g = vsi.Guideway(spans=[20.0, 5.0, 20.0], layout="simply_supported")
    with pytest.raises(ValueError, match="overlap"):
        Irregularity.dipped_joints(g, 1e-3, 6.0)
    for depth in (0.0, -1e-3, np.nan):
        with pytest.raises(ValueError, match="depth"):
            Irregularity.dipped_joints(g, depth, 1.0)
    with pytest.raises(ValueError, match="length"):
        Irregularity.dipped_joints(g, 1e-3, 0.0)
    with pytest.raises(ValueError, match="Guideway"):
        Irregularity.dipped_joints("viaduct", 1e-3, 1.0)


def test_profiles_add():
    a = Irregularity.harmonic(1e-3, 10.0)
    b = Irregularity.bump(2e-3, 4.0, 3.0)
    c = Irregularity.from_psd("german_low", seed=1, length=500.0)
    s = np.linspace(-20.0, 40.0, 601)
    total = sum([a, b, c])
    assert total == a + b + c == (a + b) + c == a + (b + c)
    assert total.params == (a, b, c)  # flattened
    for f in ("elevation", "slope", "curvature"):
        np.testing.assert_allclose(getattr(total, f)(s),
                                   sum(getattr(q, f)(s) for q in (a, b, c)), rtol=1e-13)
    assert 0 + a is a and a + 0 is a
    assert total.resolution == min(a.resolution, b.resolution, c.resolution)
    with pytest.raises(TypeError):
        a + 1.0
    assert total.describe()["parts"] == [a.describe(), b.describe(), c.describe()]


def test_hash_and_equality_are_the_spec():
    p = Irregularity.from_psd("fra", track_class=4, seed=3)
    q = Irregularity.from_psd("fra", track_class=4, seed=3, wavelengths=[1, 80],
                              length=np.float64(5000.0))
    assert p == q and hash(p) == hash(q)
    assert "_psd_coef" not in p.__dict__  # hashing and comparing generate nothing
    assert p != Irregularity.from_psd("fra", track_class=4, seed=4)
    assert p != Irregularity.from_psd("fra", track_class=3, seed=3)
    assert Irregularity.harmonic(1e-3, 10) == Irregularity.harmonic(0.001, 10.0, 0.0)
    assert hash(Irregularity.harmonic(1e-3, 10)) == hash(Irregularity.harmonic(0.001, 10.0))
    assert len({p, q, Irregularity.bump(1e-3, 1.0, 0.0)}) == 2
    p.kernel_table(0.0, 100.0)
    restored = pickle.loads(pickle.dumps(p))  # the spec only, not the arrays
    assert restored == p and len(pickle.dumps(p)) < 1000
    assert np.array_equal(restored.elevation([1.0, 2.0]), p.elevation([1.0, 2.0]))


def test_describe_is_json(tmp_path):
    csv_path = tmp_path / "p.csv"
    csv_path.write_text("position_m,elevation_m\n0,0\n1,1e-3\n2,0\n3,-1e-3\n")
    g = vsi.Guideway(spans=[20.0, 20.0], layout="simply_supported")
    profiles = [Irregularity.harmonic(1e-3, 10.0, 0.5), Irregularity.bump(-1e-3, 2.0, 5.0),
                Irregularity.dipped_joints(g, 2e-3, 1.0),
                Irregularity.from_psd("fra", track_class=6, seed=9),
                Irregularity.from_csv(csv_path)]
    for p in profiles + [sum(profiles)]:
        d = p.describe()
        assert json.loads(json.dumps(d)) == d
    d = profiles[3].describe()
    assert (d["kind"], d["seed"], d["track_class"], d["wavelengths"]) == ("psd", 9, 6, [1, 80])
    assert profiles[4].describe()["sha256"] == hashlib.sha256(csv_path.read_bytes()).hexdigest()


# --- the kernel's table ----------------------------------------------------------------------
def check_table(p, s_min, s_max):
    s0, ds, coef = p.kernel_table(s_min, s_max)
    n = coef.shape[0]
    assert coef.dtype == np.float64 and coef.flags.c_contiguous and coef.shape == (n, 4)
    assert s0 <= s_min and s0 + n * ds >= s_max + 2 * ds - 1e-9 * ds
    assert ds <= p.resolution * (1 + 1e-12)
    # C^2 across the cells: value, slope and curvature (times ds^d) at the end of cell i and
    # the start of cell i + 1, to round-off of each (the cells hold values to ~1e-16 of the
    # largest c0, and the curvature terms are ~(k ds)^2 = 0.04 of it at 32 cells a wave)
    c0, c1, c2, c3 = coef.T
    pairs = [(c0 + c1 + c2 + c3, c0), (c1 + 2 * c2 + 3 * c3, c1), (2 * c2 + 6 * c3, 2 * c2)]
    for end, start in pairs:
        assert np.max(np.abs(end[:-1] - start[1:])) < 1e-11 * np.max(np.abs(start))
    return s0, ds, coef


def table_errors(p, s, table):
    return [np.max(np.abs(table_elevation(s, *table, derivative=d) - p._eval(s, d)))
            for d in range(3)]


def test_table_of_a_harmonic_is_within_the_spline_error():
    A, lam = 1e-3, 8.0
    p = Irregularity.harmonic(A, lam, 0.3)
    table = check_table(p, -37.0, 151.3)
    s = np.linspace(-37.0, 151.3, 20001)
    k = TWO_PI / lam
    e0, e1, e2 = table_errors(p, s, table)
    # a clamped cubic spline at lambda / 32: 5/384 (k ds)^4 = 2e-5 of A; its slope and
    # curvature lose one and two orders of k ds
    assert e0 < 1e-4 * A
    assert e1 < 1e-3 * A * k
    assert e2 < 1e-2 * A * k**2


def test_table_of_a_bump():
    h, length, start = 5e-3, 2.0, 1.3
    p = Irregularity.bump(h, length, start)
    table = check_table(p, -10.0, 20.0)
    s0, ds, _ = table
    s = np.linspace(-10.0, 20.0, 30001)
    e0, e1, _ = table_errors(p, s, table)
    # the bump is C^1 only: its curvature jumps by J = h k^2 / 2 at each end, and a C^2
    # spline misses a jump J by ~ J ds^2 / 8 in value and J ds / 2 in slope (ds = length/32)
    J = h / 2 * (TWO_PI / length) ** 2
    assert e0 < J * ds**2 / 8
    assert e1 < J * ds / 2
    # away from the ends (4 cells; a cubic spline's error decays by 2 - sqrt(3) a cell) the
    # curvature is as good as a smooth function's
    far = (np.abs(s - start) > 4 * ds) & (np.abs(s - start - length) > 4 * ds)
    e2 = np.max(np.abs(table_elevation(s[far], *table, derivative=2) - p.curvature(s[far])))
    assert e2 < 1e-2 * J


@pytest.mark.parametrize("extra", [None, Irregularity.harmonic(2e-4, 0.4)])
def test_table_of_a_random_profile_is_its_own_spline(extra):
    p = Irregularity.from_psd("fra", track_class=5, seed=4, length=1000.0)
    if extra is not None:  # a shorter wave: the spline's cells cut in m sub-cells
        p = p + extra
    table = check_table(p, -120.0, 700.0)
    s = np.linspace(-120.0, 700.0, 40001)
    e0, e1, e2 = table_errors(p, s, table)
    if extra is None:  # the same cubics: round-off
        np.testing.assert_array_less([e0, e1, e2], [1e-15, 1e-15, 1e-12])
    else:  # the harmonic's interpolation error, as for a harmonic alone
        k = TWO_PI / 0.4
        np.testing.assert_array_less([e0, e1, e2], [1e-4 * 2e-4, 1e-3 * 2e-4 * k,
                                                    1e-2 * 2e-4 * k**2])


def test_table_limits():
    with pytest.raises(ValueError, match="over the limit of 20,000,000"):
        Irregularity.harmonic(1e-3, 1e-3).kernel_table(0.0, 1000.0)
    with pytest.raises(ValueError, match="s_max"):
        Irregularity.harmonic(1e-3, 1.0).kernel_table(5.0, 5.0)
    s0, ds, coef = Irregularity.harmonic(1e-3, 1.0).kernel_table(0.0, 10.0)
    with pytest.raises(ValueError, match="outside the table"):
        table_elevation(s0 - 1.0, s0, ds, coef)
    with pytest.raises(ValueError, match="derivative"):
        table_elevation(1.0, s0, ds, coef, derivative=3)


# --- measured profiles -----------------------------------------------------------------------
def write_csv(path, rows, header="position_m,elevation_m"):
    path.write_text(header + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return path


def test_csv_of_a_smooth_function_is_interpolated_well(tmp_path):
    A, lam = 5e-3, 50.0
    x = np.arange(-100.0, 400.0 + 1e-9, 1.0)
    rows = [(xi, A * np.sin(TWO_PI * xi / lam), "ignored") for xi in x]
    p = Irregularity.from_csv(write_csv(tmp_path / "m.csv", rows,
                                        "position_m,elevation_m,comment"))
    s = np.linspace(-100.0, 400.0, 5003)
    k = TWO_PI / lam
    # a not-a-knot spline at 1 m: 5/384 (k h)^4 A = 3e-6 A, slope and curvature as a harmonic
    assert np.max(np.abs(p.elevation(s) - A * np.sin(k * s))) < 1e-5 * A
    assert np.max(np.abs(p.slope(s) - A * k * np.cos(k * s))) < 1e-3 * A * k
    assert np.max(np.abs(p.curvature(s) + A * k**2 * np.sin(k * s))) < 2e-2 * A * k**2
    assert p.resolution == pytest.approx(1.0)
    table = check_table(p, -90.0, 390.0)
    sm = np.linspace(-90.0, 390.0, 4001)
    assert np.max(np.abs(table_elevation(sm, *table) - A * np.sin(k * sm))) < 1e-4 * A
    p.check_range(-100.0, 400.0)
    with pytest.raises(ValueError, match=r"\[-100, 400\] m only"):
        p.check_range(-150.0, 300.0)
    with pytest.raises(ValueError, match="m.csv covers"):
        p.kernel_table(0.0, 401.0)


@pytest.mark.parametrize("text, match", [
    ("position,elevation_m\n0,0\n1,0\n2,0\n3,0\n", r"missing column 'position_m'"),
    ("position_m,elev_m\n0,0\n1,0\n2,0\n3,0\n", r"missing column 'elevation_m'"),
    ("position_m,elevation_m\n0,0\n1,nan\n2,0\n3,0\n", r"row 2 \(line 3\): elevation_m"),
    ("position_m,elevation_m\n0,0\n1,0\n2,0\ninf,0\n", r"row 4 \(line 5\): position_m"),
    ("position_m,elevation_m\n0,0\n1,0\nx,0\n3,0\n", r"row 3 \(line 4\): position_m = 'x'"),
    ("position_m,elevation_m\n0,0\n1,0\n1,0\n3,0\n", r"row 3 \(line 4\): position_m = 1\.0 is "
                                                     "not greater"),
    ("position_m,elevation_m\n0,0\n2,0\n1,0\n3,0\n", r"row 3 .*strictly increasing"),
    ("position_m,elevation_m\n0,0\n1,0\n2,0\n", "3 data rows; a cubic spline needs at least 4"),
    ("position_m,elevation_m\n0,0\n1,0\n2,0\n3\n", r"row 4 \(line 5\): elevation_m = ''"),
])
def test_bad_csv_is_refused_naming_the_row_or_column(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        Irregularity.from_csv(path)
    assert "bad.csv" in str(err.value)


def test_csv_missing_or_changed_file(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        Irregularity.from_csv(tmp_path / "none.csv")
    path = write_csv(tmp_path / "m.csv", [(i, 0.0) for i in range(5)])
    p = Irregularity.from_csv(path)
    assert p == Irregularity.from_csv(path) and hash(p) == hash(Irregularity.from_csv(path))
    stored = pickle.dumps(p)
    write_csv(path, [(i, 1e-3) for i in range(5)])
    assert Irregularity.from_csv(path) != p
    with pytest.raises(ValueError, match="content has changed"):
        pickle.loads(stored).elevation(1.0)


# --- refusals --------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(spectrum="frq", track_class=5, seed=1), "did you mean 'fra'"),
    (dict(spectrum="FRA", track_class=5, seed=1), "did you mean 'fra'"),
    (dict(spectrum="german", seed=1), "did you mean 'german_low'"),
    (dict(spectrum="fra", seed=1), "track_class = None.*1 \\(worst\\) to 6"),
    (dict(spectrum="fra", track_class=7, seed=1), "track_class = 7: must be <= 6"),
    (dict(spectrum="fra", track_class=0, seed=1), "track_class = 0: must be >= 1"),
    (dict(spectrum="fra", track_class=2.0, seed=1), "track_class = 2.0: expected an integer"),
    (dict(spectrum="german_low", track_class=3, seed=1), "track_class = 3: .* no classes"),
    (dict(spectrum="fra", track_class=5, seed=-1), "seed = -1: must be >= 0"),
    (dict(spectrum="fra", track_class=5, seed=1.5), "seed = 1.5: expected an integer"),
    (dict(spectrum="fra", track_class=5, seed=True), "seed = True: expected an integer"),
    (dict(spectrum="fra", track_class=5, seed="3"), "seed = '3': expected an integer"),
    (dict(spectrum="fra", track_class=5, seed=None), "seed = None"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(80.0, 1.0)), "increasing"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(1.0, 1.0)), "increasing"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(0.0, 1.0)), r"wavelengths\[0\]"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(1.0, np.inf)),
     r"wavelengths\[1\] = inf"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=5.0), "lambda_min, lambda_max"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(1.0, 2.0, 3.0)), "lambda_min"),
    (dict(spectrum="fra", track_class=5, seed=1, length=50.0), "length = 50.0: must be >= 80"),
    (dict(spectrum="fra", track_class=5, seed=1, length=np.nan), "length = nan"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(60, 80), length=100.0),
     "no harmonic"),
    (dict(spectrum="fra", track_class=5, seed=1, wavelengths=(1e-3, 80), length=1e3),
     "over 20,000,000 samples"),
])
def test_from_psd_refusals(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Irregularity.from_psd(**kwargs)


@pytest.mark.parametrize("make, match", [
    (lambda: Irregularity.harmonic(np.nan, 10.0), "amplitude = nan"),
    (lambda: Irregularity.harmonic(1e-3, 0.0), "wavelength = 0.0: must be > 0"),
    (lambda: Irregularity.harmonic(1e-3, -5.0), "wavelength = -5.0"),
    (lambda: Irregularity.harmonic(1e-3, 10.0, np.inf), "phase = inf"),
    (lambda: Irregularity.harmonic("1mm", 10.0), "amplitude = '1mm': expected a real number"),
    (lambda: Irregularity.bump(np.inf, 1.0, 0.0), "height = inf"),
    (lambda: Irregularity.bump(1e-3, 0.0, 0.0), "length = 0.0: must be > 0"),
    (lambda: Irregularity.bump(1e-3, -1.0, 0.0), "length = -1.0"),
    (lambda: Irregularity.bump(1e-3, 1.0, np.nan), "start = nan"),
    (lambda: Irregularity("wave", (1.0, 2.0, 0.0)), "kind = 'wave'"),
    (lambda: Irregularity("sum", (Irregularity.harmonic(1e-3, 1.0),)), "at least 2"),
    (lambda: Irregularity("sum", (Irregularity.harmonic(1e-3, 1.0), 3)), "not an Irregularity"),
])
def test_constructor_refusals(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_evaluation_refuses_non_finite_coordinates():
    with pytest.raises(ValueError, match="non-finite"):
        Irregularity.harmonic(1e-3, 1.0).elevation([0.0, np.nan])


def test_check_range_refusals():
    p = Irregularity.from_psd("german_low", seed=1, length=2000.0)
    p.check_range(-500.0, 1500.0)  # exactly one period
    with pytest.raises(ValueError, match=r"\[-500, 1600\] m \(2100 m\).*repeats every 2000 m"):
        p.check_range(-500.0, 1600.0)
    with pytest.raises(ValueError, match="repeats every"):
        (p + Irregularity.harmonic(1e-3, 5.0)).kernel_table(0.0, 2500.0)
    with pytest.raises(ValueError, match="s_max"):
        p.check_range(10.0, 0.0)
    for q in (Irregularity.harmonic(1e-3, 5.0), Irregularity.bump(1e-3, 1.0, 0.0)):
        q.check_range(-1e6, 1e6)  # defined everywhere

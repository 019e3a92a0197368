"""Track irregularity: the vertical profile ``r(s)`` of the rail (m, up) along the whole track.

Block ``k``'s vertical contact function becomes ``y2_k = phi2_k(S_k, q) + r(S_k)`` on the
approach, the spans and the departure alike (formulation note, Sec. 7), so ``J_2k`` gains
``r'(S_k)`` and the discrete derivative gains the secant of ``r`` over the step. A profile must
be at least C^1 (a kink is an impact at every pass); every profile here is C^1 and the table
the kernel reads is a C^2 cubic spline: on cell ``i`` of width ``ds`` from ``s0``, with
``x = (s - s0) / ds - i`` in ``[0, 1)``,

    r = c0 + x (c1 + x (c2 + x c3)),   r' = (c1 + x (2 c2 + 3 x c3)) / ds,
    r'' = (2 c2 + 6 x c3) / ds^2.

A profile is compared and hashed on its spec ``(kind, params)`` only (it is a field of the
frozen ``Guideway``, a cache key); the big arrays are made when first needed.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import os
from dataclasses import dataclass
from functools import cached_property
from numbers import Real
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from . import _validate as check

KINDS = ("harmonic", "bump", "dipped_joints", "psd", "csv", "sum")
SPECTRA = ("fra", "german_low", "german_high")
#: FRA vertical profile (Hamid & Yang 1981): S = k A_v W_c^2 / (W^2 (W^2 + W_c^2)), A_v in
#: cm^2 rad/m for classes 1 (worst) to 6 (best).
FRA_K, FRA_OMEGA_C = 0.25, 0.8245
FRA_AV = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
#: German high-speed spectra: S = A_v W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2)), A_v in m rad.
GERMAN_OMEGA_C, GERMAN_OMEGA_R = 0.8246, 0.0206
GERMAN_AV = {"german_low": 4.032e-7, "german_high": 1.080e-6}
#: Table cells per shortest wavelength (or per bump): the cubic spline's error at 32 cells a
#: wave is 2e-5 of the amplitude, its slope's 3e-4 and its curvature's 3e-3.
POINTS_PER_WAVE = 32
#: Period of a random profile (m) unless ``length=`` is given: longer than a 30-span viaduct
#: with a 400 m train on the approach and the departure, and 160 000 samples at 1 m waves.
DEFAULT_PSD_LENGTH = 5000.0
#: The largest table (cells; 640 MB of coefficients), and of a random profile's samples.
MAX_CELLS = 20_000_000
#: Cells of the kernel table beyond each end of the range asked for.
MARGIN = 2
CSV_COLUMNS = ("position_m", "elevation_m")


def spectral_density(spectrum: str, omega, track_class: int | None = None) -> np.ndarray:
    """One-sided PSD ``S(Omega)`` (m^2 per rad/m) of a named spectrum.

    Parameters
    ----------
    spectrum : {"fra", "german_low", "german_high"}
    omega : array_like
        Wavenumbers ``Omega = 2 pi / lambda`` (rad/m).
    track_class : int or None
        FRA class 1 to 6 for ``"fra"``; ``None`` for the German spectra.
    """
    spectrum, track_class = _spectrum_args(spectrum, track_class)
    w2 = np.asarray(omega, dtype=float) ** 2
    if spectrum == "fra":
        av = FRA_AV[track_class] * 1e-4
        return FRA_K * av * FRA_OMEGA_C**2 / (w2 * (w2 + FRA_OMEGA_C**2))
    return (GERMAN_AV[spectrum] * GERMAN_OMEGA_C**2
            / ((w2 + GERMAN_OMEGA_R**2) * (w2 + GERMAN_OMEGA_C**2)))


def _spectrum_args(spectrum, track_class):
    if isinstance(spectrum, str) and spectrum not in SPECTRA and spectrum.lower() in SPECTRA:
        raise ValueError(f"spectrum = {spectrum!r}: unknown; allowed: {', '.join(SPECTRA)} "
                         f"(did you mean {spectrum.lower()!r}?)")
    spectrum = check.choice("spectrum", spectrum, SPECTRA)
    if spectrum == "fra":
        if track_class is None:
            raise ValueError("track_class = None: the 'fra' spectrum needs a track class, an "
                             "integer from 1 (worst) to 6 (best)")
        return spectrum, check.integer("track_class", track_class, low=1, high=6)
    if track_class is not None:
        raise ValueError(f"track_class = {track_class!r}: the {spectrum!r} spectrum has no "
                         "classes; leave it None")
    return spectrum, None


def table_elevation(s, s0: float, ds: float, coef: np.ndarray, derivative: int = 0):
    """Evaluate a kernel table as the kernel does: ``r`` (m), ``r'`` (-) or ``r''`` (1/m).

    Parameters
    ----------
    s : array_like
        Track coordinates (m), inside ``[s0, s0 + n_cells ds]``.
    s0, ds : float
        Start and width of the cells (m).
    coef : ndarray, shape (n_cells, 4)
        ``c0..c3`` of each cell in the local coordinate ``x`` (module docstring).
    derivative : {0, 1, 2}

    Returns
    -------
    ndarray, the shape of ``s``
    """
    coef = np.asarray(coef, dtype=float)
    if coef.ndim != 2 or coef.shape[1] != 4 or coef.shape[0] < 1:
        raise ValueError(f"coef: shape {coef.shape}; expected (n_cells, 4)")
    s = _coordinates(s)
    t = (s - s0) / ds
    n = coef.shape[0]
    if s.size and (t.min() < -1e-9 or t.max() > n + 1e-9):
        raise ValueError(f"s in [{s.min():g}, {s.max():g}] m: outside the table, which covers "
                         f"[{s0:g}, {s0 + n * ds:g}] m")
    i = np.clip(np.floor(t), 0, n - 1).astype(np.intp)
    return _cubic(coef, i, t - i, ds, derivative)


def _cubic(coef, i, x, ds, derivative):
    c0, c1, c2, c3 = (coef[i, k] for k in range(4))
    if derivative == 0:
        return c0 + x * (c1 + x * (c2 + x * c3))
    if derivative == 1:
        return (c1 + x * (2.0 * c2 + 3.0 * x * c3)) / ds
    if derivative == 2:
        return (2.0 * c2 + 6.0 * x * c3) / ds**2
    raise ValueError(f"derivative = {derivative!r}: must be 0, 1 or 2")


def _coordinates(s) -> np.ndarray:
    try:
        s = np.asarray(s, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"s = {s!r}: expected track coordinates (m), real numbers") from None
    if not np.isfinite(s).all():
        raise ValueError("s: contains non-finite track coordinates; all must be finite (m)")
    return s


def _spline_coef(cs: CubicSpline, ds: float) -> np.ndarray:
    """scipy's ``c[k, i]`` (powers ``(s - s_i)^(3-k)``) in the local coordinate ``x``."""
    c = cs.c
    return np.ascontiguousarray(np.stack([c[3], c[2] * ds, c[1] * ds**2, c[0] * ds**3], axis=1))


def _bump_shape(u, height, length, derivative):
    """``h/2 (1 - cos 2 pi u)`` for ``u`` in [0, 1], 0 elsewhere, or its derivative in ``s``."""
    k = 2.0 * np.pi / length
    inside = (u >= 0.0) & (u <= 1.0)
    arg = 2.0 * np.pi * u
    if derivative == 0:
        v = 0.5 * height * (1.0 - np.cos(arg))
    elif derivative == 1:
        v = 0.5 * height * k * np.sin(arg)
    else:
        v = 0.5 * height * k**2 * np.cos(arg)
    return np.where(inside, v, 0.0)


def _band(lo: float, hi: float, length: float) -> np.ndarray:
    """The ``j`` with ``2 pi / hi <= j 2 pi / length <= 2 pi / lo`` (ends kept despite
    round-off)."""
    return np.arange(math.ceil(length / hi * (1 - 1e-12)),
                     math.floor(length / lo * (1 + 1e-12)) + 1)


def _even_smooth(n: int) -> int:
    """The smallest even ``2^a 3^b 5^c >= n`` (a fast FFT size, fixed by arithmetic alone)."""
    best = 2 ** math.ceil(math.log2(max(n, 2)))
    p3 = 1
    while p3 < best:
        p35 = p3
        while p35 < best:
            m = p35 * 2 ** max(1, math.ceil(math.log2(n / p35)))
            while m < n:
                m *= 2
            best = min(best, m)
            p35 *= 5
        p3 *= 3
    return best


@dataclass(frozen=True)
class Irregularity:
    """A vertical track profile ``r(s)`` (m, up) over the whole track coordinate ``s`` (m).

    Build one with :meth:`harmonic`, :meth:`bump`, :meth:`dipped_joints`, :meth:`from_psd` or
    :meth:`from_csv`; profiles add (``a + b``, ``sum([a, b])``).

    Parameters
    ----------
    kind : {"harmonic", "bump", "dipped_joints", "psd", "csv", "sum"}
    params : tuple
        The spec, validated as the constructor of that kind validates its arguments:
        ``harmonic``: ``(amplitude, wavelength, phase)``; ``bump``: ``(height, length,
        start)``; ``dipped_joints``: ``(joints, depth, length)``; ``psd``: ``(spectrum,
        track_class, seed, (lambda_min, lambda_max), length)``; ``csv``: ``(path, sha256)``;
        ``sum``: the parts. Equality and the hash are those of ``(kind, params)``.
    """

    kind: str
    params: tuple

    def __post_init__(self):
        kind = check.choice("kind", self.kind, KINDS)
        if not isinstance(self.params, tuple):
            raise ValueError(f"params = {self.params!r}: expected a tuple")
        object.__setattr__(self, "params", getattr(self, f"_check_{kind}")(*self.params))

    # --- constructors -------------------------------------------------------------------
    @classmethod
    def harmonic(cls, amplitude: float, wavelength: float, phase: float = 0.0) -> Irregularity:
        """``r = A cos(2 pi s / lambda + phi)``: amplitude ``A`` (m), wavelength (m, > 0),
        phase ``phi`` (rad)."""
        return cls("harmonic", (amplitude, wavelength, phase))

    @classmethod
    def bump(cls, height: float, length: float, start: float) -> Irregularity:
        """A local defect ``r = h/2 (1 - cos(2 pi (s - start) / length))`` on ``[start, start +
        length]``, 0 elsewhere (C^1): height ``h`` (m, < 0 for a dip), length (m, > 0), start
        (m)."""
        return cls("bump", (height, length, start))

    @classmethod
    def dipped_joints(cls, guideway, depth: float, length: float) -> Irregularity:
        """A dip ``-depth`` (m, > 0) of ``length`` (m) centred on every joint between the spans
        of a ``simply_supported`` guideway (at ``guideway.support_positions[1:-1]``). The dips
        may touch but not overlap: ``length`` is at most the shortest span between joints."""
        layout = getattr(guideway, "layout", None)
        positions = getattr(guideway, "support_positions", None)
        if layout is None or positions is None:
            raise ValueError(f"guideway = {guideway!r}: expected a vsi.Guideway")
        if layout != "simply_supported":
            raise ValueError(f"guideway.layout = {layout!r}: dipped joints sit between simply "
                             "supported spans; a continuous beam has no joint")
        joints = tuple(float(p) for p in np.asarray(positions, dtype=float)[1:-1])
        if not joints:
            raise ValueError("guideway: has one span, so no joint between spans to dip")
        return cls("dipped_joints", (joints, depth, length))

    @classmethod
    def from_psd(cls, spectrum: str, *, seed: int, track_class: int | None = None,
                 wavelengths: tuple[float, float] = (1.0, 80.0),
                 length: float = DEFAULT_PSD_LENGTH) -> Irregularity:
        """A stationary random profile of one-sided PSD ``S(Omega)`` (m^2 per rad/m).

        ``r = sum_j a_j cos(Omega_j s + phi_j)`` over ``Omega_j = j dOmega`` inside the band
        ``2 pi / lambda_max <= Omega_j <= 2 pi / lambda_min``, ``dOmega = 2 pi / length``,
        ``a_j = sqrt(2 S(Omega_j) dOmega)``, and ``phi_j`` = ``default_rng(seed).uniform(0,
        2 pi, n_harmonics)`` in increasing ``j``. Random phases with deterministic amplitudes
        make the variance over a period exactly ``sum_j S(Omega_j) dOmega`` and the PSD
        exact on the grid of ``Omega_j``; PCG64 makes the phases the same bits on every
        machine; the sum is C^infinity and periodic with period ``length``. It is sampled by
        one inverse real FFT at ``N`` points of step ``h = length / N <= lambda_min / 32``
        (``N`` the least even ``2^a 3^b 5^c`` that is enough: 640 000 samples for 20 km of 1 m
        waves, made in some tens of ms) and the profile *is* the periodic C^2 cubic spline
        through those samples (its second derivatives also by FFT), so that :meth:`elevation`
        and :meth:`kernel_table` are the same function.

        Parameters
        ----------
        spectrum : {"fra", "german_low", "german_high"}
            FRA classes (``track_class`` 1 to 6) or the German high-speed spectra of low and
            high disturbance (``track_class`` None); see :func:`spectral_density`.
        seed : int
            Non-negative integer seed of ``numpy.random.default_rng``.
        wavelengths : (float, float)
            The band ``(lambda_min, lambda_max)`` (m, positive, increasing).
        length : float
            The period (m, >= ``lambda_max``), default ``DEFAULT_PSD_LENGTH`` (5000 m); a run
            whose track range is longer is refused (:meth:`check_range`).
        """
        return cls("psd", (spectrum, track_class, seed, wavelengths, length))

    @classmethod
    def from_csv(cls, path) -> Irregularity:
        """A measured profile: columns ``position_m`` (strictly increasing, >= 4 rows) and
        ``elevation_m`` of a CSV file (others ignored), interpolated by a not-a-knot cubic
        spline (C^2, exact for cubics, no end condition forced on the curvature as a natural
        spline would). Defined on the measured range only (:meth:`check_range`)."""
        path = os.fspath(path)
        try:
            raw = Path(path).read_bytes()
        except OSError as err:
            raise ValueError(f"{path}: cannot read the profile ({err.strerror})") from None
        out = cls("csv", (path, hashlib.sha256(raw).hexdigest()))
        out.__dict__["_csv"] = _parse_csv(path, raw)
        return out

    # --- spec checks (one per kind; they return the normalised params) ------------------
    @staticmethod
    def _check_harmonic(amplitude, wavelength, phase):
        return (check.real("amplitude", amplitude),
                check.real("wavelength", wavelength, low=0.0, low_open=True),
                check.real("phase", phase))

    @staticmethod
    def _check_bump(height, length, start):
        return (check.real("height", height), check.real("length", length, low=0.0,
                                                          low_open=True),
                check.real("start", start))

    @staticmethod
    def _check_dipped_joints(joints, depth, length):
        joints = tuple(check.real(f"joints[{i}]", j) for i, j in enumerate(joints))
        if not joints or np.any(np.diff(joints) <= 0):
            raise ValueError(f"joints = {joints!r}: expected increasing joint positions (m)")
        depth = check.real("depth", depth, low=0.0, low_open=True)
        length = check.real("length", length, low=0.0, low_open=True)
        if len(joints) > 1 and length > min(np.diff(joints)):
            raise ValueError(f"length = {length!r}: the dips would overlap; must be <= the "
                             f"shortest distance between joints, {min(np.diff(joints)):g} m")
        return joints, depth, length

    @staticmethod
    def _check_psd(spectrum, track_class, seed, wavelengths, length):
        spectrum, track_class = _spectrum_args(spectrum, track_class)
        seed = check.integer("seed", seed, low=0)
        if isinstance(wavelengths, (str, bytes)) or np.ndim(wavelengths) != 1 \
                or len(wavelengths) != 2:
            raise ValueError(f"wavelengths = {wavelengths!r}: expected (lambda_min, lambda_max)"
                             " in m")
        lo, hi = (check.real(f"wavelengths[{i}]", w, low=0.0, low_open=True)
                  for i, w in enumerate(wavelengths))
        if hi <= lo:
            raise ValueError(f"wavelengths = {wavelengths!r}: must be increasing, lambda_min < "
                             "lambda_max")
        length = check.real("length", length, low=hi)
        if _band(lo, hi, length).size == 0:
            raise ValueError(f"length = {length!r}: no harmonic j * 2 pi / length falls in the "
                             f"band {wavelengths!r}; make it longer")
        if POINTS_PER_WAVE * length / lo > MAX_CELLS:
            raise ValueError(f"length = {length!r}: {length:g} m at {lo:g} m / "
                             f"{POINTS_PER_WAVE} a sample is over {MAX_CELLS:,} samples; "
                             "shorten it or raise wavelengths[0]")
        return spectrum, track_class, seed, (lo, hi), length

    @staticmethod
    def _check_csv(path, sha256):
        if not isinstance(path, str) or not isinstance(sha256, str) or len(sha256) != 64:
            raise ValueError(f"params = {(path, sha256)!r}: expected (path, sha256 hex digest)")
        return path, sha256

    @staticmethod
    def _check_sum(*parts):
        flat = []
        for p in parts:
            if not isinstance(p, Irregularity):
                raise ValueError(f"sum: part {p!r} is not an Irregularity")
            flat.extend(p.params if p.kind == "sum" else (p,))
        if len(flat) < 2:
            raise ValueError(f"sum: has {len(flat)} part; needs at least 2")
        return tuple(flat)

    # --- arithmetic and pickling ----------------------------------------------------------
    def __add__(self, other):
        if isinstance(other, Irregularity):
            return Irregularity("sum", (self, other))
        if isinstance(other, Real) and not isinstance(other, bool) and other == 0:
            return self
        return NotImplemented

    def __radd__(self, other):
        if isinstance(other, Real) and not isinstance(other, bool) and other == 0:
            return self
        return NotImplemented

    def __getstate__(self):
        return {"kind": self.kind, "params": self.params}  # the spec: arrays are remade

    def __setstate__(self, state):
        for k, v in state.items():
            object.__setattr__(self, k, v)

    # --- description ------------------------------------------------------------------
    @property
    def spec(self) -> tuple:
        """``(kind, *params)``: what equality and the hash are made of."""
        return (self.kind, *self.params)

    def describe(self) -> dict:
        """A JSON-serialisable description (kind, arguments, seed; a sum lists its parts)."""
        p = self.params
        if self.kind == "harmonic":
            return {"kind": "harmonic", "amplitude": p[0], "wavelength": p[1], "phase": p[2]}
        if self.kind == "bump":
            return {"kind": "bump", "height": p[0], "length": p[1], "start": p[2]}
        if self.kind == "dipped_joints":
            return {"kind": "dipped_joints", "joints": list(p[0]), "depth": p[1],
                    "length": p[2]}
        if self.kind == "psd":
            return {"kind": "psd", "spectrum": p[0], "track_class": p[1], "seed": p[2],
                    "wavelengths": list(p[3]), "length": p[4],
                    "n_harmonics": int(self._harmonics[0].size),
                    "n_samples": self._n_samples, "rms": self.rms}
        if self.kind == "csv":
            x = self._csv.x
            return {"kind": "csv", "path": p[0], "sha256": p[1], "n_points": int(x.size),
                    "range": [float(x[0]), float(x[-1])]}
        return {"kind": "sum", "parts": [q.describe() for q in p]}

    @property
    def rms(self) -> float:
        """Root mean square of ``r`` (m): over a period for ``psd`` (exactly ``sqrt(sum_j
        S(Omega_j) dOmega)``), ``|A| / sqrt(2)`` for ``harmonic``; None for the others."""
        if self.kind == "psd":
            return float(np.sqrt(0.5 * np.sum(self._harmonics[1] ** 2)))
        if self.kind == "harmonic":
            return abs(self.params[0]) / math.sqrt(2.0)
        return None

    @property
    def resolution(self) -> float:
        """Cell width (m) the kernel table needs: shortest wavelength / 32 (``harmonic``), bump
        or dip length / 32, the sample step ``h`` of ``psd`` (``<= lambda_min / 32``), the
        smallest spacing of a CSV; for a sum the smallest of its parts'."""
        k, p = self.kind, self.params
        if k in ("harmonic", "bump"):
            return p[1] / POINTS_PER_WAVE
        if k == "dipped_joints":
            return p[2] / POINTS_PER_WAVE
        if k == "psd":
            return p[4] / self._n_samples
        if k == "csv":
            return float(np.min(np.diff(self._csv.x)))
        return min(q.resolution for q in p)

    # --- evaluation ---------------------------------------------------------------------
    def elevation(self, s) -> np.ndarray:
        """``r(s)`` (m, up), the shape of ``s`` (m)."""
        return self._eval(_coordinates(s), 0)

    def slope(self, s) -> np.ndarray:
        """``r'(s)`` (-), the shape of ``s`` (m)."""
        return self._eval(_coordinates(s), 1)

    def curvature(self, s) -> np.ndarray:
        """``r''(s)`` (1/m), the shape of ``s`` (m)."""
        return self._eval(_coordinates(s), 2)

    def _eval(self, s, d):
        k, p = self.kind, self.params
        if k == "harmonic":
            w = 2.0 * np.pi / p[1]
            arg = w * s + p[2]
            return p[0] * w**d * (np.cos(arg), -np.sin(arg), -np.cos(arg))[d]
        if k == "bump":
            return _bump_shape((s - p[2]) / p[1], p[0], p[1], d)
        if k == "dipped_joints":
            joints = np.asarray(p[0])
            i = np.searchsorted(joints, s)
            left, right = joints[np.maximum(i - 1, 0)], joints[np.minimum(i, joints.size - 1)]
            near = np.where(np.abs(s - left) <= np.abs(s - right), left, right)
            return _bump_shape((s - near) / p[2] + 0.5, -p[1], p[2], d)
        if k == "psd":
            h, n = p[4] / self._n_samples, self._n_samples
            t = s / h
            i = np.floor(t)
            return _cubic(self._psd_coef, (i.astype(np.int64) % n), t - i, h, d)
        if k == "csv":
            return self._csv.spline(s, d)
        return sum(q._eval(s, d) for q in p)

    # --- ranges and the kernel's table --------------------------------------------------
    def check_range(self, s_min: float, s_max: float) -> None:
        """Raise ``ValueError`` unless the profile is defined on ``[s_min, s_max]`` (m): a
        CSV on its measured range, a ``psd`` profile on ranges no longer than its period."""
        s_min, s_max = check.real("s_min", s_min), check.real("s_max", s_max)
        if s_max < s_min:
            raise ValueError(f"s_max = {s_max!r}: must be >= s_min = {s_min!r}")
        if self.kind == "psd" and s_max - s_min > self.params[4]:
            raise ValueError(f"the run needs the profile on [{s_min:g}, {s_max:g}] m "
                             f"({s_max - s_min:g} m) but this random profile repeats every "
                             f"{self.params[4]:g} m; pass from_psd(..., length=) >= "
                             f"{s_max - s_min:g}")
        if self.kind == "csv":
            x0, x1 = self._csv.x[0], self._csv.x[-1]
            if s_min < x0 or s_max > x1:
                raise ValueError(f"the run needs the profile on [{s_min:g}, {s_max:g}] m but "
                                 f"{self.params[0]} covers [{x0:g}, {x1:g}] m only")
        if self.kind == "sum":
            for q in self.params:
                q.check_range(s_min, s_max)

    def kernel_table(self, s_min: float, s_max: float) -> tuple[float, float, np.ndarray]:
        """The C^2 cubic-spline table ``(s0, ds, coef)`` the kernel evaluates on ``[s_min,
        s_max]`` (m).

        ``ds <= resolution`` tiles the range, with ``MARGIN`` (2) cells beyond each end;
        ``coef``: ndarray, shape (n_cells, 4), float64, C-contiguous (module docstring). A
        ``psd`` profile's cells are its own spline's, the same function as :meth:`elevation`
        (in a sum, cut into ``m`` equal sub-cells of each of its cells); other parts are
        interpolated at the cell ends by a cubic spline clamped to their exact end slopes.

        Returns
        -------
        s0 : float
            Start of cell 0 (m), ``<= s_min``.
        ds : float
            Cell width (m).
        coef : ndarray, shape (n_cells, 4)
        """
        self.check_range(s_min, s_max)
        s_min, s_max = float(s_min), float(s_max)
        if s_max <= s_min:
            raise ValueError(f"s_max = {s_max!r}: must be > s_min = {s_min!r}")
        res = self.resolution
        n_est = (s_max - s_min) / res + 2 * MARGIN + 2
        if n_est > MAX_CELLS:
            raise ValueError(f"kernel_table({s_min:g}, {s_max:g}): {n_est:,.0f} cells of "
                             f"{res:g} m (the profile's resolution) are over the limit of "
                             f"{MAX_CELLS:,}; shorten the range or coarsen the profile")
        parts = self.params if self.kind == "sum" else (self,)
        anchor = next((q for q in parts if q.kind == "psd"), None)
        if anchor is None:
            n = max(1, math.ceil((s_max - s_min) / res * (1 - 1e-12)))
            ds = (s_max - s_min) / n
            k0, m, n_cells = None, None, n + 2 * MARGIN
            s0 = s_min - MARGIN * ds
        else:
            h = anchor.resolution
            m = max(1, math.ceil(h / res * (1 - 1e-12)))
            ds = h / m
            k0 = math.floor(s_min / ds) - MARGIN
            s0 = k0 * ds
            n_cells = math.ceil((s_max - s0) / ds) + MARGIN
        coef = np.zeros((n_cells, 4))
        rest = []
        for q in parts:
            if q.kind == "psd" and q.resolution == anchor.resolution:
                coef += q._sub_cells(k0, m, n_cells)
            else:
                rest.append(q)
        if rest:
            g = s0 + ds * np.arange(n_cells + 1)
            y = sum(q._eval(g, 0) for q in rest)
            ends = [float(sum(q._eval(np.array(x), 1) for q in rest)) for x in (g[0], g[-1])]
            coef += _spline_coef(CubicSpline(g, y, bc_type=((1, ends[0]), (1, ends[1]))), ds)
        return s0, ds, np.ascontiguousarray(coef)

    # --- psd internals ------------------------------------------------------------------
    @cached_property
    def _n_samples(self) -> int:
        lo, length = self.params[3][0], self.params[4]
        return _even_smooth(math.ceil(POINTS_PER_WAVE * length / lo * (1 - 1e-12)))

    @cached_property
    def _harmonics(self):
        """``(j, a_j)``: indices and amplitudes (m) of the harmonics in the band."""
        spectrum, track_class, _, (lo, hi), length = self.params
        j = _band(lo, hi, length)
        d_omega = 2.0 * np.pi / length
        return j, np.sqrt(2.0 * spectral_density(spectrum, j * d_omega, track_class) * d_omega)

    @cached_property
    def _psd_coef(self) -> np.ndarray:
        """The periodic spline's cells, shape (N, 4): samples by one inverse FFT, and the
        spline's second derivatives from the circulant system ``M_{n-1} + 4 M_n + M_{n+1} =
        6 (y_{n-1} - 2 y_n + y_{n+1}) / h^2`` solved in Fourier space."""
        n = self._n_samples
        j, a = self._harmonics
        phases = np.random.default_rng(self.params[2]).uniform(0.0, 2.0 * np.pi, j.size)
        spec = np.zeros(n // 2 + 1, dtype=complex)
        spec[j] = 0.5 * n * a * np.exp(1j * phases)
        y = np.fft.irfft(spec, n=n)
        cos = np.cos(2.0 * np.pi * np.arange(n // 2 + 1) / n)
        h2m = np.fft.irfft(spec * (6.0 * (2.0 * cos - 2.0) / (4.0 + 2.0 * cos)), n=n)  # h^2 M
        y1, h2m1 = np.roll(y, -1), np.roll(h2m, -1)
        return np.stack([y, (y1 - y) - (2.0 * h2m + h2m1) / 6.0, 0.5 * h2m,
                         (h2m1 - h2m) / 6.0], axis=1)

    def _sub_cells(self, k0, m, n_cells):
        """Cells ``k0 .. k0 + n_cells - 1`` of width ``h / m``: the spline's own cells cut in
        ``m`` (exact: a cubic on part of a cell is a cubic)."""
        g = k0 + np.arange(n_cells)
        c = np.take(self._psd_coef, g // m, axis=0, mode="wrap")
        if m == 1:
            return c
        x = (g % m) / m
        return np.stack([c[:, 0] + x * (c[:, 1] + x * (c[:, 2] + x * c[:, 3])),
                         (c[:, 1] + x * (2.0 * c[:, 2] + 3.0 * x * c[:, 3])) / m,
                         (c[:, 2] + 3.0 * x * c[:, 3]) / m**2, c[:, 3] / m**3], axis=1)

    @cached_property
    def _csv(self):
        path, sha = self.params
        try:
            raw = Path(path).read_bytes()
        except OSError as err:
            raise ValueError(f"{path}: cannot read the profile ({err.strerror})") from None
        if hashlib.sha256(raw).hexdigest() != sha:
            raise ValueError(f"{path}: its content has changed since the profile was made "
                             f"(sha256 {sha[:12]}...); make it again with from_csv")
        return _parse_csv(path, raw)


@dataclass(frozen=True, eq=False)
class _Measured:
    x: np.ndarray
    cs: CubicSpline

    def spline(self, s, d):
        return self.cs(s, d)


def _parse_csv(path: str, raw: bytes) -> _Measured:
    """The positions and elevations of a profile CSV, every failure naming the file and the
    column or the row (data rows counted from 1, lines of the file from 1)."""
    try:
        reader = csv.reader(io.StringIO(raw.decode("utf-8-sig")))
        header = [c.strip() for c in next(reader, [])]
    except (UnicodeDecodeError, csv.Error) as err:
        raise ValueError(f"{path}: not a readable CSV file ({err})") from None
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: missing column {missing[0]!r}"
                         f"{check.did_you_mean(missing[0], header)}; columns found: "
                         f"{', '.join(map(repr, header)) or 'none'}")
    cols = [header.index(c) for c in CSV_COLUMNS]
    values, lines = [], []
    for row in reader:
        if not any(cell.strip() for cell in row):
            continue
        where = f"row {len(values) + 1} (line {reader.line_num})"
        pair = []
        for name, c in zip(CSV_COLUMNS, cols):
            cell = row[c].strip() if c < len(row) else ""
            try:
                pair.append(check.number_text(name, cell))
            except ValueError as err:
                raise ValueError(f"{path}: {where}: {err}") from None
        values.append(pair)
        lines.append(reader.line_num)
    if len(values) < 4:
        raise ValueError(f"{path}: {len(values)} data rows; a cubic spline needs at least 4")
    x, y = np.array(values).T
    bad = np.flatnonzero(np.diff(x) <= 0)
    if bad.size:
        i = bad[0] + 1
        raise ValueError(f"{path}: row {i + 1} (line {lines[i]}): position_m = {float(x[i])!r} "
                         f"is not greater than the row before's {float(x[i - 1])!r}; positions "
                         "must be strictly increasing")
    return _Measured(x, CubicSpline(x, y, bc_type="not-a-knot"))

"""Numbers and units as an engineer writes them: ``5e8 N m²``, ``25 m/s``, ``-6e5 N``."""

from __future__ import annotations

import math

#: Units of the campaign's input columns (ASCII, as stored in the Parquet metadata).
INPUT_UNITS = {
    "entry_speed": "m/s", "mass": "kg", "rotary_inertia": "kg m^2", "wheel_radius": "m",
    "offset": "m", "force_x": "N", "force_y": "N", "torque": "N m", "span_length": "m",
    "n_spans": "1", "EI": "N m^2", "EA": "N", "mass_per_length": "kg/m", "damping_ratio": "1",
    # train campaigns
    "speed_kmh": "km/h", "resonance_order": "1", "n_axles": "1", "train_length": "m",
    "damping_f2": "Hz",
    # track irregularities (the irregularity column is JSON text, without a unit)
    "seed": "1",
}


def number(x) -> str:
    """``x`` in at most four significant digits: plain between 1e-3 and 1e5 (``25``,
    ``3000``, ``0.05``), else as mantissa and power of ten (``5e8``, ``1.25e9``, ``-6e5``)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) and not hasattr(x, "__float__"):
        return str(x)
    x = float(x)
    if not math.isfinite(x) or x == 0.0:
        return f"{x:g}"
    if 1e-3 <= abs(x) < 1e5:
        digits = max(0, 3 - math.floor(math.log10(abs(x))))
        text = f"{x:.{digits}f}"
        return text.rstrip("0").rstrip(".") if "." in text else text
    exponent = math.floor(math.log10(abs(x)))
    mantissa = round(x / 10.0**exponent, 3)
    if abs(mantissa) >= 10.0:
        mantissa, exponent = mantissa / 10.0, exponent + 1
    return f"{mantissa:g}e{exponent}"


def unit(key: str) -> str:
    """The unit of an input column, typeset (``N m²``); empty for dimensionless ones."""
    u = INPUT_UNITS.get(key, "")
    return "" if u == "1" else u.replace("^2", "²")


def with_unit(key: str, values) -> str:
    """``values`` of ``key`` as a list with the unit once at the end: ``5e8, 1e9, 2e9 N m²``."""
    text = ", ".join(number(v) for v in values)
    u = unit(key)
    return f"{text} {u}" if u else text


def label(key: str, value) -> str:
    """``key = value unit`` for a legend or a panel title: ``EI = 5e8 N m²``."""
    return f"{key} = {with_unit(key, [value])}"

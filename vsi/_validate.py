"""Validation helpers shared by the parameter dataclasses: every message names the field,
the value and what is allowed, and every failure is a ``ValueError`` (wrong types included)."""

from __future__ import annotations

import difflib
import math
from numbers import Integral, Real

import numpy as np


def real(name: str, value, *, low: float | None = None, high: float | None = None,
         low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as a finite float inside the stated range, or raise ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} = {value!r}: expected a real number, got {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} = {value!r}: must be a finite number")
    if low is not None and (x < low or (low_open and x == low)):
        raise ValueError(f"{name} = {value!r}: must be {'>' if low_open else '>='} {low:g}"
                         + _range_tail(high, high_open))
    if high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{name} = {value!r}: must be {'<' if high_open else '<='} {high:g}")
    return x


def number_text(name: str, text: str) -> float:
    """A table cell ``text`` (a CSV file's) as a finite float, or a ``ValueError`` naming the
    cell ``name`` (the caller's prefix says where: the file, the row)."""
    try:
        x = float(text)
    except ValueError:
        raise ValueError(f"{name} = {text!r}: expected a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {text!r}: must be a finite number")
    return x


def _range_tail(high, high_open) -> str:
    return "" if high is None else f" and {'<' if high_open else '<='} {high:g}"


def integer(name: str, value, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as an int inside ``[low, high]``, or raise ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (Integral, np.integer)):
        raise ValueError(f"{name} = {value!r}: expected an integer, got {type(value).__name__}")
    n = int(value)
    if low is not None and n < low:
        raise ValueError(f"{name} = {value!r}: must be >= {low}")
    if high is not None and n > high:
        raise ValueError(f"{name} = {value!r}: must be <= {high}")
    return n


def choice(name: str, value, allowed: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``allowed``, else raise with a 'did you mean'."""
    if not isinstance(value, str):
        raise ValueError(f"{name} = {value!r}: expected one of {', '.join(allowed)}")
    if value not in allowed:
        raise ValueError(f"{name} = {value!r}: unknown; allowed: {', '.join(allowed)}"
                         + did_you_mean(value, allowed))
    return value


def did_you_mean(word: str, candidates) -> str:
    """`` (did you mean 'x'?)`` for the closest candidate, or an empty string."""
    close = difflib.get_close_matches(str(word), list(candidates), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def per_span(name: str, value, n_spans: int, **limits) -> tuple[float, ...]:
    """A scalar (applied to every span) or a sequence with one value per span."""
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} = {value!r}: expected a number or a list of {n_spans} numbers")
    if np.ndim(value) == 0:
        return (real(name, value, **limits),) * n_spans
    values = list(value)
    if len(values) != n_spans:
        raise ValueError(f"{name} = {value!r}: has {len(values)} values but there are "
                         f"{n_spans} spans; give a scalar or one value per span")
    return tuple(real(f"{name}[{i}]", v, **limits) for i, v in enumerate(values))


def unknown_keys(kind: str, given, allowed) -> None:
    """Raise for keys of ``given`` that are not in ``allowed``, with a 'did you mean'."""
    bad = [k for k in given if k not in allowed]
    if bad:
        k = bad[0]
        raise ValueError(f"{kind}: unknown key {k!r}{did_you_mean(k, allowed)}; "
                         f"allowed keys: {', '.join(sorted(allowed))}")

"""The guideway: a sequence of Bernoulli-Euler spans between a rigid approach and departure."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from . import _validate as check

LAYOUTS = ("continuous", "simply_supported")
#: Span lengths (m) allowed: the element matrices hold powers of the element length up to
#: the seventh, and the assembly and the factors of the stiffness fail for spans beyond about
#: 1e-60 and 1e55 m (16 elements a span); the bounds are physical, far inside that.
MIN_SPAN, MAX_SPAN = 1e-3, 1e6
#: The lightest guideway (kg/m): below about 1e-200 kg/m the eigenvalue solver of the lowest
#: frequencies fails.
MIN_MASS_PER_LENGTH = 1e-3


@dataclass(frozen=True)
class Guideway:
    """A multi-span guideway.

    Parameters
    ----------
    spans : sequence of float
        Span lengths ``L`` (m), from ``MIN_SPAN`` to ``MAX_SPAN`` (1 mm to 1000 km), numbered
        from 1 in the direction of travel.
    EI : float or sequence of float
        Bending stiffness (N m^2), one value for all spans or one per span.
    EA : float or sequence of float
        Axial stiffness (N), scalar or per span.
    mass_per_length : float or sequence of float
        Mass per unit length ``A_p`` (kg/m), at least ``MIN_MASS_PER_LENGTH`` (1 g/m), scalar
        or per span.
    layout : {"continuous", "simply_supported"}
        ``continuous``: one beam over ``n + 1`` supports, axially pinned at ``S = 0`` and on
        rollers elsewhere. ``simply_supported``: a chain of independent spans, each pinned at
        its start and on an axially free roller at its end.
    damping_ratio : float
        Rayleigh damping ratio in ``[0, 1)`` (default 0, as in the paper), matched at the
        lowest bending frequency ``f1`` and at ``damping_f2`` (default ``4 f1``, the second
        mode of a simply supported span). The dissipated energy is booked in the energy
        balance.
    damping_f2 : float or None
        The second frequency (Hz, > ``f1``) at which ``C = a0 M + a1 K`` has the ratio
        ``damping_ratio``; ``None``: ``4 f1``. Rayleigh damping is below the ratio between the
        two frequencies (least, by the factor ``2 sqrt(f1 f2) / (f1 + f2)``, at
        ``sqrt(f1 f2)``) and above it outside them: matched at ``f1`` and the deck's cut-off
        ``f_c`` (``vsi.reference.eurocode.cutoff_frequency``), every mode the acceleration
        check counts is damped at most as the ratio says (e.g. ``f_c = 9 f1``: 0.6 of it at
        ``3 f1``), the conservative side of the check.
    irregularity : vsi.Irregularity or None
        The track's elevation profile ``r(s)`` (m, up) along the whole track coordinate (the
        approach ``s < 0``, the spans, the departure); ``None``: a smooth track. Every block
        with a mass or a suspension rides it (its vertical position is ``u2 + r``); a massless
        moving force does not feel it (formulation note, Sec. 7).

    Scalars are stored expanded to tuples with one entry per span.
    """

    spans: tuple[float, ...]
    EI: tuple[float, ...] | float = 1.0e9
    EA: tuple[float, ...] | float = 5.0e9
    mass_per_length: tuple[float, ...] | float = 1250.0
    layout: str = "continuous"
    damping_ratio: float = 0.0
    damping_f2: float | None = None
    irregularity: object = None
    n_spans: int = field(init=False, repr=False)

    def __post_init__(self):
        spans = self.spans
        if isinstance(spans, (str, bytes)) or np.ndim(spans) == 0:
            spans = [spans] if not isinstance(spans, (str, bytes)) else spans
            if isinstance(spans, (str, bytes)):
                raise ValueError(f"spans = {self.spans!r}: expected a list of span lengths (m)")
        spans = list(spans)
        if not spans:
            raise ValueError("spans = []: the guideway needs at least one span")
        n = len(spans)
        set_ = object.__setattr__
        set_(self, "spans", tuple(check.real(f"spans[{i}]", s, low=MIN_SPAN, high=MAX_SPAN)
                                  for i, s in enumerate(spans)))
        set_(self, "n_spans", n)
        for name in ("EI", "EA"):
            set_(self, name, check.per_span(name, getattr(self, name), n, low=0.0, low_open=True))
        set_(self, "mass_per_length", check.per_span("mass_per_length", self.mass_per_length, n,
                                                     low=MIN_MASS_PER_LENGTH))
        set_(self, "layout", check.choice("layout", self.layout, LAYOUTS))
        set_(self, "damping_ratio", check.real("damping_ratio", self.damping_ratio,
                                               low=0.0, high=1.0, high_open=True))
        if self.damping_f2 is not None:
            set_(self, "damping_f2", check.real("damping_f2", self.damping_f2, low=0.0,
                                                low_open=True))
        if self.irregularity is not None:
            from .irregularity import Irregularity

            if not isinstance(self.irregularity, Irregularity):
                raise ValueError(f"irregularity = {self.irregularity!r}: expected a "
                                 "vsi.Irregularity or None (a smooth track)")

    @property
    def structure(self) -> "Guideway":
        """The guideway without its profile: what the structure's matrices, modes and
        frequencies depend on (the key of their caches)."""
        if self.irregularity is None:
            return self
        return replace(self, irregularity=None)

    @property
    def length(self) -> float:
        """Total length ``L_total`` of the spans (m)."""
        return float(sum(self.spans))

    @property
    def support_positions(self) -> np.ndarray:
        """Positions of the ``n_spans + 1`` supports along ``S`` (m), shape ``(n_spans + 1,)``."""
        return np.concatenate(([0.0], np.cumsum(self.spans)))

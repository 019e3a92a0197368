"""A train: building blocks on rigid couplers under one nominal motion ``Y(t)``, each block's
contact point at ``S_k = Y - p_k``, optionally carrying a sprung mass on a spring and dashpot
(formulation note, Sec. 6)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import _validate as check
from .vehicle import MODELS, Vehicle


@dataclass(frozen=True)
class Suspension:
    """A sprung mass ``m_k`` above block ``k`` on a vertical linear spring and dashpot.

    The sprung mass moves along the guideway with the train (horizontal velocity ``Ydot``) and
    has its own vertical coordinate ``z_k``, coupled to the block's ``y2_k`` only through
    ``k_k (z_k - y2_k - e_k)`` and ``c_k (zdot_k - y2dot_k)``, with ``e_k = -Fs_k / k_k`` so
    that the spring is at rest in static equilibrium when ``z_k = y2_k``.

    Parameters
    ----------
    mass : float
        Sprung mass ``m_k`` (kg), > 0 (an unsprung block has no ``Suspension``: give ``None``).
    stiffness : float
        Spring stiffness ``k_k`` (N/m), > 0.
    damping : float
        Dashpot coefficient ``c_k`` (N s/m), >= 0.
    force_y : float
        Applied vertical force ``Fs_k`` on the sprung mass (N); ``< 0`` is down (its weight).
    """

    mass: float
    stiffness: float
    damping: float = 0.0
    force_y: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mass", check.real("mass", self.mass, low=0.0, low_open=True))
        set_(self, "stiffness", check.real("stiffness", self.stiffness, low=0.0, low_open=True))
        set_(self, "damping", check.real("damping", self.damping, low=0.0))
        set_(self, "force_y", check.real("force_y", self.force_y))

    @property
    def static_compression(self) -> float:
        """``-Fs_k / k_k`` (m): the spring's shortening at static equilibrium (> 0 under weight)."""
        return -self.force_y / self.stiffness


@dataclass(frozen=True)
class Train:
    """Building blocks sharing one nominal motion ``Y(t)`` (rigid couplers).

    Parameters
    ----------
    vehicles : sequence of Vehicle, length n_blocks
        One building block per entry, any models (mixed allowed). Stored as a tuple.
    positions : sequence of float, length n_blocks
        ``p_k`` (m): the distance of block ``k``'s contact point **behind** the first one;
        ``positions[0] == 0`` and strictly increasing. A list, tuple or ndarray; stored as a
        tuple of floats.
    suspensions : None or sequence of (Suspension or None), length n_blocks
        The sprung mass on each block, ``None`` for an unsprung block; ``None`` for all
        unsprung. Stored as a tuple with one entry per block.
    name : str or None
        A label (e.g. ``"HSLM-A1"``), carried into results.

    Notes
    -----
    Block ``k``'s contact point is at ``S_k = Y - p_k``: at ``Y = 0`` the first block is at the
    start of the first span and the others are on the rigid approach.
    """

    vehicles: tuple[Vehicle, ...]
    positions: tuple[float, ...]
    suspensions: tuple[Suspension | None, ...] | None = None
    name: str | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        vehicles = _sequence("vehicles", self.vehicles, "a list of Vehicle (for one vehicle, "
                             "use Train.of(vehicle))")
        if not vehicles:
            raise ValueError("vehicles = []: a train needs at least one block")
        for k, v in enumerate(vehicles):
            if not isinstance(v, Vehicle):
                raise ValueError(f"vehicles[{k}] = {v!r}: expected a Vehicle, "
                                 f"got {type(v).__name__}")
        n = len(vehicles)
        positions = _sequence("positions", self.positions, f"a list of {n} positions (m)")
        if len(positions) != n:
            raise ValueError(f"positions = {self.positions!r}: has {len(positions)} values but "
                             f"there are {n} vehicles; give one position per vehicle")
        p = tuple(check.real(f"positions[{k}]", x) for k, x in enumerate(positions))
        if p[0] != 0.0:
            raise ValueError(f"positions[0] = {p[0]!r}: must be 0 (positions are "
                             "measured behind the first block's contact point)")
        for k in range(1, n):
            if not p[k] > p[k - 1]:
                raise ValueError(f"positions[{k}] = {p[k]!r}: must be > positions"
                                 f"[{k - 1}] = {p[k - 1]!r} (strictly increasing to the rear)")
        if self.suspensions is None:
            suspensions = (None,) * n
        else:
            suspensions = _sequence("suspensions", self.suspensions,
                                    f"None or a list of {n} entries (Suspension or None)")
            if len(suspensions) != n:
                raise ValueError(f"suspensions = {self.suspensions!r}: has {len(suspensions)} "
                                 f"entries but there are {n} vehicles; give one per vehicle "
                                 "(None for an unsprung one)")
            for k, s in enumerate(suspensions):
                if s is not None and not isinstance(s, Suspension):
                    raise ValueError(f"suspensions[{k}] = {s!r}: expected a Suspension or "
                                     f"None, got {type(s).__name__}")
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"name = {self.name!r}: expected a string or None")
        set_(self, "vehicles", tuple(vehicles))
        set_(self, "positions", p)
        set_(self, "suspensions", tuple(suspensions))
        # the statics and the kernel add up the blocks' loads and inertias: each may be as
        # large as a float (the run then ends diverged), their sums must be floats
        loads = [abs(v.force_y) + (0.0 if s is None else abs(s.force_y))
                 for v, s in zip(vehicles, suspensions)]
        if not math.isfinite(sum(loads)):
            raise ValueError(f"force_y: the {n} blocks' static loads (each block's force_y and "
                             f"its suspension's, the largest {max(loads):.3g} N) add up to more "
                             "than the largest float; their sum must be below 1.8e308 N")
        if not math.isfinite(self.translational_inertia):
            raise ValueError(f"mass: the {n} blocks' inertias (mass, rotary_inertia / "
                             "wheel_radius^2 and the suspensions' mass) add up to more than the "
                             "largest float; their sum must be below 1.8e308 kg")

    @classmethod
    def of(cls, vehicle: Vehicle) -> Train:
        """The one-block train of ``vehicle``."""
        if not isinstance(vehicle, Vehicle):
            raise ValueError(f"vehicle = {vehicle!r}: expected a Vehicle, "
                             f"got {type(vehicle).__name__}")
        return cls((vehicle,), (0.0,))

    @classmethod
    def from_csv(cls, path, name: str | None = None) -> Train:
        """Read an axle list, one block per row; see ``vsi.train.CSV_COLUMNS``.

        Required columns: ``position_m`` (m, from any origin, increasing from the front to the
        rear: the positions are shifted so that the first row's is 0) and ``force_y_N`` (N,
        ``< 0`` down). Optional: ``model`` (default ``force`` without a ``mass_kg`` column,
        ``wheel`` with one), ``mass_kg`` (required for every block but a ``force``) and the
        other ``Vehicle`` fields (``rotary_inertia_kg_m2``, ``wheel_radius_m``, ``offset_m``,
        ``force_x_N``, ``torque_N_m``; empty cells take ``Vehicle``'s defaults), and the suspension
        columns ``suspension_mass_kg``, ``suspension_stiffness_N_per_m`` (both needed for a
        sprung block), ``suspension_damping_N_s_per_m``, ``suspension_force_y_N``; an empty
        suspension cell means that block is unsprung. Blank lines and lines starting with
        ``#`` are skipped. Every error names the file and the row (its line number, the
        header being row 1). ``name`` defaults to the file's stem.
        """
        path = Path(path)
        with open(path, newline="") as f:
            lines = [(i, ln) for i, ln in enumerate(f, start=1)
                     if ln.strip() and not ln.lstrip().startswith("#")]
        if not lines:
            raise ValueError(f"{path}: empty file; expected a header with position_m, force_y_N")
        rows = csv.reader(ln for _, ln in lines)
        header = [h.strip() for h in next(rows)]
        where = f"{path}, row {lines[0][0]}"
        check.unknown_keys(f"{where} (header)", header, CSV_COLUMNS)
        for col in ("position_m", "force_y_N"):
            if col not in header:
                raise ValueError(f"{where} (header): missing column {col!r}; "
                                 f"required: position_m, force_y_N")
        default_model = "wheel" if "mass_kg" in header else "force"
        vehicles, positions, suspensions = [], [], []
        for (lineno, _), cells in zip(lines[1:], rows):
            where = f"{path}, row {lineno}"
            if len(cells) != len(header):
                raise ValueError(f"{where}: has {len(cells)} cells but the header has "
                                 f"{len(header)} columns")
            row = {h: c.strip() for h, c in zip(header, cells)}
            try:
                positions.append(_csv_number(row, "position_m"))
                vehicles.append(_csv_block(Vehicle, VEHICLE_COLUMNS, row, default_model))
                suspensions.append(_csv_suspension(row))
            except ValueError as e:
                raise ValueError(f"{where}: {e}") from None
            if len(positions) > 1 and not positions[-1] > positions[-2]:
                raise ValueError(f"{where}: position_m = {row['position_m']!r}: must be > the "
                                 f"previous row's {positions[-2]!r} (rows run from the front "
                                 "to the rear)")
        if not vehicles:
            raise ValueError(f"{path}: no data rows after the header")
        origin = positions[0]
        return cls(vehicles, [x - origin for x in positions], suspensions,
                   name=path.stem if name is None else name)

    @property
    def n_blocks(self) -> int:
        """Number of building blocks."""
        return len(self.vehicles)

    @property
    def length(self) -> float:
        """Distance from the first to the last contact point, ``p_{n-1}`` (m)."""
        return self.positions[-1]

    @property
    def static_loads(self) -> np.ndarray:
        """Each block's whole static load ``F2_k + Fs_k`` (N, < 0 down), shape ``(n_blocks,)``."""
        return np.array([v.force_y + (0.0 if s is None else s.force_y)
                         for v, s in zip(self.vehicles, self.suspensions)])

    @property
    def translational_inertia(self) -> float:
        """``sum_k (M_k + I_k / R_k^2 + m_k)`` (kg): the nominal motion's inertia, rigid ground."""
        return float(sum(v.translational_inertia + (0.0 if s is None else s.mass)
                         for v, s in zip(self.vehicles, self.suspensions)))

    def entry_kinetic_energy(self, entry_speed: float) -> float:
        """``0.5 sum_k (M_k + I_k / R_k^2 + m_k) v0^2`` (J)."""
        return 0.5 * self.translational_inertia * entry_speed**2

    @property
    def massless(self) -> bool:
        """True when every block is a ``force`` with no suspension: prescribed motion only."""
        return all(v.model == "force" and s is None
                   for v, s in zip(self.vehicles, self.suspensions))


def _sequence(name: str, value, expected: str) -> list:
    if isinstance(value, np.ndarray) and value.ndim == 1:
        return list(value)
    if isinstance(value, Sequence) and not isinstance(value, (str, bytes)):
        return list(value)
    raise ValueError(f"{name} = {value!r}: expected {expected}")


# CSV column -> Vehicle / Suspension field (units in the column names).
VEHICLE_COLUMNS = {"mass_kg": "mass", "rotary_inertia_kg_m2": "rotary_inertia",
                   "wheel_radius_m": "wheel_radius", "offset_m": "offset",
                   "force_x_N": "force_x", "force_y_N": "force_y", "torque_N_m": "torque"}
SUSPENSION_COLUMNS = {"suspension_mass_kg": "mass", "suspension_stiffness_N_per_m": "stiffness",
                      "suspension_damping_N_s_per_m": "damping",
                      "suspension_force_y_N": "force_y"}
CSV_COLUMNS = ("position_m", "model", *VEHICLE_COLUMNS, *SUSPENSION_COLUMNS)


def _csv_number(row: dict, column: str) -> float:
    return check.number_text(column, row[column])


def _csv_block(cls, columns: dict, row: dict, default_model: str | None = None):
    """``cls`` built from the non-empty cells of ``columns``; errors name the column."""
    fields = {f: _csv_number(row, c) for c, f in columns.items() if row.get(c)}
    if default_model is not None:
        fields["model"] = check.choice("model", row.get("model") or default_model, MODELS)
        if fields["model"] == "force":
            fields.setdefault("mass", 0.0)
        elif "mass" not in fields:  # Vehicle's default mass would pass unnoticed
            raise ValueError(f"mass_kg is empty: a {fields['model']!r} block needs its mass")
    try:
        return cls(**fields)
    except ValueError as e:
        message = str(e)
        for c, f in columns.items():
            if message.startswith(f"{f} = "):
                message = c + message[len(f):]
                break
        raise ValueError(message) from None


def _csv_suspension(row: dict) -> Suspension | None:
    if not any(row.get(c) for c in SUSPENSION_COLUMNS):
        return None
    for c in ("suspension_mass_kg", "suspension_stiffness_N_per_m"):
        if not row.get(c):
            raise ValueError(f"{c} is empty: a sprung block needs suspension_mass_kg and "
                             "suspension_stiffness_N_per_m (leave every suspension cell empty "
                             "for an unsprung one)")
    return _csv_block(Suspension, SUSPENSION_COLUMNS, row)

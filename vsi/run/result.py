"""The result of one run, shaped like ``scipy.integrate.solve_ivp``'s: a status, a message,
a summary and the time history."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

STATUS_NAMES = {1: "exited", 2: "stalled", 3: "diverged", 4: "time_limit", 5: "contact_lost"}
#: What made a run ``diverged``, by the kernel's cause code (``vsi.core.layout.FAIL_*``).
FAILURE_CAUSES = {1: "Newton did not converge within newton_max_iter iterations at six "
                     "halvings of the step",
                  2: "values became non-finite",
                  3: "the step could not be made to land on the end of the span"}

def status_message(status: str, *, t: float, Y: float, t_max: float, max_steps: int,
                   fail_t: float = float("nan"), cause: int = 0,
                   lost_at: float = float("nan"), train: bool = False) -> str:
    """The message of a run that ended with ``status`` (``STATUS_NAMES``) at ``t`` (s), ``Y``
    (m): the one place where the messages of both kernels are written. ``cause`` is a
    ``FAILURE_CAUSES`` code, ``lost_at`` where a wheel's contact force first changed sign (m);
    ``train``: the run of a :class:`vsi.Train` (whose last block ends it)."""
    if status == "exited":
        who = "last block" if train else "contact point"
        return f"The {who} passed the end of the last span at t = {t:.6g} s."
    if status == "stalled":
        who = "train" if train else "vehicle"
        return f"The {who} stalled (Ydot <= 0) on the guideway at Y = {Y:.6g} m, t = {t:.6g} s."
    if status == "time_limit":
        return (f"Time or step limit reached (t_max = {t_max:.6g} s, max_steps = {max_steps}) "
                f"at Y = {Y:.6g} m, t = {t:.6g} s.")
    if status == "contact_lost":
        where = "S" if train else "Y"
        return (f"Contact lost: {'a' if train else 'the'} wheel's vertical contact force "
                f"changed sign at {where} = {lost_at:.6g} m; stopped as requested.")
    why = FAILURE_CAUSES.get(int(cause), "cause unknown")
    return f"The step from t = {fail_t:.6g} s failed ({why}) at Y = {Y:.6g} m."


#: Units of the summary keys, history columns and span-table columns.
UNITS = {
    "t": "s", "Y": "m", "Ydot": "m/s", "Yddot": "m/s^2", "span": "1",
    "u1_contact": "m", "u2_contact": "m", "midspan_u2": "m", "y1": "m", "y2": "m",
    "contact_force_x": "N", "contact_force_y": "N", "drive_force": "N",
    "kinetic_vehicle": "J", "kinetic_structure": "J", "strain_energy": "J",
    "energy_structure": "J", "work_external": "J", "drive_work": "J",
    "drive_impulse_work": "J", "dissipated_energy": "J", "impact_energy_loss": "J",
    "jump_work": "J", "energy_residual": "1", "numerical_dissipation": "J",
    "constraint_drift": "m/s",
    "newton_iterations": "1",
    "entry_speed": "m/s", "exit_speed": "m/s", "velocity_ratio_exit": "1",
    "velocity_drop_pct": "%", "min_speed": "m/s", "max_speed": "m/s", "traverse_time": "s",
    "span_exit_speeds": "m/s", "energy_to_structure": "J", "energy_fraction": "1",
    "entry_kinetic_energy": "J", "energy_scale": "J", "max_deflection": "m",
    "static_max_deflection": "m", "daf": "1", "f1_hz": "Hz", "speed_parameter": "1",
    "max_contact_force_ratio": "1", "min_contact_force_ratio": "1", "contact_lost": "bool",
    "contact_lost_at": "m", "n_steps": "1", "dt": "s", "elements_per_span": "1",
    "speed_at_span_end": "m/s", "cumulative_velocity_drop_pct": "%",
    "energy_to_structure_cumulative": "J", "max_deflection_in_span": "m",
    "wall_time_s": "s",
    # the track
    "irregularity": "", "irregularity_seed": "1", "approach_length": "m",
    "profile_elevation": "m",
    # trains and the deck's response at midspan
    "n_blocks": "1", "blocks_on_guideway": "1", "kinetic_sprung": "J", "spring_energy": "J",
    "dissipated_suspension": "J", "max_deflection_midspan": "m",
    "max_deflection_midspan_t": "s", "max_deflection_midspan_Y": "m",
    "max_acceleration_midspan": "m/s^2", "max_acceleration_midspan_t": "s",
    "max_acceleration_midspan_Y": "m", "max_deck_acceleration": "m/s^2",
    "static_deflection_midspan": "m", "daf_midspan": "1", "f_c_hz": "Hz",
    "block": "1", "position": "m", "static_load": "N", "max_sprung_acceleration": "m/s^2",
}


class SimulationResult:
    """Outcome of :func:`vsi.simulate`.

    Attributes
    ----------
    status : str
        ``exited`` (the contact point passed the end of the last span), ``stalled``
        (``Ydot`` reached zero on the guideway), ``diverged`` (non-finite values or Newton
        failure), ``time_limit`` (time or step limit), ``contact_lost`` (only with
        ``stop_on_contact_loss=True``).
    message : str
        Human-readable description of the termination.
    summary : dict
        Scalar results (see ``vsi.UNITS`` for units); NaN where a run did not get there.
    history : pandas.DataFrame
        One row per step (two rows, before and after, at each change of span). Built on
        first access, from the kernel's rows (for a short run that costs about as much as
        the run itself).
    spans : pandas.DataFrame
        One row per span: ``span`` (from 1), ``speed_at_span_end`` (before the change of
        span), ``cumulative_velocity_drop_pct``, ``energy_to_structure_cumulative`` (beam
        energy just after leaving the span), ``max_deflection_in_span``,
        ``impact_energy_loss``.
    """

    def __init__(self, status: str, message: str, summary: dict,
                 history: dict[str, np.ndarray] | Callable[[], dict] | pd.DataFrame,
                 spans: dict[str, np.ndarray] | pd.DataFrame,
                 blocks: dict[str, np.ndarray] | pd.DataFrame | None = None,
                 block_forces: Callable[[], dict] | pd.DataFrame | None = None):
        self.status = status
        self.message = message
        self.summary = summary
        self._history = history
        self._spans = spans
        self._blocks = blocks
        self._block_forces = block_forces

    @property
    def history(self) -> pd.DataFrame:
        if callable(self._history):
            self._history = self._history()  # the columns, from the kernel's rows
        if isinstance(self._history, dict):
            import pandas as pd  # deferred: a run that never looks at it does not pay
            self._history = pd.DataFrame(self._history)
        return self._history

    @property
    def spans(self) -> pd.DataFrame:
        if isinstance(self._spans, dict):
            import pandas as pd
            self._spans = pd.DataFrame(self._spans)
        return self._spans

    @property
    def blocks(self) -> pd.DataFrame | None:
        """One row per block of a train (``None`` for a single ``Vehicle``): ``block`` (from
        1), ``position`` behind the first, ``model``, ``static_load`` (its ``force_y`` plus its
        suspension's), ``max_contact_force_ratio`` and ``min_contact_force_ratio`` (vertical
        contact force over the static load), ``contact_lost_at`` (a wheel's contact point
        where its vertical force first changed sign, NaN if never), ``impact_energy_loss``
        (the Carnot losses booked to it) and ``max_sprung_acceleration`` (NaN if unsprung)."""
        if isinstance(self._blocks, dict):
            import pandas as pd
            self._blocks = pd.DataFrame(self._blocks)
        return self._blocks

    @property
    def block_forces(self) -> pd.DataFrame | None:
        """A train's contact forces in long format: ``t``, ``block``, ``contact_force_x``,
        ``contact_force_y`` (N, on the guideway) and ``profile_elevation`` (m, the track's
        profile under the block; 0 on a smooth track), one row per block and history row
        while the block is on a span (``None`` for a single ``Vehicle``, unless it ran as its
        one-block train: on a track profile or with a run-in)."""
        if callable(self._block_forces):
            self._block_forces = self._block_forces()
        if isinstance(self._block_forces, dict):
            import pandas as pd
            self._block_forces = pd.DataFrame(self._block_forces)
        return self._block_forces

    @property
    def success(self) -> bool:
        """True when the vehicle crossed the whole guideway."""
        return self.status == "exited"

    def __repr__(self) -> str:
        return f"SimulationResult(status={self.status!r}, message={self.message!r})"

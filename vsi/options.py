"""Numerical options of :func:`vsi.simulate`, validated before any computation."""

from __future__ import annotations

from dataclasses import dataclass, fields

from . import _validate as check

CONTACT_ORDERS = ("linear", "second_order")
FREE_SPANS = ("modal", "integrated")
#: The largest step limit of a run: the kernels count steps in 64-bit integers, and 1e15
#: steps of a microsecond each would take thirty years.
MAX_STEPS = 10**15
#: The largest default step limit (``2 t_max / dt``, twenty times the steps of a crossing at
#: the entry speed): 1e10 steps take some hours at a few microseconds each. Above it the
#: inputs are a mistake (a step of 1e-12 s, a speed of 1e-12 m/s), not a run to wait for; a
#: larger ``max_steps`` can still be given.
MAX_DEFAULT_STEPS = 10**10
#: The longest run-in (m): a hundred kilometres of approach is a mistake, not a run.
MAX_APPROACH = 1.0e5


@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of one run.

    Parameters
    ----------
    elements_per_span : int
        Quintic/cubic Hermite elements on every span (default 16).
    dt : float or None
        Time step (s), the same on every span. Default: per span,
        ``min(1 / (steps_per_period f_ax), h / (steps_per_element v))`` with ``f_ax`` the
        lowest axial frequency of the guideway (the highest physical frequency the vehicle
        excites strongly), ``h`` the span's element length and ``v`` the speed at which the
        contact point enters the span (the entry speed on the first): the period of that mode
        and the passage over one element are both resolved, with as many steps per element
        on a span the vehicle crosses slowed down, or driven faster, as on the first. The
        summary's ``dt`` is the first span's. The integrator is unconditionally stable and
        its steps conserve energy
        exactly at any ``dt``; what ``energy_residual`` shows is the O(dt^2) correction that
        makes the velocities consistent at each change of span, which grows with the contact's
        stiffness relative to the vehicle (tiny for any physical vehicle, large only for,
        e.g., a vehicle a hundred times heavier than its span).
    steps_per_period, steps_per_element : float
        The two resolutions of the default ``dt`` (defaults 64 and 128; with 16 elements per
        span they put the paper's velocity drops within 0.5 % of their converged values).
        ``steps_per_element`` is one vehicle's; a ``Train`` with inertia has its own.
    train_steps_per_element : float
        The passage over an element of a ``Train`` with inertia (free or prescribed motion)
        none of whose blocks has an ``offset``, default 64: its default ``dt`` is
        ``min(1 / (steps_per_period f_ax), 1 / (40 f_c), h / (train_steps_per_element v))``,
        ``f_c`` the deck check's cut-off frequency (:func:`vsi.run.simulate.step_size`).
        Measured on HSLM-A1 and A10 of magnets, sprung magnets and a bogie, 100 to 400 km/h,
        one span and a chain of three (``benchmarks/step_convergence.py``,
        ``docs/step_convergence.md``): the deck's acceleration (modes <= ``f_c``) and
        deflection, the contact-force extremes (the smallest in units of the static load) and
        the speed lost within 0.5 % of a run at an eighth of the step. A train with a block
        with an ``offset`` keeps the one-vehicle default (``steps_per_element``); a train of
        massless moving forces has ``1 / (40 f_c)``.
    contact : {"linear", "second_order"}
        Contact functions: the paper's linearised (20), or with the second-order terms of (22).
    t_max : float or None
        Time limit (s); default ``time_limit_factor * L_total / v0``.
    time_limit_factor : float
        Default 10: a free vehicle that needs ten times the rigid crossing time has stalled
        for any practical purpose.
    max_steps : int or None
        Step limit, at most ``MAX_STEPS`` (1e15); default ``2 t_max / dt + 1000``, with the
        default ``dt`` of the shortest elements at the entry speed. A run whose default would be
        above ``MAX_DEFAULT_STEPS`` (1e10: a step of 1e-12 s, an entry speed of 1e-12 m/s) is
        refused unless ``max_steps`` is given (:func:`step_limit`).
    newton_tol : float
        Newton stops when the last correction is below ``newton_tol`` times the element length
        (for ``Y``) and times the static deflection scale (for ``q``). Default 1e-10.
    newton_max_iter : int
        Iterations per step before the step is halved (up to six times), default 25.
    stop_on_contact_loss : bool
        End a ``wheel`` run when its vertical contact force changes sign (default False: the
        loss is flagged and the run continues).
    free_spans : {"modal", "integrated"}
        On a chain of simply supported spans: ``modal`` (default) steps only the span under
        the vehicle and follows the spans it has left in their modes, so the cost per span
        crossed does not grow with the number of spans; ``integrated`` steps every span at
        every step. Both compute the same discrete solution (to round-off); the second is
        there for checks. No effect on a continuous guideway.
    approach_length : float
        A run-in (m, default 0: the first block starts at the start of the first span): the
        vehicle or train starts with its first block that far before the first span, on the
        rigid approach, so that it rides the track's profile (``Guideway.irregularity``)
        before it reaches the bridge. At most ``MAX_APPROACH`` (100 km). A run with a run-in
        or a profile goes through the train kernel (a vehicle as its one-block train).
    """

    elements_per_span: int = 16
    dt: float | None = None
    steps_per_period: float = 64.0
    steps_per_element: float = 128.0
    train_steps_per_element: float = 64.0
    contact: str = "linear"
    t_max: float | None = None
    time_limit_factor: float = 10.0
    max_steps: int | None = None
    newton_tol: float = 1e-10
    newton_max_iter: int = 25
    stop_on_contact_loss: bool = False
    free_spans: str = "modal"
    approach_length: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "elements_per_span",
             check.integer("elements_per_span", self.elements_per_span, low=1, high=4096))
        if self.dt is not None:
            set_(self, "dt", check.real("dt", self.dt, low=0.0, low_open=True))
        for name in ("steps_per_period", "steps_per_element", "train_steps_per_element"):
            set_(self, name, check.real(name, getattr(self, name), low=1.0))
        set_(self, "contact", check.choice("contact", self.contact, CONTACT_ORDERS))
        if self.t_max is not None:
            set_(self, "t_max", check.real("t_max", self.t_max, low=0.0, low_open=True))
        set_(self, "time_limit_factor",
             check.real("time_limit_factor", self.time_limit_factor, low=1.0))
        if self.max_steps is not None:
            set_(self, "max_steps",
                 check.integer("max_steps", self.max_steps, low=1, high=MAX_STEPS))
        set_(self, "newton_tol",
             check.real("newton_tol", self.newton_tol, low=0.0, low_open=True, high=1e-3))
        set_(self, "newton_max_iter",
             check.integer("newton_max_iter", self.newton_max_iter, low=1, high=1000))
        set_(self, "free_spans", check.choice("free_spans", self.free_spans, FREE_SPANS))
        set_(self, "approach_length", check.real("approach_length", self.approach_length,
                                                 low=0.0, high=MAX_APPROACH))
        if not isinstance(self.stop_on_contact_loss, bool):
            raise ValueError(f"stop_on_contact_loss = {self.stop_on_contact_loss!r}: "
                             "expected True or False")

    @classmethod
    def from_kwargs(cls, **kwargs) -> "SolverOptions":
        """Build from keywords, rejecting unknown ones with a 'did you mean'."""
        check.unknown_keys("solver options", kwargs, [f.name for f in fields(cls)])
        return cls(**kwargs)


def step_limit(opts: SolverOptions, t_max: float, dt: float, v0: float, f_ax: float,
               travel: str) -> int:
    """The step limit of a run: ``max_steps`` if given, else ``2 t_max / dt + 1000``.

    Raises ``ValueError`` where that default is above :data:`MAX_DEFAULT_STEPS` (or not a
    number), naming the inputs that set ``t_max`` and ``dt``: ``v0`` the entry speed, ``f_ax``
    the lowest axial frequency (Hz), ``travel`` what the run has to cover (for the message).
    """
    if opts.max_steps:
        return opts.max_steps
    n = 2.0 * t_max / dt
    if not n <= MAX_DEFAULT_STEPS:
        if opts.t_max:
            why_t = f"t_max = {opts.t_max!r} s"
        else:
            why_t = (f"t_max = {t_max:.6g} s (time_limit_factor = {opts.time_limit_factor!r} "
                     f"times {travel} at entry_speed = {v0!r} m/s)")
        if opts.dt:
            why_dt = f"dt = {opts.dt!r} s"
        else:
            why_dt = (f"dt = {dt:.6g} s (from steps_per_period = {opts.steps_per_period!r}, "
                      f"steps_per_element = {opts.steps_per_element!r} and the lowest axial "
                      f"frequency {f_ax:.6g} Hz of EA, mass_per_length and spans)")
        raise ValueError(f"{why_t}, {why_dt}: the default step limit 2 t_max / dt = {n:.3g} "
                         f"is above {MAX_DEFAULT_STEPS:.0e}; give a larger entry_speed or dt, a "
                         f"smaller t_max or time_limit_factor, or max_steps (at most "
                         f"{MAX_STEPS:.0e}) to run that long")
    return int(n) + 1000

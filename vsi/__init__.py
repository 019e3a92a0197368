"""vsi: vehicle-structure interaction with the vehicle's nominal motion ``Y(t)`` unknown.

The building-block model of Vu-Quoc & Olsson (J. Appl. Mech. 1989) on multi-span guideways:
a rigid wheel or a magnet with tight gap control crossing Bernoulli-Euler spans, solved with
an energy-conserving implicit integrator. See ``vsi.simulate``.
"""

from ._version import __version__
from .cache import warm_cache
from .guideway import Guideway
from .irregularity import Irregularity
from .reference.modes import natural_frequencies
from .options import SolverOptions
from .run.result import UNITS, SimulationResult
from .run.simulate import simulate
from .reference.statics import max_static_deflection, static_deflection
from .train import Suspension, Train
from .vehicle import Vehicle
from .reference import analytic, eurocode, modes, statics  # noqa: F401  (from vsi import eurocode)

__all__ = ["Guideway", "Vehicle", "SolverOptions", "SimulationResult", "simulate",
           "natural_frequencies", "static_deflection", "max_static_deflection",
           "warm_cache", "UNITS", "__version__", "Train", "Suspension", "Irregularity"]

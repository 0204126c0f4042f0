"""reut: elastic structures under nonconservative loads, starting with the Reut column.

Implements Bigoni & Misseroni (2020), J. Mech. Phys. Solids 134, 103741. Everything is SI;
``P > 0`` is a compressive load.
"""

from . import formulas  # noqa: E402  (the paper's closed forms, as a namespace)
from .chain import Chain
from .column import PARAMETERS, Column, preset_citation, preset_names
from .continuum import RodLoads, rod_chain, rod_critical_loads
from .dynamics import Geometry, geometry
from .errors import ConvergenceError, IntegrationError, ParameterError, ReutError
from .experiment import MEASUREMENTS, IntervalCheck, Measurement, check_measurements
from .friction import FrictionReut
from .linear import (
    REGIMES,
    CharacteristicPolynomial,
    CriticalLoads,
    Eigen,
    RouthHurwitz,
    Transition,
    characteristic_polynomial,
    critical_loads,
    damping_matrix,
    eig,
    load_matrix,
    mass_matrix,
    quasistatic_loads,
    routh_hurwitz,
    state_matrix,
    stiffness_matrix,
)
from .loads import LOADS, AnyLoad, Contact, Dead, Load, Reut, Ziegler, load_class
from .paradox import ParadoxCurve, flutter_load, limit_flutter_load, ziegler_paradox
from .report import reproduce
from .results import Trajectory, classify_outcome
from .simulate import simulate
from .stability import StabilityMap, stability_map

__version__ = "0.1.0"

"""reut: elastic structures under nonconservative loads, starting with the Reut column.

Implements Bigoni & Misseroni (2020), J. Mech. Phys. Solids 134, 103741. Everything is SI;
``P > 0`` is a compressive load.
"""

from .column import PARAMETERS, Column, preset_citation, preset_names
from .errors import ConvergenceError, IntegrationError, ParameterError, ReutError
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
from .loads import LOADS, Contact, Dead, Load, Reut, Ziegler, load_class

__version__ = "0.1.0"

"""The four loads of the paper: dead, Ziegler follower, frictionless contact and Reut.

Each load is a small frozen object holding its magnitude ``P`` [N] (``P > 0`` compressive, the
force pointing along ``-e1``) and knowing

* its force vector, Eq. (caricazzi);
* its generalised forces, the nonlinear columns of Table externalpower multiplied by ``l1`` and
  ``l2``: ``Q1 = l1 P.e_theta1`` and ``Q2 = l2 P.e_theta2 + c P.e_r2`` [N m], which enter
  (nonlinearazzo) as ``... - Q = 0``;
* its load matrix ``L`` [m] of (gengei), so that the linearised stiffness is ``K + P L``
  (equivalently ``Q = -P L alpha`` to first order, the linearised columns of the Table);
* its potential ``W`` [J] where it is conservative (Appendix A).

The dead and Ziegler loads act at the tip v; the contact and Reut loads act at the point w of the
blade on the e1 axis, at distance ``c`` from v, Eq. (oca).

The frictional realisation of the Reut load (Sect. 3) lives in :mod:`reut.friction`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ._checks import real
from .column import MAGNITUDE
from .errors import ParameterError

__all__ = [
    "Load",
    "Dead",
    "Ziegler",
    "Contact",
    "Reut",
    "LOADS",
    "load_class",
    "contact_distance",
]


def contact_distance(column, alpha1, alpha2):
    """Distance ``c`` from the tip v to the point of the blade on the e1 axis, Eq. (oca) [m].

    Parameters
    ----------
    column : Column
        The column's parameters.
    alpha1, alpha2 : float or ndarray
        Rotations of bar 1 and bar 2 [rad].

    Returns
    -------
    float or ndarray
        ``c = (l1 sin(alpha1) + l2 sin(alpha2)) / cos(alpha2)`` [m].
    """
    return (column.l1 * np.sin(alpha1) + column.l2 * np.sin(alpha2)) / np.cos(alpha2)


@dataclass(frozen=True)
class Load:
    """Base class of the loads: a force of magnitude ``P`` [N], compressive for ``P > 0``.

    Parameters
    ----------
    P : float
        Load [N]; for the contact load, its component along ``-e1``.
    """

    P: float

    name: ClassVar[str] = ""
    #: integer identifying the load in compiled kernels
    code: ClassVar[int] = -1
    conservative: ClassVar[bool] = False
    #: True when the load acts through the blade, at the point w on the e1 axis
    on_blade: ClassVar[bool] = False
    description: ClassVar[str] = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "P", real("load P", self.P, "N", "any", (0.0, MAGNITUDE[1])))

    @classmethod
    def matrix_entries(cls, l1, l2):
        """Entries ``((L11, L12), (L21, L22))`` of the load matrix [m] for lengths ``l1, l2``.

        Scalars or broadcastable arrays [m]; used for batched analyses.
        """
        raise NotImplementedError

    @classmethod
    def matrix(cls, column) -> np.ndarray:
        """The load matrix ``L`` of (gengei) [m]; the linearised stiffness is ``K + P L``."""
        return np.array(cls.matrix_entries(column.l1, column.l2), dtype=float)

    def forces(self, column, alpha1, alpha2) -> tuple[Any, Any]:
        """Generalised forces ``(Q1, Q2)`` at the configuration ``(alpha1, alpha2)`` [N m].

        Parameters
        ----------
        column : Column
            The column's parameters.
        alpha1, alpha2 : float or ndarray
            Rotations of bar 1 and bar 2 [rad].

        Returns
        -------
        tuple
            ``Q1 = l1 P.e_theta1`` and ``Q2 = l2 P.e_theta2 + c P.e_r2`` [N m], from Table
            externalpower (nonlinear columns).
        """
        raise NotImplementedError

    def force_vector(self, column, alpha1, alpha2) -> tuple[Any, Any]:
        """Components ``(P.e1, P.e2)`` of the applied force, Eq. (caricazzi) [N]."""
        raise NotImplementedError

    def potential(self, column, alpha1, alpha2):
        """Potential energy ``W`` of a conservative load, Appendix A [J].

        Raises
        ------
        ParameterError
            For the nonconservative loads (Ziegler and Reut), which admit no potential.
        """
        raise ParameterError(f"the {self.name} load is nonconservative and has no potential")

    def application_distance(self, column, alpha1, alpha2):
        """Distance ``c`` from v of the point where the load acts on the blade [m]."""
        if self.on_blade:
            return contact_distance(column, alpha1, alpha2)
        return np.zeros_like(np.asarray(alpha1, dtype=float))


@dataclass(frozen=True)
class Dead(Load):
    """Dead load: constant force ``-P e1`` applied at the tip v (conservative)."""

    name: ClassVar[str] = "dead"
    code: ClassVar[int] = 0
    conservative: ClassVar[bool] = True
    description: ClassVar[str] = "force -P e1 fixed at the tip v"

    @classmethod
    def matrix_entries(cls, l1, l2):
        return ((-l1, 0.0 * l1), (0.0 * l1, -l2))

    def forces(self, column, alpha1, alpha2):
        P = self.P
        return column.l1 * P * np.sin(alpha1), column.l2 * P * np.sin(alpha2)

    def force_vector(self, column, alpha1, alpha2):
        return -self.P + 0.0 * np.asarray(alpha1), 0.0 * np.asarray(alpha1)

    def potential(self, column, alpha1, alpha2):
        l1, l2 = column.l1, column.l2
        return self.P * (l1 * np.cos(alpha1) + l2 * np.cos(alpha2) - l1 - l2)


@dataclass(frozen=True)
class Ziegler(Load):
    """Ziegler follower load: force of modulus ``P`` at v, parallel to the bar u-v."""

    name: ClassVar[str] = "ziegler"
    code: ClassVar[int] = 1
    description: ClassVar[str] = "follower force at v, parallel to bar u-v"

    @classmethod
    def matrix_entries(cls, l1, l2):
        return ((-l1, l1), (0.0 * l1, 0.0 * l1))

    def forces(self, column, alpha1, alpha2):
        return column.l1 * self.P * np.sin(alpha1 - alpha2), 0.0 * np.asarray(alpha1)

    def force_vector(self, column, alpha1, alpha2):
        return -self.P * np.cos(alpha2), -self.P * np.sin(alpha2)


@dataclass(frozen=True)
class Contact(Load):
    """Frictionless contact: a guided weight pushing on the blade, with ``P.e1 = -P``.

    The force slides freely along the blade and stays orthogonal to it (conservative).
    """

    name: ClassVar[str] = "contact"
    code: ClassVar[int] = 2
    conservative: ClassVar[bool] = True
    on_blade: ClassVar[bool] = True
    description: ClassVar[str] = "frictionless contact on the blade, e1 component -P"

    @classmethod
    def matrix_entries(cls, l1, l2):
        return ((-l1, l1), (l1, l2))

    def forces(self, column, alpha1, alpha2):
        P, l1, l2 = self.P, column.l1, column.l2
        q1 = l1 * P * (np.sin(alpha1) - np.cos(alpha1) * np.tan(alpha2))
        q2 = -P * (l1 * np.sin(alpha1) + l2 * np.sin(alpha2)) / np.cos(alpha2) ** 2
        return q1, q2

    def force_vector(self, column, alpha1, alpha2):
        return -self.P + 0.0 * np.asarray(alpha1), -self.P * np.tan(alpha2)

    def potential(self, column, alpha1, alpha2):
        l1, l2 = column.l1, column.l2
        return (
            self.P
            * l1
            * (
                np.cos(alpha1)
                + np.sin(alpha1) * np.tan(alpha2)
                + l2 / (l1 * np.cos(alpha2))
                - 1.0
                - l2 / l1
            )
        )


@dataclass(frozen=True)
class Reut(Load):
    """Reut load: force ``-P e1`` acting on the blade at its point w on the fixed e1 axis.

    The force slides along the blade and stays parallel to e1 (nonconservative), Eq. (straza).
    """

    name: ClassVar[str] = "reut"
    code: ClassVar[int] = 3
    on_blade: ClassVar[bool] = True
    description: ClassVar[str] = "force -P e1 on the fixed e1 axis, sliding along the blade"

    @classmethod
    def matrix_entries(cls, l1, l2):
        return ((-l1, 0.0 * l1), (l1, 0.0 * l1))

    def forces(self, column, alpha1, alpha2):
        q = column.l1 * self.P * np.sin(alpha1)
        return q, -q

    def force_vector(self, column, alpha1, alpha2):
        return -self.P + 0.0 * np.asarray(alpha1), 0.0 * np.asarray(alpha1)


#: The ideal loads by name.
LOADS: dict[str, type[Load]] = {cls.name: cls for cls in (Dead, Ziegler, Contact, Reut)}


def load_class(load) -> type[Load]:
    """Resolve a load given by name, class or instance to its class.

    Parameters
    ----------
    load : str, Load subclass or Load
        ``"dead"``, ``"ziegler"``, ``"contact"``, ``"reut"``, or the class, or an instance.

    Returns
    -------
    type
        The :class:`Load` subclass.

    Raises
    ------
    ParameterError
        If the name is unknown.
    """
    if isinstance(load, Load):
        return type(load)
    if isinstance(load, type) and issubclass(load, Load) and load in LOADS.values():
        return load
    if isinstance(load, str) and load.lower() in LOADS:
        return LOADS[load.lower()]
    raise ParameterError(f"unknown load {load!r}; allowed: {', '.join(LOADS)}")

"""The four loads of the paper: dead, Ziegler follower, frictionless contact and Reut.

Each load is a small frozen object holding its magnitude ``P`` [N] (``P > 0`` compressive, the
force pointing along ``-e1``) and knowing, for a two-link :class:`~reut.column.Column` or an
N-link :class:`~reut.chain.Chain`,

* its force vector, Eq. (6) (here, for the two-link case);
* its generalised forces ``Q_i = P . dw/dalpha_i`` [N m], which enter the equations of motion
  (Eq. (10)) as ``... - Q = 0``; for N = 2 the nonlinear columns of Table 1 times ``l1``, ``l2``;
* its load matrix ``L`` [m] of Eq. (12), so that the linearised stiffness is ``K + P L``
  (``Q = -P L alpha`` to first order, the linearised columns of Table 1);
* its potential ``W`` [J] where it is conservative (App. A).

The forces and their derivatives are defined once, in :mod:`reut._physics`; ``L`` is their
derivative at the straight configuration (:func:`reut.chain.load_matrix_of`). The dead and
Ziegler loads act at the tip v; the contact and Reut loads act at the point w of the blade on the
e1 axis, at distance ``c`` from v, Eq. (2).

The frictional realisation of the Reut load (Sect. 3) lives in :mod:`reut.friction`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ._checks import _brief, float_array, number_like, real
from .column import MAGNITUDE
from .errors import ParameterError

__all__ = [
    "AnyLoad",
    "Load",
    "Dead",
    "Ziegler",
    "Contact",
    "Reut",
    "LOADS",
    "load_class",
    "contact_distance",
]


def contact_distance(structure, *alpha):
    """Distance ``c`` from the tip v to the point of the blade on the e1 axis, Eq. (2) [m].

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    *alpha : float or ndarray
        Rotations of the N links [rad] (``alpha1, alpha2`` for a column).

    Returns
    -------
    float or ndarray
        ``c = (sum_i l_i sin(alpha_i)) / cos(alpha_N)`` [m].
    """
    from . import _physics
    from .system import as_chain, pack

    p = pack(as_chain(structure), Dead(0.0))
    return _physics.contact_distance(p, _angles(p, alpha))


def _angles_of(structure, alpha):
    from .system import pack

    return _angles(pack(structure, Dead(0.0)), alpha)


def _angles(p, alpha):
    n = int(p[0])
    if len(alpha) != n:
        raise ParameterError(f"{len(alpha)} rotations given for a structure of {n} links; "
                             f"allowed: {n} rotations [rad]")
    from ._checks import state_values

    return state_values(alpha, [f"alpha{i + 1} [rad]" for i in range(n)])


@dataclass(frozen=True)
class AnyLoad:
    """What every load is to the rest of :mod:`reut`: the ideal loads and the friction load.

    A load has a ``name``, a kernel ``code``, says whether it is ``conservative`` and whether
    it acts ``on_blade``, writes its entries of the :mod:`reut._physics` parameter vector
    (:meth:`kernel_fields`) and describes itself (:meth:`describe`); the simulation, the
    kernels and the observables use nothing else, so that no caller branches on its type.
    """

    name: ClassVar[str] = ""
    #: integer identifying the load in compiled kernels
    code: ClassVar[int] = -1
    conservative: ClassVar[bool] = False
    #: True when the load acts through the blade, at the point w on the e1 axis
    on_blade: ClassVar[bool] = False
    description: ClassVar[str] = ""

    def kernel_fields(self, structure) -> dict[int, float]:
        """The entries of the :mod:`reut._physics` parameter vector this load sets."""
        raise NotImplementedError

    def describe(self, structure) -> dict[str, Any]:
        """JSON-ready description of the load acting on ``structure``."""
        raise NotImplementedError


@dataclass(frozen=True)
class Load(AnyLoad):
    """Base class of the ideal loads: a force of magnitude ``P`` [N], compressive for ``P > 0``.

    Parameters
    ----------
    P : float
        Load [N]; for the contact load, its component along ``-e1``.
    """

    P: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "P", real("load P", self.P, "N", "any", (0.0, MAGNITUDE[1])))

    def kernel_fields(self, structure) -> dict[int, float]:
        """The entries of the :mod:`reut._physics` parameter vector this load sets."""
        return {1: float(self.code), 2: self.P}

    def describe(self, structure) -> dict[str, Any]:
        """JSON-ready description of the load acting on ``structure``."""
        return {"load": self.name, "P": self.P}

    @classmethod
    def matrix_entries(cls, l1, l2):
        """Entries ``((L11, L12), (L21, L22))`` of the two-link load matrix [m], Eq. (12).

        Scalars or broadcastable arrays [m], each finite and >= 0; used for batched analyses.
        """
        from .chain import load_matrix_of

        lengths = []
        for name, value in (("l1", l1), ("l2", l2)):
            if not number_like(value, "nonnegative"):  # a chart's grids, double-doubles too
                raise ParameterError(f"{name} = {_brief(value)} is not a length or an array of "
                                     "them; allowed: finite numbers >= 0 [m]")
            lengths.append(float_array(value) if isinstance(value, list | tuple) else value)
        (a, b), (c, d) = load_matrix_of(cls.code, tuple(lengths))
        return ((a, b), (c, d))

    @classmethod
    def matrix(cls, structure) -> np.ndarray:
        """The load matrix ``L`` [m], Eq. (12); the linearised stiffness is ``K + P L``."""
        from .system import as_chain

        return as_chain(structure).load_matrix(cls)

    def forces(self, structure, *alpha) -> tuple[Any, ...]:
        """Generalised forces ``(Q_1, .., Q_N)`` at the configuration ``alpha`` [N m].

        Parameters
        ----------
        structure : Column or Chain
            The structure.
        *alpha : float or ndarray
            Rotations of the N links [rad] (``alpha1, alpha2`` for a column).

        Returns
        -------
        tuple
            ``Q_i = P . dw/dalpha_i`` [N m]; for N = 2, ``Q1 = l1 P.e_theta1`` and
            ``Q2 = l2 P.e_theta2 + c P.e_r2`` from Table 1 (nonlinear columns).
        """
        from . import _physics
        from .system import pack

        p = pack(structure, self)
        a = np.array(np.broadcast_arrays(*_angles(p, alpha)))
        q = np.empty_like(a)
        _physics.generalised_forces(p, self.P, a, q)
        return tuple(q[i][()] if q[i].ndim == 0 else q[i] for i in range(len(q)))

    def force_vector(self, structure, *alpha) -> tuple[Any, Any]:
        """Components ``(P.e1, P.e2)`` of the applied force, Eq. (6) [N] (N rotations)."""
        raise NotImplementedError

    def potential(self, structure, *alpha):
        """Potential energy ``W`` of a conservative load, App. A [J] (N rotations).

        Raises
        ------
        ParameterError
            For the nonconservative loads (Ziegler and Reut), which admit no potential.
        """
        raise ParameterError(f"the {self.name} load is nonconservative and has no potential")

    def application_distance(self, structure, *alpha):
        """Distance ``c`` from v of the point where the load acts on the blade [m]."""
        if self.on_blade:
            return contact_distance(structure, *alpha)
        return np.zeros_like(_angles_of(structure, alpha)[-1])


@dataclass(frozen=True)
class Dead(Load):
    """Dead load: constant force ``-P e1`` applied at the tip v (conservative)."""

    name: ClassVar[str] = "dead"
    code: ClassVar[int] = 0
    conservative: ClassVar[bool] = True
    description: ClassVar[str] = "force -P e1 fixed at the tip v"

    def force_vector(self, structure, *alpha):
        a = _angles_of(structure, alpha)
        return -self.P + 0.0 * a[-1], 0.0 * a[-1]

    def potential(self, structure, *alpha):
        from . import _physics
        from .system import pack

        p = pack(structure, self)
        x, _ = _physics.head_position(p, _angles(p, alpha))
        return self.P * (x - float(np.sum(p[_physics.HEADER:_physics.HEADER + int(p[0])])))


@dataclass(frozen=True)
class Ziegler(Load):
    """Ziegler follower load: force of modulus ``P`` at v, parallel to the bar u-v."""

    name: ClassVar[str] = "ziegler"
    code: ClassVar[int] = 1
    description: ClassVar[str] = "follower force at v, parallel to bar u-v"

    def force_vector(self, structure, *alpha):
        a = _angles_of(structure, alpha)
        return -self.P * np.cos(a[-1]), -self.P * np.sin(a[-1])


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

    def force_vector(self, structure, *alpha):
        a = _angles_of(structure, alpha)
        return -self.P + 0.0 * a[-1], -self.P * np.tan(a[-1])

    def potential(self, structure, *alpha):
        """``P (x_w - sum l_i)``: the e1 coordinate of the contact point, ``x_w = x_v + c sin
        alpha_N`` (App. A for two links) [J]."""
        from . import _physics
        from .system import pack

        p = pack(structure, self)
        a = _angles(p, alpha)
        x, _ = _physics.head_position(p, a)
        x_w = x + _physics.contact_distance(p, a) * np.sin(a[-1])
        return self.P * (x_w - float(np.sum(p[_physics.HEADER:_physics.HEADER + int(p[0])])))


@dataclass(frozen=True)
class Reut(Load):
    """Reut load: force ``-P e1`` acting on the blade at its point w on the fixed e1 axis.

    The force slides along the blade and stays parallel to e1 (nonconservative), Eq. (8).
    """

    name: ClassVar[str] = "reut"
    code: ClassVar[int] = 3
    on_blade: ClassVar[bool] = True
    description: ClassVar[str] = "force -P e1 on the fixed e1 axis, sliding along the blade"

    def force_vector(self, structure, *alpha):
        a = _angles_of(structure, alpha)
        return -self.P + 0.0 * a[-1], 0.0 * a[-1]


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

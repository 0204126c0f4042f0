"""Nonlinear equations of motion (nonlinearazzo), geometry and energies of the column.

With ``a = (alpha1, alpha2)`` [rad] and ``w = a'`` [rad/s], (nonlinearazzo) reads

    M11 a1'' + M12 cos(a1 - a2) a2'' + M12 w2^2 sin(a1 - a2)
        + k1 a1 + k2 (a1 - a2) + c1 w1 + c2 (w1 - w2) - Q1 = 0,
    M12 cos(a1 - a2) a1'' + M22 a2'' - M12 w1^2 sin(a1 - a2)
        - k2 (a1 - a2) - c2 (w1 - w2) - Q2 = 0,

with ``M11, M12, M22`` from :meth:`reut.column.Column.mass_coefficients` (bars, blade and the
point masses ``m_hinge`` at u and ``m_tip`` at v) and the generalised forces ``Q1 = l1 P.e_theta1``,
``Q2 = l2 P.e_theta2 + c P.e_r2`` [N m] of each load (Table externalpower; :mod:`reut.loads`,
:mod:`reut.friction`). The first-order state is ``y = (alpha1, alpha2, omega1, omega2)``.

Assumptions: rigid bars and blade, a horizontal plane (no gravity), linear viscoelastic hinges,
loads applied at v (dead, Ziegler) or at the point w of the blade on the ``e1`` axis (contact,
Reut, friction), Eq. (oca). The blade is finite: a load acting through it is lost when
``|c| = l3 / 2`` (the event ``off_blade``).

This module is plain numpy (no compiled code). The compiled right-hand side used by the
integrators lives in :mod:`reut._kernels`; it takes the flat parameter vector of :func:`pack`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .friction import FrictionReut, require_rig
from .loads import Load, contact_distance

__all__ = [
    "PARAM_NAMES",
    "pack",
    "make_rhs",
    "rhs_from_params",
    "generalised_forces",
    "load_value",
    "kinetic_energy",
    "elastic_energy",
    "load_power",
    "head_position",
    "Geometry",
    "geometry",
]

#: Layout of the flat parameter vector passed to the compiled kernels (SI units).
PARAM_NAMES: tuple[str, ...] = (
    "M11", "M12", "M22", "k1", "k2", "c1", "c2", "l1", "l2", "l3",
    "P", "R", "mu_s", "mu_d", "v_p", "eps", "law",
)


def _check_load(load) -> None:
    if isinstance(load, Load | FrictionReut) and load.code >= 0:
        return
    raise ParameterError(
        f"load = {load!r} is not a load; allowed: Dead(P), Ziegler(P), Contact(P), Reut(P) "
        "from reut.loads or FrictionReut(P0=... | R=...) [N]"
    )


def pack(column, load) -> tuple[np.ndarray, int]:
    """Flatten a column and a load into the kernels' parameter vector and load code.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load or FrictionReut
        An ideal load at constant ``P`` (codes 0..3) or the friction load (code 4).

    Returns
    -------
    params : ndarray, shape (17,)
        Float64 values in the order of :data:`PARAM_NAMES` (unused entries are 0).
    code : int
        The load code.

    Raises
    ------
    ParameterError
        If the load is not a load, or the friction rig's parameters are missing or inconsistent.
    """
    from .friction import FRICTION_LAWS

    _check_load(load)
    m11, m12, m22 = column.mass_coefficients()
    p = dict.fromkeys(PARAM_NAMES, 0.0)
    p.update(M11=m11, M12=m12, M22=m22, k1=column.k1, k2=column.k2, c1=column.c1,
             c2=column.c2, l1=column.l1, l2=column.l2, l3=column.l3)
    if isinstance(load, FrictionReut):
        require_rig(column, load.law)
        p.update(R=load.normal_force(column), mu_d=column.mu_d, v_p=column.v_p, eps=column.eps,
                 mu_s=column.mu_s if column.mu_s is not None else column.mu_d,
                 law=float(FRICTION_LAWS[load.law]))
    else:
        p["P"] = load.P
    return np.array([p[n] for n in PARAM_NAMES], dtype=np.float64), int(load.code)


def load_value(column, load, alpha1, alpha2, omega1, omega2):
    """Magnitude ``P`` of the load along a motion [N] (constant for the ideal loads).

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load or FrictionReut
        The load.
    alpha1, alpha2, omega1, omega2 : ndarray
        Rotations [rad] and angular velocities [rad/s].

    Returns
    -------
    ndarray
        ``P`` [N], compressive for > 0: ``load.P`` for the ideal loads, ``R mu(v_rel)`` for
        the friction load.
    """
    if isinstance(load, FrictionReut):
        return load.load(column, alpha1, alpha2, omega1, omega2)
    return np.full(np.shape(alpha1), load.P, dtype=float)


def generalised_forces(column, load, alpha1, alpha2, omega1=0.0, omega2=0.0):
    """Generalised forces ``(Q1, Q2)`` of any load, Table externalpower [N m].

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load or FrictionReut
        The load.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].
    omega1, omega2 : float or ndarray, optional
        Angular velocities [rad/s]; only the friction load depends on them.

    Returns
    -------
    tuple
        ``(Q1, Q2)`` [N m], entering (nonlinearazzo) as ``... - Q = 0``.
    """
    _check_load(load)
    if isinstance(load, FrictionReut):
        return load.forces(column, alpha1, alpha2, omega1, omega2)
    return load.forces(column, alpha1, alpha2)


def make_rhs(column, load):
    """A plain-Python right-hand side ``f(t, y)`` of (nonlinearazzo), for scipy and checks.

    Written with :mod:`math` on scalars, independently of the compiled kernel (which it is
    tested against); it is the "plain Python right-hand side" of the benchmarks.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load or FrictionReut
        The load.

    Returns
    -------
    callable
        ``f(t, y) -> list`` with ``y = (alpha1, alpha2, omega1, omega2)`` [rad, rad/s] and
        ``f = (omega1, omega2, alpha1'', alpha2'')`` [rad/s, rad/s^2].
    """
    return rhs_from_params(*pack(column, load))


def rhs_from_params(params, code: int):
    """The plain-Python right-hand side of :func:`make_rhs`, from the kernels' flat form.

    Parameters
    ----------
    params : array_like, shape (17,)
        Parameter vector in the order of :data:`PARAM_NAMES` (SI units).
    code : int
        Load code: 0 dead, 1 Ziegler, 2 contact, 3 Reut, 4 friction.

    Returns
    -------
    callable
        ``f(t, y) -> list`` [rad/s, rad/s^2].
    """
    M11, M12, M22, k1, k2, c1, c2, l1, l2, l3, P, R, mu_s, mu_d, v_p, eps, law = (
        float(x) for x in params
    )
    code = int(code)
    sin, cos, tan = math.sin, math.cos, math.tan
    avp = abs(v_p)
    law = int(law)

    def mu(x):
        ax = abs(x)
        if law == 1:
            return mu_d * math.tanh(2.0 * x / eps)
        if ax >= eps:
            s = 1.0 if x > 0 else -1.0
            if law == 2:
                return s * (mu_d + (mu_s - mu_d) * math.exp(-(ax - eps) / eps))
            return s * mu_d
        g = (x / eps) * (2.0 - ax / eps)
        return g * (mu_s if law == 2 else mu_d)

    def f(t, y):
        a1, a2, w1, w2 = y[0], y[1], y[2], y[3]
        d = a1 - a2
        s, c = sin(d), cos(d)
        if code == 0:
            q1, q2 = l1 * P * sin(a1), l2 * P * sin(a2)
        elif code == 1:
            q1, q2 = l1 * P * sin(d), 0.0
        elif code == 2:
            ca2 = cos(a2)
            q1 = l1 * P * (sin(a1) - cos(a1) * tan(a2))
            q2 = -P * (l1 * sin(a1) + l2 * sin(a2)) / (ca2 * ca2)
        else:
            Pn = P if code == 3 else R * mu((v_p + l1 * sin(a1) * (w2 - w1)) / avp)
            q1 = l1 * Pn * sin(a1)
            q2 = -q1
        r1 = q1 - (M12 * w2 * w2 * s + k1 * a1 + k2 * d + c1 * w1 + c2 * (w1 - w2))
        r2 = q2 - (-M12 * w1 * w1 * s - k2 * d - c2 * (w1 - w2))
        m12 = M12 * c
        det = M11 * M22 - m12 * m12
        return [w1, w2, (M22 * r1 - m12 * r2) / det, (M11 * r2 - m12 * r1) / det]

    return f


def kinetic_energy(column, alpha1, alpha2, omega1, omega2):
    """Kinetic energy of bars, blade and point masses [J].

    Parameters
    ----------
    column : Column
        The column's parameters.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].
    omega1, omega2 : float or ndarray
        Angular velocities [rad/s].

    Returns
    -------
    float or ndarray
        ``T = (M11 w1^2 + 2 M12 cos(a1 - a2) w1 w2 + M22 w2^2) / 2`` [J].
    """
    m11, m12, m22 = column.mass_coefficients()
    w1, w2 = np.asarray(omega1, float), np.asarray(omega2, float)
    return 0.5 * (m11 * w1 * w1 + 2 * m12 * np.cos(np.subtract(alpha1, alpha2)) * w1 * w2
                  + m22 * w2 * w2)


def elastic_energy(column, alpha1, alpha2):
    """Elastic energy stored in the hinges [J].

    Parameters
    ----------
    column : Column
        The column's parameters.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].

    Returns
    -------
    float or ndarray
        ``U = k1 a1^2 / 2 + k2 (a2 - a1)^2 / 2`` [J].
    """
    a1, a2 = np.asarray(alpha1, float), np.asarray(alpha2, float)
    return 0.5 * column.k1 * a1 * a1 + 0.5 * column.k2 * (a2 - a1) ** 2


def load_power(column, load, alpha1, alpha2, omega1, omega2):
    """Power delivered by the load to the column [W].

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load or FrictionReut
        The load.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].
    omega1, omega2 : float or ndarray
        Angular velocities [rad/s].

    Returns
    -------
    float or ndarray
        ``Q1 w1 + Q2 w2`` [W]. With it, ``d(T + U)/dt = power - c1 w1^2 - c2 (w2 - w1)^2``
        for every load.
    """
    q1, q2 = generalised_forces(column, load, alpha1, alpha2, omega1, omega2)
    return q1 * np.asarray(omega1, float) + q2 * np.asarray(omega2, float)


def head_position(column, alpha1, alpha2):
    """Position of the head v [m].

    Parameters
    ----------
    column : Column
        The column's parameters.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].

    Returns
    -------
    tuple
        ``(x, y) = l1 e_r1 + l2 e_r2`` [m].
    """
    return (column.l1 * np.cos(alpha1) + column.l2 * np.cos(alpha2),
            column.l1 * np.sin(alpha1) + column.l2 * np.sin(alpha2))


@dataclass(frozen=True)
class Geometry:
    """Points of the column in the plane, for drawings [m].

    Each point is an array of shape ``(2,) + shape(alpha1)``: row 0 is ``x`` (along ``e1``),
    row 1 is ``y`` (along ``e2``), so that ``x, y = g.v``.

    Attributes
    ----------
    o : ndarray
        The clamp (origin).
    u : ndarray
        The middle hinge, ``l1 e_r1``.
    v : ndarray
        The head, ``l1 e_r1 + l2 e_r2``.
    blade_end_a, blade_end_b : ndarray
        Ends of the blade, ``v - (l3/2) e_theta2`` (blade coordinate ``+l3/2``) and
        ``v + (l3/2) e_theta2`` (``-l3/2``), Eq. (strasoccia).
    w : ndarray
        The contact point on the ``e1`` axis, ``v - c e_theta2``; it lies beyond the blade's
        ends when ``|c| > l3/2``.
    c : ndarray
        The contact coordinate (oca) [m].
    l3 : float
        Length of the blade [m].
    """

    o: np.ndarray
    u: np.ndarray
    v: np.ndarray
    blade_end_a: np.ndarray
    blade_end_b: np.ndarray
    w: np.ndarray
    c: np.ndarray
    l3: float

    @property
    def on_blade(self) -> np.ndarray:
        """True where the contact point lies on the blade, ``|c| < l3 / 2``."""
        return np.abs(self.c) < 0.5 * self.l3


def _angle(value, name: str) -> np.ndarray:
    """A rotation or an array of rotations as float, or a ParameterError naming it."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):  # pragma: no cover - ragged nested sequences
        arr = None
    if arr is None or arr.dtype.kind not in "iuf" or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} = {value!r} is not a finite real number or an array of "
                             "them; allowed: finite rotations [rad]")
    return arr.astype(float)


def geometry(column, alpha1, alpha2) -> Geometry:
    """Positions of the clamp, hinge, head, blade ends and contact point (vectorised) [m].

    Parameters
    ----------
    column : Column
        The column's parameters.
    alpha1, alpha2 : float or array_like
        Rotations of bar 1 and bar 2 [rad], broadcast together.

    Returns
    -------
    Geometry
        The points, each of shape ``(2,) + shape``.

    Raises
    ------
    ParameterError
        If a rotation is not a finite real number (or array of them), or the two do not
        broadcast together.
    """
    a1, a2 = _angle(alpha1, "alpha1"), _angle(alpha2, "alpha2")
    try:
        a1, a2 = np.broadcast_arrays(a1, a2)
    except ValueError:
        raise ParameterError(f"alpha1 (shape {a1.shape}) and alpha2 (shape {a2.shape}) do not "
                             "broadcast together; allowed: arrays of one shape [rad]") from None
    er1 = np.stack([np.cos(a1), np.sin(a1)])
    er2 = np.stack([np.cos(a2), np.sin(a2)])
    et2 = np.stack([-np.sin(a2), np.cos(a2)])
    o = np.zeros_like(er1)
    u = column.l1 * er1
    v = u + column.l2 * er2
    half = 0.5 * column.l3
    c = np.asarray(contact_distance(column, a1, a2), dtype=float)
    return Geometry(o=o, u=u, v=v, blade_end_a=v - half * et2, blade_end_b=v + half * et2,
                    w=v - c * et2, c=c, l3=column.l3)

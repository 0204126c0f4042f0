"""The Reut load realised by Coulomb friction against a moving cylinder (Sect. 3).

The blade of the column is pressed with a constant normal force ``R`` [N] against a cylinder that
moves along ``e1`` at the speed ``v_p`` [m/s]. The friction force acts at the point w of the blade
on the ``e1`` axis, Eq. (oca), along ``-e1``; its magnitude is ``P = R mu(v_rel)``, Eq. (tzioo),
with the sliding speed, Eq. (catzone),

    v_rel = v_p + l1 sin(alpha1) (alpha2' - alpha1')          [m/s],

compressive (``P > 0``) for ``v_rel > 0``. Given ``P``, the load enters the equations of motion
exactly as the ideal Reut load (Table externalpower): ``Q1 = l1 P sin(alpha1)``, ``Q2 = -Q1``.

Model assumptions
-----------------
* ``R`` is constant and the contact never leaves the ``e1`` axis; only the ``e1`` component of the
  sliding velocity drives the friction (the paper's Eq. (tzioo)); the transverse velocity of w,
  Eq. (catzo), is resisted by nothing.
* Coulomb's law ``P = R mu_d sign(v_rel)`` is regularised, as the paper does following Martins et
  al. (1990), so that the equations remain ordinary differential equations. **The regularised
  law has no true stick phase**: inside the band ``|v_rel| < eps |v_p|`` the contact creeps, and
  the friction force grows continuously with the sliding speed (a stiff, viscous-like branch).
  The trajectory's ``slip`` flag is ``|v_rel| >= eps |v_p|``.

Reading of the paper's regularisation
-------------------------------------
The paper gives only "the regularization reported in Martins et al., with the small parameter
eps = 0.04". We read it as

    sgn_e(x) = sign(x)                  for |x| >= e,
    sgn_e(x) = (x / e) (2 - |x| / e)    for |x| <  e,

applied to the *dimensionless* speed ``x = v_rel / |v_p|`` with ``e = eps``: ``eps`` is
then dimensionless (a width of 4 % of the cylinder speed, 0.8 mm/s for the rig), ``sgn_e`` is
continuous with a continuous slope, and in the straight configuration (``x = sign(v_p)``) the
load is exactly ``P0 = mu_d R sign(v_p)``, the paper's "load transmitted through friction in the
straight configuration". Dividing by ``|v_p|`` rather than ``v_p`` keeps the direction of the
force tied to the sign of ``v_rel``, as in (tzioo), for either direction of the cylinder. The
C reference ``shared/bench/dopri_ref.c`` uses the same law.

Laws offered (``mu(x)`` with ``x = v_rel / |v_p|``, ``e = eps``)
------------------------------------------------------------------
``"martins"`` (default, the paper's)
    ``mu_d sgn_e(x)``.
``"tanh"``
    ``mu_d tanh(2 x / e)``: smooth everywhere, with the same slope ``2 mu_d / e`` at ``x = 0``
    as ``"martins"``; ``tanh(2 / e)`` differs from 1 by less than ``1e-21`` for ``e <= 0.04``.
``"stribeck"``
    the only law using ``mu_s``: ``mu_s sgn_e(x)`` in the band, then an exponential decay from
    ``mu_s`` to ``mu_d`` outside it, ``sign(x) (mu_d + (mu_s - mu_d) exp(-(|x| - e) / e))``.
    Equal to ``"martins"`` when ``mu_s = mu_d``.

``"martins"`` and ``"tanh"`` model kinetic friction only and ignore ``mu_s`` (the paper takes
``mu_s = mu_d``).

Reference: J. A. C. Martins, J. T. Oden, F. M. F. Simoes (1990), A study of static and kinetic
friction, Int. J. Engng Sci. 28, 29-92.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ._checks import real
from .column import MAGNITUDE
from .errors import ParameterError

__all__ = [
    "FRICTION_LAWS",
    "MAX_FORCE",
    "FrictionReut",
    "sgn_martins",
    "friction_coefficient",
    "relative_velocity",
    "require_rig",
]

#: Friction laws by name, with the integer code the compiled kernel uses.
FRICTION_LAWS: dict[str, int] = {"martins": 0, "tanh": 1, "stribeck": 2}


def sgn_martins(x, e):
    """Regularised sign of Martins et al. (1990) [-].

    Parameters
    ----------
    x : float or ndarray
        Argument [-].
    e : float
        Half-width of the band, ``0 < e`` [-].

    Returns
    -------
    float or ndarray
        ``sign(x)`` for ``|x| >= e``, ``(x / e) (2 - |x| / e)`` otherwise.
    """
    # branch-free (np.where would evaluate, and warn in, both branches); clipping before the
    # division keeps |x / e| <= 1, so that nothing overflows for a tiny band
    if not e > 0:
        raise ParameterError(f"band half-width e = {e!r} is out of range; allowed: e > 0 [-]")
    s = np.clip(np.asarray(x, dtype=float), -e, e) / e
    out = s * (2.0 - np.abs(s))
    return out[()] if out.ndim == 0 else out


def friction_coefficient(x, law: str, mu_s: float, mu_d: float, eps: float):
    """Regularised friction coefficient ``mu(x)`` of the dimensionless sliding speed [-].

    Parameters
    ----------
    x : float or ndarray
        Sliding speed relative to the cylinder speed, ``v_rel / |v_p|`` [-].
    law : str
        ``"martins"``, ``"tanh"`` or ``"stribeck"`` (see the module notes).
    mu_s, mu_d : float
        Static and dynamic friction coefficients [-] (``mu_s`` only enters ``"stribeck"``).
    eps : float
        Band half-width [-].

    Returns
    -------
    float or ndarray
        ``mu(x)``, odd in ``x``, ``P = R mu(x)`` [-].
    """
    _check_law(law)
    x = np.asarray(x, dtype=float)
    if law == "martins":
        out = mu_d * np.asarray(sgn_martins(x, eps))
    elif law == "tanh":
        out = mu_d * np.tanh(2.0 * x / eps)
    else:
        ax = np.abs(x)
        outside = np.sign(x) * (mu_d + (mu_s - mu_d) * np.exp(-(ax - eps) / eps))
        out = np.where(ax >= eps, outside, mu_s * np.asarray(sgn_martins(x, eps)))
    out = np.asarray(out, dtype=float)
    return out[()] if out.ndim == 0 else out


def relative_velocity(column, alpha1, alpha2, omega1, omega2, v_p=None):
    """Sliding speed of the blade on the cylinder along ``e1``, Eq. (catzone) [m/s].

    Parameters
    ----------
    column : Column
        The column.
    alpha1, alpha2 : float or ndarray
        Rotations [rad].
    omega1, omega2 : float or ndarray
        Angular velocities [rad/s].
    v_p : float, optional
        Speed of the surface the speed is relative to [m/s]: default the column's cylinder
        speed ``column.v_p`` (0 when unset); 0 gives the speed in the fixed frame.

    Returns
    -------
    float or ndarray
        ``v_p + l1 sin(alpha1) (omega2 - omega1)`` [m/s].
    """
    if v_p is None:
        v_p = column.v_p if column.v_p is not None else 0.0
    return v_p + column.l1 * np.sin(alpha1) * (np.asarray(omega2) - np.asarray(omega1))


def require_rig(column, law: str = "martins") -> None:
    """Check that the column carries the friction rig's parameters.

    Raises
    ------
    ParameterError
        If ``v_p``, ``mu_d``, ``eps`` (or ``mu_s`` for the ``"stribeck"`` law) is missing.
    """
    needed = ["v_p", "mu_d", "eps"] + (["mu_s"] if law == "stribeck" else [])
    for name in needed:
        if getattr(column, name) is None:
            raise ParameterError(
                f"parameter {name} = None: the friction load needs the rig's parameters "
                f"{', '.join(needed)}; set them (e.g. --set {name}=...) or start from the "
                "bigoni2020 preset"
            )


def _check_law(law) -> None:
    if not isinstance(law, str) or law not in FRICTION_LAWS:
        raise ParameterError(
            f"friction law = {law!r} is unknown; allowed: {', '.join(FRICTION_LAWS)}"
        )


#: Largest magnitude of ``P0`` and ``R`` [N], as for the ideal loads' ``P``: beyond it the
#: products of SI quantities in the equations of motion leave double precision.
MAX_FORCE = MAGNITUDE[1]


def _force(name: str, value, rule: str) -> float:
    return real(f"friction load {name}", value, "N", rule, (0.0, MAX_FORCE))


@dataclass(frozen=True)
class FrictionReut:
    """Reut load produced by friction against a cylinder moving at ``v_p`` (Sect. 3).

    Give exactly one of ``P0`` and ``R``.

    Parameters
    ----------
    P0 : float, optional
        Load in the straight configuration [N], ``P0 = R mu(sign(v_p))``; for the paper's law,
        ``P0 = mu_d R`` (``v_p > 0``). Its sign must be that of ``v_p`` (a cylinder moving along
        ``+e1`` can only push).
    R : float, optional
        Normal force pressing the blade on the cylinder [N], >= 0.
    law : str, optional
        Regularised friction law: ``"martins"`` (default, the paper's), ``"tanh"`` or
        ``"stribeck"``; see :mod:`reut.friction`.

    Raises
    ------
    ParameterError
        If both or neither of ``P0`` and ``R`` are given, if one is not a finite number of
        magnitude <= :data:`MAX_FORCE` (``R`` negative), or if the law is unknown.

    Examples
    --------
    >>> FrictionReut(P0=15.0).law
    'martins'
    """

    P0: float | None = None
    R: float | None = None
    law: str = "martins"

    name: ClassVar[str] = "friction"
    #: integer identifying the load in compiled kernels (the ideal loads use 0..3)
    code: ClassVar[int] = 4
    conservative: ClassVar[bool] = False
    on_blade: ClassVar[bool] = True
    description: ClassVar[str] = "Reut load from Coulomb friction on a moving cylinder"

    def __post_init__(self) -> None:
        if (self.P0 is None) == (self.R is None):
            raise ParameterError(
                f"friction load: P0 = {self.P0!r}, R = {self.R!r}; give exactly one of P0 (load "
                "in the straight configuration [N]) and R (normal force [N])"
            )
        if self.P0 is not None:
            object.__setattr__(self, "P0", _force("P0", self.P0, "any"))
        else:
            object.__setattr__(self, "R", _force("R", self.R, "nonnegative"))
        _check_law(self.law)

    # -- conversions that need the column's rig parameters ---------------------------------------
    def coefficient(self, column, x):
        """Friction coefficient ``mu(x)`` at ``x = v_rel / |v_p|`` for this column [-]."""
        require_rig(column, self.law)
        mu_s = column.mu_s if column.mu_s is not None else column.mu_d
        return friction_coefficient(x, self.law, mu_s, column.mu_d, column.eps)

    def normal_force(self, column) -> float:
        """The normal force ``R`` [N], computed from ``P0`` when ``P0`` was given.

        Raises
        ------
        ParameterError
            If the rig's parameters are missing, if ``P0 != 0`` while ``mu(sign(v_p)) = 0``, or
            if ``P0`` and ``v_p`` have opposite signs (it would need ``R < 0``).
        """
        require_rig(column, self.law)
        if self.R is not None:
            return self.R
        mu0 = float(self.coefficient(column, math.copysign(1.0, column.v_p)))
        if self.P0 == 0.0:
            return 0.0
        if mu0 == 0.0:
            raise ParameterError(
                f"friction load P0 = {self.P0!r} N cannot be produced with mu_d = {column.mu_d!r}; "
                "allowed: mu_d > 0"
            )
        R = self.P0 / mu0
        if R < 0:
            raise ParameterError(
                f"friction load P0 = {self.P0!r} N has the opposite sign of v_p = {column.v_p!r} "
                "m/s; allowed: P0 > 0 with v_p > 0 (compressive) or P0 < 0 with v_p < 0"
            )
        return R

    def straight_load(self, column) -> float:
        """Load in the straight configuration at rest, ``P0 = R mu(sign(v_p))`` [N]."""
        if self.P0 is not None:
            self.normal_force(column)  # validates the sign and the rig
            return self.P0
        return self.R * float(self.coefficient(column, math.copysign(1.0, column.v_p)))

    def load(self, column, alpha1, alpha2, omega1, omega2):
        """Friction load ``P = R mu(v_rel / |v_p|)``, Eq. (tzioo) [N], compressive for > 0."""
        R = self.normal_force(column)
        x = relative_velocity(column, alpha1, alpha2, omega1, omega2) / abs(column.v_p)
        return R * self.coefficient(column, x)

    def forces(self, column, alpha1, alpha2, omega1, omega2) -> tuple[Any, Any]:
        """Generalised forces ``(Q1, Q2)`` [N m], those of the Reut load at ``P(v_rel)``."""
        q = column.l1 * self.load(column, alpha1, alpha2, omega1, omega2) * np.sin(alpha1)
        return q, -q

    def in_band(self, column, alpha1, alpha2, omega1, omega2):
        """True where ``|v_rel| < eps |v_p|``, inside the regularisation band ("stick")."""
        require_rig(column, self.law)
        v = relative_velocity(column, alpha1, alpha2, omega1, omega2)
        return np.abs(v) < column.eps * abs(column.v_p)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"load": self.name, "P0": self.P0, "R": self.R, "law": self.law}

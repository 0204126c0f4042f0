"""The Reut load realised by Coulomb friction against a moving cylinder (Sect. 3).

The blade of the column is pressed with a constant normal force ``R`` [N] against a cylinder that
moves along ``e1`` at the speed ``v_p`` [m/s]. The friction force acts at the point w of the blade
on the ``e1`` axis, Eq. (2), along ``-e1``; its magnitude is ``P = R mu(v_rel)``, Eq. (32),
with the sliding speed, Eq. (33),

    v_rel = v_p + l1 sin(alpha1) (alpha2' - alpha1')          [m/s],

compressive (``P > 0``) for ``v_rel > 0``. Given ``P``, the load enters the equations of motion
exactly as the ideal Reut load (Table 1): ``Q1 = l1 P sin(alpha1)``, ``Q2 = -Q1``.

Model assumptions
-----------------
* ``R`` is constant and the contact never leaves the ``e1`` axis; only the ``e1`` component of the
  sliding velocity drives the friction (the paper's Eq. (32)); the transverse velocity of w,
  Eq. (3), is resisted by nothing.
* Coulomb's law ``P = R mu_d sign(v_rel)`` is regularised, as the paper does following Martins et
  al. (1990), so that the equations remain ordinary differential equations (the ``"coulomb"``
  law below is the exception). **The regularised laws have no true stick phase**: inside the
  band ``|v_rel| < eps |v_p|`` the contact creeps, and the friction force grows continuously
  with the sliding speed (a stiff, viscous-like branch). The trajectory's ``slip`` flag is
  ``|v_rel| >= eps |v_p|`` for them (``mode != 0`` for every law).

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
force tied to the sign of ``v_rel``, as in Eq. (32), for either direction of the cylinder. The
C reference ``benchmarks/c/dopri_ref.c`` uses the same law.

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

``"coulomb"``
    exact Coulomb friction, not regularised: true stick (``v_rel = 0`` held by a constraint
    force up to ``mu_s R``) and slip at ``mu_d R``, ``mu_s >= mu_d``; integrated event by
    event (:mod:`reut.stickslip`), ``eps`` unused. The limit of the others as ``eps -> 0``.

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

from . import _physics
from ._checks import real, worded
from .column import MAGNITUDE
from .errors import ParameterError
from .loads import AnyLoad

__all__ = [
    "FRICTION_LAWS",
    "MAX_FORCE",
    "RIG_PARAMETERS",
    "unused_parameters",
    "FrictionReut",
    "sgn_martins",
    "friction_coefficient",
    "relative_velocity",
    "require_rig",
]

#: Friction laws by name, with the integer code the compiled kernel uses.
FRICTION_LAWS: dict[str, int] = {"martins": 0, "tanh": 1, "stribeck": 2, "coulomb": 3}

#: The friction rig's parameters.
RIG_PARAMETERS = ("v_p", "mu_s", "mu_d", "eps")


def unused_parameters(load_name: str, laws=()) -> dict[str, str]:
    """The friction rig's parameters that cannot change a run, each with the reason.

    Parameters
    ----------
    load_name : str
        The load's name (``"friction"``, or an ideal load's: they have no rig).
    laws : iterable of str
        The friction laws of the runs (the friction load): a parameter counts as unused only
        when no law among them takes it.

    Returns
    -------
    dict
        Name -> why it is unused: every rig parameter (and ``mu``) for an ideal load; ``eps``
        when every law is ``"coulomb"`` (no band); ``mu_s`` when every law is ``"martins"``
        or ``"tanh"`` (kinetic friction only).
    """
    if load_name != "friction":
        why = f"a parameter of the friction rig, which the {load_name} load does not use"
        return {name: why for name in (*RIG_PARAMETERS, "mu")}
    laws = set(laws)
    out = {}
    if laws and laws <= {"coulomb"}:
        out["eps"] = ("the band of the regularised friction laws (martins, tanh, stribeck); "
                      "the exact coulomb law has none")
    if laws and laws <= {"martins", "tanh"}:
        out["mu_s"] = (f"the static friction coefficient, which the {' and '.join(sorted(laws))}"
                       " law takes no account of (kinetic friction only: mu_d; mu_s enters the "
                       "stribeck and coulomb laws)")
    return out


def _law_vector(law: str, mu_s: float, mu_d: float, eps: float, v_p: float = 1.0):
    """A parameter vector of :mod:`reut._physics` holding only a friction law."""
    p = np.zeros(_physics.HEADER)
    p[4], p[5], p[6], p[7], p[8] = mu_s, mu_d, v_p, eps, FRICTION_LAWS[law]
    return p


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
    if not e > 0:
        raise ParameterError(f"band half-width e = {e!r} is out of range; allowed: e > 0 [-]")
    out = np.asarray(_physics.friction_mu(_law_vector("martins", 1.0, 1.0, e),
                                          np.asarray(x, dtype=float)), dtype=float)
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
        ``mu(x)``, odd in ``x``, ``P = R mu(x)`` [-]; :func:`reut._physics.friction_mu`.
    """
    _check_law(law)
    out = np.asarray(_physics.friction_mu(_law_vector(law, mu_s, mu_d, eps),
                                          np.asarray(x, dtype=float)), dtype=float)
    return out[()] if out.ndim == 0 else out


def relative_velocity(structure, *state, v_p=None):
    """Sliding speed of the blade on the cylinder along ``e1``, Eq. (33) [m/s].

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    *state : float or ndarray
        Rotations ``alpha_1..alpha_N`` [rad], then angular velocities ``omega_1..omega_N``
        [rad/s] (``alpha1, alpha2, omega1, omega2`` for a column).
    v_p : float, optional
        Speed of the surface the speed is relative to [m/s]: default the column's cylinder
        speed ``v_p`` (0 when unset or for a chain); 0 gives the speed in the fixed frame.

    Returns
    -------
    float or ndarray
        ``v_p + sum_(i<N) l_i sin(alpha_i) (omega_N - omega_i)`` [m/s].
    """
    from .loads import Dead
    from .system import as_chain, pack

    if v_p is None:
        v_p = getattr(structure, "v_p", None)
        v_p = 0.0 if v_p is None else v_p
    from .system import split_state

    p = pack(as_chain(structure), Dead(0.0))
    a, w = split_state(p, state, "required")
    out = np.asarray(_physics.sliding_speed(p, a, w, v_p), dtype=float)
    return out[()] if out.ndim == 0 else out


def require_rig(structure, law: str = "martins", load=None) -> None:
    """Check that the friction rig's parameters are known (on the load, else the column).

    Raises
    ------
    ParameterError
        If ``v_p``, ``mu_d``, ``eps`` (or ``mu_s`` for the ``"stribeck"`` law) is missing.
    """
    needed = (["v_p", "mu_d"] + (["eps"] if law != "coulomb" else [])
              + (["mu_s"] if law == "stribeck" else []))
    missing = [name for name in needed
               if (getattr(load, name, None) if load is not None else None) is None
               and getattr(structure, name, None) is None]
    if missing:  # all of them in one message, not one per attempt
        name = missing[0]
        given = " = ".join(missing)
        raise ParameterError(
            f"parameter{'s' if len(missing) > 1 else ''} {given} = None: the friction load "
            f"needs the rig's parameters {', '.join(needed)}; set "
            + ("it" if len(missing) == 1 else "them") + " (e.g. "
            + worded(f"FrictionReut(..., {name}=...)",
                     " ".join(f"--set {m}=..." for m in missing))
            + ")" + ("" if _is_chain(structure) else " or start from the bigoni2020 preset")
        )


def _is_chain(structure) -> bool:
    """Whether ``structure`` is an N-link chain (which no preset gives a rig)."""
    from .chain import Chain

    return isinstance(structure, Chain)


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
class FrictionReut(AnyLoad):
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
        Friction law: ``"martins"`` (default, the paper's regularisation), ``"tanh"``,
        ``"stribeck"``, or ``"coulomb"`` (exact, with true stick: :mod:`reut.stickslip`); see
        :mod:`reut.friction`.
    v_p : float, optional
        Axial speed of the cylinder [m/s], != 0 (> 0 drives a compressive load).
    mu_s, mu_d : float, optional
        Static and dynamic friction coefficients [-], >= 0, ``mu_s >= mu_d``.
    eps : float, optional
        Width of the regularised sign function, relative to ``v_p`` [-], in (0, 1].

    The rig's parameters ``v_p``, ``mu_s``, ``mu_d``, ``eps`` belong to the load; those left
    out are taken from a :class:`~reut.column.Column` that carries them (its presets do), and
    must be given for a :class:`~reut.chain.Chain`.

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
    v_p: float | None = None
    mu_s: float | None = None
    mu_d: float | None = None
    eps: float | None = None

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
        from .column import _check_value

        for name in RIG_PARAMETERS:
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _check_value(name, getattr(self, name)))
        if self.mu_s is not None and self.mu_d is not None and self.mu_s < self.mu_d:
            raise ParameterError(f"friction load mu_s = {self.mu_s!r} is below mu_d = "
                                 f"{self.mu_d!r}; allowed: mu_s >= mu_d")

    def rig(self, structure) -> dict[str, float]:
        """The rig's ``v_p``, ``mu_s``, ``mu_d``, ``eps``: the load's, else the column's.

        ``mu_s`` defaults to ``mu_d``. Raises :class:`ParameterError` if one is missing.
        """
        require_rig(structure, self.law, self)
        out = {}
        for name in ("v_p", "mu_d", "eps", "mu_s"):
            value = getattr(self, name)
            out[name] = value if value is not None else getattr(structure, name, None)
        if out["mu_s"] is None:
            out["mu_s"] = out["mu_d"]
        if out["mu_s"] < out["mu_d"]:
            raise ParameterError(f"friction load mu_s = {out['mu_s']!r} is below mu_d = "
                                 f"{out['mu_d']!r}; allowed: mu_s >= mu_d")
        return out

    def describe(self, structure) -> dict[str, Any]:
        """JSON-ready description of the load acting on ``structure``: law, ``P0`` and ``R``."""
        r = self.rig(structure)
        R = self._normal_force(r)
        out = {"load": self.name, "law": self.law,
               "P0": self._straight(r),
               "R": R}
        out.update(r)
        if self.law == "coulomb":  # no regularisation band: eps is not a parameter of it
            out.pop("eps")
        return out

    def kernel_fields(self, structure) -> dict[int, float]:
        """The entries of the :mod:`reut._physics` parameter vector this load sets."""
        r = self.rig(structure)
        eps = r["eps"] if r["eps"] is not None else 0.0  # the coulomb law has no band
        return {1: float(self.code), 3: self._normal_force(r), 4: r["mu_s"],
                5: r["mu_d"], 6: r["v_p"], 7: eps, 8: float(FRICTION_LAWS[self.law])}

    # -- conversions that need the rig's parameters ---------------------------------------------
    def coefficient(self, structure, x):
        """Friction coefficient ``mu(x)`` at ``x = v_rel / |v_p|`` for this rig [-]."""
        from ._checks import state_values

        r = self.rig(structure)
        (x,) = state_values([x], ["x [-]"], infinite=True)  # +-inf: the limit mu_d
        return friction_coefficient(x, self.law, r["mu_s"], r["mu_d"], r["eps"])

    def normal_force(self, structure) -> float:
        """The normal force ``R`` [N], computed from ``P0`` when ``P0`` was given.

        Raises
        ------
        ParameterError
            If the rig's parameters are missing, if ``P0 != 0`` while ``mu(sign(v_p)) = 0``, or
            if ``P0`` and ``v_p`` have opposite signs (it would need ``R < 0``).
        """
        return self._normal_force(self.rig(structure))

    def _mu_forward(self, r: dict) -> float:
        """``mu(sign(v_p))`` [-] of the rig ``r`` (:meth:`rig`): the coefficient of the
        straight column at rest, which slides at ``-v_p`` on the cylinder."""
        return float(friction_coefficient(math.copysign(1.0, r["v_p"]), self.law, r["mu_s"],
                                          r["mu_d"], r["eps"]))

    def _normal_force(self, r: dict) -> float:
        """:meth:`normal_force` on the rig ``r`` already resolved (:meth:`rig`)."""
        if self.R is not None:
            return self.R
        mu0 = self._mu_forward(r)
        if self.P0 == 0.0:
            return 0.0
        if mu0 == 0.0:
            raise ParameterError(
                f"friction load P0 = {self.P0!r} N cannot be produced with mu_d = {r['mu_d']!r}; "
                "allowed: mu_d > 0"
            )
        R = self.P0 / mu0
        if R < 0:
            raise ParameterError(
                f"friction load P0 = {self.P0!r} N has the opposite sign of v_p = {r['v_p']!r} "
                "m/s; allowed: P0 > 0 with v_p > 0 (compressive) or P0 < 0 with v_p < 0"
            )
        if not abs(R) <= MAX_FORCE:  # the limit that R given directly has
            raise ParameterError(
                f"friction load P0 = {self.P0!r} N with mu = {mu0!r} needs a normal force R = "
                f"P0 / mu = {R:.3g} N; allowed: |R| <= {MAX_FORCE:g} N (a smaller P0 or a "
                "larger mu_d)")
        return R

    def straight_load(self, structure) -> float:
        """Load in the straight configuration at rest, ``P0 = R mu(sign(v_p))`` [N]."""
        r = self.rig(structure)
        if self.P0 is not None:
            self._normal_force(r)  # validates the sign and the rig
        return self._straight(r)

    def _straight(self, r: dict) -> float:
        """``P0`` [N]: as given, or ``R mu(sign(v_p))`` for a load given by ``R``, on the rig
        ``r``."""
        return self.P0 if self.P0 is not None else self.R * self._mu_forward(r)

    def _state(self, structure, state):
        from .system import pack, split_state

        p = pack(structure, self)
        a, w = split_state(p, state, "required")
        return p, a, w

    def load(self, structure, *state):
        """Friction load ``P = R mu(v_rel / |v_p|)``, Eq. (32) [N], compressive for > 0.

        ``state`` is ``alpha_1..alpha_N, omega_1..omega_N`` [rad, rad/s].
        """
        p, a, w = self._state(structure, state)
        out = np.asarray(_physics.load_value(p, a, w), dtype=float)
        return out[()] if out.ndim == 0 else out

    def forces(self, structure, *state) -> tuple[Any, ...]:
        """Generalised forces ``(Q_1..Q_N)`` [N m], those of the Reut load at ``P(v_rel)``."""
        p, a, w = self._state(structure, state)
        q = np.empty_like(a)
        _physics.generalised_forces(p, _physics.load_value(p, a, w), a, q)
        return tuple(q[i][()] if q[i].ndim == 0 else q[i] for i in range(len(q)))

    def in_band(self, structure, *state):
        """True where ``|v_rel| < eps |v_p|``, inside the regularisation band ("stick").

        Raises
        ------
        ParameterError
            For the ``"coulomb"`` law, which has no band: its stick or slip is not a function
            of the state but of the motion's history (``Trajectory.mode``).
        """
        if self.law == "coulomb":
            raise ParameterError(
                "friction law 'coulomb' has no regularisation band: whether the contact sticks "
                "is not a function of the state; allowed: Trajectory.mode of a simulation, or "
                "a regularised law (martins, tanh, stribeck)")
        p, a, w = self._state(structure, state)
        return np.abs(_physics.sliding_speed(p, a, w, p[6])) < p[7] * abs(p[6])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        out = {"load": self.name, "P0": self.P0, "R": self.R, "law": self.law}
        out.update({k: getattr(self, k) for k in RIG_PARAMETERS
                    if getattr(self, k) is not None})
        return out

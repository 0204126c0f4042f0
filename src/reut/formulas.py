"""The paper's closed-form results, as named functions.

Each function is the printed formula, kept apart from the general solver of :mod:`reut.linear`
against which the tests check it. The closed forms hold for the paper's symmetric case
``l1 = l2 = l``, ``k1 = k2 = k`` (and, where stated, ``rho1 = rho2 = rho``, ``c1 = c2 = c``,
no point masses). Loads are compressive for ``P > 0``.

Equation numbers are those of the published article (the LaTeX label of the source in
brackets, for the reader of ``shared/paper``):

:func:`undamped_flutter_interval`
    Eq. (21): the undamped flutter interval for a general mass matrix [N].
:func:`undamped_flutter_interval_heavy`
    Eq. (22): the same for the heavy bars and blade [k/l].
:func:`undamped_flutter_interval_massless_blade`
    Eq. (23): massless blade, (36 -+ 4 sqrt 7)/10 [k/l].
:func:`hurwitz_flutter_bound`
    Eq. (26)_3 solved for P: the damped flutter load, general mass matrix [N].
:func:`damped_flutter_load_heavy`
    Eq. (28): the same for the heavy bars and blade [N].
:func:`damped_flutter_load_massless_blade`
    Eq. (29): massless blade, 74/45 k/l + 1.2 c^2/(rho l^4) [N].
:func:`dead_bifurcation_loads`
    App. A: the dead load's quasi-static bifurcations, (3 -+ sqrt 5)/2 [k/l].
:func:`contact_bifurcation_loads`
    App. A: the contact load's, (3 -+ sqrt 17)/4 [k/l].
:func:`ziegler_pendulum`
    Ziegler (1952): (7/2 -+ sqrt 2) [k/l] and 41/28 [k/l].
"""

from __future__ import annotations

import math

from ._checks import real
from .column import MAGNITUDE as _MAGNITUDE
from .errors import ParameterError

__all__ = [
    "undamped_flutter_interval",
    "undamped_flutter_interval_heavy",
    "undamped_flutter_interval_massless_blade",
    "hurwitz_flutter_bound",
    "damped_flutter_load_heavy",
    "damped_flutter_load_massless_blade",
    "dead_bifurcation_loads",
    "contact_bifurcation_loads",
    "ziegler_pendulum",
]


def _mass(M11, M12, M22) -> tuple[float, float, float]:
    m = [real(n, v, "kg m^2", r, _MAGNITUDE) for n, v, r in
         (("M11", M11, "positive"), ("M12", M12, "any"), ("M22", M22, "positive"))]  # fmt: skip
    if not m[0] * m[2] - m[1] * m[1] > 0:
        raise ParameterError(
            f"mass matrix [[{M11!r}, {M12!r}], [{M12!r}, {M22!r}]] is not positive definite; "
            "allowed: M11 M22 - M12^2 > 0 [kg^2 m^4]"
        )
    return m[0], m[1], m[2]


def _kl(k, l) -> tuple[float, float]:
    return (real("k", k, "N m/rad", "positive", _MAGNITUDE),
            real("l", l, "m", "positive", _MAGNITUDE))


def undamped_flutter_interval(M11: float, M12: float, M22: float, k: float,
                              l: float) -> tuple[float, float]:
    """Undamped flutter interval of the Reut (and Ziegler) column, Eq. (21).

    Parameters
    ----------
    M11, M12, M22 : float
        Mass-matrix coefficients [kg m^2].
    k : float
        Hinge stiffness ``k1 = k2`` [N m/rad].
    l : float
        Bar length ``l1 = l2`` [m].

    Returns
    -------
    tuple of float
        ``(P_flutter, P_divergence)`` [N]: flutter for ``P_flutter < P < P_divergence``.
    """
    M11, M12, M22 = _mass(M11, M12, M22)
    k, l = _kl(k, l)
    mu1 = M11 + 2 * M22 + 2 * M12
    mu2 = M22 + M12
    root = 2 * math.sqrt(M11 * M22 - M12 * M12)
    return (k / l * (mu1 - root) / mu2, k / l * (mu1 + root) / mu2)


def undamped_flutter_interval_heavy(rho_bar: float, l_bar: float) -> tuple[float, float]:
    """Undamped flutter interval in units of ``k/l``, Eq. (22).

    Parameters
    ----------
    rho_bar : float
        ``rho3 / rho`` [-], blade to bar line density.
    l_bar : float
        ``l3 / l`` [-], blade to bar length.

    Returns
    -------
    tuple of float
        ``(P_flutter, P_divergence) / (k/l)`` [-].
    """
    rho_bar = real("rho_bar", rho_bar, "-", "nonnegative", _MAGNITUDE)
    l_bar = real("l_bar", l_bar, "-", "positive", _MAGNITUDE)
    rl = rho_bar * l_bar
    num = 36 + 2 * rl * (30 + l_bar**2)
    root = 4 * math.sqrt(7 + 3 * rho_bar**2 * l_bar**4 + 4 * rl * (6 + l_bar**2))
    den = 10 + rl * (24 + l_bar**2)
    return ((num - root) / den, (num + root) / den)


def undamped_flutter_interval_massless_blade() -> tuple[float, float]:
    """Undamped flutter interval with a massless blade, Eq. (23): (36 -+ 4 sqrt 7)/10 [k/l]."""
    return ((36 - 4 * math.sqrt(7)) / 10, (36 + 4 * math.sqrt(7)) / 10)


def hurwitz_flutter_bound(
    M11: float, M12: float, M22: float, k: float, l: float, c: float
) -> float:
    """Damped flutter load from the Routh-Hurwitz condition Eq. (26)_3, general mass matrix [N].

    ``P < [ (k/l) (mu1^2 - 4 det M) / (2 mu1) + c^2 / l ] / mu2`` with
    ``mu1 = M11 + 2 M22 + 2 M12`` and ``mu2 = M22 + M12`` (Sect. 2.2, before Eq. (28)).

    Parameters
    ----------
    M11, M12, M22 : float
        Mass-matrix coefficients [kg m^2].
    k : float
        Hinge stiffness ``k1 = k2`` [N m/rad].
    l : float
        Bar length ``l1 = l2`` [m].
    c : float
        Hinge viscosity ``c1 = c2`` [N m s/rad], >= 0. At ``c = 0`` the value is the limit
        ``c -> 0+`` of the damped load (the Ziegler paradox's limit), not the flutter load of
        the undamped column (Eq. (23), :func:`undamped_flutter_interval`), which is higher.

    Returns
    -------
    float
        The flutter load [N].
    """
    M11, M12, M22 = _mass(M11, M12, M22)
    k, l = _kl(k, l)
    c = real("c", c, "N m s/rad", "nonnegative", _MAGNITUDE)
    mu1 = M11 + 2 * M22 + 2 * M12
    mu2 = M22 + M12
    det = M11 * M22 - M12 * M12
    return (k / l * (mu1**2 - 4 * det) / (2 * mu1) + c**2 / l) / mu2


def damped_flutter_load_heavy(k: float, l: float, c: float, rho: float, rho_bar: float,
                              l_bar: float) -> float:
    """Damped flutter load of the heavy column, Eq. (28) [N].

    Parameters
    ----------
    k : float
        Hinge stiffness [N m/rad].
    l : float
        Bar length [m].
    c : float
        Hinge viscosity [N m s/rad], >= 0. At ``c = 0`` the value is the limit ``c -> 0+``
        of the damped load (the Ziegler paradox's limit), not the flutter load of the
        undamped column (Eq. (23), :func:`undamped_flutter_interval`), which is higher.
    rho : float
        Line density of the bars [kg/m].
    rho_bar : float
        ``rho3 / rho`` [-].
    l_bar : float
        ``l3 / l`` [-].

    Returns
    -------
    float
        The flutter load [N] of the damped column (``c > 0``), stable for smaller loads; at
        ``c = 0``, its limit ``c -> 0+``.
    """
    k, l = _kl(k, l)
    c = real("c", c, "N m s/rad", "nonnegative", _MAGNITUDE)
    rho = real("rho", rho, "kg/m", "positive", _MAGNITUDE)
    rho_bar = real("rho_bar", rho_bar, "-", "nonnegative", _MAGNITUDE)
    l_bar = real("l_bar", l_bar, "-", "positive", _MAGNITUDE)
    rl = rho_bar * l_bar
    num = (
        296
        + 4 * rl * (246 + 5 * l_bar**2)
        + rho_bar**2 * l_bar**2 * (900 + 48 * l_bar**2 + l_bar**4)
    )
    den = 18 + rl * (30 + l_bar**2)
    return (k / l * num / den + 12 * c**2 / (rho * l**4)) / (10 + rl * (24 + l_bar**2))


def damped_flutter_load_massless_blade(k: float, l: float, c: float, rho: float) -> float:
    """Damped flutter load with a massless blade, Eq. (29) [N].

    ``74/45 k/l + 12 c^2 / (10 rho l^4)``: its limit for ``c -> 0`` (1.644 k/l) is below the
    undamped 2.542 k/l of Eq. (23), the Ziegler paradox.

    Parameters
    ----------
    k : float
        Hinge stiffness [N m/rad].
    l : float
        Bar length [m].
    c : float
        Hinge viscosity [N m s/rad], >= 0. At ``c = 0`` the value is the limit ``c -> 0+``
        of the damped load (the Ziegler paradox's limit), not the flutter load of the
        undamped column (Eq. (23), :func:`undamped_flutter_interval`), which is higher.
    rho : float
        Line density of the bars [kg/m].

    Returns
    -------
    float
        The flutter load [N].
    """
    k, l = _kl(k, l)
    c = real("c", c, "N m s/rad", "nonnegative", _MAGNITUDE)
    rho = real("rho", rho, "kg/m", "positive", _MAGNITUDE)
    return 74 / 45 * k / l + 12 * c**2 / (10 * rho * l**4)


def dead_bifurcation_loads() -> tuple[float, float]:
    """Quasi-static bifurcations under the dead load, App. A: (3 -+ sqrt 5)/2 [k/l]."""
    return ((3 - math.sqrt(5)) / 2, (3 + math.sqrt(5)) / 2)


def contact_bifurcation_loads() -> tuple[float, float]:
    """Tensile and compressive bifurcations under frictionless contact: (3 -+ sqrt 17)/4 [k/l]."""
    return ((3 - math.sqrt(17)) / 4, (3 + math.sqrt(17)) / 4)


def ziegler_pendulum() -> dict[str, float]:
    """Ziegler's pendulum (masses 2m at the hinge, m at the tip): classical results [k/l].

    Returns
    -------
    dict
        ``flutter = 7/2 - sqrt 2``, ``divergence = 7/2 + sqrt 2`` (undamped) and
        ``damped_limit = 41/28``, the flutter load as ``c1 = c2 -> 0`` (Ziegler 1952; Bolotin
        1963; Kirillov 2013, Nonconservative Stability Problems of Modern Physics, Ch. 1).
    """
    return {
        "flutter": 3.5 - math.sqrt(2),
        "divergence": 3.5 + math.sqrt(2),
        "damped_limit": 41 / 28,
    }

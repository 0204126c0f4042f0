"""Identification of the hinges' stiffness and viscosity from the rig's tests (Appendix B).

The paper identifies ``k1 = k2 = k = 0.531 N m`` from a buckling test and ``c1 = c2 = c = 0.012
N m s`` from free oscillations of the double pendulum with the first bar kept fixed, so that
only the rotation about the second hinge is free (Fig. 13). Two functions do the same
for a user's own measurements:

* :func:`stiffness_from_buckling`: the stiffness ``k`` (taken equal at both hinges) for which
  the column's first compressive quasi-static bifurcation under a dead or contact load equals
  the measured buckling load. ``det(K + P L) = 0`` is homogeneous in ``(k, P)``, so
  ``k = P_measured / P_1(k = 1 N m/rad)``, exactly.
* :func:`fit_free_decay`: a damped oscillation ``theta(t) = A exp(-zeta w_n t) cos(w_d t + phi)
  + theta_inf`` fitted by nonlinear least squares (``scipy.optimize.curve_fit``, started from
  the zero crossings and the logarithmic decrement) to a record of the second bar's rotation.
  With bar 1 fixed the motion is ``J theta'' + c2 theta' + k2 theta = 0`` with ``J = M22`` (bar 2
  and the blade about the middle hinge), so ``k2 = J w_n^2`` and ``c2 = 2 zeta w_n J``.

Assumptions: linear viscous hinges (the model of the paper), small rotations in the decay test,
no friction at the blade during it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import real
from .column import MAGNITUDE
from .errors import ConvergenceError, ParameterError
from .loads import load_class

__all__ = ["FreeDecayFit", "fit_free_decay", "stiffness_from_buckling", "second_bar_inertia"]


def second_bar_inertia(column) -> float:
    """Moment of inertia of bar 2 and the blade about the middle hinge u [kg m^2].

    Parameters
    ----------
    column : Column
        The column's parameters.

    Returns
    -------
    float
        ``M22`` of Eq. (10): ``rho2 l2^3/3 + (rho3 l3 + m_tip) l2^2 + rho3 l3^3/12``.
    """
    return column.mass_coefficients()[2]


def stiffness_from_buckling(column, P_measured: float, load="dead") -> float:
    """Hinge stiffness ``k = k1 = k2`` [N m/rad] matching a measured buckling load.

    Parameters
    ----------
    column : Column
        The column (its ``k1``, ``k2`` are ignored; lengths matter).
    P_measured : float
        Measured buckling load [N], > 0.
    load : str
        ``"dead"`` or ``"contact"``: the load of the buckling test.

    Returns
    -------
    float
        The stiffness [N m/rad].

    Raises
    ------
    ParameterError
        If the load is nonconservative (no quasi-static bifurcation) or ``P_measured <= 0``.
    """
    from .linear import quasistatic_loads

    cls = load_class(load)
    if not cls.conservative:
        raise ParameterError(
            f"load = {cls.name!r} has no quasi-static bifurcation; allowed: 'dead', 'contact'"
        )
    P = real("P_measured", P_measured, "N", "positive", MAGNITUDE)
    unit = column.replace(k1=1.0, k2=1.0)
    first = [q for q in quasistatic_loads(unit, cls, (0.0, 1e6 / unit.l1)) if q > 0]
    if not first:  # pragma: no cover - dead and contact always buckle under compression
        raise ConvergenceError(f"no compressive bifurcation of the {cls.name} load found")
    return real("the identified stiffness k", P / first[0], "N m/rad", "positive", MAGNITUDE)


@dataclass(frozen=True)
class FreeDecayFit:
    """A damped free oscillation fitted to a record, and the hinge it implies.

    Attributes
    ----------
    stiffness : float
        ``k2 = J w_n^2`` [N m/rad].
    viscosity : float
        ``c2 = 2 zeta w_n J`` [N m s/rad].
    inertia : float
        ``J`` used [kg m^2].
    natural_frequency : float
        ``w_n`` [rad/s].
    damping_ratio : float
        ``zeta`` [-].
    amplitude : float
        ``A`` [rad].
    phase : float
        ``phi`` [rad].
    offset : float
        ``theta_inf`` [rad].
    residual_rms : float
        Root-mean-square residual of the fit [rad].
    """

    stiffness: float
    viscosity: float
    inertia: float
    natural_frequency: float
    damping_ratio: float
    amplitude: float
    phase: float
    offset: float
    residual_rms: float

    @property
    def damped_frequency(self) -> float:
        """``w_d = w_n sqrt(1 - zeta^2)`` [rad/s]."""
        return self.natural_frequency * np.sqrt(max(0.0, 1.0 - self.damping_ratio**2))

    @property
    def log_decrement(self) -> float:
        """Logarithmic decrement per period ``2 pi zeta / sqrt(1 - zeta^2)`` [-]."""
        return 2 * np.pi * self.damping_ratio / np.sqrt(1.0 - self.damping_ratio**2)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields [SI]."""
        return {
            "stiffness": self.stiffness,
            "viscosity": self.viscosity,
            "inertia": self.inertia,
            "natural_frequency": self.natural_frequency,
            "damping_ratio": self.damping_ratio,
            "amplitude": self.amplitude,
            "phase": self.phase,
            "offset": self.offset,
            "residual_rms": self.residual_rms,
        }


def _model(t, A, sigma, wd, phi, off):
    return A * np.exp(-sigma * t) * np.cos(wd * t + phi) + off


def fit_free_decay(t, angle, inertia: float) -> FreeDecayFit:
    """Fit a damped free oscillation and return the hinge's stiffness and viscosity.

    Parameters
    ----------
    t : array_like
        Times [s], increasing.
    angle : array_like
        Rotation of the oscillating bar at those times [rad].
    inertia : float
        Moment of inertia about the hinge [kg m^2], e.g. :func:`second_bar_inertia`.

    Returns
    -------
    FreeDecayFit
        The fitted oscillation, ``stiffness`` [N m/rad] and ``viscosity`` [N m s/rad].

    Raises
    ------
    ParameterError
        If the arrays are not finite, of equal length >= 20, with increasing times, or the
        inertia is not positive.
    ConvergenceError
        If the record has fewer than two oscillations or the least-squares fit fails.
    """
    from scipy.optimize import curve_fit

    t = np.asarray(t, dtype=float)
    y = np.asarray(angle, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 20:
        raise ParameterError(
            f"t and angle must be 1-D arrays of equal length >= 20; got {t.shape} and {y.shape}"
        )
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ParameterError("t and angle must be finite numbers [s], [rad]")
    if np.any(np.diff(t) <= 0):
        raise ParameterError("t must be strictly increasing [s]")
    J = real("inertia", inertia, "kg m^2", "positive")
    t0 = t[0]
    tt = t - t0
    off0 = float(np.mean(y[len(y) * 3 // 4 :]))
    z = y - off0
    cross = np.nonzero(np.signbit(z[:-1]) != np.signbit(z[1:]))[0]
    if cross.size < 4:
        raise ConvergenceError(
            "the record has fewer than two oscillations; record longer or with less damping"
        )
    tc = tt[cross] - z[cross] * (tt[cross + 1] - tt[cross]) / (z[cross + 1] - z[cross])
    wd0 = np.pi / np.median(np.diff(tc))
    # logarithmic decrement from successive peaks of |z|
    peaks = [np.max(np.abs(z[cross[i] : cross[i + 1] + 1])) for i in range(cross.size - 1)]
    peaks = np.array(peaks)
    ok = peaks > 0
    if ok.sum() >= 2:
        slope = np.polyfit(tc[:-1][ok], np.log(peaks[ok]), 1)[0]
        sigma0 = max(-slope, 1e-6 * wd0)
    else:
        sigma0 = 0.05 * wd0
    A0 = float(np.max(np.abs(z[: max(cross[1], 2)])))
    phi0 = 0.0 if z[0] >= 0 else np.pi
    try:
        popt, _ = curve_fit(
            _model,
            tt,
            y,
            p0=[A0, sigma0, wd0, phi0, off0],
            maxfev=20000,
            bounds=([-np.inf, 0.0, 0.0, -np.inf, -np.inf], np.inf),
        )
    except (RuntimeError, ValueError) as exc:
        raise ConvergenceError(f"the free-decay fit did not converge: {exc}") from None
    A, sigma, wd, phi, off = (float(v) for v in popt)
    if A < 0:
        A, phi = -A, phi + np.pi
    wd = abs(wd)
    wn = float(np.hypot(wd, sigma))
    zeta = sigma / wn
    resid = y - _model(tt, A, sigma, wd, phi, off)
    if not (np.isfinite(wn) and wn > 0 and 0 <= zeta < 1):
        raise ConvergenceError(
            f"the free-decay fit gave no damped oscillation (zeta = {zeta:.3g}); "
            "check that the record is a free decay"
        )
    return FreeDecayFit(
        stiffness=J * wn**2,
        viscosity=2 * zeta * wn * J,
        inertia=J,
        natural_frequency=wn,
        damping_ratio=zeta,
        amplitude=A * float(np.exp(sigma * t0)),  # referred to t = 0
        phase=float(((phi - wd * t0) + np.pi) % (2 * np.pi) - np.pi),
        offset=off,
        residual_rms=float(np.sqrt(np.mean(resid**2))),
    )

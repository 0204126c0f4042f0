"""Identification of the hinges' stiffness and viscosity from the rig's tests (Appendix B).

The paper identifies ``k1 = k2 = k = 0.531 N m`` from a buckling test and ``c1 = c2 = c = 0.012
N m s`` from free oscillations of the double pendulum with the first bar kept fixed, so that
only the rotation about the second hinge is free (Fig. 13). Two functions do the same
for a user's own measurements:

* :func:`stiffness_from_buckling`: the stiffness ``k`` (taken equal at both hinges) for which
  the column's first compressive quasi-static bifurcation under a dead or contact load equals
  the measured buckling load. ``det(K + P L) = 0`` is homogeneous in ``(k, P)``, so
  ``k = P_measured / P_1(k = 1 N m/rad)``, exactly.
* :func:`fit_free_decay`: a damped oscillation ``theta(t) = A exp(-sigma (t - t0)) cos(w_d (t -
  t0) + phi) + theta_inf`` (``t0`` the record's first time stamp, ``sigma = zeta w_n``) fitted by
  nonlinear least squares (``scipy.optimize.least_squares``, Levenberg-Marquardt, started from
  the zero crossings, the logarithmic decrement and the spectrum's peak) to a record of the
  second bar's rotation. With bar 1 fixed the motion is ``J theta'' + c2 theta' + k2 theta = 0``
  with ``J = M22`` (bar 2 and the blade about the middle hinge), so ``k2 = J w_n^2`` and
  ``c2 = 2 zeta w_n J``.

The fit is accepted only when it is a decaying oscillation that explains the record (the
goodness-of-fit verdict, thresholds below): ``R^2 >= 0.9`` (:data:`MIN_R2`), a decay rate
``sigma > 0`` by more than three standard errors (:data:`DECAY_SIGNIFICANCE`), at least two
oscillations (:data:`MIN_OSCILLATIONS`: four zero crossings of the record beyond a band of 1 %
of its largest deviation, :data:`CROSSING_BAND`, and as many of the fitted oscillation while
its envelope is above two rms residuals, :data:`NOISE_BAND`), at least five samples per
fitted period (:data:`MIN_SAMPLES_PER_PERIOD`). Otherwise
:class:`~reut.errors.ConvergenceError` says "the record is not a free decay: ..." with the
failed criterion and the numbers (``reut identify decay``: exit status 1); a malformed
record is a :class:`~reut.errors.ParameterError` (exit status 2).
Why these thresholds: ``R^2 = 0.9`` rejects noise (``R^2`` near 0), beats (0.55) and shapes
far from a sinusoid (a decaying square wave: 0.81), yet passes a decay recorded over its own
length with noise of a few per cent of its amplitude (a linear, Coulomb-like envelope passes
too: the verdict cannot tell the damping law); two oscillations are the fewest that show a
period and a decrement (the rig's ``zeta = 0.17`` shows four beyond 1 %; a hinge with ``zeta``
above about 0.3 shows fewer and is refused); three standard errors make a decay rate of zero
unlikely.

A saturated sensor (a record clipped at its range) holds its rail value: where the record's
largest or smallest value is held by more than one sample (single-sample spikes beyond it
left aside; in a quantised record, within one count of it), those samples are left out of the
fit (censored: the true angle was at least that far out), and their number is reported
(``clipped_samples``). Fitted to the clipped samples too, the rig's decay clipped at half its
first amplitude gave a viscosity 23 % low (c2 = 0.0092 instead of 0.012 N m s/rad), a lightly
damped one 3.4x low, each with R^2 above 0.96; censored, both are recovered. A free decay
reaches each extreme once, so that an unclipped record loses at most the few samples of one
quantised peak. A rail blurred after the saturation (an amplifier saturating before a noisy
converter, a filter after it) is not held at one value and is not recognised; its fit is
then usually flagged by correlated residuals (``model_note``).

Assumptions: linear viscous hinges (the model of the paper), small rotations in the decay test,
no friction at the blade during it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import _brief, real, worded
from .column import MAGNITUDE
from .errors import ConvergenceError, FitRejectedError, ParameterError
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

    Raises
    ------
    ParameterError
        If ``column`` is not a :class:`~reut.Column`.
    """
    return _column(column).mass_coefficients()[2]


def _column(column):
    """``column``, checked to be a :class:`~reut.Column` (the identification is the rig's)."""
    from .column import Column

    if not isinstance(column, Column):
        raise ParameterError(f"column = {_brief(column)} is not a Column; allowed: a reut.Column, "
                             "e.g. Column.preset('bigoni2020')")
    return column


def stiffness_from_buckling(column, P_measured: float, load="dead", k2=None) -> float:
    """Hinge stiffness ``k = k1 = k2`` [N m/rad] matching a measured buckling load; with
    ``k2`` given (e.g. from :func:`fit_free_decay`), the first hinge's ``k1`` alone.

    Unequal hinges taken as equal give a stiffness between the two, and a buckling test
    alone cannot tell them apart: give ``k2`` where the second hinge is known. Then
    ``det(K + P L) = 0`` at the measured load is affine in ``k1`` (the first hinge's
    stiffness enters ``K`` in one entry), so ``k1`` is its root, exactly; it is accepted only
    where the measured load is the column's first compressive bifurcation for that ``k1``.
    Near the load the second hinge alone would give (the limit as ``k1`` grows, for the dead
    load) ``k1`` is poorly determined: 4.16 N gives 312 N m/rad and 4.1666 N 31 250 N m/rad
    for the rig with k2 = 0.5 N m/rad, so a measurement's error there is no bound on k1's.

    Parameters
    ----------
    column : Column
        The column (its ``k1``, ``k2`` are ignored; lengths matter).
    P_measured : float
        Measured buckling load [N], > 0.
    load : str
        ``"dead"`` or ``"contact"``: the load of the buckling test.
    k2 : float, optional
        The second hinge's stiffness [N m/rad], when known; default: ``k1 = k2``.

    Returns
    -------
    float
        The stiffness ``k`` [N m/rad] (``k1`` where ``k2`` is given).

    Raises
    ------
    ParameterError
        If ``column`` is not a :class:`~reut.Column`, the load is nonconservative (no
        quasi-static bifurcation), ``P_measured <= 0``, ``k2`` is not a positive stiffness,
        or no ``k1`` makes the measured load the first buckling load with that ``k2``.
    """
    from .linear import quasistatic_loads

    try:
        cls = load_class(load)
    except ParameterError:  # its message lists every load, not those allowed here
        cls = None
    if cls is None or not cls.conservative:
        why = ("is not a load" if cls is None else "has no quasi-static bifurcation")
        raise ParameterError(f"load = {load if cls is None else cls.name!r} {why}; allowed: "
                             "'dead', 'contact' (the load of a buckling test)")
    P = real("P_measured", P_measured, "N", "positive", MAGNITUDE)
    if k2 is not None:
        return _first_hinge(_column(column), P, cls,
                            real(worded("k2", "--k2"), k2, "N m/rad", "positive", MAGNITUDE))
    unit = _column(column).replace(k1=1.0, k2=1.0)
    # up to 1e6 k/l1 for k = 1 N m/rad, within the 1e15 N every load is held to (a column of
    # l1 = 1e-14 m asked for 1e20 N and was refused as "load range Pmax")
    top = min(1e6 / unit.l1, MAGNITUDE[1])
    first = [q for q in quasistatic_loads(unit, cls, (0.0, top)) if q > 0]
    if not first:  # dead and contact buckle under compression, if not below 1e15 N
        raise ConvergenceError(f"no compressive bifurcation of the {cls.name} load up to "
                               f"{top:g} N for a unit hinge stiffness: the column is beyond "
                               "what this identification handles")
    k = P / first[0]
    if not MAGNITUDE[0] <= k <= MAGNITUDE[1]:  # the stiffness follows the measured load
        lo, hi = MAGNITUDE[0] * first[0], MAGNITUDE[1] * first[0]
        raise ParameterError(
            f"{worded('P_measured', '--P')} = {P:g} N gives a hinge stiffness k = {k:.4g} "
            f"N m/rad, beyond the magnitudes of a column (1e-15 to 1e15 N m/rad); allowed: "
            f"a measured load from {lo:.3g} to {min(hi, MAGNITUDE[1]):.3g} N for this column "
            f"(the {cls.name} load buckles it at {first[0]:.6g} N per N m/rad of k)")
    return k


def _first_hinge(column, P: float, cls, k2: float) -> float:
    """``k1`` [N m/rad] for which the first compressive bifurcation of ``column`` with the
    second hinge ``k2`` [N m/rad] under the load ``cls`` is at ``P`` [N]
    (:func:`stiffness_from_buckling`).

    With ``K = [[k1 + k2, -k2], [-k2, k2]]`` (Eq. (12)), ``det(K + P L) = k1 (k2 + P L22) +
    k2 P (L11 + L12 + L21 + L22) + P^2 det L``: its root in ``k1``, written so (the ``k2^2``
    terms cancel on paper, not in floating point)."""
    from .linear import load_matrix, quasistatic_loads

    L = load_matrix(column, cls)
    slope = k2 + P * L[1, 1]
    d0 = k2 * P * (L[0, 0] + L[0, 1] + L[1, 0] + L[1, 1]) + P * P * (
        L[0, 0] * L[1, 1] - L[0, 1] * L[1, 0])
    k1 = -d0 / slope if slope != 0.0 else math.nan

    def first(k1: float) -> float | None:  # the column's first compressive bifurcation [N]
        col = column.replace(k1=k1, k2=k2)
        return next((q for q in quasistatic_loads(col, cls, (0.0, MAGNITUDE[1])) if q > 0),
                    None)

    if MAGNITUDE[0] <= k1 <= MAGNITUDE[1]:
        try:
            found = first(k1)
        except ConvergenceError:  # a k1 too far from k2 for the linear analysis: refused
            found = None          # below, with the range the loads span
        if found is not None and math.isclose(found, P, rel_tol=1e-6):
            return k1
    # the first load's range over k1, from a first hinge 1e6 times softer than k2 to one 1e6
    # times stiffer (within the conditioning the linear analysis accepts): the measured load
    # is outside it
    ends, failure = [], None
    for r in (1e-6, 1e6):
        try:
            ends.append(first(min(max(r * k2, MAGNITUDE[0]), MAGNITUDE[1])))
        except ConvergenceError as exc:  # beyond double precision at that end
            failure = failure or exc
    known = sorted(q for q in ends if q is not None)
    if not known and failure is not None:
        raise failure
    if len(known) == 2:
        where = f"between about {known[0]:.6g} and {known[1]:.6g} N for k1 from 1e-6 to 1e6 k2"
        allowed = "a measured load in that range"
    elif known:
        where = (f"about {known[0]:.6g} N at one end of k1 from 1e-6 to 1e6 k2, and no "
                 "compressive bifurcation at the other")
        allowed = "a measured load the column reaches with that k2"
    else:
        where = "none for k1 from 1e-6 to 1e6 k2"
        allowed = "a k2 of this column's scale"
    raise ParameterError(
        f"{worded('P_measured', '--P')} = {P:g} N with {worded('k2', '--k2')} = {k2:g} "
        f"N m/rad: no first-hinge stiffness k1 makes it the column's first buckling load "
        f"under the {cls.name} load (the first buckling load with that k2 is {where}); "
        f"allowed: {allowed}, or another k2")


#: Fewest samples a record may have.
MIN_SAMPLES = 20
#: Fewest oscillations (half the number of zero crossings) a record must show, both beyond
#: the crossing band and while the fitted envelope is above the noise.
MIN_OSCILLATIONS = 2.0
#: Smallest coefficient of determination ``R^2`` of an accepted fit.
MIN_R2 = 0.9
#: An accepted decay rate exceeds this many of its standard errors.
DECAY_SIGNIFICANCE = 3.0
#: Hysteresis band of the zero-crossing count, as a fraction of the largest deviation of the
#: record from its final value: rounding, quantisation and noise inside it are no crossing.
CROSSING_BAND = 0.01
#: The fitted envelope counts oscillations while it exceeds this many rms residuals.
NOISE_BAND = 2.0
#: Fewest samples per fitted damped period (the Nyquist limit is 2; an aliased record's slower
#: fitted oscillation has few).
MIN_SAMPLES_PER_PERIOD = 5.0
#: Below this Durbin-Watson statistic of the residuals (white noise gives 2, the rig's record
#: quantised to 1 mrad 1.1) the fit says that the record is not one linearly damped mode
#: (``model_note``): a second mode at 10 % of the amplitude gave 0.007 (c2 21 % low), a step
#: of the zero 0.005, dry friction 0.018, five start-up samples at zero 0.24 (c2 14 % low),
#: each accepted with R^2 above 0.9 and errors of 1/5 to 1/50 of the true error.
WHITE_DW = 1.0
#: Residuals below this rms (relative to the largest deviation) are rounding: no note, no
#: inflation (an exact synthetic record).
RESOLVED_RMS = 1e-9

MODEL = "theta(t) = A exp(-sigma (t - t0)) cos(w_d (t - t0) + phi) + theta_inf"


@dataclass(frozen=True)
class FreeDecayFit:
    """A damped free oscillation fitted to a record, the hinge it implies, and the verdict.

    The fitted model is ``theta(t) = A exp(-sigma (t - t0)) cos(w_d (t - t0) + phi) +
    theta_inf`` with ``t0`` the record's first time stamp, ``sigma = zeta w_n`` and
    ``w_d = w_n sqrt(1 - zeta^2)``.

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
        ``zeta`` [-] (negative for a growing oscillation, which is never accepted).
    amplitude : float
        ``A`` [rad], at the record's first sample time ``t0``.
    phase : float
        ``phi`` [rad] in (-pi, pi], at ``t0``.
    offset : float
        ``theta_inf`` [rad].
    residual_rms : float
        Root-mean-square residual of the fit [rad].
    time_origin : float
        ``t0``, the record's first time stamp [s].
    r_squared : float
        Coefficient of determination ``1 - SS_res / SS_tot`` [-].
    relative_rms : float
        ``residual_rms / amplitude`` [-].
    oscillations : float
        Oscillations of the fitted model while its envelope exceeds ``NOISE_BAND`` rms
        residuals, within the record (half its zero crossings) [-].
    stiffness_std : float
        Standard error of ``stiffness`` from the fit's covariance [N m/rad] (inf if the
        record does not determine it).
    viscosity_std : float
        Standard error of ``viscosity`` [N m s/rad].
    decay_rate_std : float
        Standard error of the decay rate ``sigma`` [1/s].
    durbin_watson : float
        Durbin-Watson statistic of the residuals [-]: 2 for white noise, near 0 where the
        record holds what the model does not. The standard errors are those of residuals
        with its lag-one correlation ``rho = 1 - d/2`` (AR(1): variances times ``(1 + rho) /
        (1 - rho)``), so that they do not claim the precision of white noise.
    model_note : str
        Why the record may not be one linearly damped mode (``d`` below :data:`WHITE_DW`),
        or ``""``; the fit is not refused for it (filtered noise is correlated too).
    samples : int
        Samples in the record.
    clipped_samples : int
        Samples left out of the fit as a saturated sensor's (the record's largest or smallest
        value, where more than one sample holds it) [-].
    accepted : bool
        Whether the fit passed the goodness-of-fit verdict of :func:`fit_free_decay`.
    verdict : str
        ``"accepted"``, or why the record is not a free decay.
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
    time_origin: float
    r_squared: float
    relative_rms: float
    oscillations: float
    stiffness_std: float
    viscosity_std: float
    decay_rate_std: float
    durbin_watson: float
    model_note: str
    samples: int
    clipped_samples: int
    accepted: bool
    verdict: str

    @property
    def decay_rate(self) -> float:
        """``sigma = zeta w_n`` [1/s]."""
        return self.damping_ratio * self.natural_frequency

    @property
    def damped_frequency(self) -> float:
        """``w_d = w_n sqrt(1 - zeta^2)`` [rad/s]."""
        return self.natural_frequency * float(np.sqrt(max(0.0, 1.0 - self.damping_ratio**2)))

    @property
    def log_decrement(self) -> float:
        """Logarithmic decrement per period ``2 pi zeta / sqrt(1 - zeta^2)`` [-]."""
        return 2 * np.pi * self.damping_ratio / float(np.sqrt(1.0 - self.damping_ratio**2))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields [SI], the derived ``decay_rate``, ``damped_frequency`` and
        ``log_decrement`` included."""
        doc: dict[str, Any] = {
            f.name: getattr(self, f.name) for f in dataclasses.fields(self)
        }
        doc["decay_rate"] = self.decay_rate
        doc["damped_frequency"] = self.damped_frequency
        doc["log_decrement"] = self.log_decrement
        return doc


#: Units of the fields of :meth:`FreeDecayFit.to_dict`.
UNITS = {
    "stiffness": "N m/rad", "viscosity": "N m s/rad", "inertia": "kg m^2",
    "natural_frequency": "rad/s", "damping_ratio": "-", "amplitude": "rad", "phase": "rad",
    "offset": "rad", "residual_rms": "rad", "time_origin": "s", "r_squared": "-",
    "relative_rms": "-", "oscillations": "-", "stiffness_std": "N m/rad",
    "viscosity_std": "N m s/rad", "decay_rate_std": "1/s", "durbin_watson": "-",
    "model_note": "-", "samples": "-",
    "clipped_samples": "-", "accepted": "-", "verdict": "-", "decay_rate": "1/s",
    "damped_frequency": "rad/s", "log_decrement": "-",
}  # fmt: skip


def _record(t, angle) -> tuple[np.ndarray, np.ndarray]:
    """The record as two float arrays, or a ParameterError saying what is wrong."""
    arrays = []
    for name, unit, value in (("t", "s", t), ("angle", "rad", angle)):
        if np.ma.isMaskedArray(value) and np.ma.is_masked(value):  # asarray drops the mask
            raise ParameterError(f"{name} is a masked array with masked samples, which would "
                                 "be fitted as numbers; allowed: the record without them (e.g. "
                                 f"{name}[~mask] for both arrays) [{unit}]")
        try:
            a = np.asarray(value)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{name} is not an array of numbers [{unit}]: {exc}") from None
        if a.dtype.kind not in "iuf":
            raise ParameterError(
                f"{name} must be an array of real numbers [{unit}]; got dtype {a.dtype}"
            )
        arrays.append(a.astype(float))
    t, y = arrays
    if t.ndim != 1 or t.shape != y.shape or t.size < MIN_SAMPLES:
        raise ParameterError(
            f"t and angle must be 1-D arrays of equal length >= {MIN_SAMPLES}; got {t.shape} "
            f"and {y.shape}"
        )
    for name, unit, a in (("t", "s", t), ("angle", "rad", y)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            i = int(bad[0])
            raise ParameterError(
                f"{name}[{i}] = {float(a[i])!r} is not finite; allowed: finite numbers [{unit}]"
            )
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise ParameterError(
            f"t must be strictly increasing [s]; t[{i}] = {float(t[i])!r} <= t[{i - 1}] = "
            f"{float(t[i - 1])!r}"
        )
    with np.errstate(over="ignore"):
        span = float(t[-1] - t[0])
    real("the record's duration t[-1] - t[0]", span, "s", "positive", MAGNITUDE)
    # and not below 1e-15 rad: a record of subnormal angles (1e-320) was "accepted" with an
    # amplitude of 1e-321 and a residual of both 0 and 0.0014 of it
    real("the largest |angle|", float(np.max(np.abs(y))), "rad", "nonnegative",
         (MAGNITUDE[0], MAGNITUDE[1]))  # fmt: skip
    return t, y


def _crossings(tau: np.ndarray, u: np.ndarray, band: float):
    """Zero crossings of ``u`` with hysteresis: ``u`` must pass from beyond ``+band`` to
    beyond ``-band`` (or back). Samples inside the band (signed zeros, exact zeros, flat
    stretches, rounding) never make a crossing on their own; each crossing is placed by linear
    interpolation between the last sample strictly on the old side and the first strictly on
    the new one, so no division by zero. Returns the crossing times, and the largest ``|u|``
    and the time of each half cycle between two crossings."""
    n = u.size
    side = np.where(u > band, 1, np.where(u < -band, -1, 0))
    out = np.flatnonzero(side)
    if out.size < 2:
        return np.empty(0), np.empty(0), np.empty(0)
    s = side[out]
    k = np.flatnonzero(s[1:] != s[:-1])
    if k.size == 0:
        return np.empty(0), np.empty(0), np.empty(0)
    j = out[k + 1]  # first sample beyond the band on the new side
    falling = s[k + 1] < 0
    idx = np.arange(n)
    last_pos = np.maximum.accumulate(np.where(u > 0, idx, -1))
    last_neg = np.maximum.accumulate(np.where(u < 0, idx, -1))
    next_pos = np.minimum.accumulate(np.where(u > 0, idx, n)[::-1])[::-1]
    next_neg = np.minimum.accumulate(np.where(u < 0, idx, n)[::-1])[::-1]
    i = np.where(falling, last_pos[j - 1], last_neg[j - 1])
    m = np.where(falling, next_neg[i + 1], next_pos[i + 1])
    tc = tau[i] + u[i] * (tau[m] - tau[i]) / (u[i] - u[m])
    if j.size < 2:
        return tc, np.empty(0), np.empty(0)
    peaks = np.maximum.reduceat(np.abs(u), j)[:-1]
    return tc, peaks, 0.5 * (tc[1:] + tc[:-1])


def _unclipped(y: np.ndarray) -> np.ndarray:
    """The samples to fit: all but those of a saturated sensor's rail.

    A rail is the record's largest (or smallest) value where more than one sample holds it
    (a free decay reaches each extreme once), single-sample spikes beyond it left aside (a
    spike above the rail hid it: c2 25 % low); in a quantised
    record the samples within one quantum of it too (the smallest step between its values,
    where it is below 1 % of their range: a rail that flickered by one count hid it, c2 20 %
    low)."""
    keep = np.ones(y.size, bool)
    if y.size < 3:
        return keep
    # spikes, left aside in finding the rail: a sample far from the mean of its neighbours
    # (a hundred times the median such distance; the rail's own corners are kinks too)
    bend = np.abs(y[1:-1] - 0.5 * (y[:-2] + y[2:]))
    scale = float(np.median(bend))
    spike = np.zeros(y.size, bool)
    if scale > 0:
        spike[1:-1] = bend > 100.0 * scale
    values = np.unique(y)
    span = float(values[-1] - values[0])
    steps = np.diff(values)
    steps = steps[steps > 1e-9 * span]  # not the rounding of a count times its quantum
    step = float(np.min(steps)) if steps.size else 0.0
    quantum = step * (1.0 + 1e-6) if step <= 0.01 * span else 0.0
    rest = y[~spike]
    for rail, side in ((rest.max(), 1.0), (rest.min(), -1.0)):
        if np.count_nonzero(rest == rail) > 1:
            keep &= ~(side * (rail - y) <= quantum)  # a spike beyond it with it
    return keep


def _basis(x, tau):
    p, q, s, w, o = x
    e = np.exp(np.clip(-s * tau, -745.0, 700.0))
    c, sn = np.cos(w * tau), np.sin(w * tau)
    return e, c, sn


def _residual(x, tau, u):
    p, q, s, w, o = x
    e, c, sn = _basis(x, tau)
    return e * (p * c + q * sn) + o - u


def _jacobian(x, tau, u):
    p, q, s, w, o = x
    e, c, sn = _basis(x, tau)
    jac = np.empty((tau.size, 5))
    jac[:, 0] = e * c
    jac[:, 1] = e * sn
    jac[:, 2] = -tau * e * (p * c + q * sn)
    jac[:, 3] = tau * e * (q * c - p * sn)
    jac[:, 4] = 1.0
    return jac


def _start(tau, u, s, w):
    """Amplitudes and offset for given decay ``s`` and frequency ``w`` by linear least
    squares: a complete starting point ``(p, q, s, w, o)``."""
    e = np.exp(np.clip(-s * tau, -745.0, 700.0))
    basis = np.column_stack([e * np.cos(w * tau), e * np.sin(w * tau), np.ones_like(tau)])
    (p, q, o), *_ = np.linalg.lstsq(basis, u, rcond=None)
    return np.array([p, q, s, w, o])


def _lm(x0, tau, u):
    """Levenberg-Marquardt from ``x0``: the solution, or None when it fails or is not finite."""
    from scipy.optimize import least_squares

    if not np.all(np.isfinite(x0)):
        return None
    try:
        sol = least_squares(_residual, x0, jac=_jacobian, method="lm", args=(tau, u),
                            xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)  # fmt: skip
    except (ValueError, RuntimeError, np.linalg.LinAlgError, FloatingPointError):
        return None
    if np.all(np.isfinite(sol.x)) and np.isfinite(sol.cost):
        return sol
    return None


def _fft_frequency(tau, u) -> float:
    """The angular frequency [1/unit of tau] of the largest peak of the spectrum of ``u``,
    resampled on a uniform grid."""
    m = int(min(max(tau.size, 64), 1 << 16))
    grid = np.linspace(0.0, 1.0, m)
    ug = np.interp(grid, tau, u)
    ug -= ug.mean()
    nfft = 1 << int(np.ceil(np.log2(4 * m)))
    spec = np.abs(np.fft.rfft(ug, nfft))
    spec[0] = 0.0
    return 2 * np.pi * int(np.argmax(spec)) * (m - 1) / nfft


def _words(x: float) -> str:
    """A small whole count in words (``2`` -> ``"two"``), else as a number."""
    names = {1.0: "one", 2.0: "two", 3.0: "three", 4.0: "four", 5.0: "five"}
    return names.get(float(x), f"{x:g}")


def _outside(value: float) -> str:
    """``value`` [SI] in 4 digits, or in full where 4 digits would round it into the magnitudes
    it is refused for (``9.9999e-16`` is not "1e-15")."""
    short = f"{value:.4g}"
    inside = MAGNITUDE[0] <= abs(float(short)) <= MAGNITUDE[1] if math.isfinite(value) else False
    return repr(float(value)) if inside else short


def _not_free_decay(why: str) -> FitRejectedError:
    return FitRejectedError(f"the record is not a free decay: {why}")


def fit_free_decay(
    t,
    angle,
    inertia: float,
    *,
    min_r2: float = MIN_R2,
    min_oscillations: float = MIN_OSCILLATIONS,
    check: bool = True,
) -> FreeDecayFit:
    """Fit a damped free oscillation and return the hinge's stiffness and viscosity.

    The record is shifted to start at ``t = 0`` and scaled to unit duration and unit largest
    deviation before the fit (nonlinear least squares, Levenberg-Marquardt with the exact
    Jacobian, started from the zero crossings and from the spectrum's peak, the best kept),
    so absolute time stamps and any units of the angle give the same hinge. Samples at the
    record's largest or smallest value, where more than one sample holds it (a saturated
    sensor), are left out of the fit (``clipped_samples``). Zero crossings are
    counted with a hysteresis band of :data:`CROSSING_BAND` of the largest deviation from the
    final value: signed zeros (``-0.000000``), samples exactly at zero and flat stretches make
    no crossing.

    The fit is accepted (the verdict) when it is a decaying oscillation that explains the
    record:

    * ``R^2 >= min_r2`` (default :data:`MIN_R2` = 0.9);
    * decay rate ``sigma > 0`` and larger than :data:`DECAY_SIGNIFICANCE` (3) standard errors;
    * at least ``min_oscillations`` (default :data:`MIN_OSCILLATIONS` = 2) oscillations, both
      as zero crossings of the record beyond the band (checked before the fit) and of the
      fitted oscillation while its envelope exceeds :data:`NOISE_BAND` (2) rms residuals;
    * at least :data:`MIN_SAMPLES_PER_PERIOD` (5) samples per fitted damped period, at the
      median sampling interval (an aliased record, sampled below twice its frequency, fits a
      slower oscillation with R^2 = 1: at 4 Hz the rig's 2.36 Hz decay gave k2 51 % low,
      with 2.4 samples per fitted period; an alias with more samples per period cannot be
      told from the record);
    * with ``check``, the identified ``k2`` and ``c2`` within the magnitudes of the column's
      parameters, 1e-15 to 1e15 (SI).

    Parameters
    ----------
    t : array_like
        Times [s], strictly increasing, finite; any origin (e.g. absolute time stamps).
    angle : array_like
        Rotation of the oscillating bar at those times [rad], finite, the largest of
        magnitude 1e-15 to 1e15.
    inertia : float
        Moment of inertia about the hinge [kg m^2], e.g. :func:`second_bar_inertia`; > 0,
        magnitude 1e-15 to 1e15.
    min_r2 : float
        Smallest coefficient of determination accepted, in (0, 1].
    min_oscillations : float
        Fewest oscillations accepted, 1 to 1e6.
    check : bool
        If True (default), a fit failing the verdict raises; if False it is returned with
        ``accepted = False`` and the reason in ``verdict``.

    Returns
    -------
    FreeDecayFit
        The fitted oscillation, ``stiffness`` [N m/rad] and ``viscosity`` [N m s/rad], the
        goodness of fit and the verdict.

    Raises
    ------
    ParameterError
        If the arrays are not real, finite, of equal length >= 20, with strictly increasing
        times and a duration of magnitude 1e-15 to 1e15 s, or the inertia or a threshold is out
        of range, or (with ``check``) the identified hinge is outside the parameters'
        magnitudes.
    FitRejectedError
        If the record is not a free decay (a message starting "the record is not a free
        decay:", with the failed criterion and its numbers): fewer oscillations than required,
        a poor fit, no decay or growth. A :class:`~reut.errors.ConvergenceError`, as is the
        one raised if the least-squares fit fails.
    """
    tr, y = _record(t, angle)
    J = real("inertia", inertia, "kg m^2", "positive", MAGNITUDE)
    min_r2 = real("min_r2", min_r2, "-", "unit_interval")
    min_osc = real("min_oscillations", min_oscillations, "-", "positive", (1.0, 1e6))
    if not isinstance(check, (bool, np.bool_)):
        raise ParameterError(f"check = {check!r} is not a bool; allowed: True or False")
    n = tr.size
    t0 = float(tr[0])
    T = float(tr[-1] - tr[0])
    with np.errstate(all="ignore"):
        tau = (tr - t0) / T
        off0 = float(np.mean(y[n * 3 // 4 :]))
        z = y - off0
        Y = float(np.max(np.abs(z)))
        if not Y > 0:
            raise _not_free_decay("the angle is constant")
        u = z / Y
        tc, peaks, tp = _crossings(tau, u, CROSSING_BAND)
        keep = _unclipped(y)
        tau_all, u_all = tau, u
        tau, u = tau[keep], u[keep]
        n_fit = tau.size
        if tc.size < max(2 * min_osc, 3):  # three: a period and a decrement to start from
            raise _not_free_decay(
                f"fewer than {_words(min_osc)} oscillations about its final value ({tc.size} zero "
                f"crossing{'' if tc.size == 1 else 's'} beyond +-{CROSSING_BAND:g} of the largest "
                f"deviation, at least {max(int(np.ceil(2 * min_osc)), 3)} needed); record longer "
                "or with less damping"
            )
        # starting points: frequency from the crossings and from the spectrum, decay rate
        # from the half-cycle peaks (both finite: crossings are distinct, peaks > band > 0)
        w_cross = np.pi / float(np.median(np.diff(tc)))
        if peaks.size >= 2:
            lp = np.log(peaks)
            dx = tp - tp.mean()
            s_peaks = -float(np.dot(dx, lp - lp.mean()) / np.dot(dx, dx))
        else:
            s_peaks = 0.05 * w_cross
        ws = [w_cross]
        w_fft = _fft_frequency(tau_all, u_all)
        if w_fft > 0 and abs(w_fft - w_cross) > 0.05 * w_cross:
            ws.append(w_fft)
        # every start on at most ~20 000 samples (still >= 20 per period), the best one
        # polished on the whole record
        per_period = 2 * np.pi / (w_cross * float(np.median(np.diff(tau_all))))
        stride = int(max(1, min(n_fit // 20000, per_period // 20)))
        sub = slice(None, None, stride)
        best = None
        for w0 in ws:
            for s0 in dict.fromkeys((s_peaks, 0.0)):
                sol = _lm(_start(tau[sub], u[sub], s0, w0), tau[sub], u[sub])
                if sol is not None and (best is None or sol.cost < best.cost):
                    best = sol
        if best is not None and stride > 1:
            best = _lm(best.x, tau, u)
        if best is None:
            raise ConvergenceError("the free-decay fit did not converge from any starting point")
        p, q, s, w, o = (float(v) for v in best.x)
        if w < 0:
            w, q = -w, -q
        if not w > 0:
            raise _not_free_decay("the fit found no oscillation (damped frequency 0)")
        a = float(np.hypot(p, q))
        phi = float(np.arctan2(-q, p))
        res = _residual(best.x, tau, u)
        ss_res = float(np.dot(res, res))
        du = u - u.mean()
        ss_tot = float(np.dot(du, du))
        r2 = 1.0 - ss_res / ss_tot
        rms_u = float(np.sqrt(ss_res / n_fit))
        # standard errors from the Jacobian (rank-deficient directions: infinite)
        jac = _jacobian(best.x, tau, u)
        try:
            _, sv, vt = np.linalg.svd(jac, full_matrices=False)
        except np.linalg.LinAlgError:  # pragma: no cover - finite Jacobian
            sv, vt = np.zeros(5), np.eye(5)
        keep = sv > sv[0] * 1e-12 if sv[0] > 0 else np.zeros(5, bool)
        inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0) ** 2, np.inf)
        var = ss_res / max(n_fit - 5, 1)
        # residuals that are not white (a second mode, a drift or step of the zero, dry
        # friction, a start-up glitch, or filtered noise) make the white-noise errors far too
        # small: Durbin-Watson d, and the errors inflated as for AR(1) residuals of lag-one
        # correlation rho = 1 - d/2, by (1 + rho) / (1 - rho) in variance
        dw = float(np.dot(np.diff(res), np.diff(res)) / ss_res) if ss_res > 0 else 2.0
        rho = min(max(1.0 - 0.5 * dw, 0.0), 0.999) if rms_u > RESOLVED_RMS else 0.0
        inflation = (1.0 + rho) / (1.0 - rho)
        var *= inflation
        if keep.all():
            cov = (vt.T * inv) @ vt * var
        else:
            cov = np.full((5, 5), np.inf)
        # oscillations of the fitted model while its envelope is above the noise
        floor = NOISE_BAND * rms_u
        if a <= floor:
            tau_end = 0.0
        elif s > 0:
            tau_end = min(1.0, float(np.log(a / floor)) / s) if floor > 0 else 1.0
        else:
            tau_end = 1.0
        k_lo = np.ceil((phi - np.pi / 2) / np.pi)
        k_hi = np.floor((w * tau_end + phi - np.pi / 2) / np.pi)
        oscillations = max(0.0, float(k_hi - k_lo + 1)) / 2
        per_fit = 2.0 * np.pi / (w * float(np.median(np.diff(tau_all))))  # samples/period
        # physical units
        sigma = s / T
        wd = w / T
        wn = float(np.hypot(wd, sigma))
        zeta = sigma / wn
        sigma_std = float(np.sqrt(cov[2, 2])) / T
        var_k = (2 * J) ** 2 * (sigma**2 * cov[2, 2] + wd**2 * cov[3, 3]
                                + 2 * sigma * wd * cov[2, 3]) / T**2  # fmt: skip
        fit = dict(
            stiffness=J * wn**2,
            viscosity=2 * J * sigma,
            inertia=J,
            natural_frequency=wn,
            damping_ratio=float(zeta),
            amplitude=a * Y,
            phase=phi,
            offset=off0 + o * Y,
            residual_rms=rms_u * Y,
            time_origin=t0,
            r_squared=r2,
            relative_rms=rms_u / a if a > 0 else np.inf,
            oscillations=oscillations,
            stiffness_std=float(np.sqrt(var_k)) if np.isfinite(var_k) else np.inf,
            viscosity_std=2 * J * sigma_std,
            decay_rate_std=sigma_std,
        )
    fit = {k: float(v) for k, v in fit.items()}
    fit["durbin_watson"] = dw
    fit["model_note"] = "" if dw >= WHITE_DW or not rms_u > RESOLVED_RMS else (
        f"the residuals are correlated (Durbin-Watson d = {dw:.2g}; white noise gives 2): the "
        "record holds what one linearly damped mode does not (a second mode, a drift or step "
        "of the zero, dry friction, a glitch at the start, or filtered noise), and its "
        f"standard errors are inflated x{math.sqrt(inflation):.3g} for it; look at the "
        "residuals before trusting k2 and c2")
    for key in ("stiffness", "viscosity", "natural_frequency", "damping_ratio", "amplitude",
                "phase", "offset", "residual_rms", "r_squared"):  # fmt: skip
        if not np.isfinite(fit[key]):
            raise ConvergenceError(
                f"the free-decay fit gave a non-finite {key.replace('_', ' ')} ({fit[key]})"
            )
    summary = (
        f"fit: R^2 = {r2:.4g}, decay rate sigma = {sigma:.4g} +- {sigma_std:.2g} [1/s], "
        f"{oscillations:g} oscillation{'' if oscillations == 1 else 's'} above the noise"
    )
    if r2 < min_r2:
        shown = f"{r2:.4g}" if float(f"{r2:.4g}") < min_r2 else repr(r2)  # not "1 < 1"
        verdict = (f"a damped oscillation explains only R^2 = {shown} of its variance (at "
                   f"least {min_r2:g} required; rms residual {fit['relative_rms']:.3g} of "
                   "the amplitude); a record cut to the decay, without a long quiet tail, "
                   f"or a lower {worded('min_r2', '--min-r2')} may pass")  # fmt: skip
    elif not sigma > 0:
        grows = sigma < -DECAY_SIGNIFICANCE * sigma_std  # else zero within its error
        verdict = (f"the oscillation {'grows' if grows else 'does not decay'} (decay rate "
                   f"sigma = {sigma:.4g} +- {sigma_std:.2g} [1/s], must be > 0)")  # fmt: skip
    elif not sigma > DECAY_SIGNIFICANCE * sigma_std:
        verdict = (f"its decay is not resolved (decay rate sigma = {sigma:.4g} +- "
                   f"{sigma_std:.2g} [1/s], must exceed {DECAY_SIGNIFICANCE:g} standard "
                   "errors); record longer")  # fmt: skip
    elif oscillations < min_osc:
        verdict = (f"fewer than {_words(min_osc)} oscillations above the noise in the fitted decay "
                   f"({oscillations:g}); record longer or with less damping or noise")
    elif not per_fit >= MIN_SAMPLES_PER_PERIOD:
        verdict = (f"the fitted damped frequency {wd:.4g} rad/s is sampled {per_fit:.3g} times "
                   f"a period (at least {MIN_SAMPLES_PER_PERIOD:g} required): an aliased "
                   "record, sampled below twice its frequency, fits a slower oscillation; "
                   "sample faster")
    else:
        verdict = "accepted"
    accepted = verdict == "accepted"
    if check and not accepted:
        note = f"; {fit['model_note']}" if fit["model_note"] else ""
        raise _not_free_decay(f"{verdict}; {summary}{note}")
    if check:  # k2 = J wn^2 and c2 = 2 J sigma: name the inertia that put them out of range
        per_k, per_c = wn * wn, 2.0 * sigma  # [1/s^2], [1/s]
        for name, value, unit, per, what in (
                ("stiffness k2", fit["stiffness"], "N m/rad", per_k, "wn^2"),
                ("viscosity c2", fit["viscosity"], "N m s/rad", per_c, "2 sigma")):
            if not (math.isfinite(value) and MAGNITUDE[0] <= value <= MAGNITUDE[1]):
                raise ParameterError(
                    f"inertia = {J:g} kg m^2 gives the identified {name} = "
                    f"{_outside(value)} {unit} "
                    f"(from the record's {what} = {per:.4g}), outside the magnitudes "
                    f"{MAGNITUDE[0]:g} to {MAGNITUDE[1]:g}; allowed: an inertia from "
                    f"{MAGNITUDE[0] / min(per_k, per_c):.3g} to "
                    f"{MAGNITUDE[1] / max(per_k, per_c):.3g} kg m^2 for this record "
                    "(both k2 and c2 in range)")
    return FreeDecayFit(**fit, samples=int(n), clipped_samples=int(n - n_fit),
                        accepted=accepted, verdict=verdict)

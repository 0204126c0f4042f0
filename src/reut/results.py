"""Result of a simulation (:class:`Trajectory`) and the classification of its outcome.

Outcome classification (:func:`classify_outcome`, a pure function of the sampled motion and of
why the integration stopped; it knows nothing of the load):

``off_blade``
    the run was stopped by the event ``|c| = l3/2`` (the load's contact point left the blade);
    ``off_blade_time`` is the event time.
``diverged``
    the run was stopped by the event ``max(|alpha1|, |alpha2|) = alpha_max`` (default pi: the
    bars would fold back through the clamp). Only this event establishes unbounded growth, for
    every load, the ideal ones included: a motion still growing below ``alpha_max`` may yet
    saturate (the nonlinear terms, the friction band, the blade's end), and is ``transient``.
``transient``
    not classifiable from this run: the amplitude over the steady part exceeds the largest of
    every earlier window by more than ``tolerance``, or it grows at a steady rate (below;
    still growing at ``t_end``), or it fell
    below the smallest but a cycle of the motion (the mean spacing of the upward
    mean-crossings of ``alpha1`` over the run, when there are two or more) lasts longer than a
    window, so that the windows' ranges are parts of a cycle, or the motion
    is neither at rest, nor decaying, nor oscillating (fewer than two upward mean-crossings of
    ``alpha1`` in the examined part: a drift, or a period longer than the run). Run longer:
    the run then ends ``diverged`` or ``off_blade`` at an event, or settles.
``integration_failed``
    the integrator gave up (step size collapse, non-finite right-hand side, too many steps);
    the message says which, and the arrays stop at the last good state.
``decay``
    back to rest: the amplitude over the steady part is at most ``rest_amplitude``, or it is
    below the smallest of every earlier window by more than ``tolerance``, or it falls at a
    steady rate (below). The rest state may
    be a buckled equilibrium (dead or contact load above the bifurcation load);
    ``final_state`` gives it.
``limit_cycle``
    bounded and sustained: the amplitude over the steady part lies within ``tolerance`` of the
    range of the earlier windows' amplitudes, and ``alpha1`` crosses its mean upwards at least
    twice in the examined part.

Method: the run is cut, backwards from its end, into windows of length ``steady_fraction``
times the run (default a quarter; the earliest window may be shorter). The last window is the
*steady part*, the last two the *examined part*. The *amplitude* of a window is half the
peak-to-peak range of ``alpha1`` or ``alpha2``, whichever is larger. Growth must be a new
maximum (steady amplitude above ``(1 + tolerance)`` times the largest earlier window), decay a
new minimum (below ``(1 - tolerance)`` times the smallest), so that the beats of a
quasi-periodic or modulated motion, whose window amplitudes rise and fall, are neither growth
nor decay: they count as a limit cycle (bounded, sustained), and the message says so when the
amplitude changed by more than ``tolerance`` from the window before. A *steady* trend is growth
or decay however slow (near a stability boundary, a Hopf point, the amplitude may change by
less than ``tolerance`` a window for a long time): where, after the first window (which holds
the start), every whole window's amplitude moves the same way as the one before by more than
``tolerance / 50``, and the changes do not level off (they shrink by less than half a
window; a motion settling on a cycle halves them faster). Amplitudes are half the
peak-to-peak range of ``alpha1``, ``alpha2`` and of the head's transverse position ``head_y``
over the steady part; the period is the mean spacing of the upward mean-crossings of
``alpha1`` (linearly interpolated) in the steady part (in the examined part, with a note in
the message, when the steady part holds fewer than three). Amplitudes and period are reported
for ``limit_cycle`` only (None otherwise). A beat longer than a window needs a run holding
several beats; a run too short for its windows to hold several periods gives a weak
classification, and the message says so.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._checks import real
from .errors import IntegrationError, ParameterError

__all__ = ["OUTCOMES", "FAILURES", "Outcome", "classify_outcome", "classification_settings",
           "Trajectory", "CSV_COLUMNS", "csv_columns"]

#: The possible outcomes.
OUTCOMES: tuple[str, ...] = ("decay", "limit_cycle", "off_blade", "diverged", "transient",
                             "integration_failed")

#: Why an integration failed (``Outcome.failure``, ``Trajectory.failure``, a sweep's output
#: ``failure``): the integrator stopped at ``max_steps``, its step fell below 10 ulp of t
#: (``step_too_small``), the right-hand side became non-finite (``non_finite``), it was
#: stopped (``interrupted``); after a completed integration, a derived quantity or the
#: solution is not finite (``overflow``), too few samples to classify (``too_few_samples``),
#: or the exact Coulomb law's samples break it (``switch_missed``: a switch jumped over inside a
#: step, :func:`reut.simulate._coulomb_kept`), or a sample is past an event the run did not
#: stop at (``event_missed``: the blade's end or ``alpha_max`` crossed and recrossed inside a
#: step, :func:`reut.simulate._events_kept`).
FAILURES: tuple[str, ...] = ("max_steps", "step_too_small", "non_finite", "interrupted",
                             "overflow", "too_few_samples", "switch_missed", "event_missed")

#: Why a run stopped at max_steps, with the limit ("max_steps = 10") in the braces.
_MAX_STEPS = ("the largest number of steps ({}) was reached: a shorter run, or a method taking "
              "fewer steps (rodas5p for a regularised friction law)")
_FAILURES = {
    "step_too_small": "the step size fell below 10 ulp of t (stiffness or a singularity)",
    "non_finite": "the right-hand side became non-finite (NaN or inf)",
    "max_steps": _MAX_STEPS.format("max_steps, 1e8 by default"),
}


@dataclass(frozen=True)
class Outcome:
    """Classified outcome of a trajectory.

    Attributes
    ----------
    outcome : str
        One of :data:`OUTCOMES`.
    message : str
        A sentence explaining the outcome.
    amplitude_alpha1, amplitude_alpha2 : float or None
        Half peak-to-peak of ``alpha1``, ``alpha2`` over the steady part [rad] (limit cycle).
    amplitude_head_y : float or None
        Half peak-to-peak of the head's transverse position over the steady part [m].
    period : float or None
        Period of the limit cycle [s].
    off_blade_time : float or None
        Time when the contact left the blade [s].
    amplitudes : tuple of float or None
        Half peak-to-peak of every rotation passed (``alpha1``, ``alpha2``, then ``others``)
        over the steady part [rad] (limit cycle).
    failure : str
        For ``integration_failed``, why (one of :data:`FAILURES`); else ``""``.
    """

    outcome: str
    message: str
    amplitude_alpha1: float | None = None
    amplitude_alpha2: float | None = None
    amplitude_head_y: float | None = None
    period: float | None = None
    off_blade_time: float | None = None
    amplitudes: tuple[float, ...] | None = None
    failure: str = ""


def _all_finite(*arrays: np.ndarray) -> bool:
    """Whether every value of the ``arrays`` is finite: by each one's sum first (a NaN or an
    infinity carries through it; one pass, no array of flags), value by value only where the
    sum is not (it may overflow)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return all(math.isfinite(float(np.sum(x))) or bool(np.all(np.isfinite(x)))
                   for x in arrays)


def _half_range(x: np.ndarray) -> float:
    return 0.5 * float(np.max(x) - np.min(x)) if x.size else 0.0


def _window_half_ranges(x: np.ndarray, windows: list[slice]) -> list[float]:
    """:func:`_half_range` of ``x`` (finite samples) over each of ``windows`` (slices of at
    least two samples in increasing order, adjacent, apart or overlapping by a rounding:
    :func:`_windows`), the same numbers in one compiled pass over the windows
    (:func:`reut._sample_loops.window_half_ranges`) instead of two reductions per window."""
    from ._sample_loops import window_half_ranges

    bounds = np.array([b for w in windows for b in (w.start, w.stop)], dtype=np.int64)
    out = np.empty(len(windows))
    window_half_ranges(x, bounds, out)
    return out.tolist()


def _upward_crossings(t: np.ndarray, x: np.ndarray) -> tuple[int, float, float]:
    """The upward crossings of its mean by ``x`` (finite samples at the times ``t`` [s],
    linearly interpolated): ``(count, first, last)``, the times [s] NaN when there are none
    (:func:`reut._sample_loops.upward_crossings`, about numpy's mean of ``x``)."""
    from ._sample_loops import upward_crossings

    if not isinstance(t, np.ndarray) or t.dtype != np.float64:
        t = np.asarray(t, dtype=float)
    count, first, last = upward_crossings(t, x, float(np.mean(x)))
    return int(count), float(first), float(last)


def _crossing_spacing(crossings: tuple[int, float, float]) -> float:
    """The mean spacing [s] of ``crossings`` (:func:`_upward_crossings`, at least two)."""
    count, first, last = crossings
    return (last - first) / (count - 1)


def _cycle_length(t: np.ndarray, x: np.ndarray) -> float | None:
    """How long a cycle of the motion lasts [s]: the mean spacing of the upward
    mean-crossings of ``x`` over the run; None with fewer than two (no cycle is measured: a
    creep or a monotone decay, whose windows' ranges do measure it)."""
    c = _upward_crossings(t, x)
    if c[0] >= 2:
        return _crossing_spacing(c)
    return None


def _turns_back(x: np.ndarray) -> bool:
    """Whether ``x`` turns back (rises and falls) by more than 1 % of its range: not a
    monotone decay or creep, whose windows' ranges measure it."""
    r = float(np.max(x) - np.min(x))
    if not r > 0.0:
        return False
    rise = float(np.max(x - np.minimum.accumulate(x)))  # above the lowest value before
    fall = float(np.max(np.maximum.accumulate(x) - x))  # below the highest value before
    return min(rise, fall) > 0.01 * r


def _windows(t: np.ndarray, length: float) -> list[slice]:
    """The windows of ``length`` tiling the run backwards from its end, earliest first, as
    slices of the (increasing) sample times.

    The earliest window may be shorter (when ``1 / steady_fraction`` is no integer); a window
    of fewer than two samples is left out. Window ``k`` from the end holds the samples with
    ``lo <= t < hi`` (the last one ``t >= lo``): slices, not masks, so that no window is
    copied.
    """
    # the bounds first (the same operations as window by window), then one search for all
    end = t.size
    first, final = float(t[0]), float(t[-1])
    his, los = [], []
    k = 0
    while True:
        hi = final - k * length
        lo = hi - length
        his.append(hi)
        los.append(lo)
        if lo <= first:
            break
        k += 1
    starts = np.searchsorted(t, los, side="left").tolist()
    stops = np.searchsorted(t, his, side="left").tolist()
    stops[0] = end
    windows = [slice(a, b) for a, b in zip(starts, stops, strict=True) if b - a >= 2]
    return windows[::-1]


def _union(a: slice, b: slice):
    """The samples of the windows ``a`` (earlier) and ``b``, in order, each once: one slice
    when they touch or overlap (their common bound is computed two ways when the last window
    was left out, and may differ by a rounding), else their indices."""
    if a.stop >= b.start:
        return slice(a.start, max(a.stop, b.stop))
    return np.r_[a.start:a.stop, b.start:b.stop]


def _bounded(what: str, value, unit: str, interval: str, ok) -> float:
    """A finite number satisfying ``ok``, checked by :func:`reut._checks.real` for its type.

    The message reads ``NAME = VALUE is out of range; allowed: a finite number in INTERVAL
    [UNIT]``.
    """
    x = real(what, value, unit, "any")
    if not ok(x):
        raise ParameterError(f"{what} = {x!r} is out of range; allowed: a finite number in "
                             f"{interval} [{unit}]")
    return x


def _samples(what: str, value, unit: str, size: int | None) -> np.ndarray:
    """A 1-D array of real numbers (non-finite values allowed: they mean a failed run)."""
    from ._checks import _brief, float_array

    arr = float_array(value)
    if arr is None:
        raise ParameterError(f"{what} = {_brief(value)} is not an array of real numbers; "
                             f"allowed: samples [{unit}]")
    if arr.ndim != 1 or (size is not None and arr.size != size):
        raise ParameterError(f"{what} has shape {arr.shape}; allowed: one value per sample time "
                             f"({size if size is not None else 'a 1-D array'}) [{unit}]")
    if what == "t" and (not np.all(np.isfinite(arr)) or np.any(np.diff(arr) <= 0)):
        raise ParameterError("t is not an increasing array of finite times; allowed: sample "
                             "times [s]")
    return arr


def pencil_eigenvalues(A: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Eigenvalues, ascending, of the symmetric pencil ``A v = lam M v`` with ``M`` symmetric
    positive definite (both symmetrised first), by a Cholesky factor of ``M``.

    numpy's ``eigvalsh`` on ``L^-1 A L^-T`` (``M = L L^T``), not ``scipy.linalg.eigvalsh``:
    importing ``scipy.linalg`` costs a new process about 0.4 s, which every ``reut simulate``
    and every sweep's first checks (and its workers' fork server) paid for these two small
    matrices.

    Raises
    ------
    numpy.linalg.LinAlgError
        If ``M`` is not positive definite, or either matrix not finite.
    """
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(M))):  # as scipy refuses them
        raise np.linalg.LinAlgError("a matrix of the pencil is not finite")
    L = np.linalg.cholesky(0.5 * (M + M.T))
    X = np.linalg.solve(L, 0.5 * (A + A.T))
    return np.linalg.eigvalsh(np.linalg.solve(L, X.T))


def natural_period(chain) -> float | None:
    """The slowest natural period ``2 pi / w_min`` of the unloaded, undamped structure [s].

    ``w_min^2`` is the smallest eigenvalue of ``M^-1 K`` (Eq. (12) at ``P = 0``, no damping);
    None when it is not positive (no restoring stiffness).
    """
    try:
        w2 = float(pencil_eigenvalues(chain.stiffness_matrix(), chain.mass_matrix())[0])
    except np.linalg.LinAlgError:
        return None
    return 2 * math.pi / math.sqrt(w2) if w2 > 0 and math.isfinite(w2) else None


#: Amplitude [rad] at or below which the column is at rest (:func:`classify_outcome`'s default),
#: unless it grows there: a run below it whose amplitude grows (as the classification's growth
#: is judged, by more than the tolerance or in a steady trend) is ``transient``, still
#: growing, not at rest (a swept-up run starting from the nearly straight end of one that
#: decayed, above the flutter load, grew fivefold to 1e-6 rad and was called decay; review
#: of the report).
REST_AMPLITUDE = 1e-6
#: Below ``REST_FLOOR`` times the amplitude at rest (1e-9 rad by default) a growth is not
#: looked for: the numbers there are round-off, not a motion.
REST_FLOOR = 1e-3


def classification_settings(steady_fraction, tolerance, rest_amplitude=REST_AMPLITUDE):
    """Validate the settings of :func:`classify_outcome` and return them as floats.

    Raises
    ------
    ParameterError
        If ``steady_fraction`` is not in [0.01, 0.5], ``tolerance`` not in (0, 1) or
        ``rest_amplitude`` negative.
    """
    f = _bounded("steady_fraction", steady_fraction, "-", "[0.01, 0.5] (at most 100 windows)",
                 lambda x: 0.01 <= x <= 0.5)
    tol = _bounded("tolerance", tolerance, "-", "(0, 1)", lambda x: 0 < x < 1)
    rest = real("rest_amplitude", rest_amplitude, "rad", "nonnegative")
    return f, tol, rest


def classify_outcome(t, alpha1, alpha2, head_y, status: str, t_final: float, *,
                     alpha_max: float = math.pi, steady_fraction: float = 0.25,
                     tolerance: float = 0.05, rest_amplitude: float = REST_AMPLITUDE,
                     others=(), natural_period: float | None = None) -> Outcome:
    """Classify a trajectory as decay, limit cycle, transient, off blade, diverged or failed.

    Parameters
    ----------
    t : array_like
        Sample times, increasing [s]; a uniform grid is best.
    alpha1, alpha2 : array_like
        Rotations at ``t`` [rad].
    head_y : array_like
        Transverse position of the head at ``t`` [m].
    status : str
        Why the integration stopped: ``"completed"``, ``"off_blade"``, ``"angle_limit"``,
        ``"step_too_small"``, ``"non_finite"`` or ``"max_steps"``.
    t_final : float
        Time where it stopped [s].
    alpha_max : float, optional
        The angle limit of ``"angle_limit"`` [rad], > 0 (inf: none): for the messages, and
        the rotations of a ``"completed"`` run stay below it.
    steady_fraction : float, optional
        Length of the steady part (and of every window) as a fraction of the run, in
        [0.01, 0.5]. Default 0.25.
    tolerance : float, optional
        Relative change of amplitude, in (0, 1), separating decay, steady and growth.
        Default 0.05.
    rest_amplitude : float, optional
        Amplitude [rad], >= 0, at or below which the column is at rest, unless its
        amplitude grows there (above :data:`REST_FLOOR` times it): then ``transient``, still
        growing. Default 1e-6.
    others : sequence of array_like, optional
        Rotations of links 3..N of a chain at ``t`` [rad]; they enter the amplitudes as
        ``alpha1`` and ``alpha2`` do. For a one-link chain pass ``alpha2 = alpha1``.
    natural_period : float, optional
        The slowest natural period of the unloaded structure [s] (:func:`natural_period`).
        A completed run shorter than it is ``transient`` (too short to judge: even a column
        far from equilibrium barely moves in a small part of a period). Default: no check.

    Returns
    -------
    Outcome
        The outcome, its message, and the limit cycle's amplitudes and period.

    Raises
    ------
    ParameterError
        If a setting is out of range (see :func:`classification_settings`), ``t_final`` is
        negative (or, for a ``"completed"`` run, before its last sample), ``alpha_max`` not
        > 0, or a ``"completed"`` run's rotation reaches ``alpha_max`` (such a run stops with
        ``"angle_limit"``).
    """
    fraction, tol, rest = classification_settings(steady_fraction, tolerance, rest_amplitude)
    if status not in ("completed", "off_blade", "angle_limit", *_FAILURES):
        raise ParameterError(f"status = {status!r} is not a status of the integrators; allowed: "
                             f"completed, off_blade, angle_limit, {', '.join(_FAILURES)}")
    t_final = real("t_final", t_final, "s", "nonnegative")
    if not (isinstance(alpha_max, int | float | np.floating | np.integer)
            and not isinstance(alpha_max, bool) and alpha_max > 0):  # inf: no limit
        raise ParameterError(f"alpha_max = {alpha_max!r}; allowed: a number > 0, or inf (no "
                             "limit) [rad]")
    alpha_max = float(alpha_max)
    if natural_period is not None:
        natural_period = real("natural_period", natural_period, "s", "positive")
    if status != "completed":
        return stopped_outcome(status, t_final, alpha_max)
    t = _samples("t", t, "s", None)
    a1, a2, hy = (_samples(name, x, unit, t.size) for name, x, unit in
                  (("alpha1", alpha1, "rad"), ("alpha2", alpha2, "rad"),
                   ("head_y", head_y, "m")))
    if isinstance(others, str | bytes | dict | set) or not hasattr(others, "__iter__"):
        raise ParameterError(f"others = {others!r} is not a sequence of arrays; allowed: the "
                             "rotations of links 3..N [rad]")
    rest_links = [_samples(f"alpha{i + 3}", x, "rad", t.size) for i, x in enumerate(others)]
    if t.size and t_final < t[-1]:  # a completed run's samples end at or before its end
        raise ParameterError(f"t_final = {t_final:g} s is before the last sample t = "
                             f"{t[-1]:g} s of a completed run; allowed: t_final >= t[-1] [s]")
    for k, x in enumerate((a1, a2, *rest_links)):  # a completed run stops short of alpha_max
        reached = np.abs(x) >= alpha_max
        if np.any(reached):
            raise ParameterError(
                f"alpha{k + 1} = {x[np.argmax(reached)]:g} rad at t = "
                f"{t[np.argmax(reached)]:g} s reaches alpha_max = {alpha_max:g} rad, and status "
                "= 'completed'; allowed: rotations below alpha_max (a run that reaches it "
                "stops with status 'angle_limit')")
    return classified_motion(t, [a1, a2, *rest_links], hy, t_final, alpha_max, fraction, tol,
                             rest, natural_period)


def stopped_outcome(status: str, t_final: float, alpha_max: float,
                    max_steps: int | None = None) -> Outcome:
    """The outcome of a run that stopped before its end (``status`` not ``"completed"``, a
    status of the integrators; ``t_final`` [s], ``alpha_max`` [rad]; ``max_steps``, where
    known, for the message of ``"max_steps"``): the part of :func:`classify_outcome` that
    needs no samples, for callers whose inputs are checked."""
    if status == "off_blade":
        return Outcome("off_blade", f"the contact point left the blade (|c| = half the blade's "
                       f"length) at "
                       f"t = {t_final:.6g} s", off_blade_time=float(t_final))
    if status == "angle_limit":
        return Outcome("diverged", f"a rotation reached alpha_max = {alpha_max:.6g} rad at "
                       f"t = {t_final:.6g} s (unbounded growth, or a start energetic enough "
                       "to get there)")
    reason = _FAILURES.get(status, status)
    if status == "max_steps" and max_steps is not None:
        reason = _MAX_STEPS.format(f"max_steps = {max_steps:g}")
    return Outcome("integration_failed", f"integration failed at t = {t_final:.6g} s: "
                   f"{reason}", failure=status)


def _steady_trend(amps: list[float], tol: float) -> float | None:
    """The steady rate of change of the windows' amplitudes ``amps`` (whole windows after the
    first, which holds the start, earliest first; at least three), as a fraction a window:
    where every window's amplitude moves the same way as the one before by more than
    ``tol / 50`` (0.1 % for the default 5 %: a sampled cycle's windows differ by about 1e-5,
    a modulated one's rise and fall), and the changes do not level off (they shrink by less
    than half a window, on average; a motion settling on a cycle halves them faster), the
    geometric mean of the ratios less 1 (negative: a decay); else None."""
    if len(amps) < 3 or not min(amps) > 0.0:
        return None
    ratios = [b / a for a, b in zip(amps[:-1], amps[1:], strict=False)]
    step = 0.02 * tol
    if not (all(r > 1.0 + step for r in ratios) or all(r < 1.0 - step for r in ratios)):
        return None
    # levelling off (a motion settling on a cycle): the changes at least halve a window. A
    # slower settling is not told from a decay or a growth that slows down (the friction
    # column at 2 N, c = 1e-4 N m s/rad: 1.3 % then 1.0 %, over 10 s; a decay over 60 s)
    q = (abs(ratios[-1] - 1.0) / abs(ratios[0] - 1.0)) ** (1.0 / (len(ratios) - 1))
    if q < 0.5:
        return None
    return (amps[-1] / amps[0]) ** (1.0 / len(ratios)) - 1.0


def classified_motion(t: np.ndarray, links: list[np.ndarray], hy: np.ndarray, t_final: float,
                      alpha_max: float, fraction: float, tol: float, rest: float,
                      natural_period: float | None) -> Outcome:
    """:func:`classify_outcome` of a completed run, its inputs already checked: the float64
    arrays ``t`` [s] (increasing), the rotations ``links`` (``alpha1``, ``alpha2``, then the
    others) [rad] and ``hy`` [m], one value per sample; ``t_final`` [s], ``alpha_max`` [rad]
    and the settings as :func:`classification_settings` returns them (``rest`` [rad]).

    For :func:`reut.simulate` and the sweeps, whose samples come from the integrator: the
    checks of the arrays cost a tenth of the classification. ``hy`` may instead be a function
    of a slice of the samples giving ``head_y`` there [m], for a caller that knows ``links``
    and ``head_y`` to be finite (the sweeps, :func:`reut.simulate.summarise`, whose states
    are within a bound: the head's position is then computed over the last window alone,
    and nothing is checked).
    """
    a1, a2 = links[0], links[1]
    if not callable(hy) and not _all_finite(*links, hy):
        return Outcome("integration_failed", "the solution holds non-finite values",
                       failure="overflow")
    if t.size < 8:
        return Outcome("integration_failed", f"too few samples ({t.size}) to classify the motion",
                       failure="too_few_samples")
    duration = t[-1] - t[0]
    if natural_period is not None and duration < natural_period:
        return Outcome("transient", f"too short a run to classify: it lasts {duration:.4g} s, "
                       f"less than the slowest natural period of the unloaded structure "
                       f"({natural_period:.4g} s); run longer")
    length = fraction * duration
    windows = _windows(t, length)
    if len(windows) < 2:
        return Outcome("transient", "too short a run to classify (fewer than two windows "
                       "hold two samples); run longer or sample more finely")
    ranges = [_window_half_ranges(x, windows) for x in links]  # [link][window] [rad]
    amps = [max(r[k] for r in ranges) for k in range(len(windows))]
    last, amp = windows[-1], amps[-1]
    earlier = amps[:-1]
    if not earlier:  # pragma: no cover - a steady part of at most half the run leaves one
        return Outcome("transient", "too short a run to classify; run longer")
    highest, lowest, before = max(earlier), min(earlier), earlier[-1]
    pct = f"{100 * tol:g} %"
    now = f"the larger rotation's amplitude over the last {length:.4g} s, {amp:.4g} rad,"
    over = f"over the {len(earlier)} earlier {length:.4g}-s windows"
    # a steady trend, however slow (near a stability boundary: a Hopf point), is growth or
    # decay too, not a cycle: the amplitude moving the same way in every whole window without
    # levelling off
    whole = [a for w, a in zip(windows[1:], amps[1:], strict=True)  # the first holds the start
             if w.stop - w.start >= 0.9 * (last.stop - last.start)]
    trend = _steady_trend(whole, tol)
    steady = ("" if trend is None else
              f"{'rose' if trend > 0 else 'fell'} in each of the last {len(whole)} whole "
              f"{length:.4g}-s windows, by {100 * abs(trend):.2g} % a window on average, "
              "without levelling off (" + ("not yet on a cycle, or a slow growth as near a "
                                           "stability boundary" if trend > 0 else
                                           "a slow decay, as near a stability boundary") + ")")
    growing = amp > (1 + tol) * highest or (trend is not None and trend > 0)
    if amp <= rest and not (growing and amp > REST_FLOOR * rest):
        return Outcome("decay", f"at rest: amplitude {amp:.3g} rad over the last "
                       f"{length:.4g} s, final alpha = ({a1[-1]:.6g}, {a2[-1]:.6g}) rad")
    if growing:
        why = (f"exceeds by more than {pct} its largest {over} ({highest:.4g} rad)"
               if amp > (1 + tol) * highest else steady)
        small = (f" (still below the amplitude at rest, {rest:.3g} rad: a growth from nearly "
                 "straight, as of an unstable straight state)" if amp <= rest else "")
        return Outcome("transient", f"still growing at t_end = {t_final:.6g} s; run longer to "
                       f"classify: {now} {why}{small}, but stays below alpha_max = "
                       f"{alpha_max:.4g} rad, so unbounded growth is not established")
    if amp < (1 - tol) * lowest or (trend is not None and trend < 0):
        why = (f"is more than {pct} below its smallest {over} ({lowest:.4g} rad)"
               if amp < (1 - tol) * lowest else steady)
        spacing = _cycle_length(t, a1)
        if spacing is not None and spacing > length:  # half-ranges of part of a cycle
            return Outcome("transient", f"too short a run to classify: {now} {why}, but a "
                           f"cycle of the motion lasts about {spacing:.4g} s, longer than a "
                           "window: the windows' ranges do not measure its amplitude; run "
                           "longer")
        if spacing is None:  # no cycle measured: a monotone decay, or part of a slow cycle
            span = _union(windows[-2], windows[-1])
            turning = next((k for k, x in enumerate(links) if _turns_back(x[span])), None)
            if turning is not None:
                return Outcome(
                    "transient", f"too short a run to classify: {now} {why}, but no cycle of "
                    "the motion is measured (fewer than two upward mean-crossings of alpha1) "
                    f"and alpha{turning + 1} turns back in the last {2 * length:.4g} s: the "
                    "windows may hold parts of one cycle longer than they are; run longer")
        return Outcome("decay", f"decaying towards rest: {now} {why}; final alpha = "
                       f"({a1[-1]:.6g}, {a2[-1]:.6g}) rad (a rest state need not be the "
                       "straight one)")
    examined = _union(windows[-2], windows[-1]) if len(windows) > 1 else windows[-1]
    crossings = _upward_crossings(t[examined], a1[examined])
    if crossings[0] < 2:
        return Outcome("transient", f"neither at rest nor oscillating ({crossings[0]} "
                       f"upward mean-crossings of alpha1 in the last {2 * length:.4g} s); run "
                       f"longer to classify: {now} is within {pct} of its range {over} "
                       f"({lowest:.4g} to {highest:.4g} rad)")
    cross = _upward_crossings(t[last], a1[last])
    notes = []
    if cross[0] < 3:
        cross = crossings
        notes.append(f"only {cross[0]} mean-crossings in the last {2 * length:.4g} s: a "
                     "longer run would confirm it")
    if abs(amp / before - 1) > tol:
        notes.append(f"it changed x{amp / before:.3g} from the window before, within that "
                     "range: a modulated (beating) motion")
    period = _crossing_spacing(cross)
    note = "".join("; " + n for n in notes)
    return Outcome(
        "limit_cycle",
        f"bounded, sustained oscillation: {now} lies within {pct} of its range {over} "
        f"({lowest:.4g} to {highest:.4g} rad){note}",
        amplitude_alpha1=ranges[0][-1],
        amplitude_alpha2=ranges[1][-1],
        amplitude_head_y=_half_range(hy(last) if callable(hy) else hy[last]),
        period=period,
        amplitudes=tuple(r[-1] for r in ranges),
    )


#: CSV columns written by :meth:`Trajectory.to_csv` for a two-link column: attribute name and
#: header with unit (an N-link chain has ``alpha1..alphaN`` and ``omega1..omegaN``).
def csv_columns(n: int = 2) -> tuple[tuple[str, str], ...]:
    """The CSV columns of an ``n``-link trajectory: attribute name and header with unit."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ParameterError(f"n = {n!r} links; allowed: an integer >= 1")
    return (
        (("t", "t [s]"),)
        + tuple((f"alpha{i + 1}", f"alpha{i + 1} [rad]") for i in range(n))
        + tuple((f"omega{i + 1}", f"omega{i + 1} [rad/s]") for i in range(n))
        + (
            ("P", "P [N]"),
            ("v_rel", "v_rel [m/s]"),
            ("slip", "slip [-]"),
            ("c", "c [m]"),
            ("head_x", "head_x [m]"),
            ("head_y", "head_y [m]"),
            ("power", "power [W]"),
            ("mode", "mode [-]"),  # last: readers of the earlier columns by position still work
        )
    )


CSV_COLUMNS: tuple[tuple[str, str], ...] = csv_columns(2)

_ARRAYS = ("t", "alpha", "omega", "P", "v_rel", "slip", "mode", "c", "head_x", "head_y",
           "power", "energy")
#: Names of the contact modes of :attr:`Trajectory.mode`.
MODES: dict[int, str] = {-1: "slip-", 0: "stick", 1: "slip+"}


#: Units of the numbers of a load's description (``Trajectory.load``, the JSON ``load``).
LOAD_UNITS: dict[str, str] = {"P": "N", "P0": "N", "R": "N", "v_p": "m/s", "mu_s": "-",
                              "mu_d": "-", "eps": "-"}


def _num(x: float | None) -> float | None:
    return None if x is None else float(x)


@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class Trajectory:
    """A simulated motion of the column, its outcome and the integrator's statistics.

    Arrays are read-only, sampled at the output times ``t``; when the run stops early (off the
    blade, diverged, failed) they end with the state at the stopping time. Two trajectories
    are ``==`` only when they are the same object (compare their arrays with numpy).

    Attributes
    ----------
    t : ndarray
        Times [s].
    alpha : ndarray, shape (n, N)
        Rotations of the N links [rad]; ``alpha1`` .. ``alphaN`` are its columns (attributes).
    omega : ndarray, shape (n, N)
        Angular velocities [rad/s]; ``omega1`` .. ``omegaN`` are its columns.
    P : ndarray
        Load magnitude [N], compressive for > 0 (constant for the ideal loads; ``R mu(v_rel)``
        for the friction load).
    v_rel : ndarray
        Sliding speed along ``e1`` of the blade's material point at w, Eq. (33) [m/s]:
        relative to the cylinder (``v_p`` added) for the friction load, relative to the fixed
        frame for the ideal loads.
    slip : ndarray of bool
        Friction load: ``|v_rel| >= eps |v_p|`` (outside the regularisation band; inside it
        the regularised contact creeps, there is no true stick). Always True for the ideal
        loads, which have no friction.
    mode : ndarray of int
        The contact's mode at each sample (:data:`MODES`): -1 slip- (``v_rel < 0``), 0 stick,
        +1 slip+. Exact Coulomb law: the integrator's mode (stick is ``v_rel = 0`` held by
        the constraint force); regularised laws: 0 inside the band; ideal loads: the sign of
        ``v_rel``. ``slip`` is ``mode != 0``.
    c : ndarray
        Contact coordinate Eq. (2) [m].
    head_x, head_y : ndarray
        Position of the head v [m].
    power : ndarray
        Power delivered by the load, ``Q1 omega1 + Q2 omega2`` [W].
    energy : ndarray
        Kinetic plus elastic energy of the column, ``T + U`` [J]; ``d(T + U)/dt = power -
        c1 omega1^2 - c2 (omega2 - omega1)^2``. Add the load's potential
        (:meth:`reut.loads.Load.potential`) for the total energy of a conservative load.
    outcome : str
        One of :data:`OUTCOMES` (see :func:`classify_outcome`).
    message : str
        Explanation of the outcome.
    amplitude_alpha1, amplitude_alpha2, amplitude_head_y : float or None
        Limit-cycle amplitudes [rad, rad, m].
    period : float or None
        Limit-cycle period [s].
    off_blade_time : float or None
        Time the contact left the blade [s].
    final_time : float
        Time where the integration stopped [s].
    final_state : tuple of float
        ``(alpha1..alphaN, omega1..omegaN)`` at ``final_time`` [rad, rad/s].
    n_steps, n_rejected, n_rhs : int
        Accepted and rejected steps, right-hand-side evaluations.
    n_band : int
        Accepted steps ending inside the friction band.
    solve_seconds : float
        Wall time of the integration [s] (compilation excluded when the kernel is cached).
    method : str
        The integrator, by the name a user gives it (``"rodas5p"``, ``"scipy-Radau"``).
    load : dict
        Description of the load.
    amplitudes : tuple of float or None
        Limit-cycle amplitude of every rotation ``alpha1..alphaN`` [rad].
    n_switches : int or None
        Exact Coulomb law: the number of mode switches counted by the integrator (None: counted
        on the samples, :attr:`switches`).
    stick_time : float or None
        Exact Coulomb law: the time in stick measured by the integrator [s].
    structure : Column or Chain or None
        The structure simulated (:func:`reut.simulate` sets it; None for a trajectory made
        otherwise): the drawings check that they are given the same one.
    failure : str
        For ``integration_failed``, why (one of :data:`FAILURES`: ``max_steps``,
        ``step_too_small``, ``non_finite``, ``interrupted``, ``overflow``,
        ``too_few_samples``, ``switch_missed``, ``event_missed``); ``""`` for the other
        outcomes.
    contact : dict or None
        The contact's statistics (``stick_fraction``, ``switches``, ``friction_load_mean``,
        ``friction_load_median``) over the classification samples, where the output times
        were asked for (:func:`reut.simulate`'s ``t_eval``): as the outcome, they do not
        depend on the output grid (eleven samples gave a stick fraction of 0.8 instead of
        0.89). None: over the output samples, which are the classification's.
    """

    t: np.ndarray
    alpha: np.ndarray
    omega: np.ndarray
    P: np.ndarray
    v_rel: np.ndarray
    slip: np.ndarray
    c: np.ndarray
    head_x: np.ndarray
    head_y: np.ndarray
    power: np.ndarray
    energy: np.ndarray
    outcome: str
    message: str
    amplitude_alpha1: float | None
    amplitude_alpha2: float | None
    amplitude_head_y: float | None
    period: float | None
    off_blade_time: float | None
    final_time: float
    final_state: tuple[float, ...]
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_band: int
    solve_seconds: float
    method: str = "dopri5"
    load: dict[str, Any] = field(default_factory=dict)
    amplitudes: tuple[float, ...] | None = None
    mode: np.ndarray | None = None
    n_switches: int | None = None
    stick_time: float | None = None
    structure: Any = field(default=None, repr=False, compare=False)
    failure: str = ""
    contact: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.mode is None:  # from the slip flag and the direction of sliding
            v = np.asarray(self.v_rel, dtype=float)
            object.__setattr__(self, "mode", np.where(np.asarray(self.slip, dtype=bool),
                                                      np.where(v < 0.0, -1, 1), 0))
        for name in _ARRAYS:
            arr = np.asarray(getattr(self, name))
            if arr.flags.writeable:  # the caller's array: a read-only copy of it (an array
                arr = arr.copy()     # already read-only, as simulate hands over, is kept)
            if name in ("alpha", "omega") and arr.ndim == 1:
                arr = arr[:, None]
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome {self.outcome!r} is not one of {OUTCOMES}")

    def __getattr__(self, name: str):
        # alpha1..alphaN and omega1..omegaN: the columns of alpha and omega
        for stem in ("alpha", "omega"):
            if name.startswith(stem) and name[len(stem):].isdigit():
                k = int(name[len(stem):])
                arr = self.__dict__.get(stem)
                if arr is not None and 1 <= k <= arr.shape[1]:
                    return arr[:, k - 1]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def links(self) -> int:
        """Number of links N."""
        return int(self.alpha.shape[1])
    @property
    def band_fraction(self) -> float | None:
        """Fraction of the accepted steps inside the friction band ``|v_rel| < eps |v_p|``
        [-]: for the regularised friction laws; None for the exact Coulomb law (no band) and
        the ideal loads."""
        if not self.friction or self.n_switches is not None:
            return None
        return self.n_band / self.n_steps if self.n_steps else 0.0

    # -- the contact, for the friction load (sample statistics on the classification grid) -------
    @property
    def friction(self) -> bool:
        """Whether the load is the friction load."""
        return self.load.get("load") == "friction"

    @property
    def failed(self) -> bool:
        """Whether the integration failed (``integration_failed``): the samples stop at the
        last good state, and the run has no final state or statistics as results."""
        return self.outcome == "integration_failed"

    @property
    def _run_statistics(self) -> bool:
        """Whether the run's statistics of the contact exist: a friction run that was not
        cut short by a numerical failure (the samples of a failed run stop where it failed,
        and their fractions and means are not the run's)."""
        return self.friction and not self.failed

    @property
    def stick_fraction(self) -> float | None:
        """Fraction of the run's time in stick [-] (friction load; None otherwise, and for a
        run that failed).

        Exact Coulomb law: the integrator's stick time over the final time. Regularised laws:
        the time-weighted fraction of the classification samples inside the band (each sample
        holds until the next; :attr:`contact`).
        """
        if not self._run_statistics:
            return None
        if self.contact is not None:
            return self.contact["stick_fraction"]
        return stick_fraction_of(self.t, self.mode, self.final_time, self.stick_time)

    @property
    def switches(self) -> int | None:
        """Number of mode switches (stick/slip+/slip-) (friction load; None otherwise, and for
        a run that failed): the
        integrator's count for the exact Coulomb law, else the changes between samples."""
        if not self._run_statistics:
            return None
        if self.contact is not None:
            return self.contact["switches"]
        return switches_of(self.mode, self.n_switches)

    @property
    def friction_load_mean(self) -> float | None:
        """Time average of the friction load ``P`` over the classification samples [N]
        (trapezoid rule; :attr:`contact`; friction load only, None for a run that failed)."""
        if not self._run_statistics:
            return None
        if self.contact is not None:
            return self.contact["friction_load_mean"]
        return load_mean_of(self.t, self.P)

    @property
    def friction_load_median(self) -> float | None:
        """Median of the friction load ``P`` over the classification samples [N]
        (:attr:`contact`; friction load only, None for a run that failed)."""
        if not self._run_statistics:
            return None
        if self.contact is not None:
            return self.contact["friction_load_median"]
        return load_median_of(self.P)

    def to_dict(self) -> dict[str, Any]:
        """JSON summary (SI units): outcome, limit-cycle figures, final state, counters, and
        for the friction load the contact's statistics (stick fraction, switches, mean and
        median load). A run that failed has no final state and no statistics (None): its
        message says where it stopped, ``failure`` why (:data:`FAILURES`; None for a run
        that did not fail), and ``final_time`` when."""
        return {
            "outcome": self.outcome,
            "message": self.message,
            "failure": self.failure or None,
            **self._amplitudes(),
            "amplitude_head_y": _num(self.amplitude_head_y),
            "period": _num(self.period),
            "off_blade_time": _num(self.off_blade_time),
            "final_time": float(self.final_time),
            "final_state": None if self.failed else [float(x) for x in self.final_state],
            "n_steps": int(self.n_steps),
            "n_rejected": int(self.n_rejected),
            "n_rhs": int(self.n_rhs),
            "band_fraction": self.band_fraction,
            "stick_fraction": _num(self.stick_fraction),
            "switches": self.switches,
            "friction_load_mean": _num(self.friction_load_mean),
            "friction_load_median": _num(self.friction_load_median),
            "solve_seconds": float(self.solve_seconds),
            "method": self.method,
            "load": dict(self.load),
            "units": {
                **{k: "rad" for k in self._amplitudes()}, "amplitude_head_y": "m",
                "period": "s", "off_blade_time": "s", "final_time": "s",
                "final_state": ", ".join(h for _, h in
                                         csv_columns(self.links)[1:1 + 2 * self.links]),
                "solve_seconds": "s", "n_steps": "-", "n_rejected": "-", "n_rhs": "-",
                "band_fraction": "-", "stick_fraction": "-",
                "switches": "-", "friction_load_mean": "N", "friction_load_median": "N",
                "load": {k: LOAD_UNITS[k] for k in self.load if k in LOAD_UNITS},
            },
        }

    def to_xarray(self):
        """The sampled motion as an :class:`xarray.Dataset` over the dimension ``t`` [s].

        Returns
        -------
        xarray.Dataset
            ``alpha1..alphaN`` [rad], ``omega1..omegaN`` [rad/s], ``P`` [N], ``v_rel``
            [m/s], ``c``, ``head_x``, ``head_y`` [m], ``power`` [W], ``energy`` [J] and
            ``mode`` (-1 slip-, 0 stick, +1 slip+), units in each variable's attributes; the
            JSON summary (:meth:`to_dict`, less the message) in the attributes.
        """
        from ._xr import dataset

        units = {"P": "N", "v_rel": "m/s", "c": "m", "head_x": "m", "head_y": "m",
                 "power": "W", "energy": "J", "mode": "-"}
        data = {}
        for i in range(self.links):
            data[f"alpha{i + 1}"] = ("t", self.alpha[:, i], {"units": "rad"})
        for i in range(self.links):
            data[f"omega{i + 1}"] = ("t", self.omega[:, i], {"units": "rad/s"})
        for name, unit in units.items():
            data[name] = ("t", np.asarray(getattr(self, name)), {"units": unit})
        data["mode"][2]["flag_values"] = "-1 0 1"
        data["mode"][2]["flag_meanings"] = "slip- stick slip+"
        summary = self.to_dict()
        attrs = {"outcome": self.outcome, "message": self.message,
                 "summary": json.dumps({k: v for k, v in summary.items() if k != "message"},
                                       sort_keys=True)}
        return dataset(data, {"t": ("t", self.t, {"units": "s", "long_name": "time"})}, attrs)

    def _amplitudes(self) -> dict[str, float | None]:
        n = self.links
        vals = list(self.amplitudes)[:n] if self.amplitudes is not None else [None] * n
        return {f"amplitude_alpha{i + 1}": _num(v) for i, v in enumerate(vals)}

    def to_csv(self) -> str:
        """The arrays as CSV text, one row per output time, header with units.

        Raises
        ------
        IntegrationError
            If an array holds a NaN or an infinity: never a silent non-finite file.
        """
        buf = io.StringIO()
        columns = csv_columns(self.links)
        buf.write(",".join(h for _, h in columns) + "\n")
        cols = [np.asarray(getattr(self, n), dtype=float) for n, _ in columns]
        for (name, _), col in zip(columns, cols, strict=True):
            if not np.all(np.isfinite(col)):
                raise IntegrationError(f"the column {name} holds non-finite values; no CSV "
                                       f"is written (outcome {self.outcome}: {self.message})")
        data = np.column_stack(cols) if self.t.size else np.empty((0, len(cols)))
        fmt = ["%.12g"] * len(cols)
        fmt[[n for n, _ in columns].index("slip")] = "%d"
        fmt[[n for n, _ in columns].index("mode")] = "%d"
        np.savetxt(buf, data, fmt=fmt, delimiter=",")
        return buf.getvalue()

    def write_csv(self, path) -> None:
        """Write :meth:`to_csv` to ``path`` atomically (temporary file and rename).

        Raises
        ------
        ParameterError
            If the folder does not exist or is not writable.
        IntegrationError
            If an array holds a non-finite value (nothing is written).
        """
        from ._io import write_atomic

        write_atomic(path, self.to_csv())


# -- the contact's statistics over a run's samples (Trajectory, and the sweeps' summaries) ------
def stick_fraction_of(t: np.ndarray, mode: np.ndarray, final_time: float,
                   stick_time: float | None = None) -> float:
    """Fraction of a run's time in stick [-]: the exact Coulomb law's ``stick_time`` [s] over
    ``final_time`` [s] where given, else the time-weighted fraction of the samples ``t`` [s]
    whose ``mode`` is 0 (each sample holding until the next)."""
    if stick_time is not None:
        return stick_time / final_time if final_time > 0 else 0.0
    if t.size < 2:
        return float(mode[0] == 0) if t.size else 0.0
    dt = np.diff(t)
    return float(np.sum(dt[mode[:-1] == 0]) / (t[-1] - t[0]))


def switches_of(mode: np.ndarray, n_switches: int | None = None) -> int:
    """Number of mode switches: the integrator's count ``n_switches`` where given (the exact
    Coulomb law), else the changes of ``mode`` between samples."""
    if n_switches is not None:
        return int(n_switches)
    return int(np.count_nonzero(np.diff(mode)))


def load_mean_of(t: np.ndarray, P: np.ndarray) -> float | None:
    """Time average of the load ``P`` [N] over the samples ``t`` [s] (trapezoid rule); None
    without samples."""
    if t.size == 0:
        return None
    if t.size == 1 or t[-1] == t[0]:
        return float(P[0])
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 renamed it
    return float(trapezoid(P, t) / (t[-1] - t[0]))


def load_median_of(P: np.ndarray) -> float | None:
    """Median of the load ``P`` over the samples [N]; None without samples (NaN with a NaN).

    ``numpy.median``'s number by its own steps (a partition at the middle, the mean of the
    two middle values of an even count), without its general machinery: half its time on a
    run's 10 001 samples."""
    n = P.size
    if n == 0:
        return None
    if np.isnan(P).any():
        return math.nan
    k = n // 2
    if n % 2:
        return float(np.partition(P, k)[k])
    part = np.partition(P, (k - 1, k))
    return float((part[k - 1] + part[k]) / 2)

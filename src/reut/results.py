"""Result of a simulation (:class:`Trajectory`) and the classification of its outcome.

Outcome classification (:func:`classify_outcome`, a pure function of the sampled motion and of
why the integration stopped):

``off_blade``
    the run was stopped by the event ``|c| = l3/2`` (the load's contact point left the blade);
    ``off_blade_time`` is the event time.
``diverged``
    unbounded growth: the run was stopped by ``max(|alpha1|, |alpha2|) = alpha_max``, or it
    reached ``t_end`` with the oscillation still growing (ratio above ``1 + tolerance``).
``integration_failed``
    the integrator gave up (step size collapse, non-finite right-hand side, too many steps);
    the message says which, and the arrays stop at the last good state.
``decay``
    back to rest: the amplitude over the steady part is below ``rest_amplitude``, or it shrinks
    by more than ``tolerance`` over one steady-part length (see the method below). The rest
    state may be a buckled equilibrium (dead or contact load above the bifurcation load);
    ``final_state`` gives it.
``limit_cycle``
    bounded periodic steady state: the amplitude is steady to within ``tolerance`` and
    ``alpha1`` oscillates about its mean (see the method below).

Method: the last ``steady_fraction`` of the run (default a quarter) is the *steady part*, and
the last ``2 steady_fraction`` the *examined part*. The trend of the motion is measured on the
examined part in two ways: the *window ratio*, the amplitude (half the peak-to-peak range of
``alpha1`` or ``alpha2``, whichever is larger) over the steady part divided by that over the
window before it; and, when ``alpha1`` crosses its mean upwards at least four times in the
examined part, the *envelope ratio*, the growth over one steady-part length of a log-linear fit
to the amplitudes of the cycles between crossings. Both above ``1 + tolerance`` is growth,
both below ``1 - tolerance`` is decay; anything else with at least two mean-crossings in the
examined part is a limit cycle (bounded and sustained; a disagreement of the two ratios means
a modulated or quasi-periodic motion, and the message warns when the steady part holds fewer
than three crossings). Amplitudes are half the peak-to-peak range of ``alpha1``, ``alpha2``
and of the head's transverse position ``head_y`` over the steady part; the period is the mean
spacing of the upward mean-crossings of ``alpha1`` (linearly interpolated) in the steady part
(in the examined part when the message warns). Amplitudes and period are reported for
``limit_cycle`` only (None otherwise). A conservative system's quasi-periodic motion counts as
a limit cycle (bounded, sustained); classify with a run long enough to hold several periods,
and several beats of a modulated motion, in its steady part.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["OUTCOMES", "Outcome", "classify_outcome", "Trajectory", "CSV_COLUMNS"]

#: The possible outcomes.
OUTCOMES: tuple[str, ...] = ("decay", "limit_cycle", "off_blade", "diverged",
                             "integration_failed")

_FAILURES = {
    "step_too_small": "the step size fell below 10 ulp of t (stiffness or a singularity)",
    "non_finite": "the right-hand side became non-finite (NaN or inf)",
    "max_steps": "the largest number of steps (max_steps) was reached",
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
    """

    outcome: str
    message: str
    amplitude_alpha1: float | None = None
    amplitude_alpha2: float | None = None
    amplitude_head_y: float | None = None
    period: float | None = None
    off_blade_time: float | None = None


def _half_range(x: np.ndarray) -> float:
    return 0.5 * float(np.max(x) - np.min(x)) if x.size else 0.0


def _upward_crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    z = x - np.mean(x)
    i = np.nonzero((z[:-1] < 0) & (z[1:] >= 0))[0]
    return t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i])


def classify_outcome(t, alpha1, alpha2, head_y, status: str, t_final: float, *,
                     alpha_max: float = math.pi, steady_fraction: float = 0.25,
                     tolerance: float = 0.05, rest_amplitude: float = 1e-6) -> Outcome:
    """Classify a trajectory as decay, limit cycle, off blade, diverged or failed.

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
        The angle limit of ``"angle_limit"`` [rad], for the message.
    steady_fraction : float, optional
        Length of the steady part as a fraction of the run, in (0, 0.5]. Default 0.25.
    tolerance : float, optional
        Relative change of amplitude between the last two windows separating decay, steady and
        growth. Default 0.05.
    rest_amplitude : float, optional
        Amplitude [rad] below which the column is at rest. Default 1e-6.

    Returns
    -------
    Outcome
        The outcome, its message, and the limit cycle's amplitudes and period.
    """
    if status == "off_blade":
        return Outcome("off_blade", f"the contact point left the blade (|c| = l3/2) at "
                       f"t = {t_final:.6g} s", off_blade_time=float(t_final))
    if status == "angle_limit":
        return Outcome("diverged", f"a rotation reached alpha_max = {alpha_max:.6g} rad at "
                       f"t = {t_final:.6g} s (unbounded growth)")
    if status != "completed":
        reason = _FAILURES.get(status, status)
        return Outcome("integration_failed", f"integration failed at t = {t_final:.6g} s: "
                       f"{reason}")
    t = np.asarray(t, dtype=float)
    a1, a2, hy = (np.asarray(x, dtype=float) for x in (alpha1, alpha2, head_y))
    if not (np.all(np.isfinite(a1)) and np.all(np.isfinite(a2)) and np.all(np.isfinite(hy))):
        return Outcome("integration_failed", "the solution holds non-finite values")
    if t.size < 8:
        return Outcome("integration_failed", f"too few samples ({t.size}) to classify the motion")
    span = t[-1] - t[0]
    length = steady_fraction * span
    last = t >= t[-1] - length
    examined = t >= t[-1] - 2 * length
    amp_last = max(_half_range(a1[last]), _half_range(a2[last]))
    if amp_last <= rest_amplitude:
        return Outcome("decay", f"at rest: amplitude {amp_last:.3g} rad over the last "
                       f"{length:.4g} s, final alpha = ({a1[-1]:.6g}, {a2[-1]:.6g}) rad")
    crossings = _upward_crossings(t[examined], a1[examined])
    prev = examined & ~last
    amp_prev = max(_half_range(a1[prev]), _half_range(a2[prev]))
    r_window = amp_last / amp_prev if amp_prev > 0 else math.inf
    ratios = [r_window]
    how = f"amplitude x{r_window:.4g} from the window before"
    if crossings.size >= 4:
        # envelope trend: amplitude of each cycle, log-linear fit over the examined part
        amps, mids = [], []
        for ta, tb in zip(crossings[:-1], crossings[1:], strict=True):
            cyc = (t >= ta) & (t <= tb)
            amps.append(max(_half_range(a1[cyc]), _half_range(a2[cyc])))
            mids.append(0.5 * (ta + tb))
        slope = np.polyfit(np.array(mids), np.log(np.maximum(amps, 1e-300)), 1)[0]
        r_fit = float(np.exp(slope * length))
        ratios.append(r_fit)
        how += f", envelope fit over {len(amps)} cycles x{r_fit:.4g} per {length:.4g} s"
    if min(ratios) > 1 + tolerance:
        return Outcome("diverged", f"the motion is still growing at t_end ({how}); a longer "
                       "run may end off the blade or on a limit cycle")
    if max(ratios) < 1 - tolerance:
        return Outcome("decay", f"decaying towards rest ({how}); amplitude {amp_last:.3g} rad "
                       "over the last window")
    cross = _upward_crossings(t[last], a1[last])
    note = ""
    if cross.size < 3:
        cross = crossings
        note = (f"; only {cross.size} mean-crossings in the last {2 * length:.4g} s, a longer "
                "run would confirm it")
    if cross.size < 2:
        return Outcome("decay", f"no oscillation in the last {2 * length:.4g} s (amplitude "
                       f"{amp_last:.3g} rad, {cross.size} mean-crossings, {how}); a longer "
                       "run would tell more")
    period = float((cross[-1] - cross[0]) / (cross.size - 1))
    return Outcome(
        "limit_cycle",
        f"limit cycle: period {period:.6g} s, amplitudes {_half_range(a1[last]):.4g} rad, "
        f"{_half_range(a2[last]):.4g} rad ({how}){note}",
        amplitude_alpha1=_half_range(a1[last]),
        amplitude_alpha2=_half_range(a2[last]),
        amplitude_head_y=_half_range(hy[last]),
        period=period,
    )


#: CSV columns written by :meth:`Trajectory.to_csv`: attribute name and header with unit.
CSV_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t", "t [s]"),
    ("alpha1", "alpha1 [rad]"),
    ("alpha2", "alpha2 [rad]"),
    ("omega1", "omega1 [rad/s]"),
    ("omega2", "omega2 [rad/s]"),
    ("P", "P [N]"),
    ("v_rel", "v_rel [m/s]"),
    ("slip", "slip"),
    ("c", "c [m]"),
    ("head_x", "head_x [m]"),
    ("head_y", "head_y [m]"),
    ("power", "power [W]"),
)


def _num(x: float | None) -> float | None:
    return None if x is None else float(x)


@dataclass(frozen=True)
class Trajectory:
    """A simulated motion of the column, its outcome and the integrator's statistics.

    Arrays are read-only, sampled at the output times ``t``; when the run stops early (off the
    blade, diverged, failed) they end with the state at the stopping time.

    Attributes
    ----------
    t : ndarray
        Times [s].
    alpha1, alpha2 : ndarray
        Rotations of bar 1 and bar 2 [rad].
    omega1, omega2 : ndarray
        Angular velocities [rad/s].
    P : ndarray
        Load magnitude [N], compressive for > 0 (constant for the ideal loads; ``R mu(v_rel)``
        for the friction load).
    v_rel : ndarray
        Sliding speed along ``e1`` of the blade's material point at w, Eq. (catzone) [m/s]:
        relative to the cylinder (``v_p`` added) for the friction load, relative to the fixed
        frame for the ideal loads.
    slip : ndarray of bool
        Friction load: ``|v_rel| >= eps |v_p|`` (outside the regularisation band; inside it
        the regularised contact creeps, there is no true stick). Always True for the ideal
        loads, which have no friction.
    c : ndarray
        Contact coordinate (oca) [m].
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
        ``(alpha1, alpha2, omega1, omega2)`` at ``final_time`` [rad, rad/s].
    n_steps, n_rejected, n_rhs : int
        Accepted and rejected steps, right-hand-side evaluations.
    n_band : int
        Accepted steps ending inside the friction band.
    solve_seconds : float
        Wall time of the integration [s] (compilation excluded when the kernel is cached).
    method : str
        The integrator.
    load : dict
        Description of the load.
    """

    t: np.ndarray
    alpha1: np.ndarray
    alpha2: np.ndarray
    omega1: np.ndarray
    omega2: np.ndarray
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
    final_state: tuple[float, float, float, float]
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_band: int
    solve_seconds: float
    method: str = "dopri5"
    load: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, _ in CSV_COLUMNS + (("energy", ""),):
            arr = np.array(getattr(self, name))
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome {self.outcome!r} is not one of {OUTCOMES}")

    @property
    def band_fraction(self) -> float:
        """Fraction of the accepted steps inside the friction band [-]."""
        return self.n_band / self.n_steps if self.n_steps else 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON summary (SI units): outcome, limit-cycle figures, final state, counters."""
        return {
            "outcome": self.outcome,
            "message": self.message,
            "amplitude_alpha1": _num(self.amplitude_alpha1),
            "amplitude_alpha2": _num(self.amplitude_alpha2),
            "amplitude_head_y": _num(self.amplitude_head_y),
            "period": _num(self.period),
            "off_blade_time": _num(self.off_blade_time),
            "final_time": float(self.final_time),
            "final_state": [float(x) for x in self.final_state],
            "n_steps": int(self.n_steps),
            "n_rejected": int(self.n_rejected),
            "n_rhs": int(self.n_rhs),
            "band_fraction": float(self.band_fraction),
            "solve_seconds": float(self.solve_seconds),
            "method": self.method,
            "load": dict(self.load),
            "units": {
                "amplitude_alpha1": "rad", "amplitude_alpha2": "rad", "amplitude_head_y": "m",
                "period": "s", "off_blade_time": "s", "final_time": "s",
                "final_state": "alpha1 [rad], alpha2 [rad], omega1 [rad/s], omega2 [rad/s]",
                "solve_seconds": "s",
            },
        }

    def to_csv(self) -> str:
        """The arrays as CSV text, one row per output time, header with units."""
        buf = io.StringIO()
        buf.write(",".join(h for _, h in CSV_COLUMNS) + "\n")
        cols = [np.asarray(getattr(self, n), dtype=float) for n, _ in CSV_COLUMNS]
        data = np.column_stack(cols) if self.t.size else np.empty((0, len(cols)))
        fmt = ["%.12g"] * len(cols)
        fmt[7] = "%d"
        np.savetxt(buf, data, fmt=fmt, delimiter=",")
        return buf.getvalue()

    def write_csv(self, path) -> None:
        """Write :meth:`to_csv` to ``path`` atomically (temporary file and rename).

        Raises
        ------
        ParameterError
            If the folder does not exist or is not writable.
        """
        from ._io import write_atomic

        write_atomic(path, self.to_csv())

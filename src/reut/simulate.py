"""One entry point for the nonlinear dynamics: :func:`simulate`.

``simulate(column, load, alpha0, ...)`` integrates Eq. (10) (:mod:`reut.dynamics`) under
an ideal load at constant ``P`` (``Dead``, ``Ziegler``, ``Contact``, ``Reut`` from
:mod:`reut.loads`) or under the frictional Reut load (:class:`reut.friction.FrictionReut`), and
returns a :class:`reut.results.Trajectory` with the sampled motion, the derived quantities
(load, sliding speed, contact coordinate, head position, power, energy) and the classified
outcome.

Runs stop early at two events, located on the integrator's dense output: the contact point
leaving the blade, ``|c| = l3/2`` (only for the loads acting through the blade: contact, Reut,
friction), and a rotation reaching ``alpha_max`` (unbounded growth).

Besides the requested output grid, the motion is always sampled on an internal uniform grid
(step ``min(1 ms, t_end / 2000)``, at most 200 001 points) on which the outcome is classified,
so that the classification does not depend on the grid asked for.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from . import _physics
from ._checks import _brief, real, worded
from .column import MAGNITUDE
from .errors import IntegrationError, ParameterError
from .integrate import Integrator, Problem, check_coulomb_method, get_integrator, method_name
from .results import (
    REST_AMPLITUDE,
    Outcome,
    Trajectory,
    _bounded,
    classification_settings,
    classified_motion,
    load_mean_of,
    load_median_of,
    natural_period,
    pencil_eigenvalues,
    stick_fraction_of,
    stopped_outcome,
    switches_of,
)
from .system import (
    SAMPLE_NAMES,
    _check_load,
    as_chain,
    check_blade,
    contact_mode,
    derived,
    observables,
    pack,
)

__all__ = ["simulate", "default_grid", "default_method", "LongRunWarning"]

_MIN_RTOL = 100 * np.finfo(float).eps
#: Largest ``max_steps``: 1e12 steps would take days (the counter is a 64-bit integer).
MAX_STEPS = 10**12


def _values(name: str, value, unit: str, n: int) -> tuple[float, ...]:
    """``n`` finite real numbers (one per link), or a ParameterError naming the input."""
    items = (value if isinstance(value, list | tuple) or
             (isinstance(value, np.ndarray) and value.ndim == 1) else None)
    ok = items is not None and len(items) == n
    if ok:
        try:
            arr = [real(name, x, unit) for x in items]
        except ParameterError:
            ok = False
    if not ok:
        what = "a pair" if n == 2 else f"{n} values"
        raise ParameterError(f"{name} = {_brief(value)} is not {what} of finite numbers; "
                             f"allowed: one value per link, {n} in all [{unit}]")
    return tuple(arr)


def checked_rtol(rtol) -> float:
    """``rtol`` as a float in ``[100 eps, 1)`` [-], the one rule of every integration (a
    simulation, a sweep's runs, the shooting's flows), else a ParameterError."""
    return _bounded("rtol", rtol, "-", f"[{_MIN_RTOL:.3g}, 1) (100 machine epsilons or more)",
                    lambda x: _MIN_RTOL <= x < 1.0)


def checked_atol(atol) -> float:
    """``atol`` as a float > 0 of magnitude 1e-100 to 1e15 [rad, rad/s], the one rule of a
    simulation and a sweep's runs: below 1e-100 the error norm's scale (atol + |y| rtol)
    squared underflows for states at rest and the Rosenbrock norm overflows, so no tolerance
    that fine means anything here."""
    return real("atol", atol, "rad, rad/s", "positive", (1e-100, 1e15))


def _max_step(value) -> float:
    """``max_step``: a finite number > 0 [s], or ``inf`` (no limit, the default)."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return real("max_step", value, "s", "positive")


#: Integrators whose step is bounded by the stability of an explicit method (not rodas5p).
_EXPLICIT = ("dopri5", "rk23", "scipy-RK45", "scipy-RK23", "scipy-DOP853")


def _check_reachable(chain, integrator, t_end: float, max_steps: int,
                     implicit_allowed: bool = True) -> None:
    """Refuse up front a ``t_end`` that an explicit method cannot reach in ``max_steps``.

    An explicit method's step cannot exceed its stability limit, a few times ``1 / w_max``
    (``w_max`` the fastest natural frequency of the unloaded column, Eq. (12) at ``P = 0``),
    even at rest: a run needs at least about ``t_end w_max / 4`` steps (a 100-s run of the rig
    that decays takes 1.5 times that). With a safety factor of 2 on it, a ``t_end`` needing
    more than ``max_steps`` is refused instead of running for minutes and failing.
    """
    name = method_name(integrator)
    if name not in _EXPLICIT:
        return
    rate = derived(chain, "fastest_rate", _fastest_rate)
    if rate is None:
        return
    needed = t_end * rate / 8.0
    if needed > max_steps:
        bound = 8.0 * max_steps / rate
        if implicit_allowed:
            other = worded(f"t_end <= {bound:.3g} s, a larger max_steps, or method='rodas5p' "
                           "(implicit, not bounded so)",
                           f"--t-end <= {bound:.3g} s, or an implicit method (reut simulate "
                           "--method rodas5p: not bounded so)")
        else:
            other = worded(f"t_end <= {bound:.3g} s, or a larger max_steps",
                           f"--t-end <= {bound:.3g} s") + (
                " (the exact Coulomb law's modes are integrated by an explicit method)")
        raise ParameterError(
            f"t_end = {t_end:g} s cannot be reached in max_steps = {max_steps:g} steps: the "
            f"{name} step is bounded by its stability limit at the fastest rate of the "
            f"unloaded structure ({rate:.4g} 1/s: its natural frequencies and the decay of "
            f"its damped modes), so the run needs at least {needed:.3g} steps; allowed: "
            + other)


def _fastest_rate(chain) -> float | None:
    """The fastest rate of the unloaded structure [1/s]: its highest natural frequency or the
    decay rate of its fastest overdamped mode, whichever is larger; None when not finite."""
    try:
        M = chain.mass_matrix()
        w2 = float(pencil_eigenvalues(chain.stiffness_matrix(), M)[-1])
        # an overdamped mode decays at up to the largest eigenvalue of (C, M) [1/s]
        d = float(pencil_eigenvalues(chain.damping_matrix(), M)[-1]) if chain.damped else 0.0
    except np.linalg.LinAlgError:
        return None
    rate = max(math.sqrt(w2) if w2 > 0 else 0.0, d)
    return rate if rate > 0 and math.isfinite(rate) else None


class LongRunWarning(RuntimeWarning):
    """A run may need more than ``max_steps`` steps (warned before it starts)."""


class UnusedParameterWarning(UserWarning):
    """A parameter given to the load changes nothing in the run: its friction law does not
    take it (``mu_s`` under martins or tanh, ``eps`` under coulomb)."""


def _warn_unused(load) -> None:
    """Warn of the friction load's own parameters that its law does not use (a sweep, whose
    law may be an axis, refuses them instead where no law of its runs uses them; the command
    line says so in a note)."""
    if getattr(load, "name", None) != "friction":
        return
    from .friction import unused_parameters

    for name, why in unused_parameters("friction", (load.law,)).items():
        value = getattr(load, name, None)
        if value is not None:
            import warnings

            warnings.warn(f"friction load {name} = {value!r} changes nothing in this run: "
                          f"{name} is {why}", UnusedParameterWarning, stacklevel=3)


def _warn_long(period, integrator, t_end: float, max_steps: int) -> None:
    """Warn up front when a motion that keeps oscillating could not reach ``t_end``.

    An implicit method's step is bounded by accuracy only, so nothing can be refused: a
    column that comes to rest takes long steps. But a motion that keeps oscillating at the
    slowest natural period ``T`` of the unloaded structure needs at least a few steps per
    period (4 are counted here, far fewer than any tolerance takes); when ``4 t_end / T``
    exceeds ``max_steps`` the run will probably fail at ``max_steps``, after minutes.
    """
    name = method_name(integrator)
    if name in _EXPLICIT:
        return  # refused by _check_reachable where it is certain
    if period is None or not 4.0 * t_end / period > max_steps:
        return
    import warnings

    warnings.warn(
        f"t_end = {t_end:g} s is {t_end / period:.3g} natural periods ({period:.3g} s) of "
        f"the structure: a motion that keeps oscillating needs more than max_steps = "
        f"{max_steps:g} steps and will stop there (Ctrl-C stops it at once); a shorter t_end "
        "or a larger max_steps", LongRunWarning, stacklevel=3)


def _warn_stiff_band(chain, integrator, params, alpha0, t_end: float, max_steps: int) -> None:
    """Warn up front when an explicit method could not cross a sticking phase of a
    regularised friction law in ``max_steps``.

    In the band ``|v_rel| < eps |v_p|`` the friction force of Eq. (32) acts as a viscous
    damper at the contact, of coefficient ``R dmu/dv`` (``2 mu_d R / (eps |v_p|)`` for
    Martins' law): a decay rate ``lambda = R dmu/dv g^T M^-1 g`` [1/s], with ``g = d v_rel /
    d omega`` (Eq. (33)) at ``alpha0`` and ``M`` the mass matrix at rest, which an explicit
    step must resolve, ``h`` below about ``3 / lambda``. For the rig at eps = 0.04, ``lambda
    = 9.1e4`` 1/s (the Jacobian's stiffest eigenvalue at a sticking state is -9.05e4 1/s),
    and 99.7 % of the 341 000 steps of the 15 N run fall in the band. A run that sticks
    throughout needs ``t_end lambda / 3`` steps; where that exceeds ``max_steps``, the run
    may stop there after minutes (at eps = 1e-6, dopri5 took 45 s to stop at t = 0.11 s).
    Nothing is refused: how long the contact sticks is known only from the run.
    """
    if method_name(integrator) not in _EXPLICIT or int(params[1]) != _physics.FRICTION:
        return
    if int(params[8]) == _physics.COULOMB:
        return  # no band: the stick mode is a constraint
    n = int(params[0])
    a = np.asarray(alpha0, dtype=float)
    unit = np.eye(n)
    g = np.array([_physics.sliding_speed(params, a, unit[j], 0.0) for j in range(n)])
    try:
        lam = (float(params[3]) * abs(float(_physics.friction_dmu(params, 0.0)))
               * float(g @ np.linalg.solve(chain.mass_matrix(), g)))
    except np.linalg.LinAlgError:
        return
    needed = t_end * lam / 3.0
    if not (math.isfinite(needed) and needed > max_steps):
        return
    import warnings

    warnings.warn(
        f"the friction band |v_rel| < eps |v_p| = {params[7] * abs(params[6]):.3g} m/s is "
        f"stiff ({lam:.3g} 1/s at alpha0): an explicit {method_name(integrator)} step is "
        f"bounded by about {3.0 / lam:.3g} s while the contact sticks, so that a run sticking "
        f"throughout t_end = {t_end:g} s needs {needed:.3g} steps, more than max_steps = "
        f"{max_steps:g}, and may stop there after minutes (Ctrl-C stops it at "
        "once); method='rodas5p' (implicit, its cost does not grow as eps shrinks), a larger "
        "eps, or a shorter t_end", LongRunWarning, stacklevel=3)


#: The loosest rtol of the exact Coulomb law: at rtol 1e-3 its samples keep the law (the
#: stick force within mu_s R, a slip's v_rel of its sign but by 1.5 % of v_p, over a review's
#: 45 runs); from 0.03 on, switches are jumped over (forces of 2 to 1e11 times mu_s R), and at
#: 0.5 a step shrank for minutes.
COULOMB_RTOL = 1e-3

#: How far a sample of the exact law may stray from the law, in units of its dense output's
#: error (``rtol + atol`` relatively for the stick force past ``mu_s R``, ``rtol |v_p| +
#: 2 sum(l_i) atol`` [m/s] for a slip's ``v_rel`` of the wrong sign); beyond, a switch was
#: jumped over (:func:`_coulomb_kept`), and the run fails rather than give another law's
#: motion.
COULOMB_STRAY = 30.0


def _coulomb_kept(run: _Run, t: np.ndarray, y: np.ndarray, mode, force,
                  v_rel=None) -> str | None:
    """Where the samples of an exact Coulomb run break the law it integrates, why (else
    None): a stick force beyond ``mu_s R``, or a slip whose ``v_rel`` has the other sign, by
    more than :data:`COULOMB_STRAY` times the tolerance. A switch then fell between the
    margins at the ends of a step (two inside one step, a graze): the run is not the law's.
    ``v_rel``: the sliding speed at the samples [m/s], where the caller has it (else computed
    at the slip samples by a compiled loop, :func:`reut._sample_loops.coulomb_stray`, about
    35 us of a sweep point's 2.6 ms)."""
    p = run.params
    if mode is None or int(p[1]) != _physics.FRICTION or int(p[8]) != _physics.COULOMB:
        return None
    n = run.links
    # the dense output's error: rtol relatively, atol on the angles and angular velocities,
    # 2 sum(l_i) atol [m/s] on the sliding speed (as _check_resolved)
    slack = COULOMB_STRAY * (run.rtol + run.atol)
    v_slack = COULOMB_STRAY * (run.rtol * abs(p[6]) + 2.0 * float(
        np.sum(p[_physics.HEADER:_physics.HEADER + n])) * run.atol)
    limit = p[4] * p[3] * (1.0 + slack)
    if v_rel is None:  # one compiled pass: the sliding speed at the slip samples alone
        from ._sample_loops import coulomb_stray

        first, kind = coulomb_stray(p, np.ascontiguousarray(y, dtype=float), mode, force,
                                    limit, v_slack)
        if first < 0:
            return None
        first, over_first = int(first), kind == 1
    else:
        with np.errstate(all="ignore"):  # reductions first; the indices on a failure only
            over = wrong = np.empty(0, dtype=np.intp)
            if force.size and not max(force.max(), -force.min()) <= limit:  # slip: mu_d R
                over = np.flatnonzero((mode == 0) & ~(np.abs(force) <= limit))
            v = v_rel * mode  # 0 in stick
            if v.size and not v.min() >= -v_slack:
                wrong = np.flatnonzero(~(v >= -v_slack))
        first = min([int(i[0]) for i in (over, wrong) if i.size], default=None)
        if first is None:
            return None
        over_first = bool(over.size) and int(over[0]) == first
    if over_first:
        what = (f"the stick force {float(force[first]):.4g} N is beyond mu_s R = "
                f"{p[4] * p[3]:.4g} N")
    else:
        what = "the contact slides against the direction of its slip"
    return (f"integration failed: at t = {float(t[first]):.6g} s {what} (a switch of the exact "
            f"Coulomb law jumped over inside a step): a smaller rtol (this run's {run.rtol:g})")


#: A sample past an event's surface by more than this, relatively to it (the blade's
#: half-length, ``alpha_max``), is a crossing the run did not stop at (:func:`_events_kept`);
#: the samples at a located event lie on it to rounding.
EVENT_STRAY = 1e-9


def _events_kept(run: _Run, t: np.ndarray, y: np.ndarray, c=None) -> str | None:
    """Where a sample is past an event the run did not stop at, why (else None): the contact
    past the blade's end (``|c| > l3/2``, a load through the blade) or a rotation beyond
    ``alpha_max``, by more than :data:`EVENT_STRAY` relatively.

    The driver finds an event where its margin changes sign between the ends of a step; a
    margin that changes sign and back inside one step (a graze) is not seen (review: a
    Coulomb run at rtol 1e-4 went 3.8 mm past the blade's end, over 61 samples, and was a
    limit cycle; at rtol 1e-8, 5.7 um past it, a transient). The force left the blade there
    (or the column passed ``alpha_max``): the samples after it are not the model's motion, so
    the run fails rather than goes on as if the event had not happened. ``c``: the contact
    distance at the samples [m] where the caller has it; else it is computed only where a
    bound, ``sum_j l_j |alpha_j| / cos(max |alpha_N|)``, does not clear the samples."""
    from ._sample_loops import event_bounds

    p, n = run.params, run.links
    if not y.size:
        return None
    alpha = y[:, :n]
    top, top_n, reach = event_bounds(p, np.ascontiguousarray(y, dtype=float))
    if not (math.isfinite(top) and math.isfinite(reach)):
        return None  # a non-finite state is the other checks' (non_finite, overflow)
    with np.errstate(all="ignore"):
        if run.problem.off_blade:
            half = 0.5 * float(p[9])
            lengths = p[_physics.HEADER:_physics.HEADER + n]
            if c is None and not (top_n < 1.5 and reach / math.cos(top_n) <= half):
                c = (np.sin(alpha) @ lengths) / np.cos(alpha[:, n - 1])
            bound = half * (1.0 + EVENT_STRAY)
            reach_c = None if c is None else np.abs(c)
            if reach_c is not None and not reach_c.max() <= bound:
                k = int(np.argmax(~(reach_c <= bound)))
                return (f"integration failed: at t = {float(t[k]):.6g} s the contact is past "
                        f"the blade's end (|c| = {abs(float(c[k])):.9g} m, "
                        f"{abs(float(c[k])) - half:.3g} m past l3/2 = {half:.6g} m) where no "
                        "event was located: it left the blade and came back within "
                        "one step (a graze the step jumped over); allowed: a smaller rtol "
                        f"(this run's {run.rtol:g}) or a max_step")
        amax = run.alpha_max
        if math.isfinite(amax) and not top <= amax * (1.0 + EVENT_STRAY):
            big = np.abs(alpha).max(axis=1)
            k = int(np.argmax(~(big <= amax * (1.0 + EVENT_STRAY))))
            return (f"integration failed: at t = {float(t[k]):.6g} s a rotation is "
                    f"{float(big[k]):.6g} rad, beyond alpha_max = {amax:g} rad, where no event "
                    "was located (crossed and recrossed within one step); allowed: a smaller "
                    f"rtol (this run's {run.rtol:g}) or a max_step")
    return None


def _check_resolved(params, atol: float) -> None:
    """Refuse a cylinder speed below what the tolerance resolves (the friction load).

    The sliding speed of Eq. (33) is known to about ``2 sum(l_i) atol`` [m/s] (``atol`` on the
    angular velocities); the exact Coulomb law's switches at ``v_rel = 0`` need ``|v_p|``
    1000 times above that, a regularised law's band ``eps |v_p|`` 100 times. Below, the run's
    stick and slip are decided by rounding and the tolerance, not by the physics.
    """
    if int(params[1]) != _physics.FRICTION:
        return
    n = int(params[0])
    res = 2.0 * float(np.sum(params[_physics.HEADER:_physics.HEADER + n])) * atol
    coulomb = int(params[8]) == _physics.COULOMB
    if coulomb:
        if abs(params[6]) < 1000.0 * res:
            # a bound beyond any v_p the column takes (1e15 m/s) is no choice: atol's alone
            larger = (f"|v_p| >= {1000.0 * res:.3g} m/s, or " if 1000.0 * res <= MAGNITUDE[1]
                      else "")
            raise ParameterError(
                f"v_p = {params[6]:g} m/s is below what atol = {atol:g} resolves: the sliding "
                f"speed (Eq. (33)) is known to about 2 sum(l_i) atol = {res:.3g} m/s; allowed: "
                f"{larger}a smaller atol (>= 1e-100)")
        return
    band = params[7] * abs(params[6])
    if band < 100.0 * res:
        larger = (f"eps |v_p| >= {100.0 * res:.3g} m/s (a larger eps or |v_p|), or "
                  if 100.0 * res <= MAGNITUDE[1] else "")
        raise ParameterError(
            f"the friction band eps |v_p| (eps = {params[7]:g}, v_p = {params[6]:g} m/s) = "
            f"{band:.3g} m/s is below what atol = {atol:g} resolves: the sliding speed (Eq. "
            f"(33)) is known to about 2 sum(l_i) atol = {res:.3g} m/s; allowed: {larger}a "
            "smaller atol (>= 1e-100)")


def default_method(load) -> str:
    """The default integrator for a load.

    Parameters
    ----------
    load : Load or FrictionReut
        The load.

    Returns
    -------
    str
        ``"rodas5p"`` for the regularised friction load (stiff inside its band, Sect. 3),
        ``"dopri5"`` for the ideal loads and for the exact Coulomb law (whose modes are not
        stiff).
    """
    from .loads import AnyLoad

    if not (isinstance(load, AnyLoad) or isinstance(load, type) and issubclass(load, AnyLoad)):
        _check_load(load)  # its message: what a load is
    law = getattr(load, "law", None)
    if load.name == "friction" and law != "coulomb":
        return "rodas5p"
    return "dopri5"


def default_grid(t_end: float) -> np.ndarray:
    """The internal uniform grid: step ``min(1e-3 s, t_end / 2000)``, at most 200 001 points;
    ``t_end`` [s] as :func:`simulate` allows it."""
    return _grid(real("t_end", t_end, "s", "positive", (1e-15, 1e15))).copy()


@functools.lru_cache(maxsize=8)
def _grid(t_end: float) -> np.ndarray:
    """:func:`default_grid`, computed once for each ``t_end`` (a sweep's points share it)."""
    n = int(min(200_001, max(2001, math.ceil(t_end / 1e-3) + 1)))
    return np.linspace(0.0, t_end, n)


def simulate(column, load, alpha0, omega0=None, t_end: float = 10.0, t_eval=None,
             rtol: float = 1e-8, atol: float = 1e-10, *, method: str | Integrator | None = None,
             first_step: float | None = None, max_step: float = math.inf,
             max_steps: int = 100_000_000, alpha_max: float = math.pi,
             steady_fraction: float = 0.25, tolerance: float = 0.05,
             strict: bool = False) -> Trajectory:
    """Simulate the nonlinear motion of the column under a load.

    Parameters
    ----------
    column : Column or Chain
        The structure: the two-link column, or an N-link chain (the friction load also needs
        the rig's ``v_p``, ``mu_d``, ``eps``, from the load or the column).
    load : Load or FrictionReut
        ``Dead(P)``, ``Ziegler(P)``, ``Contact(P)``, ``Reut(P)`` at constant ``P`` [N], or
        ``FrictionReut(P0=...)`` / ``FrictionReut(R=...)``.
    alpha0 : sequence of float
        Initial rotations ``(alpha1, .., alphaN)`` [rad], one per link.
    omega0 : sequence of float, optional
        Initial angular velocities [rad/s], one per link. Default at rest.
    t_end : float, optional
        Final time [s], > 0. Default 10 s.
    t_eval : array_like, optional
        Output times, increasing, in ``[0, t_end]`` [s] (a last time beyond ``t_end`` by
        rounding only, 1e-12 relative, is taken as ``t_end``). Default: the internal uniform
        grid (:func:`default_grid`, 1 ms for runs up to 200 s).
    rtol, atol : float, optional
        Relative (in ``[2.2e-14, 1)``) and absolute (1e-100 to 1e15, in the state's units)
        tolerances of the error control, as in scipy. Defaults 1e-8 and 1e-10.
    method : str or Integrator, optional
        The integrator (:mod:`reut.integrate`): ``"dopri5"`` (compiled explicit
        Dormand-Prince), ``"rodas5p"``, ``"rodas4"`` (compiled Rosenbrock methods with the
        analytic Jacobian),
        ``"rk23"``, or ``"scipy-<method>"`` for ``scipy.integrate.solve_ivp`` on a Python
        right-hand side (``"scipy-DOP853"``, ``"scipy-Radau"``, ...; slow, for cross-checks).
        Default (None): ``"rodas5p"`` for the regularised friction load (stiff in its band),
        ``"dopri5"`` otherwise; the exact ``"coulomb"`` law is integrated by the stick-slip
        driver (:mod:`reut.stickslip`) with an explicit tableau (``"dopri5"`` or ``"rk23"``).
    first_step : float, optional
        Initial step [s]; default scipy's heuristic.
    max_step : float, optional
        Largest step [s], > 0; default ``inf`` (none).
    max_steps : int, optional
        Largest number of accepted steps before the run is reported as failed, 1 to 1e12.
        Default 1e8.
    alpha_max : float, optional
        The run stops, ``diverged``, when ``|alpha1|`` or ``|alpha2|`` reaches it [rad].
        Default pi (the bars would fold back through the clamp).
    steady_fraction, tolerance : float, optional
        Outcome classification settings (:func:`reut.results.classify_outcome`).
    strict : bool, optional
        Raise :class:`IntegrationError` instead of returning an ``integration_failed``
        trajectory. Default False.

    Returns
    -------
    Trajectory
        The sampled motion, its outcome and the integrator's statistics.

    Raises
    ------
    ParameterError
        On a bad input (named, with its value and what is allowed), on missing friction
        parameters, or on an initial state already off the blade or beyond ``alpha_max``.
    IntegrationError
        With ``strict=True``, when the integration fails.
    """
    run = prepare(column, load, alpha0, omega0, t_end, t_eval, rtol, atol, method=method,
                  first_step=first_step, max_step=max_step, max_steps=max_steps,
                  alpha_max=alpha_max, steady_fraction=steady_fraction, tolerance=tolerance,
                  strict=strict)
    _warn_unused(run.load)
    raw = integrated(run)
    _check_start(run, raw)
    lenient = dataclasses.replace(run, strict=False)  # a missed event is integrated again
    tr = finish(lenient, raw)
    if tr.failure == "event_missed":
        finer = finer_run(run)
        if finer is not None:
            raw = integrated(finer)
            _check_start(finer, raw)
            return finish(finer, raw)
    if run.strict and tr.outcome == "integration_failed":
        raise IntegrationError(tr.message)
    return tr


def integrated(run: _Run):
    """The integrator's raw solution of a prepared run (:func:`prepare`)."""
    return run.integrator.integrate(run.problem, run.t_all, rtol=run.rtol, atol=run.atol,
                                    first_step=run.first_step, max_step=run.max_step,
                                    max_steps=run.max_steps)


def finer_run(run: _Run) -> _Run | None:
    """The run again with steps no longer than the classification grid's spacing (1 ms up to
    200 s), where its samples show an event that its steps jumped over (``event_missed``,
    :func:`_events_kept`); None where its steps are that short already (the failure stands).

    An event crossed and recrossed inside one step is not seen at the step's ends; with the
    steps as short as the samples, a crossing the samples show falls across a step's end.
    The rig under the Reut load at 7.095 N, 60 s from (0.3, 0.1) rad: its contact passed the
    blade's end by 9.6 um inside a step at 5.94 s, unseen (the dopri5 run went on and left
    the blade later); with 1-ms steps it leaves at 5.939322 s, as at rtol 1e-10."""
    spacing = float(run.grid[1] - run.grid[0]) if run.grid.size > 1 else math.inf
    if not run.max_step > spacing:
        return None
    return dataclasses.replace(run, max_step=spacing)


def _check_start(run: _Run, raw=None) -> None:
    """Refuse, as bad input, an initial state at which the equations of motion overflow (e.g.
    ``omega0 = 1e300`` rad/s, whose centripetal terms are beyond double precision), rather
    than report a numerical failure of the integrator. Given the run's ``raw`` solution, only
    when it failed on its first step (so that no other run pays for the check)."""
    if raw is not None and not (raw.status == "non_finite" and raw.n_steps == 0):
        return
    p, y0, n = run.params, run.problem.y0, run.links
    f = np.zeros(2 * n)
    with np.errstate(all="ignore"):
        _physics.rhs(p, y0.copy(), f, np.zeros(_physics.workspace_size(n)))
    if not np.all(np.isfinite(f)):
        raise ParameterError(
            f"alpha0 = {tuple(float(x) for x in y0[:n])!r} rad, omega0 = "
            f"{tuple(float(x) for x in y0[n:])!r} rad/s: the accelerations at the start are not "
            "finite (the inertial or load terms overflow double precision); allowed: an "
            "initial state at which the equations of motion are finite, e.g. |omega0| well "
            "below 1e150 rad/s")


@dataclass(frozen=True)
class _Run:
    """A validated run, ready for its integrator (:func:`prepare`), and what :func:`finish`
    needs to turn the integrator's raw solution into a :class:`Trajectory`."""

    column: object
    load: object
    links: int
    params: np.ndarray
    problem: Problem
    integrator: Integrator
    grid: np.ndarray
    user: np.ndarray
    t_all: np.ndarray
    own_grid: bool
    period: float | None
    alpha_max: float
    steady_fraction: float
    tolerance: float
    strict: bool
    rtol: float
    atol: float
    first_step: float | None
    max_step: float
    max_steps: int


def prepare(column, load, alpha0, omega0=None, t_end: float = 10.0, t_eval=None,
            rtol: float = 1e-8, atol: float = 1e-10, *, method=None, first_step=None,
            max_step: float = math.inf, max_steps: int = 100_000_000,
            alpha_max: float = math.pi, steady_fraction: float = 0.25,
            tolerance: float = 0.05, strict: bool = False) -> _Run:
    """Validate the arguments of :func:`simulate` (the same, with the same errors) and return
    the run, ready for its integrator: the first half of :func:`simulate`, for the sweeps'
    batch drivers (:mod:`reut.sweep`)."""
    chain = as_chain(column)
    _check_load(load)
    n = chain.links
    a0 = _values("alpha0", alpha0, "rad", n)
    w0 = _values("omega0", (0.0,) * n if omega0 is None else omega0, "rad/s", n)
    t_end = real("t_end", t_end, "s", "positive", (1e-15, 1e15))
    if not isinstance(strict, bool | np.bool_):
        raise ParameterError(f"strict = {strict!r} is not a bool; allowed: True or False")
    rtol = checked_rtol(rtol)
    atol = checked_atol(atol)
    if first_step is not None:
        first_step = real("first_step", first_step, "s", "positive")
    max_step = _max_step(max_step)
    if (isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer)
            or not 1 <= max_steps <= MAX_STEPS):
        what = ("is out of range" if isinstance(max_steps, int | np.integer)
                and not isinstance(max_steps, bool) else "is not an integer")
        raise ParameterError(f"max_steps = {_brief(max_steps)} {what}; allowed: an integer "
                             f"from 1 to {MAX_STEPS:.0e} [-]")
    alpha_max = real("alpha_max", alpha_max, "rad", "positive")
    steady_fraction, tolerance, _ = classification_settings(steady_fraction, tolerance)
    if method is None:
        method = default_method(load)
    integrator = get_integrator(method)
    if getattr(load, "law", None) == "coulomb":
        check_coulomb_method(integrator)
        if rtol > COULOMB_RTOL:
            raise ParameterError(
                f"rtol = {rtol:g} is too loose for the exact Coulomb law: its switches are "
                "located on the dense output of steps that this tolerance makes too long (a "
                "stick force past mu_s R, a slip the wrong way, a step that shrinks forever); "
                f"allowed: rtol <= {COULOMB_RTOL:g}")

    grid = default_grid(t_end)
    if t_eval is None:
        user = grid
    else:
        try:
            raw = np.asarray(t_eval)
            # numbers only: numpy would read "0.1" as a time (alpha0 refuses it), True as 1 s
            user = (np.array(raw, dtype=float) if raw.dtype.kind in "iuf" and raw.ndim == 1
                    else None)  # a grid of times is one row, not a table
        except (TypeError, ValueError, OverflowError):
            user = None
        if user is not None and user.size and t_end < user[-1] <= t_end * (1 + 1e-12):
            user[-1] = t_end  # e.g. numpy.arange overshooting t_end by rounding
        if (user is None or user.size == 0 or not np.all(np.isfinite(user))
                or np.any(np.diff(user) <= 0) or user[0] < 0 or user[-1] > t_end):
            raise ParameterError(
                f"t_eval = {_brief(t_eval)} is not an increasing array of times in [0, t_end = "
                f"{t_end:g}] s; allowed: e.g. numpy.linspace(0, t_end, 1001) [s]"
            )

    _check_reachable(chain, integrator, t_end, int(max_steps),
                     implicit_allowed=getattr(load, "law", None) != "coulomb")
    if t_end / max_step > int(max_steps):  # every method: no step is longer than max_step
        raise ParameterError(
            f"max_step = {max_step:g} s: t_end = {t_end:g} s would take at least "
            f"{t_end / max_step:.3g} steps, more than max_steps = {int(max_steps):g}; allowed: "
            f"max_step >= {t_end / int(max_steps):.3g} s, or a larger max_steps")
    period = derived(chain, "natural_period", natural_period)  # [s], or None
    _warn_long(period, integrator, t_end, int(max_steps))
    params = pack(column, load)  # validates the friction rig
    _check_resolved(params, atol)
    _warn_stiff_band(chain, integrator, params, a0, t_end, int(max_steps))
    if max(abs(x) for x in a0) >= alpha_max:
        raise ParameterError(f"alpha0 = {a0!r} rad reaches alpha_max = {alpha_max:g} rad; "
                             "allowed: |alpha| < alpha_max")
    c0 = float(_physics.contact_distance(params, a0))
    check_blade(chain, load)
    if load.on_blade and not abs(c0) < 0.5 * chain.blade_length:
        raise ParameterError(
            f"alpha0 = {a0!r} rad puts the contact point off the blade (|c| = {abs(c0):.4g} m "
            f">= l3/2 = {0.5 * chain.blade_length:.4g} m); allowed: |c| < l3/2, Eq. (2)"
        )

    t_all = user if t_eval is None else np.union1d(user, grid)
    problem = Problem(params=params, y0=np.array(a0 + w0), t_end=t_end,
                      off_blade=bool(load.on_blade), alpha_max=alpha_max)
    return _Run(column=column, load=load, links=n, params=params, problem=problem,
                integrator=integrator, grid=grid, user=user, t_all=t_all,
                own_grid=t_eval is None, period=period, alpha_max=alpha_max,
                steady_fraction=steady_fraction, tolerance=tolerance, strict=strict,
                rtol=rtol, atol=atol, first_step=first_step, max_step=max_step,
                max_steps=int(max_steps))


def _observed(run: _Run, y: np.ndarray, force) -> dict[str, np.ndarray]:
    """The derived quantities of :func:`reut.system.observables` at the samples ``y`` (the
    state, one row per sample), the load's magnitude ``force`` [N] where the integrator gave
    it: for a compiled integrator by :func:`compiled_observables` where its kernel module
    exists (N <= 4 and a cache folder), else with numpy."""
    from .integrate import CompiledMethod

    if isinstance(run.integrator, CompiledMethod):
        out = compiled_observables(run.params, y, force)
        if out is not None:
            return out
    n = run.links
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is checked by finish
        return observables(run.params, y[:, :n].T, y[:, n:].T, P=force)


def compiled_observables(params: np.ndarray, y: np.ndarray,
                         force: np.ndarray | None = None) -> dict[str, np.ndarray] | None:
    """The quantities of :data:`reut.system.SAMPLE_NAMES` at the samples ``y`` by the compiled
    loop of the kernel module of ``params``' kind (:func:`reut._codegen.trace_observables`:
    the operations of :func:`reut.system.observables`, in about half its time); None where
    that kind has no kernel module.

    Parameters
    ----------
    params : ndarray
        Parameter vector (:func:`reut.system.pack`).
    y : ndarray, shape (n, 2N)
        The state at each sample [rad, rad/s].
    force : ndarray, shape (n,), optional
        The load's magnitude at the samples [N] where the integrator gives it (the exact
        Coulomb law); default :func:`reut._physics.load_value`.

    Returns
    -------
    dict or None
        Name -> values at the samples (P [N], v_rel [m/s], c [m], head_x, head_y [m], power
        [W], energy [J]).
    """
    from . import _codegen

    kern = _codegen.specialised_kernels(params)
    if kern is None:
        return None
    y = np.ascontiguousarray(y, dtype=float)
    out = np.empty((len(SAMPLE_NAMES), y.shape[0]))
    if force is None:
        fn, args = kern.observe, (params, y, y.shape[0], out)
    else:
        fn = kern.observe_given
        args = (params, y, y.shape[0], np.ascontiguousarray(force, dtype=float), out)
    _run_loop(fn, *args)
    return dict(zip(SAMPLE_NAMES, out, strict=True))


def _load_and_speed(run: _Run, y: np.ndarray, kern=None) -> tuple[np.ndarray, np.ndarray]:
    """The load's magnitude [N] and the sliding speed [m/s] at the samples ``y`` (the state,
    one row per sample): the compiled loop ``observe_only`` of the run's kernel module
    (``kern``, where the caller has it; one sine a sample of the five of every derived
    quantity), else with the other derived quantities (:func:`_observed`)."""
    from . import _codegen
    from .integrate import CompiledMethod

    if kern is None and isinstance(run.integrator, CompiledMethod):
        kern = _codegen.specialised_kernels(run.params)
    if kern is None:
        obs = _observed(run, y, None)
        return obs["P"], obs["v_rel"]
    y = np.ascontiguousarray(y, dtype=float)
    out = np.empty((len(_codegen.LOAD_SAMPLES), y.shape[0]))
    _run_loop(kern.observe_only, run.params, y, y.shape[0], out)
    return out[0], out[1]


def _run_loop(fn, *args) -> None:
    """Call the compiled loop ``fn``; its first call loads (or compiles) it, interrupts held
    back meanwhile."""
    from .integrate import _loading

    if fn in _OBSERVE_LOADED:
        fn(*args)
    else:
        _loading(fn, *args)
        _OBSERVE_LOADED.add(fn)


#: The compiled loops of :func:`compiled_observables` already loaded in this process.
_OBSERVE_LOADED: set = set()


def _with_final(run: _Run, raw, times: np.ndarray):
    """The samples of ``raw`` at ``times`` (and the stopping point of a run that ended early):
    ``(t, y, mode, load)``, the last two None unless the integrator returned them."""
    mode, force = raw.mode, raw.load
    if run.own_grid:  # one grid for output and classification
        t, y = raw.t, raw.y
    else:
        mask = np.isin(raw.t, times)
        t, y = raw.t[mask], raw.y[mask]
        if mode is not None:
            mode, force = mode[mask], force[mask]
    if raw.status != "completed" and (t.size == 0 or raw.t_final > t[-1]):
        t = np.append(t, raw.t_final)
        y = np.vstack([y, raw.y_final[None, :]])
        if mode is not None:
            mode = np.append(mode, raw.mode_final)
            force = np.append(force, raw.load_final)
    return t, y, mode, force


def _broken(run: _Run, t: np.ndarray, y: np.ndarray, mode, force, v_rel=None, c=None):
    """Why the samples are not the model's motion, ``(message, failure)``, else None: an
    event the run did not stop at (:func:`_events_kept`, ``event_missed``), then the exact
    Coulomb law broken (:func:`_coulomb_kept`, ``switch_missed``)."""
    why = _events_kept(run, t, y, c)
    if why is not None:
        return why, "event_missed"
    why = _coulomb_kept(run, t, y, mode, force, v_rel)
    return None if why is None else (why, "switch_missed")


def _outcome(run: _Run, raw, tc: np.ndarray, yc: np.ndarray, head,
             broken: tuple[str, str] | None = None) -> Outcome:
    """The outcome of a run from its classification samples ``tc`` [s], ``yc`` (the state)
    and the head's transverse position ``head`` [m] there (an array, or a function of a slice
    of them: :func:`reut.results.classified_motion`); IntegrationError for a failed strict
    run. ``broken``: why the samples are not the model's motion and the failure's kind
    (:func:`_broken`), a failure."""
    n = run.links
    second = yc[:, 1] if n > 1 else yc[:, 0]
    if broken is not None:
        outcome = Outcome("integration_failed", broken[0], failure=broken[1])
    elif raw.status != "completed":  # classify_outcome, less the checks of its inputs
        outcome = stopped_outcome(raw.status, raw.t_final, run.alpha_max, run.max_steps)
    else:
        outcome = classified_motion(tc, [yc[:, 0], second, *(yc[:, i] for i in range(2, n))],
                                    head, raw.t_final, run.alpha_max, run.steady_fraction,
                                    run.tolerance, REST_AMPLITUDE, run.period)
        if outcome.outcome == "decay":
            outcome = _decay_checked(run, tc, yc, outcome)
    if run.strict and outcome.outcome == "integration_failed":
        raise IntegrationError(outcome.message)
    return outcome


def _decay_checked(run: _Run, tc: np.ndarray, yc: np.ndarray, outcome: Outcome) -> Outcome:
    """A ``decay`` towards the straight state where the straight state flutters at the run's
    load (its linearisation: :func:`reut.stability.straight_regime`) is no decay: the motion
    cannot come to rest there, and the run is ``transient``. Where it diverges, a buckled rest
    state may end the decay (a lightly damped column under a dead load swings across the
    straight state between its two wells before it settles in one: review of the change), and
    a run that starts exactly on the straight state stays there: both are kept.

    Two cases the amplitude's windows alone cannot tell from a decay (review as a new user):
    a run that settles slowly onto a smaller cycle (the rig under the Reut load at 5.6 N,
    above its Hopf point 5.547 N, from the 5.7 N cycle: 0.31, 0.27, 0.25, 0.23 rad over four
    5-s windows, "decaying towards rest", on a cycle of 0.19 rad after 120 s); and a motion
    below the amplitude at rest that grows from the unstable straight state (5.8 N from 1e-10
    rad: "at rest" at 5.8e-10 rad, grown fivefold). The decay is towards the straight state
    where the range of every rotation over the last window reaches to within the amplitude at
    rest (1e-6 rad) of 0; a decay towards another rest state (a buckled one: the range does not
    reach 0) is kept. Where the damping is too light for the regime rule, the decay is kept."""
    from .errors import ConvergenceError
    from .stability import linearised, straight_regime

    n = run.links
    k0 = int(np.searchsorted(tc, tc[-1] - run.steady_fraction * (tc[-1] - tc[0])))
    last = yc[k0:, :n]
    lo, hi = last.min(axis=0), last.max(axis=0)
    if not np.all((lo <= REST_AMPLITUDE) & (hi >= -REST_AMPLITUDE)):
        return outcome  # towards another rest state
    lin, P = linearised(run.column, run.load)
    try:
        regime = straight_regime(run.column, lin, float(P))
    except ConvergenceError:
        return outcome
    if regime != "flutter" or not (np.any(lo != 0.0) or np.any(hi != 0.0)):
        # stable; or divergence: a buckled rest state may end the decay (a dead load's light
        # damping swings across the straight state between two wells before it settles in
        # one); or exactly on the straight state, which no run leaves
        return outcome
    amp = 0.5 * float(np.max(hi - lo))
    span = tc[-1] - tc[k0]
    name = {"reut": "Reut", "ziegler": "Ziegler"}.get(lin, lin)
    why = (f"the straight state is unstable at this load ({regime} of the linearised {name} "
           f"load at {P:.6g} N)")
    if amp <= REST_AMPLITUDE:
        return Outcome("transient", f"near the straight state (amplitude {amp:.3g} rad over "
                       f"the last {span:.4g} s), but {why}: a motion this small grows from it, "
                       "slowly at first; start from a larger alpha0 or run longer to classify")
    return Outcome("transient", f"not decaying to rest: the amplitude fell (to {amp:.4g} rad "
                   f"over the last {span:.4g} s), but {why}: the motion is settling on another "
                   "state (a smaller cycle, most likely); run longer to classify")


def finish(run: _Run, raw) -> Trajectory:
    """The :class:`Trajectory` of a prepared run from its integrator's raw solution
    (:class:`reut.integrate.RawSolution`): the samples, the derived quantities and the
    classified outcome; the second half of :func:`simulate`."""
    column, load, params, n = run.column, run.load, run.params, run.links
    strict, integrator = run.strict, run.integrator

    t, y, mode, force = _with_final(run, raw, run.user)
    alpha, omega = y[:, :n], y[:, n:]
    obs = _observed(run, y, force)
    contact = None
    if run.own_grid:  # the output grid is the classification grid
        tc, yc, head_c = t, y, obs["head_y"]
    else:
        tc, yc, mode_c, force_c = _with_final(run, raw, run.grid)
        _, head_c = _physics.head_position(params, yc[:, :n].T)
        if load.name == "friction":  # its statistics there too, as the outcome's
            contact = _contact_on(run, raw, tc, yc, mode_c, force_c)
    outcome = _outcome(run, raw, tc, yc, head_c,
                       _broken(run, t, y, mode, force, obs["v_rel"], obs["c"]))

    with np.errstate(over="ignore", invalid="ignore"):
        if mode is None:
            mode = contact_mode(params, obs["v_rel"])
        load_info = load.describe(column)
        series = {k: obs[k] for k in ("P", "v_rel", "c", "head_x", "head_y", "power",
                                      "energy")}
        # every value finite where the sum is (a NaN or inf carries through it; a sum that
        # overflows is looked at value by value): one pass, no array of flags
        finite = {name: math.isfinite(np.asarray(arr, dtype=float).sum())
                  for name, arr in series.items()}
    for name, arr in series.items():
        if finite[name] or outcome.outcome == "integration_failed":  # the first cause said
            continue
        bad = ~np.isfinite(np.asarray(arr, dtype=float))
        if np.any(bad):  # never a silent NaN or inf: the run counts as failed
            outcome = Outcome(
                "integration_failed",
                f"integration failed: the derived quantity {name} is not finite at t = "
                f"{t[np.argmax(bad)]:.6g} s (overflow: the load or the state is beyond what "
                "double precision represents)", failure="overflow",
            )
            if strict:
                raise IntegrationError(outcome.message)
            break
    arrays = {"t": t, "alpha": alpha, "omega": omega, "slip": mode != 0, "mode": mode,
              **series}
    for name, arr in arrays.items():  # this run's own arrays: handed over, not copied
        arrays[name] = arr = np.array(arr) if not isinstance(arr, np.ndarray) else arr
        arr.flags.writeable = False
    return Trajectory(
        **arrays,
        outcome=outcome.outcome, message=outcome.message,
        amplitude_alpha1=outcome.amplitude_alpha1, amplitude_alpha2=outcome.amplitude_alpha2,
        amplitude_head_y=outcome.amplitude_head_y, period=outcome.period,
        off_blade_time=outcome.off_blade_time, final_time=raw.t_final,
        final_state=tuple(float(x) for x in raw.y_final), n_steps=raw.n_steps,
        n_rejected=raw.n_rejected, n_rhs=raw.n_rhs, n_band=raw.n_band,
        solve_seconds=raw.seconds, method=method_name(integrator), load=load_info,
        n_switches=raw.n_switches, stick_time=raw.stick_time, structure=column,
        amplitudes=outcome.amplitudes[:n] if outcome.amplitudes is not None else None,
        failure=outcome.failure, contact=contact,
    )


def _contact_on(run: _Run, raw, t: np.ndarray, y: np.ndarray, mode, force) -> dict:
    """The contact's statistics over the samples ``t``, ``y`` (the classification grid) of a
    friction run, ``mode`` and ``force`` where its integrator gave them (the exact law), as
    :class:`reut.results.Trajectory` computes them over its own samples."""
    if force is None:
        force, v_rel = _load_and_speed(run, y)
        with np.errstate(over="ignore", invalid="ignore"):
            mode = contact_mode(run.params, v_rel)
    return {"stick_fraction": stick_fraction_of(t, mode, raw.t_final, raw.stick_time),
            "switches": switches_of(mode, raw.n_switches),
            "friction_load_mean": load_mean_of(t, force),
            "friction_load_median": load_median_of(force)}


#: Below this magnitude for every parameter of the packed vector, every value of the state
#: [rad, rad/s] and of the load [N] at the samples, the derived quantities of a run
#: (:data:`reut.system.SAMPLE_NAMES`) are finite: they are sums of products of at most a few
#: of those values and of sines and cosines, the contact distance divided by the cosine of
#: an angle (never 0 for a double), the friction coefficient clipped before its division, so
#: that none comes near 1e308 (a test evaluates them all at this bound). :func:`summarise`
#: then skips them; beyond it, or with a NaN, it computes them all, as :func:`finish` does.
SUMMARY_BOUND = 1e15


def _within(x: np.ndarray, bound: float) -> bool:
    """Whether every value of ``x`` is at most ``bound`` in magnitude (False with a NaN)."""
    return bool(x.size == 0 or (x.max() <= bound and -x.min() <= bound))


def summarise(run: _Run, raw) -> dict:
    """What a sweep keeps of a run (:func:`reut.sweep.run_points`): the figures of the
    :class:`Trajectory` that :func:`finish` would make of it, the same values, without its
    arrays.

    The outcome, its figures and the contact's statistics come from the samples as in
    :func:`finish`, but the derived quantities are not computed at every sample: the load and
    the sliding speed only (one sine a sample of the five, by the compiled loop
    ``observe_only``), and the head's position over the last window of the classification
    alone. Where a value is beyond :data:`SUMMARY_BOUND` (the derived quantities might then
    overflow, which makes the run ``integration_failed``), where the run has its own output
    times, or where no compiled loop exists (N > 4, or no cache folder), the summary is that
    of :func:`finish`'s Trajectory.

    Parameters
    ----------
    run : _Run
        The prepared run (:func:`prepare`).
    raw : RawSolution
        Its integrator's solution.

    Returns
    -------
    dict
        ``outcome``, ``failure``, ``amplitudes`` (every link's [rad], or None),
        ``amplitude_head_y`` [m], ``period`` [s], ``off_blade_time`` [s], ``final_time`` [s],
        ``final_state`` (None for a failed run), ``n_steps``, ``n_rejected``, ``n_rhs`` and,
        for the friction load, ``stick_fraction`` [-], ``switches``,
        ``friction_load_mean`` and ``friction_load_median`` [N] (None otherwise, and for a
        failed run), as the Trajectory's attributes of those names.
    """
    from . import _codegen
    from .integrate import CompiledMethod

    params, n = run.params, run.links
    kern = (_codegen.specialised_kernels(params)
            if run.own_grid and isinstance(run.integrator, CompiledMethod) else None)
    if kern is None:
        return summary_of(finish(run, raw))
    t, y, mode, force = _with_final(run, raw, run.user)
    y = np.ascontiguousarray(y, dtype=float)
    v_rel = None
    if force is None:  # the load and the sliding speed: one compiled loop
        force, v_rel = _load_and_speed(run, y, kern)
    if not (_within(params, SUMMARY_BOUND) and _within(y, SUMMARY_BOUND)
            and _within(force, SUMMARY_BOUND)
            and (v_rel is None or _within(v_rel, SUMMARY_BOUND))):
        return summary_of(finish(run, raw))
    if mode is None:
        with np.errstate(over="ignore", invalid="ignore"):
            mode = contact_mode(params, v_rel)

    def head(window: slice) -> np.ndarray:
        """The head's transverse position [m] over ``window``: the operations of
        :func:`finish`'s loop, in a loop of their own."""
        part = y[window]
        out = np.empty((1, part.shape[0]))
        _run_loop(kern.observe_head, params, part, part.shape[0], out)
        return out[0]

    outcome = _outcome(run, raw, t, y, head, _broken(run, t, y, mode, force))
    failed = outcome.outcome == "integration_failed"
    stats = run.load.name == "friction" and not failed  # Trajectory.friction's rule
    return {
        "outcome": outcome.outcome, "failure": outcome.failure,
        "amplitudes": outcome.amplitudes[:n] if outcome.amplitudes is not None else None,
        "amplitude_head_y": outcome.amplitude_head_y, "period": outcome.period,
        "off_blade_time": outcome.off_blade_time, "final_time": raw.t_final,
        "final_state": None if failed else tuple(float(x) for x in raw.y_final),
        "n_steps": raw.n_steps, "n_rejected": raw.n_rejected, "n_rhs": raw.n_rhs,
        "stick_fraction": (stick_fraction_of(t, mode, raw.t_final, raw.stick_time)
                           if stats else None),
        "switches": switches_of(mode, raw.n_switches) if stats else None,
        "friction_load_mean": load_mean_of(t, force) if stats else None,
        "friction_load_median": load_median_of(force) if stats else None,
    }


def summary_of(tr: Trajectory) -> dict:
    """The figures of :func:`summarise` from a Trajectory."""
    return {
        "outcome": tr.outcome, "failure": tr.failure, "amplitudes": tr.amplitudes,
        "amplitude_head_y": tr.amplitude_head_y, "period": tr.period,
        "off_blade_time": tr.off_blade_time, "final_time": tr.final_time,
        "final_state": None if tr.failed else tr.final_state,
        "n_steps": tr.n_steps, "n_rejected": tr.n_rejected, "n_rhs": tr.n_rhs,
        "stick_fraction": tr.stick_fraction, "switches": tr.switches,
        "friction_load_mean": tr.friction_load_mean,
        "friction_load_median": tr.friction_load_median,
    }

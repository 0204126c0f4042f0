"""One entry point for the nonlinear dynamics: :func:`simulate`.

``simulate(column, load, alpha0, ...)`` integrates (nonlinearazzo) (:mod:`reut.dynamics`) under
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

import math
import numbers

import numpy as np

from ._checks import real
from .dynamics import (
    elastic_energy,
    head_position,
    kinetic_energy,
    load_power,
    load_value,
    pack,
)
from .errors import IntegrationError, ParameterError
from .friction import FrictionReut, relative_velocity
from .integrate import Integrator, Problem, get_integrator
from .loads import Load, contact_distance
from .results import Outcome, Trajectory, _bounded, classification_settings, classify_outcome

__all__ = ["simulate", "default_grid"]

_MIN_RTOL = 100 * np.finfo(float).eps


def _pair(name: str, value, unit: str) -> tuple[float, float]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} = {value!r} is not a pair of finite numbers; allowed: "
                             f"(value1, value2) [{unit}]")
    return float(arr[0]), float(arr[1])


def _max_step(value) -> float:
    """``max_step``: a finite number > 0 [s], or ``inf`` (no limit, the default)."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return real("max_step", value, "s", "positive")


def default_grid(t_end: float) -> np.ndarray:
    """The internal uniform grid: step ``min(1e-3 s, t_end / 2000)``, at most 200 001 points."""
    n = int(min(200_001, max(2001, math.ceil(t_end / 1e-3) + 1)))
    return np.linspace(0.0, t_end, n)


def simulate(column, load, alpha0, omega0=(0.0, 0.0), t_end: float = 10.0, t_eval=None,
             rtol: float = 1e-8, atol: float = 1e-10, *, method: str | Integrator = "dopri5",
             first_step: float | None = None, max_step: float = math.inf,
             max_steps: int = 100_000_000, alpha_max: float = math.pi,
             steady_fraction: float = 0.25, tolerance: float = 0.05,
             strict: bool = False) -> Trajectory:
    """Simulate the nonlinear motion of the column under a load.

    Parameters
    ----------
    column : Column
        The column's parameters (the friction load also needs ``v_p``, ``mu_d``, ``eps``).
    load : Load or FrictionReut
        ``Dead(P)``, ``Ziegler(P)``, ``Contact(P)``, ``Reut(P)`` at constant ``P`` [N], or
        ``FrictionReut(P0=...)`` / ``FrictionReut(R=...)``.
    alpha0 : pair of float
        Initial rotations ``(alpha1, alpha2)`` [rad].
    omega0 : pair of float, optional
        Initial angular velocities [rad/s]. Default at rest.
    t_end : float, optional
        Final time [s], > 0. Default 10 s.
    t_eval : array_like, optional
        Output times, increasing, in ``[0, t_end]`` [s] (a last time beyond ``t_end`` by
        rounding only, 1e-12 relative, is taken as ``t_end``). Default: the internal uniform
        grid (:func:`default_grid`, 1 ms for runs up to 200 s).
    rtol, atol : float, optional
        Relative (in ``[2.2e-14, 1)``) and absolute (> 0, in the state's units) tolerances of
        the error control, as in scipy. Defaults 1e-8 and 1e-10.
    method : str or Integrator, optional
        The integrator (:mod:`reut.integrate`): ``"dopri5"`` (default, compiled), or
        ``"scipy-<method>"`` for ``scipy.integrate.solve_ivp`` on a Python right-hand side
        (``"scipy-DOP853"``, ``"scipy-Radau"``, ...; slow, for cross-checks).
    first_step : float, optional
        Initial step [s]; default scipy's heuristic.
    max_step : float, optional
        Largest step [s], > 0; default ``inf`` (none).
    max_steps : int, optional
        Largest number of accepted steps before the run is reported as failed. Default 1e8.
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
    from .column import Column

    if not isinstance(column, Column):
        raise ParameterError(f"column = {column!r} is not a Column; allowed: Column(...) or "
                             "Column.preset(name)")
    if not isinstance(load, Load | FrictionReut) or isinstance(load, type):
        raise ParameterError(
            f"load = {load!r} is not a load; allowed: Dead(P), Ziegler(P), Contact(P), Reut(P) "
            "from reut.loads or FrictionReut(P0=... | R=...) [N]"
        )
    a10, a20 = _pair("alpha0", alpha0, "rad")
    w10, w20 = _pair("omega0", omega0, "rad/s")
    t_end = real("t_end", t_end, "s", "positive")
    rtol = _bounded("rtol", rtol, "-", f"[{_MIN_RTOL:.3g}, 1) (100 machine epsilons or more)",
                    lambda x: _MIN_RTOL <= x < 1.0)
    atol = real("atol", atol, "rad, rad/s", "positive")
    if first_step is not None:
        first_step = real("first_step", first_step, "s", "positive")
    max_step = _max_step(max_step)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 1:
        raise ParameterError(f"max_steps = {max_steps!r} is out of range; allowed: an integer "
                             ">= 1 [-]")
    alpha_max = real("alpha_max", alpha_max, "rad", "positive")
    steady_fraction, tolerance, _ = classification_settings(steady_fraction, tolerance)
    integrator = get_integrator(method)

    grid = default_grid(t_end)
    if t_eval is None:
        user = grid
    else:
        try:
            user = np.array(t_eval, dtype=float).ravel()
        except (TypeError, ValueError):
            user = None
        if user is not None and user.size and t_end < user[-1] <= t_end * (1 + 1e-12):
            user[-1] = t_end  # e.g. numpy.arange overshooting t_end by rounding
        if (user is None or user.size == 0 or not np.all(np.isfinite(user))
                or np.any(np.diff(user) <= 0) or user[0] < 0 or user[-1] > t_end):
            raise ParameterError(
                f"t_eval = {t_eval!r} is not an increasing array of times in [0, t_end = "
                f"{t_end:g}] s; allowed: e.g. numpy.linspace(0, t_end, 1001) [s]"
            )

    params, code = pack(column, load)  # validates the friction rig
    if max(abs(a10), abs(a20)) >= alpha_max:
        raise ParameterError(f"alpha0 = ({a10!r}, {a20!r}) rad reaches alpha_max = "
                             f"{alpha_max:g} rad; allowed: |alpha| < alpha_max")
    c0 = float(contact_distance(column, a10, a20))
    if load.on_blade and not abs(c0) < 0.5 * column.l3:
        raise ParameterError(
            f"alpha0 = ({a10!r}, {a20!r}) rad puts the contact point off the blade "
            f"(|c| = {abs(c0):.4g} m >= l3/2 = {0.5 * column.l3:.4g} m); allowed: |c| < l3/2, "
            "Eq. (oca)"
        )

    t_all = user if t_eval is None else np.union1d(user, grid)
    problem = Problem(params=params, code=code, y0=np.array([a10, a20, w10, w20]),
                      t_end=t_end, off_blade=bool(load.on_blade), alpha_max=alpha_max)
    raw = integrator.integrate(problem, t_all, rtol=rtol, atol=atol, first_step=first_step,
                               max_step=max_step, max_steps=int(max_steps))

    def with_final(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if t_eval is None:  # one grid for output and classification
            t, y = raw.t, raw.y
        else:
            mask = np.isin(raw.t, times)
            t, y = raw.t[mask], raw.y[mask]
        if raw.status != "completed" and (t.size == 0 or raw.t_final > t[-1]):
            t = np.append(t, raw.t_final)
            y = np.vstack([y, raw.y_final[None, :]])
        return t, y

    tc, yc = with_final(grid)
    outcome = classify_outcome(tc, yc[:, 0], yc[:, 1], head_position(column, yc[:, 0],
                               yc[:, 1])[1], raw.status, raw.t_final, alpha_max=alpha_max,
                               steady_fraction=steady_fraction, tolerance=tolerance)
    if strict and outcome.outcome == "integration_failed":
        raise IntegrationError(outcome.message)

    t, y = with_final(user)
    a1, a2, w1, w2 = y.T
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is checked below
        P = load_value(column, load, a1, a2, w1, w2)
        if isinstance(load, FrictionReut):
            v_rel = relative_velocity(column, a1, a2, w1, w2)
            slip = np.abs(v_rel) >= column.eps * abs(column.v_p)
            load_info = {"load": load.name, "law": load.law, "P0": load.straight_load(column),
                         "R": load.normal_force(column)}
        else:  # no cylinder: the speed in the fixed frame
            v_rel = relative_velocity(column, a1, a2, w1, w2, v_p=0.0)
            slip = np.ones(t.size, dtype=bool)
            load_info = {"load": load.name, "P": load.P}
        hx, hy = head_position(column, a1, a2)
        derived = {
            "P": P, "v_rel": v_rel, "c": contact_distance(column, a1, a2), "head_x": hx,
            "head_y": hy, "power": load_power(column, load, a1, a2, w1, w2),
            "energy": kinetic_energy(column, a1, a2, w1, w2) + elastic_energy(column, a1, a2),
        }
    for name, arr in derived.items():
        bad = ~np.isfinite(np.asarray(arr, dtype=float))
        if np.any(bad):  # never a silent NaN or inf: the run counts as failed
            outcome = Outcome(
                "integration_failed",
                f"integration failed: the derived quantity {name} is not finite at t = "
                f"{t[np.argmax(bad)]:.6g} s (overflow: the load or the state is beyond what "
                "double precision represents)",
            )
            if strict:
                raise IntegrationError(outcome.message)
            break
    return Trajectory(
        t=t, alpha1=a1, alpha2=a2, omega1=w1, omega2=w2, slip=slip, **derived,
        outcome=outcome.outcome, message=outcome.message,
        amplitude_alpha1=outcome.amplitude_alpha1, amplitude_alpha2=outcome.amplitude_alpha2,
        amplitude_head_y=outcome.amplitude_head_y, period=outcome.period,
        off_blade_time=outcome.off_blade_time, final_time=raw.t_final,
        final_state=tuple(float(x) for x in raw.y_final), n_steps=raw.n_steps,
        n_rejected=raw.n_rejected, n_rhs=raw.n_rhs, n_band=raw.n_band,
        solve_seconds=raw.seconds, method=integrator.name, load=load_info,
    )

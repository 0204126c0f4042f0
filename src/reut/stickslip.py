"""Exact Coulomb friction on the moving cylinder: stick, slip and the switches between them.

The friction law ``"coulomb"`` of :class:`reut.friction.FrictionReut` (``--law coulomb``) is
Coulomb's law itself, not a regularisation of it: the contact of the blade with the cylinder
(Sect. 3) is in one of three modes, each a smooth system of ordinary differential equations,
and the integrator switches between them at events located on its dense output.

Modes
-----
``slip+`` / ``slip-`` (``mode = +1 / -1``)
    the contact slides, ``v_rel`` of Eq. (33) is positive / negative, and the friction load
    is the kinetic one, ``P = +- mu_d R``: the ideal Reut load at a constant magnitude
    (Table 1).
``stick`` (``mode = 0``)
    the blade's material point on the axis moves with the cylinder, ``v_rel = 0``; the
    friction load is the constraint force that keeps it so, ``d v_rel / dt = 0``
    (:func:`reut._physics.stick_force`: the equations of motion are affine in ``P``, so it is
    one division), as long as ``|P| < mu_s R``.

Switches
--------
* stick -> slip when the force needed to stick reaches the static limit, ``|P| = mu_s R``;
  the slip goes in the direction of ``P`` (where ``v_rel`` then moves: ``d v_rel/dt`` has the
  sign of ``P`` after the switch, because the contact force's own effect on ``v_rel`` is
  ``-G.M^-1.G < 0``);
* slip -> stick when ``v_rel`` reaches 0 and the force needed to stick there is below the
  static limit, ``|P| < mu_s R``; the state is then projected onto ``v_rel = 0``
  (:func:`reut._physics.project_stick`, the velocity jump of a tangential impulse at the
  contact, which moves the state by far less than the tolerance after a located switch);
* else, at ``v_rel = 0`` with ``|P| >= mu_s R``, a reversal: slip the other way.

Grazing switches. A slip phase that begins at ``v_rel = 0`` has no sign to lose at its first
point; if ``v_rel`` has not taken the phase's sign by the end of its first step (a grazing
stick -> slip switch, where ``|P|`` only touched ``mu_s R``), the phase ends there and the
rules above choose the next mode. No phase is shorter than one accepted step, so the contact
cannot chatter in place; every switch is counted (``Trajectory.switches``). A slip whose
``v_rel`` dips to 0 and back inside one step (both ends of the step on the phase's side) is
found where ``d v_rel/dt`` has turned from towards 0 at the step's start to away from it at
its end: the lowest point is searched on the dense output and, where it reaches 0, the switch
is searched before it (a dip of 0.3 ms inside a 4.5 ms step went unseen, and the contact slid
the wrong way). A stick force that reaches ``mu_s R`` and falls back inside one step is found
the same way, on the stick margin, whose slope along the stick field is a forward difference
at each end of the step (a slip of less than a millisecond at ``v_p = 1e-6`` m/s went
unseen). Two dips inside one step are taken as one, the first; where a missed switch shows in
the samples (a stick force past ``mu_s R``, a slip the wrong way, beyond the tolerance) the
run fails (``switch_missed``, below). A run that starts with ``|v_rel|`` within 64 roundings
of ``|v_p|`` starts at ``v_rel = 0``: the stick test chooses its mode (and a stick start is
projected onto ``v_rel = 0``), not the rounding's sign. In stick, each
accepted step is projected back onto ``v_rel = 0``, so the constraint holds to round-off at
the steps (and to the tolerance of the dense output between them), without drift.

Tolerance. The switches are found where a margin changes sign between the ends of a step;
a step long enough to hold two (a loose ``rtol``) jumps over them. ``rtol`` above
:data:`reut.simulate.COULOMB_RTOL` (1e-3) is refused, and a run whose samples break the law by
more than their dense output's error (a stick force past ``mu_s R``, a slip the wrong way) is
``integration_failed`` (``failure = "switch_missed"``), never another law's motion.

Assumptions (stated as sympy's ``CoulombKineticFriction`` states its own)
-------------------------------------------------------------------------
* Coulomb's law with a static coefficient ``mu_s >= mu_d`` (``mu_s`` defaults to ``mu_d``,
  the paper's choice): the friction force is ``mu_d R`` in magnitude while sliding, any value
  up to ``mu_s R`` while sticking; no Stribeck curve, no velocity dependence, no
  regularisation (``eps`` is not used).
* ``R`` constant and the contact on the ``e1`` axis, as for the regularised laws
  (:mod:`reut.friction`); only the ``e1`` component of the sliding velocity is resisted.
* The contact force's lever ``G(alpha)`` must not vanish while sticking: in the straight
  configuration ``G = 0`` and ``v_rel = v_p``, so a column at rest on the axis slides.
* No impacts: the transitions are continuous in the state, apart from the projection on
  entering stick.
* The cylinder's speed is resolved by the tolerance: ``|v_p|`` at least 1000 times the
  uncertainty of the sliding speed, ``2 sum(l_i) atol`` (else ``simulate`` refuses it and names
  the bound), since the switches are decided at ``v_rel = 0``.
* The end of stick is located on the continuous margin ``mu_s R |s_1 - s_0| - |s_0|``
  (:func:`reut._physics.stick_margin`), not on ``|P_stick|``, whose pole where the contact
  force loses its lever a step could jump over.

The modes' equations are integrated by an explicit Runge-Kutta method (``"dopri5"`` by
default, ``"rk23"``): none of them is stiff, so the steps are set by accuracy alone (about
2 000 steps for 10 s of the 15 N flutter cycle, against 340 000 for the regularised law with
the same method). The regularised laws converge to this one as ``eps -> 0`` (first order;
``docs/dynamics.md``).

Why hand-written: no maintained Python package integrates a nonsmooth Coulomb contact with
true stick (scipy's ``solve_ivp`` handles events but not mode switches with a constraint
force; the Julia and C++ event-driven codes are not available from Python), and the switches
need the column's own constraint force, so the driver
(:func:`reut._kernels.integrate_coulomb`) runs in the same compiled loop as the others.
"""

from __future__ import annotations

import numpy as np

from . import _physics
from .results import MODES

__all__ = ["MODES", "stick_force"]


def stick_force(structure, load, *state) -> float:
    """Friction load that keeps the contact stuck at a state, ``d v_rel/dt = 0`` [N].

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : FrictionReut
        The friction load (its rig: ``R``, ``v_p``; any law).
    *state : float
        ``alpha_1..alpha_N`` [rad], then ``omega_1..omega_N`` [rad/s]: one state, finite
        numbers, with the contact on the blade.

    Returns
    -------
    float
        ``P`` [N] (compressive for > 0); the contact sticks there when ``|P| < mu_s R``.

    Raises
    ------
    ParameterError
        On a wrong number of state values, a load other than the friction load, or a state
        where no force keeps the contact stuck (the straight configuration).
    """
    from ._checks import real
    from .errors import ParameterError
    from .system import pack

    if getattr(load, "name", None) != "friction":
        raise ParameterError(f"load = {load!r} is not the friction load; allowed: "
                             "FrictionReut(P0=... | R=...)")
    p = pack(structure, load)
    n = int(p[0])
    if len(state) != 2 * n:
        raise ParameterError(f"{len(state)} state values given for a structure of {n} links; "
                             f"allowed: {n} rotations [rad] then {n} angular velocities "
                             "[rad/s], each a finite number")
    names = [f"alpha{i + 1}" for i in range(n)] + [f"omega{i + 1}" for i in range(n)]
    y = np.array([real(name, x, "rad" if k < n else "rad/s")
                  for k, (name, x) in enumerate(zip(names, state, strict=True))])
    if not abs(_physics.contact_distance(p, y)) < 0.5 * p[9]:
        raise ParameterError(
            f"state = {tuple(y.tolist())!r} puts the contact point off the blade (|c| >= "
            f"l3/2 = {0.5 * p[9]:g} m, Eq. (2)); allowed: a state with the contact on the blade")
    f = np.empty(y.size)
    ws = np.empty(_physics.workspace_size(int(p[0])))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        P = float(_physics.stick_force(p, y, f, ws))
    if not np.isfinite(P):
        raise ParameterError(
            f"no finite friction force keeps the contact stuck at state = "
            f"{tuple(y.tolist())!r}: the contact force has no lever on the sliding speed there "
            "(the straight configuration, alpha_i = 0 for i < N), or the accelerations "
            "overflow; allowed: a bent configuration at moderate speeds")
    return P

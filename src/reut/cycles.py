"""Limit cycles as objects: Hopf points and their criticality, periodic orbits, their branches.

* :func:`hopf_points`: at every stable -> flutter transition of the linearised structure
  (:func:`reut.critical_loads`, a pair ``+-i w`` through the imaginary axis) the first Lyapunov
  coefficient ``l1`` of the nonlinear equations (Kuznetsov 2004, *Elements of Applied
  Bifurcation Theory*, Eq. (3.20)), computed from the Taylor coefficients of the vector field
  to third order (:mod:`reut._jets`, exact to rounding), the verdict (``l1 < 0``
  supercritical: a small stable cycle grows from the Hopf point; ``l1 > 0`` subcritical), and
  the normal form's prediction of the emerging cycle's amplitudes, ``a_j = 2 |q_j| sqrt(mu'
  (P - P_H) / (-w l1))``.
* :func:`periodic_orbit`: a periodic orbit by single shooting on the compiled integrator:
  Newton on ``phi(x0, T) - x0 = 0`` with the phase condition ``(x0 - x_ref) . f(x_ref) = 0``;
  Newton's monodromy matrix ``d phi / d x0`` by central differences of flows run in one
  compiled batch (:meth:`reut.integrate.CompiledMethod.integrate_batch`) at a tight tolerance;
  the converged orbit's monodromy matrix from the variational equations
  (:func:`reut._kernels.variational_flow`, the analytic Jacobian), its eigenvalues the Floquet
  multipliers (the trivial one, 1 on an exact orbit, is reported as a measure of the
  accuracy: within about 1e-9 of 1, the friction load's orbits included, whose law has kinks of
  its second derivative that differences of flows do not resolve).
* :func:`continue_cycles`: pseudo-arclength continuation of the branch in the load (secant
  predictor, Newton corrector with the arclength condition, step halved on failure and grown
  after easy steps), detecting folds of cycles (the load's component of the tangent changes
  sign), period doubling (a multiplier through -1) and Neimark-Sacker points (a complex pair
  through the unit circle); the branch ends where an orbit leaves the blade.

Why shooting, not collocation: the vector field exists only as compiled code and its Jacobian
(:mod:`reut._physics`), and the compiled integrator already handles the stiff friction band
with Rodas5P; collocation would need the equations again in a boundary-value solver (scipy's
``solve_bvp`` is a Python loop, and knows nothing of the band). The friction load is only C1 at
the band's edges, which Newton tolerates; its Hopf point and ``l1`` are those of the Reut load
at ``P0``, since the friction law is flat outside the band where the straight state lies.

Why hand-written: no maintained Python package continues periodic orbits (MatCont, AUTO-07p and
BifurcationKit.jl are not pip packages, and scipy has none).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._checks import _brief, real, worded
from .errors import ConvergenceError, ParameterError

__all__ = ["HopfPoint", "PeriodicOrbit", "CycleBranch", "hopf_points", "first_lyapunov",
           "periodic_orbit", "orbit_from_hopf", "orbit_from_simulation", "continue_cycles",
           "check_sweep"]

#: |l1| below this fraction of the size of its terms counts as zero (a degenerate Hopf point).
DEGENERATE = 1e-9
#: Relative tolerance of the flows of the shooting method.
SHOOT_RTOL = 1e-11


# -- the vector field at a load -----------------------------------------------------------------
def _as_load(load):
    """The load as an instance: a reut load, or for an ideal load (whose magnitude these
    functions set) its name or class; a clear error for anything else."""
    from .friction import FrictionReut
    from .loads import Load, load_class

    if isinstance(load, Load | FrictionReut):
        return load
    return load_class(load)(1.0)


def _shooting(structure, method, rtol, tol, max_iterations) -> None:
    """Refuse bad settings of the shooting method up front: a continuation would otherwise
    take them for orbits that do not converge (a ParameterError, not a ConvergenceError)."""
    from .integrate import get_integrator
    from .simulate import checked_rtol
    from .system import as_chain

    as_chain(structure)
    if method is not None:
        get_integrator(method)
    checked_rtol(rtol)
    real("tol", tol, "rad, rad/s, s", "positive", (1e-15, 1e-4))
    if (isinstance(max_iterations, bool) or not isinstance(max_iterations, int | np.integer)
            or not 1 <= max_iterations <= 10_000):
        raise ParameterError(f"max_iterations = {max_iterations!r}; allowed: an integer from 1 "
                             "to 10000")


def _load_at(load, P: float):
    """The load ``load`` with its magnitude (``P`` [N], ``P0`` [N] for the friction load) set."""
    import dataclasses

    from .friction import FrictionReut

    if isinstance(load, FrictionReut):
        return dataclasses.replace(load, P0=float(P), R=None)
    return type(load)(float(P))


def _params(structure, load, P: float) -> np.ndarray:
    from .system import pack

    return np.ascontiguousarray(pack(structure, _load_at(load, P)), dtype=float)


def _jacobian(p, x) -> np.ndarray:
    from . import _physics

    m = 2 * int(p[0])
    jac = np.empty(m * m)
    _physics.jacobian(p, np.asarray(x, dtype=float), jac, np.empty(_physics.workspace_size(m // 2)))
    return jac.reshape(m, m)


def _field(p, x) -> np.ndarray:
    from . import _physics

    m = 2 * int(p[0])
    f = np.empty(m)
    _physics.rhs(p, np.asarray(x, dtype=float), f, np.empty(_physics.workspace_size(m // 2)))
    return f


# -- Hopf points ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class HopfPoint:
    """A Hopf point of the straight state and its criticality.

    Attributes
    ----------
    P : float
        The load of the stable -> flutter transition [N].
    omega : float
        Angular frequency of the pair ``+-i omega`` there [rad/s].
    first_lyapunov : float
        The first Lyapunov coefficient ``l1`` [1/rad^2]: the coefficient of ``|z|^2`` in the
        normal form ``rho' = rho (beta + l1 rho^2)`` (time scaled by ``omega``), ``z`` the
        amplitude of ``x = z q + conj(z q)`` in the state's units (rad, rad/s), ``q``
        normalised to ``<q, q> = 1``; Kuznetsov's bracket [1/s] divided by ``2 omega``.
    criticality : str
        ``"supercritical"`` (``l1 < 0``), ``"subcritical"`` (``l1 > 0``) or ``"degenerate"``.
    dmu_dP : float
        ``d Re(lambda) / dP`` of the crossing pair [1/(s N)].
    amplitude_slopes : tuple of float
        ``d(a_j^2) / dP`` of the emerging cycle's amplitudes of ``alpha_1..alpha_N``
        [rad^2/N]: ``a_j ~ sqrt(slope_j (P - P_H))``, on the side of ``P`` where it is real.
    eigenvector : tuple of complex
        ``q``, ``A q = i omega q``, ``<q, q> = 1``.
    """

    P: float
    omega: float
    first_lyapunov: float
    criticality: str
    dmu_dP: float
    amplitude_slopes: tuple[float, ...]
    eigenvector: tuple[complex, ...] = field(repr=False)

    def predicted_amplitudes(self, P: float) -> tuple[float, ...] | None:
        """The normal form's amplitudes of ``alpha_1..alpha_N`` [rad] at the load ``P`` [N],
        None on the side where no small cycle exists (or at a degenerate point).

        The leading term, ``sqrt(slope (P - P_H))``, is exact only as ``P -> P_H``: far from
        the Hopf point it is a first guess (what :func:`orbit_from_hopf` starts Newton's
        iteration from), not an amplitude; the orbit converged by :func:`periodic_orbit`
        is the result."""
        d = real("P", P, "N") - self.P
        if self.criticality == "degenerate" or any(s * d < 0 for s in self.amplitude_slopes):
            return None
        return tuple(math.sqrt(s * d) for s in self.amplitude_slopes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``P``, ``omega``, ``first_lyapunov``, ``criticality``, ``dmu_dP``,
        ``amplitude_slopes``, with units."""
        return {"P": self.P, "omega": self.omega, "first_lyapunov": self.first_lyapunov,
                "criticality": self.criticality, "dmu_dP": self.dmu_dP,
                "amplitude_slopes": list(self.amplitude_slopes),
                "units": {"P": "N", "omega": "rad/s", "first_lyapunov": "1/rad^2",
                          "dmu_dP": "1/(s N)", "amplitude_slopes": "rad^2/N"}}


def first_lyapunov(A, taylor, omega: float | None = None):
    """The first Lyapunov coefficient of a Hopf point of ``x' = f(x)`` at ``x0``.

    Kuznetsov (2004), Eq. (3.20): ``l1 = Re[<p, C(q, q, qb)> - 2 <p, B(q, A^-1 B(q, qb))> +
    <p, B(qb, (2 i w - A)^-1 B(q, q))>] / (2 w)`` with ``A q = i w q``, ``A^T p = -i w p``,
    ``<q, q> = <p, q> = 1``, ``<a, b> = conj(a) . b``.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        The Jacobian at ``x0``.
    taylor : callable
        ``taylor(u)``: the Taylor coefficients of ``f(x0 + t u)`` for a complex direction
        ``u``, rows ``t^0 .. t^3`` (:func:`reut._jets.taylor`).
    omega : float, optional
        The frequency [rad/s]; default the eigenvalue of ``A`` with the smallest ``|Re|``
        among those with ``Im > 0``.

    Returns
    -------
    tuple
        ``(l1, omega, q, p, scale)``: ``scale`` the size of the terms of ``l1`` (for the
        degeneracy test).

    Raises
    ------
    ParameterError
        If ``A`` is not a square matrix of finite numbers, ``taylor`` not callable or
        ``omega`` not a finite number.
    ConvergenceError
        If ``A`` has no pair of complex eigenvalues (not a Hopf point).
    """
    try:
        A = np.asarray(A, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"A = {_brief(A)} is not a matrix of numbers; allowed: the "
                             "Jacobian at the equilibrium, a square array") from None
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.size == 0:
        raise ParameterError(f"A of shape {A.shape} is not a square matrix; allowed: the "
                             "Jacobian at the equilibrium, shape (m, m)")
    if not np.all(np.isfinite(A)):
        raise ParameterError("A holds a value that is not finite (NaN or inf); allowed: the "
                             "Jacobian at the equilibrium, finite numbers")
    if not callable(taylor):
        raise ParameterError(f"taylor = {_brief(taylor)} is not callable; allowed: a function "
                             "of a complex direction u giving the rows t^0 .. t^3 of the "
                             "Taylor coefficients of f(x0 + t u) (reut._jets.taylor)")
    if omega is not None:
        omega = real("omega", omega, "rad/s", "positive")
    lam, V = np.linalg.eig(A)
    if omega is None:
        up = [k for k in range(lam.size) if lam[k].imag > 0]
        if not up:
            raise ConvergenceError("no pair of complex eigenvalues: not a Hopf point")
        k = min(up, key=lambda j: abs(lam[j].real))
    else:
        k = int(np.argmin(abs(lam - 1j * omega)))
    w = float(lam[k].imag)
    q = V[:, k] / np.linalg.norm(V[:, k])
    lt, W = np.linalg.eig(A.T)
    p = W[:, int(np.argmin(abs(lt + 1j * w)))]
    p = p / np.conj(np.vdot(p, q))  # <p, q> = conj(p) . q = 1

    def B(x, y):
        return 2.0 * (taylor(x + y)[2] - taylor(x - y)[2]) / 4.0

    def c3(u):
        return 6.0 * taylor(u)[3]

    qb = np.conj(q)
    Cqqqb = (c3(q + qb) - c3(q - qb) - 2.0 * c3(qb)) / 6.0
    Bqqb = B(q, qb)
    Bqq = B(q, q)
    m = A.shape[0]
    t1 = np.vdot(p, Cqqqb)
    t2 = -2.0 * np.vdot(p, B(q, np.linalg.solve(A, Bqqb)))
    t3 = np.vdot(p, B(qb, np.linalg.solve(2j * w * np.eye(m) - A, Bqq)))
    l1 = float((t1 + t2 + t3).real / (2.0 * w))
    scale = float((abs(t1) + abs(t2) + abs(t3)) / (2.0 * w))
    return l1, w, q, p, scale


def hopf_points(structure, load, P_range=None) -> tuple[HopfPoint, ...]:
    """Every Hopf point of the straight state (a stable -> flutter transition through which
    one pair of roots crosses the imaginary axis), with its criticality.

    An undamped structure's stable -> flutter transition is a collision of two imaginary
    pairs (mechanism ``"collision"`` of :func:`reut.critical_loads`), not a Hopf point: the
    roots leave the axis with an infinite slope, the normal form's small cycles do not exist,
    and none is returned for it. (A damped structure's stable -> flutter transition is a pair
    crossing the axis, whatever the mechanism's label.)

    Parameters
    ----------
    structure : Column or Chain
        The structure (any N).
    load : Load or FrictionReut
        An ideal load (its ``P`` unused) or the regularised friction load (the Hopf points are
        those of the Reut load at ``P0``: the friction law is flat where the straight state
        slides; only the Hopf points whose load has the sign of the cylinder's ``v_p``,
        the ones the friction can produce); the exact Coulomb law has no smooth Hopf point and
        is refused.
    P_range : tuple of float, optional
        ``(Pmin, Pmax)`` [N] searched (:func:`reut.critical_loads`' default otherwise).

    Returns
    -------
    tuple of HopfPoint
        Ascending in ``P``.

    Raises
    ------
    ParameterError
        For the exact Coulomb law, or a structure without the load's blade.
    """
    from . import _jets
    from .linear import critical_loads
    from .system import as_chain

    damped = as_chain(structure).damped
    load = _as_load(load)
    if getattr(load, "law", None) == "coulomb":
        raise ParameterError("the exact coulomb law switches between stick and slip: its "
                             "vector field has no derivatives at the straight state; allowed: "
                             "a regularised law (martins, tanh, stribeck) or an ideal load")
    lin = "reut" if load.name == "friction" else load.name
    cl = critical_loads(structure, lin, P_range)
    # the friction load produces a P0 of the sign of v_p only (the friction's direction)
    sign = (math.copysign(1.0, load.rig(structure)["v_p"]) if load.name == "friction"
            else 0.0)
    out = []
    for t in cl.transitions:
        if not (t.from_ == "stable" and t.to == "flutter") or sign * t.P < 0:
            continue
        if not damped and t.mechanism == "collision":  # imaginary pairs meet: no Hopf point
            continue
        p = _params(structure, load, t.P)
        m = 2 * int(p[0])
        x0 = np.zeros(m)
        A = _jacobian(p, x0)
        l1, w, q, pv, scale = first_lyapunov(A, lambda u, p=p, x0=x0: _jets.taylor(p, x0, u))
        dP = 1e-4 * max(1.0, abs(t.P))
        dA = (_jacobian(_params(structure, load, t.P + dP), x0)
              - _jacobian(_params(structure, load, t.P - dP), x0)) / (2 * dP)
        dmu = float(np.vdot(pv, dA @ q).real)
        if abs(l1) <= DEGENERATE * scale:
            crit = "degenerate"
            slopes = tuple(0.0 for _ in range(m // 2))
        else:
            crit = "supercritical" if l1 < 0 else "subcritical"
            rho2 = dmu / (-w * l1)  # |z|^2 per newton
            slopes = tuple(float(4.0 * abs(q[j]) ** 2 * rho2) for j in range(m // 2))
        out.append(HopfPoint(P=float(t.P), omega=w, first_lyapunov=l1, criticality=crit,
                             dmu_dP=dmu, amplitude_slopes=slopes,
                             eigenvector=tuple(complex(z) for z in q)))
    return tuple(out)


# -- periodic orbits ------------------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit of the column at one load.

    Attributes
    ----------
    P : float
        The load (``P0`` for the friction load) [N].
    period : float
        Its period [s].
    state : tuple of float
        A point of the orbit, ``(alpha_1..alpha_N, omega_1..omega_N)`` [rad, rad/s].
    amplitudes : tuple of float
        Half the peak-to-peak range of ``alpha_1..alpha_N`` over the orbit [rad].
    floquet : tuple of complex
        The Floquet multipliers (eigenvalues of the monodromy matrix), the trivial one first.
    stable : bool
        Whether every multiplier but the trivial one lies inside the unit circle.
    trivial_error : float
        ``|mu_trivial - 1|``: the accuracy of the orbit and of its monodromy matrix [-].
    residual : float
        ``max |phi(x0, T) - x0|`` at convergence [rad, rad/s].
    contact_reach : float
        ``max |c| / (l3/2)`` over the orbit [-]: 1 or more leaves the blade (NaN without a
        blade, or for a load that does not act through it; None in :meth:`to_dict`).
    """

    P: float
    period: float
    state: tuple[float, ...]
    amplitudes: tuple[float, ...]
    floquet: tuple[complex, ...]
    stable: bool
    trivial_error: float
    residual: float
    contact_reach: float

    @property
    def amplitude_alpha1(self) -> float:
        """Amplitude of alpha_1 [rad]."""
        return self.amplitudes[0]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready row: ``P``, ``period``, ``amplitude_alpha1..N``, ``floquet`` as [re, im]
        pairs, ``stable``, ``trivial_error``, ``state``."""
        return {"P": self.P, "period": self.period,
                **{f"amplitude_alpha{i + 1}": a for i, a in enumerate(self.amplitudes)},
                "floquet": [[z.real, z.imag] for z in self.floquet], "stable": self.stable,
                "trivial_error": self.trivial_error, "residual": self.residual,
                # JSON has no NaN: no blade, or a load not through it, is null
                "contact_reach": (self.contact_reach if math.isfinite(self.contact_reach)
                                  else None), "state": list(self.state)}


class _Flows:
    """Flows ``phi(x0, T)`` of the structure under the load at ``P``, many in one compiled call."""

    def __init__(self, structure, load, method, rtol: float):
        from .integrate import get_integrator
        from .simulate import default_method
        from .system import as_chain, check_blade

        check_blade(as_chain(structure), load)  # no blade, no contact: no orbit to shoot
        self.structure, self.load = structure, load
        self.integrator = get_integrator(method if method is not None else default_method(load))
        self.rtol = rtol
        self.calls = 0

    def run(self, states, T: float, P: float, t_eval=None):
        from .integrate import Problem

        p = _params(self.structure, self.load, P)
        probs = [Problem(params=p, y0=np.asarray(x, dtype=float), t_end=float(T),
                         off_blade=False, alpha_max=math.inf) for x in states]
        te = np.array([float(T)]) if t_eval is None else np.asarray(t_eval, dtype=float)
        raws = self.integrator.integrate_batch(probs, te, rtol=self.rtol, atol=self.rtol * 1e-2)
        self.calls += len(probs)
        for r in raws:
            if r.status != "completed":
                raise ConvergenceError(f"a flow of the shooting method failed at P = {P:.6g} N "
                                       f"({r.status}, t = {r.t_final:.4g} s)")
        return raws

    def ends(self, states, T, P) -> np.ndarray:
        return np.array([r.y_final for r in self.run(states, T, P)])

    def half_blade(self) -> float:
        from .system import as_chain

        return 0.5 * float(as_chain(self.structure).blade_length)


def _monodromy(flows: _Flows, x0, T, P, with_P: bool):
    """``(phi(x0, T), M = d phi / d x0, d phi / dP)`` by central differences."""
    m = x0.size
    hx = 1e-5 * np.maximum(1.0, np.abs(x0))
    states = [x0]
    for i in range(m):
        for s in (1.0, -1.0):
            e = x0.copy()
            e[i] += s * hx[i]
            states.append(e)
    ends = flows.ends(states, T, P)
    phi = ends[0]
    M = np.empty((m, m))
    for i in range(m):
        M[:, i] = (ends[1 + 2 * i] - ends[2 + 2 * i]) / (2 * hx[i])
    dP = None
    if with_P:
        h = 1e-6 * max(1.0, abs(P))
        ep, em = flows.ends([x0], T, P + h)[0], flows.ends([x0], T, P - h)[0]
        dP = (ep - em) / (2 * h)
    return phi, M, dP


#: Tolerance of the variational equations that give the Floquet multipliers: the trivial one
#: comes out within about 1e-9 of 1 on a converged friction orbit (differences of flows, whose
#: friction law has kinks of its second derivative, gave 1e-7 to 3e-5).
VARIATIONAL_RTOL = 3e-11


def _monodromy_exact(flows: _Flows, x0, T, P):
    """``M = d phi / d x0`` of the orbit through ``x0`` over ``T`` for its Floquet
    multipliers: from the variational equations (:func:`reut._kernels.variational_flow`, the
    specialised kernel where there is one) for the smooth fields; from differences of flows
    (:func:`_monodromy`) for the exact Coulomb law, whose stick mode the variational equations
    of its slip field do not know, and wherever the variational run fails or leaves the orbit
    (the multipliers are then those of the differences, their trivial one says how good)."""
    from . import _codegen, _kernels, _physics

    p = _params(flows.structure, flows.load, P)
    if int(p[1]) == _physics.FRICTION and int(p[8]) == _physics.COULOMB:
        return _monodromy(flows, x0, T, P, with_P=False)[1]
    mod = _codegen.specialised_kernels(p)
    run = mod.variational_flow if mod is not None else _kernels.variational_flow
    y, M, status, _ = run(np.ascontiguousarray(x0, dtype=float), float(T), p,
                          VARIATIONAL_RTOL, 1e-2 * VARIATIONAL_RTOL,
                          int(2e6 * max(1.0, float(T))))  # about 100 000 steps/s are needed
    if status != _kernels.COMPLETED or not np.allclose(y, x0, rtol=0.0, atol=1e-6):
        return _monodromy(flows, x0, T, P, with_P=False)[1]
    return M


def _orbit_figures(flows: _Flows, x0, T, P, M, residual) -> PeriodicOrbit:
    from . import _physics

    n = x0.size // 2
    raw = flows.run([x0], T, P, t_eval=np.linspace(0.0, T, 4001))[0]
    a = raw.y[:, :n]
    amps = tuple(float(0.5 * (a[:, j].max() - a[:, j].min())) for j in range(n))
    p = _params(flows.structure, flows.load, P)
    half = flows.half_blade()
    reach = float("nan")
    if half > 0 and flows.load.on_blade:  # only a load acting through the blade can leave it
        c = np.asarray(_physics.contact_distance(p, a.T), dtype=float)
        reach = float(np.max(np.abs(c)) / half)
    mu = np.linalg.eigvals(M)
    k = int(np.argmin(np.abs(mu - 1.0)))
    order = [k] + sorted((j for j in range(mu.size) if j != k), key=lambda j: -abs(mu[j]))
    mu = mu[order]
    stable = bool(np.all(np.abs(mu[1:]) < 1.0))
    return PeriodicOrbit(P=float(P), period=float(T), state=tuple(float(v) for v in x0),
                         amplitudes=amps, floquet=tuple(complex(z) for z in mu), stable=stable,
                         trivial_error=float(abs(mu[0] - 1.0)), residual=float(residual),
                         contact_reach=reach)


def periodic_orbit(structure, load, P: float, state, period: float, *, method=None,
                   rtol: float = SHOOT_RTOL, tol: float = 1e-10,
                   max_iterations: int = 20) -> PeriodicOrbit:
    """The periodic orbit through (near) ``state`` at the load ``P``, by shooting.

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : Load or FrictionReut
        The load (regularised friction laws or an ideal load).
    P : float
        The load's magnitude (``P0`` of the friction load) [N].
    state : sequence of float
        A first guess of a point of the orbit [rad, rad/s].
    period : float
        A first guess of the period [s].
    method : str, optional
        The integrator of the flows (default as :func:`reut.simulate`).
    rtol : float, optional
        Relative tolerance of the flows (default :data:`SHOOT_RTOL`).
    tol : float, optional
        Newton stops when the correction is below ``tol`` and the residual below ``100 tol``
        [rad, rad/s, s]; 1e-15 to 1e-4.
    max_iterations : int, optional
        Newton iterations before giving up.

    Returns
    -------
    PeriodicOrbit
        The orbit, its period, amplitudes and Floquet multipliers.

    Raises
    ------
    ParameterError
        On a bad argument: ``P``, ``state`` (2N finite numbers), ``period`` (> 0, at most 1000
        slowest natural periods of the structure), ``rtol`` (in [2.2e-14, 1)), ``tol`` (1e-15
        to 1e-4), ``max_iterations`` (1 to 10000), ``method``; a load ``P`` at which the
        structure's fastest linear rate exceeds 1000 times its fastest at rest.
    ConvergenceError
        When Newton does not converge (or its matrix is singular), the orbit collapses onto
        the equilibrium, or a flow fails.
    """
    from .system import as_chain

    load = _as_load(load)
    _shooting(structure, method, rtol, tol, max_iterations)
    P = real("P", P, "N")
    m = 2 * as_chain(structure).links
    try:
        x0 = np.asarray(state).ravel()
        # numbers only: a complex part would be dropped, a bool taken for 0 or 1
        x0 = x0.astype(float) if x0.dtype.kind in "iuf" else None
    except (TypeError, ValueError):
        x0 = None
    if x0 is None or x0.size != m or not np.all(np.isfinite(x0)):
        raise ParameterError(f"state = {state!r} is not {m} finite numbers; allowed: the "
                             f"rotations and angular velocities (alpha_1..alpha_{m // 2}, "
                             f"omega_1..omega_{m // 2}) [rad, rad/s]")
    _check_state(structure, x0)
    _check_load_rate(structure, load, P)
    T = real("period", period, "s", "positive")
    from .results import natural_period
    from .system import derived

    slowest = derived(as_chain(structure), "natural_period", natural_period)  # once a chain
    longest = 1000.0 * slowest if slowest is not None else 1e4
    if T > longest:  # a flow over it would run for ever (a guess, not a cycle of the model)
        raise ParameterError(f"period = {T:g} s is out of range; allowed: a guess up to "
                             f"{longest:.4g} s (1000 slowest natural periods of the structure)")
    flows = _Flows(structure, load, method, rtol)
    ref, fref = x0.copy(), _field(_params(structure, load, P), x0)
    res = step = np.inf
    for _ in range(max_iterations):
        phi, M, _ = _monodromy(flows, x0, T, P, with_P=False)
        g = phi - x0
        fT = _field(_params(structure, load, P), phi)
        m = x0.size
        J = np.zeros((m + 1, m + 1))
        J[:m, :m] = M - np.eye(m)
        J[:m, m] = fT
        J[m, :m] = fref
        rhs = np.concatenate([g, [np.dot(x0 - ref, fref)]])
        res = float(np.max(np.abs(g)))
        try:
            d = np.linalg.solve(J, -rhs)
        except np.linalg.LinAlgError:  # e.g. a guess at the equilibrium: no phase condition
            raise ConvergenceError(f"no periodic orbit found near the guess at P = {P:.6g} N: "
                                   "Newton's matrix is singular (a guess at rest, or on the "
                                   "equilibrium); start nearer the cycle (e.g. from a "
                                   "simulation)") from None
        x0 = x0 + d[:m]
        T = T + d[m]
        step = float(np.max(np.abs(d)))
        if not (T > 0 and np.all(np.isfinite(x0))):
            break
        if step < tol and res < 100 * tol:
            phi = flows.ends([x0], T, P)[0]
            M = _monodromy_exact(flows, x0, T, P)
            return _check_orbit(_orbit_figures(flows, x0, T, P, M, np.max(np.abs(phi - x0))))
    raise ConvergenceError(f"no periodic orbit found near the guess at P = {P:.6g} N: Newton "
                           f"did not converge in {max_iterations} iterations (last residual "
                           f"{res:.3g}, last correction {step:.3g}: it stops at a correction below "
                           f"tol = {tol:g} with a residual below 100 tol); start nearer the "
                           "cycle (e.g. from a simulation)")


def _check_state(structure, x0: np.ndarray) -> None:
    """Refuse a guess no cycle of the model passes through, whose flows would crawl for ever:
    a rotation of pi or more (the ``alpha_max`` at which :func:`reut.simulate` stops a
    divergence), or an angular velocity above 1000 times the structure's fastest natural
    rate (the steps shrink with the speed)."""
    from .simulate import _fastest_rate
    from .system import as_chain, derived

    n = x0.size // 2
    big = np.flatnonzero(np.abs(x0[:n]) >= math.pi)
    if big.size:
        i = int(big[0])
        raise ParameterError(f"state: alpha_{i + 1} = {x0[i]:g} rad is out of range; allowed: "
                             "|alpha_i| < pi rad (a rotation of pi is where reut.simulate "
                             "stops a divergence)")
    rate = derived(as_chain(structure), "fastest_rate", _fastest_rate)
    fastest = 1000.0 * rate if rate is not None else 1e6
    big = np.flatnonzero(np.abs(x0[n:]) > fastest)
    if big.size:
        i = int(big[0])
        raise ParameterError(f"state: omega_{i + 1} = {x0[n + i]:g} rad/s is out of range; "
                             f"allowed: |omega_i| <= {fastest:.4g} rad/s (1000 times the "
                             "structure's fastest natural rate)")


def _check_load_rate(structure, load, P: float) -> None:
    """Refuse a load at which the linearised structure's fastest rate is more than 1000 times
    its fastest at rest (the rule of :func:`_check_state` for the speeds): the flows' steps
    shrink with it, and a tension of 1e10 N on the rig took minutes a Newton iteration."""
    from .friction import FrictionReut
    from .linear_chain import chain_matrices
    from .loads import Reut
    from .simulate import _fastest_rate
    from .system import as_chain, derived

    chain = as_chain(structure)
    rest = derived(chain, "fastest_rate", _fastest_rate)
    if rest is None:
        return
    cls = Reut if isinstance(load, FrictionReut) else type(load)
    M, _, K, L = chain_matrices(chain, cls)
    with np.errstate(all="ignore"):
        rate = math.sqrt(float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(M, K + P * L))))))
    if not rate <= 1000.0 * rest:
        top = abs(P) * (1000.0 * rest / rate) ** 2 if math.isfinite(rate) and rate > 0 else 0.0
        raise ParameterError(f"P = {P:g} N is out of range for this structure: its fastest "
                             f"linear rate there, {rate:.4g} rad/s, is more than 1000 times its "
                             f"fastest at rest ({rest:.4g} rad/s), and the flows would crawl; "
                             f"allowed: |P| up to about {top:.3g} N")


def _check_orbit(orbit: PeriodicOrbit) -> PeriodicOrbit:
    if max(orbit.amplitudes) < 1e-7:
        raise ConvergenceError(f"the orbit at P = {orbit.P:.6g} N collapsed onto the "
                               "equilibrium (amplitude < 1e-7 rad): no cycle there")
    return orbit


def orbit_from_hopf(structure, load, hopf: HopfPoint, P: float, **kw) -> PeriodicOrbit:
    """The small orbit near a Hopf point at the load ``P`` [N], started from the normal form
    (``x0 = 2 rho Re q``, ``T = 2 pi / omega``) and converged by :func:`periodic_orbit`.

    Raises
    ------
    ParameterError
        If ``hopf`` is not a :class:`HopfPoint` or ``P`` not a finite number [N].
    TypeError
        If a keyword is not one of :func:`periodic_orbit`'s.
    ConvergenceError
        When there is no small cycle on that side of the Hopf point (the normal form's
        amplitude is not real there) or Newton fails.
    """
    if not isinstance(hopf, HopfPoint):
        raise ParameterError(f"hopf = {hopf!r} is not a HopfPoint; allowed: one of "
                             "reut.cycles.hopf_points(structure, load)")
    _periodic_keywords("orbit_from_hopf", kw)
    P = real("P", P, "N")
    amps = hopf.predicted_amplitudes(P)
    if amps is None:
        raise ConvergenceError(f"no small cycle at P = {P:.6g} N on this side of the "
                               f"{hopf.criticality} Hopf point at {hopf.P:.6g} N")
    q = np.array(hopf.eigenvector)
    n = q.size // 2
    rho = amps[0] / (2 * abs(q[0])) if abs(q[0]) > 0 else amps[-1] / (2 * abs(q[n - 1]))
    x0 = 2 * rho * q.real
    return periodic_orbit(structure, load, P, x0, 2 * math.pi / hopf.omega, **kw)


def _periodic_keywords(caller: str, kw: dict) -> None:
    """Refuse a keyword :func:`periodic_orbit` does not take, before any work: a TypeError, as
    Python's own for any other function of ``reut``, with the keywords allowed."""
    bad = sorted(set(kw) - {"method", "rtol", "tol", "max_iterations"})
    if bad:
        raise TypeError(f"{caller}() got an unexpected keyword argument {bad[0]!r}; allowed: "
                        "method, rtol, tol, max_iterations (those of "
                        "reut.cycles.periodic_orbit)")


def orbit_from_simulation(structure, load, P: float, alpha0, t_end: float = 60.0,
                          **kw) -> PeriodicOrbit:
    """The orbit a long simulation settles on at the load ``P`` [N], converged by
    :func:`periodic_orbit` from the simulation's last upward crossing of alpha_1's mean.

    Raises
    ------
    ParameterError
        When the simulation does not end on a limit cycle (no cycle to start from at this
        load and start: a verdict on the input, not a numerical failure).
    TypeError
        If a keyword is not one of :func:`periodic_orbit`'s.
    ConvergenceError
        When Newton fails.
    """
    from .simulate import simulate

    _periodic_keywords("orbit_from_simulation", kw)
    P = real("P", P, "N")
    tr = simulate(structure, _load_at(_as_load(load), P), alpha0, t_end=t_end)
    if tr.outcome != "limit_cycle":
        raise ParameterError(f"the simulation at P = {P:.6g} N ends in {tr.outcome}, not on "
                               f"a limit cycle ({tr.message}); allowed: a load and a start "
                               "that settle on a cycle, or a longer "
                               + worded("t_end", "--t-end"))
    a1 = tr.alpha[:, 0]
    last = tr.t >= tr.t[-1] - 2 * tr.period
    z = a1 - a1[last].mean()
    up = np.nonzero(last[1:] & (z[:-1] < 0) & (z[1:] >= 0))[0]
    k = int(up[-1]) if up.size else int(np.argmax(last))
    x0 = np.concatenate([tr.alpha[k], tr.omega[k]])
    return periodic_orbit(structure, load, P, x0, tr.period, **kw)


# -- continuation ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class CycleBranch:
    """A branch of periodic orbits against the load.

    Attributes
    ----------
    orbits : tuple of PeriodicOrbit
        In the order continued.
    hopf : HopfPoint or None
        The Hopf point it starts from, when it does.
    bifurcations : tuple of dict
        ``{"type": "fold" | "period_doubling" | "neimark_sacker" | "branch_point", "P":
        newtons, "between": [i, i + 1]}``: located between two consecutive orbits (a branch
        point: a real multiplier through +1 without a fold); a fold turns at orbit ``i`` (the
        extreme load), its ``P`` the turning load (:func:`_turning_load`).
    stop_reason : str
        Why the continuation ended (the target load reached, the orbit left the blade, the
        step size collapsed, ...).
    structure : Column or Chain or None
        The structure continued (:func:`continue_cycles` sets it; None where unknown).
    load : Load or FrictionReut or None
        The load, its magnitude the continuation parameter (None where unknown): with the
        structure, what a sweep drawn over the branch must share (:func:`check_sweep`).
    """

    orbits: tuple[PeriodicOrbit, ...]
    hopf: HopfPoint | None
    bifurcations: tuple[dict, ...]
    stop_reason: str
    structure: Any = field(default=None, repr=False, compare=False)
    load: Any = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the Hopf point, the rows, the bifurcations and why it stopped."""
        return {"hopf": None if self.hopf is None else self.hopf.to_dict(),
                "branch": [o.to_dict() for o in self.orbits],
                "bifurcations": list(self.bifurcations), "stop_reason": self.stop_reason,
                "units": {"P": "N", "period": "s",
                          **{f"amplitude_alpha{i + 1}": "rad"
                             for i in range(len(self.orbits[0].amplitudes) if self.orbits
                                            else 0)},
                          "floquet": "-",
                          "trivial_error": "-", "residual": "rad, rad/s",
                          "contact_reach": "-",
                          "state": "rad (alpha1..alphaN), rad/s (omega1..omegaN)"}}

    def to_xarray(self):
        """The branch as an :class:`xarray.Dataset`: what :meth:`to_dict` gives, with units.

        Over the dimension ``point`` (the orbits): ``P`` [N], ``period`` [s], ``stable``,
        ``trivial_error`` [-], ``residual`` [rad, rad/s], ``contact_reach`` [-],
        ``amplitude_alpha1..N`` [rad], ``floquet_re``/``floquet_im`` (``point`` x
        ``multiplier``) [-] and ``state`` (``point`` x ``component``, coordinate ``alpha1..N,
        omega1..N``) [rad, rad/s]; over ``bifurcation``: ``bifurcation_type``,
        ``bifurcation_P`` [N] and ``bifurcation_between`` (``bifurcation`` x ``side``, the two
        orbits' indices). The Hopf point (``hopf_*``, with units) and ``stop_reason`` are
        attributes.
        """
        from ._xr import dataset

        o = self.orbits
        n = len(o[0].amplitudes) if o else 0
        names = [f"alpha{i + 1}" for i in range(n)] + [f"omega{i + 1}" for i in range(n)]
        mult = np.array([x.floquet for x in o], dtype=complex).reshape(len(o), 2 * n)
        data = {"P": ("point", [x.P for x in o], {"units": "N"}),
                "period": ("point", [x.period for x in o], {"units": "s"}),
                "stable": ("point", np.array([x.stable for x in o], dtype=bool)),
                "trivial_error": ("point", [x.trivial_error for x in o], {"units": "-"}),
                "residual": ("point", [x.residual for x in o], {"units": "rad, rad/s"}),
                "contact_reach": ("point", [x.contact_reach for x in o],
                                  {"units": "-", "long_name": "max |c| / (l3/2) over the orbit"}),
                "floquet_re": (("point", "multiplier"), mult.real, {"units": "-"}),
                "floquet_im": (("point", "multiplier"), mult.imag, {"units": "-"}),
                "state": (("point", "component"),
                          np.array([x.state for x in o], dtype=float).reshape(len(o), 2 * n),
                          {"units": "rad (alpha1..alphaN), rad/s (omega1..omegaN)",
                           "long_name": "a point of the orbit"})}
        for j in range(n):
            data[f"amplitude_alpha{j + 1}"] = ("point", [x.amplitudes[j] for x in o],
                                               {"units": "rad"})
        b = self.bifurcations
        data["bifurcation_type"] = ("bifurcation", np.array([str(x["type"]) for x in b],
                                                            dtype=str))
        data["bifurcation_P"] = ("bifurcation", np.array([float(x["P"]) for x in b]),
                                 {"units": "N"})
        data["bifurcation_between"] = (("bifurcation", "side"),
                                       np.array([list(x["between"]) for x in b],
                                                dtype=np.int64).reshape(len(b), 2),
                                       {"long_name": "indices of the two orbits (point)"})
        attrs = {"stop_reason": self.stop_reason}
        if self.hopf is not None:
            h = self.hopf
            attrs.update({"hopf_P": h.P, "hopf_P_units": "N",
                          "hopf_omega": h.omega, "hopf_omega_units": "rad/s",
                          "first_lyapunov": h.first_lyapunov,
                          "first_lyapunov_units": "1/rad^2",
                          "criticality": h.criticality,
                          "hopf_dmu_dP": h.dmu_dP, "hopf_dmu_dP_units": "1/(s N)",
                          "hopf_amplitude_slopes": [float(x) for x in h.amplitude_slopes],
                          "hopf_amplitude_slopes_units": "rad^2/N"})
        return dataset(data, coords={"component": ("component", np.array(names, dtype=str))},
                       attrs=attrs)


def _check_start(flows: _Flows, start: PeriodicOrbit) -> None:
    """Refuse a start that is not an orbit of this structure and load (an orbit keeps neither):
    its flow over its period here must close to 1e-5 (1 + max |state|), far looser than any
    tolerance it was found to, far tighter than another problem's orbit (an orbit of the
    Reut load flowed under Ziegler's misses by 0.39)."""
    x0 = np.asarray(start.state, dtype=float)
    try:
        miss = float(np.max(np.abs(flows.ends([x0], start.period, start.P)[0] - x0)))
    except ConvergenceError:
        miss = math.inf
    if not miss <= 1e-5 * (1.0 + float(np.max(np.abs(x0)))):
        raise ParameterError(f"start is not an orbit of this structure and load: its flow "
                             f"over its period {start.period:.6g} s at P = {start.P:.6g} N "
                             f"misses closing by {miss:.3g} [rad, rad/s]; allowed: an orbit "
                             "computed for this structure and load")


def _pack(orbit: PeriodicOrbit) -> np.ndarray:
    return np.array([*orbit.state, orbit.period, orbit.P])


def check_sweep(ds, structure, load, what: str = "sweep",
                hint: str = "reut.sweep over P0 alone, of this structure and load") -> None:
    """Refuse a sweep that cannot be drawn over a branch of ``structure`` under ``load``.

    No ``P0`` axis (nothing to draw against the load), axes besides ``P0`` (and ``direction``)
    that make its amplitudes several curves, or another load or structure (its amplitudes
    drawn over the branch would be those of another problem, silently). What the runs do not
    use (the rig under an ideal load, ``mu_s`` under Martins' law, ...) may differ.

    Parameters
    ----------
    ds : xarray.Dataset
        The sweep (:func:`reut.sweep`).
    structure : Column or Chain
        The branch's structure.
    load : Load or FrictionReut
        The branch's load.
    what : str, optional
        How the messages name the sweep (``--sweep 'b.zarr'`` on the command line).
    hint : str, optional
        What is allowed instead, in the caller's terms.

    Raises
    ------
    ParameterError
        Naming what does not match.
    """
    import json

    from .friction import unused_parameters
    from .sweep import _describe_load, _describe_structure, _differences

    if "P0" not in ds.dims:
        raise ParameterError(f"{what} has no P0 axis (its axes: "
                             f"{', '.join(map(str, ds.dims)) or 'none'}); allowed: a sweep "
                             f"over the load: {hint}")
    extra = [str(d) for d in ds.dims if d not in ("P0", "direction")]
    if extra:
        raise ParameterError(f"{what} has axes besides P0 ({', '.join(extra)}): its amplitudes "
                             f"are not one curve against the load; allowed: {hint}")
    try:
        doc = json.loads(ds.attrs["reut_sweep"])
    except (KeyError, TypeError, ValueError):
        raise ParameterError(f"{what} has no readable reut_sweep attribute (the definition of "
                             f"its runs), so it cannot be told to be of this branch; allowed: "
                             f"{hint}") from None
    mine = {"load": _describe_load(load, {"P0"}), "structure": _describe_structure(structure)}
    theirs = {"load": doc.get("load"), "structure": doc.get("structure")}
    unused = unused_parameters(load.name, (getattr(load, "law", None),))
    for d in (mine["structure"], theirs["structure"] or {}, mine["load"], theirs["load"] or {}):
        for k in unused:
            d.pop(k, None)
    if (theirs["load"] or {}).get("type") != mine["load"]["type"]:  # the type says it all
        theirs["load"], mine["load"] = ({"type": (theirs["load"] or {}).get("type")},
                                        {"type": mine["load"]["type"]})
    diffs = _differences(theirs, mine, where="in the sweep")
    if diffs:
        raise ParameterError(f"{what} is of another problem than this branch ({diffs}); "
                             f"allowed: {hint}")


#: Largest turn of the branch's secant within one continuation step [rad] (a longer step is
#: halved): where the branch turns sharply (a fold) the steps follow it.
TURN_ANGLE = 0.25
COS_TURN = math.cos(TURN_ANGLE)
#: Most halvings of one step for its turn (:data:`TURN_ANGLE`).
TURN_CUTS = 2


def continue_cycles(structure, load, start: PeriodicOrbit, to: float, *, hopf=None,
                    step: float | None = None, max_points: int = 200, method=None,
                    rtol: float = SHOOT_RTOL, tol: float = 1e-9,
                    past_blade: bool = False) -> CycleBranch:
    """Continue a branch of periodic orbits from ``start`` in the load, towards ``to``.

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : Load or FrictionReut
        The load (its magnitude is the continuation parameter).
    start : PeriodicOrbit
        A converged orbit (:func:`periodic_orbit`).
    to : float
        The load to reach [N].
    hopf : HopfPoint, optional
        Kept with the branch.
    step : float, optional
        First arclength step (in newtons, mostly); default ``|to - P| / 20``.
    max_points : int, optional
        Largest number of orbits.
    method, rtol
        As :func:`periodic_orbit`.
    tol : float, optional
        Newton's tolerance [rad, rad/s, s, N].
    past_blade : bool, optional
        Go on where an orbit's contact point passes the blade's end (the model then takes the
        blade as long as it needs to be); default False: the branch ends there, as the force
        would leave the blade.

    Returns
    -------
    CycleBranch
        The orbits, the bifurcations between them and why the continuation stopped.

    Raises
    ------
    ParameterError
        On a bad argument (checked before any orbit is computed): ``start`` not an orbit of
        this structure and load (its flow over its period must close), ``to`` not finite
        or above 1e15 N in magnitude, ``hopf``, ``step``, ``max_points``, ``rtol``,
        ``tol``, ``past_blade`` or ``method`` out of range.
    """
    from .system import as_chain

    load = _as_load(load)
    _shooting(structure, method, rtol, tol, 1)
    if not isinstance(start, PeriodicOrbit):
        raise ParameterError(f"start = {start!r} is not a PeriodicOrbit; allowed: an orbit of "
                             "reut.cycles.periodic_orbit, orbit_from_hopf or "
                             "orbit_from_simulation")
    links = as_chain(structure).links
    if len(start.state) != 2 * links:
        raise ParameterError(f"start is an orbit of {len(start.state) // 2} links, the structure "
                             f"has {links}; allowed: an orbit of this structure")
    if hopf is not None and not isinstance(hopf, HopfPoint):
        raise ParameterError(f"hopf = {hopf!r} is not a HopfPoint; allowed: None, or one of "
                             "reut.cycles.hopf_points(structure, load)")
    from .column import MAGNITUDE

    to = real("to", to, "N", "any", (0.0, MAGNITUDE[1]))
    if step is not None:  # the first arclength step
        step = real("step", step, "N", "positive", (0.0, MAGNITUDE[1]))
    if (isinstance(max_points, bool) or not isinstance(max_points, int | np.integer)
            or max_points < 2):
        raise ParameterError(f"max_points = {max_points!r}; allowed: an integer >= 2")
    if not isinstance(past_blade, bool | np.bool_):
        raise ParameterError(f"past_blade = {past_blade!r} is not a bool; allowed: True or "
                             "False")
    flows = _Flows(structure, load, method, rtol)
    _check_start(flows, start)
    if _past_blade(start, past_blade):
        return CycleBranch((start,), hopf, (), f"the start orbit is past the blade's end (|c| "
                           f"reaches {start.contact_reach:.3g} l3/2): no branch on the blade "
                           "from it", structure, load)
    span = to - start.P
    if span == 0:
        return CycleBranch((start,), hopf, (), "the target load is the start's", structure,
                           load)
    ds = abs(span) / 20 if step is None else float(step)
    if step is None and hopf is not None and start.P != hopf.P:
        ds = min(ds, 0.5 * abs(start.P - hopf.P))  # near the Hopf point the branch is steep
    ds_min, ds_max = ds / 256, max(4 * ds, abs(span) / 8)
    orbits = [start]
    X = _pack(start)
    m = len(start.state)
    # the first step at a fixed load (the tangent is not known yet), halved until it converges
    while True:
        P1 = start.P + math.copysign(ds, span)
        try:
            second = periodic_orbit(structure, load, P1, start.state, start.period,
                                    method=method, rtol=rtol)
            break
        except (ConvergenceError, ParameterError):
            ds /= 2
            if ds < ds_min:
                return CycleBranch((start,), hopf, (), f"no second orbit near P = "
                                   f"{start.P:.6g} N: the continuation cannot start",
                                   structure, load)
    bifs: list[dict] = []
    if _past_blade(second, past_blade):  # the first step, at a fixed load, checked alike
        end, reason = _to_blade_end(structure, load, start, second, method, rtol)
        _detect(start, end, np.ones(1), np.ones(1), 0, bifs)
        return CycleBranch((start, end), hopf, tuple(bifs), reason, structure, load)
    Y = _pack(second)
    tau = (Y - X) / np.linalg.norm(Y - X)
    orbits.append(second)
    X = Y
    reason = f"{max_points} orbits computed (max_points)"
    turns = 0  # the step's halvings for its turn
    while len(orbits) < max_points:
        Xp = X + ds * tau
        if (Xp[-1] - float(to)) * math.copysign(1.0, span) >= 0:
            # the last step lands on the target load itself, at a fixed load
            try:
                last = periodic_orbit(structure, load, float(to), X[:m], X[m], method=method,
                                      rtol=rtol)
            except (ConvergenceError, ParameterError):
                ds /= 2
                if ds < ds_min:
                    reason = f"the step size collapsed near P = {X[-1]:.6g} N (Newton failed)"
                    break
                continue
            reason = f"the target load {float(to):.6g} N reached"
            if _past_blade(last, past_blade):  # the last step, at a fixed load, checked alike
                last, reason = _to_blade_end(structure, load, orbits[-1], last, method, rtol)
            _detect(orbits[-1], last, tau, tau, len(orbits) - 1, bifs, orbits[-2])
            orbits.append(last)
            break
        fref = _field(_params(structure, load, X[-1]), X[:m])
        ok, Y, used = _correct(flows, X, Xp, tau, fref, True, tol, ds)
        if not ok:  # the chord method failed: Newton proper, a new Jacobian each iteration
            ok, Y, more = _correct(flows, X, Xp, tau, fref, False, tol, ds)
            used += more
        if not ok:
            ds /= 2
            if ds < ds_min:
                reason = f"the step size collapsed near P = {X[-1]:.6g} N (Newton failed)"
                break
            continue
        new_tau = (Y - X) / np.linalg.norm(Y - X)
        if float(np.dot(tau, new_tau)) < COS_TURN and turns < TURN_CUTS and ds / 2 >= ds_min:
            # the branch turned by more than TURN_ANGLE within the step: a shorter one, so
            # that a step cannot cut across a fold (review: 1-N steps down the friction
            # branch jumped over both its folds, 0.065 N apart, and put them at wrong loads);
            # at most TURN_CUTS times a step, as at a corner of the branch (the friction
            # law's kinks make some) the turn does not shrink with the step
            ds /= 2
            turns += 1
            continue
        turns = 0
        x0, T, P = Y[:m], Y[m], Y[m + 1]
        phi = flows.ends([x0], T, P)[0]
        M = _monodromy_exact(flows, x0, T, P)
        orbit = _orbit_figures(flows, x0, T, P, M, np.max(np.abs(phi - x0)))
        prev = orbits[-1]
        if (tau[-1] * new_tau[-1] < 0 and len(orbits) >= 2
                and max(orbits[-2].amplitudes) > max(prev.amplitudes) < max(orbit.amplitudes)
                and (float(np.dot(orbit.state, prev.state)) < 0.0
                     or max(prev.amplitudes) < 0.1 * max(max(o.amplitudes) for o in orbits)
                     or (hopf is not None and abs(prev.P - hopf.P)
                         <= 2.0 * max(abs(P - prev.P), abs(prev.P - orbits[-2].P))))):
            # no fold: the load turns back where the amplitude has a minimum, and the orbit
            # flips to its mirror image (alpha -> -alpha), or that minimum is below a tenth
            # of the branch's largest amplitude, or the turn is at the Hopf point's load
            # (within two steps; the mirror test alone missed turns where the orbit's phase
            # jumped, and the branch came back as a false fold, review): the branch has
            # passed through the equilibrium at a Hopf point. It ends at the smallest cycle,
            # as below.
            reason = f"the cycle shrank onto the equilibrium at P = {prev.P:.6g} N"
            break
        if _past_blade(orbit, past_blade):
            # the branch ends where the contact reaches the blade's end, found between the
            # last orbit on the blade and this first one past it
            orbit, reason = _to_blade_end(structure, load, prev, orbit, method, rtol)
            Y = _pack(orbit)
            new_tau = (Y - X) / np.linalg.norm(Y - X)
            _detect(prev, orbit, tau, new_tau, len(orbits) - 1, bifs, orbits[-2])
            orbits.append(orbit)
            break
        _detect(prev, orbit, tau, new_tau, len(orbits) - 1, bifs, orbits[-2])
        orbits.append(orbit)
        X, tau = Y, new_tau
        if max(orbit.amplitudes) < 1e-7:
            reason = f"the cycle shrank onto the equilibrium at P = {P:.6g} N"
            break
        if used <= 4:  # an easy step: a longer one next
            ds = min(ds * 1.5, ds_max)
    folds = {b["between"][0] for b in bifs if b["type"] == "fold"}
    # a real multiplier through +1 in the interval just before a fold's is the fold's own (it
    # passes +1 at the turning point, which may fall before the tangent's change is seen; the
    # fold's own interval is excluded in _detect)
    bifs = [b for b in bifs if not (b["type"] == "branch_point"
                                    and b["between"][0] + 1 in folds)]
    return CycleBranch(tuple(orbits), hopf, tuple(bifs), reason, structure, load)


def _past_blade(orbit: PeriodicOrbit, past_blade: bool) -> bool:
    """Whether ``orbit``'s contact passes the blade's end where the branch is to end there."""
    return bool(np.isfinite(orbit.contact_reach) and orbit.contact_reach >= 1.0
                and not past_blade)


def _to_blade_end(structure, load, inside: PeriodicOrbit, outside: PeriodicOrbit, method,
                  rtol: float) -> tuple[PeriodicOrbit, str]:
    """The branch's last orbit where it passes the blade's end between ``inside`` (on the
    blade) and ``outside`` (past it), every step alike (the first and last, at fixed loads,
    were not checked: a branch said to reach its target with its last orbit off the blade,
    review): the orbit at the end (:func:`_blade_end`), else ``outside``; and why the
    branch ends."""
    end = _blade_end(structure, load, inside, outside, method, rtol)
    if end is None:
        return outside, (f"the orbit leaves the blade between P = {inside.P:.6g} and "
                         f"{outside.P:.6g} N (|c| reaches {inside.contact_reach:.3g} and "
                         f"{outside.contact_reach:.3g} l3/2): the branch ends there")
    return end, (f"the orbit reaches the blade's end (|c| = l3/2) at P = {end.P:.6g} N: the "
                 "branch ends there")


def _blade_end(structure, load, inside: PeriodicOrbit, outside: PeriodicOrbit, method,
               rtol: float) -> PeriodicOrbit | None:
    """The orbit whose contact just reaches the blade's end, ``contact_reach = 1`` to 1e-6,
    between an orbit on the blade (``inside``) and one past it (``outside``): regula falsi
    (Illinois) on ``contact_reach(P) - 1``, each orbit converged by :func:`periodic_orbit` at a
    fixed load from the states interpolated between the two that bracket it. None where an
    orbit does not converge or the bracket is not closed in 30 orbits (a fold of the branch
    between the two, whose load is then not a function of the reach)."""
    a, b = inside, outside
    fa, fb = a.contact_reach - 1.0, b.contact_reach - 1.0
    side = 0
    for _ in range(30):
        w = fa / (fa - fb)
        P = a.P + w * (b.P - a.P)
        state = (1.0 - w) * np.asarray(a.state) + w * np.asarray(b.state)
        try:
            o = periodic_orbit(structure, load, P, state, (1.0 - w) * a.period + w * b.period,
                               method=method, rtol=rtol)
        except (ConvergenceError, ParameterError):
            return None
        f = o.contact_reach - 1.0
        if not np.isfinite(f):
            return None
        if abs(f) <= 1e-6:
            return o
        if f < 0.0:
            a, fa = o, f
            if side < 0:
                fb /= 2.0  # Illinois: the end kept twice in a row has its value halved
            side = -1
        else:
            b, fb = o, f
            if side > 0:
                fa /= 2.0
            side = 1
    return None


def _turning_load(o0: PeriodicOrbit, o1: PeriodicOrbit, o2: PeriodicOrbit) -> float:
    """The load of a fold at ``o1`` (the extreme load of the three orbits, the branch turning
    there) [N]: the vertex of the parabola ``P(s)`` through the three orbits, ``s`` the
    branch's arclength (the chord lengths between them, as the continuation measures it:
    monotone along the branch), when it turns the same way and lies within one step of
    ``o1``; else ``o1``'s load."""
    X0, X1, X2 = _pack(o0), _pack(o1), _pack(o2)
    s1 = float(np.linalg.norm(X1 - X0))
    s2 = s1 + float(np.linalg.norm(X2 - X1))
    P0, P1, P2 = o0.P, o1.P, o2.P
    if not (0.0 < s1 < s2):
        return float(P1)
    d1 = (P1 - P0) / s1  # divided differences
    d2 = (P2 - P1) / (s2 - s1)
    curv = (d2 - d1) / s2  # the parabola's leading coefficient
    if not curv or not np.isfinite(curv) or (curv < 0) != (P1 > P0):
        return float(P1)  # it turns the other way: no vertex to trust
    # P(s) = P0 + d1 s + curv s (s - s1); vertex where its slope d1 + curv (2 s - s1) is 0
    s_v = 0.5 * (s1 - d1 / curv)
    P_v = P0 + d1 * s_v + curv * s_v * (s_v - s1)
    reach = max(abs(P1 - P0), abs(P2 - P1))
    if not (0.0 <= s_v <= s2 and np.isfinite(P_v) and abs(P_v - P1) <= reach):
        return float(P1)
    return float(P_v)


def _correct(flows, X, Xp, tau, fref, chord: bool, tol: float, ds: float):
    """Newton's corrector of one continuation step from the prediction ``Xp``:
    ``(converged, Y, iterations)``. ``chord``: the Jacobian of the first iterate throughout
    (one flow per iteration after it), else a new one at every iterate."""
    m = X.size - 2
    Y = Xp.copy()
    J = None
    for it in range(10 if chord else 8):
        x0, T, P = Y[:m], Y[m], Y[m + 1]
        try:
            if J is None or not chord:
                phi, M, dP = _monodromy(flows, x0, T, P, with_P=True)
                J = np.zeros((m + 2, m + 2))
                J[:m, :m] = M - np.eye(m)
                J[:m, m] = _field(_params(flows.structure, flows.load, P), phi)
                J[:m, m + 1] = dP
                J[m, :m] = fref
                J[m + 1, :] = tau
            else:
                phi = flows.ends([x0], T, P)[0]
        except (ConvergenceError, ParameterError):  # a flow failed, or Newton wandered out
            return False, Y, it + 1                 # of range: a shorter step
        H = np.concatenate([phi - x0, [np.dot(x0 - X[:m], fref)], [np.dot(Y - Xp, tau)]])
        d = np.linalg.solve(J, -H)
        Y = Y + d
        if not np.all(np.isfinite(Y)):
            return False, Y, it + 1
        if np.max(np.abs(d)) < tol and np.max(np.abs(H[:m])) < 1e3 * tol:
            # the equilibrium is a "periodic orbit" of any period: a step that falls onto it
            # is a failed step (a shorter one follows), not the end of the branch; and a step
            # must stay a step: near the predicted point, the period near the last one
            ok = (np.linalg.norm(Y[:m]) > 1e-3 * np.linalg.norm(X[:m])
                  and 0.5 * X[m] < Y[m] < 2.0 * X[m]
                  and np.linalg.norm(Y - X) < 10.0 * abs(ds))
            return ok, Y, it + 1
    return False, Y, 10 if chord else 8


def _detect(a: PeriodicOrbit, b: PeriodicOrbit, tau_a, tau_b, i: int, out: list,
            before: PeriodicOrbit | None = None) -> None:
    """Bifurcations between consecutive orbits ``a`` and ``b`` (their nontrivial multipliers);
    a fold at its turning load (:func:`_turning_load`, with the orbit ``before`` ``a``)."""
    where = {"P": 0.5 * (a.P + b.P), "between": [i, i + 1]}
    if tau_a[-1] * tau_b[-1] < 0:
        P = _turning_load(before, a, b) if before is not None else where["P"]
        out.append({"type": "fold", **where, "P": P})
    ma, mb = np.array(a.floquet[1:]), np.array(b.floquet[1:])

    def below_minus_one(mu):
        return int(np.count_nonzero((np.abs(mu.imag) < 1e-9) & (mu.real < -1.0)))

    def complex_outside(mu):
        return int(np.count_nonzero((np.abs(mu.imag) >= 1e-9) & (np.abs(mu) > 1.0)))

    def above_plus_one(mu):
        return int(np.count_nonzero((np.abs(mu.imag) < 1e-9) & (mu.real > 1.0)))

    if below_minus_one(ma) != below_minus_one(mb):
        out.append({"type": "period_doubling", **where})
    if above_plus_one(ma) != above_plus_one(mb) and not tau_a[-1] * tau_b[-1] < 0:
        # a real multiplier through +1 without a fold: a branch point of cycles (the column's
        # symmetry alpha -> -alpha makes symmetry-breaking pitchforks of cycles generic)
        out.append({"type": "branch_point", **where})
    if complex_outside(ma) != complex_outside(mb):
        out.append({"type": "neimark_sacker", **where})

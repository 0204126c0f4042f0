"""The state-dependent physics of a planar chain of N rigid links, written once.

Everything that depends on the configuration ``alpha = (alpha_1..alpha_N)`` [rad] and the angular
velocities ``omega`` [rad/s] lives here, in one definition each:

* the contact distance ``c`` of the blade's point on the ``e1`` axis (Eq. (2) for N = 2);
* the sliding speed of that point along ``e1`` (Eqs. (3) and (33));
* the regularised friction coefficient ``mu(v_rel)`` and its slope (Eq. (32));
* the generalised forces ``Q`` of the five loads (Table 1, Eqs. (5)-(6), Appendix A) and their
  derivatives with respect to ``alpha`` and ``omega``;
* the equations of motion (Eq. (10) for N = 2) as a first-order vector field and its Jacobian;
* observables: head position, kinetic and elastic energy, the load's power, event margins.

Why this form. The same functions serve three callers without being copied:

1. the compiled integrators: :mod:`reut._kernels` registers them with numba
   (``numba.extending.register_jitable``) and inlines them into the compiled loops;
2. the numpy API (:mod:`reut.loads`, :mod:`reut.dynamics`, :mod:`reut.simulate`): the
   *elementwise* functions take ``alpha`` of shape ``(N, ...)`` and evaluate on whole
   trajectories at once (they use only ``numpy`` ufuncs and arithmetic that act on scalars and
   arrays alike, no data-dependent branches);
3. checks and reference solvers (``scipy.integrate.solve_ivp``, the sympy derivation in the
   tests): the scalar functions run as plain Python.

The constant structure of the chain (the mass coefficients ``m_ij``, the hinge matrices ``K`` and
``C``) is in :mod:`reut.chain`; the linear load matrices ``L`` of Eq. (12) are the derivative
``-dQ/dalpha`` at the straight configuration computed here (:func:`force_jacobian`), so that the
linear analysis and the nonlinear dynamics share one definition of every load.

Parameter vector ``p`` (float64, SI units), built by :func:`reut.dynamics.pack`::

    p[0] N        p[1] load code (0 dead, 1 Ziegler, 2 contact, 3 Reut, 4 friction; 5 the stick
                  mode of the exact Coulomb law, set by its driver only)
    p[2] P [N]    p[3] R [N]    p[4] mu_s [-]   p[5] mu_d [-]   p[6] v_p [m/s]
    p[7] eps [-]  p[8] law (0 martins, 1 tanh, 2 stribeck, 3 coulomb)   p[9] blade length [m]
    p[10 : 10+N]        link lengths l_i [m]
    p[10+N : 10+2N]     hinge stiffnesses k_i [N m/rad] (hinge 1 is the clamp)
    p[10+2N : 10+3N]    hinge viscosities c_i [N m s/rad]
    p[10+3N : 10+3N+N^2]  mass coefficients m_ij [kg m^2], row-major

Model (the paper's Sect. 2 generalised to N links): link ``i`` makes the angle ``alpha_i`` with
``e1``; hinge ``i`` joins link ``i - 1`` (the clamp for ``i = 1``) to link ``i`` with the moment
``k_i theta_i + c_i theta_i'``, ``theta_i = alpha_i - alpha_(i-1)``; the kinetic energy is
``T = 1/2 sum_ij m_ij cos(alpha_i - alpha_j) omega_i omega_j``; the rigid blade is centred at the
tip, orthogonal to link N. Loads: dead ``-P e1`` at the tip; Ziegler ``-P e_r^(N)`` at the tip;
contact: orthogonal to the blade at the blade's point on the ``e1`` axis with ``e1``-component
``-P``; Reut ``-P e1`` at that point; friction: the Reut load with ``P = R mu(v_rel)``.
"""

from __future__ import annotations

import math

import numpy as np

# -- layout of the parameter vector --------------------------------------------------------------
HEADER = 10
DEAD, ZIEGLER, CONTACT, REUT, FRICTION = 0, 1, 2, 3, 4
#: Load code of the stick mode of the exact Coulomb law (set by its driver, never packed).
STICK = 5
#: Friction-law code of exact Coulomb friction (``p[8]``): no regularisation.
COULOMB = 3


def workspace_size(n):
    """Length of the scratch array that :func:`rhs` and :func:`jacobian` need."""
    return n * n + 4 * n


# -- elementwise functions (scalars in compiled code, arrays of samples in numpy) ---------------
def contact_distance(p, a):
    """Distance ``c`` from the tip to the blade's point on the ``e1`` axis [m].

    ``c = (sum_j l_j sin alpha_j) / cos alpha_N``; Eq. (2) for N = 2.
    """
    n = int(p[0])
    acc = 0.0
    for j in range(n):
        acc = acc + p[HEADER + j] * np.sin(a[j])
    return acc / np.cos(a[n - 1])


def sliding_speed(p, a, w, v_p, wo=0):
    """Speed along ``e1`` of the blade's material point on the axis, plus ``v_p`` [m/s].

    ``v_p + sum_(j<N) l_j sin(alpha_j) (omega_N - omega_j)``: Eq. (33) for N = 2 (``v_p = 0``
    gives the speed in the fixed frame, the ``e1`` component of Eq. (3)). ``omega_j`` is
    ``w[wo + j]`` (compiled callers pass the whole state with ``wo = N``).
    """
    n = int(p[0])
    acc = v_p
    for j in range(n - 1):
        acc = acc + p[HEADER + j] * np.sin(a[j]) * (w[wo + n - 1] - w[wo + j])
    return acc


def friction_mu(p, v):
    """Regularised friction coefficient ``mu`` at the sliding speed ``v`` [m/s] (Eq. (32)).

    Written on ``v`` and the band half-width ``eps |v_p|`` [m/s]; laws of
    :mod:`reut.friction`: 0 Martins et al. ``mu_d sgn_e``, 1 ``mu_d tanh(2 v / band)``,
    2 Stribeck (``mu_s`` in the band, decaying to ``mu_d`` outside it); 3 exact Coulomb
    ``mu_d sign(v)``, the slip modes of the event-driven law (its stick mode is
    :func:`stick_force`). Branch-free, so that it also evaluates on arrays.
    """
    mu_s, mu_d, law = p[4], p[5], p[8]
    if law == 3.0:
        return mu_d * np.sign(v)
    band = p[7] * abs(p[6])
    x = np.minimum(np.maximum(v, -band), band) / band  # clipped first: no overflow
    g = x * (2.0 - np.abs(x))
    if law == 1.0:
        return mu_d * np.tanh(2.0 * v / band)
    if law == 2.0:
        ax = np.abs(v) / band
        outside = np.sign(v) * (mu_d + (mu_s - mu_d) * np.exp(-(np.maximum(ax, 1.0) - 1.0)))
        pick = (ax >= 1.0) * 1.0  # exact 0 or 1: the blend selects one branch exactly
        return (1.0 - pick) * (mu_s * g) + pick * outside
    return g * mu_d


def load_value(p, a, w, wo=0):
    """Magnitude ``P`` of the load [N]: ``p[2]``, or ``R mu(v_rel)`` for the friction load."""
    if int(p[1]) == FRICTION:
        return p[3] * friction_mu(p, sliding_speed(p, a, w, p[6], wo))
    return p[2] + 0.0 * a[0]


def generalised_forces(p, P, a, out, oo=0):
    """Generalised forces ``Q_i = P . d w / d alpha_i`` of the load of magnitude ``P`` [N m].

    Written into ``out[oo + 0 .. oo + N-1]``; Table 1 (nonlinear columns times ``l1``, ``l2``)
    for N = 2. One small function per load (compiled code optimises each on its own).
    """
    code = int(p[1])
    if code == DEAD:
        forces_dead(p, P, a, out, oo)
    elif code == ZIEGLER:
        forces_ziegler(p, P, a, out, oo)
    elif code == CONTACT:
        forces_contact(p, P, a, out, oo)
    else:
        forces_reut(p, P, a, out, oo)


def forces_dead(p, P, a, out, oo):
    """Dead load ``-P e1`` at the tip: ``Q_i = l_i P sin(alpha_i)``."""
    n = int(p[0])
    for i in range(n):
        out[oo + i] = p[HEADER + i] * P * np.sin(a[i])


def forces_ziegler(p, P, a, out, oo):
    """Ziegler's follower ``-P e_r^(N)`` at the tip: ``Q_i = l_i P sin(alpha_i - alpha_N)``."""
    n = int(p[0])
    last = n - 1
    for i in range(last):
        out[oo + i] = p[HEADER + i] * P * np.sin(a[i] - a[last])
    out[oo + last] = 0.0 * P * a[last]


def forces_contact(p, P, a, out, oo):
    """Frictionless contact on the blade, ``e1`` component ``-P`` (Eq. (43) for N = 2)."""
    n = int(p[0])
    last = n - 1
    cn = np.cos(a[last])
    tn = np.tan(a[last])
    s = 0.0
    for i in range(n):
        s = s + p[HEADER + i] * np.sin(a[i])
    for i in range(last):
        out[oo + i] = p[HEADER + i] * P * (np.sin(a[i]) - np.cos(a[i]) * tn)
    out[oo + last] = -P * s / (cn * cn)


def forces_reut(p, P, a, out, oo):
    """Reut (and friction): ``-P e1`` at the blade's point on the ``e1`` axis (Eq. (8))."""
    n = int(p[0])
    last = n - 1
    q = 0.0 * P * a[last]
    for i in range(last):
        out[oo + i] = p[HEADER + i] * P * np.sin(a[i])
        q = q + out[oo + i]
    out[oo + last] = -q


def joint_position(p, a, k):
    """Position ``(x, y)`` of the far end of link ``k`` [m] (0: the clamp, N: the tip).

    ``sum_(i<k) l_i (cos alpha_i, sin alpha_i)``.
    """
    x = 0.0
    y = 0.0
    for i in range(k):
        x = x + p[HEADER + i] * np.cos(a[i])
        y = y + p[HEADER + i] * np.sin(a[i])
    return x, y


def head_position(p, a):
    """Position ``(x, y)`` of the tip [m]: ``sum_i l_i (cos alpha_i, sin alpha_i)``."""
    return joint_position(p, a, int(p[0]))


def kinetic_energy(p, a, w):
    """Kinetic energy ``1/2 sum_ij m_ij cos(alpha_i - alpha_j) omega_i omega_j`` [J]."""
    n = int(p[0])
    m0 = HEADER + 3 * n
    acc = 0.0
    for i in range(n):
        acc = acc + p[m0 + i * n + i] * w[i] * w[i]
        for j in range(i + 1, n):
            acc = acc + 2.0 * p[m0 + i * n + j] * np.cos(a[i] - a[j]) * w[i] * w[j]
    return 0.5 * acc


def elastic_energy(p, a):
    """Elastic energy of the hinges ``1/2 sum_i k_i theta_i^2`` [J]."""
    n = int(p[0])
    acc = 0.0
    prev = 0.0
    for i in range(n):
        th = a[i] - prev
        acc = acc + 0.5 * p[HEADER + n + i] * th * th
        prev = a[i]
    return acc


def max_abs_angle(p, a):
    """``max_i |alpha_i|`` [rad] (scalar states only)."""
    n = int(p[0])
    m = 0.0
    for i in range(n):
        m = max(m, abs(a[i]))
    return m


# -- the vector field and its Jacobian (scalar states) -------------------------------------------
def rhs(p, y, f, ws):
    """First-order equations of motion ``y' = f(y)``, ``y = (alpha, omega)``.

    The load's magnitude is :func:`load_value`, or, for the stick mode of the exact Coulomb
    law (load code :data:`STICK`), the constraint force :func:`stick_force`; the motion for a
    given magnitude is :func:`motion`. ``ws`` is scratch space of :func:`workspace_size`
    floats.
    """
    n = int(p[0])
    if int(p[1]) == STICK:
        P = stick_force(p, y, f, ws)
        fo = n * n + 2 * n
        for i in range(n, 2 * n):
            f[i] = f[i] + P * (ws[fo + i] - f[i])
        return
    motion(p, load_value(p, y, y, n), y, f, 0, ws)


def motion(p, P, y, f, fo, ws):
    """The vector field at the load magnitude ``P`` [N], into ``f[fo:fo + 2N]``.

    ``M(alpha) alpha'' = Q(alpha, omega) - g(alpha, omega) - hinge(alpha, omega)`` with
    ``M_ij = m_ij cos(alpha_i - alpha_j)``, the centripetal terms
    ``g_i = sum_j m_ij sin(alpha_i - alpha_j) omega_j^2`` and the hinge moments; Eq. (10) for
    N = 2. Uses ``ws[0 : N^2 + 2N]``. Arrays are indexed with offsets, never sliced: slices
    cost reference counts in compiled code.
    """
    n = int(p[0])
    m0 = HEADER + 3 * n
    ro = 0  # residual r in ws[0:n], forces Q in ws[n:2n], matrix in ws[2n:2n+n^2]
    qo = n
    mo = 2 * n
    generalised_forces(p, P, y, ws, qo)
    for i in range(n):
        ws[mo + i * n + i] = p[m0 + i * n + i]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            if j != i:
                d = y[i] - y[j]
                acc += p[m0 + i * n + j] * y[n + j] * y[n + j] * math.sin(d)
                if j > i:
                    cij = p[m0 + i * n + j] * math.cos(d)
                    ws[mo + i * n + j] = cij
                    ws[mo + j * n + i] = cij
        th = y[i] - (y[i - 1] if i > 0 else 0.0)
        dth = y[n + i] - (y[n + i - 1] if i > 0 else 0.0)
        acc += p[HEADER + n + i] * th
        if i + 1 < n:
            acc -= p[HEADER + n + i + 1] * (y[i + 1] - y[i])
        acc += p[HEADER + 2 * n + i] * dth
        if i + 1 < n:
            acc -= p[HEADER + 2 * n + i + 1] * (y[n + i + 1] - y[n + i])
        ws[ro + i] = ws[qo + i] - acc
    for i in range(n):
        f[fo + i] = y[n + i]
    solve_spd(ws, mo, ws, ro, n, f, fo + n)


# -- exact Coulomb friction: the stick mode --------------------------------------------------------
def sliding_acceleration(p, a, w, acc, wo=0, ao=0):
    """Rate of change of the sliding speed, ``d v_rel / dt`` [m/s^2], given the angular
    accelerations ``acc[ao:ao + N]`` [rad/s^2]: the time derivative of Eq. (33),
    ``sum_(j<N) l_j (cos(alpha_j) omega_j (omega_N - omega_j) + sin(alpha_j) (acc_N - acc_j))``.
    """
    n = int(p[0])
    last = n - 1
    out = 0.0 * a[0]
    for j in range(last):
        lj = p[HEADER + j]
        out = out + lj * (np.cos(a[j]) * w[wo + j] * (w[wo + last] - w[wo + j])
                          + np.sin(a[j]) * (acc[ao + last] - acc[ao + j]))
    return out


def stick_force(p, y, f, ws):
    """Magnitude ``P`` [N] of the friction load that keeps the contact stuck, ``d v_rel/dt = 0``.

    The equations of motion are affine in the load's magnitude (the Reut load's forces are
    ``P G(alpha)``, Table 1), so the constraint force follows from two evaluations of
    :func:`motion`: at ``P = 0`` (into ``f``) and at ``P = 1`` N (into ``ws[N^2 + 2N:]``),
    ``P = -s_0 / (s_1 - s_0)`` with ``s_k`` their :func:`sliding_acceleration`. ``ws`` needs
    :func:`workspace_size` floats.
    """
    s0, s1 = stick_terms(p, y, f, ws)
    return -s0 / (s1 - s0)


def stick_terms(p, y, f, ws):
    """``(s_0, s_1)``: ``d v_rel/dt`` [m/s^2] at the load ``P = 0`` and ``P = 1`` N, from
    :func:`motion` (into ``f`` and ``ws[N^2 + 2N:]``); the pieces of :func:`stick_force`,
    :func:`stick_margin` and :func:`project_stick`."""
    n = int(p[0])
    fo = n * n + 2 * n
    motion(p, 0.0, y, f, 0, ws)
    motion(p, 1.0, y, ws, fo, ws)
    return (sliding_acceleration(p, y, y, f, n, n),
            sliding_acceleration(p, y, y, ws, n, fo + n))


def stick_margin(p, y, f, ws):
    """How far the contact is from slipping in stick, ``mu_s R |s_1 - s_0| - |s_0|`` [m/s^2].

    Positive exactly when ``|P_stick| < mu_s R`` (:func:`stick_force` is ``-s_0 / (s_1 -
    s_0)``), and continuous where ``P_stick`` is not: its pole, where the contact force loses
    its lever (``s_1 - s_0 -> 0``), is a zero of the margin crossed before, not a sign change
    through infinity that an integrator's step can jump over. ``ws`` needs
    :func:`workspace_size` floats.
    """
    s0, s1 = stick_terms(p, y, f, ws)
    return p[4] * p[3] * abs(s1 - s0) - abs(s0)


def project_stick(p, y, f, ws):
    """Project the state onto the stick manifold ``v_rel = 0``, in place (entering stick).

    The angular velocities change along ``M^-1 G`` (the response to the contact's own force),
    ``omega <- omega + m M^-1 G`` with ``m`` such that Eq. (33) gives ``v_rel = 0``: the
    velocity jump of a tangential impulse at the contact, which is also the smallest change in
    the kinetic-energy norm. ``f`` and ``ws`` are scratch (``2N`` and :func:`workspace_size`
    floats).
    """
    n = int(p[0])
    fo = n * n + 2 * n
    s0, s1 = stick_terms(p, y, f, ws)
    v = sliding_speed(p, y, y, p[6], n)
    m = -v / (s1 - s0)
    for i in range(n):
        y[n + i] = y[n + i] + m * (ws[fo + n + i] - f[n + i])


def solve_spd(mat, mo, b, bo, n, x, xo):
    """Solve ``A x = b`` for a symmetric positive definite ``n x n`` matrix ``A``.

    ``A`` is ``mat[mo:mo + n^2]`` (row-major), ``b`` is ``b[bo:bo + n]``, the solution goes to
    ``x[xo:xo + n]``. Cramer's rule for n <= 2, else an in-place Cholesky factorisation (``A``
    is overwritten).
    """
    if n == 1:
        x[xo] = b[bo] / mat[mo]
        return
    if n == 2:
        m11, m12, m22 = mat[mo], mat[mo + 1], mat[mo + 3]
        det = m11 * m22 - m12 * m12
        b0, b1 = b[bo], b[bo + 1]
        x[xo] = (m22 * b0 - m12 * b1) / det
        x[xo + 1] = (m11 * b1 - m12 * b0) / det
        return
    for j in range(n):
        s = mat[mo + j * n + j]
        for k in range(j):
            s -= mat[mo + j * n + k] * mat[mo + j * n + k]
        d = math.sqrt(s)
        mat[mo + j * n + j] = d
        for i in range(j + 1, n):
            s = mat[mo + i * n + j]
            for k in range(j):
                s -= mat[mo + i * n + k] * mat[mo + j * n + k]
            mat[mo + i * n + j] = s / d
    for i in range(n):
        s = b[bo + i]
        for k in range(i):
            s -= mat[mo + i * n + k] * x[xo + k]
        x[xo + i] = s / mat[mo + i * n + i]
    for i in range(n - 1, -1, -1):
        s = x[xo + i]
        for k in range(i + 1, n):
            s -= mat[mo + k * n + i] * x[xo + k]
        x[xo + i] = s / mat[mo + i * n + i]


def friction_dmu(p, v):
    """Slope ``d mu / d v`` of :func:`friction_mu` [s/m] (scalar). Branch-free in ``v``, as
    :func:`friction_mu`, so that :mod:`reut._codegen` can trace it."""
    mu_s, mu_d, law = p[4], p[5], p[8]
    if law == 3.0:  # Coulomb: the slope is zero in slip (stick is a constraint, not a slope)
        return 0.0
    band = p[7] * abs(p[6])
    if law == 1.0:
        t = math.tanh(2.0 * v / band)
        return mu_d * (2.0 / band) * (1.0 - t * t)
    ax = abs(v) / band
    pick = (ax >= 1.0) * 1.0  # exact 0 or 1: the blend selects one branch exactly
    inside = (2.0 - 2.0 * np.minimum(ax, 1.0)) / band * (mu_s if law == 2.0 else mu_d)
    if law == 2.0:
        outside = -(mu_s - mu_d) * math.exp(-(np.maximum(ax, 1.0) - 1.0)) / band
    else:
        outside = 0.0 * ax
    return (1.0 - pick) * inside + pick * outside


def force_jacobian(p, a, w, dqa, dqw, ws):
    """Derivatives of the generalised forces, ``dQ_i/dalpha_j`` and ``dQ_i/domega_j``.

    Written row-major into ``dqa`` and ``dqw`` (``n x n`` each) [N m/rad, N m s/rad]; the
    magnitude ``P`` is that of the load (``R mu(v_rel)`` for friction, whose dependence on the
    state enters through the sliding speed). ``ws`` needs ``2 n`` floats.
    """
    n = int(p[0])
    code = int(p[1])
    last = n - 1
    for k in range(n * n):
        dqa[k] = 0.0
        dqw[k] = 0.0
    P = load_value(p, a, w)
    if code == DEAD:
        for i in range(n):
            dqa[i * n + i] = p[HEADER + i] * P * math.cos(a[i])
    elif code == ZIEGLER:
        for i in range(last):
            g = p[HEADER + i] * P * math.cos(a[i] - a[last])
            dqa[i * n + i] = g
            dqa[i * n + last] = -g
    elif code == CONTACT:
        cn = math.cos(a[last])
        tn = math.tan(a[last])
        s = 0.0
        for i in range(n):
            s += p[HEADER + i] * math.sin(a[i])
        for i in range(last):
            li = p[HEADER + i]
            dqa[i * n + i] = li * P * (math.cos(a[i]) + math.sin(a[i]) * tn)
            dqa[i * n + last] = -li * P * math.cos(a[i]) / (cn * cn)
        for j in range(n):
            dqa[last * n + j] = -P * p[HEADER + j] * math.cos(a[j]) / (cn * cn)
        dqa[last * n + last] += -P * 2.0 * s * math.sin(a[last]) / (cn * cn * cn)
    else:
        for i in range(last):
            g = p[HEADER + i] * P * math.cos(a[i])
            dqa[i * n + i] = g
            dqa[last * n + i] = -g
        if code == FRICTION:
            # Q = P(v) G(alpha): add G dP/dy, with dP/dv = R mu'(v)
            v = sliding_speed(p, a, w, p[6])
            dP = p[3] * friction_dmu(p, v)
            G = ws[0:n]
            dv = ws[n:2 * n]
            gl = 0.0
            for i in range(last):
                G[i] = p[HEADER + i] * math.sin(a[i])
                gl += G[i]
            G[last] = -gl
            # dv/dalpha_j = l_j cos(alpha_j) (omega_N - omega_j), dv/domega_j = -l_j sin(alpha_j)
            for j in range(last):
                dv[j] = p[HEADER + j] * math.cos(a[j]) * (w[last] - w[j])
            dv[last] = 0.0
            for i in range(n):
                for j in range(n):
                    dqa[i * n + j] += G[i] * dP * dv[j]
            for i in range(n):
                for j in range(last):
                    dqw[i * n + j] += G[i] * dP * (-p[HEADER + j] * math.sin(a[j]))
                dqw[i * n + last] += G[i] * dP * gl


def rhs_jacobian(p, y, f, jac, ws):
    """:func:`rhs` and :func:`jacobian` at one state, into ``f`` and ``jac``: what a
    Rosenbrock driver needs at each accepted point (the two kernels traced as one share their
    sines, cosines and the mass matrix's solve)."""
    rhs(p, y, f, ws)
    jacobian(p, y, jac, ws)


def jacobian(p, y, jac, ws):
    """Jacobian ``df/dy`` of :func:`rhs`, row-major ``2N x 2N`` [1/s, 1/s^2, ...].

    ``d alpha''/dy = M^-1 (dr/dy - (dM/dy) alpha'')``, with the residual ``r`` of :func:`rhs`
    and ``alpha''`` from :func:`rhs`. ``ws`` needs :func:`workspace_size` floats.
    """
    n = int(p[0])
    n2 = 2 * n
    m0 = HEADER + 3 * n
    a = y[0:n]
    w = y[n:n2]
    f = np.empty(n2)
    rhs(p, y, f, ws)
    acc = f[n:n2]  # alpha''
    dqa = np.empty(n * n)
    dqw = np.empty(n * n)
    mat = np.empty(n * n)
    col = np.empty(n)
    sol = np.empty(n)
    force_jacobian(p, a, w, dqa, dqw, np.empty(2 * n))
    for k in range(n2 * n2):
        jac[k] = 0.0
    for i in range(n):
        jac[i * n2 + n + i] = 1.0
    for jj in range(n2):
        j = jj if jj < n else jj - n
        for i in range(n):
            if jj < n:
                v = dqa[i * n + j]
                # centripetal g_i = sum_k m_ik sin(a_i - a_k) w_k^2, and the inertia
                # -(dM/dalpha_j alpha'')_i, with M_ik = m_ik cos(a_i - a_k)
                if i == j:
                    for k in range(n):
                        if k != i:
                            d = a[i] - a[k]
                            v -= p[m0 + i * n + k] * math.cos(d) * w[k] * w[k]
                            v += p[m0 + i * n + k] * math.sin(d) * acc[k]
                else:
                    d = a[i] - a[j]
                    v += p[m0 + i * n + j] * math.cos(d) * w[j] * w[j]
                    v -= p[m0 + i * n + j] * math.sin(d) * acc[j]
                v -= hinge_entry(p, HEADER + n, n, i, j)
            else:
                v = dqw[i * n + j]
                if i != j:
                    v -= 2.0 * p[m0 + i * n + j] * math.sin(a[i] - a[j]) * w[j]
                v -= hinge_entry(p, HEADER + 2 * n, n, i, j)
            col[i] = v
        for i in range(n):
            mat[i * n + i] = p[m0 + i * n + i]
            for k in range(i + 1, n):
                cik = p[m0 + i * n + k] * math.cos(a[i] - a[k])
                mat[i * n + k] = cik
                mat[k * n + i] = cik
        solve_spd(mat, 0, col, 0, n, sol, 0)
        for i in range(n):
            jac[(n + i) * n2 + jj] = sol[i]


def hinge_entry(p, off, n, i, j):
    """Entry ``(i, j)`` of the hinge matrix (stiffness or viscosity) stored at ``p[off:]``.

    ``X_ii = x_i + x_(i+1)``, ``X_i,i+1 = X_i+1,i = -x_(i+1)`` (``x_(N+1) = 0``), Eq. (12).
    """
    if i == j:
        return p[off + i] + (p[off + i + 1] if i + 1 < n else 0.0)
    if j == i + 1:
        return -p[off + j]
    if i == j + 1:
        return -p[off + i]
    return 0.0

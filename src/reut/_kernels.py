"""Compiled kernels (numba): the right-hand side of (nonlinearazzo) and Dormand-Prince 5(4).

Why a hand-written integrator: the frictional Reut column is stiff while the blade creeps in
the regularisation band (99.7 % of the explicit steps, about 2 million right-hand-side
evaluations per 10 s run), so a Python-level integrator (``scipy.integrate.solve_ivp``) spends
almost all of its time in interpreter overhead (about 400x the C reference). Compiling the
whole loop -- stages, error control, events located on the dense output and output on a grid
-- brings one trajectory to the speed of C while keeping scipy's algorithm, so that results
and step counts can be cross-checked against ``solve_ivp(method="RK45")``.

The algorithm follows scipy's ``RK45`` line by line: the Dormand-Prince tableau with FSAL, the
RMS error norm with ``scale = atol + max(|y|, |y_new|) rtol``, safety 0.9, step factors in
[0.2, 10] with exponent -1/5 and no growth right after a rejection, the same first-step
heuristic, and the 4th-order dense output of Shampine (scipy's ``P`` matrix). A non-finite
error estimate counts as a rejection (factor 0.2), so that a blow-up ends in a reported failure
and never in NaN output; the kernels use numba's ``error_model="numpy"``, so that a division by
zero gives inf or NaN (caught by that rule) instead of raising inside the loop.

Parameters come as one flat float64 vector (layout :data:`reut.dynamics.PARAM_NAMES`) plus an
integer load code (0 dead, 1 Ziegler, 2 contact, 3 Reut, 4 friction), never as closures, so that
one compiled kernel serves every parameter set and numba's on-disk cache (``cache=True``) serves
every process. The right-hand side and the integrator live in this one module on purpose:
numba's cache does not track changes in the modules a cached function calls.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# -- parameter indices (keep in step with reut.dynamics.PARAM_NAMES) ---------------------------
# 0 M11, 1 M12, 2 M22, 3 k1, 4 k2, 5 c1, 6 c2, 7 l1, 8 l2, 9 l3,
# 10 P, 11 R, 12 mu_s, 13 mu_d, 14 v_p, 15 eps, 16 law

#: Kernel status codes.
COMPLETED, OFF_BLADE, ANGLE_LIMIT = 0, 1, 2
STEP_TOO_SMALL, MAX_STEPS, NON_FINITE = -1, -2, -3


@njit(cache=True, inline="always", error_model="numpy")
def friction_mu(vr, p):
    """Regularised friction coefficient at the sliding speed ``vr`` [m/s] (reut.friction laws).

    Written on ``vr`` and the band half-width ``eps |v_p|`` [m/s] (the same law as on
    ``x = vr / |v_p|`` with ``e = eps``), with the C reference's rounding.
    """
    mu_s, mu_d, law = p[12], p[13], p[16]
    band = p[15] * abs(p[14])
    if law == 1.0:
        return mu_d * math.tanh(2.0 * vr / band)
    avr = abs(vr)
    if avr >= band:
        s = 1.0 if vr > 0.0 else -1.0
        if law == 2.0:
            return s * (mu_d + (mu_s - mu_d) * math.exp(-(avr - band) / band))
        return s * mu_d
    g = (vr / band) * (2.0 - avr / band)
    if law == 2.0:
        return g * mu_s
    return g * mu_d


@njit(cache=True, inline="always", error_model="numpy")
def rhs(a1, a2, w1, w2, p, code):
    """Right-hand side of (nonlinearazzo): ``(w1, w2, a1'', a2'')``."""
    l1 = p[7]
    d = a1 - a2
    s = math.sin(d)
    c = math.cos(d)
    if code == 3 or code == 4:
        sa1 = math.sin(a1)
        if code == 3:
            P = p[10]
        else:
            P = p[11] * friction_mu(p[14] + l1 * sa1 * (w2 - w1), p)
        q1 = l1 * P * sa1
        q2 = -q1
    elif code == 0:
        q1 = l1 * p[10] * math.sin(a1)
        q2 = p[8] * p[10] * math.sin(a2)
    elif code == 1:
        q1 = l1 * p[10] * s
        q2 = 0.0
    else:
        ca2 = math.cos(a2)
        q1 = l1 * p[10] * (math.sin(a1) - math.cos(a1) * math.tan(a2))
        q2 = -p[10] * (l1 * math.sin(a1) + p[8] * math.sin(a2)) / (ca2 * ca2)
    M11, M12, M22 = p[0], p[1], p[2]
    k1, k2, c1, c2 = p[3], p[4], p[5], p[6]
    r1 = q1 - (M12 * w2 * w2 * s + k1 * a1 + k2 * d + c1 * w1 + c2 * (w1 - w2))
    r2 = q2 - (-M12 * w1 * w1 * s - k2 * d - c2 * (w1 - w2))
    m12 = M12 * c
    det = M11 * M22 - m12 * m12
    return w1, w2, (M22 * r1 - m12 * r2) / det, (M11 * r2 - m12 * r1) / det


@njit(cache=True, error_model="numpy")
def rhs_array(y, p, code):
    """The right-hand side on a state array, for tests and callers outside the kernels."""
    f0, f1, f2, f3 = rhs(y[0], y[1], y[2], y[3], p, code)
    return np.array([f0, f1, f2, f3])


@njit(cache=True, inline="always", error_model="numpy")
def _margin(y, p, which, alpha_max):
    """Event functions, positive inside: 0 blade ``l3/2 - |c|``, 1 ``alpha_max - max|alpha|``."""
    if which == 0:
        c = (p[7] * math.sin(y[0]) + p[8] * math.sin(y[1])) / math.cos(y[1])
        return 0.5 * p[9] - abs(c)
    return alpha_max - max(abs(y[0]), abs(y[1]))


# -- Dormand-Prince 5(4) tableau, as scipy.integrate.RK45 --------------------------------------
_C = np.array([0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40, 9.0 / 40, 0.0, 0.0, 0.0],
    [44.0 / 45, -56.0 / 15, 32.0 / 9, 0.0, 0.0],
    [19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0.0],
    [9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656],
])
_B = np.array([35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84])
_E = np.array([-71.0 / 57600, 0.0, 71.0 / 16695, -71.0 / 1920, 17253.0 / 339200, -22.0 / 525,
               1.0 / 40])
_P = np.array([
    [1.0, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608,
     -12715105075.0 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933,
     87487479700.0 / 32700410799],
    [0.0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304,
     -10690763975.0 / 1880347072],
    [0.0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408,
     701980252875.0 / 199316789632],
    [0.0, -282668133.0 / 205662961, 2019193451.0 / 616988883, -1453857185.0 / 822651844],
    [0.0, 40617522.0 / 29380423, -110615467.0 / 29380423, 69997945.0 / 29380423],
])

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EXPONENT = -1.0 / 5.0


@njit(cache=True, inline="always", error_model="numpy")
def _dense_coefficients(K, Q):
    for i in range(4):
        for k in range(4):
            q = 0.0
            for j in range(7):
                q += K[j, i] * _P[j, k]
            Q[i, k] = q


@njit(cache=True, inline="always", error_model="numpy")
def _dense(tq, t_old, h, y_old, Q, out):
    x = (tq - t_old) / h
    p1 = x
    p2 = x * x
    p3 = p2 * x
    p4 = p3 * x
    for i in range(4):
        out[i] = y_old[i] + h * (Q[i, 0] * p1 + Q[i, 1] * p2 + Q[i, 2] * p3 + Q[i, 3] * p4)


@njit(cache=True, error_model="numpy")
def dopri45(y0, t_end, p, code, rtol, atol, t_eval, first_step, max_step, max_steps,
            off_blade, alpha_max):
    """Integrate from ``t = 0`` to ``t_end`` with Dormand-Prince 5(4) (scipy's RK45).

    Parameters
    ----------
    y0 : float64[4]
        Initial state ``(alpha1, alpha2, omega1, omega2)`` [rad, rad/s].
    t_end : float
        Final time [s], > 0.
    p : float64[17]
        Parameter vector (:data:`reut.dynamics.PARAM_NAMES`).
    code : int
        Load code, 0..4.
    rtol, atol : float
        Relative and absolute tolerances of scipy's error norm.
    t_eval : float64[n]
        Output times, sorted, in ``[0, t_end]`` [s].
    first_step : float
        Initial step [s]; 0 selects scipy's heuristic.
    max_step : float
        Largest step [s] (``inf`` for none).
    max_steps : int
        Largest number of accepted steps.
    off_blade : bool
        Stop when ``|c| = l3/2`` (loads acting through the blade).
    alpha_max : float
        Stop when ``max(|alpha1|, |alpha2|) = alpha_max`` [rad].

    Returns
    -------
    tuple
        ``(status, t, y, y_out, n_out, n_accepted, n_rejected, n_rhs, n_band)``: the status code
        (module constants), the final time and state, the states at the first ``n_out`` output
        times, step and evaluation counts, and the number of accepted steps ending inside the
        friction band ``|v_rel| < eps |v_p|`` (friction load only).
    """
    n_eval = t_eval.shape[0]
    y_out = np.empty((n_eval, 4))
    K = np.empty((7, 4))
    Q = np.empty((4, 4))
    y = np.empty(4)
    y_new = np.empty(4)
    y_tmp = np.empty(4)
    y_ev = np.empty(4)
    for i in range(4):
        y[i] = y0[i]
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    n_band = 0
    band = p[15] * abs(p[14])
    t = 0.0
    k_out = 0
    while k_out < n_eval and t_eval[k_out] <= 0.0:
        for i in range(4):
            y_out[k_out, i] = y[i]
        k_out += 1

    f0, f1, f2, f3 = rhs(y[0], y[1], y[2], y[3], p, code)
    n_rhs += 1
    f = np.empty(4)
    f[0] = f0
    f[1] = f1
    f[2] = f2
    f[3] = f3

    # first step: scipy.integrate._ivp.common.select_initial_step, order 4
    if first_step > 0.0:
        h_abs = min(first_step, t_end)
    else:
        d0 = 0.0
        d1 = 0.0
        for i in range(4):
            sc = atol + abs(y[i]) * rtol
            d0 += (y[i] / sc) ** 2
            d1 += (f[i] / sc) ** 2
        d0 = math.sqrt(d0 / 4.0)
        d1 = math.sqrt(d1 / 4.0)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        h0 = min(h0, t_end)
        for i in range(4):
            y_tmp[i] = y[i] + h0 * f[i]
        g0, g1, g2, g3 = rhs(y_tmp[0], y_tmp[1], y_tmp[2], y_tmp[3], p, code)
        n_rhs += 1
        d2 = 0.0
        for i, gi in enumerate((g0, g1, g2, g3)):
            sc = atol + abs(y[i]) * rtol
            d2 += ((gi - f[i]) / sc) ** 2
        d2 = math.sqrt(d2 / 4.0) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
        h_abs = min(100.0 * h0, h1, t_end)

    g_old0 = _margin(y, p, 0, alpha_max)
    g_old1 = _margin(y, p, 1, alpha_max)
    status = COMPLETED
    nan_seen = False
    while t < t_end:
        if n_acc >= max_steps:
            status = MAX_STEPS
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_abs < min_step:
                status = NON_FINITE if nan_seen else STEP_TOO_SMALL
                break
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0.0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(4):
                K[0, i] = f[i]
            for s in range(1, 6):
                for i in range(4):
                    dy = 0.0
                    for j in range(s):
                        dy += K[j, i] * _A[s, j]
                    y_tmp[i] = y[i] + dy * h
                k0, k1, k2, k3 = rhs(y_tmp[0], y_tmp[1], y_tmp[2], y_tmp[3], p, code)
                K[s, 0] = k0
                K[s, 1] = k1
                K[s, 2] = k2
                K[s, 3] = k3
            for i in range(4):
                acc = 0.0
                for j in range(6):
                    acc += K[j, i] * _B[j]
                y_new[i] = y[i] + h * acc
            k0, k1, k2, k3 = rhs(y_new[0], y_new[1], y_new[2], y_new[3], p, code)
            K[6, 0] = k0
            K[6, 1] = k1
            K[6, 2] = k2
            K[6, 3] = k3
            n_rhs += 6
            err = 0.0
            for i in range(4):
                e = 0.0
                for j in range(7):
                    e += K[j, i] * _E[j]
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err += (e * h / sc) ** 2
            err = math.sqrt(err / 4.0)
            if err < 1.0:
                if err == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * err**_EXPONENT)
                if rejected and factor > 1.0:
                    factor = 1.0
                h_abs *= factor
                accepted = True
            else:
                if not (err == err) or err == np.inf:  # NaN or inf: a blow-up, reject hard
                    nan_seen = True
                    h_abs *= _MIN_FACTOR
                else:
                    h_abs *= max(_MIN_FACTOR, _SAFETY * err**_EXPONENT)
                rejected = True
                n_rej += 1
        if not accepted:
            break
        n_acc += 1
        nan_seen = False
        if code == 4:
            vr = p[14] + p[7] * math.sin(y_new[0]) * (y_new[3] - y_new[2])
            if abs(vr) < band:
                n_band += 1

        # events: a sign change of a margin within the step, root on the dense output
        t_stop = t_new
        ev = -1
        g_new0 = _margin(y_new, p, 0, alpha_max)
        g_new1 = _margin(y_new, p, 1, alpha_max)
        hit0 = off_blade and g_old0 > 0.0 and not (g_new0 > 0.0)
        hit1 = g_old1 > 0.0 and not (g_new1 > 0.0)
        dense_ready = False
        if hit0 or hit1:
            _dense_coefficients(K, Q)
            dense_ready = True
            for which in range(2):
                if (which == 0 and not hit0) or (which == 1 and not hit1):
                    continue
                a = t
                b = t_new
                for _ in range(200):
                    if b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
                        break
                    m = 0.5 * (a + b)
                    _dense(m, t, h, y, Q, y_ev)
                    if _margin(y_ev, p, which, alpha_max) > 0.0:
                        a = m
                    else:
                        b = m
                if b < t_stop or ev < 0:
                    t_stop = b
                    ev = which

        # output on the grid
        if k_out < n_eval and t_eval[k_out] <= t_stop:
            if not dense_ready:
                _dense_coefficients(K, Q)
                dense_ready = True
            while k_out < n_eval and t_eval[k_out] <= t_stop:
                if ev < 0 and t_eval[k_out] == t_new:
                    for i in range(4):
                        y_out[k_out, i] = y_new[i]
                else:
                    _dense(t_eval[k_out], t, h, y, Q, y_ev)
                    for i in range(4):
                        y_out[k_out, i] = y_ev[i]
                k_out += 1

        if ev >= 0:
            _dense(t_stop, t, h, y, Q, y_ev)
            for i in range(4):
                y[i] = y_ev[i]
            t = t_stop
            status = OFF_BLADE if ev == 0 else ANGLE_LIMIT
            break
        g_old0 = g_new0
        g_old1 = g_new1
        t = t_new
        for i in range(4):
            y[i] = y_new[i]
            f[i] = K[6, i]
    return status, t, y, y_out, k_out, n_acc, n_rej, n_rhs, n_band

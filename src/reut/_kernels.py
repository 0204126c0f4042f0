"""Compiled kernels (numba): the chain's vector field, an explicit Runge-Kutta step, the step-size
controller and one driver with events and dense output.

Why hand-written: the frictional Reut column is stiff while the blade creeps in the
regularisation band (99.7 % of the explicit steps, about 2 million right-hand-side evaluations
per 10 s run), so a Python-level integrator (``scipy.integrate.solve_ivp``) spends almost all of
its time in interpreter overhead (about 400x the C reference). Compiling the whole loop --
stages, error control, events located on the dense output and output on a grid -- brings one
trajectory to the speed of C while keeping scipy's algorithm, so that results and step counts
can be cross-checked against ``solve_ivp(method="RK45")``.

The physics is not written here: the vector field, its Jacobian and the event margins are the
functions of :mod:`reut._physics`, registered with ``numba.extending.register_jitable`` and
compiled into these loops. The pieces are separate, in the spirit of scipy's ``OdeSolver`` and
diffrax's ``AbstractSolver``:

``rk_step``
    one step of an explicit Runge-Kutta method given by its tableau (``A``, ``B``, ``C``, the
    error weights ``E`` and the dense-output matrix ``P``): stages, solution and the RMS error
    norm; it knows nothing of events, output or step control. Dormand-Prince 5(4) is the tableau
    :data:`DOPRI5`; another explicit method is another tableau.
``propose_step``
    scipy's controller: safety 0.9, factors in [0.2, 10] with exponent ``-1/(order+1)``, no growth
    right after a rejection; a non-finite error is a hard rejection (factor 0.2), so that a
    blow-up ends in a reported failure and never in NaN output.
``ros_step``
    one step of a Rosenbrock method in the transformed form of Hairer & Wanner (1996, Sect.
    IV.7), ``(I/(gamma h) - J) U_i = f(y + sum_j a_ij U_j) + sum_j (c_ij/h) U_j``, with the
    model's analytic Jacobian ``J`` (:func:`reut._physics.jacobian`) and one LU factorisation
    per step: RODAS4 (:data:`RODAS4`, stiffly accurate, L-stable, order 4 with an embedded
    order-3 error estimate and a 3rd-order dense output). The LU of the small ``2N x 2N``
    matrix is written here (partial pivoting): numba's ``np.linalg.solve`` would factorise it
    again for each of the six stages and allocate every time.
``integrate``
    the driver: first step (scipy's heuristic), the loop of steps, events as *values* (the
    margins ``l_b/2 - |c|`` and ``alpha_max - max |alpha_i|``, positive inside) whose sign
    changes are located on the dense output (:func:`_event_time`), output on a grid from the dense
    output, and one status vocabulary (module constants, named in :mod:`reut.integrate`).
``integrate_batch``, ``integrate_batch_lanes``
    many runs in one call (a sweep's task): one after the other, or for a Rosenbrock method
    two at a time in lockstep, each with the numbers of its run alone, so that the processor
    overlaps the two runs' chains of dependent operations.

The algorithm is scipy's ``RK45`` line by line (the same tableau, error norm with ``scale = atol
+ max(|y|, |y_new|) rtol``, first-step heuristic and Shampine's 4th-order dense output). The
kernels use ``error_model="numpy"``, so that a division by zero gives inf or NaN (caught by the
controller) instead of raising inside the loop. Parameters come as one flat float64 vector
(:mod:`reut._physics`), so that one compiled kernel serves every chain, load and parameter set,
and numba's on-disk cache serves every process. numba's cache does not see changes to
:mod:`reut._physics`; :func:`_refresh_cache` marks this module as changed when that file is
newer, so that a stale compiled physics is never loaded.
"""

from __future__ import annotations

import math
import os

import numpy as np
from numba import njit
from numba.extending import register_jitable

from . import _physics


def _refresh_cache() -> None:
    """Touch this file when :mod:`reut._physics` is newer, so numba recompiles (dev installs)."""
    here, phys = __file__, _physics.__file__
    try:
        if os.path.getmtime(phys) > os.path.getmtime(here):
            os.utime(here, None)
    except OSError:  # read-only installs: sources never change there
        pass


_refresh_cache()
# the small functions of the hot path are inlined into the vector field (numba IR inlining);
# the others are compiled as functions of their own
for _name in ("sliding_speed", "friction_mu", "load_value", "generalised_forces", "solve_spd"):
    register_jitable(error_model="numpy", inline="always")(getattr(_physics, _name))
for _name in ("forces_dead", "forces_ziegler", "forces_contact", "forces_reut",
              "contact_distance", "rhs", "friction_dmu", "force_jacobian",
              "jacobian", "rhs_jacobian", "hinge_entry", "max_abs_angle", "head_position",
              "joint_position", "workspace_size", "motion", "sliding_acceleration",
              "stick_force", "project_stick", "stick_margin", "stick_terms"):
    register_jitable(error_model="numpy")(getattr(_physics, _name))

#: Kernel status codes (named in :data:`reut.integrate.STATUSES`).
COMPLETED, OFF_BLADE, ANGLE_LIMIT = 0, 1, 2
STEP_TOO_SMALL, MAX_STEPS, NON_FINITE, INTERRUPTED = -1, -2, -3, -4


@njit(cache=True, error_model="numpy")
def rhs_array(y, p):
    """The vector field on a state array (tests, scipy adapters): a new array ``f(y)``."""
    n = int(p[0])
    f = np.empty(2 * n)
    ws = np.empty(_physics.workspace_size(n))
    _physics.rhs(p, y, f, ws)
    return f


@njit(cache=True, error_model="numpy")
def jacobian_array(y, p):
    """The Jacobian ``df/dy`` as a ``(2N, 2N)`` array (tests, implicit methods)."""
    n = int(p[0])
    jac = np.empty(4 * n * n)
    ws = np.empty(_physics.workspace_size(n))
    _physics.jacobian(p, y, jac, ws)
    return jac.reshape((2 * n, 2 * n))


@njit(cache=True, inline="always", error_model="numpy")
def margin(y, p, which, alpha_max):
    """Event values, positive inside: 0 the blade ``l_b/2 - |c|``, 1 ``alpha_max - max|alpha|``."""
    if which == 0:
        return 0.5 * p[9] - abs(_physics.contact_distance(p, y))
    return alpha_max - _physics.max_abs_angle(p, y)


@njit(cache=True, error_model="numpy")
def contact_and_speed(p, y):
    """``(c, v_rel)`` at the state ``y``: the contact distance [m] and the sliding speed [m/s]
    (:func:`reut._physics.contact_distance`, :func:`reut._physics.sliding_speed`), the driver's
    two functions of an accepted step's end (the kernel modules trace them on one tape, so that
    they share their sines; here not in line: the loop of the sliding speed in line sets off
    numba's pedantic ``NumbaIRAssumptionWarning``, as in :func:`_band_speed`)."""
    return _physics.contact_distance(p, y), _physics.sliding_speed(p, y, y, p[6], int(p[0]))


@njit(cache=True, error_model="numpy")
def rhs_jacobian_contact(p, y, f, jac, ws):
    """:func:`reut._physics.rhs_jacobian` into ``f`` and ``jac``, and :func:`contact_and_speed`
    at ``y``: a Rosenbrock step's end, the next step's start (one tape in the kernel modules)."""
    _physics.rhs_jacobian(p, y, f, jac, ws)
    return contact_and_speed(p, y)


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
#: The Dormand-Prince 5(4) method: (A, B, C, E, P, error-estimator order).
DOPRI5 = (_A, _B, _C, _E, _P, 4)

# -- RODAS4 (Hairer & Wanner 1996, Sect. IV.7; the coefficients of their code rodas.f) ----------
_RA = np.zeros((6, 6))  # a_ij: stage i is evaluated at y + sum_j a_ij U_j
_RA[1, 0] = 1.544
_RA[2, :2] = (0.9466785280815826, 0.2557011698983284)
_RA[3, :3] = (3.314825187068521, 2.896124015972201, 0.9986419139977817)
_RA[4, :4] = (1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950)
_RA[5, :5] = (*_RA[4, :4], 1.0)  # stiffly accurate: stage 6 at the 5th stage's solution
_RC = np.zeros((6, 6))  # c_ij: (c_ij / h) U_j added to stage i's right-hand side
_RC[1, 0] = -5.6688
_RC[2, :2] = (-2.430093356833875, -0.2063599157091915)
_RC[3, :3] = (-0.1073529058151375, -9.594562251023355, -20.47028614809616)
_RC[4, :4] = (7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160)
_RC[5, :5] = (8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136,
              -6.058818238834054)
_RD = np.zeros((2, 6))  # dense output: y(t + th) = (1-th) y + th (y1 + (1-th)(d1.U + th d2.U))
_RD[0, :5] = (10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823,
              1.025137723295662)
_RD[1, :5] = (-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386,
              -6.594389125716872)
_RB = np.array([*_RA[4, :4], 1.0, 1.0])  # y1 = y + sum_i m_i U_i
_RE = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])  # the error estimate is U_6
#: RODAS4: ``(a, m, c, e, d, gamma, error-estimator order)``.
RODAS4 = (_RA, _RB, _RC, _RE, _RD, 0.25, 3)

# -- Rodas5P (Steinebach 2023, BIT Numer. Math. 63:27; the coefficients as published with
#    OrdinaryDiffEq.jl's Rosenbrock methods) ------------------------------------------------------
_R5A = np.zeros((8, 8))
_R5A[1, 0] = 3.0
_R5A[2, :2] = (2.849394379747939, 0.45842242204463923)
_R5A[3, :3] = (-6.954028509809101, 2.489845061869568, -10.358996098473584)
_R5A[4, :4] = (2.8029986275628964, 0.5072464736228206, -0.3988312541770524,
               -0.04721187230404641)
_R5A[5, :5] = (-7.502846399306121, 2.561846144803919, -11.627539656261098,
               -0.18268767659942256, 0.030198172008377946)
_R5A[6, :6] = (*_R5A[5, :5], 1.0)  # stages 7 and 8 at the solutions of stages 6 and 7
_R5A[7, :7] = (*_R5A[5, :5], 1.0, 1.0)
_R5C = np.zeros((8, 8))
_R5C[1, 0] = -14.155112264123755
_R5C[2, :2] = (-17.97296035885952, -2.859693295451294)
_R5C[3, :3] = (147.12150275711716, -1.41221402718213, 71.68940251302358)
_R5C[4, :4] = (165.43517024871676, -0.4592823456491126, 42.90938336958603, -5.961986721573306)
_R5C[5, :5] = (24.854864614690072, -3.0009227002832186, 47.4931110020768, 5.5814197821558125,
               -0.6610691825249471)
_R5C[6, :6] = (30.91273214028599, -3.1208243349937974, 77.79954646070892, 34.28646028294783,
               -19.097331116725623, -28.087943162872662)
_R5C[7, :7] = (37.80277123390563, -3.2571969029072276, 112.26918849496327, 66.9347231244047,
               -40.06618937091002, -54.66780262877968, -9.48861652309627)
_R5D = np.array([  # dense output: y1 + (1-th)(d1.U + th (d2.U + th d3.U)), as RODAS4's
    [25.948786856663858, -2.5579724845846235, 10.433815404888879, -2.3679251022685204,
     0.524948541321073, 1.1241088310450404, 0.4272876194431874, -0.17202221070155493],
    [-9.91568850695171, -0.9689944594115154, 3.0438037242978453, -24.495224566215796,
     20.176138334709044, 15.98066361424651, -6.789040303419874, -6.710236069923372],
    [11.419903575922262, 2.8879645146136994, 72.92137995996029, 80.12511834622643,
     -52.072871366152654, -59.78993625266729, -0.15582684282751913, 4.883087185713722],
])
_R5B = np.array([*_R5A[5, :5], 1.0, 1.0, 1.0])
_R5E = np.array([0.0] * 7 + [1.0])  # the error estimate is U_8
#: Rodas5P: ``(a, m, c, e, d, gamma, error-estimator order)``.
RODAS5P = (_R5A, _R5B, _R5C, _R5E, _R5D, 0.21193756319429014, 4)

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0


@njit(cache=True, inline="always", error_model="numpy")
def rk_step(p, y, f, h, A, B, E, K, y_new, y_tmp, ws, rtol, atol):
    """One explicit Runge-Kutta step of size ``h`` from ``y`` (with ``f = f(y)``).

    Fills the stages ``K`` (the last is ``f(y_new)``, FSAL), ``y_new``, and returns the RMS
    error norm of scipy's ``RK45`` (``scale = atol + max(|y|, |y_new|) rtol``).
    """
    m = y.shape[0]
    ns = B.shape[0]
    # the loops run over the state innermost: independent sums that the compiler interleaves
    # (each component is summed over the stages in order, as a dot product would be)
    for i in range(m):
        K[0, i] = f[i]
    for s in range(1, ns):
        for i in range(m):
            y_tmp[i] = 0.0
        for j in range(s):
            asj = A[s, j]
            for i in range(m):
                y_tmp[i] += K[j, i] * asj
        for i in range(m):
            y_tmp[i] = y[i] + y_tmp[i] * h
        _physics.rhs(p, y_tmp, K[s], ws)  # a row view: one per stage
    for i in range(m):
        y_new[i] = 0.0
    for j in range(ns):
        bj = B[j]
        for i in range(m):
            y_new[i] += K[j, i] * bj
    for i in range(m):
        y_new[i] = y[i] + h * y_new[i]
    _physics.rhs(p, y_new, K[ns], ws)
    for i in range(m):
        y_tmp[i] = 0.0  # the error estimate sum_j e_j K_j
    for j in range(ns + 1):
        ej = E[j]
        for i in range(m):
            y_tmp[i] += K[j, i] * ej
    err = 0.0
    for i in range(m):
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        err += (y_tmp[i] * h / sc) ** 2
    return math.sqrt(err / m)


@njit(cache=True, inline="always", error_model="numpy")
def _lu_factor(W, piv):
    """LU factorisation in place with partial pivoting; False when ``W`` is singular."""
    m = W.shape[0]
    for k in range(m):
        big = k
        for i in range(k + 1, m):
            if abs(W[i, k]) > abs(W[big, k]):
                big = i
        piv[k] = big
        if W[big, k] == 0.0 or not (W[big, k] == W[big, k]):
            return False
        if big != k:
            for j in range(m):
                W[k, j], W[big, j] = W[big, j], W[k, j]
        for i in range(k + 1, m):
            W[i, k] /= W[k, k]
            for j in range(k + 1, m):
                W[i, j] -= W[i, k] * W[k, j]
    return True


@njit(cache=True, inline="always", error_model="numpy")
def _lu_solve(W, piv, b):
    """Solve ``W x = b`` in place with the factors of :func:`_lu_factor`."""
    m = W.shape[0]
    for k in range(m):
        if piv[k] != k:
            b[k], b[piv[k]] = b[piv[k]], b[k]
    for i in range(m):
        for j in range(i):
            b[i] -= W[i, j] * b[j]
    for i in range(m - 1, -1, -1):
        for j in range(i + 1, m):
            b[i] -= W[i, j] * b[j]
        b[i] /= W[i, i]


@njit(cache=True, inline="always", error_model="numpy")
def _lu_solve_row(W, piv, B, r):
    """:func:`_lu_solve` on the row ``r`` of ``B`` (no array view: views cost in loops)."""
    m = W.shape[0]
    for k in range(m):
        if piv[k] != k:
            B[r, k], B[r, piv[k]] = B[r, piv[k]], B[r, k]
    for i in range(m):
        for j in range(i):
            B[r, i] -= W[i, j] * B[r, j]
    for i in range(m - 1, -1, -1):
        for j in range(i + 1, m):
            B[r, i] -= W[i, j] * B[r, j]
        B[r, i] /= W[i, i]


@njit(cache=True, inline="always", error_model="numpy")
def ros_step(p, y, f, h, jac, a, mb, c, e, d, gamma, W, piv, U, y_new, y_tmp, Q, ws, rtol,
             atol):
    """One Rosenbrock step of size ``h`` from ``y`` (``f = f(y)``, ``jac`` = J(y) row-major).

    Fills the stage increments ``U``, ``y_new`` and the dense-output coefficients ``Q`` (in
    the form of :func:`_dense`), and returns the RMS error norm of ``sum_i e_i U_i`` (scale as
    :func:`rk_step`); inf when ``I/(gamma h) - J`` is singular.
    """
    m = y.shape[0]
    ns = mb.shape[0]
    inv_h = 1.0 / h  # one division: the stages multiply (c_ij / h is c_ij inv_h)
    for i in range(m):
        for j in range(m):
            W[i, j] = -jac[i * m + j]
        W[i, i] += inv_h / gamma
    if not _lu_factor(W, piv):
        return np.inf
    # the loops run over the state innermost: independent sums the compiler can interleave
    # (each component is summed over the stages in the same order as a dot product would)
    for s in range(ns):
        if s == 0:
            for i in range(m):
                y_new[i] = f[i]
        else:
            for i in range(m):
                y_tmp[i] = y[i]
            for j in range(s):
                asj = a[s, j]
                for i in range(m):
                    y_tmp[i] += asj * U[j, i]
            _physics.rhs(p, y_tmp, y_new, ws)  # y_new as scratch for f(stage)
        for i in range(m):
            U[s, i] = y_new[i]
        for j in range(s):
            csj = c[s, j] * inv_h
            for i in range(m):
                U[s, i] += csj * U[j, i]
        _lu_solve_row(W, piv, U, s)
    nd = d.shape[0]
    for i in range(m):
        y_new[i] = y[i]
        y_tmp[i] = 0.0  # the error estimate sum_j e_j U_j
        for k in range(nd):
            Q[i, k] = 0.0
    for j in range(ns):
        mj = mb[j]
        ej = e[j]
        for i in range(m):
            y_new[i] += mj * U[j, i]
            y_tmp[i] += ej * U[j, i]
        for k in range(nd):
            dkj = d[k, j]
            for i in range(m):
                Q[i, k] += dkj * U[j, i]
    err = 0.0
    for i in range(m):
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        err += (y_tmp[i] / sc) ** 2
        # (1-th) y + th (y1 + (1-th)(D1 + th (D2 + th D3 ..))) with D_k = d_k . U
        # = y + h (q1 th + q2 th^2 + ...): q1 = (y1 - y + D1)/h, q_k = (D_k - D_(k-1))/h,
        # q_(nd+1) = -D_nd / h
        prev = 0.0
        for k in range(nd):
            dk = Q[i, k]
            Q[i, k] = ((y_new[i] - y[i] + dk) if k == 0 else (dk - prev)) * inv_h
            prev = dk
        Q[i, nd] = -prev * inv_h
        for k in range(nd + 1, Q.shape[1]):
            Q[i, k] = 0.0
    return math.sqrt(err / m)


@njit(cache=True, inline="always", error_model="numpy")
def propose_step(err, h_abs, rejected, exponent):
    """scipy's step-size controller: ``(accepted, new |h|, non_finite)``."""
    if err < 1.0:
        if err == 0.0:
            factor = _MAX_FACTOR
        else:
            factor = min(_MAX_FACTOR, _SAFETY * err**exponent)
        if rejected and factor > 1.0:
            factor = 1.0
        return True, h_abs * factor, False
    if not (err == err) or err == np.inf:  # NaN or inf: a blow-up, reject hard
        return False, h_abs * _MIN_FACTOR, True
    return False, h_abs * max(_MIN_FACTOR, _SAFETY * err**exponent), False


@njit(cache=True, inline="always", error_model="numpy")
def _dense_coefficients(K, P, Q):
    m = Q.shape[0]
    for k in range(P.shape[1]):  # the state innermost, as in rk_step
        for i in range(m):
            Q[i, k] = 0.0
        for j in range(K.shape[0]):
            pjk = P[j, k]
            for i in range(m):
                Q[i, k] += K[j, i] * pjk


@njit(cache=True, inline="always", error_model="numpy")
def _dense(tq, t_old, h, y_old, Q, out):
    x = (tq - t_old) / h
    for i in range(Q.shape[0]):
        acc = 0.0
        xp = 1.0
        for k in range(Q.shape[1]):
            xp *= x
            acc += Q[i, k] * xp
        out[i] = y_old[i] + h * acc


@njit(cache=True, inline="always", error_model="numpy")
def _search_point(a, b, fa, fb, stalled, k):
    """The ``k``-th time [s] at which an event's search (:func:`_event_time`) evaluates its
    margin, inside the bracket ``(a, b)`` (margin ``fa > 0`` at ``a``, ``fb <= 0`` at ``b``):
    the false position of the Illinois method, kept 2 ulp from either end (so that a root
    found to within them closes the bracket at the next point, as in Brent's method); the
    midpoint after two points that did not halve the bracket (``stalled``), from the 16th
    point on (a margin flat at its root, or with no slope: at most bisection's count after
    them), or where the false position is not a number (a NaN margin)."""
    mid = 0.5 * (a + b)
    if stalled >= 2 or k >= 16:
        return mid
    x = (a * fb - b * fa) / (fb - fa)
    tol = 2.0 * 2.220446049250313e-16 * (1.0 + abs(b))
    lo = a + tol
    hi = b - tol
    if not (lo < hi) or not (x == x):
        return mid
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@njit(cache=True, inline="always", error_model="numpy")
def _search_update(a, b, fa, fb, x, fx, side, stalled, width):
    """The bracket of :func:`_event_time` after its margin at ``x`` is ``fx``: ``(a, b, fa,
    fb, side, stalled, width)``. The Illinois method halves the margin kept at an end that
    has stayed twice in a row; ``stalled`` counts the points since the bracket last halved
    (from ``width``): after two, the next point is the midpoint."""
    if fx > 0.0:
        a, fa = x, fx
        if side == 1:
            fb = 0.5 * fb
        side = 1
    else:
        b, fb = x, fx
        if side == -1:
            fa = 0.5 * fa
        side = -1
    if b - a <= 0.5 * width:
        width, stalled = b - a, 0
    else:
        stalled += 1
    return a, b, fa, fb, side, stalled, width


@njit(cache=True, inline="always", error_model="numpy")
def _event_time(p, which, alpha_max, a, b, fa, fb, t, h, y, Q, y_ev):
    """Where the margin ``which`` (:func:`margin`) reaches 0 within the step from ``t`` [s]
    (length ``h``, start ``y``, dense output ``Q``), searched on the dense output between
    ``a`` (margin ``fa > 0``) and ``b`` (margin ``fb``, not > 0) until they are 4 ulp apart:
    the first time found with margin <= 0 [s]. The Illinois method (:func:`_search_point`,
    :func:`_search_update`), with bisection where it stalls: about 10 margins for a
    bisection's 40. The drivers' one search of their events (``y_ev``: scratch of 2N
    floats)."""
    side, stalled, width = 0, 0, b - a
    for k in range(200):
        if b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
            break
        x = _search_point(a, b, fa, fb, stalled, k)
        _dense(x, t, h, y, Q, y_ev)
        fx = margin(y_ev, p, which, alpha_max)
        a, b, fa, fb, side, stalled, width = _search_update(a, b, fa, fb, x, fx, side,
                                                             stalled, width)
    return b


@njit(cache=True, inline="always", error_model="numpy")
def _first_step(p, y, f, t_end, rtol, atol, first_step, order, y_tmp, g, ws):
    """The first step [s]: ``first_step`` if > 0, else scipy's heuristic
    (``scipy.integrate._ivp.common.select_initial_step``, one evaluation of the field)."""
    m = y.shape[0]
    if first_step > 0.0:
        return min(first_step, t_end)
    d0 = 0.0
    d1 = 0.0
    for i in range(m):
        sc = atol + abs(y[i]) * rtol
        d0 += (y[i] / sc) ** 2
        d1 += (f[i] / sc) ** 2
    d0 = math.sqrt(d0 / m)
    d1 = math.sqrt(d1 / m)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_end)
    for i in range(m):
        y_tmp[i] = y[i] + h0 * f[i]
    _physics.rhs(p, y_tmp, g, ws)
    d2 = 0.0
    for i in range(m):
        sc = atol + abs(y[i]) * rtol
        d2 += ((g[i] - f[i]) / sc) ** 2
    d2 = math.sqrt(d2 / m) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, t_end)


@njit(cache=True, error_model="numpy", nogil=True)
def integrate(y0, t_end, p, rtol, atol, t_eval, first_step, max_step, max_steps,
              off_blade, alpha_max, A, B, C, E, P, order, R, gamma, stop):
    """Integrate from ``t = 0`` to ``t_end`` with the explicit method of tableau (A, B, C, E, P).

    Parameters
    ----------
    y0 : float64[2N]
        Initial state ``(alpha, omega)`` [rad, rad/s].
    t_end : float
        Final time [s], > 0.
    p : float64[:]
        Parameter vector (:mod:`reut._physics`).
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
        Stop when ``|c| = l_b/2`` (loads acting through the blade).
    alpha_max : float
        Stop when ``max |alpha_i| = alpha_max`` [rad].
    A, B, C, E, P, order
        The method's tableau, error weights, dense-output matrix and error-estimator order;
        for a Rosenbrock method (``R`` given) ``A`` is ``a``, ``B`` is ``m``, ``C`` is unused,
        ``E`` the error weights and ``P`` the dense coefficients ``d`` (:data:`RODAS4`).
    R, gamma
        None (and ``gamma`` unused): explicit Runge-Kutta; else a Rosenbrock method, with its
        matrix ``c_ij`` in ``R`` and the diagonal ``gamma``. numba prunes the branches of the
        other kind at compile time (``R is None`` is known from the argument's type), so that
        an explicit run never compiles the Rosenbrock code.
    stop : int64[1]
        Polled before every step: nonzero stops the run with status ``INTERRUPTED`` (set by
        the caller's thread on Ctrl-C or SIGTERM while this one runs without the GIL).

    Returns
    -------
    tuple
        ``(status, t, y, y_out, n_out, n_accepted, n_rejected, n_rhs, n_band)``: the status code
        (module constants), the final time and state, the states at the first ``n_out`` output
        times, step and evaluation counts, and the number of accepted steps ending inside the
        friction band ``|v_rel| < eps |v_p|`` (friction load only).
    """
    n = int(p[0])
    m = 2 * n
    ns = B.shape[0]
    exponent = -1.0 / (order + 1.0)
    n_eval = t_eval.shape[0]
    y_out = np.empty((n_eval, m))
    K = np.empty((ns + 1, m))
    if R is None:
        Q = np.empty((m, P.shape[1]))
        jac = np.empty(1)
        W = np.empty((1, 1))
        piv = np.empty(1, dtype=np.int64)
    else:
        Q = np.empty((m, P.shape[0] + 1))
        jac = np.empty(m * m)
        W = np.empty((m, m))
        piv = np.empty(m, dtype=np.int64)
    y = y0.copy()
    y_new = np.empty(m)
    y_tmp = np.empty(m)
    y_ev = np.empty(m)
    f = np.empty(m)
    g = np.empty(m)
    ws = np.empty(_physics.workspace_size(n))
    is_friction = int(p[1]) == _physics.FRICTION
    band = p[7] * abs(p[6])
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    n_band = 0
    t = 0.0
    k_out = 0
    while k_out < n_eval and t_eval[k_out] <= 0.0:
        for i in range(m):
            y_out[k_out, i] = y[i]
        k_out += 1

    if R is None:
        _physics.rhs(p, y, f, ws)
    else:  # and the Jacobian of the first step (each next one's at the accepted point), by
        # the function of the steps' ends, its contact unused: one traced function to compile
        rhs_jacobian_contact(p, y, f, jac, ws)
    n_rhs += 1

    h_abs = _first_step(p, y, f, t_end, rtol, atol, first_step, order, y_tmp, g, ws)
    n_rhs += 0 if first_step > 0.0 else 1

    g_old0 = margin(y, p, 0, alpha_max)
    g_old1 = margin(y, p, 1, alpha_max)
    status = COMPLETED
    nan_seen = False
    while t < t_end:
        if n_acc >= max_steps:
            status = MAX_STEPS
            break
        if stop[0] != 0:
            status = INTERRUPTED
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
        while not accepted:  # a Rosenbrock step keeps its Jacobian through its retries
            if not h_abs >= min_step:  # a NaN step too: from a non-finite start (first step)
                status = NON_FINITE if nan_seen or h_abs != h_abs else STEP_TOO_SMALL
                break
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0.0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            if R is not None:
                err = ros_step(p, y, f, h, jac, A, B, R, E, P, gamma, W, piv, K, y_new, y_tmp,
                               Q, ws, rtol, atol)
                n_rhs += ns - 1
            else:
                err = rk_step(p, y, f, h, A, B, E, K, y_new, y_tmp, ws, rtol, atol)
                n_rhs += ns
            accepted, h_abs, bad = propose_step(err, h_abs, rejected, exponent)
            if not accepted:
                nan_seen = nan_seen or bad
                rejected = True
                n_rej += 1
        if not accepted:
            break
        n_acc += 1
        nan_seen = False
        # the contact at the new point (its distance, the blade's margin; its sliding speed, the
        # band's count) and, for a Rosenbrock method, the next step's field and Jacobian there:
        # one function of the state, whose sines the compiler computes once for all three
        if R is not None:
            c_new, vr = rhs_jacobian_contact(p, y_new, f, jac, ws)
        else:
            c_new, vr = contact_and_speed(p, y_new)
        if is_friction and abs(vr) < band:
            n_band += 1

        # events: a sign change of a margin within the step, root on the dense output
        t_stop = t_new
        ev = -1
        g_new0 = 0.5 * p[9] - abs(c_new)  # margin(y_new, p, 0, alpha_max)
        g_new1 = margin(y_new, p, 1, alpha_max)
        hit0 = off_blade and g_old0 > 0.0 and not (g_new0 > 0.0)
        hit1 = g_old1 > 0.0 and not (g_new1 > 0.0)
        dense_ready = False
        if hit0 or hit1:
            if R is None:
                _dense_coefficients(K, P, Q)
            dense_ready = True
            for which in range(2):
                if (which == 0 and not hit0) or (which == 1 and not hit1):
                    continue
                b = _event_time(p, which, alpha_max, t, t_new,
                                g_old0 if which == 0 else g_old1,
                                g_new0 if which == 0 else g_new1, t, h, y, Q, y_ev)
                if b < t_stop or ev < 0:
                    t_stop = b
                    ev = which

        # output on the grid
        if k_out < n_eval and t_eval[k_out] <= t_stop:
            if not dense_ready and R is None:
                _dense_coefficients(K, P, Q)
                dense_ready = True
            while k_out < n_eval and t_eval[k_out] <= t_stop:
                if ev < 0 and t_eval[k_out] == t_new:
                    for i in range(m):
                        y_out[k_out, i] = y_new[i]
                else:
                    _dense(t_eval[k_out], t, h, y, Q, y_ev)
                    for i in range(m):
                        y_out[k_out, i] = y_ev[i]
                k_out += 1

        if ev >= 0:
            _dense(t_stop, t, h, y, Q, y_ev)
            for i in range(m):
                y[i] = y_ev[i]
            t = t_stop
            status = OFF_BLADE if ev == 0 else ANGLE_LIMIT
            break
        g_old0 = g_new0
        g_old1 = g_new1
        t = t_new
        for i in range(m):
            y[i] = y_new[i]
        if R is not None:  # no FSAL: f at the new point (and the Jacobian), computed above
            n_rhs += 1
        else:
            for i in range(m):
                f[i] = K[ns, i]
    return status, t, y, y_out, k_out, n_acc, n_rej, n_rhs, n_band


# -- exact Coulomb friction: an event-driven stick-slip driver ----------------------------------
#: Contact modes of the exact Coulomb law (``Trajectory.mode``).
SLIP_MINUS, STICK_MODE, SLIP_PLUS = -1, 0, 1
#: Shortest first step of a slip phase that starts at ``v_rel = 0``, relative to ``1 + |t|``
#: [-]: below it a slip that has not taken its sign is a grazing switch.
_GRAZE = 1e-12
#: A start whose sliding speed is at most this fraction of ``|v_p|`` [-] (64 roundings of
#: ``v_p``) is at ``v_rel = 0``: the stick test decides its mode, not the rounding's sign.
_REST_SPEED = 64 * 2.220446049250313e-16


@njit(cache=True, inline="always", error_model="numpy")
def _set_mode(p, pm, mode):
    """The mode's vector field in ``pm``: slip is the Reut load at ``P = mode mu_d R``; stick
    the load code :data:`reut._physics.STICK` (the constraint force)."""
    if mode == STICK_MODE:
        pm[1] = _physics.STICK
    else:
        pm[1] = _physics.REUT
        pm[2] = mode * p[5] * p[3]


@njit(cache=True, inline="always", error_model="numpy")
def _mode_load(p, mode, y, g, ws):
    """The friction load ``P`` [N] in ``mode`` at ``y``."""
    if mode == STICK_MODE:
        return _physics.stick_force(p, y, g, ws)
    return mode * p[5] * p[3]


@njit(cache=True, inline="always", error_model="numpy")
def _mode_margin(p, mode, y, g, ws):
    """Positive while ``mode`` holds: stick :func:`reut._physics.stick_margin` (``|P_stick| <
    mu_s R``, without the pole of ``P_stick``); slip ``mode v_rel`` [m/s].

    In line with :func:`_mode_load`, so that in the generated kernel modules (whose stick
    margin, projection and force are in line too, :func:`reut._codegen._trace_coulomb`) the
    compiler shares the sines of one state between them (the exact Coulomb run's kernel 2.43
    -> 2.29 ms, the same numbers); the sliding speed is called, not in line (its loop in line
    set off numba's pedantic ``NumbaIRAssumptionWarning``, as in :func:`_band_speed`)."""
    if mode == STICK_MODE:
        return _physics.stick_margin(p, y, g, ws)
    return mode * _band_speed(p, y, int(p[0]))


@njit(cache=True, inline="always", error_model="numpy")
def _mode_end(p, mode, a, b, fa, fb, t, h, y, Q, y_ev, g, ws):
    """Where the contact's mode ends within the step [s]: :func:`_event_time`'s search on
    the margin of ``mode`` (:func:`_mode_margin`)."""
    side, stalled, width = 0, 0, b - a
    for k in range(200):
        if b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
            break
        x = _search_point(a, b, fa, fb, stalled, k)
        _dense(x, t, h, y, Q, y_ev)
        fx = _mode_margin(p, mode, y_ev, g, ws)
        a, b, fa, fb, side, stalled, width = _search_update(a, b, fa, fb, x, fx, side,
                                                             stalled, width)
    return b


@njit(cache=True, inline="always", error_model="numpy")
def _stick_slope(p, y, f, m0, h, y_ev, g, ws):
    """The rate of change of the stick margin (:func:`reut._physics.stick_margin`) along the
    stick field ``f`` at ``y`` [m/s^3], whose margin is ``m0``: a forward difference over
    ``1e-4 h`` (``y_ev`` is scratch). Only its sign is used (:func:`_mode_dip`), where it is
    clear; the cubic test there sets a slope at rounding level aside."""
    m = y.shape[0]
    dt = 1e-4 * h
    for i in range(m):
        y_ev[i] = y[i] + dt * f[i]
    return (_physics.stick_margin(p, y_ev, g, ws) - m0) / dt


@njit(cache=True, error_model="numpy")
def _mode_dip(p, mode, t, t_new, h, y, m0, m1, d0, d1, Q, y_ev, g, ws):
    """Where the margin of ``mode`` (:func:`_mode_margin`: a slip's ``mode v_rel``, the stick
    margin) dips to 0 and back inside the step, unseen at its ends (``m0``, ``m1`` > 0; its
    slope ``d0 < 0`` at the start, ``d1 > 0`` at the end, per second): the time [s] of the
    dip's lowest point, before which the switch is searched (:func:`_mode_end`); ``t_new``
    where it stays above 0.

    Its lowest point is found on the dense output by golden section. A slip's dip of 0.3 ms
    inside a 4.5 ms step went unseen: the contact slid the wrong way with ``P = +mu_d R`` for
    945 samples and a run that sticks and leaves the blade was a limit cycle (review of the
    exact law). A stick force that reached ``mu_s R`` and fell back inside a step (a slip of
    less than a millisecond at ``v_p = 1e-6`` m/s) went unseen too: 20 switches in 3 s where
    there are 22. Two dips within one step are taken as one, the first. Called only where the
    slopes turn (the driver tests them, one slope a step: the end's is the next start's), so
    that the common step pays no call."""
    # the cubic through the ends' margins and slopes: where its lowest point stays above half
    # the lower end's margin, the dip is far from 0 and is not searched (most are)
    h0 = d0 * h
    h1 = d1 * h
    qa = 6.0 * (m0 - m1) + 3.0 * (h0 + h1)
    qb = 6.0 * (m1 - m0) - 4.0 * h0 - 2.0 * h1
    qc = h0
    if abs(qa) > 1e-300:
        disc = qb * qb - 4.0 * qa * qc
        s_min = (-qb + math.sqrt(max(disc, 0.0))) / (2.0 * qa)
    else:
        s_min = -qc / qb if qb != 0.0 else 0.5
    s_min = min(max(s_min, 0.0), 1.0)
    s2 = s_min * s_min
    s3 = s2 * s_min
    cubic = ((2.0 * s3 - 3.0 * s2 + 1.0) * m0 + (s3 - 2.0 * s2 + s_min) * h0
             + (-2.0 * s3 + 3.0 * s2) * m1 + (s3 - s2) * h1)
    if cubic > 0.5 * min(m0, m1):
        return t_new
    ratio = 0.6180339887498949  # golden section of [a, b] for the lowest margin
    a = t
    b = t_new
    c = b - ratio * (b - a)
    d = a + ratio * (b - a)
    _dense(c, t, h, y, Q, y_ev)
    fc = _mode_margin(p, mode, y_ev, g, ws)
    _dense(d, t, h, y, Q, y_ev)
    fd = _mode_margin(p, mode, y_ev, g, ws)
    for _ in range(80):
        if fc <= 0.0 or fd <= 0.0 or b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
            break
        if fc < fd:
            b = d
            d = c
            fd = fc
            c = b - ratio * (b - a)
            _dense(c, t, h, y, Q, y_ev)
            fc = _mode_margin(p, mode, y_ev, g, ws)
        else:
            a = c
            c = d
            fc = fd
            d = a + ratio * (b - a)
            _dense(d, t, h, y, Q, y_ev)
            fd = _mode_margin(p, mode, y_ev, g, ws)
    if fc <= 0.0:
        return c
    if fd <= 0.0:
        return d
    return t_new


@njit(cache=True, error_model="numpy")
def _mode_at_rest(p, y, g, ws):
    """The mode of a contact at ``v_rel = 0``: stick when the force that keeps it,
    ``|P_stick| < mu_s R``; else slip in the direction of ``P_stick``."""
    if _physics.stick_margin(p, y, g, ws) > 0.0:
        return STICK_MODE
    P = _physics.stick_force(p, y, g, ws)
    return SLIP_PLUS if P > 0.0 else SLIP_MINUS


@njit(cache=True, error_model="numpy", nogil=True)
def integrate_coulomb(y0, t_end, p, rtol, atol, t_eval, first_step, max_step, max_steps,
                      off_blade, alpha_max, A, B, C, E, P, order, stop):
    """Integrate the friction load with exact Coulomb friction, switching modes at events.

    The explicit method of tableau (A, B, C, E, P) integrates the smooth vector field of the
    current mode (see :mod:`reut.stickslip` for the model); a switch is an event located on
    the dense output (:func:`_mode_end`), as the driver's others (off the blade, ``alpha_max``):

    * slip (``mode = +1 | -1``, ``P = mode mu_d R``) ends where ``mode v_rel`` reaches 0:
      stick if ``|P_stick| < mu_s R`` there (the state projected onto ``v_rel = 0``), else a
      reversal (slip the other way);
    * stick (``P = P_stick``, :func:`reut._physics.stick_force`) ends where ``|P_stick|``
      reaches ``mu_s R``: slip in the direction of ``P_stick``; each accepted step in stick is
      projected back onto ``v_rel = 0`` (no drift off the constraint).

    A slip phase that starts at ``v_rel = 0`` (from stick, or a reversal) has no sign to lose
    at its first point: a first step at whose end ``mode v_rel`` is not positive is retried
    four times shorter, down to ``_GRAZE (1 + |t|)`` s; a slip that still has not taken its
    sign then is a grazing switch, and the phase ends there (the rule above picks the next
    mode). A stick phase whose force, after the projection, already reaches ``mu_s R`` does
    not start (slip in the force's direction instead). No phase is shorter than one step, so
    the run cannot chatter in place.

    Arguments as :func:`integrate` (explicit tableau only, ``stop`` last). Returns
    ``(status, t, y, y_out, n_out, n_accepted, n_rejected, n_rhs, mode_out, load_out,
    n_switches, stick_time, mode, load)``: the mode and the friction load ``P`` [N] at the
    output times, the number of mode switches, the time spent in stick [s], and the mode and
    the load at the final time.
    """
    n = int(p[0])
    m = 2 * n
    ns = B.shape[0]
    exponent = -1.0 / (order + 1.0)
    n_eval = t_eval.shape[0]
    y_out = np.empty((n_eval, m))
    mode_out = np.zeros(n_eval, dtype=np.int64)
    load_out = np.empty(n_eval)
    K = np.empty((ns + 1, m))
    Q = np.empty((m, P.shape[1]))
    y = y0.copy()
    y_new = np.empty(m)
    y_tmp = np.empty(m)
    y_ev = np.empty(m)
    f = np.empty(m)
    g = np.empty(m)
    ws = np.empty(_physics.workspace_size(n))
    pm = p.copy()
    v0 = _physics.sliding_speed(p, y, y, p[6], n)
    at_rest = abs(v0) <= _REST_SPEED * abs(p[6])  # v_rel = 0 but for the rounding of v_p
    if at_rest:
        mode = _mode_at_rest(p, y, g, ws)
        if mode == STICK_MODE:
            _physics.project_stick(p, y, g, ws)
    elif v0 > 0.0:
        mode = SLIP_PLUS
    else:
        mode = SLIP_MINUS
    fresh = at_rest and mode != STICK_MODE
    _set_mode(p, pm, mode)
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    n_switch = 0
    t_stick = 0.0
    t = 0.0
    k_out = 0
    while k_out < n_eval and t_eval[k_out] <= 0.0:
        for i in range(m):
            y_out[k_out, i] = y[i]
        mode_out[k_out] = mode
        load_out[k_out] = _mode_load(p, mode, y, g, ws)
        k_out += 1
    _physics.rhs(pm, y, f, ws)
    n_rhs += 1
    h_abs = _first_step(pm, y, f, t_end, rtol, atol, first_step, order, y_tmp, g, ws)
    n_rhs += 0 if first_step > 0.0 else 1

    g_old0 = margin(y, p, 0, alpha_max)
    g_old1 = margin(y, p, 1, alpha_max)
    g_old2 = _mode_margin(p, mode, y, g, ws)
    slope0 = np.nan  # mode d v_rel/dt at the step's start, where the last step gave it
    status = COMPLETED
    nan_seen = False
    while t < t_end:
        if n_acc >= max_steps:
            status = MAX_STEPS
            break
        if stop[0] != 0:
            status = INTERRUPTED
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
            if not h_abs >= min_step:  # a NaN step too (a non-finite start)
                status = NON_FINITE if nan_seen or h_abs != h_abs else STEP_TOO_SMALL
                break
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0.0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            err = rk_step(pm, y, f, h, A, B, E, K, y_new, y_tmp, ws, rtol, atol)
            n_rhs += ns
            accepted, h_abs, bad = propose_step(err, h_abs, rejected, exponent)
            if not accepted:
                nan_seen = nan_seen or bad
                rejected = True
                n_rej += 1
        if not accepted:
            break
        g_new2 = _mode_margin(p, mode, y_new, g, ws)
        if fresh and not (g_new2 > 0.0) and h > _GRAZE * (1.0 + abs(t)):
            # a slip phase from v_rel = 0 that has not taken its sign: retry shorter, so that
            # a slip that develops is followed from its start, not a whole step the wrong way
            h_abs = 0.25 * h
            n_rej += 1
            continue
        n_acc += 1
        nan_seen = False

        # events: off the blade (0), alpha_max (1), the end of the mode (2)
        t_stop = t_new
        ev = -1
        g_new0 = margin(y_new, p, 0, alpha_max)
        g_new1 = margin(y_new, p, 1, alpha_max)
        hit0 = off_blade and g_old0 > 0.0 and not (g_new0 > 0.0)
        hit1 = g_old1 > 0.0 and not (g_new1 > 0.0)
        hit2 = (not fresh) and g_old2 > 0.0 and not (g_new2 > 0.0)
        _dense_coefficients(K, P, Q)
        # a margin that dips to 0 and back inside the step (_mode_dip): searched where its
        # slope turns from negative at the start to positive at the end
        end2 = t_new
        slope1 = np.nan
        if mode != STICK_MODE and not (fresh or hit2):
            if not (slope0 == slope0):
                slope0 = mode * _physics.sliding_acceleration(p, y, y, f, n, n)
            if slope0 < 0.0:
                slope1 = mode * _physics.sliding_acceleration(p, y_new, y_new, K[ns], n, n)
                if slope1 > 0.0:
                    end2 = _mode_dip(p, mode, t, t_new, h, y, g_old2, g_new2, slope0, slope1,
                                     Q, y_ev, g, ws)
        elif mode == STICK_MODE and not hit2 and g_old2 > 0.0:
            # a stick force that reaches mu_s R and falls back inside the step: its margin's
            # slope along the stick field turns from negative to positive
            if not (slope0 == slope0):
                slope0 = _stick_slope(p, y, f, g_old2, h, y_ev, g, ws)
            if slope0 < 0.0:
                slope1 = _stick_slope(p, y_new, K[ns], g_new2, h, y_ev, g, ws)
                if slope1 > 0.0:
                    end2 = _mode_dip(p, mode, t, t_new, h, y, g_old2, g_new2, slope0, slope1,
                                     Q, y_ev, g, ws)
        if end2 < t_new:
            hit2 = True
        for which in range(3):
            if ((which == 0 and not hit0) or (which == 1 and not hit1)
                    or (which == 2 and not hit2)):
                continue
            if which == 2:
                g_end = g_new2
                if end2 < t_new:  # a dip's end: its margin on the dense output
                    _dense(end2, t, h, y, Q, y_ev)
                    g_end = _mode_margin(p, mode, y_ev, g, ws)
                b = _mode_end(p, mode, t, end2, g_old2, g_end, t, h, y, Q, y_ev, g, ws)
            else:
                b = _event_time(p, which, alpha_max, t, t_new,
                                g_old0 if which == 0 else g_old1,
                                g_new0 if which == 0 else g_new1, t, h, y, Q, y_ev)
            if b < t_stop or ev < 0:
                t_stop = b
                ev = which
        if ev < 0 and fresh and not (g_new2 > 0.0):
            ev = 2  # a slip phase that did not develop (grazing): it ends with this step

        # output on the grid. A sample in stick is the dense output as it is, on v_rel = 0 to
        # the tolerance (the steps' ends are projected, below), not projected itself: its
        # force is then that of the state whose margin the switches were searched on, and the
        # exact Coulomb run's kernel is 12 % faster (the projection took two of the four
        # evaluations of the motion a stick sample made)
        while k_out < n_eval and t_eval[k_out] <= t_stop:
            if t_eval[k_out] == t_new:
                for i in range(m):
                    y_ev[i] = y_new[i]
            else:
                _dense(t_eval[k_out], t, h, y, Q, y_ev)
            # the force before the sample's stores into the other arrays: the compiler then
            # reads y_ev once (a store elsewhere might have changed it, for all it knows)
            P_k = _mode_load(p, mode, y_ev, g, ws)
            for i in range(m):
                y_out[k_out, i] = y_ev[i]
            mode_out[k_out] = mode
            load_out[k_out] = P_k
            k_out += 1
        if mode == STICK_MODE:
            t_stick += t_stop - t

        if ev == 0 or ev == 1:
            _dense(t_stop, t, h, y, Q, y_ev)
            for i in range(m):
                y[i] = y_ev[i]
            t = t_stop
            status = OFF_BLADE if ev == 0 else ANGLE_LIMIT
            break
        if ev == 2:  # the mode ends at t_stop: pick the next one there
            if t_stop == t_new:
                for i in range(m):
                    y[i] = y_new[i]
            else:
                _dense(t_stop, t, h, y, Q, y_ev)
                for i in range(m):
                    y[i] = y_ev[i]
            if mode == STICK_MODE:
                P_stick = _physics.stick_force(p, y, g, ws)
                new_mode = SLIP_PLUS if P_stick > 0.0 else SLIP_MINUS
            else:
                new_mode = _mode_at_rest(p, y, g, ws)
            if new_mode == STICK_MODE:
                _physics.project_stick(p, y, g, ws)
                if not (_mode_margin(p, STICK_MODE, y, g, ws) > 0.0):
                    # the projection took |P_stick| to mu_s R: no stick phase starts here
                    new_mode = SLIP_PLUS if _physics.stick_force(p, y, g, ws) > 0.0 \
                        else SLIP_MINUS
            n_switch += 1
            mode = new_mode
            fresh = mode != STICK_MODE
            _set_mode(p, pm, mode)
            t = t_stop
            _physics.rhs(pm, y, f, ws)
            n_rhs += 1
            g_old0 = margin(y, p, 0, alpha_max)
            g_old1 = margin(y, p, 1, alpha_max)
            g_old2 = _mode_margin(p, mode, y, g, ws)
            slope0 = np.nan
            continue
        g_old0 = g_new0
        g_old1 = g_new1
        g_old2 = g_new2
        slope0 = slope1  # f at the new point is the step's last stage (FSAL)
        fresh = False
        t = t_new
        for i in range(m):
            y[i] = y_new[i]
        if mode == STICK_MODE:  # back onto v_rel = 0 (the integration drifts off it)
            _physics.project_stick(p, y, g, ws)
            _physics.rhs(pm, y, f, ws)
            n_rhs += 1
        else:
            for i in range(m):
                f[i] = K[ns, i]
    return (status, t, y, y_out, k_out, n_acc, n_rej, n_rhs, mode_out, load_out, n_switch,
            t_stick, mode, _mode_load(p, mode, y, g, ws))


# -- many runs in one call: the sweeps' batch drivers ------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _batch_outputs(Y0, n_eval):
    """A batch's results before its runs, ``(status, t, y, y_out, n_out, counts)`` as
    :func:`integrate_batch` returns them: every run ``INTERRUPTED`` (not started), at its
    initial state, until it ends."""
    runs = Y0.shape[0]
    return (np.full(runs, INTERRUPTED, dtype=np.int64), np.zeros(runs), Y0.copy(),
            np.empty((runs, n_eval, Y0.shape[1])), np.zeros(runs, dtype=np.int64),
            np.zeros((runs, 4), dtype=np.int64))


@njit(cache=True, error_model="numpy", nogil=True)
def integrate_batch(Y0, t_end, Ps, rtol, atol, t_eval, first_step, max_step, max_steps,
                    off_blade, alpha_max, A, B, C, E, P, order, R, gamma, stop):
    """:func:`integrate` for each row of ``Y0`` (initial states) and ``Ps`` (parameter
    vectors of one N, load code and law), in one compiled call (a sweep's chunk).

    Returns ``(status, t, y, y_out, n_out, counts)``: per run the status code, the final
    time [s] and state, the states at the first ``n_out`` output times (shape ``(runs,
    len(t_eval), 2N)``), and ``counts[:, 0:4]`` = accepted, rejected steps, right-hand sides,
    steps in the friction band. ``stop`` is polled between runs and within each; the runs not
    started when it is set have status ``INTERRUPTED``.
    """
    runs = Y0.shape[0]
    n_eval = t_eval.shape[0]
    status, t_fin, y_fin, y_out, n_out, counts = _batch_outputs(Y0, n_eval)
    for k in range(runs):
        if stop[0] != 0:
            break
        st, t, y, yo, no, na, nr, nh, nb = integrate(
            Y0[k], t_end, Ps[k], rtol, atol, t_eval, first_step, max_step, max_steps,
            off_blade, alpha_max, A, B, C, E, P, order, R, gamma, stop)
        status[k] = st
        t_fin[k] = t
        y_fin[k, :] = y
        y_out[k, :no, :] = yo[:no]
        n_out[k] = no
        counts[k, 0] = na
        counts[k, 1] = nr
        counts[k, 2] = nh
        counts[k, 3] = nb
    return status, t_fin, y_fin, y_out, n_out, counts


@njit(cache=True, error_model="numpy", nogil=True)
def integrate_coulomb_batch(Y0, t_end, Ps, rtol, atol, t_eval, first_step, max_step,
                            max_steps, off_blade, alpha_max, A, B, C, E, P, order, stop):
    """:func:`integrate_coulomb` for each row of ``Y0`` and ``Ps``, in one compiled call.

    Returns ``(status, t, y, y_out, n_out, counts, mode_out, load_out, stick_time, mode_final,
    load_final)``: as :func:`integrate_batch` (``counts[:, 3]`` the number of mode switches),
    with per run the modes and friction loads [N] at the output times, the time in stick [s]
    and the mode and load at the final time.
    """
    runs = Y0.shape[0]
    n_eval = t_eval.shape[0]
    status, t_fin, y_fin, y_out, n_out, counts = _batch_outputs(Y0, n_eval)
    mode_out = np.zeros((runs, n_eval), dtype=np.int64)
    load_out = np.zeros((runs, n_eval))
    stick_time = np.zeros(runs)
    mode_final = np.zeros(runs, dtype=np.int64)
    load_final = np.zeros(runs)
    for k in range(runs):
        if stop[0] != 0:
            break
        (st, t, y, yo, no, na, nr, nh, mo, lo, nsw, stk, mf, lf) = integrate_coulomb(
            Y0[k], t_end, Ps[k], rtol, atol, t_eval, first_step, max_step, max_steps,
            off_blade, alpha_max, A, B, C, E, P, order, stop)
        status[k] = st
        t_fin[k] = t
        y_fin[k, :] = y
        y_out[k, :no, :] = yo[:no]
        mode_out[k, :no] = mo[:no]
        load_out[k, :no] = lo[:no]
        n_out[k] = no
        counts[k, 0] = na
        counts[k, 1] = nr
        counts[k, 2] = nh
        counts[k, 3] = nsw
        stick_time[k] = stk
        mode_final[k] = mf
        load_final[k] = lf
    return (status, t_fin, y_fin, y_out, n_out, counts, mode_out, load_out, stick_time,
            mode_final, load_final)


# -- two runs at a time: the sweeps' Rosenbrock batch driver ----------------------------------
#: Runs a Rosenbrock batch advances side by side (:func:`integrate_batch_lanes`).
LANES = 2


@njit(cache=True, inline="always", error_model="numpy")
def ros_step2(PL, Y, F, h0, h1, JAC, YN, QQ, a, mb, c, e, d, gamma, W, piv, U, y_tmp, ws,
              rtol, atol):
    """:func:`ros_step` for the two lanes of :func:`integrate_batch_lanes` (row ``L`` of each
    array is lane ``L``'s): ``(err0, err1)``. Here one after the other; the two-link kernel
    modules replace it with the two steps' straight-line code interleaved line by line
    (:func:`reut._codegen.interleaved_step`), whose two independent chains of operations the
    processor runs side by side."""
    e0 = ros_step(PL[0], Y[0], F[0], h0, JAC[0], a, mb, c, e, d, gamma, W, piv, U, YN[0],
                  y_tmp, QQ[0], ws, rtol, atol)
    e1 = ros_step(PL[1], Y[1], F[1], h1, JAC[1], a, mb, c, e, d, gamma, W, piv, U, YN[1],
                  y_tmp, QQ[1], ws, rtol, atol)
    return e0, e1


@njit(cache=True, error_model="numpy")
def _band_speed(p, y, n):
    """:func:`reut._physics.sliding_speed` at the state ``y`` [m/s], called rather than in
    line: its loop, in line twice in the unrolled lanes driver, set off a pedantic warning of
    numba's SSA pass (a variable "not in scope"), with the same numbers."""
    return _physics.sliding_speed(p, y, y, p[6], n)


@njit(cache=True, error_model="numpy", nogil=True)
def integrate_batch_lanes(Y0, t_end, Ps, rtol, atol, t_eval, first_step, max_step, max_steps,
                          off_blade, alpha_max, A, B, C, E, P, order, R, gamma, stop):
    """:func:`integrate_batch` for a Rosenbrock method, :data:`LANES` runs at a time.

    Each run takes the steps :func:`integrate` takes, with the same numbers: the same
    Jacobian, step, controller, events, output and counts, in the same order. What differs
    is the schedule: each turn of the loop makes one step attempt in every lane, and a lane
    whose run ends takes the batch's next run. In the two-link kernel modules the two
    attempts are one straight-line function of both (:func:`ros_step2`), so that the
    processor fills the latency of one run's chain of dependent operations (the stages of a
    step follow one another) with the other's, and the loops over the lanes are unrolled
    (:func:`reut._codegen.unrolled_lanes`): a row ``Y[L]`` taken inside the loop costs two
    atomic reference counts each time (numba's), which took a sixth of the time and kept the
    lanes from overlapping. The results equal :func:`integrate_batch`'s bit for bit (tested),
    so that a sweep's point is :func:`reut.simulate`'s run.

    In a loop over the lanes (``for L in range(LANES):``), a lane's arrays are named only as
    ``NAME[L]`` (``PL``, ``Y``, ``F``, ``YN``, ``JAC``, ``QQ``) and its numbers as ``x[L]``,
    and nothing leaves the loop early (no ``continue``, no ``break``): the form the unrolling
    takes.

    Arguments and returns as :func:`integrate_batch` (a Rosenbrock method: ``R`` given).
    """
    runs = Y0.shape[0]
    n = int(Ps[0, 0])
    m = 2 * n
    ns = B.shape[0]
    exponent = -1.0 / (order + 1.0)
    n_eval = t_eval.shape[0]
    status, t_fin, y_fin, y_out, n_out, counts = _batch_outputs(Y0, n_eval)
    # each lane's arrays (rows) and numbers; a lane without a run computes on its last
    # numbers (or these zeros) in the two lanes' step, and nothing reads them
    PL = np.zeros((LANES, Ps.shape[1]))
    Y = np.zeros((LANES, m))
    F = np.zeros((LANES, m))
    YN = np.zeros((LANES, m))
    JAC = np.zeros((LANES, m * m))
    QQ = np.zeros((LANES, m, P.shape[0] + 1))
    run = np.full(LANES, -1, dtype=np.int64)  # the run in each lane; -1: none
    st = np.zeros(LANES, dtype=np.int64)
    tt = np.zeros(LANES)
    hh = np.zeros(LANES)
    h_abs = np.zeros(LANES)
    t_new = np.zeros(LANES)
    min_step = np.zeros(LANES)
    errs = np.zeros(LANES)
    k_out = np.zeros(LANES, dtype=np.int64)
    n_acc = np.zeros(LANES, dtype=np.int64)
    n_rej = np.zeros(LANES, dtype=np.int64)
    n_rhs = np.zeros(LANES, dtype=np.int64)
    n_band = np.zeros(LANES, dtype=np.int64)
    g_old0 = np.zeros(LANES)
    g_old1 = np.zeros(LANES)
    nan_seen = np.zeros(LANES, dtype=np.bool_)
    rejected = np.zeros(LANES, dtype=np.bool_)
    fresh = np.zeros(LANES, dtype=np.bool_)  # at the start of a step (else retrying one)
    over = np.zeros(LANES, dtype=np.bool_)  # ended by an event
    ready = np.zeros(LANES, dtype=np.bool_)  # with an attempt to make this turn
    W = np.empty((m, m))  # scratch of the generic step (the straight-line ones need none)
    piv = np.empty(m, dtype=np.int64)
    U = np.empty((ns + 1, m))
    y_tmp = np.empty(m)
    y_ev = np.empty(m)
    g = np.empty(m)
    ws = np.empty(_physics.workspace_size(n))
    is_friction = int(Ps[0, 1]) == _physics.FRICTION
    next_run = 0
    while True:
        for L in range(LANES):  # each lane to its next attempt
            ready[L] = False
            seeking = True
            while seeking:
                if run[L] < 0:  # a new run: integrate's start
                    if next_run >= runs or stop[0] != 0:
                        seeking = False
                    else:
                        run[L] = next_run
                        next_run += 1
                        for i in range(Ps.shape[1]):
                            PL[L][i] = Ps[run[L], i]
                        for i in range(m):
                            Y[L][i] = Y0[run[L], i]
                        tt[L] = 0.0
                        k_out[L] = 0
                        while k_out[L] < n_eval and t_eval[k_out[L]] <= 0.0:
                            for i in range(m):
                                y_out[run[L], k_out[L], i] = Y[L][i]
                            k_out[L] += 1
                        n_acc[L] = 0
                        n_rej[L] = 0
                        n_band[L] = 0
                        _physics.rhs_jacobian(PL[L], Y[L], F[L], JAC[L], ws)
                        h_abs[L] = _first_step(PL[L], Y[L], F[L], t_end, rtol, atol,
                                               first_step, order, y_tmp, g, ws)
                        n_rhs[L] = 1 if first_step > 0.0 else 2
                        g_old0[L] = margin(Y[L], PL[L], 0, alpha_max)
                        g_old1[L] = margin(Y[L], PL[L], 1, alpha_max)
                        st[L] = COMPLETED
                        nan_seen[L] = False
                        fresh[L] = True
                        over[L] = False
                if seeking:
                    end = over[L]
                    if not end and fresh[L]:  # the top of integrate's loop of steps
                        end = not (tt[L] < t_end)
                        if not end and n_acc[L] >= max_steps:
                            st[L] = MAX_STEPS
                            end = True
                        elif not end and stop[0] != 0:
                            st[L] = INTERRUPTED
                            end = True
                        if not end:
                            min_step[L] = 10.0 * abs(np.nextafter(tt[L], np.inf) - tt[L])
                            if h_abs[L] > max_step:
                                h_abs[L] = max_step
                            elif h_abs[L] < min_step[L]:
                                h_abs[L] = min_step[L]
                            rejected[L] = False
                            fresh[L] = False
                    if not end and not h_abs[L] >= min_step[L]:  # before every attempt
                        st[L] = (NON_FINITE if nan_seen[L] or h_abs[L] != h_abs[L]
                                 else STEP_TOO_SMALL)
                        end = True
                    if end:  # integrate's return, into the batch's arrays
                        status[run[L]] = st[L]
                        t_fin[run[L]] = tt[L]
                        for i in range(m):
                            y_fin[run[L], i] = Y[L][i]
                        n_out[run[L]] = k_out[L]
                        counts[run[L], 0] = n_acc[L]
                        counts[run[L], 1] = n_rej[L]
                        counts[run[L], 2] = n_rhs[L]
                        counts[run[L], 3] = n_band[L]
                        run[L] = -1
                    else:
                        t_new[L] = tt[L] + h_abs[L]
                        if t_new[L] - t_end > 0.0:
                            t_new[L] = t_end
                        hh[L] = t_new[L] - tt[L]
                        h_abs[L] = abs(hh[L])
                        ready[L] = True
                        seeking = False
        if not (ready[0] or ready[1]):
            break
        errs[0], errs[1] = ros_step2(PL, Y, F, hh[0], hh[1], JAC, YN, QQ, A, B, R, E, P,
                                     gamma, W, piv, U, y_tmp, ws, rtol, atol)
        for L in range(LANES):  # each lane's attempt: integrate's controller, and after it
            if ready[L]:
                n_rhs[L] += ns - 1
                accepted, h_next, bad = propose_step(errs[L], h_abs[L], rejected[L], exponent)
                h_abs[L] = h_next
                if not accepted:
                    nan_seen[L] = nan_seen[L] or bad
                    rejected[L] = True
                    n_rej[L] += 1
                else:  # the accepted step's events, output and advance
                    n_acc[L] += 1
                    nan_seen[L] = False
                    if is_friction:
                        if abs(_band_speed(PL[L], YN[L], n)) < PL[L][7] * abs(PL[L][6]):
                            n_band[L] += 1
                    t_stop = t_new[L]
                    ev = -1
                    g_new0 = margin(YN[L], PL[L], 0, alpha_max)
                    g_new1 = margin(YN[L], PL[L], 1, alpha_max)
                    hit0 = off_blade and g_old0[L] > 0.0 and not (g_new0 > 0.0)
                    hit1 = g_old1[L] > 0.0 and not (g_new1 > 0.0)
                    if hit0 or hit1:
                        for which in range(2):
                            if (which == 0 and hit0) or (which == 1 and hit1):
                                hi = _event_time(PL[L], which, alpha_max, tt[L], t_new[L],
                                                 g_old0[L] if which == 0 else g_old1[L],
                                                 g_new0 if which == 0 else g_new1, tt[L],
                                                 hh[L], Y[L], QQ[L], y_ev)
                                if hi < t_stop or ev < 0:
                                    t_stop = hi
                                    ev = which
                    while k_out[L] < n_eval and t_eval[k_out[L]] <= t_stop:
                        if ev < 0 and t_eval[k_out[L]] == t_new[L]:
                            for i in range(m):
                                y_out[run[L], k_out[L], i] = YN[L][i]
                        else:
                            _dense(t_eval[k_out[L]], tt[L], hh[L], Y[L], QQ[L], y_ev)
                            for i in range(m):
                                y_out[run[L], k_out[L], i] = y_ev[i]
                        k_out[L] += 1
                    if ev >= 0:  # an event ends the run there (written at the lane's turn)
                        _dense(t_stop, tt[L], hh[L], Y[L], QQ[L], y_ev)
                        for i in range(m):
                            Y[L][i] = y_ev[i]
                        tt[L] = t_stop
                        st[L] = OFF_BLADE if ev == 0 else ANGLE_LIMIT
                        over[L] = True
                    else:
                        g_old0[L] = g_new0
                        g_old1[L] = g_new1
                        tt[L] = t_new[L]
                        for i in range(m):
                            Y[L][i] = YN[L][i]
                        # no FSAL: f at the new point, and the next step's Jacobian
                        _physics.rhs_jacobian(PL[L], Y[L], F[L], JAC[L], ws)
                        n_rhs[L] += 1
                        fresh[L] = True
    return status, t_fin, y_fin, y_out, n_out, counts


# -- the variational equations: the flow and its derivative together -----------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _variational_rhs(p, z, out, m, f, jac, ws):
    """``(f(y), J(y) Phi)`` of ``z = (y, Phi)`` (``Phi`` row-major ``m x m``) into ``out``."""
    y = z[:m]
    _physics.rhs(p, y, f, ws)
    _physics.jacobian(p, y, jac, ws)
    for i in range(m):
        out[i] = f[i]
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += jac[i * m + k] * z[m + k * m + j]
            out[m + i * m + j] = acc


@njit(cache=True, error_model="numpy", nogil=True)
def variational_flow(y0, t_end, p, rtol, atol, max_steps):
    """The flow ``phi(y0, t_end)`` and its derivative ``d phi / d y0`` (the monodromy matrix
    over a period) from the variational equations ``y' = f(y)``, ``Phi' = J(y) Phi``,
    ``Phi(0) = I``, integrated together by Dormand-Prince 5(4) (:data:`DOPRI5`), the step
    controlled on every component with the error norm of scipy's RK45.

    The Jacobian ``J`` is the model's analytic one: continuous for the regularised friction
    laws (C1, with kinks of the second derivative), so the derivative of the flow is accurate
    to the tolerance, where differences of flows across the kinks are not. No events: the
    caller integrates orbits that stay on the blade.

    The stages are :func:`rk_step`'s with the augmented field in place of the model's: that
    step calls ``_physics.rhs`` by name (the name the specialised kernels replace), so the
    augmented field cannot be passed to it.

    Returns
    -------
    y : ndarray, shape (2N,)
    Phi : ndarray, shape (2N, 2N)
    status : int
        :data:`COMPLETED`, :data:`STEP_TOO_SMALL` (also where the field keeps giving
        non-finite values) or :data:`MAX_STEPS`.
    n_steps : int
    """
    m = y0.shape[0]
    size = m + m * m
    n = int(p[0])
    ws = np.empty(_physics.workspace_size(n))
    f = np.empty(m)
    jac = np.empty(m * m)
    z = np.zeros(size)
    z[:m] = y0
    for i in range(m):
        z[m + i * m + i] = 1.0
    ns = _B.shape[0]
    K = np.empty((ns + 1, size))
    z_new = np.empty(size)
    z_tmp = np.empty(size)
    _variational_rhs(p, z, K[0], m, f, jac, ws)
    t = 0.0
    h = min(1e-4, t_end)
    steps = 0
    status = COMPLETED
    rejected = False
    while t < t_end:
        if steps >= max_steps:
            status = MAX_STEPS
            break
        if h < 1e-14 * max(1.0, t_end):
            status = STEP_TOO_SMALL
            break
        last = t + h >= t_end
        if last:
            h = t_end - t
        for s in range(1, ns):
            for i in range(size):
                dz = 0.0
                for j in range(s):
                    dz += K[j, i] * _A[s, j]
                z_tmp[i] = z[i] + dz * h
            _variational_rhs(p, z_tmp, K[s], m, f, jac, ws)
        for i in range(size):
            acc = 0.0
            for j in range(ns):
                acc += K[j, i] * _B[j]
            z_new[i] = z[i] + h * acc
        _variational_rhs(p, z_new, K[ns], m, f, jac, ws)
        err = 0.0
        for i in range(size):
            e = 0.0
            for j in range(ns + 1):
                e += K[j, i] * _E[j]
            sc = atol + max(abs(z[i]), abs(z_new[i])) * rtol
            err += (e * h / sc) ** 2
        err = math.sqrt(err / size)
        if not math.isfinite(err):  # a stage left the domain: a hard rejection, as
            h *= 0.2                # propose_step does (the size guard ends a hopeless run)
            rejected = True
            continue
        if err <= 1.0:
            t = t_end if last else t + h
            for i in range(size):
                z[i] = z_new[i]
                K[0, i] = K[ns, i]
            steps += 1
            grow = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** -0.2)
            h *= min(1.0, grow) if rejected else grow  # no growth right after a rejection
            rejected = False
        else:
            h *= max(0.2, 0.9 * err ** -0.2)
            rejected = True
    Phi = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            Phi[i, j] = z[m + i * m + j]
    return z[:m].copy(), Phi, status, steps

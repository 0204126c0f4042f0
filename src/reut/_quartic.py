"""Compiled roots and regimes of many real quartics at once (numba), for stability maps.

Why hand-written: numpy and scipy offer no batched polynomial root finder, and calling LAPACK's
eigenvalue routine once per 4x4 matrix costs microseconds per point, too slow for maps of 10^6
points.

Accuracy goal: every root to a small *relative* error, whatever the spread of the magnitudes.
A heavily damped column (large ``c``, or large ``c`` with small ``k``) has a fast root of size
``c / m`` and a slow one of size ``k / c``, many orders apart; its stability is decided by the
slow root, which a method accurate only to ``eps max|s|`` (Ferrari's closed form as used
before, a companion or state-matrix eigensolver) can lose entirely: the rig at ``c = 100``
under the Ziegler load came out diverging (issue 12). Each point therefore goes through:

1. **Fast path** (almost every point of an ordinary chart): Ferrari's closed form through the
   resolvent cubic, in real arithmetic, after scaling the roots to unit size; one Newton step
   per root. Biquadratics (undamped columns, ``p1 = p3 = 0``) are solved exactly as quadratics
   in ``s^2`` by the very operations of :func:`reut.linear.eig`, so that their imaginary roots
   have a zero real part and both decide the undamped regime identically.
2. **Certificate**: for approximations ``z_i`` of the roots of ``p`` (degree ``n``, leading
   coefficient ``a``) the Weierstrass corrections ``W_i = p(z_i) / (a prod_{j!=i} (z_i -
   z_j))`` make ``diag(z) - W 1^T`` a matrix whose eigenvalues are the roots of ``p``;
   Gerschgorin's theorem then puts exactly one root in each disc ``|z - z_i| <= n |W_i|``
   that is disjoint from the others. ``p(z_i)`` is evaluated with a rigorous bound on its
   rounding (and on that of the coefficients), added to ``|p(z_i)|``. A point passes when the
   discs are disjoint and each radius is at most :data:`TOL_ROOT` ``= 1e-10`` of ``|z_i|``:
   every root is then *proven* to that relative accuracy, whatever the magnitudes. It reuses
   the values of the Newton step and costs about a fifth of the solve.
3. **Robust path** (points failing the certificate: widely spread magnitudes, close roots):
   exact zero roots are deflated and the Aberth-Ehrlich simultaneous iteration is started from
   the Newton polygon of the coefficients (Bini 1996, the method of MPSolve), which gives each
   root's magnitude within a small factor however spread; ``p`` is evaluated at each root's own
   scale (coefficients rescaled by powers of two, so nothing over- or underflows), so each
   Newton ratio is accurate relative to its root. A few more Aberth steps with ``p``
   evaluated in double-double arithmetic (compensated Horner) bring every simple root to full
   relative precision even next to a close one; real roots are put on the real axis and
   complex ones in exact conjugate pairs, and the certificate (with the compensated residual)
   is applied again.
4. **Flag**: a point that still fails -- a (near-)multiple root, where no proof is possible in
   double precision, or non-finite values -- is flagged, never labelled from those values:
   :func:`reut.stability.stability_map` recomputes it the way :func:`reut.linear.eig` does.

Beyond the roots, :func:`map_points` forms the coefficients at each point by the operations of
:func:`reut.linear.eig` (polynomials in ``P``; :func:`_coefficients`), with a bound on their
rounding, and :func:`_fragile` asks whether that rounding could change the regime rule's
verdict; such points are flagged for coefficients formed more precisely.

Alternatives considered: a compiled 4x4 Hessenberg QR with balancing is only normwise
backward stable (absolute errors ``eps max|s|``, what lost the small roots); deflating the
large roots and solving the reversed polynomial for the small ones needs the same case
analysis as the Newton polygon, without a proof at the end; a LAPACK fallback for every
spread point costs microseconds per point where half of a heavily damped chart is spread. The
certificate makes the fast closed form safe to keep, so that the benchmark's map stays at the
speed of the old solver (within about a fifth), while the robust path costs a few
microseconds per point only where it is needed.

Compiled with ``cache=True``: a second process does not compile again.
"""

from __future__ import annotations

import cmath
import math

import numba as nb
import numpy as np
from numba.extending import register_jitable

from ._regime import (
    _rightmost_regime,
    _routh_count,
    hurwitz_positive,
    hurwitz_terms,
    quartic_regime,
)

register_jitable(quartic_regime)  # the regime rule, compiled here, plain Python in reut.linear
register_jitable(_routh_count)
register_jitable(hurwitz_positive)
register_jitable(hurwitz_terms)
register_jitable(_rightmost_regime)

#: Relative radius within which every root is proven, else the point is flagged.
TOL_ROOT = 1e-10
_EPS = 2.220446049250313e-16
#: Bound on the rounding of a complex Horner evaluation of a quartic and of its coefficients,
#: relative to sum |a_k| |z|^k: about 16 eps for the evaluation (a complex multiply-add per
#: degree, gamma-type bound) and 4 eps for the scaled coefficients; doubled for safety.
_HORNER = 40.0 * _EPS
_MAXIT = 100


# -- the fast path -------------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _real_quadratic(b, c):
    """Roots of y^2 + b y + c for real b, c, numerically stable."""
    disc = b * b - 4.0 * c
    if disc >= 0.0:
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        if q == 0.0:
            return 0j, 0j
        return complex(q), complex(c / q)
    im = 0.5 * math.sqrt(-disc)
    return complex(-0.5 * b, im), complex(-0.5 * b, -im)


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _largest_cubic_root(A, B, C):
    """Largest real root of m^3 + A m^2 + B m + C (real coefficients)."""
    P3 = B - A * A / 3.0
    Q3 = 2.0 * A * A * A / 27.0 - A * B / 3.0 + C
    D = (Q3 / 2.0) ** 2 + (P3 / 3.0) ** 3
    if D > 0.0:
        sd = math.sqrt(D)
        u, v = -Q3 / 2.0 + sd, -Q3 / 2.0 - sd
        t = np.cbrt(u) + np.cbrt(v)
    elif P3 < 0.0:
        rr = math.sqrt(-P3 / 3.0)
        arg = min(1.0, max(-1.0, (3.0 * Q3) / (2.0 * P3) / rr))
        t = 2.0 * rr * math.cos(math.acos(arg) / 3.0)
    else:
        t = 0.0
    m = t - A / 3.0
    for _it in range(2):  # Newton polish on the cubic
        f = ((m + A) * m + B) * m + C
        df = (3.0 * m + 2.0 * A) * m + B
        if df == 0.0:
            break
        m -= f / df
    return m


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _monic_roots(b, c, d, e, out):
    """Roots of x^4 + b x^3 + c x^2 + d x + e with O(1) coefficients, into out[0:4]."""
    p = c - 3.0 * b * b / 8.0
    q = d - b * c / 2.0 + b * b * b / 8.0
    b2 = b * b
    r = e - b * d / 4.0 + b2 * c / 16.0 - 3.0 * b2 * b2 / 256.0
    shift = -b / 4.0
    m = 0.0
    if abs(q) > 1e-13:
        # resolvent cubic m^3 + p m^2 + (p^2/4 - r) m - q^2/8 = 0 has a root m > 0
        m = _largest_cubic_root(p, p * p / 4.0 - r, -q * q / 8.0)
    if m <= 1e-300:
        # (near) biquadratic in y
        y1, y2 = _real_quadratic(p, r)
        s1, s2 = cmath.sqrt(y1), cmath.sqrt(y2)
        out[0], out[1], out[2], out[3] = s1 + shift, -s1 + shift, s2 + shift, -s2 + shift
        return
    s = math.sqrt(2.0 * m)
    h = p / 2.0 + m
    g = q / (2.0 * s)
    y1, y2 = _real_quadratic(s, h - g)
    y3, y4 = _real_quadratic(-s, h + g)
    out[0], out[1], out[2], out[3] = y1 + shift, y2 + shift, y3 + shift, y4 + shift


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _polish_certify(b, c, d, e, y, tol):
    """One Newton step per root of y^4 + b y^3 + c y^2 + d y + e, and the certificate.

    The certificate (module notes) is formed at the closed-form roots, with the values of
    ``p`` that the Newton step needs anyway: each root lies in its Gerschgorin disc, hence
    within the disc's radius plus the step of the polished root. True when the discs are
    disjoint and each root is so proven to ``tol`` of its modulus; any non-finite value fails.
    A step longer than 1e-6 of the root's size is not taken: the closed form is already that
    accurate, so such a step means a (near-)multiple root, where Newton's step is unreliable
    (and the certificate fails).
    """
    # squared distances and moduli: no hypot
    d01 = _abs2(y[0] - y[1])
    d02 = _abs2(y[0] - y[2])
    d03 = _abs2(y[0] - y[3])
    d12 = _abs2(y[1] - y[2])
    d13 = _abs2(y[1] - y[3])
    d23 = _abs2(y[2] - y[3])
    y0, y1, y2, y3 = _abs2(y[0]), _abs2(y[1]), _abs2(y[2]), _abs2(y[3])
    # disjoint discs: each radius is at most tol |y_i| (checked below), so this suffices
    t2 = 4.0 * tol * tol
    ok = (
        d01 > t2 * max(y0, y1)
        and d02 > t2 * max(y0, y2)
        and d03 > t2 * max(y0, y3)
        and d12 > t2 * max(y1, y2)
        and d13 > t2 * max(y1, y3)
        and d23 > t2 * max(y2, y3)
    )
    for i in range(4):
        if i == 0:
            den2, ax2 = d01 * d02 * d03, y0
        elif i == 1:
            den2, ax2 = d01 * d12 * d13, y1
        elif i == 2:
            den2, ax2 = d02 * d12 * d23, y2
        else:
            den2, ax2 = d03 * d13 * d23, y3
        xr, xi = y[i].real, y[i].imag
        ax = math.sqrt(ax2)
        # Horner for f, f' and the bound sum |a_k| |y|^k together, in real arithmetic
        fr, fi = 1.0, 0.0
        dr, di = 0.0, 0.0
        g = 1.0
        for a in (b, c, d, e):
            dr, di = dr * xr - di * xi + fr, dr * xi + di * xr + fi
            fr, fi = fr * xr - fi * xi + a, fr * xi + fi * xr
            g = g * ax + abs(a)
        step = 0.0  # a bound on the step's length
        den = dr * dr + di * di
        if den != 0.0:
            inv = 1.0 / den
            sr = (fr * dr + fi * di) * inv
            si = (fi * dr - fr * di) * inv
            if sr * sr + si * si <= 1e-12 * max(1.0, ax2):
                y[i] = complex(xr - sr, xi - si)
                step = abs(sr) + abs(si)
        # Gerschgorin radius 4 (|f| + rounding) / prod |y_i - y_j| plus the step, within
        # tol |y_i| (of the polished root, whose modulus is at least |y_i| - step)
        room = tol * (ax - step) - step
        lhs = 4.0 * (abs(fr) + abs(fi) + _HORNER * g)
        if not (room > 0.0 and lhs * lhs <= room * room * den2 < math.inf):
            ok = False
    return ok


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _abs2(z):
    return z.real * z.real + z.imag * z.imag


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _biquadratic(p0, p2, p4, out):
    """Roots of p0 s^4 + p2 s^2 + p4, by the operations of ``reut.linear._biquadratic_roots``."""
    disc = complex(p2 * p2 - 4.0 * p0 * p4, 0.0)
    sq = cmath.sqrt(disc)
    sign = 1.0 if p2 >= 0 else -1.0
    q = -0.5 * (p2 + sign * sq)
    x1 = 0j
    x2 = 0j
    if q != 0:
        x1 = q / p0
        x2 = p4 / q
    r1, r2 = cmath.sqrt(x1), cmath.sqrt(x2)
    out[0], out[1], out[2], out[3] = r1, -r1, r2, -r2


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _fast(p0, p1, p2, p3, p4, out):
    """Closed form + Newton step + certificate; True when every root is proven to TOL_ROOT."""
    b, c, d, e = p1 / p0, p2 / p0, p3 / p0, p4 / p0
    rho = math.sqrt(math.sqrt(abs(e)))
    if rho == 0.0:
        rho = max(abs(b), abs(c) ** 0.5, abs(d) ** (1.0 / 3.0))
    if not (0.0 < rho < math.inf):
        return False
    r2 = rho * rho
    bs, cs, ds, es = b / rho, c / r2, d / (r2 * rho), e / (r2 * r2)
    _monic_roots(bs, cs, ds, es, out)
    ok = _polish_certify(bs, cs, ds, es, out, TOL_ROOT)
    for i in range(4):
        out[i] = out[i] * rho
    return ok


# -- the robust path -----------------------------------------------------------------------------
@nb.njit(cache=True, inline="always", error_model="numpy")
def _scale_exponents(q, n, z):
    """``(k, ex)``: ``|z| = m 2^k`` (``m`` in [0.5, 1)) and the largest binary exponent of the
    terms ``q_j z^j`` (for the exact rescalings by powers of two of the evaluations)."""
    _m, k = math.frexp(abs(z))
    ex = -(1 << 30)
    for j in range(n + 1):
        if q[j] != 0.0:
            _mj, ej = math.frexp(q[j])
            ex = max(ex, ej + k * j)
    return k, ex


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _scaled_eval(q, n, z, with_derivative):
    """p(z) = sum q[k] z^k at the scale of z: returns (F, F', G, ex, k).

    With ``z = 2^k y`` and the coefficients rescaled by powers of two (exactly) so that the
    largest term at ``|z|`` is of order one, ``p(z) = 2^ex F``, ``p'(z) = 2^(ex - k) F'`` and
    ``G = sum |b_j| |y|^j`` bounds the terms (for the rounding bound ``_HORNER G``).
    """
    k, ex = _scale_exponents(q, n, z)
    y = complex(math.ldexp(z.real, -k), math.ldexp(z.imag, -k))
    ay = abs(y)
    F = 0j
    Fp = 0j
    G = 0.0
    for j in range(n, -1, -1):
        bj = math.ldexp(q[j], k * j - ex)
        if with_derivative:
            Fp = Fp * y + F
        F = F * y + bj
        G = G * ay + abs(bj)
    return F, Fp, G, ex, k


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _two_sum(a, b):
    """s + e = a + b exactly (Knuth)."""
    s = a + b
    t = s - a
    return s, (a - (s - t)) + (b - t)


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _two_prod(a, b):
    """p + e = a b exactly (Dekker's splitting; |a|, |b| well inside the range)."""
    p = a * b
    c = 134217729.0 * a
    ah = c - (c - a)
    al = a - ah
    c = 134217729.0 * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _dd_mul(h, lo, b):
    """(h + lo) b in double-double."""
    p, e = _two_prod(h, b)
    e += lo * b
    s = p + e
    return s, e - (s - p)


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _dd_add(h1, l1, h2, l2):
    """(h1 + l1) + (h2 + l2) in double-double."""
    s, e = _two_sum(h1, h2)
    e += l1 + l2
    t = s + e
    return t, e - (t - s)


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _dd_cfma(rh, rl, ih, il, yr, yi, cr, cl, ci, cil):
    """(r + i i) (yr + i yi) + (c + i ci) with double-double parts and a double y."""
    a_h, a_l = _dd_mul(rh, rl, yr)
    b_h, b_l = _dd_mul(ih, il, yi)
    re_h, re_l = _dd_add(a_h, a_l, -b_h, -b_l)
    re_h, re_l = _dd_add(re_h, re_l, cr, cl)
    a_h, a_l = _dd_mul(rh, rl, yi)
    b_h, b_l = _dd_mul(ih, il, yr)
    im_h, im_l = _dd_add(a_h, a_l, b_h, b_l)
    im_h, im_l = _dd_add(im_h, im_l, ci, cil)
    return re_h, re_l, im_h, im_l


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _scaled_eval_dd(q, n, z):
    """As _scaled_eval, with p and p' accumulated in double-double (compensated Horner).

    Returns (F, F', bound, ex, k): F is the value rounded to double, and ``bound`` bounds
    ``|F - exact|`` (one rounding of F plus a double-double Horner bound ~ eps^2 G, and the
    underflow of tiny rescaled coefficients).
    """
    k, ex = _scale_exponents(q, n, z)
    yr, yi = math.ldexp(z.real, -k), math.ldexp(z.imag, -k)
    ay = math.sqrt(yr * yr + yi * yi)
    fr, frl, fi, fil = 0.0, 0.0, 0.0, 0.0
    dr, drl, di, dil = 0.0, 0.0, 0.0, 0.0
    G = 0.0
    for j in range(n, -1, -1):
        bj = math.ldexp(q[j], k * j - ex)
        dr, drl, di, dil = _dd_cfma(dr, drl, di, dil, yr, yi, fr, frl, fi, fil)
        fr, frl, fi, fil = _dd_cfma(fr, frl, fi, fil, yr, yi, bj, 0.0, 0.0, 0.0)
        G = G * ay + abs(bj)
    F = complex(fr + frl, fi + fil)
    bound = 2.0 * _EPS * abs(F) + 1024.0 * _EPS * _EPS * G + 1e-300
    return F, complex(dr + drl, di + dil), bound, ex, k


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _newton_polygon_start(q, n, z):
    """Starting points of the Aberth iteration on circles given by the Newton polygon."""
    logs = np.empty(n + 1)
    for j in range(n + 1):
        logs[j] = math.log(abs(q[j])) if q[j] != 0.0 else -math.inf
    hull = np.empty(n + 1, np.int64)
    h = 0
    for j in range(n + 1):
        if logs[j] == -math.inf:
            continue
        while h >= 2:
            j1, j2 = hull[h - 2], hull[h - 1]
            # pop j2 unless it lies strictly above the chord j1 -> j (upper convex hull)
            if (logs[j2] - logs[j1]) * (j - j1) <= (logs[j] - logs[j1]) * (j2 - j1):
                h -= 1
            else:
                break
        hull[h] = j
        h += 1
    sigma = 0.7  # breaks the symmetry about the real axis
    i = 0
    for e in range(h - 1):
        k1, k2 = hull[e], hull[e + 1]
        m = k2 - k1
        u = math.exp((logs[k1] - logs[k2]) / m)
        for j in range(m):
            ang = 2.0 * math.pi * j / m + 2.0 * math.pi * k1 / n + sigma
            z[i] = u * complex(math.cos(ang), math.sin(ang))
            i += 1


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _aberth(q, n, z):
    """Aberth-Ehrlich iteration (Gauss-Seidel updates) for the n roots of sum q[k] s^k."""
    _newton_polygon_start(q, n, z)
    done = np.zeros(n, np.bool_)
    for _it in range(_MAXIT):
        moving = False
        for i in range(n):
            if done[i]:
                continue
            F, Fp, G, ex, k = _scaled_eval(q, n, z[i], True)
            if abs(F) <= _HORNER * G:  # a root of the polynomial to within rounding
                done[i] = True
                continue
            if Fp == 0:
                z[i] = z[i] * complex(1.0 + 1e-3, 1e-3)
                moving = True
                continue
            N = F / Fp
            N = complex(math.ldexp(N.real, k), math.ldexp(N.imag, k))
            S = 0j
            for j in range(n):
                if j != i:
                    dz = z[i] - z[j]
                    if dz != 0:
                        S += 1.0 / dz
            den = 1.0 - N * S
            if den == 0:  # numba's complex division raises whatever the error model
                return False
            step = N / den
            if not (abs(step.real) < math.inf and abs(step.imag) < math.inf):
                return False
            z[i] = z[i] - step
            if abs(step) <= 2.0 * _EPS * abs(z[i]):
                done[i] = True
            else:
                moving = True
        if not moving:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _refine(q, n, z):
    """Aberth sweeps with the compensated evaluation: each root to full relative precision.

    The plain iteration stops where rounding hides p(z); with residuals accurate to eps^2 a
    few more steps bring every simple root of the given polynomial to the nearest doubles,
    even where roots are close together (the coefficients are taken as exact).
    """
    for _sweep in range(8):
        moving = False
        for i in range(n):
            F, Fp, bound, ex, k = _scaled_eval_dd(q, n, z[i])
            if abs(F) <= bound or Fp == 0:
                continue
            N = F / Fp
            N = complex(math.ldexp(N.real, k), math.ldexp(N.imag, k))
            S = 0j
            for j in range(n):
                if j != i and z[i] != z[j]:
                    S += 1.0 / (z[i] - z[j])
            den = 1.0 - N * S
            if den == 0:  # numba's complex division raises whatever the error model
                return
            step = N / den
            if not (abs(step.real) < math.inf and abs(step.imag) < math.inf):
                return
            z[i] = z[i] - step
            if abs(step) > 2.0 * _EPS * abs(z[i]):
                moving = True
        if not moving:
            return


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _radii(q, n, z, rad):
    """Relative Gerschgorin-Weierstrass radii of the approximations z (module notes).

    ``p(z_i)`` comes from the compensated evaluation with its error bound; products are kept
    as mantissa and exponent, so roots of any spread give finite radii. Returns True when
    every radius is finite; ``rad[i]`` is relative to ``|z_i|``.
    """
    for i in range(n):
        zi = z[i]
        if zi == 0 or not (abs(zi) < math.inf):
            return False
        F, _Fp, bound, ex, _k = _scaled_eval_dd(q, n, zi)
        num = n * (abs(F) + bound)
        mant, e = math.frexp(abs(q[n]))
        for j in range(n):
            f = abs(zi - z[j]) if j != i else abs(zi)
            if f == 0.0:
                return False
            mant *= f
            mant, ej = math.frexp(mant)
            e += ej
        rad[i] = math.ldexp(num / mant, ex - e)
        if not (rad[i] < math.inf):
            return False
    return True


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _certified(q, n, z, tol):
    rad = np.empty(n)
    if not _radii(q, n, z, rad):
        return False
    for i in range(n):
        if not (rad[i] <= tol):
            return False
        for j in range(i):
            if not (abs(z[i] - z[j]) > rad[i] * abs(z[i]) + rad[j] * abs(z[j])):
                return False
    return True


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _symmetrise(q, n, z):
    """Real roots onto the real axis, complex ones into exact conjugate pairs."""
    rad = np.empty(n)
    if not _radii(q, n, z, rad):
        return
    for i in range(n):
        if abs(z[i].imag) <= rad[i] * abs(z[i]):
            z[i] = complex(z[i].real, 0.0)
    for i in range(n):
        if z[i].imag > 0.0:
            best, dist = -1, math.inf
            for j in range(n):
                if z[j].imag < 0.0 and abs(z[j] - z[i].conjugate()) < dist:
                    best, dist = j, abs(z[j] - z[i].conjugate())
            if best >= 0:
                w = 0.5 * (z[i] + z[best].conjugate())
                z[i], z[best] = w, w.conjugate()


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _robust(p0, p1, p2, p3, p4, out):
    """Zero roots deflated, Aberth from the Newton polygon, refinement, certificate.

    True when every root is proven to TOL_ROOT.
    """
    c = np.array((p4, p3, p2, p1, p0))  # ascending powers
    if p0 == 0.0:  # no quartic (a root at infinity): flagged, and no division by zero below
        for i in range(4):
            out[i] = complex(math.nan, math.nan)
        return False
    nz = 0
    while nz < 4 and c[nz] == 0.0:
        out[nz] = 0j
        nz += 1
    n = 4 - nz
    q = c[nz:]
    z = np.empty(n, np.complex128)
    if n == 1:
        z[0] = complex(-q[0] / q[1])
    elif not _aberth(q, n, z):
        for i in range(n):
            out[nz + i] = z[i]
        return False
    else:
        _refine(q, n, z)
    _symmetrise(q, n, z)
    for i in range(n):
        out[nz + i] = z[i]
    return n == 1 or _certified(q, n, z, TOL_ROOT)


# -- one point, and the batched entry points -----------------------------------------------------
@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _roots_one(a0, a1, a2, a3, a4, out):
    """Roots of one quartic into out; True when exact (biquadratic) or proven to TOL_ROOT.

    Nothing here may raise: an exception inside the parallel loop of :func:`certified_roots`
    would be lost (the point silently unset) and resurface later; float divisions follow the
    numpy error model (inf, nan: checked), complex divisions are guarded by hand.
    """
    if a0 == 0.0 or not (abs(a0) < math.inf):  # no quartic: flagged
        for i in range(4):
            out[i] = complex(math.nan, math.nan)
        return False
    if a1 == 0.0 and a3 == 0.0:
        _biquadratic(a0, a2, a4, out)
    elif not _fast(a0, a1, a2, a3, a4, out):
        tmp = np.empty(4, np.complex128)
        for i in range(4):
            tmp[i] = out[i]
        if not _robust(a0, a1, a2, a3, a4, out):
            # keep the better-looking set (finite), flagged either way
            finite = True
            for i in range(4):
                finite = finite and abs(out[i]) < math.inf
            if not finite:
                for i in range(4):
                    out[i] = tmp[i]
            return False
    for i in range(4):
        if not (abs(out[i].real) < math.inf and abs(out[i].imag) < math.inf):
            return False
    return True


@nb.njit(cache=True, parallel=True, error_model="numpy")
def certified_roots(coef):
    """Roots of ``coef[i, 0] s^4 + ... + coef[i, 4]`` for every row, and whether each is proven.

    Returns ``(roots, ok)`` of shapes (N, 4) and (N,): ``ok[i]`` is True when the roots of row
    ``i`` are exact (biquadratic) or each proven to a relative error of :data:`TOL_ROOT`.
    """
    n = coef.shape[0]
    out = np.empty((n, 4), np.complex128)
    ok = np.empty(n, np.bool_)
    for i in nb.prange(n):
        ok[i] = _roots_one(coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3], coef[i, 4], out[i])
    return out, ok


def quartic_roots(coef):
    """Roots of ``coef[i, 0] s^4 + ... + coef[i, 4]`` for every row ``i``; shape (N, 4)."""
    return certified_roots(np.ascontiguousarray(coef, dtype=np.float64))[0]


# -- coefficients, their rounding, and whether the regime survives it ----------------------------
#: Rounding of the coefficients as assembled in double precision, relative to the sum of the
#: magnitudes of their terms: the entries of M (a few products and sums of positive terms),
#: then at most eight operations deep (products, sums of six terms, Horner in P); doubled.
COEF_ROUNDING = 32.0 * _EPS


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _coefficients(P, m11, m12, m22, b00, b01, b11, k00, k01, k11, l00, l01, l10, l11):
    """p0 .. p4 at load P, and the sums of the magnitudes of their terms.

    From the entries of ``M``, ``C`` and ``K`` (symmetric) and ``L``, by the very operations of
    :func:`reut.linear._poly_coefficients` and its ``_Poly`` arithmetic (polynomials in ``P``,
    then Horner), so that the result is that of :func:`reut.linear.eig` bit for bit
    (``tests/test_stability_robust.py`` checks it). Terms that cancel exactly in the
    polynomials in ``P`` (``det L = 0`` for the follower loads) are never formed at each load.
    """
    A00, A01, A10, A11 = m11, m12, m12, m22
    B00, B01, B10, B11 = b00, b01, b01, b11
    K00, K01, K10, K11 = k00, k01, k01, k11
    L00, L01, L10, L11 = l00, l01, l10, l11
    p0 = A00 * A11 - A01 * A10
    p1 = A00 * B11 + B00 * A11 - A01 * B10 - B01 * A10
    c20 = K11 * A00 + B00 * B11 + K00 * A11 - K10 * A01 - B01 * B10 - K01 * A10
    c21 = L11 * A00 + 0.0 + L00 * A11 - L10 * A01 + 0.0 - L01 * A10
    c30 = K11 * B00 + K00 * B11 - K10 * B01 - K01 * B10
    c31 = L11 * B00 + L00 * B11 - L10 * B01 - L01 * B10
    c40 = K00 * K11 - K01 * K10
    c41 = (K00 * L11 + L00 * K11) - (K01 * L10 + L01 * K10)
    c42 = L00 * L11 - L01 * L10
    p2 = c21 * P + c20
    p3 = c31 * P + c30
    p4 = (c42 * P + c41) * P + c40
    # the same sums with every term counted by its magnitude
    aP = abs(P)
    t0 = abs(A00 * A11) + abs(A01 * A10)
    t1 = abs(A00 * B11) + abs(B00 * A11) + abs(A01 * B10) + abs(B01 * A10)
    t2 = ((abs(L11 * A00) + abs(L00 * A11) + abs(L10 * A01) + abs(L01 * A10)) * aP
          + abs(K11 * A00) + abs(B00 * B11) + abs(K00 * A11) + abs(K10 * A01) + abs(B01 * B10)
          + abs(K01 * A10))  # fmt: skip
    t3 = ((abs(L11 * B00) + abs(L00 * B11) + abs(L10 * B01) + abs(L01 * B10)) * aP
          + abs(K11 * B00) + abs(K00 * B11) + abs(K10 * B01) + abs(K01 * B10))  # fmt: skip
    t4 = (((abs(L00 * L11) + abs(L01 * L10)) * aP
           + abs(K00 * L11) + abs(L00 * K11) + abs(K01 * L10) + abs(L01 * K10)) * aP
          + abs(K00 * K11) + abs(K01 * K10))  # fmt: skip
    return p0, p1, p2, p3, p4, t0, t1, t2, t3, t4


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _point(e, step, i):
    """_coefficients at point i of the entries e (P, M11, M12, M22, C11, C12, C22, K11, K12, K22,
    L11, L12, L21, L22), each a 1-D array read at index ``i * step[k]`` (0 for a constant)."""
    return _coefficients(e[0][i * step[0]], e[1][i * step[1]], e[2][i * step[2]],
                         e[3][i * step[3]], e[4][i * step[4]], e[5][i * step[5]],
                         e[6][i * step[6]], e[7][i * step[7]], e[8][i * step[8]],
                         e[9][i * step[9]], e[10][i * step[10]], e[11][i * step[11]],
                         e[12][i * step[12]], e[13][i * step[13]])  # fmt: skip


@nb.njit(cache=True, parallel=True, error_model="numpy")
def coefficients(e, step, n):
    """:func:`_coefficients` at the n points of the entries ``e`` (see :func:`_point`).

    Returns ``(coef, terms)``, each of shape (n, 5).
    """
    coef = np.empty((n, 5))
    terms = np.empty((n, 5))
    for i in nb.prange(n):
        r = _point(e, step, i)
        for j in range(5):
            coef[i, j] = r[j]
            terms[i, j] = r[5 + j]
    return coef, terms


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _fragile(z, p0, p1, p2, p3, p4, d0, d1, d2, d3, d4, proven, tol_re, tol_rh):
    """True when coefficient errors up to ``d0 .. d4`` could change the regime rule's verdict.

    The rule (:func:`reut._regime.quartic_regime`) compares the Hurwitz quantities with
    ``tol_rh`` times the size of their terms and the roots with ``tol_re max|s|``; the verdict
    is taken as settled when the errors that the coefficients' bounds carry into each of these
    quantities stay under a tenth of its tolerance (first-order bounds, for the roots through
    ``|dz| <= sum_j d_j |z|^(4-j) / |p'(z)|``). A quantity that vanishes identically, as the
    Hurwitz determinant of a mode that leaves the damped hinge still, then stays within its
    tolerance band. Undamped points: the signs of the discriminant, ``p2`` and ``p4``.
    """
    a0, a1, a2, a3, a4 = abs(p0), abs(p1), abs(p2), abs(p3), abs(p4)
    if p1 == 0.0 and p3 == 0.0:  # undamped: exact roots from p0 x^2 + p2 x + p4, x = s^2
        disc = p2 * p2 - 4.0 * p0 * p4
        ddisc = (2.0 * a2 + d2) * d2 + 4.0 * (a0 * d4 + a4 * d0 + d0 * d4)
        ddisc += 4.0 * _EPS * (p2 * p2 + 4.0 * a0 * a4)
        if not (abs(disc) > ddisc):
            return True
        return disc > 0.0 and not (a4 > d4 and a2 > d2)
    r = 0.0
    for i in range(4):
        r = max(r, math.sqrt(_abs2(z[i])))
    h2 = p1 * p2 - p0 * p3
    s2 = a1 * a2 + a0 * a3
    dh2 = (a2 + d2) * d1 + a1 * d2 + (a3 + d3) * d0 + a0 * d3 + 4.0 * _EPS * s2
    if not (dh2 <= 0.1 * tol_rh * s2):
        return True
    s3 = a1 * a2 * a3 + a0 * a3 * a3 + a1 * a1 * a4
    dh3 = ((a3 + d3) * dh2 + abs(h2) * d3 + (2.0 * a1 + d1) * d1 * (a4 + d4) + a1 * a1 * d4
           + 8.0 * _EPS * s3)  # fmt: skip
    if not (dh3 <= 0.1 * tol_rh * s3):
        return True
    s4 = a0 * r * r * r * r
    if not (d4 <= 0.1 * tol_rh * s4 and d1 <= 0.1 * tol_rh * a1):
        return True
    h3 = h2 * p3 - p1 * p1 * p4
    if (p1 - d1 > tol_rh * a1 and h2 - dh2 > tol_rh * s2 and h3 - dh3 > tol_rh * s3
            and p4 - d4 > tol_rh * s4):  # fmt: skip
        return False  # stable by Routh-Hurwitz whatever the rounding: the roots do not count
    if not proven:
        return False  # the roots are recomputed elsewhere; their own test is not available
    # dz_i = 1.1 t_i / (a0 prod_k |z_i - z_k|) <= lim and <= sep_i / 10, compared squared
    lim = 0.1 * tol_re * r
    for i in range(4):
        az = math.sqrt(_abs2(z[i]))
        t = 1.1 * ((((d0 * az + d1) * az + d2) * az + d3) * az + d4)
        den2 = a0 * a0
        sep2 = math.inf
        for k in range(4):
            if k != i:
                dk2 = _abs2(z[i] - z[k])
                den2 *= dk2
                sep2 = min(sep2, dk2)
        if not (t * t <= min(lim * lim, 0.01 * sep2) * den2 < math.inf):
            return True
    return False


@nb.njit(cache=True, error_model="numpy")  # float division by zero: inf or nan
def _evaluate(p0, p1, p2, p3, p4, d0, d1, d2, d3, d4, out, tol_re, tol_im, tol_rh, judge_roots):
    """Roots into out, regime code, spectral abscissa and status (see map_points).

    ``judge_roots`` False: only the Hurwitz part of :func:`_fragile` (for coefficients that are
    correctly rounded, whose roots are as accurate as the data allow).
    """
    ok = _roots_one(p0, p1, p2, p3, p4, out)
    finite = True
    for i in range(4):
        finite = finite and abs(out[i].real) < math.inf and abs(out[i].imag) < math.inf
    if not finite:
        return -1, math.nan, 1
    code, a = quartic_regime(out, p0, p1, p2, p3, p4, tol_re, tol_im, tol_rh)
    if _fragile(out, p0, p1, p2, p3, p4, d0, d1, d2, d3, d4, ok and judge_roots, tol_re, tol_rh):
        return code, a, 2
    return code, a, 0 if ok else 1


@nb.njit(cache=True, parallel=True, error_model="numpy")
def map_points(e, step, n, tol_re, tol_im, tol_rh):
    """Roots, regimes and their status at the n points of a stability map.

    ``e`` and ``step``: the entries of ``M``, ``C``, ``K``, ``L`` and the load (see
    :func:`_point`). Each point: the coefficients (:func:`_coefficients`) with their rounding
    bound ``COEF_ROUNDING`` times their terms, the roots (module notes), the regime by
    :func:`reut._regime.quartic_regime`. Status 0: roots proven and regime settled; 1: roots
    not proven (a near-multiple root, or non-finite values): recompute; 2: the coefficients'
    rounding could change the regime (:func:`_fragile`): recompute them more precisely.
    Returns roots (n, 4), codes (n,) int8, spectral abscissa (n,) and status (n,) int8.
    """
    out = np.empty((n, 4), np.complex128)
    codes = np.empty(n, np.int8)
    absc = np.empty(n)
    status = np.empty(n, np.int8)
    u = COEF_ROUNDING
    for i in nb.prange(n):
        p0, p1, p2, p3, p4, t0, t1, t2, t3, t4 = _point(e, step, i)
        c, a, s = _evaluate(p0, p1, p2, p3, p4, u * t0, u * t1, u * t2, u * t3, u * t4, out[i],
                            tol_re, tol_im, tol_rh, True)  # fmt: skip
        codes[i], absc[i], status[i] = c, a, s
    return out, codes, absc, status


@nb.njit(cache=True, parallel=True, error_model="numpy")
def evaluate_rows(coef, bounds, tol_re, tol_im, tol_rh, judge_roots):
    """As :func:`map_points`, for given coefficients (N, 5) and bounds on their errors (N, 5)."""
    n = coef.shape[0]
    out = np.empty((n, 4), np.complex128)
    codes = np.empty(n, np.int8)
    absc = np.empty(n)
    status = np.empty(n, np.int8)
    for i in nb.prange(n):
        c, a, s = _evaluate(coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3], coef[i, 4],
                            bounds[i, 0], bounds[i, 1], bounds[i, 2], bounds[i, 3], bounds[i, 4],
                            out[i], tol_re, tol_im, tol_rh, judge_roots)  # fmt: skip
        codes[i], absc[i], status[i] = c, a, s
    return out, codes, absc, status


@nb.njit(cache=True, parallel=True, error_model="numpy")
def regimes(roots, coef, tol_re, tol_im, tol_rh):
    """Regime codes and spectral abscissa of given roots (rows of ``roots`` and ``coef``)."""
    n = coef.shape[0]
    codes = np.empty(n, np.int8)
    absc = np.empty(n, np.float64)
    for i in nb.prange(n):
        code, a = quartic_regime(roots[i], coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3],
                                 coef[i, 4], tol_re, tol_im, tol_rh)  # fmt: skip
        codes[i] = code
        absc[i] = a
    return codes, absc

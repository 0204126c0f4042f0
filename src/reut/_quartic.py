"""Compiled roots of many real quartics at once (numba), for batched stability maps.

Why hand-written: numpy and scipy offer no batched polynomial root finder, and calling LAPACK's
eigenvalue routine once per 4x4 companion matrix costs microseconds per point, too slow for
maps of 10^6 points. Here each quartic is solved in closed form (Ferrari's method through the
resolvent cubic, in real arithmetic, after scaling the roots to unit size), then each root is
polished by Newton's method on the original polynomial. Biquadratics (undamped columns,
``p1 = p3 = 0``) are solved exactly as quadratics in ``s^2``, so their imaginary roots have a
zero real part. Compiled with ``cache=True``: a second process does not compile again.
"""

from __future__ import annotations

import cmath
import math

import numba as nb
import numpy as np
from numba.extending import register_jitable

from ._regime import quartic_regime

register_jitable(quartic_regime)  # the regime rule, compiled here, plain Python in reut.linear


@nb.njit(cache=True)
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


@nb.njit(cache=True)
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


@nb.njit(cache=True)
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


@nb.njit(cache=True)
def _polish(b, c, d, e, out):
    """One Newton step per root on the monic polynomial.

    A step longer than 1e-6 of the root's size is not taken: the closed form is already that
    accurate, so such a step means a (near-)multiple root, where Newton's step is unreliable.
    """
    for i in range(4):
        x = out[i]
        xr, xi = x.real, x.imag
        # Horner for f and f' together, in real arithmetic
        fr, fi = 1.0, 0.0
        dr, di = 0.0, 0.0
        for a in (b, c, d, e):
            dr, di = dr * xr - di * xi + fr, dr * xi + di * xr + fi
            fr, fi = fr * xr - fi * xi + a, fr * xi + fi * xr
        den = dr * dr + di * di
        if den == 0.0:
            continue
        sr = (fr * dr + fi * di) / den
        si = (fi * dr - fr * di) / den
        if sr * sr + si * si <= 1e-12 * max(1.0, xr * xr + xi * xi):
            out[i] = complex(xr - sr, xi - si)


@nb.njit(cache=True)
def _roots_one(a0, a1, a2, a3, a4, out):
    if a1 == 0.0 and a3 == 0.0:
        # biquadratic: exact as a quadratic in x = s^2
        x1, x2 = _real_quadratic(a2 / a0, a4 / a0)
        r1, r2 = cmath.sqrt(x1), cmath.sqrt(x2)
        out[0], out[1], out[2], out[3] = r1, -r1, r2, -r2
        return
    b, c, d, e = a1 / a0, a2 / a0, a3 / a0, a4 / a0
    rho = math.sqrt(math.sqrt(abs(e)))
    if rho == 0.0:
        rho = max(abs(b), abs(c) ** 0.5, abs(d) ** (1.0 / 3.0))
    if rho == 0.0:
        rho = 1.0
    r2 = rho * rho
    bs, cs, ds, es = b / rho, c / r2, d / (r2 * rho), e / (r2 * r2)
    _monic_roots(bs, cs, ds, es, out)
    _polish(bs, cs, ds, es, out)
    for i in range(4):
        out[i] = out[i] * rho


@nb.njit(cache=True, parallel=True)
def quartic_roots(coef):
    """Roots of ``coef[i, 0] s^4 + ... + coef[i, 4]`` for every row ``i``; shape (N, 4)."""
    n = coef.shape[0]
    out = np.empty((n, 4), np.complex128)
    for i in nb.prange(n):
        _roots_one(coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3], coef[i, 4], out[i])
    return out


@nb.njit(cache=True, parallel=True)
def roots_and_regimes(coef, tol_re, tol_im, tol_rh):
    """Roots, regime codes and spectral abscissa for every row of ``coef`` (p0 .. p4).

    Regimes by :func:`reut._regime.quartic_regime` (the rule of :func:`reut.linear.classify`):
    Routh-Hurwitz decides stability of damped points, the exact roots that of undamped ones;
    a root is real when ``|Im s| <= tol_im max |s|``. Returns arrays of shape (N, 4), (N,), (N,).
    """
    n = coef.shape[0]
    out = np.empty((n, 4), np.complex128)
    codes = np.empty(n, np.int8)
    absc = np.empty(n, np.float64)
    for i in nb.prange(n):
        p0, p1, p2, p3, p4 = coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3], coef[i, 4]
        _roots_one(p0, p1, p2, p3, p4, out[i])
        code, a = quartic_regime(out[i], p0, p1, p2, p3, p4, tol_re, tol_im, tol_rh)
        codes[i] = code
        absc[i] = a
    return out, codes, absc

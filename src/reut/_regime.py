"""The regime rule of the two-link column, written once (plain Python and compiled).

:func:`quartic_regime` classifies one point from the four roots and the coefficients of its
characteristic polynomial. :func:`reut.linear.classify` calls it as plain Python (a few points,
no compiler at start-up); the batched stability maps of :mod:`reut.stability` call it compiled
(:mod:`reut._quartic` registers it with numba). The tolerances are those of the module notes of
:mod:`reut.linear`.
"""

from __future__ import annotations

import math

#: A root is unstable when ``Re s > TOL_RE max|s|`` (damped points).
TOL_RE = 1e-9
#: A root is real when ``|Im s| <= TOL_IM max|s|``.
TOL_IM = 1e-7
#: A Hurwitz quantity within ``TOL_RH`` of its terms' size is rounding-level.
TOL_RH = 1e-11


def quartic_regime(roots, p0, p1, p2, p3, p4, tol_re, tol_im, tol_rh):
    """Regime code (0 stable, 1 flutter, 2 divergence, 3 both) and spectral abscissa.

    ``roots`` are the four roots of ``p0 s^4 + .. + p4``. Damped points (``p1`` or ``p3``
    nonzero): stable when the four Hurwitz quantities of Eq. (26) exceed ``tol_rh`` times the
    size of their terms; otherwise a root is unstable when ``Re s > tol_re max|s|`` (a root on
    the imaginary axis is not), and when a Hurwitz quantity is clearly negative but no root
    passes that tolerance the rightmost roots are the unstable ones. Undamped points: exact
    roots, unstable when ``Re s > 0``. A root is real when ``|Im s| <= tol_im max|s|``.
    """
    r = 0.0
    a = -math.inf
    for j in range(4):
        z = roots[j]
        r = max(r, abs(z))
        a = max(a, z.real)
    if r == 0.0:
        r = 1.0
    damped = p1 != 0.0 or p3 != 0.0
    cut = 0.0
    hidden = False
    if damped:
        h2, h3, s1, s2, s3, s4 = hurwitz_terms(p0, p1, p2, p3, p4, r)
        if hurwitz_positive(p0, p1, p2, p3, p4, r, tol_rh):
            return 0, a
        neg = p1 < -tol_rh * s1 or h2 < -tol_rh * s2 or h3 < -tol_rh * s3 or p4 < -tol_rh * s4
        cut = tol_re * r  # a root on the imaginary axis is not unstable
        if neg and a <= cut:
            hidden = True  # Hurwitz clearly unstable, no root past the tolerance: the rightmost
            cut = a - tol_re * r
            count = _routh_count(p0, p1, h2, h3, p4)
            if count > 0:
                return _rightmost_regime(roots, count, tol_im * r), a
    fl = 0
    dv = 0
    for j in range(4):
        z = roots[j]
        if z.real > cut or (hidden and z.real >= cut):
            if abs(z.imag) <= tol_im * r:
                dv = 2
            else:
                fl = 1
    return fl + dv, a


def hurwitz_terms(p0, p1, p2, p3, p4, r):
    """``(h2, h3, s1, s2, s3, s4)``: the Hurwitz quantities ``p1 p2 - p0 p3`` and ``h2 p3 -
    p1^2 p4`` of Eq. (26), and the sizes of the terms of ``p1``, ``h2``, ``h3`` and ``p4`` (the
    last as ``|p0| r^4``, ``r`` the roots' largest magnitude or a bound on it)."""
    h2 = p1 * p2 - p0 * p3
    h3 = h2 * p3 - p1 * p1 * p4
    s1 = abs(p1)
    s2 = abs(p1 * p2) + abs(p0 * p3)
    s3 = abs(p1 * p2 * p3) + abs(p0 * p3 * p3) + abs(p1 * p1 * p4)
    s4 = abs(p0) * r * r * r * r
    return h2, h3, s1, s2, s3, s4


def hurwitz_positive(p0, p1, p2, p3, p4, r, tol_rh):
    """Whether the four Hurwitz quantities of Eq. (26) exceed ``tol_rh`` times the size of
    their terms (:func:`hurwitz_terms`), ``r`` bounding the roots' magnitude (``max|s|``, or
    any larger bound: the test is then stricter): the damped point is stable
    (:func:`quartic_regime`'s first test)."""
    h2, h3, s1, s2, s3, s4 = hurwitz_terms(p0, p1, p2, p3, p4, r)
    return p1 > tol_rh * s1 and h2 > tol_rh * s2 and h3 > tol_rh * s3 and p4 > tol_rh * s4


def _routh_count(p0, p1, h2, h3, p4):
    """The number of roots in the right half-plane by Routh's rule: the sign changes along the
    first column of the Routh array, ``p0, p1, h2 / p1, h3 / h2, p4`` (Eq. (26)'s quantities);
    0 where an entry is zero or not finite (the rule does not count then)."""
    if p1 == 0.0 or h2 == 0.0:
        return 0
    col = (p0, p1, h2 / p1, h3 / h2, p4)
    count = 0
    for j in range(4):
        u = col[j]
        v = col[j + 1]
        if not (math.isfinite(u) and math.isfinite(v)) or u == 0.0 or v == 0.0:
            return 0
        if (u > 0.0) != (v > 0.0):
            count += 1
    return count


def _rightmost_regime(roots, count, tol_im):
    """The regime code of the ``count`` rightmost of the four ``roots`` taken as the unstable
    ones (a complex root's conjugate with it): where Hurwitz's quantities are clearly unstable
    but no root's real part passes the tolerance, Routh's count says how many are. With a
    tolerance band about the rightmost instead (``Re s >= a - tol_re max|s|``), a stable real
    root -2.7e-4 1/s within 0.028 of a flutter pair's +3e-4 was counted too (``max|s|`` =
    2.8e7 1/s, c = 1000 N m s/rad): "flutter-divergence" where only the pair grows (hostile
    review)."""
    order = [0, 1, 2, 3]
    for i in range(4):  # by real part, rightmost first (four entries: a simple sort)
        for j in range(3 - i):
            if roots[order[j]].real < roots[order[j + 1]].real:
                order[j], order[j + 1] = order[j + 1], order[j]
    fl = 0
    dv = 0
    for k in range(min(count, 4)):
        z = roots[order[k]]
        if abs(z.imag) <= tol_im:
            dv = 2
        else:
            fl = 1
    return fl + dv

"""Compiled loops over a run's samples for its summary: the windows' half-ranges and the upward
mean-crossings of the outcome's classification (:func:`reut.results.classified_motion`), the
check that an exact Coulomb run keeps its law (:func:`reut.simulate._coulomb_kept`), and the
bounds of the check that no event was jumped over (:func:`reut.simulate._events_kept`).

Written by hand (numba) because numpy takes each of them in several passes over the 10^4
samples of a run, with a temporary array each (``x - mean``, two comparisons, their
conjunction, the indices, the interpolation; the sines of the slip samples' angles, the rows
copied out): about a fifth of a sweep point's time beside its integration (the exact Coulomb
sweep of issue 9's benchmark), a pass each here. The numbers are numpy's: a maximum and a
minimum are exact, a crossing is interpolated by the same operations in the same order, and
the mean about which the crossings are taken stays numpy's (its pairwise sum), computed by the
caller. The loops assume finite samples (the callers check them first, or know them to be
within a bound).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from . import _physics


@nb.njit(cache=True, error_model="numpy")
def window_half_ranges(x, bounds, out):
    """Half the range ``(max - min) / 2`` of ``x`` over each window ``[bounds[2k],
    bounds[2k + 1])`` (at least one sample each), into ``out[k]``."""
    for k in range(out.shape[0]):
        a = bounds[2 * k]
        b = bounds[2 * k + 1]
        hi = x[a]
        lo = x[a]
        for i in range(a + 1, b):
            v = x[i]
            if v > hi:
                hi = v
            elif v < lo:
                lo = v
        out[k] = 0.5 * (hi - lo)


@nb.njit(cache=True, error_model="numpy")
def upward_crossings(t, x, mean):
    """The upward crossings of ``mean`` by ``x`` at the times ``t`` [s] (linear interpolation
    between the samples on either side): ``(count, first, last)``, the times [s] NaN when
    there are none."""
    count = 0
    first = np.nan
    last = np.nan
    if x.shape[0] < 2:
        return count, first, last
    z0 = x[0] - mean
    for i in range(x.shape[0] - 1):
        z1 = x[i + 1] - mean
        if z0 < 0.0 and z1 >= 0.0:
            c = t[i] - z0 * (t[i + 1] - t[i]) / (z1 - z0)
            if count == 0:
                first = c
            last = c
            count += 1
        z0 = z1
    return count, first, last


@nb.njit(cache=True, error_model="numpy")
def coulomb_stray(p, y, mode, force, limit, v_slack):
    """The first sample at which an exact Coulomb run breaks its law, and how: ``(index,
    1)`` for a stick force ``|P| > limit`` [N], ``(index, 2)`` for a slip whose ``mode v_rel``
    is below ``-v_slack`` [m/s] (the contact sliding against its slip); ``(-1, 0)`` where
    none does. ``y``: the state at the samples, one row each; ``mode`` and ``force`` [N]
    there, as the driver gave them."""
    n = int(p[0])
    for k in range(y.shape[0]):
        if mode[k] == 0:
            if not abs(force[k]) <= limit:
                return k, 1
        elif not mode[k] * _physics.sliding_speed(p, y[k], y[k], p[6], n) >= -v_slack:
            return k, 2
    return -1, 0


@nb.njit(cache=True, error_model="numpy")
def event_bounds(p, y):
    """One pass over the samples ``y`` (the state, one row each) for the check that no event
    was jumped over (:func:`reut.simulate._events_kept`): ``(max |alpha_i|, max |alpha_N|,
    max sum_j l_j |alpha_j|)`` [rad, rad, m]; NaN where a sample is not finite."""
    n = int(p[0])
    top = 0.0
    top_n = 0.0
    reach = 0.0
    for k in range(y.shape[0]):
        s = 0.0
        for j in range(n):
            a = abs(y[k, j])
            if not a <= top:  # a NaN too: it stays
                top = a
            s += p[_physics.HEADER + j] * a
        a = abs(y[k, n - 1])
        if not a <= top_n:
            top_n = a
        if not s <= reach:
            reach = s
    return top, top_n, reach

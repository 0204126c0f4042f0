"""Linear stability of an N-link chain: eigenvalues, regimes, critical loads (any N).

The linearised equations are Eq. (12) with N rows, ``M a'' + C a' + (K + P L) a = 0``, with the
matrices of :mod:`reut.chain` (``L`` from the derivative of the forces of :mod:`reut._physics`).
For a two-link chain :func:`reut.linear.critical_loads` and :func:`reut.linear.eig` use the
exact polynomial method of the column (the fast path); for N != 2 this module is used.

Regime rule (as for the column): ``stable`` with no root ``Re s > 0`` (marginal roots count as
stable), ``flutter`` when the unstable roots are complex, ``divergence`` when they are real,
``flutter-divergence`` with both. Under the conservative loads (dead, contact) ``K + P L`` is
symmetric and decides exactly (stable when positive semi-definite, else divergence, never
flutter). Under the others an undamped chain is judged on the eigenvalues ``mu`` of
``M^-1 (K + P L)`` (``s^2 = -mu``: stable when every ``mu`` is real and >= 0), a damped one on
the roots ``s`` of the state matrix with the tolerances of the column (``Re s > 1e-9 max|s|``
unstable, ``|Im| <= 1e-7 max|s|`` real); roots smaller than ``1e-7 max|s|`` are below what
double precision resolves (a double root at 0 splits by the square root of the rounding) and
count as marginal.

How no change of regime is missed. A regime can change only where (a) a root crosses
``s = 0``, i.e. ``det(K + P L) = 0``; (b) a pair crosses the imaginary axis at ``s = +-i w``;
(c) two roots collide (a complex pair becomes two real roots, or, undamped, two real ``mu``
become a complex pair). (a) is the generalised eigenvalue problem of the pencil ``(K, -L)``:
every such load is found, exactly up to rounding. (b), for a damped chain, is found exactly
too: the state matrix ``A(P) = A0 + P A1`` is affine in ``P``, and so is its bialternate sum
``B(P) = 2 A(P) (.) I``, whose eigenvalues are the sums ``s_i + s_j`` (``i < j``); a pair
``+-i w`` makes ``B(P)`` singular, so every Hopf load is a real generalised eigenvalue of
``(B0, -B1)`` (Guckenheimer, Myers & Sturmfels 1997; Govaerts 2000, Sect. 4.4). (c) has no
such linear-algebra form; it is found by a scan of the regime on a grid of 801 loads, refined
by continuation: a cell across which the spectrum moves by more than half the smallest
distance between two of its eigenvalues (those that can change the regime) is split in 8, up
to 6 times (a collision makes two eigenvalues meet, so it cannot hide in a cell that passes
this test unless the motion reverses within it). Changes of regime are then located by
bisection to 1e-13 relative.

The guarantee is therefore: every static and every Hopf boundary is found; a collision
boundary is found unless it lies in a cell where the eigenvalues pass the continuation test
but collide and separate again in between. For an undamped chain the flutter boundaries are
such collisions (its spectrum is symmetric, ``s`` and ``-s``, which makes the bialternate
test degenerate). A hypothesis test checks the result against a dense scan of 4001 loads on
random chains of 3 to 8 links (and 300 further random chains against 8001 loads found no
miss when this was written).
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError
from .loads import Load, load_class

__all__ = ["chain_matrices", "chain_eig", "chain_critical_loads", "chain_regimes",
           "chain_quasistatic_loads"]

_TOL_RE = 1e-9
_TOL_IM = 1e-7
#: Roots below 1e-7 of the largest are unresolved in double precision (a double root at 0
#: splits by sqrt(machine epsilon) of the matrix's size) and count as marginal, not unstable.
_TOL_TINY = 1e-7
_SCAN = 801


def chain_matrices(chain, load):
    """``(M, C, K, L)`` of Eq. (12) for the chain [kg m^2, N m s/rad, N m/rad, m]."""
    return (chain.mass_matrix(), chain.damping_matrix(), chain.stiffness_matrix(),
            chain.load_matrix(load))


def _state_pieces(chain, cls):
    M, C, K, L = chain_matrices(chain, cls)
    n = chain.links
    Minv = np.linalg.inv(M)
    A0 = np.zeros((2 * n, 2 * n))
    A0[:n, n:] = np.eye(n)
    A0[n:, :n] = -Minv @ K
    A0[n:, n:] = -Minv @ C
    A1 = np.zeros((2 * n, 2 * n))
    A1[n:, :n] = -Minv @ L
    return A0, A1


def chain_regimes(chain, load, P) -> np.ndarray:
    """Regime codes (indices into :data:`reut.linear.REGIMES`) at loads ``P`` [N] (1-D)."""
    cls = load_class(load)
    P = np.atleast_1d(np.asarray(P, dtype=float))
    M, C, K, L = chain_matrices(chain, cls)
    E = K[None] + P[:, None, None] * L[None]
    if cls.conservative:
        E = 0.5 * (E + np.transpose(E, (0, 2, 1)))
        lam = np.linalg.eigvalsh(E)
        scale = np.max(np.abs(lam), axis=-1)
        return np.where(lam[:, 0] >= -1e-12 * scale, 0, 2)
    if not chain.damped:
        mu = np.linalg.eigvals(np.linalg.solve(M[None], E))
        scale = np.max(np.abs(mu), axis=-1, keepdims=True)
        scale = np.where(scale > 0, scale, 1.0)
        resolved = np.abs(mu) > _TOL_TINY * scale
        cplx = resolved & (np.abs(mu.imag) > _TOL_IM * scale)
        neg = resolved & (~cplx) & (mu.real < -_TOL_IM * scale)
        return np.any(cplx, axis=-1).astype(int) + 2 * np.any(neg, axis=-1).astype(int)
    A0, A1 = _state_pieces(chain, cls)
    s = np.linalg.eigvals(A0[None] + P[:, None, None] * A1[None])
    scale = np.max(np.abs(s), axis=-1, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    unstable = (s.real > _TOL_RE * scale) & (np.abs(s) > _TOL_TINY * scale)
    real = np.abs(s.imag) <= _TOL_IM * scale
    return (np.any(unstable & ~real, axis=-1).astype(int)
            + 2 * np.any(unstable & real, axis=-1).astype(int))


def chain_eig(chain, load):
    """Eigen-analysis of the linearised chain at one load (see :func:`reut.linear.eig`)."""
    from .linear import REGIMES, Eigen

    if not isinstance(load, Load):
        raise ParameterError(f"load = {load!r} must be a load with its magnitude, e.g. "
                             "Reut(5.0) [N]")
    cls = type(load)
    A0, A1 = _state_pieces(chain, cls)
    values, vectors = np.linalg.eig(A0 + load.P * A1)
    order = np.lexsort((-values.imag, -values.real))
    regime = REGIMES[int(chain_regimes(chain, cls, [load.P])[0])]
    return Eigen(cls.name, load.P, values[order], vectors[:, order], regime)


def _finite_real(values, lo, hi) -> list[float]:
    out = []
    for z in values:
        if not np.isfinite(z):
            continue
        if abs(z.imag) <= 1e-8 * max(1.0, abs(z.real)) and lo < z.real < hi:
            out.append(float(z.real))
    return sorted(out)


def chain_quasistatic_loads(chain, load, lo: float, hi: float) -> tuple[float, ...]:
    """Loads in ``(lo, hi)`` [N] where ``det(K + P L) = 0``: the pencil ``(K, -L)``."""
    from scipy.linalg import eigvals

    cls = load_class(load)
    _, _, K, L = chain_matrices(chain, cls)
    return tuple(_finite_real(eigvals(K, -L), lo, hi))


def _bialternate(A: np.ndarray) -> np.ndarray:
    """The bialternate sum ``2 A (.) I`` (size n(n-1)/2): eigenvalues ``s_i + s_j``, ``i < j``."""
    n = A.shape[0]
    idx = [(p, q) for p in range(1, n) for q in range(p)]
    m = len(idx)
    B = np.zeros((m, m))
    pos = {pq: k for k, pq in enumerate(idx)}
    for k, (p, q) in enumerate(idx):
        # (A X + X A^T) on the antisymmetric basis e_p e_q^T - e_q e_p^T
        for r in range(n):
            for (i, j, sign) in ((r, q, A[r, p]), (p, r, A[r, q])):
                # contribution sign * (e_i e_j^T - e_j e_i^T) with i, j
                if i == j or sign == 0.0:
                    continue
                a, b, s = (i, j, sign) if i > j else (j, i, -sign)
                B[pos[(a, b)], k] += s
    return B


def chain_critical_loads(chain, load, P_range):
    """Every change of regime of the linearised chain within ``P_range`` [N].

    See the module notes for how the boundaries are found and what is guaranteed. Returns a
    :class:`reut.linear.CriticalLoads`.
    """
    from scipy.linalg import eigvals

    from .linear import REGIMES, CriticalLoads, Transition

    cls = load_class(load)
    lo, hi = P_range
    static = list(chain_quasistatic_loads(chain, cls, lo, hi))
    hopf: list[float] = []
    if chain.damped and not cls.conservative:
        A0, A1 = _state_pieces(chain, cls)
        hopf = _finite_real(eigvals(_bialternate(A0), -_bialternate(A1)), lo, hi)
    exact = sorted(set(static) | set(hopf))
    grid = _refined_grid(chain, cls, np.linspace(lo, hi, _SCAN))
    points = np.unique(np.concatenate([grid, exact]))
    # regimes on the open intervals between consecutive points
    mids = 0.5 * (points[:-1] + points[1:])
    codes = chain_regimes(chain, cls, mids)
    transitions = []
    for k in range(len(mids) - 1):
        ra, rb = int(codes[k]), int(codes[k + 1])
        if ra == rb:
            continue
        edge = float(points[k + 1])
        if edge in static:
            Pc, mech = edge, "static"
        elif edge in hopf:
            Pc, mech = edge, "hopf"
        else:
            Pc, mech = _bisect(chain, cls, float(mids[k]), float(mids[k + 1]), ra), "collision"
        transitions.append(Transition(Pc, REGIMES[ra], REGIMES[rb], mech))
    at_zero = REGIMES[int(chain_regimes(chain, cls, [0.0])[0])] if lo <= 0 <= hi else None
    return CriticalLoads(cls.name, (lo, hi), tuple(transitions), tuple(static), at_zero,
                         REGIMES[int(codes[0])], None)


def _spectra(chain, cls, P: np.ndarray) -> np.ndarray:
    """The eigenvalues whose collisions can change the regime, at each load, shape (n, m).

    Damped: the roots ``s`` of the state matrix; undamped: the eigenvalues ``mu`` of
    ``M^-1 (K + P L)``.
    """
    M, C, K, L = chain_matrices(chain, cls)
    if chain.damped:
        A0, A1 = _state_pieces(chain, cls)
        return np.linalg.eigvals(A0[None] + P[:, None, None] * A1[None])
    E = K[None] + P[:, None, None] * L[None]
    return np.linalg.eigvals(np.linalg.solve(M[None], E))


def _unresolved(left: np.ndarray, right: np.ndarray, damped: bool) -> np.ndarray:
    """Cells whose eigenvalues may collide between the cell's ends (vectorised over cells).

    With ``d`` the largest distance from an eigenvalue at one end to the nearest one at the
    other (how far the spectrum moves across the cell) and ``g`` the smallest distance
    between two eigenvalues at either end, a cell is unresolved when ``d > g / 2``: two
    eigenvalues may meet inside it. For a damped chain only the roots with ``Re s >= 0`` at
    an end take part (a collision in the left half-plane changes no regime).
    """
    def keep(lam):
        if not damped:
            return lam
        scale = np.max(np.abs(lam), axis=-1, keepdims=True)
        return np.where(lam.real >= -_TOL_RE * scale, lam, np.nan)

    a, b = keep(left), keep(right)
    cross = np.abs(a[:, :, None] - right[:, None, :])
    back = np.abs(b[:, :, None] - left[:, None, :])
    move = np.maximum(np.nanmax(np.where(np.isnan(cross), -np.inf, cross).min(axis=2), axis=1),
                      np.nanmax(np.where(np.isnan(back), -np.inf, back).min(axis=2), axis=1))

    def gap(lam, full):
        d = np.abs(lam[:, :, None] - full[:, None, :])
        m = full.shape[1]
        d[:, np.arange(m), np.arange(m)] = np.inf
        d = np.where(np.isnan(d), np.inf, d)
        return d.min(axis=(1, 2))

    g = np.minimum(gap(a, left), gap(b, right))
    return move > 0.5 * g


def _refined_grid(chain, cls, grid: np.ndarray, levels: int = 6,
                  max_points: int = 20_000) -> np.ndarray:
    """The scan grid, refined where the eigenvalues cannot be followed from cell end to end.

    An unresolved cell (:func:`_unresolved`) is split in 8, up to ``levels`` times, so that
    collisions that open and close a regime within one coarse cell are still seen.
    """
    if cls.conservative:
        return grid
    lam = _spectra(chain, cls, grid)
    pts, specs = grid, lam
    for _ in range(levels):
        bad = np.nonzero(_unresolved(specs[:-1], specs[1:], chain.damped))[0]
        if bad.size == 0 or pts.size + 7 * bad.size > max_points:
            break
        new = np.concatenate([np.linspace(pts[i], pts[i + 1], 9)[1:-1] for i in bad])
        new_specs = _spectra(chain, cls, new)
        allp = np.concatenate([pts, new])
        order = np.argsort(allp, kind="stable")
        pts, specs = allp[order], np.concatenate([specs, new_specs])[order]
    return pts


def _bisect(chain, cls, a: float, b: float, ra: int) -> float:
    while b - a > 1e-13 * max(1.0, abs(a), abs(b)):
        mid = 0.5 * (a + b)
        if int(chain_regimes(chain, cls, [mid])[0]) == ra:
            a = mid
        else:
            b = mid
    return 0.5 * (a + b)

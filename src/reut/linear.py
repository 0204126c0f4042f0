"""Linear stability of the straight column: matrices, eigenvalues, regimes, critical loads.

The linearised equations Eq. (11) read, in matrix form Eq. (12),

    M a'' + C a' + (K + P L) a = 0,        a = (alpha1, alpha2),

with ``P > 0`` compressive. Seeking ``a = A exp(s t)`` (the paper's ``s = omega = -i Omega``,
Eq. (14)) gives the characteristic polynomial

    det(M s^2 + C s + K + P L) = p0 s^4 + p1 s^3 + p2 s^2 + p3 s + p4,

whose coefficients are polynomials in ``P`` (degree <= 1 for p2, p3 and <= 2 for p4).

Regimes: the regime is ``stable`` with no unstable root, ``flutter`` when the unstable roots are
complex, ``divergence`` when they are real, ``flutter-divergence`` when both occur. A damped
column is stable exactly when the Routh-Hurwitz conditions Eq. (26) hold, so no tolerance decides
stability; an undamped one (``c1 = c2 = 0``) is classified from the exact roots of the
biquadratic ``p0 x^2 + p2 x + p4`` in ``x = s^2``, so that marginal (purely imaginary)
stability counts as stable. The only tolerance: a root is *real* when
``|Im lambda| <= 1e-7 max |lambda|`` (see :func:`classify`).

Critical loads are found without a grid. A regime can change only where a root crosses the
imaginary axis or two roots collide; along ``P`` these are the real zeros of three polynomials in
``P``, formed exactly from the coefficients:

* ``p4(P) = det(K + P L)`` -- a root crosses at ``s = 0`` (the quasi-static bifurcations);
* the Hurwitz determinant ``H3 = p1 p2 p3 - p0 p3^2 - p1^2 p4`` (damped) or the discriminant
  ``p2^2 - 4 p0 p4`` (undamped) -- a pair crosses at ``s = +-i w`` (flutter boundary), Eq. (26);
* the discriminant of the quartic (damped) -- two roots collide on the real axis.

Their real zeros in the load range are the candidates; the regime is evaluated between
consecutive candidates, and each candidate across which it changes is refined by Brent's method
on its polynomial (bracket of +-1e-6 relative, tolerance 1e-14 relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.polynomial import Polynomial

from ._checks import _brief, read_only_fields, real
from .column import MAGNITUDE
from .errors import ParameterError
from .loads import Load, load_class

__all__ = [
    "REGIMES",
    "mass_matrix",
    "damping_matrix",
    "stiffness_matrix",
    "load_matrix",
    "state_matrix",
    "CharacteristicPolynomial",
    "characteristic_polynomial",
    "Eigen",
    "eig",
    "classify",
    "RouthHurwitz",
    "routh_hurwitz",
    "Transition",
    "CriticalLoads",
    "critical_loads",
    "quasistatic_loads",
    "default_range",
]

#: Regime names, indexed by the integer codes of :func:`classify`.
REGIMES: tuple[str, ...] = ("stable", "flutter", "divergence", "flutter-divergence")
from ._regime import TOL_IM as _TOL_IM  # noqa: E402
from ._regime import TOL_RE as _TOL_RE  # noqa: E402
from ._regime import TOL_RH as _TOL_RH  # noqa: E402


class _Poly:
    """Minimal real polynomial (ascending coefficients in plain floats).

    numpy's ``Polynomial`` costs microseconds per operation in argument checking; the critical
    loads need about a hundred operations on polynomials of degree <= 6, so this keeps
    :func:`critical_loads` well under a millisecond of arithmetic.
    """

    __slots__ = ("c",)

    def __init__(self, c):
        self.c = [float(x) for x in c] or [0.0]

    def _wrap(self, x):
        return x if isinstance(x, _Poly) else type(self)([x])

    def __add__(self, other):
        a, b = self.c, self._wrap(other).c
        n = max(len(a), len(b))
        return type(self)(
            [(a[i] if i < len(a) else 0.0) + (b[i] if i < len(b) else 0.0) for i in range(n)]
        )

    __radd__ = __add__

    def __neg__(self):
        return type(self)([-x for x in self.c])

    def __sub__(self, other):
        return self + (-self._wrap(other))

    def __rsub__(self, other):
        return self._wrap(other) - self

    def __mul__(self, other):
        a, b = self.c, self._wrap(other).c
        out = [0.0] * (len(a) + len(b) - 1)
        for i, x in enumerate(a):
            if x:
                for j, y in enumerate(b):
                    out[i + j] += x * y
        return _Poly(out)

    __rmul__ = __mul__

    def __pow__(self, n: int):
        out = _Poly([1.0])
        for _ in range(n):
            out = out * self
        return out

    def __call__(self, x):
        acc = 0.0 * x
        for a in reversed(self.c):
            acc = acc * x + a
        return acc

    def deriv(self):
        return _Poly([i * a for i, a in enumerate(self.c)][1:])

    @property
    def coef(self) -> np.ndarray:
        return np.array(self.c)

    def roots(self) -> np.ndarray:
        """All complex roots; those beyond about 1e250 (a leading coefficient below 1e-250 of
        the largest) are left out, so that the companion matrix stays finite."""
        big = max((abs(x) for x in self.c), default=0.0)
        if big == 0.0:
            return np.empty(0, complex)
        c = [x / big for x in self.c]
        while len(c) > 1 and abs(c[-1]) < 1e-250:
            c.pop()
        if len(c) <= 1:
            return np.empty(0, complex)
        return np.roots(c[::-1]).astype(complex)


# -- structures: the two-link fast path and N-link chains ----------------------------------------
@dataclass(frozen=True)
class _TwoLink:
    """The names the exact two-link method reads, for a two-link :class:`~reut.chain.Chain`."""

    l1: float
    l2: float
    k1: float
    k2: float
    c1: float
    c2: float
    m: tuple[float, float, float]
    #: The two-link Chain these come from (for the certified maps, :func:`_certified`).
    source: Any = field(default=None, compare=False, repr=False)

    def mass_coefficients(self):
        return self.m

    @property
    def damped(self) -> bool:
        return self.c1 > 0 or self.c2 > 0

    @property
    def symmetric(self) -> bool:
        return self.l1 == self.l2 and self.k1 == self.k2

    @property
    def load_unit(self) -> float:
        return self.k1 / self.l1


def _dispatch(structure):
    """``(two_link, None)`` for a column or a two-link chain, ``(None, chain)`` otherwise."""
    from .chain import Chain
    from .column import Column

    if isinstance(structure, Column | _TwoLink):
        return structure, None
    if isinstance(structure, Chain):
        if structure.links != 2:
            return None, structure
        m = structure.mass_matrix()
        (l1, l2), (k1, k2), (c1, c2) = (structure.lengths, structure.stiffnesses,
                                        structure.viscosities)
        return _TwoLink(l1, l2, k1, k2, c1, c2, (m[0, 0], m[0, 1], m[1, 1]), structure), None
    raise ParameterError(f"structure = {structure!r} is not a Column or a Chain; allowed: "
                         "Column.preset(name), Column(...), Chain(...) or Chain.from_toml(path)")


#: Largest condition number of ``M`` or ``K`` for which the linear analysis answers: the
#: results lose about ``cond * 1e-16`` relative (a stiff second hinge, k2 = 1e12 k1, moves the
#: buckling load in its 5th digit; k2 = 1e15 k1 in its first), so beyond 1e9 -- 6 digits
#: left -- it reports a numerical failure instead of a number.
MAX_CONDITION = 1e9


def _analysed(structure):
    """:func:`_dispatch` for the analyses (eig, critical loads, ...): also refuses, as a
    :class:`~reut.errors.ConvergenceError`, a structure whose ``M`` or ``K`` is too
    ill-conditioned for double precision (parameters together spanning too many orders of
    magnitude, though each is within 1e-15..1e15)."""
    from .errors import ConvergenceError

    column, chain = _dispatch(structure)
    checks = [("M", mass_matrix(structure), "masses and lengths"),
              ("K", stiffness_matrix(structure), "hinge stiffnesses")]
    for name, matrix, what in checks:
        cond = np.linalg.cond(matrix)
        if not cond <= MAX_CONDITION:
            raise ConvergenceError(
                f"the {what} span too many orders of magnitude for double precision: "
                f"cond({name}) = {cond:.3g} > {MAX_CONDITION:g}, beyond which critical loads, "
                "eigenvalues and regimes are no longer reliable; bring the parameters closer "
                "to each other's scale")
    if chain is not None and chain.damped:
        _check_root_spread(chain)
    return column, chain


#: Largest ratio of the unloaded damped chain's largest root to its smallest, ``|s|``, for
#: which the linear analysis answers: the small roots carry the rounding of the large ones,
#: ``1e-16 max|s|``, so beyond 1e10 fewer than 6 digits are left of them (a 3-link chain with
#: c = 1e9 N m s/rad, whose slow roots ``-k/c`` are 1e-18 of its fast ones ``-c/m``, grew at
#: +1.8e-7 1/s where the exact root is -1e-9).
MAX_ROOT_SPREAD = 1e10


def _check_root_spread(chain) -> None:
    """Refuse, as :func:`_analysed` refuses an ill-conditioned ``M`` or ``K``, a damped
    chain whose roots at rest span more than :data:`MAX_ROOT_SPREAD` (viscosities far beyond
    ``sqrt(k m)``: an overdamped hinge's roots are ``-c/m`` and ``-k/c``)."""
    from .errors import ConvergenceError
    from .linear_chain import state_matrix

    A0 = state_matrix(np.linalg.inv(chain.mass_matrix()), chain.damping_matrix(),
                      chain.stiffness_matrix())  # no load matrix needed
    size = np.abs(np.linalg.eigvals(A0))
    spread = float(size.max() / size.min()) if size.min() > 0 else math.inf
    if not spread <= MAX_ROOT_SPREAD:
        c = max(chain.viscosities)
        # the small roots are themselves rounding beyond 1e15: no estimate from them
        below = (f"below about {c * math.sqrt(MAX_ROOT_SPREAD / spread):.3g} N m s/rad"
                 if spread < 1e15 else f"orders of magnitude below {c:.3g} N m s/rad")
        raise ConvergenceError(
            f"the hinges' viscosities, stiffnesses and inertia span too many orders of "
            f"magnitude for double precision: the unloaded chain's roots go from |s| = "
            f"{size.min():.3g} to {size.max():.3g} 1/s, a ratio of {spread:.3g} > "
            f"{MAX_ROOT_SPREAD:g}, beyond which the small roots' growth rates are rounding; "
            "bring the parameters closer to each other's scale (for an overdamped chain, "
            f"whose ratio grows as c^2: viscosities {below})")


def _lmat(column, cls) -> np.ndarray:
    """The two-link load matrix from the lengths alone (a column or a two-link view)."""
    return np.array(cls.matrix_entries(column.l1, column.l2), dtype=float)


# -- matrices ------------------------------------------------------------------------------------
def mass_matrix(column) -> np.ndarray:
    """Mass matrix ``M`` of Eq. (12) at the straight configuration [kg m^2].

    Parameters
    ----------
    column : Column
        The column's parameters.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[M11, M12], [M12, M22]]`` with the coefficients of Eq. (10), point masses
        included (see :meth:`Column.mass_coefficients`).
    """
    column, chain = _dispatch(column)
    if chain is not None:
        return chain.mass_matrix()
    m11, m12, m22 = column.mass_coefficients()
    return np.array([[m11, m12], [m12, m22]])


def hinge_entries(x1, x2):
    """Entries ``((x1 + x2, -x2), (-x2, x2))`` of the hinges' matrices ``C`` and ``K`` Eq. (12).

    Scalars or broadcastable arrays: ``(c1, c2)`` [N m s/rad] give ``C``, ``(k1, k2)``
    [N m/rad] give ``K``.
    """
    from .chain import hinge_matrix

    (a, b), (c, d) = hinge_matrix((x1, x2))
    return ((a, b), (c, d))


def damping_matrix(column) -> np.ndarray:
    """Viscosity matrix ``C`` of Eq. (12) [N m s/rad].

    Parameters
    ----------
    column : Column
        The column's parameters.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[c1 + c2, -c2], [-c2, c2]]`` [N m s/rad].
    """
    column, chain = _dispatch(column)
    if chain is not None:
        return chain.damping_matrix()
    return np.array(hinge_entries(column.c1, column.c2), dtype=float)


def stiffness_matrix(column) -> np.ndarray:
    """Stiffness matrix ``K`` of Eq. (12) [N m/rad].

    Parameters
    ----------
    column : Column
        The column's parameters.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[k1 + k2, -k2], [-k2, k2]]`` [N m/rad].
    """
    column, chain = _dispatch(column)
    if chain is not None:
        return chain.stiffness_matrix()
    return np.array(hinge_entries(column.k1, column.k2), dtype=float)


def load_matrix(column, load) -> np.ndarray:
    """Load matrix ``L`` of Eq. (12) [m], such that the linearised stiffness is ``K + P L``.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load, by name, class or instance.

    Returns
    -------
    ndarray, shape (2, 2)
        ``L`` as printed under Eq. (12), for general ``l1``, ``l2``.
    """
    column, chain = _dispatch(column)
    if chain is not None:
        return chain.load_matrix(load)
    return _lmat(column, load_class(load))


def state_matrix(column, load, P: float) -> np.ndarray:
    """First-order system matrix ``A`` with ``x' = A x``, ``x = (a1, a2, a1', a2')`` [1/s, 1/s^2].

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load.
    P : float
        Load [N], compressive for ``P > 0``.

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[0, I], [-M^-1 (K + P L), -M^-1 C]]``.
    """
    P = _loads(P)
    if P.ndim:
        raise ParameterError("load P must be one number for state_matrix [N]")
    column, chain = _dispatch(column)
    if chain is not None:
        from .linear_chain import _state_pieces

        A0, A1 = _state_pieces(chain, load_class(load))
        return A0 + float(P) * A1
    return _state_matrices(column, load_class(load), P[None])[0]


def _state_matrices(column, cls, P: np.ndarray) -> np.ndarray:
    """State matrices at loads ``P`` (1-D), shape (n, 4, 4)."""
    Minv = np.linalg.inv(mass_matrix(column))
    E = stiffness_matrix(column)[None] + P[:, None, None] * _lmat(column, cls)[None]
    A = np.zeros((P.size, 4, 4))
    A[:, :2, 2:] = np.eye(2)
    A[:, 2:, :2] = -Minv @ E
    A[:, 2:, 2:] = -Minv @ damping_matrix(column)
    return A


# -- characteristic polynomial -------------------------------------------------------------------
def _det2_poly(A, B, E):
    """Coefficients of det(A s^2 + B s + E) for 2x2 A, B, E with entries of any ring type."""
    p0 = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    p1 = A[0][0] * B[1][1] + B[0][0] * A[1][1] - A[0][1] * B[1][0] - B[0][1] * A[1][0]
    p2 = (
        A[0][0] * E[1][1]
        + B[0][0] * B[1][1]
        + E[0][0] * A[1][1]
        - A[0][1] * E[1][0]
        - B[0][1] * B[1][0]
        - E[0][1] * A[1][0]
    )
    p3 = B[0][0] * E[1][1] + E[0][0] * B[1][1] - B[0][1] * E[1][0] - E[0][1] * B[1][0]
    p4 = E[0][0] * E[1][1] - E[0][1] * E[1][0]
    return [p0, p1, p2, p3, p4]


def _poly_coefficients(column, cls) -> list[_Poly]:
    """p0 .. p4 of det(M s^2 + C s + K + P L) as polynomials in P (plain floats)."""
    m11, m12, m22 = column.mass_coefficients()
    L = cls.matrix_entries(column.l1, column.l2)
    K = hinge_entries(column.k1, column.k2)
    E = [[_Poly([K[i][j], L[i][j]]) for j in range(2)] for i in range(2)]
    Mm = ((m11, m12), (m12, m22))
    Cm = hinge_entries(column.c1, column.c2)
    return [_Poly([x]) if not isinstance(x, _Poly) else x for x in _det2_poly(Mm, Cm, E)]


def _coefficients_at(column, cls, P) -> np.ndarray:
    """(p0 .. p4) at load(s) P, shape P.shape + (5,)."""
    P = np.asarray(P, dtype=float)
    return np.stack(
        [
            np.broadcast_to(np.asarray(q(P), float), P.shape)
            for q in _poly_coefficients(column, cls)
        ],
        axis=-1,
    )


@dataclass(frozen=True)
class CharacteristicPolynomial:
    """``det(M s^2 + C s + K + P L) = sum_j p_j(P) s^(2N-j)``, coefficients polynomial in ``P``.

    For the two-link column ``N = 2`` (``p0 .. p4``); for a chain, ``p0 .. p2N``.

    Attributes
    ----------
    load : str
        The load's name.
    p : tuple of numpy.polynomial.Polynomial
        ``p0 .. p4`` as polynomials in ``P`` [N]. Units: p0 [kg^2 m^4], p1 [kg m^2 N m s],
        p2 [(N m)^2 s^2], p3 [(N m)^2 s], p4 [(N m)^2].
    """

    load: str
    p: tuple[Polynomial, ...]

    def coefficients(self, P) -> np.ndarray:
        """``(p0, .., p2N)`` evaluated at load(s) ``P`` [N]; shape ``P.shape + (2N + 1,)``."""
        P = _loads(P)
        return np.stack([np.broadcast_to(pj(P), P.shape) for pj in self.p], axis=-1)

    def roots(self, P: float) -> np.ndarray:
        """The 2N roots ``s`` [1/s] at load ``P`` [N] (four for the column), one load: for
        many, :func:`reut.stability_map` or :meth:`coefficients`."""
        if np.ndim(P) != 0:
            raise ParameterError(f"load P = {_brief(P)} is not one load; allowed: a finite "
                                 "number [N] (the roots at many loads: reut.stability_map)")
        return np.roots(self.coefficients(P))

    def to_dict(self) -> dict[str, Any]:
        """Coefficients of each ``p_j`` in ascending powers of ``P``."""
        return {
            "load": self.load,
            **{f"p{j}": list(map(float, pj.coef)) for j, pj in enumerate(self.p)},
        }


def characteristic_polynomial(column, load) -> CharacteristicPolynomial:
    """The characteristic polynomial of the linearised column under ``load``.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load.

    Returns
    -------
    CharacteristicPolynomial
        Coefficients ``p0 .. p4`` as exact polynomials in ``P``; for a chain of N != 2 links
        ``p0 .. p2N`` (of ``s^2N .. s^0``), of degree <= N in ``P``, by interpolation
        (:func:`reut.linear_chain.chain_characteristic_polynomial`, accurate to about 1e-12
        of each power's largest coefficient).

    Raises
    ------
    ConvergenceError
        Where the expanded polynomial's roots at rest and at ``k1/l1`` are not the chain's
        eigenvalues to 1e-6 (the roots of a polynomial of high degree are ill-conditioned:
        beyond about ten links of a uniform rod); :func:`eig` needs no polynomial.

    Notes
    -----
    For the Reut and Ziegler loads the polynomials coincide for any parameters (Sect. 2,
    "identical for the cases of Ziegler and Reut"), because ``M`` and ``C`` are symmetric and
    the two load matrices are transposes of each other up to terms that cancel in the
    determinant.
    """
    cls = load_class(load)
    column, chain = _analysed(column)
    if chain is not None:
        from .linear_chain import chain_characteristic_polynomial

        return chain_characteristic_polynomial(chain, cls)
    p = tuple(
        Polynomial(np.trim_zeros(q.coef, "b") if any(q.c) else [0.0])
        for q in _poly_coefficients(column, cls)
    )
    return CharacteristicPolynomial(cls.name, p)


# -- eigen-analysis ------------------------------------------------------------------------------
def classify(values, coefficients) -> np.ndarray:
    """Regime codes (indices into :data:`REGIMES`) of eigenvalue sets.

    Parameters
    ----------
    values : array_like, shape (..., 4)
        Roots ``s`` [1/s] of the characteristic polynomial at each point.
    coefficients : array_like, shape (..., 5)
        Its coefficients ``p0 .. p4`` at each point.

    Returns
    -------
    ndarray of int
        0 stable, 1 flutter, 2 divergence, 3 flutter-divergence.

    Notes
    -----
    Damped points (``p1`` or ``p3`` nonzero) are decided by the Routh-Hurwitz conditions
    Eq. (26): stable when all four Hurwitz quantities exceed 1e-11 of the size of the terms they
    are formed from. Otherwise a root is unstable when ``Re s > 1e-9 max |s|`` -- a root on
    the imaginary axis, as when one hinge is undamped and a mode leaves the other still, has
    ``Re s`` at rounding level and is not -- and when a Hurwitz quantity is clearly negative
    but no root passes that tolerance (just past a weak Hopf crossing), the rightmost roots
    are the unstable ones. Undamped points must come with exact roots (from the
    biquadratic), unstable when ``Re s > 0``. A root is real when ``|Im s| <= 1e-7 max |s|``.
    """
    from ._regime import quartic_regime

    lam = np.asarray(values, dtype=complex)
    p = np.asarray(coefficients, dtype=float)
    shape = lam.shape[:-1]
    flat_l, flat_p = lam.reshape(-1, 4), p.reshape(-1, 5)
    # on Python numbers (tolist): the same values, without numpy's per-scalar cost
    codes = [quartic_regime(r, *c, _TOL_RE, _TOL_IM, _TOL_RH)[0]
             for r, c in zip(flat_l.tolist(), flat_p.tolist(), strict=True)]
    return np.array(codes, dtype=int).reshape(shape)


def _biquadratic_roots(coef: np.ndarray) -> np.ndarray:
    """Exact roots of p0 s^4 + p2 s^2 + p4 (undamped case), shape (..., 4)."""
    p0, p2, p4 = coef[..., 0], coef[..., 2], coef[..., 4]
    disc = (p2 * p2 - 4 * p0 * p4).astype(complex)
    sq = np.sqrt(disc)
    # numerically stable quadratic formula
    q = -0.5 * (p2 + np.where(p2 >= 0, 1, -1) * sq)
    x1 = np.where(q != 0, q / p0, 0.0)
    x2 = np.where(q != 0, p4 / np.where(q != 0, q, 1), 0.0)
    r1, r2 = np.sqrt(x1 + 0j), np.sqrt(x2 + 0j)
    return np.stack([r1, -r1, r2, -r2], axis=-1)


@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class Eigen:
    """Eigen-analysis of the linearised column at one load.

    Attributes
    ----------
    load : str
        The load's name.
    P : float
        Load [N].
    values : ndarray, shape (4,)
        Eigenvalues ``s`` [1/s], sorted by decreasing real part, then decreasing imaginary part.
    vectors : ndarray, shape (4, 4)
        Columns are the eigenvectors in the state ``(a1 [rad], a2 [rad], a1' [rad/s],
        a2' [rad/s])``, normalised to unit norm.
    regime : str
        One of :data:`REGIMES`.
    """

    load: str
    P: float
    values: np.ndarray
    vectors: np.ndarray
    regime: str

    def __post_init__(self) -> None:
        read_only_fields(self)

    @property
    def growth_rates(self) -> np.ndarray:
        """Real parts of the eigenvalues [1/s]."""
        return self.values.real

    @property
    def frequencies(self) -> np.ndarray:
        """Circular frequencies ``|Im s|`` [rad/s]."""
        return np.abs(self.values.imag)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Frequencies ``|Im s| / 2 pi`` [Hz]."""
        return self.frequencies / (2 * np.pi)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields: eigenvalues as ``[re, im]`` pairs [1/s]."""
        return {
            "load": self.load,
            "P": self.P,
            "regime": self.regime,
            "eigenvalues": [[float(v.real), float(v.imag)] for v in self.values],
            "growth_rates": [float(x) for x in self.growth_rates],
            "frequencies": [float(x) for x in self.frequencies],
            "frequencies_hz": [float(x) for x in self.frequencies_hz],
        }


def _loads(P) -> np.ndarray:
    """Load(s) ``P`` [N] as a float array: real, finite, of magnitude <= 1e15 N."""
    if np.isscalar(P) or np.ndim(P) == 0:
        return np.asarray(real("load P", P.item() if hasattr(P, "item") else P, "N", "any",
                               (0.0, MAGNITUDE[1])))  # fmt: skip
    try:
        arr = np.asarray(P)
    except (TypeError, ValueError):
        raise ParameterError(f"load P = {P!r} is not an array of numbers [N]") from None
    if arr.dtype.kind not in "iuf":
        raise ParameterError(f"load P has values of type {arr.dtype}; allowed: real numbers [N]")
    arr = arr.astype(float)
    bad = ~np.isfinite(arr) | (np.abs(arr) > MAGNITUDE[1])
    if np.any(bad):
        raise ParameterError(
            f"load P has value {float(arr[bad].flat[0])!r}; allowed: finite numbers of "
            f"magnitude <= {MAGNITUDE[1]:g} [N]"
        )
    return arr


def eig(column, load: Load) -> Eigen:
    """Eigenvalues, eigenvectors and regime of the linearised column at one load.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : Load
        The load with its magnitude, e.g. ``Reut(5.0)`` [N].

    Returns
    -------
    Eigen
        The eigen-analysis; undamped columns get exact (biquadratic) eigenvalues.

    Raises
    ------
    ParameterError
        If ``load`` is not a load instance.
    """
    if not isinstance(load, Load) or load.code < 0:
        raise ParameterError(
            f"load = {load!r} must be a load with its magnitude, e.g. Reut(5.0) [N]"
        )
    column, chain = _analysed(column)
    if chain is not None:
        from .linear_chain import chain_eig

        return chain_eig(chain, load)
    cls, P = type(load), load.P
    coef = _coefficients_at(column, cls, P)
    E = stiffness_matrix(column) + P * _lmat(column, cls)
    M = mass_matrix(column)
    Cm = damping_matrix(column)
    if column.damped:
        # the certified roots of the quartic (reut._quartic: each to 1e-10 of its own size,
        # the small ones too, which the 4x4 state matrix loses when the roots' sizes differ
        # by many orders); where they cannot be proven (a near-multiple root), the state
        # matrix's eigenvalues
        from ._quartic import certified_roots

        roots, ok = certified_roots(np.ascontiguousarray(np.atleast_2d(coef), dtype=float))
        values = (roots[0] if ok[0] else
                  np.linalg.eigvals(_state_matrices(column, cls, np.array([P]))[0]))
    else:
        values = _biquadratic_roots(coef)
    vectors = np.empty((4, 4), complex)
    for i, s in enumerate(values):  # the null vector of M s^2 + C s + E, and s times it
        D = M * s * s + Cm * s + E
        a = np.array([D[0, 1], -D[0, 0]])
        b = np.array([D[1, 1], -D[1, 0]])
        v = a if np.max(np.abs(a)) >= np.max(np.abs(b)) else b
        v = v / max(np.max(np.abs(v)), 1e-300)  # scaled first: no overflow in the norm
        x = np.concatenate([v, s * v]) if abs(s) <= 1.0 else np.concatenate([v / s, v])
        vectors[:, i] = x / max(np.linalg.norm(x), 1e-300)
    order = np.lexsort((-values.imag, -values.real))
    values, vectors = values[order], vectors[:, order]
    if cls.conservative:
        regime = REGIMES[int(static_regimes(E[0, 0], E[0, 1], E[1, 1]))]
    else:
        code = classify(values, coef)
        if column.damped:
            code = _certified(column, cls, np.array([P]), values[None], np.atleast_1d(code))[0]
        regime = REGIMES[int(code)]
    return Eigen(cls.name, P, values, vectors, regime)


def static_regimes(E11, E12, E22) -> np.ndarray:
    """Regime codes of a conservative load from the symmetric stiffness ``E = K + P L``.

    With ``M`` positive definite, ``C`` symmetric and positive semi-definite and ``E`` symmetric,
    a root ``s`` with ``Re s > 0`` of ``det(M s^2 + C s + E) = 0`` gives, for its vector ``x``,
    ``m s^2 + c s + e = 0`` with ``m > 0``, ``c >= 0`` and ``e = x* E x`` real, so it is real and
    needs ``e < 0`` (Kelvin-Tait-Chetaev): the column is stable exactly when ``E`` is positive
    semi-definite, and otherwise diverges; it never flutters. Exact, with no tolerance.

    Parameters
    ----------
    E11, E12, E22 : float or ndarray
        Entries of ``E`` [N m/rad].

    Returns
    -------
    ndarray of int
        0 (stable) or 2 (divergence).
    """
    E11, E12, E22 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (E11, E12, E22)))
    psd = (E11 >= 0) & (E22 >= 0) & (E11 * E22 - E12 * E12 >= 0)
    return np.where(psd, 0, 2)


def _regimes_at(column, load, P: np.ndarray) -> np.ndarray:
    """Regime codes at several loads (vectorised eigenvalues)."""
    P = np.asarray(P, dtype=float)
    cls = load_class(load)
    if cls.conservative:
        E = stiffness_matrix(column)[None] + P.reshape(-1)[:, None, None] * _lmat(column, cls)
        return static_regimes(E[:, 0, 0], E[:, 0, 1], E[:, 1, 1]).reshape(P.shape)
    coef = _coefficients_at(column, cls, P)
    if not column.damped:
        return classify(_biquadratic_roots(coef), coef)
    lam = np.linalg.eigvals(_state_matrices(column, load_class(load), P))
    return _certified(column, cls, P, lam, classify(lam, coef))


#: Points whose roots' magnitudes span more than this are classified by the certified batched
#: path of :mod:`reut.stability` (the 4x4 state matrix loses the small roots there, and the
#: Hurwitz quantities their sign).
_SPREAD = 1e5


def _certified(column, cls, P, lam, codes):
    """``codes``, with the points of widely spread roots reclassified by
    :func:`reut.stability.stability_map` (certified roots, rounding-proof verdicts), so that
    :func:`eig`, :func:`critical_loads` and the maps agree at every point."""
    size = np.abs(lam)
    big, small = size.max(axis=-1), size.min(axis=-1)
    wide = np.asarray(big > _SPREAD * np.maximum(small, 1e-300 * np.maximum(big, 1e-300)))
    if not np.any(wide):
        return codes
    from .stability import stability_map

    if isinstance(column, _TwoLink):  # the maps take the chain itself (with its blade)
        if column.source is None or not column.source.blade_length > 0:
            return codes
        column = column.source

    codes = np.array(codes, copy=True).reshape(np.shape(P))
    Pw = np.asarray(P, dtype=float)[wide.reshape(np.shape(P))]
    codes[wide.reshape(np.shape(P))] = np.asarray(stability_map(column, cls, P=Pw).regime)
    return codes


# -- Routh-Hurwitz -------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class RouthHurwitz:
    """Routh-Hurwitz test of the characteristic polynomial, conditions Eq. (26).

    Attributes
    ----------
    P : float or ndarray
        Load(s) [N].
    p : ndarray, shape (..., 5)
        Coefficients ``p0 .. p4``.
    h1, h2, h3, h4 : float or ndarray
        ``p1``, ``p1 p2 - p0 p3``, ``(p1 p2 - p0 p3) p3 - p1^2 p4`` and ``p4``.
    stable : bool or ndarray
        All four strictly positive (asymptotic stability). An undamped column is never
        asymptotically stable (``p1 = p3 = 0``); use :func:`eig` for its marginal stability.
    """

    P: Any
    p: np.ndarray
    h1: Any
    h2: Any
    h3: Any
    h4: Any
    stable: Any

    def __post_init__(self) -> None:
        read_only_fields(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "P": np.asarray(self.P).tolist(),
            "p": np.asarray(self.p).tolist(),
            "conditions": {
                "p1": np.asarray(self.h1).tolist(),
                "p1 p2 - p0 p3": np.asarray(self.h2).tolist(),
                "(p1 p2 - p0 p3) p3 - p1^2 p4": np.asarray(self.h3).tolist(),
                "p4": np.asarray(self.h4).tolist(),
            },
            "stable": np.asarray(self.stable).tolist(),
        }


def routh_hurwitz(column, load, P) -> RouthHurwitz:
    """Evaluate the Routh-Hurwitz conditions Eq. (26) at load(s) ``P``.

    Parameters
    ----------
    column : Column or Chain
        The structure.
    load : str, Load subclass or Load
        The load.
    P : float or array_like
        Load(s) [N].

    Returns
    -------
    RouthHurwitz or HurwitzTest
        Coefficients and the four Hurwitz quantities (a column or a two-link chain); for a
        chain of N != 2 links a :class:`reut.linear_chain.HurwitzTest` with the ``2N``
        Hurwitz determinants.

    Raises
    ------
    ConvergenceError
        For a chain whose determinants' verdict the eigenvalues clearly contradict (their
        digits lost: from about 14 links of a uniform rod).
    """
    column, chain = _analysed(column)
    if chain is not None:
        from .linear_chain import chain_routh_hurwitz

        return chain_routh_hurwitz(chain, load, _loads(P))
    p = _coefficients_at(column, load_class(load), _loads(P))
    p0, p1, p2, p3, p4 = (p[..., j] for j in range(5))
    h2 = p1 * p2 - p0 * p3
    h3 = h2 * p3 - p1 * p1 * p4
    stable = (p1 > 0) & (h2 > 0) & (h3 > 0) & (p4 > 0)
    return RouthHurwitz(P, p, p1, h2, h3, p4, stable)


# -- critical loads ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Transition:
    """A change of regime at load ``P`` [N], from ``from_`` (below) to ``to`` (above).

    ``mechanism`` says how the roots move there: ``"static"`` (a real root through
    ``s = 0``, ``det(K + P L) = 0``), ``"hopf"`` (a pair through ``s = +-i w``, Eq. (26)) or
    ``"collision"`` (two roots meet on the real axis, or a pair of imaginary roots meets in the
    undamped case).
    """

    P: float
    from_: str
    to: str
    mechanism: str = ""

    def to_dict(self) -> dict[str, Any]:
        """``{"P": newtons, "from": regime, "to": regime, "mechanism": ...}``."""
        return {"P": self.P, "from": self.from_, "to": self.to, "mechanism": self.mechanism}


@dataclass(frozen=True)
class CriticalLoads:
    """Every change of regime and every quasi-static bifurcation within a load range.

    Attributes
    ----------
    load : str
        The load's name.
    P_range : tuple of float
        The searched range ``(Pmin, Pmax)`` [N].
    transitions : tuple of Transition
        Ascending in ``P`` [N].
    quasistatic : tuple of float
        Loads where ``det(K + P L) = 0`` [N], ascending (none for Ziegler and Reut).
    regime_at_zero : str or None
        Regime of the unloaded column (``P = 0``); None when 0 is outside the range.
    regime_at_start : str
        Regime just above ``Pmin`` (below the first transition).
    load_unit : float or None
        ``k/l`` [N] when ``l1 == l2`` and ``k1 == k2``, else None.
    """

    load: str
    P_range: tuple[float, float]
    transitions: tuple[Transition, ...]
    quasistatic: tuple[float, ...]
    regime_at_zero: str | None
    regime_at_start: str
    load_unit: float | None = field(default=None)

    def first(self, to: str, compressive: bool = True) -> float | None:
        """The smallest |P| [N] on the chosen side where the regime becomes ``to``; None if none.

        Raises
        ------
        ParameterError
            If ``to`` is not a regime (:data:`REGIMES`) or ``compressive`` not a bool (a
            misspelt name would read as "none").
        """
        if to not in REGIMES:
            raise ParameterError(f"to = {to!r} is not a regime; allowed: "
                                 f"{', '.join(map(repr, REGIMES))}")
        if not isinstance(compressive, bool | np.bool_):
            raise ParameterError(f"compressive = {compressive!r} is not a bool; allowed: True "
                                 "(P > 0) or False (tension)")
        side = [t for t in self.transitions if (t.P > 0) == compressive and t.to == to]
        if not side:
            return None
        return min(side, key=lambda t: abs(t.P)).P

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``transitions`` as ``{"P", "from", "to"}`` and ``quasistatic`` [N]."""
        return {
            "P_range": list(self.P_range),
            "transitions": [t.to_dict() for t in self.transitions],
            "quasistatic": list(self.quasistatic),
            "regime_at_zero": self.regime_at_zero,
            "regime_at_start": self.regime_at_start,
        }


def default_range(column) -> tuple[float, float]:
    """The default load range [N], within +-1e15 N.

    ``(-25 k1/l1, +25 k1/l1)`` for the column and two-link chains; ``+-50 min_i k_i / sum_i l_i``
    for a chain of N != 2 links (the same range for a symmetric two-link column; for long
    chains it follows the critical loads, which fall as the chain grows).
    """
    from .system import structure_given

    structure_given(column, "column")
    if getattr(column, "links", 2) != 2:
        u = min(50.0 * min(column.stiffnesses) / column.total_length, MAGNITUDE[1])
        return (-u, u)
    u = min(25.0 * column.load_unit, MAGNITUDE[1])
    return (-u, u)


def _check_range(P_range) -> tuple[float, float]:
    try:
        if not isinstance(P_range, tuple | list | np.ndarray):  # a set has no order
            raise TypeError
        lo, hi = P_range
    except (TypeError, ValueError):
        raise ParameterError(
            f"load range = {P_range!r} is not a pair of numbers; allowed: (Pmin, Pmax) [N]"
        ) from None
    lo = real("load range Pmin", lo, "N", "any", (0.0, MAGNITUDE[1]))
    hi = real("load range Pmax", hi, "N", "any", (0.0, MAGNITUDE[1]))
    if not lo < hi:
        raise ParameterError(
            f"load range = ({lo!r}, {hi!r}) is invalid; allowed: finite Pmin < Pmax [N]"
        )
    return lo, hi


def _quartic_discriminant(a, b, c, d, e):
    """Discriminant of a x^4 + b x^3 + c x^2 + d x + e, as (4 I^3 - J^2) / 27."""
    i_ = 12 * a * e - 3 * b * d + c * c
    j_ = 72 * a * c * e + 9 * b * c * d - 27 * a * d * d - 27 * e * b * b - 2 * c * c * c
    return (4 * i_ * i_ * i_ - j_ * j_) * (1 / 27)


def _scaled_coefficients(column, load):
    """Dimensionless a_j(q), q = P / (k1/l1), s = sigma w0, w0 = (k1 k2 / det M)^(1/4)."""
    p = _poly_coefficients(column, load_class(load))
    P0 = column.k1 / column.l1
    p0 = p[0].c[0]
    w0 = (column.k1 * column.k2 / p0) ** 0.25
    a = []
    for j, pj in enumerate(p):
        f = 1.0 / (p0 * w0**j)
        a.append(_Poly([x * P0**i * f for i, x in enumerate(pj.c)]))
    return a, P0


def _real_roots(poly) -> np.ndarray:
    r = poly.roots()
    keep = np.abs(r.imag) <= 1e-6 * np.maximum(1.0, np.abs(r.real))
    return np.sort(r.real[keep])


def _refine(poly, q: float) -> float:
    """Polish a root of ``poly`` near ``q`` by Brent's method (or of its derivative)."""
    from scipy.optimize import brentq

    h = 1e-6 * max(1.0, abs(q))
    for f in (poly, poly.deriv()):
        lo, hi = q - h, q + h
        flo, fhi = f(lo), f(hi)
        if flo == 0:
            return lo
        if fhi == 0:
            return hi
        if np.sign(flo) != np.sign(fhi):
            return brentq(f, lo, hi, xtol=1e-14 * max(1.0, abs(q)), rtol=1e-15, maxiter=200)
    return q


def quasistatic_loads(column, load, P_range=None) -> tuple[float, ...]:
    """Quasi-static bifurcation loads, the real roots of ``det(K + P L) = 0`` [N].

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load.
    P_range : tuple of float, optional
        ``(Pmin, Pmax)`` [N]; default :func:`default_range`.

    Returns
    -------
    tuple of float
        Ascending; empty for the Ziegler and Reut loads, whose ``det(K + P L) = k1 k2``.
    """
    _dispatch(column)  # a structure, before its default range is read
    lo, hi = _check_range(P_range if P_range is not None else default_range(column))
    column, chain = _analysed(column)
    if chain is not None:
        from .linear_chain import chain_quasistatic_loads

        return chain_quasistatic_loads(chain, load, lo, hi)
    a, P0 = _scaled_coefficients(column, load)
    return _quasistatic(a[4], P0, lo / P0, hi / P0)


def _quasistatic(p4, P0: float, qlo: float, qhi: float) -> tuple[float, ...]:
    """Real roots of the scaled det(K + P L) in [qlo, qhi], refined, in newtons."""
    return tuple(float(P0 * _refine(p4, q)) for q in _real_roots(p4) if qlo <= q <= qhi)


def critical_loads(column, load, P_range=None) -> CriticalLoads:
    """Every change of regime of the linearised column within a load range.

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load: its kind only (an instance's own ``P`` is not used: the transitions are
        found over ``P_range``).
    P_range : tuple of float, optional
        ``(Pmin, Pmax)`` [N], compressive and tensile; default :func:`default_range`,
        ``(-25 k1/l1, 25 k1/l1)``. It scales with the first hinge: a column whose first
        hinge is far softer than its second may change regime only beyond it (no
        transitions in the default range, some in a wider one).

    Returns
    -------
    CriticalLoads
        Transitions ascending in ``P`` with the regimes on each side, refined to 1e-14
        relative, and the quasi-static bifurcation loads.

    Raises
    ------
    ParameterError
        If the range is not a pair of finite numbers ``Pmin < Pmax``.

    Examples
    --------
    >>> from reut import Column
    >>> cl = critical_loads(Column.preset("bigoni2020"), "reut")
    >>> [round(t.P, 2) for t in cl.transitions]
    [5.55, 20.44]
    """
    cls = load_class(load)
    _dispatch(column)  # a structure, before its default range is read
    lo, hi = _check_range(P_range if P_range is not None else default_range(column))
    column, chain = _analysed(column)
    if chain is not None:
        from .linear_chain import chain_critical_loads

        return chain_critical_loads(chain, cls, (lo, hi))
    a, P0 = _scaled_coefficients(column, cls)
    damped = column.damped
    if damped:
        hopf = a[1] * a[2] * a[3] - a[0] * a[3] * a[3] - a[1] * a[1] * a[4]
        polys = {"static": a[4], "hopf": hopf, "collision": _quartic_discriminant(*a)}
    else:
        polys = {"static": a[4], "collision": a[2] * a[2] - 4 * a[0] * a[4]}
    _check_representable(column, [*a, *polys.values()])
    qlo, qhi = lo / P0, hi / P0
    funcs = _indicators(a, damped)
    cands = sorted(
        q
        for name, poly in polys.items()
        for q in _polished_roots(poly, funcs[name], qlo, qhi)
        if qlo < q < qhi
    )
    merged: list[float] = []
    for q in cands:  # merge candidates closer than 1e-9 relative
        if not merged or abs(q - merged[-1]) > 1e-9 * max(1.0, abs(q)):
            merged.append(q)
    edges = np.array([qlo] + merged + [qhi])
    probes = 0.5 * (edges[:-1] + edges[1:])
    zero_in = qlo <= 0 <= qhi
    # a check of every interval between candidate loads: a regime change whose polynomial
    # root was lost to rounding (coefficients spanning many orders of magnitude) shows up as
    # a sample disagreeing with its interval's probe. The probes, the load 0 and these samples
    # are classified in one call (each point on its own: the codes are those of separate
    # calls; one call spares the second's fixed cost, a sixth of the whole)
    frac = (np.arange(1, _SCAN + 1) - 0.5) / _SCAN
    scan = (edges[:-1, None] + frac[None, :] * np.diff(edges)[:, None]).ravel()
    np_ = len(probes)
    codes = _regimes_at(column, cls, np.concatenate(
        [probes, [0.0] if zero_in else [], scan]) * P0)
    regimes = codes[:np_]
    at_zero = REGIMES[codes[np_]] if zero_in else None
    scan_codes = codes[np_ + int(zero_in):].reshape(np_, _SCAN)
    if np.all(scan_codes == regimes[:, None]):
        qs, rs, hints = probes, regimes, merged
    else:  # locate between every pair of neighbouring samples that disagree
        qs = np.concatenate([probes, scan])
        order = np.argsort(qs, kind="stable")
        qs, rs = qs[order], np.concatenate([regimes, scan_codes.ravel()])[order]
        cand = np.array(merged)
        hints = [next((c for c in cand if qs[i] < c < qs[i + 1]), 0.5 * (qs[i] + qs[i + 1]))
                 for i in range(len(qs) - 1)]
    transitions = []
    for i in range(len(qs) - 1):
        if rs[i] != rs[i + 1]:
            transitions += _changes_between(column, cls, P0, funcs, qs[i], qs[i + 1],
                                            int(rs[i]), int(rs[i + 1]), hints[i])
    quasi = _quasistatic(a[4], P0, qlo, qhi)
    unit = column.load_unit if column.symmetric else None
    return CriticalLoads(
        cls.name, (lo, hi), tuple(transitions), quasi, at_zero, REGIMES[regimes[0]], unit
    )


#: Samples per interval between candidate loads in :func:`critical_loads`' check.
_SCAN = 16


def _check_representable(column, polys) -> None:
    """The exact method's polynomials must be finite in double precision.

    Each parameter is within 1e-15..1e15, but their products (``det M`` grows like
    ``rho^2 l^6``, the indicators like its square) can leave the range of doubles when several
    are extreme at once; then no number the method returns could be trusted.
    """
    from .errors import ConvergenceError

    for p in polys:
        if not all(math.isfinite(x) for x in p.c):
            raise ConvergenceError(
                f"the characteristic polynomial of {column.preset_name or 'the column'} "
                "overflows double precision (its parameters together span more orders of "
                "magnitude than doubles hold, e.g. a very heavy long bar with a very soft "
                "hinge); no critical load can be computed: bring the parameters closer to "
                "each other's scale")


def _polished_roots(poly, f, qlo: float, qhi: float) -> list[float]:
    """Real roots of the expanded polynomial ``poly``, polished on the direct indicator ``f``.

    The expanded polynomial's roots can be off by far more than rounding when two roots are
    close (they may even come out as a complex pair); each near-real root is therefore only a
    hint, around which ``f`` is searched for sign changes in widening windows and refined by
    Brent's method.
    """
    from scipy.optimize import brentq

    out = []
    for z in poly.roots():
        x, y = z.real, abs(z.imag)
        scale = max(1.0, abs(x))
        if y > 1e-2 * scale or x + 3 * y + 1e-2 * scale < qlo or x - 3 * y - 1e-2 * scale > qhi:
            continue
        found = False
        for rel, n in ((1e-7, 2), (1e-5, 9), (1e-3, 17), (1e-2, 33)):
            w = 3 * y + rel * scale
            xs = np.linspace(x - w, x + w, n)
            fs = [f(v) for v in xs]
            for k in range(n - 1):
                if fs[k] == 0:
                    out.append(float(xs[k]))
                    found = True
                elif fs[k] * fs[k + 1] < 0:
                    out.append(brentq(f, xs[k], xs[k + 1], xtol=1e-14 * scale, rtol=1e-15))
                    found = True
            if found:
                break
        if not found and y <= 1e-9 * scale:
            out.append(float(x))  # a root of even multiplicity: keep it as a probe boundary
    return out


def _indicators(a, damped):
    """Indicator functions of q = P/P0, evaluated from the values of the a_j(q).

    Evaluating the low-degree a_j first and combining their values avoids the cancellation of
    the expanded indicator polynomials near close roots.
    """

    def static(q):
        return a[4](q)

    def hopf(q):
        c0, c1, c2, c3, c4 = (aj(q) for aj in a)
        return c1 * c2 * c3 - c0 * c3 * c3 - c1 * c1 * c4

    def collision(q):
        c = [aj(q) for aj in a]
        if damped:
            return _quartic_discriminant(*c)
        return c[2] * c[2] - 4 * c[0] * c[4]

    out = {"static": static, "collision": collision}
    if damped:
        out["hopf"] = hopf
    return out


def _consistent(mechanism: str, ra: int, rb: int) -> bool:
    """Whether a change of regime code ``ra`` -> ``rb`` can happen by ``mechanism``: a Hopf
    crossing (a complex pair through the imaginary axis) turns flutter on or off alone, a
    static one (a real root through 0) divergence alone; a collision may do either."""
    if mechanism == "hopf":
        return (ra ^ rb) == 1
    if mechanism == "static":
        return (ra ^ rb) == 2
    return True


def _changes_between(column, cls, P0, funcs, qa, qb, ra, rb, hint) -> list:
    """The transitions between the neighbouring samples ``qa`` (regime code ``ra``) and ``qb``
    (``rb``) of :func:`critical_loads`, as :class:`Transition` s.

    One, where the change located (:func:`_locate`) is consistent with its mechanism
    (:func:`_consistent`); else windows of other regimes, narrower than the samples, lie
    between them: the changes are then followed upwards from ``qa``, each one's bracket
    found by steps that double from 1e-9 relative (:func:`_next_change`) and located in it.
    A heavily damped column (c1 = c2 = 30 N m s/rad, massless blade) flutters from its Hopf
    load 16 174 955.5 N to a collision at 16 220 374.8 N, a window of 0.28 %: the collision's
    root was lost to rounding and the samples, 240 kN apart, stepped over it, so that the
    range (0, 2e7) N gave "stable -> divergence (hopf)" at the Hopf load, and no flutter
    (hostile review)."""
    q, mech = _locate(column, cls, P0, funcs, qa, qb, ra, rb, hint)
    if _consistent(mech, ra, rb):
        return [Transition(float(q * P0), REGIMES[ra], REGIMES[rb], mech)]
    out = []
    lo, r_lo = qa, ra
    for _ in range(8):  # at most eight changes between two samples
        found = _next_change(column, cls, P0, lo, qb, r_lo)
        if found is None:
            break
        a, b, r_b = found
        q, mech = _locate(column, cls, P0, funcs, a, b, r_lo, r_b, 0.5 * (a + b))
        out.append(Transition(float(q * P0), REGIMES[r_lo], REGIMES[r_b], mech))
        lo, r_lo = b, r_b
    if not out or out[-1].to != REGIMES[rb]:  # pragma: no cover - the march lost its way
        q, mech = _locate(column, cls, P0, funcs, lo, qb, r_lo, rb, 0.5 * (lo + qb))
        out.append(Transition(float(q * P0), REGIMES[r_lo], REGIMES[rb], mech))
    return out


def _next_change(column, cls, P0, lo: float, qb: float, r_lo: int):
    """The first change of regime above ``lo`` (regime code ``r_lo``) up to ``qb``, bracketed:
    ``(a, b, code at b)`` with the regime ``r_lo`` at ``a``; steps from ``lo`` that double from
    1e-9 relative, then a bisection on the regime to 1e-6 of the bracket's start. None when
    the regime at ``qb`` and at every step is ``r_lo``."""
    width = 1e-9 * max(1.0, abs(lo))
    a = lo
    while True:
        b = min(lo + width, qb)
        r_b = int(_regimes_at(column, cls, np.array([b * P0]))[0])
        if r_b != r_lo:
            break
        if b >= qb:
            return None
        a = b
        width *= 2.0
    while b - a > 1e-6 * max(1.0, abs(a)):
        mid = 0.5 * (a + b)
        r_mid = int(_regimes_at(column, cls, np.array([mid * P0]))[0])
        if r_mid == r_lo:
            a = mid
        else:
            b, r_b = mid, r_mid
    return a, b, r_b


def _locate(column, cls, P0, funcs, qa, qb, ra, rb, hint):
    """The load in (qa, qb) where the regime changes from ra to rb; (q, mechanism).

    Brent's method on the indicator whose sign changes across the bracket (tolerance 1e-14
    relative); if none or several do, bisection on the regime itself (to 1e-13 relative).
    """
    from scipy.optimize import brentq

    stable_side = ra == 0 or rb == 0
    names = ["static", "hopf"] if stable_side else ["static", "collision"]
    if not column.damped:
        names = ["static", "collision"]
    changing = []
    for name in names:
        f = funcs.get(name)
        if f is not None and np.sign(f(qa)) != np.sign(f(qb)):
            changing.append((name, f))
    if len(changing) == 1:
        name, f = changing[0]
        # narrow the bracket around the polynomial's root when it is consistent
        lo, hi = qa, qb
        h = 1e-6 * max(1.0, abs(hint))
        if qa < hint - h and hint + h < qb and np.sign(f(hint - h)) != np.sign(f(hint + h)):
            lo, hi = hint - h, hint + h
        tol = 1e-14 * max(1.0, abs(hint))
        return brentq(f, lo, hi, xtol=tol, rtol=1e-15, maxiter=200), name
    # fallback: bisection on the regime
    lo, hi = qa, qb
    while hi - lo > 1e-13 * max(1.0, abs(lo), abs(hi)):
        mid = 0.5 * (lo + hi)
        if _regimes_at(column, cls, np.array([mid * P0]))[0] == ra:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), "collision" if not stable_side else "hopf"

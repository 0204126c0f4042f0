"""Batched linear stability: eigenvalues and regimes at many (load, parameter) points at once.

For a stability chart (e.g. the (c, P) plane of the Reut column) every point goes through one
compiled pass (:func:`reut._quartic.map_points`), about 100 times faster than calling
``numpy.linalg.eigvals`` point by point (``benchmarks/bench_linear.py``):

* the coefficients of the characteristic polynomial (see :mod:`reut.linear`) are formed by the
  operations of :func:`reut.linear.eig` -- polynomials in ``P``, then evaluated -- bit for
  bit, together with a bound on their rounding (a constant times the sum of the magnitudes of
  their terms);
* the roots are found and *proven* to 1e-10 relative each, whatever the spread of their
  magnitudes (the notes of :mod:`reut._quartic`); the regime rule and tolerances are those of
  :func:`reut.linear.classify`;
* the point is checked for whether the rounding of the coefficients could change the rule's
  verdict (:func:`reut._quartic._fragile`).

Points that do not pass are not labelled from untrusted values: a near-multiple root (no
proof possible) is recomputed as :func:`reut.eig` does; coefficients whose rounding matters
(terms that cancel, parameters of very different magnitudes) are formed again in double-double
arithmetic with a running error bound, and what that leaves open in exact rational arithmetic
(correctly rounded: what is then still open lies on a regime boundary); a point whose values
are not finite is refused with a :class:`~reut.ConvergenceError` that names it. The inputs
are validated with the rule of :class:`~reut.Column` (finite, in range, nonzero magnitudes
1e-15 to 1e15; loads up to 1e15 N).

Where :func:`reut.eig` and a map differ, the map is the more accurate: ``eig`` takes its
damped eigenvalues from the 4x4 state matrix, accurate only to ``eps max|s|``, and loses small
roots where magnitudes are far apart (``tests/test_stability_robust.py`` checks the map against
80-digit references there).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from ._checks import read_only_fields
from .column import MAGNITUDE, PARAMETERS, mass_coefficients
from .errors import ConvergenceError, ParameterError
from .linear import (
    _TOL_IM,
    _TOL_RE,
    _TOL_RH,
    REGIMES,
    _biquadratic_roots,
    _det2_poly,
    _Poly,
    hinge_entries,
    static_regimes,
)
from .loads import load_class

__all__ = ["LINEAR_PARAMETERS", "StabilityMap", "stability_map", "batch_coefficients"]

#: Column parameters that enter the linear analysis (the friction rig's do not).
LINEAR_PARAMETERS = (
    "l1",
    "l2",
    "l3",
    "rho1",
    "rho2",
    "rho3",
    "k1",
    "k2",
    "c1",
    "c2",
    "m_hinge",
    "m_tip",
)


@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class StabilityMap:
    """Eigenvalues and regimes on a grid of loads and parameters.

    Attributes
    ----------
    load : str
        The load's name.
    P : ndarray
        Load at each point [N] (broadcast to the map's shape).
    params : dict of str to ndarray
        The parameters varied, broadcast to the map's shape [SI units of each].
    eigenvalues : ndarray, shape (..., 4)
        Roots ``s`` of the characteristic polynomial [1/s], unordered.
    regime : ndarray of int8
        Codes into :data:`reut.REGIMES`.
    spectral_abscissa : ndarray
        ``max Re s`` [1/s] at each point.
    """

    load: str
    P: np.ndarray
    params: dict[str, np.ndarray]
    eigenvalues: np.ndarray
    regime: np.ndarray
    spectral_abscissa: np.ndarray

    def __post_init__(self) -> None:
        read_only_fields(self)

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the map."""
        return self.regime.shape

    def regime_names(self) -> np.ndarray:
        """Regime names at each point (array of str)."""
        return np.asarray(REGIMES)[self.regime]

    def counts(self) -> dict[str, int]:
        """Number of points in each regime."""
        return {name: int(np.count_nonzero(self.regime == i)) for i, name in enumerate(REGIMES)}

    def to_xarray(self):
        """The map as an :class:`xarray.Dataset` with named dimensions.

        A dimension is named after the input that varies along it alone (``P`` or a
        parameter, whose values become its coordinate); one along which no single input
        varies alone is ``dim_k``, and the inputs become coordinates over the dimensions they
        span.

        Returns
        -------
        xarray.Dataset
            ``regime`` (names of :data:`reut.REGIMES`), ``spectral_abscissa`` [1/s] and the
            eigenvalues' real and imaginary parts ``eig_re``, ``eig_im`` [1/s] over the
            dimension ``root`` (4), the load's name in the attributes.
        """
        from ._xr import dataset
        from .column import PARAMETERS

        inputs = {"P": self.P, **self.params}
        units = {"P": "N", **{k: PARAMETERS[k].unit for k in self.params if k in PARAMETERS}}
        ndim = len(self.shape)
        dims = []
        coords: dict[str, Any] = {}
        along: dict[str, tuple[int, ...]] = {}
        for name, arr in inputs.items():
            own = (1,) * (ndim - np.ndim(arr)) + np.shape(arr)
            arr = np.broadcast_to(arr, self.shape)
            if arr.size == 0:  # a map of no point: an input spans the axes of its own shape
                along[name] = tuple(k for k in range(ndim) if own[k] != 1)
                continue
            axes = tuple(k for k in range(ndim)
                         if not np.all(arr == np.take(arr, [0], axis=k)))
            along[name] = axes
        for k in range(ndim):
            alone = [n for n, ax in along.items() if ax == (k,) and n not in dims]
            dims.append(alone[0] if alone else f"dim_{k}")
        for name, ax in along.items():
            arr = np.broadcast_to(inputs[name], self.shape)
            attrs = {"units": units.get(name, "")}
            if name in dims:
                k = dims.index(name)
                index = [0] * ndim
                index[k] = slice(None)
                coords[name] = (name, np.array(arr[tuple(index)]), attrs)
            else:
                sel = tuple(slice(None) if k in ax else 0 for k in range(ndim))
                coords[name] = (tuple(dims[k] for k in ax), np.array(arr[sel]), attrs)
        data = {
            "regime": (tuple(dims), self.regime_names().astype(str),
                       {"long_name": "regime of the linearised structure"}),
            "spectral_abscissa": (tuple(dims), self.spectral_abscissa,
                                  {"units": "1/s", "long_name": "max Re s"}),
            "eig_re": ((*dims, "root"), self.eigenvalues.real, {"units": "1/s"}),
            "eig_im": ((*dims, "root"), self.eigenvalues.imag, {"units": "1/s"}),
        }
        return dataset(data, coords, {"load": self.load})

    def to_dict(self) -> dict[str, Any]:
        """Summary: load, shape, the varied parameters' ranges and the counts per regime."""
        return {
            "load": self.load,
            "shape": list(self.shape),
            "P_range": _range(self.P),
            "params": {k: _range(v) for k, v in self.params.items()},
            "counts": self.counts(),
        }


def _range(values: np.ndarray) -> list[float] | None:
    """``[min, max]`` of the values of an input; None for a map of no point."""
    values = np.asarray(values)
    return [float(values.min()), float(values.max())] if values.size else None


def _check_array(name: str, values) -> np.ndarray:
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError):
        arr = np.asarray([], dtype=object)
    if arr.dtype.kind not in "fiu":
        raise ParameterError(
            f"parameter {name} = {values!r} has values that are not real numbers; allowed: real "
            "numbers (scalars or arrays)"
        )
    arr = arr.astype(float, copy=False)
    lo, hi = MAGNITUDE
    size = np.abs(arr)
    if name == "P":  # the rule of reut.linear.eig's loads
        bad = ~(size <= hi)
        allowed = f"finite numbers of magnitude <= {hi:g} [N]"
    else:  # the rule of Column: the parameter's sign rule and MAGNITUDE for nonzero values
        spec = PARAMETERS[name]
        sign = {"positive": arr > 0, "nonnegative": arr >= 0}[spec.rule]
        bad = ~(sign & ((arr == 0) | ((size >= lo) & (size <= hi))))
        allowed = (
            f"finite numbers {'> 0' if spec.rule == 'positive' else '>= 0'}, of magnitude "
            f"{lo:g} to {hi:g}{' or 0' if spec.rule == 'nonnegative' else ''} [{spec.unit}]"
        )
    if np.any(bad):
        first = float(arr[bad].flat[0])
        raise ParameterError(f"parameter {name} has value {first!r}; allowed: {allowed}")
    return arr


def batch_coefficients(column, load, P, **params) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Coefficients ``p0 .. p4`` of the characteristic polynomial at many points.

    Parameters
    ----------
    column : Column
        Parameters not varied.
    load : str, Load subclass or Load
        The load.
    P : array_like
        Loads [N].
    **params : array_like
        Column parameters to vary (names in :data:`LINEAR_PARAMETERS`), broadcastable with
        ``P``.

    Returns
    -------
    coefficients : ndarray, shape (..., 5)
        ``p0 .. p4`` at each point.
    arrays : dict
        ``P`` and the varied parameters broadcast to the common shape.

    Raises
    ------
    ParameterError
        On an unknown or non-linear parameter name, or a value out of range.
    """
    from ._quartic import coefficients

    grid = _assemble(column, load_class(load), P, params)
    e, step = grid.flat()
    coef = coefficients(e, step, grid.size)[0]
    return coef.reshape(grid.shape + (5,)), grid.arrays


def _two_link_column(structure):
    """The column of a Column or of a two-link chain with a blade; else a ParameterError."""
    from .chain import Chain
    from .column import Column

    if isinstance(structure, Column):
        return structure
    if isinstance(structure, Chain) and structure.links == 2 and structure.blade_length > 0:
        return structure.to_column()
    links = getattr(structure, "links", None)
    what = f"a chain of {links} links" if links is not None else f"{structure!r:.60}"
    raise ParameterError(
        f"the batched stability maps cover the two-link column, not {what}; allowed: a Column "
        "or a two-link Chain with a blade (for N links use reut.critical_loads and reut.eig)"
    )


def _assemble(column, cls, P, params) -> _Grid:
    """Validated, broadcast inputs and the matrices' entries (un-broadcast) of a map."""
    column = _two_link_column(column)
    for name in params:
        if name not in LINEAR_PARAMETERS:
            if name in PARAMETERS:
                raise ParameterError(
                    f"parameter {name} does not enter the linear analysis; "
                    f"allowed: {', '.join(LINEAR_PARAMETERS)}"
                )
            raise ParameterError(
                f"unknown parameter {name!r}; allowed: {', '.join(LINEAR_PARAMETERS)}"
            )
    checked = {"P": _check_array("P", P)}
    checked.update({n: _check_array(n, v) for n, v in params.items()})
    try:
        arrays = dict(zip(checked, np.broadcast_arrays(*checked.values()), strict=True))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in checked.items())
        raise ParameterError(
            f"the arrays do not broadcast to one grid: {shapes}; allowed: shapes that numpy "
            "broadcasts, e.g. P[:, None] with c1[None, :]"
        ) from None
    # compute on the un-broadcast inputs: only the final combinations reach the full shape
    v = {n: checked.get(n, getattr(column, n)) for n in LINEAR_PARAMETERS}
    v["P"] = checked["P"]
    M, C, K, L = _matrices(cls, v)
    m11, m12, m22 = M[0][0], M[0][1], M[1][1]
    det = m11 * m22 - m12 * m12
    if not np.all(np.asarray(det > 1e-12 * m11 * m22)):
        raise ParameterError(
            "some points have a singular mass matrix (no mass to move one degree of freedom); "
            "allowed: masses that move both bars, e.g. rho2 > 0 or rho3 > 0 alone, or m_tip > 0 "
            "together with rho1 > 0 or m_hinge > 0"
        )
    entries = (v["P"], m11, m12, m22, C[0][0], C[0][1], C[1][1], K[0][0], K[0][1], K[1][1],
               L[0][0], L[0][1], L[1][0], L[1][1])  # fmt: skip
    _check_condition(arrays, (("M", m11, m12, m22, "masses and lengths"),
                              ("K", K[0][0], K[0][1], K[1][1], "hinge stiffnesses")))
    return _Grid(cls, arrays, arrays["P"].shape, v, entries)


def _check_condition(arrays, matrices) -> None:
    """The rule of :func:`reut.linear._analysed` at every point: ``cond(M)`` and ``cond(K)``
    at most :data:`reut.linear.MAX_CONDITION`, else the first point beyond it is refused (its
    roots come from coefficients that double precision cannot form)."""
    from .linear import MAX_CONDITION

    shape = arrays["P"].shape
    for name, a, b, d, what in matrices:
        a, b, d = (np.broadcast_to(np.asarray(x, dtype=float), shape) for x in (a, b, d))
        mean, half = 0.5 * (a + d), np.hypot(0.5 * (a - d), b)  # eigenvalues mean +- half
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            lo = (a * d - b * b) / (mean + half)  # the small one, without cancellation
            cond = np.abs((mean + half) / lo)
        bad = ~(cond <= MAX_CONDITION)
        if np.any(bad):
            k = np.unravel_index(int(np.argmax(bad)), shape)
            where = ", ".join(f"{n} = {float(x[k]):.6g}" for n, x in arrays.items())
            raise ConvergenceError(
                f"the point {where} cannot be decided: its {what} span too many orders of "
                f"magnitude for double precision (cond({name}) = {float(cond[k]):.3g} > "
                f"{MAX_CONDITION:g}); bring the parameters closer to each other's scale")


def _matrices(cls, v):
    """Entries of ``M``, ``C``, ``K``, ``L`` from the parameters ``v`` (any number type)."""
    m11, m12, m22 = mass_coefficients(
        v["l1"], v["l2"], v["l3"], v["rho1"], v["rho2"], v["rho3"], v["m_hinge"], v["m_tip"]
    )
    (L11, L12), (L21, L22) = cls.matrix_entries(v["l1"], v["l2"])
    M = ((m11, m12), (m12, m22))
    C, K = hinge_entries(v["c1"], v["c2"]), hinge_entries(v["k1"], v["k2"])
    return M, C, K, ((L11, L12), (L21, L22))


@dataclass(frozen=True)
class _Grid:
    """A map's inputs: the broadcast arrays, the un-broadcast parameters ``v`` and the entries
    ``(P, M11, M12, M22, C11, C12, C22, K11, K12, K22, L11, L12, L21, L22)``."""

    cls: type
    arrays: dict
    shape: tuple
    v: dict
    entries: tuple

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def flat(self):
        """The entries as contiguous 1-D arrays, a constant one of length 1 with step 0."""
        out, step = [], []
        for x in self.entries:
            x = np.asarray(x, dtype=float)
            if x.size == 1:
                out.append(np.ascontiguousarray(x.reshape(1)))
                step.append(0)
            else:
                out.append(np.ascontiguousarray(np.broadcast_to(x, self.shape)).reshape(-1))
                step.append(1)
        return tuple(out), np.array(step, dtype=np.int64)

    def _take(self, x, idx) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.size == 1:
            return np.full(idx.size, float(x.reshape(())))
        return np.ascontiguousarray(np.broadcast_to(x, self.shape)[np.unravel_index(idx,
                                                                                    self.shape)])

    def at(self, idx):
        """The entries at the flat indices idx, as :meth:`flat` (all of length ``idx.size``)."""
        return tuple(self._take(x, idx) for x in self.entries), np.ones(14, dtype=np.int64)

    def params_at(self, idx) -> dict:
        """The parameters and the load at the flat indices idx (1-D arrays)."""
        return {n: self._take(x, idx) for n, x in self.v.items()}

    def point(self, k: int) -> str:
        """The inputs at flat index k, for messages."""
        where = np.unravel_index(k, self.shape)
        return ", ".join(f"{n} = {float(a[where])!r}" for n, a in self.arrays.items())


class _ArrayPoly(_Poly):
    """A polynomial in ``P`` whose coefficients are arrays, floats, :class:`_DD` or
    :class:`_Exact` numbers.

    The arithmetic of :class:`reut.linear._Poly`, inherited; only the coefficients keep their
    type and the product forms every term (a zero test is no test on arrays). It carries the
    recomputation of the coefficients (:func:`_precise`) in the same polynomials in ``P`` as
    the compiled pass, so that the terms that cancel exactly there (``det L = 0`` for the
    follower loads) are not formed at each load.
    """

    __slots__ = ()
    __array_ufunc__ = None  # ndarray * _ArrayPoly defers to __rmul__

    def __init__(self, c):
        self.c = list(c)

    def __mul__(self, other):
        a, b = self.c, self._wrap(other).c
        out = [0.0] * (len(a) + len(b) - 1)
        for i, x in enumerate(a):
            for j, y in enumerate(b):
                out[i + j] = out[i + j] + x * y
        return _ArrayPoly(out)

    __rmul__ = __mul__


_SPLIT = 134217729.0  # 2^27 + 1


def _two_sum(a, b):
    s = a + b
    t = s - a
    return s, (a - (s - t)) + (b - t)


def _fast_two_sum(a, b):
    s = a + b
    return s, b - (s - a)


def _two_prod(a, b):
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    c = _SPLIT * b
    bh = c - (c - b)
    al, bl = a - ah, b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


class _DD:
    """Double-double numbers on numpy arrays (about 32 digits), ``hi + lo``, with a running
    bound ``err`` on their distance to the exact value.

    Only what the coefficients need: sums, products, integer powers, division by a number.
    The bounds are relative to each operation's *result* (accurate double-double sum:
    ``3 u^2``, product ``7 u^2``, division ``4 u^2``; Joldes, Muller & Popescu 2017; ``u =
    2^-53``), rounded up, and an operation known to be exact adds nothing: the sum or product
    of two doubles, and a sum with an exact zero. So terms that cancel exactly, such as
    ``l1 k2 - k2 l1``, leave no error behind, and the bound of a coefficient stays relative to
    its own size rather than to the size of its terms. Magnitudes stay far from overflow and
    underflow (products of the coefficients' size).
    """

    __slots__ = ("hi", "lo", "err")
    __array_ufunc__ = None
    _U2 = 2.0**-106

    def __init__(self, hi, lo=None, err=None):
        self.hi = np.asarray(hi, dtype=float)
        self.lo = np.zeros_like(self.hi) if lo is None else lo
        self.err = np.zeros_like(self.hi) if err is None else err

    @staticmethod
    def _of(x):
        if isinstance(x, _DD):
            return x
        if isinstance(x, int | float | np.ndarray | np.floating):
            return _DD(x)
        return None

    def _plain(self):
        return (self.lo == 0.0) & (self.err == 0.0)

    def _zero(self):
        return (self.hi == 0.0) & self._plain()

    def __add__(self, other):
        o = self._of(other)
        if o is None:
            return NotImplemented
        s, e = _two_sum(self.hi, o.hi)
        t, f = _two_sum(self.lo, o.lo)
        s, e = _fast_two_sum(s, e + t)
        hi, lo = _fast_two_sum(s, e + f)
        exact = (self._plain() & o._plain()) | self._zero() | o._zero()
        new = np.where(exact, 0.0, 4.0 * self._U2 * np.abs(hi))
        return _DD(hi, lo, (self.err + o.err + new) * (1.0 + 1e-15))

    __radd__ = __add__

    def __neg__(self):
        return _DD(-self.hi, -self.lo, self.err)

    def __sub__(self, other):
        o = self._of(other)
        return NotImplemented if o is None else self + (-o)

    def __rsub__(self, other):
        o = self._of(other)
        return NotImplemented if o is None else o + (-self)

    def __mul__(self, other):
        o = self._of(other)
        if o is None:
            return NotImplemented
        p, e = _two_prod(self.hi, o.hi)
        e = e + (self.hi * o.lo + self.lo * o.hi)
        hi, lo = _fast_two_sum(p, e)
        exact = self._plain() & o._plain()
        a, b = np.abs(self.hi) * (1.0 + 1e-15), np.abs(o.hi) * (1.0 + 1e-15)
        prop = a * o.err + b * self.err + self.err * o.err
        new = np.where(exact, 0.0, 8.0 * self._U2 * np.abs(hi))
        return _DD(hi, lo, (prop + new) * (1.0 + 1e-15))

    __rmul__ = __mul__

    def __pow__(self, n: int):
        out = self
        for _ in range(n - 1):
            out = out * self
        return out

    def __truediv__(self, d):
        q1 = self.hi / d
        r = self - _DD(q1) * d
        hi, lo = _fast_two_sum(q1, r.hi / d)
        err = self.err / abs(d) + 5.0 * self._U2 * np.abs(hi)
        return _DD(hi, lo, err * (1.0 + 1e-15))


class _Exact(Fraction):
    """Exact rational numbers that stay exact when combined with floats (read exactly)."""

    __slots__ = ()

    @staticmethod
    def _of(x):
        if isinstance(x, Fraction):
            return x
        return Fraction(x) if isinstance(x, int | float) else None

    def _op(self, o, f, swap=False):
        o = self._of(o)
        if o is None:
            return NotImplemented
        return _Exact(f(o, self) if swap else f(self, o))

    def __add__(self, o):
        return self._op(o, Fraction.__add__)

    __radd__ = __add__

    def __sub__(self, o):
        return self._op(o, Fraction.__sub__)

    def __rsub__(self, o):
        return self._op(o, Fraction.__sub__, swap=True)

    def __mul__(self, o):
        return self._op(o, Fraction.__mul__)

    __rmul__ = __mul__

    def __truediv__(self, o):
        return self._op(o, Fraction.__truediv__)

    def __neg__(self):
        return _Exact(Fraction.__neg__(self))

    def __pow__(self, n):
        return _Exact(Fraction.__pow__(self, n))


def _polynomial(cls, v):
    """p0 .. p4 from the parameters and loads ``v`` (any number type), as polynomials in P."""
    M, C, K, L = _matrices(cls, v)
    Ep = [[_ArrayPoly([K[i][j], L[i][j]]) for j in range(2)] for i in range(2)]
    return [(pj if isinstance(pj, _ArrayPoly) else _ArrayPoly([pj]))(v["P"])
            for pj in _det2_poly(M, C, Ep)]


def _eig_fallback(grid, idx, roots, codes, absc) -> None:
    """The points ``idx`` whose roots were not proven, recomputed as :func:`reut.eig` does.

    Eigenvalues of the state matrix ``[[0, I], [-M^-1 E, -M^-1 C]]``, ``E = K + P L``, by
    LAPACK (damped points) or the exact biquadratic (undamped ones), then the same regime
    rule. Such points have a (near-)multiple root, whose relative accuracy is about
    ``sqrt(eps)`` for any method in double precision. What LAPACK cannot compute either is
    refused with a :class:`ConvergenceError` that names the point.
    """
    from ._quartic import coefficients, regimes

    e, step = grid.at(idx)
    c = coefficients(e, step, idx.size)[0]
    P, m11, m12, m22, c11, c12, c22, k11, k12, k22, l11, l12, l21, l22 = e
    M = np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2)
    C = np.stack([np.stack([c11, c12], -1), np.stack([c12, c22], -1)], -2)
    E = np.stack([np.stack([k11 + P * l11, k12 + P * l12], -1),
                  np.stack([k12 + P * l21, k22 + P * l22], -1)], -2)  # fmt: skip
    vals = np.full((idx.size, 4), np.nan + 0j)
    with np.errstate(all="ignore"):
        A = np.zeros((idx.size, 4, 4))
        A[:, :2, 2:] = np.eye(2)
        try:
            Minv = np.linalg.inv(M)
            A[:, 2:, :2] = -Minv @ E
            A[:, 2:, 2:] = -Minv @ C
            fine = np.isfinite(A).all(axis=(1, 2))
            if fine.any():
                vals[fine] = np.linalg.eigvals(A[fine])
        except np.linalg.LinAlgError:
            pass
        undamped = (c[:, 1] == 0.0) & (c[:, 3] == 0.0)
        if undamped.any():
            vals[undamped] = _biquadratic_roots(c[undamped])
    good = np.isfinite(vals).all(axis=1) & np.isfinite(c).all(axis=1)
    if not good.all():
        bad = np.flatnonzero(~good)
        raise ConvergenceError(
            f"stability map: the eigenvalues at the point {grid.point(int(idx[bad[0]]))} "
            f"({bad.size} such point(s)) could not be computed: the characteristic polynomial "
            "or its roots are not finite in double precision; allowed: parameters whose "
            "products stay finite (see reut.Column for the magnitudes)"
        )
    cd, ab = regimes(np.ascontiguousarray(vals), c, _TOL_RE, _TOL_IM, _TOL_RH)
    roots[idx], codes[idx], absc[idx] = vals, cd, ab


def _precise(grid, idx, roots, codes, absc, exact=False) -> np.ndarray:
    """The points ``idx`` whose regime the rounding of the coefficients could change, again.

    The coefficients are recomputed from the parameters (the same polynomials in ``P``) in
    double-double arithmetic (about 32 digits, vectorised) with a running error bound
    (:class:`_DD`), or with ``exact`` in rational arithmetic (point by point, for what the
    former leaves unsettled), then rounded; their error bound is ``eps |p_j|`` plus the running
    one, and the points are solved and judged as before (exact coefficients: the Hurwitz part
    only, their roots being as accurate as the data allow); near-multiple roots are taken
    from LAPACK on the companion matrix of these coefficients. Returns the indices still
    unsettled (after ``exact``: points on a regime boundary, with the verdict of the correctly
    rounded coefficients).
    """
    from ._quartic import evaluate_rows, regimes

    pv = grid.params_at(idx)
    coef = np.empty((idx.size, 5))
    bounds = np.empty((idx.size, 5))
    eps = np.finfo(float).eps
    if not exact:
        for j, x in enumerate(_polynomial(grid.cls, {n: _DD(a) for n, a in pv.items()})):
            x = _DD._of(x)
            coef[:, j] = x.hi + x.lo
            # rounding to double (half an ulp; a full one here) and the running bound
            bounds[:, j] = eps * np.abs(coef[:, j]) + x.err
    else:
        for k in range(idx.size):
            p = _polynomial(grid.cls, {n: _Exact(float(a[k])) for n, a in pv.items()})
            coef[k] = [float(x) for x in p]  # correctly rounded
        bounds[:] = eps * np.abs(coef)
    r, cd, ab, st = evaluate_rows(coef, bounds, _TOL_RE, _TOL_IM, _TOL_RH, not exact)
    near = np.flatnonzero(st == 1)
    if near.size:
        comp = np.zeros((near.size, 4, 4))
        comp[:, 0, :] = -coef[near, 1:] / coef[near, :1]
        comp[:, 1:, :3] = np.eye(3)
        with np.errstate(all="ignore"):
            r[near] = np.linalg.eigvals(comp)
        cd[near], ab[near] = regimes(np.ascontiguousarray(r[near]), coef[near], _TOL_RE,
                                     _TOL_IM, _TOL_RH)  # fmt: skip
        st[near[np.isfinite(r[near]).all(axis=1)]] = 0
    roots[idx], codes[idx], absc[idx] = r, cd, ab
    return idx[st != 0]


def stability_map(column, load, P, **params) -> StabilityMap:
    """Eigenvalues and regimes of the linearised column at many points at once.

    Parameters
    ----------
    column : Column
        Parameters not varied.
    load : str, Load subclass or Load
        The load: its kind only (an instance's own ``P`` is not used; ``P`` below gives the
        loads).
    P : array_like
        Loads [N].
    **params : array_like
        Column parameters to vary, broadcastable with ``P`` (e.g. ``P=P[:, None],
        c1=c[None, :], c2=c[None, :]`` for the (c, P) plane) [SI].

    Returns
    -------
    StabilityMap
        Eigenvalues [1/s], regime codes and spectral abscissa on the broadcast grid.

    Raises
    ------
    ParameterError
        On an unknown parameter name or a value out of range (the magnitudes of
        :class:`~reut.Column`; loads of magnitude up to 1e15 N).
    ConvergenceError
        When the eigenvalues of some point are not finite in double precision, naming the
        first such point: no point is labelled from values that are not finite or not proven.

    Notes
    -----
    Each point is first solved from its coefficients in double precision (:mod:`reut._quartic`:
    every root proven to 1e-10 relative, whatever the spread of magnitudes). Points with a
    near-multiple root are recomputed as :func:`reut.eig` does; points where the rounding of
    the coefficients could change the regime are recomputed from coefficients formed in
    double-double arithmetic, and what that leaves open from exact rational arithmetic,
    correctly rounded. A point whose regime still turns on the last bit of those coefficients
    lies on a regime boundary (e.g. exactly at an undamped flutter load) and keeps the verdict
    they give.

    Examples
    --------
    >>> import numpy as np
    >>> from reut import Column
    >>> c = np.linspace(0.0, 0.05, 4)
    >>> m = stability_map(Column.preset("bigoni2020"), "reut", P=np.array([[3.0], [10.0]]),
    ...                   c1=c, c2=c)
    >>> m.regime.shape
    (2, 4)
    """
    from ._quartic import map_points

    cls = load_class(load)
    grid = _assemble(column, cls, P, params)
    shape, n = grid.shape, grid.size
    e, step = grid.flat()
    roots, codes, absc, status = map_points(e, step, n, _TOL_RE, _TOL_IM, _TOL_RH)
    near = np.flatnonzero(status == 1)
    if near.size:
        _eig_fallback(grid, near, roots, codes, absc)
    fragile = np.flatnonzero(status == 2)
    if fragile.size:
        left = _precise(grid, fragile, roots, codes, absc)
        if left.size:  # correctly rounded coefficients: what is left sits on a boundary
            _precise(grid, left, roots, codes, absc, exact=True)
    if cls.conservative:  # stable exactly when K + P L is positive semi-definite
        P_, _m11, _m12, _m22, _c11, _c12, _c22, k11, k12, k22, l11, l12, _l21, l22 = (
            grid.entries)  # fmt: skip
        E = (np.broadcast_to(k + P_ * lv, shape) for k, lv in ((k11, l11), (k12, l12),
                                                                (k22, l22)))  # fmt: skip
        codes = static_regimes(*E).astype(np.int8).reshape(-1)
    return StabilityMap(
        load=cls.name,
        P=grid.arrays["P"],
        params={k: a for k, a in grid.arrays.items() if k != "P"},
        eigenvalues=roots.reshape(shape + (4,)),
        regime=codes.reshape(shape),
        spectral_abscissa=absc.reshape(shape),
    )


# -- the straight state under a simulation's load -------------------------------------------------
def linearised(structure, load) -> tuple[str, float]:
    """The load of the straight state's linear analysis and its magnitude [N], for a load of
    the simulations (:func:`reut.simulate`, :func:`reut.sweep`): the friction load, whichever
    its law, is linearised as the Reut load at its straight state's magnitude ``P0`` (the
    straight state slides at ``v_rel = v_p``, outside the band); an ideal load is itself."""
    if load.name == "friction":
        return "reut", load.straight_load(structure)
    return load.name, load.P


def regime_codes(structure, lin: str, P) -> np.ndarray:
    """Regime codes (indices of :data:`reut.linear.REGIMES`) of the linearised structure (a
    Column, by :func:`stability_map`; a Chain, by :func:`reut.linear_chain.chain_regimes`)
    under the load ``lin`` at the loads ``P`` [N] (1-D)."""
    from .chain import Chain

    if isinstance(structure, Chain):
        from .linear_chain import chain_regimes

        return np.asarray(chain_regimes(structure, lin, P))
    return np.asarray(stability_map(structure, lin, np.asarray(P, dtype=float)).regime)


@functools.lru_cache(maxsize=256)
def straight_regime(structure, lin: str, P: float) -> str:
    """The regime (:data:`reut.linear.REGIMES`) of the straight state of ``structure`` under
    the load ``lin`` at ``P`` [N] (:func:`regime_codes`), kept for the next call with the same
    arguments; a ConvergenceError where the damping is too light for the regime rule in double
    precision. A damped Column whose Hurwitz quantities pass the rule's test with a bound on
    its roots (Fujiwara's, ``2 max |p_k / p0|^(1/k)``, for the exact largest root: a stricter
    test) is stable without its roots: 0.28 against 0.47 ms (a sweep of decaying points spent
    40 % of its time in the check; review of the change)."""
    from ._regime import hurwitz_positive
    from .column import Column

    if isinstance(structure, Column) and structure.damped:
        from .linear import _TOL_RH, _coefficients_at
        from .loads import load_class

        p0, p1, p2, p3, p4 = (float(x) for x in _coefficients_at(structure, load_class(lin),
                                                                 float(P)))
        if p0 > 0.0:
            r = 2.0 * max(abs(pk / p0) ** (1.0 / k) for k, pk in enumerate((p1, p2, p3, p4), 1))
            if math.isfinite(r) and hurwitz_positive(p0, p1, p2, p3, p4, r, _TOL_RH):
                return "stable"
    return REGIMES[int(regime_codes(structure, lin, np.array([float(P)]))[0])]

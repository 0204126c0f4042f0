"""The Ziegler destabilisation paradox: the flutter load against the hinges' viscosity.

With viscosity ``c1 = c``, ``c2 = beta c`` the flutter load of the Reut (and Ziegler) column
tends, as ``c -> 0``, to a limit that is *below* the flutter load of the undamped column
(Sect. 2.2, Eq. (29)): vanishing damping does not give back the undamped threshold.

The limit is found exactly. With ``C = c C1`` the coefficients of the characteristic polynomial
scale as ``p1 = c p1'``, ``p3 = c p3'``, ``p2 = p2_0 + c^2 p2''``, so the Hurwitz determinant
``H3 = p1 p2 p3 - p0 p3^2 - p1^2 p4`` Eq. (26) is ``c^2 G(P) + O(c^4)`` with
``G = p1' p3' p2_0 - p0 p3'^2 - p1'^2 p4``; the limit flutter load is the smallest positive
root of ``G``, refined by Brent's method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import read_only_fields
from .errors import ConvergenceError, NoFlutterError, ParameterError
from .linear import _real_roots, _refine, _scaled_coefficients, critical_loads
from .loads import load_class

__all__ = ["ParadoxCurve", "ziegler_paradox", "limit_flutter_load", "flutter_load",
           "column_ratio"]


@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class ParadoxCurve:
    """Flutter load against viscosity, with the undamped value and the vanishing-damping limit.

    Attributes
    ----------
    load : str
        The load's name.
    ratio : float
        ``c2 / c1`` [-] (a chain: ``d_2 / d_1`` of its pattern, inf when ``d_1 = 0``; 0 for
        one link).
    c : ndarray
        Viscosities ``c1`` [N m s/rad] (``c2 = ratio c1``).
    flutter_load : ndarray
        Flutter load at each ``c`` [N].
    undamped_flutter_load : float
        Flutter load with ``c1 = c2 = 0`` [N].
    limit_flutter_load : float
        Limit of the flutter load as ``c -> 0`` at this ratio [N].
    """

    load: str
    ratio: float
    c: np.ndarray
    flutter_load: np.ndarray
    undamped_flutter_load: float
    limit_flutter_load: float

    def __post_init__(self) -> None:
        read_only_fields(self)

    @property
    def jump(self) -> float:
        """Undamped minus vanishing-damping flutter load [N] (> 0: the paradox)."""
        return self.undamped_flutter_load - self.limit_flutter_load

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields [SI]."""
        return {
            "load": self.load,
            "ratio": self.ratio if math.isfinite(self.ratio) else None,
            "c": self.c.tolist(),
            "flutter_load": self.flutter_load.tolist(),
            "undamped_flutter_load": self.undamped_flutter_load,
            "limit_flutter_load": self.limit_flutter_load,
            "jump": self.jump,
        }


def column_ratio(structure) -> float:
    """``c2 / c1`` of a column [-] (1 when ``c1 = 0``): the family of viscosities ``c1 = c``,
    ``c2 = ratio c`` through it, the default ``ratio`` of :func:`ziegler_paradox`,
    :func:`limit_flutter_load` and the chart and paradox figures (:mod:`reut.plot`); 1 for a
    chain, which keeps its own pattern of viscosities (``damping``)."""
    from .chain import Chain
    from .system import structure_given

    structure_given(structure)
    if isinstance(structure, Chain) or not structure.c1 > 0:
        return 1.0
    return float(structure.c2 / structure.c1)


def _check_ratio(ratio, column=None) -> float:
    """``ratio`` checked (>= 0 [-]); None: the column's own (:func:`column_ratio`)."""
    from ._checks import real

    if ratio is None and column is not None:
        return column_ratio(column)
    return real("ratio c2/c1", ratio, "-", "nonnegative", (1e-15, 1e15))


def _flutters(load) -> None:
    """Refuse a conservative load (dead, contact): it has a potential (App. A) and never
    loses stability by flutter, whatever the range or the damping."""
    cls = load_class(load)
    if cls.conservative:
        raise ParameterError(f"load = {cls.name!r} is conservative (it has a potential, App. A) "
                             "and never flutters; allowed: 'reut' or 'ziegler'")


def flutter_load(column, load="reut", P_range=None) -> float:
    """The smallest compressive load at which the column loses stability by flutter [N].

    Parameters
    ----------
    column : Column
        The column's parameters.
    load : str, Load subclass or Load
        The load (flutter needs a nonconservative one: ``"reut"`` or ``"ziegler"``).
    P_range : tuple of float, optional
        Search range [N]; default ``(-25 k1/l1, 25 k1/l1)``.

    Returns
    -------
    float
        The flutter load [N].

    Raises
    ------
    ParameterError
        If the load is conservative (dead, contact: it never flutters).
    NoFlutterError
        If no stable-to-flutter transition exists in the range.
    """
    _flutters(load)
    cl = critical_loads(column, load, P_range)
    for t in cl.transitions:
        if t.P > 0 and t.from_ == "stable" and t.to == "flutter":
            return t.P
    visc = getattr(column, "viscosities", None) or (column.c1, column.c2)
    if cl.regime_at_start == "flutter" and cl.P_range[0] > 0:
        raise NoFlutterError(
            f"the {cl.load} load's range P_range = ({cl.P_range[0]:.6g}, {cl.P_range[1]:.6g}) N "
            "starts in flutter, so its onset lies below it; allowed: a P_range that starts "
            "where the column is stable (e.g. at 0 N)", cl.P_range[1])
    raise NoFlutterError(
        f"no flutter of the {cl.load} load below P = {cl.P_range[1]:.6g} N with the hinges' "
        f"viscosities {', '.join(f'{v:.6g}' for v in visc)} N m s/rad; pass a wider P_range "
        "[N] (heavy damping can push the flutter load beyond it)", cl.P_range[1]
    )


def limit_flutter_load(column, load="reut", ratio: float | None = None, *,
                       damping=None, P_range=None) -> float:
    """Flutter load in the limit of vanishing viscosity ``c1 = c -> 0``, ``c2 = ratio c`` [N].

    Parameters
    ----------
    column : Column or Chain
        The structure (its viscosities give only the default proportions).
    load : str, Load subclass or Load
        ``"reut"`` or ``"ziegler"``.
    ratio : float, optional
        ``c2 / c1`` [-], >= 0 (two links). Default the column's own: its ``c2 / c1``; where
        ``c1 = 0 < c2`` the proportions ``damping = (0, 1)``; 1 when it has no viscosity.
    damping : sequence of float, optional
        For a chain: the distribution of the hinges' viscosities that vanishes, ``c_i = c d_i``
        (``d_i >= 0``, N values) [-]. Default for a chain: its own, ``d_i = c_i / c_1`` (over
        the largest where ``c_1 = 0``), as ``reut critical --chain``; for an undamped chain
        proportional to the stiffnesses (``d_i = k_i / k_1``, the discrete Kelvin-Voigt
        damping).
    P_range : tuple of float, optional
        ``(Pmin, Pmax)`` [N] where a chain's undamped flutter load is searched (the limit lies
        below it); default :func:`reut.linear.default_range`. The two-link column's exact
        polynomial needs none.

    Returns
    -------
    float
        The limit [N] (for Ziegler's pendulum with ``ratio = 1``: 41/28 k/l).

    Raises
    ------
    ParameterError
        If the load is conservative (dead, contact: it never flutters).
    ConvergenceError
        If the limit has no positive root (no flutter at vanishing damping).

    Notes
    -----
    Two links: the exact polynomial of the module notes. N links: with ``C = c C1`` and
    ``c -> 0``, each purely imaginary root ``s = i w`` of the undamped chain (a simple
    eigenvalue ``mu = w^2`` of ``(K + P L) x = mu M x``, left vector ``y``) moves by
    ``ds = -c (y^T C1 x) / (2 y^T M x)`` to first order, so the damped chain is stable for
    small ``c`` exactly where every ``g = (y^T C1 x) / (y^T M x)`` is positive; the limit is the
    smallest ``P > 0`` where ``min g`` changes sign, below the undamped flutter load (refined
    by Brent's method).
    """
    from .column import Column

    _flutters(load)
    _ratio_or_damping(column, ratio, damping)
    damping = _own_damping(column, ratio, damping)
    if not isinstance(column, Column) or damping is not None:
        from .system import as_chain

        return _limit_flutter_load_chain(as_chain(column), load, damping, P_range)
    r = _check_ratio(ratio, column)
    unit = column.replace(c1=1.0, c2=r)
    a1, P0 = _scaled_coefficients(unit, load)
    a0, _ = _scaled_coefficients(column.replace(c1=0.0, c2=0.0), load)
    # with C = c C1: p1 = c a1[1], p3 = c a1[3], p2 -> a0[2] as c -> 0
    G = a1[1] * a1[3] * a0[2] - a0[0] * a1[3] ** 2 - a1[1] ** 2 * a0[4]
    roots = [q for q in _real_roots(G) if q > 0]
    for q in roots:
        qr = _refine(G, q)
        h = 1e-6 * max(1.0, abs(qr))
        if G(qr - h) > 0 > G(qr + h):
            return float(qr * P0)
    raise ConvergenceError(
        f"no flutter of the {load_class(load).name} load at vanishing damping with c2/c1 = {r:g}"
    )


def _swept(flutter, cs: np.ndarray) -> np.ndarray:
    """``flutter(c)`` [N] at each viscosity of ``cs`` [N m s/rad]; a viscosity without flutter
    in the range is named in the error, with the last one that had it."""
    out = np.empty(len(cs))
    for i, x in enumerate(cs):
        try:
            out[i] = flutter(x)
        except NoFlutterError as exc:
            before = (f"; the viscosities before it flutter (up to c1 = {cs[i - 1]:.6g} "
                      "N m s/rad): sweep smaller ones" if i else "")
            raise NoFlutterError(f"at c1 = {x:.6g} N m s/rad: {exc}{before}", exc.P_max,
                                 float(x)) from None
    return out


def ziegler_paradox(column, load="reut", c=None, ratio: float | None = None, P_range=None, *,
                    damping=None) -> ParadoxCurve:
    """The flutter load as a function of viscosity ``c1 = c``, ``c2 = ratio c``.

    Parameters
    ----------
    column : Column
        The column's parameters (its ``c1``, ``c2`` are replaced).
    load : str, Load subclass or Load
        ``"reut"`` or ``"ziegler"``.
    c : array_like
        Viscosities ``c1`` [N m s/rad], each >= 0.
    ratio : float, optional
        ``c2 / c1`` [-], >= 0 (two links). Default the column's own: its ``c2 / c1``; where
        ``c1 = 0 < c2`` the proportions ``damping = (0, 1)``; 1 when it has no viscosity.
    P_range : tuple of float, optional
        Search range for the flutter load [N].
    damping : sequence of float, optional
        For a chain of N links: the relative viscosities ``d_i`` of the hinges, ``c_i = c d_i``
        (default the chain's own, ``d_i = c_i / c_1``, over the largest where ``c_1 = 0``; for
        an undamped chain proportional to the stiffnesses); ``ratio`` is then ``d_2 / d_1``.

    Returns
    -------
    ParadoxCurve
        Flutter loads, the undamped value and the vanishing-damping limit.

    Raises
    ------
    ParameterError
        If ``c`` is missing or has negative or non-finite values, or the load is
        conservative (dead, contact: it never flutters).
    ConvergenceError
        If at some ``c`` no flutter is found in the range.
    """
    if c is None:
        raise ParameterError("c (the viscosities c1 to sweep [N m s/rad]) is required")
    from ._checks import real_array
    from .column import MAGNITUDE

    cs = real_array("c", c, "N m s/rad", "nonnegative", MAGNITUDE)
    _flutters(load)
    _ratio_or_damping(column, ratio, damping)
    damping = _own_damping(column, ratio, damping)
    name = load_class(load).name
    from .column import Column

    if isinstance(column, Column) and damping is None:
        r = _check_ratio(ratio, column)
        fl = _swept(lambda x: flutter_load(column.replace(c1=x, c2=r * x), name, P_range), cs)
        undamped = flutter_load(column.replace(c1=0.0, c2=0.0), name, P_range)
        limit = limit_flutter_load(column, name, r)
        return ParadoxCurve(name, r, cs, fl, undamped, limit)
    from .system import as_chain

    ch = as_chain(column)
    d = (np.array(ch.stiffnesses) / ch.stiffnesses[0] if damping is None
         else _damping(damping, ch.links))
    limit = limit_flutter_load(ch, name, damping=d, P_range=P_range)  # validates d
    fl = _swept(lambda x: flutter_load(ch.replace(viscosities=list(x * d)), name, P_range), cs)
    undamped = flutter_load(ch.replace(viscosities=[0.0] * ch.links), name, P_range)
    r = (float(d[1] / d[0]) if d[0] > 0 else math.inf) if ch.links > 1 else 0.0
    return ParadoxCurve(name, r, cs, fl, undamped, limit)


def _own_damping(column, ratio, damping):
    """``damping`` as given; where neither ``ratio`` nor ``damping`` is given, the structure's
    own proportions where :func:`column_ratio` cannot give them: for a Column with ``c1 = 0 <
    c2``, ``(0, 1)`` (its c2/c1 is infinite: the ratio 1 would be another column; review: the
    API gave 5.26 N where ``reut critical`` gave the column's own 2.2165 N); for a damped
    Chain, its viscosities over the first's, ``d_i = c_i / c_1`` (over the largest where the
    first hinge is undamped), as ``reut critical --chain`` takes them (the hostile review's
    chain with viscosities (0, 0.012) N m s/rad: 5.26 N by the stiffnesses' pattern, 2.2165 N
    by its own and on the command line). None otherwise: the ratio, or for an undamped chain
    the stiffnesses' pattern."""
    from .column import Column

    if ratio is not None or damping is not None:
        return damping
    if isinstance(column, Column):
        return (0.0, 1.0) if not column.c1 > 0 and column.c2 > 0 else None
    from .system import as_chain

    v = np.asarray(as_chain(column).viscosities, dtype=float)
    if not np.any(v > 0):
        return None
    return tuple(float(x) for x in v / (v[0] if v[0] > 0 else v.max()))


def _ratio_or_damping(structure, ratio, damping) -> None:
    """Refuse ``ratio`` where it would be ignored: for a chain, or beside ``damping`` (each
    sets the hinges' proportions; a chain's are ``damping``)."""
    from .column import Column

    if ratio is None:
        return
    if damping is not None:
        raise ParameterError(f"ratio = {ratio!r} and damping = {damping!r} both set the "
                             "hinges' proportions; allowed: one of them (damping for a chain)")
    if not isinstance(structure, Column):
        raise ParameterError(f"ratio = {ratio!r} is for the two-link Column (c2 = ratio c1); "
                             "allowed: damping = the N relative viscosities, for a chain")


def _damping(damping, n: int) -> np.ndarray:
    """The relative viscosities ``d`` of N hinges: N finite values >= 0, not all 0 [-]."""
    from ._checks import _brief, real_array

    allowed = (f"damping = {_brief(damping)} is invalid; allowed: {n} finite values >= 0, "
               "not all 0 (the relative viscosities of the hinges) [-]")
    try:
        d = real_array("damping", damping, "-", "nonnegative", (1e-15, 1e15))
    except ParameterError:
        raise ParameterError(allowed) from None
    if d.shape != (n,) or not np.any(d > 0):
        raise ParameterError(allowed)
    return d


def _limit_flutter_load_chain(chain, load, damping, P_range=None) -> float:
    """The vanishing-damping flutter load of an N-link chain (see :func:`limit_flutter_load`),
    below its undamped flutter load searched in ``P_range`` [N] (review: a chain that
    flutters above the default range had no limit, whatever range the caller gave)."""
    import scipy.linalg as sla
    from scipy.optimize import brentq

    from .chain import hinge_matrix

    n = chain.links
    if damping is None:
        d = np.array(chain.stiffnesses) / chain.stiffnesses[0]
    else:
        d = _damping(damping, n)
    cls = load_class(load)
    undamped = chain.replace(viscosities=[0.0] * n)
    cl = critical_loads(undamped, cls, P_range)
    onsets = [t.P for t in cl.transitions if t.P > 0 and t.from_ == "stable"]
    if not onsets:
        raise NoFlutterError(f"the undamped chain does not lose stability under the "
                             f"{cls.name} load below {cl.P_range[1]:.6g} N", cl.P_range[1])
    top = min(onsets)
    M, K, L = chain.mass_matrix(), chain.stiffness_matrix(), chain.load_matrix(cls)
    C1 = np.array(hinge_matrix(list(d)), dtype=float)

    def g(P: float) -> float:
        mu, yl, xr = sla.eig(K + P * L, M, left=True, right=True)
        vals = [float(np.real((yl[:, k].conj() @ C1 @ xr[:, k]) / (yl[:, k].conj() @ M @ xr[:, k])))
                for k in range(n)]
        return min(vals)

    Ps = np.linspace(0.0, top, 201)[1:-1]
    gs = np.array([g(P) for P in Ps])
    neg = np.nonzero(gs <= 0)[0]
    if neg.size == 0:
        # g may turn negative in the last cell, where it tends to -inf at the onset
        end = top * (1.0 - 1e-9)
        if g(end) < 0:
            return float(brentq(g, Ps[-1], end, xtol=1e-14 * top, rtol=1e-14))
        if cl.transitions and cl.transitions[0].to == "flutter":
            return float(top)  # no paradox: the limit is the undamped flutter load
        raise ConvergenceError(f"no flutter of the {cls.name} load at vanishing damping")
    k = int(neg[0])
    if k == 0:
        return float(brentq(g, 1e-12 * top, Ps[0], xtol=1e-14 * top, rtol=1e-14))
    return float(brentq(g, Ps[k - 1], Ps[k], xtol=1e-14 * top, rtol=1e-14))

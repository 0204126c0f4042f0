"""Batched linear stability: eigenvalues and regimes at many (load, parameter) points at once.

For a stability chart (e.g. the (c, P) plane of the Reut column) the characteristic polynomial
(see :mod:`reut.linear`) is assembled on stacked numpy arrays for every point, and its four
roots are found by a compiled closed-form quartic solver (:mod:`reut._quartic`), about 50 to
100 times faster than calling ``numpy.linalg.eigvals`` point by point (``benchmarks/``). The
regime rule and tolerances are those of :func:`reut.linear.classify`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .column import PARAMETERS, mass_coefficients
from .errors import ParameterError
from .linear import (
    _TOL_IM,
    _TOL_RE,
    _TOL_RH,
    REGIMES,
    _det2_poly,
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


@dataclass(frozen=True)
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

    def to_dict(self) -> dict[str, Any]:
        """Summary: load, shape, the varied parameters' ranges and the counts per regime."""
        return {
            "load": self.load,
            "shape": list(self.shape),
            "P_range": [float(self.P.min()), float(self.P.max())],
            "params": {k: [float(v.min()), float(v.max())] for k, v in self.params.items()},
            "counts": self.counts(),
        }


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
    if name == "P":
        bad = ~np.isfinite(arr)
        allowed = "finite numbers [N]"
    else:
        spec = PARAMETERS[name]
        ok = np.isfinite(arr) & {"positive": arr > 0, "nonnegative": arr >= 0}[spec.rule]
        bad = ~ok
        allowed = f"finite numbers {'> 0' if spec.rule == 'positive' else '>= 0'} [{spec.unit}]"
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
    coef, arrays, _ = _assemble(column, load_class(load), P, params)
    return coef, arrays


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


def _assemble(column, cls, P, params):
    """Coefficients, broadcast inputs and the entries of K + P L (see batch_coefficients)."""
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
    m11, m12, m22 = mass_coefficients(
        v["l1"], v["l2"], v["l3"], v["rho1"], v["rho2"], v["rho3"], v["m_hinge"], v["m_tip"]
    )
    det = m11 * m22 - m12 * m12
    if not np.all(np.asarray(det > 1e-12 * m11 * m22)):
        raise ParameterError(
            "some points have a singular mass matrix (no mass to move one degree of freedom); "
            "allowed: masses that move both bars, e.g. rho2 > 0 or rho3 > 0 alone, or m_tip > 0 "
            "together with rho1 > 0 or m_hinge > 0"
        )
    Pa = checked["P"]
    (L11, L12), (L21, L22) = cls.matrix_entries(v["l1"], v["l2"])
    k1, k2, c1, c2 = v["k1"], v["k2"], v["c1"], v["c2"]
    Mm = ((m11, m12), (m12, m22))
    Cm = hinge_entries(c1, c2)
    K = hinge_entries(k1, k2)
    L = ((L11, L12), (L21, L22))
    Em = [[K[i][j] + Pa * L[i][j] for j in range(2)] for i in range(2)]
    p = _det2_poly(Mm, Cm, Em)
    shape = arrays["P"].shape
    coef = np.stack([np.broadcast_to(pj, shape) for pj in p], axis=-1)
    return coef, arrays, Em


def stability_map(column, load, P, **params) -> StabilityMap:
    """Eigenvalues and regimes of the linearised column at many points at once.

    Parameters
    ----------
    column : Column
        Parameters not varied.
    load : str, Load subclass or Load
        The load.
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
        On an unknown parameter name or a value out of range.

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
    from ._quartic import roots_and_regimes

    cls = load_class(load)
    coef, arrays, Em = _assemble(column, cls, P, params)
    shape = coef.shape[:-1]
    flat = np.ascontiguousarray(coef.reshape(-1, 5))
    roots, codes, absc = roots_and_regimes(flat, _TOL_RE, _TOL_IM, _TOL_RH)
    if cls.conservative:  # stable exactly when K + P L is positive semi-definite
        E = (np.broadcast_to(x, shape) for x in (Em[0][0], Em[0][1], Em[1][1]))
        codes = static_regimes(*E).astype(np.int8).reshape(-1)
    return StabilityMap(
        load=cls.name,
        P=arrays["P"],
        params={k: a for k, a in arrays.items() if k != "P"},
        eigenvalues=roots.reshape(shape + (4,)),
        regime=codes.reshape(shape),
        spectral_abscissa=absc.reshape(shape),
    )

"""The rig's measured instability thresholds, as data with their citation, and their check.

Bigoni & Misseroni (2020), Sect. 4 and Fig. 8: on the rig of Appendix B (preset
``bigoni2020``) flutter was first observed at ``P_cr,fl = 6.27 N`` and divergence at
``P_cr,div = 18.72 N`` (loads measured on the axis of the cylinder). The paper's claim is that
each lies between the thresholds of the viscoelastic model (hinge viscosities ``c1 = c2 =
0.012 N m s/rad``) and of the purely elastic one (``c1 = c2 = 0``), Eq. (34)::

    flutter:    5.55 N (viscoelastic)  <  6.27 N  <   8.34 N (elastic)
    divergence: 14.26 N (elastic)      < 18.72 N  <  20.44 N (viscoelastic)

:func:`check_measurements` recomputes the two models' thresholds with the general linear
solver (:func:`reut.linear.critical_loads`) and tells whether each measurement lies inside.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from ._checks import _brief, real
from .errors import ParameterError

__all__ = [
    "CITATION",
    "Measurement",
    "MEASUREMENTS",
    "IntervalCheck",
    "predicted_thresholds",
    "check_measurements",
]

#: Where the measured values are printed.
CITATION = (
    "Bigoni D., Misseroni D. (2020), Structures loaded with a force acting along a fixed "
    "straight line, or the Reut's column problem, J. Mech. Phys. Solids 134, 103741, "
    "Fig. 8 and Eq. (34)"
)


@dataclass(frozen=True)
class Measurement:
    """A threshold load measured on the rig.

    Attributes
    ----------
    kind : str
        ``"flutter"`` (onset of oscillation) or ``"divergence"`` (onset of static escape).
    P : float
        Measured load on the cylinder's axis at onset [N].
    text : str
        The value as printed in the paper (for its precision).
    source : str
        Figure or equation of the paper that prints it.
    """

    kind: str
    P: float
    text: str
    source: str = "Fig. 8"

    def __post_init__(self):
        """Checked once, here: a measurement that exists is valid.

        Raises
        ------
        ParameterError
            If ``kind`` is not ``"flutter"`` or ``"divergence"``, ``P`` is not a finite number
            of magnitude <= 1e15 N, ``text`` is not a decimal number that rounds ``P`` (to
            half a unit of its last digit) or ``source`` is not a string.
        """
        if self.kind not in ("flutter", "divergence"):
            raise ParameterError(f"measurement kind = {_brief(self.kind)}; allowed: 'flutter' or "
                                 "'divergence'")
        P = real(f"measured {self.kind} threshold P", self.P, "N", "any", (0.0, 1e15))
        object.__setattr__(self, "P", P)
        text = self.text
        if not (isinstance(text, str) and re.fullmatch(r"[+-]?\d+(\.\d+)?", text.strip())):
            raise ParameterError(f"measurement text = {_brief(text)} is not a decimal number as "
                                 f"printed; allowed: e.g. '{P:g}' (its digits give the precision)")
        text = text.strip()  # its digits give the tolerance: no spaces around them
        object.__setattr__(self, "text", text)
        if not abs(float(text) - P) <= _half_unit(text) * (1 + 1e-9):
            raise ParameterError(f"measurement text = {text!r} does not round P = {P:g} N; "
                                 "allowed: the printed value of P, to its last digit")
        if not isinstance(self.source, str):
            raise ParameterError(f"measurement source = {_brief(self.source)} is not a string; "
                                 "allowed: the figure or equation that prints it, e.g. 'Fig. 8'")

    @property
    def tolerance(self) -> float:
        """Half a unit of the last printed digit [N]."""
        return _half_unit(self.text)


def _half_unit(text: str) -> float:
    """Half a unit of the last printed digit of ``text`` ("5.55": 0.005); shared by report."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


#: The two measured thresholds of Fig. 8.
MEASUREMENTS: tuple[Measurement, ...] = (
    Measurement("flutter", 6.27, "6.27"),
    Measurement("divergence", 18.72, "18.72"),
)


@dataclass(frozen=True)
class IntervalCheck:
    """Whether a measured threshold lies between the viscoelastic and elastic predictions.

    Attributes
    ----------
    kind : str
        ``"flutter"`` or ``"divergence"``.
    measured : float
        The measured load [N].
    viscoelastic : float
        Threshold of the model with the column's hinge viscosities [N].
    elastic : float
        Threshold of the same model with ``c1 = c2 = 0`` [N].
    inside : bool
        ``min(viscoelastic, elastic) <= measured <= max(viscoelastic, elastic)``.
    source : str
        Where the measurement is printed.
    """

    kind: str
    measured: float
    viscoelastic: float
    elastic: float
    inside: bool
    source: str

    @property
    def lower(self) -> float:
        """Lower end of the predicted interval [N]."""
        return min(self.viscoelastic, self.elastic)

    @property
    def upper(self) -> float:
        """Upper end of the predicted interval [N]."""
        return max(self.viscoelastic, self.elastic)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields, loads in newtons."""
        return {
            "kind": self.kind,
            "measured": self.measured,
            "viscoelastic": self.viscoelastic,
            "elastic": self.elastic,
            "lower": self.lower,
            "upper": self.upper,
            "inside": self.inside,
            "source": self.source,
        }


def _thresholds(column) -> dict[str, float]:
    from .linear import critical_loads

    cl = critical_loads(column, "reut")
    flutter = cl.first("flutter", compressive=True)
    divergence = cl.first("divergence", compressive=True)
    if flutter is None or divergence is None:
        raise ParameterError(
            "the column shows no flutter or no divergence under the Reut load within "
            f"+-25 k1/l1 (transitions: {[t.to_dict() for t in cl.transitions]}); "
            "the measured thresholds cannot be compared"
        )
    return {"flutter": flutter, "divergence": divergence}


def predicted_thresholds(column=None) -> dict[str, dict[str, float]]:
    """Flutter and divergence loads of the Reut column, viscoelastic and elastic [N].

    Parameters
    ----------
    column : Column, optional
        The column; default the rig, preset ``bigoni2020``.

    Returns
    -------
    dict
        ``{"viscoelastic": {"flutter": P, "divergence": P}, "elastic": {...}}`` [N]; the
        elastic model is ``column`` with ``c1 = c2 = 0``.

    Raises
    ------
    ParameterError
        If either model lacks a flutter or divergence threshold under compression.
    """
    from .column import Column

    column = column if column is not None else Column.preset("bigoni2020")
    if not isinstance(column, Column):
        raise ParameterError(f"column = {column!r} is not a Column; allowed: the two-link "
                             "column, e.g. Column.preset('bigoni2020')")
    return {
        "viscoelastic": _thresholds(column),
        "elastic": _thresholds(column.replace(c1=0.0, c2=0.0)),
    }


def check_measurements(column=None, measurements=MEASUREMENTS) -> tuple[IntervalCheck, ...]:
    """Tell whether each measured threshold lies in the interval Eq. (34).

    Parameters
    ----------
    column : Column, optional
        The column; default the rig, preset ``bigoni2020``.
    measurements : sequence of Measurement, optional
        Default :data:`MEASUREMENTS` (6.27 N flutter, 18.72 N divergence).

    Returns
    -------
    tuple of IntervalCheck
        One per measurement, in order.

    Examples
    --------
    >>> [c.inside for c in check_measurements()]
    [True, True]
    """
    if isinstance(measurements, str | bytes | dict) or not hasattr(measurements, "__iter__"):
        raise ParameterError(f"measurements = {measurements!r} is not a sequence of "
                             "Measurement; allowed: e.g. reut.MEASUREMENTS")
    measurements = tuple(measurements)
    for m in measurements:
        if not isinstance(m, Measurement):  # a Measurement checked itself when it was made
            raise ParameterError(f"measurement {m!r} is not a Measurement; allowed: "
                                 "Measurement(kind, P, text, source)")
    pred = predicted_thresholds(column)
    out = []
    for m in measurements:
        ve, el = pred["viscoelastic"][m.kind], pred["elastic"][m.kind]
        inside = min(ve, el) <= m.P <= max(ve, el)
        out.append(IntervalCheck(m.kind, m.P, ve, el, bool(inside), m.source))
    return tuple(out)

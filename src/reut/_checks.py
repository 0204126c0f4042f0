"""One place for the validation of scalar inputs: a number, its range, and the message.

Every message names the input, shows its value and says what is allowed, with the unit, e.g.
``parameter k1 = -1.0 is out of range; allowed: a finite number > 0 [N m/rad]``.
"""

from __future__ import annotations

import math
import numbers

from .errors import ParameterError

__all__ = ["real", "RULES"]

#: Allowed ranges by rule name, and their wording.
RULES: dict[str, str] = {
    "any": "a finite number",
    "positive": "a finite number > 0",
    "nonnegative": "a finite number >= 0",
    "nonzero": "a finite number != 0",
    "unit_interval": "a finite number in (0, 1]",
}


def _ok(rule: str, x: float) -> bool:
    if rule == "any":
        return True
    if rule == "positive":
        return x > 0
    if rule == "nonnegative":
        return x >= 0
    if rule == "nonzero":
        return x != 0
    if rule == "unit_interval":
        return 0 < x <= 1
    raise ValueError(f"unknown rule {rule!r}")  # pragma: no cover - programming error


def real(
    what: str, value, unit: str, rule: str = "any", magnitude: tuple[float, float] | None = None
) -> float:
    """Validate one real number and return it as a float.

    Parameters
    ----------
    what : str
        How the message names the input, e.g. ``"parameter k1"`` or ``"load P"``.
    value : object
        The value given: an int or float (numpy scalars included), not a bool.
    unit : str
        Its unit, for the message, e.g. ``"N m/rad"``.
    rule : str
        One of :data:`RULES`.
    magnitude : tuple of float, optional
        ``(smallest, largest)`` magnitude allowed for a nonzero value, so that products of
        SI quantities stay finite in double precision.

    Returns
    -------
    float
        The value.

    Raises
    ------
    ParameterError
        If the value is not a real number, not finite, or out of range.
    """
    allowed = RULES[rule]
    if magnitude is not None:
        if magnitude[0] > 0:
            allowed += f", of magnitude {magnitude[0]:g} to {magnitude[1]:g}"
            if rule in ("nonnegative", "any"):
                allowed += " or 0"
        else:
            allowed += f", of magnitude <= {magnitude[1]:g}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or _is_numpy_bool(value):
        raise ParameterError(f"{what} = {value!r} is not a number; allowed: {allowed} [{unit}]")
    x = float(value)
    sized = magnitude is None or x == 0 or magnitude[0] <= abs(x) <= magnitude[1]
    if not (math.isfinite(x) and _ok(rule, x) and sized):
        raise ParameterError(
            f"{what} = {_show(value)} is out of range; allowed: {allowed} [{unit}]"
        )
    return x


def _is_numpy_bool(value) -> bool:
    return type(value).__name__ == "bool_"


def _show(value) -> str:
    """The value as a user typed it: no numpy scalar repr."""
    try:
        return repr(float(value)) if not isinstance(value, int) else repr(value)
    except (TypeError, ValueError):  # pragma: no cover
        return repr(value)

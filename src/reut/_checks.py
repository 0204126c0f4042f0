"""One place for the validation of scalar inputs: a number, its range, and the message.

Every message names the input, shows its value and says what is allowed, with the unit, e.g.
``parameter k1 = -1.0 is out of range; allowed: a finite number > 0 [N m/rad]``.
"""

from __future__ import annotations

import contextvars
import math
import numbers
import re

from .errors import ParameterError

__all__ = ["real", "real_array", "RULES", "read_number", "read_integer", "shown"]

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
        The value given: an int or float (numpy scalars and 0-d arrays, e.g. an xarray
        value, included), not a bool.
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
    if isinstance(value, float) and math.isfinite(value) and _ok(rule, value) and (
            magnitude is None or value == 0 or magnitude[0] <= abs(value) <= magnitude[1]):
        return float(value) + 0.0  # the common case, without composing the message (+ 0.0:
        # a negative zero is 0, never shown as "-0" nor carried into a ratio)
    if getattr(value, "ndim", None) == 0 and not isinstance(value, numbers.Number):
        try:  # a 0-d array (numpy, xarray): its one value, checked as a number
            item = value.item()
        except (AttributeError, TypeError, ValueError):
            item = value
        value = item if isinstance(item, numbers.Real | str) else value
    allowed = RULES[rule]
    if magnitude is not None:
        if magnitude[0] > 0:
            allowed += f", of magnitude {magnitude[0]:g} to {magnitude[1]:g}"
            if rule in ("nonnegative", "any"):
                allowed += " or 0"
        else:
            allowed += f", of magnitude <= {magnitude[1]:g}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or _is_numpy_bool(value):
        raise ParameterError(f"{what} = {_brief(value)} is not a number; allowed: {allowed} "
                             f"[{unit}]")
    try:
        x = float(value)
    except OverflowError:  # an int beyond the doubles, e.g. 10**400
        x = math.inf
    sized = magnitude is None or x == 0 or magnitude[0] <= abs(x) <= magnitude[1]
    if not (math.isfinite(x) and _ok(rule, x) and sized):
        raise ParameterError(
            f"{what} = {_show(value)} is out of range; allowed: {allowed} [{unit}]"
        )
    return x + 0.0


def _is_numpy_bool(value) -> bool:
    """Whether ``value`` is numpy's bool (``numpy.bool_``; named ``bool`` since numpy 2)."""
    kind = type(value)
    return kind.__module__ == "numpy" and kind.__name__ in ("bool_", "bool")


def _show(value) -> str:
    """The value as a user typed it: no numpy scalar repr."""
    if isinstance(value, int):
        if value.bit_length() < 200:
            return repr(value)
        return f"an integer of about {int(value.bit_length() * 0.30103)} digits"
    try:
        return repr(float(value))
    except (TypeError, ValueError, OverflowError):  # pragma: no cover
        return repr(value)


#: A decimal number as a user types it: ASCII digits, one optional sign, point and exponent;
#: no underscores (``0_5`` is not 5), no other scripts' digits, no spaces inside.
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.I | re.A)
_INTEGER = re.compile(r"[+-]?\d+", re.A)
#: Longest piece of a typed value that a message echoes (a 50 MB value is not repeated).
SHOWN = 40


def shown(text: str) -> str:
    """``text`` quoted for a message, cut to :data:`SHOWN` characters."""
    text = str(text)
    if len(text) <= SHOWN:
        return repr(text)
    return repr(text[:SHOWN]) + f"... ({len(text)} characters)"


def read_number(text: str) -> float:
    """The float written in ``text`` (decimal, ASCII), or ``ValueError`` saying why not.

    Unlike ``float()``: underscores and non-ASCII digits are refused, and a value whose
    magnitude is below the smallest double (``1e-400``) is refused instead of read as 0, or
    above the largest (``1e400``) instead of read as infinity. ``inf`` and ``nan`` are read
    (the range check of the input refuses them with its own words).
    """
    t = str(text).strip()
    if not _NUMBER.fullmatch(t):
        raise ValueError(f"{shown(text)} is not a number")
    x = float(t)
    if x == 0.0 and any(c in "123456789" for c in re.split("[eE]", t)[0]):
        raise ValueError(f"{shown(text)} is smaller than the smallest double-precision "
                         "number (about 1e-308) and would be read as 0")
    if math.isinf(x) and not re.search("inf", t, re.I):
        raise ValueError(f"{shown(text)} is larger in magnitude than the largest "
                         "double-precision number (about 1.8e308)")
    return x


def read_integer(text: str) -> int:
    """The integer written in ``text`` (ASCII digits, at most 18 of them), else ``ValueError``."""
    t = str(text).strip()
    if not _INTEGER.fullmatch(t):
        raise ValueError(f"{shown(text)} is not an integer")
    if len(t.lstrip("+-")) > 18:
        raise ValueError(f"{shown(text)} has more than 18 digits")
    return int(t)


def real_array(what: str, value, unit: str, rule: str = "any",
               magnitude: tuple[float, float] | None = None, ndim: int = 1):
    """Validate an array of real numbers (a scalar counts as one value) and return it.

    Every element follows the rule of :func:`real`; the message names the input, shows the
    first offending value and says what is allowed.

    Returns
    -------
    numpy.ndarray
        The values as float64, with ``ndim`` dimensions (1: a scalar becomes one value).

    Raises
    ------
    ParameterError
        If ``value`` is not an array of real numbers of that shape, or a value is out of range.
    """
    allowed = RULES[rule] + (f", of magnitude {magnitude[0]:g} to {magnitude[1]:g}"
                             if magnitude is not None and magnitude[0] > 0 else "")
    kind = "an array of real numbers" if ndim == 1 else f"a {ndim}-D array of real numbers"
    arr = float_array(value)
    if arr is None:
        raise ParameterError(f"{what} = {_brief(value)} is not {kind}; allowed: {allowed} "
                             f"[{unit}]")
    if ndim == 1 and arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != ndim or arr.size == 0:
        raise ParameterError(f"{what} = {_brief(value)} has shape {arr.shape}; allowed: "
                             f"{kind}, not empty [{unit}]")
    for x in arr.flat:
        real(what, float(x), unit, rule, magnitude)
    return arr


def state_values(values, names, infinite: bool = False) -> list:
    """Each of ``values`` (scalars or arrays) as a float64 array, finite (``infinite``: NaN
    refused, +-inf allowed); ``names[i]`` and its unit name the first bad one (``("alpha1
    [rad]", ...)``) in a :class:`ParameterError`: a NaN or a string among the rotations would
    give NaN forces, or a numpy error."""
    import numpy as np

    out = []
    for value, label in zip(values, names, strict=True):
        name, _, unit = label.partition(" [")
        arr = float_array(value)
        if arr is None:
            raise ParameterError(f"{name} = {_brief(value)} is not a real number or an array "
                                 f"of them; allowed: finite numbers [{unit}")
        if np.any(np.isnan(arr)) or not (infinite or np.all(np.isfinite(arr))):
            raise ParameterError(f"{name} = {_brief(value)} is not "
                                 + ("a number" if infinite else "finite") + "; allowed: "
                                 + ("numbers, +-inf included" if infinite else "finite numbers")
                                 + f" [{unit}")
        out.append(arr)
    return out


def items(value) -> tuple | None:
    """The items of an iterable (a list, a tuple, an array, a set, a generator...) as a tuple;
    None for a str, bytes or what is not iterable (a number, a 0-d array)."""
    if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
        return None
    try:
        return tuple(value)
    except TypeError:  # a 0-d array
        return None


def number_like(value, rule: str = "any") -> bool:
    """Whether ``value`` can enter a formula as a number: a finite float, int or array of them
    following ``rule`` (of :data:`RULES`), or another type of number (the double-double
    numbers of :mod:`reut.stability`); never None, a string, a bool or a complex number."""
    if type(value) is float:  # the common case, at once
        return math.isfinite(value) and _ok(rule, value)
    if value is None or isinstance(value, str | bytes | bool | complex | dict | set) \
            or _is_numpy_bool(value) or type(value).__name__.startswith("complex"):
        return False
    import numpy as np

    arr = float_array(value)
    if arr is None:  # a non-numeric array or list is no number; another object may be
        return not isinstance(value, np.ndarray | list | tuple) and hasattr(value, "__mul__")
    if not np.all(np.isfinite(arr)):
        return False
    lo, hi = (float(arr.min()), float(arr.max())) if arr.size else (0.0, 0.0)
    return arr.size == 0 or (_ok(rule, lo) and _ok(rule, hi) and (rule != "nonzero"
                                                                  or bool(np.all(arr != 0))))


def float_array(value):
    """``value`` as a float64 array when it is an array (or scalar) of real numbers -- not a
    string, a set, a dict, None, booleans or complex numbers -- else None."""
    import numpy as np

    if isinstance(value, str | bytes | dict | set | frozenset) or value is None:
        return None
    try:
        raw = np.asarray(value)
        if raw.dtype.kind not in "iuf" or raw.dtype == bool:
            return None
        return np.asarray(raw, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return None


def _brief(value) -> str:
    """``repr(value)`` on one line (an array's rows joined), cut to :data:`SHOWN` characters."""
    try:
        text = repr(value)
    except ValueError:  # an int beyond Python's 4300-digit limit for str(), or holding one
        return ("an integer of more than 4300 digits" if isinstance(value, int)
                else f"a {type(value).__name__} holding an integer of more than 4300 digits")
    if "\n" in text:  # a repr never writes a string's newline raw: rows of an array
        text = re.sub(r"\s*\n\s*", " ", text)
    return text if len(text) <= SHOWN else text[:SHOWN] + f"... ({len(text)} characters)"


#: True while a ``reut`` command runs (set by :func:`reut.cli.main` around the command): a
#: message that refers to another input then names the command's option (``--samples N``),
#: else the Python keyword (``samples=N``). See :func:`worded`.
COMMAND_LINE: contextvars.ContextVar[bool] = contextvars.ContextVar("reut_command_line",
                                                                    default=False)


def worded(keyword: str, option: str) -> str:
    """``keyword`` in a message of the Python API, ``option`` while a command runs.

    For a message that refers to an input by name: ``worded("samples=N", "--samples N")``.
    A message that only starts with its input (``t_end = -1 s ...``) needs none: the command
    line puts the option there (``reut.cli._as_option``).
    """
    return option if COMMAND_LINE.get() else keyword


def read_only_fields(obj) -> None:
    """Make the array fields of the frozen dataclass ``obj`` read-only views (and the arrays
    held in its dict fields), so that a result cannot be changed in place after its checks;
    the arrays the caller passed in stay writable (a view, not the array itself, is frozen)."""
    import dataclasses

    import numpy as np

    def frozen(value):
        if isinstance(value, np.ndarray):  # (a broadcast array warns when its flag is read)
            value = value.view()
            value.flags.writeable = False
        return value

    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            object.__setattr__(obj, f.name, frozen(value))
        elif isinstance(value, dict) and any(isinstance(v, np.ndarray) for v in value.values()):
            object.__setattr__(obj, f.name, {k: frozen(v) for k, v in value.items()})

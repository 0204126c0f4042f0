"""Exceptions raised by :mod:`reut`.

Every error a user can cause derives from :class:`ReutError`; the subclasses also derive from
the matching builtin (python-control style), so ``except ValueError`` keeps working. Messages
name the input, its value and what is allowed; the command line turns any :class:`ReutError`
into one line on stderr and exit status 2.
"""

from __future__ import annotations

__all__ = [
    "ReutError",
    "ParameterError",
    "UnknownKeyError",
    "SingularMassError",
    "IntegrationError",
    "ConvergenceError",
    "FitRejectedError",
    "LightDampingError",
    "WorkerError",
]


class ReutError(Exception):
    """Base class of every error raised on purpose by :mod:`reut`."""


class ParameterError(ReutError, ValueError):
    """An input (a parameter, a load, an option) is outside its allowed range."""


class SingularMassError(ParameterError):
    """A structure's mass matrix is singular to double precision: no mass moves one of its
    degrees of freedom, or its masses span too many orders of magnitude. A ParameterError,
    raised by :class:`reut.Chain` so that a caller (a Column converted to its chain) can name
    the parameters in its own terms."""


class UnknownKeyError(ParameterError, KeyError):
    """A name looked up in a table of reut's is not in it (a ParameterError, and a KeyError
    as such a lookup raised before)."""

    __str__ = Exception.__str__  # the message as written, not quoted as a KeyError's key


class IntegrationError(ReutError, RuntimeError):
    """A time integration failed: step-size collapse, non-finite state, too many steps."""


class ConvergenceError(ReutError, RuntimeError):
    """A root finder found no bracket or did not converge."""


class FitRejectedError(ConvergenceError):
    """An identification's fit converged but its acceptance criteria reject it: the data are
    not what the method identifies (a record that is not a free decay, or too short to
    judge). A verdict on the data, not a numerical failure; a ConvergenceError still, for the
    callers that catch those."""


class NoFlutterError(ConvergenceError):
    """No flutter of a nonconservative load in the searched range of loads: ``P_max`` [N], the
    range's top, and ``c`` [N m s/rad], the viscosity ``c1`` of a sweep
    (:func:`reut.ziegler_paradox`) at which none was found (None for a single column). Heavy
    damping pushes the flutter load up; a verdict on the range, a ConvergenceError still."""

    def __init__(self, message: str, P_max: float, c: float | None = None):
        super().__init__(message)
        self.P_max, self.c = P_max, c


class LightDampingError(ConvergenceError):
    """The damping is too light for the regime rule: a complex pair grows, ``Re s > 0``
    resolved above rounding, yet below the rule's ``1e-9 |s|``, so the rule would call the
    chain stable where it flutters (and misplace the flutter load)."""


class WorkerError(ReutError, RuntimeError):
    """A worker process of a sweep ended abruptly: killed by a signal (SIGKILL, the
    out-of-memory killer), or, for a sweep started by a script, by the script itself, which
    the workers import (a call not under ``if __name__ == "__main__":``). The points finished
    are kept in the sweep's store."""

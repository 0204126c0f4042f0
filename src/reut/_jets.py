"""Truncated Taylor arithmetic: the vector field of :mod:`reut._physics` expanded to third order.

Why hand-written: the first Lyapunov coefficient of a Hopf point (:mod:`reut.cycles`) needs
the second and third derivatives of the vector field along complex directions, exactly enough
to decide the sign of a small number. Finite differences of third order lose most of the
digits; sympy would need the equations written again symbolically; jax is a heavy dependency
for one use. A *jet* ``c0 + c1 t + c2 t^2 + c3 t^3`` carried through the physics as it is
written (the functions of :mod:`reut._physics` run as plain Python with :class:`_Shim` as
``math`` and ``numpy``, as :mod:`reut._codegen` runs them on tracers) gives the Taylor
coefficients of ``f(x0 + t u)`` to rounding, for real ``x0`` and complex ``u``.

Comparisons (``max``, ``min``, ``abs``, the friction law's clipping, pivots) look at the real
part of the constant term: the expansion is that of the branch the point ``x0`` lies on, exact
where the field is smooth there.
"""

from __future__ import annotations

import math

import numpy as np

from . import _physics

#: Order of the expansion (coefficients of t^0 .. t^ORDER are kept).
ORDER = 3


class Jet:
    """A truncated power series ``sum_k c[k] t^k``, ``k <= ORDER``, complex coefficients."""

    __slots__ = ("c",)

    def __init__(self, c) -> None:
        self.c = np.asarray(c, dtype=complex)

    @staticmethod
    def constant(x) -> Jet:
        c = np.zeros(ORDER + 1, dtype=complex)
        c[0] = x
        return Jet(c)

    @property
    def real0(self) -> float:
        return float(self.c[0].real)

    # -- arithmetic --------------------------------------------------------------------------------
    def _other(self, x) -> Jet:
        return x if isinstance(x, Jet) else Jet.constant(x)

    def __add__(self, x):
        return Jet(self.c + self._other(x).c)

    __radd__ = __add__

    def __sub__(self, x):
        return Jet(self.c - self._other(x).c)

    def __rsub__(self, x):
        return Jet(self._other(x).c - self.c)

    def __neg__(self):
        return Jet(-self.c)

    def __pos__(self):
        return self

    def __mul__(self, x):
        if not isinstance(x, Jet):
            return Jet(self.c * x)
        a, b = self.c, x.c
        return Jet([sum(a[i] * b[k - i] for i in range(k + 1)) for k in range(ORDER + 1)])

    __rmul__ = __mul__

    def __truediv__(self, x):
        if not isinstance(x, Jet):
            return Jet(self.c / x)
        a, b = self.c, x.c
        q = np.zeros(ORDER + 1, dtype=complex)
        for k in range(ORDER + 1):
            q[k] = (a[k] - sum(b[i] * q[k - i] for i in range(1, k + 1))) / b[0]
        return Jet(q)

    def __rtruediv__(self, x):
        return self._other(x) / self

    def __pow__(self, k):
        if not (isinstance(k, int) and k >= 0):
            return exp(k * log(self))
        out = Jet.constant(1.0)
        for _ in range(k):
            out = out * self
        return out

    def __abs__(self):
        if self.real0 == 0.0:
            raise ValueError("abs() of a jet at 0: the field is not smooth at the point")
        return self if self.real0 > 0 else -self

    # comparisons: the branch of the point itself
    def __lt__(self, x):
        return self.real0 < _real0(x)

    def __le__(self, x):
        return self.real0 <= _real0(x)

    def __gt__(self, x):
        return self.real0 > _real0(x)

    def __ge__(self, x):
        return self.real0 >= _real0(x)

    def __eq__(self, x):
        return isinstance(x, int | float | Jet) and self.real0 == _real0(x)

    __hash__ = None


def _real0(x) -> float:
    return x.real0 if isinstance(x, Jet) else float(x)


def sin_cos(a: Jet) -> tuple[Jet, Jet]:
    """``(sin a, cos a)`` by the recurrences ``k s_k = sum_j j a_j c_(k-j)``, ``k c_k = -sum_j
    j a_j s_(k-j)``."""
    x = a.c
    s = np.zeros(ORDER + 1, dtype=complex)
    c = np.zeros(ORDER + 1, dtype=complex)
    s[0], c[0] = np.sin(x[0]), np.cos(x[0])
    for k in range(1, ORDER + 1):
        s[k] = sum(j * x[j] * c[k - j] for j in range(1, k + 1)) / k
        c[k] = -sum(j * x[j] * s[k - j] for j in range(1, k + 1)) / k
    return Jet(s), Jet(c)


def exp(a: Jet) -> Jet:
    x = a.c
    e = np.zeros(ORDER + 1, dtype=complex)
    e[0] = np.exp(x[0])
    for k in range(1, ORDER + 1):
        e[k] = sum(j * x[j] * e[k - j] for j in range(1, k + 1)) / k
    return Jet(e)


def log(a: Jet) -> Jet:
    x = a.c
    g = np.zeros(ORDER + 1, dtype=complex)
    g[0] = np.log(x[0])
    for k in range(1, ORDER + 1):
        g[k] = (x[k] - sum(j * g[j] * x[k - j] for j in range(1, k)) / k) / x[0]
    return Jet(g)


def sqrt(a: Jet) -> Jet:
    x = a.c
    r = np.zeros(ORDER + 1, dtype=complex)
    r[0] = np.sqrt(x[0])
    for k in range(1, ORDER + 1):
        r[k] = (x[k] - sum(r[j] * r[k - j] for j in range(1, k))) / (2 * r[0])
    return Jet(r)


class _Shim:
    """Stands for ``math`` and ``numpy`` in the physics run on jets."""

    @staticmethod
    def sin(x):
        return sin_cos(x)[0] if isinstance(x, Jet) else math.sin(x)

    @staticmethod
    def cos(x):
        return sin_cos(x)[1] if isinstance(x, Jet) else math.cos(x)

    @staticmethod
    def tan(x):
        if not isinstance(x, Jet):
            return math.tan(x)
        s, c = sin_cos(x)
        return s / c

    @staticmethod
    def exp(x):
        return exp(x) if isinstance(x, Jet) else math.exp(x)

    @staticmethod
    def tanh(x):
        if not isinstance(x, Jet):
            return math.tanh(x)
        e = exp(2.0 * x)
        return (e - 1.0) / (e + 1.0)

    @staticmethod
    def sqrt(x):
        return sqrt(x) if isinstance(x, Jet) else math.sqrt(x)

    @staticmethod
    def abs(x):
        return abs(x)

    @staticmethod
    def empty(k):
        return [0.0] * int(k)

    @staticmethod
    def minimum(a, b):
        return a if _real0(a) <= _real0(b) else b

    @staticmethod
    def maximum(a, b):
        return a if _real0(a) >= _real0(b) else b

    @staticmethod
    def sign(x):
        v = _real0(x)
        return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


def _jet_physics():
    """Copies of the functions of :mod:`reut._physics` that see :class:`_Shim` as np and math
    (and as the builtins ``max``, ``min`` that the physics calls on values)."""
    from ._codegen import physics_with

    return physics_with(_Shim, max=_Shim.maximum, min=_Shim.minimum)


_PHYSICS = None


def taylor(p, x0, u) -> np.ndarray:
    """Taylor coefficients of ``f(x0 + t u)`` to ``t^ORDER``: shape ``(ORDER + 1, 2N)``.

    Parameters
    ----------
    p : ndarray
        Parameter vector (:func:`reut.system.pack`).
    x0 : array_like
        The point, real, shape (2N,).
    u : array_like
        The direction, complex, shape (2N,).

    Returns
    -------
    ndarray of complex
        Row ``k`` holds the coefficients of ``t^k``: ``f(x0)``, ``J u``, ``B(u, u) / 2``,
        ``C(u, u, u) / 6``.
    """
    global _PHYSICS
    if _PHYSICS is None:
        _PHYSICS = _jet_physics()
    n2 = len(x0)
    y = []
    for i in range(n2):
        c = np.zeros(ORDER + 1, dtype=complex)
        c[0] = float(x0[i])
        c[1] = u[i]
        y.append(Jet(c))
    f = [0.0] * n2
    ws = [0.0] * _physics.workspace_size(int(p[0]))
    _PHYSICS["rhs"](np.asarray(p, dtype=float), y, f, ws)
    out = np.zeros((ORDER + 1, n2), dtype=complex)
    for i, v in enumerate(f):
        out[:, i] = v.c if isinstance(v, Jet) else [v, 0, 0, 0]
    return out

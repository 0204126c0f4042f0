"""Specialised compiled kernels, generated from :mod:`reut._physics` by tracing.

Why. The vector field of :mod:`reut._physics` is written once, for any N, with loops over the
links and scratch arrays. Compiled as it is, it costs about 150 ns per evaluation for the
two-link column, against about 35 ns for straight-line code on scalars (the compiler must
assume that every store into the scratch arrays may change the state it reads next, so it
reloads, cannot share the sines between the friction law and the forces, and cannot keep the
state in registers). For small N the difference is the whole cost of a friction run.

How. For a given number of links, load code and friction law (the entries of the parameter
vector that steer the control flow), :func:`trace_rhs` runs :func:`reut._physics.rhs` as plain
Python on *tracer* values: every arithmetic operation and every call of ``sin``, ``cos``, ...
on a state or parameter entry records one line of straight-line code, in the order Python
evaluates it, and the scratch arrays become Python lists of those values. The recorded program
therefore performs exactly the operations of the generic kernel, in the same order, so that it
gives bit-identical results; it is only free of loops, branches on N and memory traffic (and of
the second sine of each pair of links, ``sin(b - a) = 0 - sin(a - b)``, the same bits). The
program is written, together with the integrator's driver (the source of
:mod:`reut._kernels`, with its vector field replaced), to a module file in a cache folder and
imported, so that numba's on-disk cache serves it in later processes. Nothing is written by
hand twice: the physics comes from :mod:`reut._physics`, the driver from :mod:`reut._kernels`.
Generating the text takes about 0.15 s a kind (each command, each sweep worker, the sweeps'
fork server paid it): an index entry in the cache folder, named by a digest of the package's
sources, names each kind's module, which later processes import without generating it.

A specialised kernel is made for N <= :data:`MAX_LINKS` (above, the work of the linear algebra
dominates and the generic kernel is used). The cache folder is ``$REUT_CACHE_DIR``, else
``~/.cache/reut``, else a folder in the system's temporary directory; when none can be written
the generic kernel is used.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import os
import re
import sys
import tempfile
from pathlib import Path

from . import _physics

__all__ = ["MAX_LINKS", "trace_rhs", "trace_jacobian", "trace_observables",
           "specialised_kernels"]

#: Largest number of links given a specialised kernel.
MAX_LINKS = 4
_STEERING = (0, 1, 8)  # N, load code, friction law: entries that steer the control flow


class _Tape:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.count = 0
        self.differences: dict[str, tuple[str, str]] = {}  # name of a - b -> (a, b)
        self.sines: dict[tuple[str, str], _V] = {}  # (a, b) -> sin(a - b)
        self.calls: dict[str, _V] | None = None  # call -> its value, where calls are shared

    def new(self, expr: str) -> _V:
        name = f"t{self.count}"
        self.count += 1
        self.lines.append(f"    {name} = {expr}")
        return _V(self, name)


def _arg(x) -> str:
    if isinstance(x, _V):
        return x.name
    if isinstance(x, bool):
        return "1.0" if x else "0.0"
    return repr(float(x))


class _V:
    """A traced float: operations on it append lines of code to its tape."""

    __slots__ = ("tape", "name")

    def __init__(self, tape: _Tape, name: str) -> None:
        self.tape, self.name = tape, name

    def _bin(self, op, other, reverse=False):
        a, b = (_arg(other), self.name) if reverse else (self.name, _arg(other))
        out = self.tape.new(f"{a} {op} {b}")
        if op == "-":
            self.tape.differences[out.name] = (a, b)
        return out

    def __add__(self, o):
        return self._bin("+", o)

    def __radd__(self, o):
        return self._bin("+", o, True)

    def __sub__(self, o):
        return self._bin("-", o)

    def __rsub__(self, o):
        return self._bin("-", o, True)

    def __mul__(self, o):
        return self._bin("*", o)

    def __rmul__(self, o):
        return self._bin("*", o, True)

    def __truediv__(self, o):
        return self._bin("/", o)

    def __rtruediv__(self, o):
        return self._bin("/", o, True)

    def __pow__(self, k):
        return self._bin("**", k)

    def __neg__(self):
        return self.tape.new(f"-{self.name}")

    def __abs__(self):
        return self.tape.new(f"abs({self.name})")

    def __ge__(self, o):
        return self.tape.new(f"1.0 if {self.name} >= {_arg(o)} else 0.0")

    def __bool__(self):  # pragma: no cover - a branch on a traced value cannot be traced
        raise TypeError("the vector field branches on a state-dependent value")


def _call(fn: str, *args):
    tape = next(a.tape for a in args if isinstance(a, _V))
    expr = f"{fn}({', '.join(_arg(a) for a in args)})"
    if tape.calls is None:
        return tape.new(expr)
    if expr not in tape.calls:  # a pure function of the same values: one call, one value
        tape.calls[expr] = tape.new(expr)
    return tape.calls[expr]


class _Shim:
    """Stands for ``math`` and ``numpy`` in the traced functions."""

    @staticmethod
    def _f(name):
        def f(*args):
            if not any(isinstance(a, _V) for a in args):
                return getattr(math, name)(*args)
            return _call(f"math.{name}", *args)
        return f

    cos, tan, exp, tanh, sqrt = (_f.__func__("cos"), _f.__func__("tan"), _f.__func__("exp"),
                                 _f.__func__("tanh"), _f.__func__("sqrt"))

    @staticmethod
    def sin(x):
        """``sin``, with ``sin(b - a)`` written ``0 - sin(a - b)`` when that one is on the tape
        (the centripetal terms of a pair of links): the same number, signed zeros included,
        since IEEE subtraction is antisymmetric and the C library's ``sin`` odd, which the
        test of the generated kernels against the generic one checks bit for bit."""
        if not isinstance(x, _V):
            return math.sin(x)
        pair = x.tape.differences.get(x.name)
        if pair is not None:
            a, b = pair
            if (b, a) in x.tape.sines:  # 0 - s, not -s: sin(+0) is +0 when a = b
                return 0.0 - x.tape.sines[(b, a)]
        out = _call("math.sin", x)
        if pair is not None:
            x.tape.sines[pair] = out
        return out

    @staticmethod
    def abs(x):
        return abs(x)

    @staticmethod
    def empty(k):  # scratch arrays become lists of traced values
        return [None] * int(k)

    @staticmethod
    def minimum(a, b):
        return _call("min", a, b) if isinstance(a, _V) or isinstance(b, _V) else min(a, b)

    @staticmethod
    def maximum(a, b):
        return _call("max", a, b) if isinstance(a, _V) or isinstance(b, _V) else max(a, b)

    @staticmethod
    def sign(x):
        if not isinstance(x, _V):
            return math.copysign(1.0, x) if x != 0 else 0.0
        return x.tape.new(f"1.0 if {x.name} > 0.0 else (-1.0 if {x.name} < 0.0 else 0.0)")


class _Params:
    def __init__(self, tape, p) -> None:
        self.tape, self.p = tape, p

    def __getitem__(self, k):
        if k in _STEERING:
            return self.p[k]
        return _V(self.tape, f"p[{k}]")


def physics_with(shim, **builtins) -> dict:
    """Copies of the functions of :mod:`reut._physics` that see ``shim`` as ``np`` and
    ``math`` (and ``builtins``, e.g. ``max``, in place of Python's): the physics as written,
    run on other numbers (tracers here, Taylor jets in :mod:`reut._jets`)."""
    env = dict(vars(_physics))
    env["np"] = env["math"] = shim
    env.update(builtins)
    out = {}
    for name, fn in vars(_physics).items():
        if inspect.isfunction(fn) and fn.__module__ == _physics.__name__:
            out[name] = type(fn)(fn.__code__, env, name, fn.__defaults__)
    env.update(out)
    return out


def _traced_physics():
    """Copies of the functions of :mod:`reut._physics` that see :class:`_Shim` as np and math."""
    return physics_with(_Shim)


def _trace_array_function(p, physics_name: str, def_name: str, out: str, size: int,
                          what: str) -> str:
    """Source of ``def_name(p, y, out, ws)``: the :mod:`reut._physics` function
    ``physics_name`` traced for ``p``'s N, load and law, writing ``size`` values to ``out``."""
    n = int(p[0])
    tape = _Tape()
    ys = [_V(tape, f"y{i}") for i in range(2 * n)]
    values = [None] * size
    ws = [None] * _physics.workspace_size(n)
    _traced_physics()[physics_name](_Params(tape, p), ys, values, ws)
    head = [f"def {def_name}(p, y, {out}, ws):",
            f'    """{what} for N = {n}, load code {int(p[1])}, law {int(p[8])}."""']
    head += [f"    y{i} = y[{i}]" for i in range(2 * n)]
    tail = [f"    {out}[{i}] = {_arg(v)}" for i, v in enumerate(values)]
    return "\n".join(head + tape.lines + tail) + "\n"


def trace_rhs(p) -> str:
    """Source of ``rhs_special(p, y, f, ws)``: :func:`reut._physics.rhs` for ``p``'s N, load, law.

    The source reads the parameters from ``p`` at run time; only N, the load code and the
    friction law are fixed.
    """
    n = int(p[0])
    return _trace_array_function(p, "rhs", "rhs_special", "f", 2 * n, "The vector field")


def trace_jacobian(p) -> str:
    """Source of ``jacobian_special(p, y, jac, ws)``: :func:`reut._physics.jacobian` traced for
    ``p``'s N, load and law, as :func:`trace_rhs`."""
    n = int(p[0])
    return _trace_array_function(p, "jacobian", "jacobian_special", "jac", 4 * n * n,
                                 "The Jacobian")


def trace_rhs_jacobian(p) -> str:
    """Source of ``rhs_jacobian_special(p, y, f, jac, ws)``: :func:`reut._physics.rhs_jacobian`
    traced on one tape, so that the field and its Jacobian share every call of a pure function
    of the same values (the sines and cosines); the same numbers as :func:`trace_rhs` and
    :func:`trace_jacobian` (tested)."""
    n = int(p[0])
    tape = _Tape()
    ys = [_V(tape, f"y{i}") for i in range(2 * n)]
    f, jac = [None] * (2 * n), [None] * (4 * n * n)
    _traced_physics()["rhs_jacobian"](_Params(tape, p), ys, f, jac,
                                      [None] * _physics.workspace_size(n))
    head = ["def rhs_jacobian_special(p, y, f, jac, ws):",
            f'    """The vector field and its Jacobian for N = {n}, load code {int(p[1])}, law '
            f'{int(p[8])}."""']
    head += [f"    y{i} = y[{i}]" for i in range(2 * n)]
    tail = ([f"    f[{i}] = {_arg(v)}" for i, v in enumerate(f)]
            + [f"    jac[{i}] = {_arg(v)}" for i, v in enumerate(jac)])
    return "\n".join(head + tape.lines + tail) + "\n"


def trace_contact(p, jacobian: bool) -> str:
    """Source of the driver's functions of an accepted step's end (:mod:`reut._kernels`):
    ``contact_and_speed(p, y)`` (``jacobian`` False) or ``rhs_jacobian_contact(p, y, f, jac,
    ws)`` (True: :func:`reut._physics.rhs_jacobian` first), each returning the contact
    distance and the sliding speed, :func:`reut._physics.contact_distance` and
    :func:`reut._physics.sliding_speed` traced on the same tape, so that the compiler
    computes each sine of the state once for all of them (the same operations as the generic
    driver's, in its order: the same numbers)."""
    n = int(p[0])
    tape = _Tape()
    ys = [_V(tape, f"y{i}") for i in range(2 * n)]
    phys = _traced_physics()
    pp = _Params(tape, p)
    f, jac = [None] * (2 * n), [None] * (4 * n * n)
    if jacobian:
        phys["rhs_jacobian"](pp, ys, f, jac, [None] * _physics.workspace_size(n))
    c = phys["contact_distance"](pp, ys)
    speed = phys["sliding_speed"](pp, ys, ys, pp[6], n)
    name, args = (("rhs_jacobian_contact", "p, y, f, jac, ws") if jacobian else
                  ("contact_and_speed", "p, y"))
    head = [f"def {name}({args}):",
            f'    """reut._kernels.{name} for N = {n}, load code {int(p[1])}, law '
            f'{int(p[8])}, traced."""']
    head += [f"    y{i} = y[{i}]" for i in range(2 * n)]
    tail = ([f"    f[{i}] = {_arg(v)}" for i, v in enumerate(f)]
            + [f"    jac[{i}] = {_arg(v)}" for i, v in enumerate(jac)] if jacobian else [])
    return "\n".join(head + tape.lines + tail + [f"    return {_arg(c)}, {_arg(speed)}"]) + "\n"


def trace_observables(p, given: bool, only: tuple[str, ...] | None = None,
                      name: str = "observe_only") -> str:
    """Source of ``observe(p, y, count, out)`` (``given``: ``observe_given(p, y, count, P_in,
    out)``): :func:`reut.system.sample_values` traced for ``p``'s N, load and law, in a loop
    over the samples ``y[k]`` (the state at sample ``k``), writing the quantities of
    :data:`reut.system.SAMPLE_NAMES` to ``out[:, k]``; ``P_in[k]`` is the load's magnitude
    [N] where the integrator gives it (the exact Coulomb law), else it is
    :func:`reut._physics.load_value`. With ``only`` (names of SAMPLE_NAMES), the loop
    ``name(p, y, count, out)`` writes those alone, in that order, to ``out[:, k]``: the same
    operations, of which the compiler drops what they do not need (``("P", "v_rel")`` takes
    one sine a sample of the five, ``("head_y",)`` two: the sweeps' summaries,
    :func:`reut.simulate.summarise`).

    What :func:`reut.system.observables` computes with numpy, with the same operations in the
    same order, in one pass over the samples: about half the numpy time for a two-link run,
    the rest being the sines and cosines, each computed once per sample (the tape shares the
    calls of a function on the same values, as :func:`reut.system.observables` shares the
    sine of each array). The numbers are the same wherever numpy's transcendental functions
    round as the C library's: ``sin`` and ``cos`` (checked bit for bit by the tests); numpy's
    own vectorised ``exp``, ``tan`` and ``tanh`` (the ``stribeck`` and ``tanh`` laws, the
    contact load) may differ in the last bit."""
    from . import system

    n = int(p[0])
    m = 2 * n
    given = given and only is None  # a loop of some quantities is on the state alone
    tape = _Tape()
    tape.calls = {}
    ys = [_V(tape, f"y{i}") for i in range(m)]
    phys = _traced_physics()
    pp = _Params(tape, p)
    a, w = ys[:n], ys[n:]
    P = _V(tape, "P_k") if given else phys["load_value"](pp, a, w)
    values = system.sample_values(phys, pp, a, w, P, [None] * n)
    rows = list(enumerate(values))
    if only is not None:
        args = "p, y, count, out"
        rows = list(enumerate(values[system.SAMPLE_NAMES.index(k)] for k in only))
    else:
        name, args = (("observe_given", "p, y, count, P_in, out") if given else
                      ("observe", "p, y, count, out"))
    lines = [f"def {name}({args}):",
             f'    """reut.system.sample_values at each sample for N = {n}, load code '
             f'{int(p[1])}, law {int(p[8])} (see reut._codegen.trace_observables)."""',
             "    for k in range(count):"]
    lines += [f"        y{i} = y[k, {i}]" for i in range(m)]
    if given:
        lines.append("        P_k = P_in[k]")
    lines += ["    " + line for line in tape.lines]
    lines += [f"        out[{j}, k] = {_arg(v)}" for j, v in rows]
    return "\n".join(lines) + "\n"


def _substituted(src: str, pairs, where: str) -> str:
    """``src`` with each ``(old, new)`` of ``pairs`` replaced, in order; a RuntimeError if an
    ``old`` is not there (the source of ``where`` changed shape: never a kernel half-made)."""
    for old, new in pairs:
        if old not in src:  # pragma: no cover - a source changed shape
            raise RuntimeError(f"reut._codegen: {old.strip()!r} not found in the {where}")
        src = src.replace(old, new)
    return src


def _ros_tableaus():
    """The Rosenbrock methods given a straight-line step: ``(tag, tableau)`` of RODAS4 and
    Rodas5P (:mod:`reut._kernels`); the tag is what :meth:`reut.integrate.Rosenbrock.
    driver_arguments` passes for a method with exactly these coefficients."""
    from . import _kernels

    return ((1, _kernels.RODAS4), (2, _kernels.RODAS5P))


def rosenbrock_tag(coefficients) -> int:
    """The tag of a Rosenbrock tableau with a straight-line step (1 RODAS4, 2 Rodas5P), 0 for
    any other: a method is matched by all its coefficients, never by its shape alone."""
    import numpy as np

    for tag, known in _ros_tableaus():
        if len(coefficients) == len(known) and all(
                np.array_equal(np.asarray(x), np.asarray(y))
                for x, y in zip(coefficients, known, strict=True)):
            return tag
    return 0


def _ros_step_lines(p, tag: int, tableau) -> str:
    """Source of ``ros_step_t{tag}``: one step of the Rosenbrock method ``tableau`` for N <= 2
    in straight-line code.

    The same step as :func:`reut._kernels.ros_step`, with the linear algebra specialised to
    the structure of the Jacobian of a second-order system, ``J = [[0, I], [J21, J22]]``: with
    ``k = 1/(gamma h)``, ``(k I - J) x = b`` is ``(k I - J22 - J21 / k) x2 = b2 + J21 b1 / k``,
    ``x1 = (b1 + x2) / k``, an N x N solve (Cramer's rule for N = 2) instead of a 2N x 2N
    factorisation with pivoting. A singular matrix gives a non-finite error, which the
    controller rejects. The vector field of each stage is :func:`reut._physics.rhs` traced in
    line, so that the whole step keeps its values in registers.

    The method's coefficients are written into the code as numbers, so that the sums skip
    the zero coefficients and multiply by no unit one, and a sum that begins as an earlier
    one does (the stage arguments of a stiffly accurate method, ``a_(s,j) = a_(s-1,j)``, and
    its solution ``m_j = a_(s,j)``) continues from it: each term is the generic step's, added
    in its order, so that only the terms ``0 U_j`` are left out (the same numbers, but for
    the sign of a zero sum, and NaN in place of inf in a step that is rejected either way).
    """
    n = int(p[0])
    m = 2 * n
    a, mb, c, e, d, gamma, _ = tableau
    ns, nd = mb.size, d.shape[0]
    tape = _Tape()
    phys = _traced_physics()
    pp = _Params(tape, p)
    memo: dict = {}

    def arr(name, *idx):
        return _V(tape, f"{name}[{', '.join(str(i) for i in idx)}]")

    def combine(key, base, coefficients, terms):
        """``base + sum_j coefficients[j] terms[j]``, in order, zero terms left out; a prefix
        already summed (same ``key``, same coefficients) is taken from ``memo``."""
        acc = base
        for j, cj in enumerate(coefficients):
            cj = float(cj)
            if cj == 0.0:
                continue
            key = key + ((j, cj),)
            if key in memo:
                acc = memo[key]
                continue
            term = terms[j] if cj == 1.0 else cj * terms[j]
            acc = acc + term
            memo[key] = acc
        return acc

    y = [arr("y", i) for i in range(m)]
    f = [arr("f", i) for i in range(m)]
    h = _V(tape, "h")
    inv_h = 1.0 / h
    kk = inv_h / float(gamma)
    g = 1.0 / kk
    J21 = [[arr("jac", (n + i) * m + j) for j in range(n)] for i in range(n)]
    J22 = [[arr("jac", (n + i) * m + n + j) for j in range(n)] for i in range(n)]
    S = [[(kk if i == j else 0.0) - J22[i][j] - J21[i][j] * g for j in range(n)]
         for i in range(n)]
    if n == 1:
        inv = [[1.0 / S[0][0]]]
    else:
        idet = 1.0 / (S[0][0] * S[1][1] - S[0][1] * S[1][0])
        inv = [[S[1][1] * idet, -S[0][1] * idet], [-S[1][0] * idet, S[0][0] * idet]]
    U = []
    for st in range(ns):
        col = [[U[j][i] for j in range(st)] for i in range(m)]
        if st == 0:
            fs = f
        else:
            yt = [combine(("y", i), y[i], a[st, :st], col[i]) for i in range(m)]
            fs = [None] * m
            phys["rhs"](pp, yt, fs, [None] * _physics.workspace_size(n))
        ch = [float(c[st, j]) * inv_h if c[st, j] != 0.0 else 0.0 for j in range(st)]
        b = []
        for i in range(m):
            acc = fs[i]
            for j in range(st):
                if c[st, j] != 0.0:
                    acc = acc + ch[j] * U[j][i]
            b.append(acc)
        r = [b[n + i] + sum((J21[i][j] * b[j] for j in range(1, n)), J21[i][0] * b[0]) * g
             for i in range(n)]
        x2 = [sum((inv[i][j] * r[j] for j in range(1, n)), inv[i][0] * r[0]) for i in range(n)]
        x1 = [(b[i] + x2[i]) * g for i in range(n)]
        U.append(x1 + x2)
    lines = []
    err = None
    for i in range(m):
        col = [U[j][i] for j in range(ns)]
        yn = combine(("y", i), y[i], mb, col)
        ee = combine(("e", i), 0.0, e, col)
        D = [combine(("d", k, i), 0.0, d[k], col) for k in range(nd)]
        sc = _V(tape, "atol") + _Shim.maximum(abs(y[i]), abs(yn)) * _V(tape, "rtol")
        term = (ee / sc) * (ee / sc)
        err = term if err is None else err + term
        lines.append(f"    y_new[{i}] = {_arg(yn)}")
        q = [(yn - y[i] + D[0]) * inv_h] + [(D[k] - D[k - 1]) * inv_h for k in range(1, nd)]
        q.append(-D[nd - 1] * inv_h)
        lines += [f"    Q[{i}, {k}] = {_arg(v)}" for k, v in enumerate(q)]
    res = _Shim.sqrt(err / float(m))
    head = [f"def ros_step_t{tag}(p, y, f, h, jac, a, mb, c, e, d, gamma, W, piv, U, y_new, "
            "y_tmp, Q, ws, rtol, atol):",
            f'    """A {ns}-stage Rosenbrock step (tag {tag}) for N = {n}, load code {int(p[1])}, '
            f'law {int(p[8])} (see reut._codegen._ros_step_lines)."""']
    return "\n".join(head + tape.lines + lines + [f"    return {_arg(res)}"]) + "\n"


def _ros_drivers(n: int, driver: str) -> str:
    """The drivers ``integrate_t{tag}`` and ``integrate_batch_t{tag}`` of each method with a
    straight-line step (N <= 2): the source of ``integrate`` with the generic Rosenbrock step
    replaced by a direct call of ``ros_step_t{tag}``, and that of ``integrate_batch_lanes``
    (two runs in lockstep) with the two lanes' step ``ros_step2_t{tag}``
    (:func:`interleaved_step`).

    One driver per method, chosen in Python (:meth:`reut.integrate.CompiledMethod.driver`),
    instead of a branch on the tag inside one driver: numba keeps the reference counts of the
    arrays passed in every branch of a call site, and that branch cost the two-link friction
    run about a quarter of its time (11.8 ms against 8.9 ms for the 15 N run, the same
    steps and the same numbers)."""
    if n > 2:
        return ""
    head = "@njit(cache=True, error_model=\"numpy\", nogil=True)\n"
    single = driver[driver.index(head + "def integrate("):
                    driver.index(head + "def integrate_batch(")]
    start = driver.index(head + "def integrate_batch_lanes(")
    lanes = driver[start:driver.index("@njit", start + len(head))]
    out = []
    for tag, _ in _ros_tableaus():
        out.append(_substituted(single, (("err = ros_step(", f"err = ros_step_t{tag}("),
                                         ("def integrate(", f"def integrate_t{tag}(")),
                                "driver"))
        out.append(_substituted(unrolled_lanes(lanes), (("= ros_step2(", f"= ros_step2_t{tag}("),
                                        ("def integrate_batch_lanes(",
                                         f"def integrate_batch_t{tag}(")), "lanes driver"))
    return "\n\n".join(out)


#: The arrays of :func:`reut._kernels.integrate_batch_lanes` whose row ``L`` is lane ``L``'s.
_LANE_ROWS = ("PL", "Y", "F", "YN", "JAC", "QQ")
#: The arguments of the two lanes' straight-line step (:func:`interleaved_step`), lane by lane.
_LANE_STEP_ARGS = ("PL_0, Y_0, F_0, JAC_0, YN_0, QQ_0, h0, "
                   "PL_1, Y_1, F_1, JAC_1, YN_1, QQ_1, h1, rtol, atol")


def unrolled_lanes(src: str) -> str:
    """The source of :func:`reut._kernels.integrate_batch_lanes` with each of its loops over
    the lanes (``for L in range(LANES):`` in the main loop) written out once per lane: each
    lane's arrays allocated on their own (``Y_0`` for the row ``Y[0]``, ``x[L]`` written
    ``x[0]``) and the two lanes' step called on them (its straight-line form takes them one by
    one, :data:`_LANE_STEP_ARGS`). The same operations in the same order (the loops have no
    ``continue`` or ``break`` of their own), without numba's reference counts: of a row taken
    inside the loop, and of a row (a view) passed to a function compiled apart."""
    import re

    from ._kernels import LANES

    rows = "|".join(_LANE_ROWS)
    src = re.sub(r"ros_step2\(PL, Y, F, hh\[0\], hh\[1\], JAC, YN, QQ,[^)]*\)",
                 "ros_step2(" + _LANE_STEP_ARGS.replace("h0", "hh[0]").replace("h1", "hh[1]")
                 + ")", src)
    lines = src.split("\n")
    loop = "        for L in range(LANES):"
    out, i = [], 0
    while i < len(lines):
        ln = lines[i]
        alloc = re.match(rf"    ({rows}) = np\.zeros\(\(LANES, (.*)\)\)$", ln)
        if alloc:  # a lane's array of its own: no row of a shared one
            out += [f"    {alloc[1]}_{k} = np.zeros(({alloc[2]}))" for k in range(LANES)]
            i += 1
            continue
        if not ln.startswith(loop):
            out.append(ln)
            i += 1
            continue
        j = i + 1
        while j < len(lines) and (not lines[j].strip() or lines[j].startswith(" " * 12)):
            j += 1
        for k in range(LANES):
            for b in lines[i + 1:j]:
                b = re.sub(rf"\b({rows})\[L\]", rf"\1_{k}", b[4:])
                out.append(re.sub(r"\bL\b", str(k), b.replace("[L]", f"[{k}]")))
        i = j
    text = "\n".join(out)
    code = text.split('"""', 2)[-1]
    if re.search(r"\bL\b", code) or re.search(rf"\b({rows})\b(?!_)", code):
        raise RuntimeError("reut._codegen: a lane index or a shared row is left in the "
                           "unrolled lanes driver")  # pragma: no cover - a changed source
    return text


def interleaved_step(single: str, tag: int) -> str:
    """Source of ``ros_step2_t{tag}``, the two lanes' step of :func:`reut._kernels.
    integrate_batch_lanes`, from that of ``ros_step_t{tag}`` (:func:`_ros_step_lines`).

    Each lane's lines are the single step's, renamed to its arrays (``y[i]`` is ``Y_L[i]``,
    ``p[k]`` is ``PL_L[k]``, ``h`` is ``h{L}``, temporaries ``t{j}_{L}``), so that each
    lane computes the very numbers of the single step; the two lists are interleaved line by
    line, so that the compiler and the processor find the two independent chains of
    operations side by side. Returns ``(err0, err1)``."""
    import re

    lines = single.rstrip("\n").split("\n")
    body = "\n".join(ln for ln in lines[2:] if not ln.startswith("    return "))
    ret = next(ln for ln in lines if ln.startswith("    return "))[len("    return "):]
    rows = (("p", "PL"), ("y", "Y"), ("f", "F"), ("jac", "JAC"), ("y_new", "YN"), ("Q", "QQ"))

    def lane(text: str, k: int) -> str:  # on the whole text at once: one pass per pattern
        text = re.sub(r"\bt(\d+)\b", rf"t\1_{k}", text)
        for old, new in rows:
            text = re.sub(rf"\b{old}\[", f"{new}_{k}[", text)
        return re.sub(r"\bh\b", f"h{k}", text)

    mixed = [ln for pair in zip(lane(body, 0).split("\n"), lane(body, 1).split("\n"),
                                strict=True) for ln in pair]
    head = (f"def ros_step2_t{tag}({_LANE_STEP_ARGS}):\n"
            f'    """The steps of ros_step_t{tag} for two lanes, interleaved (see '
            'reut._codegen.interleaved_step)."""\n')
    return head + "\n".join(mixed) + f"\n    return {lane(ret, 0)}, {lane(ret, 1)}\n"


def _trace_coulomb(p) -> str:
    """Straight-line sources of the exact Coulomb law's physics for ``p``'s N (the modes of
    :mod:`reut.stickslip`): ``rhs_c`` (slip: :func:`reut._physics.rhs` with the Reut load at
    ``P = p[2]``; stick: with the constraint force), ``stick_force_c`` and
    ``project_stick_c``, each :mod:`reut._physics` traced as :func:`trace_rhs` does."""
    n = int(p[0])
    m = 2 * n
    phys = _traced_physics()
    out = []
    for name, code in (("rhs_slip", _physics.REUT), ("rhs_stick", _physics.STICK)):
        q = [float(x) for x in p]
        q[1] = float(code)
        out.append(trace_rhs(q).replace("def rhs_special(", f"def {name}("))
    for name in ("stick_force", "stick_margin", "project_stick"):
        tape = _Tape()
        ys = [_V(tape, f"y{i}") for i in range(m)]
        res = phys[name](_Params(tape, p), ys, [None] * m,
                         [None] * _physics.workspace_size(n))
        lines = [f"def {name}_c(p, y, f, ws):",
                 f'    """reut._physics.{name} for N = {n}, traced."""']
        lines += [f"    y{i} = y[{i}]" for i in range(m)] + tape.lines
        if name != "project_stick":
            lines.append(f"    return {_arg(res)}")
        else:  # the angular velocities, projected in place
            lines += [f"    y[{i}] = {_arg(ys[i])}" for i in range(n, m)]
        out.append("\n".join(lines) + "\n")
    out.append("def rhs_c(p, y, f, ws):\n"
               '    """The vector field of the current mode (p[1]: REUT slip, STICK stick)."""\n'
               f"    if int(p[1]) == {_physics.STICK}:\n"
               "        rhs_stick(p, y, f, ws)\n"
               "    else:\n"
               "        rhs_slip(p, y, f, ws)\n")
    # the stick's margin, force and projection in line: the compiler then shares the sines of
    # the same angles between them at one state (the exact Coulomb run's kernel 2.2 -> 1.9 ms);
    # the fields are not (in line in every stage they doubled the first compile)
    deco = '@njit(cache=True, error_model="numpy")\n'
    inline = '@njit(cache=True, inline="always", error_model="numpy")\n'
    return "\n\n".join((inline if "_c(p, y, f, ws)" in part.split("\n", 1)[0]
                          and not part.startswith("def rhs_c") else deco) + part
                         for part in out)


def _coulomb_source(p) -> str:
    """The exact Coulomb law's driver (:func:`reut._kernels.integrate_coulomb`) on the traced
    physics of :func:`_trace_coulomb`, its step (``rk_step``, ``_first_step``) under ``_c``
    names."""
    from . import _kernels

    n = int(p[0])
    kern = [inspect.getsource(getattr(_kernels, name).py_func) for name in
            ("rk_step", "_first_step", "_set_mode", "_mode_load", "_mode_margin", "_mode_end",
             "_stick_slope", "_mode_dip",
             "_mode_at_rest", "integrate_coulomb", "integrate_coulomb_batch")]
    src = _substituted("\n\n".join(kern), (
        ("_physics.rhs(", "rhs_c("), ("_physics.stick_force(", "stick_force_c("),
        ("_physics.stick_margin(", "stick_margin_c("),
        ("_physics.project_stick(", "project_stick_c("),
        ("rk_step(", "rk_step_c("), ("_first_step(", "_first_step_c("),
        ("    n = int(p[0])\n", f"    n = {n}\n"),
        ("    m = y.shape[0]\n", f"    m = {2 * n}\n")), "Coulomb driver")
    imports = ("from reut._kernels import SLIP_MINUS, SLIP_PLUS, STICK_MODE, _GRAZE, "
               "_REST_SPEED  # noqa: F401\n")
    return imports + "\n\n" + _trace_coulomb(p) + "\n\n" + src


def _cache_dirs():
    env = os.environ.get("REUT_CACHE_DIR")
    if env:
        yield Path(env)
    yield Path.home() / ".cache" / "reut"
    yield Path(tempfile.gettempdir()) / f"reut-{os.getuid() if hasattr(os, 'getuid') else 0}"


_MODULES: dict[tuple, object] = {}


def _driver_source(n: int) -> str:
    """The driver of :mod:`reut._kernels` calling ``rhs_special``, with N and 2N as constants.

    Constant sizes let the compiler unroll the loops over the state.
    """
    from . import _kernels

    names = ["rk_step", "_lu_factor", "_lu_solve", "_lu_solve_row", "ros_step", "propose_step",
             "_dense_coefficients", "_dense", "margin", "_search_point", "_search_update",
             "_event_time", "_first_step",
             "integrate",
             "_batch_outputs", "integrate_batch", "ros_step2", "_band_speed",
             "integrate_batch_lanes", "_variational_rhs", "variational_flow"]
    parts = [inspect.getsource(getattr(_kernels, name).py_func) for name in names]
    return _substituted("\n\n".join(parts), (
        ("_physics.rhs(", "rhs_special("), ("_physics.jacobian(", "jacobian_special("),
        ("_physics.rhs_jacobian(", "rhs_jacobian_special("),
        ("    n = int(p[0])\n", f"    n = {n}\n"), ("    n = int(Ps[0, 0])\n", f"    n = {n}\n"),
        ("    m = y.shape[0]\n", f"    m = {2 * n}\n"),
        ("    m = Q.shape[0]\n", f"    m = {2 * n}\n"),
        ("    for i in range(Q.shape[0]):\n", f"    for i in range({2 * n}):\n")), "driver")


#: The quantities of the loop ``observe_only`` of each kernel module: the load and the
#: sliding speed at the samples (:func:`reut.simulate.summarise`, which has the head's
#: transverse position from the loop ``observe_head``).
LOAD_SAMPLES = ("P", "v_rel")


def specialised_kernels(p):
    """The module with ``integrate`` and ``rhs_special`` for ``p``'s N, load and law (and
    the loops ``observe``, ``observe_given``, ``observe_only`` and ``observe_head`` of
    :func:`trace_observables`), or None.

    None when N > :data:`MAX_LINKS` or no cache folder can be written.

    The module's text is generated (about 0.15 s: the tracing and the drivers' sources) only
    when the cache folder has no index entry for this kind and these sources of ``reut``
    (:func:`_index_name`); an entry names the module file, which is imported when its text
    still has the digest in its name.
    """
    n, code, law = int(p[0]), int(p[1]), int(p[8])
    if n > MAX_LINKS:
        return None
    key = (n, code, law)
    if key in _MODULES:
        return _MODULES[key]
    module = _indexed(key)
    if module is not None:
        _MODULES[key] = module
        return module
    body = (trace_rhs(p) + "\n\n" + '@njit(cache=True, error_model="numpy")\n'
            + trace_jacobian(p) + "\n\n" + '@njit(cache=True, error_model="numpy")\n'
            + trace_rhs_jacobian(p) + "\n\n" + '@njit(cache=True, error_model="numpy")\n'
            + trace_contact(p, True) + "\n\n"
            + '@njit(cache=True, inline="always", error_model="numpy")\n'
            + trace_contact(p, False))
    if n <= 2:
        for tag, tableau in _ros_tableaus():
            step = _ros_step_lines(p, tag, tableau)
            body += ('\n\n@njit(cache=True, error_model="numpy")\n' + step
                     + '\n\n@njit(cache=True, error_model="numpy")\n'
                     + interleaved_step(step, tag))
    for given in (False, True):
        body += '\n\n@njit(cache=True, error_model="numpy")\n' + trace_observables(p, given)
    for only, name in ((LOAD_SAMPLES, "observe_only"), (("head_y",), "observe_head")):
        body += ('\n\n@njit(cache=True, error_model="numpy")\n'
                 + trace_observables(p, False, only, name))
    if code == _physics.FRICTION and law == _physics.COULOMB:
        body += "\n\n" + _coulomb_source(p)
    driver = _driver_source(n)
    text = (f'"""Generated by reut._codegen for N = {n}, load code {code}, law {law}: do not '
            'edit."""\n'
            "import math\n\nimport numpy as np\nfrom numba import njit\n\n"
            "from reut import _physics  # noqa: F401\n"
            "from reut._kernels import (ANGLE_LIMIT, COMPLETED, INTERRUPTED, MAX_STEPS,  # noqa\n"
            "    NON_FINITE, OFF_BLADE, STEP_TOO_SMALL, _MAX_FACTOR, _MIN_FACTOR, _SAFETY,\n"
            "    _A, _B, _E, LANES)\n\n\n"
            '@njit(cache=True, inline="always", error_model="numpy")\n' + body + "\n\n"
            + driver + "\n\n" + _ros_drivers(n, driver) + "\n")
    name = f"reut_kernel_n{n}_c{code}_l{law}_{_digest(text)}"
    for folder in _cache_dirs():
        if not _trusted(folder):
            continue
        try:
            path = folder / f"{name}.py"
            if not path.is_file() or path.read_text() != text:
                _replace(path, text)
            module = _imported(name, path)
        except OSError:
            continue
        try:  # the next process finds the module without generating its text
            _replace(folder / _index_name(key), name)
        except OSError:
            pass
        _MODULES[key] = module
        return module
    _MODULES[key] = None
    return None


def _digest(text: str) -> str:
    """The digest in a kernel module's name: of its text and the sources it was made from."""
    from . import _kernels

    return hashlib.sha256((text + inspect.getsource(_physics)
                           + inspect.getsource(_kernels)).encode()).hexdigest()[:16]


def _trusted(folder: Path) -> bool:
    """The cache folder, made if need be, when it is this user's and writable by no other:
    never import from another user's."""
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = folder.stat()
    except OSError:
        return False
    return not (hasattr(os, "getuid") and (st.st_uid != os.getuid() or st.st_mode & 0o022))


def _replace(path: Path, text: str) -> None:
    """Write ``path`` whole or not at all (a temporary file renamed over it)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _imported(name: str, path: Path):
    """Import the kernel module file ``path`` as ``name`` (its bytecode written again when
    the one in the cache is damaged, e.g. truncated)."""
    import py_compile

    pyc = importlib.util.cache_from_source(os.fspath(path))
    if not os.path.isfile(pyc):
        # its bytecode, written even where Python writes none (PYTHONDONTWRITEBYTECODE):
        # compiling the module's source took each process about 0.1 s
        py_compile.compile(os.fspath(path), doraise=False)
    for attempt in range(2):
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
            return module
        except (EOFError, ValueError, ImportError):  # a damaged .pyc ("marshal data too short")
            sys.modules.pop(name, None)
            if attempt:
                raise
            try:
                os.remove(pyc)
            except OSError:
                pass
            py_compile.compile(os.fspath(path), doraise=False)
    raise AssertionError("unreachable")  # pragma: no cover


def _sources_digest() -> str:
    """A digest of every module of the package and of Python's version (see
    :func:`_index_name`)."""
    h = hashlib.sha256(repr(tuple(sys.version_info[:2])).encode())
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


try:  # read when this module is imported, with the code this process runs: an edit of the
    _SOURCES = _sources_digest()  # sources afterwards cannot name its text in an entry
except OSError:  # pragma: no cover - sources not readable: no index, the text is generated
    _SOURCES = None

_MODULE_NAME = re.compile(r"reut_kernel_n(\d+)_c(\d+)_l(\d+)_[0-9a-f]{16}")


def _index_name(key: tuple) -> str:
    """The index entry of a kind ``(N, load code, law)`` for these sources of ``reut``: a
    file in the cache folder holding the name of its kernel module.

    Its name carries a digest of every module of the package (the generated text depends on
    :mod:`reut._physics`, :mod:`reut._kernels`, this module and what they use) and of
    Python's version, read when this module is imported, so that any change of them makes a
    new entry, whose first process generates the text again (and finds the same module when
    the text is the same). OSError when the sources could not be read."""
    if _SOURCES is None:
        raise OSError("reut's sources are not readable")
    n, code, law = key
    return f"reut_kernel_n{n}_c{code}_l{law}.{_SOURCES}.index"


def _indexed(key: tuple):
    """The kernel module of ``key`` named by its index entry (:func:`_index_name`) in the
    cache folder the text would be written to (the first trusted one), or None when there is
    no entry, or its module is missing, unreadable or not the text of its name's digest (then
    it is generated again)."""
    folder = next((f for f in _cache_dirs() if _trusted(f)), None)
    if folder is None:
        return None
    try:
        name = (folder / _index_name(key)).read_text().strip()
        kind = _MODULE_NAME.fullmatch(name)
        if kind is None or tuple(int(x) for x in kind.groups()) != tuple(key):
            return None
        path = folder / f"{name}.py"
        if name.rsplit("_", 1)[1] != _digest(path.read_text()):
            return None
        return _imported(name, path)
    except Exception:  # noqa: BLE001 - any damage (unreadable, stale bytecode): made again
        sys.modules.pop(locals().get("name", ""), None)
        return None

"""Time integrators behind one small interface.

An integrator turns a :class:`Problem` (flat parameter vector, load code, initial state, final
time, which events stop the run) and an output grid into a :class:`RawSolution` (states on the
grid, final state, why it stopped, counters). :func:`reut.simulate.simulate` only talks to this
interface, so that another method -- an implicit or Rosenbrock scheme with the analytic
Jacobian for the stiff friction band, or an event-driven stick-slip integrator -- is one new
:class:`Integrator` subclass registered in :data:`INTEGRATORS`, with no change to the callers.

Available:

``"dopri5"`` (:class:`DormandPrince45`)
    Explicit adaptive Dormand-Prince 5(4), compiled with numba; a clone of scipy's ``RK45``
    (see :mod:`reut._kernels` for why it is hand-written). Events are located on the
    4th-order dense output to machine precision in time (far below the 1e-6 s asked for), by
    Illinois' false position.
``"rk23"`` (:class:`BogackiShampine32`)
    Bogacki-Shampine 3(2), scipy's ``RK23``: the same compiled driver with another tableau.
``"rodas5p"`` (:class:`Rodas5P`), ``"rodas4"`` (:class:`Rodas4`)
    Rosenbrock methods with the model's analytic Jacobian on the same driver: steps set by
    accuracy, not stability, in the stiff friction band (Rodas5P is the default there).
The exact Coulomb law (``FrictionReut(law="coulomb")``) runs an explicit tableau on the
event-driven stick-slip driver (:func:`reut._kernels.integrate_coulomb`, :mod:`reut.stickslip`).

The seam is at the level of a step (in the spirit of scipy's ``OdeSolver`` and diffrax's
``AbstractSolver``): :class:`VectorField` is ``f(y)`` with its analytic Jacobian and the event
values; an :class:`ExplicitRungeKutta` is a tableau whose :meth:`~ExplicitRungeKutta.step`
takes one step and whose :meth:`~ExplicitRungeKutta.propose` is the step-size controller; the
compiled driver runs these same pieces (events as values located on the dense output, output
on a grid) and reports one status vocabulary, :data:`STATUSES`, which the
:class:`~reut.results.Trajectory` carries as its outcome.

``"scipy"``, ``"scipy-<method>"`` (:class:`ScipyIVP`)
    ``scipy.integrate.solve_ivp`` on the plain-Python right-hand side: a slow reference, and a
    way to try scipy's implicit methods (``"scipy-Radau"``, ``"scipy-BDF"``) today.

Compiled code is imported lazily: importing this module does not import numba (nor scipy).
"""

from __future__ import annotations

import _signal
import functools
import os
import signal
import socket
import threading
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._checks import worded
from .errors import ParameterError

__all__ = [
    "Problem",
    "RawSolution",
    "Integrator",
    "CompiledMethod",
    "ExplicitRungeKutta",
    "DormandPrince45",
    "BogackiShampine32",
    "Rosenbrock",
    "Rodas4",
    "Rodas5P",
    "Step",
    "VectorField",
    "ScipyIVP",
    "INTEGRATORS",
    "get_integrator",
    "check_coulomb_method",
    "method_name",
    "STATUSES",
    "CompilingWarning",
]

#: Why an integration stopped, by the kernels' status codes.
STATUSES: dict[int, str] = {
    0: "completed",
    1: "off_blade",
    2: "angle_limit",
    -1: "step_too_small",
    -2: "max_steps",
    -3: "non_finite",
    -4: "interrupted",
}


def _is_coulomb(p) -> bool:
    """Whether the parameter vector is the friction load with the exact Coulomb law."""
    from . import _physics

    return int(p[1]) == _physics.FRICTION and int(p[8]) == _physics.COULOMB


def method_name(integrator) -> str | None:
    """The name a user gives the integrator (``"scipy-<method>"`` for :class:`ScipyIVP`).

    Parameters
    ----------
    integrator : Integrator
        The integrator.

    Returns
    -------
    str or None
        Its name, None for an object without one.
    """
    name = getattr(integrator, "name", None)
    if name == "scipy":
        name = f"scipy-{getattr(integrator, 'scipy_method', '')}"
    return name


def check_coulomb_method(integrator) -> None:
    """Refuse an integrator other than an explicit Runge-Kutta method for the exact Coulomb law.

    Parameters
    ----------
    integrator : Integrator
        The integrator asked for.

    Raises
    ------
    ParameterError
        Naming the method and the allowed ones.
    """
    if isinstance(integrator, ExplicitRungeKutta):
        return
    allowed = ", ".join(k for k, v in INTEGRATORS.items() if issubclass(v, ExplicitRungeKutta))
    name = method_name(integrator)
    other = worded("FrictionReut(..., law='martins')", "--law martins")
    raise ParameterError(
        f"method = {name!r} cannot integrate the coulomb friction law: its modes (stick, "
        "slip+, slip-) are smooth and not stiff, and the stick-slip driver switches between "
        f"them with an explicit Runge-Kutta method; allowed: {allowed} (or a regularised law, "
        f"e.g. {other}, for the other methods)")


class _SignalWatch:
    """A daemon thread that turns an interrupt into the compiled kernels' stop flag.

    Python runs a signal's handler in the main thread between two bytecodes, never while the
    main thread is inside a compiled kernel. The kernel runs in the calling thread (a worker
    thread would cost a hand-over between cores: about 1 ms a call on the 2-core test machine,
    a fifth of a short run) and without the GIL; while it runs, ``signal.set_wakeup_fd`` points
    at a socket that this thread reads. On an interrupt -- SIGINT with Python's default
    handler (KeyboardInterrupt), or a signal whose handler is marked ``reut_interrupts``
    (reut's SIGTERM and SIGHUP, :mod:`reut.cli`) -- it sets the running kernel's ``stop``; the
    kernel returns within one step and, back in Python, the handler raises. Other signals do
    not stop the run: their handlers run when it ends (as for any long C call). Every byte is
    passed on to the wakeup descriptor set before (asyncio's, say), so that nothing else misses
    a signal. POSIX only (the descriptor is swapped with the signals blocked, so that no
    handler can run half-way through the swap); elsewhere :func:`_interruptible` runs the
    kernel in a worker thread.
    """

    def __init__(self) -> None:
        self.read, self.write = socket.socketpair()
        self.write.setblocking(False)
        self.lock = threading.Lock()
        self.stop = None  # the stop flag of the kernel running now, if any
        self.forward = -1  # the wakeup descriptor set before the kernel's
        self.installed = False  # whether ours is the wakeup descriptor now
        threading.Thread(target=self._watch, name="reut-signals", daemon=True).start()

    @staticmethod
    def interrupts(signum: int) -> bool:
        """Whether the handler of ``signum`` turns it into an interrupt (it will raise)."""
        try:
            handler = signal.getsignal(signum)
        except (ValueError, OSError):  # pragma: no cover - not a signal number
            return False
        return handler is signal.default_int_handler or getattr(handler, "reut_interrupts",
                                                                False)

    def _watch(self) -> None:
        while True:
            try:
                data = self.read.recv(64)
            except OSError:  # pragma: no cover - the socket closed at exit
                return
            if not data:  # pragma: no cover
                return
            with self.lock:
                if self.stop is not None and any(self.interrupts(b) for b in data):
                    self.stop[0] = 1
                if self.forward >= 0 and self.forward != self.write.fileno():
                    try:
                        os.write(self.forward, data)
                    except OSError:
                        pass


class _SignalsBlocked:
    """The process's signals held back while the wakeup descriptor is swapped (POSIX).

    Through ``_signal``, the C module behind :mod:`signal`: the public functions turn every
    signal of the masks they take and return into a ``Signals`` member, 0.16 ms for the two
    calls here (a tenth of an exact-Coulomb run); the C functions take and return the numbers.
    """

    _all: ClassVar[set | None] = None

    def __enter__(self):
        if _SignalsBlocked._all is None:
            _SignalsBlocked._all = _signal.valid_signals()
        self.mask = _signal.pthread_sigmask(signal.SIG_BLOCK, _SignalsBlocked._all)
        return self

    def __exit__(self, *exc):
        _signal.pthread_sigmask(signal.SIG_SETMASK, self.mask)
        return False


_WATCH: list = []
_WATCH_LOCK = threading.Lock()


def _forget_watch() -> None:
    """In a forked child: the watcher's socket came along, its thread did not. A child forked
    while a kernel ran gets the descriptor set before back (so that its signals never stop the
    parent's kernel)."""
    global _WATCH_LOCK
    if _WATCH:
        watch = _WATCH.pop()
        if watch.installed and threading.current_thread() is threading.main_thread():
            try:
                signal.set_wakeup_fd(watch.forward)
            except (ValueError, OSError):  # pragma: no cover
                pass
        for sock in (watch.read, watch.write):
            sock.close()
    _WATCH_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_watch)


def _interruptible(kernel, *args):
    """``kernel(*args, stop)`` so that Ctrl-C or SIGTERM stop it within one step
    (:class:`_SignalWatch`); the interrupt then goes on (a long run no longer ignores Ctrl-C).
    Outside the main thread, where Python delivers no signal, the kernel just runs."""
    stop = np.zeros(1, np.int64)
    if threading.current_thread() is not threading.main_thread():
        return kernel(*args, stop)
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        return _in_worker_thread(kernel, args, stop)
    with _WATCH_LOCK:
        if not _WATCH:
            _WATCH.append(_SignalWatch())
    watch = _WATCH[0]
    try:
        # all the bookkeeping inside the blocked region, on the watcher: an interrupt that
        # arrives meanwhile is raised after it, and the finally below still finds our state
        with _SignalsBlocked(), watch.lock:
            previous = signal.set_wakeup_fd(watch.write.fileno(), warn_on_full_buffer=False)
            watch.forward, watch.stop, watch.installed = previous, stop, True
        out = kernel(*args, stop)
    except SystemError as exc:
        # a signal's handler that runs while numba boxes the result (it calls back into
        # Python) leaves its exception set, and numba reports it as the cause of a
        # SystemError: that exception (KeyboardInterrupt, ...) is the error
        cause = exc
        while isinstance(cause, SystemError) and cause.__cause__ is not None:
            cause = cause.__cause__
        if cause is exc or isinstance(cause, SystemError):  # pragma: no cover - genuine
            raise
        raise cause from None
    finally:
        with _SignalsBlocked(), watch.lock:
            if watch.installed:  # the descriptor before ours (its warn_on_full_buffer is
                signal.set_wakeup_fd(watch.forward)  # not known: Python's default)
                watch.installed = False
            watch.stop = None  # watch.forward stays: bytes still in our socket go there
    if stop[0] != 0:  # stopped for an interrupt: its handler raises at the latest in a call
        _let_handlers_run()
        raise KeyboardInterrupt  # pragma: no cover - a handler that did not raise after all
    return out


class CompilingWarning(RuntimeWarning):
    """The first run of its kind compiles the integrator (seconds to a minute), warned before."""


def _note_compiling(dispatcher, p) -> None:
    """Warn (:class:`CompilingWarning`) when numba has ``dispatcher`` compiled neither in this
    process nor in its cache on disk: the first run of a new kind of structure waits for it."""
    try:
        if dispatcher.signatures or os.path.exists(dispatcher._cache._cache_file._index_path):
            return
    except AttributeError:  # pragma: no cover - another numba's internals: say nothing
        return
    import warnings

    n = int(p[0])
    warnings.warn(f"the integrator for this kind of run ({n} link{'s' if n > 1 else ''}, its "
                  "load and friction law) is compiled on this first run: seconds to a minute, "
                  "once (numba's cache keeps it for later runs)", CompilingWarning, stacklevel=4)


def _first_rows(a: np.ndarray, n: int) -> np.ndarray:
    """The first ``n`` rows of an array a kernel returned (its own, shared with nobody): the
    array itself when it has ``n`` rows, else a copy (which frees the rest)."""
    return a if a.shape[0] == n else a[:n].copy()


#: The signals whose handlers raise (an interrupt): held back while a kernel loads.
_INTERRUPTS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP")
                    if hasattr(signal, n))


def _loading(kernel, *args):
    """``kernel(*args)`` (its first call: numba loads it from its cache or compiles it) with
    the interrupts held back (:func:`held_interrupts`). numba and llvmlite call back into
    Python from C while they load, and an interrupt's exception raised there is lost (ctypes
    prints it and goes on: the run went on to the end) or leaves llvmlite's objects half-made.

    In a process of reut's own, numba's BLAS probe is skipped first
    (:mod:`reut._numba_start`)."""
    from ._numba_start import before_first_kernel

    before_first_kernel()
    return held_interrupts(kernel, *args)


def held_interrupts(fn, *args):
    """``fn(*args)`` with the interrupts (SIGINT, SIGTERM, SIGHUP) held back, in the main
    thread: their handlers are replaced by one that only notes the signal; once ``fn`` ends
    they are set back and each signal noted is raised again, for its own handler (``fn`` is
    not cut short: a kernel's load, a store's creation). A handler not set from Python is set
    back as the default. In another thread, ``fn(*args)`` as it is."""
    if threading.current_thread() is not threading.main_thread():
        return fn(*args)
    held: list[int] = []

    def hold(signum, frame):  # may run inside numba's callbacks: never raises
        held.append(signum)

    previous = {}
    try:
        for sig in _INTERRUPTS:
            previous[sig] = signal.signal(sig, hold)
        return fn(*args)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)
        for sig in dict.fromkeys(held):
            signal.raise_signal(sig)
        _let_handlers_run()  # a handler that raises does it here, out of numba's callbacks


def _let_handlers_run() -> None:
    """An empty Python function: calling it lets the interpreter run pending signal handlers."""


def _in_worker_thread(kernel, args, stop):  # pragma: no cover - Windows
    """The kernel in a worker thread, the main thread waiting interruptibly (where the
    descriptor cannot be swapped with the signals blocked)."""
    box: list = []

    def work() -> None:
        try:
            box.append(kernel(*args, stop))
        except BaseException as exc:  # handed to the caller below
            box.append(exc)

    worker = threading.Thread(target=work, name="reut-integrate", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.05)
    except BaseException:
        stop[0] = 1
        worker.join()
        raise
    if isinstance(box[0], BaseException):
        raise box[0]
    return box[0]


@dataclass(frozen=True)
class Problem:
    """One initial-value problem of the column, in the kernels' flat form.

    Attributes
    ----------
    params : ndarray
        Parameter vector of :mod:`reut._physics` (SI units; the load code is ``params[1]``).
    y0 : ndarray, shape (2N,)
        Initial state ``(alpha_1..alpha_N, omega_1..omega_N)`` [rad, rad/s] at ``t = 0``.
    t_end : float
        Final time [s].
    off_blade : bool
        Whether the run stops when the contact point leaves the blade, ``|c| = l_b/2``.
    alpha_max : float
        The run stops when ``max_i |alpha_i|`` reaches it [rad].
    """

    @property
    def code(self) -> int:
        """Load code: 0 dead, 1 Ziegler, 2 contact, 3 Reut, 4 friction."""
        return int(self.params[1])

    params: np.ndarray
    y0: np.ndarray
    t_end: float
    off_blade: bool
    alpha_max: float


@dataclass(frozen=True)
class RawSolution:
    """What an integrator returns.

    Attributes
    ----------
    t : ndarray, shape (n,)
        The output times reached [s] (a prefix of the requested grid).
    y : ndarray, shape (n, 2N)
        States at ``t`` [rad, rad/s].
    status : str
        One of :data:`STATUSES` values.
    t_final : float
        Time where the integration stopped [s] (an event time, ``t_end``, or the failure time).
    y_final : ndarray, shape (2N,)
        State at ``t_final``.
    n_steps, n_rejected, n_rhs : int
        Accepted steps, rejected steps, right-hand-side evaluations.
    n_band : int
        Accepted steps ending inside the friction band ``|v_rel| < eps |v_p|``.
    seconds : float
        Wall time of the integration [s].
    mode, load : ndarray or None
        Exact Coulomb law only (:mod:`reut.stickslip`): the contact's mode at ``t`` (-1 slip-,
        0 stick, +1 slip+) and the friction load there [N]; None otherwise.
    mode_final, load_final : int or None, float or None
        The same at ``t_final``.
    n_switches : int or None
        Exact Coulomb law: the number of mode switches.
    stick_time : float or None
        Exact Coulomb law: time spent in stick [s].
    """

    t: np.ndarray
    y: np.ndarray
    status: str
    t_final: float
    y_final: np.ndarray
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_band: int
    seconds: float
    mode: np.ndarray | None = None
    load: np.ndarray | None = None
    mode_final: int | None = None
    load_final: float | None = None
    n_switches: int | None = None
    stick_time: float | None = None


class Integrator(ABC):
    """Interface of a time integrator: ``integrate(problem, t_eval, ...) -> RawSolution``."""

    #: name under which :func:`get_integrator` finds the method
    name: ClassVar[str] = ""

    @abstractmethod
    def integrate(self, problem: Problem, t_eval: np.ndarray, *, rtol: float, atol: float,
                  first_step: float | None = None, max_step: float = np.inf,
                  max_steps: int = 100_000_000) -> RawSolution:
        """Integrate ``problem`` and return the states at ``t_eval`` (sorted, in [0, t_end])."""

    def compile(self) -> float:
        """Compile (or load from the cache) the method's code; return the seconds it took."""
        return 0.0


class CompiledMethod(Integrator):
    """A method run by the compiled driver :func:`reut._kernels.integrate`.

    The driver owns the step-size control (:func:`reut._kernels.propose_step`, scipy's
    rule), the events, the dense output, the output grid and the status; a method is its
    data (:meth:`driver_arguments`). Subclasses: :class:`ExplicitRungeKutta` (one step is
    :func:`reut._kernels.rk_step`) and :class:`Rosenbrock` (:func:`reut._kernels.ros_step`).
    """

    name: ClassVar[str] = ""
    _loaded_kernels: ClassVar[set] = set()
    #: seconds the first call of this process spent loading or compiling the kernel
    compile_seconds: ClassVar[float | None] = None

    @classmethod
    def driver_arguments(cls) -> tuple:
        """``(A, B, C, E, P, error_order, R, gamma)`` for the driver."""
        raise NotImplementedError

    @classmethod
    def driver(cls, kernels, base: str = "integrate"):
        """The compiled driver ``base`` (``"integrate"`` or ``"integrate_batch"``) of the module
        ``kernels`` (:mod:`reut._kernels` or :func:`reut._codegen.specialised_kernels`) that
        runs this method."""
        return getattr(kernels, base)

    def integrate(self, problem, t_eval, *, rtol, atol, first_step=None, max_step=np.inf,
                  max_steps=100_000_000):
        from . import _codegen, _kernels

        p = np.ascontiguousarray(problem.params, dtype=np.float64)
        if _is_coulomb(p):
            return self._integrate_coulomb(problem, p, t_eval, rtol, atol, first_step,
                                           max_step, max_steps)
        kernels = _codegen.specialised_kernels(p) or _kernels
        key = (kernels, type(self))
        if key not in CompiledMethod._loaded_kernels:  # compile outside the timing
            _note_compiling(self.driver(kernels), p)
            self.integrate_raw(p, np.zeros(2 * int(p[0])), 1e-3, kernels)
            CompiledMethod._loaded_kernels.add(key)
        t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
        t0 = time.perf_counter()
        status, t, y, y_out, n_out, n_acc, n_rej, n_rhs, n_band = _interruptible(
            self.driver(kernels),
            np.ascontiguousarray(problem.y0, dtype=np.float64), float(problem.t_end),
            p, float(rtol), float(atol), t_eval, float(first_step or 0.0), float(max_step),
            int(max_steps), bool(problem.off_blade), float(problem.alpha_max),
            *self.driver_arguments(),
        )
        seconds = time.perf_counter() - t0
        return RawSolution(t=t_eval[:n_out].copy(), y=_first_rows(y_out, n_out),
                           status=STATUSES[int(status)], t_final=float(t), y_final=y.copy(),
                           n_steps=int(n_acc), n_rejected=int(n_rej), n_rhs=int(n_rhs),
                           n_band=int(n_band), seconds=seconds)

    def _integrate_coulomb(self, problem, p, t_eval, rtol, atol, first_step, max_step,
                           max_steps):
        """The exact Coulomb law: the event-driven stick-slip driver
        (:func:`reut._kernels.integrate_coulomb`) with this method's explicit tableau."""
        from . import _codegen, _kernels

        check_coulomb_method(self)
        kernels = _codegen.specialised_kernels(p)
        kernels = kernels if hasattr(kernels, "integrate_coulomb") else _kernels
        args = (np.ascontiguousarray(problem.y0, dtype=np.float64), float(problem.t_end), p,
                float(rtol), float(atol))
        tail = (float(first_step or 0.0), float(max_step), int(max_steps),
                bool(problem.off_blade), float(problem.alpha_max), *self.tableau())
        if (kernels, "coulomb", type(self)) not in CompiledMethod._loaded_kernels:
            _note_compiling(kernels.integrate_coulomb, p)
            # compile (or load) outside the timing, on a harmless short run: 10 steps from
            # rest, never the user's state (which may take long and is run interruptibly below)
            _loading(kernels.integrate_coulomb, np.zeros(args[0].size), 1e-3, p, 1e-6, 1e-9,
                     np.zeros(1), 0.0, np.inf, 10, True, np.pi, *self.tableau(),
                     np.zeros(1, np.int64))
            CompiledMethod._loaded_kernels.add((kernels, "coulomb", type(self)))
        t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
        t0 = time.perf_counter()
        (status, t, y, y_out, n_out, n_acc, n_rej, n_rhs, mode, load, n_switch, stick,
         mode_final, load_final) = _interruptible(kernels.integrate_coulomb, *args, t_eval,
                                                  *tail)
        seconds = time.perf_counter() - t0
        return RawSolution(t=t_eval[:n_out].copy(), y=_first_rows(y_out, n_out),
                           status=STATUSES[int(status)], t_final=float(t), y_final=y.copy(),
                           n_steps=int(n_acc), n_rejected=int(n_rej), n_rhs=int(n_rhs),
                           n_band=0, seconds=seconds, mode=_first_rows(mode, n_out),
                           load=_first_rows(load, n_out), mode_final=int(mode_final),
                           load_final=float(load_final), n_switches=int(n_switch),
                           stick_time=float(stick))

    def integrate_batch(self, problems, t_eval, *, rtol, atol, first_step=None,
                        max_step=np.inf, max_steps=100_000_000) -> list[RawSolution]:
        """Integrate several problems in one compiled call (:func:`reut._kernels.integrate_batch`
        or, for the exact Coulomb law, :func:`reut._kernels.integrate_coulomb_batch`).

        Parameters
        ----------
        problems : sequence of Problem
            Problems of one N, load code and friction law, with one ``t_end``, ``off_blade``
            and ``alpha_max``.
        t_eval : ndarray
            Output times, shared [s].
        rtol, atol, first_step, max_step, max_steps
            As :meth:`integrate`.

        Returns
        -------
        list of RawSolution
            One per problem, as :meth:`integrate` returns it, its sample arrays read-only
            views of the batch's (the times one array for all); ``seconds`` is the batch's
            wall time shared evenly among its runs.

        Raises
        ------
        ParameterError
            If the problems do not share their kind and their stopping rules.
        """
        from . import _codegen, _kernels

        problems = list(problems)
        if not problems:
            return []
        first = problems[0]
        p0 = np.ascontiguousarray(first.params, dtype=np.float64)
        kind = (p0[0], p0[1], p0[8], p0.size, first.t_end, first.off_blade, first.alpha_max)
        for pb in problems[1:]:
            p = pb.params
            if (p[0], p[1], p[8], p.size, pb.t_end, pb.off_blade, pb.alpha_max) != kind:
                raise ParameterError("integrate_batch takes problems of one N, load code and "
                                     "friction law, with one t_end, off_blade and alpha_max; "
                                     "allowed: group the problems by those first")
        Y0 = np.ascontiguousarray([pb.y0 for pb in problems], dtype=np.float64)
        Ps = np.ascontiguousarray([pb.params for pb in problems], dtype=np.float64)
        t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
        coulomb = _is_coulomb(p0)
        if coulomb:
            check_coulomb_method(self)
        kernels = _codegen.specialised_kernels(p0)
        name = "integrate_coulomb_batch" if coulomb else "integrate_batch"
        kernels = kernels if hasattr(kernels, name) else _kernels
        kernel = getattr(kernels, name) if coulomb else self.driver(kernels, name)
        tail = (float(first_step or 0.0), float(max_step), int(max_steps),
                bool(first.off_blade), float(first.alpha_max))
        method = (*self.tableau(),) if coulomb else self.driver_arguments()
        key = (kernels, name, type(self))
        if key not in CompiledMethod._loaded_kernels:  # compile outside the timing, harmlessly
            _loading(kernel, np.zeros((1, Y0.shape[1])), 1e-3, Ps[:1], 1e-6,
                     1e-9, np.zeros(1), 0.0, np.inf, 10, True, np.pi, *method,
                     np.zeros(1, np.int64))
            CompiledMethod._loaded_kernels.add(key)
        t0 = time.perf_counter()
        out = _interruptible(kernel, Y0, float(first.t_end), Ps, float(rtol),
                             float(atol), t_eval, *tail, *method)
        share = (time.perf_counter() - t0) / len(problems)
        status, t_fin, y_fin, y_out, n_out, counts = out[:6]
        # each run's samples are read-only views of the batch's arrays, not copies (about
        # 0.1 ms a run of 10 001 samples; the arrays are the batch's own, made by the kernel
        # for it, and the times one copy for all: read-only, so that no run's change reaches
        # another's)
        times = t_eval.copy()
        for arr in (times, *out[3:4], *(out[6:8] if coulomb else ())):
            arr.flags.writeable = False
        sols = []
        for k in range(len(problems)):
            no = int(n_out[k])
            extra = {}
            if coulomb:
                mode_out, load_out, stick, mode_final, load_final = out[6:]
                extra = dict(mode=mode_out[k, :no], load=load_out[k, :no],
                             mode_final=int(mode_final[k]), load_final=float(load_final[k]),
                             n_switches=int(counts[k, 3]), stick_time=float(stick[k]))
            sols.append(RawSolution(
                t=times[:no], y=y_out[k, :no],
                status=STATUSES[int(status[k])],
                t_final=float(t_fin[k]), y_final=y_fin[k].copy(), n_steps=int(counts[k, 0]),
                n_rejected=int(counts[k, 1]), n_rhs=int(counts[k, 2]),
                n_band=0 if coulomb else int(counts[k, 3]), seconds=share, **extra))
        return sols

    def compile(self) -> float:
        t0 = time.perf_counter()
        from . import _codegen, _kernels
        from .chain import Chain
        from .friction import FrictionReut
        from .system import pack

        chain = Chain(lengths=(1.0, 1.0), densities=(1.0, 1.0), stiffnesses=(1.0, 1.0),
                      blade_length=1.0)
        p = pack(chain, FrictionReut(R=1.0, v_p=1.0, mu_d=0.5, eps=0.5))
        kernels = _codegen.specialised_kernels(p) or _kernels
        self.integrate_raw(p, np.zeros(4), 1e-3, kernels)
        CompiledMethod._loaded_kernels.add((kernels, type(self)))
        seconds = time.perf_counter() - t0
        if type(self).compile_seconds is None:
            type(self).compile_seconds = seconds
        return seconds

    def integrate_raw(self, p, y0, t_end, kernels):
        """A short run with this method's driver in ``kernels`` (compiles or loads it,
        interrupts held back: :func:`_loading`)."""
        return _loading(self.driver(kernels), y0, t_end, p, 1e-6, 1e-9, np.zeros(1), 0.0, np.inf,
                        10, True, np.pi, *self.driver_arguments(), np.zeros(1, np.int64))


class ExplicitRungeKutta(CompiledMethod):
    """An explicit embedded Runge-Kutta method, given by its tableau, on the compiled driver.

    The method is data: ``A``, ``B``, ``C`` (Butcher tableau), the error weights ``E`` (with
    the FSAL stage last), the dense-output matrix ``P`` and the order of the error
    estimator; one step of the method is :func:`reut._kernels.rk_step`. A new explicit method
    is a new subclass with its tableau, nothing else.
    """

    @classmethod
    def tableau(cls):
        """``(A, B, C, E, P, error_order)`` as float64 arrays and an int."""
        raise NotImplementedError

    @classmethod
    def driver_arguments(cls) -> tuple:
        """The tableau, then ``(R, gamma)`` = (None: explicit, unused)."""
        return (*cls.tableau(), None, 0.0)

    # -- the pieces, one at a time (the seam the next methods and the tests use) --------------
    def step(self, field: VectorField, y, f, h: float, *, rtol: float, atol: float) -> Step:
        """One step of size ``h`` [s] from ``y`` (with ``f = field(y)``), no control.

        Returns the new state, ``f`` there (FSAL), the stages and scipy's RMS error norm.
        """
        from . import _kernels

        A, B, C, E, P, _ = self.tableau()
        y = np.ascontiguousarray(y, dtype=np.float64)
        m = y.size
        K = np.empty((B.size + 1, m))
        y_new, y_tmp = np.empty(m), np.empty(m)
        ws = np.empty(field.workspace)
        err = _kernels.rk_step(field.params, y, np.asarray(f, dtype=np.float64), float(h), A, B,
                               E, K, y_new, y_tmp, ws, float(rtol), float(atol))
        return Step(y=y_new, f=K[-1].copy(), stages=K, error=float(err), h=float(h))

    def dense(self, step: Step, y_old, theta):
        """The dense output at ``t_old + theta h``, ``theta`` in [0, 1], of an accepted step."""
        _, _, _, _, P, _ = self.tableau()
        Q = step.stages.T @ P
        x = float(theta)
        powers = x ** np.arange(1, P.shape[1] + 1)
        return np.asarray(y_old, dtype=float) + step.h * (Q @ powers)

    @classmethod
    def propose(cls, error: float, h: float, rejected: bool) -> tuple[bool, float]:
        """scipy's step-size rule: ``(accepted, next |h|)`` after a step of error ``error``."""
        from . import _kernels

        order = cls.tableau()[5]
        accepted, h_new, _ = _kernels.propose_step(float(error), float(h), bool(rejected),
                                                   -1.0 / (order + 1.0))
        return bool(accepted), float(h_new)


class DormandPrince45(ExplicitRungeKutta):
    """Explicit Dormand-Prince 5(4) compiled with numba (scipy ``RK45`` clone, step for step)."""

    name: ClassVar[str] = "dopri5"

    @classmethod
    def tableau(cls):
        from . import _kernels

        return _kernels.DOPRI5


class BogackiShampine32(ExplicitRungeKutta):
    """Explicit Bogacki-Shampine 3(2) (scipy ``RK23``): the same driver, another tableau.

    A cheaper method for loose tolerances; its tableau is that of scipy's ``RK23`` (order 3,
    error estimator of order 2, FSAL, 3rd-order dense output).
    """

    name: ClassVar[str] = "rk23"

    @classmethod
    def tableau(cls):
        A = np.array([[0.0, 0.0, 0.0], [1 / 2, 0.0, 0.0], [0.0, 3 / 4, 0.0]])
        B = np.array([2 / 9, 1 / 3, 4 / 9])
        C = np.array([0.0, 1 / 2, 3 / 4])
        E = np.array([5 / 72, -1 / 12, -1 / 9, 1 / 8])
        P = np.array([[1.0, -4 / 3, 5 / 9], [0.0, 1.0, -2 / 3], [0.0, 4 / 3, -8 / 9],
                      [0.0, -1.0, 1.0]])
        return A, B, C, E, P, 2


class Rosenbrock(CompiledMethod):
    """A Rosenbrock method on the compiled driver, with the model's analytic Jacobian.

    A step solves ``(I/(gamma h) - J) U_i = f(y + sum_j a_ij U_j) + sum_j (c_ij/h) U_j``
    (the transformed form of Hairer & Wanner 1996, Sect. IV.7) with one Jacobian
    (:func:`reut._physics.jacobian`) and one LU factorisation per step
    (:func:`reut._kernels.ros_step`); the driver's step control, events and output grid are
    the explicit methods'. Stiff problems -- the friction band -- take steps set by accuracy,
    not by the stability limit of an explicit method.
    """

    @classmethod
    def coefficients(cls):
        """``(a, m, c, e, d, gamma, error_order)`` (:data:`reut._kernels.RODAS4`)."""
        raise NotImplementedError

    @classmethod
    def driver_arguments(cls) -> tuple:
        """``(a, m, tag, e, d, error_order, c, gamma)``: the driver's ``C`` (unused by a
        Rosenbrock step) carries the tag of :func:`reut._codegen.rosenbrock_tag` (0: no
        straight-line step)."""
        return _rosenbrock_arguments(cls)

    @classmethod
    def driver(cls, kernels, base: str = "integrate"):
        """The driver ``base`` of ``kernels``; in two-link kernels, the one with this method's
        straight-line step (``integrate_t{tag}``, :func:`reut._codegen.rosenbrock_tag`), else
        the generic step's."""
        tag = int(cls.driver_arguments()[2][0])
        return getattr(kernels, f"{base}_t{tag}", None) or getattr(kernels, base)

    @classmethod
    def standard_form(cls):
        """The method as ``(alpha, Gamma, b, b_hat, gamma)`` of Hairer & Wanner's Eq. (7.4):
        ``(I - h gamma J) k_i = h f(y + sum alpha_ij k_j) + h J sum_{j<i} gamma_ij k_j``,
        ``y1 = y + sum b_i k_i`` (``b_hat`` the embedded solution), from the transformed
        coefficients (``Gamma = (diag(1/gamma) - c)^-1``, ``alpha = a Gamma``, ``b = m Gamma``);
        for the order conditions (tests)."""
        a, m, c, e, d, gamma, _ = cls.coefficients()
        s = m.size
        G = np.linalg.inv(np.eye(s) / gamma - c)
        return a @ G, G, m @ G, (m - e) @ G, gamma


@functools.cache
def _rosenbrock_arguments(cls) -> tuple:
    """:meth:`Rosenbrock.driver_arguments`, once per class (the tag compares every
    coefficient)."""
    from . import _codegen

    coefficients = cls.coefficients()
    a, m, c, e, d, gamma, order = coefficients
    tag = np.full(m.size, float(_codegen.rosenbrock_tag(coefficients)))
    return a, m, tag, e, d, order, c, float(gamma)


class Rodas4(Rosenbrock):
    """RODAS4 (Hairer & Wanner 1996, Sect. IV.7): 6 stages, order 4 with an embedded
    order-3 estimate, stiffly accurate and L-stable, with a 3rd-order dense output."""

    name = "rodas4"

    @classmethod
    def coefficients(cls):
        from . import _kernels

        return _kernels.RODAS4


class Rodas5P(Rosenbrock):
    """Rodas5P (Steinebach 2023, BIT Numer. Math. 63, 27): 8 stages, order 5 with an embedded
    order-4 estimate, stiffly accurate and L-stable, with a 4th-order dense output; built to
    keep its order on stiff problems (less order reduction than RODAS4)."""

    name = "rodas5p"

    @classmethod
    def coefficients(cls):
        from . import _kernels

        return _kernels.RODAS5P


@dataclass(frozen=True)
class Step:
    """One step of an explicit method (:meth:`ExplicitRungeKutta.step`).

    Attributes
    ----------
    y : ndarray
        State at the end of the step.
    f : ndarray
        The vector field there (the FSAL stage).
    stages : ndarray, shape (stages + 1, 2N)
        The stage derivatives, the last being ``f``.
    error : float
        scipy's RMS error norm (accept when < 1).
    h : float
        The step [s].
    """

    y: np.ndarray
    f: np.ndarray
    stages: np.ndarray
    error: float
    h: float


class VectorField:
    """The first-order system of a structure under a load: ``y' = f(y)`` and ``df/dy``.

    Compiled (:mod:`reut._kernels`), from the single definition in :mod:`reut._physics`.

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : Load or FrictionReut
        The load.
    """

    def __init__(self, structure, load) -> None:
        from . import _physics
        from .system import pack

        self.params = pack(structure, load)
        self.links = int(self.params[0])
        self.workspace = _physics.workspace_size(self.links)

    def __call__(self, t, y) -> np.ndarray:
        """``f(y)`` [rad/s, rad/s^2]; autonomous (``t`` [s] is unused)."""
        from . import _kernels

        return _kernels.rhs_array(np.ascontiguousarray(y, dtype=np.float64), self.params)

    def jacobian(self, t, y) -> np.ndarray:
        """``df/dy``, shape ``(2N, 2N)``, analytic (:func:`reut._physics.jacobian`)."""
        from . import _kernels

        return _kernels.jacobian_array(np.ascontiguousarray(y, dtype=np.float64), self.params)

    def events(self, y, alpha_max: float = np.pi) -> dict[str, float]:
        """The driver's event values at ``y``, positive inside: ``off_blade`` (``l_b/2 -
        |c|`` [m]) and ``angle_limit`` (``alpha_max - max |alpha_i|`` [rad])."""
        from . import _kernels

        y = np.ascontiguousarray(y, dtype=np.float64)
        return {"off_blade": float(_kernels.margin(y, self.params, 0, float(alpha_max))),
                "angle_limit": float(_kernels.margin(y, self.params, 1, float(alpha_max)))}


class ScipyIVP(Integrator):
    """``scipy.integrate.solve_ivp`` on the plain-Python right-hand side (reference, slow).

    A second implementation of the interface, for cross-checks and for scipy's implicit
    methods (``"Radau"``, ``"BDF"``, ``"LSODA"``) on the stiff friction band, with numerical
    Jacobians. Events as in the kernels (terminal, located by scipy's root finder); ``max_steps``
    is not supported by scipy and is ignored. About 100 times slower than ``"dopri5"``.

    Parameters
    ----------
    scipy_method : str
        A ``solve_ivp`` method: ``"RK45"``, ``"RK23"``, ``"DOP853"``, ``"Radau"``, ``"BDF"``,
        ``"LSODA"``.
    """

    name: ClassVar[str] = "scipy"
    METHODS: ClassVar[tuple[str, ...]] = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

    def __init__(self, scipy_method: str = "DOP853") -> None:
        if scipy_method not in self.METHODS:
            raise ParameterError(f"scipy method = {scipy_method!r} is unknown; allowed: "
                                 f"{', '.join(self.METHODS)}")
        self.scipy_method = scipy_method

    def integrate(self, problem, t_eval, *, rtol, atol, first_step=None, max_step=np.inf,
                  max_steps=100_000_000):
        from scipy.integrate import solve_ivp

        from . import _physics
        from .dynamics import rhs_from_params

        p = np.asarray(problem.params, dtype=float)
        n = int(p[0])
        f = rhs_from_params(p)
        events = []
        if problem.off_blade:
            def blade(t, y):
                return 0.5 * p[9] - abs(_physics.contact_distance(p, y[:n]))
            blade.terminal, blade.direction = True, -1
            events.append(("off_blade", blade))

        def angle(t, y):
            return problem.alpha_max - _physics.max_abs_angle(p, y[:n])
        angle.terminal, angle.direction = True, -1
        events.append(("angle_limit", angle))
        t_eval = np.asarray(t_eval, dtype=float)
        kw = {} if first_step is None else {"first_step": first_step}
        t0 = time.perf_counter()
        sol = solve_ivp(f, (0.0, problem.t_end), np.asarray(problem.y0, float),
                        method=self.scipy_method, t_eval=t_eval, rtol=rtol, atol=atol,
                        events=[e for _, e in events], dense_output=True, max_step=max_step,
                        **kw)
        seconds = time.perf_counter() - t0
        status, t_final = "completed", float(problem.t_end)
        if sol.status == 1:
            hits = [(float(te[0]), name) for (name, _), te in zip(events, sol.t_events,
                                                                  strict=True) if te.size]
            t_final, status = min(hits)
        elif sol.status != 0:
            status = "step_too_small"
            t_final = float(sol.t[-1]) if sol.t.size else 0.0
        steps = sol.sol.ts if sol.sol is not None else np.array([0.0])
        y_final = (sol.sol(t_final) if sol.sol is not None else np.asarray(problem.y0, float))
        n_band = 0
        if problem.code == _physics.FRICTION and sol.sol is not None and steps.size > 1:
            ys = sol.sol(steps[1:])
            vr = _physics.sliding_speed(p, ys[:n], ys[n:], p[6])
            n_band = int(np.count_nonzero(np.abs(vr) < p[7] * abs(p[6])))
        keep = sol.t <= t_final
        return RawSolution(t=sol.t[keep], y=sol.y.T[keep], status=status, t_final=t_final,
                           y_final=np.asarray(y_final, float), n_steps=int(steps.size - 1),
                           n_rejected=0, n_rhs=int(sol.nfev), n_band=n_band, seconds=seconds)


#: Integrators by name (``"scipy-<method>"`` selects :class:`ScipyIVP` with that method).
INTEGRATORS: dict[str, type[Integrator]] = {DormandPrince45.name: DormandPrince45,
                                            BogackiShampine32.name: BogackiShampine32,
                                            Rodas4.name: Rodas4,
                                            Rodas5P.name: Rodas5P,
                                            ScipyIVP.name: ScipyIVP}


def get_integrator(method: str | Integrator) -> Integrator:
    """Resolve an integrator by name (or pass an instance through).

    Parameters
    ----------
    method : str or Integrator
        ``"dopri5"``, ``"rk23"``, ``"rodas5p"``, ``"rodas4"`` (Rosenbrock, for the stiff
        friction band),
        ``"scipy"`` (DOP853) or ``"scipy-<method>"``, e.g. ``"scipy-Radau"``.

    Raises
    ------
    ParameterError
        If no integrator has that name.
    """
    if isinstance(method, Integrator):
        return method
    if isinstance(method, str):
        if method in INTEGRATORS:
            return INTEGRATORS[method]()
        head, _, tail = method.partition("-")
        if head == ScipyIVP.name and tail in ScipyIVP.METHODS:
            return ScipyIVP(tail)
    allowed = ", ".join([*INTEGRATORS, *(f"scipy-{m}" for m in ScipyIVP.METHODS)])
    raise ParameterError(f"method = {method!r} is unknown; allowed: {allowed}")

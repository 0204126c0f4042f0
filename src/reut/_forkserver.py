"""Preloaded by the fork server of the sweeps' worker processes (:mod:`reut.sweep`).

The fork server is a child of the sweep's process, and the workers are children of the fork
server; each worker holds the server's "alive" pipe, so the server outlives a killed sweep as
long as its workers do, and they wait for tasks forever. On Linux this module makes the server
end with the sweep (``PR_SET_PDEATHSIG``), and each worker ends with the server
(:func:`reut.sweep._die_with_parent`): a sweep killed with SIGKILL leaves no process behind.
It acts only inside a fork server (``python -c`` running :mod:`multiprocessing.forkserver`).

The server also loads the sweep's compiled kernel once (:func:`warm_kernels`, named by the
sweep in :data:`WARM_ENV`), so that every worker forked from it starts with the kernel in
memory instead of loading it from numba's cache on its first task (about 0.35 s each).
"""

from __future__ import annotations

import os
import signal
import sys

#: Environment variable through which a sweep names the kernel to load (JSON: the first
#: point's parameter vector, method, ``off_blade`` and ``alpha_max``).
WARM_ENV = "REUT_FORKSERVER_WARM"


def die_with_parent() -> None:
    """Have the kernel send this process SIGKILL when its parent ends (Linux only; a no-op
    elsewhere)."""
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def warm_kernels(text: str) -> None:
    """Load (or compile) the batch kernel of the run described by ``text`` (:data:`WARM_ENV`)
    with a run of 1 ms from rest, and the compiled loops of its summaries
    (:func:`reut.simulate.summarise`) on one sample, in a thread of its own that
    ends before the server forks anyone (a fork server keeps no thread); for a chain of more
    than two links, import ``scipy.linalg`` too (its linear analysis). Any failure leaves
    the loading to the workers."""
    import threading

    def warm() -> None:
        try:
            import json

            import numpy as np

            from .integrate import CompiledMethod, Problem, get_integrator

            d = json.loads(text)
            integrator = get_integrator(d["method"])
            if not isinstance(integrator, CompiledMethod):
                return
            p = np.array(d["params"], dtype=float)
            if int(p[0]) > 2:  # a longer chain's linear analysis (reut.linear_chain) needs it
                import scipy.linalg  # noqa: F401
            problem = Problem(params=p, y0=np.zeros(2 * int(p[0])), t_end=1e-3,
                              off_blade=bool(d["off_blade"]), alpha_max=float(d["alpha_max"]))
            integrator.integrate_batch([problem], np.array([0.0, 1e-3]), rtol=1e-6, atol=1e-9)
            # and the loops of every point's summary (reut.simulate.summarise): the load and
            # the sliding speed (but for the exact law, whose integrator gives its load), the
            # head's position
            from . import _codegen, _physics
            from .simulate import _run_loop

            kern = _codegen.specialised_kernels(p)
            y = np.zeros((1, 2 * int(p[0])))
            coulomb = int(p[1]) == _physics.FRICTION and int(p[8]) == _physics.COULOMB
            if not coulomb:
                _run_loop(kern.observe_only, p, y, 1, np.empty((2, 1)))
            _run_loop(kern.observe_head, p, y, 1, np.empty((1, 1)))
            # and the classification's loops (reut._sample_loops) on a column of samples, as
            # the summaries pass them, and the exact law's check of its samples (whatever the
            # law of this sweep: a later one of the process may have the other)
            from ._sample_loops import coulomb_stray, event_bounds
            from .results import _upward_crossings, _window_half_ranges

            column = np.zeros((4, 2))[:, 0]
            _window_half_ranges(column, [slice(0, 2), slice(2, 4)])
            _upward_crossings(np.arange(4.0), column)
            coulomb_stray(p, y, np.zeros(1, dtype=np.int64), np.zeros(1), 1.0, 1.0)
            event_bounds(p, y)
        except Exception:  # a head start only: the workers load the kernel themselves
            pass

    worker = threading.Thread(target=warm, name="reut-warm")
    worker.start()
    worker.join()


def _in_fork_server() -> bool:
    """Whether this process is a fork server of :mod:`multiprocessing` (started as ``python
    -c 'from multiprocessing.forkserver import main; main(...)'``), not any ``python -c``
    program that imported the module: only the server is to end with its parent and ignore
    Ctrl-C."""
    argv = getattr(sys, "orig_argv", [])
    code = argv[argv.index("-c") + 1] if "-c" in argv[:-1] else ""
    return (sys.argv[:1] == ["-c"] and "multiprocessing.forkserver" in sys.modules
            and code.startswith("from multiprocessing.forkserver import main"))


if _in_fork_server():
    die_with_parent()
    from ._numba_start import own_process

    own_process()  # the server and its workers are reut's alone (numba's BLAS probe skipped)
    # the server hands its handlers as they were before it started serving to every process
    # it forks: Ctrl-C ignored from the first instruction of a worker, not only from its
    # initialiser on (a worker forked as the user pressed Ctrl-C would print a traceback)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _text = os.environ.pop(WARM_ENV, "")  # read once: the workers are not to inherit it
    if _text:
        try:
            warm_kernels(_text)
        except Exception:  # pragma: no cover - e.g. no thread could start: never the server
            pass

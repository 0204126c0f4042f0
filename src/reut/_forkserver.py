"""Preloaded by the fork server of the sweeps' worker processes (:mod:`reut.sweep`).

The fork server is a child of the sweep's process, and the workers are children of the fork
server; each worker holds the server's "alive" pipe, so the server outlives a killed sweep as
long as its workers do, and they wait for tasks forever. On Linux this module makes the server
end with the sweep (``PR_SET_PDEATHSIG``), and each worker ends with the server
(:func:`reut.sweep._die_with_parent`): a sweep killed with SIGKILL leaves no process behind.
It acts only inside a fork server (``python -c`` running :mod:`multiprocessing.forkserver`).
"""

from __future__ import annotations

import signal
import sys


def die_with_parent() -> None:
    """Have the kernel send this process SIGKILL when its parent ends (Linux only; a no-op
    elsewhere)."""
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


if "multiprocessing.forkserver" in sys.modules and sys.argv[:1] == ["-c"]:
    die_with_parent()

"""The first compiled kernel of a process of reut's own, without numba's BLAS probe.

The first kernel a process loads (from numba's cache, or compiled) makes numba import its
array implementations (``numba.np.arraymath``), whose import probes for BLAS by importing
``scipy.linalg`` (``numba.np.linalg.ensure_blas``): about 0.45 s here, a third of the cold
start of ``reut simulate`` and of each sweep's fork server, for a library reut's kernels never
call (their linear algebra is written out, :mod:`reut._kernels`). The probe's one use is the
inner product of ``np.convolve`` and ``np.correlate`` in compiled code (a loop instead of
BLAS's ``dot`` when it fails); every other use of BLAS probes again when it is compiled.

So in the processes that are reut's alone (the console script, ``python -m reut``, a sweep's
fork server and its workers, :func:`own_process`) the probe is skipped, once, before the first
kernel: ``numba.np.arraymath`` is imported with the probe answering "absent", and the probe
is put back at once. In any other process (a user's script, a notebook, the test suite's
in-process calls) nothing is changed: reut does not alter a library the user's own code may
use. No library does this; it is written here, and it does nothing when numba's internals are
not as expected (another numba version): the import then probes as usual.
"""

from __future__ import annotations

import sys

_OWN = False


def own_process() -> None:
    """Mark this process as reut's alone (the command line, the fork server)."""
    global _OWN
    _OWN = True


def before_first_kernel() -> None:
    """Import ``numba.np.arraymath`` without its BLAS probe, in a process of reut's own whose
    first kernel is about to load; a no-op in any other process, after the first time, and
    when numba is not as expected."""
    if not _OWN or "numba.np.arraymath" in sys.modules:
        return
    try:
        from numba.np import linalg
    except ImportError:  # pragma: no cover - another numba
        return
    probe = getattr(linalg, "ensure_blas", None)
    if not callable(probe):  # pragma: no cover - another numba
        return

    def absent() -> None:
        raise ImportError("BLAS probe skipped by reut (its kernels do not call BLAS)")

    linalg.ensure_blas = absent
    try:
        import numba.np.arraymath as arraymath
    except Exception:  # pragma: no cover - another numba: its own import says why, later
        return
    finally:
        linalg.ensure_blas = probe
    if getattr(arraymath, "ensure_blas", None) is absent:
        arraymath.ensure_blas = probe

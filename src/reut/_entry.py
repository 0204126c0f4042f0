"""The ``reut`` console script's entry point: the command line, with Ctrl-C during start-up.

The console script imports this small module, not :mod:`reut.cli`, so that an interrupt while
the command line's modules load (argparse, json, the subcommands) ends like one during a run,
``reut: interrupted`` and exit status 130, instead of a traceback.
"""

from __future__ import annotations

import sys  # built in; signal (enum, functools, collections: a few ms) is imported below


def main() -> int:
    """Run :func:`reut.cli.main`; exit status 130 on Ctrl-C while it is being imported, or
    before or after its own handlers (:func:`reut.cli.main` says the others)."""
    try:
        import signal

        from ._numba_start import own_process
        from .cli import interrupted
        from .cli import main as cli_main
    except BaseException as exc:
        if interrupt_behind(exc) is None:
            raise
        print("reut: interrupted", file=sys.stderr)
        return 130
    try:
        own_process()
        status = cli_main()
    except BaseException as exc:
        interrupt = interrupt_behind(exc)
        if interrupt is None:
            raise
        return interrupted(interrupt)
    # done: a Ctrl-C now would only interrupt the interpreter's own clean-up, and print
    # "Exception ignored ... KeyboardInterrupt" after the command's output
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return status


def interrupt_behind(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt (Ctrl-C, or :class:`reut.cli.Terminated`) behind ``exc``, if any, else
    None: Python reports one raised where it cannot propagate as another error with it as the
    cause (a SystemError from numba's compiled code, a RuntimeError from a class being made,
    ``__set_name__``, while a module loads)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None

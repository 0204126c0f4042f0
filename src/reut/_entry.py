"""The ``reut`` console script's entry point: the command line, with Ctrl-C during start-up.

The console script imports this small module, not :mod:`reut.cli`, so that an interrupt while
the command line's modules load (argparse, json, the subcommands) ends like one during a run,
``reut: interrupted`` and exit status 130, instead of a traceback.
"""

from __future__ import annotations

import signal
import sys


def main() -> int:
    """Run :func:`reut.cli.main`; exit status 130 on Ctrl-C while it is being imported."""
    try:
        from ._numba_start import own_process
        from .cli import main as cli_main
    except KeyboardInterrupt:
        print("reut: interrupted", file=sys.stderr)
        return 130
    own_process()
    status = cli_main()
    # done: a Ctrl-C now would only interrupt the interpreter's own clean-up, and print
    # "Exception ignored ... KeyboardInterrupt" after the command's output
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return status

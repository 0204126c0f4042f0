"""Subcommand of the browser app: ``reut explore``."""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
import textwrap

from .cli import add_column_options, column_from_args, finite, integer
from .errors import ParameterError

_EPILOG = """\
examples:
  reut explore                      # the rig of App. B, opens the browser
  reut explore --port 0 --no-browser
  reut explore --set c1=0 --set c2=0 --save-dir runs/
  reut explore --config reut-explore-1.toml --load reut --P 12  # a saved page, reopened

The page is served on 127.0.0.1 only, until Ctrl-C. Every parameter of the column is a slider
with its unit; the loci, the stability chart and the table of critical loads follow each move
(the values `reut critical` prints for the same parameters). "simulate" runs the friction
model at P0 = the marked load P [N] and plays it; "save" writes the parameters as a TOML file
that --config reads, and the figures as PNG and SVG, into --save-dir; a comment in the file
gives the command that reopens the page as it was (--load, --P, --links).
"""


def register(sub) -> None:
    """Add ``explore`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "explore",
        help="the column in the browser: sliders, live loci, chart and critical loads, "
             "simulation [SI units]",
        description=textwrap.fill(
            "Serve an interactive explorer of the column on http://127.0.0.1:PORT/ (a Bokeh "
            "server) and open it in the browser. All quantities SI; loads in newtons [N].", 79),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_column_options(p, chain=False)  # N equal links are chosen in the page
    p.add_argument("--port", type=integer("--port", "an integer from 0 to 65535 (0: any free "
                                                    "port)"), default=5006,
                   help="TCP port on 127.0.0.1, 0 to 65535 (0: any free port; default 5006)")
    p.add_argument("--load", choices=("dead", "ziegler", "contact", "reut"), default="reut",
                   help="the page's starting load (default: reut)")
    p.add_argument("--P", type=finite("--P", "N"), default=None, metavar="NEWTONS",
                   help="the starting marked load [N] (default 15 N; moved into the page's "
                        "range, -1.5 to 6 k1/l1, with a note)")
    p.add_argument("--links", type=integer("--links", "an integer from 2 to 6"), default=2,
                   metavar="N", help="the starting number of links, 2 to 6 (the page's chain: "
                                     "N equal links of the first's; default 2)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--save-dir", default=".", metavar="FOLDER",
                   help="where 'save' writes the parameters and figures, made if the "
                        "folder above it exists (default: the current folder)")
    p.set_defaults(func=run_explore)


def run_explore(args: argparse.Namespace) -> int:
    """``reut explore``: serve until interrupted.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        Exit status 0 after Ctrl-C (bad input raises ParameterError, exit 2).
    """
    from pathlib import Path

    from .explore import serve

    if not 0 <= args.port <= 65535:
        raise ParameterError(f"--port {args.port}: allowed: 0 to 65535 (0: any free port)")
    folder = Path(args.save_dir) if args.save_dir else None
    # a new folder is made (as reut reproduce --out makes its own) where the one above exists
    make = folder is not None and not folder.exists() and folder.parent.is_dir()
    probe = folder.parent if make else folder
    if folder is None or not probe.is_dir():
        raise ParameterError(f"--save-dir {args.save_dir!r} is not a folder; allowed: a folder "
                             "this user can write (made if the folder above it exists)")
    try:  # a file made and removed: the permission bits alone do not tell (root, /proc)
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise ParameterError(f"--save-dir {args.save_dir!r} cannot be written (a test file "
                             f"could not be made there: {exc.strerror or exc}); allowed: a "
                             "folder this user can write (made if the folder above it "
                             "exists)") from None
    column = column_from_args(args)
    from .explore import page_options

    page_options(args.load, args.P, args.links)  # before the folder is made
    if make:  # after every check of the input, so that a refusal leaves nothing behind
        folder.mkdir(exist_ok=True)

    def ready(url: str) -> None:
        print(f"reut explore: serving {url} (Ctrl-C to stop)", flush=True)

    try:
        serve(port=args.port, open_browser=not args.no_browser, base=column,
              save_dir=args.save_dir, ready=ready, load=args.load, P=args.P, links=args.links)
    except KeyboardInterrupt as exc:  # Ctrl-C, the way to stop it, says 0; a signal, 128 + it
        signum = getattr(exc, "signum", None)  # reut.cli.Terminated (by its attribute: run as
        if signum is not None:                 # `python -m reut.cli`, that is __main__'s class)
            print(f"reut explore: stopped ({signal.Signals(signum).name})", file=sys.stderr)
            return 128 + signum
        print("reut explore: stopped", file=sys.stderr)
    except ParameterError:  # e.g. the port in use: the folder made above is taken back
        if make and not any(folder.iterdir()):
            folder.rmdir()
        raise
    return 0

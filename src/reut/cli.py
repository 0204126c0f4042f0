"""Command line: a thin layer that parses, calls the public API, formats, and maps errors.

Every bad input (:class:`~reut.errors.ParameterError`, a bad option) becomes one line on stderr
and exit status 2; a numerical failure (:class:`~reut.errors.IntegrationError`,
:class:`~reut.errors.ConvergenceError`) one line and exit status 1, as does an identification
whose fit its criteria reject (:class:`~reut.errors.FitRejectedError`: "fit rejected"); never a
traceback. The
API's messages name its keywords (``samples=N``); while a command runs, a message that refers
to another input names the option instead (``--samples N``, :func:`reut._checks.worded`), and
one that starts with the input given as an option is said with that option (:func:`_as_option`).
Subcommands live in ``reut.cli_*`` modules, each exposing
``register(subparsers)``; heavy libraries are imported inside the commands, so that
``reut critical`` starts fast.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import re
import signal
import sys
import warnings
from typing import Any

from ._io import write_atomic  # noqa: F401  (re-exported: reut.cli.write_atomic)
from .errors import (
    ConvergenceError,
    FitRejectedError,
    IntegrationError,
    ParameterError,
    ReutError,
    WorkerError,
)

__all__ = ["main", "add_column_options", "column_from_args", "structure_from_args",
           "rig_from_args", "write_atomic", "dump_json", "finite", "integer"]

#: Modules that add subcommands, in the order they appear in ``reut --help``.
COMMAND_MODULES = ("reut.cli_linear", "reut.cli_simulate", "reut.cli_sweep", "reut.cli_cycles",
                   "reut.cli_report", "reut.cli_identify", "reut.cli_explore")


class CLIError(ReutError):
    """A usage error found by the parser (unknown option, missing value...)."""


#: Negative numbers as values, exponents and -inf/-nan included (argparse alone would take
#: "-1e3" for an option).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.I)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that raises instead of printing usage and exiting, and takes options
    only as written in full: a prefix (``--P`` for ``--P0``, ``--t-e``) is an unknown option,
    not silently another one (and a sweep's stored command is the one the user typed)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # noqa: D401 - argparse API
        where = self.prog.removeprefix("reut").strip()
        raise CLIError(f"{where}: {message}" if where else message)


def add_column_options(parser: argparse.ArgumentParser, chain: bool | str = True) -> None:
    """Add ``--preset``, ``--config``, ``--set`` (and ``--chain`` unless ``chain`` is False)
    to a subcommand's parser. ``chain="refused"``: ``--chain`` is accepted but left out of
    the help, for a command that takes the two-link column only and says so when given a
    chain (:func:`column_from_args`), where argparse would only call it unrecognised."""
    from .column import PARAMETERS, preset_names

    units = ", ".join(f"{n} [{s.unit}]" for n, s in PARAMETERS.items())
    g = parser.add_argument_group("column parameters (SI units)")
    g.add_argument(
        "--preset",
        default=None,
        metavar="NAME",
        help=f"starting parameter set: {', '.join(preset_names())} (default: bigoni2020)",
    )
    g.add_argument(
        "--config",
        metavar="FILE",
        help="TOML file with any subset of the parameters (overrides the preset)",
    )
    g.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"override one parameter, repeatable; names and units: {units}",
    )
    if not chain:
        return
    g.add_argument(
        "--chain",
        metavar="FILE",
        help=argparse.SUPPRESS if chain == "refused" else
        "TOML file with a [chain] table of N links (lengths [m], densities [kg/m], "
        "joint_masses [kg], stiffnesses [N m/rad], viscosities [N m s/rad], blade_length [m], "
        "blade_density [kg/m]) instead of the column",
    )


def _parse_number(name: str, text: str):
    """The number in ``text`` (:func:`reut._checks.read_number`), or the text itself when it
    is no number at all, for the column to reject with its range."""
    from ._checks import read_number, shown

    try:
        return read_number(text)
    except ValueError as exc:
        if "not a number" in str(exc):
            return text if len(text) <= 40 else shown(text)
        raise ParameterError(f"--set {name}: {exc}; allowed: a decimal number such as 0.6, "
                             "or 0") from None


def _set_pairs(args) -> dict[str, Any]:
    changes: dict[str, Any] = {}
    for item in args.set:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--set {item!r} is not NAME=VALUE (e.g. --set k1=0.6)")
        if name in changes:
            raise ParameterError(f"--set {name}=... is given twice; allowed: each parameter "
                                 "once")
        changes[name] = _parse_number(name, text.strip())
    return changes


def structure_from_args(args: argparse.Namespace, rig: bool = True):
    """The :class:`~reut.chain.Chain` of ``--chain``, else the column of :func:`column_from_args`.

    With ``--chain``, ``--preset`` and ``--config`` are refused and ``--set`` takes only the
    friction rig's ``v_p``, ``mu_s``, ``mu_d``, ``eps`` (:func:`rig_from_args`; none when
    ``rig`` is False, for the commands without a friction load): the file holds the rest.
    """
    if getattr(args, "chain", None) is None:
        return column_from_args(args)
    from .chain import Chain

    for opt, value in (("--preset", args.preset), ("--config", args.config)):
        if value is not None:
            raise ParameterError(f"--chain holds every parameter of the chain; allowed: --chain "
                                 f"FILE without {opt}")
    if not rig and args.set:
        raise ParameterError(f"--set {args.set[0]}: with --chain the chain file holds every "
                             "parameter, and this command has no friction load for the rig's "
                             "v_p, mu_s, mu_d, eps")
    from .friction import RIG_PARAMETERS

    other = sorted(set(_set_pairs(args)) - set(RIG_PARAMETERS))
    if other:
        raise ParameterError(f"--set {other[0]}=...: with --chain, --set takes the friction "
                             f"rig's {', '.join(RIG_PARAMETERS)} only (the chain file holds "
                             "the rest)")
    return Chain.from_toml(args.chain)


def rig_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The friction rig's parameters given with ``--set`` for a chain (a column keeps its own)."""
    if getattr(args, "chain", None) is None:
        return {}
    from .friction import RIG_PARAMETERS

    return {k: v for k, v in _set_pairs(args).items() if k in RIG_PARAMETERS}


def column_from_args(args: argparse.Namespace):
    """Build the :class:`~reut.column.Column` from ``--preset``, ``--config`` and ``--set``."""
    from .column import Column

    if getattr(args, "chain", None) is not None:
        raise ParameterError(f"--chain {args.chain!r}: this command takes the two-link column "
                             "only; allowed: --preset, --config, --set")
    column = Column.preset(args.preset if args.preset is not None else "bigoni2020")
    if args.config is not None:
        if args.preset is not None:
            from .column import _read_config

            named = _read_config(args.config)[1]
            if named is not None and named != args.preset:
                raise ParameterError(
                    f"--preset {args.preset!r} and --config {args.config!r}, whose preset = "
                    f"{named!r}, name two presets (the file's would win); allowed: one of "
                    "them, or the same in both")
        column = Column.from_toml(args.config, base=column)
    changes = _set_pairs(args)
    if changes:
        column = column.replace(**changes)
    return column


def parameter_units(structure) -> dict[str, str]:
    """The unit of each entry of ``structure.to_dict()`` (a Column's parameter table, a
    Chain's keys), for the ``units`` block of the JSON outputs."""
    from .chain import CHAIN_KEYS, Chain
    from .column import PARAMETERS

    if isinstance(structure, Chain):
        return {k: spec[0] for k, spec in CHAIN_KEYS.items()}
    return {k: spec.unit for k, spec in PARAMETERS.items()}


def finite(what: str, unit: str):
    """An argparse ``type`` accepting a finite float, with a message naming ``what``."""

    def convert(text: str) -> float:
        from ._checks import read_number, shown

        try:
            value = read_number(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(
                f"{what} {exc}; allowed: a finite number [{unit}]") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(
                f"{what} {shown(text)} is not finite; allowed: a finite number [{unit}]"
            )
        return value

    return convert


def integer(what: str, allowed: str = "an integer of at most 18 digits"):
    """An argparse ``type`` accepting an integer written in ASCII digits (no ``0_5``); a
    refusal says ``allowed``: what the option takes."""

    def convert(text: str) -> int:
        from ._checks import read_integer

        try:
            return read_integer(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"{what} {exc}; allowed: {allowed}") from None

    return convert


def dump_json(obj: Any) -> str:
    """Serialise to JSON, rejecting NaN and infinities (never a silent NaN in output)."""
    return json.dumps(obj, indent=2, allow_nan=False) + "\n"


def build_parser() -> argparse.ArgumentParser:
    """The ``reut`` parser with every registered subcommand."""
    from . import __version__

    parser = _Parser(
        prog="reut",
        description=(
            "Elastic double pendulum (and chains of N links, continuous columns) under dead, "
            "Ziegler, frictionless-contact and Reut loads "
            "(Bigoni & Misseroni 2020). All quantities SI; loads in newtons [N], P > 0 "
            "compressive."
        ),
    )
    parser.add_argument("--version", action="version", version=f"reut {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``reut`` console script; returns the exit status."""
    if sys.stdout is None:  # started with stdout closed (`reut critical >&-`)
        print("reut: error: standard output is closed; allowed: an open stdout (a terminal, "
              "a file, a pipe)", file=sys.stderr)
        return 2
    stdout, sys.stdout = sys.stdout, _GuardedStream(sys.stdout)
    handlers = _catch_termination()
    try:
        return _main(argv)
    finally:
        sys.stdout = stdout
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised like Ctrl-C, so that every temporary file is removed on the
    way out (the handlers of :func:`reut._io.write_atomic` and of ``reproduce``)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _catch_termination() -> dict:
    """Turn SIGTERM and SIGHUP into :class:`Terminated` (main thread only); the old handlers."""
    import threading

    def raise_terminated(signum, frame):
        raise Terminated(signum)

    raise_terminated.reut_interrupts = True  # it raises: a compiled run stops for it

    old = {}
    if threading.current_thread() is not threading.main_thread():
        return old
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is not None:
            old[signum] = signal.signal(signum, raise_terminated)
    return old


#: Keywords of the Python functions that the commands pass their options to: a message
#: naming one (``t_end = -1 s is out of range``) names the option instead.
_OPTIONS = {"t_end": "--t-end", "rtol": "--rtol", "atol": "--atol", "P_measured": "--P",
            "eta": "--eta", "max_load": "--max-load", "method": "--method", "fps": "--fps",
            "speed": "--speed", "workers": "--workers", "chunk": "--chunk",
            "samples": "--samples", "seed": "--seed", "inertia": "--inertia",
            "max_frames": "--max-frames", "tip_mass_ratio": "--tip-mass-ratio", "to": "--to",
            "alpha0": "--alpha0", "omega0": "--omega0", "max_points": "--max-points"}


def _as_option(message: str, argv: list[str] | None) -> str:
    """``message`` with a leading keyword of the API replaced by the option the user gave."""
    given = sys.argv[1:] if argv is None else argv
    for name, option in _OPTIONS.items():
        if message.startswith(f"{name} = ") and any(a == option or a.startswith(option + "=")
                                                     for a in given):
            return option + message[len(name):]
    return message


def _main(argv: list[str] | None) -> int:
    from ._checks import COMMAND_LINE

    # a message of the API that refers to another input names its option, not its keyword
    wording = COMMAND_LINE.set(True)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        args.argv = list(sys.argv[1:] if argv is None else argv)  # the command, for records
        with warnings.catch_warnings():
            # one line on stderr: a warning is either harmless or becomes an error below
            warnings.simplefilter("ignore")
            status = int(args.func(args) or 0)
        sys.stdout.flush()  # a full disk or a closed pipe is reported here, not at exit
        return status
    except FitRejectedError as exc:  # a verdict on the data (reut identify), exit 1 too
        print(f"reut: fit rejected: {exc}", file=sys.stderr)
        return 1
    except (IntegrationError, ConvergenceError) as exc:
        print(f"reut: numerical failure: {exc}", file=sys.stderr)
        return 1
    except WorkerError as exc:  # not the input's fault: a worker was killed
        print(f"reut: error: {exc}", file=sys.stderr)
        return 1
    except ReutError as exc:
        print(f"reut: error: {_as_option(str(exc), argv)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `reut critical | head`
        _quiet_stdout()
        return 0
    except _StdoutFailed as failed:  # `> /dev/full`, an I/O error on the terminal
        _quiet_stdout()
        if isinstance(failed.error, BrokenPipeError):
            return 0
        print(f"reut: error: the output could not be written to stdout: "
              f"{failed.error.strerror or failed.error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM / SIGHUP (Terminated)
        return interrupted(exc)
    except FloatingPointError as exc:
        print(f"reut: numerical failure: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # never a traceback: one line, and a non-zero status
        from ._entry import interrupt_behind

        interrupt = interrupt_behind(exc)
        if interrupt is not None:
            return interrupted(interrupt)
        print(f"reut: internal error: {type(exc).__name__}: {exc} (please report it)",
              file=sys.stderr)  # fmt: skip
        return 1
    finally:
        COMMAND_LINE.reset(wording)


def interrupted(exc: KeyboardInterrupt) -> int:
    """Say that the command was interrupted by ``exc``; its exit status (130 for Ctrl-C,
    128 + the signal's number for :class:`Terminated`, told by its attribute: the module run
    as ``python -m reut.cli`` and the one imported have a class each)."""
    signum = getattr(exc, "signum", None)
    if signum is not None:
        print(f"reut: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + signum
    print("reut: interrupted", file=sys.stderr)
    return 130


class _StdoutFailed(Exception):
    """Writing to stdout failed with ``error`` (an :class:`OSError`)."""

    def __init__(self, error: OSError) -> None:
        super().__init__(str(error))
        self.error = error


class _GuardedStream:
    """stdout, whose write errors are told apart from every other :class:`OSError`."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def flush(self):
        try:
            return self._stream.flush()
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _quiet_stdout() -> None:
    """After a failed write to stdout: drop what is buffered, so that the interpreter's own
    flush at exit does not print a traceback ("Exception ignored ...")."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

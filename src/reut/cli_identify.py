"""Subcommands identifying the hinges from the rig's tests: ``reut identify buckling|decay``."""

from __future__ import annotations

import argparse
import math
import os
import re
import stat
import sys

from ._checks import real
from .cli import add_column_options, column_from_args, dump_json, finite
from .column import MAGNITUDE
from .errors import ConvergenceError, ParameterError
from .identify import DECAY_SIGNIFICANCE, MIN_OSCILLATIONS, MIN_R2, MIN_SAMPLES


def register(sub) -> None:
    """Add ``identify`` with its two tests to the subparsers ``sub``."""
    p = sub.add_parser(
        "identify",
        help="hinge stiffness [N m/rad] and viscosity [N m s/rad] from the rig's tests",
        description="Identification of the hinges as in Appendix B of the paper.",
    )
    tests = p.add_subparsers(dest="test", metavar="TEST", parser_class=type(p))
    tests.required = True
    b = tests.add_parser(
        "buckling",
        help="k = k1 = k2 [N m/rad] from a measured buckling load [N] (k1, given k2)",
        description="Stiffness k = k1 = k2 [N m/rad] matching a measured buckling load [N]; "
                    "with --k2 (the second hinge known, e.g. from identify decay), k1 alone.",
    )
    add_column_options(b, chain="refused")
    b.add_argument("--P", required=True, type=finite("buckling load P", "N"), metavar="NEWTONS",
                   help="measured buckling load [N]")  # fmt: skip
    b.add_argument("--load", choices=("dead", "contact"), default="dead",
                   help="load of the buckling test (default: dead)")  # fmt: skip
    b.add_argument("--k2", type=finite("--k2", "N m/rad"), metavar="NM_PER_RAD", default=None,
                   help="the second hinge's stiffness [N m/rad] where known (e.g. from "
                        "identify decay): then k1 alone is found; default k1 = k2")
    b.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    b.set_defaults(func=run_buckling)
    d = tests.add_parser(
        "decay",
        help="k2 [N m/rad] and c2 [N m s/rad] from free oscillations with bar 1 fixed",
        description=(
            "Fit a damped free oscillation to a CSV record of the second bar's rotation (bar 1 "
            "fixed) and report k2 [N m/rad] and c2 [N m s/rad]. The inertia is the column's M22 "
            "[kg m^2] unless --inertia is given. The record: a regular file of at most "
            f"{MAX_RECORD_BYTES // 2**20} MiB of UTF-8 text, comma-separated numeric columns, "
            f"an optional header line, '#' comments, at least {MIN_SAMPLES} rows, strictly "
            "increasing finite times [s] (any origin). The fit is accepted only when it is a "
            f"decaying oscillation that explains the record: R^2 >= --min-r2 (default "
            f"{MIN_R2:g}), decay rate > 0 by more than {DECAY_SIGNIFICANCE:g} standard errors, "
            f"at least {MIN_OSCILLATIONS:g} oscillations above the noise, at least 5 samples "
            "per fitted period (this catches some aliases, not all: a record sampled below "
            "twice its frequency is exactly a slower damped oscillation, which no fit can tell "
            "from the true one; sample at 10 or more points per expected period). Residuals "
            "that are not white (a second mode, a drift, dry "
            "friction) widen the errors and print a note. Exit status 0: accepted; 1: the "
            "record is not a free decay (or the fit failed); 2: bad input (the file, an "
            "option)."
        ),
    )
    add_column_options(d, chain="refused")
    d.add_argument("file", metavar="FILE.csv",
                   help=f"CSV text (at most {MAX_RECORD_BYTES // 2**20} MiB) with an optional "
                        "header line; time [s] and rotation [rad] columns")  # fmt: skip
    d.add_argument("--t-col", type=_index("--t-col"), default=0, metavar="N",
                   help="index of the time column [s] (default 0)")  # fmt: skip
    d.add_argument("--angle-col", type=_index("--angle-col"), default=1, metavar="N",
                   help="index of the rotation column [rad] (default 1)")  # fmt: skip
    d.add_argument("--inertia", type=_checked("inertia", "kg m^2", "positive", MAGNITUDE),
                   metavar="KG_M2",
                   help="moment of inertia about the hinge [kg m^2], magnitude 1e-15 to 1e15 "
                        "(default: M22)")  # fmt: skip
    d.add_argument("--min-r2", type=_checked("--min-r2", "-", "unit_interval"), default=MIN_R2,
                   metavar="R2",
                   help=f"smallest coefficient of determination R^2 accepted, in (0, 1] "
                        f"(default {MIN_R2:g})")  # fmt: skip
    d.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    d.set_defaults(func=run_decay)


def _index(option: str):
    """An argparse ``type``: a column index, ASCII digits only (no ``1_0``, no other scripts)."""

    def convert(text: str) -> int:
        if not re.fullmatch(r"\d{1,9}", text.strip(), re.A):
            raise argparse.ArgumentTypeError(f"{option} = {_shown(text)} is not a column "
                                             "index; allowed: 0, 1, 2, ...")  # fmt: skip
        return int(text)

    return convert


def _checked(what: str, unit: str, rule: str, magnitude=None):
    """An argparse ``type``: a finite float in the range of :func:`reut._checks.real`."""
    number = finite(what, unit)

    def convert(text: str) -> float:
        try:
            return real(what, number(text), unit, rule, magnitude)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return convert


def _refuse_identified(args, names, command: str) -> str | None:
    """Refuse ``--set`` of a parameter the command identifies: its value would be ignored.
    A ``--config`` file that sets one is read; the note returned says those values are not
    used (a file holds every parameter, as the explorer's save does; refusing it made a
    saved rig unidentifiable without editing the file), for the caller to print once the
    identification has succeeded (a refused command says one line). A ``--preset`` only
    starts the column."""
    from ._checks import _brief
    from .cli import _set_pairs
    from .column import _read_config

    what = (f"{' and '.join(names)} are what identify {command} finds"
            if not command.endswith("--k2") else
            f"identify {command} finds k1 and --k2 gives k2")
    given = [name for name in _set_pairs(args) if name in names]
    if given:
        raise ParameterError(f"--set {given[0]}=...: {what}; allowed: --set of the other "
                             "parameters")  # fmt: skip
    if args.config is None:
        return None
    values, _ = _read_config(args.config)
    given = [name for name in names if name in values]
    if not given:
        return None
    held = ", ".join(f"{name} = {_brief(values[name])}" for name in given)
    return f"reut: note: --config {str(args.config)!r} sets {held}, not used: {what}"


def run_buckling(args: argparse.Namespace) -> int:
    """``reut identify buckling``."""
    from .identify import stiffness_from_buckling

    note = _refuse_identified(args, ("k1", "k2"),
                              "buckling" if args.k2 is None else "buckling --k2")
    column = column_from_args(args)
    k = stiffness_from_buckling(column, args.P, args.load, k2=args.k2)
    if note is not None:
        print(note, file=sys.stderr)
    k2 = k if args.k2 is None else args.k2
    if args.json:  # k: the one stiffness of equal hinges, null where k2 is given
        sys.stdout.write(dump_json({"load": args.load, "P": args.P,
                                    "k": k if args.k2 is None else None, "k1": k, "k2": k2,
                                    "k2_given": args.k2 is not None,
                                    "units": {"P": "N", "k": "N m/rad", "k1": "N m/rad",
                                              "k2": "N m/rad"}}))  # fmt: skip
    elif args.k2 is None:
        print(f"buckling load {args.P:.6g} N ({args.load}): k1 = k2 = {k:.6g} N m/rad")
    else:
        print(f"buckling load {args.P:.6g} N ({args.load}), k2 = {k2:.6g} N m/rad given: "
              f"k1 = {k:.6g} N m/rad")
    return 0


#: Largest record ``identify decay`` reads [bytes]: about a million rows of time and angle.
MAX_RECORD_BYTES = 32 * 2**20

#: A decimal number as a logger writes it: ASCII digits, optional sign, point and exponent.
_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.A)
#: Any character that no data line of plain decimal numbers holds.
_ODD = re.compile(r"[^0-9eE+\-.,\s]")
_NONFINITE = re.compile(r"[+-]?(inf|infinity|nan)", re.I | re.A)

_ALLOWED = (f"allowed: a regular file of at most {MAX_RECORD_BYTES // 2**20} MiB of UTF-8 "
            "text, comma-separated numeric columns (an optional header line, '#' comments)")


def _shown(text: str) -> str:
    """``text`` quoted for a message, cut to 40 characters (a huge field is not echoed)."""
    return repr(text) if len(text) <= 40 else repr(text[:40]) + f"... ({len(text)} characters)"


def _shown_path(path: str) -> str:
    """A file name quoted for a message; a very long one by its last 200 characters."""
    return repr(path) if len(path) <= 300 else f"...{path[-200:]!r} ({len(path)} characters)"


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe"),
                       (stat.S_ISSOCK, "a socket")):  # fmt: skip
        if test(mode):
            return name
    return "not a regular file"  # pragma: no cover - doors, whiteouts


def _read_text(path: str) -> str:
    """The file's text: a regular file, at most MAX_RECORD_BYTES, UTF-8, no NUL bytes."""
    if not path.strip():
        raise ParameterError(f"file {path!r}: the name is empty; {_ALLOWED}")
    name = f"file {_shown_path(path)}"
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        raise ParameterError(f"{name} does not exist; {_ALLOWED}") from None
    except ValueError:  # a NUL character in the name
        raise ParameterError(f"{name}: the name contains a NUL character; {_ALLOWED}") from None
    except OSError as exc:
        raise ParameterError(f"{name} cannot be read: {exc.strerror}") from None
    if not stat.S_ISREG(st.st_mode):  # never opened: /dev/zero, a pipe, a directory
        raise ParameterError(f"{name} is {_kind(st.st_mode)}; {_ALLOWED}")
    if st.st_size > MAX_RECORD_BYTES:
        raise ParameterError(f"{name} has {st.st_size} bytes, more than the limit of "
                             f"{MAX_RECORD_BYTES}; {_ALLOWED}")  # fmt: skip
    try:
        # O_NONBLOCK: should the name be replaced by a pipe after the stat, no wait for a writer
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            regular = stat.S_ISREG(os.fstat(fh.fileno()).st_mode)
            raw = fh.read(MAX_RECORD_BYTES + 1) if regular else b""
    except FileNotFoundError:
        raise ParameterError(f"{name} does not exist; {_ALLOWED}") from None
    except OSError as exc:
        raise ParameterError(f"{name} cannot be read: {exc.strerror}") from None
    if not regular:
        raise ParameterError(f"{name} is not a regular file; {_ALLOWED}")
    if len(raw) > MAX_RECORD_BYTES:
        raise ParameterError(f"{name} has more than {MAX_RECORD_BYTES} bytes; {_ALLOWED}")
    if not raw.strip():
        raise ParameterError(f"{name} is empty; {_ALLOWED}")
    if b"\0" in raw:
        raise ParameterError(f"{name} is binary (it contains NUL bytes), not text; {_ALLOWED}")
    try:
        # every line ending read as one: CR LF (Windows) and a lone CR (old Mac OS; its file
        # was one line, "'0.1\r0.002' is not a number", hostile review) as LF
        return raw.decode("utf-8-sig").replace("\r\n", "\n").replace("\r", "\n")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{name} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                             f"{exc.start}); {_ALLOWED}") from None  # fmt: skip


def _number(name: str, lineno: int, option: str, col: int, field: str) -> float:
    where = f"{name}, line {lineno}, column {col} ({option} {col})"
    if _DECIMAL.fullmatch(field):
        x = float(field)
        if math.isfinite(x):
            return x
        raise ParameterError(f"{where}: {_shown(field)} is beyond the largest double "
                             "(about 1.8e308); allowed: finite decimal numbers")  # fmt: skip
    if _NONFINITE.fullmatch(field):
        raise ParameterError(f"{where}: {_shown(field)} is not finite; allowed: finite decimal "
                             "numbers")  # fmt: skip
    raise ParameterError(f"{where}: {_shown(field)} is not a number; allowed: decimal numbers "
                         "such as -1.5e-3")  # fmt: skip


def _columns(name: str, first: list[str], tcol: int, acol: int) -> None:
    for option, col in (("--t-col", tcol), ("--angle-col", acol)):
        if col >= len(first):
            hint = ("; a file of one column: are its values separated by commas?"
                    if len(first) == 1 else "")
            raise ParameterError(f"{option} = {col} is out of range; allowed: 0 to "
                                 f"{len(first) - 1} (the columns of {name}{hint})")  # fmt: skip


def _fast(text: str, tcol: int, acol: int):
    """The two columns by numpy's parser when the data lines hold only digits, signs, points,
    exponents, commas and spaces and every check passes; else None (the slow reader then
    finds the line at fault)."""
    import io

    import numpy as np

    head, data = _first_line(text)
    if head is None or "#" in data or _ODD.search(data):
        return None
    fields = [f.strip() for f in head.split(",")]
    if any(_DECIMAL.fullmatch(f) for f in fields):  # no header line: the first row is data
        if _ODD.search(head):
            return None
        data = head + "\n" + data
    rows = [ln for ln in data.split("\n") if ln.strip()]
    if data.count(",") != (len(fields) - 1) * len(rows) or max(tcol, acol) >= len(fields):
        return None
    try:
        cols = np.loadtxt(io.StringIO(data), delimiter=",", usecols=(tcol, acol), ndmin=2)
    except ValueError:
        return None
    if cols.shape[0] != len(rows) or not np.all(np.isfinite(cols)):
        return None
    t, a = cols[:, 0].copy(), cols[:, 1].copy()
    if t.size < MIN_SAMPLES or np.any(np.diff(t) <= 0):
        return None
    return t, a


def _first_line(text: str):
    """The first line that is neither blank nor a ``#`` comment, and the text after it."""
    start = 0
    while start <= len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        line = text[start:end].strip()
        if line and not line.startswith("#"):
            return line, text[end + 1 :]
        start = end + 1
    return None, ""


#: A unit in a header field: ``t [ms]``, ``angle (deg)``.
_UNIT = re.compile(r"[\[(]\s*([^\])]*?)\s*[\])]")
#: A unit after a solidus (ISO 80000's ``t/ms``) or an underscore (``time_ms``): a known unit
#: of time or angle only, so that ``alpha_2`` is a name, not a unit.
_SUFFIX = re.compile(r"[/_]\s*([A-Za-z\u00b5]+)\s*$")
_KNOWN_UNITS = {"s", "sec", "secs", "second", "seconds", "ms", "us", "\u00b5s", "ns", "min",
                "h", "hr", "rad", "radian", "radians", "mrad", "urad", "deg", "degree",
                "degrees"}
#: The units a header may give each column (the record is read in SI).
_SI = {"--t-col": ("time", ("s", "sec", "secs", "second", "seconds"), "seconds, 't [s]'"),
       "--angle-col": ("rotation", ("rad", "radian", "radians"), "radians, 'alpha2 [rad]'")}


def _header_unit(field: str) -> str | None:
    """The unit a header field names (``t [ms]``, ``t (ms)``, ``t/ms``, ``time_ms``), or
    None."""
    found = _UNIT.search(field)
    if found is not None:
        return found.group(1)
    found = _SUFFIX.search(field)
    if found is not None and found.group(1).lower() in _KNOWN_UNITS:
        return found.group(1)
    return None


def _check_header_units(name: str, header: str, tcol: int, acol: int) -> None:
    """Refuse a header that names a unit other than seconds for the time column or radians
    for the rotation: a time in ms was read as seconds without a word (k2 a million times too
    small, accepted with R^2 = 1; hostile review). A header without a unit is read as SI."""
    fields = [f.strip() for f in header.split(",")]
    if any(_DECIMAL.fullmatch(f) for f in fields):
        return  # no header line
    for option, col in (("--t-col", tcol), ("--angle-col", acol)):
        if col >= len(fields):
            continue
        unit = _header_unit(fields[col])
        what, allowed, example = _SI[option]
        if unit is not None and unit.lower() not in allowed:
            raise ParameterError(
                f"{name}: the {what} column ({option} {col}) is headed {fields[col]!r}, in "
                f"{unit!r}; allowed: the {what} in {example} (convert the column; "
                "a header without a unit is read as SI)")


def _read_csv(path: str, tcol: int, acol: int):
    """Time [s] and rotation [rad] columns of a CSV record, every problem one ParameterError
    naming the file (and the line) and what is allowed."""
    import numpy as np

    for option, col in (("--t-col", tcol), ("--angle-col", acol)):
        if col < 0:
            raise ParameterError(f"{option} = {col} is out of range; allowed: a column index "
                                 ">= 0")  # fmt: skip
    if tcol == acol:
        raise ParameterError(f"--t-col and --angle-col are both {tcol}; allowed: two different "
                             "columns")  # fmt: skip
    text = _read_text(path)
    name = f"file {_shown_path(path)}"
    header, _ = _first_line(text)
    if header is not None:
        _check_header_units(name, header, tcol, acol)
    fast = _fast(text, tcol, acol)
    if fast is not None:
        return fast
    times: list[float] = []
    angles: list[float] = []
    lines: list[int] = []
    width = None
    for lineno, line in enumerate(text.split("\n"), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if width is None:
            width = len(fields)
            _columns(name, fields, tcol, acol)
            if not any(_DECIMAL.fullmatch(f) for f in fields):
                continue  # the header line
        elif len(fields) != width:
            raise ParameterError(f"{name}, line {lineno}: {len(fields)} comma-separated fields,"
                                 f" but {width} on the first line; {_ALLOWED}")  # fmt: skip
        times.append(_number(name, lineno, "--t-col", tcol, fields[tcol]))
        angles.append(_number(name, lineno, "--angle-col", acol, fields[acol]))
        lines.append(lineno)
    if len(times) < MIN_SAMPLES:
        raise ParameterError(f"{name} has {len(times)} data rows; allowed: at least "
                             f"{MIN_SAMPLES} rows of time [s] and rotation [rad]")  # fmt: skip
    t = np.array(times)
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise ParameterError(f"{name}, line {lines[k]}: time {float(t[k])!r} s is not after "
                             f"the previous row's {float(t[k - 1])!r} s; allowed: strictly "
                             "increasing times [s]")  # fmt: skip
    return t, np.array(angles)


def run_decay(args: argparse.Namespace) -> int:
    """``reut identify decay``."""
    from .identify import MODEL, UNITS, fit_free_decay, second_bar_inertia

    note = _refuse_identified(args, ("k2", "c2"), "decay")
    column = column_from_args(args)
    t, angle = _read_csv(args.file, args.t_col, args.angle_col)
    if args.inertia is not None:
        J, source = args.inertia, "--inertia"
    else:
        J, source = second_bar_inertia(column), "M22 of the column"
    try:
        fit = fit_free_decay(t, angle, J, min_r2=args.min_r2)
    except (ConvergenceError, ParameterError) as exc:  # name the file in the one line
        raise type(exc)(f"file {_shown_path(args.file)}: {exc}") from None
    if fit.model_note:
        print(f"reut: note: {fit.model_note}", file=sys.stderr)
    if note is not None:
        print(note, file=sys.stderr)
    k_col = column.k2
    if k_col > 0 and not 1e-2 <= fit.stiffness / k_col <= 1e2:  # ms read as s: x1e-6
        print(f"reut: note: the identified k2 = {fit.stiffness:.4g} N m/rad is "
              f"{fit.stiffness / k_col:.3g} times the column's k2 = {k_col:.4g} N m/rad: are "
              "the times in seconds and the inertia the bar's?", file=sys.stderr)
    thresholds = {"min_r_squared": args.min_r2, "min_oscillations": MIN_OSCILLATIONS,
                  "decay_significance": DECAY_SIGNIFICANCE}  # fmt: skip
    if args.json:
        doc = {"file": args.file, "model": MODEL, "inertia_source": source, **fit.to_dict(),
               "thresholds": thresholds, "units": UNITS}  # fmt: skip
        sys.stdout.write(dump_json(doc))
        return 0
    print(
        f"free decay of {_shown_path(args.file)}: {fit.verdict} (R^2 = {fit.r_squared:.6g} >= "
        f"{args.min_r2:g}; decay rate sigma = {fit.decay_rate:.6g} +- "
        f"{fit.decay_rate_std:.2g} [1/s] > {DECAY_SIGNIFICANCE:g} standard errors; "
        f"{fit.oscillations:g} oscillations >= {MIN_OSCILLATIONS:g})\n"
        f"  k2 = {fit.stiffness:.6g} +- {fit.stiffness_std:.2g} [N m/rad]\n"
        f"  c2 = {fit.viscosity:.6g} +- {fit.viscosity_std:.2g} [N m s/rad]\n"
        f"  J = {J:.6g} [kg m^2] ({source})\n"
        f"  w_n = {fit.natural_frequency:.6g} [rad/s], w_d = {fit.damped_frequency:.6g} "
        f"[rad/s], zeta = {fit.damping_ratio:.4g} [-], log decrement "
        f"{fit.log_decrement:.4g} [-]\n"
        f"  {MODEL}: t0 = {fit.time_origin:.10g} [s], A = {fit.amplitude:.6g} [rad], "
        f"phi = {fit.phase:.6g} [rad], theta_inf = {fit.offset:.6g} [rad]\n"
        f"  rms residual {fit.residual_rms:.3g} [rad] ({fit.relative_rms:.3g} of A), "
        f"{fit.samples} samples"
        + (f", {fit.clipped_samples} of them at the record's largest or smallest value left out "
           "of the fit (a saturated sensor)" if fit.clipped_samples else "")
    )
    return 0

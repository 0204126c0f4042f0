"""Subcommands of the report and the figures: ``reut reproduce``, ``reut plot``, ``reut animate``.

``reut plot KIND`` and ``reut animate`` take the column options of ``reut critical``
(``--preset/--config/--set``) and, for the simulated figures, the load, initial state and
integration options of ``reut simulate`` (same names, units and meaning), and write the figures
of ``reut reproduce`` for any parameters. Files are written atomically; bad input exits with
status 2 and one line on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._io import check_output, check_printable
from .animate import MAX_FRAMES as MAX_ANIMATION_FRAMES
from .cli import add_column_options, finite, rig_from_args, structure_from_args
from .cli_simulate import add_simulation_options, make_load
from .errors import NoFlutterError, ParameterError

LINEAR_KINDS = ("loci", "chart", "paradox", "thresholds", "loop")
SIM_KINDS = ("history", "snapshots", "phase", "friction")
_FORMATS = ("png", "svg", "pdf")
#: Unit of the hinge viscosities c1, c2 (torque per angular velocity), as in reut.column.
_VISC = "N m s/rad"
#: Upper bounds of the grid sizes: beyond them the arrays no longer fit a usual memory
#: (``--grid 4096 4096`` takes about 2 GB and 16 s; ``100000 100000`` would take terabytes).
MAX_GRID = 4096  # reut.plot.MAX_CHART, the API's (not imported here: plot is heavy)
MAX_LOADS = 100_000
MAX_DRAWINGS = 64


def _count(what: str, hi: int, lo: int = 2):
    """An argparse ``type``: an integer in ``[lo, hi]``, the message naming ``what``."""

    def convert(text: str) -> int:
        from ._checks import read_integer

        try:
            value = read_integer(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"{what} {exc}; allowed: {lo} to {hi}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{what} = {value}; allowed: {lo} to {hi}")
        return value

    return convert


def _number(what: str, unit: str, allowed: str, ok):
    """An argparse ``type``: a finite float with ``ok(value)``, else ``allowed`` in the message."""
    import math

    def convert(text: str) -> float:
        from ._checks import read_number, shown

        try:
            value = read_number(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"{what} {exc}; allowed: {allowed}") from None
        if not (math.isfinite(value) and ok(value)):
            raise argparse.ArgumentTypeError(
                f"{what} = {shown(text)[1:-1]} [{unit}] is out of range; allowed: {allowed}")
        return value

    return convert


def _viscosity_options(k) -> None:
    k.add_argument(
        "--c-max",
        type=_number("--c-max", _VISC, f"a number > 0 [{_VISC}]", lambda v: v > 0),
        metavar="C",
        help=f"largest viscosity [{_VISC}] (default max(4 c1, 0.05))",
    )
    k.add_argument(
        "--ratio",
        type=_number("--ratio", "-", "a number >= 0", lambda v: v >= 0),
        default=None,
        help="c2 / c1 (default the column's own, 1 when c1 = c2 = 0, refused without --ratio "
        "when c1 = 0 < c2; with --chain the file's "
        "pattern of viscosities is used, or the stiffnesses' when the chain is undamped)",
    )


def _out_option(p, default: str, what: str) -> None:
    p.add_argument(
        "--out",
        default=default,
        metavar="FILE",
        help=f"output {what} (default: {default}); its folder must exist",
    )


def register(sub) -> None:
    """Add ``reproduce``, ``plot`` and ``animate`` to the subparsers.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``reut`` parser's subcommands.
    """
    r = sub.add_parser(
        "reproduce",
        help="regenerate the whole paper: numbers.json, figures, animations, report.html",
        description=(
            "Recompute every number and every theoretical and simulated figure of Bigoni & "
            "Misseroni (2020), cited with the article's numbering (Eq. (34), Fig. 8, App. B), "
            "and write DIR/report.html (self-contained: the verdict, the numbers, the coverage "
            "of every figure, equation, table and appendix, the figures, the animations, the "
            "assumptions, the provenance), DIR/numbers.json (byte-identical on re-runs but for "
            "its provenance), DIR/figures/*.svg|png|csv (each figure and the data it draws), "
            "DIR/animations/*.mp4|gif and DIR/docs/dynamics.html. Progress on stderr, stage by "
            "stage."
        ),
    )
    r.add_argument(
        "--out",
        default="out",
        metavar="DIR",
        help="output folder (default: out); created if missing, its parent must exist. "
        "Written in a temporary folder inside it and moved into place at the end, so that an "
        "interrupted run leaves the previous report intact; DIR/figures, DIR/animations and "
        "DIR/docs are replaced as a whole",
    )
    r.add_argument(
        "--quick",
        action="store_true",
        help="reduced figure resolution and fewer animation frames (tests); the "
        "numbers are unaffected",
    )
    r.add_argument(
        "--no-mp4",
        action="store_true",
        help="do not try MP4 animations even where imageio-ffmpeg is installed",
    )
    r.set_defaults(func=run_reproduce)

    p = sub.add_parser(
        "plot",
        help="write one figure of the report for any parameters (PNG, SVG or PDF)",
        description="Write one of the report's figures for the given column and load. "
        "The format follows the suffix of --out (.png, .svg, .pdf).",
    )
    kinds = p.add_subparsers(dest="kind", metavar="KIND", parser_class=type(p))
    kinds.required = True

    k = kinds.add_parser("loci", help="eigenvalue loci Re s [1/s], Im s [rad/s] against P [N]")
    add_column_options(k)
    k.add_argument(
        "--load",
        action="extend",
        nargs="+",
        choices=("dead", "ziegler", "contact", "reut"),
        metavar="LOAD",
        help="loads to draw, one or more, as reut critical takes them (--load ziegler reut or "
        "--load ziegler --load reut; default: all four)",
    )
    k.add_argument(
        "--range",
        nargs=2,
        type=finite("load range bound", "N"),
        metavar=("PMIN", "PMAX"),
        help="load range [N] (default -1.5 to 6 k1/l1)",
    )
    k.add_argument(
        "--n",
        type=_count("--n", MAX_LOADS),
        default=801,
        help=f"number of loads, 2 to {MAX_LOADS} (default 801)",
    )
    _out_option(k, "loci.png", "figure")
    k.set_defaults(func=run_plot)

    k = kinds.add_parser(
        "chart", help=f"regimes in the (c, P) plane, c1 = c2 = c [{_VISC}], P [N]"
    )
    add_column_options(k)
    k.add_argument(
        "--load",
        default="reut",
        choices=("dead", "ziegler", "contact", "reut"),
        help="load (default: reut)",
    )
    _viscosity_options(k)
    k.add_argument(
        "--range",
        nargs=2,
        type=finite("load range bound", "N"),
        metavar=("PMIN", "PMAX"),
        help="load range [N] (default 0 to 6 k1/l1)",
    )
    k.add_argument(
        "--grid",
        nargs=2,
        type=_count("--grid", MAX_GRID),
        default=(401, 301),
        metavar=("NP", "NC"),
        help=f"grid size in P and c, each 2 to {MAX_GRID} (default 401 301)",
    )
    _out_option(k, "chart.png", "figure")
    k.set_defaults(func=run_plot)

    k = kinds.add_parser(
        "paradox", help=f"Ziegler paradox: flutter load [N] against c [{_VISC}]"
    )
    add_column_options(k)
    k.add_argument(
        "--load", default="reut", choices=("ziegler", "reut"), help="load (default: reut)"
    )
    _viscosity_options(k)
    _out_option(k, "paradox.png", "figure")
    k.set_defaults(func=run_plot)

    k = kinds.add_parser(
        "thresholds", help="Fig. 8: predicted intervals [N] and the measured loads"
    )
    add_column_options(k, chain="refused")
    _out_option(k, "thresholds.png", "figure")
    k.set_defaults(func=run_plot)

    k = kinds.add_parser("loop", help="work [J] of the Reut and dead forces over a closed loop")
    add_column_options(k, chain="refused")
    k.add_argument(
        "--P",
        type=finite("--P", "N"),
        default=15.0,
        metavar="NEWTONS",
        help="load [N] (default 15)",
    )
    _out_option(k, "loop.png", "figure")
    k.set_defaults(func=run_plot)

    for kind, help_ in (
        ("history", "transverse displacement of the head [mm] against time [s]"),
        ("snapshots", "drawings of the deformed column, the head's track in yellow"),
        ("phase", "phase portrait: rotation [rad] against angular velocity [rad/s]"),
        ("friction", "friction force [N] and stick/slip against time [s]"),
    ):
        k = kinds.add_parser(kind, help=help_)
        add_column_options(k)
        add_simulation_options(k)
        if kind == "snapshots":
            k.add_argument(
                "--frames",
                type=_count("--frames", MAX_DRAWINGS, lo=1),
                default=8,
                help=f"number of drawings, 1 to {MAX_DRAWINGS} (default 8)",
            )
            k.add_argument(
                "--from",
                dest="t_from",
                type=finite("--from", "s"),
                metavar="SECONDS",
                help="first drawing at this time [s], 0 <= SECONDS < --t-end (default 0)",
            )
        _out_option(k, f"{kind}.png", "figure")
        k.set_defaults(func=run_plot)

    k = kinds.add_parser(
        "sweep", help="a sweep's dataset (reut sweep --out): branches, maps, distributions")
    k.add_argument("--in", dest="source", required=True, metavar="NAME.zarr|NAME.nc",
                   help="the dataset written by reut sweep --out")
    k.add_argument("--var", default=None, metavar="NAME",
                   help="the variable to draw (default: amplitude_alpha1 for branches and "
                   "samples, the outcomes for maps)")
    _out_option(k, "sweep.png", "figure")
    k.set_defaults(func=run_plot)

    a = sub.add_parser(
        "animate",
        help="GIF (and MP4 where imageio-ffmpeg is installed) of a simulated motion",
        description="Simulate as reut simulate does and write an animation with a running "
        "time stamp.",
    )
    add_column_options(a)
    add_simulation_options(a)
    g = a.add_argument_group("animation")
    g.add_argument(
        "--fps",
        type=_number("--fps", "1/s", "a number from 1/600 to 50 [1/s]",
                     lambda v: 1.0 / 600.0 <= v <= 50.0),
        default=20.0,
        help="frames per second [1/s], 1/600 to 50: a GIF stores its frame delay in hundredths "
        "of a second, and viewers play delays under 0.02 s slower (default 20)",
    )
    g.add_argument(
        "--speed",
        type=_number("--speed", "-", "a number from 1e-6 to 1e6", lambda v: v > 0),
        default=1.0,
        help="simulated seconds per second of animation [-], 1e-6 to 1e6 (default 1: real "
        "time); raised, with a note, where the frames would exceed --max-frames",
    )
    g.add_argument(
        "--t-start",
        type=finite("--t-start", "s"),
        metavar="SECONDS",
        help="first simulated instant shown [s], 0 <= SECONDS < --t-end (default 0)",
    )
    g.add_argument(
        "--t-stop",
        type=finite("--t-stop", "s"),
        metavar="SECONDS",
        help="last simulated instant shown [s], > --t-start (default the end of the run)",
    )
    g.add_argument(
        "--max-frames",
        type=_count("--max-frames", MAX_ANIMATION_FRAMES),
        default=400,
        help=f"upper bound on the number of frames, 2 to {MAX_ANIMATION_FRAMES} (default 400)",
    )
    g.add_argument(
        "--mp4",
        action="store_true",
        help="also write FILE.mp4 (needs imageio-ffmpeg; else skipped with a note)",
    )
    _out_option(a, "animation.gif", "GIF")
    a.set_defaults(func=run_animate)


def _simulate(args, column):
    """Run the simulation the options ask for; (trajectory, a short description of the load)."""
    from .cli_simulate import initial_state, note_unused, simulate_with_notes
    from .errors import IntegrationError

    load = make_load(args, rig_from_args(args))
    alpha0, omega0 = initial_state(args, column.links if hasattr(column, "links") else 2)
    traj = simulate_with_notes(column, load, alpha0, omega0, t_end=args.t_end, rtol=args.rtol,
                               atol=args.atol, method=args.method)
    if traj.outcome == "integration_failed":
        raise IntegrationError(f"the simulation failed: {traj.message}")
    note_unused(args, (args.law,))
    value = args.R if args.R is not None else args.P0
    kind = args.load
    info = traj.load
    if args.load == "friction" and "law" in info:  # which friction: the figures differ by it
        from .friction import unused_parameters

        mu = (f", mu_s = {info['mu_s']:g}, mu_d = {info['mu_d']:g}"
              if info.get("mu_s") != info.get("mu_d")
              and "mu_s" not in unused_parameters("friction", (info["law"],))
              else f", mu_d = {info['mu_d']:g}")
        kind = f"friction load ({info['law']}{mu})"
    else:
        kind = f"{kind} load"
    return traj, f"{kind}, {'R' if args.R is not None else 'P0'} = {value:g} N"


def _cmax(args, column) -> float:
    """The largest c1 of a chart [N m s/rad]; ``--c-max`` and ``--ratio`` (c2 = ratio c1)
    checked here against the column's magnitude rule, so that the message names them."""
    from .chain import Chain
    from .column import MAGNITUDE
    from .plot import _first_hinge

    if isinstance(column, Chain) and args.ratio is not None:
        raise ParameterError(f"--ratio {args.ratio:g}: with --chain the viscosities keep the "
                             "chain file's pattern (c_i = c1 d_i); allowed: --chain without "
                             "--ratio")
    given, ratio = "--ratio", args.ratio
    if (ratio is None and not isinstance(column, Chain) and not column.c1 > 0
            and column.c2 > 0):
        # its viscosities (0, c2) are on no family c2 = ratio c1 drawn against c1: the c1 = c2
        # chart was drawn instead, without a word (review of the paradox's c1 = 0 column)
        raise ParameterError(f"the column's c1 = 0 < c2 = {column.c2:g} N m s/rad is on no "
                             "family c2 = ratio c1 that the figure draws against c1; allowed: "
                             "--ratio R (the family c2 = R c1, e.g. --ratio 1), or c1 > 0 "
                             "(reut critical gives its own vanishing-damping limit)")
    if ratio is None:  # the family of viscosities through the column given
        from .paradox import column_ratio

        ratio = column_ratio(column)
        given = "the column's c2/c1 (the default of --ratio)"
        if not isinstance(column, Chain):  # a chain keeps its own pattern (no ratio)
            args.ratio = ratio
    c_max = (args.c_max if args.c_max is not None
             else min(max(4.0 * _first_hinge(column)[0], 0.05), MAGNITUDE[1]))
    if args.c_max is not None and not c_max <= MAGNITUDE[1]:
        raise ParameterError(f"--c-max = {c_max:g} [{_VISC}] is too large; allowed: a number "
                             f"> 0 and <= {MAGNITUDE[1]:g} [{_VISC}]")
    # the smallest viscosity drawn: c_max over the steps of the chart's grid (200 for the
    # paradox curve), times --ratio for c2; each nonzero one must keep the column's magnitude
    grid = getattr(args, "grid", None)
    steps = max(200, grid[1] - 1) if grid else 200
    if c_max / steps < MAGNITUDE[0]:
        raise ParameterError(
            f"--c-max = {c_max:g} [{_VISC}] is too small: the smallest viscosity drawn, "
            f"c_max / {steps}, would fall below {MAGNITUDE[0]:g} [{_VISC}]; allowed: --c-max "
            f">= {MAGNITUDE[0] * steps:.3g} [{_VISC}]")
    if 0 < ratio * c_max / steps < MAGNITUDE[0]:
        raise ParameterError(
            f"{given} = {ratio:g} is too small: the smallest c2 drawn, ratio x c_max / "
            f"{steps} = {ratio * c_max / steps:.3g} [{_VISC}], would fall below "
            f"{MAGNITUDE[0]:g} [{_VISC}]; allowed: --ratio 0 or >= "
            f"{MAGNITUDE[0] * steps / c_max:.3g} (or a larger --c-max)")
    if ratio * c_max > MAGNITUDE[1]:
        raise ParameterError(
            f"{given} = {ratio:g} makes c2 = ratio c1 reach {ratio * c_max:g} "
            f"[{_VISC}] at c1 = {c_max:g}; allowed: --ratio <= {MAGNITUDE[1] / c_max:g} (c2 "
            f"<= {MAGNITUDE[1]:g} [{_VISC}])")
    return c_max


def _check_times(args, start_name: str, start, stop=None) -> None:
    """Before simulating: ``0 <= start < --t-end`` and ``--t-stop > start`` [s]."""
    if not args.t_end > 0:  # a bad --t-end is reported by simulate
        return
    if start is not None and not 0.0 <= start < args.t_end:
        raise ParameterError(
            f"{start_name} = {start:g} s; allowed: 0 <= {start_name} < --t-end = {args.t_end:g} s"
        )
    if stop is not None:
        lo, lo_text = (start, f"{start_name} = {start:g} s") if start is not None else (0.0, "0 s")
        if not lo < stop <= args.t_end:
            raise ParameterError(f"--t-stop = {stop:g} s; allowed: > {lo_text} and <= --t-end "
                                 f"= {args.t_end:g} s")


def _load_range(args) -> tuple[float, float] | None:
    """``--range PMIN PMAX`` [N] checked (each of magnitude up to 1e15 N, PMIN < PMAX), or
    None when not given: named as given, not as a load of the grid made from it."""
    if not args.range:
        return None
    from .column import MAGNITUDE

    lo, hi = args.range
    for x in (lo, hi):
        if abs(x) > MAGNITUDE[1]:
            raise ParameterError(f"--range {lo!r} {hi!r}: {x!r} is out of range; allowed: "
                                 f"PMIN < PMAX, each of magnitude <= {MAGNITUDE[1]:g} [N]")
    if not lo < hi:
        raise ParameterError(f"--range {lo!r} {hi!r}: allowed PMIN < PMAX [N]")
    if not hi - lo >= 1e-9 * max(abs(lo), abs(hi)) or not hi - lo >= 1e-12:
        # a band of 1e-300 N was drawn as a sliver under an axis scaled by the overlays
        raise ParameterError(f"--range {lo!r} {hi!r}: a range of {hi - lo:.3g} N is too narrow "
                             "to draw; allowed: PMAX - PMIN >= 1e-12 N and >= 1e-9 of the "
                             "loads' magnitude")
    return lo, hi


def _check_after_run(name: str, value, traj) -> None:
    """After simulating: ``value`` lies before the end of the run (which may stop early)."""
    import numpy as np

    t_last = float(np.asarray(traj.t)[-1])
    if value is not None and not value < t_last:
        raise ParameterError(
            f"{name} = {value:g} s is not before the end of the run, t = {t_last:g} s "
            f"({traj.outcome}); allowed: 0 <= {name} < {t_last:g} s"
        )


#: The figures drawn for a chain of N links too (the others are of the two-link column).
_CHAIN_KINDS = ("loci", "chart", "paradox", "history", "snapshots", "phase", "friction")


def run_plot(args: argparse.Namespace) -> int:
    """``reut plot KIND``: compute and write one figure.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        Exit status 0 (bad input raises ParameterError, exit 2; numerical failure 1).
    """
    import numpy as np

    from . import plot

    out = check_output(args.out, "--out", _FORMATS)
    kind = args.kind
    if kind == "sweep":
        fig = plot.plot_sweep(_open_sweep(args.source), args.var)
        written = plot.save(fig, out, formats=(out.suffix.lower().lstrip("."),))
        print(f"wrote {written[0]}")
        return 0
    if getattr(args, "chain", None) is not None and kind not in _CHAIN_KINDS:
        raise ParameterError(f"reut plot {kind}: --chain is not supported; allowed with "
                             f"--chain: {', '.join(_CHAIN_KINDS)}")
    column = structure_from_args(args)
    # options checked before any work, so that a bad one costs nothing
    if kind == "friction" and args.load != "friction":
        raise ParameterError(
            f"reut plot friction: --load {args.load} has no friction force; allowed: "
            "--load friction"
        )
    if kind == "snapshots":
        _check_times(args, "--from", args.t_from)
    if kind == "loci":
        loads = list(dict.fromkeys(args.load or plot.LOAD_NAMES))
        lo, hi = _load_range(args) or plot.default_load_range(column)
        fig = plot.plot_loci(column, loads, P=np.linspace(lo, hi, args.n))
    elif kind == "chart":
        c_max = _cmax(args, column)
        lo, hi = _load_range(args) or (0.0, 6.0 * plot._first_hinge(column)[1])
        nP, nc = args.grid
        c = np.linspace(0.0, c_max, nc)
        data = plot.chart_data(column, args.load, c=c, P=np.linspace(lo, hi, nP), ratio=args.ratio)
        curve = None
        if args.load in ("reut", "ziegler"):
            curve = plot.paradox_overlay(column, args.load, np.linspace(0.0, c_max, 101)[1:],
                                         args.ratio)
        fig = plot.plot_chart(data=data, paradox=curve)
    elif kind == "paradox":
        c_max = _cmax(args, column)
        cs = np.linspace(0.0, c_max, 201)[1:]
        try:
            curve = plot.paradox_curve(column, args.load, cs, args.ratio)
        except NoFlutterError as exc:  # heavy damping: flutter beyond the searched loads
            if exc.c is None:  # the structure itself: no flutter at all (one link)
                raise ParameterError(f"{exc}: no flutter to draw; allowed: a structure that "
                                     f"flutters under the {args.load} load (one link never "
                                     "does)") from None
            if exc.c == cs[0]:  # already the first viscosity drawn
                ratio = args.ratio if args.ratio is not None else 1.0
                raise ParameterError(
                    f"--c-max = {c_max:g}, --ratio = {ratio:g}: already at the smallest "
                    f"viscosity drawn, c1 = {exc.c:.6g} {_VISC} (c2 = {ratio * exc.c:.6g}), "
                    f"the {args.load} load has no flutter below P = {exc.P_max:.6g} N, the top "
                    "of the searched loads (heavy damping of either hinge pushes it beyond); "
                    "allowed: a smaller --ratio, or a much smaller --c-max") from None
            raise ParameterError(
                f"--c-max = {c_max:g} [{_VISC}]: at c1 = {exc.c:.6g} {_VISC} the {args.load} "
                f"load has no flutter below P = {exc.P_max:.6g} N, the top of the searched "
                f"loads (heavy damping pushes it beyond); allowed: --c-max < {exc.c:.6g} "
                f"[{_VISC}]") from None
        name = getattr(column, "preset_name", None) or ("chain" if args.chain else "column")
        fig = plot.plot_paradox([(curve, name)], column=column)  # the curve has its ratio
    elif kind == "thresholds":
        fig = plot.plot_thresholds(column=column)
    elif kind == "loop":
        blade = [
            plot.blade_loop_work(args.P, load="reut"),
            plot.blade_loop_work(args.P, load="dead"),
        ]
        loops = [
            plot.column_loop_work(column, args.P, load="reut"),
            plot.column_loop_work(column, args.P, load="dead"),
        ]
        fig = plot.plot_loop_work(blade, loops, P=args.P)
    else:
        traj, what = _simulate(args, column)
        if traj.final_time < args.t_end:  # say where the run stopped (off the blade, ...)
            what += f" ({traj.outcome} at t = {traj.final_time:.4g} s)"
        if kind == "history":
            fig = plot.plot_history(traj, title=f"Transverse displacement of the head, {what}")
        elif kind == "snapshots":
            _check_after_run("--from", args.t_from, traj)
            times = plot.snapshot_times(traj, args.frames, start=args.t_from)
            fig = plot.plot_snapshots(column, traj, times=times,
                                      title=what if traj.final_time < args.t_end
                                      else f"{what}: {traj.outcome}")
        elif kind == "phase":
            fig = plot.plot_phase(traj, title=f"Phase portrait, {what}")
        else:
            fig = plot.plot_friction(
                traj, column, title=f"Friction force and stick/slip, {what} (shaded: stick)"
            )
    written = plot.save(fig, out, formats=(out.suffix.lower().lstrip("."),))
    print(f"wrote {written[0]}")
    return 0


def _open_sweep(source: str, option: str = "--in"):
    """The dataset of ``reut sweep --out`` at ``source`` (given as ``option``), loaded; a clear
    error otherwise."""
    from pathlib import Path

    import xarray as xr

    path = Path(source)
    if not source.strip():
        raise ParameterError(f"{option} {source!r} is an empty name; allowed: a dataset "
                             "written by reut sweep --out (NAME.zarr or NAME.nc)")
    if not path.exists():
        raise ParameterError(f"{option} {source!r} does not exist; allowed: a dataset written "
                             "by reut sweep --out (NAME.zarr or NAME.nc)")
    try:
        engine = "zarr" if path.is_dir() else None
        with xr.open_dataset(path, engine=engine) as ds:
            ds = ds.load()
    except Exception as exc:  # noqa: BLE001 - any unreadable file is refused the same way
        raise ParameterError(f"{option} {source!r} is not a dataset xarray can open "
                             f"({type(exc).__name__}); allowed: the output of reut sweep "
                             "--out") from None
    if "outcome" not in ds or "reut_sweep" not in ds.attrs:
        raise ParameterError(f"{option} {source!r} is not a reut sweep (no outcome variable); "
                             "allowed: the output of reut sweep --out")
    from .plot import _check_sweep_dataset

    _check_sweep_dataset(ds, f"{option} {source!r}")
    if "done" in ds and not bool(ds["done"].all()):
        print(f"reut: note: {source} is not complete ({int(ds['done'].sum())} of "
              f"{ds['done'].size} points): the others are drawn as not computed",
              file=sys.stderr)
    return ds.drop_vars("done", errors="ignore")


def run_animate(args: argparse.Namespace) -> int:
    """``reut animate``: simulate and write the animation.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        Exit status 0 (bad input raises ParameterError, exit 2; numerical failure 1).
    """
    from .animate import animate

    out = check_output(args.out, "--out", ("gif",))
    if args.mp4:
        check_output(out.with_suffix(".mp4"), "--out (its MP4)")
    column = structure_from_args(args)
    _check_times(args, "--t-start", args.t_start, args.t_stop)
    traj, what = _simulate(args, column)
    _check_after_run("--t-start", args.t_start, traj)
    a = animate(
        column,
        traj,
        out,
        fps=args.fps,
        speed=args.speed,
        t_start=args.t_start,
        t_stop=args.t_stop,
        mp4=args.mp4,
        title=f"{what} ({traj.outcome})",
        max_frames=args.max_frames,
    )
    print(f"wrote {a.gif} ({a.n_frames} frames, {a.fps:g} frames/s, {a.speed:.3g} simulated "
          "seconds per second)")
    if a.n_frames == args.max_frames and a.speed > args.speed * (1 + 1e-9):
        print(f"reut: note: --speed {args.speed:g} raised to {a.speed:.3g} so that the "
              f"animation fits in --max-frames {args.max_frames} frames; allowed: a larger "
              "--max-frames, or a shorter --t-start..--t-stop", file=sys.stderr)
    elif a.n_frames == 2 and a.speed < args.speed * (1 - 1e-9):
        print(f"reut: note: --speed {args.speed:g} lowered to {a.speed:.3g}: the interval "
              f"shown lasts less than one frame at that speed, and an animation has at least "
              f"2 frames (its first and last instants)", file=sys.stderr)
    if a.mp4 is not None:
        print(f"wrote {a.mp4}")
    elif a.mp4_skipped:
        print(f"reut: mp4 skipped: {a.mp4_skipped}", file=sys.stderr)
    return 0


def run_reproduce(args: argparse.Namespace) -> int:
    """``reut reproduce``: the whole paper into one folder, progress on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        Exit status 0 (bad input raises ParameterError, exit 2; numerical failure 1).
    """
    from .report import reproduce

    if not args.out.strip():  # the empty name (Path("") would be ".")
        raise ParameterError(f"--out = {args.out!r} is empty; allowed: a folder name (created "
                             "if missing, in an existing folder)")
    check_printable(args.out, "--out")
    out = Path(args.out)
    if out.is_dir():  # re-run: the files it replaces must be files (or missing)
        for name in ("report.html", "numbers.json"):
            check_output(out / name, "--out")
    else:  # checks the name is not empty and the parent exists
        check_output(args.out, "--out")
        if out.exists():
            raise ParameterError(f"--out {args.out!r} exists and is not a folder; allowed: a "
                                 "folder for the report (made if missing)")

    def progress(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    # SIGTERM and SIGHUP arrive as reut.cli.Terminated (an interrupt): reproduce removes its
    # temporary folder on the way out, and the command line says "interrupted (SIGTERM)"
    import shlex

    command = shlex.join(["reut", *sys.argv[1:]]) if sys.argv[1:2] == ["reproduce"] else \
        shlex.join(["reut", "reproduce", "--out", args.out] + ["--quick"] * bool(args.quick)
                   + ["--no-mp4"] * bool(args.no_mp4))
    res = reproduce(out, quick=args.quick, progress=progress, mp4=not args.no_mp4,
                    command=command)
    for s in res.skipped:
        print(f"reut: note: not produced: {s}", file=sys.stderr)
    for e in res.mismatches:
        d = e.to_dict()
        what = "outside the printed precision" if e.numeric else "differs from the paper"
        print(
            f"reut: note: {what}: {d['label']} {d['quantity']}: "
            f"paper {d['paper_text']}, computed {d['computed']}",
            file=sys.stderr,
        )
    print(res.report)
    return 0

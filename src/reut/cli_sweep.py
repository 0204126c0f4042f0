"""Subcommand of the parameter sweeps: ``reut sweep``."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import textwrap
import time

from .cli import add_column_options, dump_json, integer, rig_from_args, structure_from_args
from .cli_simulate import add_simulation_options, note_unused, with_notes
from .errors import ParameterError

_EPILOG = """\
examples:
  reut sweep --load friction --grid P0=1:40:100 --alpha0 -0.2 -0.2 --t-end 10 --out p0.zarr
  reut sweep --load friction --grid P0=5:30:26 --grid c=log:1e-4:1e-2:12 \\
      --alpha0 -0.2 -0.2 --t-end 10 --out chart.nc
  reut sweep --load friction --P0 60 --grid alpha1_0=-0.3:0.3:31 --grid alpha2_0=-0.3:0.3:31 \\
      --t-end 5 --out basin.zarr
  reut sweep --load friction --R 21.1 --sample mu=normal:0.71:0.15 --samples 200 --seed 1 \\
      --alpha0 -0.2 -0.2 --t-end 10 --out mc.zarr
  reut sweep --load friction --grid P0=1:40:1000 --alpha0 -0.2 -0.2 --t-end 10 \\
      --scheduler tcp://127.0.0.1:8786 --out p0.zarr
  reut sweep --load reut --grid P0=4:8:41 --follow both --alpha0 0.01 0 --t-end 20 \\
      --out branch.zarr

Axes: --grid NAME=START:STOP:COUNT (uniform, ends included), NAME=log:START:STOP:COUNT,
NAME=V1,V2,... (law=martins,coulomb); --sample NAME=normal:MEAN:SD or NAME=uniform:LO:HI,
all sampled parameters sharing one dimension 'sample' of --samples draws (--seed required).
NAME is any parameter of the column (the --set names, plus k and c for both hinges, mu for
mu_s = mu_d), of a chain (l1.., rho1.., k1.., c1.., m1.., blade_length, blade_density, v_p,
mu_s, mu_d, eps; k, c, mu as for the column), the load's P0 [N], R [N] or law, or the
initial state alpha1_0.. [rad], omega1_0.. [rad/s].
An axis overrides the option that gives the same quantity (--P0 or --R, --alpha0, --set),
with a note saying so.

Outputs (--output, repeatable; default all but the critical loads), named as `reut simulate
--json` names them where it has them (its final_state split by component; the linear
outputs are the sweep's own): outcome, failure (why an integration failed: max_steps,
step_too_small, non_finite, interrupted, overflow, too_few_samples, switch_missed,
event_missed; empty for the other outcomes), regime (of the linearised load at the
point's load), flutter_load [N], divergence_load [N], amplitude_alpha1.. [rad],
amplitude_head_y [m], period [s], off_blade_time [s], stick_fraction [-], switches,
friction_load_mean [N], friction_load_median [N], final_time [s], final_alpha1.. [rad],
final_omega1.. [rad/s], n_steps, n_rejected, n_rhs. A point out of range has the outcome
'invalid'; a point whose integration failed has no final state and no contact statistics
(empty).

--out NAME.zarr is a Zarr store written as points finish: a sweep stopped at any moment
(Ctrl-C, SIGKILL) and started again with the same command computes only the points not yet
done; another command over the store is refused unless --overwrite. --out NAME.nc writes
NetCDF at the end (resumable meanwhile through NAME.nc.partial.zarr). Open either with
xarray.open_dataset. Exit status: 0 when every point is computed, 1 when the workers fail (a
lost worker or cluster, a script without its __main__ guard: the points done are kept), 2 on
bad input, 130 when interrupted by Ctrl-C, 143 by SIGTERM, 129 by SIGHUP (the points done are
kept).
"""


def register(sub) -> None:
    """Add ``sweep`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "sweep",
        help="the nonlinear dynamics over a grid or a sample of parameters, on every core or a "
        "Dask cluster, resumable [SI units]",
        description=textwrap.fill(
            "Simulate the column or a chain (as reut simulate does) at every point of a grid "
            "or a random sample of parameters, on every core (--workers) or on a Dask cluster "
            "(--scheduler), and collect the outcome and the figures of each run, with the "
            "regime of the linearised structure, as an xarray Dataset (--out NAME.zarr, "
            "resumable, or NAME.nc). All quantities SI.", 79),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_column_options(p)
    add_simulation_options(p, required=False)
    a = p.add_argument_group("axes")
    a.add_argument("--grid", action="append", default=[], metavar="NAME=SPEC",
                   help="a grid axis: START:STOP:COUNT, log:START:STOP:COUNT or V1,V2,... in "
                   "the parameter's SI unit; repeatable (one dimension each)")
    a.add_argument("--sample", action="append", default=[], metavar="NAME=DIST",
                   help="a sampled parameter: normal:MEAN:SD or uniform:LO:HI [SI unit]; "
                   "repeatable (they share the dimension 'sample')")
    a.add_argument("--samples", type=integer("--samples",
                                             "an integer from 1 to 10000000, as digits"),
                   default=None, metavar="N",
                   help="number of draws of the sample, 1 to 10000000 (as digits)")
    a.add_argument("--seed", type=integer("--seed", "an integer >= 0 of at most 18 digits"),
                   default=None, metavar="S",
                   help="seed of the random draws (numpy.random.default_rng), an integer >= "
                   "0 of at most 18 digits")
    a.add_argument("--follow", choices=("up", "down", "both"), default=None,
                   help="with one --grid: run its values in increasing (up), decreasing (down) "
                   "or both orders, each run from the previous run's final state (branches of "
                   "limit cycles, hysteresis); adds the dimension 'direction'")
    o = p.add_argument_group("run and output")
    o.add_argument("--output", action="append", default=None, metavar="NAME",
                   help="an output to compute, repeatable (default: all but the critical loads)")
    o.add_argument("--workers", type=integer("--workers", "an integer from 1 to 256"),
                   default=None, metavar="N",
                   help="worker processes, 1 to 256 (default: every core)")
    o.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run the tasks on this Dask scheduler's workers instead")
    o.add_argument("--chunk", type=integer("--chunk", "an integer >= 1"), default=None, metavar="N",
                   help="points per task (default: automatic, at most 64)")
    o.add_argument("--out", metavar="NAME.zarr|NAME.nc",
                   help="write the dataset (Zarr: resumable; NetCDF at the end)")
    o.add_argument("--overwrite", action="store_true",
                   help="replace an --out holding another sweep instead of refusing it")
    o.add_argument("--quiet", action="store_true", help="no progress bar")
    o.add_argument("--json", action="store_true",
                   help="print the summary as one JSON object, with the points' outputs "
                   f"(\"table\", up to {TABLE_POINTS} points) and their units")
    p.set_defaults(func=run_sweep)


def _load(args, rig, axes: set[str]):
    """The base load: --P0/--R, or a placeholder value an axis overrides."""
    from .friction import FrictionReut
    from .loads import LOADS

    if args.P0 is None and args.R is None and not axes & {"P0", "R"}:
        raise ParameterError("the load is given neither by --P0/--R nor by an axis; allowed: "
                             "--P0 NEWTONS, --R NEWTONS or --grid P0=...")
    rig = rig or {}
    # a rig parameter under an ideal load changes nothing: noted once the sweep has run
    # (note_unused), as for a column, which holds the rig itself
    if args.load == "friction":
        if "R" in axes or (args.R is not None and "P0" not in axes):
            return FrictionReut(R=args.R if args.R is not None else 1.0, law=args.law, **rig)
        return FrictionReut(P0=args.P0 if args.P0 is not None else 1.0, law=args.law, **rig)
    if args.R is not None or "R" in axes:
        raise ParameterError(f"R is the normal force of the friction load; for --load "
                             f"{args.load} give the constant load with --P0 or --grid P0=...")
    if args.law != "martins" or "law" in axes:
        raise ParameterError(f"the friction law applies to --load friction only, not --load "
                             f"{args.load}")
    return LOADS[args.load](args.P0 if args.P0 is not None else 0.0)


def note_overridden(args, axes: set[str]) -> None:
    """Say (``reut: note:`` on stderr) which options an axis replaces: ``--P0`` or ``--R`` by
    a ``P0`` or ``R`` axis (the same load, ``P0 = mu_d R``), a value of ``--alpha0`` or
    ``--omega0`` by the axis of that link, a ``--set`` parameter by its axis (``k``, ``c``,
    ``mu`` set both hinges or both coefficients). Said, not refused: an axis overriding its
    option is the documented rule, and the run is right; called once the sweep has run."""
    import re

    from .sweep import AXIS_ALIASES

    def note(option: str, axis: str) -> None:
        print(f"reut: note: {option} is not used: the axis {axis} gives it at every point",
              file=sys.stderr)

    load_axis = next((a for a in ("P0", "R") if a in axes), None)
    for option, unit in (("P0", "N"), ("R", "N")):
        value = getattr(args, option, None)
        if value is not None and load_axis is not None:
            note(f"--{option} {value:g} {unit}", load_axis)
    for option, unit in (("alpha", "rad"), ("omega", "rad/s")):
        values = getattr(args, option + "0", None)
        for i, value in enumerate(values or ()):
            if f"{option}{i + 1}_0" in axes:
                note(f"--{option}0's value {value:g} {unit} for link {i + 1}",
                     f"{option}{i + 1}_0")
    for name in (args.set or []):
        name = name.partition("=")[0].strip()
        axis = name if name in axes else next(
            (a for a, parts in AXIS_ALIASES.items() if a in axes and re.fullmatch(parts, name)),
            None)
        if axis is not None:
            note(f"--set {name}=...", axis)


def _unknown_axes(args, structure, rig, axes: set[str]) -> None:
    """Refuse an axis that names no parameter (as :func:`reut.sweep` would), judged with a
    placeholder load of the command's kind."""
    from .friction import FrictionReut
    from .loads import LOADS
    from .sweep import check_names, parameter_names, parse_grid, parse_sample

    try:
        probe = (FrictionReut(P0=1.0, law=args.law, **(rig or {})) if args.load == "friction"
                 else LOADS[args.load](1.0))
        names = parameter_names(structure, probe)
    except ParameterError:
        return
    check_names([*((a.name, a.spec) for a in map(parse_grid, args.grid)),
                 *((d[0], d[4]) for d in map(parse_sample, args.sample))], names)


def run_sweep(args: argparse.Namespace) -> int:
    """``reut sweep``: run the points, print the summary, write the dataset."""
    from .sweep import _sweep as run
    from .sweep import parse_grid, parse_sample, run_laws

    for spec in args.grid:  # a bad axis is the first thing said, before what it implies
        parse_grid(spec)
    for spec in args.sample:
        parse_sample(spec)
    structure = structure_from_args(args)
    axes_given = {s.partition("=")[0].strip() for s in [*args.grid, *args.sample]}
    rig = rig_from_args(args)
    try:
        load = _load(args, rig, axes_given)
    except ParameterError:
        _unknown_axes(args, structure, rig, axes_given)  # a misspelt axis is said first
        raise
    links = structure.links if hasattr(structure, "links") else 2
    alpha0 = tuple(args.alpha0) if args.alpha0 is not None else None
    omega0 = tuple(args.omega0) if args.omega0 is not None else None
    for name, vals, unit in (("--alpha0", alpha0, "rad"), ("--omega0", omega0, "rad/s")):
        if vals is not None and len(vals) != links:
            raise ParameterError(f"{name} has {len(vals)} values; allowed: {links}, one per "
                                 f"link [{unit}]")
    if alpha0 is None:
        missing = [f"alpha{i + 1}_0" for i in range(links) if f"alpha{i + 1}_0" not in axes_given]
        if missing:
            raise ParameterError(f"the initial rotations are given neither by --alpha0 nor by "
                                 f"axes ({', '.join(missing)} missing); allowed: --alpha0 A1 "
                                 "A2 ... [rad] or --grid alpha1_0=...")
    if args.out is None:
        size = _points(args)
        if size > TABLE_POINTS:
            raise ParameterError(f"the sweep has {size} points and no --out: more than "
                                 f"{TABLE_POINTS} are not printed, so the results would be "
                                 "lost; allowed: --out NAME.zarr (or NAME.nc)")
    # where the points already done are read from: a NetCDF target's partial store while it
    # is being computed, the file itself once it is whole
    args.resumed_from = args.out
    if args.out is not None and args.out.lower().endswith(".nc") and os.path.isdir(
            args.out + ".partial.zarr"):
        args.resumed_from = args.out + ".partial.zarr"
    client = None
    if args.scheduler is not None:
        client = _connect(args.scheduler)
    t0 = time.perf_counter()
    try:
        ds, computed = with_notes(
            run, structure, load, alpha0, omega0, grid=args.grid or None,
            sample=args.sample or None, samples=args.samples, seed=args.seed,
            outputs=args.output, t_end=args.t_end, rtol=args.rtol, atol=args.atol,
            method=args.method, workers=args.workers, client=client, store=args.out,
            overwrite=args.overwrite, chunk=args.chunk, follow=args.follow,
            progress=False if args.quiet else None,
            command="reut " + shlex.join(getattr(args, "argv", [])))
    except KeyboardInterrupt:
        if args.out is not None:
            kept = args.out + ".partial.zarr" if args.out.lower().endswith(".nc") else args.out
            if os.path.isdir(kept):  # not before the store was made
                print(f"reut: the points done are kept in {kept}; run the same command "
                      "again to resume", file=sys.stderr)
        raise
    finally:
        if client is not None:
            client.close()
    seconds = time.perf_counter() - t0
    note_unused(args, run_laws(map(parse_grid, args.grid), load))
    note_overridden(args, axes_given)
    summary = _summary(ds, seconds, args, computed)
    if args.json:
        sys.stdout.write(dump_json(summary))
    else:
        asked = list(args.output) if args.output else None
        sys.stdout.write("\n".join(_text(ds, {**summary, "asked": asked})) + "\n")
    return 0


#: Most points whose table is printed (more need --out).
TABLE_POINTS = 200


def _points(args) -> int:
    """The number of points the axes make (grid values times draws)."""
    from .sweep import parse_grid

    size = 1
    for spec in args.grid:
        size *= len(parse_grid(spec).values)
    if args.sample and args.samples:
        size *= args.samples
    if args.follow == "both":
        size *= 2
    return size


def _connect(address: str):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - distributed is a dependency
        raise ParameterError("--scheduler needs the package distributed (pip install "
                             "distributed)") from None
    from distributed.comm import parse_address, parse_host_port, registry

    allowed = ("allowed: the address a running `dask scheduler` prints, e.g. "
               "tcp://127.0.0.1:8786")
    try:  # checked first: a client made on a malformed address complains again at exit
        scheme, location = parse_address(address)
        if scheme not in registry.backends:  # e.g. http:// (review: "does not speak Dask's")
            raise ValueError(f"{scheme}:// is not a protocol of Dask's: "
                             f"{', '.join(s + '://' for s in sorted(registry.backends))}")
        _, port = parse_host_port(location)
        if port is not None and not 0 < int(port) < 65536:
            raise ValueError(f"port {port} is not in 1..65535")
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"--scheduler {address!r} is not a scheduler's address ({exc}); "
                             f"{allowed}") from None
    why, workers = _probe(address)
    if why is not None:
        raise ParameterError(f"--scheduler {address!r}: no Dask scheduler answers there "
                             f"({why}); {allowed}")
    if not workers:
        raise ParameterError(f"--scheduler {address!r}: the scheduler has no workers, so no "
                             "point could run; allowed: a scheduler with at least one `dask "
                             "worker` connected to it")
    try:
        return Client(address, timeout=5, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ParameterError(f"--scheduler {address!r}: no Dask scheduler answers there "
                             f"({type(exc).__name__}: {exc}); {allowed}") from None


#: Longest wait [s] for a scheduler's answer (distributed's Client bounds the connection, not
#: the handshake after it: a server that accepts and stays silent held it for ever).
PROBE_SECONDS = 10.0


def _probe(address: str) -> tuple[str | None, int]:
    """Ask ``address`` who it is, within :data:`PROBE_SECONDS`: ``(None, workers)`` for a
    Dask scheduler and its number of workers, else ``(why not, 0)``. What answers is asked
    before a Client is made on it: a server that accepts and never answers held the Client
    for ever, and one that answers in another protocol made it fail inside distributed (a
    length read from an HTTP reply: a MemoryError)."""
    import asyncio

    from distributed.comm import connect

    async def ask():
        comm = await connect(address, timeout=5)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    try:
        info = asyncio.run(asyncio.wait_for(ask(), PROBE_SECONDS))
    except TimeoutError:
        return f"nothing answered within {PROBE_SECONDS:g} s", 0
    except OSError as exc:  # refused, unreachable, closed on us
        return f"{type(exc).__name__}: {str(exc)[:120]}", 0
    except Exception as exc:  # noqa: BLE001 - whatever the other end is, it is not a scheduler
        return f"what answers does not speak Dask's protocol: {type(exc).__name__}", 0
    if not (isinstance(info, dict) and info.get("type") == "Scheduler"):
        kind = info.get("type") if isinstance(info, dict) else None
        return (f"a Dask {kind}, not its scheduler" if kind else
                "what answers is not a Dask scheduler"), 0
    return None, len(info.get("workers") or {})


def _summary(ds, seconds: float, args, computed: int) -> dict:
    import numpy as np

    outcomes, counts = np.unique(ds["outcome"].values, return_counts=True)
    failures = {}
    if "failure" in ds:
        kinds, many = np.unique(ds["failure"].values, return_counts=True)
        failures = {str(k): int(c) for k, c in zip(kinds, many, strict=True) if str(k)}
    return {"points": int(ds["outcome"].size),
            "dims": {d: int(ds.sizes[d]) for d in ds["outcome"].dims},
            "outcomes": {str(o): int(c) for o, c in zip(outcomes, counts, strict=True)},
            "failures": failures,
            "computed": computed, "resumed": int(ds["outcome"].size) - computed,
            "seconds": seconds,
            "points_per_second": computed / seconds if computed else None,
            "out": args.out, "resumed_from": args.resumed_from if computed < int(
                ds["outcome"].size) else None, "invalid": ds.attrs.get("invalid"),
            "linear_failed": ds.attrs.get("linear_failed"),
            "outputs": [str(v) for v in ds.data_vars],
            "units": {str(c): ds[c].attrs.get("units", "-")
                      for c in (*_coordinates(ds), *ds.data_vars)},
            # the points themselves, as the text's table (a sweep without --out has at most
            # TABLE_POINTS): else --json alone would lose them
            "table": (_records(ds) if args.json and int(ds["outcome"].size) <= TABLE_POINTS
                      else None)}


def _coordinates(ds) -> list[str]:
    """The 1-D coordinates of the dataset: the axes in its order, then the draws'."""
    order = list(ds["outcome"].dims)
    return [c for c in order if c in ds.coords] + [
        c for c in ds.coords if ds[c].ndim == 1 and c not in order]


def _records(ds) -> list[dict]:
    """One record per point: its coordinates and every output (no value, NaN, an integer
    output's -1 or an empty failure, as null)."""
    import math

    order = list(ds["outcome"].dims)
    flat = ds.stack(point=order) if len(order) > 1 else ds
    names = [*_coordinates(ds), *(str(v) for v in ds.data_vars)]
    rows = []
    for k in range(int(ds["outcome"].size)):
        row = {}
        for c in names:
            v = flat[c].values[k] if flat[c].ndim else flat[c].values
            v = v.item() if hasattr(v, "item") else v  # a NetCDF read back holds str
            missing = ((isinstance(v, float) and not math.isfinite(v)) or
                       (v == -1 and "missing_value_meaning" in ds[c].attrs) or
                       (c == "failure" and v == ""))  # null, as reut simulate --json says
            row[c] = None if missing else v
        rows.append(row)
    return rows


def _text(ds, summary: dict) -> list[str]:
    import numpy as np

    dims = ", ".join(f"{d} ({n})" for d, n in summary["dims"].items())
    rate = (f" ({summary['points_per_second']:.3g} points/s)"
            if summary["points_per_second"] else "")
    head = (f"reut sweep -- {summary['points']} points over {dims}: {summary['computed']} "
            f"computed in {summary['seconds']:.3g} s{rate}")
    if summary["resumed"]:
        head += f", {summary['resumed']} already in {summary['resumed_from']} (resumed)"
    lines = [head,
             "outcomes: " + ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items())]
    if summary["failures"]:
        lines.append("integration failures: " + ", ".join(
            f"{k} {v}" for k, v in summary["failures"].items()))
    if summary["invalid"]:
        lines.append(f"invalid: {summary['invalid']}")
    if summary["linear_failed"]:
        lines.append(f"linear analysis failed: {summary['linear_failed']}")
    if summary["out"] is not None:
        # a store finished before, run again: read back, nothing written (review)
        verb = ("read" if not summary["computed"] and summary["resumed_from"] == summary["out"]
                else "wrote")
        lines.append(f"{verb} {summary['out']} (xarray.open_dataset({summary['out']!r}))")
    if summary["points"] <= TABLE_POINTS:
        # the outputs asked for (--output), else the main ones; the axes in the dataset's
        # order, whatever the order of the store's variables
        cols = ([c for c in ("outcome", *summary["asked"]) if c in ds] if summary["asked"]
                else [c for c in ("outcome", "regime", "amplitude_alpha1", "period",
                                  "stick_fraction") if c in ds])
        cols = list(dict.fromkeys(cols))
        order = list(ds["outcome"].dims)
        coords = _coordinates(ds)
        units = summary["units"]
        lines.append(",".join(f"{c} [{units[c]}]" for c in (*coords, *cols)))
        flat = ds.stack(point=order) if len(order) > 1 else ds
        for k in range(summary["points"]):
            row = []
            for c in (*coords, *cols):
                v = flat[c].values[k] if flat[c].ndim else flat[c].values
                if isinstance(v, float | np.floating):  # NaN: does not apply (empty field)
                    row.append(f"{v:.6g}" if np.isfinite(v) else "")
                elif v == -1 and "missing_value_meaning" in ds[c].attrs:  # a count: the same
                    row.append("")
                else:
                    row.append(str(v))
            lines.append(",".join(row))
    else:
        lines.append(f"(more than {TABLE_POINTS} points: the table is in --out)")
    return lines

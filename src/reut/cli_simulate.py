"""Subcommand of the nonlinear dynamics: ``reut simulate``."""

from __future__ import annotations

import argparse
import sys
import textwrap

from .cli import (
    add_column_options,
    dump_json,
    finite,
    parameter_units,
    rig_from_args,
    structure_from_args,
)
from .errors import ParameterError

LOAD_NAMES = ("friction", "reut", "ziegler", "dead", "contact")

_EPILOG = """\
examples:
  reut simulate --load friction --P0 15 --alpha0 -0.2 -0.2 --t-end 10 --json
  reut simulate --load friction --R 21.1 --alpha0 0.2 0.2 --t-end 5 --out run.csv
  reut simulate --load reut --P0 10 --alpha0 1e-4 0 --t-end 2

The CSV has one row per output time (uniform, step min(1 ms, t-end/2000), at most
200001 rows; the last row is the stopping time of a run that ends early), header
  t [s],alpha1 [rad],alpha2 [rad],omega1 [rad/s],omega2 [rad/s],P [N],v_rel [m/s],slip [-],c [m],
  head_x [m],head_y [m],power [W],mode [-]
(alpha1..alphaN, omega1..omegaN for a chain of N links given with --chain FILE.toml; the
friction rig's v_p, mu_s, mu_d, eps are then given with --set NAME=VALUE); mode is the
contact's: 1 slip+ (v_rel > 0), 0 stick (exact Coulomb law: v_rel = 0; regularised laws:
inside the band), -1 slip-; slip is 1 where the contact slips (mode != 0), else 0 [-]
and is written atomically, never when the integration failed (an existing file is then
kept). Exit status: 0 for every physical outcome (decay, limit_cycle, off_blade, diverged,
transient: run longer to classify), 1 when the integration failed, 2 on bad input. Ctrl-C
stops a run within one step of the compiled integrator (exit 130; SIGTERM 143), leaving no
partial file.
"""


def add_simulation_options(p: argparse.ArgumentParser, required: bool = True) -> None:
    """Add the load, initial-state and integration options of ``reut simulate`` to ``p``.

    Shared by ``reut simulate``, ``reut plot history|snapshots|phase|friction``, ``reut
    animate`` and ``reut sweep`` (``required=False``: an axis may give the load and the initial
    rotations instead), so that the options have one name, unit and meaning everywhere.
    """
    g = p.add_argument_group("load")
    g.add_argument(
        "--load",
        required=True,
        choices=LOAD_NAMES,
        help="friction: the Reut load realised by friction on the moving cylinder; "
        "reut, ziegler, dead, contact: the ideal loads at constant P",
    )
    which = g.add_mutually_exclusive_group(required=required)
    which.add_argument(
        "--P0",
        type=finite("--P0", "N"),
        metavar="NEWTONS",
        help="friction: load in the straight configuration, P0 = mu_d R [N]; "
        "ideal loads: the constant load P [N] (compressive for > 0)",
    )
    which.add_argument(
        "--R",
        type=finite("--R", "N"),
        metavar="NEWTONS",
        help="friction only: normal force of the blade on the cylinder [N], >= 0",
    )
    g.add_argument(
        "--law",
        default="martins",
        choices=("martins", "tanh", "stribeck", "coulomb"),
        help="friction only: martins (default, the paper's regularisation), tanh, stribeck "
        "(regularised), or coulomb: exact Coulomb friction with true stick (static mu_s >= "
        "dynamic mu_d, --set mu_s=...), integrated event by event",
    )
    s = p.add_argument_group("initial state and integration")
    s.add_argument(
        "--alpha0",
        nargs="+",
        required=required,
        type=finite("--alpha0", "rad"),
        metavar="A",
        help="initial rotations alpha1 .. alphaN [rad], one per link (2 for the column)",
    )
    s.add_argument(
        "--omega0",
        nargs="+",
        default=None,
        type=finite("--omega0", "rad/s"),
        metavar="W",
        help="initial angular velocities [rad/s], one per link (default all 0)",
    )
    s.add_argument(
        "--t-end",
        required=True,
        type=finite("--t-end", "s"),
        metavar="SECONDS",
        help="duration of the run [s], > 0",
    )
    s.add_argument(
        "--rtol",
        type=finite("--rtol", "-"),
        default=1e-8,
        metavar="R",
        help="relative tolerance of the error control [-] (default 1e-8)",
    )
    s.add_argument(
        "--atol",
        type=finite("--atol", "rad, rad/s"),
        default=1e-10,
        metavar="A",
        help="absolute tolerance of the error control [rad, rad/s] (default 1e-10)",
    )
    s.add_argument(
        "--method",
        default=None,
        metavar="NAME",
        help="integrator: rodas5p (Rosenbrock with the analytic Jacobian, the default for the "
        "regularised friction load: far fewer steps in its stiff band), rodas4, dopri5 (explicit "
        "Dormand-Prince 5(4), scipy's RK45 step for step; the default otherwise, and with "
        "--law coulomb), rk23, scipy-RK45, scipy-Radau, ... (scipy.integrate.solve_ivp, slow)",
    )


def register(sub) -> None:
    """Add ``simulate`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "simulate",
        help="nonlinear motion under a load, with the friction-driven Reut load [SI units]",
        description=textwrap.fill(
            "Integrate the nonlinear equations of motion (Eq. (10)) of the column or of a chain "
            "of N links (--chain) from an "
            "initial state, under the frictional Reut load (Sect. 3) or one of the ideal loads "
            "at constant P, and classify the outcome: decay, limit_cycle, off_blade, diverged, "
            "transient (run longer to classify) or integration_failed. All quantities SI.",
            79,
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_column_options(p)
    add_simulation_options(p)
    o = p.add_argument_group("output")
    o.add_argument("--out", metavar="FILE.csv", help="write the sampled motion as CSV")
    o.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=run_simulate)


def initial_state(args, links: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``--alpha0`` and ``--omega0`` checked against the number of links."""
    alpha0 = tuple(args.alpha0)
    omega0 = tuple(args.omega0) if args.omega0 is not None else (0.0,) * links
    for name, values, unit in (("--alpha0", alpha0, "rad"), ("--omega0", omega0, "rad/s")):
        if len(values) != links:
            raise ParameterError(f"{name} has {len(values)} values; allowed: {links}, one per "
                                 f"link of the {'column' if links == 2 else 'chain'} [{unit}]")
    return alpha0, omega0


def note_unused(args, laws) -> None:
    """Say (``reut: note:`` on stderr) which ``--set`` parameters change nothing under the
    command's load and ``laws`` (:func:`reut.friction.unused_parameters`): said, not
    refused, since the run is right and only the setting idle; called once the command has
    succeeded, so that a refused command says one line."""
    from .cli import _set_pairs
    from .friction import unused_parameters

    unused = unused_parameters(args.load, laws)
    for name in _set_pairs(args) if getattr(args, "set", None) else ():
        if name in unused:
            print(f"reut: note: --set {name}=... changes nothing in this run: {name} is "
                  f"{unused[name]}", file=sys.stderr)


def make_load(args, rig=None):
    """The load object of the parsed ``--load/--P0/--R/--law`` options.

    ``rig`` holds the friction rig's ``v_p``, ``mu_s``, ``mu_d``, ``eps`` given with ``--set``
    for a chain (a column carries them itself).
    """
    from .friction import FrictionReut
    from .loads import LOADS

    rig = rig or {}
    # a rig parameter under an ideal load changes nothing: noted once the command has run
    # (note_unused), as for a column, which holds the rig itself
    if args.load == "friction":
        if args.R is not None:
            return FrictionReut(R=args.R, law=args.law, **rig)
        return FrictionReut(P0=args.P0, law=args.law, **rig)
    if args.R is not None:
        raise ParameterError(
            f"--R = {args.R!r} N is the normal force of the friction load; "
            f"for --load {args.load} give the constant load with --P0 [N]"
        )
    if args.law != "martins":
        raise ParameterError(f"--law {args.law} applies to --load friction only")
    return LOADS[args.load](args.P0)


def _describe(info: dict) -> str:
    """The load as it acted, with units: ``friction load (martins): P0 = 15 N, R = ...``
    (the rig's units from :data:`reut.PARAMETERS`; ``P``, ``P0`` and ``R`` are forces)."""
    from .column import PARAMETERS

    def unit(k: str) -> str:
        u = PARAMETERS[k].unit if k in PARAMETERS else "N"
        return "" if u == "-" else " " + u

    law = f" ({info['law']})" if "law" in info else ""
    values = ", ".join(f"{k} = {v:.6g}{unit(k)}" for k, v in info.items()
                       if k not in ("load", "law"))
    return f"{info['load']} load{law}: {values}"


def _summary(column, load, traj, out) -> list[str]:
    """The text summary: outcome and its reason, the limit cycle's figures, final state."""
    n = traj.links
    alpha = ", ".join(f"{x:.6g}" for x in traj.final_state[:n])
    omega = ", ".join(f"{x:.6g}" for x in traj.final_state[n:])
    what = (f"chain of {n} links" if hasattr(column, "links")
            else f"column {column.preset_name or 'custom'}")
    lines = [
        f"reut simulate -- {what}, {_describe(traj.load)}",
        f"outcome: {traj.outcome} -- {traj.message}",
    ]
    if traj.outcome == "limit_cycle":
        amps = ", ".join(f"alpha{i + 1} {a:.6g} rad" for i, a in enumerate(traj.amplitudes))
        lines.append(
            f"limit cycle: period {traj.period:.6g} s; amplitudes (half peak-to-peak over the "
            f"last quarter) {amps}, head y {traj.amplitude_head_y:.6g} m"
        )
    lines += [
        # a failed run has no final state (the JSON's is null): the state where it failed
        f"{'state where it failed' if traj.failed else 'final state'} at t = "
        f"{traj.final_time:.6g} s: alpha = ({alpha}) rad, omega = ({omega}) rad/s",
        f"{traj.method}: {traj.n_steps} steps ({traj.n_rejected} rejected), {traj.n_rhs} "
        + ("right-hand sides, event-driven stick-slip (exact Coulomb law), "
           if traj.n_switches is not None else
           f"right-hand sides, {100 * traj.band_fraction:.1f} % of the steps in the friction "
           "band, " if traj.band_fraction is not None else "right-hand sides, ")
        + f"{traj.solve_seconds:.3g} s",
    ]
    if traj.stick_fraction is not None:
        lines.insert(-1, (
            (f"contact: stick {100 * traj.stick_fraction:.1f} % of the time, {traj.switches} "
             "stick/slip switches" if traj.n_switches is not None else
             f"contact: in the friction band {100 * traj.stick_fraction:.1f} % of the time (the "
             f"regularised law has no true stick), {traj.switches} crossings of its edges")
            + f"; friction load mean {traj.friction_load_mean:.6g} N, median "
            f"{traj.friction_load_median:.6g} N"))
    if out is not None:
        lines.append(f"wrote {traj.t.size} rows to {out}")
    return lines


def simulate_with_notes(*args, **kwargs):
    """:func:`reut.simulate`, printing its up-front warnings (a long run, a first run that
    compiles) as ``reut: note:`` lines on stderr at once (:func:`with_notes`)."""
    from .simulate import simulate

    return with_notes(simulate, *args, **kwargs)


def with_notes(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, printing the up-front warnings of the runs it makes (a long
    run, a first run that compiles) as ``reut: note:`` lines on stderr at once, each kind
    once (a sweep checks many points; the command line otherwise silences warnings)."""
    import warnings

    from .integrate import CompilingWarning
    from .simulate import LongRunWarning

    said: set = set()

    def show(message, category, *_args, **_kwargs):
        if category not in said:
            said.add(category)
            print(f"reut: note: {message}", file=sys.stderr, flush=True)

    with warnings.catch_warnings():
        warnings.simplefilter("always", LongRunWarning)
        warnings.simplefilter("always", CompilingWarning)
        warnings.showwarning = show
        return fn(*args, **kwargs)


def run_simulate(args: argparse.Namespace) -> int:
    """``reut simulate``: integrate, print the summary, write the CSV unless the run failed."""
    from ._io import check_output

    column = structure_from_args(args)
    load = make_load(args, rig_from_args(args))
    links = column.links if hasattr(column, "links") else 2
    alpha0, omega0 = initial_state(args, links)
    if args.out is not None:
        check_output(args.out, "--out", ("csv",))
    traj = simulate_with_notes(
        column,
        load,
        alpha0,
        omega0,
        t_end=args.t_end,
        rtol=args.rtol,
        atol=args.atol,
        method=args.method,
    )
    failed = traj.outcome == "integration_failed"
    out = None if failed else args.out
    if out is not None:
        traj.write_csv(out)
    if args.json:
        doc = traj.to_dict()
        doc["parameters"] = column.to_dict()
        doc["units"]["parameters"] = parameter_units(column)
        sys.stdout.write(dump_json(doc))
    else:
        sys.stdout.write("\n".join(_summary(column, load, traj, out)) + "\n")
    note_unused(args, (args.law,))
    if failed:
        kept = "" if args.out is None else f"; {args.out} not written"
        print(f"reut: numerical failure: {traj.message}{kept}", file=sys.stderr)
        return 1
    return 0

"""Subcommand of the limit cycles: ``reut cycles``."""

from __future__ import annotations

import argparse
import sys
import textwrap

from .cli import add_column_options, dump_json, finite, integer, rig_from_args, structure_from_args
from .errors import ParameterError

_EPILOG = """\
examples:
  reut cycles --load reut --from-hopf --to 7 --out branch.png
  reut cycles --load friction --from-hopf --to 15 --json
  reut cycles --load friction --from-simulation --P0 15 --alpha0 -0.2 -0.2 --to 6
  reut cycles --load reut --from-hopf --to 7 --sweep branch.zarr --out branch.png

The Hopf point is the stable -> flutter transition of the linearised structure (the friction
load linearised as the Reut load at P0), with the first Lyapunov coefficient of the nonlinear
equations: supercritical (L1 < 0: a small stable cycle grows from it) or subcritical. The
branch is continued by shooting (Newton, the monodromy matrix by differences of compiled flows)
and pseudo-arclength steps; each row gives P [N], period [s], amplitude_alpha1.. [rad] (half
peak-to-peak), the largest |Floquet multiplier| and |trivial - 1| (the trivial multiplier's
distance from 1, about 1e-9 or less, measures the accuracy; every multiplier as [re, im] pairs
in --json and --data), and stable. Folds of cycles, period doubling and Neimark-Sacker
points are reported between rows. The branch ends at --to, where an orbit leaves the blade
(|c| = l3/2), or where the steps collapse. Exit status: 0, 1 when no orbit converges, 2 on bad
input.
"""


def register(sub) -> None:
    """Add ``cycles`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "cycles",
        help="Hopf points with their criticality, and the branch of limit cycles with Floquet "
        "multipliers [SI units]",
        description=textwrap.fill(
            "Find the Hopf points of the straight column (or chain) with their first Lyapunov "
            "coefficient, and continue the branch of periodic orbits (flutter cycles) in the "
            "load, from the Hopf point or from a simulated cycle, with the Floquet multipliers "
            "and the stability of each orbit. All quantities SI.", 79),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_column_options(p)
    g = p.add_argument_group("load and start")
    g.add_argument("--load", required=True, choices=("friction", "reut", "ziegler", "dead",
                                                     "contact"),
                   help="friction (regularised law), or an ideal load at constant P")
    g.add_argument("--law", default="martins", choices=("martins", "tanh", "stribeck"),
                   help="friction law (regularised; the exact coulomb law has no smooth cycle "
                   "branch)")
    how = g.add_mutually_exclusive_group(required=True)
    how.add_argument("--from-hopf", action="store_true",
                     help="start on the small cycle next to the (first) Hopf point")
    how.add_argument("--from-simulation", action="store_true",
                     help="start on the cycle a simulation at --P0 from --alpha0 settles on")
    g.add_argument("--hopf", type=integer("--hopf", "an integer >= 1 (a Hopf point's number)"),
                   default=None, metavar="K",
                   help="--from-hopf: which Hopf point, counted from the lowest load "
                        "(default 1)")
    g.add_argument("--P0", type=finite("--P0", "N"), default=None, metavar="NEWTONS",
                   help="--from-simulation: the load of the simulated cycle [N]")
    g.add_argument("--alpha0", nargs="+", type=finite("--alpha0", "rad"), default=None,
                   metavar="A", help="--from-simulation: initial rotations [rad]")
    g.add_argument("--t-end", type=finite("--t-end", "s"), default=None, metavar="SECONDS",
                   help="--from-simulation: length of the simulation [s] (default 60)")
    g.add_argument("--to", type=finite("--to", "N"), default=None, metavar="NEWTONS",
                   help="continue to this load [N] (default: twice the Hopf load, or twice "
                   "--P0)")
    g.add_argument("--max-points", type=integer("--max-points", "an integer >= 2"),
                   default=200, metavar="N",
                   help="largest number of orbits (default 200)")
    g.add_argument("--past-blade", action="store_true",
                   help="go on where an orbit's contact point passes the blade's end (the "
                   "model then takes the blade as long as needed; physically the force would "
                   "leave the blade there)")
    o = p.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print the result as one JSON object")
    o.add_argument("--out", metavar="FIG.png", help="write the branch's figure (.png .svg .pdf)")
    o.add_argument("--sweep", metavar="NAME.zarr|NAME.nc",
                   help="a sweep over P0 (reut sweep --out) to draw over the branch")
    o.add_argument("--data", metavar="NAME.nc", help="write the branch as NetCDF (xarray)")
    p.set_defaults(func=run_cycles)


def _load(args, rig):
    from .friction import FrictionReut
    from .loads import LOADS

    # a rig parameter under an ideal load changes nothing: noted once the command has run
    # (reut.cli_simulate.note_unused), as for a column, which holds the rig itself
    if args.load == "friction":
        return FrictionReut(P0=1.0, law=args.law, **rig)
    if args.law != "martins":
        raise ParameterError(f"--law {args.law} applies to --load friction only")
    return LOADS[args.load](1.0)


def _same_file(a: str, b: str) -> bool:
    """Whether two paths name one file (the same path, or one existing file twice)."""
    import os

    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.abspath(a) == os.path.abspath(b)


def run_cycles(args: argparse.Namespace) -> int:
    """``reut cycles``: the Hopf point, the branch, the figure."""
    from ._io import check_output
    from .cycles import continue_cycles, hopf_points, orbit_from_hopf, orbit_from_simulation

    structure = structure_from_args(args)
    load = _load(args, rig_from_args(args))
    links = structure.links if hasattr(structure, "links") else 2
    if args.out is not None:
        out = check_output(args.out, "--out", ("png", "svg", "pdf"))
    if args.data is not None:
        check_output(args.data, "--data", ("nc",))
    if args.max_points < 2:
        raise ParameterError(f"--max-points {args.max_points}; allowed: 2 or more")
    if args.sweep is not None and args.out is None:  # else opened, checked, never drawn
        raise ParameterError(f"--sweep {args.sweep!r} is drawn over the branch's figure; "
                             "allowed: with --out FIGURE")
    if args.sweep is not None and args.data is not None and _same_file(args.sweep, args.data):
        # the branch's dataset would replace the sweep it is drawn with (hostile review)
        raise ParameterError(f"--data {args.data!r} is the --sweep input itself, which it "
                             "would replace; allowed: another file for --data")
    if args.hopf is not None and not args.from_hopf:
        raise ParameterError(f"--hopf {args.hopf} picks the Hopf point to start from; allowed: "
                             "with --from-hopf only")
    sweep = None
    if args.sweep is not None:
        sweep = _open_sweep(args.sweep)
        _check_sweep(sweep, args.sweep, structure, load)
    hopfs = hopf_points(structure, load)
    hopf = None
    if args.from_hopf:
        if args.P0 is not None or args.alpha0 is not None or args.t_end is not None:
            raise ParameterError("--P0, --alpha0 and --t-end start a simulation: allowed with "
                                 "--from-simulation only")
        if not hopfs:
            from .linear import critical_loads

            lin = "reut" if load.name == "friction" else load.name
            met = [t for t in critical_loads(structure, lin).transitions
                   if t.from_ == "stable" and t.to == "flutter" and t.mechanism == "collision"]
            if met and not structure.damped:
                raise ParameterError(
                    f"the stable -> flutter transition under the {load.name} load at "
                    f"{met[0].P:.6g} N is a collision of imaginary roots (undamped hinges), not "
                    "a Hopf point: no small cycle is born there; allowed: hinge viscosities > 0 "
                    "(e.g. --set c1=0.01 --set c2=0.01 [N m s/rad]), or --from-simulation")
            from .linear import default_range

            lo, hi = default_range(structure)
            v_p = load.rig(structure)["v_p"] if load.name == "friction" else None
            if v_p is not None and v_p < 0 and any(
                    t.from_ == "stable" and t.to == "flutter" and t.P > 0
                    for t in critical_loads(structure, lin).transitions):
                raise ParameterError(
                    f"under the friction load with v_p = {v_p:g} m/s < 0 the load has the sign "
                    "of v_p (P0 < 0: tension), and the straight state flutters only under "
                    "compression; allowed: v_p > 0 (e.g. --set v_p=0.02 [m/s])")
            allowed = ("a load with flutter, e.g. --load reut"
                       if getattr(load, "conservative", False) else
                       "a structure that flutters under it (one link never does)" if links == 1
                       else "a structure that flutters under it within that range (heavy "
                       "hinge damping can raise the flutter load beyond it)")
            raise ParameterError(f"the straight state has no stable -> flutter transition "
                                 f"under the {load.name} load between {lo:.6g} and {hi:.6g} N "
                                 f"(the range reut critical searches); allowed: {allowed}")
        k = 1 if args.hopf is None else args.hopf
        if not 1 <= k <= len(hopfs):
            raise ParameterError(f"--hopf {k}; allowed: 1 to {len(hopfs)} (the Hopf "
                                 f"points at {', '.join(f'{h.P:.6g}' for h in hopfs)} N)")
        hopf = hopfs[k - 1]
        to = args.to if args.to is not None else 2 * hopf.P
        if to == hopf.P:
            raise ParameterError(f"--to {to:g} N is the Hopf point's load, where the cycle has "
                                 "no amplitude; allowed: --to on either side of it")
        side = 1.0 if to > hopf.P else -1.0
        slope_ok = hopf.predicted_amplitudes(hopf.P + side * 1e-3 * max(1.0, abs(hopf.P)))
        if slope_ok is None:
            given = (f"--to {to:g} N" if args.to is not None else
                     f"the default --to (twice the Hopf load, {to:g} N)")
            raise ParameterError(f"{given}: the {hopf.criticality} Hopf point at "
                                 f"{hopf.P:.6g} N has no small cycle on that side "
                                 f"({'above' if side > 0 else 'below'} it); allowed: --to on "
                                 f"the other side of {hopf.P:.6g} N")
        # close enough that the small cycle stays out of the friction band, then continued;
        # no further than the target (a target within that distance is the start itself:
        # beyond it, the branch crept back by 1e-5 N an orbit and never reached it, review)
        dP = side * min(1e-3 * max(1.0, abs(hopf.P)), abs(to - hopf.P))
        start = orbit_from_hopf(structure, load, hopf, hopf.P + dP)
    else:
        if args.P0 is None or args.alpha0 is None:
            raise ParameterError("--from-simulation needs --P0 NEWTONS and --alpha0 A1 .. AN")
        if len(args.alpha0) != links:
            raise ParameterError(f"--alpha0 has {len(args.alpha0)} values; allowed: {links}, "
                                 "one per link [rad]")
        to = args.to if args.to is not None else 2 * args.P0
        start = orbit_from_simulation(structure, load, args.P0, tuple(args.alpha0),
                                      t_end=60.0 if args.t_end is None else args.t_end)
        hopf = hopfs[0] if hopfs else None
    branch = continue_cycles(structure, load, start, to, hopf=hopf, max_points=args.max_points,
                             past_blade=args.past_blade)
    doc = branch.to_dict()
    doc["hopf_points"] = [h.to_dict() for h in hopfs]
    if args.data is not None:
        from ._io import write_atomic

        write_atomic(args.data, bytes(branch.to_xarray().to_netcdf(engine="scipy")))
    if args.out is not None:
        from .plot import plot_cycles, save

        fig = plot_cycles(branch, sweep=sweep, title=f"Cycles under the {load.name} load")
        save(fig, out, formats=(out.suffix.lower().lstrip("."),))
    from .cli_simulate import note_unused

    if args.json:
        sys.stdout.write(dump_json(doc))
        note_unused(args, (args.law,))
        return 0
    lines = []
    for h in hopfs:
        lines.append(f"Hopf point: P = {h.P:.6g} N, omega = {h.omega:.6g} rad/s, first Lyapunov "
                     f"coefficient {h.first_lyapunov:.4g} 1/rad^2: {h.criticality}; amplitude of "
                     f"alpha1 ~ sqrt({h.amplitude_slopes[0]:.4g} rad^2/N (P - P_H))")
    lines.append(f"branch: {len(branch.orbits)} orbits; {branch.stop_reason}")
    n = len(branch.orbits[0].amplitudes)
    lines.append("P [N],period [s]," + ",".join(f"amplitude_alpha{i + 1} [rad]"
                                                for i in range(n))
                 + ",stable,largest nontrivial |multiplier| [-],|trivial - 1| [-]")
    for x in branch.orbits:
        big = max(abs(z) for z in x.floquet[1:]) if len(x.floquet) > 1 else float("nan")
        lines.append(f"{x.P:.6g},{x.period:.6g}," + ",".join(f"{a:.6g}" for a in x.amplitudes)
                     + f",{x.stable},{big:.4g},{x.trivial_error:.2g}")
    for b in branch.bifurcations:
        i = b["between"][0] + 1  # rows count from 1
        where = (f"the branch turns at row {i}" if b["type"] == "fold" else
                 f"between rows {i} and {i + 1}")
        lines.append(f"{b['type']} near P = {b['P']:.6g} N ({where})")
    if args.out is not None:
        lines.append(f"wrote {args.out}")
    if args.data is not None:
        lines.append(f"wrote {args.data}")
    sys.stdout.write("\n".join(lines) + "\n")
    note_unused(args, (args.law,))
    return 0


def _open_sweep(source):
    from .cli_report import _open_sweep as open_sweep

    return open_sweep(source, "--sweep")


def _check_sweep(ds, source: str, structure, load) -> None:
    """:func:`reut.cycles.check_sweep` in the command line's terms."""
    from .cycles import check_sweep

    check_sweep(ds, structure, load, what=f"--sweep {source!r}",
                hint="reut sweep --grid P0=... --out NAME over P0 alone (--follow up|down|both "
                     "too), of the same load and structure (the same --load, "
                     "--preset/--config/--chain and --set)")

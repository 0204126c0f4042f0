"""Subcommands of the linear analysis: ``reut critical`` and ``reut eig``."""

from __future__ import annotations

import argparse
import sys

from .cli import (
    add_column_options,
    dump_json,
    finite,
    integer,
    parameter_units,
    structure_from_args,
)

LOAD_NAMES = ("dead", "ziegler", "contact", "reut")


def _load(P: float) -> str:
    """A load [N] with 6 decimals, or 7 significant digits where decimals would hide it."""
    return f"{P:.6f}" if P == 0 or 1e-3 <= abs(P) < 1e9 else f"{P:.6e}"


def register(sub) -> None:
    """Add ``critical`` and ``eig`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "critical",
        help="critical loads of the four loads: regime changes and quasi-static bifurcations [N]",
        description=(
            "Every change of regime (stable / flutter / divergence) of the linearised column "
            "within a load range, compressive (P > 0) and tensile (P < 0), and the quasi-static "
            "bifurcation loads det(K + P L) = 0; for the Ziegler and Reut loads on a damped "
            "structure, the Ziegler paradox: the flutter load as the hinge viscosities vanish "
            "in their own proportions (reut.limit_flutter_load; JSON vanishing_damping_limit). "
            "Loads in newtons [N]."
        ),
    )
    add_column_options(p)
    p.add_argument(
        "--load",
        action="extend",
        nargs="+",
        choices=LOAD_NAMES,
        metavar="LOAD",
        help=f"loads to analyse, one or more ({', '.join(LOAD_NAMES)}; --load ziegler reut or "
        "--load ziegler --load reut; default: all four)",
    )
    p.add_argument(
        "--range",
        nargs=2,
        type=finite("load range bound", "N"),
        metavar=("PMIN", "PMAX"),
        help="load range [N] (default: -25 k1/l1 to +25 k1/l1; with --chain of N != 2 links "
        "+-50 min(k_i) / sum(l_i))",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.set_defaults(func=run_critical)

    e = sub.add_parser(
        "eig",
        help="eigenvalues [1/s], frequencies [rad/s, Hz] and regime at one load",
        description="Eigen-analysis of the linearised column at one load P [N].",
    )
    add_column_options(e)
    e.add_argument(
        "--P",
        required=True,
        type=finite("load P", "N"),
        metavar="NEWTONS",
        help="load [N], compressive for P > 0",
    )
    e.add_argument(
        "--load",
        action="extend",
        nargs="+",
        choices=LOAD_NAMES,
        metavar="LOAD",
        help=f"load types, one or more ({', '.join(LOAD_NAMES)}; default: all four)",
    )
    e.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    e.set_defaults(func=run_eig)

    r = sub.add_parser(
        "rod",
        help="continuous columns (Beck, Pflueger, Reut, Euler) as the limit of chains "
        "[EI/L^2]",
        description=(
            "First flutter and divergence loads of a uniform cantilever discretised as chains "
            "of N rigid links, in units of EI/L^2, and their extrapolation to the continuum, "
            "with its estimated error (Richardson, second order in 1/N; Romberg, fourth order, "
            "from three chains on). beck: follower force at the tip; pflueger: "
            "Beck's column with a tip mass; reut: force on a fixed line through a tip blade "
            "(the same critical loads as beck: its load matrix is the transpose); "
            "euler: a dead load (conservative; it buckles at pi^2/4 and never flutters)."
        ),
    )
    r.add_argument("kind", choices=("beck", "pflueger", "reut", "euler"), help="the column")
    r.add_argument("--tip-mass-ratio", type=finite("--tip-mass-ratio", "-"), default=None,
                   nargs="+", metavar="X", help="tip mass over rod mass M/(m L) [-] (default 0; "
                   "pflueger: 0.5); several values give the curve of the limit loads against it")
    r.add_argument("--damping", choices=("none", "kelvin-voigt"), default="none",
                   help="internal damping of the rod (default none)")
    r.add_argument("--eta", type=finite("--eta", "-"), default=None, metavar="E",
                   help="Kelvin-Voigt damping eta_I / (L^2 sqrt(m EI)) [-], eta_I [N m^2 s] the "
                   "coefficient of the bending moment EI kappa + eta_I dkappa/dt (with --damping "
                   "kelvin-voigt; default: the limit of vanishing damping, computed exactly; "
                   "below about 3e-7 the damping is too light to locate the flutter load)")
    r.add_argument("--links", nargs="+", default=None, metavar="N",
                   type=integer("--links", "integers 1 to 256, each twice the one before"),
                   help="links of the chains, each twice the one before (default 4 8 16 32)")
    r.add_argument("--max-load", type=finite("--max-load", "EI/L^2"), default=100.0,
                   metavar="P", help="upper end of the searched range [EI/L^2] (default 100)")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(func=run_rod)


def _loads(args) -> list[str]:
    seen = []
    for name in args.load or LOAD_NAMES:
        if name not in seen:
            seen.append(name)
    return seen


def _parameter_lines(column) -> list[str]:
    from .chain import CHAIN_KEYS, Chain
    from .column import PARAMETERS

    if isinstance(column, Chain):
        out = [f"  {column.links} link{'s' if column.links != 1 else ''}"]
        for key, (unit, _, _, doc) in CHAIN_KEYS.items():
            value = getattr(column, key)
            shown = (", ".join(f"{v:.6g}" for v in value) if isinstance(value, tuple)
                     else f"{value:.6g}")
            out.append(f"  {key:13s} = {shown} [{unit}]  {doc}")
        return out
    out = []
    for name, spec in PARAMETERS.items():
        value = getattr(column, name)
        shown = "-" if value is None else f"{value:.6g}"
        out.append(f"  {name:8s} = {shown:>10s} {spec.unit:10s} {spec.doc}")
    return out


def _title(structure) -> str:
    name = getattr(structure, "preset_name", None)
    if hasattr(structure, "links"):
        n = structure.links
        return f"chain of {n} link{'s' if n != 1 else ''}"
    return f"column {name or 'custom'}"


def run_critical(args: argparse.Namespace) -> int:
    """``reut critical``: print the transitions and quasi-static loads of each load."""
    from .linear import critical_loads

    column = structure_from_args(args, rig=False)
    P_range = tuple(args.range) if args.range else None
    results = {name: critical_loads(column, name, P_range) for name in _loads(args)}
    limits = {name: _vanishing_damping(column, name, P_range) for name in results}
    if args.json:
        doc = {"parameters": column.to_dict(),
               "units": {"P": "N", "parameters": parameter_units(column)}}
        doc.update({name: r.to_dict() for name, r in results.items()})
        for name, lim in limits.items():
            if lim is not None:
                doc[name]["vanishing_damping_limit"] = {"P": lim[0], "damping": lim[1]}
        sys.stdout.write(dump_json(doc))
        return 0
    unit = column.load_unit if getattr(column, "symmetric", False) else None
    lines = [f"reut critical -- {_title(column)}"]
    lines += _parameter_lines(column)
    r0 = next(iter(results.values()))
    lo, hi = r0.P_range
    digits = 6  # as many as tell the two ends apart (a narrow range), up to 17
    while digits < 17 and f"{lo:.{digits}g}" == f"{hi:.{digits}g}":
        digits += 1
    lines.append(f"load range: {lo:.{digits}g} N to {hi:.{digits}g} N (P > 0 compressive)")
    if unit is not None:
        lines.append(f"k/l = k1/l1 = {unit:.6g} N")
    for name, r in results.items():
        lines.append("")
        if r.regime_at_zero is not None:
            lines.append(f"{name} load (regime at P = 0: {r.regime_at_zero})")
        else:
            lines.append(f"{name} load (regime just above P = Pmin = {r.P_range[0]:.6g} N: "
                         f"{r.regime_at_start})")  # fmt: skip
        head = f"  {'P [N]':>14s}"
        if unit is not None:
            head += f" {'P [k/l]':>10s}"
        lines.append(head + "  change of regime")
        if not r.transitions and args.range:
            lines.append("  (no change of regime in range)")
        elif not r.transitions:  # the default range scales with the softest hinge
            lines.append("  (no change of regime in the default range, which scales with "
                         + ("k1/l1" if getattr(column, "links", 2) == 2 else "the softest "
                            "hinge") + "; a wider --range PMIN PMAX [N] may hold one)")
        for t in r.transitions:
            row = f"  {_load(t.P):>14s}"
            if unit is not None:
                row += f" {t.P / unit:10.5f}"
            lines.append(row + f"  {t.from_} -> {t.to} ({t.mechanism})")
        if r.quasistatic:
            qs = ", ".join(
                f"{_load(P)} N" + (f" ({P / unit:.5f} k/l)" if unit is not None else "")
                for P in r.quasistatic
            )
            lines.append(f"  quasi-static bifurcations det(K + P L) = 0: {qs}")
        else:
            lines.append("  quasi-static bifurcations det(K + P L) = 0: none in range")
        if limits[name] is not None:
            P, d = limits[name]
            pattern = " : ".join(f"{x + 0.0:.4g}" for x in d)  # + 0.0: no "-0"
            if len(d) > 8 and len(set(d)) == 1:  # a uniform chain: not N terms on one line
                pattern = f"1 : 1 : ... : 1 (all {len(d)} hinges alike)"
            value = "none (no flutter)" if P is None else (
                f"{_load(P)} N" + (f" ({P / unit:.5f} k/l)" if unit is not None else "")
                + ("" if r.P_range[0] <= P <= r.P_range[1] else " (outside the load range)"))
            lines.append(f"  Ziegler paradox, flutter load as the viscosities vanish as "
                         f"{pattern}: {value}")
    sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _vanishing_damping(structure, name: str, P_range=None):
    """``(P, d)``: the flutter load [N] of the ``name`` load as the structure's hinge
    viscosities vanish in their own pattern ``d = c / max(c)`` (:func:`reut.limit_flutter_load`;
    P None where there is no flutter then), or None for a load that is conservative or a
    structure without damping (no limit to take)."""
    import numpy as np

    from .column import Column
    from .errors import ConvergenceError, ParameterError
    from .loads import load_class
    from .paradox import limit_flutter_load
    from .system import as_chain

    if load_class(name).conservative:  # no flutter, no limit
        return None
    c = np.asarray(as_chain(structure).viscosities, dtype=float)
    if not np.any(c > 0):
        return None
    d = [float(x) for x in c / c.max()]
    try:
        try:
            if isinstance(structure, Column) and structure.c1 > 0:  # the exact polynomial
                return limit_flutter_load(structure, name, structure.c2 / structure.c1), d
        except ParameterError:  # c2/c1 beyond its range: the first-order form below
            pass
        return limit_flutter_load(structure, name, damping=d, P_range=P_range), d
    except ConvergenceError:
        return None, d
    except ParameterError:  # proportions too extreme for the limit: the table still stands
        return None


def run_eig(args: argparse.Namespace) -> int:
    """``reut eig``: eigenvalues, frequencies and regime at one load."""
    from .linear import eig
    from .loads import LOADS

    column = structure_from_args(args, rig=False)
    results = {name: eig(column, LOADS[name](args.P)) for name in _loads(args)}
    if args.json:
        doc = {
            "parameters": column.to_dict(),
            "units": {
                "P": "N",
                "eigenvalues": "[Re s 1/s, Im s rad/s]",
                "frequencies": "rad/s",
                "frequencies_hz": "Hz",
                "growth_rates": "1/s",
                "parameters": parameter_units(column),
            },
        }
        doc.update({name: r.to_dict() for name, r in results.items()})
        sys.stdout.write(dump_json(doc))
        return 0
    lines = [f"reut eig -- {_title(column)}, P = {args.P:.6g} N"]
    for name, r in results.items():
        lines.append("")
        lines.append(f"{name} load: {r.regime}")
        lines.append(f"  {'Re s [1/s]':>14s} {'Im s [rad/s]':>14s} {'f [Hz]':>10s}")
        for v, f in zip(r.values, r.frequencies_hz, strict=True):
            lines.append(f"  {v.real + 0.0:14.6g} {v.imag + 0.0:14.6g} {f + 0.0:10.4g}")  # no -0
    sys.stdout.write("\n".join(lines) + "\n")
    return 0


#: The extrapolations of :func:`reut.continuum.rod_critical_loads`, as ``reut rod`` names them.
_HOW = {"richardson": "Richardson, second order", "romberg": "Romberg, fourth order"}


def _error(x: float | None, width: int) -> str:
    """An estimated error [EI/L^2] in a column of ``width``; blank where there is no limit."""
    return f"{x:{width}.2g}" if x is not None else " " * width


def _finer(links) -> str:
    """Links finer than ``links`` to suggest: the default, or one more doubling."""
    from .continuum import DEFAULT_LINKS

    finer = DEFAULT_LINKS if DEFAULT_LINKS[-1] > max(links) else (*links, 2 * max(links))
    if max(finer) > 256:
        return "finer chains are beyond --links' range (256): the limit stays uncertain"
    return f"give finer --links, e.g. {' '.join(map(str, finer))}"


def _coarse_note(res) -> str | None:
    """The words for the limits of ``res`` (a RodLoads) extrapolated from chains too coarse
    to be trusted (estimated error more than COARSE_FRACTION of the limit), or None."""
    from .continuum import COARSE_FRACTION

    said = [(f"{100 * err / abs(lim):.2g}% of the {name} limit" if lim else
             f"{err:.2g} EI/L^2 for a {name} limit of 0")
            for name, lim, err, coarse in (
                ("flutter", res.limit_flutter, res.limit_flutter_error, res.flutter_coarse),
                ("divergence", res.limit_divergence, res.limit_divergence_error,
                 res.divergence_coarse))
            if coarse]
    if not said:
        return None
    return (f"coarse chains: an estimated error of {' and '.join(said)}, more than "
            f"{COARSE_FRACTION:.0%}: chains this coarse are not to be trusted, the true error "
            "can be larger and a load of coarse chains absent from finer ones; "
            + _finer([r.links for r in res.rows]))


def run_rod(args: argparse.Namespace) -> int:
    """``reut rod``: critical loads of a continuous column from chains, extrapolated."""
    from .continuum import DEFAULT_LINKS, rod_critical_loads
    from .errors import ConvergenceError, ParameterError

    ratios = args.tip_mass_ratio
    if ratios is None:
        ratios = [0.5 if args.kind == "pflueger" else 0.0]
    if len(set(ratios)) != len(ratios):
        raise ParameterError(f"--tip-mass-ratio {' '.join(f'{x:g}' for x in ratios)}: a value "
                             "repeats; allowed: distinct values (the points of the curve)")
    if args.damping == "none" and args.eta is not None:
        raise ParameterError("--eta needs --damping kelvin-voigt; allowed: --damping "
                             "kelvin-voigt --eta E")
    eta = 0.0 if args.damping == "none" else args.eta  # None: the vanishing-damping limit
    if eta is None and args.kind == "euler":
        raise ParameterError("--damping kelvin-voigt without --eta is the limit of the flutter "
                             "load as the damping vanishes, and the euler column (a dead load) "
                             "never flutters; allowed: --eta E, or a beck, pflueger or reut "
                             "column")
    links = tuple(args.links or DEFAULT_LINKS)
    results = []
    for x in ratios:
        try:
            results.append(rod_critical_loads(args.kind, tip_mass_ratio=x, eta=eta, links=links,
                                              max_load=args.max_load))
        except ConvergenceError as exc:  # of several ratios, say which one failed
            if len(ratios) == 1:
                raise
            raise ConvergenceError(f"at --tip-mass-ratio {x:g}: {exc}") from None

    def show(x, absent="none"):
        return f"{x:12.5f}" if x is not None else f"{absent:>12s}"

    # the vanishing-damping limit is a limit of the flutter load: no divergence is computed
    # then (not "none": the damped column's divergence tends to a load of its own)
    nd = "n/a" if eta is None else "none"

    def show_d(x):
        return show(x, nd)

    damp = "vanishing Kelvin-Voigt damping (limit)" if eta is None else f"Kelvin-Voigt eta {eta:g}"
    if len(results) > 1:
        if args.json:
            sys.stdout.write(dump_json({"kind": args.kind, "unit": "EI/L^2",
                                        "curve": [r.to_dict() for r in results]}))
            return 0
        lines = [f"reut rod {args.kind} -- limit loads against the tip mass ratio M/(m L), "
                 f"{damp}; loads in EI/L^2, searched 0 to {args.max_load:g}, extrapolated "
                 f"from {' '.join(map(str, links))} links, each with its estimated error",
                 f"  {'M/(m L)':>8s} {'flutter':>12s} {'+-':>9s} {'divergence':>12s} "
                 f"{'+-':>9s}"]

        def mark(coarse):
            return "*" if coarse else " "

        for r in results:
            lines.append(f"  {r.tip_mass_ratio:8.4g} {show(r.limit_flutter)} "
                         f"{_error(r.limit_flutter_error, 9)}{mark(r.flutter_coarse)}"
                         f"{show_d(r.limit_divergence)} "
                         f"{_error(r.limit_divergence_error, 9)}{mark(r.divergence_coarse)}"
                         .rstrip())
        if any(r.flutter_coarse or r.divergence_coarse for r in results):
            from .continuum import COARSE_FRACTION

            lines.append(f"  * coarse chains: an estimated error of more than "
                         f"{COARSE_FRACTION:.0%} of the limit; chains this coarse are not to be "
                         f"trusted: {_finer(links)}")
        sys.stdout.write("\n".join(lines) + "\n")
        return 0
    res, ratio = results[0], ratios[0]
    if args.json:
        sys.stdout.write(dump_json(res.to_dict()))
        return 0
    lines = [f"reut rod {args.kind} -- tip mass ratio {ratio:g}, {damp}; "
             f"loads in EI/L^2, searched 0 to {args.max_load:g}"]
    lines.append(f"  {'links':>6s} {'flutter':>12s} {'divergence':>12s}")
    for row in res.rows:
        lines.append(f"  {row.links:6d} {show(row.flutter)} {show_d(row.divergence)}")
    if len(res.rows) < 2:
        lines.append("  (one discretisation: no extrapolation; give two or more --links)")
    else:
        how = sorted({h for h in (res.flutter_extrapolation, res.divergence_extrapolation)
                      if h is not None})
        said = (" and ".join(_HOW[h] for h in how)
                or "not extrapolated: the two finest chains do not both have a load")
        lines.append(f"  {'limit':>6s} {show(res.limit_flutter)} "
                     f"{show_d(res.limit_divergence)}   ({said})")
        lines.append(f"  {'+-':>6s} {_error(res.limit_flutter_error, 12)} "
                     f"{_error(res.limit_divergence_error, 12)}   (estimated error: the change "
                     "from the level below)")
        note = _coarse_note(res)
        if note is not None:
            lines.append(f"  ({note})")
    if eta is None:
        lines.append("  (divergence n/a: the limit of vanishing damping is computed for the "
                     "flutter load only)")
    sys.stdout.write("\n".join(lines) + "\n")
    return 0

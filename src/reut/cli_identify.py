"""Subcommands identifying the hinges from the rig's tests: ``reut identify buckling|decay``."""

from __future__ import annotations

import argparse
import sys

from .cli import add_column_options, column_from_args, dump_json, finite
from .errors import ParameterError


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
        help="k = k1 = k2 [N m/rad] from a measured buckling load [N]",
        description="Stiffness k = k1 = k2 [N m/rad] matching a measured buckling load [N].",
    )
    add_column_options(b)
    b.add_argument("--P", required=True, type=finite("buckling load P", "N"), metavar="NEWTONS",
                   help="measured buckling load [N]")  # fmt: skip
    b.add_argument("--load", choices=("dead", "contact"), default="dead",
                   help="load of the buckling test (default: dead)")  # fmt: skip
    b.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    b.set_defaults(func=run_buckling)
    d = tests.add_parser(
        "decay",
        help="k2 [N m/rad] and c2 [N m s/rad] from free oscillations with bar 1 fixed",
        description=(
            "Fit a damped free oscillation to a CSV record of the second bar's rotation (bar 1 "
            "fixed) and report k2 [N m/rad] and c2 [N m s/rad]. The inertia is the column's M22 "
            "[kg m^2] unless --inertia is given."
        ),
    )
    add_column_options(d)
    d.add_argument("file", metavar="FILE.csv",
                   help="CSV with a header line; time [s] and rotation [rad] columns")  # fmt: skip
    d.add_argument("--t-col", type=int, default=0, metavar="N",
                   help="index of the time column [s] (default 0)")  # fmt: skip
    d.add_argument("--angle-col", type=int, default=1, metavar="N",
                   help="index of the rotation column [rad] (default 1)")  # fmt: skip
    d.add_argument("--inertia", type=finite("inertia", "kg m^2"), metavar="KG_M2",
                   help="moment of inertia about the hinge [kg m^2] (default: M22)")  # fmt: skip
    d.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    d.set_defaults(func=run_decay)


def run_buckling(args: argparse.Namespace) -> int:
    """``reut identify buckling``."""
    from .identify import stiffness_from_buckling

    column = column_from_args(args)
    k = stiffness_from_buckling(column, args.P, args.load)
    if args.json:
        sys.stdout.write(dump_json({"load": args.load, "P": args.P, "k": k,
                                    "units": {"P": "N", "k": "N m/rad"}}))  # fmt: skip
    else:
        print(f"buckling load {args.P:.6g} N ({args.load}): k1 = k2 = {k:.6g} N m/rad")
    return 0


def _read_csv(path: str, tcol: int, acol: int):
    import warnings

    import numpy as np

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty file is reported below, in one line
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except FileNotFoundError:
        raise ParameterError(f"file {path!r} does not exist") from None
    except (OSError, ValueError) as exc:
        raise ParameterError(f"file {path!r} cannot be read as numeric CSV: {exc}") from None
    if data.shape[0] == 0:
        raise ParameterError(f"file {path!r} has no data rows below its header line")
    for name, col in (("--t-col", tcol), ("--angle-col", acol)):
        if not 0 <= col < data.shape[1]:
            raise ParameterError(
                f"{name} = {col} is out of range; allowed: 0 to {data.shape[1] - 1}"
            )
    return data[:, tcol], data[:, acol]


def run_decay(args: argparse.Namespace) -> int:
    """``reut identify decay``."""
    from .identify import fit_free_decay, second_bar_inertia

    column = column_from_args(args)
    t, angle = _read_csv(args.file, args.t_col, args.angle_col)
    J = args.inertia if args.inertia is not None else second_bar_inertia(column)
    fit = fit_free_decay(t, angle, J)
    if args.json:
        doc = fit.to_dict()
        doc["units"] = {"stiffness": "N m/rad", "viscosity": "N m s/rad", "inertia": "kg m^2",
                        "natural_frequency": "rad/s", "damping_ratio": "-", "amplitude": "rad",
                        "phase": "rad", "offset": "rad", "residual_rms": "rad"}  # fmt: skip
        sys.stdout.write(dump_json(doc))
    else:
        print(
            f"free decay fit (J = {J:.6g} kg m^2): k2 = {fit.stiffness:.6g} N m/rad, "
            f"c2 = {fit.viscosity:.6g} N m s/rad, zeta = {fit.damping_ratio:.4g}, "
            f"w_n = {fit.natural_frequency:.6g} rad/s, rms residual {fit.residual_rms:.3g} rad"
        )
    return 0

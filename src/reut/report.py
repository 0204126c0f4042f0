"""``reut reproduce``: the whole paper regenerated -- numbers, figures, animations -- in one report.

:func:`reproduce` runs in stages (numbers, linear figures, simulations, simulation figures,
animations, report), reporting each on a progress callback, and writes into one folder:

* ``numbers.json`` -- every number the paper states, each with its equation or figure label,
  the paper's value, the value computed by :mod:`reut` and their relative difference;
  byte-identical on re-runs (sorted keys, rounded floats, no timestamps);
* ``figures/*.png`` and ``figures/*.svg`` -- the paper's figures recomputed;
* ``animations/*.gif`` (and ``*.mp4`` where imageio-ffmpeg is installed);
* ``report.html`` -- self-contained: every image embedded as a ``data:`` URI, inline CSS, no
  script, and a Content-Security-Policy that forbids loading anything else.

A printed value is *within precision* when the computed one differs from it by at most half a
unit of its last printed digit (5.55 N: 0.005 N).

Every computed number comes from the general solvers (:func:`reut.critical_loads`,
:func:`reut.ziegler_paradox`, :func:`reut.simulate`); the paper's closed forms
(:mod:`reut.formulas`) are shown beside them.
"""

from __future__ import annotations

import base64
import html
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError

__all__ = [
    "PAPER",
    "Entry",
    "linear_numbers",
    "SimulationCase",
    "SIMULATIONS",
    "run_simulations",
    "simulation_numbers",
    "ReproduceResult",
    "reproduce",
    "numbers_document",
    "render_html",
]

#: The paper reproduced.
PAPER = (
    "D. Bigoni, D. Misseroni (2020), Structures loaded with a force acting along a fixed "
    "straight line, or the \"Reut's column problem\", J. Mech. Phys. Solids 134, 103741, "
    "doi:10.1016/j.jmps.2019.103741"
)


def _round(x: float, sig: int = 9) -> float:
    """Round to ``sig`` significant digits (stable JSON across runs and platforms)."""
    if x == 0 or not math.isfinite(x):
        return 0.0 if x == 0 else x
    return float(f"{x:.{sig}g}") + 0.0


def _half_unit(text: str) -> float:
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


@dataclass(frozen=True)
class Entry:
    """One number of the paper against its recomputation.

    Attributes
    ----------
    id : str
        Stable key.
    label : str
        Equation or figure of the paper, e.g. ``"(intervallaz)"``, ``"Fig. risultati1"``.
    quantity : str
        What the number is.
    unit : str
        ``"N"``, ``"k/l"`` (multiples of ``k1/l1``), ``"-"`` or ``""`` for words.
    paper : float or str
        The paper's value (a word for qualitative results, e.g. ``"limit_cycle"``).
    paper_text : str
        The value as printed (its digits fix the tolerance).
    computed : float or str
        The value computed by reut.
    method : str
        How it was computed.
    closed_form : float or None
        The paper's closed form evaluated by :mod:`reut.formulas`, where one exists.
    """

    id: str
    label: str
    quantity: str
    unit: str
    paper: float | str
    paper_text: str
    computed: float | str
    method: str
    closed_form: float | None = None

    @property
    def numeric(self) -> bool:
        """True for a number, False for a qualitative result."""
        return not isinstance(self.paper, str)

    @property
    def tolerance(self) -> float | None:
        """Half a unit of the last printed digit (None for words)."""
        return _half_unit(self.paper_text) if self.numeric else None

    @property
    def rel_diff(self) -> float | None:
        """``(computed - paper) / |paper|`` (None for words)."""
        if not self.numeric:
            return None
        return (float(self.computed) - float(self.paper)) / abs(float(self.paper))

    @property
    def within(self) -> bool:
        """Within the printed precision (numbers) or equal (words)."""
        if not self.numeric:
            return self.computed == self.paper
        return abs(float(self.computed) - float(self.paper)) <= self.tolerance * (1 + 1e-9)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, floats rounded to 9 significant digits."""
        num = self.numeric
        return {
            "id": self.id,
            "label": self.label,
            "quantity": self.quantity,
            "unit": self.unit,
            "paper": self.paper,
            "paper_text": self.paper_text,
            "computed": _round(float(self.computed)) if num else self.computed,
            "closed_form": None if self.closed_form is None else _round(self.closed_form),
            "rel_diff": _round(self.rel_diff, 4) if num else None,
            "tolerance": _round(self.tolerance) if num else None,
            "within": bool(self.within),
            "method": self.method,
        }


# -- numbers of the linear analysis and the experiment --------------------------------------------
def linear_numbers(column=None) -> list[Entry]:
    """Every number of the paper's linear analysis and experiment, recomputed.

    Parameters
    ----------
    column : Column, optional
        The rig (default preset ``bigoni2020``); the massless-blade column is the same with
        ``rho3 = 0``.

    Returns
    -------
    list of Entry
    """
    from . import critical_loads, formulas, quasistatic_loads, ziegler_paradox
    from .column import Column
    from .experiment import check_measurements

    rig = column if column is not None else Column.preset("bigoni2020")
    rig0 = rig.replace(c1=0.0, c2=0.0)
    blade0 = rig.replace(rho3=0.0)  # (flot), (paradosso): massless blade
    blade00 = blade0.replace(c1=0.0, c2=0.0)
    k, l, c, rho = rig.k1, rig.l1, rig.c1, rig.rho1
    unit = k / l
    out: list[Entry] = []

    def first(col, to):
        return critical_loads(col, "reut").first(to, compressive=True)

    # (flot): massless blade, undamped
    fl = formulas.flot()
    for j, (to, txt, word) in enumerate((("flutter", "2.542", "lower"),
                                         ("divergence", "4.658", "upper"))):
        out.append(Entry(
            f"flot_{word}", "(flot)",
            f"undamped flutter interval, {word} end, massless blade (rho3 = 0)", "k/l",
            float(txt), txt, first(blade00, to) / unit,
            "critical_loads(massless blade, c = 0, reut) / (k/l)", fl[j]))

    # (paradosso): massless blade, damped; limit c -> 0 and the c^2 coefficient
    pc = ziegler_paradox(blade0, "reut", c=np.array([c]))
    out.append(Entry(
        "paradosso_limit", "(paradosso)",
        "flutter load as c -> 0, massless blade (74/45 k/l)", "k/l", 1.644, "1.644",
        pc.limit_flutter_load / unit,
        "ziegler_paradox(massless blade).limit_flutter_load / (k/l)",
        formulas.paradosso(k, l, 0.0, rho) / unit))
    coef = (float(pc.flutter_load[0]) - pc.limit_flutter_load) * rho * l**4 / c**2
    out.append(Entry(
        "paradosso_c2", "(paradosso)",
        "coefficient of c^2/(rho l^4) in the damped flutter load, massless blade, at the "
        "rig's c", "-", 1.2, "1.2", coef,
        "(flutter load at c - limit c -> 0) rho l^4 / c^2, ziegler_paradox",
        (formulas.paradosso(k, l, c, rho) - formulas.paradosso(k, l, 0.0, rho))
        * rho * l**4 / c**2))

    # (fluttazz), (pernac) at the rig: the printed values are those of (intervallaz)
    rb, lb = rig.rho3 / rho, rig.l3 / l
    fz = formulas.fluttazz(rb, lb)
    out.append(Entry("fluttazz_rig_flutter", "(fluttazz)",
                     "undamped flutter load at the rig (closed form)", "N", 8.34, "8.34",
                     fz[0] * unit, "formulas.fluttazz(rho3/rho, l3/l) k/l", fz[0] * unit))
    out.append(Entry("fluttazz_rig_divergence", "(fluttazz)",
                     "undamped divergence load at the rig (closed form)", "N", 14.26, "14.26",
                     fz[1] * unit, "formulas.fluttazz(rho3/rho, l3/l) k/l", fz[1] * unit))
    out.append(Entry("pernac_rig_flutter", "(pernac)",
                     "damped flutter load at the rig (closed form)", "N", 5.55, "5.55",
                     formulas.pernac(k, l, c, rho, rb, lb), "formulas.pernac(k, l, c, rho, ...)",
                     formulas.pernac(k, l, c, rho, rb, lb)))

    # (intervallaz): the general solver on the rig
    for key, col, to, txt, what in (
        ("flutter_viscoelastic", rig, "flutter", "5.55", "viscoelastic flutter load"),
        ("flutter_elastic", rig0, "flutter", "8.34", "elastic flutter load"),
        ("divergence_elastic", rig0, "divergence", "14.26", "elastic divergence load"),
        ("divergence_viscoelastic", rig, "divergence", "20.44",
         "viscoelastic divergence load"),
    ):
        cf = None
        if key == "flutter_viscoelastic":
            cf = formulas.pernac(k, l, c, rho, rb, lb)
        elif key == "flutter_elastic":
            cf = fz[0] * unit
        elif key == "divergence_elastic":
            cf = fz[1] * unit
        out.append(Entry(f"intervallaz_{key}", "(intervallaz)", f"{what} of the rig", "N",
                         float(txt), txt, first(col, to), "critical_loads(rig, reut)", cf))

    # Appendix A: quasi-static loads of the dead and contact loads
    dq = quasistatic_loads(rig, "dead")
    cq = quasistatic_loads(rig, "contact")
    dqf, cqf = formulas.dead_quasistatic(), formulas.contact_quasistatic()
    for key, val, txt, cf, what in (
        ("dead_1", dq[0], "0.3820", dqf[0], "dead load, first quasi-static bifurcation"),
        ("dead_2", dq[1], "2.618", dqf[1], "dead load, second quasi-static bifurcation"),
        ("contact_tensile", cq[0], "-0.281", cqf[0], "contact load, tensile bifurcation"),
        ("contact_compressive", cq[1], "1.781", cqf[1],
         "contact load, compressive bifurcation"),
    ):
        out.append(Entry(f"quasistatic_{key}", "(Appendix A)", what, "k/l", float(txt), txt,
                         val / unit, "quasistatic_loads(rig) / (k/l): det(K + P L) = 0", cf))

    # Fig. risultati1: the measurements and whether each lies in the predicted interval
    for ch in check_measurements(rig):
        out.append(Entry(
            f"experiment_{ch.kind}_inside", "Fig. risultati1",
            f"measured {ch.kind} threshold {ch.measured:g} N lies between the viscoelastic "
            f"({ch.viscoelastic:.2f} N) and elastic ({ch.elastic:.2f} N) predictions", "",
            "inside", "inside", "inside" if ch.inside else "outside",
            "experiment.check_measurements(rig)"))
    return out


# -- simulations ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class SimulationCase:
    """One simulation of the report.

    Attributes
    ----------
    key : str
        Name.
    P0 : float
        Load in the straight configuration, transmitted by friction [N].
    alpha0 : tuple of float
        Initial rotations [rad] (initial angular velocities zero).
    t_end : float
        Final time [s] (long enough for the outcome classification to see the steady state;
        the quick mode keeps it).
    label : str
        The paper's figure.
    paper_outcome : str or None
        The outcome the paper reports, as a :class:`Trajectory` outcome name.
    description : str
        One line for the numbers table.
    dt : float
        Output step [s].
    """

    key: str
    P0: float
    alpha0: tuple[float, float]
    t_end: float
    label: str
    paper_outcome: str | None
    description: str
    dt: float = 0.0025


#: The paper's simulations (Sect. 3) and the record of Fig. risultati2.
SIMULATIONS: tuple[SimulationCase, ...] = (
    SimulationCase("flutter_15N", 15.0, (-0.2, -0.2), 10.0, "Fig. risultati_sim_flu",
                   "limit_cycle", "flutter: friction load 15 N, alpha1 = alpha2 = -0.2 rad"),
    SimulationCase("divergence_60N", 60.0, (0.01, 0.01), 3.0, "Fig. risultati_sim_div",
                   "off_blade", "divergence: friction load 60 N, alpha1 = alpha2 = 0.01 rad"),
    SimulationCase("divergence_60N_paper_ic", 60.0, (0.2, 0.2), 10.0,
                   "Fig. risultati_sim_div", "off_blade",
                   "divergence: friction load 60 N, alpha1 = alpha2 = +0.2 rad (the paper's "
                   "initial condition)"),
    SimulationCase("record_14N", 14.0, (0.01, 0.01), 10.0, "Fig. risultati2", None,
                   "flutter record: friction load 14 N, from alpha1 = alpha2 = 0.01 rad"),
)


def run_simulations(column=None, cases=SIMULATIONS) -> dict[str, Any]:
    """Run the report's frictional simulations.

    Parameters
    ----------
    column : Column, optional
        Default the rig (``bigoni2020``, v_p = 20 mm/s, mu = 0.71, eps = 0.04).
    cases : sequence of SimulationCase, optional
        Default :data:`SIMULATIONS`.

    Returns
    -------
    dict of str to Trajectory
    """
    from .column import Column
    from .friction import FrictionReut
    from .simulate import simulate

    col = column if column is not None else Column.preset("bigoni2020")
    out = {}
    for case in cases:
        t_end = case.t_end
        t_eval = np.arange(0.0, t_end + 0.5 * case.dt, case.dt)
        out[case.key] = simulate(col, FrictionReut(P0=case.P0), alpha0=case.alpha0,
                                 t_end=t_end, t_eval=t_eval)
    return out


def simulation_numbers(trajectories, cases=SIMULATIONS) -> tuple[list[Entry], dict[str, Any]]:
    """Entries for the outcomes the paper states, and a summary of every simulation.

    Parameters
    ----------
    trajectories : dict of str to Trajectory
        From :func:`run_simulations`.
    cases : sequence of SimulationCase, optional
        The cases run.

    Returns
    -------
    entries : list of Entry
        Paper outcome against computed outcome (Sect. 3: "flutter ... degenerates into a limit
        cycle motion, while divergence ... is terminated when the force falls out of the
        blade").
    summary : dict
        Per simulation: outcome, amplitudes [rad, m], period [s], time off the blade [s].
    """
    entries, summary = [], {}
    for case in cases:
        tr = trajectories.get(case.key)
        if tr is None:
            continue
        if case.paper_outcome is not None:
            entries.append(Entry(
                f"sim_{case.key}_outcome", case.label, f"simulated outcome, {case.description}",
                "", case.paper_outcome, case.paper_outcome, str(tr.outcome),
                "simulate(rig, FrictionReut(P0), alpha0).outcome"))
        rec = {"P0": case.P0, "alpha0": list(case.alpha0), "label": case.label,
               "outcome": str(tr.outcome)}
        for name in ("amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y", "period",
                     "off_blade_time"):
            val = getattr(tr, name, None)
            rec[name] = None if val is None or not math.isfinite(float(val)) else _round(
                float(val), 6)
        rec["t_end"] = _round(float(np.asarray(tr.t)[-1]), 6)
        summary[case.key] = rec
    return entries, summary


# -- the whole run --------------------------------------------------------------------------------
@dataclass
class ReproduceResult:
    """What :func:`reproduce` wrote.

    Attributes
    ----------
    out : Path
        The output folder.
    report : Path
        ``report.html``.
    numbers : Path
        ``numbers.json``.
    figures : list of Path
        Figure files (PNG and SVG).
    animations : list of Path
        Animation files.
    entries : list of Entry
        The numbers.
    skipped : list of str
        What could not be produced, and why.
    timings : dict of str to float
        Wall time of each stage [s].
    """

    out: Path
    report: Path
    numbers: Path
    figures: list[Path] = field(default_factory=list)
    animations: list[Path] = field(default_factory=list)
    entries: list[Entry] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def mismatches(self) -> list[Entry]:
        """Entries outside the printed precision."""
        return [e for e in self.entries if not e.within]


@dataclass(frozen=True)
class _Figure:
    stem: str
    title: str
    caption: str
    label: str


def numbers_document(entries, summary, checks, loops, column, skipped) -> dict[str, Any]:
    """The content of ``numbers.json`` (deterministic: no times, rounded floats).

    Parameters
    ----------
    entries : list of Entry
        The numbers.
    summary : dict
        Simulation summaries (:func:`simulation_numbers`).
    checks : sequence of IntervalCheck
        The experiment against the intervals (:func:`reut.experiment.check_measurements`).
    loops : dict
        Closed-loop work results [J].
    column : Column
        The rig.
    skipped : list of str
        What could not be produced (kept out of the file, which holds numbers only, so that
        it does not depend on optional packages such as imageio-ffmpeg).

    Returns
    -------
    dict
        JSON-ready document.
    """
    return {
        "paper": PAPER,
        "column": {"preset": column.preset_name,
                   "parameters": {k: (None if v is None else _round(v))
                                  for k, v in column.to_dict().items()}},
        "criterion": "within: |computed - paper| <= half a unit of the last printed digit; "
                     "words must be equal",
        "numbers": [e.to_dict() for e in entries],
        "experiment": [{k: (_round(v) if isinstance(v, float) else v)
                        for k, v in ch.to_dict().items()} for ch in checks],
        "simulations": summary,
        "loop_work": loops,
    }


def _emit(progress, msg):
    if progress is not None:
        progress(msg)


def reproduce(out="out", quick=False, progress: Callable[[str], None] | None = None,
              column=None, mp4=True) -> ReproduceResult:
    """Regenerate the paper: numbers, figures, animations and the self-contained report.

    Parameters
    ----------
    out : str or Path, optional
        Output folder (created if missing; its parent must exist).
    quick : bool, optional
        Reduced resolution of the figures and fewer animation frames (for tests); the numbers
        are unaffected (the linear ones never come from a grid, the simulations keep their
        length).
    progress : callable, optional
        Called with one line per stage event.
    column : Column, optional
        Default the rig (``bigoni2020``).
    mp4 : bool, optional
        Also write MP4 animations where imageio-ffmpeg is installed.

    Returns
    -------
    ReproduceResult

    Raises
    ------
    ParameterError
        If the output folder cannot be created or written.
    """
    from . import ziegler_paradox
    from .column import Column
    from .experiment import check_measurements
    from .plot import (
        blade_loop_work,
        column_loop_work,
        plot_chart,
        plot_loci,
        plot_loop_work,
        plot_paradox,
        plot_thresholds,
        save,
    )

    out = Path(out)
    figdir, anidir = out / "figures", out / "animations"
    try:
        for d in (out, figdir, anidir):
            d.mkdir(exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"output folder {str(out)!r} cannot be created: {exc}") from None
    rig = column if column is not None else Column.preset("bigoni2020")
    res = ReproduceResult(out, out / "report.html", out / "numbers.json")
    figures: list[_Figure] = []
    anims: list[tuple[str, str, str]] = []
    n_stages = 6
    t_all = time.perf_counter()

    def stage(k, name):
        _emit(progress, f"[{k}/{n_stages}] {name} ...")
        return time.perf_counter()

    def done(name, t0, extra=""):
        dt = time.perf_counter() - t0
        res.timings[name] = dt
        _emit(progress, f"      {name}: done in {dt:.1f} s{extra}")

    def fig_out(fig, stem, title, caption, label):
        res.figures.extend(save(fig, figdir / stem))
        figures.append(_Figure(stem, title, caption, label))

    # 1. numbers --------------------------------------------------------------------------------
    t0 = stage(1, "numbers of the linear analysis and the experiment")
    entries = linear_numbers(rig)
    checks = check_measurements(rig)
    loops = {}
    P_loop = 15.0
    blade = [blade_loop_work(P_loop, 0.05, 0.3, "reut"), blade_loop_work(P_loop, 0.05, 0.3, "dead")]
    col_loops = [column_loop_work(rig, P_loop, 0.2, 0.3, "reut"),
                 column_loop_work(rig, P_loop, 0.2, 0.3, "dead")]
    for lw, where in [(b, "blade") for b in blade] + [(c_, "column") for c_ in col_loops]:
        loops[f"{where}_{lw.load}"] = {
            "P": P_loop, "total_J": _round(lw.total, 6),
            "exact_J": None if lw.exact is None else _round(lw.exact, 6),
            "per_movement_J": [_round(w, 6) + 0.0 for w in lw.per_movement]}
    entries.append(Entry("loop_work_reut", "Fig. lo_chiamavano_reut",
                         "sign of the work of the Reut force over the closed loop (blade)", "",
                         "positive", "positive", _sign_word(blade[0].total),
                         "plot.blade_loop_work('reut'): line integral of F . v"))
    entries.append(Entry("loop_work_dead", "Fig. lo_chiamavano_reut",
                         "work of the dead force over the same loop", "", "zero", "zero",
                         _sign_word(blade[1].total), "plot.blade_loop_work('dead')"))
    done("numbers", t0, f" ({len(entries)} numbers)")

    # 2. linear figures ---------------------------------------------------------------------------
    t0 = stage(2, "figures of the linear analysis")
    nP = 301 if quick else 801
    fig_out(plot_loci(rig.replace(c1=0.0, c2=0.0), P=np.linspace(-6.6, 26.6, nP)),
            "loci_undamped", "Eigenvalue loci, undamped hinges",
            "Real parts (growth rates) and imaginary parts (circular frequencies) of the four "
            "eigenvalues against the load, for the dead, Ziegler, frictionless-contact and Reut "
            "loads, c1 = c2 = 0. Ziegler and Reut coincide (Sect. 2: identical characteristic "
            "polynomial): flutter between 8.34 N and 14.26 N, then divergence.",
            "Sect. 2.1, Eqs. (chi), (kaz), (fluttazz)")
    fig_out(plot_loci(rig, P=np.linspace(-6.6, 26.6, nP)), "loci_damped",
            "Eigenvalue loci, viscoelastic hinges",
            "As above with the rig's viscosity c1 = c2 = 0.012 N m s: flutter starts at 5.55 N "
            "and divergence at 20.44 N (Eq. intervallaz); the dead and contact thresholds do "
            "not move (quasi-static, Appendix A).", "Sect. 2.2, Eqs. (hur), (pernac)")
    cmax = max(4 * rig.c1, 0.05)
    nc = 41 if quick else 121
    c_grid = np.linspace(0.0, cmax, nc)[1:]
    pc_rig = ziegler_paradox(rig, "reut", c=c_grid)
    pc_blade = ziegler_paradox(rig.replace(rho3=0.0), "reut", c=c_grid)
    shape = (151, 101) if quick else (401, 301)
    fig_out(plot_chart(rig, "reut", c=np.linspace(0.0, cmax, shape[1]),
                       P=np.linspace(0.0, 6 * rig.k1 / rig.l1, shape[0]), paradox=pc_rig),
            "stability_chart", "Stability chart of the Reut column in the (c, P) plane",
            "Regimes of the linearised rig with c1 = c2 = c; the dashed line is the rig's "
            "c = 0.012 N m s, the dots at c = 0 the undamped thresholds, the curve the flutter "
            "load from the Routh-Hurwitz conditions.", "Sect. 2.2")
    fig_out(plot_paradox([(pc_rig, "rig (heavy blade)"),
                          (pc_blade, "massless blade")], column=rig),
            "ziegler_paradox", "The Ziegler paradox",
            "Flutter load against the hinge viscosity c1 = c2 = c. As c -> 0 it tends to a limit "
            "(open dot) below the undamped flutter load (dashed): for the massless blade "
            "74/45 k/l = 1.644 k/l against 2.542 k/l (Eqs. paradosso, flot).",
            "Eqs. (pernac), (paradosso), (flot)")
    fig_out(plot_thresholds(checks), "risultati1", "Fig. risultati1 recomputed",
            "Predicted flutter and divergence thresholds of the viscoelastic (squares) and "
            "elastic (diamonds) models, and the rig's measurements 6.27 N and 18.72 N (dots).",
            "Fig. risultati1, Eq. (intervallaz)")
    fig_out(plot_loop_work(blade, col_loops, P=P_loop, d=0.05, dtheta=0.3), "loop_work",
            "The work of the Reut force over a closed loop",
            "Fig. lo_chiamavano_reut made quantitative. Left: a rigid blade against the "
            "cylinder, moved through the four movements of the figure (translate orthogonally "
            "to the cylinder by 50 mm, rotate anticlockwise by 0.3 rad about the centre, "
            "translate back, rotate back about the contact point). Right: cumulative work of "
            "the Reut force (P = 15 N, acting wherever the blade meets the cylinder's axis), "
            "positive, P d dtheta = 225 mJ, gained entirely in movement 2; the dead force (on "
            "a fixed material point) does none. Dotted: the column itself over a rectangular "
            "loop in (alpha1, alpha2) = (0.2, 0.3) rad, P l1 a2 sin(a1) for the Reut load "
            "(Green's theorem on Eq. straza), zero for the dead load.",
            "Fig. lo_chiamavano_reut, Eq. (straza)")
    done("linear figures", t0)

    # 3. simulations ---------------------------------------------------------------------------
    t0 = stage(3, "nonlinear simulations with friction (15 N, 60 N, 14 N)")
    trajectories: dict[str, Any] = {}
    try:
        trajectories = run_simulations(rig)
    except ImportError as exc:
        res.skipped.append(f"simulations: reut.simulate is not available ({exc})")
    summary: dict[str, Any] = {}
    if trajectories:
        sim_entries, summary = simulation_numbers(trajectories)
        entries.extend(sim_entries)
        extra = ", ".join(f"{k}: {v['outcome']}" for k, v in summary.items())
        done("simulations", t0, f" ({extra})")
    else:
        done("simulations", t0, " (skipped)")

    # 4. simulation figures ---------------------------------------------------------------------
    t0 = stage(4, "figures of the simulations")
    if trajectories:
        _simulation_figures(rig, trajectories, summary, fig_out)
        done("simulation figures", t0)
    else:
        done("simulation figures", t0, " (skipped: no simulations)")

    # 5. animations ------------------------------------------------------------------------------
    t0 = stage(5, "animations")
    if trajectories:
        from .animate import animate

        for key, stem, title, kw in (
            ("flutter_15N", "flutter_15N", "Flutter, friction load 15 N (real time)",
             {"speed": 1.0, "t_stop": 4.0 if quick else 8.0}),
            ("divergence_60N", "divergence_60N",
             "Divergence, friction load 60 N (slowed down)", {"speed": 0.2}),
        ):
            tr = trajectories.get(key)
            if tr is None:
                continue
            a = animate(rig, tr, anidir / f"{stem}.gif", fps=12 if quick else 20,
                        title=title, mp4=mp4, max_frames=60 if quick else 240, **kw)
            res.animations.append(a.gif)
            if a.mp4 is not None:
                res.animations.append(a.mp4)
            elif a.mp4_skipped and not any("mp4" in s for s in res.skipped):
                res.skipped.append(f"mp4 animations: {a.mp4_skipped}")
            anims.append((stem, title, f"{a.n_frames} frames at {a.fps:g} frames/s, "
                                       f"{a.speed:.3g} simulated s per s"))
        done("animations", t0, f" ({len(res.animations)} files)")
    else:
        done("animations", t0, " (skipped: no simulations)")

    # 6. numbers.json and report.html -------------------------------------------------------
    t0 = stage(6, "numbers.json and report.html")
    from ._io import write_atomic

    res.entries = entries
    doc = numbers_document(entries, summary, checks, loops, rig, res.skipped)
    write_atomic(res.numbers, json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    page = render_html(doc, entries, figures, anims, out, res.skipped)
    write_atomic(res.report, page)
    done("report", t0)
    res.timings["total"] = time.perf_counter() - t_all
    mism = res.mismatches
    _emit(progress, f"done in {res.timings['total']:.1f} s: {len(entries)} numbers, "
                    f"{len(mism)} outside the printed precision; report: {res.report}")
    return res


def _sign_word(x: float, tol: float = 1e-9) -> str:
    return "positive" if x > tol else ("negative" if x < -tol else "zero")


def _simulation_figures(rig, trajectories, summary, fig_out) -> None:
    from .plot import plot_friction, plot_history, plot_phase, plot_snapshots

    rec = trajectories.get("record_14N")
    if rec is not None:
        fig_out(plot_history(rec, title="Transverse displacement of the head, friction load "
                                        "14 N, v_p = 20 mm/s"),
                "risultati2", "Fig. risultati2 recomputed",
                "Transverse displacement of the head against time at a friction load of 14 N, "
                "cylinder speed v_p = 20 mm/s, from a small perturbation of the straight "
                f"configuration (alpha1 = alpha2 = 0.01 rad). Outcome: {rec.outcome}; "
                + _cycle_text(summary.get("record_14N", {})), "Fig. risultati2")
    flu = trajectories.get("flutter_15N")
    if flu is not None:
        t = np.asarray(flu.t)
        per = summary["flutter_15N"].get("period") or 0.6
        t1 = t[-1]
        times = np.linspace(max(t[0], t1 - per), t1, 8)
        fig_out(plot_snapshots(rig, flu, times=times, track_from=max(t[0], t1 - 2 * per),
                               title="Flutter, friction load 15 N: one period of the limit "
                                     "cycle"),
                "risultati_sim_flu", "Fig. risultati_sim_flu recomputed",
                "Deformed column over one period of the final motion (friction load 15 N, "
                "v_p = 20 mm/s, from alpha1 = alpha2 = -0.2 rad at rest): bars black, blade "
                "grey, contact with the cylinder red, the head's track yellow. Outcome: "
                f"{flu.outcome}; " + _cycle_text(summary["flutter_15N"]),
                "Fig. risultati_sim_flu")
        fig_out(plot_phase(flu, steady_from=0.5 * t1, title="Phase portrait, friction load "
                                                             "15 N"),
                "phase_portrait", "Phase portrait of the limit cycle",
                "Rotation against angular velocity of both bars; the second half of the run "
                "(dark) lies on the limit cycle.", "Sect. 3")
        fig_out(plot_friction(flu, rig, t_max=min(t1, 3.0),
                              title="Friction force and stick/slip, friction load 15 N "
                                    "(shaded: stick)"),
                "friction", "Friction force and stick/slip",
                "The load transmitted by friction, P = R mu(v_rel), and the relative velocity "
                "of blade and cylinder (Eqs. tzioo, catzone); shaded: stick, where the "
                "regularised law is inside |v_rel| < eps v_p.", "Eqs. (tzioo), (catzone)")
    div = trajectories.get("divergence_60N")
    if div is not None:
        rec = summary["divergence_60N"]
        when = f" at t = {rec['off_blade_time']:.3f} s" if rec.get("off_blade_time") else ""
        fig_out(plot_snapshots(rig, div, n=8, title="Divergence, friction load 60 N"),
                "risultati_sim_div", "Fig. risultati_sim_div recomputed",
                "Deformed column under a friction load of 60 N, v_p = 20 mm/s, from a small "
                "perturbation of the straight configuration (alpha1 = alpha2 = 0.01 rad at "
                f"rest) until the end of the run. Outcome: {div.outcome}{when}: the blade "
                "escapes from the cylinder, as in the paper.", "Fig. risultati_sim_div")
    pic = trajectories.get("divergence_60N_paper_ic")
    if pic is not None:
        rec = summary["divergence_60N_paper_ic"]
        fig_out(plot_history(pic, title="Friction load 60 N from alpha1 = alpha2 = +0.2 rad "
                                        "(the paper's initial condition)"),
                "divergence_60N_paper_ic", "60 N from the paper's initial condition",
                "Transverse displacement of the head at a friction load of 60 N from the "
                "initial condition stated in the caption of Fig. risultati_sim_div, "
                f"alpha1 = alpha2 = +0.2 rad at rest. Outcome: {pic.outcome}; "
                + _cycle_text(rec) + " Released at rest from this large tilt the column "
                "accelerates so fast that within a millisecond the contact matches the "
                "cylinder's speed and sticks; while it sticks the friction force is only what "
                "keeps the sliding speed near zero (a few newtons, not 60 N), the divergence is "
                "starved, and a stick-slip oscillation follows whose contact stays on the blade "
                "(a few millimetres from its end). From a small perturbation the contact slips "
                "at the full 60 N while the divergent mode grows, and it leaves the blade "
                "(previous figure).", "Fig. risultati_sim_div")


def _cycle_text(rec) -> str:
    parts = []
    if rec.get("amplitude_head_y") is not None:
        parts.append(f"head amplitude {rec['amplitude_head_y'] * 1e3:.1f} mm")
    if rec.get("period") is not None:
        parts.append(f"period {rec['period']:.3f} s")
    return (", ".join(parts) + ".") if parts else ""


# -- HTML -----------------------------------------------------------------------------------------
_CSS = """
body{font-family:DejaVu Sans,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;
margin-top:2em}
table{border-collapse:collapse;font-size:.85em;width:100%}
th,td{border:1px solid #ccc;padding:.25em .45em;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.num{text-align:right;font-family:DejaVu Sans Mono,monospace}
tr.bad td{background:#fde2e2}tr.ok td.within{color:#176317}tr.bad td.within{color:#a01010;
font-weight:bold}
figure{margin:1.5em 0;padding:0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.9em;color:#333;margin-top:.3em}
.files{font-family:DejaVu Sans Mono,monospace;font-size:.8em;color:#666}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.5em 1em}
"""


def _data_uri(path: Path) -> str:
    mime = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml"}[path.suffix]
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _fmt(v) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, float):
        return f"{v:.6g}"
    return html.escape(str(v))


def render_html(doc, entries, figures, anims, out: Path, skipped) -> str:
    """The self-contained report page (deterministic for deterministic inputs).

    Parameters
    ----------
    doc : dict
        The ``numbers.json`` document (:func:`numbers_document`).
    entries : list of Entry
        The numbers, in table order.
    figures : list
        Figures written, each with ``stem``, ``title``, ``caption`` and ``label``.
    anims : list of tuple
        ``(stem, title, info)`` of each animation.
    out : Path
        The output folder holding ``figures/`` and ``animations/``.
    skipped : list of str
        What could not be produced, and why.

    Returns
    -------
    str
        The HTML page: images as ``data:`` URIs, inline CSS, no script, a
        Content-Security-Policy forbidding every other resource.
    """
    e = html.escape
    rows = []
    for en in entries:
        d = en.to_dict()
        cls = "ok" if d["within"] else "bad"
        rd = "&ndash;" if d["rel_diff"] is None else f"{d['rel_diff']:+.2e}"
        rows.append(
            f'<tr class="{cls}" id="n-{e(d["id"])}"><td>{e(d["label"])}</td>'
            f"<td>{e(d['quantity'])}</td><td>{e(d['unit'])}</td>"
            f'<td class="num">{e(d["paper_text"])}</td>'
            f'<td class="num" title="{e(d["method"])}">{_fmt(d["computed"])}</td>'
            f'<td class="num">{_fmt(d["closed_form"])}</td><td class="num">{rd}</td>'
            f'<td class="within">{"yes" if d["within"] else "NO"}</td></tr>')
    n_bad = sum(1 for en in entries if not en.within)
    params = doc["column"]["parameters"]
    from .column import PARAMETERS

    ptxt = ", ".join(f"{k} = {v:g} {PARAMETERS[k].unit}" for k, v in params.items()
                     if v is not None)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        "img-src data:; style-src 'unsafe-inline'\">",
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>reut reproduce: Bigoni &amp; Misseroni (2020), the Reut column</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>The Reut column, reproduced</h1>",
        f"<p>Every number and every theoretical and simulated figure of <em>{e(PAPER)}</em>, "
        "recomputed by <code>reut reproduce</code>. All quantities SI; loads in newtons, "
        "P &gt; 0 compressive; k/l = k1/l1 = "
        f"{params['k1'] / params['l1']:.4g} N.</p>",
        f"<p>Column: preset <code>{e(str(doc['column']['preset']))}</code> (Appendix B): "
        f"{e(ptxt)}.</p>",
        f'<p class="note">{len(entries)} numbers; {n_bad} outside the printed precision. '
        "A number is within precision when it differs from the printed one by at most half a "
        "unit of its last digit.</p>",
        "<h2>1. Numbers</h2>",
        "<table><thead><tr><th>label</th><th>quantity</th><th>unit</th><th>paper</th>"
        "<th>computed by reut</th><th>closed form (reut.formulas)</th>"
        "<th>relative difference</th>"
        "<th>within precision</th></tr></thead><tbody>",
        *rows,
        "</tbody></table>",
        "<p>Computed values come from the general solvers (critical_loads, ziegler_paradox, "
        "quasistatic_loads, simulate) except the rows labelled (fluttazz) and (pernac), which "
        "evaluate those closed forms; hover a computed value for its method.</p>",
    ]
    sims = doc.get("simulations") or {}
    if sims:
        parts.append("<h3>Simulations</h3><table><thead><tr><th>run</th><th>figure</th>"
                     "<th>P0 [N]</th><th>alpha0 [rad]</th><th>outcome</th>"
                     "<th>amplitude alpha1 [rad]</th><th>amplitude alpha2 [rad]</th>"
                     "<th>amplitude head y [m]</th><th>period [s]</th>"
                     "<th>off blade at [s]</th></tr></thead><tbody>")
        for key, r in sims.items():
            parts.append(
                f"<tr><td>{e(key)}</td><td>{e(r['label'])}</td><td class=\"num\">{r['P0']:g}"
                f"</td><td class=\"num\">{e(str(r['alpha0']))}</td><td>{e(r['outcome'])}</td>"
                + "".join(f'<td class="num">{_fmt(r[k])}</td>' for k in (
                    "amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y", "period",
                    "off_blade_time")) + "</tr>")
        parts.append("</tbody></table>")
    parts.append("<h2>2. Figures</h2>")
    for k, f in enumerate(figures, 1):
        png = out / "figures" / f"{f.stem}.png"
        parts.append(
            f'<figure id="fig-{e(f.stem)}"><img src="{_data_uri(png)}" '
            f'alt="{e(f.title)}" data-file="figures/{e(f.stem)}.png">'
            f"<figcaption><b>Figure {k}. {e(f.title)}</b> ({e(f.label)}). {e(f.caption)}"
            f'<br><span class="files">files: figures/{e(f.stem)}.png, '
            f"figures/{e(f.stem)}.svg</span></figcaption></figure>")
    parts.append("<h2>3. Animations</h2>")
    if not anims:
        parts.append("<p>No animations (see the notes below).</p>")
    for stem, title, info in anims:
        gif = out / "animations" / f"{stem}.gif"
        mp4 = out / "animations" / f"{stem}.mp4"
        files = f"animations/{stem}.gif" + (f", animations/{stem}.mp4" if mp4.exists() else "")
        parts.append(
            f'<figure id="anim-{e(stem)}"><img src="{_data_uri(gif)}" alt="{e(title)}" '
            f'data-file="animations/{e(stem)}.gif"><figcaption><b>{e(title)}</b>: {e(info)}; '
            f'running time stamp top left.<br><span class="files">files: {e(files)}</span>'
            "</figcaption></figure>")
    parts.append("<h2>4. Notes</h2><ul>")
    for s in skipped:
        parts.append(f"<li>Not produced: {e(s)}</li>")
    for en in entries:
        if not en.within:
            parts.append(f"<li>Outside precision: {e(en.label)} {e(en.quantity)}: paper "
                         f"{e(en.paper_text)}, computed {_fmt(en.to_dict()['computed'])}.</li>")
    parts.append(
        "<li>(fluttazz) and (pernac) print no number of their own; they are compared with the "
        "values of (intervallaz) they produce at the rig.</li>"
        "<li>60 N from the paper's initial condition (alpha1 = alpha2 = +0.2 rad) does not "
        "leave the blade with the stated rig parameters: see the figure above and "
        "docs/dynamics.md, where the margin is studied (it leaves the blade with halved hinge "
        "viscosity, without viscosity, or above about 70 N).</li>"
        "<li>The simulated record of Fig. risultati2 starts from alpha1 = alpha2 = 0.01 rad "
        "(the paper does not state the experiment's initial disturbance).</li>"
        "</ul></body></html>")
    return "\n".join(parts) + "\n"

"""``reut reproduce``: the whole paper regenerated -- numbers, figures, animations -- in one report.

:func:`reproduce` runs in stages (numbers, linear figures, simulations, simulation figures,
animations, report), reporting each on a progress callback, and writes into one folder:

* ``numbers.json`` -- every number the paper states, each with its equation or figure label,
  the paper's value, the value computed by :mod:`reut` and their relative difference, the
  coverage of the paper item by item and the verdict; byte-identical on re-runs (sorted keys,
  rounded floats) but for its ``provenance`` (version, commit, date, command, machine);
* ``figures/NAME.svg``, ``.png`` and ``.csv`` -- the paper's figures recomputed and the
  supplementary ones, each with the data it draws;
* ``animations/*.gif`` (and ``*.mp4`` where imageio-ffmpeg is installed);
* ``docs/dynamics.html`` -- the notes on the dynamics, rendered;
* ``report.html`` -- the page (:mod:`reut.report_html`): self-contained, every figure and
  animation embedded as a ``data:`` URI, inline CSS, no script, and a
  Content-Security-Policy that forbids loading anything else.

The pieces are written into a temporary folder inside the output folder and moved into place
only when all are complete: an interrupted or failed run leaves the previous report intact.
Every sentence of the report that states a result (outcomes, thresholds, the work over the
loop, the initial states) is built from the values computed in the run; the paper's printed
values appear only as such.

A printed value is *within precision* when the computed one differs from it by at most half a
unit of its last printed digit (5.55 N: 0.005 N).

Every computed number comes from the general solvers (:func:`reut.critical_loads`,
:func:`reut.ziegler_paradox`, :func:`reut.simulate`); the paper's closed forms
(:mod:`reut.formulas`) are shown beside them.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import _brief
from .errors import ParameterError
from .experiment import _half_unit
from .report_html import render_html

__all__ = [
    "PAPER",
    "Entry",
    "linear_numbers",
    "unstable_mode",
    "SimulationCase",
    "start_text",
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


@dataclass(frozen=True)
class Entry:
    """One number of the paper against its recomputation.

    Attributes
    ----------
    id : str
        Stable key.
    label : str
        Equation or figure of the paper, e.g. ``"Eq. (34)"``, ``"Fig. 8"``.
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
def linear_numbers(column=None, checks=None) -> list[Entry]:
    """Every number of the paper's linear analysis and experiment, recomputed.

    Parameters
    ----------
    column : Column, optional
        The rig (default preset ``bigoni2020``); the massless-blade column is the same with
        ``rho3 = 0``.
    checks : sequence of IntervalCheck, optional
        The measurements against the intervals (:func:`reut.experiment.check_measurements`
        of ``column``), when already computed; computed here otherwise.

    Returns
    -------
    list of Entry
    """
    from . import critical_loads, formulas, quasistatic_loads, ziegler_paradox
    from .experiment import check_measurements

    rig = _rig(column)
    rig0 = rig.replace(c1=0.0, c2=0.0)
    blade0 = rig.replace(rho3=0.0)  # Eq. (23), Eq. (29): massless blade
    blade00 = blade0.replace(c1=0.0, c2=0.0)
    k, l, c, rho = rig.k1, rig.l1, rig.c1, rig.rho1
    unit = k / l
    out: list[Entry] = []

    def first(col, to):
        return critical_loads(col, "reut").first(to, compressive=True)

    # The closed forms hold for the paper's symmetric column (equal bars and hinges, no point
    # masses; the damped ones equal viscosities too): for another one they are not shown
    # (review: a column with l2 = 0.2 m showed the rig's 8.34 N as its own "closed form")
    symmetric = (rig.l1 == rig.l2 and rig.k1 == rig.k2 and rig.rho1 == rig.rho2
                 and rig.m_hinge == 0.0 and rig.m_tip == 0.0)
    damped_symmetric = symmetric and rig.c1 == rig.c2

    # Eq. (23): massless blade, undamped
    fl = formulas.undamped_flutter_interval_massless_blade()
    for j, (to, txt, word) in enumerate((("flutter", "2.542", "lower"),
                                         ("divergence", "4.658", "upper"))):
        out.append(Entry(
            f"eq23_flutter_{word}", "Eq. (23)",
            f"undamped flutter interval, {word} end, massless blade (rho3 = 0)", "k/l",
            float(txt), txt, first(blade00, to) / unit,
            "critical_loads(massless blade, c = 0, reut) / (k/l)",
            fl[j] if symmetric else None))

    # Eq. (29): massless blade, damped; limit c -> 0 and the c^2 coefficient
    pc = ziegler_paradox(blade0, "reut", c=np.array([c]))
    out.append(Entry(
        "eq29_limit", "Eq. (29)",
        "flutter load as c -> 0, massless blade (74/45 k/l)", "k/l", 1.644, "1.644",
        pc.limit_flutter_load / unit,
        "ziegler_paradox(massless blade).limit_flutter_load / (k/l)",
        formulas.damped_flutter_load_massless_blade(k, l, 0.0, rho) / unit
        if damped_symmetric else None))
    coef = (float(pc.flutter_load[0]) - pc.limit_flutter_load) * rho * l**4 / c**2
    massless = formulas.damped_flutter_load_massless_blade
    out.append(Entry(
        "eq29_c2_coefficient", "Eq. (29)",
        "coefficient of c^2/(rho l^4) in the damped flutter load, massless blade, at the "
        "rig's c", "-", 1.2, "1.2", coef,
        "(flutter load at c - limit c -> 0) rho l^4 / c^2, ziegler_paradox",
        (massless(k, l, c, rho) - massless(k, l, 0.0, rho)) * rho * l**4 / c**2
        if damped_symmetric else None))

    # Eq. (22), Eq. (28) at the rig: the printed values are those of Eq. (34)
    rb, lb = rig.rho3 / rho, rig.l3 / l
    fz = formulas.undamped_flutter_interval_heavy(rb, lb) if symmetric else (None, None)
    heavy = (formulas.damped_flutter_load_heavy(k, l, c, rho, rb, lb) if damped_symmetric
             else None)
    how = "formulas.undamped_flutter_interval_heavy(rho3/rho, l3/l) k/l"
    at_34 = "; the paper prints its value in Eq. (34), not with the formula)"
    if symmetric:
        out.append(Entry("eq22_rig_flutter", "Eq. (22)",
                         "undamped flutter load at the rig (closed form" + at_34, "N", 8.34,
                         "8.34", fz[0] * unit, how, fz[0] * unit))
        out.append(Entry("eq22_rig_divergence", "Eq. (22)",
                         "undamped divergence load at the rig (closed form" + at_34, "N",
                         14.26, "14.26", fz[1] * unit, how, fz[1] * unit))
    if damped_symmetric:
        out.append(Entry("eq28_rig_flutter", "Eq. (28)",
                         "damped flutter load at the rig (closed form" + at_34, "N", 5.55,
                         "5.55", heavy, "formulas.damped_flutter_load_heavy(k, l, c, rho, ...)",
                         heavy))

    # Eq. (34): the general solver on the rig
    for key, col, to, txt, what in (
        ("flutter_viscoelastic", rig, "flutter", "5.55", "viscoelastic flutter load"),
        ("flutter_elastic", rig0, "flutter", "8.34", "elastic flutter load"),
        ("divergence_elastic", rig0, "divergence", "14.26", "elastic divergence load"),
        ("divergence_viscoelastic", rig, "divergence", "20.44",
         "viscoelastic divergence load"),
    ):
        cf = None
        if key == "flutter_viscoelastic":
            cf = heavy
        elif key == "flutter_elastic" and symmetric:
            cf = fz[0] * unit
        elif key == "divergence_elastic" and symmetric:
            cf = fz[1] * unit
        out.append(Entry(f"eq34_{key}", "Eq. (34)", f"{what} of the rig", "N",
                         float(txt), txt, first(col, to), "critical_loads(rig, reut)", cf))

    # Appendix A: quasi-static loads of the dead and contact loads
    dq = quasistatic_loads(rig, "dead")
    cq = quasistatic_loads(rig, "contact")
    dqf, cqf = formulas.dead_bifurcation_loads(), formulas.contact_bifurcation_loads()
    for key, val, txt, cf, what in (
        ("dead_1", dq[0], "0.3820", dqf[0], "dead load, first quasi-static bifurcation"),
        ("dead_2", dq[1], "2.618", dqf[1], "dead load, second quasi-static bifurcation"),
        ("contact_tensile", cq[0], "-0.281", cqf[0], "contact load, tensile bifurcation"),
        ("contact_compressive", cq[1], "1.781", cqf[1],
         "contact load, compressive bifurcation"),
    ):
        eq = "Eq. (48)" if key.startswith("dead") else "Eq. (49)"  # unlabelled in the source
        out.append(Entry(f"quasistatic_{key}", f"App. A, {eq}", what, "k/l", float(txt), txt,
                         val / unit, "quasistatic_loads(rig) / (k/l): det(K + P L) = 0",
                         cf if rig.l1 == rig.l2 and rig.k1 == rig.k2 else None))  # K, L only

    # Fig. 8: the measurements and whether each lies in the predicted interval
    from .experiment import IntervalCheck

    checks = check_measurements(rig) if checks is None else _sequence(
        checks, IntervalCheck, "checks", "a sequence of IntervalCheck "
        "(reut.experiment.check_measurements)")
    for ch in checks:
        out.append(Entry(
            f"experiment_{ch.kind}_inside", "Fig. 8",
            f"measured {ch.kind} threshold {ch.measured:g} N lies between the viscoelastic "
            f"({ch.viscoelastic:.2f} N) and elastic ({ch.elastic:.2f} N) predictions", "",
            "inside", "inside", "inside" if ch.inside else "outside",
            "experiment.check_measurements(rig)"))
    return out


# -- simulations ----------------------------------------------------------------------------------
def unstable_mode(column, P, amplitude=0.01) -> tuple[tuple[float, float], tuple[float, float],
                                                      float]:
    """A small initial state along the most unstable mode of the linearised Reut column.

    The eigenvalue ``s`` of largest real part of :func:`reut.eig` ``(column, Reut(P))`` and its
    eigenvector ``(alpha1, alpha2, omega1, omega2)``, scaled so that the larger rotation is
    ``+amplitude``; on it the linearised motion is ``exp(s t)`` times the initial state. For a
    complex ``s`` (flutter) the real part of the eigenvector is taken.

    Parameters
    ----------
    column : Column
        The column's parameters.
    P : float
        Load [N].
    amplitude : float, optional
        Largest initial rotation [rad] (default 0.01).

    Returns
    -------
    alpha0 : tuple of float
        Initial rotations [rad].
    omega0 : tuple of float
        Initial angular velocities [rad/s] (``s alpha0`` for a real ``s``).
    s : float
        Real part of the eigenvalue [1/s] (the growth rate when positive).
    """
    from ._checks import real
    from .linear import eig
    from .loads import Reut

    P = real("P", P, "N", "any", (0.0, 1e15))
    amplitude = real("amplitude", amplitude, "rad", "positive", (1e-15, 1e15))
    e = eig(column, Reut(P))
    i = int(np.argmax(e.values.real))
    v = np.real(np.asarray(e.vectors)[:, i])
    k = int(np.argmax(np.abs(v[:2])))
    v = v * (float(amplitude) / v[k])  # the larger rotation is +amplitude
    return ((float(v[0]), float(v[1])), (float(v[2]), float(v[3])), float(e.values[i].real))


def _rig(column):
    """``column`` (a :class:`~reut.Column`: the report is the rig's paper), default the rig,
    preset ``bigoni2020``."""
    from .column import Column

    if column is None:
        return Column.preset("bigoni2020")
    if not isinstance(column, Column):
        raise ParameterError(f"column = {_brief(column)} is not a Column; allowed: a "
                             "reut.Column, e.g. Column.preset('bigoni2020'), or None (the rig)")
    return column


def _sequence(value, kind, what: str, allowed: str) -> tuple:
    """``value`` as a tuple of ``kind`` instances, else a ParameterError naming ``what``."""
    from ._checks import items as _items

    items = None if isinstance(value, dict) else _items(value)
    if items is None or any(not isinstance(x, kind) for x in items):
        raise ParameterError(f"{what} = {_brief(value)}; allowed: {allowed}")
    return items


def _pair(what: str, value, unit: str) -> tuple[float, float]:
    """Two finite numbers (a two-link state)."""
    from ._checks import state_values

    if isinstance(value, str | bytes | dict) or np.ndim(value) != 1 or len(value) != 2:
        raise ParameterError(f"{what} = {_brief(value)}; allowed: two numbers [{unit}] (the "
                             "report's column has two links)")
    return tuple(float(x) for x in state_values(
        value, (f"{what}[1] [{unit}]", f"{what}[2] [{unit}]")))


@dataclass(frozen=True)
class SimulationCase:
    """One simulation of the report.

    Attributes
    ----------
    key : str
        Name.
    P0 : float
        Load in the straight configuration, transmitted by friction [N].
    alpha0 : tuple of float or None
        Initial rotations [rad]; None for a start along the unstable mode
        (``mode_amplitude``).
    t_end : float
        Final time [s] (long enough for the outcome classification to see the steady state;
        the quick mode keeps it).
    label : str
        The paper's figure.
    paper_outcome : str or None
        The outcome the paper reports, as a :class:`Trajectory` outcome name.
    description : str
        What the run shows, e.g. ``"flutter"``; the numbers table adds the load and the
        initial state (:meth:`describe`).
    dt : float
        Output step [s].
    omega0 : tuple of float
        Initial angular velocities [rad/s] (default at rest).
    mode_amplitude : float or None
        When set, the run starts along the most unstable mode of the linearised column under
        the Reut load ``P0`` (:func:`unstable_mode`), its larger rotation this amplitude [rad].
    """

    key: str
    P0: float
    alpha0: tuple[float, float] | None
    t_end: float
    label: str
    paper_outcome: str | None
    description: str
    dt: float = 0.0025
    omega0: tuple[float, float] = (0.0, 0.0)
    mode_amplitude: float | None = None

    def initial_state(self, column) -> tuple[tuple[float, float], tuple[float, float]]:
        """The initial rotations [rad] and angular velocities [rad/s] for ``column``.

        Parameters
        ----------
        column : Column
            The column (the unstable mode depends on it).

        Returns
        -------
        tuple of (tuple of float, tuple of float)
            ``(alpha0, omega0)``.
        """
        if self.mode_amplitude is not None:
            a0, w0, _ = unstable_mode(column, self.P0, self.mode_amplitude)
            return a0, w0
        return tuple(self.alpha0), tuple(self.omega0)

    def describe(self, start: str) -> str:
        """One line for the numbers table: what, load, and ``start`` (the initial state).

        Parameters
        ----------
        start : str
            The initial state in words (:func:`start_text`).

        Returns
        -------
        str
        """
        return f"{self.description}: friction load {self.P0:g} N, from {start}"


def start_text(alpha0, omega0=(0.0, 0.0), growth_rate=None) -> str:
    """The initial state in words, e.g. ``"alpha1 = alpha2 = 0.01 rad at rest"``.

    Parameters
    ----------
    alpha0 : pair of float
        Initial rotations [rad].
    omega0 : pair of float, optional
        Initial angular velocities [rad/s].
    growth_rate : float, optional
        For a start along the unstable mode: its growth rate [1/s], named in the text.

    Returns
    -------
    str
    """
    a1, a2 = _pair("alpha0", alpha0, "rad")
    w1, w2 = _pair("omega0", omega0, "rad/s")
    rot = (f"alpha1 = alpha2 = {a1:.3g} rad" if a1 == a2
           else f"alpha1 = {a1:.3g} rad, alpha2 = {a2:.3g} rad")
    vel = " at rest" if w1 == w2 == 0.0 else f", omega1 = {w1:.3g}, omega2 = {w2:.3g} rad/s"
    if growth_rate is None:
        return rot + vel
    return (f"a small perturbation along the unstable mode of the linearised column (growth "
            f"rate {growth_rate:.3g} 1/s): {rot}{vel}")


def _cases(cases) -> tuple:
    """``cases`` checked: a sequence of :class:`SimulationCase`."""
    return _sequence(cases, SimulationCase, "cases", "a sequence of SimulationCase, e.g. "
                     "reut.report.SIMULATIONS")


#: The label of a run that tests a statement of the paper from a start the paper does not use.
STATEMENT = "Sect. 3, on divergence"

#: The paper's simulations (Sect. 3) and the record of Fig. 9. The divergence run
#: starts along the unstable mode (issue 3: "a small perturbation along the unstable mode"),
#: its larger rotation 0.01 rad: a start the paper does not use, which tests Sect. 3's closing
#: statement on divergence ("a blowing-up dynamics, which is terminated when the force falls
#: out of the blade"); the paper's own run is Fig. 7's.
SIMULATIONS: tuple[SimulationCase, ...] = (
    SimulationCase("flutter_15N", 15.0, (-0.2, -0.2), 10.0, "Fig. 6",
                   "limit_cycle", "flutter"),
    SimulationCase("divergence_60N", 60.0, None, 3.0, STATEMENT,
                   "off_blade", "divergence blows up until the force leaves the blade (the "
                   "paper's statement, from a start it does not use)", mode_amplitude=0.01),
    SimulationCase("divergence_60N_paper_ic", 60.0, (0.2, 0.2), 10.0,
                   "Fig. 7", "off_blade",
                   "divergence from the paper's initial condition"),
    SimulationCase("record_14N", 14.0, (0.01, 0.01), 10.0, "Fig. 9", None,
                   "flutter record"),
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
    from .friction import FrictionReut
    from .simulate import simulate

    col = _rig(column)
    out = {}
    for case in _cases(cases):
        t_end = case.t_end
        t_eval = np.arange(0.0, t_end + 0.5 * case.dt, case.dt)
        alpha0, omega0 = case.initial_state(col)
        # dopri5 pinned: the report's runs are the ones checked step for step against scipy's
        # RK45 and the C reference (simulate's default for friction is rodas5p)
        out[case.key] = simulate(col, FrictionReut(P0=case.P0), alpha0=alpha0, omega0=omega0,
                                 t_end=t_end, t_eval=t_eval, method="dopri5")
    return out


#: The static friction coefficient above the kinetic one that the report tries: this report's
#: assumption (the paper takes mu_s = mu_d and measures no static coefficient), of the size of
#: the half-width of the measured coefficient's range over the normal loads, 0.71 +- 0.15
#: (App. B: mu decreases with the normal load within that range).
STATIC_EXCESS = 0.15

#: What the threshold in mu_s found with :data:`STATIC_EXCESS` is, said where it is reported.
STATIC_HYPOTHESIS = ("a hypothesis of this report, not a measurement: the paper measures one "
                     "coefficient, 0.71 +- 0.15 decreasing with the normal load (App. B), and "
                     "no static one")


def run_coulomb_study(column=None, cases=SIMULATIONS[:3]) -> dict[str, Any]:
    """The report's runs again under exact Coulomb friction (:mod:`reut.stickslip`).

    Each case with ``mu_s = mu_d`` (the paper's) and ``mu_s = mu_d + 0.15`` (an assumption,
    :data:`STATIC_EXCESS`), and the least ``mu_s`` at which the 60 N column leaves the blade from
    the paper's initial condition (bisection to 0.001 in ``mu_s`` over ``[mu_d, mu_d +
    0.3]``).

    Parameters
    ----------
    column : Column, optional
        The rig (default ``bigoni2020``); it must carry ``v_p`` and ``mu_d``.
    cases : sequence of SimulationCase, optional
        Default the first three of :data:`SIMULATIONS` (15 N flutter, the two 60 N runs).

    Returns
    -------
    dict
        ``runs``: per case and ``mu_s``, outcome, amplitude of alpha1 [rad], period [s], time
        off the blade [s], stick fraction [-], switches, mean and median friction load [N];
        ``threshold_mu_s``: the least ``mu_s`` [-] that takes the paper's 60 N run off the
        blade (None if none in the range); ``mu_d`` [-].
    """
    from .friction import FrictionReut
    from .simulate import simulate

    col = _rig(column)
    mu_d = col.mu_d

    def run(case, mu_s):
        alpha0, omega0 = case.initial_state(col)
        return simulate(col, FrictionReut(P0=case.P0, law="coulomb", mu_s=mu_s),
                        alpha0=alpha0, omega0=omega0, t_end=case.t_end)

    runs = {}
    for case in _cases(cases):
        for mu_s in (mu_d, mu_d + STATIC_EXCESS):
            tr = run(case, mu_s)
            runs[f"{case.key}_mu_s_{mu_s:.2f}"] = {
                "case": case.key, "label": case.label, "P0": case.P0, "mu_s": _round(mu_s),
                "outcome": str(tr.outcome), "amplitude_alpha1": _opt(tr.amplitude_alpha1),
                "period": _opt(tr.period), "off_blade_time": _opt(tr.off_blade_time),
                "stick_fraction": _opt(tr.stick_fraction), "switches": tr.switches,
                "friction_load_mean": _opt(tr.friction_load_mean),
                "friction_load_median": _opt(tr.friction_load_median)}
    threshold = None
    paper = next((c for c in cases if c.key == "divergence_60N_paper_ic"), None)
    if paper is not None:
        lo, hi = mu_d, mu_d + 2 * STATIC_EXCESS
        if run(paper, lo).outcome == "off_blade":
            threshold = lo
        elif run(paper, hi).outcome == "off_blade":
            while hi - lo > 1e-3:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if run(paper, mid).outcome == "off_blade" else (mid, hi)
            threshold = _round(hi, 4)
    return {"mu_d": mu_d, "runs": runs, "threshold_mu_s": threshold}


#: Assumed spreads (one standard deviation, relative) of the identified hinge stiffness and
#: viscosity for the report's Monte Carlo: the paper gives k = 0.531 N m and c = 0.012 N s
#: without an uncertainty (App. B), so these are this project's assumption, stated as such.
K_SPREAD, C_SPREAD = 0.05, 0.20


def run_sweep_studies(column=None, quick=False, workers=None) -> dict[str, Any]:
    """The report's supplementary sweeps (:func:`reut.sweep`) of the friction column.

    * ``chart``: the outcomes over (P0, c) with c1 = c2 = c, and the linear flutter and
      divergence loads of the Reut load (Sect. 2) at each c;
    * ``branch_friction`` and ``branch_reut``: the amplitude of alpha1 against P0 swept up and
      down, each run from the previous final state (the friction load; the ideal Reut load,
      whose up and down runs differ just above its Hopf point: slow growth and slow
      settling within the runs, not hysteresis);
    * ``basin``: the 60 N column from initial rotations (alpha1_0, alpha2_0) at rest;
    * ``montecarlo``: the 15 N and 60 N cases (fixed normal force R = P0 / mu_d) with mu
      uniform over the measured 0.71 +- 0.15 (App. B; mu_s = mu_d) and k, c normal with the
      spreads :data:`K_SPREAD`, :data:`C_SPREAD` (an assumption: the paper gives none).

    Parameters
    ----------
    column : Column, optional
        The rig (default ``bigoni2020``).
    quick : bool, optional
        Coarse grids and few draws (for tests).
    workers : int, optional
        Worker processes (default every core); the results do not depend on it.

    Returns
    -------
    dict
        ``datasets`` (name -> xarray.Dataset) and ``numbers`` (name -> JSON-ready summary).
    """
    from .friction import FrictionReut
    from .loads import Reut
    from .sweep import sweep

    col = _rig(column)
    kw = dict(workers=workers, progress=False)
    q = quick
    ds = {}
    ds["chart"] = sweep(col, FrictionReut(P0=1.0), (-0.2, -0.2),
                        grid=[f"P0=2:40:{6 if q else 20}", f"c=log:1e-4:3e-2:{3 if q else 8}"],
                        outputs=["outcome", "regime", "flutter_load", "divergence_load",
                                 "amplitude_alpha1", "off_blade_time"], t_end=10.0, **kw)
    ds["branch_friction"] = sweep(col, FrictionReut(P0=1.0), (-0.2, -0.2),
                                  grid=[f"P0=1:30:{6 if q else 30}"], follow="both",
                                  t_end=10.0, **kw)
    ds["branch_reut"] = sweep(col, Reut(1.0), (0.01, 0.0), grid=[f"P0=4:8:{5 if q else 21}"],
                              follow="both", t_end=20.0, **kw)
    n = 5 if q else 13
    ds["basin"] = sweep(col, FrictionReut(P0=60.0), None,
                        grid=[f"alpha1_0=-0.3:0.3:{n}", f"alpha2_0=-0.3:0.3:{n}"], t_end=5.0,
                        **kw)
    draws = 8 if q else 100
    mc = [f"mu=uniform:{col.mu_d - 0.15:.4g}:{col.mu_d + 0.15:.4g}",
          f"k=normal:{col.k1:.6g}:{K_SPREAD * col.k1:.6g}",
          f"c=normal:{col.c1:.6g}:{C_SPREAD * col.c1:.6g}"]
    for P0, t_end in ((15.0, 10.0), (60.0, 5.0)):
        ds[f"montecarlo_{P0:g}N"] = sweep(col, FrictionReut(R=P0 / col.mu_d), (-0.2, -0.2),
                                          sample=mc, samples=draws, seed=2020, t_end=t_end,
                                          **kw)
    return {"datasets": ds, "numbers": _sweep_numbers(ds, col)}


class _NoHopfPoint(ParameterError):
    """The column has no Hopf point, so :func:`run_cycle_study` has no branch to follow."""


def run_cycle_study(column=None, quick=False) -> dict[str, Any]:
    """The report's branches of limit cycles (:mod:`reut.cycles`), supplementary.

    The Hopf point of the Reut load with its first Lyapunov coefficient; the branch of the
    friction load (eps of the rig) from the Hopf point to 15 N, the paper's flutter case
    (Sect. 3); the branch of the ideal Reut load from the Hopf point until an orbit leaves the
    blade. ``quick``: only the Reut load's branch, to 6 N.

    Parameters
    ----------
    column : Column, optional
        The rig (default ``bigoni2020``).
    quick : bool, optional
        The short version (for tests).

    Returns
    -------
    dict
        ``branches`` (name -> CycleBranch) and ``numbers`` (JSON-ready).
    """
    from .cycles import continue_cycles, hopf_points, orbit_from_hopf
    from .friction import FrictionReut
    from .loads import Reut

    col = _rig(column)
    out: dict[str, Any] = {}
    hopfs = hopf_points(col, Reut(1.0))
    if not hopfs:
        raise _NoHopfPoint("the column has no Hopf point under the Reut load (undamped "
                             "hinges: its flutter begins at a collision of imaginary roots), "
                             "so no branch of small cycles; allowed: hinge viscosities > 0")
    hopf = hopfs[0]
    loads = {"reut": (Reut(1.0), 6.0 if quick else 15.0)}
    if not quick:
        loads["friction"] = (FrictionReut(P0=1.0), 15.0)
    for name, (load, to) in loads.items():
        start = orbit_from_hopf(col, load, hopf, hopf.P + 1e-3 * hopf.P)
        out[name] = continue_cycles(col, load, start, to, hopf=hopf)
    nums: dict[str, Any] = {"hopf": {k: (_round(v) if isinstance(v, float) else v)
                                     for k, v in hopf.to_dict().items() if k != "units"}}
    nums["hopf"]["amplitude_slopes"] = [_round(v) for v in hopf.amplitude_slopes]
    for name, br in out.items():
        last = br.orbits[-1]
        nums[name] = {
            "orbits": len(br.orbits), "stop_reason": br.stop_reason,
            "bifurcations": [{"type": b["type"], "P_N": _round(b["P"], 4)}
                             for b in br.bifurcations],
            "last": {"P_N": _round(last.P), "period_s": _round(last.period),
                     "amplitude_alpha1_rad": _round(last.amplitudes[0]),
                     "stable": last.stable},
            "largest_trivial_multiplier_error":
                float(f"{max(o.trivial_error for o in br.orbits):.1e}"),
            "unstable_orbits": int(sum(not o.stable for o in br.orbits))}
    return {"branches": out, "numbers": nums}


def _counts(ds) -> dict[str, int]:
    vals, counts = np.unique(ds["outcome"].values.astype(str), return_counts=True)
    return {str(v): int(c) for v, c in zip(vals, counts, strict=True)}


def _sweep_numbers(ds, col) -> dict[str, Any]:
    """The sweeps' figures for numbers.json (deterministic, rounded)."""
    out: dict[str, Any] = {}
    ch = ds["chart"]
    out["chart"] = {"P0_N": [_round(float(ch.P0.min())), _round(float(ch.P0.max())),
                             int(ch.sizes["P0"])],
                    "c_N_m_s_per_rad": [_round(float(ch.c.min())), _round(float(ch.c.max())),
                                        int(ch.sizes["c"])],
                    "outcomes": _counts(ch),
                    "linear_flutter_load_N": [_opt(v) for v in ch.flutter_load.isel(P0=0).values],
                    "linear_divergence_load_N": [_opt(v) for v in
                                                 ch.divergence_load.isel(P0=0).values]}
    from .linear import critical_loads

    flutter = critical_loads(col, "reut").first("flutter")
    for key in ("branch_friction", "branch_reut"):
        b = ds[key]
        up, down = b.sel(direction="up"), b.sel(direction="down")
        differ = [float(p) for p, u, d in zip(b.P0.values, up.outcome.values,
                                              down.outcome.values, strict=True) if u != d]
        both = np.isfinite(up.amplitude_alpha1.values) & np.isfinite(down.amplitude_alpha1.values)
        gap = float(np.max(np.abs(up.amplitude_alpha1.values[both]
                                  - down.amplitude_alpha1.values[both]))) if both.any() else None
        cycles = [float(p) for p, o in zip(b.P0.values, down.outcome.values, strict=True)
                  if o == "limit_cycle"]
        below = [p for p in cycles if flutter is not None and p < flutter]
        out[key] = {"P0_N": [_round(float(b.P0.min())), _round(float(b.P0.max())),
                             int(b.sizes["P0"])],
                    "linear_flutter_load_N": _opt(flutter),
                    "cycles_below_the_flutter_load_N": [_round(p) for p in below],
                    "outcomes_up": _counts(up), "outcomes_down": _counts(down),
                    "P0_where_up_and_down_differ_N": [_round(p) for p in differ],
                    "largest_amplitude_difference_rad": _opt(gap),
                    "amplitude_alpha1_up_rad": [_opt(v) for v in up.amplitude_alpha1.values],
                    "amplitude_alpha1_down_rad": [_opt(v) for v in
                                                  down.amplitude_alpha1.values]}
    ba = ds["basin"]
    paper = ba.sel(alpha1_0=0.2, alpha2_0=0.2, method="nearest")  # exact on the full grid
    oc = ba.outcome.values.astype(str)
    out["basin"] = {"P0_N": 60.0, "grid_rad": [-0.3, 0.3, int(ba.sizes["alpha1_0"])],
                    "outcomes": _counts(ba),
                    "fraction_off_blade": _round(float(np.mean(oc == "off_blade")), 4),
                    "paper_initial_state_outcome": str(paper.outcome.values)}
    for P0 in (15, 60):
        m = ds[f"montecarlo_{P0}N"]
        amp = m.amplitude_alpha1.values
        amp = amp[np.isfinite(amp)]
        out[f"montecarlo_{P0}N"] = {
            "R_N": _round(P0 / col.mu_d), "draws": int(m.sizes["sample"]), "seed": 2020,
            "mu": f"{col.mu_d - 0.15:.4g} to {col.mu_d + 0.15:.4g}, mu_s = mu_d",
            "P0_range_N": [_round(P0 / col.mu_d * (col.mu_d - 0.15)),
                           _round(P0 / col.mu_d * (col.mu_d + 0.15))],
            "k_relative_sd": K_SPREAD, "c_relative_sd": C_SPREAD,
            "outcomes": _counts(m),
            "amplitude_alpha1_rad": None if not amp.size else {
                "mean": _round(float(np.mean(amp)), 6), "sd": _round(float(np.std(amp)), 6),
                "p05": _round(float(np.percentile(amp, 5)), 6),
                "p95": _round(float(np.percentile(amp, 95)), 6)}}
    return out


def _opt(x, digits=6):
    return None if x is None or not math.isfinite(float(x)) else _round(float(x), digits)


def simulation_numbers(trajectories, cases=SIMULATIONS,
                       column=None) -> tuple[list[Entry], dict[str, Any]]:
    """Entries for the outcomes the paper states, and a summary of every simulation.

    Parameters
    ----------
    trajectories : dict of str to Trajectory
        From :func:`run_simulations`.
    cases : sequence of SimulationCase, optional
        The cases run.
    column : Column, optional
        The column simulated (default the rig), for the unstable mode and the blade's length.

    Returns
    -------
    entries : list of Entry
        Paper outcome against computed outcome (Sect. 3: "flutter ... degenerates into a limit
        cycle motion, while divergence ... is terminated when the force falls out of the
        blade").
    summary : dict
        Per simulation: load, initial state (read from the trajectory) and its description,
        outcome, amplitudes [rad, m], period [s], time off the blade [s], and of the friction
        force: the fraction of time in stick, the first stick [s], the median |P| [N], and
        the least distance of the contact from the blade's ends [m].
    """

    from collections.abc import Mapping

    if not isinstance(trajectories, Mapping):
        raise ParameterError(f"trajectories = {_brief(trajectories)}; allowed: a dict of case "
                             "key to Trajectory (reut.report.run_simulations)")
    col = _rig(column)
    entries, summary = [], {}
    for case in _cases(cases):
        tr = trajectories.get(case.key)
        if tr is None:
            continue
        alpha0 = [_round(float(np.asarray(tr.alpha1)[0])), _round(float(np.asarray(tr.alpha2)[0]))]
        omega0 = [_round(float(np.asarray(tr.omega1)[0])), _round(float(np.asarray(tr.omega2)[0]))]
        rate = (unstable_mode(col, case.P0, case.mode_amplitude)[2]
                if case.mode_amplitude is not None else None)
        start = start_text(alpha0, omega0, rate)
        if case.paper_outcome is not None:
            entries.append(Entry(
                f"sim_{case.key}_outcome", case.label,
                f"simulated outcome, {case.describe(start)}", "", case.paper_outcome,
                case.paper_outcome, str(tr.outcome),
                "simulate(rig, FrictionReut(P0), alpha0, omega0).outcome"))
        rec = {"P0": case.P0, "alpha0": alpha0, "omega0": omega0, "start": start,
               "label": case.label, "outcome": str(tr.outcome),
               "paper_outcome": case.paper_outcome,
               "mode_growth_rate": _opt(rate)}
        for name in ("amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y", "period",
                     "off_blade_time"):
            rec[name] = _opt(getattr(tr, name, None))
        t = np.asarray(tr.t)
        slip = np.asarray(getattr(tr, "slip", np.ones(t.shape, bool))).astype(bool)
        stick = ~slip
        rec["stick_fraction"] = _round(float(stick.mean()), 6) if t.size else None
        rec["first_stick_time"] = _round(float(t[np.argmax(stick)]), 6) if stick.any() else None
        P = np.asarray(getattr(tr, "P", []), dtype=float)
        rec["median_friction_force"] = _opt(np.median(np.abs(P))) if P.size else None
        c = np.asarray(getattr(tr, "c", []), dtype=float)
        margin = 0.5 * col.l3 - np.max(np.abs(c)) if c.size else math.nan
        rec["contact_margin"] = round(float(margin), 9) + 0.0 if math.isfinite(margin) else None
        rec["t_end"] = _round(float(t[-1]), 6)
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
    """A figure of the report: its files' stem, title, caption, the part of the paper it
    belongs to, and the paper's figure it recomputes (None: supplementary)."""

    stem: str
    title: str
    caption: str
    label: str
    paper: int | None = None


def numbers_document(entries, summary, checks, loops, column, skipped,
                     coulomb=None, sweeps=None, cycles=None, figures=None,
                     provenance=None) -> dict[str, Any]:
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
    coulomb : dict, optional
        The runs under exact Coulomb friction (:func:`run_coulomb_study`), as
        ``exact_coulomb`` (supplementary: the paper's friction is regularised).
    sweeps : dict, optional
        The supplementary sweeps' figures (:func:`run_sweep_studies`), as ``sweeps``.
    cycles : dict, optional
        The branches of limit cycles (:func:`run_cycle_study`), as ``cycles``.
    figures : sequence of _Figure, optional
        The report's figures: with them the document gains ``coverage``, every figure,
        equation, table and appendix of the paper with its status in this run
        (:func:`reut.coverage.coverage`), and ``verdict``, the counts of the banner.
    provenance : dict, optional
        Who made the report, when, with what (:func:`provenance`), as ``provenance``: the
        one key that differs between two runs.

    Returns
    -------
    dict
        JSON-ready document.
    """
    from .coverage import coverage, verdict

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
        **({"exact_coulomb": coulomb} if coulomb else {}),
        **({"sweeps": sweeps} if sweeps else {}),
        **({"cycles": cycles} if cycles else {}),
        **({"coverage": [row.to_dict() for row in coverage(entries, figures, summary)],
            "verdict": verdict(entries)} if figures is not None else {}),
        **({"provenance": provenance} if provenance is not None else {}),
    }


def provenance(command: str, quick: bool = False) -> dict[str, Any]:
    """Who made a report, when and with what: the ``provenance`` of ``numbers.json``.

    Parameters
    ----------
    command : str
        The command line (or Python call) that asked for it.
    quick : bool, optional
        Whether the figures were made at the reduced resolution.

    Returns
    -------
    dict
        ``reut`` version, the git commit of the source (None outside a checkout, with
        ``"-dirty"`` when it has uncommitted changes), the date (UTC, ISO 8601), the command,
        the machine (platform, processor, CPU count), Python and the versions of the
        libraries the numbers depend on.
    """
    import datetime
    import importlib.metadata as md
    import os
    import platform
    import subprocess

    from . import __version__

    src = Path(__file__).resolve().parent
    commit = None
    try:
        run = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        if run.returncode == 0:
            commit = run.stdout.strip()
            dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--", "."],
                                   capture_output=True, text=True, timeout=10)
            if dirty.returncode == 0 and dirty.stdout.strip():
                commit += "-dirty"
    except (OSError, subprocess.SubprocessError):
        commit = None
    libs = {}
    for name in ("numpy", "scipy", "numba", "matplotlib", "xarray", "zarr", "distributed",
                 "pillow", "imageio-ffmpeg", "markdown-it-py"):
        try:
            libs[name] = md.version(name)
        except md.PackageNotFoundError:
            libs[name] = None
    return {
        "reut_version": __version__,
        "git_commit": commit,
        "date_utc": datetime.datetime.now(datetime.UTC).replace(microsecond=0).isoformat(),
        "command": command,
        "quick": bool(quick),
        "machine": {"platform": platform.platform(), "processor": platform.machine(),
                    "cpus": os.cpu_count()},
        "python": platform.python_version(),
        "libraries": libs,
    }


def _emit(progress, msg):
    if progress is not None:
        progress(msg)


def reproduce(out="out", quick=False, progress: Callable[[str], None] | None = None,
              column=None, mp4=True, command: str | None = None) -> ReproduceResult:
    """Regenerate the paper: numbers, figures, animations and the self-contained report.

    Everything is written into a temporary folder inside ``out`` and moved into place only
    at the end (``figures/``, ``animations/`` and ``docs/`` as a whole, then ``numbers.json``
    and ``report.html``: these pieces belong to the report and are replaced), so that a run
    that fails or is interrupted leaves the previous complete set untouched and no stray
    files. Other files in ``out`` are left alone.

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
    command : str, optional
        The command that asked for the report, kept in its provenance (default: this call,
        written as Python).

    Returns
    -------
    ReproduceResult

    Raises
    ------
    ParameterError
        If the output folder cannot be created or written, or the column is not a damped
        two-link :class:`~reut.Column` (``c1 > 0``).
    """
    import os
    import shutil
    import tempfile

    if not isinstance(out, str | os.PathLike):
        raise ParameterError(f"output folder = {out!r} is not a folder name; allowed: a str or "
                             "a pathlib.Path")
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress = {progress!r} is not callable; allowed: None or a "
                             "function of one str")
    for flag, value in (("quick", quick), ("mp4", mp4)):
        if not isinstance(value, bool | np.bool_):
            raise ParameterError(f"{flag} = {value!r} is not a bool; allowed: True or False")
    if command is not None and not isinstance(command, str):
        raise ParameterError(f"command = {command!r} is not a str; allowed: None or the "
                             "command line that asked for the report")
    if column is not None:
        from .column import Column

        if not isinstance(column, Column):
            raise ParameterError(f"column = {type(column).__name__}: the report is of the "
                                 "paper's two-link column; allowed: a reut.Column")
        if not column.c1 > 0:
            raise ParameterError(f"column c1 = {column.c1!r} N m s/rad: the report's Ziegler "
                                 "paradox (Eq. (29), its c^2 coefficient) is of a damped column; "
                                 "allowed: c1 > 0 [N m s/rad]")
    if command is None:
        command = f"reut.reproduce(out={os.fspath(out)!r}, quick={bool(quick)}, mp4={bool(mp4)})"
    if not os.fspath(out).strip():  # Path('') would be the current folder
        raise ParameterError("output folder '' is empty; allowed: a folder name")
    out = Path(out)
    if not str(out).strip():
        raise ParameterError("output folder '' is empty; allowed: a folder name")
    if out.exists() and not out.is_dir():
        raise ParameterError(f"output folder {str(out)!r} exists and is not a folder; "
                             "allowed: a folder for the report (made if missing)")
    try:
        out.mkdir(exist_ok=True)
        _clean_stale(out)
        work = Path(tempfile.mkdtemp(prefix=".reproduce-", dir=out))
        (work / _OWNER).write_text(f"{os.getpid()}\n")
    except OSError as exc:
        raise ParameterError(f"output folder {str(out)!r} cannot be written: {exc}") from None
    try:
        res = _reproduce_into(work, out, quick, progress, column, mp4, command)
        _move_into_place(work, out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    from .coverage import verdict

    v = verdict(res.entries)
    _emit(progress, f"done in {res.timings['total']:.1f} s: {len(res.entries)} rows in all; "
                    f"{v['printed_numbers_within']} of the {v['printed_numbers']} printed numbers "
                    f"within the printed precision, {v['qualitative_agree']} of "
                    f"{v['qualitative']} worded outcomes as in the paper; report: {res.report}")
    return res


#: What :func:`reproduce` writes into its folder, moved into place in this order.
_PIECES = ("figures", "animations", "docs", "numbers.json", "report.html")
#: In a work folder: the owner's process id, and the journal of a commit under way.
_OWNER, _JOURNAL = "owner.pid", "COMMITTING"


def _move_into_place(work: Path, out: Path) -> None:
    """Replace the pieces in ``out`` by those in ``work``, all or none.

    Each old piece is renamed into ``work/.previous`` before the new one takes its place; a
    journal file marks the commit as under way. Ctrl-C, SIGTERM and SIGHUP are held back for
    the few renames; an :class:`OSError` rolls every piece back. A run killed outright
    (SIGKILL) inside the renames leaves the journal, and the next run rolls it back
    (:func:`_clean_stale`): ``out`` always ends with the old set or the new one, never a mix.
    """
    import os

    old = work / ".previous"
    old.mkdir()
    (work / _JOURNAL).write_text("\n".join(_PIECES) + "\n")
    with _signals_held():
        name = _PIECES[0]
        try:
            for name in _PIECES:
                dst = out / name
                if dst.exists() or dst.is_symlink():
                    os.rename(dst, old / name)
                os.rename(work / name, dst)
        except OSError as exc:
            _roll_back(work, out)
            raise ParameterError(f"output folder {str(out)!r}: {name} cannot be replaced: "
                                 f"{exc.strerror} (the previous files are kept)") from None
        (work / _JOURNAL).unlink()


def _remove(path: Path) -> None:
    import shutil

    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


def _roll_back(work: Path, out: Path) -> None:
    """Undo a commit of :func:`_move_into_place` that did not finish: the old pieces back."""
    import os

    old = work / ".previous"
    for name in _PIECES:
        dst, kept = out / name, old / name
        if kept.exists() or kept.is_symlink():  # the old piece was set aside: restore it
            _remove(dst)
            os.rename(kept, dst)
        elif not (work / name).exists():  # the new piece was placed where there was none
            _remove(dst)


def _clean_stale(out: Path) -> None:
    """Remove the work folders of earlier runs that died (killed, power cut), rolling back a
    commit they left half done; folders of runs still alive are left alone."""
    import os
    import shutil

    for stale in out.glob(".reproduce-*"):
        if not stale.is_dir() or stale.is_symlink():
            continue
        try:
            pid = int((stale / _OWNER).read_text().strip())
        except (OSError, ValueError):
            pid = None
        if pid is not None and pid != os.getpid() and _alive(pid):
            continue
        if (stale / _JOURNAL).exists():
            _roll_back(stale, out)
        shutil.rmtree(stale, ignore_errors=True)


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


class _signals_held:
    """Hold back SIGINT, SIGTERM and SIGHUP (delivered on exit), in the main thread on POSIX."""

    def __enter__(self):
        import signal
        import threading

        self._mask = None
        if hasattr(signal, "pthread_sigmask") and threading.current_thread() is \
                threading.main_thread():
            held = {signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", signal.SIGTERM)}
            self._mask = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        return self

    def __exit__(self, *exc):
        import signal

        if self._mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, self._mask)
        return False


def _reproduce_into(work: Path, out: Path, quick, progress, column, mp4,
                    command: str) -> ReproduceResult:
    """The stages of :func:`reproduce`, writing into ``work``; the result names ``out``."""
    from . import ziegler_paradox
    from ._io import write_atomic
    from .experiment import check_measurements
    from .plot import (
        blade_loop_work,
        column_loop_work,
        figure_data,
        plot_chart,
        plot_loci,
        plot_loop_work,
        plot_paradox,
        plot_thresholds,
        save,
    )

    figdir, anidir = work / "figures", work / "animations"
    for d in (figdir, anidir):
        d.mkdir()
    rig = _rig(column)
    res = ReproduceResult(out, out / "report.html", out / "numbers.json")
    figures: list[_Figure] = []
    anims: list[tuple[str, str, str]] = []
    n_stages = 6
    t_all = time.perf_counter()

    def final(paths):
        return [out / p.relative_to(work) for p in paths]

    def stage(k, name):
        _emit(progress, f"[{k}/{n_stages}] {name} ...")
        return time.perf_counter()

    def done(name, t0, extra=""):
        dt = time.perf_counter() - t0
        res.timings[name] = dt
        _emit(progress, f"      {name}: done in {dt:.1f} s{extra}")

    def fig_out(fig, stem, title, caption, label, paper=None):
        res.figures.extend(final(save(fig, figdir / stem)))
        write_atomic(figdir / f"{stem}.csv", figure_data(fig))  # the data drawn, with units
        res.figures.append(out / "figures" / f"{stem}.csv")
        figures.append(_Figure(stem, title, caption, label, paper))

    # 1. numbers --------------------------------------------------------------------------------
    t0 = stage(1, "numbers of the linear analysis and the experiment")
    checks = check_measurements(rig)
    entries = linear_numbers(rig, checks)
    loops = {}
    P_loop, d_loop, th_loop, a_loop = 15.0, 0.05, 0.3, (0.2, 0.3)
    blade = [blade_loop_work(P_loop, d_loop, th_loop, "reut"),
             blade_loop_work(P_loop, d_loop, th_loop, "dead")]
    col_loops = [column_loop_work(rig, P_loop, *a_loop, "reut"),
                 column_loop_work(rig, P_loop, *a_loop, "dead")]
    for lw, where in [(b, "blade") for b in blade] + [(c_, "column") for c_ in col_loops]:
        loops[f"{where}_{lw.load}"] = {
            "P": P_loop, "total_J": _round(lw.total, 6),
            "exact_J": None if lw.exact is None else _round(lw.exact, 6),
            "per_movement_J": [_round(w, 6) + 0.0 for w in lw.per_movement]}
    entries.append(Entry("loop_work_reut", "Fig. 2",
                         "sign of the work of the Reut force over the closed loop (blade)", "",
                         "positive", "positive", _sign_word(blade[0].total),
                         "plot.blade_loop_work('reut'): line integral of F . v"))
    entries.append(Entry("loop_work_dead", "App. A, Eqs. (38), (39)",
                         "work of the dead force over the same loop (the dead load admits a "
                         "potential: it is conservative)", "", "zero", "zero",
                         _sign_word(blade[1].total), "plot.blade_loop_work('dead')"))
    done("numbers", t0, f" ({len(entries)} numbers: linear analysis, experiment, closed-loop "
                        "work)")

    # 2. linear figures ---------------------------------------------------------------------------
    t0 = stage(2, "figures of the linear analysis")
    by_id = {e.id: e for e in entries}
    nP = 301 if quick else 801
    cmax = max(4 * rig.c1, 0.05)
    nc = 41 if quick else 121
    c_grid = np.linspace(0.0, cmax, nc)[1:]
    pc_rig = ziegler_paradox(rig, "reut", c=c_grid)
    pc_blade = ziegler_paradox(rig.replace(rho3=0.0), "reut", c=c_grid)
    cap = _linear_captions(rig, by_id, checks, blade, col_loops, pc_blade,
                           P_loop, d_loop, th_loop, a_loop, pc_rig=pc_rig)
    fig_out(plot_loci(rig.replace(c1=0.0, c2=0.0), P=np.linspace(-6.6, 26.6, nP)),
            "loci_undamped", "Eigenvalue loci, undamped hinges", cap["loci_undamped"],
            "Sect. 2.1, Eqs. (15), (16), (19), (20), (22)")
    fig_out(plot_loci(rig, P=np.linspace(-6.6, 26.6, nP)), "loci_damped",
            "Eigenvalue loci, viscoelastic hinges", cap["loci_damped"],
            "Sect. 2.2, Eqs. (24), (26), (28)")
    shape = (151, 101) if quick else (401, 301)
    fig_out(plot_chart(rig, "reut", c=np.linspace(0.0, cmax, shape[1]),
                       P=np.linspace(0.0, 6 * rig.k1 / rig.l1, shape[0]), paradox=pc_rig),
            "stability_chart", "Stability chart of the Reut column in the (c, P) plane",
            cap["stability_chart"], "Sect. 2.2")
    fig_out(plot_paradox([(pc_rig, "rig (heavy blade)"),
                          (pc_blade, "massless blade")], column=rig),
            "ziegler_paradox", "The Ziegler paradox", cap["ziegler_paradox"],
            "Eqs. (28), (29), (23)")
    fig_out(plot_thresholds(checks), "fig8_thresholds",
            "Thresholds predicted and measured, recomputed", cap["fig8_thresholds"],
            "Fig. 8, Eq. (34)", paper=8)
    fig_out(plot_loop_work(blade, col_loops, P=P_loop, d=d_loop, dtheta=th_loop),
            "fig2_loop_work", "The work of the Reut force over a closed loop, computed "
                              "(Fig. 2 sketches it)", cap["fig2_loop_work"], "Fig. 2, Eq. (8)",
            paper=2)
    done("linear figures", t0)

    # 3. simulations ---------------------------------------------------------------------------
    loads = ", ".join(dict.fromkeys(f"{c.P0:g} N" for c in SIMULATIONS))
    t0 = stage(3, f"nonlinear simulations with friction ({loads})")
    trajectories: dict[str, Any] = {}
    try:
        trajectories = run_simulations(rig)
    except ImportError as exc:
        res.skipped.append(f"simulations: reut.simulate is not available ({exc})")
    summary: dict[str, Any] = {}
    if trajectories:
        sim_entries, summary = simulation_numbers(trajectories, column=rig)
        entries.extend(sim_entries)
        extra = ", ".join(f"{k}: {v['outcome']}" for k, v in summary.items())
        done("simulations", t0, f" ({len(sim_entries)} more numbers, {len(entries)} in all; "
                                f"{extra})")
    else:
        done("simulations", t0, " (skipped)")
    coulomb: dict[str, Any] = {}
    if trajectories and rig.mu_d is not None and rig.v_p is not None:
        t0 = time.perf_counter()  # part of stage 3
        coulomb = run_coulomb_study(rig)
        done("exact Coulomb runs", t0, f" ({len(coulomb['runs'])} runs; threshold mu_s "
                                        f"{coulomb['threshold_mu_s']})")

    # 4. simulation figures ---------------------------------------------------------------------
    t0 = stage(4, "figures of the simulations")
    if trajectories:
        _simulation_figures(rig, trajectories, summary, fig_out)
        done("simulation figures", t0)
    else:
        done("simulation figures", t0, " (skipped: no simulations)")
    sweeps: dict[str, Any] = {}
    cycles: dict[str, Any] = {}
    if trajectories and rig.mu_d is not None and rig.v_p is not None:
        t0 = time.perf_counter()  # part of stage 4
        studies = run_sweep_studies(rig, quick=quick)
        sweeps = studies["numbers"]
        _sweep_figures(studies["datasets"], sweeps, fig_out)
        done("sweeps", t0, f" ({sum(d['outcome'].size for d in studies['datasets'].values())} "
                           "runs, supplementary figures)")
        t0 = time.perf_counter()
        try:
            cyc = run_cycle_study(rig, quick=quick)
        except _NoHopfPoint as exc:  # no branch of small cycles
            done("branches of cycles", t0, f" (none: {exc})")
        else:
            cycles = cyc["numbers"]
            _cycle_figure(cyc, studies["datasets"], summary, fig_out)
            done("branches of cycles", t0, f" (Hopf point {cyc['numbers']['hopf']['P']:.4g} N, "
                                           f"{cyc['numbers']['hopf']['criticality']})")

    # 5. animations ------------------------------------------------------------------------------
    t0 = stage(5, "animations")
    if trajectories:
        from .animate import animate

        for key, stem, kw, what in (
            ("flutter_15N", "flutter_15N", {"speed": 1.0, "t_stop": 4.0 if quick else 8.0},
             "Flutter (Fig. 6)"),
            ("divergence_60N_paper_ic", "divergence_60N_paper_ic",
             {"speed": 1.0, "t_stop": 3.0 if quick else 5.0},
             "Fig. 7, from the paper's initial condition"),
            ("divergence_60N", "divergence_60N", {"speed": 0.2},
             "Divergence from a small perturbation (beside Fig. 7)"),
        ):
            tr = trajectories.get(key)
            if tr is None:
                continue
            rec = summary[key]
            pace = "real time" if kw["speed"] == 1.0 else "slowed down"
            title = f"{what}, friction load {rec['P0']:g} N ({pace})"
            a = animate(rig, tr, anidir / f"{stem}.gif", fps=12 if quick else 20,
                        title=title, mp4=mp4, max_frames=60 if quick else 240, **kw)
            res.animations.extend(final([a.gif]))
            if a.mp4 is not None:
                res.animations.extend(final([a.mp4]))
            elif a.mp4_skipped and not any("mp4" in s for s in res.skipped):
                res.skipped.append(f"mp4 animations: {a.mp4_skipped}")
            anims.append((stem, title, f"{a.n_frames} frames at {a.fps:g} frames/s, "
                                       f"{a.speed:.3g} simulated s per s"))
        done("animations", t0, f" ({len(res.animations)} files)")
    else:
        done("animations", t0, " (skipped: no simulations)")

    # 6. numbers.json and report.html -------------------------------------------------------
    t0 = stage(6, "numbers.json and report.html")
    from .report_html import write_notes

    res.entries = entries
    write_notes(work / "docs")
    doc = numbers_document(entries, summary, checks, loops, rig, res.skipped, coulomb,
                           sweeps, cycles, figures=figures,
                           provenance=provenance(command, quick=quick))
    write_atomic(work / "numbers.json",
                 json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    page = render_html(doc, entries, figures, anims, work, res.skipped)
    write_atomic(work / "report.html", page)
    done("report", t0)
    res.timings["total"] = time.perf_counter() - t_all
    return res


def _sign_word(x: float, tol: float = 1e-9) -> str:
    return "positive" if x > tol else ("negative" if x < -tol else "zero")


def _visc_text(column) -> str:
    if column.c1 == column.c2:
        return f"c1 = c2 = {column.c1:.3g} N m s/rad"
    return f"c1 = {column.c1:.3g} N m s/rad, c2 = {column.c2:.3g} N m s/rad"


def _mj(work: float) -> str:
    """A work [J] in mJ to 0.1 mJ, rounding noise shown as 0.0 (never "-0.0")."""
    return f"{round(work * 1e3, 1) + 0.0:.1f}"


def _linear_captions(rig, by_id, checks, blade, col_loops, pc_blade, P_loop, d_loop, th_loop,
                     a_loop, pc_rig=None) -> dict[str, str]:
    """Captions of the linear figures, every number in them computed (the paper's in words)."""
    def val(key):
        return float(by_id[f"eq34_{key}"].computed)

    unit = rig.k1 / rig.l1
    el_fl, el_div = val("flutter_elastic"), val("divergence_elastic")
    ve_fl, ve_div = val("flutter_viscoelastic"), val("divergence_viscoelastic")
    meas = " and ".join(f"{ch.measured:g} N ({ch.kind}, "
                        f"{'inside' if ch.inside else 'OUTSIDE'} the predicted interval)"
                        for ch in checks)
    reut_b, reut_c = blade[0], col_loops[0]
    a1, a2 = a_loop
    return {
        "loci_undamped": (
            "Real parts (growth rates) and imaginary parts (circular frequencies) of the four "
            "eigenvalues against the load, for the dead, Ziegler, frictionless-contact and Reut "
            "loads, c1 = c2 = 0. Ziegler and Reut coincide (Sect. 2: identical characteristic "
            f"polynomial): flutter between {el_fl:.2f} N and {el_div:.2f} N, then divergence "
            "(Eq. (34) prints 8.34 N and 14.26 N for the rig)."),
        "loci_damped": (
            f"As above with the rig's viscosity {_visc_text(rig)}: flutter starts at "
            f"{ve_fl:.2f} N and divergence at {ve_div:.2f} N (Eq. (34) prints 5.55 N "
            "and 20.44 N for the rig); the dead and contact thresholds do not move "
            "(quasi-static, Appendix A)."),
        "stability_chart": (
            "Regimes of the linearised rig with c1 = c2 = c; the dashed line is the rig's "
            f"c = {rig.c1:.3g} N m s/rad, the dots at c = 0 the undamped thresholds, the curve "
            "the flutter load from the Routh-Hurwitz conditions. The strip on the left is "
            "c = 0 exactly, the undamped column"
            + (f": stable up to {pc_rig.undamped_flutter_load:.2f} N there, while the flutter "
               f"load tends to {pc_rig.limit_flutter_load:.2f} N as c -> 0 (the jump of the "
               "Ziegler paradox, Sect. 2.2)." if pc_rig is not None else ".")),
        "ziegler_paradox": (
            "Flutter load against the hinge viscosity c1 = c2 = c. As c -> 0 it tends to a limit "
            "(open dot) below the undamped flutter load (dashed): for the massless blade "
            f"{pc_blade.limit_flutter_load / unit:.4g} k/l against "
            f"{pc_blade.undamped_flutter_load / unit:.4g} k/l (Eqs. (29) and (23) print "
            "74/45 = 1.644 and 2.542)."),
        "fig8_thresholds": (
            "Predicted flutter and divergence thresholds of the viscoelastic (squares) and "
            f"elastic (diamonds) models, and the rig's measurements {meas} (dots)."),
        "fig2_loop_work": (
            "Fig. 2 made quantitative. Left: a rigid blade against the "
            "cylinder, moved through the four movements of the figure (translate orthogonally "
            f"to the cylinder by {d_loop * 1e3:g} mm, rotate anticlockwise by {th_loop:g} rad "
            "about the centre, translate back, rotate back about the contact point). Right: "
            f"cumulative work of the Reut force (P = {P_loop:g} N, acting wherever the blade "
            f"meets the cylinder's axis), {_sign_word(reut_b.total)}, "
            f"{reut_b.total * 1e3:.4g} mJ (P d dtheta = {P_loop * d_loop * th_loop * 1e3:.4g} "
            f"mJ), of which {reut_b.per_movement[1] * 1e3:.4g} mJ in movement 2; the dead force "
            f"(on a fixed material point) does {_mj(blade[1].total)} mJ. Dotted: the "
            f"column itself over a rectangular loop in (alpha1, alpha2) = ({a1:g}, {a2:g}) rad: "
            f"{reut_c.total * 1e3:.4g} mJ for the Reut load (P l1 alpha2 sin(alpha1) by "
            f"Green's theorem on Eq. (8)), {_mj(col_loops[1].total)} mJ for the dead load."),
    }


def _outcome_text(rec) -> str:
    """The outcome, its time off the blade, and whether it agrees with the paper."""
    outcome, paper = rec["outcome"], rec.get("paper_outcome")
    when = (f" at t = {rec['off_blade_time']:.3f} s" if outcome == "off_blade"
            and rec.get("off_blade_time") is not None else "")
    text = f"Outcome: {outcome}{when}"
    words = {"off_blade": "the contact leaves the blade",
             "limit_cycle": "the motion settles on a limit cycle"}
    if paper is None:
        return text + "."
    if outcome == paper and rec.get("label") == STATEMENT:
        return text + f": {words.get(paper, paper)}, as the paper states of divergence."
    if outcome == paper:
        return text + f": {words.get(paper, paper)}, as in the paper."
    return text + f", where the paper reports {paper} ({words.get(paper, paper)})."


def _simulation_captions(rig, summary) -> dict[str, str]:
    """Captions of the simulation figures, built from the runs' summaries."""
    vp = f"v_p = {rig.v_p * 1e3:g} mm/s" if rig.v_p is not None else "v_p unset"
    caps = {}
    rec = summary.get("record_14N")
    if rec is not None:
        caps["fig9_record_14N"] = (
            f"Simulated transverse displacement of the head against time at a friction load of "
            f"{rec['P0']:g} N, cylinder speed {vp}, from {rec['start']} (the paper does not "
            f"state the experiment's initial disturbance). {_outcome_text(rec)} "
            + _cycle_text(rec))
    rec = summary.get("flutter_15N")
    if rec is not None:
        caps["fig6_flutter_15N"] = (
            f"Deformed column over one period of the final motion (friction load {rec['P0']:g} "
            f"N, {vp}, from {rec['start']}): bars black, blade grey, contact with the cylinder "
            f"red, the head's track yellow. {_outcome_text(rec)} " + _cycle_text(rec)
            + _contact_text(rec))
    div = summary.get("divergence_60N")
    pic = summary.get("divergence_60N_paper_ic")
    if pic is not None:
        text = (f"Deformed column under a friction load of {pic['P0']:g} N, {vp}, from the "
                f"initial condition stated in the caption of Fig. 7, {pic['start']}, until the "
                f"end of the run. {_outcome_text(pic)} " + _cycle_text(pic))
        if pic["outcome"] != "off_blade":
            text += " " + _stick_text(pic)
            if div is not None and div["outcome"] == "off_blade":
                text += (" From a small perturbation (the next figure) the contact leaves the "
                         "blade, as the paper states of divergence; the evidence of both runs "
                         "is the figure after it.")
        caps["fig7_divergence_60N"] = text
    if div is not None:
        caps["divergence_60N_perturbed"] = (
            f"Deformed column under the same friction load of {div['P0']:g} N, {vp}, from "
            f"{div['start']}, until the end of the run: the explanation beside Fig. 7. "
            f"{_outcome_text(div)}")
    if pic is not None or div is not None:
        parts = []
        for rec, what in ((pic, "from the paper's initial condition"),
                          (div, "from the small perturbation")):
            if rec is None:
                continue
            if rec["outcome"] == "off_blade" and rec.get("off_blade_time") is not None:
                part = f"{what} the contact reaches the blade's end at t = " \
                       f"{rec['off_blade_time']:.3f} s"
                if rec.get("median_friction_force") is not None:
                    part += f" (median |P| {rec['median_friction_force']:.3g} N)"
            else:
                part = f"{what} it stays on the blade ({rec['outcome']})"
                if rec.get("contact_margin") is not None:
                    part += f", at least {rec['contact_margin'] * 1e3:.1f} mm from its ends"
                if rec.get("median_friction_force") is not None:
                    part += (f", the friction force mostly far below P0 (median |P| "
                             f"{rec['median_friction_force']:.2g} N) while the contact sticks")
            parts.append(part)
        caps["contact_60N"] = (
            "The contact coordinate c of Eq. (2) (top; dashed: the blade's ends, where the "
            "load is lost) and the load transmitted by friction P (bottom) against time, for "
            "both 60 N runs: " + "; ".join(parts) + ".")
    return caps


def _stick_text(rec) -> str:
    """Why a run stays on the blade, in the numbers of its friction force (the notes on the
    dynamics)."""
    parts = []
    if rec.get("first_stick_time") is not None and rec.get("stick_fraction"):
        parts.append(
            f"Released from this large tilt the contact sticks to the cylinder by "
            f"t = {rec['first_stick_time'] * 1e3:.1f} ms and is in stick "
            f"{rec['stick_fraction']:.0%} of the run")
        if rec.get("median_friction_force") is not None:
            parts.append(
                "while it sticks the friction force is only what keeps the sliding speed near "
                f"zero (median |P| {rec['median_friction_force']:.2g} N, not "
                f"{rec['P0']:g} N), so the divergence is starved")
    if rec.get("contact_margin") is not None and rec["contact_margin"] > 0:
        parts.append(
            f"the contact stays on the blade, at least {rec['contact_margin'] * 1e3:.1f} mm "
            "from its ends")
    return ("; ".join(parts) + " (the notes on the dynamics, docs/dynamics.html).") if parts else ""


def _sweep_figures(datasets, numbers, fig_out) -> None:
    """The supplementary figures of the sweeps (:func:`run_sweep_studies`)."""
    from .plot import plot_sweep

    ch = numbers["chart"]
    fig_out(plot_sweep(datasets["chart"], title="Friction column: outcomes over (c, P0), "
                                                "linear critical loads over them"),
            "sweep_chart", "The nonlinear stability chart",
            f"Outcome of 10-s runs of the friction column from alpha1 = alpha2 = -0.2 rad at "
            f"rest over P0 (rows) and c1 = c2 = c (columns, logarithmic); the lines are the "
            f"linear flutter (solid) and divergence (dashed) loads of the Reut load at each c "
            f"(Sect. 2). Outcomes: {_fmt_counts(ch['outcomes'])}. Not in the paper.",
            "supplementary, Sect. 2.2 and 3")
    for key, what in (("branch_friction", "the friction load"),
                      ("branch_reut", "the ideal Reut load")):
        b = numbers[key]
        differ = b["P0_where_up_and_down_differ_N"]
        below = b["cycles_below_the_flutter_load_N"]
        fl = b["linear_flutter_load_N"]
        if below:
            hyst = (f"cycles persist below the linear flutter load {fl:.4g} N, at P0 = "
                    f"{', '.join(f'{p:g}' for p in below)} N: hysteresis")
        elif differ:
            hyst = (f"up and down differ at P0 = {', '.join(f'{p:g}' for p in differ)} N, all "
                    f"above the linear flutter load {fl:.4g} N, where the straight state is "
                    "unstable: swept up, the runs start from the nearly straight end of a run "
                    "that decayed and do not grow onto the cycle within the run, so this is "
                    "slow growth, not a second stable state; on this grid no cycle is found "
                    "below the flutter load, but a window of coexisting states narrower than "
                    "its step is not resolved by it (the branch of cycles below locates its "
                    "folds)")
        else:
            hyst = "up and down agree at every load: no hysteresis"
        fig_out(plot_sweep(datasets[key], title=f"Amplitude of alpha1 against P0, {what}, "
                                                "swept up and down"),
                f"sweep_{key}", f"The branch of cycles under {what}",
                f"Limit-cycle amplitude of alpha1 against P0 [N] swept up (filled circles) and "
                f"down (hollow squares), each run from the final state of the one before "
                f"(a run that leaves the blade is followed by one from the start state); the "
                f"ticks along the bottom mark the runs without a cycle, by outcome; {hyst}. "
                "Not in the paper.", "supplementary, Sect. 3")
    ba = numbers["basin"]
    fig_out(plot_sweep(datasets["basin"], title="60 N: outcome against the initial rotations"),
            "sweep_basin", "From which initial states the 60 N column leaves the blade",
            f"Outcome of 5-s runs under the 60 N friction load from rest at (alpha1_0, "
            f"alpha2_0) [rad]; {100 * ba['fraction_off_blade']:.0f} % of the states leave the "
            f"blade, the grid point nearest the paper's (0.2, 0.2) rad gives "
            f"{ba['paper_initial_state_outcome']} "
            f"(compare Fig. 7). Outcomes: {_fmt_counts(ba['outcomes'])}. Not in the paper.",
            "supplementary, Fig. 7")
    for P0 in (15, 60):
        m = numbers[f"montecarlo_{P0}N"]
        a = m["amplitude_alpha1_rad"]
        amp = (f"limit-cycle amplitude {a['mean']:.3f} +- {a['sd']:.3f} rad (5-95 %: "
               f"{a['p05']:.3f}-{a['p95']:.3f})" if a else "no limit cycle")
        fig_out(plot_sweep(datasets[f"montecarlo_{P0}N"],
                           title=f"Monte Carlo at R = {m['R_N']:.4g} N (P0 = {P0} N at mu_d)"),
                f"sweep_montecarlo_{P0}N", f"The spread of outcomes at {P0} N",
                f"{m['draws']} draws (seed {m['seed']}) of mu uniform over {m['mu']} (the "
                f"range of the measured coefficient over the normal loads, App. B; drawn "
                f"here at one normal force, so that P0 = R mu spans "
                f"{m['P0_range_N'][0]:.3g} to {m['P0_range_N'][1]:.3g} N), k and c normal "
                f"with relative standard deviations {m['k_relative_sd']:g} and "
                f"{m['c_relative_sd']:g} (assumed: the paper gives none), at the normal "
                f"force R = {m['R_N']:.4g} N; outcomes "
                f"{_fmt_counts(m['outcomes'])}; {amp}. Not in the paper.",
                "supplementary, App. B")


def _cycle_figure(cyc, datasets, summary, fig_out) -> None:
    """The bifurcation diagram: the friction load's branch of cycles from the Hopf point,
    the sweep's runs over it and the simulated cycle of the paper's 15 N run marked (the Reut
    load's in quick mode)."""
    from .plot import plot_cycles

    name = "friction" if "friction" in cyc["branches"] else "reut"
    br = cyc["branches"][name]
    nums = cyc["numbers"]
    h = nums["hopf"]
    marks = []
    flu = summary.get("flutter_15N") or {}
    if name == "friction" and flu.get("amplitude_alpha1") is not None:
        marks.append((flu["P0"], flu["amplitude_alpha1"],
                      "reut's cycle of the paper's 15 N run (Fig. 6)"))
    sweep = datasets.get("branch_friction" if name == "friction" else "branch_reut")
    folds = [b["P_N"] for b in nums[name]["bifurcations"] if b["type"] == "fold"]
    unstable = nums[name]["unstable_orbits"]
    fold_text = (f"two folds of cycles, at {folds[0]:.4g} and {folds[1]:.4g} N, bound a narrow "
                 f"window where cycles of three amplitudes coexist ({unstable} unstable orbits "
                 "between the folds)" if len(folds) == 2 else f"{len(folds)} folds of cycles")
    fig_out(plot_cycles(br, sweep=sweep, marks=marks,
                        title=f"Branch of limit cycles, {name} load, from the Hopf point"),
            f"cycles_{name}", "The bifurcation diagram of the flutter cycles",
            f"Amplitude of alpha1 and period of the periodic orbits continued from the Hopf "
            f"point at {h['P']:.4g} N (first Lyapunov coefficient "
            f"{h['first_lyapunov']:.3g} 1/rad^2: {h['criticality']}) by shooting and "
            "pseudo-arclength steps (reut cycles); solid "
            f"stable, dashed unstable (Floquet multipliers); {fold_text}; the open markers are "
            "the sweep's simulations swept up and down"
            + ("; the star the cycle of the paper's 15 N run (Fig. 6), as simulated here "
               "(the paper gives no amplitude). " if marks else ". ") +
            f"{br.stop_reason[:1].upper() + br.stop_reason[1:]}. Not in the paper.",
            "supplementary, Sect. 3")


def _fmt_counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in counts.items())


def _simulation_figures(rig, trajectories, summary, fig_out) -> None:
    from .plot import plot_contact, plot_friction, plot_history, plot_phase, plot_snapshots

    caps = _simulation_captions(rig, summary)
    vp = f", v_p = {rig.v_p * 1e3:g} mm/s" if rig.v_p is not None else ""
    rec = trajectories.get("record_14N")
    if rec is not None:
        P0 = summary["record_14N"]["P0"]
        fig_out(plot_history(rec, title=f"Simulated transverse displacement of the head, "
                                        f"friction load {P0:g} N{vp}"),
                "fig9_record_14N", "The flutter record at 14 N, simulated", caps["fig9_record_14N"],
                "Fig. 9, Eq. (10)", paper=9)
    flu = trajectories.get("flutter_15N")
    if flu is not None:
        P0 = summary["flutter_15N"]["P0"]
        t = np.asarray(flu.t)
        per = summary["flutter_15N"].get("period") or 0.6
        t1 = t[-1]
        times = np.linspace(max(t[0], t1 - per), t1, 8)
        fig_out(plot_snapshots(rig, flu, times=times, track_from=max(t[0], t1 - 2 * per),
                               title=f"Flutter, friction load {P0:g} N: one period of the "
                                     "final motion"),
                "fig6_flutter_15N", "Flutter at 15 N, recomputed",
                caps["fig6_flutter_15N"], "Fig. 6, Eq. (10)", paper=6)
        fig_out(plot_phase(flu, steady_from=0.5 * t1, title=f"Phase portrait, friction load "
                                                             f"{P0:g} N"),
                "phase_portrait",
                "Phase portrait of the limit cycle" if flu.outcome == "limit_cycle"
                else f"Phase portrait ({flu.outcome})",
                "Rotation against angular velocity of both bars; the second half of the run "
                f"(dark) lies on the final motion ({summary['flutter_15N']['outcome']}).",
                "Sect. 3")
        fig_out(plot_friction(flu, rig, t_max=min(t1, 3.0),
                              title=f"Friction force and stick/slip, friction load {P0:g} N "
                                    "(shaded: stick)"),
                "friction", "Friction force and stick/slip",
                "The load transmitted by friction, P = R mu(v_rel), and the relative velocity "
                "of blade and cylinder (Eqs. (32), (33)); shaded: stick, where the "
                "regularised law is inside |v_rel| < eps v_p.", "Eqs. (32), (33)")
    div = trajectories.get("divergence_60N")
    pic = trajectories.get("divergence_60N_paper_ic")
    if pic is not None:
        rec = summary["divergence_60N_paper_ic"]
        fig_out(plot_snapshots(rig, pic, n=8, title=f"Friction load {rec['P0']:g} N from the "
                                                    "paper's initial condition"),
                "fig7_divergence_60N", "Divergence at 60 N from the paper's initial condition, "
                                       "recomputed",
                caps["fig7_divergence_60N"], "Fig. 7, Eq. (10)", paper=7)
    if div is not None:
        P0 = summary["divergence_60N"]["P0"]
        fig_out(plot_snapshots(rig, div, n=8, title=f"Divergence, friction load {P0:g} N, "
                                                    "from a small perturbation"),
                "divergence_60N_perturbed", "The same load from a small perturbation",
                caps["divergence_60N_perturbed"], "beside Fig. 7")
    runs = [(tr, lab) for tr, lab in ((pic, "the paper's initial condition"),
                                      (div, "a small perturbation")) if tr is not None]
    if runs:
        P0 = (summary.get("divergence_60N_paper_ic") or summary["divergence_60N"])["P0"]
        fig_out(plot_contact(runs, rig, title=f"{P0:g} N: the contact on the blade, both runs "
                                              "(x: it leaves the blade)"),
                "contact_60N", "The evidence: where the load acts on the blade, both runs",
                caps["contact_60N"], "beside Fig. 7")


def _contact_text(rec) -> str:
    """The contact's share of stick and the friction force it transmits (a run's summary)."""
    if not rec.get("stick_fraction"):
        return ""
    text = (f" The contact sticks to the cylinder (inside the regularisation band |v_rel| < "
            f"eps v_p, Eq. (32)) {rec['stick_fraction']:.0%} of the run")
    if rec.get("median_friction_force") is not None:
        text += (f"; the median friction force is {rec['median_friction_force']:.2g} N, not "
                 f"P0 = {rec['P0']:g} N, which it reaches only while sliding")
    return text + " (exact Coulomb friction: the supplementary table)."


def _cycle_text(rec) -> str:
    parts = []
    if rec.get("amplitude_head_y") is not None:
        parts.append(f"head amplitude {rec['amplitude_head_y'] * 1e3:.1f} mm")
    if rec.get("period") is not None:
        parts.append(f"period {rec['period']:.3f} s")
    return (", ".join(parts) + ".") if parts else ""


# -- the page's notes ----------------------------------------------------------------------------
def _changed_parameters(doc) -> list[str]:
    """The parameters of the column of ``doc`` that are not those of the preset
    ``bigoni2020`` (the paper's rig, as ``doc`` rounds them), by name, in the column's
    order."""
    from .column import Column

    ref = {k: (None if v is None else _round(v))
           for k, v in Column.preset("bigoni2020").to_dict().items()}
    own = doc["column"]["parameters"]
    names = list(own) + [name for name in ref if name not in own]
    missing = object()
    return [name for name in names if own.get(name, missing) != ref.get(name, missing)]


def _is_the_rig(doc) -> bool:
    """Whether the column of ``doc`` is the preset ``bigoni2020`` unchanged."""
    return not _changed_parameters(doc)


def _simulation_notes(doc) -> list[str]:
    """Notes on the simulations, built from their summaries in ``doc``."""
    sims = doc.get("simulations") or {}
    notes = []
    pic = sims.get("divergence_60N_paper_ic")
    if pic is not None:
        start = start_text(pic["alpha0"], pic["omega0"])
        if pic["outcome"] == "off_blade":
            notes.append(f"{pic['P0']:g} N from the paper's initial condition ({start}) leaves "
                         "the blade, as in the paper.")
        else:
            text = (f"{pic['P0']:g} N from the paper's initial condition ({start}) does not "
                    f"leave the blade with these column parameters (outcome {pic['outcome']}): "
                    "see the figure above")
            if _is_the_rig(doc):
                text += (" and the notes on the dynamics (docs/dynamics.html), where the "
                         "margin is studied for the rig (it "
                         "leaves the blade with halved hinge viscosity, without viscosity, or "
                         "at a larger load: at 70 N, not at 60 N)")
            cou = doc.get("exact_coulomb") or {}
            if cou.get("threshold_mu_s") is not None:
                text += (f". Under exact Coulomb friction it leaves the blade once the static "
                         f"coefficient mu_s >= {cou['threshold_mu_s']:g} (mu_d = "
                         f"{cou['mu_d']:g}): static friction above the kinetic one, which "
                         "the paper's regularised law leaves out, would give the paper's "
                         f"outcome: {STATIC_HYPOTHESIS} (supplementary table)")
            notes.append(text + ".")
    rec = sims.get("record_14N")
    if rec is not None:
        notes.append(f"The simulated record of Fig. 9 starts from {rec['start']} (the "
                     "paper does not state the experiment's initial disturbance).")
    div = sims.get("divergence_60N")
    if div is not None:
        notes.append(f"The divergence run beside Fig. 7 starts from {div['start']}; "
                     "Fig. 7 itself is the run from the paper's initial condition.")
    return notes

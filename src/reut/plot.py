"""Figures of the paper, recomputed: compute first, then plot (python-control style).

Every ``*_data`` function computes and returns a small result object with named fields and no
matplotlib; every ``plot_*`` function draws such a result (or computes it from the column) and
returns the :class:`matplotlib.figure.Figure`, whose axes are ``fig.axes``. Matplotlib is
imported inside the plotting functions only, through :class:`~matplotlib.figure.Figure` and the
Agg canvas (no pyplot, no display), so ``import reut`` never loads it.

Figures (Bigoni & Misseroni 2020):

* :func:`plot_loci` -- eigenvalue loci, Re s [1/s] and Im s [rad/s] against P [N], one column
  per load (dead, Ziegler, contact, Reut), Sect. 2 and Appendix A.
* :func:`plot_chart` -- regimes of the Reut column in the (c, P) plane, the rig's c marked.
* :func:`plot_paradox` -- the Ziegler paradox, flutter load against c, Eqs. (28),
  Eq. (29), Eq. (22).
* :func:`plot_thresholds` -- Fig. 8: predicted intervals Eq. (34) and the rig's
  measured thresholds.
* :func:`plot_history` -- Fig. 9: the head's transverse displacement against time.
* :func:`plot_snapshots` -- Figs. 6 and 7: drawings of the
  deformed column, the head's track in yellow.
* :func:`plot_phase` -- phase portrait of the limit cycle.
* :func:`plot_friction` -- friction force and stick/slip against time.
* :func:`plot_loop_work` -- Fig. 2 made quantitative: work of the Reut force
  over a closed loop of configurations, against zero for the dead load.

:func:`save` writes a figure as PNG and SVG atomically and deterministically (no dates, fixed
SVG ids).
"""

from __future__ import annotations

import io
import math
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import _brief, read_only_fields
from ._checks import items as _items
from .errors import ParameterError
from .paradox import column_ratio  # noqa: F401  (the chart's default, here as before)

__all__ = [
    "REGIME_COLORS",
    "LOAD_NAMES",
    "LociData",
    "default_load_range",
    "loci_data",
    "plot_loci",
    "ChartData",
    "chart_data",
    "plot_chart",
    "plot_paradox",
    "plot_thresholds",
    "plot_history",
    "plot_snapshots",
    "snapshot_times",
    "plot_phase",
    "plot_friction",
    "LoopWork",
    "blade_loop_work",
    "column_loop_work",
    "plot_loop_work",
    "column_points",
    "OUTCOME_COLORS",
    "plot_sweep",
    "plot_cycles",
    "plot_contact",
    "figure_data",
    "save",
]

LOAD_NAMES = ("dead", "ziegler", "contact", "reut")
_LOAD_TITLES = {"dead": "dead", "ziegler": "Ziegler", "contact": "contact", "reut": "Reut"}
#: Fill colours of the regimes, in the order of :data:`reut.REGIMES` (stable, flutter,
#: divergence, flutter-divergence): light tints of Okabe & Ito's colour-blind-safe palette
#: (bluish green, orange, sky blue, reddish purple), told apart by hue and by lightness.
REGIME_COLORS = ("#b3e0d2", "#f5c46b", "#a9d6f2", "#e0a3c6")
_HEAD_TRACK = "#f2c500"  # the paper's yellow

_RC = {
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "svg.hashsalt": "reut",
    "svg.fonttype": "path",
    "figure.dpi": 100,
}


def _new_figure(nrows=1, ncols=1, figsize=(6.4, 4.0), **kw):
    """A pyplot-free figure on the Agg canvas and its axes array."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=figsize, layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _rc():
    import matplotlib

    return matplotlib.rc_context(_RC)


def _regime_spans(ax, x, codes, alpha=0.8):
    """Shade the runs of equal regime code along ``x``."""
    codes = np.asarray(codes)
    if codes.size == 0:
        return
    edges = np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])
    start = 0
    for i in range(1, codes.size + 1):
        if i == codes.size or codes[i] != codes[start]:
            ax.axvspan(edges[start], edges[i], color=REGIME_COLORS[int(codes[start])],
                       alpha=alpha, lw=0, zorder=0)
            start = i


def _regime_legend(ax, codes_present, loc="upper left", extra=()):
    """One legend: the regimes present, then the ``extra`` handles (a second call of
    ``ax.legend`` would replace the first)."""
    from matplotlib.patches import Patch

    from .linear import REGIMES

    handles = [Patch(color=REGIME_COLORS[i], label=REGIMES[i]) for i in sorted(codes_present)]
    handles += list(extra)
    if handles:
        ax.legend(handles=handles, loc=loc, framealpha=0.9)


def _damping_text(column) -> str:
    if hasattr(column, "links"):
        what = f"{column.links} links, "
        if not column.damped:
            return what + "undamped"
        visc = sorted(set(column.viscosities))
        shown = f"c = {visc[0]:.3g}" if len(visc) == 1 else "c = " + ", ".join(
            f"{v:.3g}" for v in column.viscosities)
        return what + f"damped, {shown} N m s/rad"
    if not column.damped:
        return "undamped, c1 = c2 = 0"
    if column.c1 == column.c2:
        return f"damped, c1 = c2 = {column.c1:.3g} N m s/rad"
    return f"damped, c1 = {column.c1:.3g}, c2 = {column.c2:.3g} N m s/rad"


# -- eigenvalue loci ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class LociData:
    """Eigenvalues of the linearised column along a load range, for several loads.

    Attributes
    ----------
    P : ndarray, shape (n,)
        Loads [N].
    eigenvalues : dict of str to ndarray, shape (n, 2N)
        Roots ``s`` [1/s] for each load by name (four for the column).
    regime : dict of str to ndarray, shape (n,)
        Regime codes into :data:`reut.REGIMES`.
    critical : dict of str to list of float
        Changes of regime inside the range [N] (:func:`reut.critical_loads`).
    column : Column
        The column analysed.
    """

    P: np.ndarray
    eigenvalues: dict[str, np.ndarray]
    regime: dict[str, np.ndarray]
    critical: dict[str, list[float]]
    column: Any

    def __post_init__(self) -> None:
        read_only_fields(self)


def default_load_range(column) -> tuple[float, float]:
    """The default load range of the loci, ``-1.5 k1/l1`` to ``6 k1/l1``.

    Parameters
    ----------
    column : Column
        The column's parameters.

    Returns
    -------
    tuple of float
        ``(Pmin, Pmax)`` [N].
    """
    u = _structure(column).load_unit
    return (-1.5 * u, 6.0 * u)


def loci_data(column, loads=LOAD_NAMES, P=None, n=801, critical=True) -> LociData:
    """Compute the eigenvalue loci of ``column`` for each load.

    Parameters
    ----------
    column : Column
        The column's parameters.
    loads : sequence of str, optional
        Load names; default all four.
    P : array_like, optional
        Loads [N]; default ``n`` points over :func:`default_load_range`.
    n : int, optional
        Number of loads when ``P`` is not given.
    critical : bool, optional
        Also find the changes of regime inside the range (:func:`reut.critical_loads`);
        False leaves ``critical`` empty, for a caller that finds them itself.

    Returns
    -------
    LociData
        Eigenvalues, regimes and critical loads.
    """
    from . import stability_map
    from ._checks import real_array
    from .column import MAGNITUDE
    from .linear import critical_loads
    from .loads import load_class

    _structure(column)
    loads = _load_names(loads)
    if not isinstance(critical, bool | np.bool_):
        raise ParameterError(f"critical = {_brief(critical)} is not a bool; allowed: True or "
                             "False")
    if P is None:
        n = _count(n, 2, 100_000, "loads")
        lo, hi = default_load_range(column)
        P = np.linspace(lo, hi, int(n))
    P = real_array("P", P, "N", "any", (0.0, MAGNITUDE[1]))
    if P.size < 2:
        raise ParameterError(f"P = {_brief(P)}: allowed: a 1-D array of at least 2 loads [N]")
    _increasing("P", P, "loads [N]")
    eigs, regs, crit = {}, {}, {}
    if hasattr(column, "links"):  # too ill-conditioned: refused, as for the column (once)
        from .linear import _analysed

        _analysed(column)
    for load in loads:
        name = load_class(load).name
        if hasattr(column, "links"):  # a chain: its 2N roots, the N-link regime rule
            from .linear_chain import _Pencil

            pen = _Pencil(column, load_class(name))
            eigs[name] = np.linalg.eigvals(pen.A0[None] + P[:, None, None] * pen.A1[None])
            regs[name] = pen.regimes(P)
        else:
            m = stability_map(column, name, P=P)
            eigs[name] = m.eigenvalues
            regs[name] = m.regime
        if critical:
            cl = critical_loads(column, name, (float(P.min()), float(P.max())))
            crit[name] = [t.P for t in cl.transitions]
        else:
            crit[name] = []
    return LociData(P, eigs, regs, crit, column)


def plot_loci(column=None, loads=LOAD_NAMES, P=None, data: LociData | None = None, title=None):
    """Eigenvalue loci: Re s [1/s] (top row) and Im s [rad/s] (bottom row) against P [N].

    Parameters
    ----------
    column : Column, optional
        The column; needed unless ``data`` is given.
    loads : sequence of str, optional
        Loads, one column of panels each.
    P : array_like, optional
        Loads [N] (see :func:`loci_data`).
    data : LociData, optional
        Precomputed loci (then none of ``column``, ``loads``, ``P``: the data holds its own).
    title : str, optional
        Figure title; default names the column's damping.

    Returns
    -------
    matplotlib.figure.Figure
        Axes ``fig.axes``: Re panels first, then Im panels, in load order.
    """
    if data is None:
        if column is None:
            raise ParameterError("plot_loci needs a column or precomputed data")
        data = loci_data(column, loads, P)
    else:
        _given(data, LociData, "data", "a LociData; allowed: the result of reut.plot.loci_data")
        _given_with_data("plot_loci", data, column=column, P=P,
                         loads=None if loads is LOAD_NAMES else loads)
    names = list(data.eigenvalues)
    fig, axes = _new_figure(2, len(names), figsize=(2.6 * len(names) + 0.6, 5.0), sharex="col")
    present = set()
    with _rc():
        for j, name in enumerate(names):
            lam = data.eigenvalues[name]
            codes = data.regime[name]
            present.update(np.unique(codes).tolist())
            for i, part in enumerate((lam.real, lam.imag)):
                ax = axes[i, j]
                _regime_spans(ax, data.P, codes)
                Px = np.broadcast_to(data.P[:, None], part.shape)
                ax.plot(Px.ravel(), part.ravel(), ".", ms=1.2, color="#1f3b73", rasterized=True)
                for Pc in data.critical[name]:
                    ax.axvline(Pc, color="#7a1f1f", lw=0.8, ls="--")
                    if i == 0:  # the load printed where the growth rate changes sign
                        ax.annotate(f"{Pc:.2f} N", (Pc, 0.0), xycoords=("data", "axes fraction"),
                                    xytext=(2, 3), textcoords="offset points", fontsize=6.5,
                                    rotation=90, va="bottom", color="#7a1f1f")
                ax.axhline(0.0, color="k", lw=0.5)
                ax.set_xlim(data.P[0], data.P[-1])
            axes[0, j].set_title(f"{_LOAD_TITLES.get(name, name)} load")
            axes[1, j].set_xlabel("load P [N]")
        axes[0, 0].set_ylabel("growth rate Re s [1/s]")
        axes[1, 0].set_ylabel("circular frequency Im s [rad/s]")
        _regime_legend(axes[0, 0], present)
        # the default title wrapped to the figure's width (one or two loads: 3.2 or 5.8 in),
        # not cut off; a caller's title as given
        fig.suptitle(title or textwrap.fill(
            f"Eigenvalue loci, {_damping_text(data.column)} (dashed: changes of regime)",
            width=max(28, int(10 * fig.get_figwidth()))))
    return fig


# -- stability chart ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class ChartData:
    """Regimes of a load on a (c, P) grid, with ``c1 = c2 = c`` (or ``c2 = ratio c1``).

    Attributes
    ----------
    c : ndarray, shape (nc,)
        Hinge viscosity c1 [N m s/rad].
    P : ndarray, shape (nP,)
        Loads [N].
    regime : ndarray, shape (nP, nc)
        Regime codes into :data:`reut.REGIMES`.
    load : str
        The load.
    ratio : float
        ``c2 / c1``.
    column : Column or Chain
        The structure (its own c1 is the one marked; a chain's hinges have ``c_i = c1 d_i``,
        :func:`viscosity_pattern`, and ``ratio`` is ``d_2``).
    """

    c: np.ndarray
    P: np.ndarray
    regime: np.ndarray
    load: str
    ratio: float
    column: Any

    def __post_init__(self) -> None:
        read_only_fields(self)


def _no_ratio_for_a_chain(structure, ratio) -> None:
    """Refuse ``ratio`` for a chain, which keeps its own pattern (:func:`viscosity_pattern`):
    it would be ignored."""
    from .chain import Chain

    if isinstance(structure, Chain) and ratio is not None:
        raise ParameterError(f"ratio = {ratio!r} is for the two-link Column (c2 = ratio c1); a "
                             "chain keeps its own pattern of viscosities; allowed: no ratio")


#: Largest number of loads or viscosities of a chart (:func:`chart_data`'s ``n``).
MAX_CHART = 4096


def chart_data(column, load="reut", c=None, P=None, ratio=None, n=(401, 301)) -> ChartData:
    """Regimes in the (c, P) plane via :func:`reut.stability_map`.

    Parameters
    ----------
    column : Column or Chain
        The structure; ``c1`` and ``c2`` are replaced by the grid (a chain's viscosities by
        ``c1 d``, its own pattern :func:`viscosity_pattern`).
    load : str, optional
        Load name (default ``"reut"``).
    c : array_like, optional
        Viscosities c1 [N m s/rad]; default ``n[1]`` points from 0 to ``max(4 c1, 0.05)``.
    P : array_like, optional
        Loads [N]; default ``n[0]`` points from 0 to ``6 k1/l1``.
    ratio : float, optional
        ``c2 / c1`` [-] of a column; default its own (:func:`reut.paradox.column_ratio`: its
        ``c2 / c1``, 1 when its ``c1 = 0``).
    n : tuple of int, optional
        Grid sizes ``(nP, nc)`` for the defaults, each 2 to :data:`MAX_CHART`.

    Returns
    -------
    ChartData
    """
    from . import stability_map
    from ._checks import real_array
    from .chain import Chain
    from .column import MAGNITUDE
    from .loads import load_class
    from .system import as_chain

    as_chain(column)  # a Column or a Chain, else a clear error
    try:
        if isinstance(n, str | bytes) or len(n) != 2:
            raise TypeError
        n = tuple(_count(k, 2, MAX_CHART, "") for k in n)
    except (TypeError, ParameterError):
        raise ParameterError(f"n = {n!r}; allowed: two integers (nP, nc), each from 2 to "
                             f"{MAX_CHART}") from None
    c1, unit = _first_hinge(column)
    if c is None:
        c = np.linspace(0.0, max(4.0 * c1, 0.05), int(n[1]))
    if P is None:
        P = np.linspace(0.0, 6.0 * unit, int(n[0]))
    c = real_array("c", c, "N m s/rad", "nonnegative", (0.0, MAGNITUDE[1]))
    P = real_array("P", P, "N", "any", (0.0, MAGNITUDE[1]))
    _increasing("c", c, "viscosities [N m s/rad]")
    _increasing("P", P, "loads [N]")
    _no_ratio_for_a_chain(column, ratio)
    if isinstance(column, Chain):  # the chain's own pattern of viscosities, scaled by c1
        from .linear_chain import chain_regimes

        d = viscosity_pattern(column)
        regime = np.empty((P.size, c.size), dtype=int)
        for j, cj in enumerate(c):
            regime[:, j] = chain_regimes(column.replace(viscosities=tuple(cj * d)), load, P)
        ratio = float(d[1]) if column.links > 1 else 1.0
        return ChartData(c, P, regime, load_class(load).name, ratio, column)
    from .paradox import _check_ratio

    ratio = _check_ratio(ratio, column)
    m = stability_map(column, load, P=P[:, None], c1=c[None, :], c2=ratio * c[None, :])
    return ChartData(c, P, np.asarray(m.regime), load_class(load).name, float(ratio), column)


def paradox_curve(structure, load, c, ratio=None):
    """:func:`reut.ziegler_paradox` of a column (``c2 = ratio c1``; ``ratio`` None: the
    column's own, :func:`reut.paradox.column_ratio`) or of a chain (its own pattern of
    viscosities, :func:`viscosity_pattern`), over viscosities ``c1 = c`` [N m s/rad]."""
    from . import ziegler_paradox
    from .chain import Chain

    if isinstance(structure, Chain):
        _no_ratio_for_a_chain(structure, ratio)
        return ziegler_paradox(structure, load, c=c, damping=viscosity_pattern(structure))
    return ziegler_paradox(structure, load, c=c, ratio=ratio)


def paradox_overlay(structure, load, c, ratio=None):
    """:func:`paradox_curve` for a chart's overlay: the viscosities at which the load has no
    flutter (beyond the searched range, e.g. heavy damping) are left out instead of failing;
    None when there is none at all."""
    from dataclasses import replace

    from .errors import ConvergenceError

    c = np.asarray(c, dtype=float)
    try:
        return paradox_curve(structure, load, c, ratio)
    except ConvergenceError:
        pass
    found = []
    for x in c:
        try:
            found.append(paradox_curve(structure, load, [x], ratio))
        except ConvergenceError:
            continue
    if not found:
        return None
    return replace(found[0], c=np.array([f.c[0] for f in found]),
                   flutter_load=np.array([f.flutter_load[0] for f in found]))


def viscosity_pattern(chain) -> np.ndarray:
    """Relative viscosities ``d_i = c_i / c_1`` of a chain's (or a column's) hinges [-]: its
    own when it is damped (and ``c_1 > 0``), else proportional to the stiffnesses (``d_i = k_i
    / k_1``, the default of :func:`reut.ziegler_paradox`).

    Raises
    ------
    ParameterError
        If hinge 1 is undamped and another is damped (``c_i = c1 d_i`` cannot hold).
    """
    from .system import as_chain

    chain = as_chain(chain, "chain")  # a column's too: (1, c2/c1)
    v = np.asarray(chain.viscosities, dtype=float)
    if v[0] > 0:
        return v / v[0]
    if np.any(v > 0):  # c_i = c1 d_i cannot hold: the pattern is not the chain's
        raise ParameterError(f"the chain's viscosities {[float(x) for x in v]} N m s/rad leave "
                             "hinge 1 undamped and damp others: the chart and the paradox "
                             "curve scale them as c_i = c1 d_i; allowed: a chain whose first "
                             "hinge is damped, or an undamped one (the stiffnesses' pattern)")
    k = np.asarray(chain.stiffnesses, dtype=float)
    return k / k[0]


def _first_hinge(structure) -> tuple[float, float]:
    """``(c1 [N m s/rad], k1 / l1 [N])`` of a column or a chain."""
    from .chain import Chain

    if isinstance(structure, Chain):
        return float(structure.viscosities[0]), float(structure.load_unit)
    return float(structure.c1), float(structure.k1 / structure.l1)


def _undamped(structure):
    from .chain import Chain

    if isinstance(structure, Chain):
        return structure.replace(viscosities=(0.0,) * structure.links)
    return structure.replace(c1=0.0, c2=0.0)


def plot_chart(column=None, load=None, c=None, P=None, data: ChartData | None = None,
               paradox=None):
    """Stability chart in the (c, P) plane: stable, flutter and divergence regions.

    Parameters
    ----------
    column : Column, optional
        The column; needed unless ``data`` is given. Its ``c1`` is marked.
    load, c, P
        See :func:`chart_data` (``load`` default ``"reut"``); with ``data``, none of them
        (nor ``column``): the data holds its own.
    data : ChartData, optional
        Precomputed chart.
    paradox : ParadoxCurve, optional
        A flutter-load curve (:func:`reut.ziegler_paradox`) to overlay.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    from .linear import REGIMES

    if data is None:
        if column is None:
            raise ParameterError("plot_chart needs a column or precomputed data")
        data = chart_data(column, "reut" if load is None else load, c, P)  # its own c2/c1
    else:
        _given(data, ChartData, "data", "a ChartData; allowed: the result of "
               "reut.plot.chart_data")
        _given_with_data("plot_chart", data, column=column, load=load, c=c, P=P)
    if paradox is not None:
        from .paradox import ParadoxCurve

        _given(paradox, ParadoxCurve, "paradox", "a ParadoxCurve; allowed: the result of "
               "reut.ziegler_paradox")
    fig, axes = _new_figure(1, 2, figsize=(6.6, 4.4), sharey=True,
                            gridspec_kw={"width_ratios": [1, 11]})
    strip, ax = axes[0, 0], axes[0, 1]
    with _rc():
        cmap = ListedColormap(REGIME_COLORS)
        norm = BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], cmap.N)
        codes = ", ".join(f"{i} {name}" for i, name in enumerate(REGIMES))
        ax.pcolormesh(data.c * 1e3, data.P, data.regime, cmap=cmap, norm=norm,
                      shading="nearest", rasterized=True, gid=f"regime ({codes})")
        ax.grid(False)
        # c = 0 exactly, as a strip of its own: the jump of the Ziegler paradox (the flutter
        # load at c -> 0+ lies below the undamped one) would be one pixel wide on the c axis
        from .chain import Chain

        zero = chart_data(_undamped(data.column), data.load, c=np.array([0.0]), P=data.P,
                          ratio=None if isinstance(data.column, Chain) else data.ratio)
        strip.pcolormesh([0.0, 1.0], _edges(data.P), zero.regime, cmap=cmap, norm=norm,
                         shading="flat", rasterized=True, gid=f"regime at c = 0 ({codes})")
        strip.set_xticks([0.5], ["c = 0"])
        strip.set_xlim(0.0, 1.0)
        strip.grid(False)
        strip.set_ylabel("load P [N]")
        chain = isinstance(data.column, Chain)
        c_rig = _first_hinge(data.column)[0]
        off = not on_its_chart(data.column)  # no line at c = 0, which would read as its place
        if not off:
            ax.axvline(c_rig * 1e3, color="k", ls="--", lw=1.0)
            ax.annotate(f"{'chain: c1' if chain else 'rig: c'} = {c_rig * 1e3:.3g} x 1e-3 N m "
                        "s/rad", (c_rig * 1e3, data.P[-1]), xytext=(4, -12),
                        textcoords="offset points", fontsize=8)
        from .linear import critical_loads

        undamped = critical_loads(_undamped(data.column), data.load,
                                  (float(data.P[0]), float(data.P[-1])))
        extra = []
        for t in undamped.transitions:
            strip.plot([1.0], [t.P], "o", color="k", ms=5, mfc="white", clip_on=False, zorder=5)
        from matplotlib.lines import Line2D

        for t in undamped.transitions:  # in the legend: a label in the damped panel would
            extra.append(Line2D([], [], marker="o", color="k", ms=5, mfc="white", ls="",  # read
                                label=f"c = 0: {t.to} at {t.P:.2f} N"))  # as a point at c > 0
        if paradox is not None:
            how = "linear analysis" if chain else "Routh-Hurwitz"  # a chain's: its pencil
            extra += ax.plot(np.asarray(paradox.c) * 1e3, paradox.flutter_load,
                             color="#7a1f1f", lw=1.2, label=f"flutter load ({how})")
        # the loads charted, not those of the overlays (a flutter curve above the range
        # stretched the axis over loads no regime was computed at)
        edges = _edges(data.P)
        ax.set_ylim(float(edges[0]), float(edges[-1]))
        if chain:
            d = viscosity_pattern(data.column)
            shown = ", ".join(f"{x:.3g}" for x in d[:4]) + (", ..." if d.size > 4 else "")
            ax.set_xlabel(f"viscosity of hinge 1, c1 [1e-3 N m s/rad]; c_i = c1 d_i, d = "
                          f"({shown})")
        else:
            ax.set_xlabel("hinge viscosity c = c1 = c2 [1e-3 N m s/rad]" if data.ratio == 1.0
                          else f"hinge viscosity c1 [1e-3 N m s/rad], c2 = {data.ratio:g} c1")
        what = f"chain of {data.column.links} links" if chain else "column"
        ax.set_title(f"Regimes of the {_LOAD_TITLES.get(data.load, data.load)} {what} "
                     "in the (c, P) plane" + (f"\n(the column, c1 = 0 and c2 = "
                                              f"{data.column.c2:.3g} N m s/rad, is not on it)"
                                              if off else ""))
        _regime_legend(ax, set(np.unique(data.regime).tolist()), loc="upper right", extra=extra)
    return fig


def on_its_chart(structure) -> bool:
    """Whether a structure is a point of its stability chart (:func:`plot_chart`), drawn over
    ``c1 = c`` with ``c2 = (c2/c1) c``: not a column with ``c1 = 0 < c2``, whose ratio is
    undefined and whose chart is that of ``c1 = c2`` (review of the explorer: its point sat
    in the undamped column's regimes while it flutters from 2.2 N)."""
    from .chain import Chain

    return isinstance(structure, Chain) or structure.c1 > 0 or not structure.c2 > 0


def _edges(x) -> np.ndarray:
    """Cell edges around the points ``x`` (midpoints inside, half a cell outside)."""
    x = np.asarray(x, dtype=float)
    if x.size == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


# -- Ziegler paradox ------------------------------------------------------------------------------
def plot_paradox(curve=None, column=None, c=None, ratio=None, label=None):
    """Flutter load against hinge viscosity, with the undamped value and the c -> 0 limit.

    Parameters
    ----------
    curve : ParadoxCurve or sequence of (ParadoxCurve, str), optional
        Result(s) of :func:`reut.ziegler_paradox`; computed from ``column`` when omitted.
    column : Column or Chain, optional
        Used when ``curve`` is omitted; its ``c1`` is marked.
    c : array_like, optional
        Viscosities [N m s/rad] for the computation (default 0 to ``max(4 c1, 0.05)``).
    ratio : float, optional
        ``c2 / c1`` [-] for the computation; default the column's own
        (:func:`reut.paradox.column_ratio`). The axis is labelled with the curves' ratio.
    label : str, optional
        Legend label of a single curve.

    Returns
    -------
    matplotlib.figure.Figure
    """

    if curve is not None and (c is not None or ratio is not None):  # they would be ignored
        raise ParameterError("plot_paradox: c and ratio are for a curve computed here, not "
                             "for a given curve; allowed: curve, or column with c and ratio")
    from .paradox import ParadoxCurve

    if column is not None:
        _structure(column)
    if curve is None:
        if column is None:
            raise ParameterError("plot_paradox needs a column or a computed curve")
        if c is None:
            c = np.linspace(0.0, max(4.0 * _first_hinge(column)[0], 0.05), 201)[1:]
        else:
            from ._checks import real_array

            c = real_array("c", c, "N m s/rad", "nonnegative", (0.0, 1e15))
        curve = paradox_curve(column, "reut", np.asarray(c, float), ratio)
    curves = curve if isinstance(curve, list | tuple) else [(curve, label or "flutter load")]
    if not curves or any(not isinstance(x, list | tuple) or len(x) != 2
                         or not isinstance(x[0], ParadoxCurve) for x in curves):
        raise ParameterError(f"curve = {_brief(curve)}; allowed: a ParadoxCurve "
                             "(reut.ziegler_paradox), or a sequence of (ParadoxCurve, label)")
    fig, axes = _new_figure(1, 1, figsize=(6.0, 4.2))
    ax = axes[0, 0]
    colors = ("#1f3b73", "#7a1f1f", "#2f6f3f")
    with _rc():
        for k, (cv, lab) in enumerate(curves):
            col = colors[k % len(colors)]
            cc = np.asarray(cv.c) * 1e3
            ax.plot(cc, cv.flutter_load, color=col, lw=1.5, label=f"{lab}: damped")
            ax.axhline(cv.undamped_flutter_load, color=col, ls="--", lw=1.0,
                       label=f"{lab}: undamped, {cv.undamped_flutter_load:.2f} N")
            ax.plot([0.0], [cv.limit_flutter_load], "o", color=col, ms=5, mfc="white",
                    label=f"{lab}: limit c -> 0, {cv.limit_flutter_load:.2f} N")
        from .chain import Chain

        chain = isinstance(column, Chain)
        c1 = _first_hinge(column)[0] if column is not None else 0.0
        if c1 > 0:
            ax.axvline(c1 * 1e3, color="k", ls=":", lw=1.0)
            ax.annotate("the chain's c1" if chain else "rig's c", (c1 * 1e3, ax.get_ylim()[0]),
                        xytext=(3, 4), textcoords="offset points", fontsize=8)
        if chain:
            ax.set_xlabel("viscosity of hinge 1, c1 [1e-3 N m s/rad]; c_i = c1 d_i (the "
                          "chain's pattern)")
            ax.set_title(f"The Ziegler paradox of a chain of {column.links} links")
        else:
            ratios = {float(cv.ratio) for cv, _ in curves}
            r = ratios.pop() if len(ratios) == 1 else None
            ax.set_xlabel("hinge viscosity c = c1 = c2 [1e-3 N m s/rad]" if r == 1.0
                          else "hinge viscosity c1 [1e-3 N m s/rad], c2 = (c2/c1) c1 of each "
                          "curve" if r is None
                          else f"hinge viscosity c1 [1e-3 N m s/rad], c2 = {r:g} c1")
            ax.set_title("The Ziegler paradox of the Reut column")
        ax.set_ylabel("flutter load [N]")
        ax.set_xlim(left=0.0)
        ax.legend(loc="best")
    return fig


# -- Fig. 8 ------------------------------------------------------------------------------
def plot_thresholds(checks=None, column=None):
    """Fig. 8 recomputed: predicted intervals Eq. (34) and measured thresholds.

    Parameters
    ----------
    checks : sequence of IntervalCheck, optional
        From :func:`reut.experiment.check_measurements`; computed from ``column`` if omitted.
    column : Column, optional
        Default the rig (``bigoni2020``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .experiment import IntervalCheck, check_measurements

    if checks is None:
        checks = check_measurements(column)
    if (not isinstance(checks, list | tuple) or not checks
            or not all(isinstance(ch, IntervalCheck) for ch in checks)):
        raise ParameterError(f"checks = {_brief(checks)}; allowed: a non-empty sequence of "
                             "IntervalCheck (reut.experiment.check_measurements)")
    fig, axes = _new_figure(1, 1, figsize=(6.6, 2.8))
    ax = axes[0, 0]
    colors = {"flutter": "#e07b00", "divergence": "#2a6fbb"}
    with _rc():
        for k, ch in enumerate(checks):
            y = len(checks) - k
            col = colors.get(ch.kind, "#555555")
            # gid: the series' name in figure_data (labels would enter the legend)
            ax.plot([ch.lower, ch.upper], [y, y], color=col, lw=6, alpha=0.35,
                    solid_capstyle="butt", gid=f"{ch.kind}: predicted interval")
            ax.plot([ch.viscoelastic], [y], "s", color=col, ms=7,
                    gid=f"{ch.kind}: viscoelastic prediction")
            ax.plot([ch.elastic], [y], "D", color=col, ms=6, mfc="white",
                    gid=f"{ch.kind}: elastic prediction")
            ax.plot([ch.measured], [y], "o", color="#c0143c", ms=9, zorder=5,
                    gid=f"{ch.kind}: measured")
            span = max(max(c.upper, c.measured) for c in checks) - min(
                min(c.lower, c.measured) for c in checks)
            if abs(ch.viscoelastic - ch.elastic) < 0.06 * max(span, 1e-300):
                # one label: two at (nearly) one place are drawn over each other (c = 0)
                ax.annotate(f"{ch.viscoelastic:.2f} N viscoelastic\n{ch.elastic:.2f} N elastic",
                            (0.5 * (ch.viscoelastic + ch.elastic), y), xytext=(0, -26),
                            textcoords="offset points", ha="center", fontsize=7.5)
            else:
                ax.annotate(f"{ch.viscoelastic:.2f} N\nviscoelastic", (ch.viscoelastic, y),
                            xytext=(0, -26), textcoords="offset points", ha="center",
                            fontsize=7.5)
                ax.annotate(f"{ch.elastic:.2f} N\nelastic", (ch.elastic, y), xytext=(0, -26),
                            textcoords="offset points", ha="center", fontsize=7.5)
            ax.annotate(f"measured {ch.measured:.2f} N" + (" (inside)" if ch.inside
                                                            else " (OUTSIDE)"),
                        (ch.measured, y), xytext=(0, 9), textcoords="offset points",
                        ha="center", fontsize=8, color="#c0143c")
        ax.set_yticks([len(checks) - k for k in range(len(checks))],
                      [f"{ch.kind}" for ch in checks])
        ax.set_ylim(0.3, len(checks) + 0.7)
        lo = min(min(ch.lower, ch.measured) for ch in checks)
        hi = max(max(ch.upper, ch.measured) for ch in checks)
        ax.set_xlim(lo - 0.08 * (hi - lo) - 0.5, hi + 0.08 * (hi - lo) + 0.5)
        ax.set_xlabel("threshold load P [N]")
        from .column import Column

        if column is None or column == Column.preset("bigoni2020"):
            ax.set_title("Fig. 8 recomputed: predicted intervals Eq. (34) and the "
                         "rig's measurements")
        else:  # the rig's measurements against another column's predictions: said so
            ax.set_title("Fig. 8 for another column than the rig: its predicted intervals "
                         "Eq. (34) against the rig's measurements", fontsize=9)
        ax.grid(axis="y", visible=False)
    return fig


# -- geometry of the drawings ---------------------------------------------------------------------
def column_points(column, *alpha) -> dict[str, np.ndarray]:
    """Points of the column or chain for drawings [m], from :func:`reut.dynamics.geometry`.

    Parameters
    ----------
    column : Column or Chain
        The structure.
    *alpha : float or ndarray
        Rotations of the N links [rad] (``alpha1, alpha2`` for the column).

    Returns
    -------
    dict of str to ndarray
        ``o``, ``u``, ``v`` (the head), ``blade_a``, ``blade_b`` (the blade's ends) and ``w``
        (the point of the blade on the e1 axis, Eq. (2)), each of shape ``(..., 2)``,
        ``joints`` (shape ``(N + 1, ..., 2)``) and the contact coordinate ``c`` [m].
    """
    from .dynamics import geometry

    g = geometry(column, *alpha)
    out = {name: np.moveaxis(np.asarray(getattr(g, attr)), 0, -1) for name, attr in (
        ("o", "o"), ("u", "u"), ("v", "v"), ("blade_a", "blade_end_a"),
        ("blade_b", "blade_end_b"), ("w", "w"))}
    out["joints"] = np.array([np.moveaxis(np.asarray(j), 0, -1) for j in g.joints])
    out["c"] = np.asarray(g.c)
    out["l3"] = g.l3
    return out


class _ColumnArtist:
    """The drawing of the column on one axes, updatable frame by frame (fast animations)."""

    def __init__(self, ax, column):
        from matplotlib.patches import Rectangle

        self.column = column
        self.cyl = Rectangle((0.0, -15.0), 260.0, 30.0, color="#c9ced6", alpha=0.55, lw=0,
                             zorder=1)
        ax.add_patch(self.cyl)
        (self.track,) = ax.plot([], [], color=_HEAD_TRACK, lw=1.8, zorder=2)
        (self.bars,) = ax.plot([], [], "-", color="#222222", lw=2.4, zorder=3,
                               solid_capstyle="round")
        (self.blade,) = ax.plot([], [], "-", color="#7f7f7f", lw=2.0, zorder=3)
        (self.hinges,) = ax.plot([], [], "o", color="#222222", ms=3.5, zorder=4)
        ax.plot([-6.0, -6.0], [-18.0, 18.0], color="#222222", lw=3.0, zorder=4)  # the clamp o
        (self.contact,) = ax.plot([], [], "o", color="#c0143c", ms=4.5, zorder=5)
        (self.head,) = ax.plot([], [], "o", color=_HEAD_TRACK, mec="k", ms=4, zorder=5)

    def update(self, *alpha, track=None):
        pts = column_points(self.column, *alpha)
        mm = 1e3
        self.cyl.set_x(min(pts["w"][0], pts["v"][0]) * mm - 40)
        if track is not None and len(track[0]) > 1:
            self.track.set_data(np.asarray(track[0]) * mm, np.asarray(track[1]) * mm)
        else:
            self.track.set_data([], [])
        bars = pts["joints"] * mm
        self.bars.set_data(bars[:, 0], bars[:, 1])
        blade = np.array([pts["blade_a"], pts["blade_b"]]) * mm
        self.blade.set_data(blade[:, 0], blade[:, 1])
        self.hinges.set_data(bars[:-1, 0], bars[:-1, 1])
        if abs(pts["c"]) <= 0.5 * pts["l3"]:
            self.contact.set_data([pts["w"][0] * mm], [pts["w"][1] * mm])
        else:
            self.contact.set_data([], [])
        self.head.set_data([pts["v"][0] * mm], [pts["v"][1] * mm])


def _draw_column(ax, column, alpha, track=None):
    art = _ColumnArtist(ax, column)
    art.update(*alpha, track=track)
    return art


def _frame_limits(column):
    from .system import as_chain

    chain = as_chain(column)
    L = chain.total_length * 1e3
    half = 0.5 * chain.blade_length * 1e3
    Y = half + 0.3 * L
    return (-0.1 * L, 1.25 * L), (-Y, Y)


# -- simulation figures ---------------------------------------------------------------------------
def _traj_title(traj, what):
    P0 = getattr(traj, "P0", None)
    if P0 is None and len(getattr(traj, "P", [])):
        P0 = None
    return what if P0 is None else f"{what}, P0 = {P0:g} N"


def plot_history(traj, title=None, t_max=None):
    """Fig. 9 recomputed: transverse displacement of the head against time.

    Parameters
    ----------
    traj : Trajectory
        A simulation (:func:`reut.simulate`); uses ``t`` [s] and ``head_y`` [m].
    title : str, optional
        Axes title.
    t_max : float, optional
        Last time shown [s].

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(_trajectory(traj, needs=("t", "head_y")).t)
    t_max = _time("t_max", t_max)
    y = np.asarray(traj.head_y) * 1e3
    keep = t <= t_max if t_max is not None else slice(None)
    fig, axes = _new_figure(1, 1, figsize=(6.6, 3.0))
    ax = axes[0, 0]
    with _rc():
        ax.plot(t[keep], y[keep], color="#1f3b73", lw=1.0)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("head transverse displacement [mm]")
        # a long title (a run's description and outcome) on lines of the figure's width
        ax.set_title(textwrap.fill(title or "Transverse displacement of the head", 80))
    return fig


def snapshot_times(traj, n=8, start=None, stop=None) -> np.ndarray:
    """Instants evenly spaced over a part of a trajectory, for :func:`plot_snapshots`.

    Parameters
    ----------
    traj : Trajectory
        The simulation (uses ``t`` [s]).
    n : int, optional
        Number of instants.
    start, stop : float, optional
        Interval [s], clipped to the trajectory's (default its whole span).

    Returns
    -------
    ndarray
        ``n`` times [s].

    Raises
    ------
    ParameterError
        If the interval holds no time of the run.
    """
    t = np.asarray(_trajectory(traj, needs=("t",)).t)
    n = _count(n, 0, 10_000, "instants")
    start, stop = _time("start", start, "any"), _time("stop", stop, "any")
    t0, t1 = float(t[0]), float(t[-1])
    lo = t0 if start is None else max(t0, start)
    hi = t1 if stop is None else min(t1, stop)
    if not lo <= hi:
        raise ParameterError(
            f"snapshot interval [start, stop] = [{lo:g}, {hi:g}] s is empty; allowed: "
            f"start <= stop, within the run [{t0:g}, {t1:g}] s"
        )
    return np.linspace(lo, hi, int(n))


def plot_snapshots(column, traj, times=None, n=8, track_from=None, ncols=4, title=None):
    """Sequence of drawings of the deformed column, the head's track in yellow.

    Figs. 6 and 7: bars (black), blade (grey), its contact
    point with the cylinder (red), the cylinder (shaded band along the e1 axis) and the track
    of the head v (yellow) up to each instant.

    Parameters
    ----------
    column : Column
        The column's parameters.
    traj : Trajectory
        A simulation with ``t`` [s], ``alpha1``, ``alpha2`` [rad].
    times : array_like, optional
        Instants drawn [s] (each the first sample at or after it); default
        :func:`snapshot_times` with ``n``.
    n : int, optional
        Number of drawings when ``times`` is omitted (fewer for a run of fewer samples: each
        sample is drawn once).
    track_from : float, optional
        Start of the drawn head track [s] (default the trajectory's start).
    ncols : int, optional
        Drawings per row.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(_trajectory(traj, needs=("t", "alpha"), column=column).t)
    alpha = np.asarray(traj.alpha).T
    track_from = _time("track_from", track_from, "any")
    if isinstance(ncols, bool) or not isinstance(ncols, int | np.integer) or not 1 <= ncols <= 32:
        raise ParameterError(f"ncols = {ncols!r}; allowed: an integer from 1 to 32")
    given = times
    if times is not None:
        from ._checks import real_array

        times = real_array("times", times, "s", "nonnegative")
        # an instant after the run (which may stop early) would draw its last state again
        late = times[(times < t[0]) | (times > t[-1])]
        if late.size:
            raise ParameterError(f"times: {late[0]:g} s is outside the run; allowed: instants "
                                 f"from {t[0]:g} to {t[-1]:g} s ({traj.outcome})")
    if times is None:
        times = snapshot_times(traj, _count(n, 1, 10_000, "drawings"))
    elif len(times) == 0:
        raise ParameterError("times = []: no instant to draw; allowed: one or more instants "
                             "of the run [s]")
    drawn = np.clip(np.searchsorted(t, times), 0, t.size - 1)
    if given is None:  # a run of fewer samples than drawings: each sample drawn once
        drawn = np.unique(drawn)
        times = t[drawn]
    pts = column_points(column, *alpha)
    hx, hy = pts["v"][:, 0], pts["v"][:, 1]
    t0 = t[0] if track_from is None else track_from
    nrows = int(np.ceil(len(times) / ncols))
    fig, axes = _new_figure(nrows, ncols, figsize=(2.1 * ncols, 2.1 * nrows + 0.5))
    xl, yl = _frame_limits(column)
    with _rc():
        for k, ax in enumerate(axes.ravel()):
            if k >= len(times):
                ax.set_visible(False)
                continue
            i = int(drawn[k])
            sel = (t >= t0) & (t <= t[i])
            _draw_column(ax, column, alpha[:, i], track=(hx[sel], hy[sel]))
            ax.set_xlim(*xl)
            ax.set_ylim(*yl)
            ax.set_aspect("equal")
            ax.grid(False)
            ax.set_title(f"t = {_instant(t[i], t[-1] - t[0])} s", fontsize=8.5)
            ax.tick_params(labelsize=6.5)
            if k % ncols == 0:
                ax.set_ylabel("y [mm]", fontsize=7.5)
            if k // ncols == nrows - 1:
                ax.set_xlabel("x [mm]", fontsize=7.5)
        if title:
            fig.suptitle(title)
    return fig


def plot_phase(traj, steady_from=None, title=None):
    """Phase portrait: (alpha1, alpha1') and (alphaN, alphaN'), steady part highlighted.

    Parameters
    ----------
    traj : Trajectory
        A simulation with ``alpha`` [rad] and ``omega`` [rad/s] (the first and the last link
        are drawn: bar 1 and bar 2 for the column).
    steady_from : float, optional
        Time from which the motion is drawn as the limit cycle [s]; default the second half.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(_trajectory(traj, needs=("t", "alpha", "omega", "links")).t)
    steady_from = _time("steady_from", steady_from, "any")
    if steady_from is not None and not steady_from < t[-1]:  # else no steady curve at all
        raise ParameterError(f"steady_from = {steady_from:g} s is not before the end of the "
                             f"run; allowed: a time before t = {t[-1]:g} s ({traj.outcome})")
    ts = 0.5 * (t[0] + t[-1]) if steady_from is None else steady_from
    late = t >= ts
    fig, axes = _new_figure(1, 2, figsize=(7.0, 3.4))
    with _rc():
        last = traj.links - 1
        for j, k in enumerate((0, last)):
            ax = axes[0, j]
            a, w = np.asarray(traj.alpha[:, k]), np.asarray(traj.omega[:, k])
            ax.plot(a, w, color="#9aa7c7", lw=0.6, label="transient")
            ax.plot(a[late], w[late], color="#7a1f1f", lw=1.2,
                    label=f"t >= {_instant(ts, t[-1] - t[0], 1)} s")
            ax.plot([a[0]], [w[0]], "o", color="k", ms=4, label="start")
            ax.set_xlabel(f"rotation alpha{k + 1} [rad]")
            ax.set_ylabel(f"angular velocity alpha{k + 1}' [rad/s]")
            ax.set_title(f"bar {k + 1}")
        axes[0, 0].legend(loc="best")
        fig.suptitle(title or "Phase portrait")
    return fig


def plot_friction(traj, column=None, t_max=None, title=None):
    """Friction force P(t) and the relative velocity with stick/slip against time.

    Parameters
    ----------
    traj : Trajectory
        A frictional simulation with ``t`` [s], ``P`` [N], ``v_rel`` [m/s] and ``slip``.
    column : Column, optional
        For the band ``|v_rel| < eps v_p`` (regularised stick) drawn on the velocity panel
        (not for the exact ``"coulomb"`` law, whose stick is ``v_rel = 0``).
    t_max : float, optional
        Last time shown [s].
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(_trajectory(traj, needs=("t", "P", "v_rel", "slip", "load")).t)
    if traj.load.get("load") != "friction":  # an ideal load has no friction force to draw
        raise ParameterError(f"traj is a run under the {traj.load.get('load')} load; allowed: "
                             "a run under the friction load (reut.FrictionReut)")
    t_max = _time("t_max", t_max)
    keep = t <= t_max if t_max is not None else np.ones(t.shape, bool)
    fig, axes = _new_figure(2, 1, figsize=(6.6, 4.4), sharex="col")
    slip = np.asarray(traj.slip).astype(bool)
    with _rc():
        ax = axes[0, 0]
        _shade_stick(ax, t[keep], ~slip[keep])
        ax.plot(t[keep], np.asarray(traj.P)[keep], color="#1f3b73", lw=1.0)
        ax.set_ylabel("friction force P [N]")
        # a long title (the law, mu_s, the load) on two lines: one ran past the figure's edge
        ax.set_title("\n".join(textwrap.wrap(title or "Friction force and stick/slip "
                                              "(shaded: stick)", 78)))
        ax = axes[1, 0]
        _shade_stick(ax, t[keep], ~slip[keep])
        ax.plot(t[keep], np.asarray(traj.v_rel)[keep] * 1e3, color="#7a1f1f", lw=1.0)
        rig = {k: traj.load.get(k, getattr(column, k, None)) for k in ("eps", "v_p")}
        if (traj.load.get("law") != "coulomb"  # exact Coulomb: stick is v_rel = 0, no band
                and rig["eps"] is not None and rig["v_p"] is not None):
            band = abs(rig["eps"] * rig["v_p"]) * 1e3
            ax.axhspan(-band, band, color="#888888", alpha=0.25, lw=0,
                       label="|v_rel| < eps v_p")
            ax.legend(loc="upper right")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel("relative velocity v_rel [mm/s]")
        ax.set_xlabel("time t [s]")
    return fig


def _shade_stick(ax, t, stick):
    if t.size < 2:
        return
    edges = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
    d = np.diff(np.concatenate([[0], stick.astype(int), [0]]))
    for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
        ax.axvspan(edges[s], edges[e], color="#f3d9a4", alpha=0.7, lw=0, zorder=0)


# -- Fig. 2: work over a closed loop ---------------------------------------------
@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class LoopWork:
    """Work of a load along a closed loop of configurations.

    Attributes
    ----------
    load : str
        ``"reut"`` or ``"dead"`` (or another load name for :func:`column_loop_work`).
    s : ndarray
        Path parameter, 0 to 4 (one unit per movement) [-].
    work : ndarray
        Cumulative work done by the load on the structure [J].
    total : float
        Work over the whole loop [J].
    per_movement : tuple of float
        Work in each of the four movements [J].
    path : dict of str to ndarray
        The configurations along the loop (coordinates by name, SI).
    exact : float or None
        The closed-form total where known [J].
    """

    load: str
    s: np.ndarray
    work: np.ndarray
    total: float
    per_movement: tuple[float, ...]
    path: dict[str, np.ndarray] = field(default_factory=dict)
    exact: float | None = None

    def __post_init__(self) -> None:
        read_only_fields(self)


def _cumulative(power_ds: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Trapezoidal cumulative integral of a power density along ``s``."""
    out = np.zeros_like(s)
    out[1:] = np.cumsum(0.5 * (power_ds[1:] + power_ds[:-1]) * np.diff(s))
    return out


def _per_movement(s, work):
    idx = [int(np.argmin(np.abs(s - k))) for k in range(5)]
    return tuple(float(work[idx[k + 1]] - work[idx[k]]) for k in range(4))


def _loop_numbers(items) -> list[float]:
    """The loops' numbers ``(name, value, unit)``, each a finite float, else a ParameterError."""
    from ._checks import real

    return [real(name, value, unit, "any", (0.0, 1e15)) for name, value, unit in items]


def _count(n, lo: int, hi: int, what: str, name: str = "n") -> int:
    """``n`` as an int from ``lo`` to ``hi`` (a float of integral value too, as ``400.0``);
    ``name`` names it in the message."""
    ok = (not isinstance(n, bool) and isinstance(n, int | np.integer | float | np.floating)
          and math.isfinite(n) and float(n).is_integer() and lo <= n <= hi)
    if not ok:
        why = f" ({what})" if what else ""
        raise ParameterError(f"{name} = {_brief(n)}; allowed: an integer from {lo} to {hi}{why}")
    return int(n)


def _given(value, kind, what: str, allowed: str):
    """``value`` when it is an instance of ``kind``, else a ParameterError naming ``what``."""
    if not isinstance(value, kind):
        raise ParameterError(f"{what} = {_brief(value)} is not {allowed}")
    return value


def _structure(value, what: str = "column"):
    """``value`` when it is a :class:`~reut.Column` or a :class:`~reut.Chain`."""
    from .system import structure_given

    return structure_given(value, what)


def _trajectory(traj, what: str = "traj", needs: tuple[str, ...] = ("t", "alpha"),
                column=None):
    """``traj`` when it has the arrays ``needs`` (a :class:`~reut.Trajectory` has them all;
    anything with those arrays is drawn too) and, where ``column`` is the structure to draw
    it on, was simulated with that structure's geometry (links and blade)."""
    missing = [name for name in needs if not hasattr(traj, name)]
    if missing:
        raise ParameterError(f"{what} = {_brief(traj)} is not a Trajectory (it has no "
                             f"{', '.join(missing)}); allowed: the result of reut.simulate")
    simulated = getattr(traj, "structure", None)
    if column is not None and simulated is not None:
        from .system import as_chain

        given, own = as_chain(column), as_chain(simulated)
        shape = (tuple(given.lengths), given.blade_length)
        if shape != (tuple(own.lengths), own.blade_length):
            raise ParameterError(
                f"column: links of {_lengths(given.lengths)} m and a blade of "
                f"{given.blade_length:g} m, but {what} was simulated with links of "
                f"{_lengths(own.lengths)} m and a blade of {own.blade_length:g} m; allowed: "
                f"the structure it was simulated with ({what}.structure)")
    return traj


def _increasing(name: str, values: np.ndarray, what: str) -> None:
    """Refuse an axis that is not strictly increasing: its drawing (the regions between
    neighbours, the axis limits) would be wrong without a word."""
    if values.size > 1 and not np.all(np.diff(values) > 0):
        k = int(np.argmax(~(np.diff(values) > 0)))
        raise ParameterError(f"{name} = {_brief(values)} is not strictly increasing "
                             f"({values[k]:g} then {values[k + 1]:g}); allowed: {what} in "
                             "increasing order, each once")


def _given_with_data(fn: str, data, **ignored) -> None:
    """Refuse arguments that ``data`` (computed before) would make ignored."""
    given = [name for name, v in ignored.items() if v is not None]
    if given:
        raise ParameterError(
            f"{fn}: {', '.join(given)} {'is' if len(given) == 1 else 'are'} for the data "
            f"computed here, and would be ignored with the data given ({data.__class__.__name__} "
            "holds its own); allowed: data alone, or the arguments without data")


def _lengths(lengths) -> str:
    return "(" + ", ".join(f"{x:g}" for x in lengths) + ")"


def _time(what: str, value, rule: str = "nonnegative"):
    """An optional time [s]: None, or a finite number following ``rule``."""
    from ._checks import real

    return None if value is None else real(what, value, "s", rule, (0.0, 1e15))


def _load_names(loads) -> tuple[str, ...]:
    """The names of one load (by name, class or instance) or of a non-empty sequence of them."""
    from .loads import AnyLoad, load_class

    if isinstance(loads, str | AnyLoad) or (isinstance(loads, type)
                                            and issubclass(loads, AnyLoad)):
        loads = (loads,)  # one load, not its letters
    items = _items(loads)
    if not items:
        raise ParameterError(f"loads = {_brief(loads)}; allowed: a load name, or a non-empty "
                             f"sequence of them ({', '.join(LOAD_NAMES)})")
    return tuple(load_class(load).name for load in items)



def blade_loop_work(P=15.0, d=0.05, dtheta=0.3, load="reut", n=400) -> LoopWork:
    """Work of the force on a free rigid blade over the four movements of Fig. 2.

    The blade (centre ``(x, y)``, orientation ``theta``: the blade runs along
    ``(-sin theta, cos theta)``) meets the e1 axis, the cylinder's axis, at the point at
    distance ``s = -y / cos(theta)`` from its centre. The Reut force ``-P e1`` acts at that
    point of the blade, whichever material point it is; the dead force ``-P e1`` acts on one
    material point, the centre. The loop: (1) translate along e2 (orthogonal to the cylinder)
    from ``y = 0`` to ``y = -d``; (2) rotate anticlockwise about the centre by ``dtheta``;
    (3) translate along e2 back to ``y = 0``; (4) rotate back about the contact point (now the
    centre). The power is ``F . v`` with ``v`` the velocity of the material point under the
    force, integrated numerically along the path.

    Parameters
    ----------
    P : float, optional
        Load [N], compressive for ``P > 0``.
    d : float, optional
        Offset of movement 1 [m].
    dtheta : float, optional
        Rotation of movement 2 [rad], anticlockwise for ``> 0``.
    load : {"reut", "dead"}
        Which force.
    n : int, optional
        Points per movement.

    Returns
    -------
    LoopWork
        Cumulative work [J]; for the Reut force the exact total is ``P d dtheta`` (positive),
        for the dead force 0.
    """
    if load not in ("reut", "dead"):
        raise ParameterError(f"blade loop load {load!r}; allowed: reut, dead")
    P, d, dtheta = _loop_numbers((("P", P, "N"), ("d", d, "m"), ("dtheta", dtheta, "rad")))
    n = _count(n, 2, 100_000, "points per movement of the loop")
    u = np.linspace(0.0, 1.0, n)
    y = np.concatenate([-d * u, -d * np.ones_like(u), -d * (1 - u), np.zeros_like(u)])
    th = np.concatenate([np.zeros_like(u), dtheta * u, dtheta * np.ones_like(u),
                         dtheta * (1 - u)])
    x = np.zeros_like(y)
    s = np.concatenate([u + k for k in range(4)])
    # derivatives along s, movement by movement (exact for these piecewise-linear paths)
    dy = np.concatenate([-d * np.ones_like(u), 0 * u, d * np.ones_like(u), 0 * u])
    dth = np.concatenate([0 * u, dtheta * np.ones_like(u), 0 * u, -dtheta * np.ones_like(u)])
    dx = np.zeros_like(y)
    if load == "reut":
        arm = -y / np.cos(th)  # distance of the contact point from the centre along the blade
        # velocity e1-component of the material point at the contact: x' - arm theta' cos(theta)
        vx = dx - arm * dth * np.cos(th)
    else:
        vx = dx
    power = -P * vx
    work = _cumulative(power, s)
    exact = P * d * dtheta if load == "reut" else 0.0
    return LoopWork(load, s, work, float(work[-1]), _per_movement(s, work),
                    {"x": x, "y": y, "theta": th, "dy": dy}, exact)


def column_loop_work(column, P=15.0, a1=0.2, a2=0.3, load="reut", n=400) -> LoopWork:
    """Work of a load on the column over a rectangular loop in the (alpha1, alpha2) plane.

    The loop (0, 0) -> (0, a2) -> (a1, a2) -> (a1, 0) -> (0, 0) (clockwise for positive
    ``a1``, ``a2``) is traversed quasi-statically; the work is the line integral of the
    generalised forces ``Q1 d alpha1 + Q2 d alpha2`` of :meth:`reut.loads.Load.forces`
    (Table 1, nonlinear columns). By Green's theorem the Reut load does
    ``P l1 a2 sin(a1)`` on this loop; a conservative load does none.

    Parameters
    ----------
    column : Column
        The column's parameters.
    P : float, optional
        Load [N].
    a1, a2 : float, optional
        Sides of the loop [rad].
    load : str, optional
        Load name.
    n : int, optional
        Points per side.

    Returns
    -------
    LoopWork
    """
    from .loads import load_class

    cls = load_class(load)
    P, a1, a2 = _loop_numbers((("P", P, "N"), ("a1", a1, "rad"), ("a2", a2, "rad")))
    n = _count(n, 2, 100_000, "points per movement of the loop")
    u = np.linspace(0.0, 1.0, n)
    A1 = np.concatenate([0 * u, a1 * u, a1 * np.ones_like(u), a1 * (1 - u)])
    A2 = np.concatenate([a2 * u, a2 * np.ones_like(u), a2 * (1 - u), 0 * u])
    dA1 = np.concatenate([0 * u, a1 + 0 * u, 0 * u, -a1 + 0 * u])
    dA2 = np.concatenate([a2 + 0 * u, 0 * u, -a2 + 0 * u, 0 * u])
    s = np.concatenate([u + k for k in range(4)])
    q1, q2 = cls(P).forces(column, A1, A2)
    power = np.asarray(q1) * dA1 + np.asarray(q2) * dA2
    work = _cumulative(power, s)
    exact = P * column.l1 * a2 * np.sin(a1) if cls.name == "reut" else (
        0.0 if cls.conservative else None)
    return LoopWork(cls.name, s, work, float(work[-1]), _per_movement(s, work),
                    {"alpha1": A1, "alpha2": A2}, exact)


def plot_loop_work(blade=None, column_loops=None, P=15.0, d=0.05, dtheta=0.3):
    """Fig. 2 made quantitative: positive work of the Reut force in a loop.

    Parameters
    ----------
    blade : sequence of LoopWork, optional
        :func:`blade_loop_work` results for ``"reut"`` and ``"dead"`` (computed if omitted).
    column_loops : sequence of LoopWork, optional
        :func:`column_loop_work` results to add (dotted).
    P, d, dtheta : float, optional
        Parameters of the blade loop when computed here [N, m, rad].

    Returns
    -------
    matplotlib.figure.Figure
        Left: the four movements of the blade; right: cumulative work [mJ].
    """
    if blade is None:
        blade = [blade_loop_work(P, d, dtheta, "reut"), blade_loop_work(P, d, dtheta, "dead")]
    given = {"blade": blade, "column_loops": column_loops}
    for what, empty in (("blade", False), ("column_loops", True)):
        if given[what] is None and empty:
            continue
        loops = _items(given[what])
        if loops is None or not (loops or empty) or any(not isinstance(lw, LoopWork)
                                                        for lw in loops):
            raise ParameterError(f"{what} = {_brief(given[what])}; allowed: a sequence of "
                                 "LoopWork (reut.plot.blade_loop_work, column_loop_work)")
        given[what] = loops
    blade, column_loops = given["blade"], given["column_loops"]
    fig, axes = _new_figure(1, 2, figsize=(9.0, 3.8), width_ratios=(1.25, 1.0))
    ax0, ax1 = axes[0, 0], axes[0, 1]
    ref = blade[0]
    y, th = ref.path["y"], ref.path["theta"]
    n = y.size // 4
    half = 0.08  # drawn half-length of the blade [m]
    with _rc():
        ax0.axhline(0.0, color="#c9ced6", lw=9, zorder=0)
        # the label sits left of the first blade and its force arrow, clear of every drawing
        ax0.text(-0.125, 0.0, "cylinder\naxis (e1)", ha="left", va="center", fontsize=7.5,
                 color="#555555")
        for k in range(4):
            x0 = 0.09 * k
            for j, frac in enumerate((0.0, 1.0)):
                i = min(k * n + int(frac * (n - 1)), y.size - 1)
                cx, cy, t_ = x0, y[i], th[i]
                e = np.array([-np.sin(t_), np.cos(t_)])
                ax0.plot([cx - half * e[0], cx + half * e[0]], [cy - half * e[1],
                                                                 cy + half * e[1]],
                         color="#555555" if j else "#bbbbbb", lw=2.2)
                if j:
                    arm = -cy / np.cos(t_)
                    w = np.array([cx, cy]) + arm * e
                    ax0.annotate("", xy=(w[0] - 0.025, w[1]), xytext=(w[0], w[1]),
                                 arrowprops={"arrowstyle": "->", "color": "#c0143c"})
                    ax0.plot([w[0]], [w[1]], "o", color="#c0143c", ms=3.5)
            wk = round(ref.per_movement[k] * 1e3, 1) + 0.0  # no "-0.0"
            ax0.text(x0, 0.105, f"movement {k + 1}\nW = {wk:.1f} mJ",
                     ha="center", fontsize=7.0)
        ax0.set_aspect("equal")
        ax0.set_xlim(-0.13, 0.33)
        ax0.set_ylim(-0.14, 0.14)
        ax0.set_xlabel("x [m]")
        ax0.set_ylabel("y [m]")
        ax0.set_title("Blade against the cylinder: the four movements\n"
                      "(grey: start, dark: end; red: force P at the contact)")
        ax0.grid(False)
        styles = {"reut": ("#c0143c", "Reut force"), "dead": ("#1f3b73", "dead force")}
        for lw in blade:
            col, lab = styles.get(lw.load, ("#555555", lw.load))
            ax1.plot(lw.s, lw.work * 1e3, color=col, lw=1.6,
                     label=f"{lab}, blade: {round(lw.total * 1e3, 1) + 0.0:.1f} mJ")
        for lw in column_loops or ():
            col, lab = styles.get(lw.load, ("#555555", lw.load))
            ax1.plot(lw.s, lw.work * 1e3, color=col, lw=1.2, ls=":",
                     label=f"{lab}, column loop: {round(lw.total * 1e3, 1) + 0.0:.1f} mJ")
        for k in range(1, 4):
            ax1.axvline(k, color="k", lw=0.4)
        ax1.axhline(0.0, color="k", lw=0.6)
        ax1.set_xlabel("movement along the closed loop [-]")
        ax1.set_ylabel("work done on the structure [mJ]")
        ax1.set_title(f"Cumulative work, P = {P:g} N")
        # below the axes: inside, it would cover the Reut force's line, which spans the top
        ax1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncols=2, fontsize=7.5,
                   frameon=False)
    return fig


# -- output ---------------------------------------------------------------------------------------
#: Colours of the outcomes of a run (Okabe & Ito's colour-blind-safe palette); white for a
#: point not computed.
OUTCOME_COLORS = {"decay": "#009E73", "limit_cycle": "#0072B2", "transient": "#F0E442",
                  "off_blade": "#D55E00", "diverged": "#CC79A7",
                  "integration_failed": "#000000", "invalid": "#999999", "": "#FFFFFF"}


def _label(ds, name: str) -> str:
    unit = ds[name].attrs.get("units", "-") if name in ds.variables else "-"
    return f"{name} [{unit}]"


def _outcome_legend(ax, present, loc="best"):
    from matplotlib.patches import Patch

    handles = [Patch(color=OUTCOME_COLORS[o], label=o or "not computed")
               for o in OUTCOME_COLORS if o in present]
    ax.legend(handles=handles, loc=loc, fontsize=7, framealpha=0.9)


def _instant(x: float, span: float, decimals: int = 3) -> str:
    """A time [s] written with ``decimals`` decimals, more for a run shorter than a second (a
    run that leaves the blade at once: every panel read "t = 0.000 s")."""
    if span > 0 and math.isfinite(span) and span < 1.0:
        decimals = min(15, decimals + math.ceil(-math.log10(span)))
    return f"{x:.{decimals}f}"


def _check_sweep_dataset(ds, name: str) -> None:
    """Refuse what is not a sweep's Dataset (:func:`reut.sweep`) with a clear message."""
    import xarray as xr

    if not isinstance(ds, xr.Dataset) or "outcome" not in ds:
        raise ParameterError(f"{name} = {_brief(ds)} is not a sweep's dataset (an "
                             "xarray.Dataset with an outcome variable); allowed: the result of "
                             "reut.sweep, or xarray.open_dataset of its store")
    # a damaged or edited store: what the drawing would have failed on inside matplotlib
    from .results import OUTCOMES
    from .sweep import INVALID

    allowed = {*OUTCOMES, INVALID, ""}  # "": a point not computed yet
    bad = sorted(str(x) for x in set(np.asarray(ds["outcome"].values).astype(str).ravel())
                 - allowed)
    if bad:
        raise ParameterError(f"{name}: its outcome holds {bad[0]!r}, not an outcome of reut; "
                             f"allowed: {', '.join(OUTCOMES)}, {INVALID} (a damaged or edited "
                             "store: run reut sweep again)")
    for dim in ds["outcome"].dims:
        if dim == "sample":
            continue
        if dim not in ds.coords:
            raise ParameterError(f"{name}: the dimension {dim!r} has no coordinate; allowed: "
                                 "a dataset of reut sweep, whose dimensions are the swept "
                                 "parameters with their values")
        values = np.asarray(ds[dim].values)
        if values.dtype.kind in "iuf" and not np.all(np.isfinite(values)):
            raise ParameterError(f"{name}: the coordinate {dim!r} holds a value that is not "
                                 "finite; allowed: a dataset of reut sweep (a damaged or "
                                 "edited store)")
    for var in ds.data_vars:
        values = np.asarray(ds[var].values)
        if values.dtype.kind == "f" and np.any(np.isinf(values)):
            raise ParameterError(f"{name}: the variable {var!r} holds an infinity, which reut "
                                 "never writes (NaN marks a value that does not apply); "
                                 "allowed: a dataset of reut sweep (a damaged or edited store)")


def plot_sweep(ds, var: str | None = None, title: str | None = None):
    """Draw a sweep's dataset (:func:`reut.sweep`): the figure follows its dimensions.

    * one parameter: ``var`` against it, the points coloured by outcome;
    * ``direction`` and one parameter (a followed sweep): ``var`` against the parameter swept
      up (solid) and down (dashed), so that hysteresis shows as two branches;
    * two parameters: a map of the outcomes (or of ``var``), with the linear flutter and
      divergence loads drawn over it when the dataset holds them (outputs ``flutter_load``,
      ``divergence_load``) against the other axis, else the edges of the linear ``regime``;
    * ``sample``: the outcome counts and the histogram of ``var`` over the draws;
    * one parameter and ``sample`` (a sample at each of its values): the outcomes' shares of
      the draws at each value, or box plots of ``var``.

    An axis of a single value is not a dimension of the figure (it is drawn over the others).

    Parameters
    ----------
    ds : xarray.Dataset
        The sweep's results.
    var : str, optional
        The variable to draw; default ``amplitude_alpha1`` for lines and histograms, the
        outcomes for maps.
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ParameterError
        If ``var`` is not in the dataset or the dimensions are none of the above.
    """
    from ._checks import worded

    _check_sweep_dataset(ds, "ds")
    # a categorical coordinate (law) read back from NetCDF holds Python strings (dtype
    # object), from Zarr numpy's: the same axis either way
    ds = ds.assign_coords({d: ds[d].astype(str) for d in ds["outcome"].dims
                           if d in ds.coords and ds[d].dtype.kind == "O"})
    dims = list(ds["outcome"].dims)
    named = worded(f"var = {var!r}", f"--var {var!r}")
    if var is not None and var not in ds.data_vars:
        raise ParameterError(f"{named} is not in the sweep; allowed: "
                             f"{', '.join(ds.data_vars)}")
    # an axis of one value is no dimension of the figure (a map one cell high is blank): the
    # sweep is drawn over the others, that value in the title's place of the coordinates
    single = [d for d in dims if ds.sizes[d] == 1 and d != "direction"]
    if single and len(single) < len(dims):
        ds = ds.isel({d: 0 for d in single})
        dims = [d for d in dims if d not in single]
    outcome = ds["outcome"].values.astype(str)
    numeric = [v for v in ds.data_vars if ds[v].dtype.kind in "iuf" and ds[v].dims]
    lines = dims == ["sample"] or len(dims) == 1 or (len(dims) == 2 and dims[0] == "direction")
    if lines:
        if var is None:
            var = "amplitude_alpha1" if "amplitude_alpha1" in numeric else \
                (numeric[0] if numeric else None)
        if var is None or var not in numeric:
            raise ParameterError(
                f"{worded(f'var = {var!r}', f'--var {var!r}')}: a branch or a distribution "
                "draws a numeric variable; allowed: "
                + (", ".join(numeric) or "(none in this sweep: sweep with e.g. "
                   + worded("outputs=['amplitude_alpha1']", "--output amplitude_alpha1") + ")")
                + " (the outcomes are the colours)")
    if dims == ["sample"]:
        return _plot_samples(ds, var, outcome, title)
    if len(dims) == 2 and dims[1] == "sample":  # a sample at each value of a grid axis
        if var not in (None, "outcome") and var not in numeric:
            raise ParameterError(f"{named}: a sample at each grid value draws the outcomes or "
                                 f"a numeric variable; allowed: outcome, {', '.join(numeric)}")
        return _plot_grid_samples(ds, var, dims[0], outcome, title)
    if lines:
        return _plot_lines(ds, var, dims, outcome, title)
    if len(dims) == 2:
        if var not in (None, "outcome") and var not in numeric:
            raise ParameterError(f"{named}: a map draws the outcomes or a numeric "
                                 f"variable; allowed: outcome, {', '.join(numeric)}")
        return _plot_map(ds, var, dims, outcome, title)
    raise ParameterError(f"a sweep over {len(dims)} dimensions ({', '.join(dims)}) has no "
                         "figure; allowed: one or two swept parameters, a followed sweep, or a "
                         "sample (select a slice with xarray first)")


def _plot_lines(ds, var, dims, outcome, title):
    fig, axes = _new_figure(figsize=(6.4, 4.0))
    ax = axes[0, 0]
    x_name = dims[-1]
    x = ds[x_name].values
    labels = None
    if x.dtype.kind in "US":  # a categorical axis (law): its values as the ticks
        labels, x = [str(v) for v in x], np.arange(x.size, dtype=float)
    rows = [("", slice(None))] if len(dims) == 1 else \
        [(str(d), i) for i, d in enumerate(ds["direction"].values)]
    styles = {"": "-", "up": "-", "down": "--"}
    with _rc():
        for label, sel in rows:
            y = ds[var].values if len(dims) == 1 else ds[var].values[sel]
            oc = outcome if len(dims) == 1 else outcome[sel]
            ax.plot(x, y, styles.get(label, "-"), color="0.4", lw=1.0,
                    label=f"swept {label}" if label else None)
            colors = [OUTCOME_COLORS.get(o, "#FFFFFF") for o in oc]
            if label == "down":  # hollow squares: the branch swept up shows through
                ax.scatter(x, y, s=34, zorder=4, marker="s", facecolors="none",
                           edgecolors=colors, linewidths=1.2)
            else:
                ax.scatter(x, y, c=colors, s=14, zorder=3, edgecolors="0.3", linewidths=0.3)
            # the points without a value (no cycle): their outcome along the bottom edge
            none = ~np.isfinite(np.asarray(y, dtype=float))
            if np.any(none):
                ax.scatter(x[none], np.full(int(none.sum()), 0.03 if label != "down" else 0.07),
                           c=[c for c, n in zip(colors, none, strict=True) if n], s=30,
                           marker="|" if label != "down" else "_", linewidths=2.0,
                           transform=ax.get_xaxis_transform(), zorder=3, clip_on=False)
        if x.size > 1:  # the whole axis, the points without a value included
            pad = 0.02 * (x.max() - x.min())
            ax.set_xlim(x.min() - pad, x.max() + pad)
        if labels is not None:
            ax.set_xticks(x, labels)
        ax.set_xlabel(_label(ds, x_name))
        ax.set_ylabel(_label(ds, var))
        _outcome_legend(ax, set(outcome.ravel()), loc="upper left")
        if len(dims) == 2:
            from matplotlib.lines import Line2D

            lines = [Line2D([], [], color="0.4", ls=styles[str(d)], marker="o" if d == "up"
                            else "s", mfc="0.4" if d == "up" else "none",
                            label=f"swept {d}" + (" (no cycle: |)" if d == "up" else
                                                  " (no cycle: _)"))
                     for d in ds["direction"].values]
            ax.add_artist(ax.get_legend())
            ax.legend(handles=lines, loc="lower right", bbox_to_anchor=(1.0, 0.1), fontsize=7)
        ax.set_title(title or f"{var} over the sweep")
    return fig


def _plot_map(ds, var, dims, outcome, title):
    from matplotlib.colors import ListedColormap

    fig, axes = _new_figure(figsize=(6.4, 4.4))
    ax = axes[0, 0]
    y_name, x_name = dims  # rows, columns
    x, y = ds[x_name].values, ds[y_name].values
    ticks = {}  # a categorical axis (law): its values at 0, 1, ...
    if x.dtype.kind in "US":
        ticks["x"], x = [str(v) for v in x], np.arange(x.size, dtype=float)
    if y.dtype.kind in "US":
        ticks["y"], y = [str(v) for v in y], np.arange(y.size, dtype=float)
    with _rc():
        if var is None or var == "outcome":
            names = [o for o in OUTCOME_COLORS if o in set(outcome.ravel())]
            codes = np.vectorize(names.index)(outcome) if outcome.size else outcome
            ax.pcolormesh(x, y, codes, cmap=ListedColormap([OUTCOME_COLORS[o] for o in names]),
                          vmin=-0.5, vmax=len(names) - 0.5, shading="nearest")
            _outcome_legend(ax, set(outcome.ravel()), loc="upper right")
        else:
            mesh = ax.pcolormesh(x, y, ds[var].values, shading="nearest", cmap="viridis")
            fig.colorbar(mesh, ax=ax, label=_label(ds, var))
        drawn = False
        for name, style in (("flutter_load", "-"), ("divergence_load", "--")):
            if name in ds and "P0" in dims:
                other = x_name if y_name == "P0" else y_name
                vals = ds[name].max(dim="P0").values  # the same at every load
                pts = (x, vals) if other == x_name else (vals, y)
                ax.plot(*pts, style, color="k", lw=1.2, label=f"linear {name.split('_')[0]}")
                drawn = True
        if not drawn and "regime" in ds:
            from .linear import REGIMES

            reg = ds["regime"].values.astype(str)
            codes = np.vectorize(lambda r: REGIMES.index(r) if r in REGIMES else -1)(reg)
            if np.unique(codes).size > 1:
                ax.contour(x, y, codes, levels=np.arange(len(REGIMES)) + 0.5, colors="k",
                           linewidths=1.0)
                # a contour set has no legend entry of its own: a line in its style names it
                ax.plot([], [], "-", color="k", lw=1.0,
                        label="linear regime boundary (" + ", ".join(
                            r for r in REGIMES if r in set(reg.ravel())) + ")")
                drawn = True
        if drawn:
            handles, labels = ax.get_legend_handles_labels()
            if handles:
                outcomes = ax.get_legend()  # none on the map of a variable (its colour bar)
                if outcomes is not None:
                    ax.add_artist(outcomes)
                ax.legend(handles, labels, loc="lower left", fontsize=7)
        ax.set_xlabel(_label(ds, x_name))
        ax.set_ylabel(_label(ds, y_name))
        if "x" in ticks:
            ax.set_xticks(x, ticks["x"])
        elif x.size > 2 and np.all(x > 0) and x.max() / x.min() > 50:
            ax.set_xscale("log")
        if "y" in ticks:
            ax.set_yticks(y, ticks["y"])
        elif y.size > 2 and np.all(y > 0) and y.max() / y.min() > 50:
            ax.set_yscale("log")
        ax.set_title(title or ("Outcomes over the sweep" if var in (None, "outcome") else
                               f"{var} over the sweep"))
    return fig


def _plot_grid_samples(ds, var, x_name, outcome, title):
    """A sample drawn at each value of a grid axis: the outcomes' shares of the draws at each
    value (stacked bars), or ``var``'s distribution over the draws there (box plots)."""
    fig, axes = _new_figure(figsize=(6.4, 4.0))
    ax = axes[0, 0]
    x = ds[x_name].values
    labels = [str(v) if x.dtype.kind in "US" else f"{v:.4g}" for v in x]
    pos = np.arange(x.size, dtype=float)
    draws = outcome.shape[1]
    with _rc():
        if var in (None, "outcome"):
            bottom = np.zeros(x.size)
            names = [o for o in OUTCOME_COLORS if o in set(outcome.ravel())]
            for name in names:
                share = np.count_nonzero(outcome == name, axis=1) / draws
                ax.bar(pos, share, bottom=bottom, color=OUTCOME_COLORS[name], width=0.8,
                       edgecolor="0.3", linewidth=0.4)
                bottom += share
            _outcome_legend(ax, set(outcome.ravel()), loc="upper right")
            ax.set_ylabel(f"share of the {draws} draws")
            ax.set_ylim(0.0, 1.0)
        else:
            vals = np.asarray(ds[var].values, dtype=float)
            finite = [row[np.isfinite(row)] for row in vals]
            shown = [k for k, row in enumerate(finite) if row.size]
            if shown:
                ax.boxplot([finite[k] for k in shown], positions=pos[shown], widths=0.6)
            ax.set_ylabel(_label(ds, var))
        ax.set_xticks(pos, labels, fontsize=7 if x.size > 8 else None)
        ax.set_xlim(-0.6, x.size - 0.4)
        ax.set_xlabel(_label(ds, x_name))
        ax.set_title(title or (f"Outcomes of {draws} draws at each {x_name}"
                               if var in (None, "outcome") else
                               f"{var} over {draws} draws at each {x_name}"))
    return fig


def _plot_samples(ds, var, outcome, title):
    fig, axes = _new_figure(1, 2, figsize=(7.6, 3.4))
    ax0, ax1 = axes[0]
    names = [o for o in OUTCOME_COLORS if o in set(outcome)]
    counts = [int(np.count_nonzero(outcome == o)) for o in names]
    with _rc():
        ax0.bar(range(len(names)), counts, color=[OUTCOME_COLORS[o] for o in names],
                edgecolor="0.3", linewidth=0.5)
        ax0.set_xticks(range(len(names)), [n.replace("_", " ") for n in names], fontsize=7)
        ax0.set_ylabel("draws")
        ax0.set_title(f"Outcomes of {outcome.size} draws")
        vals = np.asarray(ds[var].values, dtype=float)
        vals = vals[np.isfinite(vals)]
        if vals.size:
            ax1.hist(vals, bins=max(5, min(40, vals.size // 5)), color="#0072B2",
                     edgecolor="white")
        ax1.set_xlabel(_label(ds, var))
        ax1.set_ylabel("draws")
        ax1.set_title(f"{var}: {vals.size} finite values")
        if title:
            fig.suptitle(title)
    return fig


def plot_cycles(branch, sweep=None, marks=(), title: str | None = None):
    """Amplitude of alpha_1 and period against the load along a branch of periodic orbits.

    Parameters
    ----------
    branch : reut.cycles.CycleBranch
        The branch (:func:`reut.cycles.continue_cycles`).
    sweep : xarray.Dataset, optional
        A sweep over ``P0`` alone (:func:`reut.sweep`), of the branch's structure and load,
        whose limit-cycle amplitudes are drawn over the branch (open circles), swept up and
        down if it was followed (:func:`reut.cycles.check_sweep` refuses another).
    marks : sequence of (float, float, str), optional
        Points ``(P [N], amplitude [rad], label)`` to mark (e.g. the paper's 15 N cycle).
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Stable orbits solid, unstable dashed; the Hopf point and the bifurcations marked.
    """
    from .cycles import CycleBranch

    _given(branch, CycleBranch, "branch", "a CycleBranch; allowed: the result of "
           "reut.cycles.continue_cycles")
    if sweep is not None:
        from .cycles import check_sweep

        _check_sweep_dataset(sweep, "sweep")
        if branch.structure is None or branch.load is None:
            raise ParameterError("sweep given with a branch that names no structure and load "
                                 "(branch.structure, branch.load), so it cannot be told to be "
                                 "of the branch; allowed: a branch of "
                                 "reut.cycles.continue_cycles")
        check_sweep(sweep, branch.structure, branch.load)
    try:
        marks = [(float(Pm), float(Am), str(label)) for Pm, Am, label in marks]
    except (TypeError, ValueError):
        raise ParameterError(f"marks = {_brief(marks)}; allowed: a sequence of (P [N], "
                             "amplitude [rad], label)") from None
    fig, axes = _new_figure(1, 2, figsize=(8.4, 3.6))
    ax, bx = axes[0]
    o = branch.orbits
    P = np.array([x.P for x in o])
    A = np.array([x.amplitudes[0] for x in o])
    T = np.array([x.period for x in o])
    st = np.array([x.stable for x in o])
    with _rc():
        for k in range(len(o) - 1):
            style = "-" if st[k] and st[k + 1] else "--"
            for axis, y in ((ax, A), (bx, T)):
                axis.plot(P[k:k + 2], y[k:k + 2], style, color="#0072B2", lw=1.6)
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color="#0072B2", lw=1.6, label="stable cycles"),
                   Line2D([], [], color="#0072B2", lw=1.6, ls="--", label="unstable cycles")]
        h = branch.hopf
        if h is not None:
            ax.plot([h.P], [0.0], "o", color="k", ms=5)
            handles.append(Line2D([], [], marker="o", color="k", ls="", ms=5,
                                  label=f"Hopf {h.P:.4g} N ({h.criticality})"))
        for b in branch.bifurcations:
            i = b["between"][0]
            ax.plot([P[i]], [A[i]], "D", color="#D55E00", ms=5)
        if branch.bifurcations:
            handles.append(Line2D([], [], marker="D", color="#D55E00", ls="", ms=5,
                                  label="fold / bifurcation"))
        if sweep is not None and "amplitude_alpha1" in sweep:
            dirs = list(sweep["direction"].values) if "direction" in sweep.dims else [None]
            for d in dirs:
                sel = sweep if d is None else sweep.sel(direction=d)
                ax.plot(sel["P0"].values, sel["amplitude_alpha1"].values,
                        "o" if d != "down" else "s", mfc="none", color="0.35", ms=4)
            handles.append(Line2D([], [], marker="o", mfc="none", color="0.35", ls="",
                                  label="simulations (sweep)"))
        for Pm, Am, label in marks:
            ax.plot([Pm], [Am], "*", color="#CC79A7", ms=11, zorder=5)
            handles.append(Line2D([], [], marker="*", color="#CC79A7", ls="", ms=11,
                                  label=label))
        ax.set_xlabel("P [N]")
        ax.set_ylabel("amplitude of alpha1 [rad]")
        bx.set_xlabel("P [N]")
        bx.set_ylabel("period [s]")
        ax.legend(handles=handles, fontsize=7, loc="lower right")
        fig.suptitle(title or "Branch of limit cycles")
    return fig


def plot_contact(runs, column, title=None):
    """Where the load acts on the blade, against time, for several runs: the evidence of
    whether and when the contact leaves the blade (Fig. 7).

    Parameters
    ----------
    runs : sequence of (Trajectory, str)
        Runs of the friction (or an ideal blade) load, each with a label.
    column : Column or Chain
        The structure; its blade's half length ``l3 / 2`` [m] bounds the contact.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: the contact coordinate c, Eq. (2) [mm], with the blade's ends, and the
        load transmitted P [N], against the time [s].
    """
    _structure(column)
    half = 0.5 * float(column.l3 if hasattr(column, "l3") else column.blade_length)
    given, runs = runs, _items(runs)
    if not runs or any(not isinstance(r, list | tuple) or len(r) != 2 for r in runs):
        raise ParameterError(f"runs = {_brief(given)}; allowed: a non-empty sequence of "
                             "(Trajectory, label) pairs")
    for k, (traj, _) in enumerate(runs):
        _trajectory(traj, f"runs[{k}][0]", ("t", "c", "P", "off_blade_time"))
    fig, axes = _new_figure(2, 1, figsize=(6.4, 4.6), sharex=True)
    ax0, ax1 = axes[0, 0], axes[1, 0]
    colors = ("#0072B2", "#D55E00", "#009E73", "#CC79A7")
    with _rc():
        for k, (traj, label) in enumerate(runs):
            col = colors[k % len(colors)]
            t = np.asarray(traj.t)
            ax0.plot(t, np.asarray(traj.c) * 1e3, color=col, lw=1.0, label=label)
            ax1.plot(t, np.asarray(traj.P), color=col, lw=0.8, label=label)
            if traj.off_blade_time is not None:
                ax0.plot([traj.off_blade_time], [np.asarray(traj.c)[-1] * 1e3], "x", color=col,
                         ms=7, mew=1.5)
        for sgn in (-1.0, 1.0):
            ax0.axhline(sgn * half * 1e3, color="k", ls="--", lw=0.9)
        ax0.annotate(f"blade's ends, c = +-l3/2 = +-{half * 1e3:.4g} mm", (0.0, half * 1e3),
                     xytext=(3, 3), textcoords="offset points", fontsize=7.5)
        ax0.set_ylabel("contact c [mm]")
        ax0.legend(loc="lower right", fontsize=7.5)
        ax1.set_ylabel("load P [N]")
        ax1.set_xlabel("time t [s]")
        ax1.axhline(0.0, color="k", lw=0.5)
        fig.suptitle(title or "Where the load acts on the blade (x: the contact leaves it)")
    return fig


def _check_figure(fig) -> None:
    """Refuse what is not a matplotlib Figure (the figures of this module are)."""
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise ParameterError(f"fig = {_brief(fig)} is not a matplotlib Figure; allowed: a "
                             "figure of reut.plot")


def figure_data(fig) -> str:
    """The data a figure draws, as CSV text: its lines, markers, meshes and images.

    One row per point: ``panel`` (the axes' index), ``series`` (the artist's label, or its
    kind and index), ``x``, ``y`` and, for meshes and images, ``value`` at the cell centre.
    Bars (histograms) give their centre and height. Comment lines (``#``) above the header
    name each panel's title and axis labels, which carry the units. Text, other patches and
    spans are not data and are left out.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A drawn figure.

    Returns
    -------
    str
        CSV (``pandas.read_csv(path, comment="#")`` reads it).
    """
    from matplotlib.collections import PathCollection, QuadMesh
    from matplotlib.container import BarContainer
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D

    _check_figure(fig)
    head, rows = [], []

    def num(v) -> str:
        v = float(v)
        return f"{v:.9g}" if math.isfinite(v) else ""

    def one_line(text: str) -> str:
        return " ".join(text.split())

    def axis_label(ax, which: str) -> str:
        """The panel's axis label; where it has none, that of a panel it shares the axis
        with (stacked panels label the shared axis once), else the figure's own (``supxlabel``,
        ``supylabel``), else ``-``."""
        get = "get_xlabel" if which == "x" else "get_ylabel"
        own = one_line(getattr(ax, get)())
        if own:
            return own
        shared = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()
        for other in shared.get_siblings(ax):
            label = one_line(getattr(other, get)())
            if label:
                return label
        sup = fig.get_supxlabel() if which == "x" else fig.get_supylabel()
        return one_line(sup) or "-"

    for k, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        head.append(f"# panel {k}: {one_line(ax.get_title()) or '(untitled)'}; x: "
                    f"{axis_label(ax, 'x')}; y: {axis_label(ax, 'y')}")
        for j, art in enumerate(ax.get_children()):
            if not isinstance(art, Line2D | QuadMesh | PathCollection | AxesImage):
                continue
            label = art.get_label()
            label = label if isinstance(label, str) else ""
            if art.get_gid():
                label = str(art.get_gid())
            name = label if label and not label.startswith("_") else f"{type(art).__name__}{j}"
            name = " ".join(name.replace('"', "'").split())
            if isinstance(art, Line2D):
                x = np.asarray(art.get_xdata(), dtype=float).ravel()
                y = np.asarray(art.get_ydata(), dtype=float).ravel()
                if art.get_transform() != ax.transData:  # axhline/axvline: mixed coordinates
                    name += " (axes-relative)"
                rows.extend(f'{k},"{name}",{num(a)},{num(b)},' for a, b in zip(x, y, strict=True))
            elif isinstance(art, QuadMesh):
                xy = np.asarray(art.get_coordinates(), dtype=float)
                cx = 0.25 * (xy[:-1, :-1] + xy[1:, :-1] + xy[:-1, 1:] + xy[1:, 1:])
                val = np.ma.filled(np.ma.asarray(art.get_array(), dtype=float), np.nan)
                val = val.reshape(cx.shape[:2])
                rows.extend(f'{k},"{name}",{num(a)},{num(b)},{num(v)}' for a, b, v in
                            zip(cx[..., 0].ravel(), cx[..., 1].ravel(), val.ravel(),
                                strict=True))
            elif isinstance(art, PathCollection):
                off = np.asarray(art.get_offsets(), dtype=float).reshape(-1, 2)
                rows.extend(f'{k},"{name}",{num(a)},{num(b)},' for a, b in off)
            elif isinstance(art, AxesImage):
                arr = np.ma.filled(np.ma.asarray(art.get_array(), dtype=float), np.nan)
                if arr.ndim != 2:
                    continue
                x0, x1, y0, y1 = art.get_extent()
                ny, nx = arr.shape
                xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
                ys = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
                if art.origin == "upper":
                    ys = ys[::-1]
                X, Y = np.meshgrid(xs, ys)
                rows.extend(f'{k},"{name}",{num(a)},{num(b)},{num(v)}' for a, b, v in
                            zip(X.ravel(), Y.ravel(), arr.ravel(), strict=True))
        for j, cont in enumerate(ax.containers):  # bars and histograms: centre and height
            if not isinstance(cont, BarContainer):
                continue
            label = cont.get_label()
            name = label if isinstance(label, str) and label and not label.startswith("_") \
                else f"bars{j}"
            name = " ".join(name.replace('"', "'").split())
            for bar in cont.patches:
                x0, y0 = bar.get_xy()
                rows.append(f'{k},"{name}",{num(x0 + 0.5 * bar.get_width())},'
                            f"{num(y0 + bar.get_height())},")
    return "\n".join([*head, "panel,series,x,y,value", *rows]) + "\n"


#: Suffixes of figure formats: a name that ends in one not among :func:`save`'s ``formats``
#: is refused (``x.jpg`` would have become ``x.jpg.png``).
_FIGURE_SUFFIXES = frozenset({"png", "svg", "pdf", "jpg", "jpeg", "tif", "tiff", "gif", "bmp",
                              "eps", "ps", "webp"})


def save(fig, path, formats=("png", "svg"), dpi=150) -> list[Path]:
    """Write ``fig`` atomically, once per format, deterministically (no dates, fixed ids).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or Path
        Output path; its suffix, if one of ``formats`` (any case), is replaced by each other
        format and kept as written for its own.
    formats : sequence of str, optional
        ``"png"``, ``"svg"`` and/or ``"pdf"``.
    dpi : int, optional
        Resolution of raster output [dots per inch].

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ParameterError
        If the folder does not exist or cannot be written, a format is unknown, the name ends
        in another figure format's suffix (``.jpg``, ...), or ``dpi`` is not 10 to 2000.
    """
    from ._checks import real
    from ._io import check_output, write_atomic

    _check_figure(fig)
    if isinstance(formats, str):  # one format, not its letters
        formats = (formats,)
    formats = tuple(formats)
    if not formats or not all(isinstance(f, str) for f in formats):
        raise ParameterError(f"formats = {_brief(formats)}; allowed: one or more of 'png', "
                             "'svg', 'pdf'")
    formats = tuple(f.lower() for f in formats)
    meta = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None},
            "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}
    bad = [f for f in formats if f not in meta]
    if bad:  # before anything is written: a refusal leaves every file as it was
        raise ParameterError(f"figure format {bad[0]!r}; allowed: png, svg, pdf")
    path = Path(check_output(path, "figure output", probe=False))
    suffix = path.suffix.lower().lstrip(".")
    if suffix in _FIGURE_SUFFIXES and suffix not in formats:  # never x.jpg.png
        raise ParameterError(f"figure output {str(path)!r}: .{suffix} is not written here; "
                             f"allowed: {', '.join('.' + f for f in formats)}")
    dpi = real("dpi", dpi, "1/inch", "positive", (10.0, 2000.0))
    stem = path.with_suffix("") if suffix in formats else path
    rendered = []
    for fmt in formats:  # every format rendered before any file is replaced
        buf = io.BytesIO()
        with _rc():
            fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta[fmt])
        same = path.suffix.lower().lstrip(".") == fmt  # keep the name as given (L.PNG)
        rendered.append((path if same else stem.with_name(stem.name + "." + fmt), buf))
    for out, buf in rendered:
        write_atomic(out, buf.getvalue())
    return [out for out, _ in rendered]

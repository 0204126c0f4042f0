"""``reut explore``: the column in the browser, a parameter moved and the analysis redrawn.

A local web application served on 127.0.0.1 by a Bokeh server (Bokeh: a well-kept library of
the scientific Python stack whose server keeps the state and the physics in Python, so that
every number shown comes from the same functions as the command line; a page of JavaScript
would need the physics written again). One page:

* a slider for every parameter of the column, with its unit and range from the parameter
  table (:data:`reut.column.PARAMETERS`), the load chosen from a list, and the load P [N]
  at which the current state is marked; the number of links N: 2 is the column, more a chain
  of N equal links made of the column's first link (:func:`equal_chain`; a chain of unequal
  links is read with ``--chain FILE`` by the other commands, not edited here);
* live views of the linear analysis: the eigenvalue loci (growth rate Re s [1/s], frequency
  Im s [rad/s] against P [N]), the stability chart in the (c, P) plane with the current
  point, and the table of critical loads (:func:`reut.critical_loads`, exactly the values
  ``reut critical`` prints for the same parameters);
* "simulate": the nonlinear friction model (:func:`reut.simulate` with
  :class:`reut.FrictionReut` at P0 = P) run in a worker thread, then its time histories and
  an animation of the column played in the page;
* "save": the current parameters as a TOML file that ``--config`` reads, and the figures
  (loci, chart, and the history of the last simulation) as PNG and SVG, written into the
  save folder.

:func:`linear_views` computes what the linear views draw (compute, then draw: it returns
data); :func:`make_document` builds the page; :func:`serve` runs the server.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import _brief
from .errors import ParameterError
from .friction import RIG_PARAMETERS

__all__ = ["LinearViews", "linear_views", "equal_chain", "make_document", "serve",
           "save_state", "regime_at", "N_LOCI", "CHART_SHAPE", "CHAIN_CHART", "LINKS"]

#: Loads along the loci [-].
N_LOCI = 241
#: Grid of the stability chart: (loads, viscosities) [-].
CHART_SHAPE = (121, 61)
#: The same for a chain of N links, whose regimes are found viscosity by viscosity [-].
CHAIN_CHART = (61, 21)
#: Links offered by the explorer: 2 is the column, more a chain of equal links.
LINKS = (2, 3, 4, 5, 6)
_LOADS = ("dead", "ziegler", "contact", "reut")
_FRAME_S = 0.04  # simulated time between animation frames [s]
_RIG = RIG_PARAMETERS  # the friction rig's parameters: the load's


@dataclass(frozen=True)
class LinearViews:
    """What the linear views of the explorer draw, for one column, load and P.

    Attributes
    ----------
    P : ndarray
        Loads of the loci [N].
    growth, frequency : ndarray, shape (len(P), 2N)
        Re s [1/s] and Im s [rad/s] of the eigenvalues.
    regime : ndarray of int
        Regime codes along ``P`` (:data:`reut.REGIMES`).
    chart_c, chart_P : ndarray
        Viscosities c = c1 [N m s/rad] and loads [N] of the chart.
    chart : ndarray of int, shape (len(chart_P), len(chart_c))
        Regime codes, with c2 = (c2/c1) c (the column's ratio; c2 = c1 when c1 = 0).
    transitions : list of dict
        Every change of regime within the range of ``reut critical``: ``P`` [N], ``from``,
        ``to``, ``mechanism``.
    quasistatic : list of float
        Quasi-static bifurcation loads [N].
    flutter_load, divergence_load : float or None
        The first compressive changes of regime to flutter and to divergence [N].
    divergent_mode_load : float or None
        The first compressive load where a mode diverges [N]: a change to divergence or to
        flutter-divergence (a chain of 6 links under the Reut load: 13.56 N, before the
        divergence load 15.47 N).
    regime_at_P : str
        The regime at the marked load.
    """

    P: np.ndarray
    growth: np.ndarray
    frequency: np.ndarray
    regime: np.ndarray
    chart_c: np.ndarray
    chart_P: np.ndarray
    chart: np.ndarray
    transitions: list[dict[str, Any]]
    quasistatic: list[float]
    flutter_load: float | None
    divergence_load: float | None
    divergent_mode_load: float | None
    regime_at_P: str


def _marked_load(P, name: str = "P") -> float:
    """The marked load ``P`` [N] as a float, by the one rule of the page's views (finite, of
    magnitude up to 1e15 N), else a ParameterError naming it (``name``)."""
    from ._checks import real
    from .column import MAGNITUDE

    return real(name, P, "N", "any", (0.0, MAGNITUDE[1]))


def linear_views(column, load: str, P: float, c_max: float | None = None) -> LinearViews:
    """Compute the explorer's linear views.

    Parameters
    ----------
    column : Column or Chain
        The column, or a chain of N links (its chart on a coarser grid, :data:`CHAIN_CHART`:
        a chain's regimes are found load by load).
    load : str
        ``dead``, ``ziegler``, ``contact`` or ``reut``.
    P : float
        The marked load [N].
    c_max : float, optional
        Upper end of the chart's viscosity axis [N m s/rad] (default ``max(4 c1, 0.05)``).

    Returns
    -------
    LinearViews
    """
    from ._checks import real
    from .chain import Chain
    from .linear import critical_loads
    from .plot import _first_hinge, chart_data, default_load_range, loci_data

    if load not in _LOADS:
        raise ParameterError(f"load = {load!r}; allowed: {', '.join(_LOADS)}")
    P = _marked_load(P)
    if c_max is not None:
        c_max = real("c_max", c_max, "N m s/rad", "positive", (1e-15, 1e15))
    lo, hi = default_load_range(column)
    # the changes of regime are found once, below, over the range of `reut critical`
    loci = loci_data(column, loads=(load,), P=np.linspace(lo, hi, N_LOCI), critical=False)
    lam = loci.eigenvalues[load]
    c1 = _first_hinge(column)[0]
    cmax = float(c_max) if c_max is not None else max(4.0 * c1, 0.05)
    chain = isinstance(column, Chain)
    shape = CHAIN_CHART if chain else CHART_SHAPE
    ch = chart_data(column, load, c=np.linspace(0.0, cmax, shape[1]),
                    P=np.linspace(0.0, hi, shape[0]))  # the column's own c2/c1
    crit = critical_loads(column, load)  # the range of `reut critical`
    return LinearViews(
        P=loci.P, growth=lam.real, frequency=lam.imag, regime=np.asarray(loci.regime[load]),
        chart_c=ch.c, chart_P=ch.P, chart=np.asarray(ch.regime),
        transitions=[t.to_dict() for t in crit.transitions],
        quasistatic=list(crit.quasistatic),
        flutter_load=crit.first("flutter"), divergence_load=crit.first("divergence"),
        divergent_mode_load=min((x for x in (crit.first("divergence"),
                                             crit.first("flutter-divergence"))
                                 if x is not None), default=None),
        regime_at_P=regime_at(column, load, P))


def regime_at(structure, load: str, P: float) -> str:
    """The regime of the linearised column or chain under ``load`` at ``P`` [N].

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : str
        ``dead``, ``ziegler``, ``contact`` or ``reut``.
    P : float
        The load [N].

    Returns
    -------
    str
        One of :data:`reut.REGIMES`.
    """
    from .chain import Chain
    from .linear import REGIMES

    P = _marked_load(P)
    if isinstance(structure, Chain):
        from .linear_chain import chain_regimes

        code = chain_regimes(structure, load, np.array([P]))[0]
    else:
        from . import stability_map

        code = np.asarray(stability_map(structure, load, P=np.array([P])).regime).ravel()[0]
    return REGIMES[int(code)]


def equal_chain(column, links: int):
    """A chain of ``links`` equal links made from the first link of ``column``.

    Each link has the column's ``l1`` [m], ``rho1`` [kg/m], hinge stiffness ``k1``
    [N m/rad] and viscosity ``c1`` [N m s/rad]; the inner joints carry ``m_hinge`` and the tip
    ``m_tip`` [kg]; the blade is the column's (``l3``, ``rho3``). Two links give the column
    with ``l2 = l1``, ``rho2 = rho1``, ``k2 = k1``, ``c2 = c1``.

    Parameters
    ----------
    column : Column
        The column.
    links : int
        N >= 2.

    Returns
    -------
    Chain
    """
    from .chain import Chain
    from .column import Column
    from .plot import _count

    if not isinstance(column, Column):
        raise ParameterError(f"column = {_brief(column)} is not a Column; allowed: a reut.Column")
    n = _count(links, 2, 512, "", "links")
    return Chain(lengths=(column.l1,) * n, densities=(column.rho1,) * n,
                 stiffnesses=(column.k1,) * n, viscosities=(column.c1,) * n,
                 joint_masses=(column.m_hinge,) * (n - 1) + (column.m_tip,),
                 blade_length=column.l3, blade_density=column.rho3)


def save_state(folder: Path, column, load: str, P: float, trajectory=None,
               rig=None) -> list[Path]:
    """Write the current parameters (TOML, read by ``--config``) and the figures.

    Parameters
    ----------
    folder : Path
        An existing folder.
    column : Column or Chain
        The parameters (a chain is written as the ``[chain]`` table ``--chain FILE`` reads).
    load : str
        The load.
    P : float
        The marked load [N].
    trajectory : Trajectory, optional
        The last simulation, drawn as its history.
    rig : Column, optional
        For a chain: the column whose friction rig (v_p, mu_s, mu_d, eps) is written as the
        ``--set`` options of the friction load, in a comment (a ``[chain]`` table has no such
        keys).

    Returns
    -------
    list of Path
        The files written: ``reut-explore-K.toml``, ``-loci``, ``-chart`` (and ``-history``)
        as PNG and SVG, K the first number not used in the folder; for a chain with its
        ``rig``, ``reut-explore-K-column.toml`` too, the column the page makes the chain of.
        A comment in the TOML file says how to reopen the page as it was: ``reut explore
        --config FILE --load LOAD --P P`` (and ``--links N``).
    """
    from ._io import write_atomic
    from .column import PARAMETERS, Column, preset_names
    from .plot import chart_data, plot_chart, plot_history, plot_loci, save

    load, P, _ = page_options(load, P, 2)  # nothing written of a load or P the page refuses
    folder = Path(folder)
    if not folder.is_dir():
        raise ParameterError(f"save folder {str(folder)!r} is not a folder")
    k = 1
    while any(folder.glob(f"reut-explore-{k}.*")) or any(folder.glob(f"reut-explore-{k}-*")):
        k += 1
    stem = folder / f"reut-explore-{k}"
    from .chain import Chain

    def column_lines(col) -> list[str]:
        """The column as a config file's lines: its values, and where it has no friction rig
        (v_p, mu_s, mu_d, eps None, which a file cannot say) a preset that has none either,
        so that --config does not fill them from the default preset (a page of the
        ziegler1952 column reopened with the bigoni2020 rig; review of the explorer)."""
        missing = {name for name, value in col.to_dict().items() if value is None}
        head = []
        if missing:
            own = (col.preset_name or "").split(" (")[0]
            names = [own] if own in preset_names() else []
            names += [name for name in preset_names() if name != own]
            base = next((name for name in names if missing <= {
                k for k, v in Column.preset(name).to_dict().items() if v is None}), None)
            if base is not None:
                head = [f"preset = {base!r}  # its parameters without a value"]
        return head + ["[parameters]"] + [f"{name} = {value!r}  # {PARAMETERS[name].unit}"
                                          for name, value in col.to_dict().items()
                                          if value is not None]

    def reopen(file: Path, links: int) -> str:
        """The command that opens the page as it was saved (the file cannot hold the load,
        P or N)."""
        import shlex

        return (f"# reopen: reut explore --config {shlex.quote(str(file))}"
                + (f" --links {links}" if links != 2 else "")
                + f" --load {load} --P {P!r}")

    if rig is not None and not isinstance(rig, Column):
        raise ParameterError(f"rig = {_brief(rig)} is not a Column; allowed: None, or the "
                             "column whose equal links the chain is (equal_chain)")
    if isinstance(column, Chain) and rig is not None and \
            equal_chain(rig, column.links).to_dict() != column.to_dict():
        # its file reopens the page on equal_chain(rig): another chain than the one saved
        raise ParameterError(f"rig is not the column of this chain's links: "
                             f"equal_chain(rig, {column.links}) differs from the chain; allowed: "
                             "None, or the column whose equal links the chain is")
    written = []
    if isinstance(column, Chain):
        lines = [f"# reut explore: a chain of {column.links} links (SI), read by --chain FILE",
                 f"# load = {load}, P = {P:.6g} N"]
        if rig is not None:  # the column whose equal links these are: the page's own file
            own = Path(f"{stem}-column.toml")
            write_atomic(own, "\n".join(
                ["# reut explore: the column of the chain's equal links (SI), read by "
                 "--config FILE", reopen(own, column.links), *column_lines(rig)]) + "\n")
            written.append(own)
            lines.append(reopen(own, column.links))
        if rig is not None and rig.v_p is not None:
            lines.append("# friction rig: " + " ".join(
                f"--set {k}={getattr(rig, k)!r}" for k in _RIG if getattr(rig, k) is not None))
        lines.append("[chain]")
        for name, value in column.to_dict().items():
            lines.append(f"{name} = {value!r}")
    else:
        lines = ["# reut explore: the column's parameters (SI), read by --config FILE",
                 f"# load = {load}, P = {P:.6g} N",
                 reopen(Path(f"{stem}.toml"), 2), *column_lines(column)]
    toml = Path(f"{stem}.toml")
    write_atomic(toml, "\n".join(lines) + "\n")
    written.insert(0, toml)
    written += save(plot_loci(column, loads=(load,)), f"{stem}-loci")
    written += save(plot_chart(data=chart_data(column, load)), f"{stem}-chart")
    if trajectory is not None:
        written += save(plot_history(trajectory), f"{stem}-history")
    return written


def _regime_runs(P, codes, colors):
    """Left/right edges and colours of the runs of equal regime along ``P``."""
    edges = np.concatenate([[P[0]], 0.5 * (P[1:] + P[:-1]), [P[-1]]])
    left, right, color = [], [], []
    start = 0
    for i in range(1, codes.size + 1):
        if i == codes.size or codes[i] != codes[start]:
            left.append(float(edges[start]))
            right.append(float(edges[i]))
            color.append(colors[int(codes[start])])
            start = i
    return {"left": left, "right": right, "color": color}


_ERROR = '<b style="color:#a01010">'


def _error(text: str) -> str:
    """A message of the page, in red (escaped: a message may quote what the user typed)."""
    import html

    return f"{_ERROR}{html.escape(text)}</b>"


def _fmt_load(x) -> str:
    return "none in range" if x is None else f"{x:.6g} N"


def page_options(load, P, links) -> tuple[str, float | None, int]:
    """The page's starting load, marked load P [N] and number of links, checked (one
    message naming the value and what is allowed); P a float."""
    from ._checks import worded

    if not isinstance(load, str) or load not in _LOADS:
        raise ParameterError(f"{worded('load', '--load')} = {_brief(load)}; allowed: "
                             f"{', '.join(_LOADS)}")
    if P is not None:
        P = _marked_load(P, worded("P", "--P"))
    if isinstance(links, bool) or not isinstance(links, int | np.integer) or links not in LINKS:
        raise ParameterError(f"{worded('links', '--links')} = {_brief(links)}; allowed: "
                             f"{', '.join(str(n) for n in LINKS)}")
    return load, P, int(links)


def make_document(doc, base=None, save_dir: Path | str = ".", load: str = "reut",
                  P: float | None = None, links: int = 2) -> None:
    """Build the explorer's page in a Bokeh document.

    Parameters
    ----------
    doc : bokeh.document.Document
        The session's document.
    base : Column, optional
        The starting parameters (default the rig, preset ``bigoni2020``).
    save_dir : Path or str, optional
        Where "save" writes.
    load : str, optional
        The starting load: ``dead``, ``ziegler``, ``contact`` or ``reut`` (default).
    P : float, optional
        The starting marked load [N] (moved into the page's range of P, -1.5 to 6 k1/l1,
        with a note, where outside it); default 15 N, or 2 k1/l1 for a softer column.
    links : int, optional
        The starting number of links N, 2 to 6 (more: N equal links of the first's).
    """
    import concurrent.futures
    from functools import partial

    from bokeh.document import Document
    from bokeh.layouts import column as vbox
    from bokeh.layouts import row as hbox
    from bokeh.models import (
        BoxAnnotation,
        Button,
        ColumnDataSource,
        Div,
        LinearColorMapper,
        PrintfTickFormatter,
        Select,
        Slider,
        Span,
    )
    from bokeh.plotting import figure

    from .chain import Chain
    from .column import PARAMETERS, Column
    from .linear import REGIMES
    from .plot import REGIME_COLORS, _first_hinge, on_its_chart

    if not isinstance(doc, Document):
        raise ParameterError(f"doc = {_brief(doc)} is not a bokeh Document; allowed: the "
                             "document Bokeh hands to the app (reut explore serves it)")
    base = base if base is not None else Column.preset("bigoni2020")
    if not isinstance(base, Column):
        raise ParameterError(f"base = {_brief(base)} is not a Column; allowed: a reut.Column")
    load, P, links = page_options(load, P, links)
    values = base.to_dict()
    state: dict[str, Any] = {"column": base, "trajectory": None, "frames": None, "frame": 0,
                             "callback": None, "views": None, "table": ""}
    executor = concurrent.futures.ThreadPoolExecutor(max_workers=1)

    sliders = {}
    for name, spec in PARAMETERS.items():
        v = values.get(name)
        if v is None:
            continue
        lo, hi = spec.span
        lo, hi = min(lo, v), max(hi, v)
        sliders[name] = Slider(title=f"{name} [{spec.unit}]", start=lo, end=hi,
                               value=v, step=(hi - lo) / 500,
                               format=PrintfTickFormatter(format="%.4g"),
                               name=f"param_{name}", sizing_mode="stretch_width")
    load_select = Select(title="load", value=load, options=list(_LOADS), name="load")
    links_select = Select(title="links N (2: the column; more: N equal links of l1, rho1, k1, "
                                "c1)", value=str(links), options=[str(n) for n in LINKS],
                          name="links")
    u = base.load_unit
    P0 = round(15.0 if 15.0 < 6 * u else 2 * u, 3) if P is None else P
    P_slider = Slider(title="load P [N] (marked; the simulation's P0)", start=min(0.0, P0),
                      end=max(round(6.0 * u, 3), P0), value=P0,
                      step=round(6.0 * u, 3) / 600, name="P", sizing_mode="stretch_width")
    t_end = Slider(title="simulated time t_end [s]", start=1.0, end=20.0, value=6.0, step=0.5,
                   name="t_end", sizing_mode="stretch_width")
    alpha0 = Slider(title="start: alpha_i = a 2/N at rest, a [rad]", start=-0.5, end=0.5,
                    value=-0.2, step=0.01, name="alpha0", sizing_mode="stretch_width")
    # fixed heights: a new text redraws the Div alone, not the layout of the whole page
    status = Div(disable_math=True, text="", name="status", sizing_mode="stretch_width",
                 height=44)
    summary = Div(disable_math=True, text="", name="summary", sizing_mode="stretch_width",
                  height=190)

    # loci
    loci_src = ColumnDataSource({"P": [], "growth": [], "frequency": []}, name="loci")
    runs_src = ColumnDataSource({"left": [], "right": [], "color": []}, name="runs")
    f_re = figure(height=260, sizing_mode="stretch_width", title="growth rate Re s [1/s]",
                  x_axis_label="load P [N]", tools="pan,wheel_zoom,box_zoom,reset,save",
                  name="loci_growth")
    f_im = figure(height=260, sizing_mode="stretch_width",
                  title="circular frequency Im s [rad/s]", x_axis_label="load P [N]",
                  x_range=f_re.x_range, tools="pan,wheel_zoom,box_zoom,reset,save",
                  name="loci_frequency")
    for f, key in ((f_re, "growth"), (f_im, "frequency")):
        bands = f.quad(left="left", right="right", bottom=-1e6, top=1e6, color="color",
                       alpha=0.6, source=runs_src, level="underlay")
        dots = f.scatter("P", key, source=loci_src, size=2.5, color="#1f3b73")
        f.y_range.renderers = [dots]
        del bands
        f.add_layout(Span(location=0.0, dimension="width", line_color="black",
                          line_width=0.8))
    mark_re = Span(location=P_slider.value, dimension="height", line_color="#c0143c",
                   line_width=1.5)
    mark_im = Span(location=P_slider.value, dimension="height", line_color="#c0143c",
                   line_width=1.5)
    f_re.add_layout(mark_re)
    f_im.add_layout(mark_im)

    # chart
    mapper = LinearColorMapper(palette=list(REGIME_COLORS), low=-0.5, high=3.5)
    chart_src = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []},
                                 name="chart_image")
    point_src = ColumnDataSource({"c": [], "P": []}, name="point")
    f_ch = figure(height=330, sizing_mode="stretch_width",
                  title="stability chart: regimes in the (c, P) plane",
                  x_axis_label="hinge viscosity c = c1 [N m s/rad]",
                  y_axis_label="load P [N]", tools="pan,wheel_zoom,box_zoom,reset,save",
                  name="chart")
    f_ch.image(image="image", x="x", y="y", dw="dw", dh="dh", color_mapper=mapper,
               source=chart_src)
    f_ch.scatter("c", "P", source=point_src, size=11, marker="circle", fill_color="white",
                 line_color="#c0143c", line_width=2.5)
    legend = Div(disable_math=True, text="regimes: " + " ".join(
        f'<span style="background:{col};padding:0 .4em">{REGIMES[i]}</span>'
        for i, col in enumerate(REGIME_COLORS)))

    # the table of critical loads: HTML in the summary's Div (one text change per redraw, each
    # costs the browser a layout), its loads also in the tags of this model
    table = Div(disable_math=True, text="", name="critical_table", visible=False)

    # simulation
    hist_src = ColumnDataSource({"t": [], "alpha1": [], "alpha2": []})
    f_hist = figure(height=240, sizing_mode="stretch_width",
                    title="rotations [rad] against time [s]", x_axis_label="time t [s]",
                    name="history")
    f_hist.line("t", "alpha1", source=hist_src, color="#0072B2", legend_label="alpha1")
    f_hist.line("t", "alpha2", source=hist_src, color="#D55E00", legend_label="alpha2")
    now = Span(location=0.0, dimension="height", line_color="black", line_dash="dashed")
    f_hist.add_layout(now)
    geo_src = ColumnDataSource({"x": [], "y": []}, name="column_geometry")
    blade_src = ColumnDataSource({"x": [], "y": []})
    contact_src = ColumnDataSource({"x": [], "y": []})
    track_src = ColumnDataSource({"x": [], "y": []})
    f_anim = figure(height=300, sizing_mode="stretch_width", match_aspect=True,
                    title="the column in motion [mm]", name="animation",
                    tools="pan,wheel_zoom,reset")
    f_anim.add_layout(BoxAnnotation(bottom=-8, top=8, fill_color="#c9ced6", fill_alpha=0.5))
    f_anim.line("x", "y", source=track_src, color="#f2c500", line_width=2)
    f_anim.line("x", "y", source=geo_src, color="#222222", line_width=4)
    f_anim.scatter("x", "y", source=geo_src, color="#222222", size=6)
    f_anim.line("x", "y", source=blade_src, color="#7f7f7f", line_width=3)
    f_anim.scatter("x", "y", source=contact_src, color="#c0143c", size=8)
    sim_button = Button(label="simulate (friction load, P0 = P)", button_type="primary",
                        name="simulate")
    save_button = Button(label="save parameters and figures", name="save")

    def links() -> int:
        """The chosen number of links, one of :data:`LINKS`, else a ParameterError (a page
        sends what its Select offers; a client may send anything)."""
        text = links_select.value
        if text not in [str(k) for k in LINKS]:
            raise ParameterError(f"links = {_brief(text)}; allowed: one of "
                                 f"{', '.join(str(k) for k in LINKS)} (2: the column)")
        return int(text)

    def within(slider, name: str, unit: str, beyond: str) -> float:
        """A simulation slider's value (t_end, the start a) as a float within its range, else
        a ParameterError naming it and saying ``beyond`` (where to go for more): the page's
        own slider cannot leave that range, a client can."""
        from ._checks import real

        x = real(name, slider.value, unit)
        if not slider.start <= x <= slider.end:
            raise ParameterError(f"{name} = {x:g} {unit} is out of range; allowed: "
                                 f"{slider.start:g} to {slider.end:g} {unit} (the slider's "
                                 f"range; {beyond}: reut simulate)")
        return x

    def show_invalid(message: str) -> None:
        """The message in place of the numbers, and every linear view emptied: nothing stale
        is left on the page."""
        state["views"] = None
        state["table"] = ""
        summary.text = _error(message)
        summary.tags = ["invalid", "invalid"]
        table.tags = []
        loci_src.data = {"P": [], "growth": [], "frequency": []}
        runs_src.data = {"left": [], "right": [], "color": []}
        chart_src.data = {"image": [], "x": [], "y": [], "dw": [], "dh": []}
        point_src.data = {"c": [], "P": []}

    def current_rig():
        """The column with every slider's value (the friction rig's included)."""
        return base.replace(**{name: s.value for name, s in sliders.items()})

    def current_column():
        """The structure of the linear views: the sliders' values but the rig's (v_p, mu_s,
        mu_d, eps: the friction load's, checked when it is simulated or saved)."""
        vals = {name: s.value for name, s in sliders.items() if name not in _RIG}
        n = links()
        col = base.replace(**vals)
        for name in ("l2", "rho2", "k2", "c2"):  # the second link's: the column's only
            if name in sliders:
                sliders[name].disabled = n > 2
        return col if n == 2 else equal_chain(col, n)

    def moved_note() -> str:
        """Where the marked load was moved into a new range (the range follows the first
        hinge, -1.5 to 6 k1/l1): said beside it until it is moved by hand (it had moved
        without a word; review of the explorer)."""
        moved = state.get("moved")
        if moved is None or moved[1] != P_slider.value:
            return ""
        return (f' <span id="P-moved">(moved from {moved[0]:.4g} N into the range of P, '
                f"{P_slider.start:.4g} to {P_slider.end:.4g} N, which follows k1/l1)</span>")

    def show_summary(regime_at_P):
        views = state["views"]
        summary.text = (f"<b>{load_select.value} load</b>: first flutter load "
                        f'<span id="flutter-load">{_fmt_load(views.flutter_load)}</span>, '
                        f"first divergence load "
                        f'<span id="divergence-load">{_fmt_load(views.divergence_load)}</span>'
                        + (f" (a divergent mode beside flutter from "
                           f"{_fmt_load(views.divergent_mode_load)})"
                           if views.divergent_mode_load is not None
                           and views.divergent_mode_load != views.divergence_load else "") +
                        f"; at P = {P_slider.value:.4g} N{moved_note()}: <b>{regime_at_P}</b>"
                        f"<div style='margin-top:.4em'>{state['table']}</div>")
        summary.tags = [views.flutter_load if views.flutter_load is not None else "none",
                        views.divergence_load if views.divergence_load is not None
                        else "none"]

    def place_point(col):
        if on_its_chart(col):
            point_src.data = {"c": [_first_hinge(col)[0]], "P": [P_slider.value]}
            f_ch.title.text = "stability chart: regimes in the (c, P) plane"
        else:
            point_src.data = {"c": [], "P": []}
            f_ch.title.text = (f"stability chart of c1 = c2 = c: the column (c1 = 0, c2 = "
                               f"{col.c2:.4g} N m s/rad) is not on it")

    def mark_stale():
        """A simulation shown for other parameters than the page's is said to be so, and is
        not saved with them (it stayed on screen, and went into the saved files, after the
        parameters changed; review of the explorer)."""
        if state["trajectory"] is None or state.get("sim_key") is None:
            return
        try:
            now = sim_key(*rig_and_structure_quiet())
        except (ParameterError, TypeError):
            now = None
        if now != state["sim_key"] and not state.get("stale"):
            state["stale"] = True
            status.text = ('<span id="sim-stale">the simulation shown below ('
                           f"{state['sim_what']}) is of other parameters than these: simulate "
                           "again (it is not saved with these)</span>")

    def move_P():
        """The marked load alone moved: the marks and the regime there, nothing recomputed."""
        if state.get("busy"):
            return
        if state.get("views") is None:
            redraw_linear()
            return
        col = state["column"]
        try:
            regime = regime_at(col, load_select.value, P_slider.value)
        except ParameterError as exc:  # e.g. a P of NaN sent by a client: no stale numbers
            show_invalid(f"{exc}")
            return
        place_point(col)
        mark_re.location = mark_im.location = P_slider.value
        show_summary(regime)
        mark_stale()

    def redraw_linear():
        try:
            col = current_column()
            views = linear_views(col, load_select.value, P_slider.value,
                                 c_max=max(4.0 * base.c1, 0.05))
        except (ParameterError, ValueError) as exc:  # shown instead of the numbers
            show_invalid(f"{exc}")
            return
        state["column"] = col
        lo, hi = float(views.P[0]), float(views.P[-1])  # the loci's range: -1.5 to 6 k1/l1
        regime = views.regime_at_P
        if (P_slider.start, P_slider.end) != (lo, hi):
            state["busy"] = True  # the clamped P is redrawn below, not by move_P
            try:
                clamped = min(max(P_slider.value, lo), hi)
                if clamped != P_slider.value:
                    regime = regime_at(col, load_select.value, clamped)
                    state["moved"] = (P_slider.value, clamped)
                P_slider.update(start=lo, end=hi, step=(hi - lo) / 600, value=clamped)
            finally:
                state["busy"] = False
        n = views.growth.shape[1]
        loci_src.data = {"P": np.repeat(views.P, n), "growth": views.growth.ravel(),
                         "frequency": views.frequency.ravel()}
        runs_src.data = _regime_runs(views.P, views.regime, REGIME_COLORS)
        c, Pc = views.chart_c, views.chart_P
        dc = c[1] - c[0]
        dP = Pc[1] - Pc[0]
        chart_src.data = {"image": [views.chart.astype(float)], "x": [c[0] - 0.5 * dc],
                          "y": [Pc[0] - 0.5 * dP], "dw": [c[-1] - c[0] + dc],
                          "dh": [Pc[-1] - Pc[0] + dP]}
        place_point(col)
        mark_re.location = mark_im.location = P_slider.value
        tr = views.transitions
        cells = "".join(f"<tr><td style='text-align:right'>{t['P']:.6g}</td><td>{t['from']}"
                        f"</td><td>{t['to']}</td><td>{t['mechanism']}</td></tr>" for t in tr)
        qs = ", ".join(f"{q:.6g}" for q in views.quasistatic) or "none"
        state["table"] = (
            "<b>critical loads</b> (the range of reut critical): <table style='border-collapse:"
            "collapse' border='1' cellpadding='3'><tr><th>P [N]</th><th>from</th><th>to</th>"
            f"<th>mechanism</th></tr>{cells}</table>quasi-static bifurcations det(K + P L) = 0: "
            f"{qs} [N]")
        table.tags = [t["P"] for t in tr]
        state["views"] = views
        show_summary(regime)
        if status.text.startswith(_ERROR):
            status.text = ""
        mark_stale()

    def step_animation():
        fr = state["frames"]
        if fr is None:
            return
        k = state["frame"]
        if k >= fr["n"]:
            doc.remove_periodic_callback(state["callback"])
            state["callback"] = None
            return
        geo_src.data = {"x": fr["jx"][:, k], "y": fr["jy"][:, k]}
        blade_src.data = {"x": fr["bx"][:, k], "y": fr["by"][:, k]}
        contact_src.data = {"x": [fr["cx"][k]], "y": [fr["cy"][k]]}
        lo = max(0, k - 60)
        track_src.data = {"x": fr["hx"][lo:k + 1], "y": fr["hy"][lo:k + 1]}
        now.location = float(fr["t"][k])
        state["frame"] = k + 1

    def show_simulation(traj, col, elapsed, key, what):
        from .plot import column_points

        state["trajectory"] = traj
        state["sim_key"], state["sim_what"], state["stale"] = key, what, False
        t = np.asarray(traj.t)
        hist_src.data = {"t": t, "alpha1": np.asarray(traj.alpha1),
                         "alpha2": np.asarray(traj.alpha2)}
        pick = np.unique(np.searchsorted(t, np.arange(t[0], t[-1] + 1e-12, _FRAME_S)))
        pick = pick[pick < t.size]
        alpha = np.asarray(traj.alpha)[pick].T
        pts = column_points(col, *alpha)
        joints = np.asarray(pts["joints"]) * 1e3  # (N + 1, frames, 2) [mm]
        ends = np.stack([pts["blade_a"], pts["blade_b"]]) * 1e3
        state["frames"] = {"n": pick.size, "t": t[pick],
                           "jx": joints[..., 0], "jy": joints[..., 1],
                           "bx": ends[..., 0], "by": ends[..., 1],
                           "cx": np.asarray(pts["w"])[:, 0] * 1e3,
                           "cy": np.asarray(pts["w"])[:, 1] * 1e3,
                           "hx": np.asarray(pts["v"])[:, 0] * 1e3,
                           "hy": np.asarray(pts["v"])[:, 1] * 1e3}
        state["frame"] = 0
        if state["callback"] is not None:
            doc.remove_periodic_callback(state["callback"])
        state["callback"] = doc.add_periodic_callback(step_animation, int(_FRAME_S * 1000))
        amp = (f", amplitude of alpha1 {traj.amplitude_alpha1:.4g} rad, period "
               f"{traj.period:.4g} s" if traj.amplitude_alpha1 is not None
               and traj.period is not None else "")
        status.text = (f'<span id="sim-done">simulated {t[-1]:.3g} s ({what}) in '
                       f"{elapsed:.2f} s: outcome <b>{traj.outcome}</b>{amp}</span>")
        sim_button.disabled = False
        mark_stale()  # the page moved on while it ran

    def simulation_failed(message):
        status.text = _error(f"simulation: {message}")
        sim_button.disabled = False

    def run_simulation(col, rig, P0, t1, a0, key, what):
        import time

        from .friction import FrictionReut
        from .simulate import simulate

        t0 = time.perf_counter()
        n = len(col.lengths) if isinstance(col, Chain) else 2
        try:
            # a chain takes the rig (v_p, mu, eps) from the load; the column carries its own
            # (not mu_s: the default martins law takes no account of it)
            load = FrictionReut(P0=P0, v_p=rig.v_p, mu_d=rig.mu_d,
                                eps=rig.eps) if isinstance(col, Chain) else FrictionReut(P0=P0)
            traj = simulate(col, load, alpha0=(2.0 * a0 / n,) * n, t_end=t1,
                            t_eval=np.arange(0.0, t1 + 1e-9, 0.01))
        except Exception as exc:  # shown in the page, the server goes on
            doc.add_next_tick_callback(partial(simulation_failed, str(exc)))
            return
        doc.add_next_tick_callback(partial(show_simulation, traj, col,
                                           time.perf_counter() - t0, key, what))

    def rig_and_structure_quiet():
        """The rig, the structure, N and P of the page, or a ParameterError."""
        rig = current_rig()
        n = links()
        P = _marked_load(P_slider.value)
        return rig, (rig if n == 2 else state["column"]), n, P

    def sim_key(rig, col, n, P):
        """What a simulation's result depends on (the page's t_end and start too)."""
        return (repr(rig), repr(col), n, P, t_end.value, alpha0.value)

    def rig_and_structure(what):
        """The column with the rig's values and the structure to use, or None (the reason
        shown in the status line)."""
        try:
            rig = current_rig()
            n = links()
            P = _marked_load(P_slider.value)
            if n > 2 and state.get("views") is None:  # the chain of the sliders is invalid
                raise ParameterError(f"{what} of a chain of {n} links: its parameters are "
                                     "invalid (the message above the plots)")
        except ParameterError as exc:
            status.text = _error(f"{what}: {exc}")
            return None
        return rig, (rig if n == 2 else state["column"]), n, P

    def on_simulate():
        got = rig_and_structure("simulation")
        if got is None:
            return
        rig, col, n, P = got
        if rig.v_p is None or rig.mu_d is None:
            status.text = _error("simulation: the friction load needs the rig's v_p and mu_d, "
                                 "which this column lacks; allowed: a column with them (reut "
                                 "explore --preset bigoni2020, or --set v_p=... --set mu_d=...)")
            return
        try:
            t1 = within(t_end, "t_end", "s", "a longer run")
            a = within(alpha0, "a", "rad", "any start")
        except ParameterError as exc:
            status.text = _error(f"simulation: {exc}")
            return
        sim_button.disabled = True
        what = (f"friction load P0 = {P:.4g} N, N = {n}, from alpha_i = {2 * a / n:.3g} rad "
                "at rest")
        status.text = (f"simulating {t1:g} s under the {what} (the first run compiles the "
                       "integrator) ...")
        executor.submit(run_simulation, col, rig, P, t1, a, sim_key(rig, col, n, P), what)

    def saved(files):
        status.text = ('<span id="saved">saved: ' + ", ".join(str(f) for f in files)
                       + "</span>")
        save_button.disabled = False

    def save_failed(message):
        status.text = _error(f"save: {message}")
        save_button.disabled = False

    def run_save(col, rig, load, P, traj):
        try:  # matplotlib in the worker thread: the server's loop stays free
            files = save_state(Path(save_dir), col, load, P, traj, rig=rig)
        except (ParameterError, OSError) as exc:
            doc.add_next_tick_callback(partial(save_failed, str(exc)))
            return
        doc.add_next_tick_callback(partial(saved, files))

    def on_save():
        got = rig_and_structure("save")
        if got is None:
            return
        rig, col, _, P = got
        save_button.disabled = True
        status.text = "saving ..."
        traj = None if state.get("stale") else state["trajectory"]
        executor.submit(run_save, col, rig, load_select.value, P, traj)

    def combined(update):
        def callback(attr, old, new):
            doc.hold("combine")  # one message to the browser for the whole redraw
            try:
                update()
            finally:
                doc.unhold()
        return callback

    for s in sliders.values():
        s.on_change("value", combined(redraw_linear))
    load_select.on_change("value", combined(redraw_linear))
    links_select.on_change("value", combined(redraw_linear))
    P_slider.on_change("value", combined(move_P))
    for s in (t_end, alpha0):  # a run of another length or start is of other parameters
        s.on_change("value", lambda attr, old, new: mark_stale())
    sim_button.on_click(on_simulate)
    save_button.on_click(on_save)
    redraw_linear()

    intro = Div(disable_math=True, text="<h3 style='margin:0'>reut explore</h3><p>The Reut "
                "column of Bigoni &amp; Misseroni (2020): move a parameter, the views follow.</p>")
    meanings = Div(disable_math=True, text="<small>" + "<br>".join(
        f"<b>{name}</b> [{PARAMETERS[name].unit}]: {PARAMETERS[name].doc}" for name in sliders)
        + "</small>")
    controls = vbox(intro, load_select, links_select, P_slider, *sliders.values(), t_end, alpha0,
                    sim_button, save_button, meanings, width=340)
    views = vbox(summary, hbox(f_re, f_im, sizing_mode="stretch_width"),
                 hbox(vbox(f_ch, legend, table, sizing_mode="stretch_width"),
                      f_anim, sizing_mode="stretch_width"),
                 status, f_hist, sizing_mode="stretch_width")
    doc.add_root(hbox(controls, views, sizing_mode="stretch_width"))
    doc.title = "reut explore"
    doc.on_session_destroyed(lambda ctx: executor.shutdown(wait=False, cancel_futures=True))


def serve(port: int = 5006, open_browser: bool = True, base=None, save_dir: Path | str = ".",
          ready=None, load: str = "reut", P: float | None = None, links: int = 2) -> None:
    """Serve the explorer on ``http://127.0.0.1:PORT/`` until interrupted.

    Parameters
    ----------
    port : int, optional
        TCP port (0: a free one).
    open_browser : bool, optional
        Open the page in the default browser.
    base : Column, optional
        The starting parameters.
    save_dir : Path or str, optional
        Where "save" writes (must exist).
    ready : callable, optional
        Called with the page's address once the server listens.
    load, P, links : optional
        The page's starting load, marked load [N] and number of links
        (:func:`make_document`).

    Raises
    ------
    ParameterError
        If the port is out of range or in use, or the save folder does not exist.
    """
    import socket

    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    if isinstance(port, bool) or not isinstance(port, int | np.integer) or not 0 <= port <= 65535:
        raise ParameterError(f"port = {port!r}; allowed: an integer from 0 to 65535 (0: a free "
                             "port)")
    if not Path(save_dir).is_dir():
        raise ParameterError(f"save folder {str(save_dir)!r} is not a folder")
    load, P, links = page_options(load, P, links)
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.bind(("127.0.0.1", int(port)))
        port = sock.getsockname()[1]
    except OSError as exc:
        raise ParameterError(f"port {port}: cannot listen on 127.0.0.1 ({exc.strerror}); "
                             "allowed: a free port, or 0 for any free one") from None
    finally:
        sock.close()

    def build(doc):
        make_document(doc, base=base, save_dir=save_dir, load=load, P=P, links=links)

    server = Server({"/": Application(FunctionHandler(build))}, address="127.0.0.1",
                    port=port, allow_websocket_origin=[f"127.0.0.1:{port}", f"localhost:{port}"],
                    num_procs=1)
    server.start()
    url = f"http://127.0.0.1:{port}/"
    if ready is not None:
        ready(url)
    if open_browser:
        server.io_loop.add_callback(server.show, "/")
    try:
        server.io_loop.start()
    finally:
        server.stop()

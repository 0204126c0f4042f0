"""Figures and animations: computed data, labelled axes with units, files, and the CLI."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from reut import Column, ParameterError, plot, ziegler_paradox
from reut.cli import main


@pytest.fixture(scope="module")
def rig():
    return Column.preset("bigoni2020")


@pytest.fixture(scope="module")
def flutter_run(rig):
    from reut.friction import FrictionReut
    from reut.simulate import simulate

    return simulate(rig, FrictionReut(P0=15.0), alpha0=(-0.2, -0.2), t_end=3.0,
                    t_eval=np.arange(0.0, 3.0005, 0.005))


def _labels_have_units(fig, need_y=True):
    for ax in fig.axes:
        if not ax.get_visible() or not ax.get_xlabel():
            continue
        assert "[" in ax.get_xlabel() and "]" in ax.get_xlabel(), ax.get_xlabel()
        if need_y and ax.get_ylabel():
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), ax.get_ylabel()
    assert any(ax.get_xlabel() for ax in fig.axes)


def test_import_reut_and_the_parser_do_not_load_matplotlib():
    code = ("import sys, reut; from reut.cli import build_parser; build_parser(); "
            "print(any(m.split('.')[0] in ('matplotlib', 'PIL') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_loci_data_and_figure(rig):
    data = plot.loci_data(rig, P=np.linspace(0.0, 25.0, 101))
    assert set(data.eigenvalues) == {"dead", "ziegler", "contact", "reut"}
    assert data.eigenvalues["reut"].shape == (101, 4)
    # Eq. (34): the Reut column's damped changes of regime at 5.55 N and 20.44 N
    assert data.critical["reut"] == pytest.approx([5.55, 20.44], abs=0.005)
    # Sect. 2: Reut and Ziegler share the characteristic polynomial, hence the loci
    np.testing.assert_allclose(np.sort_complex(data.eigenvalues["reut"]),
                               np.sort_complex(data.eigenvalues["ziegler"]), atol=1e-6)
    fig = plot.plot_loci(data=data)
    assert len(fig.axes) == 8
    _labels_have_units(fig)


def test_chart_regions_and_rig_marker(rig):
    data = plot.chart_data(rig, c=np.linspace(0, 0.048, 9), P=np.linspace(0, 26, 53))
    assert data.regime.shape == (53, 9)
    j = int(np.argmin(np.abs(data.c - rig.c1)))
    col = data.regime[:, j]
    # at the rig's c: stable below 5.55 N, flutter up to 20.44 N, divergence above Eq. (34)
    assert col[data.P < 5.5].max() == 0
    assert set(col[(data.P > 5.6) & (data.P < 20.4)]) == {1}
    assert set(col[data.P > 20.5]) == {2}
    fig = plot.plot_chart(data=data)
    _labels_have_units(fig)
    strip, chart = fig.axes[0], fig.axes[1]
    xs = [ln.get_xdata()[0] for ln in chart.lines if len(ln.get_xdata()) == 2]
    assert rig.c1 * 1e3 in xs  # the rig's c marked
    # c = 0 exactly in a strip of its own: the undamped column, stable up to 8.34 N (Eq. (34)),
    # where the damped chart at c -> 0+ turns to flutter at 5.26 N (the Ziegler paradox)
    mesh = strip.collections[0]
    codes = np.asarray(mesh.get_array()).ravel()
    assert codes.size == data.P.size
    assert set(codes[data.P < 8.3]) == {0} and set(codes[(data.P > 8.4) & (data.P < 14.2)]) == {1}
    assert [t.get_text() for t in strip.get_xticklabels()] == ["c = 0"]
    # the undamped thresholds (Eq. (34)) are said in the one legend, beside the Routh-Hurwitz
    # curve: labels in the damped panel read as points at c > 0, and a second legend call
    # had replaced the curve's legend (journal reader's review)
    with_curve = plot.plot_chart(data=data, paradox=ziegler_paradox(rig, c=[0.004, 0.012]))
    chart = with_curve.axes[1]
    assert not [t for t in chart.texts if t.get_text().startswith("c = 0")]
    labels = [t.get_text() for t in chart.get_legend().get_texts()]
    assert labels[-3:] == ["c = 0: flutter at 8.34 N", "c = 0: divergence at 14.26 N",
                           "flutter load (Routh-Hurwitz)"]
    csv = plot.figure_data(fig)  # the data drawn, both panels
    assert csv.startswith("# panel 0:") and "# panel 1: Regimes of the Reut column" in csv


def test_figure_data_holds_what_is_drawn():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    ax.plot([0.0, 1.0, 2.0], [3.0, 4.0, 5.5], label="a line")
    ax.pcolormesh([0.0, 1.0, 2.0], [0.0, 1.0], np.array([[7.0, 8.0]]), shading="flat")
    ax.bar([10.0], [2.5], width=1.0, label="bars")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y\n[N]")
    text = plot.figure_data(fig)
    lines = text.splitlines()
    assert lines[0] == "# panel 0: (untitled); x: x [m]; y: y [N]"
    assert lines[1] == "panel,series,x,y,value"
    assert '0,"a line",0,3,' in lines and '0,"a line",2,5.5,' in lines
    assert '0,"QuadMesh1",0.5,0.5,7' in lines[1:] or any(
        ln.endswith(",0.5,0.5,7") for ln in lines)
    assert any(ln.endswith(",1.5,0.5,8") for ln in lines)
    assert '0,"bars",10,2.5,' in lines


def test_figure_data_names_a_shared_axis_on_every_panel():
    """Stacked panels label their shared axis once: the CSV's comment lines said ``x: -`` for
    the others (the report's loci and friction figures; review as a new user). Each panel now
    names the axis its sibling labels, or the figure's own label. (The snapshots' drawings
    share no axis and have none labelled: they keep ``-``.)"""
    from matplotlib.figure import Figure

    fig = Figure()
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot([0.0, 1.0], [1.0, 2.0])
    bottom.plot([0.0, 1.0], [3.0, 4.0])
    bottom.set_xlabel("P [N]")
    top.set_ylabel("Re s [1/s]")
    fig.supylabel("s")
    lines = plot.figure_data(fig).splitlines()
    assert lines[0] == "# panel 0: (untitled); x: P [N]; y: Re s [1/s]"
    assert lines[1] == "# panel 1: (untitled); x: P [N]; y: s"


def test_contact_figure_marks_the_blade_ends(rig):
    from types import SimpleNamespace

    t = np.linspace(0.0, 1.0, 11)
    runs = [(SimpleNamespace(t=t, c=0.01 * t, P=15.0 + 0 * t, off_blade_time=None), "stays"),
            (SimpleNamespace(t=t[:6], c=0.25 * t[:6], P=60.0 + 0 * t[:6],
                             off_blade_time=0.5), "leaves")]
    fig = plot.plot_contact(runs, rig)
    _labels_have_units(fig)
    ys = sorted(ln.get_ydata()[0] for ln in fig.axes[0].lines if len(ln.get_xdata()) == 2)
    assert ys == pytest.approx([-125.0, 125.0])  # +-l3/2 [mm]
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["stays", "leaves"]


def test_paradox_figure_shows_the_jump(rig):
    from reut import ziegler_paradox

    cv = ziegler_paradox(rig.replace(rho3=0.0), c=np.linspace(0.001, 0.05, 20))
    k_l = rig.k1 / rig.l1
    assert cv.limit_flutter_load / k_l == pytest.approx(74 / 45, rel=1e-6)  # Eq. (29)
    assert cv.undamped_flutter_load / k_l == pytest.approx(2.542, abs=5e-4)  # Eq. (23)
    fig = plot.plot_paradox(cv, column=rig)
    _labels_have_units(fig)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("undamped" in t for t in labels) and any("c -> 0" in t for t in labels)


def test_thresholds_figure(rig):
    fig = plot.plot_thresholds(column=rig)
    assert "[N]" in fig.axes[0].get_xlabel()
    texts = " ".join(t.get_text() for t in fig.axes[0].texts)
    assert "6.27" in texts and "18.72" in texts and "OUTSIDE" not in texts


def test_blade_loop_work_positive_for_reut_zero_for_dead():
    # Fig. 2: all the work is done in movement 2, P d dtheta
    reut_ = plot.blade_loop_work(P=10.0, d=0.04, dtheta=0.5, load="reut")
    dead = plot.blade_loop_work(P=10.0, d=0.04, dtheta=0.5, load="dead")
    assert reut_.total == pytest.approx(10.0 * 0.04 * 0.5, rel=1e-9)
    assert reut_.per_movement[1] == pytest.approx(reut_.total)
    assert abs(reut_.per_movement[0]) + abs(reut_.per_movement[2]) + abs(
        reut_.per_movement[3]) < 1e-12
    assert abs(dead.total) < 1e-12
    with pytest.raises(ParameterError):
        plot.blade_loop_work(load="ziegler")


@pytest.mark.parametrize(("a1", "a2"), [(0.2, 0.3), (0.5, -0.2), (-0.3, 0.4)])
def test_column_loop_work_greens_theorem(rig, a1, a2):
    # Eq. (8): curl of (P l1 sin a1, -P l1 sin a1) is -P l1 cos a1, so the loop gives
    # P l1 a2 sin(a1); the conservative loads (dead, contact) give zero
    w = plot.column_loop_work(rig, 12.0, a1, a2, "reut", n=2001)
    assert w.total == pytest.approx(12.0 * rig.l1 * a2 * np.sin(a1), rel=1e-6)
    for name in ("dead", "contact"):
        assert abs(plot.column_loop_work(rig, 12.0, a1, a2, name, n=2001).total) < 1e-6
    assert plot.column_loop_work(rig, 12.0, a1, a2, "ziegler").exact is None


def test_loop_figure():
    fig = plot.plot_loop_work()
    _labels_have_units(fig)


def test_loop_figure_layout_hides_nothing():
    # the legend once covered the Reut force's line, and the blade the cylinder's label
    fig = plot.plot_loop_work()
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    ax0, ax1 = fig.axes
    legend = ax1.get_legend().get_window_extent(r)
    assert not legend.overlaps(ax1.get_window_extent(r))  # outside the work axes
    (label,) = [t for t in ax0.texts if "cylinder" in t.get_text()]
    box = label.get_window_extent(r)
    for line in ax0.lines:
        xy = ax0.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
        inside = ((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1) & (xy[:, 1] >= box.y0)
                  & (xy[:, 1] <= box.y1))
        assert not inside.any()
        if len(xy) == 2:  # a blade: no point of the segment in the label's box
            u = np.linspace(0, 1, 200)[:, None]
            seg = xy[0] + u * (xy[1] - xy[0])
            assert not ((seg[:, 0] >= box.x0) & (seg[:, 0] <= box.x1) & (seg[:, 1] >= box.y0)
                        & (seg[:, 1] <= box.y1)).any()
    assert box.x0 >= ax0.get_window_extent(r).x0  # inside the drawing


def test_viscosity_unit_is_n_m_s_per_rad(rig, capsys):
    data = plot.chart_data(rig, c=np.linspace(0, 0.048, 5), P=np.linspace(0, 26, 5))
    labels = [plot.plot_chart(data=data).axes[1].get_xlabel(),
              plot.plot_paradox(column=rig, c=np.linspace(0.001, 0.05, 5)).axes[0].get_xlabel()]
    assert all("N m s/rad]" in t for t in labels), labels
    for kind in ("chart", "paradox"):
        with pytest.raises(SystemExit):
            main(["plot", kind, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "N m s/rad" in text and "N m s]" not in text
    assert main(["plot", "chart", "--c-max", "-1"]) == 2
    assert "[N m s/rad] is out of range; allowed: a number > 0" in capsys.readouterr().err


def test_simulation_figures(rig, flutter_run):
    for fig in (plot.plot_history(flutter_run), plot.plot_phase(flutter_run),
                plot.plot_friction(flutter_run, rig)):
        _labels_have_units(fig)
    fig = plot.plot_snapshots(rig, flutter_run, n=6, ncols=3)
    assert sum(ax.get_visible() for ax in fig.axes) == 6
    ax = fig.axes[-1]
    track = [ln for ln in ax.lines if ln.get_color() == "#f2c500"]
    assert track and len(track[0].get_xdata()) > 10  # the head's track, yellow


def test_snapshots_of_a_run_of_few_samples_draw_each_sample_once(rig):
    """A run of two samples drew its second sample in every panel after the first (left from
    a hostile review): each sample is drawn once, at its own time."""
    from reut import Reut, simulate

    tr = simulate(rig, Reut(P=1.0), alpha0=(0.01, 0.0), t_end=0.5, t_eval=[0.0, 0.5])
    assert tr.t.size == 2
    fig = plot.plot_snapshots(rig, tr, n=8)
    shown = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert len(shown) == 2 and len(set(shown)) == 2, shown
    fig = plot.plot_snapshots(rig, tr, times=[0.0, 0.5, 0.5])  # asked for: as asked
    assert sum(ax.get_visible() for ax in fig.axes) == 3


def test_column_points_geometry(rig):
    pts = plot.column_points(rig, 0.0, 0.0)
    np.testing.assert_allclose(pts["v"], [rig.l1 + rig.l2, 0.0])
    np.testing.assert_allclose(pts["blade_a"][1] - pts["blade_b"][1], -rig.l3, atol=1e-15)
    pts = plot.column_points(rig, 0.1, -0.05)
    assert abs(pts["w"][1]) < 1e-15  # the contact point lies on the e1 axis, Eq. (2)


def test_save_is_atomic_deterministic_and_checked(tmp_path, rig):
    fig = plot.plot_thresholds(column=rig)
    a = plot.save(fig, tmp_path / "t1.png")
    b = plot.save(fig, tmp_path / "t2")
    assert [p.suffix for p in a] == [".png", ".svg"]
    assert (tmp_path / "t1.svg").read_bytes() == (tmp_path / "t2.svg").read_bytes()
    assert (tmp_path / "t1.png").read_bytes() == (tmp_path / "t2.png").read_bytes()
    assert ET.parse(b[1]).getroot().tag.endswith("svg")
    assert not list(tmp_path.glob(".*tmp"))
    with pytest.raises(ParameterError, match="does not exist"):
        plot.save(fig, tmp_path / "missing" / "x.png")
    with pytest.raises(ParameterError, match="format"):
        plot.save(fig, tmp_path / "x", formats=("bmp",))


# -- command line ---------------------------------------------------------------------------
@pytest.mark.parametrize("args", [
    ["loci", "--load", "reut", "--n", "51", "--set", "c1=0.02"],
    ["chart", "--grid", "21", "11", "--c-max", "0.03"],
    ["paradox", "--load", "ziegler", "--preset", "ziegler1952", "--c-max", "0.01"],
    ["thresholds"],
    ["loop", "--P", "20"],
    ["history", "--load", "friction", "--P0", "15", "--alpha0", "-0.2", "-0.2", "--t-end", "1"],
    ["snapshots", "--load", "reut", "--P0", "10", "--alpha0", "0.01", "0", "--t-end", "0.5",
     "--frames", "4"],
    ["phase", "--load", "dead", "--P0", "1", "--alpha0", "0.1", "0", "--t-end", "1"],
    ["friction", "--load", "friction", "--R", "21", "--alpha0", "0.1", "0.1", "--t-end", "1"],
], ids=lambda a: a[0])
def test_cli_plot_writes_the_figure(tmp_path, capsys, args):
    for suffix in ("svg",):
        out = tmp_path / f"{args[0]}.{suffix}"
        assert main(["plot", *args, "--out", str(out)]) == 0
        assert ET.parse(out).getroot().tag.endswith("svg")
    out = tmp_path / f"{args[0]}.png"
    assert main(["plot", *args, "--out", str(out)]) == 0
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size[0] > 300
    assert f"wrote {out}" in capsys.readouterr().out


@pytest.mark.parametrize(("args", "message"), [
    (["plot", "nosuch"], "invalid choice"),
    (["plot", "loci", "--out", "x.jpg"], "suffix"),
    (["plot", "loci", "--out", "/nonexistent/dir/x.png"], "does not exist"),
    (["plot", "loci", "--set", "k1=-1"], "k1"),
    (["plot", "loci", "--range", "5", "1"], "PMIN < PMAX"),
    (["plot", "chart", "--c-max", "-1"], "c-max"),
    (["plot", "friction", "--load", "reut", "--P0", "5", "--alpha0", "0", "0", "--t-end", "1"],
     "friction"),
    (["plot", "history", "--load", "friction", "--P0", "15", "--alpha0", "0", "0"], "t-end"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0", "0", "--t-end", "1",
      "--out", "x.png"], ".gif"),
    (["plot", "loci", "--out", ""], "empty"),
    (["plot", "loci", "--out", "."], "is a folder"),
    (["plot", "chart", "--grid", "100000", "100000"], "--grid = 100000; allowed: 2 to 4096"),
    (["plot", "loci", "--n", "1000000000"], "allowed: 2 to"),
    (["plot", "chart", "--c-max", "abc"], "--c-max 'abc' is not a number; allowed: a number > 0"),
    (["plot", "paradox", "--ratio", "-1"],
     "--ratio = -1 [-] is out of range; allowed: a number >= 0"),
    (["plot", "snapshots", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end",
      "1", "--from", "5"], "--from = 5 s; allowed: 0 <= --from < --t-end = 1 s"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end", "1",
      "--t-start", "2", "--out", "x.gif"], "--t-start = 2 s; allowed: 0 <= --t-start < --t-end"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end", "1",
      "--t-start", "0.5", "--t-stop", "0.2", "--out", "x.gif"],
     "--t-stop = 0.2 s; allowed: > --t-start = 0.5 s"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end", "1",
      "--t-stop", "10", "--out", "x.gif"], "--t-stop = 10 s; allowed: > 0 s and <= --t-end"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end", "1",
      "--fps", "0", "--out", "x.gif"],
     "--fps = 0 [1/s] is out of range; allowed: a number from 1/600 to 50"),
    (["animate", "--load", "reut", "--P0", "5", "--alpha0", "0.01", "0", "--t-end", "1",
      "--max-frames", "1000000", "--out", "x.gif"], "allowed: 2 to"),
])
def test_cli_bad_input_exit_2_one_line(tmp_path, capsys, args, message, monkeypatch):
    import importlib

    def no_simulation(*a, **k):
        raise AssertionError("bad input must be rejected before the simulation runs")

    # the module (reut.simulate, the attribute of reut, is the function)
    monkeypatch.setattr(importlib.import_module("reut.simulate"), "simulate", no_simulation)
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not list(tmp_path.iterdir())


def test_cli_times_after_a_run_that_ends_early(tmp_path, capsys):
    # 30 N from 0.1 rad leaves the blade well before t_end = 1 s: --from / --t-start beyond the
    # end of the run are bad input too, named with the run's actual end
    common = ["--load", "reut", "--P0", "30", "--alpha0", "0.1", "0", "--t-end", "1"]
    assert main(["plot", "snapshots", *common, "--from", "0.9",
                 "--out", str(tmp_path / "s.png")]) == 2
    err = capsys.readouterr().err
    assert "--from = 0.9 s is not before the end of the run" in err and "allowed" in err
    assert main(["animate", *common, "--t-start", "0.9", "--out", str(tmp_path / "a.gif")]) == 2
    assert "--t-start = 0.9 s" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_frame_times_messages_name_the_bad_value_only(flutter_run):
    from reut.animate import frame_times

    with pytest.raises(ParameterError) as exc:
        frame_times(flutter_run, fps=0.0)
    assert "fps = 0" in str(exc.value) and "speed" not in str(exc.value)
    with pytest.raises(ParameterError) as exc:
        frame_times(flutter_run, speed=-1.0)
    assert "speed = -1" in str(exc.value) and "fps" not in str(exc.value)
    with pytest.raises(ParameterError) as exc:
        frame_times(flutter_run, t_start=np.float64(2.5), t_stop=np.float64(1.0))
    msg = str(exc.value)
    assert "np.float64" not in msg and "[2.5, 1] s is empty; allowed:" in msg
    with pytest.raises(ParameterError, match="allowed"):
        plot.snapshot_times(flutter_run, 4, start=5.0)


def test_cli_animate_writes_a_gif_with_time_stamp(tmp_path, capsys):
    out = tmp_path / "run.gif"
    code = main(["animate", "--load", "reut", "--P0", "10", "--alpha0", "0.01", "0",
                 "--t-end", "1", "--fps", "8", "--mp4", "--out", str(out)])
    assert code == 0
    cap = capsys.readouterr()
    with Image.open(out) as im:
        assert im.n_frames == 9
    from reut.animate import mp4_available

    ok, why = mp4_available()
    if ok:
        assert out.with_suffix(".mp4").stat().st_size > 1000
    else:
        assert "mp4 skipped" in cap.err and why in cap.err


@pytest.mark.parametrize("module", ["reut.plot", "reut.animate", "reut.report",
                                    "reut.experiment", "reut.cli_report"])
def test_public_api_has_numpydoc_docstrings(module):
    import dataclasses
    import importlib
    import inspect

    from numpydoc.validate import validate

    mod = importlib.import_module(module)
    names = getattr(mod, "__all__", None) or [n for n in dir(mod) if not n.startswith("_")]
    bad = []
    for name in names:
        obj = getattr(mod, name)
        if getattr(obj, "__module__", None) != module:
            continue
        if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
            text = " ".join(inspect.getdoc(k) or "" for k in obj.__mro__)
            bad += [(name, f.name) for f in dataclasses.fields(obj)
                    if f.repr and f.name not in text]
        elif inspect.isfunction(obj):
            errors = validate(f"{module}.{obj.__qualname__}")["errors"]
            bad += [(name, c) for c, _ in errors if c in {"GL08", "PR01", "PR02", "SS01", "RT01"}]
    assert bad == []


def test_plot_loci_takes_several_loads_after_one_option_as_critical_does(tmp_path, capsys):
    one, two = tmp_path / "one.png", tmp_path / "two.png"
    assert main(["plot", "loci", "--load", "reut", "dead", "--n", "20", "--out", str(one)]) == 0
    assert main(["plot", "loci", "--load", "reut", "--load", "dead", "--n", "20", "--out",
                 str(two)]) == 0
    capsys.readouterr()
    with Image.open(one) as a, Image.open(two) as b:  # two panels wide, both ways
        assert a.size == b.size and a.size[0] > a.size[1]


def test_what_a_review_found_accepted_is_refused_and_nothing_is_overwritten(rig, flutter_run,
                                                                             tmp_path):
    """Instants outside the run drew its last state again, titled by it; a steady part after
    the run was drawn empty; an ideal load's run got a "friction force" panel; a bad format
    replaced the first file before the refusal; an animation took any truthy ``mp4`` and a
    title of any type or length."""
    import matplotlib.pyplot as plt

    from reut import Reut, simulate
    from reut.animate import animate

    with pytest.raises(ParameterError, match="times: 100 s is outside the run; allowed: "
                                             "instants from 0 to 3 s"):
        plot.plot_snapshots(rig, flutter_run, times=[1.0, 100.0])
    with pytest.raises(ParameterError, match="steady_from = 50 s is not before the end"):
        plot.plot_phase(flutter_run, steady_from=50.0)
    ideal = simulate(rig, Reut(3.0), alpha0=(0.05, 0.0), t_end=0.5)
    with pytest.raises(ParameterError, match="under the reut load; allowed: a run under the "
                                             "friction load"):
        plot.plot_friction(ideal)
    with pytest.raises(ParameterError, match="critical = 'no' is not a bool"):
        plot.loci_data(rig, critical="no")
    fig = plot.plot_phase(flutter_run)
    keep = tmp_path / "keep.png"
    keep.write_bytes(b"the user's file")
    with pytest.raises(ParameterError, match="figure format 'bogus'"):
        plot.save(fig, keep, formats=("png", "bogus"))
    assert keep.read_bytes() == b"the user's file"
    plt.close(fig)
    gif = tmp_path / "a.gif"
    for kw, match in ((dict(mp4="no"), "mp4 = 'no' is not a bool"),
                      (dict(title=5), "title = 5; allowed: None or a text"),
                      (dict(title="x" * 1001), "allowed: None or a text of at most 1000")):
        with pytest.raises(ParameterError, match=match):
            animate(rig, flutter_run, gif, **kw)
    assert not gif.exists()


def test_the_command_line_chart_grid_is_the_api_s():
    """A review found ``reut plot chart --grid`` allowing 2 to 4000 where chart_data allows
    4096."""
    from reut.cli_report import MAX_GRID

    assert MAX_GRID == plot.MAX_CHART


def test_a_load_range_and_a_count_are_refused_as_given(rig, flutter_run, tmp_path, capsys):
    """A review's finds: ``--range 0 1e300`` was refused as a load of the grid made from it
    (1.25e297 N); ``plot_snapshots(n=0)`` said 'allowed: n >= 1' where n=10**6 said '0 to
    10000'."""
    assert main(["plot", "loci", "--range", "0", "1e300", "--out", str(tmp_path / "l.png")]) == 2
    err = capsys.readouterr().err
    assert "--range 0.0 1e+300: 1e+300 is out of range; allowed: PMIN < PMAX" in err
    for n in (0, 10**6):
        with pytest.raises(ParameterError, match=f"n = {n}; allowed: an integer from 1 to "
                                                 "10000"):
            plot.plot_snapshots(rig, flutter_run, n=n)


def test_thresholds_figure_says_another_column_and_keeps_labels_apart():
    """Hostile review: for ziegler1952 the figure marked the rig's measurements OUTSIDE the
    intervals of a column that is not the rig, without a word; with c = 0 the viscoelastic
    and elastic predictions (equal) had their labels drawn over each other."""
    rig = Column.preset("bigoni2020")
    assert "rig's measurements" in plot.plot_thresholds().axes[0].get_title()
    other = plot.plot_thresholds(column=Column.preset("ziegler1952")).axes[0].get_title()
    assert other.startswith("Fig. 8 for another column than the rig")
    texts = [t.get_text() for t in
             plot.plot_thresholds(column=rig.replace(c1=0.0, c2=0.0)).axes[0].texts]
    assert "8.34 N viscoelastic\n8.34 N elastic" in texts
    assert not any(t.endswith("\nelastic") and not t.startswith("8.34 N visc") and
                   t.startswith("8.34") for t in texts)

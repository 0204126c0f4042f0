"""`reut explore`: the linear views against `reut critical`, saving, bad input, and the page in a
real headless Chromium: a slider dragged with the mouse, a simulation run and played."""

from __future__ import annotations

import html
import json
import math
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import reut
import reut.explore
from reut.errors import ParameterError

SCREENSHOTS = Path(__file__).resolve().parents[1] / "out" / "screenshots"


def test_linear_views_are_the_values_of_critical_loads():
    col = reut.Column.preset("bigoni2020")
    v = reut.explore.linear_views(col, "reut", 15.0)
    crit = reut.critical_loads(col, "reut")
    assert v.flutter_load == crit.first("flutter") and v.divergence_load == crit.first("divergence")
    # Eq. (34): 5.55 N and 20.44 N at the rig
    assert v.flutter_load == pytest.approx(5.55, abs=0.005)
    assert v.divergence_load == pytest.approx(20.44, abs=0.005)
    assert v.regime_at_P == "flutter"
    assert [t["P"] for t in v.transitions] == [t.P for t in crit.transitions]
    assert v.growth.shape == (reut.explore.N_LOCI, 4) and v.chart.shape == reut.explore.CHART_SHAPE
    # the chart's column at c = 0 is the undamped column: stable up to 8.34 N (Eq. (34))
    stable = v.chart_P[v.chart[:, 0] == 0]
    assert stable.max() == pytest.approx(8.34, abs=v.chart_P[1] - v.chart_P[0])


def test_linear_views_refuse_an_unknown_load():
    with pytest.raises(ParameterError, match="load = 'follower'; allowed: dead, ziegler"):
        reut.explore.linear_views(reut.Column.preset("bigoni2020"), "follower", 1.0)


def test_a_slider_move_redraws_from_the_moved_value():
    from bokeh.document import Document

    doc = Document()
    reut.explore.make_document(doc)
    summary = doc.get_model_by_name("summary")
    doc.get_model_by_name("param_k1").value = 0.8
    crit = reut.critical_loads(reut.Column.preset("bigoni2020").replace(k1=0.8), "reut")
    assert summary.tags == [crit.first("flutter"), crit.first("divergence")]
    assert f"{crit.first('flutter'):.6g} N" in summary.text
    doc.get_model_by_name("load").value = "dead"  # no flutter under a dead load
    assert summary.tags[0] == "none" and "none in range" in summary.text


def test_bad_slider_values_are_shown_not_stale_numbers():
    from bokeh.document import Document

    doc = Document()
    reut.explore.make_document(doc)
    summary, status = doc.get_model_by_name("summary"), doc.get_model_by_name("status")
    rig = reut.critical_loads(reut.Column.preset("bigoni2020"), "reut")
    # mu_d above mu_s: the friction load refuses it, the linear views do not depend on it
    doc.get_model_by_name("param_mu_d").value = 0.9
    assert summary.tags == [rig.first("flutter"), rig.first("divergence")]
    from bokeh.events import ButtonClick

    button = doc.get_model_by_name("simulate")
    button._trigger_event(ButtonClick(button))  # as a click in the page
    assert "simulation:" in status.text and "mu_s" in status.text
    doc.get_model_by_name("param_mu_d").value = 0.71
    # a massless column: the message replaces the numbers, a move of P shows no stale ones
    for name in ("rho1", "rho2", "rho3"):
        doc.get_model_by_name(f"param_{name}").value = 0.0
    assert summary.tags == ["invalid", "invalid"] and "mass" in summary.text
    doc.get_model_by_name("P").value = 3.0
    assert summary.tags == ["invalid", "invalid"]
    for name, value in (("rho1", 0.322), ("rho2", 0.322), ("rho3", 0.439)):
        doc.get_model_by_name(f"param_{name}").value = value
    assert summary.tags[0] == pytest.approx(rig.first("flutter"), rel=1e-12)


def test_what_a_client_may_send_is_refused_by_name_and_nothing_is_left_stale(tmp_path):
    """Values the page's own widgets cannot produce, sent by another client of the server (a
    review sent them over Bokeh's websocket): a P of NaN, inf or 1e20, links that are not 2 to
    6, a t_end or a start out of their sliders' ranges. Each is named with what is allowed; the
    linear views are emptied, "simulate" and "save" refuse (and stay usable), and a valid value
    brings the numbers back."""
    from bokeh.document import Document
    from bokeh.events import ButtonClick

    doc = Document()
    reut.explore.make_document(doc, save_dir=tmp_path)
    summary, status = doc.get_model_by_name("summary"), doc.get_model_by_name("status")
    loci, chart = doc.get_model_by_name("loci"), doc.get_model_by_name("chart_image")
    sim, save = doc.get_model_by_name("simulate"), doc.get_model_by_name("save")
    rig = reut.critical_loads(reut.Column.preset("bigoni2020"), "reut")
    P = doc.get_model_by_name("P")

    def click(button):
        button._trigger_event(ButtonClick(button))  # as a click in the page

    for bad in (math.nan, math.inf, 1e20):
        P.value = bad
        assert summary.tags == ["invalid", "invalid"]
        assert "P = " in summary.text and "allowed: a finite number" in summary.text
        assert len(loci.data["P"]) == 0 and len(chart.data["image"]) == 0
        for button in (sim, save):
            click(button)
            assert "P = " in status.text and "allowed" in status.text
            assert not button.disabled  # refused at once: the button stays usable
    assert not list(tmp_path.iterdir())  # nothing saved
    P.value = 15.0
    assert summary.tags == [rig.first("flutter"), rig.first("divergence")]
    assert len(loci.data["P"]) > 0 and "at P = 15 N: <b>flutter</b>" in summary.text

    links = doc.get_model_by_name("links")
    for bad in ("abc", "2.5", "7", "1"):
        links.value = bad
        assert summary.tags == ["invalid", "invalid"]
        assert f"links = '{bad}'; allowed: one of 2, 3, 4, 5, 6" in html.unescape(summary.text)
        click(sim)
        assert f"links = '{bad}'" in html.unescape(status.text) and not sim.disabled
    links.value = "2"
    assert summary.tags == [rig.first("flutter"), rig.first("divergence")]

    t_end, a = doc.get_model_by_name("t_end"), doc.get_model_by_name("alpha0")
    for slider, name, bad, unit in ((t_end, "t_end", math.nan, "s"),
                                    (t_end, "t_end", 1e15, "s"), (a, "a", 3.0, "rad")):
        good = slider.value
        slider.value = bad
        click(sim)
        assert f"simulation: {name} = " in status.text and "allowed" in status.text
        assert unit in status.text and not sim.disabled
        slider.value = good


def test_a_column_without_a_rig_is_told_how_to_simulate():
    from bokeh.document import Document
    from bokeh.events import ButtonClick

    doc = Document()
    reut.explore.make_document(doc, base=reut.Column.preset("ziegler1952"))
    sim = doc.get_model_by_name("simulate")
    sim._trigger_event(ButtonClick(sim))
    text = html.unescape(doc.get_model_by_name("status").text)
    assert "needs the rig's v_p and mu_d" in text and "--preset bigoni2020" in text


def test_the_load_slider_follows_the_column():
    from bokeh.document import Document

    doc = Document()
    reut.explore.make_document(doc)
    P = doc.get_model_by_name("P")
    doc.get_model_by_name("param_k1").value = 2.0
    col = reut.Column.preset("bigoni2020").replace(k1=2.0)
    assert (P.start, P.end) == pytest.approx((-1.5 * col.load_unit, 6.0 * col.load_unit))
    assert doc.get_model_by_name("summary").tags[0] == reut.critical_loads(
        col, "reut").first("flutter")
    # a softer column: P (15 N) is clamped to the new end, and the regime shown is the one there
    doc.get_model_by_name("param_k1").value = 0.1
    soft = reut.Column.preset("bigoni2020").replace(k1=0.1)
    assert P.value == pytest.approx(6.0 * soft.load_unit)
    regime = reut.eig(soft, reut.Reut(P.value)).regime
    text = doc.get_model_by_name("summary").text
    moved = f'at P = {P.value:.4g} N <span id="P-moved">(moved from 15 N into the range'
    assert moved in text
    assert f": <b>{regime}</b>" in text
    P.value = 0.5 * P.value  # moved by hand: no note
    assert "P-moved" not in doc.get_model_by_name("summary").text


def test_a_chain_of_equal_links_is_the_chain_analysis():
    from bokeh.document import Document

    rig = reut.Column.preset("bigoni2020")
    chain = reut.explore.equal_chain(rig, 4)
    assert chain.links == 4 and chain.lengths == (rig.l1,) * 4
    assert chain.joint_masses == (rig.m_hinge,) * 3 + (rig.m_tip,)
    v = reut.explore.linear_views(chain, "reut", 5.0)
    crit = reut.critical_loads(chain, "reut")
    assert (v.flutter_load, v.divergence_load) == (crit.first("flutter"),
                                                   crit.first("divergence"))
    assert v.growth.shape[1] == 8 and v.chart.shape == reut.explore.CHAIN_CHART
    # two equal links are the column with l2 = l1, rho2 = rho1, k2 = k1, c2 = c1 (the rig)
    two = reut.critical_loads(reut.explore.equal_chain(rig, 2), "reut")
    assert two.first("flutter") == pytest.approx(reut.critical_loads(rig, "reut").first(
        "flutter"), rel=1e-9)
    with pytest.raises(ParameterError, match="links = 1; allowed: an integer from 2 to 512"):
        reut.explore.equal_chain(rig, 1)
    doc = Document()
    reut.explore.make_document(doc)
    doc.get_model_by_name("links").value = "4"
    summary = doc.get_model_by_name("summary")
    assert summary.tags == [crit.first("flutter"), crit.first("divergence")]
    assert doc.get_model_by_name("param_k2").disabled  # the second link's: the column's only
    doc.get_model_by_name("links").value = "2"
    assert not doc.get_model_by_name("param_k2").disabled


def test_save_of_a_chain_reads_back_with_chain_file(tmp_path):
    chain = reut.explore.equal_chain(reut.Column.preset("bigoni2020"), 3)
    files = reut.explore.save_state(tmp_path, chain, "reut", 4.0)
    assert reut.Chain.from_toml(files[0]) == chain
    proc = subprocess.run([sys.executable, "-m", "reut.cli", "critical", "--chain",
                           str(files[0]), "--load", "reut", "--json"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


def test_save_writes_a_config_that_reads_back_and_the_figures(tmp_path):
    col = reut.Column.preset("bigoni2020").replace(k1=0.7, c2=0.02)
    files = reut.explore.save_state(tmp_path, col, "reut", 12.0)
    names = sorted(f.name for f in files)
    assert names == ["reut-explore-1-chart.png", "reut-explore-1-chart.svg",
                     "reut-explore-1-loci.png", "reut-explore-1-loci.svg",
                     "reut-explore-1.toml"]
    assert reut.Column.from_toml(tmp_path / "reut-explore-1.toml") == col
    again = reut.explore.save_state(tmp_path, col, "reut", 12.0)  # never overwrites
    assert again[0].name == "reut-explore-2.toml"
    proc = subprocess.run([sys.executable, "-m", "reut.cli", "critical", "--config",
                           str(tmp_path / "reut-explore-1.toml"), "--load", "reut", "--json"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["parameters"]["k1"] == 0.7


def test_a_refused_start_leaves_no_save_folder(tmp_path):
    """``--save-dir`` is made only once the input is accepted: a bad --set or a port in use
    leaves no folder behind."""
    import socket

    new = tmp_path / "runs"
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        for extra in (["--set", "k1=-1"], ["--port", str(busy.getsockname()[1])]):
            proc = subprocess.run([sys.executable, "-m", "reut.cli", "explore", "--no-browser",
                                   "--save-dir", str(new), *extra],
                                  capture_output=True, text=True, timeout=60)
            assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
            assert not new.exists()


@pytest.mark.parametrize(("args", "message"), [
    (["--port", "70000"], "--port 70000: allowed: 0 to 65535"),
    (["--port", "x"], "--port 'x' is not an integer; allowed: an integer from 0 to 65535"),
    (["--save-dir", "/no/such/folder"], "--save-dir '/no/such/folder' is not a folder"),
    (["--save-dir", ""], "--save-dir '' is not a folder"),
    (["--save-dir", "/proc"], "--save-dir '/proc' cannot be written"),  # a folder, read-only
    (["--set", "k1=-1"], "k1"),
])
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = subprocess.run([sys.executable, "-m", "reut.cli", "explore", "--no-browser", *args],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and message in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_port_in_use_is_refused():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(ParameterError, match=f"port {port}: cannot listen on 127.0.0.1"):
            reut.explore.serve(port=port, open_browser=False)


# -- in a real browser ----------------------------------------------------------------------------
_HANDLES = """
(() => { const out = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) { if (el.shadowRoot) walk(el.shadowRoot); }
    const h = root.querySelector && root.querySelector('.noUi-handle');
    if (h && root.host) {
      const t = root.querySelector('.bk-slider-title'); const r = h.getBoundingClientRect();
      out.push({title: t ? t.textContent : '', x: r.x + r.width / 2, y: r.y + r.height / 2}); }
  };
  walk(document); return JSON.stringify(out); })()
"""
_BUTTON = """
(() => { let found = null;
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) walk(el.shadowRoot);
      if (!found && el.tagName === 'BUTTON' && el.textContent.includes('%s')) found = el; } };
  walk(document); if (!found) return null; found.scrollIntoView();
  const r = found.getBoundingClientRect();
  return JSON.stringify({x: r.x + r.width / 2, y: r.y + r.height / 2}); })()
"""
_MODEL = "Bokeh.documents[0].get_model_by_name('%s')"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """`reut explore --port 0 --no-browser` in a subprocess; stopped (and checked) at the end."""
    # a folder not there yet: made, as the README's `--save-dir runs/` is for a new user
    save = tmp_path_factory.mktemp("explore") / "runs"
    proc = subprocess.Popen([sys.executable, "-m", "reut.cli", "explore", "--port", "0",
                             "--no-browser", "--save-dir", str(save)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        m = re.search(r"serving (http://127\.0\.0\.1:\d+/)", line)
        assert m, (line, proc.stderr.read() if proc.poll() is not None else "")
        yield m.group(1), save
    finally:
        proc.terminate()  # SIGTERM: reut's clean interrupt
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            pytest.fail("reut explore did not stop on SIGTERM")
    # stopped by a signal: said, and its status (Ctrl-C, the way to stop it, says 0)
    err = proc.stderr.read()
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert err.strip().splitlines()[-1] == "reut explore: stopped (SIGTERM)", err


@pytest.fixture(scope="module")
def page(server):
    sys.path.insert(0, str(Path(__file__).parent))
    from _chromium import Browser, find_or_install_chromium

    exe, why = find_or_install_chromium()
    if exe is None:
        pytest.skip(f"no headless browser: {why}")
    url, _ = server
    b = Browser(exe, width=1400, height=1000)
    try:
        for m in ("Runtime.enable", "Page.enable"):
            b.call(m)
        b.call("Emulation.setDeviceMetricsOverride", width=1400, height=1000,
               deviceScaleFactor=1, mobile=False)
        b.call("Page.navigate", url=url)
        b.wait_event("Page.loadEventFired", timeout=120)
        _wait(b, f"{_MODEL % 'summary'} && {_MODEL % 'summary'}.tags.length == 2", 60)
        _settled(b)  # the first layout
        yield b
    finally:
        b.close()


def _settled(b, timeout: float = 30.0) -> None:
    """Wait until the sliders' handles stay where they are for 0.3 s (the page laid out)."""
    deadline = time.time() + timeout
    last = None
    while time.time() < deadline:
        now = b.evaluate(_HANDLES)
        if now == last and json.loads(now):
            return
        last = now
        time.sleep(0.3)
    raise TimeoutError("the page's layout did not settle")


def _click(b, at):
    """A left click with the mouse at the point ``at`` (``{"x": .., "y": ..}``, CSS px)."""
    for kind in ("mousePressed", "mouseReleased"):
        b.call("Input.dispatchMouseEvent", type=kind, x=at["x"], y=at["y"], button="left",
               clickCount=1)


def _wait(b, expression, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            if b.evaluate(f"(() => {{ try {{ return !!({expression}); }} "
                          "catch (e) { return false; } })()"):
                return
        except RuntimeError:
            pass
        time.sleep(0.2)
    raise TimeoutError(expression)


def _critical(k1: float) -> dict:
    proc = subprocess.run([sys.executable, "-m", "reut.cli", "critical", "--set",
                           f"k1={k1!r}", "--load", "reut", "--json"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_dragging_a_slider_shows_the_critical_load_of_reut_critical(page):
    b = page
    handles = json.loads(b.evaluate(_HANDLES))
    k1 = next(h for h in handles if h["title"].startswith("k1 [N m/rad]"))
    before = b.evaluate(f"{_MODEL % 'summary'}.tags[0]")
    b.call("Input.dispatchMouseEvent", type="mousePressed", x=k1["x"], y=k1["y"],
           button="left", clickCount=1)
    for dx in range(0, 49, 8):
        b.call("Input.dispatchMouseEvent", type="mouseMoved", x=k1["x"] + dx, y=k1["y"],
               button="left")
        time.sleep(0.05)
    b.call("Input.dispatchMouseEvent", type="mouseReleased", x=k1["x"] + 48, y=k1["y"],
           button="left", clickCount=1)
    value = b.evaluate(f"{_MODEL % 'param_k1'}.value")
    assert value > 0.6  # moved right from the rig's 0.531 N m/rad
    _wait(b, f"{_MODEL % 'summary'}.tags[0] != {before}", 30)
    ref = _critical(value)
    flutter = min((t["P"] for t in ref["reut"]["transitions"]
                   if t["to"] == "flutter" and t["P"] > 0), key=abs)
    # each drag event queued a redraw on the server: wait for the last one's (a busy machine
    # may still be drawing an intermediate k1), then read what the page shows
    _wait(b, f"Math.abs({_MODEL % 'summary'}.tags[0] - {flutter!r}) <= "
          f"1e-12 * {abs(flutter)!r}", 60)
    assert b.evaluate(f"{_MODEL % 'param_k1'}.value") == value
    shown = b.evaluate(f"{_MODEL % 'summary'}.tags[0]")
    text = b.evaluate(f"{_MODEL % 'summary'}.text")
    assert math.isclose(shown, flutter, rel_tol=1e-12)
    assert f"{flutter:.6g} N" in text
    rows = b.evaluate(f"JSON.stringify({_MODEL % 'critical_table'}.tags)")
    np.testing.assert_allclose(json.loads(rows), [t["P"] for t in ref["reut"]["transitions"]],
                               rtol=1e-12)
    shown_rows = json.loads(b.evaluate(  # what the page shows, cell by cell
        "(() => { const out = []; const walk = (root) => { for (const el of "
        "root.querySelectorAll('*')) { if (el.shadowRoot) walk(el.shadowRoot); "
        "if (el.tagName === 'TD' && el.style.textAlign === 'right') out.push(el.textContent); "
        "} }; walk(document); return JSON.stringify(out); })()"))
    assert shown_rows == [f"{t['P']:.6g}" for t in ref["reut"]["transitions"]]
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    (SCREENSHOTS / "explore-slider.png").write_bytes(b.screenshot())


def test_simulate_runs_and_plays_the_animation(page):
    b = page
    at = json.loads(b.evaluate(_BUTTON % "simulate"))
    time.sleep(0.3)
    at = json.loads(b.evaluate(_BUTTON % "simulate"))
    _click(b, at)
    _wait(b, f"{_MODEL % 'status'}.text.includes('sim-done')", 300)
    status = b.evaluate(f"{_MODEL % 'status'}.text")
    assert "outcome <b>" in status
    geometry = f"JSON.stringify({_MODEL % 'column_geometry'}.data.y)"
    _wait(b, f"{_MODEL % 'column_geometry'}.data.y.length == 3", 30)  # o, u, v: two links
    first = b.evaluate(geometry)
    time.sleep(0.6)
    second = b.evaluate(geometry)
    assert first != second  # the column moves: the animation plays
    t = b.evaluate(f"{_MODEL % 'history'}.renderers[0].data_source.data.t.length")
    assert t > 100
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    (SCREENSHOTS / "explore-simulation.png").write_bytes(b.screenshot())


def test_save_button_writes_the_files(page, server):
    b = page
    _, folder = server
    at = json.loads(b.evaluate(_BUTTON % "save parameters"))
    _click(b, at)
    _wait(b, f"{_MODEL % 'status'}.text.includes('saved:')", 120)
    names = sorted(p.name for p in folder.iterdir())
    assert "reut-explore-1.toml" in names and "reut-explore-1-history.svg" in names
    saved = reut.Column.from_toml(folder / "reut-explore-1.toml")
    assert saved.k1 == b.evaluate(f"{_MODEL % 'param_k1'}.value")


def test_a_simulation_of_other_parameters_is_said_so_and_not_saved(tmp_path):
    """A review of the explorer: the last simulation stayed on screen, and went into the
    saved files, after the parameters changed (a limit cycle of P0 = 15 N saved beside a dead
    load at 3 N with another k1). It is now named with its P0 and N, said to be of other
    parameters once they change, and left out of a save."""
    from bokeh.document import Document
    from bokeh.events import ButtonClick

    doc = Document()
    pending = []
    doc.add_next_tick_callback = pending.append  # the server's next ticks, run by hand
    doc.add_periodic_callback = lambda *a, **k: None
    reut.explore.make_document(doc, save_dir=tmp_path)
    status = doc.get_model_by_name("status")

    def click(name):
        button = doc.get_model_by_name(name)
        button._trigger_event(ButtonClick(button))
        deadline = time.monotonic() + 240
        while not pending and time.monotonic() < deadline:
            time.sleep(0.05)
        while pending:
            pending.pop(0)()

    doc.get_model_by_name("t_end").value = 1.0
    click("simulate")
    assert "sim-done" in status.text and "friction load P0 = 15 N, N = 2" in status.text
    doc.get_model_by_name("param_k1").value = 1.2
    assert "sim-stale" in status.text and "P0 = 15 N" in status.text
    click("save")
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names and not [n for n in names if "history" in n], names
    click("simulate")  # a new run is of the page's parameters again
    assert "sim-done" in status.text
    click("save")
    assert [p for p in tmp_path.iterdir() if "history" in p.name]
    doc.get_model_by_name("t_end").value = 2.0  # a run of another length is another run
    assert "sim-stale" in status.text


def test_a_column_off_its_chart_and_small_values_are_shown_as_they_are():
    """c1 = 0 < c2: the chart is that of c1 = c2, and the point sat in the undamped column's
    regimes (stable to 8.3 N) while the column flutters from 2.2 N; sliders showed c = 1e-5
    as 0 beside the damped flutter load (review of the explorer). A chain's first divergent
    mode (flutter-divergence) is named beside its divergence load."""
    from bokeh.document import Document
    from bokeh.models import PrintfTickFormatter

    doc = Document()
    reut.explore.make_document(doc)
    doc.get_model_by_name("param_c1").value = 0.0
    doc.get_model_by_name("param_c2").value = 0.012
    assert len(doc.get_model_by_name("point").data["c"]) == 0
    assert "the column (c1 = 0, c2 = 0.012 N m s/rad) is not on it" in \
        doc.get_model_by_name("chart").title.text
    doc.get_model_by_name("param_c1").value = 0.012
    assert len(doc.get_model_by_name("point").data["c"]) == 1
    fmt = doc.get_model_by_name("param_c1").format
    assert isinstance(fmt, PrintfTickFormatter) and fmt.format == "%.4g"
    from reut.plot import plot_chart  # and the saved chart says it, with no line at c = 0

    fig = plot_chart(reut.Column.preset("bigoni2020").replace(c1=0.0), c=[0.0, 0.01, 0.02],
                     P=[0.0, 5.0, 10.0])
    assert "is not on it" in fig.axes[1].get_title() and not fig.axes[1].texts
    v = reut.explore.linear_views(reut.explore.equal_chain(reut.Column.preset("bigoni2020"), 6),
                                  "reut", 10.0)
    assert v.divergent_mode_load < v.divergence_load  # 13.56 N against 15.47 N


def test_a_saved_page_reopens_as_it_was(tmp_path):
    """save writes the command that reopens the page (the file cannot hold the load, P and
    N): its --config, --load, --P and --links give the page back, for a column and for a
    chain of equal links (whose column is written beside its [chain] table)."""
    import shlex

    from bokeh.document import Document

    from reut.cli import build_parser, column_from_args

    folder = tmp_path / "saved pages"  # a space in the path: quoted in the command
    folder.mkdir()
    rig = reut.Column.preset("bigoni2020").replace(k1=0.7)
    # a column without a friction rig comes back without one (its file names a preset
    # without one: --config had filled the rig from bigoni2020)
    bare = reut.Column.preset("ziegler1952").replace(c1=0.01)
    for structure, column, load, P in (
            (rig, rig, "ziegler", 3.25), (reut.explore.equal_chain(rig, 4), rig, "dead", 1.5),
            (bare, bare, "reut", np.float64(2.5))):
        files = reut.explore.save_state(folder, structure, load, P, rig=column)
        text = files[0].read_text()
        line = next(ln for ln in text.splitlines() if ln.startswith("# reopen: "))
        argv = shlex.split(line[len("# reopen: reut "):])
        args = build_parser().parse_args(argv)
        col = column_from_args(args)
        assert col == column and col.to_dict() == column.to_dict()
        doc = Document()
        reut.explore.make_document(doc, base=col, load=args.load, P=args.P, links=args.links)
        assert doc.get_model_by_name("load").value == load
        assert doc.get_model_by_name("P").value == P
        links = getattr(structure, "links", 2)
        assert doc.get_model_by_name("links").value == str(links)


@pytest.mark.parametrize("argv, match", [
    (["--load", "follower"], "invalid choice"), (["--links", "9"], "links = 9; allowed: 2"),
    (["--P", "nan"], "--P"),
])
def test_explore_refuses_a_bad_start(argv, match, capsys, tmp_path):
    from reut.cli import main

    assert main(["explore", "--no-browser", "--save-dir", str(tmp_path / "new"), *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    assert not (tmp_path / "new").exists()


def test_save_refuses_a_load_or_P_the_page_refuses_and_writes_nothing(tmp_path):
    rig = reut.Column.preset("bigoni2020")
    for load, P, match in (("bogus", 3.0, "load = 'bogus'"), ("Reut", 3.0, "load = 'Reut'"),
                           ("reut", float("nan"), "P = nan"), ("reut", "3", "P = '3'")):
        with pytest.raises(ParameterError, match=match):
            reut.explore.save_state(tmp_path, rig, load, P)
    assert list(tmp_path.iterdir()) == []


def test_save_state_refuses_a_rig_that_is_not_the_chains_column(tmp_path):
    """The chain's file reopens the page on equal_chain(rig): a rig of other links would
    rebuild another chain than the one saved (review), so it is refused, nothing written."""
    rig = reut.Column.preset("bigoni2020")
    chain = reut.explore.equal_chain(rig, 3)
    with pytest.raises(ParameterError, match=r"rig is not the column of this chain's links"):
        reut.explore.save_state(tmp_path, chain, "reut", 4.0, rig=rig.replace(k1=0.7))
    with pytest.raises(ParameterError, match=r"rig = 'bigoni2020' is not a Column"):
        reut.explore.save_state(tmp_path, chain, "reut", 4.0, rig="bigoni2020")
    assert not list(tmp_path.iterdir())
    assert reut.explore.save_state(tmp_path, chain, "reut", 4.0, rig=rig)

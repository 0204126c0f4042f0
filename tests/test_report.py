"""`reut reproduce`: numbers against the paper, figure files, and the report in a real browser.

The report is generated once for this module (``reut reproduce --quick``, reduced figure
resolution and fewer animation frames; the numbers are those of the full run), through the
real command line in a subprocess.
"""

from __future__ import annotations

import base64
import io
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

# -- the paper's printed values (reference), each with its source --------------------------------
# (id in numbers.json, source in the paper, printed value, unit)
PAPER_NUMBERS = [
    ("eq23_flutter_lower", "Eq. (23)", "2.542", "k/l"),
    ("eq23_flutter_upper", "Eq. (23)", "4.658", "k/l"),
    ("eq29_limit", "Eq. (29)", "1.644", "k/l"),
    ("eq29_c2_coefficient", "Eq. (29)", "1.2", "-"),
    ("eq22_rig_flutter", "Eq. (22) at the rig = Eq. (34) elastic flutter", "8.34", "N"),
    ("eq22_rig_divergence", "Eq. (22) at the rig = Eq. (34) elastic div.", "14.26",
     "N"),
    ("eq28_rig_flutter", "Eq. (28) at the rig = Eq. (34) viscoelastic flutter", "5.55",
     "N"),
    ("eq34_flutter_viscoelastic", "Eq. (34)", "5.55", "N"),
    ("eq34_flutter_elastic", "Eq. (34)", "8.34", "N"),
    ("eq34_divergence_elastic", "Eq. (34)", "14.26", "N"),
    ("eq34_divergence_viscoelastic", "Eq. (34)", "20.44", "N"),
    ("quasistatic_dead_1", "Appendix A, P_dead", "0.3820", "k/l"),
    ("quasistatic_dead_2", "Appendix A, P_dead", "2.618", "k/l"),
    ("quasistatic_contact_tensile", "Appendix A, P_contact", "-0.281", "k/l"),
    ("quasistatic_contact_compressive", "Appendix A, P_contact", "1.781", "k/l"),
]
# (id, source, the paper's statement)
PAPER_WORDS = [
    ("experiment_flutter_inside", "Fig. 8: 6.27 N lies between 5.55 and 8.34 N",
     "inside"),
    ("experiment_divergence_inside", "Fig. 8: 18.72 N lies between 14.26 and 20.44 N",
     "inside"),
    ("loop_work_reut", "Fig. 2: positive work in a closed cycle", "positive"),
    ("loop_work_dead", "App. A, Eqs. (38), (39): the dead load is conservative", "zero"),
    ("sim_flutter_15N_outcome", "Fig. 6: limit cycle (Sect. 3)", "limit_cycle"),
    # Sect. 3's closing statement on divergence, tested from a start the paper does not use
    ("sim_divergence_60N_outcome", "Sect. 3, on divergence: it blows up until the force "
     "leaves the blade", "off_blade"),
]
# The one statement reut does not reproduce, and why (report notes, docs/dynamics.html): from the
# paper's initial condition alpha1 = alpha2 = +0.2 rad at 60 N the contact sticks to the
# cylinder within a millisecond, the friction force drops to a few newtons and the column settles
# on a stick-slip oscillation on the blade; from a small perturbation it leaves the blade
# (sim_divergence_60N_outcome).
KNOWN_DEVIATIONS = {"sim_divergence_60N_paper_ic_outcome": ("off_blade", "limit_cycle")}

#: The report's figures: the paper's (fig2 .. fig9, with what is shown beside Fig. 7) and the
#: supplementary ones.
PAPER_FIGURES = {"fig2_loop_work": 2, "fig6_flutter_15N": 6, "fig7_divergence_60N": 7,
                 "fig8_thresholds": 8, "fig9_record_14N": 9}
FIGURES = [
    "loci_undamped", "loci_damped", "stability_chart", "ziegler_paradox", "fig8_thresholds",
    "fig2_loop_work", "fig9_record_14N", "fig6_flutter_15N", "phase_portrait", "friction",
    "fig7_divergence_60N", "divergence_60N_perturbed", "contact_60N",
    # supplementary: the sweeps (reut.report.run_sweep_studies)
    "sweep_chart", "sweep_branch_friction", "sweep_branch_reut", "sweep_basin",
    "sweep_montecarlo_15N", "sweep_montecarlo_60N", "cycles_reut",
]
ANIMATIONS = ["flutter_15N", "divergence_60N_paper_ic", "divergence_60N"]


#: Left in the second run's folder before it runs: stale pieces of an earlier run, which the
#: run replaces as a whole, and a file of the user's, which it keeps.
STALE = ("figures/stale.png", "animations/stale.gif")
USER_FILE = "notes.txt"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """Run ``reut reproduce --quick`` twice into two folders; return both and the stderr.

    The second folder holds, before its run, stale figures and a file of the user's.
    """
    base = tmp_path_factory.mktemp("reproduce")
    runs = []
    for name in ("a", "b"):
        out = base / name
        if name == "b":
            for rel in STALE:
                (out / rel).parent.mkdir(parents=True, exist_ok=True)
                (out / rel).write_bytes(b"stale")
            (out / USER_FILE).write_text("mine")
        proc = subprocess.run(
            [sys.executable, "-m", "reut.cli", "reproduce", "--quick", "--out", str(out)],
            capture_output=True, text=True, timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        runs.append((out, proc))
    return runs


@pytest.fixture(scope="module")
def out(report) -> Path:
    return report[0][0]


@pytest.fixture(scope="module")
def numbers(out) -> dict:
    return json.loads((out / "numbers.json").read_text())


@pytest.fixture(scope="module")
def entries(numbers) -> dict:
    return {e["id"]: e for e in numbers["numbers"]}


# -- command behaviour ---------------------------------------------------------------------------
def test_progress_is_reported_stage_by_stage_and_the_path_printed(report):
    out, proc = report[0]
    stages = re.findall(r"^\[(\d)/6\]", proc.stderr, flags=re.M)
    assert stages == ["1", "2", "3", "4", "5", "6"]
    assert proc.stdout.strip() == str(out / "report.html")


def test_progress_counts_of_numbers_agree(report):
    err = report[0][1].stderr
    first = int(re.search(r"numbers: done in [\d.]+ s \((\d+) numbers", err).group(1))
    more, so_far = map(int, re.search(r"\((\d+) more numbers, (\d+) in all", err).groups())
    total = int(re.search(r"done in [\d.]+ s: (\d+) rows in all", err).group(1))
    assert first + more == so_far == total == 22
    # the verdict counts numbers as numbers: 12 distinct printed values, 7 worded outcomes
    assert "12 of the 12 printed numbers within the printed precision, 6 of 7 worded " \
           "outcomes as in the paper" in err


def test_rerun_replaces_the_pieces_and_keeps_other_files(report):
    out = report[1][0]
    for rel in STALE:
        assert not (out / rel).exists(), rel
    assert (out / USER_FILE).read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["animations", "docs", "figures", "numbers.json", "report.html", USER_FILE])  # no temp


@pytest.mark.parametrize("interruption", [KeyboardInterrupt, RuntimeError])
def test_interrupted_run_leaves_the_previous_set_intact(tmp_path, monkeypatch, interruption):
    import reut.experiment
    import reut.plot
    from reut.report import reproduce

    out = tmp_path / "out"
    old = {"report.html": b"old report", "numbers.json": b"{}\n",
           "figures/loci_undamped.png": b"old png", "animations/flutter_15N.gif": b"old gif"}
    for rel, data in old.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(data)
    calls = []
    real_check = reut.experiment.check_measurements

    def counting_check(*a, **k):
        calls.append(1)
        return real_check(*a, **k)

    def fail(*a, **k):  # stage 2, after the two loci figures are written
        raise interruption("interrupted")

    monkeypatch.setattr(reut.experiment, "check_measurements", counting_check)
    monkeypatch.setattr(reut.plot, "plot_chart", fail)
    with pytest.raises(interruption):
        reproduce(out, quick=True)
    now = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert now == old  # nothing regenerated beside the old report, no temporary files
    assert sorted(p.name for p in out.iterdir()) == ["animations", "figures", "numbers.json",
                                                     "report.html"]
    assert len(calls) == 1  # the measurements are checked once per run


def _without_provenance(path: Path) -> str:
    doc = json.loads(path.read_text())
    doc.pop("provenance")
    return json.dumps(doc, indent=2, sort_keys=True) + "\n"


def test_numbers_json_is_byte_identical_on_rerun_provenance_apart(report):
    (a, _), (b, _) = report
    assert _without_provenance(a / "numbers.json") == _without_provenance(b / "numbers.json")
    pa = json.loads((a / "numbers.json").read_text())["provenance"]
    pb = json.loads((b / "numbers.json").read_text())["provenance"]
    assert pa["command"] != pb["command"]  # each run's own command line (its own --out)


def test_numbers_json_has_no_timestamp_but_in_its_provenance_and_sorted_keys(out):
    text = (out / "numbers.json").read_text()
    doc = json.loads(text)
    assert text == json.dumps(doc, indent=2, sort_keys=True) + "\n"
    prov = doc.pop("provenance")
    assert not re.search(r"20\d\d-\d\d-\d\d", json.dumps(doc))
    assert re.fullmatch(r"20\d\d-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", prov["date_utc"])
    import reut

    assert prov["reut_version"] == reut.__version__
    assert prov["command"].startswith("reut reproduce --quick --out ")
    assert prov["python"] == ".".join(map(str, sys.version_info[:3]))
    assert prov["libraries"]["numpy"] == __import__("numpy").__version__
    assert prov["machine"]["cpus"] >= 1 and prov["quick"] is True
    # a git checkout: the commit of the source, marked dirty when it has local changes
    assert prov["git_commit"] is None or re.fullmatch(r"[0-9a-f]{40}(-dirty)?",
                                                      prov["git_commit"])


def test_bad_output_folder_exits_2_with_one_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "reut.cli", "reproduce", "--out", str(tmp_path / "no" / "dir")],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "does not exist" in proc.stderr


# -- every number against the paper ---------------------------------------------------------------
def test_every_entry_is_checked_here(entries):
    known = {i for i, *_ in PAPER_NUMBERS} | {i for i, *_ in PAPER_WORDS} | set(KNOWN_DEVIATIONS)
    assert set(entries) == known


@pytest.mark.parametrize(("key", "source", "printed", "unit"), PAPER_NUMBERS,
                         ids=[p[0] for p in PAPER_NUMBERS])
def test_number_within_printed_precision(entries, key, source, printed, unit):
    e = entries[key]
    decimals = len(printed.split(".")[1])
    assert e["paper"] == float(printed) and e["paper_text"] == printed and e["unit"] == unit
    assert abs(e["computed"] - float(printed)) <= 0.5 * 10.0**-decimals, (source, e)
    assert e["within"] is True
    assert e["rel_diff"] == pytest.approx((e["computed"] - float(printed)) / abs(float(printed)),
                                          rel=1e-3, abs=1e-12)
    if e["closed_form"] is not None:  # the paper's closed form agrees with the solver
        assert e["closed_form"] == pytest.approx(e["computed"], rel=1e-8)


@pytest.mark.parametrize(("key", "source", "statement"), PAPER_WORDS,
                         ids=[p[0] for p in PAPER_WORDS])
def test_statement_reproduced(entries, key, source, statement):
    e = entries[key]
    assert e["paper"] == statement, source
    assert e["label"] == source.split(":")[0]  # the item of the paper that states it
    assert e["computed"] == statement, (source, e)
    assert e["within"] is True


def test_known_deviation_is_reported_not_hidden(out, entries, report):
    for key, (paper, computed) in KNOWN_DEVIATIONS.items():
        e = entries[key]
        assert (e["paper"], e["computed"], e["within"]) == (paper, computed, False)
        assert "paper's initial condition" in e["quantity"]
    page = (out / "report.html").read_text()
    assert "Outside precision" in page and "Differs: " in page
    assert 'href="#n-sim_divergence_60N_paper_ic_outcome"' in page.split('id="verdict"')[1][:2000]
    assert "differs from the paper: Fig. 7" in report[0][1].stderr


def test_experiment_intervals_recomputed(numbers):
    # Fig. 8 / Eq. (34)
    ex = {c["kind"]: c for c in numbers["experiment"]}
    assert ex["flutter"]["measured"] == 6.27 and ex["divergence"]["measured"] == 18.72
    assert ex["flutter"]["lower"] == pytest.approx(5.55, abs=0.005)
    assert ex["flutter"]["upper"] == pytest.approx(8.34, abs=0.005)
    assert ex["divergence"]["lower"] == pytest.approx(14.26, abs=0.005)
    assert ex["divergence"]["upper"] == pytest.approx(20.44, abs=0.005)


def test_simulation_summary(numbers):
    sims = numbers["simulations"]
    assert sims["flutter_15N"]["outcome"] == "limit_cycle"
    assert sims["flutter_15N"]["period"] > 0 and sims["flutter_15N"]["amplitude_head_y"] > 0
    assert sims["divergence_60N"]["outcome"] == "off_blade"
    assert 0 < sims["divergence_60N"]["off_blade_time"] < 1.0  # leaves the blade in < 1 s
    assert sims["record_14N"]["outcome"] == "limit_cycle"  # Fig. 9: self-oscillation


def test_divergence_starts_along_the_unstable_mode(numbers):
    # issue 3: "a small perturbation along the unstable mode" of the linearised column at 60 N
    import numpy as np

    import reut

    rig = reut.Column.preset("bigoni2020")
    e = reut.eig(rig, reut.Reut(60.0))
    i = int(np.argmax(e.values.real))
    s, v = e.values[i], e.vectors[:, i]
    assert abs(s.imag) < 1e-9 and s.real > 0  # divergence: a real positive eigenvalue
    rec = numbers["simulations"]["divergence_60N"]
    state = np.array(rec["alpha0"] + rec["omega0"])
    assert max(abs(x) for x in rec["alpha0"]) == pytest.approx(0.01, rel=1e-9)
    np.testing.assert_allclose(state, np.real(v) * (state[0] / np.real(v[0])), rtol=1e-6)
    np.testing.assert_allclose(rec["omega0"], s.real * np.array(rec["alpha0"]), rtol=1e-6)
    assert rec["mode_growth_rate"] == pytest.approx(s.real, rel=1e-5)
    assert "unstable mode" in rec["start"]


def test_report_states_the_initial_states_used(out, numbers):
    from reut.report_html import typeset

    page = (out / "report.html").read_text()
    for key, rec in numbers["simulations"].items():
        # the caption or note names the start actually run (its symbols typeset)
        assert typeset(rec["start"]) in page, key


def test_loop_work_values(numbers):
    lw = numbers["loop_work"]
    # blade loop: W = P d dtheta = 15 N * 0.05 m * 0.3 rad for the Reut force, 0 for the dead one
    assert lw["blade_reut"]["total_J"] == pytest.approx(lw["blade_reut"]["exact_J"], rel=1e-6)
    assert lw["blade_reut"]["exact_J"] == pytest.approx(15 * 0.05 * 0.3)
    assert abs(lw["blade_dead"]["total_J"]) < 1e-9
    assert lw["column_reut"]["total_J"] == pytest.approx(lw["column_reut"]["exact_J"], rel=1e-4)
    assert abs(lw["column_dead"]["total_J"]) < 1e-6


# -- figure files ---------------------------------------------------------------------------------
@pytest.mark.parametrize("stem", FIGURES)
def test_figure_files_valid_and_sensible(out, stem):
    png = out / "figures" / f"{stem}.png"
    with Image.open(png) as im:
        im.verify()
    with Image.open(png) as im:
        w, h = im.size
        assert im.format == "PNG"
        assert 600 <= w <= 4000 and 300 <= h <= 4000
        colours = im.convert("RGB").resize((200, 200)).getcolors(maxcolors=200 * 200)
        assert colours is not None and len(colours) > 20  # not blank
    svg = out / "figures" / f"{stem}.svg"
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg")
    assert float(root.get("width").rstrip("pt")) > 200
    assert 5_000 < svg.stat().st_size < 5_000_000


def test_no_unexpected_files(out):
    figs = {p.name for p in (out / "figures").iterdir()}
    assert figs == {f"{s}.{x}" for s in FIGURES for x in ("png", "svg", "csv")}
    assert sorted(p.name for p in (out / "docs").iterdir()) == ["dynamics.html"]
    anims = {p.stem for p in (out / "animations").iterdir() if p.suffix == ".gif"}
    assert anims == set(ANIMATIONS)


@pytest.mark.parametrize("stem", ANIMATIONS)
def test_animations_are_gifs_with_a_running_time_stamp(out, stem):
    gif = out / "animations" / f"{stem}.gif"
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 10
        w, h = im.size
        assert w >= 300 and h >= 200
        im.seek(0)
        first = im.convert("RGB")
        im.seek(im.n_frames - 1)
        last = im.convert("RGB")
    # the time stamp sits top left inside the axes: that region changes between frames
    box = (int(0.1 * w), int(0.05 * h), int(0.5 * w), int(0.2 * h))
    assert first.crop(box).tobytes() != last.crop(box).tobytes()


def test_report_embeds_and_names_every_file(out):
    page = (out / "report.html").read_text()
    files = sorted((out / "figures").iterdir()) + sorted((out / "animations").iterdir())
    for f in files:
        rel = f"{f.parent.name}/{f.name}"
        assert rel in page, rel
    for stem in FIGURES:  # embedded as SVG
        data = (out / "figures" / f"{stem}.svg").read_bytes()
        assert base64.b64encode(data).decode() in page, stem
    for stem in ANIMATIONS:  # MP4 with controls where made, the GIF otherwise
        mp4 = out / "animations" / f"{stem}.mp4"
        shown = mp4 if mp4.exists() else out / "animations" / f"{stem}.gif"
        assert base64.b64encode(shown.read_bytes()).decode() in page, stem
        if mp4.exists():
            assert re.search(rf'<video controls[^>]*data-file="animations/{stem}.mp4"', page)


def test_report_is_self_contained_and_every_link_resolves(out):
    page = (out / "report.html").read_text()
    srcs = re.findall(r"""\ssrc\s*=\s*["']([^"']*)["']""", page)
    assert srcs and all(r.startswith("data:") for r in srcs)  # nothing is loaded
    hrefs = re.findall(r"""href\s*=\s*["']([^"']*)["']""", page)
    ids = set(re.findall(r'\sid="([^"]+)"', page))
    for h in hrefs:
        if h.startswith("#"):
            assert h[1:] in ids, h
        elif h.startswith("https://"):
            assert h == "https://doi.org/10.1016/j.jmps.2019.103741", h
        else:
            assert (out / h).is_file(), h
    for must in ("numbers.json", "docs/dynamics.html", "figures/fig8_thresholds.svg",
                 "figures/fig8_thresholds.csv", "#fig-fig7_divergence_60N", "#coverage"):
        assert any(h == must for h in hrefs), must
    assert "<script" not in page.lower() and "@import" not in page and "url(" not in page
    assert "Content-Security-Policy" in page


def test_report_table_has_every_number(out, entries):
    page = (out / "report.html").read_text()
    for key in entries:
        assert f'id="n-{key}"' in page


# -- the report in a real browser -----------------------------------------------------------------
@pytest.fixture(scope="module")
def browser_page(out):
    sys.path.insert(0, str(Path(__file__).parent))
    from _chromium import Browser, find_or_install_chromium

    exe, why = find_or_install_chromium()
    if exe is None:
        pytest.skip(f"no headless browser: {why}")
    b = Browser(exe, width=1200, height=900)
    try:
        for m in ("Runtime.enable", "Log.enable", "Network.enable", "Page.enable"):
            b.call(m)
        b.call("Emulation.setDeviceMetricsOverride", width=1200, height=900,
               deviceScaleFactor=1, mobile=False)
        b.call("Page.navigate", url=(out / "report.html").resolve().as_uri())
        b.wait_event("Page.loadEventFired", timeout=120)
        b.drain(1.0)
        yield b
    finally:
        b.close()


def test_browser_no_console_errors_and_no_requests(browser_page, out):
    ev = browser_page.events
    problems = [e for e in ev if e["method"] in ("Runtime.exceptionThrown",)]
    problems += [e for e in ev if e["method"] == "Runtime.consoleAPICalled"
                 and e["params"]["type"] in ("error", "warning", "assert")]
    problems += [e for e in ev if e["method"] == "Log.entryAdded"
                 and e["params"]["entry"]["level"] in ("error", "warning")]
    problems += [e for e in ev if e["method"] == "Network.loadingFailed"]
    assert problems == []
    urls = [e["params"]["request"]["url"] for e in ev if e["method"] == "Network.requestWillBeSent"]
    page_url = (out / "report.html").resolve().as_uri()
    assert urls[0] == page_url
    assert all(u == page_url or u.startswith("data:") for u in urls)


def test_browser_shows_every_figure(browser_page, out, tmp_path_factory):
    imgs = json.loads(browser_page.evaluate(
        "JSON.stringify([...document.images].map(i => ({file: i.dataset.file,"
        " complete: i.complete, w: i.naturalWidth, h: i.naturalHeight,"
        " rw: i.getBoundingClientRect().width, rh: i.getBoundingClientRect().height})))"))
    shown = {i["file"] for i in imgs}
    assert shown == {f"figures/{s}.svg" for s in FIGURES} | {
        f"animations/{s}.gif" for s in ANIMATIONS
        if not (out / "animations" / f"{s}.mp4").exists()}
    for i in imgs:
        assert i["complete"] and i["w"] > 0 and i["h"] > 0, i
        assert i["rw"] > 300 and i["rh"] > 150, i  # laid out at a readable size
    shots = tmp_path_factory.mktemp("screenshots")
    for k, i in enumerate(imgs):
        rect = browser_page.evaluate(
            f"(() => {{const el = document.images[{k}]; el.scrollIntoView();"
            " const r = el.getBoundingClientRect();"
            " return {x: r.x + window.scrollX, y: r.y + window.scrollY,"
            " width: r.width, height: r.height};})()")
        png = browser_page.screenshot(rect)
        (shots / f"{k:02d}.png").write_bytes(png)
        with Image.open(io.BytesIO(png)) as im:
            small = im.convert("RGB").resize((160, 120))
            colours = small.getcolors(maxcolors=160 * 120)
            assert im.size[0] >= 300
            assert colours is not None and len(colours) > 20, i["file"]  # painted, not blank
    top = browser_page.screenshot()
    with Image.open(io.BytesIO(top)) as im:
        assert im.size == (1200, 900)


# -- the text follows the computed values ---------------------------------------------------------
def _summary(outcome, **kw):
    rec = {"P0": 60.0, "alpha0": [0.2, 0.2], "omega0": [0.0, 0.0],
           "start": "alpha1 = alpha2 = 0.2 rad at rest", "label": "Fig. 7",
           "outcome": outcome, "paper_outcome": "off_blade", "off_blade_time": None,
           "amplitude_head_y": None, "period": None, "stick_fraction": 0.9,
           "first_stick_time": 0.0025, "median_friction_force": 0.6, "contact_margin": 0.006}
    rec.update(kw)
    return rec


def _doc(summary):
    from reut import Column
    from reut.report import _round

    rig = Column.preset("bigoni2020")
    return {"column": {"preset": rig.preset_name,
                       "parameters": {k: None if v is None else _round(v)
                                      for k, v in rig.to_dict().items()}},
            "simulations": summary}


def test_paper_ic_text_follows_its_outcome():
    from reut import Column
    from reut.report import _simulation_captions, _simulation_notes

    rig = Column.preset("bigoni2020")
    off = {"divergence_60N_paper_ic": _summary("off_blade", off_blade_time=0.31),
           "divergence_60N": _summary("off_blade", off_blade_time=0.4)}
    caps = _simulation_captions(rig, off)
    cap = caps["fig7_divergence_60N"]
    assert "off_blade at t = 0.310 s" in cap and "as in the paper" in cap
    assert "from the paper's initial condition the contact reaches the blade's end at " \
           "t = 0.310 s" in caps["contact_60N"]
    assert "sticks" not in cap and "where the paper reports" not in cap
    notes = " ".join(_simulation_notes(_doc(off)))
    assert "leaves the blade, as in the paper" in notes and "does not leave" not in notes

    stays = {"divergence_60N_paper_ic": _summary("limit_cycle"),
             "divergence_60N": _summary("off_blade", off_blade_time=0.4)}
    caps = _simulation_captions(rig, stays)
    cap = caps["fig7_divergence_60N"]
    assert "where the paper reports off_blade" in cap and "as in the paper" not in cap
    assert "90% of the run" in cap and "0.6 N" in cap and "6.0 mm" in cap
    assert "it stays on the blade (limit_cycle), at least 6.0 mm from its ends" in \
        caps["contact_60N"]
    assert "does not leave the blade" in " ".join(_simulation_notes(_doc(stays)))


@pytest.mark.parametrize("outcome", ["limit_cycle", "transient", "diverged"])
def test_divergence_caption_claims_the_paper_only_when_it_agrees(outcome):
    from reut import Column
    from reut.report import _simulation_captions

    rig = Column.preset("bigoni2020")
    cap = _simulation_captions(rig, {"divergence_60N": _summary(outcome)})[
        "divergence_60N_perturbed"]
    assert f"Outcome: {outcome}, where the paper reports off_blade" in cap
    assert "as in the paper" not in cap and "escapes" not in cap


def test_the_perturbed_run_is_not_said_to_be_the_papers():
    """The paper simulates divergence only from Fig. 7's start: a run from a small
    perturbation agrees with its statement on divergence, not with a run of the paper
    (journal-reader review)."""
    from reut import Column
    from reut.report import STATEMENT, _simulation_captions

    rig = Column.preset("bigoni2020")
    div = _summary("off_blade", off_blade_time=0.4, label=STATEMENT)
    caps = _simulation_captions(rig, {"divergence_60N": div,
                                      "divergence_60N_paper_ic": _summary("limit_cycle")})
    assert "as the paper states of divergence" in caps["divergence_60N_perturbed"]
    assert "as in the paper" not in caps["divergence_60N_perturbed"]
    assert "as the paper states of divergence" in caps["fig7_divergence_60N"]
    assert "as the paper reports" not in caps["fig7_divergence_60N"]


def test_linear_captions_quote_the_column_computed():
    import numpy as np

    from reut import Column, ziegler_paradox
    from reut.experiment import check_measurements
    from reut.plot import blade_loop_work, column_loop_work
    from reut.report import _linear_captions, linear_numbers

    col = Column.preset("bigoni2020").replace(c1=0.03, c2=0.03)
    checks = check_measurements(col)
    by_id = {e.id: e for e in linear_numbers(col, checks)}
    blade = [blade_loop_work(10.0, 0.04, 0.2, "reut"), blade_loop_work(10.0, 0.04, 0.2, "dead")]
    loops = [column_loop_work(col, 10.0, 0.2, 0.3, "reut"),
             column_loop_work(col, 10.0, 0.2, 0.3, "dead")]
    pc = ziegler_paradox(col.replace(rho3=0.0), "reut", c=np.linspace(0.001, 0.05, 20))
    cap = _linear_captions(col, by_id, checks, blade, loops, pc, 10.0, 0.04, 0.2, (0.2, 0.3))
    fl = by_id["eq34_flutter_viscoelastic"].computed
    div = by_id["eq34_divergence_viscoelastic"].computed
    assert abs(fl - 5.55) > 0.1 and abs(div - 20.44) > 0.1
    assert f"flutter starts at {fl:.2f} N and divergence at {div:.2f} N" in cap["loci_damped"]
    assert "c1 = c2 = 0.03 N m s/rad" in cap["loci_damped"]
    assert "c = 0.03 N m s/rad" in cap["stability_chart"]
    assert "80 mJ (P d dtheta = 80 mJ)" in cap["fig2_loop_work"]
    assert all("N m s]" not in c and "N m s " not in c for c in cap.values())


def test_sigterm_ends_reproduce_through_its_clean_up():
    """SIGTERM during reut's command line is an interrupt (reut.cli.Terminated): the clean-up
    of reproduce (its finally) runs, and the old handler is back afterwards."""
    import os
    import signal
    import time

    from reut.cli import Terminated, _catch_termination

    before = signal.getsignal(signal.SIGTERM)
    cleaned = []
    old = _catch_termination()
    try:
        with pytest.raises(Terminated) as exc:
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(5)
            finally:
                cleaned.append(True)  # where reproduce removes its temporary folder
    finally:
        for signum, handler in old.items():
            signal.signal(signum, handler)
    assert exc.value.signum == signal.SIGTERM and cleaned == [True]
    assert signal.getsignal(signal.SIGTERM) == before


def test_sweeps_are_supplementary_and_in_numbers(out):
    doc = json.loads((out / "numbers.json").read_text())
    sw = doc["sweeps"]
    assert set(sw) == {"chart", "branch_friction", "branch_reut", "basin", "montecarlo_15N",
                       "montecarlo_60N"}
    # the linear flutter load under the Reut load at the rig's c: 5.547 N (Sect. 2.2)
    assert sw["branch_reut"]["linear_flutter_load_N"] == pytest.approx(5.547, abs=5e-4)
    page = (out / "report.html").read_text()
    assert page.count("Not in the paper.") >= 7
    cyc = doc["cycles"]
    assert cyc["hopf"]["criticality"] == "supercritical"
    assert cyc["reut"]["last"]["P_N"] == 6.0 and cyc["reut"]["last"]["stable"]


# -- the reader of the journal --------------------------------------------------------------------
#: Screenshots kept as test artifacts (issue: "kept under out/").
SCREENSHOTS = Path(__file__).resolve().parents[1] / "out" / "screenshots"
#: Source labels of the paper's LaTeX (reut/data/numbering.tsv) that no reader can look up.
SOURCE_LABELS = re.compile(r"\b(risultati\w*|intervallaz|fluttazz|paradosso|pernac|catzone|"
                           r"tzioo|nonlinearazzo|linearizzatissime|externalpower|gengei|"
                           r"lo_chiamavano_reut|fig_schema0?|reutotto|reutinino|strasoccia2?|"
                           r"kariko[-\w]*|caricazzi|armonichetto|gengiazzo|appendix[ab])\b")


def test_no_source_label_reaches_the_reader(out):
    for path in [out / "report.html", out / "numbers.json", out / "docs" / "dynamics.html"]:
        text = path.read_text()
        text = re.sub(r"data:[^\"']+", "", text)  # the embedded files
        assert not SOURCE_LABELS.search(text), (path.name, SOURCE_LABELS.search(text).group(0))


def test_verdict_counts_numbers_as_numbers(numbers, out):
    v = numbers["verdict"]
    # 15 numeric rows; Eq. (22) and Eq. (28) at the rig repeat 8.34, 14.26 and 5.55 N of Eq. (34)
    assert (v["printed_numbers"], v["comparisons"]) == (12, 15)
    assert v["printed_numbers_within"] == 12
    assert (v["qualitative"], v["qualitative_agree"]) == (7, 6)
    assert v["differ"] == list(KNOWN_DEVIATIONS)
    page = (out / "report.html").read_text()
    assert "12 of the 12 numbers printed in the paper" in page
    assert "6 of 7 outcomes stated in words" in page


def test_coverage_of_every_item_of_the_paper(numbers):
    cov = {row["item"]: row for row in numbers["coverage"]}
    expected = ([f"Fig. {n}" for n in range(1, 14)] + [f"Eq. ({n})" for n in range(1, 50)]
                + ["Table 1", "App. A", "App. B"])
    assert list(cov) == expected
    for fig, n in PAPER_FIGURES.items():
        assert fig in cov[f"Fig. {n}"]["figures"]
    assert cov["Fig. 7"]["status"] == "differs"  # from the paper's initial condition
    assert "the paper off_blade, reut limit_cycle" in cov["Fig. 7"]["reason"]
    assert cov["Eq. (34)"]["status"] == "reproduced"
    assert set(cov["Eq. (34)"]["numbers"]) >= {"eq34_flutter_viscoelastic",
                                                "eq34_divergence_elastic"}
    for n in (1, 3, 4, 10, 11, 12):  # photographs and sketches
        assert cov[f"Fig. {n}"]["status"] == "not_reproducible"


def test_each_figure_has_its_data_as_csv(out):
    import csv

    for stem in FIGURES:
        text = (out / "figures" / f"{stem}.csv").read_text()
        lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
        assert text.startswith("# panel 0:") and lines[0] == "panel,series,x,y,value"
        rows = list(csv.DictReader(lines))
        assert rows, stem
        float(rows[0]["x"])
    # the thresholds of Fig. 8 are in its data: the measured 6.27 N
    text = (out / "figures" / "fig8_thresholds.csv").read_text()
    assert ",6.27," in text


def test_paper_figures_and_supplementary_ones_are_marked(out):
    page = (out / "report.html").read_text()
    for fig, n in PAPER_FIGURES.items():
        block = page.split(f'id="fig-{fig}"')[1].split("</figure>")[0]
        assert "the paper's figure" in block and f"<b>Fig. {n}." in block, fig
    for fig in ("loci_undamped", "sweep_chart", "cycles_reut"):
        block = page.split(f'id="fig-{fig}"')[1].split("</figure>")[0]
        assert "supplementary, not in the paper" in block and "<b>Fig. S" in block, fig
    # the runs shown beside Fig. 7 are supplementary figures in the S sequence (a letter after
    # the paper's number would read as a panel of the paper's figure)
    names = re.findall(r"<b>Fig\. (S\d+)\.", page)
    assert names == [f"S{k}" for k in range(1, len(names) + 1)]
    for fig in ("divergence_60N_perturbed", "contact_60N"):
        block = page.split(f'id="fig-{fig}"')[1].split("</figure>")[0]
        assert "<b>Fig. S" in block and "(beside Fig. 7)" in block
    # symbols typeset, as the paper prints them
    assert "&alpha;<sub>1</sub>" in page and "&mu;<sub>d</sub>" in page
    assert "v<sub>p</sub>" in page


@pytest.mark.parametrize("width", [390, 768, 1280])
def test_browser_layout_at_phone_tablet_and_desktop_widths(browser_page, out, width):
    b = browser_page
    b.call("Emulation.setDeviceMetricsOverride", width=width, height=900, deviceScaleFactor=1,
           mobile=width < 500)
    # wait_event finds an event already recorded: forget the load of the page before
    # (the fixture's, or the last width's), so that the one waited for is this navigation's
    b.events.clear()
    b.call("Page.navigate", url=(out / "report.html").resolve().as_uri())
    b.wait_event("Page.loadEventFired", timeout=120)
    b.drain(0.5)
    # the MP4s load their metadata after the load event (preload="metadata"): wait for them
    # (up to 20 s; a busy machine took longer than the half second above once), then look
    b.evaluate("Promise.race([new Promise(r => setTimeout(r, 20000)), Promise.all("
               "[...document.querySelectorAll('video')].map(v => v.readyState >= 1 ? 0 : "
               "new Promise(r => { v.addEventListener('loadedmetadata', r); "
               "v.addEventListener('error', r); })))]).then(() => 0)")
    r = json.loads(b.evaluate(
        "JSON.stringify({sw: document.documentElement.scrollWidth, iw: window.innerWidth,"
        " broken: [...document.images].filter(i => !i.complete || i.naturalWidth == 0).length,"
        " wide: [...document.querySelectorAll('img, video, figure')].filter("
        "e => e.getBoundingClientRect().right > window.innerWidth + 1).length,"
        " videos: [...document.querySelectorAll('video')].map(v => v.readyState)})"))
    assert r["sw"] <= r["iw"], r  # no horizontal scrolling of the page: tables scroll inside
    assert r["broken"] == 0 and r["wide"] == 0, r
    assert all(s >= 1 for s in r["videos"]), r  # the MP4s load their metadata
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    png = b.screenshot()
    (SCREENSHOTS / f"report-{width}px.png").write_bytes(png)
    with Image.open(io.BytesIO(png)) as im:
        assert im.size[0] == width


def test_browser_print_keeps_figures_with_their_captions(browser_page, out):
    b = browser_page
    b.call("Emulation.setEmulatedMedia", media="print")
    try:
        r = json.loads(b.evaluate(
            "JSON.stringify([...document.querySelectorAll('figure')].map("
            "f => getComputedStyle(f).breakInside))"))
        assert r and all(x == "avoid" for x in r), r
    finally:
        b.call("Emulation.setEmulatedMedia", media="")


def test_the_report_refuses_a_column_it_cannot_report(tmp_path):
    """The report's Ziegler-paradox numbers (Eq. (29), the c^2 coefficient) need c1 > 0: an
    undamped column is refused before anything is written (it divided by zero)."""
    from reut import Chain, Column, ParameterError
    from reut.report import reproduce

    with pytest.raises(ParameterError, match="c1 = 0.0"):
        reproduce(tmp_path / "out", column=Column.preset("bigoni2020").replace(c1=0.0))
    chain = Chain(lengths=(0.1, 0.1), densities=(0.3, 0.3), stiffnesses=(0.5, 0.5),
                  viscosities=(0.01, 0.01))
    with pytest.raises(ParameterError, match="two-link column"):
        reproduce(tmp_path / "out", column=chain)
    assert not (tmp_path / "out").exists()


def test_closed_forms_are_shown_only_for_the_columns_they_hold_for():
    """The paper's closed forms hold for its symmetric column (equal bars and hinges, no
    point masses; the damped ones equal viscosities): for another column they are not shown
    (review: with l2 = 0.2 m, k2 = 0.8 N m/rad the report showed the rig's 8.34 N as the
    column's Eq. (22) value, beside its own 11.49 N). Every closed form shown agrees with the
    general solver, on the rig and on columns outside the family."""
    from reut import Column
    from reut.report import linear_numbers

    rig = Column.preset("bigoni2020")
    for col in (rig.replace(l2=0.2, k2=0.8), rig.replace(m_tip=0.05), rig.replace(c2=0.02),
                rig.replace(rho2=0.5)):
        entries = linear_numbers(col)
        shown = [e for e in entries if e.closed_form is not None]
        for e in shown:
            assert e.closed_form == pytest.approx(e.computed, rel=1e-8), (col, e.id)
        ids = {e.id for e in entries}
        assert "eq28_rig_flutter" not in ids
        assert ("eq22_rig_flutter" in ids) == (col.l1 == col.l2 and col.k1 == col.k2
                                               and col.rho1 == col.rho2 and col.m_tip == 0)
    assert len([e for e in linear_numbers(rig) if e.closed_form is not None]) >= 12


def test_the_verdict_says_when_the_column_is_not_the_papers():
    """A report of another column compares its numbers with the paper's rig: the verdict says
    the column is not the paper's and which parameters changed, so that "differs" does not
    read as a failure to reproduce the paper (review of a user's own column)."""
    from reut import Column
    from reut.report_html import _verdict_html

    verdict = {"printed_numbers_within": 0, "printed_numbers": 12, "comparisons": 20,
               "qualitative_agree": 3, "qualitative": 7, "differ": []}
    rig = Column.preset("bigoni2020").to_dict()
    own = {**rig, "l2": 0.2, "k2": 0.8}
    text = _verdict_html({"verdict": verdict, "column": {"parameters": own}}, [])
    assert "This column is not the paper's</b> (changed: l2, k2)" in text
    assert "not the paper's" not in _verdict_html(
        {"verdict": verdict, "column": {"parameters": rig}}, [])

"""The report's page: ``report.html`` and the notes beside it, for a reader of the journal.

:func:`render_html` turns the content of a run (``numbers.json``'s document, the numbers, the
figures and animations) into one page that a reader with the published article at hand can
follow: the published numbering throughout (Eq. (34), Fig. 8, App. B), a verdict that counts
numbers as numbers, a table of contents, the numbers with anchors to their figures, the
coverage of every figure, equation, table and appendix of the paper, the paper's figures
recomputed and the supplementary ones marked as such, the animations, the assumptions and
parameters, the notes and the provenance.

Self-contained: the figures are embedded as SVG (``data:`` URIs), the animations as MP4 with
controls where imageio-ffmpeg made one and as GIF otherwise; inline CSS, no script, and a
Content-Security-Policy that forbids loading anything else. Links open the files beside the
page (each figure's SVG full size and its data as CSV, ``numbers.json``, the notes) and the
article's DOI. The layout holds at 390 px and 768 px (tables scroll inside their box, figures
scale) and in print (figures kept with their captions).

:func:`write_notes` renders the package's notes on the dynamics (Markdown, with
markdown-it-py) into ``docs/dynamics.html`` beside the report.
"""

from __future__ import annotations

import base64
import html
import re
from importlib import resources
from pathlib import Path

__all__ = ["render_html", "write_notes", "typeset", "DOI"]

#: The article's DOI.
DOI = "10.1016/j.jmps.2019.103741"

_CSP = ("default-src 'none'; img-src data:; media-src data:; style-src 'unsafe-inline'")

_CSS = """
*{box-sizing:border-box}
body{font-family:DejaVu Sans,Arial,sans-serif;max-width:1100px;margin:1.5em auto;padding:0 1em;
color:#222;line-height:1.45;overflow-wrap:break-word}
h1{font-size:1.5em;line-height:1.25}h2{font-size:1.2em;border-bottom:1px solid #ccc;
padding-bottom:.2em;margin-top:2em}h3{font-size:1.05em}
a{color:#0b5394}
.scroll{overflow-x:auto;max-width:100%;-webkit-overflow-scrolling:touch;margin:.5em 0}
table{border-collapse:collapse;font-size:.85em;min-width:100%}
th,td{border:1px solid #ccc;padding:.25em .45em;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.num{text-align:right;font-family:DejaVu Sans Mono,monospace;
white-space:nowrap}
tr.bad td{background:#fde2e2}td.ok{color:#176317}td.no{color:#a01010;font-weight:bold}
td.st-reproduced,td.st-implemented{color:#176317}td.st-differs,td.st-not_produced{color:#a01010;
font-weight:bold}td.st-not_reproducible,td.st-not_covered{color:#666}
figure{margin:1.5em 0;padding:0;break-inside:avoid;page-break-inside:avoid}
figure img,figure video{max-width:100%;height:auto;border:1px solid #eee;display:block}
figcaption{font-size:.9em;color:#333;margin-top:.3em}
.files{font-family:DejaVu Sans Mono,monospace;font-size:.8em;color:#666}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.5em 1em}
.verdict{background:#eef6ee;border-left:4px solid #2f6f3f;padding:.6em 1em}
.verdict.some{background:#fff3e6;border-left-color:#d55e00}
.badge{display:inline-block;font-size:.75em;font-weight:bold;padding:.05em .45em;
border-radius:.3em;vertical-align:.1em;margin-right:.3em}
.badge.paper{background:#0072b2;color:#fff}.badge.supp{background:#e0e0e0;color:#333}
nav ul{padding-left:1.3em}code{font-size:.9em}td code{white-space:normal}
@media (max-width:600px){body{padding:0 .6em;margin:.8em auto}table{font-size:.78em}
h1{font-size:1.3em}}
@media print{body{max-width:none;margin:0;font-size:10pt}a{color:inherit}video{display:none}
.scroll{overflow:visible}table{font-size:8pt}h2{break-after:avoid;page-break-after:avoid}
figure img{max-height:22cm}nav{display:none}tr{break-inside:avoid}}
"""

# symbols typeset in the page's prose: Greek names and indices as in the paper
_GREEK = {"alpha": "&alpha;", "omega": "&omega;", "rho": "&rho;", "mu": "&mu;",
          "eps": "&epsilon;", "theta": "&theta;", "dtheta": "&Delta;&theta;",
          "lambda": "&lambda;", "Omega": "&Omega;"}
_GREEK_RE = re.compile(r"\b(dtheta|alpha|omega|Omega|rho|mu|eps|theta|lambda)(?:_?(\d+(?:_0)?|"
                       r"[sdij]|rel|bar)\b|\b)")
_LATIN_RE = re.compile(r"\b([cklm])([123])\b|\bv_(p|rel)\b|\bP_?(0|cr)\b|\bc_i\b|\bd_i\b")


def _sub(index: str) -> str:
    return "<sub>" + index.replace("_0", ",0").replace("_", ",") + "</sub>"


def typeset(text: str) -> str:
    """HTML-escape ``text`` and typeset its symbols: ``alpha1`` as alpha with subscript 1,
    ``mu_s``, ``v_p``, ``rho3``, ``k1``, ``P0``, ``eps`` and the like.

    Parameters
    ----------
    text : str
        Plain text (as the captions and tables are written).

    Returns
    -------
    str
        Escaped HTML.
    """
    if not isinstance(text, str):
        from ._checks import _brief
        from .errors import ParameterError

        raise ParameterError(f"text = {_brief(text)} is not a str; allowed: plain text")
    out = html.escape(text)

    def greek(m):
        name, idx = m.group(1), m.group(2)
        return _GREEK[name] + (_sub(idx) if idx else "")

    def latin(m):
        whole = m.group(0)
        if m.group(1):
            return m.group(1) + _sub(m.group(2))
        if m.group(3):
            return "v" + _sub(m.group(3))
        if m.group(4):
            return "P" + _sub(m.group(4))
        return whole[0] + _sub("i")

    out = _GREEK_RE.sub(greek, out)
    out = out.replace("+-", "&plusmn;").replace("-+", "&mp;").replace(" -&gt; ", " &rarr; ")
    out = out.replace("&gt;=", "&ge;").replace("&lt;=", "&le;")
    return _LATIN_RE.sub(latin, out)


def _data_uri(path: Path) -> str:
    mime = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml",
            ".mp4": "video/mp4"}[path.suffix]
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _fmt(v) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, float):
        return f"{v:.6g}"
    return html.escape(str(v))


def _scroll(table: str) -> str:
    return f'<div class="scroll">{table}</div>'


def write_notes(folder: Path) -> list[Path]:
    """Render the package's notes (``reut/notes/*.md``) to HTML pages in ``folder``.

    Parameters
    ----------
    folder : Path or str
        Created if missing.

    Returns
    -------
    list of Path
        The pages written.
    """
    from markdown_it import MarkdownIt

    from ._io import write_atomic

    if not isinstance(folder, str | Path) or isinstance(folder, str) and not folder:
        from ._checks import _brief
        from .errors import ParameterError

        raise ParameterError(f"folder = {_brief(folder)} is not a path; allowed: a folder, as "
                             "a Path or a str")
    folder = Path(folder)
    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a file of that name, no permission
        from .errors import ParameterError

        raise ParameterError(f"folder = {str(folder)!r} cannot be made: {exc.strerror}; "
                             "allowed: a writable folder") from None
    written = []
    for src in sorted(resources.files("reut").joinpath("notes").iterdir(),
                      key=lambda p: p.name):
        if not src.name.endswith(".md"):
            continue
        text = src.read_text(encoding="utf-8")
        title = next((ln.lstrip("# ").strip() for ln in text.splitlines()
                      if ln.startswith("# ")), src.name)
        body = md.render(text)
        page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">'
                '<meta name="viewport" content="width=device-width, initial-scale=1">'
                f"<title>{html.escape(title)}</title><style>{_CSS}"
                "pre{overflow-x:auto;background:#f6f6f6;padding:.5em}</style></head><body>"
                '<p><a href="../report.html">&larr; the report</a></p>'
                f'<div class="scroll">{body}</div></body></html>\n')
        out = folder / (src.name[:-3] + ".html")
        write_atomic(out, page)
        written.append(out)
    return written


#: The report's figure that shows each number (by id prefix), for the anchors of the table.
#: The upper end of Eq. (23)'s interval (4.658 k/l, the massless blade's divergence) is drawn
#: by no figure (review: its row linked to the paradox's, which shows the lower end).
_NUMBER_FIGURE = (("eq23_flutter_lower", "ziegler_paradox"), ("eq23_", None),
                  ("eq29_", "ziegler_paradox"),
                  ("eq22_", "loci_undamped"), ("eq28_", "loci_damped"),
                  ("eq34_", "fig8_thresholds"), ("quasistatic_", "loci_undamped"),
                  ("experiment_", "fig8_thresholds"), ("loop_work_", "fig2_loop_work"),
                  ("sim_flutter_15N", "fig6_flutter_15N"),
                  ("sim_divergence_60N_paper_ic", "fig7_divergence_60N"),
                  ("sim_divergence_60N", "divergence_60N_perturbed"))


def _figure_of(entry_id: str, stems: set[str]) -> str | None:
    for prefix, stem in _NUMBER_FIGURE:
        if entry_id.startswith(prefix):
            return stem if stem in stems else None
    return None


def _names(figures) -> dict[str, str]:
    """The report's name of each figure: the paper's number, or S1, S2, ... in order for the
    supplementary ones (those shown beside a figure of the paper included: a letter after
    the paper's number would read as one of its panels)."""
    names = {f.stem: f"Fig. {f.paper}" for f in figures if f.paper is not None}
    # in the page's order: those shown beside the paper's figures come first, in part 3
    supplementary = [f for f in figures if f.paper is None and f.label.startswith("beside")]
    supplementary += [f for f in figures if f.paper is None and f not in supplementary]
    for k, f in enumerate(supplementary, 1):
        names[f.stem] = f"Fig. S{k}"
    return names


def _verdict_html(doc, entries) -> str:
    v = doc.get("verdict")
    if v is None:
        from .coverage import verdict

        v = verdict(entries)
    by_id = {e.id: e for e in entries}
    differ = [by_id[i] for i in v["differ"] if i in by_id]
    cls = "verdict some" if differ else "verdict"
    text = (f"<b>{v['printed_numbers_within']} of the {v['printed_numbers']} numbers printed in "
            "the paper</b> that the report recomputes agree to the printed precision "
            f"({v['comparisons']} comparisons: closed forms evaluated at the rig repeat values "
            f"of Eq. (34)); <b>{v['qualitative_agree']} of {v['qualitative']} outcomes stated in "
            "words</b> (signs, intervals, the simulated outcomes) agree.")
    if differ:
        text += " Differs: " + "; ".join(
            f'<a href="#n-{html.escape(e.id)}">{typeset(e.label)}, {typeset(e.quantity)}</a>'
            for e in differ) + " (explained in the notes)."
    from .report import _changed_parameters

    changed = _changed_parameters(doc)
    if changed:
        # another column's numbers against the paper's: "differs" then says it is another
        # column, not that the paper is not reproduced (review of a user's own column)
        text += (" <b>This column is not the paper's</b> (changed: "
                 + html.escape(", ".join(changed)) + "): the paper's numbers are those of "
                 "its own rig (App. B), shown for reference; where this column's differ, it is "
                 "by its parameters, not a failure to reproduce the paper.")
    return f'<p class="{cls}" id="verdict">{text}</p>'


def _assumptions(doc) -> list[tuple[str, str, str]]:
    """(quantity, value, note) rows of the assumptions and parameters table."""
    from .column import PARAMETERS

    p = doc["column"]["parameters"]
    rows = []
    for name, v in p.items():
        if v is None:
            continue
        spec = PARAMETERS.get(name)
        unit = spec.unit if spec is not None else ""
        what = spec.doc if spec is not None else ""
        rows.append((name, f"{v:g} {unit}".strip(), what))
    rows += [
        ("units of k and c", "N m/rad and N m s/rad",
         "rotational stiffness and viscosity of the hinges; App. B prints k = 0.531 Nm and "
         "c = 0.012 Ns, read as N m/rad and N m s/rad (k1 = k2 and c1 = c2, Fig. 13)"),
        ("eps", f"{p.get('eps', 0.04):g} (relative)",
         "width of the regularisation of Coulomb's law, Eq. (32), read relative to the "
         "cylinder's speed: the law is smooth for |v_rel| < eps v_p (the paper does not say "
         "which reading it uses)"),
        ("mu_s, mu_d", f"{p.get('mu_d', 0.71):g}",
         "friction coefficients: the paper takes mu_s = mu_d (its regularised law); measured "
         "0.71 +- 0.15, decreasing with the normal force (App. B)"),
        ("normal force", "R = P0 / mu_d", "the friction load P0 of each run is transmitted in "
         "the straight configuration"),
        ("initial conditions", "as stated in each figure's caption",
         "Fig. 6: alpha1 = alpha2 = -0.2 rad at rest; Fig. 7: 0.2 rad at rest (and, beside "
         "it, a small perturbation along the unstable mode); Fig. 9: 0.01 rad at rest (the "
         "paper does not state the experiment's)"),
        ("integrator", "Dormand-Prince 5(4) (dopri5), rtol 1e-8, atol 1e-10",
         "the report's runs; output every 2.5 ms; reut simulate's default for the friction "
         "load is rodas5p"),
        ("outcome classification", "over the second half of each run",
         "limit cycle: the amplitude steady to 1 %; off_blade: the contact reaches a blade end"),
        ("within precision", "half a unit of the last printed digit",
         "5.55 N is matched by 5.545 to 5.555 N"),
    ]
    return rows


def render_html(doc, entries, figures, anims, out: Path, skipped) -> str:
    """The self-contained report page (deterministic for deterministic inputs).

    Parameters
    ----------
    doc : dict
        The ``numbers.json`` document (:func:`reut.report.numbers_document`).
    entries : list of Entry
        The numbers, in table order.
    figures : list
        Figures written, each with ``stem``, ``title``, ``caption``, ``label`` and ``paper``.
    anims : list of tuple
        ``(stem, title, info)`` of each animation.
    out : Path
        The output folder holding ``figures/`` and ``animations/``.
    skipped : list of str
        What could not be produced, and why.

    Returns
    -------
    str
        The HTML page.
    """
    from .column import PARAMETERS
    from .coverage import coverage
    from .report import PAPER, _is_the_rig, _simulation_notes

    e = html.escape
    names = _names(figures)
    stems = set(names)
    params = doc["column"]["parameters"]
    ptxt = ", ".join(f"{k} = {v:g} {PARAMETERS[k].unit}" for k, v in params.items()
                     if v is not None)
    toc = [("verdict", "Verdict"), ("numbers", "1. Numbers"),
           ("coverage", "2. The paper, item by item"),
           ("figures", "3. The paper's figures, recomputed"),
           ("supplementary", "4. Supplementary figures (not in the paper)"),
           ("animations", "5. Animations"), ("assumptions", "6. Assumptions and parameters"),
           ("notes", "7. Notes"), ("provenance", "8. Provenance and files")]
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>reut reproduce: Bigoni &amp; Misseroni (2020), the Reut column</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>The Reut column, reproduced</h1>",
        f"<p>Every number and every theoretical and simulated figure of "
        f"<em>{e(PAPER.split(', doi:')[0])}</em> "
        f'(<a href="https://doi.org/{DOI}">doi:{DOI}</a>), recomputed by '
        "<code>reut reproduce</code>. Equations, figures, sections and appendices are cited "
        "with the article's numbering. All quantities SI; loads in newtons, P &gt; 0 "
        f"compressive; k/l = k<sub>1</sub>/l<sub>1</sub> = {params['k1'] / params['l1']:.4g} "
        "N. Notation: &omega;<sub>1</sub>, &omega;<sub>2</sub> are the angular velocities "
        "d&alpha;<sub>1</sub>/dt, d&alpha;<sub>2</sub>/dt of the simulations [rad/s]; the "
        "article's &omega; of Eq. (24), its eigenvalue &omega; = &minus;i&Omega;, is written "
        "s here (&alpha; &prop; e<sup>st</sup>).</p>",
        f"<p>Column: preset <code>{e(str(doc['column']['preset']))}</code>"
        f"{' (the rig of App. B)' if _is_the_rig(doc) else ', modified'}: {typeset(ptxt)}.</p>",
        _verdict_html(doc, entries),
        "<nav><b>Contents</b><ul>"
        + "".join(f'<li><a href="#{a}">{e(t)}</a></li>' for a, t in toc[1:]) + "</ul></nav>",
    ]

    # 1. numbers
    rows = []
    for en in entries:
        d = en.to_dict()
        rd = "&ndash;" if d["rel_diff"] is None else f"{d['rel_diff']:+.2e}"
        fig = _figure_of(d["id"], stems)
        shown = f'<a href="#fig-{e(fig)}">{e(names[fig])}</a>' if fig else "&ndash;"
        ok = d["within"]
        rows.append(
            f'<tr class="{"ok" if ok else "bad"}" id="n-{e(d["id"])}"><td>{e(d["label"])}</td>'
            f"<td>{typeset(d['quantity'])}</td><td>{e(d['unit'])}</td>"
            f'<td class="num">{e(d["paper_text"])}</td>'
            f'<td class="num" title="{e(d["method"])}">{_fmt(d["computed"])}</td>'
            f'<td class="num">{_fmt(d["closed_form"])}</td><td class="num">{rd}</td>'
            f'<td class="{"ok" if ok else "no"}">{"yes" if ok else "NO"}</td>'
            f"<td>{shown}</td></tr>")
    parts += [
        '<h2 id="numbers">1. Numbers</h2>',
        _scroll("<table><thead><tr><th>paper</th><th>quantity</th><th>unit</th>"
                "<th>printed</th><th>computed by reut</th><th>closed form (reut.formulas)</th>"
                "<th>relative difference</th><th>within precision</th><th>figure</th></tr>"
                "</thead><tbody>" + "\n".join(rows) + "</tbody></table>"),
        "<p>Computed values come from the general solvers (critical_loads, ziegler_paradox, "
        "quasistatic_loads, simulate) except the rows of Eq. (22) and Eq. (28), which "
        "evaluate those closed forms; hover a computed value for its method. Every number "
        "is also in <a href=\"numbers.json\">numbers.json</a>.</p>",
    ]
    sims = doc.get("simulations") or {}
    if sims:
        srows = []
        for key, r in sims.items():
            srows.append(
                f"<tr><td>{e(key)}</td><td>{e(r['label'])}</td><td class=\"num\">{r['P0']:g}"
                f"</td><td class=\"num\">{e(str(r['alpha0']))}</td>"
                f"<td class=\"num\">{e(str(r['omega0']))}</td><td>{e(r['outcome'])}</td>"
                + "".join(f'<td class="num">{_fmt(r[k])}</td>' for k in (
                    "amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y", "period",
                    "off_blade_time", "stick_fraction")) + "</tr>")
        parts += ["<h3>Simulations</h3>", _scroll(
            "<table><thead><tr><th>run</th><th>paper</th><th>P<sub>0</sub> [N]</th>"
            "<th>&alpha;<sub>0</sub> [rad]</th><th>&omega;<sub>0</sub> [rad/s]</th>"
            "<th>outcome</th>"
            "<th>amplitude &alpha;<sub>1</sub> [rad]</th>"
            "<th>amplitude &alpha;<sub>2</sub> [rad]</th><th>amplitude head y [m]</th>"
            "<th>period [s]</th><th>off blade at [s]</th><th>stick fraction [-]</th></tr>"
            "</thead><tbody>" + "".join(srows) + "</tbody></table>")]
    cou = doc.get("exact_coulomb")
    if cou:
        from .report import STATIC_EXCESS, STATIC_HYPOTHESIS

        crow = []
        for r in cou["runs"].values():
            crow.append(
                f"<tr><td>{e(r['case'])}</td><td class=\"num\">{r['P0']:g}</td>"
                f"<td class=\"num\">{r['mu_s']:g}</td><td>{e(r['outcome'])}</td>"
                + "".join(f'<td class="num">{_fmt(r[k])}</td>' for k in (
                    "amplitude_alpha1", "period", "off_blade_time", "stick_fraction",
                    "switches", "friction_load_mean", "friction_load_median")) + "</tr>")
        parts += [
            '<h3 id="exact-coulomb">Supplementary: exact Coulomb friction</h3>'
            + "<p>" + typeset(
                "The paper regularises Coulomb's law (Eq. (32), eps = 0.04, mu_s = mu_d). The "
                "same runs with exact Coulomb friction (true stick, reut.stickslip), with "
                f"mu_s = mu_d and with mu_s = mu_d + {STATIC_EXCESS:g} (an assumption: the "
                "paper measures no static coefficient; 0.15 is the half-width of the range of "
                "the measured one over the normal loads, App. B); stick: the fraction of the "
                "run's time with the contact stuck to the cylinder.") + "</p>",
            _scroll("<table><thead><tr><th>run</th><th>P<sub>0</sub> [N]</th>"
                    "<th>&mu;<sub>s</sub> [-]</th><th>outcome</th>"
                    "<th>amplitude &alpha;<sub>1</sub> [rad]</th><th>period [s]</th>"
                    "<th>off blade at [s]</th><th>stick [-]</th><th>switches</th>"
                    "<th>mean P [N]</th><th>median P [N]</th></tr></thead><tbody>"
                    + "".join(crow) + "</tbody></table>")]
        if cou.get("threshold_mu_s") is not None:
            parts.append("<p>" + typeset(
                "From the paper's initial condition of Fig. 7 the 60 N column leaves the blade "
                f"under exact Coulomb friction once mu_s >= {cou['threshold_mu_s']:g} (mu_d = "
                f"{cou['mu_d']:g}): static friction above the kinetic one would give the "
                "paper's outcome, which the regularised model with mu_s = mu_d does not: "
                f"{STATIC_HYPOTHESIS} (Notes).") + "</p>")

    # 2. coverage
    crows = []
    for row in coverage(entries, figures):
        links = [f'<a href="#fig-{e(s)}">{e(names[s])}</a>' for s in row.figures if s in names]
        bad = {en.id for en in entries if not en.within}
        nums = sorted(row.numbers, key=lambda i: i not in bad)  # what differs first
        links += [f'<a href="#n-{e(i)}">{"differs" if i in bad else "number"} {k}</a>'
                  for k, i in enumerate(nums, 1)]
        anchor = "c-" + re.sub(r"[^a-z0-9]", "", row.item.lower())  # c-fig7, c-eq34, c-appb
        crows.append(
            f'<tr id="{anchor}">'
            f"<td>{e(row.item)}</td><td>{typeset(row.what)}</td>"
            f'<td class="st-{e(row.status)}">{e(row.status.replace("_", " "))}</td>'
            f"<td>{' '.join(links) or '&ndash;'}</td><td><code>{e(row.where)}</code></td>"
            f"<td>{typeset(row.reason)}</td></tr>")
    parts += [
        '<h2 id="coverage">2. The paper, item by item</h2>',
        "<p>Every figure, equation, table and appendix of the article and what the report "
        "does with it: <em>reproduced</em> (recomputed here: a figure redrawn, a number "
        "compared), <em>implemented</em> (in reut's code and its tests, shown by no figure "
        "of its own), <em>differs</em> (recomputed, with a different result: the reason is "
        "given), <em>not reproducible</em> (photographs, sketches of the apparatus), "
        "<em>not covered</em> (reut does "
        "not compute it: the reason is given).</p>",
        _scroll("<table><thead><tr><th>item</th><th>what</th><th>status</th><th>in this "
                "report</th><th>in reut</th><th>reason or note</th></tr></thead><tbody>"
                + "\n".join(crows) + "</tbody></table>"),
    ]

    # 3./4. figures
    def figure_html(f) -> str:
        svg = out / "figures" / f"{f.stem}.svg"
        badge = ('<span class="badge paper">the paper\'s figure</span>' if f.paper is not None
                 else '<span class="badge supp">supplementary, not in the paper</span>')
        return (
            f'<figure id="fig-{e(f.stem)}"><a href="figures/{e(f.stem)}.svg">'
            f'<img src="{_data_uri(svg)}" alt="{e(f.title)}" '
            f'data-file="figures/{e(f.stem)}.svg"></a>'
            f"<figcaption>{badge}<b>{e(names[f.stem])}. {typeset(f.title)}</b> "
            f"({e(f.label)}). {typeset(f.caption)}<br><span class=\"files\">"
            f'<a href="figures/{e(f.stem)}.svg">SVG, full size</a> &middot; '
            f'<a href="figures/{e(f.stem)}.png">PNG</a> &middot; '
            f'<a href="figures/{e(f.stem)}.csv">data (CSV)</a></span></figcaption></figure>')

    paper_figs = [f for f in figures if f.paper is not None or f.label.startswith("beside")]
    supp = [f for f in figures if f not in paper_figs]
    parts.append('<h2 id="figures">3. The paper\'s figures, recomputed</h2>')
    parts.append("<p>In the article's order; beside Fig. 7, the run and the evidence that "
                 "explain the difference (supplementary). Figures 1, 3, 4, 5, 10, 11, 12 and 13 "
                 "are photographs, sketches or measured records (part 2 above).</p>")
    parts += [figure_html(f) for f in sorted(paper_figs, key=lambda f: (
        f.paper if f.paper is not None else 7, f.paper is None))]
    parts.append('<h2 id="supplementary">4. Supplementary figures (not in the paper)</h2>')
    parts.append("<p>What the article's equations imply and it does not draw: the eigenvalue "
                 "loci, the stability chart, the Ziegler paradox, the friction force, sweeps "
                 "and branches of limit cycles.</p>")
    parts += [figure_html(f) for f in supp]

    # 5. animations
    parts.append('<h2 id="animations">5. Animations</h2>')
    if not anims:
        parts.append("<p>No animations (see the notes below).</p>")
    for stem, title, info in anims:
        gif = out / "animations" / f"{stem}.gif"
        mp4 = out / "animations" / f"{stem}.mp4"
        files = f'<a href="animations/{e(stem)}.gif">GIF</a>'
        if mp4.exists():
            files += f' &middot; <a href="animations/{e(stem)}.mp4">MP4</a>'
            media = (f'<video controls preload="metadata" src="{_data_uri(mp4)}" '
                     f'data-file="animations/{e(stem)}.mp4" aria-label="{e(title)}">'
                     "</video>")
        else:
            media = (f'<img src="{_data_uri(gif)}" alt="{e(title)}" '
                     f'data-file="animations/{e(stem)}.gif">')
        parts.append(
            f'<figure id="anim-{e(stem)}">{media}<figcaption><b>{typeset(title)}</b>: '
            f"{e(info)}; running time stamp top left.<br>"
            f'<span class="files">{files}</span></figcaption></figure>')

    # 6. assumptions
    arows = "".join(f"<tr><td>{typeset(q)}</td><td>{typeset(v)}</td><td>{typeset(n)}</td></tr>"
                    for q, v, n in _assumptions(doc))
    parts += ['<h2 id="assumptions">6. Assumptions and parameters</h2>',
              _scroll("<table><thead><tr><th>quantity</th><th>value</th><th>meaning and "
                      "source</th></tr></thead><tbody>" + arows + "</tbody></table>")]

    # 7. notes
    parts.append('<h2 id="notes">7. Notes</h2><ul>')
    for s in skipped:
        parts.append(f"<li>Not produced: {e(s)}</li>")
    for en in entries:
        if not en.within:
            parts.append(f"<li>Outside precision: {e(en.label)} {typeset(en.quantity)}: paper "
                         f"{e(en.paper_text)}, computed {_fmt(en.to_dict()['computed'])}.</li>")
    parts.append(
        "<li>Eq. (22) and Eq. (28) print no number of their own; they are compared with the "
        "values of Eq. (34) they produce at the rig.</li>")
    parts.extend(f"<li>{typeset(n)}</li>" for n in _simulation_notes(doc))
    parts.append('<li>The notes on the dynamics (the equations of motion, the friction law, '
                 'the 60 N margin, convergence): <a href="docs/dynamics.html">'
                 "docs/dynamics.html</a>.</li></ul>")

    # 8. provenance
    prov = doc.get("provenance") or {}
    prow = []
    for key in ("reut_version", "git_commit", "date_utc", "command", "python"):
        if key in prov:
            prow.append(f"<tr><td>{e(key)}</td><td><code>{_fmt(prov[key])}</code></td></tr>")
    if "machine" in prov:
        m = prov["machine"]
        prow.append(f"<tr><td>machine</td><td><code>{e(str(m.get('platform')))}, "
                    f"{e(str(m.get('processor')))}, {_fmt(m.get('cpus'))} CPUs</code></td></tr>")
    if "libraries" in prov:
        libs = ", ".join(f"{k} {v}" for k, v in prov["libraries"].items() if v)
        prow.append(f"<tr><td>libraries</td><td><code>{e(libs)}</code></td></tr>")
    parts += [
        '<h2 id="provenance">8. Provenance and files</h2>',
        _scroll("<table><tbody>" + "".join(prow) + "</tbody></table>"),
        '<p>Files beside this page: <a href="numbers.json">numbers.json</a> (every number, '
        "the coverage and this provenance, its only key that changes between runs); "
        "<code>figures/</code>: each figure as SVG, PNG and its data as CSV; "
        "<code>animations/</code>; <a href=\"docs/dynamics.html\">docs/dynamics.html</a>.</p>",
        "</body></html>",
    ]
    return "\n".join(parts) + "\n"

"""The paper as data: its numbering (reut/data/numbering.tsv) and the coverage of every item
(reut/data/coverage.tsv), and no source label anywhere a reader looks."""

from __future__ import annotations

import importlib
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

from reut import coverage as cov
from reut.errors import ParameterError

ROOT = Path(__file__).resolve().parents[1]


def test_numbering_is_the_compiled_numbering():
    n = cov.numbering()
    # the anchors of the published article (numbering.tsv, from the compiled source)
    assert cov.cite("intervallaz") == "Eq. (34)" and cov.cite("risultati1") == "Fig. 8"
    assert cov.cite("catzone") == "Eq. (33)" and cov.cite("tzioo") == "Eq. (32)"
    assert cov.cite("externalpower") == "Table 1" and cov.cite("appendixb") == "App. B"
    assert cov.cite("lo_chiamavano_reut") == "Fig. 2" and cov.cite("fig_schema") == "Fig. 13"
    figures = sorted(int(v.split()[1]) for v in n.values() if v.startswith("Fig."))
    assert figures == list(range(1, 14))
    with pytest.raises(ParameterError, match="no label 'nope'"):
        cov.cite("nope")


def test_coverage_lists_every_item_once_in_the_papers_order():
    rows = cov.coverage_table()
    items = [r.item for r in rows]
    assert items == ([f"Fig. {k}" for k in range(1, 14)] + [f"Eq. ({k})" for k in range(1, 50)]
                     + ["Table 1", "App. A", "App. B"])
    for r in rows:
        assert r.status in cov.STATUSES and r.what, r
        if r.status in ("not_reproducible", "not_covered"):
            assert r.reason, r  # why, always
    # every labelled item of the numbering is covered
    assert set(cov.numbering().values()) <= set(items)


def test_coverage_names_functions_that_exist():
    """Each ``module.name`` the table gives as where reut does it is a real attribute."""
    missing = []
    for r in cov.coverage_table():
        for mod, name in re.findall(r"\b(_?[a-z_]+)\.([A-Za-z_][A-Za-z_0-9]*)\b", r.where):
            if mod in ("e", "tests", "numbers", "animations") or name in ("py", "toml", "gif"):
                continue
            try:
                module = importlib.import_module(f"reut.{mod}")
            except ModuleNotFoundError:
                missing.append((r.item, f"{mod}.{name}"))
                continue
            if not hasattr(module, name):
                missing.append((r.item, f"{mod}.{name}"))
    assert missing == []


def _entry(id_, label, within, numeric=True, text="1.0"):
    return SimpleNamespace(id=id_, label=label, within=within, numeric=numeric,
                           paper_text=text, unit="N", quantity=f"q {id_}",
                           to_dict=lambda: {"computed": 2.0})


def test_a_run_marks_what_differs_and_what_was_not_made():
    entries = [_entry("a", "Eq. (34)", True), _entry("b", "Fig. 7", False, numeric=False)]
    figures = [SimpleNamespace(stem="fig8", label="Fig. 8, Eq. (34)", paper=8),
               SimpleNamespace(stem="s1", label="Sect. 2.1, Eqs. (19), (21), (22)", paper=None)]
    rows = {r.item: r for r in cov.coverage(entries, figures)}
    assert rows["Eq. (34)"].status == "reproduced" and rows["Eq. (34)"].numbers == ("a",)
    assert rows["Eq. (34)"].figures == ("fig8",)
    assert rows["Eq. (21)"].figures == ("s1",)
    assert rows["Fig. 7"].status == "differs" and "the paper 1.0, reut 2.0" in rows["Fig. 7"].reason
    assert rows["Fig. 6"].status == "not_produced"  # the run made no Fig. 6
    assert rows["Fig. 8"].figures == ("fig8",)


def test_verdict_counts_distinct_printed_values():
    entries = [_entry("a", "Eq. (34)", True, text="5.55"), _entry("b", "Eq. (28)", True,
                                                                   text="5.55"),
               _entry("c", "Eq. (23)", False, text="2.542"),
               _entry("d", "Fig. 2", True, numeric=False), _entry("e", "Fig. 7", False,
                                                                  numeric=False)]
    v = cov.verdict(entries)
    assert v == {"printed_numbers": 2, "printed_numbers_within": 1, "comparisons": 3,
                 "qualitative": 2, "qualitative_agree": 1, "differ": ["c", "e"]}


def test_no_source_label_in_the_code_the_docs_or_the_readme():
    """Users read the published numbering (Eq. (34), Fig. 8): a label of the LaTeX source
    (``intervallaz``, ``risultati1``) appears only in the numbering table itself and in
    the examples of :mod:`reut.coverage`, which maps it."""
    labels = [lab for lab in cov.numbering() if len(lab) > 4 or "_" in lab]
    pattern = re.compile(r"\b(" + "|".join(map(re.escape, labels)) + r")\b")
    files = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "src").rglob("*.py"),
             *(ROOT / "src").rglob("*.toml"), *(ROOT / "src").rglob("*.md"),
             *(ROOT / "benchmarks").glob("*.py")]
    hits = []
    for f in files:
        if f.name == "coverage.py":
            continue
        for k, line in enumerate(f.read_text().splitlines(), 1):
            m = pattern.search(line)
            if m:
                hits.append(f"{f.relative_to(ROOT)}:{k}: {m.group(0)}")
    assert hits == []

"""The paper item by item: its numbering, and what ``reut reproduce`` does with each item.

Two tables kept as data in the package (``reut/data``):

* ``numbering.tsv``: each ``\\label`` of the paper's LaTeX source and the number it compiles
  to (figures 1-13, equations 1-47, Table 1, Appendices A and B), so that every user-facing
  text cites the published numbering (Eq. (34), Fig. 8, App. B) and never a source label;
* ``coverage.tsv``: every figure, equation, table and appendix of the paper, what it states,
  where ``reut`` implements or recomputes it, and its status: ``reproduced`` (recomputed by
  the report, a figure redrawn or a number compared), ``implemented`` (in the code and
  tested, shown by no figure of its own), ``not_reproducible`` (a photograph, a sketch of
  the apparatus) or ``not_covered``, with the reason.

:func:`coverage` joins the second table with a run of the report: an item whose numbers
differ from the paper's becomes ``differs`` (with the computed and printed values), a figure
the run could not make is ``not_produced``, and each row names the report's figures and
numbers where the reader finds it. :func:`verdict` counts the numbers as numbers: distinct
printed values, not rows (a closed form evaluated at the rig repeats a value of Eq. (34)),
and qualitative outcomes apart.
"""

from __future__ import annotations

import csv
import functools
import re
from dataclasses import dataclass
from importlib import resources
from typing import Any

from ._checks import _brief
from .errors import ParameterError, UnknownKeyError

__all__ = ["numbering", "cite", "CoverageRow", "coverage_table", "coverage", "verdict"]

#: Statuses of :class:`CoverageRow`.
STATUSES = ("reproduced", "implemented", "differs", "not_produced", "not_reproducible",
            "not_covered")


def _table(name: str) -> list[dict[str, str]]:
    text = resources.files("reut").joinpath("data", name).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


@functools.cache
def numbering() -> dict[str, str]:
    """The paper's source labels and the numbers they print as.

    Returns
    -------
    dict of str to str
        Label to citation, e.g. ``"intervallaz" -> "Eq. (34)"``, ``"risultati1" -> "Fig. 8"``,
        ``"externalpower" -> "Table 1"``, ``"appendixb" -> "App. B"``.
    """
    forms = {"figure": "Fig. {}", "equation": "Eq. ({})", "table": "Table {}",
             "appendix": "App. {}"}
    return {row["label"]: forms[row["kind"]].format(row["number"])
            for row in _table("numbering.tsv")}


def cite(label: str) -> str:
    """The published citation of a source label.

    Parameters
    ----------
    label : str
        A ``\\label`` of the LaTeX source, e.g. ``"catzone"``.

    Returns
    -------
    str
        E.g. ``"Eq. (33)"``.

    Raises
    ------
    UnknownKeyError
        If the source has no such label (a ParameterError and a KeyError).
    """
    table = numbering()
    if not isinstance(label, str) or label not in table:
        some = ", ".join(list(table)[:4])
        raise UnknownKeyError(f"the paper's source has no label {_brief(label)}; allowed: a "
                             f"label of reut.coverage.numbering(), e.g. {some}")
    return table[label]


@dataclass(frozen=True)
class CoverageRow:
    """One item of the paper and what ``reut`` does with it.

    Attributes
    ----------
    item : str
        ``"Fig. 8"``, ``"Eq. (34)"``, ``"Table 1"``, ``"App. B"``.
    kind : str
        ``figure``, ``equation``, ``table`` or ``appendix``.
    what : str
        What the item states or shows.
    status : str
        One of :data:`STATUSES`.
    where : str
        The functions of ``reut`` that implement or recompute it.
    reason : str
        Why it differs or is not reproduced; a note otherwise.
    figures : tuple of str
        Stems of the report's figures that show it.
    numbers : tuple of str
        Ids of the report's numbers that compare it.
    """

    item: str
    kind: str
    what: str
    status: str
    where: str
    reason: str
    figures: tuple[str, ...] = ()
    numbers: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"item": self.item, "kind": self.kind, "what": self.what,
                "status": self.status, "where": self.where, "reason": self.reason,
                "figures": list(self.figures), "numbers": list(self.numbers)}


def coverage_table() -> list[CoverageRow]:
    """The coverage of the paper as written in the package, before any run.

    Returns
    -------
    list of CoverageRow
        In the paper's order: figures, equations, the table, the appendices.
    """
    rows = []
    for r in _table("coverage.tsv"):
        if r["status"] not in STATUSES:
            raise ValueError(f"coverage.tsv: {r['item']}: unknown status {r['status']!r}")
        rows.append(CoverageRow(r["item"], r["kind"], r["what"], r["status"], r["where"],
                                r.get("reason") or ""))
    return rows


def _items_cited(text: str) -> set[str]:
    """The items of the paper a label cites: ``"Sect. 2.1, Eqs. (19), (21)"`` -> Eq. (19),
    Eq. (21); ``"Fig. 8, Eq. (34)"`` -> Fig. 8, Eq. (34); ``"App. B"`` -> App. B."""
    out = {f"Fig. {n}" for n in re.findall(r"Figs?\. (\d+)", text)}
    out |= {f"App. {x}" for x in re.findall(r"App(?:endix|\.) ([AB])", text)}
    for group in re.findall(r"Eqs?\. ((?:\(\d+\)(?:, | and )?)+)", text):
        out |= {f"Eq. ({n})" for n in re.findall(r"\((\d+)\)", group)}
    return out


def coverage(entries, figures, summary=None) -> list[CoverageRow]:
    """The coverage table joined with a run of the report.

    Parameters
    ----------
    entries : sequence of reut.report.Entry
        The run's numbers.
    figures : sequence
        The run's figures, each with ``stem``, ``label`` and ``paper`` (the paper's figure
        number it recomputes, None for a supplementary one).
    summary : dict, optional
        The simulations' summaries (unused but for the record: the entries carry the
        outcomes).

    Returns
    -------
    list of CoverageRow
        With ``figures`` and ``numbers`` filled in, and the status ``differs`` where a number
        of the item is outside the printed precision, ``not_produced`` where the run made no
        figure for an item that the report redraws.
    """
    del summary
    rows = []
    for row in coverage_table():
        figs = tuple(f.stem for f in figures
                     if f.paper is not None and f"Fig. {f.paper}" == row.item)
        figs += tuple(f.stem for f in figures if f.stem not in figs
                      and row.item in _items_cited(f.label))
        nums = tuple(e.id for e in entries if row.item in _items_cited(e.label))
        status, reason = row.status, row.reason
        bad = [e for e in entries if e.id in nums and not e.within]
        if bad:
            status = "differs"
            reason = "; ".join(
                f"{e.quantity}: the paper {e.paper_text}, reut {e.to_dict()['computed']}"
                for e in bad) + (f" ({reason})" if reason else "")
        elif (row.kind == "figure" and row.status == "reproduced"
              and not any(f.paper is not None and f"Fig. {f.paper}" == row.item
                          for f in figures)):
            status, reason = "not_produced", "not made in this run (see the notes)"
        rows.append(CoverageRow(row.item, row.kind, row.what, status, row.where, reason,
                                figs, nums))
    return rows


def verdict(entries) -> dict[str, Any]:
    """The counts of the report's banner: numbers as numbers, outcomes as outcomes.

    Parameters
    ----------
    entries : sequence of reut.report.Entry
        The run's numbers.

    Returns
    -------
    dict
        ``printed_numbers``: distinct values printed in the paper that the run recomputes
        (one value compared in several rows counts once), ``printed_numbers_within``: those
        within the printed precision in every row, ``comparisons``: the rows comparing a
        number, ``qualitative``: the outcomes stated in words (a sign, inside an interval,
        a limit cycle), ``qualitative_agree``: those the run reproduces, ``differ``: the ids
        of every row that does not agree.
    """
    from ._checks import items as _items

    fields = ("id", "numeric", "paper_text", "unit", "within")  # what is read of an Entry
    given, entries = entries, (None if isinstance(entries, dict) else _items(entries))
    if entries is None or any(not all(hasattr(e, f) for f in fields) for e in entries):
        raise ParameterError(f"entries = {_brief(given)}; allowed: a sequence of "
                             "reut.report.Entry (reut.report.linear_numbers)")
    groups: dict[tuple[str, str], list] = {}
    words = []
    for e in entries:
        if e.numeric:
            groups.setdefault((e.paper_text, e.unit), []).append(e)
        else:
            words.append(e)
    return {
        "printed_numbers": len(groups),
        "printed_numbers_within": sum(all(e.within for e in g) for g in groups.values()),
        "comparisons": sum(len(g) for g in groups.values()),
        "qualitative": len(words),
        "qualitative_agree": sum(e.within for e in words),
        "differ": [e.id for e in entries if not e.within],
    }

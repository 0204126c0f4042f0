"""The benchmarks' own C reference (benchmarks/c/dopri_ref.c) builds, runs and matches reut.

The C program is the speed yardstick of ``benchmarks/bench_simulate.py``; the ratio it reports
is only meaningful if the C code integrates the same problem with the same step control as
reut's ``dopri5``. Checked here on short runs (one that ends at ``t_end``, one that leaves the
blade), where a C compiler exists.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from reut import Column, FrictionReut, simulate

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "c_reference.py"
_spec = importlib.util.spec_from_file_location("_bench_c_reference", _PATH)
c_reference = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = c_reference  # dataclasses look their module up there
_spec.loader.exec_module(c_reference)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    if c_reference.find_compiler() is None:
        pytest.skip("no C compiler ($CC, cc, gcc, clang): the C reference cannot be built")
    out = c_reference.build(tmp_path_factory.mktemp("dopri_ref"), Column.preset("bigoni2020"))
    assert not isinstance(out, str), out
    return out


@pytest.mark.parametrize(
    ("P0", "alpha0", "t_end", "status"),
    [(15.0, (-0.2, -0.2), 1.0, "completed"),  # the benchmark's problem, first second
     (100.0, (0.2, 0.2), 1.0, "off_blade")],  # the contact leaves the blade at about 0.37 s
)
def test_c_reference_is_reuts_run(built, P0, alpha0, t_end, status):
    c = c_reference.run(built, 1, P0, 1e-8, 1e-10, t_end, alpha0)
    assert not isinstance(c, str), c
    assert c["status"] == status
    tr = simulate(Column.preset("bigoni2020"), FrictionReut(P0=P0), alpha0, t_end=t_end,
                  rtol=1e-8, atol=1e-10, method="dopri5")
    reut = {"final_state": list(tr.final_state), "final_time": tr.final_time,
            "n_steps": tr.n_steps}
    same, how = c_reference.same_run(reut, c)
    assert same, how
    assert (tr.outcome == "off_blade") == (status == "off_blade")
    assert c["seconds"] > 0 and c["n_rhs"] > 6 * c["n_steps"]


def test_no_compiler_is_a_reason_not_an_error(monkeypatch, tmp_path):
    monkeypatch.setattr(c_reference, "find_compiler", lambda: None)
    out = c_reference.build(tmp_path, Column.preset("bigoni2020"))
    assert isinstance(out, str) and "no C compiler" in out
    assert list(tmp_path.iterdir()) == []


def test_failed_build_is_a_reason(monkeypatch, tmp_path):
    false = c_reference.shutil.which("false")
    if false is None:
        pytest.skip("no 'false' program to stand in for a broken compiler")
    monkeypatch.setattr(c_reference, "find_compiler", lambda: false)
    out = c_reference.build(tmp_path, Column.preset("bigoni2020"))
    assert isinstance(out, str) and "failed" in out

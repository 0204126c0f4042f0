"""Regression tests for the red-team pass of issue 12 (hostile input, extreme parameters,
interruptions): each example of the issue, in the issue's order of classes 3 to 8.

Classes 1 (the batched stability map) and 2 (``identify decay``) have their own files,
``test_stability_robust.py`` and ``test_identify_robust.py``.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import reut
from reut import Column, FrictionReut, ParameterError, Reut, simulate
from reut.cli import main

REUT = [sys.executable, "-m", "reut.cli"]


def one_line_error(capsys, argv, code=2) -> str:
    assert main(argv) == code
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "internal error" not in err and "Traceback" not in err
    return err


# -- 3. configuration files --------------------------------------------------------------------
@pytest.mark.parametrize("content, message", [
    (b"\xff\xfe\x00binary", "is not UTF-8 text"),
    (b"parameters = 5\n", "is not a table"),
    (b'parameters = "k1"\n', "is not a table"),
    (b"[[parameters]]\nk1 = 1\n", "is not a table"),
    (b"parameters = [1, 2]\n", "is not a table"),
    (b"[parameters]\nk1 = 1" + b"0" * 5000 + b"\n", "an integer has more than 4300 digits"),
    (b"[parameters]\nk1 = " + b"[" * 3000 + b"]" * 3000 + b"\n", "nests arrays or tables"),
])
def test_bad_config_files_are_one_line(tmp_path, capsys, content, message):
    path = tmp_path / "c.toml"
    path.write_bytes(content)
    assert message in one_line_error(capsys, ["critical", "--config", str(path)])


@pytest.mark.parametrize("path, message", [("", "is empty"),
                                           ("/dev/zero", "not a regular file")])
def test_config_empty_name_and_devices(capsys, path, message):
    assert message in one_line_error(capsys, ["critical", "--config", path])


def test_config_larger_than_the_limit(tmp_path, capsys):
    path = tmp_path / "big.toml"
    path.write_bytes(b"# " + b"x" * (2 << 20) + b"\n")
    assert "larger than" in one_line_error(capsys, ["critical", "--config", str(path)])


def test_from_toml_of_none_names_the_type():
    with pytest.raises(ParameterError, match="is not a file name"):
        Column.from_toml(None)


# -- 4. valid parameters that once gave internal errors ----------------------------------------
def test_extreme_column_gives_a_reason_not_an_internal_error(capsys):
    """`reut critical --set rho1=1e15 --set l1=1e15 --set k1=1e-15` (issue 12, class 4): M
    and K are too ill-conditioned (cond 1e62, 2e15) for double precision, a numerical failure
    that says so (a stiff second hinge, k2 = 1e15, once gave a buckling load off by 20 %)."""
    err = one_line_error(capsys, ["critical", "--set", "rho1=1e15", "--set", "l1=1e15",
                                  "--set", "k1=1e-15"], code=1)
    assert "numerical failure" in err and "cond(M)" in err
    err = one_line_error(capsys, ["critical", "--load", "dead", "--set", "k2=1e15"], code=1)
    assert "cond(K)" in err


def test_tiny_but_well_conditioned_column_prints_its_loads(capsys):
    """Stiffnesses of 1e-15 N m/rad: loads of about 1e-15 N, printed with their exponent."""
    assert main(["critical", "--load", "dead", "--set", "k1=1e-15", "--set", "k2=1e-15"]) == 0
    out = capsys.readouterr().out
    assert "e-15" in out and "0.000000  stable" not in out


def test_random_extreme_columns_give_results_or_reasons():
    """Four parameters at a time at 1e-15, 1e15 or 1e+-3 times the rig's: critical loads and
    the paradox give a result or a named failure, never a raw exception."""
    rng = np.random.default_rng(12)
    base = Column.preset("bigoni2020")
    names = ["rho1", "l1", "k1", "c1", "k2", "l2", "rho2", "c2"]
    for _ in range(60):
        picks = rng.choice(names, 4, replace=False)
        col = base.replace(**{str(n): float(10.0 ** rng.choice([-15, 15, -3, 3]))
                              for n in picks})
        for call, kw in ((reut.critical_loads, {}),
                         (reut.ziegler_paradox, {"c": [col.c1 or 0.01]})):
            try:
                call(col, "reut", **kw)
            except (ParameterError, reut.ConvergenceError):
                pass


# -- 5. outcome of short runs ------------------------------------------------------------------
def test_short_run_is_transient_not_at_rest():
    """`simulate --load reut --P0 10 --alpha0 0.01 0 --t-end 1e-3` once said "at rest"."""
    tr = simulate(Column.preset("bigoni2020"), Reut(10.0), (0.01, 0.0), t_end=1e-3)
    assert tr.outcome == "transient"
    assert "slowest natural period" in tr.message


def test_long_decay_is_still_at_rest():
    tr = simulate(Column.preset("bigoni2020"), Reut(3.0), (0.01, 0.0), t_end=60.0)
    assert tr.outcome == "decay"


# -- 6. interruptions --------------------------------------------------------------------------
def test_t_end_beyond_reach_is_refused_up_front(capsys):
    t = time.perf_counter()
    err = one_line_error(capsys, ["simulate", "--load", "reut", "--P0", "10", "--alpha0",
                                  "0.01", "0", "--t-end", "1e9"])
    assert "cannot be reached in max_steps" in err and time.perf_counter() - t < 5


def _default_sigint() -> None:
    """Ctrl-C's default disposition in a child process: a shell starts background jobs with
    SIGINT ignored, and Python then installs no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def foreground_sigint():
    """Ctrl-C raises KeyboardInterrupt here, as in a foreground terminal, whatever started the
    tests (a background job has SIGINT ignored)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_compiled_integrator_stops_at_ctrl_c(foreground_sigint):
    """A long friction run is interrupted within a fraction of a second (it polls a flag)."""
    col = Column.preset("bigoni2020")
    simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=0.01)  # compiled, cached
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=1e4)
    assert time.perf_counter() - t < 3.0


@pytest.mark.skipif(not hasattr(signal, "SIGUSR1"), reason="POSIX signals")
@pytest.mark.parametrize("name", ["SIGUSR1", "SIGINT"])
def test_other_signals_pass_through_the_compiled_run_to_the_previous_wakeup_fd(name):
    """While a compiled run holds the wakeup descriptor (reut.integrate._SignalWatch), a signal
    that is no interrupt -- SIGUSR1, or SIGINT with a handler of the program's own that does not
    raise (asyncio's first Ctrl-C, say) -- neither stops the run nor is lost: its byte reaches
    the descriptor set before, which is set again afterwards, and its handler runs."""
    import socket

    sig = getattr(signal, name)
    col = Column.preset("bigoni2020")
    simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=0.01, method="dopri5")
    r, w = socket.socketpair()
    w.setblocking(False)
    seen = []
    old_handler = signal.signal(sig, lambda *args: seen.append(1))
    old_fd = signal.set_wakeup_fd(w.fileno())
    timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), sig))
    try:
        timer.start()
        tr = simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=40.0, method="dopri5")
        timer.join()
        assert signal.set_wakeup_fd(w.fileno()) == w.fileno()  # ours again
        r.settimeout(5.0)
        assert sig in r.recv(64)
    finally:
        timer.cancel()
        signal.set_wakeup_fd(old_fd)
        signal.signal(sig, old_handler)
        r.close()
        w.close()
    assert tr.final_time == 40.0 and tr.outcome != "integration_failed"  # not stopped
    assert seen == [1]


def _warm(method: str | None = None) -> None:
    """Compile (or load) the friction kernel of ``method`` here, so that the command run next
    loads it from the cache: on a first compile it prints a note before the line tested."""
    simulate(Column.preset("bigoni2020"), FrictionReut(P0=15.0), (0.01, 0.0), t_end=0.01,
             method=method)


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_sigterm_leaves_no_temporary_file(tmp_path, sig, code):
    _warm("dopri5")
    (tmp_path / "run.csv").write_text("old\n")
    proc = subprocess.Popen(REUT + ["simulate", "--load", "friction", "--P0", "15", "--alpha0",
                                    "0.01", "0", "--t-end", "1000", "--method", "dopri5",
                                    "--out", "run.csv"],  # a run of about 10 s
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    time.sleep(3.0)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == code
    assert err.strip().splitlines() == [f"reut: interrupted ({signal.Signals(sig).name})"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]
    assert (tmp_path / "run.csv").read_text() == "old\n"


def _fake_outputs(folder: Path, tag: str) -> None:
    for name in ("figures", "animations"):
        (folder / name).mkdir()
        (folder / name / "a.txt").write_text(tag)
    for name in ("numbers.json", "report.html"):
        (folder / name).write_text(tag)


def _tags(folder: Path) -> set[str]:
    return {(folder / n).read_text() for n in ("numbers.json", "report.html")} | {
        (folder / n / "a.txt").read_text() for n in ("figures", "animations")}


def test_reproduce_commit_is_all_or_nothing(tmp_path, monkeypatch):
    """An OSError in the middle of the final renames rolls every piece back."""
    from reut import report

    out, work = tmp_path / "out", tmp_path / "out" / ".reproduce-x"
    out.mkdir()
    work.mkdir()
    _fake_outputs(out, "old")
    _fake_outputs(work, "new")
    real_rename, calls = os.rename, []

    def flaky(src, dst):
        calls.append(src)
        if len(calls) == 4:  # after figures and animations went in
            raise OSError(28, "No space left on device")
        return real_rename(src, dst)

    monkeypatch.setattr(os, "rename", flaky)
    with pytest.raises(ParameterError, match="previous files are kept"):
        report._move_into_place(work, out)
    monkeypatch.setattr(os, "rename", real_rename)
    assert _tags(out) == {"old"}


def test_reproduce_cleans_what_a_killed_run_left(tmp_path):
    """SIGKILL inside the final renames: the next run rolls the half-done commit back and
    removes the dead run's folder (a live run's folder is left alone)."""
    from reut import report

    out = tmp_path / "out"
    out.mkdir()
    _fake_outputs(out, "old")
    dead = out / ".reproduce-dead"
    dead.mkdir()
    _fake_outputs(dead, "new")
    (dead / report._OWNER).write_text("999999999\n")  # no such process
    (dead / ".previous").mkdir()
    (dead / report._JOURNAL).write_text("\n".join(report._PIECES))
    for name in ("figures", "animations"):  # the commit died after two pieces
        os.rename(out / name, dead / ".previous" / name)
        os.rename(dead / name, out / name)
    alive = out / ".reproduce-alive"
    alive.mkdir()
    (alive / report._OWNER).write_text(f"{os.getppid()}\n")
    report._clean_stale(out)
    assert _tags(out) == {"old"}
    assert not dead.exists() and alive.exists()


# -- 7. the Python API -------------------------------------------------------------------------
def test_api_examples_of_the_issue(tmp_path):
    rig = Column.preset("bigoni2020")
    for call, match in [
        (lambda: reut.eig("x", Reut(1.0)), "not a Column or a Chain"),
        (lambda: rig.replace(k1=10**400), "integer of about 400 digits"),
        (lambda: simulate(rig, Reut(1.0), (0.01, 0), t_end=0.1, max_steps=10**30),
         "max_steps"),
        (lambda: simulate(rig, Reut(1.0), (0.01, 0), t_end=0.1, steady_fraction=1e-5),
         "steady_fraction"),
        (lambda: simulate(rig, Reut(1.0), (0.01, 0), t_end=0.1, steady_fraction=1e-300),
         "steady_fraction"),
        (lambda: simulate(rig, Reut(1.0), (True, False), t_end=0.1), "alpha0"),
        (lambda: simulate(rig, Reut(1.0), ("0.1", "0"), t_end=0.1), "alpha0"),
        (lambda: simulate(rig, Reut(1.0), (0.1 + 1j, 0), t_end=0.1), "alpha0"),
        (lambda: reut.ziegler_paradox(rig, "reut", c=[0.01], ratio="1.0"), "ratio"),
        (lambda: reut.critical_loads(rig, "reut", {10.0, -10.0}), "load range"),
        (lambda: FrictionReut(P0=1e15, mu_d=1e-15, v_p=0.02, eps=0.04).normal_force(rig),
         "needs a normal force"),
    ]:
        with pytest.raises(ParameterError, match=match):
            call()
    tr = simulate(rig, Reut(1.0), (0.01, 0), t_end=0.01)
    with pytest.raises(ParameterError, match="not a file name"):
        tr.write_csv(None)
    assert not (Path.cwd() / "None").exists()


# -- 8. smaller --------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["critical", "--set", "k1=0_5"], "'0_5' is not a number"),
    (["critical", "--set", "k1=\u0663"], "is not a number"),
    (["critical", "--set", "c1=1e-400"], "smaller than the smallest double"),
    (["critical", "--range", "0", "1e400"], "larger in magnitude than the largest double"),
    (["critical", "--range", "-1e400", "0"], "'-1e400' is larger in magnitude than"),
    (["rod", "beck", "--links", "0_8"], "is not an integer"),
    (["rod", "pflueger", "--tip-mass-ratio", "0.5", "0.5"], "a value repeats"),
    (["plot", "chart", "--ratio", "1e300", "--out", "x.png"], "--ratio = 1e+300 makes c2"),
    (["plot", "loci", "--out", "folder/"], "ends in a path separator"),
    (["plot", "loci", "--out", "a" * 300 + ".png"], "allowed: at most 255"),
    (["animate", "--fps", "5000", "--load", "reut", "--P0", "10", "--alpha0", "0.01", "0",
      "--t-end", "100", "--out", "a.gif"], "fps = 5000"),
    (["simulate", "--load", "friction", "--P0", "1e15", "--set", "mu_d=1e-15", "--alpha0",
      "0.01", "0", "--t-end", "0.01"], "needs a normal force"),
    # the band, not v_p alone, is what the tolerance must resolve: eps is named
    (["simulate", "--load", "friction", "--P0", "15", "--alpha0", "0.1", "0", "--t-end",
      "0.5", "--set", "eps=1e-15"], "eps |v_p| (eps = 1e-15, v_p = 0.02 m/s)"),
    (["plot", "paradox", "--c-max", "1e-20", "--out", "p.png"], "--c-max = 1e-20"),
    (["plot", "paradox", "--ratio", "1e-14", "--out", "p.png"], "--ratio = 1e-14 is too small"),
    # heavy damping: no flutter in the searched loads, and --c-max (not a load range the
    # command does not have) is what to change
    (["plot", "paradox", "--c-max", "1e15", "--out", "p.png"],
     "already at the smallest viscosity drawn, c1 = 5e+12 N m s/rad (c2 = 5e+12), the reut "
     "load has no flutter below P = 110.625 N"),
    (["plot", "paradox", "--c-max", "30", "--out", "p.png"],
     "no flutter below P = 110.625 N, the top of the searched loads (heavy damping pushes it "
     "beyond); allowed: --c-max < 0.3"),
    # the ratio itself the cause: following the advice on --c-max went on for ever
    (["plot", "paradox", "--ratio", "1e15", "--out", "p.png"],
     "--ratio = 1e+15: already at the smallest viscosity drawn"),
    (["identify", "buckling", "--P", "1e-15"], "--P = 1e-15 N gives a hinge stiffness"),
    # named by its option (it blamed an internal rod_chain call and joint_masses[4])
    (["rod", "pflueger", "--tip-mass-ratio", "1e-300"],
     "--tip-mass-ratio = 1e-300 is out of range; allowed: a finite number >= 0, of magnitude "
     "1e-15"),
    # a band of 1e-300 N was drawn as a sliver under an axis the overlays scaled to 10 N
    (["plot", "chart", "--range", "0", "1e-300", "--out", "c.png"],
     "a range of 1e-300 N is too narrow to draw"),
    (["plot", "loop", "--set", "l3=1e15", "--P", "5", "--out", "l.png"],
     "the column's masses span too many orders of magnitude"),
    # the allowed part names the option's range, not the digit limit of every integer, and
    # every refusal says what is allowed (hostile review)
    (["sweep", "--load", "friction", "--grid", "P0=4:8:3", "--alpha0", "0", "0", "--workers",
      "1" * 20], "allowed: an integer from 1 to 256"),
    (["critical", "--config", "nope.toml"], "is not a regular file; allowed: the path of a TOML"),
    (["sweep", "--load", "reut", "--grid", "P0=4:8:3", "--alpha0", "0.1", "0", "--t-end", "0.5",
      "--out", ""],
     "--out '' is an empty name"),
    # a misspelt axis is said before what its absence implies (no load given)
    (["sweep", "--load", "friction", "--grid", "PO=1:40:10", "--alpha0", "-0.2", "-0.2",
      "--t-end", "1"], "unknown parameter 'PO'"),
    # a fixed rotation beyond alpha_max: every point would be invalid, so the sweep is refused
    (["sweep", "--load", "reut", "--grid", "P0=4:8:3", "--alpha0", "9", "9", "--t-end",
      "0.5"], "alpha0[0] = 9.0 rad reaches alpha_max"),
    # a control character in a name to write (a slip of quoting; the name broke the lines
    # that print it): refused before the run, for every kind of output (review of the sweeps)
    (["sweep", "--load", "reut", "--grid", "P0=4:8:3", "--alpha0", "0.1", "0", "--t-end", "0.5",
      "--out", "b\nc.nc"], "--out = 'b\\nc.nc' holds the control character '\\n'"),
    (["simulate", "--load", "reut", "--P0", "5", "--alpha0", "0.1", "0", "--t-end", "0.5",
      "--out", "x\ty.csv"], "--out = 'x\\ty.csv' holds the control character '\\t'"),
    (["plot", "loci", "--out", "l\x1b.png"], "holds the control character '\\x1b'"),
    (["reproduce", "--quick", "--out", "r\rs"], "holds the control character '\\r'"),
    # a column with c1 = 0 < c2 is on no family c2 = ratio c1: the c1 = c2 family was drawn
    # in its place, without a word (review)
    (["plot", "paradox", "--set", "c1=0", "--out", "p.png"],
     "the column's c1 = 0 < c2 = 0.012 N m s/rad is on no family c2 = ratio c1"),
    (["plot", "chart", "--set", "c1=0", "--out", "c.png"], "allowed: --ratio R"),
])
def test_smaller_cli_cases(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    assert message in one_line_error(capsys, argv)


def test_long_values_are_not_echoed_whole(capsys):
    err = one_line_error(capsys, ["critical", "--set", "k1=" + "x" * 100_000])
    assert len(err) < 400


def test_upper_case_suffix_is_kept(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["plot", "loci", "--out", "L.PNG"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["L.PNG"]


def test_stdout_errors_are_one_line():
    for redirect in ("> /dev/full", ">&-"):
        cmd = " ".join(REUT) + f" critical {redirect}"
        res = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=60)
        assert res.returncode in (1, 2)
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert "internal error" not in res.stderr and "Traceback" not in res.stderr


@pytest.mark.parametrize("delay", [0.15, 0.4, 0.8])
def test_ctrl_c_while_starting_is_one_line(delay):
    """Ctrl-C during start-up: "reut: interrupted", status 130, no traceback (the package
    loads its modules on first use, so the window before main() is a few milliseconds).
    The child runs what the console script runs (:mod:`reut._entry`), and the delay counts
    from its first line of Python: an interrupt while the interpreter itself starts is
    Python's to report, and on a busy machine that start alone can take 0.15 s."""
    _warm()
    proc = subprocess.Popen([sys.executable, "-c", "import sys; sys.argv = ['reut', "
                             "'simulate', '--load', 'friction', '--P0', '15', '--alpha0', "
                             "'0.01', '0', '--t-end', '1000']; print('ready', flush=True); "
                             "from reut._entry import main; sys.exit(main())"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    assert proc.stdout.readline() == "ready\n"
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    assert proc.returncode == 130 and err.strip().splitlines() == ["reut: interrupted"]


@pytest.mark.parametrize("raised, status, said", [
    # Python reports an interrupt in a class's __set_name__ (numpy loading) as a RuntimeError
    (lambda: RuntimeError("Error calling __set_name__ on 'cached_property' instance"),
     130, "reut: interrupted"),
    (lambda: SystemError("numba"), 130, "reut: interrupted"),
    (lambda: KeyError("x"), 143, "reut: interrupted (SIGTERM)"),
])
def test_an_interrupt_behind_another_error_is_an_interrupt(monkeypatch, capsys, raised, status,
                                                           said):
    """A Ctrl-C (or SIGTERM) that Python turns into another error as its cause or context:
    "reut: interrupted", not an internal error (a delay scan of Ctrl-C at start-up found the
    RuntimeError)."""
    import reut.cli as cli

    def parser():
        try:
            raise (cli.Terminated(signal.SIGTERM) if status == 143 else KeyboardInterrupt())
        except KeyboardInterrupt as exc:
            raise raised() from exc

    monkeypatch.setattr(cli, "build_parser", parser)
    assert main(["critical"]) == status
    assert capsys.readouterr().err.strip().splitlines() == [said]


def test_an_interrupt_outside_the_command_lines_handlers_is_one_line(monkeypatch, capsys):
    """Ctrl-C in reut.cli.main before or after its own try (its first import, its handlers'
    set-up): the console script's entry still says one line (found by the same scan)."""
    import reut.cli as cli
    from reut import _entry

    def interrupted_main():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "main", interrupted_main)
    monkeypatch.setattr(sys, "argv", ["reut", "critical"])
    assert _entry.main() == 130
    assert capsys.readouterr().err.strip().splitlines() == ["reut: interrupted"]


def test_chart_with_heavy_damping_is_drawn(tmp_path, capsys):
    """`reut plot chart --c-max 500` (issue 12, item 1): the chart is written; the flutter-load
    overlay leaves out the viscosities without flutter in the searched range."""
    out = tmp_path / "c500.png"
    assert main(["plot", "chart", "--c-max", "500", "--grid", "41", "21", "--out",
                 str(out)]) == 0
    assert out.stat().st_size > 1000


def test_public_simulate_is_the_function_whatever_the_import_order():
    """`reut.simulate` is the function even after its module reut.simulate was imported
    first (the public names load on first use; the submodule must not replace them)."""
    code = ("import reut.simulate, reut.cli_simulate; import reut; from reut import simulate; "
            "assert callable(reut.simulate) and callable(simulate), reut.simulate; "
            "import sys; assert sys.modules['reut.simulate'].simulate is simulate")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr


def test_a_long_implicit_run_is_warned_up_front(capsys):
    """rodas5p (the friction default) is not bounded by stability, so a long t_end cannot be
    refused; it is warned before the run (a LongRunWarning; 'reut: note:' on the command
    line), and the run then stops at max_steps as a reported failure."""
    from reut.cli_simulate import simulate_with_notes
    from reut.simulate import LongRunWarning

    col = Column.preset("bigoni2020")
    with pytest.warns(LongRunWarning, match="natural periods"):
        tr = simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=1e4, max_steps=1000)
    assert tr.outcome == "integration_failed" and "max_steps" in tr.message
    simulate_with_notes(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=1e4, max_steps=1000)
    assert capsys.readouterr().err.startswith("reut: note: t_end = 10000 s is")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning for a run of ordinary length
        simulate(col, FrictionReut(P0=15.0), (0.01, 0.0), t_end=10.0)


def test_an_explicit_run_in_a_stiff_friction_band_is_warned_up_front(capsys):
    """At eps = 1e-6 the band |v_rel| < eps v_p of Martins' law is a damper of rate 3.6e9 1/s
    (the Jacobian's stiffest eigenvalue at a sticking state of the rig, alpha = -0.2 rad:
    -3.618e9 1/s), so dopri5 ran 45 s to stop at max_steps at t = 0.11 s without a word.
    It is warned before the run; rodas5p and the rig's own eps = 0.04 are not."""
    import warnings

    from reut.cli_simulate import simulate_with_notes
    from reut.simulate import LongRunWarning

    stiff = Column.preset("bigoni2020").replace(eps=1e-6)
    with pytest.warns(LongRunWarning, match=r"friction band .* stiff \(3.62e\+09 1/s"):
        tr = simulate(stiff, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=10.0,
                      method="dopri5", max_steps=2000)
    assert tr.outcome == "integration_failed" and "max_steps" in tr.message
    simulate_with_notes(stiff, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=10.0,
                        method="dopri5", max_steps=2000)
    assert capsys.readouterr().err.startswith("reut: note: the friction band")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(stiff, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.01, method="rodas5p")
        simulate(Column.preset("bigoni2020"), FrictionReut(P0=15.0), (-0.2, -0.2),
                 t_end=0.01, method="dopri5")


def test_ctrl_c_while_the_command_line_loads(monkeypatch, capsys):
    """The console script's entry (reut._entry) ends an interrupt during the import of the
    command line like one during a run: 'reut: interrupted', exit status 130."""
    import builtins
    import sys as _sys

    from reut import _entry

    real_import = builtins.__import__

    def interrupted(name, *args, **kwargs):
        if name in ("cli", "reut.cli"):  # `from .cli import main` in reut._entry
            raise KeyboardInterrupt
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(_sys.modules, "reut.cli", raising=False)
    monkeypatch.setattr(builtins, "__import__", interrupted)
    assert _entry.main() == 130
    assert capsys.readouterr().err == "reut: interrupted\n"


def test_an_interrupt_while_a_kernel_loads_acts_when_the_load_ends(foreground_sigint):
    """numba calls back into Python from C while it loads a kernel, where a KeyboardInterrupt
    is lost (ctypes prints it and the run went on to the end, exit 0): the interrupts are held
    back during the load (reut.integrate._loading) and raise once it ends."""
    from reut.integrate import _loading

    done = []

    def load():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
        sum(range(1000))  # bytecodes and calls: an unheld handler would raise in here
        done.append(True)
        return 1

    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        _loading(load)
    assert done == [True] and signal.getsignal(signal.SIGINT) is before
    calls = []  # another handler gets its signal after the load, and the load's result stands
    old = signal.signal(signal.SIGTERM, lambda s, f: calls.append(s))
    try:
        assert _loading(lambda: os.kill(os.getpid(), signal.SIGTERM) or time.sleep(0.01) or 7) == 7
    finally:
        signal.signal(signal.SIGTERM, old)
    assert calls == [signal.SIGTERM]


def test_api_misuse_found_by_a_hostile_pass_is_a_parameter_error():
    """Each of these raised a bare AttributeError, IndexError or LinAlgError from inside, ran
    1e8 steps before failing, or flattened a table of times."""
    from reut.cycles import hopf_points, periodic_orbit
    from reut.identify import second_bar_inertia
    from reut.sweep import sweep

    rig = Column.preset("bigoni2020")
    cases = [
        (lambda: second_bar_inertia("x"), "is not a Column"),
        (lambda: hopf_points(rig, None), "unknown load None"),
        (lambda: periodic_orbit(rig, Reut(1.0), 5.0, (0.1, 0.0), 1.0), "is not 4 finite"),
        (lambda: periodic_orbit(rig, Reut(1.0), 5.0, (0.1, 0, 0, 0), 0.0), "period = 0.0"),
        (lambda: sweep(rig, Reut(1.0), (0.01, 0.0), grid={"P0": [1.0]}, workers=1,
                       client="x"), "is not a Dask client"),
        (lambda: sweep(rig, Reut(1.0), (0.01, 0.0), grid={"P0": [1.0]}, workers=1,
                       overwrite="yes"), "overwrite = 'yes' is not a bool"),
        (lambda: simulate(rig, Reut(1.0), (0.01, 0.0), t_end=0.05, max_step=1e-12),
         "max_step = 1e-12 s"),
        (lambda: simulate(rig, Reut(1.0), (0.01, 0.0), t_end=0.05,
                          t_eval=np.array([[0.0, 0.01]])), "is not an increasing array"),
    ]
    for call, message in cases:
        with pytest.raises(ParameterError, match=re.escape(message)):
            call()
    # a load given by its name or class, as the linear functions take it
    assert hopf_points(rig, "reut")[0].P == hopf_points(rig, Reut)[0].P == \
        hopf_points(rig, Reut(1.0))[0].P


# -- a second hostile pass (outputs, animations, sweeps) ----------------------------------------
@pytest.mark.skipif(not os.path.isdir("/sys/kernel"), reason="needs Linux /sys (not writable)")
def test_an_unwritable_output_folder_is_refused_before_the_run(capsys):
    """`check_output` probes the folder with a temporary file: a long run is not thrown away
    at its end because its output cannot be written."""
    t0 = time.perf_counter()
    err = one_line_error(capsys, ["simulate", "--load", "friction", "--P0", "15", "--alpha0",
                                  "-0.2", "-0.2", "--t-end", "500", "--out", "/sys/x.csv"])
    assert "folder '/sys' cannot be written" in err
    assert time.perf_counter() - t0 < 20  # refused up front, not after 500 s of motion


@pytest.mark.parametrize("fps", ["0.001", "150"])
def test_animation_rates_a_gif_cannot_keep_are_refused(tmp_path, capsys, fps):
    """A GIF stores its delays in hundredths of a second, at most 655.35 s, and viewers play
    those under 0.02 s slower: 1/600 to 50 frames a second (was an OverflowError below, a
    silently wrong rate above)."""
    err = one_line_error(capsys, ["animate", "--load", "friction", "--P0", "15", "--alpha0",
                                  "-0.2", "-0.2", "--t-end", "0.5", "--max-frames", "3",
                                  "--fps", fps, "--out", str(tmp_path / "f.gif")])
    assert f"--fps = {fps} [1/s] is out of range" in err and "from 1/600 to 50 [1/s]" in err


def test_an_mp4_named_as_a_folder_is_refused_before_the_frames(tmp_path, capsys):
    (tmp_path / "b.mp4").mkdir()
    err = one_line_error(capsys, ["animate", "--load", "friction", "--P0", "15", "--alpha0",
                                  "-0.2", "-0.2", "--t-end", "0.5", "--max-frames", "3",
                                  "--mp4", "--out", str(tmp_path / "b.gif")])
    assert "b.mp4' is a folder" in err
    assert not (tmp_path / "b.gif").exists()


def test_an_mp4_ffmpeg_could_not_finish_keeps_the_one_before(tmp_path, monkeypatch):
    """imageio-ffmpeg does not look at ffmpeg's status: a full disk left a truncated MP4 in
    place of the old one, and exit 0. The file is now read back before it replaces anything;
    the GIF is written only then, so that a failed or interrupted MP4 never leaves a new GIF
    beside the old MP4."""
    pytest.importorskip("imageio_ffmpeg")
    import imageio_ffmpeg

    from reut.animate import animate

    col = Column.preset("bigoni2020")
    tr = simulate(col, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.3)
    old, old_gif = tmp_path / "a.mp4", tmp_path / "a.gif"
    old.write_bytes(b"old")
    old_gif.write_bytes(b"old gif")

    def truncated(path, *a, **k):
        raise RuntimeError("moov atom not found")

    monkeypatch.setattr(imageio_ffmpeg, "count_frames_and_secs", truncated)
    with pytest.raises(ParameterError, match="ffmpeg could not finish the file"):
        animate(col, tr, tmp_path / "a.gif", mp4=True, max_frames=4)
    assert old.read_bytes() == b"old" and old_gif.read_bytes() == b"old gif"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".a.")]
    monkeypatch.undo()
    made = animate(col, tr, tmp_path / "a.gif", mp4=True, max_frames=4)  # both replaced
    assert made.mp4 == old and old.read_bytes()[4:8] == b"ftyp"
    assert old_gif.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize("argv, option", [
    (["simulate", "--load", "friction", "--P0", "15", "--alpha0", "-0.2", "-0.2", "--t-end",
      "0.1", "--method", "foo"], "--method = 'foo'"),
    (["sweep", "--load", "friction", "--P0", "15", "--alpha0", "-0.2", "-0.2", "--t-end",
      "0.1", "--grid", "P0=1:2:3", "--workers", "0", "--quiet"], "--workers = 0"),
])
def test_messages_name_the_option_given(capsys, argv, option):
    assert option in one_line_error(capsys, argv)


def test_huge_integers_inside_sequences_are_a_parameter_error():
    col = Column.preset("bigoni2020")
    for kw in (dict(alpha0=(10**5000, 0)), dict(alpha0=(0.1, 0), omega0=(10**5000, 0)),
               dict(alpha0=(0.1, 0), t_eval=[0, 10**5000])):
        with pytest.raises(ParameterError, match="holding an integer of more than 4300"):
            simulate(col, FrictionReut(P0=15.0), t_end=0.05, **kw)


@pytest.mark.parametrize("kw, match", [
    (dict(dpi=0), "dpi = 0 is out of range"), (dict(dpi=100000), "dpi = 100000"),
    (dict(size=(0, 0)), r"size\[0\] = 0"), (dict(size="ab"), "is not a pair"),
    (dict(size=(50, 50), dpi=1000), "pixels; allowed: at most"),
    (dict(track="x"), "track = 'x' is not a number"),
    (dict(max_frames=1.5), "max_frames = 1.5"), (dict(max_frames=True), "max_frames = True"),
    (dict(max_frames=10**6), "an integer from 2 to 2000"),
    (dict(t_start="0"), "t_start = '0' is not a number"),
])
def test_animate_checks_its_settings(tmp_path, kw, match):
    """The API's animate took these to a bare ValueError, MemoryError or TypeError, or
    accepted them (the command line allows 2 to 2000 frames)."""
    from reut.animate import animate

    col = Column.preset("bigoni2020")
    tr = simulate(col, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.2)
    with pytest.raises(ParameterError, match=match):
        animate(col, tr, tmp_path / "a.gif", **kw)
    assert not (tmp_path / "a.gif").exists()


def test_drawings_refuse_a_trajectory_of_another_column(tmp_path):
    """plot_snapshots and animate drew a run on whatever column they were given: the link
    lengths of another column silently misplaced the head, the blade and its contact."""
    from reut.animate import animate
    from reut.plot import plot_snapshots

    col = Column.preset("bigoni2020")
    tr = simulate(col, Reut(10.0), (0.05, 0.0), t_end=0.05)
    other = col.replace(l1=2 * col.l1)
    for draw in (lambda: plot_snapshots(other, tr, n=2),
                 lambda: animate(other, tr, tmp_path / "a.gif", max_frames=2)):
        with pytest.raises(ParameterError, match=r"column: links of \(0\.24, 0\.12\) m .* but "
                           r"traj was simulated with links of \(0\.12, 0\.12\) m .*allowed: "
                           r"the structure it was simulated with \(traj\.structure\)"):
            draw()
    assert not (tmp_path / "a.gif").exists()
    assert tr.structure is col  # and the damping, not drawn, may differ
    plot_snapshots(col.replace(c1=0.0), tr, n=2)


def test_a_figure_name_of_another_format_is_refused(tmp_path):
    """plot.save(fig, 'x.jpg') wrote x.jpg.png and x.jpg.svg."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from reut import plot

    fig = plt.figure()
    try:
        with pytest.raises(ParameterError, match=r"\.jpg is not written here"):
            plot.save(fig, tmp_path / "x.jpg")
        with pytest.raises(ParameterError, match="dpi = 0"):
            plot.save(fig, tmp_path / "x.png", dpi=0)
        assert [p.name for p in plot.save(fig, tmp_path / "fig.v2")] == ["fig.v2.png",
                                                                        "fig.v2.svg"]
        assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.v2.png", "fig.v2.svg"]
    finally:
        plt.close(fig)


def test_an_animation_whose_speed_is_raised_says_so(tmp_path, capsys):
    """--speed is raised to fit --max-frames: printed, and noted on stderr (user audit: it was
    silent); each frame of a friction run shows the contact's mode and force."""
    from reut.cli import main

    assert main(["animate", "--load", "friction", "--law", "coulomb", "--P0", "15", "--alpha0",
                 "-0.2", "-0.2", "--t-end", "0.5", "--max-frames", "3", "--speed", "0.01",
                 "--out", str(tmp_path / "s.gif")]) == 0
    out, err = capsys.readouterr()
    assert "(3 frames, 20 frames/s, 5 simulated seconds per second)" in out, out
    assert "note: --speed 0.01 raised to 5 " in err  # (a first compile adds its own note)


def test_a_single_link_that_never_flutters_is_bad_input_alike(tmp_path, monkeypatch, capsys):
    # plot paradox exited 1 ("numerical failure") and reut cycles 2 for the same fact; and
    # cycles advised "--load reut" to a run under the Reut load
    monkeypatch.chdir(tmp_path)
    Path("one.toml").write_text("[chain]\nlengths = [0.1]\ndensities = [0.3]\n"
                                "stiffnesses = [0.5]\nviscosities = [0.01]\n"
                                "blade_length = 0.25\nblade_density = 0.439\n")
    msg = one_line_error(capsys, ["plot", "paradox", "--chain", "one.toml", "--out", "p.png"])
    assert "does not lose stability" in msg and "one link never does" in msg
    msg = one_line_error(capsys, ["cycles", "--chain", "one.toml", "--load", "reut",
                                  "--from-hopf"])
    assert "allowed: a structure that flutters under it (one link never does)" in msg


@pytest.mark.parametrize("load", [["--load", "reut"], ["--load", "friction", "--law",
                                                          "coulomb"]])
def test_an_overflowing_start_is_bad_input(capsys, load):
    # an initial speed whose centripetal terms overflow is bad input, as a rotation beyond
    # alpha_max is, not a numerical failure of the integrator (review). It is checked after
    # the run's first step: the kernel is loaded first, so that a first compile's note does
    # not come before the line tested
    law = "coulomb" if "coulomb" in load else None
    if law:
        simulate(Column.preset("bigoni2020"), FrictionReut(P0=15.0, law=law), (0.01, 0.0),
                 t_end=0.01)
    else:
        simulate(Column.preset("bigoni2020"), Reut(10.0), (0.01, 0.0), t_end=0.01)
    msg = one_line_error(capsys, ["simulate", *load, "--P0", "10", "--alpha0", "0.1", "0",
                                  "--omega0", "-1e300", "0", "--t-end", "1"])
    assert "omega0 = (-1e+300, 0.0) rad/s: the accelerations at the start are not finite" in msg


def test_a_toml_file_with_a_byte_order_mark_is_read(tmp_path, monkeypatch, capsys):
    """A config file saved with a UTF-8 byte-order mark (as some Windows editors do) was "not
    valid TOML: Invalid statement (at line 1, column 1)": the mark is not part of the text."""
    import json

    from reut.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbfk1 = 0.7\n")
    assert main(["critical", "--config", "bom.toml", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["parameters"]["k1"] == 0.7
    # and reproduce --out naming a file says what is allowed
    (tmp_path / "afile").write_text("mine")
    assert main(["reproduce", "--out", "afile"]) == 2
    assert "is not a folder; allowed: a folder for the report" in capsys.readouterr().err
    assert (tmp_path / "afile").read_text() == "mine"


def test_an_output_through_a_link_or_with_its_own_mode_is_kept_so(tmp_path, monkeypatch, capsys):
    """A symbolic link named as the output stays a link, its target written; an existing file
    keeps its permissions; a read-only one is refused before the run (review: the link was
    replaced by a file, the mode by 644)."""
    import os
    import stat

    from reut._io import write_atomic

    monkeypatch.chdir(tmp_path)
    target = tmp_path / "real.svg"
    target.write_text("old")
    os.symlink(target, tmp_path / "link.svg")
    write_atomic(tmp_path / "link.svg", "new")
    assert (tmp_path / "link.svg").is_symlink() and target.read_text() == "new"
    target.chmod(0o640)
    write_atomic(target, "newer")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640 and target.read_text() == "newer"
    assert not list(tmp_path.glob(".*.tmp"))
    target.chmod(0o444)
    msg = one_line_error(capsys, ["plot", "loci", "--out", "link.svg"])
    assert "--out 'link.svg' exists and is read-only; allowed: a writable file" in msg
    assert target.read_text() == "newer"


def test_a_negative_zero_is_zero_and_messages_of_the_hostile_review(tmp_path, capsys):
    """Hostile review: ``--set c1=-0`` was echoed as "-0" and the paradox line read "vanish as
    -0 : 1"; a missing record said only that it does not exist; a one-link chain was a "chain
    of 1 links"."""
    import math

    from reut._checks import real
    from reut.cli import main

    assert math.copysign(1.0, real("c1", -0.0, "N m s/rad", "nonnegative")) == 1.0
    assert math.copysign(1.0, reut.Column.preset("bigoni2020").replace(c1=-0.0).c1) == 1.0
    assert main(["critical", "--load", "reut", "--set", "c1=-0"]) == 0
    out = capsys.readouterr().out
    assert "-0" not in out and "vanish as 0 : 1" in out
    assert main(["identify", "decay", str(tmp_path / "missing.csv")]) == 2
    err = capsys.readouterr().err
    assert "does not exist; allowed: a regular file" in err
    (tmp_path / "one.toml").write_text(
        "[chain]\nlengths = [0.2]\ndensities = [0.3]\nstiffnesses = [0.5]\n"
        "viscosities = [0.01]\nblade_length = 0.25\nblade_density = 0.4\n")
    assert main(["critical", "--chain", str(tmp_path / "one.toml"), "--load", "reut"]) == 0
    out = capsys.readouterr().out
    assert "chain of 1 link" in out and "1 links" not in out

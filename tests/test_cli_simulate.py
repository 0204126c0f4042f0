"""``reut simulate``: outputs, JSON keys, CSV, and one-line errors with exit status 2."""

from __future__ import annotations

import csv
import json

import pytest

from reut.cli import main
from reut.simulate import default_grid

BASE = ["simulate", "--load", "friction", "--alpha0", "-0.2", "-0.2", "--t-end", "1"]


def test_json_summary_has_the_issue_keys(capsys):
    assert main(BASE + ["--P0", "15", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("outcome", "amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y",
                "period", "off_blade_time", "final_state", "n_steps", "n_rhs",
                "solve_seconds"):
        assert key in doc
    assert doc["load"]["P0"] == 15.0 and doc["parameters"]["v_p"] == 0.02
    # every physical number has its unit: the load's and the structure's too
    units = doc["units"]
    assert units["load"] == {"P0": "N", "R": "N", "v_p": "m/s", "mu_s": "-", "mu_d": "-",
                             "eps": "-"}
    assert set(units["parameters"]) == set(doc["parameters"])
    assert units["parameters"]["k1"] == "N m/rad" and units["parameters"]["rho3"] == "kg/m"
    for key, value in doc.items():
        if isinstance(value, float):
            assert key in units, key


def test_R_and_P0_give_the_same_run(capsys):
    main(BASE + ["--P0", "14.2", "--json"])
    a = json.loads(capsys.readouterr().out)
    main(BASE + ["--R", "20", "--json"])  # mu_d = 0.71: P0 = 14.2 N
    b = json.loads(capsys.readouterr().out)
    assert a["final_state"] == pytest.approx(b["final_state"], rel=1e-9)


def test_csv_output_with_units(tmp_path, capsys):
    out = tmp_path / "run.csv"
    assert main(BASE + ["--P0", "15", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "outcome:" in text and str(out) in text
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["t [s]", "alpha1 [rad]", "alpha2 [rad]", "omega1 [rad/s]",
                       "omega2 [rad/s]", "P [N]", "v_rel [m/s]", "slip [-]", "c [m]",
                       "head_x [m]", "head_y [m]", "power [W]", "mode [-]"]
    t = [float(r[0]) for r in rows[1:]]
    assert t == pytest.approx(list(default_grid(1.0)), abs=1e-12)  # spacing min(1 ms, T/2000)
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]


@pytest.mark.parametrize("load", ["reut", "ziegler", "dead", "contact"])
def test_ideal_loads_take_P0_as_the_constant_load(load, capsys):
    argv = ["simulate", "--load", load, "--P0", "2", "--alpha0", "0.1", "0", "--t-end", "0.5",
            "--json"]
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["load"] == {"load": load, "P": 2.0}


@pytest.mark.parametrize("extra, match", [
    (["--P0", "15", "--R", "3"], "not allowed with"),
    ([], "one of the arguments --P0 --R is required"),
    (["--P0", "abc"], "--P0 'abc' is not a number"),
    (["--P0", "15", "--t-end", "-1"], "--t-end = -1.0"),
    (["--P0", "15", "--t-end=-1"], "--t-end = -1.0"),
    (["--P0", "15", "--rtol", "0"], "rtol"),
    (["--P0", "15", "--set", "v_p=none"], "v_p"),
    (["--P0", "15", "--set", "eps=2"], "eps"),
    (["--P0", "-15"], "opposite sign"),
    (["--R", "-3"], "R = -3.0"),
    (["--P0", "15", "--out", "/no/such/folder/x.csv"], "does not exist"),
])
def test_bad_input_is_one_line_and_exit_2(extra, match, capsys):
    assert main(BASE + extra) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert match in err


def test_R_with_an_ideal_load_is_refused(capsys):
    argv = ["simulate", "--load", "reut", "--R", "3", "--alpha0", "0", "0", "--t-end", "1"]
    assert main(argv) == 2
    assert "--P0" in capsys.readouterr().err


def test_alpha0_off_the_blade_is_refused(capsys):
    argv = ["simulate", "--load", "friction", "--P0", "15", "--alpha0", "1", "1", "--t-end", "1"]
    assert main(argv) == 2
    assert "off the blade" in capsys.readouterr().err


def test_help_mentions_units_and_P0_for_ideal_loads(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    assert "ideal loads: the constant load P [N]" in text and "[rad]" in text


def test_the_cli_does_not_import_numba_until_a_simulation_runs():
    import subprocess
    import sys

    code = ("import sys; from reut.cli import build_parser; build_parser(); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_text_summary_says_each_figure_once(capsys):
    assert main(BASE[:-1] + ["10", "--P0", "15"]) == 0
    text = capsys.readouterr().out
    assert "outcome: limit_cycle -- bounded, sustained oscillation" in text
    assert text.count("period") == 1 and text.count("alpha1 0.3") == 1
    assert "envelope fit" not in text and "off blade at -" not in text


@pytest.mark.parametrize("out, match", [
    ("", "--out = '' is empty; allowed: a file name"),
    ("run.txt", "the suffix must be one of .csv"),
    (".", "is a folder"),
])
def test_out_is_checked_before_integrating(out, match, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert main(BASE + ["--P0", "15", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err and "busy" not in err
    assert list(tmp_path.iterdir()) == []


def test_a_failed_integration_keeps_the_existing_csv(tmp_path, capsys, monkeypatch):
    """Exit 1, one line on stderr, the message said once, and no partial CSV over a good one."""
    import functools
    import sys

    out = tmp_path / "run.csv"
    assert main(BASE + ["--P0", "15", "--out", str(out)]) == 0
    good = out.read_text()
    capsys.readouterr()
    module = sys.modules["reut.simulate"]
    monkeypatch.setattr(module, "simulate", functools.partial(module.simulate, max_steps=50))
    assert main(BASE + ["--P0", "15", "--out", str(out)]) == 1
    cap = capsys.readouterr()
    assert cap.err.count("\n") == 1
    assert cap.err.startswith("reut: numerical failure: integration failed at t = ")
    assert "max_steps" in cap.err and f"{out} not written" in cap.err
    assert cap.err.count("integration failed") == 1
    assert "wrote" not in cap.out and "outcome: integration_failed" in cap.out
    assert out.read_text() == good
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]


@pytest.mark.parametrize("load", ["friction", "reut"])
def test_a_ridiculous_load_never_writes_a_non_finite_csv(load, tmp_path, capsys):
    out = tmp_path / "run.csv"
    argv = ["simulate", "--load", load, "--P0", "1e300", "--alpha0", "0.1", "0.1", "--t-end",
            "0.01", "--out", str(out)]
    assert main(argv) in (1, 2)
    assert capsys.readouterr().err.count("\n") == 1
    assert not out.exists()


def test_tolerances_show_their_units_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "relative tolerance of the error control [-]" in text
    assert "absolute tolerance of the error control [rad, rad/s]" in text


def test_ctrl_c_inside_the_compiled_integrator_is_interrupted_not_a_traceback(capsys,
                                                                             monkeypatch):
    """numba turns a KeyboardInterrupt into SystemError('... returned a result with an
    exception set') whose cause is the KeyboardInterrupt; reut reports it as Ctrl-C."""
    import sys

    def interrupted(*args, **kwargs):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(<function dopri45>) returned a result with an "
                              "exception set") from exc

    monkeypatch.setattr(sys.modules["reut.simulate"], "simulate", interrupted)
    assert main(BASE + ["--P0", "15"]) == 130
    assert capsys.readouterr().err == "reut: interrupted\n"

    def broken(*args, **kwargs):
        raise SystemError("a genuine bug")

    monkeypatch.setattr(sys.modules["reut.simulate"], "simulate", broken)
    # any other error is one line too (never a traceback), with a non-zero status
    assert main(BASE + ["--P0", "15"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error: SystemError: a genuine bug" in err


def test_a_rig_parameter_under_an_ideal_load_is_noted_for_a_chain_as_for_a_column(capsys,
                                                                                   tmp_path):
    chain = tmp_path / "ch3.toml"
    chain.write_text("[chain]\nlengths = [0.1, 0.1, 0.1]\ndensities = [0.5, 0.5, 0.5]\n"
                     "joint_masses = [0.0, 0.0, 0.05]\nstiffnesses = [1.0, 1.0, 1.0]\n"
                     "viscosities = [0.01, 0.01, 0.01]\nblade_length = 0.05\n"
                     "blade_density = 0.3\n")
    for structure in (["--chain", str(chain), "--alpha0", "0.01", "0", "0"],
                      ["--alpha0", "0.01", "0"]):
        code = main(["simulate", "--load", "reut", "--P0", "0.5", "--set", "v_p=0.02",
                     "--t-end", "0.2", *structure])
        err = capsys.readouterr().err
        assert code == 0, err
        assert ("note: --set v_p=... changes nothing in this run: v_p is a parameter of the "
                "friction rig, which the reut load does not use") in err


def test_the_contact_line_says_band_for_a_regularised_law_and_stick_for_coulomb(capsys):
    """The regularised law has no true stick (docs/dynamics.md: its time in the band is a
    creep): its summary line said "stick 89.0 % of the time" (review as a new user)."""
    assert main(BASE + ["--P0", "15"]) == 0
    out = capsys.readouterr().out
    assert "contact: in the friction band " in out and "no true stick" in out
    assert "crossings of its edges" in out
    assert main(BASE + ["--P0", "15", "--law", "coulomb"]) == 0
    out = capsys.readouterr().out
    assert "contact: stick " in out and "stick/slip switches" in out

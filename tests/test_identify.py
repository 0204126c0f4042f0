"""Identification of hinge stiffness and viscosity (Appendix B, Fig. 13)."""

from __future__ import annotations

import numpy as np
import pytest

from reut import Column, ConvergenceError, ParameterError, critical_loads
from reut.identify import fit_free_decay, second_bar_inertia, stiffness_from_buckling


def test_stiffness_from_buckling_round_trip(rig):
    # the dead-load buckling of the rig (0.382 k/l, Appendix A) gives back k = 0.531 N m
    P_cr = critical_loads(rig, "dead").quasistatic[0]
    assert stiffness_from_buckling(rig, P_cr) == pytest.approx(0.531, rel=1e-12)
    Pc = [q for q in critical_loads(rig, "contact").quasistatic if q > 0][0]
    assert stiffness_from_buckling(rig, Pc, "contact") == pytest.approx(0.531, rel=1e-12)


@pytest.mark.parametrize("k1, k2", [(0.3, 0.8), (2.0, 0.1), (0.531, 0.531), (0.01, 5.0)])
def test_unequal_hinges_from_buckling_with_the_second_known(rig, k1, k2):
    """With k2 known (from the free decay of App. B), the buckling load gives k1 back
    exactly: the load computed for (k1, k2) by the linear analysis, identified. Taken as
    equal, the hinges give a stiffness between the two (0.356 N m/rad for 0.3 and 0.8)."""
    col = rig.replace(k1=k1, k2=k2)
    for load in ("dead", "contact"):
        first = [q for q in critical_loads(col, load, (0.0, 1e4)).quasistatic if q > 0]
        if not first:  # no compressive bifurcation in range for this load
            continue
        assert stiffness_from_buckling(rig, first[0], load, k2=k2) == pytest.approx(
            k1, rel=1e-9)
        equal = stiffness_from_buckling(rig, first[0], load)
        assert min(k1, k2) - 1e-12 <= equal <= max(k1, k2) + 1e-12


def test_a_buckling_load_no_first_hinge_can_give_is_refused(rig):
    """Above the second hinge's own buckling load (the limit as k1 grows) no k1 makes the
    measured load the first: refused, naming the limit, on the command line too."""
    from reut.cli import main

    with pytest.raises(ParameterError, match=r"P_measured = 100 N with k2 = 0.531 N m/rad: "
                                             r"no first-hinge stiffness.*and 4.425 N for k1"):
        stiffness_from_buckling(rig, 100.0, "dead", k2=0.531)
    with pytest.raises(ParameterError, match="k2 = -1"):
        stiffness_from_buckling(rig, 1.0, "dead", k2=-1.0)
    assert main(["identify", "buckling", "--P", "100", "--k2", "0.531"]) == 2
    # the contact load's first bifurcation rises with k1, from about k2/l2: a load below it
    # is refused with that range (the message had the limit the wrong way round; review)
    with pytest.raises(ParameterError, match=r"contact load \(the first buckling load with "
                                             r"that k2 is between about 4.16667 and 2.08"):
        stiffness_from_buckling(rig, 3.0, "contact", k2=0.5)
    # and a first hinge a million times the second is found (the determinant's k2^2 terms,
    # cancelled on paper: a difference of determinants had lost it)
    k1 = stiffness_from_buckling(rig, 3e6, "contact", k2=0.5)
    col = rig.replace(k1=k1, k2=0.5)
    assert [q for q in critical_loads(col, "contact").quasistatic if q > 0][0] == pytest.approx(
        3e6, rel=1e-9)


def test_cli_buckling_with_k2(rig, capsys):
    import json

    from reut.cli import main

    P = [q for q in critical_loads(rig.replace(k1=0.3, k2=0.8), "dead").quasistatic
         if q > 0][0]
    assert main(["identify", "buckling", "--P", repr(P), "--k2", "0.8", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["k1"] == pytest.approx(0.3, rel=1e-9) and doc["k2"] == 0.8 and doc["k2_given"]
    assert doc["k"] is None  # k is the one stiffness of equal hinges
    assert main(["identify", "buckling", "--P", repr(P), "--k2", "0.8"]) == 0
    assert "k2 = 0.8 N m/rad given: k1 = 0.3 N m/rad" in capsys.readouterr().out


def test_stiffness_from_buckling_bad_input(rig):
    with pytest.raises(ParameterError, match="no quasi-static bifurcation"):
        stiffness_from_buckling(rig, 3.0, "reut")
    with pytest.raises(ParameterError, match="P_measured"):
        stiffness_from_buckling(rig, -1.0)


def _decay(J, k, c, t, theta0=0.05):
    """Exact free decay of J x'' + c x' + k x = 0 from rest at theta0."""
    wn = np.sqrt(k / J)
    zeta = c / (2 * np.sqrt(k * J))
    wd = wn * np.sqrt(1 - zeta**2)
    return theta0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def test_free_decay_recovers_the_rig_hinge(rig):
    # Appendix B: c = 0.012 N m s, k = 0.531 N m, bar 1 fixed (J = M22)
    J = second_bar_inertia(rig)
    t = np.linspace(0.0, 1.5, 3000)
    rng = np.random.default_rng(3)
    theta = _decay(J, 0.531, 0.012, t) + 2e-4 * rng.normal(size=t.size)
    fit = fit_free_decay(t, theta, J)
    assert fit.stiffness == pytest.approx(0.531, rel=5e-3)
    assert fit.viscosity == pytest.approx(0.012, rel=3e-2)
    assert fit.residual_rms == pytest.approx(2e-4, rel=0.2)
    assert fit.log_decrement > 0 and fit.damped_frequency < fit.natural_frequency
    # a record starting later gives the same hinge
    late = fit_free_decay(t[500:], theta[500:], J)
    assert late.stiffness == pytest.approx(fit.stiffness, rel=1e-2)


def test_free_decay_bad_records():
    J = 1e-3
    t = np.linspace(0, 1, 100)
    with pytest.raises(ParameterError, match="equal length"):
        fit_free_decay(t, t[:-1], J)
    with pytest.raises(ParameterError, match="increasing"):
        fit_free_decay(t[::-1], t, J)
    with pytest.raises(ParameterError, match="inertia"):
        fit_free_decay(t, np.cos(30 * t), 0.0)
    with pytest.raises(ConvergenceError, match="fewer than two oscillations"):
        fit_free_decay(t, np.exp(-t), J)


def test_second_bar_inertia():
    col = Column.preset("ziegler1952")
    assert second_bar_inertia(col) == pytest.approx(col.m_tip * col.l2**2)


def test_cli_identify(tmp_path, capsys, rig):
    import json

    from reut.cli import main

    P_cr = critical_loads(rig, "dead").quasistatic[0]
    assert main(["identify", "buckling", "--P", str(P_cr), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["k"] == pytest.approx(0.531, rel=1e-9)
    J = second_bar_inertia(rig)
    t = np.linspace(0.0, 1.5, 1500)
    f = tmp_path / "decay.csv"
    np.savetxt(f, np.column_stack([t, _decay(J, 0.531, 0.012, t)]), delimiter=",",
               header="t [s], alpha2 [rad]")  # fmt: skip
    assert main(["identify", "decay", str(f), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["viscosity"] == pytest.approx(0.012, rel=1e-4)
    assert doc["stiffness"] == pytest.approx(0.531, rel=1e-6)
    assert main(["identify", "decay", str(tmp_path / "none.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["identify", "decay", str(f), "--angle-col", "5"]) == 2
    assert "--angle-col = 5 is out of range" in capsys.readouterr().err
    # a --set of what is identified would be ignored: refused (user audit)
    assert main(["identify", "buckling", "--P", str(P_cr), "--set", "k1=5"]) == 2
    assert "k1 and k2 are what identify buckling finds" in capsys.readouterr().err
    assert main(["identify", "decay", str(f), "--set", "c2=0.1"]) == 2
    assert "k2 and c2 are what identify decay finds" in capsys.readouterr().err


def test_cli_identify_reads_a_config_of_what_it_identifies_with_a_note(tmp_path, capsys,
                                                                        rig):
    """A --config file setting an identified parameter is read, and a note says those values
    are not used (the result is the same with any k1, k2): a file holds every parameter, as
    the explorer's save does, and refusing it made a saved rig unidentifiable without editing
    the file (new-user review). A --set of one is refused (test above)."""
    import json

    from reut.cli import main

    P_cr = critical_loads(rig, "dead").quasistatic[0]
    top = tmp_path / "top.toml"
    top.write_text("k1 = 5.0\n")
    table = tmp_path / "table.toml"
    table.write_text('preset = "bigoni2020"\n[parameters]\nl1 = 0.13\nc2 = 0.1\n')
    assert main(["identify", "buckling", "--P", str(P_cr), "--config", str(top),
                 "--json"]) == 0
    got = capsys.readouterr()
    assert json.loads(got.out)["k"] == pytest.approx(0.531, rel=1e-9)
    assert got.err.count("\n") == 1 and "Traceback" not in got.err
    assert (f"note: --config {str(top)!r} sets k1 = 5.0, not used: k1 and k2 are what "
            "identify buckling finds") in got.err
    t = np.linspace(0.0, 1.5, 1500)
    f = tmp_path / "decay.csv"
    np.savetxt(f, np.column_stack([t, _decay(second_bar_inertia(rig.replace(l1=0.13)), 0.531,
                                             0.012, t)]), delimiter=",")  # fmt: skip
    assert main(["identify", "decay", str(f), "--config", str(table), "--json"]) == 0
    got = capsys.readouterr()
    assert json.loads(got.out)["viscosity"] == pytest.approx(0.012, rel=1e-4)
    assert f"--config {str(table)!r} sets c2 = 0.1, not used: k2 and c2 are what" in got.err
    # a file of the other parameters (and its preset) is still read: its lengths matter
    other = tmp_path / "other.toml"
    other.write_text('preset = "bigoni2020"\nl1 = 0.13\nc1 = 0.02\n')
    assert main(["identify", "buckling", "--P", str(P_cr), "--config", str(other),
                 "--json"]) == 0  # fmt: skip
    k = json.loads(capsys.readouterr().out)["k"]
    assert k == pytest.approx(stiffness_from_buckling(rig.replace(l1=0.13), P_cr), rel=1e-12)
    assert abs(k - 0.531) > 1e-3  # l1 was taken from the file
    # decay identifies k2 and c2 only: a file's k1 is no refusal
    k1_file = tmp_path / "k1.toml"
    k1_file.write_text("k1 = 0.6\n")
    assert main(["identify", "decay", str(f), "--config", str(k1_file), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["stiffness"] == pytest.approx(0.531, rel=1e-6)


def test_cli_rejected_fit_exits_1(tmp_path, capsys):
    """A record the criteria reject is a verdict on the data (FitRejectedError, still a
    ConvergenceError for the callers that catch those): "fit rejected", exit 1."""
    from reut.cli import main
    from reut.errors import FitRejectedError

    t = np.linspace(0.0, 1.0, 200)
    with pytest.raises(FitRejectedError, match="fewer than two oscillations") as info:
        fit_free_decay(t, np.exp(-t), 1e-4)
    assert isinstance(info.value, ConvergenceError)

    t = np.linspace(0.0, 1.0, 200)
    f = tmp_path / "creep.csv"
    np.savetxt(f, np.column_stack([t, np.exp(-t)]), delimiter=",", header="t,alpha")
    assert main(["identify", "decay", str(f)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("reut: fit rejected:") and err.count("\n") == 1
    assert "fewer than two oscillations" in err

"""A message names what its reader typed: the keyword of the Python function (``samples=N``),
the option of the command (``--samples N``). The same condition is raised once, at one place,
and worded by :func:`reut._checks.worded` (the command line sets it, :func:`reut.cli.main`)."""

from __future__ import annotations

import re

import pytest

from reut import Column, FrictionReut, Reut, simulate
from reut._checks import COMMAND_LINE, worded
from reut.cli import main
from reut.errors import ConvergenceError, ParameterError

RIG = Column.preset("bigoni2020")
A0 = (-0.2, -0.2)
#: An option of the command line in a message (``--samples``), not a "--" inside a value.
OPTION = re.compile(r"(?<![\w-])--[a-z]")


def _api_message(call) -> str:
    with pytest.raises((ParameterError, ConvergenceError)) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    assert not OPTION.search(message), message  # no option of a command in the Python API
    return message


def _cli_error(capsys, argv, status=2) -> str:
    assert main(argv) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_worded_follows_the_command_line_and_is_reset_after_it(capsys):
    assert worded("samples=N", "--samples N") == "samples=N"
    token = COMMAND_LINE.set(True)
    try:
        assert worded("samples=N", "--samples N") == "--samples N"
    finally:
        COMMAND_LINE.reset(token)
    _cli_error(capsys, ["critical", "--set", "k1=-1"])
    assert not COMMAND_LINE.get()  # a command leaves the Python API's wording behind it
    assert worded("samples=N", "--samples N") == "samples=N"


def _sweep(**kw):
    from reut.sweep import sweep

    return sweep(RIG, FrictionReut(P0=15.0), A0, t_end=0.1, workers=1, **kw)


SWEEP = ["sweep", "--load", "friction", "--P0", "15", "--alpha0", "-0.2", "-0.2", "--t-end",
         "0.1", "--workers", "1", "--quiet"]


def test_sweep_sample_without_samples_or_seed(capsys):
    """The user audit's case: reut.sweep(sample=...) said '--sample needs --samples N'."""
    msg = _api_message(lambda: _sweep(sample=["mu_d=normal:0.7:0.1"]))
    assert msg.startswith("sample = ['mu_d=normal:0.7:0.1'] needs samples, the number of draws "
                          "(None given); allowed: samples=N, an integer from 1 to 1e7")
    msg = _api_message(lambda: _sweep(sample={"mu_d": ("normal", 0.7, 0.1)}, samples=3))
    assert "needs seed, the seed of the draws (None given)" in msg
    assert msg.endswith("allowed: seed=S, an integer >= 0")
    msg = _api_message(lambda: _sweep(grid=["P0=1:2:2"], samples=3))
    assert msg.startswith("samples = 3 and seed = None are given without a sample to draw; "
                          "allowed: them with sample=")
    # the command line says its options, as before
    err = _cli_error(capsys, SWEEP + ["--sample", "mu_d=normal:0.7:0.1"])
    assert "--sample needs --samples N (the number of draws)" in err
    err = _cli_error(capsys, SWEEP + ["--sample", "mu_d=normal:0.7:0.1", "--samples", "3"])
    assert "--sample needs --seed S (an integer)" in err
    err = _cli_error(capsys, SWEEP + ["--grid", "P0=1:2:2", "--samples", "3"])
    assert "--samples and --seed need at least one --sample NAME=..." in err


def test_sweep_axes_follow_and_store(tmp_path, capsys):
    from reut.sweep import parse_grid, parse_sample

    assert _api_message(lambda: parse_grid("P0=1:1:3")).startswith(
        "grid 'P0=1:1:3': START = STOP with 3 points")
    assert _api_message(lambda: parse_sample("k1=uniform:1:1")).startswith(
        "sample 'k1=uniform:1:1': LO = 1 >= HI = 1")
    assert _api_message(lambda: _sweep()).startswith(
        "a sweep needs at least one axis (grid = None, sample = None); allowed: grid=... or "
        "sample=...")
    assert "law cannot be sampled; allowed: a grid axis, e.g. grid=['law=martins,coulomb']" in \
        _api_message(lambda: _sweep(sample=["law=uniform:1:2"], samples=2, seed=1))
    msg = _api_message(lambda: _sweep(grid=["P0=1:2:2", "k1=0.5,0.6"], follow="up"))
    assert msg.startswith("follow = 'up' follows one grid axis; allowed: exactly one grid axis "
                          "and no sample (given: ")
    assert _api_message(lambda: _sweep(grid=["P0=5,-5"])).startswith(
        "grid value P0=-5 (of 'P0=5,-5'): ")
    bad = str(tmp_path / "x.txt")
    assert _api_message(lambda: _sweep(grid=["P0=1:2:2"], store=bad)).startswith(
        f"store {bad!r}: allowed suffixes .zarr")
    assert _api_message(lambda: _sweep(grid=["P0=1:2:2"], store="")).startswith(
        "store '' is an empty name")
    (tmp_path / "f.zarr").write_text("not a store")
    store = str(tmp_path / "f.zarr")
    assert _api_message(lambda: _sweep(grid=["P0=1:2:2"], store=store)) == (
        f"store {store!r} is a file, not a Zarr store; allowed: a new name, or overwrite=True "
        "to replace it")
    # the same conditions on the command line
    assert "--grid P0=1:1:3: START = STOP" in _cli_error(capsys, SWEEP + ["--grid", "P0=1:1:3"])
    err = _cli_error(capsys, SWEEP + ["--grid", "P0=1:2:2", "--grid", "k1=0.5,0.6", "--follow",
                                      "up"])
    assert "--follow up follows one grid axis; allowed: exactly one --grid and no --sample" in err
    assert "--grid P0=5,-5, its value P0=-5: " in _cli_error(capsys, SWEEP + ["--grid", "P0=5,-5"])
    err = _cli_error(capsys, SWEEP + ["--grid", "P0=1:2:2", "--out", store])
    assert f"--out {store!r} is a file, not a Zarr store; allowed: a new name, or --overwrite " \
           "to replace it" in err


def test_other_modules_name_keywords_in_python_and_options_on_the_command_line(capsys):
    from reut.continuum import rod_critical_loads
    from reut.cycles import orbit_from_simulation
    from reut.friction import require_rig
    from reut.linear_chain import _narrow_the_range

    # the friction rig missing (ziegler1952 has no v_p, mu_d, eps)
    ziegler = Column.preset("ziegler1952")
    msg = _api_message(lambda: require_rig(ziegler))
    assert "set them (e.g. FrictionReut(..., v_p=...)) or start from the bigoni2020" in msg
    err = _cli_error(capsys, ["simulate", "--preset", "ziegler1952", "--load", "friction",
                              "--P0", "1", "--alpha0", "0.1", "0.1", "--t-end", "0.01"])
    assert ("parameters v_p = mu_d = eps = None" in err
            and "set them (e.g. --set v_p=... --set mu_d=... --set eps=...) or start" in err)
    # a chain has no preset to start from: the rig's parameters are set, nothing else
    msg = _api_message(lambda: require_rig(RIG.to_chain()))
    assert "set them (e.g. FrictionReut(..., v_p=...))" in msg and "preset" not in msg
    # a stiff method for the exact Coulomb law
    msg = _api_message(lambda: simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0,
                                        t_end=0.01, method="rodas5p"))
    assert "(or a regularised law, e.g. FrictionReut(..., law='martins'), for the other" in msg
    err = _cli_error(capsys, ["simulate", "--load", "friction", "--law", "coulomb", "--method",
                              "rodas5p", "--P0", "15", "--alpha0", "-0.2", "-0.2", "--t-end",
                              "0.01"])
    assert "(or a regularised law, e.g. --law martins, for the other" in err
    # a damping below the range of the rod's chains
    msg = _api_message(lambda: rod_critical_loads("beck", eta=1e-16, links=(2, 4)))
    assert msg.endswith("allowed: 0 (undamped), 1e-15 to 1e6, or None (the limit of vanishing "
                        "damping)")
    err = _cli_error(capsys, ["rod", "beck", "--damping", "kelvin-voigt", "--eta", "1e-16",
                              "--links", "2", "4"])
    assert "--eta = 1e-16 is below 1e-15; allowed: 0 (undamped), 1e-15 to 1e6, or no --eta " \
           "(the limit of vanishing damping)" in err
    # a damping too light for the regime rule (the loads in EI/L^2)
    msg = _api_message(lambda: rod_critical_loads("beck", eta=1e-9))
    assert msg.endswith("; allowed: a larger eta, or eta=None (the limit of vanishing damping)")
    err = _cli_error(capsys, ["rod", "beck", "--damping", "kelvin-voigt", "--eta", "1e-9"],
                     status=1)
    assert err.rstrip().endswith("; allowed: a larger --eta, or the limit of vanishing damping "
                                 "(--damping kelvin-voigt without --eta)")
    # a simulation that does not settle on a cycle (3 N is below the flutter load, 5.547 N)
    msg = _api_message(lambda: orbit_from_simulation(RIG, Reut(1.0), 3.0, (0.01, 0.0),
                                                     t_end=0.5))
    assert msg.endswith("allowed: a load and a start that settle on a cycle, or a longer t_end")
    err = _cli_error(capsys, ["cycles", "--load", "reut", "--from-simulation", "--P0", "3",
                              "--alpha0", "0.01", "0", "--t-end", "0.5"], status=2)
    assert err.rstrip().endswith("or a longer --t-end")
    # the load range of the linear analysis
    assert _narrow_the_range() == "narrow the range (P_range)"
    token = COMMAND_LINE.set(True)
    try:
        assert _narrow_the_range() == "narrow the range (--range)"
    finally:
        COMMAND_LINE.reset(token)


def test_identify_decay_names_min_r2(tmp_path, capsys):
    """A free decay followed by a long quiet tail of sensor noise (as in
    test_identify_robust.py): R^2 falls below 0.9, and a lower threshold is offered."""
    import numpy as np

    from reut.identify import fit_free_decay, second_bar_inertia

    J, k, c = second_bar_inertia(RIG), 0.531, 0.012  # the rig's hinge, Appendix B
    wn, zeta = np.sqrt(k / J), c / (2.0 * np.sqrt(k * J))
    t = np.linspace(0.0, 16.0, 16000)
    y = 0.05 * np.exp(-zeta * wn * t) * np.cos(wn * np.sqrt(1.0 - zeta**2) * t)
    y += 2e-3 * np.random.default_rng(11).normal(size=t.size)
    msg = _api_message(lambda: fit_free_decay(t, y, J))
    assert "explains only R^2" in msg and "or a lower min_r2 may pass" in msg
    f = tmp_path / "tail.csv"
    np.savetxt(f, np.column_stack([t, y]), delimiter=",")
    err = _cli_error(capsys, ["identify", "decay", str(f)], status=1)
    assert "or a lower --min-r2 may pass" in err


def test_plot_sweep_names_var():
    xr = pytest.importorskip("xarray")
    import numpy as np

    from reut.plot import plot_sweep

    ds = xr.Dataset({"outcome": ("P0", np.array(["decay", "decay"])),
                     "period": ("P0", np.array([1.0, 2.0]))}, coords={"P0": [1.0, 2.0]})
    assert _api_message(lambda: plot_sweep(ds, "nope")).startswith(
        "var = 'nope' is not in the sweep; allowed: outcome, period")


def test_an_option_an_axis_replaces_is_noted(capsys):
    """An axis overrides the option of the same quantity (``reut sweep --help``); the
    override is said on stderr once the sweep has run (review of the sweeps: ``--R 5`` with a
    ``P0`` axis was dropped without a word), and a refused sweep still says one line."""
    argv = ["sweep", "--load", "friction", "--R", "5", "--alpha0", "-0.2", "-0.2", "--t-end",
            "0.02", "--workers", "1", "--quiet", "--grid", "P0=2,4", "--grid", "alpha2_0=0.1,0.2",
            "--set", "c1=1e-3", "--grid", "c=1e-3,2e-3"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "reut: note: --R 5 N is not used: the axis P0 gives it at every point" in err
    assert ("reut: note: --alpha0's value -0.2 rad for link 2 is not used: the axis alpha2_0 "
            "gives it at every point") in err
    assert "reut: note: --set c1=... is not used: the axis c gives it at every point" in err
    assert "link 1" not in err  # alpha1_0 is --alpha0's
    # a value out of range named with its axis as typed
    bad = [("P0=2,-1" if a == "P0=2,4" else a) for a in argv]
    assert "--grid P0=2,-1, its value P0=-1: " in _cli_error(capsys, bad)

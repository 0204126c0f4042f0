"""`reut identify decay` on ordinary and hostile records (issue 12, item 2).

Each test names the record it builds. The synthetic truth is the rig's hinge of Appendix B,
``k = 0.531 N m/rad`` and ``c = 0.012 N m s/rad``, with ``J = M22`` of the rig, unless a test
says otherwise.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from reut import Column, ConvergenceError, ParameterError
from reut.cli import main
from reut.identify import (
    MIN_R2,
    FreeDecayFit,
    _crossings,
    fit_free_decay,
    second_bar_inertia,
)

K_TRUE = 0.531  # [N m/rad], Appendix B
C_TRUE = 0.012  # [N m s/rad], Appendix B
J_RIG = second_bar_inertia(Column.preset("bigoni2020"))  # [kg m^2]


def decay(t, J=J_RIG, k=K_TRUE, c=C_TRUE, theta0=0.05):
    """Exact free decay of ``J x'' + c x' + k x = 0`` released from rest at ``theta0`` [rad]
    at ``t[0]``."""
    t = np.asarray(t, dtype=float) - t[0]
    wn = np.sqrt(k / J)
    zeta = c / (2 * np.sqrt(k * J))
    wd = wn * np.sqrt(1 - zeta**2)
    return theta0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def write_csv(path, t, y, fmt="{:.17g}", header="t [s],alpha2 [rad]"):
    lines = [header] if header else []
    lines += [f"{fmt.format(a)},{fmt.format(b)}" for a, b in zip(t, y, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def run(capfd, *args):
    """Exit status, stdout and stderr of ``reut ARGS``, captured at the file descriptors (so a
    library printing from C or Fortran would show)."""
    code = main([str(a) for a in args])
    out, err = capfd.readouterr()
    return code, out, err


def one_line_error(err: str, status_word: str = "error") -> str:
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"reut: {status_word}:"), err
    return err


# -- the examples of the issue ----------------------------------------------------------------


def test_fixed_decimal_record_ending_in_negative_zero(tmp_path, capfd):
    # a 20 s record logged with six decimals: the tail is 0.000000 / -0.000000 (signed zeros
    # that np.signbit took for crossings, giving NaN, LAPACK chatter and an internal error)
    t = np.linspace(0.0, 20.0, 4001)
    f = write_csv(tmp_path / "fixed.csv", t, -decay(t), fmt="{:.6f}")
    text = f.read_text()
    assert text.count(",-0.000000\n") > 100 and text.count(",0.000000\n") > 100
    code, out, err = run(capfd, "identify", "decay", f, "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)  # stdout is the JSON document and nothing else
    assert doc["accepted"] is True and doc["verdict"] == "accepted"
    assert doc["stiffness"] == pytest.approx(K_TRUE, rel=1e-4)
    assert doc["viscosity"] == pytest.approx(C_TRUE, rel=1e-3)
    assert doc["r_squared"] > 0.9999


def test_signed_zeros_and_flat_stretches_make_no_crossing():
    tau = np.linspace(0.0, 1.0, 12)
    u = np.array([1.0, 0.5, 0.0, -0.0, 0.0, -0.0, 0.0, -0.5, -1.0, -0.0, -0.0, 0.8])
    tc, peaks, _ = _crossings(tau, u, 0.01)
    # one crossing inside the flat zero stretch (between 0.5 and -0.5), one before 0.8
    assert tc.size == 2 and np.all(np.isfinite(tc))
    assert tau[1] < tc[0] < tau[7] and tau[8] < tc[1] < tau[11]
    assert peaks.tolist() == [1.0]
    # rounding-level wiggles inside the band are no crossings
    assert _crossings(tau, 1e-9 * np.sin(40 * tau), 0.01)[0].size == 0


def test_absolute_time_stamps(tmp_path, capfd):
    # t0 = 1e4 s (absolute time stamps): the amplitude referred to t = 0 overflowed to inf
    t = 1e4 + np.linspace(0.0, 1.5, 1500)
    y = decay(t)
    fit = fit_free_decay(t, y, J_RIG)
    assert fit.stiffness == pytest.approx(K_TRUE, rel=1e-9)
    assert fit.viscosity == pytest.approx(C_TRUE, rel=1e-8)
    assert fit.time_origin == 1e4
    # the amplitude and phase refer to the first sample: theta(t0) = A cos(phi) + theta_inf
    assert np.isfinite(fit.amplitude)
    assert fit.amplitude * np.cos(fit.phase) + fit.offset == pytest.approx(0.05, rel=1e-9)
    # the same record shifted to start at 0 gives the same fit
    zero = fit_free_decay(t - t[0], y, J_RIG)
    assert zero.amplitude == pytest.approx(fit.amplitude, rel=1e-9)
    f = write_csv(tmp_path / "abs.csv", t, y)
    code, out, err = run(capfd, "identify", "decay", f, "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["time_origin"] == 1e4 and doc["units"]["time_origin"] == "s"
    assert doc["amplitude"] == pytest.approx(fit.amplitude, rel=1e-9)


def test_inertia_1e308_refused(tmp_path, capfd):
    t = np.linspace(0.0, 1.5, 1500)
    f = write_csv(tmp_path / "decay.csv", t, decay(t))
    code, out, err = run(capfd, "identify", "decay", f, "--inertia", "1e308", "--json")
    assert code == 2 and out == ""
    one_line_error(err)
    assert "--inertia" in err and "magnitude 1e-15 to 1e+15" in err and "[kg m^2]" in err
    with pytest.raises(ParameterError, match="inertia = 1e[+]?308 is out of range"):
        fit_free_decay(t, decay(t), 1e308)
    # an inertia inside the range whose hinge is outside it: refused, never inf
    code, out, err = run(capfd, "identify", "decay", f, "--inertia", "1e15", "--json")
    assert code == 2 and out == ""
    line = one_line_error(err)
    assert "identified stiffness k2" in line and "decay.csv" in err
    # the message names the input (the inertia) and the inertias this record allows
    assert "inertia = 1e+15 kg m^2 gives" in line and "allowed: an inertia from" in line


def test_growing_oscillation_rejected(tmp_path, capfd):
    # theta = 0.01 exp(+t) cos(20 t): a flutter-like growth, not a free decay
    t = np.linspace(0.0, 1.5, 1500)
    y = 0.01 * np.exp(t) * np.cos(20 * t)
    with pytest.raises(ConvergenceError, match="not a free decay: the oscillation grows"):
        fit_free_decay(t, y, J_RIG)
    fit = fit_free_decay(t, y, J_RIG, check=False)
    assert not fit.accepted and "grows" in fit.verdict
    assert fit.damping_ratio == pytest.approx(-1.0 / np.hypot(20.0, 1.0), rel=1e-6)
    f = write_csv(tmp_path / "grow.csv", t, y)
    code, out, err = run(capfd, "identify", "decay", f, "--json")
    assert code == 1 and out == ""
    one_line_error(err, "fit rejected")
    assert "grow.csv" in err and "not a free decay" in err and "[1/s]" in err


def test_pure_noise_rejected(tmp_path, capfd):
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.5, 1500)
    y = rng.normal(size=t.size)
    with pytest.raises(ConvergenceError, match="not a free decay"):
        fit_free_decay(t, y, J_RIG)
    fit = fit_free_decay(t, y, J_RIG, check=False)
    assert not fit.accepted and fit.r_squared < 0.1
    f = write_csv(tmp_path / "noise.csv", t, y)
    code, out, err = run(capfd, "identify", "decay", f)
    assert code == 1 and out == ""
    assert "not a free decay" in one_line_error(err, "fit rejected")
    assert f"at least {MIN_R2:g} required" in err


def test_dev_zero_finishes_quickly(capfd):
    start = time.perf_counter()
    code, out, err = run(capfd, "identify", "decay", "/dev/zero")
    assert time.perf_counter() - start < 5.0
    assert code == 2 and out == ""
    assert "'/dev/zero' is a character device" in one_line_error(err)
    assert "regular file" in err


def test_clean_synthetic_decay_identifies_the_truth(tmp_path, capfd):
    # truth 1: the rig's hinge k = 0.531 N m/rad, c = 0.012 N m s/rad, J = M22
    t = np.linspace(0.0, 1.5, 1500)
    fit = fit_free_decay(t, decay(t), J_RIG)
    assert fit.accepted and fit.verdict == "accepted"
    assert fit.stiffness == pytest.approx(K_TRUE, rel=1e-9)
    assert fit.viscosity == pytest.approx(C_TRUE, rel=1e-8)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)
    assert fit.oscillations >= 2 and fit.decay_rate > 0
    # truth 2: a stiff, lightly damped hinge k = 40 N m/rad, c = 2e-4 N m s/rad,
    # J = 1e-4 kg m^2, jittered sampling, absolute time stamps, an offset of 0.01 rad and
    # noise of 1e-5 rad
    J2, k2, c2 = 1e-4, 40.0, 2e-4
    rng = np.random.default_rng(5)
    t2 = 3600.0 + np.sort(rng.uniform(0.0, 0.5, 4000))
    y2 = decay(t2, J2, k2, c2, theta0=0.02) + 0.01 + 1e-5 * rng.normal(size=t2.size)
    fit2 = fit_free_decay(t2, y2, J2)
    assert fit2.stiffness == pytest.approx(k2, rel=1e-5)
    assert fit2.viscosity == pytest.approx(c2, rel=2e-2)
    assert abs(fit2.viscosity - c2) < 4 * fit2.viscosity_std
    assert fit2.offset == pytest.approx(0.01, abs=1e-6)
    # the command line: verdict and goodness numbers, with units in brackets
    f = write_csv(tmp_path / "clean.csv", t, decay(t))
    code, out, err = run(capfd, "identify", "decay", f)
    assert code == 0 and err == ""
    assert out.startswith(f"free decay of {str(f)!r}: accepted (R^2 = 1 >= 0.9")
    for piece in ("[N m/rad]", "[N m s/rad]", "[1/s]", "[rad/s]", "[s]", "[rad]", "[kg m^2]",
                  "oscillations >= 2"):  # fmt: skip
        assert piece in out, piece
    code, out, _ = run(capfd, "identify", "decay", f, "--json")
    doc = json.loads(out)
    assert doc["stiffness"] == pytest.approx(K_TRUE, rel=1e-9)
    assert doc["viscosity"] == pytest.approx(C_TRUE, rel=1e-8)
    assert doc["thresholds"] == {"min_r_squared": 0.9, "min_oscillations": 2.0,
                                 "decay_significance": 3.0}  # fmt: skip
    assert set(doc["units"]) >= set(FreeDecayFit.__dataclass_fields__)


# -- every kind of bad record: one line naming the file, exit 2 --------------------------------


def _bad_files(tmp_path):
    t = np.linspace(0.0, 1.5, 200)
    y = decay(t)
    good = [f"{a:.6f},{b:.6f}" for a, b in zip(t, y, strict=True)]
    cases = {}

    def add(name, data: bytes | str, *words):
        p = tmp_path / name
        p.write_bytes(data if isinstance(data, bytes) else data.encode())
        cases[name] = (p, words)

    add("empty.csv", b"", "is empty")
    add("header_only.csv", "t,alpha\n", "0 data rows", "at least 20")
    add("binary.csv", bytes(range(256)) * 8, "binary", "NUL")
    add("latin1.csv", "t,\xe9\n".encode("latin-1") + "\n".join(good).encode(), "not UTF-8")
    add("nan.csv", "t,a\n" + "\n".join(good[:50] + ["0.26,nan"] + good[50:]), "line 52",
        "'nan' is not finite")  # fmt: skip
    add("inf.csv", "t,a\n" + "\n".join(good[:9] + ["0.1,-inf"]), "line 11", "not finite")
    add("overflow.csv", "t,a\n" + "\n".join(["1e999,0.1"] + good), "line 2",
        "largest double")  # fmt: skip
    add("text.csv", "t,a\n" + "\n".join(good[:5] + ["0.1,abc"] + good[5:]), "line 7",
        "'abc' is not a number")  # fmt: skip
    add("underscore.csv", "t,a\n" + "\n".join(["0_5,0.1"] + good), "'0_5' is not a number")
    add("ragged.csv", "t,a\n" + "\n".join(good[:5] + ["0.1"] + good[5:]), "line 7",
        "1 comma-separated fields")  # fmt: skip
    back = good[:30] + [good[10]] + good[31:]
    add("backwards.csv", "t,a\n" + "\n".join(back), "line 32", "strictly increasing")
    add("few.csv", "t,a\n" + "\n".join(good[:5]), "5 data rows", "at least 20")
    return cases


def test_bad_files_one_line_each(tmp_path, capfd):
    for name, (path, words) in _bad_files(tmp_path).items():
        code, out, err = run(capfd, "identify", "decay", path, "--json")
        assert code == 2 and out == "", (name, err)
        one_line_error(err)
        assert str(path) in err, (name, err)
        for w in words:
            assert w in err, (name, w, err)


def test_not_regular_or_too_large(tmp_path, capfd):
    from reut.cli_identify import MAX_RECORD_BYTES

    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:  # sparse: no disk used
        fh.truncate(MAX_RECORD_BYTES + 1)
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    for path, words in ((tmp_path, ("is a directory",)), (fifo, ("is a named pipe",)),
                        (big, (f"more than the limit of {MAX_RECORD_BYTES}", "32 MiB")),
                        (tmp_path / "none.csv", ("does not exist",))):  # fmt: skip
        start = time.perf_counter()
        code, out, err = run(capfd, "identify", "decay", path)
        assert time.perf_counter() - start < 5.0
        assert code == 2 and out == "", err
        one_line_error(err)
        for w in words:
            assert w in err, (path, err)
    code, _, err = run(capfd, "identify", "decay", "")
    assert code == 2 and "name is empty" in one_line_error(err)


def test_bad_columns_and_options(tmp_path, capfd):
    t = np.linspace(0.0, 1.5, 200)
    f = write_csv(tmp_path / "d.csv", t, decay(t))
    for args, words in ((["--angle-col", "5"], "--angle-col = 5 is out of range; allowed: 0 to 1"),
                        (["--t-col", "-1"], "--t-col = '-1' is not a column index"),
                        (["--angle-col", "1_0"], "--angle-col = '1_0' is not a column index"),
                        (["--t-col", "1"], "both 1"),
                        (["--min-r2", "0"], "--min-r2 = 0.0 is out of range"),
                        (["--inertia", "-1"], "inertia = -1.0 is out of range"),
                        (["--inertia", "1e-300"], "magnitude 1e-15 to 1e+15")):  # fmt: skip
        code, out, err = run(capfd, "identify", "decay", f, *args)
        assert code == 2 and out == "", err
        assert words in one_line_error(err), (args, err)


def test_too_few_oscillations_exit_1(tmp_path, capfd):
    # one and a half periods of the rig's decay: a clean record, but too short to judge
    t = np.linspace(0.0, 0.55, 300)
    f = write_csv(tmp_path / "short.csv", t, decay(t))
    code, out, err = run(capfd, "identify", "decay", f)
    assert code == 1 and out == ""
    assert "fewer than two oscillations" in one_line_error(err, "fit rejected")
    assert "short.csv" in err


def test_headerless_and_commented_records(tmp_path, capfd):
    # np.savetxt's '# ...' header, no header at all, CRLF line ends, a UTF-8 byte-order mark
    t = np.linspace(0.0, 1.5, 1500)
    y = decay(t)
    rows = "\r\n".join(f"{float(a)!r}, {float(b)!r}" for a, b in zip(t, y, strict=True))
    for name, text in (("comment.csv", "# t [s], alpha2 [rad]\n" + rows),
                       ("bare.csv", rows), ("bom.csv", "\ufefft,alpha\r\n" + rows)):  # fmt: skip
        p = tmp_path / name
        p.write_text(text, encoding="utf-8")
        code, out, err = run(capfd, "identify", "decay", p, "--json")
        assert code == 0 and err == "", (name, err)
        assert json.loads(out)["stiffness"] == pytest.approx(K_TRUE, rel=1e-9), name


# -- the Python API -----------------------------------------------------------------------------


def test_api_rejects_wrong_types_and_ranges():
    t = np.linspace(0.0, 1.5, 200)
    y = decay(t)
    for args, match in (((["a"] * 200, y, J_RIG), "array of real numbers"),
                        ((t, y + 0j, J_RIG), "array of real numbers"),
                        ((t, y, True), "not a number"),
                        ((t, y, float("nan")), "inertia"),
                        ((t * 1e-20, y, J_RIG), "duration"),
                        ((t, y * 1e300, J_RIG), "largest [|]angle[|]"),
                        ((t, np.where(t > 1, np.inf, y), J_RIG), r"angle\[\d+\] = inf"),
                        ((t[:10], y[:10], J_RIG), "equal length >= 20")):  # fmt: skip
        with pytest.raises(ParameterError, match=match):
            fit_free_decay(*args)
    with pytest.raises(ParameterError, match="min_r2"):
        fit_free_decay(t, y, J_RIG, min_r2=1.5)
    with pytest.raises(ParameterError, match="check"):
        fit_free_decay(t, y, J_RIG, check="yes")
    with pytest.raises(ConvergenceError, match="constant"):
        fit_free_decay(t, np.zeros_like(t), J_RIG)


def test_long_quiet_tail_and_min_r2():
    # the rig's decay followed by 15 s of sensor noise of 2e-3 rad: the fit is right, R^2 is
    # below 0.9 (the tail's noise), and a lower threshold accepts it
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 16.0, 16000)
    y = decay(t) + 2e-3 * rng.normal(size=t.size)
    with pytest.raises(ConvergenceError, match="explains only R\\^2"):
        fit_free_decay(t, y, J_RIG)
    fit = fit_free_decay(t, y, J_RIG, min_r2=0.5)
    assert fit.stiffness == pytest.approx(K_TRUE, rel=2e-3)
    assert fit.viscosity == pytest.approx(C_TRUE, rel=5e-2)


def test_a_record_not_separated_by_commas_and_a_load_not_of_a_buckling_test_are_said_so(
        tmp_path, capfd):
    """A review's finds: a semicolon-separated record was refused as '--angle-col = 1 is out of
    range; allowed: 0 to 0' without the cause; an unknown load listed the nonconservative
    loads as allowed, then refused them."""
    from reut.identify import stiffness_from_buckling

    t = np.linspace(0.0, 1.5, 300)
    f = tmp_path / "semi.csv"
    f.write_text("t;alpha\n" + "".join(f"{a};{b}\n" for a, b in zip(t, decay(t), strict=True)))
    code, _, err = run(capfd, "identify", "decay", f)
    assert code == 2
    assert "are its values separated by commas?" in one_line_error(err)
    rig = Column.preset("bigoni2020")
    for load, why in (("nope", "is not a load"), ("reut", "has no quasi-static bifurcation")):
        with pytest.raises(ParameterError, match=f"load = '{load}' {why}; allowed: 'dead', "
                                                 "'contact'"):
            stiffness_from_buckling(rig, 1.0, load)


def test_a_tiny_first_bar_is_said_to_be_beyond_double_precision_not_a_load_range(capfd):
    """``--set l1=1e-14`` (in range alone) was refused as 'load range Pmax = 1e+20', a range
    the user never gave: the search is held to 1e15 N, and the column's scales are named."""
    code, _, err = run(capfd, "identify", "buckling", "--P", "10", "--set", "l1=1e-14")
    assert code == 1 and "Pmax" not in err
    assert "span too many orders of magnitude" in one_line_error(err, "numerical failure")


def test_a_record_of_subnormal_angles_is_refused():
    # 0.1 e^(-0.5 t) cos(6 pi t) times 1e-320 was "accepted" with A = 1e-321 rad and a
    # residual of both 0 rad and 0.0014 of A (hostile review): angles below 1e-15 rad are
    # beyond what the fit resolves
    t = np.arange(1000) * 0.01
    y = 0.1 * np.exp(-0.5 * t) * np.cos(6 * np.pi * t)
    with pytest.raises(ParameterError, match=r"the largest \|angle\| = .* of magnitude 1e-15"):
        fit_free_decay(t, y * 1e-320, J_RIG)
    assert fit_free_decay(t, y, J_RIG).stiffness > 0


def test_clipped_record_is_censored_not_fitted(tmp_path, capfd):
    # a saturated sensor: the rig's decay (truth k = 0.531 N m/rad, c = 0.012 N m s/rad,
    # Appendix B) clipped at half its first amplitude, both sides. Fitted to the rail values
    # too it gave c2 = 0.0092 (23 % low) with R^2 = 0.967, accepted; censored, the truth.
    t = np.linspace(0.0, 3.0, 3001)
    y = np.clip(decay(t, theta0=0.3), -0.15, 0.15)
    fit = fit_free_decay(t, y, J_RIG)
    assert fit.accepted
    assert fit.clipped_samples == np.count_nonzero(np.abs(y) == 0.15) > 100
    assert fit.viscosity == pytest.approx(C_TRUE, rel=1e-6)
    assert fit.stiffness == pytest.approx(K_TRUE, rel=1e-8)
    # clipped on one side only, a lightly damped hinge (c = 0.0012 N m s/rad): it was 3.4x low
    y1 = np.minimum(decay(t, c=0.1 * C_TRUE, theta0=0.3), 0.2)
    fit1 = fit_free_decay(t, y1, J_RIG)
    assert fit1.clipped_samples == np.count_nonzero(y1 == 0.2)
    assert fit1.viscosity == pytest.approx(0.1 * C_TRUE, rel=1e-6)
    # a spike above the rail, or a rail that flickers by one count of a quantised record,
    # hid it (c2 25 % and 20 % low; hostile review)
    spiked = y.copy()
    spiked[1200] = 0.2
    assert fit_free_decay(t, spiked, J_RIG).viscosity == pytest.approx(C_TRUE, rel=2e-3)
    q = 1e-4
    flicker = np.round(y / q) * q
    at = np.flatnonzero(flicker == flicker.max())
    flicker[at[::2]] -= q
    assert fit_free_decay(t, flicker, J_RIG).viscosity == pytest.approx(C_TRUE, rel=2e-3)
    # an unclipped record loses no sample, and the command line says what it left out
    assert fit_free_decay(t, decay(t), J_RIG).clipped_samples == 0
    f = write_csv(tmp_path / "clipped.csv", t, y)
    code, out, err = run(capfd, "identify", "decay", f)
    assert code == 0 and err == ""
    assert (f"3001 samples, {fit.clipped_samples} of them at the record's largest or smallest "
            "value left out of the fit (a saturated sensor)") in out


def test_header_units_other_than_si_are_refused(tmp_path, capfd):
    # a time column in ms was read as seconds: k2 = 5.3e-7 instead of 0.531 N m/rad
    # (Appendix B's hinge), accepted with R^2 = 1 (hostile review)
    t = np.linspace(0.0, 1.5, 1500)
    for header, match in (("t [ms],alpha2 [rad]", "the time column (--t-col 0) is headed "
                                                  "'t [ms]', in 'ms'; allowed: the time in "
                                                  "seconds"),
                          ("time (s),angle (deg)", "the rotation column (--angle-col 1) is "
                                                   "headed 'angle (deg)', in 'deg'"),
                          # ISO 80000's quantity/unit and a unit after an underscore, read
                          # as seconds before (hostile review of the experiment side)
                          ("t/ms,alpha2/rad", "headed 't/ms', in 'ms'"),
                          ("time_ms,alpha_2", "headed 'time_ms', in 'ms'")):
        f = write_csv(tmp_path / "u.csv", t * (1e3 if "ms" in header else 1.0), decay(t),
                      header=header)
        code, out, err = run(capfd, "identify", "decay", f)
        assert code == 2 and out == "" and match in one_line_error(err), err
    for header in ("t [s],alpha2 [rad]", "time (sec),angle (rad)", "t,alpha2",  # SI or none
                   "t [seconds],alpha2 [radians]", "t/s,alpha2/rad", "t_s,alpha_2"):
        code, out, err = run(capfd, "identify", "decay",
                             write_csv(tmp_path / "s.csv", t, decay(t), header=header))
        assert code == 0 and err == "", (header, err)
    # a wrong unit without a header: the column's k2 (the preset's) is named beside it
    code, out, err = run(capfd, "identify", "decay",
                         write_csv(tmp_path / "n.csv", t * 1e3, decay(t), header=""))
    assert code == 0 and "reut: note: the identified k2 = 5.31e-07 N m/rad is 1e-06 times " \
                         "the column's k2 = 0.531 N m/rad: are the times in seconds" in err


def test_residuals_that_are_not_white_widen_the_errors_and_say_so(tmp_path, capfd):
    # the rig's decay (truth k = 0.531 N m/rad, c = 0.012 N m s/rad) with a second mode at
    # 2.6 Hz of 10 % of its amplitude: c2 21 % low, accepted with R^2 = 0.991 and a standard
    # error of 1/50 of the error (hostile review). Now the error is within 2 of them, and a
    # note says why; white noise keeps d near 2, no note and the same errors
    t = np.arange(0.0, 3.0, 0.002)
    y = decay(t, theta0=0.1) + 0.01 * np.exp(-0.5 * t) * np.sin(2 * np.pi * 2.6 * t)
    fit = fit_free_decay(t, y, J_RIG)
    assert fit.accepted and fit.durbin_watson < 0.01
    assert abs(fit.viscosity - C_TRUE) < 2 * fit.viscosity_std
    assert fit.model_note.startswith("the residuals are correlated (Durbin-Watson d = ")
    code, out, err = run(capfd, "identify", "decay", write_csv(tmp_path / "m.csv", t, y))
    assert code == 0 and err.startswith("reut: note: the residuals are correlated")
    rng = np.random.default_rng(3)
    white = fit_free_decay(t, decay(t, theta0=0.1) + 1e-3 * rng.normal(size=t.size), J_RIG)
    assert 1.8 < white.durbin_watson < 2.2 and white.model_note == ""
    assert abs(white.viscosity - C_TRUE) < 3 * white.viscosity_std
    exact = fit_free_decay(t, decay(t), J_RIG)  # rounding only: no note
    assert exact.model_note == "" and exact.viscosity == pytest.approx(C_TRUE, rel=1e-8)


def test_an_aliased_or_masked_record_is_refused():
    # sampled at 4 Hz, the rig's 2.36 Hz decay fits a 1.64 Hz one with R^2 = 1: k2 51 % low
    # (hostile review); 2.4 samples per fitted period are refused
    ts = np.arange(0.0, 6.0, 0.25)
    with pytest.raises(ConvergenceError, match=r"sampled 2.4\d* times a period \(at least 5 "
                                               r"required\): an aliased record"):
        fit_free_decay(ts, decay(ts, theta0=0.1), J_RIG)
    t = np.linspace(0.0, 1.5, 1500)
    with pytest.raises(ParameterError, match="angle is a masked array with masked samples"):
        fit_free_decay(t, np.ma.masked_array(decay(t), t > 1.0), J_RIG)
    # R^2 that rounds to the threshold is shown in full, not as "1 (at least 1 required)"
    rng = np.random.default_rng(0)
    noisy = decay(t) + 1e-7 * rng.normal(size=t.size)
    with pytest.raises(ConvergenceError, match=r"explains only R\^2 = 0\.9999\d{5,} of its "
                                               r"variance \(at least 1 required"):
        fit_free_decay(t, noisy, J_RIG, min_r2=1.0)


def test_a_record_with_old_mac_line_endings_is_read(tmp_path, capfd):
    """Lone CR line endings (old Mac OS) read as lines, as CR LF are (hostile review: the
    file was one line, "'0.1\\r0.002' is not a number")."""
    t = np.linspace(0.0, 1.5, 1500)
    f = write_csv(tmp_path / "lf.csv", t, decay(t), header="t,alpha2")
    cr = tmp_path / "cr.csv"
    cr.write_bytes(Path(f).read_bytes().replace(b"\n", b"\r"))
    results = [run(capfd, "identify", "decay", name) for name in (f, str(cr))]
    assert results[0][0] == 0 and results[0][1] == results[1][1].replace("cr.csv", "lf.csv")

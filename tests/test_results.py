"""Outcome classification as a pure function, on synthetic signals; Trajectory output."""

from __future__ import annotations

import csv
import io
import json
import math
import re

import numpy as np
import pytest

from reut import FrictionReut, ParameterError, Trajectory, classify_outcome, simulate
from reut.results import CSV_COLUMNS, OUTCOMES

T = np.linspace(0.0, 10.0, 10001)


def _classify(a1, a2=None, status="completed", t_final=10.0, **kw):
    a2 = a1 if a2 is None else a2
    return classify_outcome(T, a1, a2, 0.1 * a1, status, t_final, **kw)


def test_steady_oscillation_is_a_limit_cycle_with_its_amplitude_and_period():
    period, amp = 0.8, 0.3
    a1 = 0.05 + amp * np.sin(2 * math.pi * T / period)
    a2 = 0.5 * amp * np.cos(2 * math.pi * T / period)
    out = _classify(a1, a2)
    assert out.outcome == "limit_cycle"
    assert out.period == pytest.approx(period, rel=1e-6)
    assert out.amplitude_alpha1 == pytest.approx(amp, rel=1e-4)
    assert out.amplitude_alpha2 == pytest.approx(0.5 * amp, rel=1e-4)
    assert out.amplitude_head_y == pytest.approx(0.1 * amp, rel=1e-4)
    assert out.off_blade_time is None


def test_transient_then_steady_is_a_limit_cycle():
    a1 = (0.3 + 0.2 * np.exp(-T)) * np.sin(2 * math.pi * T / 0.7)
    assert _classify(a1).outcome == "limit_cycle"


def test_decay_needs_a_cycle_that_fits_in_a_window_when_the_motion_oscillates():
    """An oscillation whose cycle outlasts the windows is transient (their ranges are parts
    of a cycle); a monotone decay has no cycle and stays a decay however short the run."""
    from reut import Column, Reut

    rig = Column.preset("bigoni2020")
    # the 60 N friction column over 2 s: cycle 0.91 s, windows 0.5 s (docs/dynamics.md)
    short = simulate(rig, FrictionReut(P0=60.0), (-0.3, -0.3), t_end=2.0)
    assert short.outcome == "transient" and "a cycle of the motion lasts" in short.message
    # heavily damped, below flutter: alpha1 falls from 0.1 rad without crossing its mean
    creep = simulate(rig.replace(c1=2.0, c2=2.0), Reut(2.0), (0.1, 0.1), t_end=3.0)
    assert creep.outcome == "decay", creep.message
    # the same rule on samples: a decaying sine of period 2 s in 0.5-s windows, and a ramp
    t = np.linspace(0.0, 2.0, 2001)
    wave = 0.3 * np.exp(-0.2 * t) * np.sin(np.pi * t + 0.3)
    out = classify_outcome(t, wave, wave, wave, "completed", 2.0)
    assert out.outcome == "transient"
    ramp = 0.1 * np.exp(-2.0 * t)
    assert classify_outcome(t, ramp, ramp, ramp, "completed", 2.0).outcome == "decay"


def test_beating_bounded_oscillation_is_a_limit_cycle_not_a_decay():
    """Two frequencies beating every 2.4 s: cycle amplitudes swing, the motion is bounded."""
    for phase in (0.0, 1.0, 2.0, 3.0):
        a1 = 0.2 * np.sin(2 * math.pi * T / 0.8) + 0.1 * np.sin(2 * math.pi * T / 0.6 + phase)
        assert _classify(a1).outcome == "limit_cycle"


def test_few_cycles_are_flagged_in_the_message():
    a1 = 0.3 * np.sin(2 * math.pi * T / 2.2)  # two crossings in the last 5 s, one in 2.5 s
    out = _classify(a1)
    assert out.outcome == "limit_cycle" and "longer run" in out.message
    assert out.period == pytest.approx(2.2, rel=1e-3)


def test_decaying_oscillation_decays():
    out = _classify(0.2 * np.exp(-0.5 * T) * np.cos(8 * T))
    assert out.outcome == "decay" and out.period is None and out.amplitude_alpha1 is None


def test_rest_at_a_buckled_equilibrium_decays():
    out = _classify(0.4 + 1e-9 * np.cos(8 * T))
    assert out.outcome == "decay" and "at rest" in out.message


def test_growing_oscillation_below_alpha_max_is_transient_not_diverged():
    """Growth below alpha_max does not establish unbounded growth: run longer to classify."""
    out = _classify(1e-4 * np.exp(0.5 * T) * np.cos(8 * T))
    assert out.outcome == "transient" and out.period is None
    assert "still growing at t_end = 10 s" in out.message and "run longer" in out.message


def test_a_steady_trend_slower_than_the_tolerance_is_growth_or_decay_not_a_cycle():
    """An amplitude that changes by less than the 5 % tolerance a window, the same way in
    every window (after the first, which holds the start) without levelling off, decays or
    grows (review of the sweeps: near a Hopf point such runs were limit cycles). Here 4 % and
    0.3 % a 2.5-s window, an exponential envelope exp(+-s t) with exp(2.5 s) = 0.96, 1.003."""
    for rate, outcome in ((math.log(0.96) / 2.5, "decay"), (math.log(1.003) / 2.5, "transient")):
        out = _classify(0.01 * np.exp(rate * T) * np.sin(2 * math.pi * T / 0.8))
        assert out.outcome == outcome, out.message
        assert "without levelling off" in out.message
        said = re.search(r"by ([0-9.]+) % a window", out.message)
        assert said and float(said[1]) == pytest.approx(100 * abs(math.expm1(2.5 * rate)),
                                                        rel=0.1)
    # settling on a cycle levels off: the changes a window fall to a quarter (a rate of
    # ln 4 / 2.5 s)
    env = 0.3 * (1.0 - 0.4 * np.exp(-math.log(4.0) / 2.5 * T))
    assert _classify(env * np.sin(2 * math.pi * T / 0.8)).outcome == "limit_cycle"
    # but settling too slowly to tell (the changes 0.9 times the last a window): transient
    env = 0.3 * (1.0 - 0.2 * np.exp(-0.1 / 2.5 * T))
    out = _classify(env * np.sin(2 * math.pi * T / 0.8))
    assert out.outcome == "transient" and "without levelling off" in out.message


def test_the_reut_column_below_its_hopf_point_decays_above_it_grows():
    """The bigoni2020 column under the ideal Reut load, 10 s from alpha = (0.01, 0) rad: its
    Hopf point is supercritical at 5.547 N (``reut cycles --load reut --from-hopf``; Eq. (14)'s
    flutter load), so that no cycle exists below it. At 5.5 N the amplitude falls 4.3 % a
    window, at 5.55 N it rises 0.28 %: neither is a limit cycle."""
    from reut import Column, Reut, flutter_load

    col = Column.preset("bigoni2020")
    assert 5.5 < flutter_load(col, "reut") < 5.55
    below = simulate(col, Reut(5.5), (0.01, 0.0), t_end=10.0)
    above = simulate(col, Reut(5.55), (0.01, 0.0), t_end=10.0)
    assert below.outcome == "decay" and "fell in each of the last 3" in below.message
    assert above.outcome == "transient" and "rose in each of the last 3" in above.message


def test_a_growth_below_the_amplitude_at_rest_is_not_at_rest():
    """Below REST_AMPLITUDE (1e-6 rad) a motion that grows is ``transient``, still growing,
    not ``decay`` (review of the report: a swept-up run above the flutter load, starting from
    the nearly straight end of one that decayed, grew fivefold to 1e-6 rad and was marked
    decay). One that falls is at rest; round-off below REST_FLOOR times it is not judged."""
    from reut.results import REST_AMPLITUDE, REST_FLOOR

    wave = np.sin(2 * math.pi * T / 0.6)
    out = _classify(1e-7 * np.exp(0.16 * T) * wave)  # x5 over 10 s: 1e-7 -> 5e-7 rad
    assert out.outcome == "transient" and "still below the amplitude at rest" in out.message
    assert _classify(5e-7 * np.exp(-0.16 * T) * wave).outcome == "decay"
    tiny = 0.1 * REST_FLOOR * REST_AMPLITUDE
    assert _classify(tiny * np.exp(0.16 * T) * wave).outcome == "decay"
    # the column itself, 10 s under the Reut load from 1e-7 rad: 6 N (above the Hopf point
    # at 5.547 N) grows, 5 N decays, whatever the small size
    from reut import Column, Reut

    col = Column.preset("bigoni2020")
    above = simulate(col, Reut(6.0), (1e-7, 0.0), t_end=10.0)
    assert above.outcome == "transient" and above.amplitude_alpha1 is None, above.message
    assert simulate(col, Reut(5.0), (1e-7, 0.0), t_end=10.0).outcome == "decay"


def test_beats_longer_than_a_window_are_a_limit_cycle_not_growth_or_decay():
    """Amplitude modulated with a 5-s beat: the 2.5-s windows alternate high and low."""
    for phase in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi):
        env = 1.0 + 0.3 * np.sin(2 * math.pi * T / 5.0 + phase)
        out = _classify(0.2 * env * np.sin(2 * math.pi * T / 0.3))
        assert out.outcome == "limit_cycle", (phase, out.message)


def test_growth_must_exceed_every_earlier_window():
    """A steady amplitude that only recovers from a dip is no growth."""
    env = np.where((T > 5.0) & (T < 7.5), 0.8, 1.0)
    out = _classify(0.2 * env * np.sin(2 * math.pi * T / 0.3))
    assert out.outcome == "limit_cycle" and "beating" in out.message
    env = np.where(T > 7.5, 1.2, 1.0)
    assert _classify(0.2 * env * np.sin(2 * math.pi * T / 0.3)).outcome == "transient"


def test_quasi_periodic_ziegler_column_at_marginal_stability_is_bounded():
    """Review case: ziegler1952 under Reut(1.0) beats with a flat envelope; not diverged."""
    from reut import Column, Reut

    tr = simulate(Column.preset("ziegler1952"), Reut(1.0), (0.01, 0.01), t_end=100.0)
    quarters = [np.max(np.abs(q)) for q in np.array_split(tr.alpha1, 4)]
    assert max(quarters) < 1.1 * min(quarters)  # bounded: the peaks per quarter are flat
    assert tr.outcome == "limit_cycle", tr.message
    assert "beating" in tr.message


def test_short_frictional_run_still_growing_is_transient():
    """1 s at 15 N from +0.1 rad: a flutter not yet saturated is no divergence."""
    from reut import Column

    tr = simulate(Column.preset("bigoni2020"), FrictionReut(P0=15.0), (0.1, 0.1), t_end=1.0)
    assert tr.outcome == "transient", tr.message
    assert "still growing at t_end = 1 s" in tr.message and "run longer" in tr.message


def test_few_crossings_look_at_the_amplitude_not_decay_by_default():
    """Without two mean-crossings the trend still decides: decay, or transient otherwise."""
    assert _classify(0.4 + 0.1 * np.exp(-T)).outcome == "decay"
    drift = _classify(0.4 - 0.02 * T)  # steady slope: neither rest nor oscillation
    assert drift.outcome == "transient" and "mean-crossings" in drift.message
    assert _classify(1e-4 * np.exp(T)).outcome == "transient"
    slow = _classify(0.3 * np.sin(2 * math.pi * T / 30.0))  # period longer than the run
    assert slow.outcome == "transient"


def test_window_half_ranges_equal_those_taken_window_by_window():
    """The half-ranges of the classification's windows by two ``reduceat`` calls are the
    numbers of ``_half_range`` over each window's slice, bit for bit: adjacent windows, a gap
    (a window left out), an overlap by one sample and a last window to the end."""
    from reut.results import _half_range, _window_half_ranges, _windows

    rng = np.random.default_rng(7)
    x = rng.normal(size=1001)
    t = np.linspace(0.0, 10.0, 1001)
    for windows in (_windows(t, 2.5), _windows(t, 3.0),
                    [slice(0, 200), slice(300, 500), slice(499, 800), slice(800, 1001)],
                    [slice(10, 12), slice(12, 990)]):
        assert _window_half_ranges(x, windows) == [_half_range(x[w]) for w in windows]
    column = np.ascontiguousarray(rng.normal(size=(1001, 3)))[:, 1]  # a strided view
    ws = _windows(t, 2.5)
    assert _window_half_ranges(column, ws) == [_half_range(column[w]) for w in ws]


@pytest.mark.parametrize("kw, match", [
    ({"steady_fraction": 0.0}, "steady_fraction = 0.0 is out of range; allowed: "),
    ({"steady_fraction": 0.6}, r"steady_fraction = 0.6 is out of range; allowed: .*\[0.01, 0.5\]"),
    ({"steady_fraction": math.nan}, "steady_fraction = nan is out of range"),
    ({"steady_fraction": True}, "steady_fraction = True is not a number"),
    ({"tolerance": 0.0}, "tolerance = 0.0 is out of range"),
    ({"tolerance": 1.0}, r"tolerance = 1.0 is out of range; allowed: .*\(0, 1\) \[-\]"),
    ({"rest_amplitude": -1e-6}, "rest_amplitude = -1e-06 is out of range"),
])
def test_classification_settings_are_validated(kw, match):
    with pytest.raises(ParameterError, match=match):
        _classify(np.sin(T), **kw)


def test_statuses_map_to_outcomes():
    a = np.sin(T)
    off = _classify(a, status="off_blade", t_final=0.43)
    assert off.outcome == "off_blade" and off.off_blade_time == 0.43
    assert _classify(a, status="angle_limit").outcome == "diverged"
    for status in ("step_too_small", "non_finite", "max_steps"):
        out = _classify(a, status=status, t_final=1.5)
        assert out.outcome == "integration_failed" and "1.5" in out.message


def test_non_finite_samples_are_a_failure_not_a_result():
    a = np.sin(T)
    a[500] = np.nan
    assert _classify(a).outcome == "integration_failed"


def test_outcomes_are_the_documented_six():
    assert OUTCOMES == ("decay", "limit_cycle", "off_blade", "diverged", "transient",
                        "integration_failed")


@pytest.fixture(scope="module")
def short_run():
    from reut import Column

    return simulate(Column.preset("bigoni2020"), FrictionReut(P0=60.0), (1e-3, -1e-3),
                    t_end=2.0)


def test_csv_has_units_one_row_per_sample_and_ends_at_the_event(short_run, tmp_path):
    text = short_run.to_csv()
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == [h for _, h in CSV_COLUMNS]
    assert rows[0][0] == "t [s]" and rows[0][-2:] == ["power [W]", "mode [-]"]
    assert {r[-1] for r in rows[1:]} <= {"-1", "0", "1"}
    assert len(rows) - 1 == short_run.t.size
    assert short_run.outcome == "off_blade"
    assert float(rows[-1][0]) == pytest.approx(short_run.off_blade_time, rel=1e-11)
    assert {r[7] for r in rows[1:]} <= {"0", "1"}
    path = tmp_path / "run.csv"
    short_run.write_csv(path)
    assert path.read_text() == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]  # no temporary left


def test_to_dict_is_strict_json(short_run):
    doc = short_run.to_dict()
    back = json.loads(json.dumps(doc, allow_nan=False))
    assert back["outcome"] == "off_blade" and back["period"] is None
    assert len(back["final_state"]) == 4


def test_trajectory_is_frozen(short_run):
    with pytest.raises(AttributeError):
        short_run.outcome = "decay"
    with pytest.raises(ValueError):
        short_run.alpha1[0] = 1.0
    assert isinstance(short_run, Trajectory)


def test_no_cycle_measured_is_a_decay_only_when_no_rotation_turns_back():
    """Fewer than two mean-crossings of alpha1 and a new minimum of the windows' ranges: a
    decay when the motion is monotone in the last two windows (a creep), transient when a
    rotation turns back there (part of a cycle longer than the windows; docs/dynamics.md: the
    exact-Coulomb rig at 30 N, mu_s = 0.86, over 1 s, whose cycle lasts 0.83 s)."""
    from reut import Column

    rig = Column.preset("bigoni2020")
    short = simulate(rig, FrictionReut(P0=30.0, law="coulomb", mu_s=0.86), (-0.2, -0.2),
                     t_end=1.0)
    assert short.outcome == "transient" and "turns back" in short.message, short.message
    assert simulate(rig, FrictionReut(P0=30.0, law="coulomb", mu_s=0.86), (-0.2, -0.2),
                    t_end=3.0).outcome == "limit_cycle"
    # on samples: alpha1 falls without crossing its mean while alpha2 swings once
    t = np.linspace(0.0, 1.0, 1001)
    a1 = 0.2 * np.exp(-3.0 * t)
    a2 = 0.4 * np.cos(2 * np.pi * t / 0.83) * np.exp(-1.0 * t)
    out = classify_outcome(t, a1, a2, a2, "completed", 1.0)
    assert out.outcome == "transient" and "alpha2 turns back" in out.message
    assert classify_outcome(t, a1, a1, a1, "completed", 1.0).outcome == "decay"


def test_datasets_do_not_import_dask_array():
    """The Datasets of a run, a stability map and an in-memory sweep are built on xarray's
    fast path (reut._xr): xarray's probe of duck arrays imported dask.array and scipy.sparse
    (about a second) on the first Variable of a process."""
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, reut\n"
        "from reut import Column, FrictionReut, simulate\n"
        "col = Column.preset('bigoni2020')\n"
        "ds = simulate(col, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.05).to_xarray()\n"
        "assert ds['P'].attrs['units'] == 'N' and ds.sizes['t'] > 1\n"
        "m = reut.stability_map(col, 'reut', P=np.linspace(0, 10, 4)).to_xarray()\n"
        "assert m.sizes['P'] == 4\n"
        "s = reut.sweep(col, FrictionReut(P0=15.0), grid={'P0': [5.0, 10.0]},\n"
        "               alpha0=(-0.2, -0.2), t_end=0.05, workers=1, progress=False)\n"
        "assert list(s['P0'].values) == [5.0, 10.0]\n"
        "print('dask.array' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_dataset_helper_checks_dimensions():
    from reut._xr import dataset

    ds = dataset({"a": (("x", "y"), np.zeros((2, 3)), {"units": "m"})},
                 {"x": ("x", np.array([1.0, 2.0]))}, {"k": "v"})
    assert ds["a"].dims == ("x", "y") and ds["a"].attrs == {"units": "m"}
    assert ds.attrs == {"k": "v"} and list(ds["x"].values) == [1.0, 2.0]
    with pytest.raises(ValueError, match="2 dimensions"):
        dataset({"a": (("x", "y"), np.zeros(3))})


def test_a_run_stopped_at_max_steps_names_the_limit_it_was_given():
    import warnings

    from reut import Column, Reut

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the up-front LongRunWarning
        tr = simulate(Column.preset("bigoni2020"), Reut(3.0), (0.01, 0.0), t_end=1.0,
                      max_steps=10)
    assert tr.outcome == "integration_failed" and tr.n_steps == 10
    assert "the largest number of steps (max_steps = 10) was reached" in tr.message


def test_a_failure_names_why_by_a_code():
    """Outcome.failure (and Trajectory.failure, a sweep's output failure): one of FAILURES for
    integration_failed, empty for every other outcome."""
    from reut.results import FAILURES, classified_motion, stopped_outcome

    for status in ("max_steps", "step_too_small", "non_finite", "interrupted"):
        out = stopped_outcome(status, 1.0, 3.0)
        assert out.outcome == "integration_failed" and out.failure == status
        assert status in FAILURES
    assert stopped_outcome("off_blade", 1.0, 3.0).failure == ""
    assert stopped_outcome("angle_limit", 1.0, 3.0).failure == ""
    t = np.linspace(0.0, 1.0, 5)
    few = classified_motion(t, [t, t], t, 1.0, 3.0, 0.25, 0.05, 1e-6, None)
    assert (few.outcome, few.failure) == ("integration_failed", "too_few_samples")
    bad = np.array([0.0, np.nan, 0.0, 0.0, 0.0])
    nan = classified_motion(t, [bad, t], t, 1.0, 3.0, 0.25, 0.05, 1e-6, None)
    assert (nan.outcome, nan.failure) == ("integration_failed", "overflow")


def test_the_load_median_is_numpys():
    """reut.results.load_median_of takes numpy.median's steps (a partition at the middle, the
    mean of the two middle values of an even count): the same number on odd, even and tied
    samples, NaN with a NaN, None without samples."""
    from reut.results import load_median_of

    rng = np.random.default_rng(0)
    for n in [*range(1, 40), 10_000, 10_001]:
        for scale in (1e-3, 1.0, 1e8):
            x = rng.standard_normal(n) * scale
            for sample in (x, np.round(x, 1)):  # ties
                assert load_median_of(sample) == float(np.median(sample))
    assert math.isnan(load_median_of(np.array([1.0, np.nan, 2.0])))
    assert load_median_of(np.array([])) is None

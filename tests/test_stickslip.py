"""Exact Coulomb stick-slip (issue 8): the driver against a closed-form stick-slip cycle, the
column's stick phases against their constraint, and the regularised laws' limit."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import types

import numpy as np
import pytest

from reut import Column, FrictionReut, _kernels, _physics, simulate
from reut.errors import IntegrationError, ParameterError
from reut.stickslip import stick_force
from reut.system import pack

RIG = Column.preset("bigoni2020")
A0 = (-0.2, -0.2)


# -- the driver on a problem with a closed-form answer: a mass-spring on a moving belt ----------
def _belt_physics():
    """The physics interface the driver calls, for a mass ``m`` on a spring ``k`` pulled by a
    belt at speed ``v_b`` (``p[6]``), state ``(x, v)``; ``v_rel = v_b - v``, friction force on
    the mass ``P`` (+ towards the belt's motion); ``p[10] = k``, ``p[11] = m``."""
    from numba import njit

    mod = types.ModuleType("belt_physics")
    mod.STICK, mod.REUT = _physics.STICK, _physics.REUT

    @njit
    def stick_force(p, y, f, ws):
        return p[10] * y[0]  # v' = 0: the friction balances the spring

    @njit
    def stick_margin(p, y, f, ws):  # mu_s R |s1 - s0| - |s0| with s0 = k x / m, s1 - s0 = -1/m
        return p[4] * p[3] / p[11] - abs(p[10] * y[0] / p[11])

    @njit
    def rhs(p, y, f, ws):
        P = stick_force(p, y, f, ws) if int(p[1]) == mod_stick else p[2]
        f[0] = y[1]
        f[1] = (-p[10] * y[0] + P) / p[11]

    mod_stick = _physics.STICK

    @njit
    def project_stick(p, y, f, ws):
        y[1] = p[6]

    @njit
    def sliding_speed(p, a, w, v_p, wo=0):
        return v_p - w[wo]

    @njit
    def sliding_acceleration(p, a, w, acc, wo=0, ao=0):
        return 0.0 - acc[ao]

    @njit
    def workspace_size(n):
        return 4

    @njit
    def contact_distance(p, a):
        return 0.0

    @njit
    def max_abs_angle(p, a):
        return abs(a[0])

    for fn in (stick_force, stick_margin, rhs, project_stick, sliding_speed,
               sliding_acceleration, workspace_size, contact_distance, max_abs_angle):
        setattr(mod, fn.__name__, fn)
    return mod


def _driver_for(physics):
    """:func:`reut._kernels.integrate_coulomb` and its helpers compiled against ``physics``."""
    from numba import njit

    names = ("integrate_coulomb", "rk_step", "propose_step", "_first_step",
             "_dense_coefficients", "_dense", "margin", "_search_point", "_search_update",
             "_event_time", "_set_mode",
             "_mode_load", "_mode_margin", "_mode_end", "_mode_at_rest", "_band_speed",
             "_stick_slope", "_mode_dip")
    env = dict(vars(_kernels))
    env["_physics"] = physics
    for name in names:
        py = getattr(_kernels, name).py_func
        env[name] = njit(error_model="numpy")(
            types.FunctionType(py.__code__, env, name, py.__defaults__))
    return env["integrate_coulomb"]


def _belt_exact(t, k, m, R, mu_s, mu_d, v_b):
    """Closed form: stick from x = 0 until k x = mu_s R, then the periodic cycle of slip
    (harmonic about x_d = mu_d R / k, ending where v = v_b again, at x = 2 x_d - x_s) and
    stick (x moves with the belt back to x_s)."""
    w = math.sqrt(k / m)
    xs, xd = mu_s * R / k, mu_d * R / k
    amp = math.hypot(xs - xd, v_b / w)
    th0 = math.atan2(-v_b / w, xs - xd)
    t_slip = (math.pi - 2.0 * th0) / w
    t_stick = 2.0 * (xs - xd) / v_b
    t1 = xs / v_b
    out = np.empty((t.size, 2))
    mode = np.empty(t.size, dtype=int)
    for i, ti in enumerate(t):
        if ti <= t1:
            out[i] = (v_b * ti, v_b)
            mode[i] = 0
            continue
        s = (ti - t1) % (t_slip + t_stick)
        if s <= t_slip:
            out[i] = (xd + amp * math.cos(w * s + th0), -amp * w * math.sin(w * s + th0))
            mode[i] = 1
        else:
            out[i] = (2 * xd - xs + v_b * (s - t_slip), v_b)
            mode[i] = 0
    return out, mode, t1, t_slip, t_stick


def test_belt_stick_slip_cycle_matches_the_closed_form():
    """Mass-spring on a moving belt with mu_s > mu_d (the classic stick-slip oscillator): the
    driver's states, modes, switch count and stick time agree with the piecewise-analytic
    cycle."""
    k, m, R, mu_s, mu_d, v_b = 4.0, 1.0, 1.0, 0.5, 0.3, 0.2
    p = np.zeros(12)
    p[0], p[1], p[3], p[4], p[5], p[6], p[9], p[10], p[11] = 1, 4, R, mu_s, mu_d, v_b, 1, k, m
    drive = _driver_for(_belt_physics())
    t_end = 20.0
    te = np.linspace(0.0, t_end, 2001)
    A, B, C, E, P, order = _kernels.DOPRI5
    res = drive(np.array([0.0, v_b]), t_end, p, 1e-10, 1e-12, te, 0.0, math.inf, 10**6, False,
                1e9, A, B, C, E, P, order, np.zeros(1, np.int64))
    status, t, y, y_out, n_out, n_acc, _, _, modes, load, n_switch, stick = res[:12]
    assert status == _kernels.COMPLETED and n_out == te.size
    exact, mode, t1, t_slip, t_stick = _belt_exact(te, k, m, R, mu_s, mu_d, v_b)
    # the samples right at a switch may fall either side of it: compare away from them
    assert np.max(np.abs(y_out - exact)) < 1e-8
    assert np.mean(modes == mode) > 0.995
    # switches: one at t1, then two per cycle
    cycles = (t_end - t1) / (t_slip + t_stick)
    assert n_switch == 1 + math.floor(2 * cycles) or n_switch == 1 + math.ceil(2 * cycles) - 1
    # stick time: the first stick plus every full and partial stick phase
    full, rest = divmod(t_end - t1, t_slip + t_stick)
    expected = t1 + full * t_stick + max(0.0, rest - t_slip)
    assert stick == pytest.approx(expected, abs=1e-8)
    # the friction force: mu_d R in slip, the spring force k x (<= mu_s R) in stick
    assert np.allclose(load[modes == 1], mu_d * R)
    assert np.allclose(load[modes == 0], k * y_out[modes == 0, 0])
    assert np.max(np.abs(load)) <= mu_s * R * (1 + 1e-12)
    assert n_acc < 2000  # smooth modes: the steps are set by accuracy only


# -- the column ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def coulomb15():
    return simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0, t_end=10.0)


def test_stick_force_keeps_the_sliding_speed_constant():
    """d v_rel/dt = 0 under the stick force: a finite difference of Eq. (33) along the motion."""
    load = FrictionReut(P0=15.0, law="coulomb")
    p = pack(RIG, load)
    y = np.array([0.1, -0.05, 0.3, -0.7])
    P = stick_force(RIG, load, *y)
    ps = p.copy()
    ps[1] = _physics.STICK
    f = _kernels.rhs_array(y, ps)
    h = 1e-6
    v = [float(_physics.sliding_speed(p, yy, yy, p[6], 2)) for yy in (y - h * f, y + h * f)]
    assert abs((v[1] - v[0]) / (2 * h)) < 1e-7
    # and the field equals the Reut load's at that P
    pr = p.copy()
    pr[1], pr[2] = _physics.REUT, P
    assert np.allclose(f, _kernels.rhs_array(y, pr), rtol=1e-12, atol=1e-12)


def test_projection_lands_on_the_stick_manifold():
    p = pack(RIG, FrictionReut(P0=15.0, law="coulomb"))
    y = np.array([0.1, -0.05, 0.3, -0.7])
    z = y.copy()
    _physics.project_stick(p, z, np.empty(4), np.empty(_physics.workspace_size(2)))
    assert abs(_physics.sliding_speed(p, z, z, p[6], 2)) < 1e-15
    assert np.array_equal(z[:2], y[:2])


def test_coulomb_limit_cycle_is_the_regularised_limit(coulomb15):
    """The 15 N cycle under exact Coulomb friction is the eps -> 0 limit of the regularised
    law: docs/dynamics.md's Richardson extrapolation gives 0.33071 rad, 0.34655 rad and
    0.78946 s; the issue names about 0.33071 rad."""
    tr = coulomb15
    assert tr.outcome == "limit_cycle"
    assert tr.amplitude_alpha1 == pytest.approx(0.33071, abs=2e-5)
    assert tr.amplitude_alpha2 == pytest.approx(0.34655, abs=2e-5)
    assert tr.period == pytest.approx(0.78946, abs=2e-5)
    assert tr.n_steps < 4000  # about 2 000: no stiff band


def test_regularised_cycles_converge_to_the_coulomb_cycle(coulomb15):
    """|A(eps) - A_coulomb| shrinks in proportion to eps (first order), towards the exact law."""
    errs = []
    for eps in (0.04, 0.02, 0.01):
        tr = simulate(RIG.replace(eps=eps), FrictionReut(P0=15.0), A0, t_end=10.0)
        errs.append(abs(tr.amplitude_alpha1 - coulomb15.amplitude_alpha1))
    assert errs[0] > errs[1] > errs[2]
    assert 1.6 < errs[0] / errs[1] < 2.5 and 1.6 < errs[1] / errs[2] < 2.5
    assert errs[0] == pytest.approx(0.33071 - 0.32967, abs=3e-5)


def test_stick_phases_hold_their_constraint(coulomb15):
    tr = coulomb15
    R = tr.load["R"]
    stick = tr.mode == 0
    assert stick.any() and (tr.mode == 1).any()
    # on v_rel = 0 to round-off at the steps, to the tolerance in between (dense output)
    assert np.max(np.abs(tr.v_rel[stick])) < 1e-6 * tr.load["v_p"]
    assert np.all(np.abs(tr.P[stick]) <= tr.load["mu_s"] * R * (1 + 1e-12))
    slip = ~stick
    assert np.allclose(np.abs(tr.P[slip]), tr.load["mu_d"] * R)
    assert np.all(np.sign(tr.P[slip]) == tr.mode[slip])
    # the figure for the paper's run: the contact sticks about 89 % of the time
    assert 0.85 < tr.stick_fraction < 0.92
    assert tr.switches == tr.n_switches and tr.switches > 10
    d = tr.to_dict()
    assert d["stick_fraction"] == tr.stick_fraction and d["switches"] == tr.switches
    trapezoid = getattr(np, "trapezoid", None) or np.trapz
    assert d["friction_load_mean"] == pytest.approx(trapezoid(tr.P, tr.t) / 10.0)
    assert d["units"]["friction_load_mean"] == "N"


def test_static_friction_above_kinetic(coulomb15):
    """mu_s > mu_d: the stick force reaches mu_s R (above the kinetic mu_d R), the contact
    sticks longer and the cycle grows."""
    mu_d = RIG.mu_d
    tr = simulate(RIG, FrictionReut(P0=15.0, law="coulomb", mu_s=mu_d + 0.15), A0, t_end=10.0)
    R = tr.load["R"]
    assert tr.load["mu_s"] == pytest.approx(mu_d + 0.15)
    assert np.max(np.abs(tr.P)) > 1.1 * mu_d * R
    assert np.max(np.abs(tr.P)) <= (mu_d + 0.15) * R * (1 + 1e-12)
    assert tr.stick_fraction > coulomb15.stick_fraction
    assert tr.amplitude_alpha1 > coulomb15.amplitude_alpha1


def test_regularised_runs_report_their_band_as_stick():
    tr = simulate(RIG, FrictionReut(P0=15.0), A0, t_end=2.0)
    band = tr.load["eps"] * tr.load["v_p"]
    assert np.array_equal(tr.mode == 0, np.abs(tr.v_rel) < band)
    assert np.array_equal(tr.slip, tr.mode != 0)
    assert tr.n_switches is None and tr.switches == np.count_nonzero(np.diff(tr.mode))
    assert tr.method == "rodas5p"  # the default for the regularised friction load


def test_ideal_loads_have_no_contact_statistics():
    from reut import Reut

    tr = simulate(RIG, Reut(3.0), (0.01, 0.0), t_end=0.5)
    assert tr.stick_fraction is None and tr.switches is None
    assert set(np.unique(tr.mode)) <= {-1, 1}
    assert tr.to_dict()["stick_fraction"] is None


def test_coulomb_needs_an_explicit_method():
    with pytest.raises(ParameterError, match="coulomb.*allowed: dopri5, rk23"):
        simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0, t_end=1.0, method="rodas4")
    with pytest.raises(ParameterError, match="scipy-Radau.*coulomb"):
        simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0, t_end=1.0,
                 method="scipy-Radau")
    tr = simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0, t_end=2.0, method="rk23")
    assert tr.method == "rk23" and tr.switches > 0


def test_coulomb_on_a_chain():
    """A 3-link chain with a blade sticks and slips too (the driver is written for any N)."""
    from reut.continuum import rod_chain

    chain = rod_chain(3, EI=0.05, mass_per_length=0.3, length=0.5, eta_I=1e-4,
                      blade_length=0.2)
    tr = simulate(chain, FrictionReut(P0=0.2, law="coulomb", v_p=1e-3, mu_d=0.7),
                  (-0.2, 0.1, -0.2), t_end=2.0)
    assert tr.outcome != "integration_failed"
    stick = tr.mode == 0
    assert stick.any() and (tr.mode == 1).any() and (tr.mode == -1).any()
    assert np.max(np.abs(tr.v_rel[stick])) < 1e-6 * 1e-3


def test_cli_coulomb_with_static_friction(tmp_path):
    out = tmp_path / "run.csv"
    cmd = [sys.executable, "-m", "reut.cli", "simulate", "--load", "friction", "--P0", "15",
           "--alpha0", "-0.2", "-0.2", "--t-end", "2", "--law", "coulomb", "--set",
           "mu_s=0.86", "--json", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["load"]["law"] == "coulomb" and doc["load"]["mu_s"] == 0.86
    assert 0 < doc["stick_fraction"] < 1 and doc["switches"] > 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[-1] == "mode [-]"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert set(np.unique(data[:, header.index("mode [-]")])) <= {-1.0, 0.0, 1.0}
    bad = subprocess.run(cmd[:-3] + ["--method", "rodas4"], capture_output=True, text=True,
                         check=False)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert "coulomb" in bad.stderr


def test_the_two_link_kernel_is_the_generic_one():
    """reut._codegen's straight-line Coulomb driver (traced physics) gives the generic
    driver's run: the same steps, switches and final state to rounding."""
    from reut import _codegen

    p = pack(RIG, FrictionReut(P0=15.0, law="coulomb", mu_s=0.8))
    K = _codegen.specialised_kernels(p)
    A, B, C, E, P, order = _kernels.DOPRI5
    te = np.linspace(0.0, 3.0, 301)
    runs = [k.integrate_coulomb(np.array([-0.2, -0.2, 0.0, 0.0]), 3.0, p, 1e-8, 1e-10, te, 0.0,
                                math.inf, 10**6, True, math.pi, A, B, C, E, P, order,
                                np.zeros(1, np.int64)) for k in (K, _kernels)]
    (s1, t1, y1, o1, *_r1), (s2, t2, y2, o2, *_r2) = runs
    assert s1 == s2 == _kernels.COMPLETED
    assert runs[0][5] == runs[1][5] and runs[0][10] == runs[1][10]  # steps, switches
    np.testing.assert_allclose(y1, y2, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(o1, o2, rtol=1e-9, atol=1e-11)
    assert np.array_equal(runs[0][8], runs[1][8])  # the modes at the output times


def test_a_slip_from_rest_is_followed_from_its_start():
    """A reversal at v_rel = 0 whose first slip step did not take its sign (review of the
    driver): the step is retried shorter, so that no slip sample has the wrong sign of v_rel
    and the run converges with the tolerance (final states at rtol 1e-8 and 1e-10 agree to
    1e-6; before, 4e-5)."""
    load = FrictionReut(P0=14.652735448534944, law="coulomb")
    runs = [simulate(RIG, load, (-0.3477, -0.2650), (-0.5662, -1.6479), t_end=3.0, rtol=rtol,
                     atol=rtol * 1e-2) for rtol in (1e-8, 1e-10)]
    for tr in runs:
        slip = tr.mode != 0
        assert np.all(np.sign(tr.v_rel[slip]) == tr.mode[slip])
    assert np.max(np.abs(np.subtract(*[tr.final_state for tr in runs]))) < 1e-6
    assert runs[0].switches == runs[1].switches


def test_a_cylinder_speed_below_the_tolerance_is_refused():
    """v_p = 1e-12 m/s with atol = 1e-10 (red team): stick forces of 9 mu_s R and runs that
    did not converge; the sliding speed is not resolved there. Refused with the bound; with a
    resolving atol the run converges and keeps |P| <= mu_s R."""
    col = RIG.replace(v_p=1e-12)
    load = FrictionReut(P0=15.0, law="coulomb")
    with pytest.raises(ParameterError, match=r"v_p = 1e-12 m/s is below what atol = 1e-10"):
        simulate(col, load, A0, t_end=1.0)
    runs = [simulate(col, load, A0, t_end=3.0, rtol=rtol, atol=rtol * 1e-9)
            for rtol in (1e-8, 1e-10)]
    for tr in runs:
        assert np.all(np.abs(tr.P[tr.mode == 0]) <= tr.load["mu_s"] * tr.load["R"] * 1.000001)
    assert runs[0].switches == runs[1].switches
    assert np.max(np.abs(np.subtract(*[tr.final_state for tr in runs]))) < 1e-6


def test_the_warm_up_never_runs_the_users_state(monkeypatch):
    """The first Coulomb run of a process compiles on a harmless 10-step run from rest, not
    on the user's state, which may take long and runs interruptibly (red team: a hang)."""
    from reut import _codegen, integrate

    calls = []
    real = _kernels.integrate_coulomb

    def spy(*args):
        calls.append((args[0].copy(), args[8]))
        return real(*args)

    monkeypatch.setattr(_kernels, "integrate_coulomb", spy)
    monkeypatch.setattr(integrate.CompiledMethod, "_loaded_kernels", set())
    monkeypatch.setattr(_codegen, "MAX_LINKS", 0)  # the generic kernels, which the spy sees
    simulate(RIG, FrictionReut(P0=15.0, law="coulomb"), A0, (3.0, -2.0), t_end=0.01)
    assert np.array_equal(calls[0][0], np.zeros(4)) and calls[0][1] == 10
    assert np.array_equal(calls[1][0], [-0.2, -0.2, 3.0, -2.0])


def test_stick_force_input():
    load = FrictionReut(P0=15.0, law="coulomb")
    assert stick_force(RIG, load, 0.1, -0.05, 0.3, -0.7) == pytest.approx(9.96631893686, 1e-9)
    for state, match in (((("a"), 0, 0, 0), "alpha1 = 'a' is not a number"),
                         ((1j, 0, 0, 0), "alpha1 = 1j is not a number"),
                         ((math.nan, 0, 0, 0), "alpha1 = nan is out of range"),
                         ((0.2, math.pi / 2, 0, 0), "off the blade"),
                         ((0.0, 0.0, 0.0, 0.0), "no lever"),
                         ((0.1, 0.2), "2 state values")):
        with pytest.raises(ParameterError, match=match):
            stick_force(RIG, load, *state)


def test_atol_below_1e_100_is_refused():
    with pytest.raises(ParameterError, match="atol = 1e-160 is out of range"):
        simulate(RIG, FrictionReut(P0=15.0), A0, t_end=1.0, atol=1e-160)


def test_a_slip_that_dips_through_v_rel_0_inside_one_step_is_not_missed():
    """A slip phase whose v_rel dips to 0 and back within one step (0.3 to 1.4 ms inside 4.5
    ms steps) had both ends positive and went unseen: the contact slid the wrong way with
    P = +mu_d R for 945 samples, and a run that sticks and leaves the blade (off_blade at
    27.28 s) was a limit cycle at the default rtol (review of the exact law). Now every
    tolerance gives the same run, and no sample slides against its mode."""
    rig = Column.preset("bigoni2020")
    load = FrictionReut(P0=6.0, law="coulomb", v_p=0.19, mu_s=1.0)
    runs = [simulate(rig, load, (-0.2, -0.2), t_end=30.0, **kw)
            for kw in ({}, {"rtol": 1e-10, "atol": 1e-12})]
    for tr in runs:
        assert tr.outcome == "off_blade" and tr.switches == 11
        assert not np.any((tr.mode != 0) & (tr.mode * tr.v_rel < 0))
    assert abs(runs[0].final_time - runs[1].final_time) < 1e-8
    assert runs[0].final_time == pytest.approx(27.2803586, abs=1e-6)


def test_a_stick_force_that_touches_mu_s_r_inside_one_step_is_not_missed():
    """A stick phase whose force reaches mu_s R and falls back within one step (a slip of
    less than a millisecond, near 1.397 s, at v_p = 1e-6 m/s) had both ends of the step in
    stick and went unseen: 20 switches in 3 s where steps of at most 0.1 ms find 22, and on
    a 10-us grid the run failed (switch_missed, a stick force of 18.18 N past mu_s R = 18.17
    N). The stick margin's dip inside a step is now searched as a slip's is: every step
    size gives the same switches and the same motion."""
    load = FrictionReut(P0=15.0, law="coulomb", mu_s=0.86, v_p=1e-6)
    runs = [simulate(RIG, load, A0, t_end=3.0, **kw)
            for kw in ({}, {"max_step": 1e-4}, {"t_eval": np.arange(0.0, 3.0, 1e-5)})]
    for tr in runs:
        assert not tr.failed and tr.switches == 22
        stuck = np.asarray(tr.mode) == 0
        assert np.all(np.abs(np.asarray(tr.P)[stuck]) <= 0.86 * tr.load["R"] * (1 + 1e-6))
    for tr in runs[1:]:
        assert np.max(np.abs(np.subtract(tr.final_state, runs[0].final_state))) < 1e-6


def test_a_start_at_v_rel_0_but_for_rounding_is_decided_by_the_stick_test():
    """omega0 chosen so that the contact moves with the cylinder gives v_rel = 3.5e-18 m/s
    by rounding, not 0: the run began in slip+ (the rounding's sign) instead of the mode the
    stick test gives at v_rel = 0. A start within 64 roundings of v_p is at v_rel = 0: it
    sticks here (|P_stick| = 3.7 N < mu_s R), as the same start with v_rel exactly 0."""
    load = FrictionReut(P0=15.0, law="coulomb")
    p = pack(RIG, load)
    a1, w1 = -0.1021609701005447, 0.5768574068568086
    w2 = w1 - p[6] / (p[_physics.HEADER] * math.sin(a1))
    y = np.array([a1, a1, w1, w2])
    v0 = _physics.sliding_speed(p, y, y, p[6], 2)
    assert v0 != 0.0 and abs(v0) < 1e-16  # a rounding, the case in point
    tr = simulate(RIG, load, (a1, a1), (w1, w2), t_end=0.5)
    assert tr.mode[0] == 0 and abs(tr.v_rel[0]) < 1e-16
    assert abs(tr.P[0]) < 0.9 * p[4] * p[3]


def test_a_switch_jumped_over_fails_the_run_and_a_loose_rtol_is_refused():
    """Review: at rtol 0.03 to 0.1 the driver's steps jumped over switches (a stick force 2
    to 1e11 times mu_s R, a slip the wrong way, a false 'diverged', exit 0) and at 0.5 a step
    shrank for minutes. An rtol above COULOMB_RTOL is refused; a run whose samples break the
    law beyond their dense output's error fails (integration_failed, switch_missed), never
    another law's motion."""
    from reut.simulate import COULOMB_RTOL, _coulomb_kept, prepare

    rig = Column.preset("bigoni2020")
    load = FrictionReut(P0=15.0, law="coulomb")
    with pytest.raises(ParameterError, match=r"rtol = 0.01 is too loose for the exact "
                                                  r"Coulomb law.*allowed: rtol <= 0.001"):
        simulate(rig, load, (-0.2, -0.2), t_end=1.0, rtol=0.01)
    assert COULOMB_RTOL == 1e-3
    tr = simulate(rig, load, (-0.2, -0.2), t_end=2.0)
    run = prepare(rig, load, (-0.2, -0.2), t_end=2.0)
    y = np.column_stack([tr.alpha, tr.omega])
    mode, force = np.array(tr.mode), np.array(tr.P)
    assert _coulomb_kept(run, tr.t, y, mode, force) is None  # the run keeps the law
    k = np.flatnonzero(mode == 0)[5]
    over = force.copy()
    over[k] = 1.01 * run.params[4] * run.params[3]  # 1 % past mu_s R: far beyond rtol 1e-8
    msg = _coulomb_kept(run, tr.t, y, mode, over)
    assert f"at t = {tr.t[k]:.6g} s the stick force" in msg and "beyond mu_s R" in msg
    j = np.flatnonzero(mode != 0)[len(np.flatnonzero(mode != 0)) // 2]
    against = mode.copy()
    against[j] = -against[j]
    assert "slides against the direction of its slip" in _coulomb_kept(run, tr.t, y, against,
                                                                       force)


def test_an_event_jumped_over_inside_a_step_is_integrated_again_or_fails_the_run(
        monkeypatch):
    """The contact leaving the blade's end and coming back within one step is not seen at the
    step's ends (review of the dynamics: at rtol 1e-4, 3.8 mm past the end over 61 samples,
    and a limit cycle). A sample past an event the run did not stop at integrates the run
    again with steps no longer than the samples' spacing (finer_run), in simulate and in a
    sweep alike: off_blade at 0.2818 s (the reviewer's own event-driven integration at rtol
    1e-10: 0.2817972 s); where that is not possible the run fails (integration_failed,
    event_missed), never a motion past the event."""
    import importlib

    from reut import Reut, sweep
    from reut.simulate import _events_kept, prepare

    sim = importlib.import_module("reut.simulate")
    rig = Column.preset("bigoni2020")
    load = FrictionReut(P0=15.0, law="coulomb", mu_s=1.5)
    again = simulate(rig, load, (0.3, -0.3), t_end=1.0, rtol=1e-4)
    assert again.outcome == "off_blade", again.message
    assert again.off_blade_time == pytest.approx(0.2817972, abs=1e-6)
    ds = sweep(rig, load, (0.3, -0.3), grid={"P0": [15.0]}, t_end=1.0, rtol=1e-4, workers=1,
               progress=False, outputs=["outcome", "off_blade_time"])
    assert ds["outcome"].values.tolist() == ["off_blade"]
    assert float(ds["off_blade_time"][0]) == again.off_blade_time
    monkeypatch.setattr(sim, "finer_run", lambda run: None)  # its steps short already
    loose = simulate(rig, load, (0.3, -0.3), t_end=1.0, rtol=1e-4)
    assert loose.outcome == "integration_failed" and loose.failure == "event_missed"
    assert "the contact is past the blade's end" in loose.message and "a smaller rtol" in \
        loose.message
    assert np.max(np.abs(loose.c)) > 0.5 * rig.l3  # what the samples show
    with pytest.raises(IntegrationError, match="the contact is past the blade's end"):
        simulate(rig, load, (0.3, -0.3), t_end=1.0, rtol=1e-4, strict=True)
    ds = sweep(rig, load, (0.3, -0.3), grid={"P0": [15.0]}, t_end=1.0, rtol=1e-4, workers=1,
               progress=False, outputs=["outcome", "failure"])
    assert ds["failure"].values.tolist() == ["event_missed"]
    # alpha_max alike, on samples past it; a run within both is kept
    run = prepare(rig, Reut(5.0), (0.1, 0.0), t_end=1.0, alpha_max=0.5)
    t = np.linspace(0.0, 1.0, 11)
    y = np.zeros((11, 4))
    assert _events_kept(run, t, y) is None
    y[4, 1] = 0.5 * (1.0 + 2.0 * sim.EVENT_STRAY)
    assert "at t = 0.4 s a rotation is 0.5 rad, beyond alpha_max = 0.5 rad" in \
        _events_kept(run, t, y)
    y[4, 1] = math.nan  # a non-finite state is said by the other checks, not as an event
    assert _events_kept(run, t, y) is None

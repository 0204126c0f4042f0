"""simulate(): the integrator against scipy, energy, linear growth, and the rig's outcomes."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reut import (
    Column,
    Contact,
    Dead,
    FrictionReut,
    IntegrationError,
    ParameterError,
    Reut,
    Ziegler,
    eig,
    simulate,
)
from reut.dynamics import make_rhs

IDEAL = [(Ziegler(3.0), (0.3, -0.2)), (Contact(3.0), (0.4, 0.0)), (Dead(1.0), (0.6, -0.4)),
         (Reut(3.0), (0.2, 0.1))]


@pytest.mark.parametrize("load, a0", IDEAL + [(FrictionReut(P0=15.0), (-0.2, -0.2))])
def test_matches_scipy_dop853_at_tight_tolerances(rig, load, a0):
    T = 0.2 if isinstance(load, FrictionReut) else 2.0
    te = np.linspace(0.0, T, 9)
    ref = solve_ivp(make_rhs(rig, load), (0.0, T), [*a0, 0.0, 0.0], method="DOP853",
                    rtol=1e-13, atol=1e-14, t_eval=te)
    tr = simulate(rig, load, a0, t_end=T, t_eval=te, rtol=1e-11, atol=1e-13)
    np.testing.assert_array_equal(tr.t, te)
    y = np.array([tr.alpha1, tr.alpha2, tr.omega1, tr.omega2])
    assert np.max(np.abs(y - ref.y)) < 1e-8 * max(1.0, np.max(np.abs(ref.y)))


@pytest.mark.parametrize("load, a0", IDEAL[:2])
def test_is_a_step_by_step_clone_of_scipy_rk45(rig, load, a0):
    """Same tableau, error norm, step control and first step: same steps and evaluations."""
    ref = solve_ivp(make_rhs(rig, load), (0.0, 2.0), [*a0, 0.0, 0.0], method="RK45",
                    rtol=1e-8, atol=1e-10)
    tr = simulate(rig, load, a0, t_end=2.0)
    assert tr.n_steps == ref.t.size - 1
    assert tr.n_rhs == ref.nfev
    np.testing.assert_allclose(tr.final_state, ref.y[:, -1], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("method", ["scipy-DOP853", "scipy-Radau"])
def test_a_second_integrator_slots_in_behind_the_interface(rig, method):
    """The scipy adapter (explicit and implicit) gives the same motion and the same event."""
    kw = {"rtol": 1e-10, "atol": 1e-12}
    ref = simulate(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.3, **kw)
    tr = simulate(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=0.3, method=method, **kw)
    assert tr.method == method and tr.t.size == ref.t.size  # its name as given (review)
    np.testing.assert_allclose(tr.alpha1, ref.alpha1, atol=1e-6)
    np.testing.assert_allclose(tr.final_state, ref.final_state, atol=1e-5)
    off = simulate(rig, Reut(30.0), (0.01, 0.0), t_end=2.0, method=method, **kw)
    off_ref = simulate(rig, Reut(30.0), (0.01, 0.0), t_end=2.0, **kw)
    assert off.outcome == "off_blade"
    assert abs(off.off_blade_time - off_ref.off_blade_time) < 1e-6


def test_off_blade_event_time_matches_scipy(rig):
    load = Reut(30.0)
    a0 = (0.01, 0.0)

    def margin(t, y):
        return rig.l3 / 2 - abs((rig.l1 * math.sin(y[0]) + rig.l2 * math.sin(y[1]))
                                / math.cos(y[1]))

    margin.terminal = True
    ref = solve_ivp(make_rhs(rig, load), (0.0, 2.0), [*a0, 0.0, 0.0], method="DOP853",
                    rtol=1e-13, atol=1e-14, events=margin)
    tr = simulate(rig, load, a0, t_end=2.0, rtol=1e-11, atol=1e-13)
    assert tr.outcome == "off_blade"
    assert abs(tr.off_blade_time - ref.t_events[0][0]) < 1e-6
    assert abs(abs(tr.c[-1]) - rig.l3 / 2) < 1e-12
    assert tr.t[-1] == tr.off_blade_time and tr.t[-2] < tr.t[-1]


@pytest.mark.parametrize("load, a0", [(Dead(1.0), (0.6, -0.4)), (Contact(3.0), (0.4, 0.0))])
def test_energy_is_conserved_undamped(rig, load, a0):
    """Kinetic + elastic + the load's potential W (Appendix A), over 10 s of large motion."""
    col = rig.replace(c1=0.0, c2=0.0)
    tr = simulate(col, load, a0, t_end=10.0, rtol=1e-11, atol=1e-13)
    assert tr.outcome != "off_blade" and tr.final_time == 10.0
    assert np.ptp(tr.alpha1) > 0.5  # large amplitude
    E = tr.energy + load.potential(col, tr.alpha1, tr.alpha2)
    assert np.max(np.abs(E - E[0])) <= 1e-8 * abs(E[0])


@pytest.mark.parametrize("load, a0", [(Dead(1.0), (0.6, -0.4)), (Contact(3.0), (0.4, 0.0))])
def test_energy_never_increases_with_damping(rig, load, a0):
    tr = simulate(rig, load, a0, t_end=10.0, rtol=1e-11, atol=1e-13)
    E = tr.energy + load.potential(rig, tr.alpha1, tr.alpha2)
    assert E[-1] < 0.01 * E[0]
    assert np.all(np.diff(E) <= 1e-10 * E[0])


def _peaks(t, x):
    """Local maxima of a sampled signal, refined by a parabola through three samples."""
    i = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    y1, y2, y3 = x[i - 1], x[i], x[i + 1]
    d = (y1 - y3) / (2 * (y1 - 2 * y2 + y3))
    return t[i] + d * (t[1] - t[0]), y2 - 0.25 * (y1 - y3) * d


@pytest.mark.parametrize("P", [8.0, 10.0])
def test_ideal_reut_flutter_grows_as_the_leading_eigenvalue(rig, P):
    """From 1e-4 rad along the unstable mode: growth rate and frequency of linear.eig to 1%."""
    e = eig(rig, Reut(P))
    assert e.regime == "flutter"
    s = e.values[0]
    v = e.vectors[:, 0] / e.vectors[0, 0] * 1e-4  # alpha1(0) = 1e-4 rad
    T = math.log(100.0) / s.real  # grows to about 1e-2 rad: still linear
    tr = simulate(rig, Reut(P), v.real[:2], v.real[2:], t_end=T,
                  t_eval=np.linspace(0, T, 20001), rtol=1e-10, atol=1e-14)
    tp, ap = _peaks(tr.t, tr.alpha1)
    assert tp.size >= 3
    growth = np.polyfit(tp, np.log(ap), 1)[0]
    omega = 2 * math.pi / np.mean(np.diff(tp))
    assert growth == pytest.approx(s.real, rel=0.01)
    assert omega == pytest.approx(abs(s.imag), rel=0.01)
    assert tr.outcome == "transient"  # still growing at t_end, far below alpha_max


def test_rig_friction_15N_ends_on_a_limit_cycle(rig):
    """Fig. 6: P0 = 15 N from alpha1 = alpha2 = -0.2 rad (Sect. 3)."""
    tr = simulate(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=10.0)
    assert tr.outcome == "limit_cycle", tr.message
    assert 0.1 < tr.amplitude_alpha1 < 1.0 and 0.1 < tr.amplitude_alpha2 < 1.0
    assert np.max(np.abs(tr.c)) < rig.l3 / 2
    # the load switches between pushing and being relieved as the contact creeps
    assert np.min(tr.P) < 0.5 * 15.0 and np.max(tr.P) == pytest.approx(15.0)
    assert 0.5 < tr.band_fraction < 1.0 and not np.all(tr.slip)
    # no band where there is none: the exact Coulomb law, an ideal load
    assert simulate(rig, FrictionReut(P0=15.0, law="coulomb"), (-0.2, -0.2),
                    t_end=0.5).band_fraction is None
    assert simulate(rig, Reut(15.0), (-0.2, -0.2), t_end=0.5).band_fraction is None
    # the limit cycle's period is close to the linear flutter period at 15 N (same order)
    s = eig(rig, Reut(15.0)).values[0]
    assert 0.3 < tr.period * abs(s.imag) / (2 * math.pi) < 3.0


def test_rig_friction_60N_small_perturbation_leaves_the_blade(rig):
    """Divergence, Fig. 7: along the unstable (real) mode of the Reut load."""
    e = eig(rig, Reut(60.0))
    assert e.regime == "divergence"
    v = e.vectors[:, 0].real
    y0 = 1e-3 * v / np.max(np.abs(v[:2]))
    tr = simulate(rig, FrictionReut(P0=60.0), y0[:2], y0[2:], t_end=2.0)
    assert tr.outcome == "off_blade"
    assert tr.off_blade_time < 1.0


def test_rig_friction_4N_decays(rig):
    assert eig(rig, Reut(4.0)).regime == "stable"
    tr = simulate(rig, FrictionReut(P0=4.0), (-0.2, -0.2), t_end=10.0)
    assert tr.outcome == "decay", tr.message


def test_rig_friction_60N_from_the_papers_initial_condition(rig):
    """What happens at 60 N from alpha1 = alpha2 = +0.2 rad (see docs/dynamics.md).

    The released column immediately drives the contact into the friction band: the load
    collapses to a few newtons, and the motion settles on a stick-slip limit cycle whose contact
    point stays on the blade (max |c| about 0.119 m < l3/2 = 0.125 m) instead of leaving it.
    The system is symmetric, so -0.2 gives the mirror image.
    """
    tr = simulate(rig, FrictionReut(P0=60.0), (0.2, 0.2), t_end=10.0)
    mirror = simulate(rig, FrictionReut(P0=60.0), (-0.2, -0.2), t_end=10.0)
    np.testing.assert_allclose(mirror.alpha1, -tr.alpha1, atol=1e-6)
    assert tr.outcome == "limit_cycle", tr.message
    assert np.max(np.abs(tr.c)) < rig.l3 / 2
    early = tr.t < 0.05
    assert np.min(tr.P[early]) < 0.2 * 60.0  # the load collapses at once


def test_regularisation_converges(rig):
    """Limit cycle at 15 N for eps = 0.08, 0.04, 0.02, 0.01: first-order convergence."""
    rows = []
    for eps in (0.08, 0.04, 0.02, 0.01):
        tr = simulate(rig.replace(eps=eps), FrictionReut(P0=15.0), (-0.2, -0.2), t_end=10.0)
        assert tr.outcome == "limit_cycle"
        rows.append((tr.amplitude_alpha1, tr.amplitude_alpha2, tr.period))
    d = np.abs(np.diff(np.array(rows), axis=0))
    assert np.all(d[1:] < 0.7 * d[:-1])  # differences shrink as eps halves
    assert np.all(d[-1] < 0.005 * np.abs(np.array(rows[-1])))


def test_output_grid_and_trajectory_fields(rig):
    te = np.linspace(0.0, 1.0, 11)
    load = FrictionReut(P0=15.0)
    tr = simulate(rig, load, (-0.2, -0.2), t_end=1.0, t_eval=te)
    np.testing.assert_array_equal(tr.t, te)
    assert tr.alpha1[0] == -0.2 and tr.omega1[0] == 0.0
    for name in ("alpha1", "alpha2", "omega1", "omega2", "P", "v_rel", "slip", "c", "head_x",
                 "head_y", "power", "energy"):
        arr = getattr(tr, name)
        assert arr.shape == te.shape and not arr.flags.writeable
        assert np.all(np.isfinite(arr))
    np.testing.assert_allclose(tr.P, load.load(rig, tr.alpha1, tr.alpha2, tr.omega1,
                                               tr.omega2))
    assert tr.final_state[0] == pytest.approx(tr.alpha1[-1], abs=1e-14)
    doc = tr.to_dict()
    json.dumps(doc, allow_nan=False)
    for key in ("outcome", "amplitude_alpha1", "amplitude_alpha2", "amplitude_head_y",
                "period", "off_blade_time", "final_state", "n_steps", "n_rhs",
                "solve_seconds"):
        assert key in doc
    assert doc["load"]["R"] == pytest.approx(15.0 / rig.mu_d)


def test_t_eval_from_arange_may_overshoot_t_end_by_rounding(rig):
    te = np.arange(0.0, 0.3 + 0.5 * 0.1, 0.1)  # ends at 0.30000000000000004
    assert te[-1] > 0.3
    tr = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.3, t_eval=te)
    assert tr.t.size == 4 and tr.t[-1] == 0.3


def test_ideal_loads_report_constant_P_and_slip(rig):
    tr = simulate(rig, Ziegler(2.0), (0.1, 0.0), t_end=0.5)
    assert np.all(tr.P == 2.0) and np.all(tr.slip)
    assert tr.n_band == 0


def test_failure_is_reported_never_silent(rig):
    tr = simulate(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=1.0, max_steps=50)
    assert tr.outcome == "integration_failed"
    assert "max_steps" in tr.message
    assert tr.n_steps == 50 and tr.final_time < 1.0
    assert np.all(np.isfinite(tr.alpha1)) and tr.t[-1] == tr.final_time
    with pytest.raises(IntegrationError, match="max_steps"):
        simulate(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=1.0, max_steps=50,
                 strict=True)


def test_angle_limit_stops_a_divergent_run(rig):
    """Ziegler load far beyond flutter, no blade to leave: the rotation grows to alpha_max."""
    tr = simulate(rig.replace(c1=0.0, c2=0.0), Ziegler(100.0), (0.05, 0.0), t_end=5.0,
                  alpha_max=1.0)
    assert tr.outcome == "diverged"
    assert max(abs(tr.final_state[0]), abs(tr.final_state[1])) == pytest.approx(1.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"alpha0": (0.1,)}, "alpha0"),
    ({"alpha0": (0.1, math.nan)}, "alpha0"),
    ({"omega0": "fast"}, "omega0"),
    ({"t_end": 0.0}, "t_end = 0.0"),
    ({"t_end": math.inf}, "t_end"),
    ({"rtol": 0.0}, "rtol"),
    ({"rtol": 1e-16}, "rtol"),
    ({"rtol": 2.0}, "rtol"),
    ({"atol": -1.0}, "atol"),
    ({"t_eval": [0.5, 0.2]}, "t_eval"),
    ({"t_eval": [0.0, 20.0]}, "t_eval"),
    ({"method": "euler"}, "method = 'euler'"),
    ({"method": "scipy-Euler"}, "scipy-Radau"),
    ({"max_steps": 0}, "max_steps"),
    ({"alpha0": (1.0, 1.0)}, "off the blade"),
    ({"alpha0": (3.5, 0.0), "load": Dead(1.0)}, "alpha_max"),
    ({"load": 15.0}, "not a load"),
    ({"load": Reut}, "not a load"),
    ({"column": "bigoni2020"}, "not a Column"),
])
def test_bad_inputs_raise_parameter_error_naming_them(rig, kwargs, match):
    args = {"column": rig, "load": FrictionReut(P0=15.0), "alpha0": (0.1, 0.1),
            "t_end": 1.0} | kwargs
    with pytest.raises(ParameterError, match=match):
        simulate(**args)


@pytest.mark.parametrize("kwargs, match", [
    ({"max_step": True}, r"max_step = True is not a number; allowed: a finite number > 0 \[s\]"),
    ({"max_step": 0.0}, r"max_step = 0.0 is out of range; allowed: a finite number > 0 \[s\]"),
    ({"max_step": math.nan}, "max_step = nan is out of range"),
    ({"t_end": -1.0},
     r"t_end = -1.0 is out of range; allowed: a finite number > 0, of magnitude 1e-15 to "
     r"1e\+15 \[s\]"),
    ({"atol": 0.0}, r"atol = 0.0 is out of range; allowed: a finite number > 0, of magnitude "
                    r"1e-100 to 1e\+15 \[rad, rad/s\]"),
    ({"rtol": 1.0}, r"rtol = 1.0 is out of range; allowed: a finite number in \[2.22e-14, 1\)"),
    ({"first_step": -1e-3}, "first_step = -0.001 is out of range"),
    ({"alpha_max": 0.0}, r"alpha_max = 0.0 is out of range; allowed: a finite number > 0 \[rad\]"),
    ({"steady_fraction": 0.0}, r"steady_fraction = 0.0 is out of range; allowed: .*\[0.01, 0.5\]"),
    ({"tolerance": 1.0}, r"tolerance = 1.0 is out of range; allowed: .*\(0, 1\)"),
])
def test_scalar_inputs_share_one_message_format(rig, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        simulate(rig, Reut(2.0), (0.1, 0.0), **({"t_end": 0.1} | kwargs))


def test_numpy_scalars_are_numbers(rig):
    ref = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.1, max_step=0.01)
    tr = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=np.float32(0.1), max_step=np.float32(0.01),
                  rtol=np.float64(1e-8), atol=np.float32(1e-10))
    assert tr.n_steps == ref.n_steps and tr.outcome == ref.outcome
    assert simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.1, max_step=np.inf).n_steps > 0


@pytest.mark.parametrize("load, exact", [
    (FrictionReut(P0=15.0), True), (FrictionReut(P0=15.0, law="coulomb"), True),
    (Dead(1.0), True), (Ziegler(3.0), True), (Reut(2.0), True),
    # numpy's own vectorised exp, tan and tanh may round otherwise than the C library's
    (FrictionReut(P0=15.0, law="stribeck", mu_s=0.9), False),
    (FrictionReut(P0=15.0, law="tanh"), False), (Contact(1.0), False)])
def test_compiled_derived_quantities_are_the_numpy_ones(rig, load, exact):
    """The derived arrays of a compiled run (reut._codegen.trace_observables) against
    reut.system.observables on its samples: the same operations in the same order."""
    from reut.system import SAMPLE_NAMES, observables

    sim = sys.modules["reut.simulate"]
    tr = simulate(rig, load, (-0.2, -0.2), t_end=1.0)
    p = sim.prepare(rig, load, (-0.2, -0.2), t_end=1.0).params
    ref = observables(p, tr.alpha.T, tr.omega.T, P=tr.P if tr.stick_time is not None else None)
    # bit for bit where numpy's sin and cos round as the C library's (which the compiled loop
    # calls, as Python's math does) on these angles; a numpy with other routines: to 1e-14
    angles = np.concatenate([tr.alpha.ravel(), tr.alpha[:, 0] - tr.alpha[:, 1]])
    libm = [f(x) for x in angles.tolist() for f in (math.sin, math.cos)]
    exact = exact and np.array_equal(np.stack([np.sin(angles), np.cos(angles)], 1).ravel(),
                                     libm)
    for name in SAMPLE_NAMES:
        assert getattr(tr, name).shape == ref[name].shape == tr.t.shape, name
        if exact:
            np.testing.assert_array_equal(getattr(tr, name), ref[name], err_msg=name)
        else:
            np.testing.assert_allclose(getattr(tr, name), ref[name], rtol=1e-14,
                                       atol=1e-14 * np.max(np.abs(ref[name])), err_msg=name)


def test_a_one_link_chain_has_one_derived_value_per_sample_with_any_method(tmp_path):
    """The sliding speed of one link is v_p alone (no angle in it): numpy's observables gave
    it as one number, so that a one-link run by scipy's methods had a 0-d v_rel and its CSV
    failed; every method now gives one value per sample."""
    from reut import Chain

    chain = Chain(lengths=(0.2,), densities=(0.3,), stiffnesses=(0.5,), blade_length=0.1)
    for method in ("dopri5", "scipy-RK45"):
        tr = simulate(chain, Dead(0.1), (0.1,), t_end=0.2, method=method)
        for name in ("v_rel", "slip", "mode", "P", "c", "power", "energy"):
            assert getattr(tr, name).shape == tr.t.shape, (method, name)
        tr.write_csv(tmp_path / f"{method}.csv")


def test_ideal_load_v_rel_is_catzone_in_the_fixed_frame(rig):
    from reut.friction import relative_velocity

    tr = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.2)
    np.testing.assert_array_equal(
        tr.v_rel, relative_velocity(rig, tr.alpha1, tr.alpha2, tr.omega1, tr.omega2, v_p=0.0))
    fr = simulate(rig, FrictionReut(P0=15.0), (0.1, 0.1), t_end=0.2)
    np.testing.assert_array_equal(
        fr.v_rel, relative_velocity(rig, fr.alpha1, fr.alpha2, fr.omega1, fr.omega2))


def test_a_non_finite_derived_quantity_is_a_failure_never_a_file(rig, monkeypatch):
    sim = sys.modules["reut.simulate"]  # the module (reut.simulate is the function)

    real = sim._observed  # the derived quantities of a run (compiled or numpy)

    def overflowing(*args, **kwargs):
        out = dict(real(*args, **kwargs))
        out["power"] = np.array(out["power"], dtype=float)
        out["power"][-1] = -np.inf
        return out

    monkeypatch.setattr(sim, "_observed", overflowing)
    tr = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.2)
    assert tr.outcome == "integration_failed"
    assert "power is not finite at t = 0.2 s" in tr.message
    with pytest.raises(IntegrationError, match="non-finite"):
        tr.to_csv()
    with pytest.raises(IntegrationError, match="power is not finite"):
        simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.2, strict=True)


def test_finite_derived_values_whose_sum_overflows_are_no_failure(rig, monkeypatch):
    """finish checks each derived array by its sum first: a sum that overflows while every
    value is finite is looked at value by value, and the run is not failed for it."""
    sim = sys.modules["reut.simulate"]
    real = sim._observed

    def huge(*args, **kwargs):
        out = dict(real(*args, **kwargs))
        out["power"] = np.full_like(np.asarray(out["power"], dtype=float), 1e308)
        return out

    monkeypatch.setattr(sim, "_observed", huge)
    tr = simulate(rig, Reut(2.0), (0.1, 0.0), t_end=0.2)
    assert tr.outcome != "integration_failed" and np.all(tr.power == 1e308)


def test_unknown_keywords_are_rejected(rig):
    with pytest.raises(TypeError, match="rtl"):
        simulate(rig, Reut(1.0), (0.1, 0.0), rtl=1e-6)


def test_friction_needs_the_rig_parameters(rig):
    with pytest.raises(ParameterError, match="v_p"):
        simulate(rig.replace(v_p=None), FrictionReut(P0=15.0), (0.1, 0.1), t_end=1.0)
    with pytest.raises(ParameterError, match="eps"):
        simulate(rig.replace(eps=None), FrictionReut(P0=15.0), (0.1, 0.1), t_end=1.0)


def test_import_reut_does_not_import_numba():
    code = "import sys, reut; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def _summaries_of(run):
    """summarise() and the summary of finish()'s Trajectory of one prepared run."""
    sim = sys.modules["reut.simulate"]
    raw = run.integrator.integrate_batch([run.problem], run.t_all, rtol=run.rtol,
                                         atol=run.atol, first_step=run.first_step,
                                         max_step=run.max_step, max_steps=run.max_steps)[0]
    return sim.summarise(run, raw), sim.summary_of(sim.finish(run, raw))


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


@pytest.mark.parametrize("load, a0, kw", [
    (FrictionReut(P0=15.0, law="coulomb"), (-0.2, -0.2), {}),
    (FrictionReut(P0=15.0, law="coulomb", mu_s=0.9), (-0.2, -0.2), {}),
    (FrictionReut(P0=3.0, law="coulomb"), (-0.2, -0.2), {}),
    (FrictionReut(P0=15.0), (-0.2, -0.2), {}),
    (FrictionReut(P0=15.0, law="tanh"), (-0.2, -0.2), {}),
    (FrictionReut(P0=15.0, law="stribeck", mu_s=0.9), (-0.2, -0.2), {}),
    (FrictionReut(P0=60.0), (-0.2, -0.2), {}),
    (FrictionReut(P0=15.0), (-0.2, -0.2), {"max_steps": 50}),  # stopped: integration_failed
    (Reut(8.0), (0.05, 0.05), {}),  # leaves the blade
    (Dead(8.0), (0.05, 0.05), {}),  # diverges
    (Ziegler(3.0), (0.3, -0.2), {}), (Contact(3.0), (0.4, 0.0), {}),
])
def test_a_sweeps_summary_is_the_trajectorys(rig, load, a0, kw):
    """reut.simulate.summarise (the sweeps' summary of a run, without its derived arrays)
    gives every figure of finish()'s Trajectory, the same values: outcomes, amplitudes,
    period, final state, counters, the contact's statistics."""
    sim = sys.modules["reut.simulate"]
    run = sim.prepare(rig, load, a0, t_end=4.0, **kw)
    fast, ref = _summaries_of(run)
    assert fast.keys() == ref.keys()
    assert [k for k in fast if not _same(fast[k], ref[k])] == []
    if "max_steps" in kw:
        assert fast["outcome"] == "integration_failed" and fast["final_state"] is None


def test_a_sweeps_summary_of_a_chain_and_of_own_times(rig):
    """A three-link chain's summary; a run with its own output times (t_eval) is summarised
    from its Trajectory, whose classification grid differs."""
    from reut import Chain

    sim = sys.modules["reut.simulate"]
    chain = Chain(lengths=(0.1, 0.1, 0.05), densities=(0.3, 0.3, 0.3),
                  stiffnesses=(0.5, 0.5, 0.5), viscosities=(1e-3, 1e-3, 1e-3),
                  blade_length=0.1)
    for run in (sim.prepare(chain, Ziegler(0.5), (0.05, 0.0, -0.05), t_end=3.0),
                sim.prepare(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=2.0,
                            t_eval=np.linspace(0.0, 2.0, 57))):
        fast, ref = _summaries_of(run)
        assert [k for k in fast if not _same(fast[k], ref[k])] == []


def test_a_summary_with_values_beyond_its_bound_is_the_trajectorys(rig, monkeypatch):
    """Beyond reut.simulate.SUMMARY_BOUND (here lowered below the run's own values) the
    summary is finish()'s, whose derived quantities are all computed and checked."""
    sim = sys.modules["reut.simulate"]
    calls = []
    finish = sim.finish
    monkeypatch.setattr(sim, "finish", lambda run, raw: calls.append(1) or finish(run, raw))
    run = sim.prepare(rig, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=2.0)
    _summaries_of(run)
    assert len(calls) == 1  # the reference's own call: within the bound
    monkeypatch.setattr(sim, "SUMMARY_BOUND", 0.1)
    fast, ref = _summaries_of(run)
    assert len(calls) == 3 and [k for k in fast if not _same(fast[k], ref[k])] == []


@pytest.mark.parametrize("links", [1, 2, 3])
def test_the_derived_quantities_are_finite_within_the_summary_bound(links):
    """reut.simulate.summarise skips the derived quantities where every parameter, state and
    load is within SUMMARY_BOUND, because they are finite there: each compiled loop of the
    derived quantities (every load and law of the column; the contact load and the stribeck
    law of one and three links) evaluated with every parameter and state at the bound, of
    either sign, and angles at pi/2 (the contact distance divides by a cosine)."""
    from reut import Chain
    from reut._codegen import specialised_kernels
    from reut.system import pack

    sim = sys.modules["reut.simulate"]
    B = sim.SUMMARY_BOUND
    chain = Chain(lengths=(0.1,) * links, densities=(0.3,) * links,
                  stiffnesses=(0.5,) * links, blade_length=0.1)
    rng = np.random.default_rng(1)
    loads = [Dead(1.0), Ziegler(1.0), Contact(1.0), Reut(1.0)] + [
        FrictionReut(R=1.0, v_p=0.1, mu_s=0.6, mu_d=0.5, eps=0.1, law=law)
        for law in ("martins", "tanh", "stribeck", "coulomb")]
    if links != 2:  # every kind for the column; for 1 and 3 links (the same formulas over
        # other sums, about 1.5 s of compiling a kind) the contact load, whose force divides
        # by a cosine, and the stribeck law, whose exponential is the only one
        loads = [loads[2], loads[6]]
    for load in loads:
        p = pack(chain, load)
        kern = specialised_kernels(p)
        if kern is None:
            pytest.skip("no compiled kernels (no cache folder)")
        y = rng.choice([-B, B], size=(64, 2 * links))
        y[:8, :links] = np.pi / 2
        y[8:16, :links] = -np.pi / 2
        P = rng.choice([-B, B], size=64)
        out = np.empty((7, 64))
        for trial in range(8):
            q = p.copy()
            body = np.r_[2:8, 9:q.size]  # all but N, the load's code and the law's
            q[body] = rng.choice([-B, B, 1.0 / B], size=body.size)
            kern.observe(q, y, 64, out)
            assert np.all(np.isfinite(out[1:])), (load, trial)  # P is checked by summarise
            kern.observe_given(q, y, 64, P, out)
            assert np.all(np.isfinite(out)), (load, trial)


@pytest.mark.parametrize("law", ["martins", "coulomb"])
def test_the_contact_statistics_do_not_depend_on_the_output_times(rig, law):
    """Review: with t_eval of 11 samples the stick fraction was 0.8 (0.89 on the default
    grid), with [0, 10] s the mean load 10.25 N (4.14 N): like the outcome, the contact's
    statistics are the classification grid's, whatever output times are asked for."""
    load = FrictionReut(P0=15.0, law=law)
    ref = simulate(rig, load, (-0.2, -0.2), t_end=4.0)
    for t_eval in (np.linspace(0.0, 4.0, 11), np.array([0.0, 4.0]), np.linspace(2.0, 4.0, 5)):
        tr = simulate(rig, load, (-0.2, -0.2), t_end=4.0, t_eval=t_eval)
        assert tr.t.size == t_eval.size
        for name in ("stick_fraction", "switches", "friction_load_mean",
                     "friction_load_median"):
            assert getattr(tr, name) == getattr(ref, name), name


def test_no_decay_towards_a_straight_state_that_is_unstable_at_the_load():
    """A decay towards the straight state where the straight state's linearisation flutters is
    no decay (review as a new user): the Reut load at 5.6 N (above the Hopf point 5.547 N of
    Sect. 2.2) from the 5.7 N cycle falls 0.31, 0.27, 0.25, 0.23 rad over four 5-s windows
    and settles on its small cycle (0.190 rad in a 120-s run), and was "decaying towards
    rest"; at 5.8 N from alpha = 1e-10 rad the motion grows fivefold below the amplitude at
    rest and was "at rest". Both are transient now. A decay towards a buckled rest state
    (the dead load at 3.5 N, past its divergence; at 1.7 N, lightly damped, swinging across
    the straight state between the wells) stays decay, and so does a decay below the Hopf
    point and a run that starts exactly straight."""
    rig = Column.preset("bigoni2020")
    cycle = simulate(rig, Reut(5.7), (0.01, 0.0), t_end=120.0)
    assert cycle.outcome == "limit_cycle"
    s = cycle.final_state
    settling = simulate(rig, Reut(5.6), s[:2], s[2:], t_end=20.0)
    assert settling.outcome == "transient"
    assert settling.message.startswith("not decaying to rest") and "flutter" in settling.message
    tiny = simulate(rig, Reut(5.8), (1e-10, 0.0), t_end=20.0)
    assert tiny.outcome == "transient" and tiny.message.startswith("near the straight state")
    assert simulate(rig, Reut(5.4), s[:2], s[2:], t_end=20.0).outcome == "decay"
    buckled = simulate(rig, Dead(3.5), (0.05, 0.05), t_end=30.0)
    assert buckled.outcome == "decay" and abs(buckled.final_state[0]) > 1.0
    # divergence: a lightly damped column swinging across the straight state between its two
    # buckled wells decays into one of them (review of the change: it had become transient)
    swing = simulate(rig.replace(c1=3e-4, c2=3e-4), Dead(1.7), (0.8, 0.8), t_end=20.0)
    assert swing.outcome == "decay"
    # exactly on the straight state, which no run leaves: at rest, not "run longer"
    assert simulate(rig, Reut(5.8), (0.0, 0.0), t_end=20.0).outcome == "decay"

"""The Rosenbrock method RODAS4 on the compiled driver (issue 8, first part): its published
coefficients against the order conditions, its observed order, and its runs against
Dormand-Prince's (the same motion, the same events, far fewer steps in the friction band)."""

from __future__ import annotations

import numpy as np
import pytest

import reut
import reut.system
from reut.integrate import Rodas4, Rodas5P, get_integrator


def _conditions(alpha, G, b, gamma):
    """Residuals of the order conditions of Rosenbrock methods up to order 4 (Hairer & Wanner
    1996, Sect. IV.7, Table 7.1), for ``(I - h gamma J) k_i = h f(y + sum alpha_ij k_j) +
    h J sum_j gamma_ij k_j``, ``y1 = y + sum b_i k_i``; ``beta = alpha + Gamma`` off the
    diagonal."""
    beta = alpha + np.tril(G, -1)
    a_ = alpha.sum(axis=1)
    bp = beta.sum(axis=1)
    g = gamma
    return {
        1: [b.sum() - 1.0],
        2: [b @ bp - (0.5 - g)],
        3: [b @ a_**2 - 1 / 3, b @ (beta @ bp) - (1 / 6 - g + g**2)],
        4: [b @ a_**3 - 1 / 4,
            b @ (a_ * (alpha @ bp)) - (1 / 8 - g / 3),
            b @ (beta @ a_**2) - (1 / 12 - g / 3),
            b @ (beta @ (beta @ bp)) - (1 / 24 - g / 2 + 1.5 * g**2 - g**3)],
    }


def test_rodas4_coefficients_satisfy_the_order_conditions():
    """RODAS4 (Hairer & Wanner 1996, Sect. IV.7; the coefficients of rodas.f): order 4, the
    embedded solution order 3, and stiffly accurate (the last row of alpha + Gamma is b)."""
    alpha, G, b, b_hat, gamma = Rodas4.standard_form()
    assert gamma == 0.25 and np.allclose(np.diag(G), gamma)
    for order, res in _conditions(alpha, G, b, gamma).items():
        assert np.max(np.abs(res)) < 1e-12, order
    for order, res in _conditions(alpha, G, b_hat, gamma).items():
        if order <= 3:
            assert np.max(np.abs(res)) < 1e-12, order
        else:  # the embedded method is of order 3 only
            assert np.max(np.abs(res)) > 1e-6
    np.testing.assert_allclose((alpha + G)[-1], b, atol=1e-12)  # b_s = gamma_ss too


def _fixed_step_run(h, t_end=1.0):
    col = reut.Column.preset("bigoni2020")
    tr = reut.simulate(col, reut.Reut(8.0), (0.05, -0.02), t_end=t_end, method="rodas4",
                       rtol=0.5, atol=10.0, first_step=h, max_step=h)
    return np.array(tr.final_state)


def test_rodas4_converges_at_fourth_order():
    """Constant steps (tolerances so loose that every step is accepted at max_step): halving
    the step divides the error by about 2^4."""
    col = reut.Column.preset("bigoni2020")
    ref = np.array(reut.simulate(col, reut.Reut(8.0), (0.05, -0.02), t_end=1.0, rtol=1e-12,
                                 atol=1e-14).final_state)
    errs = [np.max(np.abs(_fixed_step_run(h) - ref)) for h in (0.02, 0.01, 0.005)]
    rates = [np.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(3.5 < r < 4.8 for r in rates), (errs, rates)


def test_rosenbrock_and_dopri5_give_the_same_limit_cycle():
    """The 15 N friction run of the rig (eps = 0.04) at rtol 1e-8: amplitude and period agree
    to 1e-6, with about a tenth of the steps."""
    col = reut.Column.preset("bigoni2020")
    load = reut.FrictionReut(P0=15.0)
    d = reut.simulate(col, load, (0.01, 0.0), t_end=10.0, method="dopri5")
    for method in ("rodas4", "rodas5p"):
        r = reut.simulate(col, load, (0.01, 0.0), t_end=10.0, method=method)
        assert d.outcome == r.outcome == "limit_cycle"
        assert r.amplitude_alpha1 == pytest.approx(d.amplitude_alpha1, rel=1e-6)
        assert r.amplitude_alpha2 == pytest.approx(d.amplitude_alpha2, rel=1e-6)
        assert r.period == pytest.approx(d.period, rel=1e-6)
        assert r.method == method and r.n_steps < 0.2 * d.n_steps


@pytest.mark.parametrize("load, alpha0, t_end, outcome", [
    (reut.FrictionReut(P0=60.0), (0.02, -0.01), 3.0, "off_blade"),
    (reut.Ziegler(100.0), (0.05, 0.0), 5.0, "diverged"),
])
def test_rodas4_stops_at_the_same_events(load, alpha0, t_end, outcome):
    col = reut.Column.preset("bigoni2020")
    if isinstance(load, reut.Ziegler):
        col = col.replace(c1=0.0, c2=0.0)
    d = reut.simulate(col, load, alpha0, t_end=t_end, alpha_max=1.0, method="dopri5")
    for method in ("rodas4", "rodas5p"):
        r = reut.simulate(col, load, alpha0, t_end=t_end, alpha_max=1.0, method=method)
        assert d.outcome == r.outcome == outcome
        assert r.final_time == pytest.approx(d.final_time, rel=1e-6)


def test_rodas4_for_a_chain_of_five_links():
    """Any N: a 5-link chain (the generic kernel) under the friction load."""
    chain = reut.Chain(lengths=(0.05,) * 5, densities=(0.3,) * 5, stiffnesses=(0.8,) * 5,
                       viscosities=(0.005,) * 5, blade_length=0.2, blade_density=0.4)
    load = reut.FrictionReut(P0=2.0, v_p=0.02, mu_d=0.7, eps=0.04)
    a0 = (0.01, 0.0, 0.0, 0.0, 0.0)
    d = reut.simulate(chain, load, a0, t_end=1.0, method="dopri5")
    for method in ("rodas4", "rodas5p"):
        r = reut.simulate(chain, load, a0, t_end=1.0, method=method)
        np.testing.assert_allclose(r.final_state, d.final_state, atol=1e-6)
        assert get_integrator(method).name == method


def test_rodas5p_coefficients_satisfy_the_order_conditions():
    """Rodas5P (Steinebach 2023): the conditions up to order 4 of Hairer & Wanner's Table 7.1
    hold for the solution and for the embedded order-4 solution; stiffly accurate. (Order 5
    is checked by the observed convergence below.)"""
    alpha, G, b, b_hat, gamma = Rodas5P.standard_form()
    assert gamma == pytest.approx(0.21193756319429014) and np.allclose(np.diag(G), gamma)
    for which in (b, b_hat):
        for order, res in _conditions(alpha, G, which, gamma).items():
            assert np.max(np.abs(res)) < 1e-11, order
    np.testing.assert_allclose((alpha + G)[-1], b, atol=1e-11)


def test_rodas5p_converges_at_fifth_order():
    col = reut.Column.preset("bigoni2020")
    ref = np.array(reut.simulate(col, reut.Reut(8.0), (0.05, -0.02), t_end=1.0, rtol=1e-13,
                                 atol=1e-15, method="dopri5").final_state)

    def run(h):
        return np.array(reut.simulate(col, reut.Reut(8.0), (0.05, -0.02), t_end=1.0,
                                      method="rodas5p", rtol=0.5, atol=10.0, first_step=h,
                                      max_step=h).final_state)

    errs = [np.max(np.abs(run(h) - ref)) for h in (0.02, 0.01, 0.005)]
    rates = [np.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(4.4 < r < 6.0 for r in rates), (errs, rates)


@pytest.mark.parametrize("method", ["rodas4", "rodas5p"])
def test_straight_line_step_is_the_generic_step(method):
    """The two-link kernels' Rosenbrock step (reut._codegen, the Jacobian's block structure
    and Cramer's rule) gives the generic step's result (LU with pivoting) to rounding."""
    from reut import _codegen, _kernels

    col = reut.Column.preset("bigoni2020")
    p = reut.system.pack(col, reut.FrictionReut(P0=15.0))
    K = _codegen.specialised_kernels(p)
    a, mb, c, e, d, gamma, _ = get_integrator(method).coefficients()
    y = np.array([-0.1, 0.05, 0.2, -0.3])
    f = _kernels.rhs_array(y, p)
    jac = _kernels.jacobian_array(y, p).ravel()
    out = []
    tag = np.array([float(_codegen.rosenbrock_tag(get_integrator(method).coefficients()))])
    assert tag[0] > 0
    for step in (getattr(K, f"ros_step_t{int(tag[0])}"), _kernels.ros_step):
        y_new, Q = np.empty(4), np.zeros((4, d.shape[0] + 1))
        err = step(p, y, f, 1e-3, jac, a, mb, c, e, d, gamma, np.empty((4, 4)),
                   np.empty(4, np.int64), np.empty((mb.size, 4)), y_new, np.empty(4), Q,
                   np.empty(_physics_ws()), 1e-8, 1e-10)
        out.append((err, y_new, Q))
    # the error estimate U_s is a small difference: agreement to rounding amplified
    assert out[0][0] == pytest.approx(out[1][0], rel=1e-6)
    np.testing.assert_allclose(out[0][1], out[1][1], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(out[0][2], out[1][2], rtol=1e-9, atol=1e-9)


def _physics_ws():
    from reut import _physics

    return _physics.workspace_size(2)


def _same_raw(a, b) -> bool:
    """Two raw solutions with the same numbers (bit for bit) and counts (not the wall time)."""
    return (a.status == b.status and a.t_final == b.t_final
            and np.array_equal(a.t, b.t) and np.array_equal(a.y, b.y)
            and np.array_equal(a.y_final, b.y_final)
            and (a.n_steps, a.n_rejected, a.n_rhs, a.n_band)
            == (b.n_steps, b.n_rejected, b.n_rhs, b.n_band))


@pytest.mark.parametrize("method", ["rodas5p", "rodas4"])
@pytest.mark.parametrize(("stops", "end"), [
    ({}, "off_blade"),
    ({"max_steps": 1500}, "max_steps"),
    ({"alpha_max": 0.3}, "angle_limit"),
    ({"max_step": 1e-4, "max_steps": 20_000}, "max_steps"),
])
def test_the_two_lane_batch_gives_each_run_as_alone(method, stops, end):
    """A batch runs two problems at a time in lockstep (reut._kernels.integrate_batch_lanes,
    with the two steps interleaved in the two-link kernels): each run's output, final state,
    status and counts equal the run alone bit for bit, with an odd number of runs (a lane
    idle at the end), runs of very different lengths, and every way a run ends."""
    column = reut.Column.preset("bigoni2020")
    integrator = get_integrator(method)
    loads = (1.0, 15.0, 60.0, 200.0, 8.0)
    states = ((-0.2, -0.2, 0.0, 0.0), (-0.2, -0.2, 0.0, 0.0), (0.3, -0.1, 0.5, 0.0),
              (-0.2, -0.2, 0.0, 0.0), (0.1, 0.05, -0.2, 0.3))
    alpha_max = stops.get("alpha_max", np.pi)
    problems = [reut.integrate.Problem(
        params=reut.system.pack(column, reut.FrictionReut(P0=P0)), y0=np.array(y0),
        t_end=3.0, off_blade=True, alpha_max=alpha_max)
        for P0, y0 in zip(loads, states, strict=True)]
    t_eval = np.linspace(0.0, 3.0, 301)
    kw = dict(rtol=1e-8, atol=1e-10, max_step=stops.get("max_step", np.inf),
              max_steps=stops.get("max_steps", 100_000_000))
    batch = integrator.integrate_batch(problems, t_eval, **kw)
    alone = [integrator.integrate(pb, t_eval, **kw) for pb in problems]
    ends = {raw.status for raw in alone}
    assert end in ends and len(ends) >= 2  # runs ended in other ways beside
    for one, other in zip(batch, alone, strict=True):
        assert _same_raw(one, other)
    first = integrator.integrate_batch(problems[:1], t_eval, **kw)  # one run: a lane idle
    assert _same_raw(first[0], alone[0])


def test_the_two_lane_batch_stops_as_the_one_run_batch():
    """Interrupted before it starts (Ctrl-C), the two-lane batch returns what the batch of
    single runs returns: every run INTERRUPTED, nothing computed."""
    from reut import _codegen, _kernels

    column = reut.Column.preset("bigoni2020")
    Ps = np.array([reut.system.pack(column, reut.FrictionReut(P0=P0)) for P0 in (5.0, 15.0, 30.0)])
    Y0 = np.tile([-0.2, -0.2, 0.0, 0.0], (3, 1))
    kern = _codegen.specialised_kernels(Ps[0])
    args = (Y0, 1.0, Ps, 1e-8, 1e-10, np.linspace(0.0, 1.0, 11), 0.0, np.inf, 10**8, True,
            np.pi, *Rodas5P.driver_arguments(), np.ones(1, np.int64))
    lanes = Rodas5P.driver(kern, "integrate_batch")(*args)
    single = _kernels.integrate_batch(*args)
    assert lanes[0].tolist() == single[0].tolist() == [_kernels.INTERRUPTED] * 3
    for a, b in zip(lanes[1:], single[1:], strict=True):
        if a.ndim < 3:  # the samples (none written) aside
            assert np.array_equal(a, b)

"""The regularised friction law and the FrictionReut load object."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reut import FrictionReut, ParameterError
from reut.friction import FRICTION_LAWS, friction_coefficient, relative_velocity, sgn_martins

EPS = st.floats(1e-3, 1.0)


@given(x=st.floats(-10, 10), e=EPS)
def test_sgn_martins_is_odd_bounded_and_sign_outside_the_band(x, e):
    g = sgn_martins(x, e)
    assert sgn_martins(-x, e) == -g
    assert abs(g) <= 1.0
    if abs(x) >= e:
        assert g == math.copysign(1.0, x) or x == 0
    else:
        # Martins et al. (1990): (x/e)(2 - |x|/e) inside the band
        assert g == pytest.approx((x / e) * (2 - abs(x) / e), rel=1e-15, abs=1e-300)


@given(e=EPS)
def test_sgn_martins_is_continuous_with_continuous_slope_at_the_band_edge(e):
    h = 1e-7 * e
    assert sgn_martins(e - h, e) == pytest.approx(1.0, abs=1e-12)
    slope_in = (sgn_martins(e - h, e) - sgn_martins(e - 2 * h, e)) / h
    assert abs(slope_in) < 1e-5 / e
    # slope 2/e at the origin (derivative of (x/e)(2 - |x|/e))
    assert sgn_martins(h, e) / h == pytest.approx(2.0 / e, rel=1e-6)


def test_sgn_martins_is_branch_free_and_silent_for_tiny_bands():
    """No 0/0 or overflow warnings (np.where evaluated both branches), same values."""
    x = np.array([-1e300, -2.0, -1e-310, 0.0, 1e-310, 0.5e-300, 1e-300, 3.0, np.inf])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = sgn_martins(x, 1e-300)
        assert sgn_martins(0.0, 1e-300) == 0.0
    np.testing.assert_array_equal(g[[0, 1, 7, 8]], [-1.0, -1.0, 1.0, 1.0])
    assert g[3] == 0.0 and g[5] == pytest.approx(0.75) and g[6] == 1.0


def test_laws_in_the_straight_configuration(rig):
    """P0 = mu_d R exactly for the paper's law; within 1e-15 for tanh at eps = 0.04."""
    for law in FRICTION_LAWS:
        mu = friction_coefficient(1.0, law, rig.mu_s, rig.mu_d, rig.eps)
        assert mu == pytest.approx(rig.mu_d, rel=1e-15)
    assert friction_coefficient(1.0, "martins", 0.9, 0.7, 0.04) == 0.7


@given(x=st.floats(-3, 3), e=EPS, mu_d=st.floats(0, 1))
def test_stribeck_reduces_to_martins_when_mu_s_equals_mu_d(x, e, mu_d):
    a = friction_coefficient(x, "stribeck", mu_d, mu_d, e)
    b = friction_coefficient(x, "martins", mu_d, mu_d, e)
    assert a == pytest.approx(b, rel=1e-14, abs=1e-300)


def test_stribeck_peaks_at_mu_s_at_the_band_edge_and_decays_to_mu_d():
    e, mu_s, mu_d = 0.04, 0.9, 0.7
    edge = friction_coefficient(np.array([e * (1 - 1e-9), e]), "stribeck", mu_s, mu_d, e)
    np.testing.assert_allclose(edge, mu_s, rtol=1e-8)
    far = friction_coefficient(50 * e, "stribeck", mu_s, mu_d, e)
    assert far == pytest.approx(mu_d, rel=1e-12)
    x = np.linspace(e, 2.0, 200)
    assert np.all(np.diff(friction_coefficient(x, "stribeck", mu_s, mu_d, e)) <= 0)


def test_tanh_law_has_the_slope_of_martins_at_zero():
    h = 1e-9
    assert friction_coefficient(h, "tanh", 0.7, 0.7, 0.04) / h == pytest.approx(
        0.7 * 2 / 0.04, rel=1e-6)


def test_relative_velocity_is_catzone(rig):
    a1, a2, w1, w2 = 0.3, -0.1, 1.5, -2.0
    assert relative_velocity(rig, a1, a2, w1, w2) == pytest.approx(
        rig.v_p + rig.l1 * math.sin(a1) * (w2 - w1), rel=1e-15)


def test_normal_force_and_straight_load_convert_both_ways(rig):
    assert FrictionReut(P0=15.0).normal_force(rig) == pytest.approx(15.0 / rig.mu_d)
    assert FrictionReut(R=10.0).straight_load(rig) == pytest.approx(10.0 * rig.mu_d)
    assert FrictionReut(P0=15.0).straight_load(rig) == 15.0
    # at rest in the straight configuration the load is P0
    assert FrictionReut(P0=15.0).load(rig, 0.0, 0.0, 0.0, 0.0) == pytest.approx(15.0, rel=1e-15)
    # a cylinder moving along -e1 pulls
    back = rig.replace(v_p=-rig.v_p)
    assert FrictionReut(P0=-15.0).normal_force(back) == pytest.approx(15.0 / rig.mu_d)
    assert FrictionReut(R=10.0).straight_load(back) == pytest.approx(-10.0 * rig.mu_d)
    assert FrictionReut(R=0.0).load(rig, 0.1, 0.2, 3.0, -1.0) == 0.0


def test_in_band_is_the_regularisation_band(rig):
    load = FrictionReut(P0=15.0)
    a1 = 0.3
    # omega2 - omega1 chosen so that v_rel = 0.5 eps v_p, then 2 eps v_p
    for frac, inside in ((0.5, True), (2.0, False)):
        dw = (frac * rig.eps * rig.v_p - rig.v_p) / (rig.l1 * math.sin(a1))
        assert bool(load.in_band(rig, a1, 0.0, 0.0, dw)) is inside


@pytest.mark.parametrize("kwargs, match", [
    ({}, "exactly one"),
    ({"P0": 1.0, "R": 2.0}, "exactly one"),
    ({"R": -1.0}, "R = -1.0"),
    ({"P0": math.nan}, "P0 = nan"),
    ({"P0": "15"}, "not a number"),
    ({"R": True}, "not a number"),
    ({"P0": 15.0, "law": "dahl"}, "law = 'dahl'"),
    ({"P0": 15.0, "law": ["martins"]}, r"law = \['martins'\] is unknown"),
    ({"P0": 15.0, "law": None}, "law = None is unknown"),
    ({"R": -1.0}, r"friction load R = -1.0 is out of range; allowed: a finite number >= 0, of "
                  r"magnitude <= 1e\+15 \[N\]"),
    ({"P0": 1e300}, r"P0 = 1e\+300 is out of range; allowed: .*magnitude <= 1e\+15 \[N\]"),
    ({"R": 1e16}, r"R = 1e\+16 is out of range"),
])
def test_friction_load_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        FrictionReut(**kwargs)


def test_conversions_need_the_rig_and_consistent_signs(rig):
    with pytest.raises(ParameterError, match="mu_d"):
        FrictionReut(P0=15.0).normal_force(rig.replace(mu_d=None, mu_s=None))
    with pytest.raises(ParameterError, match="mu_s"):
        FrictionReut(P0=15.0, law="stribeck").normal_force(rig.replace(mu_s=None))
    with pytest.raises(ParameterError, match="opposite sign"):
        FrictionReut(P0=-15.0).normal_force(rig)
    with pytest.raises(ParameterError, match="mu_d"):
        FrictionReut(P0=15.0).normal_force(rig.replace(mu_d=0.0, mu_s=0.0))


def test_friction_load_is_frozen():
    load = FrictionReut(P0=15.0)
    with pytest.raises(AttributeError):
        load.P0 = 3.0
    assert load == FrictionReut(P0=15.0) and hash(load) == hash(FrictionReut(P0=15.0))

"""Batched stability maps: the compiled quartic solver and regimes against the per-point path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reut import LOADS, ParameterError, critical_loads, stability_map
from reut._quartic import quartic_roots
from reut.linear import _regimes_at
from strategies import columns


def _match(got, ref):
    """Largest distance from each root in ``got`` to the nearest one in ``ref``."""
    return max(np.min(np.abs(g - ref)) for g in got)


def test_quartic_roots_against_numpy():
    rng = np.random.default_rng(1)
    coef = rng.normal(size=(3000, 5)) * 10.0 ** rng.uniform(-3, 3, size=(3000, 1))
    coef[:, 0] = np.abs(coef[:, 0]) + 1e-3
    got = quartic_roots(coef)
    for i in range(coef.shape[0]):
        ref = np.roots(coef[i])
        assert _match(got[i], ref) <= 1e-9 * max(1.0, np.abs(ref).max()), coef[i]


@pytest.mark.parametrize(
    "roots",
    [
        [1.0, 2.0, 3.0, 4.0],
        [0.0, -1.0, -2.0, -3.0],  # a root at s = 0 (quasi-static bifurcation)
        [1j, -1j, 2j, -2j],  # undamped, marginally stable
        [1 + 2j, 1 - 2j, -3 + 1j, -3 - 1j],
        [-1.0, -1.0, -2.0, -2.0],  # double roots
        [5.0, -5.0, 0.1 + 7j, 0.1 - 7j],
    ],
)
def test_quartic_special_cases(roots):
    coef = np.real(np.poly(roots))[None, :]
    got = quartic_roots(coef)[0]
    tol = 1e-6 if len(set(roots)) < 4 else 1e-10  # double roots: sqrt(eps) accuracy
    assert _match(got, np.array(roots)) <= tol * 10


def test_biquadratic_roots_are_exactly_imaginary():
    coef = np.array([[2.0, 0.0, 7.0, 0.0, 3.0]])
    got = quartic_roots(coef)[0]
    assert np.all(got.real == 0.0)


@given(col=columns(), name=st.sampled_from(list(LOADS)))
def test_map_regimes_match_the_per_point_analysis(col, name):
    u = col.load_unit
    P = np.linspace(-25 * u, 25 * u, 301)
    m = stability_map(col, name, P=P)
    assert np.array_equal(m.regime, _regimes_at(col, name, P))


def test_chart_in_the_c_P_plane(rig):
    P = np.linspace(0.0, 30.0, 200)
    c = np.linspace(0.0, 0.05, 60)
    m = stability_map(rig, "reut", P=P[:, None], c1=c[None, :], c2=c[None, :])
    assert m.shape == (200, 60) and m.eigenvalues.shape == (200, 60, 4)
    # each column of the chart changes regime at the critical loads of that c
    for j in (0, 13, 59):
        cl = critical_loads(rig.replace(c1=c[j], c2=c[j]), "reut", (0.0, 30.0))
        edges = [t.P for t in cl.transitions]
        expect = np.searchsorted(edges, P)  # 0 stable, 1 flutter, 2 divergence
        assert np.array_equal(m.regime[:, j], expect)
    assert m.counts()["stable"] > 0 and sum(m.counts().values()) == m.regime.size
    assert np.all(m.spectral_abscissa[m.regime == 0] <= 1e-12)
    assert set(m.to_dict()["params"]) == {"c1", "c2"}


def test_map_bad_inputs(rig):
    with pytest.raises(ParameterError, match="unknown parameter 'c'"):
        stability_map(rig, "reut", P=[1.0], c=[0.1])
    with pytest.raises(ParameterError, match="does not enter the linear analysis"):
        stability_map(rig, "reut", P=[1.0], v_p=[0.1])
    with pytest.raises(ParameterError, match="parameter c1 has value -0.1"):
        stability_map(rig, "reut", P=[1.0], c1=[-0.1])
    with pytest.raises(ParameterError, match="parameter P has value nan"):
        stability_map(rig, "reut", P=[np.nan])
    with pytest.raises(ParameterError, match=r"do not broadcast.*P \(3,\), k1 \(4,\)"):
        stability_map(rig, "reut", P=np.ones(3), k1=np.ones(4))
    with pytest.raises(ParameterError, match="not real numbers"):
        stability_map(rig, "reut", P=["a"])
    with pytest.raises(ParameterError, match="not real numbers"):
        stability_map(rig, "reut", P=[1.0 + 2j])

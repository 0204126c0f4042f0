"""Chains of N links: the two-link case equals the column, independent derivations for N = 1..8,
the generic linear method against dense scans, and the continuous columns (Beck, paradox)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import reut
from reut import _kernels, _physics, dynamics
from reut.chain import Chain
from reut.cli import main
from reut.continuum import rod_critical_loads
from reut.linear_chain import chain_critical_loads, chain_regimes
from reut.system import pack

CHAIN_TOML = """
[chain]
lengths = [0.12, 0.12]
densities = [0.322, 0.322]
joint_masses = [0.0, 0.0]
stiffnesses = [0.531, 0.531]
viscosities = [0.012, 0.012]
blade_length = 0.25
blade_density = 0.439
"""


@pytest.fixture
def rig():
    return reut.Column.preset("bigoni2020")


@pytest.fixture
def rig_chain_file(tmp_path):
    path = tmp_path / "rig.toml"
    path.write_text(CHAIN_TOML)
    return path


def test_two_link_chain_from_toml_equals_the_column(rig, rig_chain_file):
    chain = Chain.from_toml(rig_chain_file)
    assert chain == rig.to_chain()
    for name in reut.LOADS:
        a, b = reut.critical_loads(rig, name), reut.critical_loads(chain, name)
        assert len(a.transitions) == len(b.transitions)
        for s, t in zip(a.transitions, b.transitions, strict=True):
            assert t.P == pytest.approx(s.P, rel=1e-12) and (s.from_, s.to) == (t.from_, t.to)
        assert b.quasistatic == pytest.approx(a.quasistatic, rel=1e-12)


def test_two_link_chain_friction_run_equals_the_column(rig):
    chain = rig.to_chain()
    load = reut.FrictionReut(P0=15.0)
    rig_load = reut.FrictionReut(P0=15.0, v_p=rig.v_p, mu_d=rig.mu_d, eps=rig.eps)
    a = reut.simulate(rig, load, (-0.2, -0.2), t_end=10.0)
    b = reut.simulate(chain, rig_load, (-0.2, -0.2), t_end=10.0)
    assert np.max(np.abs(np.subtract(a.final_state, b.final_state))) <= 1e-9
    assert a.outcome == b.outcome == "limit_cycle"


def test_generic_linear_method_agrees_with_the_exact_two_link_one(rig):
    for col in (rig, rig.replace(c1=0.0, c2=0.0), rig.replace(c2=0.0, l2=0.2, m_tip=0.01)):
        for name in reut.LOADS:
            a = reut.critical_loads(col, name)
            b = chain_critical_loads(col.to_chain(), name, a.P_range)
            assert [(t.from_, t.to) for t in a.transitions] == [(t.from_, t.to)
                                                                for t in b.transitions]
            for s, t in zip(a.transitions, b.transitions, strict=True):
                assert t.P == pytest.approx(s.P, rel=1e-9)


# -- an independent derivation: Lagrange's equations with sympy, any N ---------------------------
def _derive(n: int):
    """Accelerations of an n-link chain under the four ideal loads, from sympy.

    Positions are written from scratch (links, point masses, a blade of length lb centred at the
    tip); T is integrated over each link and the blade; the generalised forces are the virtual
    work of the force at its point (the tip, or the blade's point on the e1 axis).
    """
    a = sp.symbols(f"a1:{n + 1}")
    w = sp.symbols(f"w1:{n + 1}")
    s_, P, lb, rb = sp.symbols("s P lb rb")
    ls = sp.symbols(f"l1:{n + 1}", positive=True)
    rs = sp.symbols(f"r1:{n + 1}")
    ms = sp.symbols(f"m1:{n + 1}")
    ks = sp.symbols(f"k1:{n + 1}")
    cs = sp.symbols(f"c1:{n + 1}")
    er = [sp.Matrix([sp.cos(x), sp.sin(x)]) for x in a]
    et = [sp.Matrix([-sp.sin(x), sp.cos(x)]) for x in a]
    joints = [sp.zeros(2, 1)]
    for i in range(n):
        joints.append(joints[-1] + ls[i] * er[i])

    def vel(r):
        return sum((r.diff(a[i]) * w[i] for i in range(n)), sp.zeros(2, 1))

    T = 0
    for i in range(n):
        v = vel(joints[i] + s_ * er[i])
        T += rs[i] * sp.integrate((v.T * v)[0], (s_, 0, ls[i])) / 2
        vj = vel(joints[i + 1])
        T += ms[i] * (vj.T * vj)[0] / 2
    vb = vel(joints[n] - s_ * et[n - 1])
    T += rb * sp.integrate((vb.T * vb)[0], (s_, -lb / 2, lb / 2)) / 2
    U = sum(ks[i] * (a[i] - (a[i - 1] if i else 0)) ** 2 / 2 for i in range(n))
    D = sum(cs[i] * (w[i] - (w[i - 1] if i else 0)) ** 2 / 2 for i in range(n))
    M = sp.Matrix(n, n, lambda i, j: sp.diff(T, w[i], w[j]))
    dTdw = [sp.diff(T, w[i]) for i in range(n)]
    gyro = sp.Matrix([sum(sp.diff(dTdw[i], a[j]) * w[j] for j in range(n)) - sp.diff(T, a[i])
                      for i in range(n)])
    rest = gyro + sp.Matrix([sp.diff(U, a[i]) + sp.diff(D, w[i]) for i in range(n)])
    tip = joints[n]
    c = sp.Symbol("c")
    blade_point = tip - c * et[n - 1]
    c_axis = tip[1] / sp.cos(a[n - 1])
    forces = {
        "dead": (sp.Matrix([-P, 0]), tip, False),
        "ziegler": (-P * er[n - 1], tip, False),
        "contact": (-P * er[n - 1] / sp.cos(a[n - 1]), blade_point, True),
        "reut": (sp.Matrix([-P, 0]), blade_point, True),
    }
    out = {}
    args = (*a, *w, P, lb, rb, *ls, *rs, *ms, *ks, *cs)
    for name, (F, r, on_blade) in forces.items():
        Q = sp.Matrix([(F.T * r.diff(a[i]))[0] for i in range(n)])
        if on_blade:
            Q = Q.subs(c, c_axis)
        out[name] = (sp.lambdify(args, M, "numpy"), sp.lambdify(args, Q - rest, "numpy"))
    return out


@pytest.fixture(scope="module")
def derivations():
    return {n: _derive(n) for n in range(1, 7)}  # about 10 s for the six (7 and 8: 20 s more)


@pytest.mark.parametrize("n", range(1, 7))  # 1 to 4: the generated kernels; 5, 6: the generic
def test_chain_equations_match_the_sympy_derivation(derivations, n):
    rng = np.random.default_rng(n)
    for _ in range(6):
        chain = Chain(lengths=rng.uniform(0.05, 0.3, n), densities=rng.uniform(0.1, 1.0, n),
                      stiffnesses=rng.uniform(0.2, 2.0, n), viscosities=rng.uniform(0, 0.05, n),
                      joint_masses=rng.uniform(0, 0.05, n), blade_length=rng.uniform(0.1, 0.3),
                      blade_density=rng.uniform(0, 0.5))
        y = np.concatenate([rng.uniform(-0.4, 0.4, n), rng.uniform(-3, 3, n)])
        P = float(rng.uniform(-5, 5))
        args = (*y, P, chain.blade_length, chain.blade_density, *chain.lengths,
                *chain.densities, *chain.joint_masses, *chain.stiffnesses, *chain.viscosities)
        for name, (Mf, Rf) in derivations[n].items():
            ref = np.linalg.solve(np.array(Mf(*args), float), np.array(Rf(*args), float).ravel())
            load = reut.LOADS[name](P)
            python = dynamics.make_rhs(chain, load)(0.0, y)
            kernel = _kernels.rhs_array(y, pack(chain, load))
            scale = max(np.max(np.abs(ref)), 1.0)
            assert np.max(np.abs(python[n:] - ref)) <= 1e-9 * scale, name
            assert np.max(np.abs(kernel[n:] - ref)) <= 1e-9 * scale, name


@pytest.mark.parametrize("n", [1, 3, 5])
def test_jacobian_matches_finite_differences(n):
    rng = np.random.default_rng(10 + n)
    chain = Chain(lengths=rng.uniform(0.05, 0.3, n), densities=rng.uniform(0.1, 1.0, n),
                  stiffnesses=rng.uniform(0.2, 2.0, n), viscosities=rng.uniform(0, 0.05, n),
                  blade_length=0.25, blade_density=0.4)
    loads = [reut.Dead(2.0), reut.Ziegler(2.0), reut.Contact(2.0), reut.Reut(2.0),
             reut.FrictionReut(R=5.0, v_p=0.02, mu_d=0.7, eps=0.5, law="tanh")]
    for load in loads:
        p = pack(chain, load)
        y = np.concatenate([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.05, 0.05, n)])
        J = _kernels.jacobian_array(y, p)
        h = 1e-6
        Jn = np.array([(_kernels.rhs_array(y + h * e, p) - _kernels.rhs_array(y - h * e, p))
                       / (2 * h) for e in np.eye(2 * n)]).T
        assert np.max(np.abs(J - Jn)) <= 1e-5 * max(1.0, np.max(np.abs(J))), load


def test_linear_load_matrices_are_the_linearised_forces():
    """L of Eq. (12) for N links, written out from the linearised forces (Table 1 pattern)."""
    ls = [0.1, 0.2, 0.3, 0.4]
    ch = Chain(lengths=ls, densities=[1.0] * 4, stiffnesses=[1.0] * 4)
    n, D = 4, -np.diag(ls)
    dead = D
    zieg = D.copy()
    zieg[:, -1] += ls
    zieg[-1, :] = 0.0  # follower at the tip: no moment on the last link
    reut_ = D.copy()
    reut_[-1, -1] = 0.0
    reut_[-1, :-1] = ls[:-1]
    contact = zieg.copy()
    contact[-1, :] = ls
    for name, ref in (("dead", dead), ("ziegler", zieg), ("reut", reut_), ("contact", contact)):
        np.testing.assert_allclose(ch.load_matrix(name), ref, atol=1e-15, err_msg=name)
    # Reut's load matrix is the transpose of Ziegler's: the same characteristic equation
    np.testing.assert_allclose(ch.load_matrix("reut"), ch.load_matrix("ziegler").T)
    assert n == ch.links


def _linear_matrices(ls, rs, ms, ks, cs, lb, rb):
    """M, K, C of Eq. (12) for N links, written out independently of reut.

    At alpha = 0 a point at distance s along link k moves transversally with
    ``sum_{i<k} l_i w_i + s w_k`` (to first order); a point of the blade (centred at the tip,
    along e2) at c moves transversally with the tip and along e1 with ``c w_N``; so
    ``T = 1/2 w^T M w`` gives M in closed form. ``U = 1/2 sum k_i (a_i - a_{i-1})^2`` and the
    same for the viscosities give ``K = D^T diag(k) D``, ``C = D^T diag(c) D``.
    """
    n = len(ls)
    M = np.zeros((n, n))
    for k in range(n):
        # link k: integral of rho (u + s e_k)^2, u = sum_{i<k} l_i e_i
        u = np.array([ls[i] if i < k else 0.0 for i in range(n)])
        e = np.eye(n)[k]
        L = ls[k]
        M += rs[k] * (L * np.outer(u, u) + L**2 / 2 * (np.outer(u, e) + np.outer(e, u))
                      + L**3 / 3 * np.outer(e, e))
        tipk = u + L * e  # the joint at the far end of link k carries m_k
        M += ms[k] * np.outer(tipk, tipk)
    tip = np.array(ls, dtype=float)
    M += rb * lb * np.outer(tip, tip)
    M[-1, -1] += rb * lb**3 / 12
    D = np.eye(n) - np.eye(n, k=-1)
    return M, D.T @ np.diag(ks) @ D, D.T @ np.diag(cs) @ D


@pytest.mark.parametrize("n", range(1, 9))
def test_linear_matrices_of_1_to_8_links_match_an_independent_derivation(n):
    rng = np.random.default_rng(100 + n)
    ls, rs, ms = rng.uniform(0.05, 0.3, n), rng.uniform(0.1, 1.0, n), rng.uniform(0, 0.05, n)
    ks, cs = rng.uniform(0.2, 2.0, n), rng.uniform(0, 0.05, n)
    lb, rb = float(rng.uniform(0.1, 0.3)), float(rng.uniform(0, 0.5))
    chain = Chain(lengths=ls, densities=rs, stiffnesses=ks, viscosities=cs, joint_masses=ms,
                  blade_length=lb, blade_density=rb)
    M, K, C = _linear_matrices(ls, rs, ms, ks, cs, lb, rb)
    np.testing.assert_allclose(chain.mass_matrix(), M, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(chain.stiffness_matrix(), K, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(chain.damping_matrix(), C, rtol=1e-12, atol=1e-15)
    # L, Eq. (12): the linearised forces' pattern (Table 1), for any N
    Dl = -np.diag(ls)
    zieg = Dl.copy()
    zieg[:, -1] += ls
    zieg[-1, :] = 0.0
    reut_ = Dl.copy()
    reut_[-1, -1] = 0.0
    reut_[-1, :-1] = ls[:-1]
    contact = zieg.copy()
    contact[-1, :] = ls
    for name, ref in (("dead", Dl), ("ziegler", zieg), ("reut", reut_), ("contact", contact)):
        np.testing.assert_allclose(chain.load_matrix(name), ref, atol=1e-15, err_msg=name)


@st.composite
def chains(draw):
    n = draw(st.integers(3, 8))
    f = st.floats(0.2, 2.0)
    damped = draw(st.booleans())
    return Chain(lengths=[draw(f) * 0.1 for _ in range(n)],
                 densities=[draw(f) for _ in range(n)],
                 stiffnesses=[draw(f) for _ in range(n)],
                 viscosities=[draw(f) * 0.01 if damped else 0.0 for _ in range(n)],
                 joint_masses=[draw(st.sampled_from([0.0, 0.02])) for _ in range(n)])


@settings(max_examples=25, deadline=None)
@given(chain=chains(), name=st.sampled_from(sorted(reut.LOADS)))
def test_no_change_of_regime_is_missed_against_a_dense_scan(chain, name):
    top = 40.0 * chain.load_unit
    cl = reut.critical_loads(chain, name, (-top, top))
    grid = np.linspace(-top, top, 4001)
    codes = chain_regimes(chain, name, grid)
    edges = [t.P for t in cl.transitions]
    # between transitions the regime is constant and as reported
    expect = np.searchsorted(edges, grid)
    regimes = [cl.regime_at_start] + [t.to for t in cl.transitions]
    cell = grid[1] - grid[0]
    for P, k, code in zip(grid, expect, codes, strict=True):
        if edges and min(abs(P - e) for e in edges) < 2 * cell:
            continue
        assert reut.REGIMES[int(code)] == regimes[k], (P, edges)


def test_a_collision_next_to_the_end_of_the_range_is_found():
    """Found by the dense-scan test: a damped 8-link chain whose last change of regime
    (flutter-divergence -> divergence, a collision at 137.234 N) lies in the last cell before
    the end of the range, which the scan of unstable intervals once left out."""
    ch = Chain(lengths=(0.2, 0.1, 0.1, 0.1, 0.05, 0.1, 0.0375, 0.125),
               densities=(1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0),
               stiffnesses=(0.6875, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0),
               viscosities=(0.01,) * 8, joint_masses=(0.0,) * 7 + (0.02,))
    cl = reut.critical_loads(ch, "reut", (-137.5, 137.5))
    last = cl.transitions[-1]
    assert (last.from_, last.to, last.mechanism) == ("flutter-divergence", "divergence",
                                                     "collision")
    assert last.P == pytest.approx(137.2339, abs=1e-3)
    codes = chain_regimes(ch, "reut", np.array([last.P - 1e-6, last.P + 1e-6]))
    assert [reut.REGIMES[c] for c in codes] == ["flutter-divergence", "divergence"]


def test_a_narrow_flutter_window_between_two_hopf_points_is_found():
    """Found by the dense-scan test: a damped 5-link chain flutters between the Hopf loads
    4.4702 and 4.9186 N and again from 5.1989 N; the points just inside a weak crossing count
    as marginal (the rule's tolerance), so the window's midpoint is scanned too."""
    ch = Chain(lengths=(0.125, 0.175, 0.05, 0.125, 0.103125),
               densities=(1.0, 2.0, 2.0, 1.0, 1.875), stiffnesses=(0.203125, 2.0, 1.0, 1.0, 0.5),
               viscosities=(0.00328125, 0.02, 0.005, 0.0025, 0.02),
               joint_masses=(0.0, 0.0, 0.02, 0.0, 0.02))
    cl = reut.critical_loads(ch, "reut", (-65.0, 65.0))
    first = [(round(t.P, 4), t.from_, t.to, t.mechanism) for t in cl.transitions[:3]]
    assert first == [(4.4702, "stable", "flutter", "hopf"), (4.9186, "flutter", "stable", "hopf"),
                     (5.1989, "stable", "flutter", "hopf")]


def test_beck_column_converges_at_second_order_to_20_05():
    res = rod_critical_loads("beck", links=(8, 16, 32))
    errs = [20.0509 - r.flutter for r in res.rows]  # Beck (1952): 20.05 EI/L^2
    assert errs[0] / errs[1] > 3.0 and errs[1] / errs[2] > 3.0  # O(1/N^2)
    assert res.limit_flutter == pytest.approx(20.0509, rel=1e-3)
    reut_col = rod_critical_loads("reut", links=(8, 16, 32))
    assert reut_col.limit_flutter == pytest.approx(res.limit_flutter, rel=1e-9)


def _beck_continuum() -> float:
    """Beck's load from the continuous column's own equations, independently of the chains:
    ``W'''' + p W'' - Omega^2 W = 0`` (EI = m = L = 1) with ``W = W' = 0`` at the clamp and
    ``W'' = W''' = 0`` at the tip (the follower force's transverse part cancels ``p W'``). With
    ``W = C1 cosh ax + C2 sinh ax + C3 cos bx + C4 sin bx``, ``a^2, -b^2`` the roots of ``r^4 + p
    r^2 - Omega^2``, the clamp gives ``C3 = -C1``, ``C4 = -a C2 / b``, and the tip a 2x2
    determinant in ``Omega^2``. Flutter is where its two lowest roots merge: where the
    determinant's minimum between them reaches zero."""
    from scipy.optimize import brentq, minimize_scalar

    def det(w2, p):
        s = np.sqrt(p * p + 4.0 * w2)
        a, b = np.sqrt((s - p) / 2.0), np.sqrt((s + p) / 2.0)
        ch, sh, c, sn = np.cosh(a), np.sinh(a), np.cos(b), np.sin(b)
        return ((a * a * ch + b * b * c) * (a**3 * ch + a * b * b * c)
                - (a * a * sh + a * b * sn) * (a**3 * sh - b**3 * sn)) / ch**2

    def lowest(p):  # the two roots lie near Omega^2 = 121 at the merge
        return minimize_scalar(det, bounds=(60.0, 200.0), args=(p,), method="bounded",
                               options={"xatol": 1e-10}).fun

    # the cantilever's frequencies at p = 0, 3.516 and 22.03 (Omega^2 = 12.36, 485.5; the
    # clamped-free beam's (beta L)^2 = 1.8751^2, 4.6941^2, Timoshenko's Vibration Problems in
    # Engineering): the determinant is checked before it is trusted
    w2 = np.linspace(1.0, 600.0, 6000)
    v = det(w2, 0.0)
    roots = [brentq(det, w2[i], w2[i + 1], args=(0.0,))
             for i in np.nonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0]]
    np.testing.assert_allclose(np.sqrt(roots[:2]), [3.5160, 22.0345], atol=1e-4)
    return brentq(lowest, 19.5, 20.5, xtol=1e-12)


def test_beck_limit_against_the_continuous_column_and_its_error_estimate():
    """Romberg's second level on 4, 8, 16, 32 links gives Beck's load to 3e-7 (Richardson on
    16 and 32 alone: 1.5e-5), and each limit's estimated error is no smaller than its error.
    Reference: the continuous column's determinant (:func:`_beck_continuum`), 20.05095
    EI/L^2; Beck (1952): 20.05."""
    exact = _beck_continuum()
    assert exact == pytest.approx(20.05, abs=1e-3)
    best = rod_critical_loads("beck")
    assert best.flutter_extrapolation == "romberg"
    assert best.limit_flutter == pytest.approx(exact, rel=1e-6)
    assert abs(best.limit_flutter - exact) <= best.limit_flutter_error
    pair = rod_critical_loads("beck", links=(16, 32))
    assert pair.flutter_extrapolation == "richardson"
    assert abs(pair.limit_flutter - exact) > 10 * abs(best.limit_flutter - exact)
    assert abs(pair.limit_flutter - exact) <= pair.limit_flutter_error
    # no divergence in the finest chains (Beck's column has none): no limit, no error
    assert best.limit_divergence is None and best.limit_divergence_error is None
    assert best.to_dict()["error"]["flutter"] == best.limit_flutter_error
    # numpy integers are integers (they were refused as "out of range")
    same = rod_critical_loads("beck", links=np.array([4, 8, 16, 32]))
    assert same.limit_flutter == best.limit_flutter and same.rows[0].links == 4


def test_a_limit_of_coarse_chains_is_said_to_be_coarse(capsys):
    """A limit whose estimated error is more than 1% of it (reut.continuum.COARSE_FRACTION)
    is marked coarse, in words and in the JSON, its numbers unchanged. Beck's column from 2
    and 4 links has a divergence that the 8-link chain lacks, and Beck's column has none
    (Beck 1952); Pflueger's divergence at tip mass ratio 0.5 from 2 and 4 links misses the
    continuum's 89.2647 (the column's determinant, :func:`_pflueger_continuum`) by more than
    its estimated error. The default links are not coarse."""
    from reut.continuum import COARSE_FRACTION

    coarse = rod_critical_loads("beck", links=(2, 4))
    P2, P4 = coarse.rows[0], coarse.rows[1]
    assert coarse.limit_flutter == (4.0 * P4.flutter - P2.flutter) / 3.0  # no number changes
    assert coarse.limit_divergence == (4.0 * P4.divergence - P2.divergence) / 3.0
    assert coarse.flutter_coarse and coarse.divergence_coarse
    assert coarse.limit_flutter_error > COARSE_FRACTION * coarse.limit_flutter
    assert abs(coarse.limit_flutter - _beck_continuum()) > COARSE_FRACTION * 20.05
    assert rod_critical_loads("beck", links=(2, 4, 8)).limit_divergence is None
    pf = rod_critical_loads("pflueger", tip_mass_ratio=0.5, links=(2, 4))
    assert pf.divergence_coarse and abs(pf.limit_divergence - 89.2647) > pf.limit_divergence_error
    best = rod_critical_loads("beck")
    assert best.flutter_coarse is False and best.divergence_coarse is None
    assert best.to_dict()["coarse"] == {"flutter": False, "divergence": None}
    # the command: the same numbers, and the words
    assert main(["rod", "beck", "--links", "2", "4"]) == 0
    out = capsys.readouterr().out
    assert f"{coarse.limit_flutter:12.5f} {coarse.limit_divergence:12.5f}" in out
    assert ("(coarse chains: an estimated error of 12% of the flutter limit and 19% of the "
            "divergence limit, more than 1%: chains this coarse are not to be trusted") in out
    assert out.rstrip().endswith("give finer --links, e.g. 4 8 16 32)")
    assert main(["rod", "beck", "--links", "2", "4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["coarse"] == {"flutter": True, "divergence": True}
    assert doc["coarse_fraction"] == COARSE_FRACTION
    assert doc["limit"]["flutter"] == coarse.limit_flutter
    assert main(["rod", "beck", "--links", "16", "32"]) == 0
    assert "coarse" not in capsys.readouterr().out
    # a curve marks each coarse limit with * and says why below the table
    assert main(["rod", "pflueger", "--tip-mass-ratio", "0.5", "2", "--links", "2", "4",
                 "8"]) == 0  # fmt: skip
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].split()[-1].endswith("*") and len(lines[2].split()) == 5  # divergence
    assert not lines[3].endswith("*")
    assert lines[-1].startswith("  * coarse chains: an estimated error of more than 1% of the")


def test_euler_column_buckles_at_pi_squared_over_4(capsys):
    """The cantilever under a dead load, the conservative reference: divergence at pi^2/4
    EI/L^2 (Euler 1744; Timoshenko & Gere 1961, Sect. 2.1), never flutter, masses or not."""
    res = rod_critical_loads("euler")
    assert res.limit_flutter is None and res.divergence_extrapolation == "romberg"
    assert res.limit_divergence == pytest.approx(np.pi**2 / 4, rel=1e-7)
    assert abs(res.limit_divergence - np.pi**2 / 4) <= res.limit_divergence_error
    heavy = rod_critical_loads("euler", tip_mass_ratio=2.0, eta=0.1)
    assert heavy.limit_divergence == pytest.approx(res.limit_divergence, rel=1e-9)
    with pytest.raises(reut.ParameterError, match="never flutters"):
        rod_critical_loads("euler", eta=None)
    assert main(["rod", "euler", "--damping", "kelvin-voigt"]) == 2
    assert "--eta E" in capsys.readouterr().err


def test_damping_too_light_for_the_regime_rule_is_refused_not_misplaced():
    """With very light damping a pair that crosses at a Hopf load grows below the regime
    rule's Re s > 1e-9 |s|, and the rule put the flutter load far above it (Beck's column of 4
    links, Kelvin-Voigt eta = 1e-9: 11.39 instead of 9.58; eta = 1e-15, below rounding: 19.39,
    above the undamped 16.59). That is now a numerical failure, said as such."""
    from reut import LightDampingError
    from reut.continuum import rod_chain
    from reut.paradox import limit_flutter_load

    for eta in (1e-9, 1e-15):
        with pytest.raises(LightDampingError, match="too light for the regime rule"):
            reut.critical_loads(rod_chain(4, eta_I=eta), "ziegler", (0.0, 100.0))
    ch = Chain(lengths=[0.1] * 8, densities=[0.3] * 8, stiffnesses=[0.5] * 8,
               viscosities=[0.0] * 7 + [1e-6])
    with pytest.raises(LightDampingError):
        reut.critical_loads(ch, "reut", (0.0, 1.0))
    # a Hopf load the rule moved, and that can be located: put back (found by a review:
    # only the last hinge damped, flutter from 0.00080238 N, the rule said 0.00080975 N)
    one = Chain(lengths=[0.0625, 0.0897, 0.0644, 0.137, 0.121, 0.158, 0.0221],
                densities=[0.568, 1.28, 1.24, 1.68, 0.345, 0.868, 0.927],
                stiffnesses=[1.12, 0.833, 1.52, 0.388, 0.309, 0.764, 0.361],
                viscosities=[0.0] * 6 + [0.015], joint_masses=[0.02, 0, 0, 0.02, 0.02, 0.02, 0])
    first = reut.critical_loads(one, "ziegler").transitions[0]
    assert (first.to, first.mechanism) == ("flutter", "hopf")
    assert first.P == pytest.approx(limit_flutter_load(one, "ziegler", damping=[0] * 6 + [1]),
                                    rel=1e-6)
    # heavier damping is untouched: the damped 4-link load is at its vanishing-damping limit
    lim = limit_flutter_load(rod_chain(4), "ziegler")
    ok = reut.critical_loads(rod_chain(4, eta_I=1e-5), "ziegler", (0.0, 100.0)).first("flutter")
    assert ok == pytest.approx(lim, rel=1e-6)
    # a long chain (no exact Hopf loads): the crossing where the real part changes sign, not
    # where the rule sees it (2.5e-5 above it for 32 links at eta = 1e-5)
    lim32 = limit_flutter_load(rod_chain(32), "ziegler")
    P32 = reut.critical_loads(rod_chain(32, eta_I=1e-5), "ziegler", (0.0, 100.0)).first("flutter")
    assert 0.0 <= (P32 - lim32) / lim32 < 1e-5
    with pytest.raises(reut.ConvergenceError):  # what reut rod says: a numerical failure
        rod_critical_loads("beck", eta=1e-9)


def test_two_link_chain_with_heavy_damping_equals_the_column(rig):
    """A two-link chain whose roots spread widely (viscosities 10 N m s/rad) goes through the
    certified maps like the Column; it was refused with an internal class in the message."""
    col = rig.replace(c1=10.0, c2=10.0)
    for load in ("ziegler", "reut"):
        a = reut.critical_loads(col, load)
        b = reut.critical_loads(col.to_chain(), load)
        assert [t.P for t in b.transitions] == pytest.approx([t.P for t in a.transitions],
                                                             rel=1e-9)
        assert reut.eig(col.to_chain(), reut.LOADS[load](30.0)).regime == \
            reut.eig(col, reut.LOADS[load](30.0)).regime


def test_kelvin_voigt_paradox_of_the_continuous_column():
    """Vanishing Kelvin-Voigt damping lowers Beck's 20.05 to about 10.94 EI/L^2 (Bolotin &
    Zhinzher 1969; Kirillov 2013, Sect. 1): the exact vanishing-damping limit of each chain,
    extrapolated, and a small finite damping approaching it."""
    res = rod_critical_loads("beck", eta=None, links=(8, 16, 32))
    assert res.limit_flutter == pytest.approx(10.94, rel=1e-3)
    small = rod_critical_loads("beck", eta=1e-3, links=(8, 16))
    assert small.limit_flutter == pytest.approx(10.94, rel=5e-3)


def test_chain_paradox_limit_equals_the_exact_two_link_one(rig):
    """The first-order perturbation limit for N links equals the column's exact polynomial."""
    from reut.paradox import limit_flutter_load

    for ratio in (1.0, 0.3, 2.0):
        exact = limit_flutter_load(rig, "reut", ratio)
        general = limit_flutter_load(rig, "reut", damping=[1.0, ratio])
        assert general == pytest.approx(exact, rel=1e-10)


def test_pflueger_tip_mass_lowers_the_flutter_load():
    beck = rod_critical_loads("beck", links=(8, 16)).limit_flutter
    pf = rod_critical_loads("pflueger", tip_mass_ratio=0.5, links=(8, 16)).limit_flutter
    assert pf < beck


def _pflueger_continuum(gamma: float, flutter_near=(15.8, 16.3),
                        divergence_near=(89.4, 88.5)) -> tuple[float, float]:
    """Pflueger's column (Pflueger 1955: the follower force, a uniform distributed mass and a
    point mass ``gamma m L`` at the tip) from its own equations, independently of the chains:
    ``W'''' + p W'' - Omega^2 W = 0`` (EI = m = L = 1), ``W = W' = 0`` at the clamp,
    ``W'' = 0`` and ``W''' + gamma Omega^2 W = 0`` at the tip. With ``A = a^2`` and ``-B =
    -b^2`` the roots in ``r^2`` of ``r^4 + p r^2 - Omega^2``, the basis ``cosh(a x)``,
    ``sinh(a x)/a``, ``cos(b x)``, ``sin(b x)/b`` is real for real ``Omega^2`` of either sign;
    the clamp leaves ``u = cosh - cos`` and ``v = sinh/a - sin/b``, and the tip a 2x2
    determinant. Flutter: the two lowest real roots in ``Omega^2 > 0`` merge; divergence
    (after it): two real roots in ``Omega^2 < 0`` appear (a real growth rate). Each is where
    the determinant's extremum between the two roots reaches zero. Returns ``(flutter,
    divergence)`` [EI/L^2], each between the loads of ``flutter_near`` (the first with two
    real roots, the second with none) and ``divergence_near`` (the first with two negative
    roots, the second with none); by default those of tip mass ratio 0.5."""
    from scipy.optimize import brentq, minimize_scalar

    def det(w2, p):
        w2 = np.asarray(w2, dtype=complex)
        s = np.sqrt(p * p + 4.0 * w2)
        A, B = (s - p) / 2.0, (s + p) / 2.0
        a, b = np.sqrt(A), np.sqrt(B)
        f1, f2, f3, f4 = np.cosh(a), np.sinh(a) / a, np.cos(b), np.sin(b) / b
        u, v = f1 - f3, f2 - f4
        u2, v2 = A * f1 + B * f3, A * f2 + B * f4
        u3, v3 = A * A * f2 - B * B * f4, A * f1 + B * f3
        return (u2 * (v3 + gamma * w2 * v) - v2 * (u3 + gamma * w2 * u)).real

    def merge(p_real, p_other, lo, hi):
        """The load between ``p_real`` (two roots of Omega^2 in (lo, hi)) and ``p_other``
        (none) at which they merge."""
        w = np.linspace(lo, hi, 20000)
        v = det(w, p_real)
        i, j = np.nonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0][:2]
        mid, half = 0.5 * (w[i] + w[j]), 2.0 * (w[j] - w[i]) + 20.0
        sign = np.sign(det(mid, p_real))

        def extremum(p):
            return -minimize_scalar(lambda x: -sign * det(x, p), bounds=(mid - half, mid + half),
                                    method="bounded", options={"xatol": 1e-10}).fun

        return brentq(extremum, min(p_real, p_other), max(p_real, p_other), xtol=1e-11)

    flutter = merge(*flutter_near, 1.0, 400.0)  # the lowest pair is real below the flutter load
    top = divergence_near[0]
    divergence = merge(*divergence_near, -top**2 / 4.0 + 1e-6, -1e-6)  # real again, negative
    return flutter, divergence


def test_pflueger_limits_against_the_continuous_column():
    """Pflueger's column at tip mass ratio 0.5: the limits of the chains (Romberg on 4 to 32
    links) against the continuous column's own determinant (:func:`_pflueger_continuum`:
    flutter 16.061562, divergence 89.264695 EI/L^2), each within its estimated error."""
    flutter, divergence = _pflueger_continuum(0.5)
    assert flutter == pytest.approx(16.0616, abs=1e-4) and flutter < 20.05  # below Beck's
    r = rod_critical_loads("pflueger", tip_mass_ratio=0.5)
    assert abs(r.limit_flutter - flutter) <= r.limit_flutter_error
    assert abs(r.limit_divergence - divergence) <= r.limit_divergence_error
    assert abs(r.limit_divergence - divergence) < 2e-3  # 89.2637 against 89.2647


def test_a_divergence_beside_a_flutter_is_the_divergence_load():
    """Pflueger's column at tip mass ratio 0.25, searched to 200 EI/L^2: the chains' real root
    sets in while a mode already flutters (flutter -> flutter-divergence), at 109.6 and
    113.2 EI/L^2 for 16 and 32 links; it is the divergence load (review: reported "none").
    The limit against the continuous column's determinant, 114.47105 EI/L^2 (and the
    flutter load 16.44281), within the estimated errors."""
    flutter, divergence = _pflueger_continuum(0.25, (16.3, 16.6), (115.0, 114.0))
    r = rod_critical_loads("pflueger", tip_mass_ratio=0.25, max_load=200.0)
    assert [row.divergence for row in r.rows[2:]] == pytest.approx([109.625, 113.233],
                                                                  abs=1e-3)
    assert abs(r.limit_divergence - divergence) <= r.limit_divergence_error
    assert abs(r.limit_flutter - flutter) <= r.limit_flutter_error


def test_n_link_simulation_conserves_energy_under_a_dead_load():
    ch = Chain(lengths=[0.1] * 3, densities=[0.3] * 3, stiffnesses=[0.5] * 3,
               joint_masses=[0.0, 0.0, 0.05])
    load = reut.Dead(1.0)
    tr = reut.simulate(ch, load, (0.2, -0.1, 0.3), t_end=2.0, rtol=1e-10, atol=1e-12)
    W = load.P * (tr.head_x - ch.total_length)  # potential of the dead load
    E = tr.energy + W
    assert np.max(np.abs(E - E[0])) <= 1e-7 * max(abs(E[0]), 1e-12)
    assert tr.alpha.shape[1] == 3 and tr.alpha3.shape == tr.t.shape
    assert tr.to_csv().splitlines()[0].startswith("t [s],alpha1 [rad],alpha2 [rad],alpha3 [rad]")


def test_cli_critical_with_a_chain_file(rig_chain_file, capsys):
    assert main(["critical", "--chain", str(rig_chain_file), "--load", "reut", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    Ps = [t["P"] for t in doc["reut"]["transitions"]]
    assert Ps == pytest.approx([5.546913564, 20.44270200], rel=1e-9)
    assert main(["rod", "beck", "--links", "8", "16", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [r["links"] for r in doc["rows"]] == [8, 16] and doc["limit"]["divergence"] is None
    assert doc["extrapolation"] == {"flutter": "richardson", "divergence": None}
    assert doc["error"]["flutter"] == pytest.approx(abs(doc["limit"]["flutter"] - 19.81600),
                                                    abs=1e-5)  # the finest chain's change
    # the table: the limit, how it was obtained, and its estimated error on the line below
    assert main(["rod", "pflueger", "--tip-mass-ratio", "0.5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "(Romberg, fourth order)" in lines[-2] and lines[-1].split()[0] == "+-"
    assert [float(x) for x in lines[-1].split()[1:3]] == pytest.approx([1.6e-4, 1.2e-2],
                                                                       rel=0.1)
    assert main(["rod", "pflueger", "--tip-mass-ratio", "0.5", "2"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split() == ["M/(m", "L)", "flutter", "+-", "divergence", "+-"]
    assert len(lines[2].split()) == 5
    # the vanishing-damping limit computes no divergence: n/a, not "none" (there is one)
    assert main(["rod", "pflueger", "--damping", "kelvin-voigt", "--links", "4", "8"]) == 0
    out = capsys.readouterr().out
    assert "n/a" in out and " none" not in out and "flutter load only" in out


@pytest.mark.parametrize("text, match", [
    ("[chain]\nlengths = [0.1, 0.1]\ndensities = [0.3]\nstiffnesses = [0.5, 0.5]\n",
     "densities has 1 values"),
    ("[chain]\nlengths = [0.1, -0.1]\ndensities = [0.3, 0.3]\nstiffnesses = [0.5, 0.5]\n",
     r"lengths\[1\] \(link 2\) = -0.1"),
    ("[chain]\nlengths = [0.1, 0.1]\ndensities = [0.3, 0.3]\n", "stiffnesses' is missing"),
    ("[chain]\nlengths = [0.1, 'a']\ndensities = [0.3, 0.3]\nstiffnesses = [0.5, 0.5]\n",
     "not a number"),
    ("lengths = [0.1]\n", "no \\[chain\\] table"),
    ("[chain\n", "not valid TOML"),
])
def test_bad_chain_files_are_one_line_and_exit_2(tmp_path, capsys, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["critical", "--chain", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("reut: error:")
    assert re.search(match, err), err
    assert str(path) in err, err  # a bad value too: which file holds it


@pytest.mark.parametrize("n, load", [
    (1, reut.Dead(1.0)), (2, reut.Ziegler(2.0)), (3, reut.Contact(0.5)), (2, reut.Reut(3.0)),
    (3, reut.FrictionReut(R=5.0, v_p=0.02, mu_d=0.7, eps=0.04)),
    (2, reut.FrictionReut(R=5.0, v_p=0.02, mu_s=0.9, mu_d=0.7, eps=0.04, law="stribeck")),
    (2, reut.FrictionReut(R=5.0, v_p=0.02, mu_d=0.7, eps=0.04, law="tanh")),
])
def test_generated_kernels_are_bit_identical_to_the_generic_one(n, load):
    """reut._codegen traces reut._physics: the same operations in the same order."""
    from reut import _codegen
    from reut.integrate import DormandPrince45

    rng = np.random.default_rng(n)
    chain = Chain(lengths=rng.uniform(0.05, 0.2, n), densities=rng.uniform(0.2, 1.0, n),
                  stiffnesses=rng.uniform(0.3, 1.0, n), viscosities=rng.uniform(0, 0.02, n),
                  blade_length=0.25, blade_density=0.4)
    p = pack(chain, load)
    y0 = np.concatenate([rng.uniform(-0.05, 0.05, n), np.zeros(n)])
    t_eval = np.linspace(0.0, 0.5, 11)
    args = (y0, 0.5, p, 1e-8, 1e-10, t_eval, 0.0, np.inf, 10**6, True, np.pi,
            *DormandPrince45.driver_arguments(), np.zeros(1, np.int64))
    special = _codegen.specialised_kernels(p)
    assert special is not None
    a, b = special.integrate(*args), _kernels.integrate(*args)
    assert a[0] == b[0] and a[5] == b[5] and a[7] == b[7]  # status, steps, rhs evaluations
    np.testing.assert_array_equal(a[3], b[3])
    f = np.empty(2 * n)
    special.rhs_special(p, y0 + 0.1, f, np.empty(0))
    np.testing.assert_array_equal(f, _kernels.rhs_array(y0 + 0.1, p))
    # the field and its Jacobian traced on one tape: the numbers of the two traced apart
    f2, jac, jac2 = np.empty(2 * n), np.empty(4 * n * n), np.empty(4 * n * n)
    special.rhs_jacobian_special(p, y0 + 0.1, f2, jac2, np.empty(0))
    special.jacobian_special(p, y0 + 0.1, jac, np.empty(0))
    np.testing.assert_array_equal(f2, f)
    np.testing.assert_array_equal(jac2, jac)
    np.testing.assert_array_equal(jac, _kernels.jacobian_array(y0 + 0.1, p).ravel())
    # the step's end: the contact distance and the sliding speed traced with them (a Rosenbrock
    # step) or alone (an explicit one), the numbers of reut._physics
    y = y0 + 0.1
    c, v = _kernels.contact_and_speed(p, y)  # the generic kernel's
    assert (c, v) == pytest.approx((_physics.contact_distance(p, y),
                                    _physics.sliding_speed(p, y, y, p[6], n)), rel=1e-15)
    f3, jac3 = np.empty(2 * n), np.empty(4 * n * n)
    assert special.rhs_jacobian_contact(p, y, f3, jac3, np.empty(0)) == (c, v)
    np.testing.assert_array_equal(f3, f)
    np.testing.assert_array_equal(jac3, jac)
    assert special.contact_and_speed(p, y) == (c, v)


def test_routh_hurwitz_for_chains(rig):
    """The Hurwitz determinants of N links: D_3 of two links is Eq. (26)'s third quantity, and
    for damped chains 'stable' agrees with the regime away from the boundaries."""
    from reut.linear_chain import chain_routh_hurwitz

    P = np.array([3.0, 5.5, 5.6, 10.0, 25.0])
    a = reut.routh_hurwitz(rig, "reut", P)
    b = chain_routh_hurwitz(rig.to_chain(), "reut", P)
    np.testing.assert_allclose(b.determinants[:, 2], a.h3, rtol=1e-8)
    np.testing.assert_array_equal(b.stable, a.stable)
    ch = Chain(lengths=[0.1] * 4, densities=[0.3] * 4, stiffnesses=[0.5, 0.4, 0.6, 0.5],
               viscosities=[0.01, 0.02, 0.01, 0.01])
    cl = reut.critical_loads(ch, "reut")
    edges = [t.P for t in cl.transitions]
    Ps = np.linspace(0.5, 60.0, 120)
    Ps = Ps[[min(abs(x - e) for e in edges) > 0.05 for x in Ps]]
    rh = reut.routh_hurwitz(ch, "reut", Ps)
    assert np.array_equal(rh.stable, chain_regimes(ch, "reut", Ps) == 0)


def test_hopf_transitions_of_chains_are_exact_and_named(rig_chain_file, tmp_path, capsys):
    """A damped 3-link chain loses stability by a Hopf crossing at the bialternate load: there a
    pair of roots lies on the imaginary axis."""
    ch = Chain(lengths=[0.1] * 3, densities=[0.3] * 3, stiffnesses=[0.5] * 3,
               viscosities=[0.01] * 3, blade_length=0.25, blade_density=0.439)
    first = reut.critical_loads(ch, "reut").transitions[0]
    assert (first.from_, first.to, first.mechanism) == ("stable", "flutter", "hopf")
    s = reut.eig(ch, reut.Reut(first.P)).values
    assert np.min(np.abs(s.real)) <= 1e-10 * np.max(np.abs(s))
    path = tmp_path / "c3.toml"
    path.write_text(CHAIN_TOML.replace("[0.12, 0.12]", "[0.12, 0.12, 0.12]")
                    .replace("[0.322, 0.322]", "[0.322, 0.322, 0.322]")
                    .replace("[0.0, 0.0]", "[0.0, 0.0, 0.0]")
                    .replace("[0.531, 0.531]", "[0.531, 0.531, 0.531]")
                    .replace("[0.012, 0.012]", "[0.012, 0.012, 0.012]"))
    for argv in (["critical", "--chain", str(path), "--preset", "bigoni2020"],
                 ["critical", "--chain", str(path), "--set", "v_p=0.02"],
                 ["simulate", "--chain", str(path), "--load", "reut", "--P0", "1",
                  "--alpha0", "0.1", "0.1", "--t-end", "1"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("reut: error:") and err.count("\n") == 1, (argv, err)


def test_a_chain_without_blade_says_so_for_blade_loads():
    ch = Chain(lengths=[0.1], densities=[0.3], stiffnesses=[0.5])
    with pytest.raises(reut.ParameterError, match="has none"):
        reut.simulate(ch, reut.Reut(1.0), (0.0,), t_end=0.1)
    tr = reut.simulate(ch, reut.Dead(1.0), (0.1,), t_end=0.5)
    assert tr.alpha.shape[1] == 1 and tr.outcome in reut.results.OUTCOMES


def test_bialternate_sum_has_the_pairwise_sums_as_eigenvalues():
    """2 A (.) I of a random matrix: its eigenvalues are s_i + s_j, i < j (Govaerts 2000)."""
    from reut.linear_chain import _bialternate

    rng = np.random.default_rng(3)
    for n in (2, 3, 5, 8):
        A = rng.normal(size=(n, n))
        lam = np.linalg.eigvals(A)
        sums = [lam[i] + lam[j] for i in range(n) for j in range(i)]
        got = np.linalg.eigvals(_bialternate(A))
        assert got.size == len(sums)
        assert max(np.min(np.abs(got - x)) for x in sums) <= 1e-12 * max(1.0, np.abs(lam).max())


def test_plot_loci_of_a_chain(tmp_path, capsys):
    path = tmp_path / "c3.toml"
    path.write_text("[chain]\nlengths = [0.1, 0.1, 0.1]\ndensities = [0.3, 0.3, 0.3]\n"
                    "stiffnesses = [0.5, 0.5, 0.5]\nviscosities = [0.01, 0.01, 0.01]\n")
    from reut import plot

    data = plot.loci_data(Chain.from_toml(path), loads=["reut"], n=41)
    assert data.eigenvalues["reut"].shape == (41, 6)
    out = tmp_path / "loci.png"
    assert main(["plot", "loci", "--chain", str(path), "--load", "reut", "--out", str(out)]) == 0
    assert out.stat().st_size > 1000
    assert main(["plot", "thresholds", "--chain", str(path), "--out", str(out)]) == 2
    assert "--chain is not supported" in capsys.readouterr().err


def test_chart_and_paradox_of_a_chain(tmp_path, capsys):
    """`reut plot chart|paradox --chain`: the chart's regimes are the chain's critical loads
    at each viscosity, and the paradox curve is its first flutter load (c_i = c1 d_i)."""
    path = tmp_path / "c3.toml"
    path.write_text("[chain]\nlengths = [0.1, 0.1, 0.1]\ndensities = [0.3, 0.3, 0.3]\n"
                    "stiffnesses = [0.5, 0.6, 0.7]\nviscosities = [0.01, 0.02, 0.01]\n"
                    "blade_length = 0.25\nblade_density = 0.439\n")
    from reut import plot

    chain = Chain.from_toml(path)
    d = plot.viscosity_pattern(chain)
    np.testing.assert_allclose(d, [1.0, 2.0, 1.0])
    c, P = np.array([0.005, 0.02]), np.linspace(0.0, 30.0, 61)
    data = plot.chart_data(chain, "reut", c=c, P=P)
    for j, cj in enumerate(c):
        cl = reut.critical_loads(chain.replace(viscosities=tuple(cj * d)), "reut", (0.0, 30.0))
        edges = [t.P for t in cl.transitions]
        expect = [cl.regime_at_start] + [t.to for t in cl.transitions]
        for i, Pi in enumerate(P):
            if edges and min(abs(Pi - e) for e in edges) < 1e-6:
                continue
            assert reut.REGIMES[data.regime[i, j]] == expect[np.searchsorted(edges, Pi)]
        curve = plot.paradox_curve(chain, "reut", [cj])
        assert curve.flutter_load[0] == pytest.approx(cl.first("flutter"), rel=1e-9)
    for kind in ("chart", "paradox"):
        out = tmp_path / f"{kind}.png"
        assert main(["plot", kind, "--chain", str(path), "--grid", "21", "11", "--out",
                     str(out)] if kind == "chart" else
                    ["plot", kind, "--chain", str(path), "--out", str(out)]) == 0
        assert out.stat().st_size > 1000
    assert main(["plot", "chart", "--chain", str(path), "--ratio", "2", "--out",
                 str(tmp_path / "x.png")]) == 2
    assert "--ratio 2: with --chain" in capsys.readouterr().err


def test_characteristic_polynomial_of_chains(rig):
    """det(M s^2 + C s + K + P L) for N links: the two-link chain's equals the column's exact
    polynomial, a 3-link chain's roots are its eigenvalues, and Reut's equals Ziegler's for
    any N (L_reut = L_ziegler^T, Eq. (12), with M, C, K symmetric)."""
    from reut.system import as_chain

    exact = reut.characteristic_polynomial(rig, "reut")
    two = reut.characteristic_polynomial(as_chain(rig), "reut")
    for a, b in zip(exact.p, two.p, strict=True):
        np.testing.assert_allclose(b.coef, a.coef, rtol=1e-12)
    ch = Chain(lengths=(0.1, 0.15, 0.12), densities=(0.3, 0.2, 0.4),
               stiffnesses=(0.5, 0.7, 0.6), viscosities=(0.01, 0.02, 0.015),
               blade_length=0.2, blade_density=0.3)
    cp = reut.characteristic_polynomial(ch, "reut")
    assert len(cp.p) == 7 and all(len(p.coef) <= 4 for p in cp.p)
    for P in (-2.0, 3.0, 9.0):
        got = np.sort_complex(cp.roots(P))
        ref = np.sort_complex(reut.eig(ch, reut.Reut(P)).values)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
    for n in (3, 4, 6):
        chn = reut.rod_chain(n, eta_I=1e-2, blade_length=0.1)
        for a, b in zip(reut.characteristic_polynomial(chn, "reut").p,
                        reut.characteristic_polynomial(chn, "ziegler").p, strict=True):
            big = max(np.max(np.abs(a.coef)), 1e-300)
            assert a.coef.size == b.coef.size
            assert np.max(np.abs(a.coef - b.coef)) <= 1e-12 * big


def test_a_rod_too_lightly_damped_says_its_loads_in_ei_over_l2():
    """The rod's loads are in EI/L^2 in its messages too (user audit: they said N)."""
    from reut.errors import LightDampingError

    with pytest.raises(LightDampingError, match=r"too light .* between [\d.]+ EI/L\^2 and") as e:
        rod_critical_loads("beck", links=(4, 8), eta=1e-8)
    assert " N " not in str(e.value) and not str(e.value).endswith(" N")

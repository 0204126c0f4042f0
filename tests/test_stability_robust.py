"""Robust batched stability maps (issue 12, item 1): every regime as exact analysis gives it.

References: :func:`reut.eig` point by point, and where a map and ``eig`` differ, the regime
rule applied to the roots of the exact characteristic polynomial (80 digits, mpmath) -- ``eig``
takes its damped eigenvalues from the state matrix, accurate only to ``eps max|s|``, and is
itself wrong where root magnitudes are far apart. Roots: mpmath's ``polyroots`` at 60 digits.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import reut
import reut.stability as stab
from reut import LOADS, REGIMES, Column, ConvergenceError, ParameterError, eig, stability_map
from reut._quartic import COEF_ROUNDING, TOL_ROOT, certified_roots, coefficients, map_points
from reut._regime import quartic_regime
from reut.chain import hinge_matrix, load_matrix_of, mass_coefficients
from reut.column import MAGNITUDE
from reut.linear import _TOL_IM, _TOL_RE, _TOL_RH, _coefficients_at, _det2_poly
from reut.loads import Reut, Ziegler, load_class
from reut.stability import batch_coefficients
from strategies import columns

TOLS = (_TOL_RE, _TOL_IM, _TOL_RH)


# -- 80-digit references -------------------------------------------------------------------------
def exact_coefficients(col, load, P):
    """p0 .. p4 of the exact polynomial of the column's (double) parameters, 80 digits."""
    with mp.workdps(80):
        f = lambda x: mp.mpf(float(x))  # noqa: E731
        l1, l2 = f(col.l1), f(col.l2)
        m = mass_coefficients((l1, l2), (f(col.rho1), f(col.rho2)), (f(col.m_hinge), f(col.m_tip)),
                              f(col.l3), f(col.rho3))  # fmt: skip
        M = ((m[0][0], m[0][1]), (m[1][0], m[1][1]))
        C = hinge_matrix((f(col.c1), f(col.c2)))
        K = hinge_matrix((f(col.k1), f(col.k2)))
        L = load_matrix_of(load_class(load).code, (l1, l2))
        E = [[K[i][j] + f(P) * L[i][j] for j in range(2)] for i in range(2)]
        return _det2_poly(M, C, E)


def exact_roots(p):
    """The four roots of the exact polynomial p (mpf), as complex numbers."""
    with mp.workdps(80):
        if p[1] == 0 and p[3] == 0:  # undamped: exactly imaginary or real pairs
            x = mp.polyroots([p[0], p[2], p[4]], maxsteps=200, extraprec=200)
            s = [mp.sqrt(mp.mpc(xi)) for xi in x]
            return [complex(z) for r in s for z in (r, -r)]
        return [complex(z) for z in mp.polyroots(p, maxsteps=800, extraprec=800)]


def reference_regime(col, load, P) -> str:
    """The rule of reut.linear.classify on the exact roots (coefficients correctly rounded)."""
    p = exact_coefficients(col, load, P)
    code, _ = quartic_regime(exact_roots(p), *(float(x) for x in p), *TOLS)
    return REGIMES[code]


def check_map_point(col, name, P, got: str) -> None:
    """The map's regime is eig's, or -- where eig is wrong -- the exact one."""
    try:
        want = eig(col, LOADS[name](float(P))).regime
    except Exception:  # noqa: BLE001 - eig has its own issue (item 4); judge by the reference
        want = None
    if got != want:
        assert not load_class(name).conservative, (name, P)  # both use the exact PSD test
        assert got == reference_regime(col, name, P), (col, name, P, got, want)


# -- (a) the issue's examples --------------------------------------------------------------------
@pytest.mark.parametrize(
    "changes",
    [
        {"c1": 100.0, "c2": 100.0},  # the issue's example: divergence reported, stable
        {"c1": 100.0, "c2": 100.0, "k1": 1e-3, "k2": 1e-3},  # large viscosity, small stiffness
        {"c1": 500.0, "c2": 500.0},
        {"c1": 1e6, "c2": 1e-6, "k2": 1e-4},
    ],
)
@pytest.mark.parametrize("name", ["ziegler", "reut"])
def test_large_viscosity_is_stable_as_eig_says(rig, changes, name):
    col = rig.replace(**changes)
    m = stability_map(rig, name, P=[3.0], **{k: [v] for k, v in changes.items()})
    assert REGIMES[m.regime[0]] == eig(col, LOADS[name](3.0)).regime == "stable"
    # every root, the small ones included, to a small relative error
    ref = np.array(exact_roots(exact_coefficients(col, name, 3.0)))
    for z in m.eigenvalues[0]:
        assert np.min(np.abs(z - ref) / np.abs(ref)) <= 1e-10
    assert m.spectral_abscissa[0] == pytest.approx(max(ref.real), rel=1e-10)


def test_the_issue_example_exactly(rig):
    m = stability_map(rig, "ziegler", P=[3.0], c1=[100.0], c2=[100.0])
    assert m.regime_names()[0] == "stable"
    assert eig(rig.replace(c1=100, c2=100), Ziegler(3.0)).regime == "stable"


@pytest.mark.parametrize(
    ("name", "value"),
    [("c1", 1e20), ("c1", 1e-20), ("k1", 1e16), ("k2", 1e-16), ("rho1", 1e300), ("l1", 1e-300),
     ("m_tip", 1e-320), ("P", 2e15), ("P", -1e16), ("c2", np.inf), ("k1", np.nan),
     ("P", -np.inf), ("l3", 0.0), ("c1", -1.0)],
)  # fmt: skip
def test_values_outside_the_magnitude_rule_are_refused(rig, name, value):
    """Before: no magnitude rule, NaN eigenvalues, every point labelled stable."""
    params = {"P": [1.0, 2.0]} if name != "P" else {}
    with pytest.raises(ParameterError, match=rf"parameter {name} has value .*allowed: finite"):
        stability_map(rig, "reut", **params, **{name: [1.0, value]})


def test_the_magnitude_rule_is_columns(rig):
    lo, hi = MAGNITUDE
    with pytest.raises(ParameterError, match=r"c1 has value 1e-16; allowed: finite numbers >= 0, "
                                             r"of magnitude 1e-15 to 1e\+15 or 0 \[N m s/rad\]"):
        stability_map(rig, "reut", P=[1.0], c1=[1e-16])
    with pytest.raises(ParameterError, match=r"P has value 1100000000000000.0; allowed: finite "
                                             r"numbers of magnitude <= 1e\+15 \[N\]"):
        stability_map(rig, "reut", P=[1.1e15])
    m = stability_map(rig, "reut", P=[0.0, -hi, hi], c1=[lo], rho3=[0.0])
    assert m.shape == (3,)  # the bounds themselves are allowed
    # each value within the rule, together too ill-conditioned (k1 / k2 = 2e15): refused
    with pytest.raises(ConvergenceError, match=r"P = 0, c1 = 1e-15, k1 = 1e\+15, rho3 = 0 "
                                               r"cannot be decided: .* \(cond\(K\)"):
        stability_map(rig, "reut", P=[0.0, -hi, hi], c1=[lo], k1=[hi], rho3=[0.0])
    with pytest.raises(ParameterError):
        Column.preset("bigoni2020").replace(c1=1e-16)  # the same rule


# -- (b) the chart up to c = 500 -----------------------------------------------------------------
def test_chart_up_to_c_500_point_by_point(rig):
    """``reut plot chart --c-max 500``: before, 960 of these 2501 points were wrong."""
    P = np.linspace(0.0, 6.0 * rig.k1 / rig.l1, 61)
    c = np.linspace(0.0, 500.0, 41)
    m = stability_map(rig, "reut", P=P[:, None], c1=c[None, :], c2=c[None, :])
    names = m.regime_names()
    for j, cj in enumerate(c):
        col = rig.replace(c1=float(cj), c2=float(cj))
        for i, p in enumerate(P):
            assert names[i, j] == eig(col, Reut(float(p))).regime, (p, cj)


def test_chart_roots_are_accurate_to_the_smallest(rig):
    """A sample of the chart's points: all four roots against 80 digits, relative."""
    P = np.array([0.5, 3.0, 7.0, 12.0, 25.0])
    c = np.array([0.0, 0.01, 1.0, 60.0, 100.0, 500.0, 1e4])
    m = stability_map(rig, "reut", P=P[:, None], c1=c[None, :], c2=c[None, :])
    for i, p in enumerate(P):
        for j, cj in enumerate(c):
            col = rig.replace(c1=float(cj), c2=float(cj))
            ref = np.array(exact_roots(exact_coefficients(col, "reut", p)))
            got = m.eigenvalues[i, j]
            for r in ref:
                assert np.min(np.abs(got - r)) <= 1e-10 * abs(r), (p, cj, got, ref)


# -- (c) random columns over the whole allowed range ---------------------------------------------
def _magnitude(draw, zero=False):
    x = 10.0 ** draw(st.floats(math.log10(MAGNITUDE[0]), math.log10(MAGNITUDE[1])))
    x = min(max(x, MAGNITUDE[0]), MAGNITUDE[1])
    return 0.0 if zero and draw(st.integers(0, 4)) == 0 else x


@st.composite
def wide_columns(draw):
    """Every linear parameter anywhere in the allowed magnitudes (or 0 where allowed)."""
    values = {n: _magnitude(draw, zero=n in ("rho1", "rho2", "rho3", "c1", "c2", "m_hinge",
                                               "m_tip"))  # fmt: skip
              for n in stab.LINEAR_PARAMETERS}
    try:
        return Column(**values)
    except ParameterError:  # a singular mass matrix
        assume(False)


@st.composite
def loads_for(draw, col):
    signs = st.sampled_from((-1.0, 1.0))
    P = [0.0] + [draw(signs) * _magnitude(draw) for _ in range(5)]
    P += [draw(st.floats(-30.0, 30.0)) * col.load_unit for _ in range(4)]
    return np.clip(P, -MAGNITUDE[1], MAGNITUDE[1])


@given(data=st.data())
def test_map_agrees_with_exact_analysis_over_the_allowed_range(data):
    col = data.draw(wide_columns())
    P = data.draw(loads_for(col))
    for name in LOADS:
        try:
            m = stability_map(col, name, P=P)
        except ConvergenceError as exc:  # a refusal must say where and why
            assert "P = " in str(exc) and "cannot be decided" in str(exc)
            continue
        for p, got in zip(P, m.regime_names(), strict=True):
            check_map_point(col, name, p, got)


@given(col=wide_columns(), data=st.data())
def test_map_over_a_grid_of_viscosities(col, data):
    """Broadcast grid (P x c2), c2 spanning the whole range: every point as exact analysis."""
    P = data.draw(loads_for(col))[:5]
    c2 = 10.0 ** np.array([-15.0, -7.0, 0.0, 7.0, 15.0])
    name = data.draw(st.sampled_from(("reut", "ziegler")))
    try:
        m = stability_map(col, name, P=P[:, None], c2=c2[None, :])
    except ConvergenceError as exc:  # M or K too ill-conditioned: refused, as eig refuses
        assert "cannot be decided" in str(exc)
        return
    for i, p in enumerate(P):
        for j, cj in enumerate(c2):
            check_map_point(col.replace(c2=float(cj)), name, p, m.regime_names()[i, j])


@pytest.mark.parametrize(
    ("values", "name", "P"),
    [
        # magnitudes 1e-3 .. 1e3: eig reports divergence (small roots lost), exact: stable
        (dict(l1=215.30875646660536, l2=105.4995377984586, l3=2.2168870452629705, rho1=0.0,
              rho2=0.0, rho3=0.09327877710646759, k1=0.00639484261278376, k2=2.531403132236583,
              c1=17.11323661490835, c2=11.391631641384286, m_hinge=0.0, m_tip=2.97601431752476),
         "ziegler", -777.9420953758179),
        # c1 = 0 with a mode that leaves hinge 2 still: H3 vanishes identically, and the
        # coefficients formed as det(K + P L) at each load lose it
        (dict(l1=5816133972.866016, l2=8.614260366958992e-11, l3=0.00017964283281467439,
              rho1=549681.4211121502, rho2=0.0, rho3=1.4953327779980103e-15,
              k1=7.4962037526672e-08, k2=0.004321797628685781, c1=0.0, c2=0.0002586592992089313,
              m_hinge=41302.8796680169, m_tip=104620109264.55904), "reut", -78316987.95949882),
        # coefficients whose rounding decides the regime: recomputed to 32 digits, then exactly
        (dict(l1=954487461783.4751, l2=5452675096727.42, l3=1.2634669932972057e-08,
              rho1=0.001249821439095268, rho2=38626938243108.72, rho3=307.51255934212315,
              k1=1.3355958328604073e-13, k2=793.4419380965858, c1=0.0004443156112493858,
              c2=158700957849749.6, m_hinge=5609931.369194095, m_tip=0.0), "ziegler", 0.0),
    ],
)  # fmt: skip
def test_hard_points_found_by_the_random_search(values, name, P):
    """Each is decided exactly -- or, where M or K is beyond cond 1e9 (as eig does too),
    refused with the reason."""
    col = Column(**values)
    try:
        m = stability_map(col, name, P=[P])
    except ConvergenceError as exc:
        assert "cannot be decided" in str(exc) and "cond(" in str(exc)
        with pytest.raises(ConvergenceError, match="cond"):
            eig(col, LOADS[name](P))
        return
    assert m.regime_names()[0] == reference_regime(col, name, P)


# -- (d) roots against mpmath --------------------------------------------------------------------
@st.composite
def spread_quartics(draw):
    """Real quartics whose roots (real, or complex pairs) span up to 40 orders of magnitude."""
    roots = []
    while len(roots) < 4:
        mag = 10.0 ** draw(st.floats(-20.0, 20.0))
        if len(roots) <= 2 and draw(st.booleans()):
            ang = draw(st.floats(1e-3, math.pi - 1e-3))
            roots += [mp.mpc(mag * math.cos(ang), mag * math.sin(ang))]
            roots += [mp.conj(roots[-1])]
        else:
            roots.append(mp.mpf(draw(st.sampled_from((-1.0, 1.0))) * mag))
    lead = 10.0 ** draw(st.floats(-30.0, 30.0))
    with mp.workdps(60):
        c = [mp.mpf(lead)]
        for r in roots:  # multiply by (s - r)
            c = [a - r * b for a, b in zip(c + [0], [0] + c, strict=True)]
        return np.array([float(mp.re(x)) for x in c])


def _distinct_match(got, ref):
    """Largest relative distance, matching each reference root to a distinct computed one."""
    left = list(got)
    worst = 0.0
    for r in sorted(ref, key=abs):
        k = int(np.argmin([abs(g - r) for g in left]))
        worst = max(worst, abs(left.pop(k) - r) / abs(r))
    return worst


@given(coef=spread_quartics())
def test_roots_against_mpmath(coef):
    with mp.workdps(60):
        ref = [complex(z) for z in mp.polyroots([mp.mpf(x) for x in coef], maxsteps=800,
                                                extraprec=800)]  # fmt: skip
    got, ok = certified_roots(coef[None, :])
    sep = min(abs(a - b) / max(abs(a), abs(b)) for i, a in enumerate(ref) for b in ref[:i])
    # a cluster of k roots 1e-6 apart is the perturbation of a k-fold root: in double
    # precision no root of it is determined to 1e-10 (for k = 3, to about 1e-6), so only
    # roots further apart must be proven
    if sep > 1e-4:
        assert ok[0], (coef.tolist(), ref)
    if ok[0]:
        assert _distinct_match(got[0], ref) <= TOL_ROOT, (coef.tolist(), got[0], ref)


@pytest.mark.parametrize(
    "roots",
    [
        [-1e-12, -1.0, -1e6, -1e12],
        [-1e-15, 1e-15, -1e15 + 1e14j, -1e15 - 1e14j],
        [0.0, -1e-8, -3.0, -1e9],  # a root at s = 0
        [1e-3 + 1j, 1e-3 - 1j, -1e8, -1e8 * (1 + 1e-9)],  # two roots 1e-9 apart
        [-5.30793850628e-3, -5.31206611904e-3, -9.4994e3, -5.333e5],  # the issue's column
    ],
)
def test_roots_of_spread_quartics(roots):
    coef = np.real(np.poly(roots))
    with mp.workdps(60):
        ref = [complex(z) for z in mp.polyroots([mp.mpf(x) for x in coef], maxsteps=800,
                                                extraprec=800)]  # fmt: skip
    got, ok = certified_roots(coef[None, :])
    assert ok[0]
    for r in ref:
        tol = TOL_ROOT * abs(r) if r != 0 else 0.0
        assert np.min(np.abs(got[0] - r)) <= tol


def test_multiple_roots_are_flagged_not_proven():
    coef = np.real(np.poly([-1.0, -1.0, -2.0, -3.0]))
    got, ok = certified_roots(coef[None, :])
    assert not ok[0]
    assert np.min(np.abs(got[0] + 1.0)) <= 1e-7  # sqrt(eps) accuracy at a double root
    bad, ok = certified_roots(np.array([[1.0, np.nan, 1.0, 1.0, 1.0], [1.0, 1.0, np.inf, 1, 1]]))
    assert not ok.any()


# -- the machinery behind: coefficients, fallbacks, refusals -------------------------------------
@given(col=columns(), name=st.sampled_from(list(LOADS)))
def test_map_coefficients_are_eigs_bit_for_bit(col, name):
    P = np.linspace(-25 * col.load_unit, 25 * col.load_unit, 51)
    coef, _ = batch_coefficients(col, name, P=P)
    assert np.array_equal(coef, _coefficients_at(col, load_class(name), P))


def test_coefficient_rounding_bound_holds(rig):
    rng = np.random.default_rng(3)
    for name in LOADS:
        for _ in range(20):
            c = float(10 ** rng.uniform(-4, 3))
            P = float(rng.uniform(-40, 40))
            grid = stab._assemble(rig, load_class(name), np.array([P]), {"c1": np.array([c])})
            coef, terms = coefficients(*grid.flat(), 1)
            exact = exact_coefficients(rig.replace(c1=c), name, P)
            for j in range(5):
                assert abs(mp.mpf(coef[0, j]) - exact[j]) <= COEF_ROUNDING * terms[0, j]


def _fresh(n):
    return np.zeros((n, 4), complex), np.zeros(n, np.int8), np.zeros(n)


@pytest.mark.parametrize("exact", [False, True])
def test_precise_recomputation_agrees_on_ordinary_points(rig, exact):
    P = np.linspace(-10.0, 30.0, 9)
    c = np.array([0.0, 0.012, 1.0, 100.0])
    grid = stab._assemble(rig, load_class("reut"), P[:, None], {"c1": c[None, :],
                                                                "c2": c[None, :]})  # fmt: skip
    m = stability_map(rig, "reut", P=P[:, None], c1=c[None, :], c2=c[None, :])
    idx = np.arange(grid.size)
    roots, codes, absc = _fresh(grid.size)
    left = stab._precise(grid, idx, roots, codes, absc, exact=exact)
    assert left.size == 0
    assert np.array_equal(codes.reshape(grid.shape), m.regime)
    np.testing.assert_allclose(absc.reshape(grid.shape), m.spectral_abscissa, rtol=1e-9,
                               atol=1e-300)  # fmt: skip


def test_eig_fallback_is_eig(rig):
    """Points with a (near-)multiple root are recomputed by eig's state-matrix method."""
    P = np.array([0.0, 3.0, 8.0, 20.0])
    c = np.array([0.0, 0.01, 100.0])
    grid = stab._assemble(rig, load_class("reut"), P[:, None], {"c1": c[None, :],
                                                                "c2": c[None, :]})  # fmt: skip
    idx = np.arange(grid.size)
    roots, codes, absc = _fresh(grid.size)
    stab._eig_fallback(grid, idx, roots, codes, absc)
    for k in idx:
        i, j = np.unravel_index(k, grid.shape)
        e = eig(rig.replace(c1=float(c[j]), c2=float(c[j])), Reut(float(P[i])))
        assert REGIMES[codes[k]] == e.regime
        np.testing.assert_allclose(np.sort_complex(roots[k]), np.sort_complex(e.values),
                                   rtol=1e-12, atol=1e-12 * np.abs(e.values).max())  # fmt: skip


def test_points_at_the_critical_loads_agree_with_eig(rig):
    """Transition loads: roots crossing the axis or colliding (near-multiple roots)."""
    from reut import critical_loads

    for c in (0.0, 0.005, 0.05, 1.0):
        col = rig.replace(c1=c, c2=c)
        for name in ("reut", "ziegler", "dead"):
            Ps = [t.P * f for t in critical_loads(col, name).transitions
                  for f in (1 - 1e-9, 1.0, 1 + 1e-9)]  # fmt: skip
            m = stability_map(col, name, P=np.array(Ps))
            for p, got in zip(Ps, m.regime_names(), strict=True):
                check_map_point(col, name, p, got)


def test_unprovable_or_non_finite_points_are_never_labelled(rig):
    grid = stab._assemble(rig, load_class("reut"), np.array([1.0, 2.0]), {})
    e, step = grid.flat()
    e = list(e)
    e[5] = np.array([np.nan])  # C12: not a number
    _, codes, _, status = map_points(tuple(e), step, 2, *TOLS)
    assert list(status) == [1, 1] and list(codes) == [-1, -1]
    bad = stab._Grid(grid.cls, grid.arrays, grid.shape, grid.v,
                     tuple(np.array([np.inf]) if k == 1 else x for k, x in enumerate(grid.entries)))
    with pytest.raises(ConvergenceError, match=r"eigenvalues at the point P = 1.0 .*not finite"):
        stab._eig_fallback(bad, np.array([0, 1]), *_fresh(2))


@pytest.mark.parametrize("name", list(LOADS))
def test_recomputed_points_keep_their_regimes(rig, monkeypatch, name):
    """Points flagged as fragile go through the double-double and exact recomputations."""
    from reut import _quartic

    P = np.linspace(-10.0, 30.0, 41)[:, None]
    c = np.array([0.0, 0.012, 3.0, 100.0])[None, :]
    before = stability_map(rig, name, P=P, c1=c, c2=c)
    real = _quartic.map_points

    def flagged(e, step, n, *tols):  # every point fragile
        roots, codes, absc, status = real(e, step, n, *tols)
        return roots, codes, absc, np.full_like(status, 2)

    monkeypatch.setattr(_quartic, "map_points", flagged)
    calls = []
    precise = stab._precise

    def spy(grid, idx, *a, **k):
        calls.append((idx.size, k.get("exact", False)))
        return precise(grid, idx, *a, **k)

    monkeypatch.setattr(stab, "_precise", spy)
    after = stability_map(rig, name, P=P, c1=c, c2=c)
    assert calls[0] == (before.regime.size, False)
    assert np.array_equal(after.regime, before.regime)
    np.testing.assert_allclose(after.spectral_abscissa, before.spectral_abscissa, rtol=1e-9)


def test_eig_agrees_with_the_map_over_the_whole_allowed_range():
    """Random two-link columns with every parameter in 1e-15..1e15 (issue 12, item 1):
    ``eig``'s regime is the map's at every point (points of widely spread roots are classified
    by the certified path in both), and critical loads agree with ``eig`` between their
    transitions."""
    rng = np.random.default_rng(5)
    base = reut.Column.preset("bigoni2020")
    names = ["l1", "l2", "l3", "rho1", "rho2", "rho3", "k1", "k2", "c1", "c2"]
    checked = 0
    for _ in range(400):
        col = base.replace(**{n: float(10 ** rng.uniform(-15, 15)) for n in names})
        P = float(10 ** rng.uniform(-3, 3)) * col.k1 / col.l1
        if abs(P) > 1e15:
            continue
        load = str(rng.choice(["reut", "ziegler"]))
        try:
            e = reut.eig(col, reut.LOADS[load](P)).regime
            m = reut.REGIMES[int(np.asarray(reut.stability_map(col, load, P=[P]).regime)[0])]
        except (reut.ParameterError, reut.ConvergenceError):
            with pytest.raises((reut.ParameterError, reut.ConvergenceError)):  # both refuse
                reut.eig(col, reut.LOADS[load](P))
            with pytest.raises((reut.ParameterError, reut.ConvergenceError)):
                reut.stability_map(col, load, P=[P])
            continue
        checked += 1
        assert e == m, (col, load, P)
    assert checked > 20


def test_a_triple_cluster_neither_raises_nor_passes_silently():
    """Roots 1, 1e-19 (double) and -1e-19 (hypothesis, spread_quartics): the Aberth step's
    denominator vanished, numba's complex division raised inside the parallel loop, the
    exception was lost (the point came back unset, flagged True with wrong roots) and
    resurfaced as a SystemError on the next call. Now the point is flagged, every time."""
    coef = np.array([0.012589254117941675, -0.012589254117941675, 1.2589254117941674e-21,
                     1.2589254117941674e-40, -1.2589254117941673e-59])
    for _ in range(3):
        got, ok = certified_roots(coef[None, :])
        if ok[0]:  # proven roots must be the true ones
            assert _distinct_match(got[0], [1.0, 1e-19, 1e-19, -1e-19]) <= 1e-6
    zero_lead = np.array([[0.0, 1.0, 2.0, 3.0, 4.0]])
    assert not certified_roots(zero_lead)[1][0]


def test_critical_loads_finds_a_collision_its_polynomial_lost():
    """A very heavy second bar (rho2 = 8.4e13 kg/m, red-team column): the discriminant's root
    near 17.2 N was lost to rounding and critical_loads reported one transition, "stable ->
    divergence (hopf)", where eig finds flutter; the check of every interval now locates it.
    Reference: eig at loads on both sides (mpmath agrees: complex pair with Re > 0 at 17.1 N)."""
    from reut import Reut, Ziegler, critical_loads, eig

    col = Column.preset("bigoni2020").replace(m_tip=2.4050501713231656e-14,
                                              rho2=84400797766381.52)
    for load in (Reut, Ziegler):
        cl = critical_loads(col, load.name)
        assert [(t.from_, t.to, t.mechanism) for t in cl.transitions] == [
            ("stable", "flutter", "hopf"), ("flutter", "divergence", "collision")]
        edges = [cl.P_range[0]] + [t.P for t in cl.transitions] + [cl.P_range[1]]
        labels = [cl.regime_at_start] + [t.to for t in cl.transitions]
        for (a, b), label in zip(zip(edges[:-1], edges[1:], strict=True), labels, strict=True):
            for f in (0.05, 0.5, 0.95):
                assert eig(col, load(a + f * (b - a))).regime == label


# -- long and wide: what the chain analysis used to answer wrongly without a word (review) ----
_CH3 = dict(lengths=[0.1] * 3, densities=[0.3] * 3, stiffnesses=[0.5] * 3)


@pytest.mark.parametrize("viscosities", [[0.01] * 3, None])
def test_a_wide_load_range_keeps_the_chains_flutter_window(viscosities):
    # the 3-link chain's flutter window (damped: 4.85 to 98.6 N; undamped: 7.42 to 22.06 N)
    # opened and closed inside one cell of the uniform scan of a range to 1e9 or 1e12 N, and
    # was reported as stable -> divergence at its onset
    ch = reut.Chain(**_CH3, **({"viscosities": viscosities} if viscosities else {}))
    narrow = reut.critical_loads(ch, "reut", (0.0, 100.0)).transitions
    assert [(t.from_, t.to) for t in narrow] == [("stable", "flutter"), ("flutter", "divergence")]
    for hi in (1e9, 1e12, 1e15):
        wide = reut.critical_loads(ch, "reut", (-hi, hi)).transitions
        assert [(t.from_, t.to) for t in wide] == [(t.from_, t.to) for t in narrow]
        for a, b in zip(wide, narrow, strict=True):
            assert a.P == pytest.approx(b.P, rel=1e-9)
    if viscosities:  # and the Hopf point that stands on it
        from reut.cycles import hopf_points

        assert len(hopf_points(ch, "reut", (0.0, 1e12))) == 1


@pytest.mark.parametrize("links", [14, 16, 20])
def test_lost_hurwitz_determinants_are_a_numerical_failure(links):
    # a uniform rod of 16 links is stable at 5 N (half its Ziegler flutter load, ~10.9 N):
    # the Hurwitz determinants of its degree-32 polynomial called it unstable
    ch = reut.rod_chain(links, eta_I=1e-3)
    assert reut.eig(ch, Ziegler(5.0)).regime == "stable"
    with pytest.raises(ConvergenceError, match=f"Hurwitz determinants of this {links}-link "
                                                "chain are lost in double precision: at P = 5 N "
                                                "they call it unstable, its eigenvalues clearly "
                                                "stable"):
        reut.routh_hurwitz(ch, "ziegler", [5.0])
    assert reut.routh_hurwitz(reut.rod_chain(10, eta_I=1e-3), "ziegler", [5.0]).stable[0]


def test_a_lost_characteristic_polynomial_is_a_numerical_failure():
    # 20 links: a root at 5 N with Re s = 5161 1/s (the chain is stable); 50: NaN coefficients
    for links in (12, 20, 50):
        with pytest.raises(ConvergenceError, match=f"characteristic polynomial of this "
                                                    f"{links}-link chain is lost in double "
                                                    "precision"):
            reut.characteristic_polynomial(reut.rod_chain(links, eta_I=1e-3), "ziegler")
    ch = reut.rod_chain(10, eta_I=1e-3)  # still represented: its roots are the eigenvalues
    roots = np.sort_complex(reut.characteristic_polynomial(ch, "ziegler").roots(5.0))
    values = np.sort_complex(eig(ch, Ziegler(5.0)).values)
    assert np.max(np.abs(roots - values) / np.abs(values)) < 1e-6


def test_roots_spread_beyond_double_precision_are_refused():
    # c = 1e9 N m s/rad on unit links: the slow roots -k/c = -1e-9 1/s came back as
    # +1.8e-7 (a growth rate of rounding), though the chain is stable
    for c in (1e5, 1e9):
        ch = reut.Chain(lengths=[1.0] * 3, densities=[1.0] * 3, stiffnesses=[1.0] * 3,
                        viscosities=[c] * 3)
        with pytest.raises(ConvergenceError, match=r"the unloaded chain's roots go from .* "
                                                    r"> 1e\+10, beyond which the small roots' "
                                                    r"growth rates are rounding"):
            eig(ch, Ziegler(50.0))
    ok = reut.Chain(lengths=[1.0] * 3, densities=[1.0] * 3, stiffnesses=[1.0] * 3,
                    viscosities=[1e4] * 3)
    assert np.max(eig(ok, Ziegler(50.0)).growth_rates) < 0


def test_a_map_of_no_point_has_its_dataset_and_summary():
    # its to_xarray and to_dict failed inside numpy (hostile review); an empty map is one
    # of no transitions' loads, as a caller may build it
    col = Column.preset("bigoni2020")
    m = stability_map(col, "reut", P=np.array([]))
    assert m.to_dict()["P_range"] is None and m.to_dict()["counts"]["stable"] == 0
    ds = m.to_xarray()
    assert ds.sizes["P"] == 0 and ds["regime"].shape == (0,)
    m2 = stability_map(col, "reut", P=np.array([1.0, 2.0])[:, None], c1=np.array([])[None, :])
    assert m2.to_xarray()["regime"].shape == (2, 0) and m2.to_dict()["params"]["c1"] is None


def test_a_scan_beyond_its_budget_says_so_instead_of_running_for_hours(monkeypatch):
    # a 512-link chain's scan ran for hours (each spectrum costs like N^3, ~1 s there): the
    # budget of spectra shrinks with N (20 000 up to 74 links) and the scan refuses to start
    # beyond it; a 3-link chain given the budget of a 512-link one shows the refusal
    import reut.linear_chain as lc

    assert lc._max_spectra(74) > 19_000 and lc._max_spectra(512) < lc._SCAN
    monkeypatch.setattr(lc, "_max_spectra", lambda links: 59)
    ch = reut.Chain(**_CH3)
    with pytest.raises(ConvergenceError, match=r"needs \d+ spectra to start, more than the 59"):
        reut.critical_loads(ch, "reut")
    # the spectra in pieces (a signal is handled between them) are those of one batch
    pen = lc._Pencil(reut.rod_chain(64), load_class("reut"))
    P = np.linspace(0.0, 30.0, 200)
    whole = np.linalg.eigvals(pen.G0[None] + P[:, None, None] * pen.G1[None])
    assert np.array_equal(pen.spectra(P), whole)


def test_a_slow_stable_root_near_a_flutter_pair_is_not_counted_unstable():
    """Just above the Hopf load of a heavily damped column (c1 = c2 = 1000 N m s/rad, massless
    blade), the pair 3.0e-4 +- 25.2i 1/s grows and a real root -2.7e-4 1/s decays, beside
    -2.8e7 1/s. No real part passes the tolerance 1e-9 max|s| = 0.028 1/s while Hurwitz is
    clearly negative, and the band a - 0.028 about the rightmost root took the stable real
    root too: "flutter-divergence" (hostile review). Routh's count, two, takes the pair alone:
    flutter, as the roots to 50 digits say."""
    col = Column.preset("bigoni2020").replace(rho3=0.0, c1=1000.0, c2=1000.0)
    P = 17972164736.5
    e = eig(col, Reut(P))
    assert e.regime == "flutter"
    assert stability_map(col, "reut", P=np.array([P])).regime[0] == REGIMES.index("flutter")
    coef = [mp.mpf(float(x)) for x in _coefficients_at(col, Reut, P)]
    with mp.workdps(50):
        roots = mp.polyroots(coef, maxsteps=200, extraprec=200)
        unstable = [z for z in roots if mp.re(z) > 0]
    assert len(unstable) == 2 and all(abs(mp.im(z)) > 1 for z in unstable)


def test_a_flutter_window_narrower_than_the_samples_is_found():
    """A heavily damped column (c1 = c2 = 30 N m s/rad, massless blade) flutters from its Hopf
    load, Eq. (29)'s 16 174 955.5 N, to a collision 0.28 % above it. The collision's root was
    lost to rounding and the check's samples (240 kN apart over (0, 2e7) N) stepped over the
    window: "stable -> divergence (hopf)" at the Hopf load, and flutter_load found none up
    to 1e15 N (hostile review). The changes are now followed through the window, and each
    agrees with the eigenvalues on its two sides."""
    from reut.formulas import damped_flutter_load_massless_blade

    col = Column.preset("bigoni2020").replace(rho3=0.0, c1=30.0, c2=30.0)
    Pc = damped_flutter_load_massless_blade(col.k1, col.l1, 30.0, col.rho1)
    for P_range in ((0.0, 2e7), (0.0, 1e15)):
        tr = reut.critical_loads(col, "reut", P_range).transitions
        assert [(t.from_, t.to, t.mechanism) for t in tr] == [
            ("stable", "flutter", "hopf"), ("flutter", "divergence", "collision")]
        assert tr[0].P == pytest.approx(Pc, rel=1e-12)
        assert 1.002 * Pc < tr[1].P < 1.003 * Pc
        for t in tr:
            assert eig(col, Reut(t.P * (1 - 1e-7))).regime == t.from_
            assert eig(col, Reut(t.P * (1 + 1e-7))).regime == t.to
    assert reut.flutter_load(col, "reut", (0.0, 1e15)) == pytest.approx(Pc, rel=1e-12)

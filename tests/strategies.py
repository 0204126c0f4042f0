"""Hypothesis strategies shared by the tests: random but physical columns."""

from __future__ import annotations

from hypothesis import strategies as st

from reut import Column


def positive(lo: float, hi: float):
    """Floats in [lo, hi]; a zero lower bound means exactly 0 or a value in [1e-6 hi, hi]."""
    if lo == 0.0:
        return st.one_of(st.just(0.0), st.floats(1e-6 * hi, hi))
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def columns(draw, symmetric: bool = False, damped: bool | None = None, point_masses=True):
    """Random but physical columns (lengths 0.05-1 m, densities up to 2 kg/m, ...).

    Damping: none, both hinges, or one hinge only (c1 = 0 < c2 or c2 = 0 < c1); bars may be
    massless when point masses carry the inertia (Ziegler's pendulum).
    """
    l1 = draw(positive(0.05, 1.0))
    l2 = l1 if symmetric else draw(positive(0.05, 1.0))
    k1 = draw(positive(0.1, 10.0))
    k2 = k1 if symmetric else draw(positive(0.1, 10.0))
    if damped is None:
        damped = draw(st.booleans())
    c1 = c2 = 0.0
    if damped:
        which = draw(st.sampled_from(("both", "first", "second")))
        c1 = draw(positive(1e-4, 0.1)) if which != "second" else 0.0
        c2 = draw(positive(1e-4, 0.1)) if which != "first" else 0.0
    m_hinge = draw(positive(0.0, 1.0)) if point_masses else 0.0
    m_tip = draw(positive(0.0, 1.0)) if point_masses else 0.0
    massless = point_masses and draw(st.booleans()) and m_tip > 0.05 and m_hinge > 0.05
    rho1 = 0.0 if massless else draw(positive(0.05, 2.0))
    rho2 = 0.0 if massless else draw(positive(0.05, 2.0))
    return Column(
        l1=l1,
        l2=l2,
        l3=draw(positive(0.05, 1.0)),
        rho1=rho1,
        rho2=rho2,
        rho3=draw(positive(0.0, 2.0)),
        k1=k1,
        k2=k2,
        c1=c1,
        c2=c2,
        m_hinge=m_hinge,
        m_tip=m_tip,
    )

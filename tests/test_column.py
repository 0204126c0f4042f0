"""The column's parameters: validation, presets, overrides, TOML."""

from __future__ import annotations

import math

import pytest

from reut import (
    PARAMETERS,
    Column,
    ParameterError,
    SingularMassError,
    preset_citation,
    preset_names,
)
from reut.system import as_chain

RIG = dict(
    l1=0.120, l2=0.120, l3=0.250, rho1=0.322, rho2=0.322, rho3=0.439,
    k1=0.531, k2=0.531, c1=0.012, c2=0.012, v_p=0.020, mu_s=0.71, mu_d=0.71, eps=0.04,
)  # fmt: skip


def test_bigoni2020_preset_is_appendix_b():
    # Appendix B of Bigoni & Misseroni (2020)
    col = Column.preset("bigoni2020")
    for name, value in RIG.items():
        assert getattr(col, name) == value, name
    assert col.m_hinge == 0 and col.m_tip == 0
    assert "Appendix B" in preset_citation("bigoni2020")


def test_presets_have_citations_and_variants():
    assert set(preset_names()) >= {"bigoni2020", "bigoni2020-massless-blade", "ziegler1952"}
    for name in preset_names():
        assert len(preset_citation(name)) > 20
    mb = Column.preset("bigoni2020-massless-blade")
    assert mb.rho3 == 0 and mb.replace(rho3=0.439) == Column.preset("bigoni2020")
    z = Column.preset("ziegler1952")
    assert (z.rho1, z.rho2, z.rho3) == (0, 0, 0)
    assert z.m_hinge == 2 * z.m_tip and z.l1 == z.l2 and z.k1 == z.k2


def test_unknown_preset():
    with pytest.raises(ParameterError, match="unknown preset 'nope'.*bigoni2020"):
        Column.preset("nope")


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("l1", 0.0, "l1 = 0.0 is out of range; allowed: a finite number > 0, of magnitude"),
        ("l3", -0.1, "l3 = -0.1 is out of range"),
        ("rho1", -1.0, "rho1 = -1.0 is out of range; allowed: a finite number >= 0, of"),
        ("m_tip", -0.5, "m_tip = -0.5 is out of range"),
        ("k1", 0.0, "k1 = 0.0 is out of range; allowed: a finite number > 0"),
        ("k2", -3.0, "k2 = -3.0 is out of range"),
        ("c1", -0.01, "c1 = -0.01 is out of range; allowed: a finite number >= 0"),
        ("l2", math.nan, "l2 = nan is out of range"),
        ("k1", math.inf, "k1 = inf is out of range"),
        ("c2", -math.inf, "c2 = -inf is out of range"),
        ("l1", "0.12", "l1 = '0.12' is not a number"),
        ("k1", True, "k1 = True is not a number"),
        ("eps", 0.0, "eps = 0.0 is out of range; allowed: a finite number in (0, 1]"),
        (
            "k1",
            1e300,
            "k1 = 1e+300 is out of range; allowed: a finite number > 0, of magnitude 1e-15 to",
        ),
        ("c1", 1e-300, "c1 = 1e-300 is out of range"),
        ("l3", 1e-30, "l3 = 1e-30 is out of range"),
        ("v_p", 0.0, "v_p = 0.0 is out of range; allowed: a finite number != 0"),
    ],
)
def test_bad_values_name_parameter_value_and_range(rig, name, value, fragment):
    with pytest.raises(ParameterError) as info:
        rig.replace(**{name: value})
    assert fragment in str(info.value)
    assert str(info.value).endswith(f"[{PARAMETERS[name].unit}]")
    assert isinstance(info.value, ValueError)


def test_no_mass_at_all_is_rejected(rig):
    with pytest.raises(ParameterError, match="no mass"):
        rig.replace(rho1=0.0, rho2=0.0, rho3=0.0)
    with pytest.raises(SingularMassError, match="singular"):
        rig.replace(rho2=0.0, rho3=0.0)  # nothing moves alpha2
    # a column whose 2x2 check passes but whose chain is singular to 1e-12 (the blade 1e15 m
    # long outweighs the bars): told in the column's own parameters, typed the same
    with pytest.raises(SingularMassError, match="the column's masses span"):
        as_chain(rig.replace(l3=1e15))


def test_unknown_name_is_rejected(rig):
    with pytest.raises(ParameterError, match="unknown parameter 'k3'"):
        rig.replace(k3=1.0)
    with pytest.raises(ParameterError, match="unknown parameter 'stiffness'"):
        Column.from_dict({"stiffness": 1.0}, base=rig)


def test_mu_s_below_mu_d(rig):
    with pytest.raises(ParameterError, match="mu_s"):
        rig.replace(mu_s=0.5, mu_d=0.7)


def test_missing_required_parameter():
    with pytest.raises(ParameterError, match="parameter .* is missing"):
        Column.from_dict({"l1": 1.0})


def test_frozen_and_replace(rig):
    with pytest.raises(AttributeError):
        rig.k1 = 1.0  # type: ignore[misc]
    new = rig.replace(k1=0.6)
    assert new.k1 == 0.6 and rig.k1 == 0.531


def test_friction_fields_optional():
    col = Column.preset("ziegler1952")
    assert col.v_p is None and col.mu_d is None
    assert set(col.to_dict()) == set(PARAMETERS)


def test_from_toml_subset_and_preset(tmp_path, rig):
    f = tmp_path / "c.toml"
    f.write_text('preset = "bigoni2020"\nk1 = 0.6\n[parameters]\nc2 = 0.0\n')
    col = Column.from_toml(f)
    assert col.k1 == 0.6 and col.c2 == 0.0 and col.l1 == rig.l1
    g = tmp_path / "d.toml"
    g.write_text("k2 = 0.7\n")
    assert Column.from_toml(g, base=rig).k2 == 0.7


@pytest.mark.parametrize(
    "text, fragment",
    [("k1 = -1\n", "k1 = -1"), ("k1 = \n", "is not valid TOML"), ("kk = 1\n", "unknown parameter")],
)
def test_from_toml_errors(tmp_path, rig, text, fragment):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ParameterError, match=fragment) as info:
        Column.from_toml(f, base=rig)
    assert str(f) in str(info.value)  # a bad value too: which file holds it


def test_from_toml_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        Column.from_toml(tmp_path / "none.toml")


def test_mass_coefficients_against_eq10(rig):
    # Eq. (10): M11 = rho1 l1^3/3 + rho3 l1^2 l3 + rho2 l1^2 l2, ...
    l1, l2, l3, r1, r2, r3 = rig.l1, rig.l2, rig.l3, rig.rho1, rig.rho2, rig.rho3
    m11, m12, m22 = rig.mass_coefficients()
    assert m11 == pytest.approx(r1 * l1**3 / 3 + r3 * l1**2 * l3 + r2 * l1**2 * l2, rel=1e-14)
    assert m12 == pytest.approx(r3 * l1 * l2 * l3 + r2 * l1 * l2**2 / 2, rel=1e-14)
    assert m22 == pytest.approx(r3 * (l2**2 * l3 + l3**3 / 12) + r2 * l2**3 / 3, rel=1e-14)

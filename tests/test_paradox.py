"""The Ziegler paradox: flutter load against viscosity, down to c -> 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reut import (
    Column,
    ConvergenceError,
    ParameterError,
    flutter_load,
    formulas,
    limit_flutter_load,
    ziegler_paradox,
)
from reut import formulas as F  # noqa: E402


def test_paradox_curve_on_the_rig(rig):
    c = np.geomspace(1e-6, 0.05, 25)
    pc = ziegler_paradox(rig, "reut", c=c)
    # Eq. (28): the flutter load grows with c^2 from the c -> 0 limit
    expect = [F.damped_flutter_load_heavy(rig.k1, rig.l1, x, rig.rho1, rig.rho3 / rig.rho1,
                              rig.l3 / rig.l1) for x in c]  # fmt: skip
    np.testing.assert_allclose(pc.flutter_load, expect, rtol=1e-9)
    assert np.all(np.diff(pc.flutter_load) > 0)
    # the jump: the undamped flutter load (8.34 N, Eq. (34)) exceeds the c -> 0 limit
    assert pc.undamped_flutter_load == pytest.approx(8.34, abs=0.005)
    assert pc.limit_flutter_load == pytest.approx(pc.flutter_load[0], rel=1e-6)
    # the jump of Eq. (29)/Eq. (28) at c -> 0 against Eq. (22): 8.34 N - 5.26 N
    rb, lb = rig.rho3 / rig.rho1, rig.l3 / rig.l1
    undamped = F.undamped_flutter_interval_heavy(rb, lb)[0] * rig.load_unit
    limit = F.damped_flutter_load_heavy(rig.k1, rig.l1, 0.0, rig.rho1, rb, lb)
    assert pc.jump == pytest.approx(undamped - limit, rel=1e-9)
    assert pc.limit_flutter_load == pytest.approx(limit, rel=1e-12)
    d = pc.to_dict()
    assert d["jump"] == pc.jump and len(d["c"]) == 25


@pytest.mark.parametrize("ratio", [0.05, 0.3, 1.0, 2.0, 7.0])
def test_limit_matches_small_damping(ratio):
    # the exact c -> 0 limit against the solver at c = 1e-7 (Ziegler pendulum, any c2/c1)
    col = Column.preset("ziegler1952")
    limit = limit_flutter_load(col, "ziegler", ratio)
    small = flutter_load(col.replace(c1=1e-7, c2=ratio * 1e-7), "ziegler")
    assert small == pytest.approx(limit, rel=1e-8)
    assert limit < formulas.ziegler_pendulum()["flutter"]


def test_ziegler1952_limit_41_28():
    # Ziegler (1952): c1 = c2 -> 0 gives 41/28 k/l
    col = Column.preset("ziegler1952")
    pc = ziegler_paradox(col, "ziegler", c=[1e-3, 1e-5])
    assert pc.limit_flutter_load == pytest.approx(41 / 28, rel=1e-12)
    assert pc.undamped_flutter_load == pytest.approx(3.5 - 2**0.5, rel=1e-12)


def test_bad_inputs(rig):
    with pytest.raises(ParameterError, match="required"):
        ziegler_paradox(rig, "reut")
    with pytest.raises(ParameterError, match="c = "):
        ziegler_paradox(rig, "reut", c=[-1.0])
    with pytest.raises(ParameterError, match="ratio"):
        ziegler_paradox(rig, "reut", c=[0.01], ratio=-2)
    for load in ("dead", "contact"):  # conservative: never flutter (user audit: it said
        with pytest.raises(ParameterError, match="is conservative .* never flutters"):  # widen
            flutter_load(rig, load)
        with pytest.raises(ParameterError, match="is conservative"):
            ziegler_paradox(rig, load, c=[0.01])
        with pytest.raises(ParameterError, match="is conservative"):
            limit_flutter_load(rig, load)
    with pytest.raises(ConvergenceError, match="pass a wider P_range"):
        flutter_load(rig, "reut", P_range=(0.0, 3.0))
    # heavy damping pushes the flutter load beyond the searched range: the sweep names the
    # first viscosity without flutter and the last one with it (review: it said only
    # "widen the load range", for viscosities it did not name)
    with pytest.raises(ConvergenceError, match=r"at c1 = 5 N m s/rad: no flutter .*\(up to c1 "
                                               r"= 0\.01 N m s/rad\): sweep smaller ones"):
        ziegler_paradox(rig, "reut", c=[0.01, 5.0])


def test_ratio_defaults_to_the_columns_own():
    # no silent c2/c1 = 1: without `ratio` the family of viscosities is the one through the
    # column given (c2 = (c2/c1) c1), as the commands `reut paradox`/`plot chart` take it
    from reut.plot import chart_data, paradox_curve

    col = Column.preset("ziegler1952").replace(c1=1e-3, c2=3e-3)
    own = limit_flutter_load(col, "ziegler")
    assert own == limit_flutter_load(col, "ziegler", 3.0)
    assert own != pytest.approx(limit_flutter_load(col, "ziegler", 1.0), rel=1e-3)
    pc = ziegler_paradox(col, "ziegler", c=[1e-5])
    assert pc.ratio == 3.0 and pc.limit_flutter_load == own
    assert paradox_curve(col, "ziegler", [1e-5]).ratio == 3.0
    assert chart_data(col, "ziegler", c=[0.0, 1e-3], P=[1.0, 2.0]).ratio == 3.0
    # c1 = c2 = 0: no ratio to take, c2 = c1 (the Ziegler pendulum's 41/28 k/l, Ziegler 1952)
    assert limit_flutter_load(Column.preset("ziegler1952"), "ziegler") == pytest.approx(
        41 / 28, rel=1e-12)
    # c1 = 0 < c2: its own proportions 0 : 1, as `reut critical` takes them (review: the API
    # took c2/c1 = 1, another column, 5.26 N against the command's 2.2165 N)
    rig0 = Column.preset("bigoni2020").replace(c1=0.0)
    own = limit_flutter_load(rig0, "reut")
    assert own == limit_flutter_load(rig0, "reut", damping=(0.0, 1.0))
    assert own == pytest.approx(2.2165, abs=1e-4)
    pc = ziegler_paradox(rig0, "reut", c=[1e-3])
    assert pc.ratio == math.inf and pc.limit_flutter_load == own
    # a damped chain: its own pattern too (hostile review: the chain of that column gave
    # 5.26 N, the stiffnesses' pattern, where `reut critical --chain` gives 2.2165 N)
    chain = rig0.to_chain()
    assert limit_flutter_load(chain, "reut") == pytest.approx(own, rel=1e-9)
    assert ziegler_paradox(chain, "reut", c=[1e-3]).limit_flutter_load == pytest.approx(
        own, rel=1e-9)
    d = np.array(chain.stiffnesses) / chain.stiffnesses[0]  # an undamped chain: the stiffnesses'
    undamped = chain.replace(viscosities=[0.0, 0.0])
    assert limit_flutter_load(undamped, "reut") == limit_flutter_load(chain, "reut", damping=d)


def test_a_chain_that_flutters_beyond_the_default_range_has_its_limit_in_the_range_given():
    """A chain whose undamped flutter load, 66.62 N, lies above the default range (+-8.33 N
    here): the vanishing-damping limit is searched below it in the range the caller gives
    (review: `reut critical --range -1 1000` found the flutter and printed no limit). The
    limit against the flutter load at c = 1e-6 of the same pattern (Eq. (26)'s condition as
    c -> 0), within 1e-4 N."""
    from reut import Chain
    from reut.errors import NoFlutterError

    soft = Chain(lengths=[0.1] * 3, densities=[0.3] * 3, stiffnesses=[50.0, 50.0, 0.05],
                 viscosities=[0.01] * 3, joint_masses=[0.0, 0.0, 0.05], blade_length=0.25,
                 blade_density=0.439)
    with pytest.raises(NoFlutterError):
        limit_flutter_load(soft, "reut", damping=(1.0, 1.0, 1.0))
    limit = limit_flutter_load(soft, "reut", damping=(1.0, 1.0, 1.0), P_range=(-1.0, 1000.0))
    light = flutter_load(soft.replace(viscosities=[1e-6] * 3), "reut", (-1.0, 1000.0))
    assert limit == pytest.approx(light, abs=1e-4) and limit < 66.62

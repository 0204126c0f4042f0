"""Limit cycles as objects (reut.cycles, ``reut cycles``): the Hopf point and its criticality,
periodic orbits and their Floquet multipliers, the continued branch against simulations."""

from __future__ import annotations

import dataclasses
import io
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reut import Column, FrictionReut, Reut, Ziegler, simulate
from reut.cycles import (
    continue_cycles,
    first_lyapunov,
    hopf_points,
    orbit_from_hopf,
    orbit_from_simulation,
    periodic_orbit,
)
from reut.errors import ParameterError

RIG = Column.preset("bigoni2020")
BIN = Path(sys.executable).parent


def _reut(*args):
    return subprocess.run([str(BIN / "reut"), *args], capture_output=True, text=True,
                          timeout=300)


# -- the machinery on a system with a known answer ------------------------------------------------
def _van_der_pol_taylor(mu):
    """x'' - (mu - x^2) x' + x = 0 as (x, y)' = (y, (mu - x^2) y - x), expanded at 0:
    the Taylor coefficients of f(t u), exactly."""

    def taylor(u):
        u1, u2 = u
        return np.array([[0, 0], [u2, -u1 + mu * u2], [0, 0], [0, -u1 * u1 * u2]],
                        dtype=complex)

    return taylor


def test_first_lyapunov_of_van_der_pol():
    # the Hopf point at mu = 0 is supercritical, and the cycle's amplitude is 2 sqrt(mu)
    # for small mu (the classic result: x = 2 sqrt(mu) cos t + O(mu^(3/2)))
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    l1, w, q, p, _ = first_lyapunov(A, _van_der_pol_taylor(0.0))
    assert w == pytest.approx(1.0, rel=1e-14)
    assert l1 < 0
    dmu = 0.5  # d Re(lambda)/d mu: lambda = mu/2 +- i sqrt(1 - mu^2/4)
    for mu in (1e-4, 1e-2):
        predicted = 2 * abs(q[0]) * math.sqrt(dmu * mu / (-w * l1))
        assert predicted == pytest.approx(2 * math.sqrt(mu), rel=1e-12)
    # and the sign flips with the cubic term: x'' - (mu + x^2) x' + x = 0 is subcritical
    def flipped(u):
        out = _van_der_pol_taylor(0.0)(u)
        out[3] *= -1
        return out

    assert first_lyapunov(A, flipped)[0] == pytest.approx(-l1, rel=1e-12)


# -- the rig --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def hopf():
    return hopf_points(RIG, Reut(1.0))[0]


def test_hopf_point_of_the_rig(hopf):
    # Sect. 2.2: flutter of the viscoelastic rig from 5.547 N under the Reut load
    assert hopf.P == pytest.approx(5.547, abs=5e-4)
    assert hopf.criticality == "supercritical" and hopf.first_lyapunov < 0
    assert hopf.dmu_dP > 0
    # the friction load has the same Hopf point and coefficient: flat law outside the band
    fr = hopf_points(RIG, FrictionReut(P0=1.0))[0]
    assert fr.P == hopf.P and fr.first_lyapunov == pytest.approx(hopf.first_lyapunov,
                                                                 rel=1e-9)
    with pytest.raises(ParameterError, match="coulomb"):
        hopf_points(RIG, FrictionReut(P0=1.0, law="coulomb"))


def test_normal_form_agrees_with_the_orbit_near_the_hopf_point(hopf):
    for dP in (0.005, 0.05):
        orbit = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + dP)
        pred = hopf.predicted_amplitudes(hopf.P + dP)
        # the normal form is the leading term: its relative error shrinks with P - P_H
        assert orbit.amplitudes[0] == pytest.approx(pred[0], rel=0.05 * (dP / 0.05) ** 0.5)
        assert orbit.period == pytest.approx(2 * math.pi / hopf.omega, rel=1e-2)
        assert orbit.stable
        # the trivial Floquet multiplier is 1 on a converged orbit
        assert orbit.trivial_error < 1e-8
    assert hopf.predicted_amplitudes(hopf.P - 0.01) is None  # no small cycle below


def test_criticality_agrees_with_simulations(hopf):
    # supercritical: just above the Hopf point a run started off the small cycle settles on
    # it; just below, a run started at the same size decays
    P = hopf.P + 0.2
    orbit = orbit_from_hopf(RIG, Reut(1.0), hopf, P)
    start = 0.8 * np.array(orbit.state[:2])
    above = simulate(RIG, Reut(P), tuple(start), t_end=150.0)
    assert above.outcome == "limit_cycle", above.message
    assert above.amplitude_alpha1 == pytest.approx(orbit.amplitudes[0], rel=1e-3)
    below = simulate(RIG, Reut(hopf.P - 0.2), tuple(start), t_end=150.0)
    assert below.outcome == "decay", below.message


def _fine_amplitude(P, state, periods=4):
    """alpha1's half range over the last periods of a long run, sampled at 20 kHz."""
    t_end = 80.0
    tr = simulate(RIG, Reut(P), tuple(state[:2]), tuple(state[2:]), t_end=t_end,
                  t_eval=np.linspace(t_end - periods, t_end, 80001), rtol=1e-11, atol=1e-13)
    return 0.5 * (tr.alpha[:, 0].max() - tr.alpha[:, 0].min())


def test_branch_agrees_with_long_simulations(hopf):
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + 0.05)
    branch = continue_cycles(RIG, Reut(1.0), start, 7.0, hopf=hopf)
    assert branch.stop_reason.startswith("the target load")
    assert all(o.stable for o in branch.orbits) and not branch.bifurcations
    assert max(o.trivial_error for o in branch.orbits) < 1e-8
    assert branch.orbits[-1].P == 7.0
    for target in (6.0, 7.0):
        near = min(branch.orbits, key=lambda o: abs(o.P - target))
        orbit = periodic_orbit(RIG, Reut(1.0), target, near.state, near.period)
        # a long run from a point 1 % off the orbit comes back onto it (it is stable)
        sim = _fine_amplitude(target, 1.01 * np.array(orbit.state))
        assert sim == pytest.approx(orbit.amplitudes[0], abs=1e-5)
    ds = branch.to_xarray()
    assert ds["amplitude_alpha1"].attrs["units"] == "rad" and ds.sizes["point"] == \
        len(branch.orbits)


def test_the_reut_branch_ends_where_the_contact_reaches_the_blades_end(hopf):
    # the branch used to end at its first orbit past the blade (7.24 N, |c| = 1.02 l3/2,
    # reported as where it left); it now ends on the orbit whose contact just reaches the end
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + 0.05)
    branch = continue_cycles(RIG, Reut(1.0), start, 8.0, hopf=hopf)
    end = branch.orbits[-1]
    assert end.contact_reach == pytest.approx(1.0, abs=1e-6)
    assert branch.orbits[-2].contact_reach < 1.0
    assert branch.stop_reason == (f"the orbit reaches the blade's end (|c| = l3/2) at P = "
                                  f"{end.P:.6g} N: the branch ends there")
    # simulations either side of it (60 s from (0.3, 0.1) rad): on a cycle just below,
    # off the blade just above (the bracket of docs/cycles.md: 7.09 and 7.095 N)
    assert 7.09 < end.P < 7.095
    below = simulate(RIG, Reut(7.09), (0.3, 0.1), t_end=60.0)
    above = simulate(RIG, Reut(7.095), (0.3, 0.1), t_end=60.0)
    assert below.outcome == "limit_cycle" and above.outcome == "off_blade"
    assert below.amplitude_alpha1 == pytest.approx(end.amplitudes[0], abs=2e-3)


def test_friction_cycle_of_the_paper_at_15N():
    # the 15 N cycle of Sect. 3 (eps = 0.04): amplitude of alpha1 0.32967 rad
    orbit = orbit_from_simulation(RIG, FrictionReut(P0=1.0), 15.0, (-0.2, -0.2), t_end=10.0)
    assert orbit.amplitudes[0] == pytest.approx(0.32967, abs=5e-6)
    # the multipliers from the variational equations: the trivial one is 1 to 1e-8 although
    # the friction law has kinks of its second derivative (differences of flows gave 5e-6)
    assert orbit.stable and orbit.trivial_error < 1e-8
    long = simulate(RIG, FrictionReut(P0=15.0), (-0.2, -0.2), t_end=60.0, rtol=1e-10,
                    atol=1e-12)
    assert orbit.period == pytest.approx(long.period, abs=1e-5)
    assert orbit.amplitudes[0] == pytest.approx(long.amplitude_alpha1, abs=1e-5)


# -- the command line -----------------------------------------------------------------------------
def test_cli_json():
    r = _reut("cycles", "--load", "reut", "--from-hopf", "--to", "5.8", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["hopf"]["criticality"] == "supercritical"
    assert doc["hopf"]["P"] == pytest.approx(5.547, abs=5e-4)
    row = doc["branch"][-1]
    assert row["P"] == 5.8 and row["stable"] is True
    assert {"period", "amplitude_alpha1", "amplitude_alpha2", "floquet"} <= set(row)
    assert all(len(z) == 2 for z in row["floquet"])
    assert doc["units"]["P"] == "N"


def test_cli_json_of_a_load_not_through_the_blade(tmp_path):
    # Ziegler's follower (or a chain without a blade) has no contact reach: NaN, which the
    # JSON writer refused ("internal error"); it is null now
    r = _reut("cycles", "--load", "ziegler", "--from-hopf", "--max-points", "3", "--json")
    assert r.returncode == 0, r.stderr
    assert all(row["contact_reach"] is None for row in json.loads(r.stdout)["branch"])
    # the Reut load acts through the blade: on a chain without one it is refused, as
    # reut simulate refuses it (it printed orbits of a contact that is nowhere)
    chain = tmp_path / "noblade.toml"
    chain.write_text("[chain]\nlengths = [0.1, 0.1, 0.1]\ndensities = [0.3, 0.3, 0.3]\n"
                     "stiffnesses = [0.5, 0.5, 0.5]\nviscosities = [0.01, 0.01, 0.01]\n")
    r = _reut("cycles", "--chain", str(chain), "--load", "reut", "--from-hopf",
              "--max-points", "3")
    assert r.returncode == 2 and "acts through the blade, and this chain has none" in r.stderr


def test_cli_data_never_replaces_the_sweep_it_draws(tmp_path):
    # --data s.nc --sweep s.nc wrote the branch over the user's sweep (hostile review)
    sweep = tmp_path / "s.nc"
    sweep.write_bytes(b"the user's sweep")
    r = _reut("cycles", "--load", "reut", "--from-hopf", "--max-points", "3", "--out",
              str(tmp_path / "c.png"), "--sweep", str(sweep), "--data", str(sweep))
    assert r.returncode == 2 and "is the --sweep input itself" in r.stderr, r.stderr
    assert sweep.read_bytes() == b"the user's sweep"


@pytest.mark.parametrize("args,match", [
    (["--load", "reut", "--from-hopf", "--P0", "6"], "--from-simulation"),
    (["--load", "reut", "--from-hopf", "--t-end", "5"], "--from-simulation only"),
    (["--load", "reut", "--from-hopf", "--to", "5"], "other side"),
    (["--load", "dead", "--from-hopf"], "no stable -> flutter"),
    (["--load", "reut", "--from-simulation"], "--P0"),
    (["--load", "reut", "--from-hopf", "--hopf", "3"], "--hopf"),
    (["--load", "friction", "--law", "coulomb", "--from-hopf"], "invalid choice"),
    (["--load", "reut", "--from-hopf", "--out", "x.txt"], "suffix"),
    # undamped: the transition is a collision of imaginary roots, not a Hopf point
    (["--load", "reut", "--from-hopf", "--set", "c1=0", "--set", "c2=0"],
     "collision of imaginary roots"),
    (["--load", "reut", "--from-hopf", "--sweep", "missing.nc", "--out", "x.png"],
     "--sweep 'missing.nc'"),
    # options that the run would have ignored (a review's finds)
    (["--load", "reut", "--from-hopf", "--sweep", "missing.nc"],
     "--sweep 'missing.nc' is drawn over the branch's figure; allowed: with --out FIGURE"),
    (["--load", "reut", "--from-simulation", "--P0", "6", "--alpha0", "0.1", "0.1", "--hopf",
      "2"], "--hopf 2 picks the Hopf point to start from; allowed: with --from-hopf only"),
    # named as the user gave it, with the true reason (review of the continuation)
    (["--load", "reut", "--from-hopf", "--set", "c2=0"],
     "the default --to (twice the Hopf load, 15.8869 N): the subcritical Hopf point at "
     "7.94345 N has no small cycle on that side (above it)"),
    (["--load", "friction", "--from-hopf", "--set", "v_p=-0.02"],
     "v_p = -0.02 m/s < 0 the load has the sign of v_p (P0 < 0: tension)"),
    (["--load", "reut", "--from-hopf", "--set", "c1=5", "--set", "c2=5"],
     "between -110.625 and 110.625 N (the range reut critical searches); allowed: a structure "
     "that flutters under it within that range (heavy hinge damping"),
    (["--load", "reut", "--from-hopf", "--to", "1e300"], "--to = 1e+300 is out of range"),
    (["--load", "reut", "--from-simulation", "--P0", "6", "--alpha0", "0.1", "0.1", "--t-end",
      "1e12"], "allowed: --t-end <= 1.25e+07 s, or an implicit method (reut simulate "
               "--method rodas5p"),
])
def test_cli_bad_input(args, match):
    r = _reut("cycles", *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert match in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_an_undamped_collision_is_no_hopf_point():
    """Undamped, the stable -> flutter transition of the Reut column is a collision of two
    imaginary pairs (Sect. 2): no Hopf point, so no small cycles from the normal form."""
    from reut import critical_loads

    undamped = RIG.replace(c1=0.0, c2=0.0)
    first = critical_loads(undamped, "reut").transitions[0]
    assert (first.to, first.mechanism) == ("flutter", "collision")
    assert hopf_points(undamped, Reut(1.0)) == ()
    assert hopf_points(RIG.replace(c1=1e-6, c2=1e-6), Reut(1.0))[0].criticality in (
        "supercritical", "subcritical")


def test_a_three_link_chain():
    from reut import Chain, Ziegler

    chain = Chain(lengths=(0.1,) * 3, densities=(0.3,) * 3, stiffnesses=(0.5,) * 3,
                  viscosities=(0.01,) * 3, blade_length=0.25, blade_density=0.439)
    for load in (Reut(1.0), Ziegler(1.0)):
        h = hopf_points(chain, load)[0]
        # the chain's flutter load under the Reut load (README, docs/chains.md): 3.04 N
        assert h.P == pytest.approx(3.0387, abs=1e-3)
        start = orbit_from_hopf(chain, load, h, h.P * 1.01)
        pred = h.predicted_amplitudes(h.P * 1.01)
        assert np.allclose(start.amplitudes, pred, rtol=0.03)
        branch = continue_cycles(chain, load, start, h.P * 1.3, hopf=h)
        assert len(branch.orbits) > 5 and max(o.trivial_error for o in branch.orbits) < 1e-8
        # Ziegler's follower does not act through the blade: its branch never leaves it
        if load.name == "ziegler":
            assert branch.stop_reason.startswith("the target load")


def test_variational_monodromy_against_differences_and_the_specialised_kernel():
    from reut import _codegen, _kernels
    from reut.cycles import _Flows, _monodromy, _params

    # an orbit of the ideal Reut load (a smooth field): the variational equations and the
    # central differences of flows give the same monodromy matrix
    h = hopf_points(RIG, Reut(1.0))[0]
    orbit = orbit_from_hopf(RIG, Reut(1.0), h, h.P + 0.2)
    x0 = np.array(orbit.state)
    flows = _Flows(RIG, Reut(1.0), None, 1e-11)
    _, M_fd, _ = _monodromy(flows, x0, orbit.period, orbit.P, with_P=False)
    p = _params(RIG, Reut(1.0), orbit.P)
    y, M, status, steps = _kernels.variational_flow(x0, orbit.period, p, 1e-11, 1e-13,
                                                    10_000_000)
    assert status == _kernels.COMPLETED and steps > 10
    np.testing.assert_allclose(y, x0, atol=1e-9)  # the orbit closes
    np.testing.assert_allclose(M, M_fd, atol=1e-6 * np.abs(M_fd).max())
    # the specialised kernel (traced from the same physics) gives the same numbers, bit for bit
    mod = _codegen.specialised_kernels(p)
    if mod is not None:
        y2, M2, _, _ = mod.variational_flow(x0, orbit.period, p, 1e-11, 1e-13, 10_000_000)
        assert np.array_equal(M2, M) and np.array_equal(y2, y)
    # d phi / d x0 maps the flow's direction at x0 onto itself over a period: M f = f
    from reut.cycles import _field

    f = _field(p, x0)
    np.testing.assert_allclose(M @ f, f, rtol=1e-8, atol=1e-10 * np.abs(f).max())


def test_friction_branch_through_its_folds_has_accurate_multipliers():
    # the regularised friction load (eps = 0.04) from its Hopf point through the two folds of
    # cycles near 5.527 and 5.592 N (docs/cycles.md): the trivial multiplier within 1e-8 of 1 on
    # every orbit (the accuracy), although the friction law has kinks
    load = FrictionReut(P0=1.0)
    h = hopf_points(RIG, load)[0]
    start = orbit_from_hopf(RIG, load, h, h.P + 0.02)
    branch = continue_cycles(RIG, load, start, 6.0, hopf=h)
    assert branch.stop_reason.startswith("the target load")
    assert max(o.trivial_error for o in branch.orbits) < 1e-8
    assert [b["type"] for b in branch.bifurcations].count("fold") == 2
    # each fold at its turning load: beyond every orbit computed beside it (not a midpoint),
    # and no "branch point" beside it (its multiplier through +1 is the fold's own)
    for b in branch.bifurcations:
        assert b["type"] != "branch_point"
        i, j = b["between"]
        near = [o.P for o in branch.orbits[max(i - 2, 0):j + 3]]
        assert b["P"] >= max(near) or b["P"] <= min(near), (b, near)
    # the NetCDF of `reut cycles --data` holds what the JSON does: the folds, the residuals,
    # the reach of the contact and a point of each orbit (a user found them missing)
    import xarray as xr

    ds = xr.open_dataset(io.BytesIO(branch.to_xarray().to_netcdf(engine="scipy")),
                         engine="scipy")
    assert list(ds["bifurcation_type"].values) == [b["type"] for b in branch.bifurcations]
    assert list(ds["bifurcation_P"].values) == [b["P"] for b in branch.bifurcations]
    assert ds["bifurcation_between"].values.tolist() == [list(b["between"])
                                                          for b in branch.bifurcations]
    assert list(ds["residual"].values) == [o.residual for o in branch.orbits]
    assert list(ds["contact_reach"].values) == [o.contact_reach for o in branch.orbits]
    assert ds["state"].sel(component="omega2").values.tolist() == [o.state[3]
                                                                   for o in branch.orbits]
    assert list(ds["stable"].values) == [o.stable for o in branch.orbits]
    assert ds.attrs["hopf_omega"] == h.omega and ds["bifurcation_P"].attrs["units"] == "N"


def test_a_branch_followed_towards_its_hopf_point_ends_there_without_a_fold(hopf):
    """Continued from a large cycle down past the Hopf point (the target below it), the branch
    shrinks onto the equilibrium: it ends there, not through it onto its mirror image with a
    false fold (user audit: it went on to 7.1 N, reporting a fold at the Hopf point)."""
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, 5.8)
    branch = continue_cycles(RIG, Reut(1.0), start, 5.5, hopf=hopf)
    assert "shrank onto the equilibrium" in branch.stop_reason, branch.stop_reason
    assert not branch.bifurcations
    assert branch.orbits[-1].P == pytest.approx(hopf.P, abs=1e-3)
    assert all(o.P >= hopf.P - 1e-6 for o in branch.orbits)


def test_multipliers_fall_back_to_differences_where_the_variational_run_cannot_serve(
        monkeypatch):
    from reut import _kernels
    from reut.cycles import _Flows, _monodromy, _monodromy_exact, _params

    h = hopf_points(RIG, Reut(1.0))[0]
    orbit = orbit_from_hopf(RIG, Reut(1.0), h, h.P + 0.2)
    x0 = np.array(orbit.state)
    flows = _Flows(RIG, Reut(1.0), None, 1e-11)
    _, M_fd, _ = _monodromy(flows, x0, orbit.period, orbit.P, with_P=False)
    # a variational run that gives up (here: at once, by max_steps) leaves the differences' M
    monkeypatch.setattr("reut._codegen.specialised_kernels", lambda p: None)
    real = _kernels.variational_flow

    def failing(y0, t_end, p, rtol, atol, max_steps):
        return real(y0, t_end, p, rtol, atol, 1)

    monkeypatch.setattr(_kernels, "variational_flow", failing)
    assert np.array_equal(_monodromy_exact(flows, x0, orbit.period, orbit.P), M_fd)
    status = failing(x0, orbit.period, _params(RIG, Reut(1.0), orbit.P), 1e-10, 1e-12, 1)[2]
    assert status == _kernels.MAX_STEPS


def test_a_fold_is_reported_at_its_turning_load():
    """reut.cycles._turning_load: the vertex of the parabola through three orbits around a
    fold, in the arclength; the middle orbit's load where the parabola turns the other way,
    or its vertex lies more than a step from it (review)."""
    from reut.cycles import PeriodicOrbit, _turning_load

    def orbit(P, a):
        return PeriodicOrbit(P=P, period=0.6, state=(a, 0.0, 0.0, 0.0), amplitudes=(a, a),
                             floquet=(1.0 + 0j,), stable=True, trivial_error=0.0,
                             residual=0.0, contact_reach=0.1)

    # P = 5 - (a - 0.2)^2 sampled at a = 0.1, 0.2, 0.35: a maximum 5 at a = 0.2
    ring = [orbit(5 - (a - 0.2) ** 2, a) for a in (0.1, 0.2, 0.35)]
    top = _turning_load(*ring)
    assert ring[1].P <= top <= ring[1].P + 0.02
    # a minimum, mirrored
    low = _turning_load(*[orbit(10 - o.P, o.amplitudes[0]) for o in ring])
    assert 10 - ring[1].P - 0.02 <= low <= 10 - ring[1].P
    # three orbits that do not turn as a parabola can: the middle one's load
    assert _turning_load(orbit(5.0, 0.1), orbit(5.1, 0.3), orbit(4.9, 0.2)) >= 5.1 - 1e-12
    assert _turning_load(orbit(5.0, 0.2), orbit(5.1, 0.2), orbit(5.0, 0.2)) == 5.1


def test_cli_sweep_of_another_problem_is_refused(tmp_path):
    """``--sweep`` draws a sweep's amplitudes over the branch: one of another load or structure,
    or with axes besides P0, is refused (exit 2), not drawn as if it were of this branch (a user
    drew an ideal-load sweep over a friction branch)."""
    from reut import sweep

    kw = dict(t_end=0.5, workers=1, progress=False)
    sweep(RIG, Reut(1.0), (0.01, 0.0), grid={"P0": [5.6, 5.8]}, store=tmp_path / "r.nc", **kw)
    sweep(RIG, Reut(1.0), (0.01, 0.0), grid={"P0": [5.6, 5.8], "c": [0.01, 0.012]},
          store=tmp_path / "rc.nc", **kw)
    for extra, match in (
        (["--load", "friction"], 'load.type: "Reut" in the sweep, "FrictionReut" here'),
        (["--load", "reut", "--set", "c1=0.02"], "structure.c1: 0.012 in the sweep, 0.02 here"),
        (["--load", "reut", "--sweep", str(tmp_path / "rc.nc")], "axes besides P0 (c)"),
    ):
        args = ["--sweep", str(tmp_path / "r.nc"), *extra] if "--sweep" not in extra else extra
        r = _reut("cycles", *args, "--from-hopf", "--to", "5.7", "--out",
                  str(tmp_path / "b.png"))
        assert r.returncode == 2 and match in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "b.png").exists()
    # the same problem is drawn (a rig --set under the ideal load is only a note)
    r = _reut("cycles", "--load", "reut", "--sweep", str(tmp_path / "r.nc"), "--set",
              "v_p=0.03", "--from-hopf", "--to", "5.7", "--out", str(tmp_path / "b.png"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "b.png").stat().st_size > 0


def test_plot_cycles_refuses_a_sweep_of_another_problem(tmp_path, hopf):
    """The Python API as the command line: plot_cycles drew an ideal-load sweep over a
    branch of another structure without a word (a CycleBranch named no problem); it now
    keeps its structure and load, and check_sweep refuses what does not match."""
    from reut import sweep
    from reut.cycles import CycleBranch, check_sweep
    from reut.plot import plot_cycles

    kw = dict(t_end=0.5, workers=1, progress=False)
    ds = sweep(RIG, Reut(1.0), (0.01, 0.0), grid={"P0": [5.6, 5.8]}, **kw)
    ds_c = sweep(RIG, Reut(5.7), (0.01, 0.0), grid={"c": [0.01, 0.012]}, **kw)
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + 0.05)
    branch = continue_cycles(RIG, "reut", start, hopf.P + 0.15, hopf=hopf, max_points=3)
    assert branch.structure is RIG and branch.load == Reut(1.0)
    plot_cycles(branch, sweep=ds)  # the same problem is drawn
    other = dataclasses.replace(branch, structure=RIG.replace(c1=0.02))
    with pytest.raises(ParameterError, match="sweep is of another problem than this branch "
                                             r"\(structure.c1: 0.012 in the sweep, 0.02 here"):
        plot_cycles(other, sweep=ds)
    with pytest.raises(ParameterError, match=r"sweep has no P0 axis \(its axes: c\)"):
        plot_cycles(branch, sweep=ds_c)
    with pytest.raises(ParameterError, match="names no structure and load"):
        plot_cycles(CycleBranch(branch.orbits, hopf, (), "built by hand"), sweep=ds)
    with pytest.raises(ParameterError, match='load.type: "Reut" in the sweep, "Ziegler"'):
        check_sweep(ds, RIG, Ziegler(1.0))


def test_a_guess_or_a_start_no_cycle_of_this_problem_passes_through_is_refused(hopf):
    """A review's finds: a start state of 1e6 rad (or 1e8 rad/s) made the shooting's flows
    crawl for minutes; an orbit of the Reut load was continued under Ziegler's load (its first
    "orbit" not one of that load), and one of another structure gave a branch that "cannot
    start"; a target load of 1e300 N was accepted."""
    for state, match in (([1e6, 0, 0, 0], r"alpha_1 = 1e\+06 rad is out of range; allowed: "
                                          r"\|alpha_i\| < pi rad"),
                         ([0.1, -3.2, 0, 0], "alpha_2 = -3.2 rad"),
                         ([0.1, 0, 0, 1e8], r"omega_2 = 1e\+08 rad/s is out of range; allowed: "
                                            r"\|omega_i\| <= ")):
        with pytest.raises(ParameterError, match=match):
            periodic_orbit(RIG, Reut(1.0), 6.0, state, 0.63)
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + 0.05)
    for structure, load in ((RIG, "ziegler"), (RIG, "dead"), (RIG.replace(l1=0.5), "reut")):
        with pytest.raises(ParameterError, match="start is not an orbit of this structure and "
                                                 "load: its flow over its period"):
            continue_cycles(structure, load, start=start, to=12.0, max_points=3)
    with pytest.raises(ParameterError, match=r"to = 1e\+300 is out of range"):
        continue_cycles(RIG, "reut", start=start, to=1e300, max_points=3)
    with pytest.raises(ParameterError, match=r"step = 1e\+300 is out of range"):
        continue_cycles(RIG, "reut", start=start, to=6.0, step=1e300, max_points=3)
    # the start's own problem passes the check
    branch = continue_cycles(RIG, Reut(1.0), start=start, to=6.0, max_points=3)
    assert len(branch.orbits) == 3


# -- a review of the continuation (hostile user) ---------------------------------------------------
def test_the_fixed_load_steps_are_checked_against_the_blade(hopf):
    """The first and last steps, at fixed loads, are checked against the blade's end as every
    other step (review: the branch was said to reach its target 7.1 N with its last orbit at
    |c| = 1.0015 l3/2, and a first step from 7.08 N landed off the blade at 7.126 N and made a
    false fold): both end on the orbit at the blade's end, 7.0912 N (docs/cycles.md)."""
    start = orbit_from_hopf(RIG, Reut(1.0), hopf, hopf.P + 0.05)
    last = continue_cycles(RIG, Reut(1.0), start, 7.1, hopf=hopf)  # the target past the end
    near = orbit_from_hopf(RIG, Reut(1.0), hopf, 7.0)
    first = continue_cycles(RIG, Reut(1.0), near, 8.0, hopf=hopf, step=0.12)  # one step past
    for branch in (last, first):
        assert branch.stop_reason.startswith("the orbit reaches the blade's end"), \
            branch.stop_reason
        assert max(o.contact_reach for o in branch.orbits) == pytest.approx(1.0, abs=1e-6)
        assert branch.orbits[-1].P == pytest.approx(7.0912, abs=1e-4)
        assert not branch.bifurcations
    assert len(first.orbits) == 2


def test_the_friction_branch_followed_down_keeps_its_folds(hopf):
    """From the paper's 15 N cycle down to 5 N: the steps turn with the branch (at most
    TURN_ANGLE a step), so that they follow its two folds instead of jumping across them
    (review: 1-N steps put the folds at 5.493 and 5.586 N, then collapsed), and the branch
    ends where it shrinks onto the equilibrium at the Hopf point (5.547 N), without hopf=
    (the orbit's phase jumped there: no mirror image to see). The folds agree with the
    branch followed up (test_friction_branch_through_its_folds_has_accurate_multipliers:
    5.5271, 5.5922 N) within 1e-3 N."""
    load = FrictionReut(P0=15.0)
    start = orbit_from_simulation(RIG, load, 15.0, (-0.2, -0.2), t_end=60.0)
    branch = continue_cycles(RIG, load, start, 5.0)
    assert "shrank onto the equilibrium" in branch.stop_reason, branch.stop_reason
    assert branch.orbits[-1].P == pytest.approx(hopf.P, abs=2e-3)
    folds = sorted(b["P"] for b in branch.bifurcations if b["type"] == "fold")
    assert folds == pytest.approx([5.5271, 5.5922], abs=1e-3)


def test_a_target_just_past_the_hopf_point_is_reached(tmp_path):
    """--to within the start's usual distance (1e-3 P_H) of the Hopf point: the start is the
    target's orbit itself (review: it started beyond the target and crept back by 1e-5 N an
    orbit until max_points)."""
    r = _reut("cycles", "--load", "reut", "--from-hopf", "--to", "5.55", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["stop_reason"] == "the target load is the start's"
    assert [o["P"] for o in doc["branch"]] == [5.55]
    assert _reut("cycles", "--load", "reut", "--from-hopf", "--to",
                 f"{doc['hopf']['P']!r}").returncode == 2


@pytest.mark.parametrize("args, match", [
    (("x", None), "A = 'x' is not a matrix of numbers"),
    (([[0.0, 1.0], [-1.0]], None), "is not a matrix of numbers"),
    (([[0.0, 1.0, 2.0]], None), "A of shape (1, 3) is not a square matrix"),
    (([[0.0, math.nan], [-1.0, 0.0]], None), "A holds a value that is not finite"),
    (([[0.0, 1.0], [-1.0, 0.0]], 5), "taylor = 5 is not callable"),
])
def test_first_lyapunov_refuses_what_is_no_jacobian(args, match):
    with pytest.raises(ParameterError, match=re.escape(match)):
        first_lyapunov(*args)

"""Fuzz test of the public API (issue 12, class 7): every public function, each argument in
turn replaced by a wrong type or an extreme value, must give a result or one of reut's
errors (``ParameterError``, ``IntegrationError``, ``ConvergenceError``), never a raw
exception, and never hang (each call has a time limit)."""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest

import reut
from reut import formulas

HOSTILE = (None, "x", "1.0", True, 1 + 2j, 10**400, math.nan, math.inf, -math.inf, -1.0, 0.0,
           1e300, -1e300, 1e-300, [], [1.0], {1.0, 2.0}, {"a": 1}, object(),
           np.array([[1.0]]), np.float64("nan"), b"1", -(10**30))
ALLOWED = (reut.ParameterError, reut.IntegrationError, reut.ConvergenceError)

RIG = reut.Column.preset("bigoni2020")
CHAIN = reut.Chain(lengths=(0.1, 0.1, 0.1), densities=(0.3, 0.3, 0.3),
                   stiffnesses=(0.5, 0.5, 0.5), viscosities=(0.01, 0.01, 0.01),
                   joint_masses=(0.0, 0.0, 0.05), blade_length=0.25, blade_density=0.439)
TRAJ = reut.simulate(RIG, reut.Reut(1.0), (0.01, 0.0), t_end=0.05)
T = np.linspace(0.0, 1.0, 101)

#: name: (function, positional arguments, keyword arguments) of a valid, fast call.
CALLS = {
    "Column": (reut.Column, (), RIG.parameters() if hasattr(RIG, "parameters") else {}),
    "Column.preset": (reut.Column.preset, ("bigoni2020",), {}),
    "Column.from_toml": (reut.Column.from_toml, ("/nonexistent.toml",), {}),
    "Column.replace": (RIG.replace, (), {"k1": 0.5}),
    "Chain": (reut.Chain, (), {"lengths": (0.1, 0.1), "densities": (0.3, 0.3),
                               "stiffnesses": (0.5, 0.5), "viscosities": (0.0, 0.0),
                               "joint_masses": (0.0, 0.0), "blade_length": 0.2,
                               "blade_density": 0.4}),
    "Chain.from_toml": (reut.Chain.from_toml, ("/nonexistent.toml",), {}),
    "rod_chain": (reut.rod_chain, (4,), {"EI": 1.0, "mass_per_length": 1.0, "length": 1.0,
                                         "tip_mass": 0.0, "eta_I": 0.0, "blade_length": 0.0}),
    "rod_critical_loads": (reut.rod_critical_loads, ("beck",),
                           {"tip_mass_ratio": 0.0, "eta": 0.0, "links": (4, 8),
                            "max_load": 50.0}),
    "geometry": (reut.geometry, (RIG, 0.1, 0.0), {}),
    "check_measurements": (reut.check_measurements, (RIG,), {"measurements": reut.MEASUREMENTS}),
    "FrictionReut": (reut.FrictionReut, (), {"P0": 10.0, "law": "martins", "v_p": 0.02,
                                            "mu_s": 0.71, "mu_d": 0.71, "eps": 0.04}),
    "FrictionReut.normal_force": (reut.FrictionReut(P0=10.0).normal_force, (RIG,), {}),
    "critical_loads": (reut.critical_loads, (RIG, "reut", (0.0, 30.0)), {}),
    "critical_loads chain": (reut.critical_loads, (CHAIN, "reut", (0.0, 30.0)), {}),
    "eig": (reut.eig, (RIG, reut.Reut(3.0)), {}),
    "eig chain": (reut.eig, (CHAIN, reut.Reut(3.0)), {}),
    "characteristic_polynomial": (reut.characteristic_polynomial, (RIG, "reut"), {}),
    "mass_matrix": (reut.mass_matrix, (RIG,), {}),
    "stiffness_matrix": (reut.stiffness_matrix, (RIG,), {}),
    "damping_matrix": (reut.damping_matrix, (RIG,), {}),
    "load_matrix": (reut.load_matrix, (RIG, "reut"), {}),
    "state_matrix": (reut.state_matrix, (RIG, "reut", 3.0), {}),
    "quasistatic_loads": (reut.quasistatic_loads, (RIG, "dead", (0.0, 30.0)), {}),
    "routh_hurwitz": (reut.routh_hurwitz, (RIG, "reut", 3.0), {}),
    "Dead": (reut.Dead, (1.0,), {}),
    "Ziegler": (reut.Ziegler, (1.0,), {}),
    "Contact": (reut.Contact, (1.0,), {}),
    "Reut": (reut.Reut, (1.0,), {}),
    "load_class": (reut.load_class, ("reut",), {}),
    "flutter_load": (reut.flutter_load, (RIG, "reut", (0.0, 30.0)), {}),
    "limit_flutter_load": (reut.limit_flutter_load, (RIG, "reut", 1.0), {}),
    "ziegler_paradox": (reut.ziegler_paradox, (RIG, "reut"), {"c": [0.01], "ratio": 1.0}),
    "classify_outcome": (reut.classify_outcome, (T, 0.01 * np.sin(20 * T), 0.0 * T, 0.0 * T,
                                                 "completed", 1.0),
                         {"steady_fraction": 0.25, "tolerance": 0.05, "rest_amplitude": 1e-6}),
    "simulate": (reut.simulate, (RIG, reut.Reut(1.0), (0.01, 0.0)),
                 {"omega0": (0.0, 0.0), "t_end": 0.05, "rtol": 1e-6, "atol": 1e-9,
                  "method": "dopri5", "first_step": 1e-3, "max_step": 0.01,
                  "max_steps": 10_000, "alpha_max": 1.0, "steady_fraction": 0.25,
                  "tolerance": 0.05}),
    "stability_map": (reut.stability_map, (RIG, "reut", [1.0, 3.0]),
                      {"c1": [0.01, 0.02], "c2": [0.01, 0.02]}),
    "preset_citation": (reut.preset_citation, ("bigoni2020",), {}),
    "Trajectory.write_csv": (TRAJ.write_csv, ("/nonexistent-folder/x.csv",), {}),
    "Trajectory.to_csv": (TRAJ.to_csv, (), {}),
    "reproduce": (reut.reproduce, ("/nonexistent-folder/out",), {}),
}
for _name in ("damped_flutter_load_heavy", "damped_flutter_load_massless_blade",
              "hurwitz_flutter_bound", "undamped_flutter_interval",
              "undamped_flutter_interval_heavy"):
    _f = getattr(formulas, _name)
    _n = _f.__code__.co_argcount
    CALLS[f"formulas.{_name}"] = (_f, (0.5,) * _n, {})

#: Arguments whose hostile values would be valid but slow (a whole reproduction), or that a
#: hostile value of which runs a different, valid computation: only non-path values for them.
PATH_ONLY = {"reproduce": (None, 5, b"x", ["a"], object())}


def _cases():
    for name, (_func, args, kwargs) in CALLS.items():
        slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
        for slot in slots:
            values = PATH_ONLY.get(name, HOSTILE)
            for v in values:
                yield pytest.param(name, slot, v, id=f"{name}-{slot[1]}-{type(v).__name__}")


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang


@pytest.mark.parametrize("name, slot, value", list(_cases()))
def test_public_api_under_hostile_arguments(name, slot, value, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a file named after a hostile value would land here
    func, args, kwargs = CALLS[name]
    args, kwargs = list(args), dict(kwargs)
    if slot[0] == "arg":
        args[slot[1]] = value
    else:
        kwargs[slot[1]] = value
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        func(*args, **kwargs)
    except ALLOWED:
        pass
    except _Hang:
        pytest.fail(f"{name}: {slot[1]} = {value!r} ran for more than 60 s")
    except Exception as exc:  # noqa: BLE001 - the point of the test
        pytest.fail(f"{name}: {slot[1]} = {value!r} raised {type(exc).__name__}: {exc}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    assert not (tmp_path / "None").exists()

"""Sweeps: the nonlinear dynamics and the linear analysis mapped over parameters.

``sweep(structure, load, alpha0, grid=..., sample=...)`` runs one simulation per point of a
grid of parameters (any parameter of the column or chain, of the load, of the friction law and
of the initial state) or of a random sample, and returns an :class:`xarray.Dataset` whose
dimensions are the swept parameters, with their coordinates, units and long names, holding the
outcome of each run and its figures (named as ``reut simulate --json`` names them) and the
linear regime at its load.

How the points are run:

* **compiled batches**: a task is a set of points; its runs go through
  :meth:`reut.integrate.CompiledMethod.integrate_batch` (one compiled call for every run of one
  kind), and each run's raw solution becomes a :class:`~reut.results.Trajectory` by the same
  code as :func:`reut.simulate` (:func:`reut.simulate.finish`), so a point of a sweep is
  bit for bit the run ``reut simulate`` gives;
* **load balancing**: a run's cost varies a thousand-fold with the load and its outcome, and
  neighbouring points cost alike, so each task takes points spread over the whole sweep
  (task ``k`` of ``T`` takes points ``k, k + T, k + 2T, ...``) and the tasks, several per
  worker, go to whichever worker is free;
* **on every core**: ``workers`` processes (:class:`concurrent.futures.ProcessPoolExecutor`),
  or **on a Dask cluster** (``client=distributed.Client(...)``), the same tasks and the same
  function, hence the same numbers;
* **resumable**: with ``store="sweep.zarr"`` the results go to a Zarr store as tasks finish
  (at least every :data:`FLUSH_SECONDS`), with a ``done`` flag per point written after
  the point's values; a sweep killed at any moment (SIGKILL included) and started again with
  the same arguments computes only the points not flagged, and ends with the same dataset as
  an uninterrupted run. ``store="sweep.nc"`` keeps a Zarr store beside it while it runs and
  writes the NetCDF file (atomically) at the end.

Why some of it is written here: xarray, Zarr and Dask do the data model, the storage and the
cluster; what no library does is the mapping from this project's parameters to its runs, the
resumable bookkeeping on top of a Zarr store, and the interleaving of points of very unequal
cost.

The per-point solve time is not an output: it differs from run to run, so a resumed sweep or
one on a cluster would not give the same dataset; the step and right-hand-side counts
(``n_steps``, ``n_rhs``) are the cost of each point, the same on every machine.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import signal
import threading
import time
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import _brief, worded
from ._io import check_printable
from .errors import ParameterError, WorkerError
from .friction import RIG_PARAMETERS
from .stability import linearised as _linearised
from .stability import regime_codes as _regime_codes

__all__ = ["sweep", "Axis", "parse_grid", "parse_sample", "OUTPUTS", "DEFAULT_OUTPUTS",
           "parameter_names"]

#: Longest time between two writes of finished points to the store [s] (they are written
#: more often when a write is cheap: at most a tenth of the time goes to writing).
FLUSH_SECONDS = 1.0
#: Outcomes of a point: those of :data:`reut.results.OUTCOMES`, and ``invalid`` for a point
#: whose parameters are out of range (its message is kept in the dataset's ``invalid``
#: attribute); an empty string for a point not yet computed.
INVALID = "invalid"

# name -> (unit, long name, kind): kind "str", "float", "int"
_FIXED_OUTPUTS: dict[str, tuple[str, str, str]] = {
    "outcome": ("-", "outcome of the run (decay, limit_cycle, off_blade, diverged, transient, "
                "integration_failed, invalid)", "str"),
    "failure": ("-", "why the integration failed (max_steps, step_too_small, non_finite, "
                "interrupted, overflow, too_few_samples, switch_missed, event_missed); empty "
                "for the other outcomes", "str"),
    "regime": ("-", "regime of the linearised structure at the point's load (stable, flutter, "
               "divergence, flutter-divergence; failed: its analysis failed; invalid: the "
               "point's parameters are out of range)", "str"),
    "flutter_load": ("N", "smallest compressive load of flutter of the linearised load (NaN: "
                     "none up to 1e4 times the default range of reut.critical_loads)", "float"),
    "divergence_load": ("N", "smallest compressive load of divergence of the linearised load "
                        "(NaN: none up to 1e4 times the default range of reut.critical_loads)",
                        "float"),
    "amplitude_head_y": ("m", "limit cycle: amplitude of the head's transverse position",
                         "float"),
    "period": ("s", "limit cycle: period", "float"),
    "off_blade_time": ("s", "time at which the contact point left the blade", "float"),
    "stick_fraction": ("-", "fraction of the time the contact sticks (friction load)", "float"),
    "switches": ("-", "number of stick/slip switches (friction load)", "int"),
    "friction_load_mean": ("N", "time average of the friction load", "float"),
    "friction_load_median": ("N", "median of the friction load over the samples", "float"),
    "final_time": ("s", "time where the run stopped", "float"),
    "n_steps": ("-", "accepted steps of the integrator", "int"),
    "n_rejected": ("-", "rejected steps of the integrator", "int"),
    "n_rhs": ("-", "right-hand-side evaluations", "int"),
}


def outputs_for(links: int) -> dict[str, tuple[str, str, str]]:
    """Every output of a sweep of a structure of ``links`` links: name -> (unit, long name,
    kind)."""
    out = dict(_FIXED_OUTPUTS)
    per = {}
    for i in range(1, links + 1):
        per[f"amplitude_alpha{i}"] = ("rad", f"limit cycle: amplitude of alpha{i}", "float")
    for i in range(1, links + 1):
        per[f"final_alpha{i}"] = ("rad", f"alpha{i} where the run stopped", "float")
    for i in range(1, links + 1):
        per[f"final_omega{i}"] = ("rad/s", f"omega{i} where the run stopped", "float")
    keys = list(out)
    at = keys.index("amplitude_head_y")
    merged = {k: out[k] for k in keys[:at]}
    merged.update({k: v for k, v in per.items() if k.startswith("amplitude")})
    merged.update({k: out[k] for k in keys[at:keys.index("n_steps")]})
    merged.update({k: v for k, v in per.items() if k.startswith("final_")})
    merged.update({k: out[k] for k in keys[keys.index("n_steps"):]})
    return merged


#: The outputs of a two-link column (``outputs_for(2)``).
OUTPUTS = outputs_for(2)
#: Outputs computed unless others are asked for (all but the critical loads, which do not
#: depend on the load and cost a search each).
DEFAULT_OUTPUTS = tuple(k for k in OUTPUTS if k not in ("flutter_load", "divergence_load"))


# -- the parameters a sweep can vary ------------------------------------------------------------
def parameter_names(structure, load) -> dict[str, tuple[str, str]]:
    """The parameters that can be an axis of a sweep: name -> (unit, meaning).

    Parameters
    ----------
    structure : Column or Chain
        The structure swept.
    load : Load or FrictionReut
        The load.

    Returns
    -------
    dict
        For a column, every entry of :data:`reut.PARAMETERS`; for a chain of N links ``l1..lN``
        [m], ``rho1..rhoN`` [kg/m], ``k1..kN`` [N m/rad], ``c1..cN`` [N m s/rad], ``m1..mN``
        [kg] (the point mass at the far end of each link), ``blade_length`` [m],
        ``blade_density`` [kg/m] and the friction rig's ``v_p``, ``mu_s``, ``mu_d``, ``eps``;
        for both ``k`` and ``c`` (every hinge at once) and ``mu`` (``mu_s = mu_d``), the
        load's ``P0`` [N] (``P`` for the ideal loads is the same), ``R`` [N] and ``law``
        (friction load), and the initial state
        ``alpha1_0..alphaN_0`` [rad], ``omega1_0..omegaN_0`` [rad/s].
    """
    from .chain import Chain
    from .column import PARAMETERS

    names: dict[str, tuple[str, str]] = {}
    if isinstance(structure, Chain):
        n = structure.links
        for i in range(1, n + 1):
            names[f"l{i}"] = ("m", f"length of link {i}")
            names[f"rho{i}"] = ("kg/m", f"line density of link {i}")
            names[f"k{i}"] = ("N m/rad", f"stiffness of hinge {i}")
            names[f"c{i}"] = ("N m s/rad", f"viscosity of hinge {i}")
            names[f"m{i}"] = ("kg", f"point mass at the far end of link {i}")
        names["blade_length"] = ("m", "length of the blade")
        names["blade_density"] = ("kg/m", "line density of the blade")
        for k in RIG_PARAMETERS:
            names[k] = (PARAMETERS[k].unit, PARAMETERS[k].doc)
    else:
        n = 2
        names.update({k: (s.unit, s.doc) for k, s in PARAMETERS.items()})
    names["k"] = ("N m/rad", "stiffness of every hinge")
    names["c"] = ("N m s/rad", "viscosity of every hinge")
    names["mu"] = ("-", "friction coefficient, static and dynamic alike (mu_s = mu_d = mu)")
    if getattr(load, "name", None) == "friction":
        names["P0"] = ("N", "friction load in the straight configuration, P0 = mu_d R")
        names["R"] = ("N", "normal force of the blade on the cylinder")
        names["law"] = ("-", "friction law (martins, tanh, stribeck, coulomb)")
    else:
        names["P0"] = ("N", "constant load P (compressive for > 0)")
    for i in range(1, n + 1):
        names[f"alpha{i}_0"] = ("rad", f"initial rotation of link {i}")
    for i in range(1, n + 1):
        names[f"omega{i}_0"] = ("rad/s", f"initial angular velocity of link {i}")
    return names


def check_names(axes, names) -> None:
    """Refuse an axis, given as ``(name, spec)``, that names none of ``names``
    (:func:`parameter_names`)."""
    for name, spec in axes:
        if name not in names:
            raise ParameterError(f"{spec}: unknown parameter {name!r}; allowed: "
                                 f"{', '.join(names)}")


_CHAIN_FIELDS = {"l": "lengths", "rho": "densities", "k": "stiffnesses", "c": "viscosities",
                 "m": "joint_masses"}
_STATE = re.compile(r"^(alpha|omega)(\d+)_0$")


def apply(structure, load, alpha0, omega0, values: dict[str, Any]):
    """The structure, load and initial state of one point: the base ones with ``values`` set.

    Parameters
    ----------
    structure : Column or Chain
        The base structure.
    load : Load or FrictionReut
        The base load.
    alpha0, omega0 : tuple of float
        The base initial rotations [rad] and angular velocities [rad/s] (entries may be None
        where an axis gives them).
    values : dict
        Parameter name (:func:`parameter_names`) -> value.

    Returns
    -------
    tuple
        ``(structure, load, alpha0, omega0)``.

    Raises
    ------
    ParameterError
        On a value out of its range (from the structure's or the load's own checks).
    """
    import dataclasses

    from .chain import Chain
    from .friction import FrictionReut

    a0, w0 = list(alpha0), list(omega0)
    col: dict[str, Any] = {}
    ld: dict[str, Any] = {}
    is_chain = isinstance(structure, Chain)
    n = structure.links if is_chain else 2

    def rig(field: str):
        """Where a rig parameter goes: the load's, where it carries it (its own value is the
        one its runs take, before the column's: an axis written into the column changed
        nothing; hostile review), else the column's (a chain has none)."""
        on_load = is_chain or (isinstance(load, FrictionReut)
                               and getattr(load, field, None) is not None)
        return ld if on_load else col

    for name, value in values.items():
        if name == "direction":  # a followed sweep's direction: no parameter
            continue
        m = _STATE.match(name)
        if m:
            (a0 if m.group(1) == "alpha" else w0)[int(m.group(2)) - 1] = float(value)
        elif name in ("P0", "R", "law"):
            ld[name] = value if name == "law" else float(value)
        elif name in RIG_PARAMETERS:
            rig(name)[name] = float(value)
        elif name == "mu":
            rig("mu_s")["mu_s"] = rig("mu_d")["mu_d"] = float(value)
        elif name in ("k", "c"):
            if is_chain:
                col[_CHAIN_FIELDS[name]] = (float(value),) * n
            else:
                col[f"{name}1"] = col[f"{name}2"] = float(value)
        elif is_chain and name in ("blade_length", "blade_density"):
            col[name] = float(value)
        elif is_chain:
            stem, idx = re.match(r"^([a-z]+)(\d+)$", name).groups()
            fname = _CHAIN_FIELDS[stem]
            cur = list(col.get(fname) or getattr(structure, fname) or (0.0,) * n)
            cur[int(idx) - 1] = float(value)
            col[fname] = tuple(cur)
        else:
            col[name] = float(value)
    if col:
        structure = structure.replace(**col)
    if ld:
        if isinstance(load, FrictionReut):
            if "P0" in ld:
                ld.setdefault("R", None)
            elif "R" in ld:
                ld.setdefault("P0", None)
            load = dataclasses.replace(load, **ld)
        else:
            load = type(load)(ld["P0"])
    return structure, load, tuple(a0), tuple(w0)


# -- axes ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Axis:
    """One swept parameter.

    Attributes
    ----------
    name : str
        The parameter (:func:`parameter_names`).
    values : tuple
        Its values: floats [SI unit of the parameter], or the friction laws' names for
        ``law``.
    kind : str
        ``"grid"`` (a dimension of its own) or ``"sample"`` (drawn at random; every sampled
        parameter shares the dimension ``sample``).
    spec : str
        How it was given, e.g. ``"P0=1:40:1000"`` or ``"mu=normal:0.71:0.15"``.
    """

    name: str
    values: tuple
    kind: str
    spec: str


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _axis_named(kind: str, text) -> str:
    """An axis ``text`` of ``kind`` (``"grid"``, ``"sample"``) in a message: ``grid 'P0=1:2'``
    (the keyword of :func:`sweep`), ``--grid P0=1:2`` (the option of ``reut sweep``)."""
    return worded(f"{kind} {text!r}", f"--{kind} {text}")


def _split(text, kind: str) -> tuple[str, str]:
    example = "P0=1:40:100" if kind == "grid" else "mu=normal:0.71:0.15"
    if not isinstance(text, str):
        raise ParameterError(f"{worded(kind, '--' + kind)} {text!r} is not NAME=SPEC text; "
                             f"allowed: e.g. {example}")
    name, sep, spec = text.partition("=")
    name, spec = name.strip(), spec.strip()
    if not sep or not name or not spec:
        raise ParameterError(f"{worded(kind, '--' + kind)} {text!r} is not NAME=SPEC; allowed: "
                             f"e.g. {example}")
    return name, spec


def _num(text: str, what: str) -> float:
    from ._checks import read_number

    try:
        x = read_number(text.strip())
    except ValueError as exc:
        raise ParameterError(f"{what}: {exc}; allowed: a finite number") from None
    if not math.isfinite(x):
        raise ParameterError(f"{what}: {text.strip()!r} is not finite; allowed: a finite number")
    return x


def _count(text: str, what: str) -> int:
    from ._checks import read_integer

    try:
        n = read_integer(text.strip())
    except ValueError as exc:
        raise ParameterError(f"{what}: {exc}; allowed: a count of points from 1 to "
                             "10000000, as digits") from None
    if not 1 <= n <= 10_000_000:
        raise ParameterError(f"{what}: {n} points; allowed: 1 to 10000000")
    return n


def parse_grid(text: str) -> Axis:
    """A grid axis from ``NAME=START:STOP:COUNT`` (uniform, both ends included),
    ``NAME=log:START:STOP:COUNT`` (geometric, START and STOP of one sign, not 0) or
    ``NAME=V1,V2,...`` (the values, e.g. ``law=martins,coulomb``).

    Raises
    ------
    ParameterError
        On a spec of none of these forms (the message names it).
    """
    name, spec = _split(text, "grid")
    what = _axis_named("grid", text)
    parts = spec.split(":")
    if len(parts) == 1:
        items = [s.strip() for s in spec.split(",")]
        if any(not s for s in items):
            raise ParameterError(f"{what}: an empty value in the list; allowed: V1,V2,...")
        if name == "law":
            values: tuple = tuple(items)
        else:
            values = tuple(_num(s, what) for s in items)
        if len(set(values)) != len(values):
            raise ParameterError(f"{what}: a value repeats; allowed: distinct values")
        return Axis(name, values, "grid", f"{name}={spec}")
    log = parts[0].strip().lower() == "log"
    if log:
        parts = parts[1:]
    if len(parts) != 3:
        raise ParameterError(f"{what} is not START:STOP:COUNT, log:START:STOP:COUNT or "
                             "V1,V2,...; allowed: e.g. P0=1:40:100")
    lo, hi, count = _num(parts[0], what), _num(parts[1], what), _count(parts[2], what)
    if count > 1 and lo == hi:
        raise ParameterError(f"{what}: START = STOP with {count} points; allowed: distinct ends")
    if count == 1 and lo != hi:  # one point cannot hold both ends
        raise ParameterError(f"{what}: one point between two ends ({lo:g} and {hi:g}); "
                             f"allowed: COUNT >= 2, or the one value as {name}={lo:g}")
    if log:
        if lo == 0 or hi == 0 or (lo > 0) != (hi > 0):
            raise ParameterError(f"{what}: log spacing needs START and STOP of one sign, both "
                                 f"nonzero (here {lo:g} and {hi:g}); allowed: e.g. "
                                 f"{name}=log:1e-4:1e-1:20")
        with np.errstate(all="ignore"):
            values = tuple(float(v) for v in np.sign(lo) * np.geomspace(abs(lo), abs(hi),
                                                                        count))
    else:
        with np.errstate(all="ignore"):  # STOP - START beyond double precision: refused below
            values = tuple(float(v) for v in np.linspace(lo, hi, count))
    if not all(math.isfinite(v) for v in values) or len(set(values)) != len(values):
        # -1e308:1e308:3 gave NaN and inf; 1:1.0000000000000002:3 a value twice
        raise ParameterError(f"{what}: {count} points from {lo!r} to {hi!r} are not distinct "
                             "finite numbers in double precision; allowed: ends whose "
                             "difference is finite and spans COUNT distinct values")
    return Axis(name, values, "grid", f"{name}={spec}")


_DISTRIBUTIONS = {"normal": ("MEAN", "SD"), "uniform": ("LO", "HI")}


def parse_sample(text: str) -> tuple[str, str, float, float, str]:
    """A sampled parameter from ``NAME=normal:MEAN:SD`` or ``NAME=uniform:LO:HI``:
    ``(name, distribution, a, b, spec)``.

    Raises
    ------
    ParameterError
        On another form, SD < 0 or LO >= HI.
    """
    name, spec = _split(text, "sample")
    what = _axis_named("sample", text)
    parts = [s.strip() for s in spec.split(":")]
    dist = parts[0].lower()
    if dist not in _DISTRIBUTIONS or len(parts) != 3:
        raise ParameterError(f"{what} is not normal:MEAN:SD or uniform:LO:HI; allowed: e.g. "
                             "mu=normal:0.71:0.15")
    a, b = _num(parts[1], what), _num(parts[2], what)
    if dist == "normal" and not b >= 0:
        raise ParameterError(f"{what}: SD = {b:g} < 0; allowed: SD >= 0")
    if dist == "uniform" and not a < b:
        raise ParameterError(f"{what}: LO = {a:g} >= HI = {b:g}; allowed: LO < HI")
    spread = (b - a,) if dist == "uniform" else (a + 8.0 * b, a - 8.0 * b)
    if not all(math.isfinite(x) for x in spread):
        # numpy's generator refused HI - LO beyond double precision with a bare OverflowError,
        # and a normal of SD 1e308 draws inf
        raise ParameterError(f"{what}: the draws would overflow double precision ("
                             + ("HI - LO" if dist == "uniform" else "MEAN +- 8 SD")
                             + " is not finite); allowed: a distribution of finite draws")
    return name, dist, a, b, f"{name}={dist}:{parts[1]}:{parts[2]}"


def _grid_axes(grid) -> list[Axis]:
    if grid is None:
        return []
    if isinstance(grid, str):
        grid = [grid]
    if not isinstance(grid, dict | list | tuple):
        raise ParameterError(f"grid = {grid!r}; allowed: a dict NAME -> values or spec, or a "
                             "list of 'NAME=SPEC' (e.g. ['P0=1:40:100'])")
    if isinstance(grid, dict):
        axes = []
        for name, values in grid.items():
            if isinstance(values, str):
                axes.append(parse_grid(f"{name}={values}"))
                continue
            if not isinstance(name, str):
                raise ParameterError(f"grid key {_brief(name)} is not a parameter name; allowed: a "
                                     "name (str) such as 'P0', 'k1' or 'alpha1_0'")
            if name == "law":
                if isinstance(values, str | bytes) or not hasattr(values, "__iter__") or \
                        not all(isinstance(v, str) for v in values):
                    raise ParameterError(f"grid law = {values!r}; allowed: a list of law "
                                         "names, e.g. ['martins', 'coulomb']")
                vals = tuple(values)
            else:
                from ._checks import float_array

                arr = float_array(values)
                if (arr is None or arr.ndim != 1 or arr.size == 0
                        or not np.all(np.isfinite(arr))):
                    raise ParameterError(f"grid {name!r}: {_brief(values)} is not a "
                                         "non-empty 1-D array of finite real numbers [SI unit "
                                         "of the parameter]")
                vals = tuple(float(v) for v in arr)
            if len(set(vals)) != len(vals):
                raise ParameterError(f"grid {name!r}: a value repeats; allowed: distinct values")
            axes.append(Axis(name, vals, "grid", f"{name}=" + ",".join(map(repr, vals))))
        return axes
    return [_given_axis(g) if isinstance(g, Axis) else parse_grid(g) for g in grid]


def _given_axis(axis: Axis) -> Axis:
    """A grid :class:`Axis` given as it is, its values checked as those of a dict ``grid``."""
    if axis.kind != "grid":
        raise ParameterError(f"grid axis {axis.name!r} has kind = {axis.kind!r}; allowed: "
                             "'grid' (a sampled parameter goes to sample=)")
    checked = _grid_axes({axis.name: axis.values})[0]
    spec = axis.spec if isinstance(axis.spec, str) and axis.spec else checked.spec
    return Axis(checked.name, checked.values, "grid", spec)


def _sample_axes(sample, samples, seed) -> list[Axis]:
    if sample is None or (hasattr(sample, "__len__") and len(sample) == 0):
        if samples is not None or seed is not None:
            raise ParameterError(worded(
                f"samples = {_brief(samples)} and seed = {_brief(seed)} are given without a "
                "sample to draw; allowed: them with sample= (e.g. "
                "sample=['mu=normal:0.71:0.15']), or neither",
                "--samples and --seed need at least one --sample NAME=..."))
        return []
    if isinstance(sample, str):
        sample = [sample]
    if not isinstance(sample, dict | list | tuple):
        raise ParameterError(f"sample = {sample!r}; allowed: a dict NAME -> (distribution, a, "
                             "b) or a list of 'NAME=normal:MEAN:SD' / 'NAME=uniform:LO:HI'")
    if isinstance(sample, dict):
        specs = []
        for name, v in sample.items():
            if not isinstance(v, str | list | tuple):
                raise ParameterError(f"sample {name!r}: {_brief(v)} is not a distribution; "
                                     "allowed: ('normal', MEAN, SD), ('uniform', LO, HI) or "
                                     "'normal:MEAN:SD'")
            text = v if isinstance(v, str) else ":".join(str(x) for x in v)
            specs.append(parse_sample(f"{name}={text}"))
    else:
        specs = [parse_sample(s) for s in sample]
    if samples is None:
        raise ParameterError(worded(
            f"sample = {_brief(sample)} needs samples, the number of draws (None given); "
            "allowed: samples=N, an integer from 1 to 1e7",
            "--sample needs --samples N (the number of draws)"))
    if (isinstance(samples, bool) or not isinstance(samples, int | np.integer)
            or not 1 <= samples <= 10_000_000):
        raise ParameterError(f"samples = {samples!r}; allowed: an integer from 1 to 1e7")
    if seed is None:
        raise ParameterError(worded(
            f"sample = {_brief(sample)} needs seed, the seed of the draws (None given), so "
            "that the sweep can be resumed and repeated; allowed: seed=S, an integer >= 0",
            "--sample needs --seed S (an integer), so that the sweep can be resumed and "
            "repeated"))
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed = {seed!r}; allowed: an integer >= 0")
    rng = np.random.default_rng(int(seed))
    axes = []
    for name, dist, a, b, spec in specs:
        draw = rng.normal(a, b, int(samples)) if dist == "normal" else \
            rng.uniform(a, b, int(samples))
        axes.append(Axis(name, tuple(float(x) for x in draw), "sample", spec))
    return axes


# -- the sweep's definition ---------------------------------------------------------------------
@dataclass(frozen=True)
class SweepSpec:
    """Everything that defines a sweep's results (not how it is run): the base structure,
    load and initial state, the axes, the simulation's settings and the outputs."""

    structure: Any
    load: Any
    alpha0: tuple
    omega0: tuple
    axes: tuple[Axis, ...]
    settings: dict = field(hash=False)
    outputs: tuple[str, ...]

    @property
    def grid_axes(self) -> tuple[Axis, ...]:
        return tuple(a for a in self.axes if a.kind in ("grid", "direction"))

    @property
    def followed(self) -> bool:
        """Whether each direction of the one grid axis is followed run after run."""
        return bool(self.axes) and self.axes[0].kind == "direction"

    @property
    def sample_axes(self) -> tuple[Axis, ...]:
        return tuple(a for a in self.axes if a.kind == "sample")

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.grid_axes) + (("sample",) if self.sample_axes else ())

    @property
    def shape(self) -> tuple[int, ...]:
        s = tuple(len(a.values) for a in self.grid_axes)
        if self.sample_axes:
            s += (len(self.sample_axes[0].values),)
        return s

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def point(self, i: int) -> dict[str, Any]:
        """The swept parameters' values at the flat (C-order) index ``i``."""
        idx = np.unravel_index(int(i), self.shape)
        vals = {a.name: a.values[idx[k]] for k, a in enumerate(self.grid_axes)}
        if self.sample_axes:
            j = idx[-1]
            vals.update({a.name: a.values[j] for a in self.sample_axes})
        return vals

    def canonical(self) -> str:
        """The definition as canonical JSON: two sweeps with the same text have the same
        results (the identity a resumed store is checked against)."""
        from . import __version__

        digest = hashlib.sha256()
        for a in self.axes:
            digest.update(json.dumps([a.name, a.kind, list(a.values)]).encode())
        swept = {a.name for a in self.axes}
        n = len(self.alpha0)
        # what an axis sets is not part of the base: --P0 15 or none, --alpha0 given or not,
        # make the same sweep when an axis gives them
        a0 = [None if f"alpha{i + 1}_0" in swept else v for i, v in enumerate(self.alpha0)]
        w0 = [None if f"omega{i + 1}_0" in swept else v for i, v in enumerate(self.omega0)]
        doc = {"reut": __version__, "structure": _describe_structure(self.structure, swept),
               "load": _describe_load(self.load, swept), "alpha0": a0, "omega0": w0,
               "links": n,
               "axes": [{"name": a.name, "kind": a.kind, "size": len(a.values)}
                        for a in self.axes],
               "axes_sha256": digest.hexdigest(), "settings": self.settings,
               "outputs": list(self.outputs)}
        return json.dumps(doc, sort_keys=True, allow_nan=False)


def _differences(theirs: dict, mine: dict, most: int = 4, where: str = "in the store") -> str:
    """Where two sweeps' definitions (:meth:`SweepSpec.canonical`) differ, with the values:
    ``settings.t_end: 1 in the store, 0.5 here`` (``where`` names the other side), the axes'
    values by name."""
    out = []

    def walk(a, b, path):
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                walk(a.get(k), b.get(k), f"{path}.{k}" if path else k)
        elif a != b:
            if path == "axes_sha256":
                out.append("the axes' values")
            else:
                out.append(f"{path}: {json.dumps(a)} {where}, {json.dumps(b)} here")

    walk(theirs, mine, "")
    return "; ".join(out[:most]) + ("; ..." if len(out) > most else "")


def _describe_structure(structure, swept=frozenset()) -> dict:
    """The structure's parameters, those that an axis sets marked ``"swept"``."""
    d = structure.to_dict()
    out = {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}
    for k in list(out):
        if k in swept or (k in ("k1", "k2") and "k" in swept) or \
                (k in ("c1", "c2") and "c" in swept) or (k in ("mu_s", "mu_d") and "mu" in swept):
            out[k] = "swept"
    out["type"] = type(structure).__name__
    return out


def _describe_load(load, swept=frozenset()) -> dict:
    """The load's fields, those that an axis sets (``P0``, ``R``, ``law``) marked ``"swept"``
    (with ``P0`` or ``R`` swept, the other is derived)."""
    import dataclasses

    if dataclasses.is_dataclass(load):
        d = {f.name: getattr(load, f.name) for f in dataclasses.fields(load)}
    else:
        d = {"P": float(load.P)}
    for k in list(d):
        if k in swept or (k in ("P0", "R", "P") and swept & {"P0", "R"}) or \
                (k in ("mu_s", "mu_d") and "mu" in swept):
            d[k] = "swept"
    d["type"] = type(load).__name__
    return d


# -- one task: a set of points ------------------------------------------------------------------
def run_points(spec: SweepSpec, indices, states: dict | None = None) -> dict[str, np.ndarray]:
    """Run the points ``indices`` (flat indices) of a sweep and return their outputs.

    The unit of work of every back-end (in-process, worker processes, Dask tasks): the same
    function on the same points gives the same numbers.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    indices : array_like of int
        Flat (C-order) indices of the points.
    states : dict, optional
        Flat index -> ``(alpha0, omega0)``: the initial state of those points instead of
        the sweep's (a followed sweep, :func:`run_path`).

    Returns
    -------
    dict
        ``"index"`` (the indices), each output of ``spec.outputs`` (one value per point) and
        ``"invalid"``: a list of ``(index, message)`` for the points out of range.
    """
    import numba

    # one thread for the linear analysis of each point (numba's parallel loops): a task is
    # already one of many running side by side, and the loops' threads, started for one
    # point at a time, competed with the other workers for the cores (and spun after each
    # loop): 2.8 times the work per point on 2 workers. The setting is this thread's own.
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return _run_points(spec, indices, states)
    finally:
        numba.set_num_threads(threads)


def _run_points(spec: SweepSpec, indices, states) -> dict[str, np.ndarray]:
    """:func:`run_points` on one thread."""
    from .integrate import CompiledMethod
    from .simulate import _check_start, finer_run, integrated, summarise

    indices = np.asarray(indices, dtype=np.int64)
    runs, invalid = {}, []
    for i in indices:
        try:
            st, ld, a0, w0 = apply(spec.structure, spec.load, spec.alpha0, spec.omega0,
                                   spec.point(i))
            if states and int(i) in states:
                a0, w0 = states[int(i)]
            runs[int(i)] = (_prepare(spec, st, ld, a0, w0), st, ld)
        except ParameterError as exc:
            invalid.append((int(i), str(exc)))
    # one compiled call per kind of run (N, load, law and the stopping rules)
    groups: dict[tuple, list[int]] = {}
    for i, (run, _, _) in runs.items():
        p = run.params
        key = (int(p[0]), int(p[1]), int(p[8]), type(run.integrator).__name__,
               run.problem.off_blade)
        groups.setdefault(key, []).append(i)
    trajs = {}
    for members in groups.values():
        first = runs[members[0]][0]
        kw = dict(rtol=first.rtol, atol=first.atol, first_step=first.first_step,
                  max_step=first.max_step, max_steps=first.max_steps)
        if isinstance(first.integrator, CompiledMethod):
            raws = first.integrator.integrate_batch([runs[i][0].problem for i in members],
                                                    first.t_all, **kw)
        else:  # scipy's methods: one call each (slow; for cross-checks)
            raws = [runs[i][0].integrator.integrate(runs[i][0].problem, first.t_all, **kw)
                    for i in members]
        for i, raw in zip(members, raws, strict=True):
            try:  # a start whose equations overflow: bad input, as reut.simulate says
                _check_start(runs[i][0], raw)
            except ParameterError as exc:
                invalid.append((int(i), str(exc)))
                continue
            trajs[i] = summarise(runs[i][0], raw)
            finer = (finer_run(runs[i][0]) if trajs[i]["failure"] == "event_missed"
                     else None)
            if finer is not None:  # an event its steps jumped over: again, as simulate does
                raw = integrated(finer)
                _check_start(finer, raw)
                trajs[i] = summarise(finer, raw)
    out: dict[str, Any] = {"index": indices, "invalid": invalid}
    kinds = outputs_for(_links(spec.structure))
    for name in spec.outputs:
        kind = kinds[name][2]
        arr = (np.full(indices.size, "", dtype=object) if kind == "str" else
               np.full(indices.size, -1 if kind == "int" else np.nan,
                       dtype=np.int64 if kind == "int" else float))
        out[name] = arr
    linear_cache: dict = {}
    if "regime" in spec.outputs:
        _regimes_at_once([runs[i][1:] for i in trajs], linear_cache)
    for k, i in enumerate(indices):
        i = int(i)
        if i not in trajs:
            for name in ("outcome", "regime"):  # out of range: no linear analysis either
                if name in out:
                    out[name][k] = INVALID
            continue
        tr = trajs[i]
        _, st, ld = runs[i]
        for name, value in _point_outputs(tr, st, ld, spec.outputs, linear_cache).items():
            out[name][k] = value
    for name in spec.outputs:
        if kinds[name][2] == "str":
            out[name] = out[name].astype(str)
    return out


#: The ``regime`` of a point whose linear analysis failed (damping too light for the regime
#: rule, or beyond double precision, e.g. too ill-conditioned stiffnesses), that of its
#: regime or of its critical loads (a sweep that
#: asks for those has the regime too): its critical loads are NaN, and the dataset's
#: attribute ``linear_failed`` counts them.
LINEAR_FAILED = "failed"

#: Outcomes after which a followed sweep's next point starts from the sweep's initial state
#: again (the final state is off the blade, beyond alpha_max, or not computed).
RESTART = ("off_blade", "diverged", "integration_failed", INVALID)


def _state_of(spec: SweepSpec, out: dict, k: int):
    """The final state of the ``k``-th point of a task's outputs, or None when the next point
    of a followed sweep should start afresh (:data:`RESTART`)."""
    if str(out["outcome"][k]) in RESTART:
        return None
    n = _links(spec.structure)
    a = tuple(float(out[f"final_alpha{i + 1}"][k]) for i in range(n))
    w = tuple(float(out[f"final_omega{i + 1}"][k]) for i in range(n))
    return a, w


def run_path(spec: SweepSpec, indices, start=None) -> dict[str, np.ndarray]:
    """Run the points ``indices`` in their order, each from the previous one's final state:
    one direction of a followed sweep (``follow=``), for branches and their hysteresis.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    indices : array_like of int
        Flat indices, in the order to follow.
    start : tuple, optional
        ``(alpha0, omega0)`` of the first point (the final state of the point before it, on
        resuming); default the sweep's initial state. After a point whose outcome is in
        :data:`RESTART` the next one starts from the sweep's initial state.

    Returns
    -------
    dict
        As :func:`run_points`.
    """
    parts = []
    state = start
    for i in np.asarray(indices, dtype=np.int64):
        res = run_points(spec, [int(i)], {int(i): state} if state is not None else None)
        parts.append(res)
        state = _state_of(spec, res, 0)
    out = {"index": np.concatenate([r["index"] for r in parts]),
           "invalid": [x for r in parts for x in r["invalid"]]}
    for name in spec.outputs:
        out[name] = np.concatenate([r[name] for r in parts])
    return out


def _links(structure) -> int:
    return structure.links if hasattr(structure, "links") else 2


def _point_outputs(summary: dict, structure, load, outputs, cache) -> dict[str, Any]:
    """The outputs of one run (its summary, :func:`reut.simulate.summarise`) and its
    linearised structure."""
    vals: dict[str, Any] = {}
    linearised = None
    amps = summary["amplitudes"]
    final = summary["final_state"]  # None for a failed run: it did not get there
    n = len(final) // 2 if final is not None else 0
    for name in outputs:
        if name in _SUMMARY_OUTPUTS:
            v = summary[name]
        elif name.startswith("amplitude_alpha"):
            v = None if amps is None else amps[int(name[len("amplitude_alpha"):]) - 1]
        elif name.startswith("final_alpha"):
            v = None if final is None else final[int(name[len("final_alpha"):]) - 1]
        elif name.startswith("final_omega"):
            v = None if final is None else final[n + int(name[len("final_omega"):]) - 1]
        elif name in ("regime", "flutter_load", "divergence_load"):
            if linearised is None:  # once a point
                linearised = _linearised(structure, load)
            v = _linear(structure, load, name, cache, linearised)
            if v is LINEAR_FAILED:  # the point's regime says it (asked with these loads)
                vals["regime"] = v
                continue
        else:  # pragma: no cover - the names are checked up front
            raise ParameterError(f"unknown output {name!r}")
        if v is None or (name == "regime" and vals.get(name) is LINEAR_FAILED):
            continue
        vals[name] = v
    return vals


#: The outputs that are a run's summary's values of the same names.
_SUMMARY_OUTPUTS = frozenset((
    "outcome", "failure", "amplitude_head_y", "period", "off_blade_time", "final_time",
    "n_steps", "n_rejected", "n_rhs", "stick_fraction", "switches", "friction_load_mean",
    "friction_load_median"))


def _linear(structure, load, name: str, cache, linearised=None):
    """The linearised structure's regime at the point's load, or a critical load [N] (None
    when there is none): the friction load is linearised as the Reut load at ``P0``
    (``linearised``: :func:`_linearised` of the point, where the caller has it).
    :data:`LINEAR_FAILED` where its analysis failed."""
    from .errors import ConvergenceError
    from .linear import REGIMES

    lin, P = linearised if linearised is not None else _linearised(structure, load)
    try:
        if name == "regime":
            key = ("regime", structure, lin, P)
            if key not in cache:
                cache[key] = REGIMES[int(_regime_codes(structure, lin, np.array([P]))[0])]
            return cache[key]
        return _first_critical(structure, lin, "flutter" if name == "flutter_load"
                               else "divergence", cache)
    except ConvergenceError:  # too light a damping for the regime rule, beyond double
        return LINEAR_FAILED    # precision: said so, never a silent "no load"


#: The widenings of the default load range over which a sweep looks for its critical loads.
CRITICAL_WIDENINGS = (1.0, 10.0, 100.0, 1e3, 1e4)


def _first_critical(structure, lin: str, kind: str, cache: dict) -> float | None:
    """The smallest compressive load of ``kind`` [N], searched over the default range of
    :func:`reut.critical_loads` and, where it has none, over ranges 10, 100, 1e3 and 1e4
    times as wide (compressive side): the default range scales with the first hinge (25 k1/l1
    for the column), and a sweep over a softer k1 lost its flutter loads (k1 = 0.0327 N m/rad:
    flutter at 8.41 N, beyond the default 6.8 N; hostile review). None where there is none up
    to there. Each range's analysis is kept in ``cache``, for both kinds."""
    from .column import MAGNITUDE
    from .linear import critical_loads, default_range

    lo, hi = default_range(structure)
    for widen in CRITICAL_WIDENINGS:
        top = min(hi * widen, MAGNITUDE[1])
        key = ("critical", structure, lin, top)
        if key not in cache:
            cache[key] = critical_loads(structure, lin, (lo, top))
        found = cache[key].first(kind)
        if found is not None or top >= MAGNITUDE[1]:
            return found
    return None


def _regimes_at_once(points, cache) -> None:
    """Put the regimes of many points ``(structure, load)`` in ``cache``: one linear analysis
    per structure and load over all of its loads (each point is analysed on its own, so the
    codes are those of :func:`_linear` point by point; a group with a point beyond double
    precision is left to :func:`_linear`, which marks that point alone)."""
    from .errors import ConvergenceError
    from .linear import REGIMES

    groups: dict[tuple, dict[float, None]] = {}
    for structure, load in points:
        lin, P = _linearised(structure, load)
        if ("regime", structure, lin, P) not in cache:
            groups.setdefault((structure, lin), {})[P] = None
    for (structure, lin), loads in groups.items():
        P = np.array(list(loads), dtype=float)
        try:
            codes = _regime_codes(structure, lin, P)
        except ConvergenceError:
            continue
        for value, code in zip(loads, codes, strict=True):
            cache[("regime", structure, lin, value)] = REGIMES[int(code)]


# -- the dataset and its store ------------------------------------------------------------------
class _Beside:
    """``fn(*args)`` in a thread of its own, started now: the sweep's Dataset is built while
    the points run (its imports, xarray's and dask's, take about a second of one core, which
    the workers' start and the kernels, run without the GIL, leave free)."""

    def __init__(self, fn, *args) -> None:
        self._value = self._error = None
        self._thread = threading.Thread(target=self._run, args=(fn, args), daemon=True,
                                        name="reut-sweep-dataset")
        self._thread.start()

    def _run(self, fn, args) -> None:
        try:
            self._value = fn(*args)
        except BaseException as exc:  # noqa: BLE001 - raised again by result()
            self._error = exc

    def result(self):
        """The value, once computed; the exception of ``fn``, if it raised."""
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._value


def _empty_outputs(spec: SweepSpec) -> dict[str, np.ndarray]:
    """The sweep's outputs with every point still to compute (at their fill value, "" for a
    string, -1 for an integer, NaN for a number) and ``done`` (all False)."""
    kinds = outputs_for(_links(spec.structure))
    fills = {"str": ("", "<U18"), "int": (-1, np.int64), "float": (np.nan, np.float64)}
    out = {}
    for name in spec.outputs:
        fill, dtype = fills[kinds[name][2]]
        out[name] = np.full(spec.shape, fill, dtype=dtype)
    out["done"] = np.zeros(spec.shape, dtype=bool)
    return out


def _template(spec: SweepSpec, command: str | None, arrays: dict[str, np.ndarray]):
    """The sweep's Dataset around ``arrays`` (:func:`_empty_outputs`: shared, not copied),
    with its coordinates, units and attributes."""
    from . import __version__
    from ._xr import dataset

    names = parameter_names(spec.structure, spec.load)
    kinds = outputs_for(_links(spec.structure))
    coords: dict[str, Any] = {}
    for a in spec.grid_axes:
        if a.kind == "direction":
            coords[a.name] = (a.name, np.array(a.values, dtype=str),
                              {"long_name": f"direction in which {spec.grid_axes[1].name} was "
                               "followed, each run from the previous one's final state"})
            continue
        unit, doc = names[a.name]
        vals = np.array(a.values, dtype=str if a.name == "law" else float)
        coords[a.name] = (a.name, vals, {"units": unit, "long_name": doc})
    if spec.sample_axes:
        size = len(spec.sample_axes[0].values)
        coords["sample"] = ("sample", np.arange(size), {"long_name": "draw of the sample"})
        for a in spec.sample_axes:
            unit, doc = names[a.name]
            coords[a.name] = ("sample", np.array(a.values, dtype=float),
                              {"units": unit, "long_name": doc, "distribution": a.spec})
    data = {}
    for name in spec.outputs:
        unit, doc, kind = kinds[name]
        attrs = {"units": unit, "long_name": doc}
        if kind == "int":
            attrs["missing_value_meaning"] = "-1: not computed, or not defined for this run"
        data[name] = (spec.dims, arrays[name], attrs)
    data["done"] = (spec.dims, arrays["done"],
                    {"long_name": "the point is computed (kept for resuming the sweep)"})
    fixed = json.loads(spec.canonical())
    attrs = {"title": "reut sweep", "reut_version": __version__,
             "command": command or "reut.sweep(...)",
             "fixed_parameters": json.dumps({"structure": fixed["structure"],
                                             "load": fixed["load"],
                                             "alpha0": fixed["alpha0"],
                                             "omega0": fixed["omega0"]}, sort_keys=True),
             "settings": json.dumps(spec.settings, sort_keys=True),
             "reut_sweep": spec.canonical(),
             "source": "Bigoni & Misseroni 2020, J. Mech. Phys. Solids 134, 103741 (the model)"}
    return dataset(data, coords, attrs)


def _chunks(shape: tuple[int, ...]) -> tuple[int, ...]:
    """Zarr chunks of about 65536 points, split along the leading dimensions."""
    out = []
    budget = 65536
    for size in reversed(shape):
        take = max(1, min(size, budget))
        out.append(take)
        budget = max(1, budget // take)
    return tuple(reversed(out))


def _out(path) -> str:
    """The store in a message: ``store 'NAME.zarr'`` (the keyword of :func:`sweep`),
    ``--out 'NAME.zarr'`` (the option of ``reut sweep``)."""
    return worded(f"store {str(path)!r}", f"--out {str(path)!r}")


def _overwrite() -> str:
    return worded("overwrite=True", "--overwrite")


def _another(article: str = "a new") -> str:
    """Another store, as the option says it: ``a new --out`` (``another --out``)."""
    return worded("another store", f"{article} --out")


def _again() -> str:
    """The same sweep run again: the same command, or the same call of :func:`sweep`."""
    return worded("the same call", "the same command")


def _rerun() -> str:
    return worded("call sweep again with the same arguments", "run the same command")


class _Store:
    """The Zarr store of a sweep: created atomically, checked against the sweep's definition,
    written point by point (values first, then their ``done`` flags)."""

    def __init__(self, path: Path, spec: SweepSpec, command: str | None, overwrite: bool):

        self.path = path
        self.spec = spec
        self._command = command
        self._overwrite = overwrite
        self.readonly = False
        try:
            self._lock = _lock(path)
        except _Unwritable:
            # a finished store of the same sweep in a folder this user cannot write (a
            # read-only share): read without the lock, which only writers need (with
            # overwrite too: the same sweep is resumed, not computed again)
            group = self._finished(path)
            if group is None:
                raise
            self._lock, self.readonly, self.group = None, True, group
            return
        try:
            self._open(path, command, overwrite)
        except BaseException:
            self.close()
            raise

    def _finished(self, path: Path):
        """The group of ``path``, opened to read, when it is a whole store of this sweep with
        every point done; else None."""
        import zarr

        if not (path / ".zmetadata").is_file() or not self._same(path) or self._damaged(path):
            return None
        try:
            group = zarr.open_group(str(path), mode="r", zarr_format=2)
            return group if bool(np.all(group["done"][...])) else None
        except Exception:  # noqa: BLE001 - unreadable: not a store to read back
            return None

    def _open(self, path: Path, command, overwrite: bool) -> None:
        import zarr

        spec = self.spec
        for stale in path.parent.glob(f".{path.name}.*.creating"):  # a killed creation's
            shutil.rmtree(stale, ignore_errors=True)                 # (we hold the lock)
        if path.exists() and overwrite and (not self._same(path) or self._damaged(path)):
            # --overwrite replaces another sweep (or a file); the same sweep is resumed. A
            # folder of other files, or a Zarr store of another program, is the user's,
            # never deleted.
            if not self._replaceable(path):
                raise ParameterError(f"{_out(path)} is {_not_ours(path)}, and {_overwrite()} "
                                     "replaces only reut's sweep stores and files; allowed: "
                                     "a new name")
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        if path.exists():
            self._check(path)
            if not (path / ".zmetadata").is_file():
                # the same sweep, its arrays whole: its consolidated metadata made again
                try:
                    zarr.consolidate_metadata(str(path), zarr_format=2)
                except OSError as exc:
                    raise ParameterError(f"{_out(path)} cannot be written: "
                                         f"{exc.strerror or exc}; allowed: a folder this "
                                         "user can write") from None
        else:
            from .integrate import held_interrupts

            tmp = path.with_name(f".{path.name}.{os.getpid()}.creating")

            def create() -> None:
                ds = _template(spec, command, _empty_outputs(spec))
                enc = {v: {"chunks": _chunks(spec.shape)} for v in ds.data_vars}
                ds.to_zarr(tmp, mode="w", consolidated=True, zarr_format=2, encoding=enc)
                os.replace(tmp, path)

            # whole or not at all: Ctrl-C waits for it (zarr's writing tasks, cut short,
            # printed pages of asyncio's complaints at exit)
            try:
                held_interrupts(create)
            except OSError as exc:
                shutil.rmtree(tmp, ignore_errors=True)
                raise ParameterError(f"{_out(path)} cannot be written: "
                                     f"{exc.strerror or exc}; allowed: a folder this user can "
                                     "write") from None
            except BaseException:
                shutil.rmtree(tmp, ignore_errors=True)
                raise
        self.group = zarr.open_group(str(path), mode="r+", zarr_format=2)

    def _replaceable(self, path: Path) -> bool:
        """Whether ``--overwrite`` may delete ``path``: a file, an empty folder, a store a
        sweep made (its definition or its ``done`` array there, however damaged), or the
        remains of this sweep's store (its arrays' folders alone: the store removed while
        the sweep wrote into it); never a folder of other files or another program's store."""
        if not path.is_dir() or path.is_symlink():
            return True
        entries = list(path.iterdir())
        if not entries or _reut_made(path):
            return True
        try:
            attrs = json.loads((path / ".zattrs").read_text())
            if isinstance(attrs, dict) and "reut_sweep" in attrs:
                return True
        except (OSError, ValueError):
            pass
        ours = {*self.spec.outputs, "done", *self.spec.dims, *(a.name for a in self.spec.axes),
                ".zattrs", ".zgroup", ".zmetadata"}
        return all(e.name in ours for e in entries)

    def _same(self, path: Path) -> bool:
        import zarr

        try:
            group = zarr.open_group(str(path), mode="r", zarr_format=2)
            return group.attrs.get("reut_sweep") == self.spec.canonical()
        except Exception:  # noqa: BLE001 - not a store of ours
            return False

    def _check(self, path: Path) -> None:
        import zarr

        try:
            group = zarr.open_group(str(path), mode="r", zarr_format=2)
            theirs = group.attrs.get("reut_sweep")
        except Exception:  # noqa: BLE001 - any unreadable store is refused the same way
            theirs = None
        if theirs is None and _reut_made(path):
            raise ParameterError(f"{_out(path)} is a damaged sweep store (its attributes are "
                                 f"not readable); allowed: {_overwrite()} to compute it again, "
                                 f"or {_another()}")
        if theirs is None:
            if not self._replaceable(path):
                raise ParameterError(f"{_out(path)} exists and is {_not_ours(path)}; allowed: "
                                     f"a new name ({_overwrite()} replaces only reut's sweep "
                                     "stores and files)")
            raise ParameterError(f"{_out(path)} exists and is not a reut sweep store; "
                                 f"allowed: a new name, or {_overwrite()} to replace it")
        mine = self.spec.canonical()
        if theirs != mine:
            try:
                a, b = json.loads(theirs), json.loads(mine)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"{_out(path)} is a damaged sweep store (its definition, the "
                    f"attribute reut_sweep, is not readable JSON); allowed: {_another()}, or "
                    f"{_overwrite()} to replace it") from None
            raise ParameterError(
                f"{_out(path)} holds a sweep of {worded('other arguments', 'another command')} "
                f"(it differs in {_differences(a, b)}); allowed: {_again()} to resume it, "
                f"{_another()}, or {_overwrite()} to start it again")
        missing = self._damaged(path)
        if missing:
            raise ParameterError(
                f"{_out(path)} is a damaged sweep store ({', '.join(missing)} missing or "
                f"of another shape); allowed: {_overwrite()} to compute it again, or "
                f"{_another()}")

    def _damaged(self, path: Path) -> list[str]:
        """The arrays of the sweep that the store at ``path`` lacks on disk, or holds with
        another shape (the consolidated metadata still lists a deleted array)."""
        missing = []
        for name in (*self.spec.outputs, "done"):
            try:
                meta = json.loads((path / name / ".zarray").read_text())
                ok = tuple(meta["shape"]) == tuple(self.spec.shape)
            except (OSError, ValueError, KeyError, TypeError):
                ok = False
            if not ok:
                missing.append(name)
        return missing

    def close(self) -> None:
        """Release the store's lock."""
        if self._lock is not None:
            _unlock(self._lock)
            self._lock = None

    def _arrays(self) -> dict[str, np.ndarray]:
        arrays = {name: self.group[name][...] for name in (*self.spec.outputs, "done")}
        lost = _lost_results(arrays)
        if lost:  # read back as fill values: done points without their results
            raise _LostResults(f"{lost} marked done (a chunk file missing: a partial copy "
                               "of the store?)")
        return arrays

    def read(self) -> dict[str, np.ndarray]:
        """The store's arrays; a damaged one (a chunk that does not decode) is refused, or,
        with ``overwrite``, the store is made again, empty."""
        try:
            return self._arrays()
        except OSError as exc:  # unreadable (permissions, the disk): nothing is deleted
            raise ParameterError(f"{_out(self.path)} cannot be read: "
                                 f"{exc.strerror or exc}; allowed: a store this user can "
                                 "read") from None
        except MemoryError:
            raise
        except _LostResults as exc:
            what = f"the results of points are lost: {exc}"
        except Exception as exc:  # noqa: BLE001 - a chunk that does not decode (blosc, ...)
            what = "an array does not decode: " + f"{type(exc).__name__}: {exc}".splitlines()[0]
        if not self._overwrite:
            raise ParameterError(
                f"{_out(self.path)} is a damaged sweep store ({what}); allowed: "
                f"{_overwrite()} to compute it again, or {_another()}")
        shutil.rmtree(self.path)
        self._open(self.path, self._command, False)
        return self._arrays()

    def write(self, results: list[dict]) -> None:
        if not results:
            return
        if not (self.path / ".zgroup").is_file():  # zarr would make its arrays' files again
            raise ParameterError(
                f"{_out(self.path)} was removed while the sweep wrote into it (its points are "
                f"lost); allowed: {_again()} to compute them again (with {_overwrite()} if "
                "the remains of its arrays are left there)")
        idx = np.concatenate([r["index"] for r in results])
        where = np.unravel_index(idx, self.spec.shape)
        try:
            for name in self.spec.outputs:
                values = np.concatenate([r[name] for r in results])
                self.group[name].vindex[where] = values
            self.group["done"].vindex[where] = np.ones(idx.size, dtype=bool)
        except OSError as exc:  # a full disk: the points flagged done before are kept
            raise ParameterError(f"{_out(self.path)} cannot be written: "
                                 f"{exc.strerror or exc}; the points stored before are kept: "
                                 f"free some space and {_rerun()} to resume") from None


class _LostResults(Exception):
    """A store's points marked done whose results read back as fill values."""


def _lost_results(arrays: dict[str, np.ndarray]) -> str | None:
    """Which array of a store lost the results of points marked done, if one did: zarr
    reads a missing chunk file as fill values ("" for a string, -1 for a count, NaN), which
    every computed point overwrites in its outcome (never "") and, but for an invalid point,
    in its counts of steps and its final time; None if none."""
    done = arrays["done"]
    if not done.any():
        return None
    outcome = arrays["outcome"][done].astype(str)
    if np.any(outcome == ""):
        return "the outcome of a point is empty, the point"
    ran = outcome != INVALID
    for name in ("n_steps", "n_rhs", "final_time"):
        if name in arrays:
            values = arrays[name][done][ran]
            if np.any(values < 0) or np.any(~np.isfinite(values.astype(float))):
                return f"{name} of a point is not set, the point"
    return None


# -- running ------------------------------------------------------------------------------------
def _not_ours(path: Path) -> str:
    """What a folder that no sweep made is, for the messages that refuse it."""
    if (path / ".zgroup").is_file():
        return "a Zarr store that reut sweep did not make"
    return "a folder that is not a sweep store"


def _reut_made(path: Path) -> bool:
    """Whether the folder ``path`` looks made by a sweep (a Zarr group holding its ``done``
    array), whatever its attributes say."""
    return (path / ".zgroup").is_file() and (path / "done" / ".zarray").is_file()


def _lock(path: Path):
    """An exclusive lock on ``path`` (a file ``.NAME.lock`` beside it, held while the sweep
    runs and released by the system when it ends, however it ends; :func:`_unlock` removes
    it); a clear error when another sweep holds it.

    The file is removed by its holder, so a lock taken on a file that was removed meanwhile
    (another sweep ended between our open and our lock) is taken again on the new one."""
    lock = Path(os.path.abspath(path.with_name(f".{path.name}.lock")))  # the same file
    for _ in range(100):                                                  # after a chdir
        try:
            f = open(lock, "a+")  # noqa: SIM115 - held open for the sweep's lifetime
        except OSError as exc:
            raise _Unwritable(path, str(exc.strerror or exc)) from None
        try:
            import fcntl

            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # pragma: no cover - Windows: no lock
            return f
        except OSError:
            f.close()
            raise ParameterError(f"{_out(path)} is being written by another sweep now; "
                                 f"allowed: wait for it to end, or {_another('another')}") \
                from None
        try:
            if os.stat(lock).st_ino == os.fstat(f.fileno()).st_ino:
                return f
        except OSError:  # removed by the sweep that held it: take the new one
            pass
        f.close()
    raise ParameterError(  # pragma: no cover - a hundred sweeps ending one after another
        f"{_out(path)}: its lock file keeps changing; allowed: {_another('another')}")


class _Unwritable(ParameterError):
    """The lock file of the store ``path`` cannot be made: its folder is not writable
    (``reason``, the system's words)."""

    def __init__(self, path, reason: str):
        self.reason = reason
        super().__init__(f"{_out(path)} cannot be written: {reason}; allowed: a folder this "
                         "user can write")


def _unlock(f) -> None:
    """Remove the lock file of :func:`_lock` (still holding it, so that no sweep waits on a
    file that is gone) and release it."""
    try:
        os.unlink(f.name)
    except OSError:  # pragma: no cover - Windows: an open file is not removed
        pass
    f.close()


def _tasks(pending: np.ndarray, workers: int, chunk: int | None,
           balance: str = "interleave") -> list[np.ndarray]:
    """The tasks: interleaved (task ``k`` of ``T`` takes ``pending[k::T]``) or contiguous
    (``pending`` cut in ``T`` runs of neighbours, for comparison)."""
    if pending.size == 0:
        return []
    if chunk is None:
        # small enough to balance (at least 8 tasks per worker), large enough to amortise,
        # and as many for each worker: 17 interleaved tasks of like cost on 2 workers keep
        # one of them idle for the seventeenth (6 % of a sweep of 1000 points)
        chunk = int(min(64, max(1, pending.size // (8 * max(1, workers)))))
        count = math.ceil(pending.size / chunk)
        count = min(pending.size, workers * math.ceil(count / workers))
    else:
        count = max(1, math.ceil(pending.size / chunk))
    if balance == "contiguous":
        return [a for a in np.array_split(pending, count) if a.size]
    return [pending[k::count] for k in range(count)]


def _die_with_parent() -> None:  # pragma: no cover - runs in the worker processes
    """Worker initialiser: on Linux, end with the fork server, which ends with the sweep
    (:mod:`reut._forkserver`): a SIGKILL of the sweep leaves no worker computing for nobody.
    Ctrl-C is the sweep's to handle (it ends the workers itself)."""
    import signal

    from ._forkserver import die_with_parent

    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # numba's threading layer, started by a task's first numba.get_num_threads(), takes a
    # lock from the default context; the fork server's context names it in /dev/shm and has
    # the resource tracker watch it, so every worker killed on Ctrl-C "leaked" one and the
    # tracker warned on the user's terminal. A fork context's lock is unlinked at once. This
    # worker starts no process of its own, so its default start method matters to nothing else.
    import multiprocessing

    if "fork" in multiprocessing.get_all_start_methods():
        multiprocessing.set_start_method("fork", force=True)
    # what the worker inherited from the fork server (numpy, scipy, numba, reut: most of its
    # memory) is never garbage: left out of the collector's passes, those pages stay shared
    # instead of being copied on the collector's first write to them
    import gc

    gc.freeze()


_GUARD = ('the sweep is started by the script the workers import: put the call under '
          '`if __name__ == "__main__":` (multiprocessing\'s rule for scripts)')


def _refuse_in_bootstrap() -> None:
    """In a worker importing the script that started its sweep (a script whose sweep is not
    under ``if __name__ == "__main__":``, which every worker runs again): one line on stderr,
    and this worker, doomed, ends; the sweep then reports a :class:`WorkerError`. Without it,
    multiprocessing's own error and its traceback reached the terminal from every worker.
    ``_inheriting`` is the flag multiprocessing itself checks for this
    (``spawn._check_not_importing_main``)."""
    import multiprocessing

    if getattr(multiprocessing.current_process(), "_inheriting", False):
        import sys

        sys.stderr.write(f"reut: a sweep worker: {_GUARD}\n")
        sys.stderr.flush()
        os._exit(_GUARD_EXIT)


#: The exit status of a worker that :func:`_refuse_in_bootstrap` ends, by which the sweep
#: tells that cause from a kill (:func:`_worker_error`).
_GUARD_EXIT = 86


def _guard_seen(runner) -> bool:
    """Whether a worker of ``runner``'s pool ended for want of the ``__main__`` guard (the
    exit statuses its pool kept when it broke, :meth:`_Pool.__exit__`)."""
    return _GUARD_EXIT in getattr(runner, "exit_codes", ())


def _kept(flat: dict, store) -> tuple[int, str]:
    """The points finished, and where they are kept (the store's words of a failed sweep's
    message, empty without a store)."""
    done = int(np.count_nonzero(flat["done"]))
    return done, (f"; the {done} points finished are kept in {os.fspath(store)!r}: "
                  f"{_again()} resumes the sweep" if store is not None else "")


def _worker_error(spec: SweepSpec, flat: dict, store, guard: bool = False) -> WorkerError:
    """The error of a sweep whose pool broke (a worker ended abruptly); ``store`` is the Zarr
    store that holds the points finished (a NetCDF target's ``.partial.zarr``), or None;
    ``guard``: a worker ended for want of the ``__main__`` guard (:data:`_GUARD_EXIT`)."""
    done, kept = _kept(flat, store)
    if guard:
        return WorkerError(f"the sweep's worker processes could not start ({done} of "
                           f"{spec.size} points finished): {_GUARD}{kept}")
    return WorkerError(f"a worker process of the sweep ended abruptly ({done} of {spec.size} "
                       "points finished); a worker ends so when it is killed (SIGKILL, the "
                       f"out-of-memory killer) or when {_GUARD}{kept}")


def _cluster_error(spec: SweepSpec, flat: dict, store, reason: str) -> WorkerError:
    """The error of a Dask sweep whose cluster could not run a task, for ``reason``;
    ``store`` as :func:`_worker_error`'s."""
    done, kept = _kept(flat, store)
    return WorkerError(f"the Dask cluster could not run the sweep ({done} of {spec.size} "
                       f"points finished): {reason}{kept}")


def _start_fork_server(spec: SweepSpec) -> None:
    """Start the workers' fork server now (it starts on the first worker otherwise): its
    imports take about a second, which the sweep's checks of its points can run beside. A
    server started here also loads the kernel of the sweep's first point
    (:func:`reut._forkserver.warm_kernels`), so that no worker loads it again.

    The kernel is named by the first point's parameter vector and method alone, not by a
    whole :func:`_prepare` of it, which the checks of the points below run beside the
    server's start."""
    import json

    from ._forkserver import WARM_ENV
    from .integrate import get_integrator, method_name
    from .simulate import default_method
    from .system import pack

    if _fork_context().get_start_method() != "forkserver":  # pragma: no cover - Windows
        return
    from multiprocessing import forkserver

    warm = None
    try:
        st, ld, _, _ = apply(spec.structure, spec.load, spec.alpha0, spec.omega0,
                             spec.point(0))
        method = spec.settings["method"]
        warm = json.dumps({"params": [float(x) for x in pack(st, ld)],
                           "method": method_name(get_integrator(
                               default_method(ld) if method is None else method)),
                           "off_blade": bool(ld.on_blade),
                           "alpha_max": float(spec.settings["alpha_max"])})
    except ParameterError:  # the first point is out of range: the checks below say so
        pass
    with _FORK_SERVER_LOCK:  # one sweep at a time sets and restores the variable
        old = os.environ.get(WARM_ENV)
        if warm is not None:  # seen by the server only: it is started with this environment
            os.environ[WARM_ENV] = warm
        try:
            _born_deaf_to_ctrl_c(forkserver.ensure_running)
        finally:
            if old is None:
                os.environ.pop(WARM_ENV, None)
            else:
                os.environ[WARM_ENV] = old


_FORK_SERVER_LOCK = threading.Lock()


def _born_deaf_to_ctrl_c(start) -> None:
    """``start()`` (which starts the fork server and multiprocessing's resource tracker) with
    SIGINT ignored, so that they are born ignoring it: Ctrl-C reaches every process of the
    terminal's group, and one pressed while they imported their modules printed their own
    tracebacks (an ignored signal stays ignored across exec; a blocked one does not stay
    blocked, as multiprocessing's start resets the mask). SIGINT is blocked meanwhile too, so
    that one pressed then waits, pending, for this process's own handler (Linux keeps a
    blocked signal pending even while it is ignored). In the main thread only (where the
    handler can be set)."""
    mask = getattr(signal, "pthread_sigmask", None)
    if mask is None or threading.current_thread() is not threading.main_thread():
        start()  # pragma: no cover - Windows, or a sweep started from another thread
        return
    old_mask = mask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            start()
        finally:
            signal.signal(signal.SIGINT, signal.SIG_DFL if handler is None else handler)
    finally:
        mask(signal.SIG_SETMASK, old_mask)


def _executor(workers: int):
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers, mp_context=_fork_context(),
                               initializer=_die_with_parent)


def _fork_context():
    """The workers' start method, with the fork server's imports set."""
    import multiprocessing

    # not fork: the linear analysis may have started OpenMP threads here (numba's parallel
    # loops), and a forked OpenMP process aborts. The fork server starts clean, imports the
    # kernels' modules once, and forks the workers from there.
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        # and the linear analysis of the points' regimes (its imports cost each new worker,
        # of every sweep, about 0.04 s; its parallel kernels are not run here: a fork server
        # keeps no thread). Not scipy.linalg (0.4 s, on the way of the first sweep's start):
        # a two-link column's points never need it; the server imports it for a longer
        # chain's linear analysis (reut._forkserver.warm_kernels)
        ctx.set_forkserver_preload(["reut._forkserver", "reut.sweep", "reut.simulate",
                                    "reut.integrate", "reut._kernels", "reut._codegen",
                                    "reut.stability", "reut.linear_chain", "reut._quartic",
                                    "reut._sample_loops"])
    else:  # pragma: no cover - Windows
        ctx = multiprocessing.get_context("spawn")
    return ctx


def _check_settings(t_end, rtol, atol, method, max_step, max_steps, alpha_max,
                    steady_fraction, tolerance) -> dict:
    from ._checks import real
    from .integrate import get_integrator, method_name
    from .results import classification_settings

    t_end = real("t_end", t_end, "s", "positive", (1e-15, 1e15))
    from .simulate import checked_atol, checked_rtol

    rtol = checked_rtol(rtol)  # as reut.simulate says them
    atol = checked_atol(atol)
    if method is not None:
        method = method_name(get_integrator(method))
    max_step = real("max_step", max_step, "s", "positive") if max_step != math.inf else None
    if (isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer)
            or not 1 <= max_steps <= 10**12):
        raise ParameterError(f"max_steps = {max_steps!r}; allowed: an integer from 1 to 1e12")
    alpha_max = real("alpha_max", alpha_max, "rad", "positive")
    steady_fraction, tolerance, _ = classification_settings(steady_fraction, tolerance)
    return {"t_end": t_end, "rtol": rtol, "atol": atol, "method": method,
            "max_step": max_step,  # None: no limit (JSON has no infinity)
            "max_steps": int(max_steps), "alpha_max": alpha_max,
            "steady_fraction": steady_fraction, "tolerance": tolerance}


def sweep(structure, load, alpha0=None, omega0=None, *, grid=None, sample=None,
          samples: int | None = None, seed: int | None = None, outputs=None,
          t_end: float = 10.0, rtol: float = 1e-8, atol: float = 1e-10, method=None,
          max_step: float = math.inf, max_steps: int = 100_000_000,
          alpha_max: float = math.pi, steady_fraction: float = 0.25, tolerance: float = 0.05,
          workers: int | None = None, client=None, store=None, overwrite: bool = False,
          chunk: int | None = None, balance: str = "interleave", follow: str | None = None,
          progress: bool | None = None, command: str | None = None):
    """Simulate the structure at every point of a grid or a random sample of parameters.

    Parameters
    ----------
    structure : Column or Chain
        The structure; the parameters not swept keep its values.
    load : Load or FrictionReut
        The load; ``P0``, ``R`` and ``law`` can be swept.
    alpha0 : sequence of float, optional
        Initial rotations [rad], one per link; an entry may be None where an axis
        ``alphaI_0`` gives it. Required unless axes give every rotation.
    omega0 : sequence of float, optional
        Initial angular velocities [rad/s]; default at rest.
    grid : dict or sequence of str, optional
        Grid axes: ``{"P0": numpy.linspace(1, 40, 100), "c": "log:1e-4:1e-1:20"}`` or
        ``["P0=1:40:100", "law=martins,coulomb"]`` (:func:`parse_grid`); each is a dimension
        of the result, in this order.
    sample : dict or sequence of str, optional
        Sampled parameters: ``{"mu_d": ("normal", 0.71, 0.15)}`` or
        ``["mu=normal:0.71:0.15"]`` (:func:`parse_sample`); they share the last dimension,
        ``sample``, of ``samples`` draws from ``numpy.random.default_rng(seed)``.
    samples, seed : int, optional
        Number of draws (1 to 1e7) and the seed (>= 0); required with ``sample``.
    outputs : sequence of str, optional
        The outputs (:func:`outputs_for`); default :data:`DEFAULT_OUTPUTS` (for N links,
        one amplitude and final state per link).
    t_end, rtol, atol, method, max_step, max_steps, alpha_max, steady_fraction, tolerance
        As :func:`reut.simulate`, for every point.
    workers : int, optional
        Worker processes; default the machine's cores (1 runs in this process).
    client : distributed.Client, optional
        Run the tasks on this Dask cluster instead (``workers`` is then unused).
    store : str or Path, optional
        ``"NAME.zarr"``: a Zarr store written as points finish, resumed when it exists and
        holds the same sweep; ``"NAME.nc"``: a NetCDF file written at the end (resumable
        through ``NAME.nc.partial.zarr`` meanwhile). Default: in memory only.
    overwrite : bool, optional
        Replace a store of another sweep instead of refusing it. Default False.
    chunk : int, optional
        Points per task; default about an eighth of each worker's share, at most 64.
    balance : str, optional
        ``"interleave"`` (default: each task takes points spread over the whole sweep, so
        that tasks cost alike) or ``"contiguous"`` (neighbouring points together; for
        comparison, see ``benchmarks/bench_sweep.py``).
    follow : str, optional
        ``"up"``, ``"down"`` or ``"both"``: with one grid axis, run its values in increasing
        (decreasing) order, each run from the previous run's final state, for branches of
        cycles and their hysteresis; the result gains a first dimension ``direction``. After
        an outcome of :data:`RESTART` the next run starts from ``alpha0``, ``omega0`` again.
        The directions run side by side. Default: every point from ``alpha0``, ``omega0``.
    progress : bool, optional
        Show a progress bar (tqdm) on stderr; default when stderr is a terminal.
    command : str, optional
        The command line, kept in the dataset's attributes.

    Returns
    -------
    xarray.Dataset
        One variable per output over the swept dimensions (units and long names in their
        attributes), the swept parameters as coordinates, and in the attributes the fixed
        parameters, the settings, the ``reut`` version and the command. Points out of range
        have the outcome ``invalid`` (the first messages in the attribute ``invalid``).

    Raises
    ------
    ParameterError
        On an unknown parameter or output, a bad axis, a store of another sweep, or a bad
        setting.
    """
    return _sweep(**locals())[0]


def _sweep(structure, load, alpha0=None, omega0=None, *, grid=None, sample=None,
           samples: int | None = None, seed: int | None = None, outputs=None,
           t_end: float = 10.0, rtol: float = 1e-8, atol: float = 1e-10, method=None,
           max_step: float = math.inf, max_steps: int = 100_000_000,
           alpha_max: float = math.pi, steady_fraction: float = 0.25, tolerance: float = 0.05,
           workers: int | None = None, client=None, store=None, overwrite: bool = False,
           chunk: int | None = None, balance: str = "interleave", follow: str | None = None,
           progress: bool | None = None, command: str | None = None):
    """:func:`sweep`, and the number of points computed by this call (the others were in
    the store)."""
    from ._checks import real
    from .system import _check_load, as_chain

    as_chain(structure)  # a structure or a clear error
    _check_load(load)
    names = parameter_names(structure, load)
    links = _links(structure)
    if progress is not None and not isinstance(progress, bool):
        raise ParameterError(f"progress = {progress!r}; allowed: None, True or False")
    if store is not None and not isinstance(store, str | os.PathLike):
        raise ParameterError(f"store = {store!r} is not a file name; allowed: 'NAME.zarr' or "
                             "'NAME.nc' (a str or a pathlib.Path)")
    axes = _grid_axes(grid) + _sample_axes(sample, samples, seed)
    if not axes:
        raise ParameterError(worded(
            f"a sweep needs at least one axis (grid = {_brief(grid)}, sample = "
            f"{_brief(sample)}); allowed: grid=... or sample=... (e.g. grid=['P0=1:40:100'])",
            "a sweep needs at least one axis; allowed: --grid NAME=... or --sample NAME=... "
            "(e.g. --grid P0=1:40:100)"))
    seen = set()
    check_names([(a.name, a.spec) for a in axes], names)
    for a in axes:
        if a.name in seen:
            raise ParameterError(f"{a.name} is swept twice; allowed: one axis per parameter")
        if a.name == "law" and a.kind == "sample":
            raise ParameterError("law cannot be sampled; allowed: "
                                 + worded("a grid axis, e.g. grid=['law=martins,coulomb']",
                                          "--grid law=martins,coulomb"))
        seen.add(a.name)
    if {"P0", "R"} <= seen:
        raise ParameterError("P0 and R are both swept; allowed: one of them (P0 = mu_d R)")
    for alias, parts in AXIS_ALIASES.items():
        both = sorted(n for n in seen if re.fullmatch(parts, n))
        if alias in seen and both:
            raise ParameterError(f"{alias} and {both[0]} are both swept, and {alias} sets "
                                 f"{both[0]} too; allowed: one of them")
    from .friction import unused_parameters

    unused = unused_parameters(load.name, run_laws(axes, load))
    for a in axes:  # an axis along which every point would be the same run
        if a.name in unused:
            raise ParameterError(f"{a.spec}: {a.name} cannot change any point: it is "
                                 f"{unused[a.name]}; allowed: an axis of a parameter these "
                                 "runs use")
    if alpha0 is not None and (isinstance(alpha0, str | bytes) or
                               not hasattr(alpha0, "__len__")):
        raise ParameterError(f"alpha0 = {alpha0!r} is not a sequence; allowed: one rotation "
                             f"[rad] per link ({links}), None where an axis gives it")
    if omega0 is not None and (isinstance(omega0, str | bytes) or
                               not hasattr(omega0, "__len__")):
        raise ParameterError(f"omega0 = {omega0!r} is not a sequence; allowed: one angular "
                             f"velocity [rad/s] per link ({links})")
    if alpha0 is None:
        alpha0 = (None,) * links
    alpha0 = tuple(alpha0)
    omega0 = (0.0,) * links if omega0 is None else tuple(omega0)
    for what, vals, stem, unit in (("alpha0", alpha0, "alpha", "rad"),
                                   ("omega0", omega0, "omega", "rad/s")):
        if len(vals) != links:
            raise ParameterError(f"{what} has {len(vals)} values; allowed: {links}, one per "
                                 f"link [{unit}]")
        for i, v in enumerate(vals):
            if v is None and f"{stem}{i + 1}_0" not in seen:
                raise ParameterError(f"{what}[{i}] is not given and no axis {stem}{i + 1}_0 "
                                     f"sweeps it; allowed: a value [{unit}] or an axis")
    alpha0 = tuple(None if v is None else real("alpha0", v, "rad") for v in alpha0)
    omega0 = tuple(None if v is None else real("omega0", v, "rad/s") for v in omega0)
    settings = _check_settings(t_end, rtol, atol, method, max_step, max_steps, alpha_max,
                               steady_fraction, tolerance)
    if settings["method"] is None and "law" not in seen:  # the points' method, as recorded
        from .integrate import get_integrator, method_name
        from .simulate import default_method

        settings["method"] = method_name(get_integrator(default_method(load)))
    kinds = outputs_for(links)
    if outputs is None:
        outputs = tuple(k for k in kinds if k not in ("flutter_load", "divergence_load"))
    else:
        if not isinstance(outputs, str) and not (hasattr(outputs, "__iter__")
                                                 and not isinstance(outputs, dict | bytes)):
            raise ParameterError(f"outputs = {outputs!r}; allowed: output names, e.g. "
                                 "['outcome', 'amplitude_alpha1']")
        outputs = tuple(outputs) if not isinstance(outputs, str) else (outputs,)
        if not outputs:
            raise ParameterError(f"outputs = {_brief(outputs)} is empty; allowed: at least one "
                                 f"output name, e.g. ['amplitude_alpha1'], of: "
                                 f"{', '.join(kinds)}")
        bad = [o for o in outputs if not isinstance(o, str) or o not in kinds]
        if bad:
            raise ParameterError(f"unknown output {_brief(bad[0])}; allowed: "
                                 f"{', '.join(kinds)}")
        if len(set(outputs)) != len(outputs):
            twice = next(o for o in outputs if outputs.count(o) > 1)
            raise ParameterError(f"output {twice!r} is asked for twice; allowed: each once")
        if "outcome" not in outputs:
            outputs = ("outcome", *outputs)
        if "regime" not in outputs and {"flutter_load", "divergence_load"} & set(outputs):
            # the regime says where a critical load's analysis failed ("failed"): else its NaN
            # would read as "none up to there"
            outputs = (outputs[0], "regime", *outputs[1:])
    if workers is None:
        workers = os.cpu_count() or 1
    if (isinstance(workers, bool) or not isinstance(workers, int | np.integer)
            or not 1 <= workers <= MAX_WORKERS):
        raise ParameterError(f"workers = {workers!r}; allowed: an integer from 1 to "
                             f"{MAX_WORKERS} (worker processes)")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int | np.integer)
                              or chunk < 1):
        raise ParameterError(f"chunk = {chunk!r}; allowed: an integer >= 1 (points per task)")
    if balance not in ("interleave", "contiguous"):
        raise ParameterError(f"balance = {balance!r}; allowed: 'interleave' or 'contiguous'")
    if follow is not None:
        axes, outputs = _followed(axes, follow, outputs, links)
    spec = SweepSpec(structure, load, alpha0, omega0, tuple(axes), settings, outputs)
    if client is not None and not all(hasattr(client, a) for a in ("submit", "scatter",
                                                                    "cancel")):
        raise ParameterError(f"client = {client!r} is not a Dask client; allowed: None, or a "
                             "distributed.Client connected to a scheduler")
    if not isinstance(overwrite, bool | np.bool_):
        raise ParameterError(f"overwrite = {overwrite!r} is not a bool; allowed: True or False")
    if command is not None and not isinstance(command, str):
        raise ParameterError(f"command = {_brief(command)} is not a str; allowed: None, or the "
                             "command line to record in the dataset's attributes")
    if client is None and workers > 1 and spec.size > 1:
        _refuse_in_bootstrap()
        _start_fork_server(spec)  # its imports overlap with the checks of every point below
    _check_axes(spec)
    return _run(spec, workers=int(workers), client=client, store=store, overwrite=overwrite,
                chunk=chunk, balance=balance, progress=progress, command=command)


def run_laws(axes, load) -> tuple:
    """The friction laws of a sweep's runs: the law axis's values, else the load's own
    (None for an ideal load)."""
    law_axis = next((a for a in axes if a.name == "law"), None)
    return law_axis.values if law_axis is not None else (getattr(load, "law", None),)


def _followed(axes: list[Axis], follow, outputs, links: int):
    """The axes and outputs of a followed sweep (``follow=``), checked."""
    if follow not in ("up", "down", "both"):
        raise ParameterError(f"follow = {follow!r}; allowed: up, down or both")
    named = worded(f"follow = {follow!r}", f"--follow {follow}")
    if len(axes) != 1 or axes[0].kind != "grid":
        raise ParameterError(f"{named} follows one grid axis; allowed: exactly one "
                             + worded("grid axis and no sample", "--grid and no --sample")
                             + f" (given: {', '.join(a.spec for a in axes)})")
    axis = axes[0]
    if axis.name == "law" or _STATE.match(axis.name):
        raise ParameterError(f"{named}: {axis.name} cannot be followed (each run "
                             "starts from the previous final state); allowed: a parameter of "
                             "the structure or the load")
    ordered = Axis(axis.name, tuple(sorted(axis.values)), "grid", axis.spec)
    dirs = ("up", "down") if follow == "both" else (follow,)
    direction = Axis("direction", dirs, "direction", f"follow={follow}")
    need = [f"final_alpha{i + 1}" for i in range(links)] + \
        [f"final_omega{i + 1}" for i in range(links)]
    outputs = tuple(outputs) + tuple(k for k in need if k not in outputs)
    return [direction, ordered], outputs


#: Most grid values of one axis that are each checked up front (a longer axis: this many
#: values spread over it, its ends among them, and its smallest, largest and smallest in
#: magnitude; about 0.1 ms each). A value out of range among the others is an invalid point,
#: with its reason.
CHECKED_VALUES = 200
#: Most draws of a sample (without grid axes) judged up front, spread over it, until one is
#: in range (the first usually is).
CHECKED_DRAWS = 2000
#: Most points of one sweep.
MAX_POINTS = 10_000_000
#: Most worker processes of one sweep.
MAX_WORKERS = 256


def _grid_value(axis: Axis, v) -> str:
    """One value of a grid axis in a message: the axis as given, then the value, ``--grid
    P0=-10:10:3, its value P0=-10`` (the axis alone where it was given as a long list)."""
    value = f"{axis.name}={v if isinstance(v, str) else f'{v:g}'}"
    given = axis.spec if len(axis.spec) <= 60 else None
    if given is None or given == value:
        return worded(f"grid value {value}", f"--grid {value}")
    return worded(f"grid value {value} (of {given!r})", f"--grid {given}, its value {value}")


def _check_axes(spec: SweepSpec) -> None:
    """Refuse up front what is wrong for every point: a setting (no friction rig for a chain,
    a method the law refuses, ...) on the sweep's first grid point, and each grid value of a
    parameter alone on it (a value out of its range). The initial state is the straight one
    there, so that only the parameters are judged: combinations, initial states and random
    draws are checked point by point, and a point out of range is ``invalid``; but a grid
    rotation at ``alpha_max`` alone, and a sample (with no grid axis) none of whose draws is
    in range, are refused (no point could run). About 0.1 ms a value judged.
    """

    if spec.size > MAX_POINTS:
        raise ParameterError(f"the sweep has {spec.size:.3g} points; allowed: at most "
                             f"{MAX_POINTS:.0e} (fewer grid values or draws)")
    base = {a.name: a.values[0] for a in spec.grid_axes if a.kind == "grid"}
    a0 = tuple(0.0 if x is None else 0.0 * x for x in spec.alpha0)
    w0 = tuple(0.0 for _ in spec.omega0)

    def check(vals, what):
        vals = {k: v for k, v in vals.items() if not _STATE.match(k)}
        try:
            st, ld, _, _ = apply(spec.structure, spec.load, a0, w0, vals)
            _prepare(spec, st, ld, a0, w0)
        except ParameterError as exc:
            hint = ""
            if ("mu_s" in vals or "mu_d" in vals) and "below mu_d" in str(exc):
                hint = ("; or the axis mu, which sets mu_s = mu_d together (for a law that "
                        "does not tell them apart, martins or tanh)")
            raise ParameterError(f"{what}: {exc}{hint}") from None

    try:
        check(base, "at the sweep's first point")
    except ParameterError as first:
        # the axis whose first value alone is out of range, named as its other values would
        # be (review: a bad first value lost the axis's name); else the message of the
        # settings (wrong without any axis) or of the combination
        try:
            check({}, "")
        except ParameterError:
            raise first from None
        for a in spec.grid_axes:
            if a.kind == "grid" and a.name in base and not _STATE.match(a.name):
                check({a.name: a.values[0]}, _grid_value(a, a.values[0]))
        raise first from None
    alpha_max = spec.settings["alpha_max"]
    swept = {a.name for a in (*spec.grid_axes, *spec.sample_axes)}
    for i, x in enumerate(spec.alpha0):  # a fixed rotation out of range: every point is
        if x is not None and f"alpha{i + 1}_0" not in swept and not abs(x) < alpha_max:
            raise ParameterError(f"alpha0[{i}] = {x!r} rad reaches alpha_max = {alpha_max:g} "
                                 "rad at every point of the sweep; allowed: |alpha| < alpha_max")
    def state_check(name, v, what):  # an initial rotation beyond alpha_max on its own
        if name.startswith("alpha") and not abs(v) < alpha_max:
            raise ParameterError(f"{what}: {name} = {v:g} rad reaches alpha_max = "
                                 f"{alpha_max:g} rad; allowed: |alpha| < alpha_max")

    def thinned(values):
        if len(values) > CHECKED_DRAWS:
            idx = np.unique(np.linspace(0, len(values) - 1, CHECKED_DRAWS).astype(int))
            values = [values[i] for i in idx]
        return values

    def judged(values):
        """A long axis's values judged: a spread, its ends among them, and its smallest,
        largest and smallest in magnitude: a parameter's range (a sign, a magnitude from
        1e-15 to 1e15, a bound set by another parameter) is broken at one of those first
        (v_p's "nonzero" in the middle of an axis across 0; review of the sweeps)."""
        if len(values) <= CHECKED_VALUES:
            return values
        idx = np.linspace(0, len(values) - 1, CHECKED_VALUES).astype(int)
        try:
            arr = np.asarray(values, dtype=float)
            idx = np.append(idx, [np.argmin(arr), np.argmax(arr), np.argmin(np.abs(arr))])
        except (TypeError, ValueError):  # not numbers (a law axis): every value
            return values
        return [values[i] for i in np.unique(idx)]

    for a in spec.grid_axes:
        if a.kind == "direction":
            continue
        state = _STATE.match(a.name)
        for v in (a.values if state else judged(a.values)):
            what = _grid_value(a, v)
            if state:
                state_check(a.name, v, what)
            else:
                check({**base, a.name: v}, what)
    samples = spec.sample_axes
    if samples and not spec.grid_axes:  # the points are the draws: refused when none can run
        size = len(samples[0].values)
        draws = thinned(range(size))
        first = None
        for k in draws:
            try:
                vals = dict(base)
                for a in samples:  # the k-th draw of every sampled parameter together
                    if _STATE.match(a.name):
                        state_check(a.name, a.values[k], "")
                    else:
                        vals[a.name] = a.values[k]
                check(vals, "")
                break
            except ParameterError as exc:
                first = first or str(exc).removeprefix(": ")
        else:
            what = ("every draw is" if len(draws) == size else
                    f"the {len(draws)} draws checked (spread evenly over the {size}) are all")
            given = worded(f"sample = {[a.spec for a in samples]!r}",
                           " ".join("--sample " + a.spec for a in samples))
            raise ParameterError(f"{given}: {what} out of range (the first: {first})")


def _run(spec: SweepSpec, *, workers, client, store, overwrite, chunk, balance, progress,
         command):
    target = None
    if store is not None:
        if not os.fspath(store):
            raise ParameterError(f"{_out('')} is an empty name; allowed: NAME.zarr (a "
                                 "resumable Zarr store) or NAME.nc (NetCDF, written at the end)")
        check_printable(os.fspath(store), worded("store", "--out"))
        target = Path(os.fspath(store))
        suffix = target.suffix.lower()
        if suffix not in (".zarr", ".nc"):
            raise ParameterError(f"{_out(target)}: allowed suffixes .zarr (a resumable "
                                 "Zarr store) and .nc (NetCDF, written at the end)")
        folder = target.parent if str(target.parent) else Path(".")
        if not folder.is_dir():
            raise ParameterError(f"{_out(target)}: {str(folder)!r} "
                                 + ("is a file, not a folder" if folder.exists() else
                                    "does not exist") + "; allowed: a name in an existing folder")
        if suffix == ".nc":
            if os.fspath(store).endswith(("/", os.sep)):  # Path would drop the separator
                raise ParameterError(f"{_out(os.fspath(store))} ends in a separator, the name "
                                     "of a folder; allowed: a file name NAME.nc")
            if target.is_dir():
                raise ParameterError(f"{_out(target)} is a folder; allowed: a file name")
            if target.exists():
                # the same sweep finished: its file, even with overwrite (as a store of the
                # same sweep is resumed)
                done = _finished_sweep_file(target, spec, overwrite)
                if done is not None:
                    return done, 0
        elif target.exists() and not target.is_dir() and not overwrite:
            raise ParameterError(f"{_out(target)} is a file, not a Zarr store; allowed: "
                                 f"a new name, or {_overwrite()} to replace it")
    zpath = None if target is None else (
        target if target.suffix.lower() == ".zarr" else
        target.with_name(target.name + ".partial.zarr"))
    if zpath is not None and zpath.is_symlink():
        # a link to a store: the store it names (a link cannot be replaced as a store is)
        zpath = Path(os.path.realpath(zpath))
    try:
        st = _Store(zpath, spec, command, overwrite) if zpath is not None else None
    except _Unwritable as exc:
        if zpath == target:
            raise
        # a NetCDF target is computed into a store beside it: the message names the target
        # the user gave (review: it named NAME.nc.partial.zarr alone)
        raise ParameterError(f"{_out(target)} cannot be written (nor {zpath.name}, the store "
                             f"the sweep fills beside it first): {exc.reason}; allowed: a "
                             "folder this user can write") from None
    tmpl = None
    if st is not None:
        values = st.read()
    else:  # the Dataset around them is built beside the runs (xarray's import: a second)
        values = _empty_outputs(spec)
        tmpl = _Beside(_template, spec, command, values)
    flat = {k: v.reshape(-1) for k, v in values.items()}
    if spec.followed:
        _prefixes(spec, flat)
    pending = np.flatnonzero(~flat["done"])
    bar = _progress(spec.size, spec.size - pending.size, progress)
    buffered: list[dict] = []
    last = time.monotonic()
    cost = [FLUSH_SECONDS / 10]  # the last write's duration [s]

    def take(res: dict) -> None:
        nonlocal last
        idx = res["index"]
        for name in spec.outputs:
            flat[name][idx] = res[name]
        flat["done"][idx] = True
        buffered.append(res)
        if bar is not None:
            bar.update(idx.size)
        # write at least every FLUSH_SECONDS, and as often as costs under a tenth of the time
        if st is not None and time.monotonic() - last >= min(FLUSH_SECONDS, 10 * cost[0]):
            w0 = time.monotonic()
            st.write(buffered)
            buffered.clear()
            last = time.monotonic()
            cost[0] = last - w0

    size = workers if client is None else _cluster_size(client)
    tasks = [] if spec.followed else _tasks(pending, size, chunk, balance)
    count = len(spec.grid_axes[0].values) if spec.followed else len(tasks)
    finished = False
    runner = None
    try:
        try:
            with _runner(spec, workers, client, count) as runner:
                if spec.followed:
                    _follow(spec, flat, runner, take, chunk)
                else:
                    futures = {runner.submit(run_points, t) for t in tasks}
                    while futures:
                        done, futures = runner.wait(futures)
                        for f in done:
                            take(f.result())
        except BrokenProcessPool:
            raise _worker_error(spec, flat, zpath, _guard_seen(runner)) from None
        except _ClusterLost as exc:
            raise _cluster_error(spec, flat, zpath, exc.reason) from None
        finished = True
    finally:
        if st is not None:
            try:
                st.write(buffered)
                buffered.clear()
            finally:
                if not finished:  # else held until the store's last write below
                    st.close()
        if bar is not None:
            bar.close()
    if tmpl is not None:
        tmpl = tmpl.result()
    try:
        return _finish(spec, st, tmpl, zpath, target, flat), int(pending.size)
    finally:
        if st is not None:
            st.close()


def _finish(spec: SweepSpec, st, tmpl, zpath, target, flat):
    """The finished sweep's Dataset (and its NetCDF file), the store still locked."""
    import xarray as xr

    # chunks=None: numpy arrays at once, no dask chunk manager (its set-up, distributed
    # included, took a second or two of every stored sweep)
    ds = tmpl if st is None else xr.open_zarr(str(zpath), consolidated=True, chunks=None)
    ds = ds.load()
    for name in spec.outputs:  # in place (no store: the Dataset's own arrays already)
        values = ds[name].variable.data
        if not np.shares_memory(values, flat[name]):
            values[...] = flat[name].reshape(spec.shape)
    # the outputs in their order (a Zarr store lists its arrays by name): whatever the target
    ds = ds.drop_vars("done")[list(spec.outputs)]
    if st is not None:
        ds.attrs["command"] = st.group.attrs.get("command", ds.attrs.get("command"))
    notes = {"linear_failed": _linear_note(flat.get("regime")),
             "invalid": _invalid_note(spec, flat.get("outcome"))}
    changed = False
    for key, note in notes.items():  # on the dataset, and in the store that keeps it
        if note:
            ds.attrs[key] = note
            if st is not None and not st.readonly and st.group.attrs.get(key) != note:
                st.group.attrs[key] = note
                changed = True
    if changed:
        import zarr

        zarr.consolidate_metadata(str(zpath), zarr_format=2)
    if target is not None and target.suffix.lower() == ".nc":
        _write_netcdf(ds, target)
        shutil.rmtree(zpath, ignore_errors=True)
    return ds


def _prepare(spec: SweepSpec, structure, load, alpha0, omega0):
    """:func:`reut.simulate.prepare` with the sweep's settings (one place for every caller)."""
    from .simulate import prepare

    s = spec.settings
    return prepare(structure, load, alpha0, omega0, s["t_end"], None, s["rtol"], s["atol"],
                   method=s["method"],
                   max_step=math.inf if s["max_step"] is None else s["max_step"],
                   max_steps=s["max_steps"], alpha_max=s["alpha_max"],
                   steady_fraction=s["steady_fraction"], tolerance=s["tolerance"])


def _linear_note(regime) -> str | None:
    """How many points' linear analysis failed (their regime :data:`LINEAR_FAILED`)."""
    if regime is None:
        return None
    failed = int(np.count_nonzero(regime == LINEAR_FAILED))
    if not failed:
        return None
    return (f"{failed} of {regime.size} points: the linear analysis failed there (damping too "
            "light for the regime rule, or beyond double precision: parameters too far apart "
            "in scale; reut critical says which for such a point); their regime is 'failed' "
            "and their critical loads NaN")


def _invalid_note(spec: SweepSpec, outcome) -> str | None:
    """How many points are out of range, and why for the first three (recomputed from the
    points, so that a resumed sweep says the same)."""
    if outcome is None:
        return None
    bad = np.flatnonzero(outcome == INVALID)
    if bad.size == 0:
        return None
    why = []
    for i in bad[:3]:
        try:
            st, ld, a0, w0 = apply(spec.structure, spec.load, spec.alpha0, spec.omega0,
                                   spec.point(i))
            from .simulate import _check_start

            _check_start(_prepare(spec, st, ld, a0, w0))  # refused after its first step
            why.append(f"point {spec.point(i)}: out of range")
        except ParameterError as exc:
            why.append(f"point {spec.point(i)}: {exc}")
    return f"{bad.size} of {outcome.size} points out of range; " + "; ".join(why)


def _finished_sweep_file(target: Path, spec: SweepSpec, overwrite: bool):
    """The dataset of a complete NetCDF sweep file of the same sweep; another's is refused,
    or with ``overwrite`` None (it is replaced)."""
    import xarray as xr

    try:
        with xr.open_dataset(target) as ds:
            theirs = ds.attrs.get("reut_sweep")
            loaded = ds.load()
    except Exception:  # noqa: BLE001 - any unreadable file is refused the same way
        theirs = None
    mine = spec.canonical()
    if overwrite and theirs != mine:
        return None
    if theirs is None:
        raise ParameterError(f"{_out(target)} exists and is not a reut sweep file; "
                             f"allowed: a new name, or {_overwrite()} to replace it")
    if theirs != mine:
        try:
            where = f" (it differs in {_differences(json.loads(theirs), json.loads(mine))})"
        except (TypeError, ValueError):
            where = " (its definition, the attribute reut_sweep, is not readable JSON)"
        raise ParameterError(f"{_out(target)} holds a sweep of "
                             f"{worded('other arguments', 'another command')}{where}; allowed: "
                             f"{_another()}, or {_overwrite()} to replace it")
    # scipy's NetCDF lists the string variables first: the outputs in their order
    return loaded[[v for v in spec.outputs if v in loaded.data_vars]]


def _write_netcdf(ds, target: Path) -> None:
    """NetCDF (scipy's writer: NetCDF 3, no extra library), through a temporary file."""
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        enc = {}
        out = ds.copy()
        for name in out.data_vars:  # NetCDF 3 has no 64-bit integers
            if out[name].dtype == np.int64:
                big = int(np.max(np.abs(out[name].values), initial=0)) >= 2**31
                out[name] = out[name].astype(float if big else np.int32)
        out.to_netcdf(tmp, engine="scipy", encoding=enc)
        os.replace(tmp, target)
    except OSError as exc:  # a full disk: every point is kept in the partial store
        raise ParameterError(f"{_out(target)} cannot be written: {exc.strerror or exc}; "
                             "the points computed are kept beside it (.partial.zarr): free "
                             f"some space and {_rerun()}") from None
    finally:
        if tmp.exists():
            tmp.unlink()


def _progress(total: int, done: int, progress: bool | None):
    if progress is False:
        return None
    import sys

    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="point", file=sys.stderr, smoothing=0.1,
                disable=None if progress is None else False, dynamic_ncols=True)


class _Inline:
    """Tasks run here, one after the other (one worker, or a single task)."""

    def __init__(self, spec):
        self.spec = spec
        self.queue: list = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def submit(self, fn, *args):
        from concurrent.futures import Future

        fut = Future()
        self.queue.append((fut, fn, args))  # run when waited for: one task, then its results
        return fut                           # are taken (stored) before the next one runs

    def wait(self, futures):
        fut, fn, args = self.queue.pop(0)
        fut.set_result(fn(self.spec, *args))
        return {fut}, set(futures) - {fut}


class _Pool(_Inline):
    """Tasks on worker processes (:func:`_executor`)."""

    def __init__(self, spec, workers: int):
        super().__init__(spec)
        self.pool = _executor(workers)
        self.futures: set = set()
        self._starting = True

    def __exit__(self, kind, value, tb):
        # the pending futures are cancelled by the pool's own thread (shutdown's
        # cancel_futures), not here: one cancelled here while that thread finds the pool
        # broken (the workers killed below) made it raise InvalidStateError on the user's
        # terminal (CPython 3.11's terminate_broken sets an exception on every pending
        # future; gh-107219, fixed in 3.12)
        if kind is not None:
            # interrupted (Ctrl-C, SIGTERM) or failed: the tasks running are lost anyway (a
            # resumed sweep computes them again), and a worker stopped in the middle of
            # reading the task queue would leave its lock held and the others waiting on it
            # for ever: end the workers instead of waiting for them. Their exit statuses are
            # kept (one of _GUARD_EXIT says why the pool broke), read once each has ended:
            # the fork server reports a worker's status when it has reaped it, and a status
            # read before that was None (the guard's message then lost, now and then)
            procs = list((getattr(self.pool, "_processes", None) or {}).values())
            for proc in procs:
                proc.kill()
            for proc in procs:
                proc.join(timeout=5)
            self.exit_codes = tuple(proc.exitcode for proc in procs)
            self.pool.shutdown(wait=False, cancel_futures=True)
            return False
        self.pool.shutdown(wait=True, cancel_futures=True)
        return False

    def submit(self, fn, *args):
        if self._starting:
            # the first task starts the workers, forked by the fork server (a second or two):
            # whole, Ctrl-C waiting for it, as a worker forked while this process ended on
            # Ctrl-C printed its traceback (its semaphores were gone)
            from .integrate import held_interrupts

            self._starting = False
            fut = held_interrupts(self.pool.submit, fn, self.spec, *args)
        else:
            fut = self.pool.submit(fn, self.spec, *args)
        self.futures.add(fut)
        return fut

    def wait(self, futures):
        from concurrent.futures import FIRST_COMPLETED, wait

        done, rest = wait(futures, return_when=FIRST_COMPLETED)
        self.futures -= done
        return done, rest


#: The axes that set several parameters at once, and the names (a pattern) of those they
#: set: ``k`` both hinges' stiffnesses (every hinge's of a chain), ``c`` their viscosities,
#: ``mu`` both friction coefficients.
AXIS_ALIASES = {"k": r"k\d+", "c": r"c\d+", "mu": r"mu_[sd]"}

#: Most times one task of a Dask sweep is sent again after the cluster cancelled it (every
#: worker that held the sweep's definition lost; a worker lost while it ran the task is
#: distributed's own ``retries``).
RESUBMITS = 3
#: Longest wait for a worker of a Dask cluster that has lost all of them [s].
WORKER_WAIT = 30.0


class _ClusterLost(Exception):
    """A task of a Dask sweep that the cluster could not run, for ``reason``: turned into
    a :class:`WorkerError` that says which points are kept (:func:`_cluster_error`)."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


class _Dask(_Inline):
    """Tasks on a Dask cluster; the sweep's definition scattered to every worker once, a task
    lost with its worker run again elsewhere (``retries``), and the definition scattered
    again where every worker that held it is lost.

    Losing them cancels every task that needs the definition ("already forgotten", in
    distributed's words): scattered data has no recipe to compute again. Such a task is sent
    again, with the definition scattered anew, up to :data:`RESUBMITS` times (a sweep in a
    test whose two workers were starved of CPU failed so, once). What the caller waits on is
    a future of this runner's own, set from the task that finally ran; a task the cluster
    could not run (killed its workers more often than distributed allows, cancelled again and
    again, no worker left) raises :class:`_ClusterLost`."""

    def __init__(self, spec, client):
        super().__init__(spec)
        self.client = client
        if not client.nthreads():  # scatter would wait, then fail inside distributed
            raise ParameterError(f"client = {client!r} has no workers, so no point could "
                                 "run; allowed: a Client of a cluster with at least one worker")
        self.remote = client.scatter(spec, broadcast=True, hash=False)
        self.futures: dict = {}  # distributed's future -> (ours, fn, args, times sent again)
        self.queue = None

    def __exit__(self, *exc):
        if self.futures:
            self.client.cancel(list(self.futures))
        return False

    def submit(self, fn, *args):
        from concurrent.futures import Future

        ours = Future()
        self._send(ours, fn, args, 0)
        return ours

    def _send(self, ours, fn, args, again: int) -> None:
        from distributed import as_completed

        fut = self.client.submit(fn, self.remote, *args, pure=False, retries=3)
        self.futures[fut] = (ours, fn, args, again)
        if self.queue is None:  # one iterator over every task (distributed's own wait()
            self.queue = as_completed([fut], loop=self.client.loop)  # needs a default client)
        else:
            self.queue.add(fut)

    def _scatter_again(self) -> None:
        """The sweep's definition on the cluster again, once a worker is there to hold it."""
        if self.remote.status == "finished":  # still held: the task was cancelled otherwise
            return
        try:
            self.client.wait_for_workers(1, timeout=WORKER_WAIT)
        except TimeoutError:
            raise _ClusterLost(f"the cluster has had no worker for {WORKER_WAIT:g} s") from None
        self.remote = self.client.scatter(self.spec, broadcast=True, hash=False)

    def wait(self, futures):
        from concurrent.futures import CancelledError

        from distributed import KilledWorker

        while True:
            done = next(self.queue)
            ours, fn, args, again = self.futures.pop(done)
            if done.status != "cancelled":
                try:
                    ours.set_result(done.result())
                except CancelledError:  # finished, then lost with its worker before the
                    pass                # result came (a test's race): as cancelled, below
                except KilledWorker:
                    ours.set_exception(_ClusterLost(
                        "a task was running on a worker each time one was lost, more often than "
                        "the cluster allows (distributed's KilledWorker: a task that kills its "
                        "worker, by memory say, or workers that keep leaving)"))
                    return {ours}, set(futures) - {ours}
                except Exception as exc:  # noqa: BLE001 - the task's own error, as it is
                    ours.set_exception(exc)
                    return {ours}, set(futures) - {ours}
                else:
                    return {ours}, set(futures) - {ours}
            if again < RESUBMITS:
                self._scatter_again()
                self._send(ours, fn, args, again + 1)
                continue
            ours.set_exception(_ClusterLost(
                f"the cluster cancelled a task {RESUBMITS + 1} times (it lost every worker "
                "that held the sweep's definition)"))
            return {ours}, set(futures) - {ours}


def _runner(spec, workers: int, client, tasks: int):
    if client is not None:
        return _Dask(spec, client)
    workers = min(workers, max(1, tasks))  # never more processes than tasks
    if workers == 1:
        return _Inline(spec)
    return _Pool(spec, workers)


def _order(spec: SweepSpec, d: int, direction: str) -> np.ndarray:
    """The flat indices of direction ``d`` of a followed sweep, in the order followed."""
    n = len(spec.grid_axes[1].values)
    return d * n + (np.arange(n) if direction == "up" else np.arange(n)[::-1])


def _prefixes(spec: SweepSpec, flat: dict) -> None:
    """A followed direction resumes after its last point done in order: points done beyond
    its first gap (which a resumed chain would recompute from another state) count as not
    done."""
    n = len(spec.grid_axes[1].values)
    for d, direction in enumerate(spec.grid_axes[0].values):
        order = _order(spec, d, direction)
        done = flat["done"][order]
        first = int(np.argmin(done)) if not done.all() else n
        if first < n and done[first:].any():
            flat["done"][order[first:]] = False


def _follow(spec: SweepSpec, flat: dict, runner, take, chunk: int | None) -> None:
    """A followed sweep: each direction a chain of tasks of ``chunk`` points (default 8) in
    order, each task started from the final state of the one before; the directions run side
    by side. Resumes after the last point done of each direction."""
    n = len(spec.grid_axes[1].values)
    step = chunk or 8
    chains = {}
    for d, direction in enumerate(spec.grid_axes[0].values):
        order = _order(spec, d, direction)
        done = flat["done"][order]
        first = int(np.argmin(done)) if not done.all() else n
        state = _state_of(spec, flat, order[first - 1]) if first > 0 else None
        chains[direction] = [order[first:], state]
    futures = {}
    for direction, (rest, state) in chains.items():
        if rest.size:
            futures[runner.submit(run_path, rest[:step], state)] = direction
            chains[direction][0] = rest[step:]
    while futures:
        done, _ = runner.wait(set(futures))
        for f in done:
            direction = futures.pop(f)
            res = f.result()
            take(res)
            rest = chains[direction][0]
            if rest.size:
                state = _state_of(spec, res, len(res["index"]) - 1)
                futures[runner.submit(run_path, rest[:step], state)] = direction
                chains[direction][0] = rest[step:]


def _cluster_size(client) -> int:
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # noqa: BLE001 - a cluster that cannot tell: one task at a time each
        return 1

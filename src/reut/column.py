"""The column's physical parameters: one immutable, validated object and its presets.

The model is the double pendulum of Bigoni & Misseroni (2020), Sect. 2 and Fig. 5: two
heavy rigid bars (o-u of length ``l1``, u-v of length ``l2``) joined by viscoelastic hinges at o
(``k1``, ``c1``) and u (``k2``, ``c2``), with a heavy rigid blade of length ``l3`` rigidly attached
at v, orthogonal to u-v and centred on it. Two concentrated masses may be added: ``m_hinge`` at
the middle hinge u and ``m_tip`` at the tip v, so that Ziegler's pendulum (massless bars) is a
special case. The plane is horizontal: there is no gravity.

The friction rig that realises the Reut load (Sect. 3) adds the cylinder's speed ``v_p``, the
friction coefficients ``mu_s`` and ``mu_d`` and the regularisation width ``eps``. They are only
needed by the frictional simulation and may be left out (``None``) for the linear analysis.

All quantities are SI. Presets are kept as data (``presets/*.toml``) with their citation.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ._checks import _brief, real, worded
from .errors import ParameterError, SingularMassError

__all__ = ["Column", "PARAMETERS", "mass_coefficients", "preset_names", "preset_citation"]


@dataclass(frozen=True)
class _Spec:
    unit: str
    doc: str
    rule: str  # "positive", "nonnegative", "nonzero", "unit_interval"
    optional: bool = False
    #: The range a slider of ``reut explore`` offers [the parameter's unit]: wide around the
    #: rig of App. B; any value the rule allows can still be set in a file or with --set.
    span: tuple[float, float] = (0.0, 1.0)


#: Every parameter of :class:`Column`: unit, meaning, allowed range and explorer range.
PARAMETERS: dict[str, _Spec] = {
    "l1": _Spec("m", "length of bar 1 (o-u)", "positive", span=(0.02, 0.5)),
    "l2": _Spec("m", "length of bar 2 (u-v)", "positive", span=(0.02, 0.5)),
    "l3": _Spec("m", "length of the blade, centred at v and orthogonal to u-v", "positive",
                span=(0.02, 1.0)),
    "rho1": _Spec("kg/m", "line density of bar 1", "nonnegative", span=(0.0, 2.0)),
    "rho2": _Spec("kg/m", "line density of bar 2", "nonnegative", span=(0.0, 2.0)),
    "rho3": _Spec("kg/m", "line density of the blade", "nonnegative", span=(0.0, 2.0)),
    "k1": _Spec("N m/rad", "stiffness of hinge o", "positive", span=(0.05, 3.0)),
    "k2": _Spec("N m/rad", "stiffness of hinge u", "positive", span=(0.05, 3.0)),
    "c1": _Spec("N m s/rad", "viscosity of hinge o", "nonnegative", span=(0.0, 0.06)),
    "c2": _Spec("N m s/rad", "viscosity of hinge u", "nonnegative", span=(0.0, 0.06)),
    "m_hinge": _Spec("kg", "concentrated mass at the middle hinge u", "nonnegative",
                     span=(0.0, 0.5)),
    "m_tip": _Spec("kg", "concentrated mass at the tip v", "nonnegative", span=(0.0, 0.5)),
    "v_p": _Spec("m/s", "axial speed of the cylinder (friction rig)", "nonzero", True,
                 span=(0.002, 0.2)),
    "mu_s": _Spec("-", "static friction coefficient (friction rig)", "nonnegative", True,
                  span=(0.0, 1.5)),
    "mu_d": _Spec("-", "dynamic friction coefficient (friction rig)", "nonnegative", True,
                  span=(0.0, 1.5)),
    "eps": _Spec("-", "regularisation width of sign(), relative to v_p", "unit_interval", True,
                 span=(0.005, 0.5)),
}

#: Magnitudes allowed for nonzero parameters: wide for any real column, narrow enough that
#: the products formed by the analyses stay finite in double precision.
MAGNITUDE = (1e-15, 1e15)


def _check_value(name: str, value: Any) -> float:
    spec = PARAMETERS[name]
    return real(f"parameter {name}", value, spec.unit, spec.rule, MAGNITUDE)


@dataclass(frozen=True)
class Column:
    """Parameters of the elastic double pendulum with a blade (the Reut column).

    Parameters
    ----------
    l1, l2 : float
        Lengths of bar 1 (o-u) and bar 2 (u-v) [m], > 0.
    l3 : float
        Length of the blade [m], > 0; the blade is centred at v and orthogonal to u-v.
    rho1, rho2, rho3 : float
        Line densities of bar 1, bar 2 and the blade [kg/m], >= 0.
    k1, k2 : float
        Rotational stiffnesses of the hinges at o and u [N m/rad], > 0.
    c1, c2 : float
        Rotational viscosities of the hinges at o and u [N m s/rad], >= 0.
    m_hinge : float, optional
        Concentrated mass at the middle hinge u [kg], >= 0. Default 0.
    m_tip : float, optional
        Concentrated mass at the tip v [kg], >= 0. Default 0.
    v_p : float or None, optional
        Axial speed of the cylinder of the friction rig [m/s], != 0 (> 0 drives a compressive
        load). Only the frictional simulation needs it.
    mu_s, mu_d : float or None, optional
        Static and dynamic friction coefficients of the blade/cylinder contact [-], >= 0, with
        ``mu_s >= mu_d``.
    eps : float or None, optional
        Width of the regularised sign function, relative to ``v_p`` [-], in (0, 1].

    Raises
    ------
    ParameterError
        If a value is not a finite number in its range, if a name is unknown, or if the mass
        matrix is singular (no mass to move one of the two degrees of freedom).

    Notes
    -----
    Frozen: derive variants with :meth:`replace`. Sign convention of loads everywhere in
    :mod:`reut`: ``P > 0`` is compressive (the force points along ``-e1``, towards the clamp).

    Examples
    --------
    >>> col = Column.preset("bigoni2020")
    >>> col.replace(k1=0.6).k1
    0.6
    """

    l1: float
    l2: float
    l3: float
    rho1: float
    rho2: float
    rho3: float
    k1: float
    k2: float
    c1: float
    c2: float
    m_hinge: float = 0.0
    m_tip: float = 0.0
    v_p: float | None = None
    mu_s: float | None = None
    mu_d: float | None = None
    eps: float | None = None
    preset_name: str | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for name, spec in PARAMETERS.items():
            value = getattr(self, name)
            if value is None and spec.optional:
                continue
            object.__setattr__(self, name, _check_value(name, value))
        if self.mu_s is not None and self.mu_d is not None and self.mu_s < self.mu_d:
            raise ParameterError(
                f"parameter mu_s = {self.mu_s!r} is below mu_d = {self.mu_d!r}; "
                "allowed: mu_s >= mu_d (static friction is at least the dynamic one; set "
                "mu_s with mu_d: " + worded("replace(mu_s=..., mu_d=...))", "--set mu_s=... "
                                            "--set mu_d=...)")
            )
        m11, m12, m22 = self.mass_coefficients()
        det = m11 * m22 - m12 * m12
        if not det > 1e-12 * max(m11 * m22, 1e-300):
            raise SingularMassError(
                "the column has no mass to move one of its degrees of freedom, or its masses "
                "span too many orders of magnitude for double precision (mass matrix "
                f"M = [[{m11:.3g}, {m12:.3g}], [{m12:.3g}, {m22:.3g}]] kg m^2 is singular to "
                "1e-12); allowed: masses that move both bars, e.g. rho2 > 0 or rho3 > 0 alone, "
                "or m_tip > 0 together with rho1 > 0 or m_hinge > 0, within a few orders of "
                "magnitude of each other"
            )

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, values: dict[str, Any], base: Column | None = None) -> Column:
        """Build a column from a mapping of parameter names to values.

        Parameters
        ----------
        values : dict
            Parameter names (see :data:`PARAMETERS`) and values in SI units.
        base : Column, optional
            Column whose values fill in the parameters missing from ``values``.

        Returns
        -------
        Column
            The validated column.

        Raises
        ------
        ParameterError
            On an unknown name, a missing required parameter or a value out of range.
        """
        if not isinstance(values, Mapping) or not all(isinstance(k, str) for k in values):
            raise ParameterError(f"values = {_brief(values)} is not a mapping of parameter "
                                 f"names to values; allowed: e.g. {{'k1': 0.531}} [SI]")
        if base is not None and not isinstance(base, Column):
            raise ParameterError(f"base = {_brief(base)} is not a Column; allowed: None, or "
                                 "e.g. Column.preset('bigoni2020')")
        unknown = sorted(set(values) - set(PARAMETERS))
        if unknown:
            raise ParameterError(
                f"unknown parameter {unknown[0]!r} (= {_brief(values[unknown[0]])}); allowed "
                f"names: {', '.join(PARAMETERS)}"
            )
        merged = base.to_dict() if base is not None else {}
        merged.update(values)
        missing = [n for n, s in PARAMETERS.items() if not s.optional and n not in merged]
        missing = [n for n in missing if n not in ("m_hinge", "m_tip")]
        if missing:
            raise ParameterError(
                f"parameter {missing[0]} is missing; give every one of "
                f"{', '.join(n for n, s in PARAMETERS.items() if not s.optional)} "
                "(m_hinge and m_tip default to 0 kg), or start from a preset"
            )
        name = base._provenance(values) if base is not None else None
        return cls(**merged, preset_name=name)

    @classmethod
    def preset(cls, name: str) -> Column:
        """Return a literature parameter set by name.

        Parameters
        ----------
        name : str
            One of :func:`preset_names`: ``"bigoni2020"``, ``"bigoni2020-massless-blade"``,
            ``"ziegler1952"``.

        Returns
        -------
        Column
            The preset's column; its citation is given by :func:`preset_citation`.

        Raises
        ------
        ParameterError
            If no preset has that name.
        """
        data = _load_preset(name)
        return cls(**data["parameters"], preset_name=name)

    @classmethod
    def from_toml(cls, path: str | Path, base: Column | None = None) -> Column:
        """Read parameters from a TOML file holding any subset of them.

        The file holds ``name = value`` pairs at top level or in a ``[parameters]`` table, and
        may name a starting preset with ``preset = "bigoni2020"``. Missing parameters are taken
        from that preset, else from ``base``.

        Parameters
        ----------
        path : str or Path
            The TOML file.
        base : Column, optional
            Column supplying the parameters the file does not set.

        Returns
        -------
        Column
            The validated column.

        Raises
        ------
        ParameterError
            If the file cannot be read or parsed, or holds an unknown name or a bad value.
        """
        values, preset = _read_config(path)
        try:
            if preset is not None:
                base = cls.preset(preset)
            return cls.from_dict(values, base=base)
        except ParameterError as exc:  # which file holds the bad value, not only its name
            raise ParameterError(f"config file {str(path)!r}: {exc}") from None

    def replace(self, **changes: Any) -> Column:
        """Return a copy with some parameters changed (validated again).

        Parameters
        ----------
        **changes
            Parameter names and new values [SI].

        Returns
        -------
        Column
            The new column.

        Raises
        ------
        ParameterError
            On an unknown name or a value out of range.
        """
        unknown = sorted(set(changes) - set(PARAMETERS))
        if unknown:
            raise ParameterError(
                f"unknown parameter {unknown[0]!r} (= {_brief(changes[unknown[0]])}); allowed "
                f"names: {', '.join(PARAMETERS)}"
            )
        return dataclasses.replace(self, **changes, preset_name=self._provenance(changes))

    def _provenance(self, changes: dict[str, Any]) -> str | None:
        """The preset name with the parameters that differ from it, e.g. "bigoni2020 (k1 changed)".

        Called before validation: values that cannot be compared count as changed.
        """
        if self.preset_name is None:
            return None
        base = self.preset_name.partition(" (")[0]
        ref = _load_preset(base)["parameters"] if base in preset_names() else {}
        now = {**self.to_dict(), **changes}
        changed = []
        for n in PARAMETERS:
            try:
                same = bool(now[n] == ref.get(n, 0.0 if n in ("m_hinge", "m_tip") else None))
            except (TypeError, ValueError):
                same = False
            if not same:
                changed.append(n)
        return f"{base} ({', '.join(changed)} changed)" if changed else base

    # -- views ----------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, float | None]:
        """Every parameter by name, in SI units (``None`` where not given)."""
        return {name: getattr(self, name) for name in PARAMETERS}

    def to_chain(self):
        """The same structure as a two-link :class:`~reut.chain.Chain`."""
        from .chain import Chain

        return Chain.from_column(self)

    def mass_coefficients(self) -> tuple[float, float, float]:
        """The constant coefficients of the mass matrix Eq. (10) [kg m^2].

        Returns ``(M11, M12, M22)`` such that the inertia terms of Eq. (10) read
        ``M11 a1'' + M12 cos(a1 - a2) a2''`` and ``M12 cos(a1 - a2) a1'' + M22 a2''``. The blade
        contributes a mass ``rho3 l3`` at v and a rotary inertia ``rho3 l3^3 / 12``.
        """
        return mass_coefficients(
            self.l1, self.l2, self.l3, self.rho1, self.rho2, self.rho3, self.m_hinge, self.m_tip
        )

    @property
    def load_unit(self) -> float:
        """The load scale ``k1 / l1`` [N], in which the paper states its critical loads."""
        return self.k1 / self.l1

    @property
    def symmetric(self) -> bool:
        """True when ``l1 == l2`` and ``k1 == k2``, the case the paper's closed forms cover."""
        return self.l1 == self.l2 and self.k1 == self.k2

    @property
    def damped(self) -> bool:
        """True when either hinge has viscosity (``c1 > 0`` or ``c2 > 0``)."""
        return self.c1 > 0 or self.c2 > 0


def _read_config(path: str | Path) -> tuple[dict[str, Any], str | None]:
    """The ``name = value`` pairs of a config file (top level and ``[parameters]``, the
    ``citation`` and ``description`` left out) and the preset it names, or None.
    :meth:`Column.from_toml` validates them; ``reut identify`` reads which names the file sets.
    """
    from ._io import read_toml

    data = read_toml(path, "config file")
    table = data.pop("parameters", {})
    if not isinstance(table, dict):
        raise ParameterError(f"config file {str(path)!r}: parameters = {table!r:.60} is not a "
                             "table; allowed: a [parameters] table of name = value pairs")
    values = dict(table)
    preset = data.pop("preset", None)
    for key in ("citation", "description"):
        data.pop(key, None)
    twice = sorted(set(values) & set(data))
    if twice:  # which of the two would win is no rule a reader of the file can see
        k = twice[0]
        raise ParameterError(f"config file {str(path)!r} sets {k} twice, {_brief(data[k])} at "
                             f"the top and {_brief(values[k])} in [parameters]; allowed: "
                             "each name once")
    tables = sorted(k for k, v in data.items() if isinstance(v, dict))
    if tables:  # e.g. [column]: read before as the unknown parameter 'column'
        raise ParameterError(
            f"config file {str(path)!r} has a table [{tables[0]}]; allowed: the column's "
            "parameters as top-level name = value pairs or in a [parameters] table"
            + ("; a chain's [chain] table is read by --chain FILE (reut.Chain.from_toml), "
               "and a chain saved by reut explore reopens with the -column.toml file beside "
               "it (the file's '# reopen:' line)" if tables[0] == "chain" else ""))
    values.update(data)
    if preset is not None and not isinstance(preset, str):
        raise ParameterError(f"config file {str(path)!r}: preset = {preset!r} is not a name")
    return values, preset


def mass_coefficients(l1, l2, l3, rho1, rho2, rho3, m_hinge, m_tip):
    """Coefficients ``(M11, M12, M22)`` of Eq. (10) [kg m^2], scalars or arrays.

    From the inertia integrals of App. A: bar 1 gives ``rho1 l1^3 / 3``; bar 2, the blade
    (mass ``rho3 l3`` at v, rotary inertia ``rho3 l3^3 / 12``) and the point masses
    (``m_hinge`` at u, ``m_tip`` at v) give the rest. The two-link case of
    :func:`reut.chain.mass_coefficients`, where the formula lives.
    """
    from .chain import mass_coefficients as chain_coefficients

    m = chain_coefficients((l1, l2), (rho1, rho2), (m_hinge, m_tip), l3, rho3)
    return m[0][0], m[0][1], m[1][1]


def preset_names() -> list[str]:
    """Names of the parameter sets shipped with :mod:`reut`.

    Returns
    -------
    list of str
        Sorted preset names, each usable with :meth:`Column.preset`.
    """
    files = resources.files("reut").joinpath("presets")
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml"))


def preset_citation(name: str) -> str:
    """The literature source of a preset.

    Parameters
    ----------
    name : str
        The preset's name, one of :func:`preset_names`.

    Returns
    -------
    str
        The citation.

    Raises
    ------
    ParameterError
        If no preset has that name.
    """
    return _load_preset(name)["citation"]


def _load_preset(name: str) -> dict[str, Any]:
    names = preset_names()
    if not isinstance(name, str) or name not in names:
        raise ParameterError(f"unknown preset {name!r}; allowed: {', '.join(names)}")
    text = resources.files("reut").joinpath("presets", f"{name}.toml").read_text("utf-8")
    return tomllib.loads(text)

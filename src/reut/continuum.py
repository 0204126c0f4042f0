"""Continuous columns as the limit of chains: Beck's, Pflueger's and Reut's columns.

A uniform cantilever (bending stiffness ``EI`` [N m^2], mass per length ``m`` [kg/m], length
``L`` [m], an optional tip mass ``M`` [kg] and Kelvin-Voigt internal damping, bending moment
``EI kappa + eta_I kappa'`` with ``eta_I`` [N m^2 s]) is discretised as a chain of N rigid links
(:class:`reut.chain.Chain`) and the chain's critical loads are extrapolated to ``N -> inf``.

The lumping, and why. The links are equal, ``h = L / N``, with the rod's line density (so the
chain's mass and rotary inertia are those of the rod, to O(h^2)). A hinge stands for the
bending of the length of rod around it: an interior hinge for a length ``h``, stiffness ``EI /
h``; the clamp hinge only for the half length ``h / 2`` between the clamp and the middle of the
first link, stiffness ``2 EI / h``. With the naive clamp spring ``EI / h`` the first link is
too soft by a whole segment and the critical loads converge only at first order in ``1/N``
(Beck's load: errors 5.06, 2.54, 1.27, 0.63 for N = 4..32, halving); with ``2 EI / h`` they
converge at second order (0.93, 0.23, 0.059 for N = 8, 16, 32, a factor of about 4 per
doubling), which Richardson extrapolation, ``P_inf ~ (4 P_2N - P_N) / 3``, turns into the
continuum value. The next term of the error is fourth order: the differences of successive
Richardson values shrink by 15 to 17 per doubling from 8 links on (by 11 from 4) for Beck's
load, Pflueger's at tip mass ratios 0.5 and 2 and the Kelvin-Voigt limit, so with three or more
discretisations a second level, ``(16 R_2N - R_N) / 15`` (Romberg), removes it too. Against the
continuum loads (the roots of the rod's own characteristic determinant, computed apart; the
chains of 64 links approach them) this takes Pflueger's divergence load at tip mass ratio 0.5
from 89.2513 (Richardson of 16 and 32 links, error 1.3e-2) to 89.2637 (1e-3), and the flutter
loads' errors from up to 1.5e-4 to 1e-5 or less. The limit's error estimate is its difference
from the value one level below (the Richardson value of the two finest chains, or the finest
chain itself): an upper estimate, ten or more times the true error in these cases. Viscosities
follow the stiffnesses (``eta_I / h``, ``2 eta_I / h`` at the clamp), so that ``C`` is
proportional to ``K`` as for the rod. The tip mass is the point mass at the far end of the last
link.

The error estimate holds once the chains are fine enough for the leading error term to
dominate, and its size tells when they are not: a limit whose estimated error is more than 1% of it
(:data:`COARSE_FRACTION`) is marked *coarse* (``RodLoads.flutter_coarse``, the JSON's
``coarse``; ``reut rod`` says so in words), its number unchanged. In every case computed
(Beck's column, and so Reut's; Pflueger's at tip mass ratios 0.5, 2 and 10; Beck's and
Pflueger's with Kelvin-Voigt damping and its vanishing limit; Euler's; chains of 1 to 32
links), a limit under that fraction lies within its estimated error of the limit from 8, 16 and
32 links. Above it the chains can be too coarse for the estimate to hold: Pflueger's divergence
at tip mass ratio 0.5 from 2 and 4 links is 58.3 +- 10 against 89.26, and Beck's column from 2
and 4 links has a divergence load, 94.0 +- 18, that no chain of 8 links or more has (nor the
column: a follower-loaded cantilever has no adjacent equilibrium, Beck 1952). The default 4, 8,
16, 32 links estimate their errors below 2e-4 of the limits in these cases.

Loads: ``beck`` is the follower (Ziegler) force at the tip; ``reut`` the force on a fixed line
through a blade at the tip, whose linearised chain has the same characteristic equation (its
load matrix is the transpose of the follower's, and ``M``, ``C``, ``K`` are symmetric), so the
same critical loads; ``pflueger`` is Beck's column with a tip mass; ``euler`` the same
cantilever under a dead (conservative) load, the reference the others are compared with: it
buckles (divergence) at ``pi^2 / 4`` EI/L^2 (Euler 1744) whatever its masses, and never
flutters. Loads are reported in units
of ``EI / L^2``; they do not depend on ``m`` (undamped) and depend on the damping through
``eta_I / (L^2 sqrt(m EI))`` only.

References: M. Beck (1952), Z. angew. Math. Phys. 3, 225 (20.05 EI/L^2); A. Pflueger (1955),
Z. angew. Math. Mech. 35, 191; the Ziegler paradox of the Kelvin-Voigt damped Beck column
(the flutter load tends to 10.94 EI/L^2 as the damping vanishes): V. V. Bolotin (1963),
Nonconservative problems of the theory of elastic stability, Pergamon; V. V. Bolotin and N.
I. Zhinzher (1969), Int. J. Solids Struct. 5, 965 (the value for Beck's column); O. N.
Kirillov (2013),
Nonconservative stability problems of modern physics, De Gruyter, Sect. 1.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._checks import real, worded
from .chain import Chain
from .errors import ConvergenceError, LightDampingError, ParameterError

__all__ = ["ROD_KINDS", "RodRow", "RodLoads", "rod_chain", "rod_critical_loads"]

#: The continuous columns offered, with the chain load that realises each.
ROD_KINDS: dict[str, str] = {"beck": "ziegler", "pflueger": "ziegler", "reut": "reut",
                             "euler": "dead"}
#: Links used by default (the last two give the extrapolation).
DEFAULT_LINKS = (4, 8, 16, 32)
#: A limit whose estimated error is more than this fraction of it comes from chains too
#: coarse to be trusted (see the module notes): it is marked ``coarse``, its value unchanged.
COARSE_FRACTION = 0.01


def _coarse(limit: float | None, error: float | None) -> bool | None:
    """Whether a limit's estimated error is more than :data:`COARSE_FRACTION` of it (None
    without a limit)."""
    if limit is None or error is None:
        return None
    return not error <= COARSE_FRACTION * abs(limit)


def rod_chain(links: int, *, EI: float = 1.0, mass_per_length: float = 1.0,
              length: float = 1.0, tip_mass: float = 0.0, eta_I: float = 0.0,
              blade_length: float = 0.0) -> Chain:
    """The N-link chain of a uniform cantilever (see the module notes for the lumping).

    Parameters
    ----------
    links : int
        Number of links N >= 1.
    EI : float
        Bending stiffness [N m^2], > 0.
    mass_per_length : float
        Line density [kg/m], > 0.
    length : float
        Length [m], > 0.
    tip_mass : float
        Point mass at the tip [kg], >= 0.
    eta_I : float
        Kelvin-Voigt coefficient of the bending moment [N m^2 s], >= 0.
    blade_length : float
        Length of the blade at the tip [m], >= 0 (only the nonlinear Reut column needs one).

    Returns
    -------
    Chain
        Links ``h = L/N`` with the rod's density; hinges ``2 EI/h`` at the clamp and ``EI/h``
        elsewhere; viscosities in the same pattern from ``eta_I``.
    """
    if isinstance(links, bool) or not isinstance(links, int | np.integer):
        raise ParameterError(f"links = {links!r} is not an integer; allowed: an integer 1 to "
                             "512")
    if not 1 <= links <= 512:
        raise ParameterError(f"links = {links!r} is out of range; allowed: an integer 1 to 512")
    links = int(links)
    EI = real("EI", EI, "N m^2", "positive")
    m = real("mass_per_length", mass_per_length, "kg/m", "positive")
    L = real("length", length, "m", "positive")
    tip = real("tip_mass", tip_mass, "kg", "nonnegative")
    eta = real("eta_I", eta_I, "N m^2 s", "nonnegative")
    blade_length = real("blade_length", blade_length, "m", "nonnegative", (1e-15, 1e15))
    h = L / links
    k = [2.0 * EI / h] + [EI / h] * (links - 1)
    c = [2.0 * eta / h] + [eta / h] * (links - 1)
    try:
        return Chain(lengths=[h] * links, densities=[m] * links, stiffnesses=k, viscosities=c,
                     joint_masses=[0.0] * (links - 1) + [tip], blade_length=blade_length)
    except ParameterError as exc:  # say which of the rod's inputs made the chain's value
        raise ParameterError(
            f"rod_chain({links}, EI = {EI:g} N m^2, mass_per_length = {m:g} kg/m, length = "
            f"{L:g} m, tip_mass = {tip:g} kg, eta_I = {eta:g} N m^2 s) makes links of h = "
            f"L/N = {h:g} m, hinges 2 EI/h, EI/h and viscosities 2 eta_I/h, eta_I/h, and: "
            f"{exc}") from None


def _onset(cl, kind: str) -> float | None:
    """The smallest compressive load of ``cl`` (:class:`reut.linear.CriticalLoads`; EI/L^2 for
    the rods' chains) where the ``kind`` of instability (``"flutter"``: a complex pair,
    ``"divergence"``: a real root, in the right half-plane) sets in, alone or beside the
    other: a change to ``flutter-divergence`` counts for the one that was not there before
    (review: a Pflueger column's divergence, setting in while a mode already flutters, was
    "none"); None where it never does."""
    loads = [t.P for t in cl.transitions if t.P > 0 and kind in t.to.split("-")
             and kind not in t.from_.split("-")]
    return min(loads) if loads else None


@dataclass(frozen=True)
class RodRow:
    """Critical loads of one discretisation, in units of ``EI / L^2`` (None where none)."""

    links: int
    flutter: float | None
    divergence: float | None

    def to_dict(self) -> dict[str, Any]:
        """``{"links", "flutter", "divergence"}``."""
        return {"links": self.links, "flutter": self.flutter, "divergence": self.divergence}


@dataclass(frozen=True)
class RodLoads:
    """Critical loads of a continuous column from a sequence of chains, and their limit.

    Attributes
    ----------
    kind : str
        ``"beck"``, ``"pflueger"`` or ``"reut"``.
    tip_mass_ratio : float
        ``M / (m L)`` [-].
    eta : float or None
        Dimensionless Kelvin-Voigt damping ``eta_I / (L^2 sqrt(m EI))`` [-]; None: the limit
        of vanishing Kelvin-Voigt damping.
    rows : tuple of RodRow
        One per discretisation, ascending in N; loads [EI/L^2].
    limit_flutter, limit_divergence : float or None
        The continuum's loads extrapolated from the finest rows [EI/L^2]: Richardson, ``(4
        P_2N - P_N) / 3``, from two rows; with a third, Romberg's second level, ``(16 R_2N -
        R_N) / 15`` (see :mod:`reut.continuum`). None without a load in the finest two rows,
        and with one discretisation (nothing to extrapolate from: the ``*_extrapolation`` are None).
    search_range : tuple of float
        The loads searched, ``(0, max_load)`` [EI/L^2].
    limit_flutter_error, limit_divergence_error : float or None
        Estimated error of the limits [EI/L^2]: the difference from the value one level of
        extrapolation below (an upper estimate).
    flutter_extrapolation, divergence_extrapolation : str or None
        How each limit was obtained: ``"romberg"`` (three rows with the load), or
        ``"richardson"`` (two); None without a limit.
    flutter_coarse, divergence_coarse : bool or None
        Properties: True where the limit's estimated error is more than
        :data:`COARSE_FRACTION` (1%) of it, extrapolated from chains too coarse to be trusted
        (the true error can be larger, and a load of coarse chains may be absent from finer
        ones); None without a limit.
    """

    kind: str
    tip_mass_ratio: float
    eta: float | None
    rows: tuple[RodRow, ...]
    limit_flutter: float | None
    limit_divergence: float | None
    search_range: tuple[float, float] = field(default=(0.0, 100.0))
    limit_flutter_error: float | None = None
    limit_divergence_error: float | None = None
    flutter_extrapolation: str | None = None
    divergence_extrapolation: str | None = None

    @property
    def flutter_coarse(self) -> bool | None:
        """Whether the flutter limit comes from chains too coarse to be trusted."""
        return _coarse(self.limit_flutter, self.limit_flutter_error)

    @property
    def divergence_coarse(self) -> bool | None:
        """Whether the divergence limit comes from chains too coarse to be trusted."""
        return _coarse(self.limit_divergence, self.limit_divergence_error)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``rows``, ``limit`` ``{"flutter", "divergence"}`` and its ``error``
        [EI/L^2], the ``extrapolation`` of each, and whether it is ``coarse`` (its error
        more than ``coarse_fraction`` of it)."""
        return {"kind": self.kind, "tip_mass_ratio": self.tip_mass_ratio, "eta": self.eta,
                "unit": "EI/L^2", "search_range": list(self.search_range),
                "rows": [r.to_dict() for r in self.rows],
                "limit": {"flutter": self.limit_flutter, "divergence": self.limit_divergence},
                "error": {"flutter": self.limit_flutter_error,
                          "divergence": self.limit_divergence_error},
                "extrapolation": {"flutter": self.flutter_extrapolation,
                                  "divergence": self.divergence_extrapolation},
                "coarse": {"flutter": self.flutter_coarse,
                           "divergence": self.divergence_coarse},
                "coarse_fraction": COARSE_FRACTION}


def _extrapolate(values: list[float | None]):
    """The continuum limit of loads on doubling chains (coarse to fine), its estimated error
    and the method: Richardson on the two finest, Romberg's second level on the three finest
    where they all have the load (:mod:`reut.continuum`); ``(None, None, None)`` without."""
    if len(values) < 2 or values[-1] is None or values[-2] is None:
        return None, None, None
    fine = (4.0 * values[-1] - values[-2]) / 3.0
    if len(values) < 3 or values[-3] is None:
        return fine, abs(fine - values[-1]), "richardson"
    coarse = (4.0 * values[-2] - values[-3]) / 3.0
    best = (16.0 * fine - coarse) / 15.0
    return best, abs(best - fine), "romberg"


def _rod_units(text: str) -> str:
    """A chain's message in the rod's units: its loads [N] are in EI/L^2 (EI = 1, L = 1)."""
    return re.sub(r"(\d) N\b", r"\1 EI/L^2", text)


def rod_critical_loads(kind: str = "beck", *, tip_mass_ratio: float = 0.0,
                       eta: float | None = 0.0, links=DEFAULT_LINKS,
                       max_load: float = 100.0) -> RodLoads:
    """First flutter and divergence loads of a continuous column, per N and extrapolated.

    Parameters
    ----------
    kind : str
        ``"beck"`` (follower force), ``"pflueger"`` (Beck's with a tip mass), ``"reut"`` or
        ``"euler"`` (dead load).
    tip_mass_ratio : float
        ``M / (m L)`` [-], >= 0 (``"beck"`` and ``"reut"`` accept it too).
    eta : float or None
        Dimensionless Kelvin-Voigt damping ``eta_I / (L^2 sqrt(m EI))`` [-], >= 0; None for
        the limit of vanishing Kelvin-Voigt damping (the Ziegler paradox of the continuous
        column), computed exactly for each chain by
        :func:`reut.paradox.limit_flutter_load` (then ``divergence`` is None).
    links : sequence of int
        Discretisations, each doubling the previous one for the extrapolation (default
        4, 8, 16, 32).
    max_load : float
        Upper end of the searched load range [EI/L^2], > 0.

    Returns
    -------
    RodLoads
        The rows, the extrapolated limit and its estimated error.

    Raises
    ------
    ParameterError
        On an unknown kind, bad numbers, or links that are not doubling integers.
    """
    from .linear import critical_loads
    from .linear_chain import _narrow_the_range

    if not isinstance(kind, str) or kind not in ROD_KINDS:
        raise ParameterError(f"rod kind = {kind!r} is unknown; allowed: {', '.join(ROD_KINDS)}")
    if kind == "euler" and eta is None:
        raise ParameterError("eta = None (the limit of vanishing damping) is a limit of the "
                             "flutter load, and the euler column (a dead load) never flutters; "
                             "allowed: eta >= 0 for euler, or a beck, pflueger or reut column")
    # the tip mass is ratio m L = ratio kg of the unit rod: a nonzero one of 1e-15 kg at least
    ratio = real("tip_mass_ratio", tip_mass_ratio, "-", "nonnegative", (1e-15, 1e6))
    vanishing = eta is None
    eta = 0.0 if vanishing else real("eta", eta, "-", "nonnegative", (0.0, 1e6))
    if 0.0 < eta < 1e-15:  # the chains' viscosities eta_I / h would be below their range
        raise ParameterError(f"eta = {eta:g} is below 1e-15; allowed: 0 (undamped), 1e-15 to "
                             "1e6, or " + worded("None", "no --eta")
                             + " (the limit of vanishing damping)")
    top = real("max_load", max_load, "EI/L^2", "positive", (0.0, 1e6))
    try:
        ns = list(links)
    except TypeError:
        ns = []
    if (not ns or any(isinstance(n, bool) or not isinstance(n, int | np.integer) for n in ns)
            or any(not 1 <= n <= 256 for n in ns)
            or any(b != 2 * a for a, b in zip(ns, ns[1:], strict=False))):
        raise ParameterError(f"links = {links!r} is invalid; allowed: integers 1 to 256, each "
                             "twice the one before, e.g. 4 8 16 32")
    from .paradox import limit_flutter_load

    rows = []
    for n in (int(x) for x in ns):  # numpy integers too
        chain = rod_chain(n, tip_mass=ratio, eta_I=eta)
        if vanishing:
            rows.append(RodRow(n, limit_flutter_load(chain, ROD_KINDS[kind]), None))
            continue
        try:
            cl = critical_loads(chain, ROD_KINDS[kind], (0.0, top))
        except LightDampingError as exc:  # the rod's own words: its loads are in EI/L^2
            inner = _rod_units(str(exc).split(": ", 1)[-1].split("; allowed")[0])
            raise LightDampingError(
                f"eta = {eta:g} is too light for the regime rule in the {kind} column of {n} "
                f"links: {inner}"
                "; allowed: " + worded(
                    "a larger eta, or eta=None (the limit of vanishing damping)",
                    "a larger --eta, or the limit of vanishing damping (--damping kelvin-voigt "
                    "without --eta)")) from None
        except ConvergenceError as exc:  # worded for this function (EI/L^2, max_load, eta)
            raise ConvergenceError(
                f"the {kind} column of {n} links cannot be followed from 0 to max_load = "
                f"{top:g} EI/L^2 (with eta = {eta:g}): {_rod_units(str(exc).split(': ', 1)[-1])}"
                .replace(_narrow_the_range(), worded("lower max_load or the damping eta",
                                                    "lower --max-load or the damping --eta"))
            ) from None
        rows.append(RodRow(n, _onset(cl, "flutter"), _onset(cl, "divergence")))
    lf, ef, hf = _extrapolate([r.flutter for r in rows])
    ld, ed, hd = _extrapolate([r.divergence for r in rows])
    return RodLoads(kind, ratio, None if vanishing else eta, tuple(rows), lf, ld, (0.0, top),
                    ef, ed, hf, hd)

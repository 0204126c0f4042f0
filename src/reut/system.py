"""A structure and its load as one dynamical system: the flat parameter vector and observables.

``pack(structure, load)`` turns a :class:`~reut.column.Column` or a :class:`~reut.chain.Chain`
and a load into the parameter vector of :mod:`reut._physics` (its layout is documented there),
which the compiled kernels, the plain-Python right-hand side and the numpy observables below all
read. The state of an N-link system is ``y = (alpha_1..alpha_N, omega_1..omega_N)``
[rad, rad/s].

The observables evaluate :mod:`reut._physics` on whole trajectories at once (``alpha`` and
``omega`` of shape ``(N, n)``); none of them re-implements a formula.
"""

from __future__ import annotations

import numpy as np

from . import _physics
from ._checks import _brief
from .errors import ParameterError, SingularMassError

__all__ = ["as_chain", "pack", "split_state", "state_names", "contact_mode", "observables"]


def as_chain(structure, what: str = "structure"):
    """The :class:`~reut.chain.Chain` of a structure (a Column converts; a Chain passes);
    ``what`` names the input in the message.

    Raises
    ------
    ParameterError
        If ``structure`` is neither.
    """
    from .chain import Chain
    from .column import Column

    if isinstance(structure, Chain):
        return structure
    if isinstance(structure, Column):
        # both are frozen: the conversion is computed once per column and kept with it
        chain = structure.__dict__.get("_reut_chain")
        if chain is None:
            try:
                chain = Chain.from_column(structure)
            except SingularMassError:  # in the column's own terms, not its links'
                raise SingularMassError(
                    "the column's masses span too many orders of magnitude for double "
                    "precision, or leave a bar without mass to move (the mass matrix of Eq. "
                    "(12) is singular to 1e-12); allowed: rho1, rho2, rho3 [kg/m], l1, l2, l3 "
                    "[m], m_hinge and m_tip [kg] within a few orders of magnitude of each "
                    "other's effect, e.g. the blade (rho3 l3) not 1e12 times the bars") from None
            object.__setattr__(structure, "_reut_chain", chain)
        return chain
    return structure_given(structure, what)


def structure_given(structure, what: str = "structure"):
    """``structure`` when it is a Column or a Chain (not converted: for a caller that reads
    the Column's own parameters); ``what`` names the input in the message.

    Raises
    ------
    ParameterError
        If ``structure`` is neither.
    """
    from .chain import Chain
    from .column import Column

    if isinstance(structure, Column | Chain):
        return structure
    raise ParameterError(f"{what} = {_brief(structure)} is not a Column or a Chain; allowed: "
                         "Column.preset(name), Column(...), Chain(...) or Chain.from_toml(path)")


def derived(chain, name: str, compute):
    """``compute(chain)``, computed once per (frozen) chain and kept with it under ``name``.

    For the quantities of the unloaded structure that every run asks for (its natural period,
    its fastest rate: small eigenvalue problems), so that a sweep of many runs of one chain
    solves them once.
    """
    cache = chain.__dict__.get("_reut_derived")
    if cache is None:
        cache = {}
        object.__setattr__(chain, "_reut_derived", cache)
    if name not in cache:
        cache[name] = compute(chain)
    return cache[name]


def _check_load(load) -> None:
    from .loads import AnyLoad

    # an instance of a concrete load: a base class has no kernel code (-1), and Load(3.0)
    # ran as the Reut load, silently
    if isinstance(load, AnyLoad) and not isinstance(load, type) and load.code >= 0:
        return
    raise ParameterError(
        f"load = {load!r} is not a load; allowed: Dead(P), Ziegler(P), Contact(P), Reut(P) "
        "from reut.loads or FrictionReut(P0=... | R=...) [N]"
    )


def check_blade(chain, load) -> None:
    """Refuse a load that acts through the blade (contact, Reut, friction) on a chain that has
    none: its contact point, Eq. (2), is not defined (the simulations and the cycles' flows
    would run a blade of length 0, whose contact is off it from the start)."""
    if load.on_blade and not chain.blade_length > 0:
        raise ParameterError(
            f"the {load.name} load acts through the blade, and this chain has none (blade_length "
            "= 0 m); allowed: a chain with blade_length > 0 [m], or the dead or ziegler load"
        )


def pack(structure, load) -> np.ndarray:
    """The parameter vector of :mod:`reut._physics` for a structure under a load.

    Parameters
    ----------
    structure : Column or Chain
        The structure.
    load : Load or FrictionReut
        An ideal load at constant ``P`` [N], or the friction load (whose rig parameters are
        taken from the load, else from a Column's ``v_p``, ``mu_s``, ``mu_d``, ``eps``).

    Returns
    -------
    ndarray
        Float64 vector, layout of :mod:`reut._physics`.

    Raises
    ------
    ParameterError
        If the load is not a load, or the friction rig's parameters are missing.
    """
    _check_load(load)
    chain = as_chain(structure)
    n = chain.links
    p = np.zeros(_physics.HEADER + 3 * n + n * n)
    p[0] = n
    p[9] = chain.blade_length
    h = _physics.HEADER
    p[h:h + n] = chain.lengths
    p[h + n:h + 2 * n] = chain.stiffnesses
    p[h + 2 * n:h + 3 * n] = chain.viscosities
    p[h + 3 * n:] = chain.mass_matrix().ravel()
    for index, value in load.kernel_fields(structure).items():
        p[index] = value
    return p


def split_state(p: np.ndarray, state, velocities: str = "optional"):
    """Rotations and angular velocities from ``state`` values, broadcast, shape (N, ...) each.

    ``state`` holds N rotations [rad] then N angular velocities [rad/s]; with
    ``velocities="optional"`` the velocities may be left out (zeros), with ``"required"``
    they must be given. Raises :class:`ParameterError` on a wrong count.
    """
    n = int(p[0])
    counts = (2 * n,) if velocities == "required" else (n, 2 * n)
    if len(state) not in counts:
        need = f"{n} rotations [rad] then {n} angular velocities [rad/s]"
        if velocities != "required":
            need = f"{n} rotations [rad], optionally followed by {n} angular velocities [rad/s]"
        raise ParameterError(f"{len(state)} state values given for a structure of {n} links; "
                             f"allowed: {need}")
    from ._checks import state_values

    names = ([f"alpha{i + 1} [rad]" for i in range(n)]
             + [f"omega{i + 1} [rad/s]" for i in range(n)])[:len(state)]
    arrs = np.array(np.broadcast_arrays(*state_values(state, names)))
    return arrs[:n], (arrs[n:] if len(state) == 2 * n else np.zeros_like(arrs[:n]))


def state_names(n: int) -> tuple[str, ...]:
    """``("alpha1", .., "alphaN", "omega1", .., "omegaN")``, the names of an N-link state."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ParameterError(f"n = {_brief(n)} links; allowed: an integer >= 1")
    return tuple(f"alpha{i + 1}" for i in range(n)) + tuple(f"omega{i + 1}" for i in range(n))


def contact_mode(p: np.ndarray, v_rel: np.ndarray) -> np.ndarray:
    """The contact's mode at each sample: -1 slip-, 0 stick, +1 slip+.

    For the regularised friction laws "stick" is the band ``|v_rel| < eps |v_p|`` (where the
    regularised contact creeps); the ideal loads have no friction and always slip, in the
    direction of ``v_rel`` (+1 where it is 0). The exact Coulomb law's modes come from its
    integrator instead.

    Parameters
    ----------
    p : ndarray
        Parameter vector (:func:`pack`).
    v_rel : ndarray
        Sliding speed at the samples [m/s].

    Returns
    -------
    ndarray of int
        The mode at each sample.
    """
    v = np.asarray(v_rel, dtype=float)
    sign = np.where(v < 0.0, -1, 1)
    if int(p[1]) != _physics.FRICTION:
        return sign
    return np.where(np.abs(v) >= p[7] * abs(p[6]), sign, 0)


def observables(p: np.ndarray, alpha: np.ndarray, omega: np.ndarray,
                P: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Derived quantities along a motion, from :mod:`reut._physics` on arrays of samples.

    Parameters
    ----------
    p : ndarray
        Parameter vector (:func:`pack`).
    alpha, omega : ndarray, shape (N, n)
        Rotations [rad] and angular velocities [rad/s] at ``n`` samples.
    P : ndarray, optional
        The load's magnitude at the samples [N], when the state does not determine it (the
        exact Coulomb law's stick force comes from its integrator); default
        :func:`reut._physics.load_value`.

    Returns
    -------
    dict
        ``P`` [N], ``v_rel`` [m/s] (relative to the cylinder for the friction load, to the
        fixed frame otherwise), ``c`` [m], ``head_x``, ``head_y`` [m], ``power`` [W],
        ``energy`` (kinetic plus elastic) [J], ``Q`` (generalised forces, shape (N, n))
        [N m].
    """
    a = np.asarray(alpha, dtype=float)
    w = np.asarray(omega, dtype=float)
    phys = _sample_physics()
    _SAMPLE_MATH.begin()
    try:
        if P is None:
            P = np.asarray(phys["load_value"](p, a, w), dtype=float)  # broadcast below
        else:
            P = np.asarray(P, dtype=float)
        q = np.empty_like(a)
        values = sample_values(phys, p, a, w, P, q)
        shape = a.shape[1:]
        out = {}
        for name, v in zip(SAMPLE_NAMES, values, strict=True):
            v = np.asarray(v, dtype=float)
            # one value per sample: a quantity that does not depend on every angle (the
            # sliding speed of a one-link chain is v_p) is a scalar here
            out[name] = v if v.shape == shape else np.broadcast_to(v, shape).copy()
        out["Q"] = q
        return out
    finally:
        _SAMPLE_MATH.end()


#: The quantities of :func:`sample_values`, in its order.
SAMPLE_NAMES = ("P", "v_rel", "c", "head_x", "head_y", "power", "energy")


def sample_values(phys: dict, p, a, w, P, q) -> tuple:
    """The derived quantities at samples from the load's magnitude ``P`` [N], in the order of
    :data:`SAMPLE_NAMES`: ``P``, ``v_rel`` [m/s], ``c`` [m], ``head_x``, ``head_y`` [m],
    ``power`` [W] and ``energy`` [J] (see :func:`observables`), with the generalised forces
    [N m] written into ``q``.

    The one composition of the functions ``phys`` of :mod:`reut._physics`, for two callers:
    :func:`observables`, with numpy on arrays of samples, and the compiled loop over the
    samples of :func:`reut._codegen.trace_observables`, which traces it on one sample's
    scalars (the same operations in the same order: the same numbers where numpy's
    transcendental functions round as the C library's, see there). ``power`` adds the links'
    terms in order (as ``np.sum(q * w, axis=0)`` does, but for a single sample of N >= 9
    links, which numpy sums pairwise).
    """
    n = int(p[0])
    phys["generalised_forces"](p, P, a, q)
    v_p = p[6] if int(p[1]) == _physics.FRICTION else 0.0
    hx, hy = phys["head_position"](p, a)
    power = q[0] * w[0]
    for i in range(1, n):
        power = power + q[i] * w[i]
    return (P, phys["sliding_speed"](p, a, w, v_p), phys["contact_distance"](p, a), hx, hy,
            power, phys["kinetic_energy"](p, a, w) + phys["elastic_energy"](p, a))


class _SampleMath:
    """numpy for :func:`observables`, with the sine and the cosine of each array of samples
    computed once per call: the functions of :mod:`reut._physics` each take ``sin(alpha_1)``
    (the contact, the head, the sliding speed, the forces), and on whole trajectories the
    trigonometric functions are most of the cost. An array is known by its memory (the
    memo holds it, so that no other array takes that memory during the call); the results
    handed out are read-only, so that nothing can change them for the next caller."""

    def __init__(self) -> None:
        import threading

        self._local = threading.local()

    def __getattr__(self, name):
        return getattr(np, name)

    def begin(self) -> None:
        self._local.memo = {}

    def end(self) -> None:
        self._local.memo = None

    def _once(self, fn, x):
        memo = getattr(self._local, "memo", None)
        if memo is None or not isinstance(x, np.ndarray):
            return fn(x)
        key = (fn.__name__, x.__array_interface__["data"][0], x.shape, x.strides, x.dtype.str)
        hit = memo.get(key)
        if hit is None:
            out = fn(x)
            out.flags.writeable = False
            hit = memo[key] = (out, x)
        return hit[0]

    def sin(self, x):
        return self._once(np.sin, x)

    def cos(self, x):
        return self._once(np.cos, x)


_SAMPLE_MATH = _SampleMath()
_SAMPLE_PHYSICS: list = []


def _sample_physics() -> dict:
    """The functions of :mod:`reut._physics` seeing :data:`_SAMPLE_MATH` as numpy (once)."""
    if not _SAMPLE_PHYSICS:
        from ._codegen import physics_with

        _SAMPLE_PHYSICS.append(physics_with(_SAMPLE_MATH))
    return _SAMPLE_PHYSICS[0]

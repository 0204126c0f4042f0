"""Tables of docs/dynamics.md: the regularisation study and the rig's outcomes at 60 N.

Prints Markdown. Every number comes from :func:`reut.simulate` on the bigoni2020 preset
(Appendix B of Bigoni & Misseroni 2020) with the friction load; rtol 1e-8, atol 1e-10, the
explicit dopri5 method (whose step counts the tables show).

Usage: ``python benchmarks/study_dynamics.py``  (about a minute on one core)
"""

from __future__ import annotations

import functools

import numpy as np

from reut import Column, FrictionReut, Reut, eig
from reut import simulate as _simulate

simulate = functools.partial(_simulate, method="dopri5")


def regularisation(rig: Column) -> list[str]:
    rows = ["| eps [-] | band [mm/s] | amplitude alpha1 [rad] | amplitude alpha2 [rad] | "
            "amplitude head y [mm] | period [s] | steps | in band [%] |",
            "|---|---|---|---|---|---|---|---|"]
    vals = []
    for eps in (0.08, 0.04, 0.02, 0.01):
        tr = simulate(rig.replace(eps=eps), FrictionReut(P0=15.0), (-0.2, -0.2), t_end=10.0)
        assert tr.outcome == "limit_cycle", tr.message
        vals.append((tr.amplitude_alpha1, tr.amplitude_alpha2, tr.amplitude_head_y, tr.period))
        rows.append(f"| {eps:g} | {eps * rig.v_p * 1e3:.2f} | {tr.amplitude_alpha1:.5f} | "
                    f"{tr.amplitude_alpha2:.5f} | {tr.amplitude_head_y * 1e3:.4f} | "
                    f"{tr.period:.5f} | {tr.n_steps} | {100 * tr.band_fraction:.2f} |")
    v = np.array(vals)
    extrapolated = 2 * v[-1] - v[-2]  # first-order Richardson step to eps -> 0
    rows.append(f"| 0 (extrapolated) | 0 | {extrapolated[0]:.5f} | {extrapolated[1]:.5f} | "
                f"{extrapolated[2] * 1e3:.4f} | {extrapolated[3]:.5f} | | |")
    return rows


def sixty_newtons(rig: Column) -> list[str]:
    mode = eig(rig, Reut(60.0)).vectors[:, 0].real
    mode = mode / np.max(np.abs(mode[:2]))
    cases = [(f"at rest, alpha1 = alpha2 = {a:g}", (a, a), (0.0, 0.0))
             for a in (0.2, 0.1, 0.05, 0.02, 0.01, 0.001)]
    cases += [(f"unstable mode, amplitude {a:g} (with its velocities)", tuple(a * mode[:2]),
               tuple(a * mode[2:])) for a in (0.001, 0.01, 0.05, 0.2)]
    cases += [(f"unstable mode shape at rest, amplitude {a:g}", tuple(a * mode[:2]),
               (0.0, 0.0)) for a in (0.01, 0.2)]
    rows = ["| initial state | outcome | off blade at [s] | max abs(c) [m] | "
            "first entry into the band [ms] |", "|---|---|---|---|---|"]
    for name, a0, w0 in cases:
        tr = simulate(rig, FrictionReut(P0=60.0), a0, w0, t_end=10.0)
        stuck = np.nonzero(~tr.slip)[0]
        first = f"{tr.t[stuck[0]] * 1e3:.0f}" if stuck.size else "never"
        off = f"{tr.off_blade_time:.3f}" if tr.off_blade_time is not None else "-"
        rows.append(f"| {name} | {tr.outcome} | {off} | {np.max(np.abs(tr.c)):.4f} | "
                    f"{first} |")
    return rows


def from_the_papers_state(rig: Column) -> list[str]:
    """Outcome from alpha1 = alpha2 = +0.2 rad at rest for several loads and variants."""
    rows = ["| case | outcome | off blade at [s] | max abs(c) [m] |", "|---|---|---|---|"]
    cases = [(f"P0 = {P0:g} N", rig, P0) for P0 in (20, 30, 40, 50, 60, 70, 80, 100)]
    cases += [(f"P0 = 60 N, eps = {eps:g}", rig.replace(eps=eps), 60.0)
              for eps in (0.08, 0.02, 0.01)]
    cases += [("P0 = 60 N, undamped hinges (c1 = c2 = 0)", rig.replace(c1=0.0, c2=0.0), 60.0),
              ("P0 = 60 N, hinge viscosity halved", rig.replace(c1=0.006, c2=0.006), 60.0)]
    for name, col, P0 in cases:
        tr = simulate(col, FrictionReut(P0=P0), (0.2, 0.2), t_end=10.0)
        off = f"{tr.off_blade_time:.3f}" if tr.off_blade_time is not None else "-"
        rows.append(f"| {name} | {tr.outcome} | {off} | {np.max(np.abs(tr.c)):.4f} |")
    return rows


def threshold(rig: Column, P0: float = 60.0) -> tuple[float, float]:
    """Bisection on a in alpha1 = alpha2 = a (at rest) between off_blade and staying on."""
    lo, hi = 0.05, 0.1
    assert simulate(rig, FrictionReut(P0=P0), (lo, lo), t_end=10.0).outcome == "off_blade"
    assert simulate(rig, FrictionReut(P0=P0), (hi, hi), t_end=10.0).outcome != "off_blade"
    for _ in range(10):
        mid = 0.5 * (lo + hi)
        if simulate(rig, FrictionReut(P0=P0), (mid, mid), t_end=10.0).outcome == "off_blade":
            lo = mid
        else:
            hi = mid
    return lo, hi


def main() -> None:
    rig = Column.preset("bigoni2020")
    print("Regularisation study, P0 = 15 N from alpha1 = alpha2 = -0.2 rad, 10 s; amplitudes")
    print("and period over the last 2.5 s:\n")
    print("\n".join(regularisation(rig)))
    print(f"\nP0 = 60 N, 10 s (l3/2 = {rig.l3 / 2:g} m):\n")
    print("\n".join(sixty_newtons(rig)))
    print("\nFrom alpha1 = alpha2 = +0.2 rad at rest, 10 s:\n")
    print("\n".join(from_the_papers_state(rig)))
    lo, hi = threshold(rig)
    print(f"\nAt 60 N from alpha1 = alpha2 = a at rest, bisection between a = 0.05 rad "
          f"(leaves the blade) and 0.1 rad (stays on it): the boundary lies in "
          f"[{lo:.5f}, {hi:.5f}] rad.")
    scan = [(a, simulate(rig, FrictionReut(P0=60.0), (a, a), t_end=10.0).outcome)
            for a in np.arange(0.075, 0.3001, 0.025)]
    print("Scan a = " + ", ".join(f"{a:.3f}: {o}" for a, o in scan) + ".")


if __name__ == "__main__":
    main()

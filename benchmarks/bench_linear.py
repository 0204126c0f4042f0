"""Speed of the linear analysis, measured side by side in one run (not a timed test).

Targets (issue 2): critical loads of one parameter set under 2 ms (median), of a 16-link
chain under 50 ms (issue 7); a 1000 x 1000
stability map (P x c) under 10 s, at least 50x faster than a plain Python loop calling
``numpy.linalg.eigvals`` point by point; ``reut critical --json`` from a cold start under 1 s.

The plain loop is timed on a random subset of the map's points and scaled per point, so that
the run takes seconds rather than minutes; the ratio is per point, same points, same run.

    python benchmarks/bench_linear.py [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

import reut
from reut.linear import damping_matrix, load_matrix, mass_matrix, stiffness_matrix


def bench_critical(col, repeat: int) -> float:
    reut.critical_loads(col, "reut")
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        reut.critical_loads(col, "reut")
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def plain_loop(col, P, c) -> np.ndarray:
    """The baseline: one numpy.linalg.eigvals call per (P, c) point."""
    M, K, L = mass_matrix(col), stiffness_matrix(col), load_matrix(col, "reut")
    Minv = np.linalg.inv(M)
    C1 = damping_matrix(col.replace(c1=1.0, c2=1.0))
    out = np.empty((len(P), 4), complex)
    for i, (p, cc) in enumerate(zip(P, c, strict=True)):
        A = np.zeros((4, 4))
        A[:2, 2:] = np.eye(2)
        A[2:, :2] = -Minv @ (K + p * L)
        A[2:, 2:] = -Minv @ (cc * C1)
        out[i] = np.linalg.eigvals(A)
    return out


def bench_chains(quick: bool) -> None:
    """Critical loads of 16-link chains (issue 7: target < 50 ms), the Ziegler follower load.

    Beck's column discretised by :func:`reut.continuum.rod_chain` (undamped, and with
    Kelvin-Voigt damping, which adds the exact Hopf search on the 496 x 496 bialternate sum),
    over the default load range; the two-link column above is the exact polynomial method.
    """
    from reut.continuum import rod_chain

    for label, chain in (("16 links, undamped", rod_chain(16)),
                         ("16 links, damped", rod_chain(16, eta_I=1e-3))):
        reut.critical_loads(chain, "ziegler")
        times = []
        for _ in range(3 if quick else 7):
            t = time.perf_counter()
            cl = reut.critical_loads(chain, "ziegler")
            times.append(time.perf_counter() - t)
        med = statistics.median(times)
        print(f"critical loads, {label}: median {med * 1e3:.1f} ms (target < 50 ms: "
              f"{'met' if med < 0.05 else 'NOT met'}); first flutter "
              f"{cl.first('flutter'):.4f} EI/L^2")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    args = ap.parse_args()
    col = reut.Column.preset("bigoni2020")
    n_side = 1000
    sample = 5000 if args.quick else 20000

    print("reut linear benchmarks (bigoni2020, Reut load)")
    t_d = bench_critical(col, 200 if args.quick else 1000)
    t_u = bench_critical(col.replace(c1=0.0, c2=0.0), 200 if args.quick else 1000)
    print(f"critical loads, damped:   median {t_d * 1e3:.3f} ms  (target < 2 ms: "
          f"{'met' if t_d < 2e-3 else 'NOT met'})")  # fmt: skip
    print(f"critical loads, undamped: median {t_u * 1e3:.3f} ms")
    bench_chains(args.quick)

    P = np.linspace(-10.0, 30.0, n_side)
    c = np.linspace(0.0, 0.05, n_side)
    t = time.perf_counter()
    reut.stability_map(col, "reut", P=P[:3, None], c1=c[None, :3], c2=c[None, :3])
    t_compile = time.perf_counter() - t
    runs = []
    for _ in range(3):
        t = time.perf_counter()
        m = reut.stability_map(col, "reut", P=P[:, None], c1=c[None, :], c2=c[None, :])
        runs.append(time.perf_counter() - t)
    t_map = statistics.median(runs)
    rng = np.random.default_rng(0)
    idx = rng.integers(0, n_side, size=(sample, 2))
    t = time.perf_counter()
    ref = plain_loop(col, P[idx[:, 0]], c[idx[:, 1]])
    t_loop = (time.perf_counter() - t) / sample * n_side**2
    # same answers on the sampled points
    worst = max(
        np.max(np.min(np.abs(m.eigenvalues[i, j][:, None] - ref[k][None, :]), axis=1))
        / np.abs(ref[k]).max()
        for k, (i, j) in enumerate(idx[:500])
    )
    print(f"stability map {n_side}x{n_side}: median of 3 {t_map:.3f} s (target < 10 s; "
          f"first call incl. compile/cache load {t_compile:.2f} s)")  # fmt: skip
    print(f"plain Python loop of numpy.linalg.eigvals: {t_loop:.1f} s for the same map "
          f"(timed on {sample} points)")  # fmt: skip
    ratio = t_loop / t_map
    print(
        f"speed-up batched / loop: {ratio:.0f}x  (target >= 50x: "
        f"{'met' if ratio >= 50 else 'NOT met'}); max rel. eigenvalue difference {worst:.1e}"
    )

    cold = []
    for _ in range(3 if args.quick else 7):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "reut.cli", "critical", "--json"], check=True,
                       capture_output=True)  # fmt: skip
        cold.append(time.perf_counter() - t)
    t_cold = statistics.median(cold)
    bare = []
    for _ in range(3 if args.quick else 7):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True, capture_output=True)
        bare.append(time.perf_counter() - t)
    print(
        f"`reut critical --json` cold start: median {t_cold:.3f} s wall (target < 1 s: "
        f"{'met' if t_cold < 1 else 'NOT met'}); bare interpreter {statistics.median(bare):.3f} s"
    )


if __name__ == "__main__":
    main()

"""Speed of a sweep against the C reference run serially, measured side by side in one run.

The problem is issue 9's yardstick: the bigoni2020 column under the friction load, P0 = 1 ..
40 N (``--points`` values, default 1000), from alpha1 = alpha2 = -0.2 rad at rest, 10 s each,
rtol 1e-8, atol 1e-10, on every core of this machine (``--workers``, default all).

First the sweeps' kernels are compiled, or loaded from numba's cache, in a process of their
own (8-point sweeps of the same runs, timed and printed): after an upgrade of reut the first sweep
compiles them (about 10 s for each kind of run), once, and that is not the speed of a sweep.
The sweeps timed below run in this process, whose first sweep starts its fork server.

1. the C reference ``benchmarks/c/dopri_ref.c`` (the regularised law, Dormand-Prince, as in
   ``bench_simulate.py``), one run per point, serially: timed on every ``--c-every``-th point
   (default 10: 100 of the 1000), and the sum scaled by ``--c-every`` to the whole sweep
   (``--c-every 1`` times every point). Those points are timed in five blocks (every fifth
   of them each, so that each block spans the range of P0), one before each sweep below and
   one after the last, and each sweep's ratio is given twice: against all the blocks, and
   against the two blocks timed just before and just after it (this machine's speed moves by
   up to 2x within minutes, not always for both programs alike). Without a C compiler this
   is skipped with one line saying why;
2. :func:`reut.sweep` with the default method (Rodas5P for the regularised law), the whole
   call: worker start, the runs, the classification of each run and the dataset;
3. the same sweep with exact Coulomb stick-slip (``law="coulomb"``, ``mu_s = mu_d``), timed
   :data:`COULOMB_REPEATS` times in a row and the median counted (a sweep of a second or two,
   whose single timing one burst of the machine's load can move by half);
4. load balancing: the default (interleaved tasks) against contiguous tasks of neighbouring
   points, same sweep, same workers, both after the first sweep of the process (the fork
   server then started, its kernel loaded), so that they differ in the balance alone;
5. the cost per point of a 10^5-point linear stability chart (:func:`reut.stability_map` over
   316 x 316 points of (P, c)).

Usage: ``python benchmarks/bench_sweep.py [--points N] [--c-every K] [--workers W] [--json]``
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import c_reference

A0, T_END, RTOL, ATOL = (-0.2, -0.2), 10.0, 1e-8, 1e-10


#: Timings of the exact-Coulomb sweep in a row, their median counted (a short sweep: one burst
#: of the machine's load can take a single timing's whole length).
COULOMB_REPEATS = 3

#: The C reference's timed points are cut into this many blocks (every fifth point each), timed
#: one before each of the four sweeps and one after the last: each sweep's ratio is also taken
#: against the two blocks timed just before and just after it.
C_BLOCKS = 5


def time_c(built, points) -> dict | str:
    """Time the C reference once on each of ``points`` (P0 [N]), serially: the seconds, the
    final states in the order of ``points``, or why it could not run."""
    total, states = 0.0, []
    for P0 in points:
        res = c_reference.run(built, 1, float(P0), RTOL, ATOL, T_END, A0)
        if isinstance(res, str):
            return res
        total += res["seconds"]
        states.append(res["final_state"])
    return {"seconds": total, "final_states": states}


def c_figures(loads: np.ndarray, picked: np.ndarray, blocks: list) -> dict:
    """The C reference's figures from its timed blocks (:data:`C_BLOCKS`, each a dict of
    :func:`time_c` with its ``points``): the whole sweep's serial time estimated from all of
    them, and from each pair of neighbouring blocks (the sweep timed between them)."""
    total = sum(b["seconds"] for b in blocks)
    state = {float(P): st for b in blocks for P, st in zip(b["points"], b["final_states"],
                                                          strict=True)}
    around = [(a["seconds"] + b["seconds"]) * loads.size / (len(a["points"]) + len(b["points"]))
              for a, b in zip(blocks[:-1], blocks[1:], strict=True)]
    return {"timed_points": int(picked.size), "seconds_timed": total,
            "seconds_estimate": total * loads.size / picked.size, "picked": picked.tolist(),
            "final_states": [state[float(P)] for P in picked],
            "block_seconds": [b["seconds"] for b in blocks],
            "estimates_around_each_sweep": around}


def run_sweep(loads: np.ndarray, workers: int, law: str, balance: str = "interleave") -> dict:
    from reut import Column, FrictionReut, sweep

    column = Column.preset("bigoni2020")
    t0 = time.perf_counter()
    ds = sweep(column, FrictionReut(P0=1.0, law=law), A0, grid={"P0": loads}, t_end=T_END,
               rtol=RTOL, atol=ATOL, workers=workers, balance=balance, progress=False)
    seconds = time.perf_counter() - t0
    outcomes, counts = np.unique(ds["outcome"].values, return_counts=True)
    return {"seconds": seconds, "law": law, "balance": balance,
            "outcomes": {str(o): int(c) for o, c in zip(outcomes, counts, strict=True)},
            "n_steps_total": int(ds["n_steps"].sum()), "dataset": ds}


_COMPILE = r"""
import sys, time
import numpy as np
from reut import Column, FrictionReut, sweep
t0 = time.perf_counter()
for law in ("martins", "coulomb"):  # 10 s runs: every loop of their summaries runs too
    sweep(Column.preset("bigoni2020"), FrictionReut(P0=1.0, law=law), (-0.2, -0.2),
          grid={"P0": np.linspace(1.0, 40.0, 8)}, t_end=10.0, workers=int(sys.argv[1]),
          progress=False)
print(time.perf_counter() - t0)
"""


def compile_kernels(workers: int) -> float:
    """Compile (or load) the sweeps' kernels in a process of their own, on 8-point sweeps of
    the timed runs [s] (10 s each, so that the loops of their summaries, which a run too short
    to classify does not reach, compile too): numba's cache then holds them, so that the
    first sweep timed here measures
    a new process's start (its fork server, the kernels loaded from the cache), not a
    compilation that happens once per installed version."""
    import subprocess
    import sys
    import warnings

    done = subprocess.run([sys.executable, "-W", "ignore", "-c", _COMPILE, str(workers)],
                          capture_output=True, text=True, timeout=900)
    if done.returncode != 0:
        warnings.warn(f"compiling the kernels beforehand failed: {done.stderr[-300:]}",
                      stacklevel=2)
        return float("nan")
    return float(done.stdout.split()[-1])


def run_linear() -> dict:
    from reut import Column, stability_map

    column = Column.preset("bigoni2020")
    P = np.linspace(0.0, 40.0, 316)
    c = np.geomspace(1e-5, 1e-1, 316)
    stability_map(column, "reut", P[:3, None], c1=c[None, :3], c2=c[None, :3])  # compile
    t0 = time.perf_counter()
    m = stability_map(column, "reut", P[:, None], c1=c[None, :], c2=c[None, :])
    seconds = time.perf_counter() - t0
    return {"points": int(m.regime.size), "seconds": seconds,
            "seconds_per_point": seconds / m.regime.size}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000, help="values of P0 in 1..40 N")
    ap.add_argument("--c-every", type=int, default=10,
                    help="time the C reference on every K-th point (scaled to all)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    loads = np.linspace(1.0, 40.0, args.points)

    compile_seconds = compile_kernels(args.workers)
    from reut import Column

    picked = loads[::max(1, args.c_every)]
    # each block spread over the range of P0 (fewer blocks when fewer points are timed)
    parts = [picked[k::C_BLOCKS] for k in range(min(C_BLOCKS, picked.size))]
    blocks: list = []
    with tempfile.TemporaryDirectory(prefix="reut-bench-c-") as build:
        built = c_reference.build(Path(build), Column.preset("bigoni2020"))
        skipped = built if isinstance(built, str) else None

        def c_block() -> None:  # the next block of the C reference, unless it cannot run
            nonlocal skipped
            if skipped is None and len(blocks) < len(parts):
                res = time_c(built, parts[len(blocks)])
                if isinstance(res, str):
                    skipped = res
                else:
                    blocks.append({**res, "points": parts[len(blocks)].tolist()})

        c_block()
        ros = run_sweep(loads, args.workers, "martins")
        c_block()
        # the exact-Coulomb sweep, a second or two, is timed COULOMB_REPEATS times in a row
        # (each the same: the fork server kept, new workers), the median counted: one burst
        # of this machine's load moved a single timing from 1.45 to 2.3 s
        tries = [run_sweep(loads, args.workers, "coulomb") for _ in range(COULOMB_REPEATS)]
        cou = sorted(tries, key=lambda r: r["seconds"])[len(tries) // 2]
        cou["repeats"] = [r["seconds"] for r in tries]
        c_block()
        contiguous = run_sweep(loads, args.workers, "martins", "contiguous")
        c_block()
        # the same interleaved sweep again: like the contiguous one, it finds the fork server
        # started and its kernel loaded, so that the two compare the balance alone
        warm = run_sweep(loads, args.workers, "martins")
        c_block()
    c = c_figures(loads, picked, blocks) if skipped is None else None
    lin = run_linear()
    agree = None
    if c is not None:  # the same runs: reut's final states beside C's at the timed points
        ds = ros["dataset"]
        mine = np.array([[float(ds[f"final_{v}"].sel(P0=P)) for v in
                          ("alpha1", "alpha2", "omega1", "omega2")] for P in c["picked"]])
        agree = float(np.max(np.abs(mine - np.array(c["final_states"]))))
    for r in (ros, cou, contiguous, warm, *tries):
        r.pop("dataset", None)
    fig = {"points": int(loads.size), "workers": args.workers, "c_reference": c,
           "c_reference_skipped": skipped, "rodas5p": ros, "coulomb": cou,
           "contiguous_tasks": contiguous, "rodas5p_second_sweep": warm, "linear_chart": lin,
           "final_state_difference_reut_c": agree, "compile_seconds": compile_seconds}
    if c is not None:
        fig["ratio_c_over_rodas5p"] = c["seconds_estimate"] / ros["seconds"]
        fig["ratio_c_over_coulomb"] = c["seconds_estimate"] / cou["seconds"]
        fig["ratio_c_over_rodas5p_second_sweep"] = c["seconds_estimate"] / warm["seconds"]
        # the C blocks just before and after each sweep (all of them where fewer were timed)
        near = c["estimates_around_each_sweep"]
        near = near + [c["seconds_estimate"]] * (4 - len(near))
        fig["ratios_against_the_c_blocks_around"] = {
            "rodas5p": near[0] / ros["seconds"], "coulomb": near[1] / cou["seconds"],
            "rodas5p_contiguous": near[2] / contiguous["seconds"],
            "rodas5p_second_sweep": near[3] / warm["seconds"]}
    fig["ratio_contiguous_over_interleaved"] = contiguous["seconds"] / warm["seconds"]
    if args.json:
        print(json.dumps(fig, indent=2))
        return 0
    print(f"bench_sweep: bigoni2020, friction, P0 = 1..40 N ({loads.size} points), alpha0 = "
          f"{A0} rad, {T_END} s each, rtol {RTOL:g}, atol {ATOL:g}; {args.workers} workers")
    print(f"  kernels compiled or loaded beforehand in a process of their own: "
          f"{compile_seconds:.1f} s (numba's cache; the first sweep below is a new process's, "
          "with its fork server's start and the kernels' load from the cache)")
    if c is not None:
        print(f"  C reference, serial        {c['seconds_estimate']:8.2f} s  (timed on "
              f"{c['timed_points']} points, {c['seconds_timed']:.2f} s, scaled x"
              f"{loads.size / c['timed_points']:.3g})  [benchmarks/c/dopri_ref.c]")
        print(f"  final states reut (rodas5p) - C at those points: {agree:.2g} (max abs)")
    else:
        print(f"  C reference: SKIPPED, {skipped}; the ratios to C are not measured")
    for label, r in (("reut.sweep, default method", ros), ("reut.sweep, exact Coulomb", cou),
                     ("  ... contiguous tasks", contiguous),
                     ("  ... interleaved, again", warm)):
        print(f"  {label:<27}{r['seconds']:8.2f} s  outcomes {r['outcomes']}, "
              f"{r['n_steps_total']} steps")
        if r is cou:
            print(f"    (the median of {len(cou['repeats'])} in a row: "
                  f"{', '.join(f'{x:.2f}' for x in cou['repeats'])} s)")
    if c is not None:
        print(f"ratio C / sweep (rodas5p)    {fig['ratio_c_over_rodas5p']:6.1f}x  (target >= 25x)")
        print(f"ratio C / sweep (coulomb)    {fig['ratio_c_over_coulomb']:6.1f}x  "
              "(target >= 100x)")
        print(f"ratio C / second rodas5p sweep of the process (fork server kept) "
              f"{fig['ratio_c_over_rodas5p_second_sweep']:6.1f}x")
        near = fig["ratios_against_the_c_blocks_around"]
        print(f"  the same against the C blocks timed just before and after each sweep (this "
              f"machine's speed moves within minutes): rodas5p {near['rodas5p']:.1f}x (target "
              f">= 25x), coulomb {near['coulomb']:.1f}x (target >= 100x), second rodas5p "
              f"sweep {near['rodas5p_second_sweep']:.1f}x")
    print(f"load balancing: contiguous / interleaved tasks "
          f"{fig['ratio_contiguous_over_interleaved']:.2f}x the time (both sweeps after the "
          "first of the process)")
    print(f"linear chart: {lin['points']} points in {lin['seconds']:.3f} s, "
          f"{lin['seconds_per_point'] * 1e6:.2f} us per point")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

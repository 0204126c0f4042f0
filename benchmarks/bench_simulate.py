"""Speed of one frictional simulation against the C reference and scipy, in one run.

The problem is the issue's yardstick: the bigoni2020 column under the regularised friction
load, P0 = 15 N, from alpha1 = alpha2 = -0.2 rad at rest, 10 s, rtol 1e-8, atol 1e-10.

Measured side by side in this one process (ratios, so that the machine cancels out):

1. the project's C reference ``benchmarks/c/dopri_ref.c`` (a plain-C clone of scipy's RK45
   step hard-coded for this problem, see its header), built here with ``cc -O2`` (``$CC``,
   ``cc``, ``gcc`` or ``clang``) into a temporary folder, never into the repository, with the
   preset's parameters passed as ``-D`` constants. Its final state and step count must agree
   with reut's within ``c_reference.AGREE_TOL`` and ``STEPS_TOL`` (printed; else the run
   fails): the ratio compares the same run. Without a C compiler, or when the build fails,
   this comparison is skipped with one line saying why, and the rest still runs;
2. :func:`reut.simulate` (wall time of the whole call, and the integration alone);
3. ``scipy.integrate.solve_ivp(method="RK45")`` with the plain Python right-hand side
   :func:`reut.dynamics.make_rhs`, timed on the first ``--scipy-span`` seconds (default 1 s)
   and scaled to 10 s by the ratio of right-hand-side evaluations (the cost of a Python RK45
   is proportional to them); ``--scipy-span 10`` times the full run.

Compilation is timed apart, in a fresh process with an empty numba cache, and a second fresh
process checks that it loads the kernel from that cache instead of compiling it again.

Usage: ``python benchmarks/bench_simulate.py [--repeat N] [--scipy-span S] [--json]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import c_reference

P0, A0, T_END, RTOL, ATOL = 15.0, (-0.2, -0.2), 10.0, 1e-8, 1e-10

_PROBE = r"""
import json, time
t0 = time.perf_counter()
from reut import _codegen
from reut.integrate import DormandPrince45
DormandPrince45().compile()
stats = next(m for m in _codegen._MODULES.values() if m is not None).integrate.stats
print(json.dumps({"seconds": time.perf_counter() - t0,
                  "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def run_c(build: Path, repeat: int) -> dict | str:
    """Build and time the C reference on the benchmark's problem; its figures, or why not."""
    from reut import Column

    built = c_reference.build(build, Column.preset("bigoni2020"))
    if isinstance(built, str):
        return built
    res = c_reference.run(built, repeat, P0, RTOL, ATOL, T_END, A0)
    if isinstance(res, dict):
        res["compiler"] = f"{built.compiler} {' '.join(c_reference.C_FLAGS)}"
    return res


def run_reut(repeat: int) -> dict:
    from reut import Column, FrictionReut, simulate

    column = Column.preset("bigoni2020")
    load = FrictionReut(P0=P0)
    simulate(column, load, A0, t_end=0.01, method="dopri5")  # load the kernel outside the timings
    walls, solves = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        tr = simulate(column, load, A0, t_end=T_END, rtol=RTOL, atol=ATOL, method="dopri5")
        walls.append(time.perf_counter() - t0)
        solves.append(tr.solve_seconds)
    return {"seconds": statistics.median(walls), "solve_seconds": statistics.median(solves),
            "n_steps": tr.n_steps, "n_rejected": tr.n_rejected, "n_rhs": tr.n_rhs,
            "band_fraction": tr.band_fraction, "outcome": tr.outcome,
            "final_time": float(tr.final_time), "final_state": list(tr.final_state)}


def run_scipy(span: float) -> dict:
    from scipy.integrate import solve_ivp

    from reut import Column, FrictionReut
    from reut.dynamics import make_rhs

    f = make_rhs(Column.preset("bigoni2020"), FrictionReut(P0=P0))
    t0 = time.perf_counter()
    sol = solve_ivp(f, (0.0, span), [*A0, 0.0, 0.0], method="RK45", rtol=RTOL, atol=ATOL)
    return {"seconds": time.perf_counter() - t0, "span": span, "n_rhs": int(sol.nfev),
            "n_steps": int(sol.t.size - 1), "final_state": sol.y[:, -1].tolist()}


def run_chain16(repeat: int) -> dict:
    """A 16-link chain under a dead load, 10 s (issue 7: timed); the generic compiled kernel."""
    from reut import Dead, simulate
    from reut.continuum import rod_chain

    chain = rod_chain(16, EI=0.05, mass_per_length=0.3, length=0.5, eta_I=1e-4)
    load = Dead(0.1)
    a0 = tuple(0.05 * np.sin(np.linspace(0.2, 1.0, 16)))
    simulate(chain, load, a0, t_end=0.01)
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        tr = simulate(chain, load, a0, t_end=T_END, rtol=RTOL, atol=ATOL)
        walls.append(time.perf_counter() - t0)
    return {"seconds": statistics.median(walls), "n_steps": tr.n_steps, "n_rhs": tr.n_rhs,
            "outcome": tr.outcome}


def run_rosenbrock(repeat: int) -> dict:
    """Rodas5P and RODAS4 (issue 8) on the same 15 N run: whole ``simulate`` calls at rtol
    1e-8 and 1e-6 against a tight reference (rtol 1e-11), and the cost as eps shrinks,
    Dormand-Prince beside it."""
    from reut import Column, FrictionReut, simulate

    column = Column.preset("bigoni2020")

    def timed(method, rtol, eps=None, n=repeat):
        col = column if eps is None else column.replace(eps=eps)
        load = FrictionReut(P0=P0)
        simulate(col, load, A0, t_end=0.01, method=method)
        walls, solves = [], []
        for _ in range(n):
            t0 = time.perf_counter()
            tr = simulate(col, load, A0, t_end=T_END, rtol=rtol, atol=ATOL * rtol / RTOL,
                          method=method)
            walls.append(time.perf_counter() - t0)
            solves.append(tr.solve_seconds)
        return statistics.median(walls), statistics.median(solves), tr

    _, _, ref = timed("rodas5p", 1e-11, n=1)
    out = {"reference_amplitude_alpha1": ref.amplitude_alpha1, "reference_period": ref.period}
    for method in ("rodas5p", "rodas4"):
        for rtol in (1e-8, 1e-6):
            sec, solve, tr = timed(method, rtol)
            out[f"{method}_rtol_{rtol:g}"] = {
                "seconds": sec, "solve_seconds": solve, "n_steps": tr.n_steps,
                "outcome": tr.outcome,
                "amplitude_error": abs(tr.amplitude_alpha1 - ref.amplitude_alpha1),
                "period_error": abs(tr.period - ref.period)}
    for eps in (0.04, 0.01, 0.0025):
        for method in ("rodas5p", "dopri5"):
            sec, _, tr = timed(method, RTOL, eps, n=max(1, repeat // 3))
            out[f"eps_{eps:g}_{method}"] = {"seconds": sec, "n_steps": tr.n_steps}
    return out


def run_coulomb(repeat: int) -> dict:
    """Exact Coulomb stick-slip (issue 8, ``law="coulomb"``) on the 15 N run, whole
    ``simulate`` calls, against the regularised law's eps -> 0 limit of docs/dynamics.md."""
    from reut import Column, FrictionReut, simulate

    column = Column.preset("bigoni2020")
    load = FrictionReut(P0=P0, law="coulomb")
    simulate(column, load, A0, t_end=0.01)
    walls, solves = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        tr = simulate(column, load, A0, t_end=T_END, rtol=RTOL, atol=ATOL)
        walls.append(time.perf_counter() - t0)
        solves.append(tr.solve_seconds)
    return {"seconds": statistics.median(walls), "solve_seconds": statistics.median(solves),
            "n_steps": tr.n_steps, "switches": tr.switches, "stick_fraction": tr.stick_fraction,
            "amplitude_alpha1": tr.amplitude_alpha1, "period": tr.period}


def run_paired(build: Path, rounds: int) -> dict | str:
    """Issue 8's ratios in rounds: in each, the C reference once, then each of reut's timed
    runs (whole ``simulate`` calls) twice, the second timed, back to back, as the C
    reference times its second run in its process; the ratio of each round, and their
    median, min and max. This machine's speed changes by up to 2x within minutes, so that two
    medians taken a minute apart (the lines above) can differ by that much; within a round of
    about a second they share the machine's speed, and the ratio does not depend on it."""
    from reut import Column, FrictionReut, simulate

    column = Column.preset("bigoni2020")
    build.mkdir(exist_ok=True)
    built = c_reference.build(build, column)
    if isinstance(built, str):
        return built
    runs = {"rodas5p_rtol_1e-08": (FrictionReut(P0=P0), "rodas5p", RTOL),
            "rodas5p_rtol_1e-06": (FrictionReut(P0=P0), "rodas5p", 1e-6),
            "coulomb": (FrictionReut(P0=P0, law="coulomb"), None, RTOL)}
    for load, method, _ in runs.values():  # the kernels loaded outside the timings
        simulate(column, load, A0, t_end=0.01, method=method)
    ratios = {name: [] for name in runs} | {"rodas5p_rtol_1e-08_integration": []}
    for _ in range(rounds):
        c = c_reference.run(built, 1, P0, RTOL, ATOL, T_END, A0)
        if isinstance(c, str):
            return c
        for name, (load, method, rtol) in runs.items():
            for _ in range(2):  # the second timed: warm, as the C reference's timed run is
                t0 = time.perf_counter()
                tr = simulate(column, load, A0, t_end=T_END, rtol=rtol,
                              atol=ATOL * rtol / RTOL, method=method)
                seconds = time.perf_counter() - t0
            ratios[name].append(c["seconds"] / seconds)
            if name == "rodas5p_rtol_1e-08":
                ratios[name + "_integration"].append(c["seconds"] / tr.solve_seconds)
    return {name: {"median": statistics.median(r), "min": min(r), "max": max(r)}
            for name, r in ratios.items()} | {"rounds": rounds}


def probe_cache() -> dict:
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        env["REUT_CACHE_DIR"] = cache
        runs = [json.loads(subprocess.run([sys.executable, "-c", _PROBE], env=env, check=True,
                                          capture_output=True, text=True).stdout)
                for _ in range(2)]
    return {"compile_seconds": runs[0]["seconds"], "first_misses": runs[0]["misses"],
            "cached_load_seconds": runs[1]["seconds"], "second_hits": runs[1]["hits"],
            "second_misses": runs[1]["misses"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="timed runs of each (median)")
    ap.add_argument("--scipy-span", type=float, default=1.0,
                    help="seconds of motion timed with scipy (scaled to 10 s); 10 = full run")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)

    cache = probe_cache()
    with tempfile.TemporaryDirectory(prefix="reut-bench-c-") as build:
        c = run_c(Path(build), args.repeat)
        paired = run_paired(Path(build) / "paired", args.repeat) if not isinstance(c, str) \
            else c
    c_skip = c if isinstance(c, str) else None
    c = None if c_skip else c
    reut = run_reut(args.repeat)
    sp = run_scipy(min(args.scipy_span, T_END))
    ch16 = run_chain16(max(1, args.repeat // 3))
    ros = run_rosenbrock(max(3, args.repeat // 2))
    cou = run_coulomb(args.repeat)
    scale = reut["n_rhs"] / sp["n_rhs"] if sp["span"] < T_END else 1.0
    sp["seconds_10s_estimate"] = sp["seconds"] * scale
    agree = same = agreement = None
    if c is not None:
        agree = c_reference.difference(reut["final_state"], c["final_state"])
        same, agreement = c_reference.same_run(reut, c)
    hit = cache["second_hits"] >= 1 and cache["second_misses"] == 0
    fig = {
        "problem": {"P0_N": P0, "alpha0_rad": A0, "t_end_s": T_END, "rtol": RTOL,
                    "atol": ATOL},
        "c_reference": c, "c_reference_skipped": c_skip, "reut": reut, "scipy_rk45": sp,
        "numba_cache": cache, "chain16_dead_10s": ch16, "rosenbrock": ros,
        "coulomb": cou, "paired_rounds": paired,
        "ratio_reut_over_c": reut["seconds"] / c["seconds"] if c else None,
        "ratio_reut_solve_over_c": reut["solve_seconds"] / c["seconds"] if c else None,
        "ratio_scipy_over_reut": sp["seconds_10s_estimate"] / reut["seconds"],
        "final_state_difference_reut_c": agree,
        "final_state_tolerance_reut_c": c_reference.AGREE_TOL,
        "n_steps_tolerance_reut_c": c_reference.STEPS_TOL,
        "same_run_reut_c": same,
    }
    status = 0 if hit and same is not False else 1
    if args.json:
        print(json.dumps(fig, indent=2))
        return status
    print(f"bench_simulate: bigoni2020, friction P0 = {P0} N, alpha0 = {A0} rad, "
          f"{T_END} s, rtol {RTOL:g}, atol {ATOL:g}; median of {args.repeat} runs")
    if c is not None:
        label = f"C reference ({c['compiler']})"
        print(f"  {label:<26}{c['seconds'] * 1e3:9.1f} ms  "
              f"{c['n_steps']} steps ({c['n_rejected']} rejected), {c['n_rhs']} rhs, "
              f"{c['status']}  [benchmarks/c/dopri_ref.c]")
    else:
        print(f"  C reference: SKIPPED, {c_skip}; the reut / C ratios are not measured")
    print(f"  reut.simulate (wall)      {reut['seconds'] * 1e3:9.1f} ms  {reut['n_steps']} "
          f"steps ({reut['n_rejected']} rejected), {reut['n_rhs']} rhs, outcome "
          f"{reut['outcome']}")
    print(f"  reut integration only     {reut['solve_seconds'] * 1e3:9.1f} ms")
    how = ("full run" if scale == 1.0 else
           f"timed on {sp['span']:g} s ({sp['n_rhs']} rhs, {sp['seconds']:.2f} s), scaled by "
           f"the rhs count x{scale:.1f}")
    print(f"  scipy RK45, Python rhs    {sp['seconds_10s_estimate']:9.2f} s   {how}")
    print(f"  steps in the friction band |v_rel| < eps v_p: {100 * reut['band_fraction']:.2f} %"
          f"; mean step {T_END / reut['n_steps']:.3g} s")
    if c is not None:
        verdict = "same run" if same else "DIFFERENT RUNS: the ratio below is not like-for-like"
        print(f"  {agreement}: {verdict}")
    print(f"  16-link chain, dead load, 10 s: {ch16['seconds'] * 1e3:.1f} ms, "
          f"{ch16['n_steps']} steps, {ch16['n_rhs']} rhs, {ch16['outcome']} "
          "(generic kernel, not specialised)")
    if c is not None:
        print(f"ratio reut / C             {fig['ratio_reut_over_c']:6.2f}x   (target <= 1.5x)")
        print(f"ratio reut solve / C       {fig['ratio_reut_solve_over_c']:6.2f}x")
    else:
        print("ratio reut / C             skipped (no C reference, see above)")
    print(f"ratio scipy / reut         {fig['ratio_scipy_over_reut']:6.0f}x   (target >= 100x)")
    print(f"  Rosenbrock methods (issue 8), whole simulate calls; reference rodas5p rtol 1e-11: "
          f"amplitude alpha1 {ros['reference_amplitude_alpha1']:.9f} rad, period "
          f"{ros['reference_period']:.9f} s")
    def verdict(ratio, target):
        return f"target >= {target:g}x: {'met' if ratio >= target else 'NOT met'}"

    for method in ("rodas5p", "rodas4"):
        for rtol in (1e-8, 1e-6):
            r = ros[f"{method}_rtol_{rtol:g}"]
            line = (f"  {method:<7} rtol {rtol:g}: {r['seconds'] * 1e3:6.1f} ms (integration "
                    f"{r['solve_seconds'] * 1e3:5.1f} ms), {r['n_steps']} steps, amplitude error "
                    f"{r['amplitude_error']:.1e} rad, period error {r['period_error']:.1e} s")
            if c is not None:
                ratio = c["seconds"] / r["seconds"]
                line += f"; C / {method} {ratio:5.1f}x"
                if method == "rodas5p" and rtol == 1e-8:  # the default: issue 8's targets,
                    solve = c["seconds"] / r["solve_seconds"]  # "12x (and the whole call 10x)"
                    line += (f" the whole call (issue 8 {verdict(ratio, 10)}), {solve:5.1f}x "
                             f"the integration (issue 8 {verdict(solve, 12)})")
                elif method == "rodas5p":
                    line += f" the whole call (issue 8 {verdict(ratio, 40)})"
            print(line)
    costs = ", ".join(f"eps {e:g}: rodas5p {ros[f'eps_{e:g}_rodas5p']['seconds'] * 1e3:.0f} ms "
                      f"({ros[f'eps_{e:g}_rodas5p']['n_steps']} steps), dopri5 "
                      f"{ros[f'eps_{e:g}_dopri5']['seconds'] * 1e3:.0f} ms"
                      for e in (0.04, 0.01, 0.0025))
    print(f"  cost as eps shrinks: {costs}")
    line = (f"  exact stick-slip (law coulomb, dopri5 modes): {cou['seconds'] * 1e3:.1f} ms "
            f"(integration {cou['solve_seconds'] * 1e3:.1f} ms), {cou['n_steps']} steps, "
            f"{cou['switches']} switches, stick {100 * cou['stick_fraction']:.1f} %, amplitude "
            f"alpha1 {cou['amplitude_alpha1']:.6f} rad (eps -> 0 limit 0.33071), period "
            f"{cou['period']:.6f} s")
    if c is not None:
        ratio = c["seconds"] / cou["seconds"]
        line += (f"; C / stick-slip {ratio:5.1f}x (issue 8 target >= 100x: "
                 f"{'met' if ratio >= 100 else 'NOT met'})")
    print(line)
    if isinstance(paired, dict):
        print(f"  issue 8's ratios in {paired['rounds']} rounds of the C reference and the three "
              "runs back to back (median, min to max; the lines above time each a minute "
              "apart, and this machine's speed moves by up to 2x between them):")
        for name, label, target in (
                ("rodas5p_rtol_1e-08", "rodas5p rtol 1e-8, the whole call", 10),
                ("rodas5p_rtol_1e-08_integration", "rodas5p rtol 1e-8, the integration", 12),
                ("rodas5p_rtol_1e-06", "rodas5p rtol 1e-6, the whole call", 40),
                ("coulomb", "exact stick-slip, the whole call", 100)):
            r = paired[name]
            print(f"    C / {label:<36} {r['median']:6.1f}x ({r['min']:.1f} to {r['max']:.1f}; "
                  f"issue 8 {verdict(r['median'], target)})")
    else:
        print(f"  issue 8's ratios in rounds: skipped, {paired}")
    print(f"compile (fresh cache)      {cache['compile_seconds']:6.2f} s, "
          f"{cache['first_misses']} cache miss(es)")
    print(f"second process             {cache['cached_load_seconds']:6.2f} s, "
          f"{cache['second_hits']} cache hit(s), {cache['second_misses']} miss(es): "
          f"{'cache hit' if hit else 'RECOMPILED'}")
    return status


if __name__ == "__main__":
    sys.exit(main())

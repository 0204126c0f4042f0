"""Time to compute the rig's branches of flutter cycles from the Hopf point (issue 10).

1. the Hopf point of the Reut load with its first Lyapunov coefficient (reut.cycles.hopf_points);
2. the branch of the ideal Reut load from the Hopf point to 15 N (past 7.24 N, where an orbit's
   contact point passes the blade's end, with ``past_blade=True``: the blade taken as long as
   needed);
3. the branch of the regularised friction load (eps of the rig, 0.04) from the Hopf point
   through the paper's 15 N cycle.

Each is timed as a whole (the first call of a process compiles or loads the kernels: a warm-up
run on a short branch comes first and is not counted). The goal: under 10 s each.

Usage: ``python benchmarks/bench_cycles.py [--json]``
"""

from __future__ import annotations

import argparse
import json
import time


def main(argv=None) -> int:
    from reut import Column, FrictionReut, Reut
    from reut.cycles import continue_cycles, hopf_points, orbit_from_hopf

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    rig = Column.preset("bigoni2020")
    hopf = hopf_points(rig, Reut(1.0))[0]
    for load in (Reut(1.0), FrictionReut(P0=1.0)):  # warm-up: compile or load the kernels
        continue_cycles(rig, load, orbit_from_hopf(rig, load, hopf, hopf.P * 1.001),
                        hopf.P * 1.002, hopf=hopf)
    t0 = time.perf_counter()
    hopf = hopf_points(rig, Reut(1.0))[0]
    t_hopf = time.perf_counter() - t0
    out = {"hopf": {**hopf.to_dict(), "seconds": t_hopf}}
    for name, load in (("reut", Reut(1.0)), ("friction", FrictionReut(P0=1.0))):
        t0 = time.perf_counter()
        start = orbit_from_hopf(rig, load, hopf, hopf.P * 1.001)
        br = continue_cycles(rig, load, start, 15.0, hopf=hopf, past_blade=name == "reut")
        sec = time.perf_counter() - t0
        last = br.orbits[-1]
        out[name] = {"seconds": sec, "orbits": len(br.orbits), "stop_reason": br.stop_reason,
                     "last_P": last.P, "last_amplitude_alpha1": last.amplitudes[0],
                     "bifurcations": [(b["type"], b["P"]) for b in br.bifurcations],
                     "unstable": sum(not o.stable for o in br.orbits),
                     "largest_trivial_error": max(o.trivial_error for o in br.orbits)}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    h = out["hopf"]
    print(f"bench_cycles: bigoni2020; Hopf point {h['P']:.6g} N, l1 = {h['first_lyapunov']:.4g} "
          f"1/rad^2 ({h['criticality']}) in {h['seconds']:.3f} s")
    for name in ("reut", "friction"):
        r = out[name]
        print(f"  {name:<9} branch from the Hopf point: {r['seconds']:6.2f} s (goal < 10 s), "
              f"{r['orbits']} orbits, last at {r['last_P']:.6g} N with amplitude "
              f"{r['last_amplitude_alpha1']:.6g} rad; {r['stop_reason']}; "
              f"{[(t, round(P, 4)) for t, P in r['bifurcations']]}; {r['unstable']} unstable "
              "orbits; largest |trivial multiplier - 1| "
              f"{r['largest_trivial_error']:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Build and run the project's C speed reference, ``benchmarks/c/dopri_ref.c``.

The C program is a plain-C clone of scipy's ``RK45`` step hard-coded for one problem (the
column of Eq. (10) under the friction load of Eqs. (32)-(33)); see its header comment. It is
compiled here, where a C compiler exists (``$CC``, else ``cc``, ``gcc``, ``clang`` on the
``PATH``), into a folder the caller gives (a temporary one: never the source tree), with the
column's parameters passed as ``-D`` constants so that the C code and reut cannot run different
columns. Where no compiler is found, or the build or the run fails, the functions return the
reason instead of raising, so that a benchmark can skip the comparison and say why.

Used by ``bench_simulate.py`` and ``tests/test_bench_reference.py``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

C_SOURCE = Path(__file__).resolve().parent / "c" / "dopri_ref.c"
#: Flags of the reference build (the yardstick: plain optimisation, no -march, no fast-math).
C_FLAGS = ("-O2",)
#: Largest difference of the final states [rad, rad/s] between reut's dopri5 and the C reference
#: for them to count as the same run. Rounding alone moves the 10 s benchmark run by about 1e-7
#: (compilers, flags, FMA); a different problem, tableau or step control moves it far more.
AGREE_TOL = 1e-6
#: Largest relative difference of the accepted-step counts for the same run. The final state of
#: the benchmark run is insensitive to the tolerances (the motion is contractive in the friction
#: band: rtol 1e-9 instead of 1e-8 moves it by 2e-8), the step count is not (rtol 0.9e-8 instead
#: of 1e-8 adds 0.3 % steps), so both are checked; rounding alone moves it by about 1e-5.
STEPS_TOL = 1e-3
#: The ``-D`` constants of the C file, by the Column attribute they come from.
_DEFINES = {"REF_L1": "l1", "REF_L2": "l2", "REF_L3": "l3", "REF_RHO1": "rho1",
            "REF_RHO2": "rho2", "REF_RHO3": "rho3", "REF_K1": "k1", "REF_K2": "k2",
            "REF_C1": "c1", "REF_C2": "c2", "REF_VP": "v_p", "REF_EPS": "eps"}


@dataclass(frozen=True)
class Built:
    """A compiled reference: the executable and the command that built it (for the record)."""

    exe: Path
    compiler: str
    command: tuple[str, ...]


def find_compiler() -> str | None:
    """The C compiler to use: ``$CC`` if it names one on the PATH, else cc, gcc or clang."""
    names = [os.environ["CC"]] if os.environ.get("CC") else []
    for name in [*names, "cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path is not None:
            return path
    return None


def build(build_dir: Path, column) -> Built | str:
    """Compile the reference for ``column`` into ``build_dir``; the Built, or why not (a str)."""
    if not C_SOURCE.is_file():
        return f"C source {C_SOURCE} is missing"
    if column.m_hinge != 0.0 or column.m_tip != 0.0:
        return "the C reference models no point masses (m_hinge, m_tip must be 0)"
    if not (column.v_p or 0.0) > 0.0 or column.eps is None:
        return "the C reference needs the rig's v_p > 0 and eps"
    cc = find_compiler()
    if cc is None:
        return "no C compiler found ($CC, cc, gcc, clang)"
    exe = Path(build_dir) / "dopri_ref"
    defines = [f"-D{macro}={float(getattr(column, attr))!r}"
               for macro, attr in _DEFINES.items()]
    cmd = (cc, *C_FLAGS, *defines, "-o", str(exe), str(C_SOURCE), "-lm")
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"C compiler {cc} could not run: {exc}"
    if done.returncode != 0 or not exe.is_file():
        first = (done.stderr.strip().splitlines() or ["(no message)"])[0]
        return f"compiling {C_SOURCE.name} with {cc} failed (exit {done.returncode}): {first}"
    return Built(exe, Path(cc).name, cmd)


def run(built: Built, repeat: int, P0: float, rtol: float, atol: float, t_end: float,
        alpha0: tuple[float, float]) -> dict | str:
    """Run the reference (one untimed run, then ``repeat`` timed); its figures, or why not.

    The figures: ``seconds`` (median per run), ``seconds_min``, ``n_rhs``, ``n_steps``,
    ``n_rejected``, ``n_band``, ``status``, ``final_time``, ``final_state``.
    """
    args = [str(built.exe), str(int(repeat)), repr(float(P0)), repr(float(rtol)),
            repr(float(atol)), repr(float(t_end)), repr(float(alpha0[0])),
            repr(float(alpha0[1]))]
    try:
        done = subprocess.run(args, capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"the C reference could not run: {exc}"
    if done.returncode != 0:
        return (f"the C reference failed (exit {done.returncode}): "
                f"{done.stderr.strip()[:200] or '(no message)'}")
    try:
        return json.loads(done.stdout)
    except ValueError:
        return f"the C reference printed no figures: {done.stdout.strip()[:200]!r}"


def difference(reut_state, c_state) -> float:
    """Largest absolute difference of two final states [rad, rad/s]."""
    return max(abs(float(a) - float(b)) for a, b in zip(reut_state, c_state, strict=True))


def same_run(reut: dict, c: dict) -> tuple[bool, str]:
    """Whether reut's figures and the C reference's describe the same run, and how close.

    Both dicts hold ``final_state``, ``final_time`` and ``n_steps``; the run is the same when
    the final states and times differ by at most :data:`AGREE_TOL` and the accepted-step
    counts by at most :data:`STEPS_TOL` (relative).
    """
    d_state = difference(reut["final_state"], c["final_state"])
    d_time = abs(float(reut["final_time"]) - float(c["final_time"]))
    d_steps = abs(reut["n_steps"] - c["n_steps"]) / max(1, c["n_steps"])
    ok = d_state <= AGREE_TOL and d_time <= AGREE_TOL and d_steps <= STEPS_TOL
    how = (f"final state reut - C {d_state:.2g} (max abs, rad and rad/s; tolerance "
           f"{AGREE_TOL:g}), final time {d_time:.2g} s, accepted steps {reut['n_steps']} vs "
           f"{c['n_steps']} ({100 * d_steps:.3f} %, tolerance {100 * STEPS_TOL:g} %)")
    return ok, how

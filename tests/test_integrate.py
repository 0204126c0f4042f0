"""The step-level integrator seam: a vector field, one step of a tableau, the controller, and
the compiled driver built from the same pieces; a second tableau (RK23) against scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import reut
from reut.integrate import BogackiShampine32, DormandPrince45, VectorField


@pytest.fixture
def rig():
    return reut.Column.preset("bigoni2020")


def test_python_steps_reproduce_the_compiled_driver(rig):
    """Stepping by hand with step() and propose() follows the driver step for step."""
    load = reut.Reut(8.0)
    field = VectorField(rig, load)
    y = np.array([0.05, -0.02, 0.0, 0.0])
    f = field(0.0, y)
    method = DormandPrince45()
    h, t, rejected, n = 1e-3, 0.0, False, 0
    while n < 40:
        st = method.step(field, y, f, h, rtol=1e-8, atol=1e-10)
        accepted, h_new = method.propose(st.error, h, rejected)
        if accepted:
            t, y, f, n, rejected = t + h, st.y, st.f, n + 1, False
        else:
            rejected = True
        h = h_new
    from reut.integrate import Problem

    raw = method.integrate(Problem(params=field.params, y0=np.array([0.05, -0.02, 0.0, 0.0]),
                                   t_end=t, off_blade=True, alpha_max=np.pi),
                           np.array([t]), rtol=1e-8, atol=1e-10, first_step=1e-3)
    # the same 40 steps (a 41st of rounding size when the driver's sum of steps falls short of
    # t_end by an ulp)
    assert raw.n_steps in (40, 41) and raw.n_rejected == 0
    np.testing.assert_allclose(raw.y_final, y, rtol=0, atol=1e-12)


def test_dense_output_interpolates_the_step(rig):
    field = VectorField(rig, reut.Reut(8.0))
    y = np.array([0.05, -0.02, 0.1, 0.0])
    st = DormandPrince45().step(field, y, field(0.0, y), 1e-3, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(DormandPrince45().dense(st, y, 0.0), y, atol=1e-15)
    np.testing.assert_allclose(DormandPrince45().dense(st, y, 1.0), st.y, atol=1e-12)


def test_vector_field_jacobian_and_events(rig):
    field = VectorField(rig, reut.FrictionReut(P0=15.0))
    y = np.array([0.1, -0.1, 0.2, 0.3])
    J = field.jacobian(0.0, y)
    h = 1e-7
    Jn = np.array([(field(0, y + h * e) - field(0, y - h * e)) / (2 * h) for e in np.eye(4)]).T
    np.testing.assert_allclose(J, Jn, rtol=1e-5, atol=1e-5 * np.abs(J).max())
    ev = field.events(y)
    c = (rig.l1 * np.sin(0.1) + rig.l2 * np.sin(-0.1)) / np.cos(-0.1)
    assert ev["off_blade"] == pytest.approx(0.5 * rig.l3 - abs(c), rel=1e-14)
    assert ev["angle_limit"] == pytest.approx(np.pi - 0.1, rel=1e-14)


def test_rk23_is_a_tableau_on_the_same_driver_and_follows_scipy(rig):
    """Bogacki-Shampine 3(2) as scipy's RK23: the same steps on a smooth run (Reut load)."""
    load = reut.Reut(3.0)
    tr = reut.simulate(rig, load, (0.05, 0.0), t_end=2.0, method="rk23", rtol=1e-6, atol=1e-9)
    ref = solve_ivp(VectorField(rig, load), (0.0, 2.0), [0.05, 0.0, 0.0, 0.0], method="RK23",
                    rtol=1e-6, atol=1e-9)
    assert tr.method == "rk23"
    assert abs(tr.n_steps - (ref.t.size - 1)) <= 2
    np.testing.assert_allclose(tr.final_state, ref.y[:, -1], atol=1e-6)
    assert isinstance(BogackiShampine32(), reut.integrate.ExplicitRungeKutta)


def test_a_first_run_that_compiles_is_said_before(tmp_path):
    """numba holding the kernel neither in this process nor on disk: a CompilingWarning (the
    command line prints it as a note) before the wait; none once it is compiled or cached."""
    import types
    import warnings

    from reut.integrate import CompilingWarning, _note_compiling

    def dispatcher(signatures, index):
        cache = types.SimpleNamespace(_cache_file=types.SimpleNamespace(_index_path=str(index)))
        return types.SimpleNamespace(signatures=signatures, _cache=cache)

    p = np.zeros(30)
    p[0] = 3
    with pytest.warns(CompilingWarning, match="3 links"):
        _note_compiling(dispatcher([], tmp_path / "none.nbi"), p)
    (tmp_path / "there.nbi").write_text("")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _note_compiling(dispatcher([], tmp_path / "there.nbi"), p)  # cached on disk
        _note_compiling(dispatcher(["(float64,)"], tmp_path / "none.nbi"), p)  # compiled here
    from reut import Column, FrictionReut, _codegen
    from reut.simulate import pack

    kernels = _codegen.specialised_kernels(pack(Column.preset("bigoni2020"), FrictionReut(P0=15.0)))
    assert hasattr(kernels.integrate, "signatures")  # the numba internals it reads
    assert kernels.integrate._cache._cache_file._index_path.endswith(".nbi")


def test_kernel_module_found_by_its_index_and_made_again_when_its_file_changed(tmp_path,
                                                                               monkeypatch):
    """reut._codegen: a process finds the kernel module of a kind by the cache folder's index
    entry without generating its text (the tracing), and generates it again, the same text,
    when the module file is missing or is not the text of its name's digest."""
    import sys

    from reut import Column, Dead, _codegen
    from reut.simulate import pack

    p = pack(Column.preset("bigoni2020"), Dead(1.0))
    key = (int(p[0]), int(p[1]), int(p[8]))
    monkeypatch.setenv("REUT_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_codegen, "_MODULES", {})
    for name in [k for k in sys.modules if k.startswith("reut_kernel_")]:
        monkeypatch.setitem(sys.modules, name, sys.modules[name])  # restored afterwards
    first = _codegen.specialised_kernels(p)
    path = tmp_path / f"{first.__name__}.py"
    text = path.read_text()
    entry = tmp_path / _codegen._index_name(key)
    assert entry.read_text() == first.__name__

    def traced(*args):
        raise AssertionError("the text was generated again")

    with monkeypatch.context() as m:  # a later process: the index names the module
        m.setattr(_codegen, "_MODULES", {})
        m.setattr(_codegen, "trace_rhs", traced)
        again = _codegen.specialised_kernels(p)
    assert again.__name__ == first.__name__ and hasattr(again, "integrate")

    import importlib.util
    from pathlib import Path

    pyc = Path(importlib.util.cache_from_source(str(path)))
    pyc.write_bytes(pyc.read_bytes()[:20])  # truncated bytecode: compiled again
    monkeypatch.setattr(_codegen, "_MODULES", {})
    with monkeypatch.context() as m:
        m.setattr(_codegen, "trace_rhs", traced)
        assert _codegen.specialised_kernels(p).__name__ == first.__name__
    for damage in ("changed", "missing", "garbage entry", "another kind's entry"):
        if damage == "changed":
            path.write_text(text.replace("do not edit", "edited"))
        elif damage == "missing":
            path.unlink()
        elif damage == "garbage entry":
            entry.write_text("../../somewhere_else")
        else:
            entry.write_text(first.__name__.replace(f"_c{key[1]}_", f"_c{key[1] + 1}_"))
        monkeypatch.setattr(_codegen, "_MODULES", {})
        with monkeypatch.context() as m:
            m.setattr(_codegen, "trace_rhs", traced)
            assert _codegen._indexed(key) is None  # not imported: made again below
        made = _codegen.specialised_kernels(p)
        assert made.__name__ == first.__name__ and path.read_text() == text
        assert entry.read_text() == first.__name__


def test_a_start_whose_vector_field_overflows_fails_instead_of_hanging():
    """omega0 = 1e160 rad/s: the right-hand side is infinite at t = 0, so the first-step
    heuristic gave a NaN step, which no step-size test caught (NaN < min_step is False): the
    run looped for ever, deaf to Ctrl-C (user audit). Each driver now reports NON_FINITE; in a
    subprocess, so that a regression fails the test instead of hanging the suite."""
    import subprocess
    import sys

    # each driver, run as reut.simulate runs it, reports the failure (NON_FINITE); simulate
    # and sweep then take such a start for bad input (the equations overflow at it)
    code = (
        "import numpy as np, reut\n"
        "from reut import Column, FrictionReut, Dead, ParameterError, simulate\n"
        "from reut.simulate import finish, prepare\n"
        "col = Column.preset('bigoni2020')\n"
        "runs = [(Dead(1.0), 'dopri5'), (FrictionReut(P0=15.0), 'rodas5p'),\n"
        "        (FrictionReut(P0=15.0), 'rodas4'), (FrictionReut(P0=15.0, law='coulomb'), None)]\n"
        "for load, method in runs:\n"
        "    run = prepare(col, load, (0.0, 0.0), (1e160, 0.0), t_end=1.0, method=method)\n"
        "    raw = run.integrator.integrate(run.problem, run.t_all, rtol=run.rtol,\n"
        "                                   atol=run.atol, max_steps=run.max_steps)\n"
        "    tr = finish(run, raw)\n"
        "    print(tr.outcome, '|', tr.message)\n"
        "    try:\n"
        "        simulate(col, load, (0.0, 0.0), (1e160, 0.0), t_end=1.0, method=method)\n"
        "    except ParameterError as exc:\n"
        "        assert 'accelerations at the start are not finite' in str(exc), exc\n"
        "ds = reut.sweep(col, FrictionReut(P0=15.0), grid={'omega1_0': [0.0, 1e160]},\n"
        "                alpha0=(-0.2, -0.2), omega0=(None, 0.0), t_end=0.2, workers=1,\n"
        "                progress=False)\n"
        "print(*ds['outcome'].values, '|', ds.attrs['invalid'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 5
    for line in lines[:4]:
        assert line.startswith("integration_failed | integration failed at t = 0 s: the "
                               "right-hand side became non-finite"), line
    assert lines[4].split()[1] == "invalid" and "accelerations at the start" in lines[4]


def test_own_process_skips_numbas_blas_probe_and_changes_no_number():
    """In a process of reut's own (the command line, the sweeps' fork server) the first
    kernel loads without numba's BLAS probe, which imports scipy.linalg (reut._numba_start):
    the same bits as a process where the probe runs, scipy.linalg not imported, and numba's
    BLAS-backed functions still there for any later use (the probe is put back)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from reut import _numba_start\n"
        "if sys.argv[1] == 'own':\n"
        "    _numba_start.own_process()\n"
        "import numpy as np\n"
        "from reut import Column, FrictionReut, simulate\n"
        "col = Column.preset('bigoni2020')\n"
        "outs = [simulate(col, FrictionReut(P0=15.0, law=law), (-0.2, -0.2), t_end=0.5)\n"
        "        for law in ('martins', 'coulomb')]\n"
        "print('scipy.linalg' in sys.modules)\n"
        "import hashlib\n"
        "h = hashlib.sha256()\n"
        "for o in outs:\n"
        "    for a in (o.t, o.alpha, o.omega, o.P, o.energy):\n"
        "        h.update(np.ascontiguousarray(a).tobytes())\n"
        "print(h.hexdigest())\n"
        "import numba.np.linalg as L, numba.np.arraymath as A\n"
        "print(A.ensure_blas is L.ensure_blas and L.ensure_blas.__name__ == 'ensure_blas')\n")
    res = {}
    for mode in ("own", "library"):
        out = subprocess.run([sys.executable, "-c", code, mode], capture_output=True,
                             text=True, timeout=600)
        assert out.returncode == 0, out.stderr
        res[mode] = out.stdout.split()
    assert res["own"][0] == "False" and res["library"][0] == "True"
    assert res["own"][1] == res["library"][1]  # the same samples, bit for bit
    assert res["own"][2] == res["library"][2] == "True"


def _search(f, a, b):
    """The loop of reut._kernels._event_time on a margin ``f`` of the time: (root, count)."""
    from reut._kernels import _search_point, _search_update

    fa, fb, count = f(a), f(b), 0
    side, stalled, width = 0, 0, b - a
    while b - a > 4.0 * np.finfo(float).eps * (1.0 + abs(b)):
        x = _search_point.py_func(a, b, fa, fb, stalled, count)
        fx = f(x)
        count += 1
        a, b, fa, fb, side, stalled, width = _search_update.py_func(a, b, fa, fb, x, fx, side,
                                                                    stalled, width)
        assert count < 200
    return b, count


@pytest.mark.parametrize("margin, root, most", [
    (lambda t: 0.3 - t, 0.3, 3),                                   # linear
    (lambda t: np.cos(2.0 * t), np.pi / 4.0, 8),                   # curved
    (lambda t: np.sin(3.0 * (0.4 - t)), 0.4, 8),                   # inflected at its root
    (lambda t: np.exp(-50.0 * t) - 0.5, np.log(2.0) / 50.0, 14),   # strongly convex
    # the worst cases: bisection from the 16th point on (its own 50 for a step of 1 s)
    (lambda t: (0.25 - t) ** 3, 0.25, 70),                         # flat at its root
    (lambda t: 1.0 if t < 0.7 else -1.0, 0.7, 70),                 # a jump: no slope at all
    (lambda t: 1.0 if t < 0.45 else np.nan, 0.45, 70),             # NaN beyond it
])
def test_event_search_finds_the_crossing_to_4_ulp(margin, root, most):
    """The drivers' event search (Illinois with bisection where it stalls) ends at the first
    time found with margin <= 0, 4 ulp from the last with margin > 0: the crossing, as the
    bisection it replaced did (50 margins for a step of 1 s), in a few margins where the
    margin is smooth and at most 16 more than bisection where it is not."""
    t, count = _search(margin, 0.0, 1.0)
    assert not margin(t) > 0.0 and margin(t - 8.0 * np.finfo(float).eps) > 0.0
    assert abs(t - root) <= 8.0 * np.finfo(float).eps * (1.0 + root)
    assert count <= most

"""Sweeps (reut.sweep, ``reut sweep``): axes, points equal to single runs, the store and its
resumption after SIGKILL, NetCDF, worker processes and a real Dask cluster."""

from __future__ import annotations

import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from reut import Chain, Column, FrictionReut, Reut, simulate  # noqa: E402
from reut.errors import ParameterError  # noqa: E402
from reut.sweep import parse_grid, parse_sample, sweep  # noqa: E402

RIG = Column.preset("bigoni2020")
A0 = (-0.2, -0.2)
BIN = Path(sys.executable).parent


def _reut(*args, timeout=300, **kw):
    return subprocess.run([str(BIN / "reut"), *args], capture_output=True, text=True,
                          timeout=timeout, **kw)


# -- axes ---------------------------------------------------------------------------------------
def test_grid_forms():
    a = parse_grid("P0=1:40:4")
    assert a.name == "P0" and a.values == (1.0, 14.0, 27.0, 40.0) and a.kind == "grid"
    b = parse_grid("c=log:1e-4:1e-2:3")
    assert np.allclose(b.values, (1e-4, 1e-3, 1e-2), rtol=1e-14)
    assert parse_grid("law=martins,coulomb").values == ("martins", "coulomb")
    assert parse_grid("k1=0.5, 0.6").values == (0.5, 0.6)
    assert parse_grid("P0=-3:-1:3").values == (-3.0, -2.0, -1.0)


@pytest.mark.parametrize("spec", ["P0", "P0=", "=1:2:3", "P0=1:2", "P0=1:2:0", "P0=1:2:x",
                                  "P0=1:nan:3", "P0=1:1:3", "c=log:0:1:3", "c=log:-1:1:3",
                                  "P0=1,1", "P0=1,,2", "P0=1:2:3:4:5", "P0=1:2:2.5",
                                  # NaN and inf from an overflowing span, a value twice
                                  # (hostile review: both were swept)
                                  "P0=-1e308:1e308:3", "P0=1:1.0000000000000002:3"])
def test_grid_bad(spec):
    with pytest.raises(ParameterError, match="^grid '"):  # the keyword; reut sweep: --grid
        parse_grid(spec)


def test_sample_forms_and_draws():
    assert parse_sample("mu_d=normal:0.71:0.15")[:4] == ("mu_d", "normal", 0.71, 0.15)
    assert parse_sample("k1=uniform:0.5:0.7")[:4] == ("k1", "uniform", 0.5, 0.7)
    for bad in ("mu_d=normal:0.7", "mu_d=normal:0.7:-1", "k1=uniform:1:1", "k1=beta:1:2",
                # numpy's bare OverflowError, and draws of inf
                "k1=uniform:-1e308:1e308", "k1=normal:0:1e308"):
        with pytest.raises(ParameterError, match="^sample '"):
            parse_sample(bad)
    # the draws are numpy's default_rng(seed), in the order of the samples
    ds = sweep(RIG, FrictionReut(R=21.1), A0, sample=["mu_d=normal:0.71:0.02",
                                                      "c1=uniform:1e-4:2e-4"],
               samples=3, seed=7, t_end=1.0, outputs=["outcome"], workers=1)
    rng = np.random.default_rng(7)
    assert np.array_equal(ds["mu_d"].values, rng.normal(0.71, 0.02, 3))
    assert np.array_equal(ds["c1"].values, rng.uniform(1e-4, 2e-4, 3))
    assert ds["outcome"].dims == ("sample",)


@pytest.mark.parametrize("kw,match", [
    (dict(grid=["nope=1:2:3"]), "unknown parameter 'nope'"),
    (dict(grid=["P0=1:2:3", "P0=4:5:2"]), "swept twice"),
    (dict(grid=["P0=1:2:3", "R=1:2:2"]), "P0 and R"),
    (dict(grid=["k1=-1:1:3"]), "k1"),
    (dict(grid=["P0=1:2:3"], outputs=["nope"]), "unknown output"),
    (dict(sample=["mu_d=normal:0.7:0.1"]), "allowed: samples=N"),
    (dict(sample=["mu_d=normal:0.7:0.1"], samples=3), "allowed: seed=S"),
    (dict(), "at least one axis"),
    (dict(grid=["law=martins,dry"]), "law"),
])
def test_sweep_bad_arguments(kw, match):
    with pytest.raises(ParameterError, match=match):
        sweep(RIG, FrictionReut(P0=15.0), A0, t_end=1.0, workers=1, **kw)


# -- a point of a sweep is the run reut simulate gives ------------------------------------------
def test_points_equal_single_runs():
    ds = sweep(RIG, FrictionReut(P0=1.0), A0, grid={"P0": [6.0, 15.0],
                                                     "law": ["martins", "coulomb"]},
               t_end=10.0, workers=1)
    assert ds["outcome"].dims == ("P0", "law")
    assert ds["P0"].attrs["units"] == "N" and ds["period"].attrs["units"] == "s"
    for P0 in (6.0, 15.0):
        for law in ("martins", "coulomb"):
            tr = simulate(RIG, FrictionReut(P0=P0, law=law), A0, t_end=10.0)
            pt = ds.sel(P0=P0, law=law)
            assert str(pt["outcome"].values) == tr.outcome
            assert float(pt["amplitude_alpha1"]) == tr.amplitude_alpha1  # bit for bit
            assert float(pt["period"]) == tr.period
            assert float(pt["stick_fraction"]) == tr.stick_fraction
            assert int(pt["switches"]) == tr.switches
            assert float(pt["friction_load_mean"]) == tr.friction_load_mean
            assert (float(pt["final_alpha1"]), float(pt["final_omega2"])) == \
                (tr.final_state[0], tr.final_state[3])
            assert int(pt["n_steps"]) == tr.n_steps
    # the linear regime at P0 (Reut load, Sect. 2: flutter from 5.547 N on the rig)
    assert str(ds["regime"].sel(P0=6.0, law="martins").values) == "flutter"


def test_ideal_load_chain_and_initial_state_axes():
    chain = Chain(lengths=(0.1,) * 3, densities=(0.3,) * 3, stiffnesses=(0.5,) * 3,
                  viscosities=(1e-3,) * 3, blade_length=0.05)
    ds = sweep(chain, Reut(1.0), (0.01, 0.0, None), grid=["k=0.4,0.6", "alpha3_0=0,0.01"],
               t_end=2.0, workers=1)
    for k in (0.4, 0.6):
        for a3 in (0.0, 0.01):
            tr = simulate(chain.replace(stiffnesses=(k,) * 3), Reut(1.0), (0.01, 0.0, a3),
                          t_end=2.0)
            pt = ds.sel(k=k, alpha3_0=a3)
            assert str(pt["outcome"].values) == tr.outcome
            assert float(pt["final_alpha3"]) == tr.final_state[2]
    assert "amplitude_alpha3" in ds and "final_omega3" in ds


def test_worker_processes_give_the_same_dataset():
    kw = dict(grid=["P0=2:30:6"], t_end=4.0)
    one = sweep(RIG, FrictionReut(P0=1.0), A0, workers=1, **kw)
    two = sweep(RIG, FrictionReut(P0=1.0), A0, workers=2, chunk=1, **kw)
    xr.testing.assert_identical(one, two)


def test_invalid_points_of_a_basin_map():
    # from alpha = (0.5, 0.5) rad the contact is off the blade (|c| = 0.131 m >= l3/2, Eq. (2))
    ds = sweep(RIG, FrictionReut(P0=60.0), None, grid=["alpha1_0=0.5,0.1",
                                                       "alpha2_0=0.5,0.1"],
               t_end=1.0, workers=1)
    assert str(ds["outcome"].sel(alpha1_0=0.5, alpha2_0=0.5).values) == "invalid"
    assert "off the blade" in ds.attrs["invalid"] and ds.attrs["invalid"].startswith("1 of 4")
    assert str(ds["outcome"].sel(alpha1_0=0.1, alpha2_0=0.1).values) != "invalid"
    # its regime is not computed either, and says so (not the empty string of a point to do)
    assert str(ds["regime"].sel(alpha1_0=0.5, alpha2_0=0.5).values) == "invalid"
    assert str(ds["regime"].sel(alpha1_0=0.1, alpha2_0=0.1).values) == "divergence"  # 60 N


def test_stability_map_and_trajectory_to_xarray():
    from reut import stability_map

    P = np.linspace(0.0, 20.0, 5)
    c = np.array([1e-4, 1e-3])
    m = stability_map(RIG, "reut", P[:, None], c1=c[None, :], c2=c[None, :]).to_xarray()
    assert m["regime"].dims == ("P", "c1") and np.array_equal(m["P"].values, P)
    assert m["c2"].dims == ("c1",) and m["P"].attrs["units"] == "N"
    tr = simulate(RIG, Reut(5.0), (0.01, 0.0), t_end=1.0)
    d = tr.to_xarray()
    assert np.array_equal(d["alpha2"].values, tr.alpha[:, 1]) and d["t"].attrs["units"] == "s"


# -- the store ------------------------------------------------------------------------------------
SWEEP = ["sweep", "--load", "friction", "--grid", "P0=1:40:64", "--alpha0", "-0.2", "-0.2",
         "--t-end", "4", "--method", "dopri5", "--workers", "2", "--quiet"]


def _open(path):
    with xr.open_dataset(path, engine="zarr" if str(path).endswith(".zarr") else None) as d:
        return d.load()


def _same(a, b):
    xr.testing.assert_equal(a, b)
    assert {k: v for k, v in a.attrs.items() if k != "command"} == \
        {k: v for k, v in b.attrs.items() if k != "command"}


def _done(path) -> int:
    try:
        return int(_open(path)["done"].sum())
    except Exception:  # noqa: BLE001 - not created yet
        return -1


def _group_gone(pgid: int, timeout: float = 20.0) -> bool:
    """Whether every process of the group ``pgid`` has ended within ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def _default_sigint() -> None:
    """Ctrl-C's default disposition in the sweep's process, as in a terminal: tests started
    as a background job (nohup ... &) have SIGINT ignored, which a child inherits, and Python
    then installs no KeyboardInterrupt handler (the sweep ran to its end, exit 0)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_and_wait_for_a_point(out: Path, rnd, delay: float = 0.4) -> subprocess.Popen:
    """Start the CLI sweep in its own process group; return once it stored a point of its
    own, at a random moment within ``delay`` seconds."""
    before = max(0, _done(out))
    proc = subprocess.Popen([str(BIN / "reut"), *SWEEP, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    end = time.monotonic() + 120
    while _done(out) <= before and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    time.sleep(rnd.uniform(0.0, delay))
    return proc


def test_resume_after_sigkill_twice_and_ctrl_c(tmp_path):
    ref = tmp_path / "ref.zarr"
    r = _reut(*SWEEP, "--out", str(ref))
    assert r.returncode == 0, r.stderr
    out = tmp_path / "killed.zarr"
    rnd = random.Random(2026)  # reproducible moments
    done_after = []
    for _ in range(2):
        proc = _start_and_wait_for_a_point(out, rnd)
        proc.send_signal(signal.SIGKILL)  # the sweep's process alone, as the OOM killer does
        proc.wait()
        # its fork server and workers end with it: nothing left computing for nobody
        assert _group_gone(proc.pid), "worker processes outlived the killed sweep"
        done_after.append(_done(out))
    # the kills fell while points were computed: some kept, some left to do
    assert 0 < done_after[0] < done_after[1] < 64, done_after
    # Ctrl-C in a terminal: SIGINT to the whole foreground process group, as soon as a point
    # is stored, on a store with every point to do (on the killed one, the few points left
    # might all finish before the signal)
    interrupted = tmp_path / "interrupted.zarr"
    proc = _start_and_wait_for_a_point(interrupted, rnd, delay=0.0)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "resume" in err and "Traceback" not in err
    # nothing left for the resource tracker to clean up (a killed worker's semaphore was)
    assert "leaked" not in err, err
    assert _group_gone(proc.pid)
    assert 0 < _done(interrupted) < 64
    for store in (out, interrupted):
        r = _reut(*SWEEP, "--out", str(store))
        assert r.returncode == 0, r.stderr
        _same(_open(ref), _open(store))
        assert bool(_open(store)["done"].all())
    print("points done after each kill:", done_after)


@pytest.mark.parametrize("delay", [0.3, 0.7, 1.2])
def test_ctrl_c_while_the_sweep_starts_is_quiet_and_leaves_nothing_half_made(tmp_path, delay):
    """Ctrl-C (SIGINT to the whole process group) while the sweep starts: its fork server
    importing its modules, the store being made, the workers being forked. That printed the
    server's or a half-forked worker's traceback, or pages of zarr's asyncio tasks, and could
    leave the store's temporary folder with a message naming a store that did not exist
    (hostile review). Now: only reut's own lines, no temporary folder, and the store named
    only when it exists."""
    out = tmp_path / "g.zarr"
    proc = subprocess.Popen([str(BIN / "reut"), *SWEEP, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    time.sleep(delay)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode in (0, 130), err
    assert all(line.startswith("reut: ") for line in err.splitlines()), err
    assert not list(tmp_path.glob(".g.zarr.*.creating"))
    assert ("kept in" in err) == out.is_dir() or proc.returncode == 0, err
    assert _group_gone(proc.pid)


def _children(pid: int) -> list[int]:
    """The process ids whose parent is ``pid`` (Linux /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry.name))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_a_killed_worker_is_said_so_and_the_sweep_resumes(tmp_path):
    """A worker killed (as the out-of-memory killer does) ends the sweep with one line, exit
    1, the points finished kept; the same command then completes it, equal to an
    uninterrupted run."""
    ref = tmp_path / "ref.zarr"
    assert _reut(*SWEEP, "--out", str(ref)).returncode == 0
    out = tmp_path / "s.zarr"
    proc = _start_and_wait_for_a_point(out, random.Random(7))
    workers = [w for server in _children(proc.pid) for w in _children(server)]
    assert workers, "no worker process found"
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # pragma: no cover - the sweep ended before the kill
        pytest.skip("the sweep finished before its worker was killed")
    assert proc.returncode == 1, err
    assert "reut: error: a worker process of the sweep ended abruptly" in err, err
    assert "the same command resumes" in err and "Traceback" not in err, err
    assert _group_gone(proc.pid), "processes of the sweep outlived it"
    r = _reut(*SWEEP, "--out", str(out))
    assert r.returncode == 0, r.stderr
    _same(_open(ref), _open(out))


def test_a_script_without_a_main_guard_is_told_how_to_fix_it(tmp_path):
    """Workers import the script that started the sweep: one started at import (no
    ``if __name__ == "__main__":``) gets a WorkerError naming the guard, and each worker one
    line, not multiprocessing's traceback."""
    script = tmp_path / "noguard.py"
    script.write_text(
        "import numpy as np\nimport reut\n"
        "try:\n"
        "    reut.sweep(reut.Column.preset('bigoni2020'), reut.FrictionReut(P0=15.0), "
        "(-0.2, -0.2), grid={'P0': np.linspace(1, 40, 4)}, t_end=0.05, progress=False, "
        "workers=2)\n"
        "except reut.WorkerError as exc:\n"
        "    print('caught:', exc)\n"
        "    raise SystemExit(3)\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=300, cwd=tmp_path)
    assert r.returncode == 3, (r.stdout, r.stderr)
    # the cause is known (the worker's exit status), so it leads, not "killed"
    assert "caught: the sweep's worker processes could not start" in r.stdout
    assert 'if __name__ == "__main__":' in r.stdout
    assert "Traceback" not in r.stderr, r.stderr
    assert r.stderr.count("reut: a sweep worker:") >= 1, r.stderr


def test_store_of_another_command_is_refused(tmp_path):
    out = tmp_path / "s.zarr"
    base = ["sweep", "--load", "friction", "--alpha0", "-0.2", "-0.2", "--t-end", "1",
            "--workers", "1", "--quiet", "--out", str(out)]
    assert _reut(*base, "--grid", "P0=1:20:3").returncode == 0
    before = _open(out)
    r = _reut(*base, "--grid", "P0=1:20:4")
    assert r.returncode == 2 and "another command" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert '"size": 3}] in the store, [{"kind": "grid", "name": "P0", "size": 4}] here' \
        in r.stderr, r.stderr  # where it differs, with the values
    xr.testing.assert_identical(before, _open(out))  # nothing lost
    r = _reut(*base, "--t-end", "0.5", "--grid", "P0=1:20:3")
    assert r.returncode == 2 and "settings.t_end: 1.0 in the store, 0.5 here" in r.stderr
    r = _reut(*base, "--grid", "P0=1:20:4", "--overwrite")
    assert r.returncode == 0 and _open(out).sizes["P0"] == 4
    # the same command over a finished store computes nothing and prints the same table,
    # having read the store (nothing written)
    again = _reut(*base, "--grid", "P0=1:20:4")
    first, second = r.stdout.splitlines(), again.stdout.splitlines()
    assert again.returncode == 0 and second[3:] == first[3:] and second[1] == first[1]
    assert first[2].startswith("wrote ") and second[2] == "read " + first[2][len("wrote "):]


def test_netcdf_output(tmp_path):
    nc = tmp_path / "s.nc"
    r = _reut("sweep", "--load", "friction", "--grid", "P0=2:20:3", "--alpha0", "-0.2", "-0.2",
              "--t-end", "2", "--workers", "1", "--quiet", "--out", str(nc))
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "s.nc.partial.zarr").exists()
    d = _open(nc)
    direct = sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:3"], t_end=2.0, workers=1)
    assert list(d["outcome"].values) == list(direct["outcome"].values)
    assert np.array_equal(d["amplitude_alpha1"].values, direct["amplitude_alpha1"].values,
                          equal_nan=True)
    # the same command over the finished file: nothing computed, the same table, and its
    # JSON from the file's values (strings read back as str)
    again = _reut("sweep", "--load", "friction", "--grid", "P0=2:20:3", "--alpha0", "-0.2",
                  "-0.2", "--t-end", "2", "--workers", "1", "--quiet", "--out", str(nc),
                  "--json")
    assert again.returncode == 0, again.stderr
    table = json.loads(again.stdout)["table"]
    assert [row["outcome"] for row in table] == list(direct["outcome"].values)


@pytest.mark.parametrize("args,match", [
    (["--grid", "P0=1:2"], "--grid"),
    (["--grid", "zz=1:2:3"], "unknown parameter"),
    (["--grid", "P0=1:2:3", "--sample", "mu_d=normal:1"], "--sample"),
    (["--grid", "P0=1:2:3", "--out", "x.txt"], "suffix"),
    (["--grid", "P0=1:2:3", "--out", "nowhere/x.zarr"], "does not exist"),
    (["--grid", "P0=1:2:3", "--workers", "0"], "workers"),
    (["--grid", "P0=1:2:3", "--output", "nope"], "unknown output"),
    (["--grid", "k1=1:2:3", "--alpha0", "-0.2"], "--alpha0"),
    (["--grid", "k1=0:2:3"], "k1"),
    (["--grid", "P0=1:2:3", "--scheduler", "tcp://127.0.0.1:9"], "scheduler"),
    (["--grid", "P0=1:2:3", "--scheduler", "http://127.0.0.1:8786"],
     "http:// is not a protocol of Dask's: inproc://, tcp://"),
])
def test_cli_bad_input(tmp_path, args, match):
    full = ["sweep", "--load", "friction", "--t-end", "1", "--quiet", "--workers", "1"]
    if "--alpha0" not in args:
        full += ["--alpha0", "-0.2", "-0.2"]
    if not any(a.startswith("P0") for a in args):
        full += ["--P0", "15"]
    r = _reut(*full, *args, cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert match in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


# -- a real Dask cluster --------------------------------------------------------------------------
def _scheduler_address(path: Path, proc: subprocess.Popen, timeout: float = 60.0) -> str:
    """The address the scheduler started with ``--scheduler-file path`` writes there (it picks
    its own free port: none is taken between choosing it and binding it)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            pytest.fail(f"the Dask scheduler ended (status {proc.returncode})")
        try:
            return json.loads(path.read_text())["address"]
        except (OSError, ValueError, KeyError):
            time.sleep(0.1)
    pytest.fail(f"the Dask scheduler wrote no address in {timeout} s")


def _wait_for_workers(address: str, count: int, timeout: float = 60.0):
    from distributed import Client

    client = Client(address, timeout=30, set_as_default=False)
    end = time.monotonic() + timeout
    while len(client.scheduler_info()["workers"]) < count:
        if time.monotonic() > end:
            client.close()
            pytest.fail(f"{count} Dask workers did not register in {timeout} s")
        time.sleep(0.2)
    return client


@contextlib.contextmanager
def _dask_cluster(tmp_path: Path):
    """A ``dask scheduler`` on 127.0.0.1 (on a free port of its own choosing) and a function
    that starts a named ``dask worker`` on it (one thread, no nanny) and returns its process:
    ``(address, worker)``. Every process is killed at the end, its log closed."""
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs, logs = [], []

    def start(name: str, *args: str) -> subprocess.Popen:
        logs.append(open(tmp_path / f"log-{name}.txt", "w"))  # noqa: SIM115
        procs.append(subprocess.Popen([str(BIN / "dask"), *args], stdout=logs[-1],
                                      stderr=subprocess.STDOUT, env=env))
        return procs[-1]

    file = tmp_path / "scheduler.json"
    try:
        scheduler = start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", "0",
                          "--scheduler-file", str(file), "--no-dashboard")
        address = _scheduler_address(file, scheduler)
        yield address, lambda name: start(name, "worker", address, "--nthreads", "1",
                                          "--no-nanny", "--no-dashboard", "--name", name)
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()
        for f in logs:
            f.close()


def test_dask_cluster_with_a_worker_killed(tmp_path):
    pytest.importorskip("distributed")
    from distributed import Client

    with _dask_cluster(tmp_path) as (address, worker):
        # no worker yet: said so (it was "internal error: TimeoutError: No valid workers")
        r = _reut("sweep", "--load", "friction", "--grid", "P0=5:15:3", "--alpha0", "-0.2",
                  "-0.2", "--t-end", "0.5", "--quiet", "--scheduler", address, cwd=tmp_path)
        assert r.returncode == 2 and "the scheduler has no workers" in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
        worker("w1")
        second = worker("w2")
        client = _wait_for_workers(address, 2)
        w2 = next(a for a, w in client.scheduler_info()["workers"].items()
                  if w.get("name") == "w2")
        kw = dict(grid=["P0=1:40:40"], t_end=4.0, method="dopri5", chunk=1)
        local = sweep(RIG, FrictionReut(P0=1.0), A0, workers=2, **kw)
        # kill one worker while it computes a task of the sweep: its tasks go to the other
        killed = threading.Event()
        ended = threading.Event()

        def kill_when_busy():
            watcher = Client(address, timeout=30, set_as_default=False)
            try:
                while not ended.is_set():
                    if watcher.processing(workers=[w2]).get(w2):
                        second.kill()
                        killed.set()
                        return
                    time.sleep(0.02)
            finally:
                watcher.close()

        killer = threading.Thread(target=kill_when_busy)
        killer.start()
        try:
            remote = sweep(RIG, FrictionReut(P0=1.0), A0, client=client, **kw)
        finally:
            ended_before_kill = not killed.is_set()
            ended.set()
            killer.join()
        assert not ended_before_kill, "the sweep ended before the worker was killed"
        assert second.wait(timeout=30) is not None
        xr.testing.assert_identical(local, remote)  # bit for bit
        # a followed sweep: chains of tasks, each from the last state of the one before
        fkw = dict(grid=["P0=6:7:3"], follow="both", t_end=3.0, chunk=1)
        xr.testing.assert_identical(
            sweep(RIG, Reut(1.0), (0.01, 0.0), workers=1, **fkw),
            sweep(RIG, Reut(1.0), (0.01, 0.0), client=client, **fkw))
        client.close()


def test_dask_cluster_that_loses_every_worker_holding_the_sweep(tmp_path, monkeypatch):
    """Every worker that held the sweep's scattered definition lost: distributed cancels the
    tasks that need it ("already forgotten"; a test whose two workers were starved of CPU
    failed so). The sweep scatters it again to the next worker and sends the tasks again, the
    same numbers; with no worker within WORKER_WAIT it fails as a WorkerError that says the
    points finished are kept."""
    pytest.importorskip("distributed")
    from distributed import Client

    from reut.errors import WorkerError

    S = sys.modules["reut.sweep"]

    def kill_when_busy(proc, then=None):
        """Kill the cluster's one worker ``proc`` while it runs a task, then call ``then``."""
        watcher = Client(address, timeout=30, set_as_default=False)
        try:
            while proc.poll() is None:
                if any(watcher.processing().values()):
                    proc.kill()
                    proc.wait()
                    if then is not None:
                        then()
                    return
                time.sleep(0.02)
        finally:
            watcher.close()

    with _dask_cluster(tmp_path) as (address, worker):
        w1 = worker("w1")
        client = _wait_for_workers(address, 1)
        kw = dict(grid=["P0=1:40:24"], t_end=4.0, method="dopri5", chunk=1)
        local = sweep(RIG, FrictionReut(P0=1.0), A0, workers=1, **kw)
        started = []
        killer = threading.Thread(target=kill_when_busy,
                                  args=(w1, lambda: started.append(worker("w2"))))
        killer.start()
        try:
            remote = sweep(RIG, FrictionReut(P0=1.0), A0, client=client, **kw)
        finally:
            killer.join()
        assert w1.returncode is not None  # killed while the sweep ran
        xr.testing.assert_identical(local, remote)  # bit for bit
        # the last worker lost and none comes: a WorkerError, the points finished kept
        monkeypatch.setattr(S, "WORKER_WAIT", 2.0)
        store = tmp_path / "lost.zarr"
        killer = threading.Thread(target=kill_when_busy, args=(started[0],))
        killer.start()
        try:
            with pytest.raises(WorkerError, match=r"the Dask cluster could not run the sweep "
                               r"\(\d+ of 24 points finished\): the cluster has had no worker "
                               r"for 2 s; the \d+ points finished are kept in "):
                sweep(RIG, FrictionReut(P0=1.0), A0, client=client, store=store, **kw)
        finally:
            killer.join()
        client.close()


def test_followed_sweep_runs_from_the_previous_final_state(tmp_path):
    from reut import Reut

    ds = sweep(RIG, Reut(1.0), (0.01, 0.0), grid=["P0=6:7:3"], follow="both", t_end=5.0,
               workers=1)
    assert ds["outcome"].dims == ("direction", "P0")
    assert list(ds["direction"].values) == ["up", "down"]
    # up: 6 N from (0.01, 0), then 6.5 N and 7 N each from the final state before
    state = ((0.01, 0.0), (0.0, 0.0))
    for P in (6.0, 6.5, 7.0):
        tr = simulate(RIG, Reut(P), state[0], state[1], t_end=5.0)
        pt = ds.sel(direction="up", P0=P)
        assert str(pt["outcome"].values) == tr.outcome
        assert float(pt["final_alpha1"]) == tr.final_state[0]
        restart = tr.outcome in ("off_blade", "diverged", "integration_failed")
        state = ((0.01, 0.0), (0.0, 0.0)) if restart else \
            (tr.final_state[:2], tr.final_state[2:])
    # resumable in order: a store cut after some points ends as the uninterrupted one
    out = tmp_path / "f.zarr"
    full = sweep(RIG, Reut(1.0), (0.01, 0.0), grid=["P0=6:7:3"], follow="both", t_end=5.0,
                 workers=2, store=out, chunk=1)
    import zarr

    g = zarr.open_group(str(out), mode="r+", zarr_format=2)
    done = g["done"][...]
    done[0, 1:] = False  # as if killed after the first point up and ...
    done[1, 0] = False   # ... the first two down (6.5, 7 N): not a prefix is redone too
    g["done"][...] = done
    again = sweep(RIG, Reut(1.0), (0.01, 0.0), grid=["P0=6:7:3"], follow="both", t_end=5.0,
                  workers=1, store=out)
    xr.testing.assert_equal(full, again)
    with pytest.raises(ParameterError, match="one grid axis"):
        sweep(RIG, Reut(1.0), (0.01, 0.0), grid=["P0=6:7:3", "k1=0.5,0.6"], follow="up",
              t_end=1.0)


def test_plot_sweep_every_shape(tmp_path):
    from reut.plot import plot_sweep

    line = sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:3"], t_end=2.0, workers=1)
    chart = sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:3", "c=log:1e-4:1e-2:3"],
                  outputs=["outcome", "regime", "flutter_load", "divergence_load"],
                  t_end=1.0, workers=1)
    mc = sweep(RIG, FrictionReut(R=21.1), A0, sample=["mu=uniform:0.56:0.86"], samples=4,
               seed=3, t_end=2.0, workers=1)
    assert np.all(mc["mu"].values >= 0.56)  # mu sets mu_s = mu_d: every draw is valid
    assert "invalid" not in set(mc["outcome"].values)
    for ds in (line, chart, mc):
        fig = plot_sweep(ds)
        assert fig.axes
    with pytest.raises(ParameterError, match="var = 'nope' is not in the sweep"):
        plot_sweep(line, "nope")
    # a map of a variable: its colour bar, the linear loads drawn over it (no outcome legend)
    fig = plot_sweep(chart, "flutter_load")
    assert len(fig.axes) == 2 and fig.axes[0].get_title() == "flutter_load over the sweep"
    with pytest.raises(ParameterError, match="a map draws the outcomes or a numeric"):
        plot_sweep(chart, "regime")
    # review: a law axis in a map (its names as ticks, no log test on strings), an axis of one
    # value (drawn over the other: a map one cell high was blank), a sample at each grid value
    law = sweep(RIG, FrictionReut(P0=10.0), A0, grid=["law=martins,coulomb", "c=0.01,0.02"],
                t_end=0.3, workers=1, outputs=["outcome", "period"])
    ax = plot_sweep(law).axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["martins", "coulomb"]
    one = sweep(RIG, FrictionReut(P0=10.0), A0, grid=["P0=10", "c=0.01,0.02,0.03"], t_end=0.3,
                workers=1, outputs=["outcome", "n_steps"])
    ax = plot_sweep(one).axes[0]
    assert ax.get_xlabel().startswith("c [") and len(ax.lines) == 1  # n_steps against c
    both = sweep(RIG, FrictionReut(P0=10.0), A0, grid=["c=0.01,0.02"], samples=3, seed=1,
                 sample=["k=normal:0.531:0.05"], t_end=0.3, workers=1,
                 outputs=["outcome", "n_steps"])
    ax = plot_sweep(both).axes[0]
    assert ax.get_xlabel().startswith("c [") and ax.get_title().startswith("Outcomes of 3 draws")
    assert len(plot_sweep(both, "n_steps").axes[0].lines) > 0  # box plots
    # without the critical loads, the regime's boundary is drawn, and named in the legend
    fig = plot_sweep(chart.drop_vars(["flutter_load", "divergence_load"]))
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("linear regime boundary (stable, flutter") for t in labels), labels
    # flutter and divergence loads of the linearised (Reut) load, Sect. 2: one per c
    assert np.unique(chart["flutter_load"].values[:, 0]).size == 1
    out = tmp_path / "line.zarr"
    sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:3"], t_end=2.0, workers=1, store=out)
    r = _reut("plot", "sweep", "--in", str(out), "--out", str(tmp_path / "f.png"))
    assert r.returncode == 0 and (tmp_path / "f.png").stat().st_size > 1000, r.stderr
    r = _reut("plot", "sweep", "--in", str(tmp_path / "none.zarr"), "--out",
              str(tmp_path / "g.png"))
    assert r.returncode == 2 and "does not exist" in r.stderr


# -- hostile input (red-team review) ---------------------------------------------------------
def test_overwrite_resumes_the_same_sweep_and_replaces_another(tmp_path):
    import zarr

    out = tmp_path / "o.zarr"
    kw = dict(grid=["P0=2:20:3"], t_end=1.0, workers=1, store=out)
    sweep(RIG, FrictionReut(P0=1.0), A0, **kw)
    g = zarr.open_group(str(out), mode="r+", zarr_format=2)
    g["n_steps"][0] = 12345  # a mark: a point done is never computed again
    g["done"][2] = False
    again = sweep(RIG, FrictionReut(P0=1.0), A0, overwrite=True, **kw)
    assert int(again["n_steps"][0]) == 12345 and int(again["n_steps"][2]) > 0
    other = sweep(RIG, FrictionReut(P0=1.0), A0, overwrite=True,
                  **{**kw, "grid": ["P0=2:20:4"]})
    assert other.sizes["P0"] == 4 and int(other["n_steps"][0]) != 12345
    # a finished NetCDF file the same: the same sweep is its file, even with overwrite (it
    # was computed again from nothing); another sweep with overwrite replaces it
    nc = tmp_path / "o.nc"
    first = sweep(RIG, FrictionReut(P0=1.0), A0, **{**kw, "store": nc})
    stamp = nc.stat().st_mtime_ns
    xr.testing.assert_identical(first, sweep(RIG, FrictionReut(P0=1.0), A0, overwrite=True,
                                             **{**kw, "store": nc}))
    assert nc.stat().st_mtime_ns == stamp
    replaced = sweep(RIG, FrictionReut(P0=1.0), A0, overwrite=True,
                     **{**kw, "store": nc, "grid": ["P0=2:20:4"]})
    assert replaced.sizes["P0"] == 4 and nc.stat().st_mtime_ns != stamp


def test_what_is_wrong_for_every_point_is_refused_up_front():
    chain = Chain(lengths=(0.1,) * 3, densities=(0.3,) * 3, stiffnesses=(0.5,) * 3,
                  blade_length=0.25)
    with pytest.raises(ParameterError, match="first point.*v_p"):
        sweep(chain, FrictionReut(P0=1.0), (0.01, 0.0, 0.0), grid=["k3=0.3,0.6"], t_end=1.0,
              workers=1)
    with pytest.raises(ParameterError, match="coulomb"):
        sweep(RIG, FrictionReut(P0=1.0, law="coulomb"), A0, grid=["P0=10,15"], t_end=1.0,
              method="rodas5p", workers=1)
    with pytest.raises(ParameterError, match="grid value P0=-5"):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=5,-5"], t_end=1.0, workers=1)
    # a bad first value is named as the others are (review: 'at the sweep's first point')
    with pytest.raises(ParameterError,
                       match=r"grid value k=1e-20 \(of 'k=1e-20,1'\): parameter k1 = 1e-20"):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=5,6", "k=1e-20,1"], t_end=1.0,
              workers=1)
    with pytest.raises(ParameterError, match="k and k1 are both swept"):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["k=0.5,0.6", "k1=0.5,0.6"], t_end=1.0)
    with pytest.raises(ParameterError, match="mu and mu_s"):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["mu=0.5,0.6", "mu_s=0.7,0.8"], t_end=1.0)


@pytest.mark.parametrize("kw,match", [
    (dict(grid=5), "grid = 5"), (dict(grid=["P0=1:2:3"], sample=5), "sample = 5"),
    (dict(grid=["P0=1:2:3"], outputs=5), "outputs = 5"),
    (dict(grid=["P0=1:2:3"], outputs=[["outcome"]]), "unknown output"),
    (dict(grid={"P0": [True, False]}), "finite real numbers"),
    (dict(grid={"P0": [[1, 2], [3, 4]]}), "1-D"), (dict(grid={"P0": ["a", "b"]}), "P0"),
    (dict(grid={"P0": (x for x in (1.0, 2.0))}), "P0"),
    (dict(grid=["P0=1:2:3"], store=5), "store = 5"),
    (dict(grid=["P0=1:2:3"], progress="yes"), "progress"),
    (dict(grid=["P0=1:2:3"], workers=10_000), "workers"),
    (dict(grid={"P0": np.ones((2, 2))}), r"array\(\[\[1., 1.\], \[1., 1.\]\]\) is not"),
    (dict(grid=["P0=1:2:3"], outputs=[]), "is empty; allowed: at least one output"),
    (dict(grid={1: [1.0, 2.0]}), "allowed: a name"),
    (dict(grid=["P0=1:2:3"], command=3), "command = 3 is not a str"),
])
def test_api_misuse_is_a_parameter_error(kw, match):
    with pytest.raises(ParameterError, match=match) as err:
        sweep(RIG, FrictionReut(P0=1.0), A0, t_end=1.0, **kw)
    assert "\n" not in str(err.value)  # one line
    with pytest.raises(ParameterError, match="alpha0"):
        sweep(RIG, FrictionReut(P0=1.0), 0.1, grid=["P0=1:2:3"], t_end=1.0)


def test_a_failed_linear_analysis_is_said_so(tmp_path):
    ds = sweep(RIG, FrictionReut(P0=15.0), A0, grid={"k2": [1e-10, 0.5]}, t_end=1.0,
               outputs=["outcome", "regime", "flutter_load"], workers=1)
    assert str(ds["regime"].sel(k2=1e-10).values) == "failed"
    assert np.isnan(float(ds["flutter_load"].sel(k2=1e-10)))
    assert "1 of 2 points" in ds.attrs["linear_failed"]
    assert str(ds["regime"].sel(k2=0.5).values) in ("stable", "flutter", "divergence")
    # review: a critical load asked without the regime: its NaN is a failure all the same,
    # said by the regime (added to the outputs), in the store, and by the command
    st = tmp_path / "lf.zarr"
    ds = sweep(RIG, FrictionReut(P0=15.0), A0, grid={"k2": [1e-10, 0.5]}, t_end=0.5,
               outputs=["divergence_load"], workers=1, store=st)
    assert list(ds.data_vars)[:2] == ["outcome", "regime"]
    assert str(ds["regime"].sel(k2=1e-10).values) == "failed"
    assert np.isnan(float(ds["divergence_load"].sel(k2=1e-10)))
    assert "1 of 2 points" in xr.open_zarr(st).attrs["linear_failed"]
    r = _reut("sweep", "--load", "friction", "--P0", "15", "--grid", "k2=1e-10,0.5",
              "--alpha0", "-0.2", "-0.2", "--t-end", "0.5", "--quiet", "--output",
              "divergence_load")
    assert r.returncode == 0 and "linear analysis failed: 1 of 2 points" in r.stdout, r.stdout
    # a two-link chain without a blade: its regime through the chain's own analysis
    chain = Chain(lengths=(0.1, 0.1), densities=(0.3, 0.3), stiffnesses=(0.5, 0.5),
                  viscosities=(0.01, 0.01))
    from reut import Dead

    d = sweep(chain, Dead(1.0), (0.01, 0.0), grid=["P0=1,2"], t_end=1.0, workers=1)
    assert set(d["regime"].values) <= {"stable", "divergence"}
    # a chain of 3 links beyond double precision is 'failed' as the column is (its regimes
    # came from an analysis that eig and critical_loads refuse: numerical-failure review)
    three = Chain(lengths=[0.1] * 3, densities=[0.3] * 3, stiffnesses=[0.5] * 3,
                  viscosities=[0.01] * 3, blade_length=0.25, blade_density=0.439)
    d = sweep(three, Reut(3.0), (0.01,) * 3, grid={"k2": [0.5, 1e-12]}, t_end=0.2, workers=1)
    assert str(d["regime"].sel(k2=1e-12).values) == "failed" and "1 of 2 points" in \
        d.attrs["linear_failed"]
    assert str(d["regime"].sel(k2=0.5).values) in ("stable", "flutter", "divergence")


def test_the_regimes_of_a_task_come_from_one_analysis_per_structure(monkeypatch):
    """The points of a task with the same structure get their regimes from one linear
    analysis over their loads, equal to each point's own (stability_map at its P0); a
    structure beyond double precision falls back to one analysis per point, each failed."""
    import importlib

    from reut import stability_map
    from reut.linear import REGIMES

    mod = importlib.import_module("reut.sweep")
    calls = []
    real = mod._regime_codes
    monkeypatch.setattr(mod, "_regime_codes",
                        lambda s, lin, P: calls.append((s.k2, P.size)) or real(s, lin, P))
    P0 = np.linspace(1.0, 40.0, 40)  # stable below 5.547 N, then flutter (Sect. 2)
    ds = sweep(RIG, FrictionReut(P0=1.0), A0, grid={"k2": [1e-10, 0.5], "P0": P0},
               t_end=0.01, outputs=["outcome", "regime"], workers=1, chunk=80)  # one task
    assert calls.count((0.5, 40)) == 1 and (0.5, 1) not in calls
    assert calls.count((1e-10, 40)) == 1  # failed: then point by point
    assert calls.count((1e-10, 1)) == 40
    got = ds["regime"].sel(k2=0.5).values
    own = [REGIMES[int(stability_map(RIG.replace(k2=0.5), "reut", np.array([P])).regime[0])]
           for P in P0]
    assert list(got) == own and {"stable", "flutter"} <= set(own)
    assert set(ds["regime"].sel(k2=1e-10).values) == {"failed"}


def test_an_unwritable_netcdf_target_is_named_as_given(tmp_path, monkeypatch):
    """A NetCDF target is filled through a store beside it; where that cannot be written
    (a read-only folder), the message names the target the user gave (review: it named
    NAME.nc.partial.zarr alone)."""
    from reut import Column, FrictionReut, sweep

    mod = sys.modules["reut.sweep"]

    def unwritable(path):
        raise mod._Unwritable(path, "Permission denied")

    monkeypatch.setattr(mod, "_lock", unwritable)
    target = tmp_path / "new.nc"
    with pytest.raises(ParameterError) as err:
        sweep(Column.preset("bigoni2020"), FrictionReut(P0=15.0), (-0.2, -0.2),
              grid={"P0": [10.0, 15.0]}, t_end=0.1, store=target, progress=False)
    msg = str(err.value)
    assert msg.startswith(f"store {str(target)!r} cannot be written (nor new.nc.partial.zarr")
    assert msg.endswith("Permission denied; allowed: a folder this user can write")
    assert not target.exists()


def test_the_command_prints_the_outputs_asked_for_and_says_what_it_resumed(tmp_path):
    import json

    args = ("sweep", "--load", "reut", "--grid", "P0=4:8:3", "--grid", "k1=0.5,0.6",
            "--alpha0", "0.01", "0", "--t-end", "0.5", "--workers", "1", "--quiet",
            "--output", "n_steps", "--output", "final_alpha1")
    r = _reut(*args)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[2] == "P0 [N],k1 [N m/rad],outcome [-],n_steps [-],final_alpha1 [rad]"
    assert len(lines) == 3 + 6 and lines[0].endswith("points/s)")
    out = str(tmp_path / "s.zarr")
    first = json.loads(_reut(*args, "--out", out, "--json").stdout)
    again = json.loads(_reut(*args, "--out", out, "--json").stdout)
    assert (first["computed"], first["resumed"]) == (6, 0)
    assert (again["computed"], again["resumed"], again["points_per_second"]) == (0, 6, None)
    assert list(again["dims"]) == ["P0", "k1"]
    text = _reut(*args, "--out", out).stdout.splitlines()
    assert "0 computed" in text[0] and "6 already in" in text[0]
    assert f"read {out} (" in text[2], text  # nothing written (review: it said "wrote")
    # a NetCDF target resumes from its partial store, and says so; once whole, from the file
    nc = str(tmp_path / "s.nc")
    assert _reut(*args, "--out", nc + ".partial.zarr").returncode == 0  # as if interrupted
    text = _reut(*args, "--out", nc).stdout.splitlines()
    assert text[0].endswith(f"6 already in {nc}.partial.zarr (resumed)"), text[0]
    whole = json.loads(_reut(*args, "--out", nc, "--json").stdout)
    assert (whole["resumed"], whole["resumed_from"]) == (6, nc)
    assert text[3] == "P0 [N],k1 [N m/rad],outcome [-],n_steps [-],final_alpha1 [rad]"
    # --json without --out: the points are in the JSON (else they would be lost), as the
    # dataset holds them, "no value" as null
    alone = json.loads(_reut(*args, "--json").stdout)
    assert alone["outputs"] == ["outcome", "n_steps", "final_alpha1"]
    assert alone["units"] == {"P0": "N", "k1": "N m/rad", "outcome": "-", "n_steps": "-",
                              "final_alpha1": "rad"}
    ds = xr.open_dataset(out, engine="zarr")
    rows = [(P, k) for P in ds["P0"].values for k in ds["k1"].values]
    assert [(r["P0"], r["k1"]) for r in alone["table"]] == rows
    assert [r["n_steps"] for r in alone["table"]] == ds["n_steps"].values.ravel().tolist()
    assert [r["outcome"] for r in alone["table"]] == ds["outcome"].values.ravel().tolist()
    ds.close()


def test_what_no_point_can_run_is_refused_before_any_work():
    """A grid rotation at alpha_max alone, a sample none of whose draws is in range alone:
    refused (user audit: they ran, every point invalid, exit 0); a sample with some draws in
    range runs, the others invalid point by point."""
    rig = Column.preset("bigoni2020")
    load = FrictionReut(P0=15.0, law="coulomb")
    with pytest.raises(ParameterError, match=r"grid value alpha1_0=4 \(of 'alpha1_0=0.0,4.0'\): "
                                             "alpha1_0 = 4 rad "
                                             "reaches alpha_max"):
        sweep(rig, load, (None, 0.0), grid={"alpha1_0": [0.0, 4.0]}, t_end=0.2, workers=1)
    with pytest.raises(ParameterError, match=r"sample = \['k=uniform:-2:-1'\]: every draw is "
                                             r"out of range \(the first: parameter k1"):
        sweep(rig, load, (0.01, 0.0), sample={"k": "uniform:-2:-1"}, samples=3, seed=1,
              t_end=0.2, workers=1)
    # the draws are judged together: mu_s < the preset's mu_d alone, but not below its mu_d
    joint = sweep(rig, FrictionReut(P0=15.0, law="stribeck"), (0.01, 0.0), samples=2, seed=1,
                  sample={"mu_s": "uniform:0.3:0.4", "mu_d": "uniform:0.1:0.2"}, t_end=0.2,
                  workers=1, progress=False, outputs=["outcome"])
    assert "invalid" not in joint["outcome"].values.tolist()
    ds = sweep(rig, load, (0.01, 0.0), sample={"k": "uniform:-2:1"}, samples=3, seed=1,
               t_end=0.2, workers=1, progress=False)
    assert sorted(ds["outcome"].values.tolist()).count("invalid") == 2


def test_an_axis_of_a_parameter_the_runs_do_not_use_is_refused():
    """An axis along which every point is the same run (reut.friction.unused_parameters):
    eps under the exact Coulomb law, mu_s under the martins law, the rig under an ideal load;
    allowed where one law of a law axis takes it. The command line notes such a --set."""
    rig = Column.preset("bigoni2020")
    for load, grid, what in ((FrictionReut(P0=15.0, law="coulomb"), {"eps": [0.01, 0.1]},
                              "the exact coulomb law has none"),
                             (FrictionReut(P0=15.0), {"mu_s": [0.71, 0.9]}, "martins law"),
                             (Reut(10.0), {"v_p": [0.01, 0.05]}, "the reut load does not"),
                             (Reut(10.0), {"mu": [0.5, 0.9]}, "the reut load does not")):
        name = next(iter(grid))
        with pytest.raises(ParameterError, match=f"{name} cannot change any point: .*{what}"):
            sweep(rig, load, (0.01, 0.0), grid=grid, t_end=0.2, workers=1, progress=False)
    ds = sweep(rig, FrictionReut(P0=15.0), (0.01, 0.0), t_end=0.2, workers=1, progress=False,
               grid={"mu_s": [0.71, 0.9], "law": ["martins", "stribeck"]},
               outputs=["friction_load_mean"])
    mean = ds["friction_load_mean"].sel(law="stribeck").values
    assert mean[0] != mean[1]  # stribeck takes mu_s
    r = _reut("sweep", "--load", "friction", "--P0", "15", "--law", "coulomb", "--alpha0",
              "0.01", "0", "--t-end", "0.2", "--grid", "eps=0.01,0.1", "--workers", "1")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    r = _reut("simulate", "--load", "friction", "--P0", "15", "--law", "coulomb", "--alpha0",
              "0.01", "0", "--t-end", "0.2", "--set", "eps=0.5")
    assert r.returncode == 0 and "note: --set eps=... changes nothing" in r.stderr


def test_a_fixed_rotation_out_of_range_refuses_the_sweep_unless_an_axis_gives_it():
    with pytest.raises(ParameterError, match=r"alpha0\[0\] = 4.0 rad reaches alpha_max"):
        sweep(RIG, Reut(2.0), (4.0, 0.0), grid=["P0=2,3"], t_end=0.1, workers=1)
    ds = sweep(RIG, Reut(2.0), (4.0, 0.0), grid=["alpha1_0=-0.1,0.1"], t_end=0.1, workers=1)
    assert "invalid" not in set(ds["outcome"].values)  # the axis overrides alpha0[0]


def test_tasks_are_as_many_for_each_worker_and_hold_every_point_once():
    from reut.sweep import _tasks

    for n, workers in ((1000, 2), (999, 2), (100, 3), (7, 4), (1, 2)):
        tasks = _tasks(np.arange(n), workers, None)
        assert np.array_equal(np.sort(np.concatenate(tasks)), np.arange(n))
        assert len(tasks) % workers == 0 or len(tasks) == n
        assert max(t.size for t in tasks) - min(t.size for t in tasks) <= 1


def test_a_store_in_use_is_refused(tmp_path):
    from reut.sweep import _lock

    out = tmp_path / "busy.zarr"
    held = _lock(out)
    try:
        with pytest.raises(ParameterError, match="another sweep"):
            sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2,3"], t_end=1.0, store=out)
    finally:
        held.close()
    ds = sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2,3"], t_end=1.0, store=out,
               workers=1, command="reut sweep --grid P0=2,3")
    assert ds.attrs["command"] == "reut sweep --grid P0=2,3"
    # the sweep removes its lock file when it ends, refused or not (a NetCDF's partial store's
    # too); a lock taken on a file removed meanwhile is taken again on the new one
    assert not (tmp_path / ".busy.zarr.lock").exists()
    (tmp_path / "junk.zarr").mkdir()
    with pytest.raises(ParameterError, match="not a reut sweep store"):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2,3"], t_end=1.0,
              store=tmp_path / "junk.zarr")
    sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2,3"], t_end=1.0, workers=1,
          store=tmp_path / "s.nc")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["busy.zarr", "junk.zarr", "s.nc"]
    stale = _lock(out)
    import os

    os.unlink(stale.name)  # as its holder does on ending, while another waits
    again = _lock(out)
    assert os.stat(again.name).st_ino == os.fstat(again.fileno()).st_ino
    again.close()
    stale.close()


def test_plot_sweep_refuses_what_it_cannot_draw():
    from reut.plot import plot_sweep

    ds = sweep(RIG, FrictionReut(P0=6.0), A0, grid=["law=martins,coulomb"], t_end=2.0,
               workers=1)
    assert plot_sweep(ds).axes  # a categorical axis
    # the same axis as NetCDF reads it back (Python strings, dtype object): it was
    # "internal error: TypeError: unsupported operand type(s) for -: 'str' and 'str'"
    assert plot_sweep(ds.assign_coords(law=np.array(["martins", "coulomb"], dtype=object))).axes
    with pytest.raises(ParameterError, match="numeric"):
        plot_sweep(ds, "outcome")
    only = sweep(RIG, FrictionReut(P0=6.0), A0, grid=["P0=6,7"], t_end=2.0, workers=1,
                 outputs=["outcome"])
    with pytest.raises(ParameterError, match="numeric"):
        plot_sweep(only)


def test_plot_sweep_refuses_a_damaged_or_edited_dataset():
    # each of these reached matplotlib's or numpy's own error ("internal error" on the
    # command line): an unknown outcome, a coordinate not finite, an infinite amplitude, a
    # dimension without its coordinate (hostile review)
    from reut.plot import plot_sweep

    ds = sweep(RIG, Reut(5.0), (0.01, 0.0), grid=["P0=4,5,6"], t_end=0.5, workers=1)
    bad = {"not an outcome of reut": ds.assign(outcome=("P0", ["decay", "cycle", "decay"])),
           "not finite": ds.assign_coords(P0=[4.0, np.inf, 6.0]),
           "an infinity": ds.assign(final_time=("P0", [0.5, np.inf, 0.5])),
           "has no coordinate": ds.drop_vars("P0")}
    for match, broken in bad.items():
        with pytest.raises(ParameterError, match=match):
            plot_sweep(broken)
    assert plot_sweep(ds).axes


def test_one_worker_stores_each_task_before_the_next(tmp_path, monkeypatch):
    import importlib

    mod = importlib.import_module("reut.sweep")
    real = mod.run_points
    calls = []

    def flaky(spec, indices, states=None):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(spec, indices, states)

    monkeypatch.setattr(mod, "run_points", flaky)
    out = tmp_path / "one.zarr"
    with pytest.raises(KeyboardInterrupt):
        sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:6"], t_end=1.0, workers=1, chunk=1,
              store=out)
    assert int(_open(out)["done"].sum()) == 2  # the two tasks done before the interrupt
    monkeypatch.setattr(mod, "run_points", real)
    done = sweep(RIG, FrictionReut(P0=1.0), A0, grid=["P0=2:20:6"], t_end=1.0, workers=1,
                 store=out)  # the lock was released: resumable in the same process
    assert set(done["outcome"].values) != {""}


def test_fork_server_warm_up_loads_the_kernel_and_never_fails():
    """reut._forkserver.warm_kernels: the sweep's kernel is in memory afterwards (forked
    workers inherit it), and a bad description is ignored (the workers load it themselves)."""
    import json

    from reut import _codegen, _forkserver
    from reut.integrate import CompiledMethod, Rodas5P
    from reut.system import pack

    _forkserver.warm_kernels("not json")
    _forkserver.warm_kernels(json.dumps({"params": [1.0], "method": "rodas5p",
                                         "off_blade": True, "alpha_max": 3.0}))
    p = pack(Column.preset("bigoni2020"), FrictionReut(P0=15.0))
    _forkserver.warm_kernels(json.dumps({"params": [float(x) for x in p], "method": "rodas5p",
                                         "off_blade": True, "alpha_max": 3.0}))
    kern = _codegen.specialised_kernels(p)
    assert (kern, "integrate_batch", Rodas5P) in CompiledMethod._loaded_kernels
    # and the loops of each point's summary (reut.simulate.summarise)
    loaded = sys.modules["reut.simulate"]._OBSERVE_LOADED
    assert kern.observe_only in loaded and kern.observe_head in loaded
    assert not any(t.name == "reut-warm" for t in threading.enumerate())  # it ended


def test_one_point_between_two_ends_is_refused():
    """``P0=5:15:1`` dropped 15 silently; one value is written ``P0=5`` (or ``5:5:1``)."""
    assert parse_grid("P0=5:5:1").values == (5.0,)
    with pytest.raises(ParameterError, match="one point between two ends"):
        parse_grid("P0=5:15:1")


def test_a_damaged_store_is_refused_and_overwrite_recomputes_it(tmp_path):
    out = tmp_path / "w.zarr"
    base = ["sweep", "--load", "friction", "--alpha0", "-0.2", "-0.2", "--t-end", "0.3",
            "--workers", "1", "--quiet", "--grid", "P0=5:15:3", "--out", str(out)]
    assert _reut(*base).returncode == 0
    ref = _open(out)
    import shutil

    shutil.rmtree(out / "outcome")  # the consolidated metadata still lists it
    r = _reut(*base)
    assert r.returncode == 2 and "damaged sweep store (outcome missing" in r.stderr, r.stderr
    assert _reut(*base, "--overwrite").returncode == 0
    _same(ref, _open(out))
    # a chunk that does not decode, a definition that is not JSON: one line, exit 2, and
    # --overwrite computes the sweep again (user audit: they were internal errors, exit 1)
    (out / "done" / "0").write_bytes(b"garbage" * 10)
    r = _reut(*base)
    assert r.returncode == 2 and "an array does not decode" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1
    assert _reut(*base, "--overwrite").returncode == 0
    _same(ref, _open(out))
    for name in (".zattrs", ".zmetadata"):
        meta = json.loads((out / name).read_text())
        attrs = meta if name == ".zattrs" else meta["metadata"][".zattrs"]
        attrs["reut_sweep"] = attrs["reut_sweep"][:-5]
        (out / name).write_text(json.dumps(meta))
    r = _reut(*base)
    assert r.returncode == 2 and "is not readable JSON" in r.stderr, r.stderr
    assert _reut(*base, "--overwrite").returncode == 0
    _same(ref, _open(out))
    # its consolidated metadata deleted, the arrays whole: made again, the sweep resumed
    # (hostile review: "internal error: ValueError: .zmetadata", with --overwrite too)
    (out / ".zmetadata").unlink()
    r = _reut(*base)
    assert r.returncode == 0 and "internal error" not in r.stderr, r.stderr
    assert (out / ".zmetadata").is_file()
    _same(ref, _open(out))
    # a store reached through a symbolic link: another command with --overwrite replaces the
    # store the link names (rmtree refused the link: internal error), and the link stays
    shutil.copytree(out, tmp_path / "real.zarr")
    (tmp_path / "link.zarr").symlink_to("real.zarr")
    other = [*base[:-3], "P0=5:16:3", "--out", str(tmp_path / "link.zarr")]
    r = _reut(*other)
    assert r.returncode == 2 and "holds a sweep of another command" in r.stderr, r.stderr
    assert _reut(*other, "--overwrite").returncode == 0
    assert (tmp_path / "link.zarr").is_symlink()
    assert float(_open(tmp_path / "link.zarr")["P0"].values[-1]) == 16.0


def test_a_full_disk_at_the_netcdf_write_keeps_the_points(tmp_path, monkeypatch):
    """An OSError of the final write (a full disk) is one clear error, not an internal one;
    the partial store keeps every point, and the same call then writes the file."""
    import errno

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    kw = dict(grid=["P0=5:15:3"], t_end=0.3, workers=1, store=str(tmp_path / "s.nc"))
    with monkeypatch.context() as m:
        m.setattr(xr.Dataset, "to_netcdf", full)
        with pytest.raises(ParameterError, match="cannot be written: No space left on device"):
            sweep(RIG, FrictionReut(P0=1.0), A0, **kw)
    assert (tmp_path / "s.nc.partial.zarr").is_dir()
    ds = sweep(RIG, FrictionReut(P0=1.0), A0, **kw)
    assert (tmp_path / "s.nc").is_file() and not (tmp_path / "s.nc.partial.zarr").exists()
    assert list(ds["outcome"].values) == list(_open(tmp_path / "s.nc")["outcome"].values)


def test_a_finished_store_in_a_read_only_folder_is_read_back(tmp_path, monkeypatch):
    """A finished store of the same sweep where no lock file can be made (a read-only share;
    the tests run as root, so the folder's refusal is simulated at the lock's open) is read
    back (with --overwrite too, as the same sweep is resumed); an unfinished one or another
    sweep's is refused with the reason."""
    import builtins
    import errno

    rs = sys.modules["reut.sweep"]  # the module (reut.sweep is also the function's name)

    out = tmp_path / "ro.zarr"
    kw = dict(grid=["P0=5:15:3"], t_end=0.3, workers=1, store=str(out))
    ref = sweep(RIG, FrictionReut(P0=1.0), A0, **kw)

    def read_only(name, *a, **k):
        if str(name).endswith(".lock"):
            raise OSError(errno.EROFS, "Read-only file system")
        return builtins.open(name, *a, **k)

    monkeypatch.setattr(rs, "open", read_only, raising=False)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    for args in (kw, dict(kw, overwrite=True)):  # the same sweep is resumed, as ever
        _same(ref, sweep(RIG, FrictionReut(P0=1.0), A0, **args))
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing written
    for args in (dict(kw, grid=["P0=5:16:3"]), dict(kw, grid=["P0=5:16:3"], overwrite=True)):
        with pytest.raises(ParameterError, match="cannot be written: Read-only file system"):
            sweep(RIG, FrictionReut(P0=1.0), A0, **args)
    import zarr

    zarr.open_group(str(out), mode="r+", zarr_format=2)["done"][0] = False  # unfinished
    with pytest.raises(ParameterError, match="cannot be written: Read-only file system"):
        sweep(RIG, FrictionReut(P0=1.0), A0, **kw)


def test_overwrite_never_deletes_a_folder_that_is_not_a_store(tmp_path):
    """--overwrite replaced any folder of the --out name, a user's files included."""
    out = tmp_path / "e.zarr"
    (out / "sub").mkdir(parents=True)
    (out / "sub" / "data.txt").write_text("mine")
    r = _reut("sweep", "--load", "friction", "--alpha0", "-0.2", "-0.2", "--t-end", "0.2",
              "--workers", "1", "--quiet", "--grid", "P0=5:15:2", "--out", str(out),
              "--overwrite")
    assert r.returncode == 2 and "is a folder that is not a sweep store" in r.stderr, r.stderr
    assert (out / "sub" / "data.txt").read_text() == "mine"


def test_messages_name_the_input_and_what_is_allowed(tmp_path):
    """One line, exit 2, for: a seed of more than 18 digits, an --out under a file, an output
    asked twice, an empty --in of plot sweep (user audit)."""
    (tmp_path / "f.txt").write_text("")
    base = ["sweep", "--load", "reut", "--P0", "1", "--alpha0", "0.01", "0", "--t-end", "0.2",
            "--workers", "1"]
    for args, said in (
            (["--sample", "k=uniform:0.5:0.6", "--samples", "2", "--seed", "9" * 19],
             "has more than 18 digits; allowed: an integer >= 0 of at most 18 digits"),
            (["--grid", "P0=1,2", "--out", str(tmp_path / "f.txt" / "x.zarr")],
             "is a file, not a folder"),
            (["--grid", "P0=1,2", "--output", "period", "--output", "period"],
             "output 'period' is asked for twice")):
        r = _reut(*base, *args)
        assert r.returncode == 2 and said in r.stderr, r.stderr
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    r = _reut("plot", "sweep", "--in", "", "--out", str(tmp_path / "x.png"))
    assert r.returncode == 2 and "is an empty name" in r.stderr, r.stderr
    r = _reut("critical", "--set", "k1=1", "--set", "k1=2")  # was silently the last
    assert r.returncode == 2 and "--set k1=... is given twice" in r.stderr, r.stderr


def test_an_nc_name_ending_in_a_separator_and_mu_d_above_mu_s_are_refused_with_their_way_out(
        tmp_path):
    target = tmp_path / "new.nc"
    with pytest.raises(ParameterError, match="ends in a separator, the name of a folder"):
        sweep(RIG, FrictionReut(P0=15.0), grid={"mu": [0.5]}, alpha0=(-0.2, -0.2),
                   t_end=0.1, store=str(target) + "/")
    assert not target.exists()  # Path('new.nc/') is 'new.nc': it was written as that file
    with pytest.raises(ParameterError, match="below mu_d = 0.8.*or the axis mu, which sets "
                                             "mu_s = mu_d together"):
        sweep(RIG, FrictionReut(P0=15.0), grid={"mu_d": [0.5, 0.8]}, alpha0=(-0.2, -0.2),
                   t_end=0.1)


def test_a_failed_point_has_no_final_state_and_no_contact_statistics():
    """A point whose integration failed (max_steps reached) kept the stick fraction, the
    switches, the mean and median load and the final state of its partial run, which read
    as the run's results (hostile review): they are NaN (-1 for the switches), as
    reut.simulate's Trajectory gives None for them; where it stopped and what it cost stay."""
    ds = sweep(RIG, FrictionReut(P0=15.0), A0, grid={"P0": [5.0, 10.0]}, t_end=10.0,
               max_steps=2000, workers=1, progress=False)
    assert list(ds["outcome"].values) == ["integration_failed"] * 2
    for name in ("stick_fraction", "friction_load_mean", "friction_load_median",
                 "final_alpha1", "final_omega2"):
        assert np.isnan(ds[name].values).all(), name
    assert (ds["switches"].values == -1).all()
    assert (ds["n_steps"].values == 2000).all() and (ds["final_time"].values > 0).all()
    tr = simulate(RIG, FrictionReut(P0=5.0), A0, t_end=10.0, max_steps=2000)
    assert tr.outcome == "integration_failed"
    assert tr.stick_fraction is tr.switches is tr.friction_load_mean is None
    assert tr.to_dict()["final_state"] is None and tr.final_time == ds["final_time"].values[0]
    # and why it failed, per point (a sweep's failed points kept no reason): the command
    # line counts them
    from types import SimpleNamespace

    from reut.cli_sweep import _summary, _text

    assert list(ds["failure"].values) == ["max_steps"] * 2
    assert tr.failure == tr.to_dict()["failure"] == "max_steps"
    summary = _summary(ds, 1.0, SimpleNamespace(out=None, json=False), 2) | {"asked": None}
    assert "integration failures: max_steps 2" in _text(ds, summary)
    ok = sweep(RIG, FrictionReut(P0=15.0), A0, grid={"P0": [5.0]}, t_end=0.5, workers=1,
               progress=False)
    assert list(ok["failure"].values) == [""] and ok["failure"].attrs["units"] == "-"
    assert simulate(RIG, FrictionReut(P0=5.0), A0, t_end=0.5).to_dict()["failure"] is None


@pytest.mark.parametrize("reply", [None, b"HTTP/1.1 400 Bad Request\r\n\r\n"])
def test_scheduler_that_is_not_dask_is_refused_in_bounded_time(monkeypatch, capsys, reply):
    """--scheduler at a server that accepts and never answers held distributed's Client for
    ever (it bounds the connection, not the handshake); one that answers in another protocol
    gave "internal error: MemoryError" (a length read from an HTTP reply). Both are asked
    who they are first, within PROBE_SECONDS (1 s here): one line, exit 2."""
    import socket

    from reut import cli, cli_sweep

    monkeypatch.setattr(cli_sweep, "PROBE_SECONDS", 1.0)
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    held = []

    def serve():
        try:
            conn, _ = server.accept()
        except OSError:
            return
        held.append(conn)
        if reply is not None:
            conn.sendall(reply)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        t0 = time.monotonic()
        status = cli.main(["sweep", "--load", "friction", "--grid", "P0=5:15:3", "--alpha0",
                           "-0.2", "-0.2", "--t-end", "0.5", "--quiet", "--scheduler",
                           f"tcp://127.0.0.1:{port}"])
        err = capsys.readouterr().err
        assert status == 2 and time.monotonic() - t0 < 30
        assert "no Dask scheduler answers there" in err and "Traceback" not in err, err
        assert ("nothing answered within 1 s" if reply is None
                else "does not speak Dask's protocol") in err
        assert len(err.strip().splitlines()) == 1, err
    finally:
        server.close()
        for c in held:
            c.close()


def test_a_sweep_too_long_to_finish_says_so_up_front(tmp_path):
    """reut simulate notes up front that a t_end of 1e9 s is 1.1e9 natural periods and will
    stop at max_steps; the sweep ran for minutes without a word (hostile review). It says it
    once, first, as simulate does."""
    import select

    proc = subprocess.Popen([str(BIN / "reut"), "sweep", "--load", "friction", "--alpha0",
                             "-0.2", "-0.2", "--quiet", "--grid", "P0=5,10", "--t-end", "1e9",
                             "--workers", "1"], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        ready, _, _ = select.select([proc.stderr], [], [], 120)
        line = proc.stderr.readline() if ready else ""
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert line.startswith("reut: note: t_end = 1e+09 s is 1.13e+09 natural periods"), line


def test_a_rig_axis_sets_the_rig_where_the_load_carries_it():
    """An axis over v_p or mu_d on a Column was written into the column, where the load's
    own value (FrictionReut(v_p=0.02)) took precedence: every point was the same run, without
    a word (hostile review). Each point equals reut.simulate with that value."""
    loads = (FrictionReut(P0=15.0, v_p=0.02), FrictionReut(P0=15.0))  # on the load / column
    for load in loads:
        # 5 s: at v_p = 0.04 m/s a 3-s run still grows onto its cycle (its 0.75-s windows
        # rise 4 % each), transient
        ds = sweep(RIG, load, A0, grid={"v_p": [0.005, 0.04]}, t_end=5.0, workers=1,
                   progress=False)
        by_hand = [simulate(RIG.replace(v_p=v), FrictionReut(P0=15.0), A0,
                            t_end=5.0).amplitude_alpha1 for v in (0.005, 0.04)]
        assert list(ds["amplitude_alpha1"].values) == by_hand
    assert by_hand[0] < 0.2 < 0.4 < by_hand[1]  # v_p matters: 0.165 and 0.467 rad
    strib = FrictionReut(P0=15.0, law="stribeck", mu_s=0.9, mu_d=0.71)
    ds = sweep(RIG, strib, A0, grid={"mu_d": [0.4]}, t_end=3.0, workers=1, progress=False)
    assert ds["amplitude_alpha1"].values[0] == simulate(
        RIG, FrictionReut(P0=15.0, law="stribeck", mu_s=0.9, mu_d=0.4), A0,
        t_end=3.0).amplitude_alpha1


def test_critical_load_outputs_are_found_beyond_the_default_range():
    """flutter_load was NaN where the load exists: the default range of critical_loads
    scales with k1 (25 k1/l1 = 6.8 N for k1 = 0.0327 N m/rad), and the flutter load, set by
    k2, is 8.41 N (hostile review). The sweep widens the range where it finds none; the
    values are critical_loads' over a range that holds them."""
    from reut import Dead, critical_loads

    ks = [0.0327, 0.531]
    ds = sweep(RIG, Reut(10.0), (0.01, 0.0), grid={"k1": ks},
               outputs=["flutter_load", "divergence_load"], t_end=0.01, workers=1,
               progress=False)
    for k, fl, dl in zip(ks, ds["flutter_load"].values, ds["divergence_load"].values,
                         strict=True):
        cl = critical_loads(RIG.replace(k1=k), "reut", (-1000.0, 1000.0))
        assert (fl, dl) == (cl.first("flutter"), cl.first("divergence"))
    assert ds["flutter_load"].values[0] == pytest.approx(8.41006, abs=1e-5)
    assert "1e4 times the default range" in ds["flutter_load"].attrs["long_name"]
    dead = sweep(RIG, Dead(10.0), (0.01, 0.0), grid={"P0": [10.0]}, outputs=["flutter_load"],
                 t_end=0.01, workers=1, progress=False)
    assert np.isnan(dead["flutter_load"].values[0])  # a dead load never flutters


def test_a_long_axis_is_judged_at_its_extremes_and_its_smallest_magnitude():
    """Of an axis of more than CHECKED_VALUES values, a spread, its ends, its extremes and
    its smallest in magnitude are judged up front: a value out of range there that the
    spread misses is refused, v_p = 0 in the middle of an axis across 0 too (review of the
    sweeps: only the extremes had been judged); a sample of 1000 draws with a few in range
    still runs (its draws are judged up to CHECKED_DRAWS)."""
    S = sys.modules["reut.sweep"]
    n = 3 * S.CHECKED_VALUES + 1
    picked = set(np.linspace(0, n - 1, S.CHECKED_VALUES).astype(int).tolist())
    hole = next(i for i in range(1, n - 1) if i not in picked)
    for bad, match in ((-1.0, "grid value P0=-1"), (1e300, "grid value P0=1e\\+300")):
        values = np.linspace(5.0, 6.0, n)
        values[hole] = bad  # the axis's smallest or largest value, off the spread
        for workers in (1, 2):
            with pytest.raises(ParameterError, match=match):
                sweep(RIG, FrictionReut(P0=1.0), A0, grid={"P0": values}, t_end=0.01,
                      workers=workers, progress=False, outputs=["outcome"])
    v_p = np.linspace(-0.02, 0.02, n + 1)  # no 0 among them
    spread = set(np.linspace(0, n, S.CHECKED_VALUES).astype(int).tolist())
    middle = next(i for i in range(n // 2, n) if i not in spread)
    v_p[middle] = 0.0  # neither an extreme nor on the spread: the smallest in magnitude
    with pytest.raises(ParameterError, match="grid value v_p=0: parameter v_p = 0.0"):
        sweep(RIG, FrictionReut(R=10.0, law="tanh"), A0, grid={"v_p": v_p}, t_end=0.01,
              workers=1, progress=False, outputs=["outcome"])
    # of 1000 draws of eps around -0.3 (sd 0.1), a few are positive: the sweep runs
    ds = sweep(RIG, FrictionReut(P0=15.0), A0, sample={"eps": "normal:-0.3:0.1"},
               samples=1000, seed=0, t_end=0.01, workers=1, progress=False,
               outputs=["outcome"])
    out = ds["outcome"].values.tolist()
    assert 0 < len(out) - out.count("invalid") < 10


def test_a_batchs_runs_share_no_writable_memory():
    """integrate_batch hands each run views of the batch's arrays: read-only, so that a
    change to one run's times or samples cannot reach another's (review of the sweeps)."""
    from reut.integrate import Problem, get_integrator
    from reut.system import pack

    p = pack(RIG, FrictionReut(P0=15.0))
    probs = [Problem(params=p, y0=np.array([a, a, 0.0, 0.0]), t_end=0.01, off_blade=True,
                     alpha_max=np.pi) for a in (-0.2, 0.1)]
    sols = get_integrator("rodas5p").integrate_batch(probs, np.linspace(0.0, 0.01, 11),
                                                     rtol=1e-6, atol=1e-9)
    for sol in sols:
        for arr in (sol.t, sol.y):
            with pytest.raises(ValueError, match="read-only"):
                arr[0] = -1.0
    assert sols[0].y[0, 0] == -0.2 and sols[1].y[0, 0] == 0.1


def test_the_outputs_keep_their_order_whatever_the_target(tmp_path):
    """Review: a Zarr store lists its arrays by name, and the dataset read back from one had
    them so (the JSON's outputs, units and table too): the outputs' order, in memory, in
    Zarr, in NetCDF and read back from a finished file (scipy's NetCDF lists the strings
    first)."""
    kw = dict(grid=["P0=2,4"], t_end=0.2, workers=1, outputs=["period", "n_steps", "outcome"])
    orders = [list(sweep(RIG, Reut(1.0), (0.01, 0.0), store=store, **kw).data_vars)
              for store in (None, tmp_path / "o.zarr", tmp_path / "o.nc")]
    again = sweep(RIG, Reut(1.0), (0.01, 0.0), store=tmp_path / "o.nc", **kw)  # the file's
    assert orders + [list(again.data_vars)] == [["period", "n_steps", "outcome"]] * 4


def test_a_store_that_lost_results_or_is_not_ours_is_refused(tmp_path, monkeypatch):
    """Review: a store whose chunk files of done points were lost (a partial copy) read back
    as fill values and was taken as finished, every outcome ''; --overwrite deleted a Zarr
    store of another program, while its advice to a folder of other files was --overwrite,
    which refused it; a store removed while the sweep wrote into it ended in an internal
    error, the folder then refused even with --overwrite."""
    import shutil
    import sys as _sys

    kw = dict(grid=["P0=2,4,6"], t_end=0.2, workers=1)
    good = tmp_path / "s.zarr"
    sweep(RIG, Reut(1.0), (0.01, 0.0), store=good, **kw)
    for array in ("outcome", "final_time"):
        lost = tmp_path / f"lost_{array}.zarr"
        shutil.copytree(good, lost)
        (lost / array / "0").unlink()
        with pytest.raises(ParameterError, match=r"is a damaged sweep store \(the results of "
                                                 r"points are lost: .*overwrite=True to compute"):
            sweep(RIG, Reut(1.0), (0.01, 0.0), store=lost, **kw)
        again = sweep(RIG, Reut(1.0), (0.01, 0.0), store=lost, overwrite=True, **kw)
        ref = xr.open_zarr(good).load().drop_vars("done")[list(again.data_vars)]
        xr.testing.assert_identical(again.drop_attrs(), ref.drop_attrs())
    other = tmp_path / "other.zarr"
    xr.Dataset({"a": ("x", np.arange(3))}).to_zarr(other, zarr_format=2)
    mine = tmp_path / "mine.zarr"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    for path, what in ((other, "a Zarr store that reut sweep did not make"),
                       (mine, "a folder that is not a sweep store")):
        with pytest.raises(ParameterError, match=f"exists and is {what}; allowed: a new name "
                                                 r"\(overwrite=True replaces only"):
            sweep(RIG, Reut(1.0), (0.01, 0.0), store=path, **kw)
        with pytest.raises(ParameterError, match=f"is {what}, and overwrite=True replaces "):
            sweep(RIG, Reut(1.0), (0.01, 0.0), store=path, overwrite=True, **kw)
    assert (mine / "notes.txt").read_text() == "mine" and (other / "a").is_dir()
    # removed while the sweep writes: said at its next write; its remains are replaceable
    store_cls = _sys.modules["reut.sweep"]._Store
    write = store_cls.write

    def removed_first(self, results):
        (self.path / ".zgroup").unlink(missing_ok=True)
        return write(self, results)

    monkeypatch.setattr(store_cls, "write", removed_first)
    gone = tmp_path / "gone.zarr"
    with pytest.raises(ParameterError, match="was removed while the sweep wrote into it"):
        sweep(RIG, Reut(1.0), (0.01, 0.0), store=gone, **kw)
    monkeypatch.setattr(store_cls, "write", write)
    shutil.rmtree(gone)
    (gone / "outcome").mkdir(parents=True)  # the remains of its arrays alone
    (gone / "outcome" / "0").write_bytes(b"x")
    assert sweep(RIG, Reut(1.0), (0.01, 0.0), store=gone, overwrite=True, **kw).sizes["P0"] == 3

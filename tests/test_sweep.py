"""Sweeps: resumable after kill -9, results equal the individual runs, failures recorded."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from sandslug.run import run
from sandslug.diagnostics import summarise
from sandslug.sweep import load_sweep, point_key, resolve_key, run_sweep
from sandslug.errors import SpecError

SWEEP = """base = "rigid"
[grid]
"sand.seed" = [0, 1, 2, 3]
[run]
t_end_bar = 1.0
"""
SMALL = '[sand]\nwidth = 3e-3\nheight = 3e-3\n'


def _write(tmp_path, text):
    spec = tmp_path / "small.toml"
    spec.write_text('base = "rigid"\n' + SMALL)
    f = tmp_path / "sweep.toml"
    f.write_text(text.replace('base = "rigid"', 'base = "small.toml"'))
    return f


def test_keys_resolve_and_refuse_ambiguity():
    assert resolve_key("sigma_bar") == ("target", "sigma_bar")
    assert resolve_key("sand.seed") == ("sand", "seed")
    with pytest.raises(SpecError, match="ambiguous"):
        resolve_key("density")
    with pytest.raises(SpecError, match="not a spec field"):
        resolve_key("sigma_barr")


def test_results_equal_individual_runs_and_failures_are_recorded(tmp_path):
    f = _write(tmp_path, SWEEP + '[[points]]\n"sand.seed" = 9\n"run.dt" = 3e-7\n')
    sw = load_sweep(f)
    r = run_sweep(sw, tmp_path / "out", workers=0, progress=False)
    assert r["points"] == 5 and r["failed"] == 1 and r["ran"] == 4
    bad = point_key(sw.specs[-1])
    rec = json.loads((tmp_path / "out" / "failed" / f"{bad}.json").read_text())
    assert "stability limit" in rec["error"]  # refused, recorded, the others ran
    ds = xr.open_dataset(tmp_path / "out" / "results.nc", engine="h5netcdf")
    assert np.isnan(ds.I_t_max_over_I0.values[-1])
    # the point of seed 2 against a direct run of the same spec
    sp = sw.specs[2]
    res = run(sp)
    direct = summarise(res, sp.sand.p0, sp.sand.I0, sp.sand.time_unit, None)
    assert ds.I_t_max_over_I0.values[2] == direct["I_t_max_over_I0"]
    assert ds.n_steps.values[2] == direct["n_steps"]


def _finished(out):
    return {d.parent.name: d.stat().st_mtime_ns for d in (out / "points").glob("*/summary.json")
            if not d.parent.name.startswith(".")}


def test_killed_sweep_resumes_without_recomputing(tmp_path):
    f = _write(tmp_path, SWEEP.replace("[0, 1, 2, 3]", "[0, 1, 2, 3, 4, 5]"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "sandslug.cli", "sweep", str(f), "--out", str(out),
           "--workers", "1"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    t0 = time.time()
    while time.time() - t0 < 180:
        if (out / "points").exists() and len(_finished(out)) >= 2:
            break
        time.sleep(0.1)
    import os

    os.killpg(p.pid, signal.SIGKILL)  # the sweep and its Dask workers
    p.wait()
    done = _finished(out)
    assert 2 <= len(done) < 6
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"{len(done)} already done" in r.stdout
    after = _finished(out)
    assert len(after) == 6
    assert all(after[k] == v for k, v in done.items())  # finished points were not recomputed
    # the point in flight when the sweep was killed left only a temporary folder, never counted


def test_worker_killed_mid_run_loses_only_its_point(tmp_path):
    import os

    import psutil

    f = _write(tmp_path, SWEEP.replace("[0, 1, 2, 3]", "[0, 1, 2, 3, 4, 5]"))
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "sandslug.cli", "sweep", str(f), "--out",
                          str(out), "--workers", "1"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 180:
        if (out / "points").exists() and len(_finished(out)) >= 2:
            break
        time.sleep(0.05)
    before = _finished(out)
    # the Dask worker process: spawned by the sweep's LocalCluster
    workers = [c for c in psutil.Process(p.pid).children(recursive=True)
               if "spawn_main" in " ".join(c.cmdline())]
    assert workers
    for w in workers:
        try:
            os.kill(w.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    stdout, stderr = p.communicate(timeout=300)
    after = _finished(out)
    assert len(after) + len(list((out / "failed").glob("*.json"))) == 6, stdout + stderr
    assert all(after[k] == v for k, v in before.items())  # finished points untouched
    # whatever the kill cost is recovered by running the sweep again
    r = subprocess.run([sys.executable, "-m", "sandslug.cli", "sweep", str(f), "--out", str(out),
                        "--workers", "1"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and len(_finished(out)) == 6, r.stdout + r.stderr

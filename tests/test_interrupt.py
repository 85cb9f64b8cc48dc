"""A run stopped by a signal without checkpoints keeps what it computed and says where; a run
refused for bad input leaves its folder unclaimed (issue 11 item 5)."""
import json
import signal
import subprocess
import sys
import time

import numpy as np


def _start(spec, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "sandslug.cli", "simulate", str(spec), "--out",
                             str(out), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def test_sigint_without_checkpoints_keeps_a_partial_history(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\n[target]\nattachment = "attached"\n'
                    '[run]\nt_end_bar = 3000.0\n')
    out = tmp_path / "run"
    p = _start(spec, out, "--frames", "400")  # frames are written as they are taken
    t0 = time.time()
    while not list((out / "frames").glob("*_0001.vtu")) and time.time() - t0 < 300:
        time.sleep(0.05)  # now it is inside the time loop
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    assert str(out) in err and "resume DIR" not in err and "--checkpoint-every" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted"
    h = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    assert len(h) > 2
    # what was kept is physics, not padding: t increases and the slug's momentum is conserved
    assert np.all(np.diff(h["t"]) > 0)
    assert h["momentum_error"].max() < 1e-9


def test_refused_run_leaves_no_folder_and_a_plain_rerun_works(tmp_path, cli):
    out = tmp_path / "r"
    r = cli("simulate", "--preset", "G-III", "--set", "run.dt=1e-6", "--set", "sand.width=2e-3",
            "--t-end-bar", "0.05", "--out", out)
    assert r.returncode == 2 and r.stderr.startswith("error:") and "run.dt" in r.stderr
    assert not out.exists()
    r = cli("simulate", "--preset", "G-III", "--set", "sand.width=2e-3", "--t-end-bar", "0.05",
            "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "summary.json").exists()


def test_sigint_in_a_3d_run_keeps_its_partial_history(tmp_path):
    """The 3D scenarios (spheres on a hex plate) keep what they computed too: the history with
    its derived columns (p_f, p_t), its momentum to round-off."""
    spec = tmp_path / "s.toml"
    spec.write_text('base = "clamped-circular-3d"\n[sand]\ndiameter = 1.5e-3\n'
                    '[target]\nradius = 0.04\n[run]\nt_end = 0.05\n')
    out = tmp_path / "run"
    p = _start(spec, out, "--frames", "2000", "--threads", "1", "--force")
    t0 = time.time()
    while not list((out / "frames").glob("*_0002.vtu")) and time.time() - t0 < 600:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted"
    h = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    assert len(h) > 2 and "p_f" in h.dtype.names
    assert h["momentum_error"].max() < 1e-12

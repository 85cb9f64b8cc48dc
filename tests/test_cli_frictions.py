"""Issue 24's contracts at the command line: a fast start, plausibility before allocation, unit
slips, and signals honoured in every phase (exit 130 / 143, no folder claimed before the first
step)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
HEAVY = ("numba", "scipy", "matplotlib", "xarray", "dask", "distributed", "optuna")


def cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "sandslug.cli", *args], capture_output=True,
                          text=True, env=ENV, **kw)


def test_cli_module_imports_nothing_heavy():
    """--help, --version and argument errors import only the CLI's own light modules."""
    code = ("import sys, sandslug.cli; print(' '.join(m for m in %r if m in sys.modules))"
            % (HEAVY,))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [], f"imported at startup: {r.stdout}"


def test_version_and_argument_error_answer_without_heavy_modules():
    code = ("import sys\nfrom sandslug.cli import main\ntry:\n    main(sys.argv[1:])\n"
            "except SystemExit as e:\n    print('rc', e.code, ' '.join(m for m in %r if m in "
            "sys.modules))" % (HEAVY,))
    for args, rc in ((["--version"], 0), (["simulate", "--bogus"], 2)):
        r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                           env=ENV)
        assert r.stdout.strip().splitlines()[-1] == f"rc {rc}", (r.stdout, r.stderr)


def _slip(tmp_path, text="base = \"G-II\"\n[sand]\nheight = 30\n"):
    f = tmp_path / "slip.toml"
    f.write_text(text)
    return f


def test_thirty_metre_slug_refused_with_key_value_estimate_limit(tmp_path):
    f = _slip(tmp_path)
    out = tmp_path / "run"
    r = cli("simulate", str(f), "--out", str(out), timeout=120)
    assert r.returncode == 2
    err = [ln for ln in r.stderr.splitlines() if ln.startswith("error:")]
    assert len(err) == 1 and "Traceback" not in r.stderr
    # N = round(ρ̄ W H/(π D²/4)) = 0.2 · 0.01 · 30 / (π 0.0002²/4) = 1,909,859 discs
    assert "sand.height = 30 m" in err[0] and "1,909,859 discs" in err[0]
    assert "run.max_particles = 1,000,000" in err[0] and "--force" in err[0]
    assert "unit slip" in r.stderr  # the warning names the likely slip
    assert not out.exists()  # nothing claimed
    lum = cli("lumped", "--spec", str(f))  # the same warning from the lumped model
    assert lum.returncode == 0 and "warning: sand.height = 30 m is far above" in lum.stderr


def test_limits_are_lifted_by_the_run_keys(tmp_path):
    from sandslug.errors import SandslugError
    from sandslug.plausible import check_plausible
    from sandslug.spec import load_spec_file, with_overrides

    sp = load_spec_file(_slip(tmp_path))
    with pytest.raises(SandslugError, match="run.max_particles"):
        check_plausible(sp)
    lifted = with_overrides(sp, {"run": {"max_particles": 2_000_000}})
    with pytest.raises(SandslugError, match="would take"):  # then the days limit
        check_plausible(lifted)
    assert check_plausible(lifted, force=True).n_particles == 1_909_859
    fine = with_overrides(sp, {"target": {"lateral_size": 1e-7}, "sand": {"height": 0.01}})
    with pytest.raises(SandslugError, match=r"target.lateral_size = 1e-07 m .*run.max_elements"):
        check_plausible(fine)


@pytest.mark.parametrize("preset", ["G-III", "clamped-sandwich", "rigid"])
def test_estimate_counts_are_what_the_run_builds(preset):
    """The discs and elements estimated from the spec are those the scenario builds."""
    from sandslug.plausible import estimate
    from sandslug.scenarios.sand import slug_for
    from sandslug.spec import load_preset

    sp = load_preset(preset)
    est = estimate(sp)
    assert est.n_particles == slug_for(sp.sand, y0=0.0).x.shape[0]
    n_el = sp.target.build_model(sp.sand).mesh.n_elements if sp.target.has_structure else 0
    assert est.n_elements == n_el
    assert est.n_steps > 100 and est.line().startswith("estimate: ")


@pytest.mark.parametrize("preset", ["rigid-3d", "rigid-3d-periodic"])
def test_3d_estimate_counts_the_spheres_the_packing_places(preset):
    """In 3D the estimate is the model's spheres (a quarter of the cylinder by default), the
    number the packing places, so a 3D unit slip is refused on the sphere count too."""
    from sandslug.errors import SandslugError
    from sandslug.plausible import check_plausible, estimate
    from sandslug.scenarios.sand import slug3_for
    from sandslug.spec import load_preset, with_overrides

    sp = with_overrides(load_preset(preset), {"sand": {"height": 1e-3, "width": 4e-3}})
    n = slug3_for(sp.sand).x.shape[0]
    assert estimate(sp).n_particles == pytest.approx(n, rel=0.01, abs=2)
    with pytest.raises(SandslugError, match=r"spheres, above run.max_particles"):
        check_plausible(with_overrides(sp, {"sand": {"height": 30.0}}))


def _signalled(tmp_path, sig, when):
    """simulate a 6 cm wide G-II slug (SIGINT ignored on entry, as for a script's background job)
    and send ``sig`` at ``when``: "start" (during the imports) or "estimate" (as the estimate
    line is printed, before anything is built)."""
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "sandslug.cli", "simulate", "--preset", "G-II",
                          "--set", "sand.width=0.06", "--out", str(out)],
                         stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=ENV,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    if when == "start":  # as soon as main() holds the signals (before its heavy imports)
        bit = 1 << (signal.SIGTERM - 1)
        while p.poll() is None:
            caught = Path(f"/proc/{p.pid}/status").read_text().split("SigCgt:")[1].split()[0]
            if int(caught, 16) & bit:
                break
            time.sleep(0.01)
    else:
        for line in p.stderr:
            if line.startswith("estimate:"):
                break
    p.send_signal(sig)
    try:
        _, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    return p.returncode, err, out


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_imports_ends_the_run_and_claims_no_folder(tmp_path, sig, code):
    rc, err, out = _signalled(tmp_path, sig, "start")
    assert rc == code, err
    assert "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_setup_ends_the_run(tmp_path, sig, code):
    rc, err, out = _signalled(tmp_path, sig, "estimate")
    assert rc == code, err
    assert "Traceback" not in err
    if out.exists():  # reached its first step: what it computed is kept, marked interrupted
        s = json.loads((out / "summary.json").read_text())
        assert s["status"] == "interrupted" and s["complete"] is False

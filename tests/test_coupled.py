"""Coupled discs + FE structure (§3.1, 3.4): momentum, the core's crush against the lumped model,
attachment-independence of the compression, an elastic-only core, resume bit for bit."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from sandslug.scenarios.coupled import CoupledStepper, run_coupled
from sandslug.lumped import solve
from sandslug.spec import load_preset, with_overrides

NARROW = {"width": 2e-3}


def narrow(preset, run=None, target=None, sand=None):
    return with_overrides(load_preset(preset), {"sand": {**NARROW, **(sand or {})},
                                                "run": run or {}, "target": target or {}})


@pytest.fixture(scope="module")
def g3_runs():
    out = {}
    for att in ("unattached", "attached"):
        sp = narrow("G-III", run={"t_end_bar": 2.6}, target={"attachment": att})
        out[att] = (sp, run_coupled(sp))
    return out


def test_momentum_balance_to_round_off(g3_runs):
    for att, (sp, r) in g3_runs.items():
        assert r.info["momentum_balance_error"] < 1e-9, att


def test_core_transmits_sigma_c_while_it_crushes(g3_runs):
    sp, r = g3_runs["unattached"]
    h = r.history
    tb = h["t"] / sp.sand.time_unit
    sigma_c = sp.target.plate(sp.sand).sigma_c
    m = (tb > 0.4) & (tb < 1.8)
    # the plastic shock carries σ_c + ρ_c v²/ε_D to... the rear sees σ_c (Eq. 2.3 with v = 0)
    assert np.mean(h["p_t"][m]) == pytest.approx(sigma_c, rel=0.05)


def test_G_III_compression_follows_the_lumped_model(g3_runs):
    sp, r = g3_runs["unattached"]
    lumped = solve(0.35, 1.0)
    tb = r.history["t"] / sp.sand.time_unit
    e = r.history["eps_c"] / 0.8
    assert e.max() == pytest.approx(lumped.eps_c_max_over_eps_D, rel=0.10)
    for t in (0.5, 1.0, 1.5):
        assert np.interp(t, tb, e) == pytest.approx(
            np.interp(t, lumped.t_bar, lumped.eps_c_over_eps_D), rel=0.12, abs=0.01)


def test_attached_and_unattached_compress_alike(g3_runs):
    a, u = g3_runs["attached"][1].history, g3_runs["unattached"][1].history
    n = min(len(a["eps_c"]), len(u["eps_c"]))
    assert np.max(np.abs(a["eps_c"][:n] - u["eps_c"][:n])) < 0.01 * 0.8


def test_strong_core_stays_elastic():
    sp = narrow("G-IV", run={"t_end_bar": 1.0})
    r = run_coupled(sp)
    assert r.info["momentum_balance_error"] < 1e-9
    # "only elastic core compression strains less than about 1 %" (§3.4); the narrow slug's
    # force is spikier than W = 10 mm's, so the bound on the peak is looser than on the mean
    eps = r.history["eps_c"]
    assert np.mean(np.abs(eps)) < 0.01 and np.max(np.abs(eps)) < 0.02
    # no permanent compression to speak of: single-disc impacts on a 2 mm wide plate yield the top
    # of the core locally (each carries ≈ 4 p_0 over W), but its mean stays far below 1 %
    assert r.history["eps_c_plastic"][-1] < 0.01


def test_kill_9_then_resume_reproduces_the_history(tmp_path, cli):
    spec = tmp_path / "s.toml"
    spec.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\n[run]\nt_end_bar = 1.2\n')
    ref = cli("simulate", spec, "--out", tmp_path / "ref")
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "b"
    p = subprocess.Popen([sys.executable, "-m", "sandslug.cli", "simulate", str(spec), "--out",
                          str(out), "--checkpoint-every", "500"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    ck = out / "checkpoints" / "checkpoint.npz"
    t0 = time.time()
    while not ck.exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert ck.exists()
    r = cli("resume", out)
    assert r.returncode == 0, r.stderr
    assert (out / "history.csv").read_bytes() == (tmp_path / "ref" / "history.csv").read_bytes()


def test_sigterm_checkpoints_and_exits_cleanly(tmp_path):
    spec = tmp_path / "s.toml"
    # attached: it cannot stop early, so the signal finds it inside the time loop
    spec.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\n[target]\nattachment = "attached"\n'
                    '[run]\nt_end_bar = 200.0\n')
    out = tmp_path / "c"
    p = subprocess.Popen([sys.executable, "-m", "sandslug.cli", "simulate", str(spec), "--out",
                          str(out), "--checkpoint-every", "100000"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not (out / "checkpoints").exists() and time.time() - t0 < 120:
        time.sleep(0.05)  # the folder appears just before the time loop starts
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130
    assert "sandslug resume" in err and "Traceback" not in err
    assert (out / "checkpoints" / "checkpoint.npz").exists()


def test_plate_by_dimensions_equals_plate_by_groups():
    # the same G-III plate given by its groups and by its SI values: the same run, bit for bit
    sp = narrow("G-III", run={"t_end_bar": 0.3})
    d = sp.target.plate(sp.sand)
    dims = with_overrides(sp, {"target": {"sigma_bar": None, "H_bar": None, "psi": None,
                                          "m_bar": None, "core_thickness": d.c,
                                          "core_density": d.rho_c, "core_strength": d.sigma_c,
                                          "face_thickness": d.m_f / sp.target.density}})
    assert dims.target.sigma_bar is None
    a, b = run_coupled(sp), run_coupled(dims)
    assert np.allclose(a.history["eps_c"], b.history["eps_c"], rtol=1e-9, atol=1e-15)
    assert np.allclose(a.history["I_t"], b.history["I_t"], rtol=1e-9, atol=1e-12)


def test_energy_accounting_is_consistent(g3_runs):
    # the slug's kinetic energy = what remains in discs and structure + core plastic and viscous
    # work + what the contacts dissipated; the last must be >= the plate-contact dashpots' share
    sp, r = g3_runs["unattached"]
    h = r.history
    diss = h["contact_dissipation"]
    # dissipation never gives back (to the half-step offset of the FE energies)
    assert np.all(np.diff(diss) > -1e-4 * h["disc_kinetic"][0])
    assert diss[-1] >= h["plate_contact_damping"][-1] * (1 - 1e-6)
    assert 0 < h["fe_plastic"][-1] < h["disc_kinetic"][0]
    # the core's plastic work is at least σ_c × its permanent compression × c (per unit area)
    d = sp.target.plate(sp.sand)
    assert h["fe_plastic"][-1] >= 0.95 * d.sigma_c * h["eps_c_plastic"][-1] * d.c


@pytest.mark.parametrize("attachment", ["unattached",
                                        pytest.param("attached", marks=pytest.mark.slow)])
def test_thick_block_impulsive_limit(attachment):
    # c_b/H = 50 (τ̄ ≈ 0.2): the load ends long before the wave reaches the foundation; the
    # unattached block bounces off with I_t → 2 I_0, the attached one oscillates about I_0
    # (paper §3.3, Figs 10b, 11)
    from sandslug.diagnostics import I_t_avg

    sp = with_overrides(load_preset("block"), {"sand": {"width": 3e-3},
                                               "target": {"cb_over_H": 50.0,
                                                          "attachment": attachment}})
    r = run_coupled(sp)
    h = r.history
    assert r.info["momentum_balance_error"] < 1e-9
    I0 = sp.sand.I0
    if attachment == "unattached":
        assert 1.9 < h["I_t"][-1] / I0 < 2.3
        # it carries the slug away for good: the run stops early with the sand on it, I_t constant
        # from the lift-off on (docs/theory/coupled.md, "When a run stops early")
        assert r.stopped_early and r.history["lifted_off"][-1] == 1.0
        late = h["t"] >= 0.8 * h["t"][-1]
        assert np.ptp(h["I_t"][late]) <= 1e-9 * h["I_t"][-1]
    else:
        avg, periods, _ = I_t_avg(h["t"], h["I_t"], h["p_f"], sp.sand.p0)
        assert periods >= 5 and 0.9 < avg / I0 < 1.15
        assert h["I_t"].max() / I0 > 1.8  # the transient maximum equals the unattached one


def test_attached_block_transmits_I0_on_average():
    # the attached law of test_thick_block_impulsive_limit[attached] (slow tier) on a block
    # 10 × thinner (c_b/H = 5: a tenth of the elements and of the period): an attached support
    # transmits tension, so I_t oscillates about I_0 whatever the loading time (paper Fig. 11)
    from sandslug.diagnostics import I_t_avg

    sp = with_overrides(load_preset("block"), {"sand": {"width": 3e-3},
                                               "target": {"cb_over_H": 5.0,
                                                          "attachment": "attached"}})
    r = run_coupled(sp)
    h = r.history
    assert r.info["momentum_balance_error"] < 1e-9
    avg, periods, _ = I_t_avg(h["t"], h["I_t"], h["p_f"], sp.sand.p0)
    assert periods >= 5 and 0.9 < avg / sp.sand.I0 < 1.15


def test_a_disc_sent_back_by_the_departing_sand_is_caught_by_the_structure():
    # after the sand has gone the structure steps alone, but the discs go on colliding with each
    # other: B, falling at 40 m/s onto A (leaving at 2 m/s, 3 radii above the face), sends A
    # back. The stepper must see A coming (the discs fly on by their own DEM run) and take the
    # sand back into the coupled steps before A reaches the face, so A bounces off it: no disc
    # through the structure, and no energy made (the frozen-and-extrapolated discs of before
    # were caught up in one run after the fact, A deep in the face).
    sp = with_overrides(load_preset("block"), {"sand": {"width": 2e-3}})
    st = CoupledStepper(sp)
    d = st.dem
    r = float(d.r.max())
    ys = float(st.fe.x[st.top, 1].max())
    n = d.n
    # the rest of the slug far above, on a sparse grid, leaving together at 50 m/s
    cols = max(1, int(sp.sand.width / (3 * r)))
    k = np.arange(n)
    d.x[:, 0] = (k % cols + 0.5) * sp.sand.width / cols
    d.x[:, 1] = ys + 0.02 + (k // cols) * 3 * r
    d.v[:] = 0.0
    d.v[:, 1] = 50.0
    d.w[:] = 0.0
    a, b = 0, 1
    d.x[a] = (0.5 * sp.sand.width, ys + r + 3 * r)
    d.x[b] = (0.5 * sp.sand.width, ys + 4 * r + 4 * r)
    d.v[a] = (0.0, 2.0)
    d.v[b] = (0.0, -40.0)
    d.f[:] = 0.0
    d.tq[:] = 0.0
    d.rebuild()
    st.detached, st.t_detached = True, st.t
    st.dt = st.fe_safety * st.dt_fe_stable
    e0 = sum(st._energies()[:2]) + sum(st._energies()[2][k] for k in ("kinetic", "elastic"))
    recoupled, gap, va = False, [], []
    t_stop = st.t + 30e-6
    while st.t < t_stop:
        st.advance(20, t_stop)
        st.check()
        recoupled |= not st.detached
        gap.append((d.x[a, 1] - ys) / r)
        va.append(d.v[a, 1])
    e_k, e_el, en = st._energies()
    e1 = e_k + e_el + en["kinetic"] + en["elastic"]
    hit = int(np.argmax(np.asarray(va) < -20.0))  # B has sent A back, at ~ -33 m/s
    assert hit > 0 and recoupled
    assert max(va[hit:]) > 10.0  # ... and the face has sent it up again
    assert min(gap) > 0.9  # touching the face, never more than 0.1 r into it
    assert e1 <= e0 * (1 + 1e-3), (e0, e1)  # the contacts dissipate, none makes energy

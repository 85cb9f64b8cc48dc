"""FE engine, elastic block: wave speed, reflection, transmitted impulse (paper §3.3, Fig. 11)."""

from __future__ import annotations


import numpy as np
import pytest

from sandslug.scenarios.cases import block_spec, c_p, run_block, tau_bar


def _crossing(t, y, level):
    i = int(np.argmax(y >= level))
    assert y[i] >= level, "level never reached"
    return t[i - 1] + (level - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1])


def test_uniaxial_wave_arrival_and_doubling_at_attached_support():
    # c_b = 0.4 H = 4 mm, the paper's c_b/40 layers; a step load p_0 (the pulse lasts 19 µs)
    spec, model, r = run_block(0.4, "attached", t_end=4e-6)
    h, dt = r.history, r.info["dt"]
    p0 = spec.sand.p0
    cb = spec.target.block_thickness(spec.sand)
    ta = cb / c_p()
    # p_t is the mean over each step: centre it; the front's mid-point (p_t = p_0 = half of 2 p_0)
    t_arr = _crossing(h["t"] - 0.5 * dt, h["p_t"], p0)
    assert abs(t_arr / ta - 1.0) < 0.02, (t_arr, ta)
    assert h["p_t"][h["t"] < 0.8 * ta].max() < 0.05 * p0  # nothing before the wave
    # doubling of the stress on reflection, until the reflected wave's release returns (3 c_b/c_p)
    w = (h["t"] > 1.2 * ta) & (h["t"] < 2.8 * ta)
    assert abs(h["p_t"][w].mean() / (2.0 * p0) - 1.0) < 0.02
    assert r.info["momentum_balance_error"] < 1e-10


def test_unattached_short_pulse_transmits_two_I0():
    # c_b/H = 50: tau_bar = 0.2 << 1: the block bounces off, I_t -> 2 I_0 (paper §3.3)
    spec = block_spec(50, "unattached")
    assert tau_bar(spec) < 0.25
    cb = spec.target.block_thickness(spec.sand)
    tau = spec.sand.eps_s * spec.sand.height / spec.sand.velocity
    spec, model, r = run_block(50, "unattached", t_end=tau + 6 * cb / c_p(), sample_every=10)
    h, I0 = r.history, spec.sand.I0
    assert abs(h["I_t"][-1] / I0 - 2.0) < 0.05 * 2.0
    assert h["P_s"][-1] / I0 == pytest.approx(1.0 - h["I_t"][-1] / I0, abs=1e-9)  # leaves upward
    assert h["p_t"].min() >= -1e-6 * spec.sand.p0  # compression only
    assert r.info["energy_balance_error"] < 0.01
    assert r.info["momentum_balance_error"] < 1e-10


def test_unattached_long_pulse_transmits_I0():
    # c_b/H = 0.1: tau_bar = 100 >> 10: the block is a rigid body, I_t -> I_0
    spec = block_spec(0.1, "unattached")
    assert tau_bar(spec) > 50
    tau = spec.sand.eps_s * spec.sand.height / spec.sand.velocity
    spec, model, r = run_block(0.1, "unattached", t_end=1.5 * tau, sample_every=10)
    h, I0 = r.history, spec.sand.I0
    assert abs(h["I_t"][-1] / I0 - 1.0) < 0.02
    assert r.info["energy_balance_error"] < 0.01


def test_attached_time_average_of_I_t_is_I0():
    # c_b/H = 5 (tau_bar = 2): after the pulse I_t oscillates; its average over 10 periods is I_0
    spec = block_spec(5, "attached")
    cb = spec.target.block_thickness(spec.sand)
    tau = spec.sand.eps_s * spec.sand.height / spec.sand.velocity
    T = 4 * cb / c_p()  # fundamental period of a fixed-free bar
    spec, model, r = run_block(5, "attached", t_end=tau + 12 * T, sample_every=10)
    h, I0 = r.history, spec.sand.I0
    w = (h["t"] > tau + T) & (h["t"] <= tau + 11 * T)
    assert abs(h["I_t"][w].mean() / I0 - 1.0) < 0.02
    assert h["I_t"][w].max() / I0 > 1.3  # it does oscillate (attached: tension is transmitted)
    assert h["p_t"].min() < 0.0
    assert r.info["energy_balance_error"] < 0.01


def test_unattached_block_lands_bounces_and_leaves():
    # a free elastic block falling at v onto the foundation: it lands (after the gap), stays in
    # contact for 2 c_b/c_p, and leaves at +v: I_t = 2 M v; the attached-support test's
    # kinematic contact dissipates only the landing nodes' kinetic energy
    from sandslug.fe import solver as S

    spec = block_spec(0.4, "unattached", layers=40)
    from sandslug.scenarios.pulse import build_model

    model = build_model(spec)
    st = S.init_state(model)
    v, gap = 2.0, 1e-6
    st.x[:, 1] += gap
    st.v[:, 1] = -v
    cb = spec.target.block_thickness(spec.sand)
    dt = 0.5 * S.stable_dt(model.mesh, model.mtab)
    Mtot = st.m.sum()
    t_land = gap / v
    T = 2 * cb / c_p()
    ts, J = [], []
    n = int((t_land + 2.5 * T) / dt / 400)
    for _ in range(400):
        S.step(model, st, dt, None, n)
        ts.append(st.t)
        J.append(st.acc[S.A_J_FOUND])
    ts, J = np.asarray(ts), np.asarray(J)
    assert J[ts < 0.95 * t_land].max() == 0.0  # no force before landing
    assert J[-1] == pytest.approx(2 * Mtot * v, rel=0.02)
    t_end_contact = ts[np.argmax(J >= 0.999 * J[-1])]
    assert abs((t_end_contact - t_land) / T - 1.0) < 0.05
    assert S.momentum(st)[1] == pytest.approx(Mtot * v, rel=0.03)  # leaves at +v (P = J − M v)


def test_fig11_transmitted_impulse_falls_from_2_to_1_with_tau_bar_unattached_and_is_1_attached():
    # paper Fig. 11 with the pulse in place of the sand: unattached I_t/I_0 ~ 2 for tau_bar < 1,
    # ~ 1 for tau_bar > 10, monotone between; attached: the time average of I_t is I_0 throughout
    unatt, att = [], []
    for cbH in (20, 5, 2, 0.4):
        spec = block_spec(cbH, "unattached")
        cb = spec.target.block_thickness(spec.sand)
        tau = spec.sand.eps_s * spec.sand.height / spec.sand.velocity
        _, _, r = run_block(cbH, "unattached", t_end=max(tau + 8 * cb / c_p(), 2 * tau), sample_every=10)
        unatt.append(r.history["I_t"][-1] / spec.sand.I0)
        T = 4 * cb / c_p()
        _, _, r = run_block(cbH, "attached", t_end=tau + 12 * T, sample_every=10)
        h = r.history
        w = (h["t"] > tau + T) & (h["t"] <= tau + 11 * T)
        att.append(h["I_t"][w].mean() / spec.sand.I0)
    assert all(a > b for a, b in zip(unatt, unatt[1:])), unatt
    assert unatt[0] > 1.95 and unatt[-1] < 1.05
    assert np.allclose(att, 1.0, atol=0.02), att


# --- rows from the loading time (dispersion; docs/validation_fe.md "Dispersion") -------------

def _block(cbH, attachment, **target):
    from sandslug.spec import load_preset, with_overrides

    return with_overrides(load_preset("block-pulse"), {
        "target": {"cb_over_H": cbH, "attachment": attachment, **target},
        "run": {"sample_every": 10}})


def test_block_rows_follow_the_loading_time():
    from sandslug.fe.mesh import dispersion_rows
    from sandslug.scenarios.model import build_model

    # thin blocks keep the paper's c_b/40; thick ones get rows from eps_s H / v_0 (the rows grow
    # as (c_b / (c_p tau))^1.5); the lateral size stays that of c_b/40 (one column at c_b/H = 50)
    for cbH, rows, cols in ((0.4, 40, 10), (5, 40, 8), (20, 285, 2), (50, 1125, 1)):
        s = _block(cbH, "unattached")
        assert s.target.block_rows(s.sand) == rows
        assert build_model(s).mesh.n_columns == cols
    s = _block(50, "unattached", block_layers=40)  # given rows are taken as given
    assert s.target.block_rows(s.sand) == 40
    # scale-free: the same c_b/(c_p tau) gives the same rows
    assert dispersion_rows(0.5, 5944.5, 19.44e-6) == dispersion_rows(0.05, 5944.5, 1.944e-6)


@pytest.mark.parametrize("attachment", ["unattached", "attached"])
def test_thick_block_keeps_its_pulse_two_I0_within_one_percent(attachment):
    # c_b/H = 20 under the rectangular pulse: on 40 rows the pulse's edges ring and the block
    # transmits 2.029 I_0 unattached (2.13 at most attached); on the rows of the loading time
    # (285) 2 I_0 within 1 %, and the attached block's I_t stays within 2 % of 2 I_0 through
    # 10 periods
    from sandslug.scenarios.pulse import build_model, run_pulse_model

    s = _block(20, attachment)
    r = run_pulse_model(s, build_model(s))
    h, I0 = r.history, s.sand.I0
    assert r.info["momentum_balance_error"] < 1e-10
    if attachment == "unattached":
        assert abs(h["I_t"][-1] / I0 - 2.0) < 0.01 * 2.0, h["I_t"][-1] / I0
    else:
        assert 2.0 <= h["I_t"].max() / I0 < 1.02 * 2.0, h["I_t"].max() / I0


@pytest.mark.slow
@pytest.mark.parametrize("attachment", ["unattached", "attached"])
def test_c_b_over_H_50_block_keeps_its_pulse_two_I0_within_one_percent(attachment):
    # the paper's thick block (issue: 2.065 unattached, first peak 2.062 attached, on 40 rows)
    from sandslug.scenarios.pulse import build_model, run_pulse_model

    s = _block(50, attachment)
    r = run_pulse_model(s, build_model(s))
    h, I0 = r.history, s.sand.I0
    if attachment == "unattached":
        assert abs(h["I_t"][-1] / I0 - 2.0) < 0.01 * 2.0, h["I_t"][-1] / I0
    else:
        assert 2.0 <= h["I_t"].max() / I0 < 1.02 * 2.0, h["I_t"].max() / I0

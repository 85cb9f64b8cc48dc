"""FE engine, foam core (Eqs 3.7–3.12): plastic shock (Eqs 2.3, 2.5), densification, energy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.scenarios.cases import foam_column
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.scenarios.pulse import build_model, run_pulse_model
from sandslug.fe.supports import make_supports
from sandslug.spec import load_preset, with_overrides


def _front(model, state, c, eps_D):
    """Lagrangian depth (from the top) where the transverse plastic strain is half densified."""
    X2 = model.mesh.x[model.mesh.tri].mean(axis=1)[:, 1]
    order = np.argsort(-X2)
    e = -state.epsp[order, 1] / (-math.log(1.0 - eps_D))
    Xs = X2[order]
    j = int(np.argmax(e < 0.5))
    if j == 0:
        return 0.0
    x = Xs[j - 1] + (0.5 - e[j - 1]) / (e[j] - e[j - 1]) * (Xs[j] - Xs[j - 1])
    return c - x


def test_plastic_shock_speed_and_stress_behind_it():
    # a core struck at v: Lagrangian shock speed v/eps_D (Eq. 2.5) and the stress behind it
    # sigma_c + rho_c v^2/eps_D (Eq. 2.3); eta from the paper's shock width l = c/10 (Eq. 3.12)
    c, rho, v, sc, eD, W = 10e-3, 771.0, 100.0, 5e6, 0.8, 1e-3
    model = foam_column(c=c, rho_c=rho, sigma_c=sc, eps_D=eD, v=v, width=W)
    st = S.init_state(model)
    dt = 0.5 * S.stable_dt(model.mesh, model.mtab)
    T = 0.7 * c * eD / v
    nchunk = 100
    ts, ss, Fs = [], [], []
    for _ in range(nchunk):
        J0, t0 = st.acc[S.A_J_DRIVE], st.t
        S.step(model, st, dt, None, int(T / dt / nchunk))
        Fs.append(-(st.acc[S.A_J_DRIVE] - J0) / (st.t - t0) / W)
        ts.append(st.t)
        ss.append(_front(model, st, c, eD))
    ts, ss, Fs = map(np.asarray, (ts, ss, Fs))
    w = (ss > 0.2 * c) & (ss < 0.6 * c)
    assert w.sum() > 20
    U = np.polyfit(ts[w], ss[w], 1)[0]
    assert abs(U / (v / eD) - 1.0) < 0.05, U
    sig_behind = sc + rho * v**2 / eD
    assert abs(Fs[w].mean() / sig_behind - 1.0) < 0.05, Fs[w].mean()
    # behind the front the foam is crushed to eps_D (nominal)
    A = model.mesh.element_areas(st.x) / st.area0
    X2 = model.mesh.x[model.mesh.tri].mean(axis=1)[:, 1]
    behind = (X2 > 0.7 * c) & (X2 < 0.9 * c)
    assert abs((1 - A[behind]).mean() - eD) < 0.02
    en = S.energies(model, st, dt)
    bal = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    assert abs(bal / en["external_work"] - 1.0) < 0.01
    assert en["viscous"] > 0 and en["plastic"] > 0


def _uniaxial_crush(E_t, v=0.5, sc=40e6, eta=1.0, strain=0.83):
    foam = M.foam(771.0, 20e9, 0.25, sc, 0.8, E_t, eta)
    mesh = structured_mesh(1e-3, [Layer(1e-3, 1, 0)], 1e-3)
    model = S.FEModel(mesh, [foam], make_supports(mesh, "attached", drive_top=-v))
    st = S.init_state(model)
    dt = 0.5 * S.stable_dt(mesh, model.mtab)
    nchunk = 2000
    n = int(strain * 1e-3 / v / dt / nchunk)
    eps, sig = [], []
    for _ in range(nchunk):
        S.step(model, st, dt, None, n)
        hgt = st.x[mesh.top_nodes, 1].mean()
        eps.append(1.0 - hgt / 1e-3)
        sig.append(-st.sig[:, 1].mean())
    return model, np.asarray(eps), np.asarray(sig)


def test_foam_crushes_at_sigma_c_then_densified_core_stiffens_with_E_t():
    sc, E_t = 40e6, 2e9
    model, eps, sig = _uniaxial_crush(E_t, sc=sc)
    plateau = (eps > 0.05) & (eps < 0.75)
    assert np.all(np.abs(sig[plateau] / sc - 1.0) < 0.03)  # Y_2 = sigma_c up to eps_D
    # beyond eps_D (nominal): d sigma_22 / d(ln strain) = C H/(C + H), H = E_c E_t/(E_c - E_t)
    Ec, nu = 20e9, 0.25
    C = Ec * (1 - nu) / ((1 + nu) * (1 - 2 * nu))
    H = Ec * E_t / (Ec - E_t)
    w = (sig > 1.2 * sc) & (sig < 2.8 * sc)  # before the lateral components reach Y (3 sigma_c)
    assert w.sum() > 10
    assert eps[w].min() > 0.8
    slope = np.polyfit(-np.log(1.0 - eps[w]), sig[w], 1)[0]
    assert abs(slope / (C * H / (C + H)) - 1.0) < 0.05, slope
    # and the hardening is what stiffens it: without E_t it stays at sigma_c
    _, eps0, sig0 = _uniaxial_crush(0.0, sc=sc)
    assert np.all(np.abs(sig0[(eps0 > 0.05)] / sc - 1.0) < 0.03)


def test_overstress_update_is_stable_when_eta_over_E_is_far_below_dt():
    # eta/E_c = 5e-14 s << dt: backward Euler gives the rate-independent return (no blow-up)
    model, eps, sig = _uniaxial_crush(2e9, eta=1e-3, strain=0.5)
    assert np.all(np.isfinite(sig))
    assert np.all(np.abs(sig[eps > 0.05] / 40e6 - 1.0) < 0.03)


@pytest.mark.parametrize("attachment", ["attached", "unattached"])
def test_buffer_plate_pulse_energy_and_momentum_balance(attachment):
    # G-III dimensions, quasi-1D: energy (kinetic + elastic + plastic + viscous [+ contact]) vs
    # external work within 1 %, momentum to round-off at every sample
    s = load_preset("plate-pulse")
    spec = with_overrides(s, {"target": {"attachment": attachment, "lateral_size": s.sand.width},
                              "run": {"sample_every": 20}})
    model = build_model(spec)
    r = run_pulse_model(spec, model, t_end=70e-6)
    h = r.history
    assert r.info["energy_balance_error"] < 0.01
    assert r.info["momentum_balance_error"] < 1e-10
    assert h["plastic"][-1] > 0.3 * h["external_work"][-1]
    assert h["viscous"][-1] > 0
    # G-III crushes a part of the core (regime III) and transmits about I_0
    assert 0.1 < h["eps_c"].max() < 0.6
    assert abs(h["I_t"][-1] / spec.sand.I0 - 1.0) < 0.1


def test_buffer_plate_matches_the_lumped_equations_under_the_same_pulse():
    # G-III under p_0 for eps_s H/v_0: the lumped equations of motion (Eqs 2.1, 2.3, 2.5 with the
    # pulse as the load), (m_f + rho_c s_f) dv/dt = p(t) - sigma_c - rho_c v^2/eps_D,
    # ds_f/dt = v/eps_D,
    # give eps_c^max = s_f eps_D / c. With a thin shock (l = c/40, 80 core layers) the FE agrees.
    from scipy.integrate import solve_ivp

    s = load_preset("plate-pulse")
    d = s.target.plate(s.sand)
    p0, tau = s.sand.p0, s.sand.eps_s * s.sand.height / s.sand.velocity

    def rhs(t, y):
        p = p0 if t < tau else 0.0
        return [(p - d.sigma_c - d.rho_c * y[0] ** 2 / d.eps_D) / (d.m_f + d.rho_c * y[1]),
                y[0] / d.eps_D]

    stop = lambda t, y: y[0] if t > tau else 1.0  # noqa: E731
    stop.terminal, stop.direction = True, -1
    ode = solve_ivp(rhs, [0, 1e-3], [0.0, 0.0], events=stop, max_step=1e-8, rtol=1e-10)
    eps_lumped = ode.y[1, -1] * d.eps_D / d.c
    assert ode.t[-1] == pytest.approx(s.sand.I0 / d.sigma_c, rel=1e-4)  # docs/paper-notes.md §2

    eta = d.rho_c * s.sand.velocity * (d.c / 40) / d.eps_D
    spec = with_overrides(s, {"target": {"lateral_size": s.sand.width, "core_layers": 80,
                                         "core_viscosity": eta}, "run": {"sample_every": 20}})
    r = run_pulse_model(spec, build_model(spec), t_end=70e-6)
    eps = r.history["eps_c"].max()
    assert abs(eps / eps_lumped - 1.0) < 0.05, (eps, eps_lumped)


@pytest.mark.parametrize("name, lo, hi",
                         [("G-II", 1.0, 1.1), ("G-III", 0.3, 0.6), ("G-IV", 0.0, 0.02)])
def test_reference_plates_under_the_pulse_crush_as_their_regimes_say(name, lo, hi):
    # docs/paper-notes.md §3: G-II fully densifies (slap), G-III crushes part of the core,
    # G-IV stays elastic
    s = load_preset(name)
    spec = with_overrides(s, {"target": {"lateral_size": s.sand.width},
                              "run": {"load": "pulse", "sample_every": 50}})
    r = run_pulse_model(spec, build_model(spec))
    eps = r.history["eps_c"].max() / spec.target.eps_D
    assert lo <= eps <= hi, eps
    assert r.info["energy_balance_error"] < 0.01
    # the limit allowed for the crushed core: the deformed meshes never fall below it
    assert r.info["dt_fe_stable_min_seen"] >= 0.99 * r.info["dt_fe_stable"]


def test_run_pulse_reports_progress_frames_and_info():
    from sandslug.scenarios.pulse import run_pulse

    s = load_preset("plate-pulse")
    spec = with_overrides(s, {"target": {"lateral_size": s.sand.width},
                              "run": {"frames": 3, "t_end_bar": 1.0}})
    calls = []
    r = run_pulse(spec, progress=lambda t, te: calls.append((t, te)))
    assert calls and calls[-1][0] == pytest.approx(calls[-1][1], abs=r.info["dt"])
    assert all(b[0] >= a[0] for a, b in zip(calls, calls[1:]))
    assert len(r.frames) == 3 and r.frames[0].t == 0.0
    assert r.frames[-1].t == pytest.approx(s.sand.time_unit, abs=r.info["dt"])
    fr = r.frames[-1]
    assert fr.nodes.shape == (r.info["n_nodes"], 2)
    assert fr.triangles.shape == (r.info["n_elements"], 3)
    for k in ("t", "p_f", "p_t", "I_t", "eps_c", "kinetic", "elastic", "plastic", "viscous",
              "external_work", "P_s"):
        assert len(r.history[k]) == len(r.history["t"])
    for k in ("n_particles", "n_elements", "n_steps", "dt", "dt_fe_stable",
              "momentum_balance_error", "energy_balance_error"):
        assert k in r.info
    assert r.info["n_particles"] == 0 and r.info["dt"] <= r.info["dt_fe_stable"]
    # p_f is the applied pulse: p_0 until tau, then 0; its integral is I_0
    h = r.history
    assert h["I_f"][-1] == pytest.approx(s.sand.I0, rel=1e-12)


def test_plate_rows_are_the_papers_unless_the_loading_time_asks_for_more():
    # c/40 and h/5 for the paper's plates; a core thick against c_p eps_s H / v_0 (here a 1 m
    # core of 2 t/m³ under a 2 mm slug) gets the rows of the loading time, as a block
    from sandslug.fe.mesh import dispersion_rows

    for name in ("G-I", "G-II", "G-III", "G-IV"):
        s = load_preset(name)
        assert s.target.rows(s.sand) == (40, 5)
    s = load_preset("G-III")
    thick = with_overrides(s, {"sand": {"height": 2e-3}, "target": {
        "core_thickness": 1.0, "core_density": 2000.0, "core_strength": 5e6,
        "face_thickness": 1e-3, "core_modulus": 20e9}})
    core, face = thick.target.rows(thick.sand)
    c_p = M.p_wave_speed(thick.target.materials(thick.sand)[1].row)
    t_core = thick.sand.pulse_duration + 1e-3 * 8000.0 / (2000.0 * c_p)  # tau + m_f / (rho_c c_p)
    assert thick.target.core_load_time(thick.sand, c_p) == pytest.approx(t_core, rel=1e-12)
    assert core == dispersion_rows(1.0, c_p, t_core) > 40 and face == 5


def test_the_face_sheet_spreads_the_pulse_the_core_carries():
    # the premise of PlateTarget.core_load_time: a face of mass m_f on an elastic core of
    # impedance Z = rho_c c_p passes p_f through a first-order filter of time constant m_f/Z,
    # so p_0 for tau reaches the core with the peak p_0 (1 - exp(-tau Z/m_f)), doubled at the
    # attached foundation before the reflection returns (c > c_p tau/2). Here m_f/Z = tau:
    # 2 (1 - 1/e) p_0 = 1.264 p_0 at t = c/c_p + tau, on the rows that rule gives (not ~150).
    s = load_preset("plate-pulse")
    c = 0.04
    base = with_overrides(s, {"target": {"core_modulus": 2e9, "core_thickness": c,
                                         "core_strength": 1e10}})
    rho_c = base.target.plate(base.sand).rho_c
    c_p = M.p_wave_speed(base.target.materials(base.sand)[1].row)
    tau = base.sand.pulse_duration
    assert c > c_p * tau / 2
    spec = with_overrides(base, {
        "target": {"face_thickness": tau * rho_c * c_p / base.target.density,
                   "lateral_size": s.sand.width, "attachment": "attached"},
        "run": {"t_end_bar": 2.5, "sample_every": 20}})
    assert spec.target.core_load_time(spec.sand, c_p) == pytest.approx(2 * tau, rel=1e-12)
    assert spec.target.rows(spec.sand)[0] == 53
    r = run_pulse_model(spec, build_model(spec))
    p_t, t = np.asarray(r.history["p_t"]), np.asarray(r.history["t"])
    assert p_t.max() / spec.sand.p0 == pytest.approx(2 * (1 - math.exp(-1)), rel=0.005)
    assert t[p_t.argmax()] == pytest.approx(c / c_p + tau, rel=0.01)

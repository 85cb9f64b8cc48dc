"""3D clamped plates against plate theory (docs/validation_3d.md): the elastic fundamental
frequency (Leissa), the impulsive plastic deflection inside Jones' band, momentum and energy,
and `plate-impulse-3d` end to end from the CLI."""

import json
import math

import numpy as np
import pytest

from sandslug.deflection import ringing_frequency
from sandslug.fe import materials as M
from sandslug.fe import solver3d as S3
from sandslug.fe.mesh import Layer
from sandslug.fe.mesh3d import plate_mesh
from sandslug.lumped import plates as LP

E, NU, RHO, H = 210e9, 0.3, 8000.0, 5e-3


def fit_frequency(t, w, modes=3):
    """f_1 (Hz) of w(t) = Σ_k a_k sin(2π f_k t), the free vibration of a plate started from rest
    at w = 0 by a uniform velocity (modal superposition: no cosine or constant terms), by least
    squares from the spectrum's peaks; the fundamental is the lowest f_k with a_k of the largest
    mode's sign and at least 1/4 of its size. Crossings of the mean (deflection.ringing_frequency)
    are misled by the higher modes of a coarse square plate."""
    from scipy.optimize import least_squares

    t = np.asarray(t, float)
    w = np.asarray(w, float)
    n = 16 * len(t)
    spec = np.abs(np.fft.rfft(w - w.mean(), n))
    freq = np.fft.rfftfreq(n, t[1] - t[0])
    peaks = [i for i in range(1, len(spec) - 1) if spec[i] >= spec[i - 1] and spec[i] > spec[i + 1]]
    peaks = sorted(peaks, key=lambda i: -spec[i])[:modes]
    f0 = np.array(sorted(freq[i] for i in peaks))

    def model(p):
        k = len(f0)
        return sum(p[k + j] * np.sin(2 * np.pi * p[j] * t) for j in range(k)) - w

    amp = np.full(len(f0), np.abs(w).max())
    r = least_squares(model, np.concatenate([f0, amp]), x_scale="jac")
    k = len(f0)
    f, a = r.x[:k], r.x[k:]
    big = np.abs(a) >= 0.25 * np.abs(a).max()
    return float(f[big].min())


def ring(shape, size, rows, plan, periods=8.0, v0=0.1, symmetry="quarter"):
    """(f measured, f plate theory, energy error) of a clamped elastic plate from a uniform
    v_3 = −v0 (the axisymmetric/symmetric first mode dominates)."""
    mesh = plate_mesh(shape, size, [Layer(H, rows, 0)], plan, symmetry)
    model = S3.FE3Model(mesh, [M.elastic(RHO, E, NU)], S3.plate_supports(mesh, "clamped"))
    st = S3.init_state(model)
    st.v[:, 2] = -v0
    st.v[model.supports.fixed != 0] = 0.0
    f_ref = LP.clamped_frequency(shape, LP.flexural_rigidity(E, NU, H), RHO * H, size)
    dt = 0.9 * S3.stable_dt(model)
    n = int(periods / f_ref / dt)
    samples = int(60 * periods)
    per = max(1, n // samples)
    centre = np.flatnonzero((np.hypot(mesh.x[:, 0], mesh.x[:, 1]) < 1e-12) & (mesh.x[:, 2] == 0))[0]
    E0 = S3.kinetic_energy(st)
    ts, ws, err = [], [], 0.0
    for _ in range(samples):
        S3.step(model, st, dt, None, per)
        ts.append(st.t)
        ws.append(st.x0[centre, 2] - st.x[centre, 2])
        en = S3.energies(st)
        err = max(err, abs(en["kinetic"] + en["elastic"] - E0) / E0)
    ring.last = (ringing_frequency(ts, ws), np.array([ts, ws]))
    return fit_frequency(ts, ws), f_ref, err


def test_clamped_circular_plate_rings_at_plate_theory_frequency():
    f, f_ref, err = ring("circular", 0.1, 2, 10e-3)
    assert f == pytest.approx(f_ref, rel=0.03)
    assert err < 1e-5  # the leapfrog's conserved energy of a linear-elastic mesh


def test_clamped_square_plate_rings_at_plate_theory_frequency():
    f, f_ref, err = ring("square", 0.2, 2, 10e-3)
    assert f == pytest.approx(f_ref, rel=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("rows", [2, 4])
def test_clamped_circular_plate_frequency_fine(rows):
    f, f_ref, _ = ring("circular", 0.1, rows, 5e-3)
    assert f == pytest.approx(f_ref, rel=0.03)


def test_jones_circular_plate_closed_form():
    """W_f/H = (1 + 2λ/3)^½ − 1 (circumscribing), λ/0.618 (inscribing)."""
    for V in (20.0, 50.0, 100.0):
        lam = LP.impulse_parameter(RHO, V, 0.1, 300e6, H)
        j = LP.monolithic(RHO, V, 0.1, H, 300e6)
        assert j.lam == pytest.approx(lam, rel=1e-12)
        assert j.W_circ / H == pytest.approx(math.sqrt(1 + 2 * lam / 3) - 1, rel=1e-12)
        assert j.W_insc / H == pytest.approx(math.sqrt(1 + 2 * lam / (3 * 0.618)) - 1, rel=1e-12)


def impulsive(V0, rows=4, plan=5e-3, t_end=2.5e-3):
    """(w_final: the mean deflection of the back face's centre over the last quarter, w_max,
    momentum error, energy balance error, plastic work / K_0) of the clamped J2 plate."""
    mesh = plate_mesh("circular", 0.1, [Layer(H, rows, 0)], plan, "quarter")
    model = S3.FE3Model(mesh, [M.j2(RHO, E, NU, 300e6)], S3.plate_supports(mesh, "clamped"))
    st = S3.init_state(model)
    st.v[:, 2] = -V0
    st.v[model.supports.fixed != 0] = 0.0
    P0 = -float(np.dot(st.m, st.v[:, 2]))
    K0 = S3.kinetic_energy(st)
    dt = 0.5 * S3.stable_dt(model)
    centre = np.flatnonzero((np.hypot(mesh.x[:, 0], mesh.x[:, 1]) < 1e-12) & (mesh.x[:, 2] == 0))[0]
    n = int(t_end / dt)
    tail, w_max = [], 0.0
    for k in range(80):
        S3.step(model, st, dt, None, n // 80)
        w = st.x0[centre, 2] - st.x[centre, 2]
        w_max = max(w_max, w)
        if k >= 60:
            tail.append(w)
    P = -float(np.dot(st.m, st.v[:, 2]))
    mom = abs(P + st.acc[S3.A_J + 2] - P0) / P0
    en = S3.energies(st)
    bal = (en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"] - K0) / K0
    return float(np.mean(tail)), w_max, mom, bal, en["plastic"] / K0


@pytest.mark.slow
@pytest.mark.parametrize("V0", [20.0, 50.0, 100.0])
def test_impulsive_clamped_circular_plate_inside_jones_band(V0):
    """w_final between Jones' circumscribing and inscribing bounds, less the elastic recovery
    O(1/E_r), E_r = ρV_0²E/σ_0² the kinetic over the elastic energy at σ_0 (7.5 at 20 m/s); the
    peak w_max inside the band itself."""
    w, w_max, mom, bal, plastic = impulsive(V0)
    j = LP.monolithic(RHO, V0, 0.1, H, 300e6)
    E_r = RHO * V0 ** 2 * E / 300e6 ** 2
    assert j.W_circ * (1.0 - 1.0 / E_r) < w < j.W_insc
    assert j.W_circ < w_max < j.W_insc
    assert mom < 1e-10
    assert abs(bal) < 0.01


def test_impulsive_plate_coarse_momentum_and_energy():
    w, w_max, mom, bal, plastic = impulsive(50.0, rows=2, plan=12.5e-3, t_end=0.6e-3)
    assert mom < 1e-10
    assert abs(bal) < 0.01
    assert plastic > 0.5  # most of the impulse's energy is plastic work by then


def test_plate_impulse_3d_preset_end_to_end(cli, tmp_path):
    out = tmp_path / "run"
    r = cli("simulate", "--preset", "plate-impulse-3d", "--set", "target.plan_size=0.0125",
            "--set", "target.face_layers=2", "--t-end", "1e-3", "--frames", "3", "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["engine"] == "fe3d-impulse" and s["momentum_balance_error"] < 1e-10
    assert s["w_max"] > s["jones_W_circ"] * 0.8
    assert (out / "profile.csv").exists() and (out / "profile.png").exists()
    assert (out / "frames" / "mesh_0002.vtu").exists()
    assert (out / "frames" / "frame_0002.png").exists()
    assert (out / "history.png").exists()


def test_3d_plate_refuses_sand_loads(cli, tmp_path):
    r = cli("simulate", "--preset", "plate-impulse-3d", "--set", "run.load=\"sand\"",
            "--out", tmp_path / "x")
    assert r.returncode == 2
    assert "3D sand coupling" in r.stderr and "Traceback" not in r.stderr


def test_buffer_plate_3d_face_crushes_the_core_onto_the_foundation():
    """The 3D buffer plate: a 1 mm face at 50 m/s on 10 mm of alporas-230 on an unattached
    foundation: the core crushes (its plastic strain through the thickness), the foundation takes
    the momentum the plate loses (exactly), and the crush is in x_3 only (the foam's axis)."""
    from sandslug import spec as SP
    from sandslug.scenarios.impulse3d import Impulse3DStepper

    sp = SP.spec_from_dict({"target": {"kind": "buffer-plate-3d", "radius": 0.02,
                                       "initial_velocity": 50.0, "core_layers": 6,
                                       "plan_size": 2.5e-3},
                            "run": {"load": "impulse", "t_end": 1e-4}})
    model = sp.target.build_model(sp.sand)
    st = Impulse3DStepper(sp, model)
    st.advance(10 ** 9, 1e-4)
    row = st.sample()
    assert row["momentum_error"] < 1e-10
    assert row["I_t"] > 0.05 * sp.target.scales(sp.sand).I0
    assert row["eps_c"] > 0.02
    core = model.mesh.point_mat == 1
    assert st.fe.hist[core, 2].min() < -0.02  # crushed through the thickness
    assert np.abs(st.fe.hist[core, :2]).max() < 0.1 * np.abs(st.fe.hist[core, 2]).max()

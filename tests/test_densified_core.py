"""The densified core (paper §3.2, docs/paper-notes.md C10): E_t = 0.1E = 21 GPa ≥ E_c locks the
core up elastically at ε_D; a physical plate with a stiff densified core runs without blow-up."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug import coupling as C
from sandslug.errors import SandslugError
from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.fe.supports import make_supports
from sandslug.scenarios.coupled import run_coupled
from sandslug.scenarios.pulse import build_model, run_pulse_model
from sandslug.spec import load_preset, spec_from_dict, with_overrides

EC, NU = 20e9, 0.25
C22 = EC * (1 - NU) / ((1 + NU) * (1 - 2 * NU))  # the constrained (uniaxial-strain) modulus
EPS_D_LOG = -math.log(1.0 - 0.8)


def _column(E_t, hardening="tangent", sc=40e6, v=0.5, strain=0.83, eta=1.0):
    """One element, sides held (u_1 = 0: uniaxial strain), the top driven down at v through the
    nominal ``strain``: (nominal strain, −σ_22, −σ_11, the state)."""
    foam = M.foam(771.0, EC, NU, sc, 0.8, E_t, eta, hardening=hardening)
    mesh = structured_mesh(1e-3, [Layer(1e-3, 1, 0)], 1e-3)
    model = S.FEModel(mesh, [foam], make_supports(mesh, "attached", drive_top=-v))
    st = S.init_state(model)
    dt = 0.5 * S.stable_dt(mesh, model.mtab)
    # coarse through the plateau, fine beyond 0.79 (the elastic branches are short)
    steps = [int(0.79e-3 / v / dt / 200)] * 200 + [int((strain - 0.79) * 1e-3 / v / dt / 1500)] * 1500
    eps, s22, s11, ep = [], [], [], []
    for n in steps:
        S.step(model, st, dt, None, n)
        eps.append(1.0 - st.x[mesh.top_nodes, 1].mean() / 1e-3)
        s22.append(-st.sig[:, 1].mean())
        s11.append(-st.sig[:, 0].mean())
        ep.append(-st.epsp[:, 1].max())
    return np.asarray(eps), np.asarray(s22), np.asarray(s11), np.asarray(ep)


def _slope(eps, sig, mask):
    return np.polyfit(-np.log(1.0 - eps[mask]), sig[mask], 1)[0]


@pytest.mark.parametrize("E_t", [EC, 21e9, math.inf])
def test_beyond_eps_D_the_locked_core_carries_the_elastic_increment_of_E_c(E_t):
    # the paper's E_t = 0.1 × 210 GPa = 21 GPa >= E_c: no plastic flow of component 2 in
    # compression beyond eps_D; the densified column responds elastically. Under uniaxial strain
    # its tangent is C_22 until the lateral stress reaches Y = sigma_c (at sigma_22 = 3 sigma_c
    # for nu_c = 1/4), then E_c: the lateral components flow at sigma_c, so d sigma_11 = 0 and
    # d eps_22 = d sigma_22 / E_c (Eq. 3.11).
    sc = 40e6
    eps, s22, s11, ep = _column(E_t, sc=sc)
    plateau = (eps > 0.05) & (eps < 0.75)
    assert np.all(np.abs(s22[plateau] / sc - 1.0) < 0.03)  # Y_2 = sigma_c up to eps_D
    assert ep.max() <= EPS_D_LOG * (1 + 1e-12)  # locked: -eps^p_22 stops at eps_D
    assert ep[-1] == pytest.approx(EPS_D_LOG, rel=1e-9)
    early = (s22 > 1.3 * sc) & (s22 < 2.7 * sc)
    assert early.sum() > 5 and _slope(eps, s22, early) == pytest.approx(C22, rel=0.03)
    late = s22 > 5 * sc
    assert late.sum() > 50
    assert np.all(np.abs(s11[late] / sc - 1.0) < 0.01)  # lateral components at their strength
    assert _slope(eps, s22, late) == pytest.approx(EC, rel=0.01)
    # the stress is the elastic increment over the strain beyond the lock
    d = -np.log(1.0 - eps[-1]) - EPS_D_LOG
    assert s22[-1] == pytest.approx(3 * sc + EC * (d - 2 * sc / C22), rel=0.02)


def test_the_plastic_reading_hardens_with_slope_E_t():
    # the other reading of C10 ("plastic"): E_t is dY_2/d(-eps^p_22) itself, so above 3 sigma_c
    # the tangent is E_c E_t/(E_c + E_t) (10.2 GPa for 21 GPa) and the core keeps flowing
    sc, E_t = 40e6, 21e9
    eps, s22, s11, ep = _column(E_t, "plastic", sc=sc)
    late = s22 > 5 * sc
    assert _slope(eps, s22, late) == pytest.approx(EC * E_t / (EC + E_t), rel=0.01)
    assert ep[-1] > EPS_D_LOG + 0.01


def test_readings_of_E_t_and_the_spec():
    assert M.plastic_modulus(EC, 2e9) == pytest.approx(EC * 2e9 / (EC - 2e9))
    assert M.plastic_modulus(EC, EC) == math.inf and M.plastic_modulus(EC, 21e9) == math.inf
    assert M.plastic_modulus(EC, 21e9, "plastic") == 21e9
    with pytest.raises(SandslugError):
        M.plastic_modulus(EC, 1e9, "secant")
    with pytest.raises(SandslugError):
        M.foam(771.0, EC, NU, 5e6, 0.8, -1.0, 400.0)
    # the paper's presets default to 21 GPa (locked); a plate without E_t locks too
    for name in ("G-I", "G-II", "G-III", "G-IV", "plate-pulse"):
        t = load_preset(name).target
        assert t.hardening_modulus == 21e9 and t.hardening_law == "tangent"
    s = load_preset("G-II")
    assert M.locks(s.target.materials(s.sand)[1].row)
    bare = with_overrides(s, {"target": {"hardening_modulus": None}})
    assert bare.target.hardening_modulus_value() == math.inf
    assert M.locks(bare.target.materials(bare.sand)[1].row)
    plastic = with_overrides(s, {"target": {"hardening_law": "plastic"}})
    assert plastic.target.materials(plastic.sand)[1].row[M.H_T] == 21e9


def _pulse_slap(E_t, hardening="tangent"):
    s = load_preset("G-II")
    spec = with_overrides(s, {"target": {"lateral_size": s.sand.width, "hardening_modulus": E_t,
                                         "hardening_law": hardening},
                              "run": {"load": "pulse", "sample_every": 20}})
    model = build_model(spec)
    r = run_pulse_model(spec, model)
    return spec, model, r


def test_a_locked_core_slaps_harder_than_a_hardening_one_under_the_pulse():
    # G-II under the rigid-face pulse, unattached: the core densifies and the plate slaps into the
    # foundation. The stiffer the densified core, the more of the slap comes back as rebound, so
    # I_t^max: locked (21 GPa) > plastic slope 21 GPa > tangent 2 GPa (the old default); all
    # conserve momentum to round-off and energy to 1 %
    out = {}
    for key, (E_t, hd) in {"lock": (21e9, "tangent"), "plastic": (21e9, "plastic"),
                           "soft": (2e9, "tangent")}.items():
        spec, model, r = _pulse_slap(E_t, hd)
        h = r.history
        assert r.info["momentum_balance_error"] < 1e-10
        assert r.info["energy_balance_error"] < 0.01
        out[key] = h["I_t"].max() / spec.sand.I0
        if key == "lock":  # locked at eps_D: the densified core barely compresses further
            assert h["eps_c"].max() / spec.target.eps_D < 1.05
    assert out["lock"] > out["plastic"] > out["soft"] > 1.0, out


@pytest.mark.parametrize("attachment", ["unattached", "attached"])
def test_G_II_transmits_about_one_and_a_half_I0(attachment):
    # paper §3.4: geometry G-II, I_t^max/I_0 ≈ 1.5 (docs/validation.md: 1.45 for three seeds)
    s = with_overrides(load_preset("G-II"), {"target": {"attachment": attachment}})
    r = run_coupled(s)
    It = np.asarray(r.history["I_t"]) / s.sand.I0
    assert 1.35 <= It.max() <= 1.65, It.max()
    assert r.info["momentum_balance_error"] < 1e-9


# --- a physical plate must not blow up (issue: "disc 1 passed through the structure") ---------
USER_PLATE = {
    "name": "user-plate",
    "sand": {"height": 0.03, "velocity": 300.0, "width": 4e-3},
    "target": {"kind": "plate", "face_thickness": 1e-3, "core_thickness": 0.02,
               "core_density": 150.0, "core_strength": 5e6, "core_modulus": 20e9},
}


def _user_plate(E_t, **sand):
    d = {**USER_PLATE, "sand": {**USER_PLATE["sand"], **sand},
         "target": {**USER_PLATE["target"], "hardening_modulus": E_t}}
    return spec_from_dict(d)


@pytest.mark.parametrize("E_t", [2e9, 19e9, 21e9])
def test_the_users_stiff_cored_plate_runs_to_completion(E_t):
    # 1 mm steel face, 20 mm core of 150 kg/m³ crushing at 5 MPa; 30 mm slug at 300 m/s. The core
    # densifies, the plate slaps into the foundation and, with a stiff densified core, rebounds
    # at ≈ 125 m/s just behind the sand it threw off. The stepper used to freeze the sand as it
    # left and then compare the rebounding face with the frozen discs: "disc 1 passed through
    # the structure". Now the flying discs are where they fly, and the sand is taken back into
    # the coupled steps when the face gains on it.
    s = _user_plate(E_t)
    r = run_coupled(s)  # no BlowUpError
    assert r.stopped_early or r.history["t"][-1] >= r.info["t_end"] * (1 - 1e-9)
    assert r.info["momentum_balance_error"] < 1e-9
    It = np.asarray(r.history["I_t"]) / s.sand.I0
    assert It.max() > 1.0  # the slap transmits more than the slug brought


def test_structure_catches_up_only_with_sand_it_gains_on():
    y = np.array([1.0e-3, 1.2e-3])
    r = np.full(2, 1e-4)
    v = np.array([127.0, 130.0])
    # the surface at 0.85 mm moving at 126 m/s: slower than every disc, never catches up
    assert not C.structure_catches_up(y, v, r, 0.85e-3, 126.0, 1e-6, 5e-5)
    # moving at 128 m/s: it gains 1 m/s on disc 0, whose bottom is 50 µm above it: within a
    # horizon of 10 µs it comes within the margin
    assert C.structure_catches_up(y, v, r, 0.85e-3, 128.0, 10e-6, 5e-5)
    assert not C.structure_catches_up(y, v, r, 0.85e-3, 128.0, 1e-9, 1e-6)
    # the discs 1 µs later: 127 µm higher
    assert not C.structure_catches_up(y + v * 1e-6, v, r, 0.85e-3, 128.0, 10e-6, 5e-5)

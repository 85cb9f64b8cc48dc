"""The 3D sphere engine against closed forms, invariances and conservation (small systems)."""

import hashlib
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from sandslug.dem.laws.hertz import HertzMindlinModel, alpha_for
from sandslug.dem.laws.hertz import collision_time as hertz_tc
from sandslug.dem.laws.hooke import ContactModel, collision_time, sphere_stiffness
from sandslug.dem.laws.hooke import default_stiffness
from sandslug.dem.packing3d import make_slug3
from sandslug.dem.state3d import Plane, SphereSystem
from sandslug.errors import SpecError
from sandslug.spec import RHO_C_3D, load_preset, spec_from_dict

R = 1e-4
M = 2700 * math.pi / 6 * (2 * R) ** 3
KN = 7.3e6


def hooke(e=0.7, mu=0.7):
    return ContactModel(kn=KN, restitution=e, friction=mu, wall_friction=mu)


def collide(model, wall, v=(0.0, 0.0, -1.0), spin=(0.0, 0.0, 0.0), dt_frac=400):
    """One binary collision (pair head-on along x_3, or a sphere on the plane x_3 = 0): the
    system after it and the contact time from the steps in contact."""
    if wall:
        meff, reff = M, R
    else:
        meff, reff = M / 2, R / 2
    te = model.collision_time(meff, reff, abs(v[2]))
    dt = te / dt_frac
    if wall:
        x = np.array([[0, 0, R + 0.5 * dt * abs(v[2])]])
        s = SphereSystem(x=x, v=np.array([v]), r=np.full(1, R), m=np.full(1, M), model=model,
                         dt=dt, planes=[Plane((0, 0, 1), 0.0, model.wall_friction)],
                         w=np.array([spin]))
    else:
        x = np.array([[0, 0, 0], [0, 0, 2 * R + 0.5 * dt * abs(v[2])]])
        vv = np.array([[-0.5 * c for c in v], [0.5 * c for c in v]])
        s = SphereSystem(x=x, v=vv, r=np.full(2, R), m=np.full(2, M), model=model, dt=dt)
    n_in = 0
    for _ in range(4 * dt_frac):
        s.advance(1)
        touching = s.n_target_contacts if wall else s.n_pair_contacts
        n_in += touching > 0
        if n_in and not touching:
            break
    return s, n_in * dt, te


def test_3d_stiffness_keeps_the_2d_collision_time():
    """K_n,3D = K_n,2D (πD³/6)/(πD²/4): the paper's 7300 kN/m, and the same t_e as the discs."""
    D = 2 * R
    k3 = sphere_stiffness(default_stiffness(D), D)
    assert k3 == pytest.approx(7.3e6, rel=1e-12)
    m2 = 2700 * math.pi * D**2 / 4
    assert collision_time(k3, 0.7, M / 2) == pytest.approx(
        collision_time(default_stiffness(D), 0.7, m2 / 2), rel=1e-12)


@pytest.mark.parametrize("wall", [False, True])
def test_hooke_restitution_and_contact_time(wall):
    s, tc, te = collide(hooke(), wall)
    vn = s.v[0, 2] if wall else s.v[1, 2] - s.v[0, 2]
    assert vn == pytest.approx(0.7, rel=3e-3)  # e = 0.7 (Eq. 3.3)
    assert tc == pytest.approx(te, rel=5e-3)  # Eq. 3.4


def test_oblique_sliding_impact():
    """Sliding throughout (μ = 0.1, v_t = 5 v_n, e = 1 so that F_n never turns attractive):
    Δv_t = μ(1 + e) v_n, and the spin takes Δω = 5 Δv_t/(2r) exactly (angular impulse r ×
    tangential impulse, I = 2/5 m r²)."""
    s, _, _ = collide(hooke(e=1.0, mu=0.1), True, v=(5.0, 0.0, -1.0))
    dvt = 5.0 - s.v[0, 0]
    assert dvt == pytest.approx(0.1 * (1 + 1.0) * 1.0, rel=5e-3)
    assert s.w[0, 1] == pytest.approx(-5 * dvt / (2 * R) * -1, rel=1e-9)


def test_oblique_sticking_impact_reverses_the_contact_point():
    """Sticking (μ = 10), elastic (e = 1): with K_t/K_n = 2/7 the tangential oscillation of the
    contact point (mass 2m/7) has the normal one's frequency, so over the contact's half period
    the contact point's tangential velocity reverses: v_t' = −v_t."""
    s, _, _ = collide(hooke(e=1.0, mu=10.0), True, v=(0.1, 0.0, -1.0))
    vt_contact = s.v[0, 0] - R * s.w[0, 1]  # v + ω × (−r e_3), x_1 component
    assert vt_contact == pytest.approx(-0.1, rel=1e-2)


def test_hertz_contact_time_and_restitution():
    """Hertz–Mindlin: the elastic contact time t_c = 2.87 (m²/(R E*² v))^{1/5} and, with the
    Tsuji dashpot, the restitution e at two speeds."""
    el = HertzMindlinModel(70e9, 0.25, 1.0, 0.0, 0.0)
    for v in (1.0, 10.0):
        s, tc, _ = collide(el, False, v=(0, 0, -v))
        assert tc == pytest.approx(hertz_tc(M / 2, R / 2, el.e_pair, v), rel=1e-2)
        assert s.v[1, 2] - s.v[0, 2] == pytest.approx(v, rel=1e-3)
    damped = HertzMindlinModel(70e9, 0.25, 0.7, 0.0, 0.0)
    for v, wall in ((1.0, False), (20.0, True)):
        s, _, _ = collide(damped, wall, v=(0, 0, -v))
        vn = s.v[0, 2] if wall else s.v[1, 2] - s.v[0, 2]
        assert vn / v == pytest.approx(0.7, rel=1e-2)
    assert alpha_for(1.0) == 0.0


def test_hertz_refused_for_discs():
    with pytest.raises(SpecError, match="needs spheres"):
        spec_from_dict({"sand": {"contact_law": "hertz_mindlin"}})
    sp = spec_from_dict({"sand": {"dimension": 3, "contact_law": "hertz_mindlin"}})
    assert sp.sand.contact_law == "hertz_mindlin"


def _cluster(seed=1):
    sl = make_slug3("box", 1.2e-3, 1.2e-3, 2 * R, 0.3, 2700, 1.0, seed=seed)
    # spread 2 % about the centre: the relaxed packing leaves pairs touching to round-off, whose
    # contact (and its dashpot force at δ = 0) a rotation would switch on or off
    c = sl.x.mean(axis=0)
    sl.x = c + 1.02 * (sl.x - c)
    rng = np.random.default_rng(seed)
    return sl, 50.0 * rng.normal(size=sl.x.shape), rng.normal(size=sl.x.shape) * 1e5


def _rotation():
    a, b = 0.7, -1.1
    return (np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
            @ np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]]))


def test_rotation_invariance_of_a_contact():
    """A rotated oblique contact with spins gives the rotated forces, torques and motion
    (to round-off) through a whole collision: the record, the law and the gather are
    frame-free."""
    rng = np.random.default_rng(0)
    x = np.array([[0, 0, 0], [1.3 * R, 1.1 * R, 0.6 * R]])
    v = rng.normal(size=(2, 3)) - np.array([[-1, -1, -0.5], [1, 1, 0.5]])
    w = rng.normal(size=(2, 3)) * 1e4
    Q = _rotation()
    dt = collision_time(KN, 0.7, M / 2) / 20
    ss = [SphereSystem(x=x @ rot.T, v=v @ rot.T, r=np.full(2, R), m=np.full(2, M),
                       model=hooke(), dt=dt, w=w @ rot.T) for rot in (np.eye(3), Q)]
    touched = 0
    for _ in range(40):
        for s in ss:
            s.advance(1)
        touched += ss[0].n_pair_contacts
        for a, b in ((ss[1].f, ss[0].f), (ss[1].tq, ss[0].tq), (ss[1].v, ss[0].v),
                     (ss[1].w, ss[0].w)):
            assert np.allclose(a, b @ Q.T, rtol=0, atol=1e-12 * (np.abs(b).max() + 1e-300))
    assert touched > 5


def test_rotation_invariance():
    """A rotated cluster (no boundaries) gives the rotated motion: forces are frame-free."""
    sl, v, w = _cluster()
    Q = _rotation()
    dt = collision_time(KN, 0.7, M / 2) / 20
    out = []
    for rot in (np.eye(3), Q):
        s = SphereSystem(x=sl.x @ rot.T, v=v @ rot.T, r=sl.r, m=sl.m, model=hooke(), dt=dt,
                         w=w @ rot.T)
        s.advance(100)
        assert s.n_pair_contacts > 0
        out.append((s.x, s.v, s.w))
    for got, ref in zip(out[1], out[0]):
        assert np.allclose(got, ref @ Q.T, rtol=0, atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize("case", ["quarter", "periodic"])
def test_momentum_to_round_off_at_every_sample(case):
    """The spheres' momentum plus every boundary's impulse (target, mirrors) stays the initial
    momentum to round-off, sample after sample."""
    over = ({"sand": {"width": 2.4e-3, "height": 2e-3}} if case == "quarter" else
            {"base": "rigid-3d-periodic", "sand": {"width": 1.2e-3, "depth": 1.2e-3,
                                                   "height": 2e-3}})
    base = {"base": "rigid-3d"} if case == "quarter" else {}
    sp = spec_from_dict({**base, **over})
    from sandslug.scenarios.rigid3d import build_system

    s, dt, te, slug = build_system(sp)
    P0 = s.momentum()
    touched = 0
    for _ in range(20):
        s.advance(40)
        err = np.abs(s.momentum() + s.J.sum(axis=0) - P0).max() / np.abs(P0).max()
        assert err < 1e-12
        touched = max(touched, s.n_target_contacts)
    assert touched > 0


def test_packing_density_and_no_overlap():
    sl = make_slug3("cylinder", 3e-3, 2e-3, 2 * R, 0.35, 2700, 400.0, symmetry="quarter")
    assert sl.rho_bar == pytest.approx(0.35, rel=2e-2)
    d = np.linalg.norm(sl.x[:, None] - sl.x[None], axis=2) + np.eye(sl.n)
    assert d.min() >= 2 * R * (1 - 1e-3)
    assert (sl.x[:, :2] >= R * (1 - 1e-12)).all()  # a radius from the mirror planes
    assert (np.hypot(sl.x[:, 0], sl.x[:, 1]) <= 1.5e-3 - R * (1 - 1e-3)).all()


def test_3d_spec_defaults():
    sp = load_preset("rigid-3d")
    assert sp.sand.rho_max == RHO_C_3D and sp.sand.model_symmetry == "quarter"
    assert sp.sand.particle_mass == pytest.approx(M, rel=1e-12)
    assert load_preset("rigid").sand.rho_max == 0.9  # 2D unchanged


_RUN = """
import hashlib, numba, numpy as np
from sandslug.spec import spec_from_dict
from sandslug.scenarios.rigid3d import build_system
numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
sp = spec_from_dict({"base": "rigid-3d", "sand": {"width": 3e-3, "height": 2e-3}})
s, dt, te, slug = build_system(sp)
s.advance(300)
h = hashlib.sha256()
for a in (s.x, s.v, s.w, s.J, s.xi):
    h.update(np.ascontiguousarray(a).tobytes())
print(numba.get_num_threads(), h.hexdigest())
"""


def test_thread_count_changes_no_bit():
    out = []
    for n in ("1", "2"):
        env = {**os.environ, "NUMBA_NUM_THREADS": n}
        r = subprocess.run([sys.executable, "-c", _RUN], capture_output=True, text=True,
                           env=env, timeout=900)
        assert r.returncode == 0, r.stderr[-2000:]
        out.append(r.stdout.split())
    assert [o[0] for o in out] == ["1", "2"]
    assert out[0][1] == out[1][1]


@pytest.mark.slow
def test_periodic_plateau_pressure():
    """The periodic slab's plateau p_f against ρ̄ρ_s v_0²/ε_s with the measured ρ̄_c."""
    from sandslug.run import run

    sp = spec_from_dict({"base": "rigid-3d-periodic",
                         "sand": {"width": 2e-3, "depth": 2e-3, "height": 5e-3},
                         "run": {"t_end_bar": 0.7}})
    res = run(sp)
    h = res.history
    m = (h["t_bar"] > 0.2) & (h["t_bar"] < 0.55)
    assert np.mean(h["p_f"][m]) / sp.sand.p0 == pytest.approx(1.0, abs=0.1)
    assert hashlib  # (imported for the thread test)


def _brute_records(x, r, skin, px, py, lx, ly, mx, my):
    """Every record (i, j, img) the list must hold, by brute force, sorted by (i, j, img)."""
    out = []
    imgs = [0] + ([1] if mx else []) + ([2] if my else []) + ([3] if mx and my else [])
    for im in imgs:
        xj = x.copy()
        if im & 1:
            xj[:, 0] = -xj[:, 0]
        if im & 2:
            xj[:, 1] = -xj[:, 1]
        d = x[:, None, :] - xj[None, :, :]
        if px:
            d[..., 0] -= lx * np.rint(d[..., 0] / lx)
        if py:
            d[..., 1] -= ly * np.rint(d[..., 1] / ly)
        rc = r[:, None] + r[None, :] + skin
        near = (d**2).sum(axis=2) < rc**2
        if im == 0:
            near &= np.arange(len(r))[None, :] > np.arange(len(r))[:, None]
        i, j = np.nonzero(near)
        out += [(a, b, im) for a, b in zip(i, j)]
    return sorted(out)


@pytest.mark.parametrize("case", ["quarter", "half", "periodic", "free"])
def test_record_list_is_every_pair_within_the_skin(case):
    """The cell search finds exactly the brute-force records (pairs and mirror images closer
    than r_i + r_j + skin), also for polydisperse spheres, short periods and a long skin."""
    rng = np.random.default_rng(3)
    n = 700
    lx, ly = (1.9e-3, 1.5e-3) if case == "periodic" else (0.0, 0.0)
    x = rng.random((n, 3)) * np.array([2e-3, 1.5e-3, 1e-3])
    if case == "periodic":
        x[:, 0] *= lx / 2e-3
    if case in ("quarter", "half"):
        x[:, 1] += 0.7 * R
    if case == "quarter":
        x[:, 0] += 0.7 * R
    r = R * (0.6 + 0.8 * rng.random(n))
    for skin in (0.5 * R, 3.0 * R):
        s = SphereSystem(x=x, v=np.zeros((n, 3)), r=r, m=np.full(n, M), model=hooke(), dt=1e-9,
                         periodic_x=case == "periodic", periodic_y=case == "periodic", lx=lx,
                         ly=ly, mirror_x=case == "quarter", mirror_y=case in ("quarter", "half"),
                         skin=skin)
        want = _brute_records(s.x, r, skin, s.periodic_x, s.periodic_y, lx, ly, s.mirror_x,
                              s.mirror_y)
        got = list(zip(s.pi.tolist(), s.pj.tolist(), s.img.tolist()))
        assert got == want
        assert len(want) > n

"""Spheres on the 3D hex plate (scenarios/coupled3d.py, coupling3d.py): one sphere's rebound
against the rigid plane's, continuity across a face's edge and corner, exact momentum, a stiff
plate as a rigid target, thread invariance."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from sandslug.dem.packing3d import Slug3
from sandslug.scenarios.coupled3d import Coupled3DStepper
from sandslug.spec import spec_from_dict

D = 1e-3
RHO_S = 2700.0
PLATE = {"kind": "clamped-plate-3d", "shape": "square", "side": 0.02, "face_thickness": 10e-3,
         "support": "clamped", "symmetry": "full", "density": 8000.0, "modulus": 210e9,
         "poisson": 0.3, "face_layers": 2, "plan_size": 4e-3}
SAND = {"dimension": 3, "shape": "cylinder", "width": 20e-3, "height": 10e-3, "rho_bar": 0.2,
        "velocity": 50.0, "diameter": D, "density": RHO_S, "symmetry": "full", "friction": 0.0}


def _spec(sand=None, target=None, run=None):
    return spec_from_dict({"name": "t", "sand": {**SAND, **(sand or {})},
                           "target": {**PLATE, **(target or {})},
                           "run": {"t_end": 1e-4, **(run or {})}})


def _one(x, v, w=None):
    r = np.array([0.5 * D])
    m = RHO_S * 4.0 / 3.0 * np.pi * r**3
    return Slug3(x=np.array([x], float), v=np.array([v], float), r=r, m=m, rho_bar=0.2,
                 volume=1.0, sweeps=0)


def _bounce(x1, x2, v=(0.0, 0.0, -50.0), spec=None):
    """One sphere dropped on the face at plan point (x1, x2): the stepper after it left. The
    step is t_e/50 (at t_e/10 the restitution of the spring–dashpot swings by ±3 % with where
    the last step of the contact falls, against a plane as against the plate)."""
    sp = spec or _spec(run={"dt_fraction": 0.02})
    top = sp.target.thickness
    st = Coupled3DStepper(sp, slug=_one((x1, x2, top + 0.5 * D + 1e-7), v))
    touched = False
    for _ in range(4000):
        st.advance(1, 1.0)
        c = st.n_surface_contacts
        touched |= c > 0
        if touched and c == 0:
            break
    assert touched
    return st


def test_one_sphere_rebounds_as_from_the_rigid_plane():
    """A heavy stiff plate is a rigid plane: e = 0.7 (the law's wall restitution) to 1 %; the
    sphere leaves nearly normal (the face's local tilt under the load turns it by < 1e-3)."""
    st = _bounce(1.3e-3, 0.7e-3)
    v = st.spheres_now()[1][0]
    assert v[2] / 50.0 == pytest.approx(0.7, rel=1e-2)
    assert np.hypot(v[0], v[1]) < 1e-3 * v[2]
    assert st.momentum_error() < 1e-12


@pytest.mark.parametrize("where", ["edge", "corner"])
def test_the_contact_is_continuous_across_edges_and_corners(where):
    """Over an edge shared by two faces or a node shared by four, the sphere gets one contact
    and the rebound of a face's middle to 2 % (not closer: the mesh's surface is locally softer
    where one or two nodes carry the load instead of four; two contacts would double the
    stiffness), leaving along the normal."""
    from sandslug.coupling3d import surface_quads

    sp = _spec(run={"dt_fraction": 0.02})
    mesh = sp.target.build_model(sp.sand).mesh
    quads = surface_quads(mesh)
    xq = mesh.x[quads]  # (Nf, 4, 3)
    centre = xq.mean(axis=1)
    f = int(np.argmin(np.hypot(centre[:, 0] + 2e-3, centre[:, 1] + 2e-3)))  # an inner face
    x = xq[f]
    h = np.ptp(x[:, 0])
    c = x[np.argmax(x[:, 0] + x[:, 1])]  # its corner towards +x_1, +x_2: shared by four
    p = (c[0], c[1] - 0.5 * h) if where == "edge" else (c[0], c[1])
    e_mid = _bounce(c[0] - 0.5 * h, c[1] - 0.5 * h, spec=sp).spheres_now()[1][0, 2]
    st = _bounce(p[0], p[1], spec=sp)
    v = st.spheres_now()[1][0]
    assert v[2] == pytest.approx(e_mid, rel=2e-2)
    assert np.hypot(v[0], v[1]) < 1e-3 * v[2]


def test_oblique_frictional_impact_matches_the_plane():
    """An oblique impact with friction: the sphere leaves the plate face with the tangential
    velocity and spin the rigid plane gives it (the same law, the same closed form)."""
    from sandslug.dem.state3d import Plane, SphereSystem
    from sandslug.scenarios.sand import contact_model

    sp = _spec(sand={"friction": 0.7}, run={"dt_fraction": 0.02})
    v0 = (20.0, 0.0, -40.0)
    st = _bounce(1.1e-3, -2.3e-3, v=v0, spec=sp)
    sl = _one((0.0, 0.0, 0.5 * D + 1e-7), v0)
    ref = SphereSystem(x=sl.x, v=sl.v, r=sl.r, m=sl.m, model=contact_model(sp.sand), dt=st.dt,
                       planes=[Plane((0.0, 0.0, 1.0), 0.0, 0.7)])
    while True:
        ref.advance(1)
        if ref.n_target_contacts == 0 and ref.v[0, 2] > 0:
            break
    _, v, w = st.spheres_now()
    assert v[0, 0] == pytest.approx(ref.v[0, 0], rel=2e-2)
    assert v[0, 2] == pytest.approx(ref.v[0, 2], rel=2e-2)
    assert w[0, 1] == pytest.approx(ref.w[0, 1], rel=2e-2)


def test_slug_on_a_stiff_plate_takes_the_rigid_targets_momentum():
    """The slug's momentum reaches a thick clamped plate as it reaches a rigid plane: the
    sand's impulse on the plate I_f/I_0 after the slug has arrived equals the rigid target's
    I_t/I_0 (3D rigid scenario, same packing) to 3 %; momentum to round-off throughout."""
    from sandslug.scenarios.rigid3d import Rigid3DStepper

    sp = _spec(target={"side": 0.04})
    st = Coupled3DStepper(sp)
    t_end = 1.3 * sp.sand.height / sp.sand.velocity
    err = 0.0
    while st.t < t_end:
        st.advance(50, t_end)
        err = max(err, st.momentum_error())
    row = st.sample()
    rs = spec_from_dict({"name": "r", "sand": {**SAND}, "target": {"kind": "rigid"},
                         "run": {"dt": st.dt}})
    rg = Rigid3DStepper(rs)
    while rg.t < t_end - 0.5 * rg.dt:
        rg.advance(100, t_end)
    I0 = sp.sand.I0
    assert err < 1e-12
    assert row["I_f"] / I0 == pytest.approx(rg.sample()["I_t"] / I0, rel=3e-2)
    assert row["I_f"] / I0 > 0.9


_RUN = """
import hashlib, numba, numpy as np
from sandslug.spec import spec_from_dict
from sandslug.scenarios import coupled3d
from sandslug.scenarios.coupled3d import Coupled3DStepper
numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
coupled3d.REGROUP_MIN = 1  # this slug of 30: let spheres leave one by one
sp = spec_from_dict(%r)
st = Coupled3DStepper(sp)
while st.n_regroup < 3 and st.n_fe < 6000:  # past the slug's arrival: spheres leave the set
    st.advance(200, 1.0)
h = hashlib.sha256()
for a in (*st.spheres_now(), st.fe.x, st.fe.v, st.J_node):
    h.update(np.ascontiguousarray(a).tobytes())
print(numba.get_num_threads(), h.hexdigest(), st.n_regroup)
"""


def test_thread_count_changes_no_bit():
    d = {"name": "t", "sand": {**SAND, "symmetry": "quarter", "width": 10e-3, "height": 4e-3},
         "target": {**PLATE, "symmetry": "quarter", "shape": "circular", "radius": 0.02}}
    out = []
    for n in ("1", "2"):
        env = {**os.environ, "NUMBA_NUM_THREADS": n}
        r = subprocess.run([sys.executable, "-c", _RUN % d], capture_output=True, text=True,
                           env=env, timeout=900)
        assert r.returncode == 0, r.stderr[-2000:]
        out.append(r.stdout.split())
    assert [o[0] for o in out] == ["1", "2"]
    assert out[0][1] == out[1][1]
    assert int(out[0][2]) >= 3


def test_checkpoint_continues_bit_for_bit():
    """state() → a new stepper's restore() → the same bits as the run that went on."""
    d = {"name": "t", "sand": {**SAND, "symmetry": "quarter", "width": 10e-3, "height": 4e-3},
         "target": {**PLATE, "symmetry": "quarter", "shape": "circular", "radius": 0.02}}
    sp = spec_from_dict(d)
    a = Coupled3DStepper(sp)
    a.advance(60, 1.0)
    saved = {k: np.array(v) for k, v in a.state().items()}
    a.advance(60, 1.0)
    b = Coupled3DStepper(sp)
    b.restore(saved)
    b.advance(60, 1.0)
    for x, y in (*zip(a.spheres_now(), b.spheres_now()), (a.fe.x, b.fe.x), (a.fe.v, b.fe.v),
                 (a.J_node, b.J_node), (a.J_lag, b.J_lag)):
        assert np.array_equal(x, y)
    assert a.t == b.t and a.momentum_error() < 1e-12


# ---------------------------------------------------------------- the spheres that fly on
def _falling(gap=10e-3, v=-50.0):
    """One sphere ``gap`` above the face's middle, falling at ``v``."""
    sp = _spec(run={"dt_fraction": 0.02})
    top = sp.target.thickness
    return Coupled3DStepper(sp, slug=_one((1.3e-3, 0.7e-3, top + 0.5 * D + gap), (0.0, 0.0, v)))


def _gap(st):
    x, _, _ = st.spheres_now()
    return x[0, 2] - 0.5 * D - st._surface_z()[0]


def test_a_far_sphere_flies_ballistically_and_the_plate_takes_it_back():
    """A sphere far above the face touches nothing over the next checks: it leaves the
    stepped set (the sand is released) and flies on at its velocity, x = x_0 + v t exactly;
    it is taken back before it reaches the face (never below it while free), rebounds as
    the sphere stepped all along does (to 1e-9: the flight's round-off; e = 0.7), and flies
    off free again. Momentum exact
    throughout."""
    st = _falling()
    x0 = st.spheres_now()[0][0].copy()
    v0 = st.spheres_now()[1][0].copy()
    free_gap, touched, err = np.inf, False, 0.0
    while not (touched and st.released) and st.n_fe < 20000:
        st.advance(1, 1.0)
        err = max(err, st.momentum_error())
        touched |= st.n_surface_contacts > 0
        if st.released:
            free_gap = min(free_gap, _gap(st))
            if not touched:
                x = st.spheres_now()[0][0]
                assert np.allclose(x, x0 + st.t * v0, rtol=0, atol=1e-15)
    assert touched and st.released and st.n_release == 2
    assert 0.0 < free_gap
    assert err < 1e-12
    ref = _falling()  # the same fall, the sphere stepped all along
    ref.t_arrive = np.inf
    while ref.t < st.t:
        ref.advance(1, 1.0)
    assert ref.n_release == 0 and ref.n_stepped == 1
    assert st.spheres_now()[1][0, 2] / 50.0 == pytest.approx(0.7, rel=2e-2)
    assert st.spheres_now()[1][0, 2] == pytest.approx(ref.spheres_now()[1][0, 2], rel=1e-9)


def test_a_sphere_resting_on_the_face_stays_coupled():
    """A sphere at rest on the face (touching it, moving with it) is stepped: it is never
    released, and the plate's and the sphere's momentum stay exact."""
    sp = _spec(run={"dt_fraction": 0.02})
    top = sp.target.thickness
    st = Coupled3DStepper(sp, slug=_one((1.3e-3, 0.7e-3, top + 0.5 * D - 1e-8), (0.0, 0.0, 0.0)))
    for _ in range(10):
        st.advance(40, 1.0)
        assert not st.released and st.n_stepped == 1
    assert st.momentum_error() < 1e-12


def test_checkpoint_continues_bit_for_bit_through_release_and_return():
    """A checkpoint taken while the sphere flies free continues, through its return and
    rebound, to the same bits as the run that went on."""
    a = _falling(gap=4e-3)
    while not a.released:
        a.advance(10, 1.0)
    saved = {k: np.array(v) for k, v in a.state().items()}
    a.advance(1500, 1.0)
    b = _falling(gap=4e-3)
    b.restore(saved)
    b.advance(1500, 1.0)
    assert a.n_release >= 2 and a.n_release == b.n_release
    for x, y in (*zip(a.spheres_now(), b.spheres_now()), (a.fe.x, b.fe.x), (a.fe.v, b.fe.v),
                 (a.J_node, b.J_node), (a.J_lag, b.J_lag)):
        assert np.array_equal(x, y)


def test_the_plate_step_shrinks_when_the_mesh_is_thinner():
    """``_adapt``: a plate squeezed to a tenth of its thickness has a shorter stable step: Δ
    shrinks below fe_safety × the new limit (k sphere steps of dt, dt no
    longer than before); it does not grow back when the plate is restored; a contact
    through the change keeps momentum exact."""
    from sandslug.fe import solver3d as S3

    st = _falling(gap=0.05e-3)
    while st.n_surface_contacts == 0:
        st.advance(1, 1.0)
    Dt0, dt0, lim0 = st.Dt, st.dt, st.lim
    x = st.fe.x.copy()
    st.fe.x[:, 2] *= 0.1
    lim = S3.stable_dt(st.model, st.fe, compressed=False)
    assert lim < 0.5 * lim0  # (the hexes' thickness × 0.1, their density × 10)
    st._adapt()
    assert st.Dt <= st.fe_safety * lim * (1 + 1e-12) and st.Dt < 0.6 * Dt0
    assert st.dt <= dt0 and st.Dt == pytest.approx(st.sub * st.dt, rel=1e-14)
    assert st.lim_min == lim
    st.fe.x[:] = x
    st._adapt()
    assert st.Dt < 0.6 * Dt0
    st.advance(200, 1.0)
    assert st.momentum_error() < 1e-12

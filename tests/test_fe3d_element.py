"""The 8-node hexahedron (fe/hex.py) and the 3D solver: rank, objectivity, conservation,
the 3D laws against their closed forms, deterministic threads."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from sandslug.fe import constitutive as C
from sandslug.fe import materials as M
from sandslug.fe import solver3d as S3
from sandslug.fe.mesh import Layer
from sandslug.fe.mesh3d import Mesh3D, plate_mesh


def one_hex(x, mats):
    mesh = Mesh3D(x=x, hexes=np.arange(8)[None, :], mat=np.zeros(1, np.int64),
                  layers=[Layer(1.0, 1, 0)], shape="square", size=1.0, symmetry="full",
                  n_plan=4, levels=np.array([0.0, 1.0]))
    return S3.FE3Model(mesh, mats, S3.Supports3D.free(8))


def box(a=2.0, b=1.5, c=0.3):
    x = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1],
                  [0, 1, 1]], float) * np.array([a, b, c])
    x[6] += [0.1, 0.05, 0.02]  # not a parallelepiped
    return x


def stiffness(model, x, eps=1e-7, dt=1e-7):
    """K = ∂f_int/∂u by one step from x − u to x with v = u/dt (small strain, elastic)."""
    K = np.zeros((24, 24))
    for j in range(24):
        u = np.zeros((8, 3))
        u.reshape(-1)[j] = eps
        s = S3.init_state(model)
        s.x[:] = x - u
        s.v[:] = u / dt
        S3.step(model, s, dt)
        K[:, j] = s.f_int.reshape(-1) / eps
    return K


def test_hex_has_only_the_six_rigid_zero_modes_and_a_symmetric_stiffness():
    x = box()
    model = one_hex(x, [M.elastic(1.0, 1.0, 0.3)])
    K = stiffness(model, x)
    assert np.abs(K - K.T).max() < 1e-5 * np.abs(K).max()
    ev = np.linalg.eigvalsh(0.5 * (K + K.T)) / np.abs(K).max()
    assert np.all(np.abs(ev[:6]) < 1e-6)  # translations and rotations
    assert ev[6] > 1e-4  # no hourglass (zero-energy) mode: nothing to control, energy 0


def test_mass_is_the_volume_times_density():
    x = box()
    model = one_hex(x, [M.elastic(7.0, 1.0, 0.3)])
    st = S3.init_state(model)
    assert st.m.sum() == pytest.approx(7.0 * st.vol0.sum(), rel=1e-12)
    # the volume of the distorted box, by the divergence theorem on its (bilinear) faces
    assert st.vol0.sum() == pytest.approx(0.9337499999999999, rel=1e-12)


def rotation_matrix(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


@pytest.mark.parametrize("law", ["elastic", "j2"])
def test_a_rigid_rotation_rotates_the_stress_and_makes_none(law):
    """x^{n+1} = R x^n each step (v = (x^{n+1} − x^n)/dt): D = 0 exactly on the mid-step
    configuration, and the Hughes–Winget increment is R itself, so σ → Q σ Qᵀ to round-off."""
    mesh = plate_mesh("square", 0.02, [Layer(0.004, 2, 0)], 0.005, "full")
    mat = (M.elastic(8000, 210e9, 0.3) if law == "elastic"
           else M.j2(8000, 210e9, 0.3, 300e6))
    model = S3.FE3Model(mesh, [mat], S3.Supports3D.free(mesh.n_nodes))
    st = S3.init_state(model)
    s0 = np.array([100e6, -30e6, 20e6, 5e6, -7e6, 11e6])  # inside the yield surface
    st.sig[:] = s0
    fs, fm = st.arrays(), model.arrays()
    dt = 1e-7
    mcon, lawid = C.constants(fm.mtab, dt)
    scr = S3.scratch3(mesh.n_elements)
    n, total = 90, 0.5 * math.pi
    Rinc = rotation_matrix([1.0, 2.0, 0.5], total / n)
    for _ in range(n):
        xn = st.x.copy()
        st.x[:] = xn @ Rinc.T
        st.v[:] = (st.x - xn) / dt
        assert S3.update_elements(fs, fm, mcon, lawid, scr, dt, False) == 0
    Q = rotation_matrix([1.0, 2.0, 0.5], total)
    S = np.array([[s0[0], s0[5], s0[4]], [s0[5], s0[1], s0[3]], [s0[4], s0[3], s0[2]]])
    E = Q @ S @ Q.T
    expect = np.array([E[0, 0], E[1, 1], E[2, 2], E[1, 2], E[0, 2], E[0, 1]])
    assert np.abs(st.sig - expect).max() < 1e-8 * np.abs(s0).max()
    assert np.abs(st.hist).max() == 0.0


def test_free_block_conserves_momentum_to_round_off_and_energy():
    mesh = plate_mesh("square", 0.02, [Layer(0.004, 2, 0)], 0.005, "full")
    model = S3.FE3Model(mesh, [M.elastic(8000, 210e9, 0.3)], S3.Supports3D.free(mesh.n_nodes))
    st = S3.init_state(model)
    rng = np.random.default_rng(3)
    st.v[:] = rng.normal(0, 1.0, st.v.shape)
    P0 = S3.momentum(st)
    E0 = S3.kinetic_energy(st)
    dt = 0.5 * S3.stable_dt(model)
    S3.step(model, st, dt, None, 400)
    P = S3.momentum(st)
    assert np.abs(P - P0).max() < 1e-12 * np.abs(st.m[:, None] * st.v).sum()
    en = S3.energies(st)
    assert en["kinetic"] + en["elastic"] == pytest.approx(E0, rel=1e-4)  # hypoelastic, finite spin
    assert en["elastic"] > 0.1 * E0  # it did deform


def uniaxial(mat, strain_rate, steps, dt):
    """One cube stretched in x_3 at a true strain rate, its sides free (uniaxial stress):
    the σ_33 history."""
    x = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1],
                  [0, 1, 1]], float) * 1e-3
    model = one_hex(x, [mat])
    s = model.supports
    s.hold([0, 1, 2, 3], 2)
    s.hold([0, 3, 4, 7], 0)
    s.hold([0, 1, 4, 5], 1)
    st = S3.init_state(model)
    st.m[:] *= 1e4  # quasi-static: loading over many (mass-scaled) transits
    out = []
    top = [4, 5, 6, 7]
    f_ext = np.zeros_like(st.x)
    for _ in range(steps):
        L = st.x[4, 2] - st.x[0, 2]
        st.v[top, 2] = strain_rate * L
        f_ext[top, 2] = st.f_int[top, 2]  # the driven face keeps v_3, free in its plane
        S3.step(model, st, dt, f_ext)
        out.append((math.log((st.x[4, 2] - st.x[0, 2]) / 1e-3), st.sig[:, 2].mean(),
                    np.abs(st.sig[:, :2]).max()))
    return np.array(out)


def test_j2_uniaxial_hardening_follows_the_closed_form():
    E, nu, sy, H = 210e9, 0.3, 300e6, 2e9
    h = uniaxial(M.j2(8000, E, nu, sy, H), 10.0, 800, 5e-6)
    eps, s33 = h[-1, 0], h[-1, 1]
    # σ = σ_y + H ε^p, ε^p = ε − σ/E
    expect = (sy + H * eps) / (1 + H / E)
    assert s33 == pytest.approx(expect, rel=0.05)  # a dynamic run: lateral ringing ~3 %


def test_j2_return_is_on_the_yield_surface_and_deviatoric():
    from sandslug.fe.laws3d import law_return3

    mtab = M.table([M.j2(8000, 210e9, 0.3, 300e6, 2e9)])
    mcon, law = C.constants(mtab, 1e-7)
    rng = np.random.default_rng(1)
    for _ in range(20):
        T = rng.normal(0, 400e6, (1, 6))
        hist = np.zeros((1, 7))
        hist[0, 6] = 0.01
        t0 = T[0].copy()
        wp, wv = law_return3(T, 0, hist, law[0], mtab, mcon, 0)
        q = math.sqrt(1.5 * (((T[0, :3] - T[0, :3].mean()) ** 2).sum() + 2 * (T[0, 3:] ** 2).sum()))
        q0 = math.sqrt(1.5 * (((t0[:3] - t0[:3].mean()) ** 2).sum() + 2 * (t0[3:] ** 2).sum()))
        if q0 > 300e6 + 2e9 * 0.01:
            assert q == pytest.approx(300e6 + 2e9 * hist[0, 6], rel=1e-12)
            assert abs(hist[0, :3].sum()) < 1e-15  # isochoric flow
            assert T[0, :3].mean() == pytest.approx(t0[:3].mean(), rel=1e-12)  # p unchanged
            assert wp > 0
        else:
            assert np.array_equal(T[0], t0)


def test_foam_crushes_at_sigma_c_and_locks_at_eps_D_through_the_thickness():
    # the paper's law (no full compaction: this mass-scaled run's fixed dt does not resolve the
    # compaction's stiffening at J < J_f; that is tests/test_soft_core3d.py's)
    foam = M.foam(230, 1e9, 0.05, 1.5e6, 0.76, math.inf, 0.0, compaction=0.0)
    h = uniaxial(foam, -50.0, 4000, 1e-5)
    eps = -h[:, 0]
    s = -h[:, 1]
    crush = (eps > 0.05) & (eps < 1.0)
    assert np.allclose(s[crush], 1.5e6, rtol=1e-3)  # the plateau (η = 0)
    locked = eps > -math.log(1 - 0.76) + 0.1
    assert s[locked].max() > 20e6  # locked: elastic at E_c


def _run_threads(n):
    code = (
        "import numpy as np, hashlib\n"
        "from sandslug.fe import materials as M, solver3d as S3\n"
        "from sandslug.fe.mesh import Layer\n"
        "from sandslug.fe.mesh3d import plate_mesh\n"
        "m = plate_mesh('circular', 0.05, [Layer(2e-3, 2, 0)], 5e-3, 'quarter')\n"
        "model = S3.FE3Model(m, [M.j2(8000, 210e9, 0.3, 300e6)], S3.plate_supports(m))\n"
        "st = S3.init_state(model); st.v[:, 2] = -50.0; st.v[model.supports.fixed != 0] = 0\n"
        "S3.step(model, st, 0.5 * S3.stable_dt(model), None, 200)\n"
        "print(hashlib.sha256(st.x.tobytes() + st.sig.tobytes() + st.acc.tobytes()).hexdigest())\n")
    env = {**os.environ, "NUMBA_NUM_THREADS": str(n)}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_threads_give_the_same_bits():
    assert _run_threads(1) == _run_threads(2) == _run_threads(3)

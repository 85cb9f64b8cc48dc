"""Export a 3D spec (spheres on a rigid plane) as a LAMMPS input that runs as is.

``in.lammps`` + ``data.sandslug``: ``units si``, ``dimension 3``, ``atom_style sphere`` (density
ρ_s, so m = ρ_s π D³/6 and I = 2/5 m r² as sandslug's), ``fix nve/sphere``,
``pair_style gran/hooke/history K_n K_t γ_n 0 μ 0`` (LAMMPS's F_n = K_n δ − m_eff γ_n v_n, the
same law: :func:`sandslug.dem.laws.hooke.lammps_coefficients`), ``fix wall/gran hooke/history``
for the target plane x_3 = 0 with γ_n/√2 (m_eff = m_p, the same e), the same dt and the same
spheres. LAMMPS has no mirror planes: a quarter (half) model is exported as the whole slug, its
spheres reflected across x_1 = 0 and x_2 = 0 — the full slug the mirror model stands for. A box
slug is periodic in x_1, x_2 as in sandslug. The target's force (N, whole slug) is averaged over
each output interval into ``force.txt``. Hooke only (Hertz–Mindlin is refused: LAMMPS's
hertz/material damping differs from the Tsuji dashpot here).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..dem.laws.hooke import lammps_coefficients
from ..errors import SpecError
from ..io import write_text
from ..spec import Spec
from .rigid3d import default_dt3, footprint_area
from .sand import contact_model, slug3_for
from .model import end_time


def whole_slug(x: np.ndarray, v: np.ndarray, r: np.ndarray, symmetry: str):
    """The spheres of the whole slug from a quarter or half model (reflections)."""
    parts = [(x, v)]
    flips = {"full": [], "half": [(1,)], "quarter": [(0,), (1,), (0, 1)]}[symmetry]
    for axes in flips:
        xs, vs = x.copy(), v.copy()
        for a in axes:
            xs[:, a] = -xs[:, a]
            vs[:, a] = -vs[:, a]
        parts.append((xs, vs))
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
            np.concatenate([r] * len(parts)))


def export_lammps3d(spec: Spec, out_dir: str | Path, thermo_every: int | None = None) -> list:
    """Write ``in.lammps`` and ``data.sandslug`` into ``out_dir``; returns their paths. Run
    with ``lmp -in in.lammps`` in ``out_dir``."""
    sand = spec.sand
    if sand.contact_law != "hooke":
        raise SpecError("export-lammps writes the Hooke law (gran/hooke/history); this spec has "
                        f"sand.contact_law = {sand.contact_law!r}", "sand.contact_law")
    if math.isfinite(spec.target.face_radius()):
        raise SpecError("export-lammps writes an infinite target plane; a rigid_disc needs a "
                        "region wall LAMMPS's wall/gran does not have", "target.kind")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = contact_model(sand)
    slug = slug3_for(sand, z0=sand.standoff or 0.0)
    dt, t_e = default_dt3(spec, model)
    n_steps = int(math.ceil(end_time(spec, "sand") / dt - 1e-9))
    c = lammps_coefficients(model.kn, sand.restitution, sand.stiffness_ratio, sand.particle_mass)
    x, v, r = whole_slug(slug.x, slug.v, slug.r, sand.model_symmetry)
    box = sand.shape == "box"
    H, D = sand.height, sand.diameter
    if box:
        lo = (0.0, 0.0)
        hi = (sand.width, sand.depth or sand.width)
    else:
        lo = (-1.5 * sand.width, -1.5 * sand.width)
        hi = (1.5 * sand.width, 1.5 * sand.width)
    mu_w = sand.friction if sand.wall_friction is None else sand.wall_friction
    lines = ["LAMMPS data file: sandslug 3D slug (spheres, SI)", "", f"{len(r)} atoms",
             "1 atom types", "", f"{lo[0]!r} {hi[0]!r} xlo xhi", f"{lo[1]!r} {hi[1]!r} ylo yhi",
             f"{-D!r} {3.0 * H + (sand.standoff or 0.0)!r} zlo zhi", "", "Atoms # sphere", ""]
    for i in range(len(r)):
        lines.append(f"{i + 1} 1 {float(2 * r[i])!r} {float(sand.density)!r} "
                     f"{float(x[i, 0])!r} {float(x[i, 1])!r} {float(x[i, 2])!r}")
    lines += ["", "Velocities", ""]
    for i in range(len(r)):
        lines.append(f"{i + 1} {float(v[i, 0])!r} {float(v[i, 1])!r} {float(v[i, 2])!r} 0.0 0.0 "
                     "0.0")
    every = thermo_every or max(1, n_steps // 2000)
    script = f"""# sandslug export (3D): spec "{spec.name}", {len(r)} spheres (the whole slug), D = {D!r} m
# K_n = {c['kn']!r} N/m, K_t = {c['kt']!r} N/m, e = {sand.restitution!r}, t_e = {t_e!r} s
# gamma_n pair = {c['gamma_n_pair']!r} 1/s (m_eff = m_p/2), wall = {c['gamma_n_wall']!r} 1/s
units           si
dimension       3
boundary        {'p p' if box else 'm m'} fm
atom_style      sphere
atom_modify     map array
comm_modify     vel yes
newton          off
read_data       data.sandslug
neighbor        {0.5 * D!r} bin
neigh_modify    delay 0 every 1 check yes
pair_style      gran/hooke/history {c['kn']!r} {c['kt']!r} {c['gamma_n_pair']!r} 0.0 {sand.friction!r} 0
pair_coeff      * *
fix             integ all nve/sphere
fix             target all wall/gran hooke/history {c['kn']!r} {c['kt']!r} {c['gamma_n_wall']!r} 0.0 {mu_w!r} 0 zplane 0.0 NULL contacts
timestep        {dt!r}
# F: the sand's force on the target (N, whole slug); p_f = F / {footprint_area(sand)!r} m^2
compute         fwall all reduce sum f_target[4]
variable        F equal c_fwall
fix             fout all ave/time 1 {every} {every} v_F file force.txt
thermo          {max(1, n_steps // 20)}
thermo_style    custom step time atoms ke v_F
run             {n_steps}
"""
    write_text(out / "data.sandslug", "\n".join(lines) + "\n")
    write_text(out / "in.lammps", script)
    return [out / "in.lammps", out / "data.sandslug"]

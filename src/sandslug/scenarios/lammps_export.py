"""Export the rigid-target slug as a LAMMPS (GRANULAR package) input, to cross-check sandslug.

``export_lammps(spec, out_dir)`` writes ``in.sandslug`` and ``data.sandslug`` for the same discs
(same seed → same positions and velocities), the same contact law and the same time step:

* ``units si``, ``dimension 2``, ``atom_style sphere``; masses per metre of depth (m_p = ρ_s π r²),
  set explicitly; ``fix nve/sphere disc`` (I = m r²/2) and ``fix enforce2d``.
* ``pair_style gran/hooke/history K_n K_t γ_n 0 μ 0``: LAMMPS's normal force
  K_n δ − m_eff γ_n v_n with m_eff = m_p/2, so γ_n(pair) = β √(2 K_n/m_p) — no tangential dashpot.
* ``fix wall/gran hooke/history`` for the target plane x_2 = 0 and the lateral walls x_1 = 0, W;
  a wall has m_eff = m_p, so γ_n(wall) = γ_n(pair)/√2 gives the same e (docs/paper-notes.md C8).
* p_f (Eq. 3.15) from the target's per-atom ``contacts`` forces, averaged over each output
  interval into ``pf.txt`` (same interval average as sandslug's ``p_f`` column).

LAMMPS releases from 28Mar23 to mid-2026 multiply the tangential friction of ``fix wall/gran``
with hooke models by a spurious contact radius (see its documentation). ``wall_friction=0``
exports a frictionless target, for a like-for-like comparison with a sandslug run with
``[sand] wall_friction = 0``. The side walls get ``[sand] lateral_friction`` (default 0).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

from ..io import write_text
from ..spec import Spec
from ..dem.laws.hooke import lammps_coefficients
from .sand import slug_for
from .rigid import T_END_BAR_DEFAULT, default_dt


class LammpsExport(list):
    """The files written (a list: input script, data file) with the exported parameters:
    ``export["dt"]``, ``export["n_steps"]``, ``export["input"]`` … (string keys)."""

    def __init__(self, files, info: dict):
        super().__init__(files)
        self.info = info

    def __getitem__(self, key):
        if isinstance(key, str):
            return self.info[key]
        return super().__getitem__(key)


def lammps_parameters(spec: Spec, wall_friction: Optional[float] = None) -> dict:
    """The numbers that go into the LAMMPS input (SI, per metre of depth)."""
    sand = spec.sand
    kn = sand.normal_stiffness()
    m = sand.particle_mass
    coeff = lammps_coefficients(kn, sand.restitution, sand.stiffness_ratio, m)
    dt, t_e = default_dt(spec)
    t_end_bar = spec.run.t_end_bar if spec.run.t_end_bar is not None else T_END_BAR_DEFAULT
    n_steps = int(math.ceil(t_end_bar * sand.height / sand.velocity / dt - 1e-9))
    mu_w = wall_friction if wall_friction is not None else (
        sand.friction if sand.wall_friction is None else sand.wall_friction)
    mu_lat = getattr(sand, "lateral_friction", None)
    if mu_lat is None:
        mu_lat = mu_w
    return dict(
        **coeff,  # K_n, K_t, γ_n of the pair and of a wall: the law's own mapping
        mu=sand.friction, mu_wall=mu_w, mu_lateral=mu_lat, mass=m, dt=dt, t_e=t_e,
        n_steps=n_steps,
        skin=sand.diameter / 2.0,
    )


def export_lammps(spec: Spec, out_dir: str | Path, wall_friction: Optional[float] = None,
                  thermo_every: Optional[int] = None) -> LammpsExport:
    """Write ``in.sandslug`` and ``data.sandslug`` into ``out_dir``; return their paths (a list)
    carrying the parameters (string keys). Run with ``lmp -in in.sandslug`` in ``out_dir``
    (serial: one MPI rank, OMP_NUM_THREADS=1)."""
    if spec.sand.dimension == 3:  # spheres: in.lammps of the 3D sibling
        from .lammps_export3d import export_lammps3d

        return LammpsExport(export_lammps3d(spec, out_dir, thermo_every), {})
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sand = spec.sand
    slug = slug_for(sand, y0=0.0)
    p = lammps_parameters(spec, wall_friction)
    W, H, D = sand.width, sand.height, sand.diameter
    periodic = sand.lateral == "periodic"
    every = thermo_every or max(1, p["n_steps"] // 2000)

    lines = [
        "LAMMPS data file: sandslug slug (2D discs, SI, per metre of depth)",
        "",
        f"{slug.n} atoms",
        "1 atom types",
        "",
        f"0.0 {W!r} xlo xhi",
        f"{-D!r} {2.0 * H!r} ylo yhi",
        f"{-0.5 * D!r} {0.5 * D!r} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    # atom-ID atom-type diameter density x y z ; in 2D LAMMPS reads density as mass/area
    for i in range(slug.n):
        lines.append(f"{i + 1} 1 {float(2 * slug.r[i])!r} {float(sand.density)!r} "
                     f"{float(slug.x[i, 0])!r} {float(slug.x[i, 1])!r} 0.0")
    lines += ["", "Velocities", ""]
    for i in range(slug.n):
        lines.append(f"{i + 1} {float(slug.v[i, 0])!r} {float(slug.v[i, 1])!r} 0.0 0.0 0.0 0.0")
    data = "\n".join(lines) + "\n"

    lat = ("" if periodic else
           f"fix side all wall/gran hooke/history {p['kn']!r} {p['kt']!r} "
           f"{p['gamma_n_wall']!r} 0.0 {p['mu_lateral']!r} 0 xplane 0.0 {W!r}\n")
    script = f"""# sandslug export: slug against a rigid target, spec "{spec.name}"
# N = {slug.n} discs, D = {D!r} m, rho_s = {sand.density!r}, v0 = {sand.velocity!r} m/s, seed = {sand.seed}
# contact law (paper Eqs 3.1-3.4): K_n = {p['kn']!r} N/m, K_t = {p['kt']!r} N/m, e = {sand.restitution!r}
# gamma_n pair = {p['gamma_n_pair']!r} 1/s (m_eff = m_p/2), wall = {p['gamma_n_wall']!r} 1/s (m_eff = m_p)
# t_e (disc-disc) = {p['t_e']!r} s, dt = {p['dt']!r} s
# NOTE: LAMMPS 28Mar23 .. mid-2026 scales fix wall/gran hooke tangential friction by a contact
# radius; export with wall_friction=0 for a like-for-like comparison.
units           si
dimension       2
boundary        {'p' if periodic else 'f'} fm p
atom_style      sphere
atom_modify     map array
comm_modify     vel yes
newton          off
read_data       data.sandslug
set             type 1 mass {p['mass']!r}
neighbor        {p['skin']!r} bin
neigh_modify    delay 0 every 1 check yes
pair_style      gran/hooke/history {p['kn']!r} {p['kt']!r} {p['gamma_n_pair']!r} 0.0 {p['mu']!r} 0
pair_coeff      * *
fix             integ all nve/sphere disc
fix             twod all enforce2d
fix             target all wall/gran hooke/history {p['kn']!r} {p['kt']!r} {p['gamma_n_wall']!r} 0.0 {p['mu_wall']!r} 0 yplane 0.0 NULL contacts
{lat}timestep        {p['dt']!r}
# p_f (Eq. 3.15): the sand's force on the target per unit width (the wall pushes the discs
# in +x_2 with the same force), positive in compression
compute         fwall all reduce sum f_target[3]
variable        pf equal c_fwall/{W!r}
fix             pfout all ave/time 1 {every} {every} v_pf file pf.txt
thermo          {max(1, p['n_steps'] // 20)}
thermo_style    custom step time atoms ke v_pf
run             {p['n_steps']}
"""
    write_text(out / "data.sandslug", data)
    write_text(out / "in.sandslug", script)
    files = [out / "in.sandslug", out / "data.sandslug"]
    return LammpsExport(files, dict(input=files[0], data=files[1], n_particles=slug.n, **p))

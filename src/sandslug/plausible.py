"""Plausibility before allocation: what a spec will cost, estimated before anything is built.

:func:`estimate` gives the disc and element counts, the memory and the steps of a run from the
spec alone (the element count from a one-column model of the target: the same layers and rows,
so nothing of the run's size is allocated); :func:`check_plausible` refuses (one line, exit 2)
a run beyond ``run.max_particles`` / ``run.max_elements`` (defaults :data:`MAX_PARTICLES`,
:data:`MAX_ELEMENTS`), beyond this machine's memory, or one that would take days, unless
``force``. :func:`unit_slips` warns of dimensions far outside their field's physical range (a
likely slip of units: the spec is SI, so ``[sand] height = 30`` is a 30 m slug); ``lumped
--spec`` and ``simulate`` print the same lines.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .errors import SandslugError

MAX_PARTICLES = 1_000_000  # discs (run.max_particles lifts it)
MAX_ELEMENTS = 1_000_000  # FE elements (run.max_elements lifts it)
BYTES_PER_DISC = 1200  # state, neighbour pairs and contact history (dem/arrays.py), about
BYTES_PER_ELEMENT = 1500  # nodes, Gauss-point history and work arrays (fe/arrays.py), about
WORK_RATE = 1e7  # (disc + element)-steps per second of one core, about (benchmarks/)
# a sphere-step in units of a disc-step: measured in the coupled 3D presets on one thread of the
# loaded 2-core machine (2026-12-22), the run's CPU time less its plate's share over its
# sphere-steps: 0.62 us (clamped-circular-3d, 11,111 spheres, 8.8e8 sphere-steps in 619 s),
# 0.51 us (G-III-3d, 37,500)
SPHERE_COST = 6.0
# a 3D plate that rings for ever under a slug (targets/plate3d.py ``rings``) steps its spheres
# over the load and about this many of its periods after (scenarios/coupled3d.py: then only
# the spheres that can touch something are stepped; measured on the clamped-circular-3d plate:
# 28 % of the sphere-steps of 12.9 ms with its 11,111 spheres, 3.6 ms worth, 4.3 periods
# after the load; 18 % of 11.3 ms with 1,389 spheres of 1.2 mm, 2.3 periods)
SAND_PERIODS = 4.0
MAX_HOURS = 24.0  # a run estimated longer than this is refused (--force lifts it)
MEMORY_FRACTION = 0.8  # of this machine's physical memory

# (key, low, high, unit, what): values far outside these are likely unit slips (SI)
RANGES = (
    ("sand.height", 1e-3, 1.0, "m", "a slug's height"),
    ("sand.width", 1e-3, 1.0, "m", "a slug's width"),
    ("sand.diameter", 1e-6, 1e-2, "m", "a grain's diameter"),
    ("sand.velocity", 1.0, 5e3, "m/s", "a slug's velocity"),
    ("sand.density", 100.0, 3e4, "kg/m^3", "a grain's density"),
    ("target.face_thickness", 1e-5, 1.0, "m", "a face's thickness"),
    ("target.back_face_thickness", 1e-5, 1.0, "m", "a face's thickness"),
    ("target.core_thickness", 1e-4, 1.0, "m", "a core's thickness"),
    ("target.thickness", 1e-5, 1.0, "m", "a block's thickness"),
    ("target.span", 1e-2, 20.0, "m", "a beam's span"),
    ("target.lateral_size", 1e-5, 1.0, "m", "an element's size"),
    ("target.core_density", 1.0, 3e4, "kg/m^3", "a core's density"),
    ("target.core_strength", 1e3, 1e9, "Pa", "a core's strength"),
    ("target.core_modulus", 1e5, 1e12, "Pa", "a core's modulus"),
    ("target.face_yield", 1e6, 1e10, "Pa", "a metal's yield stress"),
)


class UnitWarning(UserWarning):
    """A dimension far outside its field's physical range: a likely slip of units."""


@dataclass(frozen=True)
class Estimate:
    """What a run will cost, from its spec: counts, memory (bytes), steps, hours at
    :data:`WORK_RATE`."""

    n_particles: int
    n_elements: int
    n_steps: int | None
    memory: float
    hours: float | None
    particles: str = "discs"  # "spheres" in 3D

    def line(self) -> str:
        """The one line ``simulate`` prints before it builds anything."""
        parts = [f"{self.n_particles:,} {self.particles}", f"{self.n_elements:,} elements"]
        if self.n_steps is not None:
            parts.append(f"~{self.n_steps:,} steps")
        parts.append(f"~{_bytes(self.memory)}")
        if self.hours is not None:
            parts.append(f"~{_duration(self.hours)} on one core")
        return "estimate: " + ", ".join(parts)


def _bytes(b: float) -> str:
    for unit, s in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= s:
            return f"{b / s:.3g} {unit}"
    return f"{b:.0f} B"


def _duration(h: float) -> str:
    if h >= 48.0:
        return f"{h / 24.0:.3g} days"
    if h >= 1.0:
        return f"{h:.3g} h"
    return f"{h * 60.0:.2g} min" if h * 60.0 >= 1.0 else f"{h * 3600.0:.2g} s"


def unit_slips(spec) -> list[str]:
    """One line for each dimension far outside its field's physical range (:data:`RANGES`)."""
    out = []
    values = {f"{sec}.{k}": v for sec in ("sand", "target")
              for k, v in spec.model_dump()[sec].items()}
    for key, lo, hi, unit, what in RANGES:
        v = values.get(key)
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            continue
        if v > 10.0 * hi or v < 0.1 * lo:
            side = "above" if v > hi else "below"
            out.append(f"{key} = {v:g} {unit} is far {side} the usual range of {what} "
                       f"({lo:g}–{hi:g} {unit}): a unit slip? (spec values are SI: {unit})")
    return out


def particle_count(sand) -> int:
    """N = round(ρ̄ W H / (π D²/4)), the discs :func:`sandslug.dem.packing.make_slug` places; in
    3D the model's spheres (:func:`sandslug.scenarios.rigid3d.sphere_count`)."""
    if sand.dimension == 3:
        from .scenarios.rigid3d import sphere_count

        return sphere_count(sand)
    return int(round(sand.rho_bar * sand.width * sand.height / (math.pi * sand.diameter ** 2 / 4)))


def machine_memory() -> float:
    """Physical memory of this machine (bytes); inf where unknown."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def estimate(spec) -> Estimate:
    """:class:`Estimate` of ``spec``'s run (counts first: they need nothing built)."""
    return _estimate(spec)[0]


def _estimate(spec, stop_at=None):
    sand, run = spec.sand, spec.run
    n_p = particle_count(sand) if run.load == "sand" else 0
    if stop_at is not None:
        stop_at("particles", n_p, None)
    n_e, mesh, dt_fe = 0, None, math.inf
    if spec.target.has_structure:
        mesh = spec.target.mesh_estimate(sand)  # targets/structure.py: without meshing
        n_e, dt_fe = mesh.n_elements, mesh.dt_fe
    mem = 2e7 + BYTES_PER_DISC * n_p + BYTES_PER_ELEMENT * n_e
    if stop_at is not None:
        stop_at("elements", n_e, mesh)
        stop_at("memory", mem, None)
    from .scenarios.rigid import default_dt
    from .scenarios.model import end_time

    if run.dt is not None:
        dt = run.dt
    else:
        dt = run.fe_safety * dt_fe
        if run.load == "sand":
            dt = min(dt, default_dt(spec)[0])
    try:
        t_end = end_time(spec, "sand" if run.load == "sand" else run.load)
    except (SandslugError, ValueError, ZeroDivisionError, TypeError):
        t_end = None
    n_steps = None if t_end is None or not math.isfinite(dt) else int(math.ceil(t_end / dt))
    hours = None
    if n_steps is not None:
        cost_e = n_e * (mesh.element_cost if mesh is not None else 1.0)
        if sand.dimension == 3 and run.load == "sand":
            work = sphere_steps(spec, t_end, dt) * n_p * SPHERE_COST
            # the plate's own step, each holding whole sphere steps (scenarios/coupled3d.py)
            dt_plate = max(dt, dt * math.floor(run.fe_safety * dt_fe / dt)) if n_e else dt
            work += math.ceil(t_end / dt_plate) * cost_e
        else:
            work = n_steps * (n_p + cost_e)
        hours = work / WORK_RATE / 3600.0
    kind = "spheres" if sand.dimension == 3 else "discs"
    return Estimate(n_p, n_e, n_steps, mem, hours, kind), mesh


def sphere_steps(spec, t_end: float, dt: float) -> int:
    """The steps a 3D slug's spheres take: over the run, or, on a plate that rings for ever,
    over its load and :data:`SAND_PERIODS` periods (the spheres at rest on it or flying off
    are no longer stepped then)."""
    target = spec.target
    if target.rings():
        t_sand = (1.5 * target.response_time(spec.sand, "sand")
                  + SAND_PERIODS / target.frequency())
        t_end = min(t_end, t_sand)
    return int(math.ceil(t_end / dt))


def check_plausible(spec, force: bool = False) -> Estimate:
    """The :class:`Estimate` of ``spec``; a :class:`SandslugError` (one line: the key, the value,
    the estimate and the limit) where it is beyond the limits, unless ``force``."""
    run, sand = spec.run, spec.sand
    max_p = run.max_particles if run.max_particles is not None else MAX_PARTICLES
    max_e = run.max_elements if run.max_elements is not None else MAX_ELEMENTS
    mem_max = MEMORY_FRACTION * machine_memory()
    lift = "; give run.max_{what} = {n} to run it anyway, or --force"

    def stop_at(what, n, extra):
        if force:
            return
        if what == "particles" and n > max_p:
            kind = "spheres" if sand.dimension == 3 else "discs"
            raise SandslugError(
                f"sand.height = {sand.height:g} m, sand.width = {sand.width:g} m, "
                f"sand.diameter = {sand.diameter:g} m give ~{n:,} {kind}, above run.max_particles "
                f"= {max_p:,}" + lift.format(what="particles", n=n), "sand.height")
        if what == "elements" and n > max_e:
            raise SandslugError(
                f"{extra.key} = {extra.size:g} m gives {extra.layout}, ~{n:,} elements, "
                f"above run.max_elements = {max_e:,}" + lift.format(what="elements", n=n),
                extra.key)
        if what == "memory" and n > mem_max:
            raise SandslugError(
                f"this run needs ~{_bytes(n)} of memory, above {MEMORY_FRACTION:.0%} of this "
                f"machine's {_bytes(mem_max / MEMORY_FRACTION)} (sand.height = {sand.height:g} m, "
                f"sand.width = {sand.width:g} m); pass --force to try anyway", "memory")

    est, _ = _estimate(spec, stop_at)
    if not force and est.hours is not None and est.hours > MAX_HOURS:
        raise SandslugError(
            f"this run would take ~{_duration(est.hours)} ({est.n_steps:,} steps of "
            f"{est.n_particles:,} {est.particles} and {est.n_elements:,} elements at "
            f"~{WORK_RATE:.0e} "
            f"per second; limit {MAX_HOURS:g} h): check run.t_end, run.dt and the dimensions "
            "(sand.height, target.lateral_size), or pass --force", "run")
    return est

"""The 3D sand slug: random non-overlapping spheres filling a cylinder or a box at ρ̄.

Random sequential addition jams near ρ̄ = 0.38 in 3D and slows long before, so the spheres are
placed uniformly at random (overlaps allowed) and the overlaps are then relaxed: sweeps of a cell
grid push every overlapping pair apart along its normal (half the overlap each, 1.2× over-relaxed)
and project the centres back into the container, until no overlap exceeds 10⁻³ of the smaller
radius (an elastic energy below 10⁻⁷ of the kinetic at 400 m/s). Below the random close packing (0.64) this converges in tens of sweeps; 10⁵ spheres at
ρ̄ = 0.35 take a few seconds (docs/validation_dem3d.md). Deterministic for a seed.

Geometry (the target below, the slug moving in −x_3): a cylinder of radius R about the x_3
axis or a box [0, L_x] × [0, L_y] (periodic laterally), x_3 ∈ [z0, z0 + H]. A quarter (half)
model keeps the part x_1 ≥ 0, x_2 ≥ 0 (x_2 ≥ 0) of a cylinder, with centres at least a radius
from the mirror planes (a sphere never overlaps its own image).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import SandslugError
from .arrays3d import Box3
from .neighbours3d import make_grid

CYLINDER, BOX = 0, 1
RELAX_TOL = 1e-3  # the largest overlap left, over the smaller radius (see the docstring)
MAX_SWEEPS = 5000
RHO_LIMIT = 0.55  # above this the relaxation crawls (random close packing 0.64)


@dataclass
class Slug3:
    x: np.ndarray  # (N, 3) centres, m
    v: np.ndarray  # (N, 3) velocities (v_3 < 0: towards the target)
    r: np.ndarray  # (N,) radii
    m: np.ndarray  # (N,) masses, kg
    rho_bar: float  # achieved: Σ (4/3)π r³ / (the model's slug volume)
    volume: float  # the model's slug volume, m³
    sweeps: int  # relaxation sweeps taken

    @property
    def n(self) -> int:
        return self.x.shape[0]


@njit(cache=True)
def _project(x, r, shape, lx, ly, z0, height, qx, qy):
    """Centres back into the container (qx, qy: mirror planes x_1 = 0, x_2 = 0 present)."""
    for i in range(x.shape[0]):
        ri = r[i]
        if shape == CYLINDER:
            rad = lx
            rho = math.sqrt(x[i, 0] ** 2 + x[i, 1] ** 2)
            if rho > rad - ri:
                s = (rad - ri) / rho
                x[i, 0] *= s
                x[i, 1] *= s
            if qx and x[i, 0] < ri:
                x[i, 0] = ri
            if qy and x[i, 1] < ri:
                x[i, 1] = ri
        else:
            x[i, 0] -= lx * np.floor(x[i, 0] / lx)
            x[i, 1] -= ly * np.floor(x[i, 1] / ly)
        x[i, 2] = min(max(x[i, 2], z0 + ri), z0 + height - ri)


@njit(cache=True)
def _sweep(x, r, box, dx):
    """One relaxation sweep: every overlapping pair pushed apart (Jacobi, over-relaxed 1.2);
    returns the largest overlap over the smaller radius before the sweep."""
    g = make_grid(x, r, box)
    n = x.shape[0]
    dx[:, :] = 0.0
    worst = 0.0
    nx, ny, nz = g.n[0], g.n[1], g.n[2]
    for i in range(n):
        c = g.cell[i]
        cx = c % nx
        cy = (c // nx) % ny
        cz = c // (nx * ny)
        for oz in range(g.noff[2]):
            zz = cz + g.offs[2, oz]
            if zz < 0 or zz >= nz:
                continue
            for oy in range(g.noff[1]):
                yy = cy + g.offs[1, oy]
                if g.per[1]:
                    yy = yy % ny
                elif yy < 0 or yy >= ny:
                    continue
                for ox in range(g.noff[0]):
                    xx = cx + g.offs[0, ox]
                    if g.per[0]:
                        xx = xx % nx
                    elif xx < 0 or xx >= nx:
                        continue
                    cc = (zz * ny + yy) * nx + xx
                    for s in range(g.start[cc], g.start[cc + 1]):
                        j = g.order[s]
                        if j <= i:
                            continue
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        if box.periodic_x:
                            d0 -= box.lx * np.rint(d0 / box.lx)
                        if box.periodic_y:
                            d1 -= box.ly * np.rint(d1 / box.ly)
                        rs = r[i] + r[j]
                        dd = d0 * d0 + d1 * d1 + d2 * d2
                        if dd >= rs * rs:
                            continue
                        dist = math.sqrt(dd)
                        ov = rs - dist
                        q = ov / min(r[i], r[j])
                        if q > worst:
                            worst = q
                        if dist == 0.0:
                            d0, d1, d2, dist = 0.0, 0.0, 1.0, 1.0
                        a = 0.6 * ov / dist
                        dx[i, 0] += a * d0
                        dx[i, 1] += a * d1
                        dx[i, 2] += a * d2
                        dx[j, 0] -= a * d0
                        dx[j, 1] -= a * d1
                        dx[j, 2] -= a * d2
    for i in range(n):
        x[i, 0] += dx[i, 0]
        x[i, 1] += dx[i, 1]
        x[i, 2] += dx[i, 2]
    return worst


@njit(cache=True)
def _relax(x, r, box, shape, lx, ly, z0, height, qx, qy, max_sweeps, tol):
    dx = np.zeros_like(x)
    for k in range(max_sweeps):
        worst = _sweep(x, r, box, dx)
        _project(x, r, shape, lx, ly, z0, height, qx, qy)
        if worst <= tol:
            return k + 1, worst
    return max_sweeps, worst


def make_slug3(shape: str, size: float, height: float, diameter: float, rho_bar: float,
               density: float, velocity: float, tail_velocity: float | None = None,
               seed: int = 0, symmetry: str = "full", size_y: float | None = None,
               z0: float = 0.0, diameter_spread: float = 0.0) -> Slug3:
    """Spheres filling the slug at ρ̄ (see the module docstring).

    ``shape`` "cylinder" (``size`` its diameter) or "box" (``size`` × ``size_y`` laterally,
    periodic); ``symmetry`` "full", "half" (x_2 ≥ 0) or "quarter" (x_1, x_2 ≥ 0; cylinders only);
    diameters uniform in D (1 ± ``diameter_spread``) (0: monodisperse), N from the mean sphere
    volume. Velocity (0, 0, −v) with v = v_0 at the front (x_3 = z0) falling linearly to
    ``tail_velocity`` at the tail. Masses ρ_s (4/3)π r³.
    """
    if shape not in ("cylinder", "box"):
        raise SandslugError(f"slug shape {shape!r}; valid: cylinder, box", "shape")
    if rho_bar > RHO_LIMIT:
        raise SandslugError(f"rho_bar = {rho_bar} is above {RHO_LIMIT}: the random placement "
                            "cannot relax it in reasonable time (random close packing is 0.64)",
                            "rho_bar")
    if not 0.0 <= diameter_spread < 1.0:
        raise SandslugError(f"diameter_spread = {diameter_spread} must lie in [0, 1)",
                            "diameter_spread")
    rng = np.random.default_rng(int(seed))
    D = diameter
    R = 0.5 * size
    ly = size if size_y is None else size_y
    if shape == "cylinder":
        frac = {"full": 1.0, "half": 0.5, "quarter": 0.25}[symmetry]
        volume = frac * math.pi * R**2 * height
    else:
        if symmetry != "full":
            raise SandslugError("a periodic box slug has no symmetry planes: symmetry = full",
                                "symmetry")
        volume = size * ly * height
    s = diameter_spread
    mean_d3 = D**3 * (1.0 + s * s) if s > 0 else D**3  # E[d³] for d uniform in D(1 ± s)
    n = int(round(rho_bar * volume / (math.pi * mean_d3 / 6.0)))
    if n < 1:
        raise SandslugError(f"a slug of {volume:.3g} m³ at rho_bar = {rho_bar} holds no sphere",
                            "rho_bar")
    d = D * (1.0 + s * (2.0 * rng.random(n) - 1.0)) if s > 0 else np.full(n, D)
    r = 0.5 * d
    x = np.empty((n, 3))
    qx = shape == "cylinder" and symmetry == "quarter"
    qy = shape == "cylinder" and symmetry in ("half", "quarter")
    if shape == "cylinder":
        rho = R * np.sqrt(rng.random(n))
        lo = 0.0 if qx else -math.pi
        hi = 0.5 * math.pi if qx else math.pi
        if qy and not qx:
            lo, hi = 0.0, math.pi
        th = lo + (hi - lo) * rng.random(n)
        x[:, 0] = rho * np.cos(th)
        x[:, 1] = rho * np.sin(th)
    else:
        x[:, 0] = size * rng.random(n)
        x[:, 1] = ly * rng.random(n)
    x[:, 2] = z0 + height * rng.random(n)
    periodic = shape == "box"
    box = Box3(periodic, periodic, float(size), float(ly), False, False, 0.0)
    cyl = CYLINDER if shape == "cylinder" else BOX
    lx_arg = R if shape == "cylinder" else float(size)
    _project(x, r, cyl, lx_arg, float(ly), float(z0), float(height), qx, qy)
    sweeps, worst = _relax(x, r, box, cyl, lx_arg, float(ly), float(z0), float(height), qx, qy,
                           MAX_SWEEPS, RELAX_TOL)
    if worst > RELAX_TOL:
        raise SandslugError(f"the packing of {n} spheres at rho_bar = {rho_bar} did not relax "
                            f"(overlap {worst:.2g} r left after {sweeps} sweeps)", "rho_bar")
    order = np.lexsort((x[:, 0], x[:, 1], np.floor((x[:, 2] - z0) / D)))
    x = np.ascontiguousarray(x[order])
    r = np.ascontiguousarray(r[order])
    v = np.zeros_like(x)
    if tail_velocity is None:
        v[:, 2] = -velocity
    else:
        v[:, 2] = -(velocity + (tail_velocity - velocity) * (x[:, 2] - z0) / height)
    m = density * 4.0 / 3.0 * math.pi * r**3
    return Slug3(x=x, v=v, r=r, m=m, rho_bar=float((4.0 / 3.0 * math.pi * r**3).sum() / volume),
                 volume=volume, sweeps=sweeps)

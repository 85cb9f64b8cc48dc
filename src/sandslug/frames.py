"""Snapshots (Fig. 12b-style PNG) and ParaView files (VTU through meshio, with .pvd time indices).

``DIR/frames/discs_KKKK.vtu``: discs as points with ``radius`` and ``velocity``;
``DIR/frames/mesh_KKKK.vtu``: the deformed mesh with its cell data (stress, plastic strain, the
``material`` id …) and its point data (node ``velocity`` and ``displacement``);
``DIR/frames/discs.pvd`` / ``mesh.pvd`` list them with their times, so ParaView opens each as one
time series. ``DIR/frames/frame_KKKK.png`` is the picture. docs/outputs.md lists every field with
its unit. Coordinates are in m, in the x_1–x_2 plane of the 2D (plane-strain) model.

The undeformed mesh (for displacements) and the material ids come with each frame, from the
model the run's scenario built (:class:`sandslug.result.Frame` ``reference``, ``cell_material``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import atomic_path, write_text
from .result import Frame


def _write_vtu(path: Path, points: np.ndarray, cells, point_data: dict, cell_data: dict) -> None:
    import meshio

    pts = np.zeros((len(points), 3))
    pts[:, :points.shape[1]] = points  # 2D (x_1, x_2) or 3D
    mesh = meshio.Mesh(pts, cells, point_data=point_data, cell_data=cell_data)
    with atomic_path(path, suffix=".vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def _pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    rows = "\n".join(f'    <DataSet timestep="{t:.9e}" part="0" file="{f}"/>' for t, f in entries)
    write_text(path, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
               f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")


class FrameWriter:
    """A ``frame_sink`` for :func:`sandslug.driver.drive`: writes each frame as it comes."""

    def __init__(self, out: str | Path, time_unit: float, png: bool = True):
        self.dir = Path(out) / "frames"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.time_unit = time_unit
        self.png = png
        self.discs: list[tuple[float, str]] = []
        self.mesh: list[tuple[float, str]] = []
        self.files: list[Path] = []

    def restore_index(self) -> None:
        """Re-read discs.pvd / mesh.pvd (a resumed run appends to them)."""
        import re

        for name, lst in (("discs.pvd", self.discs), ("mesh.pvd", self.mesh)):
            p = self.dir / name
            if p.exists():
                lst[:] = [(float(t), f) for t, f in
                          re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', p.read_text())]

    def __call__(self, fr: Frame, k: int) -> None:
        if fr.disc_x is not None and len(fr.disc_x):
            name = f"discs_{k:04d}.vtu"
            vel = np.zeros((len(fr.disc_x), 3))
            vel[:, :fr.disc_v.shape[1]] = fr.disc_v
            _write_vtu(self.dir / name, fr.disc_x, [("vertex", np.arange(len(fr.disc_x))[:, None])],
                       {"radius": np.asarray(fr.disc_r, float), "velocity": vel}, {})
            self.discs.append((fr.t, name))
            _pvd(self.dir / "discs.pvd", self.discs)
            self.files.append(self.dir / name)
        if fr.nodes is not None:
            name = f"mesh_{k:04d}.vtu"
            pdata = {}
            if fr.node_v is not None:
                nv = np.zeros((len(fr.nodes), 3))
                nv[:, :fr.node_v.shape[1]] = fr.node_v
                pdata["velocity"] = nv
            cdata = {k2: [np.asarray(v)] for k2, v in fr.cell_data.items()}
            kind, conn = fr.cells()
            if fr.reference is not None:
                u = np.zeros((len(fr.nodes), 3))
                u[:, :fr.nodes.shape[1]] = fr.nodes - fr.reference
                pdata["displacement"] = u
            if fr.cell_material is not None:
                cdata["material"] = [fr.cell_material]
            _write_vtu(self.dir / name, fr.nodes, [(kind, conn)], pdata, cdata)
            self.mesh.append((fr.t, name))
            _pvd(self.dir / "mesh.pvd", self.mesh)
            self.files.append(self.dir / name)
        if self.png:
            p = self.dir / f"frame_{k:04d}.png"
            snapshot_png(fr.picture or fr, p, self.time_unit)
            self.files.append(p)


# cell fields of a frame as a snapshot's colourbar shows them: (scale, label with symbol and unit)
FIELD_LABELS = {
    "eps_p_22": (1.0, r"plastic strain $\varepsilon^p_{22}$ (–; < 0: crushed)"),
    "eps_p": (1.0, r"plastic strain $\varepsilon^p$ (–)"),
    "eps_p_eq": (1.0, r"metal: equivalent plastic strain $\bar\varepsilon^p$ (–)"),
    "sigma_22": (1e-6, r"stress $\sigma_{22}$ (MPa)"),
    "sigma_11": (1e-6, r"stress $\sigma_{11}$ (MPa)"),
    "sigma_12": (1e-6, r"stress $\sigma_{12}$ (MPa)"),
}


def _metal_cells(fr: Frame):
    """Cells of metal (not the crushable foam) where some metal has yielded: a boolean per cell,
    or None (no metal plasticity: the snapshot keeps ε^p_22 everywhere)."""
    if "eps_p_eq" not in fr.cell_data or "crushable" not in fr.cell_data:
        return None
    metal = np.asarray(fr.cell_data["crushable"], float) < 0.5
    if not metal.any() or not (np.asarray(fr.cell_data["eps_p_eq"], float)[metal] > 0).any():
        return None
    return metal


def snapshot_png(fr: Frame, path: Path, time_unit: float, field: str | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    from .io import savefig

    # constrained layout stacks the colourbars under the picture, each with room for its label
    wide = fr.nodes is not None and np.ptp(fr.nodes[:, 0]) > 3.0 * np.ptp(fr.nodes[:, 1])
    fig, ax = plt.subplots(figsize=(9.0, 4.2) if wide else (4.0, 6.6), layout="constrained")
    bars = []
    # a beam: x_1 from mid-span (the mesh is in the slug's frame)
    x_mid = 0.5 * (fr.nodes[:, 0].min() + fr.nodes[:, 0].max()) if wide else 0.0
    if fr.nodes is not None:
        tri, owner = fr.plot_triangles()
        X, Y = (fr.nodes[:, 0] - x_mid) * 1e3, fr.nodes[:, 1] * 1e3
        key = field or next((k for k in ("eps_p_22", "eps_p", "sigma_22") if k in fr.cell_data), None)
        metal = _metal_cells(fr) if field is None else None
        if metal is not None:  # plastic metal: by ε̄^p; the foam (if any) by ε^p_22 as before
            m = metal[owner]
            eq = np.asarray(fr.cell_data["eps_p_eq"], float)[owner]
            tp = ax.tripcolor(X, Y, tri[m], facecolors=eq[m], cmap="cividis_r",
                              edgecolors="none")
            bars.append((tp, FIELD_LABELS["eps_p_eq"][1]))
            tri, owner = tri[~m], owner[~m]
            key = "eps_p_22" if len(tri) else None
        if key is not None:
            scale, label = FIELD_LABELS.get(key, (1.0, key))
            c = np.asarray(fr.cell_data[key], float)[owner] * scale
            tp = ax.tripcolor(X, Y, tri, facecolors=c, cmap="viridis", edgecolors="none")
            bars.append((tp, label if metal is None else label.replace("plastic", "foam: plastic")))
        elif metal is None:
            ax.triplot(X, Y, tri, lw=0.1, color="0.5")
    if fr.disc_x is not None and len(fr.disc_x):
        d = 2e3 * np.asarray(fr.disc_r, float)
        speed = np.linalg.norm(fr.disc_v, axis=1)
        xy = fr.disc_x[:, [0, 2]] if fr.disc_x.shape[1] == 3 else fr.disc_x  # 3D: side view
        ec = EllipseCollection(d, d, np.zeros_like(d), units="xy",
                               offsets=(xy - [x_mid, 0.0]) * 1e3,
                               offset_transform=ax.transData, array=speed, cmap="magma_r")
        ax.add_collection(ec)
        bars.append((ec, r"disc speed $|v|$ (m/s)"))
        ax.autoscale_view()
    for art, label in bars:
        cb = fig.colorbar(art, ax=ax, location="bottom", shrink=0.85, aspect=30, pad=0.02)
        cb.set_label(label, fontsize=9)
        cb.ax.tick_params(labelsize=8)
        cb.ax.locator_params(nbins=5)
    ax.set_aspect("equal")
    if wide:  # a beam: the beam and what lies near it, not the discs that flew far off
        x0, x1 = (fr.nodes[:, 0].min() - x_mid) * 1e3, (fr.nodes[:, 0].max() - x_mid) * 1e3
        y0, y1 = fr.nodes[:, 1].min() * 1e3, fr.nodes[:, 1].max() * 1e3
        pad = 0.1 * (x1 - x0)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, max(y1 + 2 * pad, y0 + 0.35 * (x1 - x0)))
    ax.set_xlabel(r"$x_1$ from mid-span (mm)" if wide else r"$x_1$ (mm)")
    ax.set_ylabel(r"$x_2$ (mm)")
    ax.set_title(rf"$t$ = {fr.t * 1e3:.4g} ms, $\bar t$ = {fr.t / time_unit:.3f}", fontsize=10)
    savefig(fig, path, dpi=110)
    plt.close(fig)


def write_frames(out: str | Path, spec, frames: list[Frame]) -> list[Path]:
    """Write frames collected in memory (engines that do not stream them)."""
    w = FrameWriter(out, spec.target.scales(spec.sand).time_unit)
    for k, fr in enumerate(frames):
        w(fr, k)
    return w.files

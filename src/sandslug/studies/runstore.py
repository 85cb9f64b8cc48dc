"""Running and finding the coupled points of the figures, through the sweep machinery.

Every point goes through :func:`sandslug.sweep.run_sweep` into ``OUT/runs/<base>/points/<key>/``
(key: a hash of the point's full spec, :func:`sandslug.sweep.point_key`), so a run that several
figures need is made once, and re-running ``reproduce`` skips every finished run. A figure with
seed spreads reads a point's packings (:func:`~sandslug.studies.points.packings`: each an
ordinary point, packing 0 the point itself) through :meth:`RunStore.spread`.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import meshio
import numpy as np
import xarray as xr

from ..diagnostics import regime_of_history
from ..seeds import Spread
from ..spec import load_preset
from ..sweep import Sweep, local_cluster, point_key, run_sweep
from .points import Point, packings


# the progress bar's name of each base preset's set of runs
SET_NAMES = {"G-III": "buffer plates, G-III set", "block": "steel blocks, block set",
             "rigid": "rigid target, rigid set"}


class RunStore:
    """Finds (and runs) the coupled points under ``OUT/runs/<base>/``."""

    def __init__(self, out: Path):
        self.root = Path(out) / "runs"
        self._keys: dict = {}

    def key(self, point: Point) -> str:
        b, v = point
        ck = (b, json.dumps(v, sort_keys=True))
        if ck not in self._keys:
            self._keys[ck] = point_key(Sweep(load_preset(b), {}, [v], {}).specs[0])
        return self._keys[ck]

    def dir(self, point: Point) -> Path:
        return self.root / point[0] / "points" / self.key(point)

    def done(self, point: Point) -> bool:
        return (self.dir(point) / "summary.json").exists()

    def run(self, points: list[Point], workers: int, scheduler: str | None,
            progress: bool = True) -> dict:
        """Run the unfinished ``points``, one sweep per base preset, on one local cluster
        (``workers`` processes; 0: in-process) or on ``scheduler``. ``stats["written"]``: every
        file the sweeps wrote (the new runs' files, each sweep's sweep.json, results.nc and
        failure records)."""
        todo = [p for p in points if not self.done(p)]
        stats = {"points": len(points), "ran": 0, "failed": 0, "failures": {}, "written": []}
        if not todo:
            return stats
        groups: dict[str, list[dict]] = {}
        for b, v in points:
            groups.setdefault(b, []).append(v)
        cluster = None
        if scheduler is None and workers > 0:
            cluster = local_cluster(workers)
            scheduler = cluster.scheduler_address
        try:
            for k, (b, vals) in enumerate(groups.items(), start=1):
                sw = Sweep(load_preset(b), {}, vals, {})
                # the bar counts the set's runs still to make; the label names the whole set
                label = f"coupled runs {k}/{len(groups)}: {SET_NAMES.get(b, b)} ({len(vals)})"
                r = run_sweep(sw, self.root / b, workers=workers, scheduler=scheduler,
                              progress=progress, label=label)
                stats["ran"] += r["ran"]
                stats["failed"] += r["failed"]
                stats["failures"].update(r["failures"])
                stats["written"] += self._written(b, [p for p in todo if p[0] == b],
                                                  r["failures"])
        finally:
            if cluster is not None:
                cluster.close()
        return stats

    def _written(self, base: str, ran: list[Point], failures: dict) -> list[Path]:
        """The files one sweep wrote: its index and results, the runs it made, its failures."""
        d = self.root / base
        files = [d / "sweep.json", d / "results.nc"]
        for p in ran:
            k = self.key(p)
            if self.dir(p).is_dir():
                files += sorted(f for f in self.dir(p).rglob("*") if f.is_file())
            if k in failures:
                files.append(d / "failed" / f"{k}.json")
        return [f for f in files if f.is_file()]

    def summary(self, point: Point) -> dict | None:
        p = self.dir(point) / "summary.json"
        return json.loads(p.read_text()) if p.exists() else None

    def summaries_along(self, xs, point_of, key: str) -> tuple[list, list]:
        """(the x of ``xs`` whose run ``point_of(x)`` has finished, their summary[``key``])."""
        found, vals = [], []
        for x in xs:
            sm = self.summary(point_of(x))
            if sm:
                found.append(x)
                vals.append(sm[key])
        return found, vals

    def spread(self, point: Point, n: int, key: str) -> Spread:
        """summary[``key``] over the ``n`` packings of ``point`` (the finished ones)."""
        return Spread(self.values(point, n, key), n)

    def values(self, point: Point, n: int, key: str) -> list[float]:
        """summary[``key``] of each of the ``n`` packings of ``point``, in seed order (NaN where
        a packing has not finished)."""
        out = []
        for pk in packings(point, n):
            sm = self.summary(pk)
            v = sm.get(key) if sm else None
            out.append(float(v) if isinstance(v, (int, float)) else float("nan"))
        return out

    def spreads_along(self, xs, point_of, key: str, n: int) -> tuple[list, list[Spread]]:
        """(the x of ``xs`` with at least one finished packing of ``point_of(x)``, their
        :class:`~sandslug.seeds.Spread` of summary[``key``] over ``n`` packings)."""
        found, out = [], []
        for x in xs:
            sp = self.spread(point_of(x), n, key)
            if sp:
                found.append(x)
                out.append(sp)
        return found, out

    def histories(self, point: Point, n: int) -> list[dict]:
        """The histories of the finished packings of ``point``, in seed order."""
        return [h for h in (self.history(pk) for pk in packings(point, n)) if h is not None]

    def history(self, point: Point) -> dict | None:
        """The run's history.nc as arrays (and its attributes under ``"attrs"``)."""
        p = self.dir(point) / "history.nc"
        if not p.exists():
            return None
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            h = {k: np.asarray(ds[k].values, float) for k in ds.data_vars}
            h["t"] = np.asarray(ds["t"].values, float)
            h["attrs"] = dict(ds.attrs)
        return h

    def frames(self, point: Point) -> list[Path]:
        return sorted((self.dir(point) / "frames").glob("frame_*.png"))

    def snapshots(self, point: Point) -> list[dict]:
        """The run's frames as arrays: t, disc positions/radii/speeds, mesh and ε_p,22."""
        d = self.dir(point) / "frames"
        out = []
        p = d / "discs.pvd"
        if not p.exists():
            return out
        entries = re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', p.read_text())
        for t, f in entries:
            k = f.split("_")[-1].split(".")[0]
            dm = meshio.read(d / f)
            mp = d / f"mesh_{k}.vtu"
            sn = {"t": float(t), "disc_x": dm.points[:, :2],
                  "disc_r": np.asarray(dm.point_data["radius"], float),
                  "disc_speed": np.hypot(*np.asarray(dm.point_data["velocity"])[:, :2].T)}
            if mp.exists():
                mm = meshio.read(mp)
                sn["nodes"] = mm.points[:, :2]
                sn["triangles"] = mm.cells[0].data
                sn["eps_p_22"] = np.asarray(mm.cell_data.get("eps_p_22", [None])[0], float)
            out.append(sn)
        return out

    def regime(self, point: Point) -> tuple[str | None, dict]:
        """The regime the run showed (:func:`sandslug.diagnostics.classify_regime`); (None, {})
        if the run is missing."""
        h = self.history(point)
        if h is None:
            return None, {}
        return regime_of_history(h)

"""Files: every output is written atomically (a temporary file in the same folder, then rename).

* ``history.csv`` / ``history.nc``: time series, physics only (no wall times) so identical runs
  give identical files; the spec is kept as an attribute of the NetCDF file, whose variables carry
  CF ``units`` and ``long_name`` (docs/outputs.md).
* ``summary.json``: scalars of the run.
* ``DIR/.sandslug-run``: a marker that says the folder holds a sandslug run; a second run into it
  is refused unless ``overwrite`` (:func:`prepare_output_dir`).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

from .errors import OutputError

MARKER = ".sandslug-run"


@contextmanager
def atomic_path(path: str | Path, suffix: str = ""):
    """Yield a temporary path beside ``path``; on success rename it onto ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or ".tmp", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


@contextmanager
def atomic_folder(final: str | Path):
    """Yield a temporary folder beside ``final``; on success rename it onto ``final`` (where a
    concurrent duplicate finished first, the temporary one is dropped); on an error remove it.
    A folder is then either whole or absent (sweep points, design evaluations)."""
    import shutil
    import uuid

    final = Path(final)
    tmp = final.parent / f".{final.name}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        yield tmp
        if final.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            tmp.rename(final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def write_bytes(path: str | Path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())


def _jsonable(x):
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        x = float(x)
        return x if math.isfinite(x) else None
    if isinstance(x, np.ndarray):
        return [_jsonable(v) for v in x.tolist()]
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def write_json(path: str | Path, obj) -> None:
    write_text(path, json.dumps(_jsonable(obj), indent=2, sort_keys=True) + "\n")


def write_history_csv(path: str | Path, columns: Mapping[str, np.ndarray],
                      order: Iterable[str] | None = None) -> None:
    """Columns of equal length as CSV with a header; floats in repr precision (round-trips)."""
    names = list(order) if order is not None else list(columns)
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    n = len(arrays[0]) if arrays else 0
    lines = [",".join(names)]
    for i in range(n):
        lines.append(",".join(repr(float(a[i])) for a in arrays))
    write_text(path, "\n".join(lines) + "\n")


def write_history_nc(path: str | Path, columns: Mapping[str, np.ndarray], attrs: Mapping,
                     units: Mapping[str, str] | None = None,
                     long_names: Mapping[str, str] | None = None,
                     fields: Mapping[str, dict] | None = None) -> None:
    """The same columns as an xarray Dataset on dimension ``t``, NetCDF4 via h5netcdf; each
    variable (and the coordinate ``t``) with the CF attributes ``units`` and ``long_name`` that
    ``units`` / ``long_names`` give it (a column neither names gets ``long_name`` = its name).
    ``fields``: variables of more dimensions (:attr:`sandslug.result.SimResult.fields`)."""
    import xarray as xr

    def var_attrs(k: str) -> dict:
        a = {"long_name": (long_names or {}).get(k, k)}
        if units and k in units:
            a["units"] = units[k]
        return a

    t = np.asarray(columns["t"], dtype=float)
    data_vars = {}
    for k, v in columns.items():
        if k == "t":
            continue
        data_vars[k] = ("t", np.asarray(v, dtype=float), var_attrs(k))
    coords = {"t": ("t", t, {"units": "s", **var_attrs("t")})}
    for k, f in (fields or {}).items():
        for c, (vals, u, ln) in f["coords"].items():
            coords[c] = (c, np.asarray(vals, float), {"units": u, "long_name": ln})
        data_vars[k] = (tuple(f["dims"]), np.asarray(f["data"], float),
                        {"units": f["units"], "long_name": f["long_name"]})
    ds = xr.Dataset(data_vars, coords=coords)
    ds.attrs.update({k: (json.dumps(_jsonable(v)) if not isinstance(v, (str, int, float)) else v)
                     for k, v in attrs.items()})
    write_dataset(path, ds)


def write_dataset(path: str | Path, ds) -> None:
    with atomic_path(path, suffix=".nc") as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")


def savefig(fig, path: str | Path, dpi: int = 130) -> None:
    with atomic_path(path, suffix=Path(path).suffix) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")


def prepare_output_dir(out: str | Path, overwrite: bool = False, kind: str = "run") -> Path:
    """Create ``out`` (or check it), refusing a folder that holds another run unless ``overwrite``."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output directory {str(out)!r} exists and is not a directory", "out")
    marker = out / MARKER
    if out.exists() and not overwrite:
        if marker.exists() or (out / "summary.json").exists() or (out / "regime_map.nc").exists():
            raise OutputError(
                f"output directory {str(out)!r} already holds results; pass --overwrite to replace "
                "them or choose another --out", "out")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".sandslug-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise OutputError(f"output directory {str(out)!r} cannot be written: {err.strerror}",
                          "out") from None
    write_text(marker, kind + "\n")
    return out

"""Run a spec and write it: the one path from a validated spec to a run folder.

The CLI, the demo, sweeps and studies call :func:`simulate_to`; it knows nothing of the command
line (a progress callback comes in from above) and nothing of kernels (:func:`sandslug.run.run`
picks the scenario).
"""

from __future__ import annotations

import json
import shutil
import time
import tomllib
import warnings
from pathlib import Path
from typing import List, Optional

import numpy as np

from . import params as P
from . import spec as S
from .driver import Interrupted
from .errors import BlowUpError, SandslugError, SpecError
from .frames import FrameWriter, write_frames
from .io import prepare_output_dir, write_json, write_text
from .lumped.fastmap import default_axes
from .outputs import write_run
from .plausible import UnitWarning, check_plausible, unit_slips
from .result import Progress, SimResult
from .run import run
from .targets import option_override


def parse_set(items: List[str]) -> dict:
    """``section.key=value`` overrides; values parsed as TOML scalars."""
    over: dict = {}
    for item in items:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise SpecError(f"--set {item!r} must look like section.key=value, e.g. sand.seed=3",
                            "set")
        lhs, rhs = item.split("=", 1)
        section, key = lhs.strip().split(".", 1)
        try:
            value = tomllib.loads(f"v = {rhs.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = rhs.strip()
        over.setdefault(section, {})[key] = value
    return over


def build_spec(spec_file: Optional[Path], preset: Optional[str], attachment: Optional[str] = None,
               t_end_bar: Optional[float] = None, cb_over_H: Optional[float] = None,
               frames: Optional[int] = None, sets: Optional[List[str]] = None,
               t_end: Optional[float] = None) -> S.Spec:
    """The spec of ``simulate``: a file or a preset, then the command-line overrides."""
    if (spec_file is None) == (preset is None):
        raise SpecError("give a SPEC.toml file or --preset NAME (one of "
                        f"{', '.join(S.PRESET_NAMES)}), not both or neither", "spec")
    sp = S.load_spec_file(spec_file) if spec_file is not None else S.load_preset(preset)
    over: dict = {}
    if attachment is not None:
        if attachment not in S.ATTACHMENTS:
            raise SpecError(f"--attachment {attachment!r} is not valid; valid: "
                            f"{', '.join(S.ATTACHMENTS)}", "attachment")
        over.setdefault("target", {}).update(
            option_override(sp.target, "attachment", attachment, "--attachment"))
    if cb_over_H is not None:  # the kinds that take cb_over_H (blocks) say how it is set
        over.setdefault("target", {}).update(
            option_override(sp.target, "cb_over_H", cb_over_H, "--cb-over-H"))
    if t_end_bar is not None and t_end is not None:
        raise SpecError(f"give --t-end-bar {t_end_bar:g} or --t-end {t_end:g} (s), not both",
                        "t_end")
    if t_end_bar is not None:  # replaces an end in seconds of the spec, and the other way round
        over.setdefault("run", {}).update(t_end_bar=t_end_bar, t_end=None)
    if t_end is not None:
        over.setdefault("run", {}).update(t_end=t_end, t_end_bar=None)
    if frames is not None:
        over.setdefault("run", {})["frames"] = frames
    for sec, kv in parse_set(sets or []).items():
        over.setdefault(sec, {}).update(kv)
    if over:
        sp = S.with_overrides(sp, over)
    return sp


def lumped_for(sp: S.Spec):
    """The lumped model's answer (§2) for the spec's target (plates); None where it has none."""
    return sp.target.lumped(sp.sand)


# the unit of every dimensional key of :func:`lumped_summary`
LUMPED_UNITS = {
    "I0": "N s/m^2", "I_t": "N s/m^2", "p0": "Pa", "stroke_max": "m", "areal_mass": "kg/m^2",
    "face_mass": "kg/m^2", "face_thickness": "m", "core_thickness": "m", "core_density": "kg/m^3",
    "core_strength": "Pa", "core_modulus": "Pa", "slug_height": "m", "velocity": "m/s",
    "time_unit": "s", "t_end": "s", "t_core_densified": "s", "t_sand_densified": "s",
}


def require_lumped(sp: S.Spec, what: str, source: str = ""):
    """The lumped answer for ``sp``'s target, or a one-line error naming what has one."""
    r = lumped_for(sp)
    if r is None:
        where = f"{source}: " if source else ""
        raise SpecError(f"{where}{what} needs a plate ([target].kind = \"plate\"); this spec's "
                        f"target is {sp.target.kind!r}, which the lumped model (§2) does not "
                        "describe", "target.kind")
    return r


_MAP_PARAMS = (("psi", "ψ"), ("m_bar", "m̄"), ("rho_bar", "ρ̄"), ("eps_D", "ε_D"),
               ("rho_max", "ρ̄_max"))
_MAP_DEFAULTS = {"psi": P.PSI, "m_bar": P.M_BAR, "rho_bar": P.RHO_BAR, "eps_D": P.EPS_D,
                 "rho_max": P.RHO_MAX}


def marked_plate(path: Path) -> dict:
    """A spec file's plate for a regime map: its label (the spec's name, else the file's stem),
    the file and its groups (Eqs 2.7, 2.8)."""
    sp = S.load_spec_file(path)
    require_lumped(sp, "--mark", str(path))
    g = sp.target.plate(sp.sand).groups()
    name = sp.name if sp.name != "custom" else Path(path).stem
    return {"name": name, "file": str(path), **g.to_dict()}


def map_marks(files: List[Path], given: dict) -> dict:
    """What a regime map with the plates of ``files`` marked is drawn for: ``params`` (ψ, m̄, ρ̄,
    ε_D, ρ̄_max: those ``given`` that are not None, else the first plate's, else the paper's),
    ``title`` (saying which were taken from the first plate; None without plates), ``marks``
    (:func:`marked_plate` of each) and ``warnings`` (a plate whose groups differ from the map's,
    or that lies outside the map's axes)."""
    marks = [marked_plate(Path(f)) for f in files]
    first = marks[0] if marks else _MAP_DEFAULTS
    params = {k: (given.get(k) if given.get(k) is not None else first[k]) for k in _MAP_DEFAULTS}
    title, warns = None, []
    if marks:
        taken = [sym for k, sym in _MAP_PARAMS if given.get(k) is None]
        title = "Regime map, " + ", ".join(f"{sym} = {params[k]:.3g}" for k, sym in _MAP_PARAMS[:3])
        if taken:
            title += f" ({', '.join(taken)} of {first['name']})"
    s_ax, h_ax = default_axes(2)
    for m in marks:
        off = [(k, sym) for k, sym in _MAP_PARAMS
               if abs(m[k] - params[k]) > 1e-9 * max(1.0, abs(params[k]))]
        if off:
            warns.append(f"{m['name']} ({m['file']}) has "
                         + ", ".join(f"{sym} = {m[k]:.3g}" for k, sym in off)
                         + " but the map is drawn for "
                         + ", ".join(f"{sym} = {params[k]:.3g}" for k, sym in off)
                         + ": its regime there may differ from the shading under its mark")
        if not (s_ax[0] <= m["sigma_bar"] <= s_ax[-1] and h_ax[0] <= m["H_bar"] <= h_ax[-1]):
            warns.append(f"{m['name']} (σ̄_c = {m['sigma_bar']:.3g}, H̄ = {m['H_bar']:.3g}) lies "
                         f"outside the map (σ̄_c {s_ax[0]:g}–{s_ax[-1]:g}, "
                         f"H̄ {h_ax[0]:g}–{h_ax[-1]:g})")
    return {"params": params, "title": title, "marks": marks, "warnings": warns}


def lumped_summary(sp: S.Spec, source: str = "") -> dict:
    """The lumped model (§2) of a spec's plate: the keys of ``sandslug lumped --json``
    (docs/contracts.md), then the same answer in SI units with their ``units`` map (per unit area
    of the plate; 2D: per metre of depth)."""
    r = require_lumped(sp, "the lumped model", source)
    t, sand = sp.target, sp.sand
    d = t.plate(sand)
    tu = sand.time_unit

    def secs(tb):
        return None if tb is None else tb * tu

    out = {"name": sp.name, **r.to_dict()}
    out.update({
        "I0": sand.I0, "I_t": r.I_t_over_I0 * sand.I0, "p0": sand.p0,
        "stroke_max": t.stroke(sand, r.eps_c_max_over_eps_D * t.eps_D),
        "areal_mass": t.areal_mass(sand), "face_mass": d.m_f,
        "face_thickness": t.face_thickness_for(sand), "core_thickness": d.c,
        "core_density": d.rho_c, "core_strength": d.sigma_c, "core_modulus": t.core_modulus,
        "core_material": t.core_material, "slug_height": sand.height, "velocity": sand.velocity,
        "time_unit": tu, "t_end": secs(r.t_bar_end),
        "t_core_densified": secs(r.t_bar_core_densified),
        "t_sand_densified": secs(r.t_bar_sand_densified),
        "units": dict(LUMPED_UNITS),
    })
    return out


def blowup_hint(sp: S.Spec, err: BlowUpError) -> str:
    """The likely cause of a blow-up and the key to change, from what blew up (the FE law of an
    inverted element, :func:`sandslug.fe.blowup.fe_blowup`) and the spec."""
    from .fe.materials import FOAM

    if getattr(err, "hint", None):  # the engine knew (a 3D core hex)
        return err.hint
    dt = (f"lower run.fe_safety (now {sp.run.fe_safety:g})" if sp.run.dt is None else
          f"lower run.dt (now {sp.run.dt:g} s) or leave it out")
    if err.law == FOAM:
        t = sp.target
        rows = (f", or refine the core (target.core_layers = {t.core_layers})"
                if "core_layers" in type(t).model_fields else "")
        return (f"likely cause: a core element crushed through within a step (its shock too "
                f"sharp for the mesh; full compaction keeps a densified core from inverting, "
                f"docs/theory/fe.md); {dt}{rows}")
    if err.element is not None:
        return f"likely cause: the time step for the structure's deformation; {dt}"
    return f"likely cause: an unstable time step; {dt}"


def _holds_files(out: Path) -> bool:
    return out.is_dir() and any(out.iterdir())


def _keep_partial(out: Path, sp: S.Spec, hist: dict | None, status: dict, wall: float,
                  lumped_res) -> None:
    """Write the history computed before a blow-up or an interruption, marked incomplete."""
    if hist and len(hist.get("t", [])) > 1:
        partial = SimResult({k: np.asarray(v, float) for k, v in hist.items()}, dict(status))
        write_run(out, sp, partial, wall, lumped=lumped_res)
    else:
        write_json(out / "summary.json", {**status, "complete": False})


def simulate_to(out: Path, sp: S.Spec, overwrite: bool = False, progress: Progress = None,
                resume: dict | None = None, force: bool = False, notify=None) -> dict:
    """Run a spec and write its outputs into ``out``; return the summary.

    First, before anything is built or the folder claimed, the plausibility check
    (:func:`sandslug.plausible.check_plausible`: refused beyond the limits unless ``force``)
    and the unit-slip warnings; ``notify(line)`` receives the estimate's line.
    ``progress(t, t_end)`` is called between chunks of steps. A blow-up writes the history up
    to it (and a summary saying what happened) before the error propagates; an interruption
    writes the history so far and leaves the checkpoint (where there is one) for
    ``sandslug resume``.
    """
    for w in unit_slips(sp):
        warnings.warn(w, UnitWarning, stacklevel=2)
    est = check_plausible(sp, force=force)
    if notify is not None:
        notify(est.line())
    claimed = resume is None and not _holds_files(Path(out))
    try:
        if resume is None:
            out = prepare_output_dir(out, overwrite, kind="simulate")
            write_text(out / "spec.json",
                       json.dumps(sp.model_dump(exclude_none=True), indent=2) + "\n")
        lumped_res = lumped_for(sp)
        sink = None
        if sp.run.frames:
            sink = FrameWriter(out, sp.target.scales(sp.sand).time_unit)
            if resume is not None:  # keep the frames written before the interruption
                sink.restore_index()
        t0 = time.perf_counter()
        result = run(sp, progress=progress, out=out, frame_sink=sink, resume=resume)
    except (SandslugError, KeyboardInterrupt):
        # refused (bad input found by the scenario) or stopped before the time loop began:
        # leave the folder unclaimed
        if claimed:
            shutil.rmtree(out, ignore_errors=True)
        raise
    except BlowUpError as err:
        err.args = (f"{err}; {blowup_hint(sp, err)}",)
        _keep_partial(out, sp, getattr(err, "history", None),
                      {"status": "blew up", "error": str(err)},
                      time.perf_counter() - t0, lumped_res)
        raise
    except Interrupted as err:
        err.run_dir = Path(out)
        if claimed and err.n_steps == 0:  # stopped before its first step: nothing to keep
            shutil.rmtree(out, ignore_errors=True)
            err.run_dir = None
            raise
        # the history so far, readable (with a checkpoint too: resume continues from that)
        _keep_partial(out, sp, err.history, {"status": "interrupted", "error": str(err)},
                      time.perf_counter() - t0, lumped_res)
        raise
    wall = time.perf_counter() - t0
    summary = write_run(out, sp, result, wall, lumped=lumped_res)
    if result.frames:
        write_frames(out, sp, result.frames)
    return summary

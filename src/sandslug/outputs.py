"""Write a run's files (docs/contracts.md, docs/outputs.md): history.csv/.nc, summary.json, plots.

The model is 2D (plane strain, discs of unit depth): forces, momenta and energies of the whole
slug are per metre of depth; pressures p_f, p_t and the momenta I_t, I_0 are per unit area of the
face (per metre of width and of depth). summary.json carries the ratios of the paper's
normalisation (docs/contracts.md) and the same results in SI units, each named in its ``units``
map; history.nc carries CF ``units`` and ``long_name`` on every variable.
"""

from __future__ import annotations

from pathlib import Path

from . import diagnostics, io, plots
from .deflection import deflection_summary
from .errors import code_of
from .result import SimResult
from .spec import Spec

HISTORY_FIRST = ["t", "t_bar", "p_f", "p_t", "p_f_bar", "p_t_bar", "I_t", "I_t_over_I0", "eps_c"]

GEOMETRY = ("2D plane strain (discs of unit depth in the x_1-x_2 plane): results per metre of "
            "depth; pressures and momenta per unit area of the face")
REFERENCES = ("Liu, Wadley & Deshpande, Dynamic compression of foam supported plates impacted by "
              "high velocity soil, Int. J. Impact Eng. (2014)")
# global attributes of every NetCDF file of runs (history.nc, a sweep's results.nc)
CF_GLOBAL = {"Conventions": "CF-1.10", "geometry": GEOMETRY, "references": REFERENCES,
             "comment": "sandslug: sand slug on a rigid face, a steel block or a foam-cored "
                        "buffer plate; " + GEOMETRY}

_E2 = "J m-2"  # energy per metre of depth per metre of width
_I2 = "N s m-2"  # momentum per unit area of face
# history columns: CF units and long_name (docs/outputs.md)
HISTORY_VARS: dict[str, tuple[str, str]] = {
    "t": ("s", "time from the slug's first contact"),
    "t_bar": ("1", "normalised time t v_0/H"),
    "p_f": ("Pa", "pressure of the sand on the target's face (force per unit area, Eq. 3.15)"),
    "p_t": ("Pa", "pressure transmitted to the foundation (reaction per unit area)"),
    "p_f_bar": ("1", "normalised face pressure p_f/p_0"),
    "p_t_bar": ("1", "normalised transmitted pressure p_t/p_0"),
    "I_t": (_I2, "momentum transmitted to the foundation per unit area, integral of p_t (Eq. 3.16)"),
    "I_t_over_I0": ("1", "transmitted momentum I_t/I_0"),
    "eps_c": ("1", "core compression (c_0 - c)/c_0"),
    "eps_c_over_eps_D": ("1", "core compression over the densification strain eps_c/eps_D"),
    # coupled runs (discs on an FE structure); per unit area of the face
    "eps_c_plastic": ("1", "permanent core compression (area mean of the nominal plastic strain)"),
    "eps_c_face": ("1", "permanent compression of the core's row under the face sheet (row mean "
                   "of the nominal plastic strain; coupled plate runs)"),
    "eps_c_rear": ("1", "permanent compression of the core's row on the foundation, the rear face "
                   "(row mean of the nominal plastic strain; coupled plate runs)"),
    "momentum_discs": (_I2, "momentum of the discs towards the foundation per unit area"),
    "momentum_structure": (_I2, "momentum of the structure towards the foundation per unit area"),
    "impulse_side_walls": (_I2, "x_2 impulse received by the lateral walls per unit area"),
    "momentum_error": ("1", "momentum balance error relative to the slug's initial momentum"),
    "n_contacts": ("1", "number of disc-structure contacts"),
    "disc_kinetic": (_E2, "kinetic energy of the discs (translation and rotation) per unit area"),
    "disc_elastic": (_E2, "elastic energy of the contact springs per unit area"),
    "fe_kinetic": (_E2, "kinetic energy of the structure per unit area"),
    "fe_elastic": (_E2, "elastic energy of the structure per unit area"),
    "fe_plastic": (_E2, "plastic work in the structure per unit area"),
    "fe_viscous": (_E2, "viscous work in the core per unit area"),
    "fe_landing_loss": (_E2, "energy lost by an unattached structure's landings per unit area"),
    "plate_contact_damping": (_E2, "work of the disc-structure contact dashpots per unit area"),
    "contact_dissipation": (_E2, "energy dissipated in the disc contacts per unit area"),
    "face_velocity": ("m s-1", "mean x_2 velocity of the loaded surface (< 0 towards the "
                               "foundation)"),
    "lifted_off": ("1", "1 where an unattached structure has left the foundation"),
    # rigid target (discs only): whole slug, per metre of depth
    "p_f_inst": ("Pa", "instantaneous pressure of the discs on the face (Eq. 3.15)"),
    "kinetic_energy": ("J m-1", "translational kinetic energy of the discs per metre of depth"),
    "rotational_energy": ("J m-1", "rotational kinetic energy of the discs per metre of depth"),
    "elastic_energy": ("J m-1", "elastic energy of the contact springs per metre of depth"),
    "momentum_x": ("N s m-1", "x_1 momentum of the discs per metre of depth"),
    "momentum_y": ("N s m-1", "x_2 momentum of the discs per metre of depth"),
    "J_target_x": ("N s m-1", "x_1 impulse received by the target per metre of depth"),
    "J_target_y": ("N s m-1", "x_2 impulse received by the target per metre of depth"),
    "J_left_x": ("N s m-1", "x_1 impulse received by the left wall per metre of depth"),
    "J_right_x": ("N s m-1", "x_1 impulse received by the right wall per metre of depth"),
    "J_lateral_y": ("N s m-1", "x_2 impulse (friction) received by the side walls per metre of "
                               "depth"),
    "n_target_contacts": ("1", "number of disc-target contacts"),
    "n_pair_contacts": ("1", "number of disc-disc contacts"),
    "max_overlap_over_r": ("1", "largest contact overlap over the disc radius"),
    # 3D rigid targets (spheres): the whole slug (a quarter model's numbers × 4)
    "F_target": ("N", "total force of the sand on the target"),
    "I_target": ("N s", "impulse the target received"),
    "momentum_z": ("N s", "x_3 momentum of the spheres"),
    "J_target_z": ("N s", "x_3 impulse received by the target"),
    "J_target_lateral": ("N s", "lateral (friction) impulse received by the target"),
    # beams (docs/outputs.md): mid-span deflections, positive away from the load
    "w_mid": ("m", "mid-span deflection of the back (distal) face, positive away from the load"),
    "w_front": ("m", "mid-span deflection of the front (struck) face, positive away from the load"),
    "core_crush_mid": ("m", "crush of the core at mid-span, w_front - w_mid"),
    # pulse runs (no discs): per unit area of the face
    "I_f": (_I2, "impulse applied to the loaded face per unit area"),
    "P_s": (_I2, "momentum of the structure towards the foundation per unit area"),
    "kinetic": (_E2, "kinetic energy of the structure per unit area"),
    "elastic": (_E2, "elastic energy of the structure per unit area"),
    "plastic": (_E2, "plastic work in the structure per unit area"),
    "viscous": (_E2, "viscous work in the core per unit area"),
    "contact_loss": (_E2, "energy lost by an unattached structure's landings per unit area"),
    "external_work": (_E2, "work of the applied pressure per unit area"),
    "internal_work": (_E2, "work of the internal forces per unit area"),
}
UNITS = {k: u for k, (u, _) in HISTORY_VARS.items()}

# summary.json: the unit of every dimensional key (its `units` map); NetCDF gets the CF spelling
SUMMARY_UNITS: dict[str, str] = {
    **dict.fromkeys(("I0", "I_t_max", "I_t_avg", "I_t_final", "I0_discs"), "N s/m^2"),
    **dict.fromkeys(("p0", "p_t_max", "p_f_max"), "Pa"),
    "stroke_max": "m", "areal_mass": "kg/m^2", "lateral_size": "m",
    **dict.fromkeys(("w_max", "w_front_max", "w_final", "w_final_amplitude",
                     "core_crush_mid_max"), "m"),
    "plastic_dissipation": "J/m^2", "w_ring_frequency": "Hz",
    **dict.fromkeys(("initial_momentum_per_m", "I_t_max_per_depth", "I_t_avg_per_depth",
                     "I_t_final_per_depth"), "N s/m"),
    "initial_kinetic_energy_per_m": "J/m",
    "F_max": "N", "I_target_final": "N s", "footprint_area": "m^2", "target_radius": "m",
    "I0_spheres": "N s/m^2",
    **dict.fromkeys(("dt", "dt_dem", "dt_fe_stable", "dt_fe_stable_min_seen", "dt_final",
                     "dt_min", "t_e", "t_e_wall", "t_end", "t_detached", "pulse_duration",
                     "wall_time_s", "I_t_period"), "s"),
    "slug_kinetic_energy_J_per_m": "J/m",
    **dict.fromkeys(("kn", "ks"), "N/m^2"),  # per metre of disc depth
    **dict.fromkeys(("gamma_n_pair", "gamma_n_wall"), "1/s"),
}
CF_UNITS = {"N s/m^2": "N s m-2", "kg/m^2": "kg m-2", "J/m": "J m-1", "N/m^2": "N m-2",
            "1/s": "s-1", "J/m^2": "J m-2", "N s/m": "N s m-1"}
# the numeric keys that have no unit (ratios, counts, flags; docs/outputs.md)
DIMENSIONLESS = frozenset({
    "I_t_max_over_I0", "I_t_avg_over_I0", "I_t_final_over_I0", "I_t_avg_periods",
    "I_t_avg_from_t_bar", "eps_c_max", "eps_c_max_over_eps_D", "p_f_bar_max", "p_t_bar_max",
    "t_bar_end", "stopped_early", "complete", "n_particles", "n_elements", "n_nodes", "n_steps",
    "n_rebuilds", "sample_every", "momentum_balance_error", "energy_balance_error",
    "rho_bar_achieved", "max_overlap_over_D", "effective_restitution_default_dt",
    "effective_restitution_range", "effective_restitution_wall_default_dt", "dimension",
    "eps_s", "rho_c", "n_particles_full_slug", "packing_sweeps", "threads"})
# long names of the summary keys a sweep's results.nc holds (sandslug.sweep)
SUMMARY_LONG_NAMES = {
    "I_t_max_over_I0": "maximum transmitted momentum I_t^max/I_0",
    "I_t_avg_over_I0": "time-averaged transmitted momentum I_t^avg/I_0 (10 periods, §3.3)",
    "I_t_final_over_I0": "transmitted momentum at the end I_t/I_0",
    "eps_c_max": "maximum core compression",
    "eps_c_max_over_eps_D": "maximum core compression over eps_D",
    "p_f_bar_max": "maximum face pressure p_f/p_0",
    "p_t_bar_max": "maximum transmitted pressure p_t/p_0",
    "n_particles": "number of discs", "n_elements": "number of finite elements",
    "n_steps": "time steps", "dt": "time step", "wall_time_s": "wall-clock time of the run",
    "momentum_balance_error": "relative momentum balance error",
    "I0": "areal momentum of the slug rho_bar rho_s H v_0",
    "I_t_max": "maximum transmitted momentum per unit area",
    "I_t_avg": "time-averaged transmitted momentum per unit area (10 periods, §3.3)",
    "I_t_final": "transmitted momentum per unit area at the end",
    "p_t_max": "maximum transmitted pressure", "p_f_max": "maximum face pressure",
    "stroke_max": "maximum core crush eps_c_max c (plates)",
    "areal_mass": "mass of the structure per unit area of face",
    "complete": "1 if the answer is final (summary.json complete), 0 if not",
    "regime": "regime I-IV the coupled plate run showed (Fig. 5)",
    "status": "done, failed or missing",
    "w_max": "maximum mid-span deflection of the back face (beams)",
    "w_final": "permanent mid-span deflection of the back face (beams)",
    "I_t_max_per_depth": "largest support impulse per metre of depth (beams)",
    "I_t_avg_per_depth": "mean support impulse per metre of depth (beams)",
    "I_t_final_per_depth": "final support impulse per metre of depth (beams)",
    "core_crush_mid_max": "maximum core crush at mid-span (sandwich beams)",
    "plastic_dissipation": "plastic and viscous work in the structure per unit area",
}


def cf_units(unit: str) -> str:
    """A summary unit in CF/UDUNITS spelling ("N s/m^2" → "N s m-2")."""
    return CF_UNITS.get(unit, unit)


def scales(spec: Spec) -> tuple[float, float, float, float | None]:
    """(p_0, I_0, H/v_0, ε_D or None) of a spec: its target's
    (:meth:`sandslug.targets.base.Target.scales`)."""
    return spec.target.scales(spec.sand)


def history_columns(spec: Spec, result: SimResult) -> tuple[dict, list[str]]:
    p0, I0, tu, eps_D = scales(spec)
    h = diagnostics.normalise(result.history, p0, I0, tu, eps_D)
    order = [k for k in HISTORY_FIRST if k in h]
    order += [k for k in h if k not in order]
    return h, order


def default_end(spec: Spec) -> float:
    """The end time (s) the scenario of ``spec`` takes without ``run.t_end_bar`` or ``run.t_end``:
    its target's (:meth:`sandslug.targets.base.Target.default_t_end`, from the target's layers
    and materials: no model is built)."""
    return spec.target.default_t_end(spec.sand, spec.run.load)


def expected(spec: Spec, lumped=None) -> diagnostics.Expected:
    """What the run of ``spec`` must cover for its answer to be final
    (:class:`sandslug.diagnostics.Expected`)."""
    sand, target = spec.sand, spec.target
    p0, I0, tu, eps_D = scales(spec)
    eps_s = sand.eps_s
    if spec.run.load == "pulse":
        t_load, why = eps_s, f"the pulse lasts eps_s H/v_0, t_bar = {eps_s:.4g}"
    elif spec.run.load == "impulse":
        t_load = target.response_time(sand, "impulse") / tu
        why = f"the rigid-plastic response time is t_bar = {t_load:.4g} (Jones)"
    else:
        t_load, why = eps_s, f"the slug arrives until t_bar = eps_s = {eps_s:.4g}"
        if lumped is not None:
            tl = max(lumped.t_bar_sand_densified, lumped.t_bar_end)
            if tl > t_load:
                t_load = tl
                why = (f"in the lumped model the slug densifies at t_bar = "
                       f"{lumped.t_bar_sand_densified:.4g} and the core stops at t_bar = "
                       f"{lumped.t_bar_end:.4g}")
    asked = spec.run.t_end_bar if spec.run.t_end is None else spec.run.t_end / tu
    given = "run.t_end_bar" if spec.run.t_end is None else f"run.t_end = {spec.run.t_end:g} s, t_bar"
    return diagnostics.Expected(
        time_unit=tu, I0=I0, t_load_bar=t_load, load_why=why, t_end_asked_bar=asked,
        t_end_given=given,
        t_end_default_bar=default_end(spec) / tu if asked is not None else None,
        eps_D=eps_D, hardening=target.hardening_note() if eps_D else None,
        structure=target.has_structure)


def results_with_units(spec: Spec, h: dict, summary: dict, lumped=None) -> dict:
    """The keys summary.json adds to :func:`sandslug.diagnostics.summarise`'s: the results in SI
    units, the plate run's own regime, ``complete``, ``warnings`` and ``units``
    (docs/outputs.md)."""
    sand, target = spec.sand, spec.target
    p0, I0, tu, eps_D = scales(spec)
    s = dict(summary)
    s["p0"], s["I0"] = p0, I0
    for k in ("I_t_max", "I_t_avg", "I_t_final"):
        s[k] = s[f"{k}_over_I0"] * I0
    s["p_t_max"] = s["p_t_bar_max"] * p0
    s["p_f_max"] = s["p_f_bar_max"] * p0
    s["stroke_max"] = target.stroke(sand, s["eps_c_max"])
    s["areal_mass"] = target.areal_mass(sand)
    s["regime"] = None
    if (eps_D and target.has_regimes
            and all(k in h for k in ("eps_c_face", "eps_c_rear", "face_velocity"))):
        regime, info = diagnostics.classify_regime(
            h["t_bar"], h["eps_c_face"], h["eps_c_rear"], h["eps_c_plastic"], h["p_f_bar"],
            h["p_t_bar"], h["face_velocity"], sand.velocity, eps_D, sand.eps_s)
        s["regime"], s["regime_events"] = regime, info
    beam, beam_warns = deflection_summary(h)
    s.update(beam)
    # a 2D beam's support impulse per metre of depth (N s/m): per area × the slug's W (a 3D
    # plate gives its totals in N s instead)
    if beam and target.dimension == 2:
        for k in ("I_t_max", "I_t_avg", "I_t_final"):
            s[f"{k}_per_depth"] = s[k] * target.loaded_width(sand, None)
    complete, warns = diagnostics.judge(h, s, expected(spec, lumped))
    s["complete"] = complete
    s["warnings"] = list(target.checks(sand)) + warns + beam_warns
    s["warning_codes"] = [code_of(w) for w in s["warnings"]]  # one per warning, same order
    s["units"] = {k: u for k, u in SUMMARY_UNITS.items() if k in s}
    return s


def write_run(out: str | Path, spec: Spec, result: SimResult, wall_time_s: float,
              lumped=None) -> dict:
    """Write history, summary and the overview plot; return the summary."""
    out = Path(out)
    p0, I0, tu, eps_D = scales(spec)
    h, order = history_columns(spec, result)
    io.write_history_csv(out / "history.csv", h, order)
    io.write_history_nc(out / "history.nc", {k: h[k] for k in order},
                        attrs={"spec": spec.model_dump(exclude_none=True), "p0": p0, "I0": I0,
                               "time_unit": tu, "source": "sandslug", "title": spec.name,
                               **CF_GLOBAL},
                        units=UNITS, long_names={k: n for k, (_, n) in HISTORY_VARS.items()},
                        fields=result.fields)
    summary = diagnostics.summarise(result, p0, I0, tu, eps_D)
    summary["wall_time_s"] = float(wall_time_s)
    summary["name"] = spec.name
    if lumped is not None:
        summary["lumped"] = lumped.to_dict()
    summary = results_with_units(spec, h, summary, lumped)
    io.write_json(out / "summary.json", summary)
    title = f"{spec.name} ({spec.target.label()})"
    if "w_mid" in h:
        plots.beam_figure(h, out / "history.png", title, impulse=spec.run.load == "impulse")
    else:
        plots.run_figure(h, out / "history.png", title=title, lumped=lumped,
                         eps_s=spec.sand.eps_s)
    if "p_footprint" in result.fields:  # 3D: the pressure footprint p(r, t)
        plots.footprint_figure(h["t_bar"], result.fields["p_footprint"], p0,
                               out / "footprint.png", title)
    return summary

"""Issue 24's smaller contracts and issue 25's warnings as data, without a coupled run: warning
codes and the design's finality, the lumped screen's c_min and its cost in solves, the
categorical bound of an infeasible design, a beam's settled answer, the ring frequency, the
progress lines, compare's columns, the console line, resume, names."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sandslug import diagnostics
from sandslug.errors import Coded, code_of

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src")}


def cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "sandslug.cli", *args], capture_output=True,
                          text=True, env=ENV, **kw)


# --- warnings as data ------------------------------------------------------------------------

def _judge(**exp):
    t = np.linspace(0.0, 2.0, 200)
    h = {"t_bar": t, "eps_c": np.minimum(t, 0.5), "eps_c_plastic": np.minimum(t, 0.5)}
    e = diagnostics.Expected(time_unit=1e-5, I0=1.0, t_load_bar=1.0, load_why="the load",
                             eps_D=0.5, structure=False, **exp)
    return diagnostics.judge(h, {"eps_c_max": 0.5}, e)


def test_judge_warnings_carry_codes_and_read_as_strings():
    complete, warns = _judge(t_end_asked_bar=2.0, t_end_default_bar=5.0, t_end_given="run.t_end")
    assert not complete
    codes = [code_of(w) for w in warns]
    assert codes == ["t_end_before_default", "core_densified"]
    assert all(isinstance(w, str) for w in warns) and warns[0].startswith("run.t_end = 2")
    assert json.loads(json.dumps(warns)) == [str(w) for w in warns]  # summary.json: strings
    assert code_of("a target's own check") == "target_check"
    assert Coded("x", "m").code == "x" and __import__("pickle").loads(
        __import__("pickle").dumps(Coded("x", "m"))).code == "x"  # Dask pickles it


def test_design_finality_reads_codes_and_recognises_run_t_end():
    from sandslug.design.evaluate import final_but_for_end

    ended = {"complete": False, "warnings": ["run.t_end = 0.001 ends the run before …"],
             "warning_codes": ["t_end_before_default"]}
    assert final_but_for_end(ended)  # ended by run.t_end (seconds): final for the design
    assert not final_but_for_end({**ended, "warning_codes": ["t_end_before_default",
                                                             "core_still_crushing"]})
    assert not final_but_for_end({**ended, "warning_codes": None})  # no codes: not trusted
    assert not final_but_for_end({"complete": True, "status": "interrupted"})


# --- the lumped screen -----------------------------------------------------------------------

def _h200(**over):
    from sandslug.spec import load_spec_file, with_overrides

    sp = load_spec_file(ROOT / "examples" / "h200-plate.toml")
    return with_overrides(sp, {"target": over}) if over else sp


@pytest.mark.parametrize("material", ["divinycell-h200", "cymat-500", "alporas-230"])
def test_thinnest_core_is_the_densification_boundary(material):
    """c_min of one solve (the thick core's shock travel) is where the lumped core stops
    densifying: just below it does, just above it does not."""
    from sandslug.design.screen import densifies, thinnest_core

    sp = _h200(core_material=material)
    d = sp.target.plate(sp.sand)
    c = thinnest_core(d)
    assert densifies(d, c * (1 - 1e-5)) and not densifies(d, c * (1 + 1e-5))


def test_the_issues_c_min_and_the_screens_cost_in_solves(monkeypatch):
    """The issue's h200 plate: c_min = 78.04 mm (every screen's reason quoted it); a screen
    costs a handful of lumped solves (the 27-solve bisection made it 1-3 s), a repeat none."""
    import sandslug.design.screen as S
    from sandslug.design.problem import design_from_dict

    S._solve_cached.cache_clear()
    S._thinnest_core.cache_clear()
    d = S._problem(_h200())
    assert S.thinnest_core(d) * 1e3 == pytest.approx(78.04, abs=0.01)
    S._solve_cached.cache_clear()
    S._thinnest_core.cache_clear()
    calls = []
    real = S.solve_dimensional
    monkeypatch.setattr(S, "solve_dimensional", lambda *a: calls.append(a) or real(*a))
    des = design_from_dict({"base": "G-III", "variables": {"target.core_thickness": {
        "low": 5e-3, "high": 40e-3}}, "fixed": {"target.core_material": "divinycell-h200",
        "target.face_thickness": 1e-3, "sand.height": 30e-3, "sand.velocity": 300.0},
        "objective": {"minimize": "I_t_avg_over_I0"},
        "constraints": {"regime": {"allowed": ["III", "IV"]}}})
    spec = des.spec_for({"target.core_thickness": 0.02})
    r = S.screen(des, spec)
    assert r.reason is not None and "c_min = 78.04 mm" in r.reason
    assert len(calls) <= 7
    n = len(calls)
    S.screen(des, spec)
    assert len(calls) == n


def test_an_infeasible_design_is_refused_per_choice_before_sampling(tmp_path):
    f = tmp_path / "inf.toml"
    f.write_text("""base = "G-III"
[fixed]
"sand.height" = 30e-3
"sand.velocity" = 300.0
"target.core_material" = "divinycell-h200"
"target.face_thickness" = 1e-3
"target.core_thickness" = 20e-3
[variables]
"target.core_material" = { choices = ["divinycell-h200", "cymat-500"] }
"target.face_thickness" = { low = 0.5e-3, high = 2e-3 }
"target.core_thickness" = { low = 10e-3, high = 40e-3 }
[objective]
minimize = "I_t_avg_over_I0"
[constraints]
areal_mass = { max = 20.0 }
regime = { allowed = ["III", "IV"] }
""")
    out = tmp_path / "out"
    r = cli("design", str(f), "--out", str(out), timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines[0].startswith("error: no design can be feasible")
    assert [ln.split(":")[0].strip() for ln in lines[1:]] == [
        "target.core_material = divinycell-h200", "target.core_material = cymat-500"]
    assert all("c_min" in ln and "areal_mass <= 20" in ln for ln in lines[1:])
    assert not out.exists()
    from sandslug.design import load_design
    from sandslug.design.screen import choice_exclusions

    roomy = load_design(f)  # with room for the core and its mass, nothing is excluded
    roomy.constraints[:] = [c for c in roomy.constraints if c.key != "areal_mass"]
    roomy.variables[2] = type(roomy.variables[2])(**{**roomy.variables[2].__dict__,
                                                     "high": 0.2})
    assert all(why is None for _, _, why in choice_exclusions(roomy))


# --- beams: the settled answer, the ring -----------------------------------------------------

def _rows(f=6000.0, w_p=0.012, amp=2e-4, t_end=3e-3, plastic=lambda t: 1e5, n=3000):
    t = np.linspace(0, t_end, n)
    w = w_p * (1 - np.exp(-t / 1e-4)) + amp * np.exp(-t / 2e-3) * np.sin(2 * np.pi * f * t)
    return [{"t": float(a), "w_mid": float(b), "fe_plastic": float(plastic(a)),
             "fe_viscous": 0.0} for a, b in zip(t, w)]


def _stop(rows, t_min=4e-4):
    from sandslug.targets.beam import Settled

    s = Settled(1e-3, t_min)
    for r in rows:
        s.add(r)
        if s.done():
            return r["t"]
    return None


def test_a_beam_settles_when_its_ringing_mean_holds_and_plasticity_stopped():
    from sandslug.targets.beam import LATE, SETTLE_PERIODS

    t = _stop(_rows())
    assert t is not None
    # the periods are read over the latter part since t_min: at least SETTLE_PERIODS + 1
    # crossings of 6 kHz there
    assert t >= 4e-4 + (SETTLE_PERIODS / 6000.0) / (1 - LATE) * 0.9
    assert t < 3e-3
    assert _stop(_rows(plastic=lambda t: 1e5 * (1 + t / 1e-3))) is None  # still yielding
    creeping = [{**r, "w_mid": r["w_mid"] * (1 + r["t"] / 1e-3)} for r in _rows()]
    assert _stop(creeping) is None  # the permanent deflection still moves


def test_ring_frequency_from_the_peak_when_the_tail_is_short():
    from sandslug.deflection import deflection_summary

    f = 690.0
    t = np.linspace(0.0, 6.9 / f, 4000)  # 6.9 periods: the last quarter holds fewer than two
    w = 1e-3 * np.sin(2 * np.pi * f * t)
    out, _ = deflection_summary({"t": t, "w_mid": w})
    assert out["w_ring_frequency"] == pytest.approx(f, rel=2e-3)


# --- progress, console, compare, names, resume -----------------------------------------------

def test_progress_draws_nothing_before_its_first_update_and_lines_off_a_terminal(capsys):
    from sandslug.progress import CountBar, time_bar

    with time_bar("run"):
        pass
    with CountBar("sweep", 3, "runs"):
        pass
    assert capsys.readouterr().err == ""
    with time_bar("run") as cb:
        cb(1e-6, 4e-6)
        cb(4e-6, 4e-6)
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("run: t = 1/4 µs (25 %)") and err[-1].startswith("run: t = 4/4 µs")


def test_console_line_says_stopped_early_and_no_undecided_regime():
    from sandslug.console import console_line

    cut = {"regime": "III", "complete": False, "regime_events": {"t_bar_core_densified": None}}
    assert "regime" not in console_line(cut, core=True)
    dens = {**cut, "regime": "II", "regime_events": {"t_bar_core_densified": 0.4}}
    assert "regime=II" in console_line(dens, core=True)
    done = {"regime": "III", "complete": True, "stopped_early": True}
    line = console_line(done, core=True)
    assert "regime=III" in line and "stopped_early=true" in line


def _fake_run(d: Path, E_t, width=0.01):
    d.mkdir(parents=True)
    spec = {"name": "plate", "sand": {"width": width}, "target": {
        "kind": "plate", "sigma_bar": 0.35, "H_bar": 1.0, "hardening_modulus": E_t}}
    (d / "spec.json").write_text(json.dumps(spec))
    (d / "summary.json").write_text(json.dumps({
        "I_t_avg_over_I0": 0.5, "complete": True, "warnings": ["w"],
        "warning_codes": ["core_densified"]}))
    (d / "history.csv").write_text("t,p_t,I_t,eps_c\n0.0,0.0,0.0,0.0\n1e-5,1.0,1.0,0.1\n")


def test_compare_labels_alike_runs_by_what_differs(tmp_path):
    from sandslug.design.compare import compare, table_lines

    _fake_run(tmp_path / "a" / "run", 2e9)
    _fake_run(tmp_path / "b" / "run", 5e8, width=0.02)
    rows, files = compare([tmp_path / "a" / "run", tmp_path / "b" / "run"], tmp_path / "out")
    head = (tmp_path / "out" / "compare.csv").read_text().splitlines()[0].split(",")
    assert "target.hardening_modulus" in head and "sand.width" in head and "warnings" in head
    assert len({r["run"] for r in rows}) == 2 and len({r["name"] for r in rows}) == 2
    h, cells = table_lines(rows)
    assert "warnings" in h and cells[0][-1] == "core_densified"


def test_based_spec_without_name_is_named_by_its_file(tmp_path):
    from sandslug.spec import load_spec_file

    f = tmp_path / "my-variant.toml"
    f.write_text('base = "G-II"\n[sand]\nwidth = 0.02\n')
    assert load_spec_file(f).name == "my-variant"
    f.write_text('base = "G-II"\nname = "mine"\n')
    assert load_spec_file(f).name == "mine"


def test_resume_on_a_finished_run_says_already_complete(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    (d / "spec.json").write_text("{}")
    (d / "summary.json").write_text(json.dumps({"complete": True}))
    r = cli("resume", str(d))
    assert r.returncode == 2 and "already complete" in r.stderr


def test_materials_never_cuts_a_name():
    from sandslug.library import cores

    r = subprocess.run([sys.executable, "-m", "sandslug.cli", "materials"], capture_output=True,
                       text=True, env={**ENV, "COLUMNS": "60"})
    assert r.returncode == 0
    for row in cores.as_json_list():
        assert f" {row['name']} " in r.stdout, row["name"]


def test_reproduce_refuses_an_unknown_figure_without_a_folder(tmp_path):
    r = cli("reproduce", "7", "--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and "unknown figure" in r.stderr
    assert not (tmp_path / "rep").exists()


def test_blowup_hint_names_the_cause_and_the_key():
    from sandslug.errors import BlowUpError
    from sandslug.fe.materials import FOAM
    from sandslug.pipeline import blowup_hint
    from sandslug.spec import load_preset

    err = BlowUpError("FE element 404 inverted (J <= 0)")
    err.element, err.law = 404, FOAM
    hint = blowup_hint(load_preset("G-III"), err)
    assert "crushed through" in hint and "run.fe_safety" in hint
    assert "target.core_layers" in hint


def test_best_flags_say_densified_active_and_on_bound():
    from sandslug.design.outputs import best_flags
    from sandslug.design.problem import design_from_dict

    des = design_from_dict({"base": "G-III", "variables": {"target.face_thickness": {
        "low": 1e-3, "high": 4e-3}}, "objective": {"minimize": "I_t_avg_over_I0"},
        "constraints": {"areal_mass": {"max": 20.0}}})
    best = {"status": "done", "densified": True, "areal_mass": 19.8,
            "target.face_thickness": 4e-3, "trial": 0}
    other = {"status": "done", "densified": False}
    lines = best_flags(des, [best, other], best)
    assert any(ln.startswith("1 of 2 finished design's core densified, the best too")
               for ln in lines)
    assert any("active constraint" in ln and "areal_mass = 19.8 kg/m²" in ln for ln in lines)
    assert any("high bound of target.face_thickness" in ln and " m " in ln for ln in lines)


def test_a_workers_warnings_reach_this_process_once():
    """A point's run (on a worker) returns its warnings; they are issued here once each, as
    the CLI's one-line ``warning: …`` (not the worker's raw Python warning with source line)."""
    import warnings

    from sandslug import sweep

    sweep._ECHOED.clear()
    res = {"status": "done", "warnings": ["the core's mesh is too coarse", "p_t_max is …"]}
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        sweep.echo_warnings(res)
        sweep.echo_warnings(res)  # a second point with the same warning: not again
    assert [str(w.message) for w in got] == res["warnings"]
    assert all(w.category is sweep.PointWarning for w in got)

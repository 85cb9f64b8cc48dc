"""The design search's speed measures (docs/howto/design.md, Speed): the design end of a run
(t_load + END_PERIODS T, ½ T, instead of simulate's t_load + 12 T, run again to the default end
where the answer is not final there) and ``--scheduler ADDRESS`` (an existing Dask scheduler)
giving the same search as the LocalCluster path."""

import csv
import os
import subprocess
import sys

import pytest

from sandslug.design import design_from_dict, run_design
from sandslug.design.evaluate import final_but_for_end
from sandslug.design.problem import END_PERIODS
from sandslug.scenarios.model import end_time
from sandslug.sweep import point_key

TINY = {"base": "G-III", "fixed": {"sand.width": 1e-3},
        "variables": {"target.sigma_bar": {"low": 0.2, "high": 1.0, "scale": "log"}},
        "objective": {"minimize": "I_t_avg_over_I0"},
        "search": {"evaluations": 2, "seed": 3, "references": False, "startup": 2}}


def _csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_design_end_is_the_default_less_all_but_END_PERIODS_periods():
    d = design_from_dict({**TINY, "fixed": {"sand.width": 4e-3}})
    spec = d.spec_for({"target.sigma_bar": 0.4})
    run = d.seed_specs(spec)[0]
    T = (spec.target.fundamental_period(spec.sand, spec.target.transit_time(spec.sand))
         / spec.sand.time_unit)
    default = end_time(spec, "sand") / spec.sand.time_unit
    # run_end_bar keeps 6 significant digits: within 5e-6 relative
    assert run.run.t_end_bar == pytest.approx(default - (12 - END_PERIODS) * T, rel=5e-6)
    assert 0 < run.run.t_end_bar < default
    full = d.full_end(run)  # the same run to simulate's default end: an ordinary point
    assert full.run.t_end_bar is None and point_key(full) == point_key(spec)
    # end = "default", or a fixed run.t_end_bar, keeps simulate's runs as they are
    dd = design_from_dict({**TINY, "search": {**TINY["search"], "end": "default"}})
    assert dd.seed_specs(spec)[0].run.t_end_bar is None and dd.full_end(run) is None
    df = design_from_dict({**TINY, "fixed": {"sand.width": 4e-3, "run.t_end_bar": 9.0}})
    r2 = df.seed_specs(df.spec_for({"target.sigma_bar": 0.4}))[0]
    assert r2.run.t_end_bar == 9.0 and df.full_end(r2) is None


def test_final_but_for_end_reads_the_judges_warnings():
    end = "run.t_end_bar = 30 ends the run before the scenario's default end t_bar = 90"
    dens = "the core densified (eps_c_max = 0.8 >= 0.95 eps_D = 0.77): the answer depends on E_t"
    short = ("I_t_avg is the mean over 3 period(s) of the oscillation of I_t, fewer than the 10 "
             "of §3.3")
    codes = {end: "t_end_before_default", dens: "core_densified", short: "I_t_avg_few_periods"}

    def summary(complete, *warnings, **extra):
        return {"complete": complete, "warnings": list(warnings),
                "warning_codes": [codes[w] for w in warnings], **extra}

    # the decision reads the codes (issue 25 item 5), never the text
    assert final_but_for_end(summary(True, dens))
    assert final_but_for_end(summary(False, end, dens))
    assert not final_but_for_end(summary(False, end, short))
    assert not final_but_for_end(summary(False, end, status="interrupted"))
    assert not final_but_for_end({"complete": False, "warnings": [end, dens]})  # no codes
    assert final_but_for_end({"complete": False, "warnings": ["reworded"],
                              "warning_codes": ["t_end_before_default"]})


def test_scheduler_address_gives_the_local_cluster_search(tmp_path):
    """A scheduler and a worker started here (threads, one process), the CLI given its address:
    the same designs, objectives and point keys as the LocalCluster path."""
    from dask.distributed import LocalCluster

    f = tmp_path / "tiny.toml"
    f.write_text('base = "G-III"\n[fixed]\n"sand.width" = 1e-3\n[variables]\n'
                 '"target.sigma_bar" = { low = 0.2, high = 1.0, scale = "log" }\n'
                 '[objective]\nminimize = "I_t_avg_over_I0"\n'
                 '[search]\nevaluations = 2\nseed = 3\nreferences = false\nstartup = 2\n')
    local = run_design(design_from_dict(TINY), tmp_path / "local", workers=1, progress=False)
    assert local["evaluated"] == 2
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                      host="127.0.0.1", dashboard_address=":0") as cluster:
        r = subprocess.run([sys.executable, "-m", "sandslug.cli", "design", str(f), "--out",
                            str(tmp_path / "sched"), "--scheduler", cluster.scheduler_address],
                           capture_output=True, text=True, env=env, timeout=300)
        ran_here = [k for k in cluster.scheduler.task_prefixes if "sandslug" in k]
    assert ran_here  # the points were this scheduler's tasks
    assert r.returncode == 0, r.stderr
    a, b = _csv(tmp_path / "local" / "designs.csv"), _csv(tmp_path / "sched" / "designs.csv")
    assert len(a) == len(b) == 2
    for x, y in zip(a, b):
        for c in ("target.sigma_bar", "I_t_avg_over_I0", "regime", "point", "status"):
            assert x[c] == y[c], c

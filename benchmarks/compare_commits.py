"""One benchmark at two commits, in alternating processes: the ratio HEAD / BASE of its rate.

    python benchmarks/compare_commits.py BASE HEAD [--bench fe] [--repeats 5] [--metric KEY]
                                         [-- ARGS...]   (ARGS: the benchmark's own options)

BASE and HEAD are anything ``git rev-parse`` reads (a commit, a branch, ``HEAD~3``) or ``.`` for
the working tree as it is (uncommitted edits included). Each commit's sources are exported with
``git archive`` into a temporary folder (the working tree: its tracked and untracked,
not-ignored files), and each process runs *that commit's own* ``benchmarks/<bench>.py --json``
with ``PYTHONPATH`` at its ``src``, under this interpreter. One warm-up run per side compiles its
numba cache (it lives in the temporary folder, so the two sides never share one); then the sides
alternate, B H H B B H …, so a change in the machine's load falls on both. Each side's rate is the
``--metric`` of the last stdout line (JSON; default per benchmark, see METRICS).

The last stdout line is JSON: both commits (full hashes), every rate, their min/median/max, the
ratio of the medians and the range of the ratios of neighbouring pairs (one B and one H run next
to each other), the load average before and after. It never asserts a speed. On a shared machine
read the range, not one number.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

# the rate each benchmark's JSON reports (work per second)
METRICS = {
    "fe": "element_steps_per_s",
    "fe_quad": "quad_element_steps_per_s",
    "coupled": "steps_per_s",
    "beam": "kernel_beam_element_steps_per_s",
    "lumped_map": "map_points_per_s",
}


def _fail(msg: str):
    print(f"error: {msg}", file=sys.stderr)
    raise SystemExit(2)


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def export(repo: Path, rev: str, dest: Path) -> str:
    """The sources of ``rev`` (or of the working tree, rev '.') into ``dest``; its name."""
    dest.mkdir(parents=True)
    if rev == ".":
        files = _git(repo, "ls-files", "-z", "--cached", "--others", "--exclude-standard")
        for rel in filter(None, files.split("\0")):
            src = repo / rel
            if src.is_file() and not src.is_symlink():
                out = dest / rel
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_bytes(src.read_bytes())
        return "working tree at " + _git(repo, "rev-parse", "HEAD")
    try:
        sha = _git(repo, "rev-parse", "--verify", rev + "^{commit}")
    except subprocess.CalledProcessError:
        _fail(f"{rev!r} is no commit of {repo} (a hash, branch, tag, or '.')")
    tar = subprocess.run(["git", "-C", str(repo), "archive", sha], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=tar, check=True)
    return sha


def run_once(root: Path, bench: str, metric: str, args: list[str]) -> float:
    env = dict(os.environ, PYTHONPATH=str(root / "src"))
    p = subprocess.run([sys.executable, str(root / "benchmarks" / f"{bench}.py"), "--json", *args],
                       cwd=root, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        _fail(f"{bench} at {root} failed (rc {p.returncode}); its stderr ends:\n{p.stderr[-2000:]}")
    return float(json.loads(p.stdout.strip().splitlines()[-1])[metric])


def _stats(xs: list[float]) -> dict:
    return {"min": min(xs), "median": statistics.median(xs), "max": max(xs)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base")
    ap.add_argument("head")
    ap.add_argument("--bench", default="fe", help="benchmarks/<bench>.py (default fe)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per side (default 5)")
    ap.add_argument("--metric", default=None, help="the JSON key to compare (default per bench)")
    argv = list(sys.argv[1:] if argv is None else argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    a.bench_args = argv[cut + 1:]  # after --: passed to the benchmark
    metric = a.metric or METRICS.get(a.bench)
    if metric is None:
        ap.error(f"--metric is needed for --bench {a.bench!r} (known: {', '.join(METRICS)})")
    if a.repeats < 1:
        ap.error(f"--repeats {a.repeats} must be >= 1")
    repo = Path(_git(Path.cwd(), "rev-parse", "--show-toplevel"))
    with tempfile.TemporaryDirectory(prefix="sandslug-compare-") as tmp:
        roots, names = {}, {}
        for side, rev in (("base", a.base), ("head", a.head)):
            roots[side] = Path(tmp) / side
            names[side] = export(repo, rev, roots[side])
        load0 = os.getloadavg()
        for side in ("base", "head"):  # compile each side's numba cache
            run_once(roots[side], a.bench, metric, a.bench_args)
        rates = {"base": [], "head": []}
        order = []
        for i in range(a.repeats):
            pair = ("base", "head") if i % 2 == 0 else ("head", "base")
            for side in pair:
                rates[side].append(run_once(roots[side], a.bench, metric, a.bench_args))
                print(f"{side} {rates[side][-1]:.4g}", file=sys.stderr, flush=True)
            order.append(pair)
        load1 = os.getloadavg()
    pair_ratios = [h / b for b, h in zip(rates["base"], rates["head"])]
    out = {
        "benchmark": a.bench,
        "metric": metric,
        "args": a.bench_args,
        "base": {"rev": a.base, "commit": names["base"], "rates": rates["base"],
                 **_stats(rates["base"])},
        "head": {"rev": a.head, "commit": names["head"], "rates": rates["head"],
                 **_stats(rates["head"])},
        "ratio_of_medians": statistics.median(rates["head"]) / statistics.median(rates["base"]),
        "pair_ratio": _stats(pair_ratios),
        "order": "alternating: " + " ".join(s[0].upper() for p in order for s in p),
        "loadavg_before": load0,
        "loadavg_after": load1,
        "cpus": os.cpu_count(),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

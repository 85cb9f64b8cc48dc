"""A design file: the base spec, the variables, the objective(s), the constraints, the search.

::

    base = "G-III"                  # a preset or a spec file (relative to the design file)
    [fixed]                         # optional: overrides of the base, by dotted name
    "sand.width" = 4e-3
    [variables]                     # numeric spec fields (low/high, optional log scale) or choices
    "target.sigma_bar" = { low = 0.03, high = 2.0, scale = "log" }
    "target.core_material" = { choices = ["cymat-500", "ss304-square-honeycomb"] }
    [objective]
    minimize = "I_t_avg_over_I0"    # a numeric summary.json key; a list gives a Pareto search
    # maximize = "..."              # (both may be given: the minimised come first)
    [constraints]                   # optional bounds on summary keys
    areal_mass = { max = 25.0 }
    regime = { allowed = ["III", "IV"] }
    [search]
    evaluations = 12                # coupled evaluations (screened designs do not count)
    seed = 0
    seeds = 1                       # packings per evaluation (sand.seed = base seed + 0, 1, …)
    end = "final"                   # "final": stop a run when its answer is final (see
                                    # :meth:`Design.run_end_bar`); "default": sandslug simulate's

Every evaluation's spec is the base, then ``[fixed]``, then the variables (one layer, so a plate's
dimensions replace the groups of a base given by groups), validated by :mod:`sandslug.spec`.
A bad name, bound or value is a one-line :class:`~sandslug.errors.SpecError`.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import SpecError
from ..seeds import seed_specs
from ..spec import RunSpec, SandSpec, Spec, load_preset, load_spec_file, read_toml, with_overrides
from .evaluate import KNOWN_KEYS

TOP_KEYS = ("base", "name", "fixed", "variables", "objective", "constraints", "search")
SEARCH_KEYS = {"evaluations": int, "seed": int, "seeds": int, "sampler": str, "startup": int,
               "screen": bool, "screen_tolerance": float, "references": bool,
               "max_screened": int, "population": int, "end": str}
SAMPLERS = ("tpe", "nsga2", "random")
ENDS = ("final", "default")
# periods of the structure's fundamental oscillation (its upper estimate T) after the load that
# a design's run goes on for with end = "final" (sandslug simulate's default end gives 12)
END_PERIODS = 0.5
REGIMES = ("I", "II", "III", "IV")


@dataclass(frozen=True)
class Variable:
    """One design variable: ``section.key`` with bounds (``kind`` float or int) or choices."""

    name: str  # "section.key", as written in the file
    section: str
    key: str
    kind: str  # "float", "int" or "choice"
    low: float | None = None
    high: float | None = None
    log: bool = False
    choices: tuple = ()

    def values_to_check(self) -> list:
        return list(self.choices) if self.kind == "choice" else [self.low, self.high]


@dataclass(frozen=True)
class Constraint:
    key: str
    min: float | None = None
    max: float | None = None
    allowed: tuple = ()  # regime only

    def violation(self, value) -> float:
        """≤ 0 where ``value`` satisfies the bound; > 0 (relative to the bound) where not; NaN
        where the value is missing."""
        if self.key == "regime":
            if not isinstance(value, str):
                return math.nan
            return 0.0 if value in self.allowed else 1.0
        if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
            return math.nan
        worst = -math.inf
        if self.max is not None:
            worst = max(worst, (value - self.max) / max(abs(self.max), 1e-300))
        if self.min is not None:
            worst = max(worst, (self.min - value) / max(abs(self.min), 1e-300))
        return worst

    def describe(self) -> str:
        if self.key == "regime":
            return f"regime in {{{', '.join(self.allowed)}}}"
        parts = []
        if self.min is not None:
            parts.append(f"{self.key} >= {self.min:g}")
        if self.max is not None:
            parts.append(f"{self.key} <= {self.max:g}")
        return " and ".join(parts)


@dataclass
class Search:
    evaluations: int = 12
    seed: int = 0
    seeds: int = 1
    sampler: str = "tpe"
    startup: int | None = None  # random designs before the sampler models; None: by budget
    screen: bool = True
    screen_tolerance: float = 0.1
    references: bool = True
    max_screened: int | None = None  # None: 20 × evaluations
    population: int | None = None  # NSGA-II; None: by budget
    end: str = "final"  # "final": the design end (Design.run_end_bar); "default": simulate's

    @property
    def n_startup(self) -> int:
        if self.startup is not None:
            return self.startup
        return max(3, min(10, self.evaluations // 3))

    @property
    def screened_cap(self) -> int:
        return self.max_screened if self.max_screened is not None else max(50,
                                                                           20 * self.evaluations)


@dataclass
class Design:
    """A validated design file."""

    name: str
    base: Spec
    fixed: dict[str, Any]
    variables: list[Variable]
    objectives: list[str]
    directions: list[str]  # "minimize" | "maximize", one per objective
    constraints: list[Constraint]
    search: Search
    source_text: str = ""
    raw: dict = field(default_factory=dict)

    # --- specs --------------------------------------------------------------------------
    def spec_for(self, params: dict[str, Any]) -> Spec:
        """The base with the variables' values (one layer), validated; named after them."""
        over: dict = {}
        for v in self.variables:
            if v.name in params:
                over.setdefault(v.section, {})[v.key] = params[v.name]
        sp = with_overrides(self.base, over) if over else self.base
        label = ",".join(f"{v.name}={_fmt(params[v.name])}" for v in self.variables
                         if v.name in params)
        return sp.model_copy(update={"name": f"{self.name}[{label}]"})

    def seed_specs(self, spec: Spec) -> list[Spec]:
        """The runs of one evaluation: the ``seeds`` packings (sand.seed = the spec's seed + 0,
        1, …; :func:`sandslug.seeds.seed_specs`, as in a sweep with ``seeds``), each ending at
        the design end (:meth:`run_end_bar`) with ``end = "final"``."""
        t_end_bar = self.run_end_bar(spec)
        if t_end_bar is not None:
            spec = spec.model_copy(update={"run": spec.run.model_copy(
                update={"t_end_bar": t_end_bar})})
        return seed_specs(spec, self.search.seeds)

    def run_end_bar(self, spec: Spec) -> float | None:
        """The design end t̄ of a coupled run of ``spec`` (None: simulate's default end is kept,
        for ``end = "default"``, a fixed ``run.t_end_bar``, a pulse load or a rigid target).

        ``sandslug simulate`` runs a structure to the load's end t_load (the lumped model's end
        of core compression or the slug's densification, with a margin) plus 12 periods of its
        fundamental oscillation, T an *upper* estimate (face sheet on its core as a mass on a
        spring, or 4 transits): enough for I_t^avg over 10 periods of any oscillation. A design's
        run stops at t_load + :data:`END_PERIODS` T instead (the default end less 11.5 of its
        periods). Where the answer is final by then (summary.json's judge: the load over, the
        core stopped, the structure not moving towards its support, I_t^avg on a plateau or over
        10 periods) it is the answer; where not, the run is made again to the default end
        (:func:`~.evaluate.run_evaluation`). The unattached plates of the worked example lift
        off the foundation soon after the load: I_t is constant from then on, and the runs to
        the default end spent 75–85 % of their steps on that plateau (docs/howto/design.md)."""
        if (self.search.end != "final" or spec.run.t_end_bar is not None
                or spec.run.load != "sand" or not spec.target.has_structure):
            return None
        sand = spec.sand
        default = spec.target.default_t_end(sand, "sand")
        T = spec.target.fundamental_period(sand, spec.target.transit_time(sand))
        t_end = default - (12.0 - END_PERIODS) * T  # = t_load + END_PERIODS T
        if not (t_end > 0.0) or t_end >= default:
            return None
        return float(f"{t_end / sand.time_unit:.6g}")

    def full_end(self, run_spec: Spec) -> Spec | None:
        """The run ``run_spec`` again to simulate's default end, where it ends at the design end
        (None where it does not)."""
        if self.search.end != "final" or run_spec.run.t_end_bar is None:
            return None
        full = run_spec.model_copy(update={"run": run_spec.run.model_copy(
            update={"t_end_bar": None})})
        return full if self.run_end_bar(full) == run_spec.run.t_end_bar else None

    def fingerprint(self) -> str:
        """A hash of everything that defines the search except its budget (``evaluations`` may
        grow on a re-run: the search goes on)."""
        raw = json.loads(json.dumps(self.raw, default=str))
        raw.get("search", {}).pop("evaluations", None)
        raw.get("search", {}).pop("max_screened", None)
        raw.pop("base", None)
        blob = json.dumps({"design": raw, "base": self.base.model_dump(exclude_none=True,
                                                                       exclude={"name", "base"})},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    @property
    def multi(self) -> bool:
        return len(self.objectives) > 1


def _fmt(v) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


# ---------------------------------------------------------------------------------------------
# loading
# ---------------------------------------------------------------------------------------------

def _sections(base: Spec) -> dict[str, dict]:
    """The fields of each section of ``base`` (the target's own kind)."""
    return {"sand": SandSpec.model_fields, "target": type(base.target).model_fields,
            "run": RunSpec.model_fields}


def _near(name, valid) -> str:
    m = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f"did you mean {m[0]!r}? " if m else ""


def resolve(name: str, base: Spec, what: str = "variable") -> tuple[str, str, Any]:
    """``"target.sigma_bar"`` → ("target", "sigma_bar", field info), checked against the
    base's sections (the target's kind); a bare key names the one section that has it."""
    secs = _sections(base)
    if not isinstance(name, str) or not name:
        raise SpecError(f"{what} name {name!r} must be a string section.key", what)
    if "." in name:
        sec, key = name.split(".", 1)
        if sec not in secs:
            raise SpecError(f"{what} {name!r}: unknown section {sec!r}; valid sections: sand, "
                            "target, run (write section.key, e.g. target.sigma_bar)", what)
    else:
        hits = [s for s, f in secs.items() if name in f]
        if len(hits) != 1:
            why = "is not a spec field" if not hits else "is ambiguous"
            raise SpecError(f"{what} {name!r} {why}; write section.key (sections: sand, target, "
                            "run), e.g. target.sigma_bar", what)
        sec, key = hits[0], name
    fields = secs[sec]
    if key not in fields or key in ("kind",):
        kind = f" of kind {base.target.kind!r}" if sec == "target" else ""
        valid = sorted(k for k in fields if k != "kind")
        raise SpecError(f"{what} {name!r}: [{sec}]{kind} has no key {key!r}; {_near(key, valid)}"
                        f"valid: {', '.join(valid)}", what)
    return sec, key, fields[key]


def _numeric_kind(info) -> str | None:
    ann = str(info.annotation)
    if "float" in ann:
        return "float"
    if "int" in ann and "bool" not in ann:
        return "int"
    return None


def _is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def parse_variable(name: str, table, base: Spec) -> Variable:
    sec, key, info = resolve(name, base)
    where = f"[variables].{name!r}"
    if not isinstance(table, dict):
        raise SpecError(f"{where} must be a table {{ low = …, high = … }} or {{ choices = [...] }}, "
                        f"got {table!r}", name)
    unknown = set(table) - {"low", "high", "scale", "choices"}
    if unknown:
        raise SpecError(f"{where}: unknown key(s) {sorted(unknown)}; valid: low, high, scale, "
                        "choices", name)
    dotted = f"{sec}.{key}"
    if "choices" in table:
        ch = table["choices"]
        if set(table) - {"choices"}:
            raise SpecError(f"{where}: give choices or low/high, not both", name)
        if not isinstance(ch, list) or not ch or len(set(map(str, ch))) != len(ch):
            raise SpecError(f"{where}: choices must be a non-empty list of distinct values", name)
        return Variable(dotted, sec, key, "choice", choices=tuple(ch))
    kind = _numeric_kind(info)
    if kind is None:
        raise SpecError(f"{where}: [{sec}].{key} is not numeric ({info.annotation}); give "
                        "choices = [...] for it", name)
    lo, hi = table.get("low"), table.get("high")
    if not (_is_num(lo) and _is_num(hi)):
        raise SpecError(f"{where}: low and high must be finite numbers, got low = {lo!r}, "
                        f"high = {hi!r}", name)
    if not lo < hi:
        raise SpecError(f"{where}: low = {lo!r} must be below high = {hi!r}", name)
    scale = table.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise SpecError(f"{where}: scale = {scale!r}; valid: linear, log", name)
    if scale == "log" and lo <= 0:
        raise SpecError(f"{where}: a log scale needs low > 0, got {lo!r}", name)
    if kind == "int":
        if lo != int(lo) or hi != int(hi):
            raise SpecError(f"{where}: [{sec}].{key} is an integer; low and high must be "
                            "integers", name)
        lo, hi = int(lo), int(hi)
    else:
        lo, hi = float(lo), float(hi)
    return Variable(dotted, sec, key, kind, lo, hi, scale == "log")


def _parse_objectives(tbl) -> tuple[list[str], list[str]]:
    if not isinstance(tbl, dict) or not tbl:
        raise SpecError("[objective] is required: minimize = \"KEY\" (or a list of keys; "
                        "maximize = … too)", "objective")
    unknown = set(tbl) - {"minimize", "maximize"}
    if unknown:
        raise SpecError(f"[objective]: unknown key(s) {sorted(unknown)}; valid: minimize, "
                        "maximize", "objective")
    keys, dirs = [], []
    for direction in ("minimize", "maximize"):
        v = tbl.get(direction)
        if v is None:
            continue
        items = v if isinstance(v, list) else [v]
        for k in items:
            if not isinstance(k, str) or k not in KNOWN_KEYS:
                raise SpecError(f"[objective].{direction} = {k!r} is not a numeric summary.json "
                                f"key; {_near(str(k), KNOWN_KEYS)}valid: "
                                f"{', '.join(KNOWN_KEYS)}", "objective")
            if k in keys:
                raise SpecError(f"[objective]: {k!r} is given twice", "objective")
            keys.append(k)
            dirs.append(direction)
    if not keys:
        raise SpecError("[objective] names no key", "objective")
    return keys, dirs


def _parse_constraints(tbl) -> list[Constraint]:
    out = []
    if not isinstance(tbl, dict):
        raise SpecError("[constraints] must be a table of KEY = { min = …, max = … }",
                        "constraints")
    for k, b in tbl.items():
        where = f"[constraints].{k}"
        if k == "regime":
            al = b.get("allowed") if isinstance(b, dict) else None
            if (not isinstance(b, dict) or set(b) != {"allowed"} or not isinstance(al, list)
                    or not al or any(r not in REGIMES for r in al)):
                raise SpecError(f"{where} must be {{ allowed = [...] }}, a list of I, II, III, IV",
                                k)
            out.append(Constraint(k, allowed=tuple(al)))
            continue
        if k not in KNOWN_KEYS:
            raise SpecError(f"{where}: {k!r} is not a numeric summary.json key; "
                            f"{_near(k, KNOWN_KEYS)}valid: regime, {', '.join(KNOWN_KEYS)}", k)
        if not isinstance(b, dict) or not b or set(b) - {"min", "max"}:
            raise SpecError(f"{where} must be a table {{ min = …, max = … }} (either or both)", k)
        lo, hi = b.get("min"), b.get("max")
        for name, v in (("min", lo), ("max", hi)):
            if v is not None and not _is_num(v):
                raise SpecError(f"{where}.{name} = {v!r} must be a finite number", k)
        if lo is not None and hi is not None and lo > hi:
            raise SpecError(f"{where}: min = {lo!r} is above max = {hi!r}", k)
        out.append(Constraint(k, None if lo is None else float(lo),
                              None if hi is None else float(hi)))
    return out


def _parse_search(tbl) -> Search:
    if not isinstance(tbl, dict):
        raise SpecError("[search] must be a table", "search")
    unknown = set(tbl) - set(SEARCH_KEYS)
    if unknown:
        raise SpecError(f"[search]: unknown key(s) {sorted(unknown)}; valid: "
                        f"{', '.join(SEARCH_KEYS)}", "search")
    kw = {}
    for k, v in tbl.items():
        typ = SEARCH_KEYS[k]
        ok = (isinstance(v, bool) if typ is bool else
              isinstance(v, str) if typ is str else
              (_is_num(v) and (typ is float or v == int(v))))
        if not ok:
            raise SpecError(f"[search].{k} = {v!r} must be {typ.__name__}", k)
        kw[k] = typ(v)
    s = Search(**kw)
    if s.evaluations < 1:
        raise SpecError(f"[search].evaluations = {s.evaluations} must be >= 1", "evaluations")
    if s.seeds < 1:
        raise SpecError(f"[search].seeds = {s.seeds} must be >= 1", "seeds")
    if s.sampler not in SAMPLERS:
        raise SpecError(f"[search].sampler = {s.sampler!r}; valid: {', '.join(SAMPLERS)}",
                        "sampler")
    if s.end not in ENDS:
        raise SpecError(f"[search].end = {s.end!r}; valid: {', '.join(ENDS)}", "end")
    if s.screen_tolerance < 0:
        raise SpecError(f"[search].screen_tolerance = {s.screen_tolerance} must be >= 0",
                        "screen_tolerance")
    for k in ("startup", "max_screened", "population"):
        v = getattr(s, k)
        if v is not None and v < (2 if k == "population" else 0):
            raise SpecError(f"[search].{k} = {v} is too small", k)
    return s


def _fixed_overrides(tbl, base: Spec) -> dict:
    if not isinstance(tbl, dict):
        raise SpecError("[fixed] must be a table of \"section.key\" = value", "fixed")
    over: dict = {}
    for name, v in tbl.items():
        if isinstance(v, dict):  # a [fixed.sand] sub-table
            for k2, v2 in v.items():
                sec, key, _ = resolve(f"{name}.{k2}", base, "fixed key")
                over.setdefault(sec, {})[key] = v2
            continue
        sec, key, _ = resolve(name, base, "fixed key")
        over.setdefault(sec, {})[key] = v
    return over


def design_from_dict(data: dict, where: Path | None = None, text: str = "") -> Design:
    """Validate a design dict (``where``: the file it came from, for a relative base)."""
    src = str(where) if where else "design"
    unknown = set(data) - set(TOP_KEYS)
    if unknown:
        raise SpecError(f"{src}: unknown top-level key(s) {sorted(unknown)}; valid: "
                        f"{', '.join(TOP_KEYS)}")
    base = data.get("base")
    if not isinstance(base, str):
        raise SpecError(f"{src}: base must name a preset or a spec file", "base")
    if base.endswith(".toml"):
        bp = (where.parent / base) if where else Path(base)
        sp = load_spec_file(bp)
    else:
        sp = load_preset(base)
    fixed = _fixed_overrides(data.get("fixed", {}), sp)
    if fixed:
        sp = with_overrides(sp, fixed)
    name = data.get("name", sp.name)
    sp = sp.model_copy(update={"name": name})
    vtab = data.get("variables")
    if not isinstance(vtab, dict) or not vtab:
        raise SpecError(f"{src}: [variables] must name at least one spec field", "variables")
    variables = [parse_variable(k, v, sp) for k, v in vtab.items()]
    names = [v.name for v in variables]
    if len(set(names)) != len(names):
        raise SpecError(f"{src}: a variable is given twice ({', '.join(names)})", "variables")
    objectives, directions = _parse_objectives(data.get("objective"))
    d = Design(name, sp, fixed, variables, objectives, directions,
               _parse_constraints(data.get("constraints", {})),
               _parse_search(data.get("search", {})), text, data)
    _check_bounds(d)
    return d


def _check_bounds(d: Design) -> None:
    """Each variable at each of its bounds (or choices), the others at the base, must give a
    valid spec: a bad bound is a one-line error naming the variable."""
    for v in d.variables:
        for x in v.values_to_check():
            try:
                with warnings.catch_warnings():  # a variable alone may draw a warning the
                    warnings.simplefilter("ignore")  # others' values lift (e.g. no core yet)
                    d.spec_for({v.name: x})
            except SpecError as err:
                raise SpecError(f"[variables].{v.name!r} = {x!r}: {err}", v.name) from None


def load_design(path: str | Path) -> Design:
    p = Path(path)
    data = read_toml(p, "design")
    return design_from_dict(data, p, p.read_text())

"""The layers of docs/architecture.md, read from the source (ast): no import circle, engines
import nothing above them, no source file over 600 lines, no numba kernel over 16 parameters."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "src" / "sandslug"
ENGINES = ("sandslug.dem", "sandslug.fe")
ENGINE_MAY_IMPORT = ("sandslug.dem", "sandslug.fe", "sandslug.errors", "sandslug.params",
                     "sandslug.result")
KERNEL_DECORATORS = {"njit", "jit", "generated_jit", "vectorize", "guvectorize"}


def _modname(p: Path) -> str:
    parts = list(p.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules():
    return {_modname(p): p for p in ROOT.rglob("*.py")}


def _imports(name: str, p: Path, mods) -> set:
    tree = ast.parse(p.read_text())
    pkg = name if p.name == "__init__.py" else name.rsplit(".", 1)[0]
    deps = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            deps.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            deps.add(base)
            deps.update(f"{base}.{a.name}" for a in node.names)
    return {d for d in deps if d in mods and d != name}


def _graph():
    mods = _modules()
    return {n: _imports(n, p, mods) for n, p in mods.items()}


def _cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            # a package's __init__ importing its own submodules is not a circle
            if w.startswith(v + "."):
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    assert _cycles(_graph()) == []


def test_cycle_finder_finds_a_circle():
    # the check can fail: a two-module circle is reported
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]


def _within(name, packages):
    return any(name == p or name.startswith(p + ".") for p in packages)


def test_engines_import_nothing_above_them():
    bad = [(n, d) for n, deps in _graph().items() if _within(n, ENGINES)
           for d in deps if not _within(d, ENGINE_MAY_IMPORT)]
    assert bad == []


@pytest.mark.parametrize("path", sorted(ROOT.rglob("*.py")), ids=lambda p: p.name)
def test_source_files_stay_small_and_kernels_narrow(path):
    src = path.read_text()
    assert src.count("\n") + 1 <= 600, f"{path} has more than 600 lines"
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.FunctionDef):
            for d in node.decorator_list:
                f = d.func if isinstance(d, ast.Call) else d
                if ast.unparse(f).split(".")[-1] in KERNEL_DECORATORS:
                    a = node.args
                    n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
                    assert n <= 16, f"kernel {path.name}:{node.name} takes {n} parameters"


# --- the layers of docs/architecture.md: no import goes back up ----------------------------------

DOC = ROOT.parents[1] / "docs" / "architecture.md"
NAME = re.compile(r"^[A-Za-z_][\w]*(\.py|/)$")


def _doc_layers(text: str) -> list[set]:
    """The layers of docs/architecture.md's diagram, top (cli) first: each row of the block under
    "## The layers" that starts one space in names its modules (``x.py``, packages ``x/``)
    before its description (two or more spaces on); rows indented further are a package's parts,
    ``───`` rows separate groups. A module may import from its own row and the rows below."""
    block = text.split("## The layers", 1)[1].split("```", 2)[1]
    layers = []
    for line in block.splitlines():
        if not line.strip() or "─" in line or not line.startswith(" ") or line.startswith("  "):
            continue
        names = re.split(r"\s{2,}", line.strip(), maxsplit=1)[0].split()
        if names and all(NAME.match(n) for n in names):
            layers.append({n.removesuffix(".py").removesuffix("/") for n in names})
    return layers


def _top(name: str) -> str | None:
    """The package-level part of a module name (``sandslug.fe.solver`` → ``fe``); None: the
    package ``sandslug`` itself (its __init__ sets up numba's cache, below everything)."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else None


def _back_edges(graph: dict, layers: list[set]) -> list[tuple[str, str]]:
    """The imports (module, imported) whose imported module lies in a layer above the module's."""
    level = {m: i for i, row in enumerate(layers) for m in row}
    out = []
    for n, deps in graph.items():
        a = _top(n)
        for d in deps:
            b = _top(d)
            if a is not None and b is not None and a != b and level[b] < level[a]:
                out.append((n, d))
    return sorted(out)


def test_every_module_has_one_layer_in_the_docs():
    layers = _doc_layers(DOC.read_text())
    listed = [m for row in layers for m in row]
    assert len(listed) == len(set(listed)), "a module is in two layers of docs/architecture.md"
    tops = {_top(n) for n in _modules()} - {None}
    assert tops - set(listed) == set(), "add these to the layers of docs/architecture.md"
    assert set(listed) - tops == set(), "docs/architecture.md lists modules that do not exist"


def test_no_import_goes_back_up_a_layer():
    assert _back_edges(_graph(), _doc_layers(DOC.read_text())) == []


def test_back_edge_finder_finds_one():
    # the check can fail: an import from a lower layer into a higher one is reported
    doc = "## The layers\n```\n cli.py   the top\n ─────\n spec.py checks.py   schema\n" \
          "   inner.py   a part\n fe/   engines: arrays.py\n```\n"
    layers = _doc_layers(doc)
    assert layers == [{"cli"}, {"spec", "checks"}, {"fe"}]
    graph = {"sandslug.fe.solver": {"sandslug.spec"}, "sandslug.spec": {"sandslug.checks"},
             "sandslug.cli": {"sandslug.fe.solver"}}
    assert _back_edges(graph, layers) == [("sandslug.fe.solver", "sandslug.spec")]


# --- everything a target knows lives in its module (sandslug/targets/) --------------------------

def _target_names():
    """(the registered kinds, the names of the target classes, every attribute a target has)."""
    from pydantic import BaseModel

    from sandslug import targets as T

    classes = set(T.TARGETS.values()) | {T.Target, T.StructureTarget}
    attrs = set()
    for cls in classes:
        attrs |= set(cls.model_fields) | {a for a in dir(cls) if not a.startswith("_")}
    attrs -= set(dir(BaseModel))
    return set(T.KINDS), {c.__name__ for c in classes}, attrs


def _kind_probes(src: str, kinds: set, classes: set, attrs: set) -> list[str]:
    """The places in ``src`` that ask which kind a target is: a comparison with a kind's name
    (``t.kind == "plate"``, ``kind in ("beam", …)``), a subscript by one (``TARGETS["plate"]``),
    ``getattr``/``hasattr`` of an attribute a target has (a probe for a kind's field or method),
    ``isinstance``/``issubclass`` against a target class."""
    def names_kind(node):
        if isinstance(node, ast.Constant):
            return node.value in kinds if isinstance(node.value, str) else False
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            return any(names_kind(e) for e in node.elts)
        return False

    found = []
    for node in ast.walk(ast.parse(src)):
        where = f"line {getattr(node, 'lineno', '?')}: "
        if isinstance(node, ast.Compare) and any(map(names_kind, [node.left, *node.comparators])):
            found.append(where + ast.unparse(node))
        elif isinstance(node, ast.Subscript) and names_kind(node.slice):
            found.append(where + ast.unparse(node))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            f, a = node.func.id, node.args
            if (f in ("getattr", "hasattr") and len(a) >= 2 and isinstance(a[1], ast.Constant)
                    and a[1].value in attrs):
                found.append(where + ast.unparse(node))
            elif (f in ("isinstance", "issubclass") and len(a) == 2
                  and any(isinstance(n, ast.Name) and n.id in classes or
                          isinstance(n, ast.Attribute) and n.attr in classes
                          for n in ast.walk(a[1]))):
                found.append(where + ast.unparse(node))
    return found


def test_no_kind_probes_outside_the_targets_registry():
    kinds, classes, attrs = _target_names()
    found = {}
    for p in sorted(ROOT.rglob("*.py")):
        if _within(_modname(p), ("sandslug.targets",)):
            continue
        hits = _kind_probes(p.read_text(), kinds, classes, attrs)
        if hits:
            found[str(p.relative_to(ROOT))] = hits
    assert found == {}, "ask the target (a method of its kind in sandslug/targets/), not its kind"


def test_kind_probe_scan_finds_a_planted_probe():
    # the scan can fail: each kind of probe, planted, is found; a design variable's kind is not
    kinds, classes, attrs = _target_names()
    src = ("if spec.target.kind == 'plate':\n    pass\n"
           "v = getattr(target, 'sandwich', False)\n"
           "ok = isinstance(t, T.StructureTarget) or t.kind in ('beam', 'block')\n"
           "cls = TARGETS['beam']\n"
           "choice = var.kind == 'choice' and getattr(err, 'history', None)\n")
    hits = _kind_probes(src, kinds, classes, attrs)
    assert sorted(int(h.split()[1].rstrip(":")) for h in hits) == [1, 3, 4, 4, 5]

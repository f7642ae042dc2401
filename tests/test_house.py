"""The house: no import circle inside swimoc, no module over ~500 lines, no swimmer-name branches outside the registry."""

import ast
import functools
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "swimoc"
MAX_LINES = 500
#: Modules over the limit, left to their owners (none left: spectral.py was split by the solvers' helper).
KNOWN_LARGE: set[str] = set()
#: Circles owned by other work in progress, left to their owners (each a pair of modules; the edge a -> b is cut):
#: none left (the optimize command imports swimoc.cli_common, not swimoc.cli).
KNOWN_CYCLES: set[tuple[str, str]] = set()
#: Layers that sit below presentation: none of their modules imports these packages.
BELOW_PRESENTATION = {"swimoc.ocp": ("swimoc.plotting", "swimoc.products")}
#: Packages still branching on swimmer names (none left: optimal control reads the registry).
KNOWN_BRANCH_DIRS: tuple[str, ...] = ()
KNOWN_BRANCHES: set[str] = set()


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _resolve(target: str, modules: dict[str, Path]) -> str | None:
    while target and target not in modules:
        target = target.rpartition(".")[0]
    return target or None


def import_graph() -> dict[str, set[str]]:
    """Explicit imports between swimoc modules (module-level and inside functions alike); a fresh copy."""
    return {m: set(deps) for m, deps in _import_graph().items()}


@functools.lru_cache(maxsize=1)
def _import_graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = name if is_pkg else name.rpartition(".")[0]
                    for _ in range(node.level - 1):
                        pkg = pkg.rpartition(".")[0]
                    base = f"{pkg}.{base}" if base else pkg
                targets = [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                if t.split(".")[0] == "swimoc":
                    dep = _resolve(t, modules)
                    if dep and dep != name:
                        graph[name].add(dep)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a list of modules, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_cycle_finder_finds_a_planted_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_import_graph_sees_known_edges():
    g = import_graph()
    assert "swimoc.registry" in g["swimoc.physics.base"]
    assert "swimoc.atlas.point" in g["swimoc.atlas.optimal"]


def strongly_connected(graph: dict[str, set[str]]) -> list[set[str]]:
    """The import circles: strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_inside_swimoc():
    # package __init__ modules re-export their children; an edge *into* a package from its own child is
    # the implicit parent import, not a circle of concepts, so children -> own package are ignored
    g = {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in import_graph().items()}
    for a, b in KNOWN_CYCLES:  # cut each known circle at one edge, then look for any other
        g.get(a, set()).discard(b)
    circles = strongly_connected(g)
    assert find_cycle({"a": {"b"}, "b": {"a"}}) and strongly_connected({"a": {"b"}, "b": {"a"}}) == [{"a", "b"}]
    assert not circles, [sorted(c) for c in circles]


def test_the_optimiser_sits_below_the_products_layer():
    g = import_graph()
    for low, above in BELOW_PRESENTATION.items():
        bad = sorted(f"{m} -> {d}" for m, deps in g.items() if m == low or m.startswith(low + ".")
                     for d in deps if any(d == a or d.startswith(a + ".") for a in above))
        assert not bad, bad
    assert "swimoc.products.store" in g["swimoc.products.ocp_report"]  # the checker sees these edges


@pytest.mark.parametrize("path", sorted(ROOT.rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_module_size(path):
    n = len(path.read_text().splitlines())
    if str(path.relative_to(ROOT)) in KNOWN_LARGE:
        pytest.skip(f"{path.relative_to(ROOT)}: {n} lines, left to its owner")
    assert n <= MAX_LINES, f"{path.relative_to(ROOT)} has {n} lines (> {MAX_LINES}): split it by concept"


def test_no_swimmer_name_branches_outside_the_registry():
    pat = re.compile(r'[!=]= "(external|internal)"')
    files = [p for p in ROOT.rglob("*.py") if str(p.relative_to(ROOT)) not in KNOWN_BRANCHES
             and not any(str(p.relative_to(ROOT)).startswith(d + "/") for d in KNOWN_BRANCH_DIRS)]
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in files
            for i, line in enumerate(p.read_text().splitlines(), 1) if pat.search(line)]
    assert not hits, hits


def test_names_moved_to_break_circles_stay_importable_where_they_were():
    """Breaking the circles moved code down a layer; the old import paths still give the same objects."""
    import swimoc.cli
    import swimoc.cli_common
    import swimoc.planning.plan
    import swimoc.planning.result
    import swimoc.quantities
    import swimoc.solvers.collocation
    import swimoc.solvers.orbit_collocation
    import swimoc.units

    for n in ("parse_quantity", "si_arguments", "unit_registry", "QUANTITY_KEYS", "NUMBER_KEYS"):
        assert getattr(swimoc.units, n) is getattr(swimoc.quantities, n)
    for n in ("CLIError", "one_line", "ArgumentParser", "add_swimmer_file_arg", "swimmer_from_args", "report_error"):
        assert getattr(swimoc.cli, n) is getattr(swimoc.cli_common, n)
    assert swimoc.solvers.orbit_collocation.dae_callables is swimoc.solvers.collocation.dae_callables
    plan_module = sys.modules["swimoc.planning.plan"]  # the attribute swimoc.planning.plan is the function plan()
    for n in ("Plan", "Run", "problem_statement"):
        assert getattr(plan_module, n) is getattr(swimoc.planning.result, n)


#: Scripts in problems/ that are not products: the runner that calls every other script.
RUNNERS = {"regenerate_all.py"}


@pytest.mark.parametrize("path", sorted((ROOT.parent / "problems").glob("*.py")), ids=lambda p: p.name)
def test_every_problem_script_runs_on_the_one_framework(path):
    """Each script opens with a docstring and defines ``SCRIPT``, a ProblemScript (or ocp_script), at module level."""
    tree = ast.parse(path.read_text())
    assert ast.get_docstring(tree), f"{path.name} opens without a docstring"
    if path.name in RUNNERS:
        return
    calls = {node.value.func.id if isinstance(node.value.func, ast.Name) else node.value.func.attr
             for node in tree.body if isinstance(node, ast.Assign) and isinstance(node.value, ast.Call)
             and any(isinstance(t, ast.Name) and t.id == "SCRIPT" for t in node.targets)}
    assert calls & {"ProblemScript", "ocp_script"}, f"{path.name}: no module-level SCRIPT = ProblemScript(...)"

"""The house rules, read from the source with ``ast`` (nothing is imported).

- Only the adapter ``src/exleaf/exudyn/`` imports exudyn.
- No import cycles between the modules of ``src/exleaf``, function-level imports included. A
  package ``__init__`` that re-exports its children is not a cycle with them; an import of the
  package from outside counts as an import of the children it re-exports.
- Exactly one function named ``nrmse``.
- Every study script at most 200 lines, ``results/README.md`` at most 400 lines.

Each failure lists its offenders one a line, with file and line number.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
PACKAGE = "exleaf"
ADAPTER = f"{PACKAGE}.exudyn"
MAX_STUDY_LINES = 200
MAX_FRONT_PAGE_LINES = 400


@dataclass(frozen=True)
class Import:
    """One import statement's target: ``module`` imports ``target`` at ``where`` (file:line)."""

    module: str
    target: str
    where: str


@dataclass(frozen=True)
class Source:
    path: Path
    tree: ast.Module
    shown: str  # the path as messages show it

    @property
    def is_package(self) -> bool:
        return self.path.name == "__init__.py"


def parse_sources(src: Path, shown_from: Path) -> dict[str, Source]:
    """``{module name: Source}`` of every module of the package under ``src``."""
    sources = {}
    for path in sorted((src / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        sources[name] = Source(path, tree, str(path.relative_to(shown_from)))
    return sources


def _is_type_checking_block(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")
    )


def _import_nodes(tree: ast.AST):
    """Every import statement in ``tree``, at any depth, except under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif not _is_type_checking_block(node):
            stack.extend(ast.iter_child_nodes(node))


def imports(sources: dict[str, Source]) -> list[Import]:
    """Every import of every module, relative imports resolved to absolute names.

    ``from pkg import name`` targets the submodule ``pkg.name`` when there is one, else ``pkg``.
    Imports by computed name (``importlib.import_module``) cannot be read and are not counted.
    """
    found = []
    for module, source in sources.items():
        for node in sorted(_import_nodes(source.tree), key=lambda n: (n.lineno, n.col_offset)):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                base = node.module or ""
                if node.level:
                    parts = module.split(".")
                    parts = parts[: len(parts) - node.level + source.is_package]
                    base = ".".join(parts + ([node.module] if node.module else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in sources else base for a in node.names]
            found += [Import(module, t, f"{source.shown}:{node.lineno}") for t in dict.fromkeys(targets)]
    return found


def _inside(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def _known(target: str, sources) -> str | None:
    """The package module that an import of ``target`` runs (its longest known prefix)."""
    parts = target.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in sources:
            return ".".join(parts[:n])
    return None


def import_graph(sources: dict[str, Source]) -> dict[str, dict[str, Import]]:
    """``{module: {module it makes Python run: the import statement}}`` within the package.

    A package's imports of its own children are re-exports, not edges. Importing a module from
    outside a package runs the package's ``__init__`` first, so it counts as importing the
    children that ``__init__`` imports, and theirs.
    """
    edges: dict[str, dict[str, Import]] = {m: {} for m in sources}
    children: dict[str, set[str]] = {m: set() for m in sources}
    for imp in imports(sources):
        target = _known(imp.target, sources)
        if target is None or target == imp.module:
            continue
        if sources[imp.module].is_package and _inside(target, imp.module):
            children[imp.module].add(target)
        else:
            edges[imp.module].setdefault(target, imp)

    def re_exported(package: str) -> set[str]:
        found, todo = set(), [package]
        while todo:
            for child in children[todo.pop()] - found:
                found.add(child)
                todo.append(child)
        return found

    graph = {}
    for module, direct in edges.items():
        graph[module] = dict(direct)
        for target, imp in direct.items():
            parts = target.split(".")
            packages = [".".join(parts[:n]) for n in range(1, len(parts) + 1)]
            for package in packages:
                if package in sources and not _inside(module, package):
                    for child in re_exported(package) - {module}:
                        graph[module].setdefault(child, imp)
    return graph


def cycles(graph: dict[str, dict[str, Import]]) -> list[list[str]]:
    """One shortest cycle per strongly connected component of more than one module."""
    index, low, on_stack, stack, components = {}, {}, set(), [], []

    def visit(v):  # Tarjan's algorithm; the package is small enough to recurse
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_shortest_cycle(graph, component[0], set(component)) for component in sorted(components)]


def _shortest_cycle(graph, start: str, members: set[str]) -> list[str]:
    """Breadth-first from ``start`` back to it, inside ``members``."""
    paths, frontier = {start: [start]}, [start]
    while frontier:
        reached = []
        for v in frontier:
            for w in sorted(graph[v]):
                if w == start:
                    return paths[v] + [start]
                if w in members and w not in paths:
                    paths[w] = paths[v] + [w]
                    reached.append(w)
        frontier = reached
    raise AssertionError(f"{start} is in no cycle")  # unreachable for a component


def exudyn_outside_adapter(sources: dict[str, Source]) -> list[str]:
    return [
        f"{imp.module} imports {imp.target} at {imp.where}"
        for imp in imports(sources)
        if imp.target.split(".")[0] == "exudyn" and not _inside(imp.module, ADAPTER)
    ]


def nrmse_definitions(sources: dict[str, Source]) -> list[str]:
    return [
        f"{module}.nrmse at {source.shown}:{node.lineno}"
        for module, source in sources.items()
        for node in ast.walk(source.tree)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == "nrmse"
    ]


def long_files(paths, limit: int) -> list[str]:
    counts = ((p, len(p.read_text(encoding="utf-8").splitlines())) for p in paths)
    return [f"{p.relative_to(ROOT)}: {n} lines" for p, n in counts if n > limit]


def _fail_if(offenders: list[str], what: str):
    if offenders:
        pytest.fail(f"{what} ({len(offenders)}):\n  " + "\n  ".join(offenders), pytrace=False)


@pytest.fixture(scope="module")
def sources():
    return parse_sources(SRC, ROOT)


def test_only_the_adapter_imports_exudyn(sources):
    _fail_if(exudyn_outside_adapter(sources), f"exudyn imported outside {ADAPTER}")


def test_no_import_cycles(sources):
    graph = import_graph(sources)
    offenders = [" -> ".join(f"{a} ({graph[a][b].where})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}" for cycle in cycles(graph)]
    _fail_if(offenders, "import cycles")


def test_one_nrmse(sources):
    found = nrmse_definitions(sources)
    assert found, "no function named nrmse in src/exleaf"
    _fail_if(found if len(found) > 1 else [], "more than one function named nrmse")


def test_studies_are_short():
    _fail_if(long_files(sorted((ROOT / "studies").glob("*.py")), MAX_STUDY_LINES), f"studies over {MAX_STUDY_LINES} lines")


def test_results_front_page_is_short():
    page = ROOT / "results" / "README.md"
    assert page.is_file(), "results/README.md is missing (exleaf studies writes it)"
    _fail_if(long_files([page], MAX_FRONT_PAGE_LINES), f"front page over {MAX_FRONT_PAGE_LINES} lines")


# ----------------------------------------------------------------- the checks can fail


def test_the_checks_see_function_level_imports_and_spare_re_exports(tmp_path):
    files = {
        "__init__.py": "",
        "laws/__init__.py": "from .epls import EPLS\nfrom . import network\n",
        "laws/epls.py": "from . import base\nfrom exleaf.laws import base as b\nfrom exleaf.laws import EPLS\n",
        "laws/base.py": "import numpy\n",
        "laws/network.py": "def register():\n    from ..models import LOADERS\n",
        "models.py": "from .laws.base import ForceLaw\n",
        "params.py": "def f():\n    from .geometry import g\n",
        "geometry.py": "from exleaf.params import P\n",
        "bench.py": "def run():\n    import exudyn.solver\n",
        "exudyn/__init__.py": "",
        "exudyn/rig.py": "import exudyn as exu\nfrom exudyn import itemInterface\n",
    }
    for name, text in files.items():
        (tmp_path / PACKAGE / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / PACKAGE / name).write_text(text)
    sources = parse_sources(tmp_path, tmp_path)
    assert exudyn_outside_adapter(sources) == ["exleaf.bench imports exudyn.solver at exleaf/bench.py:2"]
    graph = import_graph(sources)
    # models imports laws.base, which runs laws/__init__, which imports laws.network
    assert cycles(graph) == [["exleaf.geometry", "exleaf.params", "exleaf.geometry"], ["exleaf.laws.network", "exleaf.models", "exleaf.laws.network"]]
    assert graph["exleaf.models"]["exleaf.laws.network"].where == "exleaf/models.py:1"
    assert graph["exleaf.laws.network"]["exleaf.models"].where == "exleaf/laws/network.py:2"

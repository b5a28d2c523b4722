"""No import circles in dotloc: none between its packages, none between the modules of one.

Every module under ``src/dotloc`` is parsed with :mod:`ast` (nothing is imported). Each import
statement anywhere in a module (at the top, inside a function, under ``if TYPE_CHECKING:``) is
an edge to the dotloc module it names: ``from dotloc.a import b`` names ``dotloc.a.b`` when that
is a module, else ``dotloc.a``; relative imports are resolved. Three graphs are checked:

- modules: every module (a package is its ``__init__.py``);
- packages: ``dotloc.<name>``, the first level below ``dotloc`` (a top-level module such as
  ``dotloc.errors`` is its own node), an edge for every module edge between two of them;
- sub-packages: every folder with an ``__init__.py`` below ``dotloc`` (``dotloc.data`` and
  ``dotloc.data.synthetic`` are two nodes; a top-level module is its own, as above).

A cycle in any of them fails with the cycle printed, one ``importer -> imported`` edge per line
with the line number of an import behind it.

**Lazy forwards** are the one kind of import that is not an edge: an import inside a module's
top-level ``def __getattr__(name)`` (PEP 562) runs when a name of the module is first asked
for, never when the module is imported. dotloc uses them for names that moved up a layer (the
evaluation task's old paths under ``dotloc.evaluation`` forward to ``dotloc.eval``) and for
names that are slow to import. :func:`test_lazy_forwards_are_only_in_getattr` keeps them there:
a function-level import anywhere else is an ordinary edge.
"""

from __future__ import annotations

import ast
import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
ROOT = "dotloc"
FORWARD = "__getattr__"


@dataclass(frozen=True)
class Import:
    """One import of a dotloc module: who imports what, where, and whether it is a forward."""

    importer: str
    imported: str
    line: int
    forward: bool


def module_files(src: Path = SRC) -> dict[str, Path]:
    """Dotted module name -> file of every module of the ``dotloc`` package under ``src``."""
    out: dict[str, Path] = {}
    for path in sorted((src / ROOT).rglob("*.py")):
        parts = path.relative_to(src).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _base(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The module a ``from ... import`` names, relative imports resolved."""
    if not node.level:
        return node.module or ""
    package = module if is_package else module.rpartition(".")[0]
    for _ in range(node.level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{node.module}" if node.module else package


def _walk(node: ast.AST, in_forward: bool) -> Iterator[tuple[ast.AST, bool]]:
    """Every node below ``node``, with whether it lies in a top-level ``__getattr__``."""
    for child in ast.iter_child_nodes(node):
        forward = in_forward or (
            isinstance(node, ast.Module)
            and isinstance(child, ast.FunctionDef)
            and child.name == FORWARD
        )
        yield child, forward
        yield from _walk(child, forward)


def imports_of(module: str, path: Path, modules: dict[str, Path]) -> list[Import]:
    """The dotloc imports of one module file."""
    is_package = path.name == "__init__.py"
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found: list[Import] = []
    for node, forward in _walk(tree, False):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _base(module, is_package, node)
            names = [
                f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                for alias in node.names
            ]
        else:
            continue
        for name in names:
            if name == ROOT or name.startswith(ROOT + "."):
                found.append(Import(module, name, node.lineno, forward))
    return found


def all_imports(src: Path = SRC) -> list[Import]:
    """Every dotloc import of every dotloc module under ``src``."""
    modules = module_files(src)
    return [i for name, path in modules.items() for i in imports_of(name, path, modules)]


def package_of(module: str) -> str:
    """``dotloc.<name>``: the first level below dotloc (a top-level module is its own)."""
    return ".".join(module.split(".")[:2])


def subpackage_of(module: str, modules: dict[str, Path]) -> str:
    """The innermost package (folder with an ``__init__.py``) that holds ``module`` below
    ``dotloc``; a top-level module is its own node, as in :func:`package_of`."""
    parent = module.rpartition(".")[0]
    if parent == ROOT or (module in modules and modules[module].name == "__init__.py"):
        return module
    return parent


Graph = dict[str, dict[str, Import]]


def graph(imports: list[Import], node_of=lambda name: name) -> Graph:
    """importer node -> imported node -> one import behind the edge (lazy forwards left out,
    edges of a node to itself too)."""
    edges: Graph = {}
    for i in imports:
        a, b = node_of(i.importer), node_of(i.imported)
        if not i.forward and a != b:
            edges.setdefault(a, {}).setdefault(b, i)
    return edges


def find_cycle(edges: Graph) -> list[str] | None:
    """One cycle of the graph as its nodes (the first again at the end), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges.get(node, {})):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for start in sorted(edges):
        if start not in state and (cycle := visit(start)):
            return cycle
    return None


def describe(cycle: list[str], edges: Graph) -> str:
    """The cycle, one ``importer -> imported`` edge a line, with an import behind each."""
    lines = []
    for a, b in itertools.pairwise(cycle):
        i = edges[a][b]
        via = "" if (i.importer, i.imported) == (a, b) else f" ({i.importer} -> {i.imported})"
        lines.append(f"  {a} -> {b}{via}, line {i.line} of {i.importer}")
    return "\n".join(lines)


def assert_no_cycle(edges: Graph, what: str) -> None:
    """Fail with the cycle when ``edges`` holds one."""
    cycle = find_cycle(edges)
    assert cycle is None, f"import circle between {what}:\n{describe(cycle, edges)}"


# ---- the checks on dotloc ------------------------------------------------------------------


@pytest.fixture(scope="module")
def imports() -> list[Import]:
    return all_imports()


def test_every_import_names_a_dotloc_module(imports: list[Import]) -> None:
    modules = module_files()
    unknown = [f"{i.importer}:{i.line} {i.imported}" for i in imports if i.imported not in modules]
    assert not unknown, f"imports of dotloc modules that do not exist: {unknown}"


def test_no_circle_between_packages(imports: list[Import]) -> None:
    assert_no_cycle(graph(imports, package_of), "dotloc's packages")


def test_no_circle_between_subpackages(imports: list[Import]) -> None:
    modules = module_files()
    assert_no_cycle(graph(imports, lambda m: subpackage_of(m, modules)), "dotloc's sub-packages")


def test_no_circle_between_modules(imports: list[Import]) -> None:
    assert_no_cycle(graph(imports), "dotloc's modules")


def test_lazy_forwards_are_only_in_getattr(imports: list[Import]) -> None:
    """A forward is an import inside a top-level ``__getattr__``; the module it forwards to
    exists (so the forward can run)."""
    modules = module_files()
    forwards = [i for i in imports if i.forward]
    assert forwards, "dotloc has lazy forwards (dotloc.data's DotDataModule at least)"
    assert all(i.imported in modules for i in forwards)


# ---- the checker itself, on small trees written here ------------------------------------------


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / ROOT / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return tmp_path


def test_checker_finds_a_package_circle_through_a_function_and_type_checking(
    tmp_path: Path,
) -> None:
    src = _tree(
        tmp_path,
        {
            "__init__.py": "",
            "a/__init__.py": "",
            "a/x.py": "def f():\n    from dotloc.b.y import g\n",
            "b/__init__.py": "",
            "b/y.py": (
                "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..a import x\n"
            ),
        },
    )
    found = all_imports(src)
    assert {(i.importer, i.imported) for i in found} == {
        ("dotloc.a.x", "dotloc.b.y"),
        ("dotloc.b.y", "dotloc.a.x"),
    }
    edges = graph(found, package_of)
    assert find_cycle(edges) == ["dotloc.a", "dotloc.b", "dotloc.a"]
    with pytest.raises(AssertionError) as info:
        assert_no_cycle(edges, "packages")
    assert "dotloc.a -> dotloc.b (dotloc.a.x -> dotloc.b.y), line 2 of dotloc.a.x" in str(
        info.value
    )
    assert "dotloc.b -> dotloc.a (dotloc.b.y -> dotloc.a.x), line 3 of dotloc.b.y" in str(
        info.value
    )


def test_checker_leaves_lazy_forwards_out(tmp_path: Path) -> None:
    src = _tree(
        tmp_path,
        {
            "__init__.py": "",
            "low/__init__.py": (
                "def __getattr__(name):\n    from dotloc.high import task\n"
                "    return getattr(task, name)\n"
            ),
            "low/score.py": "",
            "high/__init__.py": "",
            "high/task.py": "from dotloc.low import score\n",
        },
    )
    found = all_imports(src)
    assert [i.forward for i in found if i.importer == "dotloc.low"] == [True]
    assert find_cycle(graph(found, package_of)) is None
    # the same import in any other function is an edge, and closes the circle
    (src / ROOT / "low" / "__init__.py").write_text(
        "def load(name):\n    from dotloc.high import task\n", encoding="utf-8"
    )
    assert find_cycle(graph(all_imports(src), package_of)) == [
        "dotloc.high",
        "dotloc.low",
        "dotloc.high",
    ]


def test_checker_finds_a_module_circle_inside_a_package(tmp_path: Path) -> None:
    src = _tree(
        tmp_path,
        {
            "__init__.py": "",
            "p/__init__.py": "from dotloc.p.a import A\n",
            "p/a.py": "from . import b\nA = 1\n",
            "p/b.py": "from dotloc.p.a import A\n",
        },
    )
    found = all_imports(src)
    assert find_cycle(graph(found, package_of)) is None  # one package
    assert find_cycle(graph(found)) == ["dotloc.p.a", "dotloc.p.b", "dotloc.p.a"]

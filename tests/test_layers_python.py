"""The Python package by layer: no import-time cycles, and no module-level import against the
layer order; and no test module importing another.

Only module-level imports count (those that run when a module is imported, ``if TYPE_CHECKING``
blocks aside): a function may import a higher layer when it runs (``Rotor.modal`` calls into
``mrrotor.linear``). The modules are read with ``ast``, not imported.
"""

import ast
import re
from pathlib import Path

TESTS = Path(__file__).resolve().parent
PACKAGE = TESTS.parent / "python" / "mrrotor"  # the source tree, read, not imported

# The layers, bottom first: a module may import, at module level, its own layer and those below.
# A module belongs to the longest prefix that names it.
LAYERS = {
    "mrrotor.errors": 0,
    "mrrotor._core": 0,
    "mrrotor._strict": 0,
    "mrrotor._bounds": 0,
    "mrrotor._extras": 0,
    "mrrotor.provenance": 0,
    "mrrotor.model": 1,
    "mrrotor.analysis": 2,
    "mrrotor.linear": 2,
    "mrrotor.plots": 3,
    "mrrotor.cli": 4,
    "mrrotor.__main__": 4,
    "mrrotor": 5,  # the package's __init__: the public names of every layer
}
LAYER_NAMES = {0: "foundation", 1: "model", 2: "analysis/linear", 3: "plots", 4: "cli", 5: "api"}


def layer(module: str) -> int:
    best = max((p for p in LAYERS if module == p or module.startswith(p + ".")), key=len)
    return LAYERS[best]


def module_name(path: Path, root: Path = PACKAGE) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    return {module_name(p, root): p for p in sorted(root.rglob("*.py"))}


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _module_level(body):
    """The import statements run at import time: the module's body and its if/try/with blocks,
    not functions, classes' methods or ``if TYPE_CHECKING``."""
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.If):
            if not _is_type_checking(node.test):
                yield from _module_level(node.body)
            yield from _module_level(node.orelse)
        elif isinstance(node, ast.Try):
            for block in (node.body, node.orelse, node.finalbody):
                yield from _module_level(block)
            for h in node.handlers:
                yield from _module_level(h.body)
        elif isinstance(node, (ast.With, ast.ClassDef)):
            yield from _module_level(node.body)


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's modules that importing ``name`` imports at once (the targets and their
    packages, except the packages ``name`` itself lies in, which are already importing)."""
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rpartition(".")[0]
    targets = set()
    for node in _module_level(ast.parse(path.read_text(), str(path)).body):
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
            continue
        if node.level:
            base = package.split(".")
            base = base[: len(base) - (node.level - 1)]
            mod = ".".join(base + ([node.module] if node.module else []))
        else:
            mod = node.module or ""
        targets.add(mod)
        for a in node.names:  # `from . import x`: x may be a module
            if f"{mod}.{a.name}" in known:
                targets.add(f"{mod}.{a.name}")
    out = set()
    for t in targets:
        if not (t == "mrrotor" or t.startswith("mrrotor.")):
            continue
        parts = t.split(".")
        for i in range(1, len(parts) + 1):
            prefix = ".".join(parts[:i])
            if name == prefix or name.startswith(prefix + "."):
                continue  # a package of the importing module itself
            out.add(prefix)
    return out


def graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    mods = modules(root)
    known = set(mods) | {"mrrotor._core"}
    return {name: imports(name, path, known) for name, path in mods.items()}


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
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
            if len(comp) > 1 or v in g.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def against_layers(g: dict[str, set[str]]) -> list[str]:
    return [
        f"{a} ({LAYER_NAMES[layer(a)]}) imports {b} ({LAYER_NAMES[layer(b)]})"
        for a in sorted(g)
        for b in sorted(g[a])
        if layer(b) > layer(a)
    ]


def test_every_module_has_a_layer():
    for name in modules():
        assert layer(name) in LAYER_NAMES, name


def test_no_import_time_cycles():
    assert cycles(graph()) == []


def test_no_module_level_import_against_the_layer_order():
    assert against_layers(graph()) == []


def test_the_checks_find_a_cycle_and_an_upward_import():
    g = {"mrrotor.model.a": {"mrrotor.analysis.b"}, "mrrotor.analysis.b": {"mrrotor.model.a"}}
    assert cycles(g) == [["mrrotor.analysis.b", "mrrotor.model.a"]]
    assert against_layers(g) == [
        "mrrotor.model.a (model) imports mrrotor.analysis.b (analysis/linear)"
    ]


TEST_IMPORT = re.compile(r"^\s*(?:from\s+(test_\w+)\s+import|import\s+(test_\w+))", re.M)


def test_no_test_module_imports_another():
    """Shared rotors and options live in tests/rotors.py (and fixtures in conftest.py); the
    source is searched as text, so that code run in a subprocess counts too."""
    found = [
        f"{p.relative_to(TESTS)} imports {m.group(1) or m.group(2)}"
        for p in sorted(TESTS.rglob("*.py"))
        for m in TEST_IMPORT.finditer(p.read_text())
    ]
    assert found == []

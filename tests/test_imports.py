"""No import circles in the ``uvms`` package, at two granularities.

The graph is read from the sources, not from ``sys.modules``: every ``.py`` file under
``src/uvms`` is parsed (``ast``) and each ``import uvms...`` and ``from uvms... import ...``
statement found anywhere in it, at module level or inside a function or a method, is an edge
(an import hidden in a function still runs, so it still makes a circle). ``from P import N``
is an edge to the submodule ``P.N`` when ``N`` is one, else to ``P`` (its ``__init__``).
A module that imports by name (it calls ``importlib.import_module``) also has an edge to every
module whose full dotted name is a string constant in it: ``uvms.cli`` loading the command
modules ``uvms.sweep.cli``, ... A module named in a string that is run as another process
(``python -m uvms.bench.latency_probe``) or read as package data is not imported and has no
edge.

Granularities:

1. **module**: one node per module (a package's node is its ``__init__``, the root package
   ``uvms`` included);
2. **subpackage**: every module of a subpackage ``uvms.X`` collapsed into one node ``uvms.X``
   (``uvms.sim``, ``uvms.mujoco``, ``uvms.control``, ``uvms.runtime``, ``uvms.sweep``,
   ``uvms.kernels``, ...); the top-level modules (``uvms.cli``, ``uvms.spatial``, ...) stay
   nodes of their own. A subpackage imports another, or a module, when any of its modules
   does.

A circle at either level fails, naming it with the import statements (file:line) of each
edge. It is broken by moving the shared piece to the lower layer, not by moving an import into
a function (which this test counts too).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import uvms

ROOT = Path(uvms.__file__).parent


def _modules(root: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the package at ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _target(name: str, modules: dict[str, Path]) -> str | None:
    """The module ``name`` is, or the nearest package above it that is one."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _calls_import_module(tree: ast.AST) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Attribute) and f.attr == "import_module") or (
                isinstance(f, ast.Name) and f.id in ("import_module", "__import__")
            ):
                return True
    return False


def import_graph(root: Path) -> dict[str, dict[str, list[str]]]:
    """module -> {imported module: ["file:line", ...]} for the package at ``root``."""
    modules = _modules(root)
    top = root.name
    graph: dict[str, dict[str, list[str]]] = {m: {} for m in modules}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        is_pkg = path.name == "__init__.py"
        where = f"{path.relative_to(root.parent)}"

        def add(target: str | None, line: int, name: str = name, where: str = where) -> None:
            if target is not None and target != name:
                graph[name].setdefault(target, []).append(f"{where}:{line}")

        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == top:
                        add(_target(alias.name, modules), node.lineno)
            elif isinstance(node, ast.ImportFrom):
                if node.level:  # relative: from the package of this module
                    base = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = base[: len(base) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                if mod.split(".")[0] != top:
                    continue
                for alias in node.names:
                    sub = f"{mod}.{alias.name}"
                    add(sub if sub in modules else _target(mod, modules), node.lineno)
        if _calls_import_module(tree):
            for node in ast.walk(tree):
                if isinstance(node, ast.Constant) and node.value in modules:
                    add(node.value, node.lineno)
    return graph


def collapse(graph: dict[str, dict[str, list[str]]], top: str) -> dict[str, dict[str, list[str]]]:
    """The graph with every module of a subpackage ``top.X`` merged into the node ``top.X``."""
    packages = {m.split(".")[1] for m in graph if m.count(".") >= 2}

    def unit(m: str) -> str:
        parts = m.split(".")
        return ".".join(parts[:2]) if len(parts) >= 2 and parts[1] in packages else m

    out: dict[str, dict[str, list[str]]] = {}
    for m, edges in graph.items():
        u = out.setdefault(unit(m), {})
        for t, lines in edges.items():
            if unit(t) != unit(m):
                u.setdefault(unit(t), []).extend(lines)
    return out


def circles(graph: dict[str, dict[str, list[str]]]) -> list[list[str]]:
    """One circle (a list of nodes, the first repeated at the end) per strongly connected
    component of more than one node (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, {}))))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, {})))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    components.append(set(comp))
    return [_cycle_in(graph, comp) for comp in components]


def _cycle_in(graph: dict[str, dict[str, list[str]]], comp: set[str]) -> list[str]:
    """A shortest circle through the first node of ``comp`` (breadth first, inside comp)."""
    start = min(comp)
    parent = {start: None}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph[v]):
            if w == start:
                path = [v]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])
                return [*reversed(path), start]
            if w in comp and w not in parent:
                parent[w] = v
                queue.append(w)
    raise AssertionError(f"no circle in the component {sorted(comp)}")


def _describe(graph: dict[str, dict[str, list[str]]], cycle: list[str]) -> str:
    steps = [
        f"  {a} -> {b}  ({', '.join(sorted(set(graph[a][b])))})"
        for a, b in zip(cycle, cycle[1:], strict=False)
    ]
    return " -> ".join(cycle) + "\n" + "\n".join(steps)


def _assert_no_circles(graph: dict[str, dict[str, list[str]]], level: str) -> None:
    found = circles(graph)
    assert not found, f"import circles at {level} level:\n" + "\n".join(
        _describe(graph, c) for c in found
    )


# --- the checker, on packages made to have a circle ---------------------------------------------


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "uvms"
    for rel, text in {"__init__.py": "", **files}.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    return root


def test_a_function_level_import_is_a_circle_named_with_its_lines(tmp_path):
    root = _package(tmp_path, {
        "a.py": "from uvms.b import f\n",
        "b.py": "def f():\n    from uvms import a\n    return a\n",
        "c.py": "import uvms.a\n",
    })  # fmt: skip
    graph = import_graph(root)
    assert graph["uvms.a"] == {"uvms.b": ["uvms/a.py:1"]}
    assert graph["uvms.b"] == {"uvms.a": ["uvms/b.py:2"]}
    assert circles(graph) == [["uvms.a", "uvms.b", "uvms.a"]]
    with pytest.raises(AssertionError, match=r"uvms.a -> uvms.b -> uvms.a"):
        _assert_no_circles(graph, "module")


def test_a_circle_between_subpackages_and_by_import_module(tmp_path):
    root = _package(tmp_path, {
        "sim/__init__.py": "",
        "sim/run.py": "from uvms.plant.step import g\n",
        "sim/params.py": "",
        "plant/__init__.py": "",
        "plant/step.py": "from uvms.sim.params import p\n",  # no circle between modules
        "cli.py": "import importlib\nfor m in ('uvms.sweep.cli',):\n"
                  "    importlib.import_module(m)\n",
        "sweep/__init__.py": "",
        "sweep/cli.py": "from uvms.cli import x\n",
        "bench.py": "import subprocess\nsubprocess.run(['python', '-m', 'uvms.sweep.cli'])\n",
    })  # fmt: skip
    graph = import_graph(root)
    assert "uvms.sweep.cli" not in graph["uvms.bench"]  # another process: no import
    assert circles(graph) == [["uvms.cli", "uvms.sweep.cli", "uvms.cli"]]
    found = circles(collapse(graph, "uvms"))
    assert ["uvms.plant", "uvms.sim", "uvms.plant"] in found
    assert ["uvms.cli", "uvms.sweep", "uvms.cli"] in found


# --- uvms -----------------------------------------------------------------------------------


def test_the_graph_sees_the_package():
    graph = import_graph(ROOT)
    assert len(graph) > 100
    assert "uvms.kernels.rotation" in graph["uvms.kernels.chain"]  # module level
    assert "uvms.sim.mujoco_run" in graph["uvms.sim.simulate"]  # inside a function
    assert "uvms.sweep.cli" in graph["uvms.cli"]  # by importlib.import_module


def test_no_circle_between_modules():
    _assert_no_circles(import_graph(ROOT), "module")


def test_no_circle_between_subpackages():
    graph = collapse(import_graph(ROOT), "uvms")
    for name in ("uvms.sim", "uvms.mujoco", "uvms.control", "uvms.runtime", "uvms.sweep",
                 "uvms.cli", "uvms.kernels"):  # fmt: skip
        assert name in graph
    _assert_no_circles(graph, "subpackage")


def test_rotation_kernels_are_the_ground_floor():
    """kernels.rotation imports only the decorator and the 3x3 algebra; the vehicle models
    take no rotation from an arm module."""
    graph = import_graph(ROOT)
    assert set(graph["uvms.kernels.rotation"]) <= {"uvms.kernels.jit", "uvms.kernels.linalg"}
    assert set(graph["uvms.kernels.linalg"]) <= {"uvms.kernels.jit"}
    arm_modules = {"uvms.kernels.zebra", "uvms.kernels.chain"}
    for name in ("rov6", "nomad", "vehicle", "plant", "orientation", "tasks"):
        assert not arm_modules & set(graph[f"uvms.kernels.{name}"]), name

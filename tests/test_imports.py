"""The package's import structure: the rooms import each other without cycles (counting
function-level imports too), only the command line imports the command line, nobody reaches for
another module's private names, and ``import airspring`` stays light."""

import ast
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import airspring

#: Modules allowed to import airspring.cli from outside it: ``python -m airspring``.
CLI_ENTRY_POINTS = {"airspring.__main__"}


def _modules() -> dict[str, tuple[Path, bool]]:
    """Every module of the package: name -> (source file, is a package)."""
    root = Path(airspring.__file__).parent
    mods = {"airspring": (root / "__init__.py", True)}
    for info in pkgutil.walk_packages(airspring.__path__, "airspring."):
        rel = info.name.split(".")[1:]
        path = root.joinpath(*rel, "__init__.py") if info.ispkg else root.joinpath(*rel[:-1], rel[-1] + ".py")
        assert path.is_file(), path
        mods[info.name] = (path, info.ispkg)
    return mods


MODULES = _modules()


def _known(name: str) -> str:
    """The longest prefix of a dotted name that is a module of the package."""
    parts = name.split(".")
    while parts and ".".join(parts) not in MODULES:
        parts.pop()
    return ".".join(parts)


def _imports(name: str) -> list[tuple[str, str | None, int]]:
    """``(imported module, imported name or None, line)`` for every import of airspring code in a
    module, at any depth (function-level imports included)."""
    path, is_pkg = MODULES[name]
    package = name if is_pkg else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "airspring" or alias.name.startswith("airspring."):
                    out.append((_known(alias.name), None, node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
                if not (target == "airspring" or target.startswith("airspring.")):
                    continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in MODULES:  # `from . import sibling`: the sibling module, not the package
                    out.append((sub, alias.name, node.lineno))
                else:
                    out.append((_known(target), alias.name, node.lineno))
    return out


IMPORTS = {name: _imports(name) for name in MODULES}


def _graph() -> dict[str, set[str]]:
    return {name: {t for t, _, _ in imps if t and t != name} for name, imps in IMPORTS.items()}


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    color = dict.fromkeys(graph, 0)  # 0 new, 1 on the stack, 2 done
    stack: list[str] = []

    def visit(u):
        color[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if color.get(v, 2) == 1:
                return stack[stack.index(v):] + [v]
            if color.get(v) == 0 and (c := visit(v)):
                return c
        stack.pop()
        color[u] = 2
        return None

    for u in sorted(graph):
        if color[u] == 0 and (c := visit(u)):
            return c
    return None


def test_walk_finds_the_rooms():
    for room in ("physics", "diagnostics", "model", "solvers", "control", "signals", "analysis", "design", "sweep",
                 "characterization", "identification", "config", "io", "paper", "cli", "plotting"):
        assert MODULES[f"airspring.{room}"][1], room
    # `from .commands import main` in cli/__init__ is an edge to the submodule
    assert "airspring.cli.commands" in _graph()["airspring.cli"]


def test_no_import_cycle():
    cycle = _find_cycle(_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_cycle_finder_finds_a_cycle():
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b"}, "b": set()}) is None


def test_only_the_command_line_imports_the_command_line():
    bad = [f"{name}:{line} imports {target}" for name, imps in IMPORTS.items()
           if not (name == "airspring.cli" or name.startswith("airspring.cli.")) and name not in CLI_ENTRY_POINTS
           for target, _, line in imps if target == "airspring.cli" or target.startswith("airspring.cli.")]
    assert not bad, "\n".join(bad)


def test_no_private_names_imported_across_modules():
    bad = [f"{name}:{line} imports {what!r} from {target}" for name, imps in IMPORTS.items()
           for target, what, line in imps
           if what is not None and what.startswith("_") and what != "__version__" and target != name]
    bad += [f"{name}:{line} imports {target}" for name, imps in IMPORTS.items() for target, _, line in imps
            if any(p.startswith("_") and p not in ("__init__", "__main__") for p in target.split("."))]
    assert not bad, "\n".join(bad)


def test_import_airspring_is_light():
    src = str(Path(airspring.__file__).parent.parent)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([src] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    code = ("import airspring; import sys; "
            "print(any(m in sys.modules for m in ('scipy','matplotlib','dask','xarray')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "False"


def test_every_public_name_resolves():
    for name in airspring.__all__:
        namespace = {}
        exec(f"from airspring import {name}", namespace)
        assert namespace[name] is getattr(airspring, name), name
    assert set(airspring.__all__) <= set(dir(airspring))

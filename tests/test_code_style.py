"""The code's own rules: ruff's checks (line length included, ``pyproject.toml``) and a
package whose modules import each other without a loop."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_is_clean():
    res = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(ROOT)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def _imports(path: Path, package: str) -> set[str]:
    """The vsi modules that ``path`` (module ``package``'s file) imports, at any depth of the
    file (an import inside a function closes a loop just as well, only later)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + (path.name == "__init__.py")]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "vsi":
                continue
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)  # a submodule imported by name
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "vsi")
    return out


def _graph() -> dict[str, set[str]]:
    files = {}
    for p in (ROOT / "vsi").rglob("*.py"):
        parts = p.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        files[name] = p
    return {name: {m for m in _imports(p, name) if m in files and m != name}
            for name, p in files.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            # a package's __init__ importing its own submodules is the package, not a loop
            if n.startswith(m + "."):
                continue
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (c := visit(n)):
            return c
    return None


def test_the_package_has_no_import_loop():
    assert _cycle(_graph()) is None, " -> ".join(_cycle(_graph()))


def test_the_loop_finder_finds_a_loop():
    # the check above could pass by finding nothing: it finds the loop the campaign figures had
    graph = {"vsi.a": {"vsi.b"}, "vsi.b": {"vsi.c"}, "vsi.c": {"vsi.a"}, "vsi.d": set()}
    assert _cycle(graph) == ["vsi.a", "vsi.b", "vsi.c", "vsi.a"]


# every name a user imports from the top of the package, whichever folder it lives in
PUBLIC = ("Guideway", "Vehicle", "Train", "Suspension", "Irregularity", "SolverOptions",
          "SimulationResult",
          "simulate", "natural_frequencies", "static_deflection", "max_static_deflection",
          "warm_cache", "UNITS", "__version__", "analytic", "eurocode", "modes", "statics",
          "trains")


def test_every_public_name_imports_from_the_top():
    missing = []
    for name in PUBLIC:
        mod = __import__("vsi", fromlist=[name])  # what ``from vsi import name`` does
        if not hasattr(mod, name):
            missing.append(name)
    assert not missing, missing
    import vsi

    assert set(vsi.__all__) <= set(PUBLIC)
    assert callable(vsi.simulate) and callable(vsi.eurocode.cutoff_frequency)

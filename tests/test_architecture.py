"""The package's shape: imports go one way, no circles, no private names cross modules,
small functions, a light import, a search without the review's libraries."""

import ast
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "hlevo"
#: The longest a function may be [lines], and the command line's module.
MAX_FUNCTION_LINES = 80
MAX_CLI_LINES = 300


def _layers() -> tuple[str, ...]:
    """hlevo's packages and top-level modules from the bottom layer up, each of which may
    import only those before it: docs/architecture.md's table "The layers", the one place
    the order is written down."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    table = text.split("## The layers", 1)[1].split("\n## ", 1)[0]
    return tuple(re.match(r"\| `hlevo\.(\w+)`", line).group(1) for line in table.splitlines()
                 if line.startswith("| `hlevo."))


LAYERS = _layers()


def _modules(package: Path | None = None) -> dict[str, Path]:
    """Every module of hlevo by its dotted name under ``hlevo`` (``search.edge``, ``cli``;
    a package's ``__init__`` by the package's name)."""
    package = package or PACKAGE
    found = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        if name:
            found[name] = path
    return found


def _imports(module: str, path: Path) -> list[tuple[str, str | None, int]]:
    """(imported hlevo module, name taken from it or None, line) of every import in
    ``module``, at any depth: one inside a function or under ``TYPE_CHECKING`` counts as
    much as one at the top. ``from ..pkg import x`` is module ``pkg.x`` where that is one."""
    modules = _modules()
    package = module.split(".") if path.stem == "__init__" else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[:len(package) - node.level + 1]
            target = ".".join(base + (node.module.split(".") if node.module else []))
            for alias in node.names:
                sub = f"{target}.{alias.name}".lstrip(".")
                if sub in modules:
                    found.append((sub, None, node.lineno))
                else:
                    found.append((target, alias.name, node.lineno))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else [
                a.name for a in node.names]
            assert not any(n == "hlevo" or n.startswith("hlevo.") for n in names), (
                f"{path}:{node.lineno}: absolute import of hlevo; use a relative one")
    return found


def _layer(module: str) -> str:
    return module.split(".")[0]


def _private_attributes(path: Path, imported: set[str]) -> list[tuple[str, int]]:
    """``m._name`` uses in the module at ``path`` where ``m`` is an imported hlevo module."""
    tree = ast.parse(path.read_text())
    return [(f"{n.value.id}.{n.attr}", n.lineno) for n in ast.walk(tree)
            if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)
            and n.value.id in imported and n.attr.startswith("_") and not n.attr.startswith("__")]


def test_every_module_has_a_layer():
    assert {_layer(m) for m in _modules()} == set(LAYERS)


@pytest.mark.parametrize("module", sorted(_modules()))
def test_imports_go_down_the_layers_only(module):
    path = _modules()[module]
    below = set(LAYERS[:LAYERS.index(_layer(module)) + 1])
    for target, name, line in _imports(module, path):
        assert _layer(target) in below, (
            f"hlevo/{module}: line {line} imports {target}, whose layer is above "
            f"{_layer(module)} in {LAYERS}")
        assert name is None or not name.startswith("_"), (
            f"hlevo/{module}: line {line} imports the private {target}.{name}")
    local = {t.rsplit(".", 1)[-1] for t, name, _ in _imports(module, path) if name is None}
    assert _private_attributes(path, local) == []


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {m: {t for t, _, _ in _imports(m, p) if t != m} for m, p in modules.items()}


def _circle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` (module -> the modules it imports), or None."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(m):
        state[m] = 1
        path.append(m)
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                return path[path.index(t):] + [t]
            if t not in state and (found := visit(t)):
                return found
        state[m] = 2
        path.pop()
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_circles_type_checking_ones_included():
    assert _circle(_graph()) is None


def test_no_function_is_long_and_the_command_line_is_short():
    long = []
    for module, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{module}.{node.name}: {lines} lines")
    assert long == []
    assert len((PACKAGE / "cli.py").read_text().splitlines()) <= MAX_CLI_LINES


def test_every_package_says_what_it_holds_and_may_import():
    for module, path in _modules().items():
        if path.stem == "__init__" and module:
            doc = ast.get_docstring(ast.parse(path.read_text())) or ""
            assert "May import" in doc, f"hlevo/{module}/__init__.py"


def test_import_hlevo_stays_light():
    code = ("import sys, hlevo; heavy = ('pymoo', 'matplotlib', 'casadi', 'moocore', 'plotly');"
            "print(','.join(m for m in heavy if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_a_search_imports_nothing_of_the_review(gz, tmp_path):
    """NSGA-II and the edge stage, and the run folder they fill, from Python: neither
    matplotlib nor plotly is imported, nor any module of the review."""
    code = textwrap.dedent(f"""
        import dataclasses, sys
        import hlevo
        from hlevo.runs.explorer import run_explorer
        exp = hlevo.load_experiment({str(ROOT / "experiments" / "geneva_zurich.yaml")!r})
        exp = dataclasses.replace(exp, search=dataclasses.replace(
            exp.search, population_size=12, generations=2, edge_iterations=1, edge_samples=20))
        run = run_explorer(exp, {str(tmp_path / "run")!r})
        assert len(run.front)
        loaded = [m for m in sys.modules if m.split(".")[0] in ("matplotlib", "plotly")
                  or m.startswith(("hlevo.review", "hlevo.studies"))]
        print(",".join(loaded))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""


def test_the_checks_catch_a_circle_a_wrong_way_and_a_private_import(tmp_path, monkeypatch):
    """The checks above would fail on the mistakes they are for."""
    (tmp_path / "problem").mkdir()
    (tmp_path / "problem" / "__init__.py").write_text('"""May import: nothing."""\n')
    (tmp_path / "problem" / "schema.py").write_text("from ..model.forward import _helper\n")
    (tmp_path / "problem" / "config.py").write_text("from .quantities import x\n")
    (tmp_path / "problem" / "quantities.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .config import y\n")
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "forward.py").write_text("from . import kernel\nkernel._batch()\n")
    (tmp_path / "model" / "kernel.py").write_text("")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path)
    with pytest.raises(AssertionError, match="imports model.forward, whose layer is above"):
        test_imports_go_down_the_layers_only("problem.schema")
    with pytest.raises(AssertionError, match="private model.forward._helper"):
        monkeypatch.setattr(sys.modules[__name__], "LAYERS", ("model", "problem"))
        test_imports_go_down_the_layers_only("problem.schema")
    assert _private_attributes(tmp_path / "model" / "forward.py", {"kernel"}) == [
        ("kernel._batch", 2)]
    assert _circle(_graph()) == ["problem.config", "problem.quantities",
                                         "problem.config"]

"""The package's layering (docs/code.md, "The layers"): every module's imports,
function-level ones included, read from its source; no import cycle, no upward import, no module
over 500 lines, and ``import app`` / ``report`` stay light."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

APP = Path(__file__).resolve().parent.parent / "app"

# Bottom to top: a module may import from its own layer and from those before it, never after.
# The CLI is last: it starts the browser app (app.ui.server), the UI never calls the CLI.
LAYERS = ["core", "springs", "design", "model", "wearer", "studies", "io", "export", "ui", "cli"]
TOP_LEVEL = {"app", "app.__main__"}  # the curated API and the entry point: may import any layer
LINE_LIMIT = 500


def _modules() -> dict[str, Path]:
    mods = {}
    for path in APP.rglob("*.py"):
        parts = path.relative_to(APP.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = path
    return mods


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The app modules ``name`` imports anywhere in its source: function-level imports and
    TYPE_CHECKING blocks too (a type-only cycle is still two modules that need each other)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up) + ("." + base if base else "")
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES and "." in target:
                target = target.rpartition(".")[0]
            if target in MODULES and target != name and not name.startswith(target + "."):
                found.add(target)
    return found


EDGES = {name: _imports(name, path) for name, path in MODULES.items()}


def layer(name: str) -> int | None:
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def test_every_module_sits_in_a_layer():
    loose = sorted(m for m in MODULES if layer(m) is None and m not in TOP_LEVEL)
    assert loose == [], f"modules outside the layers {LAYERS}: {loose}"


def test_no_upward_import():
    upward = []
    for name, targets in EDGES.items():
        if name in TOP_LEVEL:
            continue
        for target in targets:
            if target in TOP_LEVEL:
                upward.append(f"{name} -> {target} (import the layer's module, not the app's API)")
            elif layer(target) > layer(name):
                upward.append(f"{name} ({LAYERS[layer(name)]}) -> {target}")
    assert upward == [], "imports against the layering:\n" + "\n".join(sorted(upward))


def test_no_import_cycle():
    def reach(start: str) -> set[str]:
        seen: set[str] = set()
        todo = [start]
        while todo:
            for nxt in EDGES[todo.pop()]:
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return seen

    on_cycle = sorted(m for m in MODULES if m in reach(m))
    assert on_cycle == [], f"modules on an import cycle: {on_cycle}"


def test_the_checker_sees_function_level_and_relative_imports(tmp_path):
    """The reader above must see an import inside a function, or it passes a hidden cycle."""
    src = "def f():\n    from app.model import kernel\n    from ..core import errors\n"
    path = tmp_path / "mod.py"
    path.write_text(src)
    MODULES["app.design.fake"] = path
    try:
        assert _imports("app.design.fake", path) == {
            "app.model",
            "app.model.kernel",
            "app.core",
            "app.core.errors",
        }
    finally:
        del MODULES["app.design.fake"]


def test_no_module_over_the_line_limit():
    big = {
        str(p.relative_to(APP.parent)): n
        for p in MODULES.values()
        if (n := p.read_text(encoding="utf-8").count("\n")) > LINE_LIMIT
    }
    assert big == {}, f"modules over {LINE_LIMIT} lines: {big}"


HEAVY = ("viser", "trimesh", "pinocchio", "numba", "yourdfpy")


def _loaded_after(code: str) -> set[str]:
    probe = f"{code}\nimport sys\nprint(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        check=True,
        cwd=APP.parent,
    ).stdout.split()
    return set(out)


def test_import_app_loads_nothing_heavy():
    assert _loaded_after("import app; app.Design.paper()") == set()


@pytest.mark.parametrize(
    "argv",
    [
        ["report"],
        ["report", "--json"],
        ["torques", "--dtheta", "0", "-15", "-5", "15", "-45", "-100"],
    ],
)
def test_short_commands_load_neither_trimesh_viser_nor_pinocchio(argv):
    code = (
        "import contextlib, io\nfrom app.cli.main import main\n"
        f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main({argv!r}) == 0"
    )
    assert _loaded_after(code) & {"viser", "trimesh", "pinocchio", "yourdfpy"} == set()

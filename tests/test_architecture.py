"""The layers of docs/architecture.md, checked on the source tree.

- Domain packages (sim, perception, data, learning, control, geometry) compute and return data:
  no typer, no rich, no print, no pyplot, no ``matplotlib.use``.
- Perception, learning and control never import MuJoCo (a model runs with no simulator).
- No import circle between afford's modules; no private name imported from another module.
- No module over 500 lines unless listed here with its reason.
- The layer order of docs/architecture.md, "no MuJoCo below the simulator" and "io imports of
  the domain only the classes its files hold" (no projection, feature or simulation code), as
  import-linter contracts (pyproject.toml's ``[tool.importlinter]``), run here.
- The project cites only what it holds: nothing outside the repository.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = SRC / "afford"
DOMAIN = ("sim", "perception", "data", "learning", "control", "geometry.py", "behaviours.py")
MAX_LINES = 500
#: The most lines of code a module may have (docstrings, comments and blank lines not counted).
#: Modules allowed over MAX_LINES, with the reason: the one place exceptions are listed.
LONG_MODULES: dict[str, str] = {}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def in_domain(name: str) -> bool:
    return any(
        name == f"afford.{d.removesuffix('.py')}" or name.startswith(f"afford.{d}.") for d in DOMAIN
    )


def _type_checking_block(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.If)
        and isinstance(node.test, ast.Name | ast.Attribute)
        and "TYPE_CHECKING" in ast.unparse(node.test)
    )


def imports(path: Path) -> list[tuple[str, list[str], int]]:
    """(module, imported names, line) of every import outside ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text())
    package = (
        module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    )
    found = []

    def visit(node: ast.AST) -> None:
        if _type_checking_block(node):
            return
        if isinstance(node, ast.Import):
            found.extend((alias.name, [], node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            found.append((base, [a.name for a in node.names], node.lineno))
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def afford_target(module: str, names: list[str]) -> list[str]:
    """The afford modules an import statement loads."""
    if not module.startswith("afford"):
        return []
    targets = []
    for name in names or [""]:
        candidate = f"{module}.{name}" if name else module
        targets.append(candidate if candidate in MODULES else module)
    return [t for t in targets if t in MODULES]


def test_import_linter_contracts_hold():
    """``lint-imports`` on the contracts in pyproject.toml: every layer imports only those below."""
    from importlinter.cli import lint_imports

    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True) == 0


def test_no_import_circles():
    graph = {
        name: {t for module, names, _ in imports(path) for t in afford_target(module, names)}
        - {name}
        for name, path in MODULES.items()
    }
    # A package's __init__ importing its own modules is not a circle with them.
    for name in graph:
        graph[name] = {t for t in graph[name] if not name.startswith(t + ".")}
    cycles = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def walk(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt) :] + [nxt])
            elif nxt not in state:
                walk(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            walk(node)
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_private_names_across_modules():
    offences = []
    for name, path in MODULES.items():
        for module, names, line in imports(path):
            if not module.startswith("afford") or module == name:
                continue
            for imported in names:
                if (
                    imported.startswith("_")
                    and not imported.startswith("__")
                    and f"{module}.{imported}" not in MODULES
                ):
                    offences.append(f"{path.relative_to(ROOT)}:{line} {module}.{imported}")
    assert not offences, "private names imported across modules: " + ", ".join(offences)


@pytest.mark.parametrize("name", [n for n in MODULES if in_domain(n)])
def test_domain_modules_print_nothing_parse_no_flags_draw_with_no_pyplot(name):
    path = MODULES[name]
    tree = ast.parse(path.read_text())
    for module, names, line in imports(path):
        top = module.split(".")[0]
        assert top not in ("typer", "rich", "click", "argparse"), f"{name}:{line} imports {module}"
        assert module != "matplotlib.pyplot" and not (
            module == "matplotlib" and "pyplot" in names
        ), f"{name}:{line} imports pyplot"
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            called = ast.unparse(node.func)
            assert called != "print", f"{name}:{node.lineno} prints"
            assert called != "matplotlib.use", f"{name}:{node.lineno} switches matplotlib's backend"


def test_no_module_anywhere_switches_the_backend():
    for name, path in MODULES.items():
        assert "matplotlib.use(" not in path.read_text(), f"{name} calls matplotlib.use"


def test_perception_learning_control_and_io_import_no_mujoco():
    code = (
        "import sys, afford.perception, afford.learning, afford.control, afford.io; "
        "import afford.io.range_images, afford.io.models, afford.io.datasets, afford.io.scenes; "
        "import afford.control.move, afford.sim.robot, afford.sim.settings; "
        "print('mujoco' in sys.modules, 'matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "False"]


def test_a_dataset_and_a_model_are_read_and_used_with_no_mujoco():
    # What a real robot does with no simulator installed: read a dataset (with its recorded
    # configs), load a model, predict on a range image.
    fixtures = ROOT / "tests" / "fixtures" / "v020"
    code = f"""
import sys, numpy as np
from afford.io.datasets import open_dataset
from afford.io.models import load_model
data = open_dataset({str(fixtures / "clutter4.zarr")!r})
configs = data.configs()
model = load_model({str(fixtures / "model20.npz")!r})
image = np.asarray(data.range_images[0])
assert model.predict_image(image).shape == (7,)
print('mujoco' in sys.modules, sorted(configs))
"""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split(maxsplit=1)
    assert out[0] == "False", out


def code_lines(source: str) -> int:
    """Lines holding code: not blank, not only a comment, not part of a docstring (a string
    statement first in a module, class or function body)."""
    import io
    import tokenize

    docstrings: set[int] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    docstrings.update(range(body[0].lineno, body[0].end_lineno + 1))
    lines: set[int] = set()
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT}
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type in skip or token.type == tokenize.ENDMARKER:
            continue
        lines.update(range(token.start[0], token.end[0] + 1))
    return len(lines - docstrings)


def test_code_lines_counts_code_only():
    source = '''"""Module doc,
    two lines."""

import os  # a comment


def f(x):
    """Doc."""
    # only a comment
    return (x +
            1)
'''
    assert code_lines(source) == 4  # import, def, and the two lines of the return


@pytest.mark.parametrize("name", sorted(MODULES))
def test_modules_stay_short(name):
    """At most MAX_LINES lines of code (docstrings and comments not counted) a module, unless
    LONG_MODULES states why."""
    lines = code_lines(MODULES[name].read_text())
    if name in LONG_MODULES:
        return
    assert lines <= MAX_LINES, f"{name} has {lines} lines of code (> {MAX_LINES}), no stated reason"


def test_project_cites_only_what_it_holds():
    texts = [*PACKAGE.rglob("*.py"), *(ROOT / "docs").rglob("*.md"), ROOT / "README.md"]
    texts += [*(ROOT / "bench").glob("*.py")]
    offences = []
    for path in texts:
        text = path.read_text()
        # The dev machine's absolute paths, spelled so that this file does not name them itself.
        for needle in ("FACTS", "../shared", "/" + "work/", "/" + "farm/", "CONTRIBUTING-helpers"):
            if needle in text:
                offences.append(f"{path.relative_to(ROOT)}: {needle}")
    assert not offences, "references outside the repository: " + ", ".join(offences)

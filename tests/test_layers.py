"""The import layers hold in every module of models/ and validation/ (imports inside functions too).

The layers, highest first: ``validation.cli`` -> ``validation.reporting`` -> ``validation.studies``
-> ``validation.pipeline`` -> ``models`` and ``validation.support``. A module imports only from
its own layer or a lower one; ``models`` and ``validation.support`` are the base and import
neither each other nor anything above (``models`` nothing from ``validation``).
``validation/__init__.py`` and ``validation/__main__.py`` are the package's entry, above every
layer: they may import any layer (``__main__`` the command line; ``__init__`` its two entry
points, through ``importlib`` on first use), and no layer imports them (``import validation``
or ``from validation import load_scene`` inside a layer is refused: import the defining module).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Layer -> rank: a layer imports those of lower rank; two layers of one rank import neither.
LAYERS = {"validation.cli": 4, "validation.reporting": 3, "validation.studies": 2, "validation.pipeline": 1,
          "models": 0, "validation.support": 0}
#: The package's entry modules, above every layer.
ENTRY = "validation"
ENTRY_MODULES = (ENTRY, f"{ENTRY}.__main__")
ORDER = "cli -> reporting -> studies -> pipeline -> models, support"


def module_name(path: Path) -> str:
    """The dotted name of a module file under ROOT (a package's ``__init__.py`` is the package)."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(dotted: str) -> bool:
    path = ROOT.joinpath(*dotted.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def layer_of(module: str) -> str | None:
    """The layer of a dotted module name, ``ENTRY`` for the package itself, None outside the project."""
    for layer in LAYERS:
        if module == layer or module.startswith(f"{layer}."):
            return layer
    return ENTRY if module == ENTRY or module.startswith(f"{ENTRY}.") else None


def imports(source: str, module: str, package: bool = False) -> list[tuple[int, str]]:
    """(line, imported module) of every import in ``source``, the text of ``module`` (``package``:
    an ``__init__.py``), at any depth; relative imports resolved, and ``from X import a`` is the
    module ``X.a`` when that is a module, else ``X``."""
    parent = module.split(".") if package else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*parent[: len(parent) - node.level + 1], *([base] if base else [])])
            found += [(node.lineno, f"{base}.{alias.name}" if _is_module(f"{base}.{alias.name}") else base)
                      for alias in node.names]
    return found


def violation(importer: str, imported: str) -> str | None:
    """Why module ``importer`` may not import ``imported``; None if it may."""
    source, target = layer_of(importer), layer_of(imported)
    if importer in ENTRY_MODULES or target is None or source == target:
        return None
    if target == ENTRY:
        return "no layer imports the package's entry (validation/__init__.py); import the module that defines the name"
    if source == ENTRY:
        return f"a module under validation/ outside every layer ({', '.join(LAYERS)})"
    if LAYERS[target] < LAYERS[source]:
        return None
    return (f"{source} may import only its own layer or lower ones, not {target} (order: {ORDER}; "
            "models and validation.support import neither each other nor anything above)")


def project_modules() -> list[Path]:
    """Every Python file under models/ and validation/."""
    return sorted([*(ROOT / "models").rglob("*.py"), *(ROOT / "validation").rglob("*.py")])


def test_every_module_keeps_the_layer_order():
    broken = []
    for path in project_modules():
        module = module_name(path)
        for line, imported in imports(path.read_text(), module, path.name == "__init__.py"):
            reason = violation(module, imported)
            if reason is not None:
                broken.append(f"{path.relative_to(ROOT)}:{line}: {module} imports {imported}: {reason}")
    assert not broken, "\n".join(broken)


def test_the_rule_sees_imports_inside_functions_and_relative_ones():
    source = ("import numpy\n"
              "def f():\n"
              "    from validation.reporting import figures\n"
              "    from ..cli import main\n"
              "    from . import sweep\n"
              "    from validation.pipeline.runner import run_scenes\n")
    assert imports(source, "validation.studies.probe") == [
        (1, "numpy"), (3, "validation.reporting.figures"), (4, "validation.cli"), (5, "validation.studies.sweep"),
        (6, "validation.pipeline.runner")]
    broken = [violation("validation.studies.probe", imported) for _, imported in imports(source, "validation.studies.probe")]
    assert [reason is not None for reason in broken] == [False, True, True, False, False]
    assert broken[1].startswith("validation.studies may import only its own layer or lower ones, not "
                                "validation.reporting")


@pytest.mark.parametrize("importer, imported, allowed", [
    ("models.beam", "validation.support.jsonio", False),
    ("validation.support.outputs", "models.beam", False),
    ("validation.pipeline.runner", "validation", False),
    ("validation.pipeline.runner", "validation.studies.campbell", False),
    ("validation.reporting.lesson", "validation.cli.common", False),
    ("validation.__main__", "validation.cli", True),
    ("validation", "validation.pipeline.scene", True),
    ("validation.cli.run", "validation.pipeline.runner", True),
    ("validation.reporting.sweep", "validation.studies.sweep", True),
    ("validation.pipeline.cost", "models.scales", True),
    ("models.beam", "numpy", True),
])
def test_each_rule(importer, imported, allowed):
    assert (violation(importer, imported) is None) == allowed


@pytest.mark.parametrize("layer", LAYERS)
def test_every_layer_has_modules(layer):
    # a renamed folder would otherwise leave the rule checking nothing
    assert any(layer_of(module_name(path)) == layer for path in project_modules())

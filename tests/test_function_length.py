"""No function of the suite's code is longer than ``LONGEST`` lines (docstring included)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The longest function, in lines from its ``def`` to its last line.
LONGEST = 80


def test_no_function_is_longer_than_80_lines():
    long = []
    for path in sorted([*ROOT.glob("models/**/*.py"), *ROOT.glob("validation/**/*.py"), *ROOT.glob("docs/*.py")]):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > LONGEST:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({lines} lines)")
    assert not long, "functions over 80 lines: " + "; ".join(long)

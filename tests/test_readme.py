"""The README's Python API block runs as written, as a script, in a folder of its own."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
def test_the_api_block_runs(tmp_path):
    """Every line of the block, with its results store in ``tmp_path`` (ROTBEAM_STORE), under
    ``if __name__ == "__main__"`` as the block says a script must be."""
    (block,) = re.findall(r"## Python API\n.*?```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    script = tmp_path / "api.py"
    body = "".join(f"    {line}\n" for line in block.splitlines())
    script.write_text(f'if __name__ == "__main__":\n{body}    print("done")\n')
    root = str(README.parent)
    env = os.environ | {"ROTBEAM_STORE": str(tmp_path / "store"), "PYTHONPATH": root}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("done")

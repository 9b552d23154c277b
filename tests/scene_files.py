"""Helper for the runner and store tests: small scene files."""

from __future__ import annotations

from pathlib import Path


def write_scene(folder: Path, name: str = "small", *, models_list=("rsm",), **tables: dict) -> Path:
    """A short scene file (n = 6, spin-up w_f = 2 rad/s over 15 s, first 3 s, no verification) with ``tables``
    merged into its [beam], [hub], [run] tables (a value None drops that key); returns its
    path."""
    content = {
        "beam": {"segments": 6},
        "hub": {"final_rate": 2.0, "ramp_time": 15.0},
        # verification off: these tests are about the runner and the store, and a companion
        # run would be one more computation in every count
        "run": {"end_time": 3.0, "output_step": 0.01, "models": list(models_list), "verify": False},
    }
    for table, values in tables.items():
        content[table] = content[table] | values
    lines = [f'name = "{name}"', f'description = "test scene {name}"']
    for table, values in content.items():
        lines.append(f"[{table}]")
        lines += [f"{key} = {_toml(value)}" for key, value in values.items() if value is not None]
    path = folder / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value).replace("'", '"')

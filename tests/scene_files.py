"""Helper for the runner, store and sweep tests: small scene files and sweep specs."""

from __future__ import annotations

from pathlib import Path


def write_scene(folder: Path, name: str = "small", *, models_list=("rsm",), **tables: dict) -> Path:
    """A short scene file (n = 6, spin-up w_f = 2 rad/s over 15 s, first 3 s, no verification) with ``tables``
    merged into its [beam], [hub], [run], [discretisation] tables (a value None drops that key);
    returns its path."""
    content = {
        "beam": {},
        "discretisation": {"segments": 6},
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


def write_sweep_spec(folder: Path, name: str, sweep: dict, **tables: dict) -> Path:
    """``write_scene`` plus a ``[sweep]`` table (quoted dotted keys; a dict value is a range)."""
    path = write_scene(folder, name, **tables)
    lines = ["[sweep]"] + [f'"{key}" = {_toml(value)}' for key, value in sweep.items()]
    path.write_text(path.read_text() + "\n".join(lines) + "\n")
    return path


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{key} = {_toml(item)}" for key, item in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(item) for item in value) + "]"
    return repr(value).replace("'", '"')


def chain_cost(folder: Path, segments: int) -> float:
    """The cost guard's estimate (s) of ``write_scene``'s chain run at n = ``segments``: a budget
    below it is one the run is over, whatever the machine's calibration."""
    from validation.pipeline import cost
    from validation.pipeline.configuration import Configuration
    from validation.pipeline.scene import load_scene

    scene = load_scene(write_scene(folder, "estimated", models_list=("chain",), discretisation={"segments": segments}))
    return cost.estimate(scene, Configuration("chain")).seconds

"""``python -m validation scenes``: the bundled scenes and what each one shows."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print every scene with all its keys as JSON")


def run(args: argparse.Namespace) -> int:
    from validation.support.jsonio import to_json
    from validation.pipeline.scene import bundled_scenes

    scenes = bundled_scenes()
    if args.json:
        print(to_json([scene.to_dict() for scene in scenes.values()]))
        return 0
    width = max(len(name) for name in scenes)
    for name, scene in scenes.items():
        print(f"{name:<{width}}  {scene.description}")
    return 0

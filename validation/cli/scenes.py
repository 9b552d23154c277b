"""``python -m validation scenes``: the bundled scenes, the lesson's among them, and what each one shows."""

from __future__ import annotations

import argparse

#: The heading of the lesson's scenes in the listing (they follow the suite's).
LESSON_HEADING = "The lesson's exercises (docs/lesson.md, reports/lesson/):"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print every scene with all its keys as JSON")


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.scene import bundled_file, bundled_names, lesson_names, load_scene
    from validation.support.jsonio import to_json

    groups = {"suite": bundled_names(), "lesson": lesson_names()}
    scenes = {name: load_scene(name) for names in groups.values() for name in names}
    if args.json:
        # the scene's keys as before, and beside them its group (suite, lesson) and its file's path
        print(to_json([scenes[name].to_dict() | {"group": group, "file": str(bundled_file(name))}
                       for group, names in groups.items() for name in names]))
        return 0
    width = max(len(name) for name in scenes)
    for group, names in groups.items():
        if group == "lesson":
            print(f"\n{LESSON_HEADING}")
        for name in names:
            print(f"{name:<{width}}  {scenes[name].description}")
    return 0

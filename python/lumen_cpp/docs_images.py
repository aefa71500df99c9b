"""python -m lumen_cpp docs-images: the README's pictures of the example scenes.

    python -m lumen_cpp docs-images [--scenes scenes] [--output docs/images] [--width 320] [--force]

Renders every scene of --scenes (*.json, *.gltf, *.glb) to a PNG of the same name in --output
(scenes/cornell.json -> docs/images/cornell.png), --width pixels wide and as high as the scene's
aspect ratio makes it. Everything else is the scene's own: camera, spp, shading, exposure and
tone curve. A picture that already exists is kept unless --force, since docs/scene-format.md
describes some of the pictures as they are. Run it from the repository's root.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

SCENE_SUFFIXES = (".json", ".gltf", ".glb")
DEFAULT_WIDTH = 320  # pixels: a README table column


def scene_files(scenes_dir: str | os.PathLike[str]) -> list[Path]:
    """The scene files of a folder (not its subfolders), by name.

    scenes_dir: the folder, e.g. scenes/.
    """
    return sorted(p for p in Path(scenes_dir).iterdir() if p.suffix.lower() in SCENE_SUFFIXES and p.is_file())


def picture_size(width: int, height: int, picture_width: int) -> tuple[int, int]:
    """(width, height) in pixels of a picture `picture_width` wide in the aspect of width × height.

    width, height: the scene's image size, in pixels.
    picture_width: the picture's width, in pixels.
    """
    return picture_width, max(1, round(height * picture_width / width))


def render_docs_images(scenes_dir: str | os.PathLike[str], output_dir: str | os.PathLike[str],
                       width: int = DEFAULT_WIDTH, force: bool = False) -> list[tuple[Path, bool]]:
    """Render each scene of `scenes_dir` to `output_dir`/<its name>.png.

    scenes_dir: the folder of scenes (its *.json, *.gltf and *.glb files).
    output_dir: the folder of the pictures; it must exist.
    width: the pictures' width in pixels (the height follows each scene's aspect ratio).
    force: render every picture, also those that exist (which are otherwise kept).
    Returns (picture, whether it was rendered now) per scene, in scene_files() order.
    """
    import lumen_cpp

    if width < 1:
        raise ValueError(f"--width must be ≥ 1, got {width}")
    if not Path(output_dir).is_dir():
        raise ValueError(f"no folder {output_dir} for the pictures")
    scenes = scene_files(scenes_dir) if Path(scenes_dir).is_dir() else []
    if not scenes:
        raise ValueError(f"no scenes ({', '.join('*' + s for s in SCENE_SUFFIXES)}) in {scenes_dir}")
    done = []
    for scene_path in scenes:
        picture = Path(output_dir) / f"{scene_path.stem}.png"
        if picture.exists() and not force:
            done.append((picture, False))
            continue
        scene = lumen_cpp.load_scene(scene_path)
        w, h = picture_size(scene.width, scene.height, width)
        lumen_cpp.save_image(lumen_cpp.render(scene, width=w, height=h), picture)
        done.append((picture, True))
    return done


def run(args: argparse.Namespace) -> int:
    """The subcommand: render the pictures and print one line per scene.

    args: the parsed command line (scenes, output, width, force).
    """
    for picture, rendered in render_docs_images(args.scenes, args.output, args.width, args.force):
        what = f"wrote ({picture.stat().st_size / 1024:.0f} KB)" if rendered else "kept (it exists; --force renders it)"
        print(f"{picture}: {what}")
    return 0


def add_parser(sub: Any) -> None:
    """Add the docs-images subcommand.

    sub: the subparsers of python -m lumen_cpp (argparse's add_subparsers()).
    """
    p = sub.add_parser("docs-images", help="render every example scene to a small PNG for the README",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", default="scenes", help="the folder of scenes (default: scenes)")
    p.add_argument("--output", default=os.path.join("docs", "images"),
                   help="the folder of the pictures (default: docs/images)")
    p.add_argument("--width", type=int, default=DEFAULT_WIDTH,
                   help=f"picture width in pixels (default {DEFAULT_WIDTH}; the height keeps the scene's aspect)")
    p.add_argument("--force", action="store_true", help="render the pictures that exist too")
    p.set_defaults(run=run)


if __name__ == "__main__":  # the same as python -m lumen_cpp docs-images ...
    from lumen_cpp.__main__ import main

    sys.exit(main(["docs-images"] + sys.argv[1:]))

"""The README's pictures: every scene of scenes/ has its PNG in docs/images/ (small, 8-bit RGB)
and a row of the README's table; python -m lumen_cpp docs-images renders what is missing."""
from __future__ import annotations

import json
import re

import pytest

from lumen_cpp.docs_images import render_docs_images, scene_files
from package_env import REPO
from png_decode import decode_png

README = (REPO / "README.md").read_text(encoding="utf-8")
SCENES = scene_files(REPO / "scenes")
MAX_BYTES = 150 * 1024


def test_the_example_scenes_are_found():
    assert {p.name for p in SCENES} >= {"cornell.json", "cornell_area.json", "lights.json", "materials.json",
                                        "spheres.json"}


@pytest.mark.parametrize("scene", SCENES, ids=[p.name for p in SCENES])
def test_every_scene_has_a_small_picture(scene):
    picture = REPO / "docs" / "images" / f"{scene.stem}.png"
    assert picture.is_file(), f"{picture} is missing: python -m lumen_cpp docs-images"
    data = picture.read_bytes()
    assert len(data) < MAX_BYTES, f"{picture}: {len(data)} bytes"
    height, width, _ = decode_png(data).shape
    assert width <= 320 and height <= 320


@pytest.mark.parametrize("scene", SCENES, ids=[p.name for p in SCENES])
def test_the_readme_shows_every_scene_in_its_table(scene):
    row = re.search(rf"^\| `scenes/{re.escape(scene.name)}` \| !\[[^]]*\]\(docs/images/{re.escape(scene.stem)}\.png\) "
                    rf"\| \S.* \|$", README, re.MULTILINE)
    assert row, f"no README table row for scenes/{scene.name} with docs/images/{scene.stem}.png and a description"


def test_the_readme_links_the_format_references():
    for doc in ("docs/scene-format.md", "docs/gltf.md"):
        assert f"]({doc})" in README
        assert (REPO / doc).is_file()


SCENE = {"camera": {"eye": [0, 1, 4], "target": [0, 0.5, 0]}, "image": {"width": 80, "height": 40},
         "materials": {"white": {"model": "lambert", "kd": 0.8}},
         "objects": [{"type": "sphere", "material": "white", "center": [0, 0.6, 0], "radius": 0.8}],
         "lights": [{"type": "point", "position": [1, 3, 2], "intensity": 60}]}


@pytest.fixture
def folders(tmp_path):
    scenes, images = tmp_path / "scenes", tmp_path / "images"
    scenes.mkdir()
    images.mkdir()
    (scenes / "ball.json").write_text(json.dumps(SCENE))
    (scenes / "notes.txt").write_text("not a scene")
    return scenes, images


def test_docs_images_renders_each_scene_at_the_width_in_its_aspect(folders):
    scenes, images = folders
    assert render_docs_images(scenes, images, width=32) == [(images / "ball.png", True)]
    assert decode_png((images / "ball.png").read_bytes()).shape == (16, 32, 3)
    assert sorted(p.name for p in images.iterdir()) == ["ball.png"]


def test_docs_images_keeps_an_existing_picture_unless_forced(folders):
    scenes, images = folders
    (images / "ball.png").write_bytes(b"kept")
    assert render_docs_images(scenes, images, width=32) == [(images / "ball.png", False)]
    assert (images / "ball.png").read_bytes() == b"kept"
    render_docs_images(scenes, images, width=32, force=True)
    assert decode_png((images / "ball.png").read_bytes()).shape == (16, 32, 3)


def test_docs_images_refuses_missing_folders(tmp_path, folders):
    scenes, images = folders
    with pytest.raises(ValueError, match="no folder"):
        render_docs_images(scenes, tmp_path / "gone")
    with pytest.raises(ValueError, match="no scenes"):
        render_docs_images(images, images)

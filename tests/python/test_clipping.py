"""Triangles that cross the view volume's planes far from the eye (rasterizer.cpp clips them in
double, from the model-space vertices): a floor much larger than the far distance, a triangle
much larger than the view, and a grid of them around the eye, drawn where they are seen and
without cracks. In float, the point made on the near plane (w = 0.01) of an edge 1e6 long was
~0.05 off: its w came out negative, and the floor vanished."""
from __future__ import annotations

import numpy as np
import pytest

import lumen_cpp

SIZE = 64


def emissive(objects, camera) -> dict:
    """kd 0, emission 1, no ambient: every pixel a surface covers is exactly 1, the others 0."""
    return {"camera": camera, "image": {"width": SIZE, "height": SIZE}, "render": {"shadows": False},
            "materials": {"e": {"model": "lambert", "kd": 0.0, "emission": 1.0}},
            "objects": objects, "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": 1}]}


def covered(scene) -> np.ndarray:
    img = np.asarray(lumen_cpp.render(scene))
    assert np.all((img == 0.0) | (img == 1.0)), "a pixel neither background nor the surface"
    return img[..., 0] == 1.0


def floor(scale: float) -> dict:
    return {"type": "rectangle", "material": "e", "transform": {"scale": scale, "rotate_deg": [-90, 0, 0]}}


@pytest.mark.parametrize("scale", [1e5, 7e5, 1e6, 1e7, 1e9, 1e12])
def test_a_floor_far_larger_than_the_far_distance_is_drawn_to_it(scale):
    camera = {"eye": [0, 1.5, 6], "target": [0, 0.6, 0]}  # (near 0.01, far 1000)
    reference = covered(emissive([floor(1e4)], camera))  # already clipped at the far distance
    assert 0.5 < reference.mean() < 0.9
    got = covered(emissive([floor(scale)], camera))
    # (the far plane's crossing may move a pixel on its row)
    assert np.sum(got != reference) <= SIZE // 8, f"scale {scale:g}: {np.sum(got != reference)} pixels differ"


@pytest.mark.parametrize("size", [1e2, 1e4, 1e6, 1e8])
def test_a_triangle_much_larger_than_the_view_covers_the_view(size):
    # Its edge y = 0 runs through the middle of the image: the upper half is all triangle.
    camera = {"eye": [0, 0, 4], "target": [0, 0, 0], "far": 1e30}
    mesh = {"type": "mesh", "material": "e", "vertices": [[size, 0, 1], [-size, 0, 1], [0, size, 1]],
            "indices": [[0, 1, 2]]}
    got = covered(emissive([mesh], camera))
    assert got[: SIZE // 2].all(), f"size {size:g}: {np.sum(~got[: SIZE // 2])} pixels of the upper half missing"
    assert not got[SIZE // 2:].any()


@pytest.mark.parametrize("half", [10.0, 1e4, 1e6])
def test_a_grid_around_the_eye_has_no_cracks(half):
    # 32 x 32 quads from -half to half, the eye 1 above their middle looking along them: triangles
    # behind the eye, across the near plane and the sides. Below the horizon every pixel is floor.
    n = 32
    xs = np.linspace(-half, half, n + 1)
    X, Z = np.meshgrid(xs, xs, indexing="ij")
    vertices = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], 1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    quads = np.stack([a, a + 1, a + n + 2, a + n + 1], 1)
    indices = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]).astype(np.uint32)
    camera = {"eye": [0.3, 1, 0.2], "target": [0.3, 1, -10], "fov_deg": 60, "far": 1e8}
    got = covered(emissive([{"type": "mesh", "material": "e", "vertices": vertices, "indices": indices,
                             "two_sided": True}], camera))
    # the floor's far edge, `half` away and 1 below the eye, lies this many rows below the middle
    # (fov 60°: tan 30° is half the image's height)
    edge = (1.0 / (half + 0.2)) / np.tan(np.radians(30)) * SIZE / 2
    below = got[SIZE // 2 + int(np.ceil(edge)) + 1:]
    assert below.all(), f"half {half:g}: {np.sum(~below)} pixels below the horizon missing"
    assert not got[: SIZE // 2 - 1].any()

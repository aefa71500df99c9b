"""lumen_cpp.from_trimesh (python/lumen_cpp/trimesh_io.py): a trimesh box and icosphere, alone and
in a trimesh.Scene with its graph transforms and camera, render like the lumen dicts written by
hand; the defaults (camera framing, light); bad arguments."""
from __future__ import annotations

import math

import numpy as np
import pytest

import lumen_cpp

trimesh = pytest.importorskip("trimesh")

CAMERA = {"eye": [2.0, 1.5, 3.0], "target": [0.0, 0.0, 0.0], "fov_deg": 40}
LIGHTS = [{"type": "point", "position": [2.0, 3.0, 2.0], "intensity": 12.0},
          {"type": "directional", "direction": [-0.5, -1.0, -0.3], "irradiance": 0.5}]
MATERIALS = {"clay": {"model": "lambert", "kd": [0.7, 0.5, 0.3]}}


def scene_of(*objects):
    return {"camera": CAMERA, "image": {"width": 64, "height": 48}, "materials": MATERIALS,
            "objects": list(objects), "lights": LIGHTS}


def flat_box(extents):
    """A box by hand: 6 faces of 2 triangles, 4 vertices each, with the face's normal."""
    half = np.asarray(extents, float) / 2
    vertices, normals, indices = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u, v = np.eye(3)[(axis + 1) % 3], np.eye(3)[(axis + 2) % 3]
            if sign < 0:
                u, v = v, u  # counter-clockwise seen from outside
            base = len(vertices)
            for a, b in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
                vertices.append(half * (n + a * u + b * v))
                normals.append(n)
            indices += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return {"type": "mesh", "material": "clay", "vertices": np.array(vertices), "normals": np.array(normals),
            "indices": np.array(indices)}


def test_box_with_flat_normals_is_the_box_by_hand():
    box = trimesh.creation.box(extents=(1.0, 1.5, 0.8))
    obj = lumen_cpp.from_trimesh(box, material="clay", normals="flat")
    assert obj["vertices"].shape == (36, 3) and obj["indices"].shape == (12, 3)
    image = lumen_cpp.render(scene_of(obj))
    by_hand = lumen_cpp.render(scene_of(flat_box((1.0, 1.5, 0.8))))
    np.testing.assert_allclose(image, by_hand, rtol=1e-4, atol=1e-5)
    assert (image > 0.05).mean() > 0.15  # the box fills a good part of the frame, lit


def test_icosphere_keeps_its_vertices_and_triangles():
    ico = trimesh.creation.icosphere(subdivisions=2, radius=0.9)
    obj = lumen_cpp.from_trimesh(ico, material="clay")
    assert "normals" not in obj  # "smooth": lumen computes them
    by_hand = {"type": "mesh", "material": "clay", "vertices": ico.vertices.tolist(), "indices": ico.faces.tolist()}
    image = lumen_cpp.render(scene_of(obj))
    np.testing.assert_array_equal(image, lumen_cpp.render(scene_of(by_hand)))
    assert image[24, 32].min() > 0.05
    with_own = lumen_cpp.from_trimesh(ico, material="clay", normals="mesh")
    np.testing.assert_allclose(with_own["normals"], ico.vertex_normals)


def test_scene_with_graph_transforms_and_camera():
    box, ico = trimesh.creation.box(extents=(1, 1, 1)), trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    place_box = trimesh.transformations.compose_matrix(translate=[-0.8, 0.0, 0.0], angles=[0, 0.4, 0])
    place_ico = trimesh.transformations.compose_matrix(translate=[0.8, 0.2, -0.3], scale=[1.2, 1.2, 1.2])
    scene = trimesh.Scene()
    scene.add_geometry(box, node_name="box", transform=place_box)
    scene.add_geometry(ico, node_name="ball", transform=place_ico)
    scene.set_camera(angles=(-0.3, 0.2, 0), distance=4.0, center=(0, 0, 0), resolution=(64, 48), fov=(60, 46))
    d = lumen_cpp.from_trimesh(scene, material="clay", materials=MATERIALS, lights=LIGHTS)
    pose = scene.camera_transform
    by_hand = scene_of(
        {"type": "mesh", "material": "clay", "vertices": box.vertices, "indices": box.faces, "transform": place_box.tolist()},
        {"type": "mesh", "material": "clay", "vertices": ico.vertices, "indices": ico.faces, "transform": place_ico.tolist()})
    by_hand["camera"] = {"eye": pose[:3, 3], "target": pose[:3, 3] - pose[:3, 2], "up": pose[:3, 1], "fov_deg": 46,
                         "near": scene.camera.z_near, "far": scene.camera.z_far}
    assert d["image"] == {"width": 64, "height": 48}
    assert [o["name"] for o in d["objects"]] == ["box", "ball"]
    image = lumen_cpp.render(d)
    np.testing.assert_array_equal(image, lumen_cpp.render(by_hand))
    assert (image.max(axis=2) > 0.05).mean() > 0.05  # both lit in the frame


def test_scene_defaults_frame_the_bounds_and_light_from_the_camera():
    scene = trimesh.Scene(trimesh.creation.box(extents=(2, 1, 1)))
    d = lumen_cpp.from_trimesh(scene, normals="flat")
    radius = math.sqrt(4 + 1 + 1) / 2
    assert d["camera"]["eye"] == pytest.approx([0, 0, radius / math.sin(math.radians(20))])
    assert d["camera"]["target"] == pytest.approx([0, 0, 0])
    assert d["lights"] == [{"type": "directional", "direction": pytest.approx([0, 0, -d["camera"]["eye"][2]]),
                            "irradiance": math.pi}]
    image = lumen_cpp.render(d, width=32, height=32)
    # The front face, facing the light and the camera: Lambert kd = 0.8 under E⊥ = π gives 0.8.
    assert image[16, 16] == pytest.approx([0.8, 0.8, 0.8], rel=1e-5)


def test_bad_arguments():
    with pytest.raises(ValueError, match="normals must be one of"):
        lumen_cpp.from_trimesh(trimesh.creation.box(), normals="round")
    with pytest.raises(TypeError, match="expected a trimesh.Trimesh or trimesh.Scene, got list"):
        lumen_cpp.from_trimesh([1, 2, 3])

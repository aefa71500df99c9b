"""The memory a render keeps (the report's bytes_*, renderer.h's RenderStats) and numpy meshes
read from their own buffers (bindings.cpp's borrowable_type): every dtype and layout loads the
same scene, and the scene keeps no more than its meshes' arrays."""
from __future__ import annotations

import numpy as np
import pytest

import lumen_cpp
from lumen_cpp.bench import uv_sphere

POSITIONS, INDICES = uv_sphere(24, 13)
PARTS = ("scene", "geometry", "setup", "bvh", "tiles", "image")


def scene(vertices=POSITIONS, indices=INDICES, normals=None, uvs=None, shadows=True, size=64) -> dict:
    mesh = {"type": "mesh", "material": "m", "vertices": vertices, "indices": indices}
    if normals is not None:
        mesh["normals"] = normals
    if uvs is not None:
        mesh["uvs"] = uvs
    floor = {"type": "rectangle", "material": "m",
             "transform": {"scale": [4, 4, 1], "rotate_deg": [-90, 0, 0], "translate": [0, -1, 0]}}
    return {"camera": {"eye": [0.4, 1.5, 3.5], "target": [0, 0, 0], "fov_deg": 45},
            "image": {"width": size, "height": size}, "render": {"shadows": shadows, "spp": 1},
            "materials": {"m": {"model": "blinn_phong", "kd": [0.6, 0.5, 0.4], "ks": [0.3] * 3, "n": 20}},
            "objects": [mesh, floor],
            "lights": [{"type": "point", "position": [2, 3, 2], "intensity": [9, 9, 9]}]}


def layouts(a: np.ndarray, dtypes) -> list[tuple[str, np.ndarray]]:
    """a in each dtype, big-endian, Fortran order and as a strided view of a larger array."""
    out = [(np.dtype(t).name, a.astype(t)) for t in dtypes]
    out.append(("big-endian", a.astype(a.dtype.newbyteorder(">"))))
    out.append(("fortran", np.asfortranarray(a)))
    wide = np.repeat(a, 2, axis=0)
    out.append(("strided", wide[::2]))
    return out


REFERENCE = lumen_cpp.render(scene(POSITIONS.astype(np.float64), INDICES.astype(np.int64)))


@pytest.mark.parametrize("name,vertices", layouts(POSITIONS, (np.float32, np.float64)))
def test_vertices_of_every_float_type_and_layout_give_the_same_image(name, vertices):
    assert np.array_equal(lumen_cpp.render(scene(vertices=vertices)), REFERENCE), name


def test_half_float_vertices_are_read_at_their_own_values():
    half = POSITIONS.astype(np.float16)
    img = lumen_cpp.render(scene(vertices=half))
    assert np.array_equal(img, lumen_cpp.render(scene(vertices=half.astype(np.float64))))


@pytest.mark.parametrize("name,indices", layouts(INDICES, (np.uint32, np.int32, np.uint64, np.int64, np.uint16,
                                                            np.int16, np.float32, np.float64)))
def test_indices_of_every_type_and_layout_give_the_same_image(name, indices):
    assert np.array_equal(lumen_cpp.render(scene(indices=indices)), REFERENCE), name


@pytest.mark.parametrize("dtype", (np.int32, np.int64, np.float32))
def test_a_bad_index_in_a_borrowed_buffer_is_named(dtype):
    bad = INDICES.astype(dtype)
    bad[5, 2] = -1 if dtype != np.float32 else 0.5
    with pytest.raises(ValueError, match=r"objects\[0\]\.indices\[5\]\[2\]"):
        lumen_cpp.load_scene(scene(indices=bad))


def test_a_non_finite_vertex_in_a_borrowed_buffer_is_named():
    bad = POSITIONS.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"objects\[0\]\.vertices.*row 7"):
        lumen_cpp.load_scene(scene(vertices=bad))


def test_the_report_counts_what_the_render_keeps():
    n, t = len(POSITIONS), len(INDICES)
    _, r = lumen_cpp.render(lumen_cpp.load_scene(scene(normals=POSITIONS)), report=True)
    assert all(isinstance(r[f"bytes_{p}"], int) and r[f"bytes_{p}"] > 0 for p in PARTS), r
    rectangle = 4 * (12 + 12 + 8 + 12) + 2 * 12  # make_rectangle(): positions, normals, uvs, tangents; 2 triangles
    # the scene: the meshes' arrays and nothing more (their capacities cut to their sizes)
    assert r["bytes_scene"] == n * (12 + 12) + t * 12 + rectangle
    assert r["bytes_image"] == 64 * 64 * 3 * 4
    # the view-space geometry: at least positions, normals, UVs (the rectangle has them) and
    # clip coordinates of every vertex, and each triangle's indices and object
    vertices, triangles = n + 4, r["triangles"]
    assert triangles == t + 2
    assert r["bytes_geometry"] >= vertices * (12 + 12 + 8 + 16) + triangles * (12 + 4)
    # the BVH: its copy of the vertices and triangles, and Embree's own nodes
    assert r["bytes_bvh"] > (vertices + 1) * 12 + triangles * 12 + 16 * triangles
    assert r["bytes_setup"] >= r["raster_triangles"] * 32


def test_without_shadows_there_is_no_bvh_and_without_uvs_no_view_space_uvs():
    _, r = lumen_cpp.render(lumen_cpp.load_scene(scene(shadows=False)), report=True)
    assert r["bytes_bvh"] == 0
    no_uvs = {**scene(shadows=False), "objects": scene()["objects"][:1]}
    with_uvs = {**scene(shadows=False, uvs=POSITIONS[:, :2]), "objects": scene(uvs=POSITIONS[:, :2])["objects"][:1]}
    _, a = lumen_cpp.render(lumen_cpp.load_scene(no_uvs), report=True)
    _, b = lumen_cpp.render(lumen_cpp.load_scene(with_uvs), report=True)
    assert b["bytes_scene"] - a["bytes_scene"] == len(POSITIONS) * 8
    assert b["bytes_geometry"] - a["bytes_geometry"] >= len(POSITIONS) * 8

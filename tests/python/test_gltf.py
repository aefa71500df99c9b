"""glTF 2.0 scenes (.gltf, .glb; cpp/lumen/gltf_loader.cpp, docs/gltf.md): a file written here
(tests/python/gltf_writer.py) renders the same image as the lumen scene that docs/gltf.md says it
maps to, written out by hand in this file; the .gltf and .glb forms and the three ways of holding
an image agree bit for bit; the defaults (camera framing, light); a glTF file as an object of a
JSON scene; unsupported features are warnings; malformed files are clear errors."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import lumen_cpp
from gltf_writer import UNSIGNED_BYTE, GltfBuilder
from test_textures import checker8, write_png

W, H = 96, 64  # render size of the comparisons (the file's own is 512 x 341)


# ----------------------------------------------------------------------------- glTF math (numpy)
def quat(axis, deg):
    """A unit quaternion [x, y, z, w] turning `deg` degrees about `axis`."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    h = math.radians(deg) / 2
    return [*(axis * math.sin(h)), math.cos(h)]


def trs(translation=(0, 0, 0), rotation=(0, 0, 0, 1), scale=(1, 1, 1)):
    """glTF 2.0 §3.5.2: M = T · R · S, R from the quaternion [x, y, z, w]."""
    x, y, z, w = rotation
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * np.asarray(scale, float)
    m[:3, 3] = translation
    return m


def column_major(m):
    return np.asarray(m).T.reshape(-1).tolist()


def warn_exponent(inner, outer):
    """docs/gltf.md: the s with the KHR cone's flux, (1 − cos_i) + (cos_i − cos_o)/3, in Warn's cos^s."""
    ci, co = math.cos(inner), math.cos(outer)
    target = (1 - ci) + (ci - co) / 3
    lo, hi = 0.0, 64.0
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if (1 - co ** (mid + 1)) / (mid + 1) > target else (lo, mid)
    return lo


def lumen_material(base, metallic, roughness, kd=None):
    """docs/gltf.md's metallic-roughness → microfacet mapping."""
    base = np.asarray(base[:3], float)
    f0 = np.minimum(0.04 + (base - 0.04) * metallic, 1 - 1e-6)
    return {"model": "microfacet", "distribution": "ggx", "geometry": "smith", "form": "normalized",
            "fresnel": "schlick", "roughness": roughness ** 2, "ks": 1.0,
            "kd": kd if kd is not None else ((1 - metallic) * base).tolist(),
            "ior": ((1 + np.sqrt(f0)) / (1 - np.sqrt(f0))).tolist()}


# ----------------------------------------------------------------------------- the test scene
FLOOR_P = np.array([[-3, 0, 3], [3, 0, 3], [3, 0, -3], [-3, 0, -3]], np.float32)
FLOOR_UV = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], np.float32)  # glTF: v down from the top
FLOOR_I = np.array([0, 1, 2, 0, 2, 3])
# A tetrahedron without normals: glTF asks for flat ones.
TETRA_P = np.array([[0, 1, 0], [-0.6, 0, 0.5], [0.6, 0, 0.5], [0, 0, -0.7]], np.float32)
TETRA_I = np.array([0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2])

PARENT = dict(translation=[0.3, 0.1, -0.2], rotation=quat([0, 1, 0], 30), scale=[1.2, 1.0, 1.2])
CHILD = trs([0.5, 0.0, 0.2], quat([1, 0, 1], 10), [0.8, 0.9, 0.8])
OTHER = dict(translation=[-1.2, 0, 0.6], scale=[0.7, 0.7, 0.7])
CAMERA = dict(translation=[0.5, 2.2, 5.0], rotation=quat([1, 0, 0], -18))
POINT = dict(translation=[1.5, 3.0, 2.0])
SPOT = dict(translation=[-1.0, 2.5, 0.5], rotation=quat([1, 0, 0], -80))
SUN = dict(rotation=quat([1, 0.3, 0], -60))


def checker_png(tmp_path):
    return write_png(tmp_path / "checker.png", checker8(8, 4)).read_bytes()


def build(tmp_path, image_how="view"):
    """The glTF scene: a textured floor, a golden tetrahedron under a parent with TRS and a child
    with a matrix, a second instance with the default material, a camera, point, spot and sun."""
    b = GltfBuilder()
    img = b.add_image(checker_png(tmp_path), image_how, folder=tmp_path)
    tex = b.add_texture(img, {"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497})
    floor_mat = b.add_material(pbrMetallicRoughness={"baseColorFactor": [0.8, 0.7, 0.6, 1], "metallicFactor": 0.0,
                                                     "roughnessFactor": 0.8, "baseColorTexture": {"index": tex}})
    gold = b.add_material(pbrMetallicRoughness={"baseColorFactor": [1.0, 0.78, 0.34, 1], "metallicFactor": 1.0,
                                                "roughnessFactor": 0.4}, doubleSided=True)
    floor = b.add_mesh(FLOOR_P, FLOOR_I, normals=np.tile([0, 1, 0], (4, 1)), uvs=FLOOR_UV, material=floor_mat)
    tetra = b.add_mesh(TETRA_P, TETRA_I, material=gold, index_type=UNSIGNED_BYTE)
    plain = b.add_mesh(TETRA_P, TETRA_I)  # no material: the glTF default one
    b.add_node(mesh=floor)
    child = b.add_node(root=False, mesh=tetra, matrix=column_major(CHILD))
    b.add_node(children=[child], **PARENT)
    b.add_node(mesh=plain, **OTHER)
    b.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}]
    b.add_node(camera=0, **CAMERA)
    lights = [b.add_light(type="point", color=[1, 0.9, 0.8], intensity=30),
              b.add_light(type="spot", intensity=40, spot={"innerConeAngle": 0.2, "outerConeAngle": 0.5}),
              b.add_light(type="directional", color=[0.6, 0.7, 1.0], intensity=0.5)]
    for light, place in zip(lights, [POINT, SPOT, SUN]):
        b.add_node(extensions={"KHR_lights_punctual": {"light": light}}, **place)
    return b


def flat(p, idx):
    """Unwelded triangles with their face normals (what a glTF without NORMAL means)."""
    v = p[np.asarray(idx).reshape(-1, 3)].astype(np.float64)
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return v.reshape(-1, 3), np.repeat(n, 3, axis=0), np.arange(len(v) * 3).reshape(-1, 3)


def expected_scene(tmp_path):
    """The lumen scene docs/gltf.md maps `build` to, by hand."""
    checker_png(tmp_path)
    cam = trs(**CAMERA)
    eye = cam[:3, 3]
    tv, tn, ti = flat(TETRA_P, TETRA_I)
    tetra = {"type": "mesh", "vertices": tv, "normals": tn, "indices": ti}
    uvs = FLOOR_UV.astype(np.float64).copy()
    uvs[:, 1] = 1 - uvs[:, 1]
    kd = [0.8, 0.7, 0.6]
    floor_mat = lumen_material([0.8, 0.7, 0.6], 0.0, 0.8,
                               kd={"texture": "checker.png", "srgb": True, "scale": kd, "wrap": "repeat",
                                   "filter": "trilinear"})
    down = lambda m: (m[:3, :3] @ [0, 0, -1]) / np.linalg.norm(m[:3, :3] @ [0, 0, -1])  # noqa: E731
    return {
        "camera": {"eye": eye, "target": eye + down(cam), "up": cam[:3, :3] @ [0, 1, 0],
                   "fov_deg": math.degrees(0.7), "near": 0.1, "far": 100},
        "image": {"width": 512, "height": 341},
        "materials": {"floor": floor_mat, "gold": lumen_material([1.0, 0.78, 0.34], 1.0, 0.4),
                      "default": lumen_material([1, 1, 1], 1.0, 1.0)},
        "objects": [
            {"type": "mesh", "material": "floor", "two_sided": False, "vertices": FLOOR_P,
             "normals": np.tile([0.0, 1.0, 0.0], (4, 1)), "uvs": uvs, "indices": FLOOR_I.reshape(-1, 3)},
            dict(tetra, material="gold", two_sided=True, transform=(trs(**PARENT) @ CHILD).tolist()),
            dict(tetra, material="default", two_sided=False, transform=trs(**OTHER).tolist()),
        ],
        "lights": [
            {"type": "point", "position": POINT["translation"], "intensity": [30, 27, 24]},
            {"type": "spot", "position": SPOT["translation"], "direction": down(trs(**SPOT)), "intensity": 40,
             "cutoff_deg": math.degrees(0.5), "exponent": warn_exponent(0.2, 0.5)},
            {"type": "directional", "direction": down(trs(**SUN)), "irradiance": [0.3, 0.35, 0.5]},
        ],
    }


def assert_close(a, b):
    """The same image to float tolerance (the transforms are composed in double on one side and
    rounded from float on the other)."""
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=2e-4, atol=2e-5)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("gltf")


@pytest.fixture(scope="module")
def expected(folder):
    return lumen_cpp.render(lumen_cpp.load_scene(expected_scene(folder), base_dir=folder), width=W, height=H)


# ----------------------------------------------------------------------------- the mapping
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_renders_like_its_lumen_scene(folder, expected, suffix):
    path = build(folder).write(folder / f"scene{suffix}")
    scene = lumen_cpp.load_scene(path)
    assert (scene.width, scene.height) == (512, 341)  # the longer side 512, aspectRatio 1.5
    assert (scene.object_count, scene.light_count) == (3, 3)
    image = lumen_cpp.render(path, width=W, height=H)
    assert_close(image, expected)
    # Not a black frame: the lit floor, the checker's dark squares, a highlight on the gold.
    assert image.mean() > 0.05 and image.max() > 1.0 and (image[..., 0] < 0.01).any()


@pytest.mark.parametrize("how", ["data", "file"])
def test_images_in_data_uris_and_files_match_buffer_views(folder, expected, tmp_path, how):
    image = lumen_cpp.render(build(tmp_path, how).write(tmp_path / "scene.gltf"), width=W, height=H)
    glb = lumen_cpp.render(build(folder).write(folder / "views.glb"), width=W, height=H)
    np.testing.assert_array_equal(image, glb)


def test_spot_exponent_keeps_the_cone_flux():
    # Equal cones are a flat spot (s = 0); a soft edge concentrates the beam (s grows).
    assert warn_exponent(0.5, 0.5) == pytest.approx(0.0, abs=1e-9)
    s = warn_exponent(0.0, 0.5)
    assert (1 - math.cos(0.5) ** (s + 1)) / (s + 1) == pytest.approx((1 - math.cos(0.5)) / 3, rel=1e-9)
    assert 10 < s < 30


def test_overrides_and_render_settings(folder):
    path = build(folder).write(folder / "settings.glb")
    image = lumen_cpp.render(path, width=40, height=30, spp=4, shadows=False)
    assert image.shape == (30, 40, 3)
    scene = lumen_cpp.load_scene(path)
    assert scene.spp == 1


def test_without_camera_and_lights_defaults(tmp_path):
    """No camera: the bounding sphere seen from +z with 40°; no light: a directional light from the
    camera with E⊥ = π (docs/gltf.md)."""
    b = GltfBuilder()
    b.add_node(mesh=b.add_mesh(FLOOR_P * [1, 1, 0.5], FLOOR_I, normals=np.tile([0, 1, 0], (4, 1))),
               rotation=quat([1, 0, 0], 60))
    path = b.write(tmp_path / "bare.glb")
    m = trs(rotation=quat([1, 0, 0], 60))
    corners = np.array([[x, y, z, 1] for x in (-3, 3) for y in (0, 0) for z in (-1.5, 1.5)]) @ m.T
    lo, hi = corners[:, :3].min(0), corners[:, :3].max(0)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    d = radius / math.sin(math.radians(20))
    scene = {"camera": {"eye": centre + [0, 0, d], "target": centre, "fov_deg": 40, "near": (d - radius) / 2,
                        "far": 2 * (d + radius)},
             "materials": {"default": lumen_material([1, 1, 1], 1.0, 1.0)},
             "objects": [{"type": "mesh", "material": "default", "two_sided": False, "vertices": FLOOR_P * [1, 1, 0.5],
                          "normals": np.tile([0.0, 1.0, 0.0], (4, 1)), "indices": FLOOR_I.reshape(-1, 3),
                          "transform": m.tolist()}],
             "lights": [{"type": "directional", "direction": [0, 0, -1], "irradiance": math.pi}]}
    image = lumen_cpp.render(path, width=48, height=48)
    assert_close(image, lumen_cpp.render(scene, width=48, height=48))
    assert image[24, 24].min() > 0.05  # the centre of the frame is the lit floor


def test_gltf_as_an_object_of_a_json_scene(folder, tmp_path):
    path = build(folder).write(folder / "prop.glb")
    exp = expected_scene(folder)
    place = {"translate": [0.2, 0.0, -0.5], "rotate_deg": [0, 20, 0], "scale": 0.9}
    m = trs([0.2, 0.0, -0.5], quat([0, 1, 0], 20), [0.9] * 3)
    objects = [dict(o, transform=(m @ np.asarray(o.get("transform", np.eye(4)))).tolist()) for o in exp["objects"]]
    by_hand = dict(exp, objects=objects)
    with_gltf = dict(exp, materials={}, objects=[{"type": "gltf", "file": "prop.glb", "transform": place}])
    a = lumen_cpp.render(lumen_cpp.load_scene(with_gltf, base_dir=folder), width=W, height=H)
    assert_close(a, lumen_cpp.render(lumen_cpp.load_scene(by_hand, base_dir=folder), width=W, height=H))
    # Its lights and camera are not used: the scene's own are.
    with pytest.warns(UserWarning, match="no lights and no ambient term"):
        scene = lumen_cpp.load_scene(dict(with_gltf, lights=[]), base_dir=folder)
    assert (scene.object_count, scene.light_count) == (3, 0)


def test_strips_fans_and_quantized_uvs_read_as_lists(tmp_path):
    """A quad as a strip and as a fan draws as the triangle list glTF 2.0 §3.7.2.1 defines (every
    other strip triangle reversed; a fan around its first vertex); normalized unsigned-byte UVs
    read as value/255."""
    quad = np.array([[-1, -1, 0], [1, -1, 0], [-1, 1, 0], [1, 1, 0]], np.float32)
    n = np.tile([0, 0, 1], (4, 1))

    def render(mode, idx):
        b = GltfBuilder()
        b.add_node(mesh=b.add_mesh(quad, idx, normals=n, mode=mode))
        return lumen_cpp.render(b.write(tmp_path / f"mode{mode}.glb"), width=32, height=32)

    strip = render(5, [0, 1, 2, 3])
    np.testing.assert_array_equal(strip, render(4, [0, 1, 2, 1, 3, 2]))
    fan = render(6, [1, 3, 2, 0])
    np.testing.assert_array_equal(fan, render(4, [3, 2, 1, 2, 0, 1]))
    assert strip[16, 16].min() > 0.05 and fan[16, 16].min() > 0.05
    b = GltfBuilder()
    uv8 = b.add_accessor(np.array([[0, 255], [255, 255], [0, 0], [255, 0]]), UNSIGNED_BYTE, normalized=True)
    b.add_node(mesh=b.add_mesh(quad, [0, 1, 2, 2, 1, 3], normals=n))
    b.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = uv8
    assert lumen_cpp.load_scene(b.write(tmp_path / "uv8.glb")).object_count == 1


# ----------------------------------------------------------------------------- warnings
def test_unsupported_features_are_warnings_naming_them(tmp_path):
    b = GltfBuilder()
    mesh = b.add_mesh(TETRA_P, TETRA_I, material=b.add_material(
        alphaMode="BLEND", normalTexture={"index": 0}, pbrMetallicRoughness={"metallicFactor": 0}))
    b.doc["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": b.add_accessor(TETRA_P)}]
    b.add_node(mesh=mesh, skin=0)
    b.doc["skins"] = [{"joints": [0]}]
    b.doc["animations"] = [{"channels": [], "samplers": []}]
    b.doc["extensionsUsed"] = ["KHR_texture_transform"]
    b.doc["textures"] = [{"source": 0}]
    b.add_image(checker_png(tmp_path))
    b.doc["cameras"] = [{"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}]
    b.add_node(camera=0)
    path = b.write(tmp_path / "features.glb")
    with pytest.warns(UserWarning) as record:
        scene = lumen_cpp.load_scene(path)
    text = "\n".join(str(w.message) for w in record)
    for expected in ["animations: 1 animation(s) not supported", "skins: 1 skin(s) not supported",
                     '"KHR_texture_transform" is not supported', "materials[0].alphaMode: BLEND is not supported",
                     "materials[0].normalTexture: not supported", "meshes[0].primitives[0].targets: morph targets",
                     '"orthographic" cameras are not supported']:
        assert expected in text, (expected, text)
    assert str(path) in text
    assert scene.object_count == 1


# ----------------------------------------------------------------------------- errors
def small(tmp_path):
    b = GltfBuilder()
    b.add_node(mesh=b.add_mesh(TETRA_P, TETRA_I))
    return b


def error_of(path):
    with pytest.raises(ValueError) as e:
        lumen_cpp.load_scene(path)
    return str(e.value)


@pytest.mark.parametrize("cut", [10, 40, 200, -7])
def test_truncated_glb(tmp_path, cut):
    data = small(tmp_path).glb_bytes()
    path = tmp_path / "cut.glb"
    path.write_bytes(data[:cut])
    msg = error_of(path)
    assert msg.startswith(f"{path}: not a valid glTF file: "), msg


def test_bad_accessor_index(tmp_path):
    b = small(tmp_path)
    b.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99
    msg = error_of(b.write(tmp_path / "bad.glb"))
    assert "bad.glb: meshes[0].primitives[0].attributes.POSITION: refers to accessors[99], and the file has 2 accessors" in msg


def test_out_of_range_vertex_index(tmp_path):
    b = GltfBuilder()
    b.add_node(mesh=b.add_mesh(TETRA_P, [0, 1, 7]))
    msg = error_of(b.write(tmp_path / "range.gltf"))
    assert "range.gltf: meshes[0].primitives[0].indices: element 2 is vertex 7, out of range (POSITION has 4 vertices)" in msg


def test_accessor_overrunning_its_buffer(tmp_path):
    b = small(tmp_path)
    b.doc["accessors"][0]["count"] = 1000
    msg = error_of(b.write(tmp_path / "overrun.glb"))
    assert "overrun.glb: accessors[0]: 1000 elements of 12 bytes from byte 0 overrun bufferViews[0] (48 bytes)" in msg


def test_buffer_view_outside_its_buffer(tmp_path):
    b = small(tmp_path)
    b.doc["bufferViews"][1]["byteOffset"] = 4000
    msg = error_of(b.write(tmp_path / "view.glb"))
    assert "view.glb: bufferViews[1]: bytes 4000 to 4024 lie outside buffers[0]" in msg


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["nodes"][0].update(children=[0]), "nodes[0]: is its own ancestor: the node hierarchy has a cycle"),
    (lambda d: d["nodes"][0].update(matrix=[1] * 16), "nodes[0].matrix: is not affine"),
    (lambda d: d["meshes"][0]["primitives"][0].update(material=3), "meshes[0].primitives[0].material: refers to materials[3]"),
    (lambda d: d.update(materials=[{"pbrMetallicRoughness": {"roughnessFactor": 2}}]) or
     d["meshes"][0]["primitives"][0].update(material=0),
     "materials[0].pbrMetallicRoughness.roughnessFactor: must be in [0, 1], got 2"),
    (lambda d: d["accessors"][1].update(type="VEC2"), "meshes[0].primitives[0].indices: accessors[1] holds VEC2 elements, expected SCALAR"),
    (lambda d: d.update(cameras=[{"type": "perspective", "perspective": {"yfov": 4, "znear": 0.1}}]) or
     d["nodes"][0].update(camera=0), "cameras[0].perspective.yfov: must be in [1.7453292519943295e-08, π) radians, got 4"),
    (lambda d: d["asset"].update(version="1.0"), "asset.version"),
])
def test_malformed_files_name_the_problem(tmp_path, edit, message):
    b = small(tmp_path)
    edit(b.doc)
    msg = error_of(b.write(tmp_path / "bad.gltf"))
    assert msg.startswith(str(tmp_path / "bad.gltf") + ": ") and message in msg, msg


def test_a_node_with_two_parents_is_refused(tmp_path):
    # (each node listed twice doubles the instances below it: 40 levels of a 1.6 KB file ran out
    # of memory, an abort)
    b = small(tmp_path)
    b.doc["nodes"] = [{"children": [i + 1, i + 1]} for i in range(40)] + [{"mesh": 0}]
    b.doc["scenes"] = [{"nodes": [0]}]
    msg = error_of(b.write(tmp_path / "dag.gltf"))
    assert msg.endswith("dag.gltf: nodes[40]: is reached from nodes[39].children[0] and from nodes[39].children[1]: "
                        "a glTF node has one parent at most (glTF 2.0, 3.5.3), and is in a scene once"), msg
    # a scene that lists a node twice, or a node and its parent
    for roots in ([0, 0], [0, 1]):
        b.doc["nodes"] = [{"children": [1]}, {"mesh": 0}]
        b.doc["scenes"] = [{"nodes": roots}]
        assert "one parent at most" in error_of(b.write(tmp_path / "twice.gltf"))


def test_a_node_hierarchy_deeper_than_1000_levels_is_refused(tmp_path):
    # (each level was a call: 10,000 levels overflowed the stack, a crash)
    b = small(tmp_path)
    b.doc["nodes"] = [{"children": [i + 1]} for i in range(10000)] + [{"mesh": 0}]
    b.doc["scenes"] = [{"nodes": [0]}]
    msg = error_of(b.write(tmp_path / "deep.gltf"))
    assert msg.endswith("deep.gltf: nodes[1000]: lies deeper than 1000 levels of the node hierarchy"), msg
    b.doc["nodes"] = [{"children": [i + 1]} for i in range(999)] + [{"mesh": 0}]
    assert lumen_cpp.load_scene(b.write(tmp_path / "deep_enough.gltf")).object_count == 1


def test_a_camera_whose_node_scales_it_to_nothing_gives_way_to_the_default_framing(tmp_path):
    # (its direction was normalize(0): "camera.target[0]: must be a finite number, got -nan")
    b = small(tmp_path)
    b.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]
    b.add_node(camera=0, translation=[0, 0, 5], scale=[0, 0, 0])
    with pytest.warns(UserWarning, match=r"nodes\[1\]\.camera: its node's transform is singular"):
        sc = lumen_cpp.load_scene(b.write(tmp_path / "flat_camera.gltf"))
    img = np.asarray(lumen_cpp.render(sc, width=32, height=32))
    assert np.isfinite(img).all() and img.max() > 0


def load_in_a_subprocess(path, seconds=30):
    """load_scene(path) in a child process: its message, or a failure if it hangs."""
    code = "import sys, lumen_cpp\ntry:\n    lumen_cpp.load_scene(sys.argv[1])\nexcept ValueError as e:\n    print(e)\n"
    try:
        return subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True,
                              timeout=seconds).stdout.strip()
    except subprocess.TimeoutExpired:
        pytest.fail(f"load_scene({path}) still waits after {seconds} s")


def test_a_fifo_named_as_a_buffer_or_an_image_is_refused_not_waited_on(tmp_path):
    os.mkfifo(tmp_path / "pipe.bin")
    b = small(tmp_path)
    doc = json.loads(b.gltf_bytes())
    doc["buffers"][0]["uri"] = "pipe.bin"
    (tmp_path / "buffer.gltf").write_text(json.dumps(doc))
    msg = load_in_a_subprocess(tmp_path / "buffer.gltf")
    assert "buffer.gltf: not a valid glTF file" in msg and "pipe.bin" in msg, msg
    b.doc["meshes"][0]["primitives"][0]["material"] = b.add_material(
        pbrMetallicRoughness={"baseColorTexture": {"index": b.add_texture(b._list("images", {"uri": "pipe.bin"}))}})
    msg = load_in_a_subprocess(b.write(tmp_path / "image.gltf"))
    assert "image.gltf" in msg and "pipe.bin" in msg, msg


def test_not_json_and_missing_files(tmp_path):
    (tmp_path / "junk.gltf").write_text("{not json")
    assert error_of(tmp_path / "junk.gltf").startswith(f"{tmp_path / 'junk.gltf'}: not a valid glTF file")
    assert error_of(tmp_path / "none.glb") == f"{tmp_path / 'none.glb'}: cannot open the glTF file"
    b = small(tmp_path)
    b.doc["meshes"][0]["primitives"][0]["material"] = b.add_material(
        pbrMetallicRoughness={"baseColorTexture": {"index": b.add_texture(b._list("images", {"uri": "gone.png"}))}})
    msg = error_of(b.write(tmp_path / "tex.gltf"))
    assert 'cannot open the texture' in msg and "gone.png" in msg, msg


def test_a_json_scene_names_its_gltf_object_in_errors(tmp_path):
    (tmp_path / "junk.glb").write_bytes(b"glTF" + b"\0" * 30)
    scene = {"camera": {"eye": [0, 0, 5], "target": [0, 0, 0]}, "objects": [{"type": "gltf", "file": "junk.glb"}]}
    with pytest.raises(ValueError, match=r"^<dict>: objects\[0\]\.file: .*junk\.glb: not a valid glTF file"):
        lumen_cpp.load_scene(scene, base_dir=tmp_path)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    with pytest.raises(ValueError, match=r"scene\.json: objects\[0\]\.file: "):
        lumen_cpp.load_scene(path)


def test_values_beyond_lumens_range_name_the_gltf_node(tmp_path):
    b = GltfBuilder()
    b.add_node(mesh=b.add_mesh(TETRA_P * np.float32(1e20), TETRA_I))
    b.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]
    b.add_node(camera=0, translation=[0, 0, 5])
    msg = error_of(b.write(tmp_path / "huge.glb"))
    assert msg == f"{tmp_path / 'huge.glb'}: nodes[0] meshes[0].primitives[0].vertices[0]: not a finite number of magnitude ≤ 1e15"

"""lumen_cpp.render_many (python/lumen_cpp/batch.py): a sweep of four small scenes (a light
moving, given as dicts with numpy meshes, a JSON path, a .glb path and a loaded Scene) renders on
threads, on processes and on a local Dask cluster to the same images, bit for bit and in order,
as one by one in this process."""
from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import lumen_cpp
from gltf_writer import GltfBuilder

FLOOR = {"type": "mesh", "material": "floor", "vertices": np.array([[-2, 0, 2], [2, 0, 2], [2, 0, -2], [-2, 0, -2.0]]),
         "indices": np.array([[0, 1, 2], [0, 2, 3]])}


def sweep_scene(x):
    return {"camera": {"eye": [0, 2, 4], "target": [0, 0.3, 0]}, "image": {"width": 64, "height": 64},
            "render": {"spp": 2},
            "materials": {"floor": {"model": "lambert", "kd": 0.6},
                          "ball": {"model": "blinn_phong", "kd": [0.5, 0.1, 0.1], "ks": 0.4, "n": 40}},
            "objects": [FLOOR, {"type": "sphere", "material": "ball", "center": [0, 0.5, 0], "radius": 0.5}],
            "lights": [{"type": "point", "position": [x, 2.5, 1.0], "intensity": 10.0}]}


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batch")
    path = folder / "scene.json"
    path.write_text(json.dumps(dict(sweep_scene(0.5), objects=sweep_scene(0.5)["objects"][1:])))
    b = GltfBuilder()
    b.add_node(mesh=b.add_mesh(FLOOR["vertices"], FLOOR["indices"].reshape(-1)))
    glb = b.write(folder / "floor.glb")
    scenes = [sweep_scene(-1.5), path, glb, lumen_cpp.load_scene(sweep_scene(1.5)), lumen_cpp.load_scene(path)]
    serial = [lumen_cpp.render(s, threads=1) for s in scenes]
    return scenes, serial


def assert_same(images, serial):
    assert len(images) == len(serial)
    for a, b in zip(images, serial):
        assert a.dtype == np.float32 and a.shape == b.shape
        np.testing.assert_array_equal(a, b)
    # The light moves: the sweep's images differ from each other.
    assert not np.array_equal(serial[0], serial[3])


def test_serial_and_threads(sweep):
    scenes, serial = sweep
    assert_same(lumen_cpp.render_many(scenes, threads=1), serial)
    with ThreadPoolExecutor(2) as pool:
        assert_same(lumen_cpp.render_many(scenes, pool, threads=1), serial)


def sendable(scenes, serial):
    """The scenes (and their serial images) that can go to other processes: not a Scene loaded from a dict."""
    keep = [i for i, s in enumerate(scenes) if not (isinstance(s, lumen_cpp.Scene) and s.source == "<dict>")]
    assert len(keep) == len(scenes) - 1
    return [scenes[i] for i in keep], [serial[i] for i in keep]


def test_processes(sweep):
    scenes, serial = sweep
    portable, expected = sendable(*sweep)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert_same(lumen_cpp.render_many(portable, pool, threads=1), expected)
        with pytest.raises(TypeError, match="a Scene loaded from a dict cannot be sent to other processes"):
            lumen_cpp.render_many(scenes, pool)
        with pytest.raises(ValueError, match=r"render\(\): render.spp: must be in \[1, 1024\], got 2000"):
            lumen_cpp.render_many(portable[:1], pool, spp=2000)


def test_dask_cluster(sweep):
    distributed = pytest.importorskip("distributed")
    portable, expected = sendable(*sweep)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        images = lumen_cpp.render_many(portable, client.get_executor(), threads=1)
    assert_same(images, expected)

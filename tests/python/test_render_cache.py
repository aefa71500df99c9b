"""What renders keep from frame to frame (renderer.cpp's RenderCache): the same image whether
the buffers and the shadow BVH are fresh or kept, a BVH built again whenever the geometry seen
from the camera changes, and renders of one scene from several threads at once."""
from __future__ import annotations

import threading

import numpy as np

import lumen_cpp
from lumen_cpp.bench import sphere_grid_scene


def scene(**render):
    sc = sphere_grid_scene(3000, grid=3, size=96, lights=2, shadows=True)
    sc["render"].update(render)
    return sc


def test_a_kept_bvh_gives_the_image_a_new_one_gives():
    fresh = lumen_cpp.render(scene())  # a new Scene: everything built for this frame
    sc = lumen_cpp.load_scene(scene())
    first, r1 = lumen_cpp.render(sc, report=True)
    again, r2 = lumen_cpp.render(sc, report=True)
    assert r1["bvh_built"] and not r2["bvh_built"]
    assert np.array_equal(first, fresh) and np.array_equal(again, fresh)
    # another shading mode or sample count reuses the BVH, and equals a fresh render of it
    for overrides in ({"spp": 4}, {"shading": "gouraud"}, {"shading": "flat"}):
        img, r = lumen_cpp.render(sc, report=True, **overrides)
        assert not r["bvh_built"], overrides
        assert np.array_equal(img, lumen_cpp.render(scene(), **overrides)), overrides


def test_each_render_runs_its_own_vertex_stage_and_set_up():
    # (kept only between the passes of one quality-auto render, below: a frame costs what every
    # frame of a moving camera does)
    sc = lumen_cpp.load_scene(scene())
    for overrides in ({}, {}, {"spp": 2}, {"shading": "gouraud"}, {"width": 48, "height": 48}):
        img, r = lumen_cpp.render(sc, report=True, **overrides)
        assert r["geometry_built"] and r["setup_built"], overrides
        assert np.array_equal(img, lumen_cpp.render(scene(), **overrides)), overrides


def test_the_bvh_is_built_again_when_the_geometry_changes():
    sc = lumen_cpp.load_scene(scene())
    lumen_cpp.render(sc)
    # a smaller image: the same meshes, so the same view-space geometry
    assert not lumen_cpp.render(sc, report=True, width=48, height=48)[1]["bvh_built"]
    # a different camera is a different scene: its own cache
    moved = scene()
    moved["camera"]["eye"] = [0.5, 2.5, 3.0]
    img, r = lumen_cpp.render(lumen_cpp.load_scene(moved), report=True)
    assert r["bvh_built"] and np.array_equal(img, lumen_cpp.render(moved))
    # shadows off, then on again: the kept BVH serves, and the shadows are back
    off = lumen_cpp.render(sc, shadows=False)
    on, r = lumen_cpp.render(sc, report=True)
    assert not r["bvh_built"] and (off >= on).all() and (off > on).any()


def test_a_bvh_served_again_and_again_is_rebuilt_once_for_faster_rays_and_the_same_image():
    # (once the rays traced through the fast-built BVH would have repaid the slower build: a few
    # frames here; the image the same to the bit before and after)
    sc = lumen_cpp.load_scene(sphere_grid_scene(3000, grid=3, size=192, lights=1, shadows=True))
    first, r = lumen_cpp.render(sc, report=True)
    assert r["bvh_built"] and not r["bvh_refined"] and r["bvh_quality"] == "low"
    reports = []
    for _ in range(200):
        img, r = lumen_cpp.render(sc, report=True)
        assert np.array_equal(img, first) and not r["bvh_built"]
        reports.append(r)
        if r["bvh_quality"] == "medium":
            break
    assert reports[-1]["bvh_quality"] == "medium" and reports[-1]["bvh_refined"]
    assert sum(r["bvh_refined"] for r in reports) == 1
    img, r = lumen_cpp.render(sc, report=True)
    assert np.array_equal(img, first) and not r["bvh_refined"] and r["bvh_quality"] == "medium"
    # without shadows, no BVH to speak of
    assert lumen_cpp.render(sc, report=True, shadows=False)[1]["bvh_quality"] is None


def test_analytic_spheres_tessellated_for_another_size_rebuild_the_bvh():
    sc = {"camera": {"eye": [0, 1, 4], "target": [0, 0, 0]}, "image": {"width": 64, "height": 64},
          "materials": {"m": {"model": "lambert", "kd": [0.7, 0.7, 0.7]}},
          "objects": [{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "m"},
                      {"type": "rectangle", "material": "m", "transform": {"rotate_deg": [-90, 0, 0], "scale": 3}}],
          "lights": [{"type": "point", "position": [1, 4, 1], "intensity": [20, 20, 20]}]}
    loaded = lumen_cpp.load_scene(sc)
    assert lumen_cpp.render(loaded, report=True)[1]["bvh_built"]
    big, r = lumen_cpp.render(loaded, report=True, width=512, height=512)  # more sphere segments
    assert r["bvh_built"] and np.array_equal(big, lumen_cpp.render(sc, width=512, height=512))
    small, r = lumen_cpp.render(loaded, report=True)
    assert r["bvh_built"] and np.array_equal(small, lumen_cpp.render(sc))



def test_the_error_budgets_passes_share_the_frames_bvh():
    # The measuring passes (a quarter of the resolution) tessellate the spheres as the frame does:
    # the frame finds the BVH built (by the passes, or the frame before) and the view-space
    # geometry too (the same aspect), and makes only its own set-up. (A budget that one sample a
    # pixel misses: the passes choose the samples.)
    sc = {"camera": {"eye": [0, 1, 4], "target": [0, 0, 0]}, "image": {"width": 160, "height": 128},
          "render": {"quality": "auto", "target_error": 0.005},
          "materials": {"m": {"model": "lambert", "kd": [0.7, 0.7, 0.7]}},
          "objects": [{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "m"},
                      {"type": "rectangle", "material": "m", "transform": {"rotate_deg": [-90, 0, 0], "scale": 3}}],
          "lights": [{"type": "point", "position": [1, 4, 1], "intensity": [20, 20, 20]}]}
    loaded = lumen_cpp.load_scene(sc)
    for _ in range(2):
        img, r = lumen_cpp.render(loaded, report=True)
        assert not r["bvh_built"] and not r["geometry_built"] and r["setup_built"] and r["shadow_rays"] > 0
        assert any(c.startswith("render.tessellation_px") for c in r["choices"])
        assert any(c.startswith("render.spp: ") and not c.startswith("render.spp: 1 ") for c in r["choices"])

def test_one_scene_rendered_from_four_threads_at_once():
    sc = lumen_cpp.load_scene(scene(spp=2))
    expected = lumen_cpp.render(scene(spp=2))
    images = [None] * 4

    def work(i):
        images[i] = lumen_cpp.render(sc, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for img in images:
        assert np.array_equal(img, expected)


def test_the_planar_objects_get_a_bvh_of_their_own():
    # the Cornell box's five walls are planar (its boxes and the sphere grid's spheres are not);
    # their BVH is traced only by rays that may meet them (that the answers stay the same:
    # tests/cpp/test_shadow_rays.cpp and test_planar_occluders.cpp)
    sc = lumen_cpp.load_scene("scenes/cornell.json")
    assert lumen_cpp.render(sc, report=True, width=96, height=96)[1]["planar_occluders"] == 5
    grid = lumen_cpp.load_scene(sphere_grid_scene(3000, grid=3, size=64, lights=1, shadows=True))
    assert lumen_cpp.render(grid, report=True)[1]["planar_occluders"] == 1  # the ground
    assert lumen_cpp.render(grid, report=True, shadows=False)[1]["planar_occluders"] == 0


def test_most_of_the_sphere_grids_rays_are_decided_by_the_spheres_balls():
    # from its first frame (their bounding spheres); after the hull faces, their inner balls too
    # (that the answers stay the same: tests/cpp/test_ball_shadows.cpp)
    grid = lumen_cpp.load_scene(sphere_grid_scene(3000, grid=3, size=64, lights=1, shadows=True))
    first = lumen_cpp.render(grid, report=True)[1]
    assert 0.3 * first["shadow_rays"] < first["rays_decided_by_balls"] <= first["shadow_rays"]
    assert lumen_cpp.render(grid, report=True, shadows=False)[1]["rays_decided_by_balls"] == 0


def test_the_spheres_rays_start_past_their_own_ball():
    # the sphere grid's nine spheres each have a ball that no other enters; rays off them start
    # where they leave it (the same answers: tests/cpp/test_own_ball.cpp, test_renderer.cpp);
    # the Cornell box's two boxes too, a smaller one each
    # (once the rays have repaid finding the spheres' hull faces: a few frames)
    grid = lumen_cpp.load_scene(sphere_grid_scene(3000, grid=3, size=64, lights=1, shadows=True))
    first = lumen_cpp.render(grid, report=True)[1]
    assert first["own_balls"] == 0 and first["rays_past_own_ball"] == 0
    for _ in range(200):
        report = lumen_cpp.render(grid, report=True)[1]
        if report["own_balls"]:
            break
    assert report["own_balls"] == 9
    assert 0.2 * report["shadow_rays"] < report["rays_past_own_ball"] < report["shadow_rays"]
    off = lumen_cpp.render(grid, report=True, shadows=False)[1]
    assert off["own_balls"] == 0 and off["rays_past_own_ball"] == 0 and off["rays_decided_by_balls"] == 0
    box = lumen_cpp.load_scene("scenes/cornell.json")
    for _ in range(200):
        cornell = lumen_cpp.render(box, report=True, width=96, height=96)[1]
        if cornell["own_balls"]:
            break
    assert cornell["own_balls"] == 2 and cornell["rays_past_own_ball"] > 0


def test_a_kept_image_is_never_the_buffer_of_the_next():
    # a freed frame's memory serves the next frame of its size (pixel_buffer.h): never one that
    # is still alive, and every pixel of the reused one is written again
    sc = lumen_cpp.load_scene(scene())
    size = {"width": 512, "height": 512}  # (3 MB: frame-sized)
    first = lumen_cpp.render(sc, **size)
    kept = first.copy()
    others = [lumen_cpp.render(sc, shading=m, **size) for m in ("flat", "gouraud", "flat")]
    assert np.array_equal(first, kept)
    assert not np.array_equal(others[0], kept)
    assert len({a.ctypes.data for a in [first, *others]}) == 4
    del first, others  # (their blocks hold flat and Gouraud images)
    for _ in range(3):
        assert np.array_equal(lumen_cpp.render(sc, **size), kept)

"""render "quality": "auto" (cpp/lumen/error_budget.h): the image stays within target_error (the
relative RMSE against a converged render), the choices are reported, and bad settings are refused
naming the field. (Its speed against the fixed settings is measured in docs/atlas, not here.)"""
from __future__ import annotations

import copy
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import lumen_cpp
from lumen_binary import LUMEN

SCENES = Path(__file__).resolve().parents[2] / "scenes"
def scene_doc(name: str) -> dict:
    return json.loads((SCENES / name).read_text())


def with_budget(doc: dict, target: float) -> dict:
    d = copy.deepcopy(doc)
    d.setdefault("render", {}).update(quality="auto", target_error=target)
    return d


def relative_rmse(img, ref) -> float:
    img, ref = np.asarray(img, np.float64), np.asarray(ref, np.float64)
    return float(np.sqrt(np.mean((img - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))


SIZE = {"width": 64, "height": 64}


def chosen(report: dict, what: str) -> float:
    """The value auto chose for `what` ("render.spp: 16 (...)" -> 16.0)."""
    line = next(c for c in report["choices"] if c.startswith(what + ": "))
    return float(line.split(": ")[1].split()[0])


@pytest.fixture(scope="module")
def cornell_area_reference():
    """Converged in both the pixels' samples and the light's (its own error ~1e-3)."""
    return np.asarray(lumen_cpp.render(str(SCENES / "cornell_area.json"), spp=64, area_samples=256, **SIZE))


@pytest.mark.parametrize("target", [0.1, 0.02])
def test_auto_meets_its_budget_and_reports_its_choices(cornell_area_reference, target):
    doc = scene_doc("cornell_area.json")
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target), base_dir=SCENES), report=True,
                                   **SIZE)
    assert np.isfinite(img).all()
    err = relative_rmse(img, cornell_area_reference)
    assert err <= target, (err, report["choices"])
    # (The light seen in the image needs many pixel samples: they may take its points between them.)
    assert any(c.startswith("lights[0]: ") for c in report["choices"])
    assert chosen(report, "render.spp") >= 1
    assert 0 < report["ms_budget"] < report["ms_total"]  # the measuring passes, counted in the total


def soft_shadow_floor() -> dict:
    """A floor under a 1 x 1 light 1 above it, a box on it casting a soft shadow; the camera sees
    the floor only: little aliasing, so one sample a pixel or a few, and the light's points are
    what the budget pays for."""
    from lumen_cpp.failure_regimes import near_field_floor

    doc = near_field_floor(1.0, 16, "sampled", 48)
    doc["objects"].append({"type": "box", "material": "floor", "transform": {"scale": 0.15, "translate": [0.2, 0.15, 0]}})
    return doc


@pytest.fixture(scope="module")
def soft_shadow_reference() -> np.ndarray:
    """soft_shadow_floor() converged (64 samples a pixel, 1024 points), shared by the budgets."""
    return np.asarray(lumen_cpp.render(soft_shadow_floor(), spp=64, area_samples=1024, seed=1))


@pytest.mark.parametrize("target", [0.1, 0.03, 0.01])
def test_adaptive_shadow_sampling_meets_the_budget_where_the_pixels_need_few_samples(target, soft_shadow_reference):
    doc = soft_shadow_floor()
    reference = soft_shadow_reference
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target)), report=True)
    assert relative_rmse(img, reference) <= target, report["choices"]
    assert chosen(report, "render.spp") <= 16
    assert any(c.startswith("lights[0]: adaptive: 4 points first, ") for c in report["choices"]), report["choices"]


def test_a_bright_emitting_sphere_takes_finer_facets_than_the_lit_ones():
    # lights.json's sphere light is 18x the image's RMS level: its outline was all of the
    # tessellation's error, which a contrast of 1 underestimated 18-fold.
    doc = {"camera": {"eye": [0, 1.5, 5], "target": [0, 0.5, 0], "fov_deg": 40},
           "materials": {"m": {"model": "lambert", "kd": [0.5, 0.5, 0.5]}},
           "objects": [{"type": "rectangle", "material": "m", "transform": {"scale": 3, "rotate_deg": [-90, 0, 0]}},
                       {"type": "sphere", "center": [-0.6, 0.4, 0], "radius": 0.4, "material": "m"}],
           "lights": [{"type": "area", "shape": "sphere", "radiance": [40, 40, 40], "samples": 16,
                       "transform": {"scale": 0.12, "translate": [0.6, 0.9, 0]}}]}
    size = {"width": 96, "height": 64}
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, 0.03)), report=True, **size)
    lit = chosen(report, "render.tessellation_px")
    emitter = next(c for c in report["choices"] if ": tessellation_px " in c and "an emitting sphere" in c)
    assert float(emitter.split("tessellation_px ")[1].split()[0]) < lit / 3, report["choices"]
    fine = copy.deepcopy(doc)
    fine["render"] = {"tessellation_px": 0.01}
    reference = np.asarray(lumen_cpp.render(fine, spp=256, area_samples=64, seed=1, **size))
    assert relative_rmse(img, reference) <= 0.03, report["choices"]


def test_a_light_too_dim_for_the_budget_is_skipped():
    doc = {"camera": {"eye": [0, 2, 4], "target": [0, 0, 0], "fov_deg": 50},
           "materials": {"m": {"model": "blinn_phong", "kd": [0.6, 0.6, 0.6], "ks": [0.3, 0.3, 0.3], "n": 20}},
           "objects": [{"type": "rectangle", "material": "m", "transform": {"scale": 3, "rotate_deg": [-90, 0, 0]}},
                       {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "m"}],
           "lights": [{"type": "point", "position": [2, 3, 2], "intensity": [20, 20, 20]},
                      {"type": "point", "position": [-2, 2, 1], "intensity": [0.2, 0.2, 0.2]}]}
    size = {"width": 64, "height": 48}
    fine = dict(doc, render={"tessellation_px": 0.02})  # converged in what auto chooses
    reference = np.asarray(lumen_cpp.render(fine, spp=256, seed=1, **size))
    without = copy.deepcopy(fine)
    del without["lights"][1]
    dropped = relative_rmse(np.asarray(lumen_cpp.render(without, spp=256, seed=1, **size)), reference)
    for target, skipped in ((0.1, True), (0.01, False)):
        img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target)), report=True, **size)
        said = [c for c in report["choices"] if "skipped" in c]
        assert len(said) == int(skipped) and all(c.startswith("lights[1]: skipped") for c in said), said
        assert relative_rmse(img, reference) <= target
        if skipped:  # measured on a quarter of the area, unshadowed: near the true loss, not below it
            measured = float(said[0].split("RMS is ")[1].split()[0])
            assert 0.9 * dropped <= measured <= 2.5 * dropped, (measured, dropped)


_M = {"m": {"model": "lambert", "kd": [0.5, 0.5, 0.5]}}
_FLOOR = {"type": "rectangle", "material": "m", "transform": {"scale": 3, "rotate_deg": [-90, 0, 0]}}
_CAM = {"eye": [0, 2, 4], "target": [0, 0, 0], "fov_deg": 50}
DEGENERATE = {
    "no lights, ambient": {"objects": [_FLOOR], "ambient": [0.2, 0.2, 0.2]},
    "no lights, black": {"objects": [_FLOOR]},
    "a lone sphere light": {"objects": [], "lights": [
        {"type": "area", "shape": "sphere", "radiance": [5, 5, 5], "transform": {"scale": 0.3}}]},
    "an emitter behind the camera": {"objects": [_FLOOR], "lights": [
        {"type": "area", "shape": "rectangle", "radiance": [5, 5, 5], "transform": {"translate": [0, 2, 6]}}]},
    "two lights of 1e-9 W/sr": {"objects": [_FLOOR], "lights": [
        {"type": "point", "position": [0, 2, 0], "intensity": [1e-9] * 3},
        {"type": "point", "position": [1, 2, 0], "intensity": [1e-9] * 3}]},
    "a sphere light through the floor": {"objects": [_FLOOR], "lights": [
        {"type": "area", "shape": "sphere", "radiance": [50, 50, 50], "transform": {"scale": 0.2}}]},
}


def test_the_budget_holds_over_seeds_where_two_samples_err_more_than_one():
    """scenes/cornell.json at 128², budget 0.03: one centred sample errs 0.029, two 0.040-0.042
    (off the centre, stratified along one axis); auto takes 1 or 4, never 2, at every seed."""
    doc = scene_doc("cornell.json")
    scene = lumen_cpp.load_scene(doc, base_dir=SCENES)
    ref = lumen_cpp.render(scene, width=128, height=128, spp=256, seed=0)
    auto = lumen_cpp.load_scene(with_budget(doc, 0.03), base_dir=SCENES)
    for seed in range(1, 5):
        img, report = lumen_cpp.render(auto, report=True, width=128, height=128, seed=seed)
        assert chosen(report, "render.spp") != 2
        assert relative_rmse(img, ref) <= 0.03, seed


@pytest.mark.parametrize("name", sorted(DEGENERATE))
@pytest.mark.filterwarnings("ignore:.*only emission will show")  # (the black scene's, expected)
def test_auto_stays_finite_on_degenerate_scenes(name):
    # Black images, lights that reach nothing, frames of a pixel: the measuring passes divide by
    # the image's level and by their own sizes.
    doc = {"camera": _CAM, "materials": _M, **DEGENERATE[name]}
    for target in (0.5, 0.01, 1e-4):
        for w, h in ((1, 1), (3, 2), (48, 32)):
            img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target)), report=True,
                                           width=w, height=h)
            assert img.shape == (h, w, 3) and np.isfinite(img).all(), (target, w, h)
            assert np.isfinite(report["ms_budget"]) and chosen(report, "render.spp") >= 1


def test_a_tighter_budget_gives_a_smaller_error(cornell_area_reference):
    doc = scene_doc("cornell_area.json")
    errors = []
    for target in (0.1, 0.01):
        img = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target), base_dir=SCENES), **SIZE)
        errors.append(relative_rmse(img, cornell_area_reference))
    assert errors[1] < errors[0], errors


def test_fresnel_is_schlicks_only_where_its_error_is_within_the_budget():
    glass = {"model": "microfacet", "distribution": "ggx", "roughness": 0.3, "ior": 2.0, "kd": [0.2] * 3}
    doc = {"camera": {"eye": [0, 0, 3], "target": [0, 0, 0], "fov_deg": 40},
           "materials": {"glass": glass},
           "objects": [{"type": "sphere", "radius": 1, "material": "glass"}],
           "lights": [{"type": "point", "position": [2, 2, 3], "intensity": [10, 10, 10]}]}
    chose = {}
    for target in (0.1, 0.5):  # Fresnel's share is 0.4·ε; Schlick's largest relative error at η = 2 is 0.14
        report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target)), report=True, width=32,
                                  height=32)[1]
        chose[target] = next(c for c in report["choices"] if c.startswith("materials[0]"))
    assert "exact Fresnel" in chose[0.1] and "Schlick's Fresnel" in chose[0.5], chose
    assert "0.14" in chose[0.5]  # the measured largest error is reported


def test_a_lone_sphere_needs_no_shadow_rays():
    doc = {"camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "fov_deg": 40},
           "materials": {"m": {"model": "lambert", "kd": [0.7, 0.7, 0.7]}},
           "objects": [{"type": "sphere", "radius": 1, "material": "m"}],
           "lights": [{"type": "point", "position": [3, 2, 3], "intensity": [20, 20, 20]}]}
    auto, a_report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, 0.01)), report=True, **SIZE)
    same = dict(doc, render={"tessellation_px": chosen(a_report, "render.tessellation_px")})
    fixed, f_report = lumen_cpp.render(lumen_cpp.load_scene(same), report=True,
                                       spp=int(chosen(a_report, "render.spp")), **SIZE)
    assert f_report["shadow_rays"] > 0 and a_report["shadow_rays"] == 0
    assert any(c.startswith("shadows: no BVH") for c in a_report["choices"])
    # The sphere shadows none of itself that N·L does not already darken.
    assert relative_rmse(auto, fixed) < 1e-3


def test_tessellation_px_sets_the_spheres_facets():
    doc = scene_doc("spheres.json")
    counts = []
    for px in (0.1, 0.5, 2.0):
        d = copy.deepcopy(doc)
        d.setdefault("render", {})["tessellation_px"] = px
        scene = lumen_cpp.load_scene(d, base_dir=SCENES)
        counts.append(lumen_cpp.render(scene, report=True, width=512, height=512)[1]["triangles"])
    assert counts[0] > counts[1] > counts[2], counts


@pytest.mark.parametrize("render, field", [
    ({"quality": "best"}, "render.quality"),
    ({"quality": "auto", "target_error": 0.0}, "render.target_error"),
    ({"quality": "auto", "target_error": 2}, "render.target_error"),
    ({"quality": "auto", "area_samples": 16}, "area_samples"),
    ({"tessellation_px": -1}, "render.tessellation_px"),
])
def test_bad_settings_name_the_field(render, field):
    doc = scene_doc("cornell_area.json")
    doc["render"] = {**doc.get("render", {}), **render}
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        lumen_cpp.load_scene(doc, base_dir=SCENES)


@pytest.mark.skipif(LUMEN is None, reason="the lumen binary is not built")
def test_the_binary_reports_the_choices(tmp_path):
    path = tmp_path / "auto.json"
    doc = with_budget(scene_doc("cornell_area.json"), 0.05)
    path.write_text(json.dumps(doc).replace('"file": "', f'"file": "{SCENES}/'))
    p = subprocess.run([LUMEN, str(path), "-o", str(tmp_path / "out.png"), "--width", "48", "--height", "48",
                        "--report"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "lumen: chose lights[0]: " in p.stderr and "lumen: chose render.spp: " in p.stderr


def test_a_plane_under_a_polygonal_light_takes_the_closed_form():
    from lumen_cpp.failure_regimes import near_field_floor

    # The near field, where 16 points err by ~80% (test_failure_regimes.py): nothing can occlude a
    # lone plane, so the budget takes Lambert's closed form, even over "method": "sampled".
    exact = lumen_cpp.render(lumen_cpp.load_scene(near_field_floor(0.05, 16, "exact", 32)))
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(near_field_floor(0.05, 16, "sampled", 32), 0.01)),
                                   report=True)
    assert report["shadow_rays"] == 0
    assert any(c.startswith("shadows: no BVH") for c in report["choices"])
    assert relative_rmse(img, exact) < 1e-6


def test_one_sample_a_pixel_is_chosen_from_the_frame_itself():
    """Without sampled lights, the frame comes first at one sample a pixel (a probe of its tiles,
    then the rest), its error estimated from its own second differences: scenes/cornell.json at
    128², whose one-sample error is 0.029, keeps that frame at 0.1 (the same image as a plain
    one-sample render); at 0.01 it is over the budget and the passes choose. Progress never goes
    back."""
    doc = scene_doc("cornell.json")
    scene = lumen_cpp.load_scene(doc, base_dir=SCENES)
    size = {"width": 128, "height": 128}
    ref = lumen_cpp.render(scene, spp=256, seed=0, **size)
    for target in (0.1, 0.01):
        fractions = []
        img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, target), base_dir=SCENES), report=True,
                                       seed=1, progress=lambda f: fractions.append(f) or True, **size)
        line = next(c for c in report["choices"] if c.startswith("render.spp: "))
        assert relative_rmse(img, ref) <= target, line
        assert fractions == sorted(fractions) and fractions[-1] == 1.0
        if target == 0.1:
            assert line.startswith("render.spp: 1 (the one-sample frame's second differences put its error at "), line
            assert line.endswith(", within 0.1)"), line
            assert np.array_equal(img, lumen_cpp.render(scene, spp=1, seed=1, **size))
            assert report["ms_budget"] < 0.5 * report["ms_total"]
        else:
            assert chosen(report, "render.spp") > 4 and "second differences put its error at" in line, line
            assert ", over 0.01" in line, line
    # A frame under 16 pixels a side has too few differences to judge itself: the passes choose.
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, 0.1), base_dir=SCENES), report=True,
                                   width=12, height=12)
    assert np.isfinite(img).all() and "second differences" not in " ".join(report["choices"])


def test_the_passes_curve_is_capped_by_the_one_sample_frames_own_estimate():
    """The measuring passes, at a quarter of the resolution, overestimate the aliasing of a room of
    axis-aligned edges (scenes/cornell.json at 192²: e₁ 0.036 for 0.022, 24 samples a pixel where
    16 meet 0.003): where they ask for 16 or more, the whole one-sample frame's own estimate scales
    their curve down. The budget still holds against a 256-sample reference, with fewer samples."""
    doc = scene_doc("cornell.json")
    scene = lumen_cpp.load_scene(doc, base_dir=SCENES)
    size = {"width": 192, "height": 192}
    ref = lumen_cpp.render(scene, spp=256, seed=0, **size)
    img, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(doc, 0.003), base_dir=SCENES), report=True,
                                   seed=1, **size)
    line = next(c for c in report["choices"] if c.startswith("render.spp: "))
    assert "the curve scaled by" in line and "to the one-sample frame's own estimate" in line, line
    scale = float(line.split("the curve scaled by ")[1].split()[0])
    assert 0.5 < scale < 1.0, line
    assert relative_rmse(img, ref) <= 0.003, line
    assert chosen(report, "render.spp") < 24, line  # (the passes alone: 24)


def _speck(width: int, radius: float) -> dict:
    """An emitting sphere `radius` across at the centre of a black frame, off every pixel centre."""
    return {"camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "fov_deg": 40},
            "image": {"width": width, "height": width},
            "materials": {"m": {"model": "lambert", "kd": 0, "emission": 5}},
            "objects": [{"type": "sphere", "radius": radius, "center": [0.013, 0.021, 0], "material": "m"}],
            "lights": []}


@pytest.mark.filterwarnings("ignore:.*only emission will show")  # (the speck's, expected)
def test_an_object_between_the_pixel_centres_is_not_left_out():
    """A sphere 1.4 px across in a 16² frame falls between every pixel centre: its one-sample frame
    is black, which is not judged by itself (an object under 2 px wide); the passes, with the
    emitters' closed form against the level the sphere gives the image, take enough samples.
    (The frame was kept, black: a relative error of 1.)"""
    ref = lumen_cpp.render(_speck(16, 0.1), spp=1024, seed=3)
    img, report = lumen_cpp.render(with_budget(_speck(16, 0.1), 0.1), report=True, seed=1)
    line = next(c for c in report["choices"] if c.startswith("render.spp: "))
    assert "not judged by itself" in line and chosen(report, "render.spp") > 1, line
    assert img.max() > 0 and relative_rmse(img, ref) <= 0.1, line
    # At 64², a sphere 1.7 px across that the passes miss too: the closed form alone sees it.
    ref = lumen_cpp.render(_speck(64, 0.05), spp=1024, seed=3)
    img, report = lumen_cpp.render(with_budget(_speck(64, 0.05), 0.3), report=True, seed=1)
    assert "the emitting spheres' outlines err by" in " ".join(report["choices"])
    assert relative_rmse(img, ref) <= 0.3


def test_the_frames_estimate_does_not_depend_on_the_radiance_scale():
    """The second differences are summed over each tile's largest value: scenes/cornell.json with
    its light and ambient 1e-25 to 1e20 times as bright chooses as at 1 (its squares overflowed
    float at 1e18, and underflowed at 1e-25: "error at 0", the frame kept)."""
    doc = scene_doc("cornell.json")
    lines = []
    for k in (1.0, 1e-25, 1e18, 1e20):
        d = copy.deepcopy(doc)
        d["lights"][0]["intensity"] = [4.0 * k] * 3
        d["ambient"] = [0.03 * k] * 3
        _, report = lumen_cpp.render(lumen_cpp.load_scene(with_budget(d, 0.01), base_dir=SCENES), report=True,
                                     width=128, height=128, seed=1)
        lines.append(next(c for c in report["choices"] if c.startswith("render.spp: ")))
    assert all(line == lines[0] for line in lines), lines
    assert "nan" not in lines[0] and chosen({"choices": lines}, "render.spp") > 1


def test_progress_reaches_one_only_when_the_kept_frame_is_done():
    """A 128² frame is probed whole; where the passes then choose more samples, it is not done:
    progress reaches 1.0 once, at the end, and a False there still cancels."""
    auto = lumen_cpp.load_scene(with_budget(scene_doc("cornell.json"), 0.01), base_dir=SCENES)
    fractions = []
    lumen_cpp.render(auto, width=128, height=128, seed=1, progress=lambda f: fractions.append(f) or True)
    assert fractions == sorted(fractions) and fractions.count(1.0) == 1 and fractions[-1] == 1.0, fractions
    for quality in (0.1, 0.01):  # the one-sample frame kept, and not
        auto = lumen_cpp.load_scene(with_budget(scene_doc("cornell.json"), quality), base_dir=SCENES)
        with pytest.raises(lumen_cpp.RenderCancelled):
            lumen_cpp.render(auto, width=128, height=128, seed=1, progress=lambda f: f < 1.0)


def test_area_samples_and_auto_exclude_each_other_as_a_render_override():
    auto = lumen_cpp.load_scene(with_budget(scene_doc("cornell_area.json"), 0.1), base_dir=SCENES)
    with pytest.raises(ValueError, match=r"render\(\): render.area_samples: .*exclude each other"):
        lumen_cpp.render(auto, area_samples=4, width=32, height=32)

"""Image files: EXR floats read back bit for bit (from save_image, the binary and python -m
lumen_cpp), PNG exposure and tone curves against their formulas, the scene's image.exposure and
image.tonemap, and the errors that name the field."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import lumen_cpp
from lumen_binary import LUMEN
from png_decode import decode_png

OpenEXR = pytest.importorskip("OpenEXR")  # PyPI's OpenEXR reads the files back (the test extra)

SCENE = {
    "camera": {"eye": [0, 1, 4], "target": [0, 0.5, 0], "fov_deg": 45},
    "image": {"width": 48, "height": 36},
    "materials": {"white": {"model": "lambert", "kd": 0.8}, "shiny": {"model": "phong", "kd": 0.3, "ks": 0.6, "n": 20}},
    "objects": [
        {"type": "rectangle", "material": "white", "transform": {"rotate_deg": [-90, 0, 0], "scale": 4}},
        {"type": "sphere", "material": "shiny", "center": [0, 0.6, 0], "radius": 0.6},
    ],
    "lights": [{"type": "point", "position": [1, 3, 2], "intensity": 60}],  # bright: values > 1
}
CURVES = ["clamp", "reinhard", "aces"]


def read_exr(path) -> np.ndarray:
    with OpenEXR.File(str(path), separate_channels=True) as f:
        channels = f.channels()
        assert sorted(channels) == ["B", "G", "R"]
        return np.dstack([channels[c].pixels for c in "RGB"])


def srgb8(display: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 on [0, 1], 8 bits, in float64."""
    c = np.clip(display, 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.round(s * 255).astype(np.uint8)


def tone_curve(x: np.ndarray, name: str) -> np.ndarray:
    """The curves of docs/scene-format.md (Output), for finite x ≥ 0, in float64."""
    if name == "reinhard":
        return x / (1 + x)
    if name == "aces":
        return np.minimum(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 1.0)
    return np.minimum(x, 1.0)


def run(cmd):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=60)


def run_module(*args):
    return run([sys.executable, "-m", "lumen_cpp", "render", *args])


@pytest.fixture(scope="module")
def rendered():
    return lumen_cpp.render(SCENE)


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(SCENE))
    return path


# ----------------------------------------------------------------------------- EXR
def test_exr_round_trips_the_floats_exactly(tmp_path):
    values = np.array([0.0, 1.0, 1.5, 23.0, 1e-30, 3e38, -0.25, 1e-40, 0.18, 1000.0, 0.5, 7.0], np.float32)
    image = np.resize(values, (4, 5, 3)).astype(np.float32)
    lumen_cpp.save_image(image, tmp_path / "a.exr")
    back = read_exr(tmp_path / "a.exr")
    assert back.dtype == np.float32 and back.shape == (4, 5, 3)
    assert np.array_equal(back, image)
    assert back[0, 1, 0] == np.float32(23.0) and back[0, 0, 0] == 0.0  # row 0 at the top: pixel (1, 0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.exr"]


def test_exr_of_a_render(rendered, tmp_path):
    assert rendered.max() > 1.0 and (rendered == 0).any(), "the test needs values above 1 and zeros"
    lumen_cpp.save_image(rendered, tmp_path / "r.EXR")
    assert np.array_equal(read_exr(tmp_path / "r.EXR"), rendered)


def test_exr_from_the_binary_and_the_module(rendered, scene_file, tmp_path):
    r = run([LUMEN, scene_file, "-o", tmp_path / "b.exr"])
    assert r.returncode == 0, r.stderr
    r = run_module(scene_file, "-o", tmp_path / "m.exr")
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_exr(tmp_path / "b.exr"), rendered)
    assert np.array_equal(read_exr(tmp_path / "m.exr"), rendered)


# ----------------------------------------------------------------------------- PNG tone mapping
@pytest.mark.parametrize("tonemap", CURVES)
@pytest.mark.parametrize("exposure", [0.0, -1.5, 2.0])
def test_png_follows_the_formulas(tmp_path, exposure, tonemap):
    x = np.geomspace(1e-4, 1e4, 48 * 3).astype(np.float32)
    image = np.concatenate([x, [0.0, 0.5, 1.0, 3.0, 1e30, -1.0]]).astype(np.float32)
    image = np.resize(image, (5, 30, 3)).astype(np.float32)
    lumen_cpp.save_image(image, tmp_path / "t.png", exposure=exposure, tonemap=tonemap)
    got = decode_png((tmp_path / "t.png").read_bytes())
    expected = srgb8(tone_curve(np.maximum(image.astype(np.float64), 0) * 2.0 ** exposure, tonemap))
    assert got.shape == image.shape
    assert np.array_equal(got, expected), f"{np.count_nonzero(got != expected)} values differ"


def test_png_known_values(tmp_path):
    """0.5 on the display scale is sRGB 188: reinhard(1) = 1/2, 2^-1 · 1, 2^2 · 0.125."""
    one = np.ones((1, 1, 3), np.float32)
    for image, kw in [(one, {"tonemap": "reinhard"}), (one, {"exposure": -1}), (one / 8, {"exposure": 2})]:
        lumen_cpp.save_image(image, tmp_path / "k.png", **kw)
        assert decode_png((tmp_path / "k.png").read_bytes()).tolist() == [[[188, 188, 188]]], kw
    lumen_cpp.save_image(one, tmp_path / "k.png", tonemap="aces")  # 2.54 / 3.16 = 0.8038 → 232
    assert decode_png((tmp_path / "k.png").read_bytes()).tolist() == [[[232, 232, 232]]]
    nan = np.full((1, 1, 3), np.nan, np.float32)
    inf = np.full((1, 1, 3), np.inf, np.float32)
    for tonemap in CURVES:  # NaN → black, +inf → white, whatever the curve
        lumen_cpp.save_image(np.concatenate([nan, inf], axis=1), tmp_path / "s.png", tonemap=tonemap)
        assert decode_png((tmp_path / "s.png").read_bytes()).tolist() == [[[0, 0, 0], [255, 255, 255]]]


def test_default_png_is_the_clamp(rendered, tmp_path):
    lumen_cpp.save_image(rendered, tmp_path / "d.png")
    lumen_cpp.save_image(rendered, tmp_path / "c.png", exposure=0, tonemap="clamp")
    assert (tmp_path / "d.png").read_bytes() == (tmp_path / "c.png").read_bytes()
    assert np.array_equal(decode_png((tmp_path / "d.png").read_bytes()), srgb8(rendered.astype(np.float64)))


def test_scene_settings_reach_every_writer(rendered, tmp_path):
    """image.exposure / image.tonemap in the scene, the flags, and save_image's arguments give the
    same PNG, from the binary, python -m lumen_cpp and the API."""
    scene = {**SCENE, "image": {**SCENE["image"], "exposure": -1.5, "tonemap": "aces"}}
    path = tmp_path / "tm.json"
    path.write_text(json.dumps(scene))
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps(SCENE))
    outputs = {
        "binary, scene": [LUMEN, path, "-o", tmp_path / "1.png"],
        "binary, flags": [LUMEN, plain, "-o", tmp_path / "2.png", "--exposure", "-1.5", "--tonemap", "aces"],
        "module, scene": [sys.executable, "-m", "lumen_cpp", "render", path, "-o", tmp_path / "3.png"],
        "module, flags": [sys.executable, "-m", "lumen_cpp", "render", plain, "-o", tmp_path / "4.png",
                          "--exposure", "-1.5", "--tonemap", "aces"],
    }
    for what, cmd in outputs.items():
        r = run(cmd)
        assert r.returncode == 0, (what, r.stderr)
    image = lumen_cpp.render(scene)
    assert (image.exposure, image.tonemap) == (-1.5, "aces")
    lumen_cpp.save_image(image, tmp_path / "5.png")  # the Image's own settings
    lumen_cpp.save_image(rendered, tmp_path / "6.png", exposure=-1.5, tonemap="aces")
    pngs = [(tmp_path / f"{i}.png").read_bytes() for i in range(1, 7)]
    assert all(p == pngs[0] for p in pngs), [p == pngs[0] for p in pngs]
    expected = srgb8(tone_curve(rendered.astype(np.float64) * 2.0 ** -1.5, "aces"))
    assert np.array_equal(decode_png(pngs[0]), expected)
    # Flags override the scene: back to the clamp.
    r = run([LUMEN, path, "-o", tmp_path / "7.png", "--exposure", "0", "--tonemap", "clamp"])
    assert r.returncode == 0, r.stderr
    lumen_cpp.save_image(rendered, tmp_path / "8.png")
    assert (tmp_path / "7.png").read_bytes() == (tmp_path / "8.png").read_bytes() != pngs[0]


def test_linear_files_ignore_the_scene_settings(rendered, tmp_path):
    scene = {**SCENE, "image": {**SCENE["image"], "exposure": 3, "tonemap": "reinhard"}}
    image = lumen_cpp.render(scene)
    lumen_cpp.save_image(image, tmp_path / "x.exr")
    lumen_cpp.save_image(image, tmp_path / "x.npy")
    assert np.array_equal(read_exr(tmp_path / "x.exr"), rendered)
    assert np.array_equal(np.load(tmp_path / "x.npy"), rendered)


# ----------------------------------------------------------------------------- errors
CURVE_ERROR = 'unknown value "foo" (expected one of "clamp", "reinhard", "aces")'


@pytest.mark.parametrize("kw,message", [
    ({"tonemap": "foo"}, f"save_image(): tonemap: {CURVE_ERROR}"),
    ({"tonemap": "ACES"}, 'save_image(): tonemap: unknown value "ACES"'),
    ({"exposure": 100}, "save_image(): exposure: must be in [-64, 64], got 100"),
    ({"exposure": -65.5}, "save_image(): exposure: must be in [-64, 64], got -65.5"),
    ({"exposure": float("nan")}, "save_image(): exposure: must be in [-64, 64], got nan"),
])
def test_save_image_bad_settings(rendered, tmp_path, kw, message):
    with pytest.raises(ValueError) as e:
        lumen_cpp.save_image(rendered, tmp_path / "x.png", **kw)
    assert str(e.value).startswith(message), str(e.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["x.exr", "x.npy"])
def test_settings_for_a_linear_file_are_an_error(rendered, tmp_path, name):
    with pytest.raises(ValueError, match=r"exposure and tonemap shape 8-bit output: write a \.png"):
        lumen_cpp.save_image(rendered, tmp_path / name, tonemap="aces")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("image,message", [
    ({"tonemap": "foo"}, f"<dict>: image.tonemap: {CURVE_ERROR}"),
    ({"tonemap": 3}, "<dict>: image.tonemap: must be a string"),
    ({"exposure": 65}, "<dict>: image.exposure: must be in [-64, 64], got 65"),
    ({"exposure": "up"}, "<dict>: image.exposure: must be a number"),
])
def test_scene_bad_settings(image, message):
    with pytest.raises(ValueError) as e:
        lumen_cpp.load_scene({**SCENE, "image": image})
    assert str(e.value).startswith(message), str(e.value)


@pytest.mark.parametrize("args,message", [
    (["--tonemap", "foo"], f"--tonemap: {CURVE_ERROR}"),
    (["--exposure", "100"], "--exposure: must be in [-64, 64], got 100"),
    (["--exposure", "nan"], "--exposure: must be in [-64, 64], got nan"),
], ids=["tonemap", "exposure", "nan"])
def test_binary_bad_flags(scene_file, tmp_path, args, message):
    out = tmp_path / "x.png"
    r = run([LUMEN, scene_file, "-o", out, *args])
    assert r.returncode == 1, r.stderr
    assert r.stderr.strip().splitlines() == [f"lumen: error: {message}"], r.stderr
    assert not out.exists()


def test_binary_bad_scene_setting_and_linear_output(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({**SCENE, "image": {"tonemap": "foo"}}))
    r = run([LUMEN, path, "-o", tmp_path / "x.png"])
    assert r.returncode == 1 and f"lumen: error: {path}: image.tonemap: {CURVE_ERROR}" in r.stderr, r.stderr
    path.write_text(json.dumps(SCENE))
    for cmd in ([LUMEN, path], [sys.executable, "-m", "lumen_cpp", "render", path]):
        r = run([*cmd, "-o", tmp_path / "x.exr", "--exposure", "1"])
        assert r.returncode == 1, r.stderr
        assert "--exposure and --tonemap shape 8-bit output: write a .png" in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]


def test_module_bad_flags(scene_file, tmp_path):
    r = run_module(scene_file, "-o", tmp_path / "x.png", "--tonemap", "foo")
    assert r.returncode == 2 and "--tonemap: invalid choice: 'foo'" in r.stderr, r.stderr
    r = run_module(scene_file, "-o", tmp_path / "x.png", "--exposure", "100")
    assert r.returncode == 2 and "--exposure: must be in [-64, 64], got 100" in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.json"]

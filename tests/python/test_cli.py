"""The command lines: the `lumen` binary and `python -m lumen_cpp render` against lumen_cpp.render,
bit for bit; their options; determinism over thread counts and seeds."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lumen_cpp
from lumen_binary import LUMEN

assert LUMEN, "the lumen binary is neither beside sys.executable nor on PATH"

SCENE = {
    "camera": {"eye": [0.5, 3.0, 6.0], "target": [0.0, 0.6, 0.0], "up": [0, 1, 0], "fov_deg": 40},
    "image": {"width": 120, "height": 90},
    "render": {"shading": "phong", "shadows": True, "spp": 1, "seed": 0, "threads": 0},
    "ambient": [0.02, 0.02, 0.03],
    "materials": {
        "floor": {"model": "lambert", "kd": [0.7, 0.7, 0.6]},
        "shiny": {"model": "phong", "ka": [0.1, 0.0, 0.0], "kd": [0.6, 0.1, 0.1], "ks": [0.5, 0.5, 0.5], "n": 40},
        "blinn": {"model": "blinn_phong", "kd": [0.1, 0.3, 0.7], "ks": [0.4, 0.4, 0.4], "n": 60},
    },
    "objects": [
        {"type": "rectangle", "material": "floor", "transform": {"rotate_deg": [-90, 0, 0], "scale": 5}},
        {"type": "box", "material": "blinn", "transform": {"translate": [-1.0, 0.5, -0.5], "rotate_deg": [0, 25, 0], "scale": 0.5}},
        {"type": "sphere", "center": [0.8, 0.7, 0.3], "radius": 0.7, "material": "shiny"},
        {"type": "mesh", "material": "blinn",
         "vertices": [[-0.5, 1.2, 1.0], [0.5, 1.2, 1.0], [0.0, 2.0, 0.8]],
         "indices": [[0, 1, 2]]},
    ],
    "lights": [
        {"type": "point", "position": [2.0, 4.0, 2.0], "intensity": [25.0, 25.0, 25.0]},
        {"type": "directional", "direction": [-0.3, -1.0, -0.5], "irradiance": [0.4, 0.4, 0.5]},
    ],
}


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(SCENE))
    return path


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60, **kw)


def run_binary(scene, out, *args):
    r = run([LUMEN, str(scene), "-o", str(out), *args])
    assert r.returncode == 0, f"lumen failed ({r.returncode}): {r.stderr}"
    return np.load(out), r


def run_module(scene, out, *args):
    r = run([sys.executable, "-m", "lumen_cpp", "render", str(scene), "-o", str(out), *args])
    assert r.returncode == 0, f"python -m lumen_cpp failed ({r.returncode}): {r.stderr}"
    return np.load(out), r


def assert_identical(a, b, what=""):
    assert a.dtype == np.float32 and b.dtype == np.float32, (a.dtype, b.dtype)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    assert np.array_equal(a, b), f"{what}: {np.count_nonzero((a != b).any(-1))} pixels differ, max |Δ| {np.abs(a - b).max()}"


# ----------------------------------------------------------------------------- the same image three ways
def test_binary_module_and_api_give_the_same_image(scene_file, tmp_path):
    a, _ = run_binary(scene_file, tmp_path / "a.npy")
    b, _ = run_module(scene_file, tmp_path / "b.npy")
    c = lumen_cpp.render(str(scene_file))
    d = lumen_cpp.render(SCENE)
    assert a.shape == (90, 120, 3)
    assert a.max() > 0.05 and (a.sum(-1) > 0).mean() > 0.5, "the image must show the scene"
    assert_identical(a, b, "binary vs python -m")
    assert_identical(a, c, "binary vs lumen_cpp.render(path)")
    assert_identical(a, d, "binary vs lumen_cpp.render(dict)")


def test_binary_and_module_take_gltf(tmp_path):
    from test_gltf import build

    path = build(tmp_path).write(tmp_path / "scene.glb")
    a, r = run_binary(path, tmp_path / "a.npy", "--width", "48", "--height", "32")
    b, _ = run_module(path, tmp_path / "b.npy", "--width", "48", "--height", "32")
    assert_identical(a, lumen_cpp.render(path, width=48, height=32), "binary vs lumen_cpp.render(glb)")
    assert_identical(a, b, "binary vs python -m")
    assert a.max() > 0.05 and "warning" not in r.stderr


def test_png_output_is_the_same_from_binary_and_module(scene_file, tmp_path):
    run_binary_png = run([LUMEN, str(scene_file), "-o", str(tmp_path / "a.png")])
    assert run_binary_png.returncode == 0, run_binary_png.stderr
    run_module_png = run([sys.executable, "-m", "lumen_cpp", "render", str(scene_file), "-o", str(tmp_path / "b.png")])
    assert run_module_png.returncode == 0, run_module_png.stderr
    lumen_cpp.save_image(lumen_cpp.render(str(scene_file)), tmp_path / "c.png")
    a, b, c = ((tmp_path / n).read_bytes() for n in ("a.png", "b.png", "c.png"))
    assert a[:8] == b"\x89PNG\r\n\x1a\n"
    assert a == b == c


# ----------------------------------------------------------------------------- options
OPTIONS = [
    (["--width", "64", "--height", "48"], {"width": 64, "height": 48}),
    (["--width", "37"], {"width": 37}),
    (["--spp", "4"], {"spp": 4}),
    (["--shading", "flat"], {"shading": "flat"}),
    (["--shading", "gouraud"], {"shading": "gouraud"}),
    (["--no-shadows"], {"shadows": False}),
    (["--threads", "1"], {"threads": 1}),
    (["--threads", "3", "--spp", "2", "--shading", "gouraud", "--no-shadows"],
     {"threads": 3, "spp": 2, "shading": "gouraud", "shadows": False}),
]


@pytest.mark.parametrize("args,overrides", OPTIONS, ids=[" ".join(a) for a, _ in OPTIONS])
def test_options_are_honoured(scene_file, tmp_path, args, overrides):
    expected = lumen_cpp.render(str(scene_file), **overrides)
    h = overrides.get("height", SCENE["image"]["height"])
    w = overrides.get("width", SCENE["image"]["width"])
    assert expected.shape == (h, w, 3)
    a, _ = run_binary(scene_file, tmp_path / "a.npy", *args)
    b, _ = run_module(scene_file, tmp_path / "b.npy", *args)
    assert_identical(a, expected, f"lumen {' '.join(args)}")
    assert_identical(b, expected, f"python -m lumen_cpp render {' '.join(args)}")
    # and the option made a difference where it should
    default = lumen_cpp.render(str(scene_file))
    if set(overrides) - {"threads"} and "width" not in overrides:
        assert not np.array_equal(a, default), f"{args} changed nothing"
    if set(overrides) == {"threads"}:
        assert_identical(a, default, "threads only")


def test_threads_option_reaches_the_renderer(scene_file, tmp_path):
    for n in (1, 3):
        r = run([LUMEN, str(scene_file), "-o", str(tmp_path / "a.npy"), "--threads", str(n), "--report"])
        assert r.returncode == 0, r.stderr
        assert f"{n} threads" in r.stderr, r.stderr
    _, report = lumen_cpp.render(str(scene_file), threads=3, report=True)
    assert report["threads"] == 3


def test_no_shadows_removes_the_shadow_rays(scene_file, tmp_path):
    r = run([LUMEN, str(scene_file), "-o", str(tmp_path / "off.npy"), "--no-shadows", "--report"])
    assert r.returncode == 0 and " 0 shadow rays" in r.stderr, r.stderr
    r = run([LUMEN, str(scene_file), "-o", str(tmp_path / "on.npy"), "--report"])
    assert r.returncode == 0 and " 0 shadow rays" not in r.stderr, r.stderr
    assert_identical(np.load(tmp_path / "on.npy"), lumen_cpp.render(str(scene_file)), "shadows on")
    assert_identical(np.load(tmp_path / "off.npy"), lumen_cpp.render(str(scene_file), shadows=False), "shadows off")
    # the scene has a shadow to lose: switching them off brightens some pixels and darkens none
    on, off = np.load(tmp_path / "on.npy"), np.load(tmp_path / "off.npy")
    assert (off >= on).all() and (off > on).any()


def test_help_exits_0():
    r = run([LUMEN, "--help"])
    assert r.returncode == 0
    for option in ("--width", "--height", "--spp", "--shading", "--no-shadows", "--threads", "-o"):
        assert option in r.stdout, option
    r = run([sys.executable, "-m", "lumen_cpp", "render", "--help"])
    assert r.returncode == 0
    for option in ("--width", "--height", "--spp", "--shading", "--no-shadows", "--threads", "-o"):
        assert option in r.stdout, option
    assert run([sys.executable, "-m", "lumen_cpp", "--help"]).returncode == 0


@pytest.mark.parametrize("module", [False, True])
def test_errors_exit_non_zero_with_one_line(tmp_path, module):
    missing = tmp_path / "no_such_scene.json"
    cmd = ([sys.executable, "-m", "lumen_cpp", "render"] if module else [LUMEN]) + [str(missing), "-o", str(tmp_path / "x.npy")]
    r = run(cmd)
    assert r.returncode != 0
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and "no_such_scene.json" in lines[0], r.stderr
    assert not (tmp_path / "x.npy").exists()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(dict(SCENE, objects=[{"type": "sphere", "radius": -1.0, "material": "floor"}])))
    r = run(([sys.executable, "-m", "lumen_cpp", "render"] if module else [LUMEN]) + [str(bad), "-o", str(tmp_path / "x.npy")])
    assert r.returncode != 0
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and "objects[0].radius" in lines[0], r.stderr


# ----------------------------------------------------------------------------- determinism
@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
@pytest.mark.parametrize("spp", [1, 4])
def test_thread_count_does_not_change_the_image(shading, spp):
    # 200 x 150: 7 x 5 tiles of 32 px, so that the threads really share the work
    kw = dict(width=200, height=150, spp=spp, shading=shading)
    images = {n: lumen_cpp.render(SCENE, threads=n, **kw) for n in (1, 2, 7)}
    assert images[1].max() > 0.05
    assert_identical(images[1], images[2], "threads 1 vs 2")
    assert_identical(images[1], images[7], "threads 1 vs 7")


def test_thread_count_does_not_change_the_binary_output(scene_file, tmp_path):
    a, _ = run_binary(scene_file, tmp_path / "a.npy", "--threads", "1", "--width", "200", "--height", "150")
    b, _ = run_binary(scene_file, tmp_path / "b.npy", "--threads", "7", "--width", "200", "--height", "150")
    assert_identical(a, b, "lumen --threads 1 vs 7")


def test_spp4_is_deterministic_for_a_seed(scene_file, tmp_path):
    kw = dict(width=150, height=110, spp=4)
    first = lumen_cpp.render(SCENE, seed=7, **kw)
    assert_identical(first, lumen_cpp.render(SCENE, seed=7, **kw), "same seed, again")
    assert_identical(first, lumen_cpp.render(SCENE, seed=7, threads=1, **kw), "same seed, 1 thread")
    assert_identical(first, lumen_cpp.render(SCENE, seed=7, threads=7, **kw), "same seed, 7 threads")
    # the seed in the file, through the binary
    seeded = dict(SCENE, render=dict(SCENE["render"], seed=7, spp=4))
    path = tmp_path / "seeded.json"
    path.write_text(json.dumps(seeded))
    a, _ = run_binary(path, tmp_path / "a.npy", "--width", "150", "--height", "110")
    assert_identical(first, a, "seed 7 from the file, binary")
    # spp = 4 really supersamples: edges differ from spp = 1 ...
    one = lumen_cpp.render(SCENE, width=150, height=110, spp=1)
    assert not np.array_equal(first, one)
    # ... and another seed moves the jittered samples: some edge pixels change, the mean hardly
    other = lumen_cpp.render(SCENE, seed=8, **kw)
    assert not np.array_equal(first, other)
    assert abs(float(first.mean()) - float(other.mean())) < 0.01 * float(first.mean())


def test_spp1_ignores_the_seed():
    """With one sample per pixel the sample is the pixel centre, whatever the seed."""
    assert_identical(lumen_cpp.render(SCENE, spp=1, seed=0), lumen_cpp.render(SCENE, spp=1, seed=12345), "spp 1")

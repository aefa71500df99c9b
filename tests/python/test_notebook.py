"""Notebooks: render() returns an Image, an ndarray viewing the renderer's buffer that Jupyter
shows through _repr_png_ (the PNG save_image writes, with the scene's exposure and tone curve);
slices and arithmetic stay arrays, and what is not (H, W, 3) is not shown as a picture."""
from __future__ import annotations

import numpy as np
import pytest

import lumen_cpp
from png_decode import SIGNATURE, decode_png

SCENE = {
    "camera": {"eye": [0, 1, 4], "target": [0, 0.5, 0], "fov_deg": 45},
    "image": {"width": 40, "height": 30},
    "materials": {"white": {"model": "lambert", "kd": 0.8}},
    "objects": [{"type": "sphere", "material": "white", "center": [0, 0.6, 0], "radius": 0.8}],
    "lights": [{"type": "point", "position": [1, 3, 2], "intensity": 60}],
}


@pytest.fixture(scope="module")
def image():
    return lumen_cpp.render(SCENE)


def test_render_returns_an_image_that_is_an_array(image):
    assert isinstance(image, lumen_cpp.Image) and isinstance(image, np.ndarray)
    assert image.shape == (30, 40, 3) and image.dtype == np.float32
    plain = np.asarray(image)
    assert type(plain) is np.ndarray
    assert np.shares_memory(plain, image) and plain.ctypes.data == image.ctypes.data  # no copy
    assert (image.exposure, image.tonemap) == (0.0, "clamp")
    again, report = lumen_cpp.render(SCENE, report=True)
    assert isinstance(again, lumen_cpp.Image) and np.array_equal(again, image)
    assert isinstance(report, dict) and report["ms_total"] > 0


def test_repr_png_is_the_saved_png(image, tmp_path):
    png = image._repr_png_()
    assert png[:8] == SIGNATURE
    lumen_cpp.save_image(image, tmp_path / "x.png")
    assert png == (tmp_path / "x.png").read_bytes()
    pixels = decode_png(png)
    assert pixels.shape == (30, 40, 3)
    assert pixels.max() == 255 and pixels.min() == 0  # the bright sphere is clamped, the sky black


def test_repr_png_follows_the_scene_and_the_attributes(image, tmp_path):
    toned = lumen_cpp.render({**SCENE, "image": {**SCENE["image"], "exposure": -2, "tonemap": "reinhard"}})
    assert (toned.exposure, toned.tonemap) == (-2.0, "reinhard")
    lumen_cpp.save_image(image, tmp_path / "r.png", exposure=-2, tonemap="reinhard")
    assert toned._repr_png_() == (tmp_path / "r.png").read_bytes() != image._repr_png_()
    copy = image.copy()
    copy.exposure, copy.tonemap = -2, "reinhard"
    assert copy._repr_png_() == toned._repr_png_()
    copy.tonemap = "foo"
    with pytest.raises(ValueError, match='tonemap: unknown value "foo"'):
        copy._repr_png_()


def test_slices_and_arithmetic(image):
    half = image[::2, ::2]
    assert isinstance(half, lumen_cpp.Image) and np.shares_memory(half, image)
    assert decode_png(half._repr_png_()).shape == (15, 20, 3)
    flipped = image[:, ::-1]  # not C-contiguous: encoded from a copy
    assert np.array_equal(decode_png(flipped._repr_png_()), decode_png(image._repr_png_())[:, ::-1])
    brighter = image * 4
    assert isinstance(brighter, lumen_cpp.Image) and np.array_equal(np.asarray(brighter), np.asarray(image) * 4)
    assert lumen_cpp.Image(np.asarray(image), exposure=2)._repr_png_() == brighter._repr_png_()  # 2 stops = × 4
    as_bytes = (np.clip(image, 0, 1) * 255).astype(np.uint8)  # other dtypes are converted to float
    assert decode_png(as_bytes._repr_png_()).shape == (30, 40, 3)
    # Not (H, W, 3): no picture, and no error.
    for not_a_picture in (image[..., 0], image[0], image.mean(axis=2), image[:0], image.sum(),
                          image[..., :2], image.reshape(30, 120), image.astype(np.complex64)):
        assert not_a_picture._repr_png_() is None, not_a_picture.shape
    assert float(image.sum()) == pytest.approx(float(np.asarray(image, np.float64).sum()), rel=1e-5)


def test_image_from_any_array():
    ramp = np.linspace(0, 1, 4 * 6 * 3, dtype=np.float32).reshape(4, 6, 3)
    img = lumen_cpp.Image(ramp)
    assert np.shares_memory(img, ramp) and (img.exposure, img.tonemap) == (0.0, "clamp")
    pixels = decode_png(img._repr_png_())
    # sRGB (1.055 · x^(1/2.4) − 0.055) · 255 of 0, 1/71, 2/71 = 0, 32.4, 47.2; of 69/71, 70/71, 1 = 251.8, 253.4, 255
    assert pixels[0, 0].tolist() == [0, 32, 47] and pixels[-1, -1].tolist() == [252, 253, 255]

"""lumen_cpp: a CPU rasterizer for local illumination, with Embree shadow rays.

    import lumen_cpp
    scene = lumen_cpp.load_scene("scenes/cornell.json")
    image = lumen_cpp.render(scene, spp=4)          # (H, W, 3) float32, linear RGB; shows in Jupyter
    lumen_cpp.save_image(image, "cornell.png")      # 8-bit sRGB; ".npy" and ".exr" keep floats

Scenes follow docs/scene-format.md. Bad input raises ValueError naming the field's JSON path.
"""
from __future__ import annotations

import os
import warnings
from typing import TYPE_CHECKING, Any, Callable, Literal, Mapping, overload

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import ImageWriteError, RenderCancelled, Scene
from .batch import render_many
from .image import Image
from .progress import ProgressBar
from .trimesh_io import from_trimesh

if TYPE_CHECKING:
    from ._core import _RenderReport

__version__ = "0.1.0"
__all__ = ["Scene", "Image", "load_scene", "render", "save_image", "brdf", "ImageWriteError", "RenderCancelled",
           "render_many", "from_trimesh", "__version__"]

_FilePath = str | os.PathLike[str]
_SceneSource = Scene | _FilePath | Mapping[str, Any]
_Progress = bool | Callable[[float], object] | None


def load_scene(path_or_dict: _FilePath | Mapping[str, Any], base_dir: _FilePath | None = None) -> Scene:
    """Load and validate a scene.

    path_or_dict: a JSON scene file, or a dict in the same format. In a dict, a mesh object may
      carry numpy arrays instead of a file: "vertices" (N, 3), "indices" (M, 3), and optionally
      "normals" (N, 3) and "uvs" (N, 2).
    base_dir: the folder that relative file paths in a dict resolve against (default: the
      current folder). A file's relative paths resolve against the file's folder.
    Unknown keys are reported as warnings (UserWarning); bad values raise ValueError.
    """
    if isinstance(path_or_dict, Mapping):
        folder = _checked_path(base_dir, "load_scene: base_dir") if base_dir else os.getcwd()
        scene = _core.load_scene_dict(dict(path_or_dict), folder)
    elif isinstance(path_or_dict, (str, os.PathLike)):
        scene = _core.load_scene_file(_checked_path(path_or_dict, "load_scene"))
    else:
        raise TypeError(f"load_scene: expected a path or a dict, got {type(path_or_dict).__name__}")
    for w in scene.warnings:
        warnings.warn(w, UserWarning, stacklevel=2)
    return scene


@overload
def render(scene: _SceneSource, *, progress: _Progress = None, report: Literal[False] = False,
           **overrides: Any) -> Image: ...
@overload
def render(scene: _SceneSource, *, progress: _Progress = None, report: Literal[True],
           **overrides: Any) -> tuple[Image, _RenderReport]: ...
def render(scene: _SceneSource, *, progress: _Progress = None, report: bool = False,
           **overrides: Any) -> Image | tuple[Image, _RenderReport]:
    """Render a scene to an Image: a linear float32 numpy array of shape (H, W, 3), row 0 at the top.

    The values are the radiance the camera sees, in the scene's units: W/(m²·sr) for lights in
    W/sr (point, spot) and W/m² (directional) (docs/scene-format.md, Materials).
    scene: a Scene, or anything load_scene takes.
    overrides: width, height (pixels), spp (samples per pixel, 1..1024), shading ("flat" |
      "gouraud" | "phong"), shadows (bool), threads (0: all cores), seed (of the sample
      patterns, 0..2^53), spectral (wavelength bins over 380-780 nm, 0: RGB), area_samples
      (points per area light, 0: each light's own), ray_packets (False: shadow rays one by one,
      to compare); they apply to this render only, an unknown one raises TypeError.
    progress: True shows a tqdm progress bar (tqdm.auto: a widget in Jupyter, text on stderr;
      needs tqdm). A callable is called with the fraction done (0..1) about every 50 ms; return
      False to cancel (RenderCancelled). Ctrl-C interrupts the render with KeyboardInterrupt.
    report: return (image, report) instead, report a dict with the time per stage (ms), the
      counts and the memory kept for the next frame (bytes).
    The GIL is released while rendering. The Image is an np.ndarray subclass viewing the
    renderer's buffer (no copy); Jupyter shows it as a picture, with the scene's image.exposure
    and image.tonemap (Image.exposure, Image.tonemap).
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    known = {"width", "height", "spp", "shading", "shadows", "threads", "seed", "spectral", "area_samples",
             "ray_packets"}
    unknown = set(overrides) - known
    if unknown:
        raise TypeError(f"render: unknown override(s) {sorted(unknown)}; known: {sorted(known)}")
    for key, value in overrides.items():
        if key in ("shading", "shadows", "ray_packets"):
            continue
        where = {"width": "image.width", "height": "image.height"}.get(key, f"render.{key}")
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"render(): {where}: must be an integer, got {value!r}")
        bits = 63 if key == "seed" else 31  # (a C long long, or int: the core checks the ranges within)
        if not -2**bits <= int(value) < 2**bits:
            raise ValueError(f"render(): {where}: {int(value)} is out of range")
    if "shading" in overrides and not isinstance(overrides["shading"], str):
        raise ValueError(f'render(): render.shading: must be "flat", "gouraud" or "phong", got {overrides["shading"]!r}')
    for key in ("shadows", "ray_packets"):
        if key in overrides and not isinstance(overrides[key], (bool, np.bool_)):
            raise ValueError(f"render(): render.{key}: must be true or false, got {overrides[key]!r}")
    if progress is True:
        with ProgressBar() as bar:
            result = _core.render(scene, progress=bar, report=report, **overrides)
    elif progress is None or progress is False or callable(progress):
        result = _core.render(scene, progress=None if progress is False else progress, report=report, **overrides)
    else:
        raise TypeError(f"render: progress must be True, a callable or None, got {progress!r}")
    if isinstance(result, tuple):
        pixels, stats = result
        return Image(pixels, exposure=scene.exposure, tonemap=scene.tonemap), stats
    return Image(result, exposure=scene.exposure, tonemap=scene.tonemap)


def save_image(image: npt.ArrayLike, path: _FilePath, exposure: float | None = None,
               tonemap: str | None = None) -> None:
    """Write an (H, W, 3) linear image; the extension of `path` chooses the format.

    image: the linear RGB values, (H, W, 3) (an Image, or any array).
    path: .png: 8-bit sRGB; .npy, .exr: float32, the linear values unchanged.
    exposure: PNG only, in stops: each value is multiplied by 2^exposure (|exposure| ≤ 64).
    tonemap: PNG only, how the exposed values map to [0, 1] before the sRGB encoding: "clamp"
      (values ≥ 1 are white), "reinhard" (x / (1 + x) per channel) or "aces" (Narkowicz's fit
      of ACES). NaN → 0, +inf → 1.
    exposure and tonemap not given: the Image's own (its scene's image.exposure and
    image.tonemap), else 0 and "clamp"; given for a .npy or .exr, they are an error (ValueError).
    The file appears only once complete; a failed write raises ImageWriteError (an OSError).
    """
    image_array = np.asarray(image)
    if image_array.ndim != 3 or image_array.shape[2] != 3 or 0 in image_array.shape:
        raise ValueError(f"save_image: expected an (H, W, 3) array of at least one pixel, got shape {image_array.shape}")
    path = _checked_path(path, "save_image")
    _check_png_only(path, exposure, tonemap, "save_image(): exposure and tonemap")
    number = isinstance(exposure, (int, float, np.number)) and not isinstance(exposure, (bool, np.bool_))
    if exposure is not None and not number:
        raise ValueError(f"save_image: exposure must be a number of stops, got {exposure!r}")
    if tonemap is not None and not isinstance(tonemap, str):
        raise ValueError(f"save_image: tonemap must be \"clamp\", \"reinhard\" or \"aces\", got {tonemap!r}")
    if image_array.dtype.kind not in "biuf":
        raise ValueError(f"save_image: the image must hold numbers, got dtype {image_array.dtype}")
    shown = image if isinstance(image, Image) else Image  # the class holds the defaults, 0 and "clamp"
    _core.save_image(image_array, path, shown.exposure if exposure is None else exposure,
                     shown.tonemap if tonemap is None else tonemap)


def _checked_path(path: _FilePath, what: str) -> str:
    """os.fspath(path), refusing a NUL character (C++ would read the name only up to it)."""
    text = os.fspath(path)
    if "\0" in text:
        raise ValueError(f"{what}: the path contains a NUL character: {text[:200]!r}")
    return text


def _check_png_only(path: str, exposure: float | None, tonemap: str | None, what: str) -> None:
    """Exposure and a tone curve given for a linear file (.npy, .exr) are a mistake: refuse them."""
    if (exposure is not None or tonemap is not None) and os.path.splitext(path)[1].lower() != ".png":
        raise ValueError(f"{what} shape 8-bit output: write a .png (\"{path}\" keeps the linear values)")


def brdf(material: Mapping[str, Any], wi: npt.ArrayLike, wo: npt.ArrayLike, n: npt.ArrayLike,
         tangent: npt.ArrayLike | None = None, spectral: int = 0) -> npt.NDArray[np.float32]:
    """The BRDF f(wi, wo) of a material, in linear RGB [1/sr], evaluated in C++.

    material: a material as in a scene's "materials" (e.g. {"model": "microfacet", ...}).
    wi, wo, n: unit vectors, arrays of shape (N, 3) or (3,) (broadcast against each other), in
      any one frame: wi toward the light, wo toward the eye, n the surface normal.
    tangent: (N, 3) or (3,) tangent directions for anisotropic models ("ward"), projected onto
      the surface; default: the material's "tangent", else any direction in the surface.
    spectral: wavelength bins over 380-780 nm (0: RGB, except the materials that depend on the
      wavelength, which use 16).
    Returns an (N, 3) float32 array; 0 where wi or wo is below the surface.
    """
    if not isinstance(material, Mapping):
        raise ValueError(f"brdf: material must be a dict, as in a scene's \"materials\", got {type(material).__name__}")
    arrays = [np.atleast_2d(np.asarray(a, dtype=np.float32)) for a in (wi, wo, n)]
    if tangent is not None:
        arrays.append(np.atleast_2d(np.asarray(tangent, dtype=np.float32)))
    arrays = [np.ascontiguousarray(a) for a in np.broadcast_arrays(*arrays)]
    t = arrays[3] if tangent is not None else None
    if isinstance(spectral, bool) or not isinstance(spectral, (int, np.integer)):
        raise ValueError(f"brdf: spectral must be an integer, got {spectral!r}")
    spectral = int(spectral) if -2 ** 31 <= spectral < 2 ** 31 else -1  # (beyond an int: refused in C++)
    return _core.brdf(dict(material), arrays[0], arrays[1], arrays[2], t, spectral)

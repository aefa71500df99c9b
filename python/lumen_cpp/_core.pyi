"""Type stubs for the compiled module lumen_cpp._core (cpp/bindings.cpp).

Every public name of the module is here, and nothing else public: tests/python/test_typing.py
checks both ways, and runs mypy's stubtest against the compiled module when mypy is installed.
Names with a leading underscore exist only for typing.
"""
from typing import Any, Callable, Literal, NotRequired, TypedDict, overload

import numpy as np
import numpy.typing as npt

_FloatImage = npt.NDArray[np.float32]  # (H, W, 3), linear RGB, row 0 at the top
_Progress = Callable[[float], object]  # called with the fraction done; a false return cancels

class RenderCancelled(RuntimeError): ...
class ImageWriteError(OSError): ...

MAX_EXPOSURE_STOPS: float  # |exposure| ≤ this (64 stops)

class _RenderReport(TypedDict):
    """render(report=True)'s dict: the time per stage in ms, the counts and the memory kept."""

    ms_total: float
    ms_vertex: float
    ms_setup: float
    ms_bvh: float
    bvh_built: bool  # a new BVH for this frame's geometry (false: none, or the last frame's served again)
    bvh_refined: bool  # the last frame's, rebuilt first for faster rays (Embree's medium quality)
    bvh_quality: str | None  # the BVH traced: "low" or "medium"; None without shadow rays
    planar_occluders: int  # planar objects in a BVH of their own, traced only by rays that may meet them
    own_balls: int  # objects whose hull faces' shadow rays start past a ball that holds only the object
    rays_past_own_ball: int  # the shadow rays that did
    rays_decided_by_balls: int  # shadow rays the objects' bounding and inner spheres decided without Embree
    geometry_built: bool  # quality "auto", false: its passes' vertex stage served again
    setup_built: bool  # quality "auto", false: their set-up and bins too (the same size and tiles)
    ms_tiles: float
    thread_ms_raster: float  # summed over threads
    thread_ms_shade: float  # summed over threads
    thread_ms_shadow_rays: float  # part of thread_ms_shade: inside Embree
    triangles: int
    raster_triangles: int
    samples: int
    shadow_rays: int
    threads: int
    # the memory kept for the next frame, in bytes (the buffers' capacities)
    bytes_scene: int  # the scene's meshes
    bytes_geometry: int  # the frame's view-space geometry (and tessellated spheres)
    bytes_setup: int  # its raster triangles, snapped vertices and bins
    bytes_bvh: int  # the shadow rays' BVH: Embree's, its copy of the triangles, the objects' balls
    bytes_tiles: int  # the tiles' buffers, one set per thread
    bytes_image: int  # the image
    choices: NotRequired[list[str]]  # render "quality": "auto": what each material, light and object took

class _ShadowRayRate(TypedDict):
    """replay_shadow_rays()'s dict."""

    rays: int
    seconds: float  # wall clock, the fastest repeat
    threads: int

class Scene:
    @property
    def source(self) -> str: ...  # the file it was loaded from, or "<dict>"
    @property
    def width(self) -> int: ...  # image.width, pixels
    @property
    def height(self) -> int: ...  # image.height, pixels
    @property
    def spp(self) -> int: ...  # render.spp, samples per pixel
    @property
    def warnings(self) -> list[str]: ...
    @property
    def object_count(self) -> int: ...
    @property
    def light_count(self) -> int: ...
    @property
    def exposure(self) -> float: ...  # image.exposure, stops
    @property
    def tonemap(self) -> str: ...  # image.tonemap: "clamp" | "reinhard" | "aces"

def load_scene_file(path: str) -> Scene: ...
def load_scene_dict(scene: dict[str, Any], base_dir: str) -> Scene: ...
@overload
def render(scene: Scene, *, width: int | None = None, height: int | None = None, spp: int | None = None,
           shading: str | None = None, shadows: bool | None = None, threads: int | None = None,
           seed: int | None = None, spectral: int | None = None, area_samples: int | None = None,
           ray_packets: bool | None = None, progress: _Progress | None = None,
           report: Literal[False] = False) -> _FloatImage: ...
@overload
def render(scene: Scene, *, width: int | None = None, height: int | None = None, spp: int | None = None,
           shading: str | None = None, shadows: bool | None = None, threads: int | None = None,
           seed: int | None = None, spectral: int | None = None, area_samples: int | None = None,
           ray_packets: bool | None = None, progress: _Progress | None = None,
           report: Literal[True]) -> tuple[_FloatImage, _RenderReport]: ...
@overload
def render(scene: Scene, *, width: int | None = None, height: int | None = None, spp: int | None = None,
           shading: str | None = None, shadows: bool | None = None, threads: int | None = None,
           seed: int | None = None, spectral: int | None = None, area_samples: int | None = None,
           ray_packets: bool | None = None, progress: _Progress | None = None,
           report: bool = False) -> _FloatImage | tuple[_FloatImage, _RenderReport]: ...
def brdf(material: dict[str, Any], wi: npt.ArrayLike, wo: npt.ArrayLike, n: npt.ArrayLike,
         tangent: npt.ArrayLike | None = None, spectral: int = 0) -> npt.NDArray[np.float32]: ...
def replay_shadow_rays(scene: Scene, repeats: int = 3) -> _ShadowRayRate: ...
def check_output_path(path: str) -> None: ...
def save_image(image: npt.ArrayLike, path: str, exposure: float = 0.0, tonemap: str = "clamp") -> None: ...
def encode_png(image: npt.ArrayLike, exposure: float = 0.0, tonemap: str = "clamp") -> bytes: ...

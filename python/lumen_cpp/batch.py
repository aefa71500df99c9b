"""Batches of renders on any concurrent.futures.Executor: in this process (serial), on threads, on
processes, or on a cluster through an executor such as Dask's `distributed.Client(...).get_executor()`.

    from concurrent.futures import ProcessPoolExecutor
    images = lumen_cpp.render_many([scene_a, "b.json", "c.glb"], ProcessPoolExecutor(2), spp=4)

A render depends only on the scene and the settings, so the images are the same bit for bit
wherever they are made.
"""
from __future__ import annotations

import os
from concurrent.futures import Executor, ThreadPoolExecutor
from typing import Any, Iterable, Mapping

import numpy as np

from . import _core


def _render_one(scene: Any, base_dir: str, overrides: dict[str, Any]) -> np.ndarray:
    """One render, in whichever process the executor chose (module-level, so that it pickles)."""
    from . import load_scene, render

    if isinstance(scene, Mapping):
        scene = load_scene(scene, base_dir=base_dir)
    image: np.ndarray = render(scene, **overrides)
    return image


def _portable(scene: Any, executor: Executor | None) -> Any:
    """What can be sent to the executor's workers for `scene`: a compiled Scene does not pickle,
    so one loaded from a file travels as its absolute path (and is loaded again there); paths
    become absolute, since a worker's current folder may differ. Threads share this process and
    take anything."""
    if executor is None or isinstance(executor, ThreadPoolExecutor):
        return scene
    if isinstance(scene, _core.Scene):
        if scene.source == "<dict>":
            raise TypeError("render_many: a Scene loaded from a dict cannot be sent to other processes "
                            "(it does not pickle): pass the dict itself")
        return os.path.abspath(scene.source)
    if isinstance(scene, (str, os.PathLike)):
        return os.path.abspath(os.fspath(scene))
    return scene


def render_many(scenes: Iterable[Any], executor: Executor | None = None, **overrides: Any) -> list[np.ndarray]:
    """Render every scene and return the images in the order of `scenes`.

    scenes: Scenes, scene dicts (numpy arrays allowed, as for load_scene) or paths (JSON, .gltf,
      .glb). Relative file paths inside a dict resolve against this process's current folder.
    executor: any concurrent.futures.Executor (ThreadPoolExecutor, ProcessPoolExecutor, Dask's
      `client.get_executor()`, ...); None renders them one after the other in this process. Each
      render uses all cores of its machine unless `threads=` says otherwise (with several worker
      processes on one machine, threads=1 avoids oversubscribing it).
    overrides: as for lumen_cpp.render (width, height, spp, shading, shadows, threads, seed,
      spectral, area_samples, ray_packets), the same for every scene.
    Returns a list of (H, W, 3) float32 linear images; the first failed render's exception is
    raised (ValueError for a bad scene).
    """
    base_dir = os.getcwd()
    jobs = [_portable(s, executor) for s in scenes]
    if executor is None:
        return [_render_one(s, base_dir, overrides) for s in jobs]
    futures = [executor.submit(_render_one, s, base_dir, overrides) for s in jobs]
    return [f.result() for f in futures]

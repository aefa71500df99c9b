"""trimesh → lumen: a trimesh.Trimesh as a mesh object, a trimesh.Scene as a whole scene dict
(docs/scene-format.md), ready for lumen_cpp.load_scene or lumen_cpp.render. trimesh is imported
only when it is needed (pip install trimesh).

    import trimesh, lumen_cpp
    scene = lumen_cpp.from_trimesh(trimesh.load("model.glb", force="scene"))
    image = lumen_cpp.render(scene)
"""
from __future__ import annotations

import math
import warnings
from typing import Any, Mapping

import numpy as np

NORMALS = ("smooth", "flat", "mesh")
DEFAULT_MATERIALS = {"default": {"model": "lambert", "kd": 0.8}}


def _trimesh() -> Any:
    try:
        import trimesh
    except ImportError as e:
        raise ImportError("lumen_cpp.from_trimesh needs trimesh: pip install trimesh") from e
    return trimesh


def _mesh_object(mesh: Any, material: str, normals: str) -> dict[str, Any]:
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    visual = getattr(mesh, "visual", None)
    uv = getattr(visual, "uv", None) if getattr(visual, "kind", None) == "texture" else None
    obj: dict[str, Any] = {"type": "mesh", "material": material}
    if normals == "flat":  # every triangle with vertices of its own and its face normal
        obj["vertices"] = vertices[faces].reshape(-1, 3)
        obj["normals"] = np.repeat(np.asarray(mesh.face_normals, dtype=np.float64), 3, axis=0)
        obj["indices"] = np.arange(3 * len(faces)).reshape(-1, 3)
        if uv is not None:
            obj["uvs"] = np.asarray(uv, dtype=np.float64)[faces].reshape(-1, 2)
        return obj
    obj["vertices"], obj["indices"] = vertices, faces
    if normals == "mesh":
        obj["normals"] = np.asarray(mesh.vertex_normals, dtype=np.float64)
    if uv is not None:  # trimesh keeps UVs with (0, 0) at the image's bottom-left, as lumen does
        obj["uvs"] = np.asarray(uv, dtype=np.float64)
    return obj


def _default_camera(bounds: Any) -> dict[str, Any]:
    """The scene's bounding sphere seen from +z with a 40° field of view, as for a glTF file
    without a camera (docs/gltf.md)."""
    centre, radius = np.zeros(3), 1.0
    if bounds is not None:
        lo, hi = np.asarray(bounds, dtype=np.float64)
        centre, radius = (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)
    distance = radius / math.sin(math.radians(20.0))
    return {"eye": (centre + [0.0, 0.0, distance]).tolist(), "target": centre.tolist(), "fov_deg": 40.0,
            "near": 0.5 * (distance - radius), "far": 2.0 * (distance + radius)}


def from_trimesh(mesh_or_scene: Any, *, material: str = "default", materials: Mapping[str, Any] | None = None,
                 normals: str = "smooth", lights: list[dict[str, Any]] | None = None,
                 ambient: Any = None) -> dict[str, Any]:
    """A trimesh object as lumen scene data (numpy arrays inside; lengths in the mesh's units).

    mesh_or_scene: a trimesh.Trimesh, which gives one mesh object dict ({"type": "mesh", ...},
      for a scene's "objects"), or a trimesh.Scene, which gives a whole scene dict: every
      Trimesh geometry placed by its scene-graph transform; the scene's camera if it has one
      (its transform, vertical field of view `fov[1]` in degrees, resolution, z_near, z_far), else
      the default framing (the bounding sphere seen from +z, 40°); other geometry (points,
      paths) is skipped with a warning.
    material: the material name every object uses.
    materials: the scene's "materials" (name → material dict); default: {"default": lambert 0.8}.
    normals: "smooth" (default): none are passed, lumen computes area-weighted vertex normals
      (docs/scene-format.md, as for OBJ files); "flat": each triangle gets its face normal
      (vertices are split); "mesh": trimesh's own `vertex_normals` (a file's, where it had them).
    lights: the scene's "lights" (dicts as in docs/scene-format.md); default: one directional
      light along the camera's view, irradiance π W/m², under which a white Lambertian surface
      facing the camera renders at 1.
    ambient: the scene's "ambient" term Ia (a colour: a radiance, W/(m²·sr)), if any.
    """
    if normals not in NORMALS:
        raise ValueError(f"from_trimesh: normals must be one of {NORMALS}, got {normals!r}")
    trimesh = _trimesh()
    if isinstance(mesh_or_scene, trimesh.Trimesh):
        return _mesh_object(mesh_or_scene, material, normals)
    if not isinstance(mesh_or_scene, trimesh.Scene):
        raise TypeError(f"from_trimesh: expected a trimesh.Trimesh or trimesh.Scene, got {type(mesh_or_scene).__name__}")
    scene = mesh_or_scene
    objects = []
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry = scene.geometry[name]
        if not isinstance(geometry, trimesh.Trimesh):
            warnings.warn(f"from_trimesh: {node}: {type(geometry).__name__} is not a triangle mesh: skipped",
                          UserWarning, stacklevel=2)
            continue
        obj = _mesh_object(geometry, material, normals)
        obj["name"] = str(node)
        obj["transform"] = np.asarray(transform, dtype=np.float64).tolist()
        objects.append(obj)
    out: dict[str, Any] = {"materials": dict(materials if materials is not None else DEFAULT_MATERIALS),
                           "objects": objects}
    if scene.has_camera:  # OpenGL's convention, as lumen's: the camera looks down its −z, +y up
        cam, pose = scene.camera, np.asarray(scene.camera_transform, dtype=np.float64)
        eye = pose[:3, 3]
        out["camera"] = {"eye": eye.tolist(), "target": (eye - pose[:3, 2]).tolist(), "up": pose[:3, 1].tolist(),
                         "fov_deg": float(cam.fov[1]), "near": float(cam.z_near), "far": float(cam.z_far)}
        out["image"] = {"width": int(cam.resolution[0]), "height": int(cam.resolution[1])}
    else:
        out["camera"] = _default_camera(scene.bounds)
    if lights is None:
        view = np.subtract(out["camera"]["target"], out["camera"]["eye"])
        lights = [{"type": "directional", "direction": view.tolist(), "irradiance": math.pi}]
    out["lights"] = list(lights)
    if ambient is not None:
        out["ambient"] = ambient
    return out

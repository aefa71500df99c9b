"""Numpy (float64) helpers shared by the tests: the OpenGL camera model, ray hits, and scene builders.

The camera is SPEC.md's OpenGL one: it looks from "eye" toward "target", "up" (default +y) fixes the
roll, and "fov_deg" (default 40) spans the image along "fov_axis" ("y", the default, or "x"). Pixel
coordinates run x right and y down; pixel i spans [i, i + 1), so its centre is at i + 0.5.
"""
from __future__ import annotations

import numpy as np


# ----------------------------------------------------------------------------- vectors
def normalize(v):
    """Unit vectors along the last axis (nan where a vector is zero, without a warning)."""
    v = np.asarray(v, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / np.linalg.norm(v, axis=-1, keepdims=True)


# ----------------------------------------------------------------------------- camera model
def camera_basis(cam):
    """Eye and the camera's unit right, up and forward vectors (s, u, f) in world space."""
    eye = np.asarray(cam["eye"], np.float64)
    f = normalize(np.subtract(cam["target"], eye))
    s = normalize(np.cross(f, cam.get("up", [0.0, 1.0, 0.0])))
    return eye, s, np.cross(s, f), f


def tan_half(cam, w, h):
    """tan of the half field of view along x and along y for a w x h image."""
    t = np.tan(np.radians(cam.get("fov_deg", 40.0)) / 2)
    return (t, t * h / w) if cam.get("fov_axis", "y") == "x" else (t * w / h, t)


def pixel_rays(cam, w, h, dx=0.0, dy=0.0):
    """Eye and unit world directions (h, w, 3) of the rays through the pixel centres, or through
    the points (dx, dy) pixels (x right, y down) away from them."""
    eye, s, u, f = camera_basis(cam)
    tx, ty = tan_half(cam, w, h)
    xs = ((np.arange(w) + 0.5 + dx) / w * 2 - 1) * tx
    ys = (1 - (np.arange(h) + 0.5 + dy) / h * 2) * ty
    return eye, normalize(xs[None, :, None] * s + ys[:, None, None] * u + f)


def project(cam, p, w, h):
    """Continuous pixel coordinates x, y (x right, y down) and view depth z of world points p (..., 3)."""
    eye, s, u, f = camera_basis(cam)
    tx, ty = tan_half(cam, w, h)
    q = np.asarray(p, np.float64) - eye
    z = q @ f
    return ((q @ s) / z / tx + 1) / 2 * w, (1 - (q @ u) / z / ty) / 2 * h, z


# ----------------------------------------------------------------------------- ray hits
def _ahead(eye, d, t):
    """The points eye + t·d where t is finite and > 0 (the eye elsewhere), and where that is."""
    ok = np.isfinite(t) & (t > 0)
    return eye + np.where(ok, t, 0.0)[..., None] * d, ok


def plane_hits(cam, point, normal, w, h):
    """Where each pixel's ray meets the plane through `point` with `normal` (t > 0 only), and where it does."""
    eye, d = pixel_rays(cam, w, h)
    n = normalize(normal)
    denom = d @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (np.asarray(point, np.float64) - eye) @ n / denom
    return _ahead(eye, d, t)


def floor_hits(cam, w, h, half_size=np.inf, dx=0.0, dy=0.0):
    """Where each pixel's ray (see pixel_rays) meets the floor y = 0 ahead of the eye (the eye where it
    does not), whether that is on the square |x|, |z| < half_size, and the ray parameter t (= the
    distance from the eye; of any sign, or not finite, where the ray misses)."""
    eye, d = pixel_rays(cam, w, h, dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -eye[1] / d[..., 1]
    X, ok = _ahead(eye, d, t)
    return X, ok & (np.abs(X[..., 0]) < half_size) & (np.abs(X[..., 2]) < half_size), t


def ray_unit_sphere(cam, w, h):
    """Whether each pixel's ray meets the unit sphere at the origin, and the nearer point where it does."""
    eye, D = pixel_rays(cam, w, h)
    b = D @ eye
    disc = b * b - (eye @ eye - 1.0)
    hit = disc > 0
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    return hit, eye + t[..., None] * D


def near_boundary(labels):
    """Pixels whose 3x3 neighbourhood holds more than one label."""
    out = np.zeros(labels.shape, bool)
    pad = np.pad(labels, 1, mode="edge")
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out |= pad[dy:dy + labels.shape[0], dx:dx + labels.shape[1]] != labels
    return out


# ----------------------------------------------------------------------------- radiometry
def attenuation(d, coeffs=None):
    """A point light's distance attenuation: 1/d², or 1/(a0 + a1·d + a2·d²) for coeffs (a0, a1, a2)."""
    return 1.0 / d**2 if coeffs is None else 1.0 / (coeffs[0] + coeffs[1] * d + coeffs[2] * d**2)


# ----------------------------------------------------------------------------- geometry and scenes
def uv_sphere(segments):
    """Unit UV sphere, pole on +y: (rings+1) x (segments+1) vertices, exact normals = positions."""
    from lumen_cpp.failure_regimes import uv_sphere_mesh

    return uv_sphere_mesh(segments)


def floor_transform(half_size):
    """The rectangle primitive ([-1,1]² in xy, normal +z) as the floor y = 0, normal +y (row-major 4x4)."""
    s = float(half_size)
    return [[s, 0, 0, 0], [0, 0, 1, 0], [0, -s, 0, 0], [0, 0, 0, 1]]


def floor_object(half_size, material="m", **extra):
    """The floor y = 0, |x|, |z| < half_size, as a rectangle object of `material`."""
    return dict({"type": "rectangle", "material": material, "transform": floor_transform(half_size)}, **extra)


def scene_dict(cam, w, h, materials, objects, lights, ambient=None, **render):
    """A scene description: a w x h image, spp 1 and Phong shading unless `render` says otherwise,
    and an "ambient" entry only when one is given."""
    sc = {"camera": cam, "image": {"width": w, "height": h}, "render": dict({"spp": 1, "shading": "phong"}, **render),
          "materials": materials, "objects": objects, "lights": lights}
    if ambient is not None:
        sc["ambient"] = ambient
    return sc

"""Where the methods fail, measured: the purpose-built scenes and BRDF sweeps of SPEC.md's
failure regimes, shared by the atlas's charts (atlas.py) and tests/python/test_failure_regimes.py
(which checks them against closed forms in numpy).

    highlight_quad      Gouraud shading misses a highlight inside a coarse triangle
    near_field_floor    an area light sampled as points, with the receiver close to it
    mirror_ratio        Schlick's Fresnel against the exact one; V-cavity G against Smith's
    phong_peak          the lecture's Phong at very high n
    lecture_grazing     the lecture's microfacet form as N·V → 0
    shadow_acne, light_leaks   shadow-ray offsets on curved and on very large surfaces
"""
from __future__ import annotations

import math
import warnings
from typing import Any, Mapping

import numpy as np


def _render(doc: Mapping[str, Any], **overrides):
    import lumen_cpp

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.asarray(lumen_cpp.render(dict(doc), **overrides), dtype=np.float64)


def _grid_mesh(half: float, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The square [-half, half]² of the plane y = 0 (normal +y) as k x k cells of 2 triangles, each
    cut along its diagonal from (-x, -z) to (+x, +z) (counter-clockwise seen from +y)."""
    s = np.linspace(-half, half, k + 1)
    X, Z = np.meshgrid(s, s, indexing="ij")
    vertices = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], -1)
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    a = (i * (k + 1) + j).ravel()
    b, c, d = a + (k + 1), a + (k + 2), a + 1  # (i+1, j), (i+1, j+1), (i, j+1)
    indices = np.concatenate([np.stack([a, d, c], -1), np.stack([a, c, b], -1)])
    return vertices, indices


# ---------------------------------------------------------------------------------------------
# Gouraud shading and a highlight inside a triangle

# The highlight's point P lies inside one of the 2-triangle quad's triangles, far from its corners;
# the light and the eye stand straight above it, so R = V there.
HIGHLIGHT_POINT = (0.4, 0.0, -0.4)
HIGHLIGHT_LIGHT_HEIGHT = 2.0
HIGHLIGHT_MATERIAL = {"model": "phong", "kd": 0.2, "ks": 0.8, "n": 400}
HIGHLIGHT_INTENSITY = 4.0
HIGHLIGHT_SIZE = 65  # odd: the centre pixel's ray goes through P


def highlight_quad(subdivisions: int = 1, shading: str = "gouraud") -> dict:
    """A 2 x 2 quad of k x k cells (2 triangles each) seen from straight above P under a point
    light straight above P: the lecture's Phong highlight peaks at P, where the closed form is
    E⊥·(kd + ks), E⊥ = I/h² (N·L = R·V = 1)."""
    px, _, pz = HIGHLIGHT_POINT
    vertices, indices = _grid_mesh(1.0, subdivisions)
    return {
        "camera": {"eye": [px, 3.0, pz], "target": [px, 0.0, pz], "up": [0, 0, -1], "fov_deg": 30},
        "image": {"width": HIGHLIGHT_SIZE, "height": HIGHLIGHT_SIZE},
        "render": {"spp": 1, "shading": shading, "shadows": False},
        "materials": {"m": dict(HIGHLIGHT_MATERIAL)},
        "objects": [{"type": "mesh", "material": "m", "vertices": vertices, "indices": indices}],
        "lights": [{"type": "point", "position": [px, HIGHLIGHT_LIGHT_HEIGHT, pz], "intensity": HIGHLIGHT_INTENSITY}],
    }


def highlight_peak(subdivisions: int, shading: str) -> float:
    """The radiance of the pixel over P (its centre ray hits P), red channel."""
    image = _render(highlight_quad(subdivisions, shading))
    c = HIGHLIGHT_SIZE // 2
    return float(image[c, c, 0])


def highlight_closed_form() -> float:
    m = HIGHLIGHT_MATERIAL
    return HIGHLIGHT_INTENSITY / HIGHLIGHT_LIGHT_HEIGHT**2 * (m["kd"] + m["ks"])


# ---------------------------------------------------------------------------------------------
# An area light sampled as points, near field

NEAR_FIELD_HALF = 0.5  # the light is 1 x 1
NEAR_FIELD_KD = 0.5
NEAR_FIELD_RADIANCE = 2.0


def near_field_floor(distance: float, samples: int = 16, method: str = "sampled", size: int = 48) -> dict:
    """A Lambertian floor (kd 0.5) at distance d under a 1 x 1 rectangle light (radiance 2) facing
    it, centred over the origin. The camera sits between them at 0.6·d, looking straight down
    with a 90° field of view: it sees the floor within about 0.6·d of the centre, where the
    light fills most of the sky."""
    return {
        "camera": {"eye": [0, 0.6 * distance, 0], "target": [0, 0, 0], "up": [0, 0, -1], "fov_deg": 90,
                   "near": 1e-3 * distance, "far": 10},
        "image": {"width": size, "height": size},
        "render": {"spp": 1, "shading": "phong", "shadows": True},
        "materials": {"floor": {"model": "lambert", "kd": NEAR_FIELD_KD}},
        "objects": [{"type": "rectangle", "material": "floor",
                     "transform": {"scale": 4, "rotate_deg": [-90, 0, 0]}}],
        "lights": [{"type": "area", "shape": "rectangle", "radiance": NEAR_FIELD_RADIANCE, "samples": samples,
                    "method": method, "transform": {"scale": [NEAR_FIELD_HALF, NEAR_FIELD_HALF, 1],
                                                    "rotate_deg": [90, 0, 0], "translate": [0, distance, 0]}}],
    }


def near_field_error(distance: float, samples: int, size: int = 48) -> float:
    """The relative RMSE of the sampled light against its closed form ("method": "exact", which
    the tests check against Lambert's formula), over the visible floor."""
    from .chart import relative_rmse

    sampled = _render(near_field_floor(distance, samples, "sampled", size))
    exact = _render(near_field_floor(distance, samples, "exact", size))
    return relative_rmse(sampled, exact)


# ---------------------------------------------------------------------------------------------
# BRDF sweeps: Fresnel, G, the lecture's forms


def _unit(theta: np.ndarray) -> np.ndarray:
    """Directions in the xz plane at angle theta from the normal +z, toward +x."""
    return np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], -1)


NORMAL = np.array([0.0, 0.0, 1.0])


def mirror_ratio(material: Mapping[str, Any], changed: Mapping[str, Any], theta: np.ndarray) -> np.ndarray:
    """f(changed material) / f(material), red channel, in the mirror configuration (wi and wo at
    ±theta, so H = N and V·H = cos theta): D and G are the same in both, so for a change of
    Fresnel term this is F'(cos theta) / F(cos theta)."""
    import lumen_cpp

    wo = _unit(theta)
    wi = wo * [-1.0, 1.0, 1.0]
    base = lumen_cpp.brdf(dict(material), wi, wo, NORMAL)[:, 0].astype(np.float64)
    other = lumen_cpp.brdf({**material, **changed}, wi, wo, NORMAL)[:, 0].astype(np.float64)
    return other / base


def normal_light_ratio(material: Mapping[str, Any], changed: Mapping[str, Any], theta: np.ndarray) -> np.ndarray:
    """f(changed) / f(material), red channel, with the light along the normal and the eye at
    theta from it: for a change of G this is G'(θ) / G(θ) (D and F see the same H)."""
    import lumen_cpp

    wo = _unit(theta)
    wi = np.broadcast_to(NORMAL, wo.shape)
    base = lumen_cpp.brdf(dict(material), wi, wo, NORMAL)[:, 0].astype(np.float64)
    other = lumen_cpp.brdf({**material, **changed}, wi, wo, NORMAL)[:, 0].astype(np.float64)
    return other / base


def phong_sweep(n: float, kd: float = 0.2, ks: float = 0.8, light_deg: float = 30.0, count: int = 4001):
    """The lecture's Phong, ρ = f·(N·L), with the light at light_deg and the eye swept through the
    mirror direction (within 1°, the mirror direction itself included). Returns (angles of the
    eye [rad], ρ), red channel. Its largest value is kd·cos(light_deg) + ks, at the mirror."""
    import lumen_cpp

    lt = math.radians(light_deg)
    theta = lt + np.radians(np.linspace(-1.0, 1.0, count))
    wo = _unit(theta)
    wi = np.broadcast_to(_unit(np.array([lt])) * [-1.0, 1.0, 1.0], wo.shape)
    f = lumen_cpp.brdf({"model": "phong", "kd": kd, "ks": ks, "n": n}, wi, wo, NORMAL)[:, 0].astype(np.float64)
    return theta, f * math.cos(lt)


def lecture_grazing(material: Mapping[str, Any], cos_v: np.ndarray, light_deg: float = 40.0) -> np.ndarray:
    """ρ = f·(N·L) of a material with the eye at N·V = cos_v (down to 0: exactly grazing) and the
    light at light_deg on the other side, red channel."""
    import lumen_cpp

    cos_v = np.asarray(cos_v, np.float64)
    wo = np.stack([np.sqrt(1.0 - cos_v**2), np.zeros_like(cos_v), cos_v], -1)
    lt = math.radians(light_deg)
    wi = np.broadcast_to([-math.sin(lt), 0.0, math.cos(lt)], wo.shape)
    return lumen_cpp.brdf(dict(material), wi, wo, NORMAL)[:, 0].astype(np.float64) * math.cos(lt)


# ---------------------------------------------------------------------------------------------
# Shadow-ray offsets: acne on curved and on very large surfaces, leaks at a contact


def uv_sphere_mesh(segments: int) -> tuple[np.ndarray, np.ndarray]:
    """The unit UV sphere with `segments` around and segments/2 rings (pole on +y), its normals
    the positions: the facets of a sphere tessellated that coarsely."""
    rings = segments // 2
    th = np.pi * np.arange(rings + 1) / rings
    ph = 2 * np.pi * np.arange(segments + 1) / segments
    T, P = np.meshgrid(th, ph, indexing="ij")
    vertices = np.stack([np.sin(T) * np.cos(P), np.cos(T), -np.sin(T) * np.sin(P)], -1).reshape(-1, 3)
    faces, row = [], segments + 1
    for i in range(rings):
        for j in range(segments):
            a = i * row + j
            b, c, d = a + row, a + row + 1, a + 1
            if i > 0:
                faces.append((a, b, d))
            if i < rings - 1:
                faces.append((d, b, c))
    return vertices, np.array(faces, dtype=np.int64)


def curved_acne_scene(segments: int, radius: float = 0.05, size: int = 96) -> dict:
    """A small sphere (radius 0.05) of `segments` facets around, filling the view, lit from the
    side so that the terminator crosses it; nothing else in the scene."""
    vertices, indices = uv_sphere_mesh(segments)
    return {
        "camera": {"eye": [0, 0, 4 * radius], "target": [0, 0, 0], "fov_deg": 36},
        "image": {"width": size, "height": size},
        "render": {"spp": 1, "shading": "phong"},
        "materials": {"m": {"model": "lambert", "kd": 0.8}},
        "objects": [{"type": "mesh", "material": "m", "vertices": vertices * radius, "normals": vertices,
                     "indices": indices}],
        "lights": [{"type": "directional", "direction": [-1, -0.3, -0.35], "irradiance": 3}],
    }


LEAK_AMBIENT = 0.05
LEAK_KD = 0.5


def large_plane_scene(scale: float, offset: float, wall: bool, size: int = 64) -> dict:
    """A floor of half-size 1e5·scale, optionally with a wall (1 high, 0.1 thick, 2 long) standing
    on it at x ∈ [-0.05, 0.05], everything scaled by `scale` and moved by (offset, 0, offset). A
    directional light at 30° elevation comes from -x. The camera looks straight down at the
    floor just behind the wall (x ∈ [0.11, 0.89] before scaling), which the wall shadows: with a
    wall every visible pixel is in shadow (the ambient term alone, Ia·kd); without one, every
    pixel is lit."""
    def place(p):
        return [offset + scale * p[0], scale * p[1], offset + scale * p[2]]

    objects = [{"type": "rectangle", "material": "floor",
                "transform": {"scale": 1e5 * scale, "rotate_deg": [-90, 0, 0], "translate": place([0, 0, 0])}}]
    if wall:
        objects.append({"type": "box", "material": "floor",
                        "transform": {"scale": [0.05 * scale, 0.5 * scale, 1.0 * scale],
                                      "translate": place([0, 0.5, 0])}})
    return {
        "camera": {"eye": place([0.5, 3, 0]), "target": place([0.5, 0, 0]), "up": [0, 0, -1], "fov_deg": 15,
                   "near": 0.01 * scale, "far": 10 * scale},
        "image": {"width": size, "height": size},
        "render": {"spp": 1, "shading": "phong"},
        "ambient": LEAK_AMBIENT,
        "materials": {"floor": {"model": "lambert", "kd": LEAK_KD}},
        "objects": objects,
        "lights": [{"type": "directional", "direction": [math.cos(math.radians(30)), -0.5, 0], "irradiance": 3}],
    }


def shadow_acne(doc: Mapping[str, Any], tolerance: float = 1e-3) -> tuple[int, int]:
    """(acne pixels, lit pixels) of a scene where nothing occludes the light: pixels that shadow
    rays make darker (by more than `tolerance`, relatively) than the same render without them,
    and the pixels the light reaches at all."""
    with_rays = _render(doc)
    without = _render(doc, shadows=False)
    lit = without.sum(-1) > 0
    acne = with_rays.sum(-1) < (1 - tolerance) * without.sum(-1)
    return int((acne & lit).sum()), int(lit.sum())


def light_leaks(doc: Mapping[str, Any], tolerance: float = 1e-3) -> int:
    """Pixels brighter than the ambient term alone in a large_plane_scene with its wall, where every
    pixel is in the wall's shadow: light leaking past the contact."""
    image = _render(doc)
    return int((image.sum(-1) > 3 * LEAK_AMBIENT * LEAK_KD * (1 + tolerance)).sum())


def finite(a: Any) -> bool:
    return bool(np.isfinite(np.asarray(a, np.float64)).all())


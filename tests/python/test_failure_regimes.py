"""Where the methods fail, measured (SPEC.md's table; lumen_cpp.failure_regimes builds the scenes
and sweeps, docs/atlas charts them). Each test measures the error in its regime against a closed
form computed here in numpy (float64), and checks that the output stays finite and bounded over
a seeded random sweep.

    Gouraud:   vertex values of the lecture's Phong, interpolated (the camera looks straight at
               the plane, so perspective-correct interpolation is linear there)
    near field: a rectangle of radiance Le parallel to the receiver, seen from below one corner at
               height h: F = 1/(2π)·[X/√(1+X²)·atan(Y/√(1+X²)) + Y/√(1+Y²)·atan(X/√(1+Y²))],
               X = a/h, Y = b/h (Howell's catalogue of configuration factors, C-11); E = π·Le·ΣF
               over the 4 rectangles that the point cuts the light into
    Fresnel:   dielectric, F = ½·(g−c)²/(g+c)²·(1 + (c(g+c)−1)²/(c(g−c)+1)²), g² = η² − 1 + c²
               (Cook & Torrance 1982, eq. 8); conductor, ½(|rs|² + |rp|²) with the complex
               index η + ik (Born & Wolf §14.4); Schlick 1994, F0 + (1 − F0)(1 − c)⁵
    G:         V-cavity min(1, 2(N·H)(N·V)/(V·H), 2(N·H)(N·L)/(V·H)); Smith height-correlated
               1/(1 + Λ(V) + Λ(L)), Λ = (−1 + √(1 + α²tan²θ))/2 for GGX (Heitz 2014, eq. 99)
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from lumen_cpp import failure_regimes as fr
from scene_math import normalize

RNG_SEED = 20240606


# ----------------------------------------------------------------------------- Gouraud
def lecture_phong_at(X, light, eye, material):
    """The lecture's Phong radiance at floor points X (..., 3), normal +y, point light of intensity I."""
    N = np.array([0.0, 1.0, 0.0])
    Lv = np.asarray(light, np.float64) - X
    d2 = np.sum(Lv * Lv, -1)
    L, V = normalize(Lv), normalize(np.asarray(eye, np.float64) - X)
    NoL = L @ N
    R = 2 * NoL[..., None] * N - L
    RoV = np.clip(np.sum(R * V, -1), 0, 1)
    return fr.HIGHLIGHT_INTENSITY / d2 * (material["kd"] * NoL + material["ks"] * RoV ** material["n"])


def gouraud_at_highlight(k):
    """The Gouraud value at P on the k x k grid: the lecture's Phong at the corners of the triangle
    holding P, weighted by P's barycentric coordinates (fr._grid_mesh's diagonal split)."""
    px, _, pz = fr.HIGHLIGHT_POINT
    h = 2.0 / k
    i, j = math.floor((px + 1) / h), math.floor((pz + 1) / h)
    u, v = (px + 1) / h - i, (pz + 1) / h - j
    x0, z0 = -1 + i * h, -1 + j * h
    a, b, c, d = ([x0, 0, z0], [x0 + h, 0, z0], [x0 + h, 0, z0 + h], [x0, 0, z0 + h])
    corners, weights = ([a, b, c], [1 - u, u - v, v]) if u >= v else ([a, d, c], [1 - v, v - u, u])
    eye, light = [px, 3.0, pz], [px, fr.HIGHLIGHT_LIGHT_HEIGHT, pz]
    values = lecture_phong_at(np.array(corners, np.float64), light, eye, fr.HIGHLIGHT_MATERIAL)
    return float(np.dot(weights, values))


def test_gouraud_misses_a_highlight_inside_a_coarse_triangle():
    m = fr.HIGHLIGHT_MATERIAL
    E = fr.HIGHLIGHT_INTENSITY / fr.HIGHLIGHT_LIGHT_HEIGHT**2
    peak = fr.highlight_closed_form()
    assert peak == pytest.approx(E * (m["kd"] + m["ks"]))
    assert fr.highlight_peak(1, "phong") == pytest.approx(peak, rel=1e-5)  # Phong shading finds it
    for k in (1, 2, 3, 64):
        expected = gouraud_at_highlight(k)
        got = fr.highlight_peak(k, "gouraud")
        assert got == pytest.approx(expected, rel=2e-3, abs=1e-4), k
        assert 0.0 <= got <= peak
    # The share of the peak that Gouraud shading loses at P: the specular term, E·ks = 80% of it,
    # nearly all, and some of the diffuse term (the corners are farther from the light)
    lost = {k: 1 - fr.highlight_peak(k, "gouraud") / peak for k in (1, 2, 64)}
    assert lost[1] > 0.85 and lost[2] > 0.8  # 88% and 83%
    assert lost[64] < 0.05  # cells of 1/32: the highlight spans several vertices


# ----------------------------------------------------------------------------- near field
def rectangle_corner_F(a, b, h):
    """Configuration factor from a point below one corner of an a x b rectangle, parallel, at height h."""
    X, Y = a / h, b / h
    sx, sy = np.sqrt(1 + X * X), np.sqrt(1 + Y * Y)
    return (X / sx * np.arctan(Y / sx) + Y / sy * np.arctan(X / sy)) / (2 * np.pi)


def near_field_closed_form(distance, size):
    """Lo at every pixel of fr.near_field_floor: the camera at 0.6·d looks straight down with a 90°
    field of view, image right = +x, image up = −z."""
    c = (np.arange(size) + 0.5) / size * 2 - 1
    x = c[None, :] * 0.6 * distance
    z = c[:, None] * 0.6 * distance  # row 0 is the top, −z
    a = fr.NEAR_FIELD_HALF
    F = sum(rectangle_corner_F(a + sx * x, a + sz * z, distance) for sx in (1, -1) for sz in (1, -1))
    return fr.NEAR_FIELD_KD / np.pi * np.pi * fr.NEAR_FIELD_RADIANCE * F


def rel_rmse(img, ref):
    return float(np.sqrt(np.mean((img - ref[..., None]) ** 2)) / np.sqrt(np.mean(ref**2)))


def test_point_sampling_an_area_light_fails_in_the_near_field():
    size = 32
    rng = np.random.default_rng(RNG_SEED)
    for d in (0.02, *rng.uniform(0.01, 0.05, 2)):
        ref = near_field_closed_form(d, size)
        exact = fr._render(fr.near_field_floor(d, 16, "exact", size))
        assert rel_rmse(exact, ref) < 2e-3  # the closed form in the renderer
        errors = []
        for n in (16, 256):
            img = fr._render(fr.near_field_floor(d, n, "sampled", size))
            assert fr.finite(img) and img.min() >= 0
            # each light point gives at most Le (d² is floored at its area): bounded by N·Le·kd/π
            assert img.max() <= n * fr.NEAR_FIELD_RADIANCE * fr.NEAR_FIELD_KD / np.pi
            errors.append(rel_rmse(img, ref))
        assert errors[0] > 0.5, (d, errors)  # 16 points 0.25 apart, 0.01-0.05 away: off by > 50%
        assert errors[1] < errors[0]
    # converges once the points are closer together than the distance: 1/√4096 = 0.016 < 0.05
    img = fr._render(fr.near_field_floor(0.05, 4096, "sampled", size))
    assert rel_rmse(img, near_field_closed_form(0.05, size)) < 0.01
    far = fr._render(fr.near_field_floor(0.5, 16, "sampled", size))  # far field: 16 points do
    assert rel_rmse(far, near_field_closed_form(0.5, size)) < 0.05


# ----------------------------------------------------------------------------- Fresnel
def fresnel_dielectric(c, eta):
    g = np.sqrt(eta * eta - 1 + c * c)
    return 0.5 * (g - c) ** 2 / (g + c) ** 2 * (1 + (c * (g + c) - 1) ** 2 / (c * (g - c) + 1) ** 2)


def fresnel_conductor(c, eta, k):
    n = eta + 1j * k
    root = np.sqrt(n * n - (1 - c * c))
    rs = (c - root) / (c + root)
    rp = (n * n * c - root) / (n * n * c + root)
    return 0.5 * (np.abs(rs) ** 2 + np.abs(rp) ** 2)


def schlick(c, F0):
    return F0 + (1 - F0) * (1 - c) ** 5


MICRO = {"model": "microfacet", "kd": 0.0, "roughness": 0.3}
CONDUCTORS = {"gold-like": (0.2, 3.6), "aluminium-like": (1.2, 7.0), "eta 2.5, k 3": (2.5, 3.0)}


def test_schlick_fresnel_at_high_index_and_for_conductors():
    rng = np.random.default_rng(RNG_SEED)
    theta = np.concatenate([np.radians(np.linspace(0, 89.9, 400)), rng.uniform(0, np.pi / 2 * 0.999, 200)])
    c = np.cos(theta)
    worst = {}
    for eta in (1.5, 2.5, 4.0):
        exact = fresnel_dielectric(c, eta)
        ratio = fr.mirror_ratio({**MICRO, "ior": eta, "fresnel": "exact"}, {"fresnel": "schlick"}, theta)
        assert fr.finite(ratio)
        expected = schlick(c, ((eta - 1) / (eta + 1)) ** 2) / exact
        np.testing.assert_allclose(ratio, expected, rtol=2e-4)
        worst[eta] = (np.abs(ratio - 1).max(), np.abs(ratio * exact - exact).max())
    assert worst[1.5][1] < 0.04 and 0.15 < worst[1.5][0] < 0.25  # small in F, 16% at 45°, 21% at 60°
    assert worst[4.0][0] > 0.3  # 35% near 85°
    assert worst[4.0][1] > 0.1
    for name, (eta, k) in CONDUCTORS.items():
        mat = {**MICRO, "eta": [eta] * 3, "k": [k] * 3, "fresnel": "conductor"}
        exact = fresnel_conductor(c, eta, k)
        ratio = fr.mirror_ratio(mat, {"fresnel": "schlick"}, theta)
        F0 = ((eta - 1) ** 2 + k * k) / ((eta + 1) ** 2 + k * k)
        np.testing.assert_allclose(ratio, schlick(c, F0) / exact, rtol=2e-4, err_msg=name)
        worst[name] = np.abs(ratio - 1).max()
    # the red channel of gold is nearly a mirror (F0 0.95): 2%; aluminium 12%; η 2.5, k 3: 25%
    assert worst["gold-like"] < 0.03 < worst["aluminium-like"] < 0.15 < worst["eta 2.5, k 3"] < 0.3


# ----------------------------------------------------------------------------- V-cavity G
def smith_ggx(NoV, NoL, a):
    def lam(cos):
        tan2 = (1 - cos * cos) / (cos * cos)
        return (-1 + np.sqrt(1 + a * a * tan2)) / 2

    return 1 / (1 + lam(NoV) + lam(NoL))


def test_vcavity_against_smith_at_grazing_angles():
    rng = np.random.default_rng(RNG_SEED)
    theta = np.concatenate([np.radians([0, 30, 60, 80, 85, 89, 89.9]), rng.uniform(0, np.pi / 2 * 0.9999, 200)])
    NoV, NoL = np.cos(theta), 1.0
    H = normalize(np.stack([np.sin(theta), np.zeros_like(theta), 1 + np.cos(theta)], -1))
    NoH, VoH = H[:, 2], np.sum(H * np.stack([np.sin(theta), 0 * theta, np.cos(theta)], -1), -1)
    for a in (0.1, 0.3, 0.6):
        ratio = fr.normal_light_ratio({**MICRO, "roughness": a}, {"geometry": "vcavity"}, theta)
        assert fr.finite(ratio) and (ratio > 0).all()
        vcavity = np.minimum(1, np.minimum(2 * NoH * NoV / VoH, 2 * NoH * NoL / VoH))
        np.testing.assert_allclose(ratio, vcavity / smith_ggx(NoV, NoL, a), rtol=2e-3, atol=1e-5)
        near = theta <= np.radians(30)
        assert np.abs(ratio[near] - 1).max() < 0.03
        grazing = ratio[theta >= np.radians(89)]
        # G_vcavity → 2(N·H)/(V·H)·cos θ and Smith's → 2 cos θ/α: V-cavity keeps about α of it
        assert grazing.max() < 1.1 * a + 0.05 and grazing.min() > 0.9 * a


# ----------------------------------------------------------------------------- the lecture's forms
def test_lecture_phong_at_very_high_n_stays_finite_and_bounded():
    rng = np.random.default_rng(RNG_SEED)
    kd, ks, light_deg = 0.2, 0.8, 30.0
    cos_l = math.cos(math.radians(light_deg))
    for n in (1e4, 1e5, 1e6, *10 ** rng.uniform(4, 30, 5)):
        theta, rho = fr.phong_sweep(n, kd, ks, light_deg)
        assert fr.finite(rho)
        peak = kd * cos_l + ks  # at the mirror direction, R·V = 1
        assert rho.max() <= peak * (1 + 1e-6) and rho.max() >= peak * (1 - 1e-5)
        # the lobe's width at half its height, cos(δ)^n = ½, where float32 directions resolve it
        # (R·V to about 1e-7, so up to n ≈ 1e6)
        if n <= 1e6:
            half_width = math.acos(0.5 ** (1 / n))
            above = theta[rho > kd * cos_l + ks / 2]
            width = (above.max() - above.min()) / 2
            assert width == pytest.approx(half_width, rel=0.1, abs=2 * (theta[1] - theta[0])), n
        assert rho.min() >= kd * cos_l * (1 - 1e-6)


def test_lecture_microfacet_at_grazing_view_stays_finite_and_bounded():
    rng = np.random.default_rng(RNG_SEED)
    cos_v = np.concatenate([10.0 ** -np.arange(1, 9), [0.0], rng.uniform(0, 1e-2, 50)])
    for dist in ("blinn", "beckmann", "ggx"):
        for geometry in ("vcavity", "smith"):
            for roughness in (0.05, 0.3, 1.0):
                mat = {"model": "microfacet", "form": "lecture", "distribution": dist, "geometry": geometry,
                       "roughness": roughness, "kd": 0.1, "ks": 1.0}
                rho = fr.lecture_grazing(mat, cos_v)
                assert fr.finite(rho) and (rho >= 0).all(), mat
                # continuous into N·V = 0: G vanishes like N·V, cancelling the lecture's 1/(N·V)
                limit = rho[cos_v == 0.0][0]
                np.testing.assert_allclose(rho[(cos_v > 0) & (cos_v < 1e-6)], limit, rtol=1e-3, atol=1e-6)
                # bounded: ρ ≤ kd·N·L + ks·D·F·2(N·H)/(V·H) with D and F at most their peaks
                # (the lecture's D peaks at 1 for Blinn, 1/(4m²) for Beckmann, 1/(π α²) for GGX)
                L = np.array([-math.sin(math.radians(40)), 0, math.cos(math.radians(40))])
                V = np.stack([np.sqrt(1 - cos_v**2), 0 * cos_v, cos_v], -1)
                Hv = normalize(L + V)
                d_max = {"blinn": 1.0, "beckmann": 1 / (4 * roughness**2), "ggx": 1 / (np.pi * roughness**2)}[dist]
                bound = 0.1 * L[2] + d_max * 2 * Hv[:, 2] / np.sum(V * Hv, -1)
                assert (rho <= bound * (1 + 1e-4)).all(), mat


# ----------------------------------------------------------------------------- shadow-ray offsets
def test_shadow_offsets_on_curved_and_on_very_large_surfaces():
    for segments in (6, 8, 12, 32):
        acne, lit = fr.shadow_acne(fr.curved_acne_scene(segments))
        assert lit > 2000  # the sphere fills the view; its lit side is in it
        assert acne <= 0.001 * lit, (segments, acne, lit)
    rng = np.random.default_rng(RNG_SEED)
    cases = [(1.0, 0.0), (1.0, 1e5), (1e4, 1e5), (1e-3, 0.0)]
    cases += [(10 ** rng.uniform(-3, 4), 10 ** rng.uniform(0, 5)) for _ in range(2)]
    # floor lit: kd/π·E⊥·cos + Ia·kd, with N·L = 0.5 (30° elevation); shadowed: Ia·kd
    lit_value = fr.LEAK_KD / np.pi * 3 * 0.5 + fr.LEAK_AMBIENT * fr.LEAK_KD
    for scale, offset in cases:
        open_floor = fr.large_plane_scene(scale, offset, wall=False)
        acne, lit = fr.shadow_acne(open_floor)
        assert acne == 0 and lit == 64 * 64, (scale, offset, acne)
        np.testing.assert_allclose(fr._render(open_floor), lit_value, rtol=1e-4)
        walled = fr.large_plane_scene(scale, offset, wall=True)
        assert fr.light_leaks(walled) == 0, (scale, offset)
        np.testing.assert_allclose(fr._render(walled), fr.LEAK_AMBIENT * fr.LEAK_KD, rtol=1e-4)

"""The atlas's failure-regime charts: for each regime of SPEC.md's table, the error there against
the knob that fixes it, from failure_regimes.py's scenes and sweeps (the tests check the same
numbers against closed forms). Each draw_* writes NAME.png and returns the page's entry: name,
title, caption and a small table (header row first)."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import failure_regimes as fr
from ._matplotlib import pyplot

DPI = 80


def _figure(panels: int = 1):
    plt = pyplot("atlas")
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 3.8), layout="constrained", squeeze=False)
    return plt, fig, list(axes[0])


def _save(plt, fig, out: Path, name: str) -> None:
    fig.savefig(out / f"{name}.png", dpi=DPI)
    plt.close(fig)


def draw_gouraud(out: Path, quick: bool) -> dict[str, Any]:
    ks = [1, 2, 4, 8, 16, 32, 64] if not quick else [1, 4, 16]
    peak = fr.highlight_closed_form()
    gouraud = [fr.highlight_peak(k, "gouraud") for k in ks]
    flat = [fr.highlight_peak(k, "flat") for k in ks]
    phong = fr.highlight_peak(1, "phong")
    plt, fig, (ax,) = _figure()
    ax.plot(ks, [1 - g / peak for g in gouraud], "o-", label="gouraud")
    ax.plot(ks, [abs(1 - f / peak) for f in flat], "s--", label="flat")
    ax.axhline(abs(1 - phong / peak) + 1e-7, color="k", lw=0.8, ls=":", label="phong (≈ 0)")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("cells per side of the quad (2 triangles each)")
    ax.set_ylabel("share of the peak lost at the highlight")
    ax.set_title("Gouraud misses a highlight inside a coarse triangle", fontsize=9)
    ax.legend(fontsize=8)
    _save(plt, fig, out, "regime_gouraud_highlight")
    return {"name": "regime_gouraud_highlight", "title": "Gouraud shading and a highlight inside a triangle",
            "caption": f"The lecture's Phong (n = {fr.HIGHLIGHT_MATERIAL['n']}) on a 2 × 2 quad, light and eye "
                       f"straight above a point inside one triangle: the closed form there is E⊥·(kd + ks) = "
                       f"{peak:g}. Gouraud interpolates the corners' values and loses the highlight until the "
                       "cells are small against it; Phong shading finds it on 2 triangles.",
            "table": [["cells per side", "gouraud", "flat", "phong", "closed form"]] +
                     [[str(k), f"{g:.4f}", f"{f:.4f}", f"{phong:.4f}", f"{peak:.4f}"]
                      for k, g, f in zip(ks, gouraud, flat)]}


def draw_near_field(out: Path, quick: bool) -> dict[str, Any]:
    distances = [0.02, 0.05, 0.1, 0.5] if not quick else [0.05, 0.5]
    counts = [1, 4, 16, 64, 256, 1024, 4096] if not quick else [1, 16]
    size = 48 if not quick else 16
    errors = {d: [fr.near_field_error(d, n, size) for n in counts] for d in distances}
    plt, fig, (ax,) = _figure()
    for d, e in errors.items():
        ax.plot(counts, e, "o-", label=f"d = {d:g}")
    ax.plot(counts, [1 / math.sqrt(n) * 0.5 for n in counts], color="0.6", ls=":", label="spacing/2 = 0.5/√N")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("points on the light (area_samples)")
    ax.set_ylabel("rel. RMSE against the closed form")
    ax.set_title("Point-sampling a 1 × 1 light at distance d", fontsize=9)
    ax.legend(fontsize=8)
    _save(plt, fig, out, "regime_near_field")
    return {"name": "regime_near_field", "title": "An area light sampled as points, in the near field",
            "caption": "A Lambertian floor at distance d under a 1 × 1 rectangle light, against the closed form "
                       "(`\"method\": \"exact\"`, Lambert's polygon formula; the test checks it against the "
                       "configuration factor of a parallel rectangle). The points' 1/d² is floored at their own "
                       "area, so the error stays bounded (≤ 100%), and falls once the points are closer together "
                       "than d.",
            "table": [["d", *(f"N = {n}" for n in counts)]] +
                     [[f"{d:g}", *(f"{x:.3g}" for x in e)] for d, e in errors.items()]}


def draw_fresnel(out: Path, quick: bool) -> dict[str, Any]:
    theta = np.radians(np.linspace(0, 89.5, 90 if quick else 360))
    base = {"model": "microfacet", "kd": 0.0, "roughness": 0.3}
    cases = {f"dielectric η = {eta:g}": {**base, "ior": eta, "fresnel": "exact"} for eta in (1.5, 2.5, 4.0)}
    cases.update({"conductor η 0.2, k 3.6 (gold, red)": {**base, "eta": [0.2] * 3, "k": [3.6] * 3, "fresnel": "conductor"},
                  "conductor η 1.2, k 7 (aluminium)": {**base, "eta": [1.2] * 3, "k": [7.0] * 3, "fresnel": "conductor"},
                  "conductor η 2.5, k 3": {**base, "eta": [2.5] * 3, "k": [3.0] * 3, "fresnel": "conductor"}})
    plt, fig, (ax,) = _figure()
    table = [["material", "largest relative error (absolute value)", "at φ", "at 45°"]]
    for label, mat in cases.items():
        err = fr.mirror_ratio(mat, {"fresnel": "schlick"}, theta) - 1
        ax.plot(np.degrees(theta), 100 * err, label=label, ls="-" if "dielectric" in label else "--")
        i = int(np.argmax(np.abs(err)))
        at45 = float(np.interp(45.0, np.degrees(theta), err))
        table.append([label, f"{100 * abs(err[i]):.1f}%", f"{np.degrees(theta[i]):.0f}°", f"{100 * at45:+.1f}%"])
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("angle of incidence on the facet φ [deg]")
    ax.set_ylabel("Schlick / exact − 1 [%]")
    ax.set_title("Schlick's Fresnel against the exact one", fontsize=9)
    ax.legend(fontsize=7)
    _save(plt, fig, out, "regime_fresnel_schlick")
    return {"name": "regime_fresnel_schlick", "title": "Schlick's Fresnel at high index and for conductors",
            "caption": "F_schlick/F_exact − 1 from lumen_cpp.brdf in the mirror configuration (H = N, so D and G "
                       "cancel). At η = 1.5 the absolute error stays under 0.04 but the relative one exceeds 20%; it "
                       "grows with the index and for conductors of small k/η. The fix is `\"fresnel\": \"exact\"` "
                       "(or `\"conductor\"`); the render cost is in materials_fresnel_geometry above.",
            "table": table}


def draw_vcavity(out: Path, quick: bool) -> dict[str, Any]:
    theta = np.radians(np.linspace(0, 89.9, 90 if quick else 400))
    plt, fig, (ax,) = _figure()
    table = [["roughness α", "G_vcavity/G_smith at 60°", "at 85°", "at 89.9°"]]
    for a in (0.1, 0.3, 0.6):
        ratio = fr.normal_light_ratio({"model": "microfacet", "kd": 0.0, "roughness": a}, {"geometry": "vcavity"},
                                      theta)
        ax.plot(np.degrees(theta), ratio, label=f"α = {a:g}")
        at = [float(np.interp(x, np.degrees(theta), ratio)) for x in (60, 85, 89.9)]
        table.append([f"{a:g}", *(f"{x:.3f}" for x in at)])
    ax.axhline(1, color="k", lw=0.6)
    ax.set_xlabel("view angle from the normal θ [deg] (light along the normal)")
    ax.set_ylabel("G_vcavity / G_smith")
    ax.set_title("V-cavity G against Smith's (GGX), toward grazing", fontsize=9)
    ax.legend(fontsize=8)
    _save(plt, fig, out, "regime_vcavity_grazing")
    return {"name": "regime_vcavity_grazing", "title": "V-cavity G at grazing angles",
            "caption": "The ratio of the two G terms from lumen_cpp.brdf (same D and F). Both vanish like cos θ at "
                       "grazing, V-cavity's as 2(N·H)/(V·H)·cos θ and Smith's as 2 cos θ/α, so V-cavity keeps about "
                       "α of Smith's there; within 30° of the normal they agree to 3%.",
            "table": table}


def draw_lecture(out: Path, quick: bool) -> dict[str, Any]:
    ns = 10.0 ** np.arange(0, 31, 3 if quick else 1)
    kd, ks = 0.2, 0.8
    peaks, lows = [], []
    for n in ns:
        _, rho = fr.phong_sweep(n, kd, ks, count=401 if quick else 4001)
        peaks.append(rho.max())
        lows.append(rho.min())
    cos_v = np.concatenate([10.0 ** -np.arange(0, 9, 0.25), [0.0]])
    plt, fig, (a1, a2) = _figure(2)
    bound = kd * math.cos(math.radians(30)) + ks
    a1.plot(ns, peaks, "o-", label="largest ρ over the sweep")
    a1.plot(ns, lows, "s-", label="smallest ρ")
    a1.axhline(bound, color="k", ls=":", lw=0.8, label="kd·cos + ks (the bound)")
    a1.set_xscale("log")
    a1.set_xlabel("Phong exponent n")
    a1.set_ylabel("ρ = f·(N·L)")
    a1.set_title("The lecture's Phong at huge n: finite, bounded", fontsize=9)
    a1.legend(fontsize=7)
    table = [["material (form lecture, α 0.3)", "ρ at N·V = 0.1", "1e-4", "0 (grazing)"]]
    shown = np.where(cos_v > 0, cos_v, 10.0 ** -9)
    for dist in ("blinn", "beckmann", "ggx"):
        for geometry in ("vcavity", "smith"):
            mat = {"model": "microfacet", "form": "lecture", "distribution": dist, "geometry": geometry,
                   "roughness": 0.3, "kd": 0.1}
            rho = fr.lecture_grazing(mat, cos_v)
            a2.plot(shown, rho, label=f"{dist}, {geometry}", ls="-" if geometry == "vcavity" else "--")
            pick = [float(np.interp(x, cos_v[::-1], rho[::-1])) for x in (0.1, 1e-4)]
            table.append([f"{dist}, {geometry}", f"{pick[0]:.4f}", f"{pick[1]:.4f}", f"{rho[-1]:.4f}"])
    a2.set_xscale("log")
    a2.set_xlabel("N·V (1e-9 stands for 0)")
    a2.set_ylabel("ρ")
    a2.set_title("The lecture's microfacet form as N·V → 0", fontsize=9)
    a2.legend(fontsize=6)
    _save(plt, fig, out, "regime_lecture_limits")
    return {"name": "regime_lecture_limits", "title": "The lecture's Phong at very high n, its microfacet form at grazing",
            "caption": "Left: the eye swept within 1° of the mirror direction (included), light at 30°: the peak "
                       f"stays at the bound kd·cos + ks = {bound:.4f} up to n = 1e30 (pow underflows to 0 off the "
                       "mirror, never to Inf or NaN). Right: D·G·F/(N·V) with N·V floored at 1e-6; G vanishes like "
                       "N·V, so ρ goes to a finite limit.",
            "table": table}


def draw_shadows(out: Path, quick: bool) -> dict[str, Any]:
    segments = [6, 8, 12, 16, 32, 64] if not quick else [6, 16]
    curved = [fr.shadow_acne(fr.curved_acne_scene(s, size=48 if quick else 96)) for s in segments]
    scales = [(1e-3, 0.0), (1.0, 0.0), (1.0, 1e4), (1.0, 1e5), (1e3, 1e5), (1e4, 1e5)]
    if quick:
        scales = scales[1:4:2]
    large = [(fr.shadow_acne(fr.large_plane_scene(s, o, False))[0], fr.light_leaks(fr.large_plane_scene(s, o, True)))
             for s, o in scales]
    plt, fig, (a1, a2) = _figure(2)
    a1.bar([str(s) for s in segments], [100 * a / max(lit, 1) for a, lit in curved], color="#1f77b4")
    a1.set_ylim(0, 1)
    a1.set_xlabel("segments around a sphere of radius 0.05 (mesh)")
    a1.set_ylabel("acne pixels [% of the lit pixels]")
    a1.set_title("Shadow acne on a highly curved surface", fontsize=9)
    for i, (a, lit) in enumerate(curved):
        a1.annotate(f"{a} of {lit}", (i, 0.02), ha="center", fontsize=7)
    labels = [f"×{s:g}\n+{o:g}" for s, o in scales]
    x = np.arange(len(scales))
    a2.bar(x - 0.2, [a for a, _ in large], 0.4, label="acne pixels (open floor)")
    a2.bar(x + 0.2, [lk for _, lk in large], 0.4, label="leak pixels (behind the wall)")
    for i, (a, lk) in enumerate(large):
        a2.annotate(f"{a} / {lk}", (i, 0.1), ha="center", fontsize=7)
    a2.set_xticks(x, labels, fontsize=7)
    a2.set_ylim(0, max(5, max(max(p) for p in large) * 1.2))
    a2.set_xlabel("scene scale and offset of a floor 1e5·scale across")
    a2.set_ylabel(f"pixels of {64 * 64}")
    a2.set_title("Acne and light leaks on a very large surface", fontsize=9)
    a2.legend(fontsize=7)
    _save(plt, fig, out, "regime_shadow_offsets")
    table = [["case", "acne pixels", "lit pixels", "leak pixels"]]
    table += [[f"sphere, {s} segments", str(a), str(lit), "–"] for s, (a, lit) in zip(segments, curved)]
    table += [[f"floor ×{s:g}, offset {o:g}", str(a), str(64 * 64), str(lk)] for (s, o), (a, lk) in zip(scales, large)]
    return {"name": "regime_shadow_offsets", "title": "Shadow-ray offsets on curved and on very large surfaces",
            "caption": "Acne: pixels that shadow rays darken where nothing occludes the light (a lone sphere, an "
                       "open floor). Leaks: lit pixels on a floor that a wall standing on it shadows entirely, seen "
                       "next to the contact. The offset (Wächter & Binder, scaled with the coordinates) and the "
                       "lift onto the smooth surface (Hanika) keep both at or near 0 from 1e-3 to 1e4 scene units "
                       "and 1e5 units from the origin.",
            "table": table}


DRAWERS: tuple[Callable[[Path, bool], dict[str, Any]], ...] = (
    draw_gouraud, draw_near_field, draw_fresnel, draw_vcavity, draw_lecture, draw_shadows)


def draw_all(out: Path, quick: bool, log: Callable[[str], Any] = lambda line: None) -> list[dict[str, Any]]:
    entries = []
    for draw in DRAWERS:
        entries.append(draw(out, quick))
        log(f"{entries[-1]['name']}: done")
    return entries

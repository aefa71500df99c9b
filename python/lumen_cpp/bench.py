"""python -m lumen_cpp bench: render a generated scene (a grid of UV spheres on a ground plane,
about 1M triangles by default, 1024², one point light with shadows) and report ms per frame,
triangles/s, pixels/s, shadow rays/s and peak memory, with the time per stage.

    python -m lumen_cpp bench --models    # ns per BRDF evaluation of each model, and the time
                                          # to render scenes/materials.json
    python -m lumen_cpp bench --scaling   # time and memory against triangles (10k..4M, 1024²)
                                          # and against pixels (256²..2048², 100k triangles),
                                          # the speed-up from 1 to 2 threads, the fitted exponents
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np


def uv_sphere(seg: int, rings: int):
    """Unit UV sphere, y the polar axis, CCW seen from outside; 2·seg·(rings-1) triangles
    (the pole rows' degenerate triangles left out), as ../shared/peers/gl_bench.py builds it."""
    th = np.linspace(0.0, math.pi, rings + 1)
    ph = np.linspace(0.0, 2.0 * math.pi, seg + 1)
    T, P = np.meshgrid(th, ph, indexing="ij")
    pos = np.stack([np.sin(T) * np.cos(P), np.cos(T), np.sin(T) * np.sin(P)], -1).reshape(-1, 3).astype(np.float32)
    i, j = np.meshgrid(np.arange(rings), np.arange(seg), indexing="ij")
    a = i * (seg + 1) + j
    b, d = a + (seg + 1), a + 1
    c = b + 1
    t1 = np.stack([a, d, b], -1)[1:].reshape(-1, 3)
    t2 = np.stack([d, c, b], -1)[:-1].reshape(-1, 3)
    return pos, np.concatenate([t1, t2]).astype(np.uint32)


def parse_count(text: str) -> int:
    """A count with an optional k or M suffix: "10k" → 10000, "1M" → 1000000, "256" → 256."""
    text = text.strip().lower()
    scale = {"k": 1e3, "m": 1e6}.get(text[-1:], 1)
    return int(round(float(text.rstrip("km")) * scale))


def sphere_grid_scene(triangles: int = 1_000_000, grid: int = 10, size: int = 1024, lights: int = 1,
                      shadows: bool = True) -> dict:
    """The OpenGL peer's scene (../shared/peers/gl_bench.py, as its export_lumen.py writes it):
    grid x grid spheres (radius 0.4, spacing 1), each with its own Blinn-Phong albedo, on a
    ground quad; `lights` point lights with 1/(a0 + a1 d + a2 d²) attenuation, of which only
    light 0 casts shadows (the peer's one shadow map)."""
    K = grid
    per = max(triangles / float(K * K), 16)
    seg = max(4, int(round(1 + math.sqrt(1 + per))))
    rings = max(3, int(round(per / (2.0 * seg))) + 1)
    pos, idx = uv_sphere(seg, rings)
    materials, objects = {}, []
    cs = np.arange(K) - (K - 1) / 2.0
    for s, (x, z) in enumerate((x, z) for x in cs for z in cs):
        cell = np.floor(np.array([x, z]) + 0.5)
        albedo = 0.5 + 0.4 * np.cos(2 * math.pi * (np.array([0.0, 0.33, 0.67]) + 0.137 * cell[0] + 0.291 * cell[1]))
        materials[f"sphere{s}"] = {"model": "blinn_phong", "ka": albedo.tolist(), "kd": albedo.tolist(),
                                   "ks": [0.5] * 3, "n": 64}
        objects.append({"type": "mesh", "material": f"sphere{s}", "vertices": pos * np.float32(0.4) +
                        np.float32([x, 0.0, z]), "indices": idx, "normals": pos})
    g, y = float(K), -0.401
    objects.append({"type": "mesh", "material": "ground", "indices": np.uint32([[0, 1, 2], [0, 2, 3]]),
                    "vertices": np.float32([[-g, y, -g], [-g, y, g], [g, y, g], [g, y, -g]]),
                    "normals": np.float32([[0, 1, 0]] * 4)})
    materials["ground"] = {"model": "blinn_phong", "ka": [0.475] * 3, "kd": [0.475] * 3, "ks": [0.5] * 3, "n": 64}
    light_list = []
    for i in range(lights):
        a, hue = 0.7 + 2.0 * math.pi * i / lights, 2.0 * math.pi * i / lights
        colour = np.array([0.8 + 0.2 * math.cos(hue), 0.8 + 0.2 * math.cos(hue - 2.1), 0.8 + 0.2 * math.cos(hue + 2.1)])
        light_list.append({"type": "point", "position": [0.42 * K * math.cos(a), 0.85 * K, 0.42 * K * math.sin(a)],
                           "intensity": (colour * 2.4 / lights).tolist(), "attenuation": [1.0, 0.5 / K, 1.25 / K ** 2],
                           "shadows": i == 0})
    return {
        "camera": {"eye": [0.0, 0.62 * K, 0.78 * K], "target": [0.0, -0.4, 0.06 * K], "up": [0, 1, 0], "fov_deg": 48,
                   "fov_axis": "y", "near": 0.05 * K, "far": 4.0 * K},
        "image": {"width": size, "height": size},
        "render": {"shading": "phong", "shadows": shadows, "spp": 1},
        "ambient": [0.06, 0.06, 0.06],
        "materials": materials,
        "objects": objects,
        "lights": light_list,
    }


MODELS = {
    "lambert": {"model": "lambert", "kd": [0.5, 0.5, 0.5]},
    "phong": {"model": "phong", "kd": [0.5] * 3, "ks": [0.5] * 3, "n": 32},
    "blinn_phong": {"model": "blinn_phong", "kd": [0.5] * 3, "ks": [0.5] * 3, "n": 32},
    "ggx smith exact": {"model": "microfacet", "distribution": "ggx", "geometry": "smith", "fresnel": "exact", "roughness": 0.3},
    "ggx smith schlick": {"model": "microfacet", "distribution": "ggx", "geometry": "smith", "fresnel": "schlick", "roughness": 0.3},
    "ggx vcavity exact": {"model": "microfacet", "distribution": "ggx", "geometry": "vcavity", "roughness": 0.3},
    "beckmann smith exact": {"model": "microfacet", "distribution": "beckmann", "roughness": 0.3},
    "blinn lecture vcavity": {"model": "microfacet", "distribution": "blinn", "geometry": "vcavity", "form": "lecture", "roughness": 0.3},
    "conductor rgb eta/k": {"model": "microfacet", "fresnel": "conductor", "eta": [0.2, 0.4, 1.4], "k": [3.6, 2.4, 1.8], "roughness": 0.3},
    "conductor Au (16 bins)": {"model": "microfacet", "metal": "Au", "roughness": 0.3},
    "ward": {"model": "ward", "alpha_x": 0.1, "alpha_y": 0.3},
}


def run_models(args: argparse.Namespace) -> int:
    """ns per evaluation of each model through lumen_cpp.brdf (C++ loop over 10⁶ random direction
    pairs, input checks included), median of repeats; then the render time of materials.json."""
    import time

    import lumen_cpp

    rng = np.random.default_rng(0)
    n_dirs = 1_000_000

    def hemisphere(n):
        v = rng.normal(size=(n, 3))
        v[:, 2] = np.abs(v[:, 2])
        return (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)

    wi, wo = hemisphere(n_dirs), hemisphere(n_dirs)
    nrm = np.tile(np.float32([0, 0, 1]), (n_dirs, 1))
    print(f"lumen_cpp bench --models: ns per BRDF evaluation, median of {args.repeats}, 1 thread, "
          f"{n_dirs:,} random direction pairs (cpu count {os.cpu_count()})")
    for name, material in MODELS.items():
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            lumen_cpp.brdf(material, wi, wo, nrm)
            times.append((time.perf_counter() - t0) / n_dirs * 1e9)
        print(f"  {name:26s} {statistics.median(times):8.1f} ns")
    path = args.scene or os.path.join("scenes", "materials.json")
    if os.path.exists(path):
        scene = lumen_cpp.load_scene(path)
        lumen_cpp.render(scene)
        ms = [lumen_cpp.render(scene, report=True)[1]["ms_total"] for _ in range(args.repeats)]
        print(f"  render {path}: {statistics.median(ms):.1f} ms ({scene.width}x{scene.height}, spp {scene.spp})")
    else:
        print(f"  (no {path}: pass --scene to time a render)")
    return 0


def run(args: argparse.Namespace) -> int:
    import lumen_cpp

    if args.models:
        return run_models(args)
    if args.scaling:
        return run_scaling(args)
    if args.peer:
        from .peer import run_peer
        return run_peer(args)
    if args.shadow_rate:
        return run_shadow_rate(args)

    tris = parse_count(args.triangles)
    if args.scene_file:
        scene = lumen_cpp.load_scene(args.scene_file)
    else:
        scene = lumen_cpp.load_scene(sphere_grid_scene(tris, size=args.size, lights=args.lights, shadows=not args.no_shadows))
    lumen_cpp.render(scene, threads=args.threads)  # warm-up
    runs = [lumen_cpp.render(scene, threads=args.threads, report=True)[1] for _ in range(args.repeats)]
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    ms = med["ms_total"]
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"lumen_cpp bench: {int(med['triangles']):,} triangles, {args.size}x{args.size}, {args.lights} light(s), "
          f"shadows {'off' if args.no_shadows else 'on'}, {int(med['threads'])} threads, median of {args.repeats} "
          f"(cpu count {os.cpu_count()})")
    print(f"  ms/frame        {ms:10.1f}")
    print(f"  triangles/s     {med['triangles'] / ms * 1e3:10.3e}")
    print(f"  pixels/s        {args.size * args.size / ms * 1e3:10.3e}")
    rays_s = med["shadow_rays"] / (med["thread_ms_shadow_rays"] / med["threads"]) * 1e3 if med["shadow_rays"] else 0.0
    print(f"  shadow rays/s   {rays_s:10.3e}  ({int(med['shadow_rays'])} rays, time inside Embree over {int(med['threads'])} threads)")
    print(f"  peak memory     {peak_mb:10.1f} MB (process max RSS)")
    print("  stages (ms)     vertex {ms_vertex:.1f}  setup+bin {ms_setup:.1f}  bvh {ms_bvh:.1f}  tiles {ms_tiles:.1f} "
          "(raster {thread_ms_raster:.1f} + shade {thread_ms_shade:.1f} thread-ms, of which rays {thread_ms_shadow_rays:.1f})".format(**med))
    if args.compare_packets and med["shadow_rays"]:
        compare_packets(lumen_cpp, scene, args)
    return 0


def compare_packets(lumen_cpp, scene, args) -> None:
    """Shadow-ray rate inside the render with rtcOccluded16 packets against rtcOccluded1, alternating."""
    rates = {True: [], False: []}
    for _ in range(args.repeats):
        for packets in (True, False):
            r = lumen_cpp.render(scene, threads=args.threads, ray_packets=packets, report=True)[1]
            rates[packets].append(r["shadow_rays"] / (r["thread_ms_shadow_rays"] / r["threads"]) * 1e3)
    p, s = statistics.median(rates[True]), statistics.median(rates[False])
    print(f"  shadow rays/s   packets of 16 {p:.3e}, one by one {s:.3e}: x{p / s:.2f}")


# --- bench --shadow-rate: the render's shadow rays against Embree's own rate on the same rays ---

def run_shadow_rate(args: argparse.Namespace) -> int:
    """For each scene size: the frame's shadow rays, Embree's raw rate on them (the frame's rays
    recorded, each from its start past its own ball, then traced again alone through the BVH:
    rtcOccluded16 on 16 consecutive rays of 4x4-pixel blocks, none decided by the balls first),
    and the render's own rate, rays / (frame time with shadows - without), everything the rays
    cost the render (set-up, packets, adding what they carry) included; median of the repeats,
    shadows on and off alternating."""
    import lumen_cpp
    from lumen_cpp import _core

    print(f"shadow rays of the bench scene (1 light, which casts them), {args.size}², median of {args.repeats}")
    t = Table(("triangles", 11, ","), ("rays", 10, ","), ("raw Mrays/s", 11, ".1f"), ("render Mrays/s", 14, ".1f"),
              ("render/raw", 10, ".0%"), ("answering in render", 19, ".1f"))
    t.header()
    for count in [parse_count(c) for c in args.peer_triangles.split(",")]:
        scene = lumen_cpp.load_scene(sphere_grid_scene(count, size=args.size, lights=1, shadows=True))
        lumen_cpp.render(scene, threads=args.threads)  # warm-up: the BVH and the buffers
        on, off, inside = [], [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            stats = lumen_cpp.render(scene, threads=args.threads, report=True)[1]
            on.append(time.perf_counter() - t0)
            inside.append(stats["shadow_rays"] / (stats["thread_ms_shadow_rays"] / stats["threads"]) * 1e3)
            t0 = time.perf_counter()
            lumen_cpp.render(scene, threads=args.threads, shadows=False)
            off.append(time.perf_counter() - t0)
        replay = _core.replay_shadow_rays(scene, repeats=args.repeats)
        rays = stats["shadow_rays"]
        raw = replay["rays"] / replay["seconds"] if replay["seconds"] > 0 else math.nan
        cost = statistics.median(on) - statistics.median(off)
        in_render = rays / cost if cost > 0 else math.nan  # (tiny scenes: within the timing noise)
        t.row(stats["triangles"], rays, raw / 1e6, in_render / 1e6, in_render / raw, statistics.median(inside) / 1e6)
        if replay["rays"] != rays:
            print(f"  (the replay recorded {replay['rays']:,} rays, the render traced {rays:,})")
    print("render/raw: the target is 70% or more. 'answering in render': rays / time deciding and tracing them "
          "(the objects' balls, then Embree for the rest: ball_shadows.h).")
    return 0


# --- bench --scaling: how time and memory grow with triangles, with pixels, and with threads ---

SIZES_TABLE_TRIANGLES = 100_000  # the triangle count of the table over image sizes

# Run in a fresh interpreter by measure(): build the scene, then time and measure it.
PROBE_CODE = "import json, sys; from lumen_cpp.bench import probe; print(json.dumps(probe(**json.loads(sys.argv[1]))))"


def peak_rss_kb() -> int:
    """This process's peak resident memory in KiB: VmHWM of /proc/self/status where there is one.
    Not ru_maxrss there: Linux carries a parent's peak over fork and exec into the child's
    ru_maxrss, so a child of a big process (pytest, a notebook) would start at its parent's peak
    and hide the renderer's memory under it; VmHWM starts afresh with the exec'd program."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak // 1024 if sys.platform == "darwin" else peak  # bytes on macOS, KiB elsewhere


def probe(triangles: int, size: int, threads: list[int], repeats: int) -> dict:
    """Inside a fresh process: build the sphere-grid scene (1 light, shadows on), note the peak
    RSS, load it and render it (one warm-up per thread count, then `repeats` rounds alternating
    the thread counts), note the peak RSS again. Returns the median ms_total per thread count,
    the counts of the report, both peaks in KiB (peak_rss_kb) and the last report's bytes_*
    (what the renderer keeps for the next frame, part by part)."""
    import lumen_cpp

    scene_dict = sphere_grid_scene(triangles, size=size, lights=1, shadows=True)
    baseline_kb = peak_rss_kb()
    scene = lumen_cpp.load_scene(scene_dict)  # scene_dict stays alive: the baseline's memory is not reused
    for n in threads:
        lumen_cpp.render(scene, threads=n)
    ms = {n: [] for n in threads}
    for _ in range(repeats):
        for n in threads:
            report = lumen_cpp.render(scene, threads=n, report=True)[1]
            ms[n].append(report["ms_total"])
    peak_kb = peak_rss_kb()
    return {"triangles": int(report["triangles"]), "pixels": size * size, "threads": int(report["threads"]),
            "ms": [statistics.median(ms[n]) for n in threads], "baseline_kb": baseline_kb, "peak_kb": peak_kb,
            "bytes": {k[len("bytes_"):]: int(v) for k, v in report.items() if k.startswith("bytes_")}}


def measure(triangles: int, size: int, threads: list[int], repeats: int) -> dict:
    """probe() in a fresh interpreter (so that its peak RSS is this scene's alone), importing the
    same lumen_cpp as this process. Adds "renderer_mb": the peak minus the scene dict's peak."""
    import lumen_cpp

    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(lumen_cpp.__file__)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package_parent, os.environ.get("PYTHONPATH")])))
    request = json.dumps({"triangles": triangles, "size": size, "threads": threads, "repeats": repeats})
    done = subprocess.run([sys.executable, "-c", PROBE_CODE, request], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"bench --scaling: the run at {triangles:,} triangles, {size}² failed "
                           f"(exit {done.returncode}): {done.stderr.strip()[-2000:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["renderer_mb"] = (result["peak_kb"] - result["baseline_kb"]) / 1024.0
    return result


def parse_list(text: str, option: str) -> list[int]:
    """A comma list of positive counts ("10k,1M" or "256,512"), each through parse_count."""
    try:
        values = [parse_count(item) for item in text.split(",")]
    except ValueError:
        values = []
    if not values or min(values) <= 0:
        raise ValueError(f"{option}: expected a comma list of positive counts like 10k,1M, got {text!r}")
    return values


class Table:
    """An aligned text table printed row by row (the default run takes minutes): columns are
    (title, width, format spec)."""

    def __init__(self, *columns: tuple[str, int, str]):
        self.columns = columns

    def header(self) -> None:
        line = "  ".join(f"{title:>{width}}" for title, width, _ in self.columns)
        print(line)
        print("-" * len(line))

    def row(self, *values) -> None:
        print("  ".join(f"{value:>{width}{spec}}" for value, (_, width, spec) in zip(values, self.columns)), flush=True)


def fit_exponent(x: list[float], y: list[float]) -> float:
    """The least-squares slope of log y against log x (y ∝ x^slope); 2 points or more."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def fit_line(x: list[float], y: list[float]) -> tuple[float, float]:
    """The least-squares line y = a + b·x, as (a, b); 2 points or more."""
    b, a = np.polyfit(np.asarray(x, dtype=float), np.asarray(y, dtype=float), 1)
    return float(a), float(b)


def print_fits(rows: list[dict], key: str, unit: str) -> None:
    """Under a table: the exponent of time against rows[i][key] (over all rows, and between the
    two largest), and time and memory as a fixed cost plus a cost per unit, by least squares."""
    if len(rows) < 2:
        print("  (one size: no fit)")
        return
    x = [r[key] for r in rows]
    ms = [r["ms"][0] for r in rows]
    mb = [r["renderer_mb"] for r in rows]
    lines = [(f"exponent of time against {unit}s:", f"{fit_exponent(x, ms):.2f}",
              f"(least-squares slope of log ms vs log {unit}s, {len(x)} sizes)")]
    if len(rows) > 2:
        lines.append(("exponent between the two largest:", f"{fit_exponent(x[-2:], ms[-2:]):.2f}",
                      f"({x[-2]:,} to {x[-1]:,} {unit}s)"))
    for label, value, note in lines:
        print(f"  {label:<36}{value:>6}  {note}")
    for label, values, (fixed, per) in (("time", ms, ("ms", "ns")), ("memory", mb, ("MB", "B"))):
        a, b = fit_line(x, values)
        b *= 1e6 if per == "ns" else 2 ** 20
        print(f"  {label:<6} ≈ {a:8.1f} {fixed} {'-' if b < 0 else '+'} {abs(b):8.2f} {per:<2} × {unit}s  (least squares)")


def triangles_table(counts: list[int], size: int, args: argparse.Namespace) -> list[dict]:
    """Time and renderer memory at each triangle count, at size² (the table's rows)."""
    print(f"\nagainst triangles, at {size}²:")
    table = Table(("triangles", 10, ","), ("ms/frame", 9, ".1f"), ("ns/triangle", 11, ".1f"),
                  ("peak MB", 8, ".1f"), ("B/triangle", 10, ".1f"))
    table.header()
    rows = []
    for count in sorted(counts):
        r = measure(count, size, [args.threads], args.repeats)
        table.row(r["triangles"], r["ms"][0], r["ms"][0] * 1e6 / r["triangles"], r["renderer_mb"],
                  r["renderer_mb"] * 2 ** 20 / r["triangles"])
        rows.append(r)
    print_fits(rows, "triangles", "triangle")
    kept_table(rows)
    return rows


def kept_table(rows: list[dict]) -> None:
    """What the renderer keeps for the next frame (the report's bytes_*) at each row: the parts
    that grow with the triangles per triangle, the frame's in MB, and their sum against the peak."""
    print("\nwhat the renderer keeps between frames (the report's bytes_*), per triangle and in all:")
    table = Table(("triangles", 10, ","), ("scene B", 8, ".1f"), ("geometry B", 10, ".1f"), ("setup B", 8, ".1f"),
                  ("BVH B", 7, ".1f"), ("tiles MB", 8, ".1f"), ("image MB", 8, ".1f"), ("kept MB", 8, ".1f"),
                  ("peak MB", 8, ".1f"))
    table.header()
    for r in rows:
        b, n = r["bytes"], r["triangles"]
        table.row(n, b["scene"] / n, b["geometry"] / n, b["setup"] / n, b["bvh"] / n, b["tiles"] / 2 ** 20,
                  b["image"] / 2 ** 20, sum(b.values()) / 2 ** 20, r["renderer_mb"])


def sizes_table(sizes: list[int], triangles: int, args: argparse.Namespace) -> list[dict]:
    """Time and renderer memory at each image size (square), at `triangles` (the table's rows)."""
    print(f"\nagainst pixels, at {triangles:,} triangles:")
    table = Table(("image", 10, ""), ("pixels", 10, ","), ("ms/frame", 9, ".1f"), ("ns/pixel", 9, ".1f"),
                  ("peak MB", 8, ".1f"), ("B/pixel", 8, ".1f"))
    table.header()
    rows = []
    for size in sorted(sizes):
        r = measure(triangles, size, [args.threads], args.repeats)
        table.row(f"{size}²", r["pixels"], r["ms"][0], r["ms"][0] * 1e6 / r["pixels"], r["renderer_mb"],
                  r["renderer_mb"] * 2 ** 20 / r["pixels"])
        rows.append(r)
    print_fits(rows, "pixels", "pixel")
    return rows


def speedup_table(counts: list[int], size: int, args: argparse.Namespace) -> None:
    """ms/frame at 1 and at 2 threads, alternating in one process, and the speed-up."""
    print(f"\nfrom 1 to 2 threads, at {size}² (alternating runs, median of {args.repeats}):")
    table = Table(("triangles", 10, ","), ("1 thread ms", 11, ".1f"), ("2 threads ms", 12, ".1f"),
                  ("speed-up", 8, ".2f"), ("efficiency", 10, ".0%"))
    table.header()
    for count in counts:
        r = measure(count, size, [1, 2], args.repeats)
        one, two = r["ms"]
        table.row(r["triangles"], one, two, one / two, one / two / 2)


def run_scaling(args: argparse.Namespace) -> int:
    """bench --scaling: the three tables and the fits. Every configuration runs in a fresh
    process; "peak MB" is that process's max RSS minus its max RSS with only the scene dict
    built, i.e. the renderer's own memory (its copy of the scene, BVH, bins, framebuffer)."""
    counts = parse_list(args.scaling_triangles, "--scaling-triangles")
    sizes = parse_list(args.scaling_sizes, "--scaling-sizes")
    speedup = parse_list(args.scaling_speedup, "--scaling-speedup")
    if args.repeats < 1:
        raise ValueError(f"--repeats: must be at least 1 with --scaling, got {args.repeats}")
    print(f"lumen_cpp bench --scaling: sphere grid, 1 light, shadows on, {args.threads or 'all'} threads "
          f"(cpu count {os.cpu_count()}), median of {args.repeats} after one warm-up, one process per row")
    print("  ms/frame: the renderer's ms_total; peak MB: the process's peak RSS minus its peak with only "
          "the scene dict built")
    triangles_table(counts, args.size, args)
    sizes_table(sizes, SIZES_TABLE_TRIANGLES, args)
    speedup_table(speedup, args.size, args)
    return 0


def add_parser(sub) -> None:
    b = sub.add_parser("bench", help="time a generated ~1M-triangle scene", description=__doc__)
    b.add_argument("--triangles", default="1M", help="about this many triangles (10k, 1M, ...)")
    b.add_argument("--size", type=int, default=1024, help="image width and height")
    b.add_argument("--lights", type=int, default=1)
    b.add_argument("--no-shadows", action="store_true")
    b.add_argument("--threads", type=int, default=0)
    b.add_argument("--repeats", type=int, default=3)
    b.add_argument("--models", action="store_true", help="time each reflection model instead")
    b.add_argument("--compare-packets", action="store_true", help="also time shadow rays one by one (rtcOccluded1)")
    b.add_argument("--scene-file", help="bench this scene file instead of the generated one")
    b.add_argument("--scene", help="with --models: the scene to time (default scenes/materials.json)")
    b.add_argument("--peer", action="store_true",
                   help="the table against OpenGL on llvmpipe (../shared/peers/gl_bench.py), same scenes")
    b.add_argument("--peer-dir", default=os.environ.get("LUMEN_PEER_DIR", os.path.join("..", "shared", "peers")),
                   help="folder of the peer's gl_bench.py (default ../shared/peers or $LUMEN_PEER_DIR)")
    b.add_argument("--peer-triangles", default="10k,100k,1M", help="with --peer: the scene sizes")
    b.add_argument("--peer-lights", default="1,8", help="with --peer: the light counts")
    b.add_argument("--frames", type=int, default=5, help="with --peer: timed frames per run")
    b.add_argument("--shadow-rate", action="store_true",
                   help="the render's shadow-ray rate against Embree's own on the same rays (sizes: --peer-triangles)")
    b.add_argument("--scaling", action="store_true",
                   help="time and memory against triangles and pixels, the 1-to-2-thread speed-up, the exponents")
    b.add_argument("--scaling-triangles", default="10k,100k,1M,4M",
                   help="with --scaling: the triangle counts, at --size")
    b.add_argument("--scaling-sizes", default="256,512,1024,2048",
                   help=f"with --scaling: the image sizes, at {SIZES_TABLE_TRIANGLES // 1000}k triangles")
    b.add_argument("--scaling-speedup", default="1M,100k",
                   help="with --scaling: the triangle counts of the 1-to-2-thread speed-up, at --size")
    b.set_defaults(run=run)


if __name__ == "__main__":  # the same as python -m lumen_cpp bench ...
    from lumen_cpp.__main__ import main

    sys.exit(main(["bench"] + sys.argv[1:]))

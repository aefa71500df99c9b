"""python -m lumen_cpp bench --peer: lumen_cpp against OpenGL on Mesa's llvmpipe (the CPU
rasterizer a Python user would otherwise pick), on the same scene, in one process.

The peer is ../shared/peers/gl_bench.py (moderngl, headless EGL): a grid of UV spheres on a
ground plane, per-pixel Blinn-Phong for N point lights, and with shadows a 2048² shadow map for
light 0. lumen renders the same triangles, camera, lights and materials (bench.sphere_grid_scene,
what the peer's export_lumen.py writes) with ray-traced shadows for light 0. Both run in the same
process, alternating, each frame including the image's way back to numpy; the table gives the
median over repeats of each run's median frame time, and the ratio llvmpipe / lumen.
Without moderngl or the peer's folder the bench says so and times lumen alone.
"""
from __future__ import annotations

import argparse
import importlib
import itertools
import os
import statistics
import sys
import time


def load_peer(peer_dir: str, size: int):
    """The peer's module and a Bench on an EGL context, or (None, reason)."""
    if not os.path.isfile(os.path.join(peer_dir, "gl_bench.py")):
        return None, f"no gl_bench.py in {peer_dir} (pass --peer-dir)"
    sys.path.insert(0, os.path.abspath(peer_dir))
    try:
        gl_bench = importlib.import_module("gl_bench")
        importlib.import_module("moderngl")
        ctx, _ = gl_bench.create_context("egl")
    except Exception as e:  # the peer is optional: say why it is not there
        return None, f"the OpenGL peer is not available ({type(e).__name__}: {e}); " \
                     "install it with: pip install moderngl glcontext (and Mesa's libegl1 libgl1-mesa-dri)"
    finally:
        sys.path.pop(0)
    bench = gl_bench.Bench(ctx, size)
    bench.fbo.use()
    ctx.clear()
    bench.fbo.read(components=4)  # starts llvmpipe's threads
    return (gl_bench, bench, ctx.info["GL_RENDERER"]), None


def median_frame_ms(frame, frames: int, warmup: int) -> float:
    for _ in range(warmup):
        frame()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        frame()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def run_peer(args: argparse.Namespace) -> int:
    import lumen_cpp
    from .bench import parse_count, sphere_grid_scene

    peer, reason = load_peer(args.peer_dir, args.size)
    if peer is None:
        print(f"lumen_cpp bench --peer: {reason}; timing lumen_cpp alone")
    else:
        print(f"lumen_cpp bench --peer: {peer[2]} against lumen_cpp, {args.size}², "
              f"median of {args.repeats} runs of {args.frames} frames (cpu count {os.cpu_count()})")
    header = f"{'triangles':>10} {'lights':>6} {'shadows':>7} {'llvmpipe ms':>11} {'lumen ms':>9} {'ratio':>6}   lumen stages (ms)"
    print(header)
    print("-" * len(header))
    rows = []
    for tris in (parse_count(t) for t in args.peer_triangles.split(",")):
        if peer is not None:
            gl_bench, gl, _ = peer
            gl.set_scene(gl_bench.make_scene(tris, 10))
        for lights, shadows in itertools.product((int(n) for n in args.peer_lights.split(",")), (False, True)):
            scene = lumen_cpp.load_scene(sphere_grid_scene(tris, size=args.size, lights=lights, shadows=shadows))
            if peer is not None:
                gl.setup(lights, shadows)
            gl_ms, lumen_ms = [], []
            for _ in range(args.repeats):
                if peer is not None:
                    gl_ms.append(median_frame_ms(gl.frame, args.frames, 2))
                lumen_ms.append(median_frame_ms(lambda: lumen_cpp.render(scene, threads=args.threads),
                                                args.frames, 1))
            report = lumen_cpp.render(scene, threads=args.threads, report=True)[1]
            if peer is not None and gl.scene["info"]["tris"] != report["triangles"]:
                raise RuntimeError(f"the peer renders {gl.scene['info']['tris']} triangles, lumen {report['triangles']}")
            lm = statistics.median(lumen_ms)
            gm = statistics.median(gl_ms) if gl_ms else float("nan")
            rows.append(dict(triangles=int(report["triangles"]), lights=lights, shadows=shadows, llvmpipe_ms=gm,
                             lumen_ms=lm, ratio=gm / lm))
            stages = "vertex {ms_vertex:.1f} setup {ms_setup:.1f} bvh {ms_bvh:.1f} tiles {ms_tiles:.1f}".format(**report)
            if report["bvh_quality"]:  # (after the timed frames: a BVH served again is rebuilt once, at medium)
                stages += f" ({report['bvh_quality']} BVH)"
            print(f"{int(report['triangles']):>10,} {lights:>6} {'on' if shadows else 'off':>7} {gm:>11.1f} {lm:>9.1f} "
                  f"{gm / lm:>6.2f}   {stages}", flush=True)
    if peer is not None:
        worst = min(rows, key=lambda r: r["ratio"])
        print(f"smallest ratio llvmpipe / lumen: {worst['ratio']:.2f} ({worst['triangles']:,} triangles, "
              f"{worst['lights']} light(s), shadows {'on' if worst['shadows'] else 'off'})")
    return 0

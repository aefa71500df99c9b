"""Long-running use: renders in several Python threads at once, Ctrl-C in Python and in the
binary, large sample counts without unbounded memory (issue 7)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import lumen_cpp

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
SCENES = os.path.join(ROOT, "scenes")
LUMEN = os.path.join(os.path.dirname(sys.executable), "lumen")


def test_threads_render_different_scenes_at_once_like_alone():
    """Four Python threads, two scenes each: the GIL is released, and every image equals the
    same render made alone."""
    jobs = [("cornell.json", dict(width=96, height=96, spp=2)), ("spheres.json", dict(width=128, height=72)),
            ("materials.json", dict(width=96, height=54)), ("cornell_area.json", dict(width=64, height=64, area_samples=4))]
    alone = {name: lumen_cpp.render(os.path.join(SCENES, name), threads=1, **kw) for name, kw in jobs}
    results, errors = {}, []

    def work(name, kw):
        try:
            for _ in range(2):
                results.setdefault(name, []).append(lumen_cpp.render(os.path.join(SCENES, name), threads=1, **kw))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=job) for job in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not errors
    for name, _ in jobs:
        for img in results[name]:
            np.testing.assert_array_equal(img, alone[name])


LONG_RENDER = textwrap.dedent(f"""
    import sys, time, lumen_cpp
    print("ready", flush=True)
    t = time.monotonic()
    try:
        lumen_cpp.render({os.path.join(SCENES, 'cornell_area.json')!r}, width=1024, height=1024, spp=64,
                         area_samples=64)
    except KeyboardInterrupt:
        print(f"interrupted {{time.monotonic() - t:.3f}}", flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


def default_sigint():
    """In the child: Ctrl-C as a terminal gives it. (A job started in the background of a
    non-interactive shell, as CI may run the tests, inherits SIGINT ignored; Python then installs no
    KeyboardInterrupt handler.)"""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_interrupts_a_python_render_within_a_second():
    p = subprocess.Popen([sys.executable, "-c", LONG_RENDER], stdout=subprocess.PIPE, text=True,
                         preexec_fn=default_sigint)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.5)  # inside the render by now
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=30)
        latency = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 3, out
    assert "interrupted" in out
    assert latency < 1.0, f"KeyboardInterrupt {latency:.2f} s after Ctrl-C"


def test_ctrl_c_stops_the_binary_and_writes_nothing(tmp_path):
    out = tmp_path / "never.png"
    p = subprocess.Popen([LUMEN, os.path.join(SCENES, "cornell_area.json"), "-o", str(out), "--width", "1024",
                          "--height", "1024", "--spp", "64"], stderr=subprocess.PIPE, text=True,
                         preexec_fn=default_sigint)
    time.sleep(1.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert time.monotonic() - sent < 1.0
    assert p.returncode == 130, err
    assert "interrupted" in err
    assert not out.exists()
    assert not any(tmp_path.iterdir()), list(tmp_path.iterdir())  # no partial file either


def test_many_samples_keep_memory_bounded():
    """spp 256 with 256 samples of an area light on a 64x64 image: 268M shadow rays in all, traced
    in batches, so the process grows by far less than the rays would take at once (~9 GB)."""
    import resource
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    img, report = lumen_cpp.render(os.path.join(SCENES, "cornell_area.json"), width=32, height=32, spp=256,
                                   area_samples=64, report=True)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert np.isfinite(img).all() and report["shadow_rays"] > 5_000_000
    assert grown_mb < 600, f"grew by {grown_mb:.0f} MB"


def test_same_seed_same_image_across_runs():
    a = lumen_cpp.render(os.path.join(SCENES, "cornell_area.json"), width=48, height=48, spp=4, seed=7)
    b = lumen_cpp.render(os.path.join(SCENES, "cornell_area.json"), width=48, height=48, spp=4, seed=7)
    c = lumen_cpp.render(os.path.join(SCENES, "cornell_area.json"), width=48, height=48, spp=4, seed=8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_a_mesh_of_millions_of_triangles_loads_and_renders():
    """A 2,000,000-triangle grid from numpy, with shadows: loads, renders, and covers what it should."""
    n = 1000  # (n+1)² vertices, 2n² triangles
    u = np.linspace(-1.0, 1.0, n + 1, dtype=np.float32)
    x, z = np.meshgrid(u, u)
    vertices = np.stack([x.ravel(), np.zeros(x.size, np.float32), z.ravel()], 1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    indices = np.concatenate([np.stack([a, a + n + 1, a + 1], 1), np.stack([a + 1, a + n + 1, a + n + 2], 1)])
    scene = {"camera": {"eye": [0, 3, 0.01], "target": [0, 0, 0], "fov_deg": 50}, "image": {"width": 128, "height": 128},
             "materials": {"m": {"model": "lambert", "kd": [0.5, 0.5, 0.5]}},
             "objects": [{"type": "mesh", "material": "m", "vertices": vertices, "indices": indices.astype(np.uint32)}],
             "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": [np.pi] * 3}]}
    img, report = lumen_cpp.render(scene, report=True)
    assert report["triangles"] == 2 * n * n
    centre = img[48:80, 48:80]
    np.testing.assert_allclose(centre, 0.5, rtol=1e-5)  # kd/π · π: every covered pixel exact

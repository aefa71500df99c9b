"""render(progress=...): True draws a tqdm bar that reaches 100 %, a callable gets the fractions
as before, a missing tqdm is a clear ImportError, anything else a TypeError."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import lumen_cpp

pytest.importorskip("tqdm")  # the test extra installs it

SCENE = {
    "camera": {"eye": [0, 1, 4], "target": [0, 0.5, 0]},
    "image": {"width": 160, "height": 120},
    "materials": {"white": {"model": "lambert"}},
    "objects": [{"type": "sphere", "material": "white", "center": [0, 0.6, 0], "radius": 0.8}],
    "lights": [{"type": "point", "position": [1, 3, 2], "intensity": 20}],
}


def test_progress_bar_reaches_100_percent(capsys):
    image = lumen_cpp.render(SCENE, progress=True)
    err = capsys.readouterr().err  # tqdm writes to sys.stderr, captured here
    assert "lumen: rendering" in err, err
    last = err.replace("\r", "\n").strip().splitlines()[-1]
    assert last.startswith("lumen: rendering: 100%|"), repr(last)
    assert np.array_equal(image, lumen_cpp.render(SCENE))


def test_progress_bar_counts_in_percent(capsys):
    with lumen_cpp.progress.ProgressBar() as bar:
        for fraction, n in [(0.0, 0), (0.25, 25), (0.259, 25), (0.1, 25), (0.999, 99), (1.0, 100), (1.5, 100)]:
            bar(fraction)
            assert bar.bar.n == n, fraction
    assert "100%" in capsys.readouterr().err


def test_progress_bar_closes_when_the_render_fails(capsys):
    with pytest.raises(ValueError):
        lumen_cpp.render(SCENE, progress=True, spp=5000)  # refused before the bar starts
    with pytest.raises(ZeroDivisionError):
        with lumen_cpp.progress.ProgressBar() as bar:
            bar(0.5)
            1 / 0
    assert bar.bar.disable and bar.bar.n == 50  # closed (tqdm disables a closed bar), at 50 %
    assert "50%" in capsys.readouterr().err


def test_a_callable_keeps_its_behaviour():
    seen = []
    lumen_cpp.render(SCENE, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    with pytest.raises(lumen_cpp.RenderCancelled):
        lumen_cpp.render(SCENE, progress=lambda f: False)
    lumen_cpp.render(SCENE, progress=False)  # no bar, no callback
    lumen_cpp.render(SCENE, progress=None)


@pytest.mark.parametrize("returned, cancels", [("", True), (0, True), (np.bool_(False), True), ("x", False),
                                               (1, False), ([0], False)])
def test_a_callables_value_is_taken_for_its_truth(returned, cancels):
    # (a string was "Unable to cast Python instance of type <class 'str'> to C++ type '?'")
    if cancels:
        with pytest.raises(lumen_cpp.RenderCancelled):
            lumen_cpp.render(SCENE, progress=lambda f: returned)
    else:
        lumen_cpp.render(SCENE, progress=lambda f: returned)


def test_without_tqdm(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # `import tqdm` now raises ImportError
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    with pytest.raises(ImportError, match=r"render\(progress=True\) needs tqdm: pip install tqdm"):
        lumen_cpp.render(SCENE, progress=True)


@pytest.mark.parametrize("bad", ["yes", 1, 0.5])
def test_bad_progress(bad):
    with pytest.raises(TypeError, match="progress must be True, a callable or None"):
        lumen_cpp.render(SCENE, progress=bad)


def test_a_one_tile_render_is_cancelled_within_its_tile():
    """16 x 16 pixels are one tile; at 256 samples a pixel and 4096 points on the area light it
    would take about 50 s: the callback is still asked about every 50 ms, and a False stops it."""
    doc = json.loads((Path(__file__).resolve().parents[2] / "scenes" / "cornell_area.json").read_text())
    doc["image"] = {"width": 16, "height": 16}
    doc["render"] = dict(doc.get("render", {}), spp=256)
    doc["lights"][0]["samples"] = 4096
    scene = lumen_cpp.load_scene(doc, base_dir=Path(__file__).resolve().parents[2] / "scenes")
    calls = []
    t0 = time.perf_counter()
    with pytest.raises(lumen_cpp.RenderCancelled):
        lumen_cpp.render(scene, progress=lambda f: calls.append(f) or len(calls) < 2)
    assert len(calls) == 2
    assert time.perf_counter() - t0 < 2.0

"""python -m lumen_cpp atlas --quick: every chart and failure-regime picture is written with its
numbers, the page links what exists, and quality: auto's table rows compare it with the fastest
setting meeting its budget."""
from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from lumen_cpp import atlas, scene_knobs  # noqa: E402
from lumen_cpp.__main__ import main  # noqa: E402


@pytest.fixture(scope="module")
def quick_atlas(tmp_path_factory):
    out = tmp_path_factory.mktemp("atlas")
    scenes = Path(__file__).resolve().parents[2] / "scenes"
    assert main(["atlas", "-o", str(out), "--quick", "--scenes", str(scenes)]) == 0
    return out


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_chart_and_regime_is_written(quick_atlas):
    expected = [c.name for c in atlas.CHARTS if c.name not in atlas.QUICK_SKIPS and
                all(scene_knobs.available(k) for k in c.knobs if scene_knobs.is_scene_knob(k))]
    for name in expected:
        assert (quick_atlas / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        rows = read_csv(quick_atlas / f"{name}.csv")
        assert rows and all(math.isfinite(float(r["rel_rmse"])) and float(r["ms_median"]) > 0 for r in rows)
        assert any(r["on_pareto"] == "1" for r in rows)
    regimes = sorted(p.name for p in quick_atlas.glob("regime_*.png"))
    assert regimes == sorted(f"regime_{n}.png" for n in ("gouraud_highlight", "near_field", "fresnel_schlick",
                                                          "vcavity_grazing", "lecture_limits", "shadow_offsets"))
    assert all(p.stat().st_size < 100_000 for p in quick_atlas.glob("*.png"))


def test_the_page_links_every_picture_and_names_the_command(quick_atlas):
    page = (quick_atlas / "README.md").read_text()
    linked = set(re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", page))
    assert linked == {p.name for p in quick_atlas.glob("*.png")}
    assert f"python -m lumen_cpp atlas -o {quick_atlas} --quick" in page and "cores" in page
    if atlas.auto_available():
        assert "`quality: auto` (rendered with seed 1" in page and "fastest setting meeting the budget" in page
    else:
        assert "`quality: auto` is not in this build" in page


def test_near_field_chart_measures_the_sampled_light_against_the_closed_form(quick_atlas):
    rows = read_csv(quick_atlas / "near_field_area_light.csv")
    exact = [float(r["rel_rmse"]) for r in rows if r["area_method"] == "exact"]
    sampled = [float(r["rel_rmse"]) for r in rows if r["area_method"] == "sampled"]
    assert exact == [0.0] * len(exact)  # the reference is the closed form, unoccluded
    assert min(sampled) > 0.5  # 1 and 4 points on a light 0.05 away


def test_auto_row_compares_with_the_fastest_setting_meeting_the_budget_and_as_accurate_as_auto():
    rows = [{"spp": 1, "ms_median": 10.0, "rel_rmse": 0.2}, {"spp": 4, "ms_median": 30.0, "rel_rmse": 0.05},
            {"spp": 16, "ms_median": 100.0, "rel_rmse": 0.02}, {"spp": 8, "ms_median": 120.0, "rel_rmse": 0.03}]
    row = atlas.auto_row(atlas.AutoPoint(0.03, 45.0, 0.025, ["spp 16"]), rows, ["spp"])
    assert row["met"] and row["judged"]
    assert row["fastest"] == "spp=16" and row["fastest_ratio"] == pytest.approx(0.45)
    assert row["as_accurate"] == "spp=16" and row["as_accurate_ratio"] == pytest.approx(0.45)
    missed = atlas.auto_row(atlas.AutoPoint(0.01, 200.0, 0.012), rows, ["spp"])
    assert not missed["met"] and missed["judged"] and missed["fastest"] is None
    assert math.isnan(missed["fastest_ratio"]) and math.isnan(missed["as_accurate_ratio"])
    # Within a loose budget and more accurate than it needs: slower than the fastest setting
    # meeting the budget, faster than what is as accurate.
    loose = atlas.auto_row(atlas.AutoPoint(0.1, 60.0, 0.04), rows, ["spp"])
    assert loose["fastest"] == "spp=4" and loose["fastest_ratio"] == pytest.approx(2.0)
    assert loose["as_accurate"] == "spp=16" and loose["as_accurate_ratio"] == pytest.approx(0.6)
    # Timed in turn with the setting, the ratio is of those medians (the setting's ms too).
    paired = atlas.auto_row(atlas.AutoPoint(0.1, 60.0, 0.04, paired={"fastest": (40.0, 32.0)}), rows, ["spp"])
    assert paired["fastest_ratio"] == pytest.approx(1.25) and paired["fastest_ms"] == 32.0
    assert paired["as_accurate_ratio"] == pytest.approx(0.6)  # (not paired: the chart's times)
    # A miss within the reference's own error is not judged.
    blurred = atlas.auto_row(atlas.AutoPoint(0.01, 200.0, 0.012, reference_error=0.008), rows, ["spp"])
    assert not blurred["met"] and not blurred["judged"]
    assert atlas.auto_summary([row, missed, loose, blurred]) == {
        "cases": 3, "met": 2, "unjudged": 1, "fastest_compared": 2, "fastest_within": 1,
        "as_accurate_compared": 2, "as_accurate_within": 2}


def test_with_auto_sets_the_render_keys_on_a_copy():
    doc = {"render": {"spp": 4}, "objects": []}
    assert atlas.with_auto(doc, 0.01)["render"] == {"spp": 4, "quality": "auto", "target_error": 0.01}
    assert doc == {"render": {"spp": 4}, "objects": []}
    assert np.all(np.diff(atlas.BUDGETS) < 0)

"""Scene knobs (lumen_cpp.scene_knobs): chart settings that edit the scene document before it is
loaded. Each knob writes its key where docs/scene-format.md puts it, leaves the rest alone, and
charts like a render() override: the error of a setting is that of the scene edited by hand."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

import lumen_cpp
from lumen_cpp import chart, scene_knobs

SCENES = Path(__file__).resolve().parents[2] / "scenes"


def doc(name):
    return json.loads((SCENES / name).read_text())


def test_fresnel_and_geometry_edit_every_microfacet_material():
    original = doc("materials.json")
    kept = copy.deepcopy(original)
    edited = scene_knobs.apply(original, {"fresnel": "schlick", "geometry": "vcavity", "spp": 4})
    assert original == kept  # a copy is edited
    micro = {k: m for k, m in edited["materials"].items() if m["model"] == "microfacet"}
    assert len(micro) == 15
    assert all(m["fresnel"] == "schlick" and m["geometry"] == "vcavity" for m in micro.values())
    assert all("fresnel" not in m for m in edited["materials"].values() if m["model"] != "microfacet")
    exact = scene_knobs.apply(original, {"fresnel": "exact"})["materials"]
    # a conductor's exact term is "conductor" (the loader refuses "exact" with a metal)
    assert {k: m["fresnel"] for k, m in exact.items() if m.get("metal")} == \
        {"gold": "conductor", "copper": "conductor", "silver": "conductor", "aluminium": "conductor"}
    assert exact["ggx_01"]["fresnel"] == "exact"
    lumen_cpp.load_scene(scene_knobs.apply(original, {"fresnel": "exact"}), base_dir=SCENES)


def test_area_method_edits_only_polygonal_area_lights():
    lights = scene_knobs.apply(doc("lights.json"), {"area_method": "exact"})["lights"]
    assert all("method" not in light for light in lights)  # a sphere and a tube: no closed form
    assert not scene_knobs.exercised(doc("lights.json"), ["area_method"])
    room = scene_knobs.apply(doc("cornell_area.json"), {"area_method": "exact"})
    assert [light["method"] for light in room["lights"]] == ["exact"]
    assert scene_knobs.split({"area_method": "exact", "spp": 4}) == ({"area_method": "exact"}, {"spp": 4})


def test_a_scene_knob_charts_like_the_scene_edited_by_hand():
    rows = chart.run_chart(str(SCENES / "materials.json"), {"fresnel": ["exact", "schlick"]}, repeats=1,
                           width=48, height=32)
    assert rows.reference == {"fresnel": "exact"}
    err = {r["fresnel"]: r["rel_rmse"] for r in rows}
    assert err["exact"] == 0.0
    by_hand = lumen_cpp.load_scene(scene_knobs.apply(doc("materials.json"), {"fresnel": "schlick"}), base_dir=SCENES)
    schlick = lumen_cpp.render(by_hand, width=48, height=32)
    assert err["schlick"] == pytest.approx(chart.relative_rmse(schlick, rows.reference_image), rel=1e-12)
    assert 1e-4 < err["schlick"] < 0.1  # a visible but small change: F differs by at most ~0.04 at η = 1.5


def test_default_references_of_scene_knobs():
    assert chart.default_reference({"fresnel": ["schlick"], "geometry": ["vcavity"], "area_method": ["sampled"]}) \
        == {"fresnel": "exact", "geometry": "smith", "area_method": "exact"}
    assert scene_knobs.SCENE_KNOBS["tessellation_px"].reference([2, 0.5, 1]) == 0.125


def test_a_knob_that_changes_nothing_or_a_bad_value_exits_1(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from lumen_cpp.__main__ import main

    out = tmp_path / "c.png"
    assert main(["chart", str(SCENES / "cornell.json"), "--knob", "fresnel=exact,schlick", "-o", str(out),
                 "--width", "8", "--height", "8"]) == 1
    assert "knob fresnel=exact: changes nothing in this scene (it sets every microfacet material's fresnel)" \
        in capsys.readouterr().err
    assert main(["chart", str(SCENES / "materials.json"), "--knob", "geometry=smith,cavity", "-o", str(out),
                 "--width", "8", "--height", "8"]) == 1
    err = capsys.readouterr().err
    assert "knob geometry=cavity: " in err and "geometry" in err and not out.exists()
    with pytest.raises(ValueError, match="not a Scene loaded from a dict"):
        chart.run_chart(lumen_cpp.load_scene(doc("cornell.json")), {"fresnel": ["schlick"]}, repeats=1,
                        width=8, height=8)


def test_tessellation_px_only_where_the_loader_knows_it(tmp_path, capsys):
    if scene_knobs.available("tessellation_px"):
        # (at 256 px the spheres' outlines are ~20 px: 8 px keeps the 16-segment floor, 0.5 px does not)
        rows = chart.run_chart(str(SCENES / "spheres.json"), {"tessellation_px": [8, 0.5]}, repeats=1, width=256,
                               height=144)
        err = {r["tessellation_px"]: r["rel_rmse"] for r in rows}
        assert rows.reference == {"tessellation_px": 0.125} and err[0.5] < err[8]
        assert np.isfinite(list(err.values())).all()
    else:
        from lumen_cpp.__main__ import main

        assert main(["chart", str(SCENES / "spheres.json"), "--knob", "tessellation_px=2,0.5", "-o",
                     str(tmp_path / "c.png")]) == 1
        assert "this build's scene loader does not know render.tessellation_px" in capsys.readouterr().err

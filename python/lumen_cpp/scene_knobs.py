"""Scene knobs: chart settings that edit the scene document before it is loaded, where
lumen_cpp.render() has no override for them (docs/scene-format.md names every key).

    fresnel=exact,schlick       every microfacet material's "fresnel" ("exact" on a conductor,
                                which refuses it, means its exact form, "conductor")
    geometry=smith,vcavity      every microfacet material's "geometry"
    area_method=sampled,exact   every rectangle and disk area light's "method" (the closed form
                                is refused for spheres and tubes, which keep theirs)
    tessellation_px=2,0.5       "render": {"tessellation_px": ...}, the sphere facets' largest
                                distance from the true outline in pixels (only where the
                                loader knows the key: available())

Each knob is a row of SCENE_KNOBS: where it writes (a function from the document to the dicts
it edits), the key, and its reference value for a chart (the most accurate setting, given the
values charted).
"""
from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

CONDUCTOR_KEYS = ("metal", "eta", "k")
POLYGONAL_SHAPES = ("rectangle", "disk")


def _microfacet_materials(doc: Mapping[str, Any]) -> list[dict]:
    return [m for m in (doc.get("materials") or {}).values() if isinstance(m, dict) and m.get("model") == "microfacet"]


def _polygonal_area_lights(doc: Mapping[str, Any]) -> list[dict]:
    return [light for light in doc.get("lights") or []
            if light.get("type") == "area" and light.get("shape") in POLYGONAL_SHAPES]


def _render_section(doc: dict) -> list[dict]:
    return [doc.setdefault("render", {})]


def _has_sphere(doc: Mapping[str, Any]) -> bool:
    return any(o.get("type") == "sphere" for o in doc.get("objects") or []) or \
        any(light.get("type") == "area" and light.get("shape") == "sphere" for light in doc.get("lights") or [])


def _fresnel_value(material: Mapping[str, Any], value: Any) -> Any:
    """A conductor's exact Fresnel term is called "conductor"."""
    if value == "exact" and any(k in material for k in CONDUCTOR_KEYS):
        return "conductor"
    return value


@dataclass(frozen=True)
class SceneKnob:
    name: str
    key: str
    edits: str  # what it writes, for messages
    targets: Callable[[dict], list[dict]]  # the dicts of the document that the knob writes into
    reference: Callable[[Sequence[Any]], Any]  # the reference value, from the values charted
    exercised: Callable[[Mapping[str, Any]], bool]  # whether the knob changes anything in this scene
    translate: Callable[[Mapping[str, Any], Any], Any] = lambda target, value: value
    needs_loader_key: bool = False  # a key the loader may not know yet (available())

    def apply(self, doc: dict, value: Any) -> None:
        for target in self.targets(doc):
            target[self.key] = self.translate(target, value)


SCENE_KNOBS: dict[str, SceneKnob] = {k.name: k for k in (
    SceneKnob("fresnel", "fresnel", "every microfacet material's fresnel", _microfacet_materials, lambda vs: "exact",
              lambda doc: bool(_microfacet_materials(doc)), _fresnel_value),
    SceneKnob("geometry", "geometry", "every microfacet material's geometry", _microfacet_materials, lambda vs: "smith",
              lambda doc: bool(_microfacet_materials(doc))),
    SceneKnob("area_method", "method", "every rectangle and disk area light's method", _polygonal_area_lights, lambda vs: "exact",
              lambda doc: bool(_polygonal_area_lights(doc))),
    # Smaller is finer: a quarter of the finest charted value.
    SceneKnob("tessellation_px", "tessellation_px", "render.tessellation_px (spheres)", _render_section, lambda vs: min(vs) / 4, _has_sphere,
              needs_loader_key=True),
)}


def is_scene_knob(name: str) -> bool:
    return name in SCENE_KNOBS


def apply(doc: Mapping[str, Any], settings: Mapping[str, Any]) -> dict:
    """A copy of the scene document with the scene knobs among `settings` applied (the other
    settings are ignored: they are render() overrides)."""
    out = copy.deepcopy(dict(doc))
    for name, value in settings.items():
        if name in SCENE_KNOBS:
            SCENE_KNOBS[name].apply(out, value)
    return out


def split(settings: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the scene knobs, the render() overrides) of a chart's settings."""
    scene = {k: v for k, v in settings.items() if k in SCENE_KNOBS}
    return scene, {k: v for k, v in settings.items() if k not in SCENE_KNOBS}


def exercised(doc: Mapping[str, Any], names: Iterable[str]) -> bool:
    """Whether every scene knob among `names` changes something in this scene."""
    return all(SCENE_KNOBS[n].exercised(doc) for n in names if n in SCENE_KNOBS)


# A scene the loader accepts, for probing which render keys it knows.
_PROBE = {"camera": {"eye": [0, 0, 3], "target": [0, 0, 0]}, "image": {"width": 4, "height": 4},
          "materials": {"m": {"model": "lambert"}},
          "objects": [{"type": "sphere", "radius": 1, "material": "m"}],
          "lights": [{"type": "point", "position": [0, 2, 3], "intensity": 1}]}


def loader_accepts(render_keys: Mapping[str, Any]) -> bool:
    """Whether the scene loader takes these "render" keys: it loads, without an "unknown key"
    warning about any of them."""
    import lumen_cpp

    doc = copy.deepcopy(_PROBE)
    doc["render"] = dict(render_keys)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene = lumen_cpp.load_scene(doc)
    except (ValueError, TypeError):
        return False
    return not any(f"render.{k}" in w for w in scene.warnings for k in render_keys)


def available(name: str) -> bool:
    """Whether this build can apply the scene knob (its key may be newer than the loader)."""
    knob = SCENE_KNOBS[name]
    return not knob.needs_loader_key or loader_accepts({knob.key: 0.5})

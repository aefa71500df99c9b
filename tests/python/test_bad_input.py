"""Bad input: every malformed scene, mesh, file or argument gives a clear error, never a crash.

From Python each case must raise ValueError whose message names the source ("<dict>" or the
file's name) and the JSON path of the offending field ("objects[1].radius"); from the binary it
must exit with code 1 and print a single line "lumen: error: ..." naming the same, leaving no
output image behind. Hangs are cut by a watchdog (in-process) and by subprocess timeouts.

Layout:
  * CASES: mutations of a small valid scene (a dict). Each is checked as a dict; when it can be
    written as JSON, also as a scene file from Python and from the `lumen` binary.
  * OBJ_CASES: meshes from the broken OBJ files in tests/data/bad/.
  * SCENE_FILE_CASES: scene files that do not exist or do not parse.
  * render() / binary overrides, unknown-key warnings and save_image.
"""
from __future__ import annotations

import copy
import faulthandler
import json
import math
import os
import re
import subprocess
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import lumen_cpp
from lumen_binary import LUMEN

HERE = Path(__file__).resolve().parent
BAD = HERE.parent / "data" / "bad"
TIMEOUT = 30  # seconds, for every subprocess
WATCHDOG = 60  # seconds, for every in-process test


@pytest.fixture(autouse=True)
def _watchdog():
    """A hang in the core must fail the run (with a traceback), not block it forever."""
    faulthandler.dump_traceback_later(WATCHDOG, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


# --------------------------------------------------------------------------------------------
# The valid scene every case starts from.

BASE: dict[str, Any] = {
    "camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40,
               "fov_axis": "y", "near": 0.1, "far": 100},
    "image": {"width": 32, "height": 32},
    "render": {"shading": "phong", "shadows": True, "spp": 1, "seed": 0, "threads": 0},
    "materials": {"white": {"model": "lambert", "kd": [0.7, 0.7, 0.7]}},
    "objects": [
        {"type": "rectangle", "material": "white",
         "transform": {"scale": 2, "translate": [0, 0, -1]}},
        {"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "material": "white"},
    ],
    "lights": [{"type": "point", "position": [0, 2, 3], "intensity": [10, 10, 10]}],
}

TRIANGLE = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]


def base() -> dict[str, Any]:
    return copy.deepcopy(BASE)


# --------------------------------------------------------------------------------------------
# Mutations, addressed by the same JSON paths the messages use: "materials.white.kd[0]".

def _steps(path: str) -> list[str | int]:
    return [int(t[1:-1]) if t.startswith("[") else t for t in re.findall(r"\[\d+\]|[^.\[\]]+", path)]


def _parent(d: Any, path: str) -> tuple[Any, str | int]:
    steps = _steps(path)
    for s in steps[:-1]:
        d = d[s]
    return d, steps[-1]


def put(path: str, value: Any) -> Callable[[dict], None]:
    def mutate(d: dict) -> None:
        parent, key = _parent(d, path)
        parent[key] = value() if callable(value) else value
    return mutate


def drop(path: str) -> Callable[[dict], None]:
    def mutate(d: dict) -> None:
        parent, key = _parent(d, path)
        del parent[key]
    return mutate


def add_object(obj: Any) -> Callable[[dict], None]:
    """Appends objects[2] (a fresh copy each time, numpy arrays made anew)."""
    def mutate(d: dict) -> None:
        d["objects"].append(obj() if callable(obj) else copy.deepcopy(obj))
    return mutate


def both(*mutations: Callable[[dict], None]) -> Callable[[dict], None]:
    def mutate(d: dict) -> None:
        for m in mutations:
            m(d)
    return mutate


@dataclass
class Case:
    id: str
    mutate: Callable[[dict], None]
    path: str                      # the JSON path the message must contain
    also: tuple[str, ...] = ()     # further words the message must contain
    files: bool = True             # also as a scene file (when it can be written as JSON)

    def scene(self) -> dict:
        d = base()
        self.mutate(d)
        return d

    def json_text(self) -> str | None:
        """The scene as JSON, or None when it cannot be (NaN, Inf, numpy arrays, sets)."""
        try:
            return json.dumps(self.scene(), allow_nan=False, indent=1)
        except (TypeError, ValueError):
            return None


def bad(path: str, value: Any, id: str | None = None, expect: str | None = None, also=()) -> Case:
    return Case(id or f"{path}={value!r}", put(path, value), expect or path, tuple(also))


def mesh(**fields: Any) -> Callable[[], dict]:
    """An inline mesh object; callables among the fields are called (fresh numpy arrays)."""
    def make() -> dict:
        o = {"type": "mesh", "material": "white"}
        for k, v in fields.items():
            o[k] = v() if callable(v) else copy.deepcopy(v)
        return o
    return make


def np_tri() -> np.ndarray:
    return np.array(TRIANGLE, dtype=np.float64)


NAN, INF = float("nan"), float("inf")

CASES: list[Case] = []

# --- missing keys ---------------------------------------------------------------------------
CASES += [
    Case("missing:camera", drop("camera"), "camera"),
    Case("missing:camera.eye", drop("camera.eye"), "camera.eye"),
    Case("missing:camera.target", drop("camera.target"), "camera.target"),
    Case("missing:objects", drop("objects"), "objects"),
    Case("missing:objects[0].type", drop("objects[0].type"), "objects[0].type"),
    Case("missing:objects[0].material", drop("objects[0].material"), "objects[0].material"),
    Case("missing:materials.white.model", drop("materials.white.model"), "materials.white.model"),
    Case("missing:lights[0].type", drop("lights[0].type"), "lights[0].type"),
    Case("missing:lights[0].position", drop("lights[0].position"), "lights[0].position"),
    Case("missing:lights[0].intensity", drop("lights[0].intensity"), "lights[0].intensity"),
    Case("missing:objects[1].radius", drop("objects[1].radius"), "objects[1].radius"),
    Case("missing:mesh file and vertices", add_object({"type": "mesh", "material": "white"}),
         "objects[2]", ("file", "vertices")),
    Case("missing:mesh indices", add_object(mesh(vertices=TRIANGLE)), "objects[2].indices"),
    Case("missing:directional direction",
         put("lights[0]", {"type": "directional", "irradiance": [1, 1, 1]}), "lights[0].direction"),
]

# --- wrong types ----------------------------------------------------------------------------
CASES += [
    bad("objects[1].radius", "0.5", id="type:string radius"),
    bad("camera.fov_deg", "40", id="type:string fov"),
    bad("image.width", "32", id="type:string width"),
    bad("lights[0].position[1]", "2", id="type:string in position"),
    bad("camera.eye", 4, id="type:number for eye list"),
    bad("lights[0].position", 3, id="type:number for position list"),
    bad("camera.eye", [0, 4], id="type:eye list of 2"),
    bad("camera.eye", [0, 0, 0], id="size:eye at the target", expect="camera.target", also=("must differ",)),
    Case("size:eye at the target in float",
         both(put("camera.eye", [1e8, 0, 1e8 + 4]), put("camera.target", [1e8, 0, 1e8])), "camera.target", ("in float",)),
    bad("objects[1].center", [0, 0], id="type:center list of 2"),
    bad("lights[0].position", [0, 2, 3, 1], id="type:position list of 4"),
    bad("materials.white.kd", [0.7, 0.7], id="type:kd list of 2"),
    bad("objects[1].radius", True, id="type:bool radius"),
    bad("image.width", True, id="type:bool width"),
    bad("render.spp", False, id="type:bool spp"),
    bad("camera.eye", [0, 0, True], id="type:bool in eye", expect="camera.eye[2]"),
    bad("materials.white.kd", True, id="type:bool kd"),
    bad("objects", {}, id="type:object for objects list"),
    bad("lights", {"type": "point"}, id="type:object for lights list"),
    bad("camera.eye", {"x": 0, "y": 0, "z": 4}, id="type:object for eye list"),
    bad("camera", [0, 0, 4], id="type:list for camera object"),
    bad("materials", [], id="type:list for materials object"),
    bad("objects[0]", 5, id="type:number for an object"),
    bad("objects[0].material", 3, id="type:number for material name"),
    bad("render.shadows", "yes", id="type:string for shadows bool"),
    bad("objects[1].two_sided", 1, id="type:number for two_sided bool"),
    bad("image.width", 32.5, id="type:non-integer width"),
    bad("render.seed", -1, id="range:negative seed"),
    bad("objects[0].transform", "identity", id="type:string transform"),
    bad("objects[0].transform", [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]], id="type:matrix of 3 rows"),
    bad("objects[0].transform", [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
        id="type:matrix row of 3", expect="objects[0].transform[1]"),
    bad("objects[0].transform.rotate_deg", 90, id="type:number for rotate_deg list"),
    bad("version", 2, id="range:unknown version"),
    # Python values that JSON has no word for.
    bad("objects[1].center", lambda: {0.0, 1.0, 2.0}, id="type:set for center list"),
    # Dict only: as a file, this is a JSON number overflow like overflow_1e400.json below.
    Case("range:int 10**400 radius", put("objects[1].radius", 10 ** 400), "objects[1].radius", files=False),
    Case("type:non-string material key", put("materials", {1: {"model": "lambert"}}), "materials"),
]

# --- unknown names --------------------------------------------------------------------------
CASES += [
    bad("materials.white.model", "toon", id="unknown:model", also=("toon",)),
    bad("lights[0].type", "laser", id="unknown:light type", also=("laser",)),
    bad("objects[1].type", "cone", id="unknown:object type", also=("cone",)),
    bad("render.shading", "toon", id="unknown:shading mode", also=("toon",)),
    bad("camera.fov_axis", "z", id="unknown:fov_axis", also=('"z"',)),
    Case("unknown:material name", put("objects[1].material", "nope"), "objects[1].material", ("nope",)),
]

# --- NaN, +Inf, -Inf, 1e300 -----------------------------------------------------------------
for _p in ["camera.eye[0]", "camera.target[1]", "objects[1].center[1]", "objects[1].radius",
           "camera.fov_deg", "lights[0].position[2]", "lights[0].intensity[1]",
           "materials.white.kd[0]", "objects[0].transform.translate[0]"]:
    for _name, _v in [("nan", NAN), ("+inf", INF), ("-inf", -INF), ("1e300", 1e300)]:
        if _p.endswith("translate[0]"):
            CASES.append(Case(f"nonfinite:{_p}={_name}",
                              put("objects[0].transform", {"translate": [_v, 0, -1]}), _p))
        else:
            CASES.append(bad(_p, _v, id=f"nonfinite:{_p}={_name}"))
CASES += [
    bad("ambient", NAN, id="nonfinite:ambient=nan (scalar colour)"),
    bad("lights[0].intensity", INF, id="nonfinite:intensity=+inf (scalar colour)"),
    bad("objects[0].transform", [[1, 0, 0, 0], [0, 1, NAN, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
        id="nonfinite:matrix entry nan", expect="objects[0].transform[1][2]"),
    bad("objects[1].radius", lambda: np.float32("nan"), id="nonfinite:numpy float32 nan radius"),
    bad("objects[1].radius", -1e300, id="nonfinite:radius=-1e300"),
]

# --- sizes and ranges -----------------------------------------------------------------------
CASES += [
    bad("objects[1].radius", 0, id="size:radius 0"),
    bad("objects[1].radius", -1, id="size:radius -1"),
    bad("image.width", 0, id="size:width 0"),
    bad("image.height", -5, id="size:height -5"),
    bad("image.width", 10 ** 6, id="size:width 1e6"),
    bad("render.spp", 0, id="size:spp 0"),
    bad("render.spp", -4, id="size:spp -4"),
    bad("render.threads", -1, id="size:threads -1"),
    bad("camera.fov_deg", 0, id="size:fov 0"),
    bad("camera.fov_deg", 180, id="size:fov 180"),
    bad("camera.fov_deg", -30, id="size:fov -30"),
    bad("camera.fov_deg", 1e-9, id="size:fov 1e-9"),  # (a surface filling the view came out half black)
    bad("camera.near", 0, id="size:near 0"),
    bad("camera.near", -0.1, id="size:near -0.1"),
    bad("camera.far", 0.1, id="size:far == near"),
    bad("camera.far", 0.05, id="size:far < near"),
    bad("objects[0].transform.scale", 0, id="size:scale 0"),
    bad("objects[0].transform.scale", [1, 0, 1], id="size:scale [1,0,1]"),
    bad("materials.white.kd[1]", -0.1, id="size:negative kd"),
    bad("lights[0].intensity[0]", -10, id="size:negative intensity"),
    bad("lights[0].intensity", -10, id="size:negative scalar intensity"),
    bad("ambient", [0.1, -0.1, 0.1], id="size:negative ambient", expect="ambient[1]"),
    bad("lights[0].attenuation", [0, 0, 0], id="size:attenuation all zero"),
    bad("lights[0].attenuation", [1, -0.5, 0], id="size:attenuation negative",
        expect="lights[0].attenuation[1]"),
    bad("lights[0].attenuation", [1, 0], id="type:attenuation list of 2"),
    Case("size:phong n 0.5", put("materials.shiny", {"model": "phong", "ks": [0.5] * 3, "n": 0.5}),
         "materials.shiny.n"),
    Case("size:phong n 0", put("materials.shiny", {"model": "phong", "n": 0}), "materials.shiny.n"),
    Case("size:blinn_phong n -3", put("materials.shiny", {"model": "blinn_phong", "n": -3}),
         "materials.shiny.n"),
    Case("size:directional zero direction",
         put("lights[0]", {"type": "directional", "direction": [0, 0, 0], "irradiance": 1}),
         "lights[0].direction"),
]

# --- camera geometry ------------------------------------------------------------------------
CASES += [
    Case("camera:eye == target", put("camera.target", [0, 0, 4]), "camera.target", ("eye",)),
    Case("camera:up parallel to view", both(put("camera.eye", [0, 4, 0]), put("camera.up", [0, 1, 0])),
         "camera.up"),
    Case("camera:up antiparallel to view", both(put("camera.eye", [0, 4, 0]), put("camera.up", [0, -3, 0])),
         "camera.up"),
    Case("camera:up zero", put("camera.up", [0, 0, 0]), "camera.up"),
]

# --- indices of refraction past float's reach (the Fresnel equations gave NaN from ~2e19 on) --
CASES += [
    bad("materials.white", {"model": "microfacet", "ior": 1e20}, id="material:ior 1e20",
        expect="materials.white.ior", also=("1e7",)),
    bad("materials.white", {"model": "microfacet", "ior": [1.5, 1.5, 1e20]}, id="material:ior rgb 1e20",
        expect="materials.white.ior"),
    bad("materials.white", {"model": "microfacet", "ior": {"cauchy": [1.5, 1e30]}}, id="material:cauchy B 1e30",
        expect="materials.white.ior.cauchy[1]"),
    bad("materials.white", {"model": "microfacet", "eta": 1e30, "k": 1e30, "fresnel": "schlick"},
        id="material:eta 1e30", expect="materials.white.eta"),
    bad("materials.white", {"model": "microfacet", "eta": 0.2, "k": -1}, id="material:k negative",
        expect="materials.white.k"),
]

# --- scales past float's reach: the message gives the determinant, not "0" ------------------
CASES += [
    bad("objects[0].transform", {"scale": 1e14}, id="transform:scale 1e14", also=("inf",)),
    bad("objects[0].transform", {"scale": 1e-11}, id="transform:scale 1e-11", also=("determinant 9.999999e-34",)),
]

# --- transforms -----------------------------------------------------------------------------
CASES += [
    bad("objects[0].transform", [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1]],
        id="transform:singular matrix", also=("singular",)),
    bad("objects[0].transform", [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]],
        id="transform:non-affine last row", also=("affine",)),
    bad("objects[0].transform", [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 2]],
        id="transform:last row w=2", also=("affine",)),
]

# --- inline meshes (lists: also as files; numpy: dict only) ---------------------------------
CASES += [
    Case("mesh:list index out of range", add_object(mesh(vertices=TRIANGLE, indices=[[0, 1, 2], [0, 1, 3]])),
         "objects[2].indices[1][2]"),
    Case("mesh:list negative index", add_object(mesh(vertices=TRIANGLE, indices=[[0, -1, 2]])),
         "objects[2].indices[0][1]"),
    Case("mesh:list vertex of 2", add_object(mesh(vertices=[[0, 0, 0], [1, 0], [0, 1, 0]], indices=[[0, 1, 2]])),
         "objects[2].vertices[1]"),
    Case("mesh:both file and vertices",
         add_object(mesh(file="x.obj", vertices=TRIANGLE, indices=[[0, 1, 2]])), "objects[2]", ("file",)),
    Case("mesh:numpy index out of range",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2], [0, 1, 3]]))),
         "objects[2].indices[1][2]"),
    Case("mesh:numpy index huge uint32",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2**32 - 1]], dtype=np.uint32))),
         "objects[2].indices[0][2]"),
    Case("mesh:numpy negative index",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, -1, 2]]))),
         "objects[2].indices[0][1]"),
    Case("mesh:numpy non-integer index",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0.5, 1, 2]]))),
         "objects[2].indices[0][0]", ("must be an integer", "0.5")),
    Case("mesh:list fractional index", add_object(mesh(vertices=TRIANGLE, indices=[[0, 1, 1.5]])),
         "objects[2].indices[0][2]", ("must be an integer", "1.5")),
    Case("mesh:list no triangles", add_object(mesh(vertices=TRIANGLE, indices=[])),
         "objects[2].indices", ("no triangles",)),
    Case("mesh:list empty normals", add_object(mesh(vertices=TRIANGLE, indices=[[0, 1, 2]], normals=[])),
         "objects[2].normals", ("as many rows as vertices (3), got 0",)),
    Case("mesh:numpy empty uvs",
         add_object(mesh(vertices=np_tri, indices=[[0, 1, 2]], uvs=lambda: np.zeros((0, 2), np.float32))),
         "objects[2].uvs", ("as many rows as vertices (3), got 0",)),
    Case("mesh:list uvs for 2 of 3 vertices", add_object(mesh(vertices=TRIANGLE, indices=[[0, 1, 2]], uvs=[[0, 0], [1, 0]])),
         "objects[2].uvs", ("as many rows as vertices (3), got 2",)),
    Case("mesh:numpy nan vertex",
         add_object(mesh(vertices=lambda: np.array([[0, 0, 0], [1, NAN, 0], [0, 1, 0]]),
                         indices=lambda: np.array([[0, 1, 2]]))),
         "objects[2].vertices"),
    Case("mesh:numpy inf vertex",
         add_object(mesh(vertices=lambda: np.array([[0, 0, 0], [1, 0, 0], [0, 1, -INF]]),
                         indices=lambda: np.array([[0, 1, 2]]))),
         "objects[2].vertices"),
    Case("mesh:numpy vertices (N,2)",
         add_object(mesh(vertices=lambda: np.zeros((3, 2)), indices=lambda: np.array([[0, 1, 2]]))),
         "objects[2].vertices", ("3",)),
    Case("mesh:numpy vertices 1-D",
         add_object(mesh(vertices=lambda: np.zeros(9), indices=lambda: np.array([[0, 1, 2]]))),
         "objects[2].vertices"),
    Case("mesh:numpy indices (M,4)",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2, 0]]))),
         "objects[2].indices"),
    Case("mesh:numpy normals count mismatch",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2]]),
                         normals=lambda: np.tile([0.0, 0.0, 1.0], (2, 1)))),
         "objects[2].normals"),
    Case("mesh:numpy uvs count mismatch",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2]]),
                         uvs=lambda: np.zeros((4, 2)))),
         "objects[2].uvs"),
    Case("mesh:numpy nan normal",
         add_object(mesh(vertices=np_tri, indices=lambda: np.array([[0, 1, 2]]),
                         normals=lambda: np.array([[0, 0, 1], [0, 0, NAN], [0, 0, 1.0]]))),
         "objects[2].normals"),
    Case("mesh:numpy string array vertices",
         add_object(mesh(vertices=lambda: np.array([["a", "b", "c"]] * 3), indices=lambda: np.array([[0, 1, 2]]))),
         "objects[2].vertices"),
]

_ids = [c.id for c in CASES]
assert len(_ids) == len(set(_ids)), "duplicate case ids"
FILE_CASES = [c for c in CASES if c.files and c.json_text() is not None]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")[:60]


# --------------------------------------------------------------------------------------------
# Checks.

def _describe(result: Any) -> str:
    if isinstance(result, np.ndarray):
        finite = bool(np.isfinite(result).all())
        return (f"rendered an image {result.shape}, max {float(np.nanmax(result)) if result.size else 0:.4g}"
                f"{'' if finite else ', with NaN/Inf'}")
    return repr(result)


def expect_value_error(action: Callable[[], Any], *needles: str) -> str:
    """Runs action; it must raise ValueError whose message contains every needle."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = action()
    except ValueError as e:
        msg = str(e)
    except Exception as e:  # noqa: BLE001 - the type is what is under test
        pytest.fail(f"expected ValueError, got {type(e).__name__}: {e}")
    else:
        pytest.fail(f"expected ValueError, got no error: {_describe(result)}")
    missing = [n for n in needles if n not in msg]
    assert not missing, f"message {msg!r} does not contain {missing}"
    return msg


def load_and_render(scene: Any, **kw: Any) -> np.ndarray:
    return lumen_cpp.render(lumen_cpp.load_scene(scene, **kw))


def run_lumen(scene: Path | str, out: Path, *args: str) -> subprocess.CompletedProcess:
    assert LUMEN, "the lumen binary is not installed next to this Python (scripts/setup.sh)"
    try:
        return subprocess.run([LUMEN, str(scene), "-o", str(out), *args], capture_output=True,
                              text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lumen hung for more than {TIMEOUT} s on {scene}")


def _leftovers(folder: Path) -> list[str]:
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if p.suffix in (".png", ".npy", ".part"))


def expect_binary_error(res: subprocess.CompletedProcess, out: Path, *needles: str) -> None:
    """Exit code 1, exactly one stderr line 'lumen: error: ...' containing the needles, no image."""
    assert res.returncode >= 0, f"lumen was killed by signal {-res.returncode} (crash)\n{res.stderr}"
    assert "Traceback" not in res.stderr, res.stderr
    assert res.returncode == 1, f"exit code {res.returncode}, stderr {res.stderr!r}"
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}: {res.stderr!r}"
    line = lines[0]
    assert line.startswith("lumen: error:"), line
    missing = [n for n in needles if n not in line]
    assert not missing, f"message {line!r} does not contain {missing}"
    assert not out.exists(), f"{out} was written despite the error"
    assert _leftovers(out.parent) == [], f"left behind: {_leftovers(out.parent)}"


# --------------------------------------------------------------------------------------------
# The base scene itself is valid (otherwise every case below would pass for the wrong reason).

def test_base_scene_renders_without_warnings(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = lumen_cpp.load_scene(base())
    img = lumen_cpp.render(scene)
    assert img.shape == (32, 32, 3) and img.dtype == np.float32
    assert np.isfinite(img).all() and img.max() > 0.01


def test_base_scene_file_renders_with_binary(tmp_path):
    path = tmp_path / "base.json"
    path.write_text(json.dumps(BASE))
    out = tmp_path / "base.png"
    res = run_lumen(path, out)
    assert res.returncode == 0, res.stderr
    assert "error" not in res.stderr and "warning" not in res.stderr, res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------------------------
# Scene mutations: as a dict, as a file from Python, as a file through the binary.

@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_dict_case(case: Case):
    expect_value_error(lambda: load_and_render(case.scene()), "<dict>", case.path, *case.also)


def _write_case(case: Case, folder: Path) -> Path:
    path = folder / f"case_{_slug(case.id)}.json"
    path.write_text(case.json_text())
    return path


@pytest.mark.parametrize("case", FILE_CASES, ids=[c.id for c in FILE_CASES])
def test_file_case_python(case: Case, tmp_path):
    path = _write_case(case, tmp_path)
    expect_value_error(lambda: load_and_render(str(path)), path.name, case.path, *case.also)


@pytest.mark.parametrize("case", FILE_CASES, ids=[c.id for c in FILE_CASES])
def test_file_case_binary(case: Case, tmp_path):
    path = _write_case(case, tmp_path)
    out = tmp_path / "out.png"
    expect_binary_error(run_lumen(path, out), out, path.name, case.path, *case.also)


# --------------------------------------------------------------------------------------------
# Broken OBJ files (tests/data/bad/), referenced as objects[2].

@dataclass
class ObjCase:
    file: str
    also: tuple[str, ...] = ()


OBJ_CASES = [
    ObjCase("does_not_exist.obj"),
    ObjCase("bad_face.obj"),
    ObjCase("zero_index.obj"),
    ObjCase("no_faces.obj", ("no faces",)),
    ObjCase("not_an_obj.obj"),
    ObjCase("empty.obj"),
    ObjCase("vertex99.obj", ("99", "3")),
    ObjCase("negative_index.obj"),
    ObjCase("normal_index.obj", ("normal", "7")),
    ObjCase("huge_vertex.obj"),
    ObjCase("nan_vertex.obj", ("line 2", "nan", "not a finite number")),
    ObjCase("word_vertex.obj", ("line 2", "abc", "not a number")),
    ObjCase("two_coordinates.obj", ("line 2", "3 coordinates")),
    ObjCase("wrapped_index.obj", ("line 5", "4294967299")),
    ObjCase("fractional_index.obj", ("line 5", "2.5", "integer")),
]


def test_obj_files_are_present():
    for c in OBJ_CASES:
        assert (BAD / c.file).exists() == (c.file != "does_not_exist.obj"), c.file


def _obj_scene(file: str) -> dict:
    d = base()
    d["objects"].append({"type": "mesh", "file": file, "material": "white"})
    return d


def test_obj_control_loads(tmp_path):
    """A well-formed OBJ next to the scene loads: the failures below come from the files."""
    (tmp_path / "ok.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    img = load_and_render(_obj_scene("ok.obj"), base_dir=str(tmp_path))
    assert np.isfinite(img).all() and img.max() > 0.01


@pytest.mark.parametrize("text", [
    "\ufeffv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",  # a UTF-8 byte-order mark (the first vertex was lost)
    "v 0 0 0  # origin\nv 1 0 0\nv 0 1 0 #\nf 1 2 3  # the face\n",  # comments after the content
], ids=["byte-order mark", "trailing comments"])
def test_obj_files_as_editors_write_them_load_as_the_plain_file(tmp_path, text):
    (tmp_path / "plain.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "edited.obj").write_text(text, encoding="utf-8")
    plain = load_and_render(_obj_scene("plain.obj"), base_dir=str(tmp_path))
    assert np.array_equal(load_and_render(_obj_scene("edited.obj"), base_dir=str(tmp_path)), plain)


@pytest.mark.parametrize("case", OBJ_CASES, ids=[c.file for c in OBJ_CASES])
def test_obj_dict(case: ObjCase):
    expect_value_error(lambda: load_and_render(_obj_scene(case.file), base_dir=str(BAD)),
                       "<dict>", "objects[2].file", case.file, *case.also)


def _write_obj_scene(case: ObjCase, folder: Path) -> Path:
    path = folder / f"uses_{_slug(case.file)}.json"
    # Relative to the scene's folder, as scene files write them.
    path.write_text(json.dumps(_obj_scene(os.path.relpath(BAD / case.file, folder))))
    return path


@pytest.mark.parametrize("case", OBJ_CASES, ids=[c.file for c in OBJ_CASES])
def test_obj_file_python(case: ObjCase, tmp_path):
    path = _write_obj_scene(case, tmp_path)
    expect_value_error(lambda: load_and_render(str(path)), path.name, "objects[2].file", case.file, *case.also)


@pytest.mark.parametrize("case", OBJ_CASES, ids=[c.file for c in OBJ_CASES])
def test_obj_file_binary(case: ObjCase, tmp_path):
    path = _write_obj_scene(case, tmp_path)
    out = tmp_path / "out.png"
    expect_binary_error(run_lumen(path, out), out, path.name, "objects[2].file", case.file, *case.also)


# --------------------------------------------------------------------------------------------
# Scene files that do not exist or do not parse.

SCENE_FILE_CASES = {
    "does_not_exist.json": (),
    "truncated.json": (),
    "empty.json": (),
    "top_level_array.json": ("top level",),
    "nan_literal.json": (),
    "overflow_1e400.json": (),
}


def _scene_file(name: str, tmp_path: Path) -> Path:
    if name == "folder":  # a folder where a file is expected
        p = tmp_path / "scene_folder.json"
        p.mkdir()
        return p
    return BAD / name


_SCENE_IDS = list(SCENE_FILE_CASES) + ["folder"]


@pytest.mark.parametrize("name", _SCENE_IDS)
def test_scene_file_python(name: str, tmp_path):
    path = _scene_file(name, tmp_path)
    assert path.exists() == (name != "does_not_exist.json")
    expect_value_error(lambda: load_and_render(str(path)), path.name, *SCENE_FILE_CASES.get(name, ()))


@pytest.mark.parametrize("name", _SCENE_IDS)
def test_scene_file_binary(name: str, tmp_path):
    path = _scene_file(name, tmp_path)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "out.png"
    expect_binary_error(run_lumen(path, out), out, path.name, *SCENE_FILE_CASES.get(name, ()))


# --------------------------------------------------------------------------------------------
# Overrides: render(**overrides) and the binary's options.

@pytest.fixture(scope="module")
def scene():
    return lumen_cpp.load_scene(base())


@pytest.mark.parametrize("override", [
    {"width": 0}, {"height": -2}, {"width": 10 ** 6}, {"spp": -1}, {"spp": 0}, {"shading": "toon"},
    {"threads": -1}, {"seed": -1}, {"width": 2 ** 31}, {"spp": 10 ** 12}, {"seed": 2 ** 64}, {"threads": 2 ** 40},
    {"shading": 1},
], ids=lambda o: ",".join(f"{k}={v!r}" for k, v in o.items()))
def test_render_override_invalid(scene, override):
    (name,) = override
    expect_value_error(lambda: lumen_cpp.render(scene, **override), name)
    # The failed override leaves the scene as it was.
    img = lumen_cpp.render(scene)
    assert img.shape == (32, 32, 3) and img.max() > 0.01


@pytest.mark.parametrize("override", [{"colour": 1}, {"samples": 4}, {"widht": 64}],
                         ids=lambda o: next(iter(o)))
def test_render_override_unknown_name(scene, override):
    with pytest.raises(TypeError, match=next(iter(override))):
        lumen_cpp.render(scene, **override)


@pytest.fixture
def base_file(tmp_path) -> Path:
    path = tmp_path / "base.json"
    path.write_text(json.dumps(BASE))
    return path


@pytest.mark.parametrize("args", [
    ["--width", "0"], ["--height", "0"], ["--width", "-3"], ["--spp", "0"], ["--spp", "-2"],
    ["--threads", "-1"], ["--shading", "toon"], ["--width", "1000000"],
], ids=" ".join)
def test_binary_override_invalid(base_file, tmp_path, args):
    out = tmp_path / "out.png"
    expect_binary_error(run_lumen(base_file, out, *args), out, args[0].lstrip("-"))


@pytest.mark.parametrize("args", [["--width", "abc"], ["--bogus"]], ids=" ".join)
def test_binary_unparsable_arguments(base_file, tmp_path, args):
    out = tmp_path / "out.png"
    res = run_lumen(base_file, out, *args)
    assert res.returncode > 0, f"exit code {res.returncode}: {res.stderr!r}"
    assert "Traceback" not in res.stderr
    assert not out.exists()


# --------------------------------------------------------------------------------------------
# Unknown keys: a warning, and the scene still renders.

def _with_unknown_keys() -> dict:
    d = base()
    d["colour_space"] = "srgb"
    d["objects"][1]["shiny"] = True
    return d


def test_unknown_key_warns_python_dict():
    with pytest.warns(UserWarning) as record:
        scene = lumen_cpp.load_scene(_with_unknown_keys())
    messages = [str(w.message) for w in record]
    assert any("<dict>" in m and "colour_space" in m for m in messages), messages
    assert any("objects[1].shiny" in m for m in messages), messages
    img = lumen_cpp.render(scene)
    assert np.isfinite(img).all() and img.max() > 0.01


def test_unknown_key_warns_python_file(tmp_path):
    path = tmp_path / "typo.json"
    path.write_text(json.dumps(_with_unknown_keys()))
    with pytest.warns(UserWarning) as record:
        scene = lumen_cpp.load_scene(str(path))
    messages = [str(w.message) for w in record]
    assert any("typo.json" in m and "objects[1].shiny" in m for m in messages), messages
    img = lumen_cpp.render(scene)
    assert np.isfinite(img).all() and img.max() > 0.01


def test_unknown_key_warns_binary(tmp_path):
    path = tmp_path / "typo.json"
    path.write_text(json.dumps(_with_unknown_keys()))
    out = tmp_path / "typo.png"
    res = run_lumen(path, out)
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    warn = [ln for ln in lines if "warning" in ln]
    assert any("objects[1].shiny" in ln and "typo.json" in ln for ln in warn), res.stderr
    assert any("colour_space" in ln for ln in warn), res.stderr
    assert not any("error" in ln for ln in lines), res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _leftovers(tmp_path) == ["typo.png"]


# --------------------------------------------------------------------------------------------
# save_image.

@pytest.fixture(scope="module")
def image(scene):
    return lumen_cpp.render(scene)


@pytest.mark.parametrize("ext", [".png", ".npy"])
def test_save_image_missing_folder(image, tmp_path, ext):
    target = tmp_path / "no_such_folder" / f"out{ext}"
    with pytest.raises(OSError):
        lumen_cpp.save_image(image, target)
    assert not target.parent.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ext", [".png", ".npy", ".exr"])
def test_save_image_onto_a_folder_says_so(image, tmp_path, ext):
    (tmp_path / f"out{ext}").mkdir()
    with pytest.raises(OSError, match="it is a folder"):  # (it said "Success")
        lumen_cpp.save_image(image, tmp_path / f"out{ext}")
    assert [p.name for p in tmp_path.iterdir()] == [f"out{ext}"]


@pytest.mark.parametrize("shape", [(1, 1, 4), (0, 0, 3), (0, 4, 3)], ids=str)
def test_encode_png_refuses_what_is_not_an_image_of_one_pixel_or_more(shape):
    from lumen_cpp import _core
    expect_value_error(lambda: _core.encode_png(np.zeros(shape, np.float32)), "encode_png", f"got shape {shape}")


@pytest.mark.parametrize("name", ["out.bmp", "out.jpeg", "out"])
def test_save_image_unknown_extension(image, tmp_path, name):
    with pytest.raises(ValueError, match="png"):
        lumen_cpp.save_image(image, tmp_path / name)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("shape", [(32, 32), (32, 32, 4), (32, 32, 3, 1)], ids=str)
def test_save_image_wrong_shape(tmp_path, shape):
    with pytest.raises(ValueError):
        lumen_cpp.save_image(np.zeros(shape, np.float32), tmp_path / "out.png")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["no_such_folder/out.png", "out.bmp"])
def test_binary_bad_output_path(base_file, tmp_path, name):
    out = tmp_path / name
    expect_binary_error(run_lumen(base_file, out), out, name.split("/")[-1])
    assert not (tmp_path / "no_such_folder").exists()


# --- text and paths that C++ cannot take as they are ----------------------------------------
def test_a_lone_surrogate_names_its_field():
    d = base()
    d["objects"][1]["material"] = "\udcff"
    with pytest.raises(ValueError, match=r"objects\[1\]\.material: not valid text"):
        lumen_cpp.load_scene(d)


def test_bytes_that_are_not_utf8_in_a_scene_file_give_a_value_error(tmp_path):
    text = json.dumps(base()).replace('"white"', '"wh\u0000ite"', 1).encode()
    path = tmp_path / "scene.json"
    path.write_bytes(json.dumps(base()).replace('"material": "white"}', '"material": "w\xff\xfe"}').encode("latin-1"))
    with pytest.raises(ValueError) as e:
        lumen_cpp.load_scene(path)
    assert "scene.json" in str(e.value)


def test_a_nul_in_a_path_is_refused(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(base()))
    with pytest.raises(ValueError, match="NUL"):
        lumen_cpp.load_scene(str(path) + "\0x")
    with pytest.raises(ValueError, match="NUL"):
        lumen_cpp.save_image(np.zeros((2, 2, 3), np.float32), str(tmp_path / "out.png") + "\0x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.json"]


@pytest.mark.parametrize("where", ["objects[2].file", "materials.white.kd.texture"])
def test_a_fifo_named_as_a_mesh_or_a_texture_is_refused_not_waited_on(tmp_path, where):
    # (opening a FIFO waits for a writer: a child process, so that a hang fails the test)
    os.mkfifo(tmp_path / "pipe")
    d = base()
    if where.startswith("objects"):
        d["objects"].append({"type": "mesh", "file": "pipe", "material": "white"})
    else:
        d["materials"]["white"]["kd"] = {"texture": "pipe"}
    (tmp_path / "scene.json").write_text(json.dumps(d))
    code = "import sys, lumen_cpp\ntry:\n    lumen_cpp.load_scene(sys.argv[1])\nexcept ValueError as e:\n    print(e)\n"
    try:
        out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "scene.json")], capture_output=True,
                             text=True, timeout=TIMEOUT).stdout
    except subprocess.TimeoutExpired:
        pytest.fail(f"{where} naming a FIFO: load_scene still waits after {TIMEOUT} s")
    assert f'{where}: "{tmp_path / "pipe"}" is not a regular file' in out, out


@pytest.mark.parametrize("spp", [1, 4])
@pytest.mark.parametrize("light", [None, {"type": "point", "position": [0, 0, 3], "intensity": 1e30},
                                   {"type": "area", "shape": "rectangle", "radiance": 1e30,  # (facing the wall)
                                    "transform": {"scale": 0.5, "translate": [0, 0, 2], "rotate_deg": [180, 0, 0]}}],
                         ids=["ambient", "point", "area"])
def test_radiance_beyond_the_float_range_saturates_at_the_largest_float(spp, light):
    # (each number within 1e30, their product not: the pixels were inf)
    d = base()
    d["render"]["spp"] = spp
    d["materials"]["white"]["kd"] = [1e30] * 3
    d["ambient"] = [1e30] * 3 if light is None else [0, 0, 0]
    d["lights"] = [light] if light else []
    img = np.asarray(lumen_cpp.render(lumen_cpp.load_scene(d)))
    assert np.isfinite(img).all()
    assert img.max() == np.finfo(np.float32).max
    # under a fog that hides part of the wall: 0 · inf was a NaN there
    d["fog"] = {"mode": "linear", "start": 0, "end": 5.2, "colour": [0.5, 0.5, 0.5]}
    img = np.asarray(lumen_cpp.render(lumen_cpp.load_scene(d)))
    assert np.isfinite(img).all() and img.max() > 1e35  # (the wall's corners, beyond 5.2, wholly fog)
    f = lumen_cpp.brdf({"model": "microfacet", "roughness": 0, "ks": 1e30}, [0, 0.6, 0.8], [0, -0.6, 0.8], [0, 0, 1])
    assert np.isfinite(f).all() and f.max() == np.finfo(np.float32).max


@pytest.mark.parametrize("path, value, shown", [
    ("materials.white", {"model": "microfacet", "roughness": 1.0000001}, "must be in [0, 1], got 1.0000001"),
    ("lights[0]", {"type": "spot", "position": [0, 0, 3], "direction": [0, 0, -1], "intensity": 1,
                   "cutoff_deg": 180.0001}, "got 180.0001"),
])
def test_a_value_just_out_of_range_is_shown_with_the_digits_that_make_it_so(path, value, shown):
    # (shown to 6 digits, they read "must be in [0, 1], got 1")
    d = base()
    put(path, value)(d)
    expect_value_error(lambda: lumen_cpp.load_scene(d), shown)


def test_a_nul_in_a_dicts_file_name_or_in_base_dir_is_refused():
    d = base()
    d["objects"].append({"type": "mesh", "file": "a\0b.obj", "material": "white"})
    expect_value_error(lambda: lumen_cpp.load_scene(d), "objects[2].file: must not contain a NUL character")
    expect_value_error(lambda: lumen_cpp.load_scene(base(), base_dir="/tmp\0x"), "base_dir", "NUL")


def test_a_value_whose_float_conversion_fails_names_its_field():
    class Broken:
        def __float__(self):
            raise ZeroDivisionError("no")

    d = base()
    d["camera"]["fov_deg"] = Broken()  # (pybind's RuntimeError "Unable to cast Python instance")
    expect_value_error(lambda: lumen_cpp.load_scene(d), "camera.fov_deg: cannot be read as a number")


def test_a_path_too_long_says_it_cannot_open_the_scene_file():
    with pytest.raises(ValueError, match="cannot open the scene file") as e:
        lumen_cpp.load_scene("a" * 5000 + ".json")
    assert len(str(e.value)) < 400


@pytest.mark.parametrize("shape", [(0, 0, 3), (0, 4, 3)], ids=str)
@pytest.mark.parametrize("ext", [".png", ".exr", ".npy"])
def test_save_image_refuses_an_empty_image(tmp_path, shape, ext):
    with pytest.raises(ValueError, match="at least one pixel"):
        lumen_cpp.save_image(np.zeros(shape, np.float32), tmp_path / ("out" + ext))
    assert list(tmp_path.iterdir()) == []


def test_numpy_bools_are_not_numbers():
    d = base()
    d["image"]["width"] = np.bool_(True)
    with pytest.raises(ValueError, match="image.width"):
        lumen_cpp.load_scene(d)
    d = base()
    d["render"]["shadows"] = np.False_
    lumen_cpp.load_scene(d)  # a bool where a bool is wanted
    d = base()
    d["objects"].append({"type": "mesh", "material": "white", "vertices": np.array(TRIANGLE, dtype=complex),
                         "indices": np.array([[0, 1, 2]])})
    with pytest.raises(ValueError, match=r"objects\[2\]\.vertices.*dtype complex"):
        lumen_cpp.load_scene(d)


@pytest.mark.parametrize("material", [
    {"model": "microfacet", "ior": 1e7}, {"model": "microfacet", "eta": 1e7, "k": 1e7},
    {"model": "microfacet", "eta": 1e7, "k": 1e7, "fresnel": "schlick"},
    {"model": "microfacet", "ior": {"cauchy": [1e7, 1e7]}}], ids=str)
@pytest.mark.parametrize("spectral", [0, 8])
def test_the_largest_index_taken_stays_finite(material, spectral):
    """At the loader's cap, 1e7 (a glTF F0 near 1 reaches 4e6), over random and grazing directions."""
    rng = np.random.default_rng(7)
    def directions(k):
        v = rng.normal(size=(k, 3))
        v[:, 2] = np.abs(v[:, 2])
        v[: k // 10, 2] = 1e-7
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    f = lumen_cpp.brdf(material, directions(5000), directions(5000), [0.0, 0.0, 1.0], spectral=spectral)
    assert np.isfinite(f).all() and (f >= 0).all()


@pytest.mark.parametrize("text, path", [
    ('"fov_deg": 40, "fov_deg": 0', "camera.fov_deg"),
    ('"fov_deg": 40, "near": 0.1, "fov_deg": 40', "camera.fov_deg"),
], ids=["different values", "same value"])
def test_a_repeated_key_is_an_error(tmp_path, text, path):
    """JSON parsers keep one of an object's repeated keys without a word: the file is refused."""
    doc = json.dumps(base()).replace('"fov_deg": 40', text, 1)
    scene = tmp_path / "scene.json"
    scene.write_text(doc)
    with pytest.raises(ValueError, match=re.escape(path) + ": the key appears twice"):
        lumen_cpp.load_scene(scene)
    if LUMEN is not None:
        out = tmp_path / "out.png"
        expect_binary_error(run_lumen(scene, out), out, path, "twice")


def test_a_repeated_key_inside_a_list_is_named_with_its_index(tmp_path):
    d = base()
    d["objects"] = d["objects"] + [dict(d["objects"][0])]
    doc = json.dumps(d)
    at = doc.rindex('"material": ')
    doc = doc[:at] + '"two_sided": true, "two_sided": false, ' + doc[at:]
    scene = tmp_path / "scene.json"
    scene.write_text(doc)
    with pytest.raises(ValueError, match=re.escape(f"objects[{len(d['objects']) - 1}].two_sided") +
                       ": the key appears twice"):
        lumen_cpp.load_scene(scene)


def test_a_repeated_material_name_is_an_error(tmp_path):
    doc = json.dumps(base()).replace('"materials": {', '"materials": {"white": {"model": "lambert"}, ', 1)
    scene = tmp_path / "scene.json"
    scene.write_text(doc)
    with pytest.raises(ValueError, match=r"materials\.white: the key appears twice"):
        lumen_cpp.load_scene(scene)


def test_a_mesh_of_only_degenerate_triangles_warns():
    d = base()
    d["objects"].append({"type": "mesh", "material": "white", "vertices": [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
                         "indices": [[0, 1, 2], [0, 0, 1]]})
    with pytest.warns(UserWarning, match=r"objects\[2\]: every triangle has zero area"):
        lumen_cpp.load_scene(d)
    d["objects"][2]["indices"].append([0, 1, 1])
    d["objects"][2]["vertices"].append([0, 1, 0])
    d["objects"][2]["indices"].append([0, 1, 3])  # one that is seen: no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lumen_cpp.load_scene(d)


def test_a_nul_in_a_material_name_is_shown_and_refused():
    # (the name was cut at the NUL: "materials.w: missing (a required key)", no field named)
    d = base()
    d["materials"]["w\0x"] = {"model": "lambert"}
    with pytest.raises(ValueError, match=re.escape(r"materials: the name w\0x must not contain a NUL character")):
        lumen_cpp.load_scene(d)


@pytest.mark.parametrize("call, message", [
    (lambda: lumen_cpp.brdf("lambert", [0, 0, 1], [0, 0, 1], [0, 0, 1]), "brdf: material must be a dict"),
    (lambda: lumen_cpp.brdf({"model": "lambert"}, [0, 0, 1], [0, 0, 1], [0, 0, 1], spectral=2 ** 70),
     "brdf: spectral must be in [0, 128]"),
    (lambda: lumen_cpp.save_image(np.full((4, 4, 3), "a"), "never.npy"), "save_image: the image must hold numbers"),
    (lambda: lumen_cpp.save_image(np.zeros((4, 4, 3), np.float32), "never.png", exposure="1"),
     "save_image: exposure must be a number of stops, got '1'"),
    (lambda: lumen_cpp.save_image(np.zeros((4, 4, 3), np.float32), "never.png", tonemap=1),
     "save_image: tonemap must be"),
], ids=["brdf material a string", "brdf spectral 2^70", "save_image strings", "save_image exposure '1'",
        "save_image tonemap 1"])
def test_api_arguments_of_the_wrong_kind_are_named(call, message):
    # (they were pybind's "incompatible function arguments" with the whole array, or "dictionary
    # update sequence element #0 has length 1")
    with pytest.raises(ValueError, match=re.escape(message)):
        call()

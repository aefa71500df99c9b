"""Warn's spotlight and IES goniometric lights on a Lambertian floor, pixel by pixel.

Expected values are computed here in numpy (float64) from the ray through each pixel's centre:

    spot:          L = kd/π · I · max(0, Lpred·(-L))^s · cosθ · atten(d)   (0 beyond cutoff_deg,
                   and 0 wherever Lpred·(-L) ≤ 0, SPEC.md's "negative base" row, even for s = 0)
    goniometric:   L = kd/π · colour · scale · I_ies(θ, φ) · cosθ · atten(d)

I_ies is the IES LM-63 table interpolated bilinearly in (θ, φ): θ from the nadir ("direction"),
φ about it from "horizontal_zero". LM-63 says type C horizontal angles are "measured
counterclockwise in a horizontal plane"; the project reads that as seen from above the luminaire
(commit 4191997), so φ = 90° is horizontal_zero turned a quarter turn about the upward axis
-nadir: Y = horizontal_zero × nadir. (Cycles, atan2(x, y) + π about a -z nadir, and RenderMan's
previews turn the other way, counter-clockwise about the nadir itself; only the full-360° table
below can tell the two apart, the symmetric ones are mirror-invariant.) Symmetric files are
unfolded as LM-63 says: last horizontal angle 0° (axially symmetric), 90° (quadrants), 180°
(bilateral about the 0°-180° plane), 360° (none), and 90°-270° files (bilateral about that plane).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import lumen_cpp
from scene_math import attenuation, floor_hits, floor_object, normalize, scene_dict

HERE = Path(__file__).resolve().parent
SCENES = HERE.parent.parent / "scenes"
W, H = 96, 72
KD = np.array([0.8, 0.5, 0.3])
RTOL = 2e-3


def scene(cam, lights, w=W, h=H, **render):
    """The Lambertian floor y = 0, |x|, |z| < 50, under `lights`."""
    return scene_dict(cam, w, h, {"m": {"model": "lambert", "kd": KD.tolist()}}, [floor_object(50.0)], lights,
                      **dict({"shadows": True}, **render))


def assert_close(img, expected, mask, rtol=RTOL, what=""):
    assert img.dtype == np.float32 and np.isfinite(img).all()
    got, exp = img[mask].astype(np.float64), expected[mask]
    assert got.size > 0
    err = np.abs(got - exp) / np.maximum(np.abs(exp), 1e-300)
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= rtol, f"{what}: worst relative error {err.max():.3g}, got {got[worst[0]]} expected {exp[worst[0]]}"


CAMS = {
    "oblique": {"eye": [0.3, 3.0, 4.0], "target": [0.0, 0.0, 0.0], "fov_deg": 50},
    "above": {"eye": [0.0, 6.0, 0.01], "target": [0.0, 0.0, 0.0], "fov_deg": 60},
}


# ----------------------------------------------------------------------------- spot
def spot_expected(X, light):
    P = np.asarray(light["position"], np.float64)
    Dn = normalize(light["direction"])
    Lv = P - X
    d = np.linalg.norm(Lv, axis=-1)
    L = Lv / d[..., None]
    c = -(L @ Dn)  # Lpred · (-L)
    s = light.get("exponent", 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        fall = np.where(c > 0, np.power(np.maximum(c, 0.0), s), 0.0)
    if "cutoff_deg" in light:
        fall = np.where(c >= np.cos(np.radians(light["cutoff_deg"])), fall, 0.0)
    cos_s = np.maximum(0.0, L[..., 1])
    E = np.asarray(light["intensity"], np.float64) * (fall * cos_s * attenuation(d, light.get("attenuation")))[..., None]
    return KD / np.pi * E, c


SPOTS = {
    "down_s8": {"type": "spot", "position": [0.2, 2.0, -0.3], "direction": [0.1, -1.0, 0.2], "intensity": [8, 6, 4],
                "exponent": 8},
    "slanted_s2.5_atten": {"type": "spot", "position": [-1.0, 1.5, 0.5], "direction": [1.0, -1.0, -0.5],
                           "intensity": [5, 5, 5], "exponent": 2.5, "attenuation": [0.5, 0.2, 0.8]},
    "wide_s1": {"type": "spot", "position": [0.0, 1.0, 0.0], "direction": [0.0, -1.0, 0.0], "intensity": [2, 3, 4],
                "exponent": 1},
    "exponent_0": {"type": "spot", "position": [0.5, 1.2, 0.0], "direction": [-0.3, -1.0, 0.1],
                   "intensity": [3, 3, 3], "exponent": 0},
    "big_exponent": {"type": "spot", "position": [0.0, 2.5, 0.0], "direction": [0.0, -1.0, -0.4],
                     "intensity": [50, 50, 50], "exponent": 300},
}


@pytest.mark.parametrize("cam_name", sorted(CAMS))
@pytest.mark.parametrize("spot", sorted(SPOTS))
def test_spot_on_a_plane(spot, cam_name):
    light, cam = SPOTS[spot], CAMS[cam_name]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    expected, c = spot_expected(X, light)
    img = lumen_cpp.render(scene(cam, [light]))
    lit = ok & (expected[..., 0] > 1e-6 * expected[..., 0].max())
    assert lit.sum() > 100
    # float32 view-space geometry leaves ~1e-6 in Lpred·(-L); c^s turns that into ~s·1e-6 relative
    assert_close(img, expected, lit, rtol=RTOL + 1e-5 * light.get("exponent", 1.0), what=spot)
    # where numpy says zero (behind the spot or beyond where pow underflows) the render is ~0 too
    dark = ok & (c <= 0)
    assert (img[dark] == 0).all()


def test_exponent_0_is_uniform_in_front():
    """s = 0: the full intensity everywhere in front of the spot (a point light cut at its plane)."""
    light = SPOTS["exponent_0"]
    cam = CAMS["oblique"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    img = lumen_cpp.render(scene(cam, [light]))
    point = lumen_cpp.render(scene(cam, [{"type": "point", "position": light["position"], "intensity": light["intensity"]}]))
    _, c = spot_expected(X, light)
    front = ok & (c > 1e-4)
    assert front.sum() > 1000 and (ok & (c < -1e-4)).sum() > 100
    assert np.allclose(img[front], point[front], rtol=1e-6)
    assert (img[ok & (c < -1e-4)] == 0).all()


@pytest.mark.parametrize("cutoff", [10.0, 25.0, 60.0])
@pytest.mark.parametrize("exponent", [0.0, 4.0])
def test_hard_cutoff(cutoff, exponent):
    light = {"type": "spot", "position": [0.1, 2.0, 0.2], "direction": [0.2, -1.0, -0.1], "intensity": [6, 6, 6],
             "exponent": exponent, "cutoff_deg": cutoff}
    cam = CAMS["above"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    expected, c = spot_expected(X, light)
    img = lumen_cpp.render(scene(cam, [light]))
    cc = np.cos(np.radians(cutoff))
    away = ok & (np.abs(c - cc) > 1e-5)  # pixels whose side of the cone float rounding cannot flip
    inside, outside = away & (c > cc), away & (c < cc)
    assert inside.sum() > 20 and outside.sum() > 100
    assert_close(img, expected, inside, what=f"cutoff {cutoff}")
    assert (img[outside] == 0).all()
    # the edge is hard: the last lit pixel keeps the cone's value, no smooth falloff
    assert img[inside][:, 0].min() > 0.5 * expected[inside][:, 0].min()


def test_cutoff_180_is_no_cone():
    base = {"type": "spot", "position": [0.1, 1.0, 0.2], "direction": [1.0, -0.2, 0.0], "intensity": [3, 3, 3],
            "exponent": 2}
    cam = CAMS["above"]
    a = lumen_cpp.render(scene(cam, [base]))
    b = lumen_cpp.render(scene(cam, [dict(base, cutoff_deg=180)]))
    assert np.array_equal(a, b)


@pytest.mark.parametrize("exponent", [0.0, 1.0, 2.5, 7.0])
def test_behind_the_spot_is_zero(exponent):
    """A spot aiming up: every floor point has Lpred·(-L) < 0; no NaN from pow of a negative base."""
    light = {"type": "spot", "position": [0.0, 1.0, 0.0], "direction": [0.1, 1.0, 0.0], "intensity": [5, 5, 5],
             "exponent": exponent}
    img = lumen_cpp.render(scene(CAMS["oblique"], [light]))
    assert np.isfinite(img).all() and (img == 0).all()
    # aiming sideways: the half of the floor behind it is dark, the half in front lit
    light = dict(light, direction=[1.0, 0.0, 0.0], position=[0.0, 0.5, 0.0])
    cam = CAMS["above"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    img = lumen_cpp.render(scene(cam, [light]))
    expected, c = spot_expected(X, light)
    assert np.isfinite(img).all()
    assert (img[ok & (X[..., 0] < -1e-3)] == 0).all()
    front = ok & (X[..., 0] > 0.05)
    assert_close(img, expected, front & (expected[..., 0] > 1e-30), what="sideways")


BAD_SPOTS = [
    ({"exponent": -1}, r"lights\[0\]\.exponent"),
    ({"cutoff_deg": 0}, r"lights\[0\]\.cutoff_deg"),
    ({"cutoff_deg": 200}, r"lights\[0\]\.cutoff_deg"),
    ({"direction": [0, 0, 0]}, r"lights\[0\]\.direction"),
    ({"intensity": [1, -1, 1]}, r"lights\[0\]\.intensity\[1\]"),
    ({"attenuation": [0, 0, 0]}, r"lights\[0\]\.attenuation"),
    ({"attenuation": [1, -0.5, 0]}, r"lights\[0\]\.attenuation\[1\]"),
]


@pytest.mark.parametrize("change,pattern", BAD_SPOTS, ids=[str(c) for c, _ in BAD_SPOTS])
def test_bad_spots(change, pattern):
    light = {"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "intensity": [1, 1, 1]}
    light.update(change)
    with pytest.raises(ValueError, match=pattern):
        lumen_cpp.render(scene(CAMS["above"], [light], w=8, h=8))


# ----------------------------------------------------------------------------- IES files
def ies_text(vertical, horizontal, candela, multiplier=1.0, tilt="TILT=NONE", ptype=1, header=None):
    """An LM-63-2002 file: candela[h][v] for each horizontal plane h."""
    lines = header if header is not None else ["IESNA:LM-63-2002", "[TEST] lumen_cpp pytest", "[MANUFAC] none"]
    lines = list(lines) + ([tilt] if tilt is not None else [])
    lines.append(f"1 -1 {multiplier:g} {len(vertical)} {len(horizontal)} {ptype} 2 0 0 0")
    lines.append("1 1 0")
    lines.append(" ".join(f"{a:g}" for a in vertical))
    lines.append(" ".join(f"{a:g}" for a in horizontal))
    for row in candela:
        lines.append(" ".join(f"{c:g}" for c in row))
    return "\r\n".join(lines) + "\r\n"


def ies_intensity(theta, phi, vertical, horizontal, candela):
    """Bilinear interpolation of the table (numpy), with LM-63's symmetries unfolded."""
    vertical, horizontal = np.asarray(vertical, float), np.asarray(horizontal, float)
    cand = np.asarray(candela, float)
    phi = np.mod(phi, 360.0)
    last = horizontal[-1]
    if horizontal[0] == 90 and last == 270:
        phi = np.where(phi < 90, 180 - phi, np.where(phi > 270, 540 - phi, phi))
    elif last == 0:
        phi = np.zeros_like(phi)
    elif last == 90:
        phi = np.mod(phi, 180.0)
        phi = np.where(phi > 90, 180 - phi, phi)
    elif last == 180:
        phi = np.where(phi > 180, 360 - phi, phi)
    planes = np.stack([np.interp(theta, vertical, cand[j]) for j in range(len(horizontal))])  # (nh, ...)
    inside = (theta >= vertical[0]) & (theta <= vertical[-1])
    if len(horizontal) == 1:
        out = planes[0]
    else:
        j = np.clip(np.searchsorted(horizontal, phi, side="right") - 1, 0, len(horizontal) - 2)
        t = np.clip((phi - horizontal[j]) / (horizontal[j + 1] - horizontal[j]), 0, 1)
        a = np.take_along_axis(planes, j[None], 0)[0]
        b = np.take_along_axis(planes, (j + 1)[None], 0)[0]
        out = a + t * (b - a)
    return np.where(inside, out, 0.0)


def gonio_expected(X, light, table, nadir, zero):
    P = np.asarray(light["position"], np.float64)
    nadir = normalize(nadir)
    zero = np.asarray(zero, np.float64)
    zero = normalize(zero - nadir * (zero @ nadir))
    ninety = np.cross(zero, nadir)  # counter-clockwise seen from above (about -nadir)
    Wv = X - P  # from the light outward
    d = np.linalg.norm(Wv, axis=-1)
    w = Wv / d[..., None]
    theta = np.degrees(np.arccos(np.clip(w @ nadir, -1, 1)))
    phi = np.degrees(np.arctan2(w @ ninety, w @ zero))
    I = ies_intensity(theta, phi, *table)
    cos_s = np.maximum(0.0, -w[..., 1])
    colour = np.asarray(light.get("colour", [1.0, 1.0, 1.0]), np.float64) * light.get("scale", 1.0)
    return KD / np.pi * colour * (I * cos_s * attenuation(d, light.get("attenuation")))[..., None], theta, phi


V_DOWN = [0, 10, 25, 45, 60, 75, 90]  # non-uniform, lower hemisphere only
V_FULL = [0, 15, 40, 90, 130, 180]
rng = np.random.default_rng(4)
TABLES = {
    "axial": (V_DOWN, [0], [[900, 850, 700, 420, 200, 60, 0]]),
    "bilateral": (V_FULL, [0, 45, 90, 135, 180], (rng.uniform(50, 1000, (5, 6))).round(1).tolist()),
    "quadrant": (V_DOWN, [0, 30, 90], (rng.uniform(50, 1000, (3, 7))).round(1).tolist()),
}
_full = rng.uniform(50, 1000, (5, 7)).round(1)
_full[-1] = _full[0]  # the 360° plane repeats the 0° one
TABLES["full360"] = (V_DOWN, [0, 60, 150, 200, 360], _full.tolist())
TABLES["sym_90_270"] = (V_FULL, [90, 135, 180, 270], (rng.uniform(50, 1000, (4, 6))).round(1).tolist())

GONIO_SETUPS = {
    # (position, nadir, horizontal_zero): straight down, and a tilted luminaire whose table is
    # seen over a wide range of θ and φ
    "down": ([0.2, 1.5, -0.1], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
    "tilted": ([-0.3, 1.2, 0.4], [0.4, -1.0, -0.3], [0.0, 0.3, 1.0]),
}


@pytest.mark.parametrize("setup", sorted(GONIO_SETUPS))
@pytest.mark.parametrize("table", sorted(TABLES))
def test_goniometric_matches_table_interpolation(table, setup, tmp_path):
    vertical, horizontal, candela = TABLES[table]
    multiplier = 0.01
    path = tmp_path / f"{table}.ies"
    path.write_text(ies_text(vertical, horizontal, candela, multiplier=multiplier))
    pos, nadir, zero = GONIO_SETUPS[setup]
    light = {"type": "goniometric", "position": pos, "file": str(path), "direction": nadir,
             "horizontal_zero": zero, "colour": [1.0, 0.8, 0.5], "scale": 0.5}
    cam = CAMS["above"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    scaled = (vertical, horizontal, (np.asarray(candela) * multiplier).tolist())
    expected, theta, phi = gonio_expected(X, light, scaled, nadir, zero)
    img = lumen_cpp.render(scene(cam, [light]))
    lit = ok & (expected[..., 0] > 1e-4 * expected[..., 0].max())
    assert lit.sum() > 1000
    # the view covers a good part of the table
    print(f"\n{table}/{setup}: θ {theta[lit].min():.1f}..{theta[lit].max():.1f}°, φ spread {np.ptp(np.mod(phi[lit], 360)):.0f}°")
    assert_close(img, expected, lit, rtol=5e-4, what=f"{table}/{setup}")
    # beyond the table's last vertical angle: dark
    beyond = ok & (theta > vertical[-1] + 1e-3)
    assert (img[beyond] == 0).all()


def test_ballast_factor_scales_the_candela_values(tmp_path):
    """LM-63: the candela values are for a ballast factor of 1; a file's ballast factor multiplies them."""
    vertical, horizontal, candela = TABLES["quadrant"]
    (tmp_path / "b1.ies").write_text(ies_text(vertical, horizontal, candela))
    (tmp_path / "b08.ies").write_text(ies_text(vertical, horizontal, candela).replace("\r\n1 1 0\r\n", "\r\n0.8 1 0\r\n"))
    cam = CAMS["above"]
    one, b = (lumen_cpp.render(scene(cam, [{"type": "goniometric", "position": [0, 1.5, 0], "file": str(tmp_path / f)}]))
              for f in ("b1.ies", "b08.ies"))
    lit = one > 1e-6
    assert lit.sum() > 1000
    assert np.allclose(b[lit], 0.8 * one[lit], rtol=1e-5)


def test_goniometric_default_direction_is_down_and_attenuation(tmp_path):
    vertical, horizontal, candela = TABLES["axial"]
    path = tmp_path / "axial.ies"
    path.write_text(ies_text(vertical, horizontal, candela))
    light = {"type": "goniometric", "position": [0.1, 2.0, 0.0], "file": str(path), "attenuation": [1.0, 0.5, 0.25]}
    cam = CAMS["oblique"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    expected, _, _ = gonio_expected(X, light, TABLES["axial"], [0, -1, 0], [1, 0, 0])
    img = lumen_cpp.render(scene(cam, [light]))
    lit = ok & (expected[..., 0] > 1e-4 * expected[..., 0].max())
    assert_close(img, expected, lit, what="default direction")


def test_goniometric_relative_path_resolves_against_the_scene(tmp_path):
    vertical, horizontal, candela = TABLES["axial"]
    (tmp_path / "ies").mkdir()
    (tmp_path / "ies" / "a.ies").write_text(ies_text(vertical, horizontal, candela))
    sc = scene(CAMS["above"], [{"type": "goniometric", "position": [0, 2, 0], "file": "ies/a.ies"}], w=16, h=12)
    img = lumen_cpp.render(lumen_cpp.load_scene(sc, base_dir=tmp_path))
    assert img.max() > 0


@pytest.mark.parametrize("name", ["batwing", "downlight", "wallwash"])
def test_shipped_profiles_load_and_match(name):
    path = SCENES / "ies" / f"{name}.ies"
    nums = path.read_text().split("TILT=NONE", 1)[1].split()
    nv, nh = int(nums[3]), int(nums[4])
    mult = float(nums[2])
    vals = [float(x) for x in nums[13:]]
    vertical, horizontal = vals[:nv], vals[nv:nv + nh]
    candela = (np.array(vals[nv + nh:]).reshape(nh, nv) * mult).tolist()
    assert len(vals) == nv + nh + nv * nh
    light = {"type": "goniometric", "position": [0.0, 1.5, 0.0], "file": str(path), "direction": [0, -1, 0],
             "horizontal_zero": [0, 0, -1], "scale": 0.01}
    cam = CAMS["above"]
    X, ok, _ = floor_hits(cam, W, H, 50.0)
    expected, _, _ = gonio_expected(X, light, (vertical, horizontal, candela), [0, -1, 0], [0, 0, -1])
    img = lumen_cpp.render(scene(cam, [light]))
    lit = ok & (expected[..., 0] > 1e-4 * expected[..., 0].max())
    assert lit.sum() > 1000
    assert_close(img, expected, lit, rtol=5e-4, what=name)
    if name == "downlight":  # the file tabulates 1000·cos⁴θ
        assert np.allclose(candela[0][:18], 1000 * np.cos(np.radians(vertical[:18])) ** 4, atol=0.01)


def test_lights_scene_renders():
    img = lumen_cpp.render(str(SCENES / "lights.json"), width=80, height=50, spp=1)
    assert img.shape == (50, 80, 3) and np.isfinite(img).all() and img.max() > 0


# ----------------------------------------------------------------------------- malformed IES files
GOOD = dict(vertical=[0, 45, 90], horizontal=[0], candela=[[100, 50, 0]])


def _replace_numbers(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


def _good():
    return ies_text(**GOOD)


MALFORMED = {
    "empty": ("", r"no TILT= line"),
    "missing_tilt": (ies_text(**GOOD, tilt=None), r"no TILT= line"),
    "tilt_file": (ies_text(**GOOD, tilt="TILT=lamp.tlt"), r"TILT=lamp\.tlt.*not supported"),
    "type_B": (ies_text(**GOOD, ptype=2), r"photometric type 2.*not supported"),
    "type_A": (ies_text(**GOOD, ptype=3), r"photometric type 3.*not supported"),
    "too_few_candela": (_replace_numbers(_good(), "100 50 0", "100 50"), r"ends before the candela values"),
    "too_many_candela": (_replace_numbers(_good(), "100 50 0", "100 50 0 7"), r"1 numbers after the candela table"),
    "zero_vertical_count": (_replace_numbers(_good(), "1 -1 1 3 1 1", "1 -1 1 0 1 1"),
                            r"number of vertical angles must be an integer"),
    "fractional_count": (_replace_numbers(_good(), "1 -1 1 3 1 1", "1 -1 1 3 1.5 1"),
                         r"number of horizontal angles must be an integer"),
    "not_a_number": (_replace_numbers(_good(), "100 50 0", "100 fifty 0"), r"\"fifty\" is not a number"),
    "nan": (_replace_numbers(_good(), "100 50 0", "100 nan 0"), r"\"nan\" is not a number"),
    "negative_candela": (_replace_numbers(_good(), "100 50 0", "100 -50 0"), r"candela value is negative"),
    "descending_vertical": (_replace_numbers(_good(), "0 45 90", "0 90 45"), r"vertical angles must ascend"),
    "repeated_vertical": (_replace_numbers(_good(), "0 45 90", "0 45 45"), r"vertical angles must ascend"),
    "vertical_beyond_180": (_replace_numbers(_good(), "0 45 90", "0 45 190"), r"vertical angles must ascend within \[0, 180\]"),
    "descending_horizontal": (ies_text([0, 90], [0, 90, 45], [[1, 1], [1, 1], [1, 1]]), r"horizontal angles must ascend"),
    "horizontal_not_from_0": (ies_text([0, 90], [10, 90], [[1, 1], [1, 1]]), r"horizontal angles must start at 0"),
    "zero_multiplier": (_replace_numbers(_good(), "1 -1 1 3", "1 -1 0 3"), r"candela multiplier must be > 0"),
    "candela_overflow": (_replace_numbers(_good(), "100 50 0", "100 1e39 0"), r"candela value times the multiplier is 1e\+39, above 1e30"),
    "multiplied_overflow": (_replace_numbers(_replace_numbers(_good(), "1 -1 1 3", "1 -1 1e20 3"), "100 50 0", "100 1e20 0"),
                            r"candela value times the multiplier is 1e\+40, above 1e30"),
    "fractional_count_shown_short": (_replace_numbers(_good(), "1 -1 1 3 1 1", "1 -1 1 2.5 1 1"),
                                     r"must be an integer in \[\d+, \d+\], got 2\.5$"),
    "truncated_header": ("IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3\n", r"ends before"),
}


def _light_for(path):
    return {"type": "goniometric", "position": [0, 2, 0], "file": str(path)}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_ies_files(case, tmp_path):
    text, problem = MALFORMED[case]
    path = tmp_path / f"{case}.ies"
    path.write_text(text)
    with pytest.raises(ValueError) as e:
        lumen_cpp.render(scene(CAMS["above"], [_light_for(path)], w=8, h=8))
    msg = str(e.value)
    assert str(path) in msg, f"the message must name the file: {msg}"
    assert "lights[0].file" in msg, msg
    assert re.search(problem, msg), f"{case}: {msg}"


def test_line_numbers_in_ies_errors(tmp_path):
    text = _replace_numbers(_good(), "100 50 0", "100 -50 0")
    path = tmp_path / "neg.ies"
    path.write_text(text)
    line = 1 + text.split("\r\n").index("100 -50 0")
    with pytest.raises(ValueError, match=rf"line {line}: a candela value is negative"):
        lumen_cpp.render(scene(CAMS["above"], [_light_for(path)], w=8, h=8))


def test_ies_last_horizontal_angle_must_be_a_symmetry(tmp_path):
    """LM-63: the last horizontal angle is 0, 90, 180 or more than 180 (up to 360); any other value
    is invalid (a table ending at 120° says nothing about the rest of the circle)."""
    path = tmp_path / "h120.ies"
    path.write_text(ies_text([0, 90], [0, 60, 120], [[1, 1], [2, 2], [3, 3]]))
    with pytest.raises(ValueError, match=r"horizontal angle"):
        lumen_cpp.render(scene(CAMS["above"], [_light_for(path)], w=8, h=8))


def test_tilt_include_is_skipped(tmp_path):
    """TILT=INCLUDE: the tilt block (geometry, count, angles, factors) precedes the photometry."""
    text = ies_text(**GOOD, tilt="TILT=INCLUDE")
    text = text.replace("TILT=INCLUDE\r\n", "TILT=INCLUDE\r\n1\r\n3\r\n0 45 90\r\n1 0.9 0.8\r\n")
    (tmp_path / "inc.ies").write_text(text)
    (tmp_path / "none.ies").write_text(_good())
    cam = CAMS["above"]
    a = lumen_cpp.render(scene(cam, [_light_for(tmp_path / "inc.ies")], w=32, h=24))
    b = lumen_cpp.render(scene(cam, [_light_for(tmp_path / "none.ies")], w=32, h=24))
    assert np.array_equal(a, b) and a.max() > 0


def test_missing_ies_file(tmp_path):
    path = tmp_path / "nowhere" / "x.ies"
    with pytest.raises(ValueError) as e:
        lumen_cpp.render(scene(CAMS["above"], [_light_for(path)], w=8, h=8))
    msg = str(e.value)
    assert str(path) in msg and "lights[0].file" in msg and "cannot open" in msg, msg
    with pytest.raises(ValueError, match=r"lights\[0\]\.file"):
        lumen_cpp.render(scene(CAMS["above"], [{"type": "goniometric", "position": [0, 2, 0]}], w=8, h=8))


def test_bad_goniometric_fields(tmp_path):
    path = tmp_path / "ok.ies"
    path.write_text(_good())
    cases = [({"horizontal_zero": [0, -2, 0]}, r"lights\[0\]\.horizontal_zero.*parallel"),
             ({"direction": [0, 0, 0]}, r"lights\[0\]\.direction"),
             ({"scale": -1}, r"lights\[0\]\.scale"),
             ({"colour": [1, -1, 1]}, r"lights\[0\]\.colour\[1\]")]
    for change, pattern in cases:
        light = dict(_light_for(path), **change)
        with pytest.raises(ValueError, match=pattern):
            lumen_cpp.render(scene(CAMS["above"], [light], w=8, h=8))



@pytest.mark.parametrize("vertical, candela, multiplier, says", [
    ([0, 90], [[1e-30, 1e-30]], 1e-30, "0 cd in every direction"),  # (underflows float)
    ([0, 90], [[0, 0]], 1.0, "0 cd in every direction"),
    ([0], [[100]], 1.0, "one vertical angle (0°)"),
], ids=["underflow", "zeros", "one angle"])
def test_a_profile_that_lights_nothing_is_said_at_load(tmp_path, vertical, candela, multiplier, says):
    path = tmp_path / "dark.ies"
    path.write_text(ies_text(vertical, [0], candela, multiplier=multiplier))
    with pytest.warns(UserWarning, match=re.escape(says)):
        lumen_cpp.load_scene(scene(CAMS["above"], [{"type": "goniometric", "position": [0, 1.5, 0], "file": str(path)}]))

"""python -m lumen_cpp plot-brdf: polar plots of BRDF lobes in the plane of incidence.

    python -m lumen_cpp plot-brdf MATERIAL.json -o lobes.png [--angles 0,30,60,80]
                                  [--channel luminance|r|g|b] [--log] [--cosine]
                                  [--shared-scale | --rmax R] [--columns C]

MATERIAL.json holds one material ({"model": ...}), a dict of name -> material (like a scene's
"materials"), or a whole scene (its "materials" are used, and its "render.spectral"). Every
material gets one polar panel: the BRDF f(wi, wo) [1/sr] of lumen_cpp.brdf, with wo sweeping
the plane of incidence from -90° to +90° (0° is the normal), one curve per incidence angle θi.
The light comes from the left (at -θi), so the mirror direction is at +θi on the right.

The frame of the plot: the normal is +z and the plane of incidence is xz. An anisotropic
material ("ward") has its tangent X along x, so "alpha_x" is the width of the lobe in the plane
shown, unless the material gives "tangent", which is then read in this frame.

  --channel  luminance (Y of linear sRGB, 0.2126 R + 0.7152 G + 0.0722 B, the default), r, g, b
  --cosine   plot f·cos θi, the reflected radiance per unit of irradiance at normal incidence
  --log      radial axis in decades, from the largest value down --decades decades
  --shared-scale / --rmax R   one radial scale for every panel (the largest, or R)

Needs matplotlib (pip install matplotlib, or the "charts" extra); it draws headless (Agg).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from typing import Any, Mapping, Sequence

import numpy as np

from ._matplotlib import pyplot

DEFAULT_ANGLES = (0.0, 30.0, 60.0, 80.0)
CHANNELS = ("luminance", "r", "g", "b")
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])  # Y of linear sRGB (IEC 61966-2-1)
SAMPLES = 721  # wo every 0.25°
RIM = 1.06  # the radial axis ends this much beyond the scale

# A minimal scene around the materials, so that the scene loader checks them (messages with JSON
# paths, warnings for unknown keys) exactly as it does in a render.
_PROBE_SCENE = {"camera": {"eye": [0, 0, 1], "target": [0, 0, 0]}, "objects": [], "ambient": 1.0}


# ---------------------------------------------------------------------------------------------
# Input


def _read_json(path: str) -> Any:
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ValueError(f"cannot read {path}: {e.strerror or e}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not valid JSON: {e}") from None


def materials_from_document(doc: Any, source: str) -> tuple[dict[str, dict], str]:
    """The materials of a parsed MATERIAL.json, in file order, and the input's shape:
    "material" (one material, named after the file), "scene" (its "materials"), or "materials"
    (a dict name -> material).

    doc: the parsed JSON.
    source: the file's path, for the messages and a single material's name.
    """
    if not isinstance(doc, dict):
        raise ValueError(f"{source}: expected a JSON object (a material, a dict of materials or a scene)")
    if "model" in doc:
        return {os.path.splitext(os.path.basename(source))[0] or "material": doc}, "material"
    if "materials" in doc:
        mats, shape = doc["materials"], "scene"
        if not isinstance(mats, dict):
            raise ValueError(f"{source}: materials: expected an object (name -> material)")
    else:
        mats, shape = doc, "materials"
    if not mats:
        raise ValueError(f"{source}: no materials to plot")
    for name, m in mats.items():
        where = f"materials.{name}" if shape == "scene" else name
        if not isinstance(m, dict):
            raise ValueError(f"{source}: {where}: expected a material object, got {type(m).__name__}")
        if "model" not in m:
            raise ValueError(f"{source}: {where}.model: missing (a required key)")
    return dict(mats), shape


def check_material(name: str, material: Mapping[str, Any], source: str, shape: str) -> list[str]:
    """Validate one material with the scene loader; returns its warnings, raises ValueError.
    Messages name the material as the input does (the file itself for a single material).

    name: the material's name.
    material: the material dict ({"model": ...}).
    source: the file's path, for the messages.
    shape: the input's shape, as materials_from_document() gives it.
    """
    import lumen_cpp

    prefix = {"material": source, "scene": f"{source}: materials.{name}"}.get(shape, f"{source}: {name}")

    def rename(message: str) -> str:
        head = f"<dict>: materials.{name}"
        if not message.startswith(head):
            return message
        rest = message[len(head):]
        if shape == "material" and rest.startswith("."):
            return f"{prefix}: {rest[1:]}"
        return prefix + rest

    scene = dict(_PROBE_SCENE, materials={name: dict(material)})
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = lumen_cpp.load_scene(scene)
    except ValueError as e:
        raise ValueError(rename(str(e))) from None
    return [rename(w) for w in loaded.warnings]


def load_materials(path: str) -> tuple[dict[str, dict], list[str], int]:
    """Read MATERIAL.json: (materials, warnings, spectral bins). Raises ValueError.

    path: a material, a dict of materials, or a scene (JSON).
    """
    doc = _read_json(path)
    materials, shape = materials_from_document(doc, path)
    found: list[str] = []
    for name, m in materials.items():
        found += check_material(name, m, path, shape)
    spectral = doc.get("render", {}).get("spectral", 0) if shape == "scene" and isinstance(doc.get("render"), dict) else 0
    if isinstance(spectral, bool) or not isinstance(spectral, (int, float)) or spectral != int(spectral) or spectral < 0:
        raise ValueError(f"{path}: render.spectral: expected an integer ≥ 0, got {spectral!r}")
    return materials, found, int(spectral)


def parse_angles(text: str) -> list[float]:
    """"0,30,60,80" -> [0.0, 30.0, 60.0, 80.0]; each in [0, 90] degrees.

    text: the --angles argument: incidence angles in degrees, comma-separated.
    """
    try:
        angles = [float(a) for a in text.split(",") if a.strip()]
    except ValueError:
        raise ValueError(f"--angles: expected comma-separated degrees such as 0,30,60,80, got {text!r}") from None
    if not angles:
        raise ValueError("--angles: no angle given")
    for a in angles:
        if not (0.0 <= a <= 90.0):
            raise ValueError(f"--angles: an incidence angle must be in [0, 90] degrees, got {a:g}")
    return angles


# ---------------------------------------------------------------------------------------------
# Evaluation


def plane_direction(theta_deg: np.ndarray | float) -> np.ndarray:
    """Unit directions in the xz plane at angle θ from the normal +z, positive toward +x: (N, 3).

    theta_deg: the angles θ in degrees, one or an array.
    """
    t = np.radians(np.atleast_1d(np.asarray(theta_deg, dtype=np.float64)))
    return np.stack([np.sin(t), np.zeros_like(t), np.cos(t)], axis=-1)


def lobe(material: Mapping[str, Any], theta_i_deg: float, theta_o_deg: np.ndarray, channel: str = "luminance",
         cosine: bool = False, spectral: int = 0) -> np.ndarray:
    """f(wi, wo) [1/sr] (times cos θi with `cosine`) of one channel, for the light at -θi and
    wo at each of theta_o_deg, in the plane of incidence.

    material: the material dict ({"model": ...}).
    theta_i_deg: the incidence angle θi in degrees from the normal.
    theta_o_deg: the angles of wo in degrees, -90..90 (positive on the mirror's side).
    channel: "luminance" (Y of linear sRGB), "r", "g" or "b".
    cosine: multiply by cos θi: the reflected radiance per unit of irradiance at normal incidence.
    spectral: wavelength bins (0: RGB, except the materials that need wavelengths).
    """
    import lumen_cpp

    if channel not in CHANNELS:
        raise ValueError(f"channel must be one of {', '.join(CHANNELS)}, got {channel!r}")
    wo = plane_direction(theta_o_deg)
    wi = plane_direction(-theta_i_deg)
    n = np.array([0.0, 0.0, 1.0])
    # lumen_cpp.brdf takes the tangent as an argument (it does not read the material's own
    # "tangent"), so pass it: the material's, read in the plot's frame, else x.
    tangent = material.get("tangent", [1.0, 0.0, 0.0]) if material.get("model") == "ward" else None
    f = lumen_cpp.brdf(dict(material), wi, wo, n, tangent=tangent, spectral=spectral).astype(np.float64)
    value = f @ LUMINANCE if channel == "luminance" else f[:, "rgb".index(channel)]
    if cosine:
        value = value * math.cos(math.radians(theta_i_deg))
    return value


def lobes(material: Mapping[str, Any], angles: Sequence[float], channel: str = "luminance", cosine: bool = False,
          spectral: int = 0, samples: int = SAMPLES) -> tuple[np.ndarray, list[np.ndarray]]:
    """θo (degrees, -90..90) and one lobe per incidence angle.

    material, channel, cosine, spectral: as for lobe().
    angles: the incidence angles θi in degrees.
    samples: the number of θo, evenly spaced from -90° to 90°.
    """
    theta_o = np.linspace(-90.0, 90.0, samples)
    return theta_o, [lobe(material, a, theta_o, channel, cosine, spectral) for a in angles]


def panel_peak(theta_o: np.ndarray, curves: Sequence[np.ndarray]) -> float:
    """The largest value off exact grazing (|θo| < 90°): at θo = ±90° a model may only have the
    value of a clamp (Ward's floor on sqrt((N·L)(N·V)), about 1e4/(4π·αx·αy)), which would
    flatten every other curve. Values there are drawn, clipped to the scale.

    theta_o: the angles θo of the curves, in degrees.
    curves: the lobes of one panel, [1/sr].
    """
    inside = np.abs(theta_o) < 90.0 - 1e-9
    peak = max(float(np.max(v[inside])) for v in curves)
    return peak if peak > 0.0 and math.isfinite(peak) else 1.0


def log_radius(values: np.ndarray, top: float, decades: float) -> np.ndarray:
    """Radius of a log plot: decades above top·10^-decades, 0 below it.

    values: the values plotted [1/sr].
    top: the value at the rim.
    decades: how many decades the radius spans.
    """
    floor = top * 10.0 ** (-decades)
    return np.log10(np.maximum(values, floor) / floor)


# ---------------------------------------------------------------------------------------------
# Titles


def _num(x: Any) -> str:
    if isinstance(x, (list, tuple)):
        if len(set(map(float, x))) == 1:
            return _num(x[0])
        return "[" + ", ".join(_num(v) for v in x) + "]"
    if isinstance(x, dict) and "cauchy" in x:
        a, b = x["cauchy"]
        return f"{_num(a)} + {_num(b)}/λ²"
    return f"{float(x):.4g}"


def _fresnel_label(m: Mapping[str, Any]) -> str:
    conductor = "metal" in m or "eta" in m or "k" in m
    kind = m.get("fresnel", "conductor" if conductor else "exact")
    if conductor:
        what = m["metal"] if "metal" in m else f"η={_num(m.get('eta', 1))} k={_num(m.get('k', 0))}"
        return f"{'Schlick' if kind == 'schlick' else 'conductor'} {what}"
    return f"{'Schlick' if kind == 'schlick' else 'exact'} η={_num(m.get('ior', 1.5))}"


def describe(material: Mapping[str, Any]) -> str:
    """The model and its key parameters, with the loader's defaults filled in (a panel's title).

    material: the material dict ({"model": ...}).
    """
    m = material
    model = m.get("model", "?")
    if model == "lambert":
        return f"lambert  kd={_num(m.get('kd', 0.8))}"
    if model in ("phong", "blinn_phong"):
        return f"{model}  n={_num(m.get('n', 32))}\nkd={_num(m.get('kd', 0.8))}  ks={_num(m.get('ks', 0))}"
    if model == "microfacet":
        dist = {"ggx": "GGX", "beckmann": "Beckmann", "blinn": "Blinn"}.get(m.get("distribution", "ggx"), "?")
        line1 = f"microfacet {dist}  α={_num(m.get('roughness', 0.3))}  {m.get('form', 'normalized')}"
        line2 = f"{m.get('geometry', 'smith')}, {_fresnel_label(m)}"
        if "kd" in m:
            line2 += f", kd={_num(m['kd'])}"
        return line1 + "\n" + line2
    if model == "ward":
        return (f"ward  αx={_num(m.get('alpha_x', 0.2))}  αy={_num(m.get('alpha_y', 0.2))}\n"
                f"kd={_num(m.get('kd', 0.5))}  ks={_num(m.get('ks', 0.2))}")
    return str(model)


# ---------------------------------------------------------------------------------------------
# Drawing


def _require_matplotlib():
    return pyplot("plot-brdf")


def grid_shape(count: int, columns: int | None = None) -> tuple[int, int]:
    """(rows, columns) for `count` panels: side by side up to 4, then a grid.

    count: the number of panels.
    columns: panels per row (default: up to 4).
    """
    cols = max(1, min(count, columns or 4))
    return math.ceil(count / cols), cols


def _style_axes(ax, rmax: float, log: bool, decades: float, top: float) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # positive θo to the right, toward the mirror direction
    ax.set_thetamin(-90)
    ax.set_thetamax(90)
    ax.set_thetagrids(range(-90, 91, 30))
    ax.set_rlim(0.0, rmax)
    ax.tick_params(labelsize=7, pad=1)
    ax.yaxis.set_major_locator(MaxNLocator(4))
    if log:
        ticks = list(range(0, int(math.floor(decades)) + 1))
        ax.set_rticks(ticks)
        ax.set_yticklabels([""] + [f"{top * 10.0 ** (t - decades):.2g}" for t in ticks[1:]])


def plot_lobes(materials: Mapping[str, Mapping[str, Any]], output: str | os.PathLike,
               angles: Sequence[float] = DEFAULT_ANGLES, channel: str = "luminance", log: bool = False,
               cosine: bool = False, shared_scale: bool = False, rmax: float | None = None, decades: float = 3.0,
               columns: int | None = None, spectral: int = 0, dpi: int = 120) -> str:
    """Draw one polar panel per material and save the figure to `output`. Returns the path written.

    materials: name -> material dict, one panel each.
    output: the figure, in any format matplotlib writes (by its extension).
    angles: the incidence angles θi in degrees, one curve each.
    channel, cosine, spectral: as for lobe().
    log: a logarithmic radial axis, `decades` decades down from the panel's largest value.
    decades: with log, how many decades the radius spans.
    shared_scale: one radial scale for every panel, the largest panel's.
    rmax: this radial scale for every panel [1/sr]; values above it are clipped.
    columns: panels per row (default: up to 4).
    dpi: the resolution of a raster format, in dots per inch.
    """
    plt = _require_matplotlib()
    if rmax is not None and not (rmax > 0.0 and math.isfinite(rmax)):
        raise ValueError(f"--rmax must be a finite number > 0, got {rmax}")
    if not (decades > 0.0):
        raise ValueError(f"--decades must be > 0, got {decades}")
    if columns is not None and columns < 1:
        raise ValueError(f"--columns must be ≥ 1, got {columns}")
    data = {name: lobes(m, angles, channel, cosine, spectral) for name, m in materials.items()}
    peaks = {name: panel_peak(theta_o, curves) for name, (theta_o, curves) in data.items()}
    common = rmax if rmax is not None else (max(peaks.values()) if shared_scale else None)
    rows, cols = grid_shape(len(materials), columns)
    fig, axes = plt.subplots(rows, cols, subplot_kw={"projection": "polar"}, figsize=(max(3.6 * cols, 1.3 * len(angles) + 0.5), 2.3 * rows + 0.6),
                             squeeze=False, layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (name, (theta_o, curves)) in zip(axes.flat, data.items()):
        top = common if common is not None else peaks[name]
        for k, (a, v) in enumerate(zip(angles, curves)):
            colour = colours[k % len(colours)]
            edge = decades if log else top
            r = log_radius(v, top, decades) if log else v
            # Clipped a little beyond the scale, so that a curve at the peak (Lambert's circle)
            # shows inside the frame, and one above it (--rmax, grazing) runs along its edge.
            r = np.minimum(r, edge * RIM)
            ax.plot(np.radians(theta_o), r, color=colour, lw=1.4, label=f"θi = {a:g}°")
            ax.plot([math.radians(-a)] * 2, [0, edge], color=colour, lw=0.8, ls=":")
        _style_axes(ax, (decades if log else top) * RIM, log, decades, top)
        ax.set_title(f"{name}\n{describe(materials[name])}", fontsize=8, pad=4)
    for ax in axes.flat[len(materials):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(angles), fontsize=8, frameon=False)
    quantity = "f·cos θi [1/sr]" if cosine else "BRDF f [1/sr]"
    fig.suptitle(f"{quantity}, {channel}{', log' if log else ''}\nplane of incidence: light at −θi (dotted), "
                 f"mirror at +θi", fontsize=9)
    fig.savefig(os.fspath(output), dpi=dpi)
    plt.close(fig)
    return os.fspath(output)


# ---------------------------------------------------------------------------------------------
# Command line


def check_output(path: str) -> None:
    """Fail before any work when the output cannot be written: no folder, or a format that
    matplotlib does not write (ValueError).

    path: the figure to write.
    """
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: no folder {folder}")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    plt = _require_matplotlib()
    known = plt.figure().canvas.get_supported_filetypes()
    plt.close("all")
    if ext not in known:
        raise ValueError(f"cannot write {path}: unknown image format {ext!r} (known: {', '.join(sorted(known))})")


def run(args: argparse.Namespace) -> int:
    """The subcommand: read the materials and draw their lobes; returns the exit status.

    args: the parsed command line (add_parser's options).
    """
    _require_matplotlib()  # first, so that a missing matplotlib is the message
    check_output(args.output)
    angles = parse_angles(args.angles)
    materials, found, spectral = load_materials(args.material)
    for w in found:
        print(f"lumen: warning: {w}", file=sys.stderr)
    plot_lobes(materials, args.output, angles=angles, channel=args.channel, log=args.log, cosine=args.cosine,
               shared_scale=args.shared_scale, rmax=args.rmax, decades=args.decades, columns=args.columns,
               spectral=spectral)
    return 0


def add_parser(sub) -> None:
    """Add the plot-brdf subcommand.

    sub: the subparsers of python -m lumen_cpp (argparse's add_subparsers()).
    """
    p = sub.add_parser("plot-brdf", help="polar plots of BRDF lobes (matplotlib)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("material", metavar="MATERIAL.json", help="a material, a dict of materials, or a scene")
    p.add_argument("-o", "--output", required=True, help="image to write (.png, .svg, .pdf)")
    p.add_argument("--angles", default=",".join(f"{a:g}" for a in DEFAULT_ANGLES),
                   help="incidence angles θi in degrees, comma-separated (default 0,30,60,80)")
    p.add_argument("--channel", choices=CHANNELS, default="luminance")
    p.add_argument("--log", action="store_true", help="logarithmic radial axis")
    p.add_argument("--decades", type=float, default=3.0, help="with --log: decades shown (default 3)")
    p.add_argument("--cosine", action="store_true", help="plot f·cos θi instead of f")
    scale = p.add_mutually_exclusive_group()
    scale.add_argument("--shared-scale", action="store_true", help="one radial scale for all panels")
    scale.add_argument("--rmax", type=float, help="this radial scale for all panels (values above are clipped)")
    p.add_argument("--columns", type=int, help="panels per row (default up to 4)")
    p.set_defaults(run=run)


if __name__ == "__main__":  # the same as python -m lumen_cpp plot-brdf ...
    from lumen_cpp.__main__ import main

    sys.exit(main(["plot-brdf"] + sys.argv[1:]))

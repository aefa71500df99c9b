"""python -m lumen_cpp chart: speed against accuracy. Renders every combination of some render
settings ("knobs"), times each, measures its error against a converged render of the same
scene, and plots error against time on log-log axes with the Pareto front.

    python -m lumen_cpp chart SCENE.json --knob area_samples=1,2,4,8,16,64,256 --knob spp=1,4,16
                              -o chart.png [--csv chart.csv] [--repeats 3] [--repeat-seconds 5]
                              [--reference area_samples=1024,spp=64] [--width W --height H]
                              [--threads N]

Knobs are overrides of lumen_cpp.render() (area_samples, spp, shading, shadows, spectral, seed,
threads, ray_packets) or scene knobs, which edit the scene before it is loaded (fresnel,
geometry, area_method, tessellation_px: scene_knobs.py); their values are read as integers where
they look like integers, else as numbers, true/false, or strings ("--knob
shading=flat,gouraud,phong", "--knob fresnel=exact,schlick"). Every combination
(the cartesian product; the chart's lines run along the first knob) is rendered at the same
resolution, --width x --height (default: the scene's).

Time: the renderer's own "ms_total" (lumen_cpp.render(report=True)), the median of --repeats
renders; a setting stops repeating once its renders add up to --repeat-seconds (always at least
one render), since a long render varies by far less than the spacing of a log axis. The wall
time around render() is kept too (CSV column wall_ms_median).

Error: the relative RMSE against the reference render,
    rel_rmse = sqrt(mean((img - ref)²)) / sqrt(mean(ref²)),
means over every pixel and every channel of the linear float images (before any sRGB encoding
or 8-bit quantisation). The reference is one render, with the scene's own seed, that differs
from the grid only in the knobs, set beyond every charted value: spp 64 (or 4x the largest, if
more), area_samples so that a pixel gets 4x the light points (spp x area_samples) of the best
setting and at least the largest value, spectral 4x the largest, shading phong, shadows on, Fresnel exact, geometry Smith, area lights
by the closed form, tessellation_px a quarter of the finest (default_reference()); or what
--reference says. Its settings and its time are printed on the
chart. Settings equal to the reference's give an error of exactly 0 (the renderer is
deterministic); such points are drawn on the bottom edge. The reference's own error adds to
every point's (in quadrature, for noise): a point within a factor of ~2 of the reference's
accuracy needs a longer reference.

Pareto front: the settings that no other setting beats in both time and error (another is
at most as fast and at most as wrong, and better in one of the two).

Writes the chart (PNG, or any format matplotlib writes by extension), the numbers as CSV (next to
the chart with the same stem unless --csv), and prints a table. Needs matplotlib (the "charts"
extra); it draws headless (Agg).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import platform
import re
import statistics
import sys
import time
import warnings
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from . import scene_knobs
from ._matplotlib import pyplot

# render()'s overrides that may be knobs. width and height are not: the error is taken pixel by
# pixel against one reference image, so every setting shares the chart's resolution.
KNOBS = ("area_samples", "spp", "shading", "shadows", "spectral", "seed", "threads", "ray_packets")
RESOLUTION = ("width", "height")

# Loader limits (cpp/lumen/scene_loader.*): the default reference stays inside them.
MAX_AREA_SAMPLES = 65536
MAX_SPP = 1024
MAX_SPECTRAL = 128


def _capped(value: int, cap: int) -> int:
    return int(min(value, cap))


def _largest(name: str, values: Sequence[Any]) -> Any:
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise ValueError(f"knob {name}: values {', '.join(map(_fmt_value, values))} are not all numbers; give "
                         f"the reference with --reference {name}=VALUE")
    return max(values)


# The default reference value of a knob, from the values charted: a setting more accurate than
# any of them. area_samples is set with spp, in default_reference(). Knobs in
# NO_REFERENCE_NEEDED do not change the image; the reference keeps the grid's setting for them.
REFERENCE_RULES: dict[str, Callable[[Sequence[Any]], Any]] = {
    "spp": lambda vs: _capped(max(64, 4 * _largest("spp", vs)), MAX_SPP),
    "spectral": lambda vs: _capped(max(16, 4 * _largest("spectral", vs)), MAX_SPECTRAL),
    "shading": lambda vs: "phong",
    "shadows": lambda vs: True,
    **{name: knob.reference for name, knob in scene_knobs.SCENE_KNOBS.items()},
}
NO_REFERENCE_NEEDED = ("seed", "threads", "ray_packets")
LIGHT_POINTS_BEYOND = 4  # the reference's light points per pixel, over the grid's largest


def default_reference(knobs: Mapping[str, Sequence[Any]], given: Mapping[str, Any] | None = None,
                      scene_spp: int | None = None) -> dict[str, Any]:
    """The reference's settings: `given`, completed for every knob it leaves out. Settings that
    are not knobs stay the grid's (the scene's), so that the error measures the knobs alone.

    spp: 64, or 4x the largest when that is more (at most 1024).
    area_samples: the largest charted value times 4 · (largest spp of the grid) / (the
      reference's spp), and at least the largest value (at most 65536). Each of a pixel's spp
      samples shifts the light's stratified pattern independently, so a pixel averages
      spp x area_samples light points: the reference gets 4x the most that any setting gets.
      (With spp 1,4,16 and area_samples up to 256: spp 64 and area_samples 256.)
    spectral: 4x the largest, at least 16 (at most 128); shading: phong; shadows: on.

    knobs: {name: [values]} of the grid.
    given: the reference settings that are fixed already (--reference), kept as they are.
    scene_spp: the grid's spp (samples per pixel) when spp is not a knob (default: the
      reference's, if given).
    """
    ref = dict(given or {})
    for name, values in knobs.items():
        if name in ref or name in NO_REFERENCE_NEEDED or name == "area_samples":
            continue
        rule = REFERENCE_RULES.get(name)
        if rule is None:
            raise ValueError(f"no default reference for knob {name!r}: give it with --reference {name}=VALUE")
        ref[name] = rule(values)
    if "area_samples" in knobs and "area_samples" not in ref:
        a_max = _largest("area_samples", knobs["area_samples"])
        if a_max <= 0:
            raise ValueError("knob area_samples: no value > 0 (0 keeps each light's own samples); give the "
                             "reference with --reference area_samples=N")
        grid_spp = _largest("spp", knobs["spp"]) if "spp" in knobs else scene_spp
        ref_spp = ref.get("spp", grid_spp)
        if isinstance(grid_spp, int) and isinstance(ref_spp, int) and grid_spp > 0 and ref_spp > 0:
            a = math.ceil(LIGHT_POINTS_BEYOND * a_max * grid_spp / ref_spp)
        else:
            a = LIGHT_POINTS_BEYOND * a_max
        ref["area_samples"] = _capped(max(a, a_max), MAX_AREA_SAMPLES)
    return {**{n: ref[n] for n in knobs if n in ref}, **ref}  # in the knobs' order, then the others


_INT = re.compile(r"[+-]?\d+")


# ---------------------------------------------------------------------------------------------
# Knobs


def parse_value(text: str) -> Any:
    """'4' -> 4, '0.5' -> 0.5, 'true'/'false' -> True/False, anything else the string itself.

    text: one value of a --knob or --reference.
    """
    t = text.strip()
    if _INT.fullmatch(t):
        return int(t)
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    try:
        return float(t)
    except ValueError:
        return t


def check_knob_name(name: str, what: str = "knob") -> None:
    """Raise ValueError unless `name` may be a knob: an override of render() other than the size.

    name: the knob's name (spp, area_samples, ...).
    what: how the message calls it ("knob", "--reference setting").
    """
    if name in RESOLUTION:
        raise ValueError(f"{what} {name!r}: the resolution cannot be a knob (the error is taken pixel by pixel "
                         f"against one reference); use --width/--height")
    if scene_knobs.is_scene_knob(name):
        if not scene_knobs.available(name):
            raise ValueError(f"{what} {name!r}: this build's scene loader does not know "
                             f"render.{scene_knobs.SCENE_KNOBS[name].key}")
        return
    if name not in KNOBS:
        raise ValueError(f"{what} {name!r}: not an override of lumen_cpp.render(); known: {', '.join(KNOBS)}, "
                         f"and the scene knobs {', '.join(scene_knobs.SCENE_KNOBS)}")


def parse_knob(text: str) -> tuple[str, list[Any]]:
    """'area_samples=1,2,4' -> ('area_samples', [1, 2, 4]).

    text: one --knob NAME=V1,V2,...
    """
    name, eq, values = text.partition("=")
    name = name.strip()
    if not eq or not name:
        raise ValueError(f"--knob {text!r}: expected NAME=V1,V2,... (e.g. spp=1,4,16)")
    check_knob_name(name)
    parts = [v.strip() for v in values.split(",")]
    if not values.strip() or any(p == "" for p in parts):
        raise ValueError(f"--knob {text!r}: expected comma-separated values after '{name}='")
    parsed = [parse_value(p) for p in parts]
    if len(set(map(repr, parsed))) != len(parsed):
        raise ValueError(f"--knob {text!r}: a value is given twice")
    return name, parsed


def parse_knobs(texts: Iterable[str]) -> dict[str, list[Any]]:
    """{name: [values]} in the order given; a knob given twice, or none, is a ValueError.

    texts: the --knob NAME=V1,V2,... arguments.
    """
    knobs: dict[str, list[Any]] = {}
    for text in texts:
        name, values = parse_knob(text)
        if name in knobs:
            raise ValueError(f"--knob {name} is given twice; give all its values in one --knob {name}=V1,V2,...")
        knobs[name] = values
    if not knobs:
        raise ValueError("no knobs: give at least one --knob NAME=V1,V2,...")
    return knobs


def parse_settings(text: str) -> dict[str, Any]:
    """'area_samples=1024,spp=64' -> {'area_samples': 1024, 'spp': 64}.

    text: the --reference NAME=VALUE,NAME=VALUE,...
    """
    settings: dict[str, Any] = {}
    for part in text.split(","):
        name, eq, value = part.partition("=")
        name = name.strip()
        if not eq or not name or not value.strip():
            raise ValueError(f"--reference {text!r}: expected NAME=VALUE,NAME=VALUE,... "
                             f"(e.g. area_samples=1024,spp=64)")
        check_knob_name(name, "--reference setting")
        if name in settings:
            raise ValueError(f"--reference {text!r}: {name} is given twice")
        settings[name] = parse_value(value)
    return settings


def combinations(knobs: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """The cartesian product of the knobs' values, the first knob varying fastest.

    knobs: {name: [values]}.
    """
    names = list(knobs)
    out = []
    for combo in itertools.product(*(knobs[n] for n in reversed(names))):
        out.append(dict(zip(reversed(names), combo)))
    return [{n: c[n] for n in names} for c in out]


def format_settings(settings: Mapping[str, Any]) -> str:
    """'spp=4, shadows=true' for the settings {"spp": 4, "shadows": True}.

    settings: {name: value}.
    """
    return ", ".join(f"{k}={_fmt_value(v)}" for k, v in settings.items())


def _fmt_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


# ---------------------------------------------------------------------------------------------
# Measuring


def relative_rmse(image: np.ndarray, reference: np.ndarray) -> float:
    """sqrt(mean((image - reference)²)) / sqrt(mean(reference²)), over all pixels and channels.

    image, reference: linear images of the same shape, (H, W, 3).
    """
    img = np.asarray(image, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if img.shape != ref.shape:
        raise ValueError(f"image shape {img.shape} differs from the reference's {ref.shape}")
    norm = math.sqrt(float(np.mean(ref * ref)))
    if not (norm > 0.0):
        raise ValueError("the reference image is black: a relative error is undefined")
    return math.sqrt(float(np.mean((img - ref) ** 2))) / norm


def pareto_flags(points: Sequence[tuple[float, float]]) -> list[bool]:
    """For (time, error) points: True where no other point is at most as slow and at most as
    wrong, and strictly better in one of the two.

    points: (time in ms, relative RMSE) per setting.
    """
    flags = []
    for i, (t, e) in enumerate(points):
        dominated = any((t2 <= t and e2 <= e) and (t2 < t or e2 < e)
                        for j, (t2, e2) in enumerate(points) if j != i)
        flags.append(not dominated)
    return flags


class ChartResult(list):
    """run_chart()'s rows (a list of dicts), with what the chart also prints: the reference's
    settings (`reference`) and time (`reference_ms`), the resolution, the threads used and the
    scene's name."""

    reference: dict[str, Any]
    reference_ms: float
    reference_image: np.ndarray
    width: int
    height: int
    threads: int
    scene_name: str
    knobs: dict[str, list[Any]]
    repeats: int


def _load(scene: Any, base_dir: str | os.PathLike | None = None):
    import lumen_cpp

    if isinstance(scene, lumen_cpp.Scene):
        return scene
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the caller reports them (scene.warnings)
        if isinstance(scene, Mapping):
            return lumen_cpp.load_scene(scene, base_dir=base_dir)
        return lumen_cpp.load_scene(scene)


def _scene_name(scene: Any, loaded) -> str:
    if isinstance(scene, (str, os.PathLike)):
        return os.path.basename(os.fspath(scene))
    src = getattr(loaded, "source", "") or ""
    return os.path.basename(src) if src and not src.startswith("<") else "scene"


class SceneVariants:
    """The chart's scene, loaded once for each combination of scene-knob values
    (scene_knobs.py) that it is rendered with. Scene knobs need the scene's document: a file
    or a Scene loaded from one (its relative paths resolve against its folder), or a dict
    (against base_dir, default the current folder), not a Scene loaded from a dict.

    scene: the chart's scene (a path, a dict, or a Scene loaded from a file).
    base_dir: the folder a dict's relative paths resolve against.
    """

    def __init__(self, scene: Any, base_dir: str | os.PathLike | None = None):
        self.source = scene
        self.base = _load(scene, base_dir)
        self._doc: dict | None = None
        self._base_dir = base_dir
        self._loaded: dict[str, Any] = {}

    def document(self) -> dict:
        if self._doc is None:
            import lumen_cpp

            path = self.source
            if isinstance(path, lumen_cpp.Scene):  # one loaded from a file names it
                if path.source.startswith("<"):
                    raise ValueError("scene knobs edit the scene before it is loaded: give the scene as a file or "
                                     "a dict, not a Scene loaded from a dict")
                path = path.source
            if isinstance(path, Mapping):
                self._doc = dict(path)
            else:
                with open(os.fspath(path), encoding="utf-8") as f:
                    self._doc = json.load(f)
                self._base_dir = os.path.dirname(os.path.abspath(os.fspath(path)))
        return self._doc

    def get(self, settings: Mapping[str, Any]):
        """The Scene for these settings (only their scene knobs matter)."""
        edits, _ = scene_knobs.split(settings)
        if not edits:
            return self.base
        key = repr(sorted(edits.items()))
        if key not in self._loaded:
            doc = self.document()
            if not scene_knobs.exercised(doc, edits):
                unused = [n for n in edits if not scene_knobs.exercised(doc, [n])]
                raise ValueError(f"changes nothing in this scene (it sets "
                                 f"{scene_knobs.SCENE_KNOBS[unused[0]].edits})")
            self._loaded[key] = _load(scene_knobs.apply(doc, edits), self._base_dir)
        return self._loaded[key]


def check_settings(scene, settings: Iterable[tuple[str, Any]], fixed: Mapping[str, Any], what: str = "knob") -> None:
    """Each (name, value), rendered once at 1x1 pixel: a bad value fails here, with the
    renderer's (or the loader's) message, before any long render.

    scene: a Scene, or the SceneVariants of a chart with scene knobs.
    settings: (knob name, value) pairs to try, one at a time.
    fixed: the overrides every render of the chart has (its width and height are replaced by 1).
    what: how the message calls a setting ("knob", "reference setting").
    """
    import lumen_cpp

    for name, value in settings:
        try:
            one = scene.get({name: value}) if isinstance(scene, SceneVariants) else scene
            overrides = {} if scene_knobs.is_scene_knob(name) else {name: value}
            lumen_cpp.render(one, **{**fixed, **overrides, "width": 1, "height": 1})
        except (ValueError, TypeError) as e:
            raise ValueError(f"{what} {name}={_fmt_value(value)}: {e}") from None


def run_chart(scene: Any, knobs: Mapping[str, Sequence[Any]], reference: Mapping[str, Any] | None = None,
              repeats: int = 3, width: int | None = None, height: int | None = None, threads: int | None = None,
              repeat_seconds: float = 5.0, reference_image: np.ndarray | None = None,
              log: Callable[[str], Any] | None = None, base_dir: str | os.PathLike | None = None) -> ChartResult:
    """Render every combination of `knobs` ({name: [values]}: render() overrides or scene knobs),
    time it and measure its error against the reference render.

    scene: a Scene, or anything lumen_cpp.load_scene takes.
    knobs: {name: [values]}, render() overrides other than width and height.
    reference: the reference's settings; knobs it leaves out get their default (default_reference).
    repeats: renders per setting, of which the median ms_total is kept.
    repeat_seconds: a setting stops repeating once its renders add up to this many seconds (0:
      always `repeats`).
    width, height: the resolution of every render in pixels (default: the scene's).
    threads: render threads (default: the scene's; 0: all cores), unless a knob.
    reference_image: an already rendered reference (same resolution) to reuse, e.g. across the
      charts of one scene; `reference` then only labels it.
    log: called with a line of progress per render (e.g. print to stderr).
    base_dir: where a dict scene's relative paths resolve, with scene knobs (default: the
      current folder).
    Returns a ChartResult: one dict per combination, in combinations() order, with the knobs'
    values, "ms_median", "ms_min" (ms_total of the report), "wall_ms_median", "renders",
    "rel_rmse" and "on_pareto".
    """
    import lumen_cpp

    if repeats < 1:
        raise ValueError(f"--repeats must be ≥ 1, got {repeats}")
    if not (repeat_seconds >= 0.0):
        raise ValueError(f"--repeat-seconds must be ≥ 0, got {repeat_seconds}")
    knobs = {name: list(values) for name, values in knobs.items()}
    if not knobs:
        raise ValueError("no knobs to chart")
    for name, values in knobs.items():
        check_knob_name(name)
        if not values:
            raise ValueError(f"knob {name}: no values")
    for name in reference or {}:
        check_knob_name(name, "reference setting")
    variants = SceneVariants(scene, base_dir)
    loaded = variants.base
    w = int(width if width is not None else loaded.width)
    h = int(height if height is not None else loaded.height)
    fixed: dict[str, Any] = {"width": w, "height": h}
    if threads is not None:
        fixed["threads"] = threads
    say = log or (lambda line: None)
    if loaded is not scene:  # loaded here: its warnings are the log's (a Scene passed in was the caller's)
        for warning in loaded.warnings:
            say(f"warning: {warning}")
    check_settings(variants, [(n, v) for n, vs in knobs.items() for v in vs], fixed)
    ref_settings = default_reference(knobs, reference, scene_spp=loaded.spp)
    check_settings(variants, ref_settings.items(), fixed, "reference setting")

    if reference_image is None:
        say(f"reference: {format_settings(ref_settings)} at {w}x{h} ...")
        t0 = time.perf_counter()
        ref, ref_report = lumen_cpp.render(variants.get(ref_settings), report=True,
                                           **{**fixed, **scene_knobs.split(ref_settings)[1]})
        ref_ms = float(ref_report["ms_total"])
        say(f"reference: {ref_ms / 1e3:.1f} s (wall {time.perf_counter() - t0:.1f} s)")
    else:
        ref = np.asarray(reference_image)
        if ref.shape != (h, w, 3):
            raise ValueError(f"reference_image has shape {ref.shape}, the chart renders {(h, w, 3)}")
        ref_ms = float("nan")
        lumen_cpp.render(loaded, **{**fixed, "width": 1, "height": 1})  # warm-up

    combos = combinations(knobs)
    rows = ChartResult()
    used_threads = 0
    for i, combo in enumerate(combos, 1):
        combo_scene = variants.get(combo)
        settings = {**fixed, **scene_knobs.split(combo)[1]}
        ms, wall = [], []
        image = None
        while len(ms) < repeats:
            t0 = time.perf_counter()
            img, report = lumen_cpp.render(combo_scene, report=True, **settings)
            wall.append((time.perf_counter() - t0) * 1e3)
            ms.append(float(report["ms_total"]))
            used_threads = int(report.get("threads", used_threads))
            if image is None:
                image = img
            if repeat_seconds and sum(wall) >= repeat_seconds * 1e3:
                break
        err = relative_rmse(image, ref)
        del image
        row = dict(combo)
        row.update(ms_median=statistics.median(ms), ms_min=min(ms), wall_ms_median=statistics.median(wall),
                   renders=len(ms), rel_rmse=err)
        rows.append(row)
        say(f"[{i}/{len(combos)}] {format_settings(combo)}: {row['ms_median']:.1f} ms "
            f"(median of {len(ms)}), rel. RMSE {err:.3g}")
    for row, flag in zip(rows, pareto_flags([(r["ms_median"], r["rel_rmse"]) for r in rows])):
        row["on_pareto"] = flag
    rows.reference = ref_settings
    rows.reference_ms = ref_ms
    rows.reference_image = ref
    rows.width, rows.height = w, h
    rows.threads = used_threads
    rows.scene_name = _scene_name(scene, loaded)
    rows.knobs = knobs
    rows.repeats = repeats
    return rows


# ---------------------------------------------------------------------------------------------
# Output


CSV_COLUMNS = ("ms_median", "ms_min", "rel_rmse", "on_pareto", "wall_ms_median", "renders")


def write_csv(rows: Sequence[Mapping[str, Any]], knobs: Sequence[str], path: str | os.PathLike) -> str:
    """Write the CSV: one row per setting, the knobs, then ms_median, ms_min, rel_rmse, on_pareto
    (0/1), wall_ms_median and renders (times in ms). Returns the path written.

    rows: run_chart()'s rows.
    knobs: the knobs' names, the first columns.
    path: the CSV file.
    """
    with open(os.fspath(path), "w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow([*knobs, *CSV_COLUMNS])
        for r in rows:
            out.writerow([*(_fmt_value(r[k]) for k in knobs), f"{r['ms_median']:.3f}", f"{r['ms_min']:.3f}",
                          f"{r['rel_rmse']:.6g}", int(bool(r["on_pareto"])), f"{r['wall_ms_median']:.3f}",
                          r["renders"]])
    return os.fspath(path)


def format_table(rows: Sequence[Mapping[str, Any]], knobs: Sequence[str]) -> str:
    """The table printed on stdout: the knobs, the times in ms, the error, * on the Pareto front.

    rows: run_chart()'s rows.
    knobs: the knobs' names, the first columns.
    """
    header = [*knobs, "ms median", "ms min", "wall ms", "renders", "rel. RMSE", "Pareto"]
    body = [[*(_fmt_value(r[k]) for k in knobs), f"{r['ms_median']:.1f}", f"{r['ms_min']:.1f}",
             f"{r['wall_ms_median']:.1f}", str(r["renders"]), f"{r['rel_rmse']:.4g}", "*" if r["on_pareto"] else ""]
            for r in rows]
    widths = [max(len(c) for c in col) for col in zip(header, *body)]
    lines = ["  ".join(c.rjust(wd) for c, wd in zip(line, widths)).rstrip() for line in [header, *body]]
    lines.insert(1, "  ".join("-" * wd for wd in widths))
    return "\n".join(lines)


def machine() -> str:
    """'<CPU model>, N cores' (os.cpu_count())."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    model = re.sub(r"\s+", " ", re.sub(r"\((R|TM)\)|CPU|Processor", "", model)).strip()
    return f"{platform.system()} {model}, {os.cpu_count()} cores"


def _require_matplotlib():
    return pyplot("chart")


def _duration(ms: float) -> str:
    if not math.isfinite(ms):
        return "given"
    s = ms / 1e3
    return f"{s:.2f} s" if s < 10 else (f"{s:.0f} s" if s < 120 else f"{s / 60:.1f} min")


def _plain_log_ticks(axis, limits: tuple[float, float]) -> None:
    """Tick labels as plain numbers (0.02, 100) rather than powers of ten; the minor ticks (2, 3,
    5 times a power of ten) labelled too when the axis spans less than about two decades."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = limits
    axis.set_major_locator(LogLocator(base=10.0))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    if lo > 0 and hi / lo < 10 ** 2.2:
        axis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 3.0, 5.0)))
        axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    else:
        axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(range(2, 10))))
        axis.set_minor_formatter(NullFormatter())


def plot_chart(rows: ChartResult, output: str | os.PathLike, title: str | None = None, dpi: int = 130,
               marks: Sequence[tuple[str, float, float]] = (), marks_label: str = "") -> str:
    """Error against time on log-log axes: one line per combination of the other knobs, along the
    first knob (its values written by the points), a marker (and colour) per value of the second
    knob, a line style per value of the third and later; the Pareto front circled and joined.
    Returns the path written.

    rows: run_chart()'s result.
    output: the chart, in any format matplotlib writes (by its extension).
    title: the title (default: the scene, the resolution, the knobs and the machine).
    dpi: the resolution of a raster format, in dots per inch.
    marks: further points (label, ms, rel_rmse), drawn as red stars (e.g. quality: auto's
      choices for several budgets).
    marks_label: their entry in the legend.
    """
    plt = _require_matplotlib()
    from matplotlib.lines import Line2D

    names = list(rows.knobs)
    first, second, rest = names[0], (names[1] if len(names) > 1 else None), names[2:]
    markers = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p"]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles = ["-", "--", ":", "-."]
    second_values = rows.knobs[second] if second else [None]
    rest_combos = combinations({n: rows.knobs[n] for n in rest}) if rest else [{}]

    positive = [r["rel_rmse"] for r in rows if r["rel_rmse"] > 0] + [e for _, _, e in marks if e > 0]
    floor = (min(positive) / 3.0) if positive else 1e-6  # where an error of 0 (= reference) is drawn

    def y_of(r):
        return r["rel_rmse"] if r["rel_rmse"] > 0 else floor

    fig, ax = plt.subplots(figsize=(9.2, 6.2), layout="constrained")
    handles = []
    for si, sv in enumerate(second_values):
        marker, colour = markers[si % len(markers)], colours[si % len(colours)]
        for ri, rc in enumerate(rest_combos):
            line = [r for r in rows if (second is None or r[second] == sv) and all(r[n] == v for n, v in rc.items())]
            if not line:
                continue
            xs, ys = [r["ms_median"] for r in line], [y_of(r) for r in line]
            ax.plot(xs, ys, color=colour, ls=styles[ri % len(styles)], lw=1.3, alpha=0.85, zorder=2)
            for r, x, y in zip(line, xs, ys):
                ax.plot([x], [y], ls="none", marker="v" if r["rel_rmse"] == 0 else marker, ms=6.5, color=colour,
                        mec="white", mew=0.6, zorder=3)
                ax.annotate(_fmt_value(r[first]), (x, y), xytext=(5, 5), textcoords="offset points", fontsize=7,
                            color="0.25", zorder=4)
        label = f"{second} = {_fmt_value(sv)}" if second else f"{first}"
        handles.append(Line2D([], [], color=colour, marker=marker, lw=1.3, label=label))
    for ri, rc in enumerate(rest_combos):
        if rc:
            handles.append(Line2D([], [], color="0.3", ls=styles[ri % len(styles)], lw=1.3, label=format_settings(rc)))
    front = sorted((r for r in rows if r["on_pareto"]), key=lambda r: r["ms_median"])
    if front:
        ax.plot([r["ms_median"] for r in front], [y_of(r) for r in front], color="black", lw=5, alpha=0.15,
                solid_capstyle="round", zorder=1)
        ax.plot([r["ms_median"] for r in front], [y_of(r) for r in front], ls="none", marker="o", ms=13, mfc="none",
                mec="black", mew=1.2, zorder=5)
        handles.append(Line2D([], [], color="black", lw=5, alpha=0.25, marker="o", ms=11, mfc="none", mec="black",
                              label="Pareto front"))
    for label, ms, err in marks:
        y = err if err > 0 else floor
        ax.plot([ms], [y], ls="none", marker="*", ms=14, color="#d62728", mec="white", mew=0.7, zorder=6)
        ax.annotate(label, (ms, y), xytext=(6, -11), textcoords="offset points", fontsize=7, color="#d62728",
                    zorder=6)
    if marks:
        handles.append(Line2D([], [], ls="none", marker="*", ms=11, color="#d62728", label=marks_label or "marks"))
    if any(r["rel_rmse"] == 0 for r in rows):
        handles.append(Line2D([], [], ls="none", marker="v", color="0.4", label="error 0 (the reference's settings)"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="major", color="0.85", lw=0.8)
    ax.grid(True, which="minor", color="0.93", lw=0.5)
    ax.set_axisbelow(True)
    ax.margins(0.08)
    _plain_log_ticks(ax.xaxis, ax.get_xlim())
    _plain_log_ticks(ax.yaxis, ax.get_ylim())
    threads = "" if "threads" in rows.knobs else f", {rows.threads} threads"
    ax.set_xlabel(f"render time [ms]  (ms_total, median of up to {rows.repeats} renders{threads})")
    ax.set_ylabel("relative RMSE against the reference")
    fig.legend(handles=handles, loc="outside right upper", fontsize=8, title=f"points labelled\nwith {first}",
               title_fontsize=8, frameon=False)
    fig.supxlabel(f"reference: {format_settings(rows.reference) or 'the scene as it is'} "
                  f"({_duration(rows.reference_ms)}).\nrel. RMSE = √mean((img − ref)²) / √mean(ref²), "
                  "over all pixels and channels (linear)", fontsize=8, color="0.2")
    if title is None:
        title = (f"Speed against accuracy: {rows.scene_name}, {rows.width}×{rows.height}, "
                 f"{' × '.join(names)}\n{machine()}")
    ax.set_title(title, fontsize=10)
    fig.savefig(os.fspath(output), dpi=dpi)
    plt.close(fig)
    return os.fspath(output)


# ---------------------------------------------------------------------------------------------
# Command line


def check_output(path: str, what: str = "chart") -> None:
    """Raise ValueError before any render if the folder of `path` does not exist.

    path: a file to write.
    what: how the message calls it ("chart", "CSV").
    """
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write the {what} {path}: no folder {folder}")


def run(args: argparse.Namespace) -> int:
    """The subcommand: chart, write the CSV and print the table; returns the exit status.

    args: the parsed command line (add_parser's options).
    """
    plt = _require_matplotlib()  # first, so that a missing matplotlib is the message
    knobs = parse_knobs(args.knob or [])
    given = parse_settings(args.reference) if args.reference else None
    check_output(args.output)
    ext = os.path.splitext(args.output)[1].lower().lstrip(".")
    known = plt.figure().canvas.get_supported_filetypes()
    plt.close("all")
    if ext not in known:
        raise ValueError(f"cannot write {args.output}: unknown image format {ext!r} "
                         f"(known: {', '.join(sorted(known))})")
    csv_path = args.csv or os.path.splitext(args.output)[0] + ".csv"
    check_output(csv_path, "CSV")
    for name, value in (("--width", args.width), ("--height", args.height)):
        if value is not None and value < 1:
            raise ValueError(f"{name} must be ≥ 1, got {value}")

    import lumen_cpp

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = lumen_cpp.load_scene(args.scene)
    for w in scene.warnings:
        print(f"lumen: warning: {w}", file=sys.stderr)
    start = time.monotonic()
    rows = run_chart(scene, knobs, given, repeats=args.repeats, width=args.width, height=args.height,
                     threads=args.threads, repeat_seconds=args.repeat_seconds,
                     log=lambda line: print(f"lumen: chart: {line}", file=sys.stderr, flush=True))
    rows.scene_name = os.path.basename(args.scene)
    plot_chart(rows, args.output)
    write_csv(rows, list(knobs), csv_path)
    took = time.monotonic() - start
    print(f"{rows.scene_name}, {rows.width}x{rows.height}, {machine()}, {rows.threads} threads")
    print(f"reference: {format_settings(rows.reference)} ({_duration(rows.reference_ms)}); "
          f"error = relative RMSE against it; * = on the Pareto front")
    print(format_table(rows, list(knobs)))
    print(f"wrote {args.output} and {csv_path} in {_duration(took * 1e3)}")
    return 0


def add_parser(sub) -> None:
    """Add the chart subcommand.

    sub: the subparsers of python -m lumen_cpp (argparse's add_subparsers()).
    """
    p = sub.add_parser("chart", help="speed against accuracy over render settings (matplotlib)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("--knob", action="append", metavar="NAME=V1,V2,...",
                   help=f"a render setting and its values; repeat for more knobs ({', '.join(KNOBS)}; "
                        f"scene knobs: {', '.join(scene_knobs.SCENE_KNOBS)})")
    p.add_argument("-o", "--output", required=True, help="the chart to write (.png, .svg, .pdf)")
    p.add_argument("--csv", help="the numbers (default: next to the chart, same stem, .csv)")
    p.add_argument("--repeats", type=int, default=3, help="renders per setting, median kept (default 3)")
    p.add_argument("--repeat-seconds", type=float, default=5.0,
                   help="stop repeating a setting once its renders add up to this (default 5; 0: never)")
    p.add_argument("--reference", metavar="NAME=V,NAME=V",
                   help="the converged render's settings (default: each knob well beyond its largest value)")
    p.add_argument("--width", type=int, help="image width (default: the scene's)")
    p.add_argument("--height", type=int, help="image height (default: the scene's)")
    p.add_argument("--threads", type=int, help="render threads (default: the scene's; 0: all cores)")
    p.set_defaults(run=run)


if __name__ == "__main__":  # the same as python -m lumen_cpp chart ...
    from lumen_cpp.__main__ import main

    sys.exit(main(["chart"] + sys.argv[1:]))

"""python -m lumen_cpp atlas: every speed/accuracy chart and every failure regime, regenerated
into one folder with a page that shows them.

    python -m lumen_cpp atlas [-o docs/atlas] [--quick] [--repeats 5] [--threads N]

For each knob, on the scenes that exercise it (scenes/*.json, and a purpose-built near-field
scene where none does), chart.run_chart renders the grid of settings and chart.plot_chart draws
error against time with the Pareto front (CHARTS below: the scene, the knobs, the reference, the
resolution). Where the scene loader accepts "render": {"quality": "auto", "target_error": e}
(probed, not assumed), the settings auto picks for e in BUDGETS are rendered too, marked on the
chart and tabled: the error reached, whether it meets e, its time, the fastest setting of the
chart meeting e (on the Pareto front by construction) and the ratio of the two times. Then the
failure regimes (regime_charts.py). Writes NAME.png and NAME.csv per chart and README.md, the
page (pictures, tables, the machine, the command).

--quick renders everything tiny (32 x 32, fewer values, one render per setting), for tests.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import statistics
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import chart, failure_regimes, scene_knobs

BUDGETS = (0.1, 0.03, 0.01, 0.003)
QUICK_SKIPS = ("lights_area_samples",)  # too slow for --quick even at 32 x 32
AUTO_TARGETS = {"met_share": 0.9, "time_ratio": 1.5}  # the targets for quality: auto
AUTO_SEED = 1  # auto's sample patterns, other than the references' (seed 0)
REPEAT_SECONDS = 2.0  # a setting's renders stop repeating once they add up to this


@dataclass(frozen=True)
class AtlasChart:
    """One error-against-time chart. scene: a file of scenes/ or a function giving a scene dict
    (relative paths then resolve against scenes/). reference: the converged render's settings (its
    image is shared by the charts of a scene with the same settings). auto: whether quality:
    auto is marked (only where the reference is converged in what auto may change, spp first)."""
    name: str
    scene: str | Callable[[], dict]
    knobs: Mapping[str, Sequence[Any]]
    reference: Mapping[str, Any]
    caption: str
    size: tuple[int, int] = (192, 192)
    auto: bool = True
    quick_knobs: Mapping[str, Sequence[Any]] | None = None  # --quick (default: the first 2 values of each)


def _near_field() -> dict:
    return failure_regimes.near_field_floor(0.05, samples=16)


CHARTS: tuple[AtlasChart, ...] = (
    AtlasChart("cornell_spp_shading", "cornell.json", {"spp": [1, 2, 4, 8, 16], "shading": ["flat", "gouraud", "phong"]},
               {"spp": 256, "shading": "phong"},
               "Samples per pixel and the shading mode, Cornell room under a point light (Lambertian walls, "
               "Blinn-Phong boxes): the light's hot spot on the 2-triangle ceiling dominates the image, and flat and "
               "Gouraud shading miss it (an error near 1): the failure of regime_gouraud_highlight below."),
    AtlasChart("cornell_area_samples", "cornell_area.json", {"area_samples": [1, 4, 16, 64], "spp": [1, 4, 16]},
               {"area_samples": 64, "spp": 256},
               "Samples per area light against samples per pixel, Cornell room under a 0.5 x 0.5 ceiling light: "
               "a pixel averages spp x area_samples light points.", size=(128, 128)),
    AtlasChart("cornell_area_method", "cornell_area.json",
               {"area_samples": [1, 4, 16, 64], "area_method": ["sampled", "exact"]},
               {"area_samples": 256, "area_method": "sampled"},
               "Sampled against closed-form area lighting, same room at its own 4 spp: the closed form is never "
               "shadowed, so it stops at the error of the boxes' missing soft shadows.", auto=False),
    AtlasChart("spheres_shading", "spheres.json", {"spp": [1, 4, 16], "shading": ["flat", "gouraud", "phong"]},
               {"spp": 256, "shading": "phong", "tessellation_px": 0.05},
               "Shading mode and samples per pixel on Phong and Blinn-Phong spheres (n = 8 to 512): Gouraud "
               "misses the narrow highlights, flat shading facets them. (The reference's spheres are "
               "tessellated to 0.05 px: the settings' 0.5 px facets are part of their error.)"),
    AtlasChart("spheres_tessellation", "spheres.json", {"tessellation_px": [4, 2, 1, 0.5], "spp": [1, 4]},
               {"tessellation_px": 0.05, "spp": 256},
               "The spheres' tessellation (the facets' largest distance from the outline, in pixels)."),
    AtlasChart("materials_fresnel_geometry", "materials.json",
               {"fresnel": ["exact", "schlick"], "geometry": ["smith", "vcavity"]},
               {"fresnel": "exact", "geometry": "smith"},
               "Schlick against exact Fresnel and V-cavity against Smith G on every microfacet material of "
               "scenes/materials.json (the conductors' exact term is the conductor formula).", auto=False),
    AtlasChart("materials_spectral", "materials.json", {"spectral": [0, 4, 8, 16, 32]}, {"spectral": 128},
               "RGB (0) against N wavelength bins; the measured metals are spectral (16 bins) even at 0.",
               auto=False),
    AtlasChart("near_field_area_light", _near_field,
               {"area_samples": [1, 4, 16, 64, 256, 1024], "area_method": ["sampled", "exact"]},
               {"area_method": "exact"},
               "A floor 0.05 under a 1 x 1 light (the near field, failure_regimes.near_field_floor): point "
               "sampling needs its points closer together than the distance; the closed form is exact here "
               "(nothing occludes the light).", size=(96, 96)),
    AtlasChart("lights_area_samples", "lights.json", {"area_samples": [1, 4, 16], "spp": [1, 4]},
               {"area_samples": 32, "spp": 256, "tessellation_px": 0.01},
               "Sphere and tube area lights (scenes/lights.json, with a spot and an IES light): samples per "
               "light against samples per pixel.", size=(128, 80)),
)


# ---------------------------------------------------------------------------------------------
# quality: auto


def auto_available() -> bool:
    """Whether this build's loader takes "render": {"quality": "auto", "target_error": e}."""
    return scene_knobs.loader_accepts({"quality": "auto", "target_error": 0.01})


def with_auto(doc: Mapping[str, Any], target_error: float) -> dict:
    out = copy.deepcopy(dict(doc))
    out.setdefault("render", {}).update(quality="auto", target_error=target_error)
    return out


@dataclass
class AutoPoint:
    budget: float
    ms: float
    rel_rmse: float
    choices: list[str] = field(default_factory=list)
    reference_error: float = math.nan  # the reference's own, measured where auto misses the budget
    # auto's time and a chart setting's, medians of renders of the two taken in turn (so that the
    # machine's load, which drifts over a run, weighs on both alike): {"fastest": (auto, setting)}
    paired: dict[str, tuple[float, float]] = field(default_factory=dict)


def _fastest(rows: Sequence[Mapping[str, Any]], error: float) -> Mapping[str, Any] | None:
    meeting = [r for r in rows if r["rel_rmse"] <= error]
    return min(meeting, key=lambda r: r["ms_median"]) if meeting else None


def auto_row(point: AutoPoint, rows: Sequence[Mapping[str, Any]], knobs: Sequence[str]) -> dict[str, Any]:
    """A table row for one budget: the error auto reached, whether it meets the budget (or, missing
    it, whether the reference's own error is too large to tell: over half the budget), its time;
    the fastest setting of the chart meeting the budget (the issue's comparison) and the fastest
    as accurate as auto (none: no setting is), with auto's time over theirs."""
    def compared(setting: Mapping[str, Any] | None, prefix: str) -> dict[str, Any]:
        auto_ms, setting_ms = point.paired.get(prefix) or (point.ms, setting["ms_median"] if setting else math.nan)
        return {prefix: chart.format_settings({k: setting[k] for k in knobs}) if setting else None,
                f"{prefix}_ms": setting_ms if setting else math.nan,
                f"{prefix}_ratio": auto_ms / setting_ms if setting else math.nan}

    met = point.rel_rmse <= point.budget
    return {
        "budget": point.budget, "rel_rmse": point.rel_rmse, "met": met,
        "judged": met or not point.reference_error > 0.5 * point.budget,
        "reference_error": point.reference_error, "ms": point.ms, "choices": "; ".join(point.choices),
        **compared(_fastest(rows, point.budget), "fastest"),
        **compared(_fastest(rows, point.rel_rmse), "as_accurate"),
    }


def auto_summary(table: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Among the cases that can be judged: how often auto met its budget, and how often its time
    was within AUTO_TARGETS["time_ratio"] of the fastest setting meeting the same budget (where one
    does), and of the fastest as accurate as auto."""
    judged = [r for r in table if r["judged"]]
    out = {"cases": len(judged), "met": sum(1 for r in judged if r["met"]), "unjudged": len(table) - len(judged)}
    for key in ("fastest", "as_accurate"):
        ratios = [r[f"{key}_ratio"] for r in table if math.isfinite(r[f"{key}_ratio"])]
        out[f"{key}_compared"] = len(ratios)
        out[f"{key}_within"] = sum(1 for x in ratios if x <= AUTO_TARGETS["time_ratio"])
    return out


# ---------------------------------------------------------------------------------------------
# Running


class Atlas:
    """Renders the charts, sharing each scene's reference images and auto renders between them."""

    def __init__(self, out: Path, quick: bool, repeats: int, threads: int | None, log: Callable[[str], Any],
                 scenes: Path = Path("scenes")):
        self.out, self.quick, self.repeats, self.threads, self.log = out, quick, repeats, threads, log
        self.scenes = scenes.resolve()
        self.references: dict[str, tuple[np.ndarray, float]] = {}
        self.autos: dict[str, list[AutoPoint]] = {}
        self.auto = auto_available()

    def size(self, c: AtlasChart) -> tuple[int, int]:
        return (32, 32) if self.quick else c.size

    def knobs(self, c: AtlasChart) -> dict[str, list[Any]]:
        if not self.quick:
            return {k: list(v) for k, v in c.knobs.items()}
        return {k: list(v) for k, v in (c.quick_knobs or {k: list(v)[:2] for k, v in c.knobs.items()}).items()}

    def document(self, c: AtlasChart) -> tuple[dict, str]:
        if callable(c.scene):
            return c.scene(), str(self.scenes)
        return json.loads((self.scenes / c.scene).read_text(encoding="utf-8")), str(self.scenes)

    def scene_key(self, c: AtlasChart) -> str:
        return c.scene if isinstance(c.scene, str) else c.name

    def run(self, c: AtlasChart) -> dict[str, Any] | None:
        if any(not scene_knobs.available(k) for k in c.knobs if scene_knobs.is_scene_knob(k)):
            self.log(f"{c.name}: skipped (this build's loader lacks a scene knob of {', '.join(c.knobs)})")
            return None
        doc, base_dir = self.document(c)
        w, h = self.size(c)
        reference = dict(c.reference)
        if self.quick and "area_samples" in reference:
            reference["area_samples"] = min(reference["area_samples"], 16)
        if self.quick and "spp" in reference:
            reference["spp"] = min(reference["spp"], 16)
        ref_key = f"{self.scene_key(c)} {w}x{h} {sorted(reference.items())}"
        known = self.references.get(ref_key)
        rows = chart.run_chart(doc, self.knobs(c), reference, repeats=self.repeats, width=w, height=h,
                               threads=self.threads, repeat_seconds=REPEAT_SECONDS, base_dir=base_dir,
                               reference_image=known[0] if known else None,
                               log=lambda line: self.log(f"{c.name}: {line}"))
        if known:
            rows.reference_ms = known[1]
        self.references[ref_key] = (rows.reference_image, rows.reference_ms)
        rows.scene_name = c.scene if isinstance(c.scene, str) else c.name
        knobs = list(rows.knobs)
        table = []
        if self.auto and c.auto:
            points = self.auto_points(c, doc, base_dir, w, h, rows, ref_key)
            self.pair_times(c, doc, base_dir, w, h, rows, points)
            table = [auto_row(p, rows, knobs) for p in points]
        marks = [(f"auto {r['budget']:g}", r["ms"], r["rel_rmse"]) for r in table]
        png = self.out / f"{c.name}.png"
        chart.plot_chart(rows, png, marks=marks, marks_label="quality: auto (budget)", dpi=80)
        chart.write_csv(rows, knobs, self.out / f"{c.name}.csv")
        return {"chart": c, "rows": rows, "auto": table}

    def auto_points(self, c, doc, base_dir, w, h, rows, ref_key) -> list[AutoPoint]:
        """quality: auto's render for each budget, timed like a chart's setting, against the
        reference (one set per scene, resolution and reference). Auto renders with another seed
        than the reference's, so that their sample patterns do not correlate; where auto misses a
        budget, the reference's own error is measured by a second reference with a third seed
        (the relative RMSE between the two over √2)."""
        import lumen_cpp

        if ref_key in self.autos:
            return self.autos[ref_key]
        fixed = {"width": w, "height": h, **({"threads": self.threads} if self.threads is not None else {})}
        points = []
        for budget in BUDGETS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                scene = lumen_cpp.load_scene(with_auto(doc, budget), base_dir=base_dir)
            ms, image, report = [], None, {}
            for _ in range(self.repeats):  # (as the chart's settings: up to REPEAT_SECONDS of them)
                img, report = lumen_cpp.render(scene, report=True, seed=AUTO_SEED, **fixed)
                ms.append(float(report["ms_total"]))
                image = img if image is None else image
                if sum(ms) >= REPEAT_SECONDS * 1e3:
                    break
            err = chart.relative_rmse(image, rows.reference_image)
            points.append(AutoPoint(budget, statistics.median(ms), err, list(report.get("choices", []))))
            self.log(f"{c.name}: auto {budget:g}: {statistics.median(ms):.1f} ms, rel. RMSE {err:.3g}")
        if any(p.rel_rmse > p.budget for p in points):
            variants = chart.SceneVariants(doc, base_dir)
            other = lumen_cpp.render(variants.get(rows.reference), seed=AUTO_SEED + 1,
                                     **{**fixed, **scene_knobs.split(rows.reference)[1]})
            own = chart.relative_rmse(other, rows.reference_image) / math.sqrt(2.0)
            self.log(f"{c.name}: the reference's own error {own:.3g}")
            for p in points:
                p.reference_error = own
        self.autos[ref_key] = points
        return points

    def pair_times(self, c, doc, base_dir, w, h, rows, points: Sequence[AutoPoint]) -> None:
        """Each auto point against the fastest setting meeting its budget and the fastest as
        accurate as it, timed in turn, render for render (at least 5 of each, then up to 100 while
        they add up to REPEAT_SECONDS), into AutoPoint.paired (the chart's settings were timed one
        after the other, a minute or more apart)."""
        import lumen_cpp

        fixed = {"width": w, "height": h, **({"threads": self.threads} if self.threads is not None else {})}
        variants = chart.SceneVariants(doc, base_dir)
        for p in points:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                auto = lumen_cpp.load_scene(with_auto(doc, p.budget), base_dir=base_dir)
            for prefix, setting in (("fastest", _fastest(rows, p.budget)), ("as_accurate", _fastest(rows, p.rel_rmse))):
                if setting is None:
                    continue
                combo = {k: setting[k] for k in rows.knobs}
                scene, overrides = variants.get(combo), {**fixed, **scene_knobs.split(combo)[1]}
                a, b = [], []
                while len(a) < 5 or (len(a) < 100 and sum(a) + sum(b) < REPEAT_SECONDS * 1e3):
                    a.append(float(lumen_cpp.render(auto, report=True, seed=AUTO_SEED, **fixed)[1]["ms_total"]))
                    b.append(float(lumen_cpp.render(scene, report=True, **overrides)[1]["ms_total"]))
                p.paired[prefix] = (statistics.median(a), statistics.median(b))
                self.log(f"{c.name}: auto {p.budget:g} against {chart.format_settings(combo)}, in turn: "
                         f"{p.paired[prefix][0]:.1f} / {p.paired[prefix][1]:.1f} ms")


# ---------------------------------------------------------------------------------------------
# The page


def _fmt_ms(ms: float) -> str:
    return "–" if not math.isfinite(ms) else f"{ms:.1f}"


def chart_section(result: Mapping[str, Any]) -> list[str]:
    c, rows, table = result["chart"], result["rows"], result["auto"]
    knobs = list(rows.knobs)
    lines = [f"### {c.name}", "", c.caption, "",
             f"Scene `{rows.scene_name}`, {rows.width}×{rows.height}; reference: "
             f"{chart.format_settings(rows.reference)} ({chart._duration(rows.reference_ms)}).", "",
             f"![{c.name}]({c.name}.png)", "",
             "| " + " | ".join(knobs) + " | ms | rel. RMSE | Pareto |",
             "|" + " --- |" * (len(knobs) + 3)]
    for r in rows:
        lines.append("| " + " | ".join(chart._fmt_value(r[k]) for k in knobs) +
                     f" | {r['ms_median']:.1f} | {r['rel_rmse']:.3g} | {'*' if r['on_pareto'] else ''} |")
    if table:
        def ratio(x: float) -> str:
            return f"{x:.2f}" if math.isfinite(x) else "–"

        lines += ["", "`quality: auto` (rendered with seed 1, the reference with seed 0):", "",
                  "| budget | rel. RMSE | met | ms | fastest setting meeting the budget | ms | ratio | "
                  "fastest as accurate as auto | ms | ratio | auto's choices |",
                  "|" + " --- |" * 11]
        for a in table:
            met = "yes" if a["met"] else ("**no**" if a["judged"] else
                                          f"not judged (the reference's own error {a['reference_error']:.2g})")
            lines.append(f"| {a['budget']:g} | {a['rel_rmse']:.3g} | {met} | {_fmt_ms(a['ms'])} | "
                         f"{a['fastest'] or 'none in the chart'} | {_fmt_ms(a['fastest_ms'])} | "
                         f"{ratio(a['fastest_ratio'])} | {a['as_accurate'] or 'none in the chart'} | "
                         f"{_fmt_ms(a['as_accurate_ms'])} | {ratio(a['as_accurate_ratio'])} | {a['choices'] or '–'} |")
    lines += ["", f"Numbers: [{c.name}.csv]({c.name}.csv).", ""]
    return lines


def write_page(out: Path, results: Sequence[Mapping[str, Any]], regimes: Sequence[Mapping[str, Any]],
               auto: bool, command: str, seconds: float, skipped: Sequence[str] = ()) -> Path:
    """docs/atlas/README.md: the summary of quality: auto against its targets, each chart with its
    table, then the failure regimes."""
    table = [a for r in results for a in r["auto"]]
    lines = ["# The atlas: speed against accuracy, and where the methods fail", "",
             f"Made by `{command}` in {chart._duration(seconds * 1e3)} on {chart.machine()} "
             f"(every chart's time is lumen's own ms_total, the median of up to the renders shown in its "
             f"axis label). Error: the relative RMSE against the chart's reference render, "
             f"√mean((img − ref)²) / √mean(ref²) over all pixels and channels (linear).", ""]
    if not auto:
        lines += ["`quality: auto` is not in this build (its scene loader does not take "
                  "`\"render\": {\"quality\": \"auto\", \"target_error\": e}`): the charts carry no auto points.", ""]
    elif table:
        s = auto_summary(table)
        t = AUTO_TARGETS["time_ratio"]
        lines += [f"`quality: auto`, budgets {', '.join(f'{b:g}' for b in BUDGETS)} on every chart marked with it: "
                  f"the budget was met in **{s['met']} of {s['cases']}** cases (target: "
                  f"{AUTO_TARGETS['met_share']:.0%})" +
                  (f", {s['unjudged']} more not judged (auto missed a budget under twice the reference's own "
                   f"error)" if s["unjudged"] else "") +
                  f". Auto's time (its measuring passes included) was within {t:g}x of the fastest setting of "
                  f"the chart meeting the same budget in **{s['fastest_within']} of {s['fastest_compared']}** "
                  f"cases where one does (target: all), and within {t:g}x of the fastest setting as accurate as "
                  f"auto in {s['as_accurate_within']} of {s['as_accurate_compared']}. (Each ratio is of medians "
                  f"of the two rendered in turn, at least 5 renders of each; the tables' ms of a setting is "
                  f"that median, auto's own ms its median of its first renders.)", ""]
    lines += ["## Speed against accuracy", ""]
    for r in results:
        lines += chart_section(r)
    if skipped:
        lines += [f"Not drawn with this build (its loader lacks a knob's key): {', '.join(skipped)}.", ""]
    lines += ["## Where the methods fail, measured", "",
              "Each regime has a test in `tests/python/test_failure_regimes.py` that checks these numbers "
              "against closed forms in numpy and the output's finiteness over seeded random sweeps.", ""]
    for g in regimes:
        lines += [f"### {g['title']}", "", g["caption"], "", f"![{g['name']}]({g['name']}.png)", ""]
        if g.get("table"):
            header, *body = g["table"]
            lines += ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
            lines += ["| " + " | ".join(row) + " |" for row in body]
            lines.append("")
    path = out / "README.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def run(args: argparse.Namespace) -> int:
    from . import regime_charts

    chart._require_matplotlib()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    say = (lambda line: print(f"lumen: atlas: {line}", file=sys.stderr, flush=True))
    atlas = Atlas(out, args.quick, args.repeats if not args.quick else 1, args.threads, say, Path(args.scenes))
    if not atlas.auto:
        say("quality: auto is not in this build: no auto points")
    charts = [c for c in CHARTS if not (args.quick and c.name in QUICK_SKIPS)]
    results = [r for r in (atlas.run(c) for c in charts) if r is not None]
    skipped = [c.name for c in charts if c.name not in {r["chart"].name for r in results}]
    regimes = regime_charts.draw_all(out, args.quick, say)
    command = "python -m lumen_cpp atlas" + (f" -o {args.output}" if args.output != "docs/atlas" else "") + \
        (" --quick" if args.quick else "")
    page = write_page(out, results, regimes, atlas.auto, command, time.monotonic() - start, skipped)
    print(f"wrote {len(results)} charts, {len(regimes)} regime charts and {page} in "
          f"{chart._duration((time.monotonic() - start) * 1e3)}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("atlas", help="every speed/accuracy chart and failure regime into docs/atlas (matplotlib)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--output", default="docs/atlas", help="the folder to write (default docs/atlas)")
    p.add_argument("--quick", action="store_true", help="tiny renders, fewer values: seconds, for tests")
    p.add_argument("--scenes", default="scenes", help="the folder of the scenes charted (default: scenes)")
    p.add_argument("--repeats", type=int, default=5,
                   help="renders per setting (up to 2 s of them), median kept (default 5)")
    p.add_argument("--threads", type=int, help="render threads (default: the scenes'; 0: all cores)")
    p.set_defaults(run=run)

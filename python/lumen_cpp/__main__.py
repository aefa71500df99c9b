"""python -m lumen_cpp: the command line.

    python -m lumen_cpp render SCENE.json -o OUT.png [--width W --height H --spp N
                                                      --shading MODE --no-shadows --threads N
                                                      --exposure STOPS --tonemap CURVE]
    python -m lumen_cpp bench [--triangles 1M --size 1024 --lights 1 --repeats 3]
    python -m lumen_cpp plot-brdf MATERIAL.json -o LOBES.png [--angles 0,30,60,80 --channel C --log]
    python -m lumen_cpp chart SCENE.json --knob area_samples=1,4,16 --knob spp=1,4 -o CHART.png
                              [--csv CHART.csv --repeats 3 --reference area_samples=64,spp=64]
    python -m lumen_cpp docs-images [--scenes scenes --output docs/images --width 320 --force]
    python -m lumen_cpp atlas [-o docs/atlas --quick]   # every chart and failure regime, with a page
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings


def _render(args: argparse.Namespace) -> int:
    import lumen_cpp

    overrides = {k: v for k, v in dict(width=args.width, height=args.height, spp=args.spp, shading=args.shading,
                                        threads=args.threads, area_samples=args.area_samples,
                                        spectral=args.spectral).items() if v is not None}
    if args.no_shadows:
        overrides["shadows"] = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = lumen_cpp.load_scene(args.scene)
    for w in scene.warnings:
        print(f"lumen: warning: {w}", file=sys.stderr)
    lumen_cpp._core.check_output_path(args.output)  # before the render, not after it
    lumen_cpp._check_png_only(args.output, args.exposure, args.tonemap, "--exposure and --tonemap")
    start = time.monotonic()
    shown = [False]

    last = [-1]

    def progress(fraction: float) -> None:
        percent = int(fraction * 100)
        if time.monotonic() - start > 1.0 and percent != last[0]:
            print(f"\rlumen: rendering {percent:3d}%", end="", file=sys.stderr, flush=True)
            last[0] = percent
            shown[0] = True

    image = lumen_cpp.render(scene, progress=progress, **overrides)
    if shown[0]:
        print(file=sys.stderr)
    lumen_cpp.save_image(image, args.output, exposure=args.exposure, tonemap=args.tonemap)
    return 0


def _exposure(text: str) -> float:
    import lumen_cpp

    stops, most = float(text), lumen_cpp._core.MAX_EXPOSURE_STOPS
    if not abs(stops) <= most:  # also NaN
        raise argparse.ArgumentTypeError(f"must be in [{-most:g}, {most:g}], got {text}")
    return stops


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """argparse's, measuring each command's name at the indent it is printed at (argparse measures
    it one level less, which puts the longest name's help on a line of its own)."""

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if action.help is not argparse.SUPPRESS:
            for subaction in self._iter_indented_subactions(action):  # indented while iterating
                width = len(self._format_action_invocation(subaction)) + self._current_indent
                self._action_max_length = max(self._action_max_length, width)


def build_parser() -> argparse.ArgumentParser:
    """The parser of python -m lumen_cpp: one subcommand per module (bench, plot-brdf, chart,
    docs-images add their own), each with its own --help."""
    parser = argparse.ArgumentParser(prog="python -m lumen_cpp", description=__doc__, formatter_class=_HelpFormatter,
                                     epilog="python -m lumen_cpp COMMAND --help: the options of a command")
    sub = parser.add_subparsers(dest="command", required=True, title="commands", metavar="COMMAND")
    r = sub.add_parser("render", help="render a scene to an image (like the lumen binary)",
                       description="Render a scene to an image; each option replaces the scene's value for "
                                   "this render (docs/scene-format.md, Overrides).")
    r.add_argument("scene", metavar="SCENE", help="the scene: .json, .gltf or .glb")
    r.add_argument("-o", "--output", required=True, help="the image: .png (8-bit sRGB), .npy or .exr (float32, linear)")
    r.add_argument("--width", type=int, help="image width in pixels")
    r.add_argument("--height", type=int, help="image height in pixels")
    r.add_argument("--spp", type=int, help="samples per pixel, 1..1024")
    r.add_argument("--shading", choices=["flat", "gouraud", "phong"], help="where the reflection model is evaluated")
    r.add_argument("--no-shadows", action="store_true", help="trace no shadow rays")
    r.add_argument("--threads", type=int, help="render threads (0: all cores)")
    r.add_argument("--area-samples", type=int, help="points per area light (0: each light's own)")
    r.add_argument("--spectral", type=int, help="wavelength bins over 380-780 nm (0: RGB)")
    r.add_argument("--exposure", type=_exposure, metavar="STOPS",
                   help="PNG: multiply by 2^STOPS before the tone curve (overrides image.exposure)")
    r.add_argument("--tonemap", choices=["clamp", "reinhard", "aces"], help="PNG: the tone curve (overrides image.tonemap)")
    r.set_defaults(run=_render)
    from . import atlas, bench, chart, docs_images, plot_brdf

    for module in (bench, plot_brdf, chart, atlas, docs_images):
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status (1 for an error, with "lumen: error: ..." on stderr).

    argv: the arguments after "python -m lumen_cpp" (default: sys.argv[1:]).
    """
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args))
    except (ValueError, OSError, RuntimeError) as e:
        print(f"lumen: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

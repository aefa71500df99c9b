"""python -m lumen_cpp: the command line.

    python -m lumen_cpp render SCENE.json -o OUT.png [--width W --height H --spp N
                                                      --shading MODE --no-shadows --threads N
                                                      --exposure STOPS --tonemap CURVE]
    python -m lumen_cpp bench [--triangles 1M --size 1024 --lights 1 --repeats 3]
    python -m lumen_cpp plot-brdf MATERIAL.json -o LOBES.png [--angles 0,30,60,80 --channel C --log]
    python -m lumen_cpp chart SCENE.json --knob area_samples=1,4,16 --knob spp=1,4 -o CHART.png
                              [--csv CHART.csv --repeats 3 --reference area_samples=64,spp=64]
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lumen_cpp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render a scene to an image (like the lumen binary)")
    r.add_argument("scene")
    r.add_argument("-o", "--output", required=True)
    r.add_argument("--width", type=int)
    r.add_argument("--height", type=int)
    r.add_argument("--spp", type=int)
    r.add_argument("--shading", choices=["flat", "gouraud", "phong"])
    r.add_argument("--no-shadows", action="store_true")
    r.add_argument("--threads", type=int)
    r.add_argument("--area-samples", type=int)
    r.add_argument("--spectral", type=int)
    r.add_argument("--exposure", type=_exposure, metavar="STOPS",
                   help="PNG: multiply by 2^STOPS before the tone curve (overrides image.exposure)")
    r.add_argument("--tonemap", choices=["clamp", "reinhard", "aces"], help="PNG: the tone curve (overrides image.tonemap)")
    r.set_defaults(run=_render)
    from . import bench
    bench.add_parser(sub)
    from . import plot_brdf
    plot_brdf.add_parser(sub)
    from . import chart
    chart.add_parser(sub)
    from . import atlas
    atlas.add_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"lumen: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

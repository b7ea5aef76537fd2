"""``ps14 demo``: the chapter's listing on the built-in bumpy object, end to end.

Renders ``programs/diffuse_cube_mapping.psh`` lit by four coloured lights and ambient (or a light
probe) through the diffuse and reflection cube maps built for the frame, and writes the final,
diffuse-only and specular-only frames, both cube maps, the ideal-model frame, an amplified
difference and ``summary.txt`` (the work is in :mod:`ps14.render`).
"""

from __future__ import annotations

import argparse
import os
import sys

from ps14.cli import add_engine_option, check_engine, example_help
from ps14.cli.bindings import parse_size

EXAMPLES = """  ps14 demo
  ps14 demo --object torus --size 1024x768 -o out/torus
  ps14 demo --probe ps14/data/courtyard.exr --method sh25
  ps14 demo --profile swiftshader --engine reference --size 64x64
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    from ps14.cubemaps import METHODS
    from ps14.models import MODELS
    from ps14.render import DEMO_AMPLIFY, DEMO_SIZE
    from ps14.scenes.objects import OBJECT_KINDS

    p = example_help(sub, "demo", None,
                     EXAMPLES)
    p.add_argument("--object", default="sphere", choices=OBJECT_KINDS, help="the bumpy object (default sphere)")
    p.add_argument("--size", default=f"{DEMO_SIZE[0]}x{DEMO_SIZE[1]}", metavar="WxH",
                   help=f"frame size in pixels (default {DEMO_SIZE[0]}x{DEMO_SIZE[1]}, as run and trace)")
    p.add_argument("--profile", default="r200", choices=list(MODELS),
                   help="number model of the main frames (default r200); ideal is always rendered too")
    add_engine_option(p)
    p.add_argument("--probe", metavar="FILE",
                   help="light both cube maps from a probe (lat-long, angular, cross, DDS, EXR, HDR) "
                        "instead of the four lights")
    p.add_argument("--method", default="sh9", choices=tuple(METHODS),
                   help="diffuse convolution of the probe (default sh9)")
    p.add_argument("--amplify", type=int, default=DEMO_AMPLIFY, metavar="N",
                   help=f"factor of the difference image |profile - ideal| x N (default {DEMO_AMPLIFY})")
    p.add_argument("-o", "--out", default=os.path.join("out", "demo"), metavar="DIR",
                   help="output folder (default out/demo)")
    return p


def run(args: argparse.Namespace) -> int:
    from ps14.diagnostics import InputError
    from ps14.limits import DEMO_BYTES_PER_PIXEL, check_frame
    from ps14.outputs import check_folder
    from ps14.render import demo, write_demo
    from ps14.scenes import ChapterScene

    width, height = parse_size(args.size)
    check_frame(f"--size {args.size}", width, height, DEMO_BYTES_PER_PIXEL)
    if args.probe is not None and not os.path.isfile(args.probe):
        raise InputError(f"{args.probe}: no such probe file")
    if not 1 <= args.amplify <= 255:
        raise InputError(f"--amplify: give a factor from 1 to 255, got {args.amplify}")
    check_engine(args.engine)
    check_folder(args.out)  # a file in the way is an error before the render, not after
    scene = ChapterScene(args.object, width, height)

    def report(step: str, seconds: float) -> None:
        print(f"  {step:<40} {seconds:7.3f} s", flush=True)

    print(f"ps14 demo: {args.object} {width}x{height}, profile {args.profile}, engine {args.engine}")
    frames = demo(scene, args.profile, args.engine, probe=args.probe, method=args.method, amplify=args.amplify,
                  progress=report)
    paths = write_demo(frames, args.out, progress=report)
    total = sum(dt for _, dt in frames.timings)
    print(f"  {'total':<40} {total:7.3f} s")
    print("error against the float64 ground truth (per pixel the worst of r, g, b):")
    for name, stats in frames.errors.items():
        print(f"  {name:<20} {stats}")
    print(f"wrote {len(paths)} files to {args.out}{os.sep}: {', '.join(os.path.basename(p) for p in paths)}")
    sys.stdout.flush()
    return 0

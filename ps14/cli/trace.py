"""``ps14 trace``: the per-instruction table of one pixel, in several number models side by side.

Two ways to give the pixel: register values (``--t0 x,y,z,w ...``), or a pixel of a frame of the
built-in scene (``--scene sphere --pixel X,Y``) with the same inputs and textures ``ps14 run``
uses. ``--html FILE`` writes a page of the frame where clicking a pixel shows its trace
(:mod:`ps14.html_trace`).
"""

from __future__ import annotations

import argparse

from ps14.cli import example_help
from ps14.cli.bindings import add_binding_options
from ps14.cli.source import add_source_options
from ps14.cli.values import REGISTERS, add_register_options, register_values
from ps14.scenes.objects import FRAME_SIZE

EXAMPLES = """  ps14 trace programs/diffuse_cube_mapping.psh --scene sphere --pixel 40,30
  ps14 trace toon.psh --t0 0.5,0.5,0,1 --t1 0,0,1,1 --tex 0=ramp.png --cube 1=env.dds --profiles r200
  ps14 trace programs/diffuse_cube_mapping.psh --scene torus --size 96x96 --html torus_trace.html
  ps14 trace my.psh --t0 0.5,0.25,1,1 --v0 1,0,0,1 --c1 0.5,0.5,0.5,1 --profiles r200,swiftshader,ideal
  ps14 trace programs/effects/two_techniques.fx --technique Tinted --scene sphere --pixel 30,20
"""

#: Frame size of ``--scene`` traces without ``--size``: that of ``ps14 run`` and ``ps14 demo``
#: (:data:`ps14.scenes.objects.FRAME_SIZE`), so ``--pixel`` points at a pixel of their images;
#: ``--html`` traces every pixel of frames up to this size.
DEFAULT_SIZE = f"{FRAME_SIZE[0]}x{FRAME_SIZE[1]}"


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    from ps14.scenes.objects import OBJECT_KINDS

    p = example_help(sub, "trace", None, EXAMPLES)
    p.add_argument("program", metavar="FILE", help="a ps.1.x (1.1-1.4) listing or bytecode file")
    p.add_argument("--profiles", default="r200,ideal",
                   help="comma-separated number models, the first is the baseline (default r200,ideal)")
    p.add_argument("--scene", choices=OBJECT_KINDS, default=None,
                   help="trace a pixel of a frame of this object (default sphere with --pixel or --html)")
    p.add_argument("--pixel", metavar="X,Y", help="the pixel of the scene's frame to trace")
    p.add_argument("--size", metavar="WxH",
                   help=f"frame size of the scene (default {DEFAULT_SIZE}, as run and demo: --pixel X,Y is a "
                        "pixel of their images)")
    p.add_argument("--html", metavar="FILE",
                   help="write one self-contained HTML page of the frame; clicking a pixel shows its trace")
    p.add_argument("--wide", action="store_true",
                   help="one line per instruction and model even beyond 100 columns (default: stack to fit)")
    add_binding_options(p, constants=False)
    add_register_options(p)
    add_source_options(p)
    return p


def run(args: argparse.Namespace) -> int:
    from ps14.cli.bindings import (
        bind_textures,
        parse_bump,
        parse_files,
        parse_pixel,
        parse_projected,
        parse_samplers,
        parse_size,
        projection_of,
    )
    from ps14.cli.source import (
        load_source,
        merge_bump,
        merge_constants,
        merge_projected,
        merge_samplers,
        pass_note,
    )
    from ps14.diagnostics import InputError
    from ps14.program import plan
    from ps14.tracing import trace

    profiles = [s.strip() for s in args.profiles.split(",") if s.strip()]
    if not profiles:
        raise InputError("--profiles: give at least one number model, e.g. r200,ideal")
    regs = register_values(args)
    framed = bool(args.scene or args.pixel or args.html or args.size is not None)
    if not framed:
        # Given register values: textures come from --tex/--cube alone (there is no scene to take
        # built-in ones from), and a sampled stage left unbound is named with the flag that binds it.
        loaded = load_source(args, args.program)
        note = pass_note(loaded, args.program)
        if note:
            print(note)
        regs = {**merge_constants(loaded, {}), **regs}
        shader = loaded.shader
        counts = {n: len(v) for n, v in regs.items()}
        p = plan(shader, projection_of(shader, merge_projected(loaded, parse_projected(args.projected)), counts))
        tex, cube = parse_files(args.tex, "--tex"), parse_files(args.cube, "--cube")
        samplers = merge_samplers(loaded, parse_samplers(args.sampler))
        for flag, given in (("--tex", tex), ("--cube", cube)):
            extra = sorted(set(given) - set(p.stages))
            if extra:
                raise InputError(f"{flag} {extra[0]}=...: the listing does not sample stage {extra[0]} "
                                 f"(it samples {_stages(p.stages)})")
        unbound = sorted(p.stages - set(tex) - set(cube))
        if unbound:
            s = unbound[0]
            raise InputError(f"{args.program}: the listing samples stage {s} but no texture is bound there; bind one "
                             f"with --tex {s}=FILE (2-D) or --cube {s}=FILE")
        textures = bind_textures(shader.program.source, p.stages, None, tex, cube, samplers)
        print(trace(p, profiles=profiles, textures=textures, bump=merge_bump(loaded, parse_bump(args.bump)),
                    **regs).table(wide=args.wide))  # type: ignore[arg-type]
        return 0

    # A pixel of a scene frame: the scene gives t0-t5 and v0-v1; constants and initial temporaries
    # may still be set by name.
    clash = sorted(k for k in regs if k[0] in "tv")
    if clash:
        raise InputError(f"--{clash[0]}: the scene gives the inputs t0-t5 and v0-v1; drop it or drop --scene")
    if args.html:
        from ps14.outputs import check_target

        check_target(args.html)  # a folder or a file in the way is an error before any work
    if not args.pixel and not args.html:
        raise InputError("a scene trace needs --pixel X,Y (or --html FILE for a page of every pixel)")
    width, height = parse_size(args.size if args.size is not None else DEFAULT_SIZE)
    from ps14.html_trace import MAX_PIXELS
    from ps14.limits import WHOLE_FRAME_BYTES_PER_PIXEL, check_frame

    if args.html and width * height > MAX_PIXELS:
        raise InputError(f"--html traces every pixel and holds at most {MAX_PIXELS} (256x256); --size "
                         f"{width}x{height} is larger")
    # The frame is rendered whole (and, with --pixel alone, its scene inputs built whole).
    check_frame(f"--size {args.size}", width, height, WHOLE_FRAME_BYTES_PER_PIXEL)
    pixel = parse_pixel(args.pixel) if args.pixel else None
    if pixel is not None and not (pixel[0] < width and pixel[1] < height):
        raise InputError(f"--pixel {args.pixel}: outside the {width}x{height} frame (x 0-{width - 1}, "
                         f"y 0-{height - 1})")
    tex, cube = parse_files(args.tex, "--tex"), parse_files(args.cube, "--cube")
    samplers = parse_samplers(args.sampler)
    bump = parse_bump(args.bump)
    for name in profiles:
        from ps14.models import get_model

        get_model(name)  # an unknown model fails here, before any work
    from ps14.scenes import ChapterScene, scene_inputs

    loaded = load_source(args, args.program)
    shader = loaded.shader
    samplers = merge_samplers(loaded, samplers)
    note = pass_note(loaded, args.program)
    if note:
        print(note)
    regs = {**merge_constants(loaded, {}), **regs}
    p = plan(shader, projection_of(shader, merge_projected(loaded, parse_projected(args.projected)), {}))
    bump_flags, bump = bump, merge_bump(loaded, bump)
    scene = ChapterScene(args.scene or "sphere", width, height)
    inputs = scene_inputs(scene)
    textures = bind_textures(shader.program.source, p.stages, scene, tex, cube, samplers)
    from ps14.cli import warn
    from ps14.cli.bindings import binding_warnings, divide_by_zero_hints

    for hint in (binding_warnings(shader.program.source, p.stages, tex, cube, samplers, bump_flags, p.bem_stages)
                 + divide_by_zero_hints(p, inputs, inputs.mask)):
        warn(f"{args.program}: {hint}")
    consts = {k: v for k, v in regs.items() if k[0] == "c"}
    temps = {k: v for k, v in regs.items() if k[0] == "r"}
    if pixel is not None:
        where = "on the object" if inputs.mask[pixel[1], pixel[0]] else "off the object (the frame shows background)"
        print(f"{args.program}: pixel ({pixel[0]}, {pixel[1]}) of the {scene.kind} {width}x{height} frame, {where}")
        named = {**consts, **temps}
        print(trace(p, profiles=profiles, textures=textures, bump=bump, inputs=dict(inputs), pixel=pixel,
                    **named).table(wide=args.wide))
    if args.html:
        if temps:
            raise InputError(f"--{sorted(temps)[0]}: initial temporaries are for --pixel traces, not --html pages")
        from ps14.html_trace import build_html, frame_trace, write_html
        from ps14.render import render

        frame = render(p, scene, profiles[0], textures=textures, inputs=inputs, constants=consts, bump=bump,
                       engine="numpy")
        ft = frame_trace(p, dict(inputs), profiles, textures, consts, bump)
        page = build_html(ft, f"{args.program} on the {scene.kind}, {width}x{height}",
                          f"models {', '.join(profiles)} (the image is {profiles[0]}); every pixel traced: "
                          "click one, then a row to light its line", inputs.mask, frame.rgba8)
        write_html(args.html, page)
        print(f"wrote {args.html} ({len(page.text) / 1e6:.2f} MB, {page.traced} pixels traced)")
    return 0


def _stages(stages: set[int] | frozenset[int]) -> str:
    return "stages " + ", ".join(map(str, sorted(stages))) if stages else "no stage"


__all__ = ["DEFAULT_SIZE", "REGISTERS", "add_parser", "run"]

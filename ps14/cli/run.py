"""``ps14 run``: run any listing over a frame of the built-in scene (or an inputs file) and save it.

The scene provides every input register (t0-t5, v0, v1, :func:`ps14.scenes.scene_inputs`); the
listing's ``; Stages:`` header picks the built-in texture of each sampled stage
(:mod:`ps14.cli.bindings`), which ``--tex`` / ``--cube`` replace. Outputs: the 8-bit RGBA frame
(``-o``), the float colour (``--float``), and the depth (``--depth``) and kill mask (``--kill``) of
programs with texdepth / texkill, named beside ``-o`` when not given.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import time

from ps14.cli import add_engine_option, check_engine, example_help
from ps14.cli.bindings import add_binding_options
from ps14.cli.source import add_source_options

EXAMPLES = """  ps14 run programs/diffuse_cube_mapping.psh
  ps14 run programs/diffuse_cube_mapping.psh --scene torus --size 640x480 --profile swiftshader -o torus.png
  ps14 run my.psh --tex 0=bricks.png --cube 1=sky.dds --sampler 0=filter:point,address:clamp --const c1=1,0,0,1
  ps14 run programs/depth_sprite.psh -o sprite.png --depth sprite_depth.exr
  ps14 run my.psh --inputs registers.npz --float out.exr
  ps14 run programs/preprocessed/tinted.psh -D DETAIL=2 -o tinted.png   # #include, #if on -D, macros
  ps14 run programs/effects/two_techniques.fx --technique Detail --pass Blend -o blend.png
  ps14 run programs/effects/ps11_bump_states.fx --pass Ripple --bump 1=0.5,0,0,0.5 -o ripple.png  # --bump wins
"""

#: What each output accepts (checked before rendering, so a bad name never costs a render).
EIGHT_BIT = (".png", ".tga", ".bmp")
FLOAT = (".exr",)


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    from ps14.cli.bindings import scene_help
    from ps14.models import MODELS
    from ps14.models.base import SNORM_RULES
    from ps14.scenes.objects import FRAME_SIZE, OBJECT_KINDS

    p = example_help(sub, "run", None, EXAMPLES + "\n" + scene_help() + "\n")
    p.add_argument("program", metavar="FILE", help="a ps.1.x (1.1-1.4) listing or bytecode file")
    p.add_argument("--scene", choices=OBJECT_KINDS, default=None,
                   help="the object whose per-pixel inputs t0-t5, v0, v1 the listing reads (default sphere)")
    p.add_argument("--inputs", metavar="FILE", help="input registers from an .npz or .exr file instead of the scene")
    p.add_argument("--size", metavar="WxH", help=f"frame size of the scene (default {FRAME_SIZE[0]}x{FRAME_SIZE[1]}, "
                                                 "as trace and demo)")
    p.add_argument("--profile", default="r200", choices=list(MODELS), help="number model (default r200)")
    p.add_argument("--snorm", choices=list(SNORM_RULES), default=None,
                   help="decoding of signed texels (V8U8 ...): d3d10 max(v, -d)/d (the models' default), "
                        "d3d9 negative codes over 2^(n-1) (not for swiftshader); docs/choices.md")
    add_engine_option(p)
    add_binding_options(p)
    add_source_options(p)
    p.add_argument("-o", "--out", metavar="FILE",
                   help="8-bit RGBA image (.png, .tga, .bmp; default out/run/PROGRAM.png); the scene's "
                        "background shows off the object and where texkill discarded a pixel")
    p.add_argument("--float", metavar="FILE", help="float RGBA colour before 8-bit rounding (.exr)")
    p.add_argument("--depth", metavar="FILE",
                   help="texdepth output (.png 8-bit or .exr float; 1.0 where nothing was drawn); "
                        "default beside -o as NAME_depth.png for programs with texdepth")
    p.add_argument("--kill", metavar="FILE",
                   help="texkill mask (.png, 255 = discarded); default beside -o as NAME_kill.png for "
                        "programs with texkill")
    return p


def _check_ext(path: str, allowed: tuple[str, ...], option: str) -> None:
    from ps14.diagnostics import InputError

    ext = os.path.splitext(path)[1].lower()
    if ext not in allowed:
        raise InputError(f"{option} {path}: the file type must be {' or '.join(allowed)}, not {ext or '(none)'!r}")


def run(args: argparse.Namespace) -> int:
    with contextlib.ExitStack() as stack:
        return _run(args, stack)


def _run(args: argparse.Namespace, stack: contextlib.ExitStack) -> int:
    from ps14.cli import warn
    from ps14.cli.bindings import (
        bind_textures,
        binding_warnings,
        divide_by_zero_hints,
        parse_bump,
        parse_constants,
        parse_files,
        parse_projected,
        parse_samplers,
        parse_size,
        projection_of,
        stage_summary,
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
    from ps14.models import get_model
    from ps14.outputs import check_target
    from ps14.program import plan
    from ps14.render import inputs_to_files, outputs_of, render_to_files
    from ps14.scenes import ChapterScene, scene_inputs
    from ps14.scenes.inputs_file import open_inputs
    from ps14.scenes.objects import FRAME_SIZE

    # Every option is checked before anything runs: a bad value costs no render and writes nothing.
    if args.inputs and (args.scene or args.size is not None):
        raise InputError("--inputs gives the registers and their size; drop --scene and --size")
    width, height = parse_size(args.size) if args.size is not None else FRAME_SIZE
    tex, cube = parse_files(args.tex, "--tex"), parse_files(args.cube, "--cube")
    samplers = parse_samplers(args.sampler)
    constants = parse_constants(args.const)
    bump = parse_bump(args.bump)
    projected = parse_projected(args.projected)
    stem = os.path.splitext(os.path.basename(args.program))[0]
    out = args.out or os.path.join("out", "run", f"{stem}.png")
    _check_ext(out, EIGHT_BIT, "-o")
    if args.float:
        _check_ext(args.float, FLOAT, "--float")
    if args.depth:
        _check_ext(args.depth, (".png", ".exr"), "--depth")
    if args.kill:
        _check_ext(args.kill, EIGHT_BIT, "--kill")
    check_engine(args.engine)
    model = get_model(args.profile)
    if args.snorm is not None:  # a model field (NumberModel.snorm); swiftshader refuses d3d9
        model = dataclasses.replace(model, snorm=args.snorm)
    for path in list(tex.values()) + list(cube.values()) + ([args.inputs] if args.inputs else []):
        if not os.path.exists(path):
            raise InputError(f"{path}: no such file")

    loaded = load_source(args, args.program)
    shader = loaded.shader
    samplers = merge_samplers(loaded, samplers)
    constants = merge_constants(loaded, constants)
    # The warnings name the flags the user gave; the render takes the pass's states under them.
    bump_flags, bump = bump, merge_bump(loaded, bump)
    projected = merge_projected(loaded, projected)
    note = pass_note(loaded, args.program)
    if note:
        print(note)
    # The file's names, shapes and sizes are checked here; its values are read band by band.
    regs = stack.enter_context(open_inputs(args.inputs)) if args.inputs else None
    p = plan(shader, projection_of(shader, projected, regs.components if regs is not None else {}))
    paths = outputs_of(p, out, args.float, args.depth, args.kill)
    for path in paths.values():
        check_target(path)  # a folder in the way is an error before the render
    scene = ChapterScene(args.scene or "sphere", width, height)
    source = shader.program.source
    textures = bind_textures(source, p.stages, scene, tex, cube, samplers)
    hints = binding_warnings(source, p.stages, tex, cube, samplers, bump_flags, p.bem_stages)
    if regs is None:
        # The hint reads where the scene holds a divisor at 0; a small frame of the same scene shows
        # it (the scene's registers are the same functions of the surface at any size), so the
        # full frame is never built whole.
        probe = dataclasses.replace(scene, width=min(scene.width, 64), height=min(scene.height, 64))
        probe_regs = scene_inputs(probe)
        hints += divide_by_zero_hints(p, probe_regs, probe_regs.mask)
    for hint in hints:
        warn(f"{args.program}: {hint}")
    t = time.perf_counter()
    # Every file is written, checked and renamed together, or none is (a failed --float, --depth or
    # --kill leaves no -o file either).
    if regs is None:
        # The scene is built, run and written band by band: memory stays bounded at any --size.
        done = render_to_files(p, scene, paths, model, args.engine, textures=textures, constants=constants,
                               bump=bump)
        engine, killed, written, (w, h) = done.engine, done.killed, done.written, (width, height)
    else:
        # As the scene, band by band of the file's rows (of pixels, for a batch).
        done = inputs_to_files(p, regs, paths, model, args.engine, textures=textures, constants=constants,
                               bump=bump)
        engine, killed, written = done.engine, done.killed, done.written
        h, w = regs.shape if len(regs.shape) == 2 else (1, regs.shape[0])
    seconds = time.perf_counter() - t
    where = f"inputs {args.inputs}" if args.inputs else f"scene {scene.kind}"
    print(f"{args.program}: {w}x{h} {where}, profile {model.name}, engine {engine}, {seconds:.2f} s "
          f"(render and write); {stage_summary(source, sorted(p.stages), tex, cube)}")
    if killed:
        print(f"  texkill discarded {killed} pixels")
    for kind, path in written:
        print(f"  wrote {path} ({kind})")
    return 0

"""Hostile command lines and damaged image files for the CLI fuzz tests (tests/test_fuzz_cli.py)
and their longer on-demand run (benchmarks/fuzz_cli.py).

Every draw is run in-process through :func:`ps14.cli.main` in a fresh folder, and only clean
outcomes pass (:func:`check_clean`): an exit code in {0, 1, 2}, no traceback and no Python warning
(warnings are errors while a case runs), and nothing partial left behind: no temporary file
anywhere under the folder, and when the command fails none of the outputs it was asked to write.
"""

from __future__ import annotations

import contextlib
import io
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = ("lrp_blend.psh", "depth_sprite.psh", "alpha_test_cutout.psh", "diffuse_cube_mapping.psh")

#: Sizes: small real ones (so that accepted runs stay fast) and every kind of wrong one. A large
#: accepted size is never drawn: it would only be slow.
SIZES = st.one_of(
    st.sampled_from(["4x4", "3x5", "1x1", "8x2", "2x7"]),
    st.sampled_from(["", " ", "0x4", "4x0", "-4x4", "4x", "x4", "4x4x4", "1e3x4", "8193x1", "4x8193",
                     "99999999999999999999", "99999999999999999999x2", "1" + "0" * 5000 + "x2", "4*4",
                     "\u0664x\u0664", "nanxnan", "4 x 4", "0x0"]),
    st.text(max_size=12),
)
FACE_SIZES = st.one_of(st.sampled_from(["1", "2", "4", "3"]),
                       st.sampled_from(["0", "-1", "", "2049", "100000", "99999999999999999999", "1.5", "x",
                                        "1" + "0" * 5000]),
                       st.text(max_size=6))
#: Output names, relative to the case's folder (``{ro}`` is made read-only where the case runs as
#: root on a read-only mount; otherwise a file in the way stands in).
OUT_NAMES = st.sampled_from([
    "o.png", "sub/o.png", "deep/er/o.png", "dir", "file/o.png", "", "/proc/ps14/o.png", "/proc/o.png",
    "o.tga", "o.exr", "o.bmp", "o.jpg", "o.dds", "o.hdr", "o", "o.txt", "o.PNG", ".png", "o.png/",
])
VALUES = st.one_of(st.sampled_from(["", "inf", "nan", "-inf", "1e308", "-1e308", "0", "1,2,3,4", "1,,2",
                                    "inf,inf,-inf,nan", "0=x", "9=a.png", "0=", "=", "c0=inf,inf,-inf,nan",
                                    "c9=1", "c0=1e308,1e308,1e308,1e308"]),
                   st.text(max_size=10))


@dataclass(frozen=True)
class Case:
    """One command line: ``argv`` relative to the case folder, the ``outputs`` it asks for."""

    argv: tuple[str, ...]
    outputs: tuple[str, ...]


@st.composite
def cli_cases(draw: st.DrawFn) -> Case:
    """A command line of run, trace, cubemap, texture, asm, disasm or demo with hostile values."""
    program = str(ROOT / "programs" / draw(st.sampled_from(PROGRAMS)))
    out = draw(OUT_NAMES)
    which = draw(st.sampled_from(["run", "run2", "trace", "cubemap", "texture", "asm", "disasm", "demo"]))
    if which == "demo" and draw(st.integers(0, 3)):  # the demo is slow: mostly its refused lines
        which = "run"
    if which == "run":
        argv = ["run", program, "--size", draw(SIZES), "-o", out, "--engine", "numpy"]
        outputs = [out]
        if draw(st.booleans()):
            argv += ["--const", draw(VALUES)]
        if draw(st.booleans()):
            argv += ["--profile", draw(st.sampled_from(["r200", "float32", "ideal", "swiftshader"]))]
    elif which == "run2":
        second = draw(OUT_NAMES)
        option = draw(st.sampled_from(["--float", "--depth", "--kill"]))
        argv = ["run", program, "--size", "4x4", "-o", out, option, second, "--engine", "numpy"]
        outputs = [out, second]
    elif which == "trace":
        argv = ["trace", program, "--size", draw(SIZES), "--html", out]
        outputs = [out]
    elif which == "cubemap":
        action = draw(st.sampled_from(["diffuse", "reflect"]))
        light = draw(st.one_of(st.just("directional:0,-1,1"), VALUES))
        argv = ["cubemap", action, "--light", light, "-o", out, "--size", draw(FACE_SIZES)]
        if draw(st.booleans()):
            argv += ["--exposure", draw(VALUES)]
        outputs = [out]
    elif which == "texture":
        argv = ["texture", "convert", "latlong.exr", out, "--size", draw(FACE_SIZES)]
        if draw(st.booleans()):
            argv += ["--cube"]
        outputs = [out]
    elif which == "asm":
        argv = ["asm", program, "-o", out] + (["--hex"] if draw(st.booleans()) else [])
        outputs = [out]
    elif which == "disasm":
        argv = ["disasm", "bytecode.bin", "-o", out]
        outputs = [out]
    else:
        argv = ["demo", "--size", draw(st.sampled_from(["2x2", "", "0x0", "8192x8192"])), "-o", out,
                "--engine", "numpy"]
        outputs = [out]
    return Case(tuple(argv), tuple(outputs))


def _valid_image(ext: str) -> bytes:
    """The bytes of a small valid image file of type ``ext``."""
    import tempfile

    from ps14.textures import dds
    from ps14.textures.io import write_image

    rng = np.random.default_rng(7)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"x{ext}"
        if ext == ".dds-half":
            path = Path(tmp) / "x.dds"
            halves = rng.integers(0, 1 << 16, (8, 8, 4), dtype=np.uint16).view(np.float16)  # NaN and inf too
            dds.write_dds(path, dds.DdsData("2d", "A16B16G16R16F", [halves]))
        elif ext in (".exr", ".hdr"):
            write_image(path, rng.random((8, 16, 3), dtype=np.float32))
        else:
            write_image(path, rng.integers(0, 256, (8, 16, 4 if ext != ".jpg" else 3), dtype=np.uint8))
        return path.read_bytes()


IMAGE_TYPES = (".png", ".exr", ".dds", ".dds-half", ".tga", ".bmp", ".hdr", ".jpg")


@st.composite
def damaged_images(draw: st.DrawFn) -> tuple[str, bytes]:
    """``(extension, bytes)``: a valid small image truncated, with bytes overwritten, or both."""
    ext = draw(st.sampled_from(IMAGE_TYPES))
    data = bytearray(_valid_bytes(ext))
    how = draw(st.sampled_from(["truncate", "flip", "both", "empty", "valid"]))
    if how in ("flip", "both"):
        for _ in range(draw(st.integers(1, 8))):
            pos = draw(st.integers(0, len(data) - 1))
            data[pos] = draw(st.integers(0, 255))
    if how in ("truncate", "both"):
        data = data[: draw(st.integers(0, len(data) - 1))]
    if how == "empty":
        data = bytearray()
    return (".dds" if ext == ".dds-half" else ext), bytes(data)


_CACHE: dict[str, bytes] = {}


def _valid_bytes(ext: str) -> bytes:
    if ext not in _CACHE:
        _CACHE[ext] = _valid_image(ext)
    return _CACHE[ext]


def image_cases(ext: str, name: str) -> list[Case]:
    """The commands a damaged image file ``name`` goes through."""
    program = str(ROOT / "programs" / "lrp_blend.psh")
    return [
        Case(("texture", "info", name), ()),
        Case(("texture", "convert", name, "conv.png"), ("conv.png",)),
        Case(("texture", "convert", name, "cube.exr", "--cube", "--size", "2"), ("cube.exr",)),
        Case(("run", program, "--size", "4x4", "--tex", f"0={name}", "-o", "r.png", "--engine", "numpy"),
             ("r.png",)),
        Case(("cubemap", "reflect", "--probe", name, "--size", "2", "-o", "p.png"), ("p.png",)),
    ]


def run_case(case: Case, folder: Path) -> tuple[int, str, str]:
    """Run ``case`` in ``folder`` with warnings as errors; (exit code, stdout, stderr)."""
    from ps14 import cli

    out, err = io.StringIO(), io.StringIO()
    old = Path.cwd()
    os.chdir(folder)
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            warnings.simplefilter("error")
            try:
                code = cli.main(list(case.argv))
            except SystemExit as exc:  # argparse's usage errors
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(old)
    return code, out.getvalue(), err.getvalue()


def prepare_folder(folder: Path) -> None:
    """What the command lines refer to: a folder ``dir``, a file ``file``, bytecode ``bytecode.bin``,
    a small lat-long probe ``latlong.exr``."""
    from ps14.textures.io import write_image

    (folder / "dir").mkdir(exist_ok=True)
    write_image(folder / "latlong.exr", np.random.default_rng(1).random((8, 16, 3), dtype=np.float32))
    (folder / "file").write_text("not a folder")
    from ps14 import bytecode
    from ps14.shader import load_shader

    tokens = bytecode.encode(load_shader(str(ROOT / "programs" / "lrp_blend.psh")).program)
    (folder / "bytecode.bin").write_bytes(bytecode.to_bytes(tokens))


def check_clean(case: Case, folder: Path, before: set[str]) -> tuple[int, str]:
    """Run ``case`` and assert a clean outcome (module docstring); returns (exit code, stderr)."""
    code, _out, err = run_case(case, folder)
    assert code in (0, 1, 2), (case, code, err)
    assert "Traceback" not in err, (case, err)
    after = {str(p.relative_to(folder)) for p in folder.rglob("*")}
    temporaries = [p for p in after if ".tmp" in Path(p).name and Path(p).name.startswith(".")]
    assert not temporaries, (case, temporaries)
    if code != 0:
        new = sorted(after - before)
        assert not new, (case, err, new)
        if code == 2 and "Usage" not in err and "usage:" not in err:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("ps14: "), (case, err)
    return code, err


__all__ = ["Case", "check_clean", "cli_cases", "damaged_images", "image_cases", "prepare_folder", "run_case"]

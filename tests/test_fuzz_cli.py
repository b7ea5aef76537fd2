"""Fuzz the command line and the image readers: only clean outcomes (tests/fuzzing.py).

Few examples by default; ``PS14_HYPOTHESIS=thorough`` runs a quarter of that profile's examples,
and ``benchmarks/fuzz_cli.py`` runs as many as asked.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import given, settings

from tests.fuzzing import Case, check_clean, cli_cases, damaged_images, image_cases, prepare_folder

#: Examples per test: a quarter of the active profile's (15 by default, 500 when thorough).
EXAMPLES = max(10, settings.default.max_examples // 4)


def _existing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


@settings(max_examples=EXAMPLES)
@given(cli_cases())
def test_cli_arguments_end_cleanly(case: Case) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        prepare_folder(folder)
        check_clean(case, folder, _existing(folder))


@settings(max_examples=EXAMPLES)
@given(damaged_images())
def test_damaged_image_files_end_cleanly(image: tuple[str, bytes]) -> None:
    ext, data = image
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        name = f"damaged{ext}"
        (folder / name).write_bytes(data)
        for case in image_cases(ext, name):
            check_clean(case, folder, _existing(folder))


def test_known_hostile_lines_end_cleanly() -> None:
    """The issue's own command lines (each failed before: traceback, warning or partial output)."""
    from tests.fuzzing import ROOT

    prog = str(ROOT / "programs" / "lrp_blend.psh")
    cases = [
        Case(("run", prog, "--size", "4x4", "-o", "good.png", "--float", "file/x.exr"), ("good.png",)),
        Case(("run", prog, "--size", "4x4", "-o", "dir"), ()),
        Case(("trace", prog, "--size", "4x4", "--html", "dir"), ()),
        Case(("demo", "--size", "4x4", "-o", "file", "--engine", "numpy"), ()),
        Case(("cubemap", "diffuse", "--light", "directional:0,-1,1", "-o", "o.exr", "--exposure", "1e308"), ()),
        Case(("run", prog, "--size", "4x4", "--const", "c0=inf,inf,-inf,nan", "--profile", "float32",
              "-o", "c.png"), ()),
        Case(("asm", prog, "-o", ""), ()),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        prepare_folder(folder)
        codes = [check_clean(case, folder, _existing(folder))[0] for case in cases]
    assert codes == [2, 2, 2, 2, 2, 0, 2], codes


def test_exr_header_bytes_that_are_not_utf8() -> None:
    """Found by the fuzz run: OpenImageIO's message quotes the damaged attribute type name, which is
    not UTF-8, and its Python binding raised UnicodeDecodeError out of the error path."""
    from tests.fuzzing import _valid_bytes

    data = bytearray(_valid_bytes(".exr"))
    at = data.find(b"screenWindowWidth\x00float") + len(b"screenWindowWidth\x00")
    data[at] = 0x80
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "d.exr").write_bytes(bytes(data))
        for case in image_cases(".exr", "d.exr"):
            code, err = check_clean(case, folder, _existing(folder))
            assert code == 2 and "d.exr" in err, err

"""``ps14 extract``: listings in C/C++/C# source (joined, unescaped literals; asm blocks) to .psh files."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14.cli import main
from ps14.extract import find_listings

CPP = r'''// water.cpp
static const char* kWater =
    "ps.1.4\n"          // version
    "texld r0, t0\n"
    "mul r0, r0, c0 ; tint \"blue\"\n";
const char* notAShader = "hello";
void f() { __asm { mov eax, 1 } }
const char* kFx = "technique T { pass P { PixelShader = asm { ps.1.4\n mov r0, v0 }; } }";
'''
CS = '''string a = "ps.1.1\\n" +
           "mov r0, v0\\n";
string b = @"ps.1.4
mov r0, ""v1""";
'''


def test_string_literals_joined_and_unescaped() -> None:
    found = find_listings(CPP)
    assert [(f.kind, f.line) for f in found] == [("string", 3), ("asm", 8)]
    assert found[0].text == 'ps.1.4\ntexld r0, t0\nmul r0, r0, c0 ; tint "blue"\n'
    assert ps14.assemble(found[0].text).valid
    assert ps14.assemble(found[1].text).valid


def test_csharp_concatenation_and_verbatim_strings() -> None:
    found = find_listings(CS)
    assert [f.text for f in found] == ["ps.1.1\nmov r0, v0\n", 'ps.1.4\nmov r0, "v1"']


def test_asm_blocks_outside_strings_and_not_msvc_asm() -> None:
    src = "/* asm { ps.1.4 } */\n_asm { ps.1.4 }\nasm\n{\n    ps.1.4\n    mov r0, v1\n}\n"
    assert [(f.kind, f.line, f.text) for f in find_listings(src)] == [("asm", 5, "ps.1.4\nmov r0, v1\n")]


def test_cli_writes_named_files_with_the_origin(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "water.cpp"
    src.write_text(CPP)
    out = tmp_path / "out"
    out.mkdir()
    assert main(["extract", str(src), "-o", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["water_1.psh", "water_2.psh"]
    first = (out / "water_1.psh").read_text()
    assert first.splitlines()[0] == f"; extracted by ps14 extract from {src}:3 (string literal)"
    assert main(["check", str(out / "water_1.psh"), str(out / "water_2.psh")]) == 0
    assert "wrote" in capsys.readouterr().out


def test_cli_nothing_found_is_exit_2_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "plain.c"
    src.write_text('int main() { puts("hello"); }\n')
    assert main(["extract", str(src), "-o", str(tmp_path)]) == 2
    assert "no ps.x.x listing found" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.c"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_cli_unwritable_folder_leaves_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "water.cpp"
    src.write_text(CPP)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert main(["extract", str(src), "-o", str(ro)]) == 2
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o700)


def test_a_failed_write_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """All or nothing: the second file failing leaves neither the first nor any temporary."""
    from ps14 import outputs

    src = tmp_path / "water.cpp"
    src.write_text(CPP)
    out = tmp_path / "out"
    out.mkdir()
    real = outputs.OutputSet.write_bytes
    calls: list[int] = []

    def flaky(self: outputs.OutputSet, path: str | os.PathLike[str], data: bytes) -> Path:
        calls.append(1)
        if len(calls) == 2:
            raise ps14.InputError(f"{path}: cannot write (No space left on device)")
        return real(self, path, data)

    monkeypatch.setattr(outputs.OutputSet, "write_bytes", flaky)
    assert main(["extract", str(src), "-o", str(out)]) == 2
    assert list(out.iterdir()) == []


_BITS = ['"ps.1.4\\n"', '"', "\\", "\\x", "\\777", 'R"(', ')"', 'R"ab(', '@"', '""', "asm", "{", "}", "asm {",
         "_asm {", "//", "/*", "*/", "\n", "'", "+", "ps_1_4", "mov r0, v0", " ", 'u8"', 'L"']


@given(st.lists(st.sampled_from(_BITS), max_size=16))
@settings(deadline=None)
def test_any_source_text_is_searched_without_error(bits: list[str]) -> None:
    for f in find_listings("".join(bits)):
        assert f.line >= 1 and f.kind in ("string", "asm")

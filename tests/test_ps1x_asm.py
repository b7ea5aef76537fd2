"""ps.1.1-1.3: assembly, bytecode and disassembly against Wine's assembler tests, and the version rules.

The vectors are Wine's ``dlls/d3dcompiler_43/tests/asm.c`` (github.com/wine-mirror/wine, the version at
commit 0507f4413b9d3f75de00e76b2c1beb890fdb503d), ``ps_1_1_test`` and
``ps_1_3_test``, which Wine checks against native D3DAssemble with D3DCOMPILE_SKIP_VALIDATION: the encoder
writes those tokens whether or not the program is valid (as for ps.1.4, tests/test_bytecode.py), and the
texts of ``failure_test`` that D3DAssemble refuses are refused here (by the parser or the validator).
asm.c has no ps_1_2_test; ps.1.2 is covered by the rules below and the round trip.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given

from ps14 import bytecode, isa
from ps14.diagnostics import ShaderError
from ps14.parse import parse
from ps14.shader import assemble
from ps14.tree import format_program
from ps14.validation import validate
from tests.ps1x_strategies import ps1x_programs

END = 0x0000FFFF

#: Wine asm.c ps_1_1_test, shaders 0-2.
WINE_PS_1_1: list[tuple[str, list[int]]] = [
    ("ps.1.1\r\ntex t0\r\nadd r0.rgb, r0, r1\r\n+mov r0.a, t0\r\n",
     [0xffff0101, 0x00000042, 0xb00f0000, 0x00000002, 0x80070000, 0x80e40000,
      0x80e40001, 0x40000001, 0x80080000, 0xb0e40000, 0x0000ffff]),
    ("ps.1.1\nmov_d4 r0, r1\n", [0xffff0101, 0x00000001, 0x8e0f0000, 0x80e40001, 0x0000ffff]),
    ("ps_1_1\ndef c2, 0, 0., 0, 0.\n",
     [0xffff0101, 0x00000051, 0xa00f0002, 0x00000000, 0x00000000, 0x00000000, 0x00000000, 0x0000ffff]),
]

#: Wine asm.c ps_1_3_test, shaders 0-35.
WINE_PS_1_3: list[tuple[str, list[int]]] = [
    ("ps_1_3\nmov r0, r1\n", [0xffff0103, 0x00000001, 0x800f0000, 0x80e40001, 0x0000ffff]),
    ("ps_1_3\nadd r0, r1, r0\n", [0xffff0103, 0x00000002, 0x800f0000, 0x80e40001, 0x80e40000, 0x0000ffff]),
    ("ps_1_3\nmov r0, v0\n", [0xffff0103, 0x00000001, 0x800f0000, 0x90e40000, 0x0000ffff]),
    ("ps_1_3\nmov r0, v1\n", [0xffff0103, 0x00000001, 0x800f0000, 0x90e40001, 0x0000ffff]),
    ("ps_1_3\ntex t0\n", [0xffff0103, 0x00000042, 0xb00f0000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexreg2ar t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000045, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexreg2gb t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000046, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexreg2rgb t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000052, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ncnd r0, r1, r0, v0\n",
     [0xffff0103, 0x00000050, 0x800f0000, 0x80e40001, 0x80e40000, 0x90e40000, 0x0000ffff]),
    ("ps_1_3\ncmp r0, r1, r0, v0\n",
     [0xffff0103, 0x00000058, 0x800f0000, 0x80e40001, 0x80e40000, 0x90e40000, 0x0000ffff]),
    ("ps_1_3\ntexkill t0\n", [0xffff0103, 0x00000041, 0xb00f0000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x2pad t1, t0\ntexm3x2tex t2, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000047, 0xb00f0001, 0xb0e40000,
      0x00000048, 0xb00f0002, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x2pad t1, t0\ntexm3x2depth t2, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000047, 0xb00f0001, 0xb0e40000,
      0x00000054, 0xb00f0002, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexbem t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000043, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexbeml t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000044, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexdp3tex t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000053, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexdp3 t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000055, 0xb00f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3tex t3, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000049, 0xb00f0001, 0xb0e40000,
      0x00000049, 0xb00f0002, 0xb0e40000, 0x0000004a, 0xb00f0003, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3 t3, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000049, 0xb00f0001, 0xb0e40000,
      0x00000049, 0xb00f0002, 0xb0e40000, 0x00000056, 0xb00f0003, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3spec t3, t0, c0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000049, 0xb00f0001, 0xb0e40000,
      0x00000049, 0xb00f0002, 0xb0e40000, 0x0000004c, 0xb00f0003, 0xb0e40000, 0xa0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3vspec t3, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000049, 0xb00f0001, 0xb0e40000,
      0x00000049, 0xb00f0002, 0xb0e40000, 0x0000004d, 0xb00f0003, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntexcoord t0\n", [0xffff0103, 0x00000040, 0xb00f0000, 0x0000ffff]),
    ("ps_1_3\nmov_x2_sat r0, 1 - r1\n", [0xffff0103, 0x00000001, 0x811f0000, 0x86e40001, 0x0000ffff]),
    ("ps_1_3\nmov_d8 r0, -r1\n", [0xffff0103, 0x00000001, 0x8d0f0000, 0x81e40001, 0x0000ffff]),
    ("ps_1_3\nmov_sat r0, r1_bx2\n", [0xffff0103, 0x00000001, 0x801f0000, 0x84e40001, 0x0000ffff]),
    ("ps_1_3\nmov_sat r0, r1_bias\n", [0xffff0103, 0x00000001, 0x801f0000, 0x82e40001, 0x0000ffff]),
    ("ps_1_3\nmov_sat r0, -r1_bias\n", [0xffff0103, 0x00000001, 0x801f0000, 0x83e40001, 0x0000ffff]),
    ("ps_1_3\nmov_sat r0, -r1_bx2\n", [0xffff0103, 0x00000001, 0x801f0000, 0x85e40001, 0x0000ffff]),
    ("ps_1_3\nmov_sat r0, -r1_x2\n", [0xffff0103, 0x00000001, 0x801f0000, 0x88e40001, 0x0000ffff]),
    ("ps_1_3\nmov_x4_sat r0.a, -r1_bx2.a\n", [0xffff0103, 0x00000001, 0x82180000, 0x85ff0001, 0x0000ffff]),
    ("ps_1_3\ntexcoord_x2 t0\n", [0xffff0103, 0x00000040, 0xb10f0000, 0x0000ffff]),
    ("ps_1_3\ntex_x2 t0\n", [0xffff0103, 0x00000042, 0xb10f0000, 0x0000ffff]),
    ("ps_1_3\ntexreg2ar_x4 t0, t1\n", [0xffff0103, 0x00000045, 0xb20f0000, 0xb0e40001, 0x0000ffff]),
    ("ps_1_3\ntexbem_d4 t1, t0\n", [0xffff0103, 0x00000043, 0xbe0f0001, 0xb0e40000, 0x0000ffff]),
    ("ps_1_3\ntex t0\ntexm3x3pad_x2 t1, t0\ntexm3x3pad_x2 t2, t0\ntexm3x3tex_x2 t3, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000049, 0xb10f0001, 0xb0e40000,
      0x00000049, 0xb10f0002, 0xb0e40000, 0x0000004a, 0xb10f0003, 0xb0e40000, 0x0000ffff]),
    ("ps.1.3\ntex t0\ntexdp3tex_x8 t1, t0\n",
     [0xffff0103, 0x00000042, 0xb00f0000, 0x00000053, 0xb30f0001, 0xb0e40000, 0x0000ffff]),
]

WINE = WINE_PS_1_1 + WINE_PS_1_3

#: Wine asm.c failure_test: the ps_1_x texts D3DAssemble refuses (shaders 8, 22, 26, 32), each with the
#: code ps14 gives.
WINE_FAILURES: list[tuple[str, str]] = [
    ("ps_1_3\nmov_x2_x2 r0, r1\n", "P107"),  # shader 8: two shift modifiers
    ("ps_1_3\nmov r5, r0\n", "V210"),  # shader 22: r5 does not exist below ps.1.4
    ("ps_1_3\nadd oC0, r0, r1\n", "P110"),  # shader 26: no oC# in ps_1_x
    ("ps_1_3\ntex t5\n", "V210"),  # shader 32: t5 does not exist in ps_1_3
]


@pytest.mark.parametrize("text,tokens", WINE, ids=[f"wine-{k}" for k in range(len(WINE))])
def test_wine_encodings_token_for_token(text: str, tokens: list[int]) -> None:
    assert bytecode.encode(parse(text)) == tokens


@pytest.mark.parametrize("text,tokens", WINE, ids=[f"wine-{k}" for k in range(len(WINE))])
def test_wine_encodings_decode_to_the_same_program(text: str, tokens: list[int]) -> None:
    decoded = bytecode.decode(tokens)
    assert decoded.statements == parse(text).statements
    assert decoded.version is not None and decoded.version.minor == tokens[0] & 0xFF
    # the disassembly is text that assembles to the same tokens
    assert bytecode.encode(parse(format_program(decoded))) == tokens


@pytest.mark.parametrize("text,code", WINE_FAILURES)
def test_wine_failures_are_rejected(text: str, code: str) -> None:
    with pytest.raises(ShaderError) as err:
        assemble(text)
    assert code in [d.code for d in err.value.diagnostics]


#: Wine asm.c failure_test shaders 22 and 32 (ps_1_3), and the same registers in ps_1_1 and ps_1_4's
#: own limits: register numbers the version lacks.
OUT_OF_RANGE: list[tuple[str, tuple[int, int], str]] = [
    ("ps_1_3\nmov r5, r0\n", (2, 5), "r5: no such temporary register; r0-r1 exist in ps.1.3"),  # shader 22
    ("ps_1_3\ntex t5\n", (2, 5), "t5: no such texture register; t0-t3 exist in ps.1.3"),  # shader 32
    ("ps_1_1\ntex t0\nmov r5, t0\n", (3, 5), "r5: no such temporary register; r0-r1 exist in ps.1.1"),
    ("ps_1_1\ntex t4\n", (2, 5), "t4: no such texture register; t0-t3 exist in ps.1.1"),
    ("ps.1.4\nmov r0, c8\n", (2, 9), "c8: no such constant register; c0-c7 exist in ps.1.4"),
]


@pytest.mark.parametrize("text,at,message", OUT_OF_RANGE)
def test_skipping_validation_still_refuses_registers_the_version_lacks(text: str, at: tuple[int, int],
                                                                       message: str) -> None:
    """Wine's ``dlls/d3dcompiler_43/tests/asm.c`` ``failure_test`` assembles shaders 22 (``ps_1_3``
    ``mov r5, r0``) and 32 (``ps_1_3`` ``tex t5``) with D3DCOMPILE_SKIP_VALIDATION and expects
    D3DXERR_INVALIDDATA: a register number outside the version's register file is an assembler error,
    not a validation error, so ``assemble(validate=False)`` refuses it too, with the validator's V210."""
    with pytest.raises(ShaderError) as err:
        assemble(text, "x.psh", validate=False)
    [d] = err.value.diagnostics
    assert (d.code, d.line, d.col) == ("V210", *at) and message in d.message
    # a rule validation alone enforces is still skipped: the program comes back with its diagnostics
    shader = assemble("ps_1_3\ntex t0\ntex t0\nmov r0, t0\n", validate=False)
    assert not shader.valid and shader.to_tokens()[0] == 0xFFFF0103


def _asm_no_validate_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                             text: str) -> tuple[Path, list[str]]:
    """``ps14 asm --no-validate`` of ``text``: exit 1, nothing written; the listing's path and the
    diagnostic's three lines (head, source line, caret)."""
    from ps14.cli import main

    src = tmp_path / "x.psh"
    src.write_text(text)
    out = tmp_path / "x.bin"
    assert main(["asm", str(src), "--no-validate", "-o", str(out)]) == 1
    assert not out.exists()
    lines = capsys.readouterr().err.strip().split("\n")
    assert len(lines) == 3, lines
    return src, lines


@pytest.mark.parametrize("text,at,message", OUT_OF_RANGE)
def test_asm_no_validate_refuses_registers_the_version_lacks(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                             text: str, at: tuple[int, int], message: str) -> None:
    """``ps14 asm --no-validate`` (D3DCOMPILE_SKIP_VALIDATION) refuses Wine asm.c failure_test shaders
    22 and 32 as D3DAssemble does: exit 1, file:line:col, the source line and a caret, nothing written."""
    src, (head, line, caret) = _asm_no_validate_refused(tmp_path, capsys, text)
    assert head == f"{src}:{at[0]}:{at[1]}: error V210: {message}"
    assert line.strip() == text.splitlines()[at[0] - 1].strip()
    assert caret.strip() == "^^" and caret.index("^") - 4 == at[1] - 1


def test_tex_and_texld_share_a_code_the_version_says_which() -> None:
    assert bytecode.decode([0xFFFF0101, 0x42, 0xB00F0000, END]).statements[0].opcode == "tex"
    assert bytecode.decode([0xFFFF0104, 0x42, 0x800F0000, 0xB0E40000, END]).statements[0].opcode == "texld"
    with pytest.raises(ShaderError, match="B304.*ps_1_1"):
        bytecode.decode([0xFFFF0101, 0x53, 0xB00F0001, 0xB0E40000, END])  # texdp3tex is ps_1_2 on
    with pytest.raises(ShaderError, match="B304.*ps_1_4"):
        bytecode.decode([0xFFFF0104, 0x43, 0xB00F0001, 0xB0E40000, END])  # texbem is not ps_1_4


def test_disassembly_names_the_version() -> None:
    tokens = WINE_PS_1_3[17][1]
    assert format_program(bytecode.decode(tokens)).split("\n")[0] == "ps.1.3"
    assert bytecode.format_hex(tokens).split("\n")[0].endswith("// ps.1.3")


def test_hex_listing_of_an_empty_program_names_its_version() -> None:
    assert bytecode.format_hex([0xFFFF0102, END]) == "0xffff0102,  // ps.1.2\n0x0000ffff   // end\n"


def test_both_spellings() -> None:
    for spelling in ("ps.1.2", "ps_1_2", "PS_1_2"):
        shader = assemble(f"{spelling}\ntex t0\ntexdp3tex t1, t0_bx2\nmov r0, t1\n")
        assert shader.to_tokens()[0] == 0xFFFF0102


# -- the rules of each version ------------------------------------------------------------------------

VALID_1X = [
    "ps.1.1\ntex t0\ntex t1\nmul r0, t0, t1\n",
    "ps.1.1\ntex t0\nadd r0.rgb, t0, v0\n+mov r0.a, t0\n",
    "ps.1.1\ndef c0, 0.5, 0.5, 0.5, 1\ntexcoord t0\nmov r0, t0\ncnd r0, r0.a, c0, v0\n",
    "ps.1.1\ntex t0\ntexbem t1, t0\nmov r0, t1\n",
    "ps.1.1\ntex t0\ntexbeml t1, t0\ntexreg2gb t2, t1\ntexreg2ar t3, t1\nadd r0, t2, t3\n",
    "ps.1.1\ntex t0\ntexm3x3pad t1, t0_bx2\ntexm3x3pad t2, t0_bx2\ntexm3x3spec t3, t0_bx2, c0\nmov r0, t3\n",
    "ps.1.1\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3vspec t3, t0\nmov r0, t3\n",
    "ps.1.1\ntex t0\ntexm3x2pad t1, t0\ntexm3x2tex t2, t0\nmul_x2 r0, t2, t0.a\n",
    "ps.1.1\ntexkill t0\nmov r0, v0\n",
    "ps.1.1\ntex t0\nmul r1.a, t0.b, v0.b\nmov r0, t0\nmov_d2 r0.a, r1.a\nnop\n",
    "ps.1.2\ntex t0\ntexreg2rgb t1, t0_bx2\ndp4 r1, t1, c0\ncmp r0, r1, t1, c1\n",
    "ps.1.2\ntex t0\ntexdp3 t1, t0\ntexdp3tex t2, t0\nlrp r0, t1, t2, v0\n",
    "ps.1.2\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3 t3, t0\nmov t3, t3\nmov r0, t3\n",
    "ps.1.3\ntex t0\ntexm3x2pad t1, t0\ntexm3x2depth t2, t0\nmov r0, t0\n",
    "ps.1.3\ntex t0\ntex t1\ntex t2\ntex t3\nmad r0, t0, t1, t2\nmul r1, t3, v1\nadd r0, r0, r1\n",
    "ps.1.3\ntex t0\ndp3_sat r0, t0_bx2, v0_bx2\n",
    "ps.1.3\n" + "dp4 r0, v0, c0\n" * 4,
    "ps.1.2\ntex t0\ntexbem t1, t0_bx2\ntexbeml t2, t0\nmul r0, t1, t2\n",
]


@pytest.mark.parametrize("text", VALID_1X)
def test_valid_listings(text: str) -> None:
    assert validate(text) == []
    shader = assemble(text)
    assert bytecode.decode(shader.to_tokens()).statements == shader.program.statements


INVALID_1X = [
    ("ps.1.1\ntex t0\ndp4 r0, t0, c0\n", "P102"),  # dp4 is ps.1.2 on
    ("ps.1.1\ntex t0\ncmp r0, t0, c0, c1\n", "P102"),  # cmp is ps.1.2 on
    ("ps.1.1\ntex t0\ntexdp3 t1, t0\nmov r0, t1\n", "P102"),
    ("ps.1.2\ntex t0\ntexm3x2pad t1, t0\ntexm3x2depth t2, t0\nmov r0, t0\n", "P102"),  # ps.1.3 only
    ("ps.1.1\ntexld r0, t0\n", "P102"),
    ("ps.1.1\nphase\nmov r0, v0\n", "P102"),
    ("ps.1.1\nmov r2, v0\nmov r0, v0\n", "V210"),
    ("ps.1.1\nmov r0, t4\n", "V210"),
    ("ps.1.1\nmov r0, c8\n", "V210"),
    ("ps.1.1\nmov v0, c0\nmov r0, c0\n", "V211"),
    ("ps.1.1\ntex r0\n", "V211"),
    ("ps.1.1\ntex t0\ntexkill r0\nmov r0, t0\n", "V211"),
    ("ps.1.1\ntex t0\ntexbem t1, c0\nmov r0, t1\n", "V250"),
    ("ps.1.1\ntex t0\ntex t1\ntex t2\ntexm3x3spec t3, t0, t1\nmov r0, t3\n", "V250"),
    ("ps.1.1\ntex t0\ntexbem t1, t0_bx2\nmov r0, t1\n", "V242"),  # _bx2 here from ps.1.2 on
    ("ps.1.1\ntex t0\ntexbem t1, t0\nadd r0, t1, t0\n", "V277"),  # Microsoft Learn, texbem - ps
    ("ps.1.1\ntex t0\ntexbem t1, -t0\nmov r0, t1\n", "V242"),
    ("ps.1.1\ntex t0\ntex_x2 t1\nmov r0, t1\n", "V241"),
    ("ps.1.1\ntex t0.rgb\nmov r0, t0\n", "V253"),
    ("ps.1.1\ntex t0\nmov r0, t0\ndp3 r0.a, t0, v0\n", "V247"),  # dp3 is a vector-pipe instruction
    ("ps.1.1\ntex t0\nmov r0, t0.g\n", "V244"),
    ("ps.1.1\ntex t0\nmov r0, t0.b\n", "V244"),  # .b only into .a
    ("ps.1.1\ntex t0\nmov r0, t0.xyzw\nmov r0, t0.wzyx\n", "V244"),
    ("ps.1.1\nmul r0, v0, v1\nmad r0, c0, c1, c2\n", "V214"),  # three constants, two read ports
    ("ps.1.1\ntex t0\ntex t1\ntex t2\nmad r0, t0, t1, t2\n", "V214"),  # t: 2 ports in 1.1
    ("ps.1.1\ntex t0\nmov r0.rgb, t0\n+mov r0.a, t0\nmul r0, t0, r0\n+mov r0.a, t0\n", "V232"),
    ("ps.1.1\ntex t0\ntex t1\ntex t2\ntex t3\ntexcoord t3\nmov r0, t0\n", "V264"),
    ("ps.1.1\ntex t0\nmov r0, t0\ntex t1\n", "V221"),
    ("ps.1.1\n" + "mov r0, v0\n" * 9, "V223"),
    ("ps.1.2\n" + "dp4 r0, v0, c0\n" * 4 + "mov r0, v0\n", "V223"),  # dp4 takes two slots in 1.2-1.3
    ("ps.1.3\n" + "dp4 r0, v0, c0\n" * 5, "V249"),
    ("ps.1.2\nmov r0, v0\ncmp r0, r0, v0, v1\n", "V257"),
    ("ps.1.1\nmov r0, t0\n", "V270"),
    ("ps.1.1\ntex t0\nmov r0.rgb, t0\nmov r0.a, r0\n", "V270"),
    ("ps.1.1\ntex t1\nmov r1, t1\n", "V275"),
    ("ps.1.1\nmov r0, v0\ndef c0, 1, 1, 1, 1\n", "V205"),
    ("ps.1.1\ntex t0\ntexm3x3tex t1, t0\nmov r0, t1\n", "V267"),
    ("ps.1.1\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\nmov r0, t0\n", "V267"),
    ("ps.1.1\ntex t0\ntex t1\ntexm3x2pad t2, t0\ntexm3x2tex t3, t1\nmov r0, t3\n", "V268"),
]


@pytest.mark.parametrize("text,code", INVALID_1X)
def test_invalid_listings(text: str, code: str) -> None:
    codes = [d.code for d in validate(text)]
    assert code in codes, codes


def test_language_options_apply_to_ps1x_pairs() -> None:
    from ps14.options import LanguageOptions

    text = "ps.1.1\ntex t0\nmov r0.rgb, t0\n+mov r1.a, t0\nmov r0.a, r1\n"
    assert validate(text) == []
    text = "ps.1.1\ntex t0\nmov r0, t0\nmov r1.rgb, t0\n+mov r1, t0\n"
    assert "V232" in [d.code for d in validate(text)]
    assert validate(text, options=LanguageOptions(coissue_masks="any")) == []  # the options reach ps.1.1


def test_ps14_instruction_in_ps11_names_the_versions() -> None:
    [d] = validate("ps.1.1\ntexld r0, t0\n")
    assert d.code == "P102" and "ps.1.4 instruction, not ps.1.1" in d.message and "'tex'" in d.message
    [d] = validate("ps.1.4\ntex r0\n")
    assert "ps.1.1-1.3 instruction, not ps.1.4" in d.message and "did you mean 'texld'" in d.message


@pytest.mark.parametrize("text", [
    "ps_2_0\ndcl t0\ndcl_2d s0\ntexld r0, t0, s0\nmov oC0, r0\n",
    "ps.3.0\ndcl_texcoord0 v0\nmov oC0, v0\n",
    "ps_2_x\nmov r0, c0\n",
    "ps_3_sw\nmov r0, c0\n",
    "vs.1.1\ndcl_position v0\nm4x4 oPos, v0, c0\n",
    "vs_2_0\nmov oPos, v0\n",
    "ps.1.0\ntex t0\nmov r0, t0\n",
])
def test_unsupported_version_is_one_diagnostic_naming_it(text: str) -> None:
    diags = validate(text)
    assert [(d.code, d.line, d.col) for d in diags] == [("V202", 1, 1)]
    assert diags[0].message.startswith(f"'{text.split(chr(10))[0]}'")


def test_unsupported_version_names_its_number() -> None:
    assert "pixel shader 3.sw" in validate("ps_3_sw\nmov r0, c0\n")[0].message
    assert "pixel shader 2.0" in validate("ps.2.0\nmov r0, c0\n")[0].message


def test_version_rules_are_in_the_table() -> None:
    assert [isa.VERSIONS[m].version_token for m in (1, 2, 3, 4)] == [0xFFFF0101, 0xFFFF0102, 0xFFFF0103,
                                                                     0xFFFF0104]
    assert {m: isa.VERSIONS[m].registers["t"].read_ports for m in (1, 2, 3, 4)} == {1: 2, 2: 3, 3: 3, 4: 1}
    assert sorted(isa.opcodes_for(1)) == sorted([
        "add", "cnd", "def", "dp3", "lrp", "mad", "mov", "mul", "nop", "sub", "tex", "texbem", "texbeml",
        "texcoord", "texkill", "texm3x2pad", "texm3x2tex", "texm3x3pad", "texm3x3spec", "texm3x3tex",
        "texm3x3vspec", "texreg2ar", "texreg2gb"])
    assert set(isa.opcodes_for(2)) - set(isa.opcodes_for(1)) == {
        "cmp", "dp4", "texdp3", "texdp3tex", "texm3x3", "texreg2rgb"}
    assert set(isa.opcodes_for(3)) - set(isa.opcodes_for(2)) == {"texm3x2depth"}
    assert set(isa.OPCODES) == set(isa.opcodes_for(4))


# -- round trip over random valid programs ------------------------------------------------------------

@given(ps1x_programs())
def test_round_trip_assemble_encode_disassemble(text: str) -> None:
    assert validate(text) == [], text
    tokens = assemble(text).to_tokens()
    decoded = bytecode.decode(tokens)
    assert validate(format_program(decoded)) == []
    assert assemble(format_program(decoded)).to_tokens() == tokens
    assert decoded.statements == parse(text).statements


# -- the command line ---------------------------------------------------------------------------------

def test_ops_lists_one_version(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    assert main(["ops", "--version", "ps_1_1"]) == 0
    out = capsys.readouterr().out
    names = {line.split()[0] for line in out.splitlines()[2:]}
    assert names == set(isa.opcodes_for(1))
    assert out.startswith("ps.1.1: registers r0-r1") and "t0-t3 (2 read ports)" in out
    assert main(["ops"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in isa.ALL_OPCODES) and "ps.1.2-1.3" in out


def test_ops_refuses_an_unknown_version(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(["ops", "--version", "2.0"])
    assert exit_info.value.code == 2 and "1.1, 1.2, 1.3 or 1.4" in capsys.readouterr().err


def test_check_codes_lists_the_ps1x_rules(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    assert main(["check", "--codes"]) == 0
    out = capsys.readouterr().out
    for code in ("V246", "V247", "V248", "V263", "V264", "V265", "V266", "V267", "V268", "V269"):
        assert f"{code}  " in out


def test_disasm_of_ps13_bytecode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    text, tokens = WINE_PS_1_3[19]  # texm3x3spec
    path = tmp_path / "spec.bin"
    path.write_bytes(bytecode.to_bytes(tokens))
    assert main(["disasm", str(path)]) == 0
    out = capsys.readouterr().out
    assert out == "ps.1.3\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3spec t3, t0, c0\n"
    assert main(["disasm", str(path), "--hex"]) == 0
    assert "0x0000004c, 0xb00f0003, 0xb0e40000, 0xa0e40000" in capsys.readouterr().out


@pytest.mark.parametrize("text", ["vs.1.1\nmov oPos, v0\n", "ps_2_0\nmov r0, c0\n"])
def test_asm_no_validate_names_an_unsupported_version_where_it_is(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                  text: str) -> None:
    """A version ps14 does not run has no encoding, so ``--no-validate`` refuses it with V202 at the
    version line (file:line:col, the line, a caret), as the validating path does; nothing written."""
    src, (head, line, caret) = _asm_no_validate_refused(tmp_path, capsys, text)
    version = text.split()[0]
    assert head.startswith(f"{src}:1:1: error V202: '{version}'")
    assert line.strip() == version and caret.strip() == "^" * len(version)

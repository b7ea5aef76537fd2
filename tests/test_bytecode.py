"""ps14.bytecode: token encodings, native encodings, decode errors, fuzzing and round trips.

Token comments use the layout of spec/ps14.md section 10: dst = bit31 | type<<28 | mask<<16 | resmod<<20 |
shift<<24 | index; src = bit31 | type<<28 | swizzle<<16 | srcmod<<24 | index. Types: TEMP r 0 (0x8...),
INPUT v 1 (0x9...), CONST c 2 (0xa...), TEXTURE t 3 (0xb...). Swizzle e4 = identity xyzw.
"""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ps14 import bytecode, isa
from ps14.cli import main
from ps14.diagnostics import ShaderError
from ps14.parse import parse
from ps14.tree import Define, Instruction, format_program
from tests.strategies import hostile_floats, valid_program_parts, valid_programs

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = sorted((ROOT / "programs").rglob("*.psh"))
#: Example counts come from the hypothesis profile (tests/conftest.py; PS14_HYPOTHESIS=thorough for more).
FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])

VERSION = 0xFFFF0104  # ps_1_4: 0xFFFF = pixel shader, major 1, minor 4
END = 0x0000FFFF

# Each listing with its tokens between the version and end tokens, every token explained.
LISTINGS: dict[str, tuple[str, list[int]]] = {
    "every arithmetic opcode": ("""
mov r0, c0
add r1, r0, v0
sub r2, r1, r0
mad r3, r0, r1, r2
mul r4, r0, r1
dp3 r5, r0, r1
dp4 r0, r1, r2
lrp r1, r0, r1, r2
cnd r2, r0, r1, r2
cmp r3, r0, r1, r2
nop
""", [
        0x00000001,  # mov opcode 0x01
        0x800f0000,  # dst: bit31, TEMP(0), mask xyzw (0xf<<16), r0
        0xa0e40000,  # src: bit31, CONST(2<<28), swizzle e4, no modifier, c0
        0x00000002,  # add opcode 0x02
        0x800f0001,  # dst r1, mask xyzw
        0x80e40000,  # src r0, identity
        0x90e40000,  # src: INPUT(1<<28) v0, identity
        0x00000003,  # sub opcode 0x03
        0x800f0002,  # dst r2
        0x80e40001,  # src r1
        0x80e40000,  # src r0
        0x00000004,  # mad opcode 0x04
        0x800f0003,  # dst r3
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x00000005,  # mul opcode 0x05
        0x800f0004,  # dst r4
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x00000008,  # dp3 opcode 0x08
        0x800f0005,  # dst r5
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x00000009,  # dp4 opcode 0x09
        0x800f0000,  # dst r0
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x00000012,  # lrp opcode 0x12
        0x800f0001,  # dst r1
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x00000050,  # cnd opcode 0x50
        0x800f0002,  # dst r2
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x00000058,  # cmp opcode 0x58
        0x800f0003,  # dst r3
        0x80e40000,  # src r0
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x00000000,  # nop opcode 0x00, no operands
    ]),
    "texture instructions and phase": ("""
texld r0, t0
texcrd r1.rgb, t1.xyz
texcrd r2.rg, t2_dw.xyw
texld r3, t3.xyw
texld r4, t4_dw.xyw
bem r1.rg, c0, r0
phase
texld r5, r1_dz
texld r2, r2.xyz
texkill t0
texdepth r5
""", [
        0x00000042,  # texld = D3DSIO_TEX 0x42 (dst + src in 1.4)
        0x800f0000,  # dst r0, mask xyzw
        0xb0e40000,  # src: TEXTURE(3<<28) t0, identity
        0x00000040,  # texcrd = D3DSIO_TEXCOORD 0x40
        0x80070001,  # dst r1, mask xyz (0x7<<16)
        0xb0a40001,  # src t1, swizzle .xyz = x,y,z,z = 0b10100100 = 0xa4
        0x00000040,  # texcrd
        0x80030002,  # dst r2, mask xy (0x3<<16)
        0xbaf40002,  # src: TEXTURE(0xb...) t2 | DW (0x0a<<24), swizzle .xyw = x,y,w,w = 0b11110100 = 0xf4
        0x00000042,  # texld
        0x800f0003,  # dst r3
        0xb0f40003,  # src t3, swizzle .xyw 0xf4
        0x00000042,  # texld
        0x800f0004,  # dst r4
        0xbaf40004,  # src t4, TEXTURE(0xb...) | DW (0x0a<<24), swizzle 0xf4
        0x00000059,  # bem opcode 0x59
        0x80030001,  # dst r1, mask xy
        0xa0e40000,  # src c0
        0x80e40000,  # src r0
        0x0000fffd,  # phase marker, no operands
        0x00000042,  # texld
        0x800f0005,  # dst r5
        0x89e40001,  # src r1, DZ (9<<24), identity
        0x00000042,  # texld
        0x800f0002,  # dst r2
        0x80a40002,  # src r2, swizzle .xyz 0xa4
        0x00000041,  # texkill opcode 0x41: one (destination-form) token, no source
        0xb00f0000,  # dst-form: TEXTURE(3<<28) t0, mask xyzw
        0x00000057,  # texdepth opcode 0x57: dst token only
        0x800f0005,  # dst r5, mask xyzw
    ]),
    "every source modifier": ("""
mad r0, -r1, r2_bias, -r3_bias
mad r0, r1_bx2, -r2_bx2, 1-r3
mad r0, r1_x2, -r2_x2, r3
""", [
        0x00000004,  # mad
        0x800f0000,  # dst r0
        0x81e40001,  # src r1, NEG (1<<24)
        0x82e40002,  # src r2, BIAS (2<<24)
        0x83e40003,  # src r3, BIASNEG (3<<24)
        0x00000004,  # mad
        0x800f0000,  # dst r0
        0x84e40001,  # src r1, SIGN = _bx2 (4<<24)
        0x85e40002,  # src r2, SIGNNEG = -_bx2 (5<<24)
        0x86e40003,  # src r3, COMP = 1- (6<<24)
        0x00000004,  # mad
        0x800f0000,  # dst r0
        0x87e40001,  # src r1, X2 (7<<24)
        0x88e40002,  # src r2, X2NEG (8<<24)
        0x80e40003,  # src r3, NONE (0)
    ]),
    "every shift and saturate": ("""
mov_x2 r0, r1
mov_x4 r0, r1
mov_x8 r0, r1
mov_d2 r0, r1
mov_d4 r0, r1
mov_d8 r0, r1
mov_sat r0, r1
mov_x2_sat r0, r1
mov_d8_sat r0, r1
""", [
        0x00000001, 0x810f0000,  # mov; dst r0, shift x2 = 1<<24
        0x80e40001,              # src r1
        0x00000001, 0x820f0000,  # mov; dst r0, shift x4 = 2<<24
        0x80e40001,              # src r1
        0x00000001, 0x830f0000,  # mov; dst r0, shift x8 = 3<<24
        0x80e40001,              # src r1
        0x00000001, 0x8f0f0000,  # mov; dst r0, shift d2 = -1 = 0xf<<24
        0x80e40001,              # src r1
        0x00000001, 0x8e0f0000,  # mov; dst r0, shift d4 = -2 = 0xe<<24
        0x80e40001,              # src r1
        0x00000001, 0x8d0f0000,  # mov; dst r0, shift d8 = -3 = 0xd<<24
        0x80e40001,              # src r1
        0x00000001, 0x801f0000,  # mov; dst r0, result modifier saturate = 1<<20
        0x80e40001,              # src r1
        0x00000001, 0x811f0000,  # mov; dst r0, shift x2 (1<<24) | saturate (1<<20)
        0x80e40001,              # src r1
        0x00000001, 0x8d1f0000,  # mov; dst r0, shift d8 (0xd<<24) | saturate (1<<20)
        0x80e40001,              # src r1
    ]),
    "write masks": ("""
mov r0.r, c0
mov r0.g, c0
mov r0.b, c0
mov r0.a, c0
mov r0.rb, c0
mov r0.xyw, c0
mov r0.yzw, c0
mov r0.rgba, c0
""", [
        0x00000001, 0x80010000, 0xa0e40000,  # mov; dst r0 mask x (1<<16); src c0
        0x00000001, 0x80020000, 0xa0e40000,  # mov; dst r0 mask y (2<<16); src c0
        0x00000001, 0x80040000, 0xa0e40000,  # mov; dst r0 mask z (4<<16); src c0
        0x00000001, 0x80080000, 0xa0e40000,  # mov; dst r0 mask w (8<<16); src c0
        0x00000001, 0x80050000, 0xa0e40000,  # mov; dst r0 mask x|z (5<<16); src c0
        0x00000001, 0x800b0000, 0xa0e40000,  # mov; dst r0 mask x|y|w (0xb<<16); src c0
        0x00000001, 0x800e0000, 0xa0e40000,  # mov; dst r0 mask y|z|w (0xe<<16); src c0
        0x00000001, 0x800f0000, 0xa0e40000,  # mov; dst r0 mask xyzw (0xf<<16); src c0
    ]),
    "swizzles": ("""
mad r0, r1.r, r2.g, r3.b
mad r0, r1.a, c7.x, r3.wzyx
texcrd r4.xyz, t5.xyw
""", [
        0x00000004,  # mad
        0x800f0000,  # dst r0
        0x80000001,  # src r1, .r replicate x,x,x,x = 0x00
        0x80550002,  # src r2, .g replicate y,y,y,y = 0b01010101 = 0x55
        0x80aa0003,  # src r3, .b replicate z,z,z,z = 0b10101010 = 0xaa
        0x00000004,  # mad
        0x800f0000,  # dst r0
        0x80ff0001,  # src r1, .a replicate w,w,w,w = 0xff
        0xa0000007,  # src c7 (CONST), .x replicate 0x00
        0x801b0003,  # src r3, .wzyx = 3,2,1,0 = 0b00011011 = 0x1b (parses; validation rejects)
        0x00000040,  # texcrd
        0x80070004,  # dst r4 mask xyz
        0xb0f40005,  # src t5 .xyw 0xf4
    ]),
    "co-issue": ("""
dp3 r0.rgb, r1, r2
+mul r0.a, r1, c2
mul r1.rg, r2, r3
+add_sat r4.a, -r1, c0
""", [
        0x00000008,  # dp3, co-issue bit clear (first half)
        0x80070000,  # dst r0 mask xyz
        0x80e40001,  # src r1
        0x80e40002,  # src r2
        0x40000005,  # mul, bit 30 = co-issue (0x40000000) | opcode 0x05
        0x80080000,  # dst r0 mask w
        0x80e40001,  # src r1
        0xa0e40002,  # src c2
        0x00000005,  # mul
        0x80030001,  # dst r1 mask xy
        0x80e40002,  # src r2
        0x80e40003,  # src r3
        0x40000002,  # add, co-issue bit 30 | opcode 0x02
        0x80180004,  # dst r4, mask w (8<<16) | saturate (1<<20)
        0x81e40001,  # src r1 NEG
        0xa0e40000,  # src c0
    ]),
    "def with negative and fractional floats": ("""
def c0, 1, -1, 0.5, -0.25
def c7, 0.1, -0, 0.125, -0.75
mov r0, c7
""", [
        0x00000051,  # def opcode 0x51
        0xa00f0000,  # dst c0 (CONST 2<<28), mask xyzw
        0x3f800000,  # 1.0f
        0xbf800000,  # -1.0f
        0x3f000000,  # 0.5f
        0xbe800000,  # -0.25f
        0x00000051,  # def
        0xa00f0007,  # dst c7
        0x3dcccccd,  # 0.1f rounded to nearest float32
        0x80000000,  # -0.0f: only the sign bit
        0x3e000000,  # 0.125f
        0xbf400000,  # -0.75f
        0x00000001,  # mov
        0x800f0000,  # dst r0
        0xa0e40007,  # src c7
    ]),
}

# Wine's dlls/d3dcompiler_43/tests/asm.c, ps_1_4_test (checked against native D3DAssemble with
# D3DCOMPILE_SKIP_VALIDATION): listing -> tokens between version and end.
NATIVE: list[tuple[str, list[int]]] = [
    ("mov r0, r1", [0x00000001, 0x800f0000, 0x80e40001]),
    ("mov r0, r5", [0x00000001, 0x800f0000, 0x80e40005]),
    ("mov r0, c7", [0x00000001, 0x800f0000, 0xa0e40007]),
    ("mov r0, v1", [0x00000001, 0x800f0000, 0x90e40001]),
    ("phase", [0x0000fffd]),
    ("texcrd r0, t0", [0x00000040, 0x800f0000, 0xb0e40000]),
    ("texcrd r4, t3", [0x00000040, 0x800f0004, 0xb0e40003]),
    ("texcrd_sat r4, t3", [0x00000040, 0x801f0004, 0xb0e40003]),
    ("texld r0, t0", [0x00000042, 0x800f0000, 0xb0e40000]),
    ("texld r1, t4", [0x00000042, 0x800f0001, 0xb0e40004]),
    ("texld r5, r0", [0x00000042, 0x800f0005, 0x80e40000]),
    ("texld r5, c0", [0x00000042, 0x800f0005, 0xa0e40000]),  # assembles; validation fails
    ("texld r5, r2_dz", [0x00000042, 0x800f0005, 0x89e40002]),
    ("bem r1.rg, c0, r0", [0x00000059, 0x80030001, 0xa0e40000, 0x80e40000]),
    ("texdepth r5", [0x00000057, 0x800f0005]),
    ("add r0, r1, r2_bx2", [0x00000002, 0x800f0000, 0x80e40001, 0x84e40002]),
    ("add_x4 r0, r1, r2", [0x00000002, 0x820f0000, 0x80e40001, 0x80e40002]),
    ("add r0.rgb, r1, r2\n+add r0.a, r1, r2",
     [0x00000002, 0x80070000, 0x80e40001, 0x80e40002, 0x40000002, 0x80080000, 0x80e40001, 0x80e40002]),
    ("texdepth_x2 r5", [0x00000057, 0x810f0005]),
    ("bem_d2 r1, c0, r0", [0x00000059, 0x8f0f0001, 0xa0e40000, 0x80e40000]),
]


def asm(text: str) -> list[int]:
    return bytecode.encode(parse(text))


class TestEncode:
    @pytest.mark.parametrize("name", list(LISTINGS))
    def test_listing_tokens(self, name: str) -> None:
        body, expected = LISTINGS[name]
        got = asm("ps.1.4\n" + body)
        assert [hex(t) for t in got] == [hex(t) for t in [VERSION, *expected, END]]

    @pytest.mark.parametrize("body,expected", NATIVE, ids=[n[0].replace("\n", " ") for n in NATIVE])
    def test_native_encoding(self, body: str, expected: list[int]) -> None:
        for version in ("ps_1_4", "ps.1.4"):
            assert asm(f"{version}\n{body}\n") == [VERSION, *expected, END]

    def test_listings_cover_every_opcode_and_modifier(self) -> None:
        programs = [parse("ps.1.4\n" + body) for body, _ in LISTINGS.values()]
        stmts = [s for p in programs for s in p.statements]
        opcodes = {s.opcode for s in stmts if isinstance(s, Instruction)} | {"def", "phase"}
        assert opcodes == set(isa.OPCODES)
        mods = {src.modifier for s in stmts if isinstance(s, Instruction) for src in s.sources}
        assert mods == set(isa.SOURCE_MODIFIERS)
        shifts = {s.shift for s in stmts if isinstance(s, Instruction)}
        assert shifts == set(isa.SHIFT_TEXT) | {0}

    def test_defs_stay_where_written(self) -> None:
        tokens = asm("ps.1.4\nmov r0, c0\ndef c1, 0, 0, 0, 0\n")
        assert tokens[1] == isa.OPCODES["mov"].token and tokens[4] == isa.OPCODES["def"].token

    def test_aliases_encode_as_their_codes(self) -> None:
        assert asm("ps.1.4\ntexld r0, r1_db\n") == asm("ps.1.4\ntexld r0, r1_dz\n")
        assert asm("ps.1.4\ntexld r0, t1_da.rga\n") == asm("ps.1.4\ntexld r0, t1_dw.xyw\n")

    def test_other_versions_are_refused(self) -> None:
        # ps_1_1-1_3 encode (tests/test_ps1x_asm.py); ps_2_0 and vertex shaders do not.
        with pytest.raises(ShaderError, match="B320.*ps_2_0"):
            asm("ps.2.0\nmov r0, r1\n")
        with pytest.raises(ShaderError, match="B320.*vs_1_1"):
            asm("vs.1.1\nmov r0, r1\n")

    def test_register_number_too_large(self) -> None:
        with pytest.raises(ShaderError, match="B320"):
            asm("ps.1.4\nmov r0, c2048\n")

    def test_to_bytes_is_little_endian(self) -> None:
        assert bytecode.to_bytes([VERSION, END]) == bytes([0x04, 0x01, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0])


def stream(*tokens: int) -> list[int]:
    return [VERSION, *tokens, END]


class TestDecodeErrors:
    """Each B3xx code on a crafted stream; the message names the token index and value."""

    @pytest.mark.parametrize("data,code,words", [
        (b"", "B300", "no bytes"),
        ([], "B300", "no tokens"),
        ("// nothing\n", "B300", "no hex"),
        (b"\x04\x01\xff\xff\xff", "B301", "5 bytes"),
        ("0xffff0104, banana", "B302", "'banana'"),
        ([0xFFFF0100, END], "B303", "ps_1_0"),
        ([0xFFFE0101, END], "B303", "vs_1_1"),
        ([0xFFFF0200, END], "B303", "ps_2_0"),
        ([0x12345678, END], "B303", "not a shader version"),
        (stream(0x00000006, 0x800F0000, 0x80E40001), "B304", "token 1 (0x00000006): unknown opcode"),
        ([VERSION, 0x00000001, 0x800F0000], "B305", "truncated"),
        ([VERSION, 0x0002FFFE, 0], "B305", "comment"),
        ([VERSION, 0x00000000], "B306", "without the end token"),
        ([VERSION, END, 0], "B307", "token 2 (0x00000000): 1 token(s) after the end"),
        (stream(0x00000001, 0x800F0000, 0xC0E40001), "B308", "token 3 (0xc0e40001): register type 4"),
        (stream(0x00000001, 0x800F0000, 0x80E40801), "B308", "register type 8"),
        (stream(0x00000001, 0x000F0000, 0x80E40001), "B309", "bit 31"),
        (stream(0x00000001, 0x800F0000, 0x80E42001), "B309", "relative addressing"),
        (stream(0x00000001, 0x802F0000, 0x80E40001), "B310", "result modifier"),
        (stream(0x00000001, 0x840F0000, 0x80E40001), "B310", "shift 0x4"),
        (stream(0x00000001, 0x800F0000, 0x8BE40001), "B311", "source modifier 11"),
        (stream(0x02000001, 0x800F0000, 0x80E40001), "B312", "bits 0x02000000"),
        (stream(0x40000000), "B312", "co-issue bit on 'nop'"),
        (stream(0x800F0000), "B312", "parameter token"),
        (stream(0x00000001, 0x80000000, 0x80E40001), "B313", "empty write mask"),
        (stream(0x00000051, 0xA0030000, 0, 0, 0, 0), "B313", "full mask"),
        (stream(0x00000051, 0xA00F0000, 0x7F800000, 0, 0, 0), "B314", "token 3 (0x7f800000)"),
        ([VERSION, -1, END], "B315", "not a DWORD"),
        ([VERSION, 1.5, END], "B315", "not an integer"),
    ])
    def test_code(self, data: object, code: str, words: str) -> None:
        with pytest.raises(ShaderError) as err:
            bytecode.decode(data)  # type: ignore[arg-type]
        (diag,) = err.value.diagnostics
        assert diag.code == code
        assert words in diag.message
        assert code in bytecode.DECODE_ERRORS
        if code == "B303" and words != "not a shader version":
            # the version first, as the listing's V202 names it; then that the rest is not read
            assert diag.message.startswith(f"{words} bytecode"), diag.message
            assert diag.message.endswith("The rest of the stream is not decoded"), diag.message

    def test_hex_error_points_at_the_word(self) -> None:
        with pytest.raises(ShaderError) as err:
            bytecode.read_hex("0xffff0104,\n0x0000ffff, zz\n", "x.hex")
        (diag,) = err.value.diagnostics
        assert (diag.filename, diag.line, diag.col, diag.end_col) == ("x.hex", 2, 13, 15)


class TestFuzz:
    @given(st.binary(max_size=200))
    @FAST
    def test_random_bytes(self, data: bytes) -> None:
        for blob in (data, bytecode.to_bytes([VERSION]) + data):
            try:
                bytecode.decode(blob)
            except ShaderError:
                pass

    @given(st.lists(st.one_of(st.integers(0, 0xFFFFFFFF), st.sampled_from(
        [END, 0xFFFE, 0x800F0000, 0x80E40001, 0xFFFD, 0x51, 0x42, 0x40000002])), max_size=30))
    @FAST
    def test_random_tokens(self, tokens: list[int]) -> None:
        try:
            program = bytecode.decode([VERSION, *tokens])
        except ShaderError:
            return
        assert bytecode.encode(parse(format_program(program))) == [
            t for t in bytecode.encode(program)]

    @given(valid_programs(), st.data())
    @FAST
    def test_bit_flips(self, text: str, data: st.DataObject) -> None:
        tokens = asm(text)
        k = data.draw(st.integers(0, len(tokens) - 1))
        tokens[k] ^= 1 << data.draw(st.integers(0, 31))
        try:
            bytecode.decode(tokens)
        except ShaderError:
            pass

    @given(st.text(max_size=100))
    @FAST
    def test_random_text(self, text: str) -> None:
        try:
            bytecode.decode(text)
        except ShaderError:
            pass

    @pytest.mark.parametrize("data", [None, 3, object(), [None], [[1]], ["0x1"]])
    def test_odd_objects(self, data: object) -> None:
        with pytest.raises(ShaderError):
            bytecode.decode(data)  # type: ignore[arg-type]


@pytest.mark.parametrize("path", PROGRAMS, ids=[p.name for p in PROGRAMS])
def test_program_files_round_trip(path: Path) -> None:
    """text -> bytecode -> text is a fixed point after one normalisation (format_program)."""
    try:
        program = parse(path.read_text(), str(path))
        tokens = bytecode.encode(program)
    except ShaderError as err:
        pytest.skip(f"has no ps_1_4 bytecode: {err.diagnostics[0].code}")
    if any(d.mask != "xyzw" for d in program.defines):
        pytest.skip("the listing text has no spelling for a def write mask (tree.Define.__str__ drops it)")
    text = format_program(bytecode.decode(tokens))
    assert text == format_program(program)
    assert asm(text) == tokens
    assert format_program(bytecode.decode(asm(text))) == text


class TestRoundTrip:
    @given(valid_programs())
    @FAST
    def test_text_bytecode_text(self, text: str) -> None:
        tokens = asm(text)
        assert format_program(bytecode.decode(tokens)) == text
        assert bytecode.decode(bytecode.to_bytes(tokens)) == bytecode.decode(tokens)

    @given(valid_programs())
    @FAST
    def test_bytecode_text_bytecode(self, text: str) -> None:
        tokens = asm(text)
        assert asm(format_program(bytecode.decode(tokens))) == tokens

    @given(valid_programs())
    @FAST
    def test_hex_round_trip(self, text: str) -> None:
        tokens = asm(text)
        listing = bytecode.format_hex(tokens)
        assert bytecode.read_hex(listing) == tokens
        assert bytecode.decode(listing) == bytecode.decode(tokens)
        assert bytecode.looks_like_bytecode(listing.encode())
        assert bytecode.looks_like_bytecode(bytecode.to_bytes(tokens))
        assert not bytecode.looks_like_bytecode(text.encode())

    @given(valid_programs())
    @FAST
    def test_positions_match_the_parser(self, text: str) -> None:
        """Decoded statements carry the spans the parser gives the canonical text."""
        decoded = bytecode.decode(asm(text))
        parsed = parse(format_program(decoded))
        assert decoded.source == format_program(decoded)
        for k, (d, p) in enumerate(zip(decoded.statements, parsed.statements, strict=True)):
            assert d == p
            assert (d.pos, d.text) == (p.pos, p.text) and d.pos.line == k + 2
            assert d.text == str(d)
            if isinstance(d, Define) and isinstance(p, Define):
                assert d.reg.pos == p.reg.pos
            if isinstance(d, Instruction) and isinstance(p, Instruction):
                if d.dest is not None and p.dest is not None:
                    assert (d.dest.pos, d.dest.mask_pos, d.dest.reg.pos) == (
                        p.dest.pos, p.dest.mask_pos, p.dest.reg.pos)
                for a, b in zip(d.sources, p.sources, strict=True):
                    assert (a.pos, a.selector_pos, a.reg.pos) == (b.pos, b.selector_pos, b.reg.pos)

    def test_comments_are_skipped(self) -> None:
        tokens = asm("ps.1.4\nmov r0, c0\n")
        with_comment = [tokens[0], 0x0002FFFE, 0x42415443, 0x1C, *tokens[1:]]
        assert bytecode.decode(with_comment) == bytecode.decode(tokens)
        assert "comment, 2 DWORD(s)" in bytecode.format_hex(with_comment)

    def test_invalid_programs_round_trip(self) -> None:
        for body in ("texld r5, c0", "texcrd_sat r4, t3", "texld r0.xy, t0", "mov r9, c11.wzyx"):
            text = f"ps.1.4\n{body}\n"
            assert format_program(bytecode.decode(asm(text))) == text


class TestHex:
    TOKENS = [VERSION, 0x00000001, 0x800F0000, 0xA0E40000, END]

    @pytest.mark.parametrize("text", [
        "0xffff0104, 0x00000001, 0x800f0000, 0xa0e40000, 0x0000ffff",
        "ffff0104 00000001\n800f0000 a0e40000 0000ffff\n",
        "const DWORD g_ps[] = { 0xffff0104, 0x00000001, /* mov */ 0x800f0000, 0xa0e40000,\n"
        "  0x0000ffff }; // done\n",
        "#if 0\n//\n// Generated by Microsoft (R) D3DX9 Shader Compiler\n//\n    ps_1_4\n    mov r0, c0\n"
        "#endif\n\nconst DWORD g_ps14_main[] =\n{\n    0xffff0104, 0x00000001, 0x800f0000, 0xa0e40000,\n"
        "    0x0000ffff\n};\n",
        "static const unsigned int shader[5] = {0xFFFF0104u, 0x1, 0x800F0000, 0xA0E40000, 0xFFFF};",
        "0xffff0104,  // ps.1.4\n0x00000001, 0x800f0000, 0xa0e40000,  ; mov r0, c0\n0x0000ffff  // end\n",
    ])
    def test_read_hex_forms(self, text: str) -> None:
        assert bytecode.read_hex(text) == self.TOKENS
        assert bytecode.looks_like_bytecode(text.encode())

    @pytest.mark.parametrize("text", ["ps.1.4\nmov r0, c0\n", "68, 88, 66, 67", "0xffff0104 0x123456789"])
    def test_other_text_is_rejected(self, text: str) -> None:
        with pytest.raises(ShaderError, match="B302"):
            bytecode.read_hex(text)

    def test_format_hex_lines(self) -> None:
        lines = bytecode.format_hex(self.TOKENS).splitlines()
        assert lines[0].startswith("0xffff0104,") and lines[0].endswith("// ps.1.4")
        assert lines[1].startswith("0x00000001, 0x800f0000, 0xa0e40000,")
        assert lines[1].endswith("// mov r0, c0")
        assert lines[2].startswith("0x0000ffff ") and lines[2].endswith("// end")

    def test_looks_like_bytecode(self) -> None:
        assert bytecode.looks_like_bytecode(struct.pack("<I", VERSION))
        assert not bytecode.looks_like_bytecode(b"ps.1.4\n")
        assert not bytecode.looks_like_bytecode(b"\x00\x01")


def test_generated_programs_validate() -> None:
    validate = pytest.importorskip("ps14.validation")

    @given(valid_program_parts())
    @settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
    def check(parts: object) -> None:
        text = parts.text  # type: ignore[attr-defined]
        diags = validate.validate_program(parse(text))
        assert not diags, text + "\n".join(d.render() for d in diags)

    check()


@given(valid_program_parts(textures=False, phases=False, max_instructions=3))
@FAST
def test_strategy_parameters(parts: object) -> None:
    text = parts.text  # type: ignore[attr-defined]
    assert "tex" not in text and "phase" not in text and not parts.stages  # type: ignore[attr-defined]
    arith = [s for s in parse(text).instructions if not s.coissue]
    assert len(arith) <= 3


class TestCli:
    def test_asm_binary_and_disasm(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        src = ROOT / "programs" / "diffuse_cube_mapping.psh"
        out = tmp_path / "d.bin"
        assert main(["asm", str(src), "-o", str(out)]) == 0
        assert out.read_bytes() == bytecode.to_bytes(asm(src.read_text()))
        assert main(["disasm", str(out)]) == 0
        assert capsys.readouterr().out == format_program(parse(src.read_text()))

    def test_asm_hex_and_disasm_of_hex(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        src = ROOT / "programs" / "diffuse_cube_mapping.psh"
        assert main(["asm", str(src), "--hex"]) == 0
        listing = capsys.readouterr().out
        assert bytecode.read_hex(listing) == asm(src.read_text())
        hexfile = tmp_path / "d.hex"
        hexfile.write_text(listing)
        out = tmp_path / "d.psh"
        assert main(["disasm", str(hexfile), "-o", str(out)]) == 0
        assert out.read_text() == format_program(parse(src.read_text()))

    def test_no_validate(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        src = tmp_path / "bad.psh"
        src.write_text("ps.1.4\ntexld r5, c0\n")
        assert main(["asm", str(src), "--no-validate", "--hex"]) == 0
        assert "0xa0e40000" in capsys.readouterr().out

    def test_invalid_shader_exit_1_and_no_partial_output(self, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
        pytest.importorskip("ps14.validation")
        src = tmp_path / "bad.psh"
        src.write_text("ps.1.4\ntexld r5, c0\n")
        out = tmp_path / "bad.bin"
        assert main(["asm", str(src), "-o", str(out)]) == 1
        assert not out.exists() and list(tmp_path.iterdir()) == [src]
        assert "Traceback" not in capsys.readouterr().err

    def test_unreadable_file_exit_2(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["asm", str(tmp_path / "missing.psh"), "--hex"]) == 2
        assert "missing.psh: cannot read" in capsys.readouterr().err
        assert main(["disasm", str(tmp_path / "missing.bin")]) == 2

    def test_malformed_bytecode_exit_1(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        bad = tmp_path / "bad.bin"
        bad.write_bytes(bytecode.to_bytes([VERSION, 0x6]))
        assert main(["disasm", str(bad)]) == 1
        assert "B304" in capsys.readouterr().err

    @pytest.mark.parametrize("command", ["asm", "disasm"])
    def test_help_shows_examples(self, command: str, capsys: pytest.CaptureFixture[str]) -> None:
        with pytest.raises(SystemExit) as exit_:
            main([command, "--help"])
        assert exit_.value.code == 0
        assert f"examples:\n  ps14 {command}" in capsys.readouterr().out


@settings(max_examples=200, deadline=None)
@given(st.one_of(hostile_floats(), st.floats(3.4e38, 3.5e38), st.integers(-(10 ** 40), 10 ** 40).map(float)))
def test_def_values_the_assembler_takes_are_values_the_decoder_takes(value: float) -> None:
    # float32 holds def values: an overflow (1e39 -> inf) is P116 at the number, not bytecode that
    # the decoder refuses (B314); every value it takes round-trips through the bytecode.
    if value != value or value in (float("inf"), float("-inf")):
        return  # the text has no spelling for NaN or an infinity (a name there is P110)
    number = repr(value)
    line = f"def c0, 0.5, {number}, 0, 0"
    try:
        program = parse(f"ps.1.4\n{line}\nmov r0, c0\n")
    except ShaderError as err:
        (diag,) = err.diagnostics
        assert diag.code == "P116" and abs(value) > 3.4e38
        assert (diag.line, diag.col, diag.end_col) == (2, line.index(number) + 1,
                                                                   line.index(number) + 1 + len(number))
        return
    decoded = bytecode.decode(bytecode.encode(program))
    assert format_program(decoded) == format_program(program)


def test_def_overflow_is_a_diagnostic_at_the_value() -> None:
    with pytest.raises(ShaderError) as err:
        parse("ps.1.4\ndef c0, 1e39, 0, -1E39, 0\nmov r0, c0\n")
    got = [(d.code, d.line, d.col, d.end_col) for d in err.value.diagnostics]
    assert got == [("P116", 2, 9, 13), ("P116", 2, 18, 23)]
    parse("ps.1.4\ndef c0, 3.4028234e38, 0, 0, 0\nmov r0, c0\n")  # float32's largest is fine

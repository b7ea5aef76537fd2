"""The validator against the listings in ``programs/``: every valid program passes, every invalid
listing gives exactly its expected diagnostics with the caret under the offending token, and every
non-default language option changes the outcome of a listing that exercises it.

References
----------
spec/ps14.md section 8 (the rules) and section 12 (the open questions behind ``ps14.options``).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from ps14 import isa
from ps14.options import DEFAULT_OPTIONS, LanguageOptions
from ps14.parse import parse
from ps14.tree import (
    Define,
    Dest,
    Instruction,
    ParsedListing,
    PhaseMarker,
    Pos,
    Register,
    Source,
    Version,
    format_program,
)
from ps14.validation import CODES, validate, validate_program

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs"
VALID = sorted(PROGRAMS.glob("*.psh"))
INVALID = sorted((PROGRAMS / "invalid").glob("*.psh"))

#: Codes that only a non-default option or a hand-built program can give; tested below, not by a listing.
TESTED_ELSEWHERE = {"V209", "V245", "V276", "V290"}


def _expected(path: Path) -> list[tuple[str, int, int]]:
    rows = [line.split() for line in path.with_suffix(".expected").read_text().splitlines() if line.strip()]
    return [(code, int(line), int(col)) for code, line, col in rows]


def _underline(path: Path) -> str:
    m = re.search(r"^; Underline: (.+)$", path.read_text(), re.M)
    assert m, f"{path.name} has no '; Underline:' line"
    return m.group(1).strip()


def _got(text: str, options: LanguageOptions = DEFAULT_OPTIONS) -> list[tuple[str, int, int]]:
    return [(d.code, d.line, d.col) for d in validate(text, "<test>", options)]


# ---------------------------------------------------------------------------------------------------
# the corpus


def test_corpus_sizes() -> None:
    assert len(VALID) >= 15, "at least 14 listings of our own plus the chapter listing"
    assert (PROGRAMS / "diffuse_cube_mapping.psh") in VALID
    assert INVALID


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_valid_program_gives_no_diagnostic(path: Path) -> None:
    diags = validate(path.read_text(), str(path))
    assert diags == [], "\n".join(d.render() for d in diags)


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_valid_program_header_names_inputs_and_stages(path: Path) -> None:
    text = path.read_text()
    # the chapter listing's header format, with whichever line-comment style the listing uses
    assert re.search(r"^(;|//) Inputs: ", text, re.M), "header line '; Inputs: ...'"
    assert re.search(r"^(;|//) Stages: ", text, re.M), "header line '; Stages: ...'"


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_canonical_text_of_valid_program_is_valid(path: Path) -> None:
    # the validator must not depend on how a listing is spelled (letters, case, selectors)
    canonical = format_program(parse(path.read_text(), str(path)))
    assert validate(canonical, "<canonical>") == []


def _corpus() -> list[ParsedListing]:
    return [parse(p.read_text(), str(p)) for p in VALID]


def test_corpus_exercises_every_opcode() -> None:
    seen: dict[bool, set[str]] = {True: set(), False: set()}  # ps.1.4 listings, ps.1.1-1.3 listings
    for prog in _corpus():
        for s in prog.statements:
            seen[prog.minor == 4].add(
                s.opcode if isinstance(s, Instruction) else "def" if isinstance(s, Define) else "phase")
    assert seen[True] == set(isa.OPCODES)
    if seen[False]:  # the ps.1.1-1.3 listings cover every texture instruction of those versions
        older = {n for m in (1, 2, 3) for n, i in isa.opcodes_for(m).items() if i.kind == "tex"}
        assert older <= seen[False], older - seen[False]


def test_corpus_exercises_every_modifier_and_spelling() -> None:
    progs = _corpus()
    instrs = [i for p in progs for i in p.instructions]
    assert {s.modifier for i in instrs for s in i.sources} == set(isa.SOURCE_MODIFIERS)
    assert {(i.shift, i.saturate) for i in instrs if i.info.kind == "arith"} >= {
        (sh, sat) for sh in (0, *isa.SHIFT_SUFFIXES.values()) for sat in (False, True)}
    assert any(i.coissue for i in instrs)
    assert {p.version.spelling.lower() for p in progs if p.version and p.minor == 4} == {"ps.1.4", "ps_1_4"}
    older = [p for p in progs if p.minor != 4]
    assert {p.version.spelling.lower()[2] for p in older if p.version} == {".", "_"}, "ps.1.x and ps_1_x spellings"
    assert "nop" in {i.opcode for p in older for i in p.instructions}, "a ps.1.1-1.3 listing with nop"
    texts = [p.read_text() for p in VALID]
    for needle in ("_db", "_da", ".rga", "/*", "//", "1.0f", "PS_1_4", "1 - "):
        assert any(needle in t for t in texts), needle
    markers = {any(isinstance(s, PhaseMarker) for s in p.statements) for p in progs}
    assert markers == {True, False}, "shaders with and without a phase marker"


# ---------------------------------------------------------------------------------------------------
# invalid listings


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_listing_gives_expected_diagnostics(path: Path) -> None:
    assert _got(path.read_text()) == _expected(path)
    assert path.stem.split("_")[0] == _expected(path)[0][0], "listings are named after their rule"


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_listing_caret_is_under_the_token(path: Path) -> None:
    diag = validate(path.read_text(), path.name)[0]
    head, line, caret = diag.render().split("\n")
    assert head.startswith(f"{path.name}:{diag.line}:{diag.col}: error {diag.code}: ")
    assert line.strip() == diag.source_line.strip()
    text = line[4:]
    start = caret.index("^")
    underlined = text[start - 4:start - 4 + caret.count("^")]
    assert caret[4:start] == " " * (diag.col - 1)
    assert underlined == _underline(path)


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_every_message_says_what_is_allowed(path: Path) -> None:
    for d in validate(path.read_text(), path.name):
        if not d.code.startswith("V"):
            continue  # the parser's wording is ps14.parse's business
        # a rule, not only a complaint: each message has a clause after ';' or ':' saying what to do
        assert re.search(r"[;:] ", d.message), d.message


def test_every_code_is_described_and_covered() -> None:
    listed = {code for p in INVALID for code, _, _ in _expected(p)}
    assert listed <= set(CODES)
    v_codes = {c for c in CODES if c.startswith("V")}
    assert v_codes - listed == TESTED_ELSEWHERE


def test_codes_include_every_parse_code() -> None:
    source = (ROOT / "ps14" / "parse.py").read_text()
    assert set(re.findall(r'"(P1\d\d)"', source)) <= set(CODES)
    assert all(CODES[c] and "\n" not in CODES[c] for c in CODES)


# ---------------------------------------------------------------------------------------------------
# rules that need a closer look than a listing gives


def test_vertex_shader_version() -> None:
    [d] = validate("vs.1.1\nmov r0, c0\n")
    assert (d.code, d.line, d.col) == ("V202", 1, 1)
    assert "vertex-shader" in d.message and "ps.1.4" in d.message
    assert d.message.startswith("'vs.1.1'") and d.message.endswith("The rest of the listing is not checked")


def test_empty_listing_reports_version_and_output() -> None:
    assert [d.code for d in validate("")] == ["V201", "V275"]
    assert _got("ps.1.4\n") == [("V275", 1, 1)]


def test_second_half_of_pair_sees_old_value() -> None:
    # r1.a holds its texld value when the second half reads it, though the first half rewrites r1
    ok = "ps.1.4\ntexld r0, t0\ntexld r1, t1\nmov r1.rgb, r0\n+mov r0.a, r1\n"
    assert _got(ok) == []
    # reading a component that only the first half writes is an error in the second half only
    bad = "ps.1.4\ndef c0, 1, 1, 1, 1\nmov r2.a, c0\n+mov r0.rgb, r2\nmov r0.a, r2\n"
    assert _got(bad) == [("V270", 4, 14)]


def test_reads_follow_write_mask_selector_and_opcode() -> None:
    head = "ps.1.4\ndef c0, 1, 1, 1, 1\nmov r1.a, c0\n"
    assert _got(head + "mov r0.a, r1\nmov r0.rgb, r1.a\n") == []  # per component, replicate .a
    assert _got(head + "mov r0, c0\ndp3 r0.a, r1, c0\n") == [("V270", 5, 11)]  # dp3 reads xyz
    assert _got(head + "mov r1.rgb, c0\ndp4 r0.a, r1, c0\nmov r0.rgb, c0\n") == []
    assert _got(head + "mov r1.rg, c0\ndp4 r0, r1, c0\n") == [("V270", 5, 9)]  # dp4 reads b too


def test_phase_boundary_keeps_rgb_and_loses_alpha() -> None:
    text = "ps.1.4\ntexld r1, t0\nphase\nmov r0.rgb, r1\n+mov r0.a, r1.b\n"
    assert _got(text) == []
    assert _got(text + "mov r2, r1.a\n") == [("V271", 6, 9)]


def test_texld_from_r_without_phase_marker() -> None:
    got = validate("ps.1.4\ntexcrd r1.rgb, t0\ntexld r0, r1\n")
    assert [(d.code, d.line, d.col) for d in got] == [("V273", 3, 11)]
    assert "no phase marker" in got[0].message


def test_texld_coordinates_overwritten_in_phase_2() -> None:
    text = "ps.1.4\ntexcrd r1.rgb, t1\nphase\ntexcrd r1.rgb, t2\ntexld r0, r1\n"
    assert _got(text, dataclasses.replace(DEFAULT_OPTIONS, repeated_texture_dest=True)) == [("V273", 5, 11)]


def test_texcrd_dw_loses_blue() -> None:
    assert _got("ps.1.4\ntexcrd r1.rgb, t1\ntexcrd r2.rg, t2_dw.xyw\nmov r0, c0\nmov r0.rgb, r1\n") == []
    late = "ps.1.4\nmov r1, c0\ntexcrd r1.rg, t2_dw.xyw\nmov r0.rgb, r1\n"  # texcrd discards the mov's .b
    assert [c for c, _, _ in _got(late)] == ["V221", "V272"]


def test_slot_counting_bem_takes_two() -> None:
    lines = ["ps.1.4", "texld r0, t0", "texld r1, t1", "bem r2.rg, r0, r1"] + ["mov r3, r0"] * 6
    assert _got("\n".join(lines + ["phase", "mov r0.rg, r2"])) == []
    assert _got("\n".join(lines + ["mov r3, r0", "phase", "mov r0.rg, r2"])) == [("V223", 11, 1)]


def test_each_phase_has_its_own_slots() -> None:
    phase1 = ["texld r0, t0"] + ["mov r1, r0"] * 8
    phase2 = ["texld r2, t1"] * 1 + ["mov r0.rgb, r2"] * 8
    assert _got("\n".join(["ps.1.4", *phase1, "phase", *phase2])) == []


def test_pair_port_limit_counts_across_files_separately() -> None:
    # three temporaries plus two constants across one pair: within both limits
    text = ("ps.1.4\ntexld r0, t0\ntexld r1, t1\ntexld r2, t2\nmad r3.rgb, r0, r1, c0\n"
            "+mad r3.a, r2, c1, r0\nmov r0, r3\n")
    assert _got(text) == []
    four_constants = text.replace("mad r3.rgb, r0, r1, c0", "mad r3.rgb, r0, c0, c1").replace(
        "+mad r3.a, r2, c1, r0", "+mad r3.a, r2, c2, c3")
    assert _got(four_constants) == [("V215", 6, 20)]


def test_texkill_reads_xyz_only() -> None:
    ok = "ps.1.4\ndef c0, 1, 1, 1, 1\ntexcrd r1.rgb, t1\nphase\ntexkill r1\nmov r0, c0\n"
    assert _got(ok) == []
    assert _got(ok.replace("texcrd r1.rgb, t1", "texcrd r1.rg, t1_dw.xyw")) == [("V272", 5, 9)]


def test_texdepth_reads_red_and_green_of_r5() -> None:
    text = "ps.1.4\ndef c0, 1, 1, 1, 1\nmov r5.r, c0\nphase\ntexdepth r5\nmov r0, c0\n"
    assert _got(text) == [("V270", 5, 10)]
    assert _got(text.replace("mov r5.r, c0", "mov r5.rg, c0")) == []


def test_malformed_program_from_bytecode_does_not_raise() -> None:
    # a decoder may hand over instructions that break the opcode table; report, never raise
    reg = Register("r", 0, Pos(2, 5, 7))
    bad = Instruction("add", Dest(reg, "xyzw", Pos(2, 5, 7)), (Source(Register("c", 0)),), pos=Pos(2, 1, 4))
    nodest = Instruction("mov", None, (Source(Register("c", 0)),), pos=Pos(3, 1, 4))
    prog = ParsedListing((bad, nodest), (Version(1, 4, Pos(1, 1, 7)),), "ps.1.4\nadd r0, c0\nmov c0\n")
    assert [(d.code, d.line) for d in validate_program(prog)] == [("V290", 2), ("V275", 3), ("V290", 3)]


def test_program_without_positions() -> None:
    # decoded programs may carry no positions at all; still every rule applies
    src = Source(Register("r", 1))
    prog = ParsedListing((Instruction("mov", Dest(Register("r", 0)), (src,)), PhaseMarker(), PhaseMarker()),
                   (Version(1, 4),))
    assert [d.code for d in validate_program(prog)] == ["V208", "V270"]


# ---------------------------------------------------------------------------------------------------
# options: each non-default choice changes the outcome of a listing that exercises it


def _read(name: str) -> str:
    return (PROGRAMS / name).read_text()


OPTION_CASES: list[tuple[str, object, str, list[tuple[str, int, int]], list[tuple[str, int, int]]]] = [
    # field, non-default value, listing, outcome with the default, outcome with the alternative
    ("sat_before_shift", False, _read("instruction_modifiers.psh"), [], [("P107", 29, 1)]),
    ("coissue_masks", "disjoint", _read("invalid/V232_coissue_masks.psh"), [("V232", 6, 8)], []),
    ("coissue_masks", "any", "ps.1.4\ntexld r0, t0\nmov r1.rgb, r0\n+mov r2.rgb, r0\nmov r0.rgb, r1\n",
     [("V232", 4, 8)], []),
    ("constant_selectors", False, _read("threshold_cnd_cmp.psh"), [], [("V245", 20, 14)]),
    ("empty_phase1", False, "ps.1.4\ndef c0, 1, 1, 1, 1\nphase\nmov r0, c0\n", [], [("V209", 3, 1)]),
    ("texkill_after_texld", False, "ps.1.4\ntexld r0, t0\ntexld r1, t1\ntexkill r1\n", [], [("V276", 4, 9)]),
    ("repeated_texture_dest", True, _read("invalid/V258_repeated_texture_dest.psh"), [("V258", 5, 7)], []),
]


@pytest.mark.parametrize("field,value,text,default,alternative", OPTION_CASES,
                         ids=[f"{c[0]}={c[1]}-{k}" for k, c in enumerate(OPTION_CASES)])
def test_option_alternative(field: str, value: object, text: str, default: list[tuple[str, int, int]],
                            alternative: list[tuple[str, int, int]]) -> None:
    assert _got(text) == default
    assert _got(text, dataclasses.replace(DEFAULT_OPTIONS, **{field: value})) == alternative


def test_disjoint_rejects_overlap_that_any_accepts() -> None:
    text = "ps.1.4\ntexld r0, t0\nmov r1.rg, r0\n+mov r2.gb, r0\nmov r0.rg, r1\n"
    disjoint = dataclasses.replace(DEFAULT_OPTIONS, coissue_masks="disjoint")
    anything = dataclasses.replace(DEFAULT_OPTIONS, coissue_masks="any")
    assert _got(text, disjoint) == [("V232", 4, 8)]
    assert _got(text, anything) == []


def test_every_option_has_a_case() -> None:
    fields = {f.name for f in dataclasses.fields(LanguageOptions)}
    # texcoord_alpha changes what a ps.1.1-1.3 listing computes, not what validates: its case is
    # tests/test_ps1x_run.py::test_texcoord_alpha_is_an_option.
    assert {c[0] for c in OPTION_CASES} | {"texcoord_alpha"} == fields
    masks = {c[1] for c in OPTION_CASES if c[0] == "coissue_masks"}
    assert masks == {"disjoint", "any"}


def test_out_of_table_values_do_not_raise() -> None:
    # values no parser produces: an unknown opcode, shift, modifier and register file
    odd = [Instruction("frob", pos=Pos(2, 1, 5)),
           Instruction("add", Dest(Register("r", 0)), (Source(Register("c", 0)), Source(Register("c", 1))),
                       shift=5, pos=Pos(3, 1, 4)),
           Instruction("mov", Dest(Register("r", 0)), (Source(Register("c", 0), modifier="weird"),),
                       pos=Pos(4, 1, 4)),
           Instruction("mov", Dest(Register("q", 0)), (Source(Register("c", 0)),),  # type: ignore[arg-type]
                       pos=Pos(5, 1, 4))]
    prog = ParsedListing(tuple(odd), (Version(1, 4, Pos(1, 1, 7)),))
    assert [(d.code, d.line) for d in validate_program(prog)] == [
        ("V290", 2), ("V290", 3), ("V290", 4), ("V275", 5), ("V290", 5)]

"""The parser: every instruction and modifier form of the opcode table parses, in both letter sets
and any case; syntax errors come back as positioned diagnostics; and no input, random or a
mutated valid listing, makes ``parse`` raise anything but ``ShaderError`` or ``validate`` raise
at all.

References
----------
spec/ps14.md section 1 (syntax), section 5 (modifiers, selectors, masks).
"""

from __future__ import annotations

import dataclasses
import itertools
import re
import time
from datetime import timedelta
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ps14 import isa
from ps14.diagnostics import Diagnostic, ShaderError
from ps14.options import DEFAULT_OPTIONS
from ps14.parse import parse
from ps14.tree import Define, Instruction, ParsedListing, PhaseMarker
from ps14.validation import validate

ROOT = Path(__file__).resolve().parent.parent
LISTINGS = sorted((ROOT / "programs").glob("*.psh"))
CASES = (str.lower, str.upper, str.title)


def _one(text: str) -> Instruction | Define | PhaseMarker:
    prog = parse("ps.1.4\n" + text + "\n")
    assert len(prog.statements) == 1
    return prog.statements[0]


def _codes(text: str) -> list[tuple[str, int, int]]:
    with pytest.raises(ShaderError) as err:
        parse(text)
    return [(d.code, d.line, d.col) for d in err.value.diagnostics]


def _line_for(info: isa.OpInfo) -> str:
    """A syntactically complete line for an opcode (the parser does not check register files)."""
    if info.kind == "def":
        return "def c0, 1, 0.5, -0.25, 0"
    operands = (["r0"] if info.has_dest else []) + [f"r{k + 1}" for k in range(info.n_src)]
    return info.name + (" " + ", ".join(operands) if operands else "")


# ---------------------------------------------------------------------------------------------------
# every table entry


@pytest.mark.parametrize("case", CASES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("name", sorted(isa.OPCODES))
def test_every_opcode_parses(name: str, case: object) -> None:
    info = isa.OPCODES[name]
    stmt = _one(case(_line_for(info)))  # type: ignore[operator]
    if info.kind == "phase":
        assert isinstance(stmt, PhaseMarker)
    elif info.kind == "def":
        assert isinstance(stmt, Define)
        assert (str(stmt.reg), stmt.values) == ("c0", (1.0, 0.5, -0.25, 0.0))
    else:
        assert isinstance(stmt, Instruction)
        assert stmt.opcode == name and len(stmt.sources) == info.n_src
        assert (stmt.dest is not None) == info.has_dest
        assert [str(s.reg) for s in stmt.sources] == [f"r{k + 1}" for k in range(info.n_src)]


@pytest.mark.parametrize("name", sorted(n for n, i in isa.OPCODES.items() if i.kind in ("arith", "tex")))
def test_every_opcode_checks_its_operand_count(name: str) -> None:
    line = _line_for(isa.OPCODES[name])
    extra = line + ", r4" if " " in line else line + " r4"
    assert _codes("ps.1.4\n" + extra + "\n") == [("P105", 2, 1)]


@pytest.mark.parametrize("case", CASES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("mod", list(isa.SOURCE_MODIFIERS.values()), ids=lambda m: m.name)
def test_every_source_modifier_parses(mod: isa.SourceModifier, case: object) -> None:
    for selector, swizzle in (("", isa.IDENTITY), (".a", (3, 3, 3, 3)), (".y", (1, 1, 1, 1))):
        text = case(f"mov r0, {mod.prefix}r1{mod.suffix}{selector}")  # type: ignore[operator]
        stmt = _one(text)
        assert isinstance(stmt, Instruction)
        (src,) = stmt.sources
        assert (src.modifier, src.swizzle, str(src.reg)) == (mod.name, swizzle, "r1")


@pytest.mark.parametrize("alias,name", [("_db", "dz"), ("_da", "dw"), ("_DB", "dz"), ("_Da", "dw")])
def test_divide_aliases(alias: str, name: str) -> None:
    stmt = _one(f"texld r0, r1{alias}")
    assert isinstance(stmt, Instruction) and stmt.sources[0].modifier == name


@pytest.mark.parametrize("spaced", ["1-r1", "1 - r1", "1 -r1", "1.0-r1", "1.0f - r1"])
def test_invert_spellings(spaced: str) -> None:
    stmt = _one(f"mov r0, {spaced}")
    assert isinstance(stmt, Instruction) and stmt.sources[0].modifier == "comp"


SHIFTS = [("", 0)] + [(f"_{k}", v) for k, v in isa.SHIFT_SUFFIXES.items()]


@pytest.mark.parametrize("case", CASES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("sat", [False, True])
@pytest.mark.parametrize("suffix,shift", SHIFTS, ids=[s or "none" for s, _ in SHIFTS])
def test_every_instruction_modifier_parses(suffix: str, shift: int, sat: bool, case: object) -> None:
    stmt = _one(case(f"add{suffix}{'_sat' if sat else ''} r0, r1, r2"))  # type: ignore[operator]
    assert isinstance(stmt, Instruction) and (stmt.shift, stmt.saturate) == (shift, sat)


@pytest.mark.parametrize("suffix,shift", SHIFTS[1:], ids=[s for s, _ in SHIFTS[1:]])
def test_sat_before_shift_follows_the_option(suffix: str, shift: int) -> None:
    stmt = _one(f"mul_sat{suffix} r0, r1, r2")
    assert isinstance(stmt, Instruction) and (stmt.shift, stmt.saturate) == (shift, True)
    strict = dataclasses.replace(DEFAULT_OPTIONS, sat_before_shift=False)
    with pytest.raises(ShaderError) as err:
        parse(f"ps.1.4\nmul_sat{suffix} r0, r1, r2\n", options=strict)
    assert [(d.code, d.line, d.col) for d in err.value.diagnostics] == [("P107", 2, 1)]


@pytest.mark.parametrize("letters", ["xyzw", "rgba"])
def test_every_write_mask_in_both_letter_sets(letters: str) -> None:
    for n in range(1, 5):
        for comps in itertools.combinations(range(4), n):
            mask = "".join(letters[c] for c in comps)
            for text in (f"mov r0.{mask}, r1", f"MOV R0.{mask.upper()}, R1"):
                stmt = _one(text)
                assert isinstance(stmt, Instruction) and stmt.dest is not None
                assert stmt.dest.mask == "".join("xyzw"[c] for c in comps)
                assert stmt.dest.mask_pos is not None and stmt.dest.mask_pos.col == 7


@pytest.mark.parametrize("letters", ["xyzw", "rgba"])
def test_replicate_selectors_and_texture_selectors(letters: str) -> None:
    for k, letter in enumerate(letters):
        stmt = _one(f"mov r0, r1.{letter}")
        assert isinstance(stmt, Instruction) and stmt.sources[0].swizzle == (k, k, k, k)
    xyz, xyw = letters[:3], letters[:2] + letters[3]
    for sel, want in ((xyz, isa.SEL_XYZ), (xyw, isa.SEL_XYW)):
        stmt = _one(f"texld r0, t0.{sel}")
        assert isinstance(stmt, Instruction) and stmt.sources[0].swizzle == want
        assert stmt.sources[0].selector_pos is not None and stmt.sources[0].selector_pos.col == 13


@pytest.mark.parametrize("spelling,major,minor", [("ps.1.4", 1, 4), ("ps_1_4", 1, 4), ("PS_1_4", 1, 4),
                                                  ("ps.1.1", 1, 1), ("vs.1.1", -1, 1), ("ps_2_0", 2, 0)])
def test_version_spellings(spelling: str, major: int, minor: int) -> None:
    prog = parse(f"{spelling}\nmov r0, c0\n")
    assert prog.version is not None
    assert (prog.version.major, prog.version.minor, prog.version.spelling) == (major, minor, spelling)


def test_comment_styles_keep_positions() -> None:
    text = "ps.1.4 ; version\n/* a\n block */ mov r0, c0 // colour\n  /* x */ add r0, r0, c1 ; sum\n"
    prog = parse(text)
    first, second = prog.statements
    assert isinstance(first, Instruction) and isinstance(second, Instruction)
    assert (first.pos.line, first.pos.col) == (3, 11)
    assert (second.pos.line, second.pos.col) == (4, 11)
    assert second.sources[1].reg.pos.col == 23


def test_def_forms() -> None:
    stmt = _one("def c7, 1.0f, .5, 0., -0.5e1")
    assert isinstance(stmt, Define) and stmt.values == (1.0, 0.5, 0.0, -5.0)


# ---------------------------------------------------------------------------------------------------
# syntax errors with positions

SYNTAX_ERRORS = [
    ("ps.1.4\nadd r0, , r1\n", [("P100", 2, 9)]),
    ("ps.1.4\nadd r0 r1, r2\n", [("P100", 2, 8)]),
    ("ps.1.4\nmov r0, c0 $\n", [("P100", 2, 12)]),
    ("ps.1.4\n#bogus X 1\n", [("P133", 2, 1)]),
    ("ps.1.4\nmov r0, c0 /* open\n", [("P101", 2, 12)]),
    ("ps.1.4\nmvo r0, r1\n", [("P102", 2, 1)]),
    ("ps.1.4\nphase_x2\n", [("P103", 2, 1)]),
    ("ps.1.4\n+phase\n", [("P104", 2, 2)]),
    ("ps.1.4\nmov r0\n", [("P105", 2, 1)]),
    ("ps.1.4\nmov r0, 0.5\n", [("P106", 2, 9)]),
    ("ps.1.4\nadd_x2_x4 r0, r1, r2\n", [("P107", 2, 1)]),
    ("ps.1.4\ndef_sat c0, 1, 1, 1, 1\n", [("P108", 2, 1)]),
    ("ps.1.4\ndef c0, 1, 1, 1\n", [("P109", 2, 1)]),
    ("ps.1.4\nmov r0, x1\n", [("P110", 2, 9)]),
    ("ps.1.4\nmov r0, 2-r1\n", [("P111", 2, 9)]),
    ("ps.1.4\nmov r0, r1_foo\n", [("P112", 2, 9)]),
    ("ps.1.4\nmov r0, 1-r1_bx2\n", [("P113", 2, 9)]),
    ("ps.1.4\nmov r0, -r1_dw\n", [("P114", 2, 9)]),
    ("ps.1.4\nmov -r0, r1\n", [("P115", 2, 5)]),
    ("ps.1.4\nmov r0, r1.q\n", [("P120", 2, 11)]),
    ("ps.1.4\nmov r0, r1.xyzwx\n", [("P120", 2, 11)]),
    ("ps.1.4\nmov r0, r1.xr\n", [("P121", 2, 11)]),
    ("ps.1.4\nmov r0.yx, r1\n", [("P122", 2, 7)]),
    ("ps.1.4\nmov r0.xx, r1\n", [("P122", 2, 7)]),
]


@pytest.mark.parametrize("text,expected", SYNTAX_ERRORS, ids=[e[1][0][0] + "-" + str(k)
                                                              for k, e in enumerate(SYNTAX_ERRORS)])
def test_syntax_error_positions(text: str, expected: list[tuple[str, int, int]]) -> None:
    assert _codes(text) == expected


def test_every_syntax_error_is_reported_at_once() -> None:
    text = "ps.1.4\nmvo r0, r1\nmov r0, r9_q\nadd r0, , r1\nmov r0, c0\nmov r0.yx, r1\n"
    assert [c for c, _, _ in _codes(text)] == ["P102", "P112", "P100", "P122"]
    assert [line for _, line, _ in _codes(text)] == [2, 3, 4, 6]


def test_syntax_error_caret_and_words() -> None:
    with pytest.raises(ShaderError) as err:
        parse("ps.1.4\nadd r0, , r1\n", "f.psh")
    (d,) = err.value.diagnostics
    head, line, caret = d.render().split("\n")
    assert head.startswith("f.psh:2:9: error P100: unexpected ','")
    assert "COMMA" not in head and "IDENT" not in head  # terminal names are put into words
    assert line == "    add r0, , r1" and caret == "    " + " " * 8 + "^"


# ---------------------------------------------------------------------------------------------------
# robustness: parse raises only ShaderError, validate never raises, neither hangs

_TOKEN_RE = re.compile(r"\s+|[A-Za-z_][A-Za-z0-9_]*|[0-9.]+[fF]?|.", re.S)
#: Pieces of ps.1.4 text: single characters and whole words, so random strings reach past the lexer.
PIECES = st.sampled_from(list("rctvxyzwrgba0123456789._-+,;/* \n\t#\r\u00e9") + [
    "1-", "ps.1.4\n", "ps_1_4", "phase\n", "texld ", "texcrd ", "add ", "mov ", "def ", "_bx2", "_dz",
    "_sat"])
DEADLINE = settings(deadline=timedelta(seconds=2), max_examples=150,
                    suppress_health_check=[HealthCheck.too_slow])


def _check(text: str) -> None:
    try:
        prog = parse(text)
    except ShaderError as err:
        assert err.diagnostics and all(isinstance(d, Diagnostic) for d in err.diagnostics)
    else:
        assert isinstance(prog, ParsedListing)
    diags = validate(text)
    assert isinstance(diags, list) and all(isinstance(d, Diagnostic) and d.code for d in diags)
    for d in diags:
        d.render()  # rendering must cope with every position the stages produce


@DEADLINE
@given(st.lists(PIECES, max_size=120).map("".join))
def test_random_text(text: str) -> None:
    _check(text)


@DEADLINE
@given(st.text(max_size=120))
def test_random_unicode(text: str) -> None:
    _check(text)


@st.composite
def mutated_listing(draw: st.DrawFn) -> str:
    path = draw(st.sampled_from(LISTINGS))
    tokens = _TOKEN_RE.findall(path.read_text())
    for _ in range(draw(st.integers(1, 4))):
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        j = draw(st.integers(0, len(tokens) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "lines"]))
        if op == "delete":
            del tokens[i]
        elif op == "duplicate":
            tokens.insert(i, tokens[i])
        elif op == "swap":
            tokens[i], tokens[j] = tokens[j], tokens[i]
        else:  # swap, delete or duplicate whole lines: placement, phase and pairing rules
            lines = "".join(tokens).split("\n")
            a, b = i % len(lines), j % len(lines)
            lines[a], lines[b] = lines[b], lines[a]
            if draw(st.booleans()):
                lines.insert(a, lines[b])
            tokens = _TOKEN_RE.findall("\n".join(lines))
    return "".join(tokens)


@DEADLINE
@given(mutated_listing())
def test_mutated_listings(text: str) -> None:
    _check(text)


# ---------------------------------------------------------------------------------------------------
# line layouts (issue 19) and the parser's escapes (issue 20)


def test_coissue_plus_at_the_end_of_the_previous_line() -> None:
    """Shipped listings end the line before with '+'; Wine's lexer reads line breaks as blanks."""
    trailing = parse("ps.1.4\nmul r0.rgb, r1, r2 +\nmov r0.a, r1\n")
    leading = parse("ps.1.4\nmul r0.rgb, r1, r2\n+mov r0.a, r1\n")
    assert trailing.statements == leading.statements
    second = trailing.statements[1]
    assert isinstance(second, Instruction) and second.coissue and second.pos.line == 3
    # A comment after the '+' and blank lines between do not matter.
    assert parse("ps.1.4\nmul r0.rgb, r1, r2 + ; pair\n\nmov r0.a, r1\n").statements == leading.statements


def test_instruction_continued_after_a_comma() -> None:
    split = parse("ps.1.4\nmad r0, r1,   ; first two\n   r2, r3\n")
    assert split.statements == parse("ps.1.4\nmad r0, r1, r2, r3\n").statements
    ins = split.statements[0]
    assert isinstance(ins, Instruction)
    assert (ins.sources[1].pos.line, ins.sources[1].pos.col) == (3, 4)
    # An error on the continuation line is reported there.
    with pytest.raises(ShaderError) as err:
        parse("ps.1.4\nmad r0, r1,\n   r2, q3\n")
    assert [(d.code, d.line, d.col, d.source_line) for d in err.value.diagnostics] == [("P110", 3, 8, "   r2, q3")]


def test_layout_listing_matches_its_one_line_form() -> None:
    laid_out = parse((ROOT / "programs" / "coissue_layouts.psh").read_text())
    flat = parse("ps.1.4\ndef c0, 0.5, 0.5, 0.5, 1.0\ntexld r0, t0\nmul r1.rgb, r0, v0\n+mov r1.a, v0\n"
                 "lrp r0, c0, r1, r0\nadd r0.rgb, r0, r1\n+mov r0.a, r1\n")
    assert laid_out.statements == flat.statements


def test_two_instructions_on_one_line_stay_an_error() -> None:
    """Not in Microsoft's documentation nor in Wine's native-checked tests: still a diagnostic."""
    assert _codes("ps.1.4\nmov r0, r1 mov r2, r3\n")[0][0] == "P100"


@pytest.mark.parametrize("text", [
    "ps.1.4\nmov r0, v" + "1" * 5000 + "\n",
    "ps.1.4\nmov r" + "9" * 5000 + ", v0\n",
])
def test_register_number_of_thousands_of_digits_is_a_diagnostic(text: str) -> None:
    codes = _codes(text)
    assert codes and codes[0][0] == "P110"


def test_version_of_thousands_of_digits_is_a_diagnostic() -> None:
    diags = validate("ps." + "1" * 5000 + ".4\nmov r0, v0\n")
    assert diags and diags[0].code.startswith("V2")


def test_byte_order_mark_is_accepted() -> None:
    assert parse("\ufeffps.1.4\nmov r0, v0\n").statements == parse("ps.1.4\nmov r0, v0\n").statements
    assert validate("\ufeffps.1.4\nmov r0, v0\n") == []


def test_validate_stays_the_function_after_submodule_imports() -> None:
    import importlib

    import ps14

    importlib.import_module("ps14.validation")
    ps14.assemble("ps.1.4\nmov r0, v0\n")
    assert callable(ps14.validate) and ps14.validate("ps.1.4\nmov r0, v0\n") == []


def test_quick_lines_are_larks_lines() -> None:
    """The scanner that replaces lark on well-formed lines reads exactly what lark's tree gives (token
    text and columns, operand kinds), for every line of the repository's listings and a few awkward
    spellings."""
    from ps14.parse import _from_lark, _parser, _quick_line

    lines = {line for path in sorted((ROOT / "programs").rglob("*.psh")) for line in path.read_text().split("\n")
             if not line.lstrip().startswith("#")}
    lines |= {"+mad_x2_sat r0.rgb, -r1_bx2.a, 1-r2, c0 ; c", "def c0, -1.5e-2f, .5, 1., 0", "PS_1_4", "vs.1.1",
              "mov r0, 1 - r1", "  texld r0, t0_dw.xyw // x", "phase", "", "   ; only a comment"}
    seen = 0
    for line in sorted(lines):
        quick = _quick_line(line)
        if quick is None:
            continue
        seen += 1
        assert quick == _from_lark(_parser().parse(line)), line
    assert seen > 200
    # the comparison sees every piece: a different column or operand kind is a difference
    assert _quick_line("mov r0, 1-r1") != _from_lark(_parser().parse("mov r0,  1-r1"))
    assert _quick_line("mov r0, -r1") != _quick_line("mov r0, 1-r1")


_PIECES = ["mov", "add_x2_sat", "r0", "r1_bx2", "t0_dw", "c7", "v1", "ps.1.4", "ps_1_4", "vs_1_1", "1", "1.5f",
           ".5", "1e3", "-", "+", ",", ".", "rgb", "xyzw", " ", "  ", "\t", "; c", "// c", "1-", "x", "_", "9"]


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_PIECES), max_size=12))
def test_quick_line_agrees_with_lark_on_random_lines(pieces: list[str]) -> None:
    from lark import UnexpectedInput

    from ps14.parse import _from_lark, _parser, _quick_line

    line = "".join(pieces)
    quick = _quick_line(line)
    if quick is None:
        return
    try:
        lark_tree = _parser().parse(line)
    except UnexpectedInput:
        pytest.fail(f"quick path accepts {line!r}, lark does not")
    assert quick == _from_lark(lark_tree)


def _statement_both_ways(line: str, lineno: int = 7) -> tuple[str, str, list[Diagnostic]] | None:
    """A line's statement (its repr, so positions count) and diagnostics built from the quick scanner's
    spellings (placed from their plans) and from lark's tokens (read in place); ``None`` when the
    quick scanner does not read the line."""
    from ps14.diagnostics import DiagnosticSink
    from ps14.parse import _from_lark, _LineReader, _parser, _quick_line

    quick = _quick_line(line)
    if quick is None or quick.head is None:
        return None
    got = []
    for form in (quick, _from_lark(_parser().parse(line))):
        sink = DiagnosticSink("\n" * (lineno - 1) + line, "f")
        stmt = _LineReader(lineno, line, sink, DEFAULT_OPTIONS).statement(form)
        got.append((repr(stmt), sink.sorted()))
    (a, da), (b, db) = got
    assert da == db, line
    return a, b, da


def test_placed_operands_are_read_in_place() -> None:
    """An operand the quick scanner read is worked out once per spelling and then placed (ps14.parse,
    _Spelling): the statement, positions included, and the diagnostics are those of reading the
    operands in place, for each line of the repository's listings and spellings met at several
    columns, on several lines and in both roles."""
    lines = {line for path in sorted((ROOT / "programs").rglob("*.psh")) for line in path.read_text().split("\n")
             if not line.lstrip().startswith("#")}
    lines |= {"mov r0, r1", "mov   r0 ,r1", "\tmov r1,  r0", "add r0.rgb, -r1_bx2.a, c0", "+add r0.a, r1, -r1_bx2.a",
              "mov r0, r9", "mov r0, q1", "mov r0.xx, r1", "mov r0, r1.xyzwx", "mov r0_bx2, r1", "mov r0, 2-r1",
              "mov r0, 1-r1_bx2", "mov r0, -r1_dz", "mov r0, r1_q", "texld r0, t0_dw.xyw", "mov r0, 1.5",
              "mad r0, r1, r2", "mov r0, r1, r2", "mul_x2_x4 r0, r1, r2", "mul_sat_x2 r0, r1, r2"}
    seen = 0
    for line in sorted(lines):
        for lineno in (3, 7):
            got = _statement_both_ways(line, lineno)
            if got is not None:
                seen += 1
                assert got[0] == got[1], line
    assert seen > 300
    # the comparison sees positions: a statement one column over is a difference
    assert _statement_both_ways("mov r0, r1")[0] != _statement_both_ways("mov r0,  r1")[0]  # type: ignore[index]


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["mov", "+add_x2", "texld", "def", "mad_sat", "phase", "nop", "bem", "texkill", "cnd"]),
       st.lists(st.sampled_from(_PIECES), max_size=10), st.integers(1, 40))
def test_placed_operands_are_read_in_place_on_random_lines(head: str, pieces: list[str], lineno: int) -> None:
    got = _statement_both_ways(head + " " + "".join(pieces), lineno)
    if got is not None:
        assert got[0] == got[1]


_LONG_PATTERN = ["mul r0, r0, c0", "add r1, r0, c0 ; comment", "dp3_sat r2.rgb, r0_bx2, c0", "+mov r2.a, c0.b",
                 "mad_x2 r3, 1-r1, c0, -r2 // why"]


def _long_listing(lines: int) -> str:
    body = "\n".join(_LONG_PATTERN[i % len(_LONG_PATTERN)] for i in range(lines))
    return "ps.1.4\ndef c0, 1.0, 0.5, 0.25f, -1\ntexcrd r0.rgb, t0\n" + body + "\n"


def _check_cpu_seconds(lines: int, rounds: int) -> float:
    """Best CPU time (process_time, not wall time: the machine may be shared) of validating the listing."""
    text = _long_listing(lines)
    best = float("inf")
    for _ in range(rounds):
        t = time.process_time()
        diags = validate(text)
        best = min(best, time.process_time() - t)
        # the limit is reported once, not once per instruction over it (as Microsoft's assembler does)
        assert [(d.code, d.line) for d in diags] == [("V272", 4), ("V223", 14)]
    return best


def test_twenty_thousand_lines_check_in_bounded_linear_time() -> None:
    """Issue 20: a 20,000-line listing checks in under a second on a quiet machine. The bound here has
    margin for a loaded one (measured: 0.45 s of CPU on this project's shared 2-core machine at load
    average 5; BENCHMARKS.md, benchmarks/bench_parse.py), and 8x the lines costs at most 12x the time."""
    small = _check_cpu_seconds(2_500, rounds=3)
    large = _check_cpu_seconds(20_000, rounds=2)
    assert large < 3.0
    assert large < 12 * small


def test_no_public_name_is_shadowed_by_a_submodule() -> None:
    # Importing a submodule binds its name on the package: a submodule named like a public
    # function (ps14/trace.py once, beside ps14.trace) would replace the function for everyone.
    import importlib
    import pkgutil
    import types

    import ps14

    for info in pkgutil.walk_packages(ps14.__path__, "ps14."):
        if info.name == "ps14.__main__":  # runs the command line
            continue
        try:
            importlib.import_module(info.name)
        except ImportError:  # an optional dependency (numba) that is not installed
            continue
    modules = {name for name in ps14.__all__ if isinstance(getattr(ps14, name), types.ModuleType)}
    assert modules == {"scenes"}, modules
    assert callable(ps14.trace) and callable(ps14.validate)


def test_a_shader_error_pickles_with_its_diagnostics_and_renders_them() -> None:
    import pickle

    with pytest.raises(ShaderError) as info:
        parse("ps.1.4\nmvo r0, r1\nmov r0, r1 $\n", "f.psh")
    err = info.value
    back = pickle.loads(pickle.dumps(err))
    assert back.diagnostics == err.diagnostics and [d.code for d in back.diagnostics] == ["P102", "P100"]
    assert str(back) == str(err) == "\n".join(d.render() for d in err.diagnostics)
    assert str(err).startswith("f.psh:2:1: error P102: 'mvo' is not a ps.1.4 instruction; did you mean 'mov'?")

"""The C preprocessor before parsing: same bytecode as the hand-expanded listing, diagnostics at the
original file, line and column (with the include chain), -D/-U/-I and -E on the command line."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ps14
from ps14.cli import main
from ps14.diagnostics import ShaderError

ROOT = Path(__file__).resolve().parent.parent
PRE = ROOT / "programs" / "preprocessed"


def test_include_if_and_function_macros_give_the_hand_expanded_bytecode() -> None:
    text = (PRE / "tinted.psh").read_text()
    got = ps14.assemble(text, str(PRE / "tinted.psh"), defines={"DETAIL": "2"})
    want = ps14.assemble((PRE / "tinted_expanded.psh").read_text())
    assert got.to_bytecode() == want.to_bytecode()
    # Without the -D the #if takes the other branch: a different program.
    assert ps14.assemble(text, str(PRE / "tinted.psh")).to_bytecode() != want.to_bytecode()


def test_error_in_an_included_file_is_reported_there_with_the_chain(tmp_path: Path) -> None:
    (tmp_path / "common.h").write_text("; helpers\n#define TINT c1\n  mov r1, q7\n")
    main_psh = tmp_path / "main.psh"
    main_psh.write_text("ps.1.4\n#include \"common.h\"\nmov r0, TINT\n")
    with pytest.raises(ShaderError) as err:
        ps14.load_shader(main_psh)
    (d,) = err.value.diagnostics
    assert (Path(d.filename).name, d.line, d.col, d.end_col) == ("common.h", 3, 11, 13)
    assert d.source_line == "  mov r1, q7"
    assert [(Path(f).name, n) for f, n in d.included_from] == [("main.psh", 2)]
    assert "included from" in d.render() and d.render().splitlines()[2] == "              ^^"


def test_error_after_directives_keeps_the_original_line_and_the_macro_invocation_span() -> None:
    text = "ps.1.4\n#define SRC(n) v##n\n#if 1\n\nmov r0, SRC(7)\n#endif\n"
    diags = ps14.validate(text, "x.psh")
    assert [(d.code, d.line) for d in diags] == [("V210", 5)]
    assert diags[0].source_line == "mov r0, SRC(7)"
    assert (diags[0].col, diags[0].end_col) == (9, 15)


def test_error_directive_line_and_missing_include() -> None:
    with pytest.raises(ShaderError) as err:
        ps14.assemble("ps.1.4\n#ifndef MODE\n#error give -D MODE\n#endif\nmov r0, v0\n", "e.psh")
    (d,) = err.value.diagnostics
    assert (d.code, d.line, d.message) == ("P131", 3, "#error give -D MODE")
    assert ps14.assemble("ps.1.4\n#ifndef MODE\n#error x\n#endif\nmov r0, v0\n", defines={"MODE": "1"}).valid
    with pytest.raises(ShaderError) as err:
        ps14.assemble("ps.1.4\n#include \"nowhere.h\"\nmov r0, v0\n", "m.psh")
    assert err.value.diagnostics[0].code == "P132" and err.value.diagnostics[0].line == 2


def test_line_directive_renames_and_renumbers() -> None:
    with pytest.raises(ShaderError) as err:
        ps14.assemble("ps.1.4\n#line 40 \"orig.psh\"\nmov r0, v0\nmov r0, q1\n")
    d = err.value.diagnostics[0]
    assert (d.filename, d.line) == ("orig.psh", 41)


def test_shader_syntax_survives_the_preprocessor() -> None:
    """_bx2, .rgb, co-issue, '; it's' comments with quotes, // comments, 1-x and def floats."""
    body = ("ps.1.4 ; it's \"quoted\" and /* shut */ here\ndef c0, 1.0f, -0.5, .25, 0\ntexld r0, t0 // c\n"
            "add r0.rgb, r0_bx2, 1-r0 ; x\n+mov r0.a, c0\n")
    plain = ps14.assemble(body)
    pre = ps14.assemble("#define UNUSED 1\n" + body)
    assert plain.to_bytecode() == pre.to_bytecode()


def test_no_directive_means_no_preprocessor(monkeypatch: pytest.MonkeyPatch) -> None:
    import ps14.preprocess as pp

    def boom(*args: object, **kw: object) -> None:
        raise AssertionError("preprocessed")

    monkeypatch.setattr(pp, "preprocess", boom)
    monkeypatch.setattr("ps14.parse.preprocess", boom)
    assert ps14.assemble("ps.1.4\nmov r0, v0 ; #not a directive\n").valid


def test_cli_defines_undefines_includes_and_E(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inc = tmp_path / "inc"
    inc.mkdir()
    (inc / "regs.h").write_text("#define OUT r0\n")
    f = tmp_path / "a.psh"
    f.write_text("ps.1.4\n#include <regs.h>\n#ifdef BAD\nmov OUT, q0\n#endif\nmov OUT, v0\n")
    assert main(["check", str(f), "-I", str(inc)]) == 0
    assert main(["check", str(f), "-I", str(inc), "-D", "BAD"]) == 1
    assert main(["check", str(f), "-I", str(inc), "-D", "BAD", "-U", "BAD"]) == 0
    capsys.readouterr()
    assert main(["check", "-E", str(f), "-I", str(inc)]) == 0
    assert capsys.readouterr().out.strip().splitlines() == ["ps.1.4", "mov r0, v0"]
    assert main(["check", str(f)]) == 1  # <regs.h> is searched in -I folders only
    assert main(["check", str(f), "-D", "1X"]) == 2


def test_cli_asm_with_defines(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["asm", str(PRE / "tinted.psh"), "-D", "DETAIL=2", "--hex"]) == 0
    a = capsys.readouterr().out
    assert main(["asm", str(PRE / "tinted_expanded.psh"), "--hex"]) == 0
    assert capsys.readouterr().out == a


def test_twenty_thousand_lines_check_in_linear_time() -> None:
    """Issue 20: parsing was quadratic (8,000 lines 9 s, 20,000 lines 29 s). Eight times the lines
    must cost well under the 64 times a quadratic parser needs, and 20,000 lines stay under a
    generous bound (the machine running the suite may be shared)."""

    def cost(pairs: int) -> float:
        body = "ps.1.4\ntexld r0, t0 ; base\n" + "add r0.rgb, r0, v0_bx2\n+mov r0.a, -v1.a\n" * pairs
        t = time.process_time()
        diags = ps14.validate(body)
        spent = time.process_time() - t
        assert [d.code for d in diags] == ["V223"]  # too many arithmetic slots, reported once
        return spent

    small, large = cost(1_250), cost(10_000)
    assert large < 24 * small
    assert large < 4.0



def test_empty_listing_is_a_listing_not_unreadable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 15: an empty .psh is an invalid listing (no version), not 'not UTF-8 text'."""
    f = tmp_path / "empty.psh"
    f.write_text("")
    assert main(["check", str(f)]) == 1
    out = capsys.readouterr()
    assert "UTF-8" not in out.out + out.err and "V201" in out.out


def test_a_macro_argument_keeps_its_own_place() -> None:
    """The caret goes under the argument written on the line, not the whole invocation."""
    text = "ps.1.4\n#define TINT c9\n#define MOD(d, a, b) mul d, a, b\nMOD(r0, v0, TINT)\n"
    (d,) = ps14.validate(text)
    assert (d.code, d.line, d.col, d.end_col) == ("V210", 4, 13, 17)
    (d,) = ps14.validate(text.replace("v0, TINT", "q0, c0"))
    assert (d.code, d.col, d.end_col) == ("P110", 9, 11)


@pytest.mark.parametrize("text", ["#if " + "9" * 5000 + "\n#endif\nps.1.4\nmov r0, v0\n",
                                  "#line " + "9" * 5000 + "\nps.1.4\nmov r0, v0\n"])
def test_directive_numbers_of_thousands_of_digits_are_diagnostics(text: str) -> None:
    diags = ps14.validate(text)
    assert [d.code for d in diags] == ["P130"] and len(diags[0].message) < 400


def test_trace_lines_are_lines_of_the_preprocessed_text(capsys: pytest.CaptureFixture[str]) -> None:
    """A trace shows the listing as assembled: its line numbers are those of ``ps14 check -E``."""
    import numpy as np

    from ps14 import texture_2d

    path = str(PRE / "tinted.psh")
    shader = ps14.assemble((PRE / "tinted.psh").read_text(), path, defines={"DETAIL": "2"})
    tex = texture_2d(np.full((1, 1, 4), 128, np.uint8), filter="point")
    t = ps14.trace(shader, profiles=["r200"], textures={0: tex, 1: tex}, t0=(0.5, 0.5, 0, 1), t1=(0.5, 0.5, 0, 1))
    assert main(["check", "-E", path, "-D", "DETAIL=2"]) == 0
    shown = capsys.readouterr().out.splitlines()
    assert [shown[st.line - 1].split(";")[0].strip() for st in t.steps] == [
        "texld r0, t0", "texld r1, t1", "mul r0.rgb, r0, r1_bx2 +", "mov r0.a, r0", "mul r0.rgb, r0, c1"]


@pytest.mark.parametrize("text", ["#define\nps.1.4\nmov r0, v0\n", "#undef\n", "#include\n", "#if\n#endif\n",
                                  "#ifdef\n#else\n#endif\n", "#ifndef\n#endif\n"])
def test_directive_without_its_argument_is_a_diagnostic(text: str) -> None:
    """pcpp indexes the missing argument (IndexError); ps14 reports it at the directive's line."""
    diags = ps14.validate(text, "d.psh")
    assert diags[0].code == "P130" and diags[0].line == 1 and "needs" in diags[0].message


_PIECES = ["#define A r0", "#define F(x) x##_bx2", "#if A", "#if defined(A)", "#else", "#endif", "#elif 1",
           "#include \"nope.h\"", "#line 3", "#line x", "#error e", "#undef A", "#pragma x", "#foo", "mov A, v0",
           "mov r0, F(v0)", "F(", "ps.1.4", ";c's", "// x", "/* a", "*/", "mov r0, \\", "  v1", "+", "\"str",
           "add r0.rgb, r0, r1 +", "#define G(a,b) a b", "G(mov r0,, v0)", "#if 1/0", "#if (", "\ufeff", "X", "##",
           "#", "#include <>", "#define", "#if", "technique T {", "pass P {", "PixelShader = asm {", "};", "}"]


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_PIECES), max_size=10))
def test_any_mix_of_directives_gives_diagnostics_never_an_exception(pieces: list[str]) -> None:
    from ps14.effects import parse_effect

    text = "\n".join(pieces)
    for d in ps14.validate(text, "f.psh"):
        d.render()
    try:
        effect = parse_effect(text, "e.fx")
        for tech in effect.techniques:
            for p in tech.passes:
                p.summary()
                if p.pixel_shader is not None and p.pixel_shader.form == "asm":
                    p.pixel_shader.assemble(validate=False)
    except ps14.PS14Error as err:
        str(err)

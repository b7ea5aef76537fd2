"""Effect files: techniques and passes listed and checked, states applied, diagnostics in the .fx."""

from __future__ import annotations

from pathlib import Path

import pytest

import ps14
from ps14.cli import main
from ps14.diagnostics import InputError, ShaderError
from ps14.effects import parse_effect

ROOT = Path(__file__).resolve().parent.parent
FX = ROOT / "programs" / "effects" / "two_techniques.fx"


def test_two_techniques_listed_with_their_passes_and_shaders() -> None:
    e = ps14.load_effect(FX)
    assert [(t.name, [p.name for p in t.passes]) for t in e.techniques] == [
        ("Tinted", ["Base"]), ("Detail", ["Blend", "Compiled"])]
    base = e.select()
    assert base.name == "Base" and base.pixel_shader is not None and base.pixel_shader.form == "asm"
    assert base.samplers == {0: "min:linear,mag:linear,u:clamp,v:clamp"}
    assert base.constants["c1"] == (1.0, 0.8, 0.6, 1.0)
    assert "ZEnable" in base.not_applied
    blend = e.select("Detail", "Blend")
    assert blend.constants["c2"] == (0.25, 0.25, 0.25, 1.0)
    compiled = e.select("Detail", "Compiled")
    assert compiled.pixel_shader is not None and compiled.pixel_shader.form == "compile"
    with pytest.raises(ShaderError):
        compiled.require_shader()
    with pytest.raises(InputError, match="no technique 'Nope'"):
        e.select("Nope")
    # The effect's #define reaches the asm block, and the '+' ending a line co-issues.
    shader = base.require_shader()
    assert str(shader).splitlines()[2:] == ["mul r0.xyz, r0, c1", "+mov r0.w, r0"]


def test_diagnostic_points_into_the_fx_file() -> None:
    text = FX.read_text().replace("lrp r0, c0, r0, c2", "lrp r0, c0, r0, q2")
    with pytest.raises(ShaderError) as err:
        parse_effect(text, "e.fx").select("Detail", "Blend").require_shader()
    (d,) = err.value.diagnostics
    line = text.splitlines().index("            lrp r0, c0, r0, q2") + 1
    assert (d.filename, d.line, d.col, d.source_line.strip()) == ("e.fx", line, 29, "lrp r0, c0, r0, q2")


def test_defines_from_the_command_line_reach_the_effect() -> None:
    text = "technique T { pass P { PixelShader = asm { ps.1.4\n mov r0, SRC\n }; } }\n"
    assert str(parse_effect(text, defines={"SRC": "v1"}).select().require_shader()).splitlines()[1] == "mov r0, v1"


def test_check_lists_and_checks_each_pass(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["check", str(FX)]) == 0
    out = capsys.readouterr().out
    assert "technique Tinted (1 pass)" in out and "pass Blend (line 42): valid" in out
    assert "pass Compiled (line 56): skipped" in out
    bad = tmp_path / "bad.fx"
    bad.write_text(FX.read_text().replace("mov r0.a, r0", "mov r0.a, q0"))
    assert main(["check", str(bad)]) == 1
    assert "pass Base (line 25): invalid" in capsys.readouterr().out


def test_run_a_chosen_pass_writes_the_image(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "blend.png"
    assert main(["run", str(FX), "--technique", "Detail", "--pass", "Blend", "--size", "16x16", "--engine", "numpy",
                 "-o", str(out)]) == 0
    assert out.stat().st_size > 0
    printed = capsys.readouterr().out
    assert "pass Blend: applies samplers 0=min:point,mag:point" in printed
    assert main(["run", str(FX), "--pass", "Nope", "-o", str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()


def test_asm_and_trace_take_a_pass(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["asm", str(FX), "--technique", "Detail", "--pass", "Blend", "--hex"]) == 0
    assert "0xffff0104" in capsys.readouterr().out
    assert main(["trace", str(FX), "--scene", "sphere", "--pixel", "8,8", "--size", "16x16"]) == 0
    assert "pass Base" in capsys.readouterr().out


def _help_examples() -> list[list[str]]:
    """The examples of check/asm/run/trace --help that use the preprocessor and effect listings."""
    import shlex

    from ps14.cli import asm, check, run, trace

    out = []
    for module in (check, asm, run, trace):
        for line in module.EXAMPLES.splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("ps14 ") and ("programs/preprocessed" in line or "programs/effects" in line):
                out.append(shlex.split(line)[1:])
    return out


@pytest.mark.parametrize("argv", _help_examples(), ids=lambda a: " ".join(a[:2]))
def test_help_examples_run(argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    argv = list(argv)
    for path_arg in argv[1:]:
        if "/" in path_arg and not path_arg.startswith("-") and "=" not in path_arg and path_arg.startswith("programs"):
            assert (ROOT / path_arg).exists(), path_arg
    if "-o" in argv:
        k = argv.index("-o")
        argv[k + 1] = str(tmp_path / Path(argv[k + 1]).name)
    if argv[0] == "run":
        argv += ["--size", "16x16", "--engine", "numpy"]
    assert main(argv) == 0
    if "-o" in argv:
        assert Path(argv[argv.index("-o") + 1]).stat().st_size > 0


def test_help_examples_cover_both_kinds() -> None:
    ex = [" ".join(a) for a in _help_examples()]
    for command in ("check", "run"):
        assert any(e.startswith(command) and ".fx" in e for e in ex)
        assert any(e.startswith(command) and "-D" in e for e in ex)


def test_named_shader_strings_comments_and_includes(tmp_path: Path) -> None:
    """A top-level PixelShader variable named by a pass, braces inside strings and comments, an
    #include beside the effect, and an HLSL function with nested braces are all read correctly."""
    (tmp_path / "consts.fxh").write_text("float4 k : register(c3) = {0.5, 0.5, 0.5, 1};\n")
    fx = tmp_path / "e.fx"
    fx.write_text('#include "consts.fxh"\n'
                  'string note = "a } brace { in a string";\n'
                  '/* technique Fake { pass X { } } */\n'
                  'float4 f(float4 c : COLOR) : COLOR { if (c.r > 0) { return c; } return 0; }\n'
                  'PixelShader psMain = asm { ps.1.4\n mul r0, v0, c3 };\n'
                  'technique T < string ui = "x"; > { pass P0 { PixelShader = (psMain); AlphaBlendEnable = true; } }\n')
    e = ps14.load_effect(fx)
    assert [t.name for t in e.techniques] == ["T"]
    p = e.select()
    assert p.constants == {"c3": (0.5, 0.5, 0.5, 1.0)}
    assert p.not_applied == ("AlphaBlendEnable",)
    assert str(p.require_shader()).splitlines()[1] == "mul r0, v0, c3"


def test_malformed_effect_is_a_diagnostic_at_its_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fx = tmp_path / "bad.fx"
    fx.write_text("technique T\n{\n  pass P\n  {\n    PixelShader = asm { ps.1.4 mov r0, v0 };\n")
    assert main(["check", str(fx)]) == 1
    assert f"{fx}:2:1: error E302" in capsys.readouterr().out
    empty = tmp_path / "none.fx"
    empty.write_text("float4 x = {1, 2, 3, 4};\n")
    assert main(["check", str(empty)]) == 1
    assert "no technique found" in capsys.readouterr().out


def test_sampler_values_ps14_cannot_read_are_named_not_applied() -> None:
    e = parse_effect("technique T { pass P { MipMapLodBias[0] = abc; MaxMipLevel[1] = 2; AddressU[2] = Foo;\n"
                     "PixelShader = asm { ps.1.4\n mov r0, v0 }; } }")
    p = e.select()
    assert p.samplers == {1: "maxmip:2"}
    assert p.not_applied == ("MipMapLodBias[0]", "AddressU[2]")


# -- texture stage states of ps.1.1-1.3: D3DTSS_BUMPENV* and D3DTSS_TEXTURETRANSFORMFLAGS ------------

STATES_FX = ROOT / "programs" / "effects" / "ps11_bump_states.fx"
_PS11 = "PixelShader = asm { ps.1.1\n tex t0\n texbem t1, t0\n mov r0, t1 };"


def test_stage_states_are_parsed_into_bump_and_projection() -> None:
    e = parse_effect("technique T { pass P { BumpEnvMat00[1] = 0.5f; BUMPENVMAT11[1] = -0.25; BumpEnvLScale[1] = 2;\n"
                     "BumpEnvMat01[2] = .125F; BumpEnvMat10 = 1e-1;\n"
                     "TextureTransformFlags[0] = D3DTTFF_COUNT4 | d3dttff_projected; TextureTransformFlags[1] = "
                     "Projected;\nTextureTransformFlags[2] = Count3|PROJECTED; TextureTransformFlags[3] = Count2;\n"
                     "TextureTransformFlags[4] = 0x104; TextureTransformFlags[5] = Disable;\n" + _PS11 + " } }")
    p = e.select()
    # Entries the pass does not set are D3D's default 0; a state without [n] is stage 0's.
    assert p.bump == {0: (0.0, 0.0, 0.1, 0.0, 0.0, 0.0), 1: (0.5, 0.0, 0.0, -0.25, 2.0, 0.0),
                      2: (0.0, 0.125, 0.0, 0.0, 0.0, 0.0)}
    assert p.projected == {0: 4, 1: "last", 2: 3, 3: None, 4: 4, 5: None}
    assert p.not_applied == ()
    assert p.summary() == ("applies bump 0=0,0,0.1,0,0,0; 1=0.5,0,0,-0.25,2,0; 2=0,0.125,0,0,0,0, "
                           "projected 0=4; 1=last; 2=3; 3=off; 4=4; 5=off")


def test_stage_state_values_ps14_cannot_read_are_named_not_applied() -> None:
    e = parse_effect("technique T { pass P { BumpEnvMat00[1] = scale * 2; BumpEnvLOffset[9] = 1;\n"
                     "TextureTransformFlags[0] = Count2 | Projected; TextureTransformFlags[1] = Count5;\n"
                     "TextureTransformFlags[2] = Projected | Camera; TextureTransformFlags[3] = 0x10000;\n"
                     "TextureTransformFlags[4] = 0xffffffff; ColorOp[0] = Modulate;\n" + _PS11 + " } }")
    p = e.select()
    assert p.bump == {} and p.projected == {4: "last"}  # the all-bits word: Wine's "like PROJECTED alone"
    assert p.not_applied == ("BumpEnvMat00[1]", "BumpEnvLOffset[9]",
                             "TextureTransformFlags[0] (PROJECTED with COUNT2: no recorded ps.1.x result)",
                             "TextureTransformFlags[1]", "TextureTransformFlags[2]",
                             "TextureTransformFlags[3] (bits D3DTTFF does not define)", "ColorOp[0]")


def test_a_ps14_pass_names_its_projected_flags_not_applied() -> None:
    # D3D ignores D3DTTFF_PROJECTED for ps.1.4 (it divides with texld's _dz/_dw); bem reads the matrix.
    e = parse_effect("technique T { pass P { TextureTransformFlags[0] = Count4 | Projected; "
                     "TextureTransformFlags[1] = Disable; BumpEnvMat00[1] = 1;\n"
                     "PixelShader = asm { ps.1.4\n texld r0, t0 }; } }")
    p = e.select()
    assert p.projected == {1: None} and p.bump == {1: (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)}
    assert p.not_applied == ("TextureTransformFlags[0] (a ps.1.4 listing ignores D3DTTFF_PROJECTED)",)
    p.require_shader()


def test_the_flags_win_over_the_pass_states() -> None:
    from ps14.cli.source import Loaded, merge_bump, merge_projected

    p = ps14.load_effect(STATES_FX).select("Water", "Luminance")
    loaded = Loaded(p.require_shader(), p)
    assert merge_bump(loaded, {}) == {1: (0.5, 0.0, 0.0, 0.5, 1.0, 0.25)}
    # Four numbers replace the matrix and keep the pass's luminance scale and offset; six replace all.
    assert merge_bump(loaded, {1: (1.0, 2.0, 3.0, 4.0)}) == {1: (1.0, 2.0, 3.0, 4.0, 1.0, 0.25)}
    assert merge_bump(loaded, {1: (1, 2, 3, 4, 5, 6), 2: (1, 0, 0, 1)}) == {1: (1, 2, 3, 4, 5, 6), 2: (1, 0, 0, 1)}
    assert merge_projected(loaded, {}) == {0: 4}
    assert merge_projected(loaded, {0: "last", 2: 3}) == {0: "last", 2: 3}
    ripple = ps14.load_effect(STATES_FX).select("Water", "Ripple")
    assert merge_projected(Loaded(None, ripple), {}) == {}  # Count2 without PROJECTED: not projected
    assert merge_projected(Loaded(None, ripple), {0: 4}) == {0: 4}


def _pass_as_psh(tmp_path: Path, pass_name: str) -> Path:
    shader = ps14.load_effect(STATES_FX).select("Water", pass_name).pixel_shader
    assert shader is not None
    psh = tmp_path / f"{pass_name}.psh"
    psh.write_text(shader.text)
    return psh


def _run_bytes(tmp_path: Path, name: str, argv: list[str]) -> bytes:
    out = tmp_path / f"{name}.png"
    assert main(["run", *argv, "--size", "16x16", "--engine", "numpy", "-o", str(out)]) == 0
    return out.read_bytes()


@pytest.mark.parametrize(("pass_name", "flags"), [
    ("Luminance", ["--bump", "1=0.5,0,0,0.5,1,0.25", "--projected", "0=4"]),
    ("Ripple", ["--bump", "1=0.25,0,0,0.25"]),
])
def test_the_effect_runs_as_its_listing_with_the_equivalent_flags(tmp_path: Path, pass_name: str,
                                                                   flags: list[str]) -> None:
    psh = _pass_as_psh(tmp_path, pass_name)
    fx = _run_bytes(tmp_path, "fx", [str(STATES_FX), "--pass", pass_name])
    assert fx == _run_bytes(tmp_path, "psh", [str(psh), *flags])
    # Without the states (D3D's defaults: no perturbation, luminance 0) the frame differs.
    assert fx != _run_bytes(tmp_path, "bare", [str(psh)])


def test_run_flags_win_over_the_pass_states(tmp_path: Path) -> None:
    psh = _pass_as_psh(tmp_path, "Luminance")
    fx = _run_bytes(tmp_path, "fx", [str(STATES_FX), "--bump", "1=0,0,0,0", "--projected", "0=last"])
    assert fx == _run_bytes(tmp_path, "psh", [str(psh), "--bump", "1=0,0,0,0,1,0.25", "--projected", "0=4"])
    assert fx != _run_bytes(tmp_path, "states", [str(STATES_FX)])


def test_trace_takes_the_pass_states(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    def table(argv: list[str]) -> list[str]:
        assert main(["trace", *argv, "--scene", "sphere", "--pixel", "8,8", "--size", "16x16",
                     "--profiles", "r200"]) == 0
        return [line for line in capsys.readouterr().out.splitlines() if line.startswith("   ")]

    psh = _pass_as_psh(tmp_path, "Luminance")
    fx = table([str(STATES_FX)])
    assert any("texld r0, t0_dw" in line for line in fx)  # the pass's Count4 | Projected
    assert fx == table([str(psh), "--bump", "1=0.5,0,0,0.5,1,0.25", "--projected", "0=4"])
    assert fx != table([str(psh)])
    assert not any("_dw" in line for line in table([str(STATES_FX), "--pass", "Ripple"]))


def test_check_of_the_states_effect_lists_them_applied(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(STATES_FX)]) == 0
    out = capsys.readouterr().out
    assert "pass Luminance (line 9): valid; applies bump 1=0.5,0,0,0.5,1,0.25, projected 0=4\n" in out
    assert "pass Ripple (line 27): valid; applies bump 1=0.25,0,0,0.25,0,0, projected 0=off\n" in out


def test_trace_html_renders_its_image_with_the_bump_state(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    import ps14.render

    seen: list[object] = []
    real = ps14.render.render

    def spy(*args: object, **kwargs: object) -> object:
        seen.append(kwargs.get("bump"))
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ps14.render, "render", spy)
    page = tmp_path / "t.html"
    assert main(["trace", str(STATES_FX), "--size", "8x8", "--html", str(page), "--bump", "2=1,0,0,1"]) == 0
    assert seen == [{1: (0.5, 0.0, 0.0, 0.5, 1.0, 0.25), 2: (1.0, 0.0, 0.0, 1.0)}]

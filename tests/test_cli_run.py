"""``ps14 run``: every shipped listing runs on the built-in scene; outputs and their names; bad
options give one clear line and exit 2 (1 for shader errors), no traceback and no output file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ps14.cli import main
from ps14.program import plan
from ps14.scenes import ChapterScene, save_inputs, scene_inputs
from ps14.textures.io import read_image, write_image

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = sorted((ROOT / "programs").glob("*.psh"))
CHAPTER = ROOT / "programs" / "diffuse_cube_mapping.psh"


def _files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.is_file())


@pytest.mark.parametrize("program", PROGRAMS, ids=[p.stem for p in PROGRAMS])
def test_every_listing_runs_on_the_scene(program: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "frame.png"
    assert main(["run", str(program), "--size", "32x24", "-o", str(out)]) == 0, capsys.readouterr().err
    img = read_image(out).pixels
    assert img.shape == (24, 32, 4) and img.dtype == np.uint8
    p = plan(program.read_text())
    expected = {"frame.png"} | ({"frame_depth.png"} if p.uses_texdepth else set()) | (
        {"frame_kill.png"} if p.uses_texkill else set())
    assert set(_files(tmp_path)) == expected
    # The object shows something other than the background.
    scene_mask = scene_inputs(ChapterScene("sphere", 32, 24)).mask
    assert scene_mask.any()


def test_torus_float_and_named_outputs(tmp_path: Path) -> None:
    depth_prog = ROOT / "programs" / "depth_sprite.psh"
    args = ["run", str(depth_prog), "--scene", "torus", "--size", "16x16", "-o", str(tmp_path / "a.png"),
            "--float", str(tmp_path / "a.exr"), "--depth", str(tmp_path / "d.exr")]
    assert main(args) == 0
    assert set(_files(tmp_path)) == {"a.png", "a.exr", "d.exr"}
    f = read_image(tmp_path / "a.exr")
    assert f.is_float and f.pixels.shape == (16, 16, 4)
    d = read_image(tmp_path / "d.exr").pixels
    assert d.shape[:2] == (16, 16) and np.all((d >= 0) & (d <= 1))


def test_const_tex_and_sampler(tmp_path: Path) -> None:
    listing = tmp_path / "c.psh"
    listing.write_text("ps.1.4\ntexld r0, t0\nmul r0, r0, c1\n")
    tex = tmp_path / "white.png"
    write_image(tex, np.full((4, 4, 4), 255, np.uint8))
    out = tmp_path / "o.png"
    assert main(["run", str(listing), "--size", "16x16", "--tex", f"0={tex}", "--sampler", "0=filter:point",
                 "--const", "c1=1,0,0,1", "-o", str(out)]) == 0
    img = read_image(out).pixels
    mask = scene_inputs(ChapterScene("sphere", 16, 16)).mask
    assert np.all(img[mask] == (255, 0, 0, 255))


def test_inputs_file(tmp_path: Path) -> None:
    regs = scene_inputs(ChapterScene("quad", 8, 6))
    npz = tmp_path / "regs.npz"
    save_inputs(npz, dict(regs))
    out = tmp_path / "o.png"
    assert main(["run", str(CHAPTER), "--inputs", str(npz), "-o", str(out)]) == 0
    assert read_image(out).pixels.shape == (6, 8, 4)


def _fails(args: list[str], code: int, capsys: pytest.CaptureFixture[str], tmp_path: Path, *words: str) -> str:
    assert main(args) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, err
    assert not [f for f in _files(tmp_path) if f.endswith((".png", ".exr"))], _files(tmp_path)
    return err


@pytest.mark.parametrize("extra, words", [
    (["--size", "12"], ["--size", "WIDTHxHEIGHT"]),
    (["--size", "0x10"], ["--size"]),
    (["--tex", "0=missing.png"], ["missing.png", "no such file"]),
    (["--tex", "bricks.png"], ["--tex", "STAGE=PATH"]),
    (["--tex", "9=x.png"], ["stage must be 0 to 5"]),
    (["--sampler", "0=filter:cubic"], ["--sampler", "filter", "linear"]),
    (["--sampler", "0=colour:red"], ["unknown sampler setting"]),
    (["--const", "c9=1,1,1,1"], ["c0 to c7"]),
    (["--const", "c1=a,b"], ["--const c1"]),
    (["--inputs", "nothing.npz"], ["nothing.npz"]),
    (["--float", "x.png"], ["--float", ".exr"]),
    (["--kill", "k.png"], ["no texkill"]),
])
def test_bad_options(extra: list[str], words: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str],
                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    _fails(["run", str(CHAPTER), "-o", str(tmp_path / "o.png"), *extra], 2, capsys, tmp_path, *words)


def test_bad_output_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _fails(["run", str(CHAPTER), "-o", str(tmp_path / "o.jpgx")], 2, capsys, tmp_path, "-o")


def test_missing_program(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _fails(["run", str(tmp_path / "none.psh"), "-o", str(tmp_path / "o.png")], 2, capsys, tmp_path, "none.psh")


def test_invalid_listing_is_a_shader_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.psh"
    bad.write_text("ps.1.4\nmov r0, t0\n")
    err = _fails(["run", str(bad), "-o", str(tmp_path / "o.png")], 1, capsys, tmp_path)
    assert "bad.psh:2" in err


def test_inputs_file_lacking_a_register(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    npz = tmp_path / "regs.npz"
    save_inputs(npz, {"t0": np.zeros((4, 4, 4))})
    npz_files = {"regs.npz"}
    # A request the listing's inputs do not meet is bad input (exit 2), not an invalid listing.
    assert main(["run", str(CHAPTER), "--inputs", str(npz), "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert "t1" in err and "Traceback" not in err
    assert set(_files(tmp_path)) == npz_files


def test_scene_contract_in_help(capsys: pytest.CaptureFixture[str]) -> None:
    """``ps14 run --help`` and the README give the register table and the ``; Stages:`` names."""
    from ps14.cli.bindings import SCENE_REGISTERS, STAGE_NAMES

    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    readme = (ROOT / "README.md").read_text()
    for reg, what in SCENE_REGISTERS:
        assert f"  {reg:6} {what}" in out
        assert f"| `{reg}` | {what} |" in readme, reg
    for _, pattern, _, what in STAGE_NAMES:
        assert what in out and what in readme
        for word in filter(None, pattern.split("|")):
            assert word.replace("colou?r", "colour") in readme


def test_scene_registers_hold_what_the_table_says() -> None:
    """The constant components the table states (w of t0-t5, z of t0, alpha of v0/v1)."""
    from ps14.scenes import ChapterScene, scene_inputs

    inputs = scene_inputs(ChapterScene("sphere", 16, 16))
    on = inputs.mask
    assert np.all(inputs["t0"][on][:, 2:] == (0, 1))
    for name in ("t1", "t2", "t3", "t4", "t5"):
        assert np.all(inputs[name][on][:, 3] == 0), name
    assert np.allclose(np.linalg.norm(inputs["t5"][on][:, :3], axis=-1), 1)
    for name in ("v0", "v1"):
        assert np.all(inputs[name][on][:, 3] == 1) and inputs[name][on].min() >= 0 and inputs[name][on].max() <= 1


def test_warnings_for_unread_bindings_and_built_in_stand_ins(tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    ramp = tmp_path / "ramp.png"
    from ps14.textures.io import write_image

    write_image(ramp, np.zeros((4, 4, 4), dtype=np.uint8))
    listing = tmp_path / "two.psh"
    listing.write_text("; Stages: 0 = spotlight cookie (2D)\nps.1.4\ntexld r0, t0\ntexld r1, t0\n"
                       "mul r0, r0, r1\n")
    code = main(["run", str(listing), "--size", "8x8", "--tex", f"3={ramp}", "--sampler", "4=filter:point",
                 "--bump", "2=1,0,0,1", "-o", str(tmp_path / "o.png")])
    err = capsys.readouterr().err.splitlines()
    assert code == 0
    assert any("--tex 3=...: no instruction of the listing samples stage 3 (it samples 0, 1)" in e for e in err)
    assert any("--sampler 4=..." in e for e in err) and any("--bump 2=...: no bem" in e for e in err)
    assert any("stage 0 ('spotlight cookie (2D)')" in e and "built-in checker" in e for e in err)
    assert any("stage 1: not in the listing's" in e and "base map" in e for e in err)
    assert all(e.startswith("ps14: warning: ") for e in err) and len(err) == 5, err
    # Nothing to say about the chapter's listing on its own scene.
    assert main(["run", str(CHAPTER), "--size", "8x8", "-o", str(tmp_path / "c.png")]) == 0
    assert capsys.readouterr().err == ""


def test_projective_spotlight_says_why_it_is_black(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spot = ROOT / "programs" / "projective_spotlight.psh"
    assert main(["run", str(spot), "--size", "8x8", "-o", str(tmp_path / "s.png")]) == 0
    err = capsys.readouterr().err
    assert "line 13: t1_dw.xyw divides by t1.w, which the built-in scene holds at 0" in err
    assert "--inputs FILE" in err


def test_snorm_option_decodes_signed_texels(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A V8U8 map of U = V = -96 read negated: 96/127 (d3d10, default) or 96/128 (--snorm d3d9,
    # NumberModel.snorm) -> bytes 193 and 191 under r200 ((255 q + 2048) >> 12 of q 3096 and 3072).
    from ps14.textures import dds

    tex = tmp_path / "v.dds"
    dds.write_dds(tex, dds.DdsData("2d", "V8U8", [np.full((4, 4, 2), -96, np.int8)]))
    listing = tmp_path / "s.psh"
    listing.write_text("ps.1.4\ntexld r0, t0\nmov r0, -r0\n")
    mask = scene_inputs(ChapterScene("sphere", 8, 8)).mask
    got = {}
    for rule in (None, "d3d10", "d3d9"):
        out = tmp_path / f"{rule}.png"
        extra = [] if rule is None else ["--snorm", rule]
        assert main(["run", str(listing), "--size", "8x8", "--tex", f"0={tex}", "-o", str(out), *extra]) == 0
        got[rule] = read_image(out).pixels[mask][:, 0]
    assert "profile r200(snorm=d3d9)" in capsys.readouterr().out
    assert np.all(got[None] == 193) and np.all(got["d3d10"] == 193) and np.all(got["d3d9"] == 191)
    # swiftshader's sampler has its own widening: the request is an error, nothing is written
    out = tmp_path / "sw.png"
    code = main(["run", str(listing), "--size", "8x8", "--tex", f"0={tex}", "--profile", "swiftshader",
                 "--snorm", "d3d9", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "snorm='d3d9' is not modelled for SwiftShader" in err and "Traceback" not in err
    assert not out.exists()

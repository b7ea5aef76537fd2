"""``ps14 cubemap diffuse|reflect`` and light files (ps14.cli.cubemap, ps14.cli.lightfile), in-process."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ps14.cli as cli
from ps14.cli.lightfile import load_lights, parse_light
from ps14.cubemaps import DirectionalLight, PointLight, diffuse_from_lights, reflection_from_lights
from ps14.diagnostics import InputError
from ps14.textures import dds, layouts
from ps14.textures.io import write_image
from tests.clitools import assert_bad, ps14

TOML_LIGHTS = """\
ambient = [0.1, 0.05, 0.0]

[[light]]
type = "directional"
direction = [0, -1, 1]
color = [1, 0.5, 0.2]

[[light]]
type = "point"
position = [0, 4, -2]
attenuation = [1, 0, 0.05]
range = 20
"""

JSON_LIGHTS = {
    "ambient": [0.1, 0.05, 0.0],
    "lights": [
        {"type": "directional", "direction": [0, -1, 1], "color": [1, 0.5, 0.2]},
        {"type": "point", "position": [0, 4, -2], "attenuation": [1, 0, 0.05], "range": 20},
    ],
}

EXPECTED_LIGHTS = (DirectionalLight((0, -1, 1), (1, 0.5, 0.2)),
                   PointLight((0, 4, -2), attenuation=(1, 0, 0.05), range=20))




def furnace(tmp_path: Path, value: float = 1.0, name: str = "probe.exr") -> Path:
    """A small uniform lat-long probe (E/pi = value everywhere)."""
    path = tmp_path / name
    write_image(path, np.full((8, 16, 3), value, np.float32))
    return path


def read_faces(path: Path, layout: str = "hcross") -> np.ndarray:
    return layouts.read_cube(str(path), layout)[0]  # type: ignore[arg-type]


# ----------------------------------------------------------------------------------------------
# --help


@pytest.mark.parametrize("argv", [["cubemap"], ["cubemap", "diffuse"], ["cubemap", "reflect"]])
def test_help_shows_examples(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main([*argv, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "ps14 cubemap " in out and " -o " in out


def test_diffuse_help_documents_light_syntax_and_file(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["cubemap", "diffuse", "--help"])
    out = capsys.readouterr().out
    assert "directional:DX,DY,DZ[:R,G,B]" in out and "[[light]]" in out and '"lights"' in out


def test_no_action_prints_help_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = ps14(capsys, "cubemap")
    assert code == 2 and "diffuse" in err and "reflect" in err


# ----------------------------------------------------------------------------------------------
# Lights


def test_diffuse_from_light_option_matches_the_builder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d.exr"
    code, text, _ = ps14(capsys, "cubemap", "diffuse", "--light", "directional:0,-1,1:2,0.5,0.2",
                         "--ambient", "0.1,0.1,0.1", "--size", "8", "-o", out)
    assert code == 0 and "wrote" in text and "float output, values kept" in text
    want = diffuse_from_lights(DirectionalLight((0, -1, 1), (2, 0.5, 0.2)), ambient=(0.1, 0.1, 0.1), size=8)
    got = read_faces(out)
    assert got.shape == (6, 8, 8, 3)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)  # float EXR: nothing clipped
    assert got.max() > 1.5


def test_png_output_is_clipped_with_a_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d.png"
    code, text, _ = ps14(capsys, "cubemap", "diffuse", "--light", "dir:0,-1,1:2,2,2", "--size", "8", "-o", out)
    assert code == 0 and "clipped at 1.0" in text
    got = read_faces(out)
    assert got.dtype == np.uint8 and got.max() == 255


def test_a_huge_exposure_reports_its_peak_in_a_short_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, text, err = ps14(capsys, "cubemap", "diffuse", "--light", "dir:0,-1,1", "--size", "4", "--exposure",
                           "1e308", "-o", tmp_path / "d.png")
    assert code == 0 and not err, err
    line = next(ln for ln in text.splitlines() if "exposure 1e+308" in ln)
    assert "e+307)" in line and len(line) < 120, line


def test_light_file_toml_and_json_give_the_same_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    toml_file = tmp_path / "scene.toml"
    toml_file.write_text(TOML_LIGHTS)
    json_file = tmp_path / "scene.json"
    json_file.write_text(json.dumps(JSON_LIGHTS))
    maps = []
    for src in (toml_file, json_file):
        out = tmp_path / f"{src.stem}_{src.suffix[1:]}.exr"
        code, text, _ = ps14(capsys, "cubemap", "diffuse", "--lights", src, "--size", "4", "-o", out)
        assert code == 0 and "2 lights" in text
        maps.append(read_faces(out))
    want = diffuse_from_lights(EXPECTED_LIGHTS, ambient=(0.1, 0.05, 0.0), size=4)
    np.testing.assert_allclose(maps[0], want, atol=1e-6)
    np.testing.assert_array_equal(maps[0], maps[1])


def test_load_lights_schema(tmp_path: Path) -> None:
    f = tmp_path / "lights.toml"
    f.write_text(TOML_LIGHTS)
    found = load_lights(f)
    assert found.lights == EXPECTED_LIGHTS and found.ambient == (0.1, 0.05, 0.0)
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(JSON_LIGHTS["lights"]))
    assert load_lights(bare).lights == EXPECTED_LIGHTS and load_lights(bare).ambient is None
    amb = tmp_path / "ambient_only.toml"
    amb.write_text("ambient = [0.2, 0.2, 0.2]\n")
    assert load_lights(amb).lights == ()


def test_light_option_syntax() -> None:
    assert parse_light("directional:0,-1,1") == DirectionalLight((0, -1, 1))
    assert parse_light("dir:0,-1,1:1,0.5,0.2") == DirectionalLight((0, -1, 1), (1, 0.5, 0.2))
    assert parse_light("point:0,4,-2:1,1,1:1,0,0.05:20") == PointLight((0, 4, -2), (1, 1, 1), (1, 0, 0.05), 20)


def test_ambient_option_overrides_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "amb.toml"
    f.write_text("ambient = [0.9, 0.9, 0.9]\n")
    out = tmp_path / "a.exr"
    assert ps14(capsys, "cubemap", "diffuse", "--lights", f, "--ambient", "0.25,0.5,0.75", "--size", "2",
                "-o", out)[0] == 0
    np.testing.assert_allclose(read_faces(out)[0, 0, 0], [0.25, 0.5, 0.75])


def test_hardware_accumulation_and_dds_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "h.dds"
    lights = ["--light", "dir:0,-1,0:0.6,0.6,0.6", "--light", "dir:0,-1,0.1:0.6,0.6,0.6"]
    code, text, _ = ps14(capsys, "cubemap", "diffuse", *lights, "--accumulate", "hardware", "--size", "8", "-o", out)
    assert code == 0 and "hardware accumulation" in text and "saturated" in text
    data = dds.read_dds(out)
    assert data.kind == "cube" and data.format == "X8R8G8B8"
    want = diffuse_from_lights([DirectionalLight((0, -1, 0), (0.6,) * 3), DirectionalLight((0, -1, 0.1), (0.6,) * 3)],
                               size=8, accumulate="hardware")
    np.testing.assert_array_equal(data.levels[0], want)


def test_float_dds_format_keeps_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "f.dds"
    assert ps14(capsys, "cubemap", "diffuse", "--light", "dir:1,0,0:3,3,3", "--size", "4", "--format",
                "A32B32G32R32F", "-o", out)[0] == 0
    data = dds.read_dds(out)
    assert data.format == "A32B32G32R32F"
    want = diffuse_from_lights(DirectionalLight((1, 0, 0), (3, 3, 3)), size=4)
    np.testing.assert_allclose(data.levels[0][..., :3], want)
    assert np.all(data.levels[0][..., 3] == 1)


def test_reflect_from_lights_and_six_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r_{face}.exr"
    code, text, _ = ps14(capsys, "cubemap", "reflect", "--light", "dir:0,0,1", "--exponent", "8", "--size", "4",
                         "-o", out)
    assert code == 0 and "(faces)" in text
    faces = layouts.read_cube(str(out))[0]
    np.testing.assert_allclose(faces, reflection_from_lights(DirectionalLight((0, 0, 1)), size=4, exponent=8),
                               atol=1e-6)


@pytest.mark.parametrize("layout", ["vcross", "hstrip", "latlong"])
def test_layouts(tmp_path: Path, capsys: pytest.CaptureFixture[str], layout: str) -> None:
    out = tmp_path / f"{layout}.png"
    assert ps14(capsys, "cubemap", "diffuse", "--ambient", "0.5,0.5,0.5", "--size", "4", "--layout", layout,
                "-o", out)[0] == 0
    assert np.all(np.abs(read_faces(out, layout).astype(int) - 128) <= 1)


# ----------------------------------------------------------------------------------------------
# Probes


@pytest.mark.parametrize("method", ["sh9", "sh25", "brute"])
def test_white_furnace_probe(tmp_path: Path, capsys: pytest.CaptureFixture[str], method: str) -> None:
    probe = furnace(tmp_path)
    out = tmp_path / f"{method}.exr"
    code, text, _ = ps14(capsys, "cubemap", "diffuse", "--probe", probe, "--method", method, "--input-size", "8",
                         "--size", "4", "-o", out)
    assert code == 0 and method in text
    np.testing.assert_allclose(read_faces(out), 1.0, atol=2e-3)


def test_probe_clip_report_follows_exposure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    probe = furnace(tmp_path, 0.5)
    out = tmp_path / "p.png"
    code, text, _ = ps14(capsys, "cubemap", "diffuse", "--probe", probe, "--size", "4", "-o", out)
    assert code == 0 and "exposure 1: nothing clipped" in text
    out.unlink()
    code, text, _ = ps14(capsys, "cubemap", "diffuse", "--probe", probe, "--size", "4", "--exposure", "4", "-o", out)
    assert code == 0 and "exposure 4: 100.00% of texel channels clipped" in text
    assert np.all(read_faces(out) == 255)


def test_probe_window_and_progress(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    probe = furnace(tmp_path)
    assert ps14(capsys, "cubemap", "diffuse", "--probe", probe, "--window", "hann", "--size", "2",
                "-o", tmp_path / "w.exr")[0] == 0
    code, _, err = ps14(capsys, "cubemap", "diffuse", "--probe", probe, "--method", "brute", "--progress",
                        "--input-size", "4", "--size", "2", "-o", tmp_path / "b.exr")
    assert code == 0 and "100%" in err  # the tqdm bar


def test_probe_tiny_negatives_are_clamped(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pixels = np.full((8, 16, 3), 1.0, np.float32)
    pixels[0, 0] = -1e-6  # what lossy EXR compression leaves
    probe = tmp_path / "neg.exr"
    write_image(probe, pixels)
    for action in ("diffuse", "reflect"):
        out = tmp_path / f"{action}.exr"
        assert ps14(capsys, "cubemap", action, "--probe", probe, "--size", "2", "-o", out)[0] == 0


def test_reflect_from_probe_is_resampled(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    probe = furnace(tmp_path, 0.25)
    out = tmp_path / "r.exr"
    code, text, _ = ps14(capsys, "cubemap", "reflect", "--probe", probe, "--size", "6", "-o", out)
    assert code == 0 and "6x6" in text
    faces = read_faces(out)
    assert faces.shape == (6, 6, 6, 3)
    np.testing.assert_allclose(faces, 0.25, atol=1e-6)


# ----------------------------------------------------------------------------------------------
# Bad input: exit 2, one line, nothing written


def test_bad_sizes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.png"
    for size in ("0", "-3"):
        assert_bad(capsys, ["cubemap", "diffuse", "--light", "dir:0,1,0", "--size", size, "-o", out],
                   "--size", output=out)
    probe = furnace(tmp_path)
    assert_bad(capsys, ["cubemap", "reflect", "--probe", probe, "--size", "0", "-o", out], "--size", output=out)


@pytest.mark.parametrize("spec, needle", [
    ("directional:0,0,0", "zero vector"),
    ("directional", "directional:DX,DY,DZ"),
    ("sun:0,1,0", "directional:DX,DY,DZ"),
    ("directional:0,1", "'direction'"),
    ("directional:0,1,x", "'direction'"),
    ("directional:0,1,0:-1,0,0", "color"),
    ("point:0,1,0:1,1,1:0,0,0", "attenuation"),
    ("point:0,1,0:1,1,1:1,0,0:-2", "range"),
    ("point:0,1,0:1,1,1:1,0,0:5:6", "at most 4 fields"),
])
def test_bad_light_options(tmp_path: Path, capsys: pytest.CaptureFixture[str], spec: str, needle: str) -> None:
    out = tmp_path / "o.png"
    assert_bad(capsys, ["cubemap", "diffuse", "--light", spec, "-o", out], "--light", needle, output=out)


BAD_FILES = [
    ("missing_dir.toml", '[[light]]\ntype = "directional"\ncolor = [1, 1, 1]\n', ("light 1", "'direction'")),
    ("second.toml", '[[light]]\ntype = "point"\nposition = [0, 1, 0]\n[[light]]\ntype = "directional"\n',
     ("light 2", "'direction'")),
    ("no_type.toml", "[[light]]\ndirection = [0, 1, 0]\n", ("light 1", "'type'")),
    ("bad_type.toml", '[[light]]\ntype = "spot"\ndirection = [0, 1, 0]\n', ("light 1", "'type'", "spot")),
    ("typo.toml", '[[light]]\ntype = "directional"\ndirection = [0, 1, 0]\ncolour = [1, 1, 1]\n',
     ("light 1", "'colour'")),
    ("short.toml", '[[light]]\ntype = "directional"\ndirection = [0, 1]\n', ("light 1", "'direction'", "3 numbers")),
    ("text.toml", '[[light]]\ntype = "point"\nposition = [0, 1, 0]\nrange = "far"\n', ("light 1", "'range'")),
    ("neg.toml", '[[light]]\ntype = "directional"\ndirection = [0, 1, 0]\ncolor = [1, -1, 1]\n',
     ("light 1", "color")),
    ("zero.json", '{"lights": [{"type": "directional", "direction": [0, 0, 0]}]}', ("light 1", "direction")),
    ("syntax.toml", "[[light]\ntype = 1\n", ("not valid TOML",)),
    ("syntax.json", '{"lights": [\n  {"type": "point",}\n]}', ("syntax.json:2:", "not valid JSON")),
    ("empty.toml", "", ("no lights",)),
    ("top.toml", "lihgt = []\n", ("'lihgt'",)),
    ("amb.json", '{"ambient": [1, 2]}', ("'ambient'",)),
    ("notlist.json", '{"lights": {"type": "point"}}', ("list",)),
]


@pytest.mark.parametrize("name, text, needles", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_light_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, text: str,
                         needles: tuple[str, ...]) -> None:
    f = tmp_path / name
    f.write_text(text)
    out = tmp_path / "o.png"
    assert_bad(capsys, ["cubemap", "diffuse", "--lights", f, "-o", out], name, *needles, output=out)
    with pytest.raises(InputError, match=name):
        load_lights(f)


def test_missing_light_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.png"
    assert_bad(capsys, ["cubemap", "reflect", "--lights", tmp_path / "nope.toml", "-o", out], "nope.toml",
               "no such", output=out)


def test_bad_probes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.png"
    for action in ("diffuse", "reflect"):
        assert_bad(capsys, ["cubemap", action, "--probe", tmp_path / "none.exr", "-o", out], "none.exr", output=out)
    truncated = tmp_path / "cut.exr"
    furnace(tmp_path, name="full.exr")
    truncated.write_bytes((tmp_path / "full.exr").read_bytes()[:200])
    assert_bad(capsys, ["cubemap", "diffuse", "--probe", truncated, "-o", out], "cut.exr", output=out)
    pixels = np.ones((8, 16, 3), np.float32)
    pixels[3, 4, 1] = np.nan
    nan_probe = tmp_path / "nan.exr"
    write_image(nan_probe, pixels)
    for action in ("diffuse", "reflect"):
        assert_bad(capsys, ["cubemap", action, "--probe", nan_probe, "-o", out], "nan.exr", "NaN", output=out)
    odd = tmp_path / "odd.exr"
    write_image(odd, np.ones((5, 7, 3), np.float32))
    assert_bad(capsys, ["cubemap", "diffuse", "--probe", odd, "-o", out], "odd.exr", "5", output=out)


@pytest.mark.parametrize("extra, needle", [
    ([], "no lights"),
    (["--probe", "PROBE", "--light", "dir:0,1,0"], "--probe cannot be combined with --light"),
    (["--probe", "PROBE", "--method", "brute", "--window", "hann"], "--window"),
    (["--light", "dir:0,1,0", "--method", "sh9"], "--method applies to --probe"),
    (["--light", "dir:0,1,0", "--accumulate", "hardware", "--exposure", "2"], "--exposure"),
    (["--light", "dir:0,1,0", "--exposure", "0"], "--exposure"),
    (["--light", "dir:0,1,0", "--format", "A8R8G8B8"], "--format applies to .dds"),
    (["--probe", "PROBE", "--input-size", "-1"], "--input-size"),
    (["--ambient", "1,2", "--size", "2"], "--ambient"),
    (["--ambient", "0.5,0.5,0.5", "--layout", "faces"], "placeholder"),
])
def test_bad_option_combinations(tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str],
                                 needle: str) -> None:
    probe = str(furnace(tmp_path))
    out = tmp_path / "o.png"
    argv: list[str | Path] = ["cubemap", "diffuse", *[probe if a == "PROBE" else a for a in extra], "-o", out]
    assert_bad(capsys, argv, needle, output=out)


def test_bad_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    light = ["--light", "dir:0,1,0"]
    assert_bad(capsys, ["cubemap", "diffuse", *light, "-o", tmp_path / "o.xyz"], "o.xyz", output=tmp_path / "o.xyz")
    # A missing folder is created (README, "Output files"), and removed again when the command fails.
    missing = tmp_path / "no" / "o.xyz"
    assert_bad(capsys, ["cubemap", "diffuse", *light, "-o", missing], "o.xyz")
    assert not missing.parent.exists()
    (tmp_path / "afile").write_text("")
    assert_bad(capsys, ["cubemap", "diffuse", *light, "-o", tmp_path / "afile" / "o.png"], "is a file, not a folder")

"""The HTML trace page: its data agree with ``ps14.tracing.trace``, it is self-contained, and in a real
headless Chromium a click on a pixel shows that pixel's trace.

The browser test drives Debian's ``chromium`` through ``chromedriver`` with the W3C WebDriver HTTP
protocol (plain ``urllib``, no extra package). Without them it is skipped, saying what to install:
``apt-get install chromium chromium-driver``.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ps14.cli.bindings import bind_textures
from ps14.html_trace import build_html, frame_trace, heat, png_bytes, write_html
from ps14.program import plan
from ps14.render import render
from ps14.scenes import ChapterScene, scene_inputs
from ps14.textures.io import read_image
from ps14.tracing import trace

ROOT = Path(__file__).resolve().parents[1]
LISTING = (ROOT / "programs" / "diffuse_cube_mapping.psh").read_text()
SIZE = 32
PROFILES = ("r200", "swiftshader", "ideal")
W3C_ELEMENT = "element-6066-11e4-a52e-4f735466cecf"


@pytest.fixture(scope="module")
def page_parts() -> dict[str, Any]:
    scene = ChapterScene("sphere", SIZE, SIZE)
    inputs = scene_inputs(scene)
    p = plan(LISTING)
    textures = bind_textures(LISTING, p.stages, scene)
    frame = render(p, scene, "r200", textures=textures, inputs=inputs)
    ft = frame_trace(p, dict(inputs), PROFILES, textures)
    page = build_html(ft, "test page", "three models", inputs.mask, frame.rgba8)
    return {"scene": scene, "inputs": inputs, "textures": textures, "frame": frame, "ft": ft, "page": page}


def test_png_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    path = tmp_path / "x.png"
    path.write_bytes(png_bytes(img))
    assert np.array_equal(read_image(path).pixels, img)


def test_frame_trace_equals_single_pixel_traces(page_parts: dict[str, Any]) -> None:
    ft = page_parts["ft"]
    for x, y in [(16, 16), (5, 20), (31, 0), (10, 11)]:
        one = trace(LISTING, PROFILES, textures=page_parts["textures"], inputs=dict(page_parts["inputs"]),
                    pixel=(x, y))
        assert {m: ft.rgba8[m][y, x].tolist() for m in PROFILES} == {m: list(one.rgba8[m]) for m in PROFILES}
        rows = [r for r in one.rows if r.kind in ("instruction", "input") and r.value is not None]
        assert any(st.text == "c0 (def)" for st in ft.steps)  # the inputs' conversion rows too
        for st in ft.steps:
            for m in st.values:
                if m not in PROFILES:
                    continue
                r = next(r for r in rows if r.line == st.line and r.model == m and r.instruction == st.text)
                assert tuple(st.values[m][y, x]) == r.value, (st.text, m)
                if m in st.codes:
                    assert tuple(int(c) for c in st.codes[m][y, x]) == r.codes
                assert st.own[m][y, x] == pytest.approx(r.own, abs=1e-9), (st.text, m)
                assert st.error[m][y, x] == pytest.approx(r.error, abs=1e-9), (st.text, m)


def test_page_is_self_contained_and_small(page_parts: dict[str, Any], tmp_path: Path) -> None:
    text = page_parts["page"].text
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", text)
    assert "<link" not in text and "@import" not in text
    m = re.search(r'id="image" alt="rendered frame" src="data:image/png;base64,([^"]+)"', text)
    assert m is not None
    png = tmp_path / "frame.png"
    png.write_bytes(base64.b64decode(m.group(1)))
    assert np.array_equal(read_image(png).pixels, page_parts["frame"].rgba8)
    assert page_parts["page"].traced == SIZE * SIZE
    # Every pixel of 32x32 in three models: ~1/16 of a 128x128 page (about 2 MB in two models).
    assert len(text) < 250_000
    path = tmp_path / "page.html"
    write_html(path, page_parts["page"])
    assert path.read_text(encoding="utf-8") == text


def test_heat_map_marks_where_models_differ(page_parts: dict[str, Any]) -> None:
    ft = page_parts["ft"]
    d = heat(ft)
    want = np.max([np.abs(ft.rgba8[m].astype(int) - ft.rgba8["r200"].astype(int)).max(axis=-1)
                   for m in PROFILES], axis=0)
    assert np.array_equal(d, want) and d.max() > 0


# -- the browser ------------------------------------------------------------------------------------

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _call(base: str, method: str, path: str, body: Any = None) -> Any:
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=20) as resp:
        return json.loads(resp.read() or b"null").get("value")


def _browser() -> tuple[str, str] | None:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    return (chromium, driver) if chromium and driver else None


@pytest.fixture()
def webdriver() -> Iterator[tuple[str, str]]:
    found = _browser()
    if found is None:
        pytest.skip("headless Chromium test needs chromium and chromedriver: apt-get install chromium chromium-driver")
    chromium, driver = found
    port = _free_port()
    proc = subprocess.Popen([driver, f"--port={port}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    profile = tempfile.mkdtemp(prefix="ps14-chromium-")
    session = None
    try:
        for _ in range(100):
            try:
                _call(base, "GET", "/status")
                break
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.05)
        args = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
                "--window-size=1000,1400", "--disable-dev-shm-usage"]
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome",
                                                 "goog:chromeOptions": {"binary": chromium, "args": args}}}}
        session = _call(base, "POST", "/session", caps)["sessionId"]
        yield base, session
    finally:
        if session is not None:
            try:
                _call(base, "DELETE", f"/session/{session}")
            except (urllib.error.URLError, ConnectionError):
                pass
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)


def _js(base: str, sid: str, script: str) -> Any:
    return _call(base, "POST", f"/session/{sid}/execute/sync", {"script": script, "args": []})


def _click_at(base: str, sid: str, selector: str, fx: float, fy: float) -> None:
    """Click the point at fractions (fx, fy) of an element's box, in viewport coordinates (the
    "element" origin is the centre of its visible part, which moves when it is partly scrolled off)."""
    box = _js(base, sid, f"var e = document.querySelector({selector!r}); e.scrollIntoView(); "
                         "var r = e.getBoundingClientRect(); return [r.left, r.top, r.width, r.height];")
    x, y = int(box[0] + fx * box[2]), int(box[1] + fy * box[3])
    actions = {"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
        {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": x, "y": y},
        {"type": "pointerDown", "button": 0}, {"type": "pointerUp", "button": 0}]}]}
    _call(base, "POST", f"/session/{sid}/actions", actions)


def test_click_on_the_heat_map_shows_the_trace_and_a_row_lights_its_line(
        page_parts: dict[str, Any], tmp_path: Path, webdriver: tuple[str, str]) -> None:
    base, sid = webdriver
    path = tmp_path / "trace.html"
    write_html(path, page_parts["page"])
    _call(base, "POST", f"/session/{sid}/window/rect", {"width": 1366, "height": 768})
    _call(base, "POST", f"/session/{sid}/url", {"url": path.resolve().as_uri()})
    # Three models fit a laptop's 1366-pixel window: nothing scrolls sideways.
    assert _js(base, sid, "return document.documentElement.scrollWidth") <= 1366
    ft = page_parts["ft"]
    d = heat(ft)
    ys, xs = np.nonzero(d == d.max())
    x, y = int(xs[0]), int(ys[0])  # where the models differ most
    _click_at(base, sid, "#heat", (x + 0.5) / SIZE, (y + 0.5) / SIZE)
    text = ""
    for _ in range(100):
        text = _js(base, sid, "return document.getElementById('trace').innerText")
        if f"pixel ({x}, {y})" in text:
            break
        time.sleep(0.05)
    assert f"pixel ({x}, {y})" in text
    one = trace(LISTING, PROFILES, textures=page_parts["textures"], inputs=dict(page_parts["inputs"]), pixel=(x, y))
    # Every model's value and codes of every input and instruction row, as ps14 trace prints them.
    for r in one.rows:
        if r.kind in ("instruction", "input") and r.value is not None:
            assert r.instruction in text
            assert " ".join(f"{v:+.5f}" for v in r.value) in text, (r.model, r.instruction)
            if r.codes is not None:
                assert "[" + " ".join(str(c) for c in r.codes) + "]" in text, (r.model, r.instruction)
    for m in PROFILES:
        assert f"({', '.join(str(v) for v in one.rgba8[m])})" in text
    # The table fits its pane: no sideways scrolling at 1366 pixels with three models.
    assert _js(base, sid, "var r = document.getElementById('right'); return r.scrollWidth <= r.clientWidth")
    # Click the row of the mul and find its source line lit.
    mul = next(r for r in one.rows if r.instruction.startswith("mul r3.xyz"))
    row = _call(base, "POST", f"/session/{sid}/element",
                {"using": "css selector", "value": f"tr.step[data-line='{mul.line}']"})[W3C_ELEMENT]
    _call(base, "POST", f"/session/{sid}/element/{row}/click", {})
    lit = _js(base, sid, "var e = document.querySelector('#src div.lit'); return e ? e.innerText : null")
    assert lit is not None and "mul r3.xyz, r4, r3" in lit and lit.strip().startswith(str(mul.line))


def test_cli_writes_html(tmp_path: Path) -> None:
    from ps14.cli import main

    out = tmp_path / "sub" / "t.html"
    assert main(["trace", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), "--size", "16x16",
                 "--html", str(out), "--pixel", "8,8"]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "data:image/png;base64," in text and '"blob":' in text
    assert not [p for p in os.listdir(out.parent) if p != "t.html"]


def test_cli_scene_pixel_trace(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    prog = str(ROOT / "programs" / "diffuse_cube_mapping.psh")
    assert main(["trace", prog, "--scene", "sphere", "--pixel", "20,12", "--size", "32x32"]) == 0
    out = capsys.readouterr().out
    scene = ChapterScene("sphere", 32, 32)
    p = plan(LISTING)
    want = trace(p, ("r200", "ideal"), textures=bind_textures(LISTING, p.stages, scene),
                 inputs=dict(scene_inputs(scene)), pixel=(20, 12)).table()
    assert want in out and "pixel (20, 12)" in out


@pytest.mark.parametrize("extra, words", [
    (["--pixel", "270,3"], ["outside the 256x256 frame"]),
    (["--pixel", "3"], ["--pixel", "X,Y"]),
    (["--scene", "sphere", "--pixel", "3,3", "--t0", "1,1,1,1"], ["--t0", "scene"]),
    (["--scene", "sphere"], ["--pixel"]),
    (["--pixel", "3,3", "--sampler", "0=filter:bogus"], ["--sampler"]),
    (["--size", "512x256", "--html", "x.html"], ["256x256", "--size"]),
])
def test_cli_trace_errors(extra: list[str], words: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    assert main(["trace", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert all(w in err for w in words), err

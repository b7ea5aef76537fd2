"""The HTML trace page: its data agree with ``ps14.trace.trace``, it is self-contained, and in a real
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
from ps14.html_trace import build_html, png_bytes, trace_json, trace_pixels, traced_pixels, write_html
from ps14.program import plan
from ps14.render import render
from ps14.scenes import ChapterScene, scene_inputs
from ps14.textures.io import read_image
from ps14.trace import trace

ROOT = Path(__file__).resolve().parents[1]
LISTING = (ROOT / "programs" / "diffuse_cube_mapping.psh").read_text()
SIZE = 32
W3C_ELEMENT = "element-6066-11e4-a52e-4f735466cecf"


@pytest.fixture(scope="module")
def page_parts() -> dict[str, Any]:
    scene = ChapterScene("sphere", SIZE, SIZE)
    inputs = scene_inputs(scene)
    p = plan(LISTING)
    textures = bind_textures(LISTING, p.stages, scene)
    frame = render(p, scene, "r200", textures=textures, inputs=inputs)
    pixels = traced_pixels(SIZE, SIZE)
    traces = trace_pixels(p, dict(inputs), pixels, ("r200", "ideal"), textures)
    page = build_html(frame.rgba8, traces, "test page", "r200 vs ideal", frame.shaded)
    return {"scene": scene, "inputs": inputs, "textures": textures, "frame": frame, "traces": traces,
            "page": page}


def test_png_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    path = tmp_path / "x.png"
    path.write_bytes(png_bytes(img))
    assert np.array_equal(read_image(path).pixels, img)


def test_traced_pixels_cover_small_frames_and_stay_in_budget() -> None:
    assert len(traced_pixels(32, 32)) == 1024
    big = traced_pixels(512, 384, 1000)
    assert len(big) <= 1000 and len(set(big)) == len(big)
    assert all(0 <= x < 512 and 0 <= y < 384 for x, y in big)
    # Whole 2x2 quads: each traced pixel's quad partner is traced too.
    s = set(big)
    assert all((x ^ 1, y) in s and (x, y ^ 1) in s for x, y in big)


def test_batched_traces_equal_single_pixel_traces(page_parts: dict[str, Any]) -> None:
    for xy in [(16, 16), (5, 20), (31, 0), (10, 11)]:
        one = trace(LISTING, ("r200", "ideal"), textures=page_parts["textures"], inputs=dict(page_parts["inputs"]),
                    pixel=xy)
        assert page_parts["traces"][xy] == one, xy


def test_page_is_self_contained_and_small(page_parts: dict[str, Any], tmp_path: Path) -> None:
    text = page_parts["page"].text
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", text)
    assert "<link" not in text and "@import" not in text
    m = re.search(r'src="data:image/png;base64,([^"]+)"', text)
    assert m is not None
    png = tmp_path / "frame.png"
    png.write_bytes(base64.b64decode(m.group(1)))
    assert np.array_equal(read_image(png).pixels, page_parts["frame"].rgba8)
    # 1024 traced pixels: well under the page budget (4096 pixels stay under 5 MB).
    assert len(text) < 1_500_000
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S).group(1))
    assert data == json.loads(json.dumps(trace_json(page_parts["traces"], page_parts["frame"].shaded)))
    path = tmp_path / "page.html"
    write_html(path, page_parts["page"])
    assert path.read_text(encoding="utf-8") == text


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


def test_click_shows_the_pixels_trace(page_parts: dict[str, Any], tmp_path: Path,
                                      webdriver: tuple[str, str]) -> None:
    base, sid = webdriver
    path = tmp_path / "trace.html"
    write_html(path, page_parts["page"])
    _call(base, "POST", f"/session/{sid}/url", {"url": path.resolve().as_uri()})
    img = _call(base, "POST", f"/session/{sid}/element", {"using": "css selector", "value": "#image"})[W3C_ELEMENT]
    rect = _call(base, "GET", f"/session/{sid}/element/{img}/rect")
    scale = rect["width"] / SIZE
    x, y = 21, 12  # an object pixel
    assert page_parts["frame"].shaded[y, x]
    # Pointer offsets are from the element's centre (W3C WebDriver, "element" origin).
    dx = int((x + 0.5) * scale - rect["width"] / 2)
    dy = int((y + 0.5) * scale - rect["height"] / 2)
    actions = {"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
        {"type": "pointerMove", "duration": 0, "origin": {W3C_ELEMENT: img}, "x": dx, "y": dy},
        {"type": "pointerDown", "button": 0}, {"type": "pointerUp", "button": 0}]}]}
    _call(base, "POST", f"/session/{sid}/actions", actions)
    text = _call(base, "POST", f"/session/{sid}/execute/sync",
                 {"script": "return document.getElementById('trace').innerText", "args": []})
    assert f"pixel ({x}, {y})" in text
    expected = page_parts["traces"][(x, y)]
    for line in expected.table().splitlines()[2:]:
        cells = [c.strip() for c in line.split(" | ")]
        if cells[0] == "output rgba8":
            assert cells[2] in text  # the r200 output, e.g. (81, 41, 33, 255)
            continue
        if cells[1] == "phase":
            continue
        assert cells[1] in text  # the instruction
        assert cells[2] in text and cells[3] in text, cells  # r200 value with codes, ideal value


def test_cli_writes_html(tmp_path: Path) -> None:
    from ps14.cli import main

    out = tmp_path / "sub" / "t.html"
    assert main(["trace", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), "--size", "16x16",
                 "--html", str(out), "--pixel", "8,8"]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "data:image/png;base64," in text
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
    (["--pixel", "70,3"], ["outside the 64x64 frame"]),
    (["--pixel", "3"], ["--pixel", "X,Y"]),
    (["--scene", "sphere", "--pixel", "3,3", "--t0", "1,1,1,1"], ["--t0", "scene"]),
    (["--scene", "sphere"], ["--pixel"]),
    (["--pixel", "3,3", "--sampler", "0=filter:bogus"], ["--sampler"]),
])
def test_cli_trace_errors(extra: list[str], words: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    assert main(["trace", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert all(w in err for w in words), err

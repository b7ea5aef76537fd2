"""The worked examples of docs/models.md and docs/reference.md stay true: each fenced ``ps14-example``
block is run and its results compared; and no doc or docstring cites a path outside the repository.

Block format::

    ```ps14-example
    mul r0, c0, c1                       <- the listing ("ps.1.4" is added when missing)
    with c0 = 0.5, c1 = 0.5              <- inputs: name = v (all four components) or (x, y, z, w);
                                            "exact inputs", texN = point|linear a, b, ... (a 1-row
                                            grey texture of those bytes, clamped), bumpN = (m00, m01, m10, m11)
    r200         r0.x = 0.251953125 (code 1032)
    float32      rgba8 = (64, 64, 64, 64)
    ideal        killed
    ```
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ps14

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "docs" / "models.md", ROOT / "docs" / "reference.md"]
BLOCK = re.compile(r"```ps14-example\n(.*?)```", re.S)
RESULT = re.compile(r"^(\w+)\s+(?:(killed)|rgba8 = \(([^)]*)\)|(r\d)\.([xyzw]) = (\S+)(?: \(code (-?\d+)\))?)\s*$")


def _vector(text: str) -> tuple[float, ...]:
    vals = [float(eval(x, {}, {})) for x in text.strip().strip("()").split(",")]  # numbers like 3/4096
    return tuple(vals * 4) if len(vals) == 1 else tuple(vals)


def _inputs(line: str) -> tuple[dict[str, Any], dict[int, Any], dict[int, Any], bool]:
    regs: dict[str, Any] = {}
    textures: dict[int, Any] = {}
    bump: dict[int, Any] = {}
    exact = False
    # Split on commas outside parentheses.
    parts, depth, cur = [], 0, ""
    for ch in line:
        depth += ch == "("
        depth -= ch == ")"
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    for part in (p.strip() for p in parts):
        if part == "exact inputs":
            exact = True
            continue
        name, value = (x.strip() for x in part.split("=", 1))
        if name.startswith("tex"):
            mode, texels = value.split(" ", 1)
            grey = np.array([int(v) for v in texels.replace(" ", "").split(";")], dtype=np.uint8)
            img = np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)[None]
            textures[int(name[3:])] = ps14.texture_2d(img, filter=mode, address="clamp")  # type: ignore[arg-type]
        elif name.startswith("bump"):
            bump[int(name[4:])] = _vector(value)
        else:
            regs[name] = _vector(value)
    return regs, textures, bump, exact


def examples() -> list[tuple[str, int, str]]:
    found = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in BLOCK.finditer(text):
            found.append((doc.name, text[: m.start()].count("\n") + 1, m.group(1)))
    return found


def test_docs_have_worked_examples() -> None:
    per_doc: dict[str, int] = {}
    for name, _, _ in examples():
        per_doc[name] = per_doc.get(name, 0) + 1
    assert per_doc.get("models.md", 0) >= 8 and per_doc.get("reference.md", 0) >= 25, per_doc


@pytest.mark.parametrize("doc, line, block", examples(), ids=[f"{d}:{n}" for d, n, _ in examples()])
def test_worked_example(doc: str, line: int, block: str) -> None:
    lines = [x for x in block.splitlines() if x.strip()]
    at = next(i for i, x in enumerate(lines) if x.startswith("with ") or RESULT.match(x))
    listing = "\n".join(lines[:at])
    if not listing.lstrip().startswith("ps.1.4"):
        listing = "ps.1.4\n" + listing
    regs, textures, bump, exact = ({}, {}, {}, False)
    rest = lines[at:]
    if rest and rest[0].startswith("with "):
        regs, textures, bump, exact = _inputs(rest[0][5:])
        rest = rest[1:]
    assert rest, "an example needs at least one result line"
    for res_line in rest:
        m = RESULT.match(res_line)
        assert m, f"{doc}:{line}: cannot read result line {res_line!r}"
        model, killed, rgba8, reg, comp, value, code = m.groups()
        r = ps14.run_pixel(listing, model, textures=textures or None, bump=bump or None, exact_inputs=exact, **regs)
        if killed:
            assert r.killed, res_line
        elif rgba8 is not None:
            assert r.rgba8 == tuple(int(x) for x in rgba8.split(",")), (res_line, r.rgba8)
        else:
            k = "xyzw".index(comp)
            got = r.registers[reg][k]
            assert got == pytest.approx(float(eval(value, {}, {})), abs=1e-9), (res_line, got)
            if code is not None:
                assert r.raw[reg][k] == int(code), (res_line, r.raw[reg][k])


def test_nothing_cites_paths_outside_the_repository() -> None:
    targets = ["ps14", "docs", "README.md"]
    out = subprocess.run(["grep", "-rn", "shared/", *targets], cwd=ROOT, capture_output=True, text=True).stdout
    assert out == "", out
    out = subprocess.run(["grep", "-rn", r"numeric-model.md\|spec/ps14.md\|cubemaps.md", *targets], cwd=ROOT,
                         capture_output=True, text=True).stdout
    # docs/cubemaps.md is the repository's own; nothing else may cite the outside specs.
    bad = [x for x in out.splitlines() if "spec/" in x or "numeric-model.md" in x or
           re.search(r"(?<!docs/)cubemaps\.md", x)]
    assert bad == [], bad


def test_readme_trace_example_is_real_output(capsys: pytest.CaptureFixture[str]) -> None:
    import shlex

    from ps14.cli import main

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("<!-- trace-example -->\n```console\n", 1)[1].split("\n```", 1)[0]
    command, _, shown = block.partition("\n")
    args = shlex.split(command.removeprefix("$ "))
    assert args[0] == "ps14"
    import os

    here = os.getcwd()
    os.chdir(ROOT)
    try:
        assert main(args[1:]) == 0
    finally:
        os.chdir(here)
    out = capsys.readouterr().out
    assert out.rstrip("\n") == shown.rstrip("\n")
    # One line per instruction, within 100 columns.
    assert max(len(x) for x in out.splitlines()) <= 100
    assert sum(1 for x in out.splitlines() if x[:4].strip().isdigit()) == 5

"""Help texts and generated documents tell the truth: every example in a ``--help`` parses and names
files that exist (the cheap ones run), and the generated documents carry no machine's absolute
paths. (tests/test_docs.py checks the hand-written documents.)"""

from __future__ import annotations

import glob
import re
import shlex
from pathlib import Path

import pytest

from ps14.cli import COMMANDS, build_parser

ROOT = Path(__file__).resolve().parents[1]


def test_benchmarks_md_has_no_absolute_paths() -> None:
    text = (ROOT / "BENCHMARKS.md").read_text()
    found = re.findall(r"(?<![\w.])/(?:work|home|root|tmp|Users|usr)/\S*", text)
    assert not found, found


def examples(command: str) -> list[list[str]]:
    """Every ``ps14 ...`` line of a subcommand's ``--help`` examples (and of its actions'), split
    into words, comments dropped."""
    parser = build_parser((command,))
    sub = next(a for a in parser._subparsers._group_actions if hasattr(a, "choices"))  # type: ignore[union-attr]
    helps = [sub.choices[command]]
    for action in helps[0]._actions:
        if hasattr(action, "choices") and isinstance(action.choices, dict):
            helps += list(action.choices.values())
    lines: list[list[str]] = []
    for p in helps:
        for line in (p.epilog or "").splitlines():
            line = line.strip()
            if line.startswith("ps14 "):
                words = shlex.split(line, comments=True)
                if words not in lines:
                    lines.append(words)
    return lines


#: Options whose value is a file the command reads.
INPUT_OPTIONS = {"--probe", "--inputs", "--lights", "--tex", "--cube", "--redraw"}


def input_files(words: list[str]) -> list[str]:
    """The files an example reads: positional words that look like paths, and input options' values
    (``--tex 0=bricks.png`` -> ``bricks.png``)."""
    out: list[str] = []
    skip_next = False
    for i, word in enumerate(words[2:], start=2):
        if skip_next:
            skip_next = False
            continue
        if word.startswith("-"):
            skip_next = True
            if word in INPUT_OPTIONS and i + 1 < len(words):
                out.append(words[i + 1].split("=", 1)[-1])
            continue
        if "." in word and not word.replace(".", "").replace(",", "").isdigit():
            out.append(word)
    return out


@pytest.mark.parametrize("command", COMMANDS)
def test_help_examples_parse_and_name_real_files(command: str) -> None:
    """Each example parses with its subcommand's parser; a file it reads in one of the repository's
    folders (``programs/...``, ``ps14/data/...``) exists there, and none is outside the repository
    (a user's clone has no ``../shared`` beside it). Other names (``my.psh``, ``engine/water.cpp``)
    stand for the user's own files."""
    lines = examples(command)
    assert lines, f"ps14 {command} --help has no examples"
    for words in lines:
        if "--help" not in words:
            build_parser((words[1],)).parse_args(words[1:])  # SystemExit (a usage error) fails the test
        for name in input_files(words):
            parts = Path(name).parts
            assert ".." not in parts, f"{' '.join(words)}: {name} is outside the repository"
            if len(parts) > 1 and (ROOT / parts[0]).is_dir() and "{face}" not in name:
                assert list(ROOT.glob(name)), f"{' '.join(words)}: {name} does not exist"


#: Examples cheap enough to run in the test suite (the others render large frames or run the study),
#: each group in one folder in this order (disasm reads what asm wrote).
RUN = (("asm", "disasm"), ("check",), ("ops",), ("trace",), ("run",))


@pytest.mark.parametrize("commands", RUN, ids=lambda c: "+".join(c))
def test_help_examples_run(commands: tuple[str, ...], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                           capsys: pytest.CaptureFixture[str]) -> None:
    """The examples whose inputs are the repository's own files (or what an earlier example of the
    same command wrote) run and exit 0, in a folder that holds the repository's programs/."""
    from ps14.cli import main

    (tmp_path / "programs").symlink_to(ROOT / "programs")
    monkeypatch.chdir(tmp_path)
    ran = 0
    for words in [w for command in commands for w in examples(command)]:
        if any(not glob.glob(name) for name in input_files(words)):
            continue  # a placeholder for the user's own file
        words = [x for w in words for x in (sorted(glob.glob(w)) if "*" in w else [w])]  # as a shell would
        if "--size" in words:  # the frame size does not change what is checked; keep the run small
            words = words[: words.index("--size") + 1] + ["32x32"] + words[words.index("--size") + 2:]
        code = main(words[1:])
        out, err = capsys.readouterr()
        assert code == 0, (words, out, err)
        ran += 1
    assert ran >= len(commands), f"only {ran} examples of {commands} ran"


def test_shipped_probe_is_as_its_readme_says() -> None:
    import numpy as np

    from ps14.textures import io

    text = (ROOT / "ps14" / "data" / "README.md").read_text()
    pixels = np.asarray(io.read_image(ROOT / "ps14" / "data" / "courtyard.exr").pixels, dtype=np.float64)
    assert pixels.shape == (512, 1024, 3) and "1024x512" in text
    assert f"-{abs(pixels.min()):.5f}".rstrip("0") in text.replace("\n", " ")  # -0.00016
    assert f"to {pixels.max():.0f}" in text.replace("\n", " ")  # 55

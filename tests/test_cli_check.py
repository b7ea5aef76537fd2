"""``ps14 check``, ``ps14 ops`` and ``--help`` as a user meets them: exit codes, what is printed, and
never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from ps14.cli import COMMANDS, main

ROOT = Path(__file__).resolve().parents[1]
VALID = sorted((ROOT / "programs").glob("*.psh"))
INVALID = sorted((ROOT / "programs" / "invalid").glob("*.psh"))


def test_chapter_listing_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(ROOT / "programs" / "diffuse_cube_mapping.psh")]) == 0
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


def test_all_valid_programs_at_once(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", *map(str, VALID)]) == 0
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_program_prints_expected_diagnostics(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    for line in path.with_suffix(".expected").read_text().split("\n"):
        if not line.strip():
            continue
        code, lineno, col = line.split()
        assert f"{path}:{lineno}:{col}: error {code}:" in out
    assert "Traceback" not in out
    assert "^" in out  # the caret under the offending token


def test_missing_file_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["check", str(tmp_path / "nope.psh")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and "nope.psh" in err[0] and "cannot read" in err[0]


def test_binary_garbage_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    junk = tmp_path / "junk.bin"
    junk.write_bytes(bytes(range(256)) * 3)
    assert main(["check", str(junk)]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and "junk.bin" in err[0]


def test_worst_status_wins(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["check", str(VALID[0]), str(INVALID[0]), str(tmp_path / "missing.psh")]) == 2


def test_codes_lists_every_code(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--codes"]) == 0
    out = capsys.readouterr().out
    for path in INVALID:
        assert path.stem.split("_")[0] in out


def test_ops_lists_the_table(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14 import isa

    assert main(["ops"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in isa.OPCODES)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_shows_an_example(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "ps14 " + command.split()[0] in out


def test_no_command_prints_help_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_every_code_ps14_can_print_is_listed_by_check_codes(capsys: pytest.CaptureFixture[str]) -> None:
    import re

    from ps14.cli import main

    root = Path(__file__).resolve().parents[1] / "ps14"
    raised = set()
    for path in root.rglob("*.py"):
        raised |= set(re.findall(r"""["']([PVR][0-9]{3})["']""", path.read_text(encoding="utf-8")))
    raised -= {"R200"}  # the model's class name, not a code
    assert "R000" in raised and len(raised) > 50
    assert main(["check", "--codes"]) == 0
    listed = {line.split()[0] for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert raised <= listed, sorted(raised - listed)

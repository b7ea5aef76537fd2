"""Running the ``ps14`` command line in-process, as the CLI tests do."""

from __future__ import annotations

from pathlib import Path

import pytest

from ps14 import cli


def ps14(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    """``ps14 ARGV...``: (exit code, stdout, stderr)."""
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def error_lines(err: str) -> list[str]:
    """The lines of stderr other than ``ps14: warning: ...`` lines about a listing's bindings."""
    return [line for line in err.strip().splitlines() if not line.startswith("ps14: warning: ")]


def assert_bad(capsys: pytest.CaptureFixture[str], argv: list[str | Path], *needles: str,
               output: Path | None = None) -> str:
    """Exit 2, one ``ps14: ...`` error line on stderr holding every needle (after any ``ps14:
    warning: ...`` lines about the listing's bindings), no traceback, nothing written (neither
    ``output`` nor a temporary file beside it). Returns that line."""
    code, out, err = ps14(capsys, *argv)
    assert code == 2, (out, err)
    lines = error_lines(err)
    assert len(lines) == 1 and lines[0].startswith("ps14: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    if output is not None:
        assert not output.exists()
        assert not [p for p in output.parent.iterdir() if p.name.startswith(".")], "temporary file left"
    return lines[0]

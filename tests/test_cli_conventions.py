"""Conventions every subcommand shares: one exit-code scheme, ``--version``, and a ``ps14 check``
that imports only what checking needs (it runs in editors and pre-commit hooks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import ps14
from ps14.cli import COMMANDS, SUMMARIES, build_parser, chosen_command, exit_code, main
from ps14.diagnostics import Diagnostic, InputError, PS14Error, ShaderError

from .clitools import ps14 as run_cli

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "programs" / "diffuse_cube_mapping.psh"


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"ps14 {ps14.__version__}"


def test_exit_code_of_each_error_kind() -> None:
    assert exit_code(ShaderError([Diagnostic("V201", "bad", 2, 1)])) == 1
    assert exit_code(ShaderError("the program reads t1 but no value was given for it")) == 2
    assert exit_code(InputError("x.png: no such file")) == 2
    assert exit_code(PS14Error("unknown number model 'fixed'")) == 2


@pytest.mark.parametrize("argv", [
    ["trace", str(CHAPTER), "--profiles", "r200,fixed", "--t0", "0,0,0,1"],
    ["trace", str(CHAPTER), "--profiles", "r200,fixed", "--pixel", "1,1"],
    ["run", str(CHAPTER), "--profile", "R200"],
    ["run", str(CHAPTER), "--engine", "fast"],
    ["check"],
    ["frobnicate"],
])
def test_bad_usage_exits_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(argv)
    except SystemExit as err:  # argparse's own usage errors
        code = int(err.code or 0)
    assert code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_unmet_inputs_exit_2_and_invalid_listing_exits_1(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    # t1 is read but the trace gives only t0: bad input, not a bad listing.
    reads_t1 = tmp_path / "t1.psh"
    reads_t1.write_text("ps.1.4\ntexcrd r0.rgb, t1\n")
    code, _, err = run_cli(capsys, "trace", reads_t1, "--t0", "0.5,0.5,0,1")
    assert code == 2 and "t1" in err, err
    bad = tmp_path / "bad.psh"
    bad.write_text("ps.1.4\nmov r0, t0\n")
    for argv in (["check", bad], ["trace", bad, "--t0", "0,0,0,1"], ["asm", bad, "-o", tmp_path / "b.bin"]):
        code, out, err = run_cli(capsys, *argv)
        assert code == 1 and "bad.psh:2" in out + err, (argv, out, err)


def test_only_the_chosen_subcommand_is_built() -> None:
    assert chosen_command(["check", "x.psh"]) == "check"
    assert chosen_command(["--version"]) is None and chosen_command(["nope"]) is None
    parser = build_parser(("check",))
    help_text = parser.format_help()
    assert all(name in help_text for name in COMMANDS)
    assert all(summary.split()[0] in help_text for summary in SUMMARIES.values())


CHECK_IMPORTS = """
import sys, time
t = time.process_time()
from ps14.cli import main
code = main(["check", sys.argv[1]])
print(time.process_time() - t)
print(",".join(m for m in ("numpy", "numba", "ps14.scenes", "OpenImageIO", "ps14.textures", "ps14.machine", "tqdm")
               if m in sys.modules))
sys.exit(code)
"""


def test_check_imports_only_what_it_uses() -> None:
    # A fresh interpreter: the test process has long imported everything.
    done = subprocess.run([sys.executable, "-c", CHECK_IMPORTS, str(CHAPTER)], capture_output=True, text=True,
                          cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    seconds, heavy = done.stdout.splitlines()
    assert heavy == "", f"ps14 check imported {heavy}"
    # CPU seconds of the imports and the check (steadier than wall time on a shared machine), with a
    # generous bound: about 0.25 s on an idle 2-core machine, 0.7-0.9 s when it imported everything.
    assert float(seconds) < 1.0, seconds


def test_public_names_are_lazy_but_all_there() -> None:
    done = subprocess.run([sys.executable, "-c", "import sys, ps14; print('ps14.machine' in sys.modules)"],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.stdout.strip() == "False", done.stderr
    for name in ps14.__all__:
        assert getattr(ps14, name) is not None
    assert set(ps14.__all__) <= set(dir(ps14))
    with pytest.raises(AttributeError):
        ps14.no_such_name  # noqa: B018


def test_progress_bars_only_on_a_terminal_or_asked(capsys: pytest.CaptureFixture[str]) -> None:
    from ps14 import progress

    list(progress.each(range(3), 3, "counting"))  # stderr is captured: no terminal, no bar
    assert "counting" not in capsys.readouterr().err
    with progress.policy(True):
        list(progress.each(range(3), 3, "counting"))
        list(progress.each(range(3), 3, "hidden", hide=True))
    err = capsys.readouterr().err
    assert "counting" in err and "hidden" not in err
    with progress.policy(False):
        assert not progress.enabled()


def test_progress_option_shows_the_reference_engine_bar(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    from ps14 import progress

    monkeypatch.setattr(progress, "MIN_PIXELS", 1)  # the 8x8 frame counts as large
    argv = ["run", str(CHAPTER), "--engine", "reference", "--size", "8x8", "-o", str(tmp_path / "o.png")]
    assert main([*argv, "--progress"]) == 0
    assert "reference engine" in capsys.readouterr().err
    assert main(argv) == 0
    assert "reference engine" not in capsys.readouterr().err


def test_progress_option_shows_the_html_trace_bars(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """The HTML trace's two long steps (tracing each model over the frame, packing the planes) show
    bars with --progress, and a frame below progress.MIN_PIXELS shows none."""
    from ps14 import progress

    argv = ["trace", str(CHAPTER), "--size", "8x8", "--html", str(tmp_path / "t.html")]
    assert main([*argv, "--progress"]) == 0
    assert "HTML trace" not in capsys.readouterr().err  # 64 pixels: no bar even when asked
    monkeypatch.setattr(progress, "MIN_PIXELS", 1)
    assert main([*argv, "--progress"]) == 0
    err = capsys.readouterr().err
    assert "HTML trace: models" in err and "HTML trace: packing" in err
    assert main(argv) == 0
    assert "HTML trace" not in capsys.readouterr().err

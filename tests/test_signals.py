"""A command stopped by a signal (SIGTERM, SIGHUP, SIGINT) leaves nothing behind: no output, no
temporary file, no folder it created, no worker process; it exits with 128 + the signal and one
``ps14: ...`` line. Each case is a real ``ps14`` process sent the signal while it writes its files
with forked workers running (``PS14_PROCESSES=2``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ps14.cli import Terminated, terminating_signals
from ps14.outputs import HeldSignals, OutputSet
from tests.conftest import ROOT

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; the fork path is Linux-only")


def _session(sid: int) -> list[int]:
    """Pids of the processes of session ``sid`` (a command started in a session of its own, and
    every process it forked)."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as f:
                stat = f.read()
        except OSError:
            continue
        # Fields after the command name (which may hold spaces, in parentheses): state, ppid, pgrp,
        # session, ...; a zombie is gone already but for its parent's wait.
        fields = stat[stat.rindex(b")") + 2:].split()
        if int(fields[3]) == sid and fields[0] != b"Z":
            found.append(int(entry))
    return found


def _stop_mid_write(argv: list[str], folder: Path, signum: int) -> tuple[subprocess.CompletedProcess[str], bool, int]:
    """Start ``ps14 ARGV`` in a session of its own, send it ``signum`` once a temporary file is in
    ``folder`` (and, where one shows up meanwhile, a forked worker is running), then wait for it.
    Returns the finished process, whether a worker was running when the signal was sent, and the
    session's id (the command's pid)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), PS14_PROCESSES="2")
    proc = subprocess.Popen([sys.executable, "-m", "ps14", *argv], cwd=folder.parent, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    worker = False
    try:
        deadline = time.monotonic() + 240
        tmp_seen = None
        while time.monotonic() < deadline and proc.poll() is None:
            if folder.is_dir() and any(p.name.startswith(".") for p in folder.iterdir()):
                tmp_seen = tmp_seen or time.monotonic()
                worker = len(_session(proc.pid)) > 1
                # With a temporary in place, wait (a little) for the moment a worker runs too.
                if worker or time.monotonic() - tmp_seen > 20:
                    break
            time.sleep(0.005)
        assert proc.poll() is None, "the command ended before it could be stopped: " + proc.communicate()[1]
        assert tmp_seen is not None, "no temporary file appeared in time"
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), worker, proc.pid


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_run_stopped_by_a_signal_leaves_nothing(tmp_path: Path, signum: int) -> None:
    folder = tmp_path / "new"  # created by the command, so it must go too
    done, worker, sid = _stop_mid_write(
        ["run", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), "--size", "2048x2048", "--engine", "numpy",
         "-o", str(folder / "x.png"), "--float", str(folder / "x.exr")], folder, signum)
    assert done.returncode == 128 + signum, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert lines and lines[-1].startswith("ps14: ") and "Traceback" not in done.stderr, done.stderr
    assert ("interrupted" if signum == signal.SIGINT else signal.Signals(signum).name) in lines[-1]
    assert list(tmp_path.iterdir()) == [], "left behind: " + ", ".join(str(p) for p in tmp_path.rglob("*"))
    assert _session(sid) == [], "a worker process survived"
    assert worker, "no forked worker was running when the signal came: the test did not test that"


def test_terminating_signals_raise_terminated_and_are_restored() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated) as info, terminating_signals():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1)  # the handler raises here
    assert info.value.signum == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) == before


def test_an_ignored_signal_stays_ignored() -> None:
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as under nohup
    try:
        with terminating_signals():
            assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, old)


def test_a_signal_during_discard_waits_until_every_temporary_is_gone(tmp_path: Path) -> None:
    """A second interrupt that comes while the first one's cleanup runs does not cut it short."""
    outs = OutputSet()
    for k in range(5):
        outs.write_text(tmp_path / f"{k}.txt", "x")
    real_unlink = os.unlink
    sent = []

    def unlink_then_signal(path: os.PathLike[str] | str) -> None:
        real_unlink(path)
        if not sent:
            sent.append(1)
            os.kill(os.getpid(), signal.SIGINT)  # arrives after the first removal

    with pytest.raises(KeyboardInterrupt):
        os.unlink = unlink_then_signal  # type: ignore[assignment]
        try:
            outs.discard()
        finally:
            os.unlink = real_unlink
    assert sent and list(tmp_path.iterdir()) == []


def test_held_signals_are_delivered_after_the_block() -> None:
    order = []
    with pytest.raises(KeyboardInterrupt):
        with HeldSignals():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            order.append("block ran to its end")
    assert order == ["block ran to its end"]


def test_an_interrupted_kernel_file_save_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ps14.engines import native

    def interrupted(src: object, dst: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        native.save(tmp_path / "k.o", b"object code")
    assert list(tmp_path.iterdir()) == []

"""The numpy engine's forked worker processes (ps14.engines.forking): the process count never
changes a result (random programs, the chapter, kill masks and depth), the result is private
memory, a failing child's tiles are run again by the parent, an error anywhere reaches the caller
with no child left behind, and a process with threads of its own never forks.

Each check runs in a fresh interpreter: this test process may have started threads (numba's, by
the compiled engine's tests), and then the engine rightly refuses to fork.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.clitools import ps14
from tests.conftest import ROOT

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the fork path is Linux-only")

PRELUDE = textwrap.dedent("""
    import os, sys, threading
    import numpy as np
    import ps14
    from ps14.engines import forking, vector
    from ps14.machine import finish_result, prepare

    def run(job, processes, tile=vector.TILE):
        return finish_result(job, vector.execute(job, tile=tile, processes=processes), "numpy")

    def no_children():
        try:
            os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return True
        return False
""")


def _run(body: str) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT), PS14_PROCESSES="4")
    proc = subprocess.run([sys.executable, "-c", PRELUDE + textwrap.dedent(body)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "ok" in proc.stdout.split(), proc.stdout + proc.stderr


def test_random_programs_give_the_same_bits_in_any_number_of_processes() -> None:
    _run("""
        from hypothesis import given, settings, strategies as st
        from tests.test_planes import PROFILES, _job
        from tests.strategies import valid_program_parts

        assert forking.workers_for(10, 3) == 3, forking.os_threads()

        @settings(max_examples=40, deadline=None, database=None)
        @given(valid_program_parts(max_instructions=6), st.integers(0, 2 ** 32 - 1),
               st.sampled_from(PROFILES), st.booleans(), st.integers(2, 3))
        def check(parts, seed, profile, linear, processes):
            job = _job(parts, seed, profile, (20, 30), linear)
            one = run(job, 1, tile=8)  # 2 rows a tile: 10 tiles
            many = run(job, processes, tile=8)
            assert one.same_bits(many), parts.text

        check()
        assert no_children()
        print("ok")
    """)


def test_the_chapter_kill_masks_and_depth_in_processes() -> None:
    _run("""
        from ps14.scenes.chapter import ChapterScene, chapter_textures, scene_inputs
        text = open("programs/diffuse_cube_mapping.psh").read()
        scene = ChapterScene(width=512, height=256)  # 4 tiles of 32k pixels
        scene_in, scene_tex = dict(scene_inputs(scene)), chapter_textures(scene)
        assert forking.workers_for(4) > 1
        rng = np.random.default_rng(3)
        src = ("ps.1.4\\ntexcrd r1.rgb, t0\\ntexcrd r5.rgb, t1\\nmad r3.rgb, r1_bx2, r5, r1\\nphase\\n"
               "texdepth r5\\ntexkill r3\\nmov r0.rgb, r3\\n+mov r0.a, r1.b")
        inputs = {"t0": rng.uniform(-0.2, 1, (256, 512, 4)), "t1": rng.uniform(0, 1, (256, 512, 4))}
        for profile in ("r200", "float32", "ideal"):
            job = prepare(src, inputs, None, None, None, profile)
            one, many = run(job, 1), run(job, 4)
            assert one.killed.any() and not one.killed.all() and one.depth is not None
            assert one.same_bits(many), profile
        job = prepare(text, scene_in, None, scene_tex, None, "r200")
        one = run(job, 1)
        assert one.rgba8.any() and one.same_bits(run(job, 2)) and one.same_bits(run(job, 3))
        # the result is private memory: a later fork of the caller's own does not share it
        many = run(job, 2)
        keep = many.rgba8.copy()
        pid = os.fork()
        if pid == 0:
            many.rgba8[...] = 0
            os._exit(0)
        os.waitpid(pid, 0)
        assert np.array_equal(many.rgba8, keep)
        assert no_children()
        print("ok")
    """)


def test_a_failing_child_is_rerun_and_an_error_reaches_the_caller() -> None:
    _run("""
        rng = np.random.default_rng(4)
        src = "ps.1.4\\ntexcrd r1.rgb, t0\\nmul r0.rgb, r1, r1\\n+mov r0.a, r1.b"
        inputs = {"t0": rng.uniform(-1, 1, (256, 512, 4))}  # 4 tiles
        job = prepare(src, inputs, None, None, None, "r200")
        assert forking.workers_for(4, 2) == 2
        want = run(job, 1)
        parent, original = os.getpid(), vector._Frame.run
        here = []

        def crash_in_children(self, span, out):
            if os.getpid() != parent:
                os.kill(os.getpid(), 9)  # as if killed: its tiles are the parent's to run
            here.append(span[0] // 32768)
            original(self, span, out)

        vector._Frame.run = crash_in_children
        assert run(job, 2).same_bits(want)
        # every tile ran here once: the ones this process took, and the one the child held
        assert sorted(here) == [0, 1, 2, 3], here

        def fail_on_a_tile(tile):
            def run_tile(self, span, out):
                if span[0] == tile * 32768:
                    raise RuntimeError(f"tile {tile}")
                original(self, span, out)
            return run_tile

        # a child's tile (rerun here, raising), and this process's own while the child still runs
        for tile in (3, 0):
            vector._Frame.run = fail_on_a_tile(tile)
            try:
                run(job, 2)
            except RuntimeError as e:
                assert str(e) == f"tile {tile}"
            else:
                raise AssertionError("the error was lost")
            assert no_children()
        vector._Frame.run = original

        # a fork that fails (EAGAIN): this process runs everything
        real_fork = os.fork

        def no_fork():
            raise BlockingIOError(11, "Resource temporarily unavailable")

        os.fork = no_fork
        assert run(job, 2).same_bits(want)
        os.fork = real_fork
        # with SIGCHLD ignored children are reaped unasked: no fork
        import signal
        signal.signal(signal.SIGCHLD, signal.SIG_IGN)
        assert forking.workers_for(4, 2) == 1
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        assert forking.workers_for(4, 2) == 2
        print("ok")
    """)


def test_tiles_go_to_whichever_process_is_free() -> None:
    # The rule that keeps two processes from being slower than one when the machine gives a child
    # little time (another program busy on the other core): tiles are handed out one at a time, so
    # a starved child holds one tile while this process runs all the others; and this process then
    # waits for that tile only about as long as one of its own takes before running it itself.
    _run("""
        import time
        rng = np.random.default_rng(4)
        src = "ps.1.4\\ntexcrd r1.rgb, t0\\nmul r0.rgb, r1, r1\\n+mov r0.a, r1.b"
        inputs = {"t0": rng.uniform(-1, 1, (512, 512, 4))}  # 8 tiles
        job = prepare(src, inputs, None, None, None, "r200")
        want = run(job, 1)
        parent, original = os.getpid(), vector._Frame.run
        here = []

        def starve_children(self, span, out):
            if os.getpid() != parent:
                time.sleep(2.0)  # as if the machine ran something else on the child's core
            else:
                here.append(span[0] // 32768)
            original(self, span, out)

        vector._Frame.run = starve_children
        assert run(job, 2).same_bits(want)
        assert sorted(here) == list(range(8)), here  # the starved child's tile too: not waited for
        vector._Frame.run = original
        assert no_children()
        print("ok")
    """)


def test_a_process_with_threads_of_its_own_does_not_fork() -> None:
    _run("""
        stop = threading.Event()
        t = threading.Thread(target=stop.wait)
        t.start()
        forks = []
        real_fork = os.fork

        def counting_fork():
            forks.append(1)
            return real_fork()

        os.fork = counting_fork
        try:
            assert forking.workers_for(32) == 1
            rng = np.random.default_rng(5)
            job = prepare("ps.1.4\\ntexcrd r0.rgb, t0", {"t0": rng.uniform(-1, 1, (256, 512, 4))},
                          None, None, None, "r200")
            run(job, 4)
            assert not forks
        finally:
            stop.set()
            t.join()
        # join() returns when the thread's Python code is done; its OS thread ends a moment later.
        import time
        for _ in range(500):
            if forking.os_threads() <= forking.BASELINE_THREADS:
                break
            time.sleep(0.01)
        assert forking.workers_for(32) == 4
        run(job, 4)
        assert forks, "the check above cannot see a fork"
        os.fork = real_fork
        print("ok")
    """)


def test_reading_and_writing_images_leaves_the_process_able_to_fork(tmp_path: os.PathLike[str]) -> None:
    # OpenImageIO's thread pool, once started, stays; ps14 keeps OpenImageIO on one thread
    # (textures.io._one_thread), so frames after image I/O still share out between processes.
    _run(f"""
        from ps14.textures import io
        rng = np.random.default_rng(1)
        for name, pixels in (("t.png", rng.integers(0, 256, (64, 64, 4), dtype=np.uint8)),
                             ("t.exr", rng.uniform(0, 4, (256, 512, 3)).astype(np.float32))):
            io.write_image({str(tmp_path)!r} + "/" + name, pixels)
            io.read_image({str(tmp_path)!r} + "/" + name)
        assert forking.os_threads() == forking.BASELINE_THREADS, (forking.os_threads(), forking.BASELINE_THREADS)
        assert forking.workers_for(32) == 4
        print("ok")
    """)


@pytest.mark.parametrize("value", ["abc", "0", "-2", "1.5"])
def test_a_bad_process_count_is_a_clear_error(value: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    # $PS14_PROCESSES is read per frame; a value that is no whole number >= 1 stops the run with
    # one message and a non-zero exit, no traceback, and no output file.
    monkeypatch.setenv("PS14_PROCESSES", value)
    out = tmp_path / "o.png"
    code, _, err = ps14(capsys, "run", ROOT / "programs/diffuse_cube_mapping.psh", "--scene", "sphere",
                        "--size", "512x256", "--engine", "numpy", "-o", out)
    assert code != 0 and "PS14_PROCESSES" in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def test_spare_cores_count_idle_cores_and_this_process_own() -> None:
    from ps14.engines import forking

    # (wall s, own CPU s, idle jiffies, all jiffies) over one second of a 2-core machine
    start = (0.0, 0.0, 0, 0)
    assert forking.spare_from(start, (1.0, 1.0, 100, 200), 2) == 2.0  # this process on one core, one idle
    assert forking.spare_from(start, (1.0, 1.0, 0, 200), 2) == 1.0  # another program keeps the other busy
    assert forking.spare_from(start, (1.0, 2.0, 0, 200), 2) == 2.0  # both cores this process's own
    assert forking.spare_from(start, (0.01, 0.0, 1, 2), 2) is None  # too short to tell
    assert forking.cpu_sample() is not None


def test_the_default_process_count_follows_the_spare_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    from ps14.engines import forking

    monkeypatch.delenv("PS14_PROCESSES", raising=False)
    monkeypatch.setattr(forking, "processes_setting", lambda: 2)
    monkeypatch.setattr(forking, "os_threads", lambda: forking.BASELINE_THREADS)
    monkeypatch.setattr(forking.threading, "active_count", lambda: 1)
    monkeypatch.setattr(forking, "spare_cores", lambda cpus: 1.1)
    assert forking.workers_for(10) == 1  # the other core is taken: one process
    assert forking.workers_for(10, 2) == 2  # an explicit count is honoured
    monkeypatch.setenv("PS14_PROCESSES", "2")
    assert forking.workers_for(10) == 2  # and so is the setting
    monkeypatch.delenv("PS14_PROCESSES")
    monkeypatch.setattr(forking, "spare_cores", lambda cpus: 1.6)  # a child got half of a busy core
    assert forking.workers_for(10) == 1
    monkeypatch.setattr(forking, "spare_cores", lambda cpus: 1.8)
    assert forking.workers_for(10) == 2
    monkeypatch.setattr(forking, "spare_cores", lambda cpus: None)  # unknown: as many as set
    assert forking.workers_for(10) == 2

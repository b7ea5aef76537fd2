"""A fused kernel's object file (ps14.engines.native): saved once, linked by later processes
without numba's dispatcher, and never trusted when it is damaged, foreign or needs a symbol the
process cannot give."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ps14
from ps14 import machine

compiled = pytest.importorskip("ps14.engines.compiled")
if not compiled.available():  # pragma: no cover
    pytest.skip("numba is not installed", allow_module_level=True)

from ps14.engines import native  # noqa: E402
from ps14.engines.common import EngineOutput  # noqa: E402
from tests.test_compiled import SMALL_FUSED, _small_fused  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
C0 = {"c0": (0.5, 0.25, 1, 1)}


@pytest.fixture(scope="module")
def kernel_file() -> tuple[Any, Path, tuple[Any, ...]]:
    """The small fused job, run once (its object file then exists), its file and layout."""
    inputs, tex = _small_fused(np.random.default_rng(3), (6, 10))
    job = machine.prepare(SMALL_FUSED, inputs, C0, tex, None, "r200")
    assert compiled.fusable(job)
    compiled.execute(job)
    source = compiled.fused_source(job)
    layout = native.layout_of(compiled._fused_arrays(job, EngineOutput.empty(job), source))
    path = compiled.native_path(source, layout)
    assert path.is_file() and compiled.on_disk(source)
    return job, path, layout


def _run(kernel: native.NativeKernel, job: Any) -> EngineOutput:
    out = EngineOutput.empty(job)
    arrays = compiled._fused_arrays(job, out, compiled.fused_source(job))
    kernel.bind(arrays)(0, out.rgba8.reshape(-1, job.shape[-1], 4).shape[0])
    return out


def test_a_loaded_object_file_gives_the_numpy_engines_bits(kernel_file: Any, tmp_path: Path) -> None:
    job, path, layout = kernel_file
    copy = tmp_path / path.name
    copy.write_bytes(path.read_bytes())
    kernel = native.load(copy, layout)
    assert kernel is not None
    out = _run(kernel, job)
    ref = ps14.run(SMALL_FUSED, {k: np.asarray(v) for k, v in job.inputs.items()}, C0,
                   textures={1: job.textures[1][0]}, engine="numpy")
    assert np.array_equal(out.rgba8.reshape(ref.rgba8.shape), ref.rgba8)


@pytest.mark.parametrize("damage", ["empty", "foreign", "truncated header", "unknown symbol", "other layout",
                                    "no entry"])
def test_a_damaged_or_foreign_file_is_a_miss(kernel_file: Any, tmp_path: Path, damage: str) -> None:
    _, path, layout = kernel_file
    data = path.read_bytes()
    end = data.index(b"\n", len(native.MAGIC))
    header = json.loads(data[len(native.MAGIC):end])
    if damage == "empty":
        data = b""
    elif damage == "foreign":
        data = b"ps14-native-kernel 0\n" + data[len(native.MAGIC):]
    elif damage == "truncated header":
        data = data[:end - 3]
    elif damage == "unknown symbol":
        header["undefined"].append("ps14_no_such_symbol")
    elif damage == "other layout":
        header["layout"][0][0] = "<f4" if header["layout"][0][0] != "<f4" else "<f8"
    elif damage == "no entry":
        header["entry"] = "ps14_no_such_function"
    if damage in ("unknown symbol", "other layout", "no entry"):
        data = native.MAGIC + json.dumps(header).encode() + data[end:]
    bad = tmp_path / "bad.kernel"
    bad.write_bytes(data)
    assert native.load(bad, layout) is None
    assert native.load(tmp_path / "missing.kernel", layout) is None


def test_a_later_process_links_the_file_without_compiling(kernel_file: Any) -> None:
    """A child process runs the same job: its kernel comes from the object file, so numba is not
    even imported (no dispatcher is loaded or compiled: compiled._KERNELS stays empty)."""
    child = f"""
import sys
import numpy as np, ps14
from ps14.engines import compiled
from tests.test_compiled import SMALL_FUSED, _small_fused
inputs, tex = _small_fused(np.random.default_rng(3), (6, 10))
r = ps14.run(SMALL_FUSED, inputs, {C0!r}, textures=tex, engine="compiled")
print(r.engine, len(compiled._KERNELS), len(compiled._NATIVE), "numba.core" in sys.modules)
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", child], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600, check=True)
    assert done.stdout.split() == ["compiled", "0", "1", "False"]


def test_elf_symbols_and_layouts() -> None:
    assert native.elf_undefined(b"not an object file") is None
    assert native.elf_undefined(b"\x7fELF\x02\x01" + b"\0" * 10) is None  # truncated: not trusted
    a = np.zeros((2, 3), dtype=np.int32)
    assert native.layout_of([a, np.zeros(4)]) == (("<i4", 2), ("<f8", 1))
    with pytest.raises(ValueError, match="C-contiguous"):
        native.layout_of([a[:, ::2]])
    src = native.wrapper_source((("<i4", 2), ("<f8", 1)))
    assert "def wrapper(p0, n0_0, n0_1, p1, n1_0, start, stop):" in src and "(n1_0,)" in src


def test_a_bound_kernel_keeps_its_arrays_alive(kernel_file: Any) -> None:
    """The kernel sees only addresses: the bound function must hold the arrays (temporaries made
    for the call included), or a collected array's memory would be read."""
    import gc
    import weakref

    job, path, layout = kernel_file
    kernel = native.load(path, layout)
    assert kernel is not None
    out = EngineOutput.empty(job)
    arrays = [np.array(a, copy=True) for a in compiled._fused_arrays(job, out, compiled.fused_source(job))]
    probe = weakref.ref(arrays[0])
    call = kernel.bind(arrays)
    del arrays
    gc.collect()
    assert probe() is not None
    del call
    gc.collect()
    assert probe() is None

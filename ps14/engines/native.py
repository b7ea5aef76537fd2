"""A fused kernel's machine code, kept on disk and loaded without numba's dispatcher.

Loading a kernel from numba's own disk cache costs seconds even when nothing compiles: the first
call of any numba function in a process builds numba's typing and target contexts (most of a
one-shot ``ps14 run``'s time; BENCHMARKS.md, "Kernel compile and load time"). So the compiled
engine keeps a fused kernel as one relocatable object file of its own and loads that with
llvmlite, which links it in milliseconds; numba compiles only on a cache miss.

How a kernel becomes an object file (:func:`compile_kernel`): the generated kernel (a
``numba.njit`` function of arrays and a row band) is wrapped in a ``numba.cfunc`` that takes each
array as a data pointer and its shape (:func:`wrapper_source`) and rebuilds the arrays with
``numba.carray``; numba compiles the wrapper with the kernel inlined, and its object code is what
is saved. The layout of the arguments (dtype and rank of each array: :func:`layout_of`) is part
of the file's name, with the CPU, its features and the llvmlite and numba versions
(:func:`file_key`): machine code is only ever loaded where it was made for.

What the object code needs from outside: numba's C helpers (error paths, the reference counting
of arrays, none of which a kernel's arrays use), registered under the names numba gives them from
numba's own extension modules, loaded without importing numba; the C library, the maths library
and the Python C API, looked up in the process itself. The symbols a file leaves undefined
are recorded when it is saved (read from its ELF symbol table) and checked when it is loaded: a
file that needs one this process cannot give is a cache miss, never a call into nothing. Only ELF
(Linux) object files are kept; elsewhere every process compiles (numba's cache still helps).

A file is written to a temporary and renamed into place, so a concurrent process never reads a
partial one; a file that is damaged or from another format is a miss.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import struct
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

#: First line of a kernel object file; bumped when the file's layout changes.
MAGIC = b"ps14-native-kernel 1\n"
#: How an array argument is described in a layout: (numpy dtype string, rank).
ArraySpec = tuple[str, int]

_LOCK = threading.Lock()
_STATE: dict[str, Any] = {}


@dataclass(frozen=True)
class NativeKernel:
    """A loaded kernel: ``bind(arrays)`` gives the function of ``(start, stop)`` that runs rows
    ``start`` to ``stop - 1`` of a frame.

    ``address`` is the C entry point; ``layout`` the argument layout it was compiled for;
    ``keep`` holds what must outlive the code (the execution engine, or numba's compiled
    function, that owns it).
    """

    address: int
    layout: tuple[ArraySpec, ...]
    keep: Any

    def bind(self, arrays: Sequence[Any]) -> Any:
        """A function of ``(start, stop)`` running this kernel on ``arrays`` (which must match
        :attr:`layout`; the function holds them, since the kernel sees only their addresses).
        ctypes releases the GIL for the call, so threads run bands at the same time."""
        if layout_of(arrays) != self.layout:
            raise ValueError("the arrays do not match the kernel's argument layout")
        held = tuple(arrays)
        args: list[Any] = []
        for a in held:
            args.append(int(a.ctypes.data))  # a pointer is one 64-bit integer word in the C ABI
            args.extend(int(n) for n in a.shape)
        fn = _function_type(len(args))(self.address)

        def call(start: int, stop: int, _held: tuple[Any, ...] = held) -> None:
            # _held: the arrays stay alive as long as this function
            fn(*args, start, stop)

        return call


def _function_type(n: int) -> Any:
    """The ctypes type of an entry point taking ``n`` pointer-or-int64 words and a row band."""
    return ctypes.CFUNCTYPE(None, *([ctypes.c_int64] * (n + 2)))


def layout_of(arrays: Sequence[Any]) -> tuple[ArraySpec, ...]:
    """The argument layout of a kernel call: per array its dtype and rank. Every array must be C
    contiguous (the wrapper rebuilds it from its data pointer and shape)."""
    out = []
    for a in arrays:
        if not isinstance(a, np.ndarray) or not a.flags.c_contiguous:
            raise ValueError("kernel arguments must be C-contiguous numpy arrays")
        out.append((a.dtype.str, a.ndim))
    return tuple(out)


def wrapper_source(layout: Sequence[ArraySpec]) -> str:
    """The Python source of the ``cfunc`` wrapper of a kernel with this argument layout: pointers
    and shapes in, arrays rebuilt, the kernel (``kernel``) called on the band."""
    params: list[str] = []
    lines: list[str] = []
    for i, (_, ndim) in enumerate(layout):
        dims = [f"n{i}_{d}" for d in range(ndim)]
        params += [f"p{i}", *dims]
        lines.append(f"    a{i} = numba.carray(p{i}, ({', '.join(dims)}{',' if ndim == 1 else ''}))")
    call = ", ".join(f"a{i}" for i in range(len(layout)))
    return (f"def wrapper({', '.join(params + ['start', 'stop'])}):\n" + "\n".join(lines)
            + f"\n    kernel({call}, start, stop)\n")


def _signature(layout: Sequence[ArraySpec]) -> Any:
    import numba
    from numba import types

    args: list[Any] = []
    for dtype, ndim in layout:
        args.append(types.CPointer(numba.from_dtype(np.dtype(dtype))))
        args += [types.int64] * ndim
    return types.void(*args, types.int64, types.int64)


def file_key(source: str, layout: Sequence[ArraySpec]) -> str:
    """The name of a kernel's object file: the generated source, the argument layout, this CPU
    and its features, and the versions of the code generators."""
    import llvmlite
    import llvmlite.binding as llvm

    try:
        from importlib.metadata import version

        numba_version = version("numba")
    except Exception:  # pragma: no cover - metadata missing
        numba_version = "?"
    text = json.dumps([source, list(layout), llvm.get_host_cpu_name(), llvm.get_host_cpu_features().flatten(),
                       llvmlite.__version__, numba_version, MAGIC.decode()])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def compile_kernel(kernel: Any, layout: Sequence[ArraySpec]) -> tuple[NativeKernel, bytes | None]:
    """Compile ``kernel`` (a numba ``njit`` function of the arrays and a band) behind its ``cfunc``
    wrapper for ``layout``; returns the kernel and its file's bytes (None where the object code
    is not ELF, which is not kept)."""
    import numba

    namespace: dict[str, Any] = {"numba": numba, "kernel": kernel}
    exec(wrapper_source(layout), namespace)
    cf: Any = numba.cfunc(_signature(layout), nogil=True, error_model="numpy")(namespace["wrapper"])
    obj = cf._library._get_compiled_object()  # numba's CodeLibrary: the linked module's object code
    kernel_out = NativeKernel(int(cf.address), tuple(layout), cf)
    undefined = elf_undefined(obj)
    if undefined is None:
        return kernel_out, None
    header = json.dumps({"entry": cf.native_name, "layout": [list(x) for x in layout], "undefined": undefined})
    return kernel_out, MAGIC + header.encode() + b"\n" + obj


def save(path: Path, data: bytes) -> None:
    """Write a kernel file atomically (a failure leaves no file; the cache is only a cache)."""
    tmp = path.with_name(f"{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except BaseException as err:
        # Removed on an interrupt too (Ctrl-C, the CLI's SIGTERM), which still stops the command.
        tmp.unlink(missing_ok=True)
        if not isinstance(err, OSError):
            raise


def load(path: Path, layout: Sequence[ArraySpec]) -> NativeKernel | None:
    """The kernel in ``path`` linked into this process, or None (no file, a damaged or foreign
    one, or one needing a symbol this process cannot give)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if not data.startswith(MAGIC):
        return None
    try:
        end = data.index(b"\n", len(MAGIC))
        header = json.loads(data[len(MAGIC):end])
        obj = data[end + 1:]
        entry = str(header["entry"])
        if [tuple(x) for x in header["layout"]] != list(layout):
            return None
        undefined = [str(s) for s in header["undefined"]]
    except (ValueError, KeyError, TypeError):
        return None
    with _LOCK:
        llvm = _linker()
        if llvm is None or not all(_resolve(llvm, s) for s in undefined):
            return None
        # The engine owns its module and target machine (llvmlite frees both with it): new ones each.
        target = llvm.Target.from_default_triple().create_target_machine(jit=True)
        engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), target)
        try:
            engine.add_object_file(llvm.ObjectFileRef.from_data(obj))
            engine.finalize_object()
        except RuntimeError:
            return None
        address = engine.get_function_address(entry)
    if not address:
        return None
    return NativeKernel(int(address), tuple(layout), engine)


def _linker() -> Any:
    """llvmlite's binding with numba's C helpers registered (once per process), or None."""
    if "llvm" in _STATE:
        return _STATE["llvm"]
    llvm: Any = None
    try:
        import llvmlite.binding as binding

        binding.initialize_native_target()
        binding.initialize_native_asmprinter()
        for name, address in _helper_symbols().items():
            binding.add_symbol(name, address)
        llvm = binding
    except (ImportError, OSError, RuntimeError, AttributeError, IndexError):
        llvm = None
    _STATE["llvm"] = llvm
    return llvm


def _resolve(llvm: Any, name: str) -> bool:
    """Whether the linker can give ``name``: one it knows (numba's helpers), else one of this
    process's own (the C library, the maths library, the Python C API), which is then made known."""
    if llvm.address_of_symbol(name):
        return True
    try:
        address = ctypes.cast(getattr(_process(), name), ctypes.c_void_p).value
    except AttributeError:
        return False
    if not address:
        return False
    llvm.add_symbol(name, address)
    return True


def _process() -> ctypes.CDLL:
    """The symbols of this process and the libraries it loaded globally (``dlopen(NULL)``)."""
    if "process" not in _STATE:
        _STATE["process"] = ctypes.CDLL(None)
    return _STATE["process"]


def _helper_symbols() -> dict[str, int]:
    """numba's C helpers under the names its code generator uses (numba ``core/base.py`` and
    ``core/runtime/nrt.py`` register the same), from numba's extension modules: the ones numba
    loaded when it is imported, else the same shared libraries loaded without importing numba."""
    import builtins
    import sys

    def module(name: str, stem: str) -> Any:
        if name in sys.modules:
            return sys.modules[name]
        spec = importlib.util.find_spec("numba")  # finds the package without importing it
        if spec is None or not spec.submodule_search_locations:
            raise ImportError("numba is not installed")
        base = os.path.join(spec.submodule_search_locations[0], stem)
        found = [base + suffix for suffix in importlib.machinery.EXTENSION_SUFFIXES if os.path.isfile(base + suffix)]
        if not found:
            raise ImportError(f"numba's extension module {name} is missing")
        path = found[0]
        loader = importlib.machinery.ExtensionFileLoader(name, path)
        m = importlib.util.module_from_spec(importlib.util.spec_from_loader(name, loader))  # type: ignore[arg-type]
        loader.exec_module(m)
        return m

    out: dict[str, int] = {"_Py_NoneStruct": id(None)}
    for mod in (module("numba._helperlib", "_helperlib"), module("numba._dynfunc", "_dynfunc")):
        out.update({f"numba_{k}": int(v) for k, v in mod.c_helpers.items()})
    nrt = module("numba.core.runtime._nrt_python", os.path.join("core", "runtime", "_nrt_python"))
    out.update({(k if k.startswith("_") else f"NRT_{k}"): int(v) for k, v in nrt.c_helpers.items()})
    for obj in vars(builtins).values():
        if isinstance(obj, type) and issubclass(obj, BaseException):
            out[f"PyExc_{obj.__name__}"] = id(obj)
    return out


def elf_undefined(obj: bytes) -> list[str] | None:
    """The names an ELF64 little-endian object file leaves undefined, or None if it is not one."""
    if obj[:4] != b"\x7fELF" or obj[4] != 2 or obj[5] != 1:
        return None
    try:
        shoff, = struct.unpack_from("<Q", obj, 0x28)
        shentsize, shnum = struct.unpack_from("<HH", obj, 0x3A)
        sections = [struct.unpack_from("<IIQQQQIIQQ", obj, shoff + i * shentsize) for i in range(shnum)]
        names: list[str] = []
        for sh in sections:
            if sh[1] != 2:  # SHT_SYMTAB
                continue
            strtab = sections[sh[6]]
            for k in range(sh[5] // 24):
                st_name, _info, _other, shndx, _value, _size = struct.unpack_from("<IBBHQQ", obj, sh[4] + 24 * k)
                if shndx == 0 and st_name:
                    start = strtab[4] + st_name
                    names.append(obj[start:obj.index(b"\0", start)].decode())
        return sorted(set(names))
    except (struct.error, ValueError, IndexError, UnicodeDecodeError):
        return None


__all__ = ["NativeKernel", "compile_kernel", "elf_undefined", "file_key", "layout_of", "load", "save",
           "wrapper_source"]

"""All-or-nothing output files: every file of a command is written, checked, then renamed into place.

A command that writes files does so inside one :class:`OutputSet`::

    with OutputSet() as outs:
        outs.write_bytes("a.bin", data)
        outs.write_text("b.txt", text)
        tmp = outs.reserve("c.png", image=(w, h, 4))   # a writer (OpenImageIO) fills tmp
        ...

Each output goes to a temporary file in its target's folder (the same file system, so the final
rename is atomic), named ``.<name>.<random>.tmp<ext>`` (the extension is kept so that OpenImageIO
picks the same writer). On leaving the block without an error every temporary is verified:

- flushed and fsynced (a write the kernel could not store is an error here, not a lost file);
- its size: exactly the bytes written by :meth:`OutputSet.write_bytes` / :meth:`write_text`, and
  more than 0 for a reserved file;
- for an image (``image=`` given to :meth:`OutputSet.reserve`): its header read back through
  OpenImageIO must give the resolution and channel count written, and the file must be complete
  (:func:`_check_image`). OpenImageIO's PNG writer does not report a failed write on a full disk,
  so this read-back is what catches it.

Only when all of them pass are they renamed into place. On any failure, or an interrupt, every
temporary is removed and nothing is renamed (targets that existed keep their old content); the
error is an :class:`~ps14.diagnostics.InputError` ``"<target>: <reason>"`` (exit 2 in the CLI).

Rules every command follows (README, "Output files"):

- Missing folders of a target are created (like ``mkdir -p``); folders created for a set that then
  fails are removed again, so a failure leaves nothing behind.
- A target that is an existing folder is an error, as is the same target given twice in one set.
- Files get the mode a plain ``open()`` gives (``0666`` less the umask, e.g. 0644 under 022).

:meth:`OutputSet.join` lets a library writer (``write_image``, ``write_cube``...) take part in
the set of the command that calls it: inside an active set it adds its files to that set; alone it
makes a one-file set of its own.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import secrets
import signal
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from ps14.diagnostics import InputError

#: ``(width, height, channels)`` of an image output, checked by reading its header back.
ImageShape = tuple[int, int, int]

_ACTIVE: contextvars.ContextVar[OutputSet | None] = contextvars.ContextVar("ps14_output_set", default=None)


#: Signals held back while a step that must not be cut in two runs (:class:`HeldSignals`).
#: (By name: Windows has only some of them.)
HELD_SIGNALS: tuple[int, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGALRM", "SIGUSR1", "SIGUSR2")
    if hasattr(signal, name))


class HeldSignals:
    """While the block runs, a signal with a Python handler (Ctrl-C's KeyboardInterrupt, the CLI's
    ``Terminated``) is recorded instead of handled; on leaving the block the handlers are restored
    and the first recorded signal's handler runs (raising its exception there). So a step such as
    "create a temporary and record it" or "remove every temporary" is never cut in two.

    This is done with the Python handlers, not the thread's signal mask: a process-directed signal
    goes to any thread that does not block it (numpy's BLAS threads, say) and its Python handler
    then runs in the main thread all the same. Python runs handlers only in the main thread, so
    elsewhere nothing needs holding and nothing changes. Signals without a Python handler (the
    default action, or ignored) act as before.
    """

    def __init__(self) -> None:
        self._old: dict[int, Any] = {}
        self._pending: list[int] = []

    def _hold(self, signum: int, frame: object) -> None:
        self._pending.append(signum)

    def __enter__(self) -> HeldSignals:
        if threading.current_thread() is threading.main_thread():
            for signum in HELD_SIGNALS:
                handler = signal.getsignal(signum)
                if callable(handler):
                    self._old[signum] = signal.signal(signum, self._hold)
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        old, self._old = self._old, {}
        for signum, handler in old.items():
            signal.signal(signum, handler)
        if self._pending:
            signum = self._pending[0]
            self._pending = []
            old[signum](signum, None)

    def drop_in_child(self) -> None:
        """In a process forked inside the block: drop what was recorded (it was the parent's) and
        give the held signals their default action, so that a signal stops the child at once
        without running any of the parent's Python code in it (its cleanup is the parent's)."""
        for signum in self._old:
            signal.signal(signum, signal.SIG_DFL)
        self._old = {}
        self._pending = []


def _reason(err: OSError) -> str:
    return err.strerror or str(err)


@dataclass
class _Pending:
    target: Path  # as the user gave it, for messages
    path: Path  # absolute, for renaming (the working folder could change)
    tmp: Path
    size: int | None  # bytes written by the set itself; None for a reserved file (> 0 required)
    image: ImageShape | None
    existed: bool


class OutputSet:
    """A set of output files written all or nothing (module docstring).

    Use it as a context manager; :meth:`commit` and :meth:`discard` are what leaving the block
    calls. After either, the set is closed and takes no more files.
    """

    def __init__(self) -> None:
        self._pending: list[_Pending] = []
        self._created: list[Path] = []  # folders this set created, outermost first
        self._closed = False
        self._token: contextvars.Token[OutputSet | None] | None = None

    # -- context manager -------------------------------------------------------------------------

    def __enter__(self) -> OutputSet:
        self._token = _ACTIVE.set(self)
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if exc_type is None:
                self.commit()
            else:
                self.discard()
        finally:
            if self._token is not None:
                _ACTIVE.reset(self._token)
                self._token = None

    @classmethod
    @contextlib.contextmanager
    def join(cls) -> Iterator[OutputSet]:
        """The active set of the calling command if there is one (its files are committed with the
        rest of that set), else a new set committed when this block ends."""
        active = _ACTIVE.get()
        if active is not None and not active._closed:
            yield active
            return
        with cls() as outs:
            yield outs

    # -- adding files ----------------------------------------------------------------------------

    @property
    def targets(self) -> list[Path]:
        """The targets added so far, in order."""
        return [p.target for p in self._pending]

    def reserve(self, path: str | os.PathLike[str], *, image: ImageShape | None = None) -> Path:
        """A new empty temporary file for ``path`` that the caller fills (e.g. OpenImageIO).

        Parameters
        ----------
        path: the target file.
        image: ``(width, height, channels)`` when the file is an image: verified on commit by
            reading the header back.

        Returns
        -------
        The temporary path, in the target's folder, with the target's extension.

        Raises
        ------
        InputError: ``"<path>: <reason>"``: the target is a folder or given twice, a folder cannot
            be created, or the folder is not writable (read-only, permission, full, /proc...).
        """
        return self._add(path, None, image).tmp

    def write_bytes(self, path: str | os.PathLike[str], data: bytes) -> Path:
        """Write ``data`` to a temporary file for ``path`` (renamed on commit); returns the target.

        Raises
        ------
        InputError: as :meth:`reserve`, or the write failed (full disk...), naming ``path``.
        """
        pending = self._add(path, len(data), None)
        try:
            fd = os.open(pending.tmp, os.O_WRONLY | os.O_TRUNC)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as err:
            raise InputError(f"{pending.target}: cannot write ({_reason(err)})") from None
        return pending.target

    def write_text(self, path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
        """Write ``text`` (``encoding``, newlines as given) like :meth:`write_bytes`."""
        return self.write_bytes(path, text.encode(encoding))

    def _add(self, path: str | os.PathLike[str], size: int | None, image: ImageShape | None) -> _Pending:
        if self._closed:
            raise RuntimeError("this OutputSet is already committed or discarded")
        name = os.fspath(path)
        if name == "":
            raise InputError("an output file name is empty")
        target = Path(os.path.abspath(name))
        shown = Path(name)
        if any(p.target == target for p in self._pending):
            raise InputError(f"{shown}: given twice as an output")
        if target.is_dir():
            raise InputError(f"{shown}: is a folder; give a file name")
        try:
            # Held: an interrupt between creating a folder or the temporary and recording it would
            # leave it behind.
            with HeldSignals():
                self._make_folders(target.parent, shown)
                tmp = self._new_temporary(target, shown)
                pending = _Pending(shown, target, tmp, size, image, target.exists())
                self._pending.append(pending)
        except BaseException:
            self.discard()
            raise
        return pending

    def _make_folders(self, folder: Path, shown: Path) -> None:
        missing: list[Path] = []
        f = folder
        while not f.exists():
            if f.is_symlink():  # a dangling link: creating through it would be a surprise
                raise InputError(f"{shown}: the folder {f} is a broken link")
            missing.append(f)
            if f.parent == f:
                break
            f = f.parent
        if f.exists() and not f.is_dir():
            raise InputError(f"{shown}: {f} is a file, not a folder")
        for d in reversed(missing):
            try:
                os.mkdir(d)
            except FileExistsError:
                if not d.is_dir():
                    raise InputError(f"{shown}: {d} is a file, not a folder") from None
                continue
            except OSError as err:
                raise InputError(f"{shown}: cannot create the folder {d} ({_reason(err)})") from None
            self._created.append(d)

    @staticmethod
    def _new_temporary(target: Path, shown: Path) -> Path:
        for _ in range(100):
            tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp{target.suffix}")
            try:
                # 0o666 through the umask: the mode a plain open() gives, kept by the rename.
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                continue
            except OSError as err:
                raise InputError(f"{shown}: cannot write ({_reason(err)})") from None
            os.close(fd)
            return tmp
        raise InputError(f"{shown}: cannot write (no free temporary name in {target.parent})")

    # -- finishing -------------------------------------------------------------------------------

    def commit(self) -> list[Path]:
        """Verify every temporary, then rename them all into place; returns the targets.

        Raises
        ------
        InputError: a file failed its check (``"<target>: <reason>"``); then nothing is renamed
            and every temporary is removed. An interrupt does the same.
        """
        if self._closed:
            return self.targets
        try:
            for p in self._pending:
                self._verify(p)
            done: list[_Pending] = []
            # Held: the renames and their undoing run whole, never cut in two by an interrupt.
            with HeldSignals():
                try:
                    for p in self._pending:
                        try:
                            os.replace(p.tmp, p.path)
                        except OSError as err:
                            raise InputError(f"{p.target}: cannot write ({_reason(err)})") from None
                        done.append(p)
                except BaseException:
                    # Undo the renames that happened: new files go; replaced ones cannot come back.
                    for p in done:
                        if not p.existed:
                            with contextlib.suppress(OSError):
                                os.unlink(p.path)
                    raise
            for folder in {p.path.parent for p in self._pending}:
                _fsync_folder(folder)
        except BaseException:
            self.discard()
            raise
        self._closed = True
        return self.targets

    def discard(self) -> None:
        """Remove every temporary and every folder this set created; nothing is renamed. A second
        interrupt meanwhile waits until every one is removed (:class:`HeldSignals`)."""
        with HeldSignals():
            for p in self._pending:
                with contextlib.suppress(OSError):
                    os.unlink(p.tmp)
            for d in reversed(self._created):
                with contextlib.suppress(OSError):
                    os.rmdir(d)  # only when empty: another process may have put files there meanwhile
            self._pending = []
            self._created = []
            self._closed = True

    def _verify(self, p: _Pending) -> None:
        try:
            fd = os.open(p.tmp, os.O_RDONLY)
        except FileNotFoundError:
            raise InputError(f"{p.target}: cannot write (the temporary file {p.tmp.name} or its folder "
                             f"vanished)") from None
        except OSError as err:
            raise InputError(f"{p.target}: cannot write ({_reason(err)})") from None
        try:
            os.fsync(fd)
            size = os.fstat(fd).st_size
        except OSError as err:
            if err.errno in (errno.EINVAL, errno.EROFS):  # a file system without fsync (e.g. some FUSE)
                size = os.fstat(fd).st_size
            else:
                raise InputError(f"{p.target}: cannot write ({_reason(err)})") from None
        finally:
            os.close(fd)
        if p.size is not None and size != p.size:
            raise InputError(f"{p.target}: cannot write ({size} of {p.size} bytes stored; is the disk full?)")
        if p.size is None and size == 0:
            raise InputError(f"{p.target}: cannot write (the file is empty after writing; is the disk full?)")
        if p.image is not None:
            problem = _check_image(p.tmp, p.image)
            if problem:
                raise InputError(f"{p.target}: cannot write ({problem}; is the disk full?)")


def check_folder(path: str | os.PathLike[str]) -> None:
    """Early check of an output folder, before a long computation: InputError when ``path`` or one
    of its parents exists as something other than a folder (a missing folder is fine: it is
    created when the files are written)."""
    name = Path(os.fspath(path))
    f = Path(os.path.abspath(name))
    while not f.exists() and f.parent != f:
        f = f.parent
    if f.exists() and not f.is_dir():
        raise InputError(f"{name}: {f} is a file, not a folder" if f != Path(os.path.abspath(name))
                         else f"{name}: is a file, not a folder")


def check_target(path: str | os.PathLike[str]) -> None:
    """Early check of an output file, before a long computation: InputError when it is an existing
    folder or a parent is a file (the same rules :meth:`OutputSet.reserve` applies)."""
    name = Path(os.fspath(path))
    if os.fspath(path) == "":
        raise InputError("an output file name is empty")
    if name.is_dir():
        raise InputError(f"{name}: is a folder; give a file name")
    check_folder(name.parent if str(name.parent) else ".")


def _fsync_folder(folder: Path) -> None:
    """Make the renames durable; file systems that cannot fsync a folder are left as they are."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


#: Last bytes of a complete file, for formats whose end is fixed (PNG's IEND chunk, JPEG's EOI).
_TRAILERS: dict[str, bytes] = {
    ".png": b"\x00\x00\x00\x00IEND\xaeB`\x82",
    ".jpg": b"\xff\xd9",
    ".jpeg": b"\xff\xd9",
}


def _check_image(tmp: Path, shape: ImageShape) -> str:
    """Empty when the image file at ``tmp`` is complete with ``shape``; else what is wrong.

    The header is read back through OpenImageIO (resolution and channels); the end of the file is
    checked by its fixed trailer (PNG, JPEG), else by reading the last scanline back.
    """
    import OpenImageIO as oiio

    width, height, channels = shape
    ext = tmp.suffix.lower()
    trailer = _TRAILERS.get(ext)
    if trailer is not None:
        with open(tmp, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            if fh.tell() < len(trailer):
                return "the file is truncated"
            fh.seek(-len(trailer), os.SEEK_END)
            if fh.read() != trailer:
                return "the file is truncated"
    inp = oiio.ImageInput.open(str(tmp))
    if inp is None:
        with contextlib.suppress(UnicodeDecodeError):
            oiio.geterror()  # cleared: the reason is that it does not read back
        return "the file does not read back"
    try:
        spec = inp.spec()
        got = (int(spec.width), int(spec.height), int(spec.nchannels))
        if got != (width, height, channels):
            return f"it reads back as {got[0]}x{got[1]} with {got[2]} channels, not {width}x{height} with {channels}"
        if trailer is None:
            row = inp.read_scanline(height - 1, 0, "float")
            if row is None or inp.has_error:
                with contextlib.suppress(UnicodeDecodeError):
                    inp.geterror()
                return "the file is truncated"
    finally:
        inp.close()
    return ""


__all__ = ["HELD_SIGNALS", "HeldSignals", "ImageShape", "OutputSet", "check_folder", "check_target"]

"""Writing files so that nothing already written is lost (atomic replacement with the signals held back,
links written through, devices and FIFOs refused) and reading them bounded: regular files of a limited size,
and zip archives whose every member can be read, opened in one place (:func:`open_zip`)."""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import tempfile
import threading
import zipfile
import zlib
from pathlib import Path

from ..core.errors import GolemmError
from ._errors import _fail

#: Signals held back while a file is written: delivered right after the write, never in the middle.
_HELD_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT")
                      if hasattr(signal, name))


def _file_mode() -> int:
    """0666 less the process umask, the mode ``open()`` would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def signals_held():
    """Hold SIGINT, SIGTERM, SIGHUP and SIGQUIT back for the duration of the block, then deliver them.

    In the main thread a deferring handler records any such signal (a handler,
    unlike a thread's signal mask, also catches a signal the kernel hands to
    another thread, such as a BLAS worker); when the block ends the previous
    handlers come back and every recorded signal is raised again, so that the
    process then reacts as it would have (default action, ``KeyboardInterrupt``
    or the CLI's own handler).  Elsewhere the calling thread's mask is used.
    """
    if threading.current_thread() is not threading.main_thread():
        previous_mask = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD_SIGNALS) if hasattr(
            signal, "pthread_sigmask") else None
        try:
            yield
        finally:
            if previous_mask is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, previous_mask)
        return
    caught: list[int] = []

    def defer(signum, frame):
        caught.append(signum)

    previous = {}
    for signum in _HELD_SIGNALS:
        previous[signum] = signal.signal(signum, defer)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        for signum in dict.fromkeys(caught):
            signal.raise_signal(signum)


def file_kind(mode: int) -> str:
    """What a ``stat`` mode describes, for messages: ``"a regular file"``, ``"a FIFO (named pipe)"``, ...

    >>> file_kind(stat.S_IFIFO | 0o644)
    'a FIFO (named pipe)'
    """
    for test, kind in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a regular file"


def write_target(path, what: str = "file") -> Path:
    """The regular file that writing ``path`` replaces: ``path`` itself, or the target of a symbolic link.

    Writing through a link keeps the link and updates what it points to.  A
    dangling link, a directory, a FIFO, a device or a socket is refused with a
    :class:`WorldFileError` saying which (replacing it would destroy a device
    node or a link, or block forever on a pipe).
    """
    path = Path(path)
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        if target != path:
            raise _fail(path, f"is a dangling symbolic link (to {os.readlink(path)}); refusing to replace it "
                              f"with the {what}") from None
        return path
    except OSError as exc:
        raise _fail(path, f"cannot write the {what}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        raise _fail(path, f"is {file_kind(mode)}, not a regular file; refusing to write the {what} there")
    return target


def write_atomic(path, data: bytes) -> None:
    """Write ``data`` to a temporary file next to ``path``, then ``os.replace`` it into place.

    Whatever happens, ``path`` holds either its old contents or ``data``, and the
    temporary file is removed: SIGINT, SIGTERM, SIGHUP and SIGQUIT are held back
    (:func:`signals_held`) until the replace is done, and any exception removes
    the temporary file.  (SIGKILL cannot be held back; it can leave a hidden
    ``.<name>.*.tmp`` file, never a missing or partial ``path``.)  The new file
    gets the mode a plain ``open()`` would give it (0666 less the umask).  A
    symbolic link is written through (its target is replaced, the link kept);
    anything but a regular file or a new name is refused (:func:`write_target`).
    """
    path = write_target(path)
    with signals_held():
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(tmp, _file_mode())
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise


_write_atomic = write_atomic


def _prepare_target(path, what: str) -> Path:
    path = Path(path)
    if path.is_symlink() and not path.exists():
        raise _fail(path, f"is a dangling symbolic link; refusing to replace it with the {what} file")
    if path.is_dir():
        raise _fail(path, f"is a directory, not a {what} file")
    if not path.parent.is_dir():
        raise _fail(path, f"cannot write the {what} file: directory {path.parent} does not exist")
    write_target(path, f"{what} file")  # a FIFO or a device: refused before anything reads or writes it
    return path



def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from exc



def open_regular(path, limit: int, what: str):
    """``path`` opened for binary reading, refused unless it is a regular file of at most ``limit`` bytes.

    The kind of a file that is not regular (a directory, a FIFO, a device such as
    ``/dev/zero``, a socket) is named, and nothing is read from it: a stream has
    no size to check and may never end.  Symbolic links are followed.
    """
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError as exc:
        if path.is_symlink():
            raise _fail(path, f"cannot read: a dangling symbolic link (to {os.readlink(path)})") from None
        raise _fail(path, f"cannot read: {exc.strerror}") from None
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise _fail(path, f"is {file_kind(st.st_mode)}, not a regular file; the {what} must be a regular file")
    if st.st_size > limit:
        raise _fail(path, f"is {st.st_size:,} bytes, larger than the limit of {limit:,} bytes for the {what}")
    try:  # O_NONBLOCK: a FIFO swapped in after the stat must not block the open
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise _fail(path, f"is {file_kind(mode)}, not a regular file; the {what} must be a regular file")
    if hasattr(os, "set_blocking"):
        os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


def read_bounded(path, limit: int, what: str) -> bytes:
    """At most ``limit`` bytes of ``path`` (a regular file, :func:`open_regular`); a longer file is refused."""
    path = Path(path)
    chunks, size = [], 0
    with open_regular(path, limit, what) as fh:
        try:
            while size <= limit:  # in chunks, and bounded: the file may grow while it is read
                chunk = fh.read(min(2**20, limit + 1 - size))
                if not chunk:
                    break
                chunks.append(chunk)
                size += len(chunk)
        except OSError as exc:
            raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    if size > limit:
        raise _fail(path, f"is larger than the limit of {limit:,} bytes for a {what}")
    return b"".join(chunks)


#: Errors of a corrupt or unreadable zip archive (bad CRC, unknown compression, encryption, truncation).
ZIP_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, RuntimeError, NotImplementedError)

#: Compression methods :mod:`zipfile` can decompress here (bzip2 and LZMA only if Python was built with them).
_READABLE_METHODS = {zipfile.ZIP_STORED: "stored", zipfile.ZIP_DEFLATED: "deflate"}
for _method, _module, _name in ((zipfile.ZIP_BZIP2, "bz2", "bzip2"), (zipfile.ZIP_LZMA, "lzma", "LZMA")):
    with contextlib.suppress(ImportError):
        __import__(_module)
        _READABLE_METHODS[_method] = _name

#: General-purpose flag bits of a zip member that make it unreadable without a password or a patch base.
_UNREADABLE_FLAGS = ((0x01, "is encrypted (flag bit 0)"), (0x20, "holds compressed patched data (flag bit 5)"),
                     (0x40, "uses strong encryption (flag bit 6)"))


def zip_member_problem(info: zipfile.ZipInfo) -> str | None:
    """Why the member ``info`` of a zip archive cannot be read here, or None.

    >>> info = zipfile.ZipInfo("q.npy"); info.flag_bits |= 0x40
    >>> print(zip_member_problem(info))
    member 'q.npy' uses strong encryption (flag bit 6)
    """
    for bit, problem in _UNREADABLE_FLAGS:
        if info.flag_bits & bit:
            return f"member {info.filename!r} {problem}"
    if info.compress_type not in _READABLE_METHODS:
        return (f"member {info.filename!r} uses compression method {info.compress_type}, not one of "
                f"{', '.join(_READABLE_METHODS.values())}")
    if info.extract_version > zipfile.MAX_EXTRACT_VERSION:
        return (f"member {info.filename!r} needs zip version {info.extract_version / 10:.1f} to extract, "
                f"newer than {zipfile.MAX_EXTRACT_VERSION / 10:.1f}")
    return None


class ZipArchive:
    """A zip archive open for reading in which every member can be read (:func:`open_zip`)."""

    def __init__(self, zip_file: zipfile.ZipFile, path, what: str) -> None:
        self.zip = zip_file
        self.path = path
        self.what = what
        self.infos = zip_file.infolist()

    def close(self) -> None:
        self.zip.close()

    def __enter__(self) -> ZipArchive:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @contextlib.contextmanager
    def member(self, info: zipfile.ZipInfo, where: str):
        """The member ``info`` open for reading; a stream that fails while it is read (a bad CRC, a corrupt
        deflate stream, a truncation) is refused with a :class:`WorldFileError` naming ``where``."""
        try:
            with self.zip.open(info) as fh:
                yield fh
        except GolemmError:
            raise
        except ZIP_ERRORS as exc:
            raise _fail(self.path, f"{where} is corrupt: {type(exc).__name__}: {exc}") from None


def open_zip(source, path, what: str) -> ZipArchive:
    """The zip archive ``source`` (a path or a binary file object) opened for reading, or refused.

    ``what`` completes the message ``PATH: is not WHAT: PROBLEM`` (``"a .npz solution file"``).

    Every member is checked against the central directory before anything is
    decompressed: encryption (flag bits 0 and 6), compressed patched data (bit 5),
    a compression method :mod:`zipfile` cannot decompress and a zip version newer
    than it reads are each refused with a :class:`WorldFileError` naming the member
    and the problem, as is an archive that is not a zip file at all.  This is the
    one place that opens archives (answers and solution files both).
    """
    try:
        zip_file = zipfile.ZipFile(source)
    except ZIP_ERRORS as exc:
        raise _fail(path, f"is not {what}: {type(exc).__name__}: {exc}") from None
    try:
        for info in zip_file.infolist():
            problem = zip_member_problem(info)
            if problem is not None:
                raise _fail(path, f"is not {what}: {problem}")
    except BaseException:
        zip_file.close()
        raise
    return ZipArchive(zip_file, path, what)

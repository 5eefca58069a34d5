"""Files that commands read and write, checked in one place.

Reading (`read_checked`): a path a user gives may name a FIFO (opening it waits for a writer
forever), a device (`/dev/zero` never ends), a directory or a file far larger than its kind
can be. It is looked at with stat() before it is opened, refused unless it is a regular file
within its kind's size limit, opened without blocking and read within the limit, so that a
reader answers at once with one ReadError naming the file.

Writing (`write_atomic`): the data goes to a temporary file in the target's folder, is
flushed to disk and renamed over the target, so that a full disk, a file-size limit
(RLIMIT_FSIZE), lost permissions or Ctrl-C leave either the old file or the new one, never a
partial one, and end in one WriteError naming the file and the reason. A target that exists
and is not a regular file (`/dev/stdout`, `/dev/null`, a pipe) cannot be replaced: it is
written straight through, with the same errors.

Both errors are ValueErrors with `path`, `problem` and the exit code a command ends with
(2 for an input that cannot be used, 1 for an output that could not be written).
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
import sys
from pathlib import Path


class FileProblem(ValueError):
    """A file a command could not use: `path: problem`."""

    exit_code = 1

    def __init__(self, path: str | os.PathLike, problem: str) -> None:
        self.path, self.problem = str(path), problem
        super().__init__(f"{self.path}: {problem}")

    def __reduce__(self):           # crosses process pools (bench workers) intact
        return type(self), (self.path, self.problem)


class ReadError(FileProblem):
    """An input file that is not there, not a regular file, too large or unreadable."""

    exit_code = 2


class WriteError(FileProblem):
    """An output file that could not be written (the target is left as it was)."""

    exit_code = 1


def _kind_of(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _size(n: int) -> str:
    return f"{n / 2**20:.0f} MiB" if n >= 2**20 else f"{n / 2**10:.0f} KiB" if n >= 2**10 else f"{n} bytes"


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def check_readable(path: str | os.PathLike, kind: str, limit: int) -> int:
    """The size of `path` if it is a regular file of at most `limit` bytes; else ReadError.

    For readers that hand the path to a library (which would block on a FIFO just the same)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ReadError(path, "no such file") from None
    except NotADirectoryError:
        raise ReadError(path, "no such file (a folder on its path is a file)") from None
    except OSError as exc:
        raise ReadError(path, f"cannot be read: {_reason(exc)}") from None
    if not stat.S_ISREG(st.st_mode):
        raise ReadError(path, f"is {_kind_of(st.st_mode)}, not a {kind}")
    if st.st_size > limit:
        raise ReadError(path, f"is {_size(st.st_size)}, more than a {kind} can be ({_size(limit)})")
    return st.st_size


def read_checked(path: str | os.PathLike, kind: str, limit: int) -> bytes:
    """The bytes of `path`, a regular file of at most `limit` bytes (`kind` names it in errors:
    "plan file", "product file"); ReadError otherwise. Never blocks, never reads past the limit."""
    check_readable(path, kind, limit)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ReadError(path, f"cannot be read: {_reason(exc)}") from None
    with os.fdopen(fd, "rb") as fh:
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):               # swapped for something else since stat()
                raise ReadError(path, f"is {_kind_of(st.st_mode)}, not a {kind}")
            chunks, total, want = [], 0, st.st_size + 1    # read(n) allocates n bytes: ask for the size
            while total <= limit:
                asked = min(want, limit + 1 - total)
                chunk = fh.read(asked)
                chunks.append(chunk)
                total, want = total + len(chunk), 1 << 20  # grown since fstat(): on in 1 MiB pieces
                if len(chunk) < asked:                     # the end of the file
                    break
        except OSError as exc:
            raise ReadError(path, f"cannot be read: {_reason(exc)}") from None
    if total > limit:
        raise ReadError(path, f"is more than a {kind} can be ({_size(limit)})")
    return b"".join(chunks)


def write_atomic(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write `data` (str: UTF-8) to `path` all at once: the old file or the new one, never a
    part; WriteError naming the file and the reason when it cannot be written."""
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise WriteError(path, f"cannot be written: {_reason(exc)}") from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise WriteError(path, "cannot be written: it is a directory")
    if st is not None and (not stat.S_ISREG(st.st_mode) or path.absolute().parts[1:2] in (("dev",), ("proc",))):
        _write_through(path, raw)                  # /dev/stdout redirected to a file: into it, not over it
        return path
    target = Path(os.path.realpath(path))          # a symlink stays, its target is replaced
    tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    existed = st is not None
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as exc:
        raise WriteError(path, f"cannot be written: {_reason(exc)} (in {target.parent})") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())                  # a full disk shows here, not after the rename
            if existed:
                os.chmod(tmp, stat.S_IMODE(st.st_mode))
        os.replace(tmp, target)
    except OSError as exc:
        _remove(tmp)
        kept = "the file there is unchanged" if existed else "no file was written"
        raise WriteError(path, f"cannot be written: {_reason(exc)} ({kept})") from None
    except BaseException:                          # Ctrl-C: no temporary file left behind
        _remove(tmp)
        raise
    return path


_OWN_FD = re.compile(r"/dev/(stdout|stderr|fd/(\d+))|/proc/self/fd/(\d+)")


def _write_through(path: Path, raw: bytes) -> None:
    """Write to an existing special file (device, pipe, /dev/stdout), which cannot be renamed
    over; a FIFO nobody reads is refused instead of waiting for a reader. The process's own
    descriptors (/dev/stdout, /dev/fd/N) are written on, at their offset, after what Python
    buffered for them."""
    own = _OWN_FD.fullmatch(str(path))
    if own:
        fd = {"stdout": 1, "stderr": 2}.get(own.group(1)) or int(own.group(2) or own.group(3))
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        _write_all(path, os.dup(fd), raw)
        return
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK | os.O_NOCTTY | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        why = "a FIFO that nobody reads" if exc.errno == errno.ENXIO else _reason(exc)
        raise WriteError(path, f"cannot be written: {why}") from None
    _write_all(path, fd, raw)


def _write_all(path: Path, fd: int, raw: bytes) -> None:
    try:
        os.set_blocking(fd, True)
        view = memoryview(raw)
        while view:
            view = view[os.write(fd, view):]
    except OSError as exc:
        raise WriteError(path, f"cannot be written: {_reason(exc)}") from None
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        os.unlink(path)

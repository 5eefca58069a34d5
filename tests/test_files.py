"""setplan.files: inputs are checked before they are opened (regular file, size limit, never
blocking); outputs are written whole or not at all, with one error naming the file."""
from __future__ import annotations

import copy
import errno
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from setplan import files
from setplan.files import ReadError, WriteError, read_checked, write_atomic


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# --------------------------------------------------------------------------- reading
def test_a_regular_file_within_the_limit_is_read(tmp_path):
    path = tmp_path / "a.json"
    path.write_bytes(b"{}")
    assert read_checked(path, "plan file", 10) == b"{}"


@pytest.mark.parametrize("make,words", [
    (lambda d: d / "nothere.json", "no such file"),
    (lambda d: d, "is a directory, not a plan file"),
    (lambda d: Path("/dev/zero"), "is a character device, not a plan file"),
    (lambda d: Path("/dev/null"), "is a character device"),
    (lambda d: (d / "x.json").write_text("{}") and d / "x.json" / "y.json", "a folder on its path is a file"),
])
def test_what_is_not_a_regular_file_is_refused_naming_it(tmp_path, make, words):
    path = make(tmp_path)
    with pytest.raises(ReadError) as err:
        read_checked(path, "plan file", 100)
    assert words in str(err.value) and str(path) in str(err.value) and err.value.exit_code == 2


def test_reading_allocates_for_the_file_not_for_its_limit(tmp_path):
    """read(n) allocates n bytes up front: a 2-byte plan file must not cost the 512 MiB limit."""
    import tracemalloc
    path = tmp_path / "a.json"
    path.write_bytes(b"{}")
    tracemalloc.start()
    try:
        assert read_checked(path, "plan file", 512 * 2**20) == b"{}"
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "plan.json"
    os.mkfifo(fifo)
    with pytest.raises(ReadError, match="is a FIFO"):
        read_checked(fifo, "plan file", 100)


def test_a_file_over_its_kinds_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    path = tmp_path / "big.json"
    path.write_bytes(b"x" * 3000)
    monkeypatch.setattr(os, "open", lambda *a, **k: pytest.fail("opened a file over the limit"))
    with pytest.raises(ReadError, match=r"is 3 KiB, more than a plan file can be \(2 KiB\)"):
        read_checked(path, "plan file", 2048)


def test_an_unreadable_file_is_one_error(tmp_path, monkeypatch):
    path = tmp_path / "a.json"
    path.write_text("{}")

    def denied(*_a, **_k):
        raise PermissionError(errno.EACCES, "Permission denied")
    monkeypatch.setattr(os, "open", denied)
    with pytest.raises(ReadError, match="cannot be read: Permission denied"):
        read_checked(path, "plan file", 100)


# --------------------------------------------------------------------------- writing
def test_write_atomic_replaces_the_file_whole_and_keeps_its_mode(tmp_path):
    path = tmp_path / "out.json"
    path.write_text("old")
    path.chmod(0o640)
    write_atomic(path, "new text")
    assert path.read_text() == "new text" and (path.stat().st_mode & 0o777) == 0o640
    assert _leftovers(tmp_path) == []


def test_a_new_file_gets_the_umask_mode(tmp_path):
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "new.json", b"{}")
    finally:
        os.umask(old)
    assert ((tmp_path / "new.json").stat().st_mode & 0o777) == 0o644


def test_writing_through_a_symlink_replaces_its_target_and_keeps_the_link(tmp_path):
    (tmp_path / "real.json").write_text("old")
    (tmp_path / "link.json").symlink_to("real.json")
    write_atomic(tmp_path / "link.json", "new")
    assert (tmp_path / "link.json").is_symlink() and (tmp_path / "real.json").read_text() == "new"


@pytest.mark.parametrize("existed", [True, False])
def test_a_full_disk_leaves_the_old_file_or_none_and_no_temporary_file(tmp_path, monkeypatch, existed):
    path = tmp_path / "out.json"
    if existed:
        path.write_text("old")

    def full(_fd):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(files.os, "fsync", full)
    with pytest.raises(WriteError) as err:
        write_atomic(path, "x" * 10000)
    message = str(err.value)
    assert str(path) in message and "No space left on device" in message and err.value.exit_code == 1
    assert ("unchanged" in message and path.read_text() == "old") if existed else \
        ("no file was written" in message and not path.exists())
    assert _leftovers(tmp_path) == []


def test_a_lost_permission_at_the_rename_leaves_no_partial_file(tmp_path, monkeypatch):
    """As root permissions are not enforced, so the lost permission is simulated where it bites."""
    path = tmp_path / "out.json"

    def denied(*_a):
        raise PermissionError(errno.EACCES, "Permission denied")
    monkeypatch.setattr(files.os, "replace", denied)
    with pytest.raises(WriteError, match="Permission denied"):
        write_atomic(path, "data")
    assert not path.exists() and _leftovers(tmp_path) == []


def test_a_folder_without_write_permission_is_one_error(tmp_path, monkeypatch):
    real_open = os.open

    def no_create(p, flags, *a):
        if flags & os.O_CREAT:
            raise PermissionError(errno.EACCES, "Permission denied")
        return real_open(p, flags, *a)
    monkeypatch.setattr(files.os, "open", no_create)
    with pytest.raises(WriteError, match=rf"{tmp_path}/out.json: cannot be written: Permission denied"):
        write_atomic(tmp_path / "out.json", "data")


def test_ctrl_c_while_writing_leaves_no_temporary_file_and_is_not_swallowed(tmp_path, monkeypatch):
    path = tmp_path / "out.json"
    path.write_text("old")

    def interrupted(_fd):
        raise KeyboardInterrupt
    monkeypatch.setattr(files.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, "new")
    assert path.read_text() == "old" and _leftovers(tmp_path) == []


def test_a_file_size_limit_is_one_error_and_no_partial_file(tmp_path):
    """RLIMIT_FSIZE in a child process (Python ignores SIGXFSZ: the write fails with EFBIG)."""
    code = ("import resource, sys; from setplan.files import write_atomic, WriteError\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))\n"
            "try:\n    write_atomic(sys.argv[1], 'x' * 100000)\n"
            "except WriteError as e:\n    print(e); sys.exit(e.exit_code)\n")
    path = tmp_path / "big.json"
    done = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "File too large" in done.stdout and str(path) in done.stdout, done
    assert not path.exists() and _leftovers(tmp_path) == []
    assert resource.getrlimit(resource.RLIMIT_FSIZE)        # untouched here


def test_a_device_is_written_through(tmp_path):
    write_atomic("/dev/null", "anything")                   # cannot be renamed over: written into
    with pytest.raises(WriteError, match="/dev/full: cannot be written: No space left on device"):
        write_atomic("/dev/full", "x")


def test_dev_stdout_redirected_to_a_file_is_written_on_in_order_not_replaced(tmp_path):
    code = ("import sys; from setplan.files import write_atomic\n"
            "print('before'); write_atomic('/dev/stdout', 'JSON\\n'); print('after')\n")
    out = tmp_path / "out.txt"
    with open(out, "w") as fh:
        subprocess.run([sys.executable, "-c", code], stdout=fh, check=True, timeout=60)
    assert out.read_text() == "before\nJSON\nafter\n"
    assert _leftovers(tmp_path) == []


def test_a_fifo_nobody_reads_is_refused_instead_of_waiting(tmp_path):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    with pytest.raises(WriteError, match="a FIFO that nobody reads"):
        write_atomic(fifo, "x")


def test_a_directory_is_not_overwritten(tmp_path):
    with pytest.raises(WriteError, match="it is a directory"):
        write_atomic(tmp_path, "x")


def test_errors_cross_process_pools_intact():
    # a copy goes through __reduce__, as a process pool's transport does
    err = copy.deepcopy(WriteError("/x", "cannot be written: File too large"))
    assert isinstance(err, WriteError) and err.path == "/x" and str(err) == "/x: cannot be written: File too large"

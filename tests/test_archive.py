"""Atomic writes (simulator.archive.atomic_write) on the targets a user names: a symbolic link
is followed and kept, and a stream that cannot be replaced (a named pipe, a character device
such as /dev/null or /dev/stdout) is written in place instead of being replaced by a file."""

import os
import stat
import threading

import pytest

from simulator.archive import atomic_write


def test_a_symbolic_link_is_followed_and_kept(tmp_path):
    target = tmp_path / "target.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write(link, lambda f: f.write(b"new"))
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "target.json"]  # no partial left


def test_a_failed_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "x.json"
    target.write_text("old")

    def fail(f):
        f.write(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, fail)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes on this platform")
def test_a_named_pipe_is_written_in_place(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    atomic_write(fifo, lambda f: f.write(b'{"a": 1}'))
    reader.join(timeout=10)
    assert got == [b'{"a": 1}']
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_character_device_stays_a_device():
    atomic_write(os.devnull, lambda f: f.write(b"discarded"))
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)

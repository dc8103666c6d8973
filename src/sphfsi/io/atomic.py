"""Atomic file writes: a target is either left as it was or replaced by the complete new content.

Every write goes to a temporary file in the target's directory (so that the final ``os.replace`` is a
rename within one file system), is flushed to disk with ``fsync`` and only then renamed onto the target.
A run killed at any moment therefore never leaves a half-written output file behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _file_mode() -> int:
    # os.umask can only be read by setting it; done once at import, before any writer threads exist.
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


# mkstemp creates files readable by the owner only; outputs get the permissions of a plain open().
_FILE_MODE = _file_mode()


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def _fsync_dir(directory: Path) -> None:
    # Makes the rename itself durable; not every platform can open a directory.
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on a clean exit move it onto ``path``.

    The temporary file has the same suffix as the target, so writers that choose the format from the
    file name (meshio, h5py, matplotlib) pick the right one. It exists (empty) when the block starts;
    the block may overwrite it. If the block raises, the temporary file is removed and ``path`` is
    untouched.
    """
    target = Path(path)
    directory = target.parent
    fd, tmp_name = tempfile.mkstemp(dir=directory, prefix=f".{target.name}.", suffix=target.suffix)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, _FILE_MODE)
        _fsync_file(tmp)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(directory)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Replace the content of ``path`` by ``data`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Replace the content of ``path`` by ``text`` (UTF-8, newlines written as given) atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))

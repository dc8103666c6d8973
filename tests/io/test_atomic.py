import os

import pytest

from sphfsi.io.atomic import atomic_path, atomic_write_bytes, atomic_write_text


def test_write_text_and_bytes_replace_content(tmp_path):
    target = tmp_path / "a.txt"
    atomic_write_text(target, "first\n")
    atomic_write_text(target, "second\n")
    assert target.read_text() == "second\n"
    atomic_write_bytes(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_atomic_path_has_target_suffix_and_directory(tmp_path):
    target = tmp_path / "frame.vtu"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path
        assert tmp.suffix == ".vtu"
        assert tmp != target
        tmp.write_text("data")
    assert target.read_text() == "data"
    assert not tmp.exists()


def test_failed_block_keeps_old_file_and_removes_temp(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_file_gets_umask_permissions(tmp_path):
    umask = os.umask(0)
    os.umask(umask)
    target = tmp_path / "p.txt"
    atomic_write_text(target, "x")
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask

import h5py
import numpy as np
import pytest

from sphfsi.errors import CaseError
from sphfsi.io import checkpoint
from sphfsi.io.checkpoint import load_checkpoint, save_checkpoint


def _special_floats():
    quiet_nan_with_payload = np.array([0x7FF8_0000_DEAD_BEEF], dtype=np.uint64).view(np.float64)[0]
    return np.array([np.nan, quiet_nan_with_payload, np.inf, -np.inf, -0.0, 0.0, 5e-324, 0.1, -1e308])


def test_arrays_round_trip_bitwise(tmp_path):
    rng = np.random.default_rng(2)
    arrays = {
        "x": rng.standard_normal((20, 3)),
        "special": _special_floats(),
        "kind": np.array([0, 1, -128, 127], dtype=np.int8),
        "body": np.array([0, 7, -(2**31)], dtype=np.int32),
        "ids": np.array([2**62, -1, 0], dtype=np.int64),
        "empty": np.zeros((0, 2)),
        "scalar0d": np.array(3.5),
    }
    path = tmp_path / "restart.h5"
    save_checkpoint(path, arrays, {})
    loaded, scalars = load_checkpoint(path)
    assert scalars == {}
    assert set(loaded) == set(arrays)
    for name, a in arrays.items():
        b = loaded[name]
        assert isinstance(b, np.ndarray)
        assert b.dtype == a.dtype and b.shape == a.shape, name
        assert b.tobytes() == a.tobytes(), name


def test_scalar_types_preserved(tmp_path):
    scalars = {
        "step": 12345,
        "big": 2**62,
        "time": 0.30000000000000004,
        "one": 1.0,
        "neg_zero": -0.0,
        "case": "dam_break",
        "empty": "",
        "restarted": True,
        "failed": False,
        "np_int": np.int32(4),
        "np_float": np.float32(0.5),
    }
    path = tmp_path / "restart.h5"
    save_checkpoint(path, {}, scalars)
    _, loaded = load_checkpoint(path)
    expected_types = {"np_int": int, "np_float": float}
    for name, value in scalars.items():
        assert type(loaded[name]) is expected_types.get(name, type(value)), name
        assert loaded[name] == value, name
    assert str(loaded["neg_zero"]) == "-0.0"


def test_unsupported_scalar_rejected(tmp_path):
    with pytest.raises(TypeError):
        save_checkpoint(tmp_path / "c.h5", {}, {"bad": [1, 2]})
    assert not (tmp_path / "c.h5").exists()


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(CaseError) as err:
        load_checkpoint(tmp_path / "none.h5")
    assert err.value.key == "restart"
    corrupt = tmp_path / "corrupt.h5"
    corrupt.write_bytes(b"\x89HDF\r\n\x1a\n" + b"garbage" * 10)
    with pytest.raises(CaseError) as err:
        load_checkpoint(corrupt)
    assert err.value.key == "restart"
    truncated = tmp_path / "truncated.h5"
    save_checkpoint(truncated, {"x": np.zeros(10_000)}, {"step": 1})
    truncated.write_bytes(truncated.read_bytes()[:2000])
    with pytest.raises(CaseError):
        load_checkpoint(truncated)


def test_foreign_hdf5_and_other_version(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.zeros(3)
    with pytest.raises(CaseError, match="not a sphfsi checkpoint"):
        load_checkpoint(foreign)
    other = tmp_path / "other.h5"
    save_checkpoint(other, {"x": np.zeros(3)}, {})
    with h5py.File(other, "a") as f:
        f.attrs["format_version"] = checkpoint.FORMAT_VERSION + 1
    with pytest.raises(CaseError, match="version") as err:
        load_checkpoint(other)
    assert err.value.key == "restart"

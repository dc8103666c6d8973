"""Restart checkpoints in HDF5: named arrays and named scalars, restored exactly.

Layout of a checkpoint file::

    /                attrs: format = "sphfsi-checkpoint", format_version = FORMAT_VERSION
    /arrays/<name>   one dataset per array, with the array's own dtype and shape
    /scalars         attrs: <name> = value (int, float, str or bool)

Arrays come back with their saved dtype and bit pattern (NaN payloads, infinities and -0.0 included,
since HDF5 copies the bytes when the file type equals the memory type). Scalars come back with their
Python type.
"""

from __future__ import annotations

import numbers
import os
from pathlib import Path

import h5py
import numpy as np

from sphfsi.errors import CaseError
from sphfsi.io.atomic import atomic_path

FORMAT = "sphfsi-checkpoint"
FORMAT_VERSION = 1

Scalar = int | float | str | bool


def _check_name(kind: str, name: str) -> None:
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"checkpoint {kind} name {name!r} must be a non-empty string without '/'")


def _stored_scalar(name: str, value: Scalar) -> np.generic | str:
    # Fixed-width numpy types so that int, float and bool stay distinguishable in the file.
    if isinstance(value, (bool, np.bool_)):
        return np.bool_(value)
    if isinstance(value, numbers.Integral):
        return np.int64(value)
    if isinstance(value, numbers.Real):
        return np.float64(value)
    if isinstance(value, str):
        return value
    raise TypeError(f"checkpoint scalar {name!r}: expected int, float, str or bool, got {type(value).__name__}")


def _python_scalar(value: object) -> Scalar:
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, str):
        return value
    raise TypeError(f"unexpected scalar of type {type(value).__name__}")


def save_checkpoint(
    path: str | os.PathLike, arrays: dict[str, np.ndarray], scalars: dict[str, Scalar]
) -> None:
    """Write ``arrays`` and ``scalars`` to the HDF5 file ``path``, atomically."""
    for name in arrays:
        _check_name("array", name)
    stored = {}
    for name, value in scalars.items():
        _check_name("scalar", name)
        stored[name] = _stored_scalar(name, value)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = np.int64(FORMAT_VERSION)
            group = f.create_group("arrays")
            for name, array in arrays.items():
                group.create_dataset(name, data=np.asarray(array))
            attrs = f.create_group("scalars").attrs
            for name, value in stored.items():
                attrs[name] = value


def load_checkpoint(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict[str, Scalar]]:
    """Read a checkpoint written by :func:`save_checkpoint`: (arrays, scalars).

    A missing, unreadable or foreign file, or one of another format version, raises
    :class:`CaseError` with key ``restart``.
    """
    path = Path(path)
    if not path.is_file():
        raise CaseError("restart", f"no checkpoint file {path}")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise CaseError("restart", f"{path} is not a sphfsi checkpoint")
            version = f.attrs.get("format_version")
            if version != FORMAT_VERSION:
                raise CaseError(
                    "restart",
                    f"{path} has checkpoint format version {version}, this sphfsi reads version {FORMAT_VERSION}",
                )
            arrays = {name: np.asarray(ds[()]) for name, ds in f["arrays"].items()}
            scalars = {name: _python_scalar(v) for name, v in f["scalars"].attrs.items()}
    except CaseError:
        raise
    except (OSError, KeyError, AttributeError, TypeError, ValueError) as exc:
        raise CaseError("restart", f"{path} is not a readable checkpoint: {exc}") from None
    return arrays, scalars

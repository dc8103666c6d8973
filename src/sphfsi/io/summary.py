"""Run summaries as indented JSON, written atomically.

Numpy scalars and arrays become plain numbers and (nested) lists, paths become strings, tuples become
lists. Non-finite floats are written as ``NaN``/``Infinity``, as Python's :mod:`json` does.
"""

from __future__ import annotations

import json
import os
from pathlib import PurePath

import numpy as np

from sphfsi.io.atomic import atomic_write_text


def _plain(obj: object) -> object:
    if isinstance(obj, dict):
        return {_plain_key(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, PurePath):
        return str(obj)
    return obj


def _plain_key(key: object) -> object:
    if isinstance(key, np.generic):
        return key.item()
    if isinstance(key, PurePath):
        return str(key)
    return key


def write_json(path: str | os.PathLike, obj: object) -> None:
    """Write ``obj`` to ``path`` as JSON indented by 2 spaces, atomically."""
    atomic_write_text(path, json.dumps(_plain(obj), indent=2) + "\n")


def read_json(path: str | os.PathLike) -> object:
    """Read a JSON file."""
    with open(path, encoding="utf-8") as f:
        return json.load(f)

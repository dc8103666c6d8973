"""Output of a run: ParaView frames, time history, restart checkpoints and the JSON summary.

Every file is written atomically (:mod:`sphfsi.io.atomic`), so an interrupted run never leaves a
half-overwritten output behind.
"""

from sphfsi.io.atomic import atomic_path, atomic_write_bytes, atomic_write_text
from sphfsi.io.checkpoint import load_checkpoint, save_checkpoint
from sphfsi.io.history import HistoryWriter, read_history
from sphfsi.io.summary import read_json, write_json
from sphfsi.io.vtu import PvdCollection, frame_name, write_points_vtu

__all__ = [
    "HistoryWriter",
    "PvdCollection",
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "frame_name",
    "load_checkpoint",
    "read_history",
    "read_json",
    "save_checkpoint",
    "write_json",
    "write_points_vtu",
]

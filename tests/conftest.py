"""Lets every test module import the shared test helpers in this folder (``reference``)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

"""The published reference data of the project (``shared/data/reference.json``, sources cited inside).

The copy beside the repository is the canonical one; ``tests/data/reference.json`` is a verbatim copy so
that the tests also run from a clone that has no ``shared/`` folder next to it.
"""

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def reference_path() -> Path:
    for folder in HERE.parents:
        candidate = folder / "shared" / "data" / "reference.json"
        if candidate.is_file():
            return candidate
    return HERE / "data" / "reference.json"


def reference_case(case_id: str) -> dict:
    data = json.loads(reference_path().read_text())
    return next(c for c in data["cases"] if c["case_id"] == case_id)

"""The `lumen` binary the tests run: the one installed beside this Python (the venv's bin), else
the one on PATH, else None."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path


def find_lumen() -> str | None:
    here = Path(sys.executable).parent / "lumen"
    return str(here) if here.exists() else shutil.which("lumen")


LUMEN = find_lumen()

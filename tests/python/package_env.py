"""The environment for a subprocess that must import the same lumen_cpp as these tests: the
running interpreter's import path as PYTHONPATH (the package's folder first)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import lumen_cpp

REPO = Path(__file__).resolve().parents[2]


def subprocess_env() -> dict[str, str]:
    # Not resolved: a build may link the sources into a folder beside the compiled module.
    package_dir = os.path.dirname(os.path.dirname(os.path.abspath(lumen_cpp.__file__)))
    path = [package_dir, *(p for p in sys.path if p and p != package_dir)]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(path)}

"""matplotlib for the plotting commands: an optional dependency, loaded headless (Agg)."""
from __future__ import annotations

import importlib
from types import ModuleType


def pyplot(command: str) -> ModuleType:
    """matplotlib.pyplot, or a RuntimeError telling how to install it, naming `command`."""
    try:
        import matplotlib
    except ImportError:
        raise RuntimeError(f"{command} needs matplotlib, which is not installed: pip install matplotlib "
                           "(or pip install 'lumen_cpp[charts]')") from None
    matplotlib.use("Agg", force=True)
    return importlib.import_module("matplotlib.pyplot")

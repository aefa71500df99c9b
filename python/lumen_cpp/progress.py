"""render(scene, progress=True): a tqdm progress bar, in percent of the frame's tiles.

tqdm.auto chooses the bar: a widget in Jupyter (with ipywidgets), text on stderr elsewhere.
tqdm is optional (pip install tqdm, or the `progress` extra of lumen_cpp).
"""
from __future__ import annotations

from typing import Any


class ProgressBar:
    """A render progress callback that drives a tqdm bar from 0 to 100 %; use it as a context
    manager so that the bar is closed however the render ends."""

    def __init__(self) -> None:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:
            raise ImportError("render(progress=True) needs tqdm: pip install tqdm "
                              "(or pip install 'lumen_cpp[progress]')") from e
        self.bar = tqdm(total=100, desc="lumen: rendering", bar_format="{l_bar}{bar}| [{elapsed}<{remaining}]")

    def __call__(self, fraction: float) -> None:
        percent = min(100, max(0, int(fraction * 100)))
        if percent > self.bar.n:
            self.bar.update(percent - self.bar.n)

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.bar.close()

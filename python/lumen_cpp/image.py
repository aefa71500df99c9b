"""Image: what lumen_cpp.render returns, a numpy array that Jupyter shows as a picture."""
from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from . import _core


class Image(np.ndarray[Any, np.dtype[Any]]):
    """A rendered image: an (H, W, 3) float32 numpy array of linear RGB, row 0 at the top.

    It is an ndarray in every way (a view of the renderer's buffer, no copy); it only adds how it
    is shown. In Jupyter (IPython's _repr_png_) it displays as an 8-bit sRGB PNG after
    exposure (stops: × 2^exposure) and the tone curve tonemap ("clamp", "reinhard" or "aces"),
    which come from the scene's "image" and which save_image uses for a PNG by default. Set them
    on the image to look at it differently: ``img.exposure = -1``.

    Slices and arithmetic keep the class and these settings; a result that is not (H, W, 3) (a
    channel, a row, a sum) is shown as an array, not a picture.

    array: the pixels, viewed without a copy (lumen_cpp.render makes the Image).
    exposure: in stops: the picture shows the values × 2^exposure.
    tonemap: the tone curve after the exposure: "clamp", "reinhard" or "aces".
    """

    exposure: float = 0.0
    tonemap: str = "clamp"

    def __new__(cls, array: npt.ArrayLike, exposure: float = 0.0, tonemap: str = "clamp") -> "Image":
        image = np.asarray(array).view(cls)
        image.exposure = float(exposure)
        image.tonemap = str(tonemap)
        return image

    def __array_finalize__(self, obj: object) -> None:
        self.exposure = getattr(obj, "exposure", Image.exposure)
        self.tonemap = getattr(obj, "tonemap", Image.tonemap)

    def _repr_png_(self) -> bytes | None:
        """The PNG bytes save_image would write, or None when this is not an (H, W, 3) image."""
        if self.ndim != 3 or self.shape[2] != 3 or self.size == 0 or self.dtype.kind not in "fiub":
            return None
        return _core.encode_png(np.asarray(self), self.exposure, self.tonemap)

"""A heatmap turned into boxes (the paper's post-processing)."""

import numpy as _np

from . import _avdet


def heatmap_to_boxes(heatmap, image_size, threshold=0.5, min_area=1):
    """The paper's post-processing: a heatmap to scored boxes at image resolution.

    heatmap: a 2-D array (float32/float64 as probabilities; uint8 / uint16
        scaled by 1/255 / 1/65535 like 8- and 16-bit PNG heatmaps) at any
        resolution; it is resized to the image, clipped at `threshold`, and
        each connected region above it becomes a box scored by the region's
        maximum, as ``avdet baseline heatmap`` does.
    image_size: (width, height) of the image in pixels.
    min_area: regions smaller than this many image pixels are dropped.
    Returns (boxes (n, 4) [x, y, w, h], scores (n,)).
    """
    width, height = image_size
    arr = _np.asarray(heatmap)
    if arr.dtype == _np.bool_:
        arr = arr.astype(_np.float32)
    # The parameters go as numbers: the module checks them as --set does.
    return _avdet.heatmap_to_boxes(arr, width, height, float(threshold), float(min_area))


# Public as avdet.<name> (reprs, pickles and help name the package).
for _public in (heatmap_to_boxes,):
    _public.__module__ = "avdet"
del _public

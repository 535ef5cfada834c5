"""avdet: moving-vehicle detection scoring, from Python.

The figures are those of ``avdet score`` (the same C++ code, the same JSON
names): AP at IoU thresholds under a named protocol (pycocotools' COCOeval
or VOC all-point / 11-point) and the centre-distance metric CD of Zuern &
Burgard, on the full set and per split.

    import avdet
    result = avdet.evaluate(gt, predictions)          # in memory, no files
    result["full"]["AP@0.1"], result["full"]["CD"]
    result = avdet.score("gt.json", "pred.json")      # any format the CLI reads

    ev = avdet.Evaluator()                            # a validation loop
    for key, gt_boxes, boxes, scores in batches:
        ev.add(key, gt_boxes, boxes, scores)
    ev.result()["full"]["AP@0.1"]

Inputs (``gt`` and ``predictions`` of :func:`evaluate`):

* a per-image mapping ``{key: value}``, images in the mapping's order:
  ground truth values are an ``(k, 4)`` array ``[x, y, w, h]`` (pixels,
  top-left corner), ``(k, 5)`` with a class column, or a mapping with
  ``"boxes"`` and optional ``"labels"``, ``"iscrowd"``, ``"ignore"``,
  ``"area"``; prediction values are ``(k, 5)`` ``[x, y, w, h, score]``,
  ``(k, 6)`` with a class column, or a mapping with ``"boxes"``,
  ``"scores"`` and optional ``"labels"``. Every prediction key must be a
  ground-truth key (an image without boxes maps to an empty array).
* flat arrays: ground truth ``(N, 5)`` ``[image, x, y, w, h]`` or ``(N, 6)``
  with a class column, predictions ``(N, 6)`` ``[image, x, y, w, h, score]``
  or ``(N, 7)``; or a mapping of flat columns ``{"image": (N,), "boxes":
  (N, 4), "scores": (N,), "labels": (N,), ...}`` (recognised by its
  ``"image"`` and ``"boxes"`` members), read in place when the columns are
  C-contiguous float64 / int64. ``image`` indexes ``images`` (default: the
  keys ``"0"``, ``"1"``, ... up to the largest index used; a count, given or
  so made, is at most 2**24 images, since each one is made).
* the sets :func:`read_ground_truth` and :func:`read_predictions` return. A
  PredictionSet is held by image index: evaluated against a ground truth
  other than the one it was read against (other image keys or ids, or
  another order) it raises ValueError naming both.

Options and inputs are checked by the CLI's own checks (the same C++
functions), so a value ``avdet score`` refuses is refused here, with its
message: ``max_dets=2.5``, ``iou=(0.5, 0.5)``, a splits file that is not
UTF-8 JSON, a heatmap holding NaN.

Classes are integers or names; ``class_names`` (a sequence indexed by id,
or a mapping id -> name) names integer ids, which are otherwise named by
their decimal text. ``classes`` selects by those names (or ids).

Ties between equal scores are broken as in the CLI: by position, images in
the order given and predictions in the order given within each image.

Errors: bad input raises ``ValueError`` with the CLI's message (naming the
file, or ``gt`` / ``predictions`` and the row); a file that cannot be
opened raises ``OSError``.
"""

from . import _avdet
from ._evaluator import Evaluator, evaluate, read_ground_truth, read_predictions, score
from ._heatmap import heatmap_to_boxes
from ._heuristic import volume_heuristic
from ._results import Result

__all__ = [
    "evaluate",
    "score",
    "read_ground_truth",
    "read_predictions",
    "heatmap_to_boxes",
    "volume_heuristic",
    "Evaluator",
    "Result",
    "GroundTruthSet",
    "PredictionSet",
]

GroundTruthSet = _avdet.GroundTruthSet
PredictionSet = _avdet.PredictionSet

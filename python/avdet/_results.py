"""The result of a scoring run: Result, the figures as a nested mapping with arrays."""

import json as _json

import numpy as _np


class Result:
    """The figures of one evaluation, named as in ``avdet score --format json``.

    ``result[split]`` is that split's figures (``"AP@0.1"``, ``"CD"``,
    ``"images"``, ``"details"``, ...) with every precision/recall curve as
    NumPy arrays; ``to_dict()`` is the CLI's whole JSON document (lists, not
    arrays); ``per_image`` the per-image measurements; ``curve(split, iou)``
    one curve.
    """

    def __init__(self, scored):
        self._scored = scored
        self._document = _json.loads(scored.json())
        self._splits = {name: _with_arrays(split) for name, split in self._document["splits"].items()}
        self._per_image = None

    def __getitem__(self, split):
        return self._splits[split]

    def __contains__(self, split):
        return split in self._splits

    def __iter__(self):
        return iter(self._splits)

    def keys(self):
        return self._splits.keys()

    def __repr__(self):
        parts = []
        for name, split in self._splits.items():
            figures = ", ".join(
                f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}"
                for k, v in split.items()
                if k.startswith("AP@") or k == "CD"
            )
            parts.append(f"{name}: {figures}")
        return f"<avdet.Result {self.protocol}; " + "; ".join(parts) + ">"

    @property
    def protocol(self):
        """The AP protocol: coco, voc or voc11."""
        return self._document["protocol"]

    @property
    def options(self):
        """The evaluation options, as the CLI's JSON names them."""
        return self._document["options"]

    @property
    def warnings(self):
        """Warnings the CLI would print (one line each)."""
        return list(self._scored.warnings)

    @property
    def notes(self):
        """Facts about the inputs the CLI would print as notes."""
        return list(self._scored.notes)

    def to_dict(self):
        """The CLI's JSON document (``avdet score --format json``) as Python values."""
        return _json.loads(self._scored.json())

    def curve(self, split="full", iou=0.1):
        """The precision/recall curve of one split and IoU threshold, as arrays.

        Returns a dict with ``recall``, ``precision`` and ``score`` (NaN where
        no prediction reaches a recall point), at the protocol's points (coco:
        101 recall points, voc: where recall changes, voc11: 11 points).
        Raises KeyError when the split or threshold is unknown or AP is undefined.
        """
        key = _threshold_key(self._document["options"]["iou_thresholds"], iou)
        return self._splits[split]["details"]["ap"][key]["curve"]

    @property
    def per_image(self):
        """Per-image measurements as arrays, images in evaluation order.

        ``image`` (keys), ``gt_boxes``, ``gt_ignored``, ``predictions`` (before
        maxDets), ``TP`` and ``FP`` (images x thresholds, after maxDets), ``CD``
        (the image's mean pair distance, NaN without a pair) and ``CD_pairs``;
        per class (a mapping name -> those arrays) in a per_class run.
        """
        if self._per_image is None:
            self._per_image = self._scored.per_image()
        return self._per_image


def _threshold_key(thresholds, iou):
    for t in thresholds:
        if t == iou or abs(t - iou) < 1e-12:
            return "%g" % t
    raise KeyError(f"IoU {iou} is not one of the evaluated thresholds {thresholds}")


def _with_arrays(node):
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if k == "curve" and isinstance(v, dict):
                out[k] = {
                    "points": v["points"],
                    **{
                        name: _np.array([_np.nan if x is None else x for x in v[name]], dtype=_np.float64)
                        for name in ("recall", "precision", "score")
                    },
                }
            else:
                out[k] = _with_arrays(v)
        return out
    return node


# Public as avdet.<name> (reprs, pickles and help name the package).
for _public in (Result,):
    _public.__module__ = "avdet"
del _public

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

import json as _json
import os as _os
from collections.abc import Mapping as _Mapping

import numpy as _np

from . import _avdet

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

_GT_COLUMNS = {"image", "boxes", "labels", "iscrowd", "ignore", "area"}
_PRED_COLUMNS = {"image", "boxes", "scores", "labels"}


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


def _options(
    iou,
    protocol,
    classes,
    per_class,
    cd_min_score,
    splits,
    max_dets,
    coco_summary,
    curves,
    full_curves,
    threads,
    class_names,
    drop_unknown=False,
    pred_categories=None,
    gt_name="gt",
    pred_name="predictions",
    errors=False,
    errors_iou=None,
    background_iou=None,
    static=None,
):
    if isinstance(iou, str):
        thresholds = _avdet.parse_iou_thresholds(iou)
    else:
        thresholds = [float(t) for t in _np.atleast_1d(_np.asarray(iou, dtype=_np.float64))]
    names = []
    if classes is not None:
        if isinstance(classes, (str, int, _np.integer)):
            classes = [classes]
        names = [_class_name(c, class_names) for c in classes]
    options = {
        "protocol": str(protocol),
        "iou": thresholds,
        # Whole numbers go as given: the module refuses 2.5 as the CLI does.
        "max_dets": max_dets if max_dets is not None else 0,
        "cd_min_score": float(cd_min_score),
        "threads": threads,
        "curves": bool(curves),
        "full_curves": bool(full_curves),
        "classes": names,
        "per_class": bool(per_class),
        "coco_summary": bool(coco_summary),
        "drop_unknown": bool(drop_unknown),
        "pred_categories": "" if pred_categories is None else str(pred_categories),
        "gt_name": gt_name,
        "pred_name": pred_name,
        "splits_path": "",
        "splits_json": "",
        "splits_name": "splits",
        # The error breakdown: given IoUs or static vehicles ask for it, as on the CLI.
        "errors": bool(errors) or errors_iou is not None or background_iou is not None or static is not None,
        "errors_iou": None if errors_iou is None else float(errors_iou),
        "background_iou": None if background_iou is None else float(background_iou),
        "static_path": "" if static is None else _check_readable(static, "static vehicles"),
    }
    if splits is None:
        pass
    elif isinstance(splits, (str, bytes, _os.PathLike)):
        # Read by the CLI's splits reader, with its verdict on the file.
        options["splits_path"] = _check_readable(splits, "splits")
    elif isinstance(splits, _Mapping):
        body = {}
        for name, patterns in splits.items():
            if isinstance(patterns, str):
                patterns = [patterns]
            body[str(name)] = [str(p) for p in patterns]
        options["splits_json"] = _json.dumps({"splits": body})
    else:
        raise ValueError("splits: expected None, a splits file's path or a mapping name -> scene patterns")
    return options


def _class_name(value, class_names):
    """The name of a class given as an id or a name."""
    return _class_entry(value, class_names)[0]


def _class_entry(value, class_names):
    """(name, order key) of a class given as an id or a name.

    Classes are ordered as pycocotools orders category ids: by the position
    of their id in class_names (a mapping's ids sorted, a sequence's
    indices), else by id, names given as text last in text order. Per-class
    figures list the classes, and average them, in this order.
    """
    if isinstance(value, str):
        if class_names is not None:
            items = sorted(class_names.items()) if isinstance(class_names, _Mapping) else enumerate(class_names)
            for position, (_, name) in enumerate(items):
                if str(name) == value:
                    return value, (0, position, "")
        return value, (2, 0, value)
    if isinstance(value, (float, _np.floating)):
        if not float(value).is_integer():
            raise ValueError(f"class {value!r}: expected an integer id or a name")
    value = int(value)
    if class_names is not None:
        if isinstance(class_names, _Mapping):
            ids = sorted(class_names)
            if value in class_names:
                return str(class_names[value]), (0, ids.index(value), "")
        elif 0 <= value < len(class_names):
            return str(class_names[value]), (0, value, "")
        raise ValueError(f"class {value}: not named by class_names")
    return str(value), (1, value, "")


def _labels(values, class_names, what, seen=None):
    """Class ids or names -> (label indices into names, names in class order).

    `seen`, when given, collects each name's order key.
    """
    if values is None:
        return None, []
    if not isinstance(values, (list, tuple)):
        values = _np.asarray(values).reshape(-1).tolist()
    entries = {}
    names = []
    try:
        for v in values:
            name, key = entries.get(v) or _class_entry(v, class_names)
            entries.setdefault(v, (name, key))
            names.append(name)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{what}: {e}") from None
    keys = {name: key for name, key in entries.values()}
    if seen is not None:
        seen.update(keys)
    unique = sorted(keys, key=lambda n: keys[n])
    index = {n: i for i, n in enumerate(unique)}
    return _np.array([index[n] for n in names], dtype=_np.int64), unique


def _f64(a, what, columns=None):
    try:
        out = _np.ascontiguousarray(a, dtype=_np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: expected numbers ({e})") from None
    if columns is not None:
        if out.size == 0:
            out = out.reshape(0, columns)
        if out.ndim != 2 or out.shape[1] != columns:
            raise ValueError(f"{what}: expected shape (n, {columns}), found {out.shape}")
    return out


def _i64(a, what):
    arr = _np.asarray(a)
    if arr.dtype.kind == "f":
        if not _np.all(_np.isfinite(arr)) or not _np.all(arr == _np.floor(arr)):
            raise ValueError(f"{what}: expected integer image indices")
    elif arr.dtype.kind not in "iub" and arr.size:
        raise ValueError(f"{what}: expected integer image indices, found {arr.dtype}")
    return _np.ascontiguousarray(arr, dtype=_np.int64).reshape(-1)


def _bool(a, what, n):
    if a is None:
        return None
    raw = _np.asarray(a).reshape(-1)
    # As the COCO reader's iscrowd: 0 or 1 (or booleans), nothing else.
    if raw.dtype != _np.bool_ and raw.size:
        try:
            values = raw.astype(_np.float64)
        except (TypeError, ValueError):
            values = None
        if values is None or not _np.all((values == 0) | (values == 1)):
            raise ValueError(f"{what}: expected 0 or 1 (or booleans) per box")
    arr = _np.ascontiguousarray(raw != 0, dtype=_np.bool_)
    if arr.shape[0] != n:
        raise ValueError(f"{what}: expected {n} values, found {arr.shape[0]}")
    return arr


def _is_columns(x, allowed):
    return isinstance(x, _Mapping) and "image" in x and "boxes" in x and set(x.keys()) <= allowed


def _split_matrix(m, what, base, with_score):
    """An (n, base) or (n, base + 1) array: the columns, and the class column or None."""
    m = _np.asarray(m, dtype=_np.float64)
    if m.size == 0:
        m = m.reshape(0, base)
    if m.ndim != 2 or m.shape[1] not in (base, base + 1):
        raise ValueError(f"{what}: expected shape (n, {base}) or (n, {base + 1}), found {m.shape}")
    cls = m[:, base] if m.shape[1] == base + 1 else None
    return m[:, :base], cls


def _per_image_gt(value, what):
    """One image's ground truth: boxes (k, 4), labels, iscrowd, ignore, area."""
    if isinstance(value, _Mapping):
        boxes = _f64(value.get("boxes", _np.zeros((0, 4))), what + " boxes", 4)
        return boxes, value.get("labels"), value.get("iscrowd"), value.get("ignore"), value.get("area")
    m, cls = _split_matrix(value, what, 4, False)
    return m, cls, None, None, None


def _per_image_pred(value, what):
    if isinstance(value, _Mapping):
        boxes = _f64(value.get("boxes", _np.zeros((0, 4))), what + " boxes", 4)
        scores = _f64(value.get("scores", _np.zeros(0)), what + " scores").reshape(-1)
        return boxes, scores, value.get("labels")
    m, cls = _split_matrix(value, what, 5, True)
    return m[:, :4], m[:, 4], cls


def _ground_truth(gt, images, class_names):
    if isinstance(gt, GroundTruthSet):
        return gt
    if isinstance(gt, _Mapping) and not _is_columns(gt, _GT_COLUMNS):
        keys = [str(k) for k in gt.keys()]
        parts = [_per_image_gt(v, f"gt[{k!r}]") for k, v in gt.items()]
        counts = [p[0].shape[0] for p in parts]
        image = _np.repeat(_np.arange(len(keys), dtype=_np.int64), counts)
        boxes = _np.concatenate([p[0] for p in parts]) if parts else _np.zeros((0, 4))
        labels = _concat_optional([p[1] for p in parts], counts, "gt labels", fill=None)
        crowd = _concat_optional([p[2] for p in parts], counts, "gt iscrowd", fill=0)
        ignore = _concat_optional([p[3] for p in parts], counts, "gt ignore", fill=0)
        area = _concat_optional([p[4] for p in parts], counts, "gt area", fill=-1.0)
        if area is not None and _np.any(area == -1.0):
            raise ValueError("gt area: give it for every image or for none")
        return _gt_set(keys, image, boxes, labels, crowd, ignore, area, class_names)
    if _is_columns(gt, _GT_COLUMNS):
        image = _i64(gt["image"], "gt image")
        boxes = _f64(gt["boxes"], "gt boxes", 4)
        labels, crowd, ignore, area = gt.get("labels"), gt.get("iscrowd"), gt.get("ignore"), gt.get("area")
    else:
        m = _np.asarray(gt)
        if m.size == 0:
            m = m.reshape(0, 5)
        if m.ndim != 2 or m.shape[1] not in (5, 6):
            raise ValueError(
                f"gt: expected a per-image mapping, flat columns, or an (N, 5) / (N, 6) array, found shape {m.shape}"
            )
        image = _i64(m[:, 0], "gt image")
        boxes = _f64(m[:, 1:5], "gt boxes", 4)
        labels, crowd, ignore, area = (m[:, 5] if m.shape[1] == 6 else None), None, None, None
    return image, boxes, labels, crowd, ignore, area


def _concat_optional(values, counts, what, fill):
    if all(v is None for v in values):
        return None
    if fill is None and any(v is None for v, n in zip(values, counts) if n):
        raise ValueError(f"{what}: give classes for every image's boxes or for none")
    parts = []
    for v, n in zip(values, counts):
        if v is None:
            parts.append(_np.full(n, fill if fill is not None else -1, dtype=object))
        else:
            arr = _np.asarray(v, dtype=object).reshape(-1)
            if arr.shape[0] != n:
                raise ValueError(f"{what}: expected {n} values for an image, found {arr.shape[0]}")
            parts.append(arr)
    return _np.concatenate(parts) if parts else _np.zeros(0, dtype=object)


def _gt_set(keys, image, boxes, labels, crowd, ignore, area, class_names):
    n = boxes.shape[0]
    label_index, names = _labels(labels, class_names, "gt labels")
    return _avdet.ground_truth_from_arrays(
        keys,
        _i64(image, "gt image"),
        _f64(boxes, "gt boxes", 4),
        label_index,
        _bool(crowd, "gt iscrowd", n),
        _bool(ignore, "gt ignore", n),
        None if area is None else _f64(_np.asarray(area, dtype=_np.float64), "gt area").reshape(-1),
        names,
        "gt",
    )


def _predictions(predictions, gt, class_names, drop_unknown):
    if isinstance(predictions, PredictionSet):
        return predictions
    if isinstance(predictions, _Mapping) and not _is_columns(predictions, _PRED_COLUMNS):
        index = {k: i for i, k in enumerate(gt.keys)}
        images, boxes, scores, labels, counts = [], [], [], [], []
        for k, v in predictions.items():
            b, s, cls = _per_image_pred(v, f"predictions[{k!r}]")
            if s.shape[0] != b.shape[0]:
                raise ValueError(f"predictions[{k!r}]: {b.shape[0]} boxes but {s.shape[0]} scores")
            i = index.get(str(k))
            if i is None:
                if drop_unknown:
                    continue
                raise ValueError(
                    f"predictions: image {str(k)!r} is not in the ground truth (every prediction key must be a "
                    "ground-truth key; drop_unknown=True drops them)"
                )
            images.append(_np.full(b.shape[0], i, dtype=_np.int64))
            boxes.append(b)
            scores.append(s)
            labels.append(cls)
            counts.append(b.shape[0])
        image = _np.concatenate(images) if images else _np.zeros(0, dtype=_np.int64)
        box = _np.concatenate(boxes) if boxes else _np.zeros((0, 4))
        score = _np.concatenate(scores) if scores else _np.zeros(0)
        label = _concat_optional(labels, counts, "prediction labels", fill=None)
    elif _is_columns(predictions, _PRED_COLUMNS):
        image = _i64(predictions["image"], "predictions image")
        box = _f64(predictions["boxes"], "predictions boxes", 4)
        score = _f64(predictions.get("scores", _np.ones(box.shape[0])), "predictions scores").reshape(-1)
        label = predictions.get("labels")
    else:
        m = _np.asarray(predictions)
        if m.size == 0:
            m = m.reshape(0, 6)
        if m.ndim != 2 or m.shape[1] not in (6, 7):
            raise ValueError(
                "predictions: expected a per-image mapping, flat columns, or an (N, 6) / (N, 7) array, "
                f"found shape {m.shape}"
            )
        image = _i64(m[:, 0], "predictions image")
        box = _f64(m[:, 1:5], "predictions boxes", 4)
        score = _f64(m[:, 5], "predictions scores")
        label = m[:, 6] if m.shape[1] == 7 else None
    label_index, names = _labels(label, class_names, "prediction labels")
    return _avdet.predictions_from_arrays(gt, image, box, score, label_index, names, "predictions")


def _sets(gt, predictions, images, class_names, drop_unknown):
    built = _ground_truth(gt, images, class_names)
    if isinstance(built, tuple):  # flat: the images come from indices
        image, boxes, labels, crowd, ignore, area = built
        if isinstance(predictions, PredictionSet):
            raise ValueError("predictions: a PredictionSet belongs to the ground truth it was read against")
        pred_image = _flat_pred_images(predictions)
        largest = max(
            int(image.max()) if image.size else -1, int(pred_image.max()) if pred_image.size else -1
        )
        if images is None:
            keys = largest + 1  # the keys "0", "1", ... made by the module
        elif isinstance(images, (int, _np.integer)):
            keys = int(images)
        else:
            keys = images if isinstance(images, list) and all(type(k) is str for k in images) else [
                str(k) for k in images]
        built = _gt_set(keys, image, boxes, labels, crowd, ignore, area, class_names)
    return built, _predictions(predictions, built, class_names, drop_unknown)


def _flat_pred_images(predictions):
    if isinstance(predictions, _Mapping) and _is_columns(predictions, _PRED_COLUMNS):
        return _i64(predictions["image"], "predictions image")
    if isinstance(predictions, _Mapping):
        raise ValueError("predictions: a per-image mapping needs a per-image mapping of ground truth")
    m = _np.asarray(predictions)
    if m.size == 0:
        return _np.zeros(0, dtype=_np.int64)
    if m.ndim != 2 or m.shape[1] not in (6, 7):
        raise ValueError(f"predictions: expected an (N, 6) / (N, 7) array, found shape {m.shape}")
    return _i64(m[:, 0], "predictions image")


def evaluate(
    gt,
    predictions,
    iou=(0.1, 0.2, 0.3),
    protocol="coco",
    classes=None,
    per_class=False,
    cd_min_score=0.5,
    splits=None,
    *,
    images=None,
    class_names=None,
    max_dets=100,
    coco_summary=False,
    drop_unknown=False,
    curves=True,
    full_curves=False,
    threads=0,
    errors=False,
    errors_iou=None,
    background_iou=None,
    static=None,
):
    """Score predictions against ground truth held in memory; returns a :class:`Result`.

    gt, predictions: see the module's documentation (per-image mappings, flat
        arrays, or the sets read_ground_truth / read_predictions return).
    iou: IoU thresholds of the AP figures, each in (0, 1]; a sequence or the
        CLI's text ("0.1,0.2,0.3", "0.5:0.95:0.05").
    protocol: "coco" (pycocotools' COCOeval: 101-point interpolated AP, greedy
        matching by score, maxDets, crowd regions), "voc" (VOC 2010+ all-point
        AP) or "voc11" (VOC 2007 11-point).
    classes: class ids or names to keep, pooled into one class and matched
        class-agnostically (the paper's single "vehicle"); None: every box.
    per_class: evaluate each selected class (every class, without `classes`)
        on its own; the split's figures are the means over classes with
        ground truth in the split.
    cd_min_score: CD takes predictions with score >= this (default 0.5).
    splits: None (one split "full"), a splits file's path, or a mapping
        split name -> scene patterns (shell globs over the keys' directory part).
    images: flat arrays only: the image keys by index, or their number.
    class_names: names of integer class ids (sequence by id, or mapping).
    max_dets: coco only: predictions kept per image, highest scores first (0: all).
    coco_summary: also COCOeval.summarize()'s twelve figures (under "coco_summary").
    drop_unknown: drop predictions whose image is not in the ground truth.
    curves, full_curves: keep precision/recall curves (at the protocol's
        points, or every point).
    threads: threads of the per-image stage (0: one per hardware thread).
    errors: the error breakdown per split (TIDE's types, under
        ``result["splits"][split]["errors"]``: "ap", "dAP" and "counts" by
        type); errors_iou: its foreground IoU (default: the first of `iou`);
        background_iou: its background IoU (default: the lower of 0.1 and
        half the foreground IoU); static: a ground-truth file of static
        vehicles, keyed as `gt`, for the "static" type. Any of the three asks
        for the breakdown.

    Runs without the GIL. Raises ValueError for bad input or options.
    """
    options = _options(
        iou, protocol, classes, per_class, cd_min_score, splits, max_dets, coco_summary, curves, full_curves,
        threads, class_names, drop_unknown=drop_unknown, errors=errors, errors_iou=errors_iou,
        background_iou=background_iou, static=static,
    )
    gt_set, pred_set = _sets(gt, predictions, images, class_names, drop_unknown)
    return Result(_avdet.evaluate_sets(gt_set, pred_set, options))


def _check_readable(path, what):
    path = _os.fsdecode(path)
    if not _os.path.isdir(path):
        with open(path, "rb"):
            pass
    elif not _os.access(path, _os.R_OK | _os.X_OK):
        raise PermissionError(13, f"{what}: cannot read the directory", path)
    return path


def score(
    gt_path,
    pred_path,
    iou=(0.1, 0.2, 0.3),
    protocol="coco",
    classes=None,
    per_class=False,
    cd_min_score=0.5,
    splits=None,
    *,
    yolo_names=None,
    images_dir=None,
    pred_categories=None,
    max_dets=100,
    coco_summary=False,
    drop_unknown=False,
    curves=True,
    full_curves=False,
    threads=0,
    errors=False,
    errors_iou=None,
    background_iou=None,
    static=None,
):
    """Score a predictions file against a ground-truth file, as ``avdet score`` does.

    gt_path: COCO JSON, a VOC XML directory or a YOLO labels directory
        (yolo_names: its data.yaml / names file; images_dir: its images).
    pred_path: COCO results JSON (Ultralytics, detectron2, ...) or a directory
        of YOLO prediction files.
    pred_categories: names of the predictions' category ids: "gt",
        "ultralytics", "yolov5", "coco", "coco80", "ultralytics:NAMES",
        "yolov5:NAMES" or a categories file (default as the CLI's
        --pred-categories: "ultralytics" for a results file against YOLO
        labels).
    The other options are evaluate()'s; classes are names here. The result
    equals the CLI's JSON for the same options, bit for bit.
    """
    gt_path = _check_readable(gt_path, "ground truth")
    pred_path = _check_readable(pred_path, "predictions")
    options = _options(
        iou, protocol, classes, per_class, cd_min_score, splits, max_dets, coco_summary, curves, full_curves,
        threads, None, drop_unknown=drop_unknown, pred_categories=pred_categories, gt_name=gt_path,
        pred_name=pred_path, errors=errors, errors_iou=errors_iou, background_iou=background_iou, static=static,
    )
    if options["splits_path"]:
        _check_readable(options["splits_path"], "splits")
    return Result(
        _avdet.score_files(
            gt_path,
            pred_path,
            "" if yolo_names is None else _os.fsdecode(yolo_names),
            "" if images_dir is None else _os.fsdecode(images_dir),
            options,
        )
    )


def read_ground_truth(path, *, yolo_names=None, images_dir=None):
    """Read ground truth in any format the CLI reads; returns a GroundTruthSet.

    Its ``keys``, ``ids``, ``sizes`` and ``class_names`` describe the images
    and classes; ``arrays()`` gives the boxes as flat columns. Pass it to
    evaluate() as ``gt``.
    """
    path = _check_readable(path, "ground truth")
    return _avdet.read_ground_truth(
        path,
        "" if yolo_names is None else _os.fsdecode(yolo_names),
        "" if images_dir is None else _os.fsdecode(images_dir),
    )


def read_predictions(path, gt, *, pred_categories=None, drop_unknown=False):
    """Read predictions (COCO results JSON or YOLO prediction files) against `gt`.

    gt: the GroundTruthSet of read_ground_truth (image ids and keys resolve
    against it). Category ids are named by pred_categories as in score();
    without one, a file whose ids the default naming refuses is read
    unlabelled, as the CLI reads it: evaluate() scores it pooled and refuses
    it, with the naming's message, when classes or per_class are asked for.
    Returns a PredictionSet for evaluate(gt, predictions); ``arrays()`` gives
    the boxes as flat columns, image by image.
    """
    path = _check_readable(path, "predictions")
    if not isinstance(gt, GroundTruthSet):
        raise ValueError("gt: expected the GroundTruthSet of read_ground_truth")
    return _avdet.read_predictions(path, gt, "" if pred_categories is None else str(pred_categories), drop_unknown)


class Evaluator:
    """Scoring image by image, for a validation loop that never holds every prediction.

        ev = avdet.Evaluator(iou=(0.1, 0.2, 0.3))
        for key, gt_boxes, boxes, scores in loader:
            ev.add(key, gt_boxes, boxes, scores)
        ev.result()["full"]["AP@0.1"]

    result() equals evaluate() on the same images in the order added (the
    per-image measurements are kept and merged, never the predictions).
    Options are evaluate()'s; coco_summary needs every prediction at once and
    is not available here.
    """

    def __init__(
        self,
        iou=(0.1, 0.2, 0.3),
        protocol="coco",
        classes=None,
        per_class=False,
        cd_min_score=0.5,
        splits=None,
        *,
        class_names=None,
        max_dets=100,
        curves=True,
        full_curves=False,
    ):
        self._class_names = class_names
        self._seen = {}  # class name -> order key
        options = _options(
            iou, protocol, classes, per_class, cd_min_score, splits, max_dets, False, curves, full_curves, 1,
            class_names,
        )
        self._core = _avdet.Evaluator(options)

    def __len__(self):
        return len(self._core)

    def add(self, image_key, gt_boxes, pred_boxes, scores, *, gt_labels=None, pred_labels=None,
            gt_iscrowd=None, gt_ignore=None, gt_area=None):
        """Add one image: its ground-truth boxes (k, 4), predicted boxes (m, 4) and scores (m,).

        Boxes are [x, y, w, h] in pixels; labels are class ids or names (as
        evaluate()'s); each image key once. Raises ValueError for bad input.
        """
        if isinstance(image_key, bool) or not isinstance(image_key, (str, int, _np.integer)):
            raise ValueError(f"image_key: expected a str (or an int), found {type(image_key).__name__}")
        key = str(image_key)
        if not key:
            raise ValueError("image_key: expected a non-empty image key")
        g = _f64(gt_boxes, f"gt[{key!r}] boxes", 4)
        p = _f64(pred_boxes, f"predictions[{key!r}] boxes", 4)
        s = _f64(scores, f"predictions[{key!r}] scores").reshape(-1)
        gl, gnames = _labels(gt_labels, self._class_names, f"gt[{key!r}] labels", self._seen)
        pl, pnames = _labels(pred_labels, self._class_names, f"predictions[{key!r}] labels", self._seen)
        n = g.shape[0]
        area = None if gt_area is None else _f64(gt_area, f"gt[{key!r}] area").reshape(-1)
        self._core.add(
            key, g, gl, _bool(gt_iscrowd, f"gt[{key!r}] iscrowd", n), _bool(gt_ignore, f"gt[{key!r}] ignore", n),
            area, gnames, p, s, pl, pnames,
        )

    def result(self):
        """The figures over every image added so far (a :class:`Result`)."""
        return Result(self._core.result(sorted(self._seen, key=lambda n: self._seen[n])))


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


def volume_heuristic(
    wav_path,
    times_s,
    *,
    window_s=1.0,
    measure="rms",
    channels=None,
    positive_fraction=0.15,
    negative_fraction=0.15,
    snr_db=None,
    seed=0,
    has_vehicle=None,
):
    """The paper's volume heuristic over one recording (Sec. III-B).

    For each time in `times_s` (seconds from the recording's start, e.g. the
    image timestamps), the volume V of the window of `window_s` seconds
    centred on it (per channel RMS, mean absolute value or peak, averaged over
    `channels`, default all), divided by the recording's maximum magnitude V0;
    the loudest `positive_fraction` of the images are "positive", the quietest
    `negative_fraction` "negative", the rest "inconclusive". snr_db adds white
    Gaussian noise at that SNR per channel (``avdet noise``'s definition),
    seeded by `seed`. With has_vehicle (one bool per time) the precision of
    the labels is measured as ``avdet heuristic`` does.
    Returns a dict: volume, ratio (arrays), max_magnitude, labels,
    positive_threshold, negative_threshold, sample_rate, channels, [precision].
    """
    path = _check_readable(wav_path, "audio")
    times = [float(t) for t in _np.asarray(times_s, dtype=_np.float64).reshape(-1)]
    hv = None if has_vehicle is None else [bool(v) for v in _np.asarray(has_vehicle).reshape(-1)]
    return _avdet.volume_heuristic(
        path, times, float(window_s), str(measure), [] if channels is None else [int(c) for c in channels],
        float(positive_fraction), float(negative_fraction), None if snr_db is None else float(snr_db), int(seed), hv,
    )

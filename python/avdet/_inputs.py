"""Inputs of evaluate(): per-image mappings, flat arrays or columns, turned into the
C++ sets, with the CLI's checks and messages."""

import os as _os
from collections.abc import Mapping as _Mapping

import numpy as _np

from . import _avdet

_GT_COLUMNS = {"image", "boxes", "labels", "iscrowd", "ignore", "area"}
_PRED_COLUMNS = {"image", "boxes", "scores", "labels"}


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
    if isinstance(gt, _avdet.GroundTruthSet):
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
    if isinstance(predictions, _avdet.PredictionSet):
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
        if isinstance(predictions, _avdet.PredictionSet):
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


def _check_readable(path, what):
    path = _os.fsdecode(path)
    if not _os.path.isdir(path):
        with open(path, "rb"):
            pass
    elif not _os.access(path, _os.R_OK | _os.X_OK):
        raise PermissionError(13, f"{what}: cannot read the directory", path)
    return path

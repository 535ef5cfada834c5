"""Scoring: evaluate() in memory, score() on files, the readers, and Evaluator for a
validation loop."""

import json as _json
import os as _os
from collections.abc import Mapping as _Mapping

import numpy as _np

from . import _avdet
from ._inputs import _bool, _check_readable, _class_name, _f64, _labels, _sets
from ._results import Result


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
    if not isinstance(gt, _avdet.GroundTruthSet):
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


# Public as avdet.<name> (reprs, pickles and help name the package).
for _public in (evaluate, score, read_ground_truth, read_predictions, Evaluator,):
    _public.__module__ = "avdet"
del _public

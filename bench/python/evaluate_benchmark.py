"""avdet.evaluate from Python against the CLI, on the 50,000-image case.

    PYTHONPATH=build/python python3 bench/python/evaluate_benchmark.py [--build build] [--images 50000]

The case is bench/make_large_case's (2 ground-truth boxes and 4 predictions
per image), written once into <build>/bench-data/python-<images>/. Timed,
best and median of --repeat runs, one process, curves off (as the CLI's
BM_Evaluate):

  evaluate(arrays)   avdet.evaluate on flat NumPy columns: conversion to the
                     C++ sets, evaluation, the result document
  evaluate(sets)     avdet.evaluate on the sets read_ground_truth and
                     read_predictions return: the CLI's evaluation stage
                     (ScoreSets) and the result document
  evaluator          avdet.Evaluator, image by image (a validation loop)
  cli process        `avdet score` as a process: reading, evaluation, report
  pycocotools        loadRes + evaluate + accumulate, when importable; else
                     the figure recorded in bench/peers.json

Prints a table and writes JSON (--out) with the figures; timing never fails.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import avdet


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(root, "build"))
    parser.add_argument("--images", type=int, default=50000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()

    case = os.path.join(args.build, "bench-data", f"python-{args.images}")
    gt_path, pred_path = os.path.join(case, "gt.json"), os.path.join(case, "pred.json")
    if not (os.path.exists(gt_path) and os.path.exists(pred_path)):
        subprocess.check_call([os.path.join(args.build, "bench", "make_large_case"), case, str(args.images),
                               str(2 * args.images), str(4 * args.images)])
    with open(gt_path) as f:
        gt = json.load(f)
    with open(pred_path) as f:
        preds = json.load(f)
    ids = sorted(i["id"] for i in gt["images"])
    index = {i: k for k, i in enumerate(ids)}
    keys = [str(i) for i in ids]
    anns = gt["annotations"]
    g = {"image": np.array([index[a["image_id"]] for a in anns], dtype=np.int64),
         "boxes": np.array([a["bbox"] for a in anns], dtype=np.float64),
         "iscrowd": np.array([a.get("iscrowd", 0) for a in anns], dtype=bool),
         "area": np.array([a["area"] for a in anns], dtype=np.float64)}
    p = {"image": np.array([index[d["image_id"]] for d in preds], dtype=np.int64),
         "boxes": np.array([d["bbox"] for d in preds], dtype=np.float64),
         "scores": np.array([d["score"] for d in preds], dtype=np.float64)}
    gt_set = avdet.read_ground_truth(gt_path)
    pred_set = avdet.read_predictions(pred_path, gt_set)

    figures = {}
    arrays = avdet.evaluate(g, p, images=keys, curves=False)
    sets = avdet.evaluate(gt_set, pred_set, curves=False)
    assert arrays.to_dict()["splits"] == sets.to_dict()["splits"], "arrays and sets disagree"
    figures["evaluate(arrays)"] = timed(lambda: avdet.evaluate(g, p, images=keys, curves=False), args.repeat)
    figures["evaluate(sets)"] = timed(lambda: avdet.evaluate(gt_set, pred_set, curves=False), args.repeat)

    per_image_gt = np.split(g["boxes"], np.searchsorted(g["image"], np.arange(1, len(keys))))
    order = np.argsort(p["image"], kind="stable")
    pi, pb, ps = p["image"][order], p["boxes"][order], p["scores"][order]
    cuts = np.searchsorted(pi, np.arange(1, len(keys)))
    per_image_boxes, per_image_scores = np.split(pb, cuts), np.split(ps, cuts)

    def incremental():
        ev = avdet.Evaluator(curves=False)
        for k, gb, b, s in zip(keys, per_image_gt, per_image_boxes, per_image_scores):
            ev.add(k, gb, b, s)
        return ev.result()

    figures["evaluator"] = timed(incremental, max(1, args.repeat // 2))
    binary = os.path.join(args.build, "avdet")
    figures["cli process"] = timed(
        lambda: subprocess.run([binary, "score", "--gt", gt_path, "--pred", pred_path, "--format", "json",
                                "--no-curves"], check=True, capture_output=True), args.repeat)
    try:
        from pycocotools.coco import COCO
        from pycocotools.cocoeval import COCOeval

        def coco():
            ground = COCO(gt_path)
            e = COCOeval(ground, ground.loadRes(pred_path), "bbox")
            e.params.iouThrs = np.array([0.1, 0.2, 0.3])
            e.evaluate()
            e.accumulate()

        figures["pycocotools"] = timed(coco, 1)
        pycocotools = "measured"
    except ImportError:
        with open(os.path.join(root, "bench", "peers.json")) as f:
            peers = json.load(f)["peers"]
        recorded = next(x["peer_seconds"] for x in peers if x["peer_name"].startswith("pycocotools"))
        figures["pycocotools"] = (recorded, recorded)
        pycocotools = "recorded in bench/peers.json (not importable here)"

    print(f"{args.images} images, {len(anns)} ground-truth boxes, {len(preds)} predictions; best / median of "
          f"{args.repeat} (seconds)")
    for name, (best, median) in figures.items():
        print(f"  {name:18s} {best:8.4f} {median:8.4f}")
    ratio = figures["evaluate(arrays)"][1] / figures["evaluate(sets)"][1]
    print(f"  evaluate(arrays) / evaluate(sets) (the CLI's evaluation stage): {ratio:.2f}x")
    print(f"  pycocotools: {pycocotools}; evaluate(arrays) is "
          f"{figures['pycocotools'][1] / figures['evaluate(arrays)'][1]:.0f}x faster")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"images": args.images, "seconds": {k: {"best": b, "median": m} for k, (b, m) in figures.items()},
                       "pycocotools": pycocotools}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

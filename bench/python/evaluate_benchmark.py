"""avdet.evaluate from Python against the CLI, on the 50,000-image case.

    PYTHONPATH=build/python python3 bench/python/evaluate_benchmark.py [--build build] [--images 50000]

The case is bench/make_large_case's (2 ground-truth boxes and 4 predictions
per image), written once into <build>/bench-data/python-<images>/. Timed,
best and median of --repeat runs, one process, curves off (as the CLI's
BM_Evaluate):

  evaluate(arrays)   avdet.evaluate on flat NumPy columns: conversion to the
                     C++ sets, evaluation, the result document; "keys" also
                     names the 50,000 images by a list of str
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
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()

    case = os.path.join(args.build, "bench-data", f"python-{args.images}")
    gt_path, pred_path = os.path.join(case, "gt.json"), os.path.join(case, "pred.json")
    if not (os.path.exists(gt_path) and os.path.exists(pred_path)):
        subprocess.check_call([os.path.join(args.build, "bench", "make_large_case"), case, str(args.images),
                               str(2 * args.images), str(4 * args.images)])
    gt_set = avdet.read_ground_truth(gt_path)
    pred_set = avdet.read_predictions(pred_path, gt_set)
    # The same boxes as flat NumPy columns (image by image, file order within
    # each), as a training loop holds them.
    ga, pa = gt_set.arrays(), pred_set.arrays()
    g = {"image": ga["image"], "boxes": ga["boxes"], "iscrowd": ga["iscrowd"]}
    p = {"image": pa["image"], "boxes": pa["boxes"], "scores": pa["scores"]}
    keys = gt_set.keys
    num_gt, num_pred = len(g["image"]), len(p["image"])

    figures = {}
    arrays = avdet.evaluate(g, p, curves=False)
    sets = avdet.evaluate(gt_set, pred_set, curves=False)
    assert arrays.to_dict()["splits"] == sets.to_dict()["splits"], "arrays and sets disagree"
    figures["evaluate(arrays)"] = timed(lambda: avdet.evaluate(g, p, curves=False), args.repeat)
    figures["evaluate(arrays, keys)"] = timed(lambda: avdet.evaluate(g, p, images=keys, curves=False), args.repeat)
    figures["evaluate(sets)"] = timed(lambda: avdet.evaluate(gt_set, pred_set, curves=False), args.repeat)

    per_image_gt = np.split(g["boxes"], np.searchsorted(g["image"], np.arange(1, len(keys))))
    cuts = np.searchsorted(p["image"], np.arange(1, len(keys)))
    per_image_boxes, per_image_scores = np.split(p["boxes"], cuts), np.split(p["scores"], cuts)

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

    print(f"{args.images} images, {num_gt} ground-truth boxes, {num_pred} predictions; best / median of "
          f"{args.repeat} (seconds)")
    for name, (best, median) in figures.items():
        print(f"  {name:22s} {best:8.4f} {median:8.4f}")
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

"""The Python package against the CLI: every conformance case, scored from
files (avdet.score) and from arrays (avdet.evaluate), equals `avdet score
--format json` bit for bit; the incremental evaluator equals the batch one;
bad inputs raise with the file or row named.

Run by CTest (Python.Pytest) with PYTHONPATH=<build>/python, AVDET_BINARY
and AVDET_TEST_DATA_DIR set.
"""

import json
import math
import os
import shutil
import struct
import subprocess
import wave

import numpy as np
import pytest

import avdet

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.environ.get("AVDET_TEST_DATA_DIR", os.path.join(ROOT, "tests", "data"))
BINARY = os.environ.get("AVDET_BINARY", os.path.join(ROOT, "build", "avdet"))

CONFORMANCE = sorted(
    d for d in os.listdir(os.path.join(DATA, "conformance"))
    if os.path.exists(os.path.join(DATA, "conformance", d, "expected.json"))
)
MULTICLASS = sorted(
    d for d in os.listdir(os.path.join(DATA, "multiclass"))
    if d.startswith("mc_") and os.path.exists(os.path.join(DATA, "multiclass", d, "expected.json"))
)


def cli_json(args, may_fail=False):
    out = subprocess.run([BINARY, "score", "--format", "json", *args], capture_output=True, text=True)
    if may_fail and out.returncode != 0:
        return None
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def kwargs_of(args):
    """`avdet score` options -> avdet.score keyword arguments."""
    kw, i = {}, 0
    names = {
        "--iou": "iou", "--protocol": "protocol", "--pred-categories": "pred_categories",
        "--yolo-names": "yolo_names", "--images": "images_dir", "--splits": "splits",
        "--max-dets": "max_dets", "--cd-min-score": "cd_min_score",
    }
    while i < len(args):
        a = args[i]
        if a == "--classes":
            kw["classes"] = args[i + 1].split(",")
            i += 2
        elif a == "--per-class":
            kw["per_class"] = True
            i += 1
        elif a == "--coco-summary":
            kw["coco_summary"] = True
            i += 1
        elif a == "--drop-unknown":
            kw["drop_unknown"] = True
            i += 1
        elif a in names:
            value = args[i + 1]
            if a == "--max-dets":
                value = int(value)
            elif a == "--cd-min-score":
                value = float(value)
            kw[names[a]] = value
            i += 2
        else:
            raise AssertionError(f"option {a} has no keyword here")
    return kw


def coco_arrays(gt_path, pred_path):
    """A COCO ground truth and results file as flat arrays, images in id order."""
    with open(gt_path) as f:
        gt = json.load(f)
    with open(pred_path) as f:
        preds = json.load(f)
    ids = sorted(image["id"] for image in gt["images"])
    index = {i: k for k, i in enumerate(ids)}
    names = {c["id"]: c["name"] for c in gt.get("categories", [])}
    anns = gt["annotations"]
    g = {
        "image": np.array([index[a["image_id"]] for a in anns], dtype=np.int64),
        "boxes": np.array([a["bbox"] for a in anns], dtype=np.float64).reshape(-1, 4),
        "labels": np.array([a["category_id"] for a in anns], dtype=np.int64),
        "iscrowd": np.array([a.get("iscrowd", 0) for a in anns], dtype=bool),
    }
    if anns and all("area" in a for a in anns):
        g["area"] = np.array([a["area"] for a in anns], dtype=np.float64)
    p = {
        "image": np.array([index[d["image_id"]] for d in preds], dtype=np.int64),
        "boxes": np.array([d["bbox"] for d in preds], dtype=np.float64).reshape(-1, 4),
        "scores": np.array([d["score"] for d in preds], dtype=np.float64),
        "labels": np.array([d.get("category_id", 1) for d in preds], dtype=np.int64),
    }
    return g, p, [str(i) for i in ids], names


def splits_only(document):
    """What two runs over different inputs (files, arrays) share."""
    return {k: v for k, v in document.items() if k != "inputs"}


@pytest.mark.parametrize("case", CONFORMANCE)
@pytest.mark.parametrize("protocol", ["coco", "voc", "voc11"])
def test_conformance_case_from_files_and_arrays(case, protocol):
    d = os.path.join(DATA, "conformance", case)
    gt, pred = os.path.join(d, "gt_coco.json"), os.path.join(d, "pred.json")
    for min_score in (0.0, 0.5):
        args = ["--gt", gt, "--pred", pred, "--protocol", protocol, "--cd-min-score", str(min_score)]
        expected = cli_json(args)
        from_files = avdet.score(gt, pred, protocol=protocol, cd_min_score=min_score)
        assert from_files.to_dict() == expected
        g, p, keys, names = coco_arrays(gt, pred)
        from_arrays = avdet.evaluate(g, p, protocol=protocol, cd_min_score=min_score, images=keys,
                                     class_names=names)
        assert splits_only(from_arrays.to_dict()) == splits_only(expected)
    # The reference evaluators' figures (pycocotools, VOC all-point / 11-point).
    with open(os.path.join(d, "expected.json")) as f:
        reference = json.load(f)
    result = avdet.score(gt, pred, protocol=protocol)
    for t, by in reference["by_iou"].items():
        ap = result["full"]["AP@" + t]
        key = "coco" if protocol == "coco" else protocol
        assert ap == pytest.approx(by[key]["AP"], abs=1e-9)


@pytest.mark.parametrize("case", CONFORMANCE)
def test_conformance_voc_form(case):
    d = os.path.join(DATA, "conformance", case)
    if not os.path.isdir(os.path.join(d, "voc")):
        pytest.skip("no VOC form")
    gt, pred = os.path.join(d, "voc"), os.path.join(d, "pred_keys.json")
    args = ["--gt", gt, "--pred", pred, "--protocol", "voc"]
    assert avdet.score(gt, pred, protocol="voc").to_dict() == cli_json(args)


@pytest.mark.parametrize("case", MULTICLASS)
def test_multiclass_case(case):
    d = os.path.join(DATA, "multiclass", case)
    with open(os.path.join(d, "expected.json")) as f:
        expected = json.load(f)
    def resolved(args):  # file arguments are relative to the case
        return [os.path.join(d, a) if os.path.exists(os.path.join(d, a)) else a for a in args]

    compared_arrays = 0
    for name, run in expected["results"].items():
        run_args = resolved(run["args"])
        for form in expected["ground_truth_forms"]:
            form_args = resolved(form["args"])
            gt, pred = os.path.join(d, form["gt"]), os.path.join(d, form["pred"])
            args = ["--gt", gt, "--pred", pred, *form_args, *run_args]
            reference = cli_json(args)
            kw = kwargs_of(form_args + run_args)
            assert avdet.score(gt, pred, **kw).to_dict() == reference, (name, form)
        # From arrays, classes named by the ground truth's categories (the
        # CLI's default for COCO ground truth).
        if any(a == "--pred-categories" for a in run["args"]):
            continue
        gt, pred = os.path.join(d, "gt_coco.json"), os.path.join(d, "pred.json")
        reference = cli_json(["--gt", gt, "--pred", pred, *run_args], may_fail=True)
        if reference is None:
            continue  # the case's own predictions files are other ones
        kw = kwargs_of(run_args)
        g, p, keys, names = coco_arrays(gt, pred)
        if not set(p["labels"].tolist()) <= set(names):
            continue  # predictions with ids the ground truth does not name
        got = avdet.evaluate(g, p, images=keys, class_names=names, **kw).to_dict()
        assert splits_only(got)["splits"] == reference["splits"], name
        assert got["options"] == reference["options"]
        compared_arrays += 1
    print(f"{case}: {compared_arrays} of {len(expected['results'])} runs also compared from arrays")


def per_image_mappings(g, p, keys):
    gt = {k: {"boxes": g["boxes"][g["image"] == i], "labels": g["labels"][g["image"] == i],
              "iscrowd": g["iscrowd"][g["image"] == i]} for i, k in enumerate(keys)}
    preds = {k: {"boxes": p["boxes"][p["image"] == i], "scores": p["scores"][p["image"] == i],
                 "labels": p["labels"][p["image"] == i]} for i, k in enumerate(keys)}
    return gt, preds


@pytest.mark.parametrize("case", CONFORMANCE + ["multiclass/mc_01_tiny", "multiclass/mc_07_ties"])
@pytest.mark.parametrize("protocol", ["coco", "voc"])
def test_incremental_equals_batch(case, protocol):
    d = os.path.join(DATA, case if "/" in case else os.path.join("conformance", case))
    g, p, keys, names = coco_arrays(os.path.join(d, "gt_coco.json"), os.path.join(d, "pred.json"))
    gt, preds = per_image_mappings(g, p, keys)
    for kw in ({}, {"per_class": True}, {"classes": [sorted(names.values())[0]]}):
        batch = avdet.evaluate(gt, preds, protocol=protocol, class_names=names, **kw)
        ev = avdet.Evaluator(protocol=protocol, class_names=names, **kw)
        for k in keys:
            ev.add(k, gt[k]["boxes"], preds[k]["boxes"], preds[k]["scores"], gt_labels=gt[k]["labels"],
                   pred_labels=preds[k]["labels"], gt_iscrowd=gt[k]["iscrowd"])
        assert len(ev) == len(keys)
        assert ev.result().to_dict()["splits"] == batch.to_dict()["splits"], kw


def test_flat_forms_agree_and_read_in_place():
    rng = np.random.default_rng(5)
    n_img = 40
    g = np.column_stack([rng.integers(0, n_img, 120), rng.uniform(0, 500, (120, 2)), rng.uniform(5, 80, (120, 2))])
    p = np.column_stack([rng.integers(0, n_img, 300), rng.uniform(0, 500, (300, 2)), rng.uniform(5, 80, (300, 2)),
                         rng.uniform(0, 1, 300)])
    matrix = avdet.evaluate(g, p, images=n_img)
    columns = avdet.evaluate({"image": g[:, 0].astype(np.int64), "boxes": np.ascontiguousarray(g[:, 1:5])},
                             {"image": p[:, 0].astype(np.int64), "boxes": np.ascontiguousarray(p[:, 1:5]),
                              "scores": np.ascontiguousarray(p[:, 5])}, images=n_img)
    assert matrix.to_dict() == columns.to_dict()
    keys = [str(i) for i in range(n_img)]
    mapping = avdet.evaluate({k: g[g[:, 0] == i, 1:5] for i, k in enumerate(keys)},
                             {k: p[p[:, 0] == i, 1:6] for i, k in enumerate(keys)})
    # The mapping orders predictions image by image; ties aside, the same figures.
    assert mapping["full"]["AP@0.1"] == pytest.approx(matrix["full"]["AP@0.1"], abs=1e-12)
    assert mapping["full"]["CD"] == matrix["full"]["CD"]
    assert isinstance(matrix.curve("full", 0.1)["precision"], np.ndarray)
    assert matrix.per_image["TP"].shape == (n_img, 3)


def test_splits_by_scene_and_torch_style_inputs():
    gt = {"street01/img_0": [[10, 10, 40, 40]], "street02_handheld/img_0": [[50, 50, 30, 30]]}
    preds = {"street01/img_0": [[11, 11, 40, 40, 0.9]], "street02_handheld/img_0": [[0, 0, 5, 5, 0.8]]}
    r = avdet.evaluate(gt, preds, splits={"full": ["*"], "dynamic": ["*handheld*"]})
    assert r["full"]["images"] == 2 and r["dynamic"]["images"] == 1
    assert r["dynamic"]["AP@0.1"] == 0.0
    assert list(r) == ["full", "dynamic"]


def test_heatmap_to_boxes_matches_the_cli_path(tmp_path):
    heat = np.zeros((40, 120), dtype=np.float32)
    heat[10:20, 30:50] = 0.9
    heat[25:35, 90:100] = 0.7
    heat[0:2, 0:2] = 0.4  # below the threshold
    boxes, scores = avdet.heatmap_to_boxes(heat, (1200, 400))
    assert boxes.shape == (2, 4)
    order = np.argsort(boxes[:, 0])
    # The heatmap is resized to the image (bilinear), so edges move by a pixel or two.
    assert np.allclose(boxes[order][0], [300, 100, 200, 100], atol=3)
    assert scores[order].tolist() == pytest.approx([0.9, 0.7], abs=1e-6)
    as_uint8 = avdet.heatmap_to_boxes((heat * 255).round().astype(np.uint8), (1200, 400))
    assert as_uint8[0].shape == (2, 4)
    with pytest.raises(ValueError, match="2-D"):
        avdet.heatmap_to_boxes(np.zeros((2, 2, 2)), (10, 10))
    with pytest.raises(ValueError, match="float32"):
        avdet.heatmap_to_boxes(np.zeros((2, 2), dtype=np.complex64), (10, 10))


def write_wav(path, channels, rate=8000):
    data = np.clip(np.stack(channels, axis=1), -1, 1)
    pcm = (data * 32767).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(pcm.shape[1])
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(pcm.tobytes())


def test_volume_heuristic(tmp_path):
    rate = 8000
    t = np.arange(rate * 10) / rate
    loud = (np.abs(t - 5) < 1).astype(float)  # a vehicle passing at 5 s
    signal = 0.01 * np.sin(2 * math.pi * 440 * t) + 0.5 * loud * np.sin(2 * math.pi * 200 * t)
    wav = tmp_path / "rec.wav"
    write_wav(wav, [signal, signal * 0.8], rate)
    times = np.arange(0.5, 9.6, 0.5)
    has_vehicle = np.abs(times - 5) < 1
    r = avdet.volume_heuristic(wav, times, has_vehicle=has_vehicle)
    assert len(r["labels"]) == len(times)
    assert r["labels"][list(times).index(5.0)] == "positive"
    assert r["precision"]["positive"] == 1.0
    noisy = avdet.volume_heuristic(wav, times, snr_db=0, seed=3, has_vehicle=has_vehicle)
    assert not np.array_equal(noisy["volume"], r["volume"])
    again = avdet.volume_heuristic(wav, times, snr_db=0, seed=3, has_vehicle=has_vehicle)
    assert np.array_equal(noisy["volume"], again["volume"])
    with pytest.raises(ValueError, match="rec.wav"):
        avdet.volume_heuristic(wav, [100.0])


def test_read_sets_round_trip():
    d = os.path.join(DATA, "multiclass", "mc_01_tiny")
    gt = avdet.read_ground_truth(os.path.join(d, "gt_coco.json"))
    preds = avdet.read_predictions(os.path.join(d, "pred.json"), gt)
    assert len(gt) == 5 and set(gt.class_names) == {"car", "bus", "truck"}
    assert len(preds) == 27
    arrays = gt.arrays()
    assert arrays["boxes"].shape == (gt.num_boxes(), 4)
    r = avdet.evaluate(gt, preds, classes=["car"])
    reference = cli_json(["--gt", os.path.join(d, "gt_coco.json"), "--pred", os.path.join(d, "pred.json"),
                          "--classes", "car"])
    assert r.to_dict()["splits"] == reference["splits"]


def test_bad_inputs_raise_with_the_file_or_row_named(tmp_path):
    bad = tmp_path / "pred.json"
    bad.write_text('[{"image_id": 1, "bbox": [0, 0, 1], "score": 0.5}]')
    gt = os.path.join(DATA, "conformance", CONFORMANCE[0], "gt_coco.json")
    with pytest.raises(ValueError, match="pred.json"):
        avdet.score(gt, bad)
    out = subprocess.run([BINARY, "score", "--gt", gt, "--pred", str(bad)], capture_output=True, text=True)
    with pytest.raises(ValueError) as e:
        avdet.score(gt, bad)
    assert str(e.value) in out.stderr
    with pytest.raises(OSError):
        avdet.score(gt, tmp_path / "missing.json")
    with pytest.raises(ValueError, match="row 1"):
        avdet.evaluate({"a": [[0, 0, 1, 1], [0, 0, -1, 1]]}, {"a": np.zeros((0, 5))})
    with pytest.raises(ValueError, match="not in the ground truth"):
        avdet.evaluate({"a": [[0, 0, 1, 1]]}, {"b": [[0, 0, 1, 1, 0.5]]})
    with pytest.raises(ValueError, match="finite score"):
        avdet.evaluate({"a": [[0, 0, 1, 1]]}, {"a": [[0, 0, 1, 1, float("nan")]]})
    with pytest.raises(ValueError, match="protocol"):
        avdet.evaluate({"a": [[0, 0, 1, 1]]}, {"a": [[0, 0, 1, 1, 0.5]]}, protocol="map")
    with pytest.raises(ValueError, match="IoU|iou|threshold"):
        avdet.evaluate({"a": [[0, 0, 1, 1]]}, {"a": [[0, 0, 1, 1, 0.5]]}, iou=[1.5])
    ev = avdet.Evaluator()
    ev.add("a", [[0, 0, 1, 1]], [[0, 0, 1, 1]], [0.5])
    with pytest.raises(ValueError, match="added before"):
        ev.add("a", [[0, 0, 1, 1]], [[0, 0, 1, 1]], [0.5])


def test_bounds_as_the_cli():
    one = {"a": [[0, 0, 1, 1]]}
    pred = {"a": [[0, 0, 1, 1, 0.5]]}
    # Coordinates beyond the readers' +-1e9 pixels, with the row named.
    for big in (2e9, 1e200, -1e200):
        with pytest.raises(ValueError, match=r"row 0: expected a coordinate within \+-1e9 pixels"):
            avdet.evaluate({"a": [[big, 0, 1, 1]]}, pred)
        with pytest.raises(ValueError, match=r"row 0: expected a coordinate within \+-1e9 pixels"):
            avdet.evaluate(one, {"a": [[0, 0, abs(big), 1, 0.5]]})
    # Whole-number options out of the CLI's range: ValueError, not a cast error.
    for bad in (2**63, 2**31, -1):
        with pytest.raises(ValueError, match="max_dets: expected a whole number from 0 to 2147483647"):
            avdet.evaluate(one, pred, max_dets=bad)
        with pytest.raises(ValueError, match="max_dets"):
            avdet.Evaluator(max_dets=bad)
    ev = avdet.Evaluator()
    for key in (None, "", 1.5, b"a", True):
        with pytest.raises(ValueError, match="image_key"):
            ev.add(key, [[0, 0, 1, 1]], [[0, 0, 1, 1]], [0.5])
    for crowd in ([7], [-1], [0.5]):
        with pytest.raises(ValueError, match="iscrowd: expected 0 or 1"):
            ev.add("x", [[0, 0, 1, 1]], [[0, 0, 1, 1]], [0.5], gt_iscrowd=crowd)
        with pytest.raises(ValueError, match="iscrowd: expected 0 or 1"):
            avdet.evaluate({"a": {"boxes": [[0, 0, 1, 1]], "iscrowd": crowd}}, pred)
    assert len(ev) == 0
    ev.add(7, [[0, 0, 1, 1]], [[0, 0, 1, 1]], [0.5], gt_iscrowd=[True])
    assert len(ev) == 1


def test_evaluator_is_safe_across_threads():
    # add() releases the GIL: four threads adding at once must neither crash
    # nor lose an image, and give the figures of one thread adding them all.
    import threading

    threads, calls = 4, 2000
    rng = np.random.default_rng(11)
    images = []
    for t in range(threads):
        for c in range(calls):
            g = rng.uniform(0, 50, (3, 4))
            p = np.concatenate([g[:2] + rng.normal(0, 2, (2, 4)), rng.uniform(0, 50, (1, 4))])
            p[:, 2:] = np.abs(p[:, 2:]) + 1
            g[:, 2:] += 1
            images.append((f"t{t}_{c}", g, p, rng.uniform(0, 1, 3)))
    shared = avdet.Evaluator()
    errors = []

    def work(part):
        try:
            for key, g, p, s in images[part * calls:(part + 1) * calls]:
                shared.add(key, g, p, s)
                len(shared)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    workers = [threading.Thread(target=work, args=(t,)) for t in range(threads)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert not errors
    assert len(shared) == threads * calls
    one = avdet.Evaluator()
    for key, g, p, s in images:
        one.add(key, g, p, s)
    # The pooled order depends on the order of addition only through ties,
    # which random scores do not have.
    assert shared.result().to_dict()["splits"]["full"]["AP@0.1"] == one.result().to_dict()["splits"]["full"]["AP@0.1"]


# --- the tables' files whatever the names -----------------------------------

HOSTILE = [
    "pipe | bar", "line\nbreak", "comma, \"quoted\"", "back\\slash \\", "^caret", "100%", "&#$_{}~",
    "[opt] *star", "<b>html</b>", "tab\there", "Zürn é", "\u03b1-Net",
]


def _markdown_cells(line):
    """The cells of one GFM table row: split at every | not escaped by a backslash."""
    cells, cell, i = [], "", 0
    body = line.strip()
    assert body.startswith("|") and body.endswith("|"), line
    body = body[1:]
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            cell += body[i:i + 2]
            i += 2
            continue
        if c == "|":
            cells.append(cell)
            cell = ""
        else:
            cell += c
        i += 1
    assert cell.strip() == "", line
    return cells


def _tables_fixture(tmp_path, rows, splits=None, columns=None):
    """A 2-image COCO ground truth (one box each), `rows` as manifest rows."""
    gt = {
        "images": [{"id": 1, "file_name": "s/a.jpg", "width": 200, "height": 100},
                   {"id": 2, "file_name": "s/b.jpg", "width": 200, "height": 100}],
        "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [20, 20, 40, 30], "iscrowd": 0},
                        {"id": 2, "image_id": 2, "category_id": 1, "bbox": [100, 40, 50, 40], "iscrowd": 0}],
        "categories": [{"id": 1, "name": "vehicle"}],
    }
    (tmp_path / "gt.json").write_text(json.dumps(gt))
    preds = [{"image_id": 1, "category_id": 1, "bbox": [20, 20, 40, 30], "score": 0.9},
             {"image_id": 2, "category_id": 1, "bbox": [0, 0, 10, 10], "score": 0.8}]
    (tmp_path / "pred.json").write_text(json.dumps(preds))
    # Heatmaps: "good" marks each box, "empty" nothing.
    for name, marks in (("good", True), ("empty", False)):
        d = tmp_path / name / "s"
        d.mkdir(parents=True)
        for key, (x, y, w, h) in (("a", (20, 20, 40, 30)), ("b", (100, 40, 50, 40))):
            hm = np.zeros((100, 200), dtype=np.float32)
            if marks:
                hm[y:y + h, x:x + w] = 1.0
            np.save(str(d / (key + ".npy")), hm)
    manifest = {"table": "teacher", "ground_truth": "gt.json", "rows": rows}
    if splits is not None:
        (tmp_path / "splits.json").write_text(json.dumps({"splits": splits}))
        manifest["splits"] = "splits.json"
    if columns is not None:
        manifest["columns"] = columns
    (tmp_path / "m.json").write_text(json.dumps(manifest))
    return str(tmp_path / "m.json")


def _run_tables(manifest, out):
    return subprocess.run([BINARY, "tables", "--manifest", manifest, "--out", out, "--resamples", "20"],
                          capture_output=True, text=True)


def test_tables_rows_whose_names_a_file_name_merges_keep_their_own_boxes(tmp_path):
    # "Heat A" and "Heat_A", two Greek names: each row its own boxes file
    # and its own figure (before: one file, the first row the second's AP).
    rows = [{"name": "Heat A", "heatmaps": "good"}, {"name": "Heat_A", "heatmaps": "empty"},
            {"name": "\u03b1", "heatmaps": "empty"}, {"name": "\u03b2", "heatmaps": "good"}]
    out = str(tmp_path / "t")
    run = _run_tables(_tables_fixture(tmp_path, rows), out)
    assert run.returncode == 0, run.stderr
    with open(os.path.join(out, "table.json")) as f:
        table = json.load(f)
    ap = {r["name"]: r["splits"]["full"]["AP@0.1"]["value"] for r in table["rows"]}
    assert ap["Heat A"] == pytest.approx(1.0, abs=1e-6) and ap["\u03b2"] == pytest.approx(1.0, abs=1e-6)
    assert ap["Heat_A"] == 0.0 and ap["\u03b1"] == 0.0
    files = sorted(f for f in os.listdir(out) if f.endswith(".heatmap_boxes.json"))
    assert len(files) == 4, files


def test_tables_refuse_two_rows_that_would_write_one_file(tmp_path):
    rows = [{"name": "same", "heatmaps": "good"}, {"name": "same", "heatmaps": "empty"}]
    out = str(tmp_path / "t")
    run = _run_tables(_tables_fixture(tmp_path, rows), out)
    assert run.returncode == 1, run.stderr
    assert "rows[1].name" in run.stderr and "rows[0].name" in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert not os.path.exists(out)


def test_tables_files_parse_and_compile_whatever_the_names(tmp_path):
    rows = [{"name": n, "group": "baseline", "predictions": "pred.json"} for n in HOSTILE]
    rows.append({"name": "Heat A", "heatmaps": "good"})
    rows.append({"name": "Heat_A", "heatmaps": "good"})
    splits = {"a|b, c%\\d": ["*"], "x^y_{z}&#~\"q\"\n[": ["s*"]}
    out = str(tmp_path / "t")
    run = subprocess.run([BINARY, "tables", "--manifest", _tables_fixture(tmp_path, rows, splits), "--out", out,
                          "--resamples", "20", "--compare", HOSTILE[0] + "," + HOSTILE[1]],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    names = [r["name"] for r in rows]
    # CSV: RFC 4180 through Python's csv module: one column set per row, the
    # names back as they were.
    import csv
    for f in [os.path.join(out, "table.csv")] + [os.path.join(out, f) for f in os.listdir(out)
                                                  if f.startswith("pr_") and f.endswith(".csv")]:
        with open(f, newline="", encoding="utf-8") as fh:
            records = list(csv.reader(fh))
        assert all(len(r) == len(records[0]) for r in records), f
        seen = {r[0] for r in records[1:]}
        assert seen <= set(names) and seen, f
        if f.endswith("table.csv"):
            assert seen == set(names)
            assert {r[2] for r in records[1:]} == set(splits)
    # Markdown: every row of each table has its header's cells.
    with open(os.path.join(out, "table.md"), encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    tables, current = [], []
    for line in lines:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    if current:
        tables.append(current)
    assert len(tables) == 2  # the table and the paired comparisons
    for t in tables:
        width = len(_markdown_cells(t[0]))
        for line in t:
            assert len(_markdown_cells(line)) == width, line
    assert len(tables[0]) == 2 + len(rows)
    # LaTeX: table.tex and every pr_*.tex compile (where pdflatex is installed).
    check = subprocess.run([os.path.join(ROOT, "scripts", "check-latex.sh"), out], capture_output=True, text=True)
    if check.returncode == 77:
        pytest.skip(check.stdout)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "table.tex compiles" in check.stdout
    assert check.stdout.count("compiles") == len([f for f in os.listdir(out) if f.endswith(".tex")])


# --- one verdict, the CLI's ---------------------------------------------------

def _cli_score_rc(args):
    return subprocess.run([BINARY, "score", "--format", "json", *args], capture_output=True, text=True)


def test_prediction_set_is_refused_against_another_ground_truth(tmp_path):
    d = os.path.join(DATA, "multiclass", "mc_01_tiny")
    gt = avdet.read_ground_truth(os.path.join(d, "gt_coco.json"))
    preds = avdet.read_predictions(os.path.join(d, "pred.json"), gt)
    # Another ground truth: as many images, other keys, no boxes. Scored by
    # index, the predictions would find boxes there (before: AP 1.0 on
    # images that hold nothing); refused, naming both.
    other = {f"other{i}": np.zeros((0, 4)) for i in range(len(gt))}
    with pytest.raises(ValueError, match=r"resolved against the ground truth .*gt_coco.json.*not against the ground "
                                         r"truth gt \("):
        avdet.evaluate(other, preds)
    # Read again (the same file, a new set): the same images, accepted.
    again = avdet.read_ground_truth(os.path.join(d, "gt_coco.json"))
    assert avdet.evaluate(again, preds).to_dict()["splits"] == avdet.evaluate(gt, preds).to_dict()["splits"]


def test_options_get_the_clis_verdict(tmp_path):
    d = os.path.join(DATA, "multiclass", "mc_01_tiny")
    gt_path, pred_path = os.path.join(d, "gt_coco.json"), os.path.join(d, "pred.json")
    gt = avdet.read_ground_truth(gt_path)
    preds = avdet.read_predictions(pred_path, gt)
    bad_splits = tmp_path / "splits.json"
    bad_splits.write_bytes(b'{"splits": {"caf\xe9": ["*"]}}')
    cases = [
        (["--iou", "0.5,0.5"], {"iou": (0.5, 0.5)}),
        (["--max-dets", "2.5"], {"max_dets": 2.5}),
        (["--splits", str(bad_splits)], {"splits": str(bad_splits)}),
    ]
    for args, kw in cases:
        cli = _cli_score_rc(["--gt", gt_path, "--pred", pred_path, *args])
        assert cli.returncode != 0, args
        with pytest.raises(ValueError):
            avdet.evaluate(gt, preds, **kw)
        with pytest.raises(ValueError):
            avdet.score(gt_path, pred_path, **kw)
        with pytest.raises(ValueError):
            avdet.Evaluator(**kw)
    # NumPy integers are whole numbers.
    assert avdet.evaluate(gt, preds, max_dets=np.int64(10))["full"]["images"] == len(gt)


def test_predictions_the_default_naming_refuses_are_scored_as_the_cli_scores_them(tmp_path):
    # avdet synth's vehicle_detections.json: COCO's id 3 ("car") against a
    # ground truth whose one category is 1 ("vehicle"). The CLI names ids
    # only for --classes/--per-class: pooled it scores the file, with
    # classes it refuses it; Python's read_predictions + evaluate the same.
    gt_path, pred_path = tmp_path / "gt.json", tmp_path / "pred.json"
    gt_path.write_text(json.dumps({
        "images": [{"id": 1, "file_name": "a.jpg", "width": 100, "height": 100},
                   {"id": 2, "file_name": "b.jpg", "width": 100, "height": 100}],
        "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [10, 10, 20, 20], "area": 400, "iscrowd": 0}],
        "categories": [{"id": 1, "name": "vehicle"}]}))
    pred_path.write_text(json.dumps([
        {"image_id": 1, "category_id": 3, "bbox": [10, 10, 20, 20], "score": 0.9},
        {"image_id": 2, "category_id": 3, "bbox": [50, 50, 20, 20], "score": 0.8}]))
    pooled = cli_json(["--gt", str(gt_path), "--pred", str(pred_path)])
    gt = avdet.read_ground_truth(str(gt_path))
    preds = avdet.read_predictions(str(pred_path), gt)
    got = avdet.evaluate(gt, preds)
    assert got["full"]["AP@0.1"] == pytest.approx(pooled["splits"]["full"]["AP@0.1"])
    assert got["full"]["AP@0.1"] == pytest.approx(1.0)
    cli = _cli_score_rc(["--gt", str(gt_path), "--pred", str(pred_path), "--classes", "vehicle"])
    assert cli.returncode == 1 and "category id 3" in cli.stderr
    with pytest.raises(ValueError, match="category id 3"):
        avdet.evaluate(gt, preds, classes=["vehicle"])
    with pytest.raises(ValueError, match="category id 3"):
        avdet.evaluate(gt, preds, per_class=True)
    # A naming given is used at once, as the CLI's --pred-categories.
    named = avdet.read_predictions(str(pred_path), gt, pred_categories="coco")
    assert "coco" in named.naming.lower()


def test_heatmap_values_get_the_readers_verdict(tmp_path):
    for bad in (np.nan, np.inf):
        heat = np.zeros((4, 4), dtype=np.float32)
        heat[1, 1] = bad
        with pytest.raises(ValueError, match="NaN or infinite"):
            avdet.heatmap_to_boxes(heat, (8, 8))
    with pytest.raises(ValueError, match="min_area"):
        avdet.heatmap_to_boxes(np.zeros((4, 4), dtype=np.float32), (8, 8), min_area=2.5)
    with pytest.raises(ValueError, match="threshold"):
        avdet.heatmap_to_boxes(np.zeros((4, 4), dtype=np.float32), (8, 8), threshold=1.5)


def test_flat_image_index_is_bounded_before_anything_is_made():
    g = np.array([[1e8, 0, 0, 10, 10]])
    p = np.array([[0, 0, 0, 10, 10, 0.5]])
    with pytest.raises(ValueError, match="images by index"):
        avdet.evaluate(g, p)
    with pytest.raises(ValueError, match="images by index"):
        avdet.evaluate(np.zeros((0, 5)), p, images=10**9)


@pytest.mark.parametrize("case", ["synth_framediff", "fake100"])
def test_error_breakdown_equals_the_cli_from_files_and_from_sets(case):
    d = os.path.join(DATA, "tide", case)
    gt, pred = os.path.join(d, "gt.json"), os.path.join(d, "pred.json")
    extra = ["--per-class"] if case == "fake100" else []
    cli = cli_json(["--gt", gt, "--pred", pred, "--errors-iou", "0.5", "--background-iou", "0.1", *extra])
    per_class = case == "fake100"
    files = avdet.score(gt, pred, per_class=per_class, errors_iou=0.5, background_iou=0.1)
    assert files["full"]["errors"] == cli["splits"]["full"]["errors"]
    gt_set = avdet.read_ground_truth(gt)
    sets = avdet.evaluate(gt_set, avdet.read_predictions(pred, gt_set), per_class=per_class, errors=True,
                          errors_iou=0.5, background_iou=0.1)
    assert sets["full"]["errors"] == cli["splits"]["full"]["errors"]
    expected = json.load(open(os.path.join(d, "expected.json")))
    assert abs(cli["splits"]["full"]["errors"]["dAP"]["missed"] * 100 - expected["main"]["Miss"]) < 0.05


def test_error_breakdown_static_vehicles_and_bad_options(tmp_path):
    d = os.path.join(DATA, "tide", "synth_framediff")
    gt, pred = os.path.join(d, "gt.json"), os.path.join(d, "pred.json")
    plain = avdet.score(gt, pred, errors=True)["full"]["errors"]
    assert "static" not in plain["dAP"]
    # A parked vehicle beside every moving one.
    doc = json.load(open(gt))
    for a in doc["annotations"]:
        a["bbox"][0] += 2 * a["bbox"][2]
    statics = tmp_path / "static.json"
    statics.write_text(json.dumps(doc))
    with_static = avdet.score(gt, pred, static=str(statics))["full"]["errors"]
    assert with_static["counts"]["static"] > 0
    assert with_static["ap"] == plain["ap"]
    with pytest.raises(ValueError, match="background IoU|--background-iou"):
        avdet.score(gt, pred, errors_iou=0.1, background_iou=0.2)
    with pytest.raises(FileNotFoundError):
        avdet.score(gt, pred, static=str(tmp_path / "missing.json"))

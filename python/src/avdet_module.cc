// avdet._avdet: the C++ side of the Python package (python/avdet/). It
// wraps the library's sets, the score job and its incremental form, the
// heatmap post-processing and the volume heuristic; python/avdet/__init__.py
// turns user inputs (mappings, NumPy arrays) into these calls.
//
// Arrays come in as NumPy arrays of the stated dtype, C-contiguous (the
// Python side converts only when a caller's array is not), and are read in
// place. Errors: InputError and std::invalid_argument become ValueError with
// the CLI's message; evaluation runs without the GIL, and an Evaluator
// shared by threads is locked by its own mutex.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avdet/audio/heuristic.h"
#include "avdet/audio/noise.h"
#include "avdet/audio/volume.h"
#include "avdet/baselines/heatmap.h"
#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/core/parameters.h"
#include "avdet/core/split.h"
#include "avdet/io/audio_file.h"
#include "avdet/io/categories.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/json_text.h"
#include "avdet/io/splits_reader.h"
#include "avdet/io/yolo_predictions.h"
#include "avdet/metrics/protocol.h"
#include "avdet/pipelines/score.h"
#include "avdet/report/score_report.h"

namespace py = pybind11;

namespace avdet::python {
namespace {

using F64 = py::array_t<double, py::array::c_style>;
using I64 = py::array_t<int64_t, py::array::c_style>;
using Bool = py::array_t<bool, py::array::c_style>;

// What predictions resolved against a ground truth depend on: the keys and
// ids of its images, in order (a prediction is held by its image's index).
uint64_t ResolutionFingerprint(const GroundTruthSet& gt) {
  uint64_t hash = 14695981039346656037ull;  // FNV-1a
  const auto add = [&](const void* data, size_t n) {
    for (size_t k = 0; k < n; ++k) hash = (hash ^ static_cast<const unsigned char*>(data)[k]) * 1099511628211ull;
  };
  for (const ImageInfo& image : gt.images()) {
    const uint64_t size = image.key.size();
    const int64_t id = image.id.value_or(-1);
    add(&size, sizeof size);
    add(image.key.data(), image.key.size());
    add(&id, sizeof id);
  }
  return hash;
}

// Predictions read or built against one ground truth, with the naming of
// their classes (for messages) and what identifies that ground truth.
struct Predictions {
  PredictionSet set;
  std::string naming = "their class names";
  // Read without a naming of their own (pred_categories=None) and without
  // labels because the default naming refused them: the CLI scores such a
  // file pooled (it names category ids only for --classes or --per-class)
  // and refuses it with this message when classes are selected.
  std::string unnamed_because;
  std::string gt_path;  // the ground truth's path (or name)
  size_t gt_images = 0;
  uint64_t gt_fingerprint = 0;

  void ResolvedAgainst(const GroundTruthSet& gt) {
    gt_path = gt.path;
    gt_images = gt.NumImages();
    gt_fingerprint = ResolutionFingerprint(gt);
  }
  // Predictions are held by image index: scored against a ground truth with
  // other images (or in another order) they would be another image's.
  void RequireResolvedAgainst(const GroundTruthSet& gt) const {
    if (gt_images == gt.NumImages() && gt_fingerprint == ResolutionFingerprint(gt)) return;
    throw std::invalid_argument("predictions: resolved against the ground truth " + gt_path + " (" +
                                std::to_string(gt_images) + " images), not against the ground truth " + gt.path +
                                " (" + std::to_string(gt.NumImages()) +
                                " images) given here; read or build them against the ground truth they are scored with");
  }
};

// Everything one evaluation needs from Python: the options dict's values.
struct EvaluateOptions {
  ScoreOptions score;
  std::vector<Split> splits;  // empty: the one split "full"
  ScoreReportOptions report;
};

// The whole number d[name] within [lo, hi] (the range of the CLI's option),
// else std::invalid_argument naming it (a huge Python int included). A
// whole number is an int or what has __index__ (NumPy's integers), never a
// float or a bool: 2.5 is refused as the CLI refuses "2.5".
int IntOption(const py::dict& d, const char* name, long long lo, long long hi) {
  const py::object value = d[name];
  if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr())) {
    throw std::invalid_argument(std::string(name) + ": expected a whole number, found " +
                                py::str(value).cast<std::string>());
  }
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi) {
    throw std::invalid_argument(std::string(name) + ": expected a whole number from " + std::to_string(lo) + " to " +
                                std::to_string(hi) + ", found " + py::str(value).cast<std::string>());
  }
  return static_cast<int>(v);
}

// The options dict python/avdet/__init__.py builds (every key present).
EvaluateOptions ParseOptions(const py::dict& d) {
  EvaluateOptions o;
  EvaluationOptions& e = o.score.evaluation;
  const std::string protocol = d["protocol"].cast<std::string>();
  const std::optional<Protocol> p = ProtocolFromName(protocol);
  if (!p) throw std::invalid_argument("protocol: expected coco, voc or voc11, found \"" + protocol + "\"");
  e.protocol = *p;
  e.iou_thresholds = d["iou"].cast<std::vector<double>>();
  e.max_dets = IntOption(d, "max_dets", 0, INT32_MAX);
  e.center_distance.min_score = d["cd_min_score"].cast<double>();
  e.num_threads = IntOption(d, "threads", 0, INT32_MAX);
  o.report.curves = d["curves"].cast<bool>();
  o.report.full_curves = d["full_curves"].cast<bool>();
  e.keep_curves = o.report.curves;
  o.score.classes = d["classes"].cast<std::vector<std::string>>();
  o.score.per_class = d["per_class"].cast<bool>();
  o.score.coco_summary = d["coco_summary"].cast<bool>();
  o.score.drop_unknown = d["drop_unknown"].cast<bool>();
  o.score.errors = d["errors"].cast<bool>();
  if (!d["errors_iou"].is_none()) o.score.errors_iou = d["errors_iou"].cast<double>();
  if (!d["background_iou"].is_none()) o.score.background_iou = d["background_iou"].cast<double>();
  o.score.static_path = d["static_path"].cast<std::string>();
  o.score.pred_categories = d["pred_categories"].cast<std::string>();
  o.score.gt_path = d["gt_name"].cast<std::string>();
  o.score.pred_path = d["pred_name"].cast<std::string>();
  o.score.splits_path = d["splits_path"].cast<std::string>();
  const std::string splits_json = d["splits_json"].cast<std::string>();
  if (!splits_json.empty()) o.splits = ParseSplits(splits_json, d["splits_name"].cast<std::string>());
  // The CLI's checks of its options, from the same function (RunScore's).
  if (std::string error; !o.score.IsValid(&error)) throw std::invalid_argument(error);
  if (std::string error; !o.report.IsValid(&error)) throw std::invalid_argument(error);
  return o;
}

void RequireRows(const py::array& a, py::ssize_t rows, py::ssize_t cols, const std::string& what) {
  const bool ok = cols == 0 ? (a.ndim() == 1 && a.shape(0) == rows)
                            : (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols);
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw std::invalid_argument(what + ": expected shape (" + std::to_string(rows) +
                                (cols == 0 ? ",)" : ", " + std::to_string(cols) + ")") + ", found " + shape);
  }
}

// Box k of an N x 4 array, checked as the COCO reader checks a bbox.
Box BoxAt(const double* b, py::ssize_t k, const std::string& what) {
  const Box box{b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]};
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.w) || !std::isfinite(box.h)) {
    throw InputError(what, "row " + std::to_string(k), "expected a box of four finite numbers [x, y, w, h]");
  }
  if (box.w < 0 || box.h < 0) {
    throw InputError(what, "row " + std::to_string(k), "expected a box with w, h >= 0");
  }
  // The readers' bound (kMaxCoordinate), with their message.
  for (const double v : {box.x, box.y, box.w, box.h}) {
    if (std::fabs(v) > kMaxCoordinate) {
      char found[32];
      std::snprintf(found, sizeof found, "%g", v);
      throw InputError(what, "row " + std::to_string(k),
                       std::string("expected a coordinate within +-1e9 pixels, found ") + found);
    }
  }
  return box;
}

int32_t LabelAt(const std::optional<I64>& labels, py::ssize_t k, size_t num_names, const std::string& what) {
  if (!labels) return kNoLabel;
  const int64_t l = labels->data()[k];
  if (l == -1) return kNoLabel;
  if (l < 0 || static_cast<uint64_t>(l) >= num_names) {
    throw InputError(what, "row " + std::to_string(k),
                     "class index " + std::to_string(l) + " names no class (" + std::to_string(num_names) +
                         " class names; -1: no class)");
  }
  return static_cast<int32_t>(l);
}

// Ground-truth boxes from parallel arrays (labels, crowd, ignore, area optional).
std::vector<Detection> GtBoxes(const F64& boxes, const std::optional<I64>& labels, const std::optional<Bool>& crowd,
                               const std::optional<Bool>& ignore, const std::optional<F64>& area, size_t num_names,
                               const std::string& what) {
  const py::ssize_t n = boxes.ndim() == 2 ? boxes.shape(0) : 0;
  RequireRows(boxes, n, 4, what + " boxes");
  if (labels) RequireRows(*labels, n, 0, what + " labels");
  if (crowd) RequireRows(*crowd, n, 0, what + " iscrowd");
  if (ignore) RequireRows(*ignore, n, 0, what + " ignore");
  if (area) RequireRows(*area, n, 0, what + " area");
  std::vector<Detection> out(static_cast<size_t>(n));
  for (py::ssize_t k = 0; k < n; ++k) {
    Detection& d = out[static_cast<size_t>(k)];
    d.box = BoxAt(boxes.data(), k, what);
    d.label = LabelAt(labels, k, num_names, what);
    if (crowd && crowd->data()[k]) d.crowd = d.ignore = true;
    if (ignore && ignore->data()[k]) d.ignore = true;
    if (area) {
      const double a = area->data()[k];
      if (!(a >= 0) || !std::isfinite(a)) {
        throw InputError(what, "row " + std::to_string(k), "expected a finite area >= 0");
      }
      d.area = a;
    }
  }
  return out;
}

// Checks every prediction row (box, score, label, in row order) and
// returns their number; PredAt then reads row k without checks.
size_t CheckPredRows(const F64& boxes, const F64& scores, const std::optional<I64>& labels, size_t num_names,
                     const std::string& what) {
  const py::ssize_t n = boxes.ndim() == 2 ? boxes.shape(0) : 0;
  RequireRows(boxes, n, 4, what + " boxes");
  RequireRows(scores, n, 0, what + " scores");
  if (labels) RequireRows(*labels, n, 0, what + " labels");
  for (py::ssize_t k = 0; k < n; ++k) {
    BoxAt(boxes.data(), k, what);
    if (!std::isfinite(scores.data()[k])) throw InputError(what, "row " + std::to_string(k), "expected a finite score");
    LabelAt(labels, k, num_names, what);
  }
  return static_cast<size_t>(n);
}

Detection PredAt(const F64& boxes, const F64& scores, const std::optional<I64>& labels, size_t k) {
  const double* b = boxes.data() + 4 * k;
  Detection d;
  d.box = Box{b[0], b[1], b[2], b[3]};
  d.score = scores.data()[k];
  if (labels && labels->data()[k] != -1) d.label = static_cast<int32_t>(labels->data()[k]);
  return d;
}

std::vector<uint32_t> ImageIndices(const I64& image, size_t num_images, const std::string& what) {
  std::vector<uint32_t> out(static_cast<size_t>(image.shape(0)));
  for (py::ssize_t k = 0; k < image.shape(0); ++k) {
    const int64_t i = image.data()[k];
    if (i < 0 || static_cast<uint64_t>(i) >= num_images) {
      throw InputError(what, "row " + std::to_string(k),
                       "image index " + std::to_string(i) + " is not one of the " + std::to_string(num_images) +
                           " images");
    }
    out[static_cast<size_t>(k)] = static_cast<uint32_t>(i);
  }
  return out;
}

// The most images a count makes (the keys "0", "1", ..., about 150 bytes
// each: 2.5 GB).
constexpr int64_t kMaxIndexedImages = int64_t{1} << 24;

// Image keys: a sequence of str, or a count (the keys "0", "1", ...).
std::vector<ImageInfo> ImagesFrom(const py::object& keys, const std::string& what) {
  std::vector<ImageInfo> images;
  if (py::isinstance<py::int_>(keys)) {
    const int64_t n = keys.cast<int64_t>();
    // Every image is made, boxes or none: the count is bounded first.
    if (n < 0 || n > kMaxIndexedImages) {
      throw std::invalid_argument(what + ": " + std::to_string(n) + " images by index (the largest image index + 1, or images=), " +
                                  "expected 0 to " + std::to_string(kMaxIndexedImages) +
                                  "; give the image keys (images=[...]) or index the images from 0");
    }
    images.resize(static_cast<size_t>(n));
    for (size_t i = 0; i < images.size(); ++i) images[i].key = std::to_string(i);
    return images;
  }
  const py::sequence seq = keys.cast<py::sequence>();
  if (seq.size() > UINT32_MAX) throw std::invalid_argument(what + ": more than 2^32 - 1 images");
  images.resize(seq.size());
  const bool list = py::isinstance<py::list>(keys);
  for (size_t i = 0; i < images.size(); ++i) {
    PyObject* item = list ? PyList_GET_ITEM(keys.ptr(), static_cast<Py_ssize_t>(i)) : nullptr;
    Py_ssize_t size = 0;
    const char* text = item && PyUnicode_Check(item) ? PyUnicode_AsUTF8AndSize(item, &size) : nullptr;
    if (text) {
      images[i].key.assign(text, static_cast<size_t>(size));
    } else {
      PyErr_Clear();
      images[i].key = py::str(seq[i]).cast<std::string>();
    }
    images[i].scene = SceneOfKey(images[i].key);
  }
  return images;
}

GroundTruthSet GroundTruthFromArrays(const py::object& keys, const I64& image, const F64& boxes,
                                     const std::optional<I64>& labels, const std::optional<Bool>& crowd,
                                     const std::optional<Bool>& ignore, const std::optional<F64>& area,
                                     const std::vector<std::string>& class_names, const std::string& what) {
  std::vector<ImageInfo> images = ImagesFrom(keys, what);
  const std::vector<Detection> flat = GtBoxes(boxes, labels, crowd, ignore, area, class_names.size(), what);
  RequireRows(image, static_cast<py::ssize_t>(flat.size()), 0, what + " image");
  const std::vector<uint32_t> image_of = ImageIndices(image, images.size(), what);
  const size_t num_images = images.size();
  GroundTruthSet gt;
  gt.path = what;
  gt.class_names = class_names;
  gt.Assign(std::move(images), {}, std::vector<uint32_t>(num_images + 1, 0));
  gt.SetBoxesBy(image_of, [&](uint32_t k) { return flat[k]; });
  // Keys made from a count ("0", "1", ...) cannot repeat.
  if (const auto dup = py::isinstance<py::int_>(keys) ? std::nullopt : gt.FirstDuplicateKey()) {
    throw InputError(what, "", "the image key \"" + PrintableText(gt.images()[dup->second].key) + "\" is listed twice");
  }
  return gt;
}

Predictions PredictionsFromArrays(const GroundTruthSet& gt, const I64& image, const F64& boxes, const F64& scores,
                                  const std::optional<I64>& labels, const std::vector<std::string>& class_names,
                                  const std::string& what) {
  Predictions out;
  out.ResolvedAgainst(gt);
  const size_t n = CheckPredRows(boxes, scores, labels, class_names.size(), what);
  RequireRows(image, static_cast<py::ssize_t>(n), 0, what + " image");
  const std::vector<uint32_t> image_of = ImageIndices(image, gt.NumImages(), what);
  out.set.path = what;
  out.set.class_names = class_names;
  out.set.num_read = n;
  std::vector<bool> used(class_names.size());
  if (labels) {
    for (size_t k = 0; k < n; ++k) {
      if (labels->data()[k] != -1) used[static_cast<size_t>(labels->data()[k])] = true;
    }
  }
  out.set.num_category_ids = static_cast<size_t>(std::count(used.begin(), used.end(), true));
  // The boxes straight from the arrays into their images' slots.
  out.set.AssignBy(gt.NumImages(), image_of, {}, [&](uint32_t k) { return PredAt(boxes, scores, labels, k); });
  return out;
}

// A set's boxes as flat arrays: image index, boxes, scores, labels.
template <typename Set>
py::dict FlatArrays(const Set& set, size_t num_images, bool with_scores) {
  size_t n = 0;
  for (size_t i = 0; i < num_images; ++i) n += set.BoxesOf(i).size();
  I64 image(static_cast<py::ssize_t>(n));
  F64 boxes({static_cast<py::ssize_t>(n), py::ssize_t{4}});
  F64 scores(static_cast<py::ssize_t>(n));
  I64 labels(static_cast<py::ssize_t>(n));
  Bool crowd(static_cast<py::ssize_t>(n)), ignore(static_cast<py::ssize_t>(n));
  F64 area(static_cast<py::ssize_t>(n));
  size_t k = 0;
  for (size_t i = 0; i < num_images; ++i) {
    for (const Detection& d : set.BoxesOf(i)) {
      image.mutable_data()[k] = static_cast<int64_t>(i);
      double* b = boxes.mutable_data() + 4 * k;
      b[0] = d.box.x, b[1] = d.box.y, b[2] = d.box.w, b[3] = d.box.h;
      scores.mutable_data()[k] = d.score;
      labels.mutable_data()[k] = d.label;
      crowd.mutable_data()[k] = d.crowd;
      ignore.mutable_data()[k] = d.ignore;
      area.mutable_data()[k] = d.area >= 0 ? d.area : std::nan("");
      ++k;
    }
  }
  py::dict out;
  out["image"] = image;
  out["boxes"] = boxes;
  if (with_scores) {
    out["scores"] = scores;
  } else {
    out["iscrowd"] = crowd;
    out["ignore"] = ignore;
    out["area"] = area;
  }
  out["labels"] = labels;
  out["class_names"] = set.class_names;
  return out;
}

// A score run's result: the CLI's JSON text and the per-image measurements.
struct Scored {
  ScoreResult run;
  ScoreInputs inputs;
  ScoreReportOptions report;

  std::string Json() const { return JsonText(ScoreReportJson(run.result, inputs, report, &run)); }

  static py::dict PerImage(const ScoreResult& run, const ImageEvaluations& images) {
    const auto& thresholds = run.result.options.iou_thresholds;
    const size_t n = run.gt->NumImages();
    const py::ssize_t t_count = static_cast<py::ssize_t>(thresholds.size());
    I64 num_gt(static_cast<py::ssize_t>(n)), num_ignored(static_cast<py::ssize_t>(n)),
        num_pred(static_cast<py::ssize_t>(n)), pairs(static_cast<py::ssize_t>(n));
    I64 tp({static_cast<py::ssize_t>(n), t_count}), fp({static_cast<py::ssize_t>(n), t_count});
    F64 cd(static_cast<py::ssize_t>(n));
    std::vector<std::string> keys(n);
    const MatchTable& m = images.matches;
    for (size_t i = 0; i < n; ++i) {
      keys[i] = run.gt->images()[i].key;
      num_gt.mutable_data()[i] = images.num_gt[i];
      num_ignored.mutable_data()[i] = images.num_gt_ignored[i];
      num_pred.mutable_data()[i] = images.num_predictions[i];
      for (size_t t = 0; t < thresholds.size(); ++t) {
        int64_t tps = 0, fps = 0;
        for (uint32_t k = m.Begin(i); k < m.End(i); ++k) {
          tps += m.Outcome(t, k) == MatchOutcome::kTruePositive;
          fps += m.Outcome(t, k) == MatchOutcome::kFalsePositive;
        }
        tp.mutable_data()[i * thresholds.size() + t] = tps;
        fp.mutable_data()[i * thresholds.size() + t] = fps;
      }
      double value = std::nan("");
      int64_t p = 0;
      if (!images.center_distance.empty()) {
        const CenterDistanceImage& c = images.center_distance[i];
        p = c.num_pairs;
        if (c.num_pairs > 0) value = c.distance_sum / c.num_pairs;
      }
      cd.mutable_data()[i] = value;
      pairs.mutable_data()[i] = p;
    }
    py::dict out;
    out["image"] = keys;
    out["gt_boxes"] = num_gt;
    out["gt_ignored"] = num_ignored;
    out["predictions"] = num_pred;
    out["TP"] = tp;
    out["FP"] = fp;
    out["CD"] = cd;
    out["CD_pairs"] = pairs;
    return out;
  }

  py::dict PerImageAll() const {
    if (!run.per_class) return PerImage(run, run.images);
    py::dict out;
    for (const ClassScore& c : run.classes) out[py::str(c.name)] = PerImage(run, c.images);
    return out;
  }
};

Scored Finish(ScoreResult run, const EvaluateOptions& o) {
  Scored s;
  s.inputs = InputsOf(run, o.score);
  s.report = o.report;
  s.run = std::move(run);
  return s;
}

// The run's splits: the options' (a mapping), else the splits file's, read
// by the CLI's reader, else the one split "full".
std::vector<Split> SplitsOf(const EvaluateOptions& o) {
  if (!o.splits.empty()) return o.splits;
  if (!o.score.splits_path.empty()) return ReadSplits(o.score.splits_path);
  return {FullSplit()};
}

Scored EvaluateSets(const std::shared_ptr<GroundTruthSet>& gt, const Predictions& preds, const py::dict& options) {
  EvaluateOptions o = ParseOptions(options);
  preds.RequireResolvedAgainst(*gt);
  if (!o.score.static_path.empty()) o.score.static_boxes = ReadStaticBoxes(o.score.static_path, *gt);
  if (!preds.unnamed_because.empty() && (o.score.per_class || !o.score.classes.empty())) {
    throw std::invalid_argument(preds.unnamed_because);  // the CLI's verdict with --classes or --per-class
  }
  ScoreResult run;
  {
    py::gil_scoped_release release;
    const FastSession session;  // the scoring's jobs one after another
    std::vector<Split> splits = SplitsOf(o);
    run = ScoreSets(gt, preds.set, std::move(splits), o.score, preds.naming);
  }
  return Finish(std::move(run), o);
}

Scored ScoreFiles(const std::string& gt_path, const std::string& pred_path, const std::string& yolo_names,
                  const std::string& images_dir, const py::dict& options) {
  EvaluateOptions o = ParseOptions(options);
  o.score.gt_path = gt_path;
  o.score.pred_path = pred_path;
  o.score.gt_read.yolo_names = yolo_names;
  o.score.gt_read.images_dir = images_dir;
  if (!o.splits.empty()) o.score.splits = o.splits;
  if (std::string error; !o.score.IsValid(&error)) throw std::invalid_argument(error);
  ScoreResult run;
  {
    py::gil_scoped_release release;
    run = RunScore(o.score);
  }
  return Finish(std::move(run), o);
}

GroundTruthSet ReadGroundTruthFile(const std::string& path, const std::string& yolo_names,
                                   const std::string& images_dir) {
  GroundTruthReadOptions read;
  read.yolo_names = yolo_names;
  read.images_dir = images_dir;
  py::gil_scoped_release release;
  return ReadGroundTruth(path, read);
}

Predictions ReadPredictionsFile(const std::string& path, const GroundTruthSet& gt, const std::string& pred_categories,
                                bool drop_unknown) {
  py::gil_scoped_release release;
  Predictions out;
  std::error_code ec;
  const bool yolo = std::filesystem::is_directory(path, ec);
  const auto read = [&](const CategoryNames* names) {
    return yolo ? ReadYoloPredictions(path, gt, YoloPredictionReadOptions{drop_unknown, names})
                : ReadCocoResults(path, gt, ResultsReadOptions{drop_unknown, names});
  };
  try {
    const CategoryNames names = PredCategoriesFromSpec(
        pred_categories, gt, yolo ? PredictionFileKind::kYoloFiles : PredictionFileKind::kCocoResults);
    out.naming = names.description;
    out.set = read(&names);
  } catch (const InputError& e) {
    // The CLI names category ids only when it selects classes or is given a
    // naming: without one, a file whose ids the default naming refuses is
    // still scored pooled, and refused (with this message) once classes are
    // selected (EvaluateSets). A fault that is not the naming's fails again.
    if (!pred_categories.empty()) throw;
    out.set = read(nullptr);
    out.naming = "nothing";
    out.unnamed_because = e.what();
  }
  out.ResolvedAgainst(gt);
  return out;
}

// The incremental evaluator, with the per-image conversions of EvaluateSets.
class Evaluator {
 public:
  explicit Evaluator(const py::dict& options) : options_(ParseOptions(options)), score_(options_.score, SplitsOf(options_)) {}

  void Add(const std::string& key, const F64& gt_boxes, const std::optional<I64>& gt_labels,
           const std::optional<Bool>& gt_crowd, const std::optional<Bool>& gt_ignore,
           const std::optional<F64>& gt_area, const std::vector<std::string>& gt_names, const F64& pred_boxes,
           const F64& pred_scores, const std::optional<I64>& pred_labels,
           const std::vector<std::string>& pred_names) {
    const std::vector<Detection> gt =
        GtBoxes(gt_boxes, gt_labels, gt_crowd, gt_ignore, gt_area, gt_names.size(), options_.score.gt_path);
    const size_t n = CheckPredRows(pred_boxes, pred_scores, pred_labels, pred_names.size(), options_.score.pred_path);
    std::vector<Detection> preds(n);
    for (size_t k = 0; k < n; ++k) preds[k] = PredAt(pred_boxes, pred_scores, pred_labels, k);
    if (key.empty()) throw std::invalid_argument("image_key: expected a non-empty image key");
    ImageInfo image;
    image.key = key;
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);  // after the GIL is released: no deadlock
    score_.Add(image, gt, gt_names, preds, pred_names);
  }

  Scored Result(const std::vector<std::string>& class_order) const {
    ScoreResult run;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      run = score_.Result(class_order);
    }
    return Finish(std::move(run), options_);
  }

  size_t NumImages() const {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    return score_.NumImages();
  }

 private:
  EvaluateOptions options_;
  // add() runs without the GIL, so Python threads may call it at once: the
  // mutex makes each call whole.
  mutable std::mutex mutex_;
  IncrementalScore score_;
};

// The paper's post-processing on an array: the array's samples converted
// and checked as every heatmap file's (HeatmapValues), the parameters set
// and checked as `--set` sets them, boxes at image resolution.
py::tuple HeatmapToBoxes(const py::array& heatmap, int width, int height, double threshold, double min_area) {
  if (heatmap.ndim() != 2) throw std::invalid_argument("heatmap: expected a 2-D array, found " + std::to_string(heatmap.ndim()) + "-D");
  if (heatmap.shape(0) < 1 || heatmap.shape(1) < 1) throw std::invalid_argument("heatmap: the array is empty");
  if (heatmap.shape(0) > INT32_MAX || heatmap.shape(1) > INT32_MAX) throw std::invalid_argument("heatmap: too large");
  if (width < 1 || height < 1 || static_cast<int64_t>(width) * height > baselines::kMaxHeatmapPixels) {
    throw std::invalid_argument("image_size: expected a width and height >= 1 with at most " +
                                std::to_string(baselines::kMaxHeatmapPixels) + " pixels");
  }
  const int rows = static_cast<int>(heatmap.shape(0)), cols = static_cast<int>(heatmap.shape(1));
  cv::Mat values;
  auto view = [&](auto tag, int type) {
    using T = decltype(tag);
    const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(heatmap);
    values = baselines::HeatmapValues(cv::Mat(rows, cols, type, const_cast<T*>(a.data())), "heatmap", "");
  };
  const py::dtype dt = heatmap.dtype();
  if (dt.is(py::dtype::of<uint8_t>())) {
    view(uint8_t{}, CV_8U);
  } else if (dt.is(py::dtype::of<uint16_t>())) {
    view(uint16_t{}, CV_16U);
  } else if (dt.is(py::dtype::of<float>())) {
    view(float{}, CV_32F);
  } else if (dt.is(py::dtype::of<double>())) {
    view(double{}, CV_64F);
  } else {
    throw std::invalid_argument("heatmap: expected float32, float64, uint8 or uint16 values, found " +
                                std::string(py::str(py::handle(dt))));
  }
  baselines::HeatmapOptions options;
  options.dir = ".";
  const std::vector<BoundParameter> parameters = Bind(baselines::HeatmapOptions::ParameterTable(), options);
  for (const auto& [name, value] : {std::pair<const char*, double>{"threshold", threshold}, {"min_area", min_area}}) {
    if (std::string problem = AssignParameter(*FindParameter(parameters, name), value); !problem.empty()) {
      throw std::invalid_argument(problem);
    }
  }
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<Detection> boxes;
  {
    py::gil_scoped_release release;
    boxes = baselines::HeatmapBoxes(values, cv::Size(width, height), options);
  }
  F64 out_boxes({static_cast<py::ssize_t>(boxes.size()), py::ssize_t{4}});
  F64 out_scores(static_cast<py::ssize_t>(boxes.size()));
  for (size_t k = 0; k < boxes.size(); ++k) {
    double* b = out_boxes.mutable_data() + 4 * k;
    b[0] = boxes[k].box.x, b[1] = boxes[k].box.y, b[2] = boxes[k].box.w, b[3] = boxes[k].box.h;
    out_scores.mutable_data()[k] = boxes[k].score;
  }
  return py::make_tuple(out_boxes, out_scores);
}

py::dict VolumeHeuristic(const std::string& wav, const std::vector<double>& times_s, double window_s,
                         const std::string& measure, const std::vector<int>& channels, double positive_fraction,
                         double negative_fraction, std::optional<double> snr_db, uint64_t seed,
                         const std::optional<std::vector<bool>>& has_vehicle) {
  VolumeOptions volume;
  volume.window_s = window_s;
  const std::optional<VolumeMeasure> m = VolumeMeasureFromName(measure);
  if (!m) throw std::invalid_argument("measure: expected rms, mean-abs or peak, found \"" + measure + "\"");
  volume.measure = *m;
  volume.channels = channels;
  if (std::string error; !volume.IsValid(&error)) throw std::invalid_argument(error);
  HeuristicOptions heuristic{positive_fraction, negative_fraction};
  if (std::string error; !heuristic.IsValid(&error)) throw std::invalid_argument(error);
  if (has_vehicle && has_vehicle->size() != times_s.size()) {
    throw std::invalid_argument("has_vehicle: expected one value per time (" + std::to_string(times_s.size()) +
                                "), found " + std::to_string(has_vehicle->size()));
  }
  if (snr_db && !(*snr_db >= kMinSnrDb && *snr_db <= kMaxSnrDb)) {
    throw std::invalid_argument("snr_db: expected a value in [-200, 400] dB");
  }
  VolumeResult result;
  Classification classification;
  std::vector<double> ratio;
  {
    py::gil_scoped_release release;
    NoiseSpec noise;
    if (snr_db) {
      AudioReader power_reader(wav);
      const std::vector<double> power = ChannelPower(power_reader);
      for (double p : power) noise.sigma.push_back(NoiseSigma(p, *snr_db));
      noise.seed = seed;
    }
    AudioReader reader(wav);
    result = WindowVolumes(reader, times_s, volume, snr_db ? &noise : nullptr);
    ratio.resize(result.volume.size());
    for (size_t i = 0; i < ratio.size(); ++i) {
      ratio[i] = result.max_magnitude > 0 ? result.volume[i] / result.max_magnitude : 0.0;
    }
    classification = ClassifyByVolume(ratio, heuristic);
  }
  py::dict out;
  out["volume"] = F64(static_cast<py::ssize_t>(result.volume.size()), result.volume.data());
  out["max_magnitude"] = result.max_magnitude;
  out["ratio"] = F64(static_cast<py::ssize_t>(ratio.size()), ratio.data());
  std::vector<std::string> labels;
  for (HeuristicLabel l : classification.labels) labels.emplace_back(HeuristicLabelName(l));
  out["labels"] = labels;
  out["positive_threshold"] = classification.positive_threshold;
  out["negative_threshold"] = classification.negative_threshold;
  out["sample_rate"] = result.sample_rate;
  out["channels"] = result.channels;
  if (has_vehicle) {
    const HeuristicPrecision p = MeasurePrecision(classification.labels, *has_vehicle);
    py::dict precision;
    precision["positive"] = p.positive;
    precision["negative"] = p.negative;
    precision["overall"] = p.overall;
    precision["positive_correct"] = p.positive_correct;
    precision["positive_total"] = p.positive_total;
    precision["negative_correct"] = p.negative_correct;
    precision["negative_total"] = p.negative_total;
    out["precision"] = precision;
  }
  return out;
}

}  // namespace
}  // namespace avdet::python

PYBIND11_MODULE(_avdet, m) {
  using namespace avdet;
  using namespace avdet::python;
  m.doc() = "avdet's C++ core; use the avdet package, not this module";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<GroundTruthSet, std::shared_ptr<GroundTruthSet>>(m, "GroundTruthSet")
      .def_property_readonly("keys",
                             [](const GroundTruthSet& g) {
                               std::vector<std::string> keys;
                               keys.reserve(g.NumImages());
                               for (const ImageInfo& i : g.images()) keys.push_back(i.key);
                               return keys;
                             })
      .def_property_readonly("ids",
                             [](const GroundTruthSet& g) {
                               I64 ids(static_cast<py::ssize_t>(g.NumImages()));
                               for (size_t i = 0; i < g.NumImages(); ++i) ids.mutable_data()[i] = g.images()[i].id.value_or(-1);
                               return ids;
                             })
      .def_property_readonly("sizes",
                             [](const GroundTruthSet& g) {
                               I64 sizes({static_cast<py::ssize_t>(g.NumImages()), py::ssize_t{2}});
                               for (size_t i = 0; i < g.NumImages(); ++i) {
                                 sizes.mutable_data()[2 * i] = g.images()[i].width;
                                 sizes.mutable_data()[2 * i + 1] = g.images()[i].height;
                               }
                               return sizes;
                             })
      .def_readonly("path", &GroundTruthSet::path)
      .def_readonly("class_names", &GroundTruthSet::class_names)
      .def_readonly("notes", &GroundTruthSet::notes)
      .def("__len__", &GroundTruthSet::NumImages)
      .def("num_boxes", &GroundTruthSet::NumBoxes)
      .def("arrays", [](const GroundTruthSet& g) { return FlatArrays(g, g.NumImages(), false); });

  py::class_<Predictions>(m, "PredictionSet")
      .def_property_readonly("num_read", [](const Predictions& p) { return p.set.num_read; })
      .def_property_readonly("num_dropped_unknown", [](const Predictions& p) { return p.set.num_dropped_unknown; })
      .def_property_readonly("class_names", [](const Predictions& p) { return p.set.class_names; })
      .def_readonly("naming", &Predictions::naming)
      .def("__len__", [](const Predictions& p) { return p.set.NumBoxes(); })
      .def("arrays", [](const Predictions& p) { return FlatArrays(p.set, p.set.NumImages(), true); });

  py::class_<Scored>(m, "Scored")
      .def("json", &Scored::Json)
      .def("per_image", &Scored::PerImageAll)
      .def_property_readonly("warnings", [](const Scored& s) { return s.run.warnings; })
      .def_property_readonly("notes", [](const Scored& s) { return s.run.notes; });

  py::class_<Evaluator>(m, "Evaluator")
      .def(py::init<const py::dict&>())
      .def("add", &Evaluator::Add)
      .def("result", &Evaluator::Result)
      .def("__len__", &Evaluator::NumImages);

  m.def("ground_truth_from_arrays", &GroundTruthFromArrays);
  m.def("predictions_from_arrays", &PredictionsFromArrays);
  m.def("read_ground_truth", &ReadGroundTruthFile);
  m.def("read_predictions", &ReadPredictionsFile);
  m.def("evaluate_sets", &EvaluateSets);
  m.def("score_files", &ScoreFiles);
  m.def("heatmap_to_boxes", &HeatmapToBoxes);
  m.def("parse_iou_thresholds", [](const std::string& text) { return ParseIouThresholds(text); });
  m.def("volume_heuristic", &VolumeHeuristic);
}

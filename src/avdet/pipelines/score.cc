#include "avdet/pipelines/score.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <exception>
#include <memory>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/categories.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/process_memory.h"
#include "avdet/io/splits_reader.h"
#include "avdet/io/yolo_predictions.h"
#include "avdet/metrics/average_precision.h"

namespace avdet {
namespace {

// The names that occur in a set's boxes, in class_names order, with their labels.
template <typename Set>
std::vector<std::pair<std::string, std::vector<int32_t>>> NamesInData(const Set& set) {
  std::vector<size_t> count(set.class_names.size(), 0);
  for (size_t i = 0; i < set.NumImages(); ++i) {
    for (const Detection& d : set.BoxesOf(i)) {
      if (d.label >= 0 && static_cast<size_t>(d.label) < count.size()) ++count[d.label];
    }
  }
  std::vector<std::pair<std::string, std::vector<int32_t>>> out;
  for (size_t l = 0; l < count.size(); ++l) {
    if (count[l] == 0) continue;
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == set.class_names[l]; });
    if (it == out.end()) {
      out.push_back({set.class_names[l], {}});
      it = out.end() - 1;
    }
    it->second.push_back(static_cast<int32_t>(l));
  }
  return out;
}

template <typename Set>
size_t CountUnlabelled(const Set& set) {
  size_t n = 0;
  for (size_t i = 0; i < set.NumImages(); ++i) {
    for (const Detection& d : set.BoxesOf(i)) n += d.label == kNoLabel;
  }
  return n;
}

std::string JoinNames(const std::vector<std::pair<std::string, std::vector<int32_t>>>& names) {
  if (names.empty()) return "none";
  std::string out;
  for (size_t k = 0; k < names.size(); ++k) out += (k ? ", " : "") + PrintableText(names[k].first);
  return out;
}

std::vector<int32_t> LabelsOf(const std::vector<std::pair<std::string, std::vector<int32_t>>>& names,
                              const std::string& name) {
  for (const auto& [n, labels] : names) {
    if (n == name) return labels;
  }
  return {};
}

// The labels whose class name is `name` (every label, used or not).
std::vector<int32_t> LabelsNamed(const std::vector<std::string>& class_names, const std::string& name) {
  std::vector<int32_t> out;
  for (size_t l = 0; l < class_names.size(); ++l) {
    if (class_names[l] == name) out.push_back(static_cast<int32_t>(l));
  }
  return out;
}

// COCO's summary of each split from its accumulation (one class, or one
// pooled selection).
std::vector<CocoSummary> SummaryPerSplit(const std::vector<CocoAccumulation>& accumulation) {
  std::vector<CocoSummary> out;
  for (const CocoAccumulation& a : accumulation) {
    const CocoAccumulation* one[] = {&a};
    out.push_back(SummarizeCoco(one));
  }
  return out;
}

// The mean of the classes' figures, per split and threshold: the split's
// figures of a per-class run.
EvaluationResult MeanOverClasses(const std::vector<ClassScore>& classes, const EvaluationOptions& options,
                                 const std::vector<Split>& splits,
                                 std::vector<std::vector<std::string>>* without_gt) {
  EvaluationResult mean;
  mean.options = options;
  without_gt->assign(splits.size(), {});
  for (size_t s = 0; s < splits.size(); ++s) {
    SplitResult split;
    split.name = splits[s].name;
    split.scene_patterns = splits[s].scene_patterns;
    split.ap.resize(options.iou_thresholds.size());
    std::vector<std::vector<double>> aps(options.iou_thresholds.size());
    std::vector<double> cds;
    for (const ClassScore& c : classes) {
      const SplitResult& r = c.result.splits[s];
      split.num_images = r.num_images;
      split.num_gt += r.num_gt;
      split.num_gt_ignored += r.num_gt_ignored;
      split.num_predictions += r.num_predictions;
      bool defined = false;
      for (size_t t = 0; t < r.ap.size(); ++t) {
        ApResult& m = split.ap[t];
        m.num_positives += r.ap[t].num_positives;
        m.tp += r.ap[t].tp;
        m.fp += r.ap[t].fp;
        m.fn += r.ap[t].fn;
        m.ignored += r.ap[t].ignored;
        if (r.ap[t].ap) {
          aps[t].push_back(*r.ap[t].ap);
          defined = true;
        }
      }
      if (!defined) (*without_gt)[s].push_back(c.name);
      if (r.center_distance.cd) cds.push_back(*r.center_distance.cd);
    }
    for (size_t t = 0; t < split.ap.size(); ++t) {
      split.ap[t].iou_threshold = options.iou_thresholds[t];
      if (aps[t].empty()) {
        split.ap[t].undefined_reason = "no class has ground-truth boxes";
      } else {
        split.ap[t].ap = NumpySum(aps[t]) / static_cast<double>(aps[t].size());
      }
    }
    split.center_distance.min_score = options.center_distance.min_score;
    if (cds.empty()) {
      split.center_distance.undefined_reason = "no class has an image with both ground truth and predictions";
    } else {
      split.center_distance.cd = NumpySum(cds) / static_cast<double>(cds.size());
    }
    mean.splits.push_back(std::move(split));
  }
  return mean;
}

// The foreground and background IoU of the breakdown (ScoreOptions::errors_iou).
std::pair<double, double> ErrorIous(const ScoreOptions& options) {
  const double fg = options.errors_iou ? *options.errors_iou
                    : options.evaluation.iou_thresholds.empty() ? 0.1
                                                                : options.evaluation.iou_thresholds.front();
  return {fg, options.background_iou ? *options.background_iou : std::min(0.1, fg / 2)};
}

}  // namespace

std::vector<double> ParseIouThresholds(std::string_view text) {
  constexpr size_t kMaxThresholds = 1000;
  auto number = [&](std::string_view item, std::string_view whole) {
    double value = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || !std::isfinite(value)) {
      throw std::invalid_argument("--iou: \"" + std::string(whole) + "\" is not a number or a start:stop:step range");
    }
    return value;
  };
  std::vector<double> out;
  size_t begin = 0;
  while (begin <= text.size()) {
    size_t end = text.find(',', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view item = text.substr(begin, end - begin);
    const size_t colon = item.find(':');
    if (colon == std::string_view::npos) {
      out.push_back(number(item, item));
    } else {
      const size_t colon2 = item.find(':', colon + 1);
      if (colon2 == std::string_view::npos || item.find(':', colon2 + 1) != std::string_view::npos) {
        throw std::invalid_argument("--iou: \"" + std::string(item) + "\" is not a start:stop:step range");
      }
      const double start = number(item.substr(0, colon), item);
      const double stop = number(item.substr(colon + 1, colon2 - colon - 1), item);
      const double step = number(item.substr(colon2 + 1), item);
      if (!(step > 0) || stop < start) {
        throw std::invalid_argument("--iou: \"" + std::string(item) + "\" needs stop >= start and a step > 0");
      }
      const double count = std::round((stop - start) / step) + 1;
      if (!(count <= static_cast<double>(kMaxThresholds))) {
        throw std::invalid_argument("--iou: \"" + std::string(item) + "\" gives more than " +
                                    std::to_string(kMaxThresholds) + " thresholds");
      }
      for (double t : NumpyLinspace(start, stop, static_cast<size_t>(count))) out.push_back(t);
    }
    if (out.size() > kMaxThresholds) {
      throw std::invalid_argument("--iou: more than " + std::to_string(kMaxThresholds) + " thresholds");
    }
    begin = end + 1;
  }
  return out;
}

bool ScoreOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (gt_path.empty()) return fail("a ground-truth path is required");
  if (pred_path.empty()) return fail("a predictions path is required");
  for (const std::string& name : classes) {
    if (name.empty()) return fail("--classes: empty class name");
  }
  for (size_t a = 0; a < classes.size(); ++a) {
    for (size_t b = a + 1; b < classes.size(); ++b) {
      if (classes[a] == classes[b]) return fail("--classes: \"" + classes[a] + "\" is named twice");
    }
  }
  for (size_t a = 0; a < evaluation.iou_thresholds.size(); ++a) {
    for (size_t b = a + 1; b < evaluation.iou_thresholds.size(); ++b) {
      char ka[32], kb[32];
      std::snprintf(ka, sizeof ka, "%g", evaluation.iou_thresholds[a]);
      std::snprintf(kb, sizeof kb, "%g", evaluation.iou_thresholds[b]);
      if (std::string_view(ka) == kb) {
        return fail(std::string("--iou: thresholds ") + ka + " are named alike (AP@" + ka +
                    "); give each threshold once");
      }
    }
  }
  if (errors_iou && !(*errors_iou > 0 && *errors_iou <= 1)) return fail("--errors-iou: expected a number in (0, 1]");
  if (background_iou && !(*background_iou >= 0 && *background_iou <= 1)) {
    return fail("--background-iou: expected a number in [0, 1]");
  }
  if (errors) {
    const auto [fg, bg] = ErrorIous(*this);
    if (bg > fg) return fail("--background-iou: expected at most the foreground IoU of the breakdown");
  }
  if ((!static_path.empty() || static_boxes) && !errors) return fail("--static needs --errors");
  if (coco_summary && evaluation.protocol != Protocol::kCoco) {
    return fail("--coco-summary needs --protocol coco");
  }
  return evaluation.IsValid(error);
}

namespace {

// The breakdown of every split into out->errors: classes by `selections`
// (empty: every box one class), each selection a class, or all pooled.
void AddErrors(const GroundTruthSet& gt, const PredictionSet& preds, const ScoreOptions& options,
               const std::vector<std::pair<std::string, LabelSelection>>& selections, bool per_class, ScoreResult* out) {
  ErrorOptions o;
  std::tie(o.foreground_iou, o.background_iou) = ErrorIous(options);
  o.max_dets = options.evaluation.protocol == Protocol::kCoco ? options.evaluation.max_dets : 0;
  o.num_threads = options.evaluation.ResolvedThreads();
  if (!selections.empty()) {
    o.gt_class.assign(gt.class_names.size(), -1);
    o.pred_class.assign(preds.class_names.size(), -1);
    o.unlabelled_class = -1;
    for (size_t c = 0; c < selections.size(); ++c) {
      const int32_t id = per_class ? static_cast<int32_t>(c) : 0;
      for (int32_t l : selections[c].second.gt_labels) {
        if (l >= 0 && static_cast<size_t>(l) < o.gt_class.size()) o.gt_class[static_cast<size_t>(l)] = id;
      }
      for (int32_t l : selections[c].second.pred_labels) {
        if (l >= 0 && static_cast<size_t>(l) < o.pred_class.size()) o.pred_class[static_cast<size_t>(l)] = id;
      }
      if (per_class) out->error_classes.push_back(selections[c].first);
    }
    if (!per_class) out->error_classes.push_back(selections.front().first);
  } else {
    out->error_classes.push_back("all");
  }
  std::vector<std::vector<uint32_t>> lists;
  for (const Split& split : out->splits) {
    std::vector<uint32_t> images;
    for (uint32_t i = 0; i < gt.NumImages(); ++i) {
      if (split.Contains(gt.images()[i])) images.push_back(i);
    }
    lists.push_back(std::move(images));
  }
  const StaticBoxes statics = options.static_boxes ? *options.static_boxes : StaticBoxes{};
  if (!statics.empty() && statics.offsets.size() != gt.NumImages() + 1) {
    throw std::invalid_argument("static boxes: expected one list per ground-truth image");
  }
  out->errors = BreakDownErrors(preds, gt, lists, o, statics, &out->error_types);
  out->static_boxes = statics;
}

// Seconds since `start`, and `start` moved to now.
double Lap(std::chrono::steady_clock::time_point* start) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - *start).count();
  *start = now;
  return s;
}

// Adds `seconds` to the stage `name` (a per-class run meets each stage once
// per class), appending it when new.
void AddStage(ScoreResult* out, const char* name, double seconds, bool beside = false) {
  for (ScoreStage& stage : out->stages) {
    if (stage.name == name) {
      stage.seconds += seconds;
      stage.peak_mib = PeakResidentMib();
      return;
    }
  }
  out->stages.push_back(ScoreStage{name, seconds, PeakResidentMib(), beside});
}

}  // namespace

StaticBoxes ReadStaticBoxes(const std::string& path, const GroundTruthSet& gt) {
  const GroundTruthSet statics = ReadGroundTruth(path);
  std::vector<std::vector<Box>> per_image(gt.NumImages());
  for (size_t i = 0; i < statics.NumImages(); ++i) {
    const ImageInfo& image = statics.images()[i];
    const std::optional<size_t> at = gt.FindByKey(image.key);
    if (!at) {
      if (statics.BoxesOf(i).empty()) continue;  // an image the scored ground truth lacks, with nothing on it
      throw InputError(path, "image \"" + PrintableText(image.key) + "\"",
                       "an image of the ground truth (" + gt.path + "); static vehicles are keyed as the ground truth's images");
    }
    for (const Detection& d : statics.BoxesOf(i)) per_image[*at].push_back(d.box);
  }
  StaticBoxes out;
  out.offsets.push_back(0);
  for (const std::vector<Box>& boxes : per_image) {
    out.boxes.insert(out.boxes.end(), boxes.begin(), boxes.end());
    out.offsets.push_back(static_cast<uint32_t>(out.boxes.size()));
  }
  return out;
}

ScoreResult RunScore(const ScoreOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const FastSession session;  // a dozen jobs one after another: helpers stay awake between them
  ScoreResult out;
  auto clock = std::chrono::steady_clock::now();
  std::error_code ec;
  const bool yolo_predictions = std::filesystem::is_directory(options.pred_path, ec);
  // A COCO results file is parsed in chunks (ResultsParse) that need no
  // ground truth: with more than one thread, one reads the ground truth and
  // then joins the others on the chunks. Errors keep their order: the
  // ground truth's first.
  const int threads = options.evaluation.ResolvedThreads();
  std::unique_ptr<ResultsParse> parse;
  std::exception_ptr pred_error, gt_error;
  if (!yolo_predictions) {
    try {
      parse = std::make_unique<ResultsParse>(options.pred_path);
    } catch (...) {
      pred_error = std::current_exception();
    }
    AddStage(&out, "map the predictions", Lap(&clock));
  }
  std::shared_ptr<const GroundTruthSet> gt_set;
  double gt_seconds = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // A COCO ground-truth file is read in parts too (CocoGroundTruthParse):
  // its annotations in chunks, which every thread takes before the
  // predictions' so that the set is ready first; a directory in one piece.
  std::unique_ptr<CocoGroundTruthParse> gt_parse;
  auto open_gt = [&] {
    try {
      gt_parse = StartCocoGroundTruthParse(options.gt_path, options.gt_read);
      if (!gt_parse) gt_set = std::make_shared<const GroundTruthSet>(ReadGroundTruth(options.gt_path, options.gt_read));
    } catch (...) {
      gt_error = std::current_exception();
    }
    if (!gt_parse) gt_seconds = since_start();
  };
  auto take_gt = [&] {
    if (!gt_parse) return;
    try {
      gt_set = std::make_shared<const GroundTruthSet>(gt_parse->Take());
    } catch (...) {
      gt_error = std::current_exception();
    }
    gt_parse.reset();
  };
  if (parse && threads > 1) {
    // Share 0 (the caller's, at once) opens the ground truth while the
    // others parse predictions; then every share takes the ground truth's
    // parts, then the predictions' chunks, until none is left. The share
    // that finishes the ground truth's last part puts the set together.
    std::atomic<bool> opened{false};
    std::atomic<double> gt_done{0};  // when the set was put together
    ParallelFor(static_cast<size_t>(threads), threads, [&](size_t share) {
      if (share == 0) {
        open_gt();
        opened.store(true, std::memory_order_release);
      }
      while (!opened.load(std::memory_order_acquire)) {
        if (!parse->ParseNext()) std::this_thread::yield();
      }
      if (gt_parse) {
        while (gt_parse->ParseNext()) {
        }
        double none = 0;
        if (gt_parse->Assembled()) gt_done.compare_exchange_strong(none, since_start());
      }
      while (parse->ParseNext()) {
      }
    });
    const bool in_parts = gt_parse != nullptr;
    take_gt();
    AddStage(&out, "read ground truth", in_parts ? gt_done.load() : gt_seconds);
    AddStage(&out, "parse predictions", since_start(), true);
  } else {
    open_gt();
    take_gt();
    gt_seconds = since_start();
    AddStage(&out, "read ground truth", gt_seconds);
    if (parse) {
      while (parse->ParseNext()) {
      }
      AddStage(&out, "parse predictions", since_start() - gt_seconds);
    }
  }
  clock = std::chrono::steady_clock::now();
  if (gt_error) std::rethrow_exception(gt_error);
  if (pred_error) std::rethrow_exception(pred_error);
  const GroundTruthSet& gt = *gt_set;
  out.notes = gt.notes;
  const bool select = !options.classes.empty() || options.per_class;

  std::optional<CategoryNames> categories;
  if (yolo_predictions) {
    bool any = false;
    for (auto it = std::filesystem::directory_iterator(options.pred_path, ec);
         !ec && it != std::filesystem::directory_iterator() && !any; it.increment(ec)) {
      any = it->path().extension() == ".txt";
    }
    if (!any) {
      throw InputError(options.pred_path, "",
                       "is a directory without YOLO prediction files (<stem>.txt); expected a COCO results "
                       "JSON file or a directory of YOLO prediction files");
    }
  }
  if (select || !options.pred_categories.empty()) {
    const PredictionFileKind kind =
        yolo_predictions ? PredictionFileKind::kYoloFiles : PredictionFileKind::kCocoResults;
    categories = PredCategoriesFromSpec(options.pred_categories, gt, kind);
    if (options.pred_categories.empty() && categories->spec == "ultralytics") {
      out.notes.push_back("category ids read as " + categories->description +
                          " (what Ultralytics val save_json writes for a dataset of its own); pass --pred-categories "
                          "yolov5 for 0-based ids, coco for COCO ids");
    }
  }
  const CategoryNames* names = categories ? &*categories : nullptr;
  PredictionSet preds;
  if (yolo_predictions) {
    preds = ReadYoloPredictions(options.pred_path, gt, YoloPredictionReadOptions{options.drop_unknown, names});
    AddStage(&out, "read predictions", Lap(&clock));
  } else {
    preds = parse->Resolve(gt, ResultsReadOptions{options.drop_unknown, names});
    parse.reset();  // the file and its chunks
    AddStage(&out, "resolve image keys and classes", Lap(&clock));
  }
  out.num_predictions_read = preds.num_read;
  out.num_predictions_dropped = preds.num_dropped_unknown;
  out.num_predictions = preds.NumBoxes();
  if (preds.num_dropped_unknown > 0) {
    if (preds.NumBoxes() == 0) {
      throw InputError(options.pred_path, "",
                       "--drop-unknown dropped every prediction (" + std::to_string(preds.num_read) +
                           "): none of their images is in the ground truth (" + options.gt_path +
                           "); the image keys of the two files do not match (docs/formats.md, image keys)");
    }
    out.warnings.push_back("dropped " + std::to_string(preds.num_dropped_unknown) + " of " +
                           std::to_string(preds.num_read) + " predictions whose image is not in " +
                           options.gt_path);
  }
  std::vector<Split> splits = options.splits                ? *options.splits
                              : options.splits_path.empty() ? std::vector<Split>{FullSplit()}
                                                            : ReadSplits(options.splits_path);
  const ScoreOptions* scoring = &options;
  ScoreOptions with_statics;
  if (!options.static_path.empty() && !options.static_boxes) {
    with_statics = options;
    with_statics.static_boxes = ReadStaticBoxes(options.static_path, gt);
    scoring = &with_statics;
    AddStage(&out, "read static vehicles", Lap(&clock));
  }
  ScoreResult scored = ScoreSets(std::move(gt_set), preds, std::move(splits), *scoring,
                                 names ? names->description : std::string("nothing"));
  scored.num_predictions_read = out.num_predictions_read;
  scored.num_predictions_dropped = out.num_predictions_dropped;
  scored.warnings.insert(scored.warnings.begin(), out.warnings.begin(), out.warnings.end());
  scored.notes.insert(scored.notes.end(), out.notes.begin() + static_cast<std::ptrdiff_t>(gt.notes.size()),
                      out.notes.end());
  scored.stages.insert(scored.stages.begin(), out.stages.begin(), out.stages.end());
  return scored;
}

ScoreResult ScoreSets(std::shared_ptr<const GroundTruthSet> gt_set, const PredictionSet& preds, std::vector<Split> splits,
                      const ScoreOptions& options, const std::string& pred_naming) {
  if (std::string error; !options.evaluation.IsValid(&error)) throw std::invalid_argument(error);
  ScoreResult out;
  if (!gt_set) throw std::invalid_argument("ScoreSets: no ground truth");
  out.gt = std::move(gt_set);
  const GroundTruthSet& gt = *out.gt;
  out.notes = gt.notes;
  out.num_gt_boxes = gt.NumBoxes();
  out.num_predictions_read = preds.num_read;
  out.num_predictions = preds.NumBoxes();
  out.splits = std::move(splits);
  if (const std::optional<BoxCountExcess> e = FindBoxCountExcess(preds, gt)) {
    throw InputError(e->predictions ? options.pred_path : options.gt_path,
                     "image \"" + PrintableText(gt.images()[e->image].key) + "\"",
                     std::to_string(e->count) + (e->predictions ? " predictions" : " ground-truth boxes") +
                         " in one image; expected at most " + std::to_string(kMaxBoxesPerImage) +
                         " per image (the matching is quadratic, CD's assignment cubic, in their number)");
  }
  const bool select = !options.classes.empty() || options.per_class;
  EvaluationOptions evaluation = options.evaluation;
  std::optional<std::pair<std::string, LabelSelection>> pooled_selection;
  if (!select) {
    if (preds.num_category_ids > 1) {
      out.warnings.push_back("the predictions carry " + std::to_string(preds.num_category_ids) +
                             " category ids, all pooled into one class with every ground-truth box; select "
                             "classes with --classes NAME,... or score each with --per-class");
    }
  } else {
    // Names on each side, as they occur in the data.
    const auto gt_names = NamesInData(gt);
    const auto pred_names = NamesInData(preds);
    if (const size_t n = CountUnlabelled(gt)) {
      throw InputError(options.gt_path, "",
                       std::to_string(n) + " ground-truth box(es) have no class (no category_id), which "
                                           "--classes and --per-class need");
    }
    if (const size_t n = CountUnlabelled(preds)) {
      throw InputError(options.pred_path, "",
                       std::to_string(n) + " prediction(s) have no category_id, which --classes and "
                                           "--per-class need");
    }
    std::vector<std::string> selection = options.classes;
    for (const std::string& name : selection) {
      const std::vector<int32_t> gt_labels = LabelsOf(gt_names, name);
      if (!gt_labels.empty() && LabelsOf(pred_names, name).empty()) {
        // The ground truth has the class and no prediction is named so: the
        // ids are likely read by the wrong source.
        size_t boxes = 0;
        for (size_t i = 0; i < gt.NumImages(); ++i) {
          for (const Detection& d : gt.BoxesOf(i)) {
            boxes += std::find(gt_labels.begin(), gt_labels.end(), d.label) != gt_labels.end();
          }
        }
        out.warnings.push_back("no prediction is of class \"" + PrintableText(name) + "\" as " + pred_naming +
                               " name the ids, while the ground truth has " + std::to_string(boxes) + " box" +
                               (boxes == 1 ? "" : "es") + " of it; check --pred-categories (docs/formats.md, Classes)");
      }
      if (gt_labels.empty() && LabelsOf(pred_names, name).empty()) {
        throw InputError(options.gt_path, "",
                         "--classes: no ground-truth box or prediction has the class \"" + PrintableText(name) +
                             "\" (names compare exactly); the ground truth has: " + JoinNames(gt_names) +
                             "; the predictions (" + options.pred_path + ", named by " + pred_naming + ") have: " +
                             JoinNames(pred_names));
      }
    }
    if (selection.empty()) {
      for (const auto& entry : gt_names) selection.push_back(entry.first);
      for (const auto& entry : pred_names) {
        if (LabelsOf(gt_names, entry.first).empty()) selection.push_back(entry.first);
      }
    }
    out.selection = selection;
    // One selection per class, or all of them pooled into one.
    std::vector<std::pair<std::string, LabelSelection>> selections;
    for (const std::string& name : selection) {
      LabelSelection labels;
      labels.active = true;
      labels.gt_labels = LabelsOf(gt_names, name);
      labels.pred_labels = LabelsOf(pred_names, name);
      if (options.per_class || selections.empty()) {
        selections.emplace_back(name, labels);
      } else {
        LabelSelection& pooled = selections.front().second;
        pooled.gt_labels.insert(pooled.gt_labels.end(), labels.gt_labels.begin(), labels.gt_labels.end());
        pooled.pred_labels.insert(pooled.pred_labels.end(), labels.pred_labels.begin(), labels.pred_labels.end());
      }
    }
    if (options.per_class) {
      out.per_class = true;
      for (const auto& [name, labels] : selections) {
        ClassScore c;
        c.name = name;
        EvaluationOptions class_evaluation = evaluation;
        class_evaluation.labels = labels;
        auto clock = std::chrono::steady_clock::now();
        c.images = MatchImages(preds, gt, class_evaluation);
        AddStage(&out, "per-image matching", Lap(&clock));
        if (class_evaluation.center_distance_enabled) {
          MeasureCenterDistances(preds, gt, class_evaluation, &c.images);
          AddStage(&out, "CD assignment", Lap(&clock));
        }
        c.result = CombineSplits(c.images, gt, out.splits, class_evaluation);
        AddStage(&out, "combine splits", Lap(&clock));
        if (options.coco_summary) {
          c.accumulation = AccumulateCoco(preds, gt, out.splits, labels, evaluation.num_threads);
          c.summary = SummaryPerSplit(c.accumulation);
          AddStage(&out, "COCO summary", Lap(&clock));
        }
        out.classes.push_back(std::move(c));
      }
      out.result = MeanOverClasses(out.classes, evaluation, out.splits, &out.without_gt);
      if (options.coco_summary) {
        for (size_t s = 0; s < out.splits.size(); ++s) {
          std::vector<const CocoAccumulation*> all;
          for (const ClassScore& c : out.classes) all.push_back(&c.accumulation[s]);
          out.coco_summary.push_back(SummarizeCoco(all));
        }
      }
      if (options.errors) {
        auto clock = std::chrono::steady_clock::now();
        AddErrors(gt, preds, options, selections, true, &out);
        AddStage(&out, "error breakdown", Lap(&clock));
      }
      return out;
    }
    evaluation.labels = selections.front().second;
    pooled_selection = selections.front();
  }
  // Pooled: every box (no class option), or the selected classes as one.
  auto clock = std::chrono::steady_clock::now();
  out.images = MatchImages(preds, gt, evaluation);
  AddStage(&out, "per-image matching", Lap(&clock));
  if (evaluation.center_distance_enabled) {
    MeasureCenterDistances(preds, gt, evaluation, &out.images);
    AddStage(&out, "CD assignment", Lap(&clock));
  }
  out.result = CombineSplits(out.images, gt, out.splits, evaluation);
  AddStage(&out, "combine splits", Lap(&clock));
  if (options.coco_summary) {
    out.coco_summary =
        SummaryPerSplit(AccumulateCoco(preds, gt, out.splits, evaluation.labels, evaluation.num_threads));
    AddStage(&out, "COCO summary", Lap(&clock));
  }
  if (options.errors) {
    std::vector<std::pair<std::string, LabelSelection>> selections;
    if (pooled_selection) selections.push_back(*pooled_selection);
    AddErrors(gt, preds, options, selections, false, &out);
    AddStage(&out, "error breakdown", Lap(&clock));
  }
  return out;
}

}  // namespace avdet

namespace avdet {

IncrementalScore::IncrementalScore(const ScoreOptions& options, std::vector<Split> splits)
    : options_(options), splits_(std::move(splits)) {
  if (std::string error; !options_.evaluation.IsValid(&error)) throw std::invalid_argument(error);
  if (options_.coco_summary) {
    throw std::invalid_argument("COCO's summary needs every prediction at once; score the whole set instead");
  }
  if (options_.errors) {
    throw std::invalid_argument("the error breakdown needs every prediction at once; score the whole set instead");
  }
  if (splits_.empty()) splits_.push_back(FullSplit());
  options_.evaluation.num_threads = 1;
  pooled_.images.matches = MatchTable(options_.evaluation.iou_thresholds.size());
  GroundTruthSet nothing;
  nothing.Assign({ImageInfo{}}, std::vector<std::vector<Detection>>(1));
  PredictionSet none;
  none.Assign(1, {}, {});
  empty_ = Measure(nothing, none, LabelSelection{});
}

ImageEvaluations IncrementalScore::Measure(const GroundTruthSet& gt, const PredictionSet& preds,
                                           const LabelSelection& labels) const {
  EvaluationOptions e = options_.evaluation;
  e.labels = labels;
  return EvaluateImages(preds, gt, e);
}

void IncrementalScore::Extend(Track* track, const ImageEvaluations& image) const {
  ImageEvaluations& all = track->images;
  all.matches.Append(image.matches);
  all.center_distance.insert(all.center_distance.end(), image.center_distance.begin(), image.center_distance.end());
  all.num_gt.insert(all.num_gt.end(), image.num_gt.begin(), image.num_gt.end());
  all.num_gt_ignored.insert(all.num_gt_ignored.end(), image.num_gt_ignored.begin(), image.num_gt_ignored.end());
  all.num_predictions.insert(all.num_predictions.end(), image.num_predictions.begin(), image.num_predictions.end());
}

void IncrementalScore::Add(const ImageInfo& image, const std::vector<Detection>& gt,
                           const std::vector<std::string>& gt_names, const std::vector<Detection>& preds,
                           const std::vector<std::string>& pred_names) {
  if (keys_.count(image.key)) {
    throw std::invalid_argument("image \"" + PrintableText(image.key) + "\" was added before; add each image once");
  }
  auto check_labels = [](const std::vector<Detection>& boxes, const std::vector<std::string>& names,
                         const char* what) {
    for (const Detection& d : boxes) {
      if (d.label != kNoLabel && (d.label < 0 || static_cast<size_t>(d.label) >= names.size())) {
        throw std::invalid_argument(std::string(what) + " label " + std::to_string(d.label) + " has no name (" +
                                    std::to_string(names.size()) + " names)");
      }
    }
  };
  check_labels(gt, gt_names, "a ground-truth");
  check_labels(preds, pred_names, "a prediction's");
  if (gt.size() > kMaxBoxesPerImage || preds.size() > kMaxBoxesPerImage) {
    const bool p = preds.size() > kMaxBoxesPerImage;
    throw InputError(p ? options_.pred_path : options_.gt_path, "image \"" + PrintableText(image.key) + "\"",
                     std::to_string(p ? preds.size() : gt.size()) + (p ? " predictions" : " ground-truth boxes") +
                         " in one image; expected at most " + std::to_string(kMaxBoxesPerImage) + " per image");
  }
  ImageInfo info = image;
  info.scene = SceneOfKey(info.key);
  GroundTruthSet g;
  g.Assign({info}, std::vector<std::vector<Detection>>{gt});
  g.class_names = gt_names;
  PredictionSet p;
  p.class_names = pred_names;
  const std::vector<uint32_t> image_of(preds.size(), 0);
  std::vector<uint32_t> position(preds.size());
  for (size_t k = 0; k < preds.size(); ++k) position[k] = static_cast<uint32_t>(num_predictions_ + k);
  p.Assign(1, preds, image_of, position);
  const bool select = !options_.classes.empty() || options_.per_class;
  if (select) {
    if (const size_t n = CountUnlabelled(g)) {
      throw InputError(options_.gt_path, image.key,
                       std::to_string(n) + " ground-truth box(es) have no class, which classes and per_class need");
    }
    if (const size_t n = CountUnlabelled(p)) {
      throw InputError(options_.pred_path, image.key,
                       std::to_string(n) + " prediction(s) have no class, which classes and per_class need");
    }
  }

  // The labels of one name on each side of this image.
  auto labels_of = [&](const std::string& name) {
    LabelSelection labels;
    labels.active = true;
    labels.gt_labels = LabelsNamed(gt_names, name);
    labels.pred_labels = LabelsNamed(pred_names, name);
    return labels;
  };
  std::set<std::string> names_here;
  for (const Detection& d : gt) {
    if (d.label == kNoLabel) continue;
    seen_gt_names_.insert(gt_names[static_cast<size_t>(d.label)]);
    names_here.insert(gt_names[static_cast<size_t>(d.label)]);
  }
  for (const Detection& d : preds) {
    if (d.label == kNoLabel) continue;
    seen_pred_names_.insert(pred_names[static_cast<size_t>(d.label)]);
    names_here.insert(pred_names[static_cast<size_t>(d.label)]);
  }
  if (!options_.per_class) {
    LabelSelection labels;
    if (select) {
      labels.active = true;
      for (const std::string& name : options_.classes) {
        const LabelSelection one = labels_of(name);
        labels.gt_labels.insert(labels.gt_labels.end(), one.gt_labels.begin(), one.gt_labels.end());
        labels.pred_labels.insert(labels.pred_labels.end(), one.pred_labels.begin(), one.pred_labels.end());
      }
    }
    Extend(&pooled_, Measure(g, p, labels));
  } else {
    // Classes first seen here start with an empty record of every earlier image.
    for (const std::string& name : names_here) {
      if (classes_.count(name)) continue;
      if (!options_.classes.empty() &&
          std::find(options_.classes.begin(), options_.classes.end(), name) == options_.classes.end()) {
        continue;
      }
      Track& track = classes_[name];
      track.images.matches = MatchTable(options_.evaluation.iou_thresholds.size());
      for (size_t i = 0; i < images_.size(); ++i) Extend(&track, empty_);
    }
    for (auto& [name, track] : classes_) Extend(&track, Measure(g, p, labels_of(name)));
  }
  keys_.insert(info.key);
  images_.push_back(std::move(info));
  num_gt_boxes_ += gt.size();
  num_predictions_ += preds.size();
}

ScoreResult IncrementalScore::Result(const std::vector<std::string>& class_order) const {
  ScoreResult out;
  auto gt = std::make_shared<GroundTruthSet>();
  gt->Assign(images_, std::vector<std::vector<Detection>>(images_.size()));
  out.gt = gt;
  out.num_gt_boxes = num_gt_boxes_;
  out.num_predictions_read = num_predictions_;
  out.num_predictions = num_predictions_;
  out.splits = splits_;
  for (const std::string& name : options_.classes) {
    if (!seen_gt_names_.count(name) && !seen_pred_names_.count(name)) {
      throw InputError(options_.gt_path, "",
                       "classes: no ground-truth box or prediction has the class \"" + PrintableText(name) +
                           "\" (names compare exactly)");
    }
  }
  const EvaluationOptions& evaluation = options_.evaluation;
  if (!options_.per_class) {
    if (options_.classes.empty() && seen_pred_names_.size() > 1) {
      out.warnings.push_back("the predictions carry " + std::to_string(seen_pred_names_.size()) +
                             " classes, all pooled into one class with every ground-truth box; select "
                             "classes or score each with per_class");
    }
    out.selection = options_.classes;
    out.images = pooled_.images;
    out.result = CombineSplits(out.images, *out.gt, out.splits, evaluation);
    return out;
  }
  std::vector<std::string> selection = options_.classes;
  if (selection.empty()) {
    // Each side's names in class_order, then those it lacks in text order.
    auto rank = [&](const std::string& name) {
      const auto it = std::find(class_order.begin(), class_order.end(), name);
      return static_cast<size_t>(it - class_order.begin());
    };
    auto ordered = [&](std::vector<std::string> names) {
      std::stable_sort(names.begin(), names.end(),
                       [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
      return names;
    };
    selection = ordered({seen_gt_names_.begin(), seen_gt_names_.end()});
    std::vector<std::string> pred_only;
    for (const std::string& name : seen_pred_names_) {
      if (!seen_gt_names_.count(name)) pred_only.push_back(name);
    }
    for (const std::string& name : ordered(pred_only)) selection.push_back(name);
  }
  out.per_class = true;
  out.selection = selection;
  for (const std::string& name : selection) {
    ClassScore c;
    c.name = name;
    c.images = classes_.at(name).images;  // every name seen has a track
    c.result = CombineSplits(c.images, *out.gt, out.splits, evaluation);
    out.classes.push_back(std::move(c));
  }
  out.result = MeanOverClasses(out.classes, evaluation, out.splits, &out.without_gt);
  return out;
}

}  // namespace avdet

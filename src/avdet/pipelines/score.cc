#include "avdet/pipelines/score.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/categories.h"
#include "avdet/io/coco_reader.h"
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
  if (coco_summary && evaluation.protocol != Protocol::kCoco) {
    return fail("--coco-summary needs --protocol coco");
  }
  return evaluation.IsValid(error);
}

ScoreResult RunScore(const ScoreOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  ScoreResult out;
  out.gt = ReadGroundTruth(options.gt_path, options.gt_read);
  const GroundTruthSet& gt = out.gt;
  out.notes = gt.notes;
  const bool select = !options.classes.empty() || options.per_class;

  std::optional<CategoryNames> categories;
  std::error_code ec;
  const bool yolo_predictions = std::filesystem::is_directory(options.pred_path, ec);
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
    if (yolo_predictions && options.pred_categories.empty()) {
      categories = gt.source == GroundTruthSource::kYolo ? CategoriesFromClassNames(gt) : Coco80Categories();
    } else {
      categories = PredCategoriesFromSpec(options.pred_categories, gt);
    }
  }
  const CategoryNames* names = categories ? &*categories : nullptr;
  PredictionSet preds =
      yolo_predictions
          ? ReadYoloPredictions(options.pred_path, gt, YoloPredictionReadOptions{options.drop_unknown, names})
          : ReadCocoResults(options.pred_path, gt, ResultsReadOptions{options.drop_unknown, names});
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
  out.splits = options.splits_path.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(options.splits_path);

  EvaluationOptions evaluation = options.evaluation;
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
      if (LabelsOf(gt_names, name).empty() && LabelsOf(pred_names, name).empty()) {
        throw InputError(options.gt_path, "",
                         "--classes: no ground-truth box or prediction has the class \"" + PrintableText(name) +
                             "\" (names compare exactly); the ground truth has: " + JoinNames(gt_names) +
                             "; the predictions (" + options.pred_path + ", named by " +
                             (names ? names->description : std::string("nothing")) + ") have: " +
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
        c.images = EvaluateImages(preds, gt, class_evaluation);
        c.result = CombineSplits(c.images, gt, out.splits, class_evaluation);
        if (options.coco_summary) {
          c.accumulation = AccumulateCoco(preds, gt, out.splits, labels, evaluation.num_threads);
          c.summary = SummaryPerSplit(c.accumulation);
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
      return out;
    }
    evaluation.labels = selections.front().second;
  }
  // Pooled: every box (no class option), or the selected classes as one.
  out.images = EvaluateImages(preds, gt, evaluation);
  out.result = CombineSplits(out.images, gt, out.splits, evaluation);
  if (options.coco_summary) {
    out.coco_summary =
        SummaryPerSplit(AccumulateCoco(preds, gt, out.splits, evaluation.labels, evaluation.num_threads));
  }
  return out;
}

}  // namespace avdet

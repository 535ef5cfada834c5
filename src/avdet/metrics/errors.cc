#include "avdet/metrics/errors.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <numeric>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/metrics/iou.h"

namespace avdet {

const char* ErrorTypeName(ErrorType type) {
  switch (type) {
    case ErrorType::kNone: return "";
    case ErrorType::kClassification: return "classification";
    case ErrorType::kLocalisation: return "localisation";
    case ErrorType::kBoth: return "both";
    case ErrorType::kDuplicate: return "duplicate";
    case ErrorType::kBackground: return "background";
    case ErrorType::kMissed: return "missed";
    case ErrorType::kStatic: return "static";
    case ErrorType::kFalseNegative: return "false_negative";
  }
  return "";
}

bool ErrorOptions::IsValid(std::string* error) const {
  if (!(foreground_iou > 0.0 && foreground_iou <= 1.0)) return Invalid(error, "foreground IoU: expected a number in (0, 1]");
  if (!(background_iou >= 0.0 && background_iou <= foreground_iou)) {
    return Invalid(error, "background IoU: expected a number in [0, the foreground IoU]");
  }
  if (max_dets < 0) return Invalid(error, "max_dets: expected 0 (keep all) or more");
  if (num_threads < 1) return Invalid(error, "threads: expected 1 or more");
  if (unlabelled_class < -1) return Invalid(error, "unlabelled class: expected -1 or a class id >= 0");
  for (const auto* classes : {&gt_class, &pred_class}) {
    for (int32_t c : *classes) {
      if (c < -1) return Invalid(error, "class map: expected -1 or class ids >= 0");
    }
  }
  return true;
}

namespace {

// The slots of ErrorSummary::dap and counts.
enum Slot : size_t {
  kSlotClassification = 0,
  kSlotLocalisation,
  kSlotBoth,
  kSlotDuplicate,
  kSlotBackground,
  kSlotMissed,
  kSlotStatic,
  kSlotFalsePositives,
  kSlotFalseNegatives,
};

size_t SlotOf(ErrorType type) {
  switch (type) {
    case ErrorType::kClassification: return kSlotClassification;
    case ErrorType::kLocalisation: return kSlotLocalisation;
    case ErrorType::kBoth: return kSlotBoth;
    case ErrorType::kDuplicate: return kSlotDuplicate;
    case ErrorType::kBackground: return kSlotBackground;
    case ErrorType::kMissed: return kSlotMissed;
    case ErrorType::kStatic: return kSlotStatic;
    default: return kSlotFalsePositives;
  }
}

// One kept, non-ignored prediction of an image, in evaluation order.
struct PredRecord {
  uint32_t flat = 0;      // index into the prediction set
  int32_t cls = 0;        // class id
  double score = 0.0;
  bool tp = false;
  ErrorType type = ErrorType::kNone;  // kNone for a true positive
  int32_t fix_class = -1;  // classification / localisation: the class it is a TP of when fixed; -1 removed
};

// One non-ignored ground truth that no prediction matched.
struct GtRecord {
  int32_t cls = 0;
  bool missed = false;  // else a fix accounts for it
};

struct ImageRecords {
  std::vector<PredRecord> preds;
  std::vector<GtRecord> unmatched;
  std::vector<std::pair<int32_t, int32_t>> positives;  // (class, count) of non-ignored ground truth
};

int32_t ClassOf(const std::vector<int32_t>& map, int32_t label, int32_t unlabelled) {
  if (label == kNoLabel) return unlabelled;
  if (map.empty()) return 0;
  if (label < 0 || static_cast<size_t>(label) >= map.size()) return -1;
  return map[static_cast<size_t>(label)];
}

// TIDE's first index of the largest value (numpy argmax) over j of value(j).
template <typename Value>
std::pair<size_t, double> ArgMax(size_t n, Value&& value) {
  size_t best = 0;
  double v = n ? value(0) : 0.0;
  for (size_t j = 1; j < n; ++j) {
    const double x = value(j);
    if (x > v) {
      v = x;
      best = j;
    }
  }
  return {best, v};
}

struct ImageScratch {
  std::vector<uint32_t> gt_index, ignore_index, order;
  std::vector<int32_t> gt_cls, ignore_cls, sorted_cls, cls_of;
  std::vector<double> iou;
  std::vector<uint8_t> used, usable, fixed_by_one;
  std::vector<int8_t> pred_state;
};

// The matching and error types of one image (the header's definition).
void EvaluateImage(std::span<const Detection> preds, std::span<const uint32_t> file_order, uint32_t pred_base,
                   std::span<const Detection> gts, uint32_t gt_base, std::span<const Box> statics,
                   const ErrorOptions& o, ImageRecords* out, std::vector<ErrorType>* pred_types,
                   std::vector<ErrorType>* gt_types, std::vector<uint8_t>* static_hit, uint32_t static_base) {
  const double tf = o.foreground_iou, tb = o.background_iou;
  // Buffers kept per thread: an image costs no allocation but its records'.
  thread_local ImageScratch scratch;
  ImageScratch& w = scratch;
  // The ground truth: non-ignored boxes of a selected class, and ignore regions.
  std::vector<uint32_t>& gt_index = w.gt_index;
  std::vector<uint32_t>& ignore_index = w.ignore_index;
  std::vector<int32_t>& gt_cls = w.gt_cls;
  std::vector<int32_t>& ignore_cls = w.ignore_cls;
  gt_index.clear();
  ignore_index.clear();
  gt_cls.clear();
  ignore_cls.clear();
  for (uint32_t j = 0; j < gts.size(); ++j) {
    const int32_t c = ClassOf(o.gt_class, gts[j].label, o.unlabelled_class);
    if (c < 0) continue;
    if (gts[j].ignore || gts[j].crowd) {
      ignore_index.push_back(j);
      ignore_cls.push_back(c);
    } else {
      gt_index.push_back(j);
      gt_cls.push_back(c);
    }
  }
  w.sorted_cls.assign(gt_cls.begin(), gt_cls.end());
  std::sort(w.sorted_cls.begin(), w.sorted_cls.end());
  out->positives.clear();
  for (size_t k = 0; k < w.sorted_cls.size();) {
    size_t e = k;
    while (e < w.sorted_cls.size() && w.sorted_cls[e] == w.sorted_cls[k]) ++e;
    out->positives.emplace_back(w.sorted_cls[k], static_cast<int32_t>(e - k));
    k = e;
  }
  // The predictions of a selected class, highest score first, ties in file order.
  std::vector<uint32_t>& order = w.order;
  std::vector<int32_t>& cls_of = w.cls_of;
  order.clear();
  cls_of.assign(preds.size(), -1);
  for (uint32_t i = 0; i < preds.size(); ++i) {
    cls_of[i] = ClassOf(o.pred_class, preds[i].label, o.unlabelled_class);
    if (cls_of[i] >= 0) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (preds[a].score != preds[b].score) return preds[a].score > preds[b].score;
    return file_order[a] < file_order[b];
  });
  if (o.max_dets > 0 && order.size() > static_cast<size_t>(o.max_dets)) order.resize(static_cast<size_t>(o.max_dets));
  const size_t n = order.size(), m = gt_index.size();
  std::vector<double>& iou = w.iou;
  iou.resize(n * m);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < m; ++j) iou[i * m + j] = Iou(preds[order[i]].box, gts[gt_index[j]].box, IouConvention::kContinuous);
  }
  // Greedy matching, per class.
  std::vector<uint8_t>& used = w.used;
  used.assign(m, 0);
  std::vector<int8_t>& pred_state = w.pred_state;  // 1 matched, -1 ignored, 0 unmatched
  pred_state.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const int32_t c = cls_of[order[i]];
    const auto [j, v] = ArgMax(m, [&](size_t j) { return !used[j] && gt_cls[j] == c ? iou[i * m + j] : 0.0; });
    if (m && v >= tf) {
      used[j] = 1;
      pred_state[i] = 1;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (pred_state[i] != 0) continue;
    for (size_t r = 0; r < ignore_index.size(); ++r) {
      if (ignore_cls[r] == cls_of[order[i]] &&
          Iou(preds[order[i]].box, gts[ignore_index[r]].box, IouConvention::kContinuous, true) > tf) {
        pred_state[i] = -1;
        break;
      }
    }
  }
  // The errors, in score order; a localisation or classification error
  // takes its ground truth when that is unmatched and no higher-scored
  // error took it.
  std::vector<uint8_t>& fixed_by_one = w.fixed_by_one;  // per ground truth: an error's fix already takes it
  fixed_by_one.assign(m, 0);
  std::vector<uint8_t>& usable = w.usable;
  usable.assign(m, 0);
  for (size_t i = 0; i < n; ++i) {
    if (pred_state[i] < 0) continue;
    const uint32_t p = order[i];
    PredRecord rec;
    rec.flat = pred_base + p;
    rec.cls = cls_of[p];
    rec.score = preds[p].score;
    rec.tp = pred_state[i] == 1;
    if (!rec.tp) {
      const auto same = [&](size_t j) { return gt_cls[j] == rec.cls ? iou[i * m + j] : 0.0; };
      double static_iou = 0.0;
      size_t static_at = 0;
      for (size_t s = 0; s < statics.size(); ++s) {
        const double v = Iou(preds[p].box, statics[s], IouConvention::kContinuous);
        if (v > static_iou) {
          static_iou = v;
          static_at = s;
        }
      }
      const double any_iou = ArgMax(m, [&](size_t j) { return iou[i * m + j]; }).second;
      int32_t gt_of_error = -1;
      if (!statics.empty() && static_iou >= tb && static_iou > 0.0 && static_iou > (m ? any_iou : 0.0)) {
        rec.type = ErrorType::kStatic;
        if (static_hit) (*static_hit)[static_base + static_at] = 1;
      } else if (m == 0) {
        rec.type = ErrorType::kBackground;
      } else if (const auto [j, v] = ArgMax(m, same); tb <= v && v <= tf) {
        rec.type = ErrorType::kLocalisation;
        gt_of_error = static_cast<int32_t>(j);
      } else if (const auto [jo, vo] = ArgMax(m, [&](size_t j) { return gt_cls[j] != rec.cls ? iou[i * m + j] : 0.0; });
                 vo >= tf) {
        rec.type = ErrorType::kClassification;
        gt_of_error = static_cast<int32_t>(jo);
      } else if (ArgMax(m, [&](size_t j) { return used[j] && gt_cls[j] == rec.cls ? iou[i * m + j] : 0.0; }).second >= tf) {
        rec.type = ErrorType::kDuplicate;
      } else if (any_iou <= tb) {
        rec.type = ErrorType::kBackground;
      } else {
        rec.type = ErrorType::kBoth;
      }
      if (gt_of_error >= 0 && !used[static_cast<size_t>(gt_of_error)]) {
        const size_t j = static_cast<size_t>(gt_of_error);
        usable[j] = 1;
        if (!fixed_by_one[j]) {
          fixed_by_one[j] = 1;
          rec.fix_class = rec.type == ErrorType::kClassification ? gt_cls[j] : rec.cls;
        }
      }
      if (pred_types) (*pred_types)[rec.flat] = rec.type;
    }
    out->preds.push_back(rec);
  }
  for (size_t j = 0; j < m; ++j) {
    if (used[j]) continue;
    out->unmatched.push_back({gt_cls[j], !usable[j]});
    if (gt_types) (*gt_types)[gt_base + gt_index[j]] = usable[j] ? ErrorType::kFalseNegative : ErrorType::kMissed;
  }
}

// tidecv's AP of one class: `tp` in ranking order, `positives` ground truths.
double TideAp(const std::vector<uint8_t>& tp, int64_t positives, std::vector<double>* precision,
              std::vector<double>* recall) {
  if (positives <= 0) return 0.0;
  const size_t n = tp.size();
  precision->resize(n);
  recall->resize(n);
  int64_t t = 0;
  for (size_t k = 0; k < n; ++k) {
    t += tp[k];
    (*precision)[k] = static_cast<double>(t) / static_cast<double>(k + 1);
    (*recall)[k] = static_cast<double>(t) / static_cast<double>(positives);
  }
  for (size_t k = n; k-- > 1;) (*precision)[k - 1] = std::max((*precision)[k - 1], (*precision)[k]);
  double sum = 0.0;
  for (int r = 0; r <= 100; ++r) {
    const double x = r / 100.0;
    const size_t at = static_cast<size_t>(std::lower_bound(recall->begin(), recall->end(), x) - recall->begin());
    if (at < n) sum += (*precision)[at];
  }
  return sum / 101.0;
}

// A prediction record in one of the split's rankings, its classes as
// indices into the split's class table.
struct Ranked {
  uint32_t image = 0;      // index into SplitRecords::images
  uint32_t cls = 0;        // class index
  int32_t fix_cls = -1;    // class index of PredRecord::fix_class, -1 none
  ErrorType type = ErrorType::kNone;
  bool tp = false;
};

// The records of a split and the class table, with the two rankings.
struct SplitRecords {
  std::vector<const ImageRecords*> images;  // gt.images() order
  std::vector<int32_t> class_ids;           // ascending
  std::vector<int64_t> positives;           // per class index
  std::vector<int64_t> missed, unmatched;   // per class index
  // tidecv's rankings, stable sorts by descending score: `base` of the
  // records as pushed (image order, score order within each), `fix` (after
  // a fix) of the errors first, then the true positives.
  std::vector<Ranked> base, fix;

  size_t ClassIndex(int32_t c) const {
    return static_cast<size_t>(std::lower_bound(class_ids.begin(), class_ids.end(), c) - class_ids.begin());
  }
};

SplitRecords Collect(const std::vector<ImageRecords>& records, std::span<const uint32_t> images) {
  SplitRecords s;
  std::vector<uint32_t> sorted(images.begin(), images.end());
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  for (uint32_t i : sorted) s.images.push_back(&records[i]);
  for (const ImageRecords* im : s.images) {
    for (const auto& [c, k] : im->positives) s.class_ids.push_back(c);
    for (const PredRecord& p : im->preds) {
      s.class_ids.push_back(p.cls);
      if (p.fix_class >= 0) s.class_ids.push_back(p.fix_class);
    }
  }
  std::sort(s.class_ids.begin(), s.class_ids.end());
  s.class_ids.erase(std::unique(s.class_ids.begin(), s.class_ids.end()), s.class_ids.end());
  const size_t nc = s.class_ids.size();
  s.positives.assign(nc, 0);
  s.missed.assign(nc, 0);
  s.unmatched.assign(nc, 0);
  std::vector<Ranked> pushed;
  std::vector<double> scores;
  for (uint32_t i = 0; i < s.images.size(); ++i) {
    const ImageRecords& im = *s.images[i];
    for (const auto& [c, k] : im.positives) s.positives[s.ClassIndex(c)] += k;
    for (const GtRecord& g : im.unmatched) {
      ++s.unmatched[s.ClassIndex(g.cls)];
      s.missed[s.ClassIndex(g.cls)] += g.missed;
    }
    for (const PredRecord& p : im.preds) {
      Ranked r;
      r.image = i;
      r.cls = static_cast<uint32_t>(s.ClassIndex(p.cls));
      r.fix_cls = p.fix_class >= 0 ? static_cast<int32_t>(s.ClassIndex(p.fix_class)) : -1;
      r.type = p.type;
      r.tp = p.tp;
      pushed.push_back(r);
      scores.push_back(p.score);
    }
  }
  // A stable sort by descending score is a sort by (score descending,
  // position); the fix ranking differs only within runs of equal scores,
  // where the errors go first (a stable partition of each run).
  struct Key {
    double score;
    uint32_t at;
  };
  const uint32_t n = static_cast<uint32_t>(pushed.size());
  std::vector<Key> keys(n);
  for (uint32_t k = 0; k < n; ++k) keys[k] = {scores[k], k};
  std::sort(keys.begin(), keys.end(),
            [](const Key& a, const Key& b) { return a.score != b.score ? a.score > b.score : a.at < b.at; });
  s.base.resize(n);
  for (uint32_t k = 0; k < n; ++k) s.base[k] = pushed[keys[k].at];
  s.fix = s.base;
  for (uint32_t k = 0; k < n;) {
    uint32_t e = k + 1;
    while (e < n && keys[e].score == keys[k].score) ++e;
    if (e - k > 1) std::stable_partition(s.fix.begin() + k, s.fix.begin() + e, [](const Ranked& r) { return !r.tp; });
    k = e;
  }
  return s;
}

// The AP of every class and their mean over the classes with records or
// positives, from per-class rankings.
struct Pass {
  std::vector<std::vector<uint8_t>> tp;  // per class index
  std::vector<int64_t> positives;
};

void MeanAp(const Pass& pass, std::vector<double>* per_class, double* mean, bool* defined) {
  std::vector<double> precision, recall;
  per_class->assign(pass.tp.size(), 0.0);
  double sum = 0.0;
  size_t count = 0;
  for (size_t c = 0; c < pass.tp.size(); ++c) {
    if (pass.tp[c].empty() && pass.positives[c] == 0) {
      (*per_class)[c] = std::nan("");
      continue;
    }
    (*per_class)[c] = TideAp(pass.tp[c], pass.positives[c], &precision, &recall);
    sum += (*per_class)[c];
    ++count;
  }
  *defined = count > 0;
  *mean = count ? sum / static_cast<double>(count) : 0.0;
}

// The pass with errors of `type` fixed (kNone: none; the special passes by `special`).
enum class Special { kNone, kFalsePositives, kFalseNegatives };

Pass FixPass(const SplitRecords& s, ErrorType type, Special special) {
  Pass pass;
  const size_t nc = s.class_ids.size();
  pass.tp.assign(nc, {});
  pass.positives = s.positives;
  if (type == ErrorType::kMissed) {
    for (size_t c = 0; c < nc; ++c) pass.positives[c] -= s.missed[c];
  }
  if (special == Special::kFalseNegatives) {
    for (size_t c = 0; c < nc; ++c) pass.positives[c] -= s.unmatched[c];
  }
  if (special == Special::kFalsePositives) {
    // Every true positive scored 1, every false positive 0.
    for (const Ranked& p : s.fix) {
      if (p.tp) pass.tp[p.cls].push_back(1);
    }
    for (const Ranked& p : s.fix) {
      if (!p.tp) pass.tp[p.cls].push_back(0);
    }
    return pass;
  }
  for (const Ranked& p : s.fix) {
    if (p.tp) {
      pass.tp[p.cls].push_back(1);
    } else if (p.type != type || type == ErrorType::kNone) {
      pass.tp[p.cls].push_back(0);
    } else if (p.fix_cls >= 0) {
      pass.tp[static_cast<size_t>(p.fix_cls)].push_back(1);
    }
  }
  return pass;
}

Pass BasePass(const SplitRecords& s) {
  Pass pass;
  pass.tp.assign(s.class_ids.size(), {});
  pass.positives = s.positives;
  for (const Ranked& p : s.base) pass.tp[p.cls].push_back(p.tp ? 1 : 0);
  return pass;
}

// Every image's records, on several threads, and the per-box types.
std::vector<ImageRecords> EvaluateAll(const PredictionSet& preds, const GroundTruthSet& gt,
                                      std::span<const std::vector<uint32_t>> lists, const ErrorOptions& o,
                                      const StaticBoxes& statics, ErrorTypes* types) {
  const size_t ni = gt.NumImages();
  if (preds.NumImages() != ni) throw std::invalid_argument("error breakdown: predictions not built against the ground truth");
  if (!statics.empty() && statics.offsets.size() != ni + 1) {
    throw std::invalid_argument("error breakdown: static boxes not built against the ground truth");
  }
  std::vector<uint8_t> wanted(ni, 0);
  for (const std::vector<uint32_t>& list : lists) {
    for (uint32_t i : list) {
      if (i >= ni) throw std::invalid_argument("error breakdown: image index out of range");
      wanted[i] = 1;
    }
  }
  std::vector<uint32_t> images;
  for (uint32_t i = 0; i < ni; ++i) {
    if (wanted[i]) images.push_back(i);
  }
  std::vector<uint32_t> pred_base(ni + 1, 0), gt_base(ni + 1, 0);
  for (size_t i = 0; i < ni; ++i) {
    pred_base[i + 1] = pred_base[i] + static_cast<uint32_t>(preds.BoxesOf(i).size());
    gt_base[i + 1] = gt_base[i] + static_cast<uint32_t>(gt.BoxesOf(i).size());
  }
  std::vector<ImageRecords> records(ni);
  if (types) {
    types->prediction_types.assign(preds.NumBoxes(), ErrorType::kNone);
    types->gt_types.assign(gt.NumBoxes(), ErrorType::kNone);
    types->static_hit.assign(statics.boxes.size(), 0);
  }
  constexpr size_t kPerShare = 256;
  ParallelFor((images.size() + kPerShare - 1) / kPerShare, o.num_threads, [&](size_t share) {
    const size_t end = std::min(images.size(), (share + 1) * kPerShare);
    for (size_t k = share * kPerShare; k < end; ++k) {
      const uint32_t i = images[k];
      EvaluateImage(preds.BoxesOf(i), preds.FileOrderOf(i), pred_base[i], gt.BoxesOf(i), gt_base[i], statics.Of(i), o,
                    &records[i], types ? &types->prediction_types : nullptr, types ? &types->gt_types : nullptr,
                    types ? &types->static_hit : nullptr, statics.empty() ? 0 : statics.offsets[i]);
    }
  });
  return records;
}

ErrorBreakdown Summarise(const std::vector<ImageRecords>& records, std::span<const uint32_t> images,
                         const ErrorOptions& options, bool with_statics);

}  // namespace

std::vector<ErrorBreakdown> BreakDownErrors(const PredictionSet& preds, const GroundTruthSet& gt,
                                            std::span<const std::vector<uint32_t>> image_lists,
                                            const ErrorOptions& options, const StaticBoxes& statics,
                                            ErrorTypes* types) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<ImageRecords> records = EvaluateAll(preds, gt, image_lists, options, statics, types);
  std::vector<ErrorBreakdown> out;
  for (const std::vector<uint32_t>& images : image_lists) out.push_back(Summarise(records, images, options, !statics.empty()));
  return out;
}

ErrorBreakdown BreakDownErrors(const PredictionSet& preds, const GroundTruthSet& gt, std::span<const uint32_t> images,
                               const ErrorOptions& options, const StaticBoxes& statics, ErrorTypes* types) {
  const std::vector<std::vector<uint32_t>> lists = {std::vector<uint32_t>(images.begin(), images.end())};
  return BreakDownErrors(preds, gt, lists, options, statics, types).front();
}

namespace {

ErrorBreakdown Summarise(const std::vector<ImageRecords>& records, std::span<const uint32_t> images,
                         const ErrorOptions& options, bool with_statics) {
  ErrorBreakdown out;
  out.options = options;
  const SplitRecords s = Collect(records, images);
  const size_t nc = s.class_ids.size();
  out.class_ids = s.class_ids;
  out.classes.assign(nc, {});
  std::vector<double> base_ap;
  MeanAp(BasePass(s), &base_ap, &out.mean.ap, &out.mean.defined);
  for (size_t c = 0; c < nc; ++c) {
    out.classes[c].defined = !std::isnan(base_ap[c]);
    out.classes[c].ap = out.classes[c].defined ? base_ap[c] : 0.0;
  }
  constexpr std::array<ErrorType, 7> kFixed = {ErrorType::kClassification, ErrorType::kLocalisation, ErrorType::kBoth,
                                               ErrorType::kDuplicate,      ErrorType::kBackground,   ErrorType::kMissed,
                                               ErrorType::kStatic};
  const auto record = [&](size_t slot, const Pass& pass, bool clamp) {
    std::vector<double> ap;
    double mean = 0.0;
    bool defined = false;
    MeanAp(pass, &ap, &mean, &defined);
    const double d = out.mean.defined && defined ? mean - out.mean.ap : 0.0;
    out.mean.dap[slot] = clamp ? std::max(d, 0.0) : d;
    for (size_t c = 0; c < nc; ++c) {
      // A class the fix leaves empty keeps its AP in its own row (TIDE's mean leaves it out).
      const double dc = out.classes[c].defined && !std::isnan(ap[c]) ? ap[c] - out.classes[c].ap : 0.0;
      out.classes[c].dap[slot] = clamp ? std::max(dc, 0.0) : dc;
    }
  };
  for (size_t t = 0; t < kFixed.size(); ++t) {
    if (kFixed[t] == ErrorType::kStatic && !with_statics) continue;
    record(t, FixPass(s, kFixed[t], Special::kNone), true);
  }
  record(kSlotFalsePositives, FixPass(s, ErrorType::kNone, Special::kFalsePositives), false);
  record(kSlotFalseNegatives, FixPass(s, ErrorType::kNone, Special::kFalseNegatives), false);
  // Counts.
  for (size_t c = 0; c < nc; ++c) out.classes[c].ground_truths = s.positives[c];
  for (const Ranked& p : s.base) {
    ErrorSummary& cs = out.classes[p.cls];
    ++cs.predictions;
    if (p.tp) {
      ++cs.true_positives;
    } else {
      ++cs.counts[SlotOf(p.type)];
      ++cs.counts[kSlotFalsePositives];
    }
  }
  for (const ImageRecords* im : s.images) {
    for (const GtRecord& g : im->unmatched) {
      ErrorSummary& cs = out.classes[s.ClassIndex(g.cls)];
      if (g.missed) ++cs.counts[kSlotMissed];
      ++cs.counts[kSlotFalseNegatives];
    }
  }
  for (const ErrorSummary& cs : out.classes) {
    for (size_t k = 0; k < cs.counts.size(); ++k) out.mean.counts[k] += cs.counts[k];
    out.mean.true_positives += cs.true_positives;
    out.mean.ground_truths += cs.ground_truths;
    out.mean.predictions += cs.predictions;
  }
  return out;
}

}  // namespace

std::vector<double> ApLostPerImage(const PredictionSet& preds, const GroundTruthSet& gt,
                                   std::span<const uint32_t> images, const ErrorOptions& options,
                                   const StaticBoxes& statics) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<std::vector<uint32_t>> lists = {std::vector<uint32_t>(images.begin(), images.end())};
  const std::vector<ImageRecords> records = EvaluateAll(preds, gt, lists, options, statics, nullptr);
  const SplitRecords s = Collect(records, images);
  std::vector<double> ap;
  double base = 0.0;
  bool defined = false;
  MeanAp(BasePass(s), &ap, &base, &defined);
  // Position of each image of `images` among the split's sorted images.
  std::vector<uint32_t> sorted(images.begin(), images.end());
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<double> lost(images.size(), 0.0);
  for (size_t k = 0; k < images.size(); ++k) {
    const uint32_t at = static_cast<uint32_t>(std::lower_bound(sorted.begin(), sorted.end(), images[k]) - sorted.begin());
    const ImageRecords& im = *s.images[at];
    bool has_error = !im.unmatched.empty();
    for (const PredRecord& p : im.preds) has_error |= !p.tp;
    if (!has_error) continue;
    Pass pass;
    pass.tp.assign(s.class_ids.size(), {});
    pass.positives = s.positives;
    for (const GtRecord& g : im.unmatched) --pass.positives[s.ClassIndex(g.cls)];
    for (const Ranked& p : s.base) {
      if (p.image == at && !p.tp) continue;
      pass.tp[p.cls].push_back(p.tp ? 1 : 0);
    }
    double mean = 0.0;
    bool d = false;
    MeanAp(pass, &ap, &mean, &d);
    lost[k] = defined && d ? mean - base : 0.0;
  }
  return lost;
}

}  // namespace avdet

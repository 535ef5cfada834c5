#include "avdet/metrics/average_precision.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "avdet/core/parallel.h"
#include "avdet/metrics/coco_summary.h"

namespace avdet {
namespace {

constexpr double kCocoEps = std::numeric_limits<double>::epsilon();  // np.spacing(1)

// numpy's pairwise summation (np.add.reduce on a contiguous float64 array),
// so that np.mean as pycocotools calls it is reproduced bit for bit.
double NumpyPairwiseSum(const double* a, size_t n) {
  if (n < 8) {
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) sum += a[i];
    return sum;
  }
  if (n <= 128) {
    double r[8];
    for (size_t j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (size_t j = 0; j < 8; ++j) r[j] += a[i + j];
    }
    double sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) sum += a[i];
    return sum;
  }
  size_t half = n / 2;
  half -= half % 8;
  return NumpyPairwiseSum(a, half) + NumpyPairwiseSum(a + half, n - half);
}

}  // namespace

double NumpySum(std::span<const double> values) { return NumpyPairwiseSum(values.data(), values.size()); }

namespace {

// A prediction's place in the pooled order: `key` the score mapped to an
// integer whose ascending order is the descending order of scores (-0.0 and
// 0.0 alike, as the comparison of doubles has them), then `tie`.
struct PooledKey {
  uint64_t key;
  uint32_t tie;
  uint32_t index;
};

uint64_t DescendingScoreKey(double score) {
  if (score == 0.0) score = 0.0;  // -0.0 ties with 0.0
  uint64_t bits;
  std::memcpy(&bits, &score, sizeof bits);
  // Ascending order of the bits as unsigned numbers, then reversed.
  bits = (bits >> 63) ? ~bits : bits ^ (uint64_t{1} << 63);
  return ~bits;
}

bool PooledBefore(const PooledKey& a, const PooledKey& b) {
  return a.key < b.key || (a.key == b.key && a.tie < b.tie);
}

// Sorts [first, last) by (key, tie): a least-significant-digit radix sort,
// one stable pass per byte (tie's bytes first, then key's), a pass skipped
// where every item shares the byte. `buffer` holds as many items.
void RadixSort(PooledKey* first, PooledKey* last, PooledKey* buffer) {
  const size_t n = static_cast<size_t>(last - first);
  PooledKey* from = first;
  PooledKey* to = buffer;
  const auto pass = [&](auto byte_of) {
    size_t count[256] = {};
    for (size_t k = 0; k < n; ++k) ++count[byte_of(from[k])];
    for (size_t b = 0; b < 256; ++b) {
      if (count[b] == n) return;  // one byte for all: the order stands
    }
    size_t start = 0;
    for (size_t b = 0; b < 256; ++b) {
      const size_t c = count[b];
      count[b] = start;
      start += c;
    }
    for (size_t k = 0; k < n; ++k) to[count[byte_of(from[k])]++] = from[k];
    std::swap(from, to);
  };
  const bool tie_ordered = std::is_sorted(first, last, [](const PooledKey& a, const PooledKey& b) { return a.tie < b.tie; });
  if (!tie_ordered) {
    for (int shift = 0; shift < 32; shift += 8) pass([shift](const PooledKey& x) { return (x.tie >> shift) & 0xff; });
  }
  for (int shift = 0; shift < 64; shift += 8) {
    pass([shift](const PooledKey& x) { return static_cast<size_t>((x.key >> shift) & 0xff); });
  }
  if (from != first) std::copy(from, from + n, first);
}

}  // namespace

std::vector<uint32_t> PooledOrder(const MatchTable& table, Protocol protocol, int threads) {
  const size_t n = table.NumPredictions();
  std::vector<PooledKey> keys(n), buffer(n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t index = static_cast<uint32_t>(k);
    keys[k] = PooledKey{DescendingScoreKey(table.Score(k)), protocol == Protocol::kCoco ? index : table.FileOrder(k),
                        index};
  }
  // Keys are unique, so any correct sort gives the stable sort's order, and
  // so does sorting two halves at once and merging them: the order never
  // depends on the threads.
  std::vector<uint32_t> order(n);
  if (threads > 1 && n >= 65536) {
    const size_t half = n / 2;
    ParallelFor(2, threads, [&](size_t s) {
      const size_t first = s == 0 ? 0 : half, last = s == 0 ? half : n;
      RadixSort(keys.data() + first, keys.data() + last, buffer.data() + first);
    });
    std::merge(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(half), keys.begin() + static_cast<std::ptrdiff_t>(half),
               keys.end(), buffer.begin(), PooledBefore);
    for (size_t k = 0; k < n; ++k) order[k] = buffer[k].index;
    return order;
  }
  RadixSort(keys.data(), keys.data() + n, buffer.data());
  for (size_t k = 0; k < n; ++k) order[k] = keys[k].index;
  return order;
}

double IntegratePrecision(std::span<const double> recall, std::span<const double> precision, Protocol protocol,
                          std::vector<double>* interpolated) {
  switch (protocol) {
    case Protocol::kCoco: return CocoInterpolatedAp(recall, precision, interpolated);
    case Protocol::kVoc: return VocAllPointAp(recall, precision);
    case Protocol::kVoc11: return Voc11PointAp(recall, precision, interpolated);
  }
  return 0;
}

double ProtocolPrecision(double tp, double fp, Protocol protocol) {
  return protocol == Protocol::kCoco ? tp / ((fp + tp) + kCocoEps) : tp / (tp + fp);
}

double CocoInterpolatedAp(std::span<const double> recall, std::span<const double> precision,
                          std::vector<double>* interpolated) {
  std::vector<double> envelope(precision.begin(), precision.end());
  for (size_t i = envelope.size(); i-- > 1;) {
    envelope[i - 1] = std::max(envelope[i - 1], envelope[i]);
  }
  std::vector<double> q(101, 0.0);
  size_t pos = 0;
  for (int k = 0; k <= 100; ++k) {
    const double r = k == 100 ? 1.0 : k * 0.01;  // np.linspace(0, 1, 101)
    pos = static_cast<size_t>(std::lower_bound(recall.begin() + pos, recall.end(), r) -
                              recall.begin());
    if (pos >= recall.size()) break;  // past the maximum recall: 0
    q[k] = envelope[pos];
  }
  if (interpolated) *interpolated = q;
  return NumpyPairwiseSum(q.data(), q.size()) / 101.0;  // np.mean
}

double VocAllPointAp(std::span<const double> recall, std::span<const double> precision) {
  // mrec = [0, recall, 1], mpre = [0, precision, 0], as voc_ap(use_07_metric=False).
  const size_t n = recall.size();
  std::vector<double> mrec(n + 2), mpre(n + 2);
  mrec[0] = 0.0;
  mpre[0] = 0.0;
  for (size_t i = 0; i < n; ++i) {
    mrec[i + 1] = recall[i];
    mpre[i + 1] = precision[i];
  }
  mrec[n + 1] = 1.0;
  mpre[n + 1] = 0.0;
  for (size_t i = mpre.size() - 1; i > 0; --i) mpre[i - 1] = std::max(mpre[i - 1], mpre[i]);
  double ap = 0.0;
  for (size_t i = 0; i + 1 < mrec.size(); ++i) {
    if (mrec[i + 1] != mrec[i]) ap += (mrec[i + 1] - mrec[i]) * mpre[i + 1];
  }
  return ap;
}

double Voc11PointAp(std::span<const double> recall, std::span<const double> precision,
                    std::vector<double>* interpolated) {
  std::vector<double> q(11, 0.0);
  double ap = 0.0;
  for (int i = 0; i <= 10; ++i) {
    const double t = i * 0.1;  // np.arange(0., 1.1, 0.1)
    double p = 0.0;
    for (size_t k = 0; k < recall.size(); ++k) {
      if (recall[k] >= t) p = std::max(p, precision[k]);
    }
    q[i] = p;
    ap += p / 11.0;
  }
  if (interpolated) *interpolated = q;
  return ap;
}

namespace {

// The working arrays of one thread's thresholds, reused from one to the next.
struct ApWorkspace {
  std::vector<double> recall, precision, score;
};

// AP at the table's threshold `t` over `order` (the split's predictions in
// pooled order, `scores` their scores in that order).
ApResult ThresholdAp(const MatchTable& table, std::span<const uint32_t> order, std::span<const double> scores,
                     int64_t num_positives, size_t t, double threshold, const AveragePrecisionOptions& options,
                     ApWorkspace* work) {
  std::vector<double>& recall = work->recall;
  std::vector<double>& precision = work->precision;
  std::vector<double>& score = work->score;
  recall.clear();
  precision.clear();
  score.clear();
  if (num_positives > 0) {
    recall.reserve(order.size());
    precision.reserve(order.size());
    score.reserve(order.size());
  }
  ApResult result;
  result.iou_threshold = threshold;
  result.num_positives = num_positives;
  int64_t tp = 0, fp = 0;
  // Best F1 over operating points that a score threshold can select.
  BestF1 best;
  bool have_best = false;
  for (size_t q = 0; q < order.size(); ++q) {
    const MatchOutcome outcome = table.Outcome(t, order[q]);
    const double s = scores[q];
    if (outcome == MatchOutcome::kIgnored) {
      ++result.ignored;
    } else {
      outcome == MatchOutcome::kTruePositive ? ++tp : ++fp;
      if (num_positives > 0) {
        const double r = static_cast<double>(tp) / static_cast<double>(num_positives);
        const double p = ProtocolPrecision(static_cast<double>(tp), static_cast<double>(fp), options.protocol);
        recall.push_back(r);
        precision.push_back(p);
        score.push_back(s);
      }
    }
    const bool end_of_tie = q + 1 == order.size() || scores[q + 1] != s;
    if (num_positives > 0 && end_of_tie && tp > 0) {
      const double r = static_cast<double>(tp) / static_cast<double>(num_positives);
      const double p = static_cast<double>(tp) / static_cast<double>(tp + fp);
      const double f1 = 2.0 * p * r / (p + r);
      if (!have_best || f1 > best.f1) {
        best = BestF1{f1, s, p, r};
        have_best = true;
      }
    }
  }
  result.tp = tp;
  result.fp = fp;
  result.fn = num_positives - tp;
  if (num_positives == 0) {
    result.undefined_reason = "no ground-truth boxes";
    return result;
  }
  result.max_recall = recall.empty() ? 0.0 : recall.back();
  if (have_best) result.best_f1 = best;
  result.ap = IntegratePrecision(recall, precision, options.protocol, &result.interpolated_precision);
  if (!result.interpolated_precision.empty() && !recall.empty()) {
    const std::vector<double> points = NumpyLinspace(0.0, 1.0, result.interpolated_precision.size());
    result.interpolated_score.reserve(points.size());
    for (const double r : points) {
      const auto it = std::lower_bound(recall.begin(), recall.end(), r);
      result.interpolated_score.push_back(it == recall.end() ? std::numeric_limits<double>::quiet_NaN()
                                                             : score[static_cast<size_t>(it - recall.begin())]);
    }
  }
  if (options.keep_curve) {
    result.curve.recall = recall;
    result.curve.precision = precision;
    result.curve.score = score;
  }
  return result;
}

}  // namespace

std::vector<ApResult> ComputeAveragePrecision(const MatchTable& table,
                                              std::span<const uint32_t> pooled,
                                              const std::vector<bool>& in_split,
                                              std::span<const double> thresholds,
                                              const AveragePrecisionOptions& options) {
  const bool all = in_split.empty();
  int64_t num_positives = 0;
  for (size_t i = 0; i < table.NumImages(); ++i) {
    if (all || in_split[i]) num_positives += table.NumPositives(i);
  }
  // The split's predictions in pooled order, and their scores (read once
  // for every threshold).
  std::vector<uint32_t> subset;
  if (!all) {
    subset.reserve(pooled.size());
    for (uint32_t k : pooled) {
      if (in_split[table.ImageOf(k)]) subset.push_back(k);
    }
  }
  const std::span<const uint32_t> order = all ? pooled : std::span<const uint32_t>(subset);
  std::vector<double> scores(order.size());
  for (size_t q = 0; q < order.size(); ++q) scores[q] = table.Score(order[q]);

  // Each threshold on its own: with options.threads > 1 they run at once
  // (each writes its own result; the figures do not depend on the count).
  std::vector<ApResult> results(thresholds.size());
  ParallelFor(thresholds.size(), options.threads, [&](size_t t) {
    thread_local ApWorkspace work;  // each thread's arrays, reused from threshold to threshold
    results[t] = ThresholdAp(table, order, scores, num_positives, t, thresholds[t], options, &work);
  });
  return results;
}

}  // namespace avdet

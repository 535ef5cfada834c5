#include "avdet/audio/heuristic.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "avdet/core/enum_names.h"
#include "avdet/core/error.h"
#include "avdet/io/json_text.h"
#include "avdet/io/labels_reader.h"

namespace avdet {

namespace {

constexpr EnumName<HeuristicLabel> kHeuristicLabelNames[] = {{HeuristicLabel::kPositive, "positive"},
                                                             {HeuristicLabel::kNegative, "negative"},
                                                             {HeuristicLabel::kInconclusive, "inconclusive"}};

}  // namespace

std::string_view HeuristicLabelName(HeuristicLabel label) { return NameOf(kHeuristicLabelNames, label); }

bool HeuristicOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(positive_fraction >= 0 && positive_fraction <= 1)) return fail("the positive fraction must lie in [0, 1]");
  if (!(negative_fraction >= 0 && negative_fraction <= 1)) return fail("the negative fraction must lie in [0, 1]");
  if (positive_fraction + negative_fraction > 1) return fail("the two fractions add up to more than 1");
  return true;
}

Classification ClassifyByVolume(const std::vector<double>& ratio, const HeuristicOptions& options) {
  const size_t n = ratio.size();
  Classification c;
  c.labels.assign(n, HeuristicLabel::kInconclusive);
  const size_t k_pos = static_cast<size_t>(std::floor(options.positive_fraction * static_cast<double>(n) + 1e-9));
  const size_t k_neg = static_cast<size_t>(std::floor(options.negative_fraction * static_cast<double>(n) + 1e-9));
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ratio[a] > ratio[b]; });
  for (size_t k = 0; k < k_pos; ++k) c.labels[order[k]] = HeuristicLabel::kPositive;
  if (k_pos > 0) c.positive_threshold = ratio[order[k_pos - 1]];
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ratio[a] < ratio[b]; });
  size_t taken = 0;
  for (size_t k = 0; k < n && taken < k_neg; ++k) {
    if (c.labels[order[k]] == HeuristicLabel::kPositive) continue;
    c.labels[order[k]] = HeuristicLabel::kNegative;
    c.negative_threshold = ratio[order[k]];
    ++taken;
  }
  c.num_positive = static_cast<int>(k_pos);
  c.num_negative = static_cast<int>(taken);
  return c;
}

namespace {

void Finish(HeuristicPrecision* p) {
  auto ratio = [](int a, int b) { return b > 0 ? std::optional<double>(static_cast<double>(a) / b) : std::nullopt; };
  p->positive = ratio(p->positive_correct, p->positive_total);
  p->negative = ratio(p->negative_correct, p->negative_total);
  p->overall = ratio(p->positive_correct + p->negative_correct, p->positive_total + p->negative_total);
}

}  // namespace

HeuristicPrecision MeasurePrecision(const std::vector<HeuristicLabel>& labels,
                                    const std::vector<bool>& has_vehicle) {
  HeuristicPrecision p;
  for (size_t i = 0; i < labels.size() && i < has_vehicle.size(); ++i) {
    if (labels[i] == HeuristicLabel::kPositive) {
      ++p.positive_total;
      p.positive_correct += has_vehicle[i] ? 1 : 0;
    } else if (labels[i] == HeuristicLabel::kNegative) {
      ++p.negative_total;
      p.negative_correct += has_vehicle[i] ? 0 : 1;
    }
  }
  Finish(&p);
  return p;
}

HeuristicPrecision Combine(const std::vector<HeuristicPrecision>& parts) {
  HeuristicPrecision p;
  for (const HeuristicPrecision& q : parts) {
    p.positive_correct += q.positive_correct;
    p.positive_total += q.positive_total;
    p.negative_correct += q.negative_correct;
    p.negative_total += q.negative_total;
  }
  Finish(&p);
  return p;
}

RecordingHeuristic RunHeuristic(const RecordingInput& input, const FrameTimeOptions& times,
                                const VolumeOptions& volume, const HeuristicOptions& options,
                                const NoiseSpec* noise) {
  RecordingHeuristic r;
  r.name = input.name;
  r.audio_path = input.audio_path;
  const std::vector<Frame> frames = ListFrames(input.frames_dir);
  r.times_s = FrameTimes(frames, times, input.frames_dir);
  for (const Frame& f : frames) r.image_names.push_back(f.stem);
  AudioReader reader(input.audio_path);
  r.volumes = WindowVolumes(reader, r.times_s, volume, noise, &r.image_names);
  const double v0 = r.volumes.max_magnitude;
  r.ratio.resize(r.volumes.volume.size());
  for (size_t i = 0; i < r.ratio.size(); ++i) r.ratio[i] = v0 > 0 ? r.volumes.volume[i] / v0 : 0.0;
  r.classification = ClassifyByVolume(r.ratio, options);
  if (!input.labels_path.empty()) {
    const std::vector<bool> has_vehicle = ReadLabels(input.labels_path, frames.size(), input.labels_base);
    r.precision = MeasurePrecision(r.classification.labels, has_vehicle);
  }
  return r;
}

std::vector<RecordingInput> FindRecordings(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "expected a dataset directory (<scene>.wav and <scene>/eval/)");
  std::vector<RecordingInput> out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".wav") continue;
    const std::string name = entry.path().stem().string();
    if (!IsUtf8(name)) {  // a recording's name goes into JSON outputs and image keys
      throw InputError(PrintableText(entry.path().string()), "", "the recording's name is not UTF-8 text: rename it");
    }
    const fs::path eval = fs::path(dir) / name / "eval";
    RecordingInput r;
    r.name = name;
    r.audio_path = entry.path().string();
    r.frames_dir = (eval / "cam0_rectified").string();
    if (fs::exists(eval / "labels.txt")) r.labels_path = (eval / "labels.txt").string();
    out.push_back(r);
  }
  if (out.empty()) throw InputError(dir, "", "no <scene>.wav recording found");
  std::sort(out.begin(), out.end(), [](const RecordingInput& a, const RecordingInput& b) { return a.name < b.name; });
  return out;
}

}  // namespace avdet

// The paper's volume heuristic (Sec. III-B, Fig. 3): per recording, the
// loudest images are Positive (a moving vehicle), the quietest Negative, the
// rest Inconclusive; and its precision against hand labels.
//
// Ranking: images are ranked by V/V0; the first floor(f_pos * N) of the
// descending order are Positive and the first floor(f_neg * N) of the
// ascending order Negative. Ties at a boundary go to the earlier image (lower
// index) first, in both orders. The thresholds reported are the V/V0 of the
// last Positive and of the last Negative image.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avdet/audio/volume.h"
#include "avdet/io/image_sequence.h"

namespace avdet {

enum class HeuristicLabel { kPositive, kNegative, kInconclusive };
std::string_view HeuristicLabelName(HeuristicLabel label);

struct HeuristicOptions {
  double positive_fraction = 0.15;  // the loudest share
  double negative_fraction = 0.15;  // the quietest share
  bool IsValid(std::string* error) const;
};

struct Classification {
  std::vector<HeuristicLabel> labels;
  std::optional<double> positive_threshold;  // V/V0 of the quietest Positive
  std::optional<double> negative_threshold;  // V/V0 of the loudest Negative
  int num_positive = 0;
  int num_negative = 0;
};

Classification ClassifyByVolume(const std::vector<double>& ratio, const HeuristicOptions& options);

// Precision against hand labels (has_vehicle per image). A figure is
// nullopt when its class is empty.
struct HeuristicPrecision {
  std::optional<double> positive;  // Positive images that show a vehicle
  std::optional<double> negative;  // Negative images that show none
  std::optional<double> overall;   // correct among Positive and Negative
  int positive_correct = 0, positive_total = 0;
  int negative_correct = 0, negative_total = 0;
};

HeuristicPrecision MeasurePrecision(const std::vector<HeuristicLabel>& labels,
                                    const std::vector<bool>& has_vehicle);
// Sums counts over recordings and recomputes the precisions.
HeuristicPrecision Combine(const std::vector<HeuristicPrecision>& parts);

// One recording: its images' times and names, the audio, and the result.
struct RecordingHeuristic {
  std::string name;
  std::string audio_path;
  std::vector<std::string> image_names;
  std::vector<double> times_s;
  VolumeResult volumes;
  std::vector<double> ratio;  // V / V0
  Classification classification;
  std::optional<HeuristicPrecision> precision;  // with labels
};

struct RecordingInput {
  std::string name;
  std::string audio_path;
  std::string frames_dir;
  std::string labels_path;  // empty: no precision
  int labels_base = 0;
};

RecordingHeuristic RunHeuristic(const RecordingInput& input, const FrameTimeOptions& times,
                                const VolumeOptions& volume, const HeuristicOptions& options,
                                const NoiseSpec* noise = nullptr);

// The recordings of a dataset in the published train layout: every
// <name>.wav in `dir` with its frames in <name>/eval/cam0_rectified and its
// labels in <name>/eval/labels.txt (if present). Throws when there is none.
std::vector<RecordingInput> FindRecordings(const std::string& dir);

}  // namespace avdet

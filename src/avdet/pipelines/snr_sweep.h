// The SNR-sweep job (`avdet snr-sweep`, Fig. 4): the volume heuristic's
// precision over SNRs and noise seeds (audio/snr_sweep.h), beside the AP@0.1
// of models trained at those SNRs where their predictions are given; written
// as one folder (report/heuristic_report.h for the formats):
//   snr_sweep.csv, snr_sweep.json, snr_curve.png / .svg / .tex
// The folder replaces `out` only when complete; `out` is never an input.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "avdet/audio/snr_sweep.h"
#include "avdet/pipelines/heuristic.h"

namespace avdet {

struct SnrSweepJobOptions {
  AudioInputOptions input;
  SweepOptions sweep;
  // (SNR, COCO results file): the predictions of a model trained at that
  // SNR (nullopt: without noise), scored at IoU 0.1 (coco) against `gt`.
  // Each SNR must be one of sweep.snr_db.
  std::vector<std::pair<std::optional<double>, std::string>> predictions;
  std::string gt;   // ground truth for `predictions` (any form `avdet score` reads)
  std::string out;  // the folder to write

  bool IsValid(std::string* error) const;
};

struct SnrSweepJobResult {
  std::vector<SweepPoint> points;         // in the order of sweep.snr_db
  std::vector<std::optional<double>> ap;  // AP@0.1 per point, where predictions were given
};

// Runs the job; throws InputError for bad inputs and std::invalid_argument
// for invalid options, before anything is written.
SnrSweepJobResult RunSnrSweepJob(const SnrSweepJobOptions& options);

}  // namespace avdet

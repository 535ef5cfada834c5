// The volume heuristic's and the SNR sweep's outputs as text: the files
// `avdet heuristic` and `avdet snr-sweep` write and the tables they print.
//
// heuristic.json  {"options": {window_s, measure, positive_fraction,
//                  negative_fraction, tie_rule}, "overall": precision or null,
//                  "recordings": [{name, audio, images, max_magnitude,
//                  positive_threshold, negative_threshold, num_positive,
//                  num_negative, precision, per_image: [{image, time_s, volume,
//                  volume_ratio, label}]}]}
//   A precision is {positive, negative, overall (each a share or null when
//   its class is empty), positive_correct, positive_total, negative_correct,
//   negative_total}.
// <recording>.heuristic.csv  image,time_s,volume,volume_ratio,label with
//   time_s to 6 decimals and the volumes to 9 significant digits.
// snr_sweep.csv  snr_db,seeds,precision_mean,precision_std,positive_mean,
//   negative_mean,ap_at_0.1 (std::to_string's 6 decimals; "none" for the
//   run without noise; an empty cell where a figure is undefined).
// snr_sweep.json the noise definition, seeds, heuristic options and per SNR
//   the figures with every seed's precision.
#pragma once

#include <optional>
#include <string>

#include "avdet/pipelines/heuristic.h"
#include "avdet/pipelines/snr_sweep.h"
#include "avdet/report/plot.h"

namespace avdet {

std::string HeuristicCsv(const RecordingHeuristic& recording);
// Fig. 3: V/V0 over the time steps, with both thresholds.
PlotSpec VolumePlot(const RecordingHeuristic& recording);
// heuristic.json, without the final newline.
std::string HeuristicJson(const HeuristicJobResult& result, const AudioInputOptions& input);
// The table `avdet heuristic` prints: per recording its images, V0 and
// precisions, and "all" over the recordings with labels.
std::string RenderHeuristicTable(const HeuristicJobResult& result);

std::string SnrSweepCsv(const SnrSweepJobResult& result);
// An SNR as the sweep's files and messages name it: std::to_string of the
// decibels, "none" for the run without noise.
std::string SnrText(const std::optional<double>& snr_db);
std::string SnrSweepJson(const SnrSweepJobResult& result, const SnrSweepJobOptions& options);
// Fig. 4: the heuristic's precision (and AP@0.1 where given) over the SNR.
PlotSpec SnrCurvePlot(const SnrSweepJobResult& result);
// The table `avdet snr-sweep` prints.
std::string RenderSnrSweepTable(const SnrSweepJobResult& result);

}  // namespace avdet

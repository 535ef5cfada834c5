#include "avdet/pipelines/snr_sweep.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/output_files.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/report/heuristic_report.h"
#include "avdet/report/plot.h"

namespace avdet {

namespace fs = std::filesystem;

bool SnrSweepJobOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "an output folder is required");
  if (!input.IsValid(error) || !sweep.IsValid(error)) return false;
  if (!predictions.empty() && gt.empty()) return Invalid(error, "--predictions needs --gt");
  for (size_t i = 0; i < predictions.size(); ++i) {
    const auto& [snr, file] = predictions[i];
    for (size_t j = 0; j < i; ++j) {
      if (predictions[j].first == snr) return Invalid(error, "--predictions: the SNR " + SnrText(snr) + " is given twice");
    }
    if (std::find(sweep.snr_db.begin(), sweep.snr_db.end(), snr) == sweep.snr_db.end()) {
      return Invalid(error, "--predictions " + SnrText(snr) + "=" + file + ": the sweep has no SNR " + SnrText(snr) +
                                " (give it in --snr)");
    }
  }
  return true;
}

SnrSweepJobResult RunSnrSweepJob(const SnrSweepJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<RecordingInput> recordings = ResolveRecordings(options.input);
  SnrSweepJobResult result;
  result.ap.assign(options.sweep.snr_db.size(), std::nullopt);
  if (!options.predictions.empty()) {
    const GroundTruthSet gt = ReadGroundTruth(options.gt);
    EvaluationOptions eval;
    eval.iou_thresholds = {0.1};
    eval.keep_curves = false;
    for (const auto& [snr, file] : options.predictions) {
      const PredictionSet preds = ReadCocoResults(file, gt);
      const EvaluationResult r = Evaluate(preds, gt, {FullSplit()}, eval);
      for (size_t i = 0; i < options.sweep.snr_db.size(); ++i) {
        if (options.sweep.snr_db[i] == snr && r.splits[0].ap[0].ap) result.ap[i] = *r.splits[0].ap[0].ap;
      }
    }
  }
  std::vector<std::string> inputs = options.input.Inputs();
  inputs.push_back(options.gt);
  for (const auto& [snr, file] : options.predictions) inputs.push_back(file);
  RefuseOutputOverInput(options.out, inputs);
  OutputFolder folder(options.out, "snr-sweep");
  result.points = RunSnrSweep(recordings, options.input.times, options.input.volume, options.input.heuristic,
                              options.sweep);
  const fs::path work(folder.work());
  WriteFileAtomically((work / "snr_sweep.csv").string(), SnrSweepCsv(result));
  WriteFileAtomically((work / "snr_sweep.json").string(), SnrSweepJson(result, options) + "\n");
  const PlotSpec plot = SnrCurvePlot(result);
  WritePlot(plot, (work / "snr_curve.png").string(), (work / "snr_curve.svg").string());
  WriteFileAtomically((work / "snr_curve.tex").string(), PgfplotsCode(plot));
  folder.Commit();
  return result;
}

}  // namespace avdet

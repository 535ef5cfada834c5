#include "avdet/pipelines/heuristic.h"

#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/report/heuristic_report.h"
#include "avdet/report/plot.h"

namespace avdet {

namespace fs = std::filesystem;

bool AudioInputOptions::IsValid(std::string* error) const {
  if (dataset.empty() == audio.empty()) return Invalid(error, "give either --dataset DIR or --audio FILE --frames DIR");
  if (!audio.empty() && frames.empty()) return Invalid(error, "--audio needs --frames DIR");
  if (labels_base != 0 && labels_base != 1) return Invalid(error, "--labels-base must be 0 or 1");
  return times.IsValid(error) && volume.IsValid(error) && heuristic.IsValid(error);
}

std::vector<std::string> AudioInputOptions::Inputs() const { return {dataset, audio, frames, labels}; }

std::vector<RecordingInput> ResolveRecordings(const AudioInputOptions& input) {
  std::vector<RecordingInput> recordings;
  if (!input.dataset.empty()) {
    recordings = FindRecordings(input.dataset);
    for (RecordingInput& r : recordings) r.labels_base = input.labels_base;
  } else {
    recordings.push_back(
        RecordingInput{fs::path(input.audio).stem().string(), input.audio, input.frames, input.labels, input.labels_base});
  }
  return recordings;
}

bool HeuristicJobOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "an output folder is required");
  return input.IsValid(error);
}

HeuristicJobResult RunHeuristicJob(const HeuristicJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<RecordingInput> recordings = ResolveRecordings(options.input);
  RefuseOutputOverInput(options.out, options.input.Inputs());
  // Every file goes into a temporary folder that replaces `out` at the end.
  OutputFolder folder(options.out, "heuristic");
  const fs::path work(folder.work());
  HeuristicJobResult result;
  std::vector<HeuristicPrecision> parts;
  for (const RecordingInput& input : recordings) {
    RecordingHeuristic r = RunHeuristic(input, options.input.times, options.input.volume, options.input.heuristic);
    WriteFileAtomically((work / (r.name + ".heuristic.csv")).string(), HeuristicCsv(r));
    WritePlot(VolumePlot(r), (work / (r.name + ".volume.png")).string(), (work / (r.name + ".volume.svg")).string());
    if (r.precision) parts.push_back(*r.precision);
    result.recordings.push_back(std::move(r));
  }
  if (!parts.empty()) result.overall = Combine(parts);
  WriteFileAtomically((work / "heuristic.json").string(), HeuristicJson(result, options.input) + "\n");
  folder.Commit();
  return result;
}

}  // namespace avdet

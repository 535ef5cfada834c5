#include "avdet/pipelines/reproduce.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avdet/baselines/baseline.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/io/splits_reader.h"
#include "avdet/metrics/bootstrap.h"
#include "avdet/pipelines/tables.h"
#include "avdet/report/published_results.h"
#include "avdet/report/score_report.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

struct BaselineRow {
  std::string name, label, published;
  baselines::BaselineKind kind;
  bool camera_motion;
};

// Table I's baseline group, and the camera-motion variant beside it.
const BaselineRow kBaselineRows[] = {
    {"framediff", "Frame Differencing", "Frame Differencing", baselines::BaselineKind::kFrameDiff, false},
    {"flow", "Optical Flow", "Optical Flow", baselines::BaselineKind::kFlow, false},
    {"flow+camera-motion", "Optical Flow + camera motion", "", baselines::BaselineKind::kFlow, true},
    {"detector", "Pre-trained Detector", "Pre-trained Detector", baselines::BaselineKind::kDetector, false},
    {"detector+flow", "Pre-trained Detector + Flow", "Pre-trained Detector + Flow",
     baselines::BaselineKind::kDetectorFlow, false},
    // Beyond the paper: the classical method a user would try next.
    {"bgsub", "Background Subtraction (MOG2)", "", baselines::BaselineKind::kBgSub, false},
    {"bgsub+camera-motion", "Background Subtraction (MOG2) + camera motion", "", baselines::BaselineKind::kBgSub, true},
};

std::string IndexMarkdown(const ReproduceOptions& options, const PaperTable& table) {
  std::ostringstream index;
  index << "# avdet reproduce\n\nSynthetic dataset (seed " << options.seed << "): `dataset/` (contact sheet: "
        << "[dataset/contact_sheet.png](dataset/contact_sheet.png)).\n\n"
        << "## Table I: baselines on the synthetic dataset, beside the paper\n\n"
        << RenderPaperTableMarkdown(table) << "\n"
        << "Also as [LaTeX](table1/table.tex), [CSV](table1/table.csv), [JSON](table1/table.json). "
        << "AV-Det rows are not provided unless `--row NAME=FILE` gives their predictions on `dataset/test`.\n\n"
        << "Precision-recall curves: ";
  for (const std::string& s : table.splits) {
    for (double iou : table.evaluation.iou_thresholds) {
      const std::string f = "table1/pr_" + s + "_iou" + FormatThreshold(iou) + ".png";
      index << "[" << s << " @" << FormatThreshold(iou) << "](" << f << ") ";
    }
  }
  index << "\n\n## The volume heuristic\n\n[heuristic/heuristic.json](heuristic/heuristic.json), per-recording "
        << "volume plots in `heuristic/` (Fig. 3).\n\n## Fig. 4: the SNR sweep\n\n"
        << "![SNR curve](snr/snr_curve.png)\n\n[CSV](snr/snr_sweep.csv), [JSON](snr/snr_sweep.json), "
        << "[pgfplots](snr/snr_curve.tex).\n\n## Predictions\n\n";
  for (const BaselineRow& r : kBaselineRows) index << "- " << r.label << ": `predictions/" << r.name << ".json`\n";
  return index.str();
}

}  // namespace

bool ReproduceOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "an output folder is required");
  if (threads < 0) return Invalid(error, "--threads must be >= 0 (0: one per core)");
  if (resamples < 1 || resamples > kMaxResamples) {
    return Invalid(error, "--resamples must lie in [1, " + std::to_string(kMaxResamples) + "]");
  }
  for (const auto& row : rows) {
    const std::string& name = row.first;
    const std::string& file = row.second;
    if (std::find_if(std::begin(kAvDetRows), std::end(kAvDetRows), [&](const char* n) { return name == n; }) ==
        std::end(kAvDetRows)) {
      std::string names;
      for (const char* n : kAvDetRows) names += std::string(names.empty() ? "" : ", ") + n;
      return Invalid(error, "--row: no row is named \"" + name + "\"; the rows are " + names);
    }
    if (file.empty()) return Invalid(error, "--row " + name + ": no predictions file");
  }
  return true;
}

ReproduceResult RunReproduce(const ReproduceOptions& options, const std::function<void(const std::string&)>& progress) {
  const auto step = [&](const std::string& what) {
    if (progress) progress(what);
  };
  // Every option is checked before anything is written.
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<std::string> row_files;
  for (const auto& [name, file] : options.rows) {
    std::ifstream probe(file);
    if (!probe) throw InputError(file, "", "cannot open the predictions of --row " + name);
    row_files.push_back(file);
  }
  const fs::path out(options.out);
  RefuseOutputOverInput(options.out, row_files);
  // The folder: new, empty, or an earlier avdet output (never anything else).
  RefuseForeignFolder(options.out);
  fs::create_directories(out);
  WriteFileAtomically((out / kOutputMarker).string(), "written by avdet reproduce\n");
  const int threads =
      options.threads > 0 ? options.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ReproduceResult result;
  // 1. The synthetic dataset.
  step("generating the synthetic dataset");
  synth::DatasetOptions d;
  d.out_dir = (out / "dataset").string();
  d.seed = options.seed;
  d.threads = threads;
  // Replaces an earlier avdet dataset there, and nothing else (synth's OutputFolder).
  synth::WriteSyntheticDataset(d, [&](const std::string& line) { step("  " + line); });
  // 2. Every baseline.
  const baselines::FramePlan plan = baselines::PlanDataset(d.out_dir);
  OutputFolder prediction_folder((out / "predictions").string(), "reproduce");
  for (const BaselineRow& r : kBaselineRows) {
    step("baseline " + r.name);
    baselines::BaselineOptions b;
    b.kind = r.kind;
    b.threads = threads;
    b.flow.compensate_camera = r.camera_motion;
    b.bgsub.compensate_camera = r.camera_motion;
    b.detector.detections = d.out_dir + "/test/vehicle_detections.json";
    const std::string file = r.name + ".json";
    WriteFileAtomically((fs::path(prediction_folder.work()) / file).string(),
                        baselines::ResultsJson(baselines::RunBaseline(plan, b)));
    result.predictions.emplace_back(r.label, (fs::path(prediction_folder.path()) / file).string());
  }
  prediction_folder.Commit();
  // 3. Table I.
  step("Table I with bootstrap intervals");
  const std::string splits = (out / "splits.json").string();
  WriteFileAtomically(splits, SplitsJson(ParseSplits(FreiburgSplitsJson(), "results/splits/freiburg.json")));
  Manifest manifest;
  manifest.path = (out / "manifest.json").string();
  manifest.ground_truth = d.out_dir + "/test";
  manifest.splits_file = splits;
  for (size_t i = 0; i < std::size(kBaselineRows); ++i) {
    const BaselineRow& r = kBaselineRows[i];
    manifest.rows.push_back({r.label, "baseline", r.published, {{"*", result.predictions[i].second}}, ""});
  }
  for (const char* name : kAvDetRows) {
    ManifestRow row{name, std::string(name).find("Oracle") != std::string::npos ? "oracle" : "self-supervised", name, {}, ""};
    for (const auto& [row_name, file] : options.rows) {
      if (row_name == name) row.predictions["*"] = file;
    }
    manifest.rows.push_back(row);
  }
  TablesJobOptions t;
  t.table.compare_published = true;
  t.table.bootstrap.resamples = options.resamples;
  t.table.bootstrap.seed = options.seed;
  t.table.pairs = {{"Pre-trained Detector + Flow", "Pre-trained Detector"}, {"Optical Flow + camera motion", "Optical Flow"}};
  OutputFolder table_folder((out / "table1").string(), "reproduce");
  result.table = WriteTableFiles(manifest, t, table_folder.work());
  table_folder.Commit();
  // 4. The heuristic and the SNR sweep on the training recordings.
  step("the volume heuristic");
  HeuristicJobOptions h;
  h.input.dataset = d.out_dir + "/train";
  h.out = (out / "heuristic").string();
  result.heuristic = RunHeuristicJob(h);
  step("the SNR sweep (Fig. 4)");
  SnrSweepJobOptions s;
  s.input.dataset = d.out_dir + "/train";
  s.sweep.seeds = 3;
  s.out = (out / "snr").string();
  result.sweep = RunSnrSweepJob(s);
  // 5. The index.
  result.index = (out / "index.md").string();
  WriteFileAtomically(result.index, IndexMarkdown(options, result.table));
  step("done: " + result.index);
  return result;
}

}  // namespace avdet

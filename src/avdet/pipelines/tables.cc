#include "avdet/pipelines/tables.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "avdet/baselines/baseline.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/baseline_preset.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/output_files.h"
#include "avdet/report/csv.h"
#include "avdet/report/plot.h"
#include "avdet/report/score_report.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

std::string FileStem(const std::string& row_name) {
  std::string name = row_name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

// Heatmap rows (and seed runs) become predictions files in `out`, at the
// ground truth's image sizes.
void ConvertHeatmaps(Manifest* manifest, const std::string& out) {
  const GroundTruthSet gt = ReadGroundTruth(manifest->ground_truth);
  const auto convert = [&](const std::string& heatmaps, const std::string& stem) {
    baselines::BaselineRun run;
    baselines::HeatmapOptions options;
    options.dir = heatmaps;
    for (const ImageInfo& image : gt.images()) {
      if (image.width <= 0 || image.height <= 0) {
        throw InputError(manifest->ground_truth, image.key, "the image size is needed to scale its heatmap");
      }
      // Its heatmap is scaled to this size: bounded before it is allocated.
      if (const std::string problem = ImagePixelsProblem(image.width, image.height); !problem.empty()) {
        throw InputError(manifest->ground_truth, "image \"" + PrintableText(image.key) + "\"",
                         "its heatmap is scaled to its size, which " + problem);
      }
      run.keys.push_back(image.key);
      run.boxes.push_back(baselines::HeatmapBoxes(baselines::ReadHeatmap(baselines::FindHeatmap(heatmaps, image.key)),
                                                  cv::Size(image.width, image.height), options));
    }
    const std::string path = (fs::path(out) / (stem + ".heatmap_boxes.json")).string();
    WriteFileAtomically(path, baselines::ResultsJson(run));
    return path;
  };
  for (ManifestRow& row : manifest->rows) {
    if (!row.heatmaps.empty() && row.predictions.empty()) row.predictions["*"] = convert(row.heatmaps, FileStem(row.name));
    for (ManifestSeedRun& s : row.seeds) {
      if (!s.heatmaps.empty() && s.predictions.empty()) {
        s.predictions["*"] = convert(s.heatmaps, FileStem(row.name) + ".seed" + std::to_string(s.seed));
      }
    }
  }
}

// Baseline rows are run on the manifest's frames (with their preset and
// camera motion) into predictions files in `out`. Every row's baseline and
// preset are checked before the first one runs.
void RunBaselineRows(Manifest* manifest, const std::string& out, int threads) {
  std::vector<std::pair<size_t, baselines::BaselineOptions>> runs;
  for (size_t i = 0; i < manifest->rows.size(); ++i) {
    const ManifestRow& row = manifest->rows[i];
    if (row.baseline.empty()) continue;
    const std::string at = "rows[" + std::to_string(i) + "]";
    const auto kind = baselines::BaselineFromName(row.baseline);
    if (!kind) throw InputError(manifest->path, at + ".baseline", "unknown baseline \"" + PrintableText(row.baseline) + "\"");
    baselines::BaselineOptions options;
    options.kind = *kind;
    options.threads = threads;
    options.flow.compensate_camera = row.camera_motion;
    options.bgsub.compensate_camera = row.camera_motion;
    if (!row.preset.empty()) {
      std::string problem;
      if (!options.ApplyPreset(ReadBaselinePreset(row.preset), &problem)) {
        throw InputError(manifest->path, at + ".preset", problem);
      }
    }
    runs.emplace_back(i, options);
  }
  baselines::FrameSource source;
  source.dataset = manifest->frames.dataset;
  source.frames = manifest->frames.frames;
  source.video = manifest->frames.video;
  source.fps = manifest->frames.fps;
  for (const auto& [i, options] : runs) {
    ManifestRow& row = manifest->rows[i];
    const baselines::BaselineRun run =
        baselines::RunBaseline(baselines::PlanFrames(source, !baselines::NeedsPreviousFrame(options.kind)), options);
    const std::string path = (fs::path(out) / (FileStem(row.name) + ".baseline.json")).string();
    WriteFileAtomically(path, baselines::ResultsJson(run));
    row.predictions["*"] = path;
  }
}

void WriteCurves(const PaperTable& table, const std::string& out, const std::vector<std::string>& only) {
  for (const std::string& split : table.splits) {
    for (size_t t = 0; t < table.evaluation.iou_thresholds.size(); ++t) {
      const double iou = table.evaluation.iou_thresholds[t];
      PlotSpec plot;
      plot.title = "Precision-recall, " + split + ", IoU " + FormatThreshold(iou);
      plot.x_label = "Recall";
      plot.y_label = "Precision";
      std::ostringstream csv;
      csv << "approach,recall,precision,score\n";
      // Ten distinct colours (matplotlib's tab10), then the same with dashes.
      const int colors[10][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189},
                                 {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
      int k = 0;
      for (const auto& row : table.rows) {
        if (!only.empty() && std::find(only.begin(), only.end(), row.name) == only.end()) continue;
        const auto it = row.evaluation.find(split);
        if (it == row.evaluation.end()) continue;
        const ApResult& ap = it->second.splits[0].ap[t];
        PlotSeries s{row.name, ap.curve.recall, ap.curve.precision, colors[k % 10][0], colors[k % 10][1], colors[k % 10][2], 0};
        s.style = 1 + (k / 10) % 8;
        ++k;
        for (size_t i = 0; i < ap.curve.recall.size(); ++i) {
          csv << CsvQuoted(row.name) << "," << ap.curve.recall[i] << "," << ap.curve.precision[i] << "," << ap.curve.score[i] << "\n";
        }
        plot.series.push_back(s);
      }
      if (plot.series.empty()) continue;
      const std::string stem = (fs::path(out) / ("pr_" + split + "_iou" + FormatThreshold(iou))).string();
      WritePlot(plot, stem + ".png", stem + ".svg");
      WriteFileAtomically(stem + ".tex", PgfplotsCode(plot));
      WriteFileAtomically(stem + ".csv", csv.str());
    }
  }
}

}  // namespace

bool TablesJobOptions::IsValid(std::string* error) const {
  if (manifest.empty()) return Invalid(error, "a manifest is required");
  if (out.empty()) return Invalid(error, "an output folder is required");
  if (threads < 1 || threads > 1024) return Invalid(error, "threads: expected 1 to 1024");
  return table.IsValid(error);
}

std::vector<std::string> ManifestInputs(const Manifest& manifest) {
  std::vector<std::string> inputs = {manifest.path, manifest.ground_truth, manifest.splits_file};
  for (const ManifestRow& row : manifest.rows) {
    for (const auto& [split, file] : row.predictions) inputs.push_back(file);
    inputs.push_back(row.heatmaps);
    inputs.push_back(row.preset);
    for (const ManifestSeedRun& s : row.seeds) {
      for (const auto& [split, file] : s.predictions) inputs.push_back(file);
      inputs.push_back(s.heatmaps);
    }
  }
  for (const std::string* p : {&manifest.frames.dataset, &manifest.frames.frames, &manifest.frames.video}) {
    inputs.push_back(*p);
  }
  return inputs;
}

PaperTable WriteTableFiles(Manifest manifest, const TablesJobOptions& options, const std::string& dir) {
  RunBaselineRows(&manifest, dir, options.threads);
  ConvertHeatmaps(&manifest, dir);
  const PaperTable table = BuildPaperTable(manifest, options.table);
  const fs::path out(dir);
  WriteFileAtomically((out / "table.md").string(), RenderPaperTableMarkdown(table));
  WriteFileAtomically((out / "table.tex").string(), RenderPaperTableLatex(table, options.latex_intervals));
  WriteFileAtomically((out / "table.csv").string(), RenderPaperTableCsv(table));
  WriteFileAtomically((out / "table.json").string(), PaperTableJson(table).dump(1) + "\n");
  if (options.curves) WriteCurves(table, dir, options.curve_rows);
  return table;
}

PaperTable RunTablesJob(const TablesJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const Manifest manifest = ReadManifest(options.manifest);
  RefuseOutputOverInput(options.out, ManifestInputs(manifest));
  // Every file goes into a temporary folder that replaces `out` at the end.
  OutputFolder folder(options.out, "tables");
  const PaperTable table = WriteTableFiles(manifest, options, folder.work());
  folder.Commit();
  return table;
}

}  // namespace avdet

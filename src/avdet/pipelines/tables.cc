#include "avdet/pipelines/tables.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "avdet/baselines/baseline.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/baseline_preset.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/json_text.h"
#include "avdet/io/output_files.h"
#include "avdet/pipelines/baseline.h"
#include "avdet/pipelines/score.h"
#include "avdet/report/csv.h"
#include "avdet/report/plot.h"
#include "avdet/report/score_report.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// Heatmap rows (and seed runs) become predictions files in `out`, at the
// ground truth's image sizes.
void ConvertHeatmaps(Manifest* manifest, const std::string& out, const std::vector<std::string>& stems) {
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
  for (size_t i = 0; i < manifest->rows.size(); ++i) {
    ManifestRow& row = manifest->rows[i];
    if (!row.heatmaps.empty() && row.predictions.empty()) row.predictions["*"] = convert(row.heatmaps, stems[i]);
    for (ManifestSeedRun& s : row.seeds) {
      if (!s.heatmaps.empty() && s.predictions.empty()) {
        s.predictions["*"] = convert(s.heatmaps, stems[i] + ".seed" + std::to_string(s.seed));
      }
    }
  }
}

// Baseline rows are run on the manifest's frames (with their preset and
// camera motion) into predictions files in `out`. Every row's baseline and
// preset are checked before the first one runs.
void RunBaselineRows(Manifest* manifest, const std::string& out, int threads, const std::vector<std::string>& stems) {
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
    if (!row.camera_motion.empty()) options.camera_motion = *baselines::CameraMotionModeFromName(row.camera_motion);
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
        RunBaselineOnSource(baselines::PlanFrames(source, !baselines::NeedsPreviousFrame(options.kind)), source, options);
    const std::string path = (fs::path(out) / (stems[i] + ".baseline.json")).string();
    WriteFileAtomically(path, baselines::ResultsJson(run));
    row.predictions["*"] = path;
  }
}

void WriteCurves(const PaperTable& table, const std::string& out, const std::vector<std::string>& only,
                 const std::vector<std::string>& split_stems) {
  for (size_t si = 0; si < table.splits.size(); ++si) {
    const std::string& split = table.splits[si];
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
      const std::string stem = (fs::path(out) / ("pr_" + split_stems[si] + "_iou" + FormatThreshold(iou))).string();
      WritePlot(plot, stem + ".png", stem + ".svg");
      WriteFileAtomically(stem + ".tex", PgfplotsCode(plot));
      WriteFileAtomically(stem + ".csv", csv.str());
    }
  }
}

}  // namespace

std::vector<std::string> NameFileStems(const std::vector<std::string>& names, const std::string& file,
                                       const std::function<std::string(size_t)>& position) {
  const auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  std::vector<std::string> kept(names.size());
  std::map<std::string, size_t> count;  // kept stems, ignoring case
  for (size_t i = 0; i < names.size(); ++i) {
    std::string& stem = kept[i];
    for (const char c : names[i].substr(0, kMaxNameStemBytes)) {
      const bool plain = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
      stem += plain ? c : '_';
    }
    ++count[lower(stem)];
  }
  std::vector<std::string> stems(names.size());
  std::map<std::string, size_t> owner;  // final stems, ignoring case -> the name's index
  for (size_t i = 0; i < names.size(); ++i) {
    stems[i] = kept[i];
    if (kept[i].empty() || count[lower(kept[i])] > 1) {
      // FNV-1a (64 bits) of the name's bytes, its low 32 bits in hex.
      uint64_t hash = 14695981039346656037ull;
      for (const char c : names[i]) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
      char suffix[16];
      std::snprintf(suffix, sizeof suffix, "-%08x", static_cast<unsigned>(hash & 0xffffffffu));
      stems[i] += suffix;
    }
    const auto [it, fresh] = owner.emplace(lower(stems[i]), i);
    if (!fresh) {
      throw InputError(file, position(i),
                       "the name \"" + PrintableText(names[i]) + "\" and the name \"" + PrintableText(names[it->second]) +
                           "\" (" + position(it->second) + ") would write the same files (" + stems[i] +
                           "); rename one");
    }
  }
  return stems;
}

bool TablesJobOptions::IsValid(std::string* error) const {
  if (manifest.empty()) return Invalid(error, "a manifest is required");
  if (out.empty()) return Invalid(error, "an output folder is required");
  if (threads < 1 || threads > 1024) return Invalid(error, "threads: expected 1 to 1024");
  if (!static_path.empty() && !errors) return Invalid(error, "static vehicles need the error breakdown (errors)");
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

namespace {

// errors.json and errors.md: the breakdown of every row whose predictions
// cover every split ("*"), in the manifest's order.
void WriteErrorFiles(const Manifest& manifest, const PaperTable& table_figures, const TablesJobOptions& options,
                     const std::string& dir) {
  std::vector<std::pair<std::string, ScoreResult>> runs;
  for (const ManifestRow& row : manifest.rows) {
    const auto it = row.predictions.find("*");
    if (it == row.predictions.end()) continue;
    ScoreOptions so;
    so.gt_path = manifest.ground_truth;
    so.pred_path = it->second;
    so.splits_path = manifest.splits_file;
    so.drop_unknown = true;  // as the table reads its rows (frames beyond the ground truth's)
    so.evaluation = options.table.evaluation;
    so.evaluation.center_distance_enabled = false;
    so.evaluation.keep_curves = false;
    so.errors = true;
    // At the table's first AP threshold (the paper's 0.1).
    for (const std::string& m : table_figures.metrics) {
      if (m.rfind("AP@", 0) == 0) {
        so.errors_iou = std::stod(m.substr(3));
        break;
      }
    }
    so.static_path = options.static_path;
    runs.emplace_back(row.name, RunScore(so));
  }
  nlohmann::ordered_json j;
  j["definition"] = "the error breakdown of each row (docs/metrics.md), per split";
  j["static_vehicles"] = options.static_path.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(options.static_path);
  nlohmann::ordered_json rows = nlohmann::ordered_json::object();
  std::vector<std::pair<std::string, const ScoreResult*>> table;
  for (const auto& [name, run] : runs) {
    nlohmann::ordered_json splits = nlohmann::ordered_json::object();
    for (size_t k = 0; k < run.errors.size(); ++k) splits[run.result.splits[k].name] = ErrorBreakdownJson(run.errors[k], run);
    rows[name] = splits;
    table.emplace_back(name, &run);
  }
  j["rows"] = rows;
  const fs::path out(dir);
  WriteFileAtomically((out / "errors.json").string(), JsonText(j, 1) + "\n");
  WriteFileAtomically((out / "errors.md").string(), table.empty() ? std::string() : ErrorBlock(table, true));
}

}  // namespace

PaperTable WriteTableFiles(Manifest manifest, const TablesJobOptions& options, const std::string& dir) {
  // The file stems of the rows that write files (baselines, heatmaps),
  // checked before the first one runs.
  std::vector<size_t> writers;
  std::vector<std::string> names;
  for (size_t i = 0; i < manifest.rows.size(); ++i) {
    const ManifestRow& row = manifest.rows[i];
    bool heatmaps = !row.heatmaps.empty() && row.predictions.empty();
    for (const ManifestSeedRun& s : row.seeds) heatmaps = heatmaps || (!s.heatmaps.empty() && s.predictions.empty());
    if (row.baseline.empty() && !heatmaps) continue;
    writers.push_back(i);
    names.push_back(row.name);
  }
  const std::vector<std::string> writer_stems = NameFileStems(
      names, manifest.path, [&](size_t k) { return "rows[" + std::to_string(writers[k]) + "].name"; });
  std::vector<std::string> stems(manifest.rows.size());
  for (size_t k = 0; k < writers.size(); ++k) stems[writers[k]] = writer_stems[k];
  RunBaselineRows(&manifest, dir, options.threads, stems);
  ConvertHeatmaps(&manifest, dir, stems);
  const PaperTable table = BuildPaperTable(manifest, options.table);
  const fs::path out(dir);
  WriteFileAtomically((out / "table.md").string(), RenderPaperTableMarkdown(table));
  WriteFileAtomically((out / "table.tex").string(), RenderPaperTableLatex(table, options.latex_intervals));
  WriteFileAtomically((out / "table.csv").string(), RenderPaperTableCsv(table));
  WriteFileAtomically((out / "table.json").string(), JsonText(PaperTableJson(table), 1) + "\n");
  if (options.curves) {
    const bool listed = !manifest.splits.empty();  // columns.splits, else every split of the splits file
    const std::vector<std::string> split_stems =
        NameFileStems(table.splits, listed || manifest.splits_file.empty() ? manifest.path : manifest.splits_file,
                      [&](size_t k) {
                        return listed ? "columns.splits[" + std::to_string(k) + "]" : "splits." + PrintableText(table.splits[k]);
                      });
    WriteCurves(table, dir, options.curve_rows, split_stems);
  }
  if (options.errors) WriteErrorFiles(manifest, table, options, dir);
  return table;
}

PaperTable RunTablesJob(const TablesJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const Manifest manifest = ReadManifest(options.manifest);
  std::vector<std::string> inputs = ManifestInputs(manifest);
  if (!options.static_path.empty()) inputs.push_back(options.static_path);
  RefuseOutputOverInput(options.out, inputs);
  // Every file goes into a temporary folder that replaces `out` at the end.
  OutputFolder folder(options.out, "tables");
  const PaperTable table = WriteTableFiles(manifest, options, folder.work());
  folder.Commit();
  return table;
}

}  // namespace avdet

// avdet tables: Table I / Table II from an experiment manifest, with
// bootstrap intervals, beside the published figures, and PR curves.
// avdet reproduce: the main job: synthetic dataset, baselines, tables,
// heuristic, SNR sweep, into one folder with an index.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "avdet/baselines/baseline.h"
#include "avdet/cli/commands.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/output_files.h"
#include "avdet/metrics/bootstrap.h"
#include "avdet/report/paper_tables.h"
#include "avdet/report/plot.h"
#include "avdet/report/score_report.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet::cli {
namespace {

namespace fs = std::filesystem;

struct TablesArgs {
  std::string manifest, out;
  std::string published;  // empty: the figures compiled into avdet
  bool compare_published = false;
  int resamples = 1000;
  uint64_t seed = 1;
  std::vector<std::string> pairs;  // A,B
  std::string protocol = "coco";
  double cd_min_score = 0.5;
  bool curves = true;
  std::vector<std::string> curve_rows;  // empty: every provided row
};

// Heatmap rows become predictions files in `out`, at the ground truth's image sizes.
void ConvertHeatmaps(Manifest* manifest, const std::string& out) {
  const GroundTruthSet gt = ReadGroundTruth(manifest->ground_truth);
  for (ManifestRow& row : manifest->rows) {
    if (row.heatmaps.empty() || !row.predictions.empty()) continue;
    baselines::BaselineRun run;
    baselines::HeatmapOptions options;
    options.dir = row.heatmaps;
    for (const ImageInfo& image : gt.images()) {
      if (image.width <= 0 || image.height <= 0) {
        throw InputError(manifest->ground_truth, image.key, "the image size is needed to scale its heatmap");
      }
      run.keys.push_back(image.key);
      run.boxes.push_back(baselines::HeatmapBoxes(baselines::ReadHeatmap(baselines::FindHeatmap(row.heatmaps, image.key)),
                                                  cv::Size(image.width, image.height), options));
    }
    std::string name = row.name;
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    const std::string path = (fs::path(out) / (name + ".heatmap_boxes.json")).string();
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
      const int colors[6][3] = {{220, 0, 0}, {0, 0, 220}, {0, 150, 0}, {200, 120, 0}, {120, 0, 160}, {0, 150, 150}};
      int k = 0;
      for (const auto& row : table.rows) {
        if (!only.empty() && std::find(only.begin(), only.end(), row.name) == only.end()) continue;
        const auto it = row.evaluation.find(split);
        if (it == row.evaluation.end()) continue;
        const ApResult& ap = it->second.splits[0].ap[t];
        PlotSeries s{row.name, ap.curve.recall, ap.curve.precision, colors[k % 6][0], colors[k % 6][1], colors[k % 6][2], 0};
        ++k;
        for (size_t i = 0; i < ap.curve.recall.size(); ++i) {
          csv << '"' << row.name << "\"," << ap.curve.recall[i] << "," << ap.curve.precision[i] << "," << ap.curve.score[i] << "\n";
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

PaperTable MakeTable(Manifest manifest, const TablesArgs& a) {
  fs::create_directories(a.out);
  ConvertHeatmaps(&manifest, a.out);
  TableOptions options;
  options.bootstrap.resamples = a.resamples;
  options.bootstrap.seed = a.seed;
  options.evaluation.protocol = *ProtocolFromName(a.protocol);
  options.evaluation.center_distance.min_score = a.cd_min_score;
  options.compare_published = a.compare_published;
  options.published_results = a.published;
  for (const std::string& p : a.pairs) {
    const size_t comma = p.find(',');
    if (comma == std::string::npos) throw std::invalid_argument("--compare expects A,B, got " + p);
    options.pairs.emplace_back(p.substr(0, comma), p.substr(comma + 1));
  }
  const PaperTable table = BuildPaperTable(manifest, options);
  const fs::path out(a.out);
  WriteFileAtomically((out / "table.md").string(), RenderPaperTableMarkdown(table));
  WriteFileAtomically((out / "table.tex").string(), RenderPaperTableLatex(table));
  WriteFileAtomically((out / "table.csv").string(), RenderPaperTableCsv(table));
  WriteFileAtomically((out / "table.json").string(), PaperTableJson(table).dump(1) + "\n");
  if (a.curves) WriteCurves(table, a.out, a.curve_rows);
  return table;
}

// The manifest's input files, for RefuseOutputOverInput.
std::vector<std::string> ManifestInputs(const Manifest& manifest) {
  std::vector<std::string> inputs = {manifest.path, manifest.ground_truth, manifest.splits_file};
  for (const ManifestRow& row : manifest.rows) {
    for (const auto& [split, file] : row.predictions) inputs.push_back(file);
    inputs.push_back(row.heatmaps);
  }
  return inputs;
}

void RunTables(const TablesArgs& a) {
  const Manifest manifest = ReadManifest(a.manifest);
  RefuseOutputOverInput(a.out, ManifestInputs(manifest));
  // Every file goes into a temporary folder that replaces --out at the end.
  OutputFolder folder(a.out, "tables");
  TablesArgs into = a;
  into.out = folder.work();
  const PaperTable table = MakeTable(manifest, into);
  folder.Commit();
  std::cout << RenderPaperTableMarkdown(table);
  std::printf("wrote %s (table.md, table.tex, table.csv, table.json%s)\n", a.out.c_str(), a.curves ? ", pr_*.png/svg/tex/csv" : "");
}

// ----------------------------------------------------------------- reproduce

struct ReproduceArgs {
  std::string out = "out/reproduce";
  uint64_t seed = 1;
  std::vector<std::string> rows;  // NAME=FILE: AV-Det predictions on the synthetic test split
  int threads = 0;
  int resamples = 1000;
};

void RunReproduce(const ReproduceArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  auto step = [&](const std::string& what) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "avdet reproduce [%6.1f s] %s\n", s, what.c_str());
  };
  static const char* kAvDet[] = {"AV-Det 6-channel Oracle", "AV-Det 1-channel", "AV-Det 2-channel", "AV-Det 4-channel",
                                 "AV-Det 6-channel"};
  // Every option is checked before anything is written.
  if (a.threads < 0) throw std::invalid_argument("--threads must be >= 0 (0: one per core)");
  if (a.resamples < 1 || a.resamples > kMaxResamples) {
    throw std::invalid_argument("--resamples must lie in [1, " + std::to_string(kMaxResamples) + "]");
  }
  std::vector<std::string> row_files;
  for (const std::string& spec : a.rows) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      throw std::invalid_argument("--row expects NAME=FILE, got \"" + spec + "\"");
    }
    const std::string name = spec.substr(0, eq);
    if (std::find(std::begin(kAvDet), std::end(kAvDet), name) == std::end(kAvDet)) {
      std::string names;
      for (const char* n : kAvDet) names += std::string(names.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--row: no row is named \"" + name + "\"; the rows are " + names);
    }
    std::ifstream probe(spec.substr(eq + 1));
    if (!probe) throw InputError(spec.substr(eq + 1), "", "cannot open the predictions of --row " + name);
    row_files.push_back(spec.substr(eq + 1));
  }
  const fs::path out(a.out);
  RefuseOutputOverInput(a.out, row_files);
  // The folder: new, empty, or an earlier avdet output (never anything else).
  RefuseForeignFolder(a.out);
  fs::create_directories(out);
  WriteFileAtomically((out / kOutputMarker).string(), "written by avdet reproduce\n");
  const int threads = a.threads > 0 ? a.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // 1. The synthetic dataset.
  step("generating the synthetic dataset");
  synth::DatasetOptions d;
  d.out_dir = (out / "dataset").string();
  d.seed = a.seed;
  d.threads = threads;
  // Replaces an earlier avdet dataset there, and nothing else (synth's OutputFolder).
  synth::WriteSyntheticDataset(d, [&](const std::string& line) { step("  " + line); });
  // 2. Every baseline.
  const baselines::FramePlan plan = baselines::PlanDataset(d.out_dir);
  const std::string detections = d.out_dir + "/test/vehicle_detections.json";
  struct Run {
    std::string name, label, published, file;
    baselines::BaselineOptions options;
  };
  std::vector<Run> runs;
  OutputFolder prediction_folder((out / "predictions").string(), "reproduce");
  const fs::path predictions(prediction_folder.path());
  auto add = [&](const std::string& name, const std::string& label, const std::string& published,
                 baselines::BaselineKind kind, bool camera) {
    Run r{name, label, published, (predictions / (name + ".json")).string(), {}};
    r.options.kind = kind;
    r.options.threads = threads;
    r.options.flow.compensate_camera = camera;
    r.options.detector.detections = detections;
    runs.push_back(r);
  };
  using K = baselines::BaselineKind;
  add("framediff", "Frame Differencing", "Frame Differencing", K::kFrameDiff, false);
  add("flow", "Optical Flow", "Optical Flow", K::kFlow, false);
  add("flow+camera-motion", "Optical Flow + camera motion", "", K::kFlow, true);
  add("detector", "Pre-trained Detector", "Pre-trained Detector", K::kDetector, false);
  add("detector+flow", "Pre-trained Detector + Flow", "Pre-trained Detector + Flow", K::kDetectorFlow, false);
  for (const Run& r : runs) {
    step("baseline " + r.name);
    const std::string file = (fs::path(prediction_folder.work()) / fs::path(r.file).filename()).string();
    WriteFileAtomically(file, baselines::ResultsJson(baselines::RunBaseline(plan, r.options)));
  }
  prediction_folder.Commit();
  // 3. Table I.
  step("Table I with bootstrap intervals");
  const std::string splits = (out / "splits.json").string();
  WriteFileAtomically(splits, "{\"splits\": {\"full\": [\"*\"], \"dynamic\": [\"*handheld*\"]}}\n");
  Manifest manifest;
  manifest.path = (out / "manifest.json").string();
  manifest.ground_truth = d.out_dir + "/test";
  manifest.splits_file = splits;
  for (const Run& r : runs) manifest.rows.push_back({r.label, "baseline", r.published, {{"*", r.file}}, ""});
  for (const char* name : kAvDet) {
    ManifestRow row{name, std::string(name).find("Oracle") != std::string::npos ? "oracle" : "self-supervised", name, {}, ""};
    for (const std::string& spec : a.rows) {
      const size_t eq = spec.find('=');
      if (eq != std::string::npos && spec.substr(0, eq) == name) row.predictions["*"] = spec.substr(eq + 1);
    }
    manifest.rows.push_back(row);
  }
  TablesArgs t;
  OutputFolder table_folder((out / "table1").string(), "reproduce");
  t.out = table_folder.work();
  t.compare_published = true;
  t.resamples = a.resamples;
  t.seed = a.seed;
  t.pairs = {"Pre-trained Detector + Flow,Pre-trained Detector", "Optical Flow + camera motion,Optical Flow"};
  const PaperTable table = MakeTable(manifest, t);
  table_folder.Commit();
  // 4. The heuristic and the SNR sweep, through their commands.
  auto run_command = [&](std::vector<std::string> argv) {
    CLI::App app;
    AddAudioCommands(app);
    std::vector<const char*> c = {"avdet"};
    for (const std::string& s : argv) c.push_back(s.c_str());
    app.parse(static_cast<int>(c.size()), c.data());
  };
  step("the volume heuristic");
  run_command({"heuristic", "--dataset", d.out_dir + "/train", "--out", (out / "heuristic").string()});
  step("the SNR sweep (Fig. 4)");
  run_command({"snr-sweep", "--dataset", d.out_dir + "/train", "--seeds", "3", "--out", (out / "snr").string()});
  // 5. The index.
  std::ostringstream index;
  index << "# avdet reproduce\n\nSynthetic dataset (seed " << a.seed << "): `dataset/` (contact sheet: "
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
  for (const Run& r : runs) index << "- " << r.label << ": `predictions/" << r.name << ".json`\n";
  WriteFileAtomically((out / "index.md").string(), index.str());
  step("done: " + (out / "index.md").string());
  std::cout << "\n" << RenderPaperTableMarkdown(table);
  std::ifstream heuristic(out / "heuristic" / "heuristic.json");
  const auto h = nlohmann::json::parse(heuristic);
  if (!h["overall"].is_null()) {
    std::printf("\nvolume heuristic precision: Positive %.1f%%, Negative %.1f%% (paper: 94.2%%, 77.7%%)\n",
                100 * h["overall"]["positive"].get<double>(), 100 * h["overall"]["negative"].get<double>());
  }
  std::printf("everything is linked from %s\n", (out / "index.md").string().c_str());
}

}  // namespace

void AddTablesCommands(CLI::App& app) {
  {
    auto a = std::make_shared<TablesArgs>();
    CLI::App* cmd = app.add_subcommand("tables", "the paper's tables from an experiment manifest, with bootstrap intervals");
    cmd->add_option("--manifest", a->manifest, "experiment manifest (JSON, docs/tables.md)")->required();
    cmd->add_option("--out", a->out, "output directory")->required();
    cmd->add_flag("--compare-published", a->compare_published, "show the published figure and the difference in each cell");
    cmd->add_option("--published", a->published, "a published-results.json (default: the paper's, built in)");
    cmd->add_option("--resamples", a->resamples, "bootstrap resamples per split")->capture_default_str();
    cmd->add_option("--seed", a->seed, "bootstrap seed")->check(Seed())->capture_default_str();
    cmd->add_option("--compare", a->pairs, "A,B: how often row A beats row B over the same resamples");
    cmd->add_option("--protocol", a->protocol, "coco, voc or voc11")->check(CLI::IsMember({"coco", "voc", "voc11"}))->capture_default_str();
    cmd->add_option("--cd-min-score", a->cd_min_score, "CD uses predictions with score >= this")->capture_default_str();
    cmd->add_option("--curve-rows", a->curve_rows, "rows drawn in the PR curves, comma separated (default: all)")->delimiter(',');
    cmd->callback([a] { RunTables(*a); });
  }
  {
    auto a = std::make_shared<ReproduceArgs>();
    CLI::App* cmd = app.add_subcommand("reproduce", "the main job: synthetic dataset, baselines, tables, heuristic, SNR curve");
    cmd->add_option("--out", a->out, "output folder")->capture_default_str();
    cmd->add_option("--seed", a->seed, "seed of the dataset and the bootstrap")->check(Seed())->capture_default_str();
    cmd->add_option("--row", a->rows, "NAME=FILE: predictions of an AV-Det row (Table I's names) on the synthetic test split");
    cmd->add_option("--threads", a->threads, "threads (0: one per core)")->capture_default_str();
    cmd->add_option("--resamples", a->resamples, "bootstrap resamples")->capture_default_str();
    cmd->callback([a] { RunReproduce(*a); });
  }
}

}  // namespace avdet::cli

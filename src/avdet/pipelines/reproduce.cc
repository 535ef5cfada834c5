#include "avdet/pipelines/reproduce.h"

#include <algorithm>
#include <filesystem>
#include <atomic>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avdet/baselines/baseline.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/io/splits_reader.h"
#include "avdet/metrics/bootstrap.h"
#include "avdet/pipelines/baseline.h"
#include "avdet/pipelines/draw.h"
#include "avdet/pipelines/report_page.h"
#include "avdet/pipelines/tables.h"
#include "avdet/report/markup.h"
#include "avdet/report/published_results.h"
#include "avdet/report/score_report.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

struct BaselineRow {
  std::string name, label, published;
  baselines::BaselineKind kind;
  baselines::CameraMotionMode camera_motion;
};

// Table I's baseline group as the paper ran it (frames as they are), and
// beside each frame-comparing baseline the defaults a user gets: the camera
// motion measured per scene and compensated in the handheld ones.
constexpr auto kOff = baselines::CameraMotionMode::kOff;
constexpr auto kAuto = baselines::CameraMotionMode::kAuto;
const BaselineRow kBaselineRows[] = {
    {"framediff", "Frame Differencing", "Frame Differencing", baselines::BaselineKind::kFrameDiff, kOff},
    {"framediff+camera-motion", "Frame Differencing + camera motion", "", baselines::BaselineKind::kFrameDiff, kAuto},
    {"flow", "Optical Flow", "Optical Flow", baselines::BaselineKind::kFlow, kOff},
    {"flow+camera-motion", "Optical Flow + camera motion", "", baselines::BaselineKind::kFlow, kAuto},
    {"detector", "Pre-trained Detector", "Pre-trained Detector", baselines::BaselineKind::kDetector, kOff},
    {"detector+flow", "Pre-trained Detector + Flow", "Pre-trained Detector + Flow",
     baselines::BaselineKind::kDetectorFlow, kOff},
    {"detector+flow+camera-motion", "Pre-trained Detector + Flow + camera motion", "",
     baselines::BaselineKind::kDetectorFlow, kAuto},
    // Beyond the paper: the classical method a user would try next.
    {"bgsub", "Background Subtraction (MOG2)", "", baselines::BaselineKind::kBgSub, kOff},
    {"bgsub+camera-motion", "Background Subtraction (MOG2) + camera motion", "", baselines::BaselineKind::kBgSub, kAuto},
};

std::string IndexMarkdown(const ReproduceOptions& options, const ReproduceResult& result, bool models_built) {
  std::ostringstream index;
  index << "# avdet reproduce\n\nSynthetic dataset (seed " << options.seed << "): `dataset/` (contact sheet: "
        << "[dataset/contact_sheet.png](dataset/contact_sheet.png)).\n\n";
  if (!result.models.empty()) {
    index << "## The reference models\n\nIn `models/` (docs/models.md), trained on `dataset/train`"
          << (options.quick ? " (`--quick`: the 6-channel teacher and student only)" : "");
    if (options.model_seeds.size() > 1) {
      index << ", each row with seeds";
      for (size_t i = 0; i < options.model_seeds.size(); ++i) index << (i ? ", " : " ") << options.model_seeds[i];
      index << " (the tables: mean ± standard deviation over the seeds, min to max; the Fig. 4 teachers: seed "
            << options.model_seeds[0] << ")";
    }
    index << ":\n\n";
    for (const std::string& line : result.models) index << "- " << line << "\n";
    index << "\n";
  } else if (!options.models) {
    index << "The reference models were not trained (`--no-models`).\n\n";
  } else if (!models_built) {
    index << "The reference models are not built here (they need libtorch: `scripts/install-deps.sh`, then rebuild).\n\n";
  }
  const auto curves = [&](const PaperTable& table, const std::string& dir) {
    index << "Precision-recall curves: ";
    // The files' stems as the tables job wrote them (the table is written: they are distinct).
    const std::vector<std::string> stems =
        NameFileStems(table.splits, dir, [](size_t k) { return "splits[" + std::to_string(k) + "]"; });
    for (size_t k = 0; k < table.splits.size(); ++k) {
      for (double iou : table.evaluation.iou_thresholds) {
        index << "[" << MarkdownCell(table.splits[k]) << " @" << FormatThreshold(iou) << "](" << dir << "/pr_" << stems[k]
              << "_iou" << FormatThreshold(iou) << ".png) ";
      }
    }
    index << "\n\n";
  };
  index << "## Table I: the teacher and the baselines on the synthetic dataset, beside the paper\n\n"
        << RenderPaperTableMarkdown(result.table) << "\n"
        << "Also as [LaTeX](table1/table.tex), [CSV](table1/table.csv), [JSON](table1/table.json). "
        << "`--row NAME=FILE` replaces a row with predictions on `dataset/test`.\n\n";
  curves(result.table, "table1");
  // Why each row's AP is what it is: the error breakdown the tables job wrote.
  const auto errors = [&](const std::string& dir, const char* what) {
    std::ifstream in(fs::path(options.out) / dir / "errors.md");
    std::stringstream text;
    text << in.rdbuf();
    if (!in || text.str().empty()) return;
    index << "### Why " << what << " miss: the error breakdown\n\n" << text.str()
          << "\nStatic: false positives on parked vehicles (`dataset/test/static_vehicles.json`); the definitions in "
             "docs/metrics.md. Also as [JSON](" << dir << "/errors.json).\n\n";
  };
  errors("table1", "Table I's rows");
  if (!result.figures.empty()) {
    index << "### Fig. 5: what the 6-channel teacher sees\n\n![the 6-channel teacher](figures/teacher-6ch.png)\n\n"
          << "Images where it finds every vehicle, then its worst (heatmap colour-coded, its boxes green with the score, "
             "the ground truth blue, parked vehicles dashed, each error labelled). The six images that lose the most AP: "
             "[PNG](figures/teacher-6ch-worst.png), [SVG](figures/teacher-6ch-worst.svg). The whole report on one page: "
             "[index.html](index.html).\n\n";
  }
  index << "## Table II: the students\n\n" << RenderPaperTableMarkdown(result.students) << "\n"
        << "Also as [LaTeX](table2/table.tex), [CSV](table2/table.csv), [JSON](table2/table.json).\n\n";
  curves(result.students, "table2");
  errors("table2", "the students");
  index << "## The volume heuristic\n\n[heuristic/heuristic.json](heuristic/heuristic.json), per-recording "
        << "volume plots in `heuristic/` (Fig. 3).\n\n## Fig. 4: the SNR sweep\n\n"
        << "![SNR curve](snr/snr_curve.png)\n\n[CSV](snr/snr_sweep.csv), [JSON](snr/snr_sweep.json), "
        << "[pgfplots](snr/snr_curve.tex).\n\n## Predictions\n\n";
  for (const auto& [label, file] : result.predictions) {
    index << "- " << label << ": `" << fs::relative(file, options.out).string() << "`\n";
  }
  return index.str();
}

}  // namespace

bool ModelEpochs::IsValid(std::string* error) const {
  for (const auto& [name, value] : {std::pair<const char*, int>{"teacher", teacher}, {"oracle", oracle},
                                    {"student", student}, {"quick student", quick_student},
                                    {"image student", image_student}}) {
    if (value < 1 || value > 10000) return Invalid(error, std::string(name) + " epochs: expected 1 to 10000");
  }
  return true;
}

std::vector<uint64_t> ParseModelSeeds(const std::string& spec, uint64_t first) {
  const auto number = [&](const std::string& text) -> uint64_t {
    if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos) {
      throw std::invalid_argument("--seeds: expected a count or a list of seeds (integers in [0, 2^63)) separated by "
                                  "commas, found \"" + PrintableText(text) + "\"");
    }
    const uint64_t v = std::stoull(text);
    if (v > (uint64_t{1} << 63) - 1) throw std::invalid_argument("--seeds: " + text + " is not below 2^63");
    return v;
  };
  std::vector<uint64_t> seeds;
  if (spec.find(',') == std::string::npos) {
    const uint64_t n = number(spec);
    if (n < 1 || n > kMaxReproduceSeeds) {
      throw std::invalid_argument("--seeds: a count of seeds is 1 to " + std::to_string(kMaxReproduceSeeds) + ", found " + spec);
    }
    if (first > (uint64_t{1} << 63) - n) throw std::invalid_argument("--seeds: --seed + the count must stay below 2^63");
    for (uint64_t k = 0; k < n; ++k) seeds.push_back(first + k);
    return seeds;
  }
  size_t from = 0;
  for (;;) {
    const size_t comma = spec.find(',', from);
    seeds.push_back(number(spec.substr(from, comma == std::string::npos ? std::string::npos : comma - from)));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  // A repeat or too many: ReproduceOptions::IsValid's one check, here too.
  ReproduceOptions checked;
  checked.model_seeds = seeds;
  if (std::string error; !checked.IsValid(&error)) throw std::invalid_argument(error);
  return seeds;
}

namespace {

// The synthetic dataset `options` asks for, written into `dir`.
synth::DatasetOptions DatasetOptionsOf(const ReproduceOptions& options, const std::string& dir, int threads) {
  synth::DatasetOptions d;
  d.out_dir = dir;
  d.seed = options.seed;
  d.scenes = options.scenes;
  d.dynamic_scenes = options.dynamic_scenes;
  d.minutes = options.minutes;
  d.threads = threads;
  return d;
}

}  // namespace

bool ReproduceOptions::IsValid(std::string* error) const {
  if (model_seeds.size() > kMaxReproduceSeeds) {
    return Invalid(error, "--seeds: at most " + std::to_string(kMaxReproduceSeeds) + " seeds");
  }
  for (size_t i = 0; i < model_seeds.size(); ++i) {
    if (std::find(model_seeds.begin(), model_seeds.begin() + static_cast<std::ptrdiff_t>(i), model_seeds[i]) !=
        model_seeds.begin() + static_cast<std::ptrdiff_t>(i)) {
      return Invalid(error, "--seeds: seed " + std::to_string(model_seeds[i]) + " is listed twice");
    }
  }
  if (out.empty()) return Invalid(error, "an output folder is required");
  if (!DatasetOptionsOf(*this, out, 1).IsValid(error)) return false;
  if (!epochs.IsValid(error)) return false;
  if (threads < 0) return Invalid(error, "--threads must be >= 0 (0: one per core)");
  if (resamples < 1 || resamples > kMaxResamples) {
    return Invalid(error, "--resamples must lie in [1, " + std::to_string(kMaxResamples) + "]");
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string& name = rows[i].first;
    const std::string& file = rows[i].second;
    for (size_t j = 0; j < i; ++j) {
      if (rows[j].first == name) return Invalid(error, "--row: the row \"" + name + "\" is given twice");
    }
    const auto named = [&](const char* n) { return name == n; };
    if (std::none_of(std::begin(kAvDetRows), std::end(kAvDetRows), named) &&
        std::none_of(std::begin(kStudentRows), std::end(kStudentRows), named)) {
      std::string names;
      for (const char* n : kAvDetRows) names += std::string(names.empty() ? "" : ", ") + n;
      for (const char* n : kStudentRows) names += std::string(", ") + n;
      return Invalid(error, "--row: no row is named \"" + name + "\"; the rows are " + names);
    }
    if (file.empty()) return Invalid(error, "--row " + name + ": no predictions file");
  }
  return true;
}

ReproduceResult RunReproduce(const ReproduceOptions& options, const std::function<void(const std::string&)>& progress,
                             const ModelStage& models) {
  std::mutex progress_mutex;  // the models report from their own threads
  const auto step = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(progress_mutex);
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
  RefuseForeignFolder(options.out, "reproduce");  // its files go into the folder: never into another's
  fs::create_directories(out);
  WriteFileAtomically((out / kOutputMarker).string(), "written by avdet reproduce\n");
  const int threads =
      options.threads > 0 ? options.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ReproduceResult result;
  const std::vector<uint64_t> model_seeds =
      options.model_seeds.empty() ? std::vector<uint64_t>{options.seed} : options.model_seeds;
  // 1. The synthetic dataset.
  step("generating the synthetic dataset");
  const synth::DatasetOptions d = DatasetOptionsOf(options, (out / "dataset").string(), threads);
  // Replaces an earlier avdet dataset there, and nothing else (synth's OutputFolder).
  synth::WriteSyntheticDataset(d, [&](const std::string& line) { step("  " + line); });
  // 2. The reference models, trained while the baselines run (each on its
  // own threads; the models' figures do not depend on what runs beside them).
  std::atomic<bool> stop_models{false};
  std::optional<OutputFolder> model_folder;
  std::future<ModelStageResult> training;
  if (options.models && models) {
    step(options.quick ? "the reference models (quick: the 6-channel teacher and student), beside the baselines"
                       : "the reference models, beside the baselines");
    model_folder.emplace((out / "models").string(), "reproduce");
    ModelStageRequest request;
    request.dataset = d.out_dir;
    request.out = model_folder->work();
    request.quick = options.quick;
    request.threads = threads;
    request.seeds = model_seeds;
    request.epochs = options.epochs;
    request.stop = &stop_models;
    training = std::async(std::launch::async, [&, request] {
      return models(request, [&](const std::string& line) { step("  " + line); });
    });
  }
  // Should a baseline fail, the models stop at their next epoch.
  struct StopOnExit {
    std::atomic<bool>* stop;
    std::future<ModelStageResult>* training;
    ~StopOnExit() {
      stop->store(true);
      if (training->valid()) training->wait();
    }
  } stop_on_exit{&stop_models, &training};
  // 3. Every baseline.
  const baselines::FramePlan plan = baselines::PlanDataset(d.out_dir);
  OutputFolder prediction_folder((out / "predictions").string(), "reproduce");
  for (const BaselineRow& r : kBaselineRows) {
    step("baseline " + r.name);
    baselines::BaselineOptions b;
    b.kind = r.kind;
    b.threads = threads;
    b.camera_motion = r.camera_motion;
    b.detector.detections = d.out_dir + "/test/vehicle_detections.json";
    const std::string file = r.name + ".json";
    WriteFileAtomically((fs::path(prediction_folder.work()) / file).string(),
                        baselines::ResultsJson(baselines::RunBaseline(plan, b)));
    result.predictions.emplace_back(r.label, (fs::path(prediction_folder.path()) / file).string());
  }
  // Table II's classical audio-only row: SRP-PHAT over each scene's array,
  // every test image (it needs no frame before).
  step("baseline srp-phat (audio only)");
  WriteFileAtomically((fs::path(prediction_folder.work()) / "srp-phat.json").string(),
                      baselines::ResultsJson(RunSrpPhatBaseline(baselines::PlanDataset(d.out_dir, {}, /*with_first=*/true),
                                                                d.out_dir, baselines::SrpPhatOptions{})));
  const std::string srp_phat_predictions = (fs::path(prediction_folder.path()) / "srp-phat.json").string();
  prediction_folder.Commit();
  // The models' files.
  ModelStageResult trained;
  std::string models_dir;
  if (training.valid()) {
    trained = training.get();
    step("the reference models: done");
    model_folder->Commit();
    models_dir = model_folder->path();
  }
  const auto in_models = [&](const std::string& file) { return (fs::path(models_dir) / file).string(); };
  result.models = trained.models;
  // 4. Table I.
  step("Table I with bootstrap intervals");
  const std::string splits = (out / "splits.json").string();
  WriteFileAtomically(splits, SplitsJson(ParseSplits(FreiburgSplitsJson(), "results/splits/freiburg.json")));
  Manifest manifest;
  manifest.path = (out / "manifest.json").string();
  manifest.ground_truth = d.out_dir + "/test";
  manifest.splits_file = splits;
  for (size_t i = 0; i < std::size(kBaselineRows); ++i) {
    const BaselineRow& r = kBaselineRows[i];
    ManifestRow row;
    row.name = r.label;
    row.group = "baseline";
    row.published = r.published;
    row.predictions["*"] = result.predictions[i].second;
    manifest.rows.push_back(row);
  }
  // A model's row, replaced by the user's predictions where given.
  // With several seeds, the other seeds' outputs of the row too.
  const auto model_row = [&](const char* name, const char* group, bool teachers) {
    ManifestRow row;
    row.name = name;
    // The rows beyond the paper have no published figure (as SRP-PHAT's).
    const auto same = [&](const char* n) { return std::string(n) == name; };
    if (std::none_of(std::begin(kGccStudentRows), std::end(kGccStudentRows), same) &&
        std::none_of(std::begin(kStudentControlRows), std::end(kStudentControlRows), same)) {
      row.published = name;
    }
    row.group = group;
    const auto files_of = [&](const ModelStageResult::SeedFiles& f) { return teachers ? f.teachers : f.students; };
    for (const auto& [row_name, file] : teachers ? trained.teachers : trained.students) {
      if (row_name != name) continue;
      if (teachers) row.heatmaps = in_models(file);
      else row.predictions["*"] = in_models(file);
    }
    if (!row.heatmaps.empty() || !row.predictions.empty()) {
      for (const ModelStageResult::SeedFiles& f : trained.other_seeds) {
        for (const auto& [row_name, file] : files_of(f)) {
          if (row_name != name) continue;
          ManifestSeedRun run;
          run.seed = f.seed;
          if (teachers) run.heatmaps = in_models(file);
          else run.predictions["*"] = in_models(file);
          row.seeds.push_back(run);
        }
      }
      if (!row.seeds.empty()) row.seed = model_seeds[0];
    }
    for (const auto& [row_name, file] : options.rows) {
      if (row_name == name) {
        row.predictions["*"] = file;
        row.heatmaps.clear();
        row.seeds.clear();
        row.seed.reset();
      }
    }
    return row;
  };
  for (const char* name : kAvDetRows) {
    manifest.rows.push_back(model_row(name, std::string(name).find("Oracle") != std::string::npos ? "oracle" : "self-supervised", true));
  }
  TablesJobOptions t;
  // Every row's error breakdown, with the synthetic dataset's parked vehicles as static ones.
  t.errors = true;
  if (const std::string statics = d.out_dir + "/test/static_vehicles.json"; fs::exists(statics)) t.static_path = statics;
  t.table.compare_published = true;
  t.table.bootstrap.resamples = options.resamples;
  t.table.bootstrap.seed = options.seed;
  t.table.pairs = {{"Pre-trained Detector + Flow", "Pre-trained Detector"},
                   {"Optical Flow + camera motion", "Optical Flow"},
                   // The paper's findings (docs/models.md).
                   {"AV-Det 6-channel", "Frame Differencing"},
                   {"AV-Det 6-channel", "Optical Flow"},
                   {"AV-Det 6-channel", "AV-Det 1-channel"}};
  OutputFolder table_folder((out / "table1").string(), "reproduce");
  result.table = WriteTableFiles(manifest, t, table_folder.work());
  table_folder.Commit();
  // The 6-channel teacher's boxes (its heatmaps' or the user's row) as the tables job left them.
  std::string teacher_boxes, teacher_heatmaps;
  for (const PaperTable::Row& row : result.table.rows) {
    if (row.name != "AV-Det 6-channel" || row.predictions.empty()) continue;
    const fs::path file(row.predictions);
    const fs::path inside = file.lexically_relative(table_folder.work());
    teacher_boxes = !inside.empty() && *inside.begin() != ".." ? (fs::path(table_folder.path()) / inside).string() : row.predictions;
  }
  for (const ManifestRow& row : manifest.rows) {
    if (row.name == "AV-Det 6-channel") teacher_heatmaps = row.heatmaps;
  }
  // 5. Table II: the students.
  step("Table II with bootstrap intervals");
  Manifest students = manifest;
  students.path = (out / "manifest_students.json").string();
  students.table = "student";
  students.rows.clear();
  for (const char* name : kStudentRows) students.rows.push_back(model_row(name, "student", false));
  {
    ManifestRow row;
    row.name = kSrpPhatRow;
    row.group = "baseline";
    row.predictions["*"] = srp_phat_predictions;
    students.rows.push_back(row);
  }
  TablesJobOptions t2 = t;
  t2.table.pairs = {{"Student 6-channel", "Student 1-channel"},
                    {"Student 6-channel (GCC-PHAT)", "Student 6-channel"},
                    {"Student 6-channel", "Student 6-channel (constant input)"},
                    {"Student 6-channel", "Student 6-channel (other recording's audio)"},
                    {"Student 6-channel (GCC-PHAT)", "Student 6-channel (constant input)"},
                    {"Student 6-channel (GCC-PHAT)", "Student 6-channel (GCC-PHAT, other recording's audio)"}};
  OutputFolder students_folder((out / "table2").string(), "reproduce");
  result.students = WriteTableFiles(students, t2, students_folder.work());
  students_folder.Commit();
  // 6. The heuristic and the SNR sweep on the training recordings, with the models' AP@0.1.
  step("the volume heuristic");
  HeuristicJobOptions h;
  h.input.dataset = d.out_dir + "/train";
  h.out = (out / "heuristic").string();
  result.heuristic = RunHeuristicJob(h);
  step("the SNR sweep (Fig. 4)");
  SnrSweepJobOptions s;
  s.input.dataset = d.out_dir + "/train";
  s.sweep.seeds = options.quick ? 1 : 3;
  for (const auto& [snr, file] : trained.snr) s.predictions.emplace_back(snr, in_models(file));
  s.gt = manifest.ground_truth;
  s.out = (out / "snr").string();
  result.sweep = RunSnrSweepJob(s);
  // 7. Fig. 5 and the report page of the 6-channel teacher.
  if (!teacher_boxes.empty()) {
    step("the 6-channel teacher's figure (Fig. 5) and report page");
    const std::string gt = (fs::path(manifest.ground_truth) / "coco_gt.json").string();
    const std::string statics = fs::exists(t.static_path) ? t.static_path : std::string();
    OutputFolder figures((out / "figures").string(), "reproduce");
    DrawOptions draw;
    draw.gt_path = gt;
    draw.pred_path = teacher_boxes;
    draw.heatmaps_dir = teacher_heatmaps;
    draw.static_path = statics;
    draw.images_dir = manifest.ground_truth;
    draw.splits_path = splits;
    draw.worst = 6;
    draw.split = "full";
    draw.cols = 2;
    draw.cell_width = 640;
    draw.out = {(fs::path(figures.work()) / "teacher-6ch-worst.png").string(),
                (fs::path(figures.work()) / "teacher-6ch-worst.svg").string()};
    const DrawResult worst = RunDraw(draw);
    // Images where it finds every vehicle (the dynamic split's first), beside three failure cases.
    ScoreOptions so;
    so.gt_path = gt;
    so.pred_path = teacher_boxes;
    so.splits_path = splits;
    so.errors = true;
    so.evaluation.center_distance_enabled = false;
    const ScoreResult scored = RunScore(so);
    std::vector<std::string> found;
    const GroundTruthSet& set = *scored.gt;
    size_t flat = 0;
    std::vector<std::pair<bool, std::string>> candidates;  // (static camera, key)
    for (size_t i = 0; i < set.NumImages(); ++i) {
      const size_t n = set.BoxesOf(i).size();
      bool all = n > 0;
      for (size_t k = 0; k < n; ++k) all = all && scored.error_types.gt_types[flat + k] == ErrorType::kNone;
      flat += n;
      if (all) candidates.emplace_back(set.images()[i].scene.find("handheld") == std::string::npos, set.images()[i].key);
    }
    std::stable_sort(candidates.begin(), candidates.end());  // handheld scenes first
    for (size_t k = 0; k < candidates.size() && found.size() < 3; ++k) found.push_back(candidates[k].second);
    draw.worst = 0;
    draw.split.clear();
    draw.keys = found;
    for (size_t k = 0; k < worst.cells.size() && k < 3; ++k) draw.keys.push_back(worst.cells[k].key);
    draw.out = {(fs::path(figures.work()) / "teacher-6ch.png").string(), (fs::path(figures.work()) / "teacher-6ch.svg").string()};
    if (!draw.keys.empty()) RunDraw(draw);
    figures.Commit();
    for (const char* name : {"teacher-6ch.png", "teacher-6ch.svg", "teacher-6ch-worst.png", "teacher-6ch-worst.svg"}) {
      if (fs::exists(out / "figures" / name)) result.figures.push_back((out / "figures" / name).string());
    }
    ReportPageOptions page;
    page.score = so;
    page.score.static_path = statics;
    page.score.evaluation.center_distance_enabled = true;
    page.images_dir = manifest.ground_truth;
    page.heatmaps_dir = teacher_heatmaps;
    page.title = "avdet reproduce: the AV-Det 6-channel teacher";
    page.links = {{"index (Markdown)", "index.md"}, {"Table I", "table1/table.md"}, {"Table II", "table2/table.md"},
                  {"Table I's error breakdown", "table1/errors.md"}, {"Fig. 5", "figures/teacher-6ch.png"},
                  {"Fig. 4", "snr/snr_curve.png"}};
    page.out = (out / "index.html").string();
    result.page = RunReportPage(page).path;
  }
  // 8. The index.
  result.index = (out / "index.md").string();
  WriteFileAtomically(result.index, IndexMarkdown(options, result, static_cast<bool>(models)));
  step("done: " + result.index);
  return result;
}

}  // namespace avdet

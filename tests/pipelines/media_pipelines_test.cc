// The media jobs as library functions (pipelines/baseline.h, heuristic.h,
// snr_sweep.h): their results agree with the files they write and with the
// library steps they are made of.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sstream>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/pipelines/baseline.h"
#include "avdet/pipelines/heuristic.h"
#include "avdet/pipelines/snr_sweep.h"
#include "avdet/pipelines/tables.h"
#include "avdet/core/error.h"
#include "avdet/pipelines/score.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string& Dataset() { return testing::SharedSyntheticDataset(); }

// Predictions of frames the ground truth does not list are dropped (the
// tables do so too).
double ApAt01(const std::string& predictions, const std::string& gt_path) {
  const GroundTruthSet gt = ReadGroundTruth(gt_path);
  EvaluationOptions eval;
  eval.iou_thresholds = {0.1};
  return Evaluate(ReadCocoResults(predictions, gt, ResultsReadOptions{true}), gt, {FullSplit()}, eval)
      .splits[0]
      .ap[0]
      .ap.value_or(0);
}

TEST(TuneJob, EveryPointScoresAsTheBaselineJobWithItsParameters) {
  TuneJobOptions t;
  t.source.dataset = Dataset();
  t.baseline.kind = baselines::BaselineKind::kFrameDiff;
  t.axes = {{"threshold", 10, 40, 15}, {"close", 5, 25, 20}};
  t.tune_on = "full";  // every test image, as the baseline job's output is scored
  const TuneJobResult r = RunTuneJob(t);
  EXPECT_EQ(r.report_on, "the second half of the scored images");
  ASSERT_EQ(r.points.size(), 6u);  // 3 x 2, the first axis fastest
  EXPECT_EQ(r.points[1].values, (std::vector<double>{25, 5}));
  EXPECT_EQ(r.points[3].values, (std::vector<double>{10, 25}));
  testing::ScratchDir out;
  double best = -1;
  for (size_t i = 0; i < r.points.size(); ++i) {
    BaselineJobOptions b;
    b.source.dataset = Dataset();
    b.baseline.kind = baselines::BaselineKind::kFrameDiff;
    ASSERT_TRUE(b.baseline.Set("threshold", r.points[i].values[0], nullptr));
    ASSERT_TRUE(b.baseline.Set("close", r.points[i].values[1], nullptr));
    b.out = (out.path() / ("p" + std::to_string(i) + ".json")).string();
    RunBaselineJob(b);
    EXPECT_DOUBLE_EQ(r.points[i].ap, ApAt01(b.out, Dataset() + "/test")) << i;
    best = std::max(best, r.points[i].ap);
  }
  EXPECT_EQ(r.points[r.best].ap, best);
  for (size_t i = 0; i < r.best; ++i) EXPECT_LT(r.points[i].ap, best);  // the first best
  // The held-out half is reported with every figure; the preset holds the
  // chosen point.
  ASSERT_EQ(r.report.splits.size(), 1u);
  EXPECT_EQ(r.report.splits[0].ap.size(), 3u);
  EXPECT_GT(r.report_images, 0u);
  EXPECT_EQ(r.preset.baseline, "framediff");
  baselines::BaselineOptions chosen;
  std::string error;
  ASSERT_TRUE(chosen.ApplyPreset(r.preset, &error)) << error;
  EXPECT_EQ(chosen.framediff.threshold, r.points[r.best].values[0]);
  EXPECT_EQ(chosen.framediff.close, r.points[r.best].values[1]);
}

// srp-phat, the audio-only baseline: its boxes come from the recordings
// and each scene's scene.json, and they score (the synthetic array hears
// where the vehicles are); `tune` runs it through the same job.
TEST(BaselineJob, SrpPhatBoxesTheVehiclesFromTheAudio) {
  testing::ScratchDir out;
  BaselineJobOptions b;
  b.source.dataset = Dataset();
  b.baseline.kind = baselines::BaselineKind::kSrpPhat;
  b.out = (out.path() / "srp.json").string();
  const BaselineJobResult r = RunBaselineJob(b);
  EXPECT_TRUE(r.skipped.empty());  // no frame before is needed
  EXPECT_GT(r.boxes, 0u);
  const double ap = ApAt01(b.out, Dataset() + "/test");
  std::printf("srp-phat AP@0.1 on the shared synthetic dataset: %.4f (%zu images, %zu boxes)\n", ap, r.run.keys.size(),
              r.boxes);
  EXPECT_GT(ap, 0.0);
  // Without a dataset there is no audio.
  BaselineJobOptions frames = b;
  frames.source.dataset.clear();
  frames.source.frames = Dataset() + "/test";
  std::string error;
  EXPECT_FALSE(frames.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("srp-phat reads the audio of a dataset"));
  TuneJobOptions t;
  t.source.dataset = Dataset();
  t.baseline.kind = baselines::BaselineKind::kSrpPhat;
  t.axes = {{"threshold", 0.1, 0.2, 0.1}};
  t.tune_on = "full";
  const TuneJobResult tuned = RunTuneJob(t);
  ASSERT_EQ(tuned.points.size(), 2u);
  EXPECT_DOUBLE_EQ(tuned.points[0].ap, ap);  // the default threshold is 0.1
}

// A tables job over the CDnet highway clip (real footage) with the rows
// `rows_json` of baselines run on its frames, no curves, 10 resamples.
TablesJobOptions CdnetTables(const testing::ScratchDir& dir, const std::string& rows_json) {
  const std::string data = testing::DataPath("realdata/cdnet_highway_300");
  TablesJobOptions t;
  t.manifest = dir.Write("m.json", R"({"ground_truth": ")" + data + R"(/gt_coco.json", "rows": )" + rows_json +
                                       R"(, "frames": {"frames": ")" + data + R"(/frames"}})");
  t.out = (dir.path() / "tables").string();
  t.curves = false;
  t.table.bootstrap.resamples = 10;
  return t;
}

// A manifest's baseline rows run the baseline on its frames with the row's
// preset: the table's figure equals the baseline job's output scored alone.
TEST(TablesJob, BaselineRowsRunWithTheirPresets) {
  const std::string data = testing::DataPath("realdata/cdnet_highway_300");
  testing::ScratchDir dir;
  dir.Write("fd.json", R"({"avdet_preset": 1, "baseline": "framediff", "parameters": {"threshold": 35, "close": 15}})");
  TablesJobOptions t = CdnetTables(dir, R"([{"name": "framediff", "group": "baseline", "baseline": "framediff"},
               {"name": "framediff tuned", "group": "baseline", "baseline": "framediff", "preset": "fd.json"}])");
  t.table.evaluation.iou_thresholds = {0.1};
  const PaperTable table = RunTablesJob(t);
  ASSERT_EQ(table.rows.size(), 2u);
  std::vector<double> expected;
  for (const bool tuned : {false, true}) {
    BaselineJobOptions b;
    b.source.frames = data + "/frames";
    b.baseline.kind = baselines::BaselineKind::kFrameDiff;
    if (tuned) {
      ASSERT_TRUE(b.baseline.Set("threshold", 35, nullptr));
      ASSERT_TRUE(b.baseline.Set("close", 15, nullptr));
    }
    b.out = (dir.path() / (tuned ? "tuned.json" : "default.json")).string();
    RunBaselineJob(b);
    expected.push_back(ApAt01(b.out, data + "/gt_coco.json"));
  }
  for (size_t r = 0; r < 2; ++r) {
    const ApResult& ap = table.rows[r].evaluation.at("full").splits[0].ap[0];
    EXPECT_DOUBLE_EQ(ap.ap.value_or(-1), expected[r]) << table.rows[r].name;
  }
  EXPECT_NE(expected[0], expected[1]);  // the preset changed the run
  EXPECT_TRUE(fs::exists(fs::path(t.out) / "framediff_tuned.baseline.json"));
  // A baseline that does not exist is named with the row.
  const std::string bad = dir.Write("bad.json", R"({"ground_truth": ")" + data + R"(/gt_coco.json",
      "rows": [{"name": "x", "baseline": "mystery"}], "frames": {"frames": ")" + data + R"(/frames"}})");
  t.manifest = bad;
  t.out = (dir.path() / "bad").string();
  try {
    RunTablesJob(t);
    ADD_FAILURE() << "an unknown baseline went through";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rows[0].baseline"));
  }
  EXPECT_FALSE(fs::exists(t.out));
}

// With errors, every row's breakdown per split (errors.json, errors.md), the
// figures of `avdet score --errors` on the row's own predictions; real
// footage (CDnet highway) through framediff.
TEST(TablesJob, ErrorsBreakEveryRowDownAsScoreDoes) {
  const std::string data = testing::DataPath("realdata/cdnet_highway_300");
  testing::ScratchDir dir;
  TablesJobOptions t = CdnetTables(dir, R"([{"name": "framediff", "group": "baseline", "baseline": "framediff"}])");
  t.errors = true;
  RunTablesJob(t);
  std::ifstream in(fs::path(t.out) / "errors.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& e = j["rows"]["framediff"]["full"];
  ScoreOptions so;
  so.gt_path = data + "/gt_coco.json";
  so.pred_path = (fs::path(t.out) / "framediff.baseline.json").string();
  so.errors = true;
  so.drop_unknown = true;
  const ScoreResult run = RunScore(so);
  ASSERT_EQ(run.errors.size(), 1u);
  EXPECT_DOUBLE_EQ(e["ap"].get<double>(), run.errors[0].mean.ap);
  EXPECT_DOUBLE_EQ(e["dAP"]["missed"].get<double>(), run.errors[0].mean.dap[5]);
  EXPECT_EQ(e["foreground_iou"].get<double>(), 0.1);
  EXPECT_EQ(e["background_iou"].get<double>(), 0.05);
  EXPECT_GT(e["counts"]["false_positives"].get<int>() + e["counts"]["missed"].get<int>(), 0);
  std::ifstream md(fs::path(t.out) / "errors.md");
  std::stringstream text;
  text << md.rdbuf();
  char row[64];
  std::snprintf(row, sizeof row, "| framediff | full  | %.4f |", run.errors[0].mean.ap);
  EXPECT_THAT(text.str(), HasSubstr(row));
  // Static vehicles without the breakdown are refused.
  t.errors = false;
  t.static_path = so.gt_path;
  std::string error;
  EXPECT_FALSE(t.IsValid(&error));
}

// Names that differ only in what a file name drops (a space and '_', two
// Greek letters, case) get distinct stems, the same whatever the order;
// a name alone keeps its plain stem; equal names are refused with both.
TEST(TablesJob, NameFileStemsAreDistinctWhateverTheNames) {
  const auto at = [](size_t i) { return "rows[" + std::to_string(i) + "].name"; };
  const std::vector<std::string> heat = NameFileStems({"Heat A", "Heat_A"}, "m.json", at);
  ASSERT_EQ(heat.size(), 2u);
  EXPECT_NE(heat[0], heat[1]);
  EXPECT_THAT(heat[0], ::testing::StartsWith("Heat_A-"));
  EXPECT_EQ(heat[0].size(), std::string("Heat_A-").size() + 8);
  EXPECT_EQ(NameFileStems({"Heat_A", "Heat A"}, "m.json", at), (std::vector<std::string>{heat[1], heat[0]}));
  const std::vector<std::string> greek = NameFileStems({"\u03b1-Net", "\u03b2-Net", "Heat"}, "m.json", at);
  EXPECT_NE(greek[0], greek[1]);
  EXPECT_EQ(greek[2], "Heat");
  const std::vector<std::string> cased = NameFileStems({"Heat", "heat"}, "m.json", at);
  EXPECT_NE(cased[0].substr(0, 4), cased[1].substr(0, 4));
  EXPECT_NE(cased[0], "Heat");  // they differ only in case: suffixed
  EXPECT_EQ(NameFileStems({"Heat A"}, "m.json", at)[0], "Heat_A");
  const std::vector<std::string> odd = NameFileStems({"", "../up", std::string(300, 'x')}, "m.json", at);
  EXPECT_THAT(odd[0], ::testing::StartsWith("-"));
  EXPECT_EQ(odd[1], "___up");
  EXPECT_EQ(odd[2], std::string(kMaxNameStemBytes, 'x'));
  try {
    NameFileStems({"a", "same", "same"}, "m.json", at);
    ADD_FAILURE() << "two equal names went through";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.json: rows[2].name:"));
    EXPECT_THAT(e.what(), HasSubstr("rows[1].name"));
  }
}

TEST(TuneJob, OptionsAreCheckedBeforeAnythingRuns) {
  TuneJobOptions t;
  t.source.dataset = Dataset();
  std::string error;
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("at least one --param"));
  t.axes = {{"threshold", 20, 30, 1e-300}};
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("more than 200 values"));
  t.axes = {{"blur", 3, 4, 0.5}};  // 3.5 is not an integer
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("blur: expected an integer"));
  t.axes = {{"nope", 1, 2, 1}};
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("no parameter \"nope\""));
  t.axes = {{"threshold", 30, 20, 1}};
  EXPECT_FALSE(t.IsValid(&error));
  t.axes = {{"threshold", 20, 30, 5}};
  EXPECT_TRUE(t.IsValid(&error)) << error;
  EXPECT_EQ(t.axes[0].Values(), (std::vector<double>{20, 25, 30}));
  t.source.dataset.clear();
  t.source.frames = Dataset();
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("needs --gt"));
}

TEST(HeuristicJob, ResultAndFilesAgree) {
  testing::ScratchDir out;
  HeuristicJobOptions h;
  h.input.dataset = Dataset() + "/train";
  h.out = (out.path() / "h").string();
  const HeuristicJobResult r = RunHeuristicJob(h);
  ASSERT_EQ(r.recordings.size(), 2u);
  std::vector<HeuristicPrecision> parts;
  for (const RecordingHeuristic& rec : r.recordings) {
    ASSERT_TRUE(rec.precision.has_value());
    parts.push_back(*rec.precision);
    EXPECT_TRUE(fs::exists(fs::path(h.out) / (rec.name + ".heuristic.csv")));
  }
  ASSERT_TRUE(r.overall.has_value());
  const HeuristicPrecision all = Combine(parts);
  EXPECT_EQ(r.overall->positive_correct, all.positive_correct);
  EXPECT_EQ(r.overall->negative_total, all.negative_total);
  std::ifstream in(fs::path(h.out) / "heuristic.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["overall"]["positive"].get<double>(), *r.overall->positive);
  EXPECT_EQ(j["recordings"][1]["num_negative"].get<int>(), r.recordings[1].classification.num_negative);
}

TEST(SnrSweepJob, PredictionsAtAnSnrTheSweepLacksAreRefusedBeforeWriting) {
  testing::ScratchDir out;
  SnrSweepJobOptions s;
  s.input.dataset = Dataset() + "/train";
  s.sweep.snr_db = {20.0, std::nullopt};
  s.sweep.seeds = 1;
  s.gt = Dataset() + "/test";
  s.predictions = {{30.0, "p.json"}};
  s.out = (out.path() / "snr").string();
  EXPECT_THROW(
      {
        try {
          RunSnrSweepJob(s);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("the sweep has no SNR"));
          throw;
        }
      },
      std::invalid_argument);
  EXPECT_FALSE(fs::exists(s.out));
  // Without predictions: one point per SNR, the AP column empty.
  s.predictions.clear();
  const SnrSweepJobResult r = RunSnrSweepJob(s);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(r.points[0].per_seed.size(), 1u);
  EXPECT_FALSE(r.ap[0].has_value());
  EXPECT_TRUE(fs::exists(fs::path(s.out) / "snr_sweep.csv"));
}

}  // namespace
}  // namespace avdet

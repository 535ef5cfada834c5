// avdet reproduce and avdet tables through the real program.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::RunAvdet;

// The whole job, with the reference models (where they are built) trained
// for an epoch or two: every row of both tables and Fig. 4's AP@0.1 points.
TEST(ReproduceCommand, WritesTheWholeMainJobIntoOneFolder) {
  testing::ScratchDir dir;
  const std::string out = (dir.path() / "r").string();
  std::string text;
  ASSERT_EQ(RunAvdet("reproduce --out '" + out +
                         "' --scenes 3 --dynamic 1 --resamples 100 --teacher-epochs 2 --oracle-epochs 1 --student-epochs 2 "
                         "--image-student-epochs 1",
                     &text),
            0)
      << text;
  for (const char* f : {"index.md", "table1/table.md", "table1/table.tex", "table1/table.json", "table1/pr_full_iou0.1.png",
                        "table2/table.md", "table2/table.tex", "table2/table.json",
                        "heuristic/heuristic.json", "snr/snr_curve.png", "snr/snr_curve.tex", "snr/snr_sweep.json",
                        "predictions/framediff.json", "predictions/framediff+camera-motion.json", "predictions/bgsub.json", "predictions/bgsub+camera-motion.json",
                        "dataset/contact_sheet.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  EXPECT_THAT(text, HasSubstr("Frame Differencing"));
  EXPECT_THAT(text, HasSubstr("volume heuristic precision"));
  const auto read = [&](const char* file) {
    std::ifstream in(fs::path(out) / file);
    return nlohmann::json::parse(in);
  };
  const auto t1 = read("table1/table.json");
  // The paper's 4 baselines as it ran them (frames as they are), the
  // detector; framediff, flow, detector+flow and background subtraction
  // with their defaults (camera motion auto) beside them; 5 AV-Det rows.
  ASSERT_EQ(t1["rows"].size(), 14u);
  EXPECT_EQ(t1["rows"][0]["splits"]["full"]["AP@0.1"]["published"].get<double>(), 0.3921);
  EXPECT_EQ(t1["rows"][1]["name"], "Frame Differencing + camera motion");
  EXPECT_EQ(t1["rows"][1]["published_row"], "");
  EXPECT_EQ(t1["rows"][6]["name"], "Pre-trained Detector + Flow + camera motion");
  const auto t2 = read("table2/table.json");
  // 4 spectrogram students, 2 controls, 3 GCC-PHAT students and 1 control, RGB, SRP-PHAT (audio only).
  ASSERT_EQ(t2["rows"].size(), 12u);
  EXPECT_EQ(t2["rows"][4]["name"], "Student 6-channel (constant input)");
  EXPECT_EQ(t2["rows"][4]["published_row"], "");  // beyond the paper: no published figure
  EXPECT_EQ(t2["rows"][5]["name"], "Student 6-channel (other recording's audio)");
  EXPECT_EQ(t2["rows"][8]["name"], "Student 6-channel (GCC-PHAT)");
  EXPECT_EQ(t2["rows"][8]["published_row"], "");
  EXPECT_EQ(t2["rows"][9]["name"], "Student 6-channel (GCC-PHAT, other recording's audio)");
  EXPECT_EQ(t2["rows"][10]["published_row"], "Student RGB Image");
  EXPECT_EQ(t2["rows"][11]["name"], "SRP-PHAT (audio only)");
  EXPECT_TRUE(t2["rows"][11]["provided"].get<bool>());
  EXPECT_TRUE(fs::exists(fs::path(out) / "predictions" / "srp-phat.json"));
  // Every Table I row's error breakdown, the parked vehicles as static ones: the
  // pre-trained detector's false positives on them show as the static type.
  const auto errors = read("table1/errors.json");
  ASSERT_EQ(errors["rows"].size(), t1["rows"].size() - (AVDET_WITH_MODELS ? 0 : 5));
  EXPECT_TRUE(errors["static_vehicles"].is_string());
  const auto& detector = errors["rows"]["Pre-trained Detector"]["full"];
  EXPECT_TRUE(detector["dAP"].contains("static"));
  const auto sweep = read("snr/snr_sweep.json");
  std::string index = testing::ReadFileBytes((fs::path(out) / "index.md").string());
  EXPECT_THAT(index, HasSubstr("the error breakdown"));
  if (AVDET_WITH_MODELS) {
    for (size_t r = 9; r < 14; ++r) EXPECT_TRUE(t1["rows"][r]["provided"].get<bool>()) << t1["rows"][r]["name"];
    for (size_t r = 0; r < 11; ++r) EXPECT_TRUE(t2["rows"][r]["provided"].get<bool>()) << t2["rows"][r]["name"];
    EXPECT_TRUE(fs::exists(fs::path(out) / "models" / "teacher-6ch.pt"));
    EXPECT_TRUE(fs::exists(fs::path(out) / "models" / "heatmaps" / "teacher-6ch-oracle"));
    EXPECT_THAT(index, HasSubstr("## The reference models"));
    EXPECT_THAT(index, HasSubstr("student-rgb.pt"));
    // Fig. 5 and the report page of the 6-channel teacher.
    for (const char* f : {"figures/teacher-6ch.png", "figures/teacher-6ch.svg", "figures/teacher-6ch-worst.png", "index.html"}) {
      EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
    }
    EXPECT_THAT(index, HasSubstr("figures/teacher-6ch.png"));
    EXPECT_THAT(testing::ReadFileBytes((fs::path(out) / "index.html").string()), HasSubstr("Why: the error breakdown"));
    int with_ap = 0;  // 0, 40, 80 dB and clean
    for (const auto& p : sweep["points"]) with_ap += p["ap_at_0.1"].is_number();
    EXPECT_EQ(with_ap, 4);
  } else {
    EXPECT_THAT(text, HasSubstr("not provided"));
    EXPECT_THAT(index, HasSubstr("not built here"));
  }
  // Every .tex the job wrote compiles as a paper includes it, and both
  // tables fit a two-column table* (where pdflatex is installed).
  std::string latex;
  const int rc = testing::RunCommand(
      testing::Quote(std::string(AVDET_SOURCE_DIR) + "/scripts/check-latex.sh") + " " + testing::Quote(out), &latex);
  if (rc == 77) GTEST_SKIP() << latex;
  EXPECT_EQ(rc, 0) << latex;
  EXPECT_THAT(latex, HasSubstr("table1/table.tex compiles"));
  EXPECT_THAT(latex, HasSubstr("table2/table.tex compiles"));
  EXPECT_THAT(latex, HasSubstr("snr/snr_curve.tex compiles"));
}

// --seeds 2 with --quick: the 6-channel teacher and students (spectrograms,
// GCC-PHAT) trained with seeds 1 and 2, each reported with the spread over
// both; the others' rows stay single (not provided).
TEST(ReproduceCommand, SeedsReportEveryModelRowOverItsSeeds) {
  if (!AVDET_WITH_MODELS) GTEST_SKIP() << "the reference models are not built here";
  testing::ScratchDir dir;
  const std::string out = (dir.path() / "r").string();
  std::string text;
  ASSERT_EQ(RunAvdet("reproduce --quick --seeds 2 --out '" + out +
                         "' --scenes 3 --dynamic 1 --resamples 20 --teacher-epochs 1 --quick-student-epochs 1",
                     &text),
            0)
      << text;
  const auto read = [&](const char* file) {
    std::ifstream in(fs::path(out) / file);
    return nlohmann::json::parse(in);
  };
  const std::vector<std::string> seeded = {"AV-Det 6-channel", "Student 6-channel", "Student 6-channel (GCC-PHAT)"};
  for (const auto& [table, row] : {std::pair<const char*, const char*>{"table1/table.json", "AV-Det 6-channel"},
                                   {"table2/table.json", "Student 6-channel"},
                                   {"table2/table.json", "Student 6-channel (GCC-PHAT)"}}) {
    bool found = false;
    const nlohmann::json t = read(table);  // held: a temporary in the loop's range would not live through it
    for (const auto& r : t["rows"]) {
      if (r["name"] != row && std::find(seeded.begin(), seeded.end(), r["name"].get<std::string>()) != seeded.end()) {
        continue;  // the other seeded row of the table, checked in its own pass
      }
      if (r["name"] == row) {
        found = true;
        for (const auto& [split, cells] : r["splits"].items()) {
          for (const auto& [metric, cell] : cells.items()) {
            ASSERT_TRUE(cell.contains("seeds")) << row << " " << split << " " << metric;
            EXPECT_EQ(cell["seeds"]["seeds"], nlohmann::json({1, 2}));
            EXPECT_EQ(cell["seeds"]["values"].size(), 2u);
            for (const char* k : {"n", "mean", "sd", "min", "max"}) EXPECT_TRUE(cell["seeds"].contains(k)) << k;
          }
        }
      } else {
        for (const auto& [split, cells] : r["splits"].items()) {
          for (const auto& [metric, cell] : cells.items()) EXPECT_FALSE(cell.contains("seeds")) << r["name"];
        }
      }
    }
    EXPECT_TRUE(found) << row;
  }
  for (const char* f : {"teacher-6ch.pt", "teacher-6ch-seed2.pt", "student-6ch-seed2.results.json",
                        "heatmaps/teacher-6ch-seed2"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / "models" / f)) << f;
  }
  const std::string index = testing::ReadFileBytes((fs::path(out) / "index.md").string());
  EXPECT_THAT(index, HasSubstr("each row with seeds 1, 2"));
  EXPECT_THAT(index, HasSubstr("2 seeds)"));
}

TEST(TablesCommand, BadManifestFailsWithItsName) {
  testing::ScratchDir dir;
  std::string text;
  const std::string m = dir.Write("m.json", R"({"ground_truth": "nowhere.json", "rows": [{"name": "x", "predictions": "p.json"}]})");
  EXPECT_NE(RunAvdet("tables --manifest '" + m + "' --out '" + dir.path().string() + "/t'", &text), 0);
  EXPECT_THAT(text, HasSubstr("nowhere.json"));
}

}  // namespace
}  // namespace avdet

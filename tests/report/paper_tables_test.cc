// The paper's tables on small manifests, with their bootstrap intervals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <regex>

#include "avdet/core/error.h"

#include "avdet/metrics/average_precision.h"
#include "avdet/metrics/bootstrap.h"
#include "avdet/report/paper_tables.h"
#include "test_util.h"

namespace avdet {
namespace {

using nlohmann::json;

// A COCO ground truth of `n` identical images (each one box at 100,100 40x20).
std::string IdenticalImages(const testing::ScratchDir& dir, int n) {
  json images = json::array(), annotations = json::array();
  for (int i = 1; i <= n; ++i) {
    images.push_back({{"id", i}, {"file_name", "scene/img_" + std::to_string(i) + ".jpg"}, {"width", 1200}, {"height", 400}});
    annotations.push_back({{"id", i}, {"image_id", i}, {"category_id", 1}, {"bbox", {100, 100, 40, 20}}, {"iscrowd", 0}});
  }
  return dir.Write("gt.json", json{{"images", images}, {"annotations", annotations},
                                   {"categories", json::array({{{"id", 1}, {"name", "vehicle"}}})}}.dump());
}

// The same predictions on every image: a hit (IoU 0.6) and a miss.
std::string SamePredictions(const testing::ScratchDir& dir, const std::string& name, int n, double dx) {
  json p = json::array();
  for (int i = 1; i <= n; ++i) {
    p.push_back({{"image_id", i}, {"category_id", 1}, {"bbox", {100 + dx, 100, 40, 20}}, {"score", 0.9}});
    p.push_back({{"image_id", i}, {"category_id", 1}, {"bbox", {600, 300, 40, 20}}, {"score", 0.8}});
  }
  return dir.Write(name, p.dump());
}

TEST(PaperTables, IdenticalImagesGiveAZeroWidthIntervalAndFormatsAgree) {
  testing::ScratchDir dir;
  const int n = 12;
  IdenticalImages(dir, n);
  SamePredictions(dir, "good.json", n, 5);   // IoU (35*20)/(45*20) = 0.78: a hit
  SamePredictions(dir, "poor.json", n, 30);  // IoU 10/70 = 0.14: a hit only at 0.1
  dir.Write("manifest.json", R"({"ground_truth": "gt.json", "table": "teacher",
      "rows": [{"name": "Frame Differencing", "group": "baseline", "published": "Frame Differencing", "predictions": "poor.json"},
               {"name": "AV-Det 6-channel", "group": "self-supervised", "published": "AV-Det 6-channel", "predictions": "good.json"},
               {"name": "AV-Det 1-channel", "group": "self-supervised"}]})");
  const Manifest manifest = ReadManifest((dir.path() / "manifest.json").string());
  TableOptions options;
  options.bootstrap.resamples = 200;
  options.compare_published = true;  // the compiled-in figures
  options.pairs = {{"AV-Det 6-channel", "Frame Differencing"}};
  const PaperTable table = BuildPaperTable(manifest, options);
  ASSERT_EQ(table.rows.size(), 3u);
  const Cell& good = table.rows[1].cells.at("full/AP@0.3");
  ASSERT_TRUE(good.value && good.interval);
  // Every image is the same: every resample gives the same AP.
  EXPECT_EQ(good.interval->low, good.interval->high);
  EXPECT_EQ(good.interval->low, *good.value);
  // Pooled over the images, every hit (0.9) ranks above every miss (0.8):
  // full recall at precision 1, AP 1 (up to pycocotools' epsilon).
  EXPECT_NEAR(*good.value, 1.0, 1e-9);
  EXPECT_NEAR(*table.rows[0].cells.at("full/AP@0.1").value, 1.0, 1e-9);
  EXPECT_EQ(*table.rows[0].cells.at("full/AP@0.3").value, 0.0);
  EXPECT_EQ(*good.published, 0.5575);  // Table I, AV-Det 6-channel, Full, AP@0.3
  EXPECT_FALSE(table.rows[2].provided);
  // The paired bootstrap: the good row wins at 0.3 every time, ties at 0.1.
  bool checked = false;
  for (const auto& c : table.comparisons) {
    if (c.metric == "AP@0.3") {
      EXPECT_EQ(c.a_better, 1.0);
      checked = true;
    }
    if (c.metric == "AP@0.1") {
      EXPECT_EQ(c.a_better, 0.5);
    }
  }
  EXPECT_TRUE(checked);
  // The Markdown shows the numbers the JSON holds.
  const std::string md = RenderPaperTableMarkdown(table);
  const json j = PaperTableJson(table);
  for (const auto& row : j["rows"]) {
    if (!row["provided"].get<bool>()) {
      EXPECT_NE(md.find(row["name"].get<std::string>() + " | not provided"), std::string::npos);
      continue;
    }
    for (const auto& [metric, cell] : row["splits"]["full"].items()) {
      char text[32];
      std::snprintf(text, sizeof(text), metric == "CD" ? "%.2f" : "%.4f", cell["value"].get<double>());
      EXPECT_NE(md.find(text), std::string::npos) << metric << " " << text;
    }
  }
  // LaTeX: a booktabs tabular with one row per manifest row, the best bold,
  // balanced braces.
  const std::string tex = RenderPaperTableLatex(table);
  EXPECT_NE(tex.find("\\begin{tabular}{@{}>{\\raggedright\\arraybackslash}p{3.2cm}cccc@{}}"), std::string::npos);
  EXPECT_NE(tex.find("\\toprule"), std::string::npos);
  EXPECT_NE(tex.find("\\bottomrule"), std::string::npos);
  EXPECT_NE(tex.find("\\mathbf{"), std::string::npos);
  EXPECT_EQ(std::count(tex.begin(), tex.end(), '{'), std::count(tex.begin(), tex.end(), '}'));
  const std::regex row_end("\\\\\\\\(\\[2pt\\])?\\n");
  const auto count = [&](const std::string& text, const std::regex& re) {
    return std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator());
  };
  EXPECT_EQ(count(tex, row_end), 2 + 3);  // two header rows, three body rows
  // Every resample alike: no interval is printed as if it were one.
  const std::regex interval("\\{\\\\scriptsize\\[");
  EXPECT_EQ(count(tex, interval), 0);
  EXPECT_NE(md.find("1.0000** [no spread]"), std::string::npos) << md;
  EXPECT_EQ(md.find("[1.0000, 1.0000]"), std::string::npos) << md;
  const std::string csv = RenderPaperTableCsv(table);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 4);
}

// Predictions that hit on every other image: intervals of some width, below
// each value by default (stacked in the cell), beside it, or none; a CD of
// fewer than kFewCdImages images names its count.
TEST(PaperTables, IntervalsWithSpreadAndCdOfFewImages) {
  testing::ScratchDir dir;
  const int n = 12;
  IdenticalImages(dir, n);
  json p = json::array();
  for (int i = 1; i <= n; ++i) {
    const bool hit = i % 2 == 1;
    p.push_back({{"image_id", i}, {"category_id", 1}, {"bbox", {hit ? 105 : 600, 100, 40, 20}}, {"score", hit ? 0.9 : 0.4}});
  }
  dir.Write("half.json", p.dump());
  json few = json::array();  // CD-scored (>= 0.5) on three images only
  for (int i = 1; i <= 3; ++i) few.push_back({{"image_id", i}, {"category_id", 1}, {"bbox", {110, 100, 40, 20}}, {"score", 0.9}});
  dir.Write("few.json", few.dump());
  dir.Write("manifest.json", R"({"ground_truth": "gt.json", "table": "teacher",
      "rows": [{"name": "Frame Differencing", "group": "baseline", "predictions": "half.json"},
               {"name": "AV-Det 6-channel", "group": "self-supervised", "predictions": "few.json"}]})");
  TableOptions options;
  options.bootstrap.resamples = 200;
  const PaperTable table = BuildPaperTable(ReadManifest((dir.path() / "manifest.json").string()), options);
  const Cell& ap = table.rows[0].cells.at("full/AP@0.1");
  ASSERT_TRUE(ap.interval);
  EXPECT_LT(ap.interval->low, ap.interval->high);
  const Cell& cd = table.rows[1].cells.at("full/CD");
  ASSERT_TRUE(cd.value && cd.images);
  EXPECT_EQ(*cd.images, 3);
  EXPECT_EQ(*table.rows[0].cells.at("full/CD").images, 6);
  const std::string md = RenderPaperTableMarkdown(table);
  EXPECT_NE(md.find("(3 images)"), std::string::npos) << md;
  EXPECT_NE(md.find("(6 images)"), std::string::npos) << md;
  EXPECT_EQ(PaperTableJson(table)["rows"][1]["splits"]["full"]["CD"]["images"], 3);
  const auto count = [&](const std::string& text, const std::regex& re) {
    return std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator());
  };
  const std::regex row_end("\\\\\\\\(\\[2pt\\])?\\n");
  const std::regex interval("\\{\\\\scriptsize\\[");
  const std::string tex = RenderPaperTableLatex(table);
  EXPECT_NE(tex.find("{\\scriptsize(3 images)}"), std::string::npos) << tex;
  EXPECT_EQ(std::count(tex.begin(), tex.end(), '{'), std::count(tex.begin(), tex.end(), '}'));
  EXPECT_GT(count(tex, interval), 0);
  EXPECT_EQ(count(tex, std::regex("\\\\begin\\{tabular\\}\\[t\\]")),
            count(tex, std::regex("\\{\\\\scriptsize[\\[(]")) - count(tex, std::regex("\\]\\}\\{\\\\scriptsize\\(")));
  const std::string beside = RenderPaperTableLatex(table, IntervalPlacement::kBeside);
  EXPECT_EQ(count(beside, interval), count(tex, interval));
  EXPECT_EQ(count(beside, std::regex("\\\\begin\\{tabular\\}\\[t\\]")), 0);
  EXPECT_EQ(count(beside, row_end), 2 + 2);
  const std::string none = RenderPaperTableLatex(table, IntervalPlacement::kNone);
  EXPECT_EQ(count(none, interval), 0);
  EXPECT_EQ(count(none, row_end), 2 + 2);
}

// A row name holding quotes and commas stays one CSV field (RFC 4180).
TEST(PaperTables, CsvQuotesNamesAsRfc4180Does) {
  testing::ScratchDir dir;
  IdenticalImages(dir, 3);
  SamePredictions(dir, "p.json", 3, 5);
  dir.Write("manifest.json", R"({"ground_truth": "gt.json", "table": "teacher",
      "rows": [{"name": "Mine, \"tuned\"", "group": "baseline", "predictions": "p.json"}]})");
  TableOptions options;
  options.bootstrap.resamples = 10;
  const PaperTable table = BuildPaperTable(ReadManifest((dir.path() / "manifest.json").string()), options);
  const std::string csv = RenderPaperTableCsv(table);
  EXPECT_NE(csv.find("\n\"Mine, \"\"tuned\"\"\",baseline,full,AP@0.1,"), std::string::npos) << csv;
}

// A row trained with several seeds: the mean, standard deviation (n - 1),
// minimum and maximum over them in every format, the bootstrap interval of
// the seeds' mean; a row without seeds is what it was.
TEST(PaperTables, SeedsGiveMeanSdMinAndMaxOfEveryModelRow) {
  testing::ScratchDir dir;
  const int n = 12;
  IdenticalImages(dir, n);
  SamePredictions(dir, "good.json", n, 5);   // AP@0.3 1 (every hit above the miss)
  SamePredictions(dir, "poor.json", n, 30);  // IoU 0.14: AP@0.3 0
  json empty = json::array();
  dir.Write("none.json", empty.dump());
  dir.Write("manifest.json", R"({"ground_truth": "gt.json", "table": "teacher",
      "rows": [{"name": "AV-Det 6-channel", "predictions": "good.json", "seed": 1,
                "seeds": [{"seed": 2, "predictions": "poor.json"}, {"seed": 3, "predictions": "good.json"}]},
               {"name": "AV-Det 1-channel", "predictions": "good.json"},
               {"name": "AV-Det 2-channel", "predictions": "good.json", "seed": 4, "seeds": [{"seed": 9, "predictions": "none.json"}]}]})");
  TableOptions options;
  options.bootstrap.resamples = 100;
  const PaperTable table = BuildPaperTable(ReadManifest((dir.path() / "manifest.json").string()), options);
  const Cell& ap = table.rows[0].cells.at("full/AP@0.3");
  ASSERT_TRUE(ap.seeds && ap.value);
  EXPECT_EQ(ap.seeds->seeds, (std::vector<uint64_t>{1, 2, 3}));
  ASSERT_EQ(ap.seeds->values.size(), 3u);
  EXPECT_DOUBLE_EQ(*ap.seeds->values[0], 1.0);
  EXPECT_DOUBLE_EQ(*ap.seeds->values[1], 0.0);
  EXPECT_EQ(ap.seeds->n, 3);
  EXPECT_DOUBLE_EQ(ap.seeds->mean, 2.0 / 3);
  EXPECT_DOUBLE_EQ(*ap.value, 2.0 / 3);
  EXPECT_NEAR(ap.seeds->sd, std::sqrt((2 * (1.0 / 9) + 4.0 / 9) / 2), 1e-12);
  EXPECT_EQ(ap.seeds->min, 0.0);
  EXPECT_EQ(ap.seeds->max, 1.0);
  // Every resample gives each seed the same figure here: the mean's interval has no width.
  ASSERT_TRUE(ap.interval);
  EXPECT_DOUBLE_EQ(ap.interval->low, 2.0 / 3);
  EXPECT_DOUBLE_EQ(ap.interval->high, 2.0 / 3);
  // One seed only (no "seeds"): the single-seed cell, no spread.
  const Cell& single = table.rows[1].cells.at("full/AP@0.3");
  EXPECT_FALSE(single.seeds);
  EXPECT_DOUBLE_EQ(*single.value, 1.0);
  // A seed without predictions: CD n/a for it, left out of the statistics (AP 0 counts).
  const Cell& cd = table.rows[2].cells.at("full/CD");
  ASSERT_TRUE(cd.seeds);
  EXPECT_EQ(cd.seeds->n, 1);
  EXPECT_FALSE(cd.seeds->values[1]);
  EXPECT_EQ(table.rows[2].cells.at("full/AP@0.1").seeds->n, 2);
  EXPECT_DOUBLE_EQ(*table.rows[2].cells.at("full/AP@0.1").value, 0.5);

  const std::string md = RenderPaperTableMarkdown(table);
  EXPECT_NE(md.find("0.6667 ±0.5774 (0.0000 to 1.0000, 3 seeds)"), std::string::npos) << md;
  EXPECT_NE(md.find("5.00** (1 seed, 1 n/a) [no spread] |"), std::string::npos) << md;  // 12 images: no count
  EXPECT_NE(md.find("the mean over the seeds"), std::string::npos) << md;
  const json j = PaperTableJson(table);
  const json& s = j["rows"][0]["splits"]["full"]["AP@0.3"]["seeds"];
  EXPECT_EQ(s["seeds"], json({1, 2, 3}));
  EXPECT_EQ(s["n"], 3);
  EXPECT_DOUBLE_EQ(s["sd"].get<double>(), ap.seeds->sd);
  EXPECT_EQ(s["values"][1], 0.0);
  EXPECT_FALSE(j["rows"][1]["splits"]["full"]["AP@0.3"].contains("seeds"));
  const std::string csv = RenderPaperTableCsv(table);
  EXPECT_NE(csv.find("published,seeds,seed_sd,seed_min,seed_max\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\"AV-Det 6-channel\",self-supervised,full,AP@0.3,0.6667,0.6667,0.6667,,3,0.5774,0.0000,1.0000\n"),
            std::string::npos) << csv;
  const std::string tex = RenderPaperTableLatex(table);
  EXPECT_NE(tex.find("{\\scriptstyle\\pm 0.58}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("{\\scriptsize(0.00--1.00, 3 seeds)}"), std::string::npos) << tex;
  EXPECT_EQ(std::count(tex.begin(), tex.end(), '{'), std::count(tex.begin(), tex.end(), '}'));
}

// Without seeds in the manifest the table has no seed columns or note.
TEST(PaperTables, OneSeedGivesTheSingleSeedTable) {
  testing::ScratchDir dir;
  IdenticalImages(dir, 4);
  SamePredictions(dir, "p.json", 4, 5);
  dir.Write("manifest.json", R"({"ground_truth": "gt.json", "rows": [{"name": "AV-Det 6-channel", "predictions": "p.json"}]})");
  dir.Write("seeded.json", R"({"ground_truth": "gt.json", "rows": [{"name": "AV-Det 6-channel", "predictions": "p.json", "seed": 1}]})");
  TableOptions options;
  options.bootstrap.resamples = 20;
  const PaperTable plain = BuildPaperTable(ReadManifest((dir.path() / "manifest.json").string()), options);
  const PaperTable seeded = BuildPaperTable(ReadManifest((dir.path() / "seeded.json").string()), options);
  EXPECT_EQ(RenderPaperTableMarkdown(plain), RenderPaperTableMarkdown(seeded));
  EXPECT_EQ(RenderPaperTableCsv(plain), RenderPaperTableCsv(seeded));
  EXPECT_EQ(PaperTableJson(plain).dump(), PaperTableJson(seeded).dump());
  EXPECT_EQ(RenderPaperTableCsv(plain).find("seed"), std::string::npos);
}

}  // namespace
}  // namespace avdet

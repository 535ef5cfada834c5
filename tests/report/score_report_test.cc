// Score reports: the JSON layout, null-with-reason for undefined figures,
// threshold names, and the CSV, Markdown and table renderings. Expected
// figures come from the conformance cases' expected.json (pycocotools).
#include "avdet/report/score_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "test_util.h"

namespace avdet {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;


struct Scored {
  json expected;
  EvaluationResult result;
  ScoreInputs inputs;
};

// Defaults of the CLI: coco, maxDets 100, IoU 0.1/0.2/0.3, CD min score 0.5.
Scored Score(const std::string& name, const std::vector<Split>& splits,
             Protocol protocol = Protocol::kCoco) {
  const std::string dir = testing::DataPath("conformance/" + name);
  const GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt_coco.json");
  const PredictionSet preds = ReadCocoResults(dir + "/pred.json", gt);
  EvaluationOptions options;
  options.protocol = protocol;
  options.max_dets = 100;
  options.iou_thresholds = {0.1, 0.2, 0.3};
  options.center_distance.min_score = 0.5;
  Scored s;
  s.expected = testing::ReadJsonFile(dir + "/expected.json");
  s.result = Evaluate(preds, gt, splits, options);
  s.inputs = ScoreInputs{gt.path,        preds.path, "",
                         gt.NumImages(), gt.NumBoxes(), preds.num_read,
                         preds.num_dropped_unknown};
  return s;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

TEST(ThresholdNames, ShortestRoundTrip) {
  EXPECT_EQ(FormatThreshold(0.1), "0.1");
  EXPECT_EQ(FormatThreshold(0.25), "0.25");
  EXPECT_EQ(FormatThreshold(0.5), "0.5");
  EXPECT_EQ(FormatThreshold(0.3), "0.3");
  EXPECT_EQ(FormatThreshold(1.0), "1");
  EXPECT_EQ(ApKey(0.25), "AP@0.25");
  EXPECT_EQ(ApKey(0.1), "AP@0.1");
  EXPECT_EQ(ApKey(0.75), "AP@0.75");
}

TEST(ReportFormats, NamesRoundTrip) {
  for (ReportFormat f :
       {ReportFormat::kTable, ReportFormat::kJson, ReportFormat::kCsv, ReportFormat::kMarkdown}) {
    EXPECT_EQ(ReportFormatFromName(ReportFormatName(f)), f);
  }
  EXPECT_EQ(ReportFormatName(ReportFormat::kMarkdown), "markdown");
  EXPECT_FALSE(ReportFormatFromName("xml").has_value());
}

TEST(ScoreReportJson, LayoutAndFiguresOfCase01) {
  const Scored s = Score("case_01", {FullSplit()});
  const auto j = ScoreReportJson(s.result, s.inputs);
  ASSERT_TRUE(j.is_object());
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  ASSERT_GE(keys.size(), 4u);
  EXPECT_EQ(keys[0], "protocol");
  EXPECT_EQ(keys[1], "options");
  EXPECT_EQ(j["protocol"], "coco");

  const auto& options = j["options"];
  EXPECT_EQ(options["iou_thresholds"], json::parse("[0.1, 0.2, 0.3]"));
  EXPECT_EQ(options["max_dets"], 100);
  EXPECT_EQ(options["cd_min_score"], 0.5);

  EXPECT_EQ(j["inputs"]["images"], s.expected["n_images"]);
  EXPECT_EQ(j["inputs"]["gt_boxes"], s.expected["n_gt"]);
  EXPECT_EQ(j["inputs"]["predictions_read"], s.expected["n_pred"]);
  EXPECT_TRUE(j["inputs"]["splits"].is_null());

  ASSERT_TRUE(j["splits"].contains("full"));
  EXPECT_EQ(j["splits"].size(), 1u);
  const auto& full = j["splits"]["full"];
  std::vector<std::string> split_keys;
  for (auto it = full.begin(); it != full.end(); ++it) split_keys.push_back(it.key());
  ASSERT_GE(split_keys.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(split_keys.begin(), split_keys.begin() + 4),
            (std::vector<std::string>{"AP@0.1", "AP@0.2", "AP@0.3", "CD"}));
  for (const char* t : {"0.1", "0.2", "0.3"}) {
    SCOPED_TRACE(t);
    const double ap = s.expected["by_iou"][t]["coco"]["AP"].get<double>();
    ASSERT_TRUE(full["AP@" + std::string(t)].is_number());
    EXPECT_NEAR(full["AP@" + std::string(t)].get<double>(), ap, 1e-9);
    const auto& detail = full["details"]["ap"][t];
    EXPECT_NEAR(detail["AP"].get<double>(), ap, 1e-9);
    EXPECT_FALSE(detail.contains("reason"));
    EXPECT_EQ(detail["TP"], s.expected["by_iou"][t]["coco"]["TP"]);
    EXPECT_EQ(detail["FP"], s.expected["by_iou"][t]["coco"]["FP"]);
    EXPECT_EQ(detail["positives"], s.expected["n_gt"]);
  }
  const auto& cd = s.expected["cd"]["min_score_0.5"];
  ASSERT_TRUE(full["CD"].is_number());
  EXPECT_NEAR(full["CD"].get<double>(), cd["CD"].get<double>(), 1e-6);
  EXPECT_NEAR(full["details"]["cd"]["mean_over_pairs"].get<double>(),
              cd["mean_over_pairs"].get<double>(), 1e-6);
  EXPECT_EQ(full["details"]["cd"]["pairs"], cd["pairs"]);
  EXPECT_EQ(full["details"]["cd"]["images_with_both"], cd["images"]);
  EXPECT_EQ(full["images"], s.expected["n_images"]);
  EXPECT_EQ(full["scene_patterns"], json::parse(R"(["*"])"));

  // The rendered JSON is the same document.
  const json rendered = json::parse(RenderScoreReport(s.result, s.inputs, ReportFormat::kJson));
  EXPECT_EQ(rendered, json::parse(j.dump()));
}

TEST(ScoreReportJson, UndefinedFiguresAreNullWithAReason) {
  // case_19: ten images, no ground-truth box, eleven predictions.
  const Scored s = Score("case_19", {FullSplit()});
  ASSERT_EQ(s.expected["n_gt"], 0);
  const auto j = ScoreReportJson(s.result, s.inputs);
  const auto& full = j["splits"]["full"];
  for (const char* t : {"0.1", "0.2", "0.3"}) {
    SCOPED_TRACE(t);
    ASSERT_TRUE(s.expected["by_iou"][t]["coco"]["AP"].is_null());
    EXPECT_TRUE(full["AP@" + std::string(t)].is_null());
    const auto& detail = full["details"]["ap"][t];
    EXPECT_TRUE(detail["AP"].is_null());
    ASSERT_TRUE(detail.contains("reason"));
    ASSERT_TRUE(detail["reason"].is_string());
    EXPECT_FALSE(detail["reason"].get<std::string>().empty());
    EXPECT_TRUE(detail["max_recall"].is_null());
    EXPECT_EQ(detail["FP"], s.expected["by_iou"][t]["coco"]["FP"]);  // 11
  }
  ASSERT_TRUE(s.expected["cd"]["min_score_0.5"]["CD"].is_null());
  EXPECT_TRUE(full["CD"].is_null());
  ASSERT_TRUE(full["details"]["cd"]["reason"].is_string());
  EXPECT_FALSE(full["details"]["cd"]["reason"].get<std::string>().empty());
  // Never NaN: the rendered text parses back with nulls.
  const std::string text = RenderScoreReport(s.result, s.inputs, ReportFormat::kJson);
  EXPECT_THAT(text, ::testing::Not(HasSubstr("NaN")));
  EXPECT_TRUE(json::parse(text)["splits"]["full"]["AP@0.1"].is_null());
}

TEST(ScoreReportJson, SplitsInGivenOrder) {
  // case_01's keys ("000001"...) have no directory: scene "".
  const Scored s = Score("case_01", {Split{"dynamic", {"*handheld*"}}, FullSplit()});
  const auto j = ScoreReportJson(s.result, s.inputs);
  std::vector<std::string> names;
  for (auto it = j["splits"].begin(); it != j["splits"].end(); ++it) names.push_back(it.key());
  EXPECT_EQ(names, (std::vector<std::string>{"dynamic", "full"}));
  EXPECT_EQ(j["splits"]["dynamic"]["images"], 0);
  EXPECT_TRUE(j["splits"]["dynamic"]["AP@0.1"].is_null());
  EXPECT_EQ(j["splits"]["full"]["images"], 3);
}

TEST(ScoreReportJson, VocProtocolHasNoMaxDets) {
  const Scored s = Score("case_01", {FullSplit()}, Protocol::kVoc);
  const auto j = ScoreReportJson(s.result, s.inputs);
  EXPECT_EQ(j["protocol"], "voc");
  EXPECT_TRUE(j["options"]["max_dets"].is_null());
  EXPECT_NEAR(j["splits"]["full"]["AP@0.1"].get<double>(),
              s.expected["by_iou"]["0.1"]["voc"]["AP"].get<double>(), 1e-9);
}

TEST(ScoreReportCsv, HeaderAndOneRowPerSplit) {
  const Scored s = Score("case_01", {FullSplit(), Split{"dynamic", {"*handheld*"}}});
  const std::vector<std::string> lines =
      Lines(RenderScoreReport(s.result, s.inputs, ReportFormat::kCsv));
  ASSERT_EQ(lines.size(), 3u);  // header, full, dynamic
  EXPECT_THAT(lines[0], StartsWith("protocol,split,images,gt_boxes,predictions,AP@0.1,"));
  const std::vector<std::string> header = Fields(lines[0]);
  for (const std::string& line : lines) EXPECT_EQ(Fields(line).size(), header.size()) << line;

  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  const std::vector<std::string> full = Fields(lines[1]);
  ASSERT_EQ(full.size(), header.size());
  EXPECT_EQ(full[column("protocol")], "coco");
  EXPECT_EQ(full[column("split")], "full");
  EXPECT_EQ(full[column("images")], "3");
  EXPECT_EQ(full[column("gt_boxes")], "6");
  EXPECT_EQ(full[column("predictions")], "7");
  EXPECT_NEAR(std::stod(full[column("AP@0.3")]),
              s.expected["by_iou"]["0.3"]["coco"]["AP"].get<double>(), 1e-12);
  EXPECT_EQ(full[column("TP@0.3")], "4");
  EXPECT_EQ(full[column("FP@0.3")], "3");
  EXPECT_EQ(full[column("FN@0.3")], "2");  // 6 positives - 4 TP
  EXPECT_NEAR(std::stod(full[column("CD")]),
              s.expected["cd"]["min_score_0.5"]["CD"].get<double>(), 1e-9);
  const std::vector<std::string> dynamic = Fields(lines[2]);
  ASSERT_EQ(dynamic.size(), header.size());
  EXPECT_EQ(dynamic[column("split")], "dynamic");
  EXPECT_EQ(dynamic[column("images")], "0");
  EXPECT_EQ(dynamic[column("AP@0.1")], "");  // undefined: empty, not NaN
  EXPECT_EQ(dynamic[column("CD")], "");
}

TEST(ScoreReportMarkdown, PipeTableWithOneRowPerSplit) {
  const Scored s = Score("case_01", {FullSplit(), Split{"dynamic", {"*handheld*"}}});
  const std::string md = RenderScoreReport(s.result, s.inputs, ReportFormat::kMarkdown);
  EXPECT_THAT(md, HasSubstr("coco"));
  std::vector<std::string> rows;
  for (const std::string& line : Lines(md)) {
    if (!line.empty() && line[0] == '|') rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 4u);  // header, separator, full, dynamic
  for (const std::string& row : rows) EXPECT_EQ(row.back(), '|') << row;
  EXPECT_THAT(rows[0], HasSubstr("AP@0.1"));
  EXPECT_THAT(rows[0], HasSubstr("CD"));
  EXPECT_THAT(rows[1], HasSubstr("---"));
  EXPECT_THAT(rows[2], HasSubstr("full"));
  // 0.74917... and 16.89996... at 4 and 2 decimals.
  EXPECT_THAT(rows[2], HasSubstr("0.7492"));
  EXPECT_THAT(rows[2], HasSubstr("16.90"));
  EXPECT_THAT(rows[3], HasSubstr("dynamic"));
  // Every row has as many cells as the header.
  auto pipes = [](const std::string& r) { return std::count(r.begin(), r.end(), '|'); };
  for (const std::string& row : rows) EXPECT_EQ(pipes(row), pipes(rows[0])) << row;
}

TEST(ScoreReportTable, NamesProtocolAndFigures) {
  const Scored s = Score("case_01", {FullSplit()});
  const std::string table = RenderScoreReport(s.result, s.inputs, ReportFormat::kTable);
  EXPECT_THAT(table, HasSubstr("protocol coco"));
  EXPECT_THAT(table, HasSubstr("maxDets 100"));
  EXPECT_THAT(table, HasSubstr("0.5"));  // the CD score filter
  EXPECT_THAT(table, HasSubstr("AP@0.1"));
  EXPECT_THAT(table, HasSubstr("AP@0.3"));
  EXPECT_THAT(table, HasSubstr("0.7492"));
  EXPECT_THAT(table, HasSubstr("0.4983"));
  EXPECT_THAT(table, HasSubstr("16.90"));
  EXPECT_THAT(table, HasSubstr(s.inputs.gt_path));

  const Scored voc11 = Score("case_01", {FullSplit()}, Protocol::kVoc11);
  const std::string t11 = RenderScoreReport(voc11.result, voc11.inputs, ReportFormat::kTable);
  EXPECT_THAT(t11, HasSubstr("protocol voc11"));
  EXPECT_THAT(t11, ::testing::Not(HasSubstr("maxDets")));
  EXPECT_THAT(t11, HasSubstr("0.7424"));  // voc11 AP at 0.1: 0.74242...
}

TEST(ScoreReportTable, UndefinedFiguresAreExplained) {
  const Scored s = Score("case_19", {FullSplit()});
  const std::string table = RenderScoreReport(s.result, s.inputs, ReportFormat::kTable);
  EXPECT_THAT(table, HasSubstr("n/a"));
  EXPECT_THAT(table, HasSubstr("AP:"));
  EXPECT_THAT(table, HasSubstr("CD:"));
}

}  // namespace
}  // namespace avdet

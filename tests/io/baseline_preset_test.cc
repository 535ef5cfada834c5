// Baseline presets: written and read back, and every malformed one named.
#include "avdet/io/baseline_preset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;

TEST(BaselinePreset, RoundTrips) {
  BaselinePreset preset;
  preset.baseline = "framediff";
  preset.parameters = {{"threshold", 22.5}, {"close", 9}, {"mass", 1}};
  preset.tuned_text = {{"tune_on", "split \"static\""}};
  preset.tuned_numbers = {{"tune_AP@0.1", 0.75}, {"report_CD", std::nullopt}};
  const testing::ScratchDir dir;
  const std::string path = dir.Write("p.json", BaselinePresetJson(preset));
  const BaselinePreset read = ReadBaselinePreset(path);
  EXPECT_EQ(read.path, path);
  EXPECT_EQ(read.baseline, "framediff");
  EXPECT_EQ(read.parameters, preset.parameters);
  EXPECT_THAT(testing::ReadFileBytes(path), HasSubstr("\"report_CD\": null"));
}

TEST(BaselinePreset, MalformedOnesAreNamed) {
  const testing::ScratchDir dir;
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {"[1]", "p.json: expected a JSON object"},
      {R"({"baseline": "framediff", "parameters": {}})", "p.json: avdet_preset: expected 1"},
      {R"({"avdet_preset": 2, "baseline": "framediff", "parameters": {}})", "p.json: avdet_preset: expected 1"},
      {R"({"avdet_preset": 1, "parameters": {}})", "p.json: baseline: expected the baseline's name"},
      {R"({"avdet_preset": 1, "baseline": 3, "parameters": {}})", "p.json: baseline"},
      {R"({"avdet_preset": 1, "baseline": "flow", "parameters": [1]})", "p.json: parameters: expected an object"},
      {R"({"avdet_preset": 1, "baseline": "flow", "parameters": {"close": "9"}})",
       "p.json: parameters.close: expected a finite number"},
      {R"({"avdet_preset": 1, "baseline": "flow", "parameters": {"close": 9)", "p.json: line 1"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.Write("p.json", c.text);
    try {
      ReadBaselinePreset(path);
      ADD_FAILURE() << c.text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.text;
    }
  }
}

}  // namespace
}  // namespace avdet

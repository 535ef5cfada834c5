// bench/compare_benchmarks: the table CI prints after its short benchmark
// pass. A slowdown of some figures, and a slowdown of the whole pass, are
// both reported; a figure rechecked in a second pass counts at its fastest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::json;

// Google Benchmark JSON with one median aggregate per figure (milliseconds).
void WritePass(const testing::ScratchDir& dir, const std::string& sub, const std::map<std::string, double>& ms) {
  Json doc = {{"context", Json::object()}, {"benchmarks", Json::array()}};
  for (const auto& [name, value] : ms) {
    doc["benchmarks"].push_back({{"name", name + "_median"}, {"run_name", name}, {"run_type", "aggregate"},
                                 {"aggregate_name", "median"}, {"real_time", value}, {"time_unit", "ms"}});
    // The mean must not be taken for the median.
    doc["benchmarks"].push_back({{"name", name + "_mean"}, {"run_name", name}, {"run_type", "aggregate"},
                                 {"aggregate_name", "mean"}, {"real_time", value * 10}, {"time_unit", "ms"}});
  }
  std::filesystem::create_directories(dir.path() / sub);
  dir.Write(sub + "/demo_benchmark.json", doc.dump());
}

std::map<std::string, double> Figures(int n, double ms) {
  std::map<std::string, double> out;
  for (int i = 0; i < n; ++i) out["BM_Figure/n:" + std::to_string(i)] = ms;
  return out;
}

struct Comparison {
  int status;
  std::string output;
  Json report;
};

Comparison Compare(const testing::ScratchDir& dir, const std::string& currents) {
  Comparison c;
  const std::string out = (dir.path() / "comparison.json").string();
  c.status = testing::RunCommand(std::string(COMPARE_BENCHMARKS) + " --committed " + (dir.path() / "committed").string() +
                                     currents + " --threshold 1.5 --out " + out,
                                 &c.output);
  std::ifstream in(out);
  if (in) c.report = Json::parse(in);
  return c;
}

// One pass, `now`, against the committed figures.
Comparison CompareNow(const testing::ScratchDir& dir, const std::map<std::string, double>& committed,
                      const std::map<std::string, double>& now) {
  WritePass(dir, "committed", committed);
  WritePass(dir, "now", now);
  return Compare(dir, " --current " + (dir.path() / "now").string());
}

TEST(CompareBenchmarks, OneSlowFigureIsMarkedAndListed) {
  testing::ScratchDir dir;
  auto now = Figures(10, 1.05);
  now["BM_Figure/n:3"] = 3.0;
  const Comparison c = CompareNow(dir, Figures(10, 1.0), now);
  EXPECT_EQ(c.status, 0) << c.output;  // timing never fails the run
  EXPECT_THAT(c.output, HasSubstr("demo_benchmark/BM_Figure/n:3"));
  EXPECT_THAT(c.output, HasSubstr("<<< SLOWER"));
  EXPECT_THAT(c.output, HasSubstr("!!! 1 figure(s) slower than committed by more than 1.50x"));
  EXPECT_THAT(c.output, Not(HasSubstr("The whole pass ran")));
  ASSERT_EQ(c.report["slower"].size(), 1u);
  EXPECT_EQ(c.report["slower"][0], "demo_benchmark/BM_Figure/n:3");
  EXPECT_NEAR(c.report["pass_ratio"].get<double>(), 1.05, 1e-9);
}

TEST(CompareBenchmarks, ALoadedMachineIsReportedAsAWholeNotPerFigure) {
  testing::ScratchDir dir;
  auto now = Figures(10, 1.8);
  now["BM_Figure/n:7"] = 1.7;
  const Comparison c = CompareNow(dir, Figures(10, 1.0), now);
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("!!! The whole pass ran 1.80x slower than committed"));
  EXPECT_THAT(c.output, Not(HasSubstr("<<< SLOWER")));
  EXPECT_TRUE(c.report["slower"].empty());
  EXPECT_NEAR(c.report["pass_ratio"].get<double>(), 1.8, 1e-9);
}

TEST(CompareBenchmarks, AFigureSlowBeyondTheLoadedPassIsStillMarked) {
  testing::ScratchDir dir;
  auto now = Figures(10, 1.8);
  now["BM_Figure/n:0"] = 4.0;  // 2.2x the pass's own 1.8x
  const Comparison c = CompareNow(dir, Figures(10, 1.0), now);
  ASSERT_EQ(c.report["slower"].size(), 1u) << c.output;
  EXPECT_EQ(c.report["slower"][0], "demo_benchmark/BM_Figure/n:0");
  EXPECT_THAT(c.output, HasSubstr("The whole pass ran"));
}

TEST(CompareBenchmarks, ARecheckedFigureCountsAtItsFastest) {
  testing::ScratchDir dir;
  WritePass(dir, "committed", Figures(10, 1.0));
  auto now = Figures(10, 1.0);
  now["BM_Figure/n:5"] = 3.0;
  WritePass(dir, "now", now);
  WritePass(dir, "recheck", {{"BM_Figure/n:5", 1.1}});
  const Comparison c = Compare(dir, " --current " + (dir.path() / "now").string() + " --current " +
                                        (dir.path() / "recheck").string());
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_TRUE(c.report["slower"].empty()) << c.output;
  EXPECT_THAT(c.output, HasSubstr("* demo_benchmark/BM_Figure/n:5"));
  for (const Json& b : c.report["benchmarks"]) {
    if (b["name"] == "demo_benchmark/BM_Figure/n:5") {
      EXPECT_EQ(b["passes"], 2);
      EXPECT_NEAR(b["ratio"].get<double>(), 1.1, 1e-9);
    }
  }
}

TEST(CompareBenchmarks, TooFewFiguresAreJudgedByThePlainRatio) {
  testing::ScratchDir dir;
  const Comparison c = CompareNow(dir, Figures(3, 1.0), Figures(3, 2.0));
  EXPECT_EQ(c.report["slower"].size(), 3u) << c.output;
  EXPECT_THAT(c.output, HasSubstr("Too few figures"));
}

TEST(CompareBenchmarks, AMissingPassIsAnError) {
  testing::ScratchDir dir;
  WritePass(dir, "committed", Figures(3, 1.0));
  const Comparison c = Compare(dir, " --current " + (dir.path() / "absent").string());
  EXPECT_NE(c.status, 0);
  EXPECT_THAT(c.output, HasSubstr("no Google Benchmark JSON"));
}

}  // namespace
}  // namespace avdet

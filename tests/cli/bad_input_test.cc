// The bad-input suite: every case of tests/data/bad/cases.json runs the real
// `avdet` on a malformed, truncated, empty, binary, huge or misplaced input
// (or an output it cannot write) and must end with the documented exit
// status, one message naming the file and the problem, and nothing written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct BadCase {
  std::string name;
  std::vector<std::string> args;
  int exit = 1;
  std::vector<std::string> message;
  bool needs_models = false;  // "needs": "models": the libtorch module must be built
};

// The case files: cases.json and cases-<concern>.json, in name order.
bool IsCaseFile(const std::string& name) {
  return name.size() >= 10 && name.rfind("cases", 0) == 0 && name.compare(name.size() - 5, 5, ".json") == 0;
}

std::vector<BadCase> LoadCases() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::DataPath("bad"))) {
    if (IsCaseFile(e.path().filename().string())) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<BadCase> cases;
  for (const fs::path& file : files) {
    std::ifstream in(file);
    const nlohmann::json doc = nlohmann::json::parse(in);
    for (const auto& c : doc.at("cases")) {
      cases.push_back({c.at("name").get<std::string>(), c.at("args").get<std::vector<std::string>>(),
                       c.at("exit").get<int>(), c.at("message").get<std::vector<std::string>>(),
                       c.value("needs", "") == "models"});
    }
  }
  return cases;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

using testing::Quote;

// Regular files under `dir`, recursively (directories a command made and
// left empty are not output).
std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path().string());
  }
  return files;
}

// Temporary files of an atomic write ("/.<name>.tmp.XXXXXX") under `dir`.
std::vector<std::string> TemporariesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) files.push_back(e.path().string());
  }
  return files;
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, FailsWithItsMessageAndWritesNothing) {
  const BadCase& c = GetParam();
  if (c.needs_models && !AVDET_WITH_MODELS) GTEST_SKIP() << "the reference models (libtorch) are not built";
  const testing::ScratchDir out;
  std::string command = Quote(AVDET_BINARY);
  for (const std::string& arg : c.args) {
    std::string a = Replace(arg, "{bad}", testing::DataPath("bad"));
    a = Replace(a, "{samples}", testing::DataPath("samples"));
    a = Replace(a, "{multiclass}", testing::DataPath("multiclass"));
    a = Replace(a, "{out}", out.path().string());
    command += " " + Quote(a);
  }
  std::string output;
  const int status = testing::RunCommand(command, &output);
  EXPECT_EQ(status, c.exit) << command << "\n" << output;
  if (c.exit == 1) {
    // One line: "avdet: error: <file>: <position>: <what was expected>".
    EXPECT_THAT(output, StartsWith("avdet: error: ")) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  }
  for (const std::string& part : c.message) EXPECT_THAT(output, HasSubstr(part)) << command;
  EXPECT_THAT(FilesUnder(out.path()), ::testing::IsEmpty()) << command;
  EXPECT_THAT(TemporariesUnder(testing::DataPath("bad")), ::testing::IsEmpty()) << command;
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(LoadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

TEST(BadInputSuite, EveryCaseFileIsUsed) {
  // A file in tests/data/bad/ that no case names is a case forgotten.
  std::string all_args;
  for (const BadCase& c : LoadCases()) {
    for (const std::string& a : c.args) all_args += a + "\n";
  }
  for (const auto& e : fs::directory_iterator(testing::DataPath("bad"))) {
    const std::string name = e.path().filename().string();
    if (IsCaseFile(name) || name == "frames" || name == "README.md") continue;
    EXPECT_THAT(all_args, HasSubstr("{bad}/" + name)) << name << " is in tests/data/bad/ but no case uses it";
  }
}

}  // namespace
}  // namespace avdet

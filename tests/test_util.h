// Helpers shared by the tests: paths of fixtures and scratch files.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet::testing {

// tests/data/<relative>
std::string DataPath(const std::string& relative);

// A fresh empty directory under the system temp dir, removed on destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  const std::filesystem::path& path() const { return path_; }
  // Writes `content` to path()/name and returns the full path.
  std::string Write(const std::string& name, const std::string& content) const;

 private:
  std::filesystem::path path_;
};

// Runs a shell command; returns its exit status and fills stdout+stderr.
int RunCommand(const std::string& command, std::string* output);

// `text` as one shell word: in single quotes, its own quotes escaped.
std::string Quote(const std::string& text);

// Runs the avdet program with `args` (quoted as needed); returns its exit
// status and fills stdout+stderr.
int RunAvdet(const std::string& args, std::string* output);

// The synthetic dataset the end-to-end tests share (`avdet synth` with
// AVDET_SHARED_DATASET_ARGS: 2 scenes of 0.5 minutes, one handheld, seed 3):
// the one the ctest fixture wrote (AVDET_TEST_DATASET) when the test runs
// under ctest, else one written once per program into a scratch folder
// removed at exit. Read it, never write into it.
const std::string& SharedSyntheticDataset();

// The bytes of a file; "" when it cannot be read.
std::string ReadFileBytes(const std::string& path);
inline std::string ReadFile(const std::filesystem::path& path) { return ReadFileBytes(path.string()); }

// A JSON file, parsed (throws nlohmann's parse_error when it is not JSON).
nlohmann::json ReadJsonFile(const std::string& path);

// A set's boxes of `image` (GroundTruthSet or PredictionSet) as a plain
// vector, for comparisons.
template <class Set>
std::vector<Detection> BoxesOf(const Set& set, size_t image) {
  const auto boxes = set.BoxesOf(image);
  return {boxes.begin(), boxes.end()};
}

// The index of the image with `key` in `gt` (a test failure and 0 when none
// has it).
size_t KeyIndex(const GroundTruthSet& gt, const std::string& key);

}  // namespace avdet::testing

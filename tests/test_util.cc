#include "test_util.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

namespace avdet::testing {

std::string DataPath(const std::string& relative) {
  return std::string(AVDET_TEST_DATA_DIR) + "/" + relative;
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("avdet_test_" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ScratchDir::Write(const std::string& name, const std::string& content) const {
  const std::filesystem::path p = path_ / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
  return p.string();
}

int RunCommand(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) output->append(buf.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

size_t KeyIndex(const GroundTruthSet& gt, const std::string& key) {
  const std::optional<size_t> i = gt.FindByKey(key);
  EXPECT_TRUE(i.has_value()) << "image key " << key;
  return i.value_or(0);
}

int RunAvdet(const std::string& args, std::string* output) {
  return RunCommand(Quote(AVDET_BINARY) + " " + args, output);
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string& SharedSyntheticDataset() {
  static const std::string path = []() -> std::string {
    const char* fixture = std::getenv("AVDET_TEST_DATASET");
    if (fixture != nullptr && std::filesystem::is_directory(std::string(fixture) + "/test")) return fixture;
    static const ScratchDir dir;  // removed when the program exits
    const std::string p = (dir.path() / "synthetic").string();
    std::string output;
    if (RunAvdet("synth --out " + Quote(p) + " " + AVDET_SHARED_DATASET_ARGS + " --quiet", &output) != 0) {
      std::fprintf(stderr, "cannot write the shared synthetic dataset: %s\n", output.c_str());
      std::abort();
    }
    return p;
  }();
  return path;
}

}  // namespace avdet::testing

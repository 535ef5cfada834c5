// WriteFileAtomically: content, replacement, no temporary left behind.
#include "avdet/io/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ScratchDir;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFile, WritesContent) {
  const ScratchDir dir;
  const fs::path target = dir.path() / "report.json";
  const std::string content = std::string("{\"a\": 1}\n") + std::string(1, '\0') + "tail";
  WriteFileAtomically(target.string(), content);
  EXPECT_EQ(ReadFile(target), content);
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"report.json"}));
  // Readable by others, as a normally created file would be.
  const fs::perms p = fs::status(target).permissions();
  EXPECT_NE(p & fs::perms::owner_read, fs::perms::none);
  EXPECT_NE(p & fs::perms::others_read, fs::perms::none);
}

TEST(AtomicFile, WritesEmptyContent) {
  const ScratchDir dir;
  const fs::path target = dir.path() / "empty.txt";
  WriteFileAtomically(target.string(), "");
  ASSERT_TRUE(fs::exists(target));
  EXPECT_EQ(fs::file_size(target), 0u);
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  const ScratchDir dir;
  const std::string target = dir.Write("out.csv", "an older and much longer content\n");
  WriteFileAtomically(target, "new\n");
  EXPECT_EQ(ReadFile(target), "new\n");  // replaced, not overwritten in place
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"out.csv"}));
}

TEST(AtomicFile, LeavesNoTemporaryFile) {
  const ScratchDir dir;
  dir.Write("other.txt", "x");
  for (int i = 0; i < 3; ++i) {
    WriteFileAtomically((dir.path() / "a.txt").string(), "round " + std::to_string(i));
  }
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"a.txt", "other.txt"}));
  EXPECT_EQ(ReadFile(dir.path() / "a.txt"), "round 2");
}

TEST(AtomicFile, MissingDirectoryThrows) {
  const ScratchDir dir;
  const std::string target = (dir.path() / "no_such_dir" / "out.json").string();
  try {
    WriteFileAtomically(target, "content");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(target));
  }
  EXPECT_FALSE(fs::exists(dir.path() / "no_such_dir"));
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(AtomicFile, FailedRenameLeavesTargetAndNoTemporary) {
  const ScratchDir dir;
  // A non-empty directory cannot be replaced by a file.
  dir.Write("target/inside.txt", "keep");
  const std::string target = (dir.path() / "target").string();
  EXPECT_THROW(WriteFileAtomically(target, "content"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(ReadFile(dir.path() / "target" / "inside.txt"), "keep");
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"target"}));
}

}  // namespace
}  // namespace avdet

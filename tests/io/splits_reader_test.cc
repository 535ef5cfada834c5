// Splits files: named scene-pattern lists, in file order.
#include "avdet/io/splits_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::ScratchDir;

void ExpectSplitsError(const std::string& path, const std::string& where,
                       const std::string& expected) {
  try {
    ReadSplits(path);
    ADD_FAILURE() << "no InputError; expected one at " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.where(), where);
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
    EXPECT_THAT(std::string(e.what()), HasSubstr(expected));
  }
}

TEST(SplitsReader, ReadsSplitsInFileOrder) {
  const ScratchDir dir;
  const std::string path = dir.Write(
      "splits.json", R"({"splits": {"full": ["*"], "dynamic": ["*handheld*"]}})");
  const std::vector<Split> splits = ReadSplits(path);
  ASSERT_EQ(splits.size(), 2u);
  EXPECT_EQ(splits[0], (Split{"full", {"*"}}));
  EXPECT_EQ(splits[1], (Split{"dynamic", {"*handheld*"}}));
}

TEST(SplitsReader, FileOrderIsNotAlphabetical) {
  const ScratchDir dir;
  const std::string path = dir.Write("splits.json", R"({
    "splits": {
      "zeta": ["b*", "a*"],
      "alpha": ["x"],
      "mid": ["sceneA", "sceneB_handheld", "*/part?"]
    }
  })");
  const std::vector<Split> splits = ReadSplits(path);
  ASSERT_EQ(splits.size(), 3u);
  EXPECT_EQ(splits[0].name, "zeta");
  EXPECT_EQ(splits[0].scene_patterns, (std::vector<std::string>{"b*", "a*"}));
  EXPECT_EQ(splits[1].name, "alpha");
  EXPECT_EQ(splits[2].name, "mid");
  EXPECT_EQ(splits[2].scene_patterns,
            (std::vector<std::string>{"sceneA", "sceneB_handheld", "*/part?"}));
}

TEST(SplitsReader, PatternsSelectScenes) {
  const ScratchDir dir;
  const std::vector<Split> splits = ReadSplits(
      dir.Write("splits.json", R"({"splits": {"full": ["*"], "dynamic": ["*handheld*"]}})"));
  ASSERT_EQ(splits.size(), 2u);
  const ImageInfo handheld{"sceneB_handheld/img_2", "sceneB_handheld", std::nullopt};
  const ImageInfo fixed{"sceneA/img_1", "sceneA", std::nullopt};
  const ImageInfo root{"img_3", "", std::nullopt};
  EXPECT_TRUE(splits[0].Contains(handheld));
  EXPECT_TRUE(splits[0].Contains(fixed));
  EXPECT_TRUE(splits[0].Contains(root));
  EXPECT_TRUE(splits[1].Contains(handheld));
  EXPECT_FALSE(splits[1].Contains(fixed));
  EXPECT_FALSE(splits[1].Contains(root));
}

TEST(SplitsReader, EmptyPatternList) {
  const ScratchDir dir;
  ExpectSplitsError(dir.Write("s.json", R"({"splits": {"full": ["*"], "dynamic": []}})"),
                    "splits.dynamic", "non-empty array");
}

TEST(SplitsReader, PatternsMustBeAnArray) {
  const ScratchDir dir;
  ExpectSplitsError(dir.Write("s.json", R"({"splits": {"full": "*"}})"), "splits.full",
                    "non-empty array");
}

TEST(SplitsReader, NonStringPattern) {
  const ScratchDir dir;
  ExpectSplitsError(dir.Write("s.json", R"({"splits": {"dynamic": ["*handheld*", 3]}})"),
                    "splits.dynamic[1]", "expected a string pattern");
}

TEST(SplitsReader, MissingSplits) {
  const ScratchDir dir;
  ExpectSplitsError(dir.Write("s.json", R"({"full": ["*"]})"), "splits", "\"splits\"");
  ExpectSplitsError(dir.Write("s.json", R"(["*"])"), "splits", "\"splits\"");
  ExpectSplitsError(dir.Write("s.json", R"({"splits": ["*"]})"), "splits", "\"splits\"");
}

TEST(SplitsReader, NoSplitOrEmptyName) {
  const ScratchDir dir;
  ExpectSplitsError(dir.Write("s.json", R"({"splits": {}})"), "splits", "no split");
  ExpectSplitsError(dir.Write("s.json", R"({"splits": {"": ["*"]}})"), "splits", "empty");
}

TEST(SplitsReader, DuplicatedName) {
  const ScratchDir dir;
  // splits_reader.h: names must be unique. JSON allows the repeated key
  // syntactically, so the reader has to notice it.
  const std::string path =
      dir.Write("s.json", R"({"splits": {"full": ["*"], "full": ["scene*"]}})");
  try {
    const std::vector<Split> splits = ReadSplits(path);
    ADD_FAILURE() << "no InputError; read " << splits.size() << " split(s)";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(std::string(e.what()), HasSubstr("full"));
  }
}

TEST(SplitsReader, MalformedJsonAndMissingFile) {
  const ScratchDir dir;
  const std::string bad = dir.Write("s.json", R"({"splits": {"full": ["*"]})");
  try {
    ReadSplits(bad);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.where(), "line 1, column 27");
    EXPECT_THAT(std::string(e.what()), HasSubstr("malformed JSON"));
  }
  const std::string missing = (dir.path() / "absent.json").string();
  try {
    ReadSplits(missing);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
  }
}

// The project's own splits file for the Freiburg data, once it exists.
TEST(SplitsReader, ProjectFreiburgSplits) {
  const std::filesystem::path path =
      std::filesystem::path(AVDET_SOURCE_DIR) / "results/splits/freiburg.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " does not exist yet";
  const std::vector<Split> splits = ReadSplits(path.string());
  ASSERT_FALSE(splits.empty());
  std::set<std::string> names;
  for (const Split& s : splits) {
    EXPECT_FALSE(s.name.empty());
    EXPECT_FALSE(s.scene_patterns.empty()) << s.name;
    for (const std::string& p : s.scene_patterns) EXPECT_FALSE(p.empty()) << s.name;
    EXPECT_TRUE(names.insert(s.name).second) << "duplicated split " << s.name;
  }
}

}  // namespace
}  // namespace avdet

// OutputFolder's swap checked at the moment of the swap, outputs of one run
// that overlap, and temporary names within the file system's limit.
#include "avdet/io/output_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ScratchDir;

std::string ReadWhole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Names below `dir` that hold ".tmp.", hidden ones included.
std::vector<std::string> TemporariesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// The message of what `f` throws as InputError ("" when it throws nothing).
template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A folder made at the target while the output is written (after the
// check at the start) is never replaced: Commit refuses and keeps it whole.
TEST(OutputFolder, AFolderMadeMeanwhileSurvivesTheSwap) {
  const ScratchDir dir;
  const fs::path target = dir.path() / "out";
  {
    OutputFolder folder(target.string(), "synth");
    std::ofstream(fs::path(folder.work()) / "new.txt") << "new";
    fs::create_directories(target / "sub");
    std::ofstream(target / "mine.txt") << "mine";
    std::ofstream(target / "sub" / "deep.txt") << "deep";
    const std::string message = InputErrorOf([&] { folder.Commit(); });
    EXPECT_THAT(message, HasSubstr(target.string() + ": exists and was not written by avdet")) << message;
  }
  EXPECT_EQ(ReadWhole(target / "mine.txt"), "mine");
  EXPECT_EQ(ReadWhole(target / "sub" / "deep.txt"), "deep");
  EXPECT_FALSE(fs::exists(target / "new.txt"));
  EXPECT_FALSE(fs::exists(target / kOutputMarker));
  EXPECT_TRUE(TemporariesIn(dir.path()).empty());
}

// A file made there meanwhile: the same.
TEST(OutputFolder, AFileMadeMeanwhileSurvivesTheSwap) {
  const ScratchDir dir;
  const fs::path target = dir.path() / "out";
  {
    OutputFolder folder(target.string(), "synth");
    std::ofstream(target) << "a file";
    EXPECT_THAT(InputErrorOf([&] { folder.Commit(); }), HasSubstr("exists and is not a folder"));
  }
  EXPECT_EQ(ReadWhole(target), "a file");
  EXPECT_TRUE(TemporariesIn(dir.path()).empty());
}

// What may be replaced still is, found at the swap: an empty folder made
// meanwhile, an earlier avdet output (replaced whole, no stale file kept).
TEST(OutputFolder, AnEmptyOrAnAvdetFolderIsReplacedAtTheSwap) {
  const ScratchDir dir;
  const fs::path target = dir.path() / "out";
  {
    OutputFolder folder(target.string(), "synth");
    std::ofstream(fs::path(folder.work()) / "a.txt") << "1";
    fs::create_directories(target);
    folder.Commit();
  }
  EXPECT_EQ(ReadWhole(target / "a.txt"), "1");
  EXPECT_TRUE(fs::exists(target / kOutputMarker));
  {
    OutputFolder folder(target.string(), "synth");
    std::ofstream(fs::path(folder.work()) / "b.txt") << "2";
    folder.Commit();
  }
  EXPECT_EQ(ReadWhole(target / "b.txt"), "2");
  EXPECT_FALSE(fs::exists(target / "a.txt")) << "a stale file of the earlier output was kept";
  EXPECT_TRUE(TemporariesIn(dir.path()).empty());
}

// A 250-byte name: its temporaries are cut to fit the file system's limit
// (with ".tmp." kept), the outputs are written.
TEST(OutputFiles, TemporariesOfALongNameFitTheFileSystem) {
  const ScratchDir dir;
  const std::string name(250, 'n');
  const long limit = ::pathconf(dir.path().c_str(), _PC_NAME_MAX);
  ASSERT_GE(limit, 250) << "this file system has short names";
  const std::string temp = TemporarySiblingName(dir.path().string(), name, ".tmp.123456.7", 4);
  EXPECT_LE(temp.size() + 4, static_cast<size_t>(limit));
  EXPECT_EQ(temp.front(), '.');
  EXPECT_THAT(temp, HasSubstr(".tmp.123456.7"));
  // A cut never splits a UTF-8 character ("é" is two bytes).
  std::string accented;
  while (accented.size() < 252) accented += "\xc3\xa9";
  const std::string cut = TemporarySiblingName(dir.path().string(), accented, ".tmp.XXXXXX");
  const size_t kept = cut.size() - 1 - std::string(".tmp.XXXXXX").size();
  EXPECT_EQ(kept % 2, 0u) << cut;
  // A file and a folder of that name.
  WriteFileAtomically((dir.path() / name).string(), "file");
  EXPECT_EQ(ReadWhole(dir.path() / name), "file");
  WriteFileAtomically((dir.path() / name).string(), "again");  // replacing it
  EXPECT_EQ(ReadWhole(dir.path() / name), "again");
  const fs::path folder_path = dir.path() / std::string(250, 'f');
  for (int run = 0; run < 2; ++run) {  // created, then replaced
    OutputFolder folder(folder_path.string(), "synth");
    std::ofstream(fs::path(folder.work()) / "x.txt") << run;
    folder.Commit();
  }
  EXPECT_EQ(ReadWhole(folder_path / "x.txt"), "1");
  EXPECT_TRUE(TemporariesIn(dir.path()).empty());
}

// Two outputs of one run: the same file however spelled, through a
// symbolic or a hard link, a file inside an output folder, a folder inside
// another; outputs apart, or not written (""), pass.
TEST(OutputFiles, OverlappingOutputsAreRefused) {
  const ScratchDir dir;
  const std::string d = dir.path().string();
  fs::create_directories(dir.path() / "sub");
  const auto refused = [](const std::vector<NamedOutput>& outputs) {
    return InputErrorOf([&] { RefuseOverlappingOutputs(outputs); });
  };
  const std::string r = d + "/r.csv";
  // Spelled differently: "./", "sub/..", a relative path, a trailing dot folder.
  for (const std::string& alias : {d + "/./r.csv", d + "/sub/../r.csv", d + "//r.csv",
                                   fs::relative(r, fs::current_path()).string()}) {
    const std::string message = refused({{"--out", r}, {"--per-image", alias}});
    EXPECT_THAT(message, HasSubstr(alias + ": is the same file as --out " + r)) << alias;
  }
  // Through a symbolic link (to a file that exists, and to one still to be written).
  fs::create_symlink("r.csv", dir.path() / "link.csv");
  EXPECT_THAT(refused({{"--out", r}, {"--per-image", d + "/link.csv"}}), HasSubstr("is the same file"));
  fs::create_symlink(dir.path() / "sub", dir.path() / "sublink");
  EXPECT_THAT(refused({{"--out", d + "/sub/x.csv"}, {"--per-image", d + "/sublink/x.csv"}}),
              HasSubstr("is the same file"));
  // Hard links of one file.
  std::ofstream(dir.path() / "h1.csv") << "x";
  fs::create_hard_link(dir.path() / "h1.csv", dir.path() / "h2.csv");
  EXPECT_THAT(refused({{"--out", d + "/h1.csv"}, {"--per-image", d + "/h2.csv"}}), HasSubstr("is the same file"));
  // A file inside an output folder (either order), through a link too.
  EXPECT_THAT(refused({{"--out", d + "/H", true}, {"--boxes", d + "/H/boxes.json"}}),
              HasSubstr(d + "/H/boxes.json: lies inside --out " + d + "/H, an output folder"));
  EXPECT_THAT(refused({{"--boxes", d + "/H/deep/b.json"}, {"--out", d + "/H/", true}}),
              HasSubstr(d + "/H/: holds --boxes " + d + "/H/deep/b.json"));
  EXPECT_THAT(refused({{"--out", d + "/sub", true}, {"--boxes", d + "/sublink/b.json"}}), HasSubstr("lies inside"));
  // A folder inside another, or the same folder twice.
  EXPECT_THAT(refused({{"--a", d + "/A", true}, {"--b", d + "/A/B", true}}), HasSubstr("lies inside"));
  EXPECT_THAT(refused({{"--a", d + "/A", true}, {"--b", d + "/./A", true}}), HasSubstr("is the same path"));
  // Apart, or not written.
  EXPECT_EQ(refused({{"--out", r}, {"--per-image", d + "/r.csv.json"}, {"--boxes", ""}}), "");
  EXPECT_EQ(refused({{"--out", d + "/H", true}, {"--boxes", d + "/Hb/boxes.json"}}), "");
  EXPECT_EQ(refused({{"--out", d + "/H", true}, {"--boxes", d + "/H.json"}}), "");
}

}  // namespace
}  // namespace avdet

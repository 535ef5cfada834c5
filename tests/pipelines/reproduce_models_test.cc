// The main job's reference models (pipelines/reproduce_models.h) on the
// shared synthetic dataset, with a few epochs: every row's files, the same
// bytes whatever the thread count, quick, and a job that stops when asked.
#include "avdet/pipelines/reproduce_models.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "avdet/io/ground_truth_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

ModelStageRequest TinyRequest(const std::string& out, int threads) {
  ModelStageRequest r;
  r.dataset = testing::SharedSyntheticDataset();
  r.out = out;
  r.threads = threads;
  r.epochs = {.teacher = 2, .oracle = 1, .student = 2, .image_student = 1};
  // A teacher of 2 epochs is sure of no box: the students learn every box it gives.
  r.min_teacher_score = 0.5;
  return r;
}

// Every file under `dir` (relative path -> bytes), model files left out
// (their archives record the time they were written).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() != ".pt") {
      files[fs::relative(e.path(), dir).string()] = testing::ReadFileBytes(e.path().string());
    }
  }
  return files;
}

TEST(ReproduceModels, FillEveryRowTheSameWithOneOrTwoThreads) {
  testing::ScratchDir dir;
  fs::create_directories(dir.path() / "one");
  fs::create_directories(dir.path() / "two");
  std::vector<std::string> lines;
  const ModelStageResult one =
      RunReproduceModels(TinyRequest((dir.path() / "one").string(), 1), [&](const std::string& l) { lines.push_back(l); });
  const ModelStageResult two = RunReproduceModels(TinyRequest((dir.path() / "two").string(), 2));
  // Table I's five rows as heatmap folders, Table II's eleven as results, Fig. 4's three SNRs and the clean point.
  ASSERT_EQ(one.teachers.size(), std::size(kAvDetRows));
  for (size_t i = 0; i < one.teachers.size(); ++i) EXPECT_EQ(one.teachers[i].first, kAvDetRows[i]);
  ASSERT_EQ(one.students.size(), std::size(kStudentRows));
  for (size_t i = 0; i < one.students.size(); ++i) EXPECT_EQ(one.students[i].first, kStudentRows[i]);
  ASSERT_EQ(one.snr.size(), 4u);
  EXPECT_EQ(one.snr[1].first, 40.0);
  EXPECT_FALSE(one.snr[3].first.has_value());
  EXPECT_EQ(one.models.size(), 19u);  // 8 teachers, 11 students (3 of them controls)
  EXPECT_GE(lines.size(), 38u);       // started and finished
  const GroundTruthSet gt =
      ReadGroundTruth((fs::path(testing::SharedSyntheticDataset()) / "test" / "coco_gt.json").string());
  for (const auto& [row, folder] : one.teachers) {
    size_t maps = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir.path() / "one" / folder)) maps += e.is_regular_file();
    EXPECT_EQ(maps, gt.NumImages()) << row;
  }
  for (const auto& [row, file] : one.students) EXPECT_TRUE(fs::exists(dir.path() / "one" / file)) << row;
  for (const auto& [snr, file] : one.snr) EXPECT_TRUE(fs::exists(dir.path() / "one" / file)) << file;
  EXPECT_TRUE(fs::exists(dir.path() / "one" / "teacher-6ch.pt"));
  EXPECT_TRUE(fs::exists(dir.path() / "one" / "student-rgb.pt"));
  // Each model on one thread: the same heatmaps and boxes, whatever runs beside it.
  const auto a = Files(dir.path() / "one"), b = Files(dir.path() / "two");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name;
  }
}

// Two seeds: the first seed's files are those of a one-seed run, the second's
// end in "-seed<S>" and differ (other weights).
TEST(ReproduceModels, EverySeedTrainsEveryRowAndTheFirstIsTheOneSeedRun) {
  testing::ScratchDir dir;
  ModelStageRequest r = TinyRequest((dir.path() / "one").string(), 2);
  r.quick = true;
  fs::create_directories(r.out);
  const ModelStageResult one = RunReproduceModels(r);
  EXPECT_TRUE(one.other_seeds.empty());
  r.out = (dir.path() / "two").string();
  r.seeds = {1, 7};
  fs::create_directories(r.out);
  const ModelStageResult two = RunReproduceModels(r);
  EXPECT_EQ(two.teachers, one.teachers);
  EXPECT_EQ(two.students, one.students);
  ASSERT_EQ(two.other_seeds.size(), 1u);
  EXPECT_EQ(two.other_seeds[0].seed, 7u);
  ASSERT_EQ(two.other_seeds[0].teachers.size(), 1u);
  EXPECT_EQ(two.other_seeds[0].teachers[0], (std::pair<std::string, std::string>{"AV-Det 6-channel", "heatmaps/teacher-6ch-seed7"}));
  ASSERT_EQ(two.other_seeds[0].students.size(), 2u);  // the 6-channel students on spectrograms and on GCC-PHAT
  EXPECT_EQ(two.other_seeds[0].students[0].second, "student-6ch-seed7.results.json");
  EXPECT_EQ(two.other_seeds[0].students[1].second, "student-6ch-gcc-seed7.results.json");
  EXPECT_TRUE(fs::exists(dir.path() / "two" / "teacher-6ch-seed7.train_boxes.json"));
  const auto a = Files(dir.path() / "one"), b = Files(dir.path() / "two");
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name;
  }
  EXPECT_NE(b.at("student-6ch-seed7.results.json"), b.at("student-6ch.results.json"));
  r.seeds.clear();
  EXPECT_THROW(RunReproduceModels(r), std::invalid_argument);
}

TEST(ReproduceModels, QuickTrainsTheSixChannelPairAndAStopEndsTheJob) {
  testing::ScratchDir dir;
  ModelStageRequest r = TinyRequest(dir.path().string(), 2);
  r.quick = true;
  const ModelStageResult quick = RunReproduceModels(r);
  ASSERT_EQ(quick.teachers.size(), 1u);
  EXPECT_EQ(quick.teachers[0].first, "AV-Det 6-channel");
  ASSERT_EQ(quick.students.size(), 2u);
  EXPECT_EQ(quick.students[0].first, "Student 6-channel");
  EXPECT_EQ(quick.students[1].first, "Student 6-channel (GCC-PHAT)");
  ASSERT_EQ(quick.snr.size(), 1u);
  EXPECT_FALSE(quick.snr[0].first.has_value());
  // A job asked to stop (the main job failed elsewhere) throws at its first epoch.
  std::atomic<bool> stop{true};
  testing::ScratchDir other;
  r.out = other.path().string();
  r.stop = &stop;
  EXPECT_THROW(RunReproduceModels(r), std::runtime_error);
  r.stop = nullptr;
  r.epochs.student = 0;
  EXPECT_THROW(RunReproduceModels(r), std::invalid_argument);
}

}  // namespace
}  // namespace avdet

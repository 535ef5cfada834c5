// The teacher's jobs end to end on a small synthetic dataset
// (pipelines/models.h, models/pairs.h): pairs from the published snippets,
// training, heatmaps that light the moving vehicles, and the bad inputs.
#include "avdet/pipelines/models.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>

#include "avdet/baselines/heatmap.h"
#include "avdet/core/error.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/pipelines/spectrograms.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// A copy of the shared dataset with the published spectrogram snippets,
// written once per program and removed at its exit.
const std::string& DatasetWithSnippets() {
  static const testing::ScratchDir dir;
  static const std::string path = [] {
    const fs::path data = dir.path() / "data";
    fs::copy(testing::SharedSyntheticDataset(), data, fs::copy_options::recursive);
    SpectrogramJobOptions o;
    o.dataset = (data / "train").string();
    o.wav = false;
    RunSpectrogramJob(o);
    return data.string();
  }();
  return path;
}

// The handheld test's dataset and epochs (measured: docs/models.md).
constexpr const char* kHandheldDatasetArgs = "--scenes 9 --dynamic 2 --minutes 0.5 --seed 1";
constexpr int kHandheldEpochs = 40;

std::string Message(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(TrainingPairs, AreTheHeuristicsPositiveAndNegativeFramesLessTheTestImages) {
  models::PairSetOptions o;
  o.dataset = DatasetWithSnippets();
  const models::PairSet set = models::LoadTrainingPairs(o);
  ASSERT_GT(set.size(), 0u);
  EXPECT_EQ(set.recordings.size(), 2u);
  EXPECT_EQ(set.images.size(), set.size() * 3 * 150 * 50);
  EXPECT_EQ(set.spectra.size(), set.size() * 6 * 64 * 32);
  // 15% + 15% of each recording's 150 frames, less those in test/.
  EXPECT_LE(set.size(), 2u * 2 * 22);
  EXPECT_GE(set.size(), 2u * 2 * 22 * 3 / 4);
  for (const std::string& key : set.keys) {
    EXPECT_FALSE(fs::exists(fs::path(o.dataset) / "test" / (key + ".jpg"))) << key;
  }
  for (const float v : set.spectra) ASSERT_TRUE(v >= 0 && v <= 1);
  // The oracle labels every frame from labels.txt.
  o.oracle = true;
  const models::PairSet all = models::LoadTrainingPairs(o);
  EXPECT_GT(all.size(), 2 * set.size());
  // Noisy inputs come from the recording itself, not the snippets.
  models::PairSetOptions noisy;
  noisy.dataset = testing::SharedSyntheticDataset();  // no snippets there
  noisy.input.channels = {0};
  noisy.input.snr_db = 0;
  const models::PairSet n = models::LoadTrainingPairs(noisy);
  EXPECT_GT(n.size(), 0u);
}

TEST(TrainingPairs, SpectraFromTheRecordingEqualThePublishedSnippets) {
  models::PairSetOptions o;
  o.dataset = DatasetWithSnippets();
  const models::PairSet published = models::LoadTrainingPairs(o);
  o.dataset = testing::SharedSyntheticDataset();  // no snippets there
  o.input.spectra_from_audio = true;
  const models::PairSet computed = models::LoadTrainingPairs(o);
  ASSERT_EQ(computed.keys, published.keys);
  EXPECT_EQ(computed.labels, published.labels);
  EXPECT_TRUE(computed.spectra == published.spectra);
  EXPECT_TRUE(computed.images == published.images);
  // A channel subset holds the same planes as a set loaded for those channels.
  models::PairSetOptions two = o;
  two.input.channels = {3, 0};
  const models::PairSet loaded = models::LoadTrainingPairs(two);
  const models::PairSet selected = models::SelectChannels(computed, {3, 0});
  EXPECT_EQ(selected.input.channels, (std::vector<int>{3, 0}));
  EXPECT_EQ(selected.keys, loaded.keys);
  EXPECT_TRUE(selected.spectra == loaded.spectra);
  EXPECT_TRUE(selected.images == computed.images);
  EXPECT_THROW(models::SelectChannels(models::SelectChannels(computed, {0}), {3}), std::invalid_argument);
}

TEST(TrainingPairs, NameWhatIsMissing) {
  models::PairSetOptions o;
  o.dataset = testing::SharedSyntheticDataset();  // no snippets
  const std::string m = Message([&] { models::LoadTrainingPairs(o); });
  EXPECT_NE(m.find("spec0-1.0"), std::string::npos) << m;
  EXPECT_NE(m.find("missing spectrogram snippet"), std::string::npos) << m;
  EXPECT_NE(m.find("avdet spectrograms"), std::string::npos) << m;
  o.dataset = DatasetWithSnippets();
  o.heuristic.positive_fraction = 0.001;  // no image in 150
  const std::string none = Message([&] { models::LoadTrainingPairs(o); });
  EXPECT_NE(none.find("no Positive training pair"), std::string::npos) << none;
  o.heuristic = {};
  o.heuristic.negative_fraction = 0.001;
  const std::string no_negative = Message([&] { models::LoadTrainingPairs(o); });
  EXPECT_NE(no_negative.find("no Negative training pair"), std::string::npos) << no_negative;
  o.heuristic = {};
  // Input sizes that would need more memory than a set may hold are refused first.
  o.input.image_width = o.input.image_height = o.input.spec_bins = o.input.spec_frames = models::kMaxModelSide;
  const std::string huge = Message([&] { models::LoadTrainingPairs(o); });
  EXPECT_NE(huge.find("more than the 4 GiB held in memory"), std::string::npos) << huge;
  o.input = {};
  o.input.channels = {0, 9};
  const std::string channel = Message([&] { models::LoadTrainingPairs(o); });
  EXPECT_NE(channel.find("spec9-1.0"), std::string::npos) << channel;
}

// Mean heatmap value inside the test images' boxes and outside them, over
// the images of scenes whose name holds `scenes` (every scene: "").
void InsideOutside(const std::string& dataset, const std::string& heatmaps, double* inside, double* outside,
                   const std::string& scenes = "") {
  const GroundTruthSet gt = ReadGroundTruth((fs::path(dataset) / "test" / "coco_gt.json").string());
  double in = 0, out = 0;
  size_t n_in = 0, n_out = 0;
  for (size_t i = 0; i < gt.NumImages(); ++i) {
    const ImageInfo& image = gt.images()[i];
    if (gt.BoxesOf(i).empty() || image.key.find(scenes) == std::string::npos) continue;
    cv::Mat map = baselines::ReadHeatmap(baselines::FindHeatmap(heatmaps, image.key)), big;
    cv::resize(map, big, cv::Size(image.width, image.height), 0, 0, cv::INTER_LINEAR);
    cv::Mat mask = cv::Mat::zeros(big.size(), CV_8U);
    for (const Detection& d : gt.BoxesOf(i)) {
      cv::rectangle(mask, cv::Rect(static_cast<int>(d.box.x), static_cast<int>(d.box.y), static_cast<int>(d.box.w),
                                   static_cast<int>(d.box.h)),
                    255, cv::FILLED);
    }
    in += cv::mean(big, mask)[0];
    out += cv::mean(big, ~mask)[0];
    ++n_in;
    ++n_out;
  }
  ASSERT_GT(n_in, 0u) << "no test image with a box in scenes \"" << scenes << "\"";
  *inside = in / static_cast<double>(n_in);
  *outside = out / static_cast<double>(n_out);
}

// The paper's point, at test size: from a handheld camera, whose background
// moves with it, the teacher still lights the moving vehicles. The dataset
// has several scenes, two handheld (a single scene of a few vehicles does
// not teach what a vehicle looks like: docs/models.md, "The handheld
// scene"); the teacher trains with the defaults (the random shift too) on
// one thread.
TEST(TeacherJobs, AHandheldCameraStillLightsTheMovingVehicles) {
  testing::ScratchDir dir;
  const std::string data = (dir.path() / "data").string();
  std::string output;
  ASSERT_EQ(testing::RunAvdet("synth --out " + testing::Quote(data) + " " + kHandheldDatasetArgs + " --quiet", &output),
            0)
      << output;
  SpectrogramJobOptions snippets;
  snippets.dataset = (fs::path(data) / "train").string();
  snippets.wav = false;
  RunSpectrogramJob(snippets);
  TrainTeacherOptions train;
  train.pairs.dataset = data;
  train.train.epochs = kHandheldEpochs;
  train.train.threads = 1;
  train.out = (dir.path() / "teacher.pt").string();
  TrainTeacher(train);
  PredictTeacherOptions predict;
  predict.model = train.out;
  predict.dataset = data;
  predict.out = (dir.path() / "heatmaps").string();
  predict.threads = 1;
  PredictTeacher(predict);
  double inside = 0, outside = 0;
  InsideOutside(data, predict.out, &inside, &outside, "_handheld/");
  EXPECT_GT(inside, outside + 0.1) << "handheld scenes: inside " << inside << ", outside " << outside;
}

TEST(TeacherJobs, ATinyTeacherLightsTheMovingVehicles) {
  testing::ScratchDir dir;
  TrainTeacherOptions train;
  train.pairs.dataset = DatasetWithSnippets();
  // 20 epochs: inside 0.33 against 0.15 outside (40: the same check at
  // twice the time); one thread, as ctest runs two tests at once.
  train.train.epochs = 20;
  train.train.threads = 1;
  // Two scenes of 150 frames end above the plateau's bound in 20 epochs;
  // restarts would triple the time without changing what is checked here.
  train.train.restarts = 0;
  train.out = (dir.path() / "teacher.pt").string();
  std::vector<models::EpochProgress> epochs;
  const TrainTeacherResult t = TrainTeacher(train, [&](const models::EpochProgress& p) { epochs.push_back(p); });
  ASSERT_EQ(epochs.size(), static_cast<size_t>(train.train.epochs));
  EXPECT_LT(epochs.back().loss, epochs.front().loss);
  EXPECT_GT(epochs.back().samples_per_s, 0);
  EXPECT_NE(t.metadata.find("\"volume heuristic\""), std::string::npos);
  EXPECT_NE(models::Teacher::Load(train.out).metadata().find("\"recordings\""), std::string::npos);

  PredictTeacherOptions predict;
  predict.model = train.out;
  predict.dataset = train.pairs.dataset;
  predict.out = (dir.path() / "heatmaps").string();
  const PredictTeacherResult p = PredictTeacher(predict);
  const GroundTruthSet gt = ReadGroundTruth((fs::path(predict.dataset) / "test" / "coco_gt.json").string());
  EXPECT_EQ(p.heatmaps, gt.NumImages());
  double inside = 0, outside = 0;
  InsideOutside(predict.dataset, predict.out, &inside, &outside);
  EXPECT_GT(inside, outside + 0.05) << "inside " << inside << ", outside " << outside;

  // The student learns from the teacher's boxes on the training frames.
  PredictTeacherOptions on_train = predict;
  on_train.out.clear();
  on_train.train_frames = true;
  on_train.boxes = (dir.path() / "teacher_boxes.json").string();
  const PredictTeacherResult boxes = PredictTeacher(on_train);
  EXPECT_GT(boxes.boxes, 0u);
  TrainStudentOptions student;
  student.dataset = train.pairs.dataset;
  student.teacher_boxes = on_train.boxes;
  student.train.epochs = 5;
  student.out = (dir.path() / "student.pt").string();
  const TrainStudentResult s = TrainStudent(student);
  EXPECT_GT(s.frames, 200u);
  EXPECT_EQ(s.boxes, boxes.boxes);
  PredictStudentOptions run;
  run.model = student.out;
  run.dataset = student.dataset;
  run.out = (dir.path() / "student.json").string();
  const PredictStudentResult r = PredictStudent(run);
  EXPECT_EQ(r.images, gt.NumImages());
  EXPECT_GT(r.boxes, 0u);
  EXPECT_NE(testing::ReadFileBytes(run.out).find("\"image_id\""), std::string::npos);
  // Teacher boxes of images the dataset lacks name the file and the image.
  const std::string stray = dir.Write("stray.json", R"([{"image_id": "nowhere/img_1", "category_id": 1, "bbox": [1, 2, 3, 4], "score": 0.9}])");
  student.teacher_boxes = stray;
  const std::string unknown = Message([&] { TrainStudent(student); });
  EXPECT_NE(unknown.find(stray), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("nowhere/img_1"), std::string::npos) << unknown;
  // A student model is not a teacher.
  predict.model = student.out;
  EXPECT_NE(Message([&] { PredictTeacher(predict); }).find("a student model, where a teacher model was expected"),
            std::string::npos);
  predict.model = train.out;

  // Channels other than the model's are refused, naming the model.
  predict.channels = {0};
  const std::string m = Message([&] { PredictTeacher(predict); });
  EXPECT_NE(m.find(train.out), std::string::npos) << m;
  EXPECT_NE(m.find("was trained on microphones 0,1,2,3,4,5, not 0"), std::string::npos) << m;
  // A model file that is not one is not replaced, and the dataset is never written over.
  const std::string foreign = dir.Write("notes.pt", "my notes");
  train.out = foreign;
  EXPECT_NE(Message([&] { TrainTeacher(train); }).find("not replaced"), std::string::npos);
  EXPECT_EQ(testing::ReadFileBytes(foreign), "my notes");
}

}  // namespace
}  // namespace avdet

// The teacher's jobs end to end on a small synthetic dataset
// (pipelines/models.h, models/pairs.h): pairs from the published snippets,
// training, heatmaps that light the moving vehicles, and the bad inputs.
#include "avdet/pipelines/models.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <map>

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
  // The targets: the teacher's boxes scored at least min_teacher_score (0.9).
  size_t confident = 0;
  const nlohmann::json written = nlohmann::json::parse(testing::ReadFileBytes(on_train.boxes));
  for (const auto& b : written) confident += b["score"].get<double>() >= student.min_teacher_score;
  EXPECT_GT(confident, 0u);
  EXPECT_LT(confident, boxes.boxes);
  EXPECT_EQ(s.boxes, confident);
  // 0.5, the teacher's own clip: every box.
  student.min_teacher_score = 0.5;
  EXPECT_EQ(TrainStudent(student).boxes, boxes.boxes);
  student.min_teacher_score = kMinTeacherScore;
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

// The subset `rows` of a set of inputs (images, audio, sizes, keys).
models::PairSet RowsOf(const models::PairSet& set, const std::vector<size_t>& rows) {
  models::PairSet out;
  out.input = set.input;
  out.recordings = set.recordings;
  const size_t image = set.image_floats(), audio = set.spec_floats();
  for (const size_t i : rows) {
    out.keys.push_back(set.keys[i]);
    out.widths.push_back(set.widths[i]);
    out.heights.push_back(set.heights[i]);
    out.images.insert(out.images.end(), set.images.begin() + static_cast<std::ptrdiff_t>(i * image),
                      set.images.begin() + static_cast<std::ptrdiff_t>((i + 1) * image));
    out.spectra.insert(out.spectra.end(), set.spectra.begin() + static_cast<std::ptrdiff_t>(i * audio),
                       set.spectra.begin() + static_cast<std::ptrdiff_t>((i + 1) * audio));
  }
  return out;
}

// The controls' check: an audio student (GCC-PHAT input) trained
// on a small static scene's frames, with the exact boxes of every frame as
// its targets, places its best box on the side of the image where the one
// vehicle is on frames it never saw more often than the same student fed a
// constant input (which can learn the boxes' prior only) or another
// recording's audio. Seeded; the margins are wide (measured: 0.976 of the
// frames against 0.643 for the constant input and 0.833 for another
// recording's audio, whose vehicles pass at other times but, in two static
// scenes of the same road layout, often on the same side).
TEST(StudentControls, TheAudioPlacesTheVehicleOnItsSideWhereAConstantInputCannot) {
  testing::ScratchDir dir;
  const std::string data = (dir.path() / "data").string();
  std::string output;
  // Every frame annotated: the exact boxes of every frame are the targets.
  ASSERT_EQ(testing::RunAvdet("synth --out " + testing::Quote(data) +
                                  " --scenes 2 --dynamic 0 --minutes 1 --vehicles-per-minute 8 --parked-vehicles 0"
                                  " --test-fraction 1 --seed 3 --quiet",
                              &output),
            0)
      << output;
  models::InputOptions input;
  input.audio_features = models::AudioFeatures::kGccPhat;
  input.spectra_from_audio = true;
  const models::PairSet all = models::LoadTestInputs(data, input);
  const GroundTruthSet gt = ReadGroundTruth((fs::path(data) / "test" / "coco_gt.json").string());
  std::vector<std::vector<Box>> boxes(all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    const std::optional<size_t> at = gt.FindByKey(all.keys[i]);
    ASSERT_TRUE(at) << all.keys[i];
    for (const Detection& d : gt.BoxesOf(*at)) boxes[i].push_back(d.box);
  }
  // The first two thirds of each recording train, the last third is held
  // out: frames 0.2 s apart sound alike, so alternate frames would let a
  // student learn any fixed audio-to-box mapping, another recording's too.
  std::map<std::string, size_t> frames_of;
  for (const std::string& key : all.keys) ++frames_of[SceneOfKey(key)];
  std::vector<size_t> train_rows, held_rows;
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < all.size(); ++i) {
    const std::string scene = SceneOfKey(all.keys[i]);
    (3 * seen[scene]++ < 2 * frames_of[scene] ? train_rows : held_rows).push_back(i);
  }
  std::vector<std::vector<Box>> train_boxes;
  for (const size_t i : train_rows) train_boxes.push_back(boxes[i]);
  const models::PairSet train = RowsOf(all, train_rows), held = RowsOf(all, held_rows);
  models::TrainOptions options;
  // 1,500 steps, as the main job's students take (2,400 frames in batches
  // of 32, 20 epochs); 300 steps leave every student at the boxes' prior.
  options.epochs = 60;
  options.batch_size = 16;
  options.threads = 1;
  // The share of held-out frames with one vehicle whose best box lies on
  // the vehicle's half of the image.
  const auto on_its_side = [&](const models::PairSet& train_set, const models::PairSet& held_set) {
    models::Student student(train_set.input, {}, 1);
    student.Train(train_set, train_boxes, options);
    models::StudentPredictOptions predict;
    predict.min_score = 0;
    const std::vector<std::vector<Detection>> found = student.Predict(held_set, predict, 1);
    double right = 0, frames = 0;
    for (size_t j = 0; j < held_rows.size(); ++j) {
      const std::vector<Box>& want = boxes[held_rows[j]];
      if (want.size() != 1 || found[j].empty()) continue;
      const double half = held_set.widths[j] / 2.0;
      frames += 1;
      right += (found[j][0].box.CenterX() < half) == (want[0].CenterX() < half);
    }
    return frames > 0 ? right / frames : 0.0;
  };
  const double audio = on_its_side(train, held);
  const double constant = on_its_side(models::ConstantAudio(train), models::ConstantAudio(held));
  const double other = on_its_side(models::OtherRecordingsAudio(train), models::OtherRecordingsAudio(held));
  std::printf("on its side: audio %.3f, constant %.3f, another recording's %.3f\n", audio, constant, other);
  EXPECT_GT(audio, 0.85);
  EXPECT_GT(audio, constant + 0.2);
  EXPECT_GT(audio, other + 0.08);
}

}  // namespace
}  // namespace avdet

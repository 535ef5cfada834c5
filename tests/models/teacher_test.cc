// The teacher's networks, loss and model file (models/teacher_net.h,
// models/teacher.h).
#include "avdet/models/teacher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "avdet/core/error.h"
#include "avdet/models/teacher_net.h"
#include "avdet/models/torch_util.h"
#include "test_util.h"

namespace avdet::models {
namespace {

TEST(TeacherNet, MapsImagesAndSpectraToOneDistancePerCell) {
  torch::manual_seed(3);
  TeacherNet net(6, 64);
  const torch::Tensor images = torch::randn({2, 3, 50, 150});
  const torch::Tensor spectra = torch::rand({2, 6, 64, 32});
  const torch::Tensor d = net->Distances(images, spectra);
  // Three stride-2 convolutions: ceil(50 / 8) x ceil(150 / 8).
  ASSERT_EQ(d.dim(), 3);
  EXPECT_EQ(d.size(0), 2);
  EXPECT_EQ(d.size(1), 7);
  EXPECT_EQ(d.size(2), 19);
  EXPECT_GE(d.min().item<float>(), 0.f);
  // The audio encoder reads any number of microphones and any spectrogram size.
  TeacherNet one(1, 16);
  EXPECT_EQ(one->Distances(torch::randn({1, 3, 40, 64}), torch::rand({1, 1, 32, 16})).sizes(),
            torch::IntArrayRef({1, 5, 8}));
}

TEST(TeacherNet, TheDistanceIsTheSquaredEuclideanOneOfEachUnitCellVectorToTheUnitAudioVector) {
  torch::manual_seed(5);
  TeacherNet net(2, 8);
  const torch::Tensor images = torch::randn({1, 3, 16, 24});
  const torch::Tensor spectra = torch::rand({1, 2, 8, 8});
  const torch::Tensor f = net->ImageFeatures(images);
  const torch::Tensor a = net->AudioFeatures(spectra);
  const torch::Tensor f_norm = f.pow(2).sum(1).sqrt(), a_norm = a.pow(2).sum(1).sqrt();
  const torch::Tensor d = net->Distances(images, spectra);
  for (int m = 0; m < d.size(1); ++m) {
    for (int n = 0; n < d.size(2); ++n) {
      double expected = 0;
      for (int c = 0; c < 8; ++c) {
        const double diff = f[0][c][m][n].item<double>() / f_norm[0][m][n].item<double>() -
                            a[0][c].item<double>() / a_norm[0].item<double>();
        expected += diff * diff;
      }
      EXPECT_NEAR(d[0][m][n].item<double>(), expected, 1e-5) << m << "," << n;
      EXPECT_LE(d[0][m][n].item<double>(), 4 + 1e-5);
    }
  }
}

TEST(TeacherNet, EveryWeightGetsAGradient) {
  torch::manual_seed(7);
  TeacherNet net(4, 32);
  const torch::Tensor logits = net->Logits(torch::randn({4, 3, 50, 150}), torch::rand({4, 4, 64, 32}));
  TeacherLoss(logits, torch::tensor({1, 0, 1, 0})).backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

TEST(TeacherNet, TheHeatmapIsALearnedSigmoidOfTheNegatedDistance) {
  TeacherNet net(1, 4);
  // Initially b = 2 and the scale exp(g) = 1: P = sigmoid(2 - D), 0.5 at
  // the distance of orthogonal unit vectors.
  const torch::Tensor d = torch::tensor({0.0, 2.0, 4.0}).reshape({1, 1, 3});
  const torch::Tensor p = torch::sigmoid(net->LogitsFromDistances(d));
  EXPECT_NEAR(p[0][0][0].item<double>(), 1 / (1 + std::exp(-2.0)), 1e-6);
  EXPECT_NEAR(p[0][0][1].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(p[0][0][2].item<double>(), 1 / (1 + std::exp(2.0)), 1e-6);
  {
    torch::NoGradGuard no_grad;
    net->bias.fill_(2.0);
    net->log_scale.fill_(std::log(0.5));
  }
  // P = sigmoid(2 - 0.5 D): 0.5 at D = 4, falling with the distance.
  const torch::Tensor q = torch::sigmoid(net->LogitsFromDistances(torch::tensor({4.0, 5.0}).reshape({1, 1, 2})));
  EXPECT_NEAR(q[0][0][0].item<double>(), 0.5, 1e-6);
  EXPECT_LT(q[0][0][1].item<double>(), 0.5);
}

TEST(TeacherLoss, IsEquationTwoOnAHandComputedBatch) {
  // Two Positive and one Negative pair, heatmaps of 1 x 2 cells given as
  // logits; max P of each: sigmoid(0.5), sigmoid(-1), sigmoid(2).
  const torch::Tensor logits = torch::tensor({0.5, -3.0, -1.0, -2.0, 2.0, 0.0}).reshape({3, 1, 2});
  const torch::Tensor labels = torch::tensor({1, 1, 0});
  auto sig = [](double z) { return 1 / (1 + std::exp(-z)); };
  const double expected = -(std::log(sig(0.5)) + std::log(sig(-1.0)) + std::log(1 - sig(2.0))) / 3;
  EXPECT_NEAR(TeacherLoss(logits, labels).item<double>(), expected, 1e-6);
  // A confident, right batch costs almost nothing; the same batch labelled
  // the other way round costs much more.
  const torch::Tensor right = torch::tensor({20.0, -20.0}).reshape({2, 1, 1});
  EXPECT_LT(TeacherLoss(right, torch::tensor({1, 0})).item<double>(), 1e-6);
  EXPECT_GT(TeacherLoss(right, torch::tensor({0, 1})).item<double>(), 19.0);
}

PairSet TinyPairs(int n) {
  PairSet set;
  set.input.channels = {0, 3};
  set.input.image_width = 32;
  set.input.image_height = 16;
  set.input.spec_bins = 8;
  set.input.spec_frames = 8;
  torch::manual_seed(11);
  for (int i = 0; i < n; ++i) {
    set.keys.push_back("s/img_" + std::to_string(i));
    set.labels.push_back(i % 2);
    const torch::Tensor image = torch::randn({static_cast<int64_t>(set.image_floats())});
    const torch::Tensor spec = torch::rand({static_cast<int64_t>(set.spec_floats())}) + 0.5 * (i % 2);
    set.images.insert(set.images.end(), image.data_ptr<float>(), image.data_ptr<float>() + image.numel());
    set.spectra.insert(set.spectra.end(), spec.data_ptr<float>(), spec.data_ptr<float>() + spec.numel());
  }
  return set;
}

// A few steps on one thread: seeded, the same weights every run.
TrainOptions TinyTraining() {
  TrainOptions train;
  train.epochs = 3;
  train.batch_size = 4;
  train.threads = 1;
  return train;
}

TEST(Teacher, TrainingIsSeededAndASavedModelPredictsTheSameHeatmaps) {
  const PairSet pairs = TinyPairs(12);
  TrainOptions train = TinyTraining();
  Teacher a(pairs.input, 8, train.seed), b(pairs.input, 8, train.seed);
  const double loss_a = a.Train(pairs, train), loss_b = b.Train(pairs, train);
  EXPECT_EQ(loss_a, loss_b);
  const std::vector<cv::Mat> ha = a.Heatmaps(pairs, 1), hb = b.Heatmaps(pairs, 1);
  ASSERT_EQ(ha.size(), pairs.size());
  EXPECT_EQ(ha[0].rows, 2);
  EXPECT_EQ(ha[0].cols, 4);
  for (size_t i = 0; i < ha.size(); ++i) EXPECT_EQ(cv::norm(ha[i], hb[i], cv::NORM_INF), 0.0) << i;

  testing::ScratchDir dir;
  const std::string path = (dir.path() / "teacher.pt").string();
  a.Save(path, R"({"note":"test"})");
  const Teacher loaded = Teacher::Load(path);
  EXPECT_EQ(loaded.metadata(), R"({"note":"test"})");
  EXPECT_EQ(loaded.input().channels, pairs.input.channels);
  EXPECT_EQ(loaded.embedding(), 8);
  const std::vector<cv::Mat> hl = loaded.Heatmaps(pairs, 1);
  for (size_t i = 0; i < ha.size(); ++i) EXPECT_EQ(cv::norm(ha[i], hl[i], cv::NORM_INF), 0.0) << i;
  // Another seed, other weights.
  train.seed = 2;
  Teacher c(pairs.input, 8, train.seed);
  c.Train(pairs, train);
  EXPECT_GT(cv::norm(ha[0], c.Heatmaps(pairs, 1)[0], cv::NORM_INF), 0.0);
}

// The image encoder pads by repeating the edge (teacher_net.h): a uniform
// image gives the same features in every cell, the border's too; with
// zeros the top row and the left column differ. A file written before the
// padding was recorded ("image_padding" absent) was trained with zeros and
// is read with them.
TEST(TeacherNet, ReplicatePaddingLeavesNoBorderCueAndAnOldFileReadsWithZeros) {
  torch::manual_seed(3);
  TeacherNet replicate(2, 8), zeros(2, 8, false);
  const torch::Tensor uniform = torch::full({1, 3, 50, 150}, 0.7);
  const torch::Tensor f = replicate->ImageFeatures(uniform);
  EXPECT_LT((f - f.index({0, torch::indexing::Slice(), 3, 9}).view({1, 8, 1, 1})).abs().max().item<double>(), 1e-5);
  const torch::Tensor g = zeros->ImageFeatures(uniform);
  EXPECT_GT((g[0].select(1, 0).select(1, 0) - g[0].select(1, 3).select(1, 9)).abs().max().item<double>(), 1e-3);

  const PairSet pairs = TinyPairs(4);
  testing::ScratchDir dir;
  const std::string old = (dir.path() / "old.pt").string();
  torch::manual_seed(4);
  TeacherNet net(static_cast<int>(pairs.input.channels.size()), 8, false);
  SaveModel(old, *net, "teacher", InputJson(pairs.input, {{"embedding", 8}}), "{}");
  const Teacher loaded = Teacher::Load(old);
  const std::vector<cv::Mat> maps = loaded.Heatmaps(pairs, 1);
  torch::NoGradGuard no_grad;
  net->eval();
  const torch::Tensor images = torch::from_blob(const_cast<float*>(pairs.images.data()),
                                                {4, 3, pairs.input.image_height, pairs.input.image_width});
  const torch::Tensor spectra =
      torch::from_blob(const_cast<float*>(pairs.spectra.data()),
                       {4, static_cast<int64_t>(pairs.input.channels.size()), pairs.input.spec_bins, pairs.input.spec_frames});
  const torch::Tensor p = torch::sigmoid(net->Logits(images, spectra));
  EXPECT_NEAR(maps[2].at<float>(1, 3), p[2][1][3].item<float>(), 1e-6);
  // A value other than 0 or 1 is refused naming the file.
  const std::string odd = (dir.path() / "odd.pt").string();
  SaveModel(odd, *net, "teacher", InputJson(pairs.input, {{"embedding", 8}, {"image_padding", 7}}), "{}");
  try {
    Teacher::Load(odd);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("image_padding"), std::string::npos) << e.what();
  }
}

// Same-recording cross Negatives: seeded like the batch's, and another
// training than theirs.
TEST(Teacher, CrossNegativesFromTheOwnRecordingAreSeededAndDifferFromTheBatchs) {
  PairSet pairs = TinyPairs(12);
  for (size_t i = 0; i < pairs.size(); ++i) pairs.keys[i] = (i < 6 ? "a/" : "b/") + std::to_string(i);
  TrainOptions train = TinyTraining();
  Teacher a(pairs.input, 8, 1), b(pairs.input, 8, 1), c(pairs.input, 8, 1);
  const double la = a.Train(pairs, train), lb = b.Train(pairs, train);
  EXPECT_EQ(la, lb);
  train.same_recording_negatives = false;
  EXPECT_NE(c.Train(pairs, train), la);
}

TEST(Calibration, TheThresholdSitsInTheMiddleOfTheBestGap) {
  // Apart: the middle between the highest Negative (0.5) and the lowest Positive (2).
  EXPECT_DOUBLE_EQ(CalibrationShift({-3, 0.5, 2, 4}, {0, 0, 1, 1}), 1.25);
  // Already centred: no shift.
  EXPECT_DOUBLE_EQ(CalibrationShift({-1, 1}, {0, 1}), 0.0);
  // Every maximum below 0.5 (a training that would box nothing): a shift down.
  EXPECT_DOUBLE_EQ(CalibrationShift({-5, -4, -2, -1}, {0, 0, 1, 1}), -3.0);
  // Overlapping, sorted -2 N, 0 P, 1 N, 3 P, 4 P: the cut between 1 and 3
  // gives J = 2/3 + 1 - 1 = 2/3, the cut between -2 and 0 J = 1 + 1/2 - 1.
  EXPECT_DOUBLE_EQ(CalibrationShift({0, -2, 1, 3, 4}, {1, 0, 0, 1, 1}), 2.0);
  // Ties are one value: no threshold between equal logits.
  EXPECT_DOUBLE_EQ(CalibrationShift({1, 1, 3}, {0, 1, 1}), 2.0);
  // Nothing to separate: no shift.
  EXPECT_DOUBLE_EQ(CalibrationShift({1, 2}, {1, 1}), 0.0);
  EXPECT_DOUBLE_EQ(CalibrationShift({2, 1}, {0, 1}), 0.0);  // reversed: no cut has J > 0
  EXPECT_THROW(CalibrationShift({1}, {0, 1}), std::invalid_argument);
}

TEST(Calibration, TrainingEndsWithTheTrainingPairsSeparatedAtOneHalf) {
  const PairSet pairs = TinyPairs(24);
  TrainOptions train = TinyTraining();
  train.calibrate = false;
  Teacher raw(pairs.input, 8, train.seed);
  raw.Train(pairs, train);
  EXPECT_EQ(raw.calibration_shift(), 0.0);
  train.calibrate = true;
  Teacher calibrated(pairs.input, 8, train.seed);
  calibrated.Train(pairs, train);
  // The same training, then b moved: every heatmap shifted by the same logit.
  const std::vector<cv::Mat> a = raw.Heatmaps(pairs, 1), b = calibrated.Heatmaps(pairs, 1);
  const auto logit = [](double p) { return std::log(p / (1 - p)); };
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(logit(a[i].at<float>(0, 0)) - logit(b[i].at<float>(0, 0)), calibrated.calibration_shift(), 1e-3) << i;
  }
  // At 0.5 the calibrated maxima separate the pairs at least as well as the raw ones.
  const auto youden = [&](const std::vector<cv::Mat>& maps) {
    double tp = 0, tn = 0, p = 0, n = 0;
    for (size_t i = 0; i < maps.size(); ++i) {
      double top;
      cv::minMaxLoc(maps[i], nullptr, &top);
      (pairs.labels[i] ? p : n) += 1;
      if (pairs.labels[i]) tp += top >= 0.5;
      else tn += top < 0.5;
    }
    return tp / p + tn / n - 1;
  };
  EXPECT_GE(youden(b), youden(a));
  EXPECT_GT(youden(b), 0.0);
}

TEST(Teacher, AFileThatIsNotAModelIsAnInputErrorNamingIt) {
  testing::ScratchDir dir;
  for (const std::string& content : {std::string("not a model"), std::string("PK\x03\x04 broken zip", 17)}) {
    const std::string path = dir.Write("m.pt", content);
    try {
      Teacher::Load(path);
      FAIL() << "loaded " << content;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not an avdet teacher model"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(Teacher::Load((dir.path() / "absent.pt").string()), InputError);
}

// --shift: seeded like the rest of the training, and the images it trains on
// are moved (other weights than without it, the same on every run).
TEST(Teacher, ShiftedTrainingIsSeededAndTrainsOnMovedImages) {
  const PairSet pairs = TinyPairs(12);
  TrainOptions train = TinyTraining();
  train.shift = 3;
  train.unshifted_epochs = 0;
  Teacher a(pairs.input, 8, train.seed), b(pairs.input, 8, train.seed), plain(pairs.input, 8, train.seed);
  EXPECT_EQ(a.Train(pairs, train), b.Train(pairs, train));
  train.shift = 0;
  plain.Train(pairs, train);
  const std::vector<cv::Mat> ha = a.Heatmaps(pairs, 1), hb = b.Heatmaps(pairs, 1), hp = plain.Heatmaps(pairs, 1);
  for (size_t i = 0; i < ha.size(); ++i) EXPECT_EQ(cv::norm(ha[i], hb[i], cv::NORM_INF), 0.0) << i;
  EXPECT_GT(cv::norm(ha[0], hp[0], cv::NORM_INF), 0.0);
  // The shift starts after the unshifted epochs: with as many as there are
  // epochs, the training is the one without a shift.
  train.shift = 3;
  train.unshifted_epochs = train.epochs;
  Teacher late(pairs.input, 8, train.seed);
  late.Train(pairs, train);
  const std::vector<cv::Mat> hl = late.Heatmaps(pairs, 1);
  for (size_t i = 0; i < hl.size(); ++i) EXPECT_EQ(cv::norm(hl[i], hp[i], cv::NORM_INF), 0.0) << i;
}

// The audio-only plateau: 2 p log 2 / (2 p + n), 0 without either class.
TEST(Teacher, AudioOnlyLossIsTheBestLossWithoutTheImage) {
  EXPECT_NEAR(AudioOnlyLoss(363, 361), 2 * 363 * std::log(2.0) / (2 * 363 + 361), 1e-12);
  EXPECT_NEAR(AudioOnlyLoss(1, 0), 0.0, 0);
  EXPECT_NEAR(AudioOnlyLoss(0, 5), 0.0, 0);
  // Equal classes: two thirds of log 2.
  EXPECT_NEAR(AudioOnlyLoss(10, 10), 2.0 / 3 * std::log(2.0), 1e-12);
}

// A training judged to end on the plateau is trained again from new
// weights, at most `restarts` times, and the lowest final loss is kept;
// seeded like the rest (the same restarts give the same heatmaps).
TEST(Teacher, ATrainingOnThePlateauIsRestartedAndTheLowestLossKept) {
  const PairSet pairs = TinyPairs(12);
  TrainOptions train = TinyTraining();
  train.restarts = 2;
  train.plateau_ratio = 1e-9;  // every attempt counts as the plateau
  std::vector<int> attempts;
  Teacher a(pairs.input, 8, train.seed), b(pairs.input, 8, train.seed);
  const double loss = a.Train(pairs, train, [&](const EpochProgress& p) { attempts.push_back(p.attempt); });
  EXPECT_EQ(a.restarts(), 2);
  ASSERT_EQ(a.attempt_losses().size(), 3u);
  EXPECT_EQ(loss, *std::min_element(a.attempt_losses().begin(), a.attempt_losses().end()));
  EXPECT_EQ(a.audio_only_loss(), AudioOnlyLoss(static_cast<size_t>(pairs.positives()), pairs.size() - pairs.positives()));
  EXPECT_EQ(attempts.size(), 3u * static_cast<size_t>(train.epochs));
  EXPECT_EQ(attempts.front(), 0);
  EXPECT_EQ(attempts.back(), 2);
  EXPECT_EQ(b.Train(pairs, train), loss);
  const std::vector<cv::Mat> ha = a.Heatmaps(pairs, 1), hb = b.Heatmaps(pairs, 1);
  for (size_t i = 0; i < ha.size(); ++i) EXPECT_EQ(cv::norm(ha[i], hb[i], cv::NORM_INF), 0.0) << i;
  // Attempt 0 is the training without restarts.
  train.restarts = 0;
  Teacher once(pairs.input, 8, train.seed);
  EXPECT_EQ(once.Train(pairs, train), a.attempt_losses().front());
  EXPECT_EQ(once.restarts(), 0);
  // Without cross Negatives there is no plateau to judge: one attempt.
  train.restarts = 2;
  train.cross_negatives = false;
  Teacher plain(pairs.input, 8, train.seed);
  plain.Train(pairs, train);
  EXPECT_EQ(plain.restarts(), 0);
  EXPECT_EQ(plain.audio_only_loss(), 0.0);
}

TEST(Teacher, OptionsAreCheckedBeforeTraining) {
  const PairSet pairs = TinyPairs(4);
  Teacher t(pairs.input, 8, 1);
  TrainOptions bad;
  bad.epochs = 0;
  EXPECT_THROW(t.Train(pairs, bad), std::invalid_argument);
  bad = {};
  bad.shift = 65;
  EXPECT_THROW(t.Train(pairs, bad), std::invalid_argument);
  bad = {};
  bad.unshifted_epochs = -1;
  EXPECT_THROW(t.Train(pairs, bad), std::invalid_argument);
  bad = {};
  bad.restarts = 11;
  EXPECT_THROW(t.Train(pairs, bad), std::invalid_argument);
  bad = {};
  bad.plateau_ratio = 0;
  EXPECT_THROW(t.Train(pairs, bad), std::invalid_argument);
  PairSet other = pairs;
  other.input.channels = {0};
  EXPECT_THROW(t.Train(other, TrainOptions{}), std::invalid_argument);
  InputOptions in;
  in.image_width = 100000;
  EXPECT_THROW(Teacher(in, 8, 1), std::invalid_argument);
  std::string error;
  EXPECT_FALSE(in.IsValid(&error));
  EXPECT_NE(error.find("image size"), std::string::npos);
  EXPECT_FALSE(in.IsValid(nullptr));
}

}  // namespace
}  // namespace avdet::models

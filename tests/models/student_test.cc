// The student's network, focal loss, targets and model file
// (models/student_net.h, models/student.h).
#include "avdet/models/student.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/models/student_net.h"
#include "avdet/models/torch_util.h"
#include "test_util.h"

namespace avdet::models {
namespace {

TEST(StudentNet, MapsSpectraOrImagesToAGridOfCells) {
  torch::manual_seed(1);
  StudentNet audio(6, 4, 12);
  EXPECT_EQ(audio->forward(torch::rand({2, 6, 64, 32})).sizes(), torch::IntArrayRef({2, 4, 12, 5}));
  StudentNet image(3, 2, 3);
  EXPECT_EQ(image->forward(torch::randn({1, 3, 50, 150})).sizes(), torch::IntArrayRef({1, 2, 3, 5}));
}

TEST(StudentNet, EveryWeightGetsAGradient) {
  torch::manual_seed(2);
  StudentNet net(2, 4, 12);
  const torch::Tensor y = net->forward(torch::rand({3, 2, 64, 32}));
  torch::Tensor obj = torch::zeros({3, 4, 12});
  obj[0][1][5] = 1;
  const torch::Tensor boxes = torch::full({3, 4, 12, 4}, 0.5);
  StudentLoss(y, obj, boxes).backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

// The sum of every weight: equal for two nets drawn from one seed.
double WeightSum(StudentNet& net) {
  double sum = 0;
  for (const torch::Tensor& p : net->parameters()) sum += p.to(torch::kFloat64).sum().item<double>();
  return sum;
}

TEST(Seeded, NetsBuiltOnManyThreadsAtOnceDrawTheirOwnSeedsWeights) {
  StudentNet five = Seeded(5, [] { return StudentNet(6, 4, 12); });
  StudentNet six = Seeded(6, [] { return StudentNet(6, 4, 12); });
  const double alone[2] = {WeightSum(five), WeightSum(six)};
  ASSERT_NE(alone[0], alone[1]);
  for (int round = 0; round < 5; ++round) {
    std::vector<double> sums(8);
    std::vector<std::thread> threads;
    for (size_t i = 0; i < sums.size(); ++i) {
      threads.emplace_back([&sums, i] {
        StudentNet net = Seeded(5 + i % 2, [] { return StudentNet(6, 4, 12); });
        sums[i] = WeightSum(net);
      });
    }
    for (std::thread& t : threads) t.join();
    for (size_t i = 0; i < sums.size(); ++i) EXPECT_EQ(sums[i], alone[i % 2]) << "round " << round << ", thread " << i;
  }
}

TEST(FocalLoss, IsLinsFormulaOnAHandComputedExample) {
  // Logits 2 (target 1), -1 (target 0), 0.5 (target 0).
  const torch::Tensor logits = torch::tensor({2.0, -1.0, 0.5});
  const torch::Tensor targets = torch::tensor({1.0, 0.0, 0.0});
  auto sig = [](double z) { return 1 / (1 + std::exp(-z)); };
  const double p0 = sig(2.0), p1 = sig(-1.0), p2 = sig(0.5);
  const double expected = -0.25 * std::pow(1 - p0, 2) * std::log(p0) - 0.75 * std::pow(p1, 2) * std::log(1 - p1) -
                          0.75 * std::pow(p2, 2) * std::log(1 - p2);
  EXPECT_NEAR(FocalLoss(logits, targets).item<double>(), expected, 1e-6);
  // gamma = 0, alpha = 0.5: half the binary cross-entropy.
  const double bce = -(std::log(p0) + std::log(1 - p1) + std::log(1 - p2));
  EXPECT_NEAR(FocalLoss(logits, targets, 0.0, 0.5).item<double>(), bce / 2, 1e-6);
  // Easy examples cost far less than with the cross-entropy.
  EXPECT_LT(FocalLoss(torch::tensor({-6.0}), torch::tensor({0.0})).item<double>(),
            1e-3 * -std::log(1 - sig(-6.0)));
}

TEST(StudentLoss, NormalisesByThePositiveCellsAndRegressesOnlyThere) {
  const torch::Tensor out = torch::zeros({1, 1, 2, 5});  // every logit 0: p = 0.5, boxes 0.5
  torch::Tensor obj = torch::zeros({1, 1, 2});
  obj[0][0][1] = 1;
  torch::Tensor boxes = torch::zeros({1, 1, 2, 4});
  boxes[0][0][1] = torch::tensor({0.5, 0.5, 0.25, 0.75});
  boxes[0][0][0] = torch::tensor({9.0, 9.0, 9.0, 9.0});  // not a positive cell: ignored
  const double focal = 0.25 * 0.25 * std::log(2.0) + 0.75 * 0.25 * std::log(2.0);
  const double l1 = (0 + 0 + 0.25 + 0.25) / 4;
  EXPECT_NEAR(StudentLoss(out, obj, boxes).item<double>(), focal / 1 + l1, 1e-6);
}

PairSet Frames(int n) {
  PairSet set;
  set.input.channels = {0};
  set.input.spec_bins = 16;
  set.input.spec_frames = 16;
  torch::manual_seed(4);
  for (int i = 0; i < n; ++i) {
    set.keys.push_back("s/img_" + std::to_string(i));
    set.widths.push_back(1200);
    set.heights.push_back(400);
    // The spectrogram says where the box is: bright rows for the left half.
    torch::Tensor spec = torch::rand({16, 16}) * 0.1;
    if (i % 2 == 0) spec.index_put_({torch::indexing::Slice(0, 8)}, 1.0);
    set.spectra.insert(set.spectra.end(), spec.data_ptr<float>(), spec.data_ptr<float>() + spec.numel());
  }
  return set;
}

TEST(Student, LearnsWhereTheBoxesAreAndASavedModelPredictsTheSame) {
  const PairSet frames = Frames(32);
  std::vector<std::vector<Box>> boxes(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    boxes[i].push_back(i % 2 == 0 ? Box{150, 150, 100, 40} : Box{950, 150, 100, 40});
  }
  StudentOptions options;
  TrainOptions train;
  train.epochs = 60;
  train.batch_size = 8;
  train.threads = 1;
  Student a(frames.input, options, 1), b(frames.input, options, 1);
  std::vector<EpochProgress> epochs;
  const double la = a.Train(frames, boxes, train, [&](const EpochProgress& p) { epochs.push_back(p); });
  const double lb = b.Train(frames, boxes, train);
  EXPECT_EQ(la, lb);
  // One progress report per epoch, in order, the last one's loss returned.
  ASSERT_EQ(epochs.size(), static_cast<size_t>(train.epochs));
  for (size_t i = 0; i < epochs.size(); ++i) {
    EXPECT_EQ(epochs[i].epoch, static_cast<int>(i) + 1);
    EXPECT_EQ(epochs[i].epochs, train.epochs);
    EXPECT_EQ(epochs[i].attempt, 0);
  }
  EXPECT_EQ(epochs.back().loss, la);
  StudentPredictOptions predict;
  predict.min_score = 0.3;
  const std::vector<std::vector<Detection>> pa = a.Predict(frames, predict, 1);
  ASSERT_EQ(pa.size(), frames.size());
  int right = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    if (pa[i].empty()) continue;
    const Box& top = pa[i][0].box;  // NMSBoxes keeps the best first
    const Box& want = boxes[i][0];
    right += std::abs(top.CenterX() - want.CenterX()) < 100 && std::abs(top.CenterY() - want.CenterY()) < 100;
  }
  EXPECT_GE(right, 28) << "of 32";

  testing::ScratchDir dir;
  const std::string path = (dir.path() / "student.pt").string();
  a.Save(path, "{}");
  const Student loaded = Student::Load(path);
  EXPECT_EQ(loaded.options().grid_rows, 4);
  EXPECT_EQ(loaded.options().grid_cols, 12);
  const std::vector<std::vector<Detection>> pl = loaded.Predict(frames, predict, 1);
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].size(), pl[i].size()) << i;
    for (size_t k = 0; k < pa[i].size(); ++k) {
      EXPECT_EQ(pa[i][k].box.x, pl[i][k].box.x);
      EXPECT_EQ(pa[i][k].score, pl[i][k].score);
    }
  }
  // A teacher file is not a student.
  Teacher teacher(frames.input, 4, 1);
  const std::string t = (dir.path() / "teacher.pt").string();
  teacher.Save(t, "{}");
  EXPECT_EQ(ModelKind(t), "teacher");
  try {
    Student::Load(t);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a teacher model, where a student model was expected"), std::string::npos)
        << e.what();
  }
}

TEST(F1Threshold, IsTheMiddleOfTheGapBelowTheBestCut) {
  // Cuts: {3} F1 2/3, {3,2} 1/2, {3,2,1} 4/5, all 2/3: the third, between 1 and 0.
  EXPECT_DOUBLE_EQ(F1Threshold({3, 2, 1, 0}, {1, 0, 1, 0}), 0.5);
  // Two more positives that no logit found: the same cut, lower F1.
  EXPECT_DOUBLE_EQ(F1Threshold({3, 2, 1, 0}, {1, 0, 1, 0}, 4), 0.5);
  // Ties are one cut; every logit positive: the next taken 1 below the lowest.
  EXPECT_DOUBLE_EQ(F1Threshold({2, 2, 1}, {1, 1, 1}), 0.5);
  EXPECT_DOUBLE_EQ(F1Threshold({}, {}), 0.0);
  EXPECT_DOUBLE_EQ(F1Threshold({1, 2}, {0, 0}), 0.0);
  EXPECT_THROW(F1Threshold({1}, {1, 0}), std::invalid_argument);
  EXPECT_THROW(F1Threshold({std::nan("")}, {1}), std::invalid_argument);
}

// The image student's spatial head: the same grid, per-cell weights shared;
// a file without "spatial_head" (written before it) holds the flat head.
TEST(Student, TheImageInputGetsTheSpatialHeadAndOldFilesTheFlatOne) {
  StudentNet spatial(3, 4, 12, true);
  EXPECT_EQ(spatial->forward(torch::randn({2, 3, 50, 150})).sizes(), torch::IntArrayRef({2, 4, 12, 5}));
  EXPECT_EQ(spatial->ObjectnessBias().numel(), 1);
  StudentNet flat(3, 4, 12);
  EXPECT_EQ(flat->ObjectnessBias().numel(), 48);
  const PairSet frames = Frames(2);
  StudentOptions image;
  image.input = StudentInput::kImage;
  EXPECT_EQ(Student(frames.input, image, 1).options().head, StudentHead::kSpatial);
  EXPECT_EQ(Student(frames.input, StudentOptions{}, 1).options().head, StudentHead::kFlat);
  testing::ScratchDir dir;
  const std::string old = (dir.path() / "old.pt").string();
  SaveModel(old, *flat, "student",
            InputJson(frames.input, {{"image_input", 1}, {"grid_rows", 4}, {"grid_cols", 12}}), "{}");
  EXPECT_EQ(Student::Load(old).options().head, StudentHead::kFlat);
}

TEST(Student, InputsMustMatch) {
  const PairSet frames = Frames(2);
  Student s(frames.input, StudentOptions{}, 1);
  EXPECT_THROW(s.Train(frames, {{}}, TrainOptions{}), std::invalid_argument);  // one list per frame
  PairSet no_spectra = frames;
  no_spectra.spectra.clear();
  EXPECT_THROW(s.Predict(no_spectra, StudentPredictOptions{}), std::invalid_argument);
  StudentOptions bad;
  bad.grid_rows = 0;
  EXPECT_FALSE(bad.IsValid(nullptr));
  StudentPredictOptions bad_predict;
  bad_predict.nms_iou = 0;
  std::string error;
  EXPECT_FALSE(bad_predict.IsValid(&error));
  EXPECT_NE(error.find("NMS"), std::string::npos);
}

}  // namespace
}  // namespace avdet::models

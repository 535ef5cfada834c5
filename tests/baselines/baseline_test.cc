// The baselines on images of known motion, their inputs, and the YOLO
// decoder with a small ONNX model the test writes itself.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <filesystem>
#include <fstream>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/components.h"
#include "avdet/baselines/detector.h"
#include "avdet/baselines/flow.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/baselines/framediff.h"
#include "avdet/baselines/heatmap.h"
#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet::baselines {
namespace {

namespace fs = std::filesystem;

// A textured background with a textured 100 x 40 block at x.
cv::Mat Scene(int block_x, int shift_background = 0) {
  cv::Mat img(200, 400, CV_8UC3);
  cv::RNG rng(1);
  cv::Mat noise(200, 480, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 60, 120);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.5);
  noise(cv::Rect(40 - shift_background, 0, 400, 200)).copyTo(img);
  // The block: vertical stripes of 8 px, bright and dark, so its inside
  // changes as it moves (as a vehicle's side with its details does).
  cv::Mat block(40, 100, CV_8UC3);
  for (int x = 0; x < 100; ++x) block.col(x).setTo((x / 8) % 2 ? cv::Scalar(250, 250, 250) : cv::Scalar(140, 140, 140));
  block.copyTo(img(cv::Rect(block_x, 80, 100, 40)));
  return img;
}

// Two blobs fused by a thin bridge are cut apart at the bridge; one blob
// (a long box) is left whole.
TEST(Components, FusedBlobsAreCutAlongTheirValley) {
  cv::Mat mask = cv::Mat::zeros(60, 160, CV_8U);
  cv::rectangle(mask, cv::Rect(10, 10, 40, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(90, 15, 50, 35), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(50, 25, 40, 6), cv::Scalar(255), cv::FILLED);  // the bridge
  EXPECT_EQ(ComponentsToBoxes(mask, mask, 10).size(), 1u);
  std::vector<Detection> parts = ComponentsToBoxes(SplitAlongValleys(mask, 0.5), mask, 10);
  ASSERT_EQ(parts.size(), 2u);
  std::sort(parts.begin(), parts.end(), [](const Detection& a, const Detection& b) { return a.box.x < b.box.x; });
  EXPECT_EQ(parts[0].box.x, 10);
  EXPECT_NEAR(parts[0].box.w, 60, 21);  // the bridge goes to its nearer blob
  EXPECT_NEAR(parts[1].box.x + parts[1].box.w, 140, 1);
  EXPECT_NEAR(parts[1].box.y, 15, 1);
  cv::Mat bar = cv::Mat::zeros(60, 160, CV_8U);
  cv::rectangle(bar, cv::Rect(10, 20, 140, 20), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(ComponentsToBoxes(SplitAlongValleys(bar, 0.5), bar, 10).size(), 1u);
  EXPECT_EQ(cv::countNonZero(SplitAlongValleys(mask, 0) != mask), 0);
}

TEST(FrameDiff, BoxesTheMovingBlockByTheUnionOfItsPositions) {
  const std::vector<Detection> boxes = FrameDiffBoxes(Scene(100), Scene(120), FrameDiffOptions{});
  ASSERT_EQ(boxes.size(), 1u);
  // The block spans x 100..200 then 120..220: the difference covers 100..220.
  EXPECT_NEAR(boxes[0].box.x, 100, 4);
  EXPECT_NEAR(boxes[0].box.Right(), 220, 4);
  EXPECT_NEAR(boxes[0].box.y, 80, 4);
  EXPECT_NEAR(boxes[0].box.Bottom(), 120, 4);
  EXPECT_GT(boxes[0].score, 0);
  // No motion, no box.
  EXPECT_TRUE(FrameDiffBoxes(Scene(100), Scene(100), FrameDiffOptions{}).empty());
}

TEST(Flow, DisTracksTheBlockAndCameraMotionIsRemoved) {
  FlowOptions options;
  const cv::Mat flow = ComputeFlow(Scene(100), Scene(115), options);
  // Inside the block the flow is about (15, 0).
  const cv::Vec2f inside = flow.at<cv::Vec2f>(100, 170);
  EXPECT_NEAR(inside[0], 15, 2);
  EXPECT_NEAR(inside[1], 0, 2);
  const auto boxes = FlowBoxes(FlowMagnitude(flow, options), options);
  ASSERT_GE(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].box.CenterY(), 100, 10);
  // A camera panning by 6 px moves everything; the residual leaves the block.
  const cv::Mat panned = ComputeFlow(Scene(100, 0), Scene(121, 6), options);
  options.compensate_camera = true;
  const cv::Mat residual = FlowMagnitude(panned, options);
  EXPECT_LT(residual.at<float>(30, 350), 1.0);   // background: compensated
  EXPECT_GT(residual.at<float>(100, 170), 8.0);  // the block: 15 px against the background
}

// Flow is computed at 400 rows, enlarging low frames, but never past
// kMaxFlowWorkPixels: a strip of 12 rows would otherwise grow to 400 x
// 666,667 pixels.
TEST(Flow, ALowStripIsNotEnlargedPastTheBound) {
  cv::Mat a(12, 20000, CV_8UC3), b;
  cv::RNG rng(4);
  rng.fill(a, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(a, a, cv::Size(5, 5), 1.5);
  const cv::Matx23d shift(1, 0, 2, 0, 1, 0);
  cv::warpAffine(a, b, shift, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const cv::Mat flow = ComputeFlow(a, b, FlowOptions{});
  ASSERT_EQ(flow.size(), a.size());
  ASSERT_EQ(flow.type(), CV_32FC2);
}

TEST(Flow, FloFilesRoundTripAndCorruptOnesFail) {
  testing::ScratchDir dir;
  cv::Mat flow(3, 4, CV_32FC2, cv::Scalar(1.5f, -2.0f));
  const std::string path = (dir.path() / "a.flo").string();
  WriteFloMat(path, flow);
  const cv::Mat back = ReadFloMat(path);
  EXPECT_EQ(cv::norm(back, flow, cv::NORM_INF), 0.0);
  EXPECT_THROW(ReadFloMat(dir.Write("bad.flo", "not a flow file at all")), InputError);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  try {
    ReadFloMat(dir.Write("short.flo", bytes.substr(0, bytes.size() - 8)));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
}

TEST(Flow, FieldsOfAFewPixelsStillGiveBoxes) {
  // A field one pixel high at the default working scale (0.5) once made the
  // scaled magnitude empty (found by flo_fuzzer).
  FlowOptions options;
  options.min_area = 1;
  for (const cv::Size size : {cv::Size(4, 1), cv::Size(1, 1), cv::Size(1, 7)}) {
    const cv::Mat flow(size, CV_32FC2, cv::Scalar(9.0f, 0.0f));
    const auto boxes = FlowBoxes(FlowMagnitude(flow, options), options);
    ASSERT_EQ(boxes.size(), 1u) << size;
    EXPECT_GT(boxes[0].box.w, 0) << size;
  }
}

// A .npy file of float32 values.
std::string WriteNpy(const testing::ScratchDir& dir, const std::string& name, const cv::Mat& m) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(m.rows) + ", " +
                       std::to_string(m.cols) + "), }";
  while ((10 + header.size() + 1) % 64) header += ' ';
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  bytes.append(reinterpret_cast<const char*>(&len), 2);
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(m.data), m.total() * 4);
  return dir.Write(name, bytes);
}

TEST(Heatmap, RegionsToBoxesScaledToTheImage) {
  testing::ScratchDir dir;
  // A 10 x 20 heatmap with two blobs; the image is 10 times larger.
  cv::Mat h(10, 20, CV_32F, cv::Scalar(0.1f));
  h(cv::Rect(2, 2, 4, 3)).setTo(0.8f);
  h.at<float>(3, 3) = 0.95f;
  h(cv::Rect(12, 5, 5, 4)).setTo(0.6f);
  const cv::Mat read = ReadHeatmap(WriteNpy(dir, "h.npy", h));
  EXPECT_EQ(cv::norm(read, h, cv::NORM_INF), 0.0);
  HeatmapOptions options;
  options.dir = dir.path().string();
  auto boxes = HeatmapBoxes(read, cv::Size(200, 100), options);
  ASSERT_EQ(boxes.size(), 2u);
  std::sort(boxes.begin(), boxes.end(), [](const Detection& a, const Detection& b) { return a.box.x < b.box.x; });
  EXPECT_NEAR(boxes[0].box.x, 20, 6);
  EXPECT_NEAR(boxes[0].box.w, 40, 10);
  EXPECT_NEAR(boxes[0].score, 0.95, 0.05);  // the region's maximum
  EXPECT_NEAR(boxes[1].score, 0.6, 1e-6);
  // 8- and 16-bit PNGs scale to [0, 1].
  cv::Mat h8;
  h.convertTo(h8, CV_8U, 255);
  cv::imwrite((dir.path() / "h8.png").string(), h8);
  EXPECT_NEAR(ReadHeatmap((dir.path() / "h8.png").string()).at<float>(3, 3), 0.95, 0.01);
  cv::Mat h16;
  h.convertTo(h16, CV_16U, 65535);
  cv::imwrite((dir.path() / "h16.png").string(), h16);
  EXPECT_NEAR(ReadHeatmap((dir.path() / "h16.png").string()).at<float>(3, 3), 0.95, 1e-4);
  // A float TIFF holds the values as they are.
  cv::imwrite((dir.path() / "hf.tiff").string(), h);
  EXPECT_EQ(cv::norm(ReadHeatmap((dir.path() / "hf.tiff").string()), h, cv::NORM_INF), 0.0);
  EXPECT_EQ(FindHeatmap(dir.path().string(), "h"), (dir.path() / "h.npy").string());
  EXPECT_THROW(FindHeatmap(dir.path().string(), "missing"), InputError);
  EXPECT_THROW(ReadHeatmap(dir.Write("bad.npy", "\x93NUMPY garbage")), InputError);
}

// ---- YOLO decoding and a tiny ONNX model ---------------------------------

// Protocol buffers wire format, enough for an ONNX ModelProto.
std::string Varint(uint64_t v) {
  std::string s;
  do {
    uint8_t b = v & 0x7f;
    v >>= 7;
    if (v) b |= 0x80;
    s.push_back(static_cast<char>(b));
  } while (v);
  return s;
}
std::string Field(int number, const std::string& bytes) { return Varint(static_cast<uint64_t>(number) << 3 | 2) + Varint(bytes.size()) + bytes; }
std::string FieldInt(int number, uint64_t v) { return Varint(static_cast<uint64_t>(number) << 3) + Varint(v); }

std::string Tensor(const std::string& name, const std::vector<int64_t>& dims, int type, const std::string& raw) {
  std::string t;
  for (int64_t d : dims) t += FieldInt(1, static_cast<uint64_t>(d));
  t += FieldInt(2, static_cast<uint64_t>(type)) + Field(8, name) + Field(9, raw);
  return t;
}
std::string ValueInfo(const std::string& name, const std::vector<int64_t>& dims) {
  std::string shape;
  for (int64_t d : dims) shape += Field(1, FieldInt(1, static_cast<uint64_t>(d)));
  return Field(1, name) + Field(2, Field(1, FieldInt(1, 1) + Field(2, shape)));
}
std::string Node(const std::vector<std::string>& in, const std::string& out, const std::string& op,
                 const std::string& attributes = "") {
  std::string n;
  for (const auto& i : in) n += Field(1, i);
  return n + Field(2, out) + Field(3, out + "_node") + Field(4, op) + attributes;
}
// An INTS attribute.
std::string Ints(const std::string& name, const std::vector<int64_t>& v) {
  std::string a = Field(1, name);
  for (int64_t x : v) a += FieldInt(8, static_cast<uint64_t>(x));
  return Field(5, a + FieldInt(20, 7));
}

// A model of input (1, 3, 8, 8) whose output (1, rows, cols) is `values`,
// whatever the image: a Conv with zero weights and the values as bias,
// reshaped.
std::string ConstantYoloModel(const std::vector<float>& values, int rows, int cols) {
  const int k = rows * cols;
  const std::string weights(static_cast<size_t>(k) * 3 * 8 * 8 * 4, '\0');
  const std::string bias(reinterpret_cast<const char*>(values.data()), values.size() * 4);
  const int64_t shape[3] = {1, rows, cols};
  const std::string shape_raw(reinterpret_cast<const char*>(shape), sizeof(shape));
  const std::string graph =
      Field(1, Node({"images", "W", "B"}, "conv", "Conv", Ints("kernel_shape", {8, 8}))) +
      Field(1, Node({"conv", "S"}, "output", "Reshape")) +
          Field(2, "tiny") + Field(5, Tensor("W", {k, 3, 8, 8}, 1, weights)) + Field(5, Tensor("B", {k}, 1, bias)) +
          Field(5, Tensor("S", {3}, 7, shape_raw)) + Field(11, ValueInfo("images", {1, 3, 8, 8})) +
          Field(12, ValueInfo("output", {1, rows, cols}));
  return FieldInt(1, 7) + Field(8, Field(1, "") + FieldInt(2, 11)) + Field(7, graph);
}

// One YOLOv5 row: a car (class 2) at (cx, cy, w, h) in input pixels.
std::vector<float> V5Row(float cx, float cy, float w, float h, float objectness, int cls, float score) {
  std::vector<float> r(85, 0.0f);
  r[0] = cx, r[1] = cy, r[2] = w, r[3] = h, r[4] = objectness;
  r[static_cast<size_t>(5 + cls)] = score;
  return r;
}

TEST(Detector, DecodesTheThreeYoloLayouts) {
  DetectorOptions options;
  options.model = "m.onnx";
  // v5: a car, a person (class 0, dropped), a weak car (dropped), a duplicate car (suppressed).
  std::vector<float> v5;
  for (const auto& r : {V5Row(100, 50, 40, 20, 0.9f, 2, 0.9f), V5Row(300, 50, 40, 20, 0.9f, 0, 0.9f),
                        V5Row(200, 50, 40, 20, 0.2f, 2, 0.5f), V5Row(102, 51, 40, 20, 0.8f, 2, 0.8f)}) {
    v5.insert(v5.end(), r.begin(), r.end());
  }
  const int sizes[3] = {1, 4, 85};
  cv::Mat out(3, sizes, CV_32F, v5.data());
  // Letterbox: scale 0.5, 10 px of padding on top.
  const auto boxes = DecodeYolo(out, 0.5, 0, 10, options, "m.onnx");
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].score, 0.81, 1e-6);
  EXPECT_NEAR(boxes[0].box.x, (100 - 20) / 0.5, 1e-9);
  EXPECT_NEAR(boxes[0].box.y, (50 - 10) / 0.5 - 20, 1e-9);
  EXPECT_NEAR(boxes[0].box.w, 80, 1e-9);
  // v8, transposed (1, 84, N): one bus (class 5).
  std::vector<float> v8(84 * 3, 0.0f);
  auto set = [&](int attr, int n, float v) { v8[static_cast<size_t>(attr * 3 + n)] = v; };
  set(0, 1, 64), set(1, 1, 32), set(2, 1, 16), set(3, 1, 8), set(4 + 5, 1, 0.7f);
  const int s8[3] = {1, 84, 3};
  const auto b8 = DecodeYolo(cv::Mat(3, s8, CV_32F, v8.data()), 1.0, 0, 0, options, "m.onnx");
  ASSERT_EQ(b8.size(), 1u);
  EXPECT_NEAR(b8[0].box.x, 56, 1e-9);
  EXPECT_NEAR(b8[0].score, 0.7, 1e-6);
  // An unknown layout is an error naming the model.
  const int bad[3] = {1, 7, 9};
  std::vector<float> junk(63, 0.0f);
  try {
    DecodeYolo(cv::Mat(3, bad, CV_32F, junk.data()), 1.0, 0, 0, options, "m.onnx");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.onnx"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("(1, 7, 9)"), std::string::npos);
  }
}

TEST(Detector, RunsATinyOnnxModelThroughOpenCvDnn) {
  testing::ScratchDir dir;
  // Two candidates: a truck (class 7) at (4, 4, 4, 2) in the 8 x 8 input, and a person.
  std::vector<float> values;
  for (const auto& r : {V5Row(4, 4, 4, 2, 0.9f, 7, 1.0f), V5Row(2, 2, 2, 2, 0.9f, 0, 1.0f)}) {
    values.insert(values.end(), r.begin(), r.end());
  }
  const std::string model = dir.Write("tiny.onnx", ConstantYoloModel(values, 2, 85));
  DetectorOptions options;
  options.model = model;
  options.input_size = 8;
  Detector detector(options);
  // An 80 x 40 image: scale 0.1, padded by 2 rows top and bottom in the 8 x 8 input.
  const cv::Mat image(40, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto boxes = detector.Detect(image, "k");
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].score, 0.9, 1e-5);
  EXPECT_NEAR(boxes[0].box.x, (4 - 2) / 0.1, 1e-3);
  EXPECT_NEAR(boxes[0].box.y, (4 - 2) / 0.1 - 10, 1e-3);
  EXPECT_NEAR(boxes[0].box.w, 40, 1e-3);
  EXPECT_NEAR(boxes[0].box.h, 20, 1e-3);
  // A model with an output the decoder does not know fails with its name.
  const std::string odd = dir.Write("odd.onnx", ConstantYoloModel(std::vector<float>(2 * 9, 0.5f), 2, 9));
  DetectorOptions o2 = options;
  o2.model = odd;
  Detector d2(o2);
  EXPECT_THROW(d2.Detect(image, "k"), InputError);
}

// ---- frame plans, detector+flow ------------------------------------------

// An empty dataset layout of one scene, s1, under `root`: the folders of
// its full sequence and of its test images.
std::pair<fs::path, fs::path> MakeLayout(const fs::path& root) {
  const fs::path seq = root / "train" / "s1" / "eval" / "cam0_rectified";
  const fs::path test = root / "test" / "s1";
  fs::create_directories(seq);
  fs::create_directories(test);
  return {seq, test};
}

TEST(FramePlan, DatasetPairsTestImagesWithTheirPredecessors) {
  testing::ScratchDir dir;
  const std::pair<fs::path, fs::path> layout = MakeLayout(dir.path());
  const fs::path& seq = layout.first;
  const fs::path& test = layout.second;
  for (int n : {0, 1, 2, 4, 5}) {
    cv::imwrite((seq / ("img_0000" + std::to_string(n) + "_" + std::to_string(1000 + 200 * n) + ".jpg")).string(), Scene(100 + n));
  }
  cv::imwrite((test / "img_00005_2000.jpg").string(), Scene(105));
  cv::imwrite((test / "img_00002_1400.jpg").string(), Scene(102));
  const FramePlan plan = PlanDataset(dir.path().string());
  ASSERT_EQ(plan.pairs.size(), 2u);
  EXPECT_EQ(plan.pairs[0].key, "s1/img_00002_1400");
  EXPECT_NE(plan.pairs[0].previous_ref.find("img_00001_1200"), std::string::npos);
  EXPECT_NE(plan.pairs[1].previous_ref.find("img_00004_1800"), std::string::npos);  // 3 is missing: the largest below
  EXPECT_EQ(PlanDataset(dir.path().string(), {"s1/img_00005_2000"}).pairs.size(), 1u);
  // A test image with no earlier frame gets no boxes, and is reported.
  cv::imwrite((test / "img_00000_1000.jpg").string(), Scene(100));
  const FramePlan with_first = PlanDataset(dir.path().string());
  EXPECT_EQ(with_first.pairs.size(), 2u);
  EXPECT_EQ(with_first.skipped, (std::vector<std::string>{"s1/img_00000_1000"}));
  // A single-frame baseline plans it, with no predecessor.
  const FramePlan detector = PlanDataset(dir.path().string(), {}, /*with_first=*/true);
  EXPECT_EQ(detector.pairs.size(), 3u);
  EXPECT_TRUE(detector.skipped.empty());
  // An annotated test image whose image is missing stops the run.
  std::ofstream(test / "img_00004_1800.xml") << "<annotation/>";
  try {
    PlanDataset(dir.path().string());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (test / "img_00004_1800.xml").string());
    EXPECT_THAT(e.what(), ::testing::HasSubstr("test image img_00004_1800.jpg is missing"));
  }
}

TEST(FramePlan, TheGapIsInSecondsAtTheSourcesRate) {
  // The dataset layout: 5 Hz, millisecond timestamps (13 digits).
  testing::ScratchDir dir;
  const std::pair<fs::path, fs::path> layout = MakeLayout(dir.path());
  const fs::path& seq = layout.first;
  const fs::path& test = layout.second;
  auto stem = [](int n) { return "img_0000" + std::to_string(n) + "_" + std::to_string(1600000000000LL + 200 * n); };
  for (int n = 0; n < 8; ++n) cv::imwrite((seq / (stem(n) + ".png")).string(), Scene(100 + n));
  cv::imwrite((test / (stem(6) + ".png")).string(), Scene(106));
  auto partner = [&](double gap_s, int gap_frames) {
    FrameSource source;
    source.dataset = dir.path().string();
    source.gap_s = gap_s;
    source.gap_frames = gap_frames;
    const FramePlan plan = PlanFrames(source, false);
    EXPECT_EQ(plan.pairs.size(), 1u);
    return fs::path(plan.pairs[0].previous_ref).stem().string();
  };
  EXPECT_EQ(partner(0.1, 0), stem(5));  // the default: 0.2 s back is at least 0.1 s
  EXPECT_EQ(partner(0, 0), stem(5));
  EXPECT_EQ(partner(0.5, 0), stem(3));  // 0.6 s back: the latest at least 0.5 s back
  EXPECT_EQ(partner(100, 0), stem(0));  // none far enough back: the earliest
  EXPECT_EQ(partner(0.5, 2), stem(4));  // frames override seconds
  // bgsub learns every frame before the test image.
  FramePlan plan = PlanDataset(dir.path().string(), {}, false, 0.5);
  EXPECT_EQ(plan.pairs[0].between_refs.size(), 6u);

  // A directory: consecutive frames unless its rate is given.
  testing::ScratchDir frames;
  for (int i = 0; i < 10; ++i) cv::imwrite((frames.path() / ("f" + std::to_string(i) + ".png")).string(), Scene(100 + i));
  FrameSource source;
  source.frames = frames.path().string();
  EXPECT_EQ(fs::path(PlanFrames(source, false).pairs[8].previous_ref).stem().string(), "f8");
  source.fps = 30;  // 0.1 s: 3 frames
  const FramePlan at30 = PlanFrames(source, false);
  EXPECT_EQ(fs::path(at30.pairs[8].previous_ref).stem().string(), "f6");
  EXPECT_EQ(fs::path(at30.pairs[0].previous_ref).stem().string(), "f0");  // the first frames: the earliest
  source.fps = 25;  // 2.5 frames: the latest frame at least 0.1 s back is 3 back
  EXPECT_EQ(fs::path(PlanFrames(source, false).pairs[8].previous_ref).stem().string(), "f6");
  source.fps = 20;  // exactly 2 frames
  EXPECT_EQ(fs::path(PlanFrames(source, false).pairs[8].previous_ref).stem().string(), "f7");
  source.fps = 29.97;  // 2.997 frames: 3 back is 0.1001 s
  EXPECT_EQ(fs::path(PlanFrames(source, false).pairs[8].previous_ref).stem().string(), "f6");
  source.gap_s = -1;
  std::string error;
  EXPECT_FALSE(source.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("--frame-gap"));
}

TEST(FramePlan, DirectoryOrderAndBadFrames) {
  testing::ScratchDir dir;
  cv::imwrite((dir.path() / "frame_10.png").string(), Scene(110));
  cv::imwrite((dir.path() / "frame_9.png").string(), Scene(109));
  cv::imwrite((dir.path() / "frame_11.png").string(), Scene(111));
  const FramePlan plan = PlanDirectory(dir.path().string());
  ASSERT_EQ(plan.pairs.size(), 2u);
  EXPECT_EQ(plan.pairs[0].key, "frame_10");  // by number: 9, 10, 11
  EXPECT_NE(plan.pairs[0].previous_ref.find("frame_9"), std::string::npos);
  BaselineOptions options;
  EXPECT_EQ(RunBaseline(plan, options).keys.size(), 2u);
  // A frame of another size, then an unreadable one.
  cv::imwrite((dir.path() / "frame_12.png").string(), cv::Mat(50, 50, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(RunBaseline(PlanDirectory(dir.path().string()), options), InputError);
  fs::remove(dir.path() / "frame_12.png");
  dir.Write("frame_13.png", "not a png");
  try {
    RunBaseline(PlanDirectory(dir.path().string()), options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_13.png"), std::string::npos);
  }
}

// A directory's order is natural (by the last number in the names, not by
// bytes: img2 before img10), its first frame is listed as skipped (no
// partner), and an order that is not one, or too few frames, is an
// InputError naming the file.
TEST(FramePlan, DirectoryOrderIsNaturalAndMustBeUnambiguous) {
  testing::ScratchDir dir;
  cv::imwrite((dir.path() / "img10.png").string(), Scene(110));
  cv::imwrite((dir.path() / "img2.png").string(), Scene(102));
  cv::imwrite((dir.path() / "img9.png").string(), Scene(109));
  const FramePlan plan = PlanDirectory(dir.path().string());
  ASSERT_EQ(plan.pairs.size(), 2u);
  EXPECT_EQ(plan.pairs[0].key, "img9");  // 2, 9, 10; by bytes it would be 10, 2, 9
  EXPECT_EQ(fs::path(plan.pairs[0].previous_ref).stem().string(), "img2");
  EXPECT_EQ(plan.pairs[1].key, "img10");
  EXPECT_EQ(fs::path(plan.pairs[1].previous_ref).stem().string(), "img9");
  EXPECT_EQ(plan.skipped, (std::vector<std::string>{"img2"}));
  // Planned with the first frame (one-frame baselines), nothing is skipped;
  // an `only` without the first frame skips nothing either.
  EXPECT_TRUE(PlanDirectory(dir.path().string(), {}, /*with_first=*/true).skipped.empty());
  EXPECT_TRUE(PlanDirectory(dir.path().string(), {"img10"}).skipped.empty());
  auto expect_error = [&](const std::string& file, const std::string& what) {
    try {
      PlanDirectory(dir.path().string());
      ADD_FAILURE() << "no InputError for " << what;
    } catch (const InputError& e) {
      EXPECT_EQ(fs::path(e.file()).filename().string(), file);
      EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
    }
  };
  // Two names of one number, then a name without a number among numbered ones.
  cv::imwrite((dir.path() / "img09.png").string(), Scene(109));
  expect_error("img9.png", "has the same frame number (9) as img09.png");
  fs::remove(dir.path() / "img09.png");
  cv::imwrite((dir.path() / "background.png").string(), Scene(100));
  expect_error("background.png", "has no number in its name, but img10.png has");
  fs::remove(dir.path() / "background.png");
  cv::imwrite((dir.path() / "img9.jpg").string(), Scene(109));
  expect_error("img9.png", "has the same name as img9.jpg but for its extension");
  fs::remove(dir.path() / "img9.jpg");
  cv::imwrite((dir.path() / "img1234567890123456789.png").string(), Scene(100));
  expect_error("img1234567890123456789.png", "more than 18 digits");
  // A single frame: an error for a two-frame plan naming the frame, a plan for one.
  testing::ScratchDir single;
  cv::imwrite((single.path() / "only_1.png").string(), Scene(100));
  try {
    PlanDirectory(single.path().string());
    ADD_FAILURE() << "no InputError for one frame";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), single.path().string());
    EXPECT_THAT(e.what(), ::testing::HasSubstr("holds one frame image (only_1.png)"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("needs at least two frames"));
  }
  EXPECT_EQ(PlanDirectory(single.path().string(), {}, /*with_first=*/true).pairs.size(), 1u);
  // Names without any digit: the order of the names.
  testing::ScratchDir named;
  for (const char* name : {"b", "a", "c"}) cv::imwrite((named.path() / (std::string(name) + ".png")).string(), Scene(100));
  const FramePlan by_name = PlanDirectory(named.path().string());
  ASSERT_EQ(by_name.pairs.size(), 2u);
  EXPECT_EQ(by_name.pairs[0].key, "b");
  EXPECT_EQ(by_name.skipped, (std::vector<std::string>{"a"}));
}

// bgsub counts the frames whose boxes its warm-up drops.
TEST(BgSubRun, CountsTheFramesOfTheWarmUp) {
  testing::ScratchDir dir;
  for (int k = 0; k < 6; ++k) cv::imwrite((dir.path() / ("f" + std::to_string(k) + ".png")).string(), Scene(100 + 20 * k));
  BaselineOptions options;
  options.kind = BaselineKind::kBgSub;
  options.bgsub.warmup = 3;  // frames 0-2 fed: f1 and f2 boxed in the warm-up
  const BaselineRun run = RunBaseline(PlanDirectory(dir.path().string()), options);
  ASSERT_EQ(run.keys.size(), 5u);
  EXPECT_EQ(run.warmup, 2u);
  EXPECT_TRUE(run.boxes[0].empty() && run.boxes[1].empty());
  options.bgsub.warmup = 0;
  EXPECT_EQ(RunBaseline(PlanDirectory(dir.path().string()), options).warmup, 0u);
  options.kind = BaselineKind::kFrameDiff;
  EXPECT_EQ(RunBaseline(PlanDirectory(dir.path().string()), options).warmup, 0u);
}

TEST(FramePlan, VideoFramesAreKeyedByNumber) {
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "clip.avi").string();
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5, cv::Size(400, 200));
    ASSERT_TRUE(writer.isOpened());
    for (int k = 0; k < 4; ++k) writer.write(Scene(100 + 20 * k));
  }
  const FramePlan plan = PlanVideo(path);
  ASSERT_EQ(plan.pairs.size(), 3u);
  EXPECT_EQ(plan.pairs[0].key, "1");
  EXPECT_EQ(PlanVideo(path, {"3"}).pairs.size(), 1u);
  const BaselineRun run = RunBaseline(plan, BaselineOptions{});
  ASSERT_EQ(run.keys.size(), 3u);
  EXPECT_EQ(run.keys[2], "3");
  EXPECT_EQ(run.boxes[0].size(), 1u);  // the block, moved by 20 px
  EXPECT_THROW(PlanVideo((dir.path() / "missing.avi").string()), InputError);
}

TEST(DetectorFlow, DropsBoxesOnStaticVehicles) {
  testing::ScratchDir dir;
  cv::imwrite((dir.path() / "f_1.png").string(), Scene(100));
  cv::imwrite((dir.path() / "f_2.png").string(), Scene(115));
  // Exported detections: the moving block, and a "parked" box on the static background.
  const std::string json = dir.Write("det.json",
      R"([{"image_id": "f_2", "category_id": 3, "bbox": [115, 80, 100, 40], "score": 0.9},
          {"image_id": "f_2", "category_id": 3, "bbox": [280, 140, 80, 40], "score": 0.8},
          {"image_id": "f_2", "category_id": 1, "bbox": [10, 10, 20, 40], "score": 0.9}])");
  BaselineOptions options;
  options.kind = BaselineKind::kDetector;
  options.detector.detections = json;
  const FramePlan plan = PlanDirectory(dir.path().string());
  const BaselineRun all = RunBaseline(plan, options);
  ASSERT_EQ(all.boxes[0].size(), 2u);  // the person (category 1) is not a vehicle
  options.kind = BaselineKind::kDetectorFlow;
  const BaselineRun moving = RunBaseline(plan, options);
  ASSERT_EQ(moving.boxes[0].size(), 1u);
  EXPECT_EQ(moving.boxes[0][0].box.x, 115);
  EXPECT_NE(ResultsJson(moving).find("{\"image_id\":\"f_2\",\"category_id\":1,\"bbox\":["), std::string::npos);
}

TEST(Detector, ExportedDetectionsThroughTheScorersReader) {
  testing::ScratchDir dir;
  cv::imwrite((dir.path() / "00001.png").string(), Scene(100));
  cv::imwrite((dir.path() / "00002.png").string(), Scene(115));
  // Ultralytics writes int("00001") = 1; COCO ids 3 car, 8 truck, 1 person, 10 traffic light.
  const std::string json = dir.Write("det.json",
      R"([{"image_id": 1, "category_id": 3, "bbox": [100, 80, 100, 40], "score": 0.9},
          {"image_id": 1, "category_id": 10, "bbox": [5, 5, 10, 20], "score": 0.9},
          {"image_id": "00002", "category_id": 8, "bbox": [115, 80, 100, 40], "score": 0.6},
          {"image_id": 2, "category_id": 3, "bbox": [0, 0, 10, 10], "score": 0.1},
          {"image_id": 2, "bbox": [50, 50, 10, 10], "score": 0.7},
          {"image_id": 77, "category_id": 3, "bbox": [0, 0, 10, 10], "score": 0.9}])");
  BaselineOptions options;
  options.kind = BaselineKind::kDetector;
  options.detector.detections = json;
  // A detector needs no predecessor: the first frame is planned too.
  const FramePlan plan = PlanDirectory(dir.path().string(), {}, /*with_first=*/!NeedsPreviousFrame(options.kind));
  ASSERT_EQ(plan.pairs.size(), 2u);
  std::vector<std::string> warnings;
  const BaselineRun run = RunBaseline(plan, options, {}, [&](const std::string& w) { warnings.push_back(w); });
  ASSERT_EQ(run.keys, (std::vector<std::string>{"00001", "00002"}));
  EXPECT_EQ(run.boxes[0].size(), 1u);  // the car; the traffic light is not selected
  // The truck and the detection without category_id; the car below confidence 0.25 is dropped.
  ASSERT_EQ(run.boxes[1].size(), 2u);
  EXPECT_EQ(run.boxes[1][0].box.x, 115);
  ASSERT_EQ(warnings.size(), 1u);  // image 77 is no frame of this run
  // --set confidence= applies to exported detections.
  ASSERT_TRUE(options.Set("confidence", 0.05, nullptr));
  EXPECT_EQ(RunBaseline(plan, options).boxes[1].size(), 3u);
  // Classes by name: every class, or only "traffic light".
  options.detector.classes = {"traffic light"};
  EXPECT_EQ(RunBaseline(plan, options).boxes[0].size(), 1u);
  EXPECT_EQ(RunBaseline(plan, options).boxes[1].size(), 1u);  // only the one without category_id
  options.detector.classes.clear();
  EXPECT_EQ(RunBaseline(plan, options).boxes[0].size(), 2u);
  options.detector.classes = {"Car"};  // names compare exactly
  EXPECT_THROW(RunBaseline(plan, options), std::invalid_argument);
}


// docs/baselines.md holds the generated parameter tables between two markers.
TEST(BaselineParameters, DocsHoldTheTablesTheCodeHas) {
  const std::string doc = testing::ReadFileBytes(std::string(AVDET_SOURCE_DIR) + "/docs/baselines.md");
  const std::string begin = "<!-- parameters: BaselineParameterReference(true), do not edit by hand -->\n";
  const std::string end = "<!-- end of parameters -->";
  const size_t from = doc.find(begin);
  const size_t to = doc.find(end);
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()), "\n" + BaselineParameterReference(true) + "\n");
}

TEST(BaselineParameters, SetChecksTypeAndRangeAndNamesTheParameters) {
  BaselineOptions o;
  std::string error;
  EXPECT_TRUE(o.Set("blur", 7, &error));
  EXPECT_EQ(o.framediff.blur, 7);
  EXPECT_TRUE(o.Set("blur", 9.0, &error));
  EXPECT_EQ(o.framediff.blur, 9);
  // Never truncated: 4.5 is refused and the value stays.
  EXPECT_FALSE(o.Set("blur", 4.5, &error));
  EXPECT_EQ(error, "framediff blur: expected an integer in [0, 255], found 4.5");
  EXPECT_EQ(o.framediff.blur, 9);
  EXPECT_FALSE(o.Set("mass", 0.5, &error));
  EXPECT_EQ(error, "framediff mass: expected 0 or 1, found 0.5");
  EXPECT_TRUE(o.Set("mass", 0, &error));
  EXPECT_FALSE(o.framediff.mass);
  EXPECT_FALSE(o.Set("scale", 0, &error));  // (0, 1]
  EXPECT_TRUE(o.Set("scale", 1, &error));
  EXPECT_FALSE(o.Set("threshold", std::nan(""), &error));
  EXPECT_FALSE(o.Set("threshold", HUGE_VAL, &error));
  EXPECT_FALSE(o.Set("magnitude", 1, &error));
  EXPECT_EQ(error, "framediff has no parameter \"magnitude\"; its parameters are threshold, blur, close, open, "
                   "min_area, mass, scale, ref_height, blob, split");
  // detector+flow: the detector's, the flow's and its own.
  o.kind = BaselineKind::kDetectorFlow;
  EXPECT_TRUE(o.Set("confidence", 0.5, &error));
  EXPECT_TRUE(o.Set("magnitude", 3, &error));
  EXPECT_TRUE(o.Set("min_flow", 2, &error));
  EXPECT_EQ(o.detector.confidence, 0.5);
  EXPECT_EQ(o.flow.magnitude, 3);
  EXPECT_EQ(o.min_flow, 2);
  EXPECT_FALSE(o.Set("min_flow", -1, &error));
  // IsValid reports the same rules, with or without a message.
  o.kind = BaselineKind::kFrameDiff;
  o.framediff.blur = 4;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "framediff blur: expected 0 or an odd kernel, found 4");
  o.framediff.blur = 5;
  o.framediff.close = 5000;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "framediff close: expected an integer in [0, 4096], found 5000");
}

}  // namespace
}  // namespace avdet::baselines

namespace avdet::baselines {
namespace {

// A grey textured frame with a textured 50 x 30 block at x (its own
// texture moves with it, so the difference covers the whole block).
cv::Mat BlockFrame(int x, int rows = 240) {
  cv::Mat img(rows, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  if (x >= 0) {
    cv::Mat block(30, 50, CV_8UC3);
    cv::RNG rng(7);
    rng.fill(block, cv::RNG::UNIFORM, 150, 255);
    block.copyTo(img(cv::Rect(x, 100, 50, 30)));
  }
  return img;
}

TEST(FootageSizes, TheMovingBlobsHeightSetsTheReferenceHeight) {
  MovingBlobMeter meter;
  for (int i = 0; i < 4; ++i) meter.Add(BlockFrame(20 + 40 * i), BlockFrame(80 + 40 * i));
  const MovingBlobs blobs = meter.Result();
  EXPECT_EQ(blobs.pairs, 4u);
  EXPECT_NEAR(blobs.height, 30, 2);
  // 240 rows whose blobs are 30 high, stated as 190: 240 * 190 / 30.
  EXPECT_NEAR(FootageRefHeight(240, blobs, 190, 400), 240.0 * 190 / blobs.height, 1e-9);
  EXPECT_EQ(FootageRefHeight(240, blobs, 0, 400), 400) << "blob 0: ref_height as it is";
  // Nothing moves: too little to measure, ref_height kept.
  MovingBlobMeter still;
  for (int i = 0; i < 6; ++i) still.Add(BlockFrame(40), BlockFrame(40));
  EXPECT_EQ(still.Result().height, 0);
  EXPECT_EQ(FootageRefHeight(240, still.Result(), 190, 400), 400);
  EXPECT_EQ(BlobSampleIndices(0).size(), 0u);
  EXPECT_EQ(BlobSampleIndices(3), (std::vector<size_t>{0, 1, 2}));
  const std::vector<size_t> spread = BlobSampleIndices(1000);
  ASSERT_EQ(spread.size(), kBlobSamplePairs);
  EXPECT_EQ(spread.front(), 0u);
  EXPECT_EQ(spread.back(), 999u);
}

TEST(FootageSizes, ARunSaysWhatItMeasuredAndTheSameSceneTwiceAsLargeGivesTheSameBoxesInItsPixels) {
  const testing::ScratchDir small, large;
  for (int i = 0; i < 8; ++i) {
    const cv::Mat f = BlockFrame(10 + 30 * i);
    cv::imwrite((small.path() / ("f" + std::to_string(i) + ".png")).string(), f);
    cv::Mat big;
    cv::resize(f, big, {}, 2, 2, cv::INTER_NEAREST);
    cv::imwrite((large.path() / ("f" + std::to_string(i) + ".png")).string(), big);
  }
  BaselineOptions options;  // framediff, sizes following the footage by default
  ASSERT_GT(options.framediff.blob, 0);
  const BaselineRun a = RunBaseline(PlanDirectory(small.path().string()), options);
  const BaselineRun b = RunBaseline(PlanDirectory(large.path().string()), options);
  ASSERT_EQ(a.sizes.size(), 1u);
  ASSERT_EQ(b.sizes.size(), 1u);
  EXPECT_TRUE(a.sizes[0].followed);
  EXPECT_NEAR(b.sizes[0].blobs.height, 2 * a.sizes[0].blobs.height, 2);
  EXPECT_NEAR(b.sizes[0].ref_height, a.sizes[0].ref_height, 0.05 * a.sizes[0].ref_height) << "the same reference height";
  EXPECT_THAT(DescribeSizes(a.sizes), ::testing::HasSubstr("sizes from the footage: moving blobs"));
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t i = 0; i < a.boxes.size(); ++i) {
    ASSERT_EQ(a.boxes[i].size(), b.boxes[i].size()) << "frame " << i;
    for (size_t k = 0; k < a.boxes[i].size(); ++k) {
      EXPECT_NEAR(b.boxes[i][k].box.x, 2 * a.boxes[i][k].box.x, 4);
      EXPECT_NEAR(b.boxes[i][k].box.w, 2 * a.boxes[i][k].box.w, 4);
    }
  }
  options.framediff.blob = 0;
  EXPECT_TRUE(RunBaseline(PlanDirectory(small.path().string()), options).sizes.empty());
  // The extremes a user may set: flow's working frame keeps enough pixels
  // for DIS however small the reference height comes out.
  for (const double blob : {0.001, 1e5}) {
    BaselineOptions flow;
    flow.kind = BaselineKind::kFlow;
    flow.flow.blob = blob;
    EXPECT_NO_THROW(RunBaseline(PlanDirectory(small.path().string()), flow)) << "blob " << blob;
  }
  // Flow does not depend on what ran before in the thread: the large
  // frames, then the small ones, then the large again give the same boxes
  // (OpenCV's DIS kept buffers of its last size).
  {
    BaselineOptions flow;
    flow.kind = BaselineKind::kFlow;
    flow.flow.ref_height = 0;  // the frames' own sizes: two working sizes
    const BaselineRun first = RunBaseline(PlanDirectory(large.path().string()), flow);
    RunBaseline(PlanDirectory(small.path().string()), flow);
    const BaselineRun again = RunBaseline(PlanDirectory(large.path().string()), flow);
    ASSERT_EQ(first.boxes.size(), again.boxes.size());
    for (size_t i = 0; i < first.boxes.size(); ++i) {
      ASSERT_EQ(first.boxes[i].size(), again.boxes[i].size()) << "frame " << i;
      for (size_t k = 0; k < first.boxes[i].size(); ++k) {
        EXPECT_EQ(first.boxes[i][k].box.x, again.boxes[i][k].box.x);
        EXPECT_EQ(first.boxes[i][k].score, again.boxes[i][k].score);
      }
    }
  }
  for (const double ref_height : {1.0, 3.0}) {
    FlowOptions o;
    o.ref_height = ref_height;
    EXPECT_EQ(ComputeFlow(BlockFrame(10), BlockFrame(40), o).size(), BlockFrame(10).size());
  }
}

}  // namespace
}  // namespace avdet::baselines

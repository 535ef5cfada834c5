// The qualitative figure (pipelines/draw.h) on the shared synthetic dataset:
// its pixels, its SVG, and its refusals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <pugixml.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/npy_writer.h"
#include "avdet/pipelines/draw.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// The shared dataset's test split, with a predictions file written for it:
// on each of the first images with ground truth, one prediction shifted by
// half the box's width (a true positive at IoU 0.1), and one in the sky, far
// from every box (a background false positive); the next image with ground
// truth gets none (its boxes are missed).
struct DrawFixture {
  std::string dataset = testing::SharedSyntheticDataset();
  std::string gt = dataset + "/test/coco_gt.json";
  std::string images = dataset + "/test";
  GroundTruthSet set = ReadGroundTruth(gt);
  std::vector<std::string> keys;  // two with predictions, one without
  std::string pred;

  explicit DrawFixture(const testing::ScratchDir& dir) {
    nlohmann::json results = nlohmann::json::array();
    for (size_t i = 0; i < set.NumImages() && keys.size() < 3; ++i) {
      const auto boxes = set.BoxesOf(i);
      if (boxes.size() != 1) continue;  // one box each: no edge of one box on another
      keys.push_back(set.images()[i].key);
      if (keys.size() == 3) break;
      const Box& b = boxes[0].box;
      results.push_back({{"image_id", *set.images()[i].id}, {"category_id", 1},
                         {"bbox", {b.x + b.w / 2, b.y, b.w, b.h}}, {"score", 0.9}});
      results.push_back({{"image_id", *set.images()[i].id}, {"category_id", 1},
                         {"bbox", {20, 20, 60, 40}}, {"score", 0.7}});
    }
    pred = dir.Write("pred.json", results.dump());
  }

  DrawOptions Options(const testing::ScratchDir& dir) const {
    DrawOptions o;
    o.gt_path = gt;
    o.pred_path = pred;
    o.images_dir = images;
    o.keys = keys;
    o.out = {(dir.path() / "figure.png").string(), (dir.path() / "figure.svg").string()};
    return o;
  }
};

cv::Vec3b PixelAt(const cv::Mat& img, double x, double y) {
  return img.at<cv::Vec3b>(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x)));
}

TEST(Draw, FigureIsGreenOnPredictionsAndBlueOnGroundTruth) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  ASSERT_EQ(f.keys.size(), 3u);
  DrawOptions o = f.Options(dir);
  o.static_path = f.dataset + "/test/static_vehicles.json";
  const DrawResult r = RunDraw(o);
  ASSERT_EQ(r.cells.size(), 3u);
  ASSERT_EQ(r.written.size(), 2u);
  for (size_t c = 0; c < 3; ++c) EXPECT_EQ(r.cells[c].key, f.keys[c]);
  const cv::Mat png = DecodeImage(o.out[0], ImageDecodeMode::kColor, kMaxImagePixels);
  ASSERT_EQ(png.cols, r.width);
  ASSERT_EQ(png.rows, r.height);
  EXPECT_EQ(r.cells[0].y, r.cells[1].y);  // two columns
  EXPECT_GT(r.cells[2].y, r.cells[0].y);
  int predictions = 0, truths = 0;
  std::map<std::string, int> labels;
  for (const DrawnCell& cell : r.cells) {
    for (const DrawnBox& b : cell.boxes) {
      if (b.kind == DrawnKind::kStatic) continue;
      ASSERT_GE(b.box.x, cell.x);
      ASSERT_LE(b.box.Right(), cell.x + cell.width + 1);
      // The middle of the left edge, and of the right one.
      for (const double x : {b.box.x, b.box.Right()}) {
        const cv::Vec3b p = PixelAt(png, std::min(x, cell.x + cell.width - 1.0), b.box.y + b.box.h / 2);
        if (b.kind == DrawnKind::kPrediction) {
          EXPECT_GT(p[1], 150) << cell.key << " prediction edge at " << x;
          EXPECT_LT(p[0], 90) << cell.key;
          EXPECT_LT(p[2], 90) << cell.key;
        } else {
          EXPECT_GT(p[0], 200) << cell.key << " ground-truth edge at " << x;
          EXPECT_LT(p[1], 120) << cell.key;
          EXPECT_LT(p[2], 90) << cell.key;
        }
      }
      (b.kind == DrawnKind::kPrediction ? predictions : truths) += 1;
      ++labels[b.label];
    }
  }
  EXPECT_EQ(predictions, 4);
  EXPECT_EQ(truths, 3);
  EXPECT_EQ(labels["0.90"], 2);             // true positives: the score alone
  EXPECT_EQ(labels["0.70 background"], 2);  // the sky boxes
  EXPECT_EQ(labels["missed"], 1);           // the image without predictions
  // The image's inside is the image: a pixel well inside the third cell,
  // away from its boxes, is not the white background.
  const DrawnCell& third = r.cells[2];
  const cv::Vec3b inside = PixelAt(png, third.x + 5, third.y + third.height - 5);
  EXPECT_FALSE(inside[0] == 255 && inside[1] == 255 && inside[2] == 255);
}

TEST(Draw, SvgParsesAndHoldsOneRectPerBox) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  DrawOptions o = f.Options(dir);
  o.static_path = f.dataset + "/test/static_vehicles.json";
  const DrawResult r = RunDraw(o);
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(o.out[1].c_str());
  ASSERT_TRUE(parsed) << parsed.description();
  const pugi::xml_node svg = doc.child("svg");
  ASSERT_TRUE(svg);
  EXPECT_EQ(svg.attribute("width").as_int(), r.width);
  size_t boxes = 0, statics = 0;
  for (const DrawnCell& cell : r.cells) {
    boxes += cell.boxes.size();
    for (const DrawnBox& b : cell.boxes) statics += b.kind == DrawnKind::kStatic;
  }
  EXPECT_GT(statics, 0u);  // the dataset's parked vehicles, dashed
  size_t rects = 0, dashed = 0, images = 0;
  for (const pugi::xpath_node& n : doc.select_nodes("//rect")) {
    ++rects;
    dashed += !n.node().attribute("stroke-dasharray").empty();
    EXPECT_STREQ(n.node().attribute("fill").value(), "none");
  }
  for (const pugi::xpath_node& n : doc.select_nodes("//image")) {
    ++images;
    EXPECT_EQ(std::string(n.node().attribute("xlink:href").value()).rfind("data:image/png;base64,", 0), 0u);
  }
  EXPECT_EQ(rects, boxes);
  EXPECT_EQ(dashed, statics);
  EXPECT_EQ(images, r.cells.size());
  EXPECT_EQ(doc.select_nodes("//rect[@class='prediction']").size(), 4u);
  EXPECT_EQ(doc.select_nodes("//rect[@class='ground-truth']").size(), 3u);
}

TEST(Draw, HeatmapIsBlendedOverTheImage) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  DrawOptions o = f.Options(dir);
  o.keys = {f.keys[0]};
  o.out = {(dir.path() / "plain.png").string()};
  const DrawResult plain = RunDraw(o);
  // A heatmap of 1 over the left half, 0 elsewhere, at a quarter of the size.
  const int w = 300, h = 100;
  std::vector<float> values(static_cast<size_t>(w * h), 0.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w / 2; ++x) values[static_cast<size_t>(y * w + x)] = 1.0f;
  }
  fs::create_directories(dir.path() / "heat" / fs::path(f.keys[0]).parent_path());
  dir.Write("heat/" + f.keys[0] + ".npy", NpyFloat32(h, w, values.data()));
  o.heatmaps_dir = (dir.path() / "heat").string();
  o.out = {(dir.path() / "heat.png").string()};
  const DrawResult heat = RunDraw(o);
  const cv::Mat a = DecodeImage(plain.written[0], ImageDecodeMode::kColor, kMaxImagePixels);
  const cv::Mat b = DecodeImage(heat.written[0], ImageDecodeMode::kColor, kMaxImagePixels);
  const DrawnCell& cell = heat.cells[0];
  // JET at 1 is dark red, at 0 dark blue: the left half redder, the right bluer.
  const cv::Vec3b left_a = PixelAt(a, cell.x + 10, cell.y + cell.height - 10);
  const cv::Vec3b left_b = PixelAt(b, cell.x + 10, cell.y + cell.height - 10);
  const cv::Vec3b right_a = PixelAt(a, cell.x + cell.width - 10, cell.y + cell.height - 10);
  const cv::Vec3b right_b = PixelAt(b, cell.x + cell.width - 10, cell.y + cell.height - 10);
  EXPECT_GT(left_b[2] - left_b[0], left_a[2] - left_a[0]);
  EXPECT_GT(right_b[0] - right_b[2], right_a[0] - right_a[2]);
}

// A key is found as a results file's string key: with its extension, or a
// stem only one image has.
TEST(Draw, KeysAreFoundAsResultsFilesFindThem) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  DrawOptions o = f.Options(dir);
  o.keys = {f.keys[0] + ".jpg", std::string(fs::path(f.keys[1]).filename())};
  o.out = {(dir.path() / "keys.png").string()};
  const DrawResult r = RunDraw(o);
  ASSERT_EQ(r.cells.size(), 2u);
  EXPECT_EQ(r.cells[0].key, f.keys[0]);
  EXPECT_EQ(r.cells[1].key, f.keys[1]);
}

TEST(Draw, WorstImagesComeFirst) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  DrawOptions o = f.Options(dir);
  o.keys.clear();
  o.worst = 4;
  o.split = "full";
  o.cols = 3;
  o.out = {(dir.path() / "worst.png").string()};
  const DrawResult r = RunDraw(o);
  ASSERT_EQ(r.cells.size(), 4u);
  for (size_t c = 1; c < r.cells.size(); ++c) EXPECT_GE(r.cells[c - 1].ap_lost, r.cells[c].ap_lost);
  EXPECT_GT(r.cells[0].ap_lost, 0.0);
  EXPECT_EQ(r.cells[3].x, r.cells[0].x);  // row two
}

// Each refusal comes before anything is written.
void ExpectRefused(const DrawOptions& o, const testing::ScratchDir& dir, const std::string& says) {
  try {
    RunDraw(o);
    ADD_FAILURE() << "no error; expected " << says;
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  for (const std::string& file : o.out) EXPECT_FALSE(fs::exists(file)) << file;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(Draw, RefusesBadInputsWithNothingWritten) {
  testing::ScratchDir dir;
  const DrawFixture f(dir);
  DrawOptions o = f.Options(dir);
  o.keys = {f.keys[0], "street01/img_99999_0"};
  EXPECT_THROW(RunDraw(o), InputError);
  ExpectRefused(o, dir, "--keys \"street01/img_99999_0\": no image with this key");

  o = f.Options(dir);
  o.keys.clear();
  o.worst = 3;
  ExpectRefused(o, dir, "--worst needs --split");
  o.split = "nosuch";
  ExpectRefused(o, dir, "split \"nosuch\"");

  o = f.Options(dir);
  o.out = {(dir.path() / "figure.jpg").string()};
  ExpectRefused(o, dir, "expected a .png or .svg");
  o.out = {f.gt};  // an input: refused, and left as it was
  const std::string before = testing::ReadFileBytes(f.gt);
  EXPECT_THROW(RunDraw(o), std::invalid_argument);
  EXPECT_EQ(testing::ReadFileBytes(f.gt), before);
  o.out = {f.images + "/" + f.keys[0] + ".png"};  // inside the images folder
  ExpectRefused(o, dir, f.keys[0]);

  // A figure past 64 megapixels: twelve cells of 4096 x 1365.
  o = f.Options(dir);
  o.keys.clear();
  o.worst = 12;
  o.split = "full";
  o.cell_width = 4096;
  ExpectRefused(o, dir, "a figure may have at most 64 megapixels");

  // A ground-truth key that climbs out of the images folder.
  const std::string gt = dir.Write(
      "escape.json",
      R"({"images": [{"id": 1, "file_name": "../outside.jpg", "width": 64, "height": 64}], "annotations": [],
          "categories": [{"id": 1, "name": "vehicle"}]})");
  const std::string empty = dir.Write("empty.json", "[]");
  o = f.Options(dir);
  o.gt_path = gt;
  o.pred_path = empty;
  o.keys = {"../outside"};
  fs::create_directories(dir.path() / "images");
  o.images_dir = (dir.path() / "images").string();
  dir.Write("outside.jpg", "not read");
  ExpectRefused(o, dir, "../outside");

  // A static file with a box on an image the ground truth lacks.
  o = f.Options(dir);
  o.static_path = dir.Write(
      "static.json",
      R"({"images": [{"id": 1, "file_name": "elsewhere/img_1.jpg", "width": 64, "height": 64}],
          "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [1, 1, 10, 10], "area": 100, "iscrowd": 0}],
          "categories": [{"id": 1, "name": "vehicle"}]})");
  ExpectRefused(o, dir, "static.json: image \"elsewhere/img_1\"");
}

}  // namespace
}  // namespace avdet
